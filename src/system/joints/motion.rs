//! What a joint adds to a model when it attaches a child: the parent's joint frame and point, the
//! child's joint frame (with its angular velocity written in the joint's speeds), the child's joint
//! point, its body frame and mass centre, the coordinates, the speeds and their definitions.

use super::{Joint, JointFrame, JointKind, JointPoint, JointSpeeds};
use crate::Error;
use crate::kinematics::{AngularVelocity, Frame, Mat3, Orientation, Point, Vector};
use crate::symbolic::{Expr, Symbol, SymbolKind};

/// The direction a joint coordinate's generalized force acts along: a torque between two frames or a
/// force between two points, whose power is the coordinate's rate times the load's measure number.
#[derive(Clone, Debug)]
pub(crate) enum DofAxis {
    /// A rotation of `on` relative to `against` about `axis` (fixed in both).
    Rotation { axis: Vector, on: Frame, against: Frame },
    /// A translation of `at` relative to `from` along `direction`, both fixed in the parent's joint
    /// `frame`.
    Translation { direction: Vector, at: Point, from: Point, frame: Frame },
}

/// Everything a joint that attaches its child makes.
#[derive(Clone, Debug)]
pub(crate) struct Motion {
    pub coordinates: Vec<Symbol>,
    pub speeds: Vec<Symbol>,
    /// `u_r` in the coordinates' rates.
    pub speed_definitions: Vec<Expr>,
    pub parent_frame: Frame,
    pub parent_point: Point,
    pub child_joint_frame: Frame,
    pub child_joint_point: Point,
    pub body_frame: Frame,
    pub mass_center: Point,
    /// One per coordinate: `None` where no single load is conjugate to it (a spherical joint's angles).
    pub axes: Vec<Option<DofAxis>>,
    /// The kinematic equations `q' = N(q) u`, for a joint whose speeds have no definitions in the
    /// rates (a free joint); `None` where `speed_definitions` holds.
    pub kinematics: Option<Vec<Expr>>,
    /// A free joint's quaternion coordinates.
    pub quaternion: Option<[Symbol; 4]>,
}

/// `l / |l|`, refusing the zero vector.
pub(crate) fn unit(l: &[Expr; 3], what: &str) -> Result<[Expr; 3], Error> {
    for (index, e) in l.iter().enumerate() {
        if let Some(v) = e.as_number().map(|n| n.to_f64())
            && !v.is_finite()
        {
            return Err(Error::NonFiniteValue { what: "axis measure numbers", index, value: v });
        }
        if e.is_undefined() {
            return Err(Error::NonFiniteValue { what: "axis measure numbers", index, value: f64::NAN });
        }
    }
    if l.iter().any(Expr::is_time_dependent) {
        return Err(Error::InvalidName { name: what.to_string(), why: "an axis must not change with time" });
    }
    // Numeric measure numbers are scaled by the largest first, so that only direction matters:
    // (0, 0, 1e200) squared to infinity ("the zero vector") and (0, 0, 1e-200) to a subnormal.
    let numbers: Option<Vec<f64>> = l.iter().map(|e| e.as_number().map(|n| n.to_f64())).collect();
    let scaled: [Expr; 3];
    let l = match numbers {
        Some(v) => {
            let big = v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
            if l.iter().all(|e| e.as_number().is_some_and(|n| n.is_exact())) {
                // Exact numbers square without overflow.
                l
            } else if big == 0.0 {
                return Err(Error::ZeroVector { what: what.to_string() });
            } else {
                scaled = std::array::from_fn(|i| {
                    let x = v[i] / big;
                    // The largest becomes exactly one: kept exact, as are zeros.
                    if x == x.trunc() { Expr::int(x as i64) } else { Expr::float(x) }
                });
                &scaled
            }
        }
        None => l,
    };
    let n2 = Expr::sum(&[l[0].powi(2), l[1].powi(2), l[2].powi(2)]).simplify()?;
    if n2.is_zero() || l.iter().all(Expr::is_zero) {
        return Err(Error::ZeroVector { what: what.to_string() });
    }
    if n2.is_one() {
        return Ok(l.clone());
    }
    let inv = n2.powr(-1, 2);
    Ok(std::array::from_fn(|i| (&l[i] * &inv).simplify().unwrap_or_else(|_| &l[i] * &inv)))
}

