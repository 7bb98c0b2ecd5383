//! The properties Snell is fuzzed for, shared by the cargo-fuzz targets (`fuzz_targets/`) and by the
//! workspace's bounded proptest suite (`tests/tests/fuzz_props.rs` compiles this file as a module), so that
//! stable `cargo test` checks on every change what the fuzzer checks at length:
//!
//! - [`snl_parse`]: any text gives a `.snl` scene or a located error, in `f32`, `f64` and `Fixed`; storage
//!   sized by `capacities` never runs out, and storage that is too small gives a located `TooMany`.
//! - [`nff_parse`]: the same for the NFF reader and `nff_capacities`.
//! - [`parse_render`]: the first byte chooses the format, the rest is the text; a scene that parses is
//!   rendered at 8x8 (depth at most [`MAX_RENDER_DEPTH`], through a BVH when it has more than
//!   `FLAT_LIST_MAX` objects) in `f32` with the default stacks and in `Fixed` with tiny ones: every pixel
//!   finite and not negative, no non-finite sample when the scene's radiance bound is finite, and the work
//!   within the documented per-pixel bound (`docs/reliability.md`); and its centre pixel is traced at the
//!   scene's own `max_depth`, which only `MAX_RAYS_PER_PIXEL` bounds.
//!
//! Every check panics with the input, so a crash found by the fuzzer explains itself.

use std::borrow::Cow;

use snell_core::{
    bvh, Bvh, BvhNode, Fixed, Image, Light, Material, Object, Real, Renderer, Rgb, Scene, Stats,
    TexelFormat, Texture, TriangleUv, Vec3, FLAT_LIST_MAX, MAX_CROSSINGS, MAX_RAYS_PER_PIXEL,
};
use snell_dsl::{
    capacities, image_files, nff_capacities, parse_nff, parse_scene, Capacities, ErrorKind,
    MaterialName, NamedImage, NffBuffers, NffCapacities, ParseError, SceneBuffers,
};

/// The texels every image a fuzzed scene names is given: 2x2 RGB888, red, green, blue and white, so
/// that image textures (bilinear and nearest, every wrap mode) are sampled like any other.
static TEXELS: [u8; 12] = [255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255];

/// Width and height of the images [`parse_render`] renders.
pub const RENDER_SIZE: u32 = 8;

/// [`parse_render`] renders with at most this `max_depth`, so that one input costs at most
/// `RENDER_SIZE^2 (2^(MAX_RENDER_DEPTH + 1) - 1)` ray segments.
pub const MAX_RENDER_DEPTH: u8 = 6;

/// The fuzzer's bytes as text: invalid UTF-8 becomes U+FFFD, so every input reaches the parser.
pub fn text(data: &[u8]) -> Cow<'_, str> {
    String::from_utf8_lossy(data)
}

/// Checks that `e` is located inside `src` (line, column and offset agree) and prints as
/// `FILE:LINE:COL: error: ...`, the source line and a caret: three lines.
///
/// # Panics
/// When it is not.
pub fn check_located(src: &str, e: &ParseError<'_>, file: &str) {
    assert!(
        e.offset <= src.len() && src.is_char_boundary(e.offset),
        "error offset outside the source: {e:?}\n{src:?}"
    );
    let line_start = src[..e.offset].rfind('\n').map_or(0, |n| n + 1);
    assert_eq!(
        e.line,
        src[..line_start].matches('\n').count() + 1,
        "line does not match the offset: {e:?}\n{src:?}"
    );
    let column = src[line_start..e.offset]
        .trim_start_matches('\u{feff}')
        .chars()
        .count()
        + 1;
    assert_eq!(
        e.column, column,
        "column does not match the offset: {e:?}\n{src:?}"
    );
    assert!(
        src[e.offset..].starts_with(e.found),
        "the token found is not at the offset: {e:?}\n{src:?}"
    );
    let report = e.report(file, src).to_string();
    let head = format!("{file}:{}:{}: error: ", e.line, e.column);
    assert!(report.starts_with(&head), "{report:?}");
    assert_eq!(report.lines().count(), 3, "{report:?}");
}

/// What a parse gave, in a form that does not borrow the storage.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Objects, materials, lights.
    pub counts: (usize, usize, usize),
    /// Image size.
    pub size: (u32, u32),
}

/// The counts and size of a parsed scene.
fn outcome<R>(s: &Scene<'_, R>, width: u32, height: u32) -> Outcome {
    Outcome {
        counts: (s.objects.len(), s.materials.len(), s.lights.len()),
        size: (width, height),
    }
}

