//! The integrator: an iterative Whitted trace over an explicit, fixed-capacity ray stack.
//!
//! A pixel's primary ray is pushed on a [`RayStack`]; the loop pops a pending ray, finds its nearest hit,
//! attenuates its throughput `beta` by the medium it travelled through, adds the hit's direct lighting
//! (ambient, Lambert, Phong highlight, with shadow rays) and pushes at most two children: one reflected ray
//! (mirror lobes plus the Fresnel-reflected part of a dielectric, which share a direction) and one refracted
//! ray. A child is not traced when it would exceed the maximum depth, or when its largest possible
//! contribution is at most the minimum contribution; both are counted in [`Stats`].
//!
//! In a scene without refraction every hit has at most one child, so a path is a chain: it is followed
//! in a plain loop instead (`trace_chain`), with no ray stack, no IOR stack and shadow rays that stop at
//! the first occluder; the same arithmetic in the same order, so the same image and the same counts.

use heapless::Vec as HVec;

#[cfg(feature = "bvh")]
use crate::bvh::Bvh;
use crate::cull::{ObjectMask, PrimaryCull, RowCull, ALL_OBJECTS};
use crate::feature::{BuildFeature, DIELECTRICS, IMAGE_TEXTURES, TEXTURES};
use crate::material::{Lobe, Lobes, Material, TextureTarget};
use crate::media::{priority, IorStack};
use crate::optics::{beer_lambert, reflect, refract, Interface};
use crate::ray::{offset_ray_origin, offset_ray_origin_to, Ray};
use crate::real::Real;
use crate::sample::{AntialiasError, SpanState};
use crate::scene::{powi, CameraError, CameraRays, Scene};
use crate::shape::{Candidate, Hit, Shape};
use crate::texture::{scalar, Texture};
use crate::vec3::{Rgb, Vec3};

/// What kind of ray a query was.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RayKind {
    /// From the camera.
    Primary,
    /// Mirror or Fresnel reflection.
    Reflection,
    /// Refraction into or out of a medium.
    Refraction,
}

/// Counters of one render (or one pixel); add them up with [`Stats::merge`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Pixels rendered.
    pub pixels: u64,
    /// Primary rays traced.
    pub primary_rays: u64,
    /// Reflection rays traced.
    pub reflection_rays: u64,
    /// Refraction rays traced.
    pub refraction_rays: u64,
    /// Shadow ray queries (one per light per shaded point, plus one per surface a shadow ray passes
    /// through).
    pub shadow_rays: u64,
    /// Ray continuations through false interfaces (lower-priority media inside higher-priority ones).
    pub false_interfaces: u64,
    /// Total internal reflections.
    pub total_internal_reflections: u64,
    /// Branches not traced because they would exceed the maximum depth.
    pub pruned_depth: u64,
    /// Branches not traced because they could not change the output by the minimum contribution.
    pub pruned_contribution: u64,
    /// Branches dropped because the ray stack was full.
    pub ray_stack_overflows: u64,
    /// Media not recorded because the IOR stack was full.
    pub ior_stack_overflows: u64,
    /// Exits from a medium that was not on the IOR stack.
    pub unmatched_exits: u64,
    /// Rays stopped after crossing [`MAX_CROSSINGS`] false interfaces or transparent shadow surfaces.
    pub crossing_limit_hits: u64,
    /// Shadow rays not cast because the light's unshadowed contribution at the point is 0: the shadow
    /// ray could not change the image.
    pub shadow_rays_skipped: u64,
    /// Object tests not made for primary rays: tests of an object whose image window (the projection of
    /// its bounds, see [`PrimaryCull`]) does not hold the pixel, in scenes searched as a flat list.
    pub primary_tests_culled: u64,
    /// Object tests not made for rays leaving a surface: the test of the object a reflection, refraction
    /// or shadow ray leaves, where it cannot meet that object again ([`Shape::leaves_clear`]), in scenes
    /// searched as a flat list.
    pub leaving_tests_skipped: u64,
    /// Pixels whose trace stopped at [`MAX_RAYS_PER_PIXEL`] ray segments with rays still pending (those
    /// are dropped).
    pub ray_limit_hits: u64,
    /// Samples that came out NaN or infinite and were replaced by black (should stay 0: a bug if not).
    pub non_finite_samples: u64,
    /// Hits and samples whose value reached the edge of a fixed-point range (saturated arithmetic);
    /// always 0 for floats.
    pub saturations: u64,
    /// Deepest ray stack reached.
    pub max_ray_stack: u32,
    /// Deepest IOR stack reached.
    pub max_ior_stack: u32,
}

impl Stats {
    /// Adds another set of counters to this one (maxima take the larger).
    pub fn merge(&mut self, o: &Stats) {
        self.pixels += o.pixels;
        self.primary_rays += o.primary_rays;
        self.reflection_rays += o.reflection_rays;
        self.refraction_rays += o.refraction_rays;
        self.shadow_rays += o.shadow_rays;
        self.false_interfaces += o.false_interfaces;
        self.total_internal_reflections += o.total_internal_reflections;
        self.pruned_depth += o.pruned_depth;
        self.pruned_contribution += o.pruned_contribution;
        self.ray_stack_overflows += o.ray_stack_overflows;
        self.ior_stack_overflows += o.ior_stack_overflows;
        self.unmatched_exits += o.unmatched_exits;
        self.crossing_limit_hits += o.crossing_limit_hits;
        self.ray_limit_hits += o.ray_limit_hits;
        self.shadow_rays_skipped += o.shadow_rays_skipped;
        self.primary_tests_culled += o.primary_tests_culled;
        self.leaving_tests_skipped += o.leaving_tests_skipped;
        self.non_finite_samples += o.non_finite_samples;
        self.saturations += o.saturations;
        self.max_ray_stack = self.max_ray_stack.max(o.max_ray_stack);
        self.max_ior_stack = self.max_ior_stack.max(o.max_ior_stack);
    }

    /// All rays traced (primary, reflection, refraction, shadow).
    pub fn total_rays(&self) -> u64 {
        self.primary_rays + self.reflection_rays + self.refraction_rays + self.shadow_rays
    }
}

/// At most this many surfaces are passed through by one ray segment (false interfaces) or one shadow ray
/// (transparent occluders) before it is stopped and counted in [`Stats::crossing_limit_hits`]. It bounds the
/// work of a ray; real scenes stay far below it.
pub const MAX_CROSSINGS: u32 = 64;

/// At most this many ray segments (primary, reflection, refraction) are traced for one pixel; the rays
/// still pending then are dropped and the pixel is counted in [`Stats::ray_limit_hits`]. Without it a pixel
/// could take up to `2^(max_depth + 1) - 1` segments: two children per hit, `max_depth` up to 255, and with
/// `min_contribution` 0 nothing else stops a tree of dielectric surfaces (two parallel glass slabs take
/// 1.7 million segments per pixel at depth 24 and would never finish at 255). The limit is a full binary
/// tree of depth 15, so scenes with `max_depth` of 15 or less are never affected.
pub const MAX_RAYS_PER_PIXEL: u32 = (1 << 16) - 1;

/// Scenes with at most this many objects are traced as a flat list even when a BVH is supplied: below it
/// the list is faster (measured by `cargo bench -p snell-core --bench bvh`, see `docs/benchmarks.md`).
pub const FLAT_LIST_MAX: usize = 6;

/// Lights (the first this many of a scene) whose last occluder [`Occluders`] remembers.
const OCCLUDER_SLOTS: usize = 8;

/// A shadow cache: per light, the object that last blocked a shadow ray toward it, tried first by the
/// next shadow ray toward the same light, since neighbouring points are mostly shadowed by the same
/// object. It is consulted only in scenes without dielectrics, where every object blocks light and a
/// shadow ray asks only whether anything lies before the light: a hit on the remembered object answers
/// that exactly as the whole search would, so the image does not depend on the cache (nor on how the
/// image is split into spans, which each start with an empty one). That holds while the rounding of a
/// shadow ray's points stays below the size of the objects it passes; beyond that (an `f32` shadow ray
/// 5.8e8 units long past a 24-unit triangle, `fuzz/regressions/parse_render/nff-huge-sphere-shadow-cache`)
/// an object's own test can report a hit that the BVH's conservative box test rules out, and the cache
/// then lets the shadow rays traced before decide that one query.
#[derive(Clone, Copy)]
struct Occluders {
    last: [u32; OCCLUDER_SLOTS],
}

impl Occluders {
    const NONE: u32 = u32::MAX;

    #[inline(always)]
    const fn new() -> Self {
        Self {
            last: [Self::NONE; OCCLUDER_SLOTS],
        }
    }
}

/// What the trace keeps from one sample to the next of a span: the shadow cache ([`Occluders`]) and the
/// buffer a textured hit's material is shaded into (each hit replaces what it held, so it carries
/// nothing from one hit to the next; kept here only so that it is not set up again per ray segment).
pub(crate) struct TraceScratch<R> {
    occluders: Occluders,
    shaded: Material<R>,
}

impl<R: Real> TraceScratch<R> {
    #[inline(always)]
    pub(crate) fn new() -> Self {
        Self {
            occluders: Occluders::new(),
            shaded: Material::default(),
        }
    }
}

/// A ray waiting to be traced.
#[derive(Clone, Copy, Debug)]
pub struct PendingRay<R, const M: usize> {
    /// The ray.
    pub ray: Ray<R>,
    /// Throughput: what the radiance it brings back is multiplied by.
    pub beta: Rgb<R>,
    /// Bounces so far (0 for primary rays).
    pub depth: u8,
    /// Kind, for statistics.
    pub kind: RayKind,
    /// Media the ray is inside.
    pub media: IorStack<M>,
    /// The objects its first query is tested against, bit `i` for object `i` (`u32::MAX`: all of
    /// them): in scenes searched as a flat list, a primary ray's culled set, or all but the object a
    /// ray leaves where it cannot meet it again ([`Shape::leaves_clear`]).
    pub mask: u32,
}

