//! A double pendulum of two point masses on massless rods, hanging from a fixed pivot: `q1` is the first
//! rod's angle from `-n_y` (positive about `n_z`), `q2` the second's relative to the first.

use crate::dynamics::{Body, Load, Model, ModelBuilder, NewtonEuler};
use crate::kinematics::{Frame, Point};
use crate::symbolic::Symbol;

/// The double pendulum.
#[derive(Clone, Debug)]
pub struct DoublePendulum {
    /// Absolute angle of rod 1.
    pub q1: Symbol,
    /// Angle of rod 2 relative to rod 1.
    pub q2: Symbol,
    /// Masses.
    pub m1: Symbol,
    /// See `m1`.
    pub m2: Symbol,
    /// Rod lengths.
    pub l1: Symbol,
    /// See `l1`.
    pub l2: Symbol,
    /// Gravity.
    pub g: Symbol,
    /// Frames `N, A (rod 1), B (rod 2)`.
    pub frames: [Frame; 3],
    /// Pivot `O`, masses `P1`, `P2`.
    pub points: [Point; 3],
    /// Rod tensions (the free-body unknowns), along each rod towards its inner end.
    pub tensions: [Symbol; 2],
    /// The model.
    pub model: Model,
}

/// Builds the double pendulum.
pub fn double_pendulum() -> DoublePendulum {
    let (q1, q2) = (Symbol::coordinate("q1"), Symbol::coordinate("q2"));
    let (m1, m2) = (Symbol::constant("m1"), Symbol::constant("m2"));
    let (l1, l2) = (Symbol::constant("l1"), Symbol::constant("l2"));
    let g = Symbol::constant("g");
    let n = Frame::newtonian("N");
    let a = n.orient_axis("A", &n.z(), &q1.expr()).expect("axis in N");
    let b = a.orient_axis("B", &a.z(), &q2.expr()).expect("axis in A");
    let o = Point::fixed_in("O", &n);
    let p1 = o.locate("P1", a.y() * -l1.expr());
    let p2 = p1.locate("P2", b.y() * -l2.expr());
    let model = ModelBuilder::new(&n)
        .origin(&o)
        .coordinates(&[q1.clone(), q2.clone()])
        .body(Body::particle("P1", &p1, m1.expr()))
        .body(Body::particle("P2", &p2, m2.expr()))
        .gravity(n.y() * -g.expr())
        .constants(&[m1.clone(), m2.clone(), l1.clone(), l2.clone(), g.clone()])
        .build()
        .expect("the double pendulum is a well-formed model");
    DoublePendulum {
        q1,
        q2,
        m1,
        m2,
        l1,
        l2,
        g,
        frames: [n, a, b],
        points: [o, p1, p2],
        tensions: [Symbol::dynamic("T1"), Symbol::dynamic("T2")],
        model,
    }
}

impl DoublePendulum {
    /// The free-body analysis: rod tensions `T1` (on `P1` towards `O`) and `T2` (on `P2` towards `P1`,
    /// and its reaction on `P1`).
    pub fn newton_euler(&self) -> NewtonEuler<'_> {
        let [_, a, b] = &self.frames;
        let [_, p1, p2] = &self.points;
        let t1 = a.y() * self.tensions[0].expr();
        let t2 = b.y() * self.tensions[1].expr();
        NewtonEuler::new(&self.model)
            .load_on("P1", Load::force(p1, t1))
            .and_then(|ne| ne.load_on("P2", Load::force(p2, t2.clone())))
            .and_then(|ne| ne.load_on("P1", Load::force(p1, -t2)))
            .expect("both particles exist")
            .unknowns(&self.tensions)
    }
}