/// Parses `src` as `.snl` in `R` into storage of `caps` and, on success, runs `f` on the scene after
/// checking it constructs a renderer and camera rays.
///
/// # Errors
/// The parse error.
///
/// # Panics
/// When a parsed scene is refused by the core.
pub fn with_snl<R: Real, T>(
    src: &str,
    caps: Capacities,
    f: impl FnOnce(&Scene<'_, R>, u32, u32) -> T,
) -> Result<T, ParseError<'_>> {
    let mut o = vec![Object::<R>::default(); caps.objects];
    let mut m = vec![Material::<R>::default(); caps.materials];
    let mut l = vec![Light::<R>::default(); caps.lights];
    let mut n = vec![MaterialName::default(); caps.materials];
    let mut t = vec![Texture::<R>::default(); caps.textures];
    let mut tn = vec![MaterialName::default(); caps.textures];
    let mut uv = vec![TriangleUv::<R>::default(); caps.triangle_uvs];
    let image = Image::new(&TEXELS, 2, 2, TexelFormat::Rgb888).expect("a valid 2x2 image");
    let images: Vec<NamedImage<'_>> = image_files(src)
        .map(|name| NamedImage { name, image })
        .collect();
    let buffers = SceneBuffers::new(&mut o, &mut m, &mut l, &mut n)
        .with_textures(&mut t, &mut tn, &mut uv, &images);
    let p = parse_scene::<R>(src, buffers)?;
    check_scene(src, &p.scene, p.width, p.height);
    assert_eq!(p.material_names.len(), p.scene.materials.len(), "{src:?}");
    Ok(f(&p.scene, p.width, p.height))
}

/// Parses NFF `src` in `R` into storage of `caps` and, on success, runs `f` on the scene after checking
/// it constructs a renderer and camera rays.
///
/// # Errors
/// The parse error.
///
/// # Panics
/// When a parsed scene is refused by the core.
pub fn with_nff<R: Real, T>(
    src: &str,
    caps: NffCapacities,
    f: impl FnOnce(&Scene<'_, R>, u32, u32) -> T,
) -> Result<T, ParseError<'_>> {
    let mut o = vec![Object::<R>::default(); caps.objects];
    let mut m = vec![Material::<R>::default(); caps.materials];
    let mut l = vec![Light::<R>::default(); caps.lights];
    let mut prims = vec![0u32; caps.objects];
    let mut vs = vec![Vec3::<R>::ZERO; caps.max_polygon_vertices];
    let mut ns = vec![Vec3::<R>::ZERO; caps.max_polygon_vertices];
    let mut is = vec![0u32; caps.max_polygon_vertices];
    let buffers = NffBuffers::new(
        &mut o, &mut m, &mut l, &mut prims, &mut vs, &mut ns, &mut is,
    );
    let p = parse_nff::<R>(src, buffers)?;
    check_scene(src, &p.scene, p.width, p.height);
    assert_eq!(p.primitive_of.len(), p.scene.objects.len(), "{src:?}");
    assert!(
        p.primitive_of.windows(2).all(|w| w[0] <= w[1])
            && p.primitive_of.iter().all(|&i| (i as usize) < p.primitives)
            && p.skipped <= p.primitives,
        "{src:?}"
    );
    Ok(f(&p.scene, p.width, p.height))
}

/// A parsed scene must be accepted by the core as it is: renderer, camera rays, every shape within the
/// numeric type's working range.
fn check_scene<R: Real>(src: &str, scene: &Scene<'_, R>, width: u32, height: u32) {
    let renderer: Renderer<R> = Renderer::new(scene).unwrap_or_else(|e| {
        panic!(
            "a parsed scene does not construct a renderer ({}): {e}\n{src:?}",
            R::NAME
        )
    });
    renderer.camera_rays(width, height).unwrap_or_else(|e| {
        panic!(
            "a parsed scene has no camera rays ({}): {e}\n{src:?}",
            R::NAME
        )
    });
    for (i, o) in scene.objects.iter().enumerate() {
        if let Err(e) = snell_core::check_limits(&o.shape) {
            panic!("object {i} of a parsed scene is outside the working range: {e}\n{src:?}");
        }
    }
}

/// Storage sized by `capacities` must not overflow; every error is located.
fn check_sized<T>(src: &str, file: &str, r: Result<T, ParseError<'_>>) -> Option<T> {
    match r {
        Ok(t) => Some(t),
        Err(e) => {
            assert!(
                !matches!(e.kind, ErrorKind::TooMany { .. }),
                "storage sized by the capacities scan overflowed: {e}\n{src:?}"
            );
            check_located(src, &e, file);
            None
        }
    }
}

