//! Rays aimed at the shared edges of a fine triangle mesh far from their origin always hit it, through the
//! BVH as through a flat list: a seeded stress suite (each failure prints its seed and ray).
//!
//! The mesh is a gently curved height field of 0.03-unit cells seen from about 15 units away, the
//! geometry of SPD sombrero at size 4, where rays passed between two triangles: the edge test, then
//! evaluated as `((a - o) x (b - o)) . d`, cancelled so badly that it put a ray on the side of the
//! triangle whose bounding box the ray misses, and the BVH culled that box.

use snell_core::bvh::storage_for;
use snell_core::{Bvh, BvhNode, Object, Ray, Shape, Vec3};
use snell_tests::SplitMix64;

/// Cells per side.
const N: usize = 64;
/// Cell size.
const CELL: f64 = 0.03137;

/// The height field's vertex `(i, j)`, in `f64` (rounded once to `f32` for the mesh).
fn vertex(i: usize, j: usize) -> [f64; 3] {
    let (x, z) = (2.0 + i as f64 * CELL, 2.0 + j as f64 * CELL);
    [x, -3.0 + 0.01 * (3.0 * x).sin() * (2.0 * z).cos(), z]
}

fn v32(p: [f64; 3]) -> Vec3<f32> {
    Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32)
}

#[test]
fn rays_through_shared_edges_of_a_distant_fine_mesh_always_hit() {
    let mut objects = Vec::new();
    for i in 0..N {
        for j in 0..N {
            let [a, b, c, d] = [
                vertex(i, j),
                vertex(i + 1, j),
                vertex(i + 1, j + 1),
                vertex(i, j + 1),
            ]
            .map(v32);
            for (p, q, r) in [(a, b, c), (a, c, d)] {
                objects.push(Object {
                    shape: Shape::triangle(p, q, r).unwrap(),
                    material: 0,
                });
            }
        }
    }
    let (nn, ni) = storage_for(objects.len());
    let mut nodes = vec![BvhNode::default(); nn];
    let mut indices = vec![0u32; ni];
    let bvh = Bvh::build(&objects, &mut nodes, &mut indices).unwrap();
    let flat = |ray: &Ray<f32>| {
        let mut best = None;
        let mut t_max = f32::INFINITY;
        for (k, o) in objects.iter().enumerate() {
            if let Some(h) = o.shape.intersect(ray, t_max) {
                t_max = h.t;
                best = Some((h.t, k));
            }
        }
        best
    };
    // The ray from `o` towards `target`, and what the BVH finds along it.
    let aim = |o: [f64; 3], target: [f64; 3]| {
        let d = v32([target[0] - o[0], target[1] - o[1], target[2] - o[2]])
            .try_normalize()
            .unwrap();
        let ray = Ray::new(v32(o), d);
        let found = bvh
            .intersect(&objects, &ray, f32::INFINITY)
            .map(|(h, k)| (h.t, k));
        (ray, found)
    };
    for seed in 0..4u64 {
        let mut rng = SplitMix64::new(seed);
        let mut misses = Vec::new();
        for ray_index in 0..4000 {
            // A point on an interior edge of the mesh (along x, along z or the cell's diagonal), moved off
            // it by a few parts in a million of a cell, seen from a random origin about 15 units away.
            let (i, j) = (
                1 + (rng.uniform() * (N - 2) as f64) as usize,
                1 + (rng.uniform() * (N - 2) as f64) as usize,
            );
            let s = rng.uniform();
            let (p, q) = match (rng.uniform() * 3.0) as usize {
                0 => (vertex(i, j), vertex(i + 1, j)),
                1 => (vertex(i, j), vertex(i, j + 1)),
                _ => (vertex(i, j), vertex(i + 1, j + 1)),
            };
            let off = rng.range(-2e-5, 2e-5);
            let target = [
                p[0] + s * (q[0] - p[0]) + off,
                p[1] + s * (q[1] - p[1]),
                p[2] + s * (q[2] - p[2]) - off,
            ];
            let o = [
                rng.range(-3.0, 3.0),
                rng.range(4.0, 6.0),
                rng.range(-9.0, -7.0),
            ];
            let (ray, found) = aim(o, target);
            if found.is_none() {
                misses.push(format!(
                    "seed {seed}, ray {ray_index}: {ray:?} (flat list: {:?})",
                    flat(&ray)
                ));
            }
            // Through a cell's interior (away from its edges, where two triangles may both claim a ray and
            // their distances differ by rounding) the BVH finds what the flat list finds, bit for bit.
            if ray_index % 8 == 0 {
                let (u, w) = (rng.range(0.1, 0.45), rng.range(0.55, 0.9));
                let inner = [
                    vertex(i, j)[0] + w * CELL,
                    vertex(i, j)[1],
                    vertex(i, j)[2] + u * CELL,
                ];
                let (ray, found) = aim(o, inner);
                assert!(
                    found.is_some(),
                    "seed {seed}, ray {ray_index}: {ray:?} missed a cell's interior"
                );
                assert_eq!(found, flat(&ray), "seed {seed}, ray {ray_index}: {ray:?}");
            }
        }
        assert!(
            misses.is_empty(),
            "{} of 4000 rays passed through the mesh:\n{}",
            misses.len(),
            misses.join("\n")
        );
    }
}

