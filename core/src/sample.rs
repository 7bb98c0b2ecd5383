//! Antialiasing: more than one camera ray per pixel, averaged, at positions that follow from the pixel
//! coordinates alone, so an image is the same at any thread count, on every run, and in every numeric
//! type up to rounding.
//!
//! - **Stratified** ([`Antialias::Stratified`]): `side x side` rays through the cell centres of a regular
//!   grid in each pixel, averaged with equal weights (a box filter). One sample is the pixel centre: bit
//!   for bit the one-ray render of [`Renderer::render_span`].
//! - **Adaptive** ([`Antialias::Adaptive`]), after Whitted (1980): rays through the pixel corners first,
//!   each shared by the pixels that meet there. A square whose four corner samples do not differ by
//!   more than the contrast counts with its area times the mean of its corners `T`. One whose corners
//!   differ gets a ray through its centre `M`: if `M` does not differ from `T`, the colour is linear
//!   across the square and it counts with `(T + 2M) / 3` (exact for quadratic variation); otherwise it
//!   is split into four, with the four edge midpoints, down to `depth` levels. A square of the finest
//!   level whose corners differ gets its centre too and counts with `(T + M) / 2`, which halves the mean
//!   error that the corners alone make at a straight edge across it (from a quarter of the square to
//!   an eighth), for one ray where a further level would take five.
//!
//!   Whitted splits wherever the corners differ, which on smooth shading is every pixel of a lit
//!   surface (its corners differ by more than an 8-bit step wherever the gradient is steeper than one
//!   step per pixel) although the corners' mean is right there: the centre test splits only where the
//!   colour is not linear across the square (edges, shadows, textures, reflections). A flat region
//!   costs one ray per pixel, a smooth one two. Detail smaller than a square that touches none of its
//!   corners is missed, as in Whitted's scheme.
//!
//! [`Sampler::render_span`] renders a span of a row. Adaptive sampling keeps its samples in scratch
//! storage the caller lends, one row of corners and the grid of one pixel ([`Sampler::scratch_len`]),
//! with a [`SpanState`] that says what the scratch holds: a span that continues where the previous one
//! stopped (left to right, row after row) reuses the corners, any other span traces its own. Every sample
//! is a pure function of its grid position and every decision a pure function of samples, so the image
//! does not depend on the order or the split of the spans; only the number of rays does.
//!
//! All arithmetic on a pixel's samples is averaging: the sums are formed in `f64`, which holds every
//! sample of every numeric type exactly, and rounded to the numeric type once.

use crate::feature::ANTIALIAS;
use crate::real::Real;
use crate::scene::{CameraRays, GridPoints};
use crate::trace::{Renderer, SceneError, Stats, TraceScratch};
use crate::vec3::Rgb;

/// The most samples per pixel: a stratified grid of 16 x 16, or adaptive subdivision into 16 x 16 squares
/// ([`MAX_ADAPTIVE_DEPTH`]). It bounds the work of a pixel at 256 (stratified) or 545 (adaptive: 289
/// corners and 256 centres) times that of one ray, and keeps the grids exact in fixed point for images
/// up to 1023 pixels across.
pub const MAX_SAMPLES: u32 = 256;

/// The deepest adaptive subdivision: 4 levels, squares of 1/16 of a pixel side.
pub const MAX_ADAPTIVE_DEPTH: u8 = 4;

/// The default contrast of adaptive sampling: one step of 8-bit output.
pub const DEFAULT_CONTRAST: f64 = 1.0 / 255.0;

/// Grid points per side of a pixel at the deepest subdivision.
const GRID: usize = (1 << MAX_ADAPTIVE_DEPTH) + 1;

/// Squares pending in a depth-first subdivision: each level pops one and pushes four.
const STACK: usize = 3 * MAX_ADAPTIVE_DEPTH as usize + 1;

/// How a pixel is sampled.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Antialias<R> {
    /// `side x side` rays through the centres of a grid of equal cells in the pixel, averaged; `side` 1
    /// (the default) is one ray through the pixel centre.
    Stratified {
        /// Cells per side of the pixel, 1 to 16.
        side: u8,
    },
    /// Whitted's adaptive supersampling: corners first, a square split in four where its corner samples
    /// differ by more than `contrast` and its centre differs from their mean by more than `contrast`, to
    /// at most `depth` levels (squares of `2^-depth` of the pixel side), the finest squares with edges
    /// sampled at their centres too; see the [module](self).
    Adaptive {
        /// Levels of subdivision, 0 to [`MAX_ADAPTIVE_DEPTH`] (0: the mean of the four corners).
        depth: u8,
        /// Two samples differ when a channel, clamped to `[0, 1]` and encoded with the square root
        /// (gamma 2, a cheap stand-in for the sRGB transfer of the output: within a factor of 0.7 to
        /// 1.4 of its slope above black, steeper near black), differs by more than this. One step of the
        /// output: 1/255 ([`DEFAULT_CONTRAST`]) for 8 bits.
        contrast: R,
    },
}

impl<R: Real> Default for Antialias<R> {
    fn default() -> Self {
        Self::ONE_SAMPLE
    }
}

