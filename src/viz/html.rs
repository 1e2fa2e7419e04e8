//! The self-contained page: the scene's description and its posed samples (as base64 floats) written
//! into one HTML file with the viewer, so that it opens offline in any current browser.

use super::mesh::Mesh;
use super::poses::{PoseTape, display_samples};
use super::scene::{Geometry, Scene};
use crate::Error;
use crate::dynamics::Eom;
use crate::integrate::Trajectory;
use crate::numeric::Parameters;
use base64::Engine as _;
use std::fmt::Write as _;

const VIEWER: &str = include_str!("viewer.js");

/// How a page is written: its title, how many samples it shows at most, and which columns it plots.
#[derive(Clone, Debug)]
pub struct Page {
    /// The page's title.
    pub title: String,
    /// At most this many samples are posed and drawn (evenly spaced, the ends kept); the CSV keeps
    /// every sample.
    pub max_frames: usize,
    /// The columns plotted against time under the scene (states and added columns by name); all
    /// when `None`. Axes carry the columns' units ([`Trajectory::label`]).
    pub plots: Option<Vec<String>>,
    /// Columns plotted against one another, `(x, y)` each, beside the time plots: a point's path
    /// (drawn with equal scales when both columns have the same unit) or a phase portrait. A dot
    /// follows the playhead along each.
    pub xy_plots: Vec<(String, String)>,
    /// A camera that follows: the name of a body (its mass centre), a shape or a trail, which the
    /// camera's target moves with (orbit, pan and zoom stay the user's). The view is framed on the
    /// mechanism about that point instead of on the whole run, so a vehicle that travels far stays
    /// large on screen. `None`: the camera stays put, framing the whole run.
    pub follow: Option<String>,
}

impl Default for Page {
    fn default() -> Page {
        Page { title: "symdyn".into(), max_frames: 1_001, plots: None, xy_plots: Vec::new(), follow: None }
    }
}

/// The camera the page opens with, as the writer chose it (the page orbits from there): for a test
/// or a report to project a point as the page shows it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Where the eye is, in the ground frame.
    pub eye: [f64; 3],
    /// The point looked at.
    pub target: [f64; 3],
    /// Up on the screen.
    pub up: [f64; 3],
    /// The vertical field of view in degrees.
    pub fov_deg: f64,
}

impl Camera {
    /// Where `p` (ground frame) falls on a `width x height` canvas, in pixels from its top left, as
    /// the page's perspective draws it; `None` behind the eye.
    pub fn project(&self, p: [f64; 3], width: f64, height: f64) -> Option<[f64; 2]> {
        let f = unit(sub(self.target, self.eye));
        let s = unit(cross(f, self.up));
        let u = cross(s, f);
        let d = sub(p, self.eye);
        let (xc, yc, zc) = (dot(d, s), dot(d, u), dot(d, f));
        if zc <= 0.0 {
            return None;
        }
        let t = 1.0 / (self.fov_deg.to_radians() / 2.0).tan();
        let aspect = width / height;
        let (xn, yn) = (t / aspect * xc / zc, t * yc / zc);
        Some([(xn + 1.0) / 2.0 * width, (1.0 - yn) / 2.0 * height])
    }
}

/// A written page: its text, and the camera it opens with.
#[derive(Clone, Debug)]
pub struct Written {
    /// The HTML.
    pub html: String,
    /// The opening camera.
    pub camera: Camera,
    /// The samples of the trajectory posed (indices into it).
    pub samples: Vec<usize>,
    /// How far a following camera ([`Page::follow`]) has moved at each posed sample (zero without
    /// one).
    pub camera_shift: Vec<[f64; 3]>,
}

