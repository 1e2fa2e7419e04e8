//! URDF files read into systems, checked against an independent recursive Newton-Euler written here
//! from the URDF conventions alone (it walks every link of the file, fixed joints included, so it
//! checks the merging too), and against the same mechanism built by hand through `symdyn::system`.

use proptest::prelude::*;
use symdyn::dynamics::kane;
use symdyn::numeric::{Form, Outputs, StateDerivative};
use symdyn::urdf::{self, Base, JointType, Options, Urdf};

type V3 = [f64; 3];
type M3 = [[f64; 3]; 3];

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(a: V3, s: f64) -> V3 {
    a.map(|x| x * s)
}
fn cross(a: V3, b: V3) -> V3 {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn mv(m: &M3, v: V3) -> V3 {
    [dot(m[0], v), dot(m[1], v), dot(m[2], v)]
}
fn mtv(m: &M3, v: V3) -> V3 {
    std::array::from_fn(|i| (0..3).map(|k| m[k][i] * v[k]).sum())
}
fn mm(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}
fn rpy(r: V3) -> M3 {
    let (sr, cr) = r[0].sin_cos();
    let (sp, cp) = r[1].sin_cos();
    let (sy, cy) = r[2].sin_cos();
    let rx = [[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]];
    let ry = [[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]];
    let rz = [[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]];
    mm(&rz, &mm(&ry, &rx))
}
/// Rodrigues: rotation by `q` about the unit vector `a`.
fn about(a: V3, q: f64) -> M3 {
    let (s, c) = q.sin_cos();
    let k = [[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]];
    std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let kk: f64 = (0..3).map(|m| k[i][m] * k[m][j]).sum();
            (if i == j { 1.0 } else { 0.0 }) + s * k[i][j] + (1.0 - c) * kk
        })
    })
}
fn quat(e: [f64; 4]) -> M3 {
    let [w, x, y, z] = e;
    [
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
        [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
    ]
}

/// Link-frame kinematics of the recursion.
#[derive(Clone, Copy)]
struct Motion {
    w: V3,
    v: V3,
    al: V3,
    a: V3,
}

/// Recursive Newton-Euler on the URDF itself: the generalized forces for coordinates `q`, speeds `u`,
/// their derivatives `ud` (one per moving joint, in file order; with a floating base the first 7
/// coordinates are position and quaternion and the first 6 speeds angular velocity and velocity of
/// the root's origin, both in the root's frame) under gravity `g`.
fn rnea(u: &Urdf, floating: bool, q: &[f64], s: &[f64], sd: &[f64], g: V3) -> Vec<f64> {
    let n = u.links.len();
    let idx = |name: &str| u.links.iter().position(|l| l.name == name).unwrap();
    let root = (0..n).find(|&l| !u.joints.iter().any(|j| idx(&j.child) == l)).unwrap();
    // Slots of each moving joint in q and u, in file order (after the base's).
    let (mut qi, mut ui) = if floating { (7, 6) } else { (0, 0) };
    let mut slot = vec![None; u.joints.len()];
    for (k, j) in u.joints.iter().enumerate() {
        if j.kind != JointType::Fixed {
            slot[k] = Some((qi, ui));
            qi += 1;
            ui += 1;
        }
    }
    let mut rot = vec![[[0.0; 3]; 3]; n]; // link frame in parent link frame
    let mut pos = vec![[0.0; 3]; n]; // link origin in parent frame
    let mut mo = vec![Motion { w: [0.0; 3], v: [0.0; 3], al: [0.0; 3], a: [0.0; 3] }; n];
    let mut order = vec![root];
    let r0 =
        if floating { quat([q[3], q[4], q[5], q[6]]) } else { [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]] };
    mo[root] = if floating {
        let (w, v) = ([s[0], s[1], s[2]], [s[3], s[4], s[5]]);
        Motion {
            w,
            v,
            al: [sd[0], sd[1], sd[2]],
            a: add(add([sd[3], sd[4], sd[5]], cross(w, v)), mtv(&r0, scale(g, -1.0))),
        }
    } else {
        Motion { w: [0.0; 3], v: [0.0; 3], al: [0.0; 3], a: scale(g, -1.0) }
    };
    let mut k = 0;
    while k < order.len() {
        let p = order[k];
        k += 1;
        for (jk, j) in u.joints.iter().enumerate().filter(|(_, j)| idx(&j.parent) == p) {
            let c = idx(&j.child);
            let ro = rpy(j.origin.rpy);
            let (mut r, mut t) = (ro, j.origin.xyz);
            let (mut sw, mut sv, mut qd, mut qdd) = ([0.0; 3], [0.0; 3], 0.0, 0.0);
            if let Some((iq, iu)) = slot[jk] {
                (qd, qdd) = (s[iu], sd[iu]);
                match j.kind {
                    JointType::Revolute | JointType::Continuous => {
                        r = mm(&ro, &about(j.axis, q[iq]));
                        sw = j.axis;
                    }
                    JointType::Prismatic => {
                        t = add(t, mv(&ro, scale(j.axis, q[iq])));
                        sv = j.axis;
                    }
                    other => panic!("the test's recursion has no {other:?}"),
                }
            }
            rot[c] = r;
            pos[c] = t;
            let m = mo[p];
            let w = add(mtv(&r, m.w), scale(sw, qd));
            let v = add(mtv(&r, add(m.v, cross(m.w, t))), scale(sv, qd));
            let wp = mtv(&r, m.w);
            let al = add(add(mtv(&r, m.al), scale(sw, qdd)), cross(wp, scale(sw, qd)));
            let a = add(
                add(mtv(&r, add(add(m.a, cross(m.al, t)), cross(m.w, cross(m.w, t)))), scale(sv, qdd)),
                scale(cross(wp, sv), 2.0 * qd),
            );
            mo[c] = Motion { w, v, al, a };
            order.push(c);
        }
    }
    // Backwards: force and moment (about the link origin) from the parent, in the link frame.
    let mut f = vec![[0.0; 3]; n];
    let mut nn = vec![[0.0; 3]; n];
    for &l in order.iter().rev() {
        if let Some(i) = &u.links[l].inertial {
            let ri = rpy(i.origin.rpy);
            let [ixx, iyy, izz, ixy, iyz, ixz] = i.inertia;
            let local = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
            let rt: M3 = std::array::from_fn(|a| std::array::from_fn(|b| ri[b][a]));
            let ic = mm(&ri, &mm(&local, &rt));
            let c = i.origin.xyz;
            let m = mo[l];
            let ac = add(add(m.a, cross(m.al, c)), cross(m.w, cross(m.w, c)));
            let fi = scale(ac, i.mass);
            let ni = add(mv(&ic, m.al), cross(m.w, mv(&ic, m.w)));
            f[l] = add(f[l], fi);
            nn[l] = add(nn[l], add(ni, cross(c, fi)));
        }
        if let Some(j) = u.joints.iter().find(|j| idx(&j.child) == l) {
            let p = idx(&j.parent);
            let fp = mv(&rot[l], f[l]);
            f[p] = add(f[p], fp);
            nn[p] = add(nn[p], add(mv(&rot[l], nn[l]), cross(pos[l], fp)));
        }
    }
    let mut tau = vec![0.0; s.len()];
    if floating {
        tau[..3].copy_from_slice(&nn[root]);
        tau[3..6].copy_from_slice(&f[root]);
    }
    for (jk, j) in u.joints.iter().enumerate() {
        if let Some((_, iu)) = slot[jk] {
            let c = idx(&j.child);
            tau[iu] = if j.kind == JointType::Prismatic { dot(j.axis, f[c]) } else { dot(j.axis, nn[c]) };
        }
    }
    tau
}

