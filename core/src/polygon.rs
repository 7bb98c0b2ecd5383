//! Triangulation of planar polygons, convex or concave, by ear clipping, in caller-lent scratch space.

use crate::real::Real;
use crate::vec3::Vec3;

/// Why a polygon could not be triangulated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PolygonError {
    /// Fewer than three vertices.
    TooFewVertices,
    /// The scratch slice is shorter than the vertex count.
    ScratchTooSmall,
    /// All vertices are collinear or coincide: no area.
    NoArea,
}

impl core::fmt::Display for PolygonError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            PolygonError::TooFewVertices => "a polygon needs at least three vertices",
            PolygonError::ScratchTooSmall => "polygon has more vertices than the scratch space",
            PolygonError::NoArea => "polygon has no area (collinear or coincident vertices)",
        })
    }
}

impl core::error::Error for PolygonError {}

/// The polygon's normal by Newell's method (robust for concave and slightly non-planar polygons), not
/// normalised; its direction follows the counter-clockwise winding.
pub fn newell_normal<R: Real>(v: &[Vec3<R>]) -> Vec3<R> {
    let mut n = Vec3::ZERO;
    // Relative to the first vertex, to keep the products small.
    let o = match v.first() {
        Some(o) => *o,
        None => return n,
    };
    for i in 0..v.len() {
        let a = v[i] - o;
        let b = v[(i + 1) % v.len()] - o;
        n.x += (a.y - b.y) * (a.z + b.z);
        n.y += (a.z - b.z) * (a.x + b.x);
        n.z += (a.x - b.x) * (a.y + b.y);
    }
    n
}

