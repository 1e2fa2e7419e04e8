//! The integrators: orders of accuracy measured against closed forms and tight references, the
//! chapter's cart-pole run against an independent reference, tolerances honoured, dense output to its
//! order, events located, and failures that keep their trajectory.

use symdyn::Error;
use symdyn::dynamics::{Gravity, kane, lagrange};
use symdyn::integrate::{
    DormandPrince, Event, ExplicitRk, FixedSteps, FnSystem, OdeSystem, Output, Stop, Tolerance, Trajectory,
};
use symdyn::models;
use symdyn::numeric::{Energy, MechanicalSystem, StateDerivative};

/// x'' = -x: x = cos t, x' = -sin t.
fn oscillator() -> impl OdeSystem {
    FnSystem::new(2, |_t, x: &[f64], dx: &mut [f64]| {
        dx[0] = x[1];
        dx[1] = -x[0];
        Ok(())
    })
}

/// y' = y cos t: y = exp(sin t) (non-autonomous, so the nodes c_i matter).
fn nonautonomous() -> impl OdeSystem {
    FnSystem::new(1, |t, y: &[f64], dy: &mut [f64]| {
        dy[0] = y[0] * t.cos();
        Ok(())
    })
}

fn final_error(sys: &mut dyn OdeSystem, rk: &ExplicitRk, x0: &[f64], t1: f64, steps: usize, exact: &[f64]) -> f64 {
    let traj =
        rk.integrate(sys, 0.0, x0, FixedSteps::new(t1 / steps as f64, steps), &Output::every(steps), &mut []).unwrap();
    let (_, x) = traj.last().unwrap();
    x.iter().zip(exact).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
}

#[test]
fn every_tableau_has_its_order_on_closed_forms() {
    let exact_osc = [2f64.cos(), -(2f64.sin())];
    let exact_na = [(2f64.sin()).exp()];
    for rk in
        [ExplicitRk::euler(), ExplicitRk::midpoint(), ExplicitRk::heun(), ExplicitRk::ralston3(), ExplicitRk::rk4()]
    {
        let want = 2f64.powi(rk.order() as i32);
        for (k, exact) in [&exact_osc[..], &exact_na[..]].iter().enumerate() {
            let x0: &[f64] = if k == 0 { &[1.0, 0.0] } else { &[1.0] };
            let e = |steps| {
                if k == 0 {
                    final_error(&mut oscillator(), &rk, x0, 2.0, steps, exact)
                } else {
                    final_error(&mut nonautonomous(), &rk, x0, 2.0, steps, exact)
                }
            };
            let (e1, e2) = (e(200), e(400));
            let ratio = e1 / e2;
            assert!(
                (ratio / want - 1.0).abs() < 0.1,
                "{}: halving h divides the error by {ratio}, not {want}",
                rk.name()
            );
        }
    }
}

