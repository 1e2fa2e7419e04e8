//! Property tests of the kinematics layer at random numeric orientations of random frame chains
//! (simple rotations about random axes, all twelve body-fixed and space-fixed sequences, unit
//! quaternions and given DCMs), each checked against an independent numeric computation.

use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};
use symdyn::kinematics::{Frame, Mat3, Orientation, Point, Vector};
use symdyn::symbolic::{Bindings, Expr, Symbol};

const SEQUENCES: [&str; 12] = ["121", "131", "212", "232", "313", "323", "123", "132", "213", "231", "312", "321"];

/// One link of a random chain: how it is oriented, with numeric values for its angle coordinates.
#[derive(Clone, Debug)]
enum Kind {
    Axis([f64; 3]),
    Body(usize),
    Space(usize),
    Quaternion,
    /// A DCM given as a simple rotation about z written out by hand.
    Dcm,
}

#[derive(Clone, Debug)]
struct LinkSpec {
    kind: Kind,
    /// Values of q, q', q'' for up to four coordinates.
    q: [[f64; 3]; 4],
}

fn kind() -> impl Strategy<Value = Kind> {
    prop_oneof![
        proptest::array::uniform3(-1.0f64..1.0)
            .prop_filter("non-degenerate axis", |a| a.iter().map(|x| x * x).sum::<f64>() > 0.05)
            .prop_map(|a| {
                let n = a.iter().map(|x| x * x).sum::<f64>().sqrt();
                Kind::Axis([a[0] / n, a[1] / n, a[2] / n])
            }),
        (0usize..12).prop_map(Kind::Body),
        (0usize..12).prop_map(Kind::Space),
        Just(Kind::Quaternion),
        Just(Kind::Dcm),
    ]
}

fn link() -> impl Strategy<Value = LinkSpec> {
    (kind(), proptest::array::uniform4(proptest::array::uniform3(-2.0f64..2.0))).prop_map(|(kind, mut q)| {
        if matches!(kind, Kind::Quaternion) {
            // A unit quaternion, and a rate tangent to the unit sphere (q . q' = 0).
            let norm = (0..4).map(|i| q[i][0].powi(2)).sum::<f64>().sqrt().max(1e-3);
            for v in q.iter_mut() {
                v[0] /= norm;
            }
            let dot: f64 = (0..4).map(|i| q[i][0] * q[i][1]).sum();
            for i in 0..4 {
                q[i][1] -= dot * q[i][0];
            }
        }
        LinkSpec { kind, q }
    })
}

struct Chain {
    frames: Vec<Frame>,
    bindings: Bindings,
}

/// Builds N = frames[0] and one child per spec. Axis components are exact constants bound numerically.
fn build(specs: &[LinkSpec]) -> Chain {
    let n = Frame::newtonian("N");
    let mut frames = vec![n];
    let mut b = Bindings::new();
    for (k, s) in specs.iter().enumerate() {
        let parent = frames.last().unwrap().clone();
        let qs: Vec<Symbol> = (0..4).map(|i| Symbol::coordinate(format!("q{k}_{i}"))).collect();
        let vals = s.q;
        let orientation = match &s.kind {
            Kind::Axis(a) => {
                let c: Vec<Symbol> = (0..3).map(|i| Symbol::constant(format!("a{k}_{i}"))).collect();
                for i in 0..3 {
                    b.set(&c[i], a[i]);
                }
                let axis = Vector::new(&parent, [c[0].expr(), c[1].expr(), c[2].expr()]);
                Orientation::Axis { axis, angle: qs[0].expr() }
            }
            Kind::Body(i) | Kind::Space(i) => {
                let seq = symdyn::kinematics::parse_sequence(SEQUENCES[*i]).unwrap();
                let angles = [qs[0].expr(), qs[1].expr(), qs[2].expr()];
                if matches!(s.kind, Kind::Body(_)) {
                    Orientation::BodyFixed { sequence: seq, angles }
                } else {
                    Orientation::SpaceFixed { sequence: seq, angles }
                }
            }
            Kind::Quaternion => Orientation::Quaternion([qs[0].expr(), qs[1].expr(), qs[2].expr(), qs[3].expr()]),
            Kind::Dcm => {
                let (c, s) = (qs[0].expr().cos(), qs[0].expr().sin());
                let z = Expr::zero();
                Orientation::Dcm(Mat3::new(
                    c.clone(),
                    s.clone(),
                    z.clone(),
                    -s,
                    c,
                    z.clone(),
                    z.clone(),
                    z,
                    Expr::one(),
                ))
            }
        };
        for i in 0..4 {
            for d in 0..3 {
                b.set_derivative(&qs[i], d as u32, vals[i][d]);
            }
        }
        frames.push(parent.orient(format!("F{k}"), orientation).unwrap());
    }
    Chain { frames, bindings: b }
}

