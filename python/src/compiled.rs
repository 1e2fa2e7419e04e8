//! A compiled state derivative for Python: the Rust `StateDerivative` with its layout and parameters
//! bound by name, evaluated on numpy arrays with no Python-level loop, simulated, linearized, and
//! written out as C or Rust.

use crate::errors::{SimulationError, to_py};
use crate::models::Model;
use crate::simulate::{Inputs, PyEvent, Simulation};
use nalgebra::DMatrix;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::sync::{Arc, Mutex};
use std::time::Instant;
use symdyn::dynamics::{Eom, Gravity, kane, kane_by_bodies, lagrange};
use symdyn::integrate::{Direction, DormandPrince, Event, ExplicitRk, FixedSteps, OdeSystem, Output, Stop};
use symdyn::numeric::{BatchWorkspace, MechanicalSystem, Parameters, RhsWorkspace, StateDerivative};

/// The shape of a numpy array (or anything with `ndim` and `shape`), `None` for other objects.
fn array_shape(obj: &Bound<'_, PyAny>) -> Option<Vec<usize>> {
    let ndim = obj.getattr("ndim").ok()?.extract::<usize>().ok()?;
    let shape = obj.getattr("shape").ok()?.extract::<Vec<usize>>().ok()?;
    (shape.len() == ndim).then_some(shape)
}

/// An array of any real dtype as float64 (numpy converts ints, bools, float32, objects holding
/// numbers); a complex one is refused, not cast (numpy's cast drops the imaginary part quietly).
fn as_f64<'py>(obj: &Bound<'py, PyAny>, what: &str) -> PyResult<Bound<'py, PyAny>> {
    let kind: String = obj.getattr("dtype")?.getattr("kind")?.extract()?;
    if kind == "c" {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "{what}: complex values (symdyn takes real arrays; pass .real if that is what is meant)"
        )));
    }
    obj.call_method1("astype", ("float64",))
}

fn shape_error(what: &str, want: &str, got: &[usize]) -> PyErr {
    crate::errors::length_error(format!("{what}: expected {want}, got an array of shape {got:?}"))
}

/// `obj` (a 1-d numpy array of any real dtype, or a sequence of numbers) as a vector; `what` names
/// it in errors, `n` is its length when known.
pub(crate) fn read_vector(obj: &Bound<'_, PyAny>, what: &str, n: Option<usize>) -> PyResult<Vec<f64>> {
    // The common case first, without a copy or an attribute lookup: a 1-d float64 array.
    let fast = obj.extract::<PyReadonlyArray1<'_, f64>>().ok().map(|a| a.as_array().iter().copied().collect());
    let v: Vec<f64> = match fast {
        Some(v) => v,
        None => read_vector_slow(obj, what, n)?,
    };
    if let Some(n) = n
        && v.len() != n
    {
        return Err(crate::errors::length_error(format!("{what}: expected length {n}, got {}", v.len())));
    }
    Ok(v)
}

fn read_vector_slow(obj: &Bound<'_, PyAny>, what: &str, n: Option<usize>) -> PyResult<Vec<f64>> {
    Ok(match array_shape(obj) {
        Some(shape) => {
            if shape.len() != 1 {
                let want = n.map_or("a 1-d array".to_string(), |n| format!("a 1-d array of {n}"));
                return Err(shape_error(what, &want, &shape));
            }
            let a = as_f64(obj, what)?;
            let a = a.extract::<PyReadonlyArray1<'_, f64>>()?;
            a.as_array().iter().copied().collect()
        }
        None => obj.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(format!(
                "{what}: expected a 1-d array or a sequence of numbers, got {}",
                obj.get_type().name().map(|n| n.to_string()).unwrap_or_default()
            ))
        })?,
    })
}

/// `obj` (a 2-d array, or a sequence of rows) row-major; its shape. `cols` is the width required.
pub(crate) fn read_matrix(
    obj: &Bound<'_, PyAny>,
    what: &str,
    cols: Option<usize>,
) -> PyResult<(Vec<f64>, usize, usize)> {
    let fast = obj.extract::<PyReadonlyArray2<'_, f64>>().ok().map(|a| {
        let a = a.as_array();
        (a.iter().copied().collect::<Vec<f64>>(), a.nrows(), a.ncols())
    });
    let (v, m, n) = match fast {
        Some(t) => t,
        None => read_matrix_slow(obj, what, cols)?,
    };
    if let Some(c) = cols
        && n != c
        && m > 0
    {
        return Err(shape_error(what, &format!("{c} columns"), &[m, n]));
    }
    Ok((v, m, n))
}

