//! A thin disc rolling without slip on a horizontal plane, in two formulations.
//!
//! Frames: yaw `Y` (`q1` about `n_z`, up), lean `L` (`q2` about `y_x`), disc `R` (spin `q3` about
//! `l_y`, the axle). The disc's center is `C = P + r l_z` above the contact point `P`. Speeds are the
//! disc's angular velocity measure numbers in its own frame: `u1 = w.r_x`, `u2 = w.r_y`, `u3 = w.r_z`
//! (as in sympy's `test_kane5.py`, whose published state derivatives the tests reproduce).
//!
//! - [`rolling_disc`]: the contact point's coordinates `q4, q5` (as in sympy's `test_kane5.py`) with
//!   speeds `u4 = q4'`, `u5 = q5'`, dependent through two velocity constraints: the disc's material
//!   point at the contact has no horizontal velocity.
//! - [`rolling_disc_in_rates`]: the same with the coordinate rates as the speeds (`q4'`, `q5'`
//!   dependent), for comparison with Lagrange's equations, which are in the rates.
//! - [`rolling_disc_rolling`]: no contact coordinates and no dependent speeds: `C`'s velocity is given by
//!   rolling directly, `v_C = w x r l_z`; with auxiliary speeds at the contact point that bring the
//!   contact force `F1 y_x + F2 y_y + F3 n_z` into evidence.

use super::bisect;
use crate::Error;
use crate::dynamics::{Body, Load, Model, ModelBuilder};
use crate::kinematics::{Dyadic, Frame, Point, Vector};
use crate::numeric::{Parameters, StateDerivative, eigenvalues};
use crate::symbolic::{Bindings, Expr, Symbol, SymbolKind};

/// A rolling disc with its symbols, frames and model.
#[derive(Clone, Debug)]
pub struct RollingDisc {
    /// Yaw, lean and spin angles (and, for [`rolling_disc`], the contact point's `n_x`, `n_y`).
    pub q: Vec<Symbol>,
    /// The speeds.
    pub u: Vec<Symbol>,
    /// Auxiliary speeds at the contact ([`rolling_disc_rolling`] only).
    pub aux: Vec<Symbol>,
    /// Contact force measure numbers along `y_x`, `y_y`, `n_z` ([`rolling_disc_rolling`] only).
    pub contact_force: Vec<Symbol>,
    /// Mass, radius, gravity.
    pub m: Symbol,
    /// Radius.
    pub r: Symbol,
    /// Gravitational acceleration.
    pub g: Symbol,
    /// The Newtonian frame.
    pub n: Frame,
    /// The lean frame.
    pub l: Frame,
    /// The disc's center.
    pub c: Point,
    /// The model.
    pub model: Model,
}

struct Common {
    q: Vec<Symbol>,
    u: Vec<Symbol>,
    m: Symbol,
    r: Symbol,
    g: Symbol,
    n: Frame,
    y: Frame,
    l: Frame,
    disc: Frame,
}

fn common(with_contact: bool) -> Common {
    let mut q: Vec<Symbol> = (1..=3).map(|i| Symbol::coordinate(format!("q{i}"))).collect();
    let mut u: Vec<Symbol> = (1..=3).map(|i| Symbol::speed(format!("u{i}"))).collect();
    if with_contact {
        q.extend((4..=5).map(|i| Symbol::coordinate(format!("q{i}"))));
        u.extend((4..=5).map(|i| Symbol::speed(format!("u{i}"))));
    }
    let n = Frame::newtonian("N");
    let y = n.orient_axis("Y", &n.z(), &q[0].expr()).expect("n_z is in N");
    let l = y.orient_axis("L", &y.x(), &q[1].expr()).expect("y_x is in Y");
    let disc = l.orient_axis("R", &l.y(), &q[2].expr()).expect("l_y is in L");
    Common { q, u, m: Symbol::constant("m"), r: Symbol::constant("r"), g: Symbol::constant("g"), n, y, l, disc }
}

fn disc_body(c: &Common, center: &Point) -> Body {
    let (m, r) = (c.m.expr(), c.r.expr());
    let d = &m * r.powi(2) / 4;
    let a = &m * r.powi(2) / 2;
    Body::rigid(
        "R",
        &c.disc,
        center,
        m,
        Dyadic::inertia(&c.l, [d.clone(), a, d, Expr::zero(), Expr::zero(), Expr::zero()]),
    )
}

