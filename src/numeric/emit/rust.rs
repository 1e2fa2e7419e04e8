//! Rust source from a tape: straight-line code with every shared value once, its layout in comments,
//! for a user to write from `build.rs` into `OUT_DIR` and `include!`, or to paste into another crate.
//! The emitted code depends on no crate (the elementary functions are `f64` methods of `std`).

use crate::Error;
use crate::numeric::compile::tape::{Instr, Tape};
use crate::numeric::eval::rhs::StateDerivative;
use crate::symbolic::Func;
use std::fmt::Write;

/// Rust's keywords, strict and reserved (2024 edition): none can name a function.
const KEYWORDS: [&str; 52] = [
    "as", "break", "const", "continue", "crate", "else", "enum", "extern", "false", "fn", "for", "if", "impl", "in",
    "let", "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "self", "Self", "static", "struct", "super",
    "trait", "true", "type", "unsafe", "use", "where", "while", "async", "await", "dyn", "abstract", "become", "box",
    "do", "final", "macro", "override", "priv", "typeof", "unsized", "virtual", "yield", "try", "gen",
];

/// `name` as a Rust function name: ASCII letters, digits and `_`, not starting with a digit, not a
/// keyword, not `_` alone.
pub(crate) fn check_identifier(name: &str) -> Result<(), Error> {
    let why = if name.is_empty() {
        "it is empty"
    } else if name.starts_with(|c: char| c.is_ascii_digit()) {
        "it starts with a digit"
    } else if !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
        "only ASCII letters, digits and `_` may appear"
    } else if name == "_" || KEYWORDS.contains(&name) {
        "it is a Rust keyword"
    } else {
        return Ok(());
    };
    Err(Error::InvalidName { name: name.escape_debug().to_string(), why })
}

/// A name for a `///` comment: on one line whatever it holds (a newline would end the comment and
/// let the rest of the name be compiled as code).
pub(crate) fn comment_text(name: &str) -> String {
    name.escape_debug().to_string()
}

/// Names for [`emit_rust`]: the function and, for its comments, the inputs and outputs.
#[derive(Clone, Debug, Default)]
pub struct EmitOptions {
    /// The function's name.
    pub name: String,
    /// One name per input (for the layout comment); empty for none.
    pub input_names: Vec<String>,
    /// One name per output; empty for none.
    pub output_names: Vec<String>,
}

/// The language emitted: the statements differ, the program is the same.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(crate) enum Syntax {
    Rust,
    C,
    /// Rust on `[f64; L]` values, one state per lane, by the lane helpers of `emit_batch.rs`.
    RustLanes(usize),
}

fn literal_c(c: f64) -> String {
    if c.is_nan() {
        "NAN".into()
    } else if c == f64::INFINITY {
        "INFINITY".into()
    } else if c == f64::NEG_INFINITY {
        "(-INFINITY)".into()
    } else {
        // `{:?}` prints a double that reads back exactly (`0.1`, `1e-7`, `1.0`), a valid C literal.
        let s = format!("{c:?}");
        if s.starts_with('-') { format!("({s})") } else { s }
    }
}

fn literal(c: f64) -> String {
    if c.is_nan() {
        "f64::NAN".into()
    } else if c == f64::INFINITY {
        "f64::INFINITY".into()
    } else if c == f64::NEG_INFINITY {
        "f64::NEG_INFINITY".into()
    } else {
        // Typed, so that a method call on it parses and infers (`1.0f64.atan2(x)`, never `1.0.atan2`).
        let s = format!("{c:?}f64");
        if s.starts_with('-') { format!("({s})") } else { s }
    }
}

/// Instructions per block of emitted code.
const BLOCK: usize = 256;

