//! Newton-Euler, the independent check, on mechanisms built from joints: with every joint's reaction
//! named by `System::newton_euler`, the free-body equations' speed derivatives equal Kane's at random
//! states and parameters, for every kind of joint, springs, dampers and actuators included.

use symdyn::dynamics::{Model, kane};
use symdyn::numeric::StateDerivative;
use symdyn::symbolic::{Bindings, Symbol};
use symdyn::system::{
    Actuator, Inertia, Joint, JointSpeeds, LinearDamper, LinearSpring, Pathway, System, TorqueActuator, xyz,
};

mod common;
use common::Rng;

/// Kane's u' against Newton-Euler's at `states` random states.
fn agree(sys: &System, model: &Model, states: usize) {
    let eom = kane(model).unwrap();
    let rhs = StateDerivative::new(&eom).unwrap();
    let ne = sys.newton_euler(model).unwrap().prepare().unwrap();
    let l = rhs.layout();
    let (nq, nu) = (l.dof(), l.n_speeds());
    let mut rng = Rng(0xabcdef);
    for _ in 0..states {
        let pv: Vec<f64> = (0..l.n_parameters()).map(|_| 0.5 + rng.next()).collect();
        let mut b = l.bind();
        let mut bind = Bindings::new();
        for (s, v) in l.parameter_symbols().iter().zip(&pv) {
            b = b.set(s, *v);
            bind.set(s, *v);
        }
        let p = b.finish().unwrap();
        let x: Vec<f64> = (0..nq + nu).map(|_| 2.0 * rng.next() - 1.0).collect();
        let r: Vec<f64> = (0..l.n_inputs()).map(|_| 2.0 * rng.next() - 1.0).collect();
        let mut dx = vec![0.0; nq + nu];
        rhs.eval(&mut rhs.workspace(), 0.0, &x, &r, &p, &mut dx).unwrap();
        for (i, q) in eom.coordinates().iter().enumerate() {
            let (s, _) = q.as_symbol().unwrap();
            bind.set(s, x[i]).set_derivative(s, 1, dx[i]);
        }
        for (i, u) in eom.speeds().iter().enumerate() {
            bind.set(u.as_symbol().unwrap().0, x[nq + i]);
        }
        for (s, v) in l.inputs().iter().zip(&r) {
            bind.set(s, *v);
        }
        let sol = ne.solve(&bind).unwrap();
        let scale = dx.iter().fold(1.0f64, |m, v| m.max(v.abs()));
        for i in 0..nu {
            assert!(
                (sol[i] - dx[nq + i]).abs() <= 1e-9 * scale,
                "u'_{i}: Newton-Euler {} Kane {} at {x:?}",
                sol[i],
                dx[nq + i]
            );
        }
    }
}

#[test]
fn the_spatial_arm_with_its_spring_damper_and_joint_torques() {
    let arm = symdyn::models::spatial_arm().unwrap();
    agree(&arm.system, &arm.model, 300);
}

#[test]
fn every_joint_kind_in_a_chain_of_rigid_bodies() {
    let c = Symbol::constant;
    let kinds: Vec<Box<dyn Fn(symdyn::system::BodyId, symdyn::system::BodyId) -> Joint>> = vec![
        Box::new(|p, b| Joint::prismatic("j0", p, b).axis(xyz(1, 1, 0))),
        Box::new(|p, b| Joint::pin("j1", p, b).axis(xyz(0, 1, 2)).parent_point(xyz(0, 0, 1))),
        Box::new(|p, b| Joint::cylindrical("j2", p, b).axis(xyz(1, 0, 0)).parent_point(xyz(1, 0, 0))),
        Box::new(|p, b| Joint::universal("j3", p, b).parent_point(xyz(0, 1, 0))),
        Box::new(|p, b| Joint::spherical("j4", p, b).parent_point(xyz(0, 0, -1)).speeds_as(JointSpeeds::Rates)),
        Box::new(|p, b| Joint::weld("j5", p, b).parent_point(xyz(1, 0, 1))),
        Box::new(|p, b| Joint::planar("j6", p, b).parent_point(xyz(0, 1, 1))),
    ];
    for (k, make) in kinds.iter().enumerate() {
        // Each kind as the second joint of a two-body chain whose first joint is a pin.
        let mut sys = System::new();
        let a = sys.rigid_body("a", c("ma"), Inertia::principal(c("A1"), c("A2"), c("A3"))).unwrap();
        let b = sys
            .rigid_body("b", c("mb"), Inertia::new(["B1", "B2", "B3", "B4", "B5", "B6"].map(|n| c(n).expr())))
            .unwrap();
        let first =
            sys.join(Joint::pin("base", sys.ground(), a).axis(xyz(0, 0, 1)).child_point(xyz(0, c("la"), 0))).unwrap();
        sys.join(make(a, b).child_point(xyz(c("lb"), 0, 0))).unwrap();
        sys.add(&Actuator::new(Symbol::input("tau"), first)).unwrap();
        sys.add(&LinearDamper::new(c("cb"), first)).unwrap();
        let tip = sys.point(b, "tip", xyz(0, 0, 1)).unwrap();
        let path = Pathway::linear(&sys.origin().locate("G", sys.newtonian().x() * 2), &tip).unwrap();
        sys.add(&LinearSpring::new(c("k"), c("L0"), path)).unwrap();
        let fb = sys.frame(b).unwrap();
        sys.add(&TorqueActuator::new(c("Tq"), &fb.x(), &fb, None)).unwrap();
        sys.gravity(-(sys.newtonian().z() * &c("g")));
        let model = sys.build().unwrap();
        eprintln!("joint kind {k}");
        agree(&sys, &model, 100);
    }
}

#[test]
fn loops_and_particles_on_turning_joints_are_refused_by_name() {
    let c = Symbol::constant;
    let mut sys = System::new();
    let a = sys.particle("a", c("m")).unwrap();
    sys.join(Joint::pin("j", sys.ground(), a).child_point(xyz(0, c("l"), 0))).unwrap();
    let model = sys.build().unwrap();
    assert!(matches!(sys.newton_euler(&model), Err(symdyn::Error::InvalidElement { element: "Newton-Euler", .. })));
    // A particle on a slider is fine: three force equations, the slide's u' and two reactions.
    let mut sys = System::new();
    let a = sys.particle("a", c("m")).unwrap();
    sys.join(Joint::prismatic("s", sys.ground(), a)).unwrap();
    sys.gravity(-(sys.newtonian().x() * &c("g")));
    let model = sys.build().unwrap();
    agree(&sys, &model, 10);
}

/// Three bodies, each on a free joint in the one before (issue 25: Kane's method stopped after 4-10 s
/// at the expansion limit; two nested derived in 0.1 s): derived, and equal to Newton-Euler.
#[test]
fn three_bodies_each_on_a_free_joint_in_the_one_before() {
    let c = Symbol::constant;
    let (m, l, g) = (c("m"), c("l"), c("g"));
    let mut sys = System::new();
    let mut parent = sys.ground();
    for k in 0..3 {
        let i = [format!("A{k}"), format!("B{k}"), format!("C{k}")].map(Symbol::constant);
        let b = sys.rigid_body(&format!("b{k}"), &m, Inertia::principal(&i[0], &i[1], &i[2])).unwrap();
        let j = Joint::free(format!("f{k}"), parent, b);
        let j = if k > 0 { j.parent_point(xyz(0, &l, 0)) } else { j };
        sys.join(j).unwrap();
        parent = b;
    }
    sys.gravity(-(sys.newtonian().y() * &g));
    let model = sys.build().unwrap();
    agree(&sys, &model, 20);
}