impl Written {
    /// The camera as the page shows posed sample `k` (of [`Written::samples`]) before the user moves
    /// it: the opening camera, moved with the followed point.
    pub fn camera_at(&self, k: usize) -> Camera {
        let d = self.camera_shift.get(k).copied().unwrap_or([0.0; 3]);
        let add = |a: [f64; 3]| [a[0] + d[0], a[1] + d[1], a[2] + d[2]];
        Camera { eye: add(self.camera.eye), target: add(self.camera.target), ..self.camera }
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}
fn unit(a: [f64; 3]) -> [f64; 3] {
    let l = dot(a, a).sqrt();
    if l > 0.0 { [a[0] / l, a[1] / l, a[2] / l] } else { a }
}

/// A JSON string literal, safe inside a `<script>` element.
fn js_str(s: &str) -> String {
    let mut o = String::with_capacity(s.len() + 2);
    o.push('"');
    for c in s.chars() {
        match c {
            '"' => o.push_str("\\\""),
            '\\' => o.push_str("\\\\"),
            '<' => o.push_str("\\u003c"),
            '>' => o.push_str("\\u003e"),
            '&' => o.push_str("\\u0026"),
            c if (c as u32) < 0x20 => {
                let _ = write!(o, "\\u{:04x}", c as u32);
            }
            c => o.push(c),
        }
    }
    o.push('"');
    o
}

/// A finite number as JSON (the page draws nothing non-finite: refused before this).
fn num(v: f64) -> String {
    if v.is_finite() { format!("{v}") } else { "0".into() }
}

fn nums(v: &[f64]) -> String {
    let mut o = String::from("[");
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            o.push(',');
        }
        o.push_str(&num(*x));
    }
    o.push(']');
    o
}

fn rows_first(r: &[[f64; 3]; 3]) -> String {
    nums(&[r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2]])
}

fn color(c: super::scene::Color) -> String {
    nums(&[c.0 as f64, c.1 as f64, c.2 as f64])
}

/// A round step near `span / count` (1, 2 or 5 times a power of ten).
fn nice_step(span: f64, count: f64) -> f64 {
    let raw = (span / count).max(1e-12);
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].iter().map(|k| k * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag)
}

