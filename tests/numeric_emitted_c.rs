//! Emitted C, compiled by the system C compiler (`cc -std=c99 -pedantic -Wall -Wextra -Werror`) with a
//! driver that reads points on standard input and prints `x'`, the condition estimate, `M` and `f`:
//! for the cart-pole and the 3- and 10-link chains they agree with the tapes they were emitted from to
//! 1e-13 relative at 300 random points each (`x'`, `M`, `f`), the emitted linearization agrees with
//! `Linearizer`'s (dual numbers) to 1e-12; the bicycle's (a constrained system) at 300 consistent
//! states, its `x'` against the interpreter to 1e-13 and its Jacobians against dual numbers through
//! the interpreter; and the header's index macros name the layout.

mod common;

use std::io::Write;
use std::process::{Command, Stdio};
use symdyn::dynamics::kane;
use symdyn::models;
use symdyn::numeric::{Dual, Linearizer, StateDerivative};

const DRIVER: &str = r#"
#include <stdio.h>
#include "NAME.h"
int main(void) {
    double t, x[UP_NX + 1], r[UP_NR + 1], p[UP_NP + 1], dx[UP_NX + 1];
    double m[UP_NU * UP_NU + 1], f[UP_NU + 1];
    double dl[UP_NX + 1], a[UP_NX * UP_NX + 1], b[UP_NX * UP_NR + 1];
    int i;
    while (scanf("%lf", &t) == 1) {
        for (i = 0; i < UP_NX; ++i) if (scanf("%lf", &x[i]) != 1) return 2;
        for (i = 0; i < UP_NR; ++i) if (scanf("%lf", &r[i]) != 1) return 2;
        for (i = 0; i < UP_NP; ++i) if (scanf("%lf", &p[i]) != 1) return 2;
        double cond = NAME(t, x, r, p, dx);
        NAME_mass_forcing(t, x, r, p, m, f);
        double lcond = NAME_linearize(t, x, r, p, dl, a, b);
        printf("%.17g %.17g", cond, lcond);
        for (i = 0; i < UP_NX; ++i) printf(" %.17g", dx[i]);
        for (i = 0; i < UP_NU * UP_NU; ++i) printf(" %.17g", m[i]);
        for (i = 0; i < UP_NU; ++i) printf(" %.17g", f[i]);
        for (i = 0; i < UP_NX; ++i) printf(" %.17g", dl[i]);
        for (i = 0; i < UP_NX * UP_NX; ++i) printf(" %.17g", a[i]);
        for (i = 0; i < UP_NX * UP_NR; ++i) printf(" %.17g", b[i]);
        printf("\n");
    }
    return 0;
}
"#;

/// Builds `name`'s emitted C with the driver; returns the executable.
fn build(name: &str, rhs: &StateDerivative) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("emitted-c").join(name);
    std::fs::create_dir_all(&dir).unwrap();
    let c = rhs.emit_c(name).unwrap();
    std::fs::write(dir.join(format!("{name}.h")), &c.header).unwrap();
    std::fs::write(dir.join(format!("{name}.c")), &c.source).unwrap();
    let driver = DRIVER.replace("UP_", &format!("{}_", name.to_uppercase())).replace("NAME", name);
    std::fs::write(dir.join("main.c"), driver).unwrap();
    let exe = dir.join(name);
    let status = Command::new("cc")
        .args(["-std=c99", "-O2", "-pedantic", "-Wall", "-Wextra", "-Werror", "-Wno-unused-parameter"])
        .arg(dir.join("main.c"))
        .arg(dir.join(format!("{name}.c")))
        .arg("-o")
        .arg(&exe)
        .arg("-lm")
        .status()
        .expect("the system C compiler `cc` runs");
    assert!(status.success(), "cc failed on {name}");
    exe
}

/// 300 random points `[x; r; p; t]`.
fn random_points(rhs: &StateDerivative, seed: u64) -> Vec<Vec<f64>> {
    let l = rhs.layout();
    let (nx, nr, np, nu) = (l.n_states(), l.n_inputs(), l.n_parameters(), rhs.dof());
    let mut s = seed;
    let mut next = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut points: Vec<Vec<f64>> = Vec::new();
    for _ in 0..300 {
        let mut input: Vec<f64> =
            (0..nx).map(|i| if i < nx - nu { 6.0 * next() - 3.0 } else { 4.0 * next() - 2.0 }).collect();
        input.extend((0..nr).map(|_| 10.0 * next() - 5.0));
        input.extend((0..np).map(|_| 0.5 + 1.5 * next()));
        input.push(2.0 * next());
        points.push(input);
    }
    points
}

