//! Open cones and cylinders (NFF's `c`): no end caps.

use crate::ray::Ray;
use crate::real::{Real, RoundOff};
use crate::shape::{Hit, ShapeError};
use crate::vec3::Vec3;

/// A truncated cone (a cylinder when both radii are equal) around the axis from `base` to `base + axis *
/// height`, radius `r0` at the base and `r1` at the apex, without end caps. `uv`: `u` the angle around the
/// axis over a full turn, in `[0, 1]` (1/2 at `ref_dir`, growing towards `axis x ref_dir`; the seam
/// `u = 0 / 1` opposite `ref_dir`), `v` along the axis in `[0, 1]` (0 at the base).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cone<R> {
    /// Centre of the base circle.
    pub base: Vec3<R>,
    /// Unit axis direction, base to apex.
    pub axis: Vec3<R>,
    /// Length of the axis.
    pub height: R,
    /// Radius at the base.
    pub r0: R,
    /// Radius at the apex.
    pub r1: R,
    /// `(r1 - r0) / height`.
    pub slope: R,
    /// True for NFF's negative radii: the inside is the visible side, so the normal points inward.
    pub inside_out: bool,
    /// A unit vector perpendicular to the axis (origin of `u`).
    pub ref_dir: Vec3<R>,
    /// How far the stored axis is from unit length, `|1 - axis . axis|` plus one rounding: heights measured
    /// along it are off by this fraction (a few units in the last place in fixed point), and the hit
    /// points' error bounds include it.
    pub axis_err: R,
}

impl<R: Real> Cone<R> {
    /// A cone from `base` (radius `r0`) to `apex` (radius `r1`). Radii may be given negative (both) to
    /// make the inside the visible side, as in NFF.
    ///
    /// # Errors
    /// [`ShapeError`] when base and apex coincide, a radius is not finite, both radii are zero, or the radii
    /// have different signs.
    pub fn new(base: Vec3<R>, r0: R, apex: Vec3<R>, r1: R) -> Result<Self, ShapeError> {
        if !(base.is_finite() && apex.is_finite() && r0.is_finite() && r1.is_finite()) {
            return Err(ShapeError::NotFinite);
        }
        let inside_out = r0 < R::ZERO || r1 < R::ZERO;
        if inside_out && (r0 > R::ZERO || r1 > R::ZERO) {
            return Err(ShapeError::Degenerate);
        }
        let (r0, r1) = (r0.abs(), r1.abs());
        if !(r0 > R::ZERO || r1 > R::ZERO) {
            return Err(ShapeError::Degenerate);
        }
        let d = apex - base;
        let height = d.length();
        if !(height > R::ZERO && height.is_finite()) {
            return Err(ShapeError::Degenerate);
        }
        // Divided, not scaled by the reciprocal: in fixed point that of a long axis has few significant
        // bits, and the axis would come out short by as much (0.4% for a length of 250).
        let axis = Vec3::new(d.x / height, d.y / height, d.z / height);
        // Any unit vector perpendicular to the axis.
        let helper = if axis.x.abs() < R::HALF {
            Vec3::new(R::ONE, R::ZERO, R::ZERO)
        } else {
            Vec3::new(R::ZERO, R::ONE, R::ZERO)
        };
        let ref_dir = axis.cross(helper).normalize();
        let axis_err = (R::ONE - axis.dot(axis)).abs() + R::rounding_error(1, R::ONE);
        Ok(Self {
            axis_err,
            base,
            axis,
            height,
            r0,
            r1,
            slope: (r1 - r0) / height,
            inside_out,
            ref_dir,
        })
    }

