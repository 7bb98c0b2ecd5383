//! Parallel rendering on the host: bands of rows are rendered independently by rayon's workers, so the
//! image is bit-identical at any thread count.

use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use snell_core::{Real, Renderer, Rgb, SceneError, SpanState, Stats};

use crate::load::CliError;
use crate::output::LinearImage;

/// How to run a render.
#[derive(Clone, Copy, Debug, Default)]
pub struct RenderOptions {
    /// Worker threads; `None` uses all cores.
    pub threads: Option<usize>,
    /// Draw a progress bar on standard error.
    pub progress: bool,
}

/// A float image of any AOV: `channels` floats per pixel, row-major, top row first.
#[derive(Clone, Debug, PartialEq)]
pub struct FloatImage {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// 1 (depth, id) or 3 (colour, normal).
    pub channels: usize,
    /// `width * height * channels` values.
    pub data: Vec<f32>,
}

/// Rows per band of [`render_image`]: adaptive antialiasing shares corner samples between the rows of a
/// band and traces the top corners of each band again, so a band of 16 rows traces 1/16 more corner
/// rows than one pass would. Fixed, not derived from the thread count, so that the counters too are the
/// same at any thread count.
pub const BAND_ROWS: u32 = 16;

/// Runs `f(y, row, stats)` for every row of a `width x height` image of `channels` floats per pixel, in
/// parallel, and adds up the statistics.
pub fn render_rows(
    width: u32,
    height: u32,
    channels: usize,
    options: RenderOptions,
    f: impl Fn(u32, &mut [f32], &mut Stats) + Sync,
) -> (FloatImage, Stats) {
    render_bands(width, height, channels, 1, options, |y0, rows, stats| {
        f(y0, rows, stats)
    })
}

/// Whether `bytes` of memory can be reserved now: a preflight for an image's buffers, so that a size the
/// machine cannot hold gets an error instead of the allocation failure's abort. The reservation is
/// released at once and its pages are never touched, so it costs nothing; under Linux's default
/// (heuristic) overcommit it fails for more than the machine's memory and swap.
pub fn can_allocate(bytes: u64) -> bool {
    let Ok(n) = usize::try_from(bytes) else {
        return false;
    };
    let mut v: Vec<u8> = Vec::new();
    v.try_reserve_exact(n).is_ok()
}

/// An error naming `file` unless `per_pixel` bytes for each pixel of a `width x height` image can be
/// allocated ([`can_allocate`]): what `snell render` and `snell bench` say before they allocate an image,
/// `what` being what the memory is for ("render and write", "benchmark").
///
/// # Errors
/// "FILE: error: a WxH image needs N GiB of memory to WHAT, more than this machine can allocate".
pub fn check_memory(
    file: &str,
    width: u32,
    height: u32,
    per_pixel: u64,
    what: &str,
) -> Result<(), CliError> {
    let bytes = u64::from(width) * u64::from(height) * per_pixel;
    if can_allocate(bytes) {
        return Ok(());
    }
    Err(CliError::new(format!(
        "{file}: error: a {width}x{height} image needs {:.1} GiB of memory to {what}, more than this \
         machine can allocate",
        bytes as f64 / (1u64 << 30) as f64
    )))
}

/// Runs `f` on a rayon pool of `options.threads` threads (all cores for `None`): the parallel
/// iterators it runs use that many.
///
/// The pool of each thread count is built the first time it is asked for and kept for the life of the
/// process, so that a render and its sRGB encoding, or a benchmark's many renders, do not each start and
/// join their threads.
pub fn in_pool<T: Send>(options: RenderOptions, f: impl FnOnce() -> T + Send) -> T {
    pool(options.threads.unwrap_or(0)).install(f)
}

/// The kept pool of `threads` threads (0: one per core).
fn pool(threads: usize) -> std::sync::Arc<rayon::ThreadPool> {
    use std::sync::{Arc, Mutex};
    static POOLS: Mutex<Vec<(usize, Arc<rayon::ThreadPool>)>> = Mutex::new(Vec::new());
    // A panic while the lock was held cannot leave the list inconsistent: use it as it is.
    let mut pools = POOLS.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((_, p)) = pools.iter().find(|(n, _)| *n == threads) {
        return Arc::clone(p);
    }
    let p = Arc::new(
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("building a rayon thread pool"),
    );
    pools.push((threads, Arc::clone(&p)));
    p
}

/// Runs `f(y0, rows, stats)` for every band of `band` rows (the last one may be shorter) of a
/// `width x height` image of `channels` floats per pixel, `rows` holding the band's rows from `y0`, in
/// parallel, and adds up the statistics.
pub fn render_bands(
    width: u32,
    height: u32,
    channels: usize,
    band: u32,
    options: RenderOptions,
    f: impl Fn(u32, &mut [f32], &mut Stats) + Sync,
) -> (FloatImage, Stats) {
    let (data, stats) = bands_of(width, height, channels, band, options, f);
    (
        FloatImage {
            width,
            height,
            channels,
            data,
        },
        stats,
    )
}

