//! The crate's built-in models, with their default parameters: what `symdyn.models` returns.

use crate::errors::to_py;
use pyo3::prelude::*;
use symdyn::dynamics::Model as RustModel;
use symdyn::symbolic::Bindings;

/// A mechanical model (frames, points, bodies, loads) with default parameter values; derive and
/// compile it with `symdyn.compile(model, method="kane")`.
#[pyclass(module = "symdyn._symdyn", name = "Model", frozen)]
pub struct Model {
    pub(crate) name: String,
    pub(crate) model: RustModel,
    pub(crate) defaults: Bindings,
    /// The bicycle, for its consistent upright states.
    pub(crate) bicycle: Option<symdyn::models::Bicycle>,
}

#[pymethods]
impl Model {
    /// The model's name.
    #[getter]
    fn name(&self) -> &str {
        &self.name
    }
    fn __repr__(&self) -> String {
        format!("<symdyn Model {}>", self.name)
    }
}

/// The chapter's inverted pendulum on a cart.
#[pyfunction]
pub fn cart_pole() -> Model {
    let m = symdyn::models::cart_pole();
    Model { name: "cart_pole".into(), defaults: m.parameters(), model: m.model, bicycle: None }
}

/// The n-link pendulum on a cart (`n >= 1`).
#[pyfunction]
pub fn n_pendulum_cart(n: usize) -> PyResult<Model> {
    if n == 0 {
        return Err(to_py(symdyn::Error::InvalidOption { what: "n_pendulum_cart needs n >= 1 links".into() }));
    }
    let m = symdyn::models::n_pendulum_cart(n);
    Ok(Model { name: format!("n_pendulum_cart({n})"), defaults: m.parameters(), model: m.model, bicycle: None })
}

/// The Whipple bicycle with the benchmark's parameters (a constrained system).
#[pyfunction]
pub fn bicycle() -> Model {
    let b = symdyn::models::bicycle();
    Model { name: "bicycle".into(), defaults: b.benchmark(), model: b.model.clone(), bicycle: Some(b) }
}

/// The four-bar linkage (a closed loop).
#[pyfunction]
pub fn four_bar() -> Model {
    let m = symdyn::models::four_bar();
    Model { name: "four_bar".into(), defaults: m.parameters(), model: m.model, bicycle: None }
}

/// Registers the model functions on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Model>()?;
    m.add_function(wrap_pyfunction!(cart_pole, m)?)?;
    m.add_function(wrap_pyfunction!(n_pendulum_cart, m)?)?;
    m.add_function(wrap_pyfunction!(bicycle, m)?)?;
    m.add_function(wrap_pyfunction!(four_bar, m)?)?;
    Ok(())
}
