//! Fixed point: [`Fixed`], a Q16.16 number (the `fixed` crate's `I16F16`) that implements [`Real`], so the
//! one tracer runs on FPU-less microcontrollers.
//!
//! # Formats per quantity
//! Values are stored as Q16.16: 32 bits, range +-32768, resolution 2^-16 = 1.5e-5. Intermediates that
//! would overflow or lose precision in Q16.16 are wider:
//! - products are formed as 64-bit integers and rounded once (`mul`, `div`);
//! - dot products ([`Real::dot3`]) and lengths ([`Real::norm3`]) accumulate the three 64-bit products before
//!   rounding, so `|v|^2` may exceed the Q16.16 range on the way to `|v|`;
//! - `exp`, `ln` and powers work in Q32.32 internally.
//!
//! All operations saturate instead of wrapping; [`Real::is_saturated`] tells a value at the edge of the
//! range, and the tracer counts saturated hits and samples in [`crate::Stats::saturations`].
//!
//! # Error model
//! A chain of `n` operations producing a value of size `m` is off by at most `n (1 + |m|)` units in the last
//! place ([`Real::rounding_error`]): one LSB of rounding per operation, plus the relative error that unit
//! directions (quantised to one LSB per component) carry into positions along a ray. Hit-point error
//! bounds, and so the offsets of new rays, follow from it: a hit 10 units from the origin is offset by about
//! `7 * 11` LSB, 1.2e-3 units, derived and not tuned per scene.
//!
//! # Working range ([`Real::LIMITS`])
//! Coordinates within +-1000, radii up to 90 (the sphere test forms `|f|^2` for origins within `2r` of
//! the centre, `4 r^2 < 32768`), features of at least 0.01 (a hundred times the offset of a new ray near
//! the origin). Scenes outside it are refused at load with the offending object.

use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

use fixed::types::I16F16;

use crate::real::{Limits, Real, RoundOff};

/// A Q16.16 fixed-point number.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Fixed(pub I16F16);

const FRAC: u32 = 16;
const ONE_BITS: i32 = 1 << FRAC;

#[inline(always)]
fn sat(v: i64) -> i32 {
    if v > i32::MAX as i64 {
        i32::MAX
    } else if v < i32::MIN as i64 {
        i32::MIN
    } else {
        v as i32
    }
}

/// Whether the target has no 32x32->64-bit multiply: ARMv6-M (Cortex-M0/M0+/M1), recognised by its lack
/// of 32-bit compare-and-swap, which every other Arm target Snell builds for (ARMv7-M and up) has. There a
/// 64-bit product is a call to `__aeabi_lmul` (a 64x64-bit multiply), and Snell builds its products from
/// four 16x16->32-bit ones instead ([`mul_wide_partial`]); elsewhere it keeps the `i64` product (`smull`
/// on the Cortex-M4F). Both give the same bits (`tests::partial_products_equal_the_wide_product`).
macro_rules! if_no_long_multiply {
    ($partial:expr, $wide:expr) => {{
        #[cfg(all(target_arch = "arm", not(target_has_atomic = "32")))]
        {
            $partial
        }
        #[cfg(not(all(target_arch = "arm", not(target_has_atomic = "32"))))]
        {
            $wide
        }
    }};
}

/// The exact product `a b` of two 32-bit values.
#[inline(always)]
fn mul_wide(a: i32, b: i32) -> i64 {
    if_no_long_multiply!(mul_wide_partial(a, b), a as i64 * b as i64)
}

/// `(a b + 2^15) >> 16`, the Q16.16 product rounded to nearest (ties up), saturated.
#[inline(always)]
fn mul_round(a: i32, b: i32) -> i32 {
    if_no_long_multiply!(
        mul_round_sat_partial(a, b),
        sat((a as i64 * b as i64 + (1 << (FRAC - 1))) >> FRAC)
    )
}

/// The halves of `a`: `a = h 2^16 + l` with `h` in `[-2^15, 2^15)` (signed) and `l` in `[0, 2^16)`.
#[inline(always)]
fn halves(a: i32) -> (i32, i32) {
    (a >> 16, a & 0xffff)
}

/// [`mul_wide`] from four 16x16-bit products, each of which fits 32 bits (`muls` on ARMv6-M), summed in
/// 32-bit words: with `a = ah 2^16 + al`, `b = bh 2^16 + bl` ([`halves`]),
/// `a b = (ah bh + (ah bl >> 16) + (al bh >> 16)) 2^32 + al bl + ((ah bl mod 2^16) << 16) +
/// ((al bh mod 2^16) << 16)` (arithmetic shifts), where `|ah bh| <= 2^30`, `ah bl` and `al bh` lie in
/// `(-2^31, 2^31)` and `al bl < 2^32`, the low words' carries going into the high word (24 instructions;
/// 28 when the middle terms were summed as an `i64`). Not inlined, as [`mul_round_sat_partial`].
#[inline(never)]
#[cfg_attr(
    not(all(target_arch = "arm", not(target_has_atomic = "32"))),
    allow(dead_code)
)]
pub(crate) fn mul_wide_partial(a: i32, b: i32) -> i64 {
    let ((ah, al), (bh, bl)) = (halves(a), halves(b));
    let (m1, m2) = (ah * bl, al * bh);
    let (lo, c1) = ((al as u32) * (bl as u32)).overflowing_add((m1 as u32) << 16);
    let (lo, c2) = lo.overflowing_add((m2 as u32) << 16);
    let hi = (ah * bh) + (m1 >> 16) + (m2 >> 16) + c1 as i32 + c2 as i32;
    ((hi as i64) << 32) | lo as i64
}

/// The Q16.16 dot product `(a . b + 2^15) >> 16` of raw values (the products summed exactly, rounded
/// once, saturated): what [`Real::dot3`] calls on ARMv6-M. Where all six operands lie in `[-2^22, 2^22)`
/// (below 64 in magnitude, as directions and most coordinates are) it is formed in 32-bit words: with
/// `a = ah 2^16 + al` and `b = bh 2^16 + bl` ([`halves`]), `a b = (a bh + ah bl) 2^16 + al bl`, where
/// `|a bh| <= 2^28` and `|ah bl| < 2^22`, so the three terms' `H = sum (a bh + ah bl)` stays below `2^30`,
/// and the low products `l = al bl < 2^32` are summed as their high and low halves `L_hi`, `L_lo` (each
/// below `3 2^16`). Then `sum a b = (H + L_hi) 2^16 + L_lo` with `L_lo >= 0`, and
/// `(sum a b + 2^15) >> 16 = H + L_hi + ((L_lo + 2^15) >> 16)` exactly, with no saturation possible:
/// nine 16x16-bit products and no 64-bit addition, where three [`mul_wide_partial`] calls took twelve
/// and three 64-bit sums. Otherwise it sums those three calls.
#[inline(never)]
#[cfg_attr(
    not(all(target_arch = "arm", not(target_has_atomic = "32"))),
    allow(dead_code)
)]
pub(crate) fn dot3_partial(a: [i32; 3], b: [i32; 3]) -> i32 {
    let small = |x: i32| x.wrapping_add(1 << 22) as u32;
    if (small(a[0]) | small(a[1]) | small(a[2]) | small(b[0]) | small(b[1]) | small(b[2])) >> 23
        == 0
    {
        // Unrolled by hand: the size-optimised build keeps a loop, with its counters spilled.
        let term = |a: i32, b: i32| {
            let (bh, bl) = halves(b);
            let l = ((a & 0xffff) as u32) * (bl as u32);
            (a * bh + (a >> 16) * bl, l >> 16, l & 0xffff)
        };
        let (h0, hi0, lo0) = term(a[0], b[0]);
        let (h1, hi1, lo1) = term(a[1], b[1]);
        let (h2, hi2, lo2) = term(a[2], b[2]);
        let lo = lo0 + lo1 + lo2 + (1 << (FRAC - 1));
        return h0 + h1 + h2 + (hi0 + hi1 + hi2 + (lo >> FRAC)) as i32;
    }
    let s = mul_wide_partial(a[0], b[0])
        .wrapping_add(mul_wide_partial(a[1], b[1]))
        .wrapping_add(mul_wide_partial(a[2], b[2]));
    sat(s.wrapping_add(1 << (FRAC - 1)) >> FRAC)
}

/// The Q16.16 dot product of raw values from `i64` products (`smull` on the Cortex-M4F), rounded once and
/// saturated. Wrapping: only three products of operands far beyond the working range (about `2^62` each,
/// every component over 26,000) could overflow `i64`; this says what release builds always did, and
/// [`dot3_partial`] does the same.
#[inline(always)]
#[cfg_attr(
    all(target_arch = "arm", not(target_has_atomic = "32")),
    allow(dead_code)
)]
fn dot3_wide(a: [i32; 3], b: [i32; 3]) -> i32 {
    let s = (a[0] as i64 * b[0] as i64)
        .wrapping_add(a[1] as i64 * b[1] as i64)
        .wrapping_add(a[2] as i64 * b[2] as i64);
    sat(s.wrapping_add(1 << (FRAC - 1)) >> FRAC)
}

