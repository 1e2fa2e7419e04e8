//! Contact and joint limits against hand-derived results: a sphere resting at Hunt-Crossley's static
//! penetration, an impact's exit speed against the closed form of the law, a box sliding to rest in
//! Coulomb's distance, head-on impacts of spheres and of a sphere on a capsule exchanging velocities,
//! a limit's static overshoot and elastic rebound, events stepping onto onsets and releases, and
//! every bad element as a typed error.

use symdyn::Error;
use symdyn::dynamics::kane;
use symdyn::integrate::{DormandPrince, Event, Output, Radau5, Trajectory};
use symdyn::numeric::{MechanicalSystem, Outputs, Parameters, StateDerivative};
use symdyn::symbolic::{Expr, Symbol};
use symdyn::system::{
    BodyId, Collider, Contact, Friction, HuntCrossley, Inertia, Joint, JointLimit, Plane, System, xyz,
};

fn compile(sys: &System, values: &[(&Symbol, f64)]) -> (StateDerivative, Parameters) {
    let rhs = StateDerivative::new(&kane(&sys.build().unwrap()).unwrap()).unwrap();
    let mut b = rhs.layout().bind();
    for (s, v) in values {
        b = b.set(*s, *v);
    }
    let p = b.finish().unwrap();
    (rhs, p)
}

/// A particle on a vertical slide above the floor z = 0, as a sphere of radius `r`.
fn ball_on_slide(law: HuntCrossley, gravity: bool) -> (System, [Symbol; 3]) {
    let [m, r, g] = ["m", "r", "g"].map(Symbol::constant);
    let mut sys = System::new();
    let ball = sys.particle("ball", &m).unwrap();
    sys.join(Joint::prismatic("z", sys.ground(), ball).axis(xyz(0, 0, 1))).unwrap();
    let floor = Plane::new(sys.origin(), sys.newtonian().z()).unwrap();
    let center = sys.mass_center(ball).unwrap();
    sys.add(&Contact::with_ground(ball, Collider::sphere(&center, &r), floor, law)).unwrap();
    if gravity {
        sys.gravity(-(sys.newtonian().z() * &g));
    }
    (sys, [m, r, g])
}

#[test]
fn a_sphere_rests_at_the_static_penetration() {
    // k d^n = m g: d = (m g / k)^(1 / n), with n = 3/2 (Hertz).
    let (k, c) = (Symbol::constant("k"), Symbol::constant("c"));
    let (sys, [m, r, g]) = ball_on_slide(HuntCrossley::new(&k, Expr::rational(3, 2), &c), true);
    let (rhs, p) = compile(&sys, &[(&m, 2.0), (&r, 0.1), (&g, 9.81), (&k, 1e6), (&c, 5.0)]);
    let mut run = MechanicalSystem::new(&rhs, &p);
    let traj =
        Radau5::new(1e-9, 1e-12).integrate(&mut run, 0.0, &[0.1, 0.0], 20.0, &Output::at(&[20.0]), &mut []).unwrap();
    let z = traj.state(0).unwrap()[0];
    let d = (2.0 * 9.81 / 1e6f64).powf(2.0 / 3.0);
    assert!((z - (0.1 - d)).abs() < 1e-9, "z = {z}, expected {}", 0.1 - d);
}