/// Why a sampling setting is refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AntialiasError {
    /// Zero samples per pixel.
    NoSamples,
    /// More than [`MAX_SAMPLES`] samples per pixel (the count asked for, saturated).
    TooManySamples(u32),
    /// Stratified sampling takes a square number of samples (a grid of `side x side`).
    NotSquare(u32),
    /// Adaptive sampling subdivides a pixel into a power of 4 squares.
    NotPowerOfFour(u32),
    /// The contrast is negative or not finite.
    BadContrast,
    /// More than one sample per pixel, in a build without snell-core's `antialias` feature.
    Disabled,
}

impl core::fmt::Display for AntialiasError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            AntialiasError::NoSamples => f.write_str("a pixel needs at least 1 sample"),
            AntialiasError::TooManySamples(n) => write!(
                f,
                "at most {MAX_SAMPLES} samples per pixel (16 x 16), found {n}"
            ),
            AntialiasError::NotSquare(n) => write!(
                f,
                "stratified sampling takes a square number of samples per pixel (1, 4, 9, 16, ..., \
                 256), found {n}"
            ),
            AntialiasError::NotPowerOfFour(n) => write!(
                f,
                "adaptive sampling subdivides a pixel into 1, 4, 16, 64 or 256 squares, found {n}"
            ),
            AntialiasError::BadContrast => {
                f.write_str("the contrast must be finite and not negative")
            }
            AntialiasError::Disabled => f.write_str(
                "more than one sample per pixel needs snell-core's `antialias` feature, which this \
                 build leaves out",
            ),
        }
    }
}

impl core::error::Error for AntialiasError {}

fn check_count(samples: u32) -> Result<(), AntialiasError> {
    match samples {
        0 => Err(AntialiasError::NoSamples),
        n if n > MAX_SAMPLES => Err(AntialiasError::TooManySamples(n)),
        _ => Ok(()),
    }
}

impl<R: Real> Antialias<R> {
    /// One ray through the pixel centre.
    pub const ONE_SAMPLE: Self = Antialias::Stratified { side: 1 };

    /// Stratified sampling with `samples` rays per pixel, a square number from 1 to [`MAX_SAMPLES`].
    ///
    /// # Errors
    /// [`AntialiasError`] for 0, too many, or a count that is not a square; [`AntialiasError::Disabled`]
    /// for more than one without the `antialias` feature.
    ///
    /// # Examples
    /// ```
    /// # #[cfg(feature = "antialias")] {
    /// use snell_core::{Antialias, AntialiasError};
    /// assert_eq!(Antialias::<f32>::stratified(16), Ok(Antialias::Stratified { side: 4 }));
    /// assert_eq!(Antialias::<f32>::stratified(8), Err(AntialiasError::NotSquare(8)));
    /// # }
    /// ```
    pub fn stratified(samples: u32) -> Result<Self, AntialiasError> {
        check_count(samples)?;
        let side = samples.isqrt();
        if side * side != samples {
            return Err(AntialiasError::NotSquare(samples));
        }
        let a = Antialias::Stratified { side: side as u8 };
        a.check()?;
        Ok(a)
    }

    /// Adaptive sampling into at most `samples` squares per pixel, a power of 4 from 1 to
    /// [`MAX_SAMPLES`] (so `depth = log4 samples`), splitting where samples differ by more than
    /// `contrast`.
    ///
    /// # Errors
    /// [`AntialiasError`] for 0, too many, a count that is not a power of 4, or a bad contrast;
    /// [`AntialiasError::Disabled`] without the `antialias` feature.
    ///
    /// # Examples
    /// ```
    /// # #[cfg(feature = "antialias")] {
    /// use snell_core::Antialias;
    /// let a = Antialias::<f32>::adaptive(16, 1.0 / 255.0).unwrap();
    /// assert_eq!(a, Antialias::Adaptive { depth: 2, contrast: 1.0 / 255.0 });
    /// assert_eq!(a.samples(), 16);
    /// # }
    /// ```
    pub fn adaptive(samples: u32, contrast: R) -> Result<Self, AntialiasError> {
        check_count(samples)?;
        if !samples.is_power_of_two() || !samples.trailing_zeros().is_multiple_of(2) {
            return Err(AntialiasError::NotPowerOfFour(samples));
        }
        let a = Antialias::Adaptive {
            depth: (samples.trailing_zeros() / 2) as u8,
            contrast,
        };
        a.check()?;
        Ok(a)
    }

    /// Samples per pixel: `side^2` for stratified sampling; for adaptive sampling the squares of the
    /// finest subdivision, `4^depth` (a pixel split everywhere takes `(2^depth + 1)^2` corners, less
    /// those shared with its neighbours, and up to `4^depth` centres). Saturates at `u32::MAX`.
    pub fn samples(&self) -> u32 {
        match *self {
            Antialias::Stratified { side } => side as u32 * side as u32,
            Antialias::Adaptive { depth, .. } => 1u32
                .checked_shl(2 * depth as u32)
                .filter(|&n| n != 0)
                .unwrap_or(u32::MAX),
        }
    }

    /// The grid the samples lie on: cells per pixel side, and whether rays go through the cell centres
    /// (stratified) or corners (adaptive); see [`crate::Camera::grid_rays`].
    pub fn grid(&self) -> (u32, GridPoints) {
        match *self {
            Antialias::Stratified { side } => (side as u32, GridPoints::Centres),
            Antialias::Adaptive { depth, .. } => (
                1u32.checked_shl(depth as u32).unwrap_or(0),
                GridPoints::Corners,
            ),
        }
    }

    /// True for the one-ray-per-pixel setting.
    pub fn is_one_sample(&self) -> bool {
        *self == Self::ONE_SAMPLE
    }