fn num(m: &Mat3, b: &Bindings) -> Matrix3<f64> {
    Matrix3::from_fn(|i, j| m[(i, j)].eval(b).unwrap())
}

fn num3(v: &[Expr; 3], b: &Bindings) -> Vector3<f64> {
    Vector3::new(v[0].eval(b).unwrap(), v[1].eval(b).unwrap(), v[2].eval(b).unwrap())
}

/// The same chain's numeric values shifted along the trajectory q(t) = q + q' t + q'' t^2 / 2.
fn at_time(specs: &[LinkSpec], t: f64) -> Vec<LinkSpec> {
    specs
        .iter()
        .map(|s| {
            let mut s = s.clone();
            for v in s.q.iter_mut() {
                v[0] += v[1] * t + 0.5 * v[2] * t * t;
            }
            s
        })
        .collect()
}

/// The root of a point's chain of positions.
fn origin_of(p: &Point) -> Point {
    let mut cur = p.clone();
    while let Some((q, _)) = cur.parent() {
        cur = q.clone();
    }
    cur
}

fn config() -> Config {
    Config { cases: 1000, rng_seed: RngSeed::Fixed(0x5eed_0002), failure_persistence: None, ..Config::default() }
}

fn chain_specs() -> impl Strategy<Value = Vec<LinkSpec>> {
    proptest::collection::vec(link(), 1..4)
}

