//! Expressions across the boundary, as DAGs: a flat list of nodes, each naming its children by index,
//! so that a shared subexpression crosses once (a sympy expression with 2^30 paths and 30 distinct
//! nodes crosses as 30 nodes). `symdyn.bridge` turns sympy objects into such lists and back.
//!
//! A node is a tuple: `("int", "123")`, `("rat", "p", "q")`, `("float", x)`, `("sym", name, kind)`,
//! `("der", name, kind, order)`, `("add", [i, ...])`, `("mul", [i, ...])`, `("pow", base, exponent)`
//! (the exponent a number node), `("fun", name, [i, ...])`; `kind` is one of `constant`, `coordinate`,
//! `speed`, `input`, `dynamic`, `time`.

use crate::errors::to_py;
use pyo3::exceptions::{PyNotImplementedError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};
use std::collections::HashMap;
use symdyn::symbolic::{Expr, Func, Node, Number, Symbol, SymbolKind};

/// A symdyn expression (a canonical DAG, shared subexpressions once).
#[pyclass(module = "symdyn._symdyn", name = "Expression", frozen)]
pub struct PyExpr {
    pub(crate) e: Expr,
}

#[pymethods]
impl PyExpr {
    fn __str__(&self) -> String {
        self.e.to_string()
    }
    fn __repr__(&self) -> String {
        format!("Expression({})", self.e)
    }
    /// Distinct nodes in the DAG.
    #[getter]
    fn dag_size(&self) -> usize {
        symdyn::symbolic::postorder(&[&self.e], |_| true).len()
    }
    /// The same expression as a list of nodes (children before parents, the root last).
    fn to_nodes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        to_nodes(py, &self.e)
    }
    fn __eq__(&self, other: &PyExpr) -> bool {
        self.e == other.e
    }
    fn __hash__(&self) -> u64 {
        self.e.id()
    }
    fn __add__(&self, other: &Bound<'_, PyAny>) -> PyResult<PyExpr> {
        Ok(PyExpr { e: &self.e + &expr(other)? })
    }
    fn __radd__(&self, other: &Bound<'_, PyAny>) -> PyResult<PyExpr> {
        Ok(PyExpr { e: &expr(other)? + &self.e })
    }
    fn __sub__(&self, other: &Bound<'_, PyAny>) -> PyResult<PyExpr> {
        Ok(PyExpr { e: &self.e - &expr(other)? })
    }
    fn __rsub__(&self, other: &Bound<'_, PyAny>) -> PyResult<PyExpr> {
        Ok(PyExpr { e: &expr(other)? - &self.e })
    }
    fn __mul__(&self, other: &Bound<'_, PyAny>) -> PyResult<PyExpr> {
        Ok(PyExpr { e: &self.e * &expr(other)? })
    }
    fn __rmul__(&self, other: &Bound<'_, PyAny>) -> PyResult<PyExpr> {
        Ok(PyExpr { e: &expr(other)? * &self.e })
    }
    fn __truediv__(&self, other: &Bound<'_, PyAny>) -> PyResult<PyExpr> {
        Ok(PyExpr { e: self.e.checked_div(&expr(other)?).map_err(to_py)? })
    }
    fn __neg__(&self) -> PyExpr {
        PyExpr { e: -&self.e }
    }
    /// `self^(p/q)`.
    #[pyo3(signature = (p, q = 1))]
    fn pow(&self, p: i64, q: i64) -> PyResult<PyExpr> {
        if q == 0 {
            return Err(PyValueError::new_err("an exponent with denominator zero"));
        }
        Ok(PyExpr { e: if q == 1 { self.e.powi(p) } else { self.e.powr(p, q) } })
    }
    /// The square root.
    fn sqrt(&self) -> PyExpr {
        PyExpr { e: self.e.sqrt() }
    }
    /// symdyn's simplification (expansion, then trigonometric reduction), within its size limits.
    fn simplify(&self) -> PyResult<PyExpr> {
        Ok(PyExpr { e: self.e.simplify().map_err(to_py)? })
    }
    /// True when the expression is zero in its canonical form.
    #[getter]
    fn is_zero(&self) -> bool {
        self.e.is_zero()
    }
    /// The partial derivative with respect to a leaf (a symbol or a symbol's time derivative).
    fn diff(&self, var: &PyExpr) -> PyResult<PyExpr> {
        Ok(PyExpr { e: self.e.diff(&var.e).map_err(to_py)? })
    }
    /// The total time derivative.
    fn dt(&self) -> PyExpr {
        PyExpr { e: self.e.dt() }
    }
    /// `self` with each `(old, new)` pair's leaf `old` replaced by `new`.
    fn subs(&self, pairs: Vec<(PyRef<'_, PyExpr>, PyRef<'_, PyExpr>)>) -> PyExpr {
        let pairs: Vec<(Expr, Expr)> = pairs.iter().map(|(a, b)| (a.e.clone(), b.e.clone())).collect();
        PyExpr { e: self.e.subs(&pairs) }
    }
    /// The leaves that are symbols or their derivatives, as `(name, kind, order)`.
    fn leaves(&self) -> Vec<(String, &'static str, u32)> {
        self.e
            .free_symbols()
            .iter()
            .filter_map(|l| l.as_symbol().map(|(s, k)| (s.name().to_string(), kind_name(s.kind()), k)))
            .collect()
    }
}

