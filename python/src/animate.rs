//! `symdyn.animate(compiled, t, x)`: the model of a compiled state derivative drawn along a run, as
//! the self-contained page `symdyn::viz` writes.

use crate::compiled::{PyStateDerivative, read_matrix, read_vector};
use crate::errors::to_py;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use symdyn::integrate::Trajectory;
use symdyn::viz::{Page, Scene, page};

/// The page (HTML text) of `compiled`'s model along the run `t` (n times), `x` (n x states), with the
/// inputs `r` (n x inputs, or none: zeros), at most `max_frames` samples shown; the scene is the one
/// the model gives (links, mass centres, ellipsoids of inertia, axes, a grid).
#[pyfunction]
#[pyo3(signature = (compiled, t, x, r = None, title = "symdyn", max_frames = 1001))]
pub fn animate(
    py: Python<'_>,
    compiled: &PyStateDerivative,
    t: &Bound<'_, PyAny>,
    x: &Bound<'_, PyAny>,
    r: Option<&Bound<'_, PyAny>>,
    title: &str,
    max_frames: usize,
) -> PyResult<String> {
    let model = compiled.model.clone().ok_or_else(|| {
        PyValueError::new_err("this compiled object has no model to draw (it was unpickled): compile the model again")
    })?;
    let layout = compiled.eom_layout();
    let ns = layout.0.len();
    let times = read_vector(t, "t", None)?;
    let (xs, rows, _) = read_matrix(x, "x", Some(ns))?;
    if rows != times.len() {
        return Err(crate::errors::length_error(format!("{} times but {rows} states", times.len())));
    }
    let nr = layout.1;
    let inputs = match r {
        Some(r) => {
            let (v, rr, _) = read_matrix(r, "r", Some(nr))?;
            if rr != times.len() {
                return Err(crate::errors::length_error(format!("{} times but {rr} input rows", times.len())));
            }
            v
        }
        None => vec![0.0; nr * times.len()],
    };
    let mut traj = Trajectory::new(layout.0.clone());
    for (i, ti) in times.iter().enumerate() {
        traj.push(*ti, &xs[i * ns..(i + 1) * ns]).map_err(to_py)?;
    }
    let params = compiled.current();
    let eom = compiled.eom.clone();
    let options = Page { title: title.to_string(), max_frames, ..Page::default() };
    py.detach(|| {
        let scene = Scene::from_model(&model)?;
        // The inputs at a sample, by its time (samples are in time order).
        let lookup = |ti: f64, _x: &[f64]| -> Vec<f64> {
            let i = times.partition_point(|s| *s < ti).min(times.len().saturating_sub(1));
            inputs[i * nr..(i + 1) * nr].to_vec()
        };
        page(&eom, &scene, &traj, &params, &lookup, &options).map(|w| w.html)
    })
    .map_err(to_py)
}
