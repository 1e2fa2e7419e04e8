//! Plots of trajectories (cargo feature `plot`): chosen columns over time, one panel each
//! ([`plot_columns`]), or one column against another (a point's path, a phase portrait:
//! [`plot_xy`]), axes labelled with the columns' names and units, as SVG or PNG. Pure Rust: plotters with its SVG and bitmap back-ends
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

/// An axis's range over the finite values, padded by 5 %: `(-1, 1)` when none is finite. The axis
/// stays well inside the doubles (at 1e308 its span overflowed and plotters' tick search never
/// returned); the pad is computed without forming `hi - lo`.
fn axis_range(values: &[f64]) -> (f64, f64) {
    let (mut lo, mut hi) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| (a.min(*v), b.max(*v)));
    if !lo.is_finite() {
        (lo, hi) = (-1.0, 1.0);
    }
    let (lo, hi) = (lo.clamp(-AXIS_LIMIT, AXIS_LIMIT), hi.clamp(-AXIS_LIMIT, AXIS_LIMIT));
    // A constant column gets a range about its value (about zero, a unit either way: an input that is
    // zero throughout was drawn on an axis 1e-154 wide).
    let pad = if hi > lo {
        0.05 * hi - 0.05 * lo
    } else if lo == 0.0 {
        1.0
    } else {
        0.5 * lo.abs()
    };
    (lo - pad, hi + pad)
}

