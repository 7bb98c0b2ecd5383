//! Textures: solid (procedural) textures, functions of the 3D hit point, and image textures, functions of
//! the hit's surface coordinates `uv`. Both evaluate to a linear RGB value.
//!
//! A [`Texture`] drives a material through a [`crate::TextureBinding`] (the colour of a lobe, or a
//! component's weight, so that a texture can make parts of a surface transparent or reflective) or picks
//! one of two whole materials ([`crate::Material::select`]: glass and mirror tiles). Textures live in
//! borrowed storage ([`crate::Scene::textures`]); image texels are borrowed too, never copied, so firmware
//! can texture from `include_bytes!` data in flash.
//!
//! # Solid textures
//! A [`Solid`] is a [`Pattern`] in its own texture space, placed in the world by a [`Transform`] (scale,
//! then rotation, then offset). Patterns have cells, stripes and rings of size 1 in texture space, so the
//! transform's scale is the size of a checker square, the width of a stripe, the spacing of wood rings.
//!
//! # Image textures
//! An [`ImageTexture`] samples an [`Image`] (`&[u8]` in RGB888 or RGB565, see [`TexelFormat`]) at the
//! texture coordinates `(x, y) = ((u, v) - offset) / scale` of the hit. With [`Wrap::Clamp`] the mapping is
//! exactly the lecture's: `x` is clamped to `[0, 1]`, `ix = floor(x (xres - 1))`, `fx = x (xres - 1) - ix`,
//! likewise for `y`, and the four texels `(ix, iy)`, `(ix + 1, iy)`, `(ix, iy + 1)`, `(ix + 1, iy + 1)` are
//! interpolated bilinearly with `fx`, `fy`; `(x, y) = (0, 0)` is the centre of the first texel (the top-left
//! one: rows run from the top of the picture down) and `(1, 1)` the centre of the last. With
//! [`Wrap::Repeat`] the image tiles the plane with period 1: `s = frac(x) xres`, and the neighbour of the
//! last column is the first one, so a tiled image has no seam at `x = 0 / 1` (the lecture's `xres - 1`
//! would leave a jump of one texel step at every tile edge). [`Filter::Nearest`] takes the texel whose
//! centre is nearest instead, for pixel art.
//!
//! **Colours.** Texels are sRGB-encoded by default ([`ColorSpace::Srgb`]): each channel is decoded to
//! linear (IEC 61966-2-1, through a 256-entry table in read-only data) **before** filtering, so that
//! interpolation averages light, not code values. [`ColorSpace::Linear`] takes `c / 255` as is (data maps).
//!
//! The `uv` of each shape ([`crate::Hit::uv`]): parallelograms the lecture's `(x, y)` with
//! `P = C + xU + yV` (the 2x2 system solved for non-perpendicular edges); triangles their barycentric
//! coordinates, or per-vertex `uv` from [`TriangleUv`]; spheres longitude and latitude; planes the plane
//! coordinates in world units (tiled by the image's scale); disks, boxes and cones as documented on them.

use crate::math;
use crate::noise::{fractal, noise, turbulence};
use crate::real::Real;
use crate::vec3::{Rgb, Vec3};

/// Why a texture or image cannot be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TextureError {
    /// The image has zero width or height.
    EmptyImage,
    /// The texel slice does not hold `width * height` texels of the format: `expected` bytes, `found`.
    SizeMismatch {
        /// `width * height * bytes per texel`.
        expected: usize,
        /// The slice's length.
        found: usize,
    },
    /// A scale is zero or not finite, or its reciprocal is out of the numeric type's range.
    BadScale,
    /// A colour is negative or not finite, or another parameter is not finite.
    BadValue,
}

impl core::fmt::Display for TextureError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            TextureError::EmptyImage => f.write_str("image has zero width or height"),
            TextureError::SizeMismatch { expected, found } => write!(
                f,
                "image data has {found} bytes, expected {expected} (width x height x bytes per texel)"
            ),
            TextureError::BadScale => f.write_str("texture scale must be finite and not zero"),
            TextureError::BadValue => {
                f.write_str("texture colours must be finite and not negative, parameters finite")
            }
        }
    }
}

impl core::error::Error for TextureError {}

/// Places a solid texture in the world: texture space is scaled by `scale`, rotated by `rotate` (degrees
/// about x, then y, then z, as POV-Ray's `rotate`) and moved by `offset`. [`Transform::apply`] takes a world
/// point back to texture space: `q = S^-1 R^-1 (p - offset)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform<R> {
    /// Rows of `S^-1 R^-1`.
    rows: [Vec3<R>; 3],
    offset: Vec3<R>,
}

impl<R: Real> Transform<R> {
    /// The identity: texture space is world space.
    pub const IDENTITY: Self = Self {
        rows: [
            Vec3::new(R::ONE, R::ZERO, R::ZERO),
            Vec3::new(R::ZERO, R::ONE, R::ZERO),
            Vec3::new(R::ZERO, R::ZERO, R::ONE),
        ],
        offset: Vec3::ZERO,
    };

