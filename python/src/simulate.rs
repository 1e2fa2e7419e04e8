//! Simulation from Python: where the inputs come from (constants, a callable `r(t, x)`, samples on a
//! time grid, or linear state feedback about an operating point), events given as Python callables,
//! and the result as named numpy arrays.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::sync::Mutex;

/// Where a run's inputs come from.
pub enum Inputs {
    /// Held at these values.
    Constant(Vec<f64>),
    /// `r = f(t, x)`, a Python callable (called with the GIL taken, once per evaluation).
    Callable(Py<PyAny>),
    /// Linear interpolation in samples `values` (row `i` at `times[i]`), held at the ends.
    Grid { times: Vec<f64>, values: Vec<f64> },
    /// `r = r_op - K (x - x_op)`, `K` row-major `n_inputs x n_states`.
    Feedback { gain: Vec<f64>, x_op: Vec<f64>, r_op: Vec<f64> },
}

impl Inputs {
    /// The inputs at `(t, x)` into `r`; a Python error is kept in `error` (the first one) and the
    /// inputs are then NaN, which stops the run.
    pub fn fill(&self, t: f64, x: &[f64], r: &mut [f64], error: &Mutex<Option<PyErr>>) {
        match self {
            Inputs::Constant(v) => r.copy_from_slice(v),
            Inputs::Grid { times, values } => {
                let nr = r.len();
                let k = times.partition_point(|&s| s <= t);
                if k == 0 {
                    r.copy_from_slice(&values[..nr]);
                } else if k >= times.len() {
                    r.copy_from_slice(&values[(times.len() - 1) * nr..]);
                } else {
                    let (t0, t1) = (times[k - 1], times[k]);
                    let w = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
                    for (j, out) in r.iter_mut().enumerate() {
                        let a = values[(k - 1) * nr + j];
                        let b = values[k * nr + j];
                        *out = a + w * (b - a);
                    }
                }
            }
            Inputs::Feedback { gain, x_op, r_op } => {
                let nx = x.len();
                for (i, out) in r.iter_mut().enumerate() {
                    let mut acc = r_op[i];
                    for j in 0..nx {
                        acc -= gain[i * nx + j] * (x[j] - x_op[j]);
                    }
                    *out = acc;
                }
            }
            Inputs::Callable(f) => {
                if error.lock().unwrap_or_else(|e| e.into_inner()).is_some() {
                    r.fill(f64::NAN);
                    return;
                }
                let got = Python::attach(|py| -> PyResult<Vec<f64>> {
                    let xa = PyArray1::from_slice(py, x);
                    let out = f.bind(py).call1((t, xa))?;
                    crate::compiled::read_vector(&out, "r(t, x)", Some(r.len()))
                });
                match got {
                    Ok(v) => r.copy_from_slice(&v),
                    Err(e) => {
                        *error.lock().unwrap_or_else(|e| e.into_inner()) = Some(e);
                        r.fill(f64::NAN);
                    }
                }
            }
        }
    }
}

/// An event given from Python: `g(t, x)` with scipy's attributes `terminal` and `direction`.
pub struct PyEvent {
    pub g: Py<PyAny>,
    pub terminal: bool,
    pub direction: f64,
}

impl PyEvent {
    /// Reads a callable and its optional `terminal` (default false) and `direction` (default 0: both
    /// ways; positive: rising; negative: falling).
    pub fn read(obj: &Bound<'_, PyAny>) -> PyResult<PyEvent> {
        if !obj.is_callable() {
            return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                "an event is a callable g(t, x), not {}",
                obj.get_type().name()?
            )));
        }
        let terminal = match obj.getattr("terminal") {
            Ok(v) => v.is_truthy()?,
            Err(_) => false,
        };
        let direction = match obj.getattr("direction") {
            Ok(v) => v.extract::<f64>()?,
            Err(_) => 0.0,
        };
        Ok(PyEvent { g: obj.clone().unbind(), terminal, direction })
    }

    /// `g(t, x)`, or NaN with the Python error kept.
    pub fn eval(&self, t: f64, x: &[f64], error: &Mutex<Option<PyErr>>) -> f64 {
        if error.lock().unwrap_or_else(|e| e.into_inner()).is_some() {
            return f64::NAN;
        }
        let got = Python::attach(|py| -> PyResult<f64> {
            let xa = PyArray1::from_slice(py, x);
            self.g.bind(py).call1((t, xa))?.extract::<f64>()
        });
        match got {
            Ok(v) => v,
            Err(e) => {
                *error.lock().unwrap_or_else(|e| e.into_inner()) = Some(e);
                f64::NAN
            }
        }
    }
}

