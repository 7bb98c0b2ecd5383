//! `snell bench`: render time against error, over numeric types, Fresnel models, depths and cut-offs.
//!
//! For each scene the sweep renders every [`Config`] of [`sweep`] (3 numeric types x 2 Fresnel models x
//! depths 1 to 8 x minimum contributions 0, 1/255, 1/64 = 144 configurations; [`quick_sweep`] for tests)
//! plus the [reference](reference_config), and measures:
//! - **time**: the median over `runs` renders of [`render_image`] alone (the scene is parsed and its BVH
//!   built once per numeric type, outside the timing), on `threads` worker threads (1 by default). The
//!   runs are interleaved, one round over every configuration after another, so that a change in the
//!   machine's load is shared by all configurations;
//! - **error** against the reference, which is the most accurate render the tracer makes: f64, exact
//!   Fresnel, full depth ([`full_depth`]: 16, or the scene's own `max_depth` if larger) and no pruning
//!   (minimum contribution 0). The errors are measured on what the PNG holds, 8-bit sRGB codes (radiance
//!   clamped to `[0, 1]`, IEC 61966-2-1 transfer, [`to_srgb8`]): RMSE over all channels, PSNR from it, the
//!   largest absolute difference, and the fraction of pixels with a channel more than one code away. The
//!   RMSE of the clamped linear radiance is given as well, because it still sees differences too small to
//!   change a code (f32 against f64).
//!
//! A configuration is on the **Pareto front** of its scene when no other configuration is at least as fast
//! and at least as accurate (8-bit RMSE) and strictly better in one of the two ([`pareto_front`]).
//!
//! [`run`] writes `bench.csv`, `bench.md` and one `pareto-SCENE.png` per scene into the output directory,
//! each atomically ([`write_atomic`]).

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Once;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use snell_core::{
    bvh, Antialias, Bvh, BvhNode, FresnelModel, Real, RenderSettings, Renderer, Stats,
    FLAT_LIST_MAX,
};

use crate::load::{read_scene_file, with_scene, CliError};
use crate::output::{save_png, to_srgb8, write_atomic, LinearImage};
use crate::render::{render_image, RenderOptions};

/// The numeric type a configuration traces in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Numeric {
    /// `f64`.
    F64,
    /// `f32`.
    F32,
    /// Q16.16 fixed point ([`snell_core::Fixed`]).
    Fixed,
}

impl Numeric {
    /// Every numeric type, most accurate first.
    pub const ALL: [Numeric; 3] = [Numeric::F64, Numeric::F32, Numeric::Fixed];

    /// The name used on the command line and in the outputs.
    pub fn name(self) -> &'static str {
        match self {
            Numeric::F64 => "f64",
            Numeric::F32 => "f32",
            Numeric::Fixed => "fixed",
        }
    }
}

/// The name of a Fresnel model as the scene language spells it.
pub fn fresnel_name(m: FresnelModel) -> &'static str {
    match m {
        FresnelModel::Exact => "exact",
        FresnelModel::Schlick => "schlick",
    }
}

/// A minimum contribution, with the label it is shown with.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cutoff {
    /// As written in the outputs (`0`, `1/255`, `1/64`).
    pub label: &'static str,
    /// The value.
    pub value: f64,
}

/// The minimum contributions of the sweep: no pruning, one 8-bit step, four steps.
pub const CUTOFFS: [Cutoff; 3] = [
    Cutoff {
        label: "0",
        value: 0.0,
    },
    Cutoff {
        label: "1/255",
        value: 1.0 / 255.0,
    },
    Cutoff {
        label: "1/64",
        value: 1.0 / 64.0,
    },
];

/// The depths of the full sweep.
pub const DEPTHS: std::ops::RangeInclusive<u8> = 1..=8;

/// The reference depth for scenes that ask for less: see [`full_depth`].
pub const REFERENCE_DEPTH: u8 = 16;

/// Capacity of the ray stack in the benchmark's renderers. A depth-first trace needs `depth + 1` entries, so
/// this allows depths up to 31 (the default renderer's 16 would overflow at the reference depth).
pub const BENCH_RAYS: usize = 32;

/// The longer side of the default image; the other follows the scene's aspect ratio.
pub const DEFAULT_LONG_SIDE: u32 = 160;

/// One point of the sweep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Config {
    /// Numeric type.
    pub numeric: Numeric,
    /// Fresnel model.
    pub fresnel: FresnelModel,
    /// Maximum depth (bounces after the primary ray).
    pub max_depth: u8,
    /// Minimum contribution.
    pub cutoff: Cutoff,
}

impl Config {
    /// `f32 schlick d4 1/255`: a short name for progress messages.
    pub fn short(&self) -> String {
        format!(
            "{} {} d{} {}",
            self.numeric.name(),
            fresnel_name(self.fresnel),
            self.max_depth,
            self.cutoff.label
        )
    }
}

/// The full sweep: every numeric type x Fresnel model x depth 1 to 8 x cut-off, 144 configurations.
pub fn sweep() -> Vec<Config> {
    grid(
        &Numeric::ALL,
        DEPTHS.collect::<Vec<_>>().as_slice(),
        &CUTOFFS,
    )
}

/// A reduced sweep for tests: every numeric type and Fresnel model, depths 1 and 2, cut-offs 0 and 1/64
/// (24 configurations).
pub fn quick_sweep() -> Vec<Config> {
    grid(&Numeric::ALL, &[1, 2], &[CUTOFFS[0], CUTOFFS[2]])
}

fn grid(numerics: &[Numeric], depths: &[u8], cutoffs: &[Cutoff]) -> Vec<Config> {
    let mut out = Vec::new();
    for &numeric in numerics {
        for fresnel in [FresnelModel::Exact, FresnelModel::Schlick] {
            for &max_depth in depths {
                for &cutoff in cutoffs {
                    out.push(Config {
                        numeric,
                        fresnel,
                        max_depth,
                        cutoff,
                    });
                }
            }
        }
    }
    out
}

/// The depth of the reference: [`REFERENCE_DEPTH`], or the scene's own `max_depth` if larger, at most
/// `BENCH_RAYS - 1`.
pub fn full_depth(scene_depth: u8) -> u8 {
    scene_depth.max(REFERENCE_DEPTH).min(BENCH_RAYS as u8 - 1)
}