/// An expression argument: a symdyn `Expression`, or a Python int or float.
fn expr(obj: &Bound<'_, PyAny>) -> PyResult<Expr> {
    crate::kinematics::expr(obj)
}

/// `exprs` with their functions of time named in `kinds` (a name to a kind) rebuilt on symbols of
/// those kinds from `table` (derivatives kept): what the Python layer's expressions, made before the
/// kinds were known, become once `KanesMethod` knows its coordinates and speeds.
#[pyfunction]
pub fn rekind(
    exprs: Vec<PyRef<'_, PyExpr>>,
    table: &mut SymbolTable,
    kinds: HashMap<String, String>,
) -> PyResult<Vec<PyExpr>> {
    let all: Vec<Expr> = exprs.iter().map(|e| e.e.clone()).collect();
    let mut pairs = Vec::new();
    for leaf in symdyn::symbolic::free_symbols_many(&all) {
        let Some((s, k)) = leaf.as_symbol() else { continue };
        if !s.kind().is_function_of_time() {
            continue;
        }
        if let Some(kind) = kinds.get(s.name()) {
            if kind_name(s.kind()) == kind.as_str() {
                continue;
            }
            let new = table.symbol(s.name(), kind)?;
            pairs.push((leaf.clone(), new.dt_n(k)));
        }
    }
    if pairs.is_empty() {
        return Ok(all.into_iter().map(|e| PyExpr { e }).collect());
    }
    Ok(symdyn::symbolic::subs_many(&all, &pairs).into_iter().map(|e| PyExpr { e }).collect())
}

fn kind_name(k: SymbolKind) -> &'static str {
    match k {
        SymbolKind::Constant => "constant",
        SymbolKind::Coordinate => "coordinate",
        SymbolKind::Speed => "speed",
        SymbolKind::Input => "input",
        SymbolKind::Time => "time",
        SymbolKind::Dynamic => "dynamic",
    }
}

fn kind_of(name: &str) -> PyResult<SymbolKind> {
    Ok(match name {
        "constant" => SymbolKind::Constant,
        "coordinate" => SymbolKind::Coordinate,
        "speed" => SymbolKind::Speed,
        "input" => SymbolKind::Input,
        "dynamic" => SymbolKind::Dynamic,
        "time" => SymbolKind::Time,
        other => return Err(PyValueError::new_err(format!("unknown symbol kind `{other}`"))),
    })
}