fn cart_pole_rhs() -> (StateDerivative, symdyn::numeric::Parameters, models::CartPole) {
    let cp = models::cart_pole();
    let rhs = StateDerivative::new(&kane(&cp.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&cp.parameters()).unwrap();
    (rhs, p, cp)
}

#[test]
fn rk4_is_fourth_order_on_the_cart_pole_against_a_tight_reference() {
    // From a swinging state over one second (released from rest, the motion is too gentle at first for
    // the error to be in its asymptotic regime at these steps).
    let (rhs, p, _) = cart_pole_rhs();
    let x0 = [0.0, 0.5, 0.3, -0.4];
    let reference = DormandPrince::new(1e-13, 1e-15)
        .integrate(&mut MechanicalSystem::new(&rhs, &p), 0.0, &x0, 1.0, &Output::at(&[1.0]), &mut [])
        .unwrap();
    let exact = reference.state(0).unwrap().to_vec();
    let e = |steps| final_error(&mut MechanicalSystem::new(&rhs, &p), &ExplicitRk::rk4(), &x0, 1.0, steps, &exact);
    let ratio = e(200) / e(400);
    assert!((ratio / 16.0 - 1.0).abs() < 0.1, "ratio {ratio}");
}

#[test]
fn dormand_prince_is_fifth_order_with_fixed_steps() {
    // A tolerance no step can fail and a step cap: steps of exactly h.
    let fixed = |h: f64| DormandPrince { h0: Some(h), h_max: h, ..DormandPrince::new(1e30, 1e30) };
    let err = |h: f64| {
        let tr =
            fixed(h).integrate(&mut oscillator(), 0.0, &[1.0, 0.0], 2.0, &Output::every(1_000_000), &mut []).unwrap();
        let (_, x) = tr.last().unwrap();
        (x[0] - 2f64.cos()).abs().max((x[1] + 2f64.sin()).abs())
    };
    let ratio = err(0.02) / err(0.01);
    assert!((ratio / 32.0 - 1.0).abs() < 0.15, "ratio {ratio}");
    let (rhs, p, _) = cart_pole_rhs();
    let x0 = [0.0, 0.5, 0.3, -0.4];
    let reference = DormandPrince::new(1e-13, 1e-15)
        .integrate(&mut MechanicalSystem::new(&rhs, &p), 0.0, &x0, 2.0, &Output::at(&[2.0]), &mut [])
        .unwrap();
    let cp_err = |h: f64| {
        let tr = fixed(h)
            .integrate(&mut MechanicalSystem::new(&rhs, &p), 0.0, &x0, 2.0, &Output::every(1_000_000), &mut [])
            .unwrap();
        tr.last().unwrap().1.iter().zip(reference.state(0).unwrap()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
    };
    let ratio = cp_err(0.01) / cp_err(0.005);
    assert!((ratio / 32.0 - 1.0).abs() < 0.15, "cart-pole ratio {ratio}");
}

#[test]
fn the_chapters_cart_pole_run_matches_the_independent_reference() {
    // 10 s of RK4 at h = 1 ms from theta = 0.1 rad, F_c = 0. The reference state is the anchors'
    // (`bench_cartpole.c`, REF: a tight independent integration), to which their hand-written C RK4 comes
    // within 8.4e-12 with an energy drift of 1.4e-11 J.
    let (rhs, p, cp) = cart_pole_rhs();
    let traj = ExplicitRk::rk4()
        .integrate(
            &mut MechanicalSystem::new(&rhs, &p),
            0.0,
            &[0.0, 0.1, 0.0, 0.0],
            FixedSteps::new(1e-3, 10_000),
            &Output::every(1),
            &mut [],
        )
        .unwrap();
    assert_eq!(traj.len(), 10_001);
    let (t, x) = traj.last().unwrap();
    assert!((t - 10.0).abs() < 1e-12);
    let reference = [-0.011407290575, 2.783174007536, 0.330803122846, 7.771528150727];
    for k in 0..4 {
        assert!((x[k] - reference[k]).abs() < 1e-9, "{k}: {} vs {}", x[k], reference[k]);
    }
    let energy = Energy::new(&cp.model, rhs.layout()).unwrap();
    let e = energy.along(&traj, &p, |_, _| vec![0.0]).unwrap();
    let drift = e[e.len() - 1] - e[0];
    assert!(drift.abs() <= 2e-11, "energy drift {drift:e} J");
    // The energy at the start, by hand: V = m_B g L cos(0.1), K = 0.
    assert!((e[0] - 1.0 * 9.8 * 0.5 * 0.1f64.cos()).abs() < 1e-14);
}

#[test]
fn dormand_prince_honours_its_tolerance_on_the_double_pendulum() {
    let dp = models::double_pendulum();
    let eom = lagrange(&dp.model, Gravity::Potential).unwrap();
    let rhs = StateDerivative::new(&eom).unwrap();
    let p = rhs
        .layout()
        .bind()
        .set("m1", 1.0)
        .set("m2", 1.0)
        .set("l1", 1.0)
        .set("l2", 1.0)
        .set("g", 9.81)
        .finish()
        .unwrap();
    let energy = Energy::new(&dp.model, rhs.layout()).unwrap();
    let x0 = [1.0, -0.5, 0.0, 0.0];
    let e0 = energy.at(0.0, &x0, &[], &p).unwrap();
    let mut errors = Vec::new();
    for rtol in [1e-6, 1e-8, 1e-10] {
        let tr = DormandPrince::new(rtol, rtol * 1e-2)
            .integrate(&mut MechanicalSystem::new(&rhs, &p), 0.0, &x0, 10.0, &Output::every(1), &mut [])
            .unwrap();
        let e = energy.along(&tr, &p, |_, _| vec![]).unwrap();
        let worst = e.iter().map(|v| (v - e0).abs()).fold(0.0, f64::max);
        errors.push(worst);
        assert!(worst < 1e3 * rtol * e0.abs().max(1.0), "rtol {rtol}: energy error {worst:e}");
    }
    // The error follows the tolerance: two decades of rtol buy at least one decade of energy error.
    assert!(errors[1] < errors[0] / 10.0 && errors[2] < errors[1] / 10.0, "{errors:?}");
}

#[test]
fn dense_output_matches_steps_taken_to_the_requested_times() {
    // Output at requested times by the interpolant against runs that end exactly there.
    let times = [0.37, 1.21, 2.5, 3.999];
    let dp = DormandPrince::new(1e-6, 1e-9);
    let dense = dp.integrate(&mut oscillator(), 0.0, &[1.0, 0.0], 4.0, &Output::at(&times), &mut []).unwrap();
    assert_eq!(dense.len(), times.len());
    for (i, t) in times.iter().enumerate() {
        let exact = [t.cos(), -t.sin()];
        let stepped =
            dp.integrate(&mut oscillator(), 0.0, &[1.0, 0.0], *t, &Output::every(1_000_000), &mut []).unwrap();
        let (_, xs) = stepped.last().unwrap();
        for k in 0..2 {
            // Both within the tolerance of the truth, and of each other.
            assert!((dense.state(i).unwrap()[k] - exact[k]).abs() < 1e-5, "dense {k} at {t}");
            assert!((dense.state(i).unwrap()[k] - xs[k]).abs() < 1e-5, "dense vs stepped {k} at {t}");
        }
        assert_eq!(dense.times()[i], *t);
    }
    // The interpolant's order: with steps of exactly h, the error at mid-step scales like h^5 (local order
    // of the fourth-order interpolant) once the global error (h^5 too) is subtracted out by comparing with
    // the exact solution: halving h divides it by about 32.
    let fixed = |h: f64| DormandPrince { h0: Some(h), h_max: h, ..DormandPrince::new(1e30, 1e30) };
    let mid_err = |h: f64| {
        let t = 1.0 + 0.5 * h;
        let tr = fixed(h).integrate(&mut oscillator(), 0.0, &[1.0, 0.0], 2.0, &Output::at(&[t]), &mut []).unwrap();
        (tr.state(0).unwrap()[0] - t.cos()).abs()
    };
    let ratio = mid_err(0.04) / mid_err(0.02);
    assert!(ratio > 16.0 && ratio < 40.0, "ratio {ratio}");
}

#[test]
fn rk4_output_at_times_is_a_partial_step() {
    let rk = ExplicitRk::rk4();
    let tr = rk
        .integrate(
            &mut oscillator(),
            0.0,
            &[1.0, 0.0],
            FixedSteps::new(0.01, 300),
            &Output::at(&[0.0, 0.005, 1.0, 2.995]),
            &mut [],
        )
        .unwrap();
    assert_eq!(tr.times(), &[0.0, 0.005, 1.0, 2.995]);
    for i in 0..4 {
        let t = tr.times()[i];
        assert!((tr.state(i).unwrap()[0] - t.cos()).abs() < 1e-9, "{t}");
    }
}

#[test]
fn a_terminal_event_stops_the_cart_pole_when_the_pole_is_horizontal() {
    let (rhs, p, _) = cart_pole_rhs();
    let mut events = [Event::stop_when(|_t, x: &[f64]| x[1] - std::f64::consts::FRAC_PI_2)];
    let rk = ExplicitRk::rk4()
        .integrate(
            &mut MechanicalSystem::new(&rhs, &p),
            0.0,
            &[0.0, 0.1, 0.0, 0.0],
            FixedSteps::new(1e-3, 10_000),
            &Output::every(1),
            &mut events,
        )
        .unwrap();
    let Some(Stop::Event { index: 0, t }) = rk.stop().cloned() else { panic!("no stop: {:?}", rk.stop()) };
    let (tl, xl) = rk.last().unwrap();
    assert_eq!(tl, t);
    assert!((xl[1] - std::f64::consts::FRAC_PI_2).abs() < 1e-9, "theta at the stop {}", xl[1]);
    let mut events = [Event::stop_when(|_t, x: &[f64]| x[1] - std::f64::consts::FRAC_PI_2)];
    let dp = DormandPrince::new(1e-11, 1e-13)
        .integrate(
            &mut MechanicalSystem::new(&rhs, &p),
            0.0,
            &[0.0, 0.1, 0.0, 0.0],
            10.0,
            &Output::every(1),
            &mut events,
        )
        .unwrap();
    let Some(Stop::Event { t: t2, .. }) = dp.stop().cloned() else { panic!("no stop") };
    assert!((t - t2).abs() < 1e-8, "RK4 {t} vs Dormand-Prince {t2}");
    assert!(t > 0.5 && t < 1.5, "{t}");
}

#[test]
fn a_non_terminal_event_is_recorded_at_every_crossing() {
    let mut events = [Event::record_when(|_t, x: &[f64]| x[0]).direction(symdyn::integrate::Direction::Falling)];
    let tr = ExplicitRk::rk4()
        .integrate(
            &mut oscillator(),
            0.0,
            &[1.0, 0.0],
            FixedSteps::new(1e-3, 13_000),
            &Output::every(1000),
            &mut events,
        )
        .unwrap();
    // cos t falls through zero at pi/2 and 5 pi/2 before t = 13 (and rises at 3 pi/2, 7 pi/2: not counted).
    let hits: Vec<f64> = tr.events().iter().map(|(_, t)| *t).collect();
    assert_eq!(hits.len(), 2, "{hits:?}");
    for (h, want) in hits.iter().zip([0.5, 2.5]) {
        assert!((h - want * std::f64::consts::PI).abs() < 1e-9);
    }
}

#[test]
fn a_failed_run_keeps_its_trajectory_and_names_where() {
    let mut sys = FnSystem::new(1, |t, _x: &[f64], dx: &mut [f64]| {
        if t > 0.5 {
            return Err(Error::SingularMassMatrix { state: "[x=...]".into() });
        }
        dx[0] = 1.0;
        Ok(())
    })
    .with_names(&["x"]);
    let f = ExplicitRk::rk4()
        .integrate(&mut sys, 0.0, &[0.0], FixedSteps::new(0.1, 10), &Output::every(1), &mut [])
        .unwrap_err();
    assert!(matches!(f.error, Error::SingularMassMatrix { .. }));
    assert!((f.t - 0.5).abs() < 1e-12, "{}", f.t);
    assert!((f.state[0] - 0.5).abs() < 1e-12);
    assert_eq!(f.trajectory.len(), 6);
    assert!(f.to_string().starts_with("simulation failed at t = 0.5 from [x=0.4999"), "{f}");
    let f = DormandPrince::default().integrate(&mut sys, 0.0, &[0.0], 1.0, &Output::every(1), &mut []).unwrap_err();
    assert!(f.t <= 0.5 && f.trajectory.len() >= 2);
}

#[test]
fn a_blow_up_underflows_the_step_and_a_step_limit_stops_the_run() {
    // y' = y^2, y(0) = 1: y = 1/(1 - t) blows up at t = 1.
    let mut sys = FnSystem::new(1, |_t, y: &[f64], dy: &mut [f64]| {
        dy[0] = y[0] * y[0];
        Ok(())
    });
    let f =
        DormandPrince::new(1e-8, 1e-8).integrate(&mut sys, 0.0, &[1.0], 2.0, &Output::every(1), &mut []).unwrap_err();
    assert!(matches!(f.error, Error::StepSizeUnderflow { .. } | Error::TooManySteps { .. }), "{}", f.error);
    assert!((f.t - 1.0).abs() < 1e-3, "{}", f.t);
    let f = DormandPrince::new(1e-8, 1e-8)
        .with_max_steps(10)
        .integrate(&mut oscillator(), 0.0, &[1.0, 0.0], 100.0, &Output::every(1), &mut [])
        .unwrap_err();
    assert_eq!(f.error, Error::TooManySteps { t: f.t, steps: 10 });
    // RK4 through the blow-up: the state stops being finite, and the error says which component.
    let f = ExplicitRk::rk4()
        .integrate(&mut sys, 0.0, &[1.0], FixedSteps::new(0.1, 30), &Output::every(1), &mut [])
        .unwrap_err();
    assert!(matches!(f.error, Error::NonFiniteState { .. }), "{}", f.error);
}

#[test]
fn bad_settings_are_typed_errors() {
    let rk = ExplicitRk::rk4();
    let bad = |r: Result<Trajectory, Box<symdyn::integrate::SimulationFailure>>| r.unwrap_err().error;
    assert!(matches!(
        bad(rk.integrate(&mut oscillator(), 0.0, &[1.0], FixedSteps::new(0.1, 3), &Output::every(1), &mut [])),
        Error::LengthMismatch { .. }
    ));
    assert!(matches!(
        bad(rk.integrate(
            &mut oscillator(),
            0.0,
            &[f64::NAN, 0.0],
            FixedSteps::new(0.1, 3),
            &Output::every(1),
            &mut []
        )),
        Error::NonFiniteValue { .. }
    ));
    assert!(matches!(
        bad(rk.integrate(&mut oscillator(), 0.0, &[1.0, 0.0], FixedSteps::new(0.0, 3), &Output::every(1), &mut [])),
        Error::InvalidOption { .. }
    ));
    assert!(matches!(
        bad(rk.integrate(&mut oscillator(), 0.0, &[1.0, 0.0], FixedSteps::new(0.1, 3), &Output::at(&[5.0]), &mut [])),
        Error::InvalidOption { .. }
    ));
    let dp = DormandPrince::new(1e-6, 1e-9);
    assert!(matches!(
        bad(dp.integrate(&mut oscillator(), 1.0, &[1.0, 0.0], 0.5, &Output::every(1), &mut [])),
        Error::InvalidOption { .. }
    ));
    let each = dp.clone().with_tolerances(Tolerance::Each(vec![1e-6]), Tolerance::All(1e-9));
    assert!(matches!(
        bad(each.integrate(&mut oscillator(), 0.0, &[1.0, 0.0], 1.0, &Output::every(1), &mut [])),
        Error::InvalidOption { .. }
    ));
    assert!(ExplicitRk::new("bad", vec![0.0], vec![vec![]], vec![0.5], 1).is_err());
    assert!(ExplicitRk::new("bad", vec![0.0, 1.0], vec![vec![], vec![]], vec![0.5, 0.5], 1).is_err());
    // Per-component tolerances that fit are fine.
    let ok = dp.with_tolerances(Tolerance::Each(vec![1e-8, 1e-6]), Tolerance::Each(vec![1e-10, 1e-9]));
    assert!(ok.integrate(&mut oscillator(), 0.0, &[1.0, 0.0], 1.0, &Output::every(1), &mut []).is_ok());
}
