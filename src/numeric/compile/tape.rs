//! The flat straight-line program every compiled function runs: inputs, a pool of constants, then
//! instructions, each writing one new slot from slots before it (children before parents). The
//! interpreter here, the Rust emitter and the JIT all read this one lowering.

use super::scalar::Scalar;
use crate::Error;
use crate::symbolic::Func;
use std::collections::HashMap;

/// One instruction: its operands are slot indices; its result is the next slot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Instr {
    /// `a + b`.
    Add(u32, u32),
    /// `a - b`.
    Sub(u32, u32),
    /// `a * b`.
    Mul(u32, u32),
    /// `a / b`.
    Div(u32, u32),
    /// `-a`.
    Neg(u32),
    /// `sqrt(a)`.
    Sqrt(u32),
    /// `a^n` for an integer `n`.
    Powi(u32, i32),
    /// `a^b`.
    Powf(u32, u32),
    /// A one-argument function (never [`Func::Atan2`]).
    Call(Func, u32),
    /// `atan2(a, b)`.
    Atan2(u32, u32),
    /// `a * b + c` (two roundings, as written: a dispatch saved, not a fused multiply-add).
    MulAdd(u32, u32, u32),
    /// `c - a * b`.
    SubMul(u32, u32, u32),
    /// `a * b - c`.
    MulSub(u32, u32, u32),
}

impl Instr {
    /// The operand slots.
    pub fn operands(&self) -> [Option<u32>; 3] {
        match *self {
            Instr::Add(a, b) | Instr::Sub(a, b) | Instr::Mul(a, b) | Instr::Div(a, b) => [Some(a), Some(b), None],
            Instr::Powf(a, b) | Instr::Atan2(a, b) => [Some(a), Some(b), None],
            Instr::Neg(a) | Instr::Sqrt(a) | Instr::Powi(a, _) | Instr::Call(_, a) => [Some(a), None, None],
            Instr::MulAdd(a, b, c) | Instr::SubMul(a, b, c) | Instr::MulSub(a, b, c) => [Some(a), Some(b), Some(c)],
        }
    }

    fn map(self, f: impl Fn(u32) -> u32) -> Instr {
        match self {
            Instr::Add(a, b) => Instr::Add(f(a), f(b)),
            Instr::Sub(a, b) => Instr::Sub(f(a), f(b)),
            Instr::Mul(a, b) => Instr::Mul(f(a), f(b)),
            Instr::Div(a, b) => Instr::Div(f(a), f(b)),
            Instr::Neg(a) => Instr::Neg(f(a)),
            Instr::Sqrt(a) => Instr::Sqrt(f(a)),
            Instr::Powi(a, n) => Instr::Powi(f(a), n),
            Instr::Powf(a, b) => Instr::Powf(f(a), f(b)),
            Instr::Call(g, a) => Instr::Call(g, f(a)),
            Instr::Atan2(a, b) => Instr::Atan2(f(a), f(b)),
            Instr::MulAdd(a, b, c) => Instr::MulAdd(f(a), f(b), f(c)),
            Instr::SubMul(a, b, c) => Instr::SubMul(f(a), f(b), f(c)),
            Instr::MulSub(a, b, c) => Instr::MulSub(f(a), f(b), f(c)),
        }
    }
}

/// A compiled straight-line program: `n_inputs` input slots, then the constants, then one slot per
/// instruction. Outputs name slots.
///
/// ```
/// use symdyn::numeric::Tape;
/// use symdyn::symbolic::Symbol;
/// let (a, x) = (Symbol::constant("a"), Symbol::coordinate("x"));
/// let leaves = [a.expr(), x.expr()];
/// let tape = Tape::compile(&[a.expr() * x.expr().sin() + a.expr(), a.expr().powi(2)], &leaves)?;
/// let mut ws = tape.workspace::<f64>();
/// let mut out = [0.0; 2];
/// tape.eval(&mut ws, &[2.0, 0.0], &mut out)?;
/// assert_eq!(out, [2.0, 4.0]);
/// # Ok::<(), symdyn::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct Tape {
    pub(crate) n_inputs: usize,
    pub(crate) constants: Vec<f64>,
    pub(crate) code: Vec<Instr>,
    pub(crate) outputs: Vec<u32>,
    /// Maximal runs `(start, end)` of one kind of instruction: the interpreter dispatches once per run.
    pub(crate) runs: Vec<(u32, u32)>,
    /// This program's identity, given by [`Tape::validated`]: a workspace holds its tape's constants,
    /// so one made by another tape of the same size would evaluate with the wrong ones. A clone keeps
    /// the id (same program, same constants).
    pub(crate) id: u64,
}

