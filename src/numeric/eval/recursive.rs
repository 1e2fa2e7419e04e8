//! The state derivative's `M`, `f` and `q'` by recursion over a model's tree form
//! ([`crate::dynamics`]' `TreeForm`) instead of from the expanded expressions: recursive Newton-Euler
//! for the bias (velocity terms and gravity, as the base's acceleration `-g`), the composite-rigid-body
//! algorithm for `M`, both unrolled on a tape builder whose constant folding drops every product with a
//! structural zero (axes along a frame's unit vector, placements with zero offsets). Its outputs are laid
//! out as the expanded tape's, so the solve, the JIT, the emitted code and the linearization take either.
//!
//! Vectors are by measure numbers in a body's frame, at its mass centre. For body `b` with parent `p`:
//! `E` turns `p`'s frame into `b`'s, `r` is `b`'s mass centre from `p`'s (in `p`'s frame), and the own
//! speeds add `S_w u` to the angular velocity and `S_v u` to the mass centre's velocity, constant in
//! `b`'s frame. Then, with `w_p' = E w_p`,
//!
//! ```text
//! w_b = w_p' + S_w u
//! alpha_b = E alpha_p + w_p' x S_w u + S_w u'
//! a_b = E (a_p + alpha_p x r + w_p x (w_p x r)) + 2 w_p' x S_v u + S_w u x S_v u + S_v u'
//! ```
//!
//! and the generalized inertia forces are `S_w . n_b + S_v . f_b` with `f_b`, `n_b` the forces and
//! moments (about the mass centre) of the subtree, gathered from the leaves.

use super::layout::Layout;
use crate::Error;
use crate::dynamics::Eom;
use crate::dynamics::tree_form::TreeForm;
use crate::numeric::compile::lower::{TapeOptions, lower};
use crate::numeric::compile::tape::{Builder, Tape, Val};

type V = [Val; 3];

struct Ops<'a> {
    b: &'a mut Builder,
    zero: Val,
}

impl Ops<'_> {
    fn add(&mut self, x: V, y: V) -> V {
        std::array::from_fn(|i| self.b.add(x[i], y[i]))
    }
    fn scale(&mut self, x: V, s: Val) -> V {
        std::array::from_fn(|i| self.b.mul(x[i], s))
    }
    fn dot(&mut self, x: V, y: V) -> Val {
        let mut s = self.zero;
        for i in 0..3 {
            let p = self.b.mul(x[i], y[i]);
            s = self.b.add(s, p);
        }
        s
    }
    fn cross(&mut self, x: V, y: V) -> V {
        let mut c = |i: usize, j: usize| {
            let a = self.b.mul(x[i], y[j]);
            let b = self.b.mul(x[j], y[i]);
            self.b.sub(a, b)
        };
        [c(1, 2), c(2, 0), c(0, 1)]
    }
    /// `E x` for `E` by rows.
    fn turn(&mut self, e: &[Val; 9], x: V) -> V {
        std::array::from_fn(|i| self.dot([e[3 * i], e[3 * i + 1], e[3 * i + 2]], x))
    }
    /// `Eᵀ x`.
    fn back(&mut self, e: &[Val; 9], x: V) -> V {
        std::array::from_fn(|i| self.dot([e[i], e[3 + i], e[6 + i]], x))
    }
    /// `J x` for a symmetric `J` given as `[xx, yy, zz, xy, yz, zx]`.
    fn sym(&mut self, j: &[Val; 6], x: V) -> V {
        let m = sym_rows(j);
        std::array::from_fn(|i| self.dot(m[i], x))
    }
    /// `Σ s_k u_k`.
    fn combine(&mut self, cols: &[V], us: &[Val]) -> V {
        let mut out = [self.zero; 3];
        for (c, u) in cols.iter().zip(us) {
            let t = self.scale(*c, *u);
            out = self.add(out, t);
        }
        out
    }
}

fn sym_rows(j: &[Val; 6]) -> [V; 3] {
    [[j[0], j[3], j[5]], [j[3], j[1], j[4]], [j[5], j[4], j[2]]]
}

/// One body's values on the builder.
struct Body {
    parent: Option<usize>,
    e: [Val; 9],
    r: V,
    own: Vec<usize>,
    s_w: Vec<V>,
    s_v: Vec<V>,
    mass: Val,
    inertia: [Val; 6],
}

