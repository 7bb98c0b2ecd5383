//! Adversarial scenes, written as `.snl` text and rendered small in `f32`, `f64` and (where within its
//! working range) Q16.16 `Fixed`: never a panic, a NaN or an infinity, and the `Stats` counters tell what
//! happened (the IOR stack overflowed, the depth bound or the ray-stack capacity stopped a path, an exit
//! had no matching entry, the per-pixel ray limit was reached). Scenes that cannot be rendered
//! meaningfully are refused at load with a located error, which is checked too.
//!
//! The cases are those of the reliability issue: media nested deeper than the IOR stack; more objects,
//! lights or materials than the storage lent; rays between parallel mirrors and glass slabs; degenerate
//! geometry (zero-area triangles, zero-radius spheres, coincident and overlapping spheres, coplanar
//! polygons, rays tangent to a sphere or along an edge); extreme values (1e38 and denormal coordinates,
//! -0, huge and tiny fields of view, lights inside objects, the camera inside glass or on a surface).

#[path = "../../fuzz/src/lib.rs"]
#[allow(dead_code)]
mod props;

use snell_core::{
    bvh, Bvh, BvhNode, Fixed, Real, Renderer, Rgb, Scene, Stats, FLAT_LIST_MAX, MAX_RAYS_PER_PIXEL,
};
use snell_dsl::{capacities, nff_capacities, Capacities, ErrorKind, NffCapacities};

/// A rendered image and what the renderer counted.
struct Rendered<R> {
    pixels: Vec<Rgb<R>>,
    stats: Stats,
    width: u32,
}

impl<R: Real> Rendered<R> {
    fn pixel(&self, x: u32, y: u32) -> Rgb<R> {
        self.pixels[(y * self.width + x) as usize]
    }

    fn to_f64(&self) -> Vec<[f64; 3]> {
        self.pixels
            .iter()
            .map(|p| [p.r.to_f64(), p.g.to_f64(), p.b.to_f64()])
            .collect()
    }
}

/// Renders a parsed scene at its image size with stacks of `RAYS` and `MEDIA` entries (through a BVH
/// above `FLAT_LIST_MAX` objects, as the host does) and checks what must hold for any scene: every pixel
/// finite and not negative, no non-finite sample, the work within the documented bound.
fn render_scene<R: Real, const RAYS: usize, const MEDIA: usize>(
    name: &str,
    scene: &Scene<'_, R>,
    width: u32,
    height: u32,
) -> Rendered<R> {
    let what = format!("{name} ({}, stacks {RAYS}/{MEDIA})", R::NAME);
    let (n, i) = bvh::storage_for(scene.objects.len());
    let mut nodes = vec![BvhNode::<R>::default(); n];
    let mut indices = vec![0u32; i];
    let bvh = Bvh::build(scene.objects, &mut nodes, &mut indices).unwrap();
    let renderer = Renderer::<R, RAYS, MEDIA>::with_bvh(scene, bvh).unwrap();
    assert_eq!(renderer.uses_bvh(), scene.objects.len() > FLAT_LIST_MAX);
    let rays = renderer.camera_rays(width, height).unwrap();
    let mut stats = Stats::default();
    let mut pixels = vec![Rgb::<R>::BLACK; (width * height) as usize];
    for (y, row) in pixels.chunks_mut(width as usize).enumerate() {
        renderer.render_span(&rays, 0, y as u32, row, &mut stats);
    }
    for (k, p) in pixels.iter().enumerate() {
        let ok = p.is_finite() && p.r >= R::ZERO && p.g >= R::ZERO && p.b >= R::ZERO;
        assert!(ok, "{what}: pixel {k} is {p:?}");
    }
    assert_eq!(stats.non_finite_samples, 0, "{what}: {stats:?}");
    assert_eq!(stats.pixels, (width * height) as u64, "{what}");
    props::check_work_bound(&stats, scene.settings.max_depth, scene.lights.len(), &what);
    Rendered {
        pixels,
        stats,
        width,
    }
}

/// Parses `.snl` text in `R` (storage from `capacities`) and renders it with the given stacks.
fn render_with<R: Real, const RAYS: usize, const MEDIA: usize>(
    name: &str,
    src: &str,
) -> Rendered<R> {
    props::with_snl::<R, _>(src, capacities(src), |scene, w, h| {
        render_scene::<R, RAYS, MEDIA>(name, scene, w, h)
    })
    .unwrap_or_else(|e| panic!("{name} ({}): {}", R::NAME, e.report("t.snl", src)))
}

/// Parses and renders with the default stacks (16 rays, 8 media).
fn render<R: Real>(name: &str, src: &str) -> Rendered<R> {
    render_with::<R, 16, 8>(name, src)
}

/// The statistics of the scene in `f32`, `f64` and, when `fixed`, `Fixed`, each with its type's name.
fn stats_each(name: &str, src: &str, fixed: bool) -> Vec<(&'static str, Stats)> {
    let mut v = vec![
        ("f32", render::<f32>(name, src).stats),
        ("f64", render::<f64>(name, src).stats),
    ];
    if fixed {
        v.push(("fixed", render::<Fixed>(name, src).stats));
    }
    v
}

/// Where and why a scene was refused.
#[derive(Debug, PartialEq)]
struct Refusal {
    line: usize,
    column: usize,
    kind: ErrorKind,
    found: String,
}

/// The located error `src` gives in `R` with storage `caps`; panics if it parses.
fn refused_with<R: Real>(src: &str, caps: Capacities) -> Refusal {
    match props::with_snl::<R, _>(src, caps, |_, _, _| ()) {
        Ok(()) => panic!("expected a refusal in {}:\n{src}", R::NAME),
        Err(e) => {
            props::check_located(src, &e, "t.snl");
            Refusal {
                line: e.line,
                column: e.column,
                kind: e.kind,
                found: e.found.to_string(),
            }
        }
    }
}

