//! Consecutive simple rotations about one shared axis compose into one rotation by the sum of the
//! angles; angular velocities add along a chain; an angular velocity given explicitly is used as given.

use approx::assert_relative_eq;
use symdyn::kinematics::{AngularVelocity, Frame, Orientation};
use symdyn::symbolic::{Bindings, Expr, Symbol};

#[test]
fn planar_chain_dcm_uses_the_sum_of_the_angles() {
    let q: Vec<Symbol> = (1..=3).map(|i| Symbol::coordinate(format!("q{i}"))).collect();
    let n = Frame::newtonian("N");
    let b1 = n.orient_axis("B1", &-n.z(), &q[0].expr()).unwrap();
    let b2 = b1.orient_axis("B2", &-b1.z(), &q[1].expr()).unwrap();
    let b3 = b2.orient_axis("B3", &-b2.z(), &q[2].expr()).unwrap();
    let sum = q[0].expr() + q[1].expr() + q[2].expr();
    let r = b3.dcm(&n).unwrap();
    assert_eq!(r[(0, 0)], sum.cos());
    assert_eq!(r[(0, 1)], -sum.sin());
    assert_eq!(r[(2, 2)], Expr::one());
    // Between two frames of the chain, only the angles between them appear.
    let r13 = b3.dcm(&b1).unwrap();
    assert_eq!(r13[(1, 1)], (q[1].expr() + q[2].expr()).cos());
    // And the dot product of unit vectors of distant frames is one cosine.
    assert_eq!(b3.y().dot(&n.y()).unwrap(), sum.cos());
    // Angular velocities add: w^{B3/N} = -(q1' + q2' + q3') n_z, written along each link's own z.
    let w = b3.ang_vel_in(&n).unwrap().components_in(&b3).unwrap();
    assert_eq!(w[2], -(q[0].dt_n(1) + q[1].dt_n(1) + q[2].dt_n(1)));
    let alpha = b3.ang_acc_in(&n).unwrap().components_in(&b3).unwrap();
    assert_eq!(alpha[2], -(q[0].dt_n(2) + q[1].dt_n(2) + q[2].dt_n(2)));
}

#[test]
fn an_explicit_angular_velocity_is_used_as_given() {
    let q = [Symbol::coordinate("a"), Symbol::coordinate("b"), Symbol::coordinate("c")];
    let u = [Symbol::speed("u1"), Symbol::speed("u2"), Symbol::speed("u3")];
    let n = Frame::newtonian("N");
    let orientation = Orientation::BodyFixed { sequence: [2, 1, 0], angles: q.clone().map(|s| s.expr()) };
    let b = n.orient_with_ang_vel("B", orientation, AngularVelocity::InChild(u.clone().map(|s| s.expr()))).unwrap();
    assert_eq!(b.ang_vel_in(&n).unwrap().to_string(), "u1 b_x + u2 b_y + u3 b_z");
    assert_eq!(b.ang_acc_in(&n).unwrap().to_string(), "u1' b_x + u2' b_y + u3' b_z");
    // Given in an existing frame instead.
    let c = n
        .orient_with_ang_vel(
            "C",
            Orientation::Axis { axis: n.z(), angle: q[0].expr() },
            AngularVelocity::Vector(n.z() * u[0].expr()),
        )
        .unwrap();
    assert_eq!(c.ang_vel_in(&n).unwrap().to_string(), "u1 n_z");
}

#[test]
fn body_fixed_and_space_fixed_sequences_are_reverses_of_each_other() {
    let q = [Symbol::coordinate("a"), Symbol::coordinate("b"), Symbol::coordinate("c")];
    let n = Frame::newtonian("N");
    let body = n.orient_body_fixed("B", "3-2-1", q.clone().map(|s| s.expr())).unwrap();
    let reversed = [q[2].expr(), q[1].expr(), q[0].expr()];
    let space = n.orient_space_fixed("S", "1-2-3", reversed).unwrap();
    let mut vals = Bindings::new();
    for (s, v) in q.iter().zip([0.3, -1.1, 2.2]) {
        vals.set(s, v);
    }
    let (rb, rs) = (body.dcm(&n).unwrap(), space.dcm(&n).unwrap());
    for k in 0..9 {
        assert_relative_eq!(rb[k].eval(&vals).unwrap(), rs[k].eval(&vals).unwrap(), epsilon = 1e-14);
    }
}