/// The reference configuration: f64, exact Fresnel, [`full_depth`], no pruning.
pub fn reference_config(scene_depth: u8) -> Config {
    Config {
        numeric: Numeric::F64,
        fresnel: FresnelModel::Exact,
        max_depth: full_depth(scene_depth),
        cutoff: CUTOFFS[0],
    }
}

/// The default image size for a scene of `width x height`: the longer side [`DEFAULT_LONG_SIDE`], the
/// aspect ratio kept.
pub fn default_size(width: u32, height: u32) -> (u32, u32) {
    let long = DEFAULT_LONG_SIDE as u64;
    let (w, h) = (width.max(1) as u64, height.max(1) as u64);
    let scaled = |a: u64, b: u64| ((a * long + b / 2) / b).max(1) as u32;
    if w >= h {
        (DEFAULT_LONG_SIDE, scaled(h, w))
    } else {
        (scaled(w, h), DEFAULT_LONG_SIDE)
    }
}

/// How an image differs from the reference.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ErrorMetrics {
    /// Root mean square difference of the 8-bit sRGB codes, over all pixels and channels.
    pub rmse_srgb8: f64,
    /// Peak signal-to-noise ratio in dB, `20 log10(255 / rmse_srgb8)`; infinite for identical images.
    pub psnr_db: f64,
    /// Largest absolute difference of an 8-bit sRGB code.
    pub max_abs_srgb8: u8,
    /// Fraction of pixels with a channel more than one 8-bit code away from the reference.
    pub frac_over_one_step: f64,
    /// Root mean square difference of the linear radiance clamped to `[0, 1]`.
    pub rmse_linear: f64,
}

/// Compares `img` with `reference` (same size).
///
/// # Panics
/// If the two images differ in size.
pub fn compare(reference: &LinearImage, img: &LinearImage) -> ErrorMetrics {
    assert_eq!(
        (reference.width, reference.height),
        (img.width, img.height),
        "images of different sizes"
    );
    let n = reference.pixels.len();
    if n == 0 {
        return ErrorMetrics {
            psnr_db: f64::INFINITY,
            ..ErrorMetrics::default()
        };
    }
    let clamp = |v: f32| {
        if v.is_nan() {
            0.0
        } else {
            v.clamp(0.0, 1.0) as f64
        }
    };
    let (mut sq8, mut sq_lin) = (0f64, 0f64);
    let mut max_abs = 0u8;
    let mut over = 0usize;
    for (a, b) in reference.pixels.iter().zip(&img.pixels) {
        let mut pixel_over = false;
        for c in 0..3 {
            let d = to_srgb8(a[c]).abs_diff(to_srgb8(b[c]));
            sq8 += (d as f64) * (d as f64);
            max_abs = max_abs.max(d);
            pixel_over |= d > 1;
            let dl = clamp(a[c]) - clamp(b[c]);
            sq_lin += dl * dl;
        }
        over += pixel_over as usize;
    }
    let samples = (3 * n) as f64;
    let rmse_srgb8 = (sq8 / samples).sqrt();
    ErrorMetrics {
        rmse_srgb8,
        psnr_db: if rmse_srgb8 > 0.0 {
            20.0 * (255.0 / rmse_srgb8).log10()
        } else {
            f64::INFINITY
        },
        max_abs_srgb8: max_abs,
        frac_over_one_step: over as f64 / n as f64,
        rmse_linear: (sq_lin / samples).sqrt(),
    }
}

/// The median of `v` (the mean of the middle two for an even count; 0 for none).
pub fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let m = s.len() / 2;
    if s.len() % 2 == 1 {
        s[m]
    } else {
        0.5 * (s[m - 1] + s[m])
    }
}

/// For points `(time, error)`, which are on the Pareto front: no other point is at least as fast and at
/// least as accurate and strictly better in one. Equal points are both on the front.
pub fn pareto_front(points: &[(f64, f64)]) -> Vec<bool> {
    points
        .iter()
        .map(|&(t, e)| {
            !points
                .iter()
                .any(|&(t2, e2)| t2 <= t && e2 <= e && (t2 < t || e2 < e))
        })
        .collect()
}

/// One measured configuration of one scene.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// What was rendered.
    pub config: Config,
    /// True for the reference render.
    pub reference: bool,
    /// Every run's render time in seconds.
    pub times: Vec<f64>,
    /// Counters of one run (every run traces the same rays).
    pub stats: Stats,
    /// Error against the reference.
    pub error: ErrorMetrics,
    /// On the scene's Pareto front of time against 8-bit RMSE.
    pub pareto: bool,
}

impl Measurement {
    /// Median render time in seconds.
    pub fn median(&self) -> f64 {
        median(&self.times)
    }
}

/// Every measurement of one scene; the reference is first.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneResult {
    /// The scene's name (its file stem).
    pub name: String,
    /// The scene file as given.
    pub file: String,
    /// Image size rendered.
    pub width: u32,
    /// Image size rendered.
    pub height: u32,
    /// Reference first, then the sweep in order.
    pub rows: Vec<Measurement>,
}

impl SceneResult {
    /// The reference measurement.
    pub fn reference(&self) -> &Measurement {
        &self.rows[0]
    }
}

/// What `snell bench` does.
#[derive(Clone, Debug)]
pub struct BenchOptions {
    /// Image size for every scene; `None` scales each scene's own ([`default_size`]).
    pub size: Option<(u32, u32)>,
    /// Renders per configuration; the time is their median.
    pub runs: u32,
    /// Worker threads per render.
    pub threads: usize,
    /// Output directory (created if missing).
    pub out: PathBuf,
    /// The reduced sweep ([`quick_sweep`], [`crate::bench_aa::quick_sweep`]).
    pub quick: bool,
    /// Which sweeps to run.
    pub sweep: Sweep,
    /// Draw a progress bar on standard error.
    pub progress: bool,
    /// The command line, recorded in `bench.md`.
    pub command: String,
}

/// Which sweeps [`run`] measures.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Sweep {
    /// Both.
    #[default]
    All,
    /// Numeric types, Fresnel models, depths and cut-offs against the full-depth reference
    /// (`bench.csv`, the Pareto charts).
    Depth,
    /// Stratified and adaptive sampling against the 16 x 16 reference ([`crate::bench_aa`],
    /// `antialias.csv`).
    Antialias,
}

