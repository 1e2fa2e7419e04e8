//! Kane's generalized inertia forces by accumulation over the kinematic tree: the recursive structure
//! that makes the method O(n) in vector operations for a chain of n bodies, where the sum over bodies of
//! partial velocities dotted with `m a` is O(n^2) dot products of vectors with O(n) terms each.
//!
//! A point located from a parent point by an offset `c` (fixed in, or moving in, a frame `e`) has the
//! partial velocities of its parent plus those of `d/dt c = c' + w_e x c`; a frame's angular velocity is
//! the sum of its links' terms (the addition theorem). Summing `v_B^r . R_B` over bodies and regrouping
//! by point and by link gives
//!
//! ```text
//! F_r* - F_r(gravity) = sum over points P   (dc'_P/du_r) . R(P)
//!                     + sum over links L     (dw_L/du_r)  . H(L)
//! R(P) = sum of m (a - g) over the bodies located through P            (one vector, in P's frame)
//! H(L) = sum of c_P x R(P) and of I alpha + w x I w over what L carries (one vector, in L's frame)
//! ```
//!
//! Both sums are formed once, from the leaves up: `R(P) = mu_P a_P + D_P` with `mu_P` the mass located
//! through `P` and `D_P` the children's accelerations relative to `P`, each turned into `P`'s frame by
//! one direction-cosine matrix; `H(L)` takes its child links' sums the same way. Accelerations are
//! propagated outward once, in each point's own frame (`a_P = R a_parent + (d^2/dt^2 c)_N`), starting
//! from `-g` at the fixed points, so gravity costs nothing. No vector is turned back into a frame it came
//! from (the parent's acceleration enters `R(P)` as `mu_P a_P`, not rotated down and up again), so no
//! `cos^2 + sin^2` is left to simplify: the cart-pole's `m_A + m_B` comes out as it is written.
//!
//! This is used by [`super::kane`] where it applies: the mass centers reach, through their parent
//! points, points fixed in the Newtonian frame or with a velocity set in it; the frames met descend from
//! the Newtonian frame; and there are no auxiliary speeds. Elsewhere Kane's equations are formed from
//! the partial velocities of every body ([`super::generalized_effective_forces`]), the chapter's form.

use super::body::Body;
use super::model::{InSpeeds, Model};
use crate::Error;
use crate::kinematics::{Frame, Point, Vector, cross3, mat_vec, partial_velocities};
use crate::symbolic::{Expr, dt_many, linear_decompose};
use std::collections::HashMap;

type V3 = [Expr; 3];

fn zero3() -> V3 {
    [Expr::zero(), Expr::zero(), Expr::zero()]
}

fn add3(a: &V3, b: &V3) -> V3 {
    std::array::from_fn(|i| &a[i] + &b[i])
}

fn dot3(a: &V3, b: &V3) -> Expr {
    let parts: Vec<Expr> = (0..3).filter(|&i| !a[i].is_zero() && !b[i].is_zero()).map(|i| &a[i] * &b[i]).collect();
    Expr::sum(&parts)
}

/// Components in `to` of the vector with components `v` in `from`.
fn turn(to: &Frame, from: &Frame, v: &V3) -> Result<V3, Error> {
    if to == from || v.iter().all(Expr::is_zero) {
        return Ok(v.clone());
    }
    Ok(mat_vec(&*to.dcm_shared(from)?, v))
}

/// The deepest frame among a vector's terms (the one its components are best written in), the first
/// of equally deep ones.
fn deepest_frame(v: &Vector) -> Option<&Frame> {
    let mut best: Option<(usize, &Frame)> = None;
    for (f, _) in v.terms() {
        let depth = f.lineage().len();
        if best.is_none_or(|(d, _)| depth > d) {
            best = Some((depth, f));
        }
    }
    best.map(|(_, f)| f)
}