    /// Checks the ranges: at least 1 and at most [`MAX_SAMPLES`] samples, a finite, non-negative contrast;
    /// and, in a build without the `antialias` feature, one sample.
    ///
    /// # Errors
    /// [`AntialiasError`] naming what is out of range, or [`AntialiasError::Disabled`].
    pub fn check(&self) -> Result<(), AntialiasError> {
        match *self {
            Antialias::Stratified { side: 0 } => return Err(AntialiasError::NoSamples),
            Antialias::Adaptive { contrast, .. }
                if !(contrast.is_finite() && contrast >= R::ZERO) =>
            {
                return Err(AntialiasError::BadContrast)
            }
            _ => check_count(self.samples())?,
        }
        if !ANTIALIAS && !self.is_one_sample() {
            return Err(AntialiasError::Disabled);
        }
        Ok(())
    }
}

/// Why [`Sampler::render_span`] did nothing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpanError {
    /// The span does not lie within the image.
    Outside,
    /// The scratch is shorter than [`Sampler::scratch_len`].
    Scratch {
        /// Pixels it must hold.
        needed: usize,
    },
}

impl core::fmt::Display for SpanError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SpanError::Outside => f.write_str("the span lies outside the image"),
            SpanError::Scratch { needed } => {
                write!(
                    f,
                    "the sampler's scratch must hold at least {needed} pixels"
                )
            }
        }
    }
}

impl core::error::Error for SpanError {}

/// What a sampler's scratch holds between spans (adaptive sampling; other modes keep no state). Start
/// with [`SpanState::new`], and pass the same state and scratch to every span of one image: a state that
/// does not describe its scratch gives a wrong image. A new state with any scratch is always right.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SpanState {
    /// The fields below describe the scratch.
    active: bool,
    /// The pixel row being rendered.
    y: u32,
    /// The row of corners holds the bottom corners (corner row `y + 1`) of columns `first..x`.
    first: u32,
    /// The next pixel, whose left column of grid samples is carried in the grid.
    x: u32,
    /// The row of corners holds the top corners (corner row `y`) of columns `x..top_end`.
    top_end: u32,
    /// Bit `j` of `valid[i]`: the pixel grid holds the sample of column `i`, row `j`.
    valid: [u32; GRID],
}

impl SpanState {
    /// A state that claims nothing about the scratch.
    pub const fn new() -> Self {
        Self {
            active: false,
            y: 0,
            first: 0,
            x: 0,
            top_end: 0,
            valid: [0; GRID],
        }
    }
}

impl Default for SpanState {
    fn default() -> Self {
        Self::new()
    }
}

/// Renders pixels with a [`Antialias`] setting: one image size, the camera rays of its sample grid.
#[derive(Clone, Copy, Debug)]
pub struct Sampler<'r, 's, 'a, R, const RAYS: usize = 16, const MEDIA: usize = 8> {
    renderer: &'r Renderer<'s, 'a, R, RAYS, MEDIA>,
    rays: CameraRays<R>,
    /// Adaptive sampling: rays through the centres of the finest squares (the cells of the corner
    /// grid); the same as `rays` for stratified sampling.
    centres: CameraRays<R>,
    width: u32,
    height: u32,
    antialias: Antialias<R>,
    /// `contrast^2`: corner samples whose clamped channels differ by at most this cannot differ by more
    /// than `contrast` after the square root (`sqrt a - sqrt b <= sqrt(a - b)`), so the roots are skipped.
    contrast_sq: R,
}

impl<'s, 'a, R: Real, const RAYS: usize, const MEDIA: usize> Renderer<'s, 'a, R, RAYS, MEDIA> {
    /// A sampler for a `width x height` image with the scene's own [`Antialias`] setting.
    ///
    /// # Errors
    /// As for [`Sampler::new`].
    pub fn sampler(
        &self,
        width: u32,
        height: u32,
    ) -> Result<Sampler<'_, 's, 'a, R, RAYS, MEDIA>, SceneError> {
        Sampler::new(self, width, height, self.scene().settings.antialias)
    }
}

