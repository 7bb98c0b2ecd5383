//! Work the renderer skips after analysing a scene changes nothing in the image: shadow rays toward a
//! light whose unshadowed light at the point is 0 (the tinyraytracer mirror's highlight of exponent 1425
//! underflows to exactly 0 away from its peak), in every numeric type.

use std::path::Path;

use snell_core::{Antialias, Features, Real, Renderer, Sampler, SpanState, Stats};
use snell_host::{render_image, with_scene, AccelStorage, RenderOptions};

/// Calls `f` with the renderer the CLI would make for `scene` (a path relative to this crate).
fn with_renderer<R: Real, T>(scene: &str, f: impl FnOnce(Renderer<'_, '_, R>) -> T) -> T {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(scene);
    let src = std::fs::read_to_string(&path).unwrap();
    let file = path.display().to_string();
    with_scene::<R, _>(&file, &src, |parsed| {
        let mut accel = AccelStorage::new();
        Ok(f(accel.renderer(&file, &parsed.scene)?))
    })
    .unwrap()
}

/// The linear image and counters of `scene` at `w x h`, with shadow-ray skipping on or off.
fn render<R: Real>(scene: &str, w: u32, h: u32, skipping: bool) -> (Vec<[f32; 3]>, Stats) {
    render_with::<R>(scene, w, h, |r| r.set_shadow_skipping(skipping)).0
}

/// The linear image, counters and features in effect of `scene` at `w x h`, the renderer set up by
/// `set`.
fn render_with<R: Real>(
    scene: &str,
    w: u32,
    h: u32,
    set: impl Fn(&mut Renderer<'_, '_, R>),
) -> ((Vec<[f32; 3]>, Stats), Features) {
    with_renderer::<R, _>(scene, |mut r| {
        set(&mut r);
        let (img, stats) = render_image(&r, w, h, RenderOptions::default()).unwrap();
        ((img.pixels, stats), r.features())
    })
}

fn skipping_changes_nothing<R: Real>(scene: &str) -> Stats {
    let (on, s_on) = render::<R>(scene, 64, 48, true);
    let (off, s_off) = render::<R>(scene, 64, 48, false);
    assert!(
        on == off,
        "{scene} ({}): skipping changed the image",
        R::NAME
    );
    assert_eq!(s_off.shadow_rays_skipped, 0);
    // A skipped ray saves at least one query (more where it would have crossed glass).
    assert!(
        s_on.shadow_rays + s_on.shadow_rays_skipped <= s_off.shadow_rays,
        "{scene} ({}): {s_on:?} against {s_off:?}",
        R::NAME
    );
    s_on
}

#[test]
fn dark_lights_cast_no_shadow_rays_and_the_image_is_the_same() {
    let tiny = "../examples/scenes/peers/tinyraytracer.snl";
    for s in [
        skipping_changes_nothing::<f64>(tiny),
        skipping_changes_nothing::<f32>(tiny),
        skipping_changes_nothing::<snell_core::Fixed>(tiny),
    ] {
        // The mirror sphere's only lit lobe is that highlight: most of its points skip all three lights.
        assert!(s.shadow_rays_skipped * 20 > s.shadow_rays, "{s:?}");
    }
    // A scene whose every lit point has a Lambert lobe skips nothing.
    let card = "../examples/scenes/peers/business-card.snl";
    assert_eq!(skipping_changes_nothing::<f32>(card).shadow_rays_skipped, 0);
}

/// A sphere's candidate completed by its shape is the hit `Shape::intersect` returns, bit for bit, and
/// every shape's candidate agrees with `intersect` on hit or miss and distance (seeded rays).
#[test]
fn candidates_complete_to_the_same_hits() {
    use snell_core::{Ray, Shape, Vec3};
    let shapes = [
        Shape::sphere(Vec3::new(0.3, -0.2, 0.1), 1.3f64).unwrap(),
        Shape::plane(Vec3::new(0.0, -1.0, 0.0), Vec3::new(0.0, 1.0, 0.0)).unwrap(),
        Shape::aabox(Vec3::new(-1.0, -1.0, -1.0), Vec3::new(1.0, 0.5, 2.0)).unwrap(),
    ];
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut hits = 0;
    for i in 0..2000 {
        let o = Vec3::new(next() * 4.0, next() * 4.0, next() * 4.0);
        let Some(d) = Vec3::new(next(), next(), next()).try_normalize() else {
            continue;
        };
        let ray = Ray::new(o, d);
        for s in &shapes {
            let full = s.intersect(&ray, f64::INFINITY);
            let c = s.candidate(&ray, f64::INFINITY);
            assert_eq!(
                c.map(|c| c.t()),
                full.map(|h| h.t),
                "ray {i} (seeded), {s:?}"
            );
            if let Some(c) = c {
                assert_eq!(s.complete(&ray, c), full, "ray {i} (seeded), {s:?}");
                hits += 1;
            }
        }
    }
    assert!(hits > 500, "{hits} hits");
}

