//! # snell-host
//!
//! The desktop side of Snell: loading scene files into heap-backed storage lent to the no-heap core,
//! rendering in parallel, and writing images. The `snell` binary is a thin command-line layer over this.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod aov;
pub mod bench;
pub mod bench_aa;
pub mod load;
pub mod output;
pub mod render;
pub mod sphereflake;
pub mod texels;

pub use aov::{encode_pfm, render_aov, save_exr, save_pfm, Aov};
pub use load::{
    load_images, read_scene_file, with_scene, AccelStorage, CliError, ImageFailure, LoadedScene,
    SceneFormat,
};
pub use output::{save_png, srgb_decode, srgb_encode, to_srgb8, write_atomic, LinearImage};
pub use render::{
    render_bands, render_image, render_radiance, render_rows, FloatImage, RenderOptions, BAND_ROWS,
};
pub use texels::{rgb565, Texels};
