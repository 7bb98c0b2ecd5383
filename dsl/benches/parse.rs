//! Parse time against input size, 1 KB to 10 MB, for generated `.snl` and NFF scenes: the capacities
//! scan plus the parse into storage allocated once outside the loop (what a host does per file, less the
//! allocation). Linear parsing shows as a constant throughput (MB/s) across sizes; see
//! `docs/reliability.md` for a recorded run.
//!
//! `cargo bench -p snell-dsl --bench parse`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use snell_core::{Light, Material, Object, Vec3};
use snell_dsl::{
    capacities, nff_capacities, parse_nff, parse_scene, MaterialName, NffBuffers, SceneBuffers,
};

/// Input sizes: 1 KB to 10 MB.
const SIZES: [usize; 5] = [1_000, 10_000, 100_000, 1_000_000, 10_000_000];

/// A `.snl` scene of about `bytes` bytes: a material every 16 shapes (so name look-ups grow with the
/// scene), shapes of every kind, lights now and then.
fn snl(bytes: usize) -> String {
    let mut s = String::from(
        "snell 1\nimage 64 48\ncamera { eye 0 2 20 look_at 0 0 0 fov 40 }\nambient 0.1\n",
    );
    let mut i = 0usize;
    while s.len() < bytes {
        let (x, y, z) = (
            (i % 97) as f64 * 0.25,
            (i % 89) as f64 * 0.125,
            (i % 83) as f64 * 0.5,
        );
        let m = i / 16;
        let line = match i % 16 {
            0 => format!(
                "material m{m} {{ lambert {{ color 0.{} 0.5 0.25 kd 0.8 ka 1 }} highlight {{ ks 0.3 exponent 40 }} }}\n",
                i % 10
            ),
            1 => format!("light {{ position {x} 10 {z} intensity 0.1 }}\n"),
            2..=4 => format!("sphere {{ center {x} {y} {z} radius 0.5 material m{m} }}\n"),
            5 | 6 => format!(
                "triangle {{ a {x} {y} {z} b {} {y} {z} c {x} {} {z} material m{m} }}\n",
                x + 1.0,
                y + 1.0
            ),
            7 => format!(
                "box {{ min {x} {y} {z} max {} {} {} material m{} }}\n",
                x + 0.5,
                y + 0.5,
                z + 0.5,
                (i * 7) % (m + 1)
            ),
            8 => format!("disk {{ center {x} {y} {z} normal 0 1 0 radius 0.3 material m{m} }}\n"),
            9 => format!(
                "cone {{ base {x} {y} {z} apex {x} {} {z} radius 0.4 apex_radius 0.1 material m{m} }}\n",
                y + 1.0
            ),
            10 => format!(
                "parallelogram {{ corner {x} {y} {z} u 1 0 0 v 0 0 1 material m{m} }}\n"
            ),
            11 => "# a comment line between statements\n".to_string(),
            _ => format!("sphere {{ center {x} {z} {y} radius 0.25 material m{} }}\n", (i * 13) % (m + 1)),
        };
        s.push_str(&line);
        i += 1;
    }
    s
}