impl Sweep {
    fn depth(self) -> bool {
        self != Sweep::Antialias
    }
    fn antialias(self) -> bool {
        self != Sweep::Depth
    }
}

/// What [`run`] measured: the depth sweep and the antialiasing sweep of every scene (each empty when
/// not run).
#[derive(Clone, Debug, PartialEq)]
pub struct BenchResults {
    /// The depth sweep.
    pub depth: Vec<SceneResult>,
    /// The antialiasing sweep.
    pub antialias: Vec<crate::bench_aa::AaResult>,
}

/// Every `.snl` file in `dir`, sorted by name.
///
/// # Errors
/// If the directory cannot be read or holds no scene.
pub fn scenes_in(dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    let entries = std::fs::read_dir(dir).map_err(|e| {
        CliError::new(format!(
            "{}: error: cannot list scenes: {e} (give scene files, or run from the repository root)",
            dir.display()
        ))
    })?;
    let mut out: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "snl"))
        .collect();
    out.sort();
    if out.is_empty() {
        return Err(CliError::new(format!(
            "{}: error: no .snl scenes here",
            dir.display()
        )));
    }
    Ok(out)
}

/// A renderer for every configuration, of one numeric type.
type Renderers<'s, 'a, R> = [Renderer<'s, 'a, R, BENCH_RAYS>];

/// Parses `src` as `R`, makes a renderer for each configuration (the scene's settings replaced by the
/// configuration's; one BVH shared by all) and runs `f` on them with the image size to render.
fn with_config_renderers<R: Real, T>(
    file: &str,
    src: &str,
    configs: &[Config],
    size: Option<(u32, u32)>,
    f: impl FnOnce((u32, u32), &Renderers<'_, '_, R>) -> Result<T, CliError>,
) -> Result<T, CliError> {
    with_renderers(
        file,
        src,
        configs.len(),
        size,
        |k, _| {
            let cfg = &configs[k];
            RenderSettings {
                max_depth: cfg.max_depth,
                min_contribution: R::from_f64(cfg.cutoff.value),
                fresnel: cfg.fresnel,
                antialias: Antialias::ONE_SAMPLE,
            }
        },
        f,
    )
}

/// Parses `src` as `R`, makes `n` renderers, the `k`-th with the settings `settings(k, scene's)` (one
/// BVH shared by all), and runs `f` on them with the image size to render.
pub(crate) fn with_renderers<R: Real, T>(
    file: &str,
    src: &str,
    n: usize,
    size: Option<(u32, u32)>,
    settings: impl Fn(usize, RenderSettings<R>) -> RenderSettings<R>,
    f: impl FnOnce((u32, u32), &Renderers<'_, '_, R>) -> Result<T, CliError>,
) -> Result<T, CliError> {
    with_scene::<R, _>(file, src, |parsed| {
        let wh = size.unwrap_or_else(|| default_size(parsed.width, parsed.height));
        // A reference, a render and the reference's first copy in linear f32 at once (12 bytes a pixel
        // each), the PNG's bytes besides.
        crate::render::check_memory(file, wh.0, wh.1, 3 * 12 + 3, "benchmark")?;
        let err = |e: &dyn std::fmt::Display| CliError::new(format!("{file}: error: {e}"));
        let objects = parsed.scene.objects;
        // As `AccelStorage::renderer` does: a BVH only above the flat-list threshold; built once for
        // every configuration (it depends on the objects alone).
        let use_bvh = objects.len() > FLAT_LIST_MAX;
        let (nodes_len, indices_len) = if use_bvh {
            bvh::storage_for(objects.len())
        } else {
            (0, 0)
        };
        let mut nodes: Vec<BvhNode<R>> = vec![BvhNode::default(); nodes_len];
        let mut indices: Vec<u32> = vec![0; indices_len];
        let accel: Option<Bvh<'_, R>> = if use_bvh {
            Some(Bvh::build(objects, &mut nodes, &mut indices).map_err(|e| err(&e))?)
        } else {
            None
        };
        let scenes: Vec<_> = (0..n)
            .map(|k| {
                let mut scene = parsed.scene;
                scene.settings = settings(k, scene.settings);
                scene
            })
            .collect();
        let renderers = scenes
            .iter()
            .map(|scene| match accel {
                Some(b) => Renderer::<R, BENCH_RAYS>::with_bvh(scene, b),
                None => Renderer::<R, BENCH_RAYS>::new(scene),
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| err(&e))?;
        f(wh, &renderers)
    })
}

/// One timed render: seconds, image, counters.
pub(crate) fn time_render<R: Real>(
    file: &str,
    r: &Renderer<'_, '_, R, BENCH_RAYS>,
    (w, h): (u32, u32),
    threads: usize,
) -> Result<(f64, LinearImage, Stats), CliError> {
    let opts = RenderOptions {
        threads: Some(threads),
        progress: false,
    };
    let start = Instant::now();
    let (img, stats) =
        render_image(r, w, h, opts).map_err(|e| CliError::new(format!("{file}: error: {e}")))?;
    Ok((start.elapsed().as_secs_f64(), img, stats))
}

/// A scene's name in tables and file names: its file name without the extension.
pub(crate) fn scene_name(path: &Path) -> String {
    path.file_stem()
        .map_or_else(|| "scene".to_string(), |s| s.to_string_lossy().into_owned())
}

