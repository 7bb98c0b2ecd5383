//! `snell bench --quick` end to end through the built binary: the CSV's rows and columns, the reference's
//! zero error, the Markdown report and the charts. No test here looks at a time.

use std::path::{Path, PathBuf};
use std::process::Command;

fn example(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../examples/scenes")
        .join(name)
        .display()
        .to_string()
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("snell-bench-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn quick_bench_writes_csv_markdown_and_charts() {
    let out = tmp("quick");
    let o = Command::new(env!("CARGO_BIN_EXE_snell"))
        .args([
            "bench",
            &example("absorption.snl"),
            &example("spheres.snl"),
            "--quick",
            "--size",
            "32x18",
            "--runs",
            "2",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .expect("running snell");
    let stderr = String::from_utf8_lossy(&o.stderr);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stdout.contains("absorption: 32x18, 25 configurations"),
        "{stdout}"
    );

    let csv = std::fs::read_to_string(out.join("bench.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header, snell_host::bench::CSV_COLUMNS);
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // 2 scenes x (24 configurations + the reference).
    assert_eq!(rows.len(), 2 * 25);
    assert!(rows.iter().all(|r| r.len() == header.len()));
    for scene in ["absorption", "spheres"] {
        let mine: Vec<&Vec<&str>> = rows.iter().filter(|r| r[col("scene")] == scene).collect();
        assert_eq!(mine.len(), 25, "{scene}");
        let refs: Vec<&&Vec<&str>> = mine
            .iter()
            .filter(|r| r[col("reference")] == "true")
            .collect();
        assert_eq!(refs.len(), 1, "{scene}: one reference row");
        let r = refs[0];
        assert_eq!(r[col("numeric")], "f64");
        assert_eq!(r[col("fresnel")], "exact");
        assert_eq!(r[col("max_depth")], "16");
        assert_eq!(r[col("min_contribution")], "0");
        assert_eq!(r[col("rmse_srgb8")].parse::<f64>().unwrap(), 0.0);
        assert_eq!(r[col("rmse_linear")].parse::<f64>().unwrap(), 0.0);
        assert_eq!(r[col("max_abs_srgb8")], "0");
        assert_eq!(r[col("frac_over_one_step")].parse::<f64>().unwrap(), 0.0);
        assert_eq!(r[col("psnr_db")], "inf");
        // The most accurate render is never dominated.
        assert_eq!(r[col("pareto")], "true");
        for row in &mine {
            assert_eq!((row[col("width")], row[col("height")]), ("32", "18"));
            assert_eq!(row[col("runs")], "2");
            assert_eq!(row[col("threads")], "1");
            assert!(row[col("time_ms_median")].parse::<f64>().unwrap() > 0.0);
            assert!(row[col("rays")].parse::<u64>().unwrap() >= 32 * 18);
            let rmse: f64 = row[col("rmse_srgb8")].parse().unwrap();
            assert!((0.0..=255.0).contains(&rmse));
        }
        // Every numeric type, both Fresnel models, depths 1 and 2, cut-offs 0 and 1/64.
        for (n, f, d, c) in [
            ("f32", "schlick", "2", "1/64"),
            ("fixed", "exact", "1", "0"),
            ("f64", "schlick", "1", "1/64"),
        ] {
            assert!(
                mine.iter().any(|r| r[col("numeric")] == n
                    && r[col("fresnel")] == f
                    && r[col("max_depth")] == d
                    && r[col("min_contribution")] == c),
                "{scene}: no row {n} {f} {d} {c}"
            );
        }
        // Depth 1 of a scene of glass misses light that the reference has.
        let shallow = mine
            .iter()
            .find(|r| r[col("numeric")] == "f64" && r[col("max_depth")] == "1")
            .unwrap();
        assert!(shallow[col("rmse_srgb8")].parse::<f64>().unwrap() > 0.0);

        let png = out.join(format!("pareto-{scene}.png"));
        let img = image::open(&png).unwrap();
        assert_eq!(
            (img.width(), img.height()),
            snell_host::bench::CHART_SIZE,
            "{scene}"
        );
    }

    let md = std::fs::read_to_string(out.join("bench.md")).unwrap();
    assert!(md.contains("Command: `snell bench "), "{md}");
    assert!(md.contains("### absorption (32x18"), "{md}");
    assert!(md.contains("### spheres (32x18"), "{md}");
    assert!(md.contains("| ◆ | f64 reference |"), "{md}");
    // Only the outputs are left: every temporary file was renamed.
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "antialias.csv",
            "bench.csv",
            "bench.md",
            "pareto-absorption.png",
            "pareto-spheres.png"
        ]
    );
    assert!(md.contains("## Antialiasing"), "{md}");
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn the_antialiasing_sweep_alone_measures_error_rays_and_savings() {
    let out = tmp("antialias");
    let o = Command::new(env!("CARGO_BIN_EXE_snell"))
        .args([
            "bench",
            &example("spheres.snl"),
            "--sweep",
            "antialias",
            "--quick",
            "--size",
            "40x24",
            "--runs",
            "1",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .expect("running snell");
    let stderr = String::from_utf8_lossy(&o.stderr);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stdout.contains("spheres: 40x24, antialiasing, 6 configurations; adaptive 4 "),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(out.join("antialias.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header, snell_host::bench_aa::CSV_COLUMNS);
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // The reference and the quick sweep: stratified 1, 4, 16, adaptive 4, 16.
    assert_eq!(rows.len(), 6);
    let row = |mode: &str, samples: &str| {
        rows.iter()
            .find(|r| r[col("mode")] == mode && r[col("samples")] == samples)
            .unwrap_or_else(|| panic!("no row {mode} {samples}"))
    };
    let num = |r: &Vec<&str>, c: &str| r[col(c)].parse::<f64>().unwrap();
    let reference = row("stratified", "256");
    assert_eq!(reference[col("reference")], "true");
    assert_eq!(num(reference, "rmse_srgb8"), 0.0);
    assert_eq!(num(reference, "primary_per_pixel"), 256.0);
    assert_eq!(num(row("stratified", "1"), "primary_per_pixel"), 1.0);
    assert_eq!(num(row("stratified", "16"), "primary_per_pixel"), 16.0);
    // More samples, less error.
    assert!(num(row("stratified", "16"), "rmse_srgb8") < num(row("stratified", "1"), "rmse_srgb8"));
    for samples in ["4", "16"] {
        let a = row("adaptive", samples);
        // Corners first: at least one ray per pixel, at most the full grid.
        let primary = num(a, "primary_per_pixel");
        assert!((1.0..25.0).contains(&primary), "{a:?}");
        assert!(a[col("time_ms_median")].parse::<f64>().unwrap() > 0.0);
        assert!(!a[col("saving")].is_empty(), "adaptive {samples}: {a:?}");
    }
    let md = std::fs::read_to_string(out.join("bench.md")).unwrap();
    assert!(md.contains("## Antialiasing"), "{md}");
    assert!(md.contains("### spheres (40x24)"), "{md}");
    assert!(!md.contains("Pareto"), "{md}");
    assert!(!out.join("bench.csv").exists());
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn bench_refuses_a_missing_scene() {
    let out = tmp("missing");
    let o = Command::new(env!("CARGO_BIN_EXE_snell"))
        .args([
            "bench",
            "no-such-scene.snl",
            "--quick",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .expect("running snell");
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("no-such-scene.snl: error: cannot read scene"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&out);
}
