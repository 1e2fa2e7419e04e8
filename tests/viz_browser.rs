//! The animation page in a real browser: Debian's Chromium, headless, on its software renderer.
//!
//! - The page loads and draws without a console message or an uncaught error, and marks itself ready.
//! - Screenshots at two instants differ, and only where the bodies were at one instant or the other.
//! - A marker body's centre on the screenshot is where the writer's camera projects its position
//!   (computed here, in Rust, from the trajectory), to a few pixels.
//! - Moving the slider (its input event, as a hand makes it) shows the instant it was moved to.
//!
//! Chromium is found as `chromium` (or `$SYMDYN_CHROMIUM`); without it the test fails and says so:
//! `.ci/run` installs it.
#![cfg(feature = "viz")]

use std::path::{Path, PathBuf};
use std::process::Command;
use symdyn::dynamics::kane;
use symdyn::integrate::{ExplicitRk, FixedSteps, Output, Trajectory};
use symdyn::models::cart_pole;
use symdyn::numeric::{MechanicalSystem, StateDerivative};
use symdyn::viz::{Color, Geometry, Page, Scene, Shape, Written, write_html};

const W: u32 = 640;
const H: u32 = 480;

fn chromium() -> PathBuf {
    let exe = std::env::var("SYMDYN_CHROMIUM").unwrap_or_else(|_| "chromium".into());
    let ok = Command::new(&exe).arg("--version").output().map(|o| o.status.success()).unwrap_or(false);
    assert!(
        ok,
        "Chromium (`{exe}`) is not installed: the animation test needs it (Debian's `chromium` package; .ci/run installs it)"
    );
    PathBuf::from(exe)
}

/// The console lines of a run: what the page logged or threw. The software renderer's own performance
/// notes ("GL Driver Message (OpenGL, Performance ...): GPU stall due to ReadPixels", written when the
/// screenshot reads the canvas back) are the browser's, not the page's, and are left out.
fn console(stderr: &str) -> Vec<String> {
    stderr
        .lines()
        .filter(|l| l.contains(":CONSOLE") || l.contains("Uncaught"))
        .filter(|l| !l.contains("GL Driver Message (OpenGL, Performance"))
        .map(str::to_string)
        .collect()
}

/// Runs the browser on `url`; returns its stdout and stderr (console messages are logged there).
fn browse(exe: &Path, url: &str, extra: &[&str]) -> (String, String) {
    let out = Command::new(exe)
        .args([
            "--headless=new",
            "--no-sandbox",
            "--disable-gpu",
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--hide-scrollbars",
            "--enable-logging=stderr",
            "--v=0",
            &format!("--window-size={W},{H}"),
        ])
        .args(extra)
        .arg(url)
        .output()
        .expect("chromium runs");
    assert!(out.status.success(), "chromium failed on {url}: {}", String::from_utf8_lossy(&out.stderr));
    (String::from_utf8_lossy(&out.stdout).into_owned(), String::from_utf8_lossy(&out.stderr).into_owned())
}

fn screenshot(exe: &Path, page: &Path, hash: &str, png: &Path) -> Vec<[u8; 3]> {
    let url = format!("file://{}#{hash}", page.display());
    let (_, err) = browse(exe, &url, &[&format!("--screenshot={}", png.display())]);
    let logged = console(&err);
    assert!(logged.is_empty(), "the page logged to the console at #{hash}: {logged:?}");
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(png).expect("the screenshot")));
    let mut reader = decoder.read_info().expect("a PNG");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("a frame");
    assert_eq!((info.width, info.height), (W, H), "screenshot size");
    let step = info.color_type.samples();
    buf[..info.buffer_size()].chunks(step).map(|c| [c[0], c[1], c[2]]).collect()
}

struct Run {
    page: PathBuf,
    written: Written,
    traj: Trajectory,
    cart: Vec<[f64; 3]>,
    marker: Vec<[f64; 3]>,
}

