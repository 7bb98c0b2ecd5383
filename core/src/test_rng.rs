//! The seeded generator of the core's unit tests: SplitMix64 (Steele, Lea and Flood 2014), the same
//! sequence as `snell_tests::SplitMix64` of the integration suites, which the core's own tests cannot use.

use crate::real::Real;
use crate::vec3::Vec3;

/// SplitMix64 from its state; a failing test prints the seed it started from.
pub(crate) struct Rng(pub(crate) u64);

impl Rng {
    /// Uniform in `[0, 1)`, on a grid of `2^-53`.
    pub(crate) fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub(crate) fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }

    /// A point within `spread` of `c` on each axis.
    pub(crate) fn point<R: Real>(&mut self, c: [f64; 3], spread: f64) -> Vec3<R> {
        Vec3::from_f64([
            c[0] + self.range(-spread, spread),
            c[1] + self.range(-spread, spread),
            c[2] + self.range(-spread, spread),
        ])
    }
}
