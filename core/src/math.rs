//! The one place that chooses the math backend (after glam's `f32/math.rs`).
//!
//! `core` has no `sqrt`, `exp` or `powf` for floats on stable Rust in `no_std`, so every float function
//! the tracer needs goes through `libm` here. Nothing else in the crate calls `libm` directly. The `f64`
//! functions that only `f64` as a numeric type needs come with its feature, `f64`; `sqrt`, `tan`, `atan2`
//! and `sin_cos` serve set-up code of every numeric type.

#[inline(always)]
pub(crate) fn sqrtf(x: f32) -> f32 {
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    return sqrtf_by_division(x);
    #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
    libm::sqrtf(x)
}

/// `sqrt(x)` correctly rounded, equal to `libm::sqrtf` for every input, for ARM with a hardware FPU
/// (`eabihf`: the Cortex-M4F), where stable Rust in `no_std` has no way to the `vsqrt.f32` instruction
/// and libm's integer square root takes more instructions: two Newton steps with the FPU's division
/// estimate the root's 24-bit significand `q`, and an exact integer remainder (one 32-bit multiply)
/// corrects it to the nearest. Positive normal inputs only; zeros, subnormals, negatives, infinities and
/// NaN go to libm. The estimate depends only on the significand and the exponent's parity, so the test
/// over `[1, 4)` (below) covers every estimate; all 2^32 inputs by an ignored test.
#[cfg_attr(not(all(target_arch = "arm", target_abi = "eabihf")), allow(dead_code))]
#[inline]
pub(crate) fn sqrtf_by_division(x: f32) -> f32 {
    const FRACTION: u32 = 0x007f_ffff;
    const ONE: u32 = 0x0080_0000;
    let bits = x.to_bits();
    // Sign 0 and a biased exponent in 1..=254.
    if bits.wrapping_sub(ONE) >= 0x7f00_0000 {
        return libm::sqrtf(x);
    }
    let e = (bits >> 23) as i32 - 127;
    let odd = (e & 1) as u32;
    // x = z 2^(e - odd) with z in [1, 4), so sqrt(x) = sqrt(z) 2^((e - odd) / 2), sqrt(z) in [1, 2).
    let z = f32::from_bits((bits & FRACTION) | ((127 + odd) << 23));
    // Within 4% by halving the exponent in the bits (the constant is tuned on [1, 4) for the fewest
    // corrections below), then two Newton steps: within 4 units of the significand's last place.
    let mut y = f32::from_bits((z.to_bits() >> 1) + 0x1fbb_a000);
    y = 0.5 * (y + z / y);
    y = 0.5 * (y + z / y);
    // The root's significand is round(sqrt(n)) for the integer n = z 2^46; q, y's significand (an
    // integer below 2^25), estimates it within 4, so r = n - q^2 is below 2^28 in magnitude and its low 32
    // bits are all of it.
    let mut q = (y * 8_388_608.0) as u32;
    let mut r = (((bits & FRACTION) | ONE) << (23 + odd)).wrapping_sub(q.wrapping_mul(q)) as i32;
    // q = round(sqrt(n)) exactly when q^2 - q < n <= q^2 + q (n is an integer, so never a tie).
    while r > q as i32 {
        r -= 2 * q as i32 + 1;
        q += 1;
    }
    while r <= -(q as i32) {
        q -= 1;
        r += 2 * q as i32 + 1;
    }
    // q in [2^23, 2^24) (sqrt(n) < 2^24 - 1/2): its leading bit adds the 1 taken off the exponent.
    f32::from_bits(((((e - odd as i32) / 2 + 126) as u32) << 23) + q)
}

#[inline(always)]
pub(crate) fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}
#[inline(always)]
pub(crate) fn expf(x: f32) -> f32 {
    libm::expf(x)
}
#[cfg(feature = "f64")]
#[inline(always)]
pub(crate) fn exp(x: f64) -> f64 {
    libm::exp(x)
}
#[inline(always)]
pub(crate) fn logf(x: f32) -> f32 {
    libm::logf(x)
}
#[cfg(feature = "f64")]
#[inline(always)]
pub(crate) fn log(x: f64) -> f64 {
    libm::log(x)
}
#[inline(always)]
pub(crate) fn powf(x: f32, y: f32) -> f32 {
    libm::powf(x, y)
}
#[cfg(feature = "f64")]
#[inline(always)]
pub(crate) fn pow(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}
#[inline(always)]
pub(crate) fn floorf(x: f32) -> f32 {
    libm::floorf(x)
}
#[cfg(feature = "f64")]
#[inline(always)]
pub(crate) fn floor(x: f64) -> f64 {
    libm::floor(x)
}
#[inline(always)]
pub(crate) fn tan(x: f64) -> f64 {
    libm::tan(x)
}
#[inline(always)]
pub(crate) fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    (libm::sin(x), libm::cos(x))
}

/// `atan2` of the float types by type, so that `Real`'s float implementations pick `atan2f` for `f32`.
pub(crate) trait Atan2: Sized {
    fn atan2(y: Self, x: Self) -> Self;
}
impl Atan2 for f32 {
    #[inline(always)]
    fn atan2(y: f32, x: f32) -> f32 {
        libm::atan2f(y, x)
    }
}
#[cfg(feature = "f64")]
impl Atan2 for f64 {
    #[inline(always)]
    fn atan2(y: f64, x: f64) -> f64 {
        libm::atan2(y, x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(bits: u32) {
        let x = f32::from_bits(bits);
        let (got, want) = (sqrtf_by_division(x), libm::sqrtf(x));
        assert!(
            got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
            "sqrt({x:e}) (bits {bits:#010x}): {got:e}, libm {want:e}"
        );
    }

    /// Equal to libm's (correctly rounded) square root over six whole binades, three of each exponent
    /// parity (`[1, 4)`, the lowest normals, the highest), every 97th input elsewhere, and the specials.
    #[test]
    fn sqrt_by_division_equals_libm() {
        for start in [0x3f80_0000u32, 0x0080_0000, 0x7e80_0000] {
            for bits in start..start + 0x0100_0000 {
                check(bits);
            }
        }
        for bits in (0..=u32::MAX).step_by(97) {
            check(bits);
        }
        for x in [
            0.0f32,
            -0.0,
            f32::MIN_POSITIVE,
            f32::MIN_POSITIVE.next_down(),
            1e-45,
            -1e-45,
            -1.0,
            -f32::MIN_POSITIVE,
            f32::MAX,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
            1.0,
            4.0,
            2.0,
            0.25,
        ] {
            check(x.to_bits());
            check(x.next_up().to_bits());
            check(x.next_down().to_bits());
        }
    }

    /// All 2^32 inputs (a few minutes: `cargo test --release -p snell-core -- --ignored sqrt`).
    #[test]
    #[ignore]
    fn sqrt_by_division_equals_libm_everywhere() {
        for bits in 0..=u32::MAX {
            check(bits);
        }
    }
}
