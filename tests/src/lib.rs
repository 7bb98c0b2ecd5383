//! Shared helpers for the workspace test suites: a seeded PRNG, conversions between numeric types, the
//! Mitsuba Fresnel oracle, a [`PathObserver`] that records what a trace did, and builders for materials
//! and random shapes, and the SPD scenes fixed point refuses.
//!
//! Everything here is deterministic: every random loop in the suites starts from a seed it prints on
//! failure, so a failing case can be replayed exactly.

#![deny(missing_docs)]

use snell_core::{
    shape::SmoothTriangle, Component, Dielectric, InterfaceEvent, Lobe, Material, PathObserver,
    RayKind, Real, Rgb, Shape, Vec3,
};

/// SplitMix64 (Steele, Lea and Flood 2014, as in `java.util.SplittableRandom`): a tiny, fast,
/// well-mixed 64-bit generator. Not cryptographic; it only has to be deterministic and uniform enough
/// for test inputs.
#[derive(Clone, Debug)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// A generator started from `seed`; the same seed always gives the same sequence.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`, with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// Log-uniform in `[lo, hi)` (both positive): every decade equally likely.
    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.uniform()).exp()
    }

    /// Uniform integer in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        // Multiply-shift (Lemire); the tiny bias is irrelevant for test inputs.
        (((self.next_u64() >> 32) * n as u64) >> 32) as usize
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.uniform() < p
    }

    /// A uniformly distributed unit vector (Marsaglia's method via the cylinder projection).
    pub fn unit_vector(&mut self) -> Vec3<f64> {
        let z = self.range(-1.0, 1.0);
        let phi = self.range(0.0, 2.0 * std::f64::consts::PI);
        let s = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(s * phi.cos(), s * phi.sin(), z)
    }

    /// A point uniformly distributed in the unit ball.
    pub fn in_unit_ball(&mut self) -> Vec3<f64> {
        self.unit_vector() * self.uniform().cbrt()
    }
}

/// SPD scenes in `data/nff/` that fixed point refuses at load, outside its working range
/// (`snell_core::check_limits`): shells1's spheres shrink to a radius of 0.0035, below the 0.01 smallest
/// feature. `tests/examples.rs` checks the refusal; the other suites skip them in `Fixed`.
pub const FIXED_OUT_OF_RANGE: &[&str] = &["shells1"];

/// Converts an `f64` vector to the numeric type under test (rounding to nearest).
pub fn to_r<R: Real>(v: Vec3<f64>) -> Vec3<R> {
    Vec3::from_f64(v.to_f64())
}

/// Converts a vector of the numeric type under test to `f64` (exactly).
pub fn to_f64v<R: Real>(v: Vec3<R>) -> Vec3<f64> {
    Vec3::from_f64(v.to_f64())
}

/// The unit roundoff `u` of `R` (half an ULP of 1): `2^-24` for `f32`, `2^-53` for `f64`.
pub fn unit_roundoff<R: Real>() -> f64 {
    (R::ONE.next_up() - R::ONE).to_f64() * 0.5
}

/// Two unit vectors completing the unit vector `n` to an orthonormal frame (in `f64`).
pub fn frame(n: Vec3<f64>) -> (Vec3<f64>, Vec3<f64>) {
    let a = if n.x.abs() < 0.9 {
        Vec3::new(1.0, 0.0, 0.0)
    } else {
        Vec3::new(0.0, 1.0, 0.0)
    };
    let u = n.cross(a).normalize();
    let v = n.cross(u);
    (u, v)
}

/// One row of `data/fresnel_mitsuba.csv` (see `data/README.md` for the conventions).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OracleRow {
    /// Line number in the file (1-based, header is line 1), for failure messages.
    pub line: usize,
    /// Cosine of incidence; positive from outside, negative from inside.
    pub cos_theta_i: f64,
    /// Interior index over exterior index, as printed (6 decimals).
    pub eta: f64,
    /// Mitsuba's unpolarised reflectance; 1 under total internal reflection.
    pub f: f64,
    /// Mitsuba's transmitted cosine, sign opposite to `cos_theta_i`; 0 under total internal reflection.
    pub cos_theta_t: f64,
}

