//! A 3D rigid body on a fixed point (a spinning top): body-fixed 3-1-3 Euler angles `(psi, theta, phi)`,
//! mass center at `l b_z` from the fixed point `O`, a full central inertia dyadic with products of
//! inertia, and gravity along `-n_z`. It exercises 3D kinematics and `w x I . w`.

use crate::dynamics::{Body, Load, Model, ModelBuilder, NewtonEuler};
use crate::kinematics::{Dyadic, Frame, Point};
use crate::symbolic::Symbol;

/// The spinning top.
#[derive(Clone, Debug)]
pub struct SpinningTop {
    /// Precession, nutation and spin angles.
    pub angles: [Symbol; 3],
    /// Mass.
    pub m: Symbol,
    /// Distance from the fixed point to the mass center.
    pub l: Symbol,
    /// Gravity.
    pub g: Symbol,
    /// Central inertia measure numbers `[Ixx, Iyy, Izz, Ixy, Iyz, Izx]` in the body frame.
    pub inertia: [Symbol; 6],
    /// `N` and the body frame `B`.
    pub frames: [Frame; 2],
    /// The fixed point and the mass center.
    pub points: [Point; 2],
    /// The reaction force measure numbers at `O` (free-body unknowns), along `n_x, n_y, n_z`.
    pub reaction: [Symbol; 3],
    /// The model.
    pub model: Model,
}

/// Builds the top.
pub fn spinning_top() -> SpinningTop {
    let angles = [Symbol::coordinate("psi"), Symbol::coordinate("theta"), Symbol::coordinate("phi")];
    let (m, l, g) = (Symbol::constant("m"), Symbol::constant("l"), Symbol::constant("g"));
    let inertia = ["I_xx", "I_yy", "I_zz", "I_xy", "I_yz", "I_zx"].map(Symbol::constant);
    let n = Frame::newtonian("N");
    let b = n.orient_body_fixed("B", "313", angles.clone().map(|a| a.expr())).expect("a valid sequence");
    let o = Point::fixed_in("O", &n);
    let cm = o.locate("G", b.z() * l.expr());
    let i = Dyadic::inertia(&b, inertia.clone().map(|s| s.expr()));
    let mut constants = vec![m.clone(), l.clone(), g.clone()];
    constants.extend(inertia.iter().cloned());
    let model = ModelBuilder::new(&n)
        .origin(&o)
        .coordinates(&angles)
        .body(Body::rigid("B", &b, &cm, m.expr(), i))
        .gravity(n.z() * -g.expr())
        .constants(&constants)
        .build()
        .expect("the top is a well-formed model");
    SpinningTop {
        angles,
        m,
        l,
        g,
        inertia,
        frames: [n, b],
        points: [o, cm],
        reaction: [Symbol::dynamic("R_x"), Symbol::dynamic("R_y"), Symbol::dynamic("R_z")],
        model,
    }
}

impl SpinningTop {
    /// The free-body analysis: the reaction `R_x n_x + R_y n_y + R_z n_z` at the fixed point.
    pub fn newton_euler(&self) -> NewtonEuler<'_> {
        let n = &self.frames[0];
        let r = n.x() * self.reaction[0].expr() + n.y() * self.reaction[1].expr() + n.z() * self.reaction[2].expr();
        NewtonEuler::new(&self.model)
            .load_on("B", Load::force(&self.points[0], r))
            .expect("the body exists")
            .unknowns(&self.reaction)
    }
}
