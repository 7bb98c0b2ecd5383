//! Gradient noise: Perlin's improved noise (Perlin, "Improving Noise", SIGGRAPH 2002), and turbulence.
//!
//! A faithful port of Perlin's reference code: his 256-entry permutation (a `static` table, so it sits in
//! read-only data, flash on a device), the quintic fade `6t^5 - 15t^4 + 10t^3` and the 12 gradient
//! directions `(±1, ±1, 0)`, `(±1, 0, ±1)`, `(0, ±1, ±1)` (16 hashes, four repeated). Deterministic, no
//! allocation, no state: the same point gives the same value on every run and every machine, and `f32`
//! and `f64` give the same value up to their rounding (the formula is the same; only the arithmetic
//! differs).
//!
//! **Range.** The value is a convex combination (the trilinear weights of the fade curves sum to 1) of
//! eight dot products `g . d`, where `g` has two components of ±1 and `d` is the offset from a cell corner
//! (each component in `[-1, 1]`): every term is in `[-2, 2]`, so [`noise`] is provably in `[-2, 2]`.
//! Measured over a million random points it stays within `[-0.975, 0.990]` (the workspace test
//! `textures.rs` prints the range it finds). **Fixed point.** Only `+`, `-`, `*`, `floor` and small constants are used, and no
//! intermediate exceeds 10 in magnitude (the fade polynomial's inner terms) for cell offsets in `[0, 1]`,
//! so the same code runs on a fixed-point `Real` with a few integer bits.
//!
//! At every lattice point (integer coordinates) the noise is exactly 0.

use crate::real::Real;
use crate::vec3::Vec3;

/// Perlin's permutation of 0..=255 (from the reference implementation). Indices `i` up to 511 of his
/// doubled table `p` are `PERM[i & 255]`.
static PERM: [u8; 256] = [
    151, 160, 137, 91, 90, 15, 131, 13, 201, 95, 96, 53, 194, 233, 7, 225, 140, 36, 103, 30, 69,
    142, 8, 99, 37, 240, 21, 10, 23, 190, 6, 148, 247, 120, 234, 75, 0, 26, 197, 62, 94, 252, 219,
    203, 117, 35, 11, 32, 57, 177, 33, 88, 237, 149, 56, 87, 174, 20, 125, 136, 171, 168, 68, 175,
    74, 165, 71, 134, 139, 48, 27, 166, 77, 146, 158, 231, 83, 111, 229, 122, 60, 211, 133, 230,
    220, 105, 92, 41, 55, 46, 245, 40, 244, 102, 143, 54, 65, 25, 63, 161, 1, 216, 80, 73, 209, 76,
    132, 187, 208, 89, 18, 169, 200, 196, 135, 130, 116, 188, 159, 86, 164, 100, 109, 198, 173,
    186, 3, 64, 52, 217, 226, 250, 124, 123, 5, 202, 38, 147, 118, 126, 255, 82, 85, 212, 207, 206,
    59, 227, 47, 16, 58, 17, 182, 189, 28, 42, 223, 183, 170, 213, 119, 248, 152, 2, 44, 154, 163,
    70, 221, 153, 101, 155, 167, 43, 172, 9, 129, 22, 39, 253, 19, 98, 108, 110, 79, 113, 224, 232,
    178, 185, 112, 104, 218, 246, 97, 228, 251, 34, 242, 193, 238, 210, 144, 12, 191, 179, 162,
    241, 81, 51, 145, 235, 249, 14, 239, 107, 49, 192, 214, 31, 181, 199, 106, 157, 184, 84, 204,
    176, 115, 121, 50, 45, 127, 4, 150, 254, 138, 236, 205, 93, 222, 114, 67, 29, 24, 72, 243, 141,
    128, 195, 78, 66, 215, 61, 156, 180,
];

/// Perlin's doubled table: `p[i]` for `i < 512`.
#[inline(always)]
fn p(i: usize) -> usize {
    PERM[i & 255] as usize
}

/// `6t^5 - 15t^4 + 10t^3`, in Horner form as in the reference.
#[inline(always)]
fn fade<R: Real>(t: R) -> R {
    let six = R::from_u32(6);
    let fifteen = R::from_u32(15);
    let ten = R::from_u32(10);
    t * t * t * (t * (t * six - fifteen) + ten)
}

#[inline(always)]
fn lerp<R: Real>(t: R, a: R, b: R) -> R {
    a + t * (b - a)
}

/// The dot product of the gradient chosen by the low four bits of `hash` with `(x, y, z)`.
#[inline(always)]
fn grad<R: Real>(hash: usize, x: R, y: R, z: R) -> R {
    let h = hash & 15;
    let u = if h < 8 { x } else { y };
    let v = if h < 4 {
        y
    } else if h == 12 || h == 14 {
        x
    } else {
        z
    };
    (if h & 1 == 0 { u } else { -u }) + (if h & 2 == 0 { v } else { -v })
}

/// The lattice cell of a coordinate: its index modulo 256 and the offset within it, in `[0, 1)`.
#[inline(always)]
fn cell<R: Real>(x: R) -> (usize, R) {
    let f = x.floor();
    // Through f64, exact for every type; `as` saturates huge values and maps NaN to 0, never panics.
    let i = f.to_f64() as i64;
    ((i & 255) as usize, x - f)
}

