//! Property tests of the system builder on mechanisms drawn at random: chains of one or two joints of
//! every kind with rate speeds (pin, prismatic, cylindrical, planar, spherical in any sequence,
//! universal, weld), axes and offsets drawn from small integers, bodies with random inertia, gravity,
//! a spring and a damper to the last body. For each: the model builds, Kane's and Lagrange's equations
//! agree at random states and parameters (the springs as potentials), the mass matrix is symmetric
//! positive definite, and without the damper and with no inputs the energy is conserved (its rate is zero).

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use symdyn::dynamics::{Gravity, kane, lagrange};
use symdyn::numeric::StateDerivative;
use symdyn::symbolic::{Bindings, Evaluator, Expr, Symbol};
use symdyn::system::{Inertia, Joint, JointSpeeds, LinearDamper, LinearSpring, Pathway, System, xyz};

#[derive(Clone, Debug)]
struct Link {
    kind: u8,
    axis: [i8; 3],
    parent_offset: [i8; 3],
    child_offset: [i8; 3],
    sequence: u8,
}

fn link() -> impl Strategy<Value = Link> {
    let small = || prop::array::uniform3(-2i8..=2);
    (0u8..7, small(), small(), small(), 0u8..12).prop_map(|(kind, axis, parent_offset, child_offset, sequence)| Link {
        kind,
        axis,
        parent_offset,
        child_offset,
        sequence,
    })
}

const SEQUENCES: [&str; 12] = ["123", "132", "213", "231", "312", "321", "121", "131", "212", "232", "313", "323"];

/// The mechanism, with `damped` choosing whether the damper is there. Returns `None` when the draw is
/// degenerate (a zero axis): that is an error by design, checked elsewhere.
fn build(links: &[Link], damped: bool) -> Option<(symdyn::dynamics::Model, Vec<Symbol>)> {
    let mut sys = System::new();
    let mut parent = sys.ground();
    let mut consts = Vec::new();
    let c = |name: String, consts: &mut Vec<Symbol>| {
        let s = Symbol::constant(name);
        consts.push(s.clone());
        s
    };
    let e = |v: i8| Expr::from(v as i64);
    for (k, l) in links.iter().enumerate() {
        let m = c(format!("m{k}"), &mut consts);
        let i: Vec<Symbol> = ["A", "B", "C"].iter().map(|n| c(format!("{n}{k}"), &mut consts)).collect();
        let body = sys.rigid_body(&format!("b{k}"), &m, Inertia::principal(&i[0], &i[1], &i[2])).ok()?;
        let axis = xyz(e(l.axis[0]), e(l.axis[1]), e(l.axis[2]));
        let name = format!("j{k}");
        let j = match l.kind {
            0 => Joint::pin(name, parent, body).axis(axis),
            1 => Joint::prismatic(name, parent, body).axis(axis),
            2 => Joint::cylindrical(name, parent, body).axis(axis),
            3 => Joint::planar(name, parent, body),
            4 => Joint::spherical(name, parent, body)
                .sequence(SEQUENCES[l.sequence as usize], l.sequence % 2 == 0)
                .ok()?
                .speeds_as(JointSpeeds::Rates),
            5 => Joint::universal(name, parent, body).axis(axis),
            _ => Joint::weld(name, parent, body),
        };
        let po = l.parent_offset.map(e);
        let co = l.child_offset.map(e);
        let j = if k > 0 { j.parent_point(po) } else { j };
        match sys.join(j.child_point(co)) {
            Ok(_) => {}
            Err(symdyn::Error::ZeroVector { .. }) => return None,
            Err(other) => panic!("an unexpected error for {l:?}: {other}"),
        }
        parent = body;
    }
    let (k, l0, cd, g) = (
        c("k".into(), &mut consts),
        c("L0".into(), &mut consts),
        c("cd".into(), &mut consts),
        c("g".into(), &mut consts),
    );
    let anchor = sys.origin().locate("G", &(sys.newtonian().x() * 3) + &(sys.newtonian().y() * 1));
    let tip = sys.point(parent, "tip", xyz(1, 0, 0)).ok()?;
    let path = Pathway::linear(&anchor, &tip).ok()?;
    sys.add(&LinearSpring::new(&k, &l0, path.clone())).unwrap();
    if damped {
        sys.add(&LinearDamper::new(&cd, path)).unwrap();
    }
    sys.gravity(-(sys.newtonian().z() * &g));
    Some((sys.build().expect("a chain of joints builds"), consts))
}

fn values(n: usize, draw: &[f64]) -> impl Iterator<Item = f64> + '_ {
    (0..n).map(move |i| draw[i % draw.len()])
}

