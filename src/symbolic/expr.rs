//! `Expr`: an immutable, hash-consed expression handle.
//!
//! Every node is interned in a process-wide table of weak references, so two structurally equal expressions
//! are one allocation: equality is pointer equality, and any pass over an expression (derivative, substitution,
//! evaluation) can memoize on node identity, so its cost grows with the number of distinct nodes rather than
//! with the printed size. The table is only a cache: nothing a user can observe depends on it but speed.
//!
//! Canonicalizing constructors live in `construct.rs`; this file owns the representation and the interning.

use super::number::Number;
use super::symbol::Symbol;
use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, LazyLock, Mutex, Weak};

/// The elementary functions an expression can apply.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Func {
    /// Sine.
    Sin,
    /// Cosine.
    Cos,
    /// Tangent.
    Tan,
    /// Natural exponential.
    Exp,
    /// Natural logarithm.
    Ln,
    /// Absolute value.
    Abs,
    /// Sign (-1, 0 or 1).
    Sign,
    /// Two-argument arctangent `atan2(y, x)`.
    Atan2,
}

impl Func {
    /// The name used in printing.
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Exp => "exp",
            Func::Ln => "ln",
            Func::Abs => "abs",
            Func::Sign => "sign",
            Func::Atan2 => "atan2",
        }
    }
}

/// The structure of one expression node, as seen through [`Expr::node`].
///
/// The canonical forms are:
/// - `Add(c, terms)`: `c + sum(k_i * t_i)`, each `t_i` free of numeric coefficients and not itself a sum,
///   terms sorted and distinct, every `k_i` non-zero, and at least two parts in all;
/// - `Mul(c, factors)`: `c * prod(b_i ^ e_i)`, bases sorted and distinct, no base a number raised to an
///   integer, every `e_i` non-zero.
#[derive(Debug)]
pub enum Node {
    /// A number.
    Num(Number),
    /// A symbol, or its time derivative of the given order (`x` is order 0, `x''` order 2).
    Sym(Symbol, u32),
    /// A sum: constant and `(term, coefficient)` pairs.
    Add(Number, Box<[(Expr, Number)]>),
    /// A product: coefficient and `(base, exponent)` pairs.
    Mul(Number, Box<[(Expr, Number)]>),
    /// A function application.
    Fun(Func, Box<[Expr]>),
    /// The result of an undefined operation (an exact division by zero, the log of zero); it absorbs every
    /// operation it takes part in, and evaluating it is an error that gives the reason.
    Undefined(&'static str),
}

pub(crate) struct Inner {
    pub(crate) node: Node,
    pub(crate) id: u64,
    /// A hash of the structure built from names and numbers only (never ids): deterministic from run to
    /// run, it lets the canonical order compare deep nodes without recursing all the way down.
    pub(crate) shash: u64,
    pub(crate) bloom: u64,
    pub(crate) time_dep: bool,
}

/// A symbolic scalar expression: cheap to clone (one reference count), immutable, `Send + Sync`.
///
/// ```
/// use symdyn::symbolic::{Expr, Symbol};
/// let x = Symbol::constant("x").expr();
/// let y = Symbol::constant("y").expr();
/// assert_eq!(&x + &y, &y + &x);              // one shared, canonical node
/// assert_eq!((&x + &x).to_string(), "2*x");
/// assert_eq!(&x - &x, Expr::zero());
/// assert_eq!((&x * &x).to_string(), "x^2");
/// assert_eq!(&x / &x, Expr::one());
/// ```
#[derive(Clone)]
pub struct Expr(pub(crate) Arc<Inner>);

impl Expr {
    /// The node this expression is.
    pub fn node(&self) -> &Node {
        &self.0.node
    }

    /// A process-unique id of this node (stable while the node is alive); useful as a memo key.
    pub fn id(&self) -> u64 {
        self.0.id
    }

