//! Shapes and their ray intersection.
//!
//! Every shape intersects in coordinates relative to itself (its centre, corner or first vertex), so the
//! numbers stay small where precision matters, and returns a [`Hit`] with an error bound on the hit point.
//! A new ray leaving the hit is started at [`crate::ray::offset_ray_origin`] of that bound, which puts it
//! strictly on the intended side of the surface as the intersection routine itself sees the surface: the
//! routine then computes a non-positive `t` for the surface it left, and `t > 0` is the only test needed.
//! No epsilon appears anywhere.

pub use crate::cone::Cone;
use crate::ray::Ray;
use crate::real::Real;
use crate::setup;
use crate::vec3::Vec3;

/// What a ray hit: distance, point, outward geometric normal, surface coordinates and the point's
/// error bound.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit<R> {
    /// Distance along the (unit) ray direction.
    pub t: R,
    /// The hit point, on the surface up to `p_error`.
    pub p: Vec3<R>,
    /// Unit geometric normal pointing out of the shape (for planar shapes: the side given by the winding or
    /// the stated normal).
    pub n: Vec3<R>,
    /// Unit shading normal, on the same side as `n`: interpolated from vertex normals on smooth
    /// triangles, equal to `n` elsewhere.
    pub ns: Vec3<R>,
    /// Surface coordinates; in `[0, 1]^2` for bounded shapes (see each shape for its mapping). Spheres,
    /// cones and boxes leave theirs to [`Shape::uv`] (here 0): use that for every shape.
    pub uv: (R, R),
    /// Bound on the absolute error of each component of `p`.
    pub p_error: Vec3<R>,
}

/// A hit found by [`Shape::candidate`]: complete, or (for a sphere) only its distance until it is known
/// to be the nearest and [`Shape::complete`] finishes it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate<R> {
    t: R,
    hit: Option<Hit<R>>,
}

impl<R: Copy> Candidate<R> {
    /// The distance along the ray.
    #[inline]
    pub fn t(&self) -> R {
        self.t
    }
}

/// Why a shape could not be built from its parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeError {
    /// A length (radius, edge, normal) is zero, negative or not finite.
    Degenerate,
    /// A coordinate is NaN or infinite.
    NotFinite,
}

impl core::fmt::Display for ShapeError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ShapeError::Degenerate => f.write_str("degenerate shape (zero size or zero vector)"),
            ShapeError::NotFinite => f.write_str("coordinate is not a finite number"),
        }
    }
}

impl core::error::Error for ShapeError {}

/// A sphere. Its surface coordinates are longitude and latitude with the poles on the y axis
/// ([`Sphere::uv`], through [`Shape::uv`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere<R> {
    /// Centre.
    pub center: Vec3<R>,
    /// Radius, positive. Set with [`Shape::sphere`], which also forms `1 / radius`: to resize a sphere,
    /// build it again (as a plane's tangents follow from its normal).
    pub radius: R,
    /// `1 / radius`, formed once by [`Shape::sphere`]: every hit's normal is scaled by it, and a division
    /// is a software routine on the devices (about 120 instructions in fixed point on a Cortex-M0).
    inv_radius: R,
}

/// An infinite plane through `point` with unit `normal`. `uv` are the plane coordinates of the hit along two
/// unit tangents, unbounded (textures tile them).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane<R> {
    /// A point of the plane; plane coordinates are measured from it.
    pub point: Vec3<R>,
    /// Unit normal (the outward side).
    pub normal: Vec3<R>,
    /// First unit tangent.
    pub tangent_u: Vec3<R>,
    /// Second unit tangent.
    pub tangent_v: Vec3<R>,
}

/// A planar shape spanned by two edges from a corner: the triangle `C + xU + yV, x, y >= 0, x + y <= 1`
/// or the parallelogram `C + xU + yV, (x, y) in [0,1]^2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spanned<R> {
    /// The corner `C` (first vertex).
    pub corner: Vec3<R>,
    /// Edge `U`.
    pub u: Vec3<R>,
    /// Edge `V`.
    pub v: Vec3<R>,
    /// Unit normal, `normalize(U x V)`.
    pub normal: Vec3<R>,
    /// Dual of `U`: `x = (P - C) . dual_u` solves the 2x2 system even when `U` and `V` are not perpendicular.
    pub dual_u: Vec3<R>,
    /// Dual of `V`: `y = (P - C) . dual_v`.
    pub dual_v: Vec3<R>,
    /// The vertices `C`, `C + U`, `C + V` exactly as given (triangles): the watertight edge test computes
    /// each edge from these, so triangles sharing an edge agree bit for bit on which side a ray passes.
    pub vertices: [Vec3<R>; 3],
}

/// A disk: centre, unit normal, radius; `uv` maps the disk's bounding square to `[0,1]^2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Disk<R> {
    /// Centre.
    pub center: Vec3<R>,
    /// Unit normal.
    pub normal: Vec3<R>,
    /// Radius.
    pub radius: R,
    /// First unit tangent.
    pub tangent_u: Vec3<R>,
    /// Second unit tangent.
    pub tangent_v: Vec3<R>,
}

/// An axis-aligned box; `uv` ([`AaBox::uv`]) are the coordinates on the face hit, scaled to `[0,1]^2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AaBox<R> {
    /// Minimum corner.
    pub min: Vec3<R>,
    /// Maximum corner.
    pub max: Vec3<R>,
}

