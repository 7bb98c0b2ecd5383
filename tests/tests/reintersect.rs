//! pbrt-v4's `Reintersect` test for every shape and every numeric type (`f32`, `f64`, and the Q16.16 `Fixed`
//! within its working range): random shapes at many scales and offsets, random rays that hit them (from
//! outside, from inside closed shapes, at grazing angles), then many random directions spawned from
//! `offset_ray_origin(hit.p, hit.p_error, hit.n, w)`:
//!
//! - the hit point lies within its error bound of the surface, measured along the normal (`|n| . p_error`,
//!   the distance the offset moves it), with distances computed exactly in double-double arithmetic;
//! - the spawned origin lies on the side of the surface that `w` leaves towards (checked exactly, in
//!   double-double arithmetic);
//! - a ray leaving a planar shape, or leaving a closed or conical shape outward, never meets the same shape
//!   again, and these are exactly the rays for which `Shape::leaves_clear` holds (the tracer skips their
//!   test of the shape they leave);
//! - a ray going into a sphere or box meets the far side at the distance the exact geometry gives (not at a
//!   tiny `t` near 0); into an open cone, it meets the far side or leaves through an open end as the exact
//!   geometry says;
//! - a ray refracted out of glass (1.5 -> 1) exactly at the critical angle grazes away and does not meet the
//!   surface again.
//!
//! Failures print the seed, the shape, the ray, the hit and the spawned ray.

use snell_core::optics::{cos2_transmitted, refract};
use snell_core::shape::{AaBox, Sphere};
use snell_core::{offset_ray_origin, FresnelModel, Hit, Interface, Ray, Real, Shape, Vec3};
use snell_tests::{
    frame, random_interior_point, random_shape, random_surface_point, to_f64v, to_r, unit_roundoff,
    ShapeKind, SplitMix64,
};

// ---------------------------------------------------------------------------------------------------
// Double-double arithmetic, for exact-enough side tests of points within a few ULPs of a surface.

#[derive(Clone, Copy, Debug)]
struct Dd(f64, f64);

fn two_sum(a: f64, b: f64) -> Dd {
    let s = a + b;
    let bb = s - a;
    Dd(s, (a - (s - bb)) + (b - bb))
}

impl Dd {
    fn from(a: f64) -> Dd {
        Dd(a, 0.0)
    }
    fn add(self, o: Dd) -> Dd {
        let s = two_sum(self.0, o.0);
        let e = s.1 + self.1 + o.1;
        two_sum(s.0, e)
    }
    fn neg(self) -> Dd {
        Dd(-self.0, -self.1)
    }
    fn sub(self, o: Dd) -> Dd {
        self.add(o.neg())
    }
    fn mul(self, o: Dd) -> Dd {
        let p = self.0 * o.0;
        let e = self.0.mul_add(o.0, -p);
        let e = e + self.0 * o.1 + self.1 * o.0;
        two_sum(p, e)
    }
    fn value(self) -> f64 {
        self.0 + self.1
    }
}

fn dd_dot(a: [Dd; 3], b: [Dd; 3]) -> Dd {
    a[0].mul(b[0]).add(a[1].mul(b[1])).add(a[2].mul(b[2]))
}

fn dd_vec<R: Real>(v: Vec3<R>) -> [Dd; 3] {
    let v = to_f64v(v);
    [Dd::from(v.x), Dd::from(v.y), Dd::from(v.z)]
}

fn dd_sub(a: [Dd; 3], b: [Dd; 3]) -> [Dd; 3] {
    [a[0].sub(b[0]), a[1].sub(b[1]), a[2].sub(b[2])]
}

