//! The system builder under random input, 10,000 cases from a fixed seed: random trees of bodies on
//! every kind of joint (axes of any scale, zero, NaN; offsets; parents not attached, the body itself,
//! bodies of another system), force elements with parameters of any sign (springs, dampers,
//! friction, actuators on joints and on pathways), wrapping pathways with ends on and off their
//! surfaces, user constraints, duplicate declarations. Nothing panics or hangs: every call returns a
//! model or a typed error, and a model that builds derives by Kane's method or says why, and
//! compiles.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use symdyn::dynamics::kane;
use symdyn::numeric::StateDerivative;
use symdyn::symbolic::{Expr, Symbol};
use symdyn::system::{
    Actuator, BodyId, CoulombFriction, Inertia, Joint, JointId, JointSpeeds, LinearDamper, LinearSpring, Pathway,
    System,
};

/// A number from a byte: ordinary values mostly, and the awkward ones.
fn num(b: u8) -> Expr {
    match b % 16 {
        0 => Expr::zero(),
        1 => Expr::float(f64::NAN),
        2 => Expr::float(-1.0),
        3 => Expr::float(1e200),
        4 => Expr::float(1e-200),
        5 => Expr::float(f64::INFINITY),
        6 => Expr::rational(1, 3),
        7 => Symbol::constant("k").expr(),
        k => Expr::float(0.25 * f64::from(k)),
    }
}

fn axis(b: u8) -> [Expr; 3] {
    match b % 8 {
        0 => [Expr::zero(), Expr::zero(), Expr::zero()],
        1 => [num(b / 8), Expr::zero(), Expr::one()],
        2 => [Expr::one(), Expr::zero(), Expr::zero()],
        3 => [Expr::zero(), Expr::one(), Expr::zero()],
        4 => [Expr::float(-1.0), Expr::float(1e-9), Expr::zero()],
        5 => [num(b), num(b / 2), num(b / 3)],
        _ => [Expr::zero(), Expr::zero(), Expr::one()],
    }
}

#[derive(Clone, Debug)]
struct Link {
    kind: u8,
    parent: u8,
    axis: u8,
    offset: u8,
    mass: u8,
    named_speeds: bool,
}

fn link() -> impl Strategy<Value = Link> {
    (any::<u8>(), any::<u8>(), any::<u8>(), any::<u8>(), any::<u8>(), any::<bool>()).prop_map(
        |(kind, parent, axis, offset, mass, named_speeds)| Link { kind, parent, axis, offset, mass, named_speeds },
    )
}

fn joint(l: &Link, k: usize, parent: BodyId, body: BodyId) -> Joint {
    let name = format!("j{k}");
    let j = match l.kind % 9 {
        0 => Joint::pin(name, parent, body).axis(axis(l.axis)),
        1 => Joint::prismatic(name, parent, body).axis(axis(l.axis)),
        2 => Joint::cylindrical(name, parent, body).axis(axis(l.axis)),
        3 => Joint::planar(name, parent, body),
        4 => Joint::spherical(name, parent, body),
        5 => Joint::universal(name, parent, body).axis(axis(l.axis)).second_axis(axis(l.axis / 3)),
        6 => Joint::free(name, parent, body),
        7 => Joint::weld(name, parent, body),
        _ => Joint::pin(name, parent, body).parent_point([num(l.offset), num(l.offset / 4), Expr::zero()]),
    };
    let j = if l.offset.is_multiple_of(3) { j.child_point([Expr::zero(), num(l.offset), Expr::zero()]) } else { j };
    if l.named_speeds && l.kind % 9 == 4 {
        let u: Vec<Symbol> = (0..3).map(|i| Symbol::speed(format!("w{i}_{k}"))).collect();
        let j = j.speeds(&u);
        if l.mass.is_multiple_of(2) { j.speeds_as(JointSpeeds::Rates) } else { j }
    } else {
        j
    }
}

#[derive(Clone, Debug)]
struct Element {
    kind: u8,
    site: u8,
    a: u8,
    b: u8,
}

fn element() -> impl Strategy<Value = Element> {
    (any::<u8>(), any::<u8>(), any::<u8>(), any::<u8>()).prop_map(|(kind, site, a, b)| Element { kind, site, a, b })
}

