//! What the system tests share: a small deterministic generator (xorshift), so every run draws the same
//! states and parameters.

/// Xorshift64: `next()` in [0, 1).
pub struct Rng(pub u64);

impl Rng {
    /// The next value in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// The next value in [a, b).
    #[allow(dead_code)]
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
}

/// A consistent state of the Whipple bicycle: upright running at 0.5-9 m/s, heading, roll, steer and
/// their rates drawn, the dependent coordinates and speeds solved for.
#[allow(dead_code)]
pub fn bicycle_state(
    bike: &symdyn::models::Bicycle,
    rhs: &symdyn::numeric::StateDerivative,
    p: &symdyn::numeric::Parameters,
    rng: &mut Rng,
) -> Vec<f64> {
    let mut x = bike.upright(rng.range(0.5, 9.0), p).unwrap();
    x[2] = rng.range(-3.0, 3.0); // yaw
    x[3] = rng.range(-0.5, 0.5); // roll
    x[5] = rng.range(-0.6, 0.6); // steer
    x[8 + 3] = rng.range(-1.0, 1.0);
    x[8 + 5] = rng.range(-2.0, 2.0);
    rhs.make_consistent(0.0, &x, p).unwrap()
}
