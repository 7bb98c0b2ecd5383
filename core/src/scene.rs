//! The scene: borrowed storage for objects, materials, lights and textures, plus camera and settings.

use crate::cull::{CameraFrame, PrimaryCull};
use crate::material::Material;
use crate::optics::FresnelModel;
use crate::ray::Ray;
use crate::real::{tan_f64, Real};
use crate::sample::Antialias;
use crate::setup::{self, F64x3};
use crate::shape::Shape;
use crate::texture::{Texture, TriangleUv};
use crate::vec3::{Rgb, Vec3};

/// A shape and the index of its material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Object<R> {
    /// Geometry.
    pub shape: Shape<R>,
    /// Index into [`Scene::materials`].
    pub material: u16,
}

/// A placeholder (a unit sphere at the origin with material 0), for filling storage before a parser
/// overwrites it; never meant to be rendered.
impl<R: Real> Default for Object<R> {
    fn default() -> Self {
        Self {
            shape: match Shape::sphere(Vec3::ZERO, R::ONE) {
                Ok(s) => s,
                // A unit sphere at the origin is valid in every numeric type.
                Err(_) => unreachable!(),
            },
            material: 0,
        }
    }
}

/// A point light. The default is a black light at the origin (a storage placeholder).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Light<R> {
    /// Position.
    pub position: Vec3<R>,
    /// RGB intensity (radiance units at unit distance; no fall-off, as in the lecture and NFF).
    pub intensity: Rgb<R>,
}

/// How the camera's field of view is measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FieldOfView<R> {
    /// Vertical angle in degrees, from the top edge to the bottom edge of the image; pixels are square.
    Vertical(R),
    /// NFF's convention: the angle in degrees spans the centres of the first and last pixel rows, and of the
    /// first and last columns.
    NffCenters(R),
}

/// A pinhole camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera<R> {
    /// Eye position.
    pub eye: Vec3<R>,
    /// The point at the centre of the image.
    pub look_at: Vec3<R>,
    /// Up direction (need not be perpendicular to the view direction).
    pub up: Vec3<R>,
    /// Field of view.
    pub fov: FieldOfView<R>,
}

/// Why a camera cannot produce rays.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CameraError {
    /// Eye and look-at coincide.
    NoDirection,
    /// Up is zero or parallel to the view direction.
    BadUp,
    /// The field of view is not strictly between 0 and 180 degrees.
    BadFov,
    /// Width or height is zero, or a grid has no points per pixel.
    EmptyImage,
    /// The grid of sample positions is finer than the numeric type places exactly: its numerators,
    /// twice the number of positions across the image, pass [`Real::EXACT_INTEGERS`] (Q16.16: 32767, so
    /// 16383 positions across, such as 1023 pixels of 16 samples each).
    GridTooFine {
        /// The most positions across either side that the numeric type allows.
        max_positions: u32,
    },
}

impl core::fmt::Display for CameraError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            CameraError::NoDirection => f.write_str("camera eye and look-at are the same point"),
            CameraError::BadUp => {
                f.write_str("camera up vector is zero or parallel to the view direction")
            }
            CameraError::BadFov => f.write_str("field of view must be between 0 and 180 degrees"),
            CameraError::EmptyImage => f.write_str("image width and height must be at least 1"),
            CameraError::GridTooFine { max_positions } => write!(
                f,
                "too many sample positions across the image for this numeric type: at most \
                 {max_positions} (pixels times samples per side)"
            ),
        }
    }
}

impl core::error::Error for CameraError {}

/// Which points of a grid of `n x n` cells per pixel camera rays go through (see [`Camera::grid_rays`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GridPoints {
    /// The centres of the cells: `n W x n H` positions, the pixel centres for `n = 1`.
    Centres,
    /// The corners of the cells: `(n W + 1) x (n H + 1)` positions, shared by neighbouring cells and
    /// pixels.
    Corners,
}