/// The page for `scene` along `traj`: every pose evaluated from one compiled tape per sample, at the
/// samples [`Page::max_frames`] allows. `inputs(t, x)` gives the inputs at a sample (the inputs of the
/// run, for tensions and poses that depend on them).
///
/// # Errors
/// [`Error::Scene`] when the trajectory's states are not the model's or a pose is not finite; errors
/// of compiling the poses (frames or points not connected to the ground); [`Error::Io`] reading a
/// mesh.
pub fn page(
    eom: &Eom,
    scene: &Scene,
    traj: &Trajectory,
    p: &Parameters,
    inputs: &dyn Fn(f64, &[f64]) -> Vec<f64>,
    options: &Page,
) -> Result<Written, Error> {
    let tape = PoseTape::new(eom, scene)?;
    let names = tape.outputs.layout().state_names();
    if traj.state_names() != names.as_slice() {
        return Err(Error::Scene {
            problem: format!("the trajectory's states {:?} are not the model's {:?}", traj.state_names(), names),
        });
    }
    if traj.is_empty() {
        return Err(Error::Scene { problem: "the trajectory has no samples".into() });
    }
    let samples = display_samples(traj.len(), options.max_frames.max(2));
    let data = tape.eval(traj, &samples, p, inputs)?;
    let width = tape.outputs.len();
    if let Some(k) = data.iter().position(|v| !v.is_finite()) {
        let name = &tape.outputs.names()[k % width.max(1)];
        let t = traj.times()[samples[k / width.max(1)]];
        return Err(Error::Scene { problem: format!("`{name}` is not finite at t = {t}") });
    }
    let row = |i: usize| &data[i * width..(i + 1) * width];
    let first = row(0);

    // The followed point's slot, if any.
    let follow: Option<usize> = match &options.follow {
        None => None,
        Some(name) => {
            let found = scene
                .markers
                .iter()
                .zip(&tape.markers)
                .map(|((n, _, _), s)| (n.as_str(), s.start))
                .chain(scene.shapes.iter().zip(&tape.shapes).map(|(sh, s)| (sh.name.as_str(), s.start)))
                .chain(scene.trails.iter().zip(&tape.trails).map(|(tr, s)| (tr.name.as_str(), s.start)))
                .find(|(n, _)| n == name);
            match found {
                Some((_, slot)) => Some(slot),
                None => {
                    let mut known: Vec<&str> = scene.markers.iter().map(|m| m.0.as_str()).collect();
                    known.extend(scene.shapes.iter().map(|s| s.name.as_str()));
                    known.extend(scene.trails.iter().map(|t| t.name.as_str()));
                    return Err(Error::Scene {
                        problem: format!(
                            "the camera cannot follow `{name}`: no body, shape or trail has that name (known: {})",
                            known.join(", ")
                        ),
                    });
                }
            }
        }
    };
    let at = |i: usize, slot: usize| -> [f64; 3] { [row(i)[slot], row(i)[slot + 1], row(i)[slot + 2]] };
    let camera_shift: Vec<[f64; 3]> =
        (0..samples.len()).map(|i| follow.map_or([0.0; 3], |f| sub(at(i, f), at(0, f)))).collect();

    // The extent of what moves, for the camera, the grid and the sizes of marks: about the followed
    // point when there is one (so the mechanism fills the view), else in the ground; and the extent
    // of the whole run, for the grid.
    // Following, what stays put (the ground's axes, fixed points) is left out of the framing: it
    // would stretch the view over the whole run again.
    let moves = |slot: usize| {
        follow.is_none() || (1..samples.len()).any(|i| (0..3).any(|k| row(i)[slot + k] != row(0)[slot + k]))
    };
    let mut moving = vec![false; width];
    {
        let slots = tape.shapes.iter().chain(&tape.frames).chain(&tape.markers).chain(&tape.trails);
        let ends = tape.lines.iter().flat_map(|(a, b, _)| [a, b]);
        for s in slots.chain(ends).chain(tape.ellipsoids.iter().map(|(s, _, _)| s)) {
            moving[s.start] = moves(s.start);
        }
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let (mut run_lo, mut run_hi) = (lo, hi);
    let mut grow = |p: &[f64], shift: [f64; 3]| {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k] - shift[k]);
            hi[k] = hi[k].max(p[k] - shift[k]);
            run_lo[k] = run_lo[k].min(p[k]);
            run_hi[k] = run_hi[k].max(p[k]);
        }
    };
    for i in 0..samples.len() {
        let (r, d) = (row(i), camera_shift[i]);
        // A trail counts by its head, where its point is at each sample.
        let slots = tape.shapes.iter().chain(&tape.frames).chain(&tape.markers).chain(&tape.trails);
        let ends = tape.lines.iter().flat_map(|(a, b, _)| [a, b]);
        for s in slots.chain(ends).chain(tape.ellipsoids.iter().map(|(s, _, _)| s)) {
            if moving[s.start] {
                grow(&r[s.start..s.start + 3], d);
            }
        }
    }
    if follow.is_none() {
        grow(&[0.0, 0.0, 0.0], [0.0; 3]);
    }
    let diag = dot(sub(hi, lo), sub(hi, lo)).sqrt().max(0.1);
    let centre = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0, (lo[2] + hi[2]) / 2.0];

    // Up is against gravity; without gravity, the ground's z.
    let up = match tape.gravity {
        Some(g) if first[g.start..g.start + 3].iter().any(|v| *v != 0.0) => {
            unit([-first[g.start], -first[g.start + 1], -first[g.start + 2]])
        }
        _ => [0.0, 0.0, 1.0],
    };
    // Look across the direction the motion spans least (a planar mechanism is seen face on), turned a
    // little for depth.
    let extent = sub(hi, lo);
    let axes = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let horizontal: Vec<[f64; 3]> = axes.iter().copied().filter(|a| dot(*a, up).abs() < 0.9).collect();
    let view = horizontal
        .iter()
        .copied()
        .min_by(|a, b| dot(extent, *a).abs().total_cmp(&dot(extent, *b).abs()))
        .unwrap_or([1.0, 0.0, 0.0]);
    let side = unit(cross(up, view));
    let (az, el) = (20f64.to_radians(), 15f64.to_radians());
    let dir = unit([
        (view[0] * az.cos() + side[0] * az.sin()) * el.cos() + up[0] * el.sin(),
        (view[1] * az.cos() + side[1] * az.sin()) * el.cos() + up[1] * el.sin(),
        (view[2] * az.cos() + side[2] * az.sin()) * el.cos() + up[2] * el.sin(),
    ]);
    let fov_deg: f64 = 40.0;
    let dist = 0.6 * diag / (fov_deg.to_radians() / 2.0).tan();
    let eye = [centre[0] + dir[0] * dist, centre[1] + dir[1] * dist, centre[2] + dir[2] * dist];
    let camera = Camera { eye, target: centre, up, fov_deg };
    let forward_hint = unit(sub(centre, eye));

    // A grid on the ground plane through the origin, covering the motion and a margin.
    let mut grid = Vec::new();
    if scene.grid {
        let e1 = unit(sub(view, [up[0] * dot(view, up), up[1] * dot(view, up), up[2] * dot(view, up)]));
        let e2 = cross(up, e1);
        let step = nice_step(diag, 8.0);
        // About the whole run's centre, reaching past the mechanism wherever it went (at most 400
        // lines a side).
        let run_centre = [(run_lo[0] + run_hi[0]) / 2.0, (run_lo[1] + run_hi[1]) / 2.0, (run_lo[2] + run_hi[2]) / 2.0];
        let run_diag = dot(sub(run_hi, run_lo), sub(run_hi, run_lo)).sqrt().max(diag);
        let step = step.max(nice_step(run_diag, 400.0));
        let reach = ((0.5 * run_diag + 0.25 * diag) / step).ceil() * step;
        let c1 = (dot(run_centre, e1) / step).round() * step;
        let c2 = (dot(run_centre, e2) / step).round() * step;
        let k = (reach / step) as i64;
        for i in -k..=k {
            let a = c1 + i as f64 * step;
            let b = c2 + i as f64 * step;
            // Each line in 16 pieces: a long line that passes behind the eye (a camera riding
            // along) was dropped whole by the software renderer's clipping.
            for (p, q) in [([a, c2 - reach], [a, c2 + reach]), ([c1 - reach, b], [c1 + reach, b])] {
                for j in 0..16 {
                    for f in [j as f64 / 16.0, (j + 1) as f64 / 16.0] {
                        let (u, v) = (p[0] + (q[0] - p[0]) * f, p[1] + (q[1] - p[1]) * f);
                        grid.extend_from_slice(&[e1[0] * u + e2[0] * v, e1[1] * u + e2[1] * v, e1[2] * u + e2[2] * v]);
                    }
                }
            }
        }
    }

    // Ellipsoids of equal inertia from the first sample's inertia and mass.
    let mut ellipsoids = String::from("[");
    let mut first_e = true;
    for ((slot, inertia, mass), (_, c)) in tape.ellipsoids.iter().zip(&scene.ellipsoids) {
        let m = first[mass.start];
        let i = &first[inertia.start..inertia.start + 9];
        if m.is_nan() || m <= 0.0 {
            continue;
        }
        let mat = nalgebra::Matrix3::from_row_slice(i);
        let eig = nalgebra::SymmetricEigen::new((mat + mat.transpose()) * 0.5);
        let l = eig.eigenvalues;
        let mut semi = [0.0; 3];
        for k in 0..3 {
            let s2 = 5.0 / (2.0 * m) * (l[(k + 1) % 3] + l[(k + 2) % 3] - l[k]);
            semi[k] = s2.max(0.0).sqrt();
        }
        let biggest = semi.iter().copied().fold(0.0, f64::max);
        if biggest.is_nan() || biggest <= 0.0 {
            continue;
        }
        for s in &mut semi {
            *s = s.max(0.04 * biggest);
        }
        let v = eig.eigenvectors;
        let rot =
            [[v[(0, 0)], v[(0, 1)], v[(0, 2)]], [v[(1, 0)], v[(1, 1)], v[(1, 2)]], [v[(2, 0)], v[(2, 1)], v[(2, 2)]]];
        if !first_e {
            ellipsoids.push(',');
        }
        first_e = false;
        let _ = write!(
            ellipsoids,
            "{{\"slot\":{},\"semi_axes\":{},\"rotation\":{},\"color\":{}}}",
            slot.start,
            nums(&semi),
            rows_first(&rot),
            color(*c)
        );
    }
    ellipsoids.push(']');

    // Shapes (and the meshes they read).
    let mut meshes: Vec<Mesh> = Vec::new();
    let mut shapes = String::from("[");
    for (k, (s, slot)) in scene.shapes.iter().zip(&tape.shapes).enumerate() {
        if k > 0 {
            shapes.push(',');
        }
        let geo = match &s.geometry {
            Geometry::Box { size } => format!("\"kind\":\"box\",\"size\":{}", nums(size)),
            Geometry::Sphere { radius } => format!("\"kind\":\"sphere\",\"radius\":{}", num(*radius)),
            Geometry::Ellipsoid { semi_axes } => format!("\"kind\":\"ellipsoid\",\"semi_axes\":{}", nums(semi_axes)),
            Geometry::Cylinder { radius, length } => {
                format!("\"kind\":\"cylinder\",\"radius\":{},\"length\":{}", num(*radius), num(*length))
            }
            Geometry::Capsule { radius, length } => {
                format!("\"kind\":\"capsule\",\"radius\":{},\"length\":{}", num(*radius), num(*length))
            }
            Geometry::Mesh { path, scale } => {
                meshes.push(Mesh::read(path)?);
                format!("\"kind\":\"mesh\",\"mesh\":{},\"scale\":{}", meshes.len() - 1, nums(scale))
            }
        };
        let _ = write!(
            shapes,
            "{{\"name\":{},{geo},\"slot\":{},\"offset\":{},\"rotation\":{},\"color\":{},\"opacity\":{}}}",
            js_str(&s.name),
            slot.start,
            nums(&s.offset),
            rows_first(&s.rotation),
            color(s.color),
            num(s.opacity as f64)
        );
    }
    shapes.push(']');
    let mut mesh_json = String::from("[");
    for (k, m) in meshes.iter().enumerate() {
        if k > 0 {
            mesh_json.push(',');
        }
        let pos: Vec<f64> = m.positions.iter().map(|v| *v as f64).collect();
        let nrm: Vec<f64> = m.normals.iter().map(|v| *v as f64).collect();
        let _ = write!(mesh_json, "{{\"positions\":{},\"normals\":{}}}", nums(&pos), nums(&nrm));
    }
    mesh_json.push(']');

    let mut tension_scale = 0.0f64;
    let mut lines = String::from("[");
    for (k, (l, (a, b, t))) in scene.lines.iter().zip(&tape.lines).enumerate() {
        if k > 0 {
            lines.push(',');
        }
        if let Some(t) = t {
            for i in 0..samples.len() {
                tension_scale = tension_scale.max(row(i)[t.start].abs());
            }
        }
        let _ = write!(
            lines,
            "{{\"name\":{},\"from\":{},\"to\":{},\"tension\":{},\"color\":{},\"link\":{}}}",
            js_str(&l.name),
            a.start,
            b.start,
            t.map_or("null".to_string(), |t| t.start.to_string()),
            color(l.color),
            l.link
        );
    }
    lines.push(']');
    let list = |items: Vec<String>| format!("[{}]", items.join(","));
    let trails = list(
        scene
            .trails
            .iter()
            .zip(&tape.trails)
            .map(|(t, s)| format!("{{\"name\":{},\"slot\":{},\"color\":{}}}", js_str(&t.name), s.start, color(t.color)))
            .collect(),
    );
    let frames = list(
        scene
            .frames
            .iter()
            .zip(&tape.frames)
            .map(|((name, _, _), s)| format!("{{\"name\":{},\"slot\":{}}}", js_str(name), s.start))
            .collect(),
    );
    let markers = list(
        scene
            .markers
            .iter()
            .zip(&tape.markers)
            .map(|((name, _, c), s)| {
                format!("{{\"name\":{},\"slot\":{},\"color\":{}}}", js_str(name), s.start, color(*c))
            })
            .collect(),
    );

    // The plots: the chosen columns at the posed samples.
    let wanted: Vec<String> = match &options.plots {
        Some(v) => v.clone(),
        None => traj.column_names().into_iter().filter(|c| c != "t").collect(),
    };
    let mut plots = Vec::new();
    for name in &wanted {
        let col = traj.column(name)?;
        let vals: Vec<f64> = samples.iter().map(|&i| col[i]).collect();
        plots.push(format!("{{\"label\":{},\"values\":{}}}", js_str(&traj.label(name)), nums(&vals)));
    }
    let mut xy = Vec::new();
    for (xn, yn) in &options.xy_plots {
        let (xc, yc) = (traj.column(xn)?, traj.column(yn)?);
        let pick = |c: &[f64]| samples.iter().map(|&i| c[i]).collect::<Vec<f64>>();
        let equal = traj.unit(xn).is_some() && traj.unit(xn) == traj.unit(yn);
        xy.push(format!(
            "{{\"x_label\":{},\"y_label\":{},\"x\":{},\"y\":{},\"equal\":{equal}}}",
            js_str(&traj.label(xn)),
            js_str(&traj.label(yn)),
            nums(&pick(&xc)),
            nums(&pick(&yc))
        ));
    }
    let times: Vec<f64> = samples.iter().map(|&i| traj.times()[i]).collect();

    let header = format!(
        "{{\"title\":{},\"width\":{width},\"times\":{},\"shapes\":{shapes},\"meshes\":{mesh_json},\"ellipsoids\":{ellipsoids},\
\"lines\":{lines},\"trails\":{trails},\"frames\":{frames},\"markers\":{markers},\"grid\":{},\
\"camera\":{{\"eye\":{},\"target\":{},\"up\":{},\"fov_deg\":{},\"forward_hint\":{}}},\
\"axis_length\":{},\"marker_radius\":{},\"link_radius\":{},\"tension_scale\":{},\"plots\":[{}],\"xy\":[{}],\"follow\":{}}}",
        js_str(&options.title),
        nums(&times),
        if scene.grid { nums(&grid) } else { "null".into() },
        nums(&eye),
        nums(&centre),
        nums(&up),
        num(fov_deg),
        nums(&forward_hint),
        num(0.12 * diag),
        num(0.02 * diag),
        num(0.01 * diag),
        num(if tension_scale > 0.0 { tension_scale } else { 1.0 }),
        plots.join(","),
        xy.join(","),
        follow.map_or("null".to_string(), |f| f.to_string())
    );
    let floats: Vec<u8> = data.iter().flat_map(|v| (*v as f32).to_le_bytes()).collect();
    let b64 = base64::engine::general_purpose::STANDARD.encode(&floats);
    let title = options.title.replace('&', "&amp;").replace('<', "&lt;");
    let plot_height = 70 * plots.len().clamp(1, 8);
    let xy_height = if xy.is_empty() { 0 } else { 280 };
    let html = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{title}</title>\n<style>\