impl<'r, 's, 'a, R: Real, const RAYS: usize, const MEDIA: usize>
    Sampler<'r, 's, 'a, R, RAYS, MEDIA>
{
    /// A sampler for a `width x height` image.
    ///
    /// # Errors
    /// [`SceneError::Antialias`] for a setting out of range; [`SceneError::Camera`] for a degenerate
    /// camera or image, or a sample grid too fine for `R` ([`crate::CameraError::GridTooFine`]).
    pub fn new(
        renderer: &'r Renderer<'s, 'a, R, RAYS, MEDIA>,
        width: u32,
        height: u32,
        antialias: Antialias<R>,
    ) -> Result<Self, SceneError> {
        antialias.check().map_err(SceneError::Antialias)?;
        let (per_pixel, points) = antialias.grid();
        let contrast = match antialias {
            Antialias::Adaptive { contrast, .. } => contrast,
            Antialias::Stratified { .. } => R::ZERO,
        };
        let camera = &renderer.scene().camera;
        let rays = camera
            .grid_rays(width, height, per_pixel, points)
            .map_err(SceneError::Camera)?;
        let rays = renderer.with_cull(rays);
        let centres = if ANTIALIAS {
            let centres = camera
                .grid_rays(width, height, per_pixel, GridPoints::Centres)
                .map_err(SceneError::Camera)?;
            renderer.with_cull(centres)
        } else {
            rays
        };
        Ok(Self {
            renderer,
            rays,
            centres,
            width,
            height,
            antialias,
            contrast_sq: contrast * contrast,
        })
    }

    /// The setting.
    pub fn antialias(&self) -> Antialias<R> {
        self.antialias
    }

    /// The renderer.
    pub fn renderer(&self) -> &'r Renderer<'s, 'a, R, RAYS, MEDIA> {
        self.renderer
    }

    /// Pixels of scratch [`Sampler::render_span`] needs: for adaptive sampling one row of corners
    /// (`width + 1`) and the grid of one pixel (`(2^depth + 1)^2`); 0 otherwise.
    pub fn scratch_len(&self) -> usize {
        if !ANTIALIAS {
            return 0;
        }
        match self.antialias {
            Antialias::Adaptive { depth, .. } => {
                let g = (1usize << depth) + 1;
                self.width as usize + 1 + g * g
            }
            Antialias::Stratified { .. } => 0,
        }
    }

    /// Renders pixels `x0..x0 + out.len()` of row `y`. `scratch` (at least [`Sampler::scratch_len`]
    /// pixels) and `state` carry adaptive sampling's corners from one span to the next; see
    /// [`SpanState`]. Adds the rays to `stats` and counts the pixels.
    ///
    /// # Errors
    /// [`SpanError`] when the span leaves the image or the scratch is too short; nothing is rendered.
    pub fn render_span(
        &self,
        x0: u32,
        y: u32,
        out: &mut [Rgb<R>],
        scratch: &mut [Rgb<R>],
        state: &mut SpanState,
        stats: &mut Stats,
    ) -> Result<(), SpanError> {
        if y >= self.height || x0 as u64 + out.len() as u64 > self.width as u64 {
            return Err(SpanError::Outside);
        }
        let needed = self.scratch_len();
        if scratch.len() < needed {
            return Err(SpanError::Scratch { needed });
        }
        self.fill(x0, y, out, &mut scratch[..needed], state, stats);
        Ok(())
    }

    /// [`Sampler::render_span`] on checked arguments.
    pub(crate) fn fill(
        &self,
        x0: u32,
        y: u32,
        out: &mut [Rgb<R>],
        scratch: &mut [Rgb<R>],
        state: &mut SpanState,
        stats: &mut Stats,
    ) {
        if !ANTIALIAS {
            // `Sampler::new` refused every other setting: only this branch is compiled in.
            return self.renderer.render_span(&self.rays, x0, y, out, stats);
        }
        match self.antialias {
            Antialias::Stratified { side: 1 } => {
                self.renderer.render_span(&self.rays, x0, y, out, stats)
            }
            Antialias::Stratified { side } => {
                let mut ts = TraceScratch::new();
                for (i, px) in out.iter_mut().enumerate() {
                    *px = self.stratified(x0 + i as u32, y, side as u32, stats, &mut ts);
                    stats.pixels += 1;
                }
            }
            Antialias::Adaptive { depth, contrast } => {
                let mut ts = TraceScratch::new();
                self.adaptive_span(x0, y, out, scratch, state, depth, contrast, stats, &mut ts)
            }
        }
    }

    /// The sample at grid point `(x, y)`; `ts` is the span's (see [`TraceScratch`]).
    #[inline]
    fn trace(&self, x: u32, y: u32, stats: &mut Stats, ts: &mut TraceScratch<R>) -> Rgb<R> {
        let mask = self.renderer.cull_at(&self.rays, x, y, stats);
        self.renderer
            .trace_in_span(self.rays.ray(x, y), stats, ts, mask)
    }

    /// The mean of the `side x side` cell centres of pixel `(x, y)`.
    fn stratified(
        &self,
        x: u32,
        y: u32,
        side: u32,
        stats: &mut Stats,
        ts: &mut TraceScratch<R>,
    ) -> Rgb<R> {
        let mut sum = [0f64; 3];
        for j in 0..side {
            for i in 0..side {
                add(
                    &mut sum,
                    self.trace(side * x + i, side * y + j, stats, ts),
                    1.0,
                );
            }
        }
        let n = (side * side) as f64;
        Rgb::from_f64([sum[0] / n, sum[1] / n, sum[2] / n])
    }

    #[allow(clippy::too_many_arguments)]
    fn adaptive_span(
        &self,
        x0: u32,
        y: u32,
        out: &mut [Rgb<R>],
        scratch: &mut [Rgb<R>],
        state: &mut SpanState,
        depth: u8,
        contrast: R,
        stats: &mut Stats,
        ts: &mut TraceScratch<R>,
    ) {
        let m = 1u32 << depth;
        let last = m as usize;
        let width = self.width;
        let (row, cells) = scratch.split_at_mut(width as usize + 1);
        if !(state.active && state.y == y && state.x == x0) {
            *state = SpanState {
                active: true,
                y,
                first: x0,
                x: x0,
                top_end: x0,
                valid: [0; GRID],
            };
        }
        for px in out.iter_mut() {
            let x = state.x;
            let (cx, cy) = (m * x, m * y);
            let mut grid = PixelGrid {
                cells: &mut *cells,
                valid: &mut state.valid,
                g: last + 1,
            };
            if !grid.has(0, 0) {
                let tl = if x < state.top_end {
                    row[x as usize]
                } else {
                    self.trace(cx, cy, stats, ts)
                };
                grid.set(0, 0, tl);
            }
            if !grid.has(0, last) {
                grid.set(0, last, self.trace(cx, cy + m, stats, ts));
            }
            let right = x as usize + 1;
            let tr = if x + 1 < state.top_end {
                row[right]
            } else {
                let c = self.trace(cx + m, cy, stats, ts);
                row[right] = c;
                state.top_end = x + 2;
                c
            };
            grid.set(last, 0, tr);
            grid.set(last, last, self.trace(cx + m, cy + m, stats, ts));
            *px = self.subdivide(&mut grid, cx, cy, depth, contrast, stats, ts);
            stats.pixels += 1;
            row[x as usize] = grid.get(0, last);
            grid.carry();
            state.x = x + 1;
        }
        if !out.is_empty() && state.x == width {
            // The last bottom corner, carried in the grid's left column.
            row[width as usize] = cells[last];
            if state.first == 0 {
                // Every bottom corner is in the row: the top corners of the next row.
                state.y = y + 1;
                state.x = 0;
                state.top_end = width + 1;
                state.valid = [0; GRID];
            } else {
                state.active = false;
            }
        }
    }

    /// The value of the pixel whose grid holds its four corners: Whitted's subdivision with the centre
    /// test, depth first.
    #[allow(clippy::too_many_arguments)]
    fn subdivide(
        &self,
        grid: &mut PixelGrid<'_, R>,
        cx: u32,
        cy: u32,
        depth: u8,
        contrast: R,
        stats: &mut Stats,
        ts: &mut TraceScratch<R>,
    ) -> Rgb<R> {
        let m = 1usize << depth;
        // (column, row, level) of the squares still to look at.
        let mut stack = [(0usize, 0usize, 0u8); STACK];
        let mut len = 1;
        let mut sum = [0f64; 3];
        while len > 0 {
            len -= 1;
            let (i, j, level) = stack[len];
            let s = m >> level;
            let c = [
                grid.get(i, j),
                grid.get(i + s, j),
                grid.get(i, j + s),
                grid.get(i + s, j + s),
            ];
            // The area of the square, 4^-level of the pixel, shared by its four corners.
            let w = 0.25 / (1u32 << (2 * level)) as f64;
            if !self.differ(&c, contrast) {
                // Flat: the mean of the corners times the area.
                for v in c {
                    add(&mut sum, v, w);
                }
                continue;
            }
            if level == depth {
                // The finest square, and an edge (or other detail) in it: its centre too, and
                // (T + M) / 2, which halves the mean error of a straight edge across the square that
                // the corners alone make (from a quarter of the square to an eighth).
                let (gx, gy) = (cx + i as u32, cy + j as u32);
                let mask = self.renderer.cull_at(&self.centres, gx, gy, stats);
                let centre = self
                    .renderer
                    .trace_in_span(self.centres.ray(gx, gy), stats, ts, mask);
                for v in c {
                    add(&mut sum, v, w / 2.0);
                }
                add(&mut sum, centre, 2.0 * w);
                continue;
            }
            let h = s / 2;
            let centre = self.sample(grid, cx, cy, i + h, j + h, stats, ts);
            let mean = (c[0] + c[1] + c[2] + c[3]) * (R::HALF * R::HALF);
            if !self.differ(&[mean, centre], contrast) {
                // Linear across the square: the corners' mean is right, and with the centre
                // (T + 2M) / 3 is right for quadratic variation too (corners w / 3 each, the centre
                // 8 w / 3: together the area, 4 w).
                for v in c {
                    add(&mut sum, v, w / 3.0);
                }
                add(&mut sum, centre, 8.0 * w / 3.0);
                continue;
            }
            for (a, b) in [(i + h, j), (i, j + h), (i + s, j + h), (i + h, j + s)] {
                self.sample(grid, cx, cy, a, b, stats, ts);
            }
            // Pushed in reverse, so the top-left square is looked at first.
            for (a, b) in [(i + h, j + h), (i, j + h), (i + h, j), (i, j)] {
                stack[len] = (a, b, level + 1);
                len += 1;
            }
        }
        Rgb::from_f64(sum)
    }

    /// The sample at grid point `(i, j)` of the pixel whose top-left corner is `(cx, cy)`, traced if the
    /// grid does not hold it yet.
    #[allow(clippy::too_many_arguments)]
    fn sample(
        &self,
        grid: &mut PixelGrid<'_, R>,
        cx: u32,
        cy: u32,
        i: usize,
        j: usize,
        stats: &mut Stats,
        ts: &mut TraceScratch<R>,
    ) -> Rgb<R> {
        if !grid.has(i, j) {
            let v = self.trace(cx + i as u32, cy + j as u32, stats, ts);
            grid.set(i, j, v);
        }
        grid.get(i, j)
    }

    /// True when the samples differ by more than `contrast` in some channel, after clamping to
    /// `[0, 1]` and the square root.
    fn differ(&self, c: &[Rgb<R>], contrast: R) -> bool {
        let channel = |f: fn(&Rgb<R>) -> R| {
            let mut lo = R::ONE;
            let mut hi = R::ZERO;
            for v in c {
                let v = clamp01(f(v));
                if v < lo {
                    lo = v;
                }
                if v > hi {
                    hi = v;
                }
            }
            hi - lo > self.contrast_sq && hi.sqrt() - lo.sqrt() > contrast
        };
        channel(|v| v.r) || channel(|v| v.g) || channel(|v| v.b)
    }
}

