//! A joint that closes a kinematic loop adds no coordinates: the directions it constrains become
//! configuration constraints `h(q) = 0` between the parent's joint point and frame and the child's.

use super::motion::{joint_frame, joint_point, unit};
use super::{Joint, JointKind};
use crate::Error;
use crate::kinematics::{Frame, Point, Vector};
use crate::symbolic::{Evaluator, Expr};

/// Two unit vectors completing the unit `a` to an orthogonal triad (measure numbers in the same frame).
pub(crate) fn perpendiculars(a: &[Expr; 3]) -> Result<[[Expr; 3]; 2], Error> {
    let e = |i: usize| -> [Expr; 3] { std::array::from_fn(|k| if k == i { Expr::one() } else { Expr::zero() }) };
    let nonzero: Vec<usize> = (0..3).filter(|&i| !a[i].is_zero()).collect();
    if let [i] = nonzero[..] {
        return Ok([e((i + 1) % 3), e((i + 2) % 3)]);
    }
    // The coordinate axis least along `a` (numerically where the measure numbers are numbers).
    let k = (0..3)
        .min_by(|&i, &j| {
            let f = |x: &Expr| x.as_number().map_or(0.5, |n| n.to_f64().abs());
            f(&a[i]).total_cmp(&f(&a[j]))
        })
        .unwrap_or(0);
    let cross = |x: &[Expr; 3], y: &[Expr; 3]| -> [Expr; 3] {
        [&x[1] * &y[2] - &x[2] * &y[1], &x[2] * &y[0] - &x[0] * &y[2], &x[0] * &y[1] - &x[1] * &y[0]]
    };
    let b = unit(&cross(a, &e(k)), "a perpendicular")?;
    let c = cross(a, &b);
    Ok([b, c])
}

/// Whether `e` is zero at three generic points (every leaf at a value of no significance).
pub(crate) fn vanishes_generically(e: &Expr) -> bool {
    if e.is_zero() {
        return true;
    }
    let ev = Evaluator::new(std::slice::from_ref(e));
    let mut out = [0.0];
    (0..3).all(|t| {
        let values: Vec<f64> = (0..ev.leaves().len())
            .map(|i| 0.3 + 1.1 * ((i as f64 + 1.0) * (0.618_033_988_75 + 0.1 * t as f64)).fract())
            .collect();
        ev.eval_leaves(&values, &mut out).is_ok() && out[0].abs() <= 1e-11
    })
}

/// The configuration constraints of a loop-closing `joint` whose parent has frame `parent_frame` and
/// mass centre `parent_cm`, and whose child has `child_frame` and `child_cm`: the measure numbers of the
/// joint points' separation along the constrained directions, and of the joint frames' misalignment,
/// less those that vanish identically.
pub(crate) fn loop_residuals(
    joint: &Joint,
    parent_frame: &Frame,
    parent_cm: &Point,
    child_frame: &Frame,
    child_cm: &Point,
) -> Result<Vec<Expr>, Error> {
    let jn = &joint.name;
    let p = joint_frame(parent_frame, &joint.parent_frame, format!("{jn}_P"))?;
    let c = joint_frame(child_frame, &joint.child_frame, format!("{jn}_C"))?;
    let pp = joint_point(parent_cm, parent_frame, &joint.parent_point, format!("{jn}_Pp"))?;
    let pc = joint_point(child_cm, child_frame, &joint.child_point, format!("{jn}_Pc"))?;
    let r = pc.pos_from(&pp)?.components_in(&p)?;
    let along = |d: &[Expr; 3]| Expr::sum(&[&r[0] * &d[0], &r[1] * &d[1], &r[2] * &d[2]]);
    let dot = |a: &Vector, b: &Vector| a.dot(b);
    let mut out = Vec::new();
    match &joint.kind {
        JointKind::Pin { axis } | JointKind::Cylindrical { axis } | JointKind::Prismatic { axis } => {
            let a = unit(axis, &format!("the axis of joint `{jn}`"))?;
            let [b, bb] = perpendiculars(&a)?;
            // Position: all of it for a pin, across the axis for the sliding joints.
            if matches!(joint.kind, JointKind::Pin { .. }) {
                out.extend(r.iter().cloned());
            } else {
                out.push(along(&b));
                out.push(along(&bb));
            }
            // The child's copy of the axis stays along the parent's; a prismatic joint also keeps the
            // rotation about it.
            let ac = Vector::new(&c, a.clone());
            out.push(dot(&ac, &Vector::new(&p, b.clone()))?);
            out.push(dot(&ac, &Vector::new(&p, bb.clone()))?);
            if matches!(joint.kind, JointKind::Prismatic { .. }) {
                out.push(dot(&Vector::new(&c, b), &Vector::new(&p, bb))?);
            }
        }
        JointKind::Planar => {
            out.push(r[0].clone());
            out.push(dot(&c.x(), &p.y())?);
            out.push(dot(&c.x(), &p.z())?);
        }
        JointKind::Spherical { .. } => out.extend(r.iter().cloned()),
        JointKind::Free => {}
        JointKind::Weld => {
            out.extend(r.iter().cloned());
            out.push(dot(&c.y(), &p.z())?);
            out.push(dot(&c.z(), &p.x())?);
            out.push(dot(&c.x(), &p.y())?);
        }
        JointKind::Universal { first, second } => {
            out.extend(r.iter().cloned());
            let a1 = unit(first, &format!("the axis of joint `{jn}`"))?;
            let a2 = unit(second, &format!("the second axis of joint `{jn}`"))?;
            let at_zero = Expr::sum(&[&a1[0] * &a2[0], &a1[1] * &a2[1], &a1[2] * &a2[2]]);
            out.push(dot(&Vector::new(&p, a1), &Vector::new(&c, a2))? - at_zero);
        }
    }
    Ok(out.into_iter().filter(|h| !vanishes_generically(h)).collect())
}