/// Distance from `p` to the box `[lo, hi]`, in `f64`.
fn box_distance(p: [f64; 3], lo: [f64; 3], hi: [f64; 3]) -> f64 {
    let mut s = 0.0;
    for k in 0..3 {
        let d = (lo[k] - p[k]).max(p[k] - hi[k]).max(0.0);
        s += d * d;
    }
    s.sqrt()
}

/// A triangle hit lies on the triangle, to within the rounding of a hit at that distance, even where the
/// watertight edge test cannot tell: slivers (down to 10^-17 of their length wide) seen nearly edge-on
/// from up to 10^18 lengths away, rays aimed along the long edges' line, past their ends and beside
/// them. In `f32` a sliver 2 wide and 10^17 long seen from 4 10^18 away was hit at 14 times its length
/// (the edge signs were noise; `Spanned::within_bounds` now checks the hit point against the triangle's
/// box grown by the plane hit's rounding). The slack allowed here, `2^-10 (t + |o - a| + L)`, is an
/// independent bound: about 70 times that rounding (`gamma(8) 30 (|s| + t)`, 1.4e-5 (|s| + t) in `f32`)
/// at an incidence of at least 0.1, which the test keeps to, and far below the misses it catches (the
/// hit 14 lengths off). Seeded; a failure prints its seed.
#[test]
fn triangle_hits_lie_on_the_triangle_even_for_distant_slivers() {
    let (mut hits, mut rays) = (0u64, 0u64);
    for seed in 0..3000u64 {
        let mut rng = SplitMix64::new(0x511e_0000 + seed);
        let len = rng.log_uniform(1e-2, 1e17);
        let width = len * rng.log_uniform(1e-17, 1.0);
        let along = rng.unit_vector();
        let side = {
            let r = rng.unit_vector();
            let s = r - along * r.dot(along);
            s * (1.0 / s.length())
        };
        let a = rng.in_unit_ball() * len;
        let b = a + along * len;
        let c = a + along * (len * rng.uniform()) + side * width;
        let Ok(shape) = Shape::triangle(v32(a.to_f64()), v32(b.to_f64()), v32(c.to_f64())) else {
            continue;
        };
        let Some((lo, hi)) = shape.bounds() else {
            continue;
        };
        let (lo, hi) = (lo.to_f64(), hi.to_f64());
        // The incidence is the stored triangle's: rounded to f32, a sliver's normal can be far from the
        // intended one.
        let Shape::Triangle(spanned) = shape else {
            unreachable!("Shape::triangle makes a triangle")
        };
        let normal = Vec3::from_f64(spanned.normal.to_f64());
        let dist = len * rng.log_uniform(1e-1, 1e18);
        let eye = a + along * (len * 0.5) + rng.unit_vector() * dist;
        for _ in 0..32 {
            // A point on the long edges' line (past either end too), beside it by up to twice the width.
            let target =
                a + along * (len * rng.range(-3.0, 4.0)) + side * (width * rng.range(-2.0, 2.0));
            let Some(d) = v32((target - eye).to_f64()).try_normalize() else {
                continue;
            };
            let dd: Vec3<f64> = Vec3::from_f64(d.to_f64());
            if dd.dot(normal).abs() < 0.1 {
                continue;
            }
            rays += 1;
            let ray = Ray::new(v32(eye.to_f64()), d);
            let Some(h) = shape.intersect(&ray, f32::INFINITY) else {
                continue;
            };
            hits += 1;
            let p = h.p.to_f64();
            let off = box_distance(p, lo, hi);
            let o = ray.o.to_f64();
            let reach = (0..3)
                .map(|k| (o[k] - a.to_f64()[k]).abs())
                .fold(0.0, f64::max);
            let slack = (h.t as f64 + reach + len) / 1024.0;
            assert!(
                off <= slack,
                "seed {seed}: a triangle {len:e} long and {width:e} wide, seen from {dist:e} away, \
                 hit {off:e} from its bounds (at most {slack:e}): {ray:?} -> {h:?}"
            );
        }
    }
    assert!(
        hits > 1000 && rays > 10 * hits / 9,
        "{hits} hits of {rays} rays"
    );
}
