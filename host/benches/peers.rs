//! The peer replicas against their figures (issue 8): the tinyraytracer scene at 1024x768, the business
//! card at 320x240 and SPD balls2 at 512x512, in f32, one thread, parse and BVH build outside the timed
//! loop; then the same renders on two threads. The runs are interleaved (each round renders every scene
//! once in every configuration), so that the load of a shared machine falls on all of them alike, and the
//! table shows medians, the two-thread speed-up as the median of each round's ratio, and the load average
//! before and after.
//!
//! One-thread renders are timed twice: wall clock, and the CPU time of the rendering thread
//! (`CLOCK_THREAD_CPUTIME_ID`), which other processes on a shared machine do not inflate (only
//! their effect on caches and frequency remains, and on these machines it is large: a process sharing
//! the core can slow a render by 40%, so the rounds of one run fall into a fast and a slow group). The
//! table gives the median of the CPU times and, beside it, the fastest round. Each round also renders each scene on this thread
//! with every shadow ray cast (no skipping of dark lights), with every shadow ray searched in full (no
//! shadow cache), with every primary ray tested against every object (no primary-ray culling) and with
//! every ray leaving a surface tested against the object it leaves, for what each saves.
//!
//! `cargo bench -p snell-host --bench peers [-- --rounds N]` (default 15 rounds).

use std::path::Path;
use std::time::Instant;

use snell_core::Stats;
use snell_host::{render_image, with_scene, AccelStorage, RenderOptions};

mod common;
use common::{loadavg, median, ms, render_here, thread_cpu};

/// One peer workload.
struct Peer {
    name: &'static str,
    file: &'static str,
    width: u32,
    height: u32,
    /// The target for one thread, in milliseconds.
    target_ms: f64,
}

const PEERS: [Peer; 3] = [
    Peer {
        name: "tinyraytracer",
        file: "examples/scenes/peers/tinyraytracer.snl",
        width: 1024,
        height: 768,
        target_ms: 499.0 / 3.0,
    },
    Peer {
        name: "business card",
        file: "examples/scenes/peers/business-card.snl",
        width: 320,
        height: 240,
        target_ms: 11.2 / 2.0,
    },
    Peer {
        name: "balls2",
        file: "tests/data/nff/balls2.nff",
        width: 512,
        height: 512,
        target_ms: 850.0 / 5.0,
    },
];

