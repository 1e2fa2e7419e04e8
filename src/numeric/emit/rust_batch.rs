//! Batched Rust from a state derivative: the fused tape once for [`BATCH_LANES`] states side by side,
//! every value an `[f64; L]` whose element-wise loops the compiler turns into vector instructions, and
//! a wrapper taking any number of states one after the other.

use super::rust::{Syntax, body, check_identifier};
use crate::Error;
use crate::numeric::compile::tape::Instr;
use crate::numeric::eval::rhs::StateDerivative;
use crate::symbolic::Func;
use std::fmt::Write;

/// States side by side in one pass of emitted batched code: four doubles are one AVX2 register, two
/// SSE2 registers. (Eight, one AVX-512 register, measured slower: the compiler then spills most values
/// and scalarizes part of the code; BENCHMARKS.md.)
pub const BATCH_LANES: usize = 4;

/// The right-hand side of one instruction on lanes, by the helpers [`HELPERS`] defines.
pub(crate) fn lanes_rhs(ins: &Instr, n: &dyn Fn(u32) -> String) -> String {
    match *ins {
        Instr::Add(a, c) => format!("add({}, {})", n(a), n(c)),
        Instr::Sub(a, c) => format!("sub({}, {})", n(a), n(c)),
        Instr::Mul(a, c) => format!("mul({}, {})", n(a), n(c)),
        Instr::Div(a, c) => format!("div({}, {})", n(a), n(c)),
        Instr::Neg(a) => format!("neg({})", n(a)),
        Instr::Sqrt(a) => format!("map({}, f64::sqrt)", n(a)),
        Instr::Powi(a, p) => format!("powi({}, {p})", n(a)),
        Instr::Powf(a, c) => format!("zip({}, {}, f64::powf)", n(a), n(c)),
        Instr::Atan2(a, c) => format!("zip({}, {}, f64::atan2)", n(a), n(c)),
        Instr::Call(Func::Sign, a) => format!("map({}, sign)", n(a)),
        Instr::Call(Func::Atan2, a) => format!("map({}, |y| y.atan2(1.0))", n(a)),
        Instr::Call(f, a) => format!("map({}, f64::{})", n(a), f.name()),
        Instr::MulAdd(a, c, d) => format!("add(mul({}, {}), {})", n(a), n(c), n(d)),
        Instr::SubMul(a, c, d) => format!("sub({}, mul({}, {}))", n(d), n(a), n(c)),
        Instr::MulSub(a, c, d) => format!("sub(mul({}, {}), {})", n(a), n(c), n(d)),
    }
}

/// The lane helpers, defined inside the emitted function (so that two emitted files never collide).
const HELPERS: &str = "\
    #[inline(always)]
    fn add(a: [f64; L], b: [f64; L]) -> [f64; L] {
        let mut o = a;
        for j in 0..L {
            o[j] = a[j] + b[j];
        }
        o
    }
    #[inline(always)]
    fn sub(a: [f64; L], b: [f64; L]) -> [f64; L] {
        let mut o = a;
        for j in 0..L {
            o[j] = a[j] - b[j];
        }
        o
    }
    #[inline(always)]
    fn mul(a: [f64; L], b: [f64; L]) -> [f64; L] {
        let mut o = a;
        for j in 0..L {
            o[j] = a[j] * b[j];
        }
        o
    }
    #[inline(always)]
    fn div(a: [f64; L], b: [f64; L]) -> [f64; L] {
        let mut o = a;
        for j in 0..L {
            o[j] = a[j] / b[j];
        }
        o
    }
    #[inline(always)]
    fn neg(a: [f64; L]) -> [f64; L] {
        let mut o = a;
        for j in 0..L {
            o[j] = -a[j];
        }
        o
    }
    #[inline(always)]
    fn powi(a: [f64; L], n: i32) -> [f64; L] {
        let mut o = a;
        for j in 0..L {
            o[j] = a[j].powi(n);
        }
        o
    }
    #[inline(always)]
    fn map(a: [f64; L], f: fn(f64) -> f64) -> [f64; L] {
        let mut o = a;
        for j in 0..L {
            o[j] = f(a[j]);
        }
        o
    }
    #[inline(always)]
    fn zip(a: [f64; L], b: [f64; L], f: fn(f64, f64) -> f64) -> [f64; L] {
        let mut o = a;
        for j in 0..L {
            o[j] = f(a[j], b[j]);
        }
        o
    }
    fn sign(x: f64) -> f64 {
        if x > 0.0 { 1.0 } else if x < 0.0 { -1.0 } else if x == 0.0 { 0.0 } else { f64::NAN }
    }