    /// True when the expression may contain the leaf `sym` at derivative order `order` (a fast filter:
    /// false means certainly not).
    pub(crate) fn may_contain(&self, sym: &Symbol, order: u32) -> bool {
        self.0.bloom & leaf_bloom(sym, order) != 0
    }

    /// True when the expression may depend on time (contains time or a function of time).
    pub fn is_time_dependent(&self) -> bool {
        self.0.time_dep
    }

    /// The number of direct children.
    pub(crate) fn child_count(&self) -> usize {
        match &self.0.node {
            Node::Add(_, ts) | Node::Mul(_, ts) => ts.len(),
            Node::Fun(_, args) => args.len(),
            _ => 0,
        }
    }

    /// The `i`-th child.
    pub(crate) fn child(&self, i: usize) -> &Expr {
        match &self.0.node {
            Node::Add(_, ts) | Node::Mul(_, ts) => &ts[i].0,
            Node::Fun(_, args) => &args[i],
            _ => unreachable!("leaf has no children"),
        }
    }

    /// The number if this is a number node.
    pub fn as_number(&self) -> Option<&Number> {
        match &self.0.node {
            Node::Num(n) => Some(n),
            _ => None,
        }
    }

    /// The symbol and derivative order if this is a symbol leaf.
    pub fn as_symbol(&self) -> Option<(&Symbol, u32)> {
        match &self.0.node {
            Node::Sym(s, k) => Some((s, *k)),
            _ => None,
        }
    }

    /// True for the exact zero.
    pub fn is_zero(&self) -> bool {
        matches!(&self.0.node, Node::Num(n) if n.is_zero() && n.is_exact())
    }

    /// True for the exact one.
    pub fn is_one(&self) -> bool {
        matches!(&self.0.node, Node::Num(n) if n.is_one())
    }

    /// True when this is a number (exact or float).
    pub fn is_number(&self) -> bool {
        matches!(&self.0.node, Node::Num(_))
    }

    /// True when the expression is, or contains, an undefined node.
    pub fn is_undefined(&self) -> bool {
        matches!(&self.0.node, Node::Undefined(_))
    }
}

impl PartialEq for Expr {
    fn eq(&self, other: &Expr) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}
impl Eq for Expr {}
impl std::hash::Hash for Expr {
    fn hash<H: Hasher>(&self, h: &mut H) {
        h.write_u64(self.0.id)
    }
}

impl std::fmt::Debug for Expr {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Expr({self})")
    }
}

// Deep expressions (a chain of 10^5 nested nodes) must not overflow the stack when the last handle goes:
// children that would die with their parent are unlinked onto a heap stack and dropped one at a time.
impl Drop for Inner {
    fn drop(&mut self) {
        let mut stack: Vec<Expr> = Vec::new();
        take_children(&mut self.node, &mut stack);
        while let Some(e) = stack.pop() {
            if let Ok(mut inner) = Arc::try_unwrap(e.0) {
                take_children(&mut inner.node, &mut stack);
            }
        }
        // A dead node's table entry still holds its allocation (a `Weak` keeps it): once many have died,
        // sweep them out so that dropping a large expression gives its memory back.
        if DEAD.fetch_add(1, Ordering::Relaxed) + 1 >= SWEEP_AFTER_DEATHS {
            DEAD.store(0, Ordering::Relaxed);
            sweep_dead();
        }
    }
}

static DEAD: AtomicU64 = AtomicU64::new(0);
const SWEEP_AFTER_DEATHS: u64 = 1 << 16;

/// Drops the table entries of dead nodes and shrinks the maps; shards busy elsewhere (or locked by
/// this thread, when a node dies inside `intern`) are left for the next sweep.
fn sweep_dead() {
    for shard in TABLE.iter() {
        if let Ok(mut s) = shard.try_lock() {
            s.map.retain(|_, w| w.strong_count() > 0);
            s.collisions.retain(|w| w.strong_count() > 0);
            s.map.shrink_to_fit();
            s.collisions.shrink_to_fit();
            s.sweep_at = (2 * s.map.len()).max(4096);
        }
    }
}

