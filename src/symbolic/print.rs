//! Printing in the chapter's notation: plain text through `Display` (`x'`, `theta''`, `m_A + m_B`,
//! `L*m_B*cos(theta)`) and LaTeX through [`Expr::latex`] (`\dot{x}`, `\ddot{\theta}`, `m^{A}`).
//!
//! Terms print in the canonical order, so output is the same from run to run.

use super::expr::{Expr, Func, Node};
use super::number::Number;
use std::fmt::{self, Write};

#[derive(Clone, Copy, PartialEq, Eq)]
enum Style {
    Plain,
    Latex,
}

const PREC_ADD: u8 = 1;
const PREC_MUL: u8 = 2;
const PREC_POW: u8 = 3;
const PREC_ATOM: u8 = 4;

/// Nesting deeper than this prints as `…`: the printer recurses, and a chain of 10^4 nested functions
/// would otherwise overflow a thread's stack (the elided part is unreadable anyway).
pub const MAX_PRINT_DEPTH: usize = 200;

/// What one printing pass may still do: its depth, and how many more nodes it may visit (a shared DAG
/// prints as a tree, which can be exponentially larger; error messages print within a budget).
#[derive(Clone, Copy)]
struct Budget {
    depth: usize,
    nodes: usize,
}

thread_local! {
    static BUDGET: std::cell::Cell<Budget> = const { std::cell::Cell::new(Budget { depth: 0, nodes: usize::MAX }) };
}

/// Runs `f` with a node budget, restoring the previous one after.
fn with_budget<T>(nodes: usize, f: impl FnOnce() -> T) -> T {
    let saved = BUDGET.with(|b| b.replace(Budget { depth: 0, nodes }));
    let r = f();
    BUDGET.with(|b| b.set(saved));
    r
}

impl Expr {
    /// The expression in LaTeX.
    ///
    /// ```
    /// use symdyn::symbolic::{Symbol, SymbolKind};
    /// let theta = Symbol::coordinate("theta");
    /// let m = Symbol::with_latex("m_B", "m^B", SymbolKind::Constant);
    /// let e = m.expr() * theta.dt_n(2) + theta.dt_n(1).powi(2) / 2;
    /// assert_eq!(e.latex(), "\\frac{\\dot{\\theta}^{2}}{2} + m^B \\ddot{\\theta}");
    /// ```
    pub fn latex(&self) -> String {
        let mut s = String::new();
        write_expr(&mut s, self, Style::Latex, 0).expect("writing to a String cannot fail");
        s
    }
}

impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut s = String::new();
        write_expr(&mut s, self, Style::Plain, 0)?;
        f.write_str(&s)
    }
}

impl Expr {
    /// The plain text, cut to at most `max_chars` characters (with `...`) and computed within a bounded
    /// amount of work whatever the expression's size: what error messages use.
    ///
    /// ```
    /// use symdyn::symbolic::Symbol;
    /// let x = Symbol::constant("x").expr();
    /// let mut e = x.clone();
    /// for _ in 0..200 {
    ///     e = (&e + &x) * (&e - &x); // shared: prints exponentially long as a tree
    /// }
    /// let s = e.brief(80);
    /// assert!(s.chars().count() <= 80 && s.ends_with("..."));
    /// ```
    pub fn brief(&self, max_chars: usize) -> String {
        let mut s = String::new();
        // Each node prints at least one character: a budget of a few times the length is enough.
        let done = with_budget(max_chars.saturating_mul(4).max(16), || write_expr(&mut s, self, Style::Plain, 0));
        if done.is_ok() && s.chars().count() <= max_chars {
            return s;
        }
        let keep = max_chars.saturating_sub(3);
        format!("{}...", s.chars().take(keep).collect::<String>())
    }
}

fn precedence(e: &Expr) -> u8 {
    match e.node() {
        Node::Add(..) => PREC_ADD,
        Node::Mul(c, fs) => {
            if fs.len() == 1 && c.is_one() && fs[0].1.as_i64().is_some_and(|k| k > 0) {
                PREC_POW
            } else {
                PREC_MUL
            }
        }
        Node::Num(n) if n.is_negative() || !n.is_integer() => PREC_MUL,
        _ => PREC_ATOM,
    }
}