    /// Scale (per axis), rotation (degrees about x, then y, then z) and offset. Set up in `f64`, once.
    ///
    /// # Errors
    /// [`TextureError::BadScale`] for a zero or non-finite scale; [`TextureError::BadValue`] for a
    /// non-finite rotation or offset.
    ///
    /// # Examples
    /// ```
    /// # #[cfg(feature = "f64")] {
    /// use snell_core::{Transform, Vec3};
    /// // Checker squares of 0.5, turned 90 degrees about z, starting at x = 1.
    /// let t = Transform::new(Vec3::splat(0.5), Vec3::new(0.0, 0.0, 90.0), Vec3::new(1.0, 0.0, 0.0))
    ///     .unwrap();
    /// let q: Vec3<f64> = t.apply(Vec3::new(1.0, 0.5, 0.0));
    /// assert!((q.x - 1.0).abs() < 1e-12 && q.y.abs() < 1e-12);
    /// # }
    /// ```
    pub fn new(scale: Vec3<R>, rotate: Vec3<R>, offset: Vec3<R>) -> Result<Self, TextureError> {
        if !(rotate.is_finite() && offset.is_finite()) {
            return Err(TextureError::BadValue);
        }
        let s = scale.to_f64();
        if s.iter().any(|v| !(v.is_finite() && *v != 0.0)) {
            return Err(TextureError::BadScale);
        }
        let [ax, ay, az] = rotate.to_f64().map(f64::to_radians);
        let (sx, cx) = math::sin_cos(ax);
        let (sy, cy) = math::sin_cos(ay);
        let (sz, cz) = math::sin_cos(az);
        // R = Rz Ry Rx (x first).
        let rx = [[1.0, 0.0, 0.0], [0.0, cx, -sx], [0.0, sx, cx]];
        let ry = [[cy, 0.0, sy], [0.0, 1.0, 0.0], [-sy, 0.0, cy]];
        let rz = [[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]];
        let mul = |a: [[f64; 3]; 3], b: [[f64; 3]; 3]| {
            let mut m = [[0.0; 3]; 3];
            for (i, row) in m.iter_mut().enumerate() {
                for (j, v) in row.iter_mut().enumerate() {
                    *v = (0..3).map(|k| a[i][k] * b[k][j]).sum();
                }
            }
            m
        };
        let r = mul(rz, mul(ry, rx));
        // (S^-1 R^T)[i][j] = R[j][i] / s_i.
        let mut rows = [Vec3::ZERO; 3];
        for (i, row) in rows.iter_mut().enumerate() {
            let v = [r[0][i] / s[i], r[1][i] / s[i], r[2][i] / s[i]];
            if !v.iter().all(|&x| R::representable(x)) {
                return Err(TextureError::BadScale);
            }
            *row = Vec3::from_f64(v);
        }
        Ok(Self { rows, offset })
    }

    /// A uniform scale and an offset, no rotation.
    ///
    /// # Errors
    /// As for [`Transform::new`].
    pub fn scaled(scale: R, offset: Vec3<R>) -> Result<Self, TextureError> {
        Self::new(Vec3::splat(scale), Vec3::ZERO, offset)
    }

    /// The texture-space point of world point `p`.
    #[inline]
    pub fn apply(&self, p: Vec3<R>) -> Vec3<R> {
        let d = p - self.offset;
        Vec3::new(
            self.rows[0].dot(d),
            self.rows[1].dot(d),
            self.rows[2].dot(d),
        )
    }
}

impl<R: Real> Default for Transform<R> {
    fn default() -> Self {
        Self::IDENTITY
    }
}

/// A solid pattern, a function of the texture-space point `q`. Two-colour patterns blend or alternate
/// `colors[0]` and `colors[1]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Pattern<R> {
    /// One colour everywhere.
    Uniform(Rgb<R>),
    /// A 3D checker of unit cubes: `colors[0]` where `floor(qx) + floor(qy) + floor(qz)` is even.
    /// A surface lying exactly on a cell boundary (a floor at `y = 0`) sees both colours at random: move
    /// the pattern by half a cell across it (offset `0 0.5 0`).
    Checker([Rgb<R>; 2]),
    /// Slabs of unit width across x: `colors[0]` where `floor(qx)` is even.
    Stripes([Rgb<R>; 2]),
    /// Wood: rings of unit spacing around the texture-space z axis (as POV-Ray's `wood`), their radius
    /// perturbed by `turbulence * noise(q)`. `colors[0]` at the ring lines, `colors[1]` between them,
    /// blended smoothly (the profile is continuous, without steps).
    Wood {
        /// Ring colour and the colour between rings.
        colors: [Rgb<R>; 2],
        /// How far (in ring spacings) the noise moves the rings.
        turbulence: R,
    },
    /// Marble: bands of unit period across x, displaced by `turbulence` times Perlin's turbulence
    /// (`octaves` octaves), blended smoothly between `colors[0]` (the veins) and `colors[1]`.
    Marble {
        /// Vein colour and base colour.
        colors: [Rgb<R>; 2],
        /// Displacement of the bands, in band periods.
        turbulence: R,
        /// Octaves of turbulence, at most [`crate::noise::MAX_OCTAVES`].
        octaves: u8,
    },
    /// Fractal Perlin noise of `octaves` octaves (1: plain noise), mapped from `[-1, 1]` onto
    /// `colors[0]..colors[1]` (clamped).
    Noise {
        /// The colours at noise -1 and +1.
        colors: [Rgb<R>; 2],
        /// Octaves, at most [`crate::noise::MAX_OCTAVES`].
        octaves: u8,
    },
}

/// The cell index of a coordinate (floor), as an integer ([`Real::floor_i64`]: exact for every type;
/// saturates and maps NaN to 0, never panics).
#[inline(always)]
fn cell<R: Real>(x: R) -> i64 {
    x.floor_i64()
}

/// `1 - |2 frac(t) - 1|`: 0 at integers, 1 half-way, continuous.
#[inline(always)]
fn triangle_wave<R: Real>(t: R) -> R {
    let f = t - t.floor();
    R::ONE - (R::TWO * f - R::ONE).abs()
}

/// `s^2 (3 - 2 s)`, for `s` in `[0, 1]`.
#[inline(always)]
fn smoothstep<R: Real>(s: R) -> R {
    s * s * (R::from_u32(3) - R::TWO * s)
}

/// `c[0] + s (c[1] - c[0])`.
#[inline(always)]
fn mix<R: Real>(c: &[Rgb<R>; 2], s: R) -> Rgb<R> {
    let lerp = |a: R, b: R| a + s * (b - a);
    Rgb::new(
        lerp(c[0].r, c[1].r),
        lerp(c[0].g, c[1].g),
        lerp(c[0].b, c[1].b),
    )
}