fn refused<R: Real>(src: &str) -> Refusal {
    refused_with::<R>(src, capacities(src))
}

fn refusal(line: usize, column: usize, kind: ErrorKind, found: &str) -> Refusal {
    Refusal {
        line,
        column,
        kind,
        found: found.to_string(),
    }
}

// ---------------------------------------------------------------------------------------------------
// Media nested deeper than the IOR stack
// ---------------------------------------------------------------------------------------------------

/// Concentric glass spheres of different glasses, seen through their centre: the refracted path enters
/// every one (ten: more than the eight the default IOR stack holds) and leaves them again, which takes
/// twenty refractions, within `max_depth` 30.
fn onion(layers: usize) -> String {
    let mut s = String::from(
        "snell 1\nimage 5 5\ncamera { eye 0 0 12 look_at 0 0 0 fov 4 }\nbackground 0.5 0.6 0.7\n\
         render { max_depth 30 }\n",
    );
    for i in 0..layers {
        s.push_str(&format!(
            "material g{i} {{ dielectric {{ ior {} absorption 0.98 }} }}\n",
            1.1 + 0.05 * i as f64
        ));
    }
    for i in 0..layers {
        s.push_str(&format!(
            "sphere {{ center 0 0 0 radius {} material g{i} }}\n",
            3.0 - 0.25 * i as f64
        ));
    }
    s
}

#[test]
fn media_nested_deeper_than_the_ior_stack_overflow_it_counted_and_exit_unmatched() {
    let src = onion(10);
    for (ty, s) in stats_each("onion", &src, true) {
        // The primary ray enters all ten media; the eight-entry stack records eight and counts two
        // overflows; leaving the two unrecorded media, on the way out, are exits without an entry.
        assert!(s.ior_stack_overflows >= 2 * 25, "{ty}: {s:?}");
        assert_eq!(s.max_ior_stack, 8, "{ty}: {s:?}");
        assert!(s.unmatched_exits >= 2 * 25, "{ty}: {s:?}");
    }
    // A stack of two overflows at the third medium.
    let s = render_with::<f32, 16, 2>("onion, two media", &src).stats;
    assert_eq!(s.max_ior_stack, 2, "{s:?}");
    assert!(s.ior_stack_overflows >= 8 * 25, "{s:?}");
    // With room for every medium, nothing overflows and every exit matches its entry.
    let s = render_with::<f64, 16, 10>("onion, ten media", &src).stats;
    assert_eq!(
        (s.ior_stack_overflows, s.unmatched_exits, s.max_ior_stack),
        (0, 0, 10),
        "{s:?}"
    );
}

// ---------------------------------------------------------------------------------------------------
// More objects, lights or materials than the storage lent
// ---------------------------------------------------------------------------------------------------

const THREE_OF_EACH: &str = "snell 1
material a { lambert { color 1 } }
material b { lambert { color 1 } }
material c { lambert { color 1 } }
light { position 0 5 0 }
light { position 1 5 0 }
light { position 2 5 0 }
sphere { center 0 0 0 radius 1 material a }
sphere { center 3 0 0 radius 1 material b }
  sphere { center 6 0 0 radius 1 material c }
";

#[test]
fn more_statements_than_storage_are_located_too_many_errors() {
    let full = capacities(THREE_OF_EACH);
    assert_eq!(
        full,
        Capacities {
            objects: 3,
            materials: 3,
            lights: 3,
            textures: 0,
            triangle_uvs: 0,
        }
    );
    let with = |objects, materials, lights| Capacities {
        objects,
        materials,
        lights,
        textures: 0,
        triangle_uvs: 0,
    };
    let too_many = |what, capacity| ErrorKind::TooMany { what, capacity };
    for ty in ["f32", "f64", "fixed"] {
        let r = |caps| match ty {
            "f32" => refused_with::<f32>(THREE_OF_EACH, caps),
            "f64" => refused_with::<f64>(THREE_OF_EACH, caps),
            _ => refused_with::<Fixed>(THREE_OF_EACH, caps),
        };
        assert_eq!(
            r(with(2, 3, 3)),
            refusal(10, 3, too_many("objects", 2), "sphere")
        );
        assert_eq!(
            r(with(3, 2, 3)),
            refusal(4, 1, too_many("materials", 2), "material")
        );
        assert_eq!(
            r(with(3, 3, 2)),
            refusal(7, 1, too_many("lights", 2), "light")
        );
        assert_eq!(
            r(with(0, 0, 0)),
            refusal(2, 1, too_many("materials", 0), "material")
        );
    }
    assert!(props::with_snl::<f32, _>(THREE_OF_EACH, full, |_, _, _| ()).is_ok());
}

#[test]
fn more_nff_entities_than_storage_are_located_too_many_errors() {
    let src = "v\nfrom 0 -5 1\nat 0 0 0\nup 0 0 1\nangle 40\nhither 1\nresolution 8 8\n\
               l 1 1 1\nl 2 2 2\nf 1 0 0 1 0 100000 0 0\ns 0 0 0 1\ns 1 0 0 1\n\
               p 4 0 0 0 1 0 0 1 1 0 0 1 0\n";
    let full = nff_capacities(src);
    assert_eq!(
        (full.objects, full.lights, full.max_polygon_vertices),
        (4, 2, 4)
    );
    let err = |caps: NffCapacities| match props::with_nff::<f32, _>(src, caps, |_, _, _| ()) {
        Ok(()) => panic!("expected a refusal with {caps:?}"),
        Err(e) => {
            props::check_located(src, &e, "t.nff");
            (e.line, e.column, e.kind)
        }
    };
    let too_many = |what, capacity| ErrorKind::TooMany { what, capacity };
    assert_eq!(
        err(NffCapacities { objects: 1, ..full }),
        (12, 1, too_many("objects", 1))
    );
    assert_eq!(
        err(NffCapacities { lights: 1, ..full }),
        (9, 1, too_many("lights", 1))
    );
    // The polygon's two triangles do not fit in three object slots: refused at the polygon.
    assert_eq!(err(NffCapacities { objects: 3, ..full }).0, 13);
    assert!(props::with_nff::<f32, _>(src, full, |_, _, _| ()).is_ok());
}