/// The symbols that expressions from Python are built on: one symdyn symbol per name and kind, so
/// that every conversion names the same symbol the same way.
#[pyclass(module = "symdyn._symdyn", name = "SymbolTable", unsendable)]
#[derive(Default)]
pub struct SymbolTable {
    symbols: HashMap<(String, &'static str), Symbol>,
}

impl SymbolTable {
    pub(crate) fn symbol(&mut self, name: &str, kind: &str) -> PyResult<Symbol> {
        let k = kind_of(kind)?;
        let key = (name.to_string(), kind_name(k));
        Ok(self.symbols.entry(key).or_insert_with(|| Symbol::new(name, k)).clone())
    }
}

/// An integer from its decimal digits, exactly, parsed once (any length).
fn integer(digits: &str) -> PyResult<Expr> {
    symdyn::symbolic::Number::parse_integer(digits)
        .map(Expr::number)
        .ok_or_else(|| PyValueError::new_err(format!("not an integer: `{digits}`")))
}

fn func(name: &str) -> PyResult<Func> {
    Ok(match name {
        "sin" => Func::Sin,
        "cos" => Func::Cos,
        "tan" => Func::Tan,
        "exp" => Func::Exp,
        "log" => Func::Ln,
        "Abs" => Func::Abs,
        "sign" => Func::Sign,
        "atan2" => Func::Atan2,
        other => {
            return Err(PyNotImplementedError::new_err(format!(
                "the function `{other}` (symdyn has sin, cos, tan, exp, log, Abs, sign, atan2)"
            )));
        }
    })
}

fn sympy_name(f: Func) -> &'static str {
    match f {
        Func::Sin => "sin",
        Func::Cos => "cos",
        Func::Tan => "tan",
        Func::Exp => "exp",
        Func::Ln => "log",
        Func::Abs => "Abs",
        Func::Sign => "sign",
        Func::Atan2 => "atan2",
    }
}

#[pymethods]
impl SymbolTable {
    #[new]
    fn new() -> SymbolTable {
        SymbolTable::default()
    }

    /// Builds an expression from a node list (the root last), each node once.
    fn build(&mut self, nodes: &Bound<'_, PyList>) -> PyResult<PyExpr> {
        let mut built: Vec<Expr> = Vec::with_capacity(nodes.len());
        let child = |built: &Vec<Expr>, i: usize| -> PyResult<Expr> {
            built.get(i).cloned().ok_or_else(|| PyValueError::new_err(format!("node refers to {i}, not built yet")))
        };
        for item in nodes.iter() {
            let t = item.cast::<PyTuple>()?;
            let tag: String = t.get_item(0)?.extract()?;
            let e = match tag.as_str() {
                "int" => integer(&t.get_item(1)?.extract::<String>()?)?,
                "rat" => {
                    let p = integer(&t.get_item(1)?.extract::<String>()?)?;
                    let q = integer(&t.get_item(2)?.extract::<String>()?)?;
                    if q.is_zero() {
                        return Err(PyValueError::new_err("a rational with denominator zero"));
                    }
                    &p / &q
                }
                "float" => Expr::float(t.get_item(1)?.extract()?),
                "sym" => {
                    let s = self.symbol(&t.get_item(1)?.extract::<String>()?, &t.get_item(2)?.extract::<String>()?)?;
                    s.expr()
                }
                "der" => {
                    let s = self.symbol(&t.get_item(1)?.extract::<String>()?, &t.get_item(2)?.extract::<String>()?)?;
                    let order: u64 = t.get_item(3)?.extract().unwrap_or(u64::MAX);
                    if order > u64::from(symdyn::symbolic::MAX_DERIVATIVE_ORDER) {
                        return Err(to_py(symdyn::Error::InvalidOption {
                            what: format!(
                                "a time derivative of `{}` of order {order} (symdyn takes orders up to {})",
                                s.name(),
                                symdyn::symbolic::MAX_DERIVATIVE_ORDER
                            ),
                        }));
                    }
                    let order = order as u32;
                    if !s.kind().is_function_of_time() {
                        return Err(to_py(symdyn::Error::InvalidOption {
                            what: format!("a time derivative of `{}`, which is not a function of time", s.name()),
                        }));
                    }
                    s.dt_n(order)
                }
                "add" | "mul" => {
                    let idx: Vec<usize> = t.get_item(1)?.extract()?;
                    let parts = idx.iter().map(|&i| child(&built, i)).collect::<PyResult<Vec<Expr>>>()?;
                    if tag == "add" { Expr::sum(&parts) } else { Expr::product(&parts) }
                }
                "pow" => {
                    let b = child(&built, t.get_item(1)?.extract()?)?;
                    let e = child(&built, t.get_item(2)?.extract()?)?;
                    match e.as_number() {
                        Some(n) => b.pow(n),
                        None => {
                            return Err(PyNotImplementedError::new_err(format!(
                                "a power with a symbolic exponent ({b})^({e}): symdyn's exponents are numbers"
                            )));
                        }
                    }
                }
                "fun" => {
                    let f = func(&t.get_item(1)?.extract::<String>()?)?;
                    let idx: Vec<usize> = t.get_item(2)?.extract()?;
                    let args = idx.iter().map(|&i| child(&built, i)).collect::<PyResult<Vec<Expr>>>()?;
                    Expr::apply(f, &args)
                }
                other => return Err(PyValueError::new_err(format!("unknown node `{other}`"))),
            };
            built.push(e);
        }
        built.pop().map(|e| PyExpr { e }).ok_or_else(|| PyValueError::new_err("an empty node list"))
    }
}

