//! Regression tests for the integrators' hardening findings: each named after what a user hit.
//! Every one of these once panicked, hung, or answered with a wrong number or the wrong words.

use symdyn::Error;
use symdyn::integrate::{
    DormandPrince, Event, ExplicitRk, FixedSteps, FnSystem, OdeSystem, Output, Stop, Tolerance, Trajectory,
};

/// x' = 1.
fn ramp() -> impl OdeSystem {
    FnSystem::new(1, |_t, _x: &[f64], dx: &mut [f64]| {
        dx[0] = 1.0;
        Ok(())
    })
}

/// x'' = -x.
fn oscillator() -> impl OdeSystem {
    FnSystem::new(2, |_t, x: &[f64], dx: &mut [f64]| {
        dx[0] = x[1];
        dx[1] = -x[0];
        Ok(())
    })
}

fn dopri_error(dp: &DormandPrince, sys: &mut dyn OdeSystem, x0: &[f64]) -> Error {
    dp.integrate(sys, 0.0, x0, 1.0, &Output::every(1), &mut []).expect_err("refused").error
}

#[test]
fn dormand_prince_step_factors_out_of_order_or_nan_are_refused() {
    for factors in [(10.0, 0.2), (f64::NAN, 10.0), (0.2, f64::NAN), (0.0, 10.0), (0.2, f64::INFINITY), (1.5, 2.0)] {
        let dp = DormandPrince { factors, ..DormandPrince::default() };
        let e = dopri_error(&dp, &mut oscillator(), &[1.0, 0.0]);
        assert!(matches!(&e, Error::InvalidOption { what } if what.contains("step factors")), "{factors:?}: {e}");
    }
    for safety in [0.0, -1.0, f64::NAN, 2.0] {
        let dp = DormandPrince { safety, ..DormandPrince::default() };
        assert!(matches!(dopri_error(&dp, &mut oscillator(), &[1.0, 0.0]), Error::InvalidOption { .. }));
    }
    for beta in [f64::NAN, -0.1, 1.0] {
        let dp = DormandPrince { beta, ..DormandPrince::default() };
        assert!(matches!(dopri_error(&dp, &mut oscillator(), &[1.0, 0.0]), Error::InvalidOption { .. }));
    }
}

#[test]
fn dormand_prince_names_the_real_cause_of_a_failure() {
    let named = |dp: DormandPrince, x0: &[f64], what: &str| {
        let e = dopri_error(&dp, &mut oscillator(), x0);
        assert!(e.to_string().contains(what), "expected `{what}` in: {e}");
    };
    named(DormandPrince::new(0.0, 0.0), &[1.0, 0.0], "rtol and atol are both 0");
    named(DormandPrince { h0: Some(-1e-3), ..DormandPrince::default() }, &[1.0, 0.0], "first step h0");
    named(DormandPrince { h0: Some(f64::NAN), ..DormandPrince::default() }, &[1.0, 0.0], "first step h0");
    named(DormandPrince::default().with_max_step(0.0), &[1.0, 0.0], "h_max");
    named(DormandPrince::default().with_max_step(f64::NAN), &[1.0, 0.0], "h_max");
    // atol = 0 with a component at exactly 0 whose derivative is not: the component is named, and
    // it is not called non-finite.
    let e = dopri_error(&DormandPrince::new(1e-6, 0.0), &mut oscillator(), &[0.0, 1.0]);
    assert!(e.to_string().contains("atol = 0") && !e.to_string().contains("not finite"), "{e}");
    // A right-hand side that returns NaN is named as such, with the component.
    let mut nan = FnSystem::new(1, |t, _x: &[f64], dx: &mut [f64]| {
        dx[0] = if t > 0.5 { f64::NAN } else { 1.0 };
        Ok(())
    });
    let e = dopri_error(&DormandPrince::default(), &mut nan, &[0.0]);
    assert!(matches!(e, Error::NonFiniteDerivative { .. }), "{e}");
    let mut nan0 = FnSystem::new(1, |_t, _x: &[f64], dx: &mut [f64]| {
        dx[0] = f64::NAN;
        Ok(())
    });
    assert!(matches!(dopri_error(&DormandPrince::default(), &mut nan0, &[0.0]), Error::NonFiniteDerivative { .. }));
}