#[test]
fn more_materials_than_an_object_can_index_are_refused() {
    // `Object::material` is a u16: the 65,537th material does not fit, whatever storage is lent.
    let n = u16::MAX as usize + 2;
    let mut src = String::from("snell 1\n");
    for i in 0..n {
        src.push_str(&format!("material m{i} {{ }}\n"));
    }
    let caps = capacities(&src);
    assert_eq!(caps.materials, n);
    assert_eq!(
        refused_with::<f32>(&src, caps),
        refusal(
            n + 1,
            1,
            ErrorKind::TooMany {
                what: "materials",
                capacity: 65536
            },
            "material"
        )
    );
}

// ---------------------------------------------------------------------------------------------------
// Parallel mirrors and glass: the depth bound, the ray stack and the per-pixel ray limit
// ---------------------------------------------------------------------------------------------------

/// The camera between two parallel mirrors, looking obliquely: every ray bounces until a bound stops it.
fn mirrors(color: f64, max_depth: u32) -> String {
    format!(
        "snell 1\nimage 4 4\ncamera {{ eye 0 0 0 look_at 1 0 2 up 0 1 0 fov 20 }}\nbackground 0.5\n\
         render {{ max_depth {max_depth} }}\n\
         material mirror {{ mirror {{ color {color} }} }}\n\
         plane {{ point 0 0 -1 normal 0 0 1 material mirror }}\n\
         plane {{ point 0 0 1 normal 0 0 -1 material mirror }}\n"
    )
}

#[test]
fn parallel_mirrors_stop_at_the_depth_bound() {
    // Perfect mirrors keep the throughput at 1: only the depth bound stops the path, after exactly
    // max_depth reflections, and each pixel prunes one child there. One child per hit: a stack of 1.
    for depth in [0u32, 8, 255] {
        for (ty, s) in stats_each("mirrors", &mirrors(1.0, depth), true) {
            let px = 16;
            assert_eq!(
                s.reflection_rays,
                px * depth as u64,
                "{ty} depth {depth}: {s:?}"
            );
            assert_eq!(s.pruned_depth, px, "{ty} depth {depth}: {s:?}");
            assert_eq!(
                (
                    s.pruned_contribution,
                    s.ray_stack_overflows,
                    s.max_ray_stack
                ),
                (0, 0, 1),
                "{ty} depth {depth}: {s:?}"
            );
        }
    }
    // Half-silvered mirrors: the contribution bound stops the path long before depth 255.
    for (ty, s) in stats_each("dim mirrors", &mirrors(0.5, 255), true) {
        assert_eq!(
            (s.pruned_contribution, s.pruned_depth),
            (16, 0),
            "{ty}: {s:?}"
        );
        assert!(s.reflection_rays < 16 * 16, "{ty}: {s:?}");
    }
}

/// Glass slabs between the mirrors: every glass surface splits a path in two.
fn glass_between_mirrors(max_depth: u32, min_contribution: f64) -> String {
    format!(
        "snell 1\nimage 3 3\ncamera {{ eye 0 0 0 look_at 0.3 0.1 2 up 0 1 0 fov 10 }}\nbackground 0.5\n\
         render {{ max_depth {max_depth} min_contribution {min_contribution} }}\n\
         material mirror {{ mirror {{ color 1 }} }}\n\
         material glass {{ dielectric {{ ior 1.5 }} }}\n\
         plane {{ point 0 0 -3 normal 0 0 1 material mirror }}\n\
         plane {{ point 0 0 3 normal 0 0 -1 material mirror }}\n\
         box {{ min -50 -50 1 max 50 50 2 material glass }}\n\
         box {{ min -50 -50 -2 max 50 50 -1 material glass }}\n"
    )
}

#[test]
fn a_ray_stack_of_max_depth_plus_one_never_overflows_and_a_smaller_one_counts() {
    let src = glass_between_mirrors(10, 0.0);
    // Depth-first with at most two children per hit needs max_depth + 1 entries (trace.rs).
    let s = render_with::<f32, 11, 8>("glass and mirrors, stack 11", &src).stats;
    assert_eq!((s.ray_stack_overflows, s.max_ray_stack), (0, 11), "{s:?}");
    assert_eq!(s.ray_limit_hits, 0, "{s:?}");
    let s = render_with::<f64, 11, 8>("glass and mirrors, stack 11", &src).stats;
    assert_eq!((s.ray_stack_overflows, s.max_ray_stack), (0, 11), "{s:?}");
    let s = render_with::<f32, 4, 8>("glass and mirrors, stack 4", &src).stats;
    assert!(s.ray_stack_overflows > 0, "{s:?}");
    assert_eq!(s.max_ray_stack, 4, "{s:?}");
    // Q16.16 throughputs round to zero sooner (pruned as carrying nothing), so its trees are smaller.
    let s = render_with::<Fixed, 2, 8>("glass and mirrors, stack 2", &src).stats;
    assert!(s.ray_stack_overflows > 0, "{s:?}");
}

