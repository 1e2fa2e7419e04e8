//! Pathways drawn with their tension: a System's force elements hand their pathways to the scene,
//! the tension is the element's force written here by hand, the page's colour scale is the run's
//! largest tension computed from the hand formula, and a wrapped pathway's polyline lies on its
//! surface with the helix's length.
#![cfg(feature = "viz")]

use symdyn::dynamics::kane;
use symdyn::integrate::{ExplicitRk, FixedSteps, Output};
use symdyn::numeric::{MechanicalSystem, StateDerivative};
use symdyn::symbolic::{Bindings, Expr, Symbol};
use symdyn::system::{Actuator, Inertia, Joint, LinearSpring, Pathway, System, xyz};

/// A pendulum of length `l` about z at the origin, its tip (at `(l sin q, -l cos q)`) tied by a spring
/// of stiffness `k` and free length `L0` to a ground point at `(gx, gy)`.
fn sprung_pendulum() -> (System, Symbol, [Symbol; 7]) {
    let [m, l, k, l0, gx, gy, g] = ["m", "l", "k", "L0", "gx", "gy", "g"].map(Symbol::constant);
    let mut sys = System::new();
    let a = sys.rigid_body("A", &m, Inertia::principal(0, 0, &m * &l * &l / 12)).unwrap();
    let j = sys.join(Joint::pin("j", sys.ground(), a).axis(xyz(0, 0, 1)).child_point(xyz(0, &l / 2, 0))).unwrap();
    let tip = sys.point(a, "tip", xyz(0, -&l / 2, 0)).unwrap();
    let anchor = sys.origin().locate("G", &(sys.newtonian().x() * &gx) + &(sys.newtonian().y() * &gy));
    sys.add(&LinearSpring::new(&k, &l0, Pathway::linear(&anchor, &tip).unwrap())).unwrap();
    sys.add(&LinearSpring::new(Expr::float(0.5), 0, j)).unwrap(); // on the joint: nothing to draw
    sys.gravity(-(sys.newtonian().y() * &g));
    let q = sys.coordinates(j).unwrap()[0].clone();
    (sys, q, [m, l, k, l0, gx, gy, g])
}

const VALUES: [(&str, f64); 7] =
    [("m", 1.0), ("l", 0.8), ("k", 40.0), ("L0", 0.3), ("gx", 0.6), ("gy", 0.2), ("g", 9.81)];

fn hand_tension(q: f64) -> f64 {
    let v = |n: &str| VALUES.iter().find(|(m, _)| *m == n).unwrap().1;
    let (tx, ty) = (v("l") * q.sin(), -v("l") * q.cos());
    v("k") * ((tx - v("gx")).hypot(ty - v("gy")) - v("L0"))
}

#[test]
fn a_spring_is_drawn_with_its_tension() {
    let (sys, q, constants) = sprung_pendulum();
    let drawn = sys.pathways();
    assert_eq!(drawn.len(), 1, "the joint's spring has no pathway");
    assert_eq!(drawn[0].0, "linear spring 1");
    let mut b = Bindings::new();
    for (s, (_, v)) in constants.iter().zip(VALUES) {
        b.set(s, v);
    }
    for qv in [-1.0, 0.0, 0.4, 2.5] {
        b.set(&q, qv);
        let t = drawn[0].2.eval(&b).unwrap();
        assert!((t - hand_tension(qv)).abs() < 1e-12 * hand_tension(qv).abs().max(1.0), "q = {qv}: {t}");
    }

    let model = sys.build().unwrap();
    let eom = kane(&model).unwrap();
    let rhs = StateDerivative::new(&eom).unwrap();
    let mut binder = rhs.layout().bind();
    for (n, v) in VALUES {
        binder = binder.set(n, v);
    }
    let p = binder.finish().unwrap();
    let traj = ExplicitRk::rk4()
        .integrate(
            &mut MechanicalSystem::new(&rhs, &p),
            0.0,
            &[1.0, 0.0],
            FixedSteps::new(1e-3, 2000),
            &Output::every(1),
            &mut [],
        )
        .unwrap();
    let mut scene = symdyn::viz::Scene::from_model(&model).unwrap();
    scene.add_pathways(&sys).unwrap();
    let page = symdyn::viz::Page { max_frames: 101, ..Default::default() };
    let written = symdyn::viz::page(&eom, &scene, &traj, &p, &|_, _| Vec::new(), &page).unwrap();
    // The colour scale is the largest |tension| over the shown samples.
    let largest = written.samples.iter().map(|&i| hand_tension(traj.state(i).unwrap()[0]).abs()).fold(0.0, f64::max);
    let at = written.html.find("\"tension_scale\":").unwrap() + "\"tension_scale\":".len();
    let scale: f64 = written.html[at..].split([',', '}']).next().unwrap().parse().unwrap();
    assert!((scale - largest).abs() < 1e-5 * largest, "{scale} against {largest}");
    assert!(written.html.contains("\"name\":\"linear spring 1\""));
    // A camera asked to follow what the scene does not have is refused by name.
    let lost = symdyn::viz::Page { follow: Some("nobody".into()), ..Default::default() };
    let refused = symdyn::viz::page(&eom, &scene, &traj, &p, &|_, _| Vec::new(), &lost);
    assert!(
        matches!(refused, Err(symdyn::Error::Scene { problem }) if problem.contains("nobody") && problem.contains("A"))
    );
}

#[test]
fn a_pathway_over_a_cylinder_is_drawn_on_its_surface() {
    let mut sys = System::new();
    let n = sys.newtonian().clone();
    let c = sys.origin().clone();
    let (r, h) = (0.5f64, 0.7f64);
    // From angle 0 at height 0 to angle 2.2 rad at height h, about z.
    let a = c.locate("A", n.x() * Expr::float(r));
    let b = c.locate(
        "B",
        &(&(n.x() * Expr::float(r * 2.2f64.cos())) + &(n.y() * Expr::float(r * 2.2f64.sin())))
            + &(n.z() * Expr::float(h)),
    );
    let path = Pathway::cylinder(&a, &b, &c, &n.z(), Expr::float(r)).unwrap();
    let points = path.polyline(64).unwrap();
    let b0 = Bindings::new();
    let pos: Vec<[f64; 3]> = points
        .iter()
        .map(|p| {
            let v = p.pos_from(&c).unwrap();
            [n.x(), n.y(), n.z()].map(|e| v.dot(&e).unwrap().eval(&b0).unwrap())
        })
        .collect();
    for p in &pos {
        assert!((p[0].hypot(p[1]) - r).abs() < 1e-12, "off the surface: {p:?}");
    }
    let chord: f64 = pos
        .windows(2)
        .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2) + (w[1][2] - w[0][2]).powi(2)).sqrt())
        .sum();
    let helix = ((r * 2.2).powi(2) + h * h).sqrt();
    assert!((chord - helix).abs() < 1e-3 * helix, "{chord} against the helix's {helix}");
    assert!((path.length().unwrap().eval(&b0).unwrap() - helix).abs() < 1e-12);
    // An actuator along it is drawn in 16 pieces.
    sys.add(&Actuator::new(Expr::float(3.0), path)).unwrap();
    assert_eq!(sys.pathways()[0].0, "actuator 1");
    assert!(sys.pathways()[0].2.eval(&b0).unwrap() == -3.0, "pushing is negative tension");
    assert!(matches!(Pathway::linear(&a, &b).unwrap().polyline(0), Err(symdyn::Error::InvalidOption { .. })));
}
