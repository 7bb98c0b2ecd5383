//! `f64` vectors for set-up that runs once per image or per shape in `f64` whatever the numeric type (the
//! camera's frame, the duals of parallelograms and triangles), as plain `[f64; 3]` arithmetic: it does
//! not need `f64` to be a [`crate::Real`], which the feature `f64` provides.
//!
//! Each operation is [`crate::Vec3`]'s for `f64`, in the same order of operations, so that the values
//! are bit for bit those of `Vec3<f64>`.

use crate::math;

/// A vector of `f64` components.
pub(crate) type F64x3 = [f64; 3];

/// `a - b`.
#[inline]
pub(crate) fn sub(a: F64x3, b: F64x3) -> F64x3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

/// `a * s`.
#[inline]
pub(crate) fn scale(a: F64x3, s: f64) -> F64x3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// `a . b`, summed left to right as [`crate::Real::dot3`].
#[inline]
pub(crate) fn dot(a: F64x3, b: F64x3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// `a x b`.
#[inline]
pub(crate) fn cross(a: F64x3, b: F64x3) -> F64x3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// `a` scaled to unit length; `None` for the zero vector or non-finite input (as
/// [`crate::Vec3::try_normalize`]).
#[inline]
pub(crate) fn try_normalize(a: F64x3) -> Option<F64x3> {
    let l = math::sqrt(dot(a, a));
    if l > 0.0 && l.is_finite() {
        Some([a[0] / l, a[1] / l, a[2] / l])
    } else {
        None
    }
}

#[cfg(all(test, feature = "f64"))]
mod tests {
    use super::*;
    use crate::Vec3;

    /// The same bits as `Vec3<f64>`, which the set-up used before.
    #[test]
    fn equals_vec3_f64() {
        let mut seed = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 200.0 - 100.0
        };
        for _ in 0..1000 {
            let a = [next(), next(), next()];
            let b = [next(), next(), next()];
            let s = next();
            let (va, vb) = (Vec3::<f64>::from_f64(a), Vec3::<f64>::from_f64(b));
            assert_eq!(sub(a, b), (va - vb).to_f64());
            assert_eq!(scale(a, s), (va * s).to_f64());
            assert_eq!(dot(a, b), va.dot(vb));
            assert_eq!(cross(a, b), va.cross(vb).to_f64());
            assert_eq!(
                try_normalize(a),
                va.try_normalize().map(|v| v.to_f64()),
                "a = {a:?}"
            );
        }
        assert_eq!(try_normalize([0.0; 3]), None);
        assert_eq!(try_normalize([f64::NAN, 0.0, 0.0]), None);
    }
}