/// Primary-ray generator for one image size and grid of sample positions. For pixel centres
/// ([`Camera::rays`]) the direction through pixel `(x, y)` is
/// `normalize(fwd + right * (2x - (W - 1)) / dx + up * ((H - 1) - 2y) / dy)`, with `dx = W`, `dy = H` and
/// `right`, `up` scaled by the half-extent of the image plane for the vertical field of view (pixel centres
/// at `x + 0.5`), or `dx = W - 1`, `dy = H - 1` for NFF's convention (the angle spans the first and last
/// pixel centres). A grid of `n x n` cells per pixel ([`Camera::grid_rays`]) is the same formula over
/// the finer grid: cell centres are the pixel centres of an `n W x n H` image (numerator `2X - (n W - 1)`,
/// `dx = n W` or `n (W - 1)`), cell corners have numerator `2X - n W`. The integer numerators are exact in
/// every numeric type (up to [`Real::EXACT_INTEGERS`], checked at set-up) and the one division rounds
/// once, so fixed point places rays to within one unit in the last place, and the one-sample grid is
/// the pixel centres bit for bit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraRays<R> {
    eye: Vec3<R>,
    fwd: Vec3<R>,
    right: Vec3<R>,
    up: Vec3<R>,
    off_x: R,
    off_y: R,
    den_x: R,
    den_y: R,
    /// Which objects each primary ray can meet ([`PrimaryCull::NONE`] unless the renderer set it).
    cull: PrimaryCull,
}

impl<R: Real> Camera<R> {
    /// Sets up primary rays through the pixel centres of a `width x height` image.
    ///
    /// # Errors
    /// [`CameraError`] for a degenerate view or image.
    pub fn rays(&self, width: u32, height: u32) -> Result<CameraRays<R>, CameraError> {
        self.grid_rays(width, height, 1, GridPoints::Centres)
    }

    /// Sets up primary rays through the cell centres or corners of a grid of `per_pixel x per_pixel`
    /// cells in each pixel of a `width x height` image. [`CameraRays::ray`] then takes grid coordinates:
    /// `X = per_pixel * x + i` for cell `i` of pixel column `x` (centres, `X < per_pixel * width`), or for
    /// the corner `i` cells right of the pixel's left edge (corners, `X <= per_pixel * width`).
    ///
    /// # Errors
    /// [`CameraError`] for a degenerate view or image, `per_pixel` 0, or a grid too fine for `R`
    /// ([`CameraError::GridTooFine`]).
    ///
    /// # Examples
    /// ```
    /// use snell_core::{Camera, GridPoints};
    /// let camera = Camera::<f32>::default();
    /// // The centre cell of a 3 x 3 grid is the pixel centre.
    /// let fine = camera.grid_rays(8, 6, 3, GridPoints::Centres).unwrap();
    /// let pixels = camera.rays(8, 6).unwrap();
    /// assert_eq!(fine.ray(3 * 5 + 1, 3 * 2 + 1), pixels.ray(5, 2));
    /// ```
    pub fn grid_rays(
        &self,
        width: u32,
        height: u32,
        per_pixel: u32,
        points: GridPoints,
    ) -> Result<CameraRays<R>, CameraError> {
        let max_positions = R::EXACT_INTEGERS / 2;
        let fov = match self.fov {
            FieldOfView::Vertical(deg) => (false, deg.to_f64()),
            FieldOfView::NffCenters(deg) => (true, deg.to_f64()),
        };
        let view = (self.eye.to_f64(), self.look_at.to_f64(), self.up.to_f64());
        let (fwd, right, up, off, den) =
            grid_frame(view, fov, (width, height, per_pixel), points, max_positions)?;
        Ok(CameraRays {
            eye: self.eye,
            fwd: Vec3::from_f64(fwd),
            right: Vec3::from_f64(right),
            up: Vec3::from_f64(up),
            off_x: R::from_u32(off.0),
            off_y: R::from_u32(off.1),
            den_x: R::from_u32(den.0),
            den_y: R::from_u32(den.1),
            cull: PrimaryCull::NONE,
        })
    }
}

/// [`grid_frame`]'s forward, right and up vectors, offsets and denominators.
type GridFrame = (F64x3, F64x3, F64x3, (u32, u32), (u32, u32));

