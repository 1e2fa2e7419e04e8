//! The kinematics `symdyn.mechanics` runs on: symdyn's frames, and vector operations on vectors given
//! as lists of `(frame, x, y, z)` terms (the Python layer keeps its vectors as such lists, keyed by its
//! own mutable frames, and hands them here whenever a question needs orientations: a dot or cross
//! product, an expression in another frame, a time derivative).

use crate::errors::to_py;
use crate::expr::PyExpr;
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};
use symdyn::kinematics::{AngularVelocity, Frame, Mat3, Orientation, Vector};
use symdyn::symbolic::Expr;

/// A symdyn reference frame (immutable: made from its parent with its orientation).
#[pyclass(module = "symdyn._symdyn", name = "Frame", frozen)]
pub struct PyFrame {
    pub(crate) f: Frame,
}

/// A vector from a list of `(Frame, x, y, z)` terms.
pub(crate) fn vector(terms: &Bound<'_, PyAny>) -> PyResult<Vector> {
    let mut v = Vector::zero();
    for item in terms.try_iter()? {
        let item = item?;
        let t = item.cast::<PyTuple>()?;
        if t.len() != 4 {
            return Err(pyo3::exceptions::PyValueError::new_err("a vector term is (frame, x, y, z)"));
        }
        let f = t.get_item(0)?;
        let f = f.cast::<PyFrame>()?.get();
        let c: [Expr; 3] = [expr(&t.get_item(1)?)?, expr(&t.get_item(2)?)?, expr(&t.get_item(3)?)?];
        v = &v + &Vector::new(&f.f, c);
    }
    Ok(v)
}

/// An expression argument: a symdyn `Expression`, or a Python int or float.
pub(crate) fn expr(obj: &Bound<'_, PyAny>) -> PyResult<Expr> {
    if let Ok(e) = obj.cast::<PyExpr>() {
        return Ok(e.get().e.clone());
    }
    if let Ok(i) = obj.extract::<i64>() {
        return Ok(Expr::int(i));
    }
    // A Python int beyond i64 is exact too (as a float, x*(2**63+1) - x*2**63 was 0).
    if obj.is_instance_of::<pyo3::types::PyInt>() {
        // Hexadecimal: Python's str() of an int stops at 4,300 decimal digits.
        let digits: String = obj.py().import("builtins")?.getattr("hex")?.call1((obj,))?.extract()?;
        if let Some(n) = symdyn::symbolic::Number::parse_integer(&digits) {
            return Ok(Expr::number(n));
        }
    }
    if let Ok(x) = obj.extract::<f64>() {
        return Ok(Expr::float(x));
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "expected a symdyn Expression or a number, got {}",
        obj.get_type().name()?
    )))
}

/// A vector as a list of `(Frame, x, y, z)` terms.
pub(crate) fn terms<'py>(py: Python<'py>, v: &Vector) -> PyResult<Bound<'py, PyList>> {
    let out = PyList::empty(py);
    for (f, c) in v.terms() {
        if c.iter().all(Expr::is_zero) {
            continue;
        }
        let items: [Bound<'py, PyAny>; 4] = [
            Bound::new(py, PyFrame { f: f.clone() })?.into_any(),
            Bound::new(py, PyExpr { e: c[0].clone() })?.into_any(),
            Bound::new(py, PyExpr { e: c[1].clone() })?.into_any(),
            Bound::new(py, PyExpr { e: c[2].clone() })?.into_any(),
        ];
        out.append(PyTuple::new(py, items)?)?;
    }
    Ok(out)
}

fn exprs3(list: &Bound<'_, PyAny>) -> PyResult<[Expr; 3]> {
    let v: Vec<Bound<'_, PyAny>> = list.extract()?;
    if v.len() != 3 {
        return Err(pyo3::exceptions::PyValueError::new_err("three measure numbers expected"));
    }
    Ok([expr(&v[0])?, expr(&v[1])?, expr(&v[2])?])
}

