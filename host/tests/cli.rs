//! The `snell` binary end to end: render, check, info, and each error case.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn snell(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_snell"))
        .args(args)
        .output()
        .expect("running snell")
}

fn example(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/scenes")
        .join(name)
        .display()
        .to_string()
}

/// A file of `tests/data` (the workspace's test data).
fn data(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data")
        .join(name)
        .display()
        .to_string()
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("snell-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn render_writes_a_png_of_the_requested_size() {
    let dir = tmp("render");
    let out = dir.join("spheres.png");
    let o = snell(&[
        "render",
        &example("spheres.snl"),
        "-o",
        out.to_str().unwrap(),
        "--size",
        "64x36",
        "--stats",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (64, 36));
    let err = stderr(&o);
    assert!(err.contains("render: 64x36 f32"), "{err}");
    assert!(err.contains("non-finite samples 0"), "{err}");
    // Only the image is left in the directory: the temporary file was renamed.
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
}

#[test]
fn default_size_comes_from_the_scene() {
    let dir = tmp("default-size");
    let out = dir.join("a.png");
    let o = snell(&[
        "render",
        &example("absorption.snl"),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let img = image::open(&out).unwrap();
    assert_eq!((img.width(), img.height()), (480, 240));
}

#[test]
fn images_are_identical_at_any_thread_count_and_on_every_run() {
    let dir = tmp("threads");
    let mut bytes = Vec::new();
    for (i, threads) in ["1", "2", "3", "2"].iter().enumerate() {
        let out = dir.join(format!("{i}.png"));
        let o = snell(&[
            "render",
            &example("glass-of-water.snl"),
            "-o",
            out.to_str().unwrap(),
            "--size",
            "48x48",
            "--threads",
            threads,
            "--numeric",
            "f64",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        bytes.push(std::fs::read(&out).unwrap());
    }
    assert!(bytes.windows(2).all(|w| w[0] == w[1]));
}

#[test]
fn check_accepts_every_example() {
    for name in [
        "spheres.snl",
        "slab.snl",
        "prism.snl",
        "glass-of-water.snl",
        "absorption.snl",
        "mirror-lights.snl",
    ] {
        let o = snell(&["check", &example(name)]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        assert!(stdout(&o).ends_with(": ok\n"));
    }
}

#[test]
fn check_reports_the_located_error_with_a_caret() {
    let dir = tmp("check");
    let scene = dir.join("bad.snl");
    std::fs::write(
        &scene,
        "snell 1\nmaterial m { lambert { color 1 1 1 } }\nsphere { center 0 0 0 radius -1 material m }\n",
    )
    .unwrap();
    let o = snell(&["check", scene.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    let first = err.lines().next().unwrap();
    assert!(
        first.starts_with(&format!("{}:3:30: error: ", scene.display())),
        "{err}"
    );
    assert!(first.contains("`-1`"), "{err}");
    assert_eq!(
        err.lines().nth(1),
        Some("sphere { center 0 0 0 radius -1 material m }")
    );
    assert_eq!(err.lines().nth(2), Some(&*format!("{}^", " ".repeat(29))));
}

#[test]
fn info_lists_counts_features_and_skipped_work() {
    let o = snell(&["info", &example("glass-of-water.snl")]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("lights: 2"), "{out}");
    assert!(out.contains("materials: 8"), "{out}");
    assert!(
        out.contains("features: refraction, nested media, media priorities, absorption"),
        "{out}"
    );
    let o = snell(&["info", &example("mirror-lights.snl")]);
    let out = stdout(&o);
    assert!(
        out.contains("features: refraction, mirrors, highlights, shadows, ambient\n"),
        "{out}"
    );
    assert!(
        out.contains("  no absorption: Beer-Lambert never evaluated\n"),
        "{out}"
    );
    assert!(
        out.contains("objects: 8 (3 spheres, 1 plane, 2 parallelograms, 2 boxes)"),
        "{out}"
    );
}

#[test]
fn a_missing_scene_is_one_clear_line() {
    let dir = tmp("missing");
    let out = dir.join("x.png");
    let o = snell(&["render", "no/such/scene.snl", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.starts_with("no/such/scene.snl: error: cannot read scene"),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn a_bad_scene_leaves_no_output_file() {
    let dir = tmp("bad-render");
    let scene = dir.join("bad.snl");
    std::fs::write(
        &scene,
        "snell 1\nsphere { center 0 0 0 radius 1 material nope }\n",
    )
    .unwrap();
    let out = dir.join("out.png");
    let o = snell(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains(":2:41: error:"), "{}", stderr(&o));
    assert!(!out.exists());
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 1);
}

#[test]
fn an_unwritable_output_is_refused() {
    let dir = tmp("unwritable");
    let out = dir.join("no-such-dir").join("x.png");
    let o = snell(&[
        "render",
        &example("spheres.snl"),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("does not exist"), "{}", stderr(&o));
    assert_eq!(stderr(&o).lines().count(), 1);
}

#[test]
fn the_scene_is_never_overwritten() {
    let dir = tmp("overwrite");
    let scene = dir.join("s.png");
    std::fs::copy(example("spheres.snl"), &scene).unwrap();
    let before = std::fs::read(&scene).unwrap();
    let o = snell(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        scene.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("overwrite the scene"), "{}", stderr(&o));
    assert_eq!(std::fs::read(&scene).unwrap(), before);
}

#[test]
fn bad_sizes_and_formats_are_usage_errors() {
    for size in ["0x10", "10", "axb", "100000x10"] {
        let o = snell(&[
            "render",
            &example("spheres.snl"),
            "-o",
            "x.png",
            "--size",
            size,
        ]);
        assert_eq!(o.status.code(), Some(2), "size {size}");
        assert!(stderr(&o).contains("--size"), "{}", stderr(&o));
    }
    let o = snell(&["render", &example("spheres.snl"), "-o", "x.jpg"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("output must be a .png"),
        "{}",
        stderr(&o)
    );
    let o = snell(&[
        "render",
        &example("spheres.snl"),
        "-o",
        "x.png",
        "--numeric",
        "f16",
    ]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_non_utf8_scene_is_an_error_not_a_panic() {
    let dir = tmp("binary");
    let scene = dir.join("b.snl");
    std::fs::write(&scene, [0x73, 0x6e, 0xff, 0xfe, 0x00]).unwrap();
    let o = snell(&["check", scene.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("not UTF-8"), "{}", stderr(&o));
    assert!(
        stderr(&o).starts_with(&format!("{}:1:3: error:", scene.display())),
        "{}",
        stderr(&o)
    );
    // On a later line: the place is that line and the column of the byte, in characters; the line is
    // shown up to the byte with a caret under it, as every parse error's report shows its line.
    std::fs::write(&scene, b"snell 1\nimage 64 48 # \xc3\xa9t\xe9\n").unwrap();
    let o = snell(&["check", scene.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(
        stderr(&o),
        format!(
            "{}:2:17: error: scene is not UTF-8 text (byte 0xE9 at offset 25)\nimage 64 48 # \u{e9}t\n                ^\n\n",
            scene.display()
        )
    );
}

fn read_pfm(path: &Path) -> (u32, u32, usize, Vec<f32>) {
    let b = std::fs::read(path).unwrap();
    let mut lines = 0;
    let mut end = 0;
    for (i, &c) in b.iter().enumerate() {
        if c == b'\n' {
            lines += 1;
            if lines == 3 {
                end = i + 1;
                break;
            }
        }
    }
    let header = std::str::from_utf8(&b[..end]).unwrap();
    let mut it = header.split_whitespace();
    let channels = if it.next() == Some("PF") { 3 } else { 1 };
    let w: u32 = it.next().unwrap().parse().unwrap();
    let h: u32 = it.next().unwrap().parse().unwrap();
    assert_eq!(it.next(), Some("-1.0"), "little-endian scale");
    let vals: Vec<f32> = b[end..]
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    assert_eq!(vals.len(), (w * h) as usize * channels);
    // Flip to top-down rows.
    let row = w as usize * channels;
    let mut top_down = Vec::with_capacity(vals.len());
    for y in (0..h as usize).rev() {
        top_down.extend_from_slice(&vals[y * row..(y + 1) * row]);
    }
    (w, h, channels, top_down)
}

#[test]
fn aovs_depth_normal_id_and_linear_colour() {
    let dir = tmp("aov");
    let scene = dir.join("one.snl");
    std::fs::write(
        &scene,
        "snell 1\ncamera { eye 0 0 5 look_at 0 0 0 up 0 1 0 fov 30 }\n\
         material m { lambert { color 1 1 1 } }\nlight { position 0 0 10 intensity 4 }\n\
         sphere { center 0 0 0 radius 1 material m }\n",
    )
    .unwrap();
    let s = scene.to_str().unwrap();
    let run = |aov: &str, out: &Path| {
        let o = snell(&[
            "render",
            s,
            "-o",
            out.to_str().unwrap(),
            "--aov",
            aov,
            "--size",
            "5x5",
            "--numeric",
            "f64",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    };
    let depth = dir.join("depth.pfm");
    run("depth", &depth);
    let (w, h, c, d) = read_pfm(&depth);
    assert_eq!((w, h, c), (5, 5, 1));
    // The centre pixel looks straight down -z at the sphere: distance 4. Corners miss: +inf.
    assert!((d[12] - 4.0).abs() < 1e-6, "{}", d[12]);
    assert_eq!(d[0], f32::INFINITY);
    let id = dir.join("id.pfm");
    run("id", &id);
    let (_, _, _, ids) = read_pfm(&id);
    assert_eq!((ids[12], ids[0]), (0.0, -1.0));
    let normal = dir.join("n.pfm");
    run("normal", &normal);
    let (_, _, c, n) = read_pfm(&normal);
    assert_eq!(c, 3);
    assert!(
        (n[36..39]
            .iter()
            .zip([0.0, 0.0, 1.0])
            .all(|(a, b)| (a - b).abs() < 1e-6))
    );
    assert_eq!(&n[0..3], &[0.0, 0.0, 0.0]);
    // Linear colour, unclamped: the light of intensity 4 head-on gives 4 at the centre.
    let col = dir.join("c.pfm");
    run("color", &col);
    let (_, _, _, lin) = read_pfm(&col);
    assert!((lin[36] - 4.0).abs() < 1e-5, "{}", lin[36]);
    let exr = dir.join("depth.exr");
    run("depth", &exr);
    let img = image::open(&exr).unwrap().to_rgb32f();
    assert!((img.get_pixel(2, 2)[0] - 4.0).abs() < 1e-6);
    // A float AOV cannot go to a PNG.
    let o = snell(&[
        "render",
        s,
        "-o",
        dir.join("d.png").to_str().unwrap(),
        "--aov",
        "depth",
    ]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("needs a float image"), "{}", stderr(&o));
}

fn nff(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/data/nff")
        .join(name)
        .display()
        .to_string()
}

#[test]
fn nff_files_render_check_and_info_like_snl() {
    let dir = tmp("nff");
    let out = dir.join("gears.png");
    let o = snell(&[
        "render",
        &nff("gears1.nff"),
        "-o",
        out.to_str().unwrap(),
        "--size",
        "40x40",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(image::open(&out).unwrap().width(), 40);
    // The file's resolution is the default size.
    let out2 = dir.join("tetra.png");
    let o = snell(&["render", &nff("tetra2.nff"), "-o", out2.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(image::open(&out2).unwrap().width(), 512);
    // teapot1 has four `pp` at the spout's tip whose vertices lie on one line: skipped, and said so.
    let o = snell(&["check", &nff("teapot1.nff")]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).ends_with(": ok; skipped 4 polygons without area (invisible)\n"),
        "{}",
        stdout(&o)
    );
    let o = snell(&["info", &nff("teapot1.nff")]);
    let text = stdout(&o);
    assert!(
        text.contains("skipped at load: 4 polygons without area (invisible)\n"),
        "{text}"
    );
    let o = snell(&["info", &nff("gears1.nff")]);
    let text = stdout(&o);
    assert!(text.contains("objects: 574 (574 triangles)"), "{text}");
    assert!(text.contains("lights: 5"), "{text}");
    assert!(!text.contains("skipped at load"), "{text}");
    let o = snell(&["check", &nff("gears1.nff")]);
    assert!(stdout(&o).ends_with(": ok\n"), "{}", stdout(&o));
    // A polygon's triangles all report the polygon's index in the id AOV.
    let ids = dir.join("ids.pfm");
    let o = snell(&[
        "render",
        &nff("gears1.nff"),
        "-o",
        ids.to_str().unwrap(),
        "--aov",
        "id",
        "--size",
        "32x32",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (_, _, _, v) = read_pfm(&ids);
    let max = v.iter().cloned().fold(-1.0f32, f32::max);
    assert!(
        max > 0.0 && max < 147.0,
        "ids up to {max}: primitives, not triangles"
    );
}

#[test]
fn a_bad_nff_file_is_located() {
    let dir = tmp("bad-nff");
    let scene = dir.join("bad.nff");
    std::fs::write(
        &scene,
        "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 40\nhither 1\nresolution 8 8\nf 1 1 1 1 0 0 0 0\ns 0 0 zero 1\n",
    )
    .unwrap();
    let o = snell(&["check", scene.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.starts_with(&format!(
            "{}:9:7: error: expected a number",
            scene.display()
        )),
        "{err}"
    );
}

/// Renders `scene` at 48x27 with `args` to a PNG in `dir` and returns the file's bytes and standard
/// error.
fn render_png(dir: &Path, name: &str, scene: &str, args: &[&str]) -> (Vec<u8>, String) {
    let out = dir.join(name);
    let mut all = vec![
        "render",
        scene,
        "-o",
        out.to_str().unwrap(),
        "--size",
        "48x27",
    ];
    all.extend_from_slice(args);
    let o = snell(&all);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    (std::fs::read(&out).unwrap(), stderr(&o))
}

#[test]
fn spp_one_is_the_plain_render_and_more_samples_change_edges_only() {
    let dir = tmp("spp");
    let scene = example("spheres.snl");
    let (plain, _) = render_png(&dir, "plain.png", &scene, &[]);
    let (one, _) = render_png(&dir, "one.png", &scene, &["--spp", "1"]);
    assert_eq!(plain, one, "--spp 1 is the one-ray render, byte for byte");
    let (four, err) = render_png(&dir, "four.png", &scene, &["--spp", "4", "--stats"]);
    assert_ne!(plain, four);
    assert!(err.contains("sampling: stratified 4 (2x2)"), "{err}");
    // Four camera rays per pixel, exactly.
    assert!(err.contains("(primary 4.000)"), "{err}");
    let (adaptive, err) = render_png(
        &dir,
        "adaptive.png",
        &scene,
        &["--antialias", "adaptive", "--spp", "16", "--stats"],
    );
    assert!(
        err.contains("sampling: adaptive, at most 16 squares (2 levels)"),
        "{err}"
    );
    let line = err
        .lines()
        .find(|l| l.starts_with("sampling:"))
        .unwrap_or_else(|| panic!("{err}"));
    let primary: f64 = line
        .rsplit("(primary ")
        .next()
        .and_then(|s| s.trim_end_matches(')').parse().ok())
        .unwrap_or_else(|| panic!("{line}"));
    // Corners everywhere, more at edges: more than one ray per pixel, fewer than the 25 of the full grid.
    assert!(primary > 1.0 && primary < 25.0, "{line}");
    assert_ne!(adaptive, plain);
}

#[test]
fn antialiased_images_are_identical_at_any_thread_count() {
    let dir = tmp("spp-threads");
    let scene = example("mirror-lights.snl");
    for args in [["--spp", "9"], ["--antialias", "adaptive"]] {
        let mut first: Option<Vec<u8>> = None;
        for threads in ["1", "2", "3"] {
            let mut a = args.to_vec();
            a.extend(["--threads", threads]);
            let (bytes, _) = render_png(&dir, &format!("{threads}.png"), &scene, &a);
            match &first {
                None => first = Some(bytes),
                Some(f) => assert!(*f == bytes, "{args:?} at {threads} threads"),
            }
        }
    }
}

#[test]
fn bad_sample_counts_are_refused_clearly() {
    let dir = tmp("spp-bad");
    let out = dir.join("a.png");
    let scene = example("spheres.snl");
    let run = |args: &[&str]| {
        let mut v = vec![
            "render",
            &scene,
            "-o",
            out.to_str().unwrap(),
            "--size",
            "8x8",
        ];
        v.extend_from_slice(args);
        let o = snell(&v);
        assert!(!o.status.success(), "{args:?}");
        assert!(!out.exists(), "{args:?} left an image");
        stderr(&o)
    };
    assert_eq!(
        run(&["--spp", "0"]).trim(),
        "error: --spp 0: a pixel needs at least 1 sample"
    );
    assert_eq!(
        run(&["--spp", "5"]).trim(),
        "error: --spp 5: stratified sampling takes a square number of samples per pixel (1, 4, 9, \
         16, ..., 256), found 5"
    );
    assert_eq!(
        run(&["--spp", "1000000"]).trim(),
        "error: --spp 1000000: at most 256 samples per pixel (16 x 16), found 1000000"
    );
    assert_eq!(
        run(&["--antialias", "adaptive", "--spp", "8"]).trim(),
        "error: --spp 8: adaptive sampling subdivides a pixel into 1, 4, 16, 64 or 256 squares, \
         found 8"
    );
    assert!(run(&["--spp", "-1"]).contains("-1"));
    assert!(run(&["--spp", "99999999999"]).contains("--spp"));
    // Fixed point places 16383 positions across exactly: 1024 pixels of 16 samples are too many.
    let e = {
        let o = snell(&[
            "render",
            &scene,
            "-o",
            out.to_str().unwrap(),
            "--size",
            "1024x2",
            "--numeric",
            "fixed",
            "--spp",
            "256",
        ]);
        assert!(!o.status.success());
        stderr(&o)
    };
    assert!(
        e.contains(
            "too many sample positions across the image for this numeric type: at most 16383"
        ),
        "{e}"
    );
}

#[test]
fn scene_sampling_settings_apply_and_the_command_line_overrides_them() {
    let dir = tmp("spp-scene");
    let src = std::fs::read_to_string(example("spheres.snl")).unwrap();
    let scene = dir.join("aa.snl");
    let render = "render { max_depth 10 min_contribution 0.002 fresnel exact }";
    assert!(src.contains(render));
    let src = src.replace(
        render,
        "render { max_depth 10 min_contribution 0.002 antialias adaptive samples 4 }",
    );
    std::fs::write(&scene, src).unwrap();
    let scene = scene.to_str().unwrap();
    let (_, err) = render_png(&dir, "scene.png", scene, &["--stats"]);
    assert!(
        err.contains("sampling: adaptive, at most 4 squares (1 levels)"),
        "{err}"
    );
    let (_, err) = render_png(&dir, "cli.png", scene, &["--stats", "--spp", "64"]);
    assert!(
        err.contains("sampling: adaptive, at most 64 squares (3 levels)"),
        "{err}"
    );
    let (_, err) = render_png(
        &dir,
        "strat.png",
        scene,
        &["--stats", "--antialias", "stratified"],
    );
    assert!(
        err.contains("sampling: 1 sample (the pixel centre)"),
        "{err}"
    );
    let info = snell(&["info", scene]);
    assert!(
        stdout(&info)
            .contains("sampling: adaptive, at most 4 squares (1 levels), contrast 0.003922"),
        "{}",
        stdout(&info)
    );
    // Through the display adapter too, with its coarser contrast.
    let (_, err) = render_png(
        &dir,
        "panel.png",
        scene,
        &["--stats", "--display", "rgb565"],
    );
    assert!(err.contains("contrast 0.032258"), "{err}");
}

#[test]
fn info_and_stats_say_what_the_peers_skip() {
    let tiny = example("peers/tinyraytracer.snl");
    let o = snell(&["info", &tiny]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(
        out.contains("  shadow rays stop at the first opaque occluder, whichever is nearest\n"),
        "{out}"
    );
    assert!(out.contains("  no sky: constant background\n"), "{out}");
    let o = snell(&["info", &example("peers/business-card.snl")]);
    let out = stdout(&o);
    assert!(!out.contains("no sky"), "{out}");
    assert!(
        out.contains("no dielectrics: each path traced as a chain, without the ray stack"),
        "{out}"
    );
    // The mirror ball's highlight of exponent 1425 is exactly 0 at most of its points: those shadow
    // rays are skipped and counted.
    let dir = tmp("skipped");
    let png = dir.join("t.png");
    let o = snell(&[
        "render",
        &tiny,
        "-o",
        png.to_str().unwrap(),
        "--size",
        "64x48",
        "--stats",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    // The `--stats` line that starts with `label` and the number after it.
    let stat = |err: &str, label: &str| -> (String, u64) {
        let line = err
            .lines()
            .find(|l| l.starts_with(label))
            .unwrap_or_else(|| panic!("{err}"));
        let n = line[label.len()..]
            .split_whitespace()
            .next()
            .unwrap()
            .parse()
            .unwrap();
        (line.to_string(), n)
    };
    let (line, n) = stat(&err, "skipped: ");
    assert!(n > 0, "{line}");
    assert!(
        line.contains("shadow rays toward lights that could add nothing"),
        "{line}"
    );
    // Five objects, searched as a flat list: most of the primary rays' sphere tests are culled.
    let culled = |err: &str| stat(err, "culled: ").1;
    let n = culled(&err);
    assert!(n > 64 * 48 && n < 64 * 48 * 5, "{err}");
    // Shadow rays leave a sphere outward or the board upward and skip its test, reflections off the
    // spheres too: more than one per pixel.
    let left_out = |err: &str| stat(err, "left out: ").1;
    assert!(left_out(&err) > 64 * 48, "{err}");
    let o = snell(&["info", &tiny]);
    assert!(
        stdout(&o).contains("  objects outside a primary ray's image window: not tested by it"),
        "{}",
        stdout(&o)
    );
    assert!(
        stdout(&o).contains("  the object a ray leaves, where it cannot meet it again"),
        "{}",
        stdout(&o)
    );
    // A BVH culls by itself: nothing is counted, and info does not claim it.
    let balls = data("nff/balls2.nff");
    let o = snell(&[
        "render",
        &balls,
        "-o",
        png.to_str().unwrap(),
        "--size",
        "32x32",
        "--stats",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(culled(&stderr(&o)), 0, "{}", stderr(&o));
    assert_eq!(left_out(&stderr(&o)), 0, "{}", stderr(&o));
    let o = snell(&["info", &balls]);
    assert!(!stdout(&o).contains("image window"), "{}", stdout(&o));
    assert!(!stdout(&o).contains("a ray leaves"), "{}", stdout(&o));
}

/// An image larger than the machine can hold is refused before anything is allocated, with a clear
/// error and no file, instead of the allocation failure's abort: run under an address-space limit of
/// 3 GB (`ulimit -v`), a 32768x32768 PNG (15 GiB of buffers) and panel image (3 GiB) are refused.
#[cfg(target_os = "linux")]
#[test]
fn an_image_too_large_for_memory_is_a_clear_error() {
    let dir = tmp("too-large");
    let out = dir.join("big.png");
    for extra in [&[][..], &["--display", "rgb565"][..]] {
        let mut args = vec![
            "render".to_string(),
            example("spheres.snl"),
            "--size".into(),
            "32768x32768".into(),
            "-o".into(),
            out.display().to_string(),
        ];
        args.extend(extra.iter().map(|s| s.to_string()));
        let o = Command::new("sh")
            .arg("-c")
            .arg("ulimit -v 3000000 && exec \"$0\" \"$@\"")
            .arg(env!("CARGO_BIN_EXE_snell"))
            .args(&args)
            .output()
            .expect("running snell under sh");
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{extra:?}: {err}");
        assert!(
            err.contains("spheres.snl: error: a 32768x32768 image needs")
                && err.contains("more than this machine can allocate"),
            "{extra:?}: {err}"
        );
        assert!(!out.exists(), "{extra:?}: an output file was written");
    }
}

/// `snell bench` checks the memory of its images (a reference, a render and a copy) before it
/// allocates them, as `render` does: a clear error, exit 1, and nothing written in its directory.
#[test]
fn a_bench_too_large_for_memory_is_a_clear_error() {
    let dir = tmp("bench-too-large");
    let out = dir.join("bench");
    let o = Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 3000000 && exec \"$0\" \"$@\"")
        .arg(env!("CARGO_BIN_EXE_snell"))
        .args([
            "bench",
            &example("spheres.snl"),
            "--size",
            "16384x16384",
            "--quick",
            "--runs",
            "1",
            "--out",
            &out.display().to_string(),
        ])
        .output()
        .expect("running snell under sh");
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains(
            "spheres.snl: error: a 16384x16384 image needs 9.8 GiB of memory to benchmark"
        ) && err.contains("more than this machine can allocate"),
        "{err}"
    );
    let written: Vec<_> = std::fs::read_dir(&out)
        .map(|d| d.flatten().map(|e| e.path()).collect())
        .unwrap_or_default();
    assert!(written.is_empty(), "written: {written:?}");
}
