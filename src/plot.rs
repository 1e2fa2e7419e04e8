//! Plots of trajectories (cargo feature `plot`): chosen columns over time, one panel each, axes
//! labelled with the columns' names, as SVG or PNG. Pure Rust: plotters with its SVG and bitmap back-ends
//! and an embedded DejaVu Sans, so no system font or C library is needed.

use crate::Error;
use crate::integrate::Trajectory;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        // The font is compiled in; registering it can only fail on a corrupt build.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular());
    });
}

/// The largest magnitude an axis reaches.
const AXIS_LIMIT: f64 = 1e300;

/// A tick label with as many digits as the axis's span needs: fixed notation for ordinary ranges,
/// scientific where the span is tiny or the values huge (the cart-pole's energy panel, spanning
/// 1e-9, was labelled only "0.0" and "-0.0"); never a negative zero.
fn tick_label(v: f64, span: f64, magnitude: f64) -> String {
    let span = if span > 0.0 && span.is_finite() { span } else { 1.0 };
    if v == 0.0 || v.abs() < 1e-12 * span {
        return "0".into();
    }
    let text = if magnitude >= 1e5 || span < 1e-3 {
        // Enough significant digits to tell ticks apart across the span.
        let digits = ((magnitude / span).log10().ceil() as i64 + 1).clamp(1, 8) as usize;
        format!("{v:.digits$e}")
    } else {
        let decimals = ((-span.log10()).ceil() as i64 + 1).clamp(0, 8) as usize;
        format!("{v:.decimals$}")
    };
    if text.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') { "0".into() } else { text }
}

fn plot_error(e: impl std::fmt::Display) -> Error {
    Error::Io { reason: format!("plotting: {e}") }
}

/// Plots `columns` of `traj` against `t`, one panel per column, into `path` (`.svg` or `.png`, by its
/// extension), with `title` on top.
///
/// ```
/// use symdyn::integrate::{ExplicitRk, FixedSteps, FnSystem, Output};
/// let mut sys = FnSystem::new(2, |_t, x: &[f64], dx: &mut [f64]| { dx[0] = x[1]; dx[1] = -x[0]; Ok(()) })
///     .with_names(&["x", "x'"]);
/// let traj = ExplicitRk::rk4().integrate(&mut sys, 0.0, &[1.0, 0.0], FixedSteps::new(0.01, 700), &Output::every(1), &mut []).unwrap();
/// let path = std::env::temp_dir().join("symdyn_doc_oscillator.svg");
/// symdyn::plot::plot_columns(&traj, &["x", "x'"], &path, "harmonic oscillator")?;
/// assert!(std::fs::read_to_string(&path)?.contains("<svg"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// [`Error::UnknownName`] for a column the trajectory does not have; [`Error::InvalidOption`] for an
/// extension other than `svg` or `png`, no columns, or an empty trajectory; [`Error::NonFiniteValue`]
/// for a time that is NaN or infinite; [`Error::Io`] when drawing or writing fails. Values that are
/// not finite are left out of the curves; values beyond ±1e300 are drawn clipped to that range.
pub fn plot_columns(traj: &Trajectory, columns: &[&str], path: &Path, title: &str) -> Result<(), Error> {
    if columns.is_empty() || traj.is_empty() {
        return Err(Error::InvalidOption { what: "a plot needs at least one column and one sample".into() });
    }
    // A NaN time tripped an assertion inside plotters and an infinite one made it loop for ever.
    if let Some(i) = traj.times().iter().position(|t| !t.is_finite()) {
        return Err(Error::NonFiniteValue { what: "plotted time", index: i, value: traj.times()[i] });
    }
    let data: Vec<Vec<f64>> = columns.iter().map(|c| traj.column(c)).collect::<Result<_, _>>()?;
    register_font();
    let size = (1000, 260 * columns.len() as u32 + 60);
    match path.extension().and_then(|e| e.to_str()) {
        Some("svg") => draw(SVGBackend::new(path, size).into_drawing_area(), traj, columns, &data, title),
        Some("png") => draw(BitMapBackend::new(path, size).into_drawing_area(), traj, columns, &data, title),
        other => Err(Error::InvalidOption { what: format!("plot file extension {other:?}: use .svg or .png") }),
    }
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    traj: &Trajectory,
    columns: &[&str],
    data: &[Vec<f64>],
    title: &str,
) -> Result<(), Error>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(plot_error)?;
    let root = root.titled(title, ("sans-serif", 24)).map_err(plot_error)?;
    let panels = root.split_evenly((columns.len(), 1));
    let t = traj.times();
    let (t0, t1) = (t[0], t[t.len() - 1]);
    let t1 = if t1 > t0 { t1 } else { t0 + 1.0 };
    let colors = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
    for (k, (panel, name)) in panels.iter().zip(columns).enumerate() {
        let ys = &data[k];
        let (mut lo, mut hi) = ys
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
        if !lo.is_finite() {
            (lo, hi) = (-1.0, 1.0);
        }
        // The axis stays well inside the doubles (at 1e308 its span overflowed and plotters' tick
        // search never returned); the pad is computed without forming `hi - lo`.
        let (lo, hi) = (lo.clamp(-AXIS_LIMIT, AXIS_LIMIT), hi.clamp(-AXIS_LIMIT, AXIS_LIMIT));
        let pad = if hi > lo { 0.05 * hi - 0.05 * lo } else { 0.5 * lo.abs().max(f64::MIN_POSITIVE.sqrt()) };
        let (y0, y1) = (lo - pad, hi + pad);
        let mut chart = ChartBuilder::on(panel)
            .margin(10)
            .margin_right(40)
            .x_label_area_size(40)
            .y_label_area_size(90)
            .build_cartesian_2d(t0..t1, y0..y1)
            .map_err(plot_error)?;
        let (xspan, yspan) = (t1 - t0, y1 - y0);
        chart
            .configure_mesh()
            .x_desc("t")
            .y_desc(*name)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 18))
            .x_label_formatter(&|v: &f64| tick_label(*v, xspan, t0.abs().max(t1.abs())))
            .y_label_formatter(&|v: &f64| tick_label(*v, yspan, y0.abs().max(y1.abs())))
            .draw()
            .map_err(plot_error)?;
        let color = colors[k % colors.len()];
        let points = t.iter().zip(ys).filter(|(_, b)| b.is_finite()).map(|(a, b)| (*a, b.clamp(y0, y1)));
        chart.draw_series(LineSeries::new(points, color.stroke_width(2))).map_err(plot_error)?;
    }
    root.present().map_err(plot_error)?;
    Ok(())
}