/// How a compiled program computes `M` and `f` (or inverse dynamics, the mass matrix, the bias).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Form {
    /// From the expressions as derived (every entry of `M` and `f`, shared subexpressions once).
    Expanded,
    /// By recursion over the model's tree (recursive Newton-Euler, composite rigid bodies): taken
    /// where the model is a tree of rigid bodies, the two agree, and the recursion is shorter.
    Recursive,
}

/// What a recursive program computes.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Program {
    /// `[M (row-major); f; q']`, the state derivative's tape.
    StateDerivative,
    /// `tau = M u' - f(q, u, 0)`, with `u'` inputs after `[x; r; p; t]`.
    InverseDynamics,
    /// `M`, row-major.
    MassMatrix,
    /// `-f(q, u, 0)`.
    Bias,
}

/// The tape of `program` for `eom` by recursion over `tree`, over `layout`.
///
/// # Errors
/// As for lowering the tree's expressions ([`Error::UnboundSymbol`] for a leaf outside the layout).
pub(crate) fn recursive_tape(
    eom: &Eom,
    tree: &TreeForm,
    layout: &Layout,
    options: &TapeOptions,
    program: Program,
) -> Result<Tape, Error> {
    let local = one_tape(eom, tree, layout, options, program, false)?;
    if program == Program::InverseDynamics || program == Program::Bias {
        return Ok(local);
    }
    let world = one_tape(eom, tree, layout, options, program, true)?;
    Ok(if world.operation_count() < local.operation_count() { world } else { local })
}

/// [`recursive_tape`] with the mass matrix in the bodies' frames or in the ground's.
fn one_tape(
    eom: &Eom,
    tree: &TreeForm,
    layout: &Layout,
    options: &TapeOptions,
    program: Program,
    world: bool,
) -> Result<Tape, Error> {
    let (nq, n) = (eom.coordinates().len(), eom.speeds().len());
    let base = layout.n_compiled_inputs();
    let mut roots = tree.expressions();
    if program != Program::StateDerivative {
        // The loads with every input zero.
        let zero: Vec<(crate::symbolic::Expr, crate::symbolic::Expr)> =
            eom.inputs().iter().map(|r| (r.expr(), crate::symbolic::Expr::zero())).collect();
        let k = roots.len() - n;
        for e in &mut roots[k..] {
            *e = e.subs(&zero);
        }
    }
    let n_tree = roots.len();
    roots.extend(eom.kinematic_equations().iter().cloned());
    let extra = if program == Program::InverseDynamics { n } else { 0 };
    let tape = lower(&roots, base + extra, &|e| layout.leaf_slot(e), options)?;
    let (mut b, vals) = tape.to_builder();
    let mut it = vals[..n_tree].iter().copied();
    let take3 = |it: &mut dyn Iterator<Item = Val>| -> V { [0, 1, 2].map(|_| it.next().expect("laid out")) };
    let mut bodies = Vec::with_capacity(tree.bodies.len());
    for tb in &tree.bodies {
        let e: [Val; 9] = std::array::from_fn(|_| it.next().expect("laid out"));
        let r = take3(&mut it);
        let (mut s_w, mut s_v) = (Vec::new(), Vec::new());
        for _ in &tb.own {
            s_w.push(take3(&mut it));
            s_v.push(take3(&mut it));
        }
        let mass = it.next().expect("laid out");
        let inertia: [Val; 6] = std::array::from_fn(|_| it.next().expect("laid out"));
        bodies.push(Body { parent: tb.parent, e, r, own: tb.own.clone(), s_w, s_v, mass, inertia });
    }
    let gravity = take3(&mut it);
    let loads: Vec<Val> = (0..n).map(|_| it.next().expect("laid out")).collect();
    let kinematic = &vals[n_tree..];
    let zero = b.constant(0.0);
    let mut o = Ops { b: &mut b, zero };
    let u: Vec<Val> = (0..n).map(|k| o.b.input(nq + k)).collect();
    let outs = match program {
        Program::StateDerivative => {
            let mut outs = if world { crba_world(&mut o, &bodies, n) } else { crba(&mut o, &bodies, n) };
            let bias = rnea(&mut o, &bodies, gravity, &u, None);
            for k in 0..n {
                let v = o.b.sub(loads[k], bias[k]);
                outs.push(v);
            }
            outs.extend_from_slice(kinematic);
            outs
        }
        Program::InverseDynamics => {
            let ud: Vec<Val> = (0..n).map(|k| o.b.input(base + k)).collect();
            let tau = rnea(&mut o, &bodies, gravity, &u, Some(&ud));
            (0..n).map(|k| o.b.sub(tau[k], loads[k])).collect()
        }
        Program::MassMatrix if world => crba_world(&mut o, &bodies, n),
        Program::MassMatrix => crba(&mut o, &bodies, n),
        Program::Bias => {
            let tau = rnea(&mut o, &bodies, gravity, &u, None);
            (0..n).map(|k| o.b.sub(tau[k], loads[k])).collect()
        }
    };
    Ok(b.finish(&outs))
}