fn write_expr(out: &mut String, e: &Expr, st: Style, min_prec: u8) -> fmt::Result {
    let budget = BUDGET.with(|b| b.get());
    if budget.nodes == 0 {
        return Err(fmt::Error);
    }
    if budget.depth >= MAX_PRINT_DEPTH {
        out.push('…');
        return Ok(());
    }
    BUDGET.with(|b| b.set(Budget { depth: budget.depth + 1, nodes: budget.nodes - 1 }));
    let r = write_node(out, e, st, min_prec);
    BUDGET.with(|b| {
        let now = b.get();
        b.set(Budget { depth: budget.depth, nodes: now.nodes });
    });
    r
}

fn write_node(out: &mut String, e: &Expr, st: Style, min_prec: u8) -> fmt::Result {
    let p = precedence(e);
    let paren = p < min_prec || (p == PREC_MUL && min_prec == PREC_MUL && reads_negative(e));
    if paren {
        out.push_str(if st == Style::Latex { "\\left(" } else { "(" });
    }
    match e.node() {
        Node::Num(n) => write_number(out, n, st)?,
        Node::Sym(s, k) => write_symbol(out, s, *k, st)?,
        Node::Undefined(r) => write!(out, "undefined({r})")?,
        Node::Fun(f, args) => write_fun(out, *f, args, st)?,
        Node::Add(c, ts) => {
            let mut first = true;
            let mut parts: Vec<(Number, Expr)> = ts.iter().map(|(t, k)| (k.clone(), t.clone())).collect();
            if !c.is_zero() {
                parts.push((c.clone(), Expr::one()));
            }
            for (k, t) in parts {
                let neg = k.is_negative();
                let mag = if neg { k.neg() } else { k };
                match (first, neg) {
                    (true, true) => out.push('-'),
                    (true, false) => {}
                    (false, true) => out.push_str(" - "),
                    (false, false) => out.push_str(" + "),
                }
                first = false;
                write_monomial(out, &mag, &t, st)?;
            }
        }
        Node::Mul(c, fs) => {
            let mag = if c.is_negative() { c.neg() } else { c.clone() };
            if c.is_negative() {
                out.push('-');
            }
            write_product(out, &mag, fs, st)?;
        }
    }
    if paren {
        out.push_str(if st == Style::Latex { "\\right)" } else { ")" });
    }
    Ok(())
}

fn reads_negative(e: &Expr) -> bool {
    match e.node() {
        Node::Mul(c, _) => c.is_negative(),
        Node::Num(n) => n.is_negative(),
        _ => false,
    }
}

/// Writes `k * t` for a non-negative `k` and a monic `t` (a product without coefficient, or an atom).
fn write_monomial(out: &mut String, k: &Number, t: &Expr, st: Style) -> fmt::Result {
    match t.node() {
        Node::Mul(_, fs) => write_product(out, k, fs, st),
        Node::Num(_) => write_number(out, k, st),
        _ => write_product(out, k, &[(t.clone(), Number::ONE)], st),
    }
}

/// Writes `k * prod(b^e)` for a non-negative `k`, with negative powers as a denominator.
fn write_product(out: &mut String, k: &Number, fs: &[(Expr, Number)], st: Style) -> fmt::Result {
    let sep = if st == Style::Latex { " " } else { "*" };
    let mut num: Vec<String> = Vec::new();
    let mut den: Vec<String> = Vec::new();
    let (kn, kd) = match k.as_small_rational() {
        Some((p, q)) => (Number::int(p), Number::int(q)),
        None => (k.clone(), Number::ONE),
    };
    if !kn.is_one() {
        let mut s = String::new();
        write_number(&mut s, &kn, st)?;
        num.push(s);
    }
    if !kd.is_one() {
        let mut s = String::new();
        write_number(&mut s, &kd, st)?;
        den.push(s);
    }
    for (b, e) in fs {
        let mut s = String::new();
        if e.is_negative() {
            write_power(&mut s, b, &e.neg(), st)?;
            den.push(s);
        } else {
            write_power(&mut s, b, e, st)?;
            num.push(s);
        }
    }
    let n = if num.is_empty() { "1".to_string() } else { num.join(sep) };
    if den.is_empty() {
        out.push_str(&n);
    } else if st == Style::Latex {
        write!(out, "\\frac{{{}}}{{{}}}", n, den.join(" "))?;
    } else {
        if den.len() == 1 {
            write!(out, "{n}/{}", den[0])?;
        } else {
            write!(out, "{n}/({})", den.join("*"))?;
        }
    }
    Ok(())
}

