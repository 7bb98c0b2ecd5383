//! The NFF reader on the SPD scenes and on hand-written files: counts, the mapping to Snell's scene,
//! token-stream leniency, triangulation, and every error with its exact location.

mod common;

use std::path::PathBuf;

use common::{nff_error, nff_report, nff_report_as, parse_nff, parse_nff_with, with_nff};
use snell_core::{FieldOfView, Lobe, Real, Rgb, Shape, Vec3};
use snell_dsl::{nff_capacities, NffCapacities, ParsedNff};

/// The SPD scenes shipped with the tests (`tests/data/nff`, described in
/// `/work/shared/scenes/nff/README.md`): primitives, objects (a polygon of `n` vertices gives `n - 2`
/// triangles), materials used, lights, and polygons skipped for having no area.
const SPD: &[(&str, [usize; 5])] = &[
    ("balls1", [11, 12, 2, 3, 0]),
    ("balls2", [92, 93, 2, 3, 0]),
    ("mount1", [12, 12, 2, 1, 0]),
    ("tetra2", [16, 16, 1, 1, 0]),
    ("tree1", [7, 8, 2, 7, 0]),
    // Four `pp` of the spout's tip have collinear vertices; the first `f` is never used.
    ("teapot1", [57, 54, 2, 2, 4]),
    // 145 quadrilaterals and two concave faces of 144 vertices: 145 * 2 + 2 * 142.
    ("gears1", [147, 574, 2, 5, 0]),
    ("jacks1", [9, 9, 1, 1, 0]),
];