/// Writes the body and returns the Rust expression of every output.
///
/// Values are `let` bindings inside blocks of [`BLOCK`] instructions; a value that a later block or an
/// output needs is also stored in one array `s`. (Not one flat list of `let`s: every `let` opens a
/// lexical scope, and rustc's debug info overflows its stack on the 10^4 nested scopes of a large
/// system. Not one array for everything: LLVM then takes minutes to promote it back to registers.)
pub(crate) fn body(tape: &Tape, out: &mut String, input_name: &dyn Fn(usize) -> String, syntax: Syntax) -> Vec<String> {
    let ni = tape.n_inputs();
    let nc = tape.constants().len();
    let code = tape.instructions();
    let block_of = |k: usize| k / BLOCK;
    // Which results outlive their block, and their index in `s`.
    let mut stored = vec![usize::MAX; code.len()];
    let mut n_stored = 0;
    let mut keep = |k: usize, stored: &mut Vec<usize>| {
        if stored[k] == usize::MAX {
            stored[k] = n_stored;
            n_stored += 1;
        }
    };
    for (k, ins) in code.iter().enumerate() {
        for a in ins.operands().into_iter().flatten() {
            let a = a as usize;
            if a >= ni + nc && block_of(a - ni - nc) != block_of(k) {
                keep(a - ni - nc, &mut stored);
            }
        }
    }
    for o in tape.output_slots() {
        let o = *o as usize;
        if o >= ni + nc {
            keep(o - ni - nc, &mut stored);
        }
    }
    let name = |slot: u32, here: usize| -> String {
        let slot = slot as usize;
        if slot < ni {
            input_name(slot)
        } else if slot < ni + nc {
            match syntax {
                Syntax::Rust => literal(tape.constants()[slot - ni]),
                Syntax::C => literal_c(tape.constants()[slot - ni]),
                Syntax::RustLanes(l) => format!("[{}; {l}]", literal(tape.constants()[slot - ni])),
            }
        } else {
            let k = slot - ni - nc;
            if block_of(k) == here { format!("v{k}") } else { format!("s[{}]", stored[k]) }
        }
    };
    match syntax {
        Syntax::Rust => {
            let _ = writeln!(out, "    let mut s = [0.0f64; {}];", n_stored.max(1));
        }
        Syntax::C => {
            let _ = writeln!(out, "    double s[{}];\n    (void)s;", n_stored.max(1));
        }
        Syntax::RustLanes(l) => {
            let _ = writeln!(out, "    let mut s = [[0.0f64; {l}]; {}];", n_stored.max(1));
        }
    }
    for (b, chunk) in code.chunks(BLOCK).enumerate() {
        out.push_str("    {\n");
        for (i, ins) in chunk.iter().enumerate() {
            let k = b * BLOCK + i;
            let n = |x: u32| name(x, b);
            if syntax == Syntax::C {
                let _ = writeln!(out, "        const double v{k} = {};", c_rhs(ins, &n));
                if stored[k] != usize::MAX {
                    let _ = writeln!(out, "        s[{}] = v{k};", stored[k]);
                }
                continue;
            }
            if let Syntax::RustLanes(l) = syntax {
                let _ = writeln!(out, "        let v{k}: [f64; {l}] = {};", super::rust_batch::lanes_rhs(ins, &n));
                if stored[k] != usize::MAX {
                    let _ = writeln!(out, "        s[{}] = v{k};", stored[k]);
                }
                continue;
            }
            let rhs = match *ins {
                Instr::Add(a, c) => format!("{} + {}", n(a), n(c)),
                Instr::Sub(a, c) => format!("{} - {}", n(a), n(c)),
                Instr::Mul(a, c) => format!("{} * {}", n(a), n(c)),
                Instr::Div(a, c) => format!("{} / {}", n(a), n(c)),
                Instr::Neg(a) => format!("-{}", n(a)),
                Instr::Sqrt(a) => format!("{}.sqrt()", n(a)),
                Instr::Powi(a, p) => format!("{}.powi({p})", n(a)),
                Instr::Powf(a, c) => format!("{}.powf({})", n(a), n(c)),
                Instr::Atan2(a, c) => format!("{}.atan2({})", n(a), n(c)),
                Instr::Call(Func::Sign, a) => {
                    let x = n(a);
                    format!(
                        "if {x} > 0.0 {{ 1.0 }} else if {x} < 0.0 {{ -1.0 }} else if {x} == 0.0 {{ 0.0 }} else {{ f64::NAN }}"
                    )
                }
                Instr::Call(Func::Atan2, a) => format!("{}.atan2(1.0)", n(a)),
                Instr::Call(f, a) => format!("{}.{}()", n(a), f.name()),
                Instr::MulAdd(a, c, d) => format!("{} * {} + {}", n(a), n(c), n(d)),
                Instr::SubMul(a, c, d) => format!("{} - {} * {}", n(d), n(a), n(c)),
                Instr::MulSub(a, c, d) => format!("{} * {} - {}", n(a), n(c), n(d)),
            };
            let _ = writeln!(out, "        let v{k}: f64 = {rhs};");
            if stored[k] != usize::MAX {
                let _ = writeln!(out, "        s[{}] = v{k};", stored[k]);
            }
        }
        out.push_str("    }\n");
    }
    tape.output_slots().iter().map(|o| name(*o, usize::MAX)).collect()
}