/// Splits the polygon `v` (vertices in order, planar) into `v.len() - 2` triangles or fewer (triangles of
/// zero area are left out), calling `emit([a, b, c])` with vertex indices in the polygon's winding.
/// `scratch` needs `v.len()` entries. Ear clipping in the plane of the dominant normal axis: O(n^2) for
/// typical polygons, O(n^3) at worst.
///
/// # Errors
/// [`PolygonError`] for fewer than three vertices, too little scratch or a polygon without area.
pub fn triangulate<R: Real>(
    v: &[Vec3<R>],
    scratch: &mut [u32],
    mut emit: impl FnMut([usize; 3]),
) -> Result<(), PolygonError> {
    let n = v.len();
    if n < 3 {
        return Err(PolygonError::TooFewVertices);
    }
    if scratch.len() < n {
        return Err(PolygonError::ScratchTooSmall);
    }
    let normal = newell_normal(v);
    let axis = normal.max_axis();
    if normal[axis] == R::ZERO || !normal[axis].is_finite() {
        return Err(PolygonError::NoArea);
    }
    // Project onto the two other axes, ordered so that the polygon winds counter-clockwise.
    let (ax, ay) = match axis {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    let flip = normal[axis] < R::ZERO;
    let p2 = |i: u32| -> (R, R) {
        let p = v[i as usize] - v[0];
        if flip {
            (p[ay], p[ax])
        } else {
            (p[ax], p[ay])
        }
    };
    let cross =
        |a: (R, R), b: (R, R), c: (R, R)| (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
    let ring = &mut scratch[..n];
    for (i, r) in ring.iter_mut().enumerate() {
        *r = i as u32;
    }
    let mut len = n;
    let mut i = 0usize;
    let mut since_clip = 0usize;
    let mut emitted_area = false;
    while len > 3 {
        let (ia, ib, ic) = (
            ring[(i + len - 1) % len],
            ring[i % len],
            ring[(i + 1) % len],
        );
        let (a, b, c) = (p2(ia), p2(ib), p2(ic));
        let turn = cross(a, b, c);
        let mut ear = turn > R::ZERO;
        if ear {
            // No other remaining vertex inside (or on the boundary of) the candidate ear.
            for &j in ring[..len].iter() {
                if j == ia || j == ib || j == ic {
                    continue;
                }
                let p = p2(j);
                if cross(a, b, p) >= R::ZERO
                    && cross(b, c, p) >= R::ZERO
                    && cross(c, a, p) >= R::ZERO
                {
                    ear = false;
                    break;
                }
            }
        }
        // A vertex on a straight line (turn 0) is removed without a triangle; after a full round without
        // an ear (self-intersecting or numerically degenerate input) the current vertex is clipped anyway,
        // as a triangle if it is convex, so the loop always ends.
        let degenerate = turn == R::ZERO;
        if ear || degenerate || since_clip > len {
            if ear || (!degenerate && turn > R::ZERO) {
                emit([ia as usize, ib as usize, ic as usize]);
                emitted_area = true;
            }
            let at = i % len;
            ring.copy_within(at + 1..len, at);
            len -= 1;
            since_clip = 0;
            if i >= len {
                i = 0;
            }
        } else {
            i = (i + 1) % len;
            since_clip += 1;
        }
    }
    let (a, b, c) = (p2(ring[0]), p2(ring[1]), p2(ring[2]));
    if cross(a, b, c) > R::ZERO {
        emit([ring[0] as usize, ring[1] as usize, ring[2] as usize]);
        emitted_area = true;
    }
    if emitted_area {
        Ok(())
    } else {
        Err(PolygonError::NoArea)
    }
}

// Written in `f64` and fixed point beside `f32`: left out of builds without either.
#[cfg(all(test, feature = "f64", feature = "fixed"))]
mod tests {
    use super::*;

    fn area2(v: &[Vec3<f64>], t: [usize; 3]) -> f64 {
        (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).z
    }

    #[test]
    fn square_and_concave_shapes_keep_area_and_winding() {
        // An L shape (concave), counter-clockwise in the xy plane: area 3.
        let l = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(2.0, 1.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(1.0, 2.0, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
        ];
        let mut scratch = [0u32; 6];
        let mut total = 0.0;
        let mut count = 0;
        triangulate(&l, &mut scratch, |t| {
            let a = area2(&l, t);
            assert!(a > 0.0, "triangle {t:?} is clockwise");
            total += a / 2.0;
            count += 1;
        })
        .unwrap();
        assert_eq!(count, 4);
        assert!((total - 3.0).abs() < 1e-12);
    }

    #[test]
    fn star_with_many_vertices() {
        // A 144-vertex star (concave like the SPD gears): triangle areas add up to the polygon's area.
        let n = 144;
        let mut v = [Vec3::<f64>::ZERO; 144];
        for (i, p) in v.iter_mut().enumerate() {
            let a = i as f64 / n as f64 * core::f64::consts::TAU;
            let r = if i % 2 == 0 { 1.0 } else { 0.6 };
            *p = Vec3::new(r * libm::cos(a), r * libm::sin(a), 3.0);
        }
        let shoelace: f64 = (0..n)
            .map(|i| {
                let (a, b) = (v[i], v[(i + 1) % n]);
                a.x * b.y - a.y * b.x
            })
            .sum::<f64>()
            / 2.0;
        let mut scratch = [0u32; 144];
        let mut total = 0.0;
        let mut count = 0;
        triangulate(&v, &mut scratch, |t| {
            total += area2(&v, t) / 2.0;
            count += 1;
        })
        .unwrap();
        assert_eq!(count, n - 2);
        assert!((total - shoelace).abs() < 1e-9, "{total} vs {shoelace}");
    }

    #[test]
    fn degenerate_inputs() {
        let mut s = [0u32; 4];
        let line = [
            Vec3::new(0.0f32, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
        ];
        assert_eq!(
            triangulate(&line, &mut s, |_| {}),
            Err(PolygonError::NoArea)
        );
        assert_eq!(
            triangulate(&line[..2], &mut s, |_| {}),
            Err(PolygonError::TooFewVertices)
        );
        assert_eq!(
            triangulate(&line, &mut s[..2], |_| {}),
            Err(PolygonError::ScratchTooSmall)
        );
        // A collinear vertex on an edge: the triangles still cover the area exactly, none is degenerate.
        let tri = [
            Vec3::new(0.0f64, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        let mut total = 0.0;
        triangulate(&tri, &mut s, |t| {
            let a = area2(&tri, t) / 2.0;
            assert!(a > 0.0);
            total += a;
        })
        .unwrap();
        assert!((total - 1.0).abs() < 1e-12);
    }
}