/// The fixed-capacity stack of pending rays of one pixel. A depth-first trace with at most two children per
/// hit needs `max_depth + 1` entries.
pub type RayStack<R, const N: usize, const M: usize> = HVec<PendingRay<R, M>, N>;

/// What happened at a dielectric surface, reported to a [`PathObserver`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InterfaceEvent<R> {
    /// Distance along the ray to the surface.
    pub t: R,
    /// Index of the medium being left.
    pub n1: R,
    /// Index of the medium being entered.
    pub n2: R,
    /// Fresnel reflectance (1 under total internal reflection, 0 at a false interface).
    pub reflectance: R,
    /// True when the surface was passed through as a false interface.
    pub false_interface: bool,
    /// Depth of the ray that met the surface.
    pub depth: u8,
}

/// Receives events of a trace; the default methods do nothing and compile away. Tests use it to check the
/// sequence of interfaces and attenuations along a path.
pub trait PathObserver<R> {
    /// A ray of `kind` met a dielectric surface.
    fn interface(&mut self, _kind: RayKind, _event: &InterfaceEvent<R>) {}
    /// A ray segment of `length` was attenuated by `transmittance` in the medium of material `medium`
    /// (`None`: the outside medium).
    fn segment(&mut self, _length: R, _medium: Option<u16>, _transmittance: Rgb<R>) {}
}

/// The observer that observes nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoObserver;

impl<R> PathObserver<R> for NoObserver {}

/// Receives rendered pixels, a span of one row at a time, so a display needs no framebuffer.
pub trait PixelSink<R> {
    /// Why the sink could not take pixels.
    type Error;
    /// Takes the pixels `x0..x0 + pixels.len()` of row `y` (linear radiance, unclamped, finite).
    ///
    /// # Errors
    /// Whatever the sink reports; rendering stops.
    fn write_span(&mut self, x0: u32, y: u32, pixels: &[Rgb<R>]) -> Result<(), Self::Error>;
}

/// Which parts of the light transport a scene uses, found once at load.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Features {
    /// Some material refracts.
    pub refraction: bool,
    /// Some dielectric absorbs (Beer-Lambert).
    pub absorption: bool,
    /// Two or more distinct media: paths can be inside more than one.
    pub nested_media: bool,
    /// Media of different priorities: false interfaces are possible.
    pub priorities: bool,
    /// Some material has a mirror lobe.
    pub mirrors: bool,
    /// Some material has a Phong highlight.
    pub highlights: bool,
    /// Some material is lit (Lambert or highlight) and there is a light: shadow rays are cast.
    pub shadows: bool,
    /// The scene's ambient term is not black and some Lambert lobe has `ka > 0`.
    pub ambient: bool,
    /// Some material is textured or selects between materials by a texture.
    pub textures: bool,
}

impl Features {
    /// Every feature: what a renderer that does not analyse its scene has to assume.
    pub const ALL: Features = Features {
        refraction: true,
        absorption: true,
        nested_media: true,
        priorities: true,
        mirrors: true,
        highlights: true,
        shadows: true,
        ambient: true,
        textures: true,
    };
}

/// Why a scene cannot be rendered.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SceneError {
    /// Object `object` refers to material `material`, which does not exist.
    MissingMaterial {
        /// Object index.
        object: usize,
        /// The material index it names.
        material: u16,
    },
    /// A light's position or intensity is not finite, or the intensity is negative.
    BadLight(usize),
    /// Material `material` refers to texture `texture`, which does not exist.
    MissingTexture {
        /// Material index.
        material: usize,
        /// The texture index it names.
        texture: u16,
    },
    /// Material `material` selects between materials that do not exist or are selections themselves.
    BadSelect(usize),
    /// Entry `i` of the triangle `uv` table is out of order, names no triangle, or is not finite.
    BadTriangleUv(usize),
    /// Material `material` needs `feature`, which this build of snell-core leaves out: rendered without
    /// it, the scene would be wrong.
    Disabled {
        /// The feature the material needs.
        feature: BuildFeature,
        /// Material index.
        material: usize,
    },
    /// Background, ambient, outside medium or minimum contribution out of range.
    BadSettings,
    /// The camera cannot produce rays.
    Camera(CameraError),
    /// The antialiasing setting is out of range.
    Antialias(AntialiasError),
}

impl core::fmt::Display for SceneError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            SceneError::MissingMaterial { object, material } => {
                write!(f, "object {object} uses material {material}, which does not exist")
            }
            SceneError::BadLight(i) => write!(f, "light {i} has a non-finite or negative value"),
            SceneError::MissingTexture { material, texture } => {
                write!(f, "material {material} uses texture {texture}, which does not exist")
            }
            SceneError::BadSelect(i) => write!(
                f,
                "material {i} selects a material that does not exist or is itself a selection"
            ),
            SceneError::Disabled { feature, material } => write!(
                f,
                "material {material} uses {}, which this build leaves out (snell-core without its \
                 `{}` feature)",
                feature.what(),
                feature.name()
            ),
            SceneError::BadTriangleUv(i) => write!(
                f,
                "triangle uv entry {i} is out of order, names no triangle or is not finite"
            ),
            SceneError::BadSettings => f.write_str(
                "background, ambient, outside index of refraction or minimum contribution out of range",
            ),
            SceneError::Camera(e) => write!(f, "camera: {e}"),
            SceneError::Antialias(e) => write!(f, "antialiasing: {e}"),
        }
    }
}

impl core::error::Error for SceneError {}

/// A validated, analysed scene, ready to render; `RAYS` and `MEDIA` are the capacities of the ray stack
/// and of the IOR stack of each path.
#[derive(Clone, Copy, Debug)]
pub struct Renderer<'s, 'a, R, const RAYS: usize = 16, const MEDIA: usize = 8> {
    scene: &'s Scene<'a, R>,
    #[cfg(feature = "bvh")]
    bvh: Option<Bvh<'s, R>>,
    features: Features,
    /// What [`analyse`] found; `features` is this or, with the analysis off, everything.
    analysed: Features,
    radiance_bound: R,
    skip_dark_lights: bool,
    shadow_cache: bool,
    primary_culling: bool,
    leaving_skips: bool,
    /// Per side a ray leaves a surface to (along its geometric normal, against it), the objects it
    /// cannot meet again once it leaves them to that side ([`Shape::leaves_clear`]): bit `i` for object
    /// `i`; none where the scene is searched through a BVH or the skipping is off.
    leave_clear: [ObjectMask; 2],
}

fn finite_non_negative<R: Real>(c: Rgb<R>) -> bool {
    c.is_finite() && c.r >= R::ZERO && c.g >= R::ZERO && c.b >= R::ZERO
}

impl<'s, 'a, R: Real, const RAYS: usize, const MEDIA: usize> Renderer<'s, 'a, R, RAYS, MEDIA> {
    const CAPACITY_OK: () = assert!(RAYS >= 1, "the ray stack needs room for the primary ray");

    /// Validates and analyses a scene.
    ///
    /// # Errors
    /// [`SceneError`] naming the offending object, light or setting.
    pub fn new(scene: &'s Scene<'a, R>) -> Result<Self, SceneError> {
        #[allow(clippy::let_unit_value)]
        let _ = Self::CAPACITY_OK;
        for (i, o) in scene.objects.iter().enumerate() {
            if o.material as usize >= scene.materials.len() {
                return Err(SceneError::MissingMaterial {
                    object: i,
                    material: o.material,
                });
            }
        }
        for (i, l) in scene.lights.iter().enumerate() {
            if !l.position.is_finite() || !finite_non_negative(l.intensity) {
                return Err(SceneError::BadLight(i));
            }
        }
        check_build(scene)?;
        check_textures(scene)?;
        let s = &scene.settings;
        let settings_ok = finite_non_negative(scene.background)
            && finite_non_negative(scene.ambient)
            && scene.outside_ior.is_finite()
            && scene.outside_ior >= R::ONE
            && s.min_contribution.is_finite()
            && s.min_contribution >= R::ZERO;
        if !settings_ok {
            return Err(SceneError::BadSettings);
        }
        s.antialias.check().map_err(SceneError::Antialias)?;
        let (features, radiance_bound) = analyse(scene);
        Ok(Self {
            scene,
            #[cfg(feature = "bvh")]
            bvh: None,
            features,
            analysed: features,
            radiance_bound,
            skip_dark_lights: true,
            shadow_cache: true,
            primary_culling: true,
            leaving_skips: true,
            leave_clear: [0; 2],
        }
        .with_leave_clear())
    }

    /// `self` with [`Renderer::leave_clear`] made for its scene, search and setting.
    fn with_leave_clear(mut self) -> Self {
        let objects = self.scene.objects;
        self.leave_clear = [0; 2];
        if self.leaving_skips && !self.uses_bvh() && objects.len() <= FLAT_LIST_MAX {
            for (i, o) in objects.iter().enumerate() {
                for (side, clear) in self.leave_clear.iter_mut().enumerate() {
                    if o.shape.leaves_clear(side == 1) {
                        *clear |= 1 << i;
                    }
                }
            }
        }
        self
    }

    /// Validates and analyses a scene, and accelerates its queries with `bvh` (built over
    /// `scene.objects`) when the scene has more than [`FLAT_LIST_MAX`] objects; smaller scenes are
    /// faster as a flat list.
    ///
    /// # Errors
    /// As for [`Renderer::new`].
    #[cfg(feature = "bvh")]
    pub fn with_bvh(scene: &'s Scene<'a, R>, bvh: Bvh<'s, R>) -> Result<Self, SceneError> {
        let mut r = Self::new(scene)?;
        if scene.objects.len() > FLAT_LIST_MAX {
            r.bvh = Some(bvh);
        }
        Ok(r.with_leave_clear())
    }

    /// Uses `bvh` whatever the scene's size (benchmarks compare it with the flat list this way).
    #[cfg(feature = "bvh")]
    pub fn force_bvh(&mut self, bvh: Bvh<'s, R>) {
        self.bvh = Some(bvh);
        *self = self.with_leave_clear();
    }

