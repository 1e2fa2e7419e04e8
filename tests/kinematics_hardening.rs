//! Orientations that would give silently wrong kinematics are normalized or refused, and the 3-2-1 and
//! 3-1-3 direction cosine matrices match matrices written out by hand.

use symdyn::Error;
use symdyn::kinematics::{Frame, Orientation};
use symdyn::symbolic::{Bindings, Expr, Symbol};

fn eval3(m: &nalgebra::Matrix3<Expr>, b: &Bindings) -> nalgebra::Matrix3<f64> {
    m.map(|e| e.eval(b).unwrap())
}

#[test]
fn a_non_unit_axis_is_normalized() {
    let n = Frame::newtonian("N");
    let q = Symbol::coordinate("q");
    let b = n.orient_axis("B", &(n.z() * Expr::int(2)), &q.expr()).unwrap();
    let bx = b.x().express(&n).unwrap();
    let mut vals = Bindings::new();
    vals.set(&q, 0.4).set_derivative(&q, 1, 1.5);
    let c = bx.components_in(&n).unwrap();
    assert!((c[0].eval(&vals).unwrap() - 0.4f64.cos()).abs() < 1e-15);
    assert!((c[1].eval(&vals).unwrap() - 0.4f64.sin()).abs() < 1e-15);
    let w = b.ang_vel_in(&n).unwrap().components_in(&n).unwrap();
    assert!((w[2].eval(&vals).unwrap() - 1.5).abs() < 1e-15, "omega is q' n_z, not 2 q' n_z");
    // A symbolic length too: a n_x with a constant a > 0 is the unit n_x.
    let a = Symbol::constant("a");
    let c2 = n.orient_axis("C", &(n.x() * a.expr()), &q.expr()).unwrap();
    vals.set(&a, 3.0);
    let cy = c2.y().express(&n).unwrap().components_in(&n).unwrap();
    assert!((cy[1].eval(&vals).unwrap() - 0.4f64.cos()).abs() < 1e-15);
}

#[test]
fn a_zero_or_moving_axis_is_refused() {
    let n = Frame::newtonian("N");
    let q = Symbol::coordinate("q");
    assert!(matches!(n.orient_axis("B", &(n.z() * Expr::zero()), &q.expr()), Err(Error::ZeroVector { .. })));
    let a = n.orient_axis("A", &n.z(), &q.expr()).unwrap();
    let p = Symbol::coordinate("p");
    // a_x moves in N: as an axis of a rotation from N it would give the wrong angular velocity.
    assert_eq!(
        n.orient_axis("B", &a.x(), &p.expr()).unwrap_err(),
        Error::AxisNotFixed { frame: "B".into(), parent: "N".into() }
    );
    // The same axis used from A, where it is fixed, is fine.
    assert!(a.orient_axis("B", &a.x(), &p.expr()).is_ok());
}

#[test]
fn a_non_orthonormal_dcm_and_a_zero_quaternion_are_refused() {
    let n = Frame::newtonian("N");
    let q = Symbol::coordinate("q");
    let (c, s) = (q.expr().cos(), q.expr().sin());
    let z = Expr::zero;
    let good = nalgebra::Matrix3::new(c.clone(), s.clone(), z(), -&s, c.clone(), z(), z(), z(), Expr::one());
    assert!(n.orient("B", Orientation::Dcm(good)).is_ok());
    let stretched = nalgebra::Matrix3::new(c.clone() * 2, s.clone(), z(), -&s, c.clone(), z(), z(), z(), Expr::one());
    assert!(matches!(n.orient("C", Orientation::Dcm(stretched)), Err(Error::NotOrthonormal { .. })));
    assert!(matches!(n.orient("D", Orientation::Quaternion([z(), z(), z(), z()])), Err(Error::ZeroVector { .. })));
    // A non-unit quaternion is normalized: (2, 0, 0, 0) is the identity.
    let e = n.orient("E", Orientation::Quaternion([Expr::int(2), z(), z(), z()])).unwrap();
    let m = eval3(&e.dcm(&n).unwrap(), &Bindings::new());
    assert!((m - nalgebra::Matrix3::identity()).abs().max() < 1e-15, "{m}");
}

#[test]
fn body_fixed_321_and_313_match_hand_written_matrices() {
    let n = Frame::newtonian("N");
    let (psi, theta, phi) = (Symbol::coordinate("psi"), Symbol::coordinate("theta"), Symbol::coordinate("phi"));
    let angles = [psi.expr(), theta.expr(), phi.expr()];
    let b321 = n.orient_body_fixed("B", "321", angles.clone()).unwrap();
    let b313 = n.orient_body_fixed("C", "313", angles).unwrap();
    let (p, t, f) = (0.3f64, -0.7f64, 1.1f64);
    let mut vals = Bindings::new();
    vals.set(&psi, p).set(&theta, t).set(&phi, f);
    let (cp, sp, ct, st, cf, sf) = (p.cos(), p.sin(), t.cos(), t.sin(), f.cos(), f.sin());
    // Yaw psi about z, pitch theta about y', roll phi about x'': rows are b_x, b_y, b_z in N.
    let want321 = nalgebra::Matrix3::new(
        ct * cp,
        ct * sp,
        -st,
        sf * st * cp - cf * sp,
        sf * st * sp + cf * cp,
        sf * ct,
        cf * st * cp + sf * sp,
        cf * st * sp - sf * cp,
        cf * ct,
    );
    // psi about z, theta about x', phi about z''.
    let want313 = nalgebra::Matrix3::new(
        cf * cp - sf * ct * sp,
        cf * sp + sf * ct * cp,
        sf * st,
        -sf * cp - cf * ct * sp,
        -sf * sp + cf * ct * cp,
        cf * st,
        st * sp,
        -st * cp,
        ct,
    );
    let got321 = eval3(&b321.dcm(&n).unwrap(), &vals);
    let got313 = eval3(&b313.dcm(&n).unwrap(), &vals);
    assert!((got321 - want321).abs().max() < 1e-15, "3-2-1: {got321} vs {want321}");
    assert!((got313 - want313).abs().max() < 1e-15, "3-1-3: {got313} vs {want313}");
}

