//! A bounding volume hierarchy built into storage the caller lends.
//!
//! Binned surface-area-heuristic build (pbrt-v4 `BVHAggregate`, 12 bins on each axis), iterative with a
//! fixed work stack, into a node slice of `2n - 1` entries and an index slice of `n` entries. Unbounded
//! shapes (planes) are kept after the bounded ones and tested by every query. Traversal is iterative with
//! a fixed stack, nearest-hit for camera and secondary rays, any-hit with early exit for shadow rays.

use crate::ray::Ray;
use crate::real::Real;
use crate::scene::Object;
use crate::shape::{Candidate, Hit};
use crate::vec3::Vec3;
use heapless::Vec as HVec;

/// Deepest tree the build makes; deeper ranges become (large) leaves. Bounds the traversal stack.
pub const MAX_DEPTH: usize = 48;
/// A node with this many primitives or fewer is always a leaf.
const LEAF_SIZE: usize = 2;
/// A leaf never holds more than this many primitives unless the depth limit forces it.
const MAX_LEAF_SIZE: usize = 8;
const BINS: usize = 12;

/// One node: bounds, and either two children (`count == 0`, children at `start` and `start + 1`) or
/// `count` primitives at `indices[start..start + count]`. 32 bytes in `f32` and fixed point.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BvhNode<R> {
    /// Minimum corner of the bounds, then the maximum corner (an array, so that a box test picks the
    /// near corner of each axis by the ray's direction, not by comparing).
    pub bounds: [Vec3<R>; 2],
    /// First child, or first primitive index.
    pub start: u32,
    /// Number of primitives; 0 for an interior node.
    pub count: u32,
}

/// Why a BVH could not be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BvhError {
    /// The node slice is shorter than `2n - 1` for `n` bounded objects.
    NodesFull {
        /// Nodes needed.
        needed: usize,
    },
    /// The index slice is shorter than the number of objects.
    IndicesFull {
        /// Indices needed.
        needed: usize,
    },
    /// More objects than a `u32` index can name.
    TooManyObjects,
}

impl core::fmt::Display for BvhError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            BvhError::NodesFull { needed } => write!(f, "BVH needs {needed} nodes of storage"),
            BvhError::IndicesFull { needed } => write!(f, "BVH needs {needed} indices of storage"),
            BvhError::TooManyObjects => f.write_str("too many objects for a BVH"),
        }
    }
}

impl core::error::Error for BvhError {}

/// A built hierarchy over a scene's objects, borrowing the storage it was built in.
#[derive(Clone, Copy, Debug)]
pub struct Bvh<'a, R> {
    nodes: &'a [BvhNode<R>],
    indices: &'a [u32],
    bounded: usize,
}

/// Storage a BVH over `objects` objects needs: `(nodes, indices)`.
pub const fn storage_for(objects: usize) -> (usize, usize) {
    let nodes = if objects == 0 { 1 } else { 2 * objects - 1 };
    (nodes, objects)
}

#[derive(Clone, Copy)]
struct Aabb<R> {
    min: Vec3<R>,
    max: Vec3<R>,
}

impl<R: Real> Aabb<R> {
    fn empty() -> Self {
        Self {
            min: Vec3::splat(R::INFINITY),
            max: Vec3::splat(-R::INFINITY),
        }
    }
    fn grow(&mut self, o: &Aabb<R>) {
        self.min = self.min.min(o.min);
        self.max = self.max.max(o.max);
    }
    fn grow_point(&mut self, p: Vec3<R>) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }
    fn half_area(&self) -> R {
        let d = self.max - self.min;
        if d.x < R::ZERO {
            return R::ZERO;
        }
        d.x * d.y + d.y * d.z + d.z * d.x
    }
}

fn object_bounds<R: Real>(o: &Object<R>) -> Aabb<R> {
    match o.shape.bounds() {
        Some((min, max)) => Aabb { min, max },
        None => Aabb::empty(),
    }
}

fn centroid<R: Real>(b: &Aabb<R>) -> Vec3<R> {
    (b.min + b.max) * R::HALF
}