/// Every shape the tracer knows, dispatched by `match` (a closed set, no trait objects).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape<R> {
    /// A sphere.
    Sphere(Sphere<R>),
    /// An infinite plane.
    Plane(Plane<R>),
    /// A triangle.
    Triangle(Spanned<R>),
    /// A parallelogram.
    Parallelogram(Spanned<R>),
    /// A disk.
    Disk(Disk<R>),
    /// An axis-aligned box.
    Box(AaBox<R>),
    /// An open cone or cylinder (no end caps).
    Cone(Cone<R>),
    /// A triangle with vertex normals, interpolated for shading (NFF's `pp`).
    SmoothTriangle(SmoothTriangle<R>),
}

/// A triangle whose shading normal is interpolated from its three vertex normals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmoothTriangle<R> {
    /// The geometry.
    pub tri: Spanned<R>,
    /// Unit vertex normals at the corner, `corner + u` and `corner + v`.
    pub normals: [Vec3<R>; 3],
}

fn finite3<R: Real>(v: Vec3<R>) -> Result<Vec3<R>, ShapeError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(ShapeError::NotFinite)
    }
}

/// Two unit tangents completing the unit normal `n` to a right-handed frame (Duff et al. 2017).
fn tangents<R: Real>(n: Vec3<R>) -> (Vec3<R>, Vec3<R>) {
    let sign = R::ONE.with_sign_of(n.z);
    let a = -(sign + n.z).recip();
    let b = n.x * n.y * a;
    let u = Vec3::new(R::ONE + sign * n.x * n.x * a, sign * b, -sign * n.x);
    let v = Vec3::new(b, sign + n.y * n.y * a, -n.y);
    (u, v)
}

impl<R: Real> Shape<R> {
    /// A sphere of positive radius.
    ///
    /// # Errors
    /// [`ShapeError`] for a non-positive or non-finite radius or centre.
    pub fn sphere(center: Vec3<R>, radius: R) -> Result<Self, ShapeError> {
        let center = finite3(center)?;
        if !radius.is_finite() {
            return Err(ShapeError::NotFinite);
        }
        if radius <= R::ZERO || radius * radius <= R::ZERO {
            return Err(ShapeError::Degenerate);
        }
        Ok(Shape::Sphere(Sphere {
            center,
            radius,
            inv_radius: radius.recip(),
        }))
    }

    /// An infinite plane through `point` with normal `normal` (any length but zero).
    ///
    /// # Errors
    /// [`ShapeError`] for a zero or non-finite normal.
    pub fn plane(point: Vec3<R>, normal: Vec3<R>) -> Result<Self, ShapeError> {
        let point = finite3(point)?;
        let normal = finite3(normal)?
            .try_normalize()
            .ok_or(ShapeError::Degenerate)?;
        let (tangent_u, tangent_v) = tangents(normal);
        Ok(Shape::Plane(Plane {
            point,
            normal,
            tangent_u,
            tangent_v,
        }))
    }

    fn spanned(corner: Vec3<R>, u: Vec3<R>, v: Vec3<R>) -> Result<Spanned<R>, ShapeError> {
        let corner = finite3(corner)?;
        let u = finite3(u)?;
        let v = finite3(v)?;
        // Set-up in f64, once per shape: the normal and the duals involve |U x V|^2, a fourth power of the
        // size, which would lose all precision in fixed point for small shapes.
        let (u64, v64) = (u.to_f64(), v.to_f64());
        let n = setup::cross(u64, v64);
        let nn = setup::dot(n, n);
        if nn <= 0.0 || !nn.is_finite() {
            return Err(ShapeError::Degenerate);
        }
        let inv = 1.0 / nn;
        let dual_u = setup::scale(setup::cross(v64, n), inv);
        let dual_v = setup::scale(setup::cross(n, u64), inv);
        let normal = setup::try_normalize(n).ok_or(ShapeError::Degenerate)?;
        let (normal, dual_u, dual_v) = (
            Vec3::<R>::from_f64(normal),
            Vec3::<R>::from_f64(dual_u),
            Vec3::<R>::from_f64(dual_v),
        );
        let saturated = |w: Vec3<R>| w.x.is_saturated() || w.y.is_saturated() || w.z.is_saturated();
        if !(dual_u.is_finite() && dual_v.is_finite()) || saturated(dual_u) || saturated(dual_v) {
            return Err(ShapeError::Degenerate);
        }
        Ok(Spanned {
            corner,
            u,
            v,
            normal,
            dual_u,
            dual_v,
            vertices: [corner, corner + u, corner + v],
        })
    }

    /// The triangle `a, b, c`; its normal is `(b - a) x (c - a)` normalised (counter-clockwise winding faces
    /// the viewer), `uv` are the barycentric weights of `b` and `c`.
    ///
    /// # Errors
    /// [`ShapeError::Degenerate`] for a triangle of zero area.
    pub fn triangle(a: Vec3<R>, b: Vec3<R>, c: Vec3<R>) -> Result<Self, ShapeError> {
        let mut t = Self::spanned(a, b - a, c - a)?;
        t.vertices = [a, b, c];
        Ok(Shape::Triangle(t))
    }