/// Storage too small: any located error will do (`TooMany` included), never a panic.
fn check_small<T>(src: &str, file: &str, r: Result<T, ParseError<'_>>) {
    if let Err(e) = r {
        check_located(src, &e, file);
    }
}

/// The `.snl` property on one text.
///
/// # Panics
/// When the property fails.
pub fn snl_text(src: &str) {
    let caps = capacities(src);
    let f32s = check_sized(src, "f.snl", with_snl::<f32, _>(src, caps, outcome));
    let f64s = check_sized(src, "f.snl", with_snl::<f64, _>(src, caps, outcome));
    let fixed = check_sized(src, "f.snl", with_snl::<Fixed, _>(src, caps, outcome));
    for s in [&f32s, &f64s, &fixed].into_iter().flatten() {
        let (o, m, l) = s.counts;
        assert!(
            o <= caps.objects && m <= caps.materials && l <= caps.lights,
            "{caps:?} {s:?}\n{src:?}"
        );
    }
    let small = Capacities {
        objects: caps.objects.min(1),
        materials: caps.materials.min(1),
        lights: 0,
        textures: caps.textures.min(1),
        triangle_uvs: caps.triangle_uvs.min(1),
    };
    check_small(src, "f.snl", with_snl::<f32, _>(src, small, |_, _, _| ()));
}

/// The fuzz target `snl_parse`.
pub fn snl_parse(data: &[u8]) {
    snl_text(&text(data));
}

/// The NFF property on one text.
///
/// # Panics
/// When the property fails.
pub fn nff_text(src: &str) {
    let caps = nff_capacities(src);
    let f32s = check_sized(src, "f.nff", with_nff::<f32, _>(src, caps, outcome));
    let f64s = check_sized(src, "f.nff", with_nff::<f64, _>(src, caps, outcome));
    let fixed = check_sized(src, "f.nff", with_nff::<Fixed, _>(src, caps, outcome));
    for s in [&f32s, &f64s, &fixed].into_iter().flatten() {
        let (o, m, l) = s.counts;
        assert!(
            o <= caps.objects && m <= caps.materials && l <= caps.lights,
            "{caps:?}\n{src:?}"
        );
    }
    let small = NffCapacities {
        objects: caps.objects.min(1),
        materials: caps.materials.min(1),
        lights: 0,
        max_polygon_vertices: caps.max_polygon_vertices.min(3),
    };
    check_small(src, "f.nff", with_nff::<f32, _>(src, small, |_, _, _| ()));
}

/// The fuzz target `nff_parse`.
pub fn nff_parse(data: &[u8]) {
    nff_text(&text(data));
}

/// The most ray segments (primary, reflection, refraction) one pixel may take at maximum depth `d`:
/// `min(2^(d + 1) - 1, MAX_RAYS_PER_PIXEL)`.
pub fn segments_bound(max_depth: u8) -> u64 {
    let tree = if max_depth >= 63 {
        u64::MAX
    } else {
        (1u64 << (max_depth as u32 + 1)) - 1
    };
    tree.min(MAX_RAYS_PER_PIXEL as u64)
}

/// The most work one pixel may take (see `docs/reliability.md`): at most [`segments_bound`] ray segments,
/// each meeting at most `MAX_CROSSINGS + 1` surfaces and casting at most `MAX_CROSSINGS + 1` shadow
/// queries per light; a ray stack at most `max_depth + 1` deep.
///
/// # Panics
/// When the statistics show more.
pub fn check_work_bound(stats: &Stats, max_depth: u8, lights: usize, what: &str) {
    let segments = stats.primary_rays + stats.reflection_rays + stats.refraction_rays;
    let per_pixel = segments_bound(max_depth);
    assert!(
        segments <= stats.pixels * per_pixel,
        "{segments} segments for {} pixels at depth {max_depth}: {what}",
        stats.pixels
    );
    assert!(
        stats.shadow_rays <= segments * lights as u64 * (MAX_CROSSINGS as u64 + 1),
        "{} shadow queries for {segments} segments and {lights} lights: {what}",
        stats.shadow_rays
    );
    assert!(
        stats.max_ray_stack as u64 <= max_depth as u64 + 1,
        "ray stack deeper than max_depth + 1: {stats:?}: {what}"
    );
}