    /// The surface coordinates of the surface point `p` (a hit point): `u` the angle around the axis from
    /// `ref_dir` over a full turn (see [`Cone`]), `v` the height over the axis length. A hit's own
    /// [`Hit::uv`] has the same `v` and leaves `u` at 0: the atan2 is paid only where a texture needs it,
    /// through [`crate::Shape::uv`].
    pub fn uv(&self, p: Vec3<R>) -> (R, R) {
        let q = p - self.base;
        let h = q.dot(self.axis);
        let w = q - self.axis * h;
        let pi = R::from_f64(core::f64::consts::PI);
        let side = self.axis.cross(self.ref_dir);
        let angle = w.dot(side).atan2(w.dot(self.ref_dir));
        (R::HALF + angle * (R::TWO * pi).recip(), h / self.height)
    }

    /// The largest radius.
    pub fn max_radius(&self) -> R {
        self.r0.max(self.r1)
    }

    /// Axis-aligned bounds (of the two end circles).
    pub fn bounds(&self) -> (Vec3<R>, Vec3<R>) {
        let e = |ni: R| (R::ONE - ni * ni).max(R::ZERO).sqrt();
        let ext = Vec3::new(e(self.axis.x), e(self.axis.y), e(self.axis.z));
        let apex = self.base + self.axis * self.height;
        let (a0, a1) = (ext * self.r0, ext * self.r1);
        (
            (self.base - a0).min(apex - a1),
            (self.base + a0).max(apex + a1),
        )
    }

    /// Nearest intersection with `0 < t < t_max`, in coordinates relative to the base.
    ///
    /// From far away the origin is first advanced along the ray to where a crossing can begin (see
    /// `Cone::advance`), so that the quadratic's terms stay within fixed point's range. A root is taken
    /// only when its error interval allows, as pbrt takes a quadric's roots: the coefficients carry
    /// rounding errors (bounded by `coefficient_errors`), and for a ray nearly along the surface, or
    /// from an origin within rounding of it, they can be as small as their errors, so that a root computed
    /// at a small positive `t` is the surface just left. The root's error bound (`root_error`) must leave
    /// `t > 0`, the height within `[0, height]` and the radius positive (the nappe); otherwise the other
    /// root is tried. The discriminant is exact in fixed point ([`Real::sqrt_discriminant`]).
    #[inline]
    pub fn intersect(&self, ray: &Ray<R>, t_max: R) -> Option<Hit<R>> {
        let mut o = ray.o - self.base;
        let mut oa = o.dot(self.axis);
        let da = ray.d.dot(self.axis);
        let mut op = o - self.axis * oa;
        let dp = ray.d - self.axis * da;
        let ts = self.advance(oa, op, da, dp)?;
        if ts > R::ZERO {
            // The advanced (rounded) origin is taken as the ray's: the ray solved is the parallel one
            // through it, a rounding away from the original, which moves the hit along the surface (the
            // hit point is re-projected onto it). Rays spawned from the surface are within reach and
            // never advanced, so their bounds below are those of the ray itself.
            o += ray.d * ts;
            oa = o.dot(self.axis);
            op = o - self.axis * oa;
            if self.out_of_reach(oa, op) {
                // Past one of the two regions before entering the other: no crossing.
                return None;
            }
        }
        let t_max = t_max - ts;
        let k = self.slope;
        let r_o = self.r0 + k * oa;
        // a t^2 + 2 b t + c = 0.
        let a = dp.length_squared() - k * k * da * da;
        let b = op.dot(dp) - k * da * r_o;
        let c = op.length_squared() - r_o * r_o;
        // The roots `q / a` and `c / q` with `q = -(b + sign(b) s)`, `s = sqrt(b^2 - a c)`, nearest first,
        // each with whether it is `q / a`; a linear equation (`a == 0`) has the one root `c / q`, `q = -2 b`.
        let (roots, over_a, q, s) = if a == R::ZERO {
            if b == R::ZERO {
                return None;
            }
            let q = -(R::TWO * b);
            let t = c / q;
            ([t, t], [false, false], q, R::ZERO)
        } else {
            // Exact in fixed point: for a ray nearly along the surface `b` and `c` are a few hundred LSB,
            // both products below one LSB in Q16.16, and the root of their difference is not.
            let s = R::sqrt_discriminant(a, b, c)?;
            let q = -(b + s.with_sign_of(b));
            if q == R::ZERO {
                return None;
            }
            let (x, y) = (q / a, c / q);
            if x < y {
                ([x, y], [true, false], q, s)
            } else {
                ([y, x], [false, true], q, s)
            }
        };
        // Error bounds, computed for the first candidate only: rays that miss pay nothing.
        let mut errors: Option<CoefficientErrors> = None;
        for (t, over_a) in roots.into_iter().zip(over_a) {
            if !(t > R::ZERO && t < t_max) {
                continue;
            }
            let h = oa + da * t;
            if !(h >= R::ZERO && h <= self.height) {
                continue;
            }
            // The radius there must be the positive nappe (a double cone's mirror image is not the shape).
            let r = self.r0 + k * h;
            if r < R::ZERO {
                continue;
            }
            let f = f64_of::<R>;
            let e = *errors.get_or_insert_with(|| {
                let v = |x: Vec3<R>| [f(x.x), f(x.y), f(x.z)];
                coefficient_errors::<R>(&Solved {
                    d: v(ray.d),
                    o: v(o),
                    axis: v(self.axis),
                    op: v(op),
                    dp: v(dp),
                    oa: f(oa),
                    da: f(da),
                    r_o: f(r_o),
                    k: f(k),
                })
            });
            let root = Root {
                t: f(t),
                over_a,
                abc: [f(a), f(b), f(c)],
                q: f(q),
                s: f(s),
                da: f(da),
                h: f(h),
                r: f(r),
                k: f(k),
                height: f(self.height),
            };
            if !root_is_clear::<R>(&e, &root) {
                continue;
            }
            let mut hit = self.hit_at(ray, t, h, r, op + dp * t);
            hit.t = ts + t;
            return Some(hit);
        }
        None
    }