/// The next tape identity (process-wide, never reused).
fn next_tape_id() -> u64 {
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);
    NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

fn runs_of(code: &[Instr]) -> Vec<(u32, u32)> {
    let mut runs = Vec::new();
    let mut start = 0;
    for i in 1..=code.len() {
        if i == code.len() || code[i].kind() != code[start].kind() {
            if i > start {
                runs.push((start as u32, i as u32));
            }
            start = i;
        }
    }
    runs
}

/// Reusable storage for evaluating one [`Tape`]: the tape is the model, this is its data.
#[derive(Clone, Debug)]
pub struct Workspace<S> {
    slots: Vec<S>,
    /// The id of the tape that made it.
    owner: u64,
}

impl<S> Workspace<S> {
    /// Whether `tape` made this workspace (so its constants are the ones in the slots).
    pub(crate) fn belongs_to(&self, tape: &Tape) -> bool {
        self.owner == tape.id && self.slots.len() == tape.n_slots()
    }

    /// Number of slots.
    pub(crate) fn len(&self) -> usize {
        self.slots.len()
    }

    /// The first `n` slots, where a tape's inputs go.
    /// Every slot's value (after a run: inputs, constants, then each instruction's result).
    pub(crate) fn slots(&self) -> &[S] {
        &self.slots
    }

    pub(crate) fn inputs_mut(&mut self, n: usize) -> &mut [S] {
        &mut self.slots[..n]
    }
}

impl Tape {
    /// Number of input slots.
    pub fn n_inputs(&self) -> usize {
        self.n_inputs
    }
    /// Number of outputs.
    pub fn n_outputs(&self) -> usize {
        self.outputs.len()
    }
    /// The pooled constants.
    pub fn constants(&self) -> &[f64] {
        &self.constants
    }
    /// The instructions.
    pub fn instructions(&self) -> &[Instr] {
        &self.code
    }
    /// The output slots.
    pub fn output_slots(&self) -> &[u32] {
        &self.outputs
    }
    /// The slot of the first instruction's result.
    pub fn first_result_slot(&self) -> usize {
        self.n_inputs + self.constants.len()
    }
    /// Arithmetic operations: each add, subtract, multiply, divide, negation and function call once
    /// (an integer power is one call).
    pub fn operation_count(&self) -> usize {
        self.code.len()
    }
    /// Number of slots a workspace of this tape has.
    pub(crate) fn n_slots(&self) -> usize {
        self.first_result_slot() + self.code.len()
    }

    /// Fresh storage for this tape, with the constants in place.
    pub fn workspace<S: Scalar>(&self) -> Workspace<S> {
        let mut slots = vec![S::from_f64(0.0); self.first_result_slot() + self.code.len()];
        for (i, c) in self.constants.iter().enumerate() {
            slots[self.n_inputs + i] = S::from_f64(*c);
        }
        Workspace { slots, owner: self.id }
    }

    /// Evaluates into `out`, with no allocation.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] when `inputs`, `out` or the workspace do not fit this tape.
    pub fn eval<S: Scalar>(&self, ws: &mut Workspace<S>, inputs: &[S], out: &mut [S]) -> Result<(), Error> {
        if inputs.len() != self.n_inputs {
            return Err(Error::LengthMismatch { what: "tape inputs", expected: self.n_inputs, got: inputs.len() });
        }
        if out.len() != self.outputs.len() {
            return Err(Error::LengthMismatch { what: "tape outputs", expected: self.outputs.len(), got: out.len() });
        }
        if !ws.belongs_to(self) {
            return Err(Error::ForeignWorkspace { what: "tape", maker: "workspace" });
        }
        self.run(ws, inputs);
        for (o, &s) in out.iter_mut().zip(&self.outputs) {
            *o = ws.slots[s as usize];
        }
        Ok(())
    }

    /// Runs the program; lengths are checked by the caller. One dispatch per run of instructions of one
    /// kind, then a tight loop (the per-instruction match inside it always takes the same arm).
    pub(crate) fn run<S: Scalar>(&self, ws: &mut Workspace<S>, inputs: &[S]) {
        ws.slots[..self.n_inputs].copy_from_slice(inputs);
        self.run_in_place(ws);
    }

