//! A planar four-bar linkage: crank `A` (angle `q1` from `n_x`), coupler `B` (`q2`) and rocker `C`
//! (`q3`), three uniform bars pinned in a closed loop over a ground link of length `l0`, under gravity
//! `-g n_y`. One degree of freedom: the loop closes by two configuration constraints, solved for the
//! coupler and rocker angles, whose rates are the dependent speeds.

use crate::dynamics::{Body, Model, ModelBuilder};
use crate::kinematics::{Dyadic, Frame, Point};
use crate::symbolic::{Bindings, Expr, Symbol};

/// The four-bar with its symbols and model.
#[derive(Clone, Debug)]
pub struct FourBar {
    /// Crank angle (independent).
    pub q1: Symbol,
    /// Coupler angle (dependent).
    pub q2: Symbol,
    /// Rocker angle (dependent).
    pub q3: Symbol,
    /// Ground, crank, coupler and rocker lengths.
    pub lengths: [Symbol; 4],
    /// Crank, coupler and rocker masses.
    pub masses: [Symbol; 3],
    /// Gravitational acceleration.
    pub g: Symbol,
    /// The Newtonian frame.
    pub n: Frame,
    /// The model: speeds are the rates, `q2'` and `q3'` dependent.
    pub model: Model,
}

fn bar(name: &str, frame: &Frame, cm: &Point, m: &Symbol, l: &Symbol) -> Body {
    let i = m.expr() * l.expr().powi(2) / 12;
    Body::rigid(
        name,
        frame,
        cm,
        m.expr(),
        Dyadic::inertia(frame, [Expr::zero(), i.clone(), i, Expr::zero(), Expr::zero(), Expr::zero()]),
    )
}

/// Builds the four-bar.
///
/// ```
/// let fb = symdyn::models::four_bar();
/// let eom = symdyn::dynamics::kane(&fb.model).unwrap();
/// let c = eom.constraints().unwrap();
/// assert_eq!((c.configuration().len(), c.len()), (2, 2));
/// assert_eq!(c.dependent_speeds(), &[1, 2]);
/// ```
pub fn four_bar() -> FourBar {
    let (q1, q2, q3) = (Symbol::coordinate("q1"), Symbol::coordinate("q2"), Symbol::coordinate("q3"));
    let lengths = [Symbol::constant("l0"), Symbol::constant("l1"), Symbol::constant("l2"), Symbol::constant("l3")];
    let masses = [Symbol::constant("m1"), Symbol::constant("m2"), Symbol::constant("m3")];
    let g = Symbol::constant("g");
    let n = Frame::newtonian("N");
    let a = n.orient_axis("A", &n.z(), &q1.expr()).expect("n_z is in N");
    let b = n.orient_axis("B", &n.z(), &q2.expr()).expect("n_z is in N");
    let c = n.orient_axis("C", &n.z(), &q3.expr()).expect("n_z is in N");
    let [l0, l1, l2, l3] = lengths.clone().map(|s| s.expr());
    let o = Point::fixed_in("O", &n);
    let d = o.locate("D", n.x() * l0.clone());
    let a_cm = o.locate("Acm", a.x() * (&l1 / 2));
    let p = o.locate("P", a.x() * l1.clone());
    let b_cm = p.locate("Bcm", b.x() * (&l2 / 2));
    let c_cm = d.locate("Ccm", c.x() * (&l3 / 2));
    // The coupler's far end must meet the rocker's: P + l2 b_x = D + l3 c_x.
    let (c1, s1) = (q1.expr().cos(), q1.expr().sin());
    let (c2, s2) = (q2.expr().cos(), q2.expr().sin());
    let (c3, s3) = (q3.expr().cos(), q3.expr().sin());
    let loop_x = &l1 * c1 + &l2 * c2 - &l3 * c3 - l0;
    let loop_y = &l1 * s1 + &l2 * s2 - &l3 * s3;
    let model = ModelBuilder::new(&n)
        .origin(&o)
        .coordinates(&[q1.clone(), q2.clone(), q3.clone()])
        .body(bar("A", &a, &a_cm, &masses[0], &lengths[1]))
        .body(bar("B", &b, &b_cm, &masses[1], &lengths[2]))
        .body(bar("C", &c, &c_cm, &masses[2], &lengths[3]))
        .gravity(n.y() * -g.expr())
        .configuration_constraints(&[loop_x, loop_y])
        .dependent_coordinates(&[q2.clone(), q3.clone()])
        .dependent_speeds(&[q2.dt_n(1), q3.dt_n(1)])
        .build()
        .expect("the four-bar is a well-formed model");
    FourBar { q1, q2, q3, lengths, masses, g, n, model }
}

impl FourBar {
    /// A Grashof crank-rocker: `l0 = 0.8, l1 = 0.3, l2 = 0.9, l3 = 0.6` m, masses `1, 2, 1.5` kg,
    /// `g = 9.81` m/s².
    pub fn parameters(&self) -> Bindings {
        let mut b = Bindings::new();
        for (s, v) in self.lengths.iter().zip([0.8, 0.3, 0.9, 0.6]) {
            b.set(s, v);
        }
        for (s, v) in self.masses.iter().zip([1.0, 2.0, 1.5]) {
            b.set(s, v);
        }
        b.set(&self.g, 9.81);
        b
    }

    /// A rough initial state `[q1, q2, q3, q1', q2', q3']`: crank at 1 rad turning at 2 rad/s, the
    /// others guessed near the open assembly, for
    /// [`crate::numeric::StateDerivative::make_consistent`] to correct.
    pub fn initial_guess(&self) -> Vec<f64> {
        vec![1.0, 0.4, 1.2, 2.0, 0.0, 0.0]
    }
}