/// [`mul_round`] from 16x16-bit products, saturated: what `*` calls on ARMv6-M. With the halves of
/// [`mul_wide_partial`], `a b = q 2^16 + l` where `q = ah bh 2^16 + ah bl + al bh` and `l = al bl`, and
/// `(q 2^16 + l + 2^15) >> 16 = q + ((l + 2^15) >> 16)` exactly, since `q 2^16` is a multiple of `2^16`, and `l + 2^15 <= (2^16 - 1)^2 + 2^15 < 2^32` does not overflow; the sum is formed
/// in 32-bit words. Not inlined: inlined at every product the micro:bit firmware's code grows by about
/// 15 KB, past its flash, and the call is no slower (fewer registers spilled).
#[inline(never)]
#[cfg_attr(
    not(all(target_arch = "arm", not(target_has_atomic = "32"))),
    allow(dead_code)
)]
pub(crate) fn mul_round_sat_partial(a: i32, b: i32) -> i32 {
    // In 32-bit words: q + ((l + 2^15) >> 16) = ah bh 2^16 + t + al bh with
    // t = ah bl + ((al bl + 2^15) >> 16), which fits i32 (at most (2^15 - 1)(2^16 - 1) + 2^16 - 1).
    // Both below 128 in magnitude (in [-2^23, 2^23)): ah bh 2^16 + al bh = a bh, below 2^30 in
    // magnitude, one product where there were two, and with |t| below 2^23 + 2^16 the sum fits i32 and
    // cannot saturate. This path is tested first and needs four registers and no stack: a function of
    // about 20 instructions with no saving of registers (it was 30 with the general case's frame).
    if ((a.wrapping_add(1 << 23) as u32) | (b.wrapping_add(1 << 23) as u32)) >> 24 == 0 {
        let (bh, bl) = halves(b);
        let t = (a >> 16) * bl
            + ((((a & 0xffff) as u32) * (bl as u32) + (1 << (FRAC - 1))) >> FRAC) as i32;
        return a * bh + t;
    }
    mul_round_sat_partial_large(a, b)
}

/// [`mul_round_sat_partial`] where an operand is at least 128 in magnitude: the same `t`, then
/// `ah bh 2^16 + al bh` added in two words and saturated.
#[inline(never)]
#[cold]
#[cfg_attr(
    not(all(target_arch = "arm", not(target_has_atomic = "32"))),
    allow(dead_code)
)]
fn mul_round_sat_partial_large(a: i32, b: i32) -> i32 {
    let ((ah, al), (bh, bl)) = (halves(a), halves(b));
    let t = ah * bl + (((al as u32) * (bl as u32) + (1 << (FRAC - 1))) >> FRAC) as i32;
    let (m, hh) = (al * bh, ah * bh);
    // s = t + m in (-2^32, 2^32): low word and high word (the sign words plus the carry).
    let (s_lo, c) = (t as u32).overflowing_add(m as u32);
    let s_hi = (t >> 31) + (m >> 31) + c as i32;
    // + hh 2^16.
    let (lo, c) = s_lo.overflowing_add((hh as u32) << 16);
    let hi = s_hi + (hh >> 16) + c as i32;
    // Saturated: the value fits 32 bits when the high word is the low word's sign.
    if hi == (lo as i32) >> 31 {
        lo as i32
    } else if hi < 0 {
        i32::MIN
    } else {
        i32::MAX
    }
}

/// The position of the top bit of `v > 0` by multiplication (ARMv6-M has no count of leading zeros, and
/// compiler-builtins' `__clzsi2` is a call of about 20 instructions): `v` smeared to `2^(b+1) - 1`, times
/// a de Bruijn-like constant, whose top five bits index this table (Sean Anderson's bit-twiddling hacks).
const TOP_BIT: [u8; 32] = {
    let mut t = [0u8; 32];
    let mut b = 0;
    while b < 32 {
        let v = (((1u64 << (b + 1)) - 1) as u32).wrapping_mul(0x07c4_acdd);
        t[(v >> 27) as usize] = b as u8;
        b += 1;
    }
    t
};

/// The number of leading zeros of `v > 0` by [`TOP_BIT`].
#[inline(always)]
#[cfg_attr(
    not(all(target_arch = "arm", not(target_has_atomic = "32"))),
    allow(dead_code)
)]
fn leading_zeros_by_table(mut v: u32) -> u32 {
    v |= v >> 1;
    v |= v >> 2;
    v |= v >> 4;
    v |= v >> 8;
    v |= v >> 16;
    31 - TOP_BIT[(v.wrapping_mul(0x07c4_acdd) >> 27) as usize] as u32
}

/// The number of leading zeros of `v > 0`: [`leading_zeros_by_table`] on ARMv6-M, `leading_zeros` (an
/// instruction) elsewhere; equal for every `v > 0` (`tests::leading_zeros_by_table_are_the_instructions`).
#[inline(always)]
fn leading_zeros(v: u32) -> u32 {
    if_no_long_multiply!(leading_zeros_by_table(v), v.leading_zeros())
}

/// `round(2^47 / D)` at the middle of each of the 256 intervals of `D` in `[2^31, 2^32)` by its top 8
/// bits after the leading one: at most 2^-9 off `2^47 / D` for any `D` in it, in `(2^15, 2^16)`. The seeds
/// of [`div_recip`]; 512 bytes of flash.
const RECIP_SEEDS: [u16; 256] = {
    let mut t = [0u16; 256];
    let mut i = 0;
    while i < 256 {
        // 2^47 / ((256 + i + 1/2) 2^23) = 2^25 / (513 + 2 i), rounded.
        t[i] = ((1u64 << 26) / (513 + 2 * i as u64)).div_ceil(2) as u16;
        i += 1;
    }
    t
};

/// A quotient digit `q` whose remainder is `r` (`w` the divisor's weight at that digit), moved by ones
/// until `0 <= r < w`: the exact digit and its remainder.
#[inline(always)]
fn exact_digit(mut q: i32, mut r: i64, w: i64) -> (i32, i64) {
    while r < 0 {
        r += w;
        q -= 1;
    }
    while r >= w {
        r -= w;
        q += 1;
    }
    (q, r)
}

/// `min(n / d, 2^31)` for `n < 2^48` and `0 < d <= 2^31`, rounded down: the magnitude of a quotient,
/// where `2^31` and above saturate alike. What `/` calls on ARMv6-M instead of `__aeabi_uldivmod` (no
/// divide instruction, and compiler-builtins' 64-bit division is built from 32-bit ones): schoolbook
/// division in two digits of 16 bits, each estimated from a 16-bit reciprocal and then made exact from
/// its remainder. With `d` shifted left by `k` to `D` in `[2^31, 2^32)` and `n` alike to `N` (below
/// `D 2^31`, so 63 bits), `v ~ 2^47 / D` comes from a 256-entry table and one Newton step (to about
/// 2^-15); the high digit is estimated as `((N >> 47) v) >> 16`, the low one from the remainder's top
/// word as `((R >> 32) v) >> 15`, and after each the exact remainder (16x32-bit products in 32-bit
/// words) moves the digit by ones until it is in `[0, D 2^16)`, then `[0, D)`. The estimates only make
/// it fast; the corrections make it the division (`tests::division_equals_the_64_bit_division`). About
/// 100 instructions whatever the quotient, where the binary long division it replaces took 10 a bit of
/// the quotient (about 160 a call in the business card). Not inlined, as [`mul_round_sat_partial`].
#[inline(never)]
#[cfg_attr(
    not(all(target_arch = "arm", not(target_has_atomic = "32"))),
    allow(dead_code)
)]
pub(crate) fn div_recip(n: u64, d: u32) -> u64 {
    if n >> 31 >= d as u64 {
        return 1 << 31;
    }
    // Normalise d.
    let k = leading_zeros(d);
    let dd = d << k;
    // N = n << k in words (a 64-bit shift by a variable amount is a call); (lo >> 1) >> (31 - k) is
    // lo >> (32 - k), 0 for k = 0.
    let (nh, nl) = ((n >> 32) as u32, n as u32);
    let nn = (((nh << k) | ((nl >> 1) >> (31 - k))) as u64) << 32 | (nl << k) as u64;
    // v = 2^47 / D: the seed v0 (2^-9), then v0 (1 - e) where (D / 2^16) v0 = 2^31 (1 + e), rounding D.
    let v0 = RECIP_SEEDS[((dd >> 23) & 0xff) as usize] as u32;
    let e = ((dd >> 16) + ((dd >> 15) & 1)) * v0;
    let v = (v0 as i32 - (((e.wrapping_sub(1 << 31) as i32 >> 9) * v0 as i32) >> 22)) as u32;
    let (dh, dl) = (dd >> 16, dd & 0xffff);
    // The high digit (below 2^15, as the quotient is below 2^31), clamped so that its products fit.
    let qh = ((((nn >> 47) as u32) * v) >> 16).min(0x7fff);
    // R = N - qh D 2^16: qh D 2^16 = qh dh 2^32 + qh dl 2^16.
    let dw = (dd as u64) << 16;
    let r = nn.wrapping_sub((((qh * dh) as u64) << 32) + (((qh * dl) as u64) << 16)) as i64;
    let (qh, r) = exact_digit(qh as i32, r, dw as i64);
    // The low digit, from R < D 2^16 < 2^48.
    let r = r as u64;
    let ql = ((((r >> 32) as u32) * v) >> 15).min(0xffff);
    let r = r.wrapping_sub((((ql * dh) as u64) << 16) + (ql * dl) as u64) as i64;
    let (ql, _) = exact_digit(ql as i32, r, dd as i64);
    ((qh << 16) + ql) as u32 as u64
}