/// The Mitsuba 3.9.1 Fresnel oracle, parsed from `data/fresnel_mitsuba.csv`.
///
/// # Panics
/// If the file is missing or a line is malformed (naming the line).
pub fn fresnel_oracle() -> Vec<OracleRow> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/fresnel_mitsuba.csv");
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("reading {path}: {e}"));
    let mut lines = text.lines().enumerate();
    let header = lines.next().map(|(_, l)| l.trim());
    assert_eq!(
        header,
        Some("cos_theta_i,eta,F,cos_theta_t"),
        "{path}: header"
    );
    lines
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            let v: Vec<f64> = l
                .split(',')
                .map(|s| {
                    s.trim()
                        .parse::<f64>()
                        .unwrap_or_else(|e| panic!("{path}:{}: {s:?}: {e}", i + 1))
                })
                .collect();
            assert_eq!(v.len(), 4, "{path}:{}: expected 4 fields", i + 1);
            OracleRow {
                line: i + 1,
                cos_theta_i: v[0],
                eta: v[1],
                f: v[2],
                cos_theta_t: v[3],
            }
        })
        .collect()
}

/// What a [`Recorder`] saw, in the order the tracer reported it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PathEvent<R> {
    /// A ray of `kind` met a dielectric surface.
    Interface {
        /// Kind of the ray that met the surface.
        kind: RayKind,
        /// What happened there.
        event: InterfaceEvent<R>,
    },
    /// A segment through a medium was attenuated.
    Segment {
        /// Length of the segment.
        length: R,
        /// Medium (material index), `None` for the outside medium.
        medium: Option<u16>,
        /// Transmittance applied.
        transmittance: Rgb<R>,
    },
}

/// An interface event together with the medium segment that led up to it (if one was reported).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Crossing<R> {
    /// Kind of the ray that met the surface.
    pub kind: RayKind,
    /// The interface event.
    pub event: InterfaceEvent<R>,
    /// `(length, medium, transmittance)` of the segment travelled to reach the surface, when the ray was
    /// inside a medium.
    pub segment: Option<(R, Option<u16>, Rgb<R>)>,
}

/// A [`PathObserver`] that records every event.
#[derive(Clone, Debug, Default)]
pub struct Recorder<R> {
    /// Everything reported, in order.
    pub events: Vec<PathEvent<R>>,
}

impl<R: Real> PathObserver<R> for Recorder<R> {
    fn interface(&mut self, kind: RayKind, event: &InterfaceEvent<R>) {
        self.events.push(PathEvent::Interface {
            kind,
            event: *event,
        });
    }
    fn segment(&mut self, length: R, medium: Option<u16>, transmittance: Rgb<R>) {
        self.events.push(PathEvent::Segment {
            length,
            medium,
            transmittance,
        });
    }
}

impl<R: Real> Recorder<R> {
    /// The interface events, each paired with the segment reported just before it. The tracer reports a
    /// ray's segment and then the surface that ends it, in the same step, so the pairing is exact.
    pub fn crossings(&self) -> Vec<Crossing<R>> {
        let mut out = Vec::new();
        let mut pending = None;
        for e in &self.events {
            match *e {
                PathEvent::Segment {
                    length,
                    medium,
                    transmittance,
                } => pending = Some((length, medium, transmittance)),
                PathEvent::Interface { kind, event } => {
                    out.push(Crossing {
                        kind,
                        event,
                        segment: pending.take(),
                    });
                }
            }
        }
        out
    }

    /// The crossings of the pure refraction path up to `max_depth`: the primary ray's surfaces, then at
    /// each depth `d >= 1` the surfaces met by the refraction ray of depth `d` (false interfaces it passes,
    /// then the real interface that ends it).
    ///
    /// Along a straight axis through concentric media or slabs, for the first few depths every other
    /// refraction ray descends from a reflection and leaves the scene without meeting a surface, so this
    /// is exactly the chain primary -> refract -> refract -> ...; the caller chooses `max_depth` from the
    /// geometry (deeper, refraction rays that descend from internal reflections appear too).
    pub fn refraction_chain(&self, max_depth: u8) -> Vec<Crossing<R>> {
        let all = self.crossings();
        let mut chain = Vec::new();
        for depth in 0..=max_depth {
            let want = if depth == 0 {
                RayKind::Primary
            } else {
                RayKind::Refraction
            };
            for c in all
                .iter()
                .filter(|c| c.kind == want && c.event.depth == depth)
            {
                chain.push(*c);
                // False interfaces are passed within one ray; the first real one ends it.
                if !c.event.false_interface {
                    break;
                }
            }
        }
        chain
    }
}

