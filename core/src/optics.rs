//! The optics of the lecture on transparency: reflection, Snell's law in vector form, Fresnel and
//! Beer-Lambert.
//!
//! Conventions: `v` is the incident direction (unit, pointing towards the surface), `n` the unit normal on
//! the side the ray arrives from (`n . v < 0`), `c1 = -n . v` the cosine of incidence, `n1` the index of the
//! medium being left and `n2` of the medium being entered, `eta = n2 / n1`.

use crate::real::Real;
use crate::vec3::{Rgb, Vec3};

/// The indices of refraction of the lecture's table.
pub const IOR_PRESETS: [(&str, f64); 6] = [
    ("vacuum", 1.0),
    ("air", 1.0003),
    ("water", 1.33),
    ("acrylic", 1.49),
    ("crown-glass", 1.52),
    ("diamond", 2.42),
];

/// Looks up an index of refraction by its preset name (`"water"`, `"crown-glass"`, ...; `_` and `-` are
/// interchangeable).
pub fn ior_preset(name: &str) -> Option<f64> {
    IOR_PRESETS.iter().find_map(|&(n, v)| {
        let same = n.len() == name.len()
            && n.bytes()
                .zip(name.bytes())
                .all(|(a, b)| a == b || (a == b'-' && b == b'_') || a.eq_ignore_ascii_case(&b));
        same.then_some(v)
    })
}

/// Which Fresnel reflectance to use at dielectric interfaces.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FresnelModel {
    /// The exact unpolarised dielectric Fresnel equations.
    #[default]
    Exact,
    /// Schlick's approximation, with the cosine taken on the side of the less dense medium.
    Schlick,
}

/// The mirror direction `R = V + 2 c1 N`.
#[inline(always)]
pub fn reflect<R: Real>(v: Vec3<R>, n: Vec3<R>, c1: R) -> Vec3<R> {
    v + n * (c1 * R::TWO)
}

/// The outcome of meeting a dielectric interface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Interface<R> {
    /// Refraction is possible: transmitted direction, its cosine `c2`, and the Fresnel reflectance `f`
    /// (the reflected branch carries `f`, the transmitted `1 - f`).
    Refract {
        /// Unit transmitted direction.
        t: Vec3<R>,
        /// Cosine of the transmitted direction with `-n`.
        c2: R,
        /// Fresnel reflectance.
        f: R,
    },
    /// Total internal reflection: all energy goes to the reflected branch.
    TotalInternalReflection,
}

/// `c2^2 = 1 + (c1^2 - 1) / eta^2`, the squared cosine of the transmitted direction; negative under total
/// internal reflection.
#[inline(always)]
pub fn cos2_transmitted<R: Real>(c1: R, eta: R) -> R {
    R::ONE + (c1 * c1 - R::ONE) / (eta * eta)
}

/// Refraction by the lecture's vector form `T = V / eta + (c1 / eta - c2) N`, with the Fresnel reflectance of
/// the chosen model.
#[inline]
pub fn refract<R: Real>(
    v: Vec3<R>,
    n: Vec3<R>,
    c1: R,
    n1: R,
    n2: R,
    model: FresnelModel,
) -> Interface<R> {
    let eta = n2 / n1;
    let k = cos2_transmitted(c1, eta);
    // At k == 0 (exactly the critical angle) the transmitted ray would graze the surface carrying nothing
    // (F = 1), and rounding can tip it to the incident side: treat it as total internal reflection. A
    // positive k is at least about one ULP, so c2 >= sqrt(ulp) clears the rounding of T . N by far.
    if !(k > R::ZERO) {
        return Interface::TotalInternalReflection;
    }
    let c2 = k.sqrt();
    let inv_eta = eta.recip();
    // Unit in exact arithmetic; normalised because `k` loses `eta^-2` times the rounding of `c1`: leaving
    // a medium of index 1000 in f32, `k` is off by about 0.1 and `|t|` by tens of percent, which would
    // then feed highlights (`(R . V)^e` of a non-unit `R`) and the next surface's `c1`.
    let t = (v * inv_eta + n * (c1 * inv_eta - c2)).normalize();
    let f = match model {
        FresnelModel::Exact => fresnel_exact(c1, c2, n1, n2),
        FresnelModel::Schlick => fresnel_schlick(c1, c2, n1, n2),
    };
    Interface::Refract { t, c2, f }
}

/// Exact unpolarised Fresnel reflectance, `(Rs + Rp) / 2` with
/// `Rs = ((n1 c1 - n2 c2) / (n1 c1 + n2 c2))^2`, `Rp = ((n1 c2 - n2 c1) / (n1 c2 + n2 c1))^2`.
#[inline]
pub fn fresnel_exact<R: Real>(c1: R, c2: R, n1: R, n2: R) -> R {
    let rs = ratio_sq(n1 * c1 - n2 * c2, n1 * c1 + n2 * c2);
    let rp = ratio_sq(n1 * c2 - n2 * c1, n1 * c2 + n2 * c1);
    ((rs + rp) * R::HALF).clamp_to(R::ZERO, R::ONE)
}

#[inline(always)]
fn ratio_sq<R: Real>(a: R, b: R) -> R {
    if b == R::ZERO {
        // Only at grazing incidence on both sides at once: all is reflected.
        R::ONE
    } else {
        let r = a / b;
        r * r
    }
}