impl Fixed {
    /// The largest value.
    pub const MAX: Fixed = Fixed(I16F16::MAX);
    /// The smallest (most negative) value.
    pub const MIN: Fixed = Fixed(I16F16::MIN);
    /// One unit in the last place, 2^-16.
    pub const LSB: Fixed = Fixed(I16F16::from_bits(1));

    /// The raw Q16.16 bits.
    #[inline(always)]
    pub const fn to_bits(self) -> i32 {
        self.0.to_bits()
    }

    /// From raw Q16.16 bits.
    #[inline(always)]
    pub const fn from_bits(b: i32) -> Self {
        Fixed(I16F16::from_bits(b))
    }

    /// Q32.32 as i64 (the tests' reference `exp`).
    #[cfg(test)]
    fn wide(self) -> i64 {
        (self.to_bits() as i64) << FRAC
    }

    /// From Q32.32, rounded to nearest and saturated.
    #[inline(always)]
    fn from_wide(w: i64) -> Self {
        Self::from_bits(sat((w + (1 << (FRAC - 1))) >> FRAC))
    }
}

impl Add for Fixed {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Fixed(self.0.saturating_add(o.0))
    }
}
impl Sub for Fixed {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Fixed(self.0.saturating_sub(o.0))
    }
}
impl Mul for Fixed {
    type Output = Self;
    /// Rounded to nearest (ties up), saturated.
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        // `--cfg snell_fixed_crate_ops`: the `fixed` crate's operation instead, only to measure it in whole
        // renders (docs/benchmarks.md); it rounds down, so its pixels are not the default build's.
        #[cfg(snell_fixed_crate_ops)]
        return Fixed(self.0.saturating_mul(o.0));
        #[cfg(not(snell_fixed_crate_ops))]
        {
            Self::from_bits(mul_round(self.to_bits(), o.to_bits()))
        }
    }
}
impl Div for Fixed {
    type Output = Self;
    /// Rounded to nearest (ties away from zero), saturated; `x / 0` saturates to the sign of `x` (`0 / 0`
    /// is 0).
    #[inline(always)]
    fn div(self, o: Self) -> Self {
        let (a, b) = (self.to_bits() as i64, o.to_bits() as i64);
        if b == 0 {
            return match a {
                0 => Fixed::default(),
                a if a > 0 => Fixed::MAX,
                _ => Fixed::MIN,
            };
        }
        // As in `mul` (rounds towards zero).
        #[cfg(snell_fixed_crate_ops)]
        return Fixed(self.0.saturating_div(o.0));
        #[cfg(not(snell_fixed_crate_ops))]
        {
            // Half away from zero on magnitudes, in one unsigned 64-bit division (`__aeabi_uldivmod` on
            // Arm: the signed one wraps it in sign fix-ups): |a| 2^16 + |b| / 2 < 2^48, no overflow.
            let (n, d) = (a.unsigned_abs() << FRAC, b.unsigned_abs());
            let m = if_no_long_multiply!(div_recip(n + d / 2, d as u32), (n + d / 2) / d) as i64;
            let q = if (a < 0) != (b < 0) { -m } else { m };
            Self::from_bits(sat(q))
        }
    }
}
impl Neg for Fixed {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Fixed(self.0.saturating_neg())
    }
}
impl AddAssign for Fixed {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl SubAssign for Fixed {
    #[inline(always)]
    fn sub_assign(&mut self, o: Self) {
        *self = *self - o;
    }
}
impl MulAssign for Fixed {
    #[inline(always)]
    fn mul_assign(&mut self, o: Self) {
        *self = *self * o;
    }
}

/// `ln 2` in Q32.32.
const LN2_Q32: i64 = 2_977_044_472;
/// `log2 e` in Q32.32.
const LOG2E_Q32: i64 = 6_196_328_019;

/// `2^f` for `f` in `[0, 1)` in Q32.32, by the degree-9 Taylor polynomial of `e^(f ln 2)` (error below
/// 2^-28 over the interval, far under one Q16.16 LSB).
fn exp2_frac_q32(f: i64) -> i64 {
    // x = f ln 2 in [0, 0.694); e^x = sum x^k / k!, Horner form in Q32.32. Every term is non-negative
    // and below 2^64, so the 128-bit products this was written with are 64-bit ones: x < 2^32, and the
    // accumulator, in [1, 2) (a partial sum of e^x < 2), is 2^32 + r with r < 2^32, so
    // (acc x) >> 32 = x + ((r x) >> 32) exactly.
    let x = (mul_u32_wide(f as u32, LN2_Q32 as u32) >> 32) as u32;
    let mut acc: u64 = 1 << 32;
    for k in (1..=9u32).rev() {
        let r = (acc - (1 << 32)) as u32;
        acc = (1 << 32) + div_small(x as u64 + (mul_u32_wide(r, x) >> 32), k);
    }
    acc as i64
}

/// `floor(v / k)` for `v < 2^36` and `k` from 1 to 9, without a division: schoolbook in 12-bit digits,
/// each digit's quotient `cur / k` (`cur < k 2^12`) as `(cur M_k) >> 19` with `M_k = floor(2^19 / k) + 1`,
/// which is exact because the excess `cur (M_k k - 2^19) <= cur k < 2^19` stays below `2^19`, and
/// `cur M_k < 2^32` (`tests::small_division_is_exact` checks every digit for every `k`).
#[inline(always)]
fn div_small(v: u64, k: u32) -> u64 {
    const M: [u32; 10] = {
        let mut m = [0u32; 10];
        let mut k = 1;
        while k < 10 {
            m[k] = (1 << 19) / k as u32 + 1;
            k += 1;
        }
        m
    };
    let m = M[k as usize];
    let digit = |r: u32, d: u32| {
        let cur = (r << 12) | d;
        let q = (cur * m) >> 19;
        (q, cur - q * k)
    };
    let (q0, r) = digit(0, (v >> 24) as u32);
    let (q1, r) = digit(r, (v >> 12) as u32 & 0xfff);
    let (q2, _) = digit(r, v as u32 & 0xfff);
    ((q0 as u64) << 24) + ((q1 << 12) | q2) as u64
}

/// `1 / (2k + 1)` in Q32.32 for `k` from 1 to 6 (index `k - 1`), rounded down: the atanh series'
/// coefficients, which were divided out at run time (six 64-bit divisions per logarithm).
const INV_ODD_Q32: [i64; 6] = {
    let mut t = [0i64; 6];
    let mut k = 1;
    while k <= 6 {
        t[k - 1] = (1i64 << 32) / (2 * k as i64 + 1);
        k += 1;
    }
    t
};

/// `ln m` for `m` in `[1, 2)` given in Q32.32, as `2 atanh((m - 1) / (m + 1))`; error below 2^-26.
fn ln_mantissa_q32(m: i64) -> i64 {
    // Every quantity is non-negative: z = (m - 1) / (m + 1) <= 1/3 fits 31 bits, its numerator
    // (m - 1) 2^32 < 2^64 fits u64, and each product below is of two values under 2^31, so the 128-bit
    // arithmetic this was written with is exactly 64-bit (products from `mul_wide`).
    let z = ((((m - (1 << 32)) as u64) << 32) / (m + (1 << 32)) as u64) as i32;
    let z2 = (mul_wide(z, z) >> 32) as i32;
    // z (1 + z^2/3 + z^4/5 + ... + z^12/13), z <= 1/3.
    let mut acc: i32 = 0;
    for k in (1..=6).rev() {
        acc = (mul_wide((INV_ODD_Q32[k - 1] + acc as i64) as i32, z2) >> 32) as i32;
    }
    // ((2^32 + acc) z) >> 32 = z + ((acc z) >> 32).
    let series = z as i64 + (mul_wide(acc, z) >> 32);
    2 * series
}

/// `ln b` in Q32.32 for Q16.16 bits `b > 0`: `b = m 2^e` with `m` in `[1, 2)`.
#[inline(always)]
fn ln_bits_q32(b: i32) -> i64 {
    // e = position of the top bit - 16.
    let top = 31 - b.leading_zeros() as i64;
    let e = top - FRAC as i64;
    // m in [1, 2) in Q32.32; e ln 2 = e 2^31 + e (ln 2 - 2^31) (|e| <= 16), the second factor below 2^31.
    let m = ((b as i64) << 32) >> top;
    (e << 31) + mul_wide(e as i32, (LN2_Q32 - (1 << 31)) as i32) + ln_mantissa_q32(m)
}

/// The exact product of two unsigned 32-bit values.
#[inline(always)]
fn mul_u32_wide(a: u32, b: u32) -> u64 {
    if_no_long_multiply!(mul_u32_wide_partial(a, b), a as u64 * b as u64)
}

/// [`mul_u32_wide`] from four 16x16->32-bit products (unsigned: the middle sum can carry into bit 32).
#[inline(never)]
#[cfg_attr(
    not(all(target_arch = "arm", not(target_has_atomic = "32"))),
    allow(dead_code)
)]
pub(crate) fn mul_u32_wide_partial(a: u32, b: u32) -> u64 {
    let (ah, al, bh, bl) = (a >> 16, a & 0xffff, b >> 16, b & 0xffff);
    let mid = (ah * bl) as u64 + (al * bh) as u64;
    (((ah * bh) as u64) << 32) + (mid << 16) + (al * bl) as u64
}

