//! Primary-ray culling for scenes small enough to be searched as a flat list: once per image, each
//! bounded object's bounding sphere is projected onto the image, and the window of grid positions whose
//! primary ray can meet it is kept (an integer rectangle, inclusive). A primary ray is then tested only
//! against the objects whose window holds its position, and against the objects that have no window
//! (unbounded planes, objects around or behind the eye). The nearest hit is the same as without culling:
//! an object left out cannot be met by the ray, so each pixel comes out the same, bit for bit.
//!
//! Why the windows are safe. For an orthonormal camera frame, a direction `(x, y, z)` in camera
//! coordinates goes through image coordinates `u = x / (z sx)`, `v = y / (z sy)`; over a sphere of centre
//! `(cx, cy, cz)` and radius `r` in front of the eye (`cz > r`), `x / z` ranges between the slopes of the
//! two planes through the camera's vertical axis tangent to the sphere, `(cx cz -+ r s) / (cz^2 - r^2)`
//! with `s = sqrt(cx^2 + cz^2 - r^2)`, and likewise `y / z`. The rays the renderer traces differ from
//! these exact ones by rounding: of the camera frame stored in `R`, of the direction formed and normalised
//! in `R`, and of the intersection test itself, which may report a hit for a ray that misses by its own
//! rounding. Each is a few units of `R`'s round-off ([`Real::ROUND_OFF`]) relative to the magnitudes
//! involved. The sphere is therefore grown by 256 times that round-off, as an angle over the distance to
//! the eye and as a position over the coordinates, a factor of about fifty over the sum of those
//! bounds; and the window is grown by one grid position on each side for the conversion to integers.
//! One rounding is not relative to the magnitudes: stored in `R`, the camera's axes are no longer
//! exactly perpendicular, and with a narrow view (short `right` and `up` vectors) the tilt can exceed
//! the whole view. The windows are therefore taken in an orthonormal frame made of the stored axes, and
//! the traced directions' skew from that frame's ideal ones, measured, is added to the angle.
//! Whatever cannot be bounded this way (a non-finite value, a window beyond `u32`) is tested always.

use crate::real::Real;
use crate::scene::{CameraRays, Object};
use crate::setup::{self, F64x3};
use crate::shape::Shape;
use crate::trace::FLAT_LIST_MAX;

/// The objects a primary ray is tested against, one bit per object index (scenes of at most
/// [`FLAT_LIST_MAX`] objects, which is at most 32).
pub(crate) type ObjectMask = u32;

/// Every object: what secondary rays, shadow rays and unculled primary rays are tested against.
pub(crate) const ALL_OBJECTS: ObjectMask = u32::MAX;

const _: () = assert!(FLAT_LIST_MAX <= 32, "object masks have 32 bits");

/// Grown by this many times the round-off of `R` (see the module's documentation).
const SAFETY: f64 = 256.0;

/// The window of grid positions, inclusive, where the primary ray may meet one object.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
struct Window {
    object: u8,
    x0: u32,
    x1: u32,
    y0: u32,
    y1: u32,
}

/// Which objects each primary ray of an image can meet: made by
/// [`Renderer::camera_rays`](crate::Renderer::camera_rays) and carried in [`CameraRays`], for the objects
/// it was made for (any other object list gets no culling).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PrimaryCull {
    /// Address and length of the object list the windows are for; `None`: no culling.
    objects: Option<(usize, usize)>,
    /// Objects tested by every primary ray.
    always: ObjectMask,
    windows: [Window; FLAT_LIST_MAX],
    count: u8,
}

/// The windows of one grid row ([`PrimaryCull::row`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct RowCull {
    always: ObjectMask,
    /// Object bit and inclusive column range of each window that covers the row.
    active: [(ObjectMask, u32, u32); FLAT_LIST_MAX],
    count: u8,
    /// Windowed objects in all (for the count of tests saved).
    windowed: u8,
}

impl PrimaryCull {
    /// No culling: every primary ray is tested against every object.
    pub const NONE: Self = Self {
        objects: None,
        always: ALL_OBJECTS,
        windows: [Window {
            object: 0,
            x0: 0,
            x1: 0,
            y0: 0,
            y1: 0,
        }; FLAT_LIST_MAX],
        count: 0,
    };