fn read_matrix_slow(obj: &Bound<'_, PyAny>, what: &str, cols: Option<usize>) -> PyResult<(Vec<f64>, usize, usize)> {
    Ok(match array_shape(obj) {
        Some(shape) => {
            if shape.len() != 2 {
                let want = cols.map_or("a 2-d array".to_string(), |c| format!("a 2-d array of {c} columns"));
                return Err(shape_error(what, &want, &shape));
            }
            let a = as_f64(obj, what)?;
            let a = a.extract::<PyReadonlyArray2<'_, f64>>()?;
            let a = a.as_array();
            (a.iter().copied().collect(), shape[0], shape[1])
        }
        None => {
            let rows: Vec<Vec<f64>> = obj.extract().map_err(|_| {
                pyo3::exceptions::PyTypeError::new_err(format!("{what}: expected a 2-d array or a sequence of rows"))
            })?;
            let n = rows.first().map_or(cols.unwrap_or(0), |r| r.len());
            let mut v = Vec::with_capacity(rows.len() * n);
            for r in &rows {
                if r.len() != n {
                    return Err(to_py(symdyn::Error::LengthMismatch { what: "matrix row", expected: n, got: r.len() }));
                }
                v.extend_from_slice(r);
            }
            let m = rows.len();
            (v, m, n)
        }
    })
}

/// Operations beyond which one evaluation releases the GIL.
const LONG_PROGRAM: usize = 20_000;

/// Workspaces taken for one call and given back: calls from several threads run at once, each on
/// its own, and no lock is held while one evaluates.
struct Pool<T>(Mutex<Vec<T>>);

impl<T> Pool<T> {
    fn new() -> Pool<T> {
        Pool(Mutex::new(Vec::new()))
    }
    fn take(&self, make: impl FnOnce() -> T) -> T {
        self.0.lock().unwrap_or_else(|e| e.into_inner()).pop().unwrap_or_else(make)
    }
    fn put(&self, t: T) {
        let mut v = self.0.lock().unwrap_or_else(|e| e.into_inner());
        // A few per thread that used it at once; more would only hold memory.
        if v.len() < 16 {
            v.push(t);
        }
    }
}

/// A system that checks for Python signals (Ctrl-C) every 20 ms of a simulation, which runs with
/// the GIL released: a signal stops it with [`symdyn::Error::Interrupted`] and its exception is kept.
struct Interruptible<'a, S> {
    inner: S,
    last: Instant,
    signal: &'a mut Option<PyErr>,
}

impl<S: OdeSystem> OdeSystem for Interruptible<'_, S> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), symdyn::Error> {
        if self.last.elapsed().as_millis() >= 20 {
            self.last = Instant::now();
            if let Err(e) = Python::attach(|py| py.check_signals()) {
                *self.signal = Some(e);
                return Err(symdyn::Error::Interrupted);
            }
        }
        self.inner.rhs(t, x, dx)
    }
    fn state_names(&self) -> Vec<String> {
        self.inner.state_names()
    }
    fn project(&mut self, t: f64, x: &mut [f64]) -> Result<bool, symdyn::Error> {
        self.inner.project(t, x)
    }
    fn jacobian(&mut self, t: f64, x: &[f64], jac: &mut [f64]) -> Result<bool, symdyn::Error> {
        self.inner.jacobian(t, x, jac)
    }
}

/// `(M, f)`, `(A, B)`: two arrays.
type Pair<'py, A, B> = (Bound<'py, A>, Bound<'py, B>);

