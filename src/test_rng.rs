//! The unit tests' deterministic random numbers: one 64-bit linear congruential generator
//! (Knuth's MMIX constants), the same stream on every platform.

/// A linear congruential generator; the field is its state (the seed to start with).
pub(crate) struct Lcg(pub(crate) u64);

impl Lcg {
    /// Advances the state and returns it.
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0
    }

    /// A number in `[0, 1)` from the state's top 53 bits.
    pub(crate) fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A number below `n` from the state's top 31 bits.
    pub(crate) fn below(&mut self, n: u64) -> u64 {
        (self.next_u64() >> 33) % n
    }
}