    /// Runs the program on inputs already in the workspace's first slots.
    ///
    /// The loop reads operands without bounds checks: 1,100 instructions of the ten-link chain run in
    /// 1.65 us instead of 2.4 us with checks (`BENCHMARKS.md`). What makes it sound: every tape is
    /// checked at construction ([`Tape::validated`]) to read only slots below the one each instruction
    /// writes, and the workspace is checked here to have exactly the tape's slots.
    #[allow(unsafe_code)]
    pub(crate) fn run_in_place<S: Scalar>(&self, ws: &mut Workspace<S>) {
        let base = self.first_result_slot();
        let slots = &mut ws.slots[..];
        assert_eq!(slots.len(), base + self.code.len(), "a workspace of another tape (callers check this)");
        let code = &self.code[..];
        macro_rules! get {
            ($a:expr) => {
                // SAFETY: `validated` proved every operand below `base + i <= slots.len()`.
                unsafe { *slots.get_unchecked($a as usize) }
            };
        }
        macro_rules! run {
            ($start:expr, $end:expr, $pat:pat => $val:expr) => {
                for i in $start..$end {
                    let v = match code[i] {
                        $pat => $val,
                        other => one(other, &slots[..base + i]),
                    };
                    // SAFETY: `base + i < base + code.len() == slots.len()`, asserted above.
                    unsafe { *slots.get_unchecked_mut(base + i) = v };
                }
            };
        }
        for &(start, end) in &self.runs {
            let (start, end) = (start as usize, end as usize);
            match code[start] {
                Instr::Add(..) => run!(start, end, Instr::Add(a, b) => get!(a) + get!(b)),
                Instr::Sub(..) => run!(start, end, Instr::Sub(a, b) => get!(a) - get!(b)),
                Instr::Mul(..) => run!(start, end, Instr::Mul(a, b) => get!(a) * get!(b)),
                Instr::MulAdd(..) => run!(start, end, Instr::MulAdd(a, b, c) => get!(a) * get!(b) + get!(c)),
                Instr::SubMul(..) => run!(start, end, Instr::SubMul(a, b, c) => get!(c) - get!(a) * get!(b)),
                _ => {
                    for i in start..end {
                        slots[base + i] = one(code[i], &slots[..base + i]);
                    }
                }
            }
        }
    }

    /// Checks the invariant the interpreter relies on: instruction `i` reads only slots below
    /// `first_result_slot() + i`, and outputs name existing slots. Every constructor ends here.
    fn validated(mut self) -> Tape {
        self.id = next_tape_id();
        let base = self.first_result_slot();
        for (i, ins) in self.code.iter().enumerate() {
            for s in ins.operands().into_iter().flatten() {
                assert!((s as usize) < base + i, "tape instruction {i} reads slot {s} before it is written");
            }
        }
        let n = base + self.code.len();
        assert!(self.outputs.iter().all(|s| (*s as usize) < n), "tape output beyond its slots");
        let covered: usize = self.runs.iter().map(|(a, b)| (b - a) as usize).sum();
        assert_eq!(covered, self.code.len(), "runs cover the code");
        self
    }

    /// The value of every output slot after [`Tape::run`].
    pub(crate) fn output<S: Scalar>(&self, ws: &Workspace<S>, k: usize) -> S {
        ws.slots[self.outputs[k] as usize]
    }
}

/// One instruction's value.
#[inline]
fn one<S: Scalar>(ins: Instr, slots: &[S]) -> S {
    match ins {
        Instr::Add(a, b) => slots[a as usize] + slots[b as usize],
        Instr::Sub(a, b) => slots[a as usize] - slots[b as usize],
        Instr::Mul(a, b) => slots[a as usize] * slots[b as usize],
        Instr::Div(a, b) => slots[a as usize] / slots[b as usize],
        Instr::Neg(a) => -slots[a as usize],
        Instr::Sqrt(a) => slots[a as usize].sqrt(),
        Instr::Powi(a, n) => slots[a as usize].powi(n),
        Instr::Powf(a, b) => slots[a as usize].powf(slots[b as usize]),
        Instr::Call(f, a) => call(f, slots[a as usize]),
        Instr::Atan2(a, b) => slots[a as usize].atan2(slots[b as usize]),
        Instr::MulAdd(a, b, c) => slots[a as usize] * slots[b as usize] + slots[c as usize],
        Instr::SubMul(a, b, c) => slots[c as usize] - slots[a as usize] * slots[b as usize],
        Instr::MulSub(a, b, c) => slots[a as usize] * slots[b as usize] - slots[c as usize],
    }
}