/// A random vector with constant components in a random frame of the chain.
fn random_vector(c: &Chain, which: usize, comps: [f64; 3]) -> (Vector, usize) {
    let f = which % c.frames.len();
    (Vector::new(&c.frames[f], comps.map(Expr::float)), f)
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn every_dcm_is_a_rotation(specs in chain_specs(), i in 0usize..4, j in 0usize..4) {
        let c = build(&specs);
        let (a, b) = (&c.frames[i % c.frames.len()], &c.frames[j % c.frames.len()]);
        let r = num(&a.dcm(b).unwrap(), &c.bindings);
        prop_assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-10, "{r}");
        prop_assert!((r.determinant() - 1.0).abs() < 1e-10);
        // Composition: ^aR^b = ^aR^N ^NR^b.
        let via_n = num(&a.dcm(&c.frames[0]).unwrap(), &c.bindings) * num(&c.frames[0].dcm(b).unwrap(), &c.bindings);
        prop_assert!((r - via_n).norm() < 1e-10);
    }

    #[test]
    fn dot_and_cross_do_not_depend_on_the_frame(specs in chain_specs(), fa in 0usize..4, fb in 0usize..4,
                                                 ca in proptest::array::uniform3(-2.0f64..2.0),
                                                 cb in proptest::array::uniform3(-2.0f64..2.0), g in 0usize..4) {
        let c = build(&specs);
        let (u, _) = random_vector(&c, fa, ca);
        let (v, _) = random_vector(&c, fb, cb);
        let n = &c.frames[0];
        let un = num3(&u.components_in(n).unwrap(), &c.bindings);
        let vn = num3(&v.components_in(n).unwrap(), &c.bindings);
        let d = u.dot(&v).unwrap().eval(&c.bindings).unwrap();
        prop_assert!((d - un.dot(&vn)).abs() < 1e-10 * (1.0 + d.abs()));
        // symmetric
        prop_assert!((d - v.dot(&u).unwrap().eval(&c.bindings).unwrap()).abs() < 1e-10 * (1.0 + d.abs()));
        // the cross product, read in any frame of the chain, is the numeric cross product
        let other = &c.frames[g % c.frames.len()];
        let w = u.cross(&v).unwrap();
        let wn = num3(&w.components_in(n).unwrap(), &c.bindings);
        prop_assert!((wn - un.cross(&vn)).norm() < 1e-10 * (1.0 + wn.norm()));
        let wg = num3(&w.express(other).unwrap().components_in(n).unwrap(), &c.bindings);
        prop_assert!((wg - wn).norm() < 1e-10 * (1.0 + wn.norm()));
        // antisymmetric
        let w2 = num3(&v.cross(&u).unwrap().components_in(n).unwrap(), &c.bindings);
        prop_assert!((wn + w2).norm() < 1e-10 * (1.0 + wn.norm()));
    }

    #[test]
    fn transport_theorem_matches_differentiating_components(specs in chain_specs(), fa in 0usize..4, g in 0usize..4) {
        let c = build(&specs);
        // A vector whose components in its frame depend on the coordinates too.
        let f = &c.frames[fa % c.frames.len()];
        let leaves: Vec<Expr> = c.frames.last().unwrap().dcm(&c.frames[0]).unwrap().iter().take(3).cloned().collect();
        let v = Vector::new(f, [leaves[0].clone(), leaves[1].clone() * Expr::int(2), Expr::one()]);
        let target = &c.frames[g % c.frames.len()];
        let transport = v.dt(target).unwrap().components_in(target).unwrap();
        let direct: Vec<Expr> = v.components_in(target).unwrap().iter().map(Expr::dt).collect();
        for i in 0..3 {
            let (a, b) = (transport[i].eval(&c.bindings).unwrap(), direct[i].eval(&c.bindings).unwrap());
            prop_assert!((a - b).abs() < 1e-9 * (1.0 + b.abs()), "{i}: {a} vs {b}");
        }
    }

    #[test]
    fn angular_velocity_is_the_skew_part_of_the_dcm_rate(specs in chain_specs(), i in 0usize..4, j in 0usize..4) {
        let c = build(&specs);
        let (ia, ib) = (i % c.frames.len(), j % c.frames.len());
        let (a, b) = (&c.frames[ia], &c.frames[ib]);
        let w = num3(&a.ang_vel_in(b).unwrap().components_in(a).unwrap(), &c.bindings);
        let h = 1e-5;
        let r_at = |t: f64| {
            let ct = build(&at_time(&specs, t));
            num(&ct.frames[ia].dcm(&ct.frames[ib]).unwrap(), &ct.bindings)
        };
        let r = num(&a.dcm(b).unwrap(), &c.bindings);
        let dr = (r_at(h) - r_at(-h)) / (2.0 * h);
        let wm = dr * r.transpose();
        let fd = Vector3::new(wm[(1, 2)], wm[(2, 0)], wm[(0, 1)]);
        // Quaternions are only unit to first order along the shifted trajectory; allow for that.
        prop_assert!((w - fd).norm() < 1e-5 * (1.0 + w.norm()), "{w} vs {fd}");
    }

    #[test]
    fn two_point_theorem_matches_differentiating_the_position(specs in chain_specs(),
                                                              r in proptest::array::uniform3(-2.0f64..2.0)) {
        let c = build(&specs);
        let n = &c.frames[0];
        let body = c.frames.last().unwrap();
        let x = Symbol::coordinate("x");
        let mut bind = c.bindings.clone();
        bind.set(&x, 0.3).set_derivative(&x, 1, -0.7).set_derivative(&x, 2, 0.2);
        let origin = Point::fixed_in("No", n);
        let place = |fr: &[Frame]| {
            let o = origin.locate("O", fr[0].x() * x.expr() + fr[1].y() * x.expr().sin());
            let p = o.locate("P", Vector::new(fr.last().unwrap(), r.map(Expr::float)));
            (o, p)
        };
        let (o, p) = place(&c.frames);
        let two_pt = num3(&p.v2pt(&o, n, body).unwrap().components_in(n).unwrap(), &bind);
        // Independent: a central difference of P's position along the trajectory (x moves too).
        let h = 1e-5;
        let pos_at = |t: f64| {
            let ct = build(&at_time(&specs, t));
            let mut bt = ct.bindings.clone();
            bt.set(&x, 0.3 - 0.7 * t + 0.1 * t * t);
            let (_, pt) = place(&ct.frames);
            num3(&pt.pos_from(&origin_of(&pt)).unwrap().components_in(&ct.frames[0]).unwrap(), &bt)
        };
        let fd = (pos_at(h) - pos_at(-h)) / (2.0 * h);
        prop_assert!((fd - two_pt).norm() < 1e-5 * (1.0 + fd.norm()), "{fd} vs {two_pt}");
        let by_def = num3(&p.vel(n).unwrap().components_in(n).unwrap(), &bind);
        prop_assert!((by_def - two_pt).norm() < 1e-9 * (1.0 + by_def.norm()));
        let a_def = num3(&p.acc(n).unwrap().components_in(n).unwrap(), &bind);
        let a_two = num3(&p.a2pt(&o, n, body).unwrap().components_in(n).unwrap(), &bind);
        prop_assert!((a_def - a_two).norm() < 1e-8 * (1.0 + a_def.norm()));
    }
}