impl Real for Fixed {
    const ZERO: Self = Fixed(I16F16::ZERO);
    const ONE: Self = Fixed(I16F16::ONE);
    const TWO: Self = Fixed::from_bits(2 * ONE_BITS);
    const HALF: Self = Fixed::from_bits(ONE_BITS / 2);
    const INFINITY: Self = Fixed::MAX;
    const NAME: &'static str = "fixed";
    const EXACT_INTEGERS: u32 = i16::MAX as u32;
    const SLOW_DIVISION: bool = true;
    // Products, quotients and dot products round to nearest, half an LSB each; sums are exact.
    const ROUND_OFF: RoundOff = RoundOff {
        relative: 0.0,
        absolute: 0.5 / ONE_BITS as f64,
        add: 0,
        dot: 1,
    };
    const LIMITS: Option<Limits> = Some(Limits {
        max_coordinate: 1000.0,
        max_radius: 90.0,
        min_feature: 0.01,
    });

    #[inline]
    fn from_f64(v: f64) -> Self {
        if v.is_nan() {
            return Self::ZERO;
        }
        Fixed(I16F16::saturating_from_num(v))
    }
    #[inline]
    fn to_f64(self) -> f64 {
        self.0.to_num::<f64>()
    }
    #[inline(always)]
    fn to_bit_pattern(self) -> u64 {
        u64::from(self.to_bits() as u32)
    }
    #[inline]
    fn to_f32(self) -> f32 {
        self.0.to_num::<f32>()
    }
    #[inline]
    fn to_unorm16(self) -> u16 {
        // For bits b in (0, 2^16), v = b 2^-16 is exact in f32 and so is b - b 2^-16, but f32 rounds it
        // to 2^-8 (it lies in [2^15, 2^16)) from b = 2^15 up: the + 0.5 then truncates to b while
        // b 2^-16 rounds to at most 1/2 (ties to even at b = 2^15 + 2^7), to b - 1 above. So the f32
        // route gives b up to 32896 and b - 1 beyond (`tests::unorm16_equals_the_f32_route`, every b).
        let b = self.to_bits();
        if b <= 0 {
            0
        } else if b >= ONE_BITS {
            u16::MAX
        } else {
            (b - (b > 32896) as i32) as u16
        }
    }
    #[inline]
    fn from_u32(v: u32) -> Self {
        Self::from_bits(sat((v as i64) << FRAC))
    }
    #[inline]
    fn sqrt(self) -> Self {
        // floor(sqrt(b 2^16)), which is what the `fixed` crate's `sqrt` gives (its digit-by-digit root,
        // truncated; `tests::sqrt_equals_the_crate_sqrt`), from the faster `isqrt`.
        let b = self.to_bits();
        if b <= 0 {
            return Self::ZERO;
        }
        Self::from_bits(isqrt((b as u64) << FRAC) as i32)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Fixed(self.0.saturating_abs())
    }
    fn exp(self) -> Self {
        // e^x = 2^(x log2 e) = 2^k 2^f.
        let b = self.to_bits();
        // From |x| >= 16 on, k is at least 23 or below -24: saturated either way. Below it the product
        // (b 2^16 log2 e) >> 32 = (b log2 e) >> 16 fits 64 bits, b log2 e = b 2^32 + b (log2 e - 2^32)
        // with the second factor below 2^31: the 128-bit product this was written with, exactly.
        if b >= 1 << 20 {
            return Self::MAX;
        }
        if b <= -(1 << 20) {
            return Self::ZERO;
        }
        let y = (((b as i64) << 32) + mul_wide(b, (LOG2E_Q32 - (1 << 32)) as i32)) >> FRAC; // Q32.32
        let k = y >> 32;
        if k >= 15 {
            return Self::MAX;
        }
        if k < -17 {
            return Self::ZERO;
        }
        let f = y - (k << 32);
        let m = exp2_frac_q32(f); // [1, 2) in Q32.32
        let w = if k >= 0 { m << k } else { m >> (-k) };
        Self::from_wide(w)
    }
    fn ln(self) -> Self {
        let b = self.to_bits();
        if b <= 0 {
            return Self::MIN;
        }
        Self::from_wide(ln_bits_q32(b))
    }
    fn powf(self, e: Self) -> Self {
        if e == Self::ZERO {
            return Self::ONE;
        }
        if self.to_bits() <= 0 {
            return Self::ZERO;
        }
        if self == Self::ONE {
            return Self::ONE;
        }
        // e ln x in Q32.32, without rounding ln x to Q16.16 first.
        let ln = ln_bits_q32(self.to_bits());
        let y = (ln as i128 * e.to_bits() as i128) >> FRAC;
        if y > (16i128 << 32) {
            return Self::MAX;
        }
        if y < -(12i128 << 32) {
            return Self::ZERO;
        }
        Self::from_wide(y as i64).exp()
    }
    #[inline]
    fn floor(self) -> Self {
        Self::from_bits(self.to_bits() & !(ONE_BITS - 1))
    }
    #[inline(always)]
    fn floor_i64(self) -> i64 {
        // The integer part: an arithmetic shift rounds towards minus infinity, as `floor` does.
        i64::from(self.to_bits() >> FRAC)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        true
    }
    #[inline(always)]
    fn next_up(self) -> Self {
        self + Self::LSB
    }
    #[inline(always)]
    fn next_down(self) -> Self {
        self - Self::LSB
    }
    #[inline]
    fn rounding_error(n: u32, magnitude: Self) -> Self {
        // n (1 + |m|) LSB, computed in 64 bits and saturated.
        let m = magnitude.to_bits().unsigned_abs() as i64;
        Self::from_bits(sat(n as i64 * (1 + ((m + ONE_BITS as i64 - 1) >> FRAC))))
    }
    #[inline(always)]
    fn dot3(a: [Self; 3], b: [Self; 3]) -> Self {
        let (a, b) = (a.map(Self::to_bits), b.map(Self::to_bits));
        Self::from_bits(if_no_long_multiply!(dot3_partial(a, b), dot3_wide(a, b)))
    }
    fn triple(a: crate::Vec3<Self>, b: crate::Vec3<Self>, c: crate::Vec3<Self>) -> Self {
        // The cross product in Q32.32 (|coordinates| < 2^15, so each term < 2^62), shifted to Q16.16 in
        // 64 bits, then dotted with c in 64 bits after a further shift: the sign is exact up to the last
        // shift, and the value saturates.
        let w = |x: Self| x.to_bits();
        let cx = (mul_wide(w(a.y), w(b.z)) - mul_wide(w(a.z), w(b.y))) >> FRAC;
        let cy = (mul_wide(w(a.z), w(b.x)) - mul_wide(w(a.x), w(b.z))) >> FRAC;
        let cz = (mul_wide(w(a.x), w(b.y)) - mul_wide(w(a.y), w(b.x))) >> FRAC;
        let s = (cx as i128 * w(c.x) as i128
            + cy as i128 * w(c.y) as i128
            + cz as i128 * w(c.z) as i128)
            >> FRAC;
        Self::from_bits(if s > i32::MAX as i128 {
            i32::MAX
        } else if s < i32::MIN as i128 {
            i32::MIN
        } else {
            s as i32
        })
    }
    fn norm3(v: [Self; 3]) -> Self {
        // |v|^2 in Q32.32 as u64 (at most 3 * 2^62), then an integer square root: Q16.16.
        let s = v
            .iter()
            .map(|c| {
                let b = c.to_bits();
                mul_wide(b, b) as u64
            })
            .fold(0u64, |a, x| a.saturating_add(x));
        Self::from_bits(sat(isqrt(s) as i64))
    }
    fn sqrt_discriminant(a: Self, b: Self, c: Self) -> Option<Self> {
        // b^2 - a c in Q32.32: b^2 is in [0, 2^62] and a c in (-2^62, 2^62], so their difference lies in
        // (-2^62, 2^63) and fits i64 (the i128 it was formed in before gave the same values); its integer
        // square root is the Q16.16 result, rounded down.
        let w = |x: Self| x.to_bits();
        let d = mul_wide(w(b), w(b)) - mul_wide(w(a), w(c));
        if d < 0 {
            return None;
        }
        Some(Self::from_bits(sat(isqrt(d as u64) as i64)))
    }
    fn representable(v: f64) -> bool {
        v.is_finite() && v.abs() <= I16F16::MAX.to_num::<f64>()
    }
    #[inline(always)]
    fn is_saturated(self) -> bool {
        self == Self::MAX || self == Self::MIN
    }
}

