//! The numeric type of the tracer: one sealed trait, implemented for `f32`, for `f64` (feature `f64`) and
//! for Q16.16 fixed point (`Fixed`, feature `fixed`).
//!
//! Every arithmetic operation the tracer performs goes through [`Real`]: the operators, square root,
//! reciprocal, `exp`/`ln` for absorption, powers for highlights, constants, comparisons and the rounding-error
//! model used to offset new ray origins. A fixed-point type plugs in by implementing this trait; the tracer
//! itself is written once.

use core::fmt::Debug;
use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

use crate::math;

mod private {
    /// Seals [`super::Real`]: only this crate decides which numeric types the tracer supports.
    pub trait Sealed {}
    impl Sealed for f32 {}
    #[cfg(feature = "f64")]
    impl Sealed for f64 {}
    #[cfg(feature = "fixed")]
    impl Sealed for crate::fixed::Fixed {}
}

/// The working range of a numeric type with a bounded range (fixed point), checked when a scene is loaded
/// for it; see [`Real::LIMITS`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Largest absolute value of any coordinate (scene extent).
    pub max_coordinate: f64,
    /// Largest sphere, disk or cone radius.
    pub max_radius: f64,
    /// Smallest radius, edge length or box side (feature size).
    pub min_feature: f64,
}

/// How a numeric type's arithmetic rounds, as [`Real::ROUND_OFF`]: `bound(n, m)` bounds the error of `n`
/// operations on values of size `m`. Floats: `gamma(n) m` (as [`Real::rounding_error`]), a sum counting
/// one rounding and a three-term dot product three (pbrt's `gamma(3)`). Fixed point: half an LSB per
/// rounded product, quotient or dot product whatever the magnitude, sums exact, a dot product one
/// rounding ([`Real::rounding_error`] adds an LSB per rounding and one per unit of magnitude, for the
/// quantised unit directions that hit-point bounds have to allow for).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoundOff {
    /// Unit roundoff `u` of relative rounding (0 for fixed point).
    pub relative: f64,
    /// Absolute rounding per operation (0 for floats).
    pub absolute: f64,
    /// Roundings a sum or difference counts for.
    pub add: u32,
    /// Roundings a three-term dot product ([`Real::dot3`]) counts for.
    pub dot: u32,
}

impl RoundOff {
    /// A bound on the error of `n` operations on values of size `magnitude`.
    #[inline]
    pub fn bound(self, n: u32, magnitude: f64) -> f64 {
        let nu = n as f64 * self.relative;
        nu / (1.0 - nu) * magnitude + n as f64 * self.absolute
    }
}