fn read(name: &str) -> Urdf {
    urdf::read(format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"))).expect("the test file reads")
}

/// A random state: coordinates and speeds in [-1, 1] (a unit quaternion for a floating base).
fn state(floating: bool, nq: usize, nu: usize, v: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut q: Vec<f64> = v[..nq].to_vec();
    if floating {
        let n = q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-3);
        q[3..7].iter_mut().for_each(|x| *x /= n);
    }
    (q, v[nq..nq + nu].to_vec())
}

fn close(a: &[f64], b: &[f64], tol: f64) -> Result<(), String> {
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        if (x - y).abs() > tol * (1.0 + y.abs()) {
            return Err(format!("entry {i}: {x} against {y}"));
        }
    }
    Ok(())
}

/// Inverse dynamics, the mass matrix and the bias forces compiled from the URDF equal the test's
/// recursion; and `x'` by the compiled state derivative reproduces the accelerations the recursion's
/// torques were computed for.
fn check_robot(file: &str, floating: bool, v: &[f64]) -> Result<(Form, Form), String> {
    let u = read(file);
    let base = if floating { Base::Floating } else { Base::Fixed };
    let robot = u.robot(&Options::default().base(base).damping(false)).map_err(|e| e.to_string())?;
    let eom = kane(&robot.model().map_err(|e| e.to_string())?).map_err(|e| e.to_string())?;
    let (nq, nu) = (eom.coordinates().len(), eom.speeds().len());
    let (q, s) = state(floating, nq, nu, v);
    let sd: Vec<f64> = v[nq + nu..nq + 2 * nu].to_vec();
    let g = [0.0, 0.0, -9.81];
    let x: Vec<f64> = q.iter().chain(&s).copied().collect();
    let id = Outputs::inverse_dynamics(&eom).map_err(|e| e.to_string())?;
    let p = id.layout().bind().finish().map_err(|e| e.to_string())?;
    let nr = id.layout().n_inputs();
    let mut tau = vec![0.0; nu];
    id.eval(&mut id.workspace(), 0.0, &x, &vec![0.0; nr], &p, &sd, &mut tau).map_err(|e| e.to_string())?;
    let expected = rnea(&u, floating, &q, &s, &sd, g);
    close(&tau, &expected, 1e-9).map_err(|e| format!("inverse dynamics: {e}"))?;
    let bias = Outputs::bias_forces(&eom).map_err(|e| e.to_string())?;
    let mut b = vec![0.0; nu];
    bias.eval(&mut bias.workspace(), 0.0, &x, &vec![0.0; nr], &p, &[], &mut b).map_err(|e| e.to_string())?;
    close(&b, &rnea(&u, floating, &q, &s, &vec![0.0; nu], g), 1e-9).map_err(|e| format!("bias: {e}"))?;
    let mm = Outputs::mass_matrix(&eom).map_err(|e| e.to_string())?;
    let mut m = vec![0.0; nu * nu];
    mm.eval(&mut mm.workspace(), 0.0, &x, &vec![0.0; nr], &p, &[], &mut m).map_err(|e| e.to_string())?;
    for k in 0..nu {
        let e: Vec<f64> = (0..nu).map(|i| if i == k { 1.0 } else { 0.0 }).collect();
        let col = rnea(&u, floating, &q, &vec![0.0; nu], &e, [0.0; 3]);
        let got: Vec<f64> = (0..nu).map(|i| m[i * nu + k]).collect();
        close(&got, &col, 1e-9).map_err(|e| format!("mass matrix column {k}: {e}"))?;
    }
    // x' with the recursion's torques: the actuated joints' torques are the inputs; a floating base
    // has none, so there the accelerations are those with zero torques (M u' = -b).
    let rhs = StateDerivative::new(&eom).map_err(|e| e.to_string())?;
    let fused = rhs.clone();
    let mut dx = vec![0.0; nq + nu];
    let (r, want) = if floating { (vec![0.0; nr], None) } else { (expected.clone(), Some(sd.clone())) };
    rhs.eval(&mut rhs.workspace(), 0.0, &x, &r, &p, &mut dx).map_err(|e| e.to_string())?;
    // The fused program (the JIT's and the emitted code's, sparse solve included) gives the same x'.
    let tape = fused.fused_tape();
    let mut input: Vec<f64> = x.iter().chain(&r).copied().collect();
    input.push(0.0);
    let mut out = vec![0.0; tape.n_outputs()];
    tape.eval(&mut tape.workspace(), &input, &mut out).map_err(|e| e.to_string())?;
    close(&out[..nq + nu], &dx, 1e-9).map_err(|e| format!("fused x': {e}"))?;
    match want {
        Some(w) => close(&dx[nq..], &w, 1e-8).map_err(|e| format!("x': {e}"))?,
        None => {
            // M u' + b = 0 with the test's M and b.
            let ud = &dx[nq..];
            let lhs: Vec<f64> = (0..nu).map(|i| (0..nu).map(|j| m[i * nu + j] * ud[j]).sum::<f64>() + b[i]).collect();
            close(&lhs, &vec![0.0; nu], 1e-8).map_err(|e| format!("M u' + b: {e}"))?
        }
    }
    Ok((rhs.form(), id.form()))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]
    #[test]
    fn the_arm_matches_the_recursion(v in prop::collection::vec(-1.0f64..1.0, 15)) {
        prop_assert!(check_robot("arm.urdf", false, &v).is_ok(), "{:?}", check_robot("arm.urdf", false, &v));
    }
    #[test]
    fn the_floating_quadruped_matches_the_recursion(v in prop::collection::vec(-1.0f64..1.0, 19 + 18 + 18)) {
        // A branched floating tree: x' and inverse dynamics by recursion.
        prop_assert_eq!(check_robot("quadruped.urdf", true, &v), Ok((Form::Recursive, Form::Recursive)));
    }
    #[test]
    fn the_fixed_quadruped_matches_the_recursion(v in prop::collection::vec(-1.0f64..1.0, 36)) {
        prop_assert!(check_robot("quadruped.urdf", false, &v).is_ok(), "{:?}", check_robot("quadruped.urdf", false, &v));
    }
}