/// Recursive Newton-Euler: the generalized inertia forces (gravity included, as the base's
/// acceleration `-g`) at speeds `u` and speed derivatives `ud` (zero when `None`).
fn rnea(o: &mut Ops, bodies: &[Body], gravity: V, u: &[Val], ud: Option<&[Val]>) -> Vec<Val> {
    let n = u.len();
    // Outward: angular velocity, angular acceleration and the mass centre's acceleration.
    let zero = o.zero;
    let nb = bodies.len();
    let mut w = vec![[zero; 3]; nb];
    let mut al = vec![[zero; 3]; nb];
    let mut a = vec![[zero; 3]; nb];
    let minus_g = {
        let m1 = o.b.constant(-1.0);
        o.scale(gravity, m1)
    };
    for (i, bd) in bodies.iter().enumerate() {
        let us: Vec<Val> = bd.own.iter().map(|&k| u[k]).collect();
        let sw_u = o.combine(&bd.s_w, &us);
        let sv_u = o.combine(&bd.s_v, &us);
        let (sw_ud, sv_ud) = match ud {
            Some(ud) => {
                let uds: Vec<Val> = bd.own.iter().map(|&k| ud[k]).collect();
                (o.combine(&bd.s_w, &uds), o.combine(&bd.s_v, &uds))
            }
            None => ([zero; 3], [zero; 3]),
        };
        let (wp, alp, ap) = match bd.parent {
            Some(p) => (w[p], al[p], a[p]),
            None => ([zero; 3], [zero; 3], minus_g),
        };
        let wp_here = o.turn(&bd.e, wp);
        w[i] = o.add(wp_here, sw_u);
        let t1 = o.turn(&bd.e, alp);
        let t2 = o.cross(wp_here, sw_u);
        let t = o.add(t1, t2);
        al[i] = o.add(t, sw_ud);
        let c1 = o.cross(alp, bd.r);
        let wr = o.cross(wp, bd.r);
        let c2 = o.cross(wp, wr);
        let s = o.add(ap, c1);
        let s = o.add(s, c2);
        let t = o.turn(&bd.e, s);
        let cor = o.cross(wp_here, sv_u);
        let two = o.b.constant(2.0);
        let cor = o.scale(cor, two);
        let rel = o.cross(sw_u, sv_u);
        let t = o.add(t, cor);
        let t = o.add(t, rel);
        a[i] = o.add(t, sv_ud);
    }
    // Inward: each subtree's force and moment about its mass centre, and the bias of each own speed.
    let mut f = vec![[zero; 3]; nb];
    let mut m = vec![[zero; 3]; nb];
    for (i, bd) in bodies.iter().enumerate() {
        f[i] = o.scale(a[i], bd.mass);
        let ja = o.sym(&bd.inertia, al[i]);
        let jw = o.sym(&bd.inertia, w[i]);
        let gyro = o.cross(w[i], jw);
        m[i] = o.add(ja, gyro);
    }
    let mut bias = vec![zero; n];
    for i in (0..nb).rev() {
        let bd = &bodies[i];
        for (c, &k) in bd.own.iter().enumerate() {
            let x = o.dot(bd.s_w[c], m[i]);
            let y = o.dot(bd.s_v[c], f[i]);
            bias[k] = o.b.add(x, y);
        }
        if let Some(p) = bd.parent {
            let fp = o.back(&bd.e, f[i]);
            let np = o.back(&bd.e, m[i]);
            let rf = o.cross(bd.r, fp);
            f[p] = o.add(f[p], fp);
            let s = o.add(m[p], np);
            m[p] = o.add(s, rf);
        }
    }
    bias
}