/// Where compiled input `i` of a state derivative (`[x; r; p; t]`) is read in emitted code: `x[i]`,
/// `r[i]`, `p[i]` or `t`.
pub(crate) fn state_input(i: usize, nx: usize, nr: usize, np: usize) -> String {
    if i < nx {
        format!("x[{i}]")
    } else if i < nx + nr {
        format!("r[{}]", i - nx)
    } else if i < nx + nr + np {
        format!("p[{}]", i - nx - nr)
    } else {
        "t".to_string()
    }
}

/// The right-hand side of one instruction in C99 with `<math.h>` (`sd_powi` and `sd_sign` are the
/// source's own helpers).
fn c_rhs(ins: &Instr, n: &dyn Fn(u32) -> String) -> String {
    match *ins {
        Instr::Add(a, c) => format!("{} + {}", n(a), n(c)),
        Instr::Sub(a, c) => format!("{} - {}", n(a), n(c)),
        Instr::Mul(a, c) => format!("{} * {}", n(a), n(c)),
        Instr::Div(a, c) => format!("{} / {}", n(a), n(c)),
        Instr::Neg(a) => format!("-{}", n(a)),
        Instr::Sqrt(a) => format!("sqrt({})", n(a)),
        Instr::Powi(a, p) => format!("sd_powi({}, {p})", n(a)),
        Instr::Powf(a, c) => format!("pow({}, {})", n(a), n(c)),
        Instr::Atan2(a, c) => format!("atan2({}, {})", n(a), n(c)),
        Instr::Call(Func::Sign, a) => format!("sd_sign({})", n(a)),
        Instr::Call(Func::Atan2, a) => format!("atan2({}, 1.0)", n(a)),
        Instr::Call(Func::Ln, a) => format!("log({})", n(a)),
        Instr::Call(Func::Abs, a) => format!("fabs({})", n(a)),
        Instr::Call(f, a) => format!("{}({})", f.name(), n(a)),
        Instr::MulAdd(a, c, d) => format!("{} * {} + {}", n(a), n(c), n(d)),
        Instr::SubMul(a, c, d) => format!("{} - {} * {}", n(d), n(a), n(c)),
        Instr::MulSub(a, c, d) => format!("{} * {} - {}", n(a), n(c), n(d)),
    }
}

