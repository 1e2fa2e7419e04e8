//! Simulating constrained systems: projection keeps the constraint residuals at the tolerance over
//! long runs where they would drift, energy is conserved, and every integrator honours the projection.

use symdyn::dynamics::kane;
use symdyn::integrate::{DormandPrince, ExplicitRk, FixedSteps, Output};
use symdyn::models::{bicycle, four_bar, rolling_disc};
use symdyn::numeric::{DriftControl, Energy, MechanicalSystem, StateDerivative};

#[test]
fn four_bar_projection_holds_the_loop_over_a_long_run_and_energy_is_conserved() {
    let fb = four_bar();
    let rhs = StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&fb.parameters()).unwrap();
    let x0 = rhs.make_consistent(0.0, &fb.initial_guess(), &p).unwrap();
    let energy = Energy::new(&fb.model, rhs.layout()).unwrap();
    let e0 = energy.at(0.0, &x0, &[], &p).unwrap();
    let mut sys = MechanicalSystem::new(&rhs, &p);
    let traj = ExplicitRk::rk4()
        .integrate(&mut sys, 0.0, &x0, FixedSteps::new(1e-3, 100_000), &Output::every(100), &mut [])
        .unwrap();
    let res = sys.residuals_along(&traj).unwrap();
    let worst = res.iter().map(|r| r.max()).fold(0.0, f64::max);
    assert!(worst <= 1e-11, "residual {worst:e} over 100 s");
    assert!(sys.projection_iterations() > 0);
    let e = energy.along(&traj, &p, |_, _| Vec::new()).unwrap();
    let drift = e.iter().map(|v| (v - e0).abs()).fold(0.0, f64::max);
    assert!(drift < 1e-6 * e0.abs().max(1.0), "energy drift {drift:e}");
    // Without projection the same run leaves the loop.
    let mut free = MechanicalSystem::new(&rhs, &p).with_drift_control(DriftControl::None);
    let traj = ExplicitRk::rk4()
        .integrate(&mut free, 0.0, &x0, FixedSteps::new(1e-3, 100_000), &Output::every(100), &mut [])
        .unwrap();
    let drifted = free.residuals_along(&traj).unwrap().iter().map(|r| r.max()).fold(0.0, f64::max);
    assert!(drifted > 100.0 * worst, "without projection {drifted:e}, with {worst:e}");
}

#[test]
fn adaptive_integration_projects_too() {
    let fb = four_bar();
    let rhs = StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&fb.parameters()).unwrap();
    let x0 = rhs.make_consistent(0.0, &fb.initial_guess(), &p).unwrap();
    let mut sys = MechanicalSystem::new(&rhs, &p);
    let dp = DormandPrince::new(1e-6, 1e-6);
    let traj = dp.integrate(&mut sys, 0.0, &x0, 20.0, &Output::every(1), &mut []).unwrap();
    let worst = sys.residuals_along(&traj).unwrap().iter().map(|r| r.max()).fold(0.0, f64::max);
    assert!(worst <= 1e-11, "{worst:e}");
}