fn write_power(out: &mut String, b: &Expr, e: &Number, st: Style) -> fmt::Result {
    if e.is_one() {
        return write_expr(out, b, st, PREC_MUL + 1);
    }
    if e.as_small_rational() == Some((1, 2)) {
        out.push_str(if st == Style::Latex { "\\sqrt{" } else { "sqrt(" });
        write_expr(out, b, st, 0)?;
        out.push(if st == Style::Latex { '}' } else { ')' });
        return Ok(());
    }
    write_expr(out, b, st, PREC_ATOM)?;
    match st {
        Style::Latex => {
            out.push_str("^{");
            write_number(out, e, st)?;
            out.push('}');
        }
        Style::Plain => {
            out.push('^');
            if e.is_integer() && !e.is_negative() {
                write_number(out, e, st)?;
            } else {
                out.push('(');
                write_number(out, e, st)?;
                out.push(')');
            }
        }
    }
    Ok(())
}

fn write_number(out: &mut String, n: &Number, st: Style) -> fmt::Result {
    match (st, n.as_small_rational()) {
        (Style::Latex, Some((p, q))) if q != 1 => {
            if p < 0 {
                out.push('-');
            }
            write!(out, "\\frac{{{}}}{{{q}}}", p.unsigned_abs())
        }
        _ => write!(out, "{n}"),
    }
}

fn write_symbol(out: &mut String, s: &super::Symbol, k: u32, st: Style) -> fmt::Result {
    match st {
        Style::Plain => {
            out.push_str(s.name());
            for _ in 0..k {
                out.push('\'');
            }
            Ok(())
        }
        Style::Latex => {
            let l = s.latex();
            match k {
                0 => out.push_str(&l),
                1 => write!(out, "\\dot{{{l}}}")?,
                2 => write!(out, "\\ddot{{{l}}}")?,
                3 => write!(out, "\\dddot{{{l}}}")?,
                _ => write!(out, "{l}^{{({k})}}")?,
            }
            Ok(())
        }
    }
}

fn write_fun(out: &mut String, f: Func, args: &[Expr], st: Style) -> fmt::Result {
    if st == Style::Latex && f == Func::Abs {
        out.push_str("\\left|");
        write_expr(out, &args[0], st, 0)?;
        out.push_str("\\right|");
        return Ok(());
    }
    let name = match (st, f) {
        (Style::Plain, _) => f.name().to_string(),
        (Style::Latex, Func::Sin | Func::Cos | Func::Tan | Func::Exp | Func::Ln) => format!("\\{}", f.name()),
        (Style::Latex, _) => format!("\\operatorname{{{}}}", f.name()),
    };
    out.push_str(&name);
    out.push_str(if st == Style::Latex { "\\left(" } else { "(" });
    for (i, a) in args.iter().enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        write_expr(out, a, st, 0)?;
    }
    out.push_str(if st == Style::Latex { "\\right)" } else { ")" });
    Ok(())
}

/// A matrix for a terminal `width` characters wide: rows of aligned columns when every row fits,
/// else one entry a line (`[i, j] = ...`, zeros left out and counted), so that a cart with a double
/// pendulum's mass matrix is not lines of 350 characters padded to its widest entry.
///
/// ```
/// use nalgebra::DMatrix;
/// use symdyn::symbolic::{Expr, Symbol, format_matrix};
/// let (m, l) = (Symbol::constant("m").expr(), Symbol::constant("l").expr());
/// let small = DMatrix::from_row_slice(2, 2, &[m.clone(), Expr::zero(), Expr::zero(), &m * &l]);
/// assert_eq!(format_matrix(&small, 80), "[m,   0]\n[0, l*m]\n");
/// let wide = DMatrix::from_row_slice(1, 2, &[(&m + &l).powi(9).expand()?, Expr::zero()]);
/// assert!(format_matrix(&wide, 20).starts_with("[0, 0] = "));
/// # Ok::<(), symdyn::Error>(())
/// ```
pub fn format_matrix<T, R, C, S>(m: &nalgebra::Matrix<T, R, C, S>, width: usize) -> String
where
    T: fmt::Display,
    R: nalgebra::Dim,
    C: nalgebra::Dim,
    S: nalgebra::RawStorage<T, R, C>,
{
    let cells: Vec<Vec<String>> =
        (0..m.nrows()).map(|i| (0..m.ncols()).map(|j| m[(i, j)].to_string()).collect()).collect();
    format_cells(&cells, width)
}