/// Schlick's approximation `R0 + (1 - R0)(1 - cos)^5`, `R0 = ((n1 - n2) / (n1 + n2))^2`, with the cosine of
/// the larger angle (the side of the less dense medium).
#[inline]
pub fn fresnel_schlick<R: Real>(c1: R, c2: R, n1: R, n2: R) -> R {
    let r0 = ratio_sq(n1 - n2, n1 + n2);
    let cos = if n1 <= n2 { c1 } else { c2 };
    let m = (R::ONE - cos).clamp_to(R::ZERO, R::ONE);
    let m2 = m * m;
    (r0 + (R::ONE - r0) * m2 * m2 * m).clamp_to(R::ZERO, R::ONE)
}

/// Fresnel reflectance of the chosen model for a ray meeting an interface from `n1` into `n2` at incidence
/// cosine `c1`; 1 under total internal reflection.
pub fn fresnel<R: Real>(c1: R, n1: R, n2: R, model: FresnelModel) -> R {
    let k = cos2_transmitted(c1, n2 / n1);
    if k < R::ZERO {
        return R::ONE;
    }
    let c2 = k.sqrt();
    match model {
        FresnelModel::Exact => fresnel_exact(c1, c2, n1, n2),
        FresnelModel::Schlick => fresnel_schlick(c1, c2, n1, n2),
    }
}

/// Beer-Lambert: the fraction that survives `distance` through a medium of per-unit-distance transmittance
/// `transmittance` (per channel), `transmittance^distance`.
#[inline]
pub fn beer_lambert<R: Real>(transmittance: Rgb<R>, distance: R) -> Rgb<R> {
    transmittance.map(|a| attenuate(a, distance))
}

#[inline(always)]
fn attenuate<R: Real>(a: R, d: R) -> R {
    // A path of no length loses nothing, even in an opaque medium (a^0 = 1, as IEEE pow(0, 0)).
    if a >= R::ONE || d == R::ZERO {
        R::ONE
    } else if a <= R::ZERO || !d.is_finite() {
        R::ZERO
    } else {
        (d * a.ln()).exp()
    }
}

// Written in `f64` and fixed point beside `f32`: left out of builds without either.
#[cfg(all(test, feature = "f64", feature = "fixed"))]
mod tests {
    use super::*;

    #[test]
    fn presets() {
        assert_eq!(ior_preset("water"), Some(1.33));
        assert_eq!(ior_preset("crown_glass"), Some(1.52));
        assert_eq!(ior_preset("Diamond"), Some(2.42));
        assert_eq!(ior_preset("unobtainium"), None);
    }

    /// Leaving a medium of very high index near the normal, `k` is dominated by rounding; the refracted
    /// direction must still be a unit vector (found by fuzzing: a non-unit `T` made `(R . V)^1314`
    /// infinite). Every direction with `k > 0` is swept, in f32 and f64.
    #[test]
    fn refracted_direction_is_unit_at_extreme_indices() {
        fn sweep<R: Real>(tolerance: f64) {
            let n = Vec3::new(R::ZERO, R::ONE, R::ZERO);
            for ior in [1.0001, 1.5, 2.42, 100.0, 1075.0, 1.0e4] {
                let ior = R::from_f64(ior);
                for i in 0..2000 {
                    // Incidence from the normal up to just past the critical angle of leaving `ior`.
                    let theta = (i as f64 / 2000.0) * (1.0 / ior.to_f64()).asin() * 1.01;
                    let v = Vec3::new(R::from_f64(theta.sin()), R::from_f64(-theta.cos()), R::ZERO)
                        .normalize();
                    let c1 = -v.dot(n);
                    for (n1, n2) in [(ior, R::ONE), (R::ONE, ior)] {
                        if let Interface::Refract { t, f, .. } =
                            refract(v, n, c1, n1, n2, FresnelModel::Exact)
                        {
                            let len = t.length().to_f64();
                            assert!(
                                (len - 1.0).abs() <= tolerance,
                                "|t| = {len}, ior {n1:?} -> {n2:?}"
                            );
                            assert!(t.dot(n) < R::ZERO, "t on the incident side");
                            assert!((0.0..=1.0).contains(&f.to_f64()));
                        }
                    }
                }
            }
        }
        sweep::<f32>(4.0 * f32::EPSILON as f64);
        sweep::<f64>(4.0 * f64::EPSILON);
    }

    #[test]
    fn normal_incidence() {
        let f: f64 = fresnel(1.0, 1.0, 1.5, FresnelModel::Exact);
        assert!((f - 0.04).abs() < 1e-12);
        let s: f64 = fresnel(1.0, 1.0, 1.5, FresnelModel::Schlick);
        assert!((s - 0.04).abs() < 1e-12);
    }

    #[test]
    fn beer() {
        let t = beer_lambert(Rgb::new(0.5f64, 1.0, 0.0), 2.0);
        assert!((t.r - 0.25).abs() < 1e-12);
        assert_eq!(t.g, 1.0);
        assert_eq!(t.b, 0.0);
        assert_eq!(beer_lambert(Rgb::splat(0.5f32), f32::INFINITY).r, 0.0);
    }
}