#[test]
fn caches_die_with_the_frames_they_are_about() {
    let n = Frame::newtonian("N");
    let q = Symbol::coordinate("q");
    let before = symdyn::symbolic::interned_count();
    for k in 0..20_000 {
        let b = n.orient_axis("B", &n.z(), &(q.expr() * Expr::int(k + 1))).unwrap();
        let d = b.x().dot(&n.x()).unwrap();
        assert!(!d.is_zero());
    }
    // The long-lived frame keeps at most the entry of the last frame it met.
    assert!(n.cached_dcm_count() <= 1, "{} entries", n.cached_dcm_count());
    let after = symdyn::symbolic::interned_count();
    // Nothing from the 20,000 frames stays alive (a little slack for other tests' threads).
    assert!(after < before + 2_000, "{before} -> {after} live nodes");
}

#[test]
fn the_two_point_theorem_on_random_frame_trees_answers_fast() {
    use symdyn::kinematics::Point;
    let mut seed = 17u64;
    let mut next = |m: u64| {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 33) % m
    };
    let t = std::time::Instant::now();
    for tree in 0..10 {
        let n = Frame::newtonian("N");
        let mut frames = vec![n.clone()];
        for k in 0..5 {
            let parent = frames[next(frames.len() as u64) as usize].clone();
            let q = Symbol::coordinate(format!("q{tree}_{k}"));
            let f = if next(2) == 0 {
                parent.orient_body_fixed(
                    format!("F{k}"),
                    ["321", "313", "123"][next(3) as usize],
                    [q.expr(), q.expr() * Expr::int(2), q.expr().sin()],
                )
            } else {
                parent.orient_axis(format!("F{k}"), &[parent.x(), parent.y(), parent.z()][next(3) as usize], &q.expr())
            };
            frames.push(f.unwrap());
        }
        let body = frames[1 + next(5) as usize].clone();
        let o = Point::fixed_in("O", &n).locate("P0", n.x() * Symbol::coordinate(format!("s{tree}")).expr());
        // A point fixed in `body` relative to P0, and one that is not (its offset is along another frame).
        let fixed = o.locate("P1", body.x() * Expr::int(2) + body.z());
        let other = frames.iter().find(|f| f.ang_vel_in(&body).map(|w| !w.is_zero()).unwrap_or(false)).cloned();
        let v = fixed.v2pt(&o, &n, &body).unwrap();
        let direct = fixed.vel(&n).unwrap();
        let mut b = symdyn::symbolic::Bindings::new();
        for leaf in symdyn::symbolic::free_symbols_many((&v - &direct).components_in(&n).unwrap().as_ref()) {
            b.set_leaf(&leaf, 0.7).unwrap();
        }
        for c in (&v - &direct).components_in(&n).unwrap() {
            assert!(c.eval(&b).unwrap().abs() < 1e-12, "v2pt disagrees with the definition");
        }
        if let Some(g) = other {
            let loose = o.locate("P2", g.x() + g.y() * Expr::int(2) + g.z() * Expr::int(3));
            assert!(matches!(loose.v2pt(&o, &n, &body), Err(Error::NotFixedInFrame { .. })));
        }
    }
    assert!(t.elapsed().as_secs_f64() < 20.0, "{:?}", t.elapsed());
}

#[test]
fn an_exact_rotation_written_with_pi_is_orthonormal() {
    // The identity with its first entry written sin(π/2) in a constant named π (as the Python layer
    // writes sympy's pi): orthonormal only at π = pi, so judged at any other value it was refused.
    let n = Frame::newtonian("N");
    let pi = Symbol::constant("π").expr();
    let one = (&pi * Expr::rational(1, 2)).sin();
    let z = Expr::zero;
    let m = nalgebra::Matrix3::new(one.clone(), z(), z(), z(), Expr::one(), z(), z(), z(), Expr::one());
    assert!(n.orient("B", Orientation::Dcm(m)).is_ok());
    // sin(π/3) in its place is still refused.
    let bad = (&pi * Expr::rational(1, 3)).sin();
    let m2 = nalgebra::Matrix3::new(bad, z(), z(), z(), Expr::one(), z(), z(), z(), Expr::one());
    assert!(matches!(n.orient("C", Orientation::Dcm(m2)), Err(Error::NotOrthonormal { .. })));
}