/// [`format_matrix`] of strings already made (a numeric matrix's, say).
pub(crate) fn format_cells(cells: &[Vec<String>], width: usize) -> String {
    let ncols = cells.first().map_or(0, Vec::len);
    let widths: Vec<usize> =
        (0..ncols).map(|j| cells.iter().map(|r| r[j].chars().count()).max().unwrap_or(0)).collect();
    let line_len = 2 + widths.iter().sum::<usize>() + 2 * ncols.saturating_sub(1);
    let mut out = String::new();
    if line_len <= width {
        for r in cells {
            out.push('[');
            for (j, c) in r.iter().enumerate() {
                if j > 0 {
                    out.push_str(", ");
                }
                let pad = widths[j] - c.chars().count();
                // Numbers and expressions alike align on the right.
                out.extend(std::iter::repeat_n(' ', pad));
                out.push_str(c);
            }
            out.push_str("]\n");
        }
        return out;
    }
    let mut zeros = 0;
    for (i, r) in cells.iter().enumerate() {
        for (j, c) in r.iter().enumerate() {
            if c == "0" {
                zeros += 1;
            } else {
                let _ = writeln!(out, "[{i}, {j}] = {c}");
            }
        }
    }
    if zeros > 0 {
        let _ = writeln!(out, "({zeros} other entries are 0)");
    }
    out
}

/// A number for a table: the shortest form that reads back (`0.25`, `-3`, `1e-12`, `2.5e20`), and
/// `0` for negative zero, which a linearization's structurally zero entries often are.
///
/// ```
/// use symdyn::symbolic::format_number;
/// assert_eq!(format_number(-0.0), "0");
/// assert_eq!(format_number(-2.5), "-2.5");
/// assert_eq!(format_number(1e-12), "1e-12");
/// assert_eq!(format_number(f64::NAN), "NaN");
/// ```
pub fn format_number(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.is_finite() && (v.abs() < 1e-4 || v.abs() >= 1e15) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

#[cfg(test)]
mod tests {
    use crate::symbolic::{Expr, Symbol, SymbolKind};

    #[test]
    fn chapter_style_plain_text() {
        let x = Symbol::coordinate("x");
        let theta = Symbol::coordinate("theta");
        let m_a = Symbol::constant("m_A").expr();
        let m_b = Symbol::constant("m_B").expr();
        let l = Symbol::constant("L").expr();
        assert_eq!(x.dt_n(1).to_string(), "x'");
        assert_eq!(theta.dt_n(2).to_string(), "theta''");
        assert_eq!((&m_a + &m_b).to_string(), "m_A + m_B");
        assert_eq!((&l * &m_b * theta.expr().cos()).to_string(), "L*m_B*cos(theta)");
        let f = (&m_a + &m_b) * x.dt_n(2);
        assert_eq!(f.to_string(), "(m_A + m_B)*x''");
        assert_eq!((-&l * theta.dt_n(1).powi(2)).to_string(), "-L*theta'^2");
        assert_eq!((&l - &m_a).to_string(), "L - m_A");
        assert_eq!((&l / (&m_a * &m_b)).to_string(), "L/(m_A*m_B)");
        assert_eq!((&l * Expr::rational(1, 2)).to_string(), "L/2");
        assert_eq!(l.sqrt().to_string(), "sqrt(L)");
        assert_eq!(l.powr(3, 2).to_string(), "L^(3/2)");
        assert_eq!((&l + &m_a).powi(-1).to_string(), "1/(L + m_A)");
        assert_eq!((-(&l + &m_a).sin()).to_string(), "-sin(L + m_A)");
        assert_eq!(Expr::float(9.8).to_string(), "9.8");
        assert_eq!(Expr::float(2.0).to_string(), "2.0");
        assert_eq!(l.atan2(&m_a).to_string(), "atan2(L, m_A)");
    }

    #[test]
    fn chapter_style_latex() {
        let theta = Symbol::coordinate("theta");
        let x = Symbol::coordinate("x");
        let m_a = Symbol::with_latex("m_A", "m^A", SymbolKind::Constant);
        let izz = Symbol::constant("I_zz");
        assert_eq!(x.dt_n(1).latex(), "\\dot{x}");
        assert_eq!(theta.dt_n(2).latex(), "\\ddot{\\theta}");
        assert_eq!(m_a.expr().latex(), "m^A");
        assert_eq!(izz.expr().latex(), "I_{zz}");
        assert_eq!(theta.expr().sin().latex(), "\\sin\\left(\\theta\\right)");
        assert_eq!((izz.expr() / m_a.expr()).latex(), "\\frac{I_{zz}}{m^A}");
    }
}