/// A clear-or-absorbing dielectric material of weight 1.
///
/// # Panics
/// If the parameters are out of range (`ior < 1`, negative absorption).
pub fn dielectric<R: Real>(ior: f64, absorption: [f64; 3], priority: u8) -> Material<R> {
    Material::new(&[Component {
        weight: R::ONE,
        lobe: Lobe::Dielectric(Dielectric {
            ior: R::from_f64(ior),
            absorption: Rgb::from_f64(absorption),
            priority,
        }),
    }])
    .expect("valid dielectric")
}

/// A Lambert material lit only by the ambient term: its radiance is `ambient * color * ka` whatever the
/// lights, which makes it a constant "emitter" for energy checks.
///
/// # Panics
/// If `color` or `ka` is negative.
pub fn ambient_emitter<R: Real>(color: [f64; 3], ka: f64) -> Material<R> {
    Material::new(&[Component {
        weight: R::ZERO,
        lobe: Lobe::Lambert {
            color: Rgb::from_f64(color),
            ka: R::from_f64(ka),
        },
    }])
    .expect("valid Lambert")
}

/// The shapes the core knows, for loops over all of them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeKind {
    /// [`Shape::sphere`].
    Sphere,
    /// [`Shape::plane`].
    Plane,
    /// [`Shape::triangle`].
    Triangle,
    /// [`Shape::parallelogram`].
    Parallelogram,
    /// [`Shape::disk`].
    Disk,
    /// [`Shape::aabox`].
    Box,
    /// [`Shape::cone`] (open cones and cylinders; random radii, sometimes NFF's inside-out form).
    Cone,
    /// [`Shape::smooth_triangle`] (random vertex normals).
    SmoothTriangle,
}

impl ShapeKind {
    /// Every kind.
    pub const ALL: [ShapeKind; 8] = [
        ShapeKind::Sphere,
        ShapeKind::Plane,
        ShapeKind::Triangle,
        ShapeKind::Parallelogram,
        ShapeKind::Disk,
        ShapeKind::Box,
        ShapeKind::Cone,
        ShapeKind::SmoothTriangle,
    ];

    /// True for the shapes that enclose a volume (a ray can start inside them).
    pub fn is_closed(self) -> bool {
        matches!(self, ShapeKind::Sphere | ShapeKind::Box)
    }
}

/// A random shape of `kind` "near" `center` with size about `size`, and a random point on its surface
/// (in `f64`, computed from the shape's own `R` parameters so it is as exact as `f64` allows).
///
/// Returns `None` when rounding to `R` made the shape degenerate (which the constructors reject).
pub fn random_shape<R: Real>(
    rng: &mut SplitMix64,
    kind: ShapeKind,
    center: Vec3<f64>,
    size: f64,
) -> Option<Shape<R>> {
    let c = to_r::<R>(center);
    match kind {
        ShapeKind::Sphere => Shape::sphere(c, R::from_f64(size)).ok(),
        ShapeKind::Plane => Shape::plane(c, to_r(rng.unit_vector())).ok(),
        ShapeKind::Triangle => {
            let b = center + rng.unit_vector() * (size * rng.range(0.3, 1.0));
            let d = center + rng.unit_vector() * (size * rng.range(0.3, 1.0));
            Shape::triangle(c, to_r(b), to_r(d)).ok()
        }
        ShapeKind::Parallelogram => {
            let u = rng.unit_vector() * (size * rng.range(0.3, 1.0));
            let v = rng.unit_vector() * (size * rng.range(0.3, 1.0));
            Shape::parallelogram(c, to_r(u), to_r(v)).ok()
        }
        ShapeKind::Disk => Shape::disk(c, to_r(rng.unit_vector()), R::from_f64(size)).ok(),
        ShapeKind::Box => {
            let half = Vec3::new(
                size * rng.range(0.2, 1.0),
                size * rng.range(0.2, 1.0),
                size * rng.range(0.2, 1.0),
            );
            Shape::aabox(to_r(center - half), to_r(center + half)).ok()
        }
        ShapeKind::Cone => {
            let apex = center + rng.unit_vector() * (size * rng.range(0.5, 2.0));
            let mut r0 = size * rng.range(0.1, 1.0);
            let mut r1 = if rng.chance(0.3) {
                0.0
            } else {
                size * rng.range(0.1, 1.0)
            };
            if rng.chance(0.25) {
                (r0, r1) = (-r0, -r1);
            }
            Shape::cone(c, R::from_f64(r0), to_r(apex), R::from_f64(r1)).ok()
        }
        ShapeKind::SmoothTriangle => {
            let b = center + rng.unit_vector() * (size * rng.range(0.3, 1.0));
            let d = center + rng.unit_vector() * (size * rng.range(0.3, 1.0));
            let normals = [
                to_r(rng.unit_vector()),
                to_r(rng.unit_vector()),
                to_r(rng.unit_vector()),
            ];
            Shape::smooth_triangle([c, to_r(b), to_r(d)], normals).ok()
        }
    }
}