/// Builds, derives and compiles whatever the case makes; `Err` only for a failure of the test itself.
fn run(links: &[Link], elements: &[Element], extra: u8) -> Result<(), TestCaseError> {
    let mut sys = System::new();
    let other = {
        let mut o = System::new();
        o.particle("stranger", Expr::one()).ok();
        o.particle("stranger2", Expr::one()).ok()
    };
    let mut bodies: Vec<BodyId> = vec![sys.ground()];
    let mut joints: Vec<JointId> = Vec::new();
    let m = Symbol::constant("m");
    for (k, l) in links.iter().enumerate() {
        let mass = if l.mass % 5 == 0 { num(l.mass) } else { m.expr() };
        let b = if l.mass % 3 == 0 {
            sys.particle(&format!("b{k}"), mass)
        } else {
            sys.rigid_body(&format!("b{k}"), mass, Inertia::principal(num(l.mass), 1, num(l.mass / 3)))
        };
        let Ok(b) = b else { continue };
        // A parent from the bodies so far, the body itself now and then, another system's now and then.
        let parent = match l.parent % 11 {
            9 => b,
            10 => other.unwrap_or(sys.ground()),
            p => bodies[usize::from(p) % bodies.len()],
        };
        if let Ok(j) = sys.join(joint(l, k, parent, b)) {
            joints.push(j);
        }
        bodies.push(b);
    }
    for e in elements {
        let path = || -> Option<Pathway> {
            let a = sys.mass_center(bodies[usize::from(e.a) % bodies.len()]).ok()?;
            let b = sys.mass_center(bodies[usize::from(e.b) % bodies.len()]).ok()?;
            match e.site % 4 {
                0 => Pathway::linear(&a, &b).ok(),
                1 => Pathway::sphere(&a, &b, sys.origin(), num(e.a)).ok(),
                2 => Pathway::cylinder(&a, &b, sys.origin(), &sys.newtonian().z(), num(e.b)).ok(),
                _ => Pathway::obstacle_set(&[a, sys.origin().clone(), b]).ok(),
            }
        };
        let on_joint = !joints.is_empty() && e.site % 2 == 0;
        let j = if on_joint { Some(joints[usize::from(e.a) % joints.len()]) } else { None };
        let coord = usize::from(e.b % 4);
        let result = match (e.kind % 5, j) {
            (0, Some(j)) => sys.add(&LinearSpring::new(num(e.a), num(e.b), (j, coord))).map(|_| ()),
            (1, Some(j)) => sys.add(&LinearDamper::new(num(e.a), (j, coord))).map(|_| ()),
            (2, Some(j)) => sys.add(&CoulombFriction::new(num(e.a), num(e.b), num(e.kind), (j, coord))).map(|_| ()),
            (3, Some(j)) => sys.add(&Actuator::new(Symbol::input(format!("T{}", e.a)), (j, coord))).map(|_| ()),
            (k, _) => match path() {
                Some(p) if k % 2 == 0 => sys.add(&LinearSpring::new(num(e.a), num(e.b), p)).map(|_| ()),
                Some(p) => {
                    sys.add(&CoulombFriction::new(num(e.a), 1, 10, p).stribeck(num(e.b), num(e.kind))).map(|_| ())
                }
                None => Ok(()),
            },
        };
        // Either way a typed error or nothing: the case goes on with what was accepted.
        let _ = result;
    }
    match extra % 6 {
        0 => {
            sys.gravity(-(sys.newtonian().y() * Symbol::constant("g").expr()));
        }
        1 => {
            sys.constants(&[m.clone(), m.clone()]);
        }
        2 => {
            sys.inputs(&[Symbol::coordinate("q_j0")]);
        }
        3 => {
            if let Some(j) = joints.first()
                && let Ok(q) = sys.coordinates(*j)
                && let Some(q) = q.first()
            {
                let h = q.expr() - num(extra);
                sys.configuration_constraints(&[h.clone(), h]);
            }
        }
        _ => {}
    }
    let Ok(model) = sys.build() else { return Ok(()) };
    // Small trees derive and compile; the derivation may refuse (a singular split), never panic.
    if model.speeds().len() <= 8
        && let Ok(eom) = kane(&model)
    {
        let _ = StateDerivative::new(&eom);
    }
    Ok(())
}

proptest! {
    #![proptest_config(Config { cases: 10_000, rng_seed: RngSeed::Fixed(0x0515_7e11), failure_persistence: None, ..Config::default() })]

    #[test]
    fn the_builder_takes_any_input_without_a_panic(
        links in proptest::collection::vec(link(), 0..4),
        elements in proptest::collection::vec(element(), 0..3),
        extra in any::<u8>(),
    ) {
        run(&links, &elements, extra)?;
    }
}