    /// Whether shadow rays toward a light whose unshadowed light at the point is 0 are skipped (the
    /// default; see [`Stats::shadow_rays_skipped`]). The image is the same either way: turning it off
    /// only measures what the skipping saves.
    pub fn set_shadow_skipping(&mut self, on: bool) {
        self.skip_dark_lights = on;
    }

    /// Whether a shadow ray through a BVH first tries the object that last blocked the same light in
    /// the same span (the default), in scenes without dielectrics. The image is the same either way (a
    /// hit on that object answers the query exactly as the whole search would), except where rounding
    /// outgrows the objects a shadow ray passes (see `Occluders`); turning it off only measures what the
    /// cache saves.
    pub fn set_shadow_cache(&mut self, on: bool) {
        self.shadow_cache = on;
    }

    /// Whether a ray leaving a surface skips the test of the object it leaves where it cannot meet it
    /// again (the default; [`Shape::leaves_clear`], [`Stats::leaving_tests_skipped`]), in scenes
    /// searched as a flat list. Such a test could only find the surface the ray leaves: turning the
    /// skipping off only measures what it saves.
    pub fn set_leaving_skips(&mut self, on: bool) {
        self.leaving_skips = on;
        *self = self.with_leave_clear();
    }

    /// Whether primary rays are tested only against the objects whose image window holds their pixel
    /// (the default; see [`PrimaryCull`] and [`Stats::primary_tests_culled`]), in scenes searched as a
    /// flat list. The image is the same either way: turning it off only measures what the culling saves.
    /// It applies to the rays of [`Renderer::camera_rays`] made after the call.
    pub fn set_primary_culling(&mut self, on: bool) {
        self.primary_culling = on;
    }

    /// Whether the trace is specialised to what the scene uses (the default): with it off, every ray
    /// takes the paths a scene with every feature takes (the IOR stack, Beer-Lambert, texture lookups,
    /// ambient terms, shadow queries that meet glass in order), as a renderer without scene analysis
    /// does. The image is the same either way: turning it off only measures what the analysis saves.
    pub fn set_scene_analysis(&mut self, on: bool) {
        self.features = if on { self.analysed } else { Features::ALL };
    }

    /// True when queries go through a BVH rather than the flat list.
    #[cfg(feature = "bvh")]
    pub fn uses_bvh(&self) -> bool {
        self.bvh.is_some()
    }

    /// True when queries go through a BVH rather than the flat list: never, without the feature `bvh`.
    #[cfg(not(feature = "bvh"))]
    pub fn uses_bvh(&self) -> bool {
        false
    }

    /// The scene.
    pub fn scene(&self) -> &'s Scene<'a, R> {
        self.scene
    }

    /// What the scene uses ([`Features::ALL`] with the analysis off, see
    /// [`Renderer::set_scene_analysis`]).
    pub fn features(&self) -> Features {
        self.features
    }

    // What the scene uses and this build renders. A feature left out of the build is a constant `false`
    // here, so the branches on these fold away and the code behind them is not linked; `Renderer::new`
    // has refused the scenes that would need it.

    /// Some material refracts (feature `dielectrics`).
    #[inline(always)]
    fn refracts(&self) -> bool {
        DIELECTRICS && self.features.refraction
    }

    /// Some medium absorbs (feature `dielectrics`).
    #[inline(always)]
    fn absorbs(&self) -> bool {
        DIELECTRICS && self.features.absorption
    }

    /// Some material is textured or selects (feature `textures`).
    #[inline(always)]
    fn textured(&self) -> bool {
        TEXTURES && self.features.textures
    }

    /// An upper bound on the radiance any ray can bring back (used for contribution pruning).
    pub fn radiance_bound(&self) -> R {
        self.radiance_bound
    }

    /// Primary rays for an image of this size.
    ///
    /// # Errors
    /// [`SceneError::Camera`] for a degenerate camera or image size.
    pub fn camera_rays(&self, width: u32, height: u32) -> Result<CameraRays<R>, SceneError> {
        let rays = self
            .scene
            .camera
            .rays(width, height)
            .map_err(SceneError::Camera)?;
        Ok(self.with_cull(rays))
    }

    /// The windows of `rays` for grid row `y`, if they were made for this scene and this renderer culls
    /// ([`RowCull::NONE`] if not).
    #[inline]
    pub(crate) fn row_cull(&self, rays: &CameraRays<R>, y: u32) -> RowCull {
        let cull = rays.cull();
        if self.primary_culling && !self.uses_bvh() && cull.applies_to(self.scene.objects) {
            cull.row(y)
        } else {
            RowCull::NONE
        }
    }

    /// The objects the primary ray at grid point `(x, y)` of `rays` is tested against; the tests left out
    /// are counted in `stats`.
    #[inline]
    pub(crate) fn cull_at(
        &self,
        rays: &CameraRays<R>,
        x: u32,
        y: u32,
        stats: &mut Stats,
    ) -> ObjectMask {
        let windows = self.row_cull(rays, y);
        stats.primary_tests_culled += windows.saved(x, 1);
        windows.mask(x)
    }

    /// `rays` with the windows of this scene's objects ([`PrimaryCull`]) when primary rays are culled:
    /// with culling on, in scenes searched as a flat list.
    pub(crate) fn with_cull(&self, rays: CameraRays<R>) -> CameraRays<R> {
        if !self.primary_culling || self.uses_bvh() {
            return rays;
        }
        let cull = PrimaryCull::new(&rays, self.scene.objects);
        rays.with_cull(cull)
    }

    /// Renders pixels `x0..x0 + out.len()` of row `y`, one ray through each pixel position of `rays`
    /// (whatever the scene's antialiasing setting: [`Sampler`](crate::Sampler) applies it).
    pub fn render_span(
        &self,
        rays: &CameraRays<R>,
        x0: u32,
        y: u32,
        out: &mut [Rgb<R>],
        stats: &mut Stats,
    ) {
        let mut scratch = TraceScratch::new();
        let row = rays.row(y);
        let windows = self.row_cull(rays, y);
        stats.primary_tests_culled += windows.saved(x0, out.len() as u32);
        for (i, px) in out.iter_mut().enumerate() {
            let x = x0 + i as u32;
            let mask = windows.mask(x);
            *px = self.trace_with(row.ray(x), stats, &mut NoObserver, &mut scratch, mask);
            stats.pixels += 1;
        }
    }

    /// Renders a `width x height` image span by span into `sink`, sampling pixels as the scene's
    /// [`RenderSettings::antialias`](crate::RenderSettings::antialias) says, using `buffer` as the only
    /// pixel storage: one span (a row or part of one; at least one pixel), after the sampler's scratch
    /// ([`Sampler::scratch_len`](crate::Sampler::scratch_len): none for stratified sampling, a row of
    /// corners and one pixel's grid for adaptive sampling).
    ///
    /// # Errors
    /// [`RenderError`] if the camera is degenerate, the buffer has no room for a span or the sink fails.
    // Not inlined: its frame (the sampler, two sets of camera rays with their culling windows) then
    // lives while it renders, not through whatever its caller does before (a firmware parses the scene
    // in the same function; inlined, the frame stacked on the parser's).
    #[inline(never)]
    pub fn render<S: PixelSink<R>>(
        &self,
        width: u32,
        height: u32,
        buffer: &mut [Rgb<R>],
        sink: &mut S,
    ) -> Result<Stats, RenderError<S::Error>> {
        let sampler = self.sampler(width, height).map_err(RenderError::Scene)?;
        let needed = sampler.scratch_len();
        if buffer.len() <= needed {
            return Err(if needed == 0 {
                RenderError::EmptyBuffer
            } else {
                RenderError::BufferTooSmall { needed: needed + 1 }
            });
        }
        let (scratch, buffer) = buffer.split_at_mut(needed);
        let mut state = SpanState::new();
        let mut stats = Stats::default();
        for y in 0..height {
            let mut x0 = 0u32;
            while x0 < width {
                let n = buffer.len().min((width - x0) as usize);
                let span = &mut buffer[..n];
                sampler.fill(x0, y, span, scratch, &mut state, &mut stats);
                sink.write_span(x0, y, span).map_err(RenderError::Sink)?;
                x0 += n as u32;
            }
        }
        Ok(stats)
    }

    /// The nearest hit along `ray` with `t < t_max`, and the index of the object hit.
    #[inline]
    pub fn intersect(&self, ray: &Ray<R>, t_max: R) -> Option<(Hit<R>, usize)> {
        self.intersect_until(ray, t_max, &|_| false)
    }

    /// The nearest hit of a ray with `t < t_max` among the objects of `mask` (bit `i` for object `i`):
    /// a mask of [`PrimaryCull`], or all objects but the one a ray leaves ([`Shape::leaves_clear`]),
    /// for a flat list of at most [`FLAT_LIST_MAX`] objects; callers take [`Renderer::intersect_until`]
    /// for [`ALL_OBJECTS`]. Stops at the first hit on an object for which `stop(index)` holds. A BVH
    /// ignores `mask`.
    #[inline]
    fn intersect_among(
        &self,
        ray: &Ray<R>,
        t_max: R,
        mask: ObjectMask,
        stop: &dyn Fn(usize) -> bool,
    ) -> Option<(Hit<R>, usize)> {
        // The masks are for flat lists (a BVH gets none): searched whole.
        #[cfg(feature = "bvh")]
        if let Some(bvh) = &self.bvh {
            return bvh.intersect_until(self.scene.objects, ray, t_max, stop);
        }
        let objects = self.scene.objects;
        debug_assert!(mask != ALL_OBJECTS && objects.len() <= FLAT_LIST_MAX);
        let done = |best: Option<(Candidate<R>, usize)>| {
            best.and_then(|(c, i)| Some((objects[i].shape.complete(ray, c)?, i)))
        };
        let mut best: Option<(Candidate<R>, usize)> = None;
        let mut t_max = t_max;
        // The mask's set bits are the objects to test, in order.
        let mut rest = mask;
        while rest != 0 {
            let i = rest.trailing_zeros() as usize;
            rest &= rest - 1;
            let Some(o) = objects.get(i) else { break };
            if let Some(c) = o.shape.candidate(ray, t_max) {
                if stop(i) {
                    return done(Some((c, i)));
                }
                t_max = c.t();
                best = Some((c, i));
            }
        }
        done(best)
    }

