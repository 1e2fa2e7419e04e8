//! Newton-Euler for a mechanism built from joints: each joint's reaction, a force along the directions
//! it constrains and a torque about the axes it does not let turn, named as unknowns and applied to the
//! child at its joint point (the opposite to the parent at the same point), so that the free-body
//! equations are as many as their unknowns.

use super::System;
use super::joints::{JointKind, motion::unit, perpendiculars};
use crate::Error;
use crate::dynamics::{Load, Model, NewtonEuler};
use crate::kinematics::{Frame, Vector};
use crate::symbolic::{Expr, Symbol};

/// A joint's constrained directions: force directions (measure numbers in the parent's joint frame)
/// and torque axes (a frame and measure numbers in it).
type Constrained = (Vec<[Expr; 3]>, Vec<(Frame, [Expr; 3])>);

impl System {
    /// The free-body analysis of `model` (this system's) with every joint's reaction named:
    /// `R0_J, R1_J, ...` for the force components along the directions joint `J` constrains (in the
    /// parent's joint frame), `T0_J, ...` for the torque components about the axes it does not let turn.
    /// Its [`NewtonEuler::solve_numeric`] gives the speed derivatives, then these reactions.
    ///
    /// ```
    /// use symdyn::system::{Inertia, Joint, System, xyz};
    /// use symdyn::symbolic::Symbol;
    /// let (m, l) = (Symbol::constant("m"), Symbol::constant("l"));
    /// let mut sys = System::new();
    /// let rod = sys.rigid_body("rod", &m, Inertia::principal(1, 1, 1))?;
    /// sys.join(Joint::pin("hinge", sys.ground(), rod).axis(xyz(0, 0, 1)).child_point(xyz(0, &l, 0)))?;
    /// let model = sys.build()?;
    /// let ne = sys.newton_euler(&model)?;
    /// // Six equations of one body: the pin's speed derivative, three forces and two torques.
    /// assert_eq!(ne.system()?.unknowns.len(), 6);
    /// # Ok::<(), symdyn::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::LoopUnsolvable`] for a system with a loop-closing joint (its reactions are not determined
    /// by the free-body equations alone); [`Error::InvalidElement`] for a particle on a joint that turns;
    /// [`Error::UnknownBody`] for a model not built from this system.
    pub fn newton_euler<'m>(&self, model: &'m Model) -> Result<NewtonEuler<'m>, Error> {
        let mut ne = NewtonEuler::new(model);
        let mut unknowns = Vec::new();
        for (joint, motion, parent, child, particle) in self.joint_records() {
            let Some(m) = motion else {
                return Err(Error::LoopUnsolvable {
                    joint: joint.name().to_string(),
                    why: "Newton-Euler with automatic joint reactions takes open chains only".into(),
                });
            };
            let p: &Frame = &m.parent_frame;
            let e =
                |i: usize| -> [Expr; 3] { std::array::from_fn(|k| if k == i { Expr::one() } else { Expr::zero() }) };
            let all = || vec![e(0), e(1), e(2)];
            let axis_of = |a: &[Expr; 3]| unit(a, "a joint axis");
            // (force directions in P, torque directions: (frame, measure numbers)).
            let (forces, torques): Constrained = match joint.kind() {
                JointKind::Pin { axis } => {
                    let [b, c] = perpendiculars(&axis_of(axis)?)?;
                    (all(), vec![(p.clone(), b), (p.clone(), c)])
                }
                JointKind::Prismatic { axis } => {
                    let [b, c] = perpendiculars(&axis_of(axis)?)?;
                    (vec![b, c], all().into_iter().map(|d| (p.clone(), d)).collect())
                }
                JointKind::Cylindrical { axis } => {
                    let [b, c] = perpendiculars(&axis_of(axis)?)?;
                    (vec![b.clone(), c.clone()], vec![(p.clone(), b), (p.clone(), c)])
                }
                JointKind::Planar => (vec![e(0)], vec![(p.clone(), e(1)), (p.clone(), e(2))]),
                JointKind::Spherical { .. } => (all(), Vec::new()),
                JointKind::Weld => (all(), all().into_iter().map(|d| (p.clone(), d)).collect()),
                JointKind::Free => (Vec::new(), Vec::new()),
                JointKind::Universal { first, second } => {
                    // Perpendicular to both axes: a1 (fixed in P) cross a2 (fixed in the child).
                    let a1 = Vector::new(p, axis_of(first)?);
                    let a2 = Vector::new(&m.child_joint_frame, axis_of(second)?);
                    let n = a1.cross(&a2)?;
                    (all(), vec![(p.clone(), n.components_in(p)?)])
                }
            };
            let jn = joint.name();
            let rotates = !matches!(joint.kind(), JointKind::Prismatic { .. } | JointKind::Weld | JointKind::Free);
            if particle && rotates {
                return Err(Error::InvalidElement {
                    element: "Newton-Euler",
                    why: "a particle on a joint that turns has no moment equation to balance the joint's reaction: make it a rigid body",
                    value: child.to_string(),
                });
            }
            let torques = if particle { Vec::new() } else { torques };
            let mut force = Vector::zero();
            for (i, d) in forces.iter().enumerate() {
                let r = Symbol::dynamic(format!("R{i}_{jn}"));
                force = &force + &(Vector::new(p, d.clone()) * &r);
                unknowns.push(r);
            }
            let mut torque = Vector::zero();
            for (i, (f, d)) in torques.iter().enumerate() {
                let t = Symbol::dynamic(format!("T{i}_{jn}"));
                torque = &torque + &(Vector::new(f, d.clone()) * &t);
                unknowns.push(t);
            }
            let at = &m.child_joint_point;
            if !force.is_zero() {
                ne = ne.load_on(child, Load::force(at, force.clone()))?;
                if let Some(parent) = parent {
                    ne = ne.load_on(parent, Load::force(at, -force))?;
                }
            }
            if !torque.is_zero() {
                ne = ne.load_on(child, Load::torque(&m.body_frame, torque.clone()))?;
                if let Some(parent) = parent {
                    ne = ne.load_on(parent, Load::torque(p, -torque))?;
                }
            }
        }
        Ok(ne.unknowns(&unknowns))
    }
}