#[inline]
pub(crate) fn call<S: Scalar>(f: Func, a: S) -> S {
    match f {
        Func::Sin => a.sin(),
        Func::Cos => a.cos(),
        Func::Tan => a.tan(),
        Func::Exp => a.exp(),
        Func::Ln => a.ln(),
        Func::Abs => a.abs(),
        Func::Sign => a.sign(),
        // Two-argument calls are `Instr::Atan2`; a one-argument atan2 is atan2(a, 1).
        Func::Atan2 => a.atan2(S::from_f64(1.0)),
    }
}

// ---------------------------------------------------------------------------------------------------------
// Building a tape: operands are tagged while the constant pool grows, and renumbered at the end.

/// An operand while building: an input, a pooled constant, or an instruction's result.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(crate) enum Val {
    Input(u32),
    Const(u32),
    Tmp(u32),
}

/// Builds a tape with every distinct instruction once and light constant folding (x + 0, x * 1, x * 0).
#[derive(Default)]
pub(crate) struct Builder {
    n_inputs: usize,
    constants: Vec<f64>,
    const_index: HashMap<u64, u32>,
    code: Vec<BInstr>,
    memo: HashMap<BInstr, Val>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum BInstr {
    Add(Val, Val),
    Sub(Val, Val),
    Mul(Val, Val),
    Div(Val, Val),
    Neg(Val),
    Sqrt(Val),
    Powi(Val, i32),
    Powf(Val, Val),
    Call(Func, Val),
    Atan2(Val, Val),
}

impl Builder {
    pub(crate) fn new(n_inputs: usize) -> Builder {
        Builder { n_inputs, ..Builder::default() }
    }

    pub(crate) fn input(&self, i: usize) -> Val {
        debug_assert!(i < self.n_inputs);
        Val::Input(i as u32)
    }

    pub(crate) fn constant(&mut self, c: f64) -> Val {
        let c = if c == 0.0 { 0.0 } else { c };
        let n = self.constants.len() as u32;
        let k = *self.const_index.entry(c.to_bits()).or_insert(n);
        if k == n {
            self.constants.push(c);
        }
        Val::Const(k)
    }

    pub(crate) fn const_value(&self, v: Val) -> Option<f64> {
        match v {
            Val::Const(k) => Some(self.constants[k as usize]),
            _ => None,
        }
    }

    fn push(&mut self, ins: BInstr) -> Val {
        if let Some(v) = self.memo.get(&ins) {
            return *v;
        }
        let v = Val::Tmp(self.code.len() as u32);
        self.code.push(ins);
        self.memo.insert(ins, v);
        v
    }

    fn fold2(&mut self, a: Val, b: Val, f: impl Fn(f64, f64) -> f64) -> Option<Val> {
        match (self.const_value(a), self.const_value(b)) {
            (Some(x), Some(y)) => Some(self.constant(f(x, y))),
            _ => None,
        }
    }

