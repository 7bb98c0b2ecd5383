//! `snell bench`'s antialiasing part: for stratified and adaptive sampling, the error against a
//! high-sample reference and the rays per pixel, and what adaptive sampling saves at equal error.
//!
//! Every render of a scene uses the scene's own settings (depth, cut-off, Fresnel model) in `f64`, so
//! the sampling is the only thing that differs. The **reference** is stratified 16 x 16 (256 rays per
//! pixel, [`REFERENCE_SIDE`]). The sweep ([`sweep`]) is stratified 1, 4, 9, 16, 36 and 64 samples and
//! adaptive down to 4, 16, 64 and 256 squares per pixel at the contrast of 8-bit output (1/255). Each
//! configuration is timed like the depth sweep (median of `runs` interleaved renders) and compared with
//! the reference on 8-bit sRGB codes ([`compare`]); its cost is the rays it traced per pixel (all rays:
//! primary, reflection, refraction, shadow).
//!
//! The **saving** of an adaptive configuration is the number of rays per pixel stratified sampling
//! needs for the same RMSE, over the adaptive configuration's own: the stratified points, sorted by rays,
//! are interpolated linearly in log rays against log RMSE ([`equal_error_rays`]). Where the adaptive
//! error is below every stratified point of the sweep the saving is a lower bound (stratified would need
//! more than its densest grid); where it is above all of them there is none (it is worse than one ray
//! per pixel).

use std::fmt::Write as _;
use std::path::Path;

use indicatif::ProgressBar;
use snell_core::{Antialias, Stats, DEFAULT_CONTRAST};

use crate::bench::{
    compare, csv_field, fmt_ms, median, scene_name, time_render, with_renderers, BenchOptions,
};
use crate::bench::{ErrorMetrics, BENCH_RAYS};
use crate::load::{read_scene_file, CliError};
use crate::output::LinearImage;

/// Cells per side of the reference's stratified grid: 16 x 16 = 256 rays per pixel.
pub const REFERENCE_SIDE: u8 = 16;

/// The stratified sample counts of the full sweep.
pub const STRATIFIED: [u32; 6] = [1, 4, 9, 16, 36, 64];

/// The adaptive sample counts (squares per pixel at the finest) of the full sweep.
pub const ADAPTIVE: [u32; 4] = [4, 16, 64, 256];

fn settings(stratified: &[u32], adaptive: &[u32]) -> Vec<Antialias<f64>> {
    let s = stratified
        .iter()
        .map(|&n| Antialias::stratified(n).expect("a square number of samples"));
    let a = adaptive
        .iter()
        .map(|&n| Antialias::adaptive(n, DEFAULT_CONTRAST).expect("a power of 4 of samples"));
    s.chain(a).collect()
}

/// The full sweep: [`STRATIFIED`] and [`ADAPTIVE`], 10 configurations.
pub fn sweep() -> Vec<Antialias<f64>> {
    settings(&STRATIFIED, &ADAPTIVE)
}

/// A reduced sweep for tests: stratified 1, 4 and 16, adaptive 4 and 16.
pub fn quick_sweep() -> Vec<Antialias<f64>> {
    settings(&[1, 4, 16], &[4, 16])
}

/// The reference setting.
pub fn reference() -> Antialias<f64> {
    Antialias::Stratified {
        side: REFERENCE_SIDE,
    }
}

/// `stratified`, `adaptive`.
pub fn mode_name(a: &Antialias<f64>) -> &'static str {
    match a {
        Antialias::Stratified { .. } => "stratified",
        Antialias::Adaptive { .. } => "adaptive",
    }
}

/// `stratified 16`, `adaptive 64`.
pub fn short(a: &Antialias<f64>) -> String {
    format!("{} {}", mode_name(a), a.samples())
}

/// Stratified rays at equal error over an adaptive configuration's rays.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Saving {
    /// The ratio, from stratified points on both sides of the adaptive error.
    Ratio(f64),
    /// More than this: the adaptive error is below every stratified point (the ratio is that of the
    /// densest one).
    AtLeast(f64),
}

impl Saving {
    /// `3.2x` or `> 5.1x`.
    pub fn label(&self) -> String {
        match self {
            Saving::Ratio(r) => format!("{r:.2}x"),
            Saving::AtLeast(r) => format!("> {r:.2}x"),
        }
    }
}

/// One measured configuration of one scene.
#[derive(Clone, Debug, PartialEq)]
pub struct AaMeasurement {
    /// The sampling setting.
    pub antialias: Antialias<f64>,
    /// True for the reference render (rendered once, untimed).
    pub reference: bool,
    /// Every run's render time in seconds (empty for the reference).
    pub times: Vec<f64>,
    /// Counters of one run.
    pub stats: Stats,
    /// Error against the reference.
    pub error: ErrorMetrics,
    /// Stratified rays per pixel at this RMSE (adaptive configurations).
    pub equal_error_rays: Option<f64>,
    /// What adaptive sampling saves here (adaptive configurations).
    pub saving: Option<Saving>,
}

