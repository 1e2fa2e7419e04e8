//! Emitted Rust, compiled by rustc as part of this test: the files in `examples/generated/` are what
//! `StateDerivative::emit_rust` writes for the cart-pole and the n-link chain (this test fails when they
//! are stale; `cargo run --release --example emit_rust -- --all examples/generated` rewrites them), and
//! they agree with the
//! fused tape they were emitted from to 1e-13 relative at 1,000 random states each.

mod common;

use symdyn::dynamics::kane;
use symdyn::models;
use symdyn::numeric::StateDerivative;

#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "../examples/generated/bicycle.rs"]
mod bicycle_rs;
#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "../examples/generated/bicycle_batch.rs"]
mod bicycle_batch_rs;
#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "../examples/generated/cart_pole.rs"]
mod cart_pole_rs;
#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "../examples/generated/n_pendulum_cart_10_batch.rs"]
mod npc10_batch_rs;
#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "../examples/generated/n_pendulum_cart_1.rs"]
mod npc1;
#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "../examples/generated/n_pendulum_cart_10.rs"]
mod npc10;
#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "../examples/generated/n_pendulum_cart_20.rs"]
mod npc20;
#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "../examples/generated/n_pendulum_cart_3.rs"]
mod npc3;
#[rustfmt::skip] // generated: tests/numeric_emitted.rs checks it is current, byte for byte
#[path = "../examples/generated/n_pendulum_cart_5.rs"]
mod npc5;

/// The signature of an emitted state derivative.
type Emitted<const NX: usize, const NR: usize, const NP: usize> =
    fn(f64, &[f64; NX], &[f64; NR], &[f64; NP], &mut [f64; NX]) -> f64;

fn rhs_of(name: &str) -> StateDerivative {
    let eom = match name {
        "cart_pole" => kane(&models::cart_pole().model),
        "bicycle" => kane(&models::bicycle().model),
        other => kane(&models::n_pendulum_cart(other.trim_start_matches("n_pendulum_cart_").parse().unwrap()).model),
    };
    StateDerivative::new(&eom.unwrap()).unwrap()
}

#[test]
fn generated_files_are_current() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/generated");
    for name in [
        "cart_pole",
        "n_pendulum_cart_1",
        "n_pendulum_cart_3",
        "n_pendulum_cart_5",
        "n_pendulum_cart_10",
        "n_pendulum_cart_20",
        "bicycle",
    ] {
        let src = rhs_of(name).emit_rust("rhs").unwrap();
        let path = dir.join(format!("{name}.rs"));
        let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            on_disk == src,
            "{} is stale: cargo run --release --example emit_rust -- --all examples/generated",
            path.display()
        );
    }
    for name in ["n_pendulum_cart_10", "bicycle"] {
        let src = rhs_of(name).emit_rust_batch("rhs_batch").unwrap();
        let path = dir.join(format!("{name}_batch.rs"));
        let on_disk = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            on_disk == src,
            "{} is stale: cargo run --release --example emit_rust -- --all examples/generated",
            path.display()
        );
    }
}

/// Emitted function and fused tape at 1,000 pseudo-random states (a fixed LCG: no shared state).
fn agree<const NX: usize, const NR: usize, const NP: usize>(name: &str, f: Emitted<NX, NR, NP>) {
    let rhs = rhs_of(name);
    let tape = rhs.fused_tape();
    let mut ws = tape.workspace::<f64>();
    let mut out = vec![0.0; tape.n_outputs()];
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    for _ in 0..1000 {
        let x: [f64; NX] = std::array::from_fn(|i| if i < NX / 2 { 6.0 * next() - 3.0 } else { 4.0 * next() - 2.0 });
        let r: [f64; NR] = std::array::from_fn(|_| 10.0 * next() - 5.0);
        let p: [f64; NP] = std::array::from_fn(|_| 0.5 + 1.5 * next());
        let mut input: Vec<f64> = x.to_vec();
        input.extend_from_slice(&r);
        input.extend_from_slice(&p);
        input.push(0.0);
        tape.eval(&mut ws, &input, &mut out).unwrap();
        let mut dx = [0.0; NX];
        let cond = f(0.0, &x, &r, &p, &mut dx);
        let want_cond = rhs.check_pivots(&out[NX..], &x);
        assert_eq!(
            cond.is_finite(),
            want_cond.is_ok() || matches!(want_cond, Err(symdyn::Error::IllConditioned { .. }))
        );
        let scale = 1.0 + out[..NX].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for k in 0..NX {
            assert!((dx[k] - out[k]).abs() <= 1e-13 * scale, "{name}: x'[{k}] emitted {} vs tape {}", dx[k], out[k]);
        }
    }
}

