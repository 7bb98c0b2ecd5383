//! Three-component vectors over any [`Real`], and linear RGB colours.

use core::ops::{Add, AddAssign, Index, Mul, MulAssign, Neg, Sub};

use crate::real::Real;

/// A point or direction in 3D.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec3<R> {
    /// x component.
    pub x: R,
    /// y component.
    pub y: R,
    /// z component.
    pub z: R,
}

impl<R: Real> Vec3<R> {
    /// The zero vector.
    pub const ZERO: Self = Self::new(R::ZERO, R::ZERO, R::ZERO);

    /// Builds a vector from its components.
    #[inline(always)]
    pub const fn new(x: R, y: R, z: R) -> Self {
        Self { x, y, z }
    }
    /// The same value in all three components.
    #[inline(always)]
    pub const fn splat(v: R) -> Self {
        Self::new(v, v, v)
    }
    /// Converts from `f64` components (scene input).
    pub fn from_f64(v: [f64; 3]) -> Self {
        Self::new(R::from_f64(v[0]), R::from_f64(v[1]), R::from_f64(v[2]))
    }
    /// The components as `f64`.
    pub fn to_f64(self) -> [f64; 3] {
        [self.x.to_f64(), self.y.to_f64(), self.z.to_f64()]
    }
    /// Dot product.
    #[inline(always)]
    pub fn dot(self, o: Self) -> R {
        R::dot3([self.x, self.y, self.z], [o.x, o.y, o.z])
    }
    /// Cross product.
    #[inline(always)]
    pub fn cross(self, o: Self) -> Self {
        Self::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }
    /// Squared length.
    #[inline(always)]
    pub fn length_squared(self) -> R {
        self.dot(self)
    }
    /// Length.
    #[inline(always)]
    pub fn length(self) -> R {
        R::norm3([self.x, self.y, self.z])
    }
    /// The vector scaled to unit length; `None` for the zero vector or non-finite input. Each component
    /// is divided by the length, so that the result is unit to within a rounding of 1 whatever the
    /// length (fixed point's reciprocal of a long vector's length has few significant bits: a vector
    /// 250 long scaled by it would come out 0.4% short). [`Vec3::normalize`], for the vectors of about
    /// unit length the trace forms, multiplies by the reciprocal.
    // Out of line: its three divisions, inlined at each of its call sites, cost the Cortex-M0 firmware
    // 1.3 KB of flash it does not have; the calls are in set-up and once per hit of a smooth triangle.
    #[inline(never)]
    pub fn try_normalize(self) -> Option<Self> {
        let l = self.length();
        if l > R::ZERO && l.is_finite() {
            Some(Self::new(self.x / l, self.y / l, self.z / l))
        } else {
            None
        }
    }
    /// The vector scaled to unit length by the reciprocal of its length. The caller guarantees a
    /// non-zero vector, of a length not far from 1 in fixed point (see [`Vec3::try_normalize`]).
    #[inline(always)]
    pub fn normalize(self) -> Self {
        self * self.length().recip()
    }
    /// Component-wise absolute value.
    #[inline(always)]
    pub fn abs(self) -> Self {
        Self::new(self.x.abs(), self.y.abs(), self.z.abs())
    }
    /// Component-wise product.
    #[inline(always)]
    pub fn mul_elem(self, o: Self) -> Self {
        Self::new(self.x * o.x, self.y * o.y, self.z * o.z)
    }
    /// Component-wise minimum.
    #[inline(always)]
    pub fn min(self, o: Self) -> Self {
        Self::new(self.x.min(o.x), self.y.min(o.y), self.z.min(o.z))
    }
    /// Component-wise maximum.
    #[inline(always)]
    pub fn max(self, o: Self) -> Self {
        Self::new(self.x.max(o.x), self.y.max(o.y), self.z.max(o.z))
    }
    /// The largest component.
    #[inline(always)]
    pub fn max_elem(self) -> R {
        self.x.max(self.y).max(self.z)
    }
    /// True when every component is finite.
    #[inline(always)]
    pub fn is_finite(self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
    /// Index of the component with the largest absolute value.
    #[inline]
    pub fn max_axis(self) -> usize {
        let a = self.abs();
        if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        }
    }
}

impl<R> Index<usize> for Vec3<R> {
    type Output = R;
    #[inline(always)]
    fn index(&self, i: usize) -> &R {
        match i {
            0 => &self.x,
            1 => &self.y,
            _ => &self.z,
        }
    }
}

impl<R: Real> Add for Vec3<R> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl<R: Real> AddAssign for Vec3<R> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl<R: Real> Sub for Vec3<R> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl<R: Real> Neg for Vec3<R> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y, -self.z)
    }
}
impl<R: Real> Mul<R> for Vec3<R> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: R) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }
}

