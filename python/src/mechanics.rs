//! Models described from Python (what `symdyn.mechanics.KanesMethod` gathers from the user's frames,
//! points, bodies and loads) built into symdyn's `Model`, and their equations of motion derived.

use crate::errors::to_py;
use crate::expr::PyExpr;
use crate::kinematics::{PyFrame, expr, vector};
use crate::models::Model;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyList, PyTuple};
use std::collections::HashMap;
use symdyn::dynamics::{
    Body, Gravity, Load, ModelBuilder, generalized_active_forces, generalized_effective_forces, kane, lagrange,
};
use symdyn::kinematics::{Dyadic, Mat3, Point};
use symdyn::symbolic::{Bindings, Expr, Symbol};

/// The symbol of a leaf expression (`what` names the list it came from, for the error).
fn symbol_of(e: &PyExpr, what: &str) -> PyResult<Symbol> {
    match e.e.as_symbol() {
        Some((s, 0)) => Ok(s.clone()),
        _ => Err(PyValueError::new_err(format!("{what}: `{}` is not a symbol", e.e))),
    }
}

fn symbols(list: &[PyRef<'_, PyExpr>], what: &str) -> PyResult<Vec<Symbol>> {
    list.iter().map(|e| symbol_of(e, what)).collect()
}

fn exprs(list: &[PyRef<'_, PyExpr>]) -> Vec<Expr> {
    list.iter().map(|e| e.e.clone()).collect()
}

/// A dyadic from `(frame_a, frame_b, [9 entries row by row])` terms.
fn dyadic(terms: &Bound<'_, PyAny>) -> PyResult<Dyadic> {
    let mut d = Dyadic::zero();
    for item in terms.try_iter()? {
        let item = item?;
        let t = item.cast::<PyTuple>()?;
        let fa = t.get_item(0)?;
        let fb = t.get_item(1)?;
        let entries: Vec<Bound<'_, PyAny>> = t.get_item(2)?.extract()?;
        if entries.len() != 9 {
            return Err(PyValueError::new_err("a dyadic term has nine entries"));
        }
        let e = entries.iter().map(expr).collect::<PyResult<Vec<Expr>>>()?;
        let m = Mat3::from_row_iterator(e);
        d = &d + &Dyadic::new(&fa.cast::<PyFrame>()?.get().f, &fb.cast::<PyFrame>()?.get().f, m);
    }
    Ok(d)
}

/// The model's points by key, made in the order given: `("fixed", key, name)` (at rest in N),
/// `("located", key, name, parent_key, offset)` (at `offset` from a point made before, its velocity
/// following from the parent's), `("velocity", key, name, velocity)` (the velocity in N given).
/// Located chains let Kane's method take the tree form, whose equations grow far slower with the
/// number of bodies than those from given velocities.
fn make_points(n: &symdyn::kinematics::Frame, list: &Bound<'_, PyList>) -> PyResult<HashMap<u64, Point>> {
    let mut made: HashMap<u64, Point> = HashMap::new();
    for item in list.iter() {
        let t = item.cast::<PyTuple>()?;
        let tag: String = t.get_item(0)?.extract()?;
        let key: u64 = t.get_item(1)?.extract()?;
        let name: String = t.get_item(2)?.extract()?;
        let p = match tag.as_str() {
            "fixed" => Point::fixed_in(name, n),
            "located" => {
                let parent: u64 = t.get_item(3)?.extract()?;
                let parent = made.get(&parent).ok_or_else(|| {
                    PyValueError::new_err(format!("point `{name}` is located from a point not made yet"))
                })?;
                parent.locate(name, vector(&t.get_item(4)?)?)
            }
            "velocity" => Point::builder(name).velocity(n, vector(&t.get_item(3)?)?).build(),
            other => return Err(PyValueError::new_err(format!("unknown point kind `{other}`"))),
        };
        made.insert(key, p);
    }
    Ok(made)
}

fn point_of(points: &HashMap<u64, Point>, key: u64) -> PyResult<Point> {
    points.get(&key).cloned().ok_or_else(|| PyValueError::new_err(format!("no point with key {key}")))
}

/// Builds a model: `points` as [`make_points`] takes them; `bodies` are `("particle", name,
/// point_key, mass)` or `("rigid", name, point_key, mass, frame, inertia)` (inertia about the mass
/// center as dyadic terms); `loads` are `("force", point_key, force)` or `("torque", frame, torque)`. `qdot` are the kinematic
/// differential equations solved for the coordinate rates, in the speeds. `values` give parameters'
/// numbers (for `compile`).
#[pyfunction]
#[pyo3(signature = (newtonian, coordinates, speeds, qdot, points, bodies, loads, inputs, configuration,
    dependent_coordinates, velocity, dependent_speeds, auxiliary, values))]