/// The set-up of [`Camera::grid_rays`] in `f64`, whatever the numeric type (one copy in flash): from the
/// eye, look-at point and up vector, the field of view (`true` for NFF's convention, and the angle in
/// degrees), the image size and cells per pixel side, the unit forward vector, `right` and `up` scaled to
/// the image plane's half-extents, and the grid's offsets and denominators `(x, y)`.
#[inline(never)]
fn grid_frame(
    (eye, at, up): (F64x3, F64x3, F64x3),
    (nff, deg): (bool, f64),
    (width, height, per_pixel): (u32, u32, u32),
    points: GridPoints,
    max_positions: u32,
) -> Result<GridFrame, CameraError> {
    if width == 0 || height == 0 || per_pixel == 0 {
        return Err(CameraError::EmptyImage);
    }
    // The numerators reach twice the positions across: each must be an exact integer of `R`.
    let (nw, nh) = match (width.checked_mul(per_pixel), height.checked_mul(per_pixel)) {
        (Some(nw), Some(nh)) if nw.max(nh) <= max_positions => (nw, nh),
        _ => return Err(CameraError::GridTooFine { max_positions }),
    };
    let fwd = setup::try_normalize(setup::sub(at, eye)).ok_or(CameraError::NoDirection)?;
    let right = setup::try_normalize(setup::cross(fwd, up)).ok_or(CameraError::BadUp)?;
    let up = setup::cross(right, fwd);
    let (w, h) = (width as f64, height as f64);
    if !(deg > 0.0 && deg < 180.0) {
        return Err(CameraError::BadFov);
    }
    let (sx, sy, den_x, den_y) = if nff {
        let t = tan_f64(deg.to_radians() * 0.5);
        // A single row or column looks straight ahead (numerator 0; any non-zero denominator).
        (
            t,
            t,
            (width - 1).max(1) * per_pixel,
            (height - 1).max(1) * per_pixel,
        )
    } else {
        let th = tan_f64(deg.to_radians() * 0.5);
        (th * w / h, th, nw, nh)
    };
    if !(sx.is_finite() && sy.is_finite()) {
        return Err(CameraError::BadFov);
    }
    let off = match points {
        GridPoints::Centres => (nw - 1, nh - 1),
        GridPoints::Corners => (nw, nh),
    };
    Ok((
        fwd,
        setup::scale(right, sx),
        setup::scale(up, sy),
        off,
        (den_x, den_y),
    ))
}

impl<R: Real> CameraRays<R> {
    /// The primary-ray culling these rays carry ([`PrimaryCull::NONE`] from [`Camera::grid_rays`];
    /// [`Renderer::camera_rays`](crate::Renderer::camera_rays) sets it for its scene).
    #[inline]
    pub fn cull(&self) -> &PrimaryCull {
        &self.cull
    }

    /// These rays with `cull`.
    #[inline]
    pub(crate) fn with_cull(mut self, cull: PrimaryCull) -> Self {
        self.cull = cull;
        self
    }

    /// The camera in `f64`: eye, forward (unit), right and up (scaled to the image plane's half-extents),
    /// and the offsets and denominators of the grid positions, `(x, y)`.
    pub(crate) fn frame(&self) -> CameraFrame {
        (
            self.eye.to_f64(),
            self.fwd.to_f64(),
            self.right.to_f64(),
            self.up.to_f64(),
            (self.off_x.to_f64(), self.off_y.to_f64()),
            (self.den_x.to_f64(), self.den_y.to_f64()),
        )
    }

    /// The primary ray through grid position `(x, y)`, `y = 0` at the top: the centre of pixel `(x, y)`
    /// for [`Camera::rays`], a cell centre or corner for [`Camera::grid_rays`].
    #[inline]
    pub fn ray(&self, x: u32, y: u32) -> Ray<R> {
        self.row(y).ray(x)
    }

    /// The rays of grid row `y`, whose vertical coordinate is then formed once for the whole row (a
    /// division: a software routine on the devices). `rays.row(y).ray(x)` is `rays.ray(x, y)`, bit for bit.
    #[inline]
    pub fn row(&self, y: u32) -> RowRays<'_, R> {
        RowRays {
            rays: self,
            v: (self.off_y - R::from_u32(2 * y)) / self.den_y,
        }
    }
}

/// One row of [`CameraRays`] ([`CameraRays::row`]).
#[derive(Clone, Copy, Debug)]
pub struct RowRays<'c, R> {
    rays: &'c CameraRays<R>,
    v: R,
}

impl<R: Real> RowRays<'_, R> {
    /// The primary ray through grid position `(x, y)` of this row `y`.
    #[inline]
    pub fn ray(&self, x: u32) -> Ray<R> {
        let c = self.rays;
        let u = (R::from_u32(2 * x) - c.off_x) / c.den_x;
        let d = c.fwd + c.right * u + c.up * self.v;
        Ray::new(c.eye, d.normalize())
    }
}

/// A sky: radiance that depends on the direction of a ray that hits nothing, added to
/// [`Scene::background`]: `color * (1 - d . up)^exponent` for a unit direction `d` (so `(0, 0, 0)` at
/// the zenith, `color` at the horizon and up to `2^exponent * color` straight down). Heckbert's business
/// card has `(0.7, 0.2, 0.5) (1 - d_z)^4` over a base of `(0.1, 0, 0.3)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sky<R> {
    color: Rgb<R>,
    up: Vec3<R>,
    exponent: u8,
}

impl<R: Real> Sky<R> {
    /// The largest exponent: `2^16` times the colour straight down is as far as the base `1 - d . up`
    /// in `[0, 2]` should be raised (Q16.16 fixed point saturates above 32767).
    pub const MAX_EXPONENT: u8 = 16;

