//! What the scene analysis saves (issue 8): every example scene (peers included) rendered in f32 on one
//! thread with the trace specialised to what the scene uses, and with it assuming every feature
//! (`Renderer::set_scene_analysis(false)`: the IOR stack, Beer-Lambert, texture lookups, ambient terms,
//! shadow queries through glass), and then with every shadow ray cast (`set_shadow_skipping(false)`).
//! `tests/tests/scene_analysis.rs` checks that the images are the same bit for bit; this measures the
//! time. Rounds are interleaved (each renders every scene in every configuration) so that the load of a
//! shared machine falls on all alike; times are the rendering thread's CPU time, medians.
//!
//! `cargo bench -p snell-host --bench analysis [-- --rounds N --size WxH]` (default 9 rounds, 200x150).

use std::path::Path;

use snell_core::Features;
use snell_host::{with_scene, AccelStorage};

mod common;
use common::{loadavg, median, ms, render_here, thread_cpu};

/// The features a scene uses, in a few letters: r refraction, a absorption, n nested media,
/// p priorities, m mirrors, h highlights, s shadows, e ambient, t textures.
fn letters(f: Features) -> String {
    [
        (f.refraction, 'r'),
        (f.absorption, 'a'),
        (f.nested_media, 'n'),
        (f.priorities, 'p'),
        (f.mirrors, 'm'),
        (f.highlights, 'h'),
        (f.shadows, 's'),
        (f.ambient, 'e'),
        (f.textures, 't'),
    ]
    .iter()
    .map(|&(on, c)| if on { c } else { '-' })
    .collect()
}

/// One scene's measurements.
struct Row {
    name: String,
    features: Features,
    /// CPU times (ms): specialised, assuming every feature, casting every shadow ray.
    times: [Vec<f64>; 3],
}

fn arg<'a>(args: &'a [String], name: &str) -> Option<&'a str> {
    let i = args.iter().position(|a| a == name)?;
    args.get(i + 1).map(String::as_str)
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let rounds: usize = arg(&args, "--rounds")
        .and_then(|s| s.parse().ok())
        .unwrap_or(9);
    let (w, h) = arg(&args, "--size")
        .and_then(|s| s.split_once('x'))
        .and_then(|(a, b)| Some((a.parse().ok()?, b.parse().ok()?)))
        .unwrap_or((200u32, 150u32));
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/scenes");
    let mut files = Vec::new();
    for dir in [root.clone(), root.join("peers")] {
        for e in std::fs::read_dir(&dir).expect("examples/scenes") {
            let p = e.expect("directory entry").path();
            if p.extension().is_some_and(|x| x == "snl") {
                files.push(p);
            }
        }
    }
    files.sort();
    let load_before = loadavg();
    let mut rows: Vec<Row> = Vec::new();
    let texts: Vec<String> = files
        .iter()
        .map(|p| std::fs::read_to_string(p).expect("scene file"))
        .collect();
    for round in 0..=rounds {
        for (i, (path, text)) in files.iter().zip(&texts).enumerate() {
            let file = path.display().to_string();
            with_scene::<f32, _>(&file, text, |parsed| {
                let mut accel = AccelStorage::new();
                let r = accel.renderer(&file, &parsed.scene)?;
                let mut all = r;
                all.set_scene_analysis(false);
                let mut every_ray = r;
                every_ray.set_shadow_skipping(false);
                let mut t = [0.0; 3];
                for (k, renderer) in [r, all, every_ray].iter().enumerate() {
                    let c0 = thread_cpu();
                    render_here(renderer, w, h);
                    t[k] = ms(thread_cpu() - c0);
                }
                if rows.len() <= i {
                    let name = path
                        .strip_prefix(&root)
                        .unwrap_or(path)
                        .display()
                        .to_string();
                    rows.push(Row {
                        name,
                        features: r.features(),
                        times: Default::default(),
                    });
                }
                // Round 0 warms up and is not counted.
                if round > 0 {
                    for (times, t) in rows[i].times.iter_mut().zip(t) {
                        times.push(t);
                    }
                }
                Ok(())
            })
            .unwrap_or_else(|e| panic!("{e}"));
        }
    }
    println!(
        "scene analysis, f32, {w}x{h}, one thread, {rounds} interleaved rounds; load average before \
         {load_before}, after {}",
        loadavg()
    );
    println!();
    println!("features: r refraction, a absorption, n nested media, p priorities, m mirrors, h highlights, s shadows, e ambient, t textures");
    println!();
    println!("| scene | features | specialised | assuming every feature | saving | every shadow ray cast | saving |");
    println!("|---|---|---:|---:|---:|---:|---:|");
    for row in &mut rows {
        let [on, off, noskip] = row.times.each_mut().map(|t| median(t));
        println!(
            "| {} | `{}` | {on:.2} ms | {off:.2} ms | {:.2}x | {noskip:.2} ms | {:.2}x |",
            row.name,
            letters(row.features),
            off / on,
            noskip / on
        );
    }
}
