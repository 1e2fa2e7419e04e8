//! The Cranelift JIT (feature `jit`) agrees with the fused tape it compiles to 1e-13 relative at 1,000
//! random states per model, its state derivative with the interpreted one, and bad lengths are errors.
#![cfg(feature = "jit")]

use symdyn::Error;
use symdyn::dynamics::{Gravity, kane, lagrange};
use symdyn::models;
use symdyn::numeric::{JitFunction, StateDerivative, Tape};
use symdyn::symbolic::Symbol;

fn lcg(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 53) as f64
}

#[test]
fn jit_agrees_with_the_tape_on_every_model() {
    let mut eoms = vec![kane(&models::cart_pole().model).unwrap()];
    for n in [1, 3, 5, 10] {
        eoms.push(kane(&models::n_pendulum_cart(n).model).unwrap());
        eoms.push(lagrange(&models::n_pendulum_cart(n).model, Gravity::Potential).unwrap());
    }
    eoms.push(kane(&models::spinning_top().model).unwrap());
    eoms.push(lagrange(&models::double_pendulum().model, Gravity::Potential).unwrap());
    let mut seed = 7u64;
    for eom in &eoms {
        let rhs = StateDerivative::new(eom).unwrap();
        let tape = rhs.fused_tape();
        let jit = JitFunction::compile(&tape).unwrap();
        let mut ws = tape.workspace::<f64>();
        let (mut want, mut got) = (vec![0.0; tape.n_outputs()], vec![0.0; tape.n_outputs()]);
        for _ in 0..1000 {
            let input: Vec<f64> = (0..tape.n_inputs()).map(|_| 0.5 + 1.5 * lcg(&mut seed)).collect();
            tape.eval(&mut ws, &input, &mut want).unwrap();
            jit.call(&input, &mut got).unwrap();
            let scale = 1.0 + want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (k, (g, w)) in got.iter().zip(&want).enumerate() {
                assert!((g - w).abs() <= 1e-13 * scale, "output {k}: jit {g} vs tape {w}");
            }
        }
    }
}

#[test]
fn jit_state_derivative_matches_the_interpreter_and_checks_its_input() {
    let cp = models::cart_pole();
    let rhs = StateDerivative::new(&kane(&cp.model).unwrap()).unwrap();
    let jit = rhs.clone().with_jit().unwrap();
    let mut wj = jit.workspace();
    let p = rhs.layout().parameters_from(&cp.parameters()).unwrap();
    let mut ws = rhs.workspace();
    let mut seed = 11u64;
    for _ in 0..1000 {
        let x: Vec<f64> = (0..4).map(|_| 4.0 * lcg(&mut seed) - 2.0).collect();
        let f = 10.0 * lcg(&mut seed) - 5.0;
        let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
        jit.eval(&mut wj, 0.0, &x, &[f], &p, &mut a).unwrap();
        rhs.eval(&mut ws, 0.0, &x, &[f], &p, &mut b).unwrap();
        for k in 0..4 {
            assert!((a[k] - b[k]).abs() <= 1e-12 * (1.0 + b[k].abs()), "{k}: {} vs {}", a[k], b[k]);
        }
    }
    assert_eq!(
        jit.eval(&mut wj, 0.0, &[0.0; 3], &[0.0], &p, &mut [0.0; 4]).unwrap_err(),
        Error::LengthMismatch { what: "state", expected: 4, got: 3 }
    );
    assert!(matches!(
        jit.eval(&mut wj, 0.0, &[0.0, f64::NAN, 0.0, 0.0], &[0.0], &p, &mut [0.0; 4]),
        Err(Error::NonFiniteState { .. })
    ));
    let x = Symbol::coordinate("x");
    let f = JitFunction::compile(&Tape::compile(&[x.expr().sin()], &[x.expr()]).unwrap()).unwrap();
    assert_eq!(
        f.call(&[1.0, 2.0], &mut [0.0]).unwrap_err(),
        Error::LengthMismatch { what: "jit inputs", expected: 1, got: 2 }
    );
}

#[test]
fn jit_functions_of_every_kind() {
    let (x, y) = (Symbol::coordinate("x"), Symbol::coordinate("y"));
    let (xe, ye) = (x.expr(), y.expr());
    let roots = [
        xe.tan() + xe.exp() + xe.abs().ln(),
        xe.sign() * ye.powi(7) + xe.powr(1, 3),
        ye.atan2(&xe) + xe.sqrt() / &ye,
        xe.pow_expr(&ye),
    ];
    let tape = Tape::compile(&roots, &[xe.clone(), ye.clone()]).unwrap();
    let jit = JitFunction::compile(&tape).unwrap();
    let mut ws = tape.workspace::<f64>();
    for input in [[0.7, 1.3], [2.5, -0.4], [0.1, 3.0]] {
        let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
        tape.eval(&mut ws, &input, &mut a).unwrap();
        jit.call(&input, &mut b).unwrap();
        for k in 0..4 {
            assert!((a[k] - b[k]).abs() <= 1e-14 * (1.0 + a[k].abs()) || (a[k].is_nan() && b[k].is_nan()), "{k}");
        }
    }
}