    /// The nearest hit along `ray` among the objects of `mask`: [`Renderer::intersect`] for all of
    /// them, [`Renderer::intersect_among`] for fewer.
    #[inline(always)]
    fn intersect_masked(&self, ray: &Ray<R>, mask: ObjectMask) -> Option<(Hit<R>, usize)> {
        if mask == ALL_OBJECTS {
            self.intersect(ray, R::INFINITY)
        } else {
            self.intersect_among(ray, R::INFINITY, mask, &|_| false)
        }
    }

    /// [`Renderer::intersect`] that stops at the first hit on an object for which `stop(index)` holds
    /// (see [`Bvh::intersect_until`]). Inlined into every query on the desktop (out of line where LLVM
    /// chose so, a glass scene's queries each paid a call and the `stop` closure's indirect call); left
    /// to LLVM on ARM, where inlining it everywhere cost the Cortex-M4F more than it saved.
    #[cfg_attr(not(target_arch = "arm"), inline(always))]
    #[cfg_attr(target_arch = "arm", inline)]
    fn intersect_until(
        &self,
        ray: &Ray<R>,
        t_max: R,
        stop: &dyn Fn(usize) -> bool,
    ) -> Option<(Hit<R>, usize)> {
        #[cfg(feature = "bvh")]
        if let Some(bvh) = &self.bvh {
            return bvh.intersect_until(self.scene.objects, ray, t_max, stop);
        }
        let objects = self.scene.objects;
        let done = |best: Option<(Candidate<R>, usize)>| {
            best.and_then(|(c, i)| Some((objects[i].shape.complete(ray, c)?, i)))
        };
        let mut best: Option<(Candidate<R>, usize)> = None;
        let mut t_max = t_max;
        for (i, o) in objects.iter().enumerate() {
            if let Some(c) = o.shape.candidate(ray, t_max) {
                if stop(i) {
                    return done(Some((c, i)));
                }
                t_max = c.t();
                best = Some((c, i));
            }
        }
        done(best)
    }