/// Perlin's improved noise at `q`, in `[-2, 2]` (in practice within about `[-1, 1]`), 0 at lattice points.
///
/// # Examples
/// ```
/// # #[cfg(feature = "f64")] {
/// use snell_core::{noise::noise, Vec3};
/// let n = noise(Vec3::new(3.14f64, 42.0, 7.0));
/// assert!((n - 0.13691995878400012).abs() < 1e-15); // Perlin's reference value
/// assert_eq!(noise(Vec3::new(1.0f32, 2.0, 3.0)), 0.0);
/// # }
/// ```
pub fn noise<R: Real>(q: Vec3<R>) -> R {
    let (xi, x) = cell(q.x);
    let (yi, y) = cell(q.y);
    let (zi, z) = cell(q.z);
    let (u, v, w) = (fade(x), fade(y), fade(z));
    let a = p(xi) + yi;
    let aa = p(a) + zi;
    let ab = p(a + 1) + zi;
    let b = p(xi + 1) + yi;
    let ba = p(b) + zi;
    let bb = p(b + 1) + zi;
    let one = R::ONE;
    let (x1, y1, z1) = (x - one, y - one, z - one);
    lerp(
        w,
        lerp(
            v,
            lerp(u, grad(p(aa), x, y, z), grad(p(ba), x1, y, z)),
            lerp(u, grad(p(ab), x, y1, z), grad(p(bb), x1, y1, z)),
        ),
        lerp(
            v,
            lerp(u, grad(p(aa + 1), x, y, z1), grad(p(ba + 1), x1, y, z1)),
            lerp(u, grad(p(ab + 1), x, y1, z1), grad(p(bb + 1), x1, y1, z1)),
        ),
    )
}

/// Largest number of octaves [`turbulence`] and [`fractal`] sum; more are ignored.
pub const MAX_OCTAVES: u8 = 8;

/// Perlin's turbulence: `sum over i < octaves of |noise(2^i q)| / 2^i`, in `[0, 2 (2 - 2^(1-octaves)))`
/// by the bound on [`noise`] (in practice below about 1.3 for 6 octaves). `octaves` is limited to [`MAX_OCTAVES`];
/// 0 gives 0.
pub fn turbulence<R: Real>(q: Vec3<R>, octaves: u8) -> R {
    let mut sum = R::ZERO;
    let mut freq = R::ONE;
    let mut amp = R::ONE;
    for _ in 0..octaves.min(MAX_OCTAVES) {
        sum += noise(q * freq).abs() * amp;
        freq *= R::TWO;
        amp *= R::HALF;
    }
    sum
}

/// Fractal noise: `sum over i < octaves of noise(2^i q) / 2^i`, divided by `sum of 1 / 2^i` so that it
/// stays within the range of [`noise`]. `octaves` is limited to [`MAX_OCTAVES`]; 0 gives 0.
pub fn fractal<R: Real>(q: Vec3<R>, octaves: u8) -> R {
    let mut sum = R::ZERO;
    let mut norm = R::ZERO;
    let mut freq = R::ONE;
    let mut amp = R::ONE;
    for _ in 0..octaves.min(MAX_OCTAVES) {
        sum += noise(q * freq) * amp;
        norm += amp;
        freq *= R::TWO;
        amp *= R::HALF;
    }
    if norm > R::ZERO {
        sum / norm
    } else {
        R::ZERO
    }
}

// Written in `f64` and fixed point beside `f32`: left out of builds without either.
#[cfg(all(test, feature = "f64", feature = "fixed"))]
mod tests {
    use super::*;

    fn v<R: Real>(x: f64, y: f64, z: f64) -> Vec3<R> {
        Vec3::from_f64([x, y, z])
    }

    #[test]
    fn permutation_is_a_permutation() {
        let mut seen = [false; 256];
        for &x in PERM.iter() {
            assert!(!seen[x as usize], "{x} twice");
            seen[x as usize] = true;
        }
    }

    #[test]
    // 3.14 is the input of Perlin's published test value, not an approximation of pi.
    #[allow(clippy::approx_constant)]
    fn reference_values() {
        // Values of Perlin's Java reference implementation, in f64 to the last digit.
        assert_eq!(noise(v::<f64>(3.14, 42.0, 7.0)), 0.13691995878400012);
        assert_eq!(noise(v::<f64>(-4.2, 10.0, 6.0)), 0.14208000000000043);
        // f32 agrees up to its rounding.
        assert!((noise(v::<f32>(3.14, 42.0, 7.0)) as f64 - 0.13691995878400012).abs() < 1e-5);
    }

    #[test]
    fn zero_at_lattice_points() {
        for x in -3..4 {
            for y in -3..4 {
                for z in [-300, -1, 0, 1, 255, 256, 1000] {
                    let (x, y, z) = (x as f64, y as f64, z as f64);
                    assert_eq!(noise(v::<f64>(x, y, z)), 0.0);
                    assert_eq!(noise(v::<f32>(x, y, z)), 0.0);
                }
            }
        }
    }

    #[test]
    fn octaves() {
        let q = v::<f64>(0.3, 0.7, 1.9);
        assert_eq!(turbulence(q, 0), 0.0);
        assert_eq!(fractal(q, 0), 0.0);
        assert_eq!(turbulence(q, 1), noise(q).abs());
        assert_eq!(fractal(q, 1), noise(q));
        assert_eq!(turbulence(q, 200), turbulence(q, MAX_OCTAVES));
    }
}