    /// The windows of `objects` (at most [`FLAT_LIST_MAX`]; more get [`PrimaryCull::NONE`]) for the
    /// primary rays of `rays`.
    pub(crate) fn new<R: Real>(rays: &CameraRays<R>, objects: &[Object<R>]) -> Self {
        if objects.len() > FLAT_LIST_MAX {
            return Self::NONE;
        }
        // The numeric type matters only here: the rest is `f64` code shared by every type (on a
        // Cortex-M0 with two types, one copy of it in flash).
        let mut spheres = [None; FLAT_LIST_MAX];
        for (s, o) in spheres.iter_mut().zip(objects) {
            *s = bounding_sphere(o);
        }
        let round = R::ROUND_OFF;
        Self::from_spheres(
            rays.frame(),
            (round.relative, round.absolute),
            &spheres[..objects.len()],
            (objects.as_ptr() as usize, objects.len()),
        )
    }

    /// The windows of the bounding `spheres` (`None`: unbounded) of the objects at `key`, for the
    /// camera `frame` ([`CameraRays::frame`]) of a type with round-off `(relative, absolute)`.
    #[inline(never)]
    fn from_spheres(
        frame: CameraFrame,
        round: (f64, f64),
        spheres: &[Option<(F64x3, f64)>],
        key: (usize, usize),
    ) -> Self {
        let mut cull = Self {
            objects: Some(key),
            always: 0,
            ..Self::NONE
        };
        let frame = Frame::new(frame, round);
        for (i, sphere) in spheres.iter().enumerate() {
            let window = frame
                .as_ref()
                .zip(*sphere)
                .and_then(|(f, (centre, radius))| f.window(centre, radius))
                .map(|(x0, x1, y0, y1)| Window {
                    object: i as u8,
                    x0,
                    x1,
                    y0,
                    y1,
                });
            match window {
                Some(w) => {
                    cull.windows[cull.count as usize] = w;
                    cull.count += 1;
                }
                None => cull.always |= 1 << i,
            }
        }
        cull
    }

    /// Whether this culling was made for `objects`.
    #[inline]
    pub(crate) fn applies_to<R>(&self, objects: &[Object<R>]) -> bool {
        self.objects == Some((objects.as_ptr() as usize, objects.len()))
    }

    /// The windows that cover grid row `y`.
    #[inline]
    pub(crate) fn row(&self, y: u32) -> RowCull {
        let mut row = RowCull {
            always: self.always,
            active: [(0, 0, 0); FLAT_LIST_MAX],
            count: 0,
            windowed: self.count,
        };
        for w in &self.windows[..self.count as usize] {
            if w.y0 <= y && y <= w.y1 {
                row.active[row.count as usize] = (1 << w.object, w.x0, w.x1);
                row.count += 1;
            }
        }
        row
    }
}

impl RowCull {
    /// No culling: every object is tested.
    pub(crate) const NONE: Self = Self {
        always: ALL_OBJECTS,
        active: [(0, 0, 0); FLAT_LIST_MAX],
        count: 0,
        windowed: 0,
    };

    /// The objects the primary ray at grid column `x` of this row is tested against.
    #[inline(always)]
    pub(crate) fn mask(&self, x: u32) -> ObjectMask {
        let mut mask = self.always;
        for &(bit, x0, x1) in &self.active[..self.count as usize] {
            if x0 <= x && x <= x1 {
                mask |= bit;
            }
        }
        mask
    }

    /// Object tests left out for the `n` primary rays at columns `x..x + n`.
    pub(crate) fn saved(&self, x: u32, n: u32) -> u64 {
        let end = x.saturating_add(n);
        let mut tested = 0u64;
        for &(_, x0, x1) in &self.active[..self.count as usize] {
            let (lo, hi) = (x0.max(x), x1.saturating_add(1).min(end));
            tested += u64::from(hi.saturating_sub(lo));
        }
        u64::from(self.windowed) * u64::from(n) - tested
    }
}

/// [`CameraRays::frame`]: eye, forward, right, up, grid offsets and denominators.
pub(crate) type CameraFrame = (F64x3, F64x3, F64x3, F64x3, (f64, f64), (f64, f64));

/// The camera of [`CameraRays`] in `f64`: an orthonormal frame made of the stored one, the scales of the
/// image plane and the maps from image coordinates to grid positions.
struct Frame {
    eye: F64x3,
    fwd: F64x3,
    right: F64x3,
    up: F64x3,
    sx: f64,
    sy: f64,
    off_x: f64,
    off_y: f64,
    den_x: f64,
    den_y: f64,
    /// Angular slack: the round-off of the rays' directions, grown by [`SAFETY`].
    angle: f64,
    /// The round-off of `R` (relative, absolute), grown by [`SAFETY`].
    relative: f64,
    absolute: f64,
    eye_size: f64,
}

