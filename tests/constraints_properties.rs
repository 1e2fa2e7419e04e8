//! Properties of constrained systems at random states and parameters: projection lands on the
//! constraints and is idempotent; Kane's and Lagrange's equations with multipliers agree; the motion
//! the state derivative gives keeps the velocity constraints (their derivative along it vanishes).

use proptest::prelude::*;
use symdyn::dynamics::{Gravity, kane, lagrange};
use symdyn::models::{four_bar, rolling_disc};
use symdyn::numeric::StateDerivative;

fn four_bar_pair() -> (StateDerivative, StateDerivative, symdyn::models::FourBar) {
    let fb = four_bar();
    let k = StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
    let l = StateDerivative::new(&lagrange(&fb.model, Gravity::Potential).unwrap()).unwrap();
    (k, l, fb)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn four_bar_projection_is_consistent_idempotent_and_methods_agree(
        q1 in 0.0f64..std::f64::consts::TAU, rate in -5.0f64..5.0, m2 in 0.5f64..3.0, l2 in 0.85f64..1.0,
    ) {
        let (k, l, fb) = four_bar_pair();
        let mut b = fb.parameters();
        b.set(&fb.masses[1], m2).set(&fb.lengths[2], l2);
        let p = k.layout().parameters_from(&b).unwrap();
        let pl = l.layout().parameters_from(&b).unwrap();
        // Start Newton from the solution at the nearest assembled crank angle: walk there in steps.
        let mut x = k.make_consistent(0.0, &fb.initial_guess(), &p).unwrap();
        let steps = 16;
        for s in 1..=steps {
            x[0] = 1.0 + (q1 - 1.0) * s as f64 / steps as f64;
            k.project(&mut k.workspace(), 0.0, &mut x, &p, 1e-13).unwrap();
        }
        x[3] = rate;
        k.project(&mut k.workspace(), 0.0, &mut x, &p, 1e-13).unwrap();
        let r = k.residuals(0.0, &x, &p).unwrap();
        prop_assert!(r.configuration <= 1e-13 && r.velocity <= 1e-12, "{r:?}");
        let again = k.make_consistent(0.0, &x, &p).unwrap();
        prop_assert_eq!(&again[..], &x[..]);
        let (mut dk, mut dl) = ([0.0; 6], [0.0; 6]);
        k.eval(&mut k.workspace(), 0.0, &x, &[], &p, &mut dk).unwrap();
        l.eval(&mut l.workspace(), 0.0, &x, &[], &pl, &mut dl).unwrap();
        let scale = dk.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        for i in 0..6 {
            prop_assert!((dk[i] - dl[i]).abs() < 1e-10 * scale, "{i}: {} vs {}", dk[i], dl[i]);
        }
    }

    #[test]
    fn rolling_disc_motion_keeps_its_velocity_constraints(
        lean in -1.2f64..1.2, yaw in -3.0f64..3.0, u in prop::array::uniform3(-8.0f64..8.0), m in 0.5f64..5.0, r in 0.1f64..1.0,
    ) {
        let disc = rolling_disc();
        let rhs = StateDerivative::new(&kane(&disc.model).unwrap()).unwrap();
        let mut b = disc.parameters();
        b.set(&disc.m, m).set(&disc.r, r);
        let p = rhs.layout().parameters_from(&b).unwrap();
        let x = rhs.make_consistent(0.0, &[yaw, lean, 0.3, 0.1, -0.2, u[0], u[1], u[2], 0.0, 0.0], &p).unwrap();
        let mut dx = [0.0; 10];
        rhs.eval(&mut rhs.workspace(), 0.0, &x, &[], &p, &mut dx).unwrap();
        // d/dt (A u + b) along x' = f(x), by central differences in time.
        let h = 1e-6;
        let at = |s: f64| {
            let y: Vec<f64> = x.iter().zip(&dx).map(|(a, d)| a + s * d).collect();
            rhs.residuals(0.0, &y, &p).unwrap().velocity
        };
        let scale = dx.iter().fold(1.0f64, |a, v| a.max(v.abs()));
        prop_assert!((at(h) + at(-h)) / 2.0 < 1e-9 * scale, "{} {}", at(h), at(-h));
    }
}