impl<'a, R: Real> Bvh<'a, R> {
    /// Builds a hierarchy over `objects` into the lent `nodes` (at least `2n - 1`) and `indices` (at least
    /// `n`); see [`storage_for`].
    ///
    /// # Errors
    /// [`BvhError`] when the storage is too small.
    pub fn build(
        objects: &[Object<R>],
        nodes: &'a mut [BvhNode<R>],
        indices: &'a mut [u32],
    ) -> Result<Self, BvhError> {
        let n = objects.len();
        if n > u32::MAX as usize / 2 {
            return Err(BvhError::TooManyObjects);
        }
        if indices.len() < n {
            return Err(BvhError::IndicesFull { needed: n });
        }
        let indices = &mut indices[..n];
        // Bounded objects first, unbounded (planes) after.
        let mut front = 0usize;
        let mut back = n;
        for (i, o) in objects.iter().enumerate() {
            if o.shape.bounds().is_some() {
                indices[front] = i as u32;
                front += 1;
            } else {
                back -= 1;
                indices[back] = i as u32;
            }
        }
        let bounded = front;
        let needed = storage_for(bounded).0;
        if nodes.len() < needed {
            return Err(BvhError::NodesFull { needed });
        }
        let nodes = &mut nodes[..needed];
        let mut used = 1usize;
        // Work stack: (node, start, end, depth). Each step pops one range and pushes at most two, and a
        // range deeper than MAX_DEPTH is a leaf, so MAX_DEPTH + 2 entries suffice.
        let mut work = [(0u32, 0u32, 0u32, 0u8); MAX_DEPTH + 2];
        let mut top = 0usize;
        if bounded > 0 {
            work[0] = (0, 0, bounded as u32, 0);
            top = 1;
        } else {
            nodes[0] = BvhNode {
                bounds: [Vec3::ZERO; 2],
                start: 0,
                count: 0,
            };
        }
        while top > 0 {
            top -= 1;
            let (node, start, end, depth) = work[top];
            let (s, e) = (start as usize, end as usize);
            let range = &mut indices[s..e];
            let mut bounds = Aabb::empty();
            let mut cbounds = Aabb::empty();
            for &i in range.iter() {
                let b = object_bounds(&objects[i as usize]);
                bounds.grow(&b);
                cbounds.grow_point(centroid(&b));
            }
            let count = e - s;
            let make_leaf = |nodes: &mut [BvhNode<R>]| {
                nodes[node as usize] = BvhNode {
                    bounds: [bounds.min, bounds.max],
                    start,
                    count: count as u32,
                };
            };
            let spread = cbounds.max - cbounds.min;
            if count <= LEAF_SIZE || depth as usize >= MAX_DEPTH || !(spread.max_elem() > R::ZERO) {
                make_leaf(nodes);
                continue;
            }
            // Binned SAH along each axis the centroids spread over; the cheapest split wins (the first
            // axis on a tie).
            let bin_of = |c: R, axis: usize| -> usize {
                let f = (c - cbounds.min[axis]) / spread[axis] * R::from_u32(BINS as u32);
                // `as` saturates and maps NaN to 0.
                (f.to_f64() as usize).min(BINS - 1)
            };
            // One pass over the range bins every axis.
            let mut bin_count = [[0usize; BINS]; 3];
            let mut bin_bounds = [[Aabb::empty(); BINS]; 3];
            for &i in range.iter() {
                let b = object_bounds(&objects[i as usize]);
                let c = centroid(&b);
                for axis in 0..3 {
                    if spread[axis] > R::ZERO {
                        let k = bin_of(c[axis], axis);
                        bin_count[axis][k] += 1;
                        bin_bounds[axis][k].grow(&b);
                    }
                }
            }
            let mut best = (R::INFINITY, 0usize, 0usize);
            for axis in 0..3 {
                if !(spread[axis] > R::ZERO) {
                    continue;
                }
                let (bin_count, bin_bounds) = (&bin_count[axis], &bin_bounds[axis]);
                // Sweep: cost of splitting after bin k.
                let mut left_area = [R::ZERO; BINS - 1];
                let mut left_count = [0usize; BINS - 1];
                let mut acc = Aabb::empty();
                let mut cnt = 0usize;
                for k in 0..BINS - 1 {
                    acc.grow(&bin_bounds[k]);
                    cnt += bin_count[k];
                    left_area[k] = acc.half_area();
                    left_count[k] = cnt;
                }
                let mut acc = Aabb::empty();
                let mut cnt = 0usize;
                for k in (0..BINS - 1).rev() {
                    acc.grow(&bin_bounds[k + 1]);
                    cnt += bin_count[k + 1];
                    if left_count[k] == 0 || cnt == 0 {
                        continue;
                    }
                    let cost = R::from_u32(left_count[k] as u32) * left_area[k]
                        + R::from_u32(cnt as u32) * acc.half_area();
                    if cost < best.0 {
                        best = (cost, axis, k);
                    }
                }
            }
            // Leaf if splitting does not pay (traversal cost 1 against intersection cost 1 per primitive).
            let parent_area = bounds.half_area();
            let split_cost = R::ONE + best.0 / parent_area.max(R::from_f64(f64::MIN_POSITIVE));
            if count <= MAX_LEAF_SIZE && !(split_cost < R::from_u32(count as u32)) {
                make_leaf(nodes);
                continue;
            }
            // Partition the range: bins <= k of the best axis to the left.
            let mut mid = 0usize;
            if best.0 < R::INFINITY {
                let (_, axis, k) = best;
                for j in 0..count {
                    let b = object_bounds(&objects[range[j] as usize]);
                    if bin_of(centroid(&b)[axis], axis) <= k {
                        range.swap(j, mid);
                        mid += 1;
                    }
                }
            }
            if mid == 0 || mid == count {
                mid = count / 2; // all centroids in one bin: split in the middle
            }
            let left = used as u32;
            used += 2;
            nodes[node as usize] = BvhNode {
                bounds: [bounds.min, bounds.max],
                start: left,
                count: 0,
            };
            work[top] = (left, start, start + mid as u32, depth + 1);
            work[top + 1] = (left + 1, start + mid as u32, end, depth + 1);
            top += 2;
        }
        Ok(Self {
            nodes: &nodes[..used.max(1)],
            indices,
            bounded,
        })
    }