#[test]
fn rolling_disc_conserves_energy_and_rolls() {
    let disc = rolling_disc();
    let rhs = StateDerivative::new(&kane(&disc.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&disc.parameters()).unwrap();
    let x0 = rhs.make_consistent(0.0, &[0.0, 0.2, 0.0, 0.0, 0.0, 0.5, 6.0, 1.0, 0.0, 0.0], &p).unwrap();
    let energy = Energy::new(&disc.model, rhs.layout()).unwrap();
    let e0 = energy.at(0.0, &x0, &[], &p).unwrap();
    let mut sys = MechanicalSystem::new(&rhs, &p);
    let traj = ExplicitRk::rk4()
        .integrate(&mut sys, 0.0, &x0, FixedSteps::new(1e-3, 10_000), &Output::every(100), &mut [])
        .unwrap();
    let worst = sys.residuals_along(&traj).unwrap().iter().map(|r| r.velocity).fold(0.0, f64::max);
    assert!(worst < 1e-12, "{worst:e}");
    let e = energy.along(&traj, &p, |_, _| Vec::new()).unwrap();
    let drift = e.iter().map(|v| (v - e0).abs()).fold(0.0, f64::max);
    assert!(drift < 1e-7 * e0.abs(), "energy drift {drift:e} of {e0}");
}

#[test]
fn bicycle_runs_upright_above_the_weave_speed_and_holds_its_contact() {
    let bike = bicycle();
    let rhs = StateDerivative::new(&kane(&bike.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&bike.benchmark()).unwrap();
    // 5 m/s lies in the self-stable range: a lean disturbance dies out.
    let mut x = bike.upright(5.0, &p).unwrap();
    x[8 + 3] = 0.5;
    let x0 = rhs.make_consistent(0.0, &x, &p).unwrap();
    let mut sys = MechanicalSystem::new(&rhs, &p);
    let traj = ExplicitRk::rk4()
        .integrate(&mut sys, 0.0, &x0, FixedSteps::new(1e-3, 10_000), &Output::every(100), &mut [])
        .unwrap();
    let worst = sys.residuals_along(&traj).unwrap().iter().map(|r| r.max()).fold(0.0, f64::max);
    assert!(worst <= 1e-11, "{worst:e}");
    let last = traj.state(traj.len() - 1).unwrap();
    let peak = (0..traj.len()).map(|k| traj.state(k).unwrap()[3].abs()).fold(0.0, f64::max);
    // The slowest mode at 5 m/s decays as exp(-0.32 t): after 10 s, a few percent of the peak.
    assert!(last[3].abs() < 0.1 * peak && last[8 + 3].abs() < 0.1 * peak, "roll {} of peak {peak}", last[3]);
    assert!(last[0] > 40.0, "it went forward: {}", last[0]);
}

#[test]
fn bead_on_a_rotating_rod_follows_the_closed_form() {
    // A bead free to slide on a rod turning at a prescribed rate w about n_z (no gravity): the rheonomic
    // constraint y cos(w t) - x sin(w t) = 0 keeps it on the rod, and r'' = w^2 r gives
    // r(t) = r0 cosh(w t) from rest along the rod.
    use symdyn::dynamics::{Body, ModelBuilder};
    use symdyn::kinematics::{Frame, Point};
    use symdyn::symbolic::Symbol;
    let (x, y) = (Symbol::coordinate("x"), Symbol::coordinate("y"));
    let (m, w, t) = (Symbol::constant("m"), Symbol::constant("w"), Symbol::time("t"));
    let n = Frame::newtonian("N");
    let o = Point::fixed_in("O", &n);
    let bead = o.locate("P", &(n.x() * x.expr()) + &(n.y() * y.expr()));
    let angle = w.expr() * t.expr();
    let model = ModelBuilder::new(&n)
        .origin(&o)
        .coordinates(&[x.clone(), y.clone()])
        .body(Body::particle("P", &bead, m.expr()))
        .configuration_constraints(&[y.expr() * angle.cos() - x.expr() * angle.sin()])
        .dependent_coordinates(std::slice::from_ref(&y))
        .dependent_speeds(&[y.dt_n(1)])
        .build()
        .unwrap();
    let rhs = StateDerivative::new(&kane(&model).unwrap()).unwrap();
    let p = rhs.layout().bind().set("m", 2.0).set("w", 0.5).finish().unwrap();
    let x0 = rhs.make_consistent(0.0, &[1.0, 0.0, 0.0, 0.0], &p).unwrap();
    assert!((x0[3] - 0.5).abs() < 1e-15, "y' = w r at t = 0: {}", x0[3]);
    let mut sys = MechanicalSystem::new(&rhs, &p);
    let traj = ExplicitRk::rk4()
        .integrate(&mut sys, 0.0, &x0, FixedSteps::new(1e-3, 2000), &Output::every(100), &mut [])
        .unwrap();
    for k in 0..traj.len() {
        let (tk, s) = (traj.times()[k], traj.state(k).unwrap());
        let r = (0.5 * tk).cosh();
        assert!(
            (s[0] - r * (0.5 * tk).cos()).abs() < 1e-10 && (s[1] - r * (0.5 * tk).sin()).abs() < 1e-10,
            "t = {tk}: {s:?}"
        );
    }
}