#[test]
fn emitted_rust_agrees_with_the_tape() {
    agree("cart_pole", cart_pole_rs::rhs);
    agree("n_pendulum_cart_1", npc1::rhs);
    agree("n_pendulum_cart_3", npc3::rhs);
    agree("n_pendulum_cart_5", npc5::rhs);
    agree("n_pendulum_cart_10", npc10::rhs);
    agree("n_pendulum_cart_20", npc20::rhs);
}

#[test]
fn emitted_layout_constants_match_the_layout() {
    let check = |name: &str, states: &[&str], inputs: &[&str], parameters: &[&str]| {
        let rhs = rhs_of(name);
        assert_eq!(states, rhs.layout().state_names(), "{name}");
        assert_eq!(inputs, rhs.layout().input_names(), "{name}");
        assert_eq!(parameters, rhs.layout().parameter_names(), "{name}");
    };
    check("bicycle", &bicycle_rs::RHS_STATES, &bicycle_rs::RHS_INPUTS, &bicycle_rs::RHS_PARAMETERS);
    check(
        "bicycle",
        &bicycle_batch_rs::RHS_BATCH_STATES,
        &bicycle_batch_rs::RHS_BATCH_INPUTS,
        &bicycle_batch_rs::RHS_BATCH_PARAMETERS,
    );
    check(
        "n_pendulum_cart_10",
        &npc10_batch_rs::RHS_BATCH_STATES,
        &npc10_batch_rs::RHS_BATCH_INPUTS,
        &npc10_batch_rs::RHS_BATCH_PARAMETERS,
    );
    assert_eq!(npc10_batch_rs::RHS_BATCH_LANES, symdyn::numeric::BATCH_LANES);
    assert_eq!(bicycle_batch_rs::RHS_BATCH_LANES, symdyn::numeric::BATCH_LANES);
    check("cart_pole", &cart_pole_rs::RHS_STATES, &cart_pole_rs::RHS_INPUTS, &cart_pole_rs::RHS_PARAMETERS);
    check("n_pendulum_cart_1", &npc1::RHS_STATES, &npc1::RHS_INPUTS, &npc1::RHS_PARAMETERS);
    check("n_pendulum_cart_3", &npc3::RHS_STATES, &npc3::RHS_INPUTS, &npc3::RHS_PARAMETERS);
    check("n_pendulum_cart_5", &npc5::RHS_STATES, &npc5::RHS_INPUTS, &npc5::RHS_PARAMETERS);
    check("n_pendulum_cart_10", &npc10::RHS_STATES, &npc10::RHS_INPUTS, &npc10::RHS_PARAMETERS);
    check("n_pendulum_cart_20", &npc20::RHS_STATES, &npc20::RHS_INPUTS, &npc20::RHS_PARAMETERS);
}

/// The bicycle's emitted code (the dependent speeds eliminated inside) against the interpreter's
/// `eval` at 500 consistent states: to 1e-13, its condition estimate finite (the fixed elimination
/// order holds there) and that of the interpreter's pivots.
#[test]
fn emitted_rust_of_the_bicycle_agrees_with_the_interpreter() {
    let bike = models::bicycle();
    let rhs = StateDerivative::new(&kane(&bike.model).unwrap()).unwrap();
    let p = rhs.layout().parameters_from(&bike.benchmark()).unwrap();
    let pv: [f64; 26] = p.values().try_into().unwrap();
    let mut ws = rhs.workspace();
    let mut rng = common::Rng(0x5eed_b1c7_c1e5);
    for _ in 0..500 {
        let x: [f64; 16] = common::bicycle_state(&bike, &rhs, &p, &mut rng).try_into().unwrap();
        let r = [rng.range(-2.0, 2.0), rng.range(-2.0, 2.0)];
        let mut want = [0.0; 16];
        rhs.eval(&mut ws, 0.0, &x, &r, &p, &mut want).unwrap();
        let mut dx = [0.0; 16];
        let cond = bicycle_rs::rhs(0.0, &x, &r, &pv, &mut dx);
        assert!(cond.is_finite() && cond >= 1.0, "condition {cond}");
        let scale = 1.0 + want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for k in 0..16 {
            assert!((dx[k] - want[k]).abs() <= 1e-13 * scale, "x'[{k}]: emitted {} vs eval {}", dx[k], want[k]);
        }
    }
}