impl AaMeasurement {
    /// Median render time in seconds (0 for the reference).
    pub fn median(&self) -> f64 {
        median(&self.times)
    }

    /// All rays traced per pixel.
    pub fn rays_per_pixel(&self) -> f64 {
        self.stats.total_rays() as f64 / self.stats.pixels.max(1) as f64
    }

    /// Primary (camera) rays per pixel.
    pub fn primary_per_pixel(&self) -> f64 {
        self.stats.primary_rays as f64 / self.stats.pixels.max(1) as f64
    }
}

/// The antialiasing measurements of one scene; the reference is first.
#[derive(Clone, Debug, PartialEq)]
pub struct AaResult {
    /// The scene's name (its file stem).
    pub name: String,
    /// Image size rendered.
    pub width: u32,
    /// Image size rendered.
    pub height: u32,
    /// Reference first, then the sweep in order.
    pub rows: Vec<AaMeasurement>,
}

/// For stratified points `(rays per pixel, RMSE)`, the rays at which the stratified error would be
/// `rmse`: interpolated between the two neighbouring points (sorted by rays) whose errors bracket it,
/// linearly in `log rays` against `log RMSE` (linearly in RMSE where an error is 0). `Err(densest)` with
/// the rays of the densest point when `rmse` is below every point; `None` when it is above every point.
pub fn equal_error_rays(points: &[(f64, f64)], rmse: f64) -> Option<Result<f64, f64>> {
    let mut p: Vec<(f64, f64)> = points.to_vec();
    p.sort_by(|a, b| a.0.total_cmp(&b.0));
    for w in p.windows(2) {
        let ((r0, e0), (r1, e1)) = (w[0], w[1]);
        if e0 >= rmse && rmse >= e1 && e0 > e1 {
            let t = if e1 > 0.0 && rmse > 0.0 {
                (e0.ln() - rmse.ln()) / (e0.ln() - e1.ln())
            } else {
                (e0 - rmse) / (e0 - e1)
            };
            return Some(Ok((r0.ln() + t * (r1.ln() - r0.ln())).exp()));
        }
    }
    let (min_e, densest) = p.iter().fold((f64::INFINITY, 0.0), |(e, r), &(r2, e2)| {
        if e2 < e || (e2 == e && r2 > r) {
            (e2, r2)
        } else {
            (e, r)
        }
    });
    if p.is_empty() {
        None
    } else if rmse < min_e {
        Some(Err(densest))
    } else if p.iter().any(|&(_, e)| e == rmse) {
        p.iter().find(|&&(_, e)| e == rmse).map(|&(r, _)| Ok(r))
    } else {
        None
    }
}

/// Renders per scene: every configuration `runs` times, and the reference once.
pub fn renders_per_scene(opts: &BenchOptions) -> u64 {
    let n = if opts.quick {
        quick_sweep().len()
    } else {
        sweep().len()
    };
    n as u64 * opts.runs.max(1) as u64 + 1
}

/// Benchmarks one scene file's antialiasing.
///
/// # Errors
/// If the scene cannot be read, parsed or rendered.
pub fn bench_scene(
    path: &Path,
    opts: &BenchOptions,
    bar: &ProgressBar,
) -> Result<AaResult, CliError> {
    let src = read_scene_file(path)?;
    let file = path.display().to_string();
    let name = scene_name(path);
    let mut configs = vec![reference()];
    configs.extend(if opts.quick { quick_sweep() } else { sweep() });
    let mut rows: Vec<AaMeasurement> = configs
        .iter()
        .enumerate()
        .map(|(i, a)| AaMeasurement {
            antialias: *a,
            reference: i == 0,
            times: Vec::new(),
            stats: Stats::default(),
            error: ErrorMetrics::default(),
            equal_error_rays: None,
            saving: None,
        })
        .collect();
    let (width, height) = with_renderers::<f64, _>(
        &file,
        &src,
        configs.len(),
        opts.size,
        |k, mut s| {
            s.antialias = configs[k];
            s
        },
        |wh, r| {
            bar.set_message(format!("{name} {} (reference)", short(&configs[0])));
            let (_, reference, stats): (f64, LinearImage, Stats) =
                time_render(&file, &r[0], wh, opts.threads)?;
            bar.inc(1);
            rows[0].stats = stats;
            rows[0].error = compare(&reference, &reference);
            for round in 0..opts.runs.max(1) {
                for (k, m) in rows.iter_mut().enumerate().skip(1) {
                    bar.set_message(format!("{name} {}", short(&configs[k])));
                    let (secs, img, stats) = time_render(&file, &r[k], wh, opts.threads)?;
                    bar.inc(1);
                    m.times.push(secs);
                    if round == 0 {
                        m.error = compare(&reference, &img);
                        m.stats = stats;
                    }
                }
            }
            Ok(wh)
        },
    )?;
    let stratified: Vec<(f64, f64)> = rows
        .iter()
        .filter(|m| !m.reference && matches!(m.antialias, Antialias::Stratified { .. }))
        .map(|m| (m.rays_per_pixel(), m.error.rmse_srgb8))
        .collect();
    for m in rows.iter_mut() {
        if let Antialias::Adaptive { .. } = m.antialias {
            let own = m.rays_per_pixel();
            match equal_error_rays(&stratified, m.error.rmse_srgb8) {
                Some(Ok(r)) => {
                    m.equal_error_rays = Some(r);
                    m.saving = Some(Saving::Ratio(r / own));
                }
                Some(Err(densest)) => m.saving = Some(Saving::AtLeast(densest / own)),
                None => {}
            }
        }
    }
    Ok(AaResult {
        name,
        width,
        height,
        rows,
    })
}

