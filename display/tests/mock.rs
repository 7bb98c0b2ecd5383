//! Small renders into embedded-graphics' `MockDisplay`, checked against patterns: every colour type, the
//! three orders, origins, stopping and resuming, and errors.

use embedded_graphics::mock_display::MockDisplay;
use embedded_graphics::pixelcolor::{BinaryColor, Gray8, Rgb565, Rgb888};
use embedded_graphics::prelude::*;
use snell_core::{Component, Light, Lobe, Material, Object, Renderer, Rgb, Scene, Shape, Vec3};
use snell_display::{
    for_display, ChecksumDisplay, Cursor, DisplayColor, DisplaySink, DrawError, JobError, Order,
    RenderJob, Step,
};

/// A white Lambert sphere filling most of the view, lit from the camera, on black.
struct Fixture {
    objects: [Object<f32>; 1],
    materials: [Material<f32>; 1],
    lights: [Light<f32>; 1],
}

impl Fixture {
    fn new() -> Self {
        Self {
            objects: [Object {
                shape: Shape::sphere(Vec3::ZERO, 1.6).unwrap(),
                material: 0,
            }],
            materials: [Material::new(&[Component {
                weight: 1.0,
                lobe: Lobe::Lambert {
                    color: Rgb::splat(1.0),
                    ka: 0.0,
                },
            }])
            .unwrap()],
            lights: [Light {
                position: Vec3::new(0.0, 0.0, 5.0),
                intensity: Rgb::splat(1.0),
            }],
        }
    }

    fn scene<C: DisplayColor>(&self) -> Scene<'_, f32> {
        for_display::<C, f32>(&Scene::new(&self.objects, &self.materials, &self.lights))
    }
}

fn render<C: DisplayColor>(f: &Fixture, w: u32, h: u32, order: Order) -> MockDisplay<C> {
    let scene = f.scene::<C>();
    let r: Renderer<f32> = Renderer::new(&scene).unwrap();
    let mut d = MockDisplay::new();
    let mut buf = [Rgb::BLACK; 64];
    let stats = RenderJob::new(&r, w, h, order)
        .unwrap()
        .run(&mut d, &mut buf)
        .unwrap();
    assert_eq!(stats.pixels, (w * h) as u64, "every pixel traced once");
    d
}

#[test]
fn mono_sphere_is_dithered() {
    let d = render::<BinaryColor>(&Fixture::new(), 8, 8, Order::Rows);
    d.assert_pattern(&[
        "........", //
        "...#.#..", //
        "..#####.", //
        ".###.#..", //
        ".######.", //
        ".#.###..", //
        "..#.#...", //
        "........", //
    ]);
}

#[test]
fn gray_sphere_shades() {
    let d = render::<Gray8>(&Fixture::new(), 8, 8, Order::Rows);
    // Black corners, a bright centre, darker towards the rim.
    assert_eq!(d.get_pixel(Point::new(0, 0)), Some(Gray8::BLACK));
    let centre = d.get_pixel(Point::new(4, 4)).unwrap().luma();
    let rim = d.get_pixel(Point::new(1, 4)).unwrap().luma();
    assert!(centre > 240 && rim < centre && rim > 0, "{centre} {rim}");
}

#[test]
fn every_order_gives_the_same_image() {
    let f = Fixture::new();
    for (w, h) in [(8, 8), (7, 5), (1, 9), (13, 1)] {
        let rows = render::<Rgb565>(&f, w, h, Order::Rows);
        for order in [
            Order::Tiles {
                width: 3,
                height: 2,
            },
            Order::Tiles {
                width: 8,
                height: 8,
            },
            Order::Progressive { levels: 0 },
            Order::Progressive { levels: 1 },
            Order::Progressive { levels: 3 },
            Order::Progressive { levels: 7 },
        ] {
            let mut d = MockDisplay::<Rgb565>::new();
            let scene = f.scene::<Rgb565>();
            let r: Renderer<f32> = Renderer::new(&scene).unwrap();
            let mut buf = [Rgb::BLACK; 64];
            let mut job = RenderJob::new(&r, w, h, order).unwrap();
            // A progressive pass overwrites its coarse blocks.
            d.set_allow_overdraw(true);
            job.run(&mut d, &mut buf).unwrap();
            assert_eq!(job.stats().pixels, (w * h) as u64, "{order:?} {w}x{h}");
            d.assert_eq(&rows);
        }
    }
}

#[test]
fn progressive_first_pass_fills_blocks() {
    let f = Fixture::new();
    let scene = f.scene::<BinaryColor>();
    let r: Renderer<f32> = Renderer::new(&scene).unwrap();
    let mut d = MockDisplay::<Rgb888>::new();
    let mut buf = [Rgb::BLACK; 16];
    let mut job = RenderJob::new(&r, 8, 8, Order::Progressive { levels: 2 }).unwrap();
    // First pass: one pixel per 4x4 block, two block rows.
    assert_eq!(job.step(&mut d, &mut buf), Ok(Step::More));
    assert_eq!(job.step(&mut d, &mut buf), Ok(Step::More));
    assert_eq!(job.stats().pixels, 4);
    assert_eq!(
        job.cursor(),
        Cursor {
            pass: 1,
            y: 0,
            x: 2
        }
    );
    let c = d.get_pixel(Point::new(0, 0)).unwrap();
    for y in 0..4 {
        for x in 0..4 {
            assert_eq!(d.get_pixel(Point::new(x, y)), Some(c));
        }
    }
    assert_eq!(d.affected_area().size, Size::new(8, 8));
}