impl<R: Real> Pattern<R> {
    /// The colour at texture-space point `q`.
    #[inline]
    pub fn value(&self, q: Vec3<R>) -> Rgb<R> {
        match self {
            Pattern::Uniform(c) => *c,
            Pattern::Checker(c) => c[((cell(q.x) + cell(q.y) + cell(q.z)) & 1) as usize],
            Pattern::Stripes(c) => c[(cell(q.x) & 1) as usize],
            Pattern::Wood { colors, turbulence } => {
                let r = (q.x * q.x + q.y * q.y).sqrt() + *turbulence * noise(q);
                mix(colors, smoothstep(triangle_wave(r)))
            }
            Pattern::Marble {
                colors,
                turbulence: k,
                octaves,
            } => {
                let t = q.x + *k * turbulence(q, *octaves);
                mix(colors, smoothstep(triangle_wave(t)))
            }
            Pattern::Noise { colors, octaves } => {
                let s = ((fractal(q, *octaves) + R::ONE) * R::HALF).clamp_to(R::ZERO, R::ONE);
                mix(colors, s)
            }
        }
    }

    /// The colours the pattern uses (one or two).
    fn colors(&self) -> &[Rgb<R>] {
        match self {
            Pattern::Uniform(c) => core::slice::from_ref(c),
            Pattern::Checker(c) | Pattern::Stripes(c) => c,
            Pattern::Wood { colors, .. }
            | Pattern::Marble { colors, .. }
            | Pattern::Noise { colors, .. } => colors,
        }
    }
}

/// A solid texture: a pattern placed by a transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solid<R> {
    pattern: Pattern<R>,
    transform: Transform<R>,
}

fn valid_color<R: Real>(c: &Rgb<R>) -> bool {
    c.is_finite() && c.r >= R::ZERO && c.g >= R::ZERO && c.b >= R::ZERO
}

impl<R: Real> Solid<R> {
    /// A pattern placed by `transform`.
    ///
    /// # Errors
    /// [`TextureError::BadValue`] for a negative or non-finite colour or a non-finite turbulence.
    pub fn new(pattern: Pattern<R>, transform: Transform<R>) -> Result<Self, TextureError> {
        let turbulence_ok = match pattern {
            Pattern::Wood { turbulence, .. } | Pattern::Marble { turbulence, .. } => {
                turbulence.is_finite()
            }
            _ => true,
        };
        if !turbulence_ok || !pattern.colors().iter().all(valid_color) {
            return Err(TextureError::BadValue);
        }
        Ok(Self { pattern, transform })
    }

    /// The pattern.
    pub fn pattern(&self) -> &Pattern<R> {
        &self.pattern
    }

    /// The transform.
    pub fn transform(&self) -> &Transform<R> {
        &self.transform
    }

    /// The colour at world point `p`.
    #[inline]
    pub fn value(&self, p: Vec3<R>) -> Rgb<R> {
        self.pattern.value(self.transform.apply(p))
    }
}

/// How texels are stored: rows from the top of the picture down, texels left to right, no padding.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TexelFormat {
    /// Three bytes per texel: red, green, blue.
    Rgb888,
    /// Two bytes per texel, a little-endian `u16` with red in bits 15-11, green in 10-5, blue in 4-0
    /// (the order of `embedded-graphics`' `Rgb565` raw data on little-endian targets).
    Rgb565Le,
    /// As [`TexelFormat::Rgb565Le`], big-endian (the byte order most SPI displays take).
    Rgb565Be,
}

impl TexelFormat {
    /// Bytes per texel.
    pub const fn bytes_per_texel(self) -> usize {
        match self {
            TexelFormat::Rgb888 => 3,
            TexelFormat::Rgb565Le | TexelFormat::Rgb565Be => 2,
        }
    }
}

/// Borrowed texels with their size and format, checked once.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Image<'a> {
    texels: &'a [u8],
    width: u16,
    height: u16,
    format: TexelFormat,
}

impl<'a> Image<'a> {
    /// Borrows `texels`: `width * height` texels of `format`, rows from the top down.
    ///
    /// # Errors
    /// [`TextureError::EmptyImage`] for a zero side, [`TextureError::SizeMismatch`] when the slice's
    /// length is not `width * height * bytes per texel`.
    ///
    /// # Examples
    /// ```
    /// use snell_core::{Image, TexelFormat};
    /// static TEXELS: [u8; 12] = [255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255];
    /// let image = Image::new(&TEXELS, 2, 2, TexelFormat::Rgb888).unwrap();
    /// assert_eq!(image.texel(1, 1), [255, 255, 255]);
    /// ```
    pub fn new(
        texels: &'a [u8],
        width: u16,
        height: u16,
        format: TexelFormat,
    ) -> Result<Self, TextureError> {
        if width == 0 || height == 0 {
            return Err(TextureError::EmptyImage);
        }
        let expected = width as usize * height as usize * format.bytes_per_texel();
        if texels.len() != expected {
            return Err(TextureError::SizeMismatch {
                expected,
                found: texels.len(),
            });
        }
        Ok(Self {
            texels,
            width,
            height,
            format,
        })
    }

    /// Width in texels.
    pub fn width(&self) -> u16 {
        self.width
    }

    /// Height in texels.
    pub fn height(&self) -> u16 {
        self.height
    }

    /// The format.
    pub fn format(&self) -> TexelFormat {
        self.format
    }