#[test]
fn glass_between_mirrors_stops_at_the_per_pixel_ray_limit() {
    // Depth 255 and no contribution pruning: 2^256 - 1 segments per pixel but for the limit.
    let src = glass_between_mirrors(255, 0.0);
    for ty in ["f32", "f64"] {
        let s = if ty == "f32" {
            render::<f32>("glass and mirrors, depth 255", &src).stats
        } else {
            render::<f64>("glass and mirrors, depth 255", &src).stats
        };
        assert_eq!(s.ray_limit_hits, 9, "{ty}: {s:?}");
        let segments = s.primary_rays + s.reflection_rays + s.refraction_rays;
        assert_eq!(segments, 9 * MAX_RAYS_PER_PIXEL as u64, "{ty}: {s:?}");
    }
    // Q16.16 throughputs round to zero after a few Fresnel reflections, which prunes the tree sooner.
    let s = render::<Fixed>("glass and mirrors, depth 255", &src).stats;
    assert!(
        s.primary_rays + s.reflection_rays + s.refraction_rays <= 9 * MAX_RAYS_PER_PIXEL as u64
    );
    // Contribution pruning does not bound it either: perfect mirrors and clear glass keep the radiance
    // bound at 256 times the background, so branches down to 1/255/128 of the pixel are traced.
    let s = render::<f32>(
        "glass and mirrors, pruned",
        &glass_between_mirrors(255, 1.0 / 255.0),
    )
    .stats;
    assert_eq!(s.ray_limit_hits, 9, "{s:?}");
    assert!(s.pruned_contribution > 0, "{s:?}");
    // Up to depth 15 the whole tree fits in the limit: never reached.
    let s = render::<f32>(
        "glass and mirrors, depth 15",
        &glass_between_mirrors(15, 0.0),
    )
    .stats;
    assert_eq!(s.ray_limit_hits, 0, "{s:?}");
}

// ---------------------------------------------------------------------------------------------------
// Degenerate geometry
// ---------------------------------------------------------------------------------------------------

const H: &str = "snell 1\nmaterial m { lambert { color 0.8 } }\n";

#[test]
fn zero_area_and_zero_radius_shapes_are_refused_where_written() {
    let degenerate = |why| ErrorKind::Degenerate { why };
    let collinear = degenerate("triangle corners are collinear (zero area)");
    let src = format!("{H}triangle {{ a 0 0 0 b 1 1 1 c 2 2 2 material m }}\n");
    assert_eq!(refused::<f32>(&src), refusal(3, 1, collinear, "triangle"));
    assert_eq!(refused::<f64>(&src), refusal(3, 1, collinear, "triangle"));
    let src = format!("{H}triangle {{ a 1 2 3 b 1 2 3 c 0 0 0 material m }}\n");
    assert_eq!(refused::<Fixed>(&src), refusal(3, 1, collinear, "triangle"));
    let zero = ErrorKind::NotPositive { what: "radius" };
    for r in ["0", "-0", "-1"] {
        let src = format!("{H}sphere {{ center 0 0 0 radius {r} material m }}\n");
        assert_eq!(refused::<f32>(&src), refusal(3, 30, zero, r));
        let src = format!("{H}disk {{ center 0 0 0 normal 0 1 0 radius {r} material m }}\n");
        assert_eq!(refused::<f64>(&src), refusal(3, 41, zero, r));
    }
    // Denormal and tiny sizes: a radius whose square is zero in the type.
    let tiny = degenerate("sphere radius too small for the numeric type");
    let src = format!("{H}sphere {{ center 0 0 0 radius 1e-40 material m }}\n");
    assert_eq!(refused::<f32>(&src), refusal(3, 30, tiny, "1e-40"));
    let src = format!("{H}sphere {{ center 0 0 0 radius 1e-300 material m }}\n");
    assert_eq!(refused::<f64>(&src), refusal(3, 30, tiny, "1e-300"));
    // Q16.16 rounds it to zero.
    assert_eq!(refused::<Fixed>(&src), refusal(3, 30, zero, "1e-300"));
    // A triangle a few denormals across, a flat box, a zero normal.
    let src = format!("{H}triangle {{ a 0 0 0 b 1e-44 0 0 c 0 1e-44 0 material m }}\n");
    assert!(matches!(
        refused::<f32>(&src).kind,
        ErrorKind::Degenerate { .. }
    ));
    let src = format!("{H}box {{ min 0 0 0 max 1 0 1 material m }}\n");
    assert!(matches!(
        refused::<f32>(&src).kind,
        ErrorKind::Degenerate { .. }
    ));
    let src = format!("{H}plane {{ point 0 0 0 normal 0 -0 0 material m }}\n");
    assert_eq!(
        refused::<f64>(&src),
        refusal(3, 28, ErrorKind::ZeroVector { what: "normal" }, "0 -0 0")
    );
}

#[test]
fn coincident_and_overlapping_spheres_render() {
    let src =
        "snell 1\nimage 9 9\ncamera { eye 0 0.5 6 look_at 0 0 0 fov 35 }\nbackground 0.4 0.5 0.6\n\
               light { position 4 6 5 intensity 0.8 }\n\
               material glass { dielectric { ior 1.5 absorption 0.8 } }\n\
               material water { dielectric { ior 1.33 absorption 0.9 0.9 0.7 } }\n\
               material red { lambert { color 0.9 0.1 0.1 } }\n\
               material blue { lambert { color 0.1 0.1 0.9 } }\n\
               sphere { center -1 0 0 radius 1 material glass }\n\
               sphere { center -1 0 0 radius 1 material glass }\n\
               sphere { center -1 0 0 radius 1 material water }\n\
               sphere { center 1 0 0 radius 1 material red }\n\
               sphere { center 1 0 0 radius 1 material blue }\n\
               sphere { center 0 0 -1 radius 1.2 material water }\n\
               sphere { center 0.5 0 -1 radius 1 material glass }\n\
               plane { point 0 -1 0 normal 0 1 0 material red }\n";
    for (ty, s) in stats_each("coincident spheres", src, true) {
        // The coincident glass and water shells are entered and left in whatever order rounding picks,
        // so some exits find no entry; what matters is that the renderer copes and counts.
        assert!(s.refraction_rays > 0 && s.shadow_rays > 0, "{ty}: {s:?}");
        assert_eq!(s.crossing_limit_hits, 0, "{ty}: {s:?}");
    }
    // The coincident opaque spheres: a pixel shows one of the two colours, never a blend or NaN.
    let img = render::<f64>("coincident spheres", src);
    let p = img.pixel(6, 4);
    assert!(
        (p.r > 4.0 * p.b) != (p.b > 4.0 * p.r),
        "pixel on the coincident opaque spheres is {p:?}"
    );
}