/// An NFF scene of about `bytes` bytes: materials, spheres, cones, quadrilaterals and smooth triangles.
fn nff(bytes: usize) -> String {
    let mut s = String::from(
        "v\nfrom 0 -20 2\nat 0 0 0\nup 0 0 1\nangle 40\nhither 1\nresolution 64 48\nb 0.1 0.1 0.2\n",
    );
    let mut i = 0usize;
    while s.len() < bytes {
        let (x, y, z) = (
            (i % 97) as f64 * 0.25,
            (i % 89) as f64 * 0.125,
            (i % 83) as f64 * 0.5,
        );
        let line = match i % 8 {
            0 => format!("f 0.{} 0.5 0.25 0.7 0.3 40 0 1\n", i % 10),
            1 => format!("l {x} {y} 10\n"),
            2 | 3 => format!("s {x} {y} {z} 0.5\n"),
            4 => format!("c\n{x} {y} {z} 0.4\n{x} {y} {} 0.1\n", z + 1.0),
            5 => format!(
                "p 4\n{x} {y} {z}\n{} {y} {z}\n{} {} {z}\n{x} {} {z}\n",
                x + 1.0,
                x + 1.0,
                y + 1.0,
                y + 1.0
            ),
            6 => format!(
                "pp 3\n{x} {y} {z} 0 0 1\n{} {y} {z} 0 0.1 1\n{x} {} {z} 0.1 0 1\n",
                x + 1.0,
                y + 1.0
            ),
            _ => format!("s {x} {z} {y} 0.25\n"),
        };
        s.push_str(&line);
        i += 1;
    }
    s
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("parse");
    group.sample_size(10);
    for &n in &SIZES {
        let src = snl(n);
        let caps = capacities(&src);
        let mut o = vec![Object::<f32>::default(); caps.objects];
        let mut m = vec![Material::<f32>::default(); caps.materials];
        let mut l = vec![Light::<f32>::default(); caps.lights];
        let mut names = vec![MaterialName::default(); caps.materials];
        group.throughput(Throughput::Bytes(src.len() as u64));
        group.bench_function(BenchmarkId::new("snl", n), |b| {
            b.iter(|| {
                let caps = capacities(&src);
                assert_eq!(caps.objects, o.len());
                let buffers = SceneBuffers::new(&mut o, &mut m, &mut l, &mut names);
                parse_scene::<f32>(&src, buffers)
                    .unwrap()
                    .scene
                    .objects
                    .len()
            })
        });
        let src = nff(n);
        let caps = nff_capacities(&src);
        let mut o = vec![Object::<f32>::default(); caps.objects];
        let mut m = vec![Material::<f32>::default(); caps.materials];
        let mut l = vec![Light::<f32>::default(); caps.lights];
        let mut prims = vec![0u32; caps.objects];
        let mut vs = vec![Vec3::<f32>::ZERO; caps.max_polygon_vertices];
        let mut ns = vec![Vec3::<f32>::ZERO; caps.max_polygon_vertices];
        let mut is = vec![0u32; caps.max_polygon_vertices];
        group.throughput(Throughput::Bytes(src.len() as u64));
        group.bench_function(BenchmarkId::new("nff", n), |b| {
            b.iter(|| {
                let caps = nff_capacities(&src);
                assert_eq!(caps.objects, o.len());
                let buffers = NffBuffers::new(
                    &mut o, &mut m, &mut l, &mut prims, &mut vs, &mut ns, &mut is,
                );
                parse_nff::<f32>(&src, buffers).unwrap().scene.objects.len()
            })
        });
    }
    group.finish();
}

/// The scene language's number reader against the standard library's, on the words of the generated
/// NFF scene (the SPD programs' `%g`-style literals), on 17-digit coordinates of a scene's range (the
/// 128-bit path) and on 17- and 41-digit literals of any scale (mostly the slow path):
/// `cargo bench -p snell-dsl --bench parse -- numbers`.
fn numbers(c: &mut Criterion) {
    let src = nff(100_000);
    let typical: Vec<&str> = src
        .split_ascii_whitespace()
        .filter(|w| snell_dsl::parse_decimal(w).is_some())
        .collect();
    let mut state = 0x9E37_79B9_7F4A_7C15u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    let long: Vec<String> = (0..typical.len())
        .map(|k| {
            let x = f64::from_bits(next() % 0x7FEF_FFFF_FFFF_FFFF);
            if k % 2 == 0 {
                format!("{x:.16e}")
            } else {
                format!("{x:.40e}")
            }
        })
        .collect();
    let long: Vec<&str> = long.iter().map(String::as_str).collect();
    // Coordinates as a program prints doubles: 17 significant digits, 10^-3 to 10^4.
    let printed: Vec<String> = (0..typical.len())
        .map(|_| {
            let unit = (next() >> 11) as f64 / (1u64 << 53) as f64;
            format!("{:.16e}", 10f64.powf(7.0 * unit - 3.0))
        })
        .collect();
    let printed: Vec<&str> = printed.iter().map(String::as_str).collect();
    let mut group = c.benchmark_group("numbers");
    for (name, words) in [
        ("nff-words", &typical),
        ("17-digits-1e-3-to-1e4", &printed),
        ("17-and-41-digits-any-scale", &long),
    ] {
        group.throughput(Throughput::Elements(words.len() as u64));
        group.bench_function(BenchmarkId::new("parse_decimal", name), |b| {
            b.iter(|| {
                words
                    .iter()
                    .map(|w| snell_dsl::parse_decimal(w).unwrap())
                    .sum::<f64>()
            })
        });
        group.bench_function(BenchmarkId::new("std", name), |b| {
            b.iter(|| words.iter().map(|w| w.parse::<f64>().unwrap()).sum::<f64>())
        });
    }
    group.finish();
}

criterion_group!(benches, bench, numbers);
criterion_main!(benches);