/// The signed side of point `o` relative to the surface as the shape's own parameters define it, in
/// double-double: positive outside (the side of the stored normal), negative inside; `None` for cones
/// (not needed there: their re-hits are checked against the exact geometry).
fn side<R: Real>(shape: &Shape<R>, o: Vec3<R>) -> Option<f64> {
    let po = dd_vec(o);
    let plane = |anchor: Vec3<R>, n: Vec3<R>| dd_dot(dd_sub(po, dd_vec(anchor)), dd_vec(n)).value();
    match shape {
        Shape::Sphere(s) => {
            let f = dd_sub(po, dd_vec(s.center));
            let r = Dd::from(s.radius.to_f64());
            Some(dd_dot(f, f).sub(r.mul(r)).value())
        }
        Shape::Plane(p) => Some(plane(p.point, p.normal)),
        Shape::Triangle(t) | Shape::Parallelogram(t) => Some(plane(t.corner, t.normal)),
        Shape::SmoothTriangle(s) => Some(plane(s.tri.corner, s.tri.normal)),
        Shape::Disk(d) => Some(plane(d.center, d.normal)),
        Shape::Box(b) => {
            // Outside by the largest excess over a face, inside (negative) by the smallest margin.
            let (o, lo, hi) = (to_f64v(o), to_f64v(b.min), to_f64v(b.max));
            let mut worst = f64::NEG_INFINITY;
            for i in 0..3 {
                worst = worst.max(lo[i] - o[i]).max(o[i] - hi[i]);
            }
            Some(worst)
        }
        Shape::Cone(_) => None,
    }
}

