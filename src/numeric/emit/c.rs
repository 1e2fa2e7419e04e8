//! C99 from a state derivative: one header and one source, for a controller or any C toolchain. The
//! code needs nothing beyond `<math.h>`, allocates nothing, and carries its layout in the header, as
//! comments and as a `#define` for every index.

use super::rust::{Syntax, body, check_identifier, state_input};
use crate::Error;
use crate::numeric::eval::rhs::StateDerivative;
use std::fmt::Write;

/// A header and a source file, and the names to give them (`<name>.h`, `<name>.c`: the source includes
/// the header by that name).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EmittedC {
    /// `<name>.h`: the layout and the prototypes.
    pub header: String,
    /// `<name>.c`: the definitions.
    pub source: String,
}

/// The macro suffix of each name: a name that is already a C identifier keeps its own (so that
/// `a_b` is `P_a_b` whatever else the layout holds); the others are spelled with `_` for each
/// character that cannot appear (`'` as `_d`) and numbered `_2`, `_3`, ... past every name taken.
fn macro_parts(names: &[String]) -> Vec<String> {
    let is_ident = |n: &str| {
        !n.is_empty()
            && !n.starts_with(|c: char| c.is_ascii_digit())
            && n.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
    };
    let mut used: Vec<String> = names.iter().filter(|n| is_ident(n)).cloned().collect();
    names
        .iter()
        .map(|name| {
            if is_ident(name) {
                return name.clone();
            }
            let mut s = String::new();
            for c in name.chars() {
                match c {
                    '\'' => s.push_str("_d"),
                    c if c.is_ascii_alphanumeric() || c == '_' => s.push(c),
                    _ => s.push('_'),
                }
            }
            if s.is_empty() {
                s.push('_');
            }
            let mut unique = s.clone();
            let mut k = 2;
            while used.contains(&unique) {
                unique = format!("{s}_{k}");
                k += 1;
            }
            used.push(unique.clone());
            unique
        })
        .collect()
}

/// A C comment's text, in printable ASCII: no `*/` can close it early and no `/*` open a nested one
/// (`-Wcomment`), no line break can end it, and every other character (a bidirectional control such
/// as U+202E, which `-Wbidi-chars` refuses) is written as its `\u{..}` escape.
pub(crate) fn comment(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        if c == ' ' || c.is_ascii_graphic() {
            out.push(c);
        } else {
            out.extend(c.escape_unicode());
        }
    }
    while out.contains("*/") || out.contains("/*") {
        out = out.replace("*/", "* /").replace("/*", "/ *");
    }
    out
}

/// C99's keywords, `<math.h>`'s names (functions with their `f` and `l` forms, macros and types),
/// `main` and the helpers the source defines: a function of one of these names would not compile,
/// or would compile into something else.
const C_RESERVED: &[&str] = &[
    "auto",
    "break",
    "case",
    "char",
    "const",
    "continue",
    "default",
    "do",
    "double",
    "else",
    "enum",
    "extern",
    "float",
    "for",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "register",
    "restrict",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "struct",
    "switch",
    "typedef",
    "union",
    "unsigned",
    "void",
    "volatile",
    "while",
    "main",
    "sd_powi",
    "sd_sign",
    "NAN",
    "INFINITY",
    "HUGE_VAL",
    "HUGE_VALF",
    "HUGE_VALL",
    "FP_NAN",
    "FP_INFINITE",
    "FP_ZERO",
    "FP_SUBNORMAL",
    "FP_NORMAL",
    "FP_FAST_FMA",
    "FP_ILOGB0",
    "FP_ILOGBNAN",
    "MATH_ERRNO",
    "MATH_ERREXCEPT",
    "math_errhandling",
    "float_t",
    "double_t",
    "fpclassify",
    "isfinite",
    "isinf",
    "isnan",
    "isnormal",
    "signbit",
    "isgreater",
    "isgreaterequal",
    "isless",
    "islessequal",
    "islessgreater",
    "isunordered",
    "bool",
    "true",
    "false",
    "asm",
    "fortran",
    "errno",
    "signgam",
];

