//! Bad input to the kinematics layer gives a typed error that names what is wrong, never a panic.

use symdyn::Error;
use symdyn::kinematics::{Frame, Point, Vector};
use symdyn::symbolic::Symbol;

#[test]
fn frames_that_share_no_path() {
    let n = Frame::newtonian("N");
    let m = Frame::newtonian("M");
    let b = n.orient_axis("B", &n.z(), &Symbol::coordinate("q").expr()).unwrap();
    let want = Error::FramesNotConnected { a: "B".into(), b: "M".into() };
    assert_eq!(b.dcm(&m).unwrap_err(), want);
    assert_eq!(b.ang_vel_in(&m).unwrap_err(), want);
    assert!(matches!(b.x().dot(&m.x()), Err(Error::FramesNotConnected { .. })));
    assert!(matches!(b.x().cross(&m.x()), Err(Error::FramesNotConnected { .. })));
    assert!(matches!(b.x().express(&m), Err(Error::FramesNotConnected { .. })));
    assert!(matches!(b.x().dt(&m), Err(Error::FramesNotConnected { .. })));
    // an axis written in an unrelated frame
    assert!(matches!(
        n.orient_axis("C", &m.z(), &Symbol::coordinate("r").expr()),
        Err(Error::FramesNotConnected { .. })
    ));
    let msg = b.dcm(&m).unwrap_err().to_string();
    assert!(msg.contains("`B`") && msg.contains("`M`"), "{msg}");
}

#[test]
fn points_that_share_no_path() {
    let p = Point::new("P");
    let q = Point::new("Q");
    assert_eq!(p.pos_from(&q).unwrap_err(), Error::PointsNotConnected { a: "P".into(), b: "Q".into() });
}

#[test]
fn a_point_whose_velocity_cannot_be_found() {
    let n = Frame::newtonian("N");
    let x = Symbol::coordinate("x");
    let o = Point::new("O"); // not fixed anywhere, no velocity
    let p = o.locate("P", n.x() * x.expr());
    let err = p.vel(&n).unwrap_err();
    assert_eq!(err, Error::VelocityUnknown { point: "P".into(), frame: "N".into() });
    assert!(err.to_string().contains("fix the point"), "{err}");
    // Fixed in N gives zero, but nothing is known in another frame.
    let b = n.orient_axis("B", &n.z(), &x.expr()).unwrap();
    let no = Point::fixed_in("No", &n);
    assert!(no.vel(&n).unwrap().is_zero());
    assert!(matches!(no.vel(&b), Err(Error::VelocityUnknown { .. })));
    // An explicitly set velocity is used as given.
    let s = Point::builder("S").velocity(&n, n.y() * x.dt_n(1)).build();
    assert_eq!(s.vel(&n).unwrap().to_string(), "x' n_y");
}

#[test]
fn invalid_rotation_sequences() {
    let n = Frame::newtonian("N");
    let q = [Symbol::coordinate("a").expr(), Symbol::coordinate("b").expr(), Symbol::coordinate("c").expr()];
    for bad in ["331", "12", "1234", "abc", "3-3-1", ""] {
        assert_eq!(
            n.orient_body_fixed("B", bad, q.clone()).unwrap_err(),
            Error::InvalidRotationSequence { given: bad.into() },
            "{bad}"
        );
    }
    assert!(n.orient_space_fixed("B", "3-2-1", q.clone()).is_ok());
    assert!(n.orient_body_fixed("B", "zxz", q).is_ok());
}

#[test]
fn two_point_theorem_on_points_not_fixed_together() {
    let n = Frame::newtonian("N");
    let x = Symbol::coordinate("x");
    let b = n.orient_axis("B", &n.z(), &Symbol::coordinate("q").expr()).unwrap();
    let o = Point::fixed_in("O", &n);
    let p = o.locate("P", b.x() * x.expr()); // slides along b_x: not fixed in B
    assert!(matches!(p.v2pt(&o, &n, &b), Err(Error::NotFixedInFrame { .. })));
    // The one-point theorem handles it, and agrees with the definition.
    let o_b = Point::builder("Ob").fixed_in(&n).fixed_in(&b).build();
    let p2 = o_b.locate("P2", b.x() * x.expr());
    let v1 = p2.v1pt(&o_b, &n, &b).unwrap();
    assert!(v1.is_equivalent(&p2.vel(&n).unwrap(), &n).unwrap());
}

#[test]
fn normalizing_the_zero_vector() {
    assert!(matches!(Vector::zero().normalize(), Err(Error::ZeroVector { .. })));
    let n = Frame::newtonian("N");
    let l = Symbol::constant("L").expr();
    assert_eq!((n.x() * l.clone()).normalize().unwrap().to_string(), "L/sqrt(L^2) n_x");
}
