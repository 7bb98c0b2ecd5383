//! Antialiasing on the example scenes: bit-identical images at 1, 2 and 3 threads and against the core's
//! serial render with more than one sample per pixel, in every numeric type; one stratified sample is
//! the plain render; adaptive sampling reaches stratified sampling's error against a 16 x 16 reference
//! with fewer rays; the numeric types agree up to rounding (of samples, and for adaptive sampling of the
//! decisions they feed).

use std::path::{Path, PathBuf};

use snell_core::{
    Antialias, Fixed, PixelSink, Real, Renderer, Rgb, Scene, Stats, DEFAULT_CONTRAST,
};
use snell_host::bench::{compare, ErrorMetrics};
use snell_host::bench_aa::equal_error_rays;
use snell_host::{render_image, with_scene, AccelStorage, CliError, LinearImage, RenderOptions};

fn example(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/scenes")
        .join(name)
}

/// Parses `name` as `R`, sets `antialias`, and hands `f` a renderer and a size `width` wide.
fn with<R: Real, T>(
    name: &str,
    antialias: Antialias<R>,
    width: u32,
    f: impl FnOnce(&Renderer<'_, '_, R>, u32, u32) -> T,
) -> T {
    let path = example(name);
    let src = std::fs::read_to_string(&path).unwrap();
    let file = path.display().to_string();
    with_scene::<R, _>(&file, &src, |parsed| {
        let mut scene: Scene<'_, R> = parsed.scene;
        scene.settings.antialias = antialias;
        let mut accel = AccelStorage::new();
        let r = accel.renderer(&file, &scene)?;
        let h = (width * parsed.height).div_ceil(parsed.width).max(1);
        Ok::<T, CliError>(f(&r, width, h))
    })
    .unwrap_or_else(|e| panic!("{e}"))
}

fn host<R: Real>(r: &Renderer<'_, '_, R>, w: u32, h: u32, threads: usize) -> (LinearImage, Stats) {
    let options = RenderOptions {
        threads: Some(threads),
        progress: false,
    };
    render_image(r, w, h, options).unwrap()
}

fn f32_bits(img: &LinearImage) -> Vec<[u32; 3]> {
    img.pixels.iter().map(|p| p.map(f32::to_bits)).collect()
}

/// Collects the core's serial render as the `f32` the host stores.
struct Collect {
    width: u32,
    pixels: Vec<[u32; 3]>,
}

impl<R: Real> PixelSink<R> for Collect {
    type Error = core::convert::Infallible;
    fn write_span(&mut self, x0: u32, y: u32, pixels: &[Rgb<R>]) -> Result<(), Self::Error> {
        let start = (y * self.width + x0) as usize;
        for (dst, p) in self.pixels[start..].iter_mut().zip(pixels) {
            *dst = p.to_f32().map(f32::to_bits);
        }
        Ok(())
    }
}

fn deterministic<R: Real>(name: &str, antialias: Antialias<R>) {
    with::<R, _>(name, antialias, 40, |r, w, h| {
        let what = format!("{name} ({}, {antialias:?})", R::NAME);
        let (first, first_stats) = host(r, w, h, 1);
        assert_eq!(first_stats.pixels, (w * h) as u64, "{what}");
        assert_eq!(first_stats.non_finite_samples, 0, "{what}");
        for threads in [2, 3, 1] {
            let (img, stats) = host(r, w, h, threads);
            assert!(
                f32_bits(&img) == f32_bits(&first),
                "{what}: {threads} threads"
            );
            assert_eq!(stats, first_stats, "{what}: {threads} threads");
        }
        // The core's serial render, through spans of 7 pixels and one scratch.
        let mut serial = Collect {
            width: w,
            pixels: vec![[0; 3]; (w * h) as usize],
        };
        let scratch = r.sampler(w, h).unwrap().scratch_len();
        let mut buffer = vec![Rgb::<R>::BLACK; scratch + 7];
        r.render(w, h, &mut buffer, &mut serial).unwrap();
        assert!(serial.pixels == f32_bits(&first), "{what}: serial");
    });
}

#[test]
fn antialiased_renders_are_bit_identical_at_any_thread_count() {
    let scenes = [
        "spheres.snl",
        "mirror-lights.snl",
        "prism.snl",
        "checker-glass.snl",
    ];
    for name in scenes {
        deterministic::<f32>(name, Antialias::Stratified { side: 2 });
        deterministic::<f64>(name, Antialias::Stratified { side: 3 });
        deterministic::<Fixed>(name, Antialias::Stratified { side: 2 });
        let adaptive = |depth| Antialias::Adaptive {
            depth,
            contrast: DEFAULT_CONTRAST,
        };
        deterministic::<f64>(name, adaptive(2));
        deterministic::<f32>(
            name,
            Antialias::Adaptive {
                depth: 3,
                contrast: DEFAULT_CONTRAST as f32,
            },
        );
        deterministic::<Fixed>(
            name,
            Antialias::Adaptive {
                depth: 2,
                contrast: Fixed::from_f64(DEFAULT_CONTRAST),
            },
        );
    }
}