#[test]
fn coplanar_overlapping_polygons_render() {
    let src = "snell 1\nimage 8 8\ncamera { eye 0 0 5 look_at 0 0 0 fov 40 }\n\
               light { position 0 0 5 }\n\
               material red { lambert { color 1 0 0 } }\n\
               material green { lambert { color 0 1 0 } }\n\
               parallelogram { corner -1.5 -1.5 0 u 2 0 0 v 0 2 0 material red }\n\
               parallelogram { corner -0.5 -0.5 0 u 2 0 0 v 0 2 0 material green }\n\
               triangle { a -1.5 -1.5 0 b 1.5 -1.5 0 c 0 1.5 0 material green }\n\
               triangle { a -1.5 -1.5 0 b 1.5 -1.5 0 c 0 1.5 0 material red }\n\
               disk { center 0 0 0 normal 0 0 1 radius 0.5 material red }\n";
    for (ty, s) in stats_each("coplanar polygons", src, true) {
        assert!(s.shadow_rays > 0, "{ty}: {s:?}");
    }
    // In the overlap a pixel is pure red or pure green (one surface wins), lit as the light is
    // straight above.
    let img = render::<f32>("coplanar polygons", src);
    for y in 3..5 {
        for x in 3..5 {
            let p = img.pixel(x, y);
            assert!(
                p.b == 0.0 && (p.r == 0.0) != (p.g == 0.0),
                "({x}, {y}): {p:?}"
            );
        }
    }
}

/// The primary ray of a 1x1 image from `eye` towards `look_at`, and what it hits, in `R`.
fn single_ray<R: Real>(src: &str) -> Option<(f64, [f64; 3], f64)> {
    props::with_snl::<R, _>(src, capacities(src), |scene, _, _| {
        let r: Renderer<R> = Renderer::new(scene).unwrap();
        let ray = r.camera_rays(1, 1).unwrap().ray(0, 0);
        r.intersect(&ray, R::INFINITY).map(|(h, _)| {
            (
                h.t.to_f64(),
                [h.p.x.to_f64(), h.p.y.to_f64(), h.p.z.to_f64()],
                h.p_error.max_elem().to_f64(),
            )
        })
    })
    .unwrap()
}

#[test]
fn a_ray_exactly_tangent_to_a_sphere_renders_and_any_hit_is_at_the_tangent_point() {
    // The eye is level with the sphere's top: the one ray grazes it at (0, 1, 0).
    let src = "snell 1\nimage 1 1\ncamera { eye 0 1 5 look_at 0 1 0 fov 30 }\nbackground 0.5\n\
               light { position 0 5 0 }\n\
               material glass { dielectric { ior 1.5 } highlight { ks 1 exponent 50 } }\n\
               sphere { center 0 0 0 radius 1 material glass }\n";
    fn check<R: Real>(src: &str) {
        if let Some((t, p, err)) = single_ray::<R>(src) {
            // A grazing hit: the double root at the tangent point, within rounding.
            let tol = 1e-2f64.max(err * 4.0);
            assert!((t - 5.0).abs() < 0.05, "{}: t = {t}", R::NAME);
            assert!(
                p[0].abs() < tol && (p[1] - 1.0).abs() < tol,
                "{}: {p:?}",
                R::NAME
            );
        }
        render::<R>("tangent", src);
    }
    check::<f32>(src);
    check::<f64>(src);
    check::<Fixed>(src);
    // Looking straight down the axis at a sphere that touches the eye's line in one point.
    let src = "snell 1\nimage 3 3\ncamera { eye 0 1 5 look_at 0 1 -5 fov 1e-3 }\n\
               material m { mirror { color 1 } }\nsphere { center 0 0 0 radius 1 material m }\n\
               sphere { center 0 2 0 radius 1 material m }\n";
    stats_each("between two tangent spheres", src, true);
}

#[test]
fn rays_along_an_edge_hit_the_edge_or_pass_along_the_plane() {
    // Two triangles sharing the diagonal of a square; the ray meets the diagonal exactly: watertight
    // edges mean it hits one of them, in every type.
    let square = "snell 1\nimage 1 1\ncamera { eye 0 0 5 look_at 0 0 0 fov 30 }\n\
                  material m { lambert { color 1 } }\n\
                  triangle { a -1 -1 0 b 1 -1 0 c 1 1 0 material m }\n\
                  triangle { a -1 -1 0 b 1 1 0 c -1 1 0 material m }\n";
    assert!(single_ray::<f32>(square).is_some());
    assert!(single_ray::<f64>(square).is_some());
    assert!(single_ray::<Fixed>(square).is_some());
    // A ray in the plane of a triangle, along its edge: a miss or an edge hit, never NaN.
    let along = "snell 1\nimage 3 3\ncamera { eye -5 0 0 look_at 0 0 0 up 0 1 0 fov 1 }\n\
                 light { position 0 3 3 }\n\
                 material m { lambert { color 1 } mirror { color 0.5 } }\n\
                 triangle { a -1 0 0 b 1 0 0 c 0 1 0 material m }\n\
                 parallelogram { corner -1 -1 0 u 2 0 0 v 0 1 0 material m }\n\
                 box { min 1 0 -1 max 2 1 1 material m }\n";
    stats_each("along an edge", along, true);
    // Along a box's edge and face.
    let box_edge = "snell 1\nimage 3 3\ncamera { eye -5 1 1 look_at 0 1 1 fov 1e-2 }\n\
                    material glass { dielectric { ior 1.5 } }\n\
                    box { min 0 0 0 max 1 1 1 material glass }\n";
    stats_each("along a box edge", box_edge, true);
}