/// A point on the surface of `shape`, chosen at random (in `f64`; exact up to `f64` rounding of the
/// shape's own parameters). For the unbounded plane the point is within `extent` of its anchor.
pub fn random_surface_point<R: Real>(
    rng: &mut SplitMix64,
    shape: &Shape<R>,
    extent: f64,
) -> Vec3<f64> {
    match shape {
        Shape::Sphere(s) => to_f64v(s.center) + rng.unit_vector() * s.radius.to_f64(),
        Shape::Plane(p) => {
            to_f64v(p.point)
                + to_f64v(p.tangent_u) * rng.range(-extent, extent)
                + to_f64v(p.tangent_v) * rng.range(-extent, extent)
        }
        Shape::Triangle(t) | Shape::SmoothTriangle(SmoothTriangle { tri: t, .. }) => {
            let (mut x, mut y) = (rng.range(0.02, 0.98), rng.range(0.02, 0.98));
            if x + y > 0.98 {
                x = 0.98 - x;
                y = 0.98 - y;
            }
            let (x, y) = (x.max(0.01), y.max(0.01));
            to_f64v(t.corner) + to_f64v(t.u) * x + to_f64v(t.v) * y
        }
        Shape::Parallelogram(t) => {
            to_f64v(t.corner)
                + to_f64v(t.u) * rng.range(0.02, 0.98)
                + to_f64v(t.v) * rng.range(0.02, 0.98)
        }
        Shape::Disk(d) => {
            let r = d.radius.to_f64() * rng.uniform().sqrt() * 0.98;
            let phi = rng.range(0.0, 2.0 * std::f64::consts::PI);
            to_f64v(d.center)
                + to_f64v(d.tangent_u) * (r * phi.cos())
                + to_f64v(d.tangent_v) * (r * phi.sin())
        }
        Shape::Box(b) => {
            let (lo, hi) = (to_f64v(b.min), to_f64v(b.max));
            let axis = rng.below(3);
            let mut p = [0.0; 3];
            for (i, pi) in p.iter_mut().enumerate() {
                *pi = rng.range(
                    lo[i] + 0.02 * (hi[i] - lo[i]),
                    hi[i] - 0.02 * (hi[i] - lo[i]),
                );
            }
            p[axis] = if rng.chance(0.5) { lo[axis] } else { hi[axis] };
            Vec3::new(p[0], p[1], p[2])
        }
        Shape::Cone(c) => {
            let h = c.height.to_f64() * rng.range(0.02, 0.98);
            let r = c.r0.to_f64() + c.slope.to_f64() * h;
            let axis = to_f64v(c.axis);
            let (u, v) = frame(axis);
            let phi = rng.range(0.0, 2.0 * std::f64::consts::PI);
            to_f64v(c.base) + axis * h + (u * phi.cos() + v * phi.sin()) * r
        }
    }
}

/// A random point strictly inside a closed shape (sphere or box), `None` for the others.
pub fn random_interior_point<R: Real>(rng: &mut SplitMix64, shape: &Shape<R>) -> Option<Vec3<f64>> {
    match shape {
        Shape::Sphere(s) => {
            Some(to_f64v(s.center) + rng.in_unit_ball() * (0.9 * s.radius.to_f64()))
        }
        Shape::Box(b) => {
            let (lo, hi) = (to_f64v(b.min), to_f64v(b.max));
            let f = |i: usize, r: &mut SplitMix64| {
                r.range(
                    lo[i] + 0.05 * (hi[i] - lo[i]),
                    hi[i] - 0.05 * (hi[i] - lo[i]),
                )
            };
            Some(Vec3::new(f(0, rng), f(1, rng), f(2, rng)))
        }
        _ => None,
    }
}