/// Components of `v` in `frame`, in trigonometric normal form where a term had to be turned: a link's
/// angular velocity given in its parent (`q' a` about a skew axis `a`) comes out as `q' a` again, not as
/// `q' R(q) a` whose `q` cancels only with `sin^2 + cos^2 = 1`.
pub(crate) fn components(v: &Vector, frame: &Frame) -> Result<V3, Error> {
    let c = v.components_in(frame)?;
    if v.terms().iter().all(|(f, _)| f == frame) {
        return Ok(c);
    }
    let mut out = zero3();
    for i in 0..3 {
        // Without a sine or cosine there is nothing for the normal form to cancel, only products to
        // multiply out: a free joint's quaternion rotations, three deep, expanded past 200,000 terms.
        out[i] = if has_trig(&c[i]) { c[i].trig_reduce()? } else { c[i].clone() };
    }
    Ok(out)
}

/// True when `e` holds a sine or a cosine.
fn has_trig(e: &Expr) -> bool {
    let mut found = false;
    crate::symbolic::postorder(&[e], |x| {
        found |=
            matches!(x.node(), crate::symbolic::Node::Fun(crate::symbolic::Func::Sin | crate::symbolic::Func::Cos, _));
        !found
    });
    found
}

/// Sums per component.
#[derive(Default)]
struct Parts3([Vec<Expr>; 3]);

impl Parts3 {
    fn push(&mut self, v: &V3) {
        for i in 0..3 {
            if !v[i].is_zero() {
                self.0[i].push(v[i].clone());
            }
        }
    }
    fn sum(&self) -> V3 {
        std::array::from_fn(|i| Expr::sum(&self.0[i]))
    }
}

/// The partial derivatives of `v` (linear in the speeds) with respect to each speed: `(r, dv/du_r)`.
fn partials3(v: &V3, speeds: &[Expr], speed_index: &HashMap<u64, usize>) -> Result<Vec<(usize, V3)>, Error> {
    if v.iter().all(Expr::is_zero) {
        return Ok(Vec::new());
    }
    // Only the speeds `v` holds: decomposing a link's few terms against every speed of the model made
    // n independent joints quadratic.
    let mut held: Vec<usize> =
        crate::symbolic::free_symbols_many(v).iter().filter_map(|l| speed_index.get(&l.id()).copied()).collect();
    held.sort_unstable();
    held.dedup();
    let vars: Vec<Expr> = held.iter().map(|&r| speeds[r].clone()).collect();
    let (_, coeffs) = linear_decompose(v, &vars)?;
    Ok(held
        .iter()
        .enumerate()
        .map(|(k, &r)| (r, [coeffs[0][k].clone(), coeffs[1][k].clone(), coeffs[2][k].clone()]))
        .filter(|(_, c)| !c.iter().all(Expr::is_zero))
        .collect())
}

struct FrameNode {
    frame: Frame,
    parent: Option<usize>,
    /// Angular velocity and acceleration in the Newtonian frame, in this frame's components.
    w: V3,
    alpha: V3,
    /// `(r, dw_link/du_r)` in this frame.
    partials: Vec<(usize, V3)>,
    /// Moments gathered here (`c x R` of points whose offsets are in this frame, bodies' `I alpha + w x I w`),
    /// and the child links' sums, in this frame.
    h: Parts3,
}

enum Origin {
    /// Located from a parent point (by index) by an offset with these components in the point's frame.
    Offset { parent: usize, c: V3, partials: Vec<(usize, V3)> },
    /// Velocity given in the Newtonian frame (zero for a fixed point): its partial velocities.
    Root { partials: Vec<Vector> },
}

struct PointNode {
    origin: Origin,
    /// Index of the frame the point's vectors are written in.
    frame: usize,
    /// `(d^2/dt^2 c)_N`, and the acceleration minus gravity, in that frame.
    delta: V3,
    accel: V3,
    masses: Vec<Expr>,
    /// Children's masses and relative accelerations (`mu_C delta_C + D_C`, turned into this frame).
    mu: Vec<Expr>,
    d: Parts3,
}

struct Tree<'a> {
    newtonian: Frame,
    speeds: &'a [Expr],
    /// Each speed's index by its expression's id.
    speed_index: HashMap<u64, usize>,
    in_u: InSpeeds,
    gravity: V3,
    frames: Vec<FrameNode>,
    frame_index: HashMap<u64, usize>,
    points: Vec<PointNode>,
    point_index: HashMap<u64, usize>,
}

/// Why the tree does not apply (the caller falls back to the body-by-body form).
struct NotATree;

