//! A hardened steel ball (10 mm radius) dropped from 0.5 m onto a steel floor, bouncing 1,000 times:
//! Hertz's contact stiffness with Hunt and Crossley's dissipation, gravity throughout, simulated by
//! Dormand-Prince stepping exactly onto each contact's onset and release (`Event::step_onto` on the
//! contact's gap). Prints one line:
//!
//! `bounce n=<bounces> missed=<contacts missed> energy_err=<max relative error per bounce>`
//!
//! - `n`: the releases recorded (each a bounce completed);
//! - `missed`: the bounces the closed form's schedule expects that the run did not show as an onset
//!   followed by a release, plus any flight that sank below the floor by more than the contact's
//!   largest penetration;
//! - `energy_err`: over all bounces, `|E_out - E_closed| / E_in`, where `E_in` and `E_out` are the
//!   ball's kinetic energy at onset and release (the gap is zero at both) and `E_closed` the energy
//!   at the exit speed of Hunt and Crossley's law from the impact speed, the root of
//!   `c (v_out + v_in) = ln((1 + c v_in) / (1 - c v_out))` (exact without gravity; gravity's share
//!   during the 50 us contact is about `2 g c t_c = 1e-7` of the energy).
//!
//! `cargo run --release --example bouncing_ball`

use std::time::Instant;
use symdyn::dynamics::kane;
use symdyn::integrate::{Direction, DormandPrince, Event, Output};
use symdyn::numeric::{MechanicalSystem, Outputs, StateDerivative};
use symdyn::symbolic::{Expr, Symbol};
use symdyn::system::{Collider, Contact, HuntCrossley, Joint, Plane, System, xyz};

const BOUNCES: usize = 1000;
const RADIUS: f64 = 0.01;
const DROP: f64 = 0.5;
const G: f64 = 9.81;
/// Hunt and Crossley's dissipation (s/m): a restitution of 0.9996 at the first impact.
const C: f64 = 2e-4;

/// The exit speed from an impact at `v` (root in `(0, v)` of the law's energy balance, by bisection on
/// the cancellation-free form `[ln(1 - c s) + c s] - [ln(1 + c v) - c v] = 0`).
fn exit_speed(c: f64, v: f64) -> f64 {
    let f = |s: f64| ((-c * s).ln_1p() + c * s) - ((c * v).ln_1p() - c * v);
    let (mut lo, mut hi) = (0.0, v);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if f(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    0.5 * (lo + hi)
}

fn main() -> Result<(), symdyn::Error> {
    // Steel: density 7850 kg/m^3, E = 200 GPa, nu = 0.3; ball on a flat: k = (4/3) E* sqrt(R) with
    // E* = E / (2 (1 - nu^2)).
    let mass = 7850.0 * 4.0 / 3.0 * std::f64::consts::PI * RADIUS.powi(3);
    let e_star = 200e9 / (2.0 * (1.0 - 0.3f64.powi(2)));
    let stiffness = 4.0 / 3.0 * e_star * RADIUS.sqrt();

    let [m, r, k, c, g] = ["m", "r", "k", "c", "g"].map(Symbol::constant);
    let mut sys = System::new();
    let ball = sys.particle("ball", &m)?;
    sys.join(Joint::prismatic("z", sys.ground(), ball).axis(xyz(0, 0, 1)))?;
    let floor = Plane::new(sys.origin(), sys.newtonian().z())?;
    let law = HuntCrossley::new(&k, Expr::rational(3, 2), &c);
    sys.add(&Contact::with_ground(ball, Collider::sphere(&sys.mass_center(ball)?, &r), floor, law))?;
    let down = -(sys.newtonian().z() * &g);
    sys.gravity(down);
    sys.units(&[(&m, "kg"), (&r, "m")]);
    let eom = kane(&sys.build()?)?;
    let rhs = StateDerivative::new(&eom)?;
    let p = rhs.layout().bind().set(&m, mass).set(&r, RADIUS).set(&k, stiffness).set(&c, C).set(&g, G).finish()?;
    let gap = Outputs::new(&eom, &[("gap", sys.gaps()[0].1.clone())])?;

    // The closed form's schedule: the first impact at sqrt(2 h / g), then flights of 2 v / g at each
    // exit speed; the run ends halfway through the flight after the last bounce.
    let mut v = (2.0 * G * DROP).sqrt();
    let mut t_end = (2.0 * DROP / G).sqrt();
    let mut speeds = Vec::with_capacity(BOUNCES);
    for _ in 0..BOUNCES {
        v = exit_speed(C, v);
        speeds.push(v);
        t_end += 2.0 * v / G;
    }
    t_end -= speeds[BOUNCES - 1] / G;

    let event = |direction: Direction| {
        let (gap, p) = (gap.clone(), p.clone());
        let mut ws = gap.workspace();
        Event::step_onto(move |t, x: &[f64]| {
            let mut y = [0.0];
            gap.eval(&mut ws, t, x, &[], &p, &[], &mut y).map_or(f64::NAN, |_| y[0])
        })
        .direction(direction)
    };
    let mut events = [event(Direction::Falling), event(Direction::Rising)];
    let mut run = MechanicalSystem::new(&rhs, &p);
    let started = Instant::now();
    let traj = DormandPrince::new(1e-11, 1e-14)
        .with_max_steps(10_000_000)
        .integrate(&mut run, 0.0, &[DROP + RADIUS, 0.0], t_end, &Output::every(1), &mut events)
        .map_err(|f| f.error)?;
    let elapsed = started.elapsed();

    // Each event's state: the run stepped onto it, so a sample sits at its time.
    let mut at = std::collections::HashMap::new();
    for (t, x) in traj.samples() {
        at.insert(t.to_bits(), x[1]);
    }
    let speed_at = |t: f64| at.get(&t.to_bits()).copied().map(f64::abs);
    let mut n = 0;
    let mut broken = 0;
    let mut worst: f64 = 0.0;
    let mut onset: Option<f64> = None;
    for &(index, t) in traj.events() {
        match (index, onset) {
            (0, None) => onset = speed_at(t),
            (1, Some(v_in)) => {
                let v_out = speed_at(t).unwrap_or(f64::NAN);
                let closed = exit_speed(C, v_in);
                worst = worst.max(((v_out * v_out - closed * closed) / (v_in * v_in)).abs());
                n += 1;
                onset = None;
            }
            // An onset after an onset, or a release with none before it.
            _ => broken += 1,
        }
    }
    // The deepest penetration a bounce reaches (k d^(5/2) / (5/2) = m v^2 / 2 at the first impact,
    // the fastest): lower than that is a ball through the floor.
    let v0 = (2.0 * G * DROP).sqrt();
    let deepest = (2.5 * 0.5 * mass * v0 * v0 / stiffness).powf(0.4);
    let sank = traj.samples().filter(|(_, x)| x[0] < RADIUS - 1.5 * deepest).count();
    let missed = BOUNCES.abs_diff(n) + broken + sank;
    let (steps, rejected, _) = traj.step_stats();
    println!(
        "# steel ball r = {RADIUS} m, m = {mass:.5} kg, k = {stiffness:.4e} N/m^1.5, c = {C} s/m; \
         {steps} steps ({rejected} rejected) in {:.1} ms to t = {t_end:.2} s",
        elapsed.as_secs_f64() * 1e3
    );
    println!("bounce n={n} missed={missed} energy_err={worst:.3e}");
    Ok(())
}