    /// True when object `obj` blocks light wherever it is hit: its material (or both materials it
    /// selects between) has no dielectric lobe.
    // Inlined into the trace loop, except on ARMv6-M, whose flash cannot hold the copies (see
    // docs/embedded.md, "Changed in the fifth session of 2026-12-15").
    #[cfg_attr(
        not(all(target_arch = "arm", not(target_has_atomic = "32"))),
        inline(always)
    )]
    #[cfg_attr(all(target_arch = "arm", not(target_has_atomic = "32")), inline)]
    fn opaque(&self, obj: usize) -> bool {
        let materials = self.scene.materials;
        let m = &materials[self.scene.objects[obj].material as usize];
        match m.selection() {
            None => m.dielectric().is_none(),
            Some(sel) => sel
                .materials
                .iter()
                .all(|&j| materials[j as usize].dielectric().is_none()),
        }
    }

    /// Traces one primary ray and returns its radiance (finite, not negative).
    pub fn trace<O: PathObserver<R>>(&self, ray: Ray<R>, stats: &mut Stats, obs: &mut O) -> Rgb<R> {
        self.trace_with(ray, stats, obs, &mut TraceScratch::new(), ALL_OBJECTS)
    }

    /// [`Renderer::trace`] for the samples of a span, which share `scratch` (the shadow cache of the
    /// samples traced before it).
    #[inline]
    ///
    /// The primary ray is tested against the objects of `mask` only.
    pub(crate) fn trace_in_span(
        &self,
        ray: Ray<R>,
        stats: &mut Stats,
        scratch: &mut TraceScratch<R>,
        mask: ObjectMask,
    ) -> Rgb<R> {
        self.trace_with(ray, stats, &mut NoObserver, scratch, mask)
    }

    /// [`Renderer::trace`] with the scratch of the samples traced before it, the primary ray tested
    /// against the objects of `mask` only.
    #[inline(always)]
    fn trace_with<O: PathObserver<R>>(
        &self,
        ray: Ray<R>,
        stats: &mut Stats,
        obs: &mut O,
        scratch: &mut TraceScratch<R>,
        mask: ObjectMask,
    ) -> Rgb<R> {
        if self.refracts() {
            self.trace_stack(ray, stats, obs, scratch, mask)
        } else if cfg!(target_arch = "arm") || self.leave_clear != [0; 2] {
            // Two chains on the desktop: one that skips the tests of the objects rays leave, and one
            // for scenes where nothing can be skipped (BVH scenes), which then pay nothing for it
            // (balls2 1.7% fewer instructions than with the one chain). One on ARM: the Cortex-M0's
            // flash has no room for both, and on the Cortex-M4F two chains were measured slower on
            // the business card (1,598 -> 1,639 instructions a pixel) for 14 KB more flash. The ray
            // stack has one: splitting it was measured to help no scene by more than 0.7%, and to
            // cost the tinyraytracer scene 0.4%.
            self.trace_chain::<true>(ray, stats, scratch, mask)
        } else {
            self.trace_chain::<false>(ray, stats, scratch, mask)
        }
    }

    /// [`Renderer::trace_with`] on the ray stack, for scenes with refraction.
    fn trace_stack<O: PathObserver<R>>(
        &self,
        ray: Ray<R>,
        stats: &mut Stats,
        obs: &mut O,
        scratch: &mut TraceScratch<R>,
        mask: ObjectMask,
    ) -> Rgb<R> {
        let mut stack: RayStack<R, RAYS, MEDIA> = HVec::new();
        // Capacity is at least 1, so the primary ray always fits.
        let _ = stack.push(PendingRay {
            ray,
            beta: Rgb::WHITE,
            depth: 0,
            kind: RayKind::Primary,
            media: IorStack::new(),
            mask,
        });
        stats.max_ray_stack = stats.max_ray_stack.max(1);
        let mut radiance = Rgb::BLACK;
        let mut segments = 0u32;
        while let Some(p) = stack.pop() {
            if segments == MAX_RAYS_PER_PIXEL {
                stats.ray_limit_hits += 1;
                break;
            }
            segments += 1;
            match p.kind {
                RayKind::Primary => stats.primary_rays += 1,
                RayKind::Reflection => stats.reflection_rays += 1,
                RayKind::Refraction => stats.refraction_rays += 1,
            }
            radiance += self.trace_segment(p, &mut stack, stats, obs, scratch);
        }
        finish_sample(radiance, stats)
    }

    /// [`Renderer::trace_with`] for scenes without refraction, where a hit has at most one child (its
    /// mirror reflection): the path is a chain, followed in a loop without the ray stack, and no ray is
    /// inside a medium. The same arithmetic in the same order as the stack's trace (the same radiance bit
    /// for bit, the same [`Stats`]); there is nothing to tell a [`PathObserver`], which hears only of
    /// dielectric interfaces and absorbing segments.
    // Inlined into the span loops on the desktop: no call and frame per pixel (x86-64: the business card
    // 1.7% fewer instructions, with `intersect_until` inlined too); left to LLVM on ARM.
    //
    // `LEAVING`: whether rays leaving a surface skip the object they leave ([`Renderer::leave_clear`]);
    // without, the masks are constant and fold away.
    #[cfg_attr(not(target_arch = "arm"), inline(always))]
    fn trace_chain<const LEAVING: bool>(
        &self,
        ray: Ray<R>,
        stats: &mut Stats,
        scratch: &mut TraceScratch<R>,
        mask: ObjectMask,
    ) -> Rgb<R> {
        let scene = self.scene;
        let materials = scene.materials;
        let TraceScratch { occluders, shaded } = scratch;
        let media = IorStack::new();
        // One ray pending at a time, as on the stack.
        stats.max_ray_stack = stats.max_ray_stack.max(1);
        let mut ray = ray;
        let mut mask = mask;
        let mut beta = Rgb::WHITE;
        let mut depth = 0u8;
        let mut radiance = Rgb::BLACK;
        stats.primary_rays += 1;
        // At most `max_depth + 1 <= 256` segments: the ray limit cannot be reached.
        loop {
            let hit = self.intersect_masked(&ray, mask);
            let Some((h, obj)) = hit else {
                radiance += beta * self.escaped(&ray);
                break;
            };
            count_saturation(&h, stats);
            if beta.is_black() {
                break;
            }
            let (mat_index, is_shaded) = self.surface(obj, &h, shaded);
            let lobes = if is_shaded {
                shaded.lobes()
            } else {
                materials[mat_index as usize].lobes()
            };
            let Arrival { nf, c1, nsf, .. } = Arrival::at(&ray, &h);
            let leave_clear = if LEAVING { self.leave_clear } else { [0; 2] };
            let mut origins = Origins::new(&h, obj, leave_clear);
            let (lit, reflect_weight) = self.shade::<false>(
                lobes,
                &h,
                &ray,
                nsf,
                &media,
                stats,
                occluders,
                &mut origins,
                Rgb::BLACK,
            );
            radiance += lit * beta;
            if reflect_weight.is_black() {
                break;
            }
            // `push_child`'s tests, in its order.
            if depth >= scene.settings.max_depth {
                stats.pruned_depth += 1;
                break;
            }
            let next = beta * reflect_weight;
            if next.max_channel() * self.radiance_bound <= scene.settings.min_contribution {
                stats.pruned_contribution += 1;
                break;
            }
            (ray, mask) = mirror_ray(&ray, nf, nsf, c1, &mut origins);
            stats.leaving_tests_skipped += u64::from(mask != ALL_OBJECTS);
            beta = next;
            depth += 1;
            stats.reflection_rays += 1;
        }
        finish_sample(radiance, stats)
    }

    /// Follows one pending ray to the surface where it scatters (through any false interfaces), adds that
    /// surface's direct light and pushes its children; returns the radiance it adds.
    fn trace_segment<O: PathObserver<R>>(
        &self,
        p: PendingRay<R, MEDIA>,
        stack: &mut RayStack<R, RAYS, MEDIA>,
        stats: &mut Stats,
        obs: &mut O,
        scratch: &mut TraceScratch<R>,
    ) -> Rgb<R> {
        let scene = self.scene;
        let materials = scene.materials;
        let mut ray = p.ray;
        let mut mask = p.mask;
        if p.kind != RayKind::Primary {
            stats.leaving_tests_skipped += u64::from(mask != ALL_OBJECTS);
        }
        let mut media = p.media;
        let mut beta = p.beta;
        let mut crossings = 0u32;
        // The material of a textured hit is shaded in place, into `shaded` (no copy moves through the
        // stack).
        let TraceScratch { occluders, shaded } = scratch;
        loop {
            let hit = self.intersect_masked(&ray, mask);
            mask = ALL_OBJECTS;
            // Without refraction no path enters a medium.
            let current = if self.refracts() {
                media.current(materials)
            } else {
                None
            };
            if self.absorbs() {
                if let Some(m) = current {
                    if let Some((_, d)) = materials[m as usize].dielectric() {
                        let length = hit.map_or(R::INFINITY, |(h, _)| h.t);
                        let tr = beer_lambert(d.absorption, length);
                        obs.segment(length, current, tr);
                        beta *= tr;
                    }
                }
            }
            let Some((h, obj)) = hit else {
                return beta * self.escaped(&ray);
            };
            count_saturation(&h, stats);
            if beta.is_black() {
                return Rgb::BLACK;
            }
            let (mat_index, is_shaded) = self.surface(obj, &h, shaded);
            let mat = if is_shaded {
                &*shaded
            } else {
                &materials[mat_index as usize]
            };
            let lobes = mat.lobes();
            let Arrival {
                entering,
                nf,
                c1,
                nsf,
            } = Arrival::at(&ray, &h);

            // Dielectric interface: which media meet here?
            let mut refracted: Option<(Vec3<R>, R, IorStack<MEDIA>)> = None;
            let mut reflect_weight = Rgb::BLACK;
            let dielectric = if self.refracts() {
                mat.dielectric()
            } else {
                None
            };
            if let Some((weight, d)) = dielectric {
                let mut next = media;
                let cur_ior = |s: &IorStack<MEDIA>| {
                    s.current(materials)
                        .and_then(|m| materials[m as usize].dielectric())
                        .map_or(scene.outside_ior, |(_, d)| d.ior)
                };
                let (n1, n2, false_interface) = if entering {
                    let false_if = current
                        .is_some_and(|c| c != mat_index && priority(materials, c) > d.priority);
                    if next.push(mat_index).is_err() {
                        stats.ior_stack_overflows += 1;
                    }
                    (cur_ior(&media), d.ior, false_if)
                } else if next.remove(mat_index) {
                    (d.ior, cur_ior(&next), current != Some(mat_index))
                } else {
                    stats.unmatched_exits += 1;
                    (d.ior, cur_ior(&media), false)
                };
                stats.max_ior_stack = stats.max_ior_stack.max(next.len() as u32);
                if false_interface {
                    obs.interface(
                        p.kind,
                        &InterfaceEvent {
                            t: h.t,
                            n1,
                            n2,
                            reflectance: R::ZERO,
                            false_interface: true,
                            depth: p.depth,
                        },
                    );
                    stats.false_interfaces += 1;
                    crossings += 1;
                    if crossings > MAX_CROSSINGS {
                        stats.crossing_limit_hits += 1;
                        return Rgb::BLACK;
                    }
                    media = next;
                    ray = Ray::new(offset_ray_origin(h.p, h.p_error, h.n, ray.d), ray.d);
                    continue;
                }
                let interface = refract(ray.d, nf, c1, n1, n2, scene.settings.fresnel);
                let reflectance = match interface {
                    Interface::Refract { t, f, .. } => {
                        reflect_weight += Rgb::splat(weight * f);
                        refracted = Some((t, weight * (R::ONE - f), next));
                        f
                    }
                    Interface::TotalInternalReflection => {
                        stats.total_internal_reflections += 1;
                        reflect_weight += Rgb::splat(weight);
                        R::ONE
                    }
                };
                obs.interface(
                    p.kind,
                    &InterfaceEvent {
                        t: h.t,
                        n1,
                        n2,
                        reflectance,
                        false_interface: false,
                        depth: p.depth,
                    },
                );
            }

            let mut origins = Origins::new(&h, obj, self.leave_clear);
            let (radiance, reflect_weight) = self.shade::<true>(
                lobes,
                &h,
                &ray,
                nsf,
                &media,
                stats,
                occluders,
                &mut origins,
                reflect_weight,
            );
            let radiance = radiance * beta;

            // Children: refraction first so that the reflection is traced first (either order is correct).
            if let Some((dir, w, next)) = refracted {
                let (origin, mask) = origins.toward(dir);
                self.push_child(
                    stack,
                    stats,
                    p.depth,
                    PendingRay {
                        ray: Ray::new(origin, dir),
                        beta: beta * w,
                        depth: p.depth.saturating_add(1),
                        kind: RayKind::Refraction,
                        media: next,
                        mask,
                    },
                );
            }
            if !reflect_weight.is_black() {
                let (ray, mask) = mirror_ray(&ray, nf, nsf, c1, &mut origins);
                self.push_child(
                    stack,
                    stats,
                    p.depth,
                    PendingRay {
                        ray,
                        beta: beta * reflect_weight,
                        depth: p.depth.saturating_add(1),
                        kind: RayKind::Reflection,
                        media,
                        mask,
                    },
                );
            }
            return radiance;
        }
    }

    /// The radiance a ray that hits nothing brings back: the background and the sky in its direction.
    #[inline(always)]
    fn escaped(&self, ray: &Ray<R>) -> Rgb<R> {
        match &self.scene.sky {
            None => self.scene.background,
            Some(sky) => self.scene.background + sky.radiance(ray.d),
        }
    }

    /// The light a surface adds at hit `h` before the path throughput: ambient, and Lambert and highlight
    /// light from every unshadowed light ([`Renderer::direct_light`]); and `reflect_weight` (the
    /// reflected part of a dielectric, if any) with the weights of its mirror lobes added. `nsf` is the
    /// shading normal on the side the ray arrives from; `GLASS` is whether shadow rays may meet
    /// dielectrics (false only where the scene has none).
    // The hit's shading inputs and the path's state, as `direct_light` takes them.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn shade<const GLASS: bool>(
        &self,
        lobes: &Lobes<R>,
        h: &Hit<R>,
        ray: &Ray<R>,
        nsf: Vec3<R>,
        media: &IorStack<MEDIA>,
        stats: &mut Stats,
        occluders: &mut Occluders,
        origins: &mut Origins<'_, R>,
        reflect_weight: Rgb<R>,
    ) -> (Rgb<R>, Rgb<R>) {
        let mut radiance = Rgb::BLACK;
        if self.features.ambient {
            radiance = self.scene.ambient * lobes.ambient;
        }
        let reflect_weight = reflect_weight + lobes.mirror;
        if self.features.shadows && lobes.needs_lights {
            radiance +=
                self.direct_light::<GLASS>(lobes, h, ray, nsf, media, stats, occluders, origins);
        }
        (radiance, reflect_weight)
    }

    /// The material of object `obj` at hit `h`: its index (a selection resolved to the material selected
    /// there) and whether textures drive it; then `shaded` holds the material with their values applied
    /// there.
    #[inline(always)]
    fn surface(&self, obj: usize, h: &Hit<R>, shaded: &mut Material<R>) -> (u16, bool) {
        let index = self.scene.objects[obj].material;
        if !self.textured() {
            return (index, false);
        }
        // A plain material in a textured scene (the business card's spheres) needs no call.
        let m = &self.scene.materials[index as usize];
        if m.bindings().is_empty() && m.selection().is_none() {
            return (index, false);
        }
        self.textured_surface(obj, h, shaded)
    }

    /// [`Renderer::surface`] for scenes with textures, out of line so that untextured scenes do not carry
    /// it in the trace loop.
    #[inline(never)]
    fn textured_surface(&self, obj: usize, h: &Hit<R>, shaded: &mut Material<R>) -> (u16, bool) {
        let index = self.resolve(obj, h);
        let m = &self.scene.materials[index as usize];
        if m.bindings().is_empty() {
            return (index, false);
        }
        m.shade_into(shaded, |t| self.texture_value(t, obj, h));
        (index, true)
    }

    /// The index of the material of object `obj` at hit `h`: a selection resolved to the material selected
    /// there. Inlined into its two callers: left to LLVM it went out of line once unrelated code grew
    /// (tinyraytracer +1.5% instructions, with `shade_into`).
    #[inline(always)]
    fn resolve(&self, obj: usize, h: &Hit<R>) -> u16 {
        let materials = self.scene.materials;
        let index = self.scene.objects[obj].material;
        if !self.textured() {
            return index;
        }
        match materials[index as usize].selection() {
            Some(sel) => {
                let s = scalar(self.texture_value(sel.texture, obj, h));
                sel.materials[usize::from(!(s < R::HALF))]
            }
            None => index,
        }
    }

    /// The value of texture `t` at hit `h` on object `obj`.
    #[inline]
    fn texture_value(&self, t: u16, obj: usize, h: &Hit<R>) -> Rgb<R> {
        // `Texture::value`, with the image's `uv` from `surface_uv` and images only with their feature.
        match &self.scene.textures[t as usize] {
            Texture::Solid(s) => s.value(h.p),
            Texture::Image(i) if IMAGE_TEXTURES => i.value(self.surface_uv(obj, h)),
            // Refused by `Renderer::new` (`check_build`).
            Texture::Image(_) => Rgb::BLACK,
        }
    }

    /// The `uv` of a hit on object `obj`: from the triangle `uv` table when it has an entry for the object,
    /// else the shape's own ([`Shape::uv`]).
    #[inline]
    pub fn surface_uv(&self, obj: usize, h: &Hit<R>) -> (R, R) {
        let table = self.scene.triangle_uvs;
        let own = self.scene.objects[obj].shape.uv(h);
        if table.is_empty() {
            return own;
        }
        match table.binary_search_by_key(&(obj as u32), |t| t.object) {
            Ok(i) => table[i].at(own),
            Err(_) => own,
        }
    }

    #[inline]
    fn push_child(
        &self,
        stack: &mut RayStack<R, RAYS, MEDIA>,
        stats: &mut Stats,
        parent_depth: u8,
        child: PendingRay<R, MEDIA>,
    ) {
        // The parent's depth decides: at max_depth 255 a child's `depth + 1` would overflow u8 (it
        // saturates), and wrapping to 0, as release builds did, restarted the path without end.
        if parent_depth >= self.scene.settings.max_depth {
            stats.pruned_depth += 1;
            return;
        }
        if child.beta.max_channel() * self.radiance_bound <= self.scene.settings.min_contribution {
            stats.pruned_contribution += 1;
            return;
        }
        if stack.push(child).is_err() {
            stats.ray_stack_overflows += 1;
            return;
        }
        stats.max_ray_stack = stats.max_ray_stack.max(stack.len() as u32);
    }

    /// Lambert and highlight light from every unshadowed light, before the path throughput.
    ///
    /// Each light's unshadowed terms (the material's summed `kd colour` times `cos`, and the sum of
    /// `ks (R . V)^e` over its highlights; see [`Lobes`]) are formed first; the shadow ray can only scale
    /// them by a transmittance in `[0, 1]`, so where they are all 0
    /// (a highlight of a large exponent away from its peak underflows to exactly 0; a black lobe) the
    /// light cannot add anything and its shadow ray is skipped, counted in
    /// [`Stats::shadow_rays_skipped`]. The sum is then formed exactly as it would be without the test.
    // The hit's shading inputs and the path's state, all needed per light: a struct for them would be
    // built for this call alone.
    #[allow(clippy::too_many_arguments)]
    // Inlined into the trace loop, except on ARMv6-M, whose flash cannot hold the copies (see
    // docs/embedded.md, "Changed in the fifth session of 2026-12-15").
    #[cfg_attr(
        not(all(target_arch = "arm", not(target_has_atomic = "32"))),
        inline(always)
    )]
    #[cfg_attr(all(target_arch = "arm", not(target_has_atomic = "32")), inline)]
    fn direct_light<const GLASS: bool>(
        &self,
        lobes: &Lobes<R>,
        h: &Hit<R>,
        ray: &Ray<R>,
        nf: Vec3<R>,
        media: &IorStack<MEDIA>,
        stats: &mut Stats,
        occluders: &mut Occluders,
        origins: &mut Origins<'_, R>,
    ) -> Rgb<R> {
        let mut out = Rgb::BLACK;
        let wo = -ray.d;
        let highlights = &lobes.highlights[..usize::from(lobes.highlight_count)];
        for (index, light) in self.scene.lights.iter().enumerate() {
            let to_light = light.position - h.p;
            let dist = to_light.length();
            if !(dist > R::ZERO) {
                continue;
            }
            let l = to_light * dist.recip();
            let cos = nf.dot(l);
            if !(cos > R::ZERO) {
                continue;
            }
            let diffuse = lobes.diffuse * cos;
            let mut lit = !diffuse.is_black();
            let mut highlight = R::ZERO;
            if !highlights.is_empty() {
                let r = nf * (cos * R::TWO) - l;
                // At most 1 for unit vectors; clamped so that rounding cannot grow it through a large
                // exponent.
                let s = r.dot(wo).min(R::ONE);
                if s > R::ZERO {
                    for &(ks, exponent) in highlights {
                        highlight += ks * phong_power(s, exponent);
                    }
                    lit |= highlight > R::ZERO;
                }
            }
            if self.skip_dark_lights && (!lit || light.intensity.is_black()) {
                stats.shadow_rays_skipped += 1;
                continue;
            }
            let origin = origins.toward(l);
            let tr = if GLASS {
                self.shadow(origin, l, light.position, media, stats)
            } else {
                let last = occluders.last.get_mut(index);
                self.shadow_opaque(origin, l, light.position, stats, last)
            };
            if tr.is_black() {
                continue;
            }
            let cl = light.intensity * tr;
            out += cl * diffuse;
            if !highlights.is_empty() {
                out += cl * highlight;
            }
        }
        out
    }

    /// Transmittance from `origin` along the unit direction `dir` to a light at `target`: 0 through
    /// anything opaque; through dielectrics the product of their weights (once per medium entered) and
    /// Beer-Lambert over the distance inside. Shadow rays go straight: no refraction, no Fresnel, hence no
    /// caustics. For scenes with dielectrics; [`Renderer::shadow_opaque`] answers in scenes without.
    ///
    /// `dir` is the direction to the light from the hit point that `origin` was offset from (the shading
    /// computed it already): the offset is a few units in the last place, so the ray passes the light that
    /// close, and the distance to it is measured along `dir` from wherever the query stands.
    // Inlined into the trace loop, except on ARMv6-M, whose flash cannot hold the copies (see
    // docs/embedded.md, "Changed in the fifth session of 2026-12-15").
    #[cfg_attr(
        not(all(target_arch = "arm", not(target_has_atomic = "32"))),
        inline(always)
    )]
    #[cfg_attr(all(target_arch = "arm", not(target_has_atomic = "32")), inline)]
    fn shadow(
        &self,
        (origin, first): (Vec3<R>, ObjectMask),
        dir: Vec3<R>,
        target: Vec3<R>,
        media: &IorStack<MEDIA>,
        stats: &mut Stats,
    ) -> Rgb<R> {
        let materials = self.scene.materials;
        let mut o = origin;
        let mut mask = first;
        let mut media = *media;
        let mut tr = Rgb::WHITE;
        // One direction for the whole query, the remaining distance measured along it: a light lying on a
        // transparent surface is then reached, instead of being turned round towards after the crossing.
        for _ in 0..=MAX_CROSSINGS {
            let dist = (target - o).dot(dir);
            if !(dist > R::ZERO) {
                return tr;
            }
            let ray = Ray::new(o, dir);
            stats.shadow_rays += 1;
            // Any opaque occluder ends the query, whichever is nearest: only transparent surfaces need
            // to be met in order.
            let stop = |obj| self.opaque(obj);
            let hit = if mask == ALL_OBJECTS {
                self.intersect_until(&ray, dist, &stop)
            } else {
                stats.leaving_tests_skipped += 1;
                self.intersect_among(&ray, dist, mask, &stop)
            };
            mask = ALL_OBJECTS;
            if hit.is_some_and(|(_, obj)| self.opaque(obj)) {
                return Rgb::BLACK;
            }
            if self.absorbs() {
                if let Some(m) = media.current(materials) {
                    if let Some((_, d)) = materials[m as usize].dielectric() {
                        tr *= beer_lambert(d.absorption, hit.map_or(dist, |(h, _)| h.t));
                    }
                }
            }
            let Some((h, obj)) = hit else {
                return tr;
            };
            let mat_index = self.resolve(obj, &h);
            let mat = &materials[mat_index as usize];
            let weight = if !self.textured() || mat.bindings().is_empty() {
                mat.dielectric().map(|(w, _)| w)
            } else {
                mat.dielectric_weight_at(|t| self.texture_value(t, obj, &h))
            };
            let Some(weight) = weight else {
                return Rgb::BLACK;
            };
            if ray.d.dot(h.n) < R::ZERO {
                tr = tr * weight;
                let _ = media.push(mat_index);
            } else {
                media.remove(mat_index);
            }
            if tr.is_black() {
                return tr;
            }
            o = offset_ray_origin(h.p, h.p_error, h.n, ray.d);
        }
        stats.crossing_limit_hits += 1;
        Rgb::BLACK
    }

    /// [`Renderer::shadow`] in a scene without dielectrics, where every object blocks light: white unless
    /// something lies between `origin` and the light (the first occluder found ends the query). `last` is
    /// the light's entry in the shadow cache ([`Occluders`]), if it has one.
    #[inline(always)]
    fn shadow_opaque(
        &self,
        (origin, mask): (Vec3<R>, ObjectMask),
        dir: Vec3<R>,
        target: Vec3<R>,
        stats: &mut Stats,
        last: Option<&mut u32>,
    ) -> Rgb<R> {
        let dist = (target - origin).dot(dir);
        if !(dist > R::ZERO) {
            return Rgb::WHITE;
        }
        stats.shadow_rays += 1;
        stats.leaving_tests_skipped += u64::from(mask != ALL_OBJECTS);
        if self.occluded(&Ray::new(origin, dir), dist, last, mask) {
            Rgb::BLACK
        } else {
            Rgb::WHITE
        }
    }

    /// True if anything lies along `ray` before `t_max`; stops at the first hit found.
    #[inline]
    pub fn any_hit(&self, ray: &Ray<R>, t_max: R) -> bool {
        self.occluder(ray, t_max).is_some()
    }

    /// The index of an object along `ray` before `t_max`: the first one found.
    #[inline]
    fn occluder(&self, ray: &Ray<R>, t_max: R) -> Option<usize> {
        #[cfg(feature = "bvh")]
        if let Some(bvh) = &self.bvh {
            return bvh.occluder(self.scene.objects, ray, t_max);
        }
        self.scene
            .objects
            .iter()
            .position(|o| o.shape.candidate(ray, t_max).is_some())
    }

    /// Whether an object of `mask` (not [`ALL_OBJECTS`]; a flat list's) lies along `ray` before
    /// `t_max`.
    #[inline]
    fn occluded_among(&self, ray: &Ray<R>, t_max: R, mask: ObjectMask) -> bool {
        let objects = self.scene.objects;
        let mut rest = mask;
        while rest != 0 {
            let i = rest.trailing_zeros() as usize;
            rest &= rest - 1;
            let Some(o) = objects.get(i) else { break };
            if o.shape.candidate(ray, t_max).is_some() {
                return true;
            }
        }
        false
    }

    /// [`Renderer::any_hit`] among the objects of `mask` that tries the object in `last` first and
    /// remembers there the occluder it finds ([`Occluders`]).
    #[cfg_attr(not(target_arch = "arm"), inline(always))]
    #[cfg_attr(target_arch = "arm", inline)]
    fn occluded(&self, ray: &Ray<R>, t_max: R, last: Option<&mut u32>, mask: ObjectMask) -> bool {
        // Only a flat list has masks other than all objects.
        if mask != ALL_OBJECTS {
            return self.occluded_among(ray, t_max, mask);
        }
        // A flat list is searched in about the time the remembered object alone takes.
        let (Some(last), true) = (last, self.shadow_cache && self.uses_bvh()) else {
            return self.any_hit(ray, t_max);
        };
        if let Some(o) = self.scene.objects.get(*last as usize) {
            if o.shape.candidate(ray, t_max).is_some() {
                return true;
            }
        }
        match self.occluder(ray, t_max) {
            Some(i) => {
                *last = i as u32;
                true
            }
            None => false,
        }
    }
}