fn agree(name: &str, rhs: &StateDerivative, points: &[Vec<f64>]) {
    let exe = build(name, rhs);
    let l = rhs.layout();
    let (nx, nr, np, nu) = (l.n_states(), l.n_inputs(), l.n_parameters(), rhs.dof());
    let (n_pivots, n_constraint_pivots) = rhs.n_pivots();
    let mut text = String::new();
    for p in points {
        // t first, then x, r, p; `{:?}` prints each double so that it reads back exactly.
        text.push_str(&format!("{:?}", p[nx + nr + np]));
        for v in &p[..nx + nr + np] {
            text.push_str(&format!(" {v:?}"));
        }
        text.push('\n');
    }
    let mut child = Command::new(&exe).stdin(Stdio::piped()).stdout(Stdio::piped()).spawn().unwrap();
    // Written from another thread: the driver's output fills its pipe while it still reads.
    let mut stdin = child.stdin.take().unwrap();
    let writer = std::thread::spawn(move || stdin.write_all(text.as_bytes()));
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap().unwrap();
    assert!(out.status.success(), "{name}: the driver failed");
    let lines: Vec<&str> = std::str::from_utf8(&out.stdout).unwrap().lines().collect();
    assert_eq!(lines.len(), points.len(), "{name}: one line per point");
    let (fused, plain) = (rhs.fused_tape(), rhs.tape());
    let mut linearizer = Linearizer::new(rhs);
    let mut ws = rhs.workspace();
    let (mut wf, mut wp) = (fused.workspace::<f64>(), plain.workspace::<f64>());
    let (mut of, mut op) = (vec![0.0; fused.n_outputs()], vec![0.0; plain.n_outputs()]);
    for (p, line) in points.iter().zip(&lines) {
        let got: Vec<f64> = line.split(' ').map(|v| v.parse().unwrap()).collect();
        assert_eq!(got.len(), 2 + nx + nu * nu + nu + nx + nx * nx + nx * nr, "{name}: {line}");
        fused.eval(&mut wf, p, &mut of).unwrap();
        plain.eval(&mut wp, p, &mut op).unwrap();
        let pivots_ok = rhs.check_pivots(&of[nx..nx + n_pivots + n_constraint_pivots], &p[..nx]).is_ok();
        assert_eq!(got[0].is_finite(), pivots_ok, "{name}: condition {}", got[0]);
        assert_eq!(got[0].to_bits(), got[1].to_bits(), "{name}: the two condition estimates");
        if pivots_ok && rhs.is_constrained() {
            // x' against the interpreter's `eval` (its own elimination, in the same order): to 1e-13.
            // (Unconstrained, `eval`'s `L D Lᵀ` loops sum in another order than the unrolled one, and
            // random parameters make M as ill-conditioned as 1e4: the fused tape is the reference.)
            let params =
                l.parameter_symbols().iter().zip(&p[nx + nr..nx + nr + np]).fold(l.bind(), |b, (s, v)| b.set(s, *v));
            let mut dx = vec![0.0; nx];
            let t = p[nx + nr + np];
            if rhs.eval(&mut ws, t, &p[..nx], &p[nx..nx + nr], &params.finish().unwrap(), &mut dx).is_ok() {
                let scale = 1.0 + dx.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for k in 0..nx {
                    assert!(
                        (got[2 + k] - dx[k]).abs() <= 1e-13 * scale,
                        "{name}: x'[{k}] C {} vs eval {}",
                        got[2 + k],
                        dx[k]
                    );
                }
            }
        }
        let mut want: Vec<f64> = of[..nx].iter().chain(&op[..nu * nu + nu]).copied().collect();
        want.extend(of[..nx].iter().copied());
        if rhs.is_constrained() {
            // The derivatives of this x' in every state (the constraints not imposed on the
            // perturbation): dual numbers through the interpreter, one input at a time.
            let (a, b) = full_jacobian(rhs, p);
            want.extend(a);
            want.extend(b);
        } else {
            // The linearization against the dual-number one (`Linearizer`) at the same point.
            let params =
                l.parameter_symbols().iter().zip(&p[nx + nr..nx + nr + np]).fold(l.bind(), |b, (s, v)| b.set(s, *v));
            let lin =
                linearizer.linearize(p[nx + nr + np], &p[..nx], &p[nx..nx + nr], &params.finish().unwrap()).unwrap();
            for i in 0..nx {
                want.extend((0..nx).map(|j| lin.a[(i, j)]));
            }
            for i in 0..nx {
                want.extend((0..nr).map(|j| lin.b[(i, j)]));
            }
        }
        let scale = 1.0 + want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (k, (g, w)) in got[2..].iter().zip(&want).enumerate() {
            // x', M and f to 1e-13, the derivatives to 1e-12.
            let tol = if k < nx + nu * nu + nu { 1e-13 } else { 1e-12 };
            assert!((g - w).abs() <= tol * scale, "{name}: output {k}: C {g} vs symdyn {w}");
        }
    }
}

/// `dx'/dx` and `dx'/dr` (row-major) at `[x; r; p; t]` by dual numbers through `eval_inputs`.
fn full_jacobian(rhs: &StateDerivative, point: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let l = rhs.layout();
    let (nx, nr) = (l.n_states(), l.n_inputs());
    let mut ws = rhs.workspace_for::<Dual>();
    let mut cols = Vec::new();
    for j in 0..nx + nr {
        let mut input: Vec<Dual> = point.iter().map(|v| Dual::constant(*v)).collect();
        input[j].du = 1.0;
        let mut out = vec![Dual::default(); nx];
        rhs.eval_inputs(&mut ws, &input, &mut out).unwrap();
        cols.push(out.iter().map(|d| d.du).collect::<Vec<f64>>());
    }
    let a = (0..nx).flat_map(|i| (0..nx).map(move |j| (i, j))).map(|(i, j)| cols[j][i]).collect();
    let b = (0..nx).flat_map(|i| (0..nr).map(move |j| (i, j))).map(|(i, j)| cols[nx + j][i]).collect();
    (a, b)
}

