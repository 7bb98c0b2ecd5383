//! Every scene in `examples/scenes/` and every SPD scene (`data/nff/`) renders without NaN or infinity, f32 and f64 agree (PSNR at least
//! 50 dB on the 8-bit image), fixed point agrees with f64 to at least 38 dB (or, for the SPD scenes listed
//! in [`FIXED_OUT_OF_RANGE`], refuses the scene at load with a located working-range error), and the f64
//! render matches its committed golden image exactly.
//!
//! Regenerate the goldens after an intended change with
//! `SNELL_BLESS=1 cargo test -p snell-tests --test examples` and look at what changed before committing.

use std::path::{Path, PathBuf};

use snell_core::Real;
use snell_host::{render_image, with_scene, AccelStorage, CliError, RenderOptions};
use snell_tests::FIXED_OUT_OF_RANGE;

/// Small renders: the width of every golden image.
const WIDTH: u32 = 96;

/// The error fixed point reports for a scene outside its working range, as `snell` prints it.
fn fixed_refusal(path: &Path) -> Option<String> {
    let src = std::fs::read_to_string(path).unwrap();
    let file = path.display().to_string();
    with_scene::<snell_core::Fixed, _>(&file, &src, |_| Ok(()))
        .err()
        .map(|e| e.to_string())
}

fn scenes() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut v = Vec::new();
    for (dir, ext, at_least) in [
        ("../examples/scenes", "snl", 6),
        ("../examples/scenes/peers", "snl", 2),
        ("data/nff", "nff", 6),
    ] {
        let dir = root.join(dir);
        let mut found: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == ext))
            .collect();
        found.sort();
        assert!(
            found.len() >= at_least,
            "expected at least {at_least} scenes in {}",
            dir.display()
        );
        v.extend(found);
    }
    v
}

fn render<R: Real>(path: &Path) -> (image::RgbImage, Vec<[f32; 3]>) {
    let src = std::fs::read_to_string(path).unwrap();
    let file = path.display().to_string();
    with_scene::<R, _>(&file, &src, |parsed| {
        let mut accel = AccelStorage::new();
        let r = accel.renderer(&file, &parsed.scene)?;
        let h = (WIDTH * parsed.height).div_ceil(parsed.width).max(1);
        let (img, stats) = render_image(&r, WIDTH, h, RenderOptions::default())
            .map_err(|e| CliError::new(e.to_string()))?;
        assert_eq!(stats.non_finite_samples, 0, "{file} ({})", R::NAME);
        Ok((img.to_srgb8(), img.pixels))
    })
    .unwrap_or_else(|e| panic!("{e}"))
}

/// The primary hit distance of every pixel (`None` on a miss), for comparing numeric types' geometry.
fn depth<R: Real>(path: &Path) -> Vec<Option<f64>> {
    let src = std::fs::read_to_string(path).unwrap();
    let file = path.display().to_string();
    with_scene::<R, _>(&file, &src, |parsed| {
        let mut accel = AccelStorage::new();
        let r = accel.renderer(&file, &parsed.scene)?;
        let h = (WIDTH * parsed.height).div_ceil(parsed.width).max(1);
        let rays = r
            .camera_rays(WIDTH, h)
            .map_err(|e| CliError::new(e.to_string()))?;
        let mut out = Vec::new();
        for y in 0..h {
            for x in 0..WIDTH {
                out.push(
                    r.intersect(&rays.ray(x, y), R::INFINITY)
                        .map(|(h, _)| h.t.to_f64()),
                );
            }
        }
        Ok(out)
    })
    .unwrap_or_else(|e| panic!("{e}"))
}

/// PSNR of two 8-bit images in dB (infinite when identical).
fn psnr(a: &image::RgbImage, b: &image::RgbImage) -> f64 {
    assert_eq!(a.dimensions(), b.dimensions());
    let se: f64 = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(&x, &y)| (x as f64 - y as f64).powi(2))
        .sum();
    let mse = se / a.as_raw().len() as f64;
    if mse == 0.0 {
        f64::INFINITY
    } else {
        10.0 * (255.0f64 * 255.0 / mse).log10()
    }
}

/// Fixed point against f64: at least 38 dB, and the same hit or miss on 99.5% of the primary rays.
fn check_fixed(
    path: &Path,
    name: &str,
    img64: &image::RgbImage,
    db: f64,
    failures: &mut Vec<String>,
) {
    let (imgfx, _) = render::<snell_core::Fixed>(path);
    let dbfx = psnr(&imgfx, img64);
    eprintln!("{name}: against f64, f32 {db:.1} dB, fixed {dbfx:.1} dB");
    if dbfx < 38.0 {
        failures.push(format!(
            "{name}: fixed against f64 PSNR {dbfx:.1} dB < 38 dB"
        ));
    }
    // Geometry: the same hit or miss on at least 99.5% of the depth AOV's pixels.
    let (d64, dfx) = (depth::<f64>(path), depth::<snell_core::Fixed>(path));
    let differ = d64
        .iter()
        .zip(&dfx)
        .filter(|(a, b)| a.is_some() != b.is_some())
        .count();
    if differ * 200 > d64.len() {
        failures.push(format!(
            "{name}: fixed and f64 disagree on hit or miss on {differ} of {} pixels",
            d64.len()
        ));
    }
}

#[test]
fn examples_are_finite_agree_across_numeric_types_and_match_goldens() {
    let bless = std::env::var_os("SNELL_BLESS").is_some();
    let golden_dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("golden");
    let mut failures = Vec::new();
    for path in scenes() {
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        let (img64, lin64) = render::<f64>(&path);
        let (img32, lin32) = render::<f32>(&path);
        for (lin, ty) in [(&lin64, "f64"), (&lin32, "f32")] {
            for (i, p) in lin.iter().enumerate() {
                assert!(
                    p.iter().all(|v| v.is_finite() && *v >= 0.0),
                    "{name} ({ty}): pixel {i} is {p:?}"
                );
            }
        }
        let db = psnr(&img32, &img64);
        if db < 50.0 {
            failures.push(format!("{name}: f32 against f64 PSNR {db:.1} dB < 50 dB"));
        }
        if FIXED_OUT_OF_RANGE.contains(&name.as_str()) {
            // Refused where the first out-of-range object is written: FILE:LINE:COL and the limit.
            match fixed_refusal(&path) {
                Some(e) if e.contains(".nff:") && e.contains("outside the fixed working range") => {
                    eprintln!("{name}: against f64, f32 {db:.1} dB, fixed refused");
                }
                other => failures.push(format!(
                    "{name}: expected fixed point to refuse it with a located range error, got {other:?}"
                )),
            }
        } else {
            check_fixed(&path, &name, &img64, db, &mut failures);
        }
        let golden = golden_dir.join(format!("{name}.png"));
        if bless {
            std::fs::create_dir_all(&golden_dir).unwrap();
            img64.save(&golden).unwrap();
            continue;
        }
        match image::open(&golden) {
            Ok(g) => {
                let g = g.to_rgb8();
                if g != img64 {
                    failures.push(format!(
                        "{name}: differs from {} (PSNR {:.1} dB); if intended, re-bless",
                        golden.display(),
                        if g.dimensions() == img64.dimensions() {
                            psnr(&g, &img64)
                        } else {
                            f64::NAN
                        }
                    ));
                }
            }
            Err(e) => failures.push(format!("{name}: no golden image {}: {e}", golden.display())),
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
