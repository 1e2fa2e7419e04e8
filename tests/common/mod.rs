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
