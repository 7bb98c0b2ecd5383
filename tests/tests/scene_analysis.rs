//! Work the renderer skips after analysing a scene changes nothing in the image: shadow rays toward a
//! light whose unshadowed light at the point is 0 (the tinyraytracer mirror's highlight of exponent 1425
//! underflows to exactly 0 away from its peak), in every numeric type.

use std::path::Path;

use snell_core::{Real, Stats};
use snell_host::{render_image, with_scene, AccelStorage, RenderOptions};

/// The linear image and counters of `scene` at `w x h`, with shadow-ray skipping on or off.
fn render<R: Real>(scene: &str, w: u32, h: u32, skipping: bool) -> (Vec<[f32; 3]>, Stats) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(scene);
    let src = std::fs::read_to_string(&path).unwrap();
    let file = path.display().to_string();
    with_scene::<R, _>(&file, &src, |parsed| {
        let mut accel = AccelStorage::new();
        let mut r = accel.renderer(&file, &parsed.scene)?;
        r.set_shadow_skipping(skipping);
        let (img, stats) = render_image(&r, w, h, RenderOptions::default()).unwrap();
        Ok((img.pixels, stats))
    })
    .unwrap()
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