/// The scenes of `examples/scenes` (peers included), as paths relative to this crate.
fn example_scenes() -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/scenes");
    let mut out = Vec::new();
    for dir in [root.clone(), root.join("peers")] {
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.extension().is_some_and(|x| x == "snl") {
                let rel = p.strip_prefix(&root).unwrap().display().to_string();
                out.push(format!("../examples/scenes/{rel}"));
            }
        }
    }
    out.sort();
    out
}

fn analysis_changes_nothing<R: Real>(scene: &str) -> Features {
    let ((on, s_on), analysed) = render_with::<R>(scene, 40, 30, |r| r.set_scene_analysis(true));
    let ((off, s_off), all) = render_with::<R>(scene, 40, 30, |r| r.set_scene_analysis(false));
    assert_eq!(all, Features::ALL, "{scene}");
    assert!(
        on == off,
        "{scene} ({}): specialising the trace to the scene changed the image",
        R::NAME
    );
    if !analysed.refraction {
        // Traced as a chain, without the ray stack: it counts what the stack's trace counts.
        assert_eq!(s_on, s_off, "{scene} ({})", R::NAME);
    }
    analysed
}

/// The trace specialised to what a scene uses renders the image of the trace that assumes every
/// feature, bit for bit, for every example in f32 and fixed point (f64 on a few); and the analysis
/// finds the features the scenes are known to have, so the comparison does compare something.
#[test]
fn the_specialised_trace_renders_the_same_images() {
    let scenes = example_scenes();
    assert!(scenes.len() >= 12, "{scenes:?}");
    let mut without_glass = 0;
    let mut without_textures = 0;
    for s in &scenes {
        let f = analysis_changes_nothing::<f32>(s);
        let g = analysis_changes_nothing::<snell_core::Fixed>(s);
        assert_eq!(
            f, g,
            "{s}: the numeric types disagree on what the scene uses"
        );
        without_glass += usize::from(!f.refraction);
        without_textures += usize::from(!f.textures);
        assert_ne!(f, Features::ALL, "{s}: the analysis found every feature");
    }
    assert!(
        without_glass >= 2 && without_textures >= 6,
        "{without_glass} {without_textures}"
    );
    for s in [
        "../examples/scenes/mirror-lights.snl",
        "../examples/scenes/wooden-table.snl",
    ] {
        analysis_changes_nothing::<f64>(s);
    }
    let card = analysis_changes_nothing::<f32>("../examples/scenes/peers/business-card.snl");
    // The floor's checker selects between two materials: a texture.
    assert!(
        !card.refraction && !card.absorption && card.textures && card.shadows && card.mirrors,
        "{card:?}"
    );
    let glass = analysis_changes_nothing::<f32>("../examples/scenes/glass-of-water.snl");
    assert!(
        glass.refraction && glass.absorption && !glass.textures,
        "{glass:?}"
    );
}

/// The image of `scene` at `w x h` traced span by span on this thread, spans of `span` pixels (the
/// shadow cache starts empty in each), and the counters: one ray per pixel through
/// `Renderer::render_span`, or with `antialias` through a [`Sampler`] (whose samples of a span share its
/// shadow cache).
fn render_spans<R: Real>(
    scene: &str,
    w: u32,
    h: u32,
    span: usize,
    cache: bool,
    antialias: Option<Antialias<R>>,
) -> (Vec<[f32; 3]>, Stats) {
    with_renderer::<R, _>(scene, |mut r| {
        assert!(
            r.uses_bvh(),
            "{scene}: meant to exercise the BVH's shadow cache"
        );
        r.set_shadow_cache(cache);
        let rays = r.camera_rays(w, h).unwrap();
        let sampler = antialias.map(|a| Sampler::new(&r, w, h, a).unwrap());
        let mut scratch = vec![snell_core::Rgb::<R>::BLACK; sampler.map_or(0, |s| s.scratch_len())];
        let mut state = SpanState::new();
        let mut stats = Stats::default();
        let mut out = Vec::new();
        let mut buf = vec![snell_core::Rgb::<R>::BLACK; span];
        for y in 0..h {
            let mut x0 = 0;
            while x0 < w {
                let n = span.min((w - x0) as usize);
                let px = &mut buf[..n];
                match &sampler {
                    None => r.render_span(&rays, x0, y, px, &mut stats),
                    Some(s) => s
                        .render_span(x0, y, px, &mut scratch, &mut state, &mut stats)
                        .unwrap(),
                }
                out.extend(px.iter().map(|c| c.to_f32()));
                x0 += n as u32;
            }
        }
        (out, stats)
    })
}

