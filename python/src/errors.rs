//! `symdyn::Error` as Python exceptions: one hierarchy under `SymdynError`, the message the Rust error
//! prints, and its kind (the Rust variant's name) as the `kind` attribute.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use symdyn::Error;

create_exception!(_symdyn, SymdynError, PyException, "Any error symdyn reports; `kind` names it.");
create_exception!(_symdyn, LengthError, SymdynError, "An array of the wrong length or shape.");
create_exception!(_symdyn, NonFiniteError, SymdynError, "A NaN or infinite state, input, time or result.");
create_exception!(
    _symdyn,
    SingularError,
    SymdynError,
    "A singular or ill-conditioned mass matrix, or constraints that no longer determine the dependent speeds."
);
create_exception!(
    _symdyn,
    ParameterError,
    SymdynError,
    "A parameter missing, unknown, ambiguous or of another layout."
);
create_exception!(
    _symdyn,
    ConvergenceError,
    SymdynError,
    "An iteration that did not converge (a projection, a search)."
);
create_exception!(_symdyn, SimulationError, SymdynError, "A simulation that failed: where, and why.");

/// The Rust variant's name, from its `Debug` form (`LengthMismatch { .. }` -> `LengthMismatch`).
fn kind(e: &Error) -> String {
    let d = format!("{e:?}");
    d.split(|c: char| !c.is_alphanumeric() && c != '_').next().unwrap_or("Error").to_string()
}

/// The exception for `e`, with its message; `InBatch` takes the class of the error it wraps.
pub fn to_py(e: Error) -> PyErr {
    let msg = e.to_string();
    let kind = kind(&e);
    let class = |e: &Error| -> fn(String) -> PyErr {
        match e {
            Error::LengthMismatch { .. } => LengthError::new_err,
            Error::NonFinite { .. }
            | Error::NonFiniteState { .. }
            | Error::NonFiniteValue { .. }
            | Error::NonFiniteParameter { .. } => NonFiniteError::new_err,
            Error::SingularMassMatrix { .. }
            | Error::IllConditioned { .. }
            | Error::ConstraintSingular { .. }
            | Error::Singular { .. } => SingularError::new_err,
            Error::MissingParameter { .. }
            | Error::UnknownParameter { .. }
            | Error::AmbiguousName { .. }
            | Error::LayoutMismatch => ParameterError::new_err,
            Error::InconsistentConstraints { .. } | Error::NoConvergence { .. } => ConvergenceError::new_err,
            _ => SymdynError::new_err,
        }
    };
    let make = match &e {
        Error::InBatch { source, .. } => class(source),
        other => class(other),
    };
    let err = make(msg);
    Python::attach(|py| {
        let _ = err.value(py).setattr("kind", kind);
    });
    err
}

/// A `LengthError` for an array of the Python layer's own checks (a shape, a count of times), its
/// `kind` that of the Rust error it stands for.
pub fn length_error(message: String) -> PyErr {
    let err = LengthError::new_err(message);
    Python::attach(|py| {
        let _ = err.value(py).setattr("kind", "LengthMismatch");
    });
    err
}

/// Registers the exception classes on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SymdynError", py.get_type::<SymdynError>())?;
    m.add("LengthError", py.get_type::<LengthError>())?;
    m.add("NonFiniteError", py.get_type::<NonFiniteError>())?;
    m.add("SingularError", py.get_type::<SingularError>())?;
    m.add("ParameterError", py.get_type::<ParameterError>())?;
    m.add("ConvergenceError", py.get_type::<ConvergenceError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    Ok(())
}