fn speed_definitions(c: &Common) -> Result<Vec<(Symbol, Expr)>, crate::Error> {
    let w = c.disc.ang_vel_in(&c.n)?;
    let r = &c.disc;
    Ok(vec![(c.u[0].clone(), w.dot(&r.x())?), (c.u[1].clone(), w.dot(&r.y())?), (c.u[2].clone(), w.dot(&r.z())?)])
}

/// The rolling disc with the contact point's coordinates and two dependent speeds.
///
/// ```
/// let d = symdyn::models::rolling_disc();
/// let eom = symdyn::dynamics::kane(&d.model).unwrap();
/// assert_eq!(eom.constraints().unwrap().dependent_speeds(), &[3, 4]);
/// ```
pub fn rolling_disc() -> RollingDisc {
    rolling_disc_with_dependent_speeds(&[3, 4]).expect("u4 and u5 are a valid split")
}

/// [`rolling_disc`] with another choice of the two dependent speeds, by index among `u1..u5` (the
/// motion is the same whichever pair the constraints can be solved for).
///
/// ```
/// let d = symdyn::models::rolling_disc_with_dependent_speeds(&[1, 3]).unwrap(); // u2 and u4
/// assert!(symdyn::models::rolling_disc_with_dependent_speeds(&[0, 2]).is_err()); // u1, u3: not determined
/// ```
///
/// # Errors
/// [`crate::Error::DependentBlockSingular`] for a pair the constraints do not determine; the other
/// errors of [`ModelBuilder::build`] for indices out of range or repeated.
pub fn rolling_disc_with_dependent_speeds(dependent: &[usize]) -> Result<RollingDisc, Error> {
    with_contact(dependent, false)
}

/// [`rolling_disc`] with the coordinate rates as its speeds, `q4'` and `q5'` dependent.
///
/// ```
/// let d = symdyn::models::rolling_disc_in_rates();
/// assert!(d.model.speeds_are_rates());
/// ```
pub fn rolling_disc_in_rates() -> RollingDisc {
    with_contact(&[3, 4], true).expect("q4' and q5' are a valid split")
}

fn with_contact(dependent: &[usize], rates: bool) -> Result<RollingDisc, Error> {
    let c = common(true);
    let o = Point::fixed_in("O", &c.n);
    let p = o.locate("P", c.n.x() * c.q[3].expr() + c.n.y() * c.q[4].expr());
    let center = p.locate("C", c.l.z() * c.r.expr());
    let mut defs = speed_definitions(&c).expect("the disc's frames are connected");
    defs.push((c.u[3].clone(), c.q[3].dt_n(1)));
    defs.push((c.u[4].clone(), c.q[4].dt_n(1)));
    // The disc's material point at the contact: v_C + w x (-r l_z), horizontal components zero.
    let w = c.disc.ang_vel_in(&c.n).expect("connected");
    let contact = &center.vel(&c.n).expect("connected") + &w.cross(&(c.l.z() * -c.r.expr())).expect("connected");
    let constraints = [contact.dot(&c.y.x()).expect("connected"), contact.dot(&c.y.y()).expect("connected")];
    // An index past u5 names a speed that is not the model's, which the builder refuses by name.
    let speed = |i: usize| if rates { c.q[i].dt_n(1) } else { c.u[i].expr() };
    let dependent_speeds: Vec<Expr> = dependent
        .iter()
        .map(|&i| if i < c.q.len() { speed(i) } else { Symbol::speed(format!("u{}", i + 1)).expr() })
        .collect();
    let builder = ModelBuilder::new(&c.n).origin(&o).coordinates(&c.q);
    let builder = if rates { builder } else { builder.speeds(&defs) };
    let model = builder
        .body(disc_body(&c, &center))
        .gravity(c.n.z() * -c.g.expr())
        .constants(&[c.m.clone(), c.r.clone(), c.g.clone()])
        .velocity_constraints(&constraints)
        .dependent_speeds(&dependent_speeds)
        .build()?;
    Ok(RollingDisc {
        q: c.q,
        u: c.u,
        aux: Vec::new(),
        contact_force: Vec::new(),
        m: c.m,
        r: c.r,
        g: c.g,
        n: c.n,
        l: c.l,
        c: center,
        model,
    })
}