/// Benchmarks one scene file. The runs are interleaved: each round renders every configuration once, so
/// that a change in the machine's load falls on all configurations alike rather than on a few.
///
/// # Errors
/// If the scene cannot be read, parsed or rendered in one of the numeric types.
pub fn bench_scene(
    path: &Path,
    opts: &BenchOptions,
    bar: &ProgressBar,
) -> Result<SceneResult, CliError> {
    let src = read_scene_file(path)?;
    let file = path.display().to_string();
    let name = scene_name(path);
    let scene_depth = with_scene::<f64, _>(&file, &src, |p| Ok(p.scene.settings.max_depth))?;
    // Row 0 is the reference; the sweep follows in order.
    let mut configs = vec![reference_config(scene_depth)];
    configs.extend(if opts.quick { quick_sweep() } else { sweep() });
    let of = |n: Numeric| -> (Vec<usize>, Vec<Config>) {
        configs
            .iter()
            .enumerate()
            .filter(|(_, c)| c.numeric == n)
            .map(|(i, c)| (i, *c))
            .unzip()
    };
    let (rows64, cfg64) = of(Numeric::F64);
    let (rows32, cfg32) = of(Numeric::F32);
    let (rows_fx, cfg_fx) = of(Numeric::Fixed);
    let mut rows: Vec<Measurement> = configs
        .iter()
        .enumerate()
        .map(|(i, c)| Measurement {
            config: *c,
            reference: i == 0,
            times: Vec::with_capacity(opts.runs as usize),
            stats: Stats::default(),
            error: ErrorMetrics::default(),
            pareto: false,
        })
        .collect();
    let (width, height) =
        with_config_renderers::<f64, _>(&file, &src, &cfg64, opts.size, |wh, r64| {
            with_config_renderers::<f32, _>(&file, &src, &cfg32, opts.size, |_, r32| {
                with_config_renderers::<snell_core::Fixed, _>(
                    &file,
                    &src,
                    &cfg_fx,
                    opts.size,
                    |_, rfx| {
                        let mut reference: Option<LinearImage> = None;
                        for round in 0..opts.runs.max(1) {
                            let jobs = rows64.iter().zip(0..r64.len()).map(|(&row, k)| (row, 0, k));
                            let jobs = jobs.chain(
                                rows32.iter().zip(0..r32.len()).map(|(&row, k)| (row, 1, k)),
                            );
                            let jobs = jobs.chain(
                                rows_fx
                                    .iter()
                                    .zip(0..rfx.len())
                                    .map(|(&row, k)| (row, 2, k)),
                            );
                            for (row, ty, k) in jobs {
                                bar.set_message(format!("{} {}", name, configs[row].short()));
                                let (secs, img, stats) = match ty {
                                    0 => time_render(&file, &r64[k], wh, opts.threads)?,
                                    1 => time_render(&file, &r32[k], wh, opts.threads)?,
                                    _ => time_render(&file, &rfx[k], wh, opts.threads)?,
                                };
                                bar.inc(1);
                                let m = &mut rows[row];
                                m.times.push(secs);
                                if round == 0 {
                                    // Every run traces the same rays: the first one's image and counters stand
                                    // for all. The reference (row 0) comes first.
                                    let reference = reference.get_or_insert_with(|| img.clone());
                                    m.error = compare(reference, &img);
                                    m.stats = stats;
                                }
                            }
                        }
                        Ok(wh)
                    },
                )
            })
        })?;
    let points: Vec<(f64, f64)> = rows
        .iter()
        .map(|m| (m.median(), m.error.rmse_srgb8))
        .collect();
    for (m, on) in rows.iter_mut().zip(pareto_front(&points)) {
        m.pareto = on;
    }
    Ok(SceneResult {
        name,
        file,
        width,
        height,
        rows,
    })
}

/// Renders `(configurations + 1) x runs` images per scene.
fn renders_per_scene(opts: &BenchOptions) -> u64 {
    let configs = if opts.quick {
        quick_sweep().len()
    } else {
        sweep().len()
    };
    (configs as u64 + 1) * opts.runs.max(1) as u64
}

/// Benchmarks every scene and writes `bench.csv`, `pareto-SCENE.png` (depth sweep), `antialias.csv`
/// (antialiasing sweep) and `bench.md` (both) into `opts.out`.
///
/// # Errors
/// The first scene that fails, or a file that cannot be written.
pub fn run(scenes: &[PathBuf], opts: &BenchOptions) -> Result<BenchResults, CliError> {
    let out_err = |p: &Path, e: &dyn std::fmt::Display| {
        CliError::new(format!("{}: error: cannot write: {e}", p.display()))
    };
    std::fs::create_dir_all(&opts.out).map_err(|e| out_err(&opts.out, &e))?;
    let per_scene = if opts.sweep.depth() {
        renders_per_scene(opts)
    } else {
        0
    } + if opts.sweep.antialias() {
        crate::bench_aa::renders_per_scene(opts)
    } else {
        0
    };
    let bar = if opts.progress {
        let bar = ProgressBar::new(per_scene * scenes.len() as u64);
        bar.set_style(
            ProgressStyle::with_template(
                "{spinner} bench [{bar:30}] {pos}/{len} renders, {elapsed} ({eta} left) {msg}",
            )
            .expect("static progress template")
            .progress_chars("=> "),
        );
        bar
    } else {
        ProgressBar::hidden()
    };
    // Two scenes of the same name (from different folders) get distinct names and chart files.
    let unique = |taken: &dyn Fn(&str) -> bool, base: &str| {
        let mut name = base.to_string();
        let mut k = 2;
        while taken(&name) {
            name = format!("{base}-{k}");
            k += 1;
        }
        name
    };
    let mut results = BenchResults {
        depth: Vec::new(),
        antialias: Vec::new(),
    };
    for path in scenes {
        if opts.sweep.depth() {
            let mut r = bench_scene(path, opts, &bar)?;
            r.name = unique(&|n| results.depth.iter().any(|o| o.name == n), &r.name);
            results.depth.push(r);
        }
        if opts.sweep.antialias() {
            let mut r = crate::bench_aa::bench_scene(path, opts, &bar)?;
            r.name = unique(&|n| results.antialias.iter().any(|o| o.name == n), &r.name);
            results.antialias.push(r);
        }
    }
    bar.finish_and_clear();
    let mut md = to_markdown(&results.depth, opts);
    if opts.sweep.depth() {
        let csv_path = opts.out.join("bench.csv");
        let csv = to_csv(&results.depth, opts);
        write_atomic(&csv_path, |f| f.write_all(csv.as_bytes()))
            .map_err(|e| out_err(&csv_path, &e))?;
        for r in &results.depth {
            let p = opts.out.join(format!("pareto-{}.png", r.name));
            plot_pareto(r, opts, &p)?;
        }
    }
    if opts.sweep.antialias() {
        let csv_path = opts.out.join("antialias.csv");
        let csv = crate::bench_aa::to_csv(&results.antialias, opts);
        write_atomic(&csv_path, |f| f.write_all(csv.as_bytes()))
            .map_err(|e| out_err(&csv_path, &e))?;
        md.push('\n');
        md.push_str(&crate::bench_aa::to_markdown(&results.antialias, opts));
    }
    let md_path = opts.out.join("bench.md");
    write_atomic(&md_path, |f| f.write_all(md.as_bytes())).map_err(|e| out_err(&md_path, &e))?;
    Ok(results)
}