#[test]
fn emitted_c_agrees_with_the_tapes() {
    let cp = StateDerivative::new(&kane(&models::cart_pole().model).unwrap()).unwrap();
    agree("cart_pole", &cp, &random_points(&cp, 1));
    for n in [3, 10] {
        let rhs = StateDerivative::new(&kane(&models::n_pendulum_cart(n).model).unwrap()).unwrap();
        agree(&format!("n_pendulum_cart_{n}"), &rhs, &random_points(&rhs, 10 + n as u64));
    }
}

/// The bicycle: a constrained system, the dependent speeds eliminated inside the C; 300 consistent
/// states with the benchmark's parameters.
#[test]
fn emitted_c_of_the_bicycle_agrees_with_the_interpreter() {
    let bike = models::bicycle();
    let rhs = StateDerivative::new(&kane(&bike.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&bike.benchmark()).unwrap();
    let mut rng = common::Rng(0xb1c7_c1e5);
    let points: Vec<Vec<f64>> = (0..300)
        .map(|_| {
            let mut point = common::bicycle_state(&bike, &rhs, &p, &mut rng);
            point.extend([rng.range(-2.0, 2.0), rng.range(-2.0, 2.0)]);
            point.extend_from_slice(p.values());
            point.push(0.0);
            point
        })
        .collect();
    agree("bicycle", &rhs, &points);
    // Every one of these states takes the fused elimination: the C's condition estimates are finite.
    let fused = rhs.fused_tape();
    let mut w = fused.workspace::<f64>();
    let mut out = vec![0.0; fused.n_outputs()];
    for point in &points {
        fused.eval(&mut w, point, &mut out).unwrap();
        assert!(rhs.check_pivots(&out[16..], &point[..16]).is_ok());
    }
}

#[test]
fn the_header_names_every_index() {
    let rhs = StateDerivative::new(&kane(&models::cart_pole().model).unwrap()).unwrap();
    let c = rhs.emit_c("cp").unwrap();
    for line in [
        "#define CP_NX 4",
        "#define CP_NU 2",
        "#define CP_X_x 0",
        "#define CP_X_theta 1",
        "#define CP_X_x_d 2",
        "#define CP_X_theta_d 3",
        "#define CP_R_F_c 0",
        "#define CP_P_g 4",
    ] {
        assert!(c.header.contains(line), "missing {line}");
    }
    assert!(c.source.contains("#include \"cp.h\"") && c.source.contains("#include <math.h>"));
    assert!(!c.source.contains("malloc"));
    // A name that is not an identifier is refused, as for emitted Rust.
    assert!(matches!(rhs.emit_c("my-rhs"), Err(symdyn::Error::InvalidName { .. })));
}

/// Names that C cannot take: symbols holding `/*` or a bidirectional control (U+202E) in the header's
/// comments, parameters whose macros collided (`a-b`, `a.b`, `a_b`), and function names C reserves.
/// The source compiles under `-Wall -Werror`, and each identifier-like name keeps its own macro.
#[test]
fn awkward_names_compile_and_keep_their_macros() {
    use symdyn::symbolic::{Expr, Symbol};
    use symdyn::system::{Joint, System};
    let names = ["a-b", "a.b", "a_b", "x/*y", "z\u{202e}w", "u*/v"];
    let syms: Vec<Symbol> = names.iter().map(|n| Symbol::constant(*n)).collect();
    let mass = Expr::sum(&syms.iter().map(Symbol::expr).collect::<Vec<_>>());
    let mut sys = System::new();
    let a = sys.particle("a", mass).unwrap();
    sys.join(Joint::prismatic("s", sys.ground(), a)).unwrap();
    sys.constants(&syms);
    let rhs = StateDerivative::new(&kane(&sys.build().unwrap()).unwrap()).unwrap();
    let params = rhs.layout().parameter_names();
    let c = rhs.emit_c("awkward").unwrap();
    let index = |n: &str| params.iter().position(|p| p == n).unwrap();
    assert!(c.header.contains(&format!("#define AWKWARD_P_a_b {} ", index("a_b"))), "{}", c.header);
    assert!(!c.header.contains('\u{202e}') && c.header.is_ascii());
    build("awkward", &rhs);
    for bad in ["double", "int", "sin", "sqrt", "sinf", "NAN", "isfinite", "sd_powi", "main", "_math"] {
        let e = rhs.emit_c(bad).unwrap_err();
        assert!(matches!(e, symdyn::Error::InvalidName { .. }), "{bad}: {e}");
    }
    // Names that only look close are fine.
    rhs.emit_c("sine").unwrap();
}