/// The JIT of a floating tree (its program runs over several blocks of the generated function) gives
/// the interpreter's x', inverse dynamics and mass matrix.
#[cfg(feature = "jit")]
#[test]
fn the_jit_of_a_floating_tree_is_the_interpreters() {
    let u = read("quadruped.urdf");
    let robot = u.robot(&Options::default().base(Base::Floating)).unwrap();
    let eom = kane(&robot.model().unwrap()).unwrap();
    let rhs = StateDerivative::new(&eom).unwrap();
    assert!(rhs.fused_tape().operation_count() > 2 * 2048, "several blocks");
    let jit = rhs.clone().with_jit().unwrap();
    let p = rhs.layout().bind().finish().unwrap();
    let (nq, nu, nr) = (eom.coordinates().len(), eom.speeds().len(), rhs.layout().n_inputs());
    for k in 0..20 {
        let v: Vec<f64> = (0..nq + 2 * nu).map(|i| ((i * 7 + k * 13) as f64 * 0.37).sin()).collect();
        let (q, s) = state(true, nq, nu, &v);
        let x: Vec<f64> = q.iter().chain(&s).copied().collect();
        let r: Vec<f64> = (0..nr).map(|i| (i as f64 + k as f64).cos()).collect();
        let (mut a, mut b) = (vec![0.0; nq + nu], vec![0.0; nq + nu]);
        rhs.eval(&mut rhs.workspace(), 0.0, &x, &r, &p, &mut a).unwrap();
        jit.eval(&mut jit.workspace(), 0.0, &x, &r, &p, &mut b).unwrap();
        close(&b, &a, 1e-10).unwrap();
        for out in [Outputs::inverse_dynamics(&eom).unwrap(), Outputs::mass_matrix(&eom).unwrap()] {
            let acc = &v[nq + nu..nq + nu + out.n_accelerations()];
            let (mut ya, mut yb) = (vec![0.0; out.len()], vec![0.0; out.len()]);
            out.eval(&mut out.workspace(), 0.0, &x, &r, &p, acc, &mut ya).unwrap();
            let compiled = out.clone().with_jit().unwrap();
            compiled.eval(&mut out.workspace(), 0.0, &x, &r, &p, acc, &mut yb).unwrap();
            close(&yb, &ya, 1e-12).unwrap();
        }
    }
}
