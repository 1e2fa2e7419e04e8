//! The chapter's inverted pendulum on a cart: cart `A` (a particle) on a horizontal track in `N`, pole
//! `B` (a rigid body) pinned to it, `theta` from `n_y` to `b_y` with `-n_z` sense, control force `F_c`.

use crate::dynamics::{Body, Load, Model, ModelBuilder, NewtonEuler};
use crate::kinematics::{Dyadic, Frame, Point};
use crate::symbolic::{Bindings, Expr, Symbol, SymbolKind};

/// The cart-pole with its symbols, frames, points and model.
#[derive(Clone, Debug)]
pub struct CartPole {
    /// `n_x` measure of the cart's position from `No`.
    pub x: Symbol,
    /// Angle from `n_y` to `b_y`, `-n_z` sense (0 is upright).
    pub theta: Symbol,
    /// Mass of the cart `A`.
    pub m_a: Symbol,
    /// Mass of the pole `B`.
    pub m_b: Symbol,
    /// Distance from `A` to `Bcm`.
    pub l: Symbol,
    /// `B`'s moment of inertia about `Bcm` for `b_z`.
    pub i_zz: Symbol,
    /// Gravitational acceleration.
    pub g: Symbol,
    /// `n_x` measure of the control force on `A` (specified).
    pub f_c: Symbol,
    /// Constraint unknowns of the free-body analysis: pin force `R_x`, `R_y` on `B` from `A`, normal
    /// force `N` on `A`.
    pub r_x: Symbol,
    /// See `r_x`.
    pub r_y: Symbol,
    /// See `r_x`.
    pub normal: Symbol,
    /// The Newtonian frame.
    pub n: Frame,
    /// The pole's frame.
    pub b: Frame,
    /// A point fixed in `N`.
    pub no: Point,
    /// The cart.
    pub a: Point,
    /// The pole's mass center.
    pub bcm: Point,
    /// The model (speeds `u = (x', theta')`).
    pub model: Model,
}

fn sym(name: &str, latex: &str, kind: SymbolKind) -> Symbol {
    Symbol::with_latex(name, latex, kind)
}

/// Builds the chapter's cart-pole.
///
/// ```
/// let cp = symdyn::models::cart_pole();
/// let eom = symdyn::dynamics::kane(&cp.model).unwrap();
/// assert_eq!(eom.mass_matrix()[(0, 1)].to_string(), "L*m_B*cos(theta)");
/// ```
pub fn cart_pole() -> CartPole {
    let x = Symbol::coordinate("x");
    let theta = Symbol::coordinate("theta");
    let m_a = sym("m_A", "m^A", SymbolKind::Constant);
    let m_b = sym("m_B", "m^B", SymbolKind::Constant);
    let l = Symbol::constant("L");
    let i_zz = Symbol::constant("I_zz");
    let g = Symbol::constant("g");
    let f_c = sym("F_c", "F_c", SymbolKind::Input);
    let n = Frame::newtonian("N");
    let b = n.orient_axis("B", &-n.z(), &theta.expr()).expect("n_z is expressed in N");
    let no = Point::fixed_in("No", &n);
    let a = no.locate("A", n.x() * x.expr());
    let bcm = a.locate("Bcm", b.y() * l.expr());
    let inertia =
        Dyadic::inertia(&b, [Expr::zero(), Expr::zero(), i_zz.expr(), Expr::zero(), Expr::zero(), Expr::zero()]);
    let model = ModelBuilder::new(&n)
        .origin(&no)
        .coordinates(&[x.clone(), theta.clone()])
        .body(Body::particle("A", &a, m_a.expr()))
        .body(Body::rigid("B", &b, &bcm, m_b.expr(), inertia))
        .load(Load::force(&a, n.x() * f_c.expr()))
        .gravity(n.y() * -g.expr())
        .constants(&[m_a.clone(), m_b.clone(), l.clone(), i_zz.clone(), g.clone()])
        .inputs(std::slice::from_ref(&f_c))
        .units(&[
            (&x, "m"),
            (&theta, "rad"),
            (&f_c, "N"),
            (&m_a, "kg"),
            (&m_b, "kg"),
            (&l, "m"),
            (&i_zz, "kg m^2"),
            (&g, "m/s^2"),
        ])
        .build()
        .expect("the cart-pole is a well-formed model");
    CartPole {
        x,
        theta,
        m_a,
        m_b,
        l,
        i_zz,
        g,
        f_c,
        r_x: Symbol::dynamic("R_x"),
        r_y: Symbol::dynamic("R_y"),
        normal: Symbol::dynamic("N"),
        n,
        b,
        no,
        a,
        bcm,
        model,
    }
}

impl CartPole {
    /// The chapter's parameter values: `m_A = 10 kg, m_B = 1 kg, L = 0.5 m, I_zz = 0.08333 kg m^2,
    /// g = 9.8 m/s^2`, in the order of the equations' constants `(m_A, m_B, L, I_zz, g)`.
    pub fn parameter_values(&self) -> [f64; 5] {
        [10.0, 1.0, 0.5, 0.08333, 9.8]
    }

    /// The parameter values as bindings.
    pub fn parameters(&self) -> Bindings {
        let mut b = Bindings::new();
        for (s, v) in [&self.m_a, &self.m_b, &self.l, &self.i_zz, &self.g].into_iter().zip(self.parameter_values()) {
            b.set(s, v);
        }
        b
    }

    /// The chapter's free-body analysis (30.4, 30.6): pin force `R_x n_x + R_y n_y` on `B` at `A` and its
    /// reaction on `A`, normal force `N n_y` on `A`; unknowns `x'', theta'', R_x, R_y, N`.
    pub fn newton_euler(&self) -> NewtonEuler<'_> {
        let pin = self.n.x() * self.r_x.expr() + self.n.y() * self.r_y.expr();
        NewtonEuler::new(&self.model)
            .load_on("B", Load::force(&self.a, pin.clone()))
            .and_then(|ne| ne.load_on("A", Load::force(&self.a, -pin)))
            .and_then(|ne| ne.load_on("A", Load::force(&self.a, self.n.y() * self.normal.expr())))
            .expect("bodies A and B exist")
            .unknowns(&[self.r_x.clone(), self.r_y.clone(), self.normal.clone()])
    }
}