/// Widens the shorter of two ranges about its centre so that one unit is as long on both axes of a
/// panel `width` by `height` pixels (a path is drawn undistorted).
fn equal_aspect(x: (f64, f64), y: (f64, f64), width: f64, height: f64) -> ((f64, f64), (f64, f64)) {
    let (sx, sy) = ((x.1 - x.0) / width, (y.1 - y.0) / height);
    if !(sx.is_finite() && sy.is_finite()) || sx <= 0.0 || sy <= 0.0 {
        return (x, y);
    }
    let widen = |r: (f64, f64), to: f64| {
        let (c, h) = (0.5 * r.0 + 0.5 * r.1, 0.5 * to);
        (c - h, c + h)
    };
    if sx < sy { (widen(x, sy * width), y) } else { (x, widen(y, sx * height)) }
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

/// Plots column against column of `traj` into `path` (`.svg` or `.png`), one square panel per pair
/// `(x, y)`, side by side: a point's path (`("tip x", "tip y")`, drawn with equal scales when the two
/// columns have the same unit) or a phase portrait (`("theta", "theta'")`). The start is marked with a
/// ring and the end with a dot.
///
/// ```
/// use symdyn::integrate::{ExplicitRk, FixedSteps, FnSystem, Output};
/// let mut sys = FnSystem::new(2, |_t, x: &[f64], dx: &mut [f64]| { dx[0] = x[1]; dx[1] = -x[0] - 0.2 * x[1]; Ok(()) })
///     .with_names(&["x", "x'"]);
/// let traj = ExplicitRk::rk4().integrate(&mut sys, 0.0, &[1.0, 0.0], FixedSteps::new(0.01, 2000), &Output::every(1), &mut []).unwrap();
/// let path = std::env::temp_dir().join("symdyn_doc_phase.svg");
/// symdyn::plot::plot_xy(&traj, &[("x", "x'")], &path, "damped oscillator, phase portrait")?;
/// assert!(std::fs::read_to_string(&path)?.contains("phase portrait"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
///
/// # Errors
/// As for [`plot_columns`]: unknown columns, no pairs, an empty trajectory, a bad extension, drawing
/// or writing failures. Samples where either value is not finite are left out.
pub fn plot_xy(traj: &Trajectory, pairs: &[(&str, &str)], path: &Path, title: &str) -> Result<(), Error> {
    if pairs.is_empty() || traj.is_empty() {
        return Err(Error::InvalidOption {
            what: "an x-y plot needs at least one pair of columns and one sample".into(),
        });
    }
    let data: Vec<(Vec<f64>, Vec<f64>)> =
        pairs.iter().map(|(x, y)| Ok((traj.column(x)?, traj.column(y)?))).collect::<Result<_, Error>>()?;
    register_font();
    let size = (520 * pairs.len() as u32, 560);
    match path.extension().and_then(|e| e.to_str()) {
        Some("svg") => draw_xy(SVGBackend::new(path, size).into_drawing_area(), traj, pairs, &data, title),
        Some("png") => draw_xy(BitMapBackend::new(path, size).into_drawing_area(), traj, pairs, &data, title),
        other => Err(Error::InvalidOption { what: format!("plot file extension {other:?}: use .svg or .png") }),
    }
}

fn draw_xy<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    traj: &Trajectory,
    pairs: &[(&str, &str)],
    data: &[(Vec<f64>, Vec<f64>)],
    title: &str,
) -> Result<(), Error>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(plot_error)?;
    let root = root.titled(title, ("sans-serif", 24)).map_err(plot_error)?;
    let panels = root.split_evenly((1, pairs.len()));
    let colors = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
    for (k, (panel, (xname, yname))) in panels.iter().zip(pairs).enumerate() {
        let (xs, ys) = &data[k];
        let keep: Vec<(f64, f64)> =
            xs.iter().zip(ys).filter(|(a, b)| a.is_finite() && b.is_finite()).map(|(a, b)| (*a, *b)).collect();
        let (kx, ky): (Vec<f64>, Vec<f64>) = keep.iter().copied().unzip();
        let (mut xr, mut yr) = (axis_range(&kx), axis_range(&ky));
        let (label_x, label_y) = (80.0, 45.0);
        if traj.unit(xname).is_some() && traj.unit(xname) == traj.unit(yname) {
            let (w, h) = panel.dim_in_pixel();
            let (w, h) = (w as f64 - label_x - 30.0, h as f64 - label_y - 20.0);
            (xr, yr) = equal_aspect(xr, yr, w.max(1.0), h.max(1.0));
        }
        let mut chart = ChartBuilder::on(panel)
            .margin(10)
            .margin_right(20)
            .x_label_area_size(label_y as u32)
            .y_label_area_size(label_x as u32)
            .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
            .map_err(plot_error)?;
        let (xspan, yspan) = (xr.1 - xr.0, yr.1 - yr.0);
        chart
            .configure_mesh()
            .x_desc(traj.label(xname))
            .y_desc(traj.label(yname))
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 18))
            .x_label_formatter(&|v: &f64| tick_label(*v, xspan, xr.0.abs().max(xr.1.abs())))
            .y_label_formatter(&|v: &f64| tick_label(*v, yspan, yr.0.abs().max(yr.1.abs())))
            .draw()
            .map_err(plot_error)?;
        let color = colors[k % colors.len()];
        let clip = |(a, b): (f64, f64)| (a.clamp(xr.0, xr.1), b.clamp(yr.0, yr.1));
        chart
            .draw_series(LineSeries::new(keep.iter().copied().map(clip), color.stroke_width(2)))
            .map_err(plot_error)?;
        if let (Some(first), Some(last)) = (keep.first(), keep.last()) {
            chart.draw_series([Circle::new(clip(*first), 6, BLACK.stroke_width(2))]).map_err(plot_error)?;
            chart.draw_series([Circle::new(clip(*last), 5, BLACK.filled())]).map_err(plot_error)?;
        }
    }
    root.present().map_err(plot_error)?;
    Ok(())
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
        let (y0, y1) = axis_range(ys);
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
            .x_desc(traj.label("t"))
            .y_desc(traj.label(name))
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The ticks a chart puts on an axis from `lo` to `hi`: multiples of the smallest step of the form
    /// 1, 2 or 5 times a power of ten that gives at most ten of them (plotters' rule, written out).
    fn ticks(lo: f64, hi: f64) -> Vec<f64> {
        let raw = (hi - lo) / 10.0;
        let p = 10f64.powf(raw.log10().floor());
        let step = [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * p).find(|s| *s >= raw).unwrap_or(10.0 * p);
        let first = (lo / step).ceil() as i64;
        let last = (hi / step).floor() as i64;
        (first..=last).map(|k| k as f64 * step).collect()
    }

    proptest! {
        /// Distinct ticks get distinct labels, at any centre and span up to eight significant digits
        /// of difference, and no label is a signed or padded zero.
        #[test]
        fn tick_labels_are_distinct(centre in -1e6f64..1e6, span_exp in -9f64..6.0, flip in any::<bool>()) {
            let span = 10f64.powf(span_exp);
            let centre = if flip { centre * 10f64.powf(-span_exp.abs()) } else { centre };
            prop_assume!(centre.abs().max(span) / span < 1e6);
            let (lo, hi) = (centre - 0.5 * span, centre + 0.5 * span);
            let magnitude = lo.abs().max(hi.abs());
            let labels: Vec<String> = ticks(lo, hi).iter().map(|v| tick_label(*v, hi - lo, magnitude)).collect();
            let mut unique = labels.clone();
            unique.sort();
            unique.dedup();
            prop_assert_eq!(unique.len(), labels.len(), "labels {:?} on [{}, {}]", labels, lo, hi);
            for l in &labels {
                prop_assert!(l != "-0" && l != "0.0" && l != "-0.0", "label {}", l);
            }
        }
    }

    #[test]
    fn equal_aspect_makes_a_unit_as_long_on_both_axes() {
        let ((x0, x1), (y0, y1)) = equal_aspect((0.0, 1.0), (0.0, 4.0), 400.0, 200.0);
        assert_eq!((y0, y1), (0.0, 4.0));
        assert!(((x1 - x0) / 400.0 - (y1 - y0) / 200.0).abs() < 1e-12);
        assert!((0.5 * (x0 + x1) - 0.5).abs() < 1e-12, "widened about its centre");
    }
}