/// A real-number type the tracer can run on: `f32`, `f64` (feature `f64`), `Fixed` (feature
/// `fixed`).
///
/// The trait is sealed: its error model ([`Real::rounding_error`]) is part of the tracer's robustness
/// argument and has to be derived for each type, so it is not something downstream crates implement.
pub trait Real:
    private::Sealed
    + Copy
    + Debug
    + Default
    + PartialEq
    + PartialOrd
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + Send
    + Sync
    + 'static
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// 2.
    const TWO: Self;
    /// 1/2.
    const HALF: Self;
    /// The largest representable value; `+inf` for floats. Used as "no upper bound" for ray extents.
    const INFINITY: Self;
    /// A short name for messages and statistics (`"f32"`, `"f64"`, `"fixed"`).
    const NAME: &'static str;
    /// The documented working range, for types whose range is small enough to matter (`None` for floats,
    /// whose range no scene approaches).
    const LIMITS: Option<Limits> = None;
    /// Every integer from 0 to this converts exactly with [`Real::from_u32`] (`2^24` for `f32`, all of
    /// `u32` for `f64`, 32767 for Q16.16). Camera rays form their numerators from such integers.
    const EXACT_INTEGERS: u32;
    /// True where a division costs many times a multiplication on every target (fixed point's is a
    /// software routine: about 120 instructions on a Cortex-M0, a 64-bit one on a Cortex-M4F), so that a
    /// test that may refuse an answer before dividing pays: the plane test refuses a plane behind the ray
    /// from the signs alone. Floats divide in hardware on the desktop and the Cortex-M4F, where that test
    /// cost about 1% more instructions, so it is `false` for them.
    const SLOW_DIVISION: bool = false;

    /// Converts from `f64`, rounding to nearest. Used for scene input and constants.
    fn from_f64(v: f64) -> Self;
    /// Converts to `f64` exactly (floats) or as exactly as the type allows.
    fn to_f64(self) -> f64;
    /// Converts to `f32`.
    fn to_f32(self) -> f32;
    /// The value's own bit pattern in the low `size_of::<Self>()` bytes (`f32::to_bits`, the Q16.16
    /// integer, `f64::to_bits`): what a checksum of computed values hashes, without a conversion that
    /// costs software on a device.
    fn to_bit_pattern(self) -> u64;
    /// A display's 16-bit linear quantisation: `self` clamped to `[0, 1]` (NaN to 0), times 65535, rounded
    /// to nearest, all in `f32` as the default computes it (`(v * 65535.0 + 0.5) as u16` with
    /// `v = self.to_f32()`). Fixed point gets the same integers from its bits, without the soft-float
    /// multiply, add and comparisons a part without an FPU would spend on every channel.
    #[inline]
    fn to_unorm16(self) -> u16 {
        // Rust's float-to-integer `as` saturates (NaN and negatives to 0), so the clamp is the
        // conversion's own, which ARM's `vcvt` does in hardware; only the top needs a `min`: every v of
        // 1 or more (and the largest below 1) gives 65535, every v of 0 or less gives 0.
        ((self.to_f32() * 65535.0 + 0.5) as u32).min(65535) as u16
    }
    /// Converts a small integer (pixel coordinates, counts) exactly: every integer up to
    /// [`Real::EXACT_INTEGERS`].
    fn from_u32(v: u32) -> Self;

    /// Square root; `x < 0` gives NaN for floats, so callers check the sign first.
    fn sqrt(self) -> Self;
    /// `1 / self`.
    #[inline(always)]
    fn recip(self) -> Self {
        Self::ONE / self
    }
    /// Absolute value.
    fn abs(self) -> Self;
    /// `e^self`.
    fn exp(self) -> Self;
    /// Natural logarithm.
    fn ln(self) -> Self;
    /// `self^e` for `self >= 0`.
    fn powf(self, e: Self) -> Self;
    /// The dot product `a . b`. Fixed point accumulates the products in a wider integer and rounds once,
    /// so an unnormalised dot product does not overflow on the way.
    #[inline(always)]
    fn dot3(a: [Self; 3], b: [Self; 3]) -> Self {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }
    /// The triple product `(a x b) . c`, or for fixed point a value of the same sign (it may saturate): the
    /// watertight triangle test needs only its sign.
    #[inline(always)]
    fn triple(a: crate::Vec3<Self>, b: crate::Vec3<Self>, c: crate::Vec3<Self>) -> Self {
        a.cross(b).dot(c)
    }
    /// The length `sqrt(v . v)`, without overflowing in between for fixed point.
    #[inline(always)]
    fn norm3(v: [Self; 3]) -> Self {
        Self::dot3(v, v).sqrt()
    }
    /// `sqrt(b^2 - a c)`, the root of the discriminant of `a t^2 + 2 b t + c = 0`, or `None` when it is
    /// negative. Fixed point forms `b^2 - a c` exactly in 64 bits and takes its integer square root: for
    /// coefficients of a few hundred LSB both products are below one LSB in Q16.16, yet their difference's
    /// square root has all its bits.
    #[inline(always)]
    fn sqrt_discriminant(a: Self, b: Self, c: Self) -> Option<Self> {
        let d = b * b - a * c;
        if d < Self::ZERO {
            None
        } else {
            Some(d.sqrt())
        }
    }
    /// True when `v` converts to this type without overflow (to a finite value for floats, within range
    /// for fixed point).
    fn representable(v: f64) -> bool {
        v.is_finite() && Self::from_f64(v).is_finite()
    }
    /// True when `self` is at the edge of the range, where fixed-point arithmetic saturates. Never for
    /// floats, which overflow to infinity instead ([`Real::is_finite`] tells that): so the renderer's
    /// saturation counts cost floats nothing.
    #[inline(always)]
    fn is_saturated(self) -> bool {
        false
    }
    /// Largest integer not greater than `self`.
    fn floor(self) -> Self;
    /// [`Real::floor`] as an integer: `self.floor().to_f64() as i64` (saturating, NaN to 0), which is
    /// exact in every type. The default goes through `f64`, which a part without a double-precision FPU
    /// does in software; `f32` and fixed point give the same integer without it.
    #[inline(always)]
    fn floor_i64(self) -> i64 {
        self.floor().to_f64() as i64
    }
    /// The angle of the point `(x, self)` from the positive x axis, in radians in `[-pi, pi]`
    /// (`atan2(y, x)` with `self = y`). The default goes through `f64`; floats use their own `libm` routine.
    #[inline]
    fn atan2(self, x: Self) -> Self {
        Self::from_f64(math::atan2(self.to_f64(), x.to_f64()))
    }
    /// True unless NaN or infinite.
    fn is_finite(self) -> bool;
    /// The next representable value towards `+inf`.
    fn next_up(self) -> Self;
    /// The next representable value towards `-inf`.
    fn next_down(self) -> Self;

    /// The point `p` moved off its surface along the unit normal `n` (towards `-n` when `back`) by at
    /// least the distance `d`, measured along `n` after the rounding of the move itself:
    /// `(result - p) . n >= d` (or `<= -d`), so that an error box whose extent along `n` is `d` lies
    /// behind the result ([`crate::offset_ray_origin`]).
    ///
    /// The default is pbrt-v4's: `p + n d`, each component then rounded one step away from `p` with
    /// [`Real::next_up`] or [`Real::next_down`], which no rounding of the sum can undo. Floats move a
    /// little further instead and skip the per-component steps (a branch and a bit manipulation each):
    /// the distance is widened by `EPSILON |p|_1`, twice the most the rounding of the three sums can take
    /// back along `n`, and by `16 u` of itself for the products `n_i d'` (see the implementation).
    #[inline(always)]
    fn offset_along(
        p: crate::Vec3<Self>,
        n: crate::Vec3<Self>,
        d: Self,
        back: bool,
    ) -> crate::Vec3<Self> {
        let (po, offset) = moved_along(p, n, d, back);
        crate::Vec3::new(
            round_away(po.x, offset.x),
            round_away(po.y, offset.y),
            round_away(po.z, offset.z),
        )
    }

    /// An upper bound on the absolute error of a value of size `magnitude` produced by `n` successive
    /// correctly rounded operations.
    ///
    /// For floats this is pbrt's `gamma(n) * magnitude` with `gamma(n) = n u / (1 - n u)` and `u` the unit
    /// roundoff (half an ULP of 1). Shapes build their hit-point error bounds from it.
    fn rounding_error(n: u32, magnitude: Self) -> Self;
    /// The reciprocal a slab test multiplies its far distances by, from the ray's reciprocal direction
    /// `inv`: with [`Real::widen_far`] applied to the product, it makes the far distance an upper bound
    /// on the exact one, so that rounding can never make a ray miss a box it meets.
    ///
    /// The default is `inv` itself, and [`Real::widen_far`] then adds the error bound; floats, whose
    /// errors are relative, widen the reciprocal once per ray instead and leave the product as it is.
    #[inline(always)]
    fn far_recip(inv: Self) -> Self {
        inv
    }
    /// Widens `t = (corner - origin) * `[`Real::far_recip`]`(inv)`, the far distance of one axis of a
    /// slab test, to an upper bound on its exact value when it is non-negative (a negative one may come
    /// back as any negative value: its sign is exact, and a box behind the ray is missed either way).
    ///
    /// The default adds [`Real::rounding_error`]`(6, |t|)` (pbrt-v4's `2 gamma(3)`); floats return `t`.
    #[inline(always)]
    fn widen_far(t: Self) -> Self {
        t + Self::rounding_error(6, t.abs())
    }
    /// How this type's arithmetic rounds, for error analyses that carry their inputs' errors themselves
    /// and are evaluated in `f64` (the cone's root bounds); see [`RoundOff`].
    const ROUND_OFF: RoundOff;

    /// The smaller of two values (NaN-free inputs assumed; returns `other` if `self` is NaN).
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        if self < other {
            self
        } else {
            other
        }
    }
    /// The larger of two values (returns `other` if `self` is NaN).
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        if self > other {
            self
        } else {
            other
        }
    }
    /// `self` limited to `[lo, hi]`; NaN maps to `lo`.
    #[inline(always)]
    fn clamp_to(self, lo: Self, hi: Self) -> Self {
        if self > hi {
            hi
        } else if self >= lo {
            self
        } else {
            lo
        }
    }
    /// `self` with the sign of `sign` (`sign == 0` counts as positive).
    #[inline(always)]
    fn with_sign_of(self, sign: Self) -> Self {
        if sign < Self::ZERO {
            -self.abs()
        } else {
            self.abs()
        }
    }
}