    /// A sky of `color` with the zenith along `up` (normalised here).
    ///
    /// # Errors
    /// [`SkyError`] when `color` is negative or not finite, `up` is zero or not finite, or `exponent`
    /// exceeds [`Sky::MAX_EXPONENT`].
    pub fn new(color: Rgb<R>, up: Vec3<R>, exponent: u8) -> Result<Self, SkyError> {
        let colour_ok =
            color.is_finite() && color.r >= R::ZERO && color.g >= R::ZERO && color.b >= R::ZERO;
        if !colour_ok {
            return Err(SkyError::BadColor);
        }
        if exponent > Self::MAX_EXPONENT {
            return Err(SkyError::BadExponent);
        }
        if !up.is_finite() {
            return Err(SkyError::BadUp);
        }
        let up = up.try_normalize().ok_or(SkyError::BadUp)?;
        Ok(Self {
            color,
            up,
            exponent,
        })
    }

    /// The colour at the horizon.
    pub fn color(&self) -> Rgb<R> {
        self.color
    }

    /// The unit direction of the zenith.
    pub fn up(&self) -> Vec3<R> {
        self.up
    }

    /// The exponent.
    pub fn exponent(&self) -> u8 {
        self.exponent
    }

    /// The sky's radiance in unit direction `d` (not counting the background it is added to); never
    /// negative.
    #[inline]
    pub fn radiance(&self, d: Vec3<R>) -> Rgb<R> {
        // `1 - d . up` is in [0, 2] for unit vectors; clamped so that rounding cannot make it negative
        // (an odd exponent would then give negative light).
        let base = (R::ONE - d.dot(self.up)).clamp_to(R::ZERO, R::TWO);
        self.color * powi(base, u32::from(self.exponent))
    }

    /// The largest radiance of any direction: `2^exponent` times the brightest channel.
    pub fn bound(&self) -> R {
        self.color.max_channel() * powi(R::TWO, u32::from(self.exponent))
    }
}

/// Why a [`Sky`] cannot be made.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SkyError {
    /// The colour is negative or not finite.
    BadColor,
    /// The up direction is zero or not finite.
    BadUp,
    /// The exponent exceeds [`Sky::MAX_EXPONENT`].
    BadExponent,
}

impl core::fmt::Display for SkyError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            SkyError::BadColor => "sky colour must be finite and not negative",
            SkyError::BadUp => "sky up direction must be finite and not zero",
            SkyError::BadExponent => "sky exponent must be 0 to 16",
        })
    }
}

impl core::error::Error for SkyError {}

/// `x^n` by repeated squaring (exact for small powers of two, and in fixed point more accurate than
/// `powf`).
#[inline]
pub(crate) fn powi<R: Real>(x: R, n: u32) -> R {
    let mut n = n;
    let mut base = x;
    let mut acc = R::ONE;
    while n > 0 {
        if n & 1 == 1 {
            acc *= base;
        }
        n >>= 1;
        if n > 0 {
            base *= base;
        }
    }
    acc
}

/// Render settings that belong to a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings<R> {
    /// Largest number of bounces (reflections and refractions) after the primary ray.
    pub max_depth: u8,
    /// A branch whose largest possible contribution to the pixel is at most this is not traced
    /// (`1/255` suits 8-bit output; 0 disables pruning but for branches that carry nothing).
    pub min_contribution: R,
    /// Fresnel model at dielectric interfaces.
    pub fresnel: FresnelModel,
    /// How pixels are sampled (default: one ray through the centre); see [`crate::Sampler`].
    pub antialias: Antialias<R>,
}

impl<R: Real> Default for RenderSettings<R> {
    fn default() -> Self {
        Self {
            max_depth: 8,
            min_contribution: R::from_f64(1.0 / 255.0),
            fresnel: FresnelModel::Exact,
            antialias: Antialias::ONE_SAMPLE,
        }
    }
}