    /// A triangle with unit vertex normals `na, nb, nc` (any length but zero; normalised here). A hit's
    /// shading normal is their interpolation, never flipped per hit: the caller puts them on the side of
    /// the winding's normal `(b - a) x (c - a)`, as the NFF reader does for each polygon from the file's
    /// values in `f64`. A per-hit test would decide the side of a normal that lies in the triangle's
    /// plane by its rounding, differently in each numeric type.
    ///
    /// # Errors
    /// [`ShapeError::Degenerate`] for a zero-area triangle or a zero normal.
    pub fn smooth_triangle(
        vertices: [Vec3<R>; 3],
        normals: [Vec3<R>; 3],
    ) -> Result<Self, ShapeError> {
        let [a, b, c] = vertices;
        let mut tri = Self::spanned(a, b - a, c - a)?;
        tri.vertices = vertices;
        let mut ns = [Vec3::ZERO; 3];
        for (dst, src) in ns.iter_mut().zip(normals) {
            *dst = finite3(src)?
                .try_normalize()
                .ok_or(ShapeError::Degenerate)?;
        }
        Ok(Shape::SmoothTriangle(SmoothTriangle { tri, normals: ns }))
    }

    /// An open cone or cylinder; see [`Cone::new`].
    ///
    /// # Errors
    /// As for [`Cone::new`].
    pub fn cone(base: Vec3<R>, r0: R, apex: Vec3<R>, r1: R) -> Result<Self, ShapeError> {
        Ok(Shape::Cone(Cone::new(base, r0, apex, r1)?))
    }

    /// The parallelogram `P = C + xU + yV`, `(x, y)` in `[0,1]^2`, which are also its `uv`.
    ///
    /// # Errors
    /// [`ShapeError::Degenerate`] when `U` and `V` are parallel or zero.
    pub fn parallelogram(corner: Vec3<R>, u: Vec3<R>, v: Vec3<R>) -> Result<Self, ShapeError> {
        Ok(Shape::Parallelogram(Self::spanned(corner, u, v)?))
    }

    /// A disk.
    ///
    /// # Errors
    /// [`ShapeError`] for a zero normal or non-positive radius.
    pub fn disk(center: Vec3<R>, normal: Vec3<R>, radius: R) -> Result<Self, ShapeError> {
        let center = finite3(center)?;
        let normal = finite3(normal)?
            .try_normalize()
            .ok_or(ShapeError::Degenerate)?;
        if !radius.is_finite() {
            return Err(ShapeError::NotFinite);
        }
        if radius <= R::ZERO {
            return Err(ShapeError::Degenerate);
        }
        let (tangent_u, tangent_v) = tangents(normal);
        Ok(Shape::Disk(Disk {
            center,
            normal,
            radius,
            tangent_u,
            tangent_v,
        }))
    }

    /// The axis-aligned box spanned by two opposite corners (in any order).
    ///
    /// # Errors
    /// [`ShapeError::Degenerate`] when the box is flat along an axis.
    pub fn aabox(a: Vec3<R>, b: Vec3<R>) -> Result<Self, ShapeError> {
        let a = finite3(a)?;
        let b = finite3(b)?;
        let min = a.min(b);
        let max = a.max(b);
        if !(min.x < max.x && min.y < max.y && min.z < max.z) {
            return Err(ShapeError::Degenerate);
        }
        Ok(Shape::Box(AaBox { min, max }))
    }

    /// True when a ray that leaves this shape's surface from one of its hits, from an origin offset off
    /// the surface to the side it leaves to ([`offset_ray_origin_to`](crate::ray::offset_ray_origin_to)),
    /// cannot meet the shape again: `back` is that side, against the hit's geometric normal (`false`:
    /// along it). Flat shapes (planes, triangles, parallelograms, disks) on either side: the origin is
    /// off their plane on the side the ray heads to. Spheres, boxes and cones when the ray leaves
    /// outward (against the normal of an inside-out cone, which points in): from outside a convex
    /// body (a cone's surface bounds a convex frustum), heading away from its surface. Not a ray
    /// leaving inward, which may meet the far side.
    ///
    /// It is exact up to the rounding of the side itself: a box's normal is an axis, exact; a plane's
    /// is the one its test divides by, so a ray the side test sends away the plane test finds heading
    /// away too; a curved surface's normal carries its hit's rounding, so a ray leaving it within that
    /// of the tangent plane may in exact arithmetic graze the surface again, which a search could only
    /// report as a hit where the ray leaves (self-intersection). The re-intersection suite
    /// (`tests/tests/reintersect.rs`) checks each shape's own test against this at many scales.
    #[inline]
    pub fn leaves_clear(&self, back: bool) -> bool {
        match self {
            Shape::Plane(_)
            | Shape::Triangle(_)
            | Shape::Parallelogram(_)
            | Shape::Disk(_)
            | Shape::SmoothTriangle(_) => true,
            Shape::Sphere(_) | Shape::Box(_) => !back,
            Shape::Cone(c) => back == c.inside_out,
        }
    }