    /// The texel at column `x`, row `y` (0 at the top) as 8-bit channels; RGB565 channels are widened by
    /// repeating their high bits (`r8 = r5 << 3 | r5 >> 2`), so 0 and full scale map to 0 and 255. Out of
    /// range coordinates give black.
    #[inline]
    pub fn texel(&self, x: usize, y: usize) -> [u8; 3] {
        if x >= self.width as usize || y >= self.height as usize {
            return [0; 3];
        }
        let i = y * self.width as usize + x;
        match self.format {
            TexelFormat::Rgb888 => match self.texels.get(3 * i..3 * i + 3) {
                Some(t) => [t[0], t[1], t[2]],
                None => [0; 3],
            },
            TexelFormat::Rgb565Le | TexelFormat::Rgb565Be => {
                let Some(t) = self.texels.get(2 * i..2 * i + 2) else {
                    return [0; 3];
                };
                let v = if self.format == TexelFormat::Rgb565Le {
                    u16::from_le_bytes([t[0], t[1]])
                } else {
                    u16::from_be_bytes([t[0], t[1]])
                };
                let (r, g, b) = ((v >> 11) as u8, ((v >> 5) & 63) as u8, (v & 31) as u8);
                [
                    (r << 3) | (r >> 2),
                    (g << 2) | (g >> 4),
                    (b << 3) | (b >> 2),
                ]
            }
        }
    }
}

/// What happens outside `[0, 1]` along one texture axis.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Wrap {
    /// The lecture's mapping: the coordinate is clamped to `[0, 1]`, which spans the centres of the first
    /// and last texels (`s = x (xres - 1)`). The default.
    #[default]
    Clamp,
    /// Tiles with period 1 (`s = frac(x) xres`, the last texel's neighbour is the first): seamless.
    Repeat,
}

/// How texels are combined.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Filter {
    /// Bilinear interpolation of the four nearest texels. The default.
    #[default]
    Bilinear,
    /// The texel whose centre is nearest (pixel art).
    Nearest,
}

/// How texel values are to be read.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum ColorSpace {
    /// sRGB-encoded (the default, as PNG files are): decoded to linear before filtering.
    #[default]
    Srgb,
    /// Already linear: `c / 255`.
    Linear,
}

/// sRGB to linear (IEC 61966-2-1) for every 8-bit code, as `f32`.
static SRGB_TO_LINEAR: [f32; 256] = [
    0.0,
    0.000303527,
    0.000607054,
    0.000910581,
    0.001214108,
    0.001517635,
    0.001821162,
    0.0021246888,
    0.002428216,
    0.0027317428,
    0.00303527,
    0.0033465358,
    0.0036765074,
    0.004024717,
    0.004391442,
    0.0047769533,
    0.0051815165,
    0.0056053917,
    0.006048833,
    0.0065120906,
    0.00699541,
    0.007499032,
    0.008023193,
    0.008568126,
    0.009134059,
    0.009721218,
    0.010329823,
    0.010960094,
    0.011612245,
    0.012286488,
    0.0129830325,
    0.013702083,
    0.014443844,
    0.015208514,
    0.015996294,
    0.016807375,
    0.017641954,
    0.01850022,
    0.019382361,
    0.020288562,
    0.02121901,
    0.022173885,
    0.023153367,
    0.024157632,
    0.02518686,
    0.026241222,
    0.027320892,
    0.02842604,
    0.029556835,
    0.030713445,
    0.031896032,
    0.033104766,
    0.034339808,
    0.035601314,
    0.03688945,
    0.038204372,
    0.039546236,
    0.0409152,
    0.04231141,
    0.04373503,
    0.045186203,
    0.046665087,
    0.048171826,
    0.049706567,
    0.051269457,
    0.052860647,
    0.054480277,
    0.05612849,
    0.05780543,
    0.059511237,
    0.061246052,
    0.063010015,
    0.064803265,
    0.06662594,
    0.06847817,
    0.070360094,
    0.07227185,
    0.07421357,
    0.07618538,
    0.07818742,
    0.08021982,
    0.08228271,
    0.08437621,
    0.08650046,
    0.08865558,
    0.09084171,
    0.093058966,
    0.09530747,
    0.09758735,
    0.099898726,
    0.10224173,
    0.104616486,
    0.107023105,
    0.10946171,
    0.11193243,
    0.114435375,
    0.116970666,
    0.11953843,
    0.122138776,
    0.12477182,
    0.12743768,
    0.13013647,
    0.13286832,
    0.13563333,
    0.13843161,
    0.14126329,
    0.14412847,
    0.14702727,
    0.14995979,
    0.15292615,
    0.15592647,
    0.15896083,
    0.16202937,
    0.1651322,
    0.1682694,
    0.17144111,
    0.1746474,
    0.17788842,
    0.18116425,
    0.18447499,
    0.18782078,
    0.19120169,
    0.19461784,
    0.19806932,
    0.20155625,
    0.20507874,
    0.20863687,
    0.21223076,
    0.2158605,
    0.2195262,
    0.22322796,
    0.22696587,
    0.23074006,
    0.23455058,
    0.23839757,
    0.24228112,
    0.24620132,
    0.25015828,
    0.2541521,
    0.25818285,
    0.26225066,
    0.2663556,
    0.2704978,
    0.2746773,
    0.27889428,
    0.28314874,
    0.28744084,
    0.29177064,
    0.29613826,
    0.30054379,
    0.3049873,
    0.30946892,
    0.31398872,
    0.31854677,
    0.3231432,
    0.3277781,
    0.33245152,
    0.33716363,
    0.34191442,
    0.34670407,
    0.3515326,
    0.35640013,
    0.3613068,
    0.3662526,
    0.3712377,
    0.37626213,
    0.38132602,
    0.38642943,
    0.39157248,
    0.39675522,
    0.40197778,
    0.4072402,
    0.4125426,
    0.41788507,
    0.42326766,
    0.4286905,
    0.43415365,
    0.43965718,
    0.4452012,
    0.4507858,
    0.45641103,
    0.462077,
    0.4677838,
    0.47353148,
    0.47932017,
    0.48514995,
    0.49102086,
    0.49693298,
    0.5028865,
    0.50888133,
    0.5149177,
    0.52099556,
    0.5271151,
    0.5332764,
    0.5394795,
    0.54572445,
    0.55201143,
    0.5583404,
    0.5647115,
    0.57112485,
    0.57758045,
    0.58407843,
    0.59061885,
    0.59720176,
    0.60382736,
    0.61049557,
    0.6172066,
    0.6239604,
    0.63075715,
    0.63759685,
    0.6444797,
    0.65140563,
    0.65837485,
    0.6653873,
    0.67244315,
    0.6795425,
    0.6866853,
    0.69387174,
    0.7011019,
    0.70837575,
    0.7156935,
    0.7230551,
    0.73046076,
    0.7379104,
    0.7454042,
    0.7529422,
    0.7605245,
    0.76815116,
    0.7758222,
    0.7835378,
    0.7912979,
    0.7991027,
    0.80695224,
    0.8148466,
    0.82278574,
    0.8307699,
    0.838799,
    0.8468732,
    0.8549926,
    0.8631572,
    0.8713671,
    0.8796224,
    0.8879231,
    0.8962694,
    0.9046612,
    0.91309863,
    0.92158186,
    0.9301109,
    0.9386857,
    0.9473065,
    0.9559733,
    0.9646863,
    0.9734453,
    0.9822506,
    0.9911021,
    1.0,
];