    /// True when the origin (relative to the base: `oa` along the axis, `op` across) is farther than
    /// `2 r_max` from the axis or outside `-height <= oa <= 2 height`. Within, `|op|^2 <= 4 r_max^2` and
    /// `|r0 + slope oa| <= 2 r_max`, so the quadratic's terms stay within fixed point's range (radii up to
    /// 90: `4 r_max^2 < 32768`).
    fn out_of_reach(&self, oa: R, op: Vec3<R>) -> bool {
        let reach = R::TWO * self.max_radius();
        oa < -self.height
            || oa > R::TWO * self.height
            || op.x.abs() > reach
            || op.y.abs() > reach
            || op.z.abs() > reach
            || R::norm3([op.x, op.y, op.z]) > reach
    }

    /// How far to advance a ray's origin before solving, or `None` when the ray certainly misses: `0` when
    /// the origin is within reach (`Cone::out_of_reach`), else the later of the ray's entry into the slab
    /// `0 <= h <= height` and its entry into the distance `sqrt(|l|^2 + 2.25 r_max^2)` from the axis (`l`
    /// the perpendicular part at its closest approach, which must be within `r_max`): at least `1.5 r_max`,
    /// clear of the surface, and at most `2 r_max`.
    /// Every crossing lies in both regions, so none is skipped; at the advanced origin both hold unless the
    /// ray left one before entering the other, which the caller checks.
    fn advance(&self, oa: R, op: Vec3<R>, da: R, dp: Vec3<R>) -> Option<R> {
        if !self.out_of_reach(oa, op) {
            return Some(R::ZERO);
        }
        let mut ts = R::ZERO;
        if oa < -self.height {
            if !(da > R::ZERO) {
                return None;
            }
            ts = -oa / da;
        } else if oa > R::TWO * self.height {
            if !(da < R::ZERO) {
                return None;
            }
            ts = (self.height - oa) / da;
        }
        let rmax = self.max_radius();
        let reach = R::TWO * rmax;
        if op.x.abs() > reach
            || op.y.abs() > reach
            || op.z.abs() > reach
            || R::norm3([op.x, op.y, op.z]) > reach
        {
            let dp2 = dp.length_squared();
            if dp2 == R::ZERO {
                return None;
            }
            let tp = -op.dot(dp) / dp2;
            if !(tp > R::ZERO) {
                return None;
            }
            let l = op + dp * tp;
            if l.x.abs() > rmax
                || l.y.abs() > rmax
                || l.z.abs() > rmax
                || R::norm3([l.x, l.y, l.z]) > rmax
            {
                return None;
            }
            ts = ts.max(tp - (R::ONE + R::HALF) * rmax / dp2.sqrt());
        }
        Some(ts)
    }