    /// The nodes (root first).
    pub fn nodes(&self) -> &'a [BvhNode<R>] {
        self.nodes
    }

    /// The nearest hit with `t < t_max` among `objects` (the same slice the hierarchy was built over).
    ///
    /// Front to back: at an interior node both children's boxes are tested, the nearer one is visited
    /// next and the farther one is stacked with its entry distance, and a stacked node that starts beyond
    /// the nearest hit found since is skipped.
    #[inline]
    pub fn intersect(
        &self,
        objects: &[Object<R>],
        ray: &Ray<R>,
        t_max: R,
    ) -> Option<(Hit<R>, usize)> {
        self.intersect_until(objects, ray, t_max, &|_| false)
    }

    /// [`Bvh::intersect`] that stops at the first hit on an object for which `stop(index)` is true and
    /// returns that hit (which need not be the nearest): a shadow ray stops at the first opaque
    /// occluder it meets and looks for the nearest hit only among transparent ones.
    #[inline]
    pub fn intersect_until(
        &self,
        objects: &[Object<R>],
        ray: &Ray<R>,
        mut t_max: R,
        stop: &dyn Fn(usize) -> bool,
    ) -> Option<(Hit<R>, usize)> {
        let mut best: Option<(Candidate<R>, usize)> = None;
        let done = |best: Option<(Candidate<R>, usize)>| {
            best.and_then(|(c, i)| Some((objects[i].shape.complete(ray, c)?, i)))
        };
        for &i in &self.indices[self.bounded..] {
            if let Some(c) = objects[i as usize].shape.candidate(ray, t_max) {
                if stop(i as usize) {
                    return done(Some((c, i as usize)));
                }
                t_max = c.t();
                best = Some((c, i as usize));
            }
        }
        if self.bounded == 0 {
            return done(best);
        }
        let slab_ray = SlabRay::new(ray);
        if slab_entry(&self.nodes[0], &slab_ray, t_max).is_none() {
            return done(best);
        }
        // A traversal stack that is not filled in advance: zeroing an array of `MAX_DEPTH + 2` entries
        // on every query was a `memset` of 400 bytes (about 70 instructions a query on the Cortex-M4F).
        // It never overflows: each entry is a level of the tree, which is at most `MAX_DEPTH` deep.
        let mut stack: HVec<(u32, R), { MAX_DEPTH + 2 }> = HVec::new();
        let mut node = 0usize;
        loop {
            let n = &self.nodes[node];
            if n.count > 0 {
                let (s, c) = (n.start as usize, n.count as usize);
                for &i in &self.indices[s..s + c] {
                    if let Some(c) = objects[i as usize].shape.candidate(ray, t_max) {
                        if stop(i as usize) {
                            return done(Some((c, i as usize)));
                        }
                        t_max = c.t();
                        best = Some((c, i as usize));
                    }
                }
            } else {
                let (a, b) = (n.start, n.start + 1);
                let ta = slab_entry(&self.nodes[a as usize], &slab_ray, t_max);
                let tb = slab_entry(&self.nodes[b as usize], &slab_ray, t_max);
                match (ta, tb) {
                    (Some(ta), Some(tb)) => {
                        let (near, far, tfar) = if tb < ta { (b, a, ta) } else { (a, b, tb) };
                        let pushed = stack.push((far, tfar));
                        debug_assert!(pushed.is_ok(), "BVH deeper than MAX_DEPTH + 2");
                        node = near as usize;
                        continue;
                    }
                    (Some(_), None) => {
                        node = a as usize;
                        continue;
                    }
                    (None, Some(_)) => {
                        node = b as usize;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Next stacked node that can still hold a nearer hit.
            loop {
                let Some((next, entry)) = stack.pop() else {
                    return done(best);
                };
                if !(entry > t_max) {
                    node = next as usize;
                    break;
                }
            }
        }
    }

    /// True if any object is hit with `t < t_max`; stops at the first one found.
    #[inline]
    pub fn any_hit(&self, objects: &[Object<R>], ray: &Ray<R>, t_max: R) -> bool {
        self.occluder(objects, ray, t_max).is_some()
    }

    /// The index of an object hit with `t < t_max`, the first one found (not necessarily the nearest).
    #[inline]
    pub fn occluder(&self, objects: &[Object<R>], ray: &Ray<R>, t_max: R) -> Option<usize> {
        for &i in &self.indices[self.bounded..] {
            if objects[i as usize].shape.candidate(ray, t_max).is_some() {
                return Some(i as usize);
            }
        }
        if self.bounded == 0 {
            return None;
        }
        let slab_ray = SlabRay::new(ray);
        // Not filled in advance, and never overflowing, as in `intersect_until`.
        let mut stack: HVec<u32, { MAX_DEPTH + 2 }> = HVec::new();
        let mut node = 0usize;
        loop {
            let n = &self.nodes[node];
            if slab_entry(n, &slab_ray, t_max).is_some() {
                if n.count > 0 {
                    let (s, c) = (n.start as usize, n.count as usize);
                    for &i in &self.indices[s..s + c] {
                        if objects[i as usize].shape.candidate(ray, t_max).is_some() {
                            return Some(i as usize);
                        }
                    }
                } else {
                    let pushed = stack.push(n.start + 1);
                    debug_assert!(pushed.is_ok(), "BVH deeper than MAX_DEPTH + 2");
                    node = n.start as usize;
                    continue;
                }
            }
            match stack.pop() {
                Some(next) => node = next as usize,
                None => return None,
            }
        }
    }
}

/// What every box test of one query shares (pbrt-v4's `invDir` and `dirIsNeg`): the origin, the
/// reciprocal direction, and for each axis which corner of a box the ray meets first.
struct SlabRay<R> {
    o: Vec3<R>,
    inv: Vec3<R>,
    /// [`Real::far_recip`] of `inv`.
    inv_far: Vec3<R>,
    /// 1 where the reciprocal direction is negative (the maximum corner is the near one), else 0.
    near: [usize; 3],
}

impl<R: Real> SlabRay<R> {
    #[inline(always)]
    fn new(ray: &Ray<R>) -> Self {
        let inv = Vec3::new(ray.d.x.recip(), ray.d.y.recip(), ray.d.z.recip());
        // A zero component of a float direction has an infinite reciprocal of its sign, so `-0.0` picks
        // the maximum corner as it would for any negative direction.
        let near = |c: R| usize::from(c < R::ZERO);
        Self {
            o: ray.o,
            near: [near(inv.x), near(inv.y), near(inv.z)],
            inv_far: Vec3::new(
                R::far_recip(inv.x),
                R::far_recip(inv.y),
                R::far_recip(inv.z),
            ),
            inv,
        }
    }
}

/// The distance at which the ray enters the node's box (0 if it starts inside), or `None` if it misses
/// the box before `t_max`. Conservative: the far distance of each axis is widened ([`Real::far_recip`],
/// [`Real::widen_far`]), so rounding can never make a ray miss a box that contains its hit. The near
/// corner comes from the direction's sign, so each axis's near distance is at most its far one (a
/// product by a reciprocal of fixed sign is monotone, saturating or not); an axis the ray is parallel to
/// gives an infinite distance of each sign, or NaN on a face, and NaN drops out of the comparisons.
#[inline(always)]
fn slab_entry<R: Real>(n: &BvhNode<R>, r: &SlabRay<R>, t_max: R) -> Option<R> {
    let mut t0 = R::ZERO;
    let mut t1 = t_max;
    for a in 0..3 {
        let near = (n.bounds[r.near[a]][a] - r.o[a]) * r.inv[a];
        let far = R::widen_far((n.bounds[1 - r.near[a]][a] - r.o[a]) * r.inv_far[a]);
        if near > t0 {
            t0 = near;
        }
        if far < t1 {
            t1 = far;
        }
        if t0 > t1 {
            return None;
        }
    }
    Some(t0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::Shape;

    use crate::test_rng::Rng;

    fn flat(objects: &[Object<f64>], ray: &Ray<f64>) -> Option<(f64, usize)> {
        let mut best = None;
        let mut t_max = f64::INFINITY;
        for (i, o) in objects.iter().enumerate() {
            if let Some(h) = o.shape.intersect(ray, t_max) {
                t_max = h.t;
                best = Some((h.t, i));
            }
        }
        best
    }

    #[test]
    fn bvh_agrees_with_flat_list() {
        for seed in 0..8u64 {
            let mut rng = Rng(seed);
            let n = 1 + (seed as usize * 37) % 300;
            let mut objects = [Object::<f64>::default(); 300];
            for o in objects.iter_mut().take(n) {
                let c = Vec3::new(
                    rng.range(-10., 10.),
                    rng.range(-10., 10.),
                    rng.range(-10., 10.),
                );
                o.shape = if rng.next() < 0.7 {
                    Shape::sphere(c, rng.range(0.05, 1.5)).unwrap()
                } else if rng.next() < 0.95 {
                    let d = Vec3::new(rng.range(-1., 1.), rng.range(-1., 1.), rng.range(-1., 1.));
                    Shape::triangle(c, c + d, c + Vec3::new(d.y, -d.z, 0.3)).unwrap()
                } else {
                    Shape::plane(c, Vec3::new(0.0, 1.0, 0.1)).unwrap()
                };
            }
            let objects = &objects[..n];
            let (nn, ni) = storage_for(n);
            let mut nodes = [BvhNode::default(); 600];
            let mut idx = [0u32; 300];
            let bvh = Bvh::build(objects, &mut nodes[..nn], &mut idx[..ni]).unwrap();
            for _ in 0..500 {
                let o = Vec3::new(
                    rng.range(-15., 15.),
                    rng.range(-15., 15.),
                    rng.range(-15., 15.),
                );
                let d = Vec3::new(rng.range(-1., 1.), rng.range(-1., 1.), rng.range(-1., 1.))
                    .try_normalize()
                    .unwrap();
                let ray = Ray::new(o, d);
                let a = bvh
                    .intersect(objects, &ray, f64::INFINITY)
                    .map(|(h, i)| (h.t, i));
                assert_eq!(a, flat(objects, &ray), "seed {seed} ray {ray:?}");
                assert_eq!(
                    bvh.any_hit(objects, &ray, f64::INFINITY),
                    a.is_some(),
                    "seed {seed}"
                );
            }
        }
    }

    /// A box the exact ray just grazes, at a corner where it leaves one axis's slab at about the
    /// distance it enters another's, is never missed: for a random ray (origin and direction in `R`), a
    /// point `t1` along it is computed in `f64` and the box's faces are rounded outwards from it, so
    /// that the exact ray leaves the slab of axis `a` no earlier than `t1` and enters that of axis `b`
    /// no later, and meets the box there. Rounding in `R` misses some of these boxes without the far
    /// distance's widening (either type's, checked by removing it). (`f64` runs the same code as `f32`,
    /// and its point would need more precision than `f64` to be exact.)
    fn grazing_boxes<R: Real>(seed: u64) {
        let mut rng = Rng(seed);
        let up = |x: f64| {
            let r = R::from_f64(x);
            if r.to_f64() < x {
                r.next_up()
            } else {
                r
            }
        };
        let down = |x: f64| {
            let r = R::from_f64(x);
            if r.to_f64() > x {
                r.next_down()
            } else {
                r
            }
        };
        for case in 0..20_000 {
            let o = Vec3::new(
                R::from_f64(rng.range(-20., 20.)),
                R::from_f64(rng.range(-20., 20.)),
                R::from_f64(rng.range(-20., 20.)),
            );
            let Some(d) = Vec3::new(rng.range(-1., 1.), rng.range(-1., 1.), rng.range(-1., 1.))
                .try_normalize()
            else {
                continue;
            };
            let d = Vec3::new(R::from_f64(d.x), R::from_f64(d.y), R::from_f64(d.z));
            let (a, b) = (
                (case % 3) as usize,
                ((case + 1 + case / 3 % 2) % 3) as usize,
            );
            if d[a].to_f64().abs() < 0.05 || d[b].to_f64().abs() < 0.05 {
                continue;
            }
            // t1 of 6 fractional bits keeps o + t1 d exact in f64 for f32 and Q16.16 inputs.
            let t1 = (rng.range(0.5, 20.) * 64.0).floor() / 64.0;
            let p = |k: usize| o[k].to_f64() + t1 * d[k].to_f64();
            let mut min = [R::ZERO; 3];
            let mut max = [R::ZERO; 3];
            for k in 0..3 {
                // Wide on every side but the two grazing faces.
                min[k] = down(p(k) - 5.0);
                max[k] = up(p(k) + 5.0);
            }
            // The ray leaves axis a's slab at its far face, no earlier than t1...
            if d[a] > R::ZERO {
                max[a] = up(p(a));
            } else {
                min[a] = down(p(a));
            }
            // ... and enters axis b's slab at its near face, no later than t1.
            if d[b] > R::ZERO {
                min[b] = down(p(b));
            } else {
                max[b] = up(p(b));
            }
            let (min, max) = (
                Vec3::new(min[0], min[1], min[2]),
                Vec3::new(max[0], max[1], max[2]),
            );
            let node = BvhNode {
                bounds: [min, max],
                start: 0,
                count: 1,
            };
            let ray = Ray::new(o, d);
            let entry = slab_entry(&node, &SlabRay::new(&ray), R::INFINITY);
            assert!(
                entry.is_some(),
                "seed {seed} case {case}: {} missed the box {min:?}..{max:?} at t = {t1}",
                R::NAME
            );
        }
    }

    #[test]
    fn grazing_boxes_are_never_missed() {
        for seed in 0..4 {
            grazing_boxes::<f32>(seed);
            grazing_boxes::<crate::Fixed>(seed);
        }
    }

    #[test]
    fn node_sizes() {
        // Bounds, first index and count: 32 bytes in f32 and fixed point (36 with the split axis the
        // node used to carry, which no traversal read), 56 in f64.
        assert_eq!(core::mem::size_of::<BvhNode<f32>>(), 32);
        assert_eq!(core::mem::size_of::<BvhNode<crate::Fixed>>(), 32);
        assert_eq!(core::mem::size_of::<BvhNode<f64>>(), 56);
    }

    #[test]
    fn storage_errors() {
        let objects = [Object::<f32>::default(); 4];
        let mut nodes = [BvhNode::default(); 3];
        let mut idx = [0u32; 4];
        assert_eq!(
            Bvh::build(&objects, &mut nodes, &mut idx).err(),
            Some(BvhError::NodesFull { needed: 7 })
        );
        let mut nodes = [BvhNode::default(); 7];
        let mut idx = [0u32; 3];
        assert_eq!(
            Bvh::build(&objects, &mut nodes, &mut idx).err(),
            Some(BvhError::IndicesFull { needed: 4 })
        );
    }
}