/// The linear value of an 8-bit sRGB code (from the decode table).
#[inline(always)]
pub fn srgb_to_linear<R: Real>(c: u8) -> R {
    R::from_f64(SRGB_TO_LINEAR[c as usize] as f64)
}

/// An image placed on a surface's `uv`: texture coordinates `(x, y) = ((u, v) - offset) / scale`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImageTexture<'a, R> {
    image: Image<'a>,
    /// Wrap modes along `x` and `y`.
    pub wrap: [Wrap; 2],
    /// Filter.
    pub filter: Filter,
    /// How texels are decoded.
    pub color_space: ColorSpace,
    inv_scale: (R, R),
    offset: (R, R),
}

impl<'a, R: Real> ImageTexture<'a, R> {
    /// `image` on `uv` as is (scale 1, offset 0), clamped, bilinear, sRGB.
    pub fn new(image: Image<'a>) -> Self {
        Self {
            image,
            wrap: [Wrap::Clamp; 2],
            filter: Filter::Bilinear,
            color_space: ColorSpace::Srgb,
            inv_scale: (R::ONE, R::ONE),
            offset: (R::ZERO, R::ZERO),
        }
    }

    /// Sets the wrap modes along `x` and `y`.
    pub fn with_wrap(mut self, x: Wrap, y: Wrap) -> Self {
        self.wrap = [x, y];
        self
    }

    /// Sets the filter.
    pub fn with_filter(mut self, filter: Filter) -> Self {
        self.filter = filter;
        self
    }

    /// Sets the colour space of the texels.
    pub fn with_color_space(mut self, color_space: ColorSpace) -> Self {
        self.color_space = color_space;
        self
    }

    /// Places the image: one copy spans `scale` units of `uv` (on a plane: world units; a tile size),
    /// starting at `offset`.
    ///
    /// # Errors
    /// [`TextureError::BadScale`] for a zero or non-finite scale, [`TextureError::BadValue`] for a
    /// non-finite offset.
    pub fn with_placement(mut self, scale: (R, R), offset: (R, R)) -> Result<Self, TextureError> {
        for s in [scale.0, scale.1] {
            let s = s.to_f64();
            if !(s.is_finite() && s != 0.0 && R::representable(1.0 / s)) {
                return Err(TextureError::BadScale);
            }
        }
        if !(offset.0.is_finite() && offset.1.is_finite()) {
            return Err(TextureError::BadValue);
        }
        self.inv_scale = (
            R::from_f64(1.0 / scale.0.to_f64()),
            R::from_f64(1.0 / scale.1.to_f64()),
        );
        self.offset = offset;
        Ok(self)
    }

    /// The image.
    pub fn image(&self) -> &Image<'a> {
        &self.image
    }

    /// The texture coordinates `(x, y)` of surface coordinates `uv`.
    #[inline]
    pub fn texture_coordinates(&self, uv: (R, R)) -> (R, R) {
        (
            (uv.0 - self.offset.0) * self.inv_scale.0,
            (uv.1 - self.offset.1) * self.inv_scale.1,
        )
    }

    /// The linear value of texel `(x, y)`.
    #[inline]
    fn texel(&self, x: usize, y: usize) -> Rgb<R> {
        let [r, g, b] = self.image.texel(x, y);
        match self.color_space {
            ColorSpace::Srgb => Rgb::new(srgb_to_linear(r), srgb_to_linear(g), srgb_to_linear(b)),
            ColorSpace::Linear => {
                let k = R::from_u32(255).recip();
                Rgb::new(
                    R::from_u32(r as u32) * k,
                    R::from_u32(g as u32) * k,
                    R::from_u32(b as u32) * k,
                )
            }
        }
    }

    /// The colour at texture coordinates `(x, y)` (not `uv`: see [`ImageTexture::value`]).
    pub fn sample(&self, x: R, y: R) -> Rgb<R> {
        let (w, h) = (self.image.width, self.image.height);
        let (x0, x1, fx) = axis(x, w, self.wrap[0]);
        let (y0, y1, fy) = axis(y, h, self.wrap[1]);
        match self.filter {
            Filter::Nearest => {
                let ix = if fx < R::HALF { x0 } else { x1 };
                let iy = if fy < R::HALF { y0 } else { y1 };
                self.texel(ix, iy)
            }
            Filter::Bilinear => {
                let (gx, gy) = (R::ONE - fx, R::ONE - fy);
                self.texel(x0, y0) * (gx * gy)
                    + self.texel(x1, y0) * (fx * gy)
                    + self.texel(x0, y1) * (gx * fy)
                    + self.texel(x1, y1) * (fx * fy)
            }
        }
    }

    /// The colour at surface coordinates `uv`.
    #[inline]
    pub fn value(&self, uv: (R, R)) -> Rgb<R> {
        let (x, y) = self.texture_coordinates(uv);
        self.sample(x, y)
    }
}