impl<'a> Tree<'a> {
    fn in_u3(&self, frame: &Frame, v: &V3) -> Result<V3, Error> {
        if self.in_u.is_identity() || v.iter().all(Expr::is_zero) {
            return Ok(v.clone());
        }
        self.in_u.apply(&Vector::new(frame, v.clone()))?.components_in(frame)
    }

    /// The index of `f`, adding it and its ancestors down from the Newtonian frame.
    fn frame(&mut self, f: &Frame) -> Result<Result<usize, NotATree>, Error> {
        if let Some(&i) = self.frame_index.get(&f.id()) {
            return Ok(Ok(i));
        }
        let lineage = f.lineage();
        let Some(top) = lineage.iter().position(|g| g == &self.newtonian) else {
            return Ok(Err(NotATree));
        };
        let mut parent = 0;
        for g in lineage[..top].iter().rev() {
            if let Some(&i) = self.frame_index.get(&g.id()) {
                parent = i;
                continue;
            }
            let p = &self.frames[parent];
            let link = g.link_ang_vel().unwrap_or_default();
            let w_rel = components(&self.in_u.apply(&link)?, g)?;
            let w = add3(&turn(g, &p.frame, &p.w)?, &w_rel);
            let w_rel_dot = self.in_u3(g, &dt_many(&w_rel).try_into().expect("three"))?;
            let alpha = add3(&add3(&turn(g, &p.frame, &p.alpha)?, &w_rel_dot), &cross3(&w, &w_rel));
            let partials = partials3(&w_rel, self.speeds, &self.speed_index)?;
            self.frames.push(FrameNode {
                frame: g.clone(),
                parent: Some(parent),
                w,
                alpha,
                partials,
                h: Parts3::default(),
            });
            parent = self.frames.len() - 1;
            self.frame_index.insert(g.id(), parent);
        }
        Ok(Ok(parent))
    }

    /// The index of the deepest frame among a vector's terms (the Newtonian frame's for a zero vector).
    fn deepest(&mut self, v: &Vector) -> Result<Result<usize, NotATree>, Error> {
        match deepest_frame(v) {
            Some(f) => self.frame(&f.clone()),
            None => Ok(Ok(0)),
        }
    }

    /// The index of point `p`, adding it and the points it is located from.
    fn point(&mut self, p: &Point) -> Result<Result<usize, NotATree>, Error> {
        if let Some(&i) = self.point_index.get(&p.id()) {
            return Ok(Ok(i));
        }
        self.place_point(p).map_err(|e| e.deriving(|| format!("the velocity and acceleration of point `{}`", p.name())))
    }

    fn place_point(&mut self, p: &Point) -> Result<Result<usize, NotATree>, Error> {
        let n = self.newtonian.clone();
        let node = if let Some(v) = p.explicit_vel(&n).cloned() {
            let v = self.in_u.apply(&v)?;
            let e = match self.deepest(&v)? {
                Ok(e) => e,
                Err(x) => return Ok(Err(x)),
            };
            let ef = self.frames[e].frame.clone();
            let a = components(&self.in_u.apply(&v.dt(&n)?)?, &ef)?;
            let g = Vector::new(&n, self.gravity.clone()).components_in(&ef)?;
            let accel = std::array::from_fn(|i| &a[i] - &g[i]);
            let partials = partial_velocities(&v, self.speeds, &n)?;
            PointNode::new(Origin::Root { partials }, e, zero3(), accel)
        } else if p.is_fixed_in(&n) {
            let accel = self.gravity.clone().map(|g| -g);
            PointNode::new(Origin::Root { partials: Vec::new() }, 0, zero3(), accel)
        } else if let Some((parent, offset)) = p.parent() {
            let (parent, offset) = (parent.clone(), offset.clone());
            let pi = match self.point(&parent)? {
                Ok(i) => i,
                Err(x) => return Ok(Err(x)),
            };
            let e = if offset.is_zero() {
                self.points[pi].frame
            } else {
                match self.deepest(&offset)? {
                    Ok(e) => e,
                    Err(x) => return Ok(Err(x)),
                }
            };
            let ef = self.frames[e].frame.clone();
            let c = components(&offset, &ef)?;
            let cdot = self.in_u3(&ef, &dt_many(&c).try_into().expect("three"))?;
            let cddot = self.in_u3(&ef, &dt_many(&cdot).try_into().expect("three"))?;
            let (w, alpha) = (&self.frames[e].w, &self.frames[e].alpha);
            let coriolis = cross3(w, &cdot).map(|x| x * 2);
            let delta = add3(&add3(&cddot, &coriolis), &add3(&cross3(alpha, &c), &cross3(w, &cross3(w, &c))));
            let pf = self.frames[self.points[pi].frame].frame.clone();
            let accel = add3(&turn(&ef, &pf, &self.points[pi].accel)?, &delta);
            let partials = partials3(&cdot, self.speeds, &self.speed_index)?;
            PointNode::new(Origin::Offset { parent: pi, c, partials }, e, delta, accel)
        } else {
            return Err(Error::VelocityUnknown { point: p.name().into(), frame: n.name().into() });
        };
        self.points.push(node);
        let i = self.points.len() - 1;
        self.point_index.insert(p.id(), i);
        Ok(Ok(i))
    }
}