/// `^J R^B` of the frame whose `x` axis is along `v` (measure numbers in B), by the smallest rotation
/// taking `b_x` onto it: `R = I + [k]x + [k]x^2 / (1 + c)` with `k = b_x x v`, `c = b_x . v`.
pub(crate) fn align_x(v: &[Expr; 3], what: &str) -> Result<Mat3, Error> {
    let v = unit(v, what)?;
    if v[1].is_zero() && v[2].is_zero() && v[0].as_number().is_some_and(|c| c.to_f64() < 0.0) {
        // Opposite to b_x: half a turn about b_z.
        let m1 = -Expr::one();
        return Ok(Mat3::new(
            m1.clone(),
            Expr::zero(),
            Expr::zero(),
            Expr::zero(),
            m1,
            Expr::zero(),
            Expr::zero(),
            Expr::zero(),
            Expr::one(),
        ));
    }
    let (c, k) = (v[0].clone(), [Expr::zero(), -&v[2], v[1].clone()]);
    let skew = Mat3::new(
        Expr::zero(),
        -&k[2],
        k[1].clone(),
        k[2].clone(),
        Expr::zero(),
        -&k[0],
        -&k[1],
        k[0].clone(),
        Expr::zero(),
    );
    let sq = crate::kinematics::frame_mat_mul(&skew, &skew);
    // 1/(1 + c), where c = v_x, is (1 - c)/(v_y^2 + v_z^2) for a unit v; near -x (c close to -1)
    // the second form keeps its digits where 1 + c cancels them (the frame came out not orthonormal).
    let inv = if c.as_number().is_some_and(|n| n.to_f64() < 0.0) {
        (Expr::one() - &c) / (v[1].powi(2) + v[2].powi(2))
    } else {
        (Expr::one() + &c).powi(-1)
    };
    let r = Mat3::from_fn(|i, j| {
        let id = if i == j { Expr::one() } else { Expr::zero() };
        (id + &skew[(i, j)] + &sq[(i, j)] * &inv).simplify().unwrap_or_else(|_| Expr::zero())
    });
    // Row i of ^J R^B is J's i-th unit vector in B: the i-th column of R.
    Ok(r.transpose())
}

/// A point fixed in a body where a joint sits: its mass centre, an offset from it in its frame, or a
/// point the user gave.
///
/// # Errors
/// [`Error::NotFixedInFrame`] for a point the user gave that moves in the body (another body's mass
/// centre): a load on the joint would then act on the wrong body, as sympy refuses too.
pub(crate) fn joint_point(cm: &Point, body: &Frame, jp: &JointPoint, name: String) -> Result<Point, Error> {
    match jp {
        JointPoint::MassCenter => Ok(cm.clone()),
        JointPoint::Offset(o) => Ok(cm.locate(name, Vector::new(body, o.clone()))),
        JointPoint::Point(pt) => {
            let not_fixed = || Error::NotFixedInFrame {
                point: pt.name().into(),
                other: cm.name().into(),
                frame: body.name().into(),
            };
            if pt == cm || (pt.is_fixed_in(body) && cm.is_fixed_in(body)) {
                return Ok(pt.clone());
            }
            let r = pt.pos_from(cm).map_err(|_| not_fixed())?;
            if !r.dt(body)?.is_equivalent(&Vector::zero(), body)? {
                return Err(not_fixed());
            }
            Ok(pt.clone())
        }
    }
}

