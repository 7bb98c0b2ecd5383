//! No input makes the parser panic or loop: random bytes, random token soup, and random mutations of a
//! valid scene. Whenever a parse succeeds, the scene must construct a renderer and camera rays (checked
//! by `common::parse`); whenever it fails, the error must be located inside the source and print.
//! Storage sized by `capacities` must never overflow.

mod common;

use proptest::prelude::*;
use snell_dsl::{ErrorKind, ParseError};

/// A scene that uses every statement.
const VALID: &str = "snell 1
# every statement once
image 32 24
camera { eye 0 1 6 look_at 0 0.5 0 up 0 1 0 fov 40 }
background 0.1 0.1 0.2
ambient 0.05
outside_ior air
render { max_depth 6 min_contribution 0.004 fresnel schlick }
light { position 5 8 5 intensity 0.9 }
light { position -4 6 2 intensity 0.3 0.3 0.4 }
material floor { lambert { color 0.8 0.8 0.7 kd 0.9 ka 0.2 } }
material glass {
  dielectric { ior crown-glass absorption 0.9 0.95 0.9 priority 1 weight 0.95 }
  highlight { ks 0.5 exponent 80 }
}
material chrome { mirror { color 0.9 weight 0.8 } lambert { color 0.1 kd 0.2 } }
plane { point 0 0 0 normal 0 1 0 material floor }
sphere { center 0 1 0 radius 1 material glass }
triangle { a -2 0 -2 b 2 0 -2 c 0 2 -2 material chrome }
parallelogram { corner -3 0 -3 u 6 0 0 v 0 3 0 material floor }
disk { center 2 0.01 1 normal 0 1 0 radius 0.5 material chrome }
box { min -2 0 1 max -1 1 2 material glass }
cone { base 3 0 0 apex 3 1 0 radius 0.5 apex_radius 0.1 material floor }
cylinder { base -3 0 0 apex -3 1 0 radius 0.3 material chrome }
";

/// Checks what a parse returned: a located error that prints, never storage overflow.
fn check_result(src: &str, r: Result<common::Summary, ParseError<'_>>) {
    match r {
        Ok(_) => {}
        Err(e) => {
            assert!(
                !matches!(e.kind, ErrorKind::TooMany { .. }),
                "storage sized by capacities overflowed: {e}\n{src:?}"
            );
            assert!(e.offset <= src.len(), "{e:?}");
            assert!(e.line >= 1 && e.column >= 1, "{e:?}");
            assert!(e.line <= src.split('\n').count(), "{e:?}");
            let text = e.report("f.snl", src).to_string();
            assert!(text.starts_with("f.snl:"), "{text}");
            assert_eq!(text.lines().count(), 3, "{text:?}");
        }
    }
}

/// Parses `src` as f32 and f64, with storage sized by `capacities` and with none.
fn check(src: &str) {
    check_result(src, common::parse::<f32>(src));
    check_result(src, common::parse::<f64>(src));
    // Too little storage: any error will do, but no panic.
    let _ = common::parse_with::<f32>(src, 0, 1, 0);
}

/// An edit of a valid scene.
#[derive(Clone, Debug)]
enum Edit {
    Delete(usize),
    Insert(usize, u8),
    Replace(usize, u8),
}

fn edit() -> impl Strategy<Value = Edit> {
    // Bytes that matter to the grammar more often than not.
    let byte = prop_oneof![
        3 => prop::sample::select(b"{}# \n-+.e01x9".to_vec()),
        1 => any::<u8>(),
    ];
    prop_oneof![
        (any::<usize>()).prop_map(Edit::Delete),
        (any::<usize>(), byte.clone()).prop_map(|(i, b)| Edit::Insert(i, b)),
        (any::<usize>(), byte).prop_map(|(i, b)| Edit::Replace(i, b)),
    ]
}