/// `p + n d` (`p - n d` when `back`), as rounded, and the offset added.
#[inline(always)]
fn moved_along<R: Real>(
    p: crate::Vec3<R>,
    n: crate::Vec3<R>,
    d: R,
    back: bool,
) -> (crate::Vec3<R>, crate::Vec3<R>) {
    let mut offset = n * d;
    if back {
        offset = -offset;
    }
    (p + offset, offset)
}

/// `v` one representable step further in the direction of `direction`'s sign (unchanged for zero).
#[inline(always)]
fn round_away<R: Real>(v: R, direction: R) -> R {
    if direction > R::ZERO {
        v.next_up()
    } else if direction < R::ZERO {
        v.next_down()
    } else {
        v
    }
}

macro_rules! float_real {
    ($t:ty, $name:literal, $exact:expr, $sqrt:ident, $exp:ident, $ln:ident, $pow:ident, $floor:ident) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const TWO: Self = 2.0;
            const HALF: Self = 0.5;
            const INFINITY: Self = <$t>::INFINITY;
            const NAME: &'static str = $name;
            const EXACT_INTEGERS: u32 = $exact;

            #[inline(always)]
            fn from_f64(v: f64) -> Self {
                v as $t
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn to_f32(self) -> f32 {
                self as f32
            }
            #[inline(always)]
            fn to_bit_pattern(self) -> u64 {
                self.to_bits() as u64
            }
            #[inline(always)]
            fn from_u32(v: u32) -> Self {
                v as $t
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                math::$sqrt(self)
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn exp(self) -> Self {
                math::$exp(self)
            }
            #[inline(always)]
            fn ln(self) -> Self {
                math::$ln(self)
            }
            #[inline(always)]
            fn powf(self, e: Self) -> Self {
                math::$pow(self, e)
            }
            #[inline(always)]
            fn floor(self) -> Self {
                math::$floor(self)
            }
            #[inline(always)]
            fn floor_i64(self) -> i64 {
                // Within +-2^31 by truncation to an i32 (a single conversion instruction on an FPU), one
                // less for a negative non-integer: the truncated value is a float of this type, so the
                // comparison is exact. Outside, and for NaN, `floor` and the saturating conversion to
                // i64. Both give `floor().to_f64() as i64` (the default), without a call to `floor`.
                if <$t>::abs(self) < 2_147_483_648.0 {
                    let t = self as i32;
                    t as i64 - i64::from((t as $t) > self)
                } else {
                    math::$floor(self) as i64
                }
            }
            #[inline(always)]
            fn atan2(self, x: Self) -> Self {
                <$t as math::Atan2>::atan2(self, x)
            }
            #[inline(always)]
            fn is_finite(self) -> bool {
                <$t>::is_finite(self)
            }
            #[inline(always)]
            fn next_up(self) -> Self {
                <$t>::next_up(self)
            }
            #[inline(always)]
            fn next_down(self) -> Self {
                <$t>::next_down(self)
            }
            const ROUND_OFF: RoundOff = RoundOff {
                relative: <$t>::EPSILON as f64 * 0.5,
                absolute: 0.0,
                add: 1,
                dot: 3,
            };
            #[inline(always)]
            fn offset_along(
                p: crate::Vec3<Self>,
                n: crate::Vec3<Self>,
                d: Self,
                back: bool,
            ) -> crate::Vec3<Self> {
                // With u = EPSILON / 2 and the moved distance D: each sum p_i + o_i, o_i = n_i D (1 + e_i),
                // |e_i| <= u, is rounded by at most u |p_i + o_i|, so along n the result loses at most
                // u (|p|_1 + |n|_1 D (1 + u)) <= u |p|_1 + 1.74 u D (1 + u); the products leave
                // D sum n_i^2 (1 + e_i) >= D (1 - 5u) for a unit n (|n|^2 within 4u of 1, the same
                // assumption as pbrt-v4's per-component rounding). The computed
                // D >= (d + 2u |p|_1 (1 - 2u)) (1 - u)^2 (1 + 16u) >= (d + 1.99 u |p|_1) (1 + 13u), so the
                // move along n is at least D (1 - 6.8u) - u |p|_1 > d. The smallest normal number added
                // keeps a point at the origin with d = 0 from staying on its surface.
                let l1 = p.x.abs() + p.y.abs() + p.z.abs();
                let moved =
                    (d + l1 * <$t>::EPSILON) * (1.0 + 8.0 * <$t>::EPSILON) + <$t>::MIN_POSITIVE;
                moved_along(p, n, moved, back).0
            }
            #[inline(always)]
            fn rounding_error(n: u32, magnitude: Self) -> Self {
                let nu = n as $t * (<$t>::EPSILON * 0.5);
                nu / (1.0 - nu) * magnitude
            }
            #[inline(always)]
            fn far_recip(inv: Self) -> Self {
                // The far distance is then rounded four times (the reciprocal, this product, the
                // difference, the last product), each by at most u = EPSILON / 2, so it is at least
                // exact (1 + 8u) (1 - u)^4 > exact: 1 + 4 EPSILON = 1 + 8u is exact in this type.
                inv * (1.0 + 4.0 * <$t>::EPSILON)
            }
            #[inline(always)]
            fn widen_far(t: Self) -> Self {
                t
            }
        }
    };
}

