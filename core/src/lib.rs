//! # snell-core
//!
//! A Whitted-style ray tracer for physically correct transparency, written once over a numeric type
//! ([`Real`]: `f32`, `f64`, Q16.16 fixed point), with no heap, no `alloc` and no recursion, so that it runs
//! on microcontrollers as well as desktops.
//!
//! The layers, each handing a small value to the next (after pbrt-v4):
//! [`Shape`] -> [`Hit`] (point, normal, uv, error bound) -> [`Material`] lobes -> [`optics`]
//! (Snell, Fresnel, Beer-Lambert) -> the [`Renderer`]'s loop over a fixed-capacity [`RayStack`], with the
//! media of each path in an [`IorStack`].
//!
//! ```
//! use snell_core::*;
//! let materials = [Material::new(&[Component {
//!     weight: 0.8,
//!     lobe: Lobe::Lambert { color: Rgb::new(1.0, 0.5, 0.2), ka: 0.1 },
//! }])
//! .unwrap()];
//! let objects = [Object { shape: Shape::sphere(Vec3::ZERO, 1.0).unwrap(), material: 0 }];
//! let lights = [Light { position: Vec3::new(5.0, 5.0, 5.0), intensity: Rgb::splat(1.0) }];
//! let scene: Scene<f32> = Scene::new(&objects, &materials, &lights);
//! let renderer: Renderer<f32> = Renderer::new(&scene).unwrap();
//! let rays = renderer.camera_rays(8, 8).unwrap();
//! let mut stats = Stats::default();
//! let c = renderer.trace(rays.ray(4, 4), &mut stats, &mut NoObserver);
//! assert!(c.r > 0.0 && stats.shadow_rays == 1);
//! ```
//!
//! # Features
//! All on by default; a product turns off what it does not use (`default-features = false`), and that
//! code is then not linked (`docs/embedded.md` measures each):
//! - `textures`: solid textures and noise, texture bindings, selections;
//! - `image-textures` (needs `textures`): image textures;
//! - `dielectrics`: refraction, Fresnel, nested media, absorption;
//! - `bvh`: `Bvh` and `Renderer::with_bvh`;
//! - `fixed`, `f64`: those numeric types (`f32` is always there).
//!
//! A scene that needs a feature this build lacks is refused by [`Renderer::new`] with
//! [`SceneError::Disabled`] naming the [`BuildFeature`], never rendered without it.
#![no_std]
// One exception, measured (docs/embedded.md): `math::vsqrt`, the Cortex-M4F's square-root instruction
// through inline assembly, on ARM with hard float only.
#![deny(unsafe_code)]
#![deny(missing_docs)]
// `!(a < b)` is written on purpose throughout: unlike `a >= b` it is also true when a value is NaN, so
// non-finite data takes the safe branch.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

#[cfg(feature = "bvh")]
pub mod bvh;
pub mod cone;
pub mod cull;
pub mod feature;
#[cfg(feature = "fixed")]
pub mod fixed;
pub mod material;
mod math;
pub mod media;
pub mod noise;
pub mod optics;
pub mod polygon;
pub mod pool;
pub mod ray;
pub mod real;
pub mod sample;
pub mod scene;
mod setup;
pub mod shape;
// For the unit tests, which need `f64` and `fixed`.
#[cfg(all(test, feature = "f64", feature = "fixed"))]
mod test_rng;
pub mod texture;
pub mod trace;
pub mod vec3;

#[cfg(feature = "bvh")]
pub use bvh::{Bvh, BvhError, BvhNode};
pub use cull::PrimaryCull;
pub use feature::BuildFeature;
#[cfg(feature = "fixed")]
pub use fixed::Fixed;
pub use material::{
    BindError, Component, Dielectric, Lobe, Material, MaterialError, Select, TextureBinding,
    TextureTarget, MAX_BINDINGS, MAX_COMPONENTS,
};
pub use media::IorStack;
pub use optics::{FresnelModel, Interface};
pub use pool::Pool;
pub use ray::{offset_ray_origin, Ray};
pub use real::{Limits, Real};
pub use sample::{
    Antialias, AntialiasError, Sampler, SpanError, SpanState, DEFAULT_CONTRAST, MAX_ADAPTIVE_DEPTH,
    MAX_SAMPLES,
};
pub use scene::{
    Camera, CameraError, CameraRays, FieldOfView, GridPoints, Light, Object, RenderSettings,
    RowRays, Scene, Sky, SkyError,
};
pub use shape::{check_limits, Candidate, Hit, LimitError, LimitKind, Shape, ShapeError};
pub use texture::{
    ColorSpace, Filter, Image, ImageTexture, Pattern, Solid, TexelFormat, Texture, TextureError,
    Transform, TriangleUv, Wrap,
};
pub use trace::{
    Features, InterfaceEvent, NoObserver, PathObserver, PendingRay, PixelSink, RayKind, RayStack,
    RenderError, Renderer, SceneError, Stats, FLAT_LIST_MAX, MAX_CROSSINGS, MAX_RAYS_PER_PIXEL,
};
pub use vec3::{Rgb, Vec3};