/// Renders `scene` (depth capped at [`MAX_RENDER_DEPTH`]) at [`RENDER_SIZE`] with stacks of `RAYS` and
/// `MEDIA` entries, through a BVH when it has more than `FLAT_LIST_MAX` objects, and checks the pixels
/// and the work done, and that culling primary rays and leaving out the object a ray leaves change
/// neither; a scene without refraction (traced as a chain) is rendered again with the scene
/// analysis off (on the ray stack), which must give the pixels and counters of the chain without the
/// shadow cache. Returns the pixels and the statistics.
///
/// # Panics
/// When a pixel is not finite or negative, when a scene of finite radiance bound yields a non-finite
/// sample, when the work exceeds the bound, or when the chain and the stack disagree.
pub fn render_checked<R: Real, const RAYS: usize, const MEDIA: usize>(
    scene: &Scene<'_, R>,
    what: &str,
) -> (Vec<Rgb<R>>, Stats) {
    let mut scene = *scene;
    scene.settings.max_depth = scene.settings.max_depth.min(MAX_RENDER_DEPTH);
    let (n, i) = bvh::storage_for(scene.objects.len());
    let mut nodes = vec![BvhNode::<R>::default(); n];
    let mut indices = vec![0u32; i];
    let bvh = Bvh::build(scene.objects, &mut nodes, &mut indices)
        .unwrap_or_else(|e| panic!("BVH build with storage_for: {e}: {what}"));
    let renderer = Renderer::<R, RAYS, MEDIA>::with_bvh(&scene, bvh)
        .unwrap_or_else(|e| panic!("renderer ({}): {e}: {what}", R::NAME));
    assert_eq!(renderer.uses_bvh(), scene.objects.len() > FLAT_LIST_MAX);
    let rays = renderer
        .camera_rays(RENDER_SIZE, RENDER_SIZE)
        .unwrap_or_else(|e| panic!("camera rays ({}): {e}: {what}", R::NAME));
    let render = |r: &Renderer<'_, '_, R, RAYS, MEDIA>| {
        let mut stats = Stats::default();
        let mut pixels = vec![Rgb::<R>::BLACK; (RENDER_SIZE * RENDER_SIZE) as usize];
        for (y, row) in pixels.chunks_mut(RENDER_SIZE as usize).enumerate() {
            r.render_span(&rays, 0, y as u32, row, &mut stats);
        }
        (pixels, stats)
    };
    let (pixels, stats) = render(&renderer);
    // Primary rays tested against every object: the same pixels and counts, but for the tests culled.
    let mut every = renderer;
    every.set_primary_culling(false);
    let (pe, se) = render(&every);
    assert!(
        pe == pixels,
        "culling primary rays changed the pixels ({}): {what}",
        R::NAME
    );
    assert_eq!(
        Stats {
            primary_tests_culled: 0,
            ..stats
        },
        se,
        "culling primary rays changed the counts ({}): {what}",
        R::NAME
    );
    // Rays leaving a surface tested against the object they leave: in fixed point, whose working range
    // bounds every coordinate, the same pixels and counts, but for the tests left out. Floats have no
    // such range, and an object's own test then meets it again (a plane hit 10^9 from where it is
    // anchored, in `f32`, is met again 1,700 units on: self-intersection, where the rounding of the
    // plane test outgrows the origin's offset), a hit the skip leaves out; so floats are
    // compared on the example scenes (`tests/tests/scene_analysis.rs`), not here.
    let mut leaving = renderer;
    leaving.set_leaving_skips(false);
    let (pl, sl) = render(&leaving);
    if R::LIMITS.is_none() {
        let ok = pl.iter().all(|p| p.is_finite());
        assert!(
            ok,
            "a pixel without leaving skips is not finite ({}): {what}",
            R::NAME
        );
    } else {
        assert!(
            pl == pixels,
            "leaving out the object a ray leaves changed the pixels ({}): {what}",
            R::NAME
        );
        assert_eq!(
            Stats {
                leaving_tests_skipped: 0,
                ..stats
            },
            sl,
            "leaving out the object a ray leaves changed the counts ({}): {what}",
            R::NAME
        );
    }
    if !renderer.features().refraction {
        // Traced as a chain; the trace that assumes every feature takes the ray stack, and must
        // compute the same pixels and count the same work. The stack's shadow queries never consult the
        // shadow cache, so the chain is compared without it (see `Renderer::set_shadow_cache` for where
        // the cache can change a pixel).
        let mut chain = renderer;
        chain.set_shadow_cache(false);
        let (pc, sc) = render(&chain);
        let mut all = renderer;
        all.set_scene_analysis(false);
        let (p, s) = render(&all);
        assert!(
            p == pc,
            "the chain's pixels differ from the stack's ({}): {what}",
            R::NAME
        );
        assert_eq!(
            s,
            sc,
            "the chain's counts differ from the stack's ({}): {what}",
            R::NAME
        );
    }
    for (k, p) in pixels.iter().enumerate() {
        let ok = p.is_finite() && p.r >= R::ZERO && p.g >= R::ZERO && p.b >= R::ZERO;
        assert!(ok, "pixel {k} is {p:?} ({}): {what}", R::NAME);
    }
    if renderer.radiance_bound().is_finite() {
        assert_eq!(
            stats.non_finite_samples,
            0,
            "non-finite samples under a finite radiance bound {:?} ({}): {what}",
            renderer.radiance_bound(),
            R::NAME
        );
    }
    assert_eq!(stats.pixels, (RENDER_SIZE * RENDER_SIZE) as u64);
    check_work_bound(
        &stats,
        scene.settings.max_depth,
        scene.lights.len(),
        &format!("{} {what}", R::NAME),
    );
    (pixels, stats)
}

