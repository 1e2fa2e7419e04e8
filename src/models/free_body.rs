//! A rigid body in free rotation with generalized speeds that are not coordinate rates: orientation by
//! body-fixed 3-2-1 angles, speeds `u_i = w . b_i` (the body-frame measure numbers of its angular
//! velocity). Kane's equations are then Euler's, `I u' + w x I w = 0`, with the products of inertia.

use crate::dynamics::{Body, Model, ModelBuilder};
use crate::kinematics::{Dyadic, Frame, Point};
use crate::symbolic::Symbol;

/// The freely rotating body.
#[derive(Clone, Debug)]
pub struct FreeBody {
    /// The 3-2-1 angles.
    pub angles: [Symbol; 3],
    /// The speeds `w . b_x`, `w . b_y`, `w . b_z`.
    pub speeds: [Symbol; 3],
    /// Central inertia `[Ixx, Iyy, Izz, Ixy, Iyz, Izx]`.
    pub inertia: [Symbol; 6],
    /// The body's mass.
    pub m: Symbol,
    /// `N` and `B`.
    pub frames: [Frame; 2],
    /// The model.
    pub model: Model,
}

/// Builds the freely rotating body.
pub fn free_body() -> FreeBody {
    let angles = [Symbol::coordinate("q1"), Symbol::coordinate("q2"), Symbol::coordinate("q3")];
    let speeds = [Symbol::speed("u1"), Symbol::speed("u2"), Symbol::speed("u3")];
    let inertia = ["I_xx", "I_yy", "I_zz", "I_xy", "I_yz", "I_zx"].map(Symbol::constant);
    let m = Symbol::constant("m");
    let n = Frame::newtonian("N");
    let b = n.orient_body_fixed("B", "321", angles.clone().map(|a| a.expr())).expect("a valid sequence");
    let w = b.ang_vel_in(&n).expect("B is oriented in N").components_in(&b).expect("B is B");
    let defs: Vec<(Symbol, crate::symbolic::Expr)> = speeds.iter().cloned().zip(w).collect();
    let cm = Point::fixed_in("O", &n);
    let model = ModelBuilder::new(&n)
        .coordinates(&angles)
        .speeds(&defs)
        .body(Body::rigid("B", &b, &cm, m.expr(), Dyadic::inertia(&b, inertia.clone().map(|s| s.expr()))))
        .build()
        .expect("the free body is a well-formed model");
    FreeBody { angles, speeds, inertia, m, frames: [n, b], model }
}