    /// [`Shape::intersect`] with a sphere's hit left as its distance: the nearest-hit loops complete
    /// only the winner ([`Shape::complete`]), and shadow rays never.
    ///
    /// The sphere test, the commonest and the cheapest, is inlined into the loops over objects; the other
    /// shapes are one call away, so that the loops stay small.
    #[inline(always)]
    pub fn candidate(&self, ray: &Ray<R>, t_max: R) -> Option<Candidate<R>> {
        match self {
            Shape::Sphere(s) => s
                .intersect_t(ray, t_max)
                .map(|t| Candidate { t, hit: None }),
            other => other.candidate_full(ray, t_max),
        }
    }

    /// [`Shape::candidate`] for the shapes whose candidate is their whole hit.
    #[inline(never)]
    fn candidate_full(&self, ray: &Ray<R>, t_max: R) -> Option<Candidate<R>> {
        self.intersect(ray, t_max).map(|h| Candidate {
            t: h.t,
            hit: Some(h),
        })
    }

    /// The hit of a [`Candidate`] this shape returned for `ray`: the same as [`Shape::intersect`]'s.
    /// `None` only for a sphere's candidate handed to another shape.
    #[inline]
    pub fn complete(&self, ray: &Ray<R>, c: Candidate<R>) -> Option<Hit<R>> {
        match (c.hit, self) {
            (Some(h), _) => Some(h),
            (None, Shape::Sphere(s)) => Some(s.hit_at(ray, c.t)),
            (None, _) => None,
        }
    }

    /// The nearest intersection with `0 < t < t_max`.
    #[inline]
    pub fn intersect(&self, ray: &Ray<R>, t_max: R) -> Option<Hit<R>> {
        match self {
            Shape::Sphere(s) => s.intersect(ray, t_max),
            Shape::Plane(p) => p.intersect(ray, t_max),
            Shape::Triangle(s) => s.intersect::<true>(ray, t_max),
            Shape::Parallelogram(s) => s.intersect::<false>(ray, t_max),
            Shape::Disk(d) => d.intersect(ray, t_max),
            Shape::Box(b) => b.intersect(ray, t_max),
            Shape::Cone(c) => c.intersect(ray, t_max),
            Shape::SmoothTriangle(s) => s.intersect(ray, t_max),
        }
    }

    /// The surface coordinates of a hit on this shape: [`Hit::uv`], but for spheres and cones, whose
    /// angular coordinates ([`Sphere::uv`], [`Cone::uv`]) are computed here rather than for every hit.
    #[inline]
    pub fn uv(&self, h: &Hit<R>) -> (R, R) {
        match self {
            Shape::Sphere(_) => Sphere::uv(h.n),
            Shape::Cone(c) => c.uv(h.p),
            Shape::Box(b) => b.uv(h),
            _ => h.uv,
        }
    }

    /// The axis-aligned bounds of the shape, `None` for the unbounded plane.
    pub fn bounds(&self) -> Option<(Vec3<R>, Vec3<R>)> {
        match self {
            Shape::Sphere(s) => {
                let r = Vec3::splat(s.radius);
                Some((s.center - r, s.center + r))
            }
            Shape::Plane(_) => None,
            Shape::Triangle(s) => {
                let b = s.corner + s.u;
                let c = s.corner + s.v;
                Some((s.corner.min(b).min(c), s.corner.max(b).max(c)))
            }
            Shape::Parallelogram(s) => {
                let b = s.corner + s.u;
                let c = s.corner + s.v;
                let d = b + s.v;
                Some((s.corner.min(b).min(c).min(d), s.corner.max(b).max(c).max(d)))
            }
            Shape::Disk(d) => {
                // Extent of a disk along axis i is r * sqrt(1 - n_i^2).
                let e = |ni: R| d.radius * (R::ONE - ni * ni).max(R::ZERO).sqrt();
                let ext = Vec3::new(e(d.normal.x), e(d.normal.y), e(d.normal.z));
                Some((d.center - ext, d.center + ext))
            }
            Shape::Box(b) => Some((b.min, b.max)),
            Shape::Cone(c) => Some(c.bounds()),
            Shape::SmoothTriangle(s) => {
                let b = s.tri.corner + s.tri.u;
                let c = s.tri.corner + s.tri.v;
                Some((s.tri.corner.min(b).min(c), s.tri.corner.max(b).max(c)))
            }
        }
    }
}

impl<R: Real> Sphere<R> {
    /// The longitude-latitude coordinates of the point with unit normal `n`, poles on the y axis:
    /// `u = 1/2 + atan2(n.x, n.z) / 2 pi` (1/2 facing +z, growing towards +x: east, seen from +z; the seam
    /// `u = 0 / 1` faces -z) and `v = 1/2 - atan2(n.y, sqrt(n.x^2 + n.z^2)) / pi` (0 at the north pole +y,
    /// 1 at the south pole), so an equirectangular map's top row lies on the north pole. The latitude
    /// through `atan2` rather than `acos(n.y)` stays accurate near the poles.
    #[inline]
    pub fn uv(n: Vec3<R>) -> (R, R) {
        let pi = R::from_f64(core::f64::consts::PI);
        let lon = n.x.atan2(n.z);
        let lat = n.y.atan2((n.x * n.x + n.z * n.z).sqrt());
        (
            R::HALF + lon * (R::TWO * pi).recip(),
            R::HALF - lat * pi.recip(),
        )
    }