/// Traces the centre pixel of `scene` at its own `max_depth` (up to 255), which nothing but
/// `MAX_RAYS_PER_PIXEL` bounds, and checks the pixel and the work as [`render_checked`] does.
///
/// # Panics
/// As [`render_checked`].
pub fn full_depth_pixel<R: Real, const RAYS: usize, const MEDIA: usize>(
    scene: &Scene<'_, R>,
    what: &str,
) -> Stats {
    let (n, i) = bvh::storage_for(scene.objects.len());
    let mut nodes = vec![BvhNode::<R>::default(); n];
    let mut indices = vec![0u32; i];
    let bvh = Bvh::build(scene.objects, &mut nodes, &mut indices)
        .unwrap_or_else(|e| panic!("BVH build with storage_for: {e}: {what}"));
    let renderer = Renderer::<R, RAYS, MEDIA>::with_bvh(scene, bvh)
        .unwrap_or_else(|e| panic!("renderer ({}): {e}: {what}", R::NAME));
    let rays = renderer
        .camera_rays(RENDER_SIZE, RENDER_SIZE)
        .unwrap_or_else(|e| panic!("camera rays ({}): {e}: {what}", R::NAME));
    let mut stats = Stats::default();
    let mut px = [Rgb::<R>::BLACK];
    renderer.render_span(&rays, RENDER_SIZE / 2, RENDER_SIZE / 2, &mut px, &mut stats);
    let p = px[0];
    let ok = p.is_finite() && p.r >= R::ZERO && p.g >= R::ZERO && p.b >= R::ZERO;
    assert!(
        ok,
        "centre pixel at full depth is {p:?} ({}): {what}",
        R::NAME
    );
    check_work_bound(
        &stats,
        scene.settings.max_depth,
        scene.lights.len(),
        &format!("{} full depth {what}", R::NAME),
    );
    stats
}

/// Parses `src` (NFF when `nff`, else `.snl`) in `R` with storage from the capacities scan, renders it
/// with [`render_checked`] and traces its centre pixel with [`full_depth_pixel`]; `None` when it does not
/// parse.
pub fn parse_render_as<R: Real, const RAYS: usize, const MEDIA: usize>(
    src: &str,
    nff: bool,
) -> Option<(Vec<Rgb<R>>, Stats)> {
    let what = format!("{src:?}");
    let render = |s: &Scene<'_, R>, _, _| {
        full_depth_pixel::<R, RAYS, MEDIA>(s, &what);
        render_checked::<R, RAYS, MEDIA>(s, &what)
    };
    if nff {
        with_nff::<R, _>(src, nff_capacities(src), render).ok()
    } else {
        with_snl::<R, _>(src, capacities(src), render).ok()
    }
}

/// The parse-and-render property on one text: `f32` with the default stacks, `Fixed` with a ray stack of
/// 3 and an IOR stack of 1 (so that their overflows are exercised too).
///
/// # Panics
/// When the property fails.
pub fn render_text(src: &str, nff: bool) {
    let _ = parse_render_as::<f32, 16, 8>(src, nff);
    let _ = parse_render_as::<Fixed, 3, 1>(src, nff);
}

/// The fuzz target `parse_render`: an odd first byte selects NFF, an even one `.snl`.
pub fn parse_render(data: &[u8]) {
    let Some((&selector, rest)) = data.split_first() else {
        return;
    };
    render_text(&text(rest), selector & 1 == 1);
}