/// `<math.h>`'s functions, each also with the suffixes `f` and `l`.
const C_MATH: &[&str] = &[
    "acos",
    "asin",
    "atan",
    "atan2",
    "cos",
    "sin",
    "tan",
    "acosh",
    "asinh",
    "atanh",
    "cosh",
    "sinh",
    "tanh",
    "exp",
    "exp2",
    "expm1",
    "frexp",
    "ilogb",
    "ldexp",
    "log",
    "log10",
    "log1p",
    "log2",
    "logb",
    "modf",
    "scalbn",
    "scalbln",
    "cbrt",
    "fabs",
    "hypot",
    "pow",
    "sqrt",
    "erf",
    "erfc",
    "lgamma",
    "tgamma",
    "ceil",
    "floor",
    "nearbyint",
    "rint",
    "lrint",
    "llrint",
    "round",
    "lround",
    "llround",
    "trunc",
    "fmod",
    "remainder",
    "remquo",
    "copysign",
    "nan",
    "nextafter",
    "nexttoward",
    "fdim",
    "fmax",
    "fmin",
    "fma",
    "j0",
    "j1",
    "jn",
    "y0",
    "y1",
    "yn",
    "gamma",
    "finite",
    "drem",
    "significand",
    "scalb",
    "exp10",
    "pow10",
    "sincos",
];

/// `name` as the C functions' name: an identifier (as for Rust) that is none of C's reserved names
/// and does not start with `_` (reserved to the implementation: `_math`'s include guard `_MATH_H`
/// is glibc's own).
pub(crate) fn check_c_name(name: &str) -> Result<(), Error> {
    check_identifier(name)?;
    let why = if name.starts_with('_') {
        "C reserves names that start with `_` (its include guard would be the C library's)"
    } else if C_RESERVED.contains(&name) {
        "it is a C keyword or a name <math.h> or the emitted source defines"
    } else if C_MATH.iter().any(|m| name == *m || name.strip_suffix(['f', 'l']) == Some(m)) {
        "it is a function of <math.h>"
    } else {
        return Ok(());
    };
    Err(Error::InvalidName { name: name.escape_debug().to_string(), why })
}

pub(crate) const HELPERS: &str = "\
static inline double sd_powi(double x, int n) {
    double r = 1.0, b = x;
    unsigned int k = n < 0 ? 0u - (unsigned int)n : (unsigned int)n;
    while (k) {
        if (k & 1u) r *= b;
        b *= b;
        k >>= 1;
    }
    return n < 0 ? 1.0 / r : r;
}

static inline double sd_sign(double x) {
    return x > 0.0 ? 1.0 : x < 0.0 ? -1.0 : x == 0.0 ? 0.0 : NAN;
}
";

/// `lo` and `hi`, the least and greatest of the C array `name` of `n` values (NaN compares as neither).
fn min_max_loop(c: &mut String, name: &str, n: usize) {
    let _ = writeln!(c, "        double lo = INFINITY, hi = 0.0;");
    let _ = writeln!(c, "        int i;");
    let _ = writeln!(c, "        for (i = 0; i < {n}; ++i) {{");
    let _ = writeln!(c, "            if (!({name}[i] >= lo)) lo = {name}[i];");
    let _ = writeln!(c, "            if (!({name}[i] <= hi)) hi = {name}[i];");
    let _ = writeln!(c, "        }}");
}

/// The end of a function returning the condition estimate from the pivots `d` (names in the code):
/// `max d / min d`, or `INFINITY` when one is not positive or not a number, or when the constraints'
/// pivots `da` (the `|R_kk|` of their QR) are not all positive or their ratio passes `1e12`.
fn condition(c: &mut String, d: &[String], da: &[String]) {
    if !da.is_empty() {
        let _ = writeln!(c, "    {{");
        let _ = writeln!(c, "        const double da[{}] = {{{}}};", da.len(), da.join(", "));
        min_max_loop(c, "da", da.len());
        let _ = writeln!(c, "        if (!(lo > 0.0 && isfinite(hi) && hi <= 1e12 * lo)) return INFINITY;");
        let _ = writeln!(c, "    }}");
    }
    let list = if d.is_empty() { "0.0".to_string() } else { d.join(", ") };
    let _ = writeln!(c, "    {{");
    let _ = writeln!(c, "        const double d[{}] = {{{list}}};", d.len().max(1));
    min_max_loop(c, "d", d.len());
    let _ = writeln!(c, "        return (lo > 0.0 && isfinite(hi)) ? hi / lo : INFINITY;");
    let _ = writeln!(c, "    }}");
    c.push_str("}\n");
}