// ---------------------------------------------------------------------------------------------------
// Extreme values
// ---------------------------------------------------------------------------------------------------

/// A small scene with every kind of surface, scaled by `scale` (positions and sizes; not directions).
fn scaled(scale: f64) -> String {
    let f = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{:e}", x * scale))
            .collect::<Vec<_>>()
            .join(" ")
    };
    format!(
        "snell 1\nimage 12 12\ncamera {{ eye {} look_at {} fov 40 }}\n\
         light {{ position {} intensity 0.8 }}\n\
         material m {{ lambert {{ color 0.8 0.5 0.3 }} highlight {{ ks 0.5 exponent 20 }} }}\n\
         material g {{ dielectric {{ ior 1.5 }} }}\n\
         material p {{ lambert {{ color 0.5 }} mirror {{ color 0.3 }} }}\n\
         sphere {{ center {} radius {} material g }}\n\
         sphere {{ center {} radius {} material m }}\n\
         plane {{ point {} normal 0 1 0 material p }}\n\
         triangle {{ a {} b {} c {} material m }}\n\
         box {{ min {} max {} material g }}\n\
         cylinder {{ base {} apex {} radius {} material m }}\n",
        f(&[0.0, 1.0, 5.0]),
        f(&[0.0, 0.0, 0.0]),
        f(&[5.0, 5.0, 5.0]),
        f(&[0.0, 0.0, 0.0]),
        f(&[1.0]),
        f(&[1.2, 0.0, -1.0]),
        f(&[0.7]),
        f(&[0.0, -1.0, 0.0]),
        f(&[-2.0, -1.0, -3.0]),
        f(&[2.0, -1.0, -3.0]),
        f(&[0.0, 2.0, -3.0]),
        f(&[-2.0, -1.0, 0.5]),
        f(&[-1.2, 0.0, 1.2]),
        f(&[1.5, -1.0, 1.0]),
        f(&[1.5, 0.5, 1.0]),
        f(&[0.3]),
    )
}

/// The fraction of pixels of `a` and `b` that agree to within `tol` in every channel.
fn agreement(a: &[[f64; 3]], b: &[[f64; 3]], tol: f64) -> f64 {
    let same = a
        .iter()
        .zip(b)
        .filter(|(p, q)| (0..3).all(|c| (p[c] - q[c]).abs() <= tol))
        .count();
    same as f64 / a.len() as f64
}

#[test]
fn huge_and_tiny_scenes_within_the_float_range_render_like_the_unit_scene() {
    // Shading is scale-invariant here (lights do not fall off), so a scaled scene renders the same image
    // but for pixels on edges.
    let unit32 = render::<f32>("unit", &scaled(1.0)).to_f64();
    let unit64 = render::<f64>("unit", &scaled(1.0)).to_f64();
    for s in [1e-15, 1e-5, 1e5, 1e17] {
        let img = render::<f32>("scaled", &scaled(s)).to_f64();
        let a = agreement(&img, &unit32, 0.02);
        assert!(a >= 0.9, "f32 at scale {s:e}: {a}");
    }
    for s in [1e-70, 1e-30, 1e30, 1e70] {
        let img = render::<f64>("scaled", &scaled(s)).to_f64();
        let a = agreement(&img, &unit64, 0.02);
        assert!(a >= 0.9, "f64 at scale {s:e}: {a}");
    }
    // Beyond about 1e77 (below 1e-77) the fourth powers in a triangle's set-up overflow (underflow)
    // even in f64: refused at the triangle (as having no area), not rendered into nothing.
    for s in [1e-140, 1e100] {
        let r = refused::<f64>(&scaled(s));
        assert_eq!(
            (r.line, r.column, r.found.as_str()),
            (11, 1, "triangle"),
            "{s:e}"
        );
    }
}

#[test]
fn coordinates_beyond_the_float_range_are_refused_where_written() {
    // At 1e19 the squares of distances overflow f32: the scene would render as background only.
    let out_of = |ty| ErrorKind::OutOfRange { ty };
    let src = scaled(1e19);
    assert_eq!(refused::<f32>(&src), refusal(3, 18, out_of("f32"), "1e19"));
    render::<f64>("scaled 1e19", &src);
    let src = format!("{H}sphere {{ center 1e38 0 0 radius 1 material m }}\n");
    assert_eq!(refused::<f32>(&src), refusal(3, 17, out_of("f32"), "1e38"));
    assert_eq!(
        refused::<Fixed>(&src),
        refusal(3, 17, out_of("fixed"), "1e38")
    );
    let src = format!("{H}light {{ position 0 1e38 0 }}\n");
    assert_eq!(refused::<f32>(&src), refusal(3, 20, out_of("f32"), "1e38"));
    let src = format!("{H}light {{ position 0 1e160 0 }}\n");
    assert_eq!(refused::<f64>(&src), refusal(3, 20, out_of("f64"), "1e160"));
    // Fixed point: inside its number range but outside the working range of coordinates.
    let src = format!("{H}sphere {{ center 5000 0 0 radius 1 material m }}\n");
    assert!(matches!(refused::<Fixed>(&src).kind, ErrorKind::Limit(_)));
    for bad in ["nan", "inf", "-inf", "1e999"] {
        let src = format!("{H}sphere {{ center 0 {bad} 0 radius 1 material m }}\n");
        let r = refused::<f64>(&src);
        assert_eq!((r.line, r.column), (3, 19), "{bad}: {r:?}");
    }
}