/// The seeds of [`isqrt`], indexed by the top 8 bits of a normalised operand `T` in `[2^30, 2^32)` less
/// 64: `s0 = round(sqrt(T))` at the middle of each of the 192 intervals (`[2^15, 2^16)`, at most 2^-8
/// off the root of any `T` in it), and `y0 = round(2^31 / s0)` (in `(2^15, 2^16)`). 768 bytes of flash.
const ISQRT_SEEDS: [(u16, u16); 192] = {
    let mut t = [(0u16, 0u16); 192];
    let mut i = 0;
    while i < 192 {
        // round(sqrt(x)) = ceil(floor(sqrt(4 x)) / 2), with x = (i + 64.5) 2^24; likewise 2^31 / s.
        let s = ((2 * i as u64 + 129) << 25).isqrt().div_ceil(2);
        t[i] = (s as u16, ((1u64 << 32) / s).div_ceil(2) as u16);
        i += 1;
    }
    t
};

/// Integer square root, rounded down, by a table and two Newton steps in 32-bit words, then an exact
/// correction: `n` is shifted left by an even `2k` to `N = T 2^32 + L` with `T` in `[2^30, 2^32)`, and
/// `floor(sqrt(n)) = floor(sqrt(N)) >> k`. From the seed `s0` of `sqrt(T)` (at most 2^-8 off) one Newton
/// step `s1 = s0 2^16 + (T - s0^2) 2^15 / s0` (with `y0 ~ 2^31 / s0` from the table) comes within about
/// 2^15 of `sqrt(N)`; the reciprocal is refined to `Y1 ~ 2^55 / s1` and a second step
/// `s2 = s1 + (N - s1^2) / (2 s1)` comes within a few units; then the remainder `N - s2^2`, formed
/// exactly, moves `s2` by ones to the root (`s^2 <= N < (s + 1)^2`). The steps only bring the estimate
/// close, the correction makes the result exact whatever they do, so it is the digit-by-digit method's
/// (`tests::isqrt_equals_the_64_bit_loop`). On ARMv6-M that method took about 480 instructions a call
/// (18 a bit of the root); this is about a fifth of it.
#[inline(never)]
fn isqrt(n: u64) -> u64 {
    if n == 0 {
        return 0;
    }
    // Normalise: (t, l) = n << 2k with the top two bits of t not both zero.
    let (mut t, mut l, mut k) = ((n >> 32) as u32, n as u32, 0u32);
    if t == 0 {
        (t, l, k) = (l, 0, 16);
    }
    // Comparisons with constant shifts (measured: 39 instructions a pixel fewer than through
    // `leading_zeros` and a shift by a variable amount).
    if t >> 16 == 0 {
        (t, l, k) = ((t << 16) | (l >> 16), l << 16, k + 8);
    }
    if t >> 24 == 0 {
        (t, l, k) = ((t << 8) | (l >> 24), l << 8, k + 4);
    }
    if t >> 28 == 0 {
        (t, l, k) = ((t << 4) | (l >> 28), l << 4, k + 2);
    }
    if t >> 30 == 0 {
        (t, l, k) = ((t << 2) | (l >> 30), l << 2, k + 1);
    }
    let (s0, y0) = ISQRT_SEEDS[(t >> 24) as usize - 64];
    let (s0, y0) = (s0 as u32, y0 as i32);
    // T - s0^2, within 2^25 of zero (s0 is within 2^-8 of sqrt(T)); the step, in 32-bit products.
    let r0 = t.wrapping_sub(s0 * s0) as i32;
    // Saturated: near T = 2^32 the step can overshoot 2^32 - 1 (the root is below it).
    let s1 = (s0 << 16).saturating_add_signed(((r0 >> 10) * y0) >> 6);
    // Y1 = 2^55 / s1 from y0 = 2^31 / s0 by one Newton step of the reciprocal: p = (s1 / 2^16) y0 is
    // 2^31 (1 + e) with |e| below about 2^-8, and 2^8 y0 (1 - e) is 2^55 / s1 to about 2^-16.
    let p = (s1 >> 16) * y0 as u32;
    let e = p.wrapping_sub(1 << 31) as i32;
    let y1 = (y0 << 8) - (((e >> 9) * y0) >> 14);
    // N - s1^2, within about 2^48 of zero; its top bits times Y1 / 2^56 give (N - s1^2) / (2 s1), on
    // magnitudes (their product, below 2^32, may not fit i32).
    let nn = ((t as u64) << 32) | l as u64;
    let r1 = nn.wrapping_sub(mul_u32_wide(s1, s1)) as i64;
    let c = ((r1.unsigned_abs() >> 33) as u32 * (y1 >> 8) as u32) >> 15;
    // Less one: the truncations leave s2 mostly one or two above the root (measured), this centres it.
    let mut s = if r1 < 0 { s1 - c } else { s1.saturating_add(c) } as u64 - 1;
    // Exact: r = N - s^2 (in i128 terms within 2^34 of zero, so i64 holds it), s moved by ones until
    // 0 <= r <= 2 s.
    let mut r = nn.wrapping_sub(mul_u32_wide(s as u32, s as u32)) as i64;
    while r < 0 {
        r += 2 * s as i64 - 1;
        s -= 1;
    }
    while r > 2 * s as i64 {
        s += 1;
        r -= 2 * s as i64 - 1;
    }
    // s < 2^32: a 32-bit shift (a 64-bit one by a variable amount is a call on ARMv6-M).
    (s as u32 >> k) as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fx(v: f64) -> Fixed {
        Fixed::from_f64(v)
    }

    const LSB: f64 = 1.0 / 65536.0;

    #[test]
    fn arithmetic_rounds_and_saturates() {
        assert_eq!((fx(1.5) * fx(2.0)).to_f64(), 3.0);
        assert_eq!((fx(1.0) / fx(3.0)).to_bits(), 21845);
        assert_eq!((fx(-1.0) / fx(3.0)).to_bits(), -21845);
        assert_eq!(fx(30000.0) + fx(30000.0), Fixed::MAX);
        assert_eq!(fx(-30000.0) - fx(30000.0), Fixed::MIN);
        assert_eq!(fx(300.0) * fx(300.0), Fixed::MAX);
        assert_eq!(fx(1.0) / Fixed::ZERO, Fixed::MAX);
        assert_eq!(fx(-1.0) / Fixed::ZERO, Fixed::MIN);
        assert_eq!(Fixed::ZERO / Fixed::ZERO, Fixed::ZERO);
        assert_eq!(-Fixed::MIN, Fixed::MAX);
        assert_eq!(Fixed::from_f64(f64::NAN), Fixed::ZERO);
        assert_eq!(Fixed::from_f64(1e300), Fixed::MAX);
        assert!(Fixed::MAX.is_saturated() && !fx(1.0).is_saturated());
    }

    /// Snell's `*` and `/` round to nearest (ties up in `*`, away from zero in `/`): at most half an LSB from
    /// the exact value. The `fixed` crate's `saturating_mul` rounds down (towards -inf) and its
    /// `saturating_div` towards zero: up to one LSB off, always on one side (docs/benchmarks.md: why Snell
    /// keeps its own).
    #[test]
    #[cfg(not(snell_fixed_crate_ops))]
    fn mul_div_round_to_nearest_where_the_crate_truncates() {
        let mut state = 0x5eed_u64;
        let mut bits = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            // A random magnitude from 1 to 32 bits, so small and large operands both occur.
            let width = 1 + (state >> 59) as u32;
            ((state >> 16) as u32 >> (32 - width)) as i32 * if state & 1 == 0 { 1 } else { -1 }
        };
        // Exact rational p / q rounded half away from zero, saturated.
        let nearest = |p: i128, q: i128| {
            let m = (2 * p.abs() + q.abs()) / (2 * q.abs());
            let m = if (p < 0) != (q < 0) { -m } else { m };
            m.clamp(i32::MIN as i128, i32::MAX as i128) as i32
        };
        let (mut crate_mul_lsb, mut crate_div_lsb) = (0.0f64, 0.0f64);
        for _ in 0..200_000 {
            let (a, b) = (bits(), bits());
            let (x, y) = (Fixed::from_bits(a), Fixed::from_bits(b));
            let p = a as i128 * b as i128;
            // Ties round up (towards +inf) in `*`.
            let up = ((p + (1 << 15)) >> 16).clamp(i32::MIN as i128, i32::MAX as i128) as i32;
            assert_eq!((x * y).to_bits(), up, "{a} * {b}");
            let c = x.0.saturating_mul(y.0).to_bits();
            if !(c == i32::MAX || c == i32::MIN) {
                let err = ((c as i128) << 16) - p; // in 2^-32
                assert!((-(1 << 16)..=0).contains(&err), "crate {a} * {b}");
                crate_mul_lsb = crate_mul_lsb.max(-err as f64 / 65536.0);
            }
            if b != 0 {
                let n = (a as i128) << 16;
                assert_eq!((x / y).to_bits(), nearest(n, b as i128), "{a} / {b}");
                let c = x.0.saturating_div(y.0).to_bits();
                if !(c == i32::MAX || c == i32::MIN) {
                    // Towards zero: |c| <= |n / b| < |c| + 1.
                    let exact = n as f64 / b as f64;
                    let err = c as f64 - exact;
                    assert!(err.abs() < 1.0 && err * exact <= 0.0, "crate {a} / {b}");
                    crate_div_lsb = crate_div_lsb.max(err.abs());
                }
            }
        }
        // Ties and exact edges.
        assert_eq!((fx(LSB) * fx(0.5)).to_bits(), 1);
        assert_eq!((fx(-LSB) * fx(0.5)).to_bits(), 0);
        assert_eq!((Fixed::from_bits(1) / fx(2.0)).to_bits(), 1);
        assert_eq!((Fixed::from_bits(-1) / fx(2.0)).to_bits(), -1);
        assert_eq!((Fixed::MIN / fx(-1.0)), Fixed::MAX);
        assert_eq!((Fixed::MAX / Fixed::from_bits(1)), Fixed::MAX);
        assert_eq!((Fixed::MIN / Fixed::from_bits(1)), Fixed::MIN);
        // The crate's errors reach almost a whole LSB where Snell's stay within half of one.
        assert!(crate_mul_lsb > 0.99 && crate_div_lsb > 0.99);
    }

    /// A seeded generator of 32-bit operands for the sweeps: random magnitudes from 1 to 32 bits of either
    /// sign, and every few draws a value next to a 16-bit boundary (where the halves carry) or an extreme.
    struct Operands(u64);

    impl Operands {
        fn next(&mut self) -> i32 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let s = self.0;
            let r = (s >> 32) as u32;
            match (s >> 24) & 7 {
                0 => EDGES[r as usize % EDGES.len()],
                1 => (((r >> 16) << 16) as i32).wrapping_add(((s >> 28) & 3) as i32 - 2),
                _ => {
                    let width = 1 + (s >> 59) as u32;
                    let m = (r >> (32 - width)) as i32;
                    if s & 1 == 0 {
                        m
                    } else {
                        m.wrapping_neg()
                    }
                }
            }
        }
    }

    /// The seed of the operand sweeps, and their length.
    const SWEEP_SEED: u64 = 0x5eed_0f16;
    const SWEEP_N: u64 = 4_000_000;

    /// Operands at the edges of the halves and of the range.
    const EDGES: [i32; 22] = [
        0,
        1,
        -1,
        2,
        -2,
        0x7fff,
        0x8000,
        -0x8000,
        0xffff,
        -0xffff,
        0x1_0000,
        -0x1_0000,
        0x1_0001,
        -0x1_0001,
        0x7fff_0000,
        i32::MIN + 0xffff,
        0x7fff_ffff,
        i32::MIN,
        i32::MIN + 1,
        0x4000_0000,
        -0x4000_0000,
        0x1234_5678,
    ];

    /// The 16x16-bit partial products the Cortex-M0 uses equal the `i64` product, and its rounded form
    /// the rounded and saturated `i64` product, bit for bit: every pair of edge operands, then a seeded
    /// sweep (a failure prints the seed; change [`SWEEP_SEED`] or [`SWEEP_N`] to widen it).
    #[test]
    fn partial_products_equal_the_wide_product() {
        let check = |a: i32, b: i32, seed: u64| {
            let p = a as i64 * b as i64;
            assert_eq!(mul_wide_partial(a, b), p, "{a} * {b} (seed {seed:#x})");
            assert_eq!(
                mul_round_sat_partial(a, b),
                sat((p + (1 << 15)) >> 16),
                "{a} * {b} rounded (seed {seed:#x})"
            );
            assert_eq!(mul_wide(a, b), p);
            assert_eq!(mul_round(a, b), sat((p + (1 << 15)) >> 16));
        };
        for &a in &EDGES {
            for &b in &EDGES {
                for (da, db) in [(0, 0), (1, 0), (0, 1), (-1, -1), (1, -1)] {
                    check(a.wrapping_add(da), b.wrapping_add(db), 0);
                }
            }
        }
        let seed = SWEEP_SEED;
        let n = SWEEP_N;
        let mut ops = Operands(seed);
        for _ in 0..n {
            let (a, b) = (ops.next(), ops.next());
            check(a, b, seed);
        }
    }

    /// The Cortex-M0's dot product in 32-bit words equals the `i64` sum of products, rounded once and
    /// saturated (the other targets' [`dot3_wide`]), bit for bit, and the exact result wherever that sum
    /// fits `i64`: every triple of edge operands in both vectors' first lane with the others
    /// at edges too, then a seeded sweep whose operands have random widths (so both paths are taken).
    #[test]
    fn partial_dot_product_equals_the_wide_sum() {
        let check = |a: [i32; 3], b: [i32; 3], seed: u64| {
            let got = dot3_partial(a, b);
            assert_eq!(got, dot3_wide(a, b), "{a:?} . {b:?} (seed {seed:#x})");
            let f = |v: [i32; 3]| v.map(Fixed::from_bits);
            assert_eq!(Fixed::dot3(f(a), f(b)).to_bits(), got);
            // Exact wherever the sum fits `i64` (it wraps beyond, far outside the working range).
            let s: i128 = (0..3).map(|i| a[i] as i128 * b[i] as i128).sum();
            if i64::try_from(s + (1 << 15)).is_ok() {
                let r = ((s + (1 << 15)) >> 16).clamp(i32::MIN as i128, i32::MAX as i128) as i32;
                assert_eq!(got, r, "{a:?} . {b:?} (seed {seed:#x})");
            }
        };
        let more = [
            0x3f_ffff, 0x40_0000, -0x40_0000, -0x40_0001, 0x3f_0000, -0x3f_ffff,
        ];
        let edges = || EDGES.iter().chain(&more);
        for &x in edges() {
            for &y in edges() {
                for &z in &[0, 0xffff, -0x40_0000, 0x3f_ffff] {
                    check([x, z, y], [y, x, z], 0);
                    check([x, x, x], [y, y, y], 0);
                    check([z, y, x], [x, z, z], 0);
                }
            }
        }
        let seed = SWEEP_SEED;
        let mut ops = Operands(seed);
        for _ in 0..SWEEP_N / 2 {
            let a = [ops.next(), ops.next(), ops.next()];
            let b = [ops.next(), ops.next(), ops.next()];
            check(a, b, seed);
            // Below 2^22 in magnitude: the 32-bit path, which random widths alone reach rarely.
            let s = |v: [i32; 3]| v.map(|x| x >> 10);
            check(s(a), s(b), seed);
        }
    }

    /// The 64-bit bit-by-bit loop `isqrt` was before it worked in 32-bit words.
    fn isqrt_64_bit_loop(n: u64) -> u64 {
        if n == 0 {
            return 0;
        }
        let mut rem = n;
        let mut root = 0u64;
        let mut bit = 1u64 << 62;
        while bit > rem {
            bit >>= 2;
        }
        while bit != 0 {
            if rem >= root + bit {
                rem -= root + bit;
                root = (root >> 1) + bit;
            } else {
                root >>= 1;
            }
            bit >>= 2;
        }
        root
    }

    /// `div_recip` is the 64-bit division it replaces on ARMv6-M, saturated at `2^31`: edge dividends and
    /// divisors, every quotient of the sweep's operand pairs as `/` forms them, and seeded raw `n` and `d`
    /// (a failure prints the seed).
    #[test]
    fn division_equals_the_64_bit_division() {
        let check = |n: u64, d: u32, seed: u64| {
            assert_eq!(
                div_recip(n, d),
                (n / d as u64).min(1 << 31),
                "{n} / {d} (seed {seed:#x})"
            );
        };
        for &a in &EDGES {
            for &b in &EDGES {
                for (da, db) in [(0, 0), (1, 0), (0, 1), (-1, -1), (1, -1)] {
                    let (a, b) = (a.wrapping_add(da), b.wrapping_add(db));
                    if b != 0 {
                        let d = b.unsigned_abs();
                        check(((a.unsigned_abs() as u64) << 16) + d as u64 / 2, d, 0);
                    }
                }
            }
        }
        for k in 0..48 {
            for j in 0..=31 {
                let (n, d) = (1u64 << k, 1u32 << j);
                for (n, d) in [
                    (n, d),
                    (n - 1, d),
                    (n + 1, d),
                    (n, d.max(2) - 1),
                    (n, d + 1),
                ] {
                    check(n.min((1 << 48) - 1), d.min(1 << 31), 0);
                }
            }
        }
        let mut ops = Operands(SWEEP_SEED);
        for i in 0..SWEEP_N {
            let (a, b, c) = (ops.next(), ops.next(), ops.next());
            if b == 0 {
                continue;
            }
            let d = b.unsigned_abs();
            if i % 2 == 0 {
                check(
                    ((a.unsigned_abs() as u64) << 16) + d as u64 / 2,
                    d,
                    SWEEP_SEED,
                );
            } else {
                // Raw: n any 48-bit value, the divisor's magnitude any bit width.
                let n = (((a as u32 as u64) << 16) ^ (c as u32 as u64)) & ((1 << 48) - 1);
                check(n, d, SWEEP_SEED);
            }
        }
    }

    /// `exp`, `ln` and the 128-bit helpers as they were before their products were made 64-bit and
    /// their divisions tables and digit quotients: the reference for `exp_ln_equal_the_128_bit_forms`.
    fn exp2_frac_q32_old(f: i64) -> i64 {
        // x = f ln 2 in [0, 0.694); e^x = sum x^k / k!, Horner form in Q32.32.
        let x = ((f as i128 * LN2_Q32 as i128) >> 32) as i64;
        let mut acc: i64 = 1 << 32;
        for k in (1..=9i64).rev() {
            acc = (1i64 << 32) + (((acc as i128 * x as i128) >> 32) as i64) / k;
        }
        acc
    }
    fn ln_mantissa_q32_old(m: i64) -> i64 {
        let z = (((m - (1 << 32)) as i128) << 32) / ((m + (1 << 32)) as i128);
        let z = z as i64;
        let z2 = ((z as i128 * z as i128) >> 32) as i64;
        // z (1 + z^2/3 + z^4/5 + ... + z^12/13), z <= 1/3.
        let mut acc: i64 = 0;
        for k in (1..=6i64).rev() {
            acc = ((((1i64 << 32) / (2 * k + 1) + acc) as i128 * z2 as i128) >> 32) as i64;
        }
        let series = (((1i64 << 32) + acc) as i128 * z as i128) >> 32;
        2 * series as i64
    }

    fn ln_q32_old(b: i32) -> i64 {
        let top = 31 - b.leading_zeros() as i64;
        let e = top - FRAC as i64;
        let m = ((b as i64) << 32) >> top;
        e * LN2_Q32 + ln_mantissa_q32_old(m)
    }

    fn exp_old(x: Fixed) -> Fixed {
        let y = ((x.wide() as i128 * LOG2E_Q32 as i128) >> 32) as i64;
        let k = y >> 32;
        if k >= 15 {
            return Fixed::MAX;
        }
        if k < -17 {
            return Fixed::ZERO;
        }
        let f = y - (k << 32);
        let m = exp2_frac_q32_old(f);
        let w = if k >= 0 { m << k } else { m >> (-k) };
        Fixed::from_wide(w)
    }

    fn powf_old(x: Fixed, e: Fixed) -> Fixed {
        if e == Fixed::ZERO {
            return Fixed::ONE;
        }
        if x.to_bits() <= 0 {
            return Fixed::ZERO;
        }
        if x == Fixed::ONE {
            return Fixed::ONE;
        }
        let y = (ln_q32_old(x.to_bits()) as i128 * e.to_bits() as i128) >> FRAC;
        if y > (16i128 << 32) {
            return Fixed::MAX;
        }
        if y < -(12i128 << 32) {
            return Fixed::ZERO;
        }
        exp_old(Fixed::from_wide(y as i64))
    }

    /// `exp` and `ln` (and the unrounded Q32.32 logarithm `powf` uses) give the 128-bit forms' results:
    /// `exp` at every input from -32 to 32 (every value that does not saturate, and the edges where it
    /// starts to), `ln` at every input below 64 and every 7th above, `powf` over a seeded sweep of pairs.
    #[test]
    fn exp_ln_equal_the_128_bit_forms() {
        for b in -(1 << 21)..=(1 << 21) {
            let x = Fixed::from_bits(b);
            assert_eq!(x.exp(), exp_old(x), "exp of {b} LSB");
        }
        for b in [
            i32::MIN,
            i32::MIN + 1,
            i32::MAX,
            -(1 << 21) - 1,
            (1 << 21) + 1,
        ] {
            let x = Fixed::from_bits(b);
            assert_eq!(x.exp(), exp_old(x), "exp of {b} LSB");
        }
        let ln_check = |b: i32| {
            assert_eq!(ln_bits_q32(b), ln_q32_old(b), "ln of {b} LSB");
        };
        for b in 1..(1 << 22) {
            ln_check(b);
        }
        for b in ((1 << 22)..=i32::MAX).step_by(7) {
            ln_check(b);
        }
        ln_check(i32::MAX);
        let mut ops = Operands(SWEEP_SEED);
        for _ in 0..SWEEP_N / 8 {
            let (x, e) = (Fixed::from_bits(ops.next()), Fixed::from_bits(ops.next()));
            // Exponents as the tracer's (Phong, up to a few thousand) and raw ones.
            let e2 = Fixed::from_bits(e.to_bits() >> 8);
            for e in [e, e2] {
                assert_eq!(
                    x.powf(e),
                    powf_old(x, e),
                    "{x:?}^{e:?} (seed {SWEEP_SEED:#x})"
                );
            }
        }
    }

    /// `div_small`'s digit quotient is exact for every digit value and divisor, and the whole equals
    /// the division on edges and a seeded sweep; `mul_u32_wide_partial` equals the `u64` product.
    #[test]
    fn small_division_and_unsigned_products_are_exact() {
        for k in 1..=9u32 {
            let m = (1u32 << 19) / k + 1;
            for cur in 0..k << 12 {
                assert_eq!(
                    (cur as u64 * m as u64) >> 19,
                    (cur / k) as u64,
                    "{cur} / {k}"
                );
                assert!((cur as u64 * m as u64) < 1 << 32);
            }
            for v in [
                0,
                1,
                k as u64 - 1,
                (1 << 36) - 1,
                (1 << 33) + 5,
                1 << 24,
                (1 << 24) - 1,
            ] {
                assert_eq!(div_small(v, k), v / k as u64, "{v} / {k}");
            }
        }
        let mut ops = Operands(SWEEP_SEED);
        for i in 0..SWEEP_N {
            let (a, b) = (ops.next() as u32, ops.next() as u32);
            assert_eq!(
                mul_u32_wide_partial(a, b),
                a as u64 * b as u64,
                "{a} * {b} (seed {SWEEP_SEED:#x})"
            );
            assert_eq!(mul_u32_wide(a, b), a as u64 * b as u64);
            let v = ((a as u64) << 4 | (b as u64 & 0xf)) & ((1 << 36) - 1);
            let k = 1 + (i % 9) as u32;
            assert_eq!(
                div_small(v, k),
                v / k as u64,
                "{v} / {k} (seed {SWEEP_SEED:#x})"
            );
        }
    }

    /// `isqrt` gives the old loop's result: at every square up to `2^16`, every power of two, their
    /// neighbours, the squares and neighbours of the sweep's operands, and a seeded sweep of products and
    /// sums of squares as the tracer forms them (a failure prints the seed).
    #[test]
    fn isqrt_equals_the_64_bit_loop() {
        let check = |n: u64, seed: u64| {
            assert_eq!(
                isqrt(n),
                isqrt_64_bit_loop(n),
                "isqrt({n}) (seed {seed:#x})"
            );
        };
        for r in 0..=(1u64 << 16) {
            for n in [r * r, (r * r).wrapping_sub(1), r * r + 1, r * r + 2 * r] {
                check(n, 0);
            }
        }
        for k in 0..64 {
            let p = 1u64 << k;
            for n in [p, p - 1, p + 1, u64::MAX >> k, !p] {
                check(n, 0);
            }
        }
        for &e in &EDGES {
            let r = e.unsigned_abs() as u64;
            let sq = r * r;
            for n in [
                sq,
                sq.wrapping_sub(1),
                sq.wrapping_add(1),
                sq.wrapping_add(2 * r),
            ] {
                check(n, 0);
            }
        }
        let mut ops = Operands(SWEEP_SEED);
        for i in 0..SWEEP_N {
            let (a, b, c) = (ops.next() as i64, ops.next() as i64, ops.next() as i64);
            let n = match i % 4 {
                // A sum of three squares, as `norm3` forms it.
                0 => ((a * a) as u64)
                    .saturating_add((b * b) as u64)
                    .saturating_add((c * c) as u64),
                // A square, its neighbours.
                1 => ((a * a) as u64)
                    .wrapping_add((b & 3) as u64)
                    .wrapping_sub(1),
                // A discriminant-like difference, and raw 64-bit patterns.
                2 => (a * a).abs_diff(b * c),
                _ => ((a as u64) << 32) ^ (b as u32 as u64),
            };
            check(n, SWEEP_SEED);
        }
    }

    /// The table's leading zeros are the instruction's: every power of two and its neighbours, a sweep.
    #[test]
    fn leading_zeros_by_table_are_the_instructions() {
        let lz = leading_zeros_by_table;
        for b in 0..32 {
            for v in [
                1u32 << b,
                (1u32 << b) | 1,
                (1u32 << b).wrapping_sub(1).max(1),
                u32::MAX >> b,
            ] {
                assert_eq!(lz(v), v.leading_zeros(), "{v:#x}");
                assert_eq!(leading_zeros(v), v.leading_zeros());
            }
        }
        let mut ops = Operands(SWEEP_SEED);
        for _ in 0..SWEEP_N / 4 {
            let v = (ops.next() as u32).max(1);
            assert_eq!(lz(v), v.leading_zeros(), "{v:#x} (seed {SWEEP_SEED:#x})");
        }
    }

    /// `isqrt` over ranges where its table and steps are at their edges: every `n` below `2^26`, and around
    /// every boundary of the seed table's intervals at the top of the range (the top 20 bits of `n`, with
    /// the low bits all zero and all one), compared with `u64::isqrt`.
    #[test]
    fn isqrt_is_exact_over_ranges() {
        for n in 0..1u64 << 26 {
            assert_eq!(isqrt(n), n.isqrt(), "isqrt({n})");
        }
        for t in 1u64..1 << 20 {
            for n in [t << 44, (t << 44) - 1, (t << 44) | ((1 << 44) - 1)] {
                assert_eq!(isqrt(n), n.isqrt(), "isqrt({n})");
            }
        }
        for r in (u32::MAX as u64 - (1 << 16))..=u32::MAX as u64 {
            for n in [r * r, r * r - 1, (r * r).saturating_add(2 * r)] {
                assert_eq!(isqrt(n), n.isqrt(), "isqrt({n})");
            }
        }
    }

    /// The `fixed` crate's square root, `Fixed::sqrt` before it took `isqrt`.
    fn sqrt_crate(x: Fixed) -> Fixed {
        if x.to_bits() <= 0 {
            return Fixed::ZERO;
        }
        Fixed(x.0.checked_sqrt().unwrap_or(I16F16::ZERO))
    }

    /// `sqrt` gives the crate's result: every value below `2^22` LSB (64) and every 61st above, the edges;
    /// `sqrt_equals_the_crate_sqrt_everywhere` (ignored: about a minute) tries every value.
    #[test]
    fn sqrt_equals_the_crate_sqrt() {
        let check = |b: i32| {
            let x = Fixed::from_bits(b);
            assert_eq!(x.sqrt(), sqrt_crate(x), "sqrt of {b} LSB");
        };
        for b in -16..1 << 22 {
            check(b);
        }
        for b in ((1 << 22)..=i32::MAX).step_by(61) {
            check(b);
        }
        for &b in &EDGES {
            check(b);
        }
    }

    #[test]
    #[ignore = "every i32: about a minute; run with --ignored after changing isqrt"]
    fn sqrt_equals_the_crate_sqrt_everywhere() {
        for b in 1..=i32::MAX {
            let x = Fixed::from_bits(b);
            assert_eq!(x.sqrt(), sqrt_crate(x), "sqrt of {b} LSB");
        }
    }

    /// `to_unorm16` equals the `f32` route (the trait's default, which the display used for every type) at
    /// every value from -2 to 2 and at the extremes.
    #[test]
    fn unorm16_equals_the_f32_route() {
        // f32's own quantisation is the default's.
        let f32_route = |x: Fixed| x.to_f32().to_unorm16();
        for b in (-(1 << 17)..=1 << 17).chain([i32::MIN, i32::MIN + 1, i32::MAX - 1, i32::MAX]) {
            let x = Fixed::from_bits(b);
            assert_eq!(x.to_unorm16(), f32_route(x), "{b} LSB");
        }
    }

    #[test]
    fn wide_dot_and_norm_do_not_overflow() {
        let v = [fx(300.0), fx(400.0), fx(0.0)];
        assert_eq!(Fixed::norm3(v).to_f64(), 500.0);
        let d = Fixed::dot3([fx(0.6), fx(0.8), fx(0.0)], v);
        assert!((d.to_f64() - 500.0).abs() < 2.0 * 500.0 * LSB + LSB);
        // Cancellation inside a dot product is exact in 64 bits.
        let d = Fixed::dot3(
            [fx(200.0), fx(200.0), fx(0.0)],
            [fx(200.0), fx(-200.0), fx(1.0)],
        );
        assert_eq!(d, Fixed::ZERO);
    }

    #[test]
    fn discriminant_is_exact_below_one_lsb() {
        let f = Fixed::from_bits;
        // A ray nearly along a cone: a = 153, b = -43, c = -90 LSB. b^2 and a c are 0.03 and 0.2 LSB in
        // Q16.16, b^2 - a c = 15619 LSB^2 exactly, its root 124.97 LSB.
        assert_eq!(
            Fixed::sqrt_discriminant(f(153), f(-43), f(-90)),
            Some(f(124))
        );
        assert_eq!(Fixed::sqrt_discriminant(f(153), f(-43), f(90)), None);
        assert_eq!(
            Fixed::sqrt_discriminant(fx(1.0), fx(3.0), fx(-16.0)),
            Some(fx(5.0))
        );
        // Out of range: saturates.
        assert_eq!(
            Fixed::sqrt_discriminant(Fixed::MIN, Fixed::MAX, Fixed::MAX),
            Some(Fixed::MAX)
        );
    }

    #[test]
    fn transcendental_functions_are_accurate() {
        for i in -100..=100 {
            let x = i as f64 * 0.1;
            let got = fx(x).exp().to_f64();
            let want = libm::exp(fx(x).to_f64());
            if want < 32000.0 {
                assert!(
                    (got - want).abs() <= 2.0 * LSB + want * 2e-6,
                    "exp({x}) = {got}, want {want}"
                );
            }
        }
        for i in 1..=2000 {
            let x = i as f64 * 0.37;
            let got = fx(x).ln().to_f64();
            let want = libm::log(fx(x).to_f64());
            assert!(
                (got - want).abs() <= 2.0 * LSB,
                "ln({x}) = {got}, want {want}"
            );
        }
        for (x, e) in [
            (0.5, 2.0),
            (0.9, 50.0),
            (0.99, 1425.0),
            (0.7, 3.0827),
            (2.0, 3.0),
        ] {
            let got = fx(x).powf(fx(e)).to_f64();
            let want = libm::pow(fx(x).to_f64(), fx(e).to_f64());
            assert!(
                (got - want).abs() <= 4.0 * LSB + want * 1e-4,
                "{x}^{e} = {got}, want {want}"
            );
        }
        assert_eq!(fx(-1.0).ln(), Fixed::MIN);
        assert_eq!(fx(20.0).exp(), Fixed::MAX);
        assert_eq!(fx(-20.0).exp(), Fixed::ZERO);
    }

    #[test]
    fn sqrt_and_floor() {
        assert_eq!(fx(2.25).sqrt().to_f64(), 1.5);
        assert_eq!(fx(-1.0).sqrt(), Fixed::ZERO);
        assert_eq!(fx(-1.5).floor().to_f64(), -2.0);
        assert_eq!(fx(1.75).floor().to_f64(), 1.0);
        assert_eq!(isqrt(u64::MAX), 4_294_967_295);
        assert_eq!(isqrt(99), 9);
    }
}
