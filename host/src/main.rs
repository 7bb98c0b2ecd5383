//! `snell`: render, check and describe Snell scenes.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand, ValueEnum};
use snell_core::{Antialias, Features, Real, Scene, Shape, Stats};
use snell_host::{
    read_scene_file, render_aov, render_image, save_exr, save_pfm, save_png, with_scene,
    AccelStorage, Aov, CliError, LoadedScene, RenderOptions,
};

/// Snell: a ray tracer for physically correct transparency.
#[derive(Parser, Debug)]
#[command(name = "snell", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render a scene: colour to PNG (8-bit sRGB), or any AOV to a float image (.exr, .pfm).
    Render {
        /// Scene file (.snl).
        scene: PathBuf,
        /// Output image: .png (colour only), .exr or .pfm (float).
        #[arg(short, long)]
        output: PathBuf,
        /// What to write: colour, or an arbitrary output variable (depth, normal, id) to a float image.
        #[arg(long, value_enum, default_value_t = AovArg::Color)]
        aov: AovArg,
        /// Image size as WIDTHxHEIGHT (default: the scene's `image` statement).
        #[arg(long, value_parser = parse_size)]
        size: Option<(u32, u32)>,
        /// Numeric type of the tracer (fixed: Q16.16 fixed point).
        #[arg(long, value_enum, default_value_t = Numeric::F32)]
        numeric: Numeric,
        /// Worker threads (default: all cores).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
        threads: Option<u32>,
        /// Samples per pixel (default: the scene's `render { samples N }`, else 1): stratified, a square
        /// number (1, 4, 9, ..., 256); adaptive, the squares of the finest subdivision (1, 4, 16, 64,
        /// 256).
        #[arg(long, value_name = "N")]
        spp: Option<u32>,
        /// Antialiasing mode (default: the scene's, else stratified): stratified (a regular grid of
        /// rays in each pixel) or adaptive (pixel corners first, subdivided where they differ by more
        /// than the output's precision).
        #[arg(long, value_enum)]
        antialias: Option<AntialiasArg>,
        /// Print render statistics to standard error.
        #[arg(long)]
        stats: bool,
        /// Show what a device's panel would (PNG only): render one row at a time through the
        /// embedded-graphics adapter in this colour type (mono: 8x8 ordered dithering), with the
        /// minimum contribution scaled to its colour depth.
        #[arg(long, value_enum)]
        display: Option<DisplayArg>,
    },
    /// Parse and validate a scene; exit 0 if it is valid.
    Check {
        /// Scene file (.snl).
        scene: PathBuf,
    },
    /// Describe a scene: counts, the features it uses and the work the renderer skips.
    Info {
        /// Scene file (.snl).
        scene: PathBuf,
    },
    /// Time against error: every numeric type, Fresnel model, depth 1 to 8 and cut-off, against f64 at
    /// full depth (bench.csv, pareto-SCENE.png); stratified and adaptive antialiasing against 16 x 16
    /// stratified (antialias.csv); both in bench.md.
    Bench {
        /// Scene files (.snl; default: every scene in examples/scenes).
        scenes: Vec<PathBuf>,
        /// Image size as WIDTHxHEIGHT (default: each scene's, scaled to 160 pixels on the longer side).
        #[arg(long, value_parser = parse_size)]
        size: Option<(u32, u32)>,
        /// Renders per configuration; the time is their median.
        #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1000))]
        runs: u32,
        /// Worker threads per render.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1024))]
        threads: u32,
        /// Output directory.
        #[arg(long, default_value = "bench-out")]
        out: PathBuf,
        /// A reduced sweep (depths 1 and 2, cut-offs 0 and 1/64; stratified 1, 4, 16 and adaptive 4,
        /// 16 samples), for tests.
        #[arg(long)]
        quick: bool,
        /// Which sweeps: all, depth (numeric types, Fresnel, depths, cut-offs) or antialias
        /// (stratified and adaptive sampling against 16 x 16 stratified).
        #[arg(long, value_enum, default_value_t = SweepArg::All)]
        sweep: SweepArg,
    },
    /// Convert an image (PNG) to raw texels for firmware: rows from the top, no header; prints the size
    /// and the `snell_core::Image::new` call that borrows them (`include_bytes!`).
    Texels {
        /// Input image (.png).
        input: PathBuf,
        /// Output file of raw texels.
        #[arg(short, long)]
        output: PathBuf,
        /// Texel format.
        #[arg(long, value_enum, default_value_t = TexelArg::Rgb565le)]
        format: TexelArg,
    },
}

