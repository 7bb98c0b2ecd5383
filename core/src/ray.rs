//! Rays and robust spawning of new rays from surface points.

use crate::real::Real;
use crate::vec3::Vec3;

/// A half-line `o + t d` with a unit direction `d`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray<R> {
    /// Origin.
    pub o: Vec3<R>,
    /// Unit direction.
    pub d: Vec3<R>,
}

impl<R: Real> Ray<R> {
    /// A ray from `o` along the unit direction `d`.
    #[inline(always)]
    pub const fn new(o: Vec3<R>, d: Vec3<R>) -> Self {
        Self { o, d }
    }
    /// The point at parameter `t`.
    #[inline(always)]
    pub fn at(&self, t: R) -> Vec3<R> {
        self.o + self.d * t
    }
}

/// Moves a surface point off its surface, to the side that direction `w` leaves towards, far enough that
/// a ray from the result cannot intersect the same surface again (pbrt-v4 `OffsetRayOrigin`).
///
/// `p_error` bounds the absolute error of each component of `p` (it comes with the [`crate::Hit`]);
/// the point moves along the geometric normal `n` by at least `|n| . p_error`, counted after the rounding
/// of the move ([`Real::offset_along`]: pbrt's rounding of each component away from the surface for fixed
/// point, a slightly longer move for floats).
// Inlined into the trace loop, except on ARMv6-M, whose flash cannot hold the copies (see
// docs/embedded.md, "Changed in the fifth session of 2026-12-15").
#[cfg_attr(
    not(all(target_arch = "arm", not(target_has_atomic = "32"))),
    inline(always)
)]
#[cfg_attr(all(target_arch = "arm", not(target_has_atomic = "32")), inline)]
pub fn offset_ray_origin<R: Real>(p: Vec3<R>, p_error: Vec3<R>, n: Vec3<R>, w: Vec3<R>) -> Vec3<R> {
    offset_ray_origin_to(p, p_error, n, w.dot(n) < R::ZERO)
}

/// [`offset_ray_origin`] for a direction on the side of `-n` (`back`) or of `n`: the direction matters
/// only through that side, so rays that leave a hit to the same side can share one origin.
#[cfg_attr(
    not(all(target_arch = "arm", not(target_has_atomic = "32"))),
    inline(always)
)]
#[cfg_attr(all(target_arch = "arm", not(target_has_atomic = "32")), inline)]
pub fn offset_ray_origin_to<R: Real>(
    p: Vec3<R>,
    p_error: Vec3<R>,
    n: Vec3<R>,
    back: bool,
) -> Vec3<R> {
    R::offset_along(p, n, n.abs().dot(p_error), back)
}
