//! Equations of motion as text and back: what lets a compiled system be rebuilt in another process
//! (Python's pickling, a worker of a cluster) without the model it was derived from.
//!
//! The text is line based. A header names the format; then every distinct subexpression once, in
//! post-order (a node refers to earlier nodes by index), then the equations' parts as lists of node
//! indices. Floats are written as their bits, so the equations come back to the bit. Symbols are
//! written by name and kind and come back as one symbol per name and kind. The tree form a recursive
//! program may use is not kept: a rebuilt system evaluates the expanded form.

use super::constraints::Constraints;
use super::eom::{Eom, Method};
use crate::Error;
use crate::symbolic::{Expr, Func, Node, Number, Symbol, SymbolKind, postorder};
use nalgebra::{DMatrix, DVector};
use std::collections::HashMap;
use std::fmt::Write as _;

const HEADER: &str = "symdyn-eom 1";

fn kind_code(k: SymbolKind) -> &'static str {
    match k {
        SymbolKind::Constant => "c",
        SymbolKind::Time => "t",
        SymbolKind::Coordinate => "q",
        SymbolKind::Speed => "u",
        SymbolKind::Input => "r",
        SymbolKind::Dynamic => "d",
    }
}

fn func_code(f: Func) -> &'static str {
    match f {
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

/// A name with every byte outside `[A-Za-z0-9_']` written `%XX`, so that it is one token.
fn escape(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for b in name.bytes() {
        if b.is_ascii_alphanumeric() || b == b'_' || b == b'\'' {
            out.push(b as char);
        } else {
            let _ = write!(out, "%{b:02X}");
        }
    }
    if out.is_empty() { "%".to_string() } else { out }
}

fn unescape(token: &str) -> Option<String> {
    if token == "%" {
        return Some(String::new());
    }
    let bytes = token.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = token.get(i + 1..i + 3)?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

fn number_token(n: &Number) -> String {
    match n {
        Number::Float(x) => format!("f{:016x}", x.to_bits()),
        exact => {
            let (p, q) = exact.hex_parts().expect("an exact number has parts");
            format!("x{p}/{q}")
        }
    }
}

fn parse_number(token: &str) -> Option<Number> {
    if let Some(bits) = token.strip_prefix('f') {
        return u64::from_str_radix(bits, 16).ok().map(|b| Number::float(f64::from_bits(b)));
    }
    let (p, q) = token.strip_prefix('x')?.split_once('/')?;
    let (p, q) = (Number::parse_integer(p)?, Number::parse_integer(q)?);
    if q.is_zero() {
        return None;
    }
    Some(Expr::number(p).div_expr(&Expr::number(q)).as_number()?.clone())
}

struct Writer {
    text: String,
    index: HashMap<u64, usize>,
    count: usize,
}

impl Writer {
    fn nodes(&mut self, roots: &[&Expr]) {
        for node in postorder(roots, |e| !self.index.contains_key(&e.id())) {
            if self.index.contains_key(&node.id()) {
                continue;
            }
            let mut line = String::new();
            match node.node() {
                Node::Num(n) => line.push_str(&format!("n {}", number_token(n))),
                Node::Sym(s, k) => {
                    line.push_str(&format!("s {} {} {k}", kind_code(s.kind()), escape(s.name())));
                }
                Node::Add(c, terms) => {
                    line.push_str(&format!("a {}", number_token(c)));
                    for (t, k) in terms.iter() {
                        let _ = write!(line, " {}:{}", self.index[&t.id()], number_token(k));
                    }
                }
                Node::Mul(c, factors) => {
                    line.push_str(&format!("m {}", number_token(c)));
                    for (b, x) in factors.iter() {
                        let _ = write!(line, " {}:{}", self.index[&b.id()], number_token(x));
                    }
                }
                Node::Fun(f, args) => {
                    line.push_str(&format!("F {}", func_code(*f)));
                    for a in args.iter() {
                        let _ = write!(line, " {}", self.index[&a.id()]);
                    }
                }
                Node::Undefined(why) => line.push_str(&format!("U {}", escape(why))),
            }
            self.text.push_str(&line);
            self.text.push('\n');
            self.index.insert(node.id(), self.count);
            self.count += 1;
        }
    }

    fn list(&mut self, tag: &str, exprs: &[Expr]) {
        let _ = write!(self.text, "{tag}");
        for e in exprs {
            let _ = write!(self.text, " {}", self.index[&e.id()]);
        }
        self.text.push('\n');
    }
}

impl Eom {
    /// These equations as text that [`Eom::from_text`] reads back: every expression to the bit (floats
    /// by their bits), the symbols by name and kind, the constraints and auxiliary equations included.
    /// The tree form that a recursive program may use is not kept.
    ///
    /// ```
    /// use symdyn::dynamics::{Eom, kane};
    /// let eom = kane(&symdyn::models::cart_pole().model)?;
    /// let back = Eom::from_text(&eom.to_text())?;
    /// assert_eq!(back.to_text(), eom.to_text());
    /// assert_eq!(back.mass_matrix().to_string(), eom.mass_matrix().to_string());
    /// # Ok::<(), symdyn::Error>(())
    /// ```
    pub fn to_text(&self) -> String {
        let mut all: Vec<&Expr> = Vec::new();
        all.extend(self.coordinates());
        all.extend(self.speeds());
        all.extend(self.kinematic_equations());
        all.extend(self.mass_matrix().iter());
        all.extend(self.forcing().iter());
        all.extend(self.auxiliary_equations());
        let symbols: Vec<Expr> = self.inputs().iter().chain(self.constants()).map(Symbol::expr).collect();
        all.extend(&symbols);
        if let Some(c) = self.constraints() {
            all.extend(c.configuration());
            all.extend(c.matrix().iter());
            all.extend(c.bias());
            all.extend(c.acceleration_bias());
        }
        let mut w = Writer { text: format!("{HEADER}\n"), index: HashMap::new(), count: 0 };
        w.nodes(&all);
        let method = match self.method() {
            Method::Kane => "kane",
            Method::Lagrange => "lagrange",
        };
        let _ = writeln!(w.text, "method {method}");
        w.list("coordinates", self.coordinates());
        w.list("speeds", self.speeds());
        w.list("kinematic", self.kinematic_equations());
        let (rows, cols) = self.mass_matrix().shape();
        let m: Vec<Expr> = (0..rows)
            .flat_map(|i| (0..cols).map(move |j| (i, j)))
            .map(|(i, j)| self.mass_matrix()[(i, j)].clone())
            .collect();
        let _ = writeln!(w.text, "mass_matrix_shape {rows} {cols}");
        w.list("mass_matrix", &m);
        w.list("forcing", self.forcing().as_slice());
        w.list("inputs", &self.inputs().iter().map(Symbol::expr).collect::<Vec<_>>());
        w.list("constants", &self.constants().iter().map(Symbol::expr).collect::<Vec<_>>());
        w.list("auxiliary", self.auxiliary_equations());
        let quats: Vec<String> =
            self.unit_quaternions().iter().map(|g| format!("{}:{}:{}:{}", g[0], g[1], g[2], g[3])).collect();
        let _ = writeln!(w.text, "unit_quaternions {}", quats.join(" "));
        if let Some(c) = self.constraints() {
            w.list("configuration", c.configuration());
            let _ = writeln!(w.text, "dependent_coordinates {}", join(c.dependent_coordinates()));
            let (r, n) = c.matrix().shape();
            let a: Vec<Expr> =
                (0..r).flat_map(|i| (0..n).map(move |j| (i, j))).map(|(i, j)| c.matrix()[(i, j)].clone()).collect();
            let _ = writeln!(w.text, "constraint_shape {r} {n}");
            w.list("constraint_matrix", &a);
            w.list("constraint_bias", c.bias());
            w.list("acceleration_bias", c.acceleration_bias());
            let _ = writeln!(w.text, "dependent_speeds {}", join(c.dependent_speeds()));
        }
        w.text
    }

    /// Equations read back from [`Eom::to_text`]. Text that is not such (a wrong header, a node that
    /// refers ahead, a number or name that does not parse, parts of the wrong sizes) is refused with
    /// [`Error::InvalidOption`] naming the line.
    pub fn from_text(text: &str) -> Result<Eom, Error> {
        let bad = |line: usize, what: &str| Error::InvalidOption {
            what: format!("equations text, line {}: {what}", line + 1),
        };
        let mut lines = text.lines().enumerate();
        match lines.next() {
            Some((_, h)) if h.trim() == HEADER => {}
            _ => return Err(bad(0, &format!("not `{HEADER}`"))),
        }
        let mut nodes: Vec<Expr> = Vec::new();
        let mut symbols: HashMap<(String, &'static str), Symbol> = HashMap::new();
        let mut parts: HashMap<String, (usize, Vec<String>)> = HashMap::new();
        for (ln, line) in lines {
            let mut tok = line.split(' ').filter(|s| !s.is_empty());
            let Some(tag) = tok.next() else { continue };
            let rest: Vec<&str> = tok.collect();
            let node_at = |s: &str| -> Result<Expr, Error> {
                let i: usize = s.parse().map_err(|_| bad(ln, &format!("`{s}` is not a node index")))?;
                nodes.get(i).cloned().ok_or_else(|| bad(ln, &format!("node {i} is not defined before it is used")))
            };
            let num = |s: &str| parse_number(s).ok_or_else(|| bad(ln, &format!("`{s}` is not a number")));
            let e = match tag {
                "n" => Expr::number(num(rest.first().copied().unwrap_or(""))?),
                "s" => {
                    let [kind, name, order] = rest[..] else { return Err(bad(ln, "a symbol is `s kind name order`")) };
                    let kind = match kind {
                        "c" => SymbolKind::Constant,
                        "t" => SymbolKind::Time,
                        "q" => SymbolKind::Coordinate,
                        "u" => SymbolKind::Speed,
                        "r" => SymbolKind::Input,
                        "d" => SymbolKind::Dynamic,
                        other => return Err(bad(ln, &format!("unknown symbol kind `{other}`"))),
                    };
                    let name = unescape(name).ok_or_else(|| bad(ln, "a symbol's name does not decode"))?;
                    let order: u32 = order.parse().map_err(|_| bad(ln, "a derivative order is a number"))?;
                    if order > crate::symbolic::MAX_DERIVATIVE_ORDER || (order > 0 && !kind.is_function_of_time()) {
                        return Err(bad(ln, &format!("a derivative of order {order} of `{name}`")));
                    }
                    let s = symbols
                        .entry((name.clone(), kind_code(kind)))
                        .or_insert_with(|| Symbol::new(name, kind))
                        .clone();
                    s.dt_n(order)
                }
                "a" | "m" => {
                    let c = num(rest.first().copied().unwrap_or(""))?;
                    let mut items = vec![Expr::number(c)];
                    for p in &rest[1..] {
                        let (i, k) = p.split_once(':').ok_or_else(|| bad(ln, "a term is `index:number`"))?;
                        let (b, k) = (node_at(i)?, num(k)?);
                        items.push(if tag == "a" { b.scale(&k) } else { b.pow(&k) });
                    }
                    if tag == "a" { Expr::sum(&items) } else { Expr::product(&items) }
                }
                "F" => {
                    let f = match rest.first().copied() {
                        Some("sin") => Func::Sin,
                        Some("cos") => Func::Cos,
                        Some("tan") => Func::Tan,
                        Some("exp") => Func::Exp,
                        Some("ln") => Func::Ln,
                        Some("abs") => Func::Abs,
                        Some("sign") => Func::Sign,
                        Some("atan2") => Func::Atan2,
                        other => return Err(bad(ln, &format!("unknown function {other:?}"))),
                    };
                    let args = rest[1..].iter().map(|s| node_at(s)).collect::<Result<Vec<_>, _>>()?;
                    if args.len() != if f == Func::Atan2 { 2 } else { 1 } {
                        return Err(bad(ln, &format!("{} with {} arguments", func_code(f), args.len())));
                    }
                    Expr::apply(f, &args)
                }
                "U" => Expr::undefined("undefined in the equations read back"),
                _ => {
                    parts.insert(tag.to_string(), (ln, rest.iter().map(|s| s.to_string()).collect()));
                    continue;
                }
            };
            nodes.push(e);
        }
        let part = |name: &str| -> Result<&(usize, Vec<String>), Error> {
            parts.get(name).ok_or_else(|| Error::InvalidOption { what: format!("equations text: no `{name}` line") })
        };
        let exprs = |name: &str| -> Result<Vec<Expr>, Error> {
            let (ln, items) = part(name)?;
            items
                .iter()
                .map(|s| {
                    s.parse::<usize>()
                        .ok()
                        .and_then(|i| nodes.get(i).cloned())
                        .ok_or_else(|| bad(*ln, &format!("`{s}` is not a node")))
                })
                .collect()
        };
        let usizes = |name: &str| -> Result<Vec<usize>, Error> {
            let (ln, items) = part(name)?;
            items.iter().map(|s| s.parse::<usize>().map_err(|_| bad(*ln, &format!("`{s}` is not an index")))).collect()
        };
        let shape = |name: &str| -> Result<(usize, usize), Error> {
            let v = usizes(name)?;
            match v[..] {
                [r, c] => Ok((r, c)),
                _ => Err(bad(part(name)?.0, "a shape is two numbers")),
            }
        };
        let symbols_of = |name: &str| -> Result<Vec<Symbol>, Error> {
            let (ln, _) = part(name)?;
            exprs(name)?
                .iter()
                .map(|e| e.as_symbol().map(|(s, _)| s.clone()).ok_or_else(|| bad(*ln, "not a symbol")))
                .collect()
        };
        let method = match part("method")?.1.first().map(String::as_str) {
            Some("kane") => Method::Kane,
            Some("lagrange") => Method::Lagrange,
            other => return Err(bad(part("method")?.0, &format!("unknown method {other:?}"))),
        };
        let coordinates = exprs("coordinates")?;
        let speeds = exprs("speeds")?;
        let kinematic = exprs("kinematic")?;
        let (rows, cols) = shape("mass_matrix_shape")?;
        let m = exprs("mass_matrix")?;
        let forcing = exprs("forcing")?;
        if m.len() != rows * cols || rows != cols || forcing.len() != rows || kinematic.len() != coordinates.len() {
            return Err(Error::InvalidOption {
                what: format!(
                    "equations text: a {rows} x {cols} mass matrix with {} entries, {} forcing terms, {} kinematic equations for {} coordinates",
                    m.len(),
                    forcing.len(),
                    kinematic.len(),
                    coordinates.len()
                ),
            });
        }
        let inputs = symbols_of("inputs")?;
        let constants = symbols_of("constants")?;
        let mut eom = Eom::new(
            method,
            coordinates,
            speeds,
            kinematic,
            DMatrix::from_row_slice(rows, cols, &m),
            DVector::from_vec(forcing),
            &constants,
            &inputs,
        );
        eom.add_constants(&constants);
        let mut quats = Vec::new();
        let (qln, groups) = part("unit_quaternions")?;
        for g in groups {
            let idx: Vec<usize> = g
                .split(':')
                .map(|s| s.parse::<usize>())
                .collect::<Result<_, _>>()
                .map_err(|_| bad(*qln, "a quaternion group is `i:j:k:l`"))?;
            match idx[..] {
                [a, b, c, d] if [a, b, c, d].iter().all(|&i| i < eom.coordinates().len()) => quats.push([a, b, c, d]),
                _ => return Err(bad(*qln, "a quaternion group is four coordinate indices")),
            }
        }
        eom.set_unit_quaternions(quats);
        let auxiliary = exprs("auxiliary")?;
        let constraints = if parts.contains_key("configuration") {
            let (r, n) = shape("constraint_shape")?;
            let a = exprs("constraint_matrix")?;
            let bias = exprs("constraint_bias")?;
            let acc = exprs("acceleration_bias")?;
            let dep_q = usizes("dependent_coordinates")?;
            let dep_u = usizes("dependent_speeds")?;
            if a.len() != r * n || bias.len() != r || acc.len() != r || n != eom.speeds().len() {
                return Err(Error::InvalidOption {
                    what: "equations text: constraint parts of the wrong sizes".into(),
                });
            }
            if dep_q.iter().any(|&i| i >= eom.coordinates().len()) || dep_u.iter().any(|&i| i >= n) || dep_u.len() != r
            {
                return Err(Error::InvalidOption { what: "equations text: dependent indices out of range".into() });
            }
            Some(Constraints::from_parts(
                exprs("configuration")?,
                dep_q,
                DMatrix::from_row_slice(r, n, &a),
                bias,
                acc,
                dep_u,
            ))
        } else {
            None
        };
        eom.set_constraints(constraints, auxiliary);
        Ok(eom)
    }
}

fn join(v: &[usize]) -> String {
    v.iter().map(usize::to_string).collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::kane;

    #[test]
    fn names_with_any_bytes_round_trip() {
        for name in ["theta", "x'", "a b", "%", "", "λ_1", "q[0]"] {
            assert_eq!(unescape(&escape(name)).as_deref(), Some(name));
        }
    }

    #[test]
    fn floats_and_big_rationals_round_trip_exactly() {
        for n in [
            Number::float(0.1),
            Number::float(-3.5e-300),
            Number::rational(-7, 3).unwrap(),
            Number::parse_integer(&"9".repeat(40)).unwrap(),
        ] {
            assert_eq!(parse_number(&number_token(&n)), Some(n));
        }
    }

    #[test]
    fn constrained_equations_round_trip() {
        let m = crate::models::four_bar();
        let eom = kane(&m.model).unwrap();
        let back = Eom::from_text(&eom.to_text()).unwrap();
        assert_eq!(back.to_text(), eom.to_text());
        assert!(back.constraints().is_some());
    }

    #[test]
    fn bad_text_is_refused_with_the_line() {
        assert!(matches!(Eom::from_text("not it"), Err(Error::InvalidOption { .. })));
        let good = kane(&crate::models::cart_pole().model).unwrap().to_text();
        let ahead = good.replacen(&format!("{HEADER}\n"), &format!("{HEADER}\na x0x1/0x1 9999:x0x1\n"), 1);
        let err = Eom::from_text(&ahead).unwrap_err().to_string();
        assert!(err.contains("line 2") && err.contains("9999"), "{err}");
        let cut: String = good.lines().filter(|l| !l.starts_with("forcing")).map(|l| format!("{l}\n")).collect();
        assert!(Eom::from_text(&cut).unwrap_err().to_string().contains("forcing"));
    }
}