/// `v` clamped to `[0, 1]`, NaN to 0.
#[inline]
fn clamp01<R: Real>(v: R) -> R {
    if !(v > R::ZERO) {
        R::ZERO
    } else if v > R::ONE {
        R::ONE
    } else {
        v
    }
}

/// `sum += w * c`, in `f64`.
#[inline]
fn add<R: Real>(sum: &mut [f64; 3], c: Rgb<R>, w: f64) {
    sum[0] += w * c.r.to_f64();
    sum[1] += w * c.g.to_f64();
    sum[2] += w * c.b.to_f64();
}

/// The samples of one pixel at the finest subdivision, column-major in lent cells, with a bit per
/// sample saying whether it is there.
struct PixelGrid<'g, R> {
    cells: &'g mut [Rgb<R>],
    valid: &'g mut [u32; GRID],
    /// Points per side.
    g: usize,
}

impl<R: Real> PixelGrid<'_, R> {
    #[inline]
    fn has(&self, i: usize, j: usize) -> bool {
        self.valid[i] >> j & 1 == 1
    }

    #[inline]
    fn get(&self, i: usize, j: usize) -> Rgb<R> {
        self.cells[i * self.g + j]
    }

    #[inline]
    fn set(&mut self, i: usize, j: usize, v: Rgb<R>) {
        self.cells[i * self.g + j] = v;
        self.valid[i] |= 1 << j;
    }

    /// Moves the right column to the left, for the next pixel of the row, and forgets the others.
    fn carry(&mut self) {
        let last = self.g - 1;
        self.cells.copy_within(last * self.g..self.g * self.g, 0);
        self.valid[0] = self.valid[last];
        for v in &mut self.valid[1..self.g] {
            *v = 0;
        }
    }
}

