//! `sky { ... }`: parsed into the scene's [`snell_core::Sky`] in every numeric type, with its defaults,
//! and a ray that hits nothing sees the background plus the gradient.

use snell_core::{Fixed, NoObserver, Ray, Real, Renderer, Rgb, Sky, Stats, Vec3};
use snell_dsl::{parse_scene, SceneBuffers};

/// The sky and background of `src` (a scene without objects), and the radiance of a miss in direction
/// `d` through the renderer.
fn miss<R: Real>(src: &str, d: [f64; 3]) -> (Option<Sky<R>>, Rgb<R>, Rgb<R>) {
    let p = parse_scene::<R>(src, SceneBuffers::new(&mut [], &mut [], &mut [], &mut []))
        .unwrap_or_else(|e| panic!("{}", e.report("t", src)));
    let r = Renderer::<R>::new(&p.scene).unwrap();
    let dir = Vec3::<R>::from_f64(d).normalize();
    let c = r.trace(
        Ray::new(Vec3::ZERO, dir),
        &mut Stats::default(),
        &mut NoObserver,
    );
    (p.scene.sky, p.scene.background, c)
}

fn check<R: Real>(tol: f64) {
    let src = "snell 1\nbackground 0.1 0 0.3\nsky { color 0.7 0.2 0.5 up 0 0 2 exponent 4 }\n";
    let near = |a: Rgb<R>, b: [f64; 3]| {
        let a = [a.r.to_f64(), a.g.to_f64(), a.b.to_f64()];
        (0..3).all(|k| (a[k] - b[k]).abs() <= tol * b[k].abs().max(1.0))
    };
    // Straight up: the background alone.
    let (sky, bg, c) = miss::<R>(src, [0.0, 0.0, 1.0]);
    let sky = sky.expect("a sky");
    assert_eq!(sky.exponent(), 4);
    assert!(near(
        Rgb::new(sky.up().x, sky.up().y, sky.up().z),
        [0.0, 0.0, 1.0]
    ));
    assert!(near(bg, [0.1, 0.0, 0.3]), "{}", R::NAME);
    assert!(near(c, [0.1, 0.0, 0.3]), "{}: {c:?}", R::NAME);
    // At the horizon: background + colour.
    let (_, _, c) = miss::<R>(src, [1.0, 0.0, 0.0]);
    assert!(near(c, [0.8, 0.2, 0.8]), "{}: {c:?}", R::NAME);
    // Straight down: background + 2^4 colour.
    let (_, _, c) = miss::<R>(src, [0.0, 0.0, -1.0]);
    assert!(near(c, [0.1 + 11.2, 3.2, 0.3 + 8.0]), "{}: {c:?}", R::NAME);
    // 60 degrees from the zenith: (1 - 1/2)^4 = 1/16.
    let (_, _, c) = miss::<R>(src, [3f64.sqrt(), 0.0, 1.0]);
    assert!(
        near(c, [0.1 + 0.7 / 16.0, 0.2 / 16.0, 0.3 + 0.5 / 16.0]),
        "{}: {c:?}",
        R::NAME
    );
}

#[test]
fn sky_parses_and_shades_misses_in_every_numeric_type() {
    check::<f64>(1e-12);
    check::<f32>(1e-5);
    check::<Fixed>(2e-4);
}

#[test]
fn sky_defaults_and_absence() {
    let (sky, _, c) = miss::<f64>("snell 1\nsky { color 1 }\n", [0.0, -1.0, 0.0]);
    let sky = sky.unwrap();
    assert_eq!((sky.up(), sky.exponent()), (Vec3::new(0.0, 1.0, 0.0), 1));
    assert_eq!(c, Rgb::splat(2.0));
    let (sky, bg, c) = miss::<f64>("snell 1\nbackground 0.5\n", [0.0, -1.0, 0.0]);
    assert!(sky.is_none());
    assert_eq!((bg, c), (Rgb::splat(0.5), Rgb::splat(0.5)));
}