impl PointNode {
    fn new(origin: Origin, frame: usize, delta: V3, accel: V3) -> PointNode {
        PointNode { origin, frame, delta, accel, masses: Vec::new(), mu: Vec::new(), d: Parts3::default() }
    }
}

/// `F_r* - F_r(gravity)` for every speed (Kane's sign: the effective forces `m a`), or `None` where the
/// model is not a tree this applies to (see the module's text).
///
/// # Errors
/// Kinematics errors of the model (frames not connected, a point with no velocity).
pub(crate) fn inertia_minus_gravity(model: &Model) -> Result<Option<Vec<Expr>>, Error> {
    if !model.auxiliary_speeds().is_empty() {
        return Ok(None);
    }
    let n = model.newtonian().clone();
    let gravity = match model.gravity() {
        Some(g) => g.components_in(&n)?,
        None => zero3(),
    };
    let root = FrameNode {
        frame: n.clone(),
        parent: None,
        w: zero3(),
        alpha: zero3(),
        partials: Vec::new(),
        h: Parts3::default(),
    };
    let mut t = Tree {
        newtonian: n.clone(),
        speeds: model.speeds(),
        speed_index: model.speeds().iter().enumerate().map(|(i, u)| (u.id(), i)).collect(),
        in_u: model.in_speeds(),
        gravity,
        frames: vec![root],
        frame_index: HashMap::from([(n.id(), 0)]),
        points: Vec::new(),
        point_index: HashMap::new(),
    };
    // Forward: every mass center and what it is located from; every body frame.
    let mut rigid = Vec::new();
    for b in model.bodies() {
        let Ok(p) = t.point(b.mass_center())? else { return Ok(None) };
        t.points[p].masses.push(b.mass().clone());
        if let Body::Rigid(rb) = b {
            let Ok(f) = t.frame(&rb.frame)? else { return Ok(None) };
            rigid.push((f, rb.inertia.clone()));
        }
    }
    for (f, inertia) in rigid {
        let node = &t.frames[f];
        let fr = node.frame.clone();
        let im = body_inertia(&inertia, &fr)?;
        let (iw, ia) = (mat_vec(&im, &node.w), mat_vec(&im, &node.alpha));
        let torque = add3(&ia, &cross3(&node.w, &iw));
        t.frames[f].h.push(&torque);
    }
    let mut out: Vec<Vec<Expr>> = vec![Vec::new(); t.speeds.len()];
    // Backward over points: R(P) = mu_P a_P + D_P; its share of the generalized forces and of the moments.
    for i in (0..t.points.len()).rev() {
        let node = &t.points[i];
        let mut masses = node.masses.clone();
        masses.extend(node.mu.iter().cloned());
        let mu = Expr::sum(&masses);
        let d = node.d.sum();
        let r: V3 = std::array::from_fn(|k| &(&mu * &node.accel[k]) + &d[k]);
        let ef = t.frames[node.frame].frame.clone();
        match &node.origin {
            Origin::Root { partials } => {
                let rv = Vector::new(&ef, r.clone());
                for (k, pv) in partials.iter().enumerate() {
                    if !pv.is_zero() {
                        out[k].push(pv.dot(&rv)?);
                    }
                }
            }
            Origin::Offset { parent, c, partials } => {
                for (k, p) in partials {
                    out[*k].push(dot3(p, &r));
                }
                let moment = cross3(c, &r);
                let frame = node.frame;
                let parent = *parent;
                let relative: V3 = std::array::from_fn(|k| &(&mu * &node.delta[k]) + &d[k]);
                t.frames[frame].h.push(&moment);
                let pf = t.frames[t.points[parent].frame].frame.clone();
                let up = turn(&pf, &ef, &relative)?;
                let parent_node = &mut t.points[parent];
                parent_node.mu.push(mu);
                parent_node.d.push(&up);
            }
        }
    }
    // Backward over frames: H(L) gathers its child links' sums; its share of the generalized forces.
    for i in (1..t.frames.len()).rev() {
        let h = t.frames[i].h.sum();
        for (k, p) in &t.frames[i].partials {
            out[*k].push(dot3(p, &h));
        }
        let parent = t.frames[i].parent.expect("below the Newtonian frame");
        let up = turn(&t.frames[parent].frame, &t.frames[i].frame, &h)?;
        t.frames[parent].h.push(&up);
    }
    Ok(Some(out.iter().map(Expr::sum).collect()))
}