fn shadow_cache_changes_nothing<R: Real>(scene: &str) {
    let (w, h) = (48, 36);
    let (off, s_off) = render_spans::<R>(scene, w, h, w as usize, false, None);
    for span in [1, 7, w as usize] {
        let (on, s_on) = render_spans::<R>(scene, w, h, span, true, None);
        assert!(
            on == off,
            "{scene} ({}): the shadow cache changed the image (spans of {span})",
            R::NAME
        );
        assert_eq!(s_on, s_off, "{scene} ({}), spans of {span}", R::NAME);
    }
}

/// A shadow ray through a BVH that first tries the object that last blocked the same light gives the
/// image and the counters of the whole search, however the image is split into spans, in every numeric
/// type: SPD scenes without glass, whose shadows fall from many objects (spheres, polygons, cylinders).
#[test]
fn the_shadow_cache_changes_nothing() {
    for scene in [
        "data/nff/balls2.nff",
        "data/nff/mount1.nff",
        "data/nff/jacks1.nff",
        "data/nff/teapot1.nff",
    ] {
        shadow_cache_changes_nothing::<f64>(scene);
        shadow_cache_changes_nothing::<f32>(scene);
        shadow_cache_changes_nothing::<snell_core::Fixed>(scene);
    }
}

/// The same with antialiasing (`--spp`: stratified and adaptive sampling), whose samples share the shadow
/// cache of their span: images and counters with the cache on, spans of any length, equal those with it
/// off.
#[test]
fn the_shadow_cache_changes_nothing_when_antialiasing() {
    fn check<R: Real>(scene: &str) {
        let (w, h) = (24, 18);
        for antialias in [
            Antialias::Stratified { side: 2 },
            Antialias::Adaptive {
                depth: 2,
                contrast: R::from_f64(1.0 / 255.0),
            },
        ] {
            let (off, s_off) = render_spans::<R>(scene, w, h, w as usize, false, Some(antialias));
            for span in [1, 7, w as usize] {
                let (on, s_on) = render_spans::<R>(scene, w, h, span, true, Some(antialias));
                assert!(
                    on == off,
                    "{scene} ({}, {antialias:?}): the shadow cache changed the image (spans of {span})",
                    R::NAME
                );
                assert_eq!(
                    s_on,
                    s_off,
                    "{scene} ({}, {antialias:?}), spans of {span}",
                    R::NAME
                );
            }
        }
    }
    for scene in ["data/nff/balls2.nff", "data/nff/jacks1.nff"] {
        check::<f64>(scene);
        check::<f32>(scene);
        check::<snell_core::Fixed>(scene);
    }
}

/// The image and counters of `scene` at `w x h` with primary-ray culling on or off, each row through
/// a [`Sampler`] with `antialias` (the scene's own setting with `None`).
fn render_culled<R: Real>(
    scene: &str,
    w: u32,
    h: u32,
    cull: bool,
    antialias: Option<Antialias<R>>,
) -> (Vec<[f32; 3]>, Stats) {
    with_renderer::<R, _>(scene, |mut r| {
        r.set_primary_culling(cull);
        let a = antialias.unwrap_or(r.scene().settings.antialias);
        let sampler = Sampler::new(&r, w, h, a).unwrap();
        let mut scratch = vec![snell_core::Rgb::<R>::BLACK; sampler.scratch_len()];
        let mut state = SpanState::new();
        let mut stats = Stats::default();
        let mut row = vec![snell_core::Rgb::<R>::BLACK; w as usize];
        let mut out = Vec::new();
        for y in 0..h {
            sampler
                .render_span(0, y, &mut row, &mut scratch, &mut state, &mut stats)
                .unwrap();
            out.extend(row.iter().map(|c| c.to_f32()));
        }
        (out, stats)
    })
}

/// Culling changes nothing but the count of tests it saves; returns that count.
fn culling_changes_nothing<R: Real>(scene: &str, antialias: Option<Antialias<R>>) -> u64 {
    let (w, h) = (40, 30);
    let (on, s_on) = render_culled::<R>(scene, w, h, true, antialias);
    let (off, s_off) = render_culled::<R>(scene, w, h, false, antialias);
    assert!(
        on == off,
        "{scene} ({}, {antialias:?}): culling primary rays changed the image",
        R::NAME
    );
    assert_eq!(s_off.primary_tests_culled, 0, "{scene}");
    let saved = s_on.primary_tests_culled;
    assert_eq!(
        Stats {
            primary_tests_culled: 0,
            ..s_on
        },
        s_off,
        "{scene} ({}, {antialias:?})",
        R::NAME
    );
    saved
}