#[test]
fn huge_step_counts_grow_the_trajectory_as_steps_are_taken() {
    // A run that would need 8 TB preallocated ends early by a terminal event.
    for steps in [1_000_000_000usize, 1_000_000_000_000] {
        let mut ev = [Event::stop_when(|_t, x: &[f64]| x[0] - 0.5)];
        let tr = ExplicitRk::rk4().integrate(
            &mut ramp(),
            0.0,
            &[0.0],
            FixedSteps::new(0.01, steps),
            &Output::every(1),
            &mut ev,
        );
        let tr = tr.unwrap();
        assert!(matches!(tr.stop(), Some(Stop::Event { .. })));
        assert!((tr.last().unwrap().1[0] - 0.5).abs() < 1e-9 && tr.len() < 100);
    }
    // usize::MAX steps of 0.01 end near t = 1.8e17, where times cannot resolve the step: refused.
    let r = ExplicitRk::rk4().integrate(
        &mut ramp(),
        0.0,
        &[0.0],
        FixedSteps::new(0.01, usize::MAX),
        &Output::every(1),
        &mut [],
    );
    assert!(matches!(r.unwrap_err().error, Error::InvalidOption { .. }));
    // The fixed-size path (no events) with a failing system after a few steps: no preallocation either.
    let mut failing = FnSystem::new(1, |t, _x: &[f64], dx: &mut [f64]| {
        if t > 0.05 {
            return Err(Error::InvalidOption { what: "stop here".into() });
        }
        dx[0] = 1.0;
        Ok(())
    });
    let f = ExplicitRk::rk4().integrate(
        &mut failing,
        0.0,
        &[0.0],
        FixedSteps::new(0.01, 1 << 40),
        &Output::every(1),
        &mut [],
    );
    assert!(f.unwrap_err().trajectory.len() < 10);
}

#[test]
fn fixed_step_times_far_from_zero_are_refused_when_unresolvable() {
    // At t0 = 1e17 doubles are 16 apart: a step of 1 cannot be represented. Refused, not run with
    // repeated times and a state that moved 16 per step.
    let r =
        ExplicitRk::rk4().integrate(&mut ramp(), 1e17, &[0.0], FixedSteps::new(1.0, 10), &Output::every(1), &mut []);
    assert!(matches!(r.unwrap_err().error, Error::InvalidOption { what } if what.contains("too coarse")));
    // Where it is resolvable, times are t0 + k h exactly and the state is right.
    let tr = ExplicitRk::rk4()
        .integrate(&mut ramp(), 1e9, &[0.0], FixedSteps::new(0.1, 10), &Output::every(1), &mut [])
        .unwrap();
    for (k, t) in tr.times().iter().enumerate() {
        assert_eq!(*t, 1e9 + 0.1 * k as f64);
    }
    assert!((tr.last().unwrap().1[0] - 1.0).abs() < 1e-12);
}

#[test]
fn events_with_zero_or_nan_tolerance_at_time_zero_finish() {
    // The crossing step ends at t = 0 (the run starts at -1): bisection must stop at the numbers'
    // resolution for a zero tolerance; NaN is refused.
    let g = |_t: f64, x: &[f64]| x[0];
    let mut ev = [Event { tolerance: 0.0, ..Event::stop_when(g) }];
    let tr = ExplicitRk::rk4()
        .integrate(&mut ramp(), -1.0, &[-1.0], FixedSteps::new(0.25, 8), &Output::every(1), &mut ev)
        .unwrap();
    let Some(Stop::Event { t, .. }) = tr.stop() else { panic!("no event") };
    assert!(t.abs() < 1e-15, "{t}");
    let mut ev = [Event { tolerance: 0.0, ..Event::stop_when(g) }];
    let tr = DormandPrince::default().integrate(&mut ramp(), -1.0, &[-1.0], 1.0, &Output::every(1), &mut ev).unwrap();
    let Some(Stop::Event { t, .. }) = tr.stop() else { panic!("no event") };
    assert!(t.abs() < 1e-12, "{t}");
    for tol in [f64::NAN, -1.0, f64::INFINITY] {
        let mut ev = [Event { tolerance: tol, ..Event::stop_when(g) }];
        let r = ExplicitRk::rk4().integrate(
            &mut ramp(),
            -1.0,
            &[-1.0],
            FixedSteps::new(0.25, 8),
            &Output::every(1),
            &mut ev,
        );
        assert!(matches!(r.unwrap_err().error, Error::InvalidOption { .. }));
        let mut ev = [Event { tolerance: tol, ..Event::stop_when(g) }];
        let r = DormandPrince::default().integrate(&mut ramp(), -1.0, &[-1.0], 1.0, &Output::every(1), &mut ev);
        assert!(matches!(r.unwrap_err().error, Error::InvalidOption { .. }));
    }
}