/// The CSV columns, in order.
pub const CSV_COLUMNS: [&str; 24] = [
    "scene",
    "width",
    "height",
    "numeric",
    "fresnel",
    "max_depth",
    "min_contribution",
    "min_contribution_value",
    "reference",
    "runs",
    "threads",
    "time_ms_median",
    "time_ms_min",
    "time_ms_max",
    "rays",
    "pruned_depth",
    "pruned_contribution",
    "saturations",
    "rmse_srgb8",
    "psnr_db",
    "max_abs_srgb8",
    "frac_over_one_step",
    "rmse_linear",
    "pareto",
];

pub(crate) fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

fn fmt_psnr(p: f64) -> String {
    if p.is_finite() {
        format!("{p:.2}")
    } else {
        "inf".to_string()
    }
}

/// One CSV row per scene and configuration (the reference included), under a header of [`CSV_COLUMNS`].
pub fn to_csv(results: &[SceneResult], opts: &BenchOptions) -> String {
    let mut s = CSV_COLUMNS.join(",");
    s.push('\n');
    for r in results {
        for m in &r.rows {
            let c = &m.config;
            let ms = |v: f64| format!("{:.4}", v * 1e3);
            let min = m.times.iter().copied().fold(f64::INFINITY, f64::min);
            let max = m.times.iter().copied().fold(0.0, f64::max);
            let e = &m.error;
            let fields = [
                csv_field(&r.name),
                r.width.to_string(),
                r.height.to_string(),
                c.numeric.name().to_string(),
                fresnel_name(c.fresnel).to_string(),
                c.max_depth.to_string(),
                c.cutoff.label.to_string(),
                format!("{:.8}", c.cutoff.value),
                m.reference.to_string(),
                m.times.len().to_string(),
                opts.threads.to_string(),
                ms(m.median()),
                ms(min),
                ms(max),
                m.stats.total_rays().to_string(),
                m.stats.pruned_depth.to_string(),
                m.stats.pruned_contribution.to_string(),
                m.stats.saturations.to_string(),
                format!("{:.5}", e.rmse_srgb8),
                fmt_psnr(e.psnr_db),
                e.max_abs_srgb8.to_string(),
                format!("{:.6}", e.frac_over_one_step),
                format!("{:.7}", e.rmse_linear),
                m.pareto.to_string(),
            ];
            s.push_str(&fields.join(","));
            s.push('\n');
        }
    }
    s
}

pub(crate) fn fmt_ms(secs: f64) -> String {
    let ms = secs * 1e3;
    if ms >= 100.0 {
        format!("{ms:.0}")
    } else if ms >= 10.0 {
        format!("{ms:.1}")
    } else {
        format!("{ms:.2}")
    }
}

/// The machine: logical CPUs and the processor's model name (Linux), for the record.
pub fn machine() -> String {
    let cpus = std::thread::available_parallelism().map_or(0, |n| n.get());
    let model = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown processor".to_string());
    format!("{cpus} logical CPUs, {model}")
}

fn md_row(out: &mut String, m: &Measurement, reference_time: f64, mark: bool) {
    let c = &m.config;
    let e = &m.error;
    let t = m.median();
    let name = if m.reference {
        format!("{} reference", c.numeric.name())
    } else {
        c.numeric.name().to_string()
    };
    if mark {
        out.push_str(if m.pareto { "| ◆ " } else { "| " });
    }
    let _ = writeln!(
        out,
        "| {} | {} | {} | {} | {} | {:.2} | {:.3} | {} | {} | {:.2} % |",
        name,
        fresnel_name(c.fresnel),
        c.max_depth,
        c.cutoff.label,
        fmt_ms(t),
        if t > 0.0 { reference_time / t } else { 0.0 },
        e.rmse_srgb8,
        if e.psnr_db.is_finite() {
            format!("{:.1}", e.psnr_db)
        } else {
            "∞".to_string()
        },
        e.max_abs_srgb8,
        e.frac_over_one_step * 100.0,
    );
}

const MD_HEADER: &str =
    "| numeric | Fresnel | depth | cut-off | time (ms) | speed-up | RMSE | PSNR (dB) | \
                         max | > 1 step |\n\
                         |---|---|---:|---|---:|---:|---:|---:|---:|---:|\n";