/// A simulation's result: the times `t`, the states `x` (a row per sample) and their `names`, the
/// inputs `r` at the same samples and theirs `input_names`, each event's crossing times `t_events`,
/// and how the run ended (`status`: `"finished"` or `"event"`). Unpacks as `t, x, names`, and
/// `result["theta"]` is one state's (or input's) column.
#[pyclass(module = "symdyn._symdyn", name = "Simulation", frozen)]
pub struct Simulation {
    pub t: Vec<f64>,
    pub x: Vec<f64>,
    pub names: Vec<String>,
    pub r: Vec<f64>,
    pub input_names: Vec<String>,
    pub t_events: Vec<Vec<f64>>,
    pub status: String,
    pub stats: (usize, usize, usize),
}

#[pymethods]
impl Simulation {
    /// The sample times.
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.t)
    }
    /// The states, one row per sample.
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let n = self.names.len();
        Array2::from_shape_vec((self.t.len(), n), self.x.clone()).expect("k x n").into_pyarray(py)
    }
    /// The states' names.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.names.clone()
    }
    /// The inputs at the samples, one row per sample.
    #[getter]
    fn r<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let n = self.input_names.len();
        Array2::from_shape_vec((self.t.len(), n), self.r.clone()).expect("k x nr").into_pyarray(py)
    }
    /// The inputs' names.
    #[getter]
    fn input_names(&self) -> Vec<String> {
        self.input_names.clone()
    }
    /// For each event given, the times it crossed zero.
    #[getter]
    fn t_events<'py>(&self, py: Python<'py>) -> Vec<Bound<'py, PyArray1<f64>>> {
        self.t_events.iter().map(|v| PyArray1::from_slice(py, v)).collect()
    }
    /// `"finished"` (reached `t_end`) or `"event"` (a terminal event stopped it).
    #[getter]
    fn status(&self) -> String {
        self.status.clone()
    }
    /// An adaptive run's accepted steps, rejected steps and right-hand-side evaluations.
    #[getter]
    fn stats(&self) -> (usize, usize, usize) {
        self.stats
    }
    /// One state's or input's samples by name (or `0`, `1`, `2`: `t`, `x`, `names`, as the tuple
    /// this used to be).
    fn __getitem__<'py>(&self, py: Python<'py>, key: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        if let Ok(i) = key.extract::<isize>() {
            return match i {
                0 | -3 => Ok(self.t(py).into_any()),
                1 | -2 => Ok(self.x(py).into_any()),
                2 | -1 => Ok(self.names.clone().into_pyobject(py)?.into_any()),
                _ => Err(pyo3::exceptions::PyIndexError::new_err("a simulation unpacks as (t, x, names)")),
            };
        }
        let name: String = key.extract()?;
        let name = name.as_str();
        let k = self.t.len();
        if let Some(j) = self.names.iter().position(|n| n == name) {
            let n = self.names.len();
            return Ok(PyArray1::from_vec(py, (0..k).map(|i| self.x[i * n + j]).collect()).into_any());
        }
        if let Some(j) = self.input_names.iter().position(|n| n == name) {
            let n = self.input_names.len();
            return Ok(PyArray1::from_vec(py, (0..k).map(|i| self.r[i * n + j]).collect()).into_any());
        }
        Err(pyo3::exceptions::PyKeyError::new_err(format!(
            "`{name}` is not a state ({}) or an input ({})",
            self.names.join(", "),
            self.input_names.join(", ")
        )))
    }
    /// `t, x, names` (so that `t, x, names = cp.simulate(...)` reads as before).
    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let tuple = PyTuple::new(
            py,
            [self.t(py).into_any(), self.x(py).into_any(), self.names.clone().into_pyobject(py)?.into_any()],
        )?;
        tuple.try_iter().map(|it| it.into_any())
    }
    fn __repr__(&self) -> String {
        format!(
            "<symdyn Simulation: {} samples of {} states to t = {}, {}>",
            self.t.len(),
            self.names.len(),
            self.t.last().copied().unwrap_or(0.0),
            self.status
        )
    }
}