#[test]
fn denormal_coordinates_and_negative_zero_render_as_zero_does() {
    let base = "snell 1\nimage 8 8\ncamera { eye 0 1 5 look_at 0 0 0 up 0 1 0 fov 40 }\n\
                light { position 0 5 5 intensity 1 }\n\
                material m { lambert { color 0.8 } highlight { ks 0.5 exponent 10 } }\n\
                material g { dielectric { ior 1.5 absorption 0.9 } }\n\
                sphere { center 0 0 0 radius 1 material g }\n\
                sphere { center 0 0 0 radius 0.5 material m }\n\
                plane { point 0 -1 0 normal 0 1 0 material m }\n";
    let zeros = base
        .replace("eye 0 1 5", "eye -0 1 5")
        .replace("look_at 0 0 0", "look_at -0 -0 -0")
        .replace("up 0 1 0", "up -0 1 -0")
        .replace("center 0 0 0", "center -0 -0 -0")
        .replace("normal 0 1 0", "normal -0 1 -0");
    assert_ne!(zeros, base);
    fn same<R: Real>(a: &str, b: &str, what: &str) {
        let (x, y) = (render::<R>(what, a), render::<R>(what, b));
        assert_eq!(x.to_f64(), y.to_f64(), "{what} ({})", R::NAME);
        assert_eq!(x.stats, y.stats, "{what} ({})", R::NAME);
    }
    same::<f32>(base, &zeros, "-0");
    same::<f64>(base, &zeros, "-0");
    same::<Fixed>(base, &zeros, "-0");
    // Denormal offsets (in f32; tiny but normal in f64) change nothing visible.
    let denormal = base
        .replace("eye 0 1 5", "eye 1e-40 1 5")
        .replace("center 0 0 0", "center 1e-41 -1e-42 1e-45")
        .replace("normal 0 1 0", "normal 1e-40 1 -1e-40");
    let (a, b) = (
        render::<f32>("denormal", base).to_f64(),
        render::<f32>("denormal", &denormal).to_f64(),
    );
    assert!(agreement(&a, &b, 1e-3) >= 0.95);
    render::<f64>("denormal", &denormal);
    // Denormal colours, weights and exponents: finite, pruned or black.
    let dim = "snell 1\nimage 4 4\nambient 1e-40\nbackground 1e-45\n\
               light { position 0 5 5 intensity 1e-40 }\n\
               material m { lambert { color 1e-40 ka 1e-40 } highlight { ks 1e-40 exponent 1e-40 } \
               mirror { color 1e-40 weight 1e-40 } }\n\
               material g { dielectric { ior 1.0000001 absorption 1e-40 weight 1e-40 } }\n\
               sphere { center 0 0 0 radius 1 material g }\n\
               plane { point 0 -1 0 normal 0 1 0 material m }\n";
    stats_each("denormal values", dim, false);
}

#[test]
fn huge_and_tiny_fields_of_view_render_and_degenerate_ones_are_refused() {
    let view = |fov: &str| {
        format!(
            "snell 1\nimage 6 4\ncamera {{ eye 0 0 5 look_at 0 0 0 fov {fov} }}\nbackground 0.2\n\
             light {{ position 3 3 3 }}\nmaterial m {{ lambert {{ color 0.9 0.6 0.3 }} }}\n\
             sphere {{ center 0 0 0 radius 1 material m }}\n\
             plane {{ point 0 -1 0 normal 0 1 0 material m }}\n"
        )
    };
    for fov in ["179.999", "179", "1e-3", "1e-20"] {
        stats_each(fov, &view(fov), fov != "1e-20");
    }
    // Q16.16 rounds 1e-20 to 0: refused rather than rendered.
    assert_eq!(refused::<Fixed>(&view("1e-20")).kind, ErrorKind::BadFov);
    // A tiny field of view sees one point: every pixel the same colour.
    let img = render::<f64>("fov 1e-20", &view("1e-20")).to_f64();
    assert!(img.iter().all(|p| p == &img[0]), "{img:?}");
    for fov in ["0", "-0", "180", "-10", "1000"] {
        assert_eq!(
            refused::<f32>(&view(fov)),
            refusal(3, 38, ErrorKind::BadFov, fov),
            "fov {fov}"
        );
    }
    // A field of view that is positive in f64 but zero in f32 (underflow).
    assert_eq!(refused::<f32>(&view("1e-50")).kind, ErrorKind::BadFov);
    // The NFF view.
    let nff = |angle: &str| {
        format!(
            "v\nfrom 0 -5 0\nat 0 0 0\nup 0 0 1\nangle {angle}\nhither 1\nresolution 4 4\n\
             l 1 -3 2\nf 1 0 0 1 0 100000 0 0\ns 0 0 0 1\n"
        )
    };
    for angle in ["0", "180", "-1"] {
        let src = nff(angle);
        let e = props::with_nff::<f32, _>(&src, nff_capacities(&src), |_, _, _| ()).unwrap_err();
        props::check_located(&src, &e, "t.nff");
        assert_eq!((e.line, e.column, e.kind), (5, 7, ErrorKind::BadFov));
    }
    let src = nff("179.9");
    props::with_nff::<f32, _>(&src, nff_capacities(&src), |scene, w, h| {
        render_scene::<f32, 16, 8>("nff angle 179.9", scene, w, h)
    })
    .unwrap();
}

#[test]
fn cameras_that_cannot_look_are_refused() {
    let cam = |c: &str| format!("snell 1\ncamera {{ {c} }}\n");
    let r = refused::<f64>(&cam("eye 1 2 3 look_at 1 2 3"));
    assert_eq!(r.kind, ErrorKind::CameraDirection);
    let r = refused::<f64>(&cam("eye 0 0 5 look_at 0 0 0 up 0 0 1"));
    assert_eq!(r, refusal(2, 37, ErrorKind::CameraUp, "0 0 1"));
    let r = refused::<f32>(&cam("eye 0 0 0 look_at 1e-46 0 0"));
    assert_eq!(r.kind, ErrorKind::CameraDirection);
}

