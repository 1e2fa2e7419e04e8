//! `symdyn.animate(compiled, t, x)`: the model of a compiled state derivative drawn along a run, as
//! the self-contained page `symdyn::viz` writes.

use crate::compiled::{PyStateDerivative, read_matrix, read_vector};
use crate::errors::to_py;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use symdyn::dynamics::{Body, Model};
use symdyn::integrate::Trajectory;
use symdyn::viz::{Color, Geometry, Page, Scene, Shape, page};

/// Three numbers from `spec[key]`, or `default`.
fn triple(spec: &Bound<'_, PyDict>, key: &str, default: Option<[f64; 3]>) -> PyResult<[f64; 3]> {
    match spec.get_item(key)? {
        Some(v) => {
            let v: Vec<f64> =
                v.extract().map_err(|_| PyValueError::new_err(format!("shape `{key}` must be three numbers")))?;
            <[f64; 3]>::try_from(v).map_err(|_| PyValueError::new_err(format!("shape `{key}` must be three numbers")))
        }
        None => default.ok_or_else(|| PyValueError::new_err(format!("a shape of this kind needs `{key}`"))),
    }
}

fn number(spec: &Bound<'_, PyDict>, key: &str) -> PyResult<f64> {
    spec.get_item(key)?
        .ok_or_else(|| PyValueError::new_err(format!("a shape of this kind needs `{key}`")))?
        .extract()
        .map_err(|_| PyValueError::new_err(format!("shape `{key}` must be a number")))
}

/// One shape from its dictionary: `body` (a body's name: the shape is fixed in its frame at its mass
/// centre), `kind` (`box`, `sphere`, `ellipsoid`, `cylinder`, `capsule`, `mesh`) with its sizes, and
/// optionally `offset`, `axis` (the shape's z along it), `color` and `opacity`.
fn shape_of(model: &Model, spec: &Bound<'_, PyDict>, k: usize) -> PyResult<Shape> {
    let text = |key: &str| -> PyResult<String> {
        spec.get_item(key)?
            .ok_or_else(|| PyValueError::new_err(format!("shape {k} has no `{key}`")))?
            .extract()
            .map_err(|_| PyValueError::new_err(format!("shape {k}: `{key}` must be a string")))
    };
    let known = [
        "body",
        "kind",
        "size",
        "radius",
        "length",
        "semi_axes",
        "path",
        "scale",
        "offset",
        "axis",
        "color",
        "opacity",
        "name",
    ];
    for key in spec.keys() {
        let key: String = key.extract()?;
        if !known.contains(&key.as_str()) {
            return Err(PyValueError::new_err(format!("shape {k}: unknown key `{key}` (known: {})", known.join(", "))));
        }
    }
    let body_name = text("body")?;
    let body = model.body(&body_name).ok_or_else(|| {
        let names: Vec<&str> = model.bodies().iter().map(|b| b.name()).collect();
        PyValueError::new_err(format!("shape {k}: no body is named `{body_name}` (bodies: {})", names.join(", ")))
    })?;
    let frame = match body {
        Body::Rigid(rb) => rb.frame.clone(),
        Body::Particle(_) => model.newtonian().clone(),
    };
    let kind = text("kind")?;
    let geometry = match kind.as_str() {
        "box" => Geometry::Box { size: triple(spec, "size", None)? },
        "sphere" => Geometry::Sphere { radius: number(spec, "radius")? },
        "ellipsoid" => Geometry::Ellipsoid { semi_axes: triple(spec, "semi_axes", None)? },
        "cylinder" => Geometry::Cylinder { radius: number(spec, "radius")?, length: number(spec, "length")? },
        "capsule" => Geometry::Capsule { radius: number(spec, "radius")?, length: number(spec, "length")? },
        "mesh" => Geometry::Mesh { path: text("path")?.into(), scale: triple(spec, "scale", Some([1.0; 3]))? },
        other => {
            return Err(PyValueError::new_err(format!(
                "shape {k}: kind `{other}` is not one of box, sphere, ellipsoid, cylinder, capsule, mesh"
            )));
        }
    };
    let name = match spec.get_item("name")? {
        Some(n) => n.extract::<String>()?,
        None => format!("{body_name} {kind} {}", k + 1),
    };
    let mut shape =
        Shape::new(name, body.mass_center(), &frame, geometry).offset(triple(spec, "offset", Some([0.0; 3]))?);
    if spec.get_item("axis")?.is_some() {
        shape = shape.along(triple(spec, "axis", None)?);
    }
    if spec.get_item("color")?.is_some() {
        let [r, g, b] = triple(spec, "color", None)?;
        shape = shape.color(Color(r as f32, g as f32, b as f32));
    }
    if spec.get_item("opacity")?.is_some() {
        shape = shape.opacity(number(spec, "opacity")? as f32);
    }
    Ok(shape)
}

/// The page (HTML text) of `compiled`'s model along the run `t` (n times), `x` (n x states), with the
/// inputs `r` (n x inputs, or none: zeros; plotted beside the states), at most `max_frames` samples
/// shown; the scene is the one the model gives (links, mass centres, ellipsoids of inertia, axes, a
/// grid) with `shapes` (dictionaries, see `shape_of`) added, x-y plots `xy` (pairs of column names),
/// and a camera that follows the body, shape or trail named `follow`.
#[pyfunction]
#[pyo3(signature = (compiled, t, x, r = None, title = "symdyn", max_frames = 1001, shapes = None, xy = None, follow = None, hide = None))]
#[allow(clippy::too_many_arguments)]
pub fn animate(
    py: Python<'_>,
    compiled: &PyStateDerivative,
    t: &Bound<'_, PyAny>,
    x: &Bound<'_, PyAny>,
    r: Option<&Bound<'_, PyAny>>,
    title: &str,
    max_frames: usize,
    shapes: Option<Vec<Bound<'_, PyDict>>>,
    xy: Option<Vec<(String, String)>>,
    follow: Option<String>,
    hide: Option<Vec<String>>,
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
    // The inputs as columns (plotted), and the units the model declares.
    let (input_names, input_units) = (compiled.input_names(), compiled.input_units());
    for (j, name) in input_names.iter().enumerate() {
        traj.add_column(name, (0..times.len()).map(|i| inputs[i * nr + j]).collect()).map_err(to_py)?;
    }
    for (name, unit) in layout.0.iter().zip(compiled.state_units()).chain(input_names.iter().zip(input_units)) {
        if let Some(u) = unit {
            traj.set_unit(name, &u).map_err(to_py)?;
        }
    }
    let extra: Vec<Shape> = match &shapes {
        Some(list) => list.iter().enumerate().map(|(k, d)| shape_of(&model, d, k)).collect::<PyResult<_>>()?,
        None => Vec::new(),
    };
    let params = compiled.current();
    let eom = compiled.eom.clone();
    let options =
        Page { title: title.to_string(), max_frames, xy_plots: xy.unwrap_or_default(), follow, ..Page::default() };
    py.detach(|| {
        let mut scene = Scene::from_model(&model)?;
        for name in hide.iter().flatten() {
            scene.hide_defaults_of(name);
        }
        for shape in extra {
            scene.add(shape);
        }
        // The inputs at a sample, by its time (samples are in time order).
        let lookup = |ti: f64, _x: &[f64]| -> Vec<f64> {
            let i = times.partition_point(|s| *s < ti).min(times.len().saturating_sub(1));
            inputs[i * nr..(i + 1) * nr].to_vec()
        };
        page(&eom, &scene, &traj, &params, &lookup, &options).map(|w| w.html)
    })
    .map_err(to_py)
}