/// How a ray meets the surface at hit `h`: the side it arrives from and the normals on that side.
struct Arrival<R> {
    /// The ray arrives against the geometric normal (from outside a closed surface).
    entering: bool,
    /// Facing geometric normal: on the side the ray arrives from.
    nf: Vec3<R>,
    /// `-d . nf`, the cosine of incidence.
    c1: R,
    /// Shading normal on the same side (differs from `nf` only on smooth triangles).
    nsf: Vec3<R>,
}

impl<R: Real> Arrival<R> {
    #[inline(always)]
    fn at(ray: &Ray<R>, h: &Hit<R>) -> Self {
        let entering = ray.d.dot(h.n) < R::ZERO;
        let nf = if entering { h.n } else { -h.n };
        Self {
            entering,
            nf,
            c1: -ray.d.dot(nf),
            nsf: if entering { h.ns } else { -h.ns },
        }
    }
}

/// Counts a hit whose distance or point saturated the numeric type (fixed point only).
#[inline(always)]
fn count_saturation<R: Real>(h: &Hit<R>, stats: &mut Stats) {
    if h.t.is_saturated() || h.p.x.is_saturated() || h.p.y.is_saturated() || h.p.z.is_saturated() {
        stats.saturations += 1;
    }
}

/// A sample's radiance as the trace returns it: counted if saturated, and black (counted) if not finite.
#[inline(always)]
fn finish_sample<R: Real>(radiance: Rgb<R>, stats: &mut Stats) -> Rgb<R> {
    if radiance.r.is_saturated() || radiance.g.is_saturated() || radiance.b.is_saturated() {
        stats.saturations += 1;
    }
    if radiance.is_finite() {
        radiance
    } else {
        stats.non_finite_samples += 1;
        Rgb::BLACK
    }
}