/// A numpy array from a matrix.
fn matrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let (r, c) = m.shape();
    Array2::from_shape_fn((r, c), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// A compiled state derivative `x' = f(t, x, r, p)` of a model: states, inputs and parameters in the
/// orders `states`, `inputs`, `parameters` give; the parameters start at the model's defaults.
///
/// Usable from any thread, and from several at once: each call takes a workspace of its own from a
/// pool and runs with the GIL released (long ones check for Ctrl-C).
#[pyclass(module = "symdyn._symdyn", name = "StateDerivative", frozen)]
pub struct PyStateDerivative {
    rhs: StateDerivative,
    params: Mutex<Arc<Parameters>>,
    ws: Pool<RhsWorkspace>,
    batch: Pool<BatchWorkspace>,
    bicycle: Option<symdyn::models::Bicycle>,
    /// The equations compiled, kept so that the object pickles (as their text) and rebuilds in
    /// another process.
    pub(crate) eom: Arc<Eom>,
    /// The model compiled, for drawing it (`symdyn.animate`); not carried through pickling.
    pub(crate) model: Option<Arc<symdyn::dynamics::Model>>,
}

/// Derives `model`'s equations of motion (`method`: `"kane"`, `"kane_by_bodies"` or `"lagrange"`) and
/// compiles them, with the GIL released.
#[pyfunction]
#[pyo3(signature = (model, method = "kane"))]
pub fn compile(py: Python<'_>, model: &Model, method: &str) -> PyResult<PyStateDerivative> {
    let (params, rhs, eom) = py
        .detach(|| {
            let eom = match method {
                "kane" => kane(&model.model),
                "kane_by_bodies" => kane_by_bodies(&model.model),
                "lagrange" => lagrange(&model.model, Gravity::Potential),
                other => {
                    return Err(symdyn::Error::InvalidOption {
                        what: format!("method `{other}` (kane, kane_by_bodies or lagrange)"),
                    });
                }
            }?;
            let rhs = StateDerivative::new(&eom)?;
            let params = rhs.layout().parameters_from(&model.defaults)?;
            Ok((params, rhs, eom))
        })
        .map_err(to_py)?;
    Ok(PyStateDerivative {
        params: Mutex::new(Arc::new(params)),
        rhs,
        ws: Pool::new(),
        batch: Pool::new(),
        bicycle: model.bicycle.clone(),
        eom: Arc::new(eom),
        model: Some(Arc::new(model.model.clone())),
    })
}

/// A state derivative rebuilt from its pickled state: the equations' text, the parameters' values by
/// name, and whether it is the bicycle (whose `upright` needs the model; it is recompiled from it).
#[pyfunction]
pub fn _rebuild_state_derivative(
    py: Python<'_>,
    text: &str,
    names: Vec<String>,
    values: Vec<f64>,
    bicycle: bool,
) -> PyResult<PyStateDerivative> {
    if names.len() != values.len() {
        return Err(crate::errors::length_error(format!("{} parameter names, {} values", names.len(), values.len())));
    }
    if bicycle {
        let out = compile(py, &crate::models::bicycle(), "kane")?;
        let mut params = (*out.current()).clone();
        for (n, v) in names.iter().zip(&values) {
            params.set(n.as_str(), *v).map_err(to_py)?;
        }
        *out.params.lock().unwrap_or_else(|e| e.into_inner()) = Arc::new(params);
        return Ok(out);
    }
    let (rhs, params, eom) = py
        .detach(|| {
            let eom = Eom::from_text(text)?;
            let rhs = StateDerivative::new(&eom)?;
            let layout = rhs.layout();
            let mut bindings = symdyn::symbolic::Bindings::new();
            for (n, v) in names.iter().zip(&values) {
                if let Some(s) = layout.parameter_symbols().iter().find(|s| s.name() == n) {
                    bindings.set(s, *v);
                }
            }
            let params = layout.parameters_from(&bindings)?;
            Ok((rhs, params, eom))
        })
        .map_err(to_py)?;
    Ok(PyStateDerivative {
        params: Mutex::new(Arc::new(params)),
        rhs,
        ws: Pool::new(),
        batch: Pool::new(),
        bicycle: None,
        eom: Arc::new(eom),
        model: None,
    })
}

impl PyStateDerivative {
    /// The state names and the number of inputs.
    pub(crate) fn eom_layout(&self) -> (Vec<String>, usize) {
        (self.rhs.layout().state_names(), self.rhs.layout().n_inputs())
    }
    pub(crate) fn input_names(&self) -> Vec<String> {
        self.rhs.layout().input_names()
    }
    pub(crate) fn state_units(&self) -> Vec<Option<String>> {
        self.rhs.layout().state_units()
    }
    pub(crate) fn input_units(&self) -> Vec<Option<String>> {
        self.rhs.layout().input_units()
    }

    /// The inputs: `r` as given (of the layout's length), zeros for `None`.
    fn read_inputs(&self, r: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<f64>> {
        let nr = self.rhs.layout().n_inputs();
        match r {
            Some(r) => read_vector(r, "r", Some(nr)),
            None => Ok(vec![0.0; nr]),
        }
    }
    fn read_state(&self, x: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<f64>> {
        read_vector(x, what, Some(self.rhs.layout().n_states()))
    }
    /// The parameters in force.
    pub(crate) fn current(&self) -> Arc<Parameters> {
        self.params.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }
    /// The parameters in force with `p` applied (a dict by name, or an array of every value in order),
    /// every value checked before any is kept: a bad one leaves them as they were.
    fn with_parameters(&self, p: &Bound<'_, PyAny>) -> PyResult<Parameters> {
        let mut params = (*self.current()).clone();
        if let Ok(d) = p.cast::<PyDict>() {
            for (k, v) in d.iter() {
                let name: String = k.str()?.extract()?;
                let value: f64 = v.extract().map_err(|_| {
                    pyo3::exceptions::PyTypeError::new_err(format!("parameter `{name}`: expected a number"))
                })?;
                params.set(name.as_str(), value).map_err(to_py)?;
            }
            return Ok(params);
        }
        let symbols = self.rhs.layout().parameter_symbols().to_vec();
        let values = read_vector(p, "parameters", Some(symbols.len()))?;
        for (s, v) in symbols.iter().zip(&values) {
            params.set(s, *v).map_err(to_py)?;
        }
        Ok(params)
    }
    /// Sets `p` in force (all or nothing) and returns it.
    fn apply_parameters(&self, p: &Bound<'_, PyAny>) -> PyResult<Arc<Parameters>> {
        let params = Arc::new(self.with_parameters(p)?);
        *self.params.lock().unwrap_or_else(|e| e.into_inner()) = params.clone();
        Ok(params)
    }
    /// Where a simulation's inputs come from (see `simulate`).
    #[allow(clippy::too_many_arguments)]
    fn read_input_source(
        &self,
        r: Option<&Bound<'_, PyAny>>,
        gain: Option<&Bound<'_, PyAny>>,
        x_op: Option<&Bound<'_, PyAny>>,
        r_op: Option<&Bound<'_, PyAny>>,
        r_times: Option<&Bound<'_, PyAny>>,
        nx: usize,
        nr: usize,
    ) -> PyResult<Inputs> {
        if let Some(k) = gain {
            let (gain, rows, _) = read_matrix(k, "gain K", Some(nx))?;
            if rows != nr {
                return Err(shape_error("gain K", &format!("shape ({nr}, {nx})"), &[rows, nx]));
            }
            let x_op = match x_op {
                Some(v) => read_vector(v, "x_op", Some(nx))?,
                None => vec![0.0; nx],
            };
            let r_op = match (r_op, r) {
                (Some(v), _) => read_vector(v, "r_op", Some(nr))?,
                (None, Some(v)) if !v.is_callable() => read_vector(v, "r", Some(nr))?,
                _ => vec![0.0; nr],
            };
            return Ok(Inputs::Feedback { gain, x_op, r_op });
        }
        if x_op.is_some() || r_op.is_some() {
            return Err(to_py(symdyn::Error::InvalidOption { what: "x_op or r_op without a gain K".into() }));
        }
        match (r, r_times) {
            (None, None) => Ok(Inputs::Constant(vec![0.0; nr])),
            (Some(f), None) if f.is_callable() => Ok(Inputs::Callable(f.clone().unbind())),
            (Some(v), None) => Ok(Inputs::Constant(read_vector(v, "r", Some(nr))?)),
            (Some(v), Some(ts)) => {
                let times = read_vector(ts, "r_times", None)?;
                let (values, rows, _) = read_matrix(v, "r on the grid r_times", Some(nr))?;
                if rows != times.len() || times.is_empty() {
                    return Err(shape_error(
                        "r on the grid r_times",
                        &format!("shape ({}, {nr})", times.len()),
                        &[rows, nr],
                    ));
                }
                if times.iter().any(|t| !t.is_finite()) || times.windows(2).any(|w| w[1] < w[0]) {
                    return Err(to_py(symdyn::Error::InvalidOption { what: "r_times: finite and increasing".into() }));
                }
                Ok(Inputs::Grid { times, values })
            }
            (None, Some(_)) => Err(to_py(symdyn::Error::InvalidOption { what: "r_times without r".into() })),
        }
    }
    fn params_for(&self, p: Option<&Bound<'_, PyAny>>) -> PyResult<Arc<Parameters>> {
        match p {
            Some(p) => self.apply_parameters(p),
            None => Ok(self.current()),
        }
    }
}

#[pymethods]
impl PyStateDerivative {
    /// The state's names, in order (`x = [q; u]`).
    #[getter]
    fn states(&self) -> Vec<String> {
        self.rhs.layout().state_names()
    }
    /// The inputs' names, in order.
    #[getter]
    fn inputs(&self) -> Vec<String> {
        self.rhs.layout().input_names()
    }
    /// The parameters' names, in order.
    #[getter]
    fn parameters(&self) -> Vec<String> {
        self.rhs.layout().parameter_names()
    }
    /// The parameter values in force.
    #[getter]
    fn parameter_values<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.current().values())
    }
    /// Whether the model has constraints (its `x'` is Kane's equations in the independent speeds).
    #[getter]
    fn is_constrained(&self) -> bool {
        self.rhs.is_constrained()
    }
    /// Indices of the independent states (those a linearization is in).
    #[getter]
    fn independent_states(&self) -> Vec<usize> {
        self.rhs.independent_states()
    }
    /// Operations of the compiled program (`M`, `f`, `q'`, and a constrained system's `A`, `a`).
    #[getter]
    fn operations(&self) -> usize {
        self.rhs.tape().operation_count()
    }

    /// Sets parameters: a dict by name (the others kept), or an array of every value in order. Every
    /// value is checked first: on an error (an unknown name, a NaN) none is applied.
    fn set_parameters(&self, p: &Bound<'_, PyAny>) -> PyResult<()> {
        self.apply_parameters(p).map(|_| ())
    }

    /// `x'` at time `t`, state `x`, inputs `r` (zeros when `None`) and parameters `p` (those in force
    /// when `None`; a dict or an array sets them, all or nothing).
    #[pyo3(signature = (t, x, r = None, p = None))]
    fn rhs<'py>(
        &self,
        py: Python<'py>,
        t: f64,
        x: &Bound<'py, PyAny>,
        r: Option<&Bound<'py, PyAny>>,
        p: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = self.read_state(x, "x")?;
        let r = self.read_inputs(r)?;
        let params = self.params_for(p)?;
        let mut dx = vec![0.0; x.len()];
        let mut ws = self.ws.take(|| self.rhs.workspace());
        // Releasing the GIL costs about as much as a small model's whole evaluation: only a long
        // program (some tens of microseconds) is worth it.
        let res = if self.rhs.tape().operation_count() > LONG_PROGRAM {
            py.detach(|| self.rhs.eval(&mut ws, t, &x, &r, &params, &mut dx))
        } else {
            self.rhs.eval(&mut ws, t, &x, &r, &params, &mut dx)
        };
        self.ws.put(ws);
        res.map_err(to_py)?;
        Ok(PyArray1::from_vec(py, dx))
    }

    /// `x'` of `m` states at once: `x` an `m x n_states` array, `r` `m x n_inputs` (zeros when
    /// `None`), `t` one time for all or `m` times; returns `m x n_states`. One call into the batched
    /// evaluator, no Python loop, the GIL released.
    #[pyo3(signature = (t, x, r = None))]
    fn rhs_batch<'py>(
        &self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        x: &Bound<'py, PyAny>,
        r: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let l = self.rhs.layout();
        let (nx, nr) = (l.n_states(), l.n_inputs());
        let (x, m, _) = read_matrix(x, "batch states x", Some(nx))?;
        let times = match t.extract::<f64>() {
            Ok(t) => vec![t; m],
            Err(_) => {
                let v = read_vector(t, "batch times", None)?;
                if v.len() != m {
                    return Err(crate::errors::length_error(format!(
                        "batch times: expected one time or one per state ({m}), got {}",
                        v.len()
                    )));
                }
                v
            }
        };
        let r = match r {
            Some(r) => {
                let (v, rm, _) = read_matrix(r, "batch inputs r", Some(nr))?;
                if rm != m {
                    return Err(shape_error("batch inputs r", &format!("shape ({m}, {nr})"), &[rm, nr]));
                }
                v
            }
            None => vec![0.0; m * nr],
        };
        let params = self.current();
        let mut ws = self.batch.take(|| self.rhs.batch_workspace());
        let mut dx = vec![0.0; m * nx];
        // In chunks, with the GIL released for each and signals checked between: a batch of millions
        // of states stops on Ctrl-C.
        const CHUNK: usize = 16_384;
        let mut res = Ok(());
        for start in (0..m).step_by(CHUNK) {
            let end = (start + CHUNK).min(m);
            let d = &mut dx[start * nx..end * nx];
            res = py
                .detach(|| {
                    self.rhs.eval_batch(
                        &mut ws,
                        &times[start..end],
                        &x[start * nx..end * nx],
                        &r[start * nr..end * nr],
                        &params,
                        d,
                    )
                })
                .map_err(|e| match e {
                    symdyn::Error::InBatch { index, source } => symdyn::Error::InBatch { index: start + index, source },
                    other => other,
                });
            if res.is_err() {
                break;
            }
            if end < m
                && let Err(e) = py.check_signals()
            {
                self.batch.put(ws);
                return Err(e);
            }
        }
        self.batch.put(ws);
        res.map_err(to_py)?;
        Ok(Array2::from_shape_vec((m, nx), dx).expect("m x n values").into_pyarray(py))
    }

    /// `M` and `f` of `M u' = f` at a state (`M` as a 2-d array).
    #[pyo3(signature = (x, r = None, t = 0.0))]
    fn mass_matrix_and_forcing<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        r: Option<&Bound<'py, PyAny>>,
        t: f64,
    ) -> PyResult<Pair<'py, PyArray2<f64>, PyArray1<f64>>> {
        let x = self.read_state(x, "x")?;
        let r = self.read_inputs(r)?;
        let params = self.current();
        let (m, f, _) = py.detach(|| self.rhs.mass_matrix_and_forcing(t, &x, &r, &params)).map_err(to_py)?;
        let n = f.len();
        let m = Array2::from_shape_vec((n, n), m).expect("n x n values").into_pyarray(py);
        Ok((m, PyArray1::from_vec(py, f)))
    }

    /// `A` and `B` about `x` with inputs `r`, exact (dual numbers); in the independent states of a
    /// constrained system, whose `x` is made consistent first.
    #[pyo3(signature = (x, r = None, t = 0.0))]
    fn linearize<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        r: Option<&Bound<'py, PyAny>>,
        t: f64,
    ) -> PyResult<Pair<'py, PyArray2<f64>, PyArray2<f64>>> {
        let x = self.read_state(x, "x")?;
        let r = self.read_inputs(r)?;
        let params = self.current();
        let lin = py.detach(|| self.rhs.linearize(t, &x, &r, &params)).map_err(to_py)?;
        Ok((matrix(py, &lin.a), matrix(py, &lin.b)))
    }

    /// A state on the constraints from a guess (its independent states kept).
    #[pyo3(signature = (x, t = 0.0))]
    fn make_consistent<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        t: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = self.read_state(x, "x")?;
        let params = self.current();
        let y = py.detach(|| self.rhs.make_consistent(t, &x, &params)).map_err(to_py)?;
        Ok(PyArray1::from_vec(py, y))
    }

    /// The bicycle's upright straight run at speed `v` (a consistent state).
    fn upright<'py>(&self, py: Python<'py>, v: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let Some(b) = &self.bicycle else {
            return Err(to_py(symdyn::Error::InvalidOption { what: "upright: only the bicycle has it".into() }));
        };
        let params = self.current();
        let y = py
            .detach(|| {
                let x = b.upright(v, &params)?;
                self.rhs.make_consistent(0.0, &x, &params)
            })
            .map_err(to_py)?;
        Ok(PyArray1::from_vec(py, y))
    }

    /// Simulates from `x0` to `t_end`: `method="rk4"` (fixed step `h`), `"dopri"` (Dormand-Prince,
    /// tolerances `rtol`, `atol`), `"radau"` (Radau IIA of order 5 for stiff models, the same
    /// tolerances, its Jacobian exact from the compiled tape) or `"bdf"` (variable-order BDF, for
    /// large stiff models at modest tolerances, the same Jacobian), recording every `every`-th step, or exactly at the times `t_eval`
    /// (dense output).
    ///
    /// The inputs `r` are constants (an array), a callable `r(t, x)` returning them, or samples on a
    /// time grid (`r` an array of rows, one per time in `r_times`, interpolated linearly and held at
    /// the ends). With `gain`, the inputs are linear feedback `r = r_op - K (x - x_op)` about an
    /// operating point, evaluated in Rust (`r_op` defaults to `r` or zeros, `x_op` to zeros).
    /// `events` are callables `g(t, x)` whose zero crossings are located and recorded, with scipy's
    /// attributes: `terminal` (stop there) and `direction` (positive: rising only, negative: falling
    /// only). A constrained state is projected back onto its constraints after each step.
    ///
    /// `p` gives parameter values for this run only (a dict by name or an array of all of them in
    /// order); the object's own stay as they are.
    ///
    /// Runs with the GIL released (a Python callable takes it for each call), and a signal (Ctrl-C)
    /// stops it within 20 ms with its exception. Returns a `Simulation`: `t`, `x`, `names`, the
    /// inputs `r` at the samples, `t_events`, `status`; it unpacks as `t, x, names`.
    #[pyo3(signature = (x0, t_end, h = 1e-3, method = "rk4", r = None, every = 1, rtol = 1e-9, atol = 1e-9,
        t_eval = None, events = None, gain = None, x_op = None, r_op = None, r_times = None, p = None))]
    #[allow(clippy::too_many_arguments)]
    fn simulate(
        &self,
        py: Python<'_>,
        x0: &Bound<'_, PyAny>,
        t_end: f64,
        h: f64,
        method: &str,
        r: Option<&Bound<'_, PyAny>>,
        every: usize,
        rtol: f64,
        atol: f64,
        t_eval: Option<&Bound<'_, PyAny>>,
        events: Option<&Bound<'_, PyAny>>,
        gain: Option<&Bound<'_, PyAny>>,
        x_op: Option<&Bound<'_, PyAny>>,
        r_op: Option<&Bound<'_, PyAny>>,
        r_times: Option<&Bound<'_, PyAny>>,
        p: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Simulation> {
        let layout = self.rhs.layout();
        let (nx, nr) = (layout.n_states(), layout.n_inputs());
        let x0 = self.read_state(x0, "x0")?;
        let inputs = self.read_input_source(r, gain, x_op, r_op, r_times, nx, nr)?;
        // Parameters for this run only (the object's own are left as they are, so that threads
        // sweeping parameters over one object do not see each other's).
        let params = match p {
            Some(p) => Arc::new(self.with_parameters(p)?),
            None => self.current(),
        };
        if !matches!(method, "rk4" | "dopri" | "radau" | "bdf") {
            return Err(to_py(symdyn::Error::InvalidOption {
                what: format!("method `{method}` (rk4, dopri, radau or bdf)"),
            }));
        }
        if method == "rk4" && !(h.is_finite() && h > 0.0 && t_end.is_finite() && t_end > 0.0) {
            return Err(to_py(symdyn::Error::InvalidOption { what: format!("rk4 with h = {h} to t_end = {t_end}") }));
        }
        let output = match t_eval {
            Some(ts) => Output::at(&read_vector(ts, "t_eval", None)?),
            None => Output::every(every.max(1)),
        };
        let py_events = match events {
            Some(list) => list.try_iter()?.map(|e| PyEvent::read(&e?)).collect::<PyResult<Vec<_>>>()?,
            None => Vec::new(),
        };
        let py_error: Mutex<Option<PyErr>> = Mutex::new(None);
        let mut signal: Option<PyErr> = None;
        let run = py.detach(|| {
            let mut evs: Vec<Event<'_>> = py_events
                .iter()
                .map(|e| {
                    let err = &py_error;
                    let mut ev = if e.terminal {
                        Event::stop_when(move |t, x| e.eval(t, x, err))
                    } else {
                        Event::record_when(move |t, x| e.eval(t, x, err))
                    };
                    ev = ev.direction(if e.direction > 0.0 {
                        Direction::Rising
                    } else if e.direction < 0.0 {
                        Direction::Falling
                    } else {
                        Direction::Both
                    });
                    ev
                })
                .collect();
            let source = &inputs;
            let err = &py_error;
            let inner = MechanicalSystem::new(&self.rhs, &params).with_inputs(move |t, x, r| source.fill(t, x, r, err));
            let mut sys = Interruptible { inner, last: Instant::now(), signal: &mut signal };
            if method == "rk4" {
                let steps = (t_end / h).round() as usize;
                ExplicitRk::rk4().integrate(&mut sys, 0.0, &x0, FixedSteps::new(h, steps), &output, &mut evs)
            } else if method == "radau" {
                symdyn::integrate::Radau5::new(rtol, atol).integrate(&mut sys, 0.0, &x0, t_end, &output, &mut evs)
            } else if method == "bdf" {
                symdyn::integrate::Bdf::new(rtol, atol).integrate(&mut sys, 0.0, &x0, t_end, &output, &mut evs)
            } else {
                DormandPrince::new(rtol, atol).integrate(&mut sys, 0.0, &x0, t_end, &output, &mut evs)
            }
        });
        if let Some(e) = signal {
            return Err(e);
        }
        if let Some(e) = py_error.into_inner().unwrap_or_else(|e| e.into_inner()) {
            return Err(e);
        }
        let traj = run.map_err(|f| SimulationError::new_err(f.to_string()))?;
        let k = traj.len();
        let mut xs = Vec::with_capacity(k * nx);
        let mut rs = Vec::with_capacity(k * nr);
        let no_error = Mutex::new(None);
        let mut rbuf = vec![0.0; nr];
        for (t, x) in traj.samples() {
            xs.extend_from_slice(x);
            inputs.fill(t, x, &mut rbuf, &no_error);
            rs.extend_from_slice(&rbuf);
        }
        if let Some(e) = no_error.into_inner().unwrap_or_else(|e| e.into_inner()) {
            return Err(e);
        }
        let mut t_events = vec![Vec::new(); py_events.len()];
        for &(i, te) in traj.events() {
            if let Some(v) = t_events.get_mut(i) {
                v.push(te);
            }
        }
        let status = match traj.stop() {
            Some(Stop::Event { .. }) => "event",
            _ => "finished",
        };
        Ok(Simulation {
            t: traj.times().to_vec(),
            x: xs,
            names: traj.state_names().to_vec(),
            r: rs,
            input_names: layout.input_names(),
            t_events,
            status: status.to_string(),
            stats: traj.step_stats(),
        })
    }

    /// C99 source of the state derivative, `M` and `f`, and the linearization: `(header, source)`
    /// for `<name>.h` and `<name>.c`.
    fn emit_c(&self, name: &str) -> PyResult<(String, String)> {
        let c = self.rhs.emit_c(name).map_err(to_py)?;
        Ok((c.header, c.source))
    }

    /// Rust source of the state derivative (a function `name` and the layout as constants).
    fn emit_rust(&self, name: &str) -> PyResult<String> {
        self.rhs.emit_rust(name).map_err(to_py)
    }

    /// Pickling: the equations as text, the parameters in force, rebuilt (compiled again) on loading.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let rebuild = py.import("symdyn._symdyn")?.getattr("_rebuild_state_derivative")?;
        let text = self.eom.to_text();
        let names = self.rhs.layout().parameter_names();
        let params = self.current();
        let values: Vec<f64> = params.values().to_vec();
        let args = PyTuple::new(
            py,
            [
                text.into_pyobject(py)?.into_any(),
                names.into_pyobject(py)?.into_any(),
                values.into_pyobject(py)?.into_any(),
                self.bicycle.is_some().into_pyobject(py)?.to_owned().into_any(),
            ],
        )?;
        Ok((rebuild, args))
    }

    fn __repr__(&self) -> String {
        let l = self.rhs.layout();
        format!(
            "<symdyn StateDerivative: {} states, {} inputs, {} parameters{}>",
            l.n_states(),
            l.n_inputs(),
            l.n_parameters(),
            if self.rhs.is_constrained() { ", constrained" } else { "" }
        )
    }
}

/// The LQR gain `K` (`r = -K x`) for `x' = A x + B r` with weights `Q` and `R`.
#[pyfunction]
pub fn lqr<'py>(
    py: Python<'py>,
    a: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    q: &Bound<'py, PyAny>,
    r: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let m = |o: &Bound<'py, PyAny>| -> PyResult<DMatrix<f64>> {
        let (v, rows, cols) = read_matrix(o, "lqr matrix", None)?;
        Ok(DMatrix::from_row_slice(rows, cols, &v))
    };
    let l = symdyn::numeric::lqr(&m(a)?, &m(b)?, &m(q)?, &m(r)?).map_err(to_py)?;
    Ok(matrix(py, &l.k))
}

/// Registers the class and functions on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyStateDerivative>()?;
    m.add_class::<Simulation>()?;
    m.add_function(wrap_pyfunction!(compile, m)?)?;
    m.add_function(wrap_pyfunction!(_rebuild_state_derivative, m)?)?;
    m.add_function(wrap_pyfunction!(lqr, m)?)?;
    m.add_function(wrap_pyfunction!(crate::animate::animate, m)?)?;
    Ok(())
}