/// The cart-pole swinging for 2 s, drawn as a box for the cart and a magenta ball at the pole's mass
/// centre (nothing else moves: no trails, no default shapes).
fn run(dir: &Path) -> Run {
    run_with(dir, &Page::default(), "cart_pole.html")
}

fn run_with(dir: &Path, options: &Page, file: &str) -> Run {
    let cp = cart_pole();
    let eom = kane(&cp.model).unwrap();
    let sd = StateDerivative::new(&eom).unwrap();
    let p = sd.layout().parameters_from(&cp.parameters()).unwrap();
    let traj = ExplicitRk::rk4()
        .integrate(
            &mut MechanicalSystem::new(&sd, &p),
            0.0,
            &[0.0, 1.0, 0.0, 0.0],
            FixedSteps::new(1e-3, 2_000),
            &Output::every(1),
            &mut [],
        )
        .map_err(|f| f.error)
        .unwrap();
    let mut scene = Scene::empty(&cp.model).unwrap();
    scene.add(Shape::new("cart", &cp.a, &cp.n, Geometry::Box { size: [0.3, 0.12, 0.12] }).color(Color(0.5, 0.5, 0.55)));
    scene.add(Shape::new("marker", &cp.bcm, &cp.b, Geometry::Sphere { radius: 0.04 }).color(Color(1.0, 0.0, 1.0)));
    let page = dir.join(file);
    let written = write_html(&page, &eom, &scene, &traj, &p, &|_, _| vec![0.0], options).unwrap();
    // The positions the page poses, by hand from the trajectory: the cart at (x, 0, 0), the pole's mass
    // centre at L (sin theta, cos theta) from it (the chapter's B turns by theta about -n_z, so
    // b_y = sin theta n_x + cos theta n_y), L = 0.5.
    let l = 0.5;
    let cart = traj.samples().map(|(_, x)| [x[0], 0.0, 0.0]).collect();
    let marker = traj.samples().map(|(_, x)| [x[0] + l * x[1].sin(), l * x[1].cos(), 0.0]).collect();
    Run { page, written, traj, cart, marker }
}

/// The centroid of the magenta marker's pixels.
fn magenta_centre(img: &[[u8; 3]]) -> [f64; 2] {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
    for y in 0..H {
        for x in 0..W {
            let [r_, g, b_] = img[(y * W + x) as usize];
            if r_ > 60 && g < 40 && (r_ as i32 - b_ as i32).abs() < 40 {
                sx += x as f64;
                sy += y as f64;
                n += 1.0;
            }
        }
    }
    assert!(n > 10.0, "the marker is not on the screenshot ({n} pixels)");
    [sx / n, sy / n]
}

fn index_at(traj: &Trajectory, t: f64) -> usize {
    traj.times().iter().rposition(|s| *s <= t + 1e-12).unwrap()
}