/// The frame fixed in a body that a joint relates.
pub(crate) fn joint_frame(body: &Frame, f: &JointFrame, name: String) -> Result<Frame, Error> {
    match f {
        JointFrame::Body => Ok(body.clone()),
        JointFrame::Dcm(m) => body.orient(name, Orientation::Dcm(m.clone())),
        JointFrame::AlignX(v) => body.orient(name.clone(), Orientation::Dcm(align_x(v, &name)?)),
    }
}

fn identity() -> Mat3 {
    Mat3::from_fn(|i, j| if i == j { Expr::one() } else { Expr::zero() })
}

/// The joint's coordinates and speeds: the user's, checked, or named from the joint.
fn symbols(joint: &Joint) -> Result<(Vec<Symbol>, Vec<Symbol>), Error> {
    let (nq, dof) = (joint.kind.n_coordinates(), joint.kind.dof());
    let jn = &joint.name;
    let names = |p: &str| -> Vec<String> {
        if dof == 1 { vec![format!("{p}_{jn}")] } else { (0..dof).map(|i| format!("{p}{i}_{jn}")).collect() }
    };
    let free = matches!(joint.kind, JointKind::Free);
    let q = match &joint.coordinates {
        Some(q) => q.clone(),
        None if free => {
            ["x", "y", "z", "e0", "e1", "e2", "e3"].map(|p| Symbol::coordinate(format!("{p}_{jn}"))).to_vec()
        }
        None => names("q").into_iter().map(Symbol::coordinate).collect(),
    };
    let u = match &joint.speeds {
        Some(u) => u.clone(),
        None if free => ["wx", "wy", "wz", "vx", "vy", "vz"].map(|p| Symbol::speed(format!("{p}_{jn}"))).to_vec(),
        None => names("u").into_iter().map(Symbol::speed).collect(),
    };
    if q.len() != nq {
        return Err(Error::LengthMismatch { what: "joint coordinates", expected: nq, got: q.len() });
    }
    if u.len() != dof {
        return Err(Error::LengthMismatch { what: "joint speeds", expected: dof, got: u.len() });
    }
    for s in &q {
        if s.kind() != SymbolKind::Coordinate {
            return Err(Error::NotACoordinate { name: s.name().into() });
        }
    }
    for s in &u {
        if !s.kind().is_function_of_time() || matches!(s.kind(), SymbolKind::Coordinate | SymbolKind::Input) {
            return Err(Error::NotASpeed { name: s.name().into() });
        }
    }
    Ok((q, u))
}

