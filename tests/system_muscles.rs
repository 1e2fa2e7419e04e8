//! Muscles against sympy's `biomechanics` module: the De Groote et al. (2016) curves at the values
//! sympy's `test_curve.py` publishes, the activation dynamics and the rigid-tendon musculotendon force
//! against their formulas evaluated here by hand, and an elbow flexed by a muscle whose activation is
//! a state of the simulation.

use symdyn::dynamics::kane;
use symdyn::numeric::{MechanicalSystem, StateDerivative};
use symdyn::symbolic::{Bindings, Expr, Symbol};
use symdyn::system::{
    FirstOrderActivation, Inertia, Joint, Musculotendon, Pathway, System, fiber_force_length_active,
    fiber_force_length_passive, fiber_force_velocity, tendon_force_length, xyz,
};

fn curve_at(curve: fn(&Expr) -> Expr, at: &[f64], expected: &[f64]) {
    let x = Symbol::constant("x");
    let e = curve(&x.expr());
    for (v, want) in at.iter().zip(expected) {
        let mut b = Bindings::new();
        b.set(&x, *v);
        let got = e.eval(&b).unwrap();
        // sympy publishes ten decimal places (sixteen digits for the tendon curve).
        assert!((got - want).abs() <= 6e-11 + 1e-12 * want.abs(), "at {v}: {got} against sympy's {want}");
    }
}

#[test]
fn de_groote_curves_match_sympys_published_values() {
    curve_at(
        tendon_force_length,
        &[0.95, 1.0, 1.01, 1.05],
        &[-0.2065693181344816, -0.0130140550392216, 0.0827421191989246, 1.04314889144172],
    );
    curve_at(
        fiber_force_length_passive,
        &[0.5, 0.8, 0.9, 1.0, 1.1, 1.2, 1.5],
        &[-0.0179917778, -0.0137393336, -0.0090783522, 0.0, 0.0176822155, 0.0521224686, 0.5043387669],
    );
    curve_at(
        fiber_force_length_active,
        &[0.0, 0.5, 1.0, 1.5, 2.0],
        &[0.0018501319, 0.0529122812, 0.9941398866, 0.2312431531, 0.0069595432],
    );
    curve_at(fiber_force_velocity, &[-1.0, -0.5, 0.0, 0.5], &[0.0120816781, 0.2438336294, 1.0023206225, 1.5850003903]);
}

#[test]
fn activation_rate_is_de_grootes_first_order_dynamics() {
    let act = FirstOrderActivation::de_groote_2016("m");
    let rate = act.rate();
    for (e, a) in [(1.0, 0.0), (0.0, 1.0), (0.5, 0.2), (0.2, 0.5), (0.7, 0.7)] {
        let mut b = Bindings::new();
        b.set(&act.excitation, e).set(&act.activation, a);
        let f = 0.5 * (10.0f64 * (e - a)).tanh();
        let a1 = 0.5 + 1.5 * a;
        let want = ((0.5 + f) / (0.015 * a1) + a1 * (0.5 - f) / 0.060) * (e - a);
        let got = rate.eval(&b).unwrap();
        assert!((got - want).abs() <= 1e-12 * want.abs().max(1.0), "e {e}, a {a}: {got} against {want}");
    }
}

/// A forearm on an elbow pin about `n_z`, pointing along its `x`; a muscle from a point `h` above the
/// elbow on the (fixed) upper arm to a point `d` along the forearm.
fn elbow() -> (System, FirstOrderActivation, Musculotendon, Symbol) {
    let [m, l, g, h, d] = ["m", "l", "g", "h", "d"].map(Symbol::constant);
    let mut sys = System::new();
    let forearm = sys.rigid_body("forearm", &m, Inertia::principal(0, &m * &l * &l / 12, &m * &l * &l / 12)).unwrap();
    let j = sys
        .join(Joint::pin("elbow", sys.ground(), forearm).axis(xyz(0, 0, 1)).child_point(xyz(-&l / 2, 0, 0)))
        .unwrap();
    let origin = sys.origin().locate("origin", sys.newtonian().y() * &h);
    let insertion = sys.point(forearm, "insertion", xyz(&d - &l / 2, 0, 0)).unwrap();
    let act = FirstOrderActivation::de_groote_2016("biceps");
    let mt = Musculotendon::new(Pathway::linear(&origin, &insertion).unwrap(), act.activation.expr(), 500, 0.1, 0.2)
        .max_fiber_velocity(1.0);
    sys.add(&mt).unwrap();
    act.add_to(&mut sys).unwrap();
    sys.gravity(-(sys.newtonian().y() * &g));
    let q = sys.coordinates(j).unwrap()[0].clone();
    (sys, act, mt, q)
}