/// The columns of `antialias.csv`, in order.
pub const CSV_COLUMNS: [&str; 22] = [
    "scene",
    "width",
    "height",
    "mode",
    "samples",
    "reference",
    "runs",
    "threads",
    "time_ms_median",
    "time_ms_min",
    "time_ms_max",
    "rays",
    "primary_rays",
    "rays_per_pixel",
    "primary_per_pixel",
    "rmse_srgb8",
    "psnr_db",
    "max_abs_srgb8",
    "frac_over_one_step",
    "rmse_linear",
    "stratified_rays_at_equal_rmse",
    "saving",
];

/// One CSV row per scene and configuration (the reference included), under a header of
/// [`CSV_COLUMNS`].
pub fn to_csv(results: &[AaResult], opts: &BenchOptions) -> String {
    let mut s = CSV_COLUMNS.join(",");
    s.push('\n');
    for r in results {
        for m in &r.rows {
            let ms = |v: f64| format!("{:.4}", v * 1e3);
            let min = m.times.iter().copied().fold(f64::INFINITY, f64::min);
            let max = m.times.iter().copied().fold(0.0, f64::max);
            let min = if min.is_finite() { min } else { 0.0 };
            let e = &m.error;
            let fields = [
                csv_field(&r.name),
                r.width.to_string(),
                r.height.to_string(),
                mode_name(&m.antialias).to_string(),
                m.antialias.samples().to_string(),
                m.reference.to_string(),
                m.times.len().to_string(),
                opts.threads.to_string(),
                ms(m.median()),
                ms(min),
                ms(max),
                m.stats.total_rays().to_string(),
                m.stats.primary_rays.to_string(),
                format!("{:.4}", m.rays_per_pixel()),
                format!("{:.4}", m.primary_per_pixel()),
                format!("{:.5}", e.rmse_srgb8),
                if e.psnr_db.is_finite() {
                    format!("{:.2}", e.psnr_db)
                } else {
                    "inf".to_string()
                },
                e.max_abs_srgb8.to_string(),
                format!("{:.6}", e.frac_over_one_step),
                format!("{:.7}", e.rmse_linear),
                m.equal_error_rays
                    .map_or_else(String::new, |r| format!("{r:.4}")),
                m.saving.map_or_else(String::new, |s| s.label()),
            ];
            s.push_str(&fields.join(","));
            s.push('\n');
        }
    }
    s
}