fn ang_vel(w: Option<&Bound<'_, PyAny>>) -> PyResult<Option<AngularVelocity>> {
    w.map(|w| exprs3(w).map(AngularVelocity::InChild)).transpose()
}

fn mat3_list(py: Python<'_>, m: &Mat3) -> PyResult<Vec<Py<PyExpr>>> {
    let mut out = Vec::with_capacity(9);
    for i in 0..3 {
        for j in 0..3 {
            out.push(Py::new(py, PyExpr { e: m[(i, j)].clone() })?);
        }
    }
    Ok(out)
}

impl PyFrame {
    fn child(&self, name: &str, o: Orientation, w: Option<&Bound<'_, PyAny>>) -> PyResult<PyFrame> {
        let f = match ang_vel(w)? {
            Some(w) => self.f.orient_with_ang_vel(name, o, w),
            None => self.f.orient(name, o),
        }
        .map_err(to_py)?;
        Ok(PyFrame { f })
    }
}

#[pymethods]
impl PyFrame {
    /// A frame related to no other (a Newtonian frame, or one not yet oriented).
    #[staticmethod]
    fn root(name: &str) -> PyFrame {
        PyFrame { f: Frame::newtonian(name) }
    }
    /// The frame's name.
    #[getter]
    fn name(&self) -> &str {
        self.f.name()
    }
    /// A unique id (two handles of one frame have the same id).
    #[getter]
    fn id(&self) -> u64 {
        self.f.id()
    }
    /// A child rotated by `angle` about `axis` (terms); `w`: its angular velocity's measure numbers in
    /// the child, instead of the derived one.
    #[pyo3(signature = (name, axis, angle, w = None))]
    fn orient_axis(
        &self,
        name: &str,
        axis: &Bound<'_, PyAny>,
        angle: &Bound<'_, PyAny>,
        w: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyFrame> {
        self.child(name, Orientation::Axis { axis: vector(axis)?, angle: expr(angle)? }, w)
    }
    /// A child by three body-fixed (`space = False`) or space-fixed rotations, `seq` such as `"123"`.
    #[pyo3(signature = (name, seq, angles, space, w = None))]
    fn orient_angles(
        &self,
        name: &str,
        seq: &str,
        angles: &Bound<'_, PyAny>,
        space: bool,
        w: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyFrame> {
        let sequence = symdyn::kinematics::parse_sequence(seq).map_err(to_py)?;
        let angles = exprs3(angles)?;
        let o = if space {
            Orientation::SpaceFixed { sequence, angles }
        } else {
            Orientation::BodyFixed { sequence, angles }
        };
        self.child(name, o, w)
    }
    /// A child by Euler parameters (scalar first).
    #[pyo3(signature = (name, q, w = None))]
    fn orient_quaternion(&self, name: &str, q: &Bound<'_, PyAny>, w: Option<&Bound<'_, PyAny>>) -> PyResult<PyFrame> {
        let v: Vec<Bound<'_, PyAny>> = q.extract()?;
        if v.len() != 4 {
            return Err(pyo3::exceptions::PyValueError::new_err("four Euler parameters expected"));
        }
        let q = [expr(&v[0])?, expr(&v[1])?, expr(&v[2])?, expr(&v[3])?];
        self.child(name, Orientation::Quaternion(q), w)
    }
    /// A child by its direction cosine matrix `childRparent`, nine entries row by row.
    #[pyo3(signature = (name, dcm, w = None))]
    fn orient_dcm(&self, name: &str, dcm: &Bound<'_, PyAny>, w: Option<&Bound<'_, PyAny>>) -> PyResult<PyFrame> {
        let v: Vec<Bound<'_, PyAny>> = dcm.extract()?;
        if v.len() != 9 {
            return Err(pyo3::exceptions::PyValueError::new_err("nine direction cosines expected"));
        }
        let e = v.iter().map(expr).collect::<PyResult<Vec<Expr>>>()?;
        self.child(name, Orientation::Dcm(Mat3::from_row_iterator(e)), w)
    }
    /// `selfRother`, row by row (row `i`: this frame's `i`-th unit vector in `other`'s).
    fn dcm(&self, py: Python<'_>, other: &PyFrame) -> PyResult<Vec<Py<PyExpr>>> {
        mat3_list(py, &self.f.dcm(&other.f).map_err(to_py)?)
    }
    /// The angular velocity in `other`, as terms.
    fn ang_vel_in<'py>(&self, py: Python<'py>, other: &PyFrame) -> PyResult<Bound<'py, PyList>> {
        terms(py, &self.f.ang_vel_in(&other.f).map_err(to_py)?)
    }
    /// The angular acceleration in `other`, as terms.
    fn ang_acc_in<'py>(&self, py: Python<'py>, other: &PyFrame) -> PyResult<Bound<'py, PyList>> {
        terms(py, &self.f.ang_acc_in(&other.f).map_err(to_py)?)
    }
    fn __repr__(&self) -> String {
        format!("<symdyn Frame {}>", self.f.name())
    }
}