// Written in `f64` and fixed point beside `f32`, for the supersampling: left out of builds without
// any of them.
#[cfg(all(test, feature = "f64", feature = "fixed", feature = "antialias"))]
mod tests {
    use super::*;
    use crate::material::{Component, Lobe, Material};
    use crate::scene::{Light, Object, Scene};
    use crate::shape::Shape;
    use crate::vec3::Vec3;
    use crate::Fixed;

    const W: u32 = 12;
    const H: u32 = 9;
    const N: usize = (W * H) as usize;
    /// Scratch for every adaptive depth at this width.
    const SCRATCH: usize = W as usize + 1 + GRID * GRID;

    fn materials<R: Real>() -> [Material<R>; 1] {
        [Material::new(&[Component {
            weight: R::from_f64(0.8),
            lobe: Lobe::Lambert {
                color: Rgb::new(R::ONE, R::HALF, R::from_f64(0.2)),
                ka: R::ZERO,
            },
        }])
        .unwrap()]
    }

    fn objects<R: Real>() -> [Object<R>; 1] {
        [Object {
            shape: Shape::sphere(Vec3::ZERO, R::from_f64(1.3)).unwrap(),
            material: 0,
        }]
    }

    fn lights<R: Real>() -> [Light<R>; 1] {
        [Light {
            position: Vec3::new(R::from_f64(4.0), R::from_f64(5.0), R::from_f64(6.0)),
            intensity: Rgb::splat(R::ONE),
        }]
    }

    /// Renders the image with `antialias`, span by span in the order `spans` gives (each `(x0, y, n)`),
    /// with one scratch and state throughout.
    fn render<R: Real>(
        scene: &Scene<'_, R>,
        antialias: Antialias<R>,
        spans: impl Iterator<Item = (u32, u32, u32)>,
    ) -> ([Rgb<R>; N], Stats) {
        let r: Renderer<R> = Renderer::new(scene).unwrap();
        let s = Sampler::new(&r, W, H, antialias).unwrap();
        let mut img = [Rgb::BLACK; N];
        let mut scratch = [Rgb::BLACK; SCRATCH];
        let mut state = SpanState::new();
        let mut stats = Stats::default();
        for (x0, y, n) in spans {
            let start = (y * W + x0) as usize;
            let out = &mut img[start..start + n as usize];
            s.render_span(x0, y, out, &mut scratch, &mut state, &mut stats)
                .unwrap();
        }
        (img, stats)
    }

    fn rows() -> impl Iterator<Item = (u32, u32, u32)> {
        (0..H).map(|y| (0, y, W))
    }