/// Rust source of a function `fn name(input: &[f64; N_IN], out: &mut [f64; N_OUT])` computing `tape`.
///
/// ```
/// use symdyn::numeric::{EmitOptions, Tape, emit_rust};
/// use symdyn::symbolic::Symbol;
/// let x = Symbol::coordinate("x");
/// let tape = Tape::compile(&[x.expr().sin() * 2], &[x.expr()])?;
/// let src = emit_rust(&tape, &EmitOptions { name: "f".into(), ..Default::default() })?;
/// assert!(src.contains("pub fn f(input: &[f64; 1], out: &mut [f64; 1])"));
/// assert!(src.contains(".sin()"));
/// assert!(emit_rust(&tape, &EmitOptions { name: "my-f".into(), ..Default::default() }).is_err());
/// # Ok::<(), symdyn::Error>(())
/// ```
///
/// # Errors
/// [`Error::InvalidName`] when the function's name is not a Rust identifier.
pub fn emit_rust(tape: &Tape, opts: &EmitOptions) -> Result<String, Error> {
    check_identifier(&opts.name)?;
    let mut s = String::new();
    let _ =
        writeln!(s, "/// Generated by symdyn {}: {} operations.", env!("CARGO_PKG_VERSION"), tape.operation_count());
    let _ = writeln!(s, "///");
    let _ = writeln!(s, "/// Inputs:");
    for i in 0..tape.n_inputs() {
        let _ = writeln!(s, "/// - `input[{i}]`: {}", opts.input_names.get(i).map_or("-".into(), |n| comment_text(n)));
    }
    let _ = writeln!(s, "///");
    let _ = writeln!(s, "/// Outputs:");
    for i in 0..tape.n_outputs() {
        let _ = writeln!(s, "/// - `out[{i}]`: {}", opts.output_names.get(i).map_or("-".into(), |n| comment_text(n)));
    }
    let _ = writeln!(s, "#[allow(clippy::all, unused_variables, unused_parens, non_snake_case)]");
    let _ = writeln!(
        s,
        "pub fn {}(input: &[f64; {}], out: &mut [f64; {}]) {{",
        opts.name,
        tape.n_inputs(),
        tape.n_outputs()
    );
    let outs = body(tape, &mut s, &|i| format!("input[{i}]"), Syntax::Rust);
    for (k, o) in outs.iter().enumerate() {
        let _ = writeln!(s, "    out[{k}] = {o};");
    }
    s.push_str("}\n");
    Ok(s)
}