/// The measure numbers of `v` (terms) in `frame`.
#[pyfunction]
fn vec_components(v: &Bound<'_, PyAny>, frame: &PyFrame) -> PyResult<(PyExpr, PyExpr, PyExpr)> {
    let [a, b, c] = vector(v)?.components_in(&frame.f).map_err(to_py)?;
    Ok((PyExpr { e: a }, PyExpr { e: b }, PyExpr { e: c }))
}

/// `a . b`.
#[pyfunction]
fn vec_dot(a: &Bound<'_, PyAny>, b: &Bound<'_, PyAny>) -> PyResult<PyExpr> {
    Ok(PyExpr { e: vector(a)?.dot(&vector(b)?).map_err(to_py)? })
}

/// `a . b_k` for each of `bs`: one pass over `a`.
#[pyfunction]
fn vec_dot_many(a: &Bound<'_, PyAny>, bs: &Bound<'_, PyList>) -> PyResult<Vec<PyExpr>> {
    let others = bs.iter().map(|b| vector(&b)).collect::<PyResult<Vec<Vector>>>()?;
    Ok(vector(a)?.dot_many(&others).map_err(to_py)?.into_iter().map(|e| PyExpr { e }).collect())
}

/// `a x b`, as terms.
#[pyfunction]
fn vec_cross<'py>(py: Python<'py>, a: &Bound<'py, PyAny>, b: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyList>> {
    terms(py, &vector(a)?.cross(&vector(b)?).map_err(to_py)?)
}

/// The time derivative of `v` in `frame`, as terms.
#[pyfunction]
fn vec_dt<'py>(py: Python<'py>, v: &Bound<'py, PyAny>, frame: &PyFrame) -> PyResult<Bound<'py, PyList>> {
    terms(py, &vector(v)?.dt(&frame.f).map_err(to_py)?)
}

/// The partial derivative of `v` in `frame` with respect to the leaf `var`, as terms.
#[pyfunction]
fn vec_diff<'py>(
    py: Python<'py>,
    v: &Bound<'py, PyAny>,
    var: &PyExpr,
    frame: &PyFrame,
) -> PyResult<Bound<'py, PyList>> {
    terms(py, &vector(v)?.diff(&var.e, &frame.f).map_err(to_py)?)
}

/// Registers the kinematics on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyFrame>()?;
    m.add_function(wrap_pyfunction!(vec_components, m)?)?;
    m.add_function(wrap_pyfunction!(vec_dot, m)?)?;
    m.add_function(wrap_pyfunction!(vec_dot_many, m)?)?;
    m.add_function(wrap_pyfunction!(vec_cross, m)?)?;
    m.add_function(wrap_pyfunction!(vec_dt, m)?)?;
    m.add_function(wrap_pyfunction!(vec_diff, m)?)?;
    Ok(())
}
