//! The n-link planar pendulum of uniform rods on a cart, exactly as the anchors define it
//! (the n-link problem of the comparisons, `compare/sympy_nlink.py`): rod `i` is `B_{i-1}` rotated through `-q_i` about `n_z`
//! (relative joint angles, all zero upright), joint points `P_i = P_{i-1} + l_i b_i,y`, mass centers at
//! the rods' middles, central inertia `(m_i l_i^2 / 12)(b_x b_x + b_z b_z)`, force `F n_x` on the cart.

use crate::dynamics::{Body, Load, Model, ModelBuilder, NewtonEuler};
use crate::kinematics::{Dyadic, Frame, Point};
use crate::symbolic::{Bindings, Expr, Symbol};

/// The n-link pendulum on a cart.
#[derive(Clone, Debug)]
pub struct NPendulumCart {
    /// Number of rods.
    pub n_links: usize,
    /// The cart's coordinate.
    pub x: Symbol,
    /// Relative joint angles `q_1..q_n`.
    pub q: Vec<Symbol>,
    /// Cart mass.
    pub m_a: Symbol,
    /// Gravity.
    pub g: Symbol,
    /// Rod masses.
    pub m: Vec<Symbol>,
    /// Rod lengths.
    pub l: Vec<Symbol>,
    /// The specified force on the cart.
    pub f: Symbol,
    /// Frames `N, B_1, ..., B_n`.
    pub frames: Vec<Frame>,
    /// Joint points `P_0 = A, P_1, ..., P_n`.
    pub joints: Vec<Point>,
    /// The model.
    pub model: Model,
    /// Pin force unknowns `(R_ix, R_iy)` on rod `i` from its parent, and the normal force on the cart.
    pub pin_unknowns: Vec<(Symbol, Symbol)>,
    /// See `pin_unknowns`.
    pub normal: Symbol,
}

/// Builds the model for `n` rods (n >= 1).
///
/// ```
/// let p = symdyn::models::n_pendulum_cart(2);
/// assert_eq!(p.model.coordinates().len(), 3);
/// ```
pub fn n_pendulum_cart(n: usize) -> NPendulumCart {
    let x = Symbol::coordinate("x");
    let q: Vec<Symbol> = (1..=n).map(|i| Symbol::coordinate(format!("q_{i}"))).collect();
    let m_a = Symbol::constant("m_A");
    let g = Symbol::constant("g");
    let m: Vec<Symbol> = (1..=n).map(|i| Symbol::constant(format!("m_{i}"))).collect();
    let l: Vec<Symbol> = (1..=n).map(|i| Symbol::constant(format!("l_{i}"))).collect();
    let f = Symbol::input("F");
    let nf = Frame::newtonian("N");
    let o = Point::fixed_in("O", &nf);
    let a = o.locate("A", nf.x() * x.expr());
    let mut frames = vec![nf.clone()];
    let mut joints = vec![a.clone()];
    let mut builder = ModelBuilder::new(&nf).origin(&o).body(Body::particle("A", &a, m_a.expr()));
    for i in 0..n {
        let parent = frames[i].clone();
        let bi = parent.orient_axis(format!("B_{}", i + 1), &-parent.z(), &q[i].expr()).expect("axis in parent");
        let p_prev = joints[i].clone();
        let gi = p_prev.locate(format!("G_{}", i + 1), bi.y() * (l[i].expr() / 2));
        let pi = p_prev.locate(format!("P_{}", i + 1), bi.y() * l[i].expr());
        let izz = m[i].expr() * l[i].expr().powi(2) / 12;
        let inertia = Dyadic::inertia(&bi, [izz.clone(), Expr::zero(), izz, Expr::zero(), Expr::zero(), Expr::zero()]);
        builder = builder.body(Body::rigid(format!("B_{}", i + 1), &bi, &gi, m[i].expr(), inertia));
        frames.push(bi);
        joints.push(pi);
    }
    let mut coords = vec![x.clone()];
    coords.extend(q.iter().cloned());
    let mut constants = vec![m_a.clone(), g.clone()];
    constants.extend(m.iter().cloned());
    constants.extend(l.iter().cloned());
    let model = builder
        .coordinates(&coords)
        .load(Load::force(&a, nf.x() * f.expr()))
        .gravity(nf.y() * -g.expr())
        .constants(&constants)
        .inputs(std::slice::from_ref(&f))
        .build()
        .expect("the n-link pendulum on a cart is a well-formed model");
    let pin_unknowns =
        (1..=n).map(|i| (Symbol::dynamic(format!("R_{i}x")), Symbol::dynamic(format!("R_{i}y")))).collect();
    NPendulumCart {
        n_links: n,
        x,
        q,
        m_a,
        g,
        m,
        l,
        f,
        frames,
        joints,
        model,
        pin_unknowns,
        normal: Symbol::dynamic("N"),
    }
}

impl NPendulumCart {
    /// The anchors' values: `m_A = 10, g = 9.81, m_i = 1, l_i = 1`, in the order of the constants.
    pub fn parameter_values(&self) -> Vec<f64> {
        let mut v = vec![10.0, 9.81];
        v.extend(std::iter::repeat_n(1.0, 2 * self.n_links));
        v
    }

    /// The parameter values as bindings.
    pub fn parameters(&self) -> Bindings {
        let mut b = Bindings::new();
        let syms: Vec<&Symbol> = [&self.m_a, &self.g].into_iter().chain(&self.m).chain(&self.l).collect();
        for (s, v) in syms.into_iter().zip(self.parameter_values()) {
            b.set(s, v);
        }
        b
    }

    /// The free-body analysis: at each joint `P_{i-1}` the pin force `R_ix n_x + R_iy n_y` on rod `i` and
    /// its reaction on the parent (rod `i-1` or the cart), and the normal force `N n_y` on the cart.
    pub fn newton_euler(&self) -> NewtonEuler<'_> {
        let nf = &self.frames[0];
        let mut ne = NewtonEuler::new(&self.model);
        let mut unknowns = Vec::new();
        for i in 0..self.n_links {
            let (rx, ry) = &self.pin_unknowns[i];
            let pin = nf.x() * rx.expr() + nf.y() * ry.expr();
            let parent = if i == 0 { "A".to_string() } else { format!("B_{i}") };
            ne = ne
                .load_on(&format!("B_{}", i + 1), Load::force(&self.joints[i], pin.clone()))
                .and_then(|ne| ne.load_on(&parent, Load::force(&self.joints[i], -pin)))
                .expect("bodies exist");
            unknowns.push(rx.clone());
            unknowns.push(ry.clone());
        }
        unknowns.push(self.normal.clone());
        ne.load_on("A", Load::force(&self.joints[0], nf.y() * self.normal.expr()))
            .expect("the cart exists")
            .unknowns(&unknowns)
    }
}