    fn hit_at(&self, _ray: &Ray<R>, t: R, h: R, r: R, w: Vec3<R>) -> Hit<R> {
        // Re-project onto the surface: the radial part, cleared of what rounding leaked along the axis,
        // scaled to the radius at this height.
        let w = w - self.axis * w.dot(self.axis);
        let len = w.length();
        // Scale by r / len in one division (about 1, so one rounding relative to 1): a reciprocal of a
        // large len would lose relative precision in fixed point before being multiplied back by r.
        let (radial, w) = if len > R::ZERO {
            (w * len.recip(), w * (r / len))
        } else {
            (self.ref_dir, self.ref_dir * r)
        };
        let q = self.axis * h + w;
        let p = self.base + q;
        // Gradient of |w|^2 - (r0 + k h)^2: w - k r axis (scaled).
        let mut n = (radial - self.axis * self.slope).normalize();
        if self.inside_out {
            n = -n;
        }
        // The re-projection's error is relative to the radius in every direction across the axis (the
        // radial unit vector is rounded), not only to each coordinate; the final sum adds one rounding of
        // the coordinate.
        // A non-unit axis moves heights, and so radii, by axis_err (|h| + r) in the worst case, twice over
        // (once through the height, once through the axial part cleared from w).
        let tilt = self.axis_err * (h.abs() + r) * R::TWO;
        let p_error = Vec3::new(
            R::rounding_error(10, self.base.x.abs() + q.x.abs() + r) + tilt,
            R::rounding_error(10, self.base.y.abs() + q.y.abs() + r) + tilt,
            R::rounding_error(10, self.base.z.abs() + q.z.abs() + r) + tilt,
        );
        // The angle around the axis costs an atan2: `u` is computed on demand by `Cone::uv`.
        let (u, v) = (R::ZERO, h / self.height);
        Hit {
            t,
            p,
            n,
            ns: n,
            uv: (u, v),
            p_error,
        }
    }
}

/// `x.to_f64()` out of line: the bounds convert some twenty values per candidate root, and fixed
/// point's conversion is long when inlined (flash is what the Cortex-M0 firmware runs short of).
#[inline(never)]
fn f64_of<R: Real>(x: R) -> f64 {
    x.to_f64()
}

/// What `Cone::intersect` computed before solving, in `f64`, for its error bounds.
struct Solved {
    d: [f64; 3],
    o: [f64; 3],
    axis: [f64; 3],
    op: [f64; 3],
    dp: [f64; 3],
    oa: f64,
    da: f64,
    r_o: f64,
    k: f64,
}