#[test]
fn the_animation_page_draws_in_headless_chromium_as_the_writer_projects_it() {
    let exe = chromium();
    let dir = std::env::temp_dir().join(format!("symdyn-viz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let r = run(&dir);

    // Loads, runs its script to the end (it marks the body ready) and logs nothing.
    let (dom, err) = browse(&exe, &format!("file://{}#t=0.5", r.page.display()), &["--dump-dom"]);
    assert!(dom.contains("data-ready=\"1\""), "the viewer did not finish loading");
    let logged = console(&err);
    assert!(logged.is_empty(), "console output: {logged:?}");

    let (t1, t2) = (0.5, 1.5);
    let a = screenshot(&exe, &r.page, &format!("t={t1}&view"), &dir.join("a.png"));
    let b = screenshot(&exe, &r.page, &format!("t={t2}&view"), &dir.join("b.png"));

    // Where the bodies were at either instant, projected, with a margin of their size on screen.
    let cam = r.written.camera;
    let near = |p: [f64; 3], radius: f64| {
        let c = cam.project(p, W as f64, H as f64).unwrap();
        // The on-screen radius: a point at the body's size off its centre, across the view.
        let side = [p[0], p[1], p[2] + radius];
        let s = cam.project(side, W as f64, H as f64).unwrap();
        let up = [p[0], p[1] + radius, p[2]];
        let u = cam.project(up, W as f64, H as f64).unwrap();
        let px = ((s[0] - c[0]).hypot(s[1] - c[1])).max((u[0] - c[0]).hypot(u[1] - c[1])).max(2.0);
        (c, px + 6.0)
    };
    let (i1, i2) = (index_at(&r.traj, t1), index_at(&r.traj, t2));
    let mut zones = Vec::new();
    for i in [i1, i2] {
        zones.push(near(r.cart[i], 0.17));
        zones.push(near(r.marker[i], 0.04));
    }
    let mut changed = 0;
    let mut outside = Vec::new();
    for y in 0..H {
        for x in 0..W {
            let k = (y * W + x) as usize;
            let d: i32 = (0..3).map(|c| (a[k][c] as i32 - b[k][c] as i32).abs()).sum();
            if d > 24 {
                changed += 1;
                let inside = zones.iter().any(|(c, rad)| (x as f64 - c[0]).hypot(y as f64 - c[1]) <= *rad);
                if !inside {
                    outside.push((x, y));
                }
            }
        }
    }
    assert!(changed > 50, "the two instants look the same ({changed} pixels differ)");
    assert!(
        outside.len() <= changed / 100,
        "{} of {changed} changed pixels lie away from the bodies, e.g. {:?}",
        outside.len(),
        &outside[..outside.len().min(5)]
    );

    // The magenta marker's centre on screen against the Rust projection of its position.
    for (img, i) in [(&a, i1), (&b, i2)] {
        let got = magenta_centre(img);
        let want = cam.project(r.marker[i], W as f64, H as f64).unwrap();
        let off = (got[0] - want[0]).hypot(got[1] - want[1]);
        assert!(off < 4.0, "marker at {got:?} on screen, projected at {want:?} ({off:.1} px off)");
    }

    // The slider: moved to t2 by its input event, the page shows what #t=t2 shows.
    let c = screenshot(&exe, &r.page, &format!("slide={t2}&view"), &dir.join("c.png"));
    let differ = b.iter().zip(&c).filter(|(p, q)| p != q).count();
    assert!(differ < (W * H / 1000) as usize, "the slider at {t2} s shows another instant ({differ} pixels differ)");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_camera_that_follows_the_cart_keeps_it_in_place_and_projects_as_the_writer_says() {
    let exe = chromium();
    let dir = std::env::temp_dir().join(format!("symdyn-viz-follow-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let options = Page { follow: Some("cart".into()), ..Page::default() };
    let r = run_with(&dir, &options, "cart_pole_follow.html");
    // The writer's shift at each posed sample is the cart's travel, by hand from the trajectory.
    for (k, &i) in r.written.samples.iter().enumerate() {
        let d = r.written.camera_shift[k];
        let want = [r.cart[i][0] - r.cart[0][0], 0.0, 0.0];
        assert!((0..3).all(|c| (d[c] - want[c]).abs() < 1e-6), "sample {k}: shift {d:?}, cart moved {want:?}");
    }
    for t in [0.5, 1.5] {
        let img = screenshot(&exe, &r.page, &format!("t={t}&view"), &dir.join(format!("f{t}.png")));
        let i = index_at(&r.traj, t);
        let k = r.written.samples.iter().position(|&s| s == i).expect("a posed sample");
        let cam = r.written.camera_at(k);
        // The cart stays where it opened on screen.
        let here = cam.project(r.cart[i], W as f64, H as f64).unwrap();
        let opened = r.written.camera.project(r.cart[0], W as f64, H as f64).unwrap();
        assert!((here[0] - opened[0]).hypot(here[1] - opened[1]) < 1e-6);
        // And the marker is where the moved camera projects it.
        let got = magenta_centre(&img);
        let want = cam.project(r.marker[i], W as f64, H as f64).unwrap();
        let off = (got[0] - want[0]).hypot(got[1] - want[1]);
        assert!(off < 4.0, "t = {t}: marker at {got:?} on screen, projected at {want:?} ({off:.1} px off)");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