body{{margin:0;font:13px sans-serif;background:#fafafa;color:#222}}\
#symdyn-view{{width:100%;height:62vh;display:block;background:#f7f7f9;cursor:grab}}\
#symdyn-bar{{display:flex;gap:8px;align-items:center;padding:6px 10px;border-top:1px solid #ddd;border-bottom:1px solid #ddd}}\
#symdyn-slider{{flex:1}}#symdyn-plots{{width:100%;height:{plot_height}px;display:block}}\
#symdyn-xy{{width:100%;height:{xy_height}px;display:block}}h1{{font-size:14px;margin:6px 10px}}\
body.symdyn-view-only{{overflow:hidden}}body.symdyn-view-only h1,body.symdyn-view-only #symdyn-bar,body.symdyn-view-only #symdyn-plots,body.symdyn-view-only #symdyn-xy{{display:none}}\
body.symdyn-view-only #symdyn-view{{position:fixed;left:0;top:0;width:100vw;height:100vh}}\
</style></head>\n<body><h1>{title}</h1><canvas id=\"symdyn-view\"></canvas>\
<div id=\"symdyn-bar\"><button id=\"symdyn-play\">play</button><input id=\"symdyn-slider\" type=\"range\">\
<span id=\"symdyn-time\"></span><label>speed <select id=\"symdyn-speed\"><option>0.25</option><option>0.5</option>\
<option selected>1</option><option>2</option><option>4</option></select></label><span id=\"symdyn-status\"></span></div>\
<canvas id=\"symdyn-plots\"></canvas><canvas id=\"symdyn-xy\"></canvas>\n<script type=\"application/json\" id=\"symdyn-scene\">{header}</script>\n\
<script type=\"text/plain\" id=\"symdyn-data\">{b64}</script>\n<script>{VIEWER}</script>\n</body></html>\n"
    );
    Ok(Written { html, camera, samples, camera_shift })
}