/// The antialiasing section of `bench.md`: what was measured, a summary of the savings, and every
/// configuration of every scene.
pub fn to_markdown(results: &[AaResult], opts: &BenchOptions) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "## Antialiasing\n\n\
         Each scene with its own settings in f64; only the sampling differs. Reference: stratified \
         {REFERENCE_SIDE}x{REFERENCE_SIDE} ({} rays through each pixel). Error: against the reference, \
         on 8-bit sRGB codes. Rays per pixel: every ray traced (primary, reflection, refraction, \
         shadow) over the pixels; primary: camera rays only. Time: median of {} render{}, {} \
         thread{}. Saving: the rays per pixel stratified sampling needs for the same RMSE \
         (interpolated between the stratified points, log rays against log RMSE) over the adaptive \
         configuration's; `>`: the adaptive error is below every stratified point, so the saving is at \
         least that of the densest one.\n",
        REFERENCE_SIDE as u32 * REFERENCE_SIDE as u32,
        opts.runs.max(1),
        if opts.runs > 1 { "s" } else { "" },
        opts.threads,
        if opts.threads == 1 { "" } else { "s" }
    );
    let adaptive: Vec<Antialias<f64>> = results
        .first()
        .map(|r| {
            r.rows
                .iter()
                .filter(|m| matches!(m.antialias, Antialias::Adaptive { .. }))
                .map(|m| m.antialias)
                .collect()
        })
        .unwrap_or_default();
    s.push_str("| scene | size |");
    for a in &adaptive {
        let _ = write!(s, " {}: RMSE, rays/px, saving |", short(a));
    }
    s.push_str("\n|---|---|");
    for _ in &adaptive {
        s.push_str("---|");
    }
    s.push('\n');
    for r in results {
        let _ = write!(s, "| {} | {}x{} |", r.name, r.width, r.height);
        for a in &adaptive {
            match r.rows.iter().find(|m| m.antialias == *a) {
                Some(m) => {
                    let _ = write!(
                        s,
                        " {:.3}, {:.2}, {} |",
                        m.error.rmse_srgb8,
                        m.rays_per_pixel(),
                        m.saving.map_or_else(|| "-".to_string(), |v| v.label())
                    );
                }
                None => s.push_str(" |"),
            }
        }
        s.push('\n');
    }
    for r in results {
        let _ = writeln!(s, "\n### {} ({}x{})\n", r.name, r.width, r.height);
        s.push_str(
            "| sampling | rays/px | primary/px | time (ms) | RMSE | PSNR (dB) | max | > 1 step | \
             stratified rays/px at equal RMSE | saving |\n\
             |---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
        );
        for m in &r.rows {
            let e = &m.error;
            let _ = writeln!(
                s,
                "| {}{} | {:.2} | {:.2} | {} | {:.3} | {} | {} | {:.2} % | {} | {} |",
                short(&m.antialias),
                if m.reference { " (reference)" } else { "" },
                m.rays_per_pixel(),
                m.primary_per_pixel(),
                if m.reference {
                    "-".to_string()
                } else {
                    fmt_ms(m.median())
                },
                e.rmse_srgb8,
                if e.psnr_db.is_finite() {
                    format!("{:.1}", e.psnr_db)
                } else {
                    "∞".to_string()
                },
                e.max_abs_srgb8,
                e.frac_over_one_step * 100.0,
                m.equal_error_rays
                    .map_or_else(|| "-".to_string(), |r| format!("{r:.2}")),
                m.saving.map_or_else(|| "-".to_string(), |v| v.label()),
            );
        }
    }
    s
}

/// The ray stack of the bench's renderers is deep enough for every example.
const _: () = assert!(BENCH_RAYS >= 16);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweeps() {
        let s = sweep();
        assert_eq!(s.len(), 10);
        assert_eq!(
            s.iter().map(|a| a.samples()).collect::<Vec<_>>(),
            [1, 4, 9, 16, 36, 64, 4, 16, 64, 256]
        );
        assert_eq!(quick_sweep().len(), 5);
        assert_eq!(reference().samples(), 256);
    }

    #[test]
    fn equal_error_rays_interpolates_log_log() {
        // Error halves for every fourfold increase of rays: rmse = 8 / sqrt(rays).
        let pts = [(1.0, 8.0), (4.0, 4.0), (16.0, 2.0), (64.0, 1.0)];
        let r = equal_error_rays(&pts, 8.0 / 32f64.sqrt()).unwrap().unwrap();
        assert!((r - 32.0).abs() < 1e-9, "{r}");
        let r = equal_error_rays(&pts, 4.0).unwrap().unwrap();
        assert!((r - 4.0).abs() < 1e-9, "{r}");
        // Below every point: at least the densest; above every point: none.
        assert_eq!(equal_error_rays(&pts, 0.5), Some(Err(64.0)));
        assert_eq!(equal_error_rays(&pts, 9.0), None);
        // A zero error interpolates linearly in RMSE.
        let r = equal_error_rays(&[(1.0, 2.0), (4.0, 0.0)], 1.0)
            .unwrap()
            .unwrap();
        assert!((r - 2.0).abs() < 1e-9, "{r}");
        // Unsorted input.
        let r = equal_error_rays(&[(16.0, 2.0), (1.0, 8.0), (4.0, 4.0)], 3.0)
            .unwrap()
            .unwrap();
        assert!(r > 4.0 && r < 16.0);
        assert_eq!(equal_error_rays(&[], 1.0), None);
    }

    #[test]
    fn saving_labels() {
        assert_eq!(Saving::Ratio(3.214).label(), "3.21x");
        assert_eq!(Saving::AtLeast(5.0).label(), "> 5.00x");
    }
}