/// The texel formats of `snell texels`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum TexelArg {
    /// Three bytes per texel, red, green, blue.
    Rgb888,
    /// RGB565, little-endian (two bytes per texel).
    Rgb565le,
    /// RGB565, big-endian (as most SPI displays take it).
    Rgb565be,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum AovArg {
    Color,
    Depth,
    Normal,
    Id,
}

impl From<AovArg> for Aov {
    fn from(a: AovArg) -> Aov {
        match a {
            AovArg::Color => Aov::Color,
            AovArg::Depth => Aov::Depth,
            AovArg::Normal => Aov::Normal,
            AovArg::Id => Aov::Id,
        }
    }
}

/// The sweeps of `snell bench --sweep`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum SweepArg {
    /// Both sweeps.
    All,
    /// Numeric types, Fresnel models, depths and cut-offs.
    Depth,
    /// Stratified and adaptive antialiasing.
    Antialias,
}

/// The antialiasing modes of `--antialias`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum AntialiasArg {
    /// A regular grid of rays in each pixel, averaged.
    Stratified,
    /// Whitted's adaptive subdivision from the pixel corners.
    Adaptive,
}

/// The antialiasing setting of a render: the scene's, changed by `--spp` and `--antialias`.
fn antialias_for<R: Real>(
    scene: Antialias<R>,
    spp: Option<u32>,
    mode: Option<AntialiasArg>,
) -> Result<Antialias<R>, CliError> {
    let scene_mode = match scene {
        Antialias::Stratified { .. } => AntialiasArg::Stratified,
        Antialias::Adaptive { .. } => AntialiasArg::Adaptive,
    };
    let mode = mode.unwrap_or(scene_mode);
    let samples = match spp {
        Some(n) => n,
        None if mode == scene_mode => return Ok(scene),
        None if mode == AntialiasArg::Adaptive => DEFAULT_ADAPTIVE_SAMPLES,
        None => 1,
    };
    let contrast = match scene {
        Antialias::Adaptive { contrast, .. } => contrast,
        Antialias::Stratified { .. } => R::from_f64(snell_core::DEFAULT_CONTRAST),
    };
    match mode {
        AntialiasArg::Stratified => Antialias::stratified(samples),
        AntialiasArg::Adaptive => Antialias::adaptive(samples, contrast),
    }
    .map_err(|e| CliError::new(format!("error: --spp {samples}: {e}")))
}

/// Samples per pixel when `--antialias adaptive` is given without `--spp` (as the scene language's
/// default).
const DEFAULT_ADAPTIVE_SAMPLES: u32 = 16;

/// `stratified 16 (4x4)`, for statistics.
fn describe_antialias<R: Real>(a: Antialias<R>) -> String {
    match a {
        Antialias::Stratified { side: 1 } => "1 sample (the pixel centre)".to_string(),
        Antialias::Stratified { side } => {
            format!("stratified {} ({side}x{side})", side as u32 * side as u32)
        }
        Antialias::Adaptive { depth, contrast } => format!(
            "adaptive, at most {} squares ({} levels), contrast {:.6}",
            a.samples(),
            depth,
            contrast.to_f64()
        ),
    }
}