/// The kinetic energy in the coordinate rates, gathered over the same tree (Lagrange's, where it
/// applies; `None` elsewhere). With `delta_C = (d/dt c_C)_N` the velocity of point `C` relative to its
/// parent `P`, `mu_C` the mass located through `C`, `L_C = sum m_B (v_B - v_C)` and
/// `S_C = sum m_B |v_B - v_C|^2` over those bodies,
///
/// ```text
/// L_P = sum over children C of (L_C + mu_C delta_C)          (turned into P's frame)
/// S_P = sum over children C of (S_C + 2 delta_C . L_C + mu_C |delta_C|^2)
/// 2 T = sum over roots O of (mu_O |v_O|^2 + 2 v_O . L_O + S_O)  +  sum over bodies of w . I w
/// ```
///
/// so that no body's velocity in the Newtonian frame is ever formed (it has as many terms as the body
/// is deep, and `|v|^2` as many squared). The chapter's `T` of the cart-pole comes out term for term.
///
/// # Errors
/// Kinematics errors of the model.
pub(crate) fn kinetic_energy_in_rates(model: &Model) -> Result<Option<Expr>, Error> {
    let n = model.newtonian().clone();
    let mut e = Energy {
        to_rates: model.speeds_to_rates(),
        frames: vec![(n.clone(), zero3())],
        frame_index: HashMap::from([(n.id(), 0)]),
        points: Vec::new(),
        point_index: HashMap::new(),
        newtonian: n,
    };
    let mut two_t: Vec<Expr> = Vec::new();
    for b in model.bodies() {
        let Some(i) = e.point(b.mass_center())? else { return Ok(None) };
        e.points[i].masses.push(b.mass().clone());
        if let Body::Rigid(rb) = b {
            let Some(f) = e.frame(&rb.frame)? else { return Ok(None) };
            let (fr, w) = e.frames[f].clone();
            let im = body_inertia(&rb.inertia, &fr)?;
            two_t.push(dot3(&w, &mat_vec(&im, &w)));
        }
    }
    for i in (0..e.points.len()).rev() {
        let node = &e.points[i];
        let mut masses = node.masses.clone();
        masses.extend(node.mu.iter().cloned());
        let mu = Expr::sum(&masses);
        let l = node.l.sum();
        let delta = node.delta.clone();
        let own_l: V3 = std::array::from_fn(|k| &l[k] + &(&mu * &delta[k]));
        let own_s = Expr::sum(&[Expr::sum(&node.s), dot3(&delta, &l) * 2, &mu * &dot3(&delta, &delta)]);
        match node.parent {
            None => two_t.push(own_s),
            Some(p) => {
                let up = turn(&e.frames[e.points[p].frame].0, &e.frames[node.frame].0, &own_l)?;
                let parent = &mut e.points[p];
                parent.mu.push(mu);
                parent.l.push(&up);
                parent.s.push(own_s);
            }
        }
    }
    Ok(Some(Expr::sum(&two_t) / 2))
}

