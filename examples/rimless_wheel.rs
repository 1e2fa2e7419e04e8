//! McGeer's rimless wheel rolling down a slope on compliant contact: a hub of mass `m` (and a small
//! inertia `I`) with ten massless spokes of length `l`, each foot a point contact against the slope
//! (Hunt-Crossley, nearly plastic, with Coulomb friction that holds the stance foot). Started away
//! from the limit cycle, it settles onto it; the step period (between successive feet's onsets,
//! stepped onto as events) is compared with the analytic one.
//!
//! The analytic cycle (rigid, plastic impacts, no slip): between impacts the wheel pivots on its
//! foot as an inverted pendulum, `J theta'' = m g l sin theta` with `J = I + m l^2`, the stance leg
//! going from `gamma - alpha` to `gamma + alpha` from the vertical (`alpha = pi / N`, `gamma` the
//! slope); at impact the angular momentum about the new foot is kept: `w+ = eta w-`,
//! `eta = (m l^2 cos 2 alpha + I) / J`. The fixed point is `w-^2 (1 - eta^2) = 4 (m g l / J) sin gamma
//! sin alpha`, and the period `T = integral of d theta / w(theta)` over the stance (Gauss-Legendre on
//! the energy's `w(theta)`). Prints:
//!
//! `rimless_wheel steps=<> period=<simulated> analytic=<> rel_err=<> w_minus=<> w_minus_analytic=<>`
//!
//! `cargo run --release --example rimless_wheel`

use std::f64::consts::PI;
use symdyn::dynamics::kane;
use symdyn::integrate::{Direction, Event, Output, Radau5};
use symdyn::numeric::{MechanicalSystem, Outputs, StateDerivative};
use symdyn::symbolic::{Expr, Symbol};
use symdyn::system::{Collider, Contact, Friction, HuntCrossley, Inertia, Joint, Plane, System, xyz};

const N: usize = 10;
const M: f64 = 1.0;
const L: f64 = 1.0;
const I_HUB: f64 = 0.01;
const G: f64 = 9.81;
const SLOPE: f64 = 0.15;

/// The analytic limit cycle: the angular speed just before impact and the stance period.
fn analytic() -> (f64, f64) {
    let alpha = PI / N as f64;
    let j = I_HUB + M * L * L;
    let eta = (M * L * L * (2.0 * alpha).cos() + I_HUB) / j;
    let k = M * G * L / j;
    let w_minus = (4.0 * k * SLOPE.sin() * alpha.sin() / (1.0 - eta * eta)).sqrt();
    let w_plus = eta * w_minus;
    let (a, b) = (SLOPE - alpha, SLOPE + alpha);
    // Gauss-Legendre, 40 points (the integrand is smooth: w stays well above zero).
    let nodes = gauss_legendre(40);
    let period = nodes
        .iter()
        .map(|(x, wt)| {
            let theta = 0.5 * (a + b) + 0.5 * (b - a) * x;
            let w = (w_plus * w_plus + 2.0 * k * (a.cos() - theta.cos())).sqrt();
            0.5 * (b - a) * wt / w
        })
        .sum();
    (w_minus, period)
}

/// Gauss-Legendre nodes and weights on [-1, 1], by Newton on the Legendre polynomial.
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