#[test]
fn one_stratified_sample_is_the_plain_render_bit_for_bit() {
    fn check<R: Real>(name: &str) {
        let plain = with::<R, _>(name, Antialias::ONE_SAMPLE, 48, |r, w, h| {
            // Straight from the core: one ray through each pixel centre.
            let rays = r.camera_rays(w, h).unwrap();
            let mut stats = Stats::default();
            let mut row = vec![Rgb::<R>::BLACK; w as usize];
            let mut px = Vec::new();
            for y in 0..h {
                r.render_span(&rays, 0, y, &mut row, &mut stats);
                px.extend(row.iter().map(|c| c.to_f32().map(f32::to_bits)));
            }
            (px, stats)
        });
        let sampled = with::<R, _>(name, Antialias::Stratified { side: 1 }, 48, |r, w, h| {
            let (img, stats) = host(r, w, h, 2);
            (f32_bits(&img), stats)
        });
        assert!(plain.0 == sampled.0, "{name} ({})", R::NAME);
        assert_eq!(plain.1, sampled.1, "{name} ({})", R::NAME);
    }
    for name in ["spheres.snl", "glass-of-water.snl", "wooden-table.snl"] {
        check::<f32>(name);
        check::<f64>(name);
        check::<Fixed>(name);
    }
}

/// Error against 16 x 16 stratified and rays per pixel of `antialias` on `name`, in `f64`.
fn measure(name: &str, antialias: Antialias<f64>, width: u32) -> (ErrorMetrics, f64) {
    let reference = with::<f64, _>(
        name,
        Antialias::Stratified { side: 16 },
        width,
        |r, w, h| host(r, w, h, 2).0,
    );
    with::<f64, _>(name, antialias, width, |r, w, h| {
        let (img, stats) = host(r, w, h, 2);
        let rays = stats.total_rays() as f64 / stats.pixels as f64;
        (compare(&reference, &img), rays)
    })
}

#[test]
fn adaptive_reaches_stratified_error_with_fewer_rays() {
    let adaptive = Antialias::Adaptive {
        depth: 2,
        contrast: DEFAULT_CONTRAST,
    };
    for name in ["spheres.snl", "mirror-lights.snl"] {
        let stratified: Vec<(f64, f64)> = [1, 2, 3, 4, 6]
            .into_iter()
            .map(|side| {
                let (e, rays) = measure(name, Antialias::Stratified { side }, 96);
                (rays, e.rmse_srgb8)
            })
            .collect();
        let (adapt, adapt_rays) = measure(name, adaptive, 96);
        let msg = format!(
            "{name}: stratified 1, 4, 9, 16, 36 (rays/px, RMSE) {stratified:.3?}; adaptive 16 RMSE \
             {:.3} at {adapt_rays:.2} rays/px",
            adapt.rmse_srgb8
        );
        // Antialiasing helps: far below one sample's error.
        assert!(adapt.rmse_srgb8 < 0.5 * stratified[0].1, "{msg}");
        // The rays stratified sampling needs for the same error (at least those of its densest grid,
        // if the adaptive error is below all of them) are more than 1.3 times the adaptive rays.
        let equal = match equal_error_rays(&stratified, adapt.rmse_srgb8) {
            Some(Ok(rays)) | Some(Err(rays)) => rays,
            None => panic!("adaptive is worse than one sample: {msg}"),
        };
        assert!(
            equal > 1.3 * adapt_rays,
            "{msg}: stratified needs {equal:.2}"
        );
    }
}

#[test]
fn numeric_types_agree_up_to_rounding() {
    for antialias in [
        Antialias::Stratified { side: 3 },
        Antialias::Adaptive {
            depth: 2,
            contrast: DEFAULT_CONTRAST,
        },
    ] {
        let name = "spheres.snl";
        let f64_img = with::<f64, _>(name, antialias, 64, |r, w, h| host(r, w, h, 2).0);
        let f32_img = with::<f32, _>(
            name,
            match antialias {
                Antialias::Stratified { side } => Antialias::Stratified { side },
                Antialias::Adaptive { depth, contrast } => Antialias::Adaptive {
                    depth,
                    contrast: contrast as f32,
                },
            },
            64,
            |r, w, h| host(r, w, h, 2).0,
        );
        let fixed_img = with::<Fixed, _>(
            name,
            match antialias {
                Antialias::Stratified { side } => Antialias::Stratified { side },
                Antialias::Adaptive { depth, contrast } => Antialias::Adaptive {
                    depth,
                    contrast: Fixed::from_f64(contrast),
                },
            },
            64,
            |r, w, h| host(r, w, h, 2).0,
        );
        let e32 = compare(&f64_img, &f32_img);
        assert!(
            e32.rmse_srgb8 < 0.1,
            "{antialias:?}: f32 against f64: {e32:?}"
        );
        match antialias {
            Antialias::Stratified { .. } => {
                let efx = compare(&f64_img, &fixed_img);
                assert!(
                    efx.rmse_srgb8 < 1.0,
                    "{antialias:?}: fixed against f64: {efx:?}"
                );
            }
            Antialias::Adaptive { .. } => {
                // Q16.16's rounding moves samples by about 1e-4, enough to flip decisions whose
                // difference is within that of the contrast, so the two take different samples
                // near edges: compare how close each comes to the reference instead.
                let reference =
                    with::<f64, _>(name, Antialias::Stratified { side: 16 }, 64, |r, w, h| {
                        host(r, w, h, 2).0
                    });
                let e64 = compare(&reference, &f64_img).rmse_srgb8;
                let efx = compare(&reference, &fixed_img).rmse_srgb8;
                assert!(
                    efx <= 1.25 * e64 + 0.5,
                    "RMSE against 16 x 16: f64 {e64}, fixed {efx}"
                );
            }
        }
    }
}
