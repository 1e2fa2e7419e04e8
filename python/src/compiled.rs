//! A compiled state derivative for Python: the Rust `StateDerivative` with its layout and parameters
//! bound by name, evaluated on numpy arrays with no Python-level loop, simulated, linearized, and
//! written out as C or Rust.

use crate::errors::{SimulationError, to_py};
use crate::models::Model;
use nalgebra::DMatrix;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use symdyn::dynamics::{Gravity, kane, kane_by_bodies, lagrange};
use symdyn::integrate::{DormandPrince, ExplicitRk, FixedSteps, Output};
use symdyn::numeric::{BatchWorkspace, MechanicalSystem, Parameters, RhsWorkspace, StateDerivative};

/// `obj` (a 1-d numpy array of floats, or any sequence of numbers) into `out`.
fn read_vector(obj: &Bound<'_, PyAny>, out: &mut Vec<f64>) -> PyResult<()> {
    out.clear();
    if let Ok(a) = obj.extract::<PyReadonlyArray1<'_, f64>>() {
        match a.as_slice() {
            Ok(s) => out.extend_from_slice(s),
            Err(_) => out.extend(a.as_array().iter().copied()),
        }
        return Ok(());
    }
    let v: Vec<f64> = obj.extract()?;
    out.extend(v);
    Ok(())
}

/// `obj` (a 2-d array, `m x n`, or a sequence of rows) row-major into `out`; its shape.
fn read_matrix(obj: &Bound<'_, PyAny>, out: &mut Vec<f64>) -> PyResult<(usize, usize)> {
    out.clear();
    if let Ok(a) = obj.extract::<PyReadonlyArray2<'_, f64>>() {
        let v = a.as_array();
        out.extend(v.iter().copied());
        return Ok((v.nrows(), v.ncols()));
    }
    let rows: Vec<Vec<f64>> = obj.extract()?;
    let n = rows.first().map_or(0, |r| r.len());
    for r in &rows {
        if r.len() != n {
            return Err(to_py(symdyn::Error::LengthMismatch { what: "matrix row", expected: n, got: r.len() }));
        }
        out.extend_from_slice(r);
    }
    Ok((rows.len(), n))
}

/// `(M, f)`, `(A, B)`: two arrays.
type Pair<'py, A, B> = (Bound<'py, A>, Bound<'py, B>);
/// `(t, x, names)` of a simulation.
type Run<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray2<f64>>, Vec<String>);