/// A scene over borrowed storage. The core never allocates: the host lends `Vec` slices, firmware lends
/// static arrays.
#[derive(Clone, Copy, Debug)]
pub struct Scene<'a, R> {
    /// The camera.
    pub camera: Camera<R>,
    /// Radiance of rays that hit nothing (the whole of it when [`Scene::sky`] is `None`).
    pub background: Rgb<R>,
    /// A direction-dependent sky added to [`Scene::background`] (`None` from [`Scene::new`]: a constant
    /// background costs one branch per miss).
    pub sky: Option<Sky<R>>,
    /// Ambient light, scaled by each Lambert lobe's `ka`.
    pub ambient: Rgb<R>,
    /// Index of refraction of the medium the camera and everything else sit in.
    pub outside_ior: R,
    /// Geometry.
    pub objects: &'a [Object<R>],
    /// Materials, indexed by [`Object::material`].
    pub materials: &'a [Material<R>],
    /// Point lights.
    pub lights: &'a [Light<R>],
    /// Textures, indexed by the materials' [`crate::TextureBinding`]s and [`crate::Select`]ions (empty
    /// from [`Scene::new`]).
    pub textures: &'a [Texture<'a, R>],
    /// Per-vertex `uv` of triangle objects, sorted by object index (empty from [`Scene::new`]: triangles
    /// then have their barycentric coordinates as `uv`).
    pub triangle_uvs: &'a [TriangleUv<R>],
    /// Render settings.
    pub settings: RenderSettings<R>,
}

/// Default camera: at `(0, 0, 5)` looking at the origin, 45 degrees vertical.
impl<R: Real> Default for Camera<R> {
    fn default() -> Self {
        Self {
            eye: Vec3::new(R::ZERO, R::ZERO, R::from_f64(5.0)),
            look_at: Vec3::ZERO,
            up: Vec3::new(R::ZERO, R::ONE, R::ZERO),
            fov: FieldOfView::Vertical(R::from_f64(45.0)),
        }
    }
}

impl<'a, R: Real> Scene<'a, R> {
    /// A scene of the given storage with default camera and settings, black background, no sky, no ambient
    /// light, no textures.
    pub fn new(
        objects: &'a [Object<R>],
        materials: &'a [Material<R>],
        lights: &'a [Light<R>],
    ) -> Self {
        Self {
            camera: Camera::default(),
            background: Rgb::BLACK,
            sky: None,
            ambient: Rgb::BLACK,
            outside_ior: R::ONE,
            objects,
            materials,
            lights,
            textures: &[],
            triangle_uvs: &[],
            settings: RenderSettings::default(),
        }
    }
}

// Written in `f64` and fixed point beside `f32`: left out of builds without either.
#[cfg(all(test, feature = "f64", feature = "fixed"))]
mod tests {
    use super::*;

    #[test]
    fn sky_gradient_from_zenith_to_nadir() {
        let sky = Sky::new(Rgb::new(0.7, 0.2, 0.5), Vec3::new(0.0, 0.0, 3.0), 4).unwrap();
        assert_eq!(sky.up(), Vec3::new(0.0, 0.0, 1.0));
        assert_eq!(sky.radiance(Vec3::new(0.0, 0.0, 1.0)), Rgb::BLACK);
        assert_eq!(
            sky.radiance(Vec3::new(0.0, 1.0, 0.0)),
            Rgb::new(0.7, 0.2, 0.5)
        );
        assert_eq!(
            sky.radiance(Vec3::new(0.0, 0.0, -1.0)),
            Rgb::new(11.2, 3.2, 8.0)
        );
        assert_eq!(sky.bound(), 0.7 * 16.0);
        // Rounding beyond the zenith cannot make an odd power negative.
        let odd = Sky::new(Rgb::splat(1.0f32), Vec3::new(0.0, 0.0, 1.0), 3).unwrap();
        let d = Vec3::new(0.0, 0.0, 1.0f32.next_up());
        assert_eq!(odd.radiance(d), Rgb::BLACK);
    }

    #[test]
    fn sky_refuses_bad_values() {
        let up = Vec3::new(0.0, 1.0, 0.0);
        assert_eq!(
            Sky::new(Rgb::new(-0.1, 0.0, 0.0), up, 1),
            Err(SkyError::BadColor)
        );
        assert_eq!(
            Sky::new(Rgb::new(f64::NAN, 0.0, 0.0), up, 1),
            Err(SkyError::BadColor)
        );
        assert_eq!(
            Sky::new(Rgb::splat(1.0), Vec3::ZERO, 1),
            Err(SkyError::BadUp)
        );
        assert_eq!(
            Sky::new(Rgb::splat(1.0), Vec3::new(f64::INFINITY, 0.0, 0.0), 1),
            Err(SkyError::BadUp)
        );
        assert_eq!(
            Sky::new(Rgb::splat(1.0), up, 17),
            Err(SkyError::BadExponent)
        );
        assert!(Sky::new(Rgb::splat(1.0), up, 16).is_ok());
    }

    #[test]
    fn powi_is_repeated_multiplication() {
        for n in 0..20u32 {
            assert_eq!(powi(1.5f64, n), 1.5f64.powi(n as i32), "n = {n}");
        }
    }
}