    fn bits<R: Real>(img: &[Rgb<R>]) -> impl Iterator<Item = [u64; 3]> + '_ {
        img.iter()
            .map(|c| [c.r, c.g, c.b].map(|v| v.to_f64().to_bits()))
    }

    #[test]
    fn one_sample_is_the_pixel_centre_bit_for_bit() {
        fn check<R: Real>() {
            let (m, o, l) = (materials::<R>(), objects::<R>(), lights::<R>());
            let scene = Scene::new(&o, &m, &l);
            let (img, stats) = render(&scene, Antialias::ONE_SAMPLE, rows());
            let r: Renderer<R> = Renderer::new(&scene).unwrap();
            let rays = r.camera_rays(W, H).unwrap();
            let mut alone = Stats::default();
            for (i, px) in img.iter().enumerate() {
                let (x, y) = (i as u32 % W, i as u32 / W);
                let c = r.trace(rays.ray(x, y), &mut alone, &mut crate::NoObserver);
                assert_eq!(
                    bits(&[c]).next(),
                    bits(&[*px]).next(),
                    "{} ({x}, {y})",
                    R::NAME
                );
            }
            assert_eq!(stats.primary_rays, N as u64);
            assert_eq!(stats.pixels, N as u64);
        }
        check::<f32>();
        check::<f64>();
        check::<Fixed>();
    }

    #[test]
    fn stratified_is_the_mean_of_its_grid() {
        let (m, o, l) = (materials::<f64>(), objects::<f64>(), lights::<f64>());
        let scene = Scene::new(&o, &m, &l);
        let (img, stats) = render(&scene, Antialias::Stratified { side: 3 }, rows());
        assert_eq!(stats.primary_rays, 9 * N as u64);
        let r: Renderer<f64> = Renderer::new(&scene).unwrap();
        let fine = scene
            .camera
            .grid_rays(W, H, 3, GridPoints::Centres)
            .unwrap();
        let mut st = Stats::default();
        let (x, y) = (4, 2);
        let mut sum = Rgb::BLACK;
        for j in 0..3 {
            for i in 0..3 {
                sum += r.trace(
                    fine.ray(3 * x + i, 3 * y + j),
                    &mut st,
                    &mut crate::NoObserver,
                );
            }
        }
        let px = img[(y * W + x) as usize];
        for (a, b) in [(px.r, sum.r), (px.g, sum.g), (px.b, sum.b)] {
            assert!((a - b / 9.0).abs() <= 4.0 * f64::EPSILON * b, "{a} {b}");
        }
        // The centre cell of the 3 x 3 grid is the pixel centre.
        let centre = r.camera_rays(W, H).unwrap();
        assert_eq!(fine.ray(3 * x + 1, 3 * y + 1), centre.ray(x, y));
    }

    #[test]
    fn adaptive_traces_only_corners_where_the_colour_is_flat() {
        fn check<R: Real>() {
            let mut scene = Scene::<R>::new(&[], &[], &[]);
            scene.background = Rgb::new(R::from_f64(0.25), R::HALF, R::from_f64(0.75));
            for depth in 0..=MAX_ADAPTIVE_DEPTH {
                let a = Antialias::Adaptive {
                    depth,
                    contrast: R::from_f64(DEFAULT_CONTRAST),
                };
                let (img, stats) = render(&scene, a, rows());
                // Every corner once: (W + 1) x (H + 1).
                assert_eq!(
                    stats.primary_rays,
                    ((W + 1) * (H + 1)) as u64,
                    "{}",
                    R::NAME
                );
                assert_eq!(stats.pixels, N as u64);
                assert!(img.iter().all(|&c| c == scene.background), "{}", R::NAME);
            }
        }
        check::<f32>();
        check::<f64>();
        check::<Fixed>();
    }

    #[test]
    fn adaptive_spends_rays_at_edges_only() {
        let (m, o, l) = (materials::<f64>(), objects::<f64>(), lights::<f64>());
        let scene = Scene::new(&o, &m, &l);
        let a = Antialias::Adaptive {
            depth: 3,
            contrast: DEFAULT_CONTRAST,
        };
        let (_, stats) = render(&scene, a, rows());
        let corners = ((W + 1) * (H + 1)) as u64;
        let everywhere = ((8 * W + 1) * (8 * H + 1)) as u64;
        assert!(stats.primary_rays > corners, "{stats:?}");
        assert!(stats.primary_rays < everywhere / 2, "{stats:?}");
        // Lambert shading varies smoothly, but not by less than 1/255 per corner: the sphere subdivides.
        let (img_s, _) = render(&scene, Antialias::Stratified { side: 8 }, rows());
        let (img_a, _) = render(&scene, a, rows());
        let err = img_a
            .iter()
            .zip(&img_s)
            .map(|(a, s)| {
                (a.r - s.r)
                    .abs()
                    .max((a.g - s.g).abs())
                    .max((a.b - s.b).abs())
            })
            .fold(0.0, f64::max);
        assert!(err < 0.1, "largest difference from 8 x 8 stratified: {err}");
    }

    #[test]
    fn adaptive_images_do_not_depend_on_the_spans() {
        fn check<R: Real>() {
            let (m, o, l) = (materials::<R>(), objects::<R>(), lights::<R>());
            let scene = Scene::new(&o, &m, &l);
            let a = Antialias::Adaptive {
                depth: 2,
                contrast: R::from_f64(DEFAULT_CONTRAST),
            };
            let (whole, whole_stats) = render(&scene, a, rows());
            // Spans of 5 (rows split at 5 and 10), in order.
            let fives =
                (0..H).flat_map(|y| (0..W).step_by(5).map(move |x0| (x0, y, 5.min(W - x0))));
            let (split, split_stats) = render(&scene, a, fives);
            // Every pixel alone, bottom right first.
            let alone = (0..N as u32).rev().map(|i| (i % W, i / W, 1));
            let (single, single_stats) = render(&scene, a, alone);
            // Rows from the middle of the image, the top ones last.
            let middle = (H / 2..H).chain(0..H / 2).map(|y| (0, y, W));
            let (mid, mid_stats) = render(&scene, a, middle);
            for other in [&split, &single, &mid] {
                assert!(bits(&whole).eq(bits(other)), "{}", R::NAME);
            }
            assert_eq!(split_stats.primary_rays, whole_stats.primary_rays);
            assert!(single_stats.primary_rays > whole_stats.primary_rays);
            assert!(mid_stats.primary_rays > whole_stats.primary_rays);
        }
        check::<f32>();
        check::<f64>();
        check::<Fixed>();
    }

    #[test]
    fn refuses_bad_settings_spans_and_scratch() {
        assert_eq!(
            Antialias::<f32>::stratified(0),
            Err(AntialiasError::NoSamples)
        );
        assert_eq!(
            Antialias::<f32>::stratified(9),
            Ok(Antialias::Stratified { side: 3 })
        );
        assert_eq!(
            Antialias::<f32>::stratified(257),
            Err(AntialiasError::TooManySamples(257))
        );
        assert_eq!(
            Antialias::<f32>::stratified(u32::MAX),
            Err(AntialiasError::TooManySamples(u32::MAX))
        );
        assert_eq!(
            Antialias::<f32>::stratified(2),
            Err(AntialiasError::NotSquare(2))
        );
        assert_eq!(
            Antialias::<f32>::adaptive(8, 0.0),
            Err(AntialiasError::NotPowerOfFour(8))
        );
        assert_eq!(
            Antialias::<f32>::adaptive(1024, 0.0),
            Err(AntialiasError::TooManySamples(1024))
        );
        assert_eq!(
            Antialias::<f32>::adaptive(4, f32::NAN),
            Err(AntialiasError::BadContrast)
        );
        assert_eq!(
            Antialias::<f32>::adaptive(4, -1.0),
            Err(AntialiasError::BadContrast)
        );
        let deep = Antialias::Adaptive {
            depth: 200,
            contrast: 0.0f32,
        };
        assert_eq!(deep.check(), Err(AntialiasError::TooManySamples(u32::MAX)));
        assert_eq!(Antialias::<f32>::Stratified { side: 17 }.samples(), 289);

        let scene = Scene::<f32>::new(&[], &[], &[]);
        let r: Renderer<f32> = Renderer::new(&scene).unwrap();
        assert_eq!(
            Sampler::new(&r, W, H, deep).unwrap_err(),
            SceneError::Antialias(AntialiasError::TooManySamples(u32::MAX))
        );
        let a = Antialias::adaptive(16, 0.004).unwrap();
        let s = Sampler::new(&r, W, H, a).unwrap();
        assert_eq!(s.scratch_len(), W as usize + 1 + 25);
        let mut out = [Rgb::BLACK; 4];
        let mut scratch = [Rgb::BLACK; SCRATCH];
        let mut state = SpanState::new();
        let mut stats = Stats::default();
        let mut span = |x0, y, scratch: &mut [Rgb<f32>]| {
            s.render_span(x0, y, &mut out, scratch, &mut state, &mut stats)
        };
        assert_eq!(span(W - 3, 0, &mut scratch), Err(SpanError::Outside));
        assert_eq!(span(0, H, &mut scratch), Err(SpanError::Outside));
        assert_eq!(
            span(0, 0, &mut scratch[..10]),
            Err(SpanError::Scratch {
                needed: W as usize + 26
            })
        );
        assert_eq!(span(W - 4, H - 1, &mut scratch), Ok(()));
        assert_eq!(stats.pixels, 4);

        // Renderer::render takes the scratch from its buffer.
        let mut scene = scene;
        scene.settings.antialias = a;
        let r: Renderer<f32> = Renderer::new(&scene).unwrap();
        struct Sink;
        impl crate::PixelSink<f32> for Sink {
            type Error = ();
            fn write_span(&mut self, _: u32, _: u32, _: &[Rgb<f32>]) -> Result<(), ()> {
                Ok(())
            }
        }
        let mut buf = [Rgb::BLACK; SCRATCH];
        assert_eq!(
            r.render(W, H, &mut buf[..W as usize + 26], &mut Sink),
            Err(crate::RenderError::BufferTooSmall {
                needed: W as usize + 27
            })
        );
        let stats = r.render(W, H, &mut buf, &mut Sink).unwrap();
        assert_eq!(stats.pixels, N as u64);
        assert_eq!(stats.primary_rays, ((W + 1) * (H + 1)) as u64);
    }

    #[test]
    fn grids_stay_exact_in_fixed_point() {
        let camera = crate::Camera::<Fixed>::default();
        // 1023 pixels of 16 cells: 16368 positions, numerators up to 32736.
        assert!(camera.grid_rays(1023, 8, 16, GridPoints::Corners).is_ok());
        assert_eq!(
            camera.grid_rays(1024, 8, 16, GridPoints::Corners),
            Err(crate::CameraError::GridTooFine {
                max_positions: 16383
            })
        );
        assert_eq!(
            camera.rays(16384, 8),
            Err(crate::CameraError::GridTooFine {
                max_positions: 16383
            })
        );
        assert!(crate::Camera::<f32>::default()
            .grid_rays(32768, 8, 16, GridPoints::Centres)
            .is_ok());
        assert!(matches!(
            crate::Camera::<f64>::default().grid_rays(u32::MAX, 8, 16, GridPoints::Centres),
            Err(crate::CameraError::GridTooFine { .. })
        ));
        // The middle corner of an even image looks straight at `look_at`.
        let c = crate::Camera::<f64>::default();
        let corners = c.grid_rays(4, 6, 1, GridPoints::Corners).unwrap();
        assert_eq!(corners.ray(2, 3).d, (c.look_at - c.eye).normalize());
    }
}