#[test]
fn stopped_render_resumes_from_its_cursor() {
    let f = Fixture::new();
    let scene = f.scene::<Rgb888>();
    let r: Renderer<f32> = Renderer::new(&scene).unwrap();
    let full = render::<Rgb888>(&f, 8, 8, Order::Rows);
    for order in [
        Order::Rows,
        Order::Tiles {
            width: 3,
            height: 3,
        },
        Order::Progressive { levels: 2 },
    ] {
        for stop_after in 0..6 {
            let mut d = MockDisplay::<Rgb888>::new();
            d.set_allow_overdraw(true);
            let mut buf = [Rgb::BLACK; 9];
            let mut job = RenderJob::new(&r, 8, 8, order).unwrap();
            for _ in 0..stop_after {
                job.step(&mut d, &mut buf).unwrap();
            }
            let saved = job.cursor();
            let traced = job.stats().pixels;
            let mut job = RenderJob::resume(&r, 8, 8, order, saved).unwrap();
            job.run(&mut d, &mut buf).unwrap();
            assert_eq!(
                traced + job.stats().pixels,
                64,
                "{order:?} after {stop_after}"
            );
            d.assert_eq(&full);
        }
    }
}

#[test]
fn origin_offsets_the_image() {
    let f = Fixture::new();
    let scene = f.scene::<BinaryColor>();
    let r: Renderer<f32> = Renderer::new(&scene).unwrap();
    let mut d = MockDisplay::<BinaryColor>::new();
    let mut buf = [Rgb::BLACK; 4];
    RenderJob::new(&r, 4, 2, Order::Rows)
        .unwrap()
        .with_origin(Point::new(2, 1))
        .run(&mut d, &mut buf)
        .unwrap();
    assert_eq!(
        d.affected_area(),
        embedded_graphics::primitives::Rectangle::new(Point::new(2, 1), Size::new(4, 2))
    );
}

#[test]
fn sink_and_job_agree() {
    let f = Fixture::new();
    let scene = f.scene::<Rgb565>();
    let r: Renderer<f32> = Renderer::new(&scene).unwrap();
    let mut a = MockDisplay::<Rgb565>::new();
    let mut buf = [Rgb::BLACK; 5]; // spans shorter than a row
    r.render(8, 8, &mut buf, &mut DisplaySink::new(&mut a))
        .unwrap();
    a.assert_eq(&render::<Rgb565>(&f, 8, 8, Order::Rows));
    // The checksum display sees the same pixels in the same order.
    let mut c1 = ChecksumDisplay::<Rgb565>::new(Size::new(8, 8));
    let mut c2 = ChecksumDisplay::<Rgb565>::new(Size::new(8, 8));
    r.render(8, 8, &mut buf, &mut DisplaySink::new(&mut c1))
        .unwrap();
    RenderJob::new(&r, 8, 8, Order::Rows)
        .unwrap()
        .run(&mut c2, &mut buf)
        .unwrap();
    assert!(c1.is_complete() && c2.is_complete());
    assert_eq!(c1.checksum(), c2.checksum());
}

#[test]
fn errors() {
    let f = Fixture::new();
    let scene = f.scene::<Rgb565>();
    let r: Renderer<f32> = Renderer::new(&scene).unwrap();
    let bad = |order| RenderJob::new(&r, 8, 8, order).err();
    assert_eq!(
        bad(Order::Progressive { levels: 8 }),
        Some(JobError::BadOrder)
    );
    assert_eq!(
        bad(Order::Tiles {
            width: 0,
            height: 1
        }),
        Some(JobError::BadOrder)
    );
    assert!(matches!(
        RenderJob::new(&r, 0, 8, Order::Rows).err(),
        Some(JobError::Scene(_))
    ));
    let cursor = |pass, x, y| {
        RenderJob::resume(
            &r,
            8,
            8,
            Order::Progressive { levels: 1 },
            Cursor { pass, x, y },
        )
        .err()
    };
    assert_eq!(cursor(0, 1, 0), Some(JobError::BadCursor)); // not on a block corner
    assert_eq!(cursor(1, 0, 0), Some(JobError::BadCursor)); // an old pixel of pass 0
    assert_eq!(cursor(0, 0, 8), Some(JobError::BadCursor));
    assert_eq!(cursor(3, 0, 0), Some(JobError::BadCursor));
    assert_eq!(cursor(1, 1, 0), None);
    assert!(RenderJob::resume(
        &r,
        8,
        8,
        Order::Rows,
        Cursor {
            pass: 1,
            x: 0,
            y: 0
        }
    )
    .unwrap()
    .is_done());

    let mut d = MockDisplay::<Rgb565>::new();
    let mut job = RenderJob::new(
        &r,
        8,
        8,
        Order::Tiles {
            width: 4,
            height: 4,
        },
    )
    .unwrap();
    let mut small = [Rgb::BLACK; 15];
    assert_eq!(
        job.step(&mut d, &mut small),
        Err(DrawError::Buffer { needed: 16 })
    );
    assert_eq!(job.cursor(), Cursor::default());
    let mut empty: [Rgb<f32>; 0] = [];
    let mut job = RenderJob::new(&r, 8, 8, Order::Rows).unwrap();
    assert_eq!(
        job.step(&mut d, &mut empty),
        Err(DrawError::Buffer { needed: 1 })
    );
}