/// The kind of file an output path names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum OutFormat {
    Png,
    Exr,
    Pfm,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum Numeric {
    F32,
    F64,
    /// Q16.16 fixed point, as on FPU-less microcontrollers.
    Fixed,
}

/// The largest image side accepted: beyond it the pixel buffer alone needs gigabytes.
const MAX_SIDE: u32 = 32768;

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT, found '{s}'"))?;
    let parse = |v: &str| -> Result<u32, String> {
        let n: u32 = v
            .trim()
            .parse()
            .map_err(|_| format!("expected a whole number of pixels, found '{v}'"))?;
        if n == 0 || n > MAX_SIDE {
            return Err(format!(
                "image sides must be 1 to {MAX_SIDE} pixels, found {n}"
            ));
        }
        Ok(n)
    };
    Ok((parse(w)?, parse(h)?))
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Render {
            scene,
            output,
            aov,
            size,
            numeric,
            threads,
            spp,
            antialias,
            stats,
            display,
        } => {
            let format = check_output_path(&scene, &output, aov)?;
            if display.is_some() && format != OutFormat::Png {
                return Err(CliError::new(format!(
                    "{}: error: --display writes a .png file",
                    output.display()
                )));
            }
            let src = read_scene_file(&scene)?;
            let file = scene.display().to_string();
            let opts = RenderOptions {
                threads: threads.map(|t| t as usize),
                progress: std::io::stderr().is_terminal(),
            };
            let job = Job {
                file: &file,
                src: &src,
                output: &output,
                format,
                aov: aov.into(),
                size,
                opts,
                stats,
                display,
                spp,
                antialias,
            };
            match numeric {
                Numeric::F32 => render_cmd::<f32>(&job),
                Numeric::F64 => render_cmd::<f64>(&job),
                Numeric::Fixed => render_cmd::<snell_core::Fixed>(&job),
            }
        }
        Command::Check { scene } => {
            let src = read_scene_file(&scene)?;
            let file = scene.display().to_string();
            let skipped = with_scene::<f64, _>(&file, &src, |parsed| {
                AccelStorage::new().renderer(&file, &parsed.scene)?;
                Ok(parsed.skipped)
            })?;
            match skipped {
                0 => println!("{file}: ok"),
                n => println!("{file}: ok; skipped {}", skipped_polygons(n)),
            }
            Ok(())
        }
        Command::Info { scene } => {
            let src = read_scene_file(&scene)?;
            let file = scene.display().to_string();
            with_scene::<f64, _>(&file, &src, |parsed| {
                let mut accel = AccelStorage::new();
                let r = accel.renderer(&file, &parsed.scene)?;
                print!("{}", describe(&file, parsed, r.features(), r.uses_bvh()));
                Ok(())
            })
        }
        Command::Bench {
            scenes,
            size,
            runs,
            threads,
            out,
            quick,
            sweep,
        } => {
            let scenes = if scenes.is_empty() {
                snell_host::bench::scenes_in(Path::new("examples/scenes"))?
            } else {
                scenes
            };
            let opts = snell_host::bench::BenchOptions {
                size,
                runs,
                threads: threads as usize,
                out,
                quick,
                sweep: match sweep {
                    SweepArg::All => snell_host::bench::Sweep::All,
                    SweepArg::Depth => snell_host::bench::Sweep::Depth,
                    SweepArg::Antialias => snell_host::bench::Sweep::Antialias,
                },
                progress: std::io::stderr().is_terminal(),
                command: std::iter::once("snell".to_string())
                    .chain(std::env::args().skip(1))
                    .collect::<Vec<_>>()
                    .join(" "),
            };
            let results = snell_host::bench::run(&scenes, &opts)?;
            print!("{}", snell_host::bench::summary(&results, &opts));
            Ok(())
        }
        Command::Texels {
            input,
            output,
            format,
        } => {
            let (format, name) = match format {
                TexelArg::Rgb888 => (snell_core::TexelFormat::Rgb888, "Rgb888"),
                TexelArg::Rgb565le => (snell_core::TexelFormat::Rgb565Le, "Rgb565Le"),
                TexelArg::Rgb565be => (snell_core::TexelFormat::Rgb565Be, "Rgb565Be"),
            };
            let t = snell_host::texels::load(&input, format)?;
            snell_host::write_atomic(&output, |f| std::io::Write::write_all(f, &t.bytes)).map_err(
                |e| CliError::new(format!("{}: error: cannot write: {e}", output.display())),
            )?;
            println!(
                "{}: {}x{} {name}, {} bytes\nImage::new(include_bytes!(\"{}\"), {}, {}, TexelFormat::{name})",
                output.display(),
                t.width,
                t.height,
                t.bytes.len(),
                output.display(),
                t.width,
                t.height,
            );
            Ok(())
        }
    }
}