impl Frame {
    /// The frame of `frame` as stored in a type of round-off `round`. Rounded to that type, `right` and
    /// `up` are not exactly perpendicular to `fwd` nor to each other (with a narrow field of view, the
    /// rounding of `up`, a short vector, can tilt it by far more than the view is wide): an orthonormal
    /// frame `e1, e2, e3` is made of them (Gram-Schmidt, in that order), and the traced direction
    /// `fwd + right u + up v` is that frame's ideal direction `|fwd| (e1 + sx u e2 + sy v e3)` plus a
    /// skew `(right . e1) u e1 + ((up . e1) e1 + (up . e2) e2) v`, of length at most
    /// `|right . e1| + |up . e1| + |up . e2|` for `|u|, |v| <= 1`. Against the ideal direction, at least
    /// `|fwd|` long, that is an angle of at most `asin(skew / |fwd|)`, below twice `skew / |fwd|` while
    /// that is under a half (the factor two also covers `u` and `v` rounded just past 1); a frame skewed
    /// more gets no windows.
    fn new(frame: CameraFrame, round: (f64, f64)) -> Option<Self> {
        let (eye, fwd, right, up, off, den) = frame;
        let fwd_len = libm::sqrt(setup::dot(fwd, fwd));
        if !(fwd_len > 0.0) {
            return None;
        }
        let e1 = setup::scale(fwd, 1.0 / fwd_len);
        let r1 = setup::dot(right, e1);
        let r_perp = setup::sub(right, setup::scale(e1, r1));
        let sx = libm::sqrt(setup::dot(r_perp, r_perp));
        if !(sx > 0.0) {
            return None;
        }
        let e2 = setup::scale(r_perp, 1.0 / sx);
        let (u1, u2) = (setup::dot(up, e1), setup::dot(up, e2));
        let u_perp = setup::sub(setup::sub(up, setup::scale(e1, u1)), setup::scale(e2, u2));
        let sy = libm::sqrt(setup::dot(u_perp, u_perp));
        if !(sy > 0.0) {
            return None;
        }
        let e3 = setup::scale(u_perp, 1.0 / sy);
        let skew = (r1.abs() + u1.abs() + u2.abs()) / fwd_len;
        if !(skew < 0.5) {
            return None;
        }
        let (sx, sy) = (sx / fwd_len, sy / fwd_len);
        let (relative, absolute) = (SAFETY * round.0, SAFETY * round.1);
        Some(Self {
            eye,
            fwd: e1,
            right: e2,
            up: e3,
            sx,
            sy,
            off_x: off.0,
            off_y: off.1,
            den_x: den.0,
            den_y: den.1,
            // The rounding of the direction `fwd + right u + up v` (|u|, |v| <= 1) in units of its
            // smallest length, 1, and the frame's skew.
            angle: (relative + absolute) * (1.0 + sx + sy) + 2.0 * skew,
            relative,
            absolute,
            eye_size: max_abs(eye),
        })
    }

    /// The grid window `(x0, x1, y0, y1)` of object `o`, or `None` to test it always.
    fn window(&self, centre: F64x3, radius: f64) -> Option<(u32, u32, u32, u32)> {
        let w = setup::sub(centre, self.eye);
        let dist = libm::sqrt(setup::dot(w, w));
        let grown = radius
            + self.angle * (dist + radius)
            + self.relative * (self.eye_size + max_abs(centre) + radius)
            + self.absolute;
        let cz = setup::dot(w, self.fwd);
        if !(cz > grown) {
            return None;
        }
        let slopes = |c: f64| {
            let den = cz * cz - grown * grown;
            let s = libm::sqrt(c * c + cz * cz - grown * grown);
            ((c * cz - grown * s) / den, (c * cz + grown * s) / den)
        };
        let (u0, u1) = slopes(setup::dot(w, self.right));
        let (v0, v1) = slopes(setup::dot(w, self.up));
        let (u0, u1) = (u0 / self.sx, u1 / self.sx);
        let (v0, v1) = (v0 / self.sy, v1 / self.sy);
        // Grid positions: `u = (2 x - off_x) / den_x`, `v = (off_y - 2 y) / den_y`.
        let x0 = (u0 * self.den_x + self.off_x) * 0.5;
        let x1 = (u1 * self.den_x + self.off_x) * 0.5;
        let y0 = (self.off_y - v1 * self.den_y) * 0.5;
        let y1 = (self.off_y - v0 * self.den_y) * 0.5;
        Some((lower(x0)?, upper(x1)?, lower(y0)?, upper(y1)?))
    }
}

