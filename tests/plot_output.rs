//! Plots (feature `plot`): SVG and PNG files of a trajectory's columns, labelled with their names; bad
//! requests are typed errors.
#![cfg(feature = "plot")]

use symdyn::Error;
use symdyn::integrate::{ExplicitRk, FixedSteps, FnSystem, Output};

fn trajectory() -> symdyn::integrate::Trajectory {
    let mut sys = FnSystem::new(2, |_t, x: &[f64], dx: &mut [f64]| {
        dx[0] = x[1];
        dx[1] = -x[0];
        Ok(())
    })
    .with_names(&["theta", "theta'"]);
    ExplicitRk::rk4()
        .integrate(&mut sys, 0.0, &[1.0, 0.0], FixedSteps::new(0.01, 500), &Output::every(1), &mut [])
        .unwrap()
}

#[test]
fn svg_and_png_are_written_with_labelled_axes() {
    let dir = std::env::temp_dir().join(format!("symdyn-plot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let tr = trajectory();
    let svg = dir.join("p.svg");
    symdyn::plot::plot_columns(&tr, &["theta", "theta'"], &svg, "oscillator").unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("<svg") && text.contains("oscillator"), "title missing");
    // Axis labels, the prime escaped for XML.
    assert!(
        text.contains("\ntheta\n")
            && (text.contains("theta&apos;") || text.contains("theta&#39;") || text.contains("theta'")),
        "labels missing"
    );
    let png = dir.join("p.png");
    symdyn::plot::plot_columns(&tr, &["theta"], &png, "oscillator").unwrap();
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert!(bytes.len() > 5000);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn bad_plot_requests_are_errors() {
    let tr = trajectory();
    let tmp = std::env::temp_dir();
    assert!(matches!(
        symdyn::plot::plot_columns(&tr, &["phi"], &tmp.join("x.svg"), ""),
        Err(Error::UnknownName { name, .. }) if name == "phi"
    ));
    assert!(matches!(
        symdyn::plot::plot_columns(&tr, &["theta"], &tmp.join("x.pdf"), ""),
        Err(Error::InvalidOption { .. })
    ));
    assert!(matches!(symdyn::plot::plot_columns(&tr, &[], &tmp.join("x.svg"), ""), Err(Error::InvalidOption { .. })));
    assert!(matches!(
        symdyn::plot::plot_columns(&tr, &["theta"], std::path::Path::new("/nonexistent-dir/x.png"), ""),
        Err(Error::Io { .. })
    ));
}

fn with_column(times: &[f64], values: &[f64]) -> symdyn::integrate::Trajectory {
    let mut tr = symdyn::integrate::Trajectory::new(vec!["e".into()]);
    for (t, v) in times.iter().zip(values) {
        tr.push(*t, &[*v]).unwrap();
    }
    tr
}

fn svg_of(tr: &symdyn::integrate::Trajectory, tag: &str) -> Result<String, Error> {
    let path = std::env::temp_dir().join(format!("symdyn-plot-{tag}-{}.svg", std::process::id()));
    symdyn::plot::plot_columns(tr, &["e"], &path, tag)?;
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    Ok(text)
}

#[test]
fn plot_with_a_nan_or_infinite_time_is_refused() {
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let tr = with_column(&[0.0, bad, 2.0], &[1.0, 2.0, 3.0]);
        assert!(matches!(svg_of(&tr, "nan-time"), Err(Error::NonFiniteValue { what: "plotted time", .. })), "{bad}");
    }
}

#[test]
fn plot_of_huge_values_finishes() {
    // Values of 1e308 made the axis span overflow and plotters' tick search loop for ever.
    let tr = with_column(&[0.0, 1.0, 2.0, 3.0], &[1e308, -1e308, f64::MAX, 0.0]);
    assert!(svg_of(&tr, "huge").unwrap().contains("<svg"));
    let tr = with_column(&[0.0, 1.0, 2.0], &[f64::NAN, f64::INFINITY, 1.0]);
    assert!(svg_of(&tr, "nonfinite").unwrap().contains("<svg"));
}

#[test]
fn tick_labels_of_a_small_range_are_scientific_and_never_negative_zero() {
    // An energy drift of a few 1e-9: labelled only "0.0" and "-0.0" before.
    let times: Vec<f64> = (0..50).map(|k| 0.2 * k as f64).collect();
    let values: Vec<f64> = times.iter().map(|t| 3e-9 * (t * 1.3).sin()).collect();
    let text = svg_of(&with_column(&times, &values), "small").unwrap();
    // plotters writes each label on a line of its own.
    let labels: Vec<&str> = text.lines().map(str::trim).collect();
    assert!(labels.iter().any(|l| l.ends_with("e-9")), "no scientific labels");
    assert!(!labels.iter().any(|l| *l == "-0.0" || *l == "0.0" || *l == "-0"), "a zero label with a sign or digits");
}