    pub(crate) fn add(&mut self, a: Val, b: Val) -> Val {
        if let Some(v) = self.fold2(a, b, |x, y| x + y) {
            return v;
        }
        if self.const_value(a) == Some(0.0) {
            return b;
        }
        if self.const_value(b) == Some(0.0) {
            return a;
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.push(BInstr::Add(a, b))
    }

    pub(crate) fn sub(&mut self, a: Val, b: Val) -> Val {
        if let Some(v) = self.fold2(a, b, |x, y| x - y) {
            return v;
        }
        if self.const_value(b) == Some(0.0) {
            return a;
        }
        if self.const_value(a) == Some(0.0) {
            return self.neg(b);
        }
        self.push(BInstr::Sub(a, b))
    }

    pub(crate) fn mul(&mut self, a: Val, b: Val) -> Val {
        if let Some(v) = self.fold2(a, b, |x, y| x * y) {
            return v;
        }
        for (c, o) in [(a, b), (b, a)] {
            match self.const_value(c) {
                Some(1.0) => return o,
                Some(0.0) => return self.constant(0.0),
                Some(-1.0) => return self.neg(o),
                _ => {}
            }
        }
        let (a, b) = if a <= b { (a, b) } else { (b, a) };
        self.push(BInstr::Mul(a, b))
    }

    pub(crate) fn div(&mut self, a: Val, b: Val) -> Val {
        if let Some(v) = self.fold2(a, b, |x, y| x / y) {
            return v;
        }
        if self.const_value(b) == Some(1.0) {
            return a;
        }
        self.push(BInstr::Div(a, b))
    }

    pub(crate) fn neg(&mut self, a: Val) -> Val {
        if let Some(x) = self.const_value(a) {
            return self.constant(-x);
        }
        if let Val::Tmp(i) = a
            && let BInstr::Neg(inner) = self.code[i as usize]
        {
            return inner;
        }
        self.push(BInstr::Neg(a))
    }

    pub(crate) fn sqrt(&mut self, a: Val) -> Val {
        if let Some(x) = self.const_value(a) {
            return self.constant(x.sqrt());
        }
        self.push(BInstr::Sqrt(a))
    }

    /// `a^n`, as multiplications for small `n` (each counted), a power call otherwise.
    pub(crate) fn powi(&mut self, a: Val, n: i32) -> Val {
        if let Some(x) = self.const_value(a) {
            return self.constant(x.powi(n));
        }
        match n {
            0 => self.constant(1.0),
            1 => a,
            2 => self.mul(a, a),
            3 => {
                let s = self.mul(a, a);
                self.mul(s, a)
            }
            4 => {
                let s = self.mul(a, a);
                self.mul(s, s)
            }
            -1 => {
                let one = self.constant(1.0);
                self.div(one, a)
            }
            n if (-4..0).contains(&n) => {
                let p = self.powi(a, -n);
                let one = self.constant(1.0);
                self.div(one, p)
            }
            n => self.push(BInstr::Powi(a, n)),
        }
    }

    /// `a^n` for any `i64` exponent. Beyond `i32` it is `(a^2)^(n/2) * a^(n mod 2)` by a power call:
    /// the squared base is never negative, so the sign comes from the odd factor alone and stays exact
    /// even where `n` itself has no exact `f64` (above 2^53), and no exponent is ever truncated.
    pub(crate) fn powi_wide(&mut self, a: Val, n: i64) -> Val {
        match i32::try_from(n) {
            Ok(m) if m != i32::MIN => self.powi(a, m),
            _ => {
                let (half, rem) = (n / 2, n % 2);
                let sq = self.mul(a, a);
                let e = self.constant(half as f64);
                let p = self.powf(sq, e);
                match rem {
                    0 => p,
                    1 => self.mul(p, a),
                    _ => self.div(p, a),
                }
            }
        }
    }

    pub(crate) fn powf(&mut self, a: Val, b: Val) -> Val {
        if let Some(v) = self.fold2(a, b, f64::powf) {
            return v;
        }
        self.push(BInstr::Powf(a, b))
    }

    pub(crate) fn call(&mut self, f: Func, a: Val) -> Val {
        if let Some(x) = self.const_value(a) {
            return self.constant(call(f, x));
        }
        self.push(BInstr::Call(f, a))
    }

    pub(crate) fn atan2(&mut self, a: Val, b: Val) -> Val {
        if let Some(v) = self.fold2(a, b, f64::atan2) {
            return v;
        }
        self.push(BInstr::Atan2(a, b))
    }

    /// The finished tape, keeping only the instructions the outputs need.
    pub(crate) fn finish(self, outputs: &[Val]) -> Tape {
        let ni = self.n_inputs as u32;
        let nc = self.constants.len() as u32;
        // Liveness: walk back from the outputs.
        let mut live = vec![false; self.code.len()];
        for o in outputs {
            if let Val::Tmp(i) = o {
                live[*i as usize] = true;
            }
        }
        for i in (0..self.code.len()).rev() {
            if !live[i] {
                continue;
            }
            for v in operands(&self.code[i]).into_iter().flatten() {
                if let Val::Tmp(j) = v {
                    live[j as usize] = true;
                }
            }
        }
        let mut new_index = vec![u32::MAX; self.code.len()];
        let mut n_live = 0u32;
        for i in 0..self.code.len() {
            if live[i] {
                new_index[i] = n_live;
                n_live += 1;
            }
        }
        let slot = |v: Val| -> u32 {
            match v {
                Val::Input(i) => i,
                Val::Const(k) => ni + k,
                Val::Tmp(t) => ni + nc + new_index[t as usize],
            }
        };
        let code = self
            .code
            .iter()
            .zip(&live)
            .filter(|(_, l)| **l)
            .map(|(ins, _)| match *ins {
                BInstr::Add(a, b) => Instr::Add(slot(a), slot(b)),
                BInstr::Sub(a, b) => Instr::Sub(slot(a), slot(b)),
                BInstr::Mul(a, b) => Instr::Mul(slot(a), slot(b)),
                BInstr::Div(a, b) => Instr::Div(slot(a), slot(b)),
                BInstr::Neg(a) => Instr::Neg(slot(a)),
                BInstr::Sqrt(a) => Instr::Sqrt(slot(a)),
                BInstr::Powi(a, n) => Instr::Powi(slot(a), n),
                BInstr::Powf(a, b) => Instr::Powf(slot(a), slot(b)),
                BInstr::Call(f, a) => Instr::Call(f, slot(a)),
                BInstr::Atan2(a, b) => Instr::Atan2(slot(a), slot(b)),
            })
            .collect::<Vec<Instr>>();
        Tape {
            n_inputs: self.n_inputs,
            constants: self.constants,
            runs: runs_of(&code),
            code,
            outputs: outputs.iter().map(|v| slot(*v)).collect(),
            id: 0,
        }
        .validated()
    }
}

fn operands(ins: &BInstr) -> [Option<Val>; 2] {
    match *ins {
        BInstr::Add(a, b)
        | BInstr::Sub(a, b)
        | BInstr::Mul(a, b)
        | BInstr::Div(a, b)
        | BInstr::Powf(a, b)
        | BInstr::Atan2(a, b) => [Some(a), Some(b)],
        BInstr::Neg(a) | BInstr::Sqrt(a) | BInstr::Powi(a, _) | BInstr::Call(_, a) => [Some(a), None],
    }
}

impl Tape {
    /// A builder replaying this tape, and the values of its outputs: more instructions can then be
    /// appended that read them (the fused tape's unrolled solve).
    pub(crate) fn to_builder(&self) -> (Builder, Vec<Val>) {
        let mut b = Builder::new(self.n_inputs);
        let mut map: Vec<Val> = (0..self.n_inputs as u32).map(Val::Input).collect();
        for c in &self.constants {
            let v = b.constant(*c);
            map.push(v);
        }
        for ins in &self.code {
            let m = |s: u32| map[s as usize];
            let v = match *ins {
                Instr::Add(a, c) => b.add(m(a), m(c)),
                Instr::Sub(a, c) => b.sub(m(a), m(c)),
                Instr::Mul(a, c) => b.mul(m(a), m(c)),
                Instr::Div(a, c) => b.div(m(a), m(c)),
                Instr::Neg(a) => b.neg(m(a)),
                Instr::Sqrt(a) => b.sqrt(m(a)),
                Instr::Powi(a, n) => b.powi(m(a), n),
                Instr::Powf(a, c) => b.powf(m(a), m(c)),
                Instr::Call(f, a) => b.call(f, m(a)),
                Instr::Atan2(a, c) => b.atan2(m(a), m(c)),
                Instr::MulAdd(x, y, z) => {
                    let p = b.mul(m(x), m(y));
                    b.add(p, m(z))
                }
                Instr::SubMul(x, y, z) => {
                    let p = b.mul(m(x), m(y));
                    b.sub(m(z), p)
                }
                Instr::MulSub(x, y, z) => {
                    let p = b.mul(m(x), m(y));
                    b.sub(p, m(z))
                }
            };
            map.push(v);
        }
        let outs = self.outputs.iter().map(|s| map[*s as usize]).collect();
        (b, outs)
    }
}

impl Instr {
    /// A small number per kind of instruction (the interpreter's dispatch key).
    fn kind(&self) -> u8 {
        match self {
            Instr::Add(..) => 0,
            Instr::Sub(..) => 1,
            Instr::Mul(..) => 2,
            Instr::Div(..) => 3,
            Instr::Neg(..) => 4,
            Instr::Sqrt(..) => 5,
            Instr::Powi(..) => 6,
            Instr::Powf(..) => 7,
            Instr::Call(f, _) => 8 + *f as u8,
            Instr::Atan2(..) => 20,
            Instr::MulAdd(..) => 21,
            Instr::SubMul(..) => 22,
            Instr::MulSub(..) => 23,
        }
    }
}

impl Tape {
    /// The same program with its instructions reordered by depth, and within one depth by kind: every
    /// operand is still computed before its use, and long runs of one kind of instruction let the
    /// interpreter's dispatch branch predict (the measured difference is in `BENCHMARKS.md`).
    pub fn level_scheduled(&self) -> Tape {
        let base = self.first_result_slot();
        let n = self.code.len();
        let mut level = vec![0u32; n];
        for (i, ins) in self.code.iter().enumerate() {
            let mut l = 0;
            for s in ins.operands().into_iter().flatten() {
                if (s as usize) >= base {
                    l = l.max(level[s as usize - base] + 1);
                }
            }
            level[i] = l;
        }
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&i| (level[i], self.code[i].kind(), i));
        let mut new_pos = vec![0u32; n];
        for (p, &i) in order.iter().enumerate() {
            new_pos[i] = p as u32;
        }
        let remap = |s: u32| if (s as usize) < base { s } else { base as u32 + new_pos[s as usize - base] };
        let code: Vec<Instr> = order.iter().map(|&i| self.code[i].map(remap)).collect();
        Tape {
            n_inputs: self.n_inputs,
            constants: self.constants.clone(),
            runs: runs_of(&code),
            code,
            outputs: self.outputs.iter().map(|&s| remap(s)).collect(),
            id: 0,
        }
        .validated()
    }
}

impl Tape {
    /// The program the interpreter runs: a product used once, by a sum or difference, merged into it
    /// ([`Instr::MulAdd`], [`Instr::SubMul`], [`Instr::MulSub`]: same roundings, one dispatch fewer),
    /// then [`Tape::level_scheduled`]. Results are bit-for-bit those of `self`.
    pub fn for_interpreter(&self) -> Tape {
        let base = self.first_result_slot();
        let n = self.code.len();
        let mut uses = vec![0u32; n];
        for ins in &self.code {
            for s in ins.operands().into_iter().flatten() {
                if s as usize >= base {
                    uses[s as usize - base] += 1;
                }
            }
        }
        for s in &self.outputs {
            if *s as usize >= base {
                uses[*s as usize - base] += 2;
            }
        }
        let single_mul = |s: u32| -> Option<(u32, u32)> {
            let k = (s as usize).checked_sub(base)?;
            match self.code[k] {
                Instr::Mul(a, b) if uses[k] == 1 => Some((a, b)),
                _ => None,
            }
        };
        let mut dead = vec![false; n];
        let mut code = self.code.clone();
        for (i, ins) in self.code.iter().enumerate() {
            let fused = match *ins {
                Instr::Add(x, y) => match (single_mul(y), single_mul(x)) {
                    (Some((a, b)), _) => Some((Instr::MulAdd(a, b, x), y)),
                    (None, Some((a, b))) => Some((Instr::MulAdd(a, b, y), x)),
                    _ => None,
                },
                Instr::Sub(x, y) => match (single_mul(y), single_mul(x)) {
                    (Some((a, b)), _) => Some((Instr::SubMul(a, b, x), y)),
                    (None, Some((a, b))) => Some((Instr::MulSub(a, b, y), x)),
                    _ => None,
                },
                _ => None,
            };
            if let Some((f, m)) = fused {
                code[i] = f;
                dead[m as usize - base] = true;
            }
        }
        let mut new_pos = vec![u32::MAX; n];
        let mut kept = Vec::with_capacity(n);
        for i in 0..n {
            if !dead[i] {
                new_pos[i] = (base + kept.len()) as u32;
                kept.push(i);
            }
        }
        let remap = |s: u32| if (s as usize) < base { s } else { new_pos[s as usize - base] };
        let code: Vec<Instr> = kept.iter().map(|&i| code[i].map(remap)).collect();
        let fused = Tape {
            n_inputs: self.n_inputs,
            constants: self.constants.clone(),
            runs: runs_of(&code),
            code,
            outputs: self.outputs.iter().map(|&s| remap(s)).collect(),
            id: 0,
        };
        fused.level_scheduled()
    }
}