/// The signed distance of `p` from the surface as the shape's own parameters define it (double-double
/// arithmetic for the cancelling parts): positive on the side of the stored normal (outside for solids).
fn distance<R: Real>(shape: &Shape<R>, p: Vec3<R>) -> f64 {
    let pp = dd_vec(p);
    let plane = |anchor: Vec3<R>, n: Vec3<R>| {
        dd_dot(dd_sub(pp, dd_vec(anchor)), dd_vec(n)).value() / to_f64v(n).length()
    };
    match shape {
        Shape::Sphere(s) => {
            let f = dd_sub(pp, dd_vec(s.center));
            let r = Dd::from(s.radius.to_f64());
            let d2 = dd_dot(f, f);
            d2.sub(r.mul(r)).value() / (d2.value().sqrt() + r.value())
        }
        Shape::Plane(pl) => plane(pl.point, pl.normal),
        Shape::Triangle(t) | Shape::Parallelogram(t) => plane(t.corner, t.normal),
        Shape::SmoothTriangle(st) => plane(st.tri.corner, st.tri.normal),
        Shape::Disk(d) => plane(d.center, d.normal),
        Shape::Box(b) => {
            // Distance to the nearest face plane (the hit is snapped onto its face: 0).
            let (p, lo, hi) = (to_f64v(p), to_f64v(b.min), to_f64v(b.max));
            (0..3)
                .map(|i| (p[i] - lo[i]).abs().min((hi[i] - p[i]).abs()))
                .fold(f64::INFINITY, f64::min)
        }
        Shape::Cone(c) => {
            // The core's own definition: height h = q . axis, radial part q - axis h, radius r0 + k h.
            let q = dd_sub(pp, dd_vec(c.base));
            let a = dd_vec(c.axis);
            let h = dd_dot(q, a);
            let radial = [
                q[0].sub(a[0].mul(h)),
                q[1].sub(a[1].mul(h)),
                q[2].sub(a[2].mul(h)),
            ];
            let r = Dd::from(c.r0.to_f64()).add(Dd::from(c.slope.to_f64()).mul(h));
            let rad2 = dd_dot(radial, radial);
            let k = c.slope.to_f64();
            let d = rad2.sub(r.mul(r)).value()
                / (rad2.value().sqrt() + r.value())
                / (1.0 + k * k).sqrt();
            if c.inside_out {
                -d
            } else {
                d
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------------
// Exact (f64) far-side distances for rays going into closed shapes and cones.

fn sphere_far<R: Real>(s: &Sphere<R>, o: Vec3<f64>, w: Vec3<f64>) -> Option<f64> {
    let f = o - to_f64v(s.center);
    let r = s.radius.to_f64();
    let b = -f.dot(w);
    let l = f + w * b;
    let disc = r * r - l.length_squared();
    (disc >= 0.0).then(|| b + disc.sqrt())
}

/// Exit distance from inside a box, and the direction component along the exit axis.
fn box_exit<R: Real>(b: &AaBox<R>, o: Vec3<f64>, w: Vec3<f64>) -> (f64, f64) {
    let (lo, hi) = (to_f64v(b.min), to_f64v(b.max));
    let mut best = (f64::INFINITY, 1.0);
    for i in 0..3 {
        if w[i] == 0.0 {
            continue;
        }
        let bound = if w[i] > 0.0 { hi[i] } else { lo[i] };
        let t = (bound - o[i]) / w[i];
        if t < best.0 {
            best = (t, w[i].abs());
        }
    }
    best
}

/// The crossings of a ray with an open cone (exact in f64 for f32 inputs): every root of the cone's
/// quadratic with the height and the radius there, nearest first.
fn cone_roots<R: Real>(
    c: &snell_core::shape::Cone<R>,
    o: Vec3<f64>,
    w: Vec3<f64>,
) -> Vec<(f64, f64, f64)> {
    let axis = to_f64v(c.axis);
    let op0 = o - to_f64v(c.base);
    let (oa, da) = (op0.dot(axis), w.dot(axis));
    let (op, dp) = (op0 - axis * oa, w - axis * da);
    let k = c.slope.to_f64();
    let r_o = c.r0.to_f64() + k * oa;
    let a = dp.length_squared() - k * k * da * da;
    let b = op.dot(dp) - k * da * r_o;
    let cc = op.length_squared() - r_o * r_o;
    let disc = b * b - a * cc;
    if disc < 0.0 || a == 0.0 {
        return Vec::new();
    }
    let q = -(b + disc.sqrt().copysign(b));
    let mut ts = [q / a, cc / q];
    ts.sort_by(f64::total_cmp);
    ts.iter()
        .map(|&t| {
            let h = oa + da * t;
            (t, h, c.r0.to_f64() + k * h)
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------------

/// An approximate outward normal of the shape at a surface point `p` (for aiming grazing rays only).
fn normal_at<R: Real>(shape: &Shape<R>, p: Vec3<f64>) -> Vec3<f64> {
    match shape {
        Shape::Sphere(s) => (p - to_f64v(s.center)).normalize(),
        Shape::Plane(pl) => to_f64v(pl.normal),
        Shape::Triangle(t) | Shape::Parallelogram(t) => to_f64v(t.normal),
        Shape::SmoothTriangle(s) => to_f64v(s.tri.normal),
        Shape::Disk(d) => to_f64v(d.normal),
        Shape::Box(b) => {
            let (lo, hi) = (to_f64v(b.min), to_f64v(b.max));
            let mut best = (f64::INFINITY, Vec3::new(1.0, 0.0, 0.0));
            for i in 0..3 {
                let mut e = [0.0; 3];
                for (dist, sign) in [((p[i] - lo[i]).abs(), -1.0), ((hi[i] - p[i]).abs(), 1.0)] {
                    if dist < best.0 {
                        e[i] = sign;
                        best = (dist, Vec3::new(e[0], e[1], e[2]));
                    }
                }
            }
            best.1
        }
        Shape::Cone(c) => {
            let axis = to_f64v(c.axis);
            let q = p - to_f64v(c.base);
            let radial = (q - axis * q.dot(axis)).normalize();
            (radial - axis * c.slope.to_f64()).normalize()
        }
    }
}

/// What the random loop measured.
#[derive(Clone, Copy, Debug, Default)]
struct Tally {
    shapes: usize,
    rays: usize,
    hits: usize,
    spawned: usize,
    inward_checked: usize,
    critical: usize,
    /// Largest offset distance `|n| . p_error`, in units of `u * max |p_i|`.
    worst_offset: f64,
    /// Largest `|t - t_exact| / tolerance` of the inward far-side hits.
    worst_far: f64,
    /// Largest distance of a hit point from the surface over its error bound along the normal.
    worst_distance: f64,
}

struct Case<'a, R> {
    seed: u64,
    index: usize,
    shape: &'a Shape<R>,
    ray: Ray<R>,
    hit: Hit<R>,
}

impl<R: Real> Case<'_, R> {
    fn ctx(&self, what: &str, w: Vec3<R>, o: Vec3<R>) -> String {
        format!(
            "{} {what}: seed {} shape #{}: {:?}\n  ray {:?}\n  hit {:?}\n  spawned from {o:?} along {w:?}",
            R::NAME,
            self.seed,
            self.index,
            self.shape,
            self.ray,
            self.hit
        )
    }
}

fn kind_of<R: Real>(shape: &Shape<R>) -> (bool, bool) {
    // (closed solid, open cone)
    match shape {
        Shape::Sphere(_) | Shape::Box(_) => (true, false),
        Shape::Cone(_) => (false, true),
        _ => (false, false),
    }
}

/// Spawns `w` from the hit and checks side, re-hit and far-side distance.
fn spawn<R: Real>(case: &Case<'_, R>, w: Vec3<R>, tally: &mut Tally) {
    let (closed, cone) = kind_of(case.shape);
    let h = &case.hit;
    let o = offset_ray_origin(h.p, h.p_error, h.n, w);
    let ray = Ray::new(o, w);
    let again = case.shape.intersect(&ray, R::INFINITY);
    tally.spawned += 1;
    let wn = w.dot(h.n);
    // offset_ray_origin's side: w . n < 0 goes to the inside (against the stored normal).
    let outward = wn >= R::ZERO; // w . n is finite here
    let ctx = |what: &str| case.ctx(what, w, o);
    // What the tracer skips: the test of the object a ray leaves, where the shape says it cannot
    // meet it again. Those are the cases asserted below to meet nothing, and only those.
    let leaves_clear = case.shape.leaves_clear(!outward);
    assert_eq!(
        leaves_clear,
        (!closed && !cone)
            || match case.shape {
                Shape::Cone(c) if c.inside_out => !outward,
                _ => outward,
            },
        "{}",
        ctx("leaves_clear disagrees with the shape's kind")
    );
    if leaves_clear {
        assert!(
            again.is_none(),
            "{}",
            ctx(&format!(
                "a ray the tracer skips the test of hit it: {again:?}"
            ))
        );
    }
    if let Some(s) = side(case.shape, o) {
        let ok = if matches!(case.shape, Shape::Box(_)) {
            // A face at coordinate 0 has a zero error bound and no offset: the origin stays on it, which
            // the slab test handles (t = 0 is not a hit). Elsewhere the side must be strict.
            if outward {
                s >= 0.0
            } else {
                s <= 0.0
            }
        } else if outward {
            s > 0.0
        } else {
            s < 0.0
        };
        assert!(
            ok,
            "{}",
            ctx(&format!(
                "origin on the wrong side ({s:e}, outward {outward})"
            ))
        );
    }
    // Geometric outward for cones with inverted normals.
    let leaving_solid = match case.shape {
        Shape::Cone(c) if c.inside_out => !outward,
        _ => outward,
    };
    if !closed && !cone {
        assert!(
            again.is_none(),
            "{}",
            ctx(&format!("planar shape hit again: {again:?}"))
        );
        return;
    }
    if leaving_solid {
        assert!(
            again.is_none(),
            "{}",
            ctx(&format!("leaving outward, hit again: {again:?}"))
        );
        return;
    }
    let (of, wf) = (to_f64v(o), to_f64v(w));
    let cos = wn.to_f64().abs().max(1e-300);
    match case.shape {
        Shape::Sphere(s) => {
            let t_exact = sphere_far(s, of, wf).expect("inside a sphere every ray exits");
            let scale = s.radius.to_f64() + (of - to_f64v(s.center)).length();
            let tol = bound::<R>(32, scale) / cos;
            let got = again.unwrap_or_else(|| {
                panic!(
                    "{}",
                    ctx(&format!("inward, no far hit (exact t {t_exact})"))
                )
            });
            let err = (got.t.to_f64() - t_exact).abs();
            assert!(
                err <= tol,
                "{}",
                ctx(&format!(
                    "far side at t {:?}, exact {t_exact}, tol {tol:e}",
                    got.t
                ))
            );
            tally.worst_far = tally.worst_far.max(err / tol);
            tally.inward_checked += 1;
        }
        Shape::Box(b) => {
            let (t_exact, d_axis) = box_exit(b, of, wf);
            // Slab distances (bound - o) / d: a few roundings of t, and of o's coordinates over the exit
            // axis' direction component.
            let tol = bound::<R>(16, t_exact) + bound::<R>(4, of.abs().max_elem()) / d_axis;
            match again {
                Some(got) => {
                    let err = (got.t.to_f64() - t_exact).abs();
                    assert!(
                        err <= tol,
                        "{}",
                        ctx(&format!(
                            "far side at t {:?}, exact {t_exact}, tol {tol:e}",
                            got.t
                        ))
                    );
                    tally.worst_far = tally.worst_far.max(err / tol);
                    tally.inward_checked += 1;
                }
                // Spawned at an edge into the adjacent face's outside: it leaves at once.
                None => assert!(
                    t_exact <= tol,
                    "{}",
                    ctx(&format!("inward, no far hit (exact t {t_exact})"))
                ),
            }
        }
        Shape::Cone(c) => {
            let height = c.height.to_f64();
            let scale = (of - to_f64v(c.base)).length() + c.max_radius().to_f64() + height;
            let tol = bound::<R>(64, scale) / cos;
            // Near the apex the cone is thinner than the offset (at 1e4 from the origin in f32 the offset
            // is 4e-3): the spawned origin can land anywhere across it, and nothing is asserted inside.
            let hh = (to_f64v(h.p) - to_f64v(c.base)).dot(to_f64v(c.axis));
            let local_r = c.r0.to_f64() + c.slope.to_f64() * hh;
            let offset = to_f64v(h.n).abs().dot(to_f64v(h.p_error));
            if local_r < 16.0 * offset {
                return;
            }
            // The crossing expected: the nearest root clearly ahead (t > tol) on the surface (height in
            // range, positive nappe); roots within tol of 0 are the surface just left.
            let roots = cone_roots(c, of, wf);
            let on_surface =
                |&(t, hh, r): &(f64, f64, f64)| t > tol && hh >= 0.0 && hh <= height && r >= 0.0;
            let expected = roots.iter().copied().find(on_surface);
            let clear =
                |&(t, hh, r): &(f64, f64, f64)| t > tol && hh > tol && hh < height - tol && r > tol;
            match (expected, again) {
                (_, Some(got)) => {
                    // A hit must be a crossing the exact geometry has ahead of the origin, never the surface
                    // just left (whose exact root is <= 0 once the origin is on the right side).
                    let gt = got.t.to_f64();
                    let (err, root) = roots
                        .iter()
                        .map(|r| ((gt - r.0).abs(), r.0))
                        .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a });
                    assert!(
                        err <= tol && root > 0.0,
                        "{}",
                        ctx(&format!(
                            "cone hit at t {gt}, exact crossings {roots:?}, tol {tol:e}"
                        ))
                    );
                    tally.worst_far = tally.worst_far.max(err / tol);
                    tally.inward_checked += 1;
                }
                (Some(e), None) => assert!(
                    !clear(&e),
                    "{}",
                    ctx(&format!("cone: no hit, exact crossing {e:?} of {roots:?}"))
                ),
                (None, None) => {}
            }
        }
        _ => unreachable!(),
    }
}

/// Refraction out of glass (1.5 -> 1) at the critical angle at this hit: the transmitted ray grazes the
/// surface and must not meet the shape again.
fn critical<R: Real>(case: &Case<'_, R>, rng: &mut SplitMix64, tally: &mut Tally) {
    let h = &case.hit;
    let (closed, cone) = kind_of(case.shape);
    let arriving_from_front = case.ray.d.dot(h.n) < R::ZERO;
    if closed && arriving_from_front {
        return; // the dense medium must be the inside of a solid
    }
    if cone {
        return; // open surface with curvature both ways: covered by the grazing spawns
    }
    let nf = if arriving_from_front { h.n } else { -h.n };
    let (n1, n2) = (R::from_f64(1.5), R::ONE);
    let nf64 = to_f64v(nf);
    let (tu, tv) = frame(nf64);
    let phi = rng.range(0.0, std::f64::consts::TAU);
    let tangent = tu * phi.cos() + tv * phi.sin();
    let mut c1 = R::from_f64((1.0f64 - 1.0 / 2.25).sqrt());
    while cos2_transmitted(c1, n2 / n1) < R::ZERO {
        c1 = c1.next_up();
    }
    for _ in 0..64 {
        let s1 = (R::ONE - c1 * c1).max(R::ZERO).sqrt();
        let v = (to_r::<R>(tangent) * s1 - nf * c1).normalize();
        let c = -v.dot(nf);
        if let Interface::Refract { t, .. } = refract(v, nf, c, n1, n2, FresnelModel::Exact) {
            let o = offset_ray_origin(h.p, h.p_error, h.n, t);
            let again = case.shape.intersect(&Ray::new(o, t), R::INFINITY);
            let ctx = case.ctx(
                &format!("critical-angle refraction (incident {v:?}, c1 {c:?})"),
                t,
                o,
            );
            assert!(again.is_none(), "{ctx}: hit again {again:?}");
            assert!(
                t.dot(nf) <= R::ZERO,
                "{ctx}: transmitted direction on the incident side, T . N = {:?}",
                t.dot(nf)
            );
            tally.critical += 1;
            return;
        }
        c1 = c1.next_up();
    }
    panic!(
        "{}",
        case.ctx("no refraction found near the critical angle", h.n, h.p)
    );
}

/// `R`'s own error model: the bound on `n` roundings of a value of size `m` (`gamma(n) m` for floats,
/// `n (1 + |m|)` LSB for fixed point), as `f64`.
fn bound<R: Real>(n: u32, m: f64) -> f64 {
    R::rounding_error(n, R::from_f64(m)).to_f64()
}

fn run<R: Real>(kind: ShapeKind, seed: u64, shapes: usize, with_critical: bool) -> Tally {
    let mut rng = SplitMix64::new(seed ^ (kind as u64) << 32);
    let mut tally = Tally::default();
    let u = unit_roundoff::<R>();
    // Floats: centres up to 1e4 from the origin, sizes 1e-2..1e2. Fixed point: its working range.
    let (max_center, min_size, max_size, max_coord) = match R::LIMITS {
        None => (1e4, 1e-2, 1e2, f64::INFINITY),
        Some(l) => (
            l.max_coordinate / 4.0,
            l.min_feature * 4.0,
            l.max_radius.min(1e2) / 2.0,
            l.max_coordinate,
        ),
    };
    for index in 0..shapes {
        let center = if index % 10 == 0 {
            Vec3::ZERO
        } else {
            rng.unit_vector() * rng.log_uniform(1e-1, max_center)
        };
        let size = rng.log_uniform(min_size, max_size);
        let Some(shape) = random_shape::<R>(&mut rng, kind, center, size) else {
            continue;
        };
        if snell_core::shape::check_limits(&shape).is_err() {
            continue;
        }
        tally.shapes += 1;
        for _ in 0..4 {
            let target = random_surface_point(&mut rng, &shape, size);
            let n = normal_at(&shape, target);
            let (closed, _) = kind_of(&shape);
            let from_inside = closed && rng.chance(0.25);
            let (o, d) = if from_inside {
                let o = random_interior_point(&mut rng, &shape).unwrap();
                (o, (target - o).normalize())
            } else if rng.chance(0.3) {
                // Grazing: nearly tangent, arriving on the front (or, for open shapes, either) side.
                let (tu, tv) = frame(n);
                let phi = rng.range(0.0, std::f64::consts::TAU);
                let eps = rng.log_uniform(1e-6, 1e-1);
                let sign = if closed || rng.chance(0.5) { -1.0 } else { 1.0 };
                let d = ((tu * phi.cos() + tv * phi.sin()) + n * (sign * eps)).normalize();
                (target - d * (size * rng.log_uniform(0.5, 100.0)), d)
            } else {
                let mut dir = rng.unit_vector();
                if closed && dir.dot(n) > 0.0 {
                    dir = -dir;
                }
                (target - dir * (size * rng.log_uniform(0.5, 100.0)), dir)
            };
            if o.abs().max_elem() > max_coord {
                continue;
            }
            let ray = Ray::new(to_r::<R>(o), to_r::<R>(d).normalize());
            tally.rays += 1;
            let Some(hit) = shape.intersect(&ray, R::INFINITY) else {
                continue;
            };
            tally.hits += 1;
            let mag = to_f64v(hit.p).abs().max_elem().max(f64::MIN_POSITIVE);
            let offset = to_f64v(hit.n).abs().dot(to_f64v(hit.p_error));
            tally.worst_offset = tally.worst_offset.max(offset / (u * mag));
            let case = Case {
                seed,
                index,
                shape: &shape,
                ray,
                hit,
            };
            // pbrt's premise: the hit point lies within its error bound of the surface, measured along the
            // normal (the distance the offset moves it).
            let dist = distance(&shape, hit.p);
            assert!(
                dist.abs() <= offset,
                "{}",
                case.ctx(
                    &format!(
                        "hit point {dist:e} from the surface, error bound along n only {offset:e}"
                    ),
                    hit.n,
                    hit.p
                )
            );
            tally.worst_distance = tally
                .worst_distance
                .max(dist.abs() / offset.max(f64::MIN_POSITIVE));
            let n64 = to_f64v(hit.n);
            for _ in 0..48 {
                spawn(&case, to_r::<R>(rng.unit_vector()).normalize(), &mut tally);
            }
            let (tu, tv) = frame(n64);
            for eps in [1e-1, 1e-3, 1e-5, 1e-7] {
                for sign in [-1.0, 1.0] {
                    let phi = rng.range(0.0, std::f64::consts::TAU);
                    let w = (tu * phi.cos() + tv * phi.sin()) + n64 * (sign * eps);
                    spawn(&case, to_r::<R>(w.normalize()).normalize(), &mut tally);
                }
            }
            if with_critical {
                critical(&case, &mut rng, &mut tally);
            }
        }
    }
    assert!(
        tally.hits * 2 > tally.rays,
        "{} {kind:?} seed {seed}: only {} of {} rays hit",
        R::NAME,
        tally.hits,
        tally.rays
    );
    tally
}

/// Shapes per seed; `SNELL_SOAK=<n>` multiplies it for a long soak run (`cargo test --release`).
fn shapes_per_seed() -> usize {
    let soak = std::env::var("SNELL_SOAK")
        .ok()
        .and_then(|s| s.parse::<usize>().ok());
    1000 * soak.unwrap_or(1).max(1)
}

fn all_scales(kind: ShapeKind) {
    let shapes = shapes_per_seed();
    for seed in [1u64, 2] {
        let a = run::<f64>(kind, seed, shapes, false);
        let b = run::<f32>(kind, seed, shapes, false);
        for (name, t) in [("f64", a), ("f32", b)] {
            println!(
                "{kind:?} {name} seed {seed}: {} shapes, {} of {} rays hit, {} spawned, {} far sides checked, \
                 {} critical-angle refractions; worst offset {:.1} u|p|, worst hit-point distance {:.3} of the \
                 offset, worst far-side error {:.3} of tolerance",
                t.shapes,
                t.hits,
                t.rays,
                t.spawned,
                t.inward_checked,
                t.critical,
                t.worst_offset,
                t.worst_distance,
                t.worst_far
            );
        }
    }
}

#[test]
fn reintersect_sphere() {
    all_scales(ShapeKind::Sphere);
}
#[test]
fn reintersect_plane() {
    all_scales(ShapeKind::Plane);
}
#[test]
fn reintersect_triangle() {
    all_scales(ShapeKind::Triangle);
}
#[test]
fn reintersect_parallelogram() {
    all_scales(ShapeKind::Parallelogram);
}
#[test]
fn reintersect_disk() {
    all_scales(ShapeKind::Disk);
}
#[test]
fn reintersect_box() {
    all_scales(ShapeKind::Box);
}
/// Found the core's `Cone::hit_at` leaving an axial component of `op + dp * t` in the "radial" direction with
/// a per-coordinate error bound (f64, seed 1, shape #0: hit point 1.2e-13 inside the cone, `|n| . p_error`
/// 8e-15, outward re-hit at t = 2.4e-13); fixed in b9c6086 by clearing the leak and bounding by the radius.
#[test]
fn reintersect_cone() {
    all_scales(ShapeKind::Cone);
}
#[test]
fn reintersect_smooth_triangle() {
    all_scales(ShapeKind::SmoothTriangle);
}

/// Fails on the current core: at the exact critical angle (`c2^2 == 0`) `refract` returns the grazing `T`
/// with `T . N` about +1e-16 (the incident side), so `offset_ray_origin` starts it inside the glass: f64,
/// seed 3, shape #3 (a sphere of radius 0.093 at (5.1, 5.7, 0.5)) is re-hit at t = 2.0e-8. (`optics_laws`'
/// `critical_angle_transmission_leaves_the_incident_side` reproduces it without shapes.)
#[test]
fn critical_angle_refraction_leaves_the_surface() {
    for kind in ShapeKind::ALL {
        for seed in [3u64, 4] {
            let a = run::<f64>(kind, seed, 100, true);
            let b = run::<f32>(kind, seed, 100, true);
            println!(
                "{kind:?} seed {seed}: {} and {} critical-angle refractions",
                a.critical, b.critical
            );
        }
    }
}

fn fixed_point(kinds: &[ShapeKind]) {
    use snell_core::Fixed;
    for &kind in kinds {
        for seed in [1u64, 2] {
            let t = run::<Fixed>(kind, seed, shapes_per_seed() / 2, false);
            println!(
                "{kind:?} fixed seed {seed}: {} shapes, {} of {} rays hit, {} spawned, {} far sides checked; \
                 worst hit-point distance {:.3} of the offset, worst far-side error {:.3} of tolerance",
                t.shapes, t.hits, t.rays, t.spawned, t.inward_checked, t.worst_distance, t.worst_far
            );
        }
    }
}

/// The same for the Q16.16 fixed-point type, within its working range (`Real::LIMITS`: coordinates up to
/// 1000, radii up to 90, features from 0.01) and with its own error model (`n (1 + |m|)` LSB).
#[test]
fn reintersect_fixed_point() {
    fixed_point(&[
        ShapeKind::Sphere,
        ShapeKind::Plane,
        ShapeKind::Triangle,
        ShapeKind::Parallelogram,
        ShapeKind::Disk,
        ShapeKind::Box,
        ShapeKind::SmoothTriangle,
    ]);
}

/// Found the fixed-point cone's hit point farther from the surface than its error bound along the normal
/// (seed 1, shape #0: 4.1e-3 = 268 LSB off, `|n| . p_error` = 3.4e-3 = 221 LSB; ray origin 175 units away),
/// fixed in deabac2 (the bound includes the axis' length error); then a small cone (seed 1, shape #2,
/// radius 0.07 to 0.12) re-hit at t = 0.0044 by a ray leaving it outward nearly along its surface: exactly,
/// b = -8.3 LSB, c = 13 LSB and b^2 - a c < 0 (a miss), but both products were below one LSB in Q16.16, so
/// the discriminant came out 0 and `q / a` a root. Fixed by forming the discriminant with one rounding and
/// taking a root only when its sign is certain under the coefficients' derived error bounds
/// (`Cone::coefficient_errors`).
#[test]
fn reintersect_fixed_point_cone() {
    fixed_point(&[ShapeKind::Cone]);
}
