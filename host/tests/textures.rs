//! Image textures on the host: PNG files named by a scene are read relative to it, a missing one is a
//! located error that says why, and `snell texels` writes the raw texels firmware borrows.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use snell_host::{render_image, with_scene, AccelStorage, CliError, RenderOptions};

fn snell(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_snell"))
        .args(args)
        .output()
        .expect("running snell")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("snell-tex-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A 2 x 1 PNG: red, then blue.
fn write_png(path: &Path) {
    let img = image::RgbImage::from_raw(2, 1, vec![255, 0, 0, 0, 0, 255]).unwrap();
    img.save(path).unwrap();
}

#[test]
fn scenes_read_their_images_relative_to_themselves() {
    let dir = tmp("relative");
    std::fs::create_dir_all(dir.join("maps")).unwrap();
    write_png(&dir.join("maps/flag.png"));
    // A parallelogram filling the view, the picture on it, lit by ambient light only.
    let src = "snell 1
image 8 4
camera { eye 0 0 4 look_at 0 0 0 fov 30 }
ambient 1
texture flag image { file \"maps/flag.png\" filter nearest }
material m { lambert { texture flag } }
parallelogram { corner -4 2 0 u 8 0 0 v 0 -4 0 material m }
";
    let scene = dir.join("scene.snl");
    std::fs::write(&scene, src).unwrap();
    let file = scene.display().to_string();
    let img = with_scene::<f64, _>(&file, src, |parsed| {
        let mut accel = AccelStorage::new();
        let r = accel.renderer(&file, &parsed.scene)?;
        let (img, _) = render_image(&r, 8, 4, RenderOptions::default())
            .map_err(|e| CliError::new(e.to_string()))?;
        Ok(img.to_srgb8())
    })
    .unwrap_or_else(|e| panic!("{e}"));
    // Left half red, right half blue (nearest texel).
    assert_eq!(img.get_pixel(1, 2).0, [255, 0, 0]);
    assert_eq!(img.get_pixel(6, 1).0, [0, 0, 255]);

    // The command line finds it too, from another working directory.
    let out = dir.join("out.png");
    let o = snell(&["render", &file, "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn a_missing_image_is_a_located_error_with_the_reason() {
    let dir = tmp("missing");
    let scene = dir.join("scene.snl");
    std::fs::write(
        &scene,
        "snell 1\ntexture t image { file \"nope.png\" }\nmaterial m { lambert { texture t } }\n",
    )
    .unwrap();
    let o = snell(&["check", scene.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    // One message, at the place the scene names the file: the file looked for and why it failed,
    // then the line and a caret.
    let first = err.lines().next().unwrap_or("");
    assert!(
        first.contains("scene.snl:2:24: error: image \"nope.png\" ("),
        "{err}"
    );
    assert!(first.contains("nope.png): cannot read image: "), "{err}");
    assert_eq!(
        err.lines().nth(1),
        Some("texture t image { file \"nope.png\" }"),
        "{err}"
    );
    assert!(!err.contains("was lent to the parser"), "{err}");
}

#[test]
fn texels_converts_png_to_raw_texels() {
    let dir = tmp("texels");
    let png = dir.join("flag.png");
    write_png(&png);
    for (format, bytes) in [
        ("rgb888", vec![255u8, 0, 0, 0, 0, 255]),
        ("rgb565le", vec![0x00, 0xF8, 0x1F, 0x00]),
        ("rgb565be", vec![0xF8, 0x00, 0x00, 0x1F]),
    ] {
        let out = dir.join(format!("flag.{format}"));
        let o = snell(&[
            "texels",
            png.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--format",
            format,
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert_eq!(std::fs::read(&out).unwrap(), bytes, "{format}");
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(text.contains(": 2x1 "), "{text}");
        assert!(text.contains("Image::new(include_bytes!("), "{text}");
    }
    // The default is little-endian RGB565; a file that is not an image is an error naming it.
    let o = snell(&[
        "texels",
        dir.join("none.png").to_str().unwrap(),
        "-o",
        "x.raw",
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("none.png: error: cannot read image"));
}

/// `snell render` of the scene text `src`, written to `scene.snl` in `dir`, to `out.png` there.
fn render_in(dir: &Path, src: &str) -> (Output, PathBuf) {
    let (scene, out) = (dir.join("scene.snl"), dir.join("out.png"));
    std::fs::write(&scene, src).unwrap();
    let args = [
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ];
    (snell(&args), out)
}

/// A PNG claiming 60000x60000 RGB pixels (10.8 GB decoded) in 69 bytes: its one data chunk holds a
/// single byte (a stored zlib block).
fn png_claiming_60000_squared() -> Vec<u8> {
    fn crc32(bytes: &[u8]) -> u32 {
        let mut c = !0u32;
        for &b in bytes {
            c ^= u32::from(b);
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0xEDB8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
        }
        !c
    }
    let mut ihdr = b"IHDR".to_vec();
    ihdr.extend_from_slice(&60000u32.to_be_bytes());
    ihdr.extend_from_slice(&60000u32.to_be_bytes());
    ihdr.extend_from_slice(&[8, 2, 0, 0, 0]);
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    png.extend_from_slice(&13u32.to_be_bytes());
    png.extend_from_slice(&ihdr);
    png.extend_from_slice(&crc32(&ihdr).to_be_bytes());
    let mut idat = b"IDAT".to_vec();
    idat.extend_from_slice(&[
        0x78, 0x01, 0x01, 0x01, 0x00, 0xFE, 0xFF, 0x00, 0x00, 0x01, 0x00, 0x01,
    ]);
    png.extend_from_slice(&12u32.to_be_bytes());
    png.extend_from_slice(&idat);
    png.extend_from_slice(&crc32(&idat).to_be_bytes());
    png.extend_from_slice(&0u32.to_be_bytes());
    png.extend_from_slice(b"IEND");
    png.extend_from_slice(&crc32(b"IEND").to_be_bytes());
    png
}

#[test]
fn an_image_claiming_more_pixels_than_memory_allows_is_a_located_error() {
    let dir = tmp("bomb");
    std::fs::write(dir.join("bomb.png"), png_claiming_60000_squared()).unwrap();
    let src =
        "snell 1\ntexture t image { file \"bomb.png\" }\nmaterial m { lambert { texture t } }\n";
    let (o, out) = render_in(&dir, src);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.lines()
            .next()
            .unwrap_or("")
            .contains("scene.snl:2:24: error: image \"bomb.png\" ("),
        "{err}"
    );
    // The decoder's own limit refuses it before allocating (not a missing chunk, not an abort).
    assert!(
        err.contains("cannot read image: Memory limit exceeded"),
        "{err}"
    );
    assert!(!out.exists());
}