/// The composite-rigid-body algorithm in the ground frame, about the ground's origin: every body's
/// inertia and every joint column turned there once, the composite inertias then plain sums, and each
/// entry of `M` one dot product of a column with a composite's momentum (cost by the number of entries,
/// not by the transforms up each branch). Dense rotations lose the zeros of aligned axes, so for small
/// arms the body-frame form is shorter; [`recursive_tape`]'s caller keeps the shorter.
fn crba_world(o: &mut Ops, bodies: &[Body], n: usize) -> Vec<Val> {
    let zero = o.zero;
    let one = o.b.constant(1.0);
    let nb = bodies.len();
    // World rotations (columns: the body's unit vectors in the ground) and mass-centre positions.
    let mut rot: Vec<[Val; 9]> = Vec::with_capacity(nb);
    let mut pos: Vec<V> = Vec::with_capacity(nb);
    for bd in bodies {
        let (rp, pp) = match bd.parent {
            Some(p) => (rot[p], pos[p]),
            None => ([one, zero, zero, zero, one, zero, zero, zero, one], [zero; 3]),
        };
        // R_b = R_p Eᵀ: entry (i, j) = row i of R_p . row j of E.
        let r: [Val; 9] = std::array::from_fn(|k| {
            let (i, j) = (k / 3, k % 3);
            o.dot([rp[3 * i], rp[3 * i + 1], rp[3 * i + 2]], [bd.e[3 * j], bd.e[3 * j + 1], bd.e[3 * j + 2]])
        });
        let off = o.turn(&rp, bd.r);
        pos.push(o.add(pp, off));
        rot.push(r);
    }
    // Each body's inertia about the origin, in the ground frame; then the composites, by sums.
    let mut cm: Vec<Val> = bodies.iter().map(|bd| bd.mass).collect();
    let mut ch: Vec<V> = Vec::with_capacity(nb);
    let mut cj: Vec<[Val; 6]> = Vec::with_capacity(nb);
    for (i, bd) in bodies.iter().enumerate() {
        let (r, p, m) = (rot[i], pos[i], bd.mass);
        let jrows = sym_rows(&bd.inertia);
        // R J Rᵀ: (R J) then times Rᵀ.
        let rj: [V; 3] = std::array::from_fn(|a| {
            std::array::from_fn(|c| {
                o.dot([r[3 * a], r[3 * a + 1], r[3 * a + 2]], [jrows[0][c], jrows[1][c], jrows[2][c]])
            })
        });
        let pp = o.dot(p, p);
        let mpp = o.b.mul(m, pp);
        let idx = [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (2, 0)];
        let j: [Val; 6] = std::array::from_fn(|slot| {
            let (a, c) = idx[slot];
            let mut v = o.dot(rj[a], [r[3 * c], r[3 * c + 1], r[3 * c + 2]]);
            if a == c {
                v = o.b.add(v, mpp);
            }
            let pa_pc = o.b.mul(p[a], p[c]);
            let t = o.b.mul(m, pa_pc);
            o.b.sub(v, t)
        });
        ch.push(o.scale(p, m));
        cj.push(j);
    }
    for i in (0..nb).rev() {
        if let Some(p) = bodies[i].parent {
            cm[p] = o.b.add(cm[p], cm[i]);
            ch[p] = o.add(ch[p], ch[i]);
            cj[p] = std::array::from_fn(|k| o.b.add(cj[p][k], cj[i][k]));
        }
    }
    // The columns in the ground frame, at the origin: w = R S_w, v_O = R S_v - w x p.
    let mut cols: Vec<Vec<(usize, V, V)>> = Vec::with_capacity(nb);
    for (i, bd) in bodies.iter().enumerate() {
        let mut c = Vec::with_capacity(bd.own.len());
        for (k, &speed) in bd.own.iter().enumerate() {
            let w = o.turn(&rot[i], bd.s_w[k]);
            let v = o.turn(&rot[i], bd.s_v[k]);
            let wp = o.cross(w, pos[i]);
            let vo = std::array::from_fn(|a| o.b.sub(v[a], wp[a]));
            c.push((speed, w, vo));
        }
        cols.push(c);
    }
    let mut mm = vec![zero; n * n];
    for i in 0..nb {
        for &(k, w, vo) in &cols[i] {
            // The momentum of the subtree of i moving with speed k alone, about the origin.
            let mv = o.scale(vo, cm[i]);
            let wh = o.cross(w, ch[i]);
            let lin = o.add(mv, wh);
            let jw = o.sym(&cj[i], w);
            let hv = o.cross(ch[i], vo);
            let ang = o.add(jw, hv);
            let mut j = Some(i);
            while let Some(a) = j {
                for &(k2, w2, v2) in &cols[a] {
                    if a == i && k2 > k {
                        continue;
                    }
                    let x = o.dot(w2, ang);
                    let y = o.dot(v2, lin);
                    let v = o.b.add(x, y);
                    mm[k * n + k2] = v;
                    mm[k2 * n + k] = v;
                }
                j = bodies[a].parent;
            }
        }
    }
    mm
}