/// The origins of the rays that leave one hit, off its surface ([`offset_ray_origin`]): one per side of
/// the surface, formed when a ray first leaves to that side and reused by the rest (a shadow ray and the
/// mirror reflection usually leave to the same side). The same origins as forming each ray's own. With
/// each, the objects a ray leaving to that side is tested against: all but the hit's own object where
/// the ray cannot meet it again ([`Shape::leaves_clear`]).
struct Origins<'h, R> {
    h: &'h Hit<R>,
    /// Towards the geometric normal, and against it.
    sides: [Option<Vec3<R>>; 2],
    /// Per side, the objects a ray leaving to it is tested against.
    masks: [ObjectMask; 2],
}

impl<'h, R: Real> Origins<'h, R> {
    /// The origins of hit `h` on object `obj`; `leave_clear` as [`Renderer::leave_clear`].
    #[inline(always)]
    fn new(h: &'h Hit<R>, obj: usize, leave_clear: [ObjectMask; 2]) -> Self {
        // An object beyond the masks' bits is in a BVH scene, whose `leave_clear` is empty: whatever
        // bit the shift gives it, nothing is left out.
        let bit = 1u32.wrapping_shl(obj as u32);
        Self {
            h,
            sides: [None; 2],
            masks: [!(leave_clear[0] & bit), !(leave_clear[1] & bit)],
        }
    }

    /// The origin for a ray leaving along `w`, and the objects it is to be tested against. Out of line
    /// on the Cortex-M0, whose flash is the tighter budget (three call sites per numeric type).
    #[cfg_attr(
        not(all(target_arch = "arm", not(target_has_atomic = "32"))),
        inline(always)
    )]
    #[cfg_attr(all(target_arch = "arm", not(target_has_atomic = "32")), inline(never))]
    fn toward(&mut self, w: Vec3<R>) -> (Vec3<R>, ObjectMask) {
        let h = self.h;
        let wn = w.dot(h.n);
        let back = wn < R::ZERO;
        let origin = *self.sides[back as usize]
            .get_or_insert_with(|| offset_ray_origin_to(h.p, h.p_error, h.n, back));
        // A ray in the tangent plane is tested against everything, and so is every ray from a hit
        // without a normal (a sphere's hit whose point rounding has moved to the centre, where it
        // cannot be put back on the surface: the offset along a zero normal leaves the origin inside).
        let mask = if wn != R::ZERO {
            self.masks[back as usize]
        } else {
            ALL_OBJECTS
        };
        (origin, mask)
    }
}

/// The mirror reflection of `ray` at the hit of `origins`, from an origin offset off the surface: about the shading
/// normal `nsf`; where that would send the ray into the surface (smooth normals at grazing angles), the
/// part below the geometric tangent plane is folded back above it, so the direction stays continuous
/// across the switch and neighbouring facets agree. `nf` is the geometric normal on the side the ray
/// arrives from and `c1 = -d . nf`. With it, the objects it is to be tested against
/// ([`Origins::toward`]).
#[inline(always)]
fn mirror_ray<R: Real>(
    ray: &Ray<R>,
    nf: Vec3<R>,
    nsf: Vec3<R>,
    c1: R,
    origins: &mut Origins<'_, R>,
) -> (Ray<R>, ObjectMask) {
    let cs = -ray.d.dot(nsf);
    let smooth = reflect(ray.d, nsf, cs);
    let below = smooth.dot(nf);
    let dir = if below > R::ZERO {
        smooth
    } else {
        (smooth - nf * (below * R::TWO))
            .try_normalize()
            .unwrap_or_else(|| reflect(ray.d, nf, c1))
    };
    let (origin, mask) = origins.toward(dir);
    (Ray::new(origin, dir), mask)
}

/// `s^e` for a Phong exponent: whole exponents up to 65535 (the usual case) by repeated squaring, which
/// is faster than `powf` and, in fixed point, more accurate; others through `powf`.
#[inline]
fn phong_power<R: Real>(s: R, e: R) -> R {
    // A whole `e` in `0..=65535` exactly when its floor is in that range and converts back to `e`
    // (exactly, for every type: fixed point's floor is at most 32767); no `f64` on the way, which the
    // Cortex-M4F's single-precision FPU does in software.
    let n = e.floor_i64();
    if (0..=65535).contains(&n) && R::from_u32(n as u32) == e {
        powi(s, n as u32)
    } else {
        fractional_power(s, e)
    }
}

/// `s^e` through `powf`, out of line: inlined, LLVM began libm's `powf` (its logarithm's table look-up)
/// before the test for a whole exponent, on every highlight, about 190 instructions a pixel of the
/// business card on the Cortex-M4F, whose exponent is whole.
#[cold]
#[inline(never)]
fn fractional_power<R: Real>(s: R, e: R) -> R {
    s.powf(e)
}

/// Why [`Renderer::render`] stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RenderError<E> {
    /// The scene cannot produce rays for this image.
    Scene(SceneError),
    /// The span buffer has no room.
    EmptyBuffer,
    /// The buffer cannot hold the sampler's scratch and a span of one pixel.
    BufferTooSmall {
        /// Pixels it must hold.
        needed: usize,
    },
    /// The sink failed.
    Sink(E),
}

impl<E: core::fmt::Display> core::fmt::Display for RenderError<E> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            RenderError::Scene(e) => write!(f, "{e}"),
            RenderError::EmptyBuffer => f.write_str("span buffer is empty"),
            RenderError::BufferTooSmall { needed } => {
                write!(f, "the buffer must hold at least {needed} pixels")
            }
            RenderError::Sink(e) => write!(f, "output: {e}"),
        }
    }
}

impl<E: core::fmt::Debug + core::fmt::Display> core::error::Error for RenderError<E> {}

/// Refuses a scene that needs a feature this build leaves out.
fn check_build<R: Real>(scene: &Scene<'_, R>) -> Result<(), SceneError> {
    for (i, m) in scene.materials.iter().enumerate() {
        let disabled = |feature| SceneError::Disabled {
            feature,
            material: i,
        };
        if !DIELECTRICS && m.dielectric().is_some() {
            return Err(disabled(BuildFeature::Dielectrics));
        }
        let select = m.selection().map(|s| s.texture);
        if !TEXTURES && (select.is_some() || !m.bindings().is_empty()) {
            return Err(disabled(BuildFeature::Textures));
        }
        let image = |t: u16| matches!(scene.textures.get(t as usize), Some(Texture::Image(_)));
        let mut used = m.bindings().iter().map(|b| b.texture).chain(select);
        if !IMAGE_TEXTURES && used.any(image) {
            return Err(disabled(BuildFeature::ImageTextures));
        }
    }
    Ok(())
}

/// Checks the materials' texture and material references and the triangle `uv` table.
fn check_textures<R: Real>(scene: &Scene<'_, R>) -> Result<(), SceneError> {
    let n_tex = scene.textures.len();
    for (i, m) in scene.materials.iter().enumerate() {
        let missing = |texture: u16| SceneError::MissingTexture {
            material: i,
            texture,
        };
        for b in m.bindings() {
            if b.texture as usize >= n_tex {
                return Err(missing(b.texture));
            }
        }
        if let Some(sel) = m.selection() {
            if sel.texture as usize >= n_tex {
                return Err(missing(sel.texture));
            }
            let plain = |j: u16| {
                scene
                    .materials
                    .get(j as usize)
                    .is_some_and(|m| m.selection().is_none())
            };
            if !sel.materials.iter().all(|&j| plain(j)) {
                return Err(SceneError::BadSelect(i));
            }
        }
    }
    let mut last: Option<u32> = None;
    for (i, t) in scene.triangle_uvs.iter().enumerate() {
        let triangle = scene
            .objects
            .get(t.object as usize)
            .is_some_and(|o| matches!(o.shape, Shape::Triangle(_) | Shape::SmoothTriangle(_)));
        let finite = t.uv.iter().all(|(u, v)| u.is_finite() && v.is_finite());
        if !triangle || !finite || last.is_some_and(|l| l >= t.object) {
            return Err(SceneError::BadTriangleUv(i));
        }
        last = Some(t.object);
    }
    Ok(())
}