fn take_children(node: &mut Node, stack: &mut Vec<Expr>) {
    match node {
        Node::Add(_, ts) | Node::Mul(_, ts) => {
            for (e, _) in std::mem::take(ts).into_vec() {
                stack.push(e);
            }
        }
        Node::Fun(_, args) => stack.extend(std::mem::take(args).into_vec()),
        _ => {}
    }
}

// ---------------------------------------------------------------------------------------------------------
// Hashing helpers.

#[inline]
pub(crate) fn mix(h: u64, x: u64) -> u64 {
    (h.rotate_left(5) ^ x).wrapping_mul(0x517c_c1b7_2722_0a95)
}

fn number_hash(n: &Number) -> u64 {
    match n {
        Number::Small(a, b) => mix(mix(1, *a as u64), *b as u64),
        Number::Float(x) => mix(2, x.to_bits()),
        Number::Big(b) => {
            use std::hash::Hash;
            let mut h = std::collections::hash_map::DefaultHasher::new();
            b.hash(&mut h);
            mix(3, h.finish())
        }
    }
}

fn leaf_bloom(sym: &Symbol, order: u32) -> u64 {
    1u64 << (mix(sym.id(), order as u64 + 0x9e37) >> 58)
}

fn shallow_hash(node: &Node) -> u64 {
    match node {
        Node::Num(n) => number_hash(n),
        Node::Sym(s, k) => mix(mix(10, s.id()), *k as u64),
        Node::Add(c, ts) | Node::Mul(c, ts) => {
            let tag = if matches!(node, Node::Add(..)) { 20 } else { 30 };
            let mut h = mix(tag, number_hash(c));
            for (e, k) in ts.iter() {
                h = mix(mix(h, e.0.id), number_hash(k));
            }
            h
        }
        Node::Fun(f, args) => {
            let mut h = mix(40, *f as u64);
            for a in args.iter() {
                h = mix(h, a.0.id);
            }
            h
        }
        Node::Undefined(r) => mix(50, r.len() as u64),
    }
}

fn shallow_eq(a: &Node, b: &Node) -> bool {
    match (a, b) {
        (Node::Num(x), Node::Num(y)) => x == y,
        (Node::Sym(s, k), Node::Sym(t, l)) => s == t && k == l,
        (Node::Add(c, ts), Node::Add(d, us)) | (Node::Mul(c, ts), Node::Mul(d, us)) => {
            c == d && ts.len() == us.len() && ts.iter().zip(us.iter()).all(|((e, k), (f, l))| e == f && k == l)
        }
        (Node::Fun(f, xs), Node::Fun(g, ys)) => {
            f == g && xs.len() == ys.len() && xs.iter().zip(ys.iter()).all(|(x, y)| x == y)
        }
        (Node::Undefined(r), Node::Undefined(s)) => r == s,
        _ => false,
    }
}

/// A hasher for keys that are already well-mixed `u64`s (or node ids, which it spreads).
#[derive(Default, Clone, Copy)]
pub(crate) struct IdHasher(u64);
impl Hasher for IdHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 = mix(self.0, *b as u64);
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = x.wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
}

/// A map keyed by node id (or any u64).
pub(crate) type IdMap<V> = HashMap<u64, V, BuildHasherDefault<IdHasher>>;

// ---------------------------------------------------------------------------------------------------------
// The interning table.

const SHARDS: usize = 64;

struct Shard {
    /// One node per hash (the common case: no allocation beyond the map's own).
    map: HashMap<u64, Weak<Inner>, BuildHasherDefault<IdHasher>>,
    /// Live nodes whose hash collides with a different live node in `map` (64-bit collisions: rare).
    collisions: Vec<Weak<Inner>>,
    sweep_at: usize,
}