/// A linear RGB triple: radiance, reflectance, throughput or transmittance.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Rgb<R> {
    /// Red.
    pub r: R,
    /// Green.
    pub g: R,
    /// Blue.
    pub b: R,
}

impl<R: Real> Rgb<R> {
    /// Black.
    pub const BLACK: Self = Self::new(R::ZERO, R::ZERO, R::ZERO);
    /// White (all ones).
    pub const WHITE: Self = Self::new(R::ONE, R::ONE, R::ONE);

    /// Builds a colour.
    #[inline(always)]
    pub const fn new(r: R, g: R, b: R) -> Self {
        Self { r, g, b }
    }
    /// A grey.
    #[inline(always)]
    pub const fn splat(v: R) -> Self {
        Self::new(v, v, v)
    }
    /// Converts from `f64` channels (scene input).
    pub fn from_f64(v: [f64; 3]) -> Self {
        Self::new(R::from_f64(v[0]), R::from_f64(v[1]), R::from_f64(v[2]))
    }
    /// The channels as `f32`.
    #[inline]
    pub fn to_f32(self) -> [f32; 3] {
        [self.r.to_f32(), self.g.to_f32(), self.b.to_f32()]
    }
    /// The largest channel.
    #[inline(always)]
    pub fn max_channel(self) -> R {
        self.r.max(self.g).max(self.b)
    }
    /// True when every channel is exactly zero.
    #[inline(always)]
    pub fn is_black(self) -> bool {
        self.r == R::ZERO && self.g == R::ZERO && self.b == R::ZERO
    }
    /// True when every channel is finite.
    #[inline(always)]
    pub fn is_finite(self) -> bool {
        self.r.is_finite() && self.g.is_finite() && self.b.is_finite()
    }
    /// Applies `f` to every channel.
    #[inline(always)]
    pub fn map(self, f: impl Fn(R) -> R) -> Self {
        Self::new(f(self.r), f(self.g), f(self.b))
    }
}

impl<R: Real> Add for Rgb<R> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        Self::new(self.r + o.r, self.g + o.g, self.b + o.b)
    }
}
impl<R: Real> AddAssign for Rgb<R> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        *self = *self + o;
    }
}
impl<R: Real> Mul for Rgb<R> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, o: Self) -> Self {
        Self::new(self.r * o.r, self.g * o.g, self.b * o.b)
    }
}
impl<R: Real> MulAssign for Rgb<R> {
    #[inline(always)]
    fn mul_assign(&mut self, o: Self) {
        *self = *self * o;
    }
}
impl<R: Real> Mul<R> for Rgb<R> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: R) -> Self {
        Self::new(self.r * s, self.g * s, self.b * s)
    }
}

// Written in `f64` and fixed point beside `f32`: left out of builds without either.
#[cfg(all(test, feature = "f64", feature = "fixed"))]
mod tests {
    use super::*;

    #[test]
    fn cross_and_dot() {
        let x = Vec3::new(1.0f64, 0.0, 0.0);
        let y = Vec3::new(0.0, 1.0, 0.0);
        assert_eq!(x.cross(y), Vec3::new(0.0, 0.0, 1.0));
        assert_eq!(x.dot(y), 0.0);
        assert!(Vec3::<f32>::ZERO.try_normalize().is_none());
        assert_eq!(Vec3::new(0.0f32, -3.0, 2.0).max_axis(), 1);
    }

    /// `try_normalize` gives a unit vector to within a few roundings of 1 at any length, long vectors in
    /// fixed point included (scaled by their length's reciprocal they came out up to 0.4% short).
    #[test]
    fn try_normalize_is_unit_at_every_length() {
        fn check<R: Real>() {
            let round = R::ROUND_OFF;
            for case in 0..2000u64 {
                let seed = 0x0a17_0000 + case;
                let mut rng = crate::test_rng::Rng(seed);
                let size = libm::pow(10.0, rng.range(0.0, 4.0));
                let v = rng.point::<R>([0.0; 3], size);
                let Some(n) = v.try_normalize() else {
                    continue;
                };
                let l = v.length().to_f64();
                let off = (n.dot(n).to_f64() - 1.0).abs();
                let tol = 8.0 * (round.relative + round.absolute * (1.0 + 1.0 / l));
                assert!(
                    off <= tol,
                    "{}: seed {seed:#x}: |n|^2 = 1 {off:+e} for a vector {l} long (at most {tol:e})",
                    R::NAME
                );
            }
        }
        check::<f32>();
        check::<crate::Fixed>();
    }
}