/// Refuses an output path that is the scene itself, has an extension we cannot write, lies in a directory
/// that does not exist, or cannot hold the AOV asked for.
fn check_output_path(scene: &Path, output: &Path, aov: AovArg) -> Result<OutFormat, CliError> {
    let ext = output
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    let format = match ext.as_deref() {
        Some("png") => OutFormat::Png,
        Some("exr") => OutFormat::Exr,
        Some("pfm") => OutFormat::Pfm,
        _ => {
            return Err(CliError::new(format!(
                "{}: error: output must be a .png, .exr or .pfm file",
                output.display()
            )))
        }
    };
    if format == OutFormat::Png && aov != AovArg::Color {
        return Err(CliError::new(format!(
            "{}: error: --aov {} needs a float image (.exr or .pfm)",
            output.display(),
            aov.to_possible_value()
                .map_or("?".into(), |v| v.get_name().to_string())
        )));
    }
    if let (Ok(a), Ok(b)) = (scene.canonicalize(), output.canonicalize()) {
        if a == b {
            return Err(CliError::new(format!(
                "{}: error: output would overwrite the scene file",
                output.display()
            )));
        }
    }
    if let Some(dir) = output.parent().filter(|d| !d.as_os_str().is_empty()) {
        if !dir.is_dir() {
            return Err(CliError::new(format!(
                "{}: error: output directory '{}' does not exist",
                output.display(),
                dir.display()
            )));
        }
    }
    Ok(format)
}

/// One render to do.
struct Job<'a> {
    file: &'a str,
    src: &'a str,
    output: &'a Path,
    format: OutFormat,
    aov: Aov,
    size: Option<(u32, u32)>,
    opts: RenderOptions,
    stats: bool,
    display: Option<DisplayArg>,
    spp: Option<u32>,
    antialias: Option<AntialiasArg>,
}

impl Job<'_> {
    /// The scene with the antialiasing setting of the command line.
    fn scene<'a, R: Real>(&self, scene: &Scene<'a, R>) -> Result<Scene<'a, R>, CliError> {
        let mut s = *scene;
        s.settings.antialias = antialias_for(s.settings.antialias, self.spp, self.antialias)?;
        Ok(s)
    }
}