    /// Ray-sphere intersection with the stable quadratic of Haines et al., "Precision Improvements for
    /// Ray/Sphere Intersection" (Ray Tracing Gems, ch. 7), in coordinates relative to the centre.
    #[inline]
    pub fn intersect(&self, ray: &Ray<R>, t_max: R) -> Option<Hit<R>> {
        let t = self.intersect_t(ray, t_max)?;
        Some(self.hit_at(ray, t))
    }

    /// The distance of [`Sphere::intersect`]'s hit alone: what a candidate that may lose to a nearer one,
    /// or a shadow ray, needs. [`Sphere::hit_at`] completes it.
    #[inline(always)]
    pub fn intersect_t(&self, ray: &Ray<R>, t_max: R) -> Option<R> {
        let f = ray.o - self.center;
        let b = -f.dot(ray.d);
        // l: from the centre to the ray's closest approach. A component beyond the radius is an exact miss,
        // and otherwise |l|^2 <= 3 r^2 stays in range for fixed point.
        let l = f + ray.d * b;
        let r = self.radius;
        if l.x.abs() > r || l.y.abs() > r || l.z.abs() > r {
            return None;
        }
        let r2 = r * r;
        let disc = r2 - l.length_squared();
        if disc < R::ZERO {
            return None;
        }
        let s = disc.sqrt().with_sign_of(b);
        let q = b + s;
        if q == R::ZERO {
            return None;
        }
        // The other root, c / q with c = |f|^2 - r^2, is free of cancellation. Far from the sphere
        // (|b| > r) there is no cancellation in b - s either, and |f|^2 may be out of fixed point's range.
        let other = if b.abs() <= r {
            (f.length_squared() - r2) / q
        } else {
            b - s
        };
        let (mut t0, mut t1) = (other, q);
        if t0 > t1 {
            core::mem::swap(&mut t0, &mut t1);
        }
        let t = if t0 > R::ZERO {
            t0
        } else if t1 > R::ZERO {
            t1
        } else {
            return None;
        };
        if !(t < t_max) {
            return None;
        }
        Some(t)
    }

    /// The hit at distance `t` found by [`Sphere::intersect_t`] along the same ray.
    #[inline]
    pub fn hit_at(&self, ray: &Ray<R>, t: R) -> Hit<R> {
        let f = ray.o - self.center;
        // Re-project onto the surface (pbrt-v4): the error is then that of the scaling.
        let mut pc = f + ray.d * t;
        let len = pc.length();
        if len > R::ZERO {
            pc = pc * (self.radius / len);
        }
        let n = pc * self.inv_radius;
        let p = self.center + pc;
        let p_error = Vec3::new(
            R::rounding_error(5, pc.x.abs()) + R::rounding_error(1, p.x.abs()),
            R::rounding_error(5, pc.y.abs()) + R::rounding_error(1, p.y.abs()),
            R::rounding_error(5, pc.z.abs()) + R::rounding_error(1, p.z.abs()),
        );
        // The longitude-latitude uv costs two atan2: it is computed on demand, by `Shape::uv`, for the hits
        // that are shaded with an image, not for every candidate and shadow-ray hit.
        let uv = (R::ZERO, R::ZERO);
        Hit {
            t,
            p,
            n,
            ns: n,
            uv,
            p_error,
        }
    }
}

/// The intersection of a ray with the plane through `anchor` with unit normal `n`, in coordinates relative to
/// `anchor`: returns `t` and the hit point relative to `anchor`, re-projected onto the plane.
#[inline(always)]
fn plane_hit<R: Real>(ray: &Ray<R>, anchor: Vec3<R>, n: Vec3<R>, t_max: R) -> Option<(R, Vec3<R>)> {
    let den = ray.d.dot(n);
    if den == R::ZERO {
        return None;
    }
    let s = ray.o - anchor;
    let num = -s.dot(n);
    // `t = num / den` is positive only where both have the same sign (and `num` is not 0), so where
    // division is slow a plane behind the ray is refused before it: the same answer as testing the
    // quotient, NaN included.
    if R::SLOW_DIVISION && ((num > R::ZERO) != (den > R::ZERO) || num == R::ZERO) {
        return None;
    }
    let t = num / den;
    if !(t > R::ZERO && t < t_max) {
        return None;
    }
    let q = s + ray.d * t;
    let q = q - n * q.dot(n);
    Some((t, q))
}

/// Error bound of `anchor + q` for a point `q` re-projected onto a plane: the projection (a dot product and
/// a multiply-subtract) and the final addition, seven roundings in all. The bound is the same in every
/// component, of the size of the largest coordinate involved: the projection mixes all components, and an
/// axis-aligned plane must not get a zero offset along its normal (which would leave new rays on whichever
/// side rounding put the hit point, and let a coplanar neighbour catch them).
#[inline(always)]
fn planar_error<R: Real>(anchor: Vec3<R>, q: Vec3<R>) -> Vec3<R> {
    Vec3::splat(R::rounding_error(
        7,
        anchor.abs().max_elem() + q.abs().max_elem(),
    ))
}

impl<R: Real> Plane<R> {
    #[inline]
    fn intersect(&self, ray: &Ray<R>, t_max: R) -> Option<Hit<R>> {
        let (t, q) = plane_hit(ray, self.point, self.normal, t_max)?;
        Some(Hit {
            t,
            p: self.point + q,
            n: self.normal,
            ns: self.normal,
            uv: (q.dot(self.tangent_u), q.dot(self.tangent_v)),
            p_error: planar_error(self.point, q),
        })
    }
}