/// The rolling disc with `C`'s velocity given by rolling: three coordinates, three speeds, no
/// constraints; auxiliary speeds at the contact bring the contact force into evidence.
///
/// ```
/// let d = symdyn::models::rolling_disc_rolling();
/// let eom = symdyn::dynamics::kane(&d.model).unwrap();
/// assert!(eom.constraints().is_none());
/// assert_eq!(eom.auxiliary_equations().len(), 3);
/// ```
pub fn rolling_disc_rolling() -> RollingDisc {
    let c = common(false);
    let aux: Vec<Symbol> = (1..=3).map(|i| Symbol::speed(format!("ua{i}"))).collect();
    let force: Vec<Symbol> = (1..=3).map(|i| Symbol::new(format!("F{i}"), SymbolKind::Input)).collect();
    let w = Vector::new(&c.disc, [c.u[0].expr(), c.u[1].expr(), c.u[2].expr()]);
    let slip = &(c.y.x() * aux[0].expr()) + &(&(c.y.y() * aux[1].expr()) + &(c.n.z() * aux[2].expr()));
    let contact = Point::builder("P").velocity(&c.n, slip.clone()).build();
    let v_c = &slip + &w.cross(&(c.l.z() * c.r.expr())).expect("one frame");
    let center = Point::builder("C").velocity(&c.n, v_c).build();
    let f = &(c.y.x() * force[0].expr()) + &(&(c.y.y() * force[1].expr()) + &(c.n.z() * force[2].expr()));
    let model = ModelBuilder::new(&c.n)
        .coordinates(&c.q)
        .speeds(&speed_definitions(&c).expect("the disc's frames are connected"))
        .auxiliary_speeds(&aux)
        .body(disc_body(&c, &center))
        .load(Load::force(&contact, f))
        .gravity(c.n.z() * -c.g.expr())
        .constants(&[c.m.clone(), c.r.clone(), c.g.clone()])
        .build()
        .expect("the rolling disc is a well-formed model");
    RollingDisc { q: c.q, u: c.u, aux, contact_force: force, m: c.m, r: c.r, g: c.g, n: c.n, l: c.l, c: center, model }
}

impl RollingDisc {
    /// Upright rolling at spin rate `omega` about the axle (the contact speeds follow from the
    /// constraints): `u2 = omega` for speeds in the disc's frame, `q3' = omega` in the rates.
    pub fn upright(&self, omega: f64) -> Vec<f64> {
        let mut x = vec![0.0; 2 * self.q.len()];
        x[self.q.len() + if self.model.speeds_are_rates() { 2 } else { 1 }] = omega;
        x
    }

    /// The spin rate above which upright rolling is stable, found from the eigenvalues of the
    /// constrained linearization of [`rolling_disc_in_rates`]'s equations in `[lo, hi]` (speeds that
    /// do not turn with the disc: in the disc's frame, the linearization about steady rolling is
    /// periodic in the spin angle and its eigenvalues say nothing of stability). The sum of the squared
    /// eigenvalues is real and smooth through the crossing (positive while a lean mode diverges,
    /// negative once both oscillate), and bisection finds its sign change to the last bit.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] for a model whose speeds are not the rates; as for
    /// [`crate::numeric::Linearizer::linearize`] and [`crate::numeric::eigenvalues`];
    /// [`Error::NoConvergence`] when `[lo, hi]` holds no crossing.
    pub fn critical_spin_rate(&self, rhs: &StateDerivative, p: &Parameters, lo: f64, hi: f64) -> Result<f64, Error> {
        if !self.model.speeds_are_rates() {
            return Err(Error::InvalidOption {
                what: "a critical spin rate from speeds that turn with the disc: use rolling_disc_in_rates".into(),
            });
        }
        let indicator = |omega: f64| -> Result<f64, Error> {
            Ok(eigenvalues(&rhs.linearize(0.0, &self.upright(omega), &[], p)?.a)?.iter().map(|l| (l * l).re).sum())
        };
        bisect(indicator, lo, hi)
    }

    /// `g = 9.81` m/s², `r = 0.26` m, `m = 3.43` kg.
    pub fn parameters(&self) -> Bindings {
        let mut b = Bindings::new();
        b.set(&self.m, 3.43).set(&self.r, 0.26).set(&self.g, 9.81);
        b
    }
}