fn main() -> Result<(), symdyn::Error> {
    let alpha = PI / N as f64;
    let [m, l, i_hub, k, c, mu, g, gamma] = ["m", "l", "I", "k", "c", "mu", "g", "gamma"].map(Symbol::constant);
    let mut sys = System::new();
    let wheel = sys.rigid_body("wheel", &m, Inertia::principal(&i_hub, &i_hub, &i_hub))?;
    // Rotation about x, translation along y (down the slope) and z (out of it).
    sys.join(Joint::planar("w", sys.ground(), wheel))?;
    let slope = Plane::new(sys.origin(), sys.newtonian().z())?;
    for s in 0..N {
        // Spoke s points at beta_s = alpha - pi/2 + 2 alpha s in the wheel's y-z plane.
        let beta = Expr::from(alpha - PI / 2.0 + 2.0 * alpha * s as f64);
        let foot = sys.point(wheel, &format!("foot{s}"), xyz(0, &l * beta.cos(), &l * beta.sin()))?;
        let law = HuntCrossley::new(&k, 1, &c);
        sys.add(
            &Contact::with_ground(wheel, Collider::sphere(&foot, 0), slope.clone(), law)
                .friction(Friction::new(&mu, 1e-4)),
        )?;
    }
    // Gravity tilted by the slope: down it along y, into it along z.
    let n = sys.newtonian().clone();
    sys.gravity((n.y() * gamma.expr().sin() - n.z() * gamma.expr().cos()) * g.expr());
    let eom = kane(&sys.build()?)?;
    let rhs = StateDerivative::new(&eom)?;
    let p = rhs
        .layout()
        .bind()
        .set(&m, M)
        .set(&l, L)
        .set(&i_hub, I_HUB)
        .set(&k, 1e6)
        .set(&c, 300.0)
        .set(&mu, 1.5)
        .set(&g, G)
        .set(&gamma, SLOPE)
        .finish()?;
    let gaps: Vec<(String, Expr)> = sys.gaps().to_vec();
    let gap_out = Outputs::new(&eom, &gaps)?;

    // Start on foot 0 just after an impact, a fifth faster than the cycle: hub at
    // (-l sin alpha, l cos alpha) from the foot, turning at -w (clockwise, rolling down +y).
    let (w_minus, period) = analytic();
    let w0 = 1.2 * w_minus;
    let names = rhs.layout().state_names();
    let mut x0 = vec![0.0; names.len()];
    for (i, name) in names.iter().enumerate() {
        x0[i] = match name.as_str() {
            "q1_w" => -L * alpha.sin(),
            "q2_w" => L * alpha.cos() - M * G / 1e6,
            "u0_w" => -w0,
            "u1_w" => w0 * L * alpha.cos(),
            "u2_w" => w0 * L * alpha.sin(),
            _ => 0.0,
        };
    }
    let mut events: Vec<Event<'_>> = (0..N)
        .map(|s| {
            let (out, p) = (gap_out.clone(), p.clone());
            let mut ws = out.workspace();
            let mut y = vec![0.0; N];
            Event::step_onto(move |t, x: &[f64]| {
                out.eval(&mut ws, t, x, &[], &p, &[], &mut y).map_or(f64::NAN, |_| y[s])
            })
            .direction(Direction::Falling)
        })
        .collect();
    let mut run = MechanicalSystem::new(&rhs, &p);
    let t_end = 60.0 * period;
    let traj = Radau5::new(1e-8, 1e-10)
        .with_max_step(period / 20.0)
        .integrate(&mut run, 0.0, &x0, t_end, &Output::every(1), &mut events)
        .map_err(|f| f.error)?;
    let impacts: Vec<f64> = traj.events().iter().map(|e| e.1).collect();
    let steps = impacts.len();
    // The last ten steps' mean period and the angular speed just before the last impact.
    let last: Vec<f64> = impacts.windows(2).rev().take(10).map(|w| w[1] - w[0]).collect();
    let simulated = last.iter().sum::<f64>() / last.len().max(1) as f64;
    let u0 = names.iter().position(|n| n == "u0_w").expect("the wheel's rate");
    let before = impacts.last().copied().unwrap_or(f64::NAN);
    let w_sim = traj.samples().filter(|(t, _)| *t < before).last().map_or(f64::NAN, |(_, x)| -x[u0]);
    println!(
        "rimless_wheel steps={steps} period={simulated:.6} analytic={period:.6} rel_err={:.2e} w_minus={w_sim:.5} w_minus_analytic={w_minus:.5}",
        (simulated - period).abs() / period
    );
    Ok(())
}