/// Attaches `joint`'s child to a parent with frame `parent_frame` and mass centre `parent_cm`.
pub(crate) fn joint_motion(
    joint: &Joint,
    parent_frame: &Frame,
    parent_cm: &Point,
    child_name: &str,
    n: &Frame,
) -> Result<Motion, Error> {
    let jn = &joint.name;
    let p = joint_frame(parent_frame, &joint.parent_frame, format!("{jn}_P"))?;
    let pp = joint_point(parent_cm, parent_frame, &joint.parent_point, format!("{jn}_Pp"))?;
    let (q, u) = symbols(joint)?;
    let qe: Vec<Expr> = q.iter().map(Symbol::expr).collect();
    let ue: Vec<Expr> = u.iter().map(Symbol::expr).collect();
    let rates: Vec<Expr> = q.iter().map(|s| s.dt_n(1)).collect();
    let child_is_joint_frame = matches!(joint.child_frame, JointFrame::Body);
    let c_name = if child_is_joint_frame { child_name.to_string() } else { format!("{jn}_C") };
    // A rotation about a unit axis `a` (measure numbers in `from`), its angular velocity `u a`.
    let turn = |from: &Frame, name: String, a: &[Expr; 3], angle: &Expr, speed: &Expr| -> Result<Frame, Error> {
        let axis = Vector::new(from, a.clone());
        from.orient_with_ang_vel(
            name,
            Orientation::Axis { axis: axis.clone(), angle: angle.clone() },
            AngularVelocity::Vector(axis * speed),
        )
    };
    let axis_what = format!("the axis of joint `{jn}`");
    let mut defs = rates.clone();
    let mut kinematics = None;
    let mut quaternion = None;
    let (c, pc, axes) = match &joint.kind {
        JointKind::Pin { axis } => {
            let a = unit(axis, &axis_what)?;
            let c = turn(&p, c_name, &a, &qe[0], &ue[0])?;
            let ax = DofAxis::Rotation { axis: Vector::new(&p, a), on: c.clone(), against: p.clone() };
            (c, pp.clone(), vec![Some(ax)])
        }
        JointKind::Prismatic { axis } => {
            let a = unit(axis, &axis_what)?;
            let c = p.orient(c_name, Orientation::Dcm(identity()))?;
            let dir = Vector::new(&p, a);
            let pc = pp.locate(format!("{jn}_Pc"), dir.clone() * &qe[0]);
            (
                c,
                pc.clone(),
                vec![Some(DofAxis::Translation { direction: dir, at: pc, from: pp.clone(), frame: p.clone() })],
            )
        }
        JointKind::Cylindrical { axis } => {
            let a = unit(axis, &axis_what)?;
            let c = turn(&p, c_name, &a, &qe[0], &ue[0])?;
            let dir = Vector::new(&p, a);
            let pc = pp.locate(format!("{jn}_Pc"), dir.clone() * &qe[1]);
            let axes = vec![
                Some(DofAxis::Rotation { axis: dir.clone(), on: c.clone(), against: p.clone() }),
                Some(DofAxis::Translation { direction: dir, at: pc.clone(), from: pp.clone(), frame: p.clone() }),
            ];
            (c, pc, axes)
        }
        JointKind::Planar => {
            let x = [Expr::one(), Expr::zero(), Expr::zero()];
            let c = turn(&p, c_name, &x, &qe[0], &ue[0])?;
            let pc = pp.locate(format!("{jn}_Pc"), &(p.y() * &qe[1]) + &(p.z() * &qe[2]));
            let axes = vec![
                Some(DofAxis::Rotation { axis: p.x(), on: c.clone(), against: p.clone() }),
                Some(DofAxis::Translation { direction: p.y(), at: pc.clone(), from: pp.clone(), frame: p.clone() }),
                Some(DofAxis::Translation { direction: p.z(), at: pc.clone(), from: pp.clone(), frame: p.clone() }),
            ];
            (c, pc, axes)
        }
        JointKind::Spherical { sequence, space_fixed } => {
            let angles = [qe[0].clone(), qe[1].clone(), qe[2].clone()];
            let orientation = if *space_fixed {
                Orientation::SpaceFixed { sequence: *sequence, angles }
            } else {
                Orientation::BodyFixed { sequence: *sequence, angles }
            };
            // Speeds the user names without saying what they are could be either: code ported from
            // sympy (rates) built, ran and was off by a relative 2.3. Named speeds need the choice.
            let choice = match (joint.speed_choice, &joint.speeds) {
                (Some(c), _) => c,
                (None, None) => JointSpeeds::default(),
                (None, Some(_)) => return Err(Error::SpeedsUnstated { joint: jn.clone() }),
            };
            let c = match choice {
                JointSpeeds::Rates => {
                    let scratch = p.orient(format!("{jn}_rates"), orientation.clone())?;
                    let w = scratch.ang_vel_in(&p)?;
                    let to_u: Vec<(Expr, Expr)> = rates.iter().cloned().zip(ue.iter().cloned()).collect();
                    let w_c = w.components_in(&scratch)?.map(|e| e.subs(&to_u));
                    p.orient_with_ang_vel(c_name, orientation, AngularVelocity::InChild(w_c))?
                }
                JointSpeeds::AngularVelocity => {
                    let scratch = p.orient(format!("{jn}_rates"), orientation.clone())?;
                    let w = scratch.ang_vel_in(&p)?.components_in(&scratch)?;
                    defs = w.iter().map(|e| e.simplify()).collect::<Result<Vec<_>, _>>()?;
                    p.orient_with_ang_vel(
                        c_name,
                        orientation,
                        AngularVelocity::InChild(ue.clone().try_into().expect("3")),
                    )?
                }
            };
            (c, pp.clone(), vec![None, None, None])
        }
        JointKind::Weld => (p.orient(c_name, Orientation::Dcm(identity()))?, pp.clone(), Vec::new()),
        JointKind::Free => {
            let e: [Expr; 4] = [qe[3].clone(), qe[4].clone(), qe[5].clone(), qe[6].clone()];
            let w = [ue[0].clone(), ue[1].clone(), ue[2].clone()];
            let c =
                p.orient_with_ang_vel(c_name, Orientation::Quaternion(e.clone()), AngularVelocity::InChild(w.clone()))?;
            let r = &(&(p.x() * &qe[0]) + &(p.y() * &qe[1])) + &(p.z() * &qe[2]);
            let v_rel = Vector::new(&c, [ue[3].clone(), ue[4].clone(), ue[5].clone()]);
            let v = &(&pp.vel(n)? + &v_rel) + &p.ang_vel_in(n)?.cross(&r)?;
            let pc = Point::builder(format!("{jn}_Pc")).from(&pp, r).velocity(n, v).build();
            // x', y', z': the relative velocity in the parent's joint frame; e' = e (x) (0, w) / 2 for
            // the body-frame w, which keeps |e| constant.
            let mut k = v_rel.components_in(&p)?.to_vec();
            let half = Expr::rational(1, 2);
            let [e0, e1, e2, e3] = &e;
            let [w1, w2, w3] = &w;
            k.push(-(&half * (e1 * w1 + e2 * w2 + e3 * w3)));
            k.push(&half * (e0 * w1 + e2 * w3 - e3 * w2));
            k.push(&half * (e0 * w2 + e3 * w1 - e1 * w3));
            k.push(&half * (e0 * w3 + e1 * w2 - e2 * w1));
            kinematics = Some(k);
            defs = Vec::new();
            quaternion = Some([q[3].clone(), q[4].clone(), q[5].clone(), q[6].clone()]);
            (c, pc, vec![None; 7])
        }
        JointKind::Universal { first, second } => {
            let a1 = unit(first, &axis_what)?;
            let a2 = unit(second, &format!("the second axis of joint `{jn}`"))?;
            let mid = turn(&p, format!("{jn}_I"), &a1, &qe[0], &ue[0])?;
            let c = turn(&mid, c_name, &a2, &qe[1], &ue[1])?;
            let axes = vec![
                Some(DofAxis::Rotation { axis: Vector::new(&p, a1), on: mid.clone(), against: p.clone() }),
                Some(DofAxis::Rotation { axis: Vector::new(&mid, a2), on: c.clone(), against: mid.clone() }),
            ];
            (c, pp.clone(), axes)
        }
    };
    let body_frame = match &joint.child_frame {
        JointFrame::Body => c.clone(),
        JointFrame::Dcm(m) => c.orient(child_name, Orientation::Dcm(m.transpose()))?,
        JointFrame::AlignX(v) => {
            let m = align_x(v, &format!("the child frame of joint `{jn}`"))?;
            c.orient(child_name, Orientation::Dcm(m.transpose()))?
        }
    };
    let mass_center = match &joint.child_point {
        JointPoint::MassCenter => pc.locate(format!("{child_name}_cm"), Vector::zero()),
        JointPoint::Offset(o) => pc.locate(format!("{child_name}_cm"), -Vector::new(&body_frame, o.clone())),
        JointPoint::Point(pt) => {
            return Err(Error::InvalidName {
                name: pt.name().to_string(),
                why: "a child's joint point is placed by an offset from its mass centre (the child has no frame yet)",
            });
        }
    };
    let _ = &pc;
    Ok(Motion {
        coordinates: q,
        speeds: u,
        speed_definitions: defs,
        parent_frame: p,
        parent_point: pp,
        child_joint_frame: c,
        child_joint_point: pc,
        body_frame,
        mass_center,
        axes,
        kinematics,
        quaternion,
    })
}
