//! A small deterministic generator shared by the tests on random meshes (tests must not
//! depend on a crate's RNG stream).
#![allow(dead_code)]

use glam::DVec3;

/// A linear congruential generator (Knuth's MMIX constants).
pub struct Lcg(pub u64);

impl Lcg {
    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `0..n`.
    pub fn below(&mut self, n: usize) -> u32 {
        (self.unit() * n as f64) as u32 % n as u32
    }

    /// Uniform in the cube [0, scale)³.
    pub fn point(&mut self, scale: f64) -> DVec3 {
        DVec3::new(self.unit(), self.unit(), self.unit()) * scale
    }
}
