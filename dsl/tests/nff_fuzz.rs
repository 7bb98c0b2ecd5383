//! No input makes the NFF reader panic or loop: random bytes, token soup, well-formed entities with
//! edge-case numbers, truncations and random mutations of the SPD scenes. A parse that succeeds must give
//! a scene that constructs a renderer and camera rays (checked by `common::with_nff`); one that fails
//! must give an error located inside the source that prints. Storage sized by `nff_capacities` must never
//! overflow.

mod common;

use std::path::PathBuf;

use proptest::prelude::*;
use snell_dsl::{nff_capacities, ErrorKind, NffCapacities, ParseError};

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

/// Checks what a parse returned: a located error that prints, never storage overflow.
fn check_result<T>(src: &str, r: Result<T, ParseError<'_>>) {
    let Err(e) = r else {
        return;
    };
    assert!(
        !matches!(e.kind, ErrorKind::TooMany { .. }),
        "storage sized by nff_capacities overflowed: {e}\n{src:?}"
    );
    assert!(e.offset <= src.len(), "{e:?}");
    let lines: Vec<&str> = src.split('\n').collect();
    assert!(e.line >= 1 && e.line <= lines.len(), "{e:?}");
    let line = lines[e.line - 1].trim_start_matches('\u{feff}');
    assert!(
        e.column >= 1 && e.column <= line.chars().count() + 1,
        "{e:?} in {line:?}"
    );
    let text = e.report("f.nff", src).to_string();
    assert!(text.starts_with("f.nff:"), "{text}");
    assert_eq!(text.lines().count(), 3, "{text:?}");
}

/// Parses `src` as f32, f64 and fixed point with storage sized by `nff_capacities`, and with too little.
fn check(src: &str) {
    check_result(src, common::parse_nff::<f32>(src));
    check_result(src, common::parse_nff::<f64>(src));
    check_result(src, common::parse_nff::<snell_core::Fixed>(src));
    // Too little storage: any error will do, but no panic.
    let caps = NffCapacities {
        objects: 1,
        materials: 1,
        lights: 0,
        max_polygon_vertices: 3,
    };
    let _ = common::parse_nff_with::<f32>(src, caps, 1);
    let _ = common::parse_nff_with::<f64>(src, NffCapacities::default(), 0);
}

/// An edit of a file.
#[derive(Clone, Debug)]
enum Edit {
    Delete(usize),
    Insert(usize, u8),
    Replace(usize, u8),
}

fn edit() -> impl Strategy<Value = Edit> {
    // Bytes that matter to the format more often than not.
    let byte = prop_oneof![
        3 => prop::sample::select(b"# \n-+.e019scpflvb".to_vec()),
        1 => any::<u8>(),
    ];
    prop_oneof![
        (any::<usize>()).prop_map(Edit::Delete),
        (any::<usize>(), byte.clone()).prop_map(|(i, b)| Edit::Insert(i, b)),
        (any::<usize>(), byte).prop_map(|(i, b)| Edit::Replace(i, b)),
    ]
}