/// The fixture's scene for `C`, sampled with `antialias` (its contrast scaled for `C`).
fn aa_scene<C: DisplayColor>(f: &Fixture, antialias: snell_core::Antialias<f32>) -> Scene<'_, f32> {
    let mut s = Scene::new(&f.objects, &f.materials, &f.lights);
    s.settings.antialias = antialias;
    for_display::<C, f32>(&s)
}

#[test]
fn antialiased_jobs_give_the_same_image_in_every_order() {
    use snell_core::{Antialias, DEFAULT_CONTRAST};
    let f = Fixture::new();
    for antialias in [
        Antialias::Stratified { side: 3 },
        Antialias::Adaptive {
            depth: 3,
            contrast: DEFAULT_CONTRAST as f32,
        },
    ] {
        let scene = aa_scene::<Rgb888>(&f, antialias);
        let r: Renderer<f32> = Renderer::new(&scene).unwrap();
        let (w, h) = (16, 12);
        let scratch = r.sampler(w, h).unwrap().scratch_len();
        let mut buf = vec![Rgb::BLACK; scratch + 16 * 12];
        let mut by_sink = MockDisplay::<Rgb888>::new();
        r.render(
            w,
            h,
            &mut buf[..scratch + 5],
            &mut DisplaySink::new(&mut by_sink),
        )
        .unwrap();
        let mut rays = Vec::new();
        for order in [
            Order::Rows,
            Order::Tiles {
                width: 5,
                height: 4,
            },
            Order::Progressive { levels: 2 },
        ] {
            let mut d = MockDisplay::<Rgb888>::new();
            d.set_allow_overdraw(true);
            let stats = RenderJob::new(&r, w, h, order)
                .unwrap()
                .run(&mut d, &mut buf)
                .unwrap();
            d.assert_eq(&by_sink);
            assert_eq!(stats.pixels, (w * h) as u64, "{antialias:?} {order:?}");
            rays.push(stats.primary_rays);
        }
        match antialias {
            // Stateless: every order traces the same rays.
            Antialias::Stratified { .. } => assert!(rays.iter().all(|&n| n == 9 * 16 * 12)),
            // Rows share every corner; tiles and progressive passes trace theirs again.
            Antialias::Adaptive { .. } => {
                assert!(rays[0] < rays[1] && rays[0] < rays[2], "{rays:?}")
            }
        }
        // Too small a buffer for the scratch and one pixel.
        let mut small = vec![Rgb::BLACK; scratch];
        let mut d = ChecksumDisplay::<Rgb888>::new(Size::new(w, h));
        let e = RenderJob::new(&r, w, h, Order::Rows)
            .unwrap()
            .run(&mut d, &mut small);
        if scratch > 0 {
            assert_eq!(
                e,
                Err(DrawError::Buffer {
                    needed: scratch + 1
                })
            );
        }
    }
}

#[test]
fn adaptive_contrast_follows_the_colour_depth() {
    use snell_core::{Antialias, DEFAULT_CONTRAST};
    let f = Fixture::new();
    let a = Antialias::Adaptive {
        depth: 2,
        contrast: DEFAULT_CONTRAST as f32,
    };
    let contrast = |s: Scene<'_, f32>| match s.settings.antialias {
        Antialias::Adaptive { contrast, .. } => contrast,
        Antialias::Stratified { .. } => panic!("not adaptive"),
    };
    assert_eq!(contrast(aa_scene::<Rgb888>(&f, a)), DEFAULT_CONTRAST as f32);
    assert!((contrast(aa_scene::<Rgb565>(&f, a)) - 1.0 / 31.0).abs() < 1e-6);
    assert!((contrast(aa_scene::<BinaryColor>(&f, a)) - 1.0 / 64.0).abs() < 1e-6);
    // A coarser panel subdivides less.
    let rays = |s: Scene<'_, f32>| {
        let r: Renderer<f32> = Renderer::new(&s).unwrap();
        let mut buf = vec![Rgb::BLACK; 64];
        let mut d = ChecksumDisplay::<Rgb888>::new(Size::new(16, 12));
        RenderJob::new(&r, 16, 12, Order::Rows)
            .unwrap()
            .run(&mut d, &mut buf)
            .unwrap()
            .primary_rays
    };
    assert!(rays(aa_scene::<Rgb565>(&f, a)) < rays(aa_scene::<Rgb888>(&f, a)));
}