impl StateDerivative {
    /// C99 source of the state derivative and of the mass matrix and forcing, as a header and a source
    /// file named `<name>.h` and `<name>.c`:
    ///
    /// - `double <name>(double t, const double *x, const double *r, const double *p, double *dx)`: the
    ///   state derivative by the [`StateDerivative::fused_tape`] (the `L D L^T` solve of `M u' = f`
    ///   unrolled), returning the pivot-ratio condition estimate of `M`, or `INFINITY` when a pivot is
    ///   not positive or not a number (then `dx` is not to be used);
    /// - `void <name>_mass_forcing(double t, const double *x, const double *r, const double *p, double *m,
    ///   double *f)`: `M` row-major and `f`;
    /// - `double <name>_linearize(double t, const double *x, const double *r, const double *p, double *dx,
    ///   double *a, double *b)`: `x'` and the exact linearization `A = dx'/dx`, `B = dx'/dr` at that
    ///   point (row-major), by forward-mode derivatives of the state derivative's code.
    ///
    /// The header defines `<NAME>_NX`, `_NQ`, `_NU`, `_NR`, `_NP` and the index of every state, input
    /// and parameter (`<NAME>_X_<state>`, `<NAME>_R_<input>`, `<NAME>_P_<parameter>`, a `'` written
    /// `_d`), with the names as written in comments.
    ///
    /// ```
    /// use symdyn::dynamics::kane;
    /// use symdyn::numeric::StateDerivative;
    /// let cp = symdyn::models::cart_pole();
    /// let c = StateDerivative::new(&kane(&cp.model)?)?.emit_c("cart_pole")?;
    /// assert!(c.header.contains("#define CART_POLE_NX 4"));
    /// assert!(c.header.contains("#define CART_POLE_P_m_A 0"));
    /// assert!(c.header.contains("#define CART_POLE_X_theta_d 3"));
    /// assert!(c.source.contains("#include \"cart_pole.h\""));
    /// # Ok::<(), symdyn::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidName`] when `name` is not an identifier (ASCII letters, digits and `_`, not a
    /// Rust keyword: the same rule as [`StateDerivative::emit_rust`]), or is one C reserves: a keyword
    /// (`double`), a name of `<math.h>` (`sin`, `sqrt`, `NAN`, `isfinite`), `main`, the source's own
    /// helpers (`sd_powi`), or one starting with `_`.
    pub fn emit_c(&self, name: &str) -> Result<EmittedC, Error> {
        check_c_name(name)?;
        let l = self.layout();
        let (nx, nr, np, nu) = (l.n_states(), l.n_inputs(), l.n_parameters(), self.dof());
        let (nm, na) = self.n_pivots();
        let nq = nx - nu;
        let upper = name.to_uppercase();
        let version = env!("CARGO_PKG_VERSION");
        let fused = self.fused_tape();
        let plain = self.tape();
        let wrt: Vec<usize> = (0..nx + nr).collect();
        let lin = crate::numeric::compile::tangent::with_tangents(&fused, &wrt, nx);

        let mut h = String::new();
        let _ = writeln!(h, "/* {name}.h: generated by symdyn {version}. C99; needs <math.h> only; allocates nothing.");
        let _ = writeln!(
            h,
            " * The state derivative x' = [q'; u'] with M u' = f solved inside ({} operations),",
            fused.operation_count()
        );
        let _ = writeln!(h, " * and M and f themselves ({} operations). */", plain.operation_count());
        let _ = writeln!(h, "#ifndef {upper}_H");
        let _ = writeln!(h, "#define {upper}_H\n");
        let _ = writeln!(h, "#define {upper}_NX {nx} /* states x = [q; u] */");
        let _ = writeln!(h, "#define {upper}_NQ {nq} /* coordinates q, the first states */");
        let _ = writeln!(h, "#define {upper}_NU {nu} /* speeds u, the last states; M is NU x NU */");
        let _ = writeln!(h, "#define {upper}_NR {nr} /* inputs r */");
        let _ = writeln!(h, "#define {upper}_NP {np} /* parameters p */\n");
        let groups = [("X", "x", l.state_names()), ("R", "r", l.input_names()), ("P", "p", l.parameter_names())];
        for (tag, array, names) in groups {
            for (i, (n, part)) in names.iter().zip(macro_parts(&names)).enumerate() {
                let _ = writeln!(h, "#define {upper}_{tag}_{part} {i} /* {array}[{i}]: {} */", comment(n));
            }
            if !names.is_empty() {
                h.push('\n');
            }
        }
        let sig = "double t, const double *x, const double *r, const double *p";
        let _ =
            writeln!(h, "/* dx = x' at time t, state x, inputs r, parameters p (layout above). Returns the condition");
        let _ = writeln!(
            h,
            " * estimate of M from its pivots; INFINITY when one is not positive (singular or indefinite),"
        );
        let _ = writeln!(h, " * and then dx is not to be used. */");
        if na > 0 {
            let _ =
                writeln!(h, "/* Constrained: x' is Kane's equations in the independent speeds, the dependent speeds");
            let _ =
                writeln!(h, " * eliminated inside (Householder QR of their constraint block); the functions return");
            let _ = writeln!(h, " * INFINITY too where that block is singular (its |R_kk| ratio passes 1e12). */");
        }
        let _ = writeln!(h, "double {name}({sig}, double *dx);\n");
        let _ = writeln!(h, "/* m = M (row-major, NU x NU) and f, with M u' = f. */");
        let _ = writeln!(h, "void {name}_mass_forcing({sig}, double *m, double *f);\n");
        let _ = writeln!(h, "/* The linearization at (t, x, r, p), exact (forward-mode derivatives of the code above,");
        let _ = writeln!(
            h,
            " * {} operations): dx = x', a = dx'/dx (row-major, NX x NX), b = dx'/dr (NX x NR).",
            lin.operation_count()
        );
        if na > 0 {
            let _ = writeln!(
                h,
                " * Constrained: a and b are the derivatives of that x' in every state, the constraints not"
            );
            let _ = writeln!(
                h,
                " * imposed on the perturbation (symdyn's Linearizer gives them in the independent states)."
            );
        }
        let _ = writeln!(h, " * Returns the condition estimate of M, as above. */");
        let _ = writeln!(h, "double {name}_linearize({sig}, double *dx, double *a, double *b);\n");
        let _ = writeln!(h, "#endif /* {upper}_H */");

        let input_name = |i: usize| state_input(i, nx, nr, np);
        let mut c = String::new();
        let _ = writeln!(c, "/* {name}.c: generated by symdyn {version}; see {name}.h. */");
        let _ = writeln!(c, "#include \"{name}.h\"");
        c.push_str("#include <math.h>\n\n");
        c.push_str(HELPERS);
        let _ = writeln!(c, "\ndouble {name}({sig}, double *dx) {{");
        let _ = writeln!(c, "    (void)t; (void)x; (void)r; (void)p;");
        let outs = body(&fused, &mut c, &input_name, Syntax::C);
        for k in 0..nx {
            let _ = writeln!(c, "    dx[{k}] = {};", outs[k]);
        }
        condition(&mut c, &outs[nx..nx + nm], &outs[nx + nm..nx + nm + na]);
        let _ = writeln!(c, "\nvoid {name}_mass_forcing({sig}, double *m, double *f) {{");
        let _ = writeln!(c, "    (void)t; (void)x; (void)r; (void)p;");
        let outs = body(plain, &mut c, &input_name, Syntax::C);
        for k in 0..nu * nu {
            let _ = writeln!(c, "    m[{k}] = {};", outs[k]);
        }
        for k in 0..nu {
            let _ = writeln!(c, "    f[{k}] = {};", outs[nu * nu + k]);
        }
        c.push_str("}\n");
        let _ = writeln!(c, "\ndouble {name}_linearize({sig}, double *dx, double *a, double *b) {{");
        let _ = writeln!(c, "    (void)t; (void)x; (void)r; (void)p; (void)b;");
        let outs = body(&lin, &mut c, &input_name, Syntax::C);
        for k in 0..nx {
            let _ = writeln!(c, "    dx[{k}] = {};", outs[k]);
        }
        let base = fused.n_outputs();
        for i in 0..nx {
            for j in 0..nx + nr {
                let o = &outs[base + i * (nx + nr) + j];
                if j < nx {
                    let _ = writeln!(c, "    a[{}] = {o};", i * nx + j);
                } else {
                    let _ = writeln!(c, "    b[{}] = {o};", i * nr + j - nx);
                }
            }
        }
        condition(&mut c, &outs[nx..nx + nm], &outs[nx + nm..nx + nm + na]);
        Ok(EmittedC { header: h, source: c })
    }
}