/// The emitted batched code is the scalar emitted code run for several states side by side: bit for
/// bit the same `x'` and condition estimates, for batches shorter than, equal to and longer than its
/// lane width (the ten-link chain at random states, the bicycle at consistent ones).
#[test]
fn emitted_batches_give_the_scalar_emitted_function_bit_for_bit() {
    use symdyn::numeric::BATCH_LANES;
    let mut seed = 0x0ba7_c4e5_u64;
    let mut next = |a: f64, b: f64| {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        a + (b - a) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    let pc: [f64; 22] = std::array::from_fn(|_| next(0.5, 2.0));
    let bike = models::bicycle();
    let brhs = StateDerivative::new(&kane(&bike.model).unwrap()).unwrap();
    let bp = brhs.layout().parameters_from(&bike.benchmark()).unwrap();
    let pb: [f64; 26] = bp.values().try_into().unwrap();
    for m in [1, BATCH_LANES - 1, BATCH_LANES, BATCH_LANES + 1, 37] {
        let t: Vec<f64> = (0..m).map(|_| next(0.0, 1.0)).collect();
        // The chain: 22 states, one input.
        let x: Vec<f64> = (0..m * 22).map(|_| next(-2.0, 2.0)).collect();
        let r: Vec<f64> = (0..m).map(|_| next(-3.0, 3.0)).collect();
        let (mut dx, mut cond) = (vec![0.0; m * 22], vec![0.0; m]);
        npc10_batch_rs::rhs_batch(&t, &x, &r, &pc, &mut dx, &mut cond);
        for k in 0..m {
            let mut one = [0.0; 22];
            let c = npc10::rhs(t[k], x[k * 22..(k + 1) * 22].try_into().unwrap(), &[r[k]], &pc, &mut one);
            assert_eq!(c.to_bits(), cond[k].to_bits(), "chain state {k} of {m}");
            assert!(one.iter().zip(&dx[k * 22..]).all(|(a, b)| a.to_bits() == b.to_bits()), "chain state {k} of {m}");
        }
        // The bicycle: 16 states, two inputs, consistent states.
        let mut x = Vec::new();
        for _ in 0..m {
            let mut s = bike.upright(next(1.0, 8.0), &bp).unwrap();
            s[2] = next(-3.0, 3.0);
            s[3] = next(-0.4, 0.4);
            s[5] = next(-0.5, 0.5);
            s[8 + 3] = next(-1.0, 1.0);
            x.extend(brhs.make_consistent(0.0, &s, &bp).unwrap());
        }
        let r: Vec<f64> = (0..2 * m).map(|_| next(-2.0, 2.0)).collect();
        let (mut dx, mut cond) = (vec![0.0; m * 16], vec![0.0; m]);
        bicycle_batch_rs::rhs_batch(&t, &x, &r, &pb, &mut dx, &mut cond);
        for k in 0..m {
            let mut one = [0.0; 16];
            let rk = [r[2 * k], r[2 * k + 1]];
            let c = bicycle_rs::rhs(t[k], x[k * 16..(k + 1) * 16].try_into().unwrap(), &rk, &pb, &mut one);
            assert!(c.is_finite());
            assert_eq!(c.to_bits(), cond[k].to_bits(), "bicycle state {k} of {m}");
            assert!(one.iter().zip(&dx[k * 16..]).all(|(a, b)| a.to_bits() == b.to_bits()), "bicycle state {k} of {m}");
        }
    }
}

/// A NaN in the state reaches the pivots; the emitted code must say so by an infinite condition
/// estimate, as the C does (`f64::min` skips NaN, and the estimate came out 1 with NaN in `x'`).
#[test]
fn a_nan_state_gives_an_infinite_condition_estimate() {
    let p = [1.0, 0.1, 0.5, 0.01, 9.81];
    let mut dx = [0.0; 4];
    let cond = cart_pole_rs::rhs(0.0, &[0.0, f64::NAN, 0.0, 0.0], &[0.0], &p, &mut dx);
    assert_eq!(cond, f64::INFINITY, "dx = {dx:?}");
    let cond = cart_pole_rs::rhs(0.0, &[0.0, 0.3, 0.0, 0.0], &[0.0], &p, &mut dx);
    assert!(cond.is_finite() && cond >= 1.0);
    // The batch: one NaN lane among good ones.
    let n = symdyn::numeric::BATCH_LANES + 1;
    let nx = npc10_batch_rs::RHS_BATCH_STATES.len();
    let np = npc10_batch_rs::RHS_BATCH_PARAMETERS.len();
    let nr = npc10_batch_rs::RHS_BATCH_INPUTS.len();
    let params: Vec<f64> = (0..np).map(|k| 0.5 + 0.1 * k as f64).collect();
    let params: [f64; 22] = params.try_into().unwrap_or_else(|v: Vec<f64>| panic!("{} parameters", v.len()));
    let t = vec![0.0; n];
    let mut x = vec![0.1; n * nx];
    x[2 * nx + 1] = f64::NAN;
    let r = vec![0.0; n * nr];
    let mut dx = vec![0.0; n * nx];
    let mut cond = vec![0.0; n];
    npc10_batch_rs::rhs_batch(&t, &x, &r, &params, &mut dx, &mut cond);
    assert_eq!(cond[2], f64::INFINITY);
    assert!(cond.iter().enumerate().all(|(k, c)| k == 2 || c.is_finite()), "{cond:?}");
}