/// Writes [`page`] to `path` and returns what was written.
///
/// # Errors
/// As for [`page`]; [`Error::Io`] when the file cannot be written.
pub fn write_html(
    path: &std::path::Path,
    eom: &Eom,
    scene: &Scene,
    traj: &Trajectory,
    p: &Parameters,
    inputs: &dyn Fn(f64, &[f64]) -> Vec<f64>,
    options: &Page,
) -> Result<Written, Error> {
    let w = page(eom, scene, traj, p, inputs, options)?;
    std::fs::write(path, &w.html).map_err(|e| Error::Io { reason: format!("{}: {e}", path.display()) })?;
    Ok(w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_string_cannot_close_its_script() {
        assert_eq!(js_str("a\"b</script>"), "\"a\\\"b\\u003c/script\\u003e\"");
        assert_eq!(js_str("\n"), "\"\\u000a\"");
    }

    #[test]
    fn the_camera_projects_its_target_to_the_centre_and_up_to_above_it() {
        let c = Camera { eye: [0.0, -5.0, 0.0], target: [0.0, 0.0, 0.0], up: [0.0, 0.0, 1.0], fov_deg: 40.0 };
        let p = c.project([0.0, 0.0, 0.0], 800.0, 600.0).unwrap();
        assert!((p[0] - 400.0).abs() < 1e-9 && (p[1] - 300.0).abs() < 1e-9);
        let q = c.project([0.0, 0.0, 1.0], 800.0, 600.0).unwrap();
        assert!(q[1] < 300.0 && (q[0] - 400.0).abs() < 1e-9);
        // Screen right is the view direction crossed with up.
        let r = c.project([1.0, 0.0, 0.0], 800.0, 600.0).unwrap();
        assert!(r[0] > 400.0);
        assert!(c.project([0.0, -6.0, 0.0], 800.0, 600.0).is_none());
    }

    #[test]
    fn nice_steps_are_one_two_five() {
        assert_eq!(nice_step(10.0, 10.0), 1.0);
        assert_eq!(nice_step(13.0, 8.0), 2.0);
        assert_eq!(nice_step(0.3, 8.0), 0.05);
    }
}