static TABLE: LazyLock<Vec<Mutex<Shard>>> = LazyLock::new(|| {
    (0..SHARDS).map(|_| Mutex::new(Shard { map: HashMap::default(), collisions: Vec::new(), sweep_at: 4096 })).collect()
});

static NEXT_NODE_ID: AtomicU64 = AtomicU64::new(1);

/// Returns the one shared node structurally equal to `node`, creating it if needed.
pub(crate) fn intern(node: Node) -> Expr {
    let hash = shallow_hash(&node);
    let shard = &TABLE[(hash >> 58) as usize % SHARDS];
    let mut s = shard.lock().unwrap_or_else(|e| e.into_inner());
    let mut collided = false;
    if let Some(a) = s.map.get(&hash).and_then(Weak::upgrade) {
        if shallow_eq(&a.node, &node) {
            return Expr(a);
        }
        collided = true;
    }
    // A node that once collided lives in `collisions` even after the map's entry for its hash died.
    if !s.collisions.is_empty() {
        for w in &s.collisions {
            if let Some(a) = w.upgrade()
                && shallow_eq(&a.node, &node)
            {
                return Expr(a);
            }
        }
    }
    let (bloom, time_dep) = summarize(&node);
    let shash = structural_hash(&node);
    let inner = Arc::new(Inner { node, id: NEXT_NODE_ID.fetch_add(1, Ordering::Relaxed), shash, bloom, time_dep });
    if collided {
        s.collisions.push(Arc::downgrade(&inner));
    } else {
        s.map.insert(hash, Arc::downgrade(&inner));
    }
    if s.map.len() > s.sweep_at {
        s.map.retain(|_, w| w.strong_count() > 0);
        s.collisions.retain(|w| w.strong_count() > 0);
        s.sweep_at = (2 * s.map.len()).max(4096);
    }
    Expr(inner)
}

fn structural_hash(node: &Node) -> u64 {
    match node {
        Node::Num(n) => number_hash(n),
        Node::Sym(s, k) => {
            let mut h = mix(mix(11, s.kind() as u64), *k as u64);
            for b in s.name().bytes() {
                h = mix(h, b as u64);
            }
            h
        }
        Node::Add(c, ts) | Node::Mul(c, ts) => {
            let tag = if matches!(node, Node::Add(..)) { 21 } else { 31 };
            ts.iter().fold(mix(tag, number_hash(c)), |h, (e, k)| mix(mix(h, e.0.shash), number_hash(k)))
        }
        Node::Fun(f, args) => args.iter().fold(mix(41, *f as u64), |h, a| mix(h, a.0.shash)),
        Node::Undefined(r) => r.bytes().fold(51, |h, b| mix(h, b as u64)),
    }
}

fn summarize(node: &Node) -> (u64, bool) {
    match node {
        Node::Num(_) | Node::Undefined(_) => (0, false),
        Node::Sym(s, k) => (leaf_bloom(s, *k), s.kind() != super::SymbolKind::Constant),
        Node::Add(_, ts) | Node::Mul(_, ts) => {
            ts.iter().fold((0, false), |(b, t), (e, _)| (b | e.0.bloom, t || e.0.time_dep))
        }
        Node::Fun(_, args) => args.iter().fold((0, false), |(b, t), e| (b | e.0.bloom, t || e.0.time_dep)),
    }
}

/// The number of entries in the interning table, dead ones included (for tests of memory use).
#[doc(hidden)]
pub fn interned_slots() -> usize {
    TABLE
        .iter()
        .map(|s| {
            let s = s.lock().unwrap_or_else(|e| e.into_inner());
            s.map.len() + s.collisions.len()
        })
        .sum()
}

/// The number of live entries in the interning table (for diagnostics and tests).
#[doc(hidden)]
pub fn interned_count() -> usize {
    TABLE
        .iter()
        .map(|s| {
            let s = s.lock().unwrap_or_else(|e| e.into_inner());
            s.map.values().chain(&s.collisions).filter(|w| w.strong_count() > 0).count()
        })
        .sum()
}