/// The composite-rigid-body algorithm in the bodies' frames: `M`, row-major.
fn crba(o: &mut Ops, bodies: &[Body], n: usize) -> Vec<Val> {
    let zero = o.zero;
    let nb = bodies.len();
    // Composite inertias about each mass centre, in its frame: mass, first moment, inertia.
    let mut cm: Vec<Val> = bodies.iter().map(|bd| bd.mass).collect();
    let mut ch = vec![[zero; 3]; nb];
    let mut cj: Vec<[Val; 6]> = bodies.iter().map(|bd| bd.inertia).collect();
    for i in (0..nb).rev() {
        let Some(p) = bodies[i].parent else { continue };
        let (e, r) = (bodies[i].e, bodies[i].r);
        let mi = cm[i];
        let h = o.back(&e, ch[i]);
        // Eᵀ J E, by columns of J E.
        let jrows = sym_rows(&cj[i]);
        let je: [V; 3] =
            std::array::from_fn(|row| std::array::from_fn(|col| o.dot(jrows[row], [e[col], e[3 + col], e[6 + col]])));
        let rot: [V; 3] = std::array::from_fn(|row| {
            std::array::from_fn(|col| o.dot([e[row], e[3 + row], e[6 + row]], [je[0][col], je[1][col], je[2][col]]))
        });
        let mr = o.scale(r, mi);
        let hp = o.add(h, mr);
        let rr = o.dot(r, r);
        let rh = o.dot(r, h);
        let two = o.b.constant(2.0);
        let diag = {
            let t = o.b.mul(mi, rr);
            let u2 = o.b.mul(two, rh);
            o.b.add(t, u2)
        };
        // J_p += rot + m (|r|^2 I - r rᵀ) + 2 (r.h) I - r hᵀ - h rᵀ.
        let idx = [(0, 0), (1, 1), (2, 2), (0, 1), (1, 2), (2, 0)];
        let mut add_j = cj[p];
        for (slot, (row, col)) in idx.iter().enumerate() {
            let mut v = rot[*row][*col];
            if row == col {
                v = o.b.add(v, diag);
            }
            let rr_ij = o.b.mul(r[*row], r[*col]);
            let mrr = o.b.mul(mi, rr_ij);
            v = o.b.sub(v, mrr);
            let rh_ij = o.b.mul(r[*row], h[*col]);
            let hr_ij = o.b.mul(h[*row], r[*col]);
            v = o.b.sub(v, rh_ij);
            v = o.b.sub(v, hr_ij);
            add_j[slot] = o.b.add(add_j[slot], v);
        }
        cj[p] = add_j;
        ch[p] = o.add(ch[p], hp);
        cm[p] = o.b.add(cm[p], mi);
    }
    let mut mm = vec![zero; n * n];
    for (i, bd) in bodies.iter().enumerate() {
        for (c, &k) in bd.own.iter().enumerate() {
            // The momentum of the subtree moving with speed k alone, about i's mass centre.
            let (sw, sv) = (bd.s_w[c], bd.s_v[c]);
            let msv = o.scale(sv, cm[i]);
            let swh = o.cross(sw, ch[i]);
            let mut fo = o.add(msv, swh);
            let jsw = o.sym(&cj[i], sw);
            let hsv = o.cross(ch[i], sv);
            let mut mo = o.add(jsw, hsv);
            let mut j = i;
            loop {
                let bj = &bodies[j];
                for (c2, &k2) in bj.own.iter().enumerate() {
                    if j == i && k2 > k {
                        continue;
                    }
                    let x = o.dot(bj.s_w[c2], mo);
                    let y = o.dot(bj.s_v[c2], fo);
                    let v = o.b.add(x, y);
                    mm[k * n + k2] = v;
                    mm[k2 * n + k] = v;
                }
                let Some(p) = bj.parent else { break };
                let fp = o.back(&bj.e, fo);
                let np = o.back(&bj.e, mo);
                let rf = o.cross(bj.r, fp);
                fo = fp;
                let s = o.add(np, rf);
                mo = s;
                j = p;
            }
        }
    }
    mm
}

