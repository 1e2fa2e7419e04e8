//! Plots (feature `plot`): SVG and PNG files of a trajectory's columns, labelled with their names; bad
//! requests are typed errors.
#![cfg(feature = "plot")]

use symdyn::Error;
use symdyn::integrate::{ExplicitRk, FnSystem, Output};

fn trajectory() -> symdyn::integrate::Trajectory {
    let mut sys = FnSystem::new(2, |_t, x: &[f64], dx: &mut [f64]| {
        dx[0] = x[1];
        dx[1] = -x[0];
        Ok(())
    })
    .with_names(&["theta", "theta'"]);
    ExplicitRk::rk4().integrate(&mut sys, 0.0, &[1.0, 0.0], 0.01, 500, &Output::every(1), &mut []).unwrap()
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
        Err(Error::UnboundSymbol { name }) if name == "phi"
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