/// Lexicographic order of two points, the canonical order of an edge's ends.
#[inline(always)]
fn before<R: Real>(p: Vec3<R>, q: Vec3<R>) -> bool {
    if p.x != q.x {
        p.x < q.x
    } else if p.y != q.y {
        p.y < q.y
    } else {
        p.z < q.z
    }
}

/// The side of the edge `a -> b` that a ray from `o` along `d` passes: the sign of
/// `((a - o) x (b - o)) . d`, always computed with the ends in canonical order, so two triangles sharing the
/// edge get the same value with opposite signs and no ray slips between them.
///
/// It is evaluated as `((a - o) x (b - a)) . d`, the same value in exact arithmetic: the edge vector
/// `b - a` is taken from the vertices themselves, so the rounding error of the products scales with the
/// edge's length rather than with the distance to the ray's origin. With `(a - o) x (b - o)`, two nearly
/// parallel long vectors, the cross product cancelled, and for a small triangle far from the origin the
/// test was off by far more than the triangle's bounding box allows for: a ray could pass the edge shared
/// by two triangles on the side of the one whose box it misses, and a BVH then lost the hit (SPD sombrero
/// at size 4). In fixed point both forms are the same bits (its cross product is exact before rounding).
#[inline(always)]
fn edge_side<R: Real>(a: Vec3<R>, b: Vec3<R>, o: Vec3<R>, d: Vec3<R>) -> R {
    if before(a, b) {
        R::triple(a - o, b - a, d)
    } else {
        -R::triple(b - o, a - b, d)
    }
}

impl<R: Real> Spanned<R> {
    /// Watertight inside test of a triangle: the ray passes inside when it is on the same side of all three
    /// edges (zero counts as either side, so a ray through an edge or a vertex hits).
    #[inline]
    fn watertight_inside(&self, ray: &Ray<R>) -> bool {
        let [a, b, c] = self.vertices;
        let e0 = edge_side(a, b, ray.o, ray.d);
        let e1 = edge_side(b, c, ray.o, ray.d);
        let e2 = edge_side(c, a, ray.o, ray.d);
        (e0 >= R::ZERO && e1 >= R::ZERO && e2 >= R::ZERO)
            || (e0 <= R::ZERO && e1 <= R::ZERO && e2 <= R::ZERO)
    }

    /// Whether the plane hit `corner + q` lies within the triangle's bounding box, grown by its rounding:
    /// a check on the watertight test, whose edge signs are noise when the ray lies within rounding of
    /// the planes through its origin and all three edges (a sliver seen nearly edge-on from afar: in
    /// `f32`, a triangle 2 wide and 10^17 long seen from 4 10^18 away was hit at 14 times its length,
    /// outside the box that the BVH and the primary-ray culling trust). The point `q = s + d t` (`s` the
    /// origin relative to the corner) has `t = -(s . n) / (d . n)` off by at most
    /// `gamma(5) sqrt(3) (|s| + t) / |d . n|` (the condition numbers of the two dot products, times `t`);
    /// forming `q`, re-projecting it and adding the corner add `gamma(5) |q|` and `gamma(1) (|corner| +
    /// |q|)`. So each coordinate is within `gamma(8) (3 (|s| + t + 1) / |d . n| + 2 |q| + |corner|)` of
    /// the exact one (max norms; the 1 for fixed point's absolute roundings). That slack exceeds the edge
    /// test's own error in distance (about `gamma(5) |a - o| / |d . n|`), so the check never refuses a
    /// ray the edge test was right to take: shared edges stay watertight.
    ///
    /// A point inside the box itself passes without the slack being formed (the same answer, since
    /// the grown box holds the box): nearly every hit, for the cost of the comparisons.
    #[inline(never)]
    fn within_bounds(&self, ray: &Ray<R>, t: R, q: Vec3<R>) -> bool {
        let [a, b, c] = self.vertices;
        let (lo, hi) = (a.min(b).min(c), a.max(b).max(c));
        let p = self.corner + q;
        let inside = |lo: Vec3<R>, hi: Vec3<R>| {
            p.x >= lo.x && p.y >= lo.y && p.z >= lo.z && p.x <= hi.x && p.y <= hi.y && p.z <= hi.z
        };
        if inside(lo, hi) {
            return true;
        }
        let den = ray.d.dot(self.normal).abs();
        let s = (ray.o - self.corner).abs().max_elem();
        let three = R::TWO + R::ONE;
        let e = Vec3::splat(R::rounding_error(
            8,
            three * (s + t + R::ONE) / den
                + R::TWO * q.abs().max_elem()
                + self.corner.abs().max_elem(),
        ));
        inside(lo - e, hi + e)
    }