#[test]
fn a_light_inside_an_opaque_object_lights_nothing_and_inside_glass_shines_through() {
    let scene = |light: &str, sphere: &str| {
        format!(
            "snell 1\nimage 8 8\ncamera {{ eye 0 2 6 look_at 0 0 0 fov 50 }}\n{light}\n\
             material m {{ lambert {{ color 0.8 ka 1 }} }}\n\
             material glass {{ dielectric {{ ior 1.5 absorption 0.8 }} }}\n\
             sphere {{ center 0 0.5 0 radius 1 material {sphere} }}\n\
             plane {{ point 0 -1 0 normal 0 1 0 material m }}\n"
        )
    };
    let inside = "light { position 0 0.5 0 intensity 1 }";
    let on = "light { position 0 1.5 0 intensity 1 }";
    for ty in ["f32", "f64", "fixed"] {
        let px = |src: &str| match ty {
            "f32" => render::<f32>(ty, src).to_f64(),
            "f64" => render::<f64>(ty, src).to_f64(),
            _ => render::<Fixed>(ty, src).to_f64(),
        };
        // Opaque: every shadow ray towards the light meets the sphere; the sphere's own surface faces
        // away from it. The image is the unlit one, bit for bit (Lambert only: no children, so the
        // light's share of the radiance bound prunes nothing).
        assert_eq!(px(&scene(inside, "m")), px(&scene("", "m")), "{ty}");
        // Glass: the light reaches the floor through it.
        let lit: f64 = px(&scene(inside, "glass")).iter().map(|p| p[0]).sum();
        let unlit: f64 = px(&scene("", "glass")).iter().map(|p| p[0]).sum();
        assert!(lit > unlit, "{ty}: {lit} <= {unlit}");
        // A light exactly on the surfaces renders too.
        px(&scene(on, "glass"));
        px(&scene(on, "m"));
    }
}

#[test]
fn a_camera_inside_glass_counts_unmatched_exits() {
    let src = "snell 1\nimage 5 5\ncamera { eye 0 0 0 look_at 0 0 -1 fov 60 }\nbackground 0.3\n\
               material glass { dielectric { ior 1.5 absorption 0.7 } }\n\
               material m { lambert { color 0.8 } }\n\
               sphere { center 0 0 0 radius 2 material glass }\n\
               box { min -10 -10 -10 max 10 -3 10 material m }\n";
    for (ty, s) in stats_each("camera in glass", src, true) {
        // Every primary ray leaves a medium it never entered: at least one unmatched exit a pixel.
        assert!(s.unmatched_exits >= 25, "{ty}: {s:?}");
    }
    // The same camera inside two nested media and at the shared centre of both.
    let nested = src.replace(
        "box {",
        "material water { dielectric { ior 1.33 } }\nsphere { center 0 0 0 radius 1 material water }\nbox {",
    );
    for (ty, s) in stats_each("camera in nested glass", &nested, true) {
        assert!(s.unmatched_exits >= 50, "{ty}: {s:?}");
    }
}

#[test]
fn a_camera_exactly_on_a_surface_renders() {
    for (eye, at) in [
        ("0 0 1", "0 0 5"),
        ("0 0 1", "0 0 -5"),
        ("0 0 1", "3 0 1"),
        ("3 -1 0", "0 -1 -3"),
        ("-1 -1 -1", "0 0 0"),
    ] {
        let src = format!(
            "snell 1\nimage 4 4\ncamera {{ eye {eye} look_at {at} fov 60 }}\nbackground 0.3\n\
             light {{ position 2 3 4 }}\n\
             material glass {{ dielectric {{ ior 1.5 }} }}\n\
             material m {{ lambert {{ color 0.8 }} mirror {{ color 0.2 }} }}\n\
             sphere {{ center 0 0 0 radius 1 material glass }}\n\
             plane {{ point 0 -1 0 normal 0 1 0 material m }}\n\
             box {{ min -1 -1 -1 max -0.5 -0.5 -0.5 material m }}\n"
        );
        stats_each(&format!("eye {eye} on a surface"), &src, true);
    }
}

#[test]
fn energy_beyond_the_float_range_is_counted_not_hidden() {
    // Weights are not capped (a mirror of weight 10 makes light): a radiance that overflows the type is
    // replaced by black and counted, never a NaN or infinite pixel. The radiance bound is then infinite,
    // which is how a caller can tell before rendering.
    let src = "snell 1\nimage 2 2\nbackground 1e18\nrender { max_depth 40 }\n\
               material mirror { mirror { color 1e18 weight 1e18 } }\n\
               plane { point 0 0 -1 normal 0 0 1 material mirror }\n\
               plane { point 0 0 1 normal 0 0 -1 material mirror }\n\
               camera { eye 0 0 0 look_at 1 0 1 fov 10 }\n";
    props::with_snl::<f32, _>(src, capacities(src), |scene, w, h| {
        let r: Renderer<f32> = Renderer::new(scene).unwrap();
        assert!(!r.radiance_bound().is_finite());
        let rays = r.camera_rays(w, h).unwrap();
        let mut stats = Stats::default();
        let mut px = vec![Rgb::BLACK; (w * h) as usize];
        r.render_span(&rays, 0, 0, &mut px[..w as usize], &mut stats);
        r.render_span(&rays, 0, 1, &mut px[w as usize..], &mut stats);
        assert!(px.iter().all(|p| p.is_finite()), "{px:?}");
        assert_eq!(stats.non_finite_samples, 4, "{stats:?}");
    })
    .unwrap();
}