float_real!(
    f32,
    "f32",
    1 << f32::MANTISSA_DIGITS,
    sqrtf,
    expf,
    logf,
    powf,
    floorf
);
#[cfg(feature = "f64")]
float_real!(f64, "f64", u32::MAX, sqrt, exp, log, pow, floor);

/// Tangent in `f64`, for set-up code (camera) that runs once per image, not per ray.
pub(crate) fn tan_f64(x: f64) -> f64 {
    math::tan(x)
}

// Written in `f64` and fixed point beside `f32`: left out of builds without either.
#[cfg(all(test, feature = "f64", feature = "fixed"))]
mod tests {
    use super::*;

    /// The quantisation as documented: clamped to `[0, 1]` (NaN to 0), times 65535, rounded to nearest.
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    fn unorm16_by_clamping(v: f32) -> u16 {
        if !(v > 0.0) {
            0
        } else if v >= 1.0 {
            u16::MAX
        } else {
            (v * 65535.0 + 0.5) as u16
        }
    }

    /// The saturating conversion equals the clamp for every f32 of either sign from 2^-30 up (every
    /// 61st bit pattern, and every pattern near 0, 1 and 65535/65536), zeros, infinities and NaNs.
    #[test]
    fn unorm16_saturates_as_the_clamp_would() {
        let near = |x: f32| (x.to_bits() - 4096..x.to_bits() + 4096).map(f32::from_bits);
        let sweep = (0x3080_0000u32..0x7f80_0000)
            .step_by(61)
            .map(f32::from_bits);
        let special = [0.0, f32::MIN_POSITIVE, f32::MAX, f32::INFINITY, f32::NAN];
        for v in sweep
            .chain(near(1.0))
            .chain(near(65535.0 / 65536.0))
            .chain(near(0.5 / 65535.0))
            .chain(special)
        {
            for v in [v, -v] {
                assert_eq!(
                    v.to_unorm16(),
                    unorm16_by_clamping(v),
                    "{v:e} ({:#x})",
                    v.to_bits()
                );
            }
        }
    }

