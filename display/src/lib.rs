//! # snell-display
//!
//! Renders a Snell scene straight into any embedded-graphics
//! [`DrawTarget`](embedded_graphics_core::draw_target::DrawTarget), without a framebuffer: pixels are
//! traced a span, a tile or a progressive block at a time into a buffer the caller lends (one row or one
//! tile of linear radiance) and sent with `fill_contiguous`, so a driver with a fast path (mipidsi, an
//! SSD1306 buffer) gets whole rectangles.
//!
//! - [`DisplayColor`]: linear radiance to `Rgb565`, `Rgb888`, `Gray8`, or `BinaryColor` with 8x8 ordered
//!   dithering; the only step that depends on the numeric type is [`LinearRgb16::from_rgb`], so the
//!   pixels are the same on every target.
//! - [`for_display`]: the scene's minimum contribution scaled to the display's colour depth.
//! - [`RenderJob`]: rows, tiles, or progressive passes (coarse blocks first, refined in place), one
//!   [`RenderJob::step`] at a time, so a render can be stopped and resumed from its [`Cursor`].
//! - [`DisplaySink`]: a [`PixelSink`](snell_core::PixelSink) for [`Renderer::render`](snell_core::Renderer::render).
//! - [`ChecksumDisplay`]: a display that only hashes what it is sent, and [`RadianceChecksum`], a sink
//!   that hashes the radiance bit for bit: for firmware and determinism tests.
//! - [`Rgb888Framebuffer`]: what a panel of any colour type shows, as RGB bytes (host previews).
//!
//! ```
//! use embedded_graphics::{mock_display::MockDisplay, pixelcolor::BinaryColor, prelude::*};
//! use snell_core::{Component, Light, Lobe, Material, Object, Renderer, Rgb, Scene, Shape, Vec3};
//! use snell_display::{for_display, RenderJob, Order};
//!
//! let materials = [Material::new(&[Component {
//!     weight: 1.0,
//!     lobe: Lobe::Lambert { color: Rgb::splat(1.0), ka: 0.0 },
//! }])
//! .unwrap()];
//! let objects = [Object { shape: Shape::sphere(Vec3::ZERO, 1.5).unwrap(), material: 0 }];
//! let lights = [Light { position: Vec3::new(0.0, 0.0, 5.0), intensity: Rgb::splat(1.0) }];
//! let scene: Scene<f32> = for_display::<BinaryColor, _>(&Scene::new(&objects, &materials, &lights));
//! let renderer: Renderer<f32> = Renderer::new(&scene).unwrap();
//!
//! let mut display = MockDisplay::<BinaryColor>::new();
//! let mut line = [Rgb::BLACK; 8]; // one row: the only pixel storage
//! let mut job = RenderJob::new(&renderer, 8, 8, Order::Rows).unwrap();
//! let stats = job.run(&mut display, &mut line).unwrap();
//! assert_eq!(stats.pixels, 64);
//! // Lit in the middle, black in the corners.
//! assert_eq!(display.get_pixel(Point::new(0, 0)), Some(BinaryColor::Off));
//! assert_eq!(display.get_pixel(Point::new(4, 4)), Some(BinaryColor::On));
//! ```
#![cfg_attr(not(test), no_std)]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

mod checksum;
mod color;
mod framebuffer;
mod job;
mod sink;

pub use checksum::{ChecksumDisplay, Fnv1a, RadianceChecksum};
pub use color::{srgb8, DisplayColor, LinearRgb16};
pub use framebuffer::Rgb888Framebuffer;
pub use job::{Cursor, DrawError, JobError, Order, RenderJob, Step};
pub use sink::DisplaySink;

use snell_core::{Antialias, Real, Scene};

/// The minimum contribution for a display of colour type `C`, from a scene's own (which is written for
/// 8-bit output: its default is 1/255): scaled by `255 / C::LEVELS`. A branch that cannot change the
/// displayed value by about one step of the coarsest channel is not traced, exactly as a branch that
/// cannot change an 8-bit PNG by one code is not; `Rgb888` and `Gray8` keep the scene's value.
///
/// # Examples
/// ```
/// use embedded_graphics_core::pixelcolor::{Rgb565, Rgb888};
/// let scene_min = 0.002f32;
/// assert_eq!(snell_display::min_contribution_for::<Rgb888, f32>(scene_min), 0.002);
/// assert!((snell_display::min_contribution_for::<Rgb565, f32>(scene_min) - 0.002 * 255.0 / 31.0).abs() < 1e-6);
/// ```
pub fn min_contribution_for<C: DisplayColor, R: Real>(scene_min: R) -> R {
    if C::LEVELS >= 255 {
        return scene_min;
    }
    scene_min * R::from_f64(255.0 / C::LEVELS.max(1) as f64)
}

/// A copy of `scene` whose minimum contribution, and adaptive antialiasing's contrast, follow the colour
/// depth of `C` ([`min_contribution_for`]: both are written for 8-bit output, and a difference smaller
/// than one step of the display need not be resolved); build the [`Renderer`](snell_core::Renderer) on
/// it.
pub fn for_display<'a, C: DisplayColor, R: Real>(scene: &Scene<'a, R>) -> Scene<'a, R> {
    let mut s = *scene;
    s.settings.min_contribution = min_contribution_for::<C, R>(s.settings.min_contribution);
    if let Antialias::Adaptive { depth, contrast } = s.settings.antialias {
        s.settings.antialias = Antialias::Adaptive {
            depth,
            contrast: min_contribution_for::<C, R>(contrast),
        };
    }
    s
}