/// The largest grid position at or below `v`, less one, clamped at 0; `None` if `v` is not finite.
fn lower(v: f64) -> Option<u32> {
    if !v.is_finite() {
        return None;
    }
    let f = libm::floor(v) - 1.0;
    Some(if f <= 0.0 {
        0
    } else if f >= u32::MAX as f64 {
        u32::MAX
    } else {
        f as u32
    })
}

/// The smallest grid position at or above `v`, plus one; `None` if `v` is not finite or the position
/// does not fit (a window that reaches past `u32` is no window).
fn upper(v: f64) -> Option<u32> {
    if !v.is_finite() {
        return None;
    }
    let c = libm::ceil(v) + 1.0;
    if c >= u32::MAX as f64 {
        return None;
    }
    Some(if c <= 0.0 { 0 } else { c as u32 })
}

fn max_abs(v: F64x3) -> f64 {
    v[0].abs().max(v[1].abs()).max(v[2].abs())
}

/// A sphere around object `o` in `f64`: a sphere's own, the sphere around another shape's bounds;
/// `None` for an unbounded shape.
fn bounding_sphere<R: Real>(o: &Object<R>) -> Option<(F64x3, f64)> {
    if let Shape::Sphere(s) = &o.shape {
        return Some((s.center.to_f64(), s.radius.to_f64()));
    }
    let (lo, hi) = o.shape.bounds()?;
    let (lo, hi) = (lo.to_f64(), hi.to_f64());
    let half = setup::scale(setup::sub(hi, lo), 0.5);
    let centre = [lo[0] + half[0], lo[1] + half[1], lo[2] + half[2]];
    Some((centre, libm::sqrt(setup::dot(half, half))))
}

// Written in `f64` and fixed point beside `f32`: left out of builds without either.
#[cfg(all(test, feature = "f64", feature = "fixed"))]
mod tests {
    use super::*;
    use crate::scene::{Camera, FieldOfView};
    use crate::vec3::Vec3;
    use crate::Fixed;

    use crate::test_rng::Rng;

    /// A random shape of every kind near `c`, sized up to `size` (small ones to a hundredth of it).
    fn shape<R: Real>(rng: &mut Rng, c: [f64; 3], size: f64) -> Option<Shape<R>> {
        let s = size * if rng.next() < 0.3 { 0.01 } else { 1.0 };
        let p = rng.point::<R>(c, 0.0);
        let (a, b) = (rng.point::<R>(c, s), rng.point::<R>(c, s));
        let d = rng.point::<R>([0.0; 3], 1.0);
        let r = R::from_f64(rng.range(0.001, 1.0) * s);
        match (rng.next() * 7.0) as u32 {
            0 | 1 => Shape::sphere(p, r),
            2 => Shape::triangle(p, a, b),
            3 => Shape::parallelogram(p, a - p, b - p),
            4 => Shape::disk(p, d, r),
            5 => Shape::aabox(a, b),
            _ => Shape::cone(a, r, b, R::from_f64(rng.range(0.0, 1.0) * s)),
        }
        .ok()
    }