/// Bounds on the absolute errors of the coefficients `a`, `b`, `c` that [`Cone::intersect`] computes,
/// and of `oa` and `da`, against the same formulas evaluated exactly on the stored ray and cone.
/// Evaluated in `f64`, which holds fixed point's and `f32`'s values exactly and whose own rounding is
/// covered by a relative `64 eps` (fewer than 64 operations per bound). `G(n, m)` is
/// [`RoundOff::bound`] (`Real::ROUND_OFF`): `n` roundings of values of size `m`; a sum or difference
/// counts `A`, a dot product `D`, a product one. Step by step, with
/// `l(v) = |v|_1`, `m(v) = |v|_max`, `e_v` the bound for each component of `v`:
///
/// - `o = ray.o - base` (or the advanced origin): `e_o = G(A, m(o))`;
/// - `oa = o . axis`: `l(axis) e_o + G(D, l(axis) m(o))`; `da = d . axis`: `G(D, sum |d_i axis_i|)`;
/// - `op = o - axis oa`: `e_o + m(axis) e_oa + G(1, m(axis) |oa|) + G(A, m(op))`; `dp = d - axis da`:
///   `m(axis) e_da + G(1, m(axis) |da|) + G(A, m(dp))`;
/// - `r_o = r0 + k oa`: `|k| e_oa + G(1, |k oa|) + G(A, |r_o|)`;
/// - a product `x y` of computed values with errors `e_x`, `e_y` is off by `|x| e_y + |y| e_x + e_x
///   e_y` plus its rounding, a square or a dot product with itself by `e_x (2 |x| + e_x)` per
///   component;
/// - `c = op . op - r_o r_o`: `e_op (2 l(op) + 3 e_op) + e_ro (2 |r_o| + e_ro) + G(D, |op|^2) + G(1,
///   r_o^2) + G(A, |op|^2 + r_o^2)`;
/// - `b = op . dp - (k da) r_o`: `l(dp) e_op + l(op) e_dp + 3 e_op e_dp`, then `|k da| e_ro + |r_o|
///   e_kd + e_kd e_ro` with `e_kd = |k| e_da + G(1, |k da|)`, and the roundings `G(D, sum |op_i dp_i|)
///   + G(1, |k da r_o|) + G(A, |op . dp| + |k da r_o|)`;
/// - `a = dp . dp - ((k k) da) da`: `e_dp (2 l(dp) + 3 e_dp) + G(D, |dp|^2)`, the chain's errors one
///   product at a time, and `G(A, |dp|^2 + k^2 da^2)`.
// Out of line: the hot path of a miss never gets here. Generic only for the rounding model, which then
// folds into constants.
#[inline(never)]
fn coefficient_errors<R: Real>(x: &Solved) -> CoefficientErrors {
    let model = R::ROUND_OFF;
    let g = |n, m| model.bound(n, m);
    let (add, dot) = (model.add, model.dot);
    let l = |x: [f64; 3]| x[0].abs() + x[1].abs() + x[2].abs();
    let m = |x: [f64; 3]| x[0].abs().max(x[1].abs()).max(x[2].abs());
    let dot_abs = |x: [f64; 3], y: [f64; 3]| {
        x[0].abs() * y[0].abs() + x[1].abs() * y[1].abs() + x[2].abs() * y[2].abs()
    };
    let (d, o, op, dp, axis) = (x.d, x.o, x.op, x.dp, x.axis);
    let (oa, da, r_o, k) = (x.oa.abs(), x.da.abs(), x.r_o.abs(), x.k.abs());
    let (la, ma) = (l(axis), m(axis));
    let e_o = g(add, m(o));
    let e_oa = la * e_o + g(dot, la * m(o));
    let e_da = g(dot, dot_abs(d, axis));
    let e_op = e_o + ma * e_oa + g(1, ma * oa) + g(add, m(op));
    let e_dp = ma * e_da + g(1, ma * da) + g(add, m(dp));
    let e_ro = k * e_oa + g(1, k * oa) + g(add, r_o);
    let (lop, ldp) = (l(op), l(dp));
    let (opsq, dpsq) = (dot_abs(op, op), dot_abs(dp, dp));
    let ec = e_op * (2.0 * lop + 3.0 * e_op)
        + e_ro * (2.0 * r_o + e_ro)
        + g(dot, opsq)
        + g(1, r_o * r_o)
        + g(add, opsq + r_o * r_o);
    let kd = k * da;
    let e_kd = k * e_da + g(1, kd);
    let opdp = dot_abs(op, dp);
    let eb = ldp * e_op
        + lop * e_dp
        + 3.0 * e_op * e_dp
        + kd * e_ro
        + r_o * e_kd
        + e_kd * e_ro
        + g(dot, opdp)
        + g(1, kd * r_o)
        + g(add, opdp + kd * r_o);
    // ((k k) da) da, one product at a time.
    let kk = k * k;
    let e_kk = g(1, kk);
    let e_kkd = kk * e_da + da * e_kk + e_kk * e_da + g(1, kk * da);
    let e_kkdd = kk * da * e_da + da * e_kkd + e_kkd * e_da + g(1, kk * da * da);
    let ea = e_dp * (2.0 * ldp + 3.0 * e_dp) + g(dot, dpsq) + e_kkdd + g(add, dpsq + kk * da * da);
    let margin = 1.0 + BOUND_ARITHMETIC;
    CoefficientErrors {
        a: ea * margin,
        b: eb * margin,
        c: ec * margin,
        oa: e_oa * margin,
        da: e_da * margin,
    }
}