";

impl StateDerivative {
    /// Rust source of the state derivative for many states at once: the same program as
    /// [`StateDerivative::emit_rust`], run for [`BATCH_LANES`] states side by side (each value an
    /// `[f64; L]`; with `-C target-cpu=native` or a `target-feature` the compiler uses the widest
    /// vectors there are). Two functions:
    ///
    /// - `pub fn <name>_lanes(t: &[f64; L], x: &[[f64; L]; NX], r: &[[f64; L]; NR], p: &[f64; NP],
    ///   dx: &mut [[f64; L]; NX], cond: &mut [f64; L])`: structure of arrays (`x[i][j]` is state
    ///   variable `i` of lane `j`), one condition estimate per lane as the scalar function returns;
    /// - `pub fn <name>(t: &[f64], x: &[f64], r: &[f64], p: &[f64; NP], dx: &mut [f64], cond: &mut
    ///   [f64])`: `m = t.len()` states one after the other (`x` holds `m * NX` values, `r` `m * NR`),
    ///   in groups of `L`; it panics when the lengths do not fit `m`.
    ///
    /// ```
    /// use symdyn::dynamics::kane;
    /// use symdyn::numeric::StateDerivative;
    /// let cp = symdyn::models::cart_pole();
    /// let src = StateDerivative::new(&kane(&cp.model)?)?.emit_rust_batch("cart_pole_many")?;
    /// assert!(src.contains("pub fn cart_pole_many(t: &[f64], x: &[f64], r: &[f64], p: &[f64; 5], dx: &mut [f64], cond: &mut [f64])"));
    /// assert!(src.contains("pub const CART_POLE_MANY_LANES: usize = 4;"));
    /// # Ok::<(), symdyn::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidName`] when `name` is not a Rust identifier.
    pub fn emit_rust_batch(&self, name: &str) -> Result<String, Error> {
        check_identifier(name)?;
        let tape = self.fused_tape();
        let l = self.layout();
        let (nx, nr, np) = (l.n_states(), l.n_inputs(), l.n_parameters());
        let (nm, na) = self.n_pivots();
        let lanes = BATCH_LANES;
        let upper = name.to_uppercase();
        let list = |v: Vec<String>| v.iter().map(|s| format!("{s:?}")).collect::<Vec<_>>().join(", ");
        let mut s = String::new();
        let _ = writeln!(s, "// Batched state derivative generated by symdyn {}.", env!("CARGO_PKG_VERSION"));
        let _ = writeln!(
            s,
            "// {} operations per state (the solve inside), {lanes} states side by side.",
            tape.operation_count()
        );
        let _ = writeln!(s, "/// States evaluated side by side by `{name}_lanes`.");
        let _ = writeln!(s, "pub const {upper}_LANES: usize = {lanes};");
        let _ = writeln!(s, "/// The state of `{name}`, in order.");
        let _ = writeln!(s, "pub const {upper}_STATES: [&str; {nx}] = [{}];", list(l.state_names()));
        let _ = writeln!(s, "/// The inputs of `{name}`, in order.");
        let _ = writeln!(s, "pub const {upper}_INPUTS: [&str; {nr}] = [{}];", list(l.input_names()));
        let _ = writeln!(s, "/// The parameters `p` of `{name}`, in order.");
        let _ = writeln!(s, "pub const {upper}_PARAMETERS: [&str; {np}] = [{}];", list(l.parameter_names()));
        let _ = writeln!(
            s,
            "/// `x'` of {lanes} states side by side (`x[i][j]`: state variable `i` of lane `j`); `cond[j]` is lane"
        );
        let _ =
            writeln!(s, "/// `j`'s condition estimate of the mass matrix, infinity where its `dx` is not to be used.");
        let _ = writeln!(s, "#[allow(clippy::all, dead_code, unused_variables, unused_parens, non_snake_case)]");
        let _ = writeln!(
            s,
            "pub fn {name}_lanes(t: &[f64; {lanes}], x: &[[f64; {lanes}]; {nx}], r: &[[f64; {lanes}]; {nr}], p: &[f64; {np}], dx: &mut [[f64; {lanes}]; {nx}], cond: &mut [f64; {lanes}]) {{"
        );
        let _ = writeln!(s, "    const L: usize = {lanes};");
        s.push_str(HELPERS);
        let input_name = |i: usize| {
            if i < nx {
                format!("x[{i}]")
            } else if i < nx + nr {
                format!("r[{}]", i - nx)
            } else if i < nx + nr + np {
                format!("[p[{}]; L]", i - nx - nr)
            } else {
                "(*t)".to_string()
            }
        };
        let outs = body(&tape, &mut s, &input_name, Syntax::RustLanes(lanes));
        for k in 0..nx {
            let _ = writeln!(s, "    dx[{k}] = {};", outs[k]);
        }
        let _ = writeln!(s, "    let d: [[f64; L]; {nm}] = [{}];", outs[nx..nx + nm].join(", "));
        let _ = writeln!(s, "    let da: [[f64; L]; {na}] = [{}];", outs[nx + nm..nx + nm + na].join(", "));
        s.push_str("    for j in 0..L {\n");
        s.push_str("        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);\n");
        s.push_str(
            "        for v in &da {\n            if !(v[j] >= lo) {\n                lo = v[j];\n            }\n            if !(v[j] <= hi) {\n                hi = v[j];\n            }\n        }\n",
        );
        s.push_str("        let eliminated = da.is_empty() || (lo > 0.0 && hi.is_finite() && hi <= 1e12 * lo);\n");
        s.push_str("        let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);\n");
        s.push_str(
            "        for v in &d {\n            if !(v[j] >= lo) {\n                lo = v[j];\n            }\n            if !(v[j] <= hi) {\n                hi = v[j];\n            }\n        }\n",
        );
        s.push_str(
            "        cond[j] = if eliminated && lo > 0.0 && hi.is_finite() { hi / lo } else { f64::INFINITY };\n",
        );
        s.push_str("    }\n}\n\n");
        let _ = writeln!(
            s,
            "/// `x'` of `m = t.len()` states one after the other (`x`: `m * {nx}` values, `r`: `m * {nr}`,"
        );
        let _ = writeln!(
            s,
            "/// `dx`: `m * {nx}`, `cond`: `m`), {lanes} at a time through `{name}_lanes`. Panics when the lengths do"
        );
        let _ = writeln!(s, "/// not fit `m`.");
        let _ = writeln!(s, "#[allow(clippy::all)]");
        let _ = writeln!(
            s,
            "pub fn {name}(t: &[f64], x: &[f64], r: &[f64], p: &[f64; {np}], dx: &mut [f64], cond: &mut [f64]) {{"
        );
        let _ = writeln!(s, "    const L: usize = {lanes};");
        let _ = writeln!(s, "    let m = t.len();");
        let _ = writeln!(
            s,
            "    assert!(x.len() == m * {nx} && r.len() == m * {nr} && dx.len() == m * {nx} && cond.len() == m, \"{name}: lengths do not fit {{m}} states\");"
        );
        s.push_str("    let mut start = 0;\n    while start < m {\n");
        s.push_str("        let n = (m - start).min(L);\n");
        s.push_str("        let lane = |j: usize| start + j.min(n - 1);\n");
        s.push_str("        let tl: [f64; L] = core::array::from_fn(|j| t[lane(j)]);\n");
        let _ = writeln!(
            s,
            "        let xl: [[f64; L]; {nx}] = core::array::from_fn(|i| core::array::from_fn(|j| x[lane(j) * {nx} + i]));"
        );
        let _ = writeln!(
            s,
            "        let rl: [[f64; L]; {nr}] = core::array::from_fn(|i| core::array::from_fn(|j| r[lane(j) * {nr} + i]));"
        );
        let _ = writeln!(s, "        let mut dl = [[0.0f64; L]; {nx}];");
        s.push_str("        let mut cl = [0.0f64; L];\n");
        let _ = writeln!(s, "        {name}_lanes(&tl, &xl, &rl, p, &mut dl, &mut cl);");
        s.push_str("        for j in 0..n {\n");
        let _ = writeln!(
            s,
            "            for i in 0..{nx} {{\n                dx[(start + j) * {nx} + i] = dl[i][j];\n            }}"
        );
        s.push_str("            cond[start + j] = cl[j];\n        }\n        start += n;\n    }\n}\n");
        Ok(s)
    }
}