    /// Every object a primary ray meets is in the ray's mask: random flat scenes of every shape kind, some
    /// objects tiny, some around, behind or grazing the eye, random cameras (some of very narrow views), in
    /// every numeric type.
    fn windows_hold_every_hit<R: Real>(cases: u32, spread: f64) {
        let (mut culled, mut windowed_hits) = (0u64, 0u64);
        for case in 0..cases {
            let seed = 0x5eed_0000 + u64::from(case);
            let mut rng = Rng(seed);
            let eye = [
                rng.range(-spread, spread),
                rng.range(-spread, spread),
                rng.range(-spread, spread),
            ];
            let look = [
                rng.range(-spread, spread),
                rng.range(-spread, spread),
                rng.range(-spread, spread),
            ];
            // Some views narrow (down to a thousandth of a degree), where rounding tilts the stored axes.
            let deg = R::from_f64(if rng.next() < 0.2 {
                libm::pow(10.0, rng.range(-3.0, 0.7))
            } else {
                rng.range(5.0, 170.0)
            });
            let camera = Camera {
                eye: Vec3::from_f64(eye),
                look_at: Vec3::from_f64(look),
                up: rng.point([0.0; 3], 1.0),
                fov: if rng.next() < 0.5 {
                    FieldOfView::Vertical(deg)
                } else {
                    FieldOfView::NffCenters(deg)
                },
            };
            // Mostly fine grids, where a window a position too narrow shows; some of one row or column.
            let (w, h) = if rng.next() < 0.1 {
                (1 + (rng.next() * 8.0) as u32, 1 + (rng.next() * 8.0) as u32)
            } else {
                (
                    60 + (rng.next() * 100.0) as u32,
                    40 + (rng.next() * 80.0) as u32,
                )
            };
            let Ok(rays) = camera.rays(w, h) else {
                continue;
            };
            let mut objects = heapless::Vec::<Object<R>, FLAT_LIST_MAX>::new();
            while !objects.is_full() {
                // Near the line of sight, around the eye, or anywhere.
                let t = rng.range(-0.2, 1.5);
                let c = match (rng.next() * 3.0) as u32 {
                    0 => [
                        eye[0] + t * (look[0] - eye[0]),
                        eye[1] + t * (look[1] - eye[1]),
                        eye[2] + t * (look[2] - eye[2]),
                    ],
                    1 => eye,
                    _ => [
                        rng.range(-spread, spread),
                        rng.range(-spread, spread),
                        rng.range(-spread, spread),
                    ],
                };
                let size = rng.range(0.01, 0.5) * spread;
                if let Some(shape) = shape::<R>(&mut rng, c, size) {
                    let _ = objects.push(Object { shape, material: 0 });
                }
            }
            let cull = PrimaryCull::new(&rays, &objects);
            assert!(cull.applies_to(&objects[..]));
            for y in 0..h {
                let row = cull.row(y);
                culled += row.saved(0, w);
                for x in 0..w {
                    let ray = rays.ray(x, y);
                    let mask = row.mask(x);
                    for (i, o) in objects.iter().enumerate() {
                        if o.shape.intersect(&ray, R::INFINITY).is_some() {
                            windowed_hits += u64::from(cull.always & (1 << i) == 0);
                            assert!(
                                mask & (1 << i) != 0,
                                "{}: seed {seed:#x}: pixel ({x}, {y}) of {w}x{h} meets object {i} \
                                 ({:?}) outside its window ({cull:?})",
                                R::NAME,
                                o.shape,
                            );
                        }
                    }
                }
            }
        }
        // The windows leave objects out, and windowed objects are met, or this test would show nothing.
        assert!(
            culled > 0 && windowed_hits > 0,
            "{}: {culled} tests culled, {windowed_hits} hits on windowed objects",
            R::NAME
        );
    }

    #[test]
    fn windows_hold_every_hit_in_f32() {
        windows_hold_every_hit::<f32>(200, 20.0);
        windows_hold_every_hit::<f32>(50, 2000.0);
    }

    #[test]
    fn windows_hold_every_hit_in_f64() {
        windows_hold_every_hit::<f64>(200, 20.0);
    }

    #[test]
    fn windows_hold_every_hit_in_fixed_point() {
        windows_hold_every_hit::<Fixed>(200, 20.0);
        windows_hold_every_hit::<Fixed>(50, 200.0);
    }

    #[test]
    fn counts_of_tests_saved_add_up() {
        let cull = RowCull {
            always: 1,
            active: [
                (2, 3, 5),
                (4, 0, 9),
                (0, 0, 0),
                (0, 0, 0),
                (0, 0, 0),
                (0, 0, 0),
            ],
            count: 2,
            windowed: 3,
        };
        // Columns 4..8: the first window holds 4 and 5, the second all four, the third none.
        assert_eq!(cull.saved(4, 4), 3 * 4 - 2 - 4);
        assert_eq!(cull.mask(4), 1 | 2 | 4);
        assert_eq!(cull.mask(7), 1 | 4);
        assert_eq!(RowCull::NONE.mask(7), ALL_OBJECTS);
        assert_eq!(RowCull::NONE.saved(0, 100), 0);
    }
}