/// Finds the features a scene uses and a bound on the radiance a ray can carry back:
/// `D (1 + W + ... + W^max_depth)` with `D` the largest direct term (background, or ambient plus all lights
/// at full strength on the brightest material) and `W` the largest total weight of a material's children.
fn analyse<R: Real>(scene: &Scene<'_, R>) -> (Features, R) {
    let mut f = Features::default();
    // A shadow ray is scaled by the weight of each dielectric it enters, at most `MAX_CROSSINGS + 1` of
    // them: with weights above 1 (unphysical, but not refused) the light reaching a point can exceed its
    // intensity by up to `max(1, weight)^(MAX_CROSSINGS + 1)`.
    let max_dielectric = scene
        .materials
        .iter()
        .filter_map(|m| m.dielectric().map(|(w, _)| w))
        .fold(R::ONE, R::max);
    let mut shadow_gain = R::ONE;
    if max_dielectric > R::ONE {
        for _ in 0..=MAX_CROSSINGS {
            shadow_gain *= max_dielectric;
        }
        if !shadow_gain.is_finite() || shadow_gain.is_saturated() {
            shadow_gain = R::INFINITY;
        }
    }
    let mut light_sum = R::ZERO;
    for l in scene.lights {
        light_sum += l.intensity.max_channel();
    }
    let ambient = scene.ambient.max_channel();
    let mut direct = scene.background.max_channel() + scene.sky.map_or(R::ZERO, |s| s.bound());
    let mut child = R::ZERO;
    let mut media = 0usize;
    let mut first_priority: Option<u8> = None;
    for m in scene.materials {
        let mut d = R::ZERO;
        let mut w = R::ZERO;
        if !m.bindings().is_empty() || m.selection().is_some() {
            f.textures = true;
        }
        for (k, c) in m.components().iter().enumerate() {
            // A colour texture scales the colour by up to its bound; weight textures only lower weights.
            let tex = m
                .bindings()
                .iter()
                .filter(|b| b.component as usize == k && b.target == TextureTarget::Color)
                .fold(R::ONE, |s, b| {
                    s * scene.textures[b.texture as usize].bound()
                });
            match c.lobe {
                Lobe::Lambert { color, ka } => {
                    let col = color.max_channel() * tex;
                    d += ambient * ka * col + light_sum * c.weight * col;
                    if ka > R::ZERO && ambient > R::ZERO {
                        f.ambient = true;
                    }
                    if !scene.lights.is_empty() && c.weight > R::ZERO {
                        f.shadows = true;
                    }
                }
                Lobe::Highlight { .. } => {
                    d += light_sum * c.weight;
                    f.highlights = true;
                    if !scene.lights.is_empty() && c.weight > R::ZERO {
                        f.shadows = true;
                    }
                }
                Lobe::Mirror { color } => {
                    w += color.max_channel() * tex * c.weight;
                    f.mirrors = true;
                }
                Lobe::Dielectric(di) => {
                    w += c.weight;
                    f.refraction = true;
                    media += 1;
                    if di.absorption.r < R::ONE
                        || di.absorption.g < R::ONE
                        || di.absorption.b < R::ONE
                    {
                        f.absorption = true;
                    }
                    match first_priority {
                        None => first_priority = Some(di.priority),
                        Some(p) if p != di.priority => f.priorities = true,
                        _ => {}
                    }
                }
            }
        }
        direct = direct.max(d);
        child = child.max(w);
    }
    f.nested_media = media > 1;
    // The shadow gain over-estimates the ambient and background terms too; it is 1 unless a dielectric's
    // weight exceeds 1.
    if shadow_gain > R::ONE && direct > R::ZERO {
        direct *= shadow_gain;
    }
    // Geometric series, evaluated by repeated multiply-add so that W >= 1 stays finite for finite depth.
    let mut bound = R::ZERO;
    for _ in 0..=scene.settings.max_depth {
        bound = direct + child * bound;
        if !bound.is_finite() {
            bound = R::INFINITY;
            break;
        }
    }
    (f, bound)
}

// Written in `f64` and fixed point beside `f32`: left out of builds without either.
#[cfg(all(test, feature = "f64", feature = "fixed"))]
mod tests {
    use super::*;

    /// `phong_power` takes repeated squaring for exactly the exponents the `f64` route it replaced did
    /// (`to_f64` in `0..=65535` and equal to its floor), with the same power, in every type.
    #[test]
    fn phong_power_takes_the_whole_exponents_the_f64_route_took() {
        fn check<R: Real + core::fmt::Debug>(s: R, e: R) {
            let ef = e.to_f64();
            let old = if (0.0..=65535.0).contains(&ef) && ef == e.floor().to_f64() {
                powi(s, ef as u32)
            } else {
                s.powf(e)
            };
            let new = phong_power(s, e);
            assert!(
                new == old || (new.to_f64().is_nan() && old.to_f64().is_nan()),
                "{s:?}^{e:?}: {new:?}, was {old:?}"
            );
        }
        fn all<R: Real + core::fmt::Debug>() {
            for e in [
                0.0, 0.5, 1.0, 2.0, 3.0, 7.5, 50.0, 1425.0, 32767.0, 65534.0, 65535.0, 65535.5,
                65536.0, 70000.0, 1e9, 1e30,
            ] {
                if !R::representable(e) {
                    continue;
                }
                let e = R::from_f64(e);
                for s in [0.25, 0.5, 0.999, 1.0] {
                    for e in [e, e.next_up(), e.next_down()] {
                        check(R::from_f64(s), e);
                    }
                }
            }
        }
        all::<f32>();
        #[cfg(feature = "f64")]
        all::<f64>();
        #[cfg(feature = "fixed")]
        all::<crate::Fixed>();
        check(0.5f32, f32::NAN);
    }

    /// The origins a hit shares between its rays are each ray's own [`offset_ray_origin`], whichever side
    /// and in whichever order the rays leave (seeded; a failure prints its seed), directions in the
    /// tangent plane (`w . n = 0`, either sign of zero) included.
    #[test]
    fn shared_origins_are_each_rays_own() {
        fn all<R: Real + core::fmt::Debug>(seed: u64) {
            let mut rng = crate::test_rng::Rng(seed);
            for case in 0..2000 {
                let Some(n) = rng.point::<R>([0.0; 3], 1.0).try_normalize() else {
                    continue;
                };
                let h = Hit {
                    t: R::ONE,
                    p: rng.point([0.0; 3], 50.0),
                    n,
                    ns: n,
                    uv: (R::ZERO, R::ZERO),
                    p_error: rng.point::<R>([0.0; 3], 1e-3).abs(),
                };
                let mut origins = Origins::new(&h, 0, [0; 2]);
                for ray in 0..6 {
                    let w = match ray {
                        4 => Vec3::new(n.y, -n.x, R::ZERO),
                        5 => -Vec3::new(n.y, -n.x, R::ZERO),
                        _ => rng.point([0.0; 3], 1.0),
                    };
                    assert_eq!(
                        origins.toward(w).0,
                        offset_ray_origin(h.p, h.p_error, h.n, w),
                        "seed {seed}, case {case}, ray {ray} ({}): w {w:?}, hit {h:?}",
                        R::NAME
                    );
                }
            }
        }
        let seed = 0x5eed_0001_u64;
        all::<f32>(seed);
        #[cfg(feature = "f64")]
        all::<f64>(seed);
        #[cfg(feature = "fixed")]
        all::<crate::Fixed>(seed);
    }

    /// A ray leaving a hit skips the hit's object only to a side its object leaves clear, and never
    /// from a hit without a normal or along the tangent plane (found by the NFF fuzz suite: an `f32`
    /// ray from 4e18 away met a sphere of radius 0.5 at its centre, with a zero normal, and the ray
    /// leaving it must meet the sphere at 0.5).
    #[test]
    fn rays_skip_the_object_they_leave_only_off_a_normal() {
        let n = Vec3::new(0.0f32, 0.0, 1.0);
        let hit = |n| Hit {
            t: 1.0f32,
            p: Vec3::new(2.0, 3.0, 3.0),
            n,
            ns: n,
            uv: (0.0, 0.0),
            p_error: Vec3::splat(1e-7),
        };
        let (up, down) = (Vec3::new(0.6, 0.0, 0.8), Vec3::new(0.6, 0.0, -0.8));
        let h = hit(n);
        // Object 3 leaves the side along the normal clear, not the other.
        let mut o = Origins::new(&h, 3, [1 << 3, 0]);
        assert_eq!(o.toward(up).1, !(1 << 3));
        assert_eq!(o.toward(down).1, ALL_OBJECTS);
        assert_eq!(o.toward(Vec3::new(1.0, 0.0, 0.0)).1, ALL_OBJECTS);
        // Another object's bits change nothing.
        let mut o = Origins::new(&h, 2, [1 << 3, 1 << 3]);
        assert_eq!(o.toward(up).1, ALL_OBJECTS);
        // No normal: nothing skipped, to either side.
        let h = hit(Vec3::ZERO);
        let mut o = Origins::new(&h, 3, [1 << 3, 1 << 3]);
        assert_eq!(o.toward(up).1, ALL_OBJECTS);
        assert_eq!(o.toward(down).1, ALL_OBJECTS);
        // Beyond the masks' bits (a BVH scene's objects, with nothing left clear): all objects.
        let h = hit(n);
        let mut o = Origins::new(&h, 40, [0, 0]);
        assert_eq!(o.toward(up).1, ALL_OBJECTS);
    }
}
