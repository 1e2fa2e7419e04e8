//! The `symdyn` Python package's native module (`symdyn._symdyn`): the crate's models, compiled state
//! derivatives on numpy arrays, simulation, linearization, LQR and code generation, and its errors as
//! Python exceptions. The Python side (`pysrc/symdyn`) re-exports it.

mod animate;
mod compiled;
mod errors;
mod expr;
mod kinematics;
mod mechanics;
mod models;
mod simulate;

use pyo3::prelude::*;

#[pymodule]
fn _symdyn(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    models::register(m)?;
    compiled::register(m)?;
    expr::register(m)?;
    kinematics::register(m)?;
    mechanics::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