#[test]
// De Groote's fitted -0.318 is not 1/pi.
#[allow(clippy::approx_constant)]
fn rigid_tendon_force_matches_the_formulation_by_hand() {
    let (sys, act, mt, q) = elbow();
    let force = mt.tendon_force().unwrap();
    let (h, d) = (0.3, 0.05);
    for (qv, qd, a) in [(0.0, 0.0, 0.5), (0.4, -1.0, 1.0), (1.0, 2.0, 0.1)] {
        let mut b = Bindings::new();
        b.set(&q, qv).set_derivative(&q, 1, qd).set(&act.activation, a);
        for (name, v) in [("h", h), ("d", d), ("l", 0.3)] {
            let s = sys.build().unwrap().constants().iter().find(|s| s.name() == name).unwrap().clone();
            b.set(&s, v);
        }
        let got = force.eval(&b).unwrap();
        // By hand: the insertion at d (cos q, sin q), the origin at (0, h).
        let (px, py) = (d * qv.cos(), d * qv.sin() - h);
        let l_mt = (px * px + py * py).sqrt();
        let v_mt = (px * (-d * qv.sin() * qd) + py * (d * qv.cos() * qd)) / l_mt;
        let l_m = l_mt - 0.2;
        let (lt, vt) = (l_m / 0.1, v_mt / 1.0);
        let fal = [(0.814, 1.06, 0.162, 0.0633), (0.433, 0.717, -0.0299, 0.2), (0.1, 1.0, 0.354, 0.0)]
            .iter()
            .map(|&(b1, b2, b3, b4): &(f64, f64, f64, f64)| b1 * (-((lt - b2) / (b3 + b4 * lt)).powi(2) / 2.0).exp())
            .sum::<f64>();
        let fpas = ((4.0 * (lt - 1.0) / 0.6).exp() - 1.0) / (4.0f64.exp() - 1.0);
        let s = -8.149 * vt - 0.374;
        let fv = -0.318 * (s + (s * s + 1.0).sqrt()).ln() + 0.886;
        let want = 500.0 * (a * fal * fv + fpas + 0.1 * vt);
        assert!((got - want).abs() <= 1e-10 * want.abs().max(1.0), "q {qv}: {got} against {want}");
    }
}

#[test]
fn an_excitation_step_activates_the_muscle_and_flexes_the_elbow() {
    let (sys, act, _, _) = elbow();
    let model = sys.build().unwrap();
    // The activation is a state beside the elbow's angle and speed.
    let rhs = StateDerivative::new(&kane(&model).unwrap()).unwrap();
    assert_eq!(rhs.layout().state_names(), ["q_elbow", "a_biceps", "u_elbow"]);
    assert_eq!(rhs.layout().input_names(), ["e_biceps"]);
    let p =
        rhs.layout().bind().set("m", 1.5).set("l", 0.3).set("g", 9.81).set("h", 0.3).set("d", 0.05).finish().unwrap();
    let mut s = MechanicalSystem::new(&rhs, &p).with_inputs(|_t, _x, r| r[0] = 1.0);
    use symdyn::integrate::{ExplicitRk, FixedSteps, Output};
    let traj = ExplicitRk::rk4()
        .integrate(&mut s, 0.0, &[0.0, 0.01, 0.0], FixedSteps::new(1e-4, 5000), &Output::every(100), &mut [])
        .map_err(|f| f.error)
        .unwrap();
    let a = traj.column("a_biceps").unwrap();
    let q = traj.column("q_elbow").unwrap();
    // The activation rises to the excitation without passing it; the elbow flexes (q grows).
    assert!(a.windows(2).all(|w| w[1] >= w[0] - 1e-12) && a.iter().all(|v| *v <= 1.0 + 1e-9));
    assert!(*a.last().unwrap() > 0.99, "activation after 0.5 s: {}", a.last().unwrap());
    assert!(*q.last().unwrap() > 0.5, "elbow angle after 0.5 s: {}", q.last().unwrap());
    // Linearization takes the activation state too: 3 x 3, and B has the excitation's column.
    let lin = rhs.linearize(0.0, &[0.3, 0.5, 0.0], &[0.5], &p).unwrap();
    assert_eq!((lin.a.nrows(), lin.b.ncols()), (3, 1));
    assert!(lin.b[(1, 0)] > 0.0, "more excitation raises the activation");
    let _ = act;
}

#[test]
fn bad_muscles_and_states_are_refused() {
    let sys = System::new();
    let p = sys.origin().locate("P", sys.newtonian().x() * 2);
    let path = Pathway::linear(sys.origin(), &p).unwrap();
    let mut s2 = System::new();
    let e = s2.add(&Musculotendon::new(path.clone(), 1, -5, 0.1, 0.2)).unwrap_err();
    assert!(matches!(e, symdyn::Error::InvalidElement { element: "musculotendon", .. }), "{e}");
    let e = s2.add(&Musculotendon::new(path, 1, 5, 0.1, 0.2).max_fiber_velocity(0)).unwrap_err();
    assert!(matches!(e, symdyn::Error::InvalidElement { .. }), "{e}");
    // A first-order state that is a coordinate, or whose rate holds an unknown function of time.
    let (mut sys, _, _, q) = elbow();
    sys.first_order_state(&q, Expr::zero());
    assert!(matches!(sys.build(), Err(symdyn::Error::InvalidFirstOrderState { .. })));
    let (mut sys, _, _, _) = elbow();
    sys.first_order_state(&Symbol::dynamic("z"), Symbol::dynamic("w").expr());
    assert!(matches!(sys.build(), Err(symdyn::Error::InvalidFirstOrderState { .. })));
}
