//! Constrained evaluation, projection and linearization at arbitrary states, inputs, times and
//! parameters (huge, tiny, negative, NaN, infinite): never a panic or a hang, always a value or a typed
//! error.

use proptest::prelude::*;
use symdyn::dynamics::kane;
use symdyn::models::{bicycle, four_bar};
use symdyn::numeric::StateDerivative;

fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        -10.0f64..10.0,
        -1e12f64..1e12,
        Just(0.0),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(-f64::INFINITY),
        Just(1e-300),
        Just(f64::MAX),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn four_bar_never_panics(x in prop::collection::vec(wild(), 6), params in prop::collection::vec(wild(), 8), t in wild()) {
        let fb = four_bar();
        let rhs = StateDerivative::new(&kane(&fb.model).unwrap()).unwrap();
        let mut b = fb.parameters();
        for (s, v) in fb.lengths.iter().chain(&fb.masses).chain(std::iter::once(&fb.g)).zip(&params) {
            b.set(s, *v);
        }
        if let Ok(p) = rhs.layout().parameters_from(&b) {
            let mut dx = [0.0; 6];
            let _ = rhs.eval(&mut rhs.workspace(), t, &x, &[], &p, &mut dx);
            let mut y = x.clone();
            let _ = rhs.project(&mut rhs.workspace(), t, &mut y, &p, 1e-12);
            let _ = rhs.linearize(t, &x, &[], &p);
            let _ = rhs.residuals(t, &x, &p);
            let _ = rhs.multipliers(t, &x, &[], &p);
            let _ = rhs.reduced(t, &x, &[], &p);
        }
    }

    #[test]
    fn bicycle_never_panics(x in prop::collection::vec(wild(), 16), r in prop::collection::vec(wild(), 2), scale in wild()) {
        let bike = bicycle();
        let rhs = StateDerivative::new(&kane(&bike.model).unwrap()).unwrap();
        let mut b = bike.benchmark();
        b.set(&bike.parameters[10], 85.0 * scale);
        if let Ok(p) = rhs.layout().parameters_from(&b) {
            let mut dx = [0.0; 16];
            let _ = rhs.eval(&mut rhs.workspace(), 0.0, &x, &r, &p, &mut dx);
            let mut y = x.clone();
            let _ = rhs.project(&mut rhs.workspace(), 0.0, &mut y, &p, 1e-12);
            let _ = rhs.linearize(0.0, &x, &r, &p);
            let _ = bike.benchmark_matrices(&rhs, &p);
        }
    }
}
