//! A thin disc rolling without slip: Kane's equations with two dependent contact speeds, checked
//! against a second formulation (the center's velocity given by rolling, no dependent speeds) and
//! against Lagrange's equations with multipliers; the contact force from auxiliary speeds and from the
//! multipliers; then upright
//! steady rolling linearized in the independent states, and the critical spin rate found from the
//! eigenvalues.
//!
//! `cargo run --release --example rolling_disc`

use symdyn::dynamics::{Gravity, kane, lagrange};
use symdyn::models::{rolling_disc, rolling_disc_in_rates, rolling_disc_rolling};
use symdyn::numeric::{StateDerivative, eigenvalues};
use symdyn::symbolic::{Evaluator, linear_decompose};

fn main() -> Result<(), symdyn::Error> {
    // For the linearization: speeds that do not turn with the disc (its coordinate rates), the
    // contact speeds dependent.
    let t0 = std::time::Instant::now();
    let upright = rolling_disc_in_rates();
    let urhs = StateDerivative::new(&kane(&upright.model)?)?;
    let up = urhs.layout().parameters_from(&upright.parameters())?;
    let lin = |omega: f64| urhs.linearize(0.0, &upright.upright(omega), &[], &up);
    let first = lin(5.0)?;
    let setup = t0.elapsed();
    println!("equations, compilation and one linearization: {:.2} ms", setup.as_secs_f64() * 1e3);
    println!("independent states: {}", first.names.join(", "));

    // The disc as in sympy's test_kane5.py: speeds in the disc's frame, contact speeds dependent.
    let disc = rolling_disc();
    let rhs = StateDerivative::new(&kane(&disc.model)?)?;
    let p = rhs.layout().parameters_from(&disc.parameters())?;

    // The second formulation, at states the constraints allow.
    let direct = rolling_disc_rolling();
    let drhs = StateDerivative::new(&kane(&direct.model)?)?;
    let dp = drhs.layout().parameters_from(&direct.parameters())?;
    let lag = StateDerivative::new(&lagrange(&disc.model, Gravity::Potential)?)?;
    let lp = lag.layout().parameters_from(&disc.parameters())?;
    let mut worst: f64 = 0.0;
    for k in 0..5 {
        let s = k as f64;
        let guess = [0.3 * s, 0.2 - 0.1 * s, 1.0 + s, 0.5, -0.2, 0.4 - 0.2 * s, 3.0 + s, -0.3, 0.0, 0.0];
        let x = rhs.make_consistent(0.0, &guess, &p)?;
        let mut dx = [0.0; 10];
        rhs.eval(&mut rhs.workspace(), 0.0, &x, &[], &p, &mut dx)?;
        let xd = [x[0], x[1], x[2], x[5], x[6], x[7]];
        let mut dd = [0.0; 6];
        drhs.eval(&mut drhs.workspace(), 0.0, &xd, &[], &dp, &mut dd)?;
        for (a, b) in [dx[0], dx[1], dx[2], dx[5], dx[6], dx[7]].iter().zip(&dd) {
            worst = worst.max((a - b).abs());
        }
        // Lagrange's equations are in the rates: at the same motion (q, q'), against Kane's with the
        // rates as speeds.
        let xl: Vec<f64> = x[..5].iter().copied().chain(dx[..5].iter().copied()).collect();
        let (mut dl, mut dq) = ([0.0; 10], [0.0; 10]);
        lag.eval(&mut lag.workspace(), 0.0, &xl, &[], &lp, &mut dl)?;
        urhs.eval(&mut urhs.workspace(), 0.0, &xl, &[], &up, &mut dq)?;
        for (a, b) in dl.iter().zip(&dq) {
            worst = worst.max((a - b).abs());
        }
    }
    println!(
        "dependent speeds vs rolling given directly, Lagrange with multipliers vs Kane: max difference {worst:.3e}"
    );

    // The contact force two ways: Lagrange's multipliers (the constraints are the contact point's
    // horizontal velocity), and Kane's auxiliary speeds at the contact in the second formulation.
    let x = rhs.make_consistent(0.0, &[0.4, 0.3, 0.0, 0.0, 0.0, 0.5, 6.0, -0.4, 0.0, 0.0], &p)?;
    let mut dx = [0.0; 10];
    rhs.eval(&mut rhs.workspace(), 0.0, &x, &[], &p, &mut dx)?;
    let xl: Vec<f64> = x[..5].iter().chain(&dx[..5]).copied().collect();
    let lambda = lag.multipliers(0.0, &xl, &[], &lp)?;
    let deom = kane(&direct.model)?;
    let forces: Vec<_> = direct.contact_force.iter().map(|s| s.expr()).collect();
    let (rest, coeffs) = linear_decompose(deom.auxiliary_equations(), &forces)?;
    let mut roots = rest;
    roots.extend(coeffs.into_iter().flatten());
    let mut b = direct.parameters();
    let mut dd = [0.0; 6];
    let xd = [x[0], x[1], x[2], x[5], x[6], x[7]];
    drhs.eval(&mut drhs.workspace(), 0.0, &xd, &[], &dp, &mut dd)?;
    for i in 0..3 {
        b.set(&direct.q[i], xd[i]).set(&direct.u[i], xd[3 + i]).set_derivative(&direct.u[i], 1, dd[3 + i]);
        b.set_derivative(&direct.q[i], 1, dd[i]);
    }
    let v = Evaluator::new(&roots).eval(&b)?;
    let g = nalgebra::Matrix3::from_fn(|r, c| v[3 + 3 * r + c]);
    let f = g
        .lu()
        .solve(&nalgebra::Vector3::new(-v[0], -v[1], -v[2]))
        .expect("the auxiliary equations determine the force");
    println!(
        "contact force (y_x, y_y, n_z): auxiliary speeds [{:.9}, {:.9}, {:.9}] N, Lagrange multipliers [{:.9}, {:.9}] N",
        f[0], f[1], f[2], lambda[0], lambda[1]
    );

    let omega_c = upright.critical_spin_rate(&urhs, &up, 0.1, 20.0)?;
    for omega in [omega_c * 0.5, omega_c * 2.0] {
        let ev = eigenvalues(&lin(omega)?.a)?;
        let max_re = ev.iter().map(|l| l.re).fold(f64::MIN, f64::max);
        println!("spin rate {omega:.3} rad/s: largest real part of an eigenvalue {max_re:.6}");
    }
    println!("critical spin rate: {omega_c:.12} rad/s");
    Ok(())
}