/// The operations of the fused program (`M u' = f` solved by the unrolled `L D Lᵀ`) that `tape` gives.
pub(crate) fn fused_operations(tape: &Tape, n: usize) -> usize {
    let (mut b, outs) = tape.to_builder();
    let (u, d) = super::rhs::ldlt_unrolled(&mut b, n, &outs[..n * n], outs[n * n..n * n + n].to_vec());
    let mut all = u;
    all.extend(d);
    all.extend_from_slice(&outs[n * n + n..]);
    b.finish(&all).operation_count()
}

/// Three pseudo-random input vectors `[x; r; p; t; extra]` for `layout` (unit quaternions kept unit,
/// parameters in [0.5, 1.5], `extra` further inputs in [-1, 1]): where two forms of one function are
/// compared.
fn sample_points(eom: &Eom, layout: &Layout, extra: usize) -> Vec<Vec<f64>> {
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let (nx, nr, np) = (layout.n_states(), layout.n_inputs(), layout.n_parameters());
    (0..3)
        .map(|_| {
            let mut input: Vec<f64> = (0..nx + nr).map(|_| 2.0 * next() - 1.0).collect();
            for g in eom.unit_quaternions() {
                let norm = g.iter().map(|&k| input[k] * input[k]).sum::<f64>().sqrt().max(1e-3);
                g.iter().for_each(|&k| input[k] /= norm);
            }
            input.extend((0..np).map(|_| 0.5 + next()));
            input.push(0.3);
            input.extend((0..extra).map(|_| 2.0 * next() - 1.0));
            input
        })
        .collect()
}

/// Whether `a` and `b` agree to 1e-9 of the largest of `a`.
fn close_to(a: &[f64], b: &[f64]) -> bool {
    let scale = a.iter().fold(1.0f64, |s, v| s.max(v.abs()));
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-9 * scale)
}

/// Whether two tapes over `layout` (and as many further inputs) agree at three pseudo-random points:
/// the recursion is taken only where it is the same function.
pub(crate) fn agree(a: &Tape, b: &Tape, eom: &Eom, layout: &Layout) -> bool {
    if a.n_inputs() != b.n_inputs() || a.n_outputs() != b.n_outputs() {
        return false;
    }
    let extra = a.n_inputs().saturating_sub(layout.n_compiled_inputs());
    let (mut wa, mut wb) = (a.workspace::<f64>(), b.workspace::<f64>());
    let (mut oa, mut ob) = (vec![0.0; a.n_outputs()], vec![0.0; b.n_outputs()]);
    sample_points(eom, layout, extra).iter().all(|input| {
        a.eval(&mut wa, input, &mut oa).is_ok() && b.eval(&mut wb, input, &mut ob).is_ok() && close_to(&oa, &ob)
    })
}

/// Whether `tape` (over `layout`) gives the values of the expressions `roots` at the same three points
/// as [`agree`], the expressions evaluated directly rather than compiled.
pub(crate) fn agrees_with(roots: &[crate::symbolic::Expr], tape: &Tape, eom: &Eom, layout: &Layout) -> bool {
    let ev = crate::symbolic::Evaluator::new(roots);
    let Ok(slots) = ev.leaves().iter().map(|l| layout.leaf_slot(l)).collect::<Result<Vec<usize>, Error>>() else {
        return false;
    };
    let mut ws = tape.workspace::<f64>();
    let (mut a, mut b) = (vec![0.0; roots.len()], vec![0.0; tape.n_outputs()]);
    sample_points(eom, layout, 0).iter().all(|input| {
        let leaf_values: Vec<f64> = slots.iter().map(|&s| input[s]).collect();
        ev.eval_leaves(&leaf_values, &mut a).is_ok() && tape.eval(&mut ws, input, &mut b).is_ok() && close_to(&a, &b)
    })
}