    /// The hit of a triangle (`TRIANGLE`) or a parallelogram: one function for each, so that neither
    /// carries the other's test (as one function with a flag, out of line, the parallelogram's hits
    /// paid for the triangle's box check: tinyraytracer's board +1% instructions). Out of line, as
    /// LLVM had it: inlined into `candidate_full`, the business card's floor plane paid for the larger
    /// function (+1.5%).
    #[inline(never)]
    fn intersect<const TRIANGLE: bool>(&self, ray: &Ray<R>, t_max: R) -> Option<Hit<R>> {
        let (t, q) = plane_hit(ray, self.corner, self.normal, t_max)?;
        let x = q.dot(self.dual_u);
        let y = q.dot(self.dual_v);
        let inside = if TRIANGLE {
            self.watertight_inside(ray) && self.within_bounds(ray, t, q)
        } else {
            x >= R::ZERO && y >= R::ZERO && x <= R::ONE && y <= R::ONE
        };
        if !inside {
            return None;
        }
        Some(Hit {
            t,
            p: self.corner + q,
            n: self.normal,
            ns: self.normal,
            uv: (x, y),
            p_error: planar_error(self.corner, q),
        })
    }
}

impl<R: Real> SmoothTriangle<R> {
    #[inline]
    fn intersect(&self, ray: &Ray<R>, t_max: R) -> Option<Hit<R>> {
        let mut h = self.tri.intersect::<true>(ray, t_max)?;
        let (x, y) = h.uv;
        let w = R::ONE - x - y;
        let ns = self.normals[0] * w + self.normals[1] * x + self.normals[2] * y;
        // As interpolated: the vertex normals are on the side the caller chose (`smooth_triangle`).
        h.ns = ns.try_normalize().unwrap_or(h.n);
        Some(h)
    }
}

impl<R: Real> Disk<R> {
    #[inline]
    fn intersect(&self, ray: &Ray<R>, t_max: R) -> Option<Hit<R>> {
        let (t, q) = plane_hit(ray, self.center, self.normal, t_max)?;
        if q.length_squared() > self.radius * self.radius {
            return None;
        }
        let inv = self.radius.recip();
        let u = (q.dot(self.tangent_u) * inv + R::ONE) * R::HALF;
        let v = (q.dot(self.tangent_v) * inv + R::ONE) * R::HALF;
        Some(Hit {
            t,
            p: self.center + q,
            n: self.normal,
            ns: self.normal,
            uv: (u, v),
            p_error: planar_error(self.center, q),
        })
    }
}

impl<R: Real> AaBox<R> {
    /// The surface coordinates of hit `h` on this box: on the face the normal points out of, the two
    /// other coordinates in order (`y, z` on an `x` face, `z, x` on `y`, `x, y` on `z`), each scaled to
    /// `[0, 1]` across the box.
    #[inline]
    pub fn uv(&self, h: &Hit<R>) -> (R, R) {
        let axis = if h.n.x != R::ZERO {
            0
        } else if h.n.y != R::ZERO {
            1
        } else {
            2
        };
        let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
        let p = h.p;
        (
            (p[a] - self.min[a]) / (self.max[a] - self.min[a]),
            (p[b] - self.min[b]) / (self.max[b] - self.min[b]),
        )
    }

    /// Slab test. The hit point is snapped onto the face plane, so its error across the face is one rounding
    /// of the face coordinate.
    #[inline]
    fn intersect(&self, ray: &Ray<R>, t_max: R) -> Option<Hit<R>> {
        let mut t_near = -R::INFINITY;
        let mut t_far = R::INFINITY;
        let mut axis_near = 0usize;
        let mut axis_far = 0usize;
        // One axis of the slab test (x, y, z in turn): false where the ray misses the box. Written out per
        // axis rather than as a loop over indices, whose `Vec3` indexing and counter were more than half
        // of the test's instructions on the Cortex-M4F.
        let mut slab = |axis: usize, o: R, d: R, lo: R, hi: R| {
            if d == R::ZERO {
                return !(o < lo || o > hi);
            }
            let inv = d.recip();
            let (mut t0, mut t1) = ((lo - o) * inv, (hi - o) * inv);
            if t0 > t1 {
                core::mem::swap(&mut t0, &mut t1);
            }
            if t0 > t_near {
                t_near = t0;
                axis_near = axis;
            }
            if t1 < t_far {
                t_far = t1;
                axis_far = axis;
            }
            !(t_near > t_far)
        };
        let (o, d, lo, hi) = (ray.o, ray.d, self.min, self.max);
        if !(slab(0, o.x, d.x, lo.x, hi.x)
            && slab(1, o.y, d.y, lo.y, hi.y)
            && slab(2, o.z, d.z, lo.z, hi.z))
        {
            return None;
        }
        let (t, axis) = if t_near > R::ZERO {
            (t_near, axis_near)
        } else if t_far > R::ZERO {
            (t_far, axis_far)
        } else {
            return None;
        };
        if !(t < t_max) {
            return None;
        }
        let mut p = ray.at(t);
        // Which face: the one whose plane the ray crosses at t, on the side the ray comes from.
        let d_axis = ray.d[axis];
        let entering = t == t_near;
        let on_max = (d_axis < R::ZERO) == entering;
        let face = if on_max {
            self.max[axis]
        } else {
            self.min[axis]
        };
        let clamp = |v: R, i: usize| v.clamp_to(self.min[i], self.max[i]);
        p = Vec3::new(clamp(p.x, 0), clamp(p.y, 1), clamp(p.z, 2));
        let sign = if on_max { R::ONE } else { -R::ONE };
        let (n, p) = match axis {
            0 => (Vec3::new(sign, R::ZERO, R::ZERO), Vec3::new(face, p.y, p.z)),
            1 => (Vec3::new(R::ZERO, sign, R::ZERO), Vec3::new(p.x, face, p.z)),
            _ => (Vec3::new(R::ZERO, R::ZERO, sign), Vec3::new(p.x, p.y, face)),
        };
        // The face's `uv` costs two divisions: it is computed on demand ([`AaBox::uv`], through
        // `Shape::uv`), for the hits that are shaded with an image.
        let uv = (R::ZERO, R::ZERO);
        let mut p_error = Vec3::new(
            R::rounding_error(3, p.x.abs()),
            R::rounding_error(3, p.y.abs()),
            R::rounding_error(3, p.z.abs()),
        );
        // Across the face the coordinate is the face's own value, exact but for one ULP of margin.
        let face_err = R::rounding_error(1, face.abs());
        match axis {
            0 => p_error.x = face_err,
            1 => p_error.y = face_err,
            _ => p_error.z = face_err,
        }
        Some(Hit {
            t,
            p,
            n,
            ns: n,
            uv,
            p_error,
        })
    }
}