/// The relative rounding of the `f64` evaluation of an error bound: fewer than 64 operations, each off
/// by at most half an `f64` ULP.
const BOUND_ARITHMETIC: f64 = 64.0 * f64::EPSILON;

/// Bounds on the absolute errors of a cone's quadratic coefficients and of `oa`, `da` (from
/// `coefficient_errors`), in `f64`.
#[derive(Clone, Copy, Debug)]
struct CoefficientErrors {
    a: f64,
    b: f64,
    c: f64,
    oa: f64,
    da: f64,
}

/// A bound on the error of the root `t` of `a t^2 + 2 b t + c = 0` computed as `q / a` (`over_a`) or
/// `c / q`, with `q = -(b + sign(b) s)` and `s = sqrt(b^2 - a c)` (`s = 0` with `q = -2 b` when `a = 0`),
/// should the exact root exist, or `None` when `q` or the divisor might be zero. Interval arithmetic as
/// pbrt's `Interval` (`G`, `A` as in `coefficient_errors`), in `f64`:
///
/// - `|disc* - disc| <= E = 2 |b| e_b + e_b^2 + |a| e_c + |c| e_a + e_a e_c`, plus the rounding of
///   `b^2 - a c`, `G(3, b^2 + |a c|)` for floats (fixed point forms it exactly: `G(3 A, ..)` is 0); the
///   computed `s` is within `G(2, s)` of the computed discriminant's root (fixed point's integer root
///   rounds down by less than an LSB), so `s*` lies in `[sqrt(max((s - G(2, s))^2 - E, 0)), sqrt((s +
///   G(2, s))^2 + E)]`, which bounds `e_s`. Where `s^2 < E` the crossing may not exist at all (a ray
///   within rounding of tangent); the root is then kept only if its interval is clear of the surface
///   just left, the ends and the apex, like any other, so that a ray leaving the surface is never taken
///   back to it;
/// - `e_q = e_b + e_s + G(A, |q|)`, and `|q| > e_q`;
/// - `|c* / q* - c / q| <= (|t| e_q + e_c) / (|q| - e_q)`, `|q* / a* - q / a| <= (|t| e_a + e_q) /
///   (|a| - e_a)` with `|a| > e_a`, each plus the division's `G(1, |t|)`.
fn root_error(
    model: RoundOff,
    t: f64,
    over_a: bool,
    [a, b, c]: [f64; 3],
    q: f64,
    s: f64,
    e: &CoefficientErrors,
) -> Option<f64> {
    let g = |n, m| model.bound(n, m);
    let (a, b, c, q, t) = (a.abs(), b.abs(), c.abs(), q.abs(), t.abs());
    let e_q = if a == 0.0 {
        // a == 0: q = -2 b, exact but for b's error.
        2.0 * e.b
    } else {
        let big_e = 2.0 * b * e.b
            + e.b * e.b
            + a * e.c
            + c * e.a
            + e.a * e.c
            // Two products and a difference in floats; exact in fixed point (`add` 0).
            + g(3 * model.add, b * b + a * c);
        // The computed root is within G(2, s) of the computed discriminant's; the exact one lies in
        // [sqrt(max((s - G(2, s))^2 - E, 0)), sqrt((s + G(2, s))^2 + E)] if it exists.
        let (s_lo, s_hi) = ((s - g(2, s)).max(0.0), s + g(2, s));
        let lo = crate::math::sqrt((s_lo * s_lo - big_e).max(0.0));
        let hi = crate::math::sqrt(s_hi * s_hi + big_e);
        let e_s = (s - lo).max(hi - s);
        e.b + e_s + g(model.add, q)
    };
    if !(q > e_q) {
        return None;
    }
    let et = if over_a {
        if !(a > e.a) {
            return None;
        }
        (t * e.a + e_q) / (a - e.a)
    } else {
        (t * e_q + e.c) / (q - e_q)
    };
    Some((et + g(1, t)) * (1.0 + BOUND_ARITHMETIC))
}