fn apply(edits: &[Edit]) -> String {
    let mut bytes = VALID.as_bytes().to_vec();
    for e in edits {
        let n = bytes.len();
        match *e {
            Edit::Delete(i) if n > 0 => {
                bytes.remove(i % n);
            }
            Edit::Insert(i, b) => bytes.insert(i % (n + 1), b),
            Edit::Replace(i, b) if n > 0 => bytes[i % n] = b,
            _ => {}
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

/// Words of the language, and a few that are not.
const WORDS: &[&str] = &[
    "snell",
    "1",
    "2",
    "image",
    "camera",
    "background",
    "ambient",
    "outside_ior",
    "render",
    "light",
    "material",
    "sphere",
    "plane",
    "triangle",
    "parallelogram",
    "disk",
    "box",
    "cone",
    "cylinder",
    "base",
    "apex",
    "apex_radius",
    "{",
    "}",
    "#",
    "\n",
    "eye",
    "look_at",
    "up",
    "fov",
    "position",
    "intensity",
    "center",
    "radius",
    "point",
    "normal",
    "a",
    "b",
    "c",
    "corner",
    "u",
    "v",
    "min",
    "max",
    "lambert",
    "highlight",
    "mirror",
    "dielectric",
    "color",
    "kd",
    "ka",
    "ks",
    "exponent",
    "weight",
    "ior",
    "absorption",
    "priority",
    "max_depth",
    "min_contribution",
    "fresnel",
    "exact",
    "schlick",
    "samples",
    "antialias",
    "stratified",
    "adaptive",
    "contrast",
    "water",
    "m",
    "0",
    "-1",
    "0.5",
    "1e-3",
    "1e39",
    "1e999",
    "nan",
    "inf",
    "180",
    "65536",
    "x",
    "texture",
    "t",
    "uniform",
    "checker",
    "stripes",
    "wood",
    "marble",
    "noise",
    "turbulence",
    "octaves",
    "scale",
    "rotate",
    "offset",
    "file",
    "\"a.png\"",
    "\"",
    "wrap",
    "repeat",
    "clamp",
    "filter",
    "nearest",
    "encoding",
    "srgb",
    "mask",
    "inverse_mask",
    "select",
    "materials",
    "uv",
];

fn soup() -> impl Strategy<Value = String> {
    prop::collection::vec(prop::sample::select(WORDS), 0..120).prop_map(|ws| {
        let mut s = String::from("snell 1\n");
        for w in ws {
            s.push_str(w);
            s.push(' ');
        }
        s
    })
}

/// Numbers at the edges of validity.
const NUMBERS: &[&str] = &[
    "0", "-0", "1", "-1", "0.5", "2", "1e-40", "1e-300", "1e39", "1e300", "179.99", "180",
    "1.0001", "255", "3", "-1e-45",
];

/// Scenes of well-formed statements with edge-case numbers: validation, not syntax, decides.
fn shaped() -> impl Strategy<Value = String> {
    let n = || prop::sample::select(NUMBERS);
    let v = move || (n(), n(), n()).prop_map(|(a, b, c)| format!("{a} {b} {c}"));
    let statement = prop_oneof![
        (n(), n()).prop_map(|(a, b)| format!("image {a} {b}")),
        (v(), v(), v(), n())
            .prop_map(|(e, l, u, f)| format!("camera {{ eye {e} look_at {l} up {u} fov {f} }}")),
        v().prop_map(|c| format!("background {c}")),
        n().prop_map(|c| format!("ambient {c}")),
        n().prop_map(|c| format!("outside_ior {c}")),
        (n(), n()).prop_map(|(d, m)| format!("render {{ max_depth {d} min_contribution {m} }}")),
        (n(), n())
            .prop_map(|(s, c)| format!("render {{ antialias adaptive samples {s} contrast {c} }}")),
        (v(), v()).prop_map(|(p, i)| format!("light {{ position {p} intensity {i} }}")),
        (v(), n(), n()).prop_map(|(c, kd, ka)| format!(
            "material m {{ lambert {{ color {c} kd {kd} ka {ka} }} }}"
        )),
        (n(), v(), n(), n()).prop_map(|(ior, a, p, w)| format!(
            "material m {{ dielectric {{ ior {ior} absorption {a} priority {p} weight {w} }} \
             highlight {{ ks {w} exponent {p} }} mirror {{ color {a} }} }}"
        )),
        (v(), n()).prop_map(|(c, r)| format!("sphere {{ center {c} radius {r} material m }}")),
        (v(), v()).prop_map(|(p, q)| format!("plane {{ point {p} normal {q} material m }}")),
        (v(), v(), v())
            .prop_map(|(a, b, c)| format!("triangle {{ a {a} b {b} c {c} material m }}")),
        (v(), v(), v())
            .prop_map(|(a, b, c)| format!("parallelogram {{ corner {a} u {b} v {c} material m }}")),
        (v(), v(), n()).prop_map(|(c, q, r)| format!(
            "disk {{ center {c} normal {q} radius {r} material m }}"
        )),
        (v(), v()).prop_map(|(a, b)| format!("box {{ min {a} max {b} material m }}")),
        (v(), v(), n(), n()).prop_map(|(b, a, r, q)| format!(
            "cone {{ base {b} apex {a} radius {r} apex_radius {q} material m }}"
        )),
        (v(), v(), n()).prop_map(|(b, a, r)| format!(
            "cylinder {{ base {b} apex {a} radius {r} material m }}"
        )),
    ];
    prop::collection::vec(statement, 0..12).prop_map(|st| {
        let mut s = String::from("snell 1\nmaterial m { lambert { color 1 } }\n");
        for line in st {
            s.push_str(&line.replace("material m {", "material n {"));
            s.push('\n');
        }
        s
    })
}

#[test]
fn the_valid_scene_parses() {
    let s = common::parse::<f32>(VALID).unwrap();
    assert_eq!((s.width, s.height), (32, 24));
    assert_eq!((s.objects, s.materials, s.lights), (8, 3, 2));
    assert_eq!(s.names, ["floor", "glass", "chrome"]);
    assert_eq!(common::parse::<f64>(VALID).unwrap(), s);
}

#[test]
fn every_prefix_of_the_valid_scene() {
    for end in (0..=VALID.len()).filter(|&e| VALID.is_char_boundary(e)) {
        check(&VALID[..end]);
    }
}

#[test]
fn large_inputs_finish() {
    // Pathological shapes of input: deep braces, long words, long comments, many statements.
    check(&"{".repeat(100_000));
    check(&format!("snell 1\n{}", "}".repeat(100_000)));
    check(&format!("snell 1\nbackground {}", "9".repeat(100_000)));
    check(&format!("snell 1\n#{}", "x".repeat(100_000)));
    let mut many = String::from("snell 1\n");
    for i in 0..5_000 {
        many.push_str(&format!("material m{i} {{ lambert {{ color 1 }} }}\n"));
    }
    for i in 0..5_000 {
        many.push_str(&format!(
            "sphere {{ center {i} 0 0 radius 0.4 material m{} }}\n",
            (i * 7919) % 5_000
        ));
    }
    let s = common::parse::<f32>(&many).unwrap();
    assert_eq!((s.objects, s.materials), (5_000, 5_000));
    assert_eq!(s.names[4_321], "m4321");
}

proptest! {
    #![proptest_config(common::proptest_config::fuzz_config(512))]

    #[test]
    fn random_bytes(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        check(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn random_bytes_after_the_header(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        check(&format!("snell 1\n{}", String::from_utf8_lossy(&bytes)));
    }

    #[test]
    fn edge_case_values(src in shaped()) {
        check(&src);
    }

    #[test]
    fn token_soup(src in soup()) {
        check(&src);
    }

    #[test]
    fn mutations_of_a_valid_scene(edits in prop::collection::vec(edit(), 1..8)) {
        check(&apply(&edits));
    }
}