    #[test]
    fn gamma_matches_pbrt() {
        let g = <f32 as Real>::rounding_error(3, 1.0);
        let u = f32::EPSILON * 0.5;
        assert_eq!(g, 3.0 * u / (1.0 - 3.0 * u));
        assert!(<f64 as Real>::rounding_error(5, 2.0) > 0.0);
    }

    #[test]
    fn min_max_clamp() {
        assert_eq!(Real::min(1.0f32, 2.0), 1.0);
        assert_eq!(Real::max(1.0f64, 2.0), 2.0);
        assert_eq!(f32::NAN.clamp_to(0.0, 1.0), 0.0);
        assert_eq!(3.0f32.clamp_to(0.0, 1.0), 1.0);
        assert_eq!(2.0f64.with_sign_of(-0.5), -2.0);
    }

    /// `floor_i64` equals the default's `floor().to_f64() as i64` (the texture cells' integer) for edge
    /// values and a sweep of every type's range.
    #[test]
    fn floor_i64_matches_the_f64_route() {
        fn check<R: Real + core::fmt::Debug>(x: R) {
            assert_eq!(x.floor_i64(), x.floor().to_f64() as i64, "{x:?}");
        }
        let edges = [
            0.0f32,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            2.5,
            -2.5,
            8388607.5,
            -8388607.5,
            16777216.0,
            2147483520.0,
            2147483648.0,
            -2147483648.0,
            -2147483904.0,
            4294967296.0,
            9.3e18,
            -9.3e18,
            1e30,
            -1e30,
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
            1e-45,
            -1e-45,
        ];
        #[cfg(feature = "f64")]
        for x in [
            -2147483647.5f64,
            -2147483648.5,
            -2147483647.0,
            2147483647.5,
            -0.25,
            -1e-300,
        ] {
            check(x);
            check(x.next_up());
            check(x.next_down());
        }
        for x in edges {
            check(x);
            check(x as f64);
            check(x.next_up());
            check(x.next_down());
        }
        // Every 2^20th f32 bit pattern (both signs, all exponents).
        for bits in (0..=u32::MAX).step_by(1 << 20) {
            check(f32::from_bits(bits));
            check(f32::from_bits(bits | 0x7ff));
        }
        #[cfg(feature = "fixed")]
        for bits in (i32::MIN..=i32::MAX).step_by(4099) {
            check(crate::Fixed::from_bits(bits));
        }
        #[cfg(feature = "fixed")]
        for bits in [
            i32::MIN,
            i32::MIN + 1,
            -65537,
            -65536,
            -65535,
            -1,
            0,
            1,
            65535,
            65536,
            i32::MAX,
        ] {
            check(crate::Fixed::from_bits(bits));
        }
    }
}