/// A point of the energy's tree: its frame, parent, velocity relative to the parent (in its frame),
/// the masses at it, and its children's `mu`, `L` (turned into its frame) and `S`.
struct EnergyNode {
    frame: usize,
    parent: Option<usize>,
    delta: V3,
    masses: Vec<Expr>,
    mu: Vec<Expr>,
    l: Parts3,
    s: Vec<Expr>,
}

impl EnergyNode {
    fn new(frame: usize, parent: Option<usize>, delta: V3) -> EnergyNode {
        EnergyNode { frame, parent, delta, masses: Vec::new(), mu: Vec::new(), l: Parts3::default(), s: Vec::new() }
    }
}

struct Energy {
    newtonian: Frame,
    to_rates: Vec<(Expr, Expr)>,
    /// Each frame with its angular velocity in N, in its own components.
    frames: Vec<(Frame, V3)>,
    frame_index: HashMap<u64, usize>,
    points: Vec<EnergyNode>,
    point_index: HashMap<u64, usize>,
}

impl Energy {
    fn rates(&self, v: &Vector) -> Vector {
        if self.to_rates.is_empty() { v.clone() } else { v.subs(&self.to_rates) }
    }

    fn frame(&mut self, f: &Frame) -> Result<Option<usize>, Error> {
        if let Some(&i) = self.frame_index.get(&f.id()) {
            return Ok(Some(i));
        }
        let lineage = f.lineage();
        let Some(top) = lineage.iter().position(|g| g == &self.newtonian) else { return Ok(None) };
        let mut parent = 0;
        for g in lineage[..top].iter().rev() {
            if let Some(&i) = self.frame_index.get(&g.id()) {
                parent = i;
                continue;
            }
            let w_rel = components(&self.rates(&g.link_ang_vel().unwrap_or_default()), g)?;
            let w = add3(&turn(g, &self.frames[parent].0, &self.frames[parent].1)?, &w_rel);
            self.frames.push((g.clone(), w));
            parent = self.frames.len() - 1;
            self.frame_index.insert(g.id(), parent);
        }
        Ok(Some(parent))
    }

    /// The index of `p`, placing it and the points it is located from; `None` where the tree does not
    /// apply.
    fn point(&mut self, p: &Point) -> Result<Option<usize>, Error> {
        if let Some(&i) = self.point_index.get(&p.id()) {
            return Ok(Some(i));
        }
        let n = self.newtonian.clone();
        let node = if let Some(v) = p.explicit_vel(&n) {
            let v = self.rates(v);
            let Some(f) = v.terms().first().map(|(f, _)| f.clone()) else {
                return Ok(None);
            };
            let Some(e) = self.frame(&f)? else { return Ok(None) };
            EnergyNode::new(e, None, components(&v, &f)?)
        } else if p.is_fixed_in(&n) {
            EnergyNode::new(0, None, zero3())
        } else if let Some((parent, offset)) = p.parent() {
            let (parent, offset) = (parent.clone(), offset.clone());
            let Some(pi) = self.point(&parent)? else { return Ok(None) };
            let e = match deepest_frame(&offset) {
                None => self.points[pi].frame,
                Some(f) => match self.frame(&f.clone())? {
                    Some(e) => e,
                    None => return Ok(None),
                },
            };
            let ef = self.frames[e].0.clone();
            let c = components(&offset, &ef)?;
            let cdot: V3 = dt_many(&c).try_into().expect("three");
            let cdot = components(&self.rates(&Vector::new(&ef, cdot)), &ef)?;
            let delta = add3(&cdot, &cross3(&self.frames[e].1, &c));
            EnergyNode::new(e, Some(pi), delta)
        } else {
            return Err(Error::VelocityUnknown { point: p.name().into(), frame: n.name().into() });
        };
        self.points.push(node);
        let i = self.points.len() - 1;
        self.point_index.insert(p.id(), i);
        Ok(Some(i))
    }
}