/// A numpy array from a matrix.
fn matrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let (r, c) = m.shape();
    Array2::from_shape_fn((r, c), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// A compiled state derivative `x' = f(t, x, r, p)` of a model: states, inputs and parameters in the
/// orders `states`, `inputs`, `parameters` give; the parameters start at the model's defaults.
#[pyclass(module = "symdyn._symdyn", name = "StateDerivative", unsendable)]
pub struct PyStateDerivative {
    rhs: StateDerivative,
    params: Parameters,
    ws: RhsWorkspace,
    batch: Option<BatchWorkspace>,
    bicycle: Option<symdyn::models::Bicycle>,
    x: Vec<f64>,
    r: Vec<f64>,
    p: Vec<f64>,
    dx: Vec<f64>,
}

/// Derives `model`'s equations of motion (`method`: `"kane"`, `"kane_by_bodies"` or `"lagrange"`) and
/// compiles them.
#[pyfunction]
#[pyo3(signature = (model, method = "kane"))]
pub fn compile(model: &Model, method: &str) -> PyResult<PyStateDerivative> {
    let eom = match method {
        "kane" => kane(&model.model),
        "kane_by_bodies" => kane_by_bodies(&model.model),
        "lagrange" => lagrange(&model.model, Gravity::Potential),
        other => {
            return Err(to_py(symdyn::Error::InvalidOption {
                what: format!("method `{other}` (kane, kane_by_bodies or lagrange)"),
            }));
        }
    }
    .map_err(to_py)?;
    let rhs = StateDerivative::new(&eom).map_err(to_py)?;
    let params = rhs.layout().parameters_from(&model.defaults).map_err(to_py)?;
    Ok(PyStateDerivative {
        ws: rhs.workspace(),
        params,
        rhs,
        batch: None,
        bicycle: model.bicycle.clone(),
        x: Vec::new(),
        r: Vec::new(),
        p: Vec::new(),
        dx: Vec::new(),
    })
}

impl PyStateDerivative {
    /// The inputs: `r` as given, zeros for `None`.
    fn read_inputs(&mut self, r: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        match r {
            Some(r) => read_vector(r, &mut self.r),
            None => {
                self.r.clear();
                self.r.resize(self.rhs.layout().n_inputs(), 0.0);
                Ok(())
            }
        }
    }
    /// Parameters from a dict (by name) or an array (every value, in `parameters` order).
    fn apply_parameters(&mut self, p: &Bound<'_, PyAny>) -> PyResult<()> {
        if let Ok(d) = p.cast::<PyDict>() {
            for (k, v) in d.iter() {
                let name: String = k.extract()?;
                self.params.set(name.as_str(), v.extract::<f64>()?).map_err(to_py)?;
            }
            return Ok(());
        }
        let mut values = std::mem::take(&mut self.p);
        read_vector(p, &mut values)?;
        let symbols = self.rhs.layout().parameter_symbols().to_vec();
        let res = if values.len() != symbols.len() {
            Err(symdyn::Error::LengthMismatch { what: "parameters", expected: symbols.len(), got: values.len() })
        } else {
            symbols.iter().zip(&values).try_for_each(|(s, v)| self.params.set(s, *v))
        };
        self.p = values;
        res.map_err(to_py)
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
        PyArray1::from_slice(py, self.params.values())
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

    /// Sets parameters: a dict by name (the others kept), or an array of every value in order.
    fn set_parameters(&mut self, p: &Bound<'_, PyAny>) -> PyResult<()> {
        self.apply_parameters(p)
    }

    /// `x'` at time `t`, state `x`, inputs `r` (zeros when `None`) and parameters `p` (those in force
    /// when `None`; a dict or an array sets them).
    #[pyo3(signature = (t, x, r = None, p = None))]
    fn rhs<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        x: &Bound<'py, PyAny>,
        r: Option<&Bound<'py, PyAny>>,
        p: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        if let Some(p) = p {
            self.apply_parameters(p)?;
        }
        read_vector(x, &mut self.x)?;
        self.read_inputs(r)?;
        self.dx.resize(self.rhs.layout().n_states(), 0.0);
        self.rhs.eval(&mut self.ws, t, &self.x, &self.r, &self.params, &mut self.dx).map_err(to_py)?;
        Ok(PyArray1::from_slice(py, &self.dx))
    }

    /// `x'` of `m` states at once: `x` an `m x n_states` array, `r` `m x n_inputs` (zeros when
    /// `None`), `t` one time for all or `m` times; returns `m x n_states`. One call into the batched
    /// evaluator, no Python loop.
    #[pyo3(signature = (t, x, r = None))]
    fn rhs_batch<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        x: &Bound<'py, PyAny>,
        r: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let l = self.rhs.layout();
        let (nx, nr) = (l.n_states(), l.n_inputs());
        let (m, cols) = read_matrix(x, &mut self.x)?;
        if cols != nx && m > 0 {
            return Err(to_py(symdyn::Error::LengthMismatch { what: "batch state columns", expected: nx, got: cols }));
        }
        let mut times = Vec::new();
        match t.extract::<f64>() {
            Ok(t) => times.resize(m, t),
            Err(_) => read_vector(t, &mut times)?,
        }
        match r {
            Some(r) => {
                read_matrix(r, &mut self.r)?;
            }
            None => {
                self.r.clear();
                self.r.resize(m * nr, 0.0);
            }
        }
        if self.batch.is_none() {
            self.batch = Some(self.rhs.batch_workspace());
        }
        let ws = self.batch.as_mut().expect("made above");
        let mut dx = vec![0.0; m * nx];
        self.rhs.eval_batch(ws, &times, &self.x, &self.r, &self.params, &mut dx).map_err(to_py)?;
        Ok(Array2::from_shape_vec((m, nx), dx).expect("m x n values").into_pyarray(py))
    }

    /// `M` and `f` of `M u' = f` at a state (`M` as a 2-d array).
    #[pyo3(signature = (x, r = None, t = 0.0))]
    fn mass_matrix_and_forcing<'py>(
        &mut self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        r: Option<&Bound<'py, PyAny>>,
        t: f64,
    ) -> PyResult<Pair<'py, PyArray2<f64>, PyArray1<f64>>> {
        read_vector(x, &mut self.x)?;
        self.read_inputs(r)?;
        let (m, f, _) = self.rhs.mass_matrix_and_forcing(t, &self.x, &self.r, &self.params).map_err(to_py)?;
        let n = f.len();
        let m = Array2::from_shape_vec((n, n), m).expect("n x n values").into_pyarray(py);
        Ok((m, PyArray1::from_vec(py, f)))
    }

    /// `A` and `B` about `x` with inputs `r`, exact (dual numbers); in the independent states of a
    /// constrained system, whose `x` is made consistent first.
    #[pyo3(signature = (x, r = None, t = 0.0))]
    fn linearize<'py>(
        &mut self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        r: Option<&Bound<'py, PyAny>>,
        t: f64,
    ) -> PyResult<Pair<'py, PyArray2<f64>, PyArray2<f64>>> {
        read_vector(x, &mut self.x)?;
        self.read_inputs(r)?;
        let lin = self.rhs.linearize(t, &self.x, &self.r, &self.params).map_err(to_py)?;
        Ok((matrix(py, &lin.a), matrix(py, &lin.b)))
    }

    /// A state on the constraints from a guess (its independent states kept).
    #[pyo3(signature = (x, t = 0.0))]
    fn make_consistent<'py>(
        &mut self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        t: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        read_vector(x, &mut self.x)?;
        let y = self.rhs.make_consistent(t, &self.x, &self.params).map_err(to_py)?;
        Ok(PyArray1::from_vec(py, y))
    }

    /// The bicycle's upright straight run at speed `v` (a consistent state).
    fn upright<'py>(&mut self, py: Python<'py>, v: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let Some(b) = &self.bicycle else {
            return Err(to_py(symdyn::Error::InvalidOption { what: "upright: only the bicycle has it".into() }));
        };
        let x = b.upright(v, &self.params).map_err(to_py)?;
        let y = self.rhs.make_consistent(0.0, &x, &self.params).map_err(to_py)?;
        Ok(PyArray1::from_vec(py, y))
    }

    /// Simulates from `x0` to `t_end` with the inputs held at `r`: `method="rk4"` (fixed step `h`) or
    /// `"dopri"` (Dormand-Prince, tolerances `rtol`, `atol`), recording every `every`-th step. A
    /// constrained state is projected back onto its constraints after each step. Returns `(t, x,
    /// names)`: the times, an array of states (one row per sample) and the states' names.
    #[pyo3(signature = (x0, t_end, h = 1e-3, method = "rk4", r = None, every = 1, rtol = 1e-9, atol = 1e-9))]
    #[allow(clippy::too_many_arguments)]
    fn simulate<'py>(
        &mut self,
        py: Python<'py>,
        x0: &Bound<'py, PyAny>,
        t_end: f64,
        h: f64,
        method: &str,
        r: Option<&Bound<'py, PyAny>>,
        every: usize,
        rtol: f64,
        atol: f64,
    ) -> PyResult<Run<'py>> {
        read_vector(x0, &mut self.x)?;
        self.read_inputs(r)?;
        let inputs = self.r.clone();
        if inputs.len() != self.rhs.layout().n_inputs() {
            return Err(to_py(symdyn::Error::LengthMismatch {
                what: "inputs",
                expected: self.rhs.layout().n_inputs(),
                got: inputs.len(),
            }));
        }
        let mut sys =
            MechanicalSystem::new(&self.rhs, &self.params).with_inputs(move |_t, _x, r| r.copy_from_slice(&inputs));
        let output = Output::every(every.max(1));
        let run = match method {
            "rk4" => {
                if !(h.is_finite() && h > 0.0 && t_end.is_finite() && t_end > 0.0) {
                    return Err(to_py(symdyn::Error::InvalidOption {
                        what: format!("rk4 with h = {h} to t_end = {t_end}"),
                    }));
                }
                let steps = (t_end / h).round() as usize;
                ExplicitRk::rk4().integrate(&mut sys, 0.0, &self.x, FixedSteps::new(h, steps), &output, &mut [])
            }
            "dopri" => DormandPrince::new(rtol, atol).integrate(&mut sys, 0.0, &self.x, t_end, &output, &mut []),
            other => {
                return Err(to_py(symdyn::Error::InvalidOption { what: format!("method `{other}` (rk4 or dopri)") }));
            }
        };
        let traj = run.map_err(|f| SimulationError::new_err(f.to_string()))?;
        let n = self.rhs.layout().n_states();
        let k = traj.len();
        let mut values = Vec::with_capacity(k * n);
        for (_, x) in traj.samples() {
            values.extend_from_slice(x);
        }
        let xs = Array2::from_shape_vec((k, n), values).expect("k x n values").into_pyarray(py);
        Ok((PyArray1::from_slice(py, traj.times()), xs, traj.state_names().to_vec()))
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
        let mut v = Vec::new();
        let (rows, cols) = read_matrix(o, &mut v)?;
        Ok(DMatrix::from_row_slice(rows, cols, &v))
    };
    let l = symdyn::numeric::lqr(&m(a)?, &m(b)?, &m(q)?, &m(r)?).map_err(to_py)?;
    Ok(matrix(py, &l.k))
}

/// Registers the class and functions on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyStateDerivative>()?;
    m.add_function(wrap_pyfunction!(compile, m)?)?;
    m.add_function(wrap_pyfunction!(lqr, m)?)?;
    Ok(())
}