/// The Markdown report: the set-up, then per scene the Pareto front (fastest first) and every
/// configuration with the front marked ◆.
pub fn to_markdown(results: &[SceneResult], opts: &BenchOptions) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "Command: `{}`  ", opts.command);
    let _ = writeln!(s, "Machine: {}  ", machine());
    if results.is_empty() {
        return s;
    }
    let _ = writeln!(
        s,
        "Time: median of {} render{}, {} thread{}, the scene parsed once. Error: against f64, exact \
         Fresnel, full depth (16, or the scene's own if larger), no pruning; on 8-bit sRGB codes: RMSE, \
         PSNR, the largest difference (max) and the share of pixels more than one code away (> 1 step). \
         Speed-up is the reference's time over the configuration's. ◆: on the Pareto front of time \
         against RMSE.",
        opts.runs.max(1),
        if opts.runs > 1 { "s" } else { "" },
        opts.threads,
        if opts.threads == 1 { "" } else { "s" }
    );
    s.push('\n');
    s.push_str("| scene | size | reference (ms) | on the front | fastest with RMSE <= 0.5 |\n");
    s.push_str("|---|---|---:|---:|---|\n");
    for r in results {
        let rt = r.reference().median();
        let fastest = r
            .rows
            .iter()
            .filter(|m| m.error.rmse_srgb8 <= 0.5)
            .min_by(|a, b| a.median().total_cmp(&b.median()))
            .map_or_else(String::new, |m| {
                format!(
                    "{} ({} ms, {:.1}x, RMSE {:.3})",
                    if m.reference {
                        "reference".to_string()
                    } else {
                        m.config.short()
                    },
                    fmt_ms(m.median()),
                    rt / m.median(),
                    m.error.rmse_srgb8
                )
            });
        let _ = writeln!(
            s,
            "| {} | {}x{} | {} | {} of {} | {} |",
            r.name,
            r.width,
            r.height,
            fmt_ms(rt),
            r.rows.iter().filter(|m| m.pareto).count(),
            r.rows.len(),
            fastest
        );
    }
    s.push_str(
        "\nTime ratios, each the median over the configurations that differ in that one setting only \
         (below 1: faster):\n\n",
    );
    s.push_str(
        "| scene | f32 / f64 | fixed / f64 | Schlick / exact | cut-off 1/255 / 0 | cut-off 1/64 / 0 |\n",
    );
    s.push_str("|---|---:|---:|---:|---:|---:|\n");
    for r in results {
        let with_numeric = |n: Numeric| move |c: Config| Config { numeric: n, ..c };
        let f32_f64 = paired_ratio(r, |c| c.numeric == Numeric::F64, with_numeric(Numeric::F32));
        let fixed_f64 = paired_ratio(
            r,
            |c| c.numeric == Numeric::F64,
            with_numeric(Numeric::Fixed),
        );
        let schlick = paired_ratio(
            r,
            |c| c.fresnel == FresnelModel::Exact,
            |c| Config {
                fresnel: FresnelModel::Schlick,
                ..c
            },
        );
        let with_cutoff = |k: usize| {
            move |c: Config| Config {
                cutoff: CUTOFFS[k],
                ..c
            }
        };
        let no_cut = |c: &Config| c.cutoff.value == 0.0;
        let cut1 = paired_ratio(r, no_cut, with_cutoff(1));
        let cut2 = paired_ratio(r, no_cut, with_cutoff(2));
        let f = |v: Option<f64>| v.map_or_else(|| "-".to_string(), |v| format!("{v:.2}"));
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            r.name,
            f(f32_f64),
            f(fixed_f64),
            f(schlick),
            f(cut1),
            f(cut2)
        );
    }
    for r in results {
        let rt = r.reference().median();
        let c = r.reference().config;
        let _ = writeln!(
            s,
            "\n### {} ({}x{}; reference: f64, exact, depth {}, no pruning, {} ms)\n",
            r.name,
            r.width,
            r.height,
            c.max_depth,
            fmt_ms(rt)
        );
        s.push_str("Pareto front, fastest first:\n\n");
        s.push_str(MD_HEADER);
        let mut front: Vec<&Measurement> = r.rows.iter().filter(|m| m.pareto).collect();
        front.sort_by(|a, b| a.median().total_cmp(&b.median()));
        for m in front {
            md_row(&mut s, m, rt, false);
        }
        let _ = writeln!(
            s,
            "\n<details><summary>All {} configurations of {}</summary>\n",
            r.rows.len(),
            r.name
        );
        s.push_str("| front ");
        s.push_str(MD_HEADER.replacen("|---", "|---|---", 1).as_str());
        for m in &r.rows {
            md_row(&mut s, m, rt, true);
        }
        s.push_str("\n</details>\n");
    }
    s
}

/// The median, over the sweep's configurations `b` with `base(b)`, of the time of `change(b)` over the time
/// of `b`; `None` if no such pair was measured.
pub fn paired_ratio(
    r: &SceneResult,
    base: impl Fn(&Config) -> bool,
    change: impl Fn(Config) -> Config,
) -> Option<f64> {
    let sweep: Vec<&Measurement> = r.rows.iter().filter(|m| !m.reference).collect();
    let ratios: Vec<f64> = sweep
        .iter()
        .filter(|m| base(&m.config))
        .filter_map(|b| {
            let want = change(b.config);
            let a = sweep.iter().find(|m| m.config == want)?;
            (b.median() > 0.0).then(|| a.median() / b.median())
        })
        .collect();
    (!ratios.is_empty()).then(|| median(&ratios))
}

/// Registers the embedded DejaVu Sans as plotters' `sans-serif` (once).
fn register_font() -> Result<(), CliError> {
    static ONCE: Once = Once::new();
    let mut ok = true;
    ONCE.call_once(|| {
        ok = plotters::style::register_font(
            "sans-serif",
            plotters::style::FontStyle::Normal,
            dejavu::sans::regular(),
        )
        .is_ok();
    });
    if ok {
        Ok(())
    } else {
        Err(CliError::new("error: the embedded chart font is not valid"))
    }
}

/// Chart size in pixels.
pub const CHART_SIZE: (u32, u32) = (900, 560);

/// Tick positions 1, 2, 5 x 10^k above `lo` up to `hi`, after `lo` itself if `with_lo`.
fn ticks(lo: f64, hi: f64, with_lo: bool) -> Vec<f64> {
    let mut out = if with_lo { vec![lo] } else { Vec::new() };
    if !(lo > 0.0 && hi > lo) {
        return out;
    }
    let mut k = lo.log10().floor() as i32;
    while 10f64.powi(k) <= hi {
        for m in [1.0, 2.0, 5.0] {
            // Printed values: round away the binary noise of m * 10^k.
            let v: f64 = format!("{:.12e}", m * 10f64.powi(k)).parse().unwrap_or(0.0);
            if v > lo * 1.0001 && v <= hi {
                out.push(v);
            }
        }
        k += 1;
    }
    out
}

fn numeric_colour(n: Numeric) -> plotters::style::RGBColor {
    use plotters::style::RGBColor;
    match n {
        Numeric::F64 => RGBColor(31, 119, 180),
        Numeric::F32 => RGBColor(44, 160, 44),
        Numeric::Fixed => RGBColor(214, 39, 40),
    }
}