#[test]
fn explicit_rk_checks_nodes_and_claimed_order() {
    let rk4_a = || vec![vec![], vec![0.5], vec![0.0, 0.5], vec![0.0, 0.0, 1.0]];
    let rk4_b = || vec![1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0];
    // RK4's weights with c = 0: the nodes disagree with the rows.
    let e = ExplicitRk::new("bad c", vec![0.0; 4], rk4_a(), rk4_b(), 4).unwrap_err();
    assert!(e.to_string().contains("row 1 of A sums to 0.5"), "{e}");
    // Euler claimed as order 99, and as order 2.
    assert!(ExplicitRk::new("Euler", vec![0.0], vec![vec![]], vec![1.0], 99).is_err());
    let e = ExplicitRk::new("Euler", vec![0.0], vec![vec![]], vec![1.0], 2).unwrap_err();
    assert!(e.to_string().contains("order-2 condition"), "{e}");
    assert!(ExplicitRk::new("Euler", vec![0.0], vec![vec![]], vec![1.0], 0).is_err());
    // Heun is order 2, not 3; RK4 is order 4, not 5; the 3/8 rule is order 4.
    let heun = |p| ExplicitRk::new("Heun", vec![0.0, 1.0], vec![vec![], vec![1.0]], vec![0.5, 0.5], p);
    assert!(heun(2).is_ok() && heun(3).is_err());
    let rk4 = |p| ExplicitRk::new("RK4", vec![0.0, 0.5, 0.5, 1.0], rk4_a(), rk4_b(), p);
    assert!(rk4(4).is_ok() && rk4(5).is_err());
    let three_eighths = ExplicitRk::new(
        "3/8",
        vec![0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0],
        vec![vec![], vec![1.0 / 3.0], vec![-1.0 / 3.0, 1.0], vec![1.0, -1.0, 1.0]],
        vec![0.125, 0.375, 0.375, 0.125],
        4,
    );
    assert!(three_eighths.is_ok());
    // A fourth-order-looking tableau with one weight perturbed keeps order 1 only.
    let mut b = rk4_b();
    b[1] += 1e-3;
    b[3] -= 1e-3;
    assert!(ExplicitRk::new("perturbed", vec![0.0, 0.5, 0.5, 1.0], rk4_a(), b.clone(), 2).is_err());
    assert!(ExplicitRk::new("perturbed", vec![0.0, 0.5, 0.5, 1.0], rk4_a(), b, 1).is_ok());
}

#[test]
fn trajectory_rows_of_the_wrong_length_are_refused() {
    let mut tr = Trajectory::new(vec!["x".into(), "v".into()]);
    assert!(tr.push(0.0, &[1.0, 2.0]).is_ok());
    assert!(matches!(tr.push(1.0, &[1.0]), Err(Error::LengthMismatch { expected: 2, got: 1, .. })));
    assert!(matches!(tr.push(1.0, &[1.0, 2.0, 3.0]), Err(Error::LengthMismatch { .. })));
    assert_eq!(tr.len(), 1);
    assert_eq!(tr.column("v").unwrap(), vec![2.0]);
}

#[test]
fn trajectory_state_of_an_empty_trajectory_is_none() {
    let tr = Trajectory::new(vec!["x".into()]);
    assert!(tr.state(0).is_none() && tr.last().is_none());
    let mut tr = tr;
    tr.push(0.0, &[1.0]).unwrap();
    assert_eq!(tr.state(0), Some(&[1.0][..]));
    assert!(tr.state(1).is_none() && tr.state(usize::MAX).is_none());
}

#[test]
fn read_csv_with_a_huge_state_count_is_a_parse_error() {
    for n in [2, 3, usize::MAX, usize::MAX - 1] {
        assert!(matches!(Trajectory::read_csv(&b"t,x\n0,1\n"[..], n), Err(Error::Parse { line: 1, .. })), "{n}");
    }
    assert_eq!(Trajectory::read_csv(&b"t,x\n0,1\n"[..], 1).unwrap().len(), 1);
}

#[test]
fn per_component_tolerances_of_the_wrong_length_are_refused() {
    let dp = DormandPrince::default().with_tolerances(Tolerance::Each(vec![1e-6]), Tolerance::All(1e-9));
    assert!(matches!(dopri_error(&dp, &mut oscillator(), &[1.0, 0.0]), Error::InvalidOption { .. }));
}