fn data(name: &str) -> String {
    let path: PathBuf = [
        env!("CARGO_MANIFEST_DIR"),
        "../tests/data/nff",
        &format!("{name}.nff"),
    ]
    .iter()
    .collect();
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A view (lines 1 to 7) and a material (line 8): the entity under test goes on line 9.
const HEAD: &str = "v\nfrom 0 -5 1\nat 0 0 0\nup 0 0 1\nangle 40\nhither 1\nresolution 64 48\n\
                    f 1 1 1 1 0 100000 0 0\n";

fn line9(entity: &str) -> String {
    nff_error(&format!("{HEAD}{entity}\n"))
}

/// Parses `src` (which must succeed) as `R` and hands the result to `f`.
fn inspect<R: Real, T>(src: &str, f: impl FnOnce(&ParsedNff<'_, R>) -> T) -> T {
    let caps = nff_capacities(src);
    with_nff::<R, T>(src, caps, caps.objects, f)
        .unwrap_or_else(|e| panic!("{}", e.report("t.nff", src)))
}

#[test]
fn every_spd_scene_parses() {
    for &(name, [primitives, objects, materials, lights, skipped]) in SPD {
        let src = data(name);
        let caps = nff_capacities(&src);
        for (ty, r) in [
            ("f32", parse_nff::<f32>(&src)),
            ("f64", parse_nff::<f64>(&src)),
        ] {
            let s = r.unwrap_or_else(|e| panic!("{name} {ty}: {}", e.report(name, &src)));
            let what = format!("{name} {ty}: {s:?}");
            assert_eq!(
                (s.width, s.height),
                if name == "jacks1" {
                    (256, 256)
                } else {
                    (512, 512)
                }
            );
            assert_eq!(
                [s.primitives, s.objects, s.materials, s.lights, s.skipped],
                [primitives, objects, materials, lights, skipped],
                "{what}"
            );
            // Every object names its primitive, in file order; only the skipped ones give none.
            assert_eq!(s.primitive_of.len(), s.objects, "{what}");
            assert!(s.primitive_of.windows(2).all(|w| w[0] <= w[1]), "{what}");
            let mut distinct = s.primitive_of.clone();
            distinct.dedup();
            assert_eq!(distinct.len() + s.skipped, s.primitives, "{what}");
            assert!(s.primitive_of.iter().all(|&p| (p as usize) < s.primitives));
            assert!(
                caps.objects >= s.objects && caps.materials >= s.materials,
                "{caps:?}"
            );
            assert_eq!(caps.lights, s.lights);
        }
    }
}

#[test]
fn spd_scenes_parse_in_fixed_point() {
    // Outside the working range of fixed point: an error at the object.
    let src = format!("{HEAD}s 2000 0 0 1\n");
    let e = nff_report_as::<snell_core::Fixed>(&src);
    assert!(
        e.starts_with("t.nff:9:1: error: outside the fixed working range"),
        "{e}"
    );
    for &(name, [primitives, objects, ..]) in SPD {
        let src = data(name);
        // SPD's "no highlight" Shine of 100000 is beyond fixed point's range: it is never converted.
        let s = parse_nff::<snell_core::Fixed>(&src)
            .unwrap_or_else(|e| panic!("{}", e.report(name, &src)));
        assert_eq!((s.primitives, s.objects), (primitives, objects), "{name}");
    }
}

#[test]
fn spd_scenes_convert_as_documented() {
    // jacks1: `c` on one line, 6 spheres, one light, `f 0.737 0.561 0.561 0.7 0.7 11.1434 0 1`.
    inspect::<f64, _>(&data("jacks1"), |p| {
        let s = &p.scene;
        assert_eq!(s.background, Rgb::new(0.2, 0.05, 0.2));
        assert_eq!(s.camera.eye, Vec3::new(0.0, 0.0, -8.0));
        assert_eq!(s.camera.up, Vec3::new(0.0, 1.0, 0.0));
        assert_eq!(s.camera.fov, FieldOfView::NffCenters(25.0));
        assert_eq!(s.lights[0].intensity, Rgb::splat(1.0));
        assert_eq!(s.ambient, Rgb::splat(0.1));
        let Shape::Cone(c) = s.objects[0].shape else {
            panic!("{:?}", s.objects[0])
        };
        assert_eq!((c.r0, c.r1, c.inside_out), (0.075, 0.075, false));
        assert!(matches!(s.objects[3].shape, Shape::Sphere(sp) if sp.radius == 0.15));
        let m = s.materials[0].components();
        assert_eq!(m.len(), 3, "{m:?}");
    });
    // teapot1: `pp` become smooth triangles.
    inspect::<f32, _>(&data("teapot1"), |p| {
        let smooth = p
            .scene
            .objects
            .iter()
            .filter(|o| matches!(o.shape, Shape::SmoothTriangle(_)))
            .count();
        assert_eq!(smooth, 52);
    });
}

#[test]
fn token_stream_oddities() {
    // `b` before `v`, the view's keys on one line, `ior 0` on an opaque material, `c` on one line and
    // on three, `-0` and `1.11022e-16`, CRLF line ends, comments inside an entity, a light after the
    // objects.
    let src = "# SPD-like\r\nb 0.078 0.361 0.753\r\nv from 2.1 1.3 1.7 at 0 0 0 up 0 0 1 angle 45 \
               hither 0.01 resolution 32 24\r\nf 1 0.9 0.7 0.5 0.5 3.0827 0 0\r\n\
               c 0 0 0 0.1 0 0 1 0.1\r\nc\r\n0 0 1 0.1 # base\r\n0 0 2 0.05\r\n\
               s -0 0.172546 1.11022e-16 0.166667\ns 0 0 -0 -0.5 l 4 3 2\n";
    let [a, b] = [
        parse_nff::<f32>(src).map(|s| (s.objects, s.materials, s.lights, s.width, s.height)),
        parse_nff::<f64>(src).map(|s| (s.objects, s.materials, s.lights, s.width, s.height)),
    ];
    assert_eq!(a, Ok((4, 1, 1, 32, 24)));
    assert_eq!(b, a);
    inspect::<f64, _>(src, |p| {
        let o = p.scene.objects;
        let Shape::Cone(c) = o[1].shape else {
            panic!("{:?}", o[1])
        };
        assert_eq!((c.base, c.r0, c.r1), (Vec3::new(0.0, 0.0, 1.0), 0.1, 0.05));
        let Shape::Sphere(s) = o[2].shape else {
            panic!("{:?}", o[2])
        };
        assert_eq!(s.center, Vec3::new(-0.0, 0.172546, 1.11022e-16));
        // A negative radius (inside visible) is read as its absolute value: Snell is two-sided.
        assert!(matches!(o[3].shape, Shape::Sphere(s) if s.radius == 0.5));
        assert_eq!(p.scene.background, Rgb::new(0.078, 0.361, 0.753));
    });
    // The view after the objects, the keys in another order, no `hither`.
    let src = "f 1 1 1 1 0 100000 0 0\ns 0 0 0 1\nl 1 1 1\n\
               v resolution 8 4 angle 30 up 0 1 0 at 0 0 0 from 0 0 5\n";
    assert_eq!(
        parse_nff::<f32>(src).map(|s| (s.width, s.height, s.objects)),
        Ok((8, 4, 1))
    );
    // The same file with CRLF line ends reads the same.
    let balls = data("balls1");
    assert_eq!(
        parse_nff::<f64>(&balls.replace('\n', "\r\n")).unwrap(),
        parse_nff::<f64>(&balls).unwrap()
    );
    // A byte-order mark.
    assert!(parse_nff::<f32>(&format!("\u{feff}{balls}")).is_ok());
}

#[test]
fn fill_maps_to_weighted_lobes() {
    let src = format!(
        "{HEAD}f 1 0.5 0.25 0.6 0.3 20 0.4 1.5\ns 0 0 0 1\n\
         f 0.2 0.2 0.2 0 0.5 100000 0 0\ns 2 0 0 1\n\
         f 1 1 1 0 0 100000 0.9 1.33\ns 4 0 0 1\n"
    );
    inspect::<f64, _>(&src, |p| {
        let m = p.scene.materials;
        assert_eq!(m.len(), 3);
        let c = m[0].components();
        assert_eq!(c.len(), 4);
        assert_eq!(c[0].weight, 0.6);
        assert_eq!(
            c[0].lobe,
            Lobe::Lambert {
                color: Rgb::new(1.0, 0.5, 0.25),
                ka: 1.0
            }
        );
        assert_eq!(
            (c[1].weight, c[1].lobe),
            (0.3, Lobe::Mirror { color: Rgb::WHITE })
        );
        assert_eq!(
            (c[2].weight, c[2].lobe),
            (0.3, Lobe::Highlight { exponent: 20.0 })
        );
        let (w, d) = m[0].dielectric().unwrap();
        assert_eq!(
            (w, d.ior, d.absorption, d.priority),
            (0.4, 1.5, Rgb::WHITE, 0)
        );
        // Kd 0: no Lambert; Shine 100000: no highlight; T 0: no dielectric, `ior 0` ignored.
        let c = m[1].components();
        assert_eq!(c.len(), 1);
        assert_eq!(
            (c[0].weight, c[0].lobe),
            (0.5, Lobe::Mirror { color: Rgb::WHITE })
        );
        // Pure glass.
        assert_eq!(m[2].components().len(), 1);
        assert_eq!(
            m[2].dielectric().map(|(w, d)| (w, d.ior)),
            Some((0.9, 1.33))
        );
        let uses: Vec<u16> = p.scene.objects.iter().map(|o| o.material).collect();
        assert_eq!(uses, [0, 1, 2]);
    });
}

#[test]
fn materials_are_stored_when_used_and_deduplicated_against_the_recent_ones() {
    let a = "f 1 0 0 1 0 100000 0 0\n";
    let b = "f 0 1 0 1 0 100000 0 0\n";
    let s = "s 0 0 0 1\n";
    let count = |body: String| {
        parse_nff::<f32>(&format!("{HEAD}{body}"))
            .unwrap()
            .materials
    };
    // HEAD's own `f` is never used.
    assert_eq!(count(format!("{a}{s}{a}{s}{a}{s}")), 1);
    // `a` is one of the last eight materials stored when it comes back.
    assert_eq!(count(format!("{a}{s}{b}{s}{a}{s}")), 2);
    assert_eq!(count(format!("{a}{b}{s}")), 1);
    assert_eq!(count(format!("{a}{s}{b}{a}{s}")), 1);
    // Nine materials in turn: each has been pushed out of the last eight when it comes back.
    let nine: String = (0..18)
        .map(|i| format!("f {} 0 0 1 0 100000 0 0\n{s}", (i % 9) as f64 / 10.0))
        .collect();
    assert_eq!(count(nine), 18);
    assert_eq!(count(String::new()), 0);
    // `-0` and `0` are the same value.
    assert_eq!(
        count(format!("{a}{s}{}{s}", a.replacen(" 0 0\n", " 0 -0\n", 1))),
        1
    );
}

#[test]
fn a_cycle_of_a_few_materials_never_runs_out_of_material_indices() {
    // SPD's `lattice -s 25` writes 68,277 `f`, cycling through four materials (a sphere, then a
    // cylinder along each axis): more than the 65,536 that `Object::material` can index, were each `f`
    // stored. Read as the four materials they are, the file fits.
    let fills = [
        "f 0.9 0.9 0.9 0.5 0.5 3.0827 0 0",
        "f 0.9 0.1 0.1 0.99 0 100000 0 0",
        "f 0.1 0.9 0.1 0.99 0 100000 0 0",
        "f 0.1 0.1 0.9 0.99 0 100000 0 0",
    ];
    let mut src = String::from(HEAD);
    for i in 0..70_000 {
        src.push_str(fills[i % 4]);
        src.push_str(&format!("\ns {} 0 0 0.1\n", i % 100));
    }
    let s = parse_nff::<f32>(&src).unwrap_or_else(|e| panic!("{}", e.report("t.nff", &src)));
    assert_eq!((s.objects, s.materials), (70_000, 4));
}

#[test]
fn lights_share_an_intensity_of_one_over_the_square_root_of_their_number() {
    let src = format!("{HEAD}l 0 0 9\nl 1 0 9 0.5 0.25 1\nl 2 0 9\nl 3 0 9\n");
    inspect::<f64, _>(&src, |p| {
        let i: Vec<Rgb<f64>> = p.scene.lights.iter().map(|l| l.intensity).collect();
        assert_eq!(i[0], Rgb::splat(0.5));
        assert_eq!(i[1], Rgb::new(0.25, 0.125, 0.5));
        assert_eq!(p.scene.lights[3].position, Vec3::new(3.0, 0.0, 9.0));
    });
    // No lights at all is a valid (ambient-lit) scene.
    assert_eq!(parse_nff::<f32>(HEAD).unwrap().lights, 0);
}

#[test]
fn shapes() {
    let src = format!(
        "{HEAD}c 0 0 0 -1 0 0 2 -0.5\nc 0 0 0 0 0 0 1 0.3\n\
         pp 3\n0 0 0 0 0 2\n1 0 0 0 0 0\n0 1 0 0 3 4\n\
         p 4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\np 3 0 0 0 0 1 0 1 0 0\n"
    );
    inspect::<f64, _>(&src, |p| {
        let o = p.scene.objects;
        assert_eq!(o.len(), 6);
        // Both radii negative: the inside is the visible side.
        assert!(matches!(o[0].shape, Shape::Cone(c) if c.inside_out && c.r0 == 1.0 && c.r1 == 0.5));
        assert!(matches!(o[1].shape, Shape::Cone(c) if !c.inside_out && c.r0 == 0.0));
        // `pp`: unit vertex normals; the zero one is replaced by the polygon's normal.
        let Shape::SmoothTriangle(t) = o[2].shape else {
            panic!("{:?}", o[2])
        };
        let expected = [
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::new(0.0, 0.6, 0.8),
        ];
        for (n, e) in t.normals.iter().zip(expected) {
            assert!((*n - e).length() < 1e-15, "{:?}", t.normals);
        }
        // Counter-clockwise polygons face +z; clockwise ones -z.
        for square in &o[3..5] {
            assert!(
                matches!(square.shape, Shape::Triangle(t) if t.normal == Vec3::new(0.0, 0.0, 1.0))
            );
        }
        assert!(matches!(o[5].shape, Shape::Triangle(t) if t.normal == Vec3::new(0.0, 0.0, -1.0)));
        assert_eq!(p.primitive_of, [0, 1, 2, 3, 3, 4]);
        assert_eq!(p.primitives, 5);
    });
}

#[test]
fn degenerate_polygons_are_skipped() {
    // No area at all: collinear, or all at one point. Skipped, counted, no object.
    let src = format!(
        "{HEAD}p 3 0 0 0 1 1 1 2 2 2\npp 3 1 1 1 0 0 1 1 1 1 0 0 1 1 1 1 0 0 1\ns 0 0 0 1\n"
    );
    let s = parse_nff::<f64>(&src).unwrap();
    assert_eq!(
        (s.primitives, s.objects, s.skipped, s.primitive_of.clone()),
        (3, 1, 2, vec![2])
    );
    // A vertex on an edge or a repeated vertex: the triangles of no area are left out, the rest kept.
    let src = format!("{HEAD}p 4 0 0 0 1 0 0 2 0 0 0 1 0\np 4 0 0 0 1 0 0 1 0 0 0 1 0\n");
    inspect::<f64, _>(&src, |p| {
        assert_eq!((p.primitives, p.skipped), (2, 0));
        let area: f64 = p
            .scene
            .objects
            .iter()
            .map(|o| match o.shape {
                Shape::Triangle(t) => t.u.cross(t.v).length() / 2.0,
                other => panic!("{other:?}"),
            })
            .sum();
        assert!((area - 1.5).abs() < 1e-15, "{area}");
    });
}

/// The `k`-th polygon of `src` with at least `min` vertices, as points.
fn polygon(src: &str, min: usize) -> Vec<[f64; 3]> {
    let t: Vec<&str> = src.split_whitespace().collect();
    let mut i = 0;
    while i < t.len() {
        if t[i] == "p" {
            let n: usize = t[i + 1].parse().unwrap();
            if n >= min {
                return (0..n)
                    .map(|k| {
                        let v = &t[i + 2 + 3 * k..i + 5 + 3 * k];
                        [
                            v[0].parse().unwrap(),
                            v[1].parse().unwrap(),
                            v[2].parse().unwrap(),
                        ]
                    })
                    .collect();
            }
        }
        i += 1;
    }
    panic!("no polygon of {min} vertices")
}

#[test]
fn concave_gear_face_keeps_its_area() {
    let face = polygon(&data("gears1"), 100);
    assert_eq!(face.len(), 144);
    let n = face.len();
    // The face lies in a plane z = const: its signed area by the shoelace formula.
    assert!(face.iter().all(|v| v[2] == face[0][2]));
    let shoelace: f64 = (0..n)
        .map(|i| {
            let (a, b) = (face[i], face[(i + 1) % n]);
            a[0] * b[1] - a[1] * b[0]
        })
        .sum::<f64>()
        / 2.0;
    let mut src = format!("{HEAD}p {n}\n");
    for v in &face {
        src.push_str(&format!("{} {} {}\n", v[0], v[1], v[2]));
    }
    fn check<R: Real>(src: &str, shoelace: f64, tolerance: f64) {
        inspect::<R, _>(src, |p| {
            let mut area = 0.0;
            for o in p.scene.objects {
                let Shape::Triangle(t) = o.shape else {
                    panic!("{o:?}")
                };
                // Every triangle keeps the face's winding.
                assert_eq!(t.normal.z.to_f64().signum(), shoelace.signum(), "{t:?}");
                area += t.u.cross(t.v).length().to_f64() / 2.0;
            }
            assert_eq!(p.scene.objects.len(), 142);
            assert!(
                (area - shoelace.abs()).abs() <= tolerance * shoelace.abs(),
                "{}: {area} vs {shoelace}",
                R::NAME
            );
        });
    }
    check::<f64>(&src, shoelace, 1e-12);
    check::<f32>(&src, shoelace, 1e-5);
}

#[test]
fn primitive_of_may_be_left_unrecorded() {
    let src = data("balls1");
    let caps = nff_capacities(&src);
    let s = parse_nff_with::<f32>(&src, caps, 0).unwrap();
    assert_eq!((s.objects, s.primitive_of.len()), (12, 0));
    // Recorded but too short: the objects do not fit.
    let e = parse_nff_with::<f32>(&src, caps, 5).unwrap_err();
    assert_eq!(e.to_string(), "22:1: error: too many objects (capacity 5)");
}

#[test]
fn report_like_a_compiler() {
    // The example of docs/nff.md.
    let gears = data("gears1").replacen("0.8 1.1\n", "0.8 0.9\n", 1);
    let e = parse_nff::<f32>(&gears).unwrap_err();
    assert_eq!(
        e.report("gears1.nff", &gears).to_string(),
        "gears1.nff:20:40: error: expected an index of refraction of at least 1, found `0.9`\n\
         f 1 0.605523 0.408284 0.2 0 100000 0.8 0.9\n\
         \x20                                      ^\n"
    );
    assert_eq!(
        nff_report(&format!("{HEAD}s 0 0 x 1\n")),
        "t.nff:9:7: error: expected a number, found `x`\ns 0 0 x 1\n      ^\n"
    );
    assert_eq!(
        nff_report(&format!("{HEAD}\ts 0 0 0 0\r\n")),
        "t.nff:9:10: error: degenerate shape: sphere radius is zero\n\ts 0 0 0 0\n\t        ^\n"
    );
}

#[test]
fn syntax_errors() {
    let entity = "expected an NFF entity (v, b, l, f, c, s, p, pp)";
    assert_eq!(
        line9("x 1 2"),
        format!("t.nff:9:1: error: {entity}, found `x`")
    );
    assert_eq!(
        line9("S 0 0 0 1"),
        format!("t.nff:9:1: error: {entity}, found `S`")
    );
    assert_eq!(
        line9("s 0 0 0 1{"),
        format!("t.nff:9:10: error: {entity}, found `{{`")
    );
    // One number too many.
    assert_eq!(
        line9("s 0 0 0 1 2"),
        format!("t.nff:9:11: error: {entity}, found `2`")
    );
    assert_eq!(
        line9("s 0 0 0"),
        "t.nff:9:8: error: expected a number, found end of input"
    );
    assert_eq!(
        line9("s 0 0 1x 1"),
        "t.nff:9:7: error: expected a number, found `1x`"
    );
    assert_eq!(
        line9("s 0 0 0\np 3"),
        "t.nff:10:1: error: expected a number, found `p`"
    );
    assert_eq!(
        line9("p 3\n0 0 0\n1 0 0"),
        "t.nff:11:6: error: expected a number, found end of input"
    );
    // Cut short with storage sized by `nff_capacities`: the missing number is the error, not the storage.
    assert_eq!(
        line9("pp 3 0 0 0 0 0 1 1 0 0 0 0 1 0 1 0 0 0"),
        "t.nff:9:39: error: expected a number, found end of input"
    );
    assert_eq!(
        line9("p 3 0 0 0 1 0 0 0 1 x"),
        "t.nff:9:21: error: expected a number, found `x`"
    );
    assert_eq!(
        line9("p x"),
        "t.nff:9:3: error: expected a vertex count, found `x`"
    );
    assert_eq!(
        line9("pp -3"),
        "t.nff:9:4: error: expected a vertex count, found `-3`"
    );
    assert_eq!(
        line9("p 3.0"),
        "t.nff:9:3: error: expected a vertex count, found `3.0`"
    );
    assert_eq!(
        line9("l 1 2 3 x"),
        "t.nff:9:9: error: expected a number, found `x`"
    );
    assert_eq!(
        line9("l 1 2 3 1 1"),
        "t.nff:9:12: error: expected a number, found end of input"
    );
    assert_eq!(
        line9("f 1 1 1 1 0 100000 0"),
        "t.nff:9:21: error: expected a number, found end of input"
    );
}

#[test]
fn number_errors() {
    assert_eq!(
        line9("s 0 nan 0 1"),
        "t.nff:9:5: error: expected a finite number, found `nan`"
    );
    assert_eq!(
        line9("s 0 0 0 -inf"),
        "t.nff:9:9: error: expected a finite number, found `-inf`"
    );
    assert_eq!(
        line9("s 0 0 0 1e999"),
        "t.nff:9:9: error: expected a finite number, found `1e999`"
    );
    let src = format!("{HEAD}s 0 1e39 0 1\n");
    assert_eq!(
        nff_report_as::<f32>(&src).lines().next().unwrap(),
        "t.nff:9:5: error: expected a number within the range f32 scenes may use, found `1e39`"
    );
    assert!(parse_nff::<f64>(&src).is_ok());
}

#[test]
fn value_errors() {
    assert_eq!(
        line9("f 1 -1 1 1 0 100000 0 0"),
        "t.nff:9:5: error: expected a non-negative colour, found `-1`"
    );
    assert_eq!(
        line9("f 1 1 1 -0.5 0 100000 0 0"),
        "t.nff:9:9: error: expected a non-negative Kd, found `-0.5`"
    );
    assert_eq!(
        line9("f 1 1 1 1 -1 100000 0 0"),
        "t.nff:9:11: error: expected a non-negative Ks, found `-1`"
    );
    assert_eq!(
        line9("f 1 1 1 1 0 -3 0 0"),
        "t.nff:9:13: error: expected a non-negative Shine, found `-3`"
    );
    assert_eq!(
        line9("f 1 1 1 1 0 100000 -0.1 1"),
        "t.nff:9:20: error: expected a non-negative T, found `-0.1`"
    );
    assert_eq!(
        line9("f 1 1 1 1 0 100000 0.5 0.9"),
        "t.nff:9:24: error: expected an index of refraction of at least 1, found `0.9`"
    );
    assert_eq!(
        line9("f 1 1 1 1 0 100000 0.5 0"),
        "t.nff:9:24: error: expected an index of refraction of at least 1, found `0`"
    );
    assert_eq!(
        line9("b 0 -0.1 0"),
        "t.nff:9:5: error: expected a non-negative background colour, found `-0.1`"
    );
    assert_eq!(
        line9("l 0 0 9 1 1 -2"),
        "t.nff:9:13: error: expected a non-negative light colour, found `-2`"
    );
}

#[test]
fn geometry_errors() {
    assert_eq!(
        line9("s 0 0 0 -0"),
        "t.nff:9:9: error: degenerate shape: sphere radius is zero"
    );
    let src = format!("{HEAD}s 0 0 0 1e-30\n");
    assert_eq!(
        nff_report_as::<f32>(&src).lines().next().unwrap(),
        "t.nff:9:9: error: degenerate shape: sphere radius too small for the numeric type"
    );
    assert_eq!(
        line9("c 0 0 0 1 0 0 0 1"),
        "t.nff:9:11: error: degenerate shape: base and apex are the same point"
    );
    assert_eq!(
        line9("c 0 0 0 1 0 0 1 -1"),
        "t.nff:9:17: error: degenerate shape: cone radii have different signs (both negative: \
         inside visible)"
    );
    assert_eq!(
        line9("c 0 0 0 0 0 0 1 -0"),
        "t.nff:9:17: error: degenerate shape: cone radii are both zero"
    );
    assert_eq!(
        line9("p 2 0 0 0 1 0 0"),
        "t.nff:9:3: error: expected a polygon of at least 3 vertices, found `2`"
    );
    assert_eq!(
        line9("pp 0"),
        "t.nff:9:4: error: expected a polygon of at least 3 vertices, found `0`"
    );
    // Fine in f64, too large for f32: the squares of its distances would overflow.
    let src = format!("{HEAD}p 3\n0 0 0\n1e30 0 0\n0 1e30 0\n");
    assert_eq!(
        nff_report_as::<f32>(&src).lines().next().unwrap(),
        "t.nff:11:1: error: expected a number within the range f32 scenes may use, found `1e30`"
    );
    assert_eq!(parse_nff::<f64>(&src).unwrap().objects, 1);
}

#[test]
fn material_errors() {
    let view = &HEAD[..HEAD.find("f ").unwrap()];
    assert_eq!(
        nff_error(&format!("{view}s 0 0 0 1\n")),
        "t.nff:8:1: error: object `s` comes before any `f` entity, so it has no material"
    );
    assert_eq!(
        nff_error(&format!("{view}\n\n  p 3 0 0 0 1 0 0 0 1 0\n")),
        "t.nff:10:3: error: object `p` comes before any `f` entity, so it has no material"
    );
}

#[test]
fn view_errors() {
    let view = |body: &str| nff_error(&format!("l 0 0 9\nv\n{body}\nf 1 1 1 1 0 100000 0 0\n"));
    let good = [
        "from 0 -5 1",
        "at 0 0 0",
        "up 0 0 1",
        "angle 40",
        "resolution 64 48",
    ];
    let with = |k: usize, line: &str| {
        let mut v = good.map(str::to_string);
        v[k] = line.to_string();
        view(&v.join("\n"))
    };
    assert_eq!(
        with(0, ""),
        "t.nff:2:1: error: `v` is missing the key `from`"
    );
    assert_eq!(
        with(4, "hither 1"),
        "t.nff:2:1: error: `v` is missing the key `resolution`"
    );
    assert_eq!(
        with(2, "from 1 1 1"),
        "t.nff:5:1: error: duplicate key `from`"
    );
    assert_eq!(
        with(1, "lookat 0 0 0"),
        "t.nff:4:1: error: expected a key of v (from, at, up, angle, hither, resolution) or an NFF \
         entity, found `lookat`"
    );
    let fov = "expected a field of view between 0 and 180 degrees (exclusive)";
    assert_eq!(
        with(3, "angle 180"),
        format!("t.nff:6:7: error: {fov}, found `180`")
    );
    assert_eq!(
        with(3, "angle -0"),
        format!("t.nff:6:7: error: {fov}, found `-0`")
    );
    assert_eq!(
        with(1, "at 0 -5 1"),
        "t.nff:4:4: error: camera eye and look_at are the same point"
    );
    assert_eq!(
        with(2, "up 0 5 -1"),
        "t.nff:5:4: error: camera up vector is parallel to the view direction (give a different `up`)"
    );
    assert_eq!(
        with(2, "up 0 0 0"),
        "t.nff:5:4: error: expected a non-zero up vector, found `0 0 0`"
    );
    assert_eq!(
        with(4, "resolution 0 48"),
        "t.nff:7:12: error: expected an integer from 1 to 65535, found `0`"
    );
    assert_eq!(
        with(4, "resolution 64 65536"),
        "t.nff:7:15: error: expected an integer from 1 to 65535, found `65536`"
    );
    assert_eq!(
        with(4, "resolution 64 4.8"),
        "t.nff:7:15: error: expected an integer, found `4.8`"
    );
    assert_eq!(
        nff_error("f 1 1 1 1 0 100000 0 0\ns 0 0 0 1\n"),
        "t.nff:2:10: error: the file has no `v` (view) entity"
    );
    assert_eq!(
        nff_error(""),
        "t.nff:1:1: error: the file has no `v` (view) entity"
    );
    assert_eq!(
        nff_error(&format!("{HEAD}{HEAD}")),
        "t.nff:9:1: error: duplicate `v` statement (it may appear once)"
    );
    assert_eq!(
        nff_error(&format!("b 0 0 0\n{HEAD}b 1 1 1\n")),
        "t.nff:10:1: error: duplicate `b` statement (it may appear once)"
    );
}

#[test]
fn storage_errors() {
    let src = format!(
        "{HEAD}l 0 0 9\ns 0 0 0 1\nf 0 1 0 1 0 100000 0 0\np 5 0 0 0 1 0 0 1 1 0 0.5 2 0 0 1 0\n"
    );
    let caps = nff_capacities(&src);
    assert_eq!(
        caps,
        NffCapacities {
            objects: 4,
            materials: 2,
            lights: 1,
            max_polygon_vertices: 5
        }
    );
    let error = |c: NffCapacities| {
        parse_nff_with::<f32>(&src, c, c.objects)
            .map(|s| s.objects)
            .map_err(|e| e.to_string())
    };
    assert_eq!(error(caps), Ok(4));
    assert_eq!(
        error(NffCapacities { objects: 3, ..caps }),
        Err("12:1: error: too many objects (capacity 3)".into())
    );
    assert_eq!(
        error(NffCapacities { objects: 0, ..caps }),
        Err("10:1: error: too many objects (capacity 0)".into())
    );
    // The material is stored when the first object uses it: the error names its `f`.
    assert_eq!(
        error(NffCapacities {
            materials: 1,
            ..caps
        }),
        Err("11:1: error: too many materials (capacity 1)".into())
    );
    assert_eq!(
        error(NffCapacities { lights: 0, ..caps }),
        Err("9:1: error: too many lights (capacity 0)".into())
    );
    assert_eq!(
        error(NffCapacities {
            max_polygon_vertices: 4,
            ..caps
        }),
        Err("12:3: error: too many polygon vertices (capacity 4)".into())
    );
    // A count the rest of the file cannot hold: the file is cut short.
    assert_eq!(
        line9("p 200"),
        "t.nff:9:6: error: expected a number, found end of input"
    );
    // Beyond NFF_MAX_POLYGON_VERTICES: refused at the count, whatever follows.
    assert_eq!(
        line9("p 99999999999999999999999"),
        "t.nff:9:3: error: expected an integer from 3 to 256, found `99999999999999999999999`"
    );
    assert_eq!(
        line9(&format!("p 257 {}", "0 0 0 ".repeat(257))),
        "t.nff:9:3: error: expected an integer from 3 to 256, found `257`"
    );
}

#[test]
fn capacities_are_upper_bounds() {
    let src = format!(
        "# s c p 9 f l\n{HEAD}s 0 0 0 1\np 4 0 0 0 1 0 0 1 1 0 0 1 0\n\
         pp 3 0 0 0 0 0 1 1 0 0 0 0 1 0 1 0 0 0 1\nc 0 0 0 1 0 0 1 1\nl 1 1 1\nl 2 2 2 1 1 1\n"
    );
    assert_eq!(
        nff_capacities(&src),
        NffCapacities {
            objects: 5,
            materials: 1,
            lights: 2,
            max_polygon_vertices: 4
        }
    );
    let s = parse_nff::<f64>(&src).unwrap();
    assert_eq!((s.objects, s.materials, s.lights), (5, 1, 2));
}

#[test]
fn large_files_parse_in_linear_time() {
    // 100 000 spheres and 20 000 polygons (SPD writes files of this size and larger); the time is
    // printed, not asserted.
    let mut src = String::from(HEAD);
    for i in 0..100_000 {
        src.push_str(&format!("s {} {} 0.5 0.25\n", i % 300, i / 300));
        if i % 5 == 0 {
            src.push_str(&format!(
                "p 4\n{i} 0 0\n{} 0 0\n{} 1 0\n{i} 1 0\n",
                i + 1,
                i + 1
            ));
        }
        if i % 1000 == 0 {
            src.push_str(&format!(
                "f {} 0.5 0.5 0.8 0.2 20 0 0\n",
                (i % 7) as f64 / 7.0
            ));
        }
    }
    let start = std::time::Instant::now();
    let s = parse_nff::<f32>(&src).unwrap();
    let secs = start.elapsed().as_secs_f64();
    assert_eq!((s.primitives, s.objects), (120_000, 140_000));
    println!(
        "{:.1} MB in {:.3} s: {:.0} MB/s (including storage allocation and Renderer::new)",
        src.len() as f64 / 1e6,
        secs,
        src.len() as f64 / 1e6 / secs
    );
}

/// The shading normal of a `pp` triangle hit at `(0.25, 0.25)` from above, in type `R`, as f64.
fn patch_shading_normal<R: Real>(src: &str) -> [f64; 3] {
    inspect::<R, _>(src, |p| {
        let o = p.scene.objects;
        assert!(matches!(o[0].shape, Shape::SmoothTriangle(_)), "{:?}", o[0]);
        let r = |x: f64| R::from_f64(x);
        let ray = snell_core::Ray::new(
            Vec3::new(r(0.25), r(0.25), r(1.0)),
            Vec3::new(r(0.0), r(0.0), r(-1.0)),
        );
        let h = o[0]
            .shape
            .intersect(&ray, R::INFINITY)
            .expect("the ray hits the patch");
        [h.ns.x.to_f64(), h.ns.y.to_f64(), h.ns.z.to_f64()]
    })
}

#[test]
fn patch_normals_take_the_windings_side_once_from_the_file() {
    // Counter-clockwise (face +z) with every vertex normal towards -z: all three are flipped to +z.
    let flipped = format!("{HEAD}pp 3\n0 0 0 0 0 -1\n1 0 0 0.6 0 -0.8\n0 1 0 0 0.6 -0.8\n");
    for ns in [
        patch_shading_normal::<f64>(&flipped),
        patch_shading_normal::<f32>(&flipped),
        patch_shading_normal::<snell_core::Fixed>(&flipped),
    ] {
        assert!(ns[2] > 0.9, "{ns:?}");
    }
    // The same with one zero vertex normal: it is replaced by the polygon's (+z), which is already on
    // the winding's side, like the two flipped ones.
    let with_zero = format!("{HEAD}pp 3\n0 0 0 0 0 0\n1 0 0 0.6 0 -0.8\n0 1 0 0 0.6 -0.8\n");
    inspect::<f64, _>(&with_zero, |p| {
        let Shape::SmoothTriangle(t) = p.scene.objects[0].shape else {
            panic!("{:?}", p.scene.objects[0])
        };
        assert_eq!(t.normals[0], Vec3::new(0.0, 0.0, 1.0), "{:?}", t.normals);
        assert!(t.normals.iter().all(|n| n.z > 0.7), "{:?}", t.normals);
    });
    // Vertex normals in the triangle's plane, with z components far below fixed point's resolution and
    // of both signs (SPD teapot's fins). Their sum (-2e-17) puts them on -z, so all are flipped, in
    // every type alike. A side decided per hit would follow the interpolated z in f64 (-0.25e-17 at
    // this point: flipped) and its rounding to 0 in fixed point (kept): opposite shading normals.
    let in_plane = format!("{HEAD}pp 3\n0 0 0 1 0 1e-17\n1 0 0 0 1 -3e-17\n0 1 0 -1 -1 0\n");
    let a = patch_shading_normal::<f64>(&in_plane);
    let b = patch_shading_normal::<snell_core::Fixed>(&in_plane);
    let c = patch_shading_normal::<f32>(&in_plane);
    // Interpolated: -(0.5 (1, 0) + 0.25 (0, 1) + 0.25 (-1, -1) / sqrt 2), normalised.
    let e = [-0.5 + 0.25 / 2f64.sqrt(), -0.25 + 0.25 / 2f64.sqrt()];
    let l = (e[0] * e[0] + e[1] * e[1]).sqrt();
    assert!(
        (a[0] - e[0] / l).abs() < 1e-12 && (a[1] - e[1] / l).abs() < 1e-12 && a[2].abs() < 1e-15,
        "{a:?}"
    );
    for other in [b, c] {
        let d: f64 = (0..3).map(|k| (a[k] - other[k]).abs()).sum();
        assert!(d < 1e-3, "f64 {a:?} against {other:?}");
    }
}