/// Draws one scene's time against 8-bit RMSE (both on log scales; zero error at the bottom edge) with the Pareto
/// front as a staircase, and writes it to `path` as PNG.
///
/// # Errors
/// If drawing or writing fails.
pub fn plot_pareto(r: &SceneResult, opts: &BenchOptions, path: &Path) -> Result<(), CliError> {
    use plotters::prelude::*;

    register_font()?;
    let (w, h) = CHART_SIZE;
    let mut buf = vec![0u8; w as usize * h as usize * 3];
    let perr = |e: &dyn std::fmt::Display| {
        CliError::new(format!("{}: error: cannot draw chart: {e}", path.display()))
    };
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| perr(&e))?;
        let ms: Vec<f64> = r.rows.iter().map(|m| m.median() * 1e3).collect();
        let x_max = ms.iter().copied().fold(0.0, f64::max).max(1e-3) * 1.3;
        let x_min = ms.iter().copied().fold(f64::INFINITY, f64::min).min(x_max) / 1.3;
        let nonzero = r
            .rows
            .iter()
            .map(|m| m.error.rmse_srgb8)
            .filter(|&e| e > 0.0);
        let e_min = nonzero.clone().fold(f64::INFINITY, f64::min);
        let e_max = nonzero.fold(0.0, f64::max);
        // Zero error has no place on a log scale: it is drawn on the floor, a decade below the least
        // non-zero error (or at 0.001 of a step if every error is zero).
        let floor = if e_min.is_finite() {
            10f64.powf(e_min.log10().floor() - 1.0)
        } else {
            1e-3
        };
        let top = (e_max.max(floor) * 3.0).max(floor * 100.0);
        let y = |e: f64| e.max(floor);
        let title = format!(
            "{}: time against error ({}x{}, {} thread{})",
            r.name,
            r.width,
            r.height,
            opts.threads,
            if opts.threads == 1 { "" } else { "s" }
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 22))
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(70)
            .build_cartesian_2d(
                (x_min..x_max)
                    .log_scale()
                    .with_key_points(ticks(x_min, x_max, false)),
                (floor..top)
                    .log_scale()
                    .with_key_points(ticks(floor, top, true)),
            )
            .map_err(|e| perr(&e))?;
        chart
            .configure_mesh()
            .x_desc("median render time (ms, log scale)")
            .x_label_formatter(&|v| format!("{v}"))
            .y_desc("RMSE, 8-bit sRGB steps (log scale)")
            .y_label_formatter(&|v| {
                if *v <= floor {
                    "0".to_string()
                } else {
                    format!("{v}")
                }
            })
            .axis_desc_style(("sans-serif", 16))
            .label_style(("sans-serif", 14))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(|e| perr(&e))?;

        // The front as a staircase: from each point across to the next one's time, then down.
        let mut front: Vec<(f64, f64)> = r
            .rows
            .iter()
            .zip(&ms)
            .filter(|(m, _)| m.pareto)
            .map(|(m, &t)| (t, y(m.error.rmse_srgb8)))
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut stairs = Vec::with_capacity(front.len() * 2);
        for (i, &(t, e)) in front.iter().enumerate() {
            if i > 0 {
                stairs.push((t, stairs.last().map_or(e, |p: &(f64, f64)| p.1)));
            }
            stairs.push((t, e));
        }
        chart
            .draw_series(LineSeries::new(stairs, BLACK.stroke_width(2)))
            .map_err(|e| perr(&e))?
            .label("Pareto front")
            .legend(|(x, y)| {
                PathElement::new(vec![(x - 10, y), (x + 10, y)], BLACK.stroke_width(2))
            });

        for numeric in Numeric::ALL {
            let colour = numeric_colour(numeric);
            for fresnel in [FresnelModel::Exact, FresnelModel::Schlick] {
                let pts: Vec<(f64, f64)> = r
                    .rows
                    .iter()
                    .zip(&ms)
                    .filter(|(m, _)| m.config.numeric == numeric && m.config.fresnel == fresnel)
                    .map(|(m, &t)| (t, y(m.error.rmse_srgb8)))
                    .collect();
                if pts.is_empty() {
                    continue;
                }
                let label = format!("{} {}", numeric.name(), fresnel_name(fresnel));
                let style = colour.mix(0.85).filled();
                let anno =
                    if fresnel == FresnelModel::Exact {
                        chart.draw_series(
                            pts.into_iter()
                                .map(move |p| EmptyElement::at(p) + Circle::new((0, 0), 4, style)),
                        )
                    } else {
                        chart.draw_series(pts.into_iter().map(move |p| {
                            EmptyElement::at(p) + TriangleMarker::new((0, 0), 5, style)
                        }))
                    }
                    .map_err(|e| perr(&e))?;
                if fresnel == FresnelModel::Exact {
                    anno.label(label)
                        .legend(move |(x, y)| Circle::new((x, y), 4, style));
                } else {
                    anno.label(label)
                        .legend(move |(x, y)| TriangleMarker::new((x, y), 5, style));
                }
            }
        }
        // Front points ringed, and labelled with depth and cut-off where a label fits: fastest first, a
        // label is left out when it would overlap one already placed.
        let mut front_rows: Vec<(&Measurement, f64)> = r
            .rows
            .iter()
            .zip(ms.iter().copied())
            .filter(|(m, _)| m.pareto)
            .collect();
        front_rows.sort_by(|a, b| a.1.total_cmp(&b.1));
        let (lx0, lx1) = (x_min.log10(), x_max.log10());
        let (ly0, ly1) = (floor.log10(), top.log10());
        let plot = (w as f64 - 100.0, h as f64 - 110.0);
        let pixel = |t: f64, e: f64| {
            (
                (t.log10() - lx0) / (lx1 - lx0) * plot.0,
                (e.log10() - ly0) / (ly1 - ly0) * plot.1,
            )
        };
        let mut placed: Vec<(f64, f64)> = Vec::new();
        let mut labels: Vec<((f64, f64), Option<String>, i32)> = Vec::new();
        for (m, t) in front_rows {
            let e = y(m.error.rmse_srgb8);
            let (px, py) = pixel(t, e);
            let free = placed
                .iter()
                .all(|&(qx, qy)| (px - qx).abs() > 58.0 || (py - qy).abs() > 14.0);
            let text = free.then(|| {
                placed.push((px, py));
                if m.reference {
                    "reference".to_string()
                } else {
                    format!("d{} {}", m.config.max_depth, m.config.cutoff.label)
                }
            });
            // Near the right edge the label goes to the left of its point.
            let dx = if px > plot.0 - 70.0 { -66 } else { 6 };
            labels.push(((t, e), text, dx));
        }
        chart
            .draw_series(labels.into_iter().map(|(p, text, dx)| {
                EmptyElement::at(p)
                    + Circle::new((0, 0), 7, BLACK.stroke_width(1))
                    + Text::new(text.unwrap_or_default(), (dx, -16), ("sans-serif", 12))
            }))
            .map_err(|e| perr(&e))?;
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| perr(&e))?;
        root.present().map_err(|e| perr(&e))?;
    }
    let img = image::RgbImage::from_raw(w, h, buf).expect("buffer of the chart's size");
    save_png(path, &img).map_err(|e| {
        CliError::new(format!(
            "{}: error: cannot write chart: {e}",
            path.display()
        ))
    })
}