/// Primary rays tested only against the objects whose image window holds their pixel give the image and
/// counters of rays tested against every object: every example (most are flat lists; the mesh scenes
/// have BVHs, which cull by themselves) and the flat NFF samples, in f32 and fixed point, f64 on a few,
/// and the peers with stratified and adaptive sampling.
#[test]
fn primary_culling_changes_nothing() {
    let mut scenes = example_scenes();
    scenes.push("data/nff/sample.nff".into());
    let mut culled = 0;
    for s in &scenes {
        let f = culling_changes_nothing::<f32>(s, None);
        let g = culling_changes_nothing::<snell_core::Fixed>(s, None);
        culled += usize::from(f > 0 && g > 0);
    }
    assert!(
        culled >= 5,
        "only {culled} of {} scenes culled",
        scenes.len()
    );
    for s in [
        "../examples/scenes/peers/tinyraytracer.snl",
        "../examples/scenes/peers/business-card.snl",
    ] {
        assert!(culling_changes_nothing::<f64>(s, None) > 0, "{s}");
    }
    fn sampled<R: Real>(scene: &str) {
        for a in [
            Antialias::Stratified { side: 3 },
            Antialias::Adaptive {
                depth: 2,
                contrast: R::from_f64(1.0 / 255.0),
            },
        ] {
            assert!(culling_changes_nothing::<R>(scene, Some(a)) > 0, "{scene}");
        }
    }
    for s in [
        "../examples/scenes/peers/business-card.snl",
        "../examples/scenes/peers/tinyraytracer.snl",
    ] {
        sampled::<f32>(s);
        sampled::<snell_core::Fixed>(s);
    }
}

/// Rays leaving a surface that skip the test of the object they leave, where it cannot meet them again
/// (`Shape::leaves_clear`), give the image and counters of rays that test every object, but for the
/// count of tests skipped; returns that count and whether the scene is searched through a BVH.
fn leaving_skips_change_nothing<R: Real>(scene: &str) -> (u64, bool) {
    let (w, h) = (40, 30);
    let bvh = with_renderer::<R, _>(scene, |r| r.uses_bvh());
    let ((on, s_on), _) = render_with::<R>(scene, w, h, |r| r.set_leaving_skips(true));
    let ((off, s_off), _) = render_with::<R>(scene, w, h, |r| r.set_leaving_skips(false));
    assert!(
        on == off,
        "{scene} ({}): skipping the objects rays leave changed the image",
        R::NAME
    );
    assert_eq!(s_off.leaving_tests_skipped, 0, "{scene}");
    assert_eq!(
        Stats {
            leaving_tests_skipped: 0,
            ..s_on
        },
        s_off,
        "{scene} ({})",
        R::NAME
    );
    (s_on.leaving_tests_skipped, bvh)
}

/// Every example and the flat NFF sample, in `f32` and fixed point, `f64` on the peers: the same images
/// with the tests of the objects rays leave skipped; flat lists skip some (a BVH scene none), and in the
/// business card, every reflection (all leave a sphere outward) and every shadow ray skips one.
#[test]
fn skipping_the_object_a_ray_leaves_changes_nothing() {
    let mut scenes = example_scenes();
    scenes.push("data/nff/sample.nff".into());
    scenes.push("data/nff/balls2.nff".into());
    let mut skipped = 0;
    for s in &scenes {
        let (f, bvh) = leaving_skips_change_nothing::<f32>(s);
        let (g, _) = leaving_skips_change_nothing::<snell_core::Fixed>(s);
        if bvh {
            assert_eq!((f, g), (0, 0), "{s}: a BVH scene skipped tests");
        }
        skipped += usize::from(f > 0 && g > 0);
    }
    assert!(
        skipped >= 5,
        "only {skipped} of {} scenes skipped tests",
        scenes.len()
    );
    for s in [
        "../examples/scenes/peers/tinyraytracer.snl",
        "../examples/scenes/peers/business-card.snl",
    ] {
        assert!(leaving_skips_change_nothing::<f64>(s).0 > 0, "{s}");
    }
    let card = "../examples/scenes/peers/business-card.snl";
    let ((_, stats), _) = render_with::<f32>(card, 40, 30, |_| {});
    assert_eq!(
        stats.leaving_tests_skipped,
        stats.reflection_rays + stats.shadow_rays,
        "{stats:?}"
    );
}