/// Along one axis of `n` texels: the two texels to interpolate and the weight `f` of the second.
#[inline]
fn axis<R: Real>(x: R, n: u16, wrap: Wrap) -> (usize, usize, R) {
    let x = if x.is_finite() { x } else { R::ZERO };
    let n = n as i64;
    match wrap {
        Wrap::Clamp => {
            let s = x.clamp_to(R::ZERO, R::ONE) * R::from_u32((n - 1) as u32);
            let f = s.floor();
            let i = (f.to_f64() as i64).clamp(0, n - 1);
            (i as usize, (i + 1).min(n - 1) as usize, s - f)
        }
        Wrap::Repeat => {
            let s = (x - x.floor()) * R::from_u32(n as u32);
            let f = s.floor();
            let i = (f.to_f64() as i64).rem_euclid(n);
            (i as usize, ((i + 1) % n) as usize, s - f)
        }
    }
}

/// Per-vertex texture coordinates of a triangle object (a side table in [`crate::Scene::triangle_uvs`],
/// sorted by `object`, as pbrt keeps `uv` with the mesh rather than in each triangle): a hit with
/// barycentric `(b1, b2)` (its [`crate::Hit::uv`]) gets `uv = (1 - b1 - b2) uv[0] + b1 uv[1] + b2 uv[2]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TriangleUv<R> {
    /// Index of the triangle in [`crate::Scene::objects`].
    pub object: u32,
    /// `uv` at the first, second and third vertex.
    pub uv: [(R, R); 3],
}

impl<R: Real> TriangleUv<R> {
    /// The `uv` at barycentric coordinates `(b1, b2)`.
    #[inline]
    pub fn at(&self, b: (R, R)) -> (R, R) {
        let b0 = R::ONE - b.0 - b.1;
        let [a, c, d] = self.uv;
        (
            a.0 * b0 + c.0 * b.0 + d.0 * b.1,
            a.1 * b0 + c.1 * b.0 + d.1 * b.1,
        )
    }
}

/// A texture: solid, or an image on the surface's `uv`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Texture<'a, R> {
    /// A function of the 3D hit point.
    Solid(Solid<R>),
    /// An image on the hit's `uv`.
    Image(ImageTexture<'a, R>),
}

/// A placeholder (uniform black), for filling storage before a parser overwrites it.
impl<R: Real> Default for Texture<'_, R> {
    fn default() -> Self {
        Texture::Solid(Solid {
            pattern: Pattern::Uniform(Rgb::BLACK),
            transform: Transform::IDENTITY,
        })
    }
}

impl<'a, R: Real> Texture<'a, R> {
    /// A solid texture; see [`Solid::new`].
    ///
    /// # Errors
    /// As for [`Solid::new`].
    pub fn solid(pattern: Pattern<R>, transform: Transform<R>) -> Result<Self, TextureError> {
        Ok(Texture::Solid(Solid::new(pattern, transform)?))
    }

    /// The colour at world point `p` with surface coordinates `uv`.
    ///
    /// # Examples
    /// ```
    /// use snell_core::{Pattern, Rgb, Texture, Transform, Vec3};
    /// let c = [Rgb::splat(0.9), Rgb::splat(0.1)];
    /// let t = Texture::solid(Pattern::Checker(c), Transform::IDENTITY).unwrap();
    /// assert_eq!(t.value(Vec3::new(0.5f32, 0.5, 0.5), (0.0, 0.0)), c[0]);
    /// assert_eq!(t.value(Vec3::new(1.5f32, 0.5, 0.5), (0.0, 0.0)), c[1]);
    /// ```
    #[inline]
    pub fn value(&self, p: Vec3<R>, uv: (R, R)) -> Rgb<R> {
        match self {
            Texture::Solid(s) => s.value(p),
            Texture::Image(i) => i.value(uv),
        }
    }

    /// True when the texture reads the surface's `uv` (images), false when it reads the point (solids).
    pub fn uses_uv(&self) -> bool {
        matches!(self, Texture::Image(_))
    }

    /// An upper bound on every channel of every value (for the renderer's contribution bound).
    pub fn bound(&self) -> R {
        match self {
            Texture::Solid(s) => s
                .pattern
                .colors()
                .iter()
                .fold(R::ZERO, |m, c| m.max(c.max_channel())),
            Texture::Image(_) => R::ONE,
        }
    }
}

/// The mean of a texture value's channels, clamped to `[0, 1]`: what a texture means where it drives a
/// weight or selects a material.
#[inline]
pub fn scalar<R: Real>(c: Rgb<R>) -> R {
    ((c.r + c.g + c.b) * R::from_f64(1.0 / 3.0)).clamp_to(R::ZERO, R::ONE)
}

// Written in `f64` and fixed point beside `f32`: left out of builds without either.
#[cfg(all(test, feature = "f64", feature = "fixed"))]
mod tests {
    use super::*;

    /// A 3 x 2 linear image whose red channel holds `r` and blue `b` (green 0).
    const R: [u8; 6] = [0, 30, 90, 60, 120, 255];

    fn texels() -> [u8; 18] {
        let mut t = [0u8; 18];
        for (i, &r) in R.iter().enumerate() {
            t[3 * i] = r;
            t[3 * i + 2] = 255 - r;
        }
        t
    }