/// What [`run`] measured and wrote, one line per scene and file, for the command's standard output.
pub fn summary(results: &BenchResults, opts: &BenchOptions) -> String {
    let mut s = String::new();
    for r in &results.depth {
        let _ = writeln!(
            s,
            "{}: {}x{}, {} configurations, reference {} ms, {} on the Pareto front",
            r.name,
            r.width,
            r.height,
            r.rows.len(),
            fmt_ms(r.reference().median()),
            r.rows.iter().filter(|m| m.pareto).count()
        );
    }
    for r in &results.antialias {
        let adaptive: Vec<String> = r
            .rows
            .iter()
            .filter(|m| matches!(m.antialias, Antialias::Adaptive { .. }))
            .map(|m| {
                format!(
                    "{} {:.2} rays/px RMSE {:.3} saving {}",
                    crate::bench_aa::short(&m.antialias),
                    m.rays_per_pixel(),
                    m.error.rmse_srgb8,
                    m.saving.map_or_else(|| "-".to_string(), |v| v.label())
                )
            })
            .collect();
        let _ = writeln!(
            s,
            "{}: {}x{}, antialiasing, {} configurations; {}",
            r.name,
            r.width,
            r.height,
            r.rows.len(),
            adaptive.join("; ")
        );
    }
    if opts.sweep.depth() {
        let _ = writeln!(s, "wrote {}", opts.out.join("bench.csv").display());
    }
    if opts.sweep.antialias() {
        let _ = writeln!(s, "wrote {}", opts.out.join("antialias.csv").display());
    }
    let _ = writeln!(s, "wrote {}", opts.out.join("bench.md").display());
    for r in &results.depth {
        let _ = writeln!(
            s,
            "wrote {}",
            opts.out.join(format!("pareto-{}.png", r.name)).display()
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pareto_on_hand_made_points() {
        // (time, error)
        let pts = [
            (1.0, 10.0), // fastest: front
            (2.0, 5.0),  // front
            (2.0, 6.0),  // dominated by (2, 5): as fast, less accurate
            (3.0, 5.0),  // dominated by (2, 5): slower, as accurate
            (4.0, 1.0),  // front
            (5.0, 0.0),  // most accurate: front
            (6.0, 0.0),  // dominated by (5, 0)
            (4.0, 1.0),  // equal to a front point: both stay
            (0.5, 20.0), // fastest of all: front
            (3.0, 7.0),  // dominated by (2, 5)
        ];
        let f = pareto_front(&pts);
        assert_eq!(
            f,
            [true, true, false, false, true, true, false, true, true, false]
        );
        assert!(pareto_front(&[]).is_empty());
        assert_eq!(pareto_front(&[(1.0, 1.0)]), [true]);
    }

    #[test]
    fn median_odd_even_unsorted() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert_eq!(median(&[7.0]), 7.0);
        assert_eq!(median(&[]), 0.0);
    }

    #[test]
    fn sweeps_have_the_expected_sizes() {
        let s = sweep();
        assert_eq!(s.len(), 3 * 2 * 8 * 3);
        assert!(s.iter().all(|c| (1..=8).contains(&c.max_depth)));
        assert_eq!(quick_sweep().len(), 3 * 2 * 2 * 2);
        assert_eq!(full_depth(8), 16);
        assert_eq!(full_depth(20), 20);
        assert_eq!(full_depth(255), 31);
        let r = reference_config(12);
        assert_eq!(
            (r.numeric, r.fresnel, r.max_depth, r.cutoff.value),
            (Numeric::F64, FresnelModel::Exact, 16, 0.0)
        );
    }

    #[test]
    fn default_size_keeps_the_aspect_ratio() {
        assert_eq!(default_size(480, 270), (160, 90));
        assert_eq!(default_size(480, 240), (160, 80));
        assert_eq!(default_size(360, 360), (160, 160));
        assert_eq!(default_size(90, 180), (80, 160));
        assert_eq!(default_size(10_000, 1), (160, 1));
    }

    fn image(pixels: Vec<[f32; 3]>) -> LinearImage {
        LinearImage {
            width: pixels.len() as u32,
            height: 1,
            pixels,
        }
    }

    #[test]
    fn error_metrics_by_hand() {
        let a = image(vec![[0.0; 3], [1.0; 3], [0.5; 3], [2.0, 0.0, 0.0]]);
        let same = compare(&a, &a);
        assert_eq!(same.rmse_srgb8, 0.0);
        assert!(same.psnr_db.is_infinite());
        assert_eq!(same.max_abs_srgb8, 0);
        assert_eq!(same.frac_over_one_step, 0.0);
        // Above 1 is clamped: 2.0 and 1.0 give the same code and no linear error.
        let mut b = a.clone();
        b.pixels[3] = [1.0, 0.0, 0.0];
        assert_eq!(compare(&a, &b), same);
        // One channel of one pixel black instead of white: 255 codes off in 1 of 12 samples.
        let mut c = a.clone();
        c.pixels[1] = [0.0, 1.0, 1.0];
        let m = compare(&a, &c);
        assert_eq!(m.max_abs_srgb8, 255);
        assert!((m.rmse_srgb8 - 255.0 / 12f64.sqrt()).abs() < 1e-9);
        assert!((m.psnr_db - 20.0 * 12f64.sqrt().log10()).abs() < 1e-9);
        assert_eq!(m.frac_over_one_step, 0.25);
        assert!((m.rmse_linear - 1.0 / 12f64.sqrt()).abs() < 1e-9);
        // One code off is not "more than one step".
        let mut d = a.clone();
        d.pixels[2] = [crate::output::srgb_decode(to_srgb8(0.5) as f32 / 255.0 + 1.0 / 255.0); 3];
        let m = compare(&a, &d);
        assert_eq!(m.max_abs_srgb8, 1);
        assert_eq!(m.frac_over_one_step, 0.0);
    }

    #[test]
    fn ticks_are_round_and_in_range() {
        assert_eq!(ticks(3.0, 120.0, false), [5.0, 10.0, 20.0, 50.0, 100.0]);
        assert_eq!(ticks(0.01, 0.3, true), [0.01, 0.02, 0.05, 0.1, 0.2]);
        assert_eq!(ticks(0.0, 1.0, true), [0.0]);
    }

    #[test]
    fn csv_fields_are_quoted_when_needed() {
        assert_eq!(csv_field("plain"), "plain");
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
    }
}