fn render_cmd<R: Real>(job: &Job<'_>) -> Result<(), CliError> {
    use embedded_graphics_core::pixelcolor::{BinaryColor, Gray8, Rgb565, Rgb888};
    match job.display {
        Some(DisplayArg::Rgb565) => return display_cmd::<R, Rgb565>(job),
        Some(DisplayArg::Rgb888) => return display_cmd::<R, Rgb888>(job),
        Some(DisplayArg::Gray8) => return display_cmd::<R, Gray8>(job),
        Some(DisplayArg::Mono) => return display_cmd::<R, BinaryColor>(job),
        None => {}
    }
    let file = job.file;
    with_scene::<R, _>(file, job.src, |parsed| {
        let scene = job.scene(&parsed.scene)?;
        let mut accel = AccelStorage::new();
        let r = accel.renderer(file, &scene)?;
        let (w, h) = job.size.unwrap_or((parsed.width, parsed.height));
        let start = std::time::Instant::now();
        let scene_err = |e: snell_core::SceneError| CliError::new(format!("{file}: error: {e}"));
        let write_err = |e: std::io::Error| {
            CliError::new(format!(
                "{}: error: cannot write image: {e}",
                job.output.display()
            ))
        };
        // The buffers alive at the peak, in bytes a pixel: PNG the float image and its 8-bit copy; EXR
        // the float image, its RGB copy and the encoder's; PFM the float image.
        let channels = job.aov.channels() as u64;
        let per_pixel = match job.format {
            OutFormat::Png => 15,
            OutFormat::Exr => 4 * channels + 24,
            OutFormat::Pfm => 4 * channels,
        };
        snell_host::render::check_memory(file, w, h, per_pixel, "render and write")?;
        let stats = match job.format {
            OutFormat::Png => {
                let (img, stats) = render_image(&r, w, h, job.opts).map_err(scene_err)?;
                let srgb = snell_host::render::in_pool(job.opts, || img.to_srgb8());
                save_png(job.output, &srgb).map_err(write_err)?;
                stats
            }
            OutFormat::Exr | OutFormat::Pfm => {
                let (img, stats) = render_aov(&r, w, h, job.aov, job.opts, parsed.primitive_of)
                    .map_err(scene_err)?;
                if job.format == OutFormat::Exr {
                    save_exr(job.output, &img).map_err(write_err)?;
                } else {
                    save_pfm(job.output, &img).map_err(write_err)?;
                }
                stats
            }
        };
        if job.stats {
            let aa = if job.aov == Aov::Color {
                describe_antialias(scene.settings.antialias)
            } else {
                describe_antialias(Antialias::<R>::ONE_SAMPLE)
            };
            eprint!(
                "{}",
                format_stats(&stats, R::NAME, w, h, &aa, start.elapsed())
            );
        }
        Ok(())
    })
}

/// A panel's colour type, for `--display`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
enum DisplayArg {
    Rgb565,
    Rgb888,
    Gray8,
    Mono,
}