#[allow(clippy::too_many_arguments)]
pub fn build_model(
    newtonian: &PyFrame,
    coordinates: Vec<PyRef<'_, PyExpr>>,
    speeds: Vec<PyRef<'_, PyExpr>>,
    qdot: Vec<PyRef<'_, PyExpr>>,
    points: &Bound<'_, PyList>,
    bodies: &Bound<'_, PyList>,
    loads: &Bound<'_, PyList>,
    inputs: Vec<PyRef<'_, PyExpr>>,
    configuration: Vec<PyRef<'_, PyExpr>>,
    dependent_coordinates: Vec<PyRef<'_, PyExpr>>,
    velocity: Vec<PyRef<'_, PyExpr>>,
    dependent_speeds: Vec<PyRef<'_, PyExpr>>,
    auxiliary: Vec<PyRef<'_, PyExpr>>,
    values: Vec<(PyRef<'_, PyExpr>, f64)>,
) -> PyResult<Model> {
    let n = &newtonian.f;
    let points = make_points(n, points)?;
    let mut b = ModelBuilder::new(n)
        .coordinates(&symbols(&coordinates, "coordinates")?)
        .kinematic_equations(&symbols(&speeds, "speeds")?, &exprs(&qdot))
        .inputs(&symbols(&inputs, "inputs")?);
    for item in bodies.iter() {
        let t = item.cast::<PyTuple>()?;
        let tag: String = t.get_item(0)?.extract()?;
        let name: String = t.get_item(1)?.extract()?;
        let p = point_of(&points, t.get_item(2)?.extract()?)?;
        let mass = expr(&t.get_item(3)?)?;
        b = match tag.as_str() {
            "particle" => b.body(Body::particle(name, &p, mass)),
            "rigid" => {
                let frame = t.get_item(4)?;
                let frame = &frame.cast::<PyFrame>()?.get().f;
                b.body(Body::rigid(name, frame, &p, mass, dyadic(&t.get_item(5)?)?))
            }
            other => return Err(PyValueError::new_err(format!("unknown body kind `{other}`"))),
        };
    }
    for item in loads.iter() {
        let t = item.cast::<PyTuple>()?;
        let tag: String = t.get_item(0)?.extract()?;
        b = match tag.as_str() {
            "force" => {
                let p = point_of(&points, t.get_item(1)?.extract()?)?;
                b.load(Load::force(&p, vector(&t.get_item(2)?)?))
            }
            "torque" => {
                let frame = t.get_item(1)?;
                b.load(Load::torque(&frame.cast::<PyFrame>()?.get().f, vector(&t.get_item(2)?)?))
            }
            other => return Err(PyValueError::new_err(format!("unknown load kind `{other}`"))),
        };
    }
    if !configuration.is_empty() || !dependent_coordinates.is_empty() {
        b = b
            .configuration_constraints(&exprs(&configuration))
            .dependent_coordinates(&symbols(&dependent_coordinates, "dependent coordinates")?);
    }
    if !velocity.is_empty() {
        b = b.velocity_constraints(&exprs(&velocity));
    }
    if !dependent_speeds.is_empty() {
        b = b.dependent_speeds(&exprs(&dependent_speeds));
    }
    if !auxiliary.is_empty() {
        b = b.auxiliary_speeds(&symbols(&auxiliary, "auxiliary speeds")?);
    }
    let model = b.build().map_err(to_py)?;
    let mut defaults = Bindings::new();
    for (s, v) in &values {
        defaults.set(&symbol_of(s, "parameter values")?, *v);
    }
    Ok(Model { name: "user model".into(), model, defaults, bicycle: None })
}

/// `model` with its parameter values set to `values` (replacing any), each a constant of the model:
/// a name the equations do not hold (`"lenght"`) is refused, not ignored. `π` may always be given.
#[pyfunction]
pub fn with_values(model: &Model, values: Vec<(PyRef<'_, PyExpr>, f64)>) -> PyResult<Model> {
    let constants = model.model.constants();
    let mut defaults = Bindings::new();
    for (s, v) in &values {
        let sym = symbol_of(s, "parameter values")?;
        if sym.name() != "π" && !constants.contains(&sym) {
            let known: Vec<String> = constants.iter().map(|c| c.name().to_string()).filter(|n| n != "π").collect();
            return Err(to_py(symdyn::Error::UnknownParameter {
                name: sym.name().to_string(),
                known: known.join(", "),
            }));
        }
        defaults.set(&sym, *v);
    }
    Ok(Model { name: model.name.clone(), model: model.model.clone(), defaults, bicycle: None })
}

type Rows = Vec<Vec<PyExpr>>;
type Derived = (Rows, Vec<PyExpr>, Vec<PyExpr>, Option<(Rows, Vec<PyExpr>, Vec<PyExpr>, Vec<usize>)>);

/// A model's equations of motion in all its speeds, `(M, f, auxiliary, constraints)`: `M` as rows,
/// `auxiliary` the equations of the auxiliary speeds (the non-contributing forces they bring into
/// evidence), `constraints` for a constrained model `(A, b, a, dependent)`: the velocity constraints
/// `A u + b = 0`, their derivatives `A u' + a = 0`, and the indices of the dependent speeds.
#[pyfunction]
#[pyo3(signature = (model, method = "kane"))]
pub fn derive(py: Python<'_>, model: &Model, method: &str) -> PyResult<Derived> {
    if !matches!(method, "kane" | "lagrange") {
        return Err(PyValueError::new_err(format!("method `{method}` (kane or lagrange)")));
    }
    // The derivation runs with the GIL released, as every long call does.
    let eom = py
        .detach(|| if method == "kane" { kane(&model.model) } else { lagrange(&model.model, Gravity::Potential) })
        .map_err(to_py)?;
    let rows = |m: &nalgebra::DMatrix<Expr>| -> Vec<Vec<PyExpr>> {
        (0..m.nrows()).map(|i| (0..m.ncols()).map(|j| PyExpr { e: m[(i, j)].clone() }).collect()).collect()
    };
    let list = |v: &[Expr]| -> Vec<PyExpr> { v.iter().map(|e| PyExpr { e: e.clone() }).collect() };
    let f = list(eom.forcing().as_slice());
    let aux = list(eom.auxiliary_equations());
    let cons = eom
        .constraints()
        .map(|c| (rows(c.matrix()), list(c.bias()), list(c.acceleration_bias()), c.dependent_speeds().to_vec()));
    Ok((rows(eom.mass_matrix()), f, aux, cons))
}

/// `(fr, fr_eff)`: the generalized active forces and the generalized effective forces (`sum m a . v_r`
/// and its rotational part), one per speed then one per auxiliary speed.
#[pyfunction]
pub fn generalized_forces(model: &Model) -> PyResult<(Vec<PyExpr>, Vec<PyExpr>)> {
    let list = |v: Vec<Expr>| -> Vec<PyExpr> { v.into_iter().map(|e| PyExpr { e }).collect() };
    Ok((
        list(generalized_active_forces(&model.model).map_err(to_py)?),
        list(generalized_effective_forces(&model.model).map_err(to_py)?),
    ))
}

/// Registers the functions on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(build_model, m)?)?;
    m.add_function(wrap_pyfunction!(with_values, m)?)?;
    m.add_function(wrap_pyfunction!(derive, m)?)?;
    m.add_function(wrap_pyfunction!(generalized_forces, m)?)?;
    Ok(())
}
