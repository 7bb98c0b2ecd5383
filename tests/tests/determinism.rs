//! The same scene and settings give bit-identical images at any thread count and on every run: every
//! example scene and every SPD scene, in `f32`, `f64` and `Fixed`, rendered by the host's parallel row
//! renderer at 1, 2 and 3 threads and again at 1, compared bit for bit, both as the `f32` buffer the
//! output files are written from and in the numeric type itself, and against the core's serial
//! `Renderer::render`. The statistics, sums and maxima over rows, agree too.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use snell_core::{Fixed, PixelSink, Real, Renderer, Rgb, Stats};
use snell_host::{render_image, render_rows, with_scene, AccelStorage, CliError, RenderOptions};
use snell_tests::FIXED_OUT_OF_RANGE;

/// Width of the renders (height from the scene's aspect ratio).
const WIDTH: u32 = 40;

fn scenes() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut v = Vec::new();
    for (dir, ext) in [("../examples/scenes", "snl"), ("data/nff", "nff")] {
        let mut found: Vec<PathBuf> = std::fs::read_dir(root.join(dir))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == ext))
            .collect();
        found.sort();
        assert!(found.len() >= 6, "expected at least six scenes in {dir}");
        v.extend(found);
    }
    v
}

/// A pixel's bits in its own type (through `f64`, which holds every value of each type exactly).
type Bits = [u64; 3];

fn bits<R: Real>(p: &Rgb<R>) -> Bits {
    [
        p.r.to_f64().to_bits(),
        p.g.to_f64().to_bits(),
        p.b.to_f64().to_bits(),
    ]
}

/// Collects the core's serial render.
struct Collect {
    width: u32,
    pixels: Vec<Bits>,
}

impl<R: Real> PixelSink<R> for Collect {
    type Error = core::convert::Infallible;
    fn write_span(&mut self, x0: u32, y: u32, pixels: &[Rgb<R>]) -> Result<(), Self::Error> {
        let start = (y * self.width + x0) as usize;
        for (dst, p) in self.pixels[start..].iter_mut().zip(pixels) {
            *dst = bits(p);
        }
        Ok(())
    }
}

/// The pixels in `R` of a render through the host's parallel rows on `threads` threads.
fn native<R: Real>(
    r: &Renderer<'_, '_, R>,
    width: u32,
    height: u32,
    threads: usize,
) -> (Vec<Bits>, Stats) {
    let rays = r.camera_rays(width, height).unwrap();
    let rows: Vec<OnceLock<Vec<Bits>>> = (0..height).map(|_| OnceLock::new()).collect();
    let options = RenderOptions {
        threads: Some(threads),
        progress: false,
    };
    let (_, stats) = render_rows(width, height, 1, options, |y, _, stats| {
        let mut span = vec![Rgb::<R>::BLACK; width as usize];
        r.render_span(&rays, 0, y, &mut span, stats);
        rows[y as usize]
            .set(span.iter().map(bits).collect())
            .expect("each row rendered once");
    });
    let pixels = rows
        .into_iter()
        .flat_map(|row| row.into_inner().expect("every row rendered"))
        .collect();
    (pixels, stats)
}

fn check<R: Real>(path: &Path) {
    let name = path.file_stem().unwrap().to_string_lossy();
    if R::NAME == Fixed::NAME && FIXED_OUT_OF_RANGE.contains(&name.as_ref()) {
        return;
    }
    let src = std::fs::read_to_string(path).unwrap();
    let file = path.display().to_string();
    with_scene::<R, _>(&file, &src, |parsed| {
        let mut accel = AccelStorage::new();
        let r = accel.renderer(&file, &parsed.scene)?;
        let (w, h) = (WIDTH, (WIDTH * parsed.height).div_ceil(parsed.width).max(1));
        let what = format!("{file} ({})", R::NAME);
        // The buffer the output files are written from, through render_image.
        let host = |threads| {
            let options = RenderOptions {
                threads: Some(threads),
                progress: false,
            };
            let (img, stats) = render_image(&r, w, h, options).unwrap();
            let px: Vec<[u32; 3]> = img
                .pixels
                .iter()
                .map(|p| [p[0].to_bits(), p[1].to_bits(), p[2].to_bits()])
                .collect();
            (px, stats)
        };
        let (first, first_stats) = host(1);
        for threads in [2, 3, 1] {
            let (px, stats) = host(threads);
            let differ = px.iter().zip(&first).filter(|(a, b)| a != b).count();
            assert_eq!(
                differ, 0,
                "{what}: {threads} threads: {differ} pixels differ"
            );
            assert_eq!(stats, first_stats, "{what}: {threads} threads");
        }
        // In the numeric type itself, against the core's serial render.
        let mut serial = Collect {
            width: w,
            pixels: vec![[0; 3]; (w * h) as usize],
        };
        let mut span = vec![Rgb::<R>::BLACK; 7];
        let serial_stats = r.render(w, h, &mut span, &mut serial).unwrap();
        assert_eq!(serial_stats, first_stats, "{what}: serial");
        for threads in [1, 2, 3] {
            let (px, stats) = native(&r, w, h, threads);
            let differ = px
                .iter()
                .zip(&serial.pixels)
                .filter(|(a, b)| a != b)
                .count();
            assert_eq!(differ, 0, "{what}: {threads} threads, in {}", R::NAME);
            assert_eq!(stats, serial_stats, "{what}: {threads} threads");
        }
        assert_eq!(serial_stats.non_finite_samples, 0, "{what}");
        Ok::<(), CliError>(())
    })
    .unwrap_or_else(|e| panic!("{e}"));
}

#[test]
fn every_scene_renders_bit_identically_at_any_thread_count_and_on_every_run() {
    for path in scenes() {
        check::<f32>(&path);
        check::<f64>(&path);
        check::<Fixed>(&path);
    }
}