impl StateDerivative {
    /// Rust source of a module-level function
    /// `pub fn <name>(t: f64, x: &[f64; NX], r: &[f64; NR], p: &[f64; NP], dx: &mut [f64; NX]) -> f64`
    /// computing the state derivative by the [`StateDerivative::fused_tape`], with the layout as
    /// constants and comments. It returns the pivot-ratio condition estimate of `M`, or infinity when a
    /// pivot is not positive (then `dx` is not to be used). A constrained system's code eliminates the
    /// dependent speeds inside (Householder QR of their constraint block, as the interpreter does): it
    /// returns infinity too where that block is singular.
    ///
    /// ```
    /// use symdyn::dynamics::kane;
    /// use symdyn::numeric::StateDerivative;
    /// let cp = symdyn::models::cart_pole();
    /// let src = StateDerivative::new(&kane(&cp.model)?)?.emit_rust("cart_pole_rhs")?;
    /// assert!(src.contains("pub fn cart_pole_rhs(t: f64, x: &[f64; 4], r: &[f64; 1], p: &[f64; 5], dx: &mut [f64; 4]) -> f64"));
    /// assert!(src.contains(r#"pub const CART_POLE_RHS_PARAMETERS: [&str; 5] = ["m_A", "m_B", "L", "I_zz", "g"];"#));
    /// # Ok::<(), symdyn::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidName`] when `name` is not a Rust identifier.
    pub fn emit_rust(&self, name: &str) -> Result<String, Error> {
        check_identifier(name)?;
        let tape = self.fused_tape();
        let l = self.layout();
        let (nx, nr, np) = (l.n_states(), l.n_inputs(), l.n_parameters());
        let (n, na) = self.n_pivots();
        let upper = name.to_uppercase();
        let list = |v: Vec<String>| v.iter().map(|s| format!("{s:?}")).collect::<Vec<_>>().join(", ");
        let mut s = String::new();
        let _ = writeln!(s, "// State derivative generated by symdyn {}.", env!("CARGO_PKG_VERSION"));
        if na > 0 {
            let _ = writeln!(
                s,
                "// {} operations, including the dependent speeds' elimination and the unrolled L D L^T solve of",
                tape.operation_count()
            );
            let _ = writeln!(s, "// Kane's equations in the independent speeds, N^T M N u_i' = N^T (f - M u0').");
        } else {
            let _ = writeln!(
                s,
                "// {} operations, including the unrolled L D L^T solve of M u' = f.",
                tape.operation_count()
            );
        }
        let _ = writeln!(s, "/// The state `x` of `{name}`, in order.");
        let _ = writeln!(s, "pub const {upper}_STATES: [&str; {nx}] = [{}];", list(l.state_names()));
        let _ = writeln!(s, "/// The inputs `r` of `{name}`, in order.");
        let _ = writeln!(s, "pub const {upper}_INPUTS: [&str; {nr}] = [{}];", list(l.input_names()));
        let _ = writeln!(s, "/// The parameters `p` of `{name}`, in order.");
        let _ = writeln!(s, "pub const {upper}_PARAMETERS: [&str; {np}] = [{}];", list(l.parameter_names()));
        let _ = writeln!(
            s,
            "/// `dx = x'` at time `t`, state `x`, inputs `r` and parameters `p` (layout in the constants above)."
        );
        let _ = writeln!(
            s,
            "/// Returns the condition estimate of the mass matrix from its pivots; infinity when one is not"
        );
        let _ = writeln!(s, "/// positive (singular or indefinite), and then `dx` is not to be used.");
        if na > 0 {
            let _ = writeln!(
                s,
                "/// The dependent speeds are eliminated inside (Householder QR of their constraint block): infinity"
            );
            let _ = writeln!(s, "/// too where that block is singular (the ratio of its |R_kk| passes 1e12).");
        }
        let _ = writeln!(s, "#[allow(clippy::all, unused_variables, unused_parens, non_snake_case)]");
        let _ = writeln!(
            s,
            "pub fn {name}(t: f64, x: &[f64; {nx}], r: &[f64; {nr}], p: &[f64; {np}], dx: &mut [f64; {nx}]) -> f64 {{"
        );
        // Inputs are read where they are: copying them into one array first costs a store-to-load
        // forwarding stall when the compiler vectorizes the copy.
        let input_name = |i: usize| state_input(i, nx, nr, np);
        let outs = body(&tape, &mut s, &input_name, Syntax::Rust);
        for k in 0..nx {
            let _ = writeln!(s, "    dx[{k}] = {};", outs[k]);
        }
        if na > 0 {
            let _ = writeln!(s, "    let da: [f64; {na}] = [{}];", outs[nx + n..nx + n + na].join(", "));
            s.push_str("    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);\n");
            s.push_str("    for v in da {\n        // NaN compares as neither: it becomes lo, and the estimate infinite.\n        if !(v >= lo) {\n            lo = v;\n        }\n        if !(v <= hi) {\n            hi = v;\n        }\n    }\n");
            s.push_str(
                "    if !(lo > 0.0 && hi.is_finite() && hi <= 1e12 * lo) {\n        return f64::INFINITY;\n    }\n",
            );
        }
        let pivots: Vec<String> = outs[nx..nx + n].to_vec();
        let _ = writeln!(s, "    let d: [f64; {n}] = [{}];", pivots.join(", "));
        s.push_str("    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);\n");
        s.push_str("    for v in d {\n        // NaN compares as neither: it becomes lo, and the estimate infinite.\n        if !(v >= lo) {\n            lo = v;\n        }\n        if !(v <= hi) {\n            hi = v;\n        }\n    }\n");
        s.push_str("    if lo > 0.0 && hi.is_finite() { hi / lo } else { f64::INFINITY }\n}\n");
        Ok(s)
    }
}