/// [`render_bands`] into a buffer of any element, `per_pixel` of them to a pixel.
fn bands_of<T: Copy + Default + Send>(
    width: u32,
    height: u32,
    per_pixel: usize,
    band: u32,
    options: RenderOptions,
    f: impl Fn(u32, &mut [T], &mut Stats) + Sync,
) -> (Vec<T>, Stats) {
    let bar = options.progress.then(|| {
        let bar = ProgressBar::new(height as u64);
        bar.set_style(
            ProgressStyle::with_template("{spinner} rendering [{bar:40}] {pos}/{len} rows ({eta})")
                .expect("static progress template")
                .progress_chars("=> "),
        );
        bar
    });
    let row_len = width as usize * per_pixel;
    let band = band.max(1);
    let mut data = vec![T::default(); row_len * height as usize];
    let stats = in_pool(options, || {
        data.par_chunks_mut((row_len * band as usize).max(1))
            .enumerate()
            .map(|(b, rows)| {
                let mut stats = Stats::default();
                f(b as u32 * band, rows, &mut stats);
                if let Some(bar) = &bar {
                    bar.inc((rows.len() / row_len.max(1)) as u64);
                }
                stats
            })
            .reduce(Stats::default, |mut a, b| {
                a.merge(&b);
                a
            })
    });
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    (data, stats)
}

/// Renders a `width x height` image of linear radiance as 3 floats per pixel, sampled as the scene's
/// antialiasing setting says, in bands of [`BAND_ROWS`] rows.
///
/// # Errors
/// [`SceneError`] when the camera cannot produce rays for this size and sampling.
pub fn render_radiance<R: Real, const RAYS: usize, const MEDIA: usize>(
    renderer: &Renderer<'_, '_, R, RAYS, MEDIA>,
    width: u32,
    height: u32,
    options: RenderOptions,
) -> Result<(FloatImage, Stats), SceneError> {
    let (data, stats) = sampled_bands(renderer, width, height, 3, options, |row, span| {
        for (dst, src) in row.chunks_exact_mut(3).zip(span) {
            dst.copy_from_slice(&src.to_f32());
        }
    })?;
    Ok((
        FloatImage {
            width,
            height,
            channels: 3,
            data,
        },
        stats,
    ))
}

/// Renders a `width x height` image of linear radiance, sampled as the scene's antialiasing setting
/// says ([`render_radiance`]), straight into the image's pixels.
///
/// # Errors
/// [`SceneError`] when the camera cannot produce rays for this size.
pub fn render_image<R: Real, const RAYS: usize, const MEDIA: usize>(
    renderer: &Renderer<'_, '_, R, RAYS, MEDIA>,
    width: u32,
    height: u32,
    options: RenderOptions,
) -> Result<(LinearImage, Stats), SceneError> {
    let (pixels, stats) = sampled_bands(renderer, width, height, 1, options, |row, span| {
        for (dst, src) in row.iter_mut().zip(span) {
            *dst = src.to_f32();
        }
    })?;
    Ok((
        LinearImage {
            width,
            height,
            pixels,
        },
        stats,
    ))
}

/// The sampled radiance of every row, in bands of [`BAND_ROWS`] rows on the pool of `options`, each
/// row's span stored by `store` into that row's `per_pixel * width` elements.
fn sampled_bands<R: Real, const RAYS: usize, const MEDIA: usize, T: Copy + Default + Send>(
    renderer: &Renderer<'_, '_, R, RAYS, MEDIA>,
    width: u32,
    height: u32,
    per_pixel: usize,
    options: RenderOptions,
    store: impl Fn(&mut [T], &[Rgb<R>]) + Sync,
) -> Result<(Vec<T>, Stats), SceneError> {
    let sampler = renderer.sampler(width, height)?;
    let row_len = width as usize * per_pixel;
    Ok(bands_of(
        width,
        height,
        per_pixel,
        BAND_ROWS,
        options,
        |y0, rows, stats| {
            let mut scratch = vec![Rgb::<R>::BLACK; sampler.scratch_len()];
            let mut state = SpanState::new();
            let mut span = vec![Rgb::<R>::BLACK; width as usize];
            for (j, row) in rows.chunks_exact_mut(row_len).enumerate() {
                sampler
                    .render_span(0, y0 + j as u32, &mut span, &mut scratch, &mut state, stats)
                    .expect("a whole row of the image, with the scratch it asks for");
                store(row, &span);
            }
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn can_allocate_what_fits_and_refuses_what_no_machine_has() {
        assert!(can_allocate(1 << 20));
        // 4 EiB: past any x86-64 or AArch64 address space.
        assert!(!can_allocate(1 << 62));
        assert!(!can_allocate(u64::MAX));
    }
}