/// The exit speed of a Hunt-Crossley impact at speed `v`: the root in `(0, v)` of
/// `c (v_out + v) = ln((1 + c v) / (1 - c v_out))` (independent of `k`, `n` and the mass).
fn exit_speed(c: f64, v: f64) -> f64 {
    let f = |s: f64| ((-c * s).ln_1p() + c * s) - ((c * v).ln_1p() - c * v);
    let (mut lo, mut hi) = (0.0, v);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

#[test]
fn an_impacts_exit_speed_is_the_closed_form_of_the_law() {
    // No gravity: the ball meets the floor at 2 m/s and leaves at the closed form's speed, for
    // linear and Hertzian laws alike.
    for n in [Expr::one(), Expr::rational(3, 2)] {
        let (k, c) = (Symbol::constant("k"), Symbol::constant("c"));
        let (sys, [m, r, _]) = ball_on_slide(HuntCrossley::new(&k, n.clone(), &c), false);
        let (rhs, p) = compile(&sys, &[(&m, 0.5), (&r, 0.05), (&k, 1e7), (&c, 0.2)]);
        let mut run = MechanicalSystem::new(&rhs, &p);
        let traj = DormandPrince::new(1e-12, 1e-14)
            .integrate(&mut run, 0.0, &[0.06, -2.0], 0.05, &Output::at(&[0.05]), &mut [])
            .unwrap();
        let v_out = traj.state(0).unwrap()[1];
        let want = exit_speed(0.2, 2.0);
        assert!((v_out - want).abs() < 1e-8 * want, "n = {n}: {v_out} against {want}");
        // And well short of an elastic bounce: c v = 0.4 takes about a quarter of the speed.
        assert!(want < 0.8 * 2.0 && want > 0.7 * 2.0, "{want}");
    }
}

#[test]
fn a_box_slides_to_rest_in_coulombs_distance() {
    // A box on the floor pushed at v0 along y: with friction mu it stops after v0^2 / (2 mu g).
    let [m, h, k, mu, g] = ["m", "h", "k", "mu", "g"].map(Symbol::constant);
    let mut sys = System::new();
    let block = sys.rigid_body("block", &m, Inertia::principal(1, 1, 1)).unwrap();
    // Rotation about x, translation along y and z.
    sys.join(Joint::planar("p", sys.ground(), block)).unwrap();
    let floor = Plane::new(sys.origin(), sys.newtonian().z()).unwrap();
    let center = sys.mass_center(block).unwrap();
    let law = HuntCrossley::new(&k, 1, 0.02);
    let contact = Contact::with_ground(block, Collider::cuboid(&center, [h.expr(), h.expr(), h.expr()]), floor, law)
        .friction(Friction::new(&mu, 1e-5));
    sys.add(&contact).unwrap();
    sys.gravity(-(sys.newtonian().z() * &g));
    assert_eq!(sys.gaps().len(), 8);
    let (rhs, p) = compile(&sys, &[(&m, 1.0), (&h, 0.1), (&k, 1e7), (&mu, 0.5), (&g, 9.81)]);
    let mut run = MechanicalSystem::new(&rhs, &p);
    // Settled on its face: z = h - m g / (4 k) (the four lower corners share the weight).
    let z0 = 0.1 - 9.81 / 4e7;
    let x0 = [0.0, 0.0, z0, 0.0, 1.0, 0.0];
    let traj = Radau5::new(1e-9, 1e-12).integrate(&mut run, 0.0, &x0, 0.5, &Output::at(&[0.5]), &mut []).unwrap();
    let x = traj.state(0).unwrap();
    let distance = 1.0 / (2.0 * 0.5 * 9.81);
    assert!((x[1] - distance).abs() < 1e-4 * distance, "slid {} against {distance}", x[1]);
    assert!(x[4].abs() < 1e-3, "still sliding at {}", x[4]);
    // It neither tipped nor bounced.
    // It did not bounce, and it tipped only by the elastic tilt of its corners under the friction's
    // moment, mu m g h / (4 k h^2) = 1.2e-6 rad.
    assert!(x[0].abs() < 3e-6 && (x[2] - z0).abs() < 1e-6, "{x:?}");
}

/// Two bodies on one slide along y, each a sphere (or the second a capsule across the line), a
/// distance apart, closing at 1 m/s with no dissipation: equal masses exchange their velocities.
fn head_on(capsule: bool, offset_along_axis: f64) -> Trajectory {
    let [m, r, k] = ["m", "r", "k"].map(Symbol::constant);
    let mut sys = System::new();
    let a = sys.particle("a", &m).unwrap();
    let b = sys.rigid_body("b", &m, Inertia::principal(1, 1, 1)).unwrap();
    sys.join(Joint::prismatic("ya", sys.ground(), a).axis(xyz(0, 1, 0))).unwrap();
    sys.join(Joint::prismatic("yb", sys.ground(), b).axis(xyz(0, 1, 0))).unwrap();
    let ca = sys.mass_center(a).unwrap();
    let other = if capsule {
        // A capsule along x (across the line of approach), 0.4 long, shifted along its own axis.
        let e1 = sys.point(b, "e1", xyz(-0.2 - offset_along_axis, 0, 0)).unwrap();
        let e2 = sys.point(b, "e2", xyz(0.2 - offset_along_axis, 0, 0)).unwrap();
        Collider::capsule(&e1, &e2, &r)
    } else {
        Collider::sphere(&sys.mass_center(b).unwrap(), &r)
    };
    sys.add(&Contact::between(a, Collider::sphere(&ca, &r), b, other, HuntCrossley::new(&k, Expr::rational(3, 2), 0)))
        .unwrap();
    let (rhs, p) = compile(&sys, &[(&m, 1.0), (&r, 0.05), (&k, 1e8)]);
    let mut run = MechanicalSystem::new(&rhs, &p);
    let names = rhs.layout().state_names();
    let x0: Vec<f64> = names
        .iter()
        .map(|n| match n.as_str() {
            "q_yb" => 0.3,
            "u_ya" => 1.0,
            _ => 0.0,
        })
        .collect();
    let gap = Outputs::new(&kane(&sys.build().unwrap()).unwrap(), &[("gap", sys.gaps()[0].1.clone())]).unwrap();
    let mut ws = gap.workspace();
    let pg = p.clone();
    let mut events = [Event::step_onto(move |t, x: &[f64]| {
        let mut y = [0.0];
        gap.eval(&mut ws, t, x, &[], &pg, &[], &mut y).map_or(f64::NAN, |_| y[0])
    })];
    // A largest step well under the time the sphere takes to pass the other body: with no force
    // between contacts the error estimate lets the step grow without bound, and a step could carry the
    // sphere through the other body between two samples of the gap.
    DormandPrince::new(1e-11, 1e-13)
        .with_max_step(0.01)
        .integrate(&mut run, 0.0, &x0, 1.0, &Output::every(1), &mut events)
        .unwrap()
}

#[test]
fn equal_spheres_and_a_sphere_on_a_capsule_exchange_velocities() {
    for (capsule, shift) in [(false, 0.0), (true, 0.0), (true, 0.1)] {
        let traj = head_on(capsule, shift);
        let names = traj.state_names().to_vec();
        let (ua, ub) =
            (names.iter().position(|n| n == "u_ya").unwrap(), names.iter().position(|n| n == "u_yb").unwrap());
        let (_, x) = traj.last().unwrap();
        assert!(x[ua].abs() < 1e-7 && (x[ub] - 1.0).abs() < 1e-7, "capsule {capsule} shift {shift}: {x:?}");
        // Onset at a gap of 0.3 - 0.1 = 0.2 m closed at 1 m/s, and a release: both stepped onto.
        let ev = traj.events();
        assert_eq!(ev.len(), 2, "{ev:?}");
        assert!((ev[0].1 - 0.2).abs() < 1e-9, "{ev:?}");
        for (_, te) in ev {
            assert!(traj.samples().any(|(t, _)| t == *te));
        }
    }
}

#[test]
fn a_sphere_beside_a_capsules_end_meets_its_hemisphere() {
    // The sphere's line of approach passes 0.25 from the capsule's axis, beyond its end (at 0.2):
    // it touches the end's hemisphere, whose normal is tilted, so b's slide takes only part of the
    // momentum and the gap's onset is where |(0.05, d)| = 0.1, d = sqrt(0.0075).
    let traj = head_on(true, 0.25);
    assert!(!traj.events().is_empty(), "{:?}", traj.last());
    let onset = traj.events()[0].1;
    let want = 0.3 - 0.0075f64.sqrt();
    assert!((onset - want).abs() < 1e-9, "{onset} against {want}");
}

#[test]
fn a_joint_limit_holds_a_pushed_arm_and_returns_an_elastic_swing() {
    let [m, l, k, tau] = ["m", "l", "k", "tau"].map(Symbol::constant);
    let build = |damping: f64| {
        let mut sys = System::new();
        let arm = sys.rigid_body("arm", &m, Inertia::principal(0, 0, &m * &l * &l / 12)).unwrap();
        let pin = sys.join(Joint::pin("pin", sys.ground(), arm).axis(xyz(0, 0, 1))).unwrap();
        let law = HuntCrossley::new(&k, 1, damping);
        sys.add(&JointLimit::new(pin, Some((-0.5).into()), Some(0.5.into()), law)).unwrap();
        sys.load(symdyn::dynamics::Load::torque(&sys.frame(arm).unwrap(), sys.newtonian().z() * &tau));
        sys
    };
    // Pushed by tau against the upper limit: q = 0.5 + tau / k at rest.
    let sys = build(0.5);
    let (rhs, p) = compile(&sys, &[(&m, 1.0), (&l, 1.0), (&k, 1e4), (&tau, 2.0)]);
    let mut run = MechanicalSystem::new(&rhs, &p);
    let traj =
        Radau5::new(1e-9, 1e-12).integrate(&mut run, 0.0, &[0.0, 0.0], 30.0, &Output::at(&[30.0]), &mut []).unwrap();
    let q = traj.state(0).unwrap()[0];
    assert!((q - (0.5 + 2.0 / 1e4)).abs() < 1e-9, "{q}");
    // Free (no torque, no dissipation) at 1 rad/s: it bounces between the limits at the same speed.
    let sys = build(0.0);
    let (rhs, p) = compile(&sys, &[(&m, 1.0), (&l, 1.0), (&k, 1e6), (&tau, 0.0)]);
    let mut run = MechanicalSystem::new(&rhs, &p);
    let traj = DormandPrince::new(1e-10, 1e-12)
        .integrate(&mut run, 0.0, &[0.0, 1.0], 2.0, &Output::at(&[2.0]), &mut [])
        .unwrap();
    let x = traj.state(0).unwrap();
    // After 0.5 s to the upper limit and 1 s back across to the lower, it is at -0.5 + 0.5 - contact
    // time, moving up at 1 rad/s again.
    assert!((x[1] - 1.0).abs() < 1e-7, "{x:?}");
}

#[test]
fn bad_contacts_and_limits_are_typed_errors() {
    let mut sys = System::new();
    let m = Symbol::constant("m");
    let a = sys.particle("a", &m).unwrap();
    let b = sys.particle("b", &m).unwrap();
    sys.join(Joint::prismatic("ya", sys.ground(), a)).unwrap();
    let pin_b = sys.join(Joint::pin("pb", sys.ground(), b)).unwrap();
    let (ca, cb) = (sys.mass_center(a).unwrap(), sys.mass_center(b).unwrap());
    let law = || HuntCrossley::new(1e6, 1.5, 0.1);
    let floor = || Plane::new(sys.origin(), sys.newtonian().z()).unwrap();
    let invalid = |r: Result<&mut System, Error>| matches!(r.map(|_| ()), Err(Error::InvalidElement { .. }));
    let mut s = sys.clone();
    assert!(invalid(s.add(&Contact::with_ground(a, Collider::sphere(&ca, -1.0), floor(), law()))));
    assert!(invalid(s.add(&Contact::with_ground(a, Collider::sphere(&ca, 0.1), floor(), HuntCrossley::new(0, 1, 0)))));
    assert!(invalid(s.add(&Contact::with_ground(a, Collider::sphere(&ca, 0.1), floor(), HuntCrossley::new(1, 1, -1)))));
    let slip = Contact::with_ground(a, Collider::sphere(&ca, 0.1), floor(), law()).friction(Friction::new(0.5, 0));
    assert!(invalid(s.add(&slip)));
    let boxed = Collider::cuboid(&cb, [0.1.into(), 0.1.into(), 0.1.into()]);
    assert!(invalid(s.add(&Contact::between(a, Collider::sphere(&ca, 0.1), b, boxed, law()))));
    assert!(invalid(s.add(&Contact::between(
        a,
        Collider::capsule(&ca, &ca, 0.1),
        b,
        Collider::sphere(&cb, 0.1),
        law()
    ))));
    assert!(invalid(s.add(&Contact::between(a, Collider::sphere(&ca, 0.1), a, Collider::sphere(&ca, 0.1), law()))));
    assert!(matches!(Plane::new(sys.origin(), symdyn::kinematics::Vector::zero()), Err(Error::ZeroVector { .. })));
    assert!(invalid(s.add(&JointLimit::new(pin_b, Some(1.0.into()), Some((-1.0).into()), law()))));
    // None of the refused elements left a gap behind.
    assert!(s.gaps().is_empty());
    let _: Option<BodyId> = None;
}

#[test]
fn a_block_dragged_by_a_spring_sticks_and_slips_at_the_static_coefficient() {
    // A box on the floor pulled through a spring whose far end moves at 0.1 m/s: with a Stribeck
    // rise from mu = 0.3 to mu_s = 0.6 it sticks until the spring pulls mu_s m g, slips, sticks again.
    let [m, h, k, mu, g] = ["m", "h", "k", "mu", "g"].map(Symbol::constant);
    let pull = Symbol::input("F");
    let mut sys = System::new();
    let block = sys.rigid_body("block", &m, Inertia::principal(1, 1, 1)).unwrap();
    let slide = sys.join(Joint::planar("p", sys.ground(), block)).unwrap();
    let floor = Plane::new(sys.origin(), sys.newtonian().z()).unwrap();
    let center = sys.mass_center(block).unwrap();
    let friction = Friction::new(&mu, 1e-4).stribeck(0.6, 0.01);
    let contact = Contact::with_ground(
        block,
        Collider::cuboid(&center, [h.expr(), h.expr(), h.expr()]),
        floor,
        HuntCrossley::new(&k, 1, 0.02),
    )
    .friction(friction);
    sys.add(&contact).unwrap();
    sys.add(&symdyn::system::Actuator::new(&pull, (slide, 1))).unwrap();
    sys.gravity(-(sys.newtonian().z() * &g));
    let (rhs, p) = compile(&sys, &[(&m, 1.0), (&h, 0.1), (&k, 1e7), (&mu, 0.3), (&g, 9.81)]);
    let (k_spring, v_drive) = (100.0, 0.1);
    let spring = move |t: f64, x: &[f64]| k_spring * (v_drive * t - x[1]);
    let mut run = MechanicalSystem::new(&rhs, &p).with_inputs(move |t, x, r| r[0] = spring(t, x));
    let z0 = 0.1 - 9.81 / 4e7;
    let traj = Radau5::new(1e-8, 1e-11)
        .integrate(&mut run, 0.0, &[0.0, 0.0, z0, 0.0, 0.0, 0.0], 3.0, &Output::every(1), &mut [])
        .unwrap();
    // The spring's force along the run, and where the block breaks away: its speed rising through
    // 1 mm/s from rest (the regularization lets it creep slower than that while it sticks).
    let force: Vec<(f64, f64, f64)> = traj.samples().map(|(t, x)| (t, spring(t, x), x[4])).collect();
    let static_limit = 0.6 * 9.81;
    let breaks: Vec<f64> =
        force.windows(2).filter(|w| w[0].2.abs() < 1e-3 && w[1].2.abs() >= 1e-3).map(|w| w[1].1).collect();
    assert!(breaks.len() >= 3, "stick-slip cycles: {breaks:?}");
    for f in &breaks {
        // Break-away at the static coefficient, twice the kinetic: within 1 % of mu_s m g (friction
        // peaks at 0.595 m g near 1 mm/s, and the spring goes on stretching while the block picks up
        // speed through it).
        assert!((f / static_limit - 1.0).abs() < 0.01, "broke away at {f} against {static_limit}");
    }
    // Between slips it sticks: the block is at rest while the spring builds up again.
    let stuck = force.iter().filter(|(t, _, v)| *t > 1.0 && v.abs() < 1e-3).count();
    assert!(stuck > 10, "no sticking after the first slip");
}