fn apply(src: &str, edits: &[Edit]) -> String {
    let mut bytes = src.as_bytes().to_vec();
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

/// Words of the format, and a few that are not.
const WORDS: &[&str] = &[
    "v",
    "b",
    "l",
    "f",
    "c",
    "s",
    "p",
    "pp",
    "from",
    "at",
    "up",
    "angle",
    "hither",
    "resolution",
    "#",
    "\n",
    "{",
    "0",
    "-0",
    "1",
    "-1",
    "2",
    "3",
    "4",
    "0.5",
    "45",
    "100000",
    "1e-30",
    "1e39",
    "1e999",
    "nan",
    "inf",
    "180",
    "65536",
    "99999999999999999999",
    "x",
];

fn soup() -> impl Strategy<Value = String> {
    prop::collection::vec(prop::sample::select(WORDS), 0..200).prop_map(|ws| ws.join(" "))
}

/// Numbers at the edges of validity.
const NUMBERS: &[&str] = &[
    "0", "-0", "1", "-1", "0.5", "2", "1e-40", "1e-300", "1e-20", "1e39", "1e300", "179.99", "180",
    "1.0001", "0.9", "100000", "3",
];

/// Files of well-formed entities with edge-case numbers: validation, not syntax, decides.
fn shaped() -> impl Strategy<Value = String> {
    let n = || prop::sample::select(NUMBERS);
    let v = move || (n(), n(), n()).prop_map(|(a, b, c)| format!("{a} {b} {c}"));
    let count = || prop::sample::select(&[0usize, 1, 2, 3, 4, 5, 8][..]);
    let entity = prop_oneof![
        (v(), v(), v(), n(), n(), n(), n()).prop_map(|(f, a, u, ang, h, w, hh)| format!(
            "v\nfrom {f}\nat {a}\nup {u}\nangle {ang}\nhither {h}\nresolution {w} {hh}"
        )),
        v().prop_map(|c| format!("b {c}")),
        v().prop_map(|p| format!("l {p}")),
        (v(), v()).prop_map(|(p, c)| format!("l {p} {c}")),
        (v(), n(), n(), n(), n(), n())
            .prop_map(|(c, kd, ks, sh, t, i)| format!("f {c} {kd} {ks} {sh} {t} {i}")),
        (v(), n(), v(), n()).prop_map(|(b, r0, a, r1)| format!("c\n{b} {r0}\n{a} {r1}")),
        (v(), n()).prop_map(|(c, r)| format!("s {c} {r}")),
        (count(), prop::collection::vec(v(), 8))
            .prop_map(|(k, vs)| format!("p {k}\n{}", vs[..k].join("\n"))),
        (count(), prop::collection::vec((v(), v()), 8)).prop_map(|(k, vs)| {
            let body: Vec<String> = vs[..k].iter().map(|(a, b)| format!("{a} {b}")).collect();
            format!("pp {k}\n{}", body.join("\n"))
        }),
    ];
    prop::collection::vec(entity, 0..12).prop_map(|es| {
        let mut s = String::from(
            "v from 0 -5 1 at 0 0 0 up 0 0 1 angle 40 hither 1 resolution 8 8\n\
             f 1 1 1 0.5 0.5 20 0.5 1.5\n",
        );
        for e in es {
            s.push_str(&e.replace("\nv\n", "\n"));
            s.push('\n');
        }
        s
    })
}

/// The SPD scenes small enough to mutate many times, and gears1 for its large polygons.
const FILES: &[&str] = &[
    "balls1", "jacks1", "tree1", "mount1", "tetra2", "teapot1", "gears1",
];

#[test]
fn every_prefix_of_two_scenes() {
    for name in ["jacks1", "mount1"] {
        let src = data(name);
        for end in (0..=src.len()).filter(|&e| src.is_char_boundary(e)) {
            check(&src[..end]);
        }
    }
}

#[test]
fn capacities_bound_the_spd_scenes_and_their_concatenations() {
    for name in FILES {
        let src = data(name);
        check(&src);
        // Two scenes in one file: a second `v` is an error, never an overflow.
        check(&format!("{src}{src}"));
        let caps = nff_capacities(&src);
        assert!(caps.objects <= src.len() && caps.max_polygon_vertices <= src.len() / 6);
    }
}

#[test]
fn large_inputs_finish() {
    check(&"p ".repeat(100_000));
    check(&format!("p 4000000000 {}", "1 ".repeat(100_000)));
    check(&format!("s 0 0 0 {}", "9".repeat(100_000)));
    check(&format!("#{}", "x".repeat(100_000)));
    check(&"{".repeat(100_000));
    check(&"v ".repeat(50_000));
}

proptest! {
    #![proptest_config(common::proptest_config::fuzz_config(512))]

    #[test]
    fn random_bytes(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        check(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn random_bytes_after_a_view(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        check(&format!(
            "v from 0 0 5 at 0 0 0 up 0 1 0 angle 45 resolution 4 4\nf 1 1 1 1 0 100000 0 0\n{}",
            String::from_utf8_lossy(&bytes)
        ));
    }

    #[test]
    fn token_soup(src in soup()) {
        check(&src);
    }

    #[test]
    fn edge_case_values(src in shaped()) {
        check(&src);
    }

    #[test]
    fn mutations_of_spd_scenes(
        file in prop::sample::select(FILES),
        edits in prop::collection::vec(edit(), 1..8),
    ) {
        check(&apply(&data(file), &edits));
    }
}
