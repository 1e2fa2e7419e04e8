//! The kinematics sympy's `test_joint.py` publishes for its joints, reproduced with `symdyn::system`:
//! default names, kinematic equations, orientations, angular and linear velocities (compared as
//! vectors, not as printed text). sympy's expected results are written here as vectors of ours.

use symdyn::dynamics::kane;
use symdyn::kinematics::Vector;
use symdyn::symbolic::{Expr, Symbol};
use symdyn::system::{Inertia, Joint, System, xyz};

fn same(a: &Vector, b: &Vector, sys: &System) {
    assert!(a.is_equivalent(b, sys.newtonian()).unwrap(), "{a} is not {b}");
}

/// `test_pin_joint_double_pendulum`: two pins about z, each child's mass centre `l` along its x from
/// the joint.
#[test]
fn pin_joint_double_pendulum() {
    let (q1, q2) = (Symbol::coordinate("q1"), Symbol::coordinate("q2"));
    let (u1, u2) = (Symbol::speed("u1"), Symbol::speed("u2"));
    let (m, l) = (Symbol::constant("m"), Symbol::constant("l"));
    let mut sys = System::new();
    let p = sys.rigid_body("A", &m, Inertia::zero()).unwrap();
    let r = sys.rigid_body("B", &m, Inertia::zero()).unwrap();
    let z = xyz(0, 0, 1);
    sys.join(
        Joint::pin("J1", sys.ground(), p)
            .axis(z.clone())
            .child_point(xyz(-&l, 0, 0))
            .coordinates(std::slice::from_ref(&q1))
            .speeds(std::slice::from_ref(&u1)),
    )
    .unwrap();
    sys.join(
        Joint::pin("J2", p, r)
            .axis(z)
            .child_point(xyz(-&l, 0, 0))
            .coordinates(std::slice::from_ref(&q2))
            .speeds(std::slice::from_ref(&u2)),
    )
    .unwrap();
    let (n, a, b) = (sys.newtonian().clone(), sys.frame(p).unwrap(), sys.frame(r).unwrap());
    // N.dcm(B) is the rotation by q1 + q2 about z: b_x = cos(q1 + q2) n_x + sin(q1 + q2) n_y.
    let s = q1.expr() + q2.expr();
    same(&b.x(), &(&(n.x() * s.cos()) + &(n.y() * s.sin())), &sys);
    same(&a.ang_vel_in(&n).unwrap(), &(n.z() * &u1), &sys);
    same(&b.ang_vel_in(&a).unwrap(), &(a.z() * &u2), &sys);
    same(&b.ang_vel_in(&n).unwrap(), &(&(n.z() * &u1) + &(a.z() * &u2)), &sys);
    // The kinematic equations u = q'.
    let model = sys.build().unwrap();
    assert_eq!(model.kinematic_equations(), &[u1.expr(), u2.expr()]);
    // Velocities, in the speeds (Kane's kinematics).
    let k = model.kinematics().unwrap();
    same(&k.bodies[0].velocity, &(a.y() * (&l * &u1)), &sys);
    same(&k.bodies[1].velocity, &(&(a.y() * (&l * &u1)) + &(b.y() * (&l * (u1.expr() + u2.expr())))), &sys);
    kane(&model).unwrap();
}

/// `test_prismatic_joint`, first part: default names, the axis along the parent's x, the child's mass
/// centre at `q x` moving at `u x`, no rotation.
#[test]
fn prismatic_joint_defaults() {
    let mut sys = System::new();
    let c = sys.particle("C", Symbol::constant("m")).unwrap();
    let s = sys.join(Joint::prismatic("S", sys.ground(), c)).unwrap();
    let (q, u) = (sys.coordinates(s).unwrap()[0].clone(), sys.speeds(s).unwrap()[0].clone());
    assert_eq!((q.name(), u.name()), ("q_S", "u_S"));
    let n = sys.newtonian().clone();
    let cm = sys.mass_center(c).unwrap();
    same(&cm.pos_from(sys.origin()).unwrap(), &(n.x() * q.expr()), &sys);
    let model = sys.build().unwrap();
    assert_eq!(model.kinematic_equations(), &[u.expr()]);
    same(&model.kinematics().unwrap().bodies[0].velocity, &(n.x() * &u), &sys);
    assert!(sys.frame(c).unwrap().ang_vel_in(&n).unwrap().is_zero());
}

/// `test_cylindrical_joint`, first part: default names `q0_J, q1_J, u0_J, u1_J`, about and along the
/// parent's x.
#[test]
fn cylindrical_joint_defaults() {
    let mut sys = System::new();
    let c = sys.rigid_body("C", Symbol::constant("m"), Inertia::principal(1, 1, 1)).unwrap();
    let j = sys.join(Joint::cylindrical("J", sys.ground(), c)).unwrap();
    let names: Vec<&str> = sys.coordinates(j).unwrap().iter().chain(sys.speeds(j).unwrap()).map(Symbol::name).collect();
    assert_eq!(names, ["q0_J", "q1_J", "u0_J", "u1_J"]);
    let (q1, u0, u1) =
        (sys.coordinates(j).unwrap()[1].clone(), sys.speeds(j).unwrap()[0].clone(), sys.speeds(j).unwrap()[1].clone());
    let n = sys.newtonian().clone();
    same(&sys.mass_center(c).unwrap().pos_from(sys.origin()).unwrap(), &(n.x() * q1.expr()), &sys);
    same(&sys.frame(c).unwrap().ang_vel_in(&n).unwrap(), &(n.x() * &u0), &sys);
    let model = sys.build().unwrap();
    same(&model.kinematics().unwrap().bodies[0].velocity, &(n.x() * &u1), &sys);
    let _ = Expr::zero();
}
