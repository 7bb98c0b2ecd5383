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