/// A root found in range, with what `Cone::intersect` computed from it, in `f64`.
struct Root {
    t: f64,
    over_a: bool,
    abc: [f64; 3],
    q: f64,
    s: f64,
    da: f64,
    h: f64,
    r: f64,
    k: f64,
    height: f64,
}

/// True when `root` is a crossing for certain: its error interval (`root_error`) is clear of `t = 0`,
/// and the height `h = oa + da t` and the radius `r = r0 + k h` there, with their errors, are inside
/// `(0, height)` and positive.
#[inline(never)]
fn root_is_clear<R: Real>(e: &CoefficientErrors, x: &Root) -> bool {
    let model = R::ROUND_OFF;
    let g = |n, m| model.bound(n, m);
    let Some(et) = root_error(model, x.t, x.over_a, x.abc, x.q, x.s, e) else {
        return false;
    };
    let (da, k) = (x.da.abs(), x.k.abs());
    let eh = (e.oa + da * et + (x.t + et) * e.da + g(1, da * x.t) + g(model.add, x.h.abs()))
        * (1.0 + BOUND_ARITHMETIC);
    let er = (k * eh + g(1, k * x.h.abs()) + g(model.add, x.r)) * (1.0 + BOUND_ARITHMETIC);
    x.t > et && x.h > eh && x.h < x.height - eh && x.r > er
}

// Written in `f64` and fixed point beside `f32`: left out of builds without either.
#[cfg(all(test, feature = "f64", feature = "fixed"))]
mod tests {
    use super::*;
    use crate::ray::offset_ray_origin;
    use crate::test_rng::Rng;

    /// The stored axis is unit and ends at the apex, to within a few roundings, for cones short and long
    /// (in fixed point, scaling by the reciprocal of a long axis's length once left it 0.4% short at a
    /// length of 250: the cone's far end, and its bounds, a unit away from where the scene put them).
    fn axis_reaches_the_apex<R: Real>() {
        let round = R::ROUND_OFF;
        for case in 0..500u64 {
            let seed = 0xc0e5_0000 + case;
            let mut rng = Rng(seed);
            let size = libm::pow(10.0, rng.range(-1.0, 3.0));
            let (base, apex) = (
                rng.point::<R>([0.0; 3], size),
                rng.point::<R>([0.0; 3], size),
            );
            let Ok(c) = Cone::new(base, R::ONE, apex, R::HALF) else {
                continue;
            };
            let h = c.height.to_f64();
            // Relative to 1, and for a short axis, to its length's own rounding, relative to the length.
            let unit = (c.axis.dot(c.axis).to_f64() - 1.0).abs();
            assert!(
                unit <= 8.0 * (round.relative + round.absolute * (1.0 + 1.0 / h)),
                "{}: seed {seed:#x}: |axis|^2 = 1 {unit:+e} at height {h}",
                R::NAME
            );
            let end = (c.base + c.axis * c.height - apex).to_f64();
            let miss = end[0].abs().max(end[1].abs()).max(end[2].abs());
            let tol = 8.0 * ((round.relative + round.absolute) * (h + size) + round.absolute);
            assert!(
                miss <= tol,
                "{}: seed {seed:#x}: the axis ends {miss} from the apex at height {h} (at most {tol})",
                R::NAME
            );
        }
    }