/// A body's central inertia as a matrix in its frame (in trigonometric normal form where it was given
/// in another frame fixed in the body).
fn body_inertia(inertia: &crate::kinematics::Dyadic, frame: &Frame) -> Result<crate::kinematics::Mat3, Error> {
    let mut im = inertia.to_matrix(frame)?;
    if inertia.terms().iter().any(|(a, b, _)| a != frame || b != frame) {
        for e in im.iter_mut() {
            *e = e.trig_reduce()?;
        }
    }
    Ok(im)
}

/// Gravity's potential `-g . sum m_B r_B` (positions from the model's origin) over the tree of parent
/// points: with `M_P = sum m_B (r_B - r_P)` the first moment about `P` of the bodies located through it,
/// `M_P = sum over children C of (M_C + mu_C c_C)` turned into `P`'s frame, and at each topmost point
/// `T`, `-g . (M_T + mu_T r_T)`. `None` where the tree does not apply (or there is no gravity).
///
/// # Errors
/// [`Error::NoOrigin`] for gravity without an origin; kinematics errors of the model.
pub(crate) fn gravity_potential(model: &Model) -> Result<Option<Expr>, Error> {
    let Some(g) = model.gravity() else { return Ok(None) };
    let o = model.origin().ok_or(Error::NoOrigin)?;
    let n = model.newtonian().clone();
    let g = g.components_in(&n)?;
    struct Node {
        frame: Frame,
        /// The offset from the parent (in `frame`), or for a topmost point its position from the origin.
        c: V3,
        parent: Option<usize>,
        masses: Vec<Expr>,
        mu: Vec<Expr>,
        m1: Parts3,
    }
    let mut nodes: Vec<Node> = Vec::new();
    let mut index: HashMap<u64, usize> = HashMap::new();
    for b in model.bodies() {
        // The chain up to a point already placed or to one with no parent.
        let mut chain = Vec::new();
        let mut cur = b.mass_center().clone();
        let mut above = None;
        loop {
            if let Some(&i) = index.get(&cur.id()) {
                above = Some(i);
                break;
            }
            chain.push(cur.clone());
            match cur.parent() {
                Some((p, _)) => cur = p.clone(),
                None => break,
            }
        }
        for p in chain.iter().rev() {
            let node = match (above, p.parent()) {
                (Some(parent), Some((_, offset))) => {
                    let Some(f) = deepest_frame(offset) else {
                        let frame = nodes[parent].frame.clone();
                        nodes.push(Node {
                            frame,
                            c: zero3(),
                            parent: Some(parent),
                            masses: vec![],
                            mu: vec![],
                            m1: Parts3::default(),
                        });
                        above = Some(nodes.len() - 1);
                        index.insert(p.id(), nodes.len() - 1);
                        continue;
                    };
                    let f = f.clone();
                    Node {
                        c: components(offset, &f)?,
                        frame: f,
                        parent: Some(parent),
                        masses: vec![],
                        mu: vec![],
                        m1: Parts3::default(),
                    }
                }
                _ => {
                    let r = p.pos_from(o)?.components_in(&n)?;
                    Node { frame: n.clone(), c: r, parent: None, masses: vec![], mu: vec![], m1: Parts3::default() }
                }
            };
            nodes.push(node);
            above = Some(nodes.len() - 1);
            index.insert(p.id(), nodes.len() - 1);
        }
        let i = above.expect("a body's mass center is placed");
        nodes[i].masses.push(b.mass().clone());
    }
    let mut parts = Vec::new();
    for i in (0..nodes.len()).rev() {
        let node = &nodes[i];
        let mut masses = node.masses.clone();
        masses.extend(node.mu.iter().cloned());
        let mu = Expr::sum(&masses);
        let m1 = node.m1.sum();
        let own: V3 = std::array::from_fn(|k| &m1[k] + &(&mu * &node.c[k]));
        match node.parent {
            None => parts.push(-dot3(&g, &own)),
            Some(p) => {
                let up = turn(&nodes[p].frame, &node.frame, &own)?;
                let parent = &mut nodes[p];
                parent.mu.push(mu);
                parent.m1.push(&up);
            }
        }
    }
    Ok(Some(Expr::sum(&parts)))
}