fn config() -> Config {
    Config { cases: 150, rng_seed: RngSeed::Fixed(0x5157_0016), failure_persistence: None, ..Config::default() }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn random_mechanisms_agree_between_kane_and_lagrange(
        links in prop::collection::vec(link(), 1..=2),
        draw in prop::collection::vec(0.0f64..1.0, 40),
    ) {
        let Some((model, _)) = build(&links, true) else { return Ok(()) };
        let ek = kane(&model).unwrap();
        let el = lagrange(&model, Gravity::Potential).unwrap();
        let rk = StateDerivative::new(&ek).unwrap();
        let rl = StateDerivative::new(&el).unwrap();
        let names = rk.layout().parameter_names();
        let mut b = rk.layout().bind();
        let mut bl = rl.layout().bind();
        for (name, v) in names.iter().zip(values(names.len(), &draw)) {
            b = b.set(name.as_str(), 0.5 + v);
            bl = bl.set(name.as_str(), 0.5 + v);
        }
        let (pk, pl) = (b.finish().unwrap(), bl.finish().unwrap());
        let ns = rk.layout().n_states();
        // Angles and distances in [-1, 1] keep spherical sequences away from their singular angles.
        let x: Vec<f64> = values(ns, &draw[7..]).map(|v| 2.0 * v - 1.0).collect();
        let (mut dk, mut dl) = (vec![0.0; ns], vec![0.0; ns]);
        let (mut wk, mut wl) = (rk.workspace(), rl.workspace());
        let ok = rk.eval(&mut wk, 0.0, &x, &[], &pk, &mut dk);
        // A draw can put a spherical sequence at its singular middle angle or make M ill-conditioned:
        // both evaluators must then agree that it is an error.
        let ol = rl.eval(&mut wl, 0.0, &x, &[], &pl, &mut dl);
        prop_assert_eq!(ok.is_ok(), ol.is_ok(), "Kane {:?} Lagrange {:?}", ok, ol);
        if ok.is_ok() {
            let scale = dk.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            for (a, c) in dk.iter().zip(&dl) {
                prop_assert!((a - c).abs() <= 1e-8 * scale, "Kane {:?} Lagrange {:?} at {:?}", dk, dl, x);
            }
            // M symmetric positive definite.
            let (m, _, _) = rk.mass_matrix_and_forcing(0.0, &x, &[], &pk).unwrap();
            let n = rk.dof();
            let mm = nalgebra::DMatrix::from_row_slice(n, n, &m);
            prop_assert!((&mm - mm.transpose()).abs().max() <= 1e-12 * mm.abs().max().max(1.0));
            prop_assert!(mm.clone().cholesky().is_some(), "M not positive definite: {}", mm);
        }
    }

    #[test]
    fn random_undamped_mechanisms_conserve_energy(
        links in prop::collection::vec(link(), 1..=2),
        draw in prop::collection::vec(0.0f64..1.0, 40),
    ) {
        let Some((model, consts)) = build(&links, false) else { return Ok(()) };
        let eom = kane(&model).unwrap();
        let rhs = StateDerivative::new(&eom).unwrap();
        let e_dot = Evaluator::new(&[model.total_energy().unwrap().dt()]);
        let names = rhs.layout().parameter_names();
        let mut b = rhs.layout().bind();
        let mut bind = Bindings::new();
        for (name, v) in names.iter().zip(values(names.len(), &draw)) {
            b = b.set(name.as_str(), 0.5 + v);
            if let Some(s) = consts.iter().find(|s| s.name() == name) {
                bind.set(s, 0.5 + v);
            }
        }
        let p = b.finish().unwrap();
        let ns = rhs.layout().n_states();
        let x: Vec<f64> = values(ns, &draw[7..]).map(|v| 2.0 * v - 1.0).collect();
        let mut dx = vec![0.0; ns];
        if rhs.eval(&mut rhs.workspace(), 0.0, &x, &[], &p, &mut dx).is_err() {
            return Ok(());
        }
        let nq = rhs.layout().dof();
        for (i, q) in eom.coordinates().iter().enumerate() {
            let (s, _) = q.as_symbol().unwrap();
            bind.set(s, x[i]).set_derivative(s, 1, dx[i]);
        }
        for (i, u) in eom.speeds().iter().enumerate() {
            let (s, _) = u.as_symbol().unwrap();
            bind.set(s, x[nq + i]).set_derivative(s, 1, dx[nq + i]);
        }
        let rate = e_dot.eval(&bind).unwrap()[0];
        let energy = Evaluator::new(&[model.total_energy().unwrap()]).eval(&bind).unwrap()[0];
        let scale = 1.0 + energy.abs() + dx.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        prop_assert!(rate.abs() <= 1e-9 * scale, "dE/dt = {} (E = {}) for {:?}", rate, energy, links);
    }
}