/// A number node.
fn number_node<'py>(py: Python<'py>, n: &Number) -> PyResult<Bound<'py, PyTuple>> {
    match n {
        Number::Float(x) => {
            PyTuple::new(py, [("float").into_pyobject(py)?.into_any(), x.into_pyobject(py)?.into_any()])
        }
        Number::Small(p, 1) => PyTuple::new(py, ["int".to_string(), p.to_string()]),
        Number::Small(p, q) => PyTuple::new(py, ["rat".to_string(), p.to_string(), q.to_string()]),
        // Big ones in hexadecimal: Python's int() of a decimal string stops at 4,300 digits.
        _ => {
            let (p, q) = n.hex_parts().expect("an exact number");
            if q == "0x1" {
                PyTuple::new(py, ["int".to_string(), p])
            } else {
                PyTuple::new(py, ["rat".to_string(), p, q])
            }
        }
    }
}

/// `e` as a node list, children before parents, each distinct node once.
pub fn to_nodes<'py>(py: Python<'py>, e: &Expr) -> PyResult<Bound<'py, PyList>> {
    Ok(to_nodes_shared(py, &[e])?.0)
}

/// Several expressions as one node list (a node shared between them listed once) and the index of
/// each root in it.
#[pyfunction]
fn nodes_of<'py>(py: Python<'py>, exprs: Vec<PyRef<'py, PyExpr>>) -> PyResult<(Bound<'py, PyList>, Vec<usize>)> {
    let roots: Vec<&Expr> = exprs.iter().map(|e| &e.e).collect();
    to_nodes_shared(py, &roots)
}

