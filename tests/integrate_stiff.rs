//! The implicit integrators, Radau IIA (order 5) and variable-order BDF, against closed-form
//! solutions: a stiff problem tracking a known curve, the order of accuracy as the tolerance tightens,
//! dense output and events on a falling body, the exact Jacobian of a compiled model against
//! differences, constraints kept by projection, Robertson's kinetics against the published reference,
//! and every bad setting or failing system as a typed error.

use symdyn::Error;
use symdyn::dynamics::kane;
use symdyn::integrate::{
    Bdf, DormandPrince, Event, FnSystem, OdeSystem, Output, Radau5, SimulationFailure, Tolerance, Trajectory,
};
use symdyn::numeric::{MechanicalSystem, StateDerivative};

/// Either implicit method with the same settings.
#[derive(Clone, Copy, Debug)]
enum Method {
    Radau,
    Bdf,
}

const METHODS: [Method; 2] = [Method::Radau, Method::Bdf];

/// Settings beyond the tolerances.
#[derive(Clone, Debug, Default)]
struct Extra {
    atol: Option<Tolerance>,
    max_steps: Option<usize>,
    h0: Option<f64>,
}

impl Method {
    #[allow(clippy::too_many_arguments)]
    fn run_with(
        self,
        rtol: f64,
        atol: f64,
        extra: Extra,
        sys: &mut dyn OdeSystem,
        x0: &[f64],
        t1: f64,
        out: &Output,
        events: &mut [Event<'_>],
    ) -> Result<Trajectory, Box<SimulationFailure>> {
        let atol = extra.atol.unwrap_or(Tolerance::All(atol));
        match self {
            Method::Radau => {
                let mut m = Radau5::new(rtol, 0.0).with_tolerances(Tolerance::All(rtol), atol);
                m.max_steps = extra.max_steps.unwrap_or(m.max_steps);
                m.h0 = extra.h0;
                m.integrate(sys, 0.0, x0, t1, out, events)
            }
            Method::Bdf => {
                let mut m = Bdf::new(rtol, 0.0).with_tolerances(Tolerance::All(rtol), atol);
                m.max_steps = extra.max_steps.unwrap_or(m.max_steps);
                m.h0 = extra.h0;
                m.integrate(sys, 0.0, x0, t1, out, events)
            }
        }
    }
    #[allow(clippy::too_many_arguments)]
    fn run(
        self,
        rtol: f64,
        atol: f64,
        sys: &mut dyn OdeSystem,
        x0: &[f64],
        t1: f64,
        out: &Output,
        events: &mut [Event<'_>],
    ) -> Result<Trajectory, Box<SimulationFailure>> {
        self.run_with(rtol, atol, Extra::default(), sys, x0, t1, out, events)
    }
}

/// `y' = lambda (y - cos t) - sin t`, `y(0) = 1`: the solution is `cos t` for every lambda.
fn prothero_robinson(lambda: f64) -> impl OdeSystem {
    FnSystem::new(1, move |t, y: &[f64], dy: &mut [f64]| {
        dy[0] = lambda * (y[0] - t.cos()) - t.sin();
        Ok(())
    })
}

#[test]
fn a_very_stiff_problem_is_solved_in_few_steps_to_its_tolerance() {
    for (method, most_steps) in METHODS.into_iter().zip([200, 1500]) {
        for lambda in [-1e3, -1e6, -1e9] {
            let traj = method
                .run(1e-8, 1e-10, &mut prothero_robinson(lambda), &[1.0], 10.0, &Output::every(1), &mut [])
                .unwrap();
            let worst = traj.samples().map(|(t, y)| (y[0] - t.cos()).abs()).fold(0.0, f64::max);
            assert!(worst < 1e-7, "{method:?} lambda {lambda}: {worst:e}");
            // The step is set by the smooth solution, not by lambda.
            assert!(traj.step_stats().0 < most_steps, "{method:?} lambda {lambda}: {:?}", traj.step_stats());
        }
    }
    // Dormand-Prince on the same problem is held to |h lambda| < 3.3.
    let dp = DormandPrince::new(1e-8, 1e-10)
        .integrate(&mut prothero_robinson(-1e6), 0.0, &[1.0], 0.1, &Output::every(1), &mut [])
        .unwrap();
    assert!(dp.step_stats().0 > 20_000, "{:?}", dp.step_stats());
}

#[test]
fn the_error_falls_with_the_tolerance_at_the_methods_order() {
    // A non-stiff oscillator, x = cos t: the global error follows the tolerance down. Order 5 (Radau,
    // and BDF at its highest order): a hundred times tighter costs about 100^(1/5) = 2.5 times the
    // steps, not 100. BDF's global error stays within a few times its tolerance.
    for (method, last) in METHODS.into_iter().zip([1e-8, 1e-7]) {
        let mut errors = Vec::new();
        for rtol in [1e-4, 1e-6, 1e-8, 1e-10] {
            let mut sys = FnSystem::new(2, |_t, x: &[f64], dx: &mut [f64]| {
                dx[0] = x[1];
                dx[1] = -x[0];
                Ok(())
            });
            let traj = method.run(rtol, rtol, &mut sys, &[1.0, 0.0], 10.0, &Output::at(&[10.0]), &mut []).unwrap();
            let y = traj.state(0).unwrap();
            errors.push(((y[0] - 10f64.cos()).abs().max((y[1] + 10f64.sin()).abs()), traj.step_stats().0));
        }
        for w in errors.windows(2) {
            assert!(w[1].0 < w[0].0 / 10.0, "{method:?} {errors:?}");
            assert!((w[1].1 as f64) < 4.0 * w[0].1 as f64, "{method:?} {errors:?}");
        }
        assert!(errors[3].0 < last, "{method:?} {errors:?}");
    }
}

#[test]
fn dense_output_and_events_land_on_the_closed_form() {
    // A body falling from 10 m: x = 10 - g t^2 / 2, ground at t = sqrt(20 / g).
    let g = 9.81;
    let fall = || {
        FnSystem::new(2, move |_t, x: &[f64], dx: &mut [f64]| {
            dx[0] = x[1];
            dx[1] = -g;
            Ok(())
        })
    };
    let times: Vec<f64> = (0..=10).map(|k| 0.1 * k as f64).collect();
    // BDF starts at order 1, whose first steps' errors carry to the end: held to the tolerance,
    // rtol |x| = 1e-8.
    for (method, within) in METHODS.into_iter().zip([1e-10, 1e-8]) {
        let traj = method.run(1e-9, 1e-12, &mut fall(), &[10.0, 0.0], 1.0, &Output::at(&times), &mut []).unwrap();
        assert_eq!(traj.len(), times.len());
        for (t, x) in traj.samples() {
            assert!((x[0] - (10.0 - 0.5 * g * t * t)).abs() < within, "{method:?} t = {t}: {x:?}");
        }
        let mut ground = [Event::stop_when(|_t, x: &[f64]| x[0])];
        let traj = method.run(1e-9, 1e-12, &mut fall(), &[10.0, 0.0], 5.0, &Output::every(1), &mut ground).unwrap();
        let (t_hit, x) = traj.last().unwrap();
        assert!((t_hit - (20.0 / g).sqrt()).abs() < 1e-9, "{method:?} {t_hit}");
        assert!(x[0].abs() < 1e-8, "{method:?}");
    }
}

#[test]
fn a_compiled_models_jacobian_is_exact_and_agrees_with_differences() {
    let cp = symdyn::models::cart_pole();
    let rhs = StateDerivative::new(&kane(&cp.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&cp.parameters()).unwrap();
    // With a feedback law, the inputs' dependence on the state joins the Jacobian.
    let mut sys = MechanicalSystem::new(&rhs, &p).with_inputs(|_t, x, r| r[0] = -3.0 * x[0] + 40.0 * x[1] - x[3]);
    for x in [[0.0, 0.1, 0.0, 0.0], [0.3, -1.2, 0.5, 2.0], [-1.0, 2.5, -0.7, 0.4]] {
        let mut jac = vec![0.0; 16];
        assert!(sys.jacobian(0.0, &x, &mut jac).unwrap());
        let (mut f0, mut f1) = ([0.0; 4], [0.0; 4]);
        sys.rhs(0.0, &x, &mut f0).unwrap();
        for j in 0..4 {
            let d = 1e-7;
            let mut xp = x;
            xp[j] += d;
            let mut xm = x;
            xm[j] -= d;
            sys.rhs(0.0, &xp, &mut f1).unwrap();
            let mut fm = [0.0; 4];
            sys.rhs(0.0, &xm, &mut fm).unwrap();
            for i in 0..4 {
                let fd = (f1[i] - fm[i]) / (2.0 * d);
                assert!(
                    (jac[i * 4 + j] - fd).abs() < 1e-5 * fd.abs().max(1.0),
                    "J[{i}][{j}] {} against {fd}",
                    jac[i * 4 + j]
                );
            }
        }
    }
}

#[test]
fn a_closed_loop_stays_on_its_constraints() {
    let fb = symdyn::models::four_bar();
    let rhs = StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&fb.parameters()).unwrap();
    let x0 = rhs.make_consistent(0.0, &fb.initial_guess(), &p).unwrap();
    let mut sys = MechanicalSystem::new(&rhs, &p);
    // Dormand-Prince at a tight tolerance: each implicit method agrees with it on the final state.
    let dp = DormandPrince::new(1e-11, 1e-13).integrate(&mut sys, 0.0, &x0, 2.0, &Output::at(&[2.0]), &mut []).unwrap();
    for (method, within) in METHODS.into_iter().zip([1e-6, 1e-5]) {
        let traj = method.run(1e-8, 1e-10, &mut sys, &x0, 2.0, &Output::every(1), &mut []).unwrap();
        let worst = sys.residuals_along(&traj).unwrap().iter().map(|r| r.max()).fold(0.0, f64::max);
        assert!(worst < 1e-11, "{method:?} {worst:e}");
        let (a, b) = (traj.last().unwrap().1, dp.last().unwrap().1);
        assert!(a.iter().zip(b).all(|(u, v)| (u - v).abs() < within), "{method:?} {a:?} against {b:?}");
    }
}

#[test]
fn robertson_reaches_1e11_within_1e_6_of_the_reference() {
    // Hairer and Wanner's test-set value at t = 1e11.
    let reference = [2.083340149701255e-08, 8.333360770334713e-14, 0.999999979166505];
    let mut sys = FnSystem::new(3, |_t, y: &[f64], dy: &mut [f64]| {
        dy[0] = -0.04 * y[0] + 1e4 * y[1] * y[2];
        dy[1] = 0.04 * y[0] - 1e4 * y[1] * y[2] - 3e7 * y[1] * y[1];
        dy[2] = 3e7 * y[1] * y[1];
        Ok(())
    });
    // Radau at rtol 1e-6; BDF, whose global error runs further above its local tolerance, at 1e-9.
    for (method, rtol) in METHODS.into_iter().zip([1e-6, 1e-9]) {
        let extra =
            Extra { atol: Some(Tolerance::Each(vec![1e-6 * rtol, 1e-10 * rtol, 1e-6 * rtol])), ..Extra::default() };
        let traj =
            method.run_with(rtol, 0.0, extra, &mut sys, &[1.0, 0.0, 0.0], 1e11, &Output::at(&[1e11]), &mut []).unwrap();
        let y = traj.state(0).unwrap();
        for i in 0..3 {
            let rel = (y[i] - reference[i]).abs() / reference[i];
            assert!(rel < 1e-6, "{method:?} y{} = {:e} against {:e}: {rel:e}", i + 1, y[i], reference[i]);
        }
        // Mass is conserved to rounding.
        assert!((y.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{method:?}");
    }
}

#[test]
fn bad_settings_and_failing_systems_are_typed_errors() {
    for method in METHODS {
        let mut sys = prothero_robinson(-10.0);
        let err = |rtol: f64, atol: f64, extra: Extra, sys: &mut dyn OdeSystem, x0: &[f64], t1: f64| {
            method.run_with(rtol, atol, extra, sys, x0, t1, &Output::every(1), &mut []).unwrap_err().error
        };
        let none = Extra::default;
        assert!(matches!(err(-1.0, 1e-6, none(), &mut sys, &[1.0], 1.0), Error::InvalidOption { .. }));
        assert!(matches!(err(0.0, 0.0, none(), &mut sys, &[1.0], 1.0), Error::InvalidOption { .. }));
        assert!(matches!(err(1e-6, 1e-9, none(), &mut sys, &[1.0], 0.0), Error::InvalidOption { .. }));
        assert!(matches!(err(1e-6, 1e-9, none(), &mut sys, &[f64::NAN], 1.0), Error::NonFiniteValue { .. }));
        assert!(matches!(err(1e-6, 1e-9, none(), &mut sys, &[1.0, 2.0], 1.0), Error::LengthMismatch { .. }));
        let few = Extra { max_steps: Some(3), h0: Some(1e-6), ..Extra::default() };
        assert!(matches!(err(1e-6, 1e-9, few, &mut sys, &[1.0], 1.0), Error::TooManySteps { .. }), "{method:?}");
        // A system that fails partway: its error, with the trajectory up to there.
        let mut failing = FnSystem::new(1, |t, y: &[f64], dy: &mut [f64]| {
            if t > 0.5 {
                return Err(Error::InvalidOption { what: "stop here".into() });
            }
            dy[0] = -y[0];
            Ok(())
        });
        let f = method.run(1e-6, 1e-9, &mut failing, &[1.0], 1.0, &Output::every(1), &mut []).unwrap_err();
        assert!(matches!(f.error, Error::InvalidOption { ref what } if what == "stop here"), "{}", f.error);
        assert!(f.t <= 0.5 && f.trajectory.len() > 1, "{method:?}");
        // A blow-up (y' = y^2 from 1 reaches infinity at t = 1): no panic, a typed error before t = 1.
        let mut blow = FnSystem::new(1, |_t, y: &[f64], dy: &mut [f64]| {
            dy[0] = y[0] * y[0];
            Ok(())
        });
        let f = method.run(1e-6, 1e-9, &mut blow, &[1.0], 2.0, &Output::every(1), &mut []).unwrap_err();
        assert!(f.t < 1.0 + 1e-6, "{method:?} {}", f.error);
    }
    // BDF's own setting: an order outside 1 to 5.
    let f = Bdf::default().with_max_order(6).integrate(
        &mut prothero_robinson(-10.0),
        0.0,
        &[1.0],
        1.0,
        &Output::every(1),
        &mut [],
    );
    assert!(matches!(f.unwrap_err().error, Error::InvalidOption { .. }));
}

mod linear {
    use super::{METHODS, Method};
    use proptest::prelude::*;
    use symdyn::integrate::{FnSystem, Output};

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]
        /// A random linear system `x' = A x` whose eigenvalues spread over `10^spread` (A = V D V^-1,
        /// D negative, V well conditioned): each implicit method, with the exact Jacobian, against
        /// nalgebra's matrix exponential, to ten times the tolerance (Radau) or a hundred (BDF, whose
        /// global error runs further above its local tolerance).
        #[test]
        fn the_implicit_methods_match_the_matrix_exponential(
            v in proptest::collection::vec(-1.0f64..1.0, 9),
            d in proptest::collection::vec(0.0f64..1.0, 3),
            spread in 0.0f64..6.0,
            x0 in proptest::collection::vec(-1.0f64..1.0, 3),
        ) {
            let v = nalgebra::Matrix3::from_row_slice(&v) + nalgebra::Matrix3::identity() * 2.5;
            let vi = v.try_inverse().expect("diagonally dominant");
            let rates: Vec<f64> = d.iter().map(|u| -(10f64.powf(spread * u))).collect();
            let a = v * nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::from_column_slice(&rates)) * vi;
            let (a1, a2) = (a, a);
            let mut sys = FnSystem::new(3, move |_t, x: &[f64], dx: &mut [f64]| {
                let y = a1 * nalgebra::Vector3::from_column_slice(x);
                dx.copy_from_slice(y.as_slice());
                Ok(())
            })
            .with_jacobian(move |_t, _x: &[f64], j: &mut [f64]| {
                for r in 0..3 {
                    for c in 0..3 {
                        j[r * 3 + c] = a2[(r, c)];
                    }
                }
                Ok(())
            });
            let t1 = 2.0;
            for method in METHODS {
                let traj = method.run(1e-8, 1e-10, &mut sys, &x0, t1, &Output::at(&[0.5, t1]), &mut []).unwrap();
                let within = if matches!(method, Method::Radau) { 1e-7 } else { 1e-6 };
                for (t, x) in traj.samples() {
                    let want = (a * t).exp() * nalgebra::Vector3::from_column_slice(&x0);
                    for i in 0..3 {
                        prop_assert!((x[i] - want[i]).abs() < within * (1.0 + want[i].abs()), "{:?} t = {}: {:?} against {:?}", method, t, x, want);
                    }
                }
            }
        }
    }
}

#[test]
fn a_terminal_event_stops_the_run_even_after_a_recorded_one_in_the_same_step() {
    // x' = 1: both integrators take steps far longer than 0.1, so x = 0.5 (recorded) and x = 0.6
    // (terminal) are crossed in one step; the run must stop at 0.6.
    let line = || {
        FnSystem::new(1, |_t, _x: &[f64], dx: &mut [f64]| {
            dx[0] = 1.0;
            Ok(())
        })
    };
    let events = || [Event::record_when(|_t, x: &[f64]| x[0] - 0.5), Event::stop_when(|_t, x: &[f64]| x[0] - 0.6)];
    let mut ev = events();
    let dp =
        DormandPrince::new(1e-8, 1e-10).integrate(&mut line(), 0.0, &[0.0], 10.0, &Output::every(1), &mut ev).unwrap();
    let mut runs = vec![dp];
    for method in METHODS {
        let mut ev = events();
        runs.push(method.run(1e-8, 1e-10, &mut line(), &[0.0], 10.0, &Output::every(1), &mut ev).unwrap());
    }
    for traj in runs {
        let (t, _) = traj.last().unwrap();
        assert!((t - 0.6).abs() < 1e-9, "stopped at {t}");
        assert_eq!(traj.events().len(), 2, "{:?}", traj.events());
        assert!((traj.events()[0].1 - 0.5).abs() < 1e-9);
    }
}

#[test]
fn every_adaptive_method_steps_onto_a_stiff_floors_onset_and_release() {
    // A ball dropped from 1 m onto a linear floor x'' = -g - w^2 x below x = 0: it lands at
    // sqrt(2 / g) with speed v = sqrt(2 g), leaves after (pi + 2 atan(g / (w v))) / w at the same
    // speed (the spring's half-period about its sagged rest, entered and left above that rest).
    let (g, w) = (9.81f64, 300.0f64);
    let floor = || {
        FnSystem::new(2, move |_t, x: &[f64], dx: &mut [f64]| {
            dx[0] = x[1];
            dx[1] = -g + w * w * (-x[0]).max(0.0);
            Ok(())
        })
    };
    let (land, v) = ((2.0 / g).sqrt(), (2.0 * g).sqrt());
    let leave = land + (std::f64::consts::PI + 2.0 * (g / (w * v)).atan()) / w;
    let events = || {
        [
            Event::step_onto(|_t, x: &[f64]| x[0]).direction(symdyn::integrate::Direction::Falling),
            Event::step_onto(|_t, x: &[f64]| x[0]).direction(symdyn::integrate::Direction::Rising),
        ]
    };
    let mut runs = Vec::new();
    let mut ev = events();
    runs.push((
        "dopri",
        DormandPrince::new(1e-10, 1e-12).integrate(&mut floor(), 0.0, &[1.0, 0.0], 0.8, &Output::every(1), &mut ev),
        1e-7,
    ));
    for (method, within) in METHODS.into_iter().zip([1e-7, 1e-5]) {
        let mut ev = events();
        runs.push((
            if matches!(method, Method::Radau) { "radau" } else { "bdf" },
            method.run(1e-10, 1e-12, &mut floor(), &[1.0, 0.0], 0.8, &Output::every(1), &mut ev),
            within,
        ));
    }
    for (name, run, within) in runs {
        let traj = run.unwrap();
        let ev = traj.events();
        assert_eq!(ev.iter().map(|e| e.0).collect::<Vec<_>>(), [0, 1], "{name}: {ev:?}");
        assert!((ev[0].1 - land).abs() < 1e-9, "{name}: landed at {} against {land}", ev[0].1);
        assert!((ev[1].1 - leave).abs() < within, "{name}: left at {} against {leave}", ev[1].1);
        // A sample at each, where the ball is at the floor: onset and release were stepped onto.
        for (_, te) in ev {
            let (_, x) = traj.samples().find(|(t, _)| t == te).expect("a sample at the event");
            assert!(x[0].abs() < 1e-9, "{name}: {x:?}");
        }
        let (_, exit) = traj.samples().find(|(t, _)| *t == ev[1].1).unwrap();
        assert!((exit[1] - v).abs() < 1e3 * within, "{name}: left at {} m/s against {v}", exit[1]);
    }
}

#[test]
fn the_arm_muscle_with_fast_activation_agrees_across_methods() {
    // The forearm lifted by the biceps with a 10 ms activation and fibre damping: the implicit methods
    // at rtol 1e-8 agree with Dormand-Prince at 1e-12 over the lift, through the excitation's step.
    // (With a rigid tendon the model is only mildly stiff, its fastest eigenvalue about -150 1/s:
    // Dormand-Prince takes fewer steps here, as docs/simulation.md says.)
    let arm = symdyn::models::arm_muscle(0.010, 0.1).unwrap();
    let rhs = StateDerivative::new(&kane(&arm.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&arm.parameters()).unwrap();
    let excite = |t: f64, _x: &[f64], r: &mut [f64]| r[0] = if t >= 0.1 { 1.0 } else { 0.0 };
    let mut sys = MechanicalSystem::new(&rhs, &p).with_inputs(excite);
    let out = Output::at(&[0.5, 1.0]);
    let reference = DormandPrince::new(1e-12, 1e-14).integrate(&mut sys, 0.0, &[0.0; 3], 1.0, &out, &mut []).unwrap();
    for method in METHODS {
        let traj = method.run(1e-8, 1e-10, &mut sys, &[0.0; 3], 1.0, &out, &mut []).unwrap();
        for k in 0..2 {
            let (a, b) = (traj.state(k).unwrap(), reference.state(k).unwrap());
            assert!(a.iter().zip(b).all(|(u, v)| (u - v).abs() < 1e-5), "{method:?} {a:?} against {b:?}");
        }
    }
}