/// Which bound of a numeric type's working range ([`crate::Limits`]) a shape breaks.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LimitKind {
    /// A coordinate beyond `max_coordinate`.
    Coordinate,
    /// A radius beyond `max_radius`.
    Radius,
    /// A radius, edge or side below `min_feature`.
    Feature,
}

/// A shape outside the working range of the numeric type it is loaded for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LimitError {
    /// The bound broken.
    pub kind: LimitKind,
    /// The bound's value in thousandths of a unit (exact for the documented limits).
    pub limit_milli: u64,
    /// The numeric type (`"fixed"`).
    pub numeric: &'static str,
}

impl core::fmt::Display for LimitError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let (what, cmp) = match self.kind {
            LimitKind::Coordinate => ("coordinates must be within +-", ""),
            LimitKind::Radius => ("radii must be at most ", ""),
            LimitKind::Feature => ("sizes (radii, edges, sides) must be at least ", ""),
        };
        let (whole, frac) = (self.limit_milli / 1000, self.limit_milli % 1000);
        write!(
            f,
            "outside the {} working range: {what}{cmp}{whole}",
            self.numeric
        )?;
        if frac != 0 {
            let mut s = [b'0'; 3];
            s[0] += (frac / 100) as u8;
            s[1] += (frac / 10 % 10) as u8;
            s[2] += (frac % 10) as u8;
            let digits = core::str::from_utf8(&s).unwrap_or("");
            write!(f, ".{}", digits.trim_end_matches('0'))?;
        }
        Ok(())
    }
}

impl core::error::Error for LimitError {}

/// Checks a shape against `R`'s working range ([`Real::LIMITS`]); always `Ok` for floats. Scene loaders
/// call it for every shape so a scene outside the range is refused, not rendered into garbage.
///
/// # Errors
/// The [`LimitError`] broken.
pub fn check_limits<R: Real>(shape: &Shape<R>) -> Result<(), LimitError> {
    let Some(lim) = R::LIMITS else {
        return Ok(());
    };
    let err = |kind, limit: f64| LimitError {
        kind,
        limit_milli: (limit * 1000.0) as u64,
        numeric: R::NAME,
    };
    let coord = |v: Vec3<R>| -> Result<(), LimitError> {
        let m = v.abs().max_elem().to_f64();
        if m > lim.max_coordinate {
            Err(err(LimitKind::Coordinate, lim.max_coordinate))
        } else {
            Ok(())
        }
    };
    let radius = |r: R| -> Result<(), LimitError> {
        let r = r.abs().to_f64();
        if r > lim.max_radius {
            Err(err(LimitKind::Radius, lim.max_radius))
        } else if r < lim.min_feature {
            Err(err(LimitKind::Feature, lim.min_feature))
        } else {
            Ok(())
        }
    };
    let feature = |l: R| -> Result<(), LimitError> {
        if l.to_f64() < lim.min_feature {
            Err(err(LimitKind::Feature, lim.min_feature))
        } else {
            Ok(())
        }
    };
    match shape {
        Shape::Sphere(s) => {
            coord(s.center)?;
            radius(s.radius)
        }
        Shape::Plane(p) => coord(p.point),
        Shape::Triangle(t) | Shape::Parallelogram(t) => {
            coord(t.corner)?;
            coord(t.corner + t.u)?;
            coord(t.corner + t.v)?;
            feature(t.u.length())?;
            feature(t.v.length())
        }
        Shape::SmoothTriangle(s) => {
            let t = &s.tri;
            coord(t.corner)?;
            coord(t.corner + t.u)?;
            coord(t.corner + t.v)?;
            feature(t.u.length())?;
            feature(t.v.length())
        }
        Shape::Disk(d) => {
            coord(d.center)?;
            radius(d.radius)
        }
        Shape::Box(b) => {
            coord(b.min)?;
            coord(b.max)?;
            feature(
                (b.max - b.min)
                    .abs()
                    .x
                    .min((b.max - b.min).y)
                    .min((b.max - b.min).z),
            )
        }
        Shape::Cone(c) => {
            coord(c.base)?;
            coord(c.base + c.axis * c.height)?;
            radius(c.max_radius())?;
            feature(c.height)
        }
    }
}