    fn tex(t: &[u8], wrap: Wrap, filter: Filter) -> ImageTexture<'_, f64> {
        ImageTexture::new(Image::new(t, 3, 2, TexelFormat::Rgb888).unwrap())
            .with_wrap(wrap, wrap)
            .with_filter(filter)
            .with_color_space(ColorSpace::Linear)
    }

    fn red(t: &ImageTexture<'_, f64>, x: f64, y: f64) -> f64 {
        let c = t.sample(x, y);
        // Blue is 1 - red everywhere: the weights sum to one.
        assert!((c.r + c.b - 1.0).abs() < 1e-12, "{c:?} at {x} {y}");
        c.r * 255.0
    }

    fn close(a: f64, b: f64) {
        assert!((a - b).abs() < 1e-9, "{a} != {b}");
    }

    #[test]
    fn bilinear_clamp_is_the_lecture_mapping() {
        let t = texels();
        let t = tex(&t, Wrap::Clamp, Filter::Bilinear);
        // Corners are the corner texels' centres.
        close(red(&t, 0.0, 0.0), 0.0);
        close(red(&t, 1.0, 0.0), 90.0);
        close(red(&t, 0.0, 1.0), 60.0);
        close(red(&t, 1.0, 1.0), 255.0);
        // Texel centres: x = i / (xres - 1).
        close(red(&t, 0.5, 0.0), 30.0);
        close(red(&t, 0.5, 1.0), 120.0);
        // Along an edge: x = 0.75 is s = 1.5, half-way between texels 1 and 2.
        close(red(&t, 0.75, 0.0), 60.0);
        close(red(&t, 0.0, 0.5), 30.0);
        // Inside: the mean of four texels, and a general point by hand:
        // x = 0.25 -> s = 0.5; y = 0.5 -> s = 0.5.
        close(red(&t, 0.25, 0.5), (0.0 + 30.0 + 60.0 + 120.0) / 4.0);
        // x = 0.6 -> s = 1.2 (ix 1, fx 0.2); y = 0.3 (iy 0, fy 0.3).
        let top = 30.0 * 0.8 + 90.0 * 0.2;
        let bottom = 120.0 * 0.8 + 255.0 * 0.2;
        close(red(&t, 0.6, 0.3), top * 0.7 + bottom * 0.3);
        // Outside [0, 1]: clamped to the edge texels.
        close(red(&t, -3.0, -1.0), 0.0);
        close(red(&t, 7.0, 0.25), 90.0 * 0.75 + 255.0 * 0.25);
        // NaN is read as 0, never a panic.
        close(red(&t, f64::NAN, 0.0), 0.0);
    }

    #[test]
    fn bilinear_repeat_wraps_without_a_seam() {
        let t = texels();
        let t = tex(&t, Wrap::Repeat, Filter::Bilinear);
        // Texel centres at x = i / xres.
        close(red(&t, 0.0, 0.0), 0.0);
        close(red(&t, 1.0 / 3.0, 0.0), 30.0);
        close(red(&t, 2.0 / 3.0, 0.0), 90.0);
        // The seam: between the last texel and the first, half-way at x = 5/6.
        close(red(&t, 5.0 / 6.0, 0.0), 45.0);
        close(red(&t, -1.0 / 6.0, 0.0), 45.0);
        close(red(&t, 1.0, 0.0), 0.0);
        close(red(&t, 3.0, 0.0), 0.0);
        // Vertically: y = 0.75 is half-way from row 1 back to row 0.
        close(red(&t, 0.0, 0.75), 30.0);
        // Continuity across x = 0 / 1: values on either side differ by O(epsilon).
        for e in [1e-3, 1e-6, 1e-9] {
            let (a, b) = (red(&t, 1.0 - e, 0.2), red(&t, 1.0 + e, 0.2));
            assert!((a - b).abs() < 1e3 * e, "{a} {b} at {e}");
            let (a, b) = (red(&t, -e, 0.2), red(&t, e, 0.2));
            assert!((a - b).abs() < 1e3 * e, "{a} {b} at {e}");
        }
    }

    #[test]
    fn nearest_takes_the_nearest_centre() {
        let t = texels();
        let c = tex(&t, Wrap::Clamp, Filter::Nearest);
        close(red(&c, 0.24, 0.0), 0.0);
        close(red(&c, 0.26, 0.0), 30.0);
        close(red(&c, 0.9, 0.9), 255.0);
        let r = tex(&t, Wrap::Repeat, Filter::Nearest);
        close(red(&r, 0.9, 0.0), 0.0); // s = 2.7 rounds to texel 3 = texel 0
        close(red(&r, 0.8, 0.0), 90.0);
    }

    #[test]
    fn srgb_is_decoded_before_filtering() {
        let t = [0u8, 0, 0, 255, 255, 255];
        let img = Image::new(&t, 2, 1, TexelFormat::Rgb888).unwrap();
        let s = ImageTexture::<f64>::new(img);
        // Half-way between black and white is linear 0.5 (the sRGB code 188), not the code 128.
        close(s.sample(0.5, 0.0).g, 0.5);
        let l = s.with_color_space(ColorSpace::Linear);
        close(l.sample(0.5, 0.0).g, 0.5);
        close(s.sample(0.0, 0.0).g, 0.0);
        // The table is IEC 61966-2-1.
        for c in 0..=255u8 {
            let x = c as f64 / 255.0;
            let exact = if x <= 0.04045 {
                x / 12.92
            } else {
                math::pow((x + 0.055) / 1.055, 2.4)
            };
            let got: f64 = srgb_to_linear(c);
            assert!(
                (got - exact).abs() <= 1e-7 * exact.max(1e-3),
                "{c}: {got} {exact}"
            );
        }
    }

    #[test]
    fn rgb565_widens_and_honours_byte_order() {
        let words: [u16; 4] = [0xF800, 0x07E0, 0x001F, 0x8410];
        let mut le = [0u8; 8];
        let mut be = [0u8; 8];
        for (i, w) in words.iter().enumerate() {
            le[2 * i..2 * i + 2].copy_from_slice(&w.to_le_bytes());
            be[2 * i..2 * i + 2].copy_from_slice(&w.to_be_bytes());
        }
        for (bytes, format) in [(&le, TexelFormat::Rgb565Le), (&be, TexelFormat::Rgb565Be)] {
            let img = Image::new(bytes, 2, 2, format).unwrap();
            assert_eq!(img.texel(0, 0), [255, 0, 0]);
            assert_eq!(img.texel(1, 0), [0, 255, 0]);
            assert_eq!(img.texel(0, 1), [0, 0, 255]);
            assert_eq!(img.texel(1, 1), [132, 130, 132]);
            assert_eq!(img.texel(2, 1), [0, 0, 0]);
        }
    }

    #[test]
    fn image_errors() {
        let t = [0u8; 12];
        assert_eq!(
            Image::new(&t, 0, 4, TexelFormat::Rgb888),
            Err(TextureError::EmptyImage)
        );
        assert_eq!(
            Image::new(&t, 3, 2, TexelFormat::Rgb888),
            Err(TextureError::SizeMismatch {
                expected: 18,
                found: 12
            })
        );
        assert!(Image::new(&t, 3, 2, TexelFormat::Rgb565Le).is_ok());
        let img = Image::new(&t, 2, 2, TexelFormat::Rgb888).unwrap();
        let it = ImageTexture::<f32>::new(img);
        assert_eq!(
            it.with_placement((0.0, 1.0), (0.0, 0.0)),
            Err(TextureError::BadScale)
        );
        assert_eq!(
            it.with_placement((1.0, 1.0), (f32::NAN, 0.0)),
            Err(TextureError::BadValue)
        );
    }

    #[test]
    fn placement_scales_and_offsets_uv() {
        let t = texels();
        let it = tex(&t, Wrap::Repeat, Filter::Bilinear)
            .with_placement((2.0, 4.0), (1.0, -1.0))
            .unwrap();
        let (x, y) = it.texture_coordinates((2.0, 1.0));
        close(x, 0.5);
        close(y, 0.5);
    }

    #[test]
    fn transform_scales_rotates_and_offsets() {
        let t = Transform::<f64>::new(
            Vec3::new(2.0, 1.0, 1.0),
            Vec3::new(0.0, 0.0, 90.0),
            Vec3::new(1.0, 2.0, 3.0),
        )
        .unwrap();
        // Texture x axis, scaled by 2, turned onto world y, then moved: world (1, 2 + 2, 3) is q = (1, 0, 0).
        let q = t.apply(Vec3::new(1.0, 4.0, 3.0));
        close(q.x, 1.0);
        close(q.y, 0.0);
        close(q.z, 0.0);
        // Rotation about x first, then y: (0, 0, 1) turned by 90 about x is (0, -1, 0), about y stays.
        let t = Transform::<f64>::new(Vec3::splat(1.0), Vec3::new(90.0, 90.0, 0.0), Vec3::ZERO)
            .unwrap();
        let q = t.apply(Vec3::new(0.0, -1.0, 0.0));
        close(q.z, 1.0);
        assert_eq!(
            Transform::<f32>::new(Vec3::new(1.0, 0.0, 1.0), Vec3::ZERO, Vec3::ZERO),
            Err(TextureError::BadScale)
        );
        assert_eq!(Transform::<f32>::default(), Transform::IDENTITY);
    }

    #[test]
    fn patterns() {
        let c = [Rgb::splat(1.0f64), Rgb::splat(0.0)];
        let at = |p: Pattern<f64>, x: f64, y: f64, z: f64| p.value(Vec3::new(x, y, z)).r;
        assert_eq!(at(Pattern::Checker(c), 0.5, 0.5, 0.5), 1.0);
        assert_eq!(at(Pattern::Checker(c), -0.5, 0.5, 0.5), 0.0);
        assert_eq!(at(Pattern::Checker(c), -0.5, -0.5, 0.5), 1.0);
        assert_eq!(at(Pattern::Stripes(c), 1.5, 7.0, -3.0), 0.0);
        assert_eq!(at(Pattern::Stripes(c), 2.5, 7.0, -3.0), 1.0);
        // Wood without turbulence: colors[0] on the rings (integer radius), colors[1] half-way.
        let wood = Pattern::Wood {
            colors: c,
            turbulence: 0.0,
        };
        close(at(wood, 3.0, 0.0, 9.0), 1.0);
        close(at(wood, 0.0, 2.5, 9.0), 0.0);
        let marble = Pattern::Marble {
            colors: c,
            turbulence: 0.0,
            octaves: 4,
        };
        close(at(marble, 2.0, 0.3, 0.3), 1.0);
        close(at(marble, 2.5, 0.3, 0.3), 0.0);
        // Noise: half-way at lattice points (noise 0).
        let n = Pattern::Noise {
            colors: c,
            octaves: 3,
        };
        close(at(n, 1.0, 2.0, 3.0), 0.5);
        assert!(Solid::new(
            Pattern::Checker([Rgb::splat(-1.0f32), Rgb::BLACK]),
            Transform::IDENTITY
        )
        .is_err());
        assert!(Solid::new(
            Pattern::Wood {
                colors: c,
                turbulence: f64::INFINITY
            },
            Transform::IDENTITY
        )
        .is_err());
        let t = Texture::solid(
            Pattern::Checker([Rgb::splat(0.5f32), Rgb::splat(2.0)]),
            Transform::IDENTITY,
        )
        .unwrap();
        assert_eq!(t.bound(), 2.0);
        assert!(!t.uses_uv());
        close(scalar(Rgb::new(0.3f64, 0.6, 0.9)), 0.6);
        assert_eq!(scalar(Rgb::splat(2.0f32)), 1.0);
    }

    #[test]
    fn triangle_uv_interpolates() {
        let t = TriangleUv {
            object: 0,
            uv: [(0.0f64, 1.0), (1.0, 1.0), (0.0, 0.0)],
        };
        assert_eq!(t.at((0.0, 0.0)), (0.0, 1.0));
        assert_eq!(t.at((1.0, 0.0)), (1.0, 1.0));
        assert_eq!(t.at((0.0, 1.0)), (0.0, 0.0));
        assert_eq!(t.at((0.5, 0.5)), (0.5, 0.5));
    }
}