#[test]
fn constrained_bicycle_in_machine_code_matches_the_interpreter() {
    let bike = symdyn::models::bicycle();
    let interp = symdyn::numeric::StateDerivative::new(&kane(&bike.model).unwrap()).unwrap();
    let jit = interp.clone().with_jit().unwrap();
    let p = interp.layout().parameters_from(&bike.benchmark()).unwrap();
    let (mut wi, mut wj) = (interp.workspace(), jit.workspace());
    for k in 0..200 {
        let s = k as f64 / 200.0;
        let mut x = bike.upright(1.0 + 8.0 * s, &p).unwrap();
        x[3] = 0.3 * (7.0 * s).sin();
        x[5] = -0.4 * (3.0 * s).cos();
        x[8 + 3] = 0.5 - s;
        x[8 + 5] = 2.0 * s;
        let x = interp.make_consistent(0.0, &x, &p).unwrap();
        let r = [3.0 * s, -1.0 + s];
        let (mut di, mut dj) = ([0.0; 16], [0.0; 16]);
        interp.eval(&mut wi, 0.0, &x, &r, &p, &mut di).unwrap();
        jit.eval(&mut wj, 0.0, &x, &r, &p, &mut dj).unwrap();
        for i in 0..16 {
            assert!((di[i] - dj[i]).abs() <= 1e-12 * (1.0 + di[i].abs()), "{i}: {} vs {}", di[i], dj[i]);
        }
    }
}

/// `n` outputs `k x + y`, each an independent short computation.
fn many_outputs(n: usize) -> Tape {
    let (x, y) = (Symbol::coordinate("x").expr(), Symbol::coordinate("y").expr());
    let roots: Vec<symdyn::symbolic::Expr> =
        (0..n).map(|k| symdyn::symbolic::Expr::int(k as i64 + 2) * &x + &y).collect();
    Tape::compile(&roots, &[x, y]).unwrap()
}

/// Regression: every output was stored at the end of the function, so all were live across it and
/// register allocation was quadratic in their number (40,000: 56 s). Values are checked; the size
/// is one that took seconds before.
#[test]
fn jit_with_many_outputs_compiles_and_agrees() {
    let tape = many_outputs(20_000);
    let jit = JitFunction::compile(&tape).unwrap();
    let mut out = vec![0.0; 20_000];
    jit.call(&[0.5, -1.0], &mut out).unwrap();
    assert!(out.iter().enumerate().all(|(k, v)| *v == (k as f64 + 2.0) * 0.5 - 1.0));
}

/// The child of `jit_on_a_small_stack_reports_an_overflow_or_runs`: a JIT function with 10,000
/// outputs called on a 64 KiB thread stack.
#[test]
#[ignore = "run by jit_on_a_small_stack_reports_an_overflow_or_runs in a child process"]
fn jit_small_stack_child() {
    let jit = JitFunction::compile(&many_outputs(10_000)).unwrap();
    let ok = std::thread::Builder::new()
        .stack_size(64 * 1024)
        .spawn(move || {
            let mut out = vec![0.0; 10_000];
            jit.call(&[0.5, -1.0], &mut out).unwrap();
            out.iter().enumerate().all(|(k, v)| *v == (k as f64 + 2.0) * 0.5 - 1.0)
        })
        .unwrap()
        .join()
        .unwrap();
    assert!(ok);
}

/// Regression: the call segfaulted with no message (no stack probes: the frame jumped the guard
/// page). Now it either runs (outputs stored as computed keep the frame small) or, should a frame
/// outgrow the stack, Rust reports the overflow; never a bare segmentation fault.
#[test]
fn jit_on_a_small_stack_reports_an_overflow_or_runs() {
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--ignored", "--exact", "jit_small_stack_child", "--nocapture", "--test-threads", "1"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() || stderr.contains("overflowed its stack"), "status {:?}: {stderr}", out.status);
}

/// More coordinates than speeds (a free joint's quaternion, seven and six): the JIT's state derivative
/// and the emitted Rust's layout follow the interpreter's.
#[test]
fn jit_of_a_free_body_with_seven_coordinates_and_six_speeds() {
    use symdyn::system::{Inertia, Joint, System, xyz};
    let c = Symbol::constant;
    let mut sys = System::new();
    let body = sys.rigid_body("B", c("m"), Inertia::principal(c("A"), c("Bb"), c("C"))).unwrap();
    sys.join(Joint::free("f", sys.ground(), body).child_point(xyz(0, 0, c("h")))).unwrap();
    sys.gravity(-(sys.newtonian().z() * &c("g")));
    let rhs = StateDerivative::new(&kane(&sys.build().unwrap()).unwrap()).unwrap();
    let jit = rhs.clone().with_jit().unwrap();
    let mut wj = jit.workspace();
    let p = rhs
        .layout()
        .bind()
        .set("m", 1.2)
        .set("A", 0.3)
        .set("Bb", 0.5)
        .set("C", 0.7)
        .set("h", 0.2)
        .set("g", 9.81)
        .finish()
        .unwrap();
    let mut ws = rhs.workspace();
    let mut seed = 5u64;
    for _ in 0..1000 {
        let mut x: Vec<f64> = (0..13).map(|_| 2.0 * lcg(&mut seed) - 1.0).collect();
        let norm = x[3..7].iter().map(|v| v * v).sum::<f64>().sqrt();
        x[3..7].iter_mut().for_each(|v| *v /= norm);
        let (mut a, mut b) = ([0.0; 13], [0.0; 13]);
        jit.eval(&mut wj, 0.0, &x, &[], &p, &mut a).unwrap();
        rhs.eval(&mut ws, 0.0, &x, &[], &p, &mut b).unwrap();
        for k in 0..13 {
            assert!((a[k] - b[k]).abs() <= 1e-12 * (1.0 + b[k].abs()), "{k}: {} vs {}", a[k], b[k]);
        }
    }
    let source = rhs.emit_rust("free_body").unwrap();
    assert!(source.contains("x: &[f64; 13]") && source.contains("let d: [f64; 6]"));
}