/// `render --display`: what a device with a panel of colour `C` shows, through `snell-display` exactly as
/// the firmware renders it (one row buffer, single thread), written as a PNG.
fn display_cmd<R: Real, C>(job: &Job<'_>) -> Result<(), CliError>
where
    C: snell_display::DisplayColor + Into<embedded_graphics_core::pixelcolor::Rgb888>,
{
    let file = job.file;
    with_scene::<R, _>(file, job.src, |parsed| {
        let scene = snell_display::for_display::<C, R>(&job.scene(&parsed.scene)?);
        let mut accel = AccelStorage::new();
        let r = accel.renderer(file, &scene)?;
        let (w, h) = job.size.unwrap_or((parsed.width, parsed.height));
        let start = std::time::Instant::now();
        snell_host::render::check_memory(file, w, h, 3, "render and write")?;
        let mut bytes = vec![0u8; w as usize * h as usize * 3];
        let mut panel = snell_display::Rgb888Framebuffer::<C>::new(w, h, &mut bytes)
            .ok_or_else(|| CliError::new(format!("{file}: error: image too large")))?;
        let err = |e: &dyn std::fmt::Display| CliError::new(format!("{file}: error: {e}"));
        // One row, after the sampler's scratch (adaptive sampling's row of corners).
        let scratch = r.sampler(w, h).map_err(|e| err(&e))?.scratch_len();
        let mut line = vec![snell_core::Rgb::BLACK; scratch + w as usize];
        let stats = snell_display::RenderJob::new(&r, w, h, snell_display::Order::Rows)
            .map_err(|e| err(&e))?
            .run(&mut panel, &mut line)
            .map_err(|e| err(&e))?;
        let img = image::RgbImage::from_raw(w, h, bytes).expect("3 bytes per pixel");
        save_png(job.output, &img).map_err(|e| {
            CliError::new(format!(
                "{}: error: cannot write image: {e}",
                job.output.display()
            ))
        })?;
        if job.stats {
            let aa = describe_antialias(scene.settings.antialias);
            eprint!(
                "{}",
                format_stats(&stats, R::NAME, w, h, &aa, start.elapsed())
            );
        }
        Ok(())
    })
}

fn format_stats(
    s: &Stats,
    numeric: &str,
    w: u32,
    h: u32,
    antialias: &str,
    elapsed: std::time::Duration,
) -> String {
    let secs = elapsed.as_secs_f64();
    let rays = s.total_rays();
    let rate = if secs > 0.0 {
        rays as f64 / secs / 1e6
    } else {
        0.0
    };
    let per_pixel = |n: u64| n as f64 / s.pixels.max(1) as f64;
    format!(
        "render: {w}x{h} {numeric}, {:.3} s, {rays} rays ({rate:.2} M rays/s)\n\
         sampling: {antialias}; rays per pixel {:.3} (primary {:.3})\n\
         rays: primary {}, reflection {}, refraction {}, shadow {}\n\
         pruned: by depth {}, by contribution {}\n\
         skipped: {} shadow rays toward lights that could add nothing ({:.1}% of {} wanted)\n\
         culled: {} object tests of primary rays outside the objects' image windows ({:.3} per pixel)\n\
         left out: {} tests of the object a ray leaves, which it cannot meet again ({:.3} per pixel)\n\
         media: false interfaces {}, total internal reflections {}, unmatched exits {}\n\
         stacks: deepest ray stack {}, deepest IOR stack {}\n\
         overflows: ray stack {}, IOR stack {}, crossing limit {}, ray limit {}, non-finite samples {}, \
         saturations {}\n",
        secs,
        per_pixel(rays),
        per_pixel(s.primary_rays),
        s.primary_rays,
        s.reflection_rays,
        s.refraction_rays,
        s.shadow_rays,
        s.pruned_depth,
        s.pruned_contribution,
        s.shadow_rays_skipped,
        percent(s.shadow_rays_skipped, s.shadow_rays_skipped + s.shadow_rays),
        s.shadow_rays_skipped + s.shadow_rays,
        s.primary_tests_culled,
        per_pixel(s.primary_tests_culled),
        s.leaving_tests_skipped,
        per_pixel(s.leaving_tests_skipped),
        s.false_interfaces,
        s.total_internal_reflections,
        s.unmatched_exits,
        s.max_ray_stack,
        s.max_ior_stack,
        s.ray_stack_overflows,
        s.ior_stack_overflows,
        s.crossing_limit_hits,
        s.ray_limit_hits,
        s.non_finite_samples,
        s.saturations,
    )
}

/// `part` as a percentage of `whole` (0 when `whole` is 0).
fn percent(part: u64, whole: u64) -> f64 {
    if whole == 0 {
        0.0
    } else {
        part as f64 * 100.0 / whole as f64
    }
}

/// What `check` and `info` say of NFF polygons without area.
fn skipped_polygons(n: usize) -> String {
    let s = if n == 1 { "" } else { "s" };
    format!("{n} polygon{s} without area (invisible)")
}

fn describe<R: Real>(file: &str, parsed: &LoadedScene<'_, R>, f: Features, bvh: bool) -> String {
    let scene = &parsed.scene;
    let mut kinds = [0usize; 8];
    for o in scene.objects {
        let k = match o.shape {
            Shape::Sphere(_) => 0,
            Shape::Plane(_) => 1,
            Shape::Triangle(_) => 2,
            Shape::Parallelogram(_) => 3,
            Shape::Disk(_) => 4,
            Shape::Box(_) => 5,
            Shape::Cone(_) => 6,
            Shape::SmoothTriangle(_) => 7,
        };
        kinds[k] += 1;
    }
    // Singular and plural.
    let names = [
        ("sphere", "spheres"),
        ("plane", "planes"),
        ("triangle", "triangles"),
        ("parallelogram", "parallelograms"),
        ("disk", "disks"),
        ("box", "boxes"),
        ("cone", "cones"),
        ("smooth triangle", "smooth triangles"),
    ];
    let shapes: Vec<String> = kinds
        .iter()
        .zip(names)
        .filter(|(n, _)| **n > 0)
        .map(|(&n, (one, many))| format!("{n} {}", if n == 1 { one } else { many }))
        .collect();
    let mut out = String::new();
    out.push_str(&format!("scene: {file}\n"));
    out.push_str(&format!("image: {}x{}\n", parsed.width, parsed.height));
    out.push_str(&format!(
        "objects: {} ({})\n",
        scene.objects.len(),
        if shapes.is_empty() {
            "none".to_string()
        } else {
            shapes.join(", ")
        }
    ));
    if parsed.skipped > 0 {
        out.push_str(&format!(
            "skipped at load: {}\n",
            skipped_polygons(parsed.skipped)
        ));
    }
    out.push_str(&format!(
        "acceleration: {}\n",
        if bvh {
            "BVH (binned SAH)"
        } else {
            "flat list (small scene)"
        }
    ));
    out.push_str(&format!("materials: {}\n", scene.materials.len()));
    out.push_str(&format!("lights: {}\n", scene.lights.len()));
    let s = &scene.settings;
    out.push_str(&format!(
        "settings: max depth {}, min contribution {:.6}, fresnel {:?}\n",
        s.max_depth,
        s.min_contribution.to_f64(),
        s.fresnel
    ));
    out.push_str(&format!("sampling: {}\n", describe_antialias(s.antialias)));
    let used = [
        (f.refraction, "refraction"),
        (f.nested_media, "nested media"),
        (f.priorities, "media priorities"),
        (f.absorption, "absorption"),
        (f.mirrors, "mirrors"),
        (f.highlights, "highlights"),
        (f.shadows, "shadows"),
        (f.ambient, "ambient"),
        (f.textures, "textures"),
    ];
    let on: Vec<&str> = used.iter().filter(|(u, _)| *u).map(|(_, n)| *n).collect();
    out.push_str(&format!(
        "features: {}\n",
        if on.is_empty() {
            "none".to_string()
        } else {
            on.join(", ")
        }
    ));
    let mut skipped = Vec::new();
    if !f.refraction {
        skipped.push(
            "no dielectrics: each path traced as a chain, without the ray stack or the IOR stack; shadow rays stop at the first hit",
        );
    }
    if !f.absorption {
        skipped.push("no absorption: Beer-Lambert never evaluated");
    }
    if !f.shadows {
        skipped.push("no lit surfaces or no lights: no shadow rays");
    }
    if !f.ambient {
        skipped.push("no ambient term");
    }
    if !f.mirrors && !f.refraction {
        skipped.push("nothing reflects or refracts: primary rays only");
    }
    if !f.textures {
        skipped.push("no textures: no texture lookups, uv never computed");
    }
    if scene.sky.is_none() {
        skipped.push("no sky: constant background");
    }
    if f.refraction {
        skipped.push("shadow rays stop at the first opaque occluder, whichever is nearest");
    }
    if !bvh {
        skipped.push(
            "objects outside a primary ray's image window: not tested by it (render --stats counts them)",
        );
        skipped.push(
            "the object a ray leaves, where it cannot meet it again (flat, or convex and left outward): \
             not tested by it (render --stats counts them)",
        );
    }
    if f.shadows {
        skipped.push(
            "shadow rays toward a light whose unshadowed light at the point is 0 (render --stats counts them)",
        );
    }
    out.push_str("skipped:\n");
    if skipped.is_empty() {
        out.push_str("  nothing: the scene uses every part of the tracer\n");
    }
    for s in skipped {
        out.push_str(&format!("  {s}\n"));
    }
    out
}