fn to_nodes_shared<'py>(py: Python<'py>, roots: &[&Expr]) -> PyResult<(Bound<'py, PyList>, Vec<usize>)> {
    let order = symdyn::symbolic::postorder(roots, |_| true);
    let out = PyList::empty(py);
    let mut index: HashMap<u64, usize> = HashMap::new();
    let push = |out: &Bound<'py, PyList>, t: Bound<'py, PyTuple>| -> PyResult<usize> {
        out.append(t)?;
        Ok(out.len() - 1)
    };
    // Numbers (coefficients, exponents) listed once each, however often they occur.
    let mut numbers: HashMap<String, usize> = HashMap::new();
    let mut num = |out: &Bound<'py, PyList>, n: &Number| -> PyResult<usize> {
        let key = match n {
            Number::Float(x) => format!("f{}", x.to_bits()),
            _ => n.to_string(),
        };
        if let Some(&i) = numbers.get(&key) {
            return Ok(i);
        }
        let i = push(out, number_node(py, n)?)?;
        numbers.insert(key, i);
        Ok(i)
    };
    for node in order {
        let i = match node.node() {
            Node::Num(n) => num(&out, n)?,
            Node::Sym(s, 0) => push(&out, PyTuple::new(py, ["sym", s.name(), kind_name(s.kind())])?)?,
            Node::Sym(s, k) => {
                let items: [Bound<'py, PyAny>; 4] = [
                    "der".into_pyobject(py)?.into_any(),
                    s.name().into_pyobject(py)?.into_any(),
                    kind_name(s.kind()).into_pyobject(py)?.into_any(),
                    k.into_pyobject(py)?.into_any(),
                ];
                push(&out, PyTuple::new(py, items)?)?
            }
            Node::Add(c, terms) => {
                let mut parts = Vec::new();
                if !c.is_zero() {
                    parts.push(num(&out, c)?);
                }
                for (t, k) in terms.iter() {
                    let ti = index[&t.id()];
                    if k.is_one() {
                        parts.push(ti);
                    } else {
                        let ki = num(&out, k)?;
                        parts.push(push(&out, mul_node(py, vec![ki, ti])?)?);
                    }
                }
                push(
                    &out,
                    PyTuple::new(py, [("add").into_pyobject(py)?.into_any(), parts.into_pyobject(py)?.into_any()])?,
                )?
            }
            Node::Mul(c, factors) => {
                let mut parts = Vec::new();
                if !c.is_one() {
                    parts.push(num(&out, c)?);
                }
                for (b, x) in factors.iter() {
                    let bi = index[&b.id()];
                    if x.is_one() {
                        parts.push(bi);
                    } else {
                        let xi = num(&out, x)?;
                        let items: [Bound<'py, PyAny>; 3] = [
                            "pow".into_pyobject(py)?.into_any(),
                            bi.into_pyobject(py)?.into_any(),
                            xi.into_pyobject(py)?.into_any(),
                        ];
                        parts.push(push(&out, PyTuple::new(py, items)?)?);
                    }
                }
                push(&out, mul_node(py, parts)?)?
            }
            Node::Fun(f, args) => {
                let idx: Vec<usize> = args.iter().map(|a| index[&a.id()]).collect();
                let items: [Bound<'py, PyAny>; 3] = [
                    "fun".into_pyobject(py)?.into_any(),
                    sympy_name(*f).into_pyobject(py)?.into_any(),
                    idx.into_pyobject(py)?.into_any(),
                ];
                push(&out, PyTuple::new(py, items)?)?
            }
            // sympy's counterpart of an undefined value (0/0, a division by an exact zero) is `nan`.
            Node::Undefined(why) => push(&out, PyTuple::new(py, ["undef", *why])?)?,
        };
        index.insert(node.id(), i);
    }
    let at = roots.iter().map(|r| index[&r.id()]).collect();
    Ok((out, at))
}

fn mul_node<'py>(py: Python<'py>, parts: Vec<usize>) -> PyResult<Bound<'py, PyTuple>> {
    PyTuple::new(py, [("mul").into_pyobject(py)?.into_any(), parts.into_pyobject(py)?.into_any()])
}

/// Registers the classes on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyExpr>()?;
    m.add_class::<SymbolTable>()?;
    m.add_function(wrap_pyfunction!(rekind, m)?)?;
    m.add_function(wrap_pyfunction!(nodes_of, m)?)?;
    Ok(())
}