    #[test]
    fn axis_reaches_the_apex_in_f32_and_fixed_point() {
        axis_reaches_the_apex::<f32>();
        axis_reaches_the_apex::<crate::Fixed>();
    }

    #[test]
    fn cylinder_hit_and_normal() {
        let c = Cone::new(
            Vec3::new(0.0f64, 0.0, 0.0),
            1.0,
            Vec3::new(0.0, 0.0, 2.0),
            1.0,
        )
        .unwrap();
        let r = Ray::new(Vec3::new(5.0, 0.0, 1.0), Vec3::new(-1.0, 0.0, 0.0));
        let h = c.intersect(&r, f64::INFINITY).unwrap();
        assert!((h.t - 4.0).abs() < 1e-12);
        assert!((h.n.x - 1.0).abs() < 1e-12);
        // Outside the height range: miss.
        let r = Ray::new(Vec3::new(5.0, 0.0, 3.0), Vec3::new(-1.0, 0.0, 0.0));
        assert!(c.intersect(&r, f64::INFINITY).is_none());
        // Open ends: a ray down the axis misses.
        let r = Ray::new(Vec3::new(0.0, 0.0, 5.0), Vec3::new(0.0, 0.0, -1.0));
        assert!(c.intersect(&r, f64::INFINITY).is_none());
    }

    #[test]
    fn cone_slope_normal() {
        // Radius 1 at z = 0 to 0 at z = 1: the side normal is (1, 0, 1) / sqrt 2 at y = 0.
        let c = Cone::new(
            Vec3::new(0.0f64, 0.0, 0.0),
            1.0,
            Vec3::new(0.0, 0.0, 1.0),
            0.0,
        )
        .unwrap();
        let r = Ray::new(Vec3::new(5.0, 0.0, 0.5), Vec3::new(-1.0, 0.0, 0.0));
        let h = c.intersect(&r, f64::INFINITY).unwrap();
        assert!((h.t - 4.5).abs() < 1e-12);
        let s = 0.5f64.sqrt();
        assert!((h.n.x - s).abs() < 1e-12 && (h.n.z - s).abs() < 1e-12);
        assert!(Cone::new(Vec3::new(0.0f64, 0.0, 0.0), 1.0, Vec3::ZERO, 1.0).is_err());
        assert!(Cone::new(Vec3::ZERO, -1.0f64, Vec3::new(0.0, 0.0, 1.0), 1.0).is_err());
    }

    #[test]
    fn no_reintersection() {
        let mut state = 7u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
        };
        for _ in 0..200 {
            let base = Vec3::new(next() * 100.0, next() * 100.0, next() * 100.0);
            let apex = base + Vec3::new(next(), next(), next()) * 5.0;
            let c = Cone::new(base, 0.5 + next().abs(), apex, next().abs()).unwrap();
            let mid = (base + apex) * 0.5;
            for _ in 0..20 {
                let o = mid + Vec3::new(next(), next(), next()) * 20.0;
                let d = (mid + Vec3::new(next(), next(), next()) - o).normalize();
                let ray = Ray::new(o, d);
                let Some(h) = c.intersect(&ray, f64::INFINITY) else {
                    continue;
                };
                for _ in 0..20 {
                    let Some(w) = Vec3::new(next(), next(), next()).try_normalize() else {
                        continue;
                    };
                    let w = if w.dot(h.n) < 0.0 { -w } else { w };
                    let o2 = offset_ray_origin(h.p, h.p_error, h.n, w);
                    let r2 = Ray::new(o2, w);
                    // The solid of a truncated cone is convex: a ray leaving its side outward never
                    // meets the side again.
                    let again = c.intersect(&r2, f64::INFINITY);
                    assert!(
                        again.is_none(),
                        "re-hit {again:?} leaving {h:?} along {w:?}"
                    );
                }
            }
        }
    }
}