/// Per peer: one-thread times, `render_image` times on one and on two threads.
#[derive(Default)]
struct Times {
    here: Vec<f64>,
    cpu: Vec<f64>,
    cpu_noskip: Vec<f64>,
    cpu_nocache: Vec<f64>,
    cpu_nocull: Vec<f64>,
    cpu_noleave: Vec<f64>,
    pool1: Vec<f64>,
    pool2: Vec<f64>,
    ratio: Vec<f64>,
    stats: Stats,
    bvh: bool,
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let rounds = args
        .iter()
        .position(|a| a == "--rounds")
        .and_then(|i| args.get(i + 1))
        .and_then(|s| s.parse().ok())
        .unwrap_or(15usize);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let texts: Vec<String> = PEERS
        .iter()
        .map(|p| std::fs::read_to_string(root.join(p.file)).expect("peer scene file"))
        .collect();
    let load_before = loadavg();
    let mut times: Vec<Times> = PEERS.iter().map(|_| Times::default()).collect();
    with_scene::<f32, _>(PEERS[0].file, &texts[0], |s0| {
        with_scene::<f32, _>(PEERS[1].file, &texts[1], |s1| {
            with_scene::<f32, _>(PEERS[2].file, &texts[2], |s2| {
                let mut a0 = AccelStorage::new();
                let mut a1 = AccelStorage::new();
                let mut a2 = AccelStorage::new();
                let renderers = [
                    a0.renderer(PEERS[0].file, &s0.scene)?,
                    a1.renderer(PEERS[1].file, &s1.scene)?,
                    a2.renderer(PEERS[2].file, &s2.scene)?,
                ];
                // One warm-up round, not counted.
                for round in 0..=rounds {
                    for ((p, r), t) in PEERS.iter().zip(&renderers).zip(&mut times) {
                        let (start, cpu0) = (Instant::now(), thread_cpu());
                        let stats = render_here(r, p.width, p.height);
                        let (here, cpu) = (ms(start.elapsed()), ms(thread_cpu() - cpu0));
                        // The same render casting every shadow ray: what the skipping saves.
                        let mut all = *r;
                        all.set_shadow_skipping(false);
                        let cpu1 = thread_cpu();
                        render_here(&all, p.width, p.height);
                        let noskip = ms(thread_cpu() - cpu1);
                        // The same render searching the whole scene for every shadow ray.
                        let mut full = *r;
                        full.set_shadow_cache(false);
                        let cpu2 = thread_cpu();
                        render_here(&full, p.width, p.height);
                        let nocache = ms(thread_cpu() - cpu2);
                        // The same render testing every primary ray against every object.
                        let mut every = *r;
                        every.set_primary_culling(false);
                        let cpu3 = thread_cpu();
                        render_here(&every, p.width, p.height);
                        let nocull = ms(thread_cpu() - cpu3);
                        // The same render testing every ray leaving a surface against the object it
                        // leaves.
                        let mut leaving = *r;
                        leaving.set_leaving_skips(false);
                        let cpu4 = thread_cpu();
                        render_here(&leaving, p.width, p.height);
                        let noleave = ms(thread_cpu() - cpu4);
                        let opts = |n| RenderOptions {
                            threads: Some(n),
                            progress: false,
                        };
                        let start = Instant::now();
                        let one = render_image(r, p.width, p.height, opts(1)).expect("render");
                        let pool1 = ms(start.elapsed());
                        let start = Instant::now();
                        let two = render_image(r, p.width, p.height, opts(2)).expect("render");
                        let pool2 = ms(start.elapsed());
                        assert_eq!(one.0, two.0, "{}: two threads changed the image", p.name);
                        if round > 0 {
                            t.here.push(here);
                            t.cpu.push(cpu);
                            t.cpu_noskip.push(noskip);
                            t.cpu_nocache.push(nocache);
                            t.cpu_nocull.push(nocull);
                            t.cpu_noleave.push(noleave);
                            t.pool1.push(pool1);
                            t.pool2.push(pool2);
                            t.ratio.push(pool1 / pool2);
                            t.stats = stats;
                            t.bvh = r.uses_bvh();
                        }
                    }
                }
                Ok(())
            })
        })
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let load_after = loadavg();
    println!(
        "peers, f32, {rounds} interleaved rounds; load average before {load_before}, after {load_after}"
    );
    println!();
    println!(
        "| peer | shadow rays skipped | CPU time, every shadow ray cast | with skipping | ratio |"
    );
    println!("|---|---:|---:|---:|---:|");
    for (p, t) in PEERS.iter().zip(&mut times) {
        let (all, skip) = (median(&mut t.cpu_noskip), median(&mut t.cpu));
        println!(
            "| {} | {} of {} | {:.2} ms | {:.2} ms | {:.2} |",
            p.name,
            t.stats.shadow_rays_skipped,
            t.stats.shadow_rays_skipped + t.stats.shadow_rays,
            all,
            skip,
            skip / all
        );
    }
    println!();
    println!("| peer | BVH | CPU time, every shadow ray searched in full | with the shadow cache | ratio |");
    println!("|---|---|---:|---:|---:|");
    for (p, t) in PEERS.iter().zip(&mut times) {
        let (full, cached) = (median(&mut t.cpu_nocache), median(&mut t.cpu));
        println!(
            "| {} | {} | {:.2} ms | {:.2} ms | {:.2} |",
            p.name,
            if t.bvh {
                "yes"
            } else {
                "no (the cache is not used)"
            },
            full,
            cached,
            cached / full
        );
    }
    println!();
    tests_left_out(
        &mut times,
        "primary-ray object tests culled",
        "every primary ray tested against every object",
        "with culling",
        |s| s.primary_tests_culled,
        |t| &mut t.cpu_nocull,
    );
    tests_left_out(
        &mut times,
        "tests of the object a ray leaves left out",
        "every ray leaving a surface tested against it",
        "with them left out",
        |s| s.leaving_tests_skipped,
        |t| &mut t.cpu_noleave,
    );
    println!(
        "| peer | size | 1 thread, CPU time: median (fastest) | 1 thread, wall (min-max) | target | met (CPU: median, fastest) | rays/pixel | 1 thread, pool | 2 threads | speed-up (median of rounds) |"
    );
    println!("|---|---|---:|---:|---:|---|---:|---:|---:|---:|");
    for (p, t) in PEERS.iter().zip(&mut times) {
        let (lo, hi) = (
            t.here.iter().copied().fold(f64::INFINITY, f64::min),
            t.here.iter().copied().fold(0.0, f64::max),
        );
        let here = median(&mut t.here);
        let cpu_min = t.cpu.iter().copied().fold(f64::INFINITY, f64::min);
        let cpu = median(&mut t.cpu);
        let met = |ms: f64| if ms <= p.target_ms { "yes" } else { "no" };
        let rays = t.stats.total_rays() as f64 / t.stats.pixels.max(1) as f64;
        println!(
            "| {} | {}x{} | {:.2} ms ({:.2} ms) | {:.2} ms ({:.2}-{:.2}) | {:.1} ms | {}, {} | {:.2} | {:.2} ms | {:.2} ms | {:.2}x |",
            p.name,
            p.width,
            p.height,
            cpu,
            cpu_min,
            here,
            lo,
            hi,
            p.target_ms,
            met(cpu),
            met(cpu_min),
            rays,
            median(&mut t.pool1),
            median(&mut t.pool2),
            median(&mut t.ratio),
        );
    }
}

/// A table of object tests a saving leaves out (in all and per pixel) and the one-thread CPU time
/// without the saving (`without`, that column's `heading`) and with it.
fn tests_left_out(
    times: &mut [Times],
    count: &str,
    heading: &str,
    with: &str,
    left_out: impl Fn(&Stats) -> u64,
    without: impl Fn(&mut Times) -> &mut Vec<f64>,
) {
    println!("| peer | {count} | CPU time, {heading} | {with} | ratio |");
    println!("|---|---:|---:|---:|---:|");
    for (p, t) in PEERS.iter().zip(times.iter_mut()) {
        let (off, on) = (median(without(t)), median(&mut t.cpu));
        let n = left_out(&t.stats);
        println!(
            "| {} | {} ({:.2} per pixel) | {:.2} ms | {:.2} ms | {:.2} |",
            p.name,
            n,
            n as f64 / t.stats.pixels.max(1) as f64,
            off,
            on,
            on / off
        );
    }
    println!();
}
