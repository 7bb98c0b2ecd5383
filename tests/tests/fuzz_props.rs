//! The cargo-fuzz targets' properties (`fuzz/src/lib.rs`, compiled here as a module) as bounded proptest
//! suites, so that stable `cargo test` checks on every change what `cargo +nightly fuzz run` checks at
//! length (`docs/reliability.md`): any text gives a scene or a located error, never a panic, an endless
//! loop or a NaN pixel, and a scene that parses renders at 8x8 in `f32` and `Fixed` with finite,
//! non-negative pixels and within the per-pixel work bound.
//!
//! The dsl's own suites (`dsl/tests/fuzz.rs`, `dsl/tests/nff_fuzz.rs`) fuzz the parsers alone from one
//! hand-written scene, random bytes and token soup; these add the render, mutations of every example and
//! SPD scene, statements built from the values the adversarial suite found dangerous, and every input
//! committed under `fuzz/corpus/` and `fuzz/regressions/`.

#[path = "../../fuzz/src/lib.rs"]
mod props;

/// The dsl fuzz suites' proptest configuration (`fuzz_config`: a fixed seed unless `PROPTEST_RNG_SEED` is
/// set).
#[path = "../../dsl/tests/common/proptest_config.rs"]
mod proptest_config;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use proptest::prelude::*;

fn root() -> &'static Path {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/.."))
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut v: Vec<PathBuf> = entries
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    v.sort();
    v
}

/// The example scenes and the SPD scenes: `(text, is NFF)`.
fn seeds() -> &'static [(String, bool)] {
    static SEEDS: OnceLock<Vec<(String, bool)>> = OnceLock::new();
    SEEDS.get_or_init(|| {
        let mut v = Vec::new();
        for (dir, nff) in [("examples/scenes", false), ("tests/data/nff", true)] {
            for p in files(&root().join(dir)) {
                let ext = if nff { "nff" } else { "snl" };
                if p.extension().is_some_and(|e| e == ext) {
                    v.push((std::fs::read_to_string(&p).unwrap(), nff));
                }
            }
        }
        assert!(v.len() >= 12, "expected the examples and the SPD scenes");
        v
    })
}

#[test]
fn every_committed_fuzz_input_passes_its_target() {
    type Target = fn(&[u8]);
    let targets: [(&str, Target); 3] = [
        ("snl_parse", props::snl_parse),
        ("nff_parse", props::nff_parse),
        ("parse_render", props::parse_render),
    ];
    let mut n = 0;
    for (target, run) in targets {
        let seeds = files(&root().join("fuzz/corpus").join(target));
        assert!(!seeds.is_empty(), "no corpus for {target}");
        for dir in ["fuzz/corpus", "fuzz/regressions"] {
            for p in files(&root().join(dir).join(target)) {
                eprintln!("{target}: {}", p.display());
                run(&std::fs::read(&p).unwrap());
                n += 1;
            }
        }
    }
    assert!(n >= 28, "{n} inputs");
}

/// An edit of a text.
#[derive(Clone, Debug)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, u8),
    Replace(usize, u8),
    Duplicate(usize, usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    // Bytes that matter to either format more often than not.
    let byte = prop_oneof![
        3 => prop::sample::select(b"{}# \n-+.e019scpflv".to_vec()),
        1 => any::<u8>(),
    ];
    prop_oneof![
        (any::<usize>(), 1..40usize).prop_map(|(i, n)| Edit::Delete(i, n)),
        (any::<usize>(), byte.clone()).prop_map(|(i, b)| Edit::Insert(i, b)),
        (any::<usize>(), byte).prop_map(|(i, b)| Edit::Replace(i, b)),
        (any::<usize>(), 1..200usize).prop_map(|(i, n)| Edit::Duplicate(i, n)),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut b = text.as_bytes().to_vec();
    for e in edits {
        let n = b.len();
        match *e {
            Edit::Delete(i, k) if n > 0 => {
                let i = i % n;
                b.drain(i..(i + k).min(n));
            }
            Edit::Insert(i, c) => b.insert(i % (n + 1), c),
            Edit::Replace(i, c) if n > 0 => b[i % n] = c,
            Edit::Duplicate(i, k) if n > 0 => {
                let i = i % n;
                let part = b[i..(i + k).min(n)].to_vec();
                b.splice(i..i, part);
            }
            _ => {}
        }
    }
    String::from_utf8_lossy(&b).into_owned()
}

/// Plain values, so that most statements validate.
const PLAIN: &[&str] = &["0", "1", "-1", "0.5", "2", "-2", "3", "0.25", "1.5"];

/// The values the adversarial suite exercises: zeros of both signs, denormals, the edges of the float
/// range and of the angles.
const EDGES: &[&str] = &[
    "-0", "1e-45", "1e-40", "1e-20", "1e-3", "1e17", "4e18", "1e19", "1e38", "179.999", "180",
    "255", "256", "1000",
];

fn number() -> impl Strategy<Value = &'static str> {
    prop_oneof![4 => prop::sample::select(PLAIN), 1 => prop::sample::select(EDGES)]
}

fn vector() -> impl Strategy<Value = String> {
    (number(), number(), number()).prop_map(|(a, b, c)| format!("{a} {b} {c}"))
}

/// One `.snl` statement of edge-case values (materials are named `m0`..`m2`).
fn statement() -> impl Strategy<Value = String> {
    let m = || prop::sample::select(vec!["m0", "m1", "m2"]);
    prop_oneof![
        (vector(), vector(), vector(), number())
            .prop_map(|(e, l, u, f)| format!("camera {{ eye {e} look_at {l} up {u} fov {f} }}")),
        (0..300u32, number())
            .prop_map(|(d, c)| format!("render {{ max_depth {d} min_contribution {c} }}")),
        vector().prop_map(|c| format!("background {c}")),
        vector().prop_map(|c| format!("ambient {c}")),
        (vector(), vector()).prop_map(|(p, i)| format!("light {{ position {p} intensity {i} }}")),
        (vector(), m(), number())
            .prop_map(|(c, m, r)| format!("sphere {{ center {c} radius {r} material {m} }}")),
        (vector(), vector(), m())
            .prop_map(|(p, n, m)| format!("plane {{ point {p} normal {n} material {m} }}")),
        (vector(), vector(), vector(), m())
            .prop_map(|(a, b, c, m)| format!("triangle {{ a {a} b {b} c {c} material {m} }}")),
        (vector(), vector(), vector(), m()).prop_map(|(a, b, c, m)| format!(
            "parallelogram {{ corner {a} u {b} v {c} material {m} }}"
        )),
        (vector(), vector(), m())
            .prop_map(|(a, b, m)| format!("box {{ min {a} max {b} material {m} }}")),
        (vector(), vector(), number(), m()).prop_map(|(c, n, r, m)| format!(
            "disk {{ center {c} normal {n} radius {r} material {m} }}"
        )),
        (vector(), vector(), number(), number(), m()).prop_map(|(b, a, r, q, m)| format!(
            "cone {{ base {b} apex {a} radius {r} apex_radius {q} material {m} }}"
        )),
    ]
}

/// The three materials the statements use: a mirror, a glass and a lit surface, of edge-case values.
fn materials() -> impl Strategy<Value = String> {
    let unit = || prop::sample::select(vec!["0", "1", "0.5", "0.9", "1e-40", "-0", "0.999"]);
    let ior = prop::sample::select(vec!["1", "1.0001", "1.5", "2.42", "3", "water", "diamond"]);
    (
        vector(),
        number(),
        ior,
        (unit(), unit(), unit()).prop_map(|(a, b, c)| format!("{a} {b} {c}")),
        0..4u32,
        unit(),
        number(),
    )
        .prop_map(|(c, w, ior, a, p, kd, e)| {
            format!(
                "material m0 {{ mirror {{ color {c} weight {w} }} }}\n\
                 material m1 {{ dielectric {{ ior {ior} absorption {a} priority {p} }} }}\n\
                 material m2 {{ lambert {{ color {c} kd {kd} ka {w} }} highlight {{ ks {kd} exponent {e} }} }}\n"
            )
        })
}

/// `head` and `items` joined by line breaks, less the items that do not validate: while `parses` reports
/// an error on an item's line, that item is dropped, so most cases reach the renderer with the valid
/// part of their edge cases.
fn keep_valid(
    head: &str,
    mut items: Vec<String>,
    parses: impl Fn(&str) -> Result<(), usize>,
) -> String {
    loop {
        let src = format!("{head}\n{}\n", items.join("\n"));
        let Err(line) = parses(&src) else {
            return src;
        };
        let mut at = head.lines().count();
        let Some(k) = items.iter().position(|it| {
            at += it.lines().count().max(1);
            line <= at
        }) else {
            return src;
        };
        if line <= head.lines().count() {
            return src;
        }
        items.remove(k);
    }
}

/// A `.snl` scene from edge-case statements, less those that do not validate in `f32`.
fn adversarial_scene() -> impl Strategy<Value = String> {
    (materials(), prop::collection::vec(statement(), 1..10)).prop_map(|(m, st)| {
        let items = m.lines().map(str::to_string).chain(st).collect();
        keep_valid("snell 1\nimage 8 8", items, |src| {
            props::with_snl::<f32, _>(src, snell_dsl::capacities(src), |_, _, _| ())
                .map_err(|e| e.line)
        })
    })
}

/// An NFF scene from edge-case entities.
fn adversarial_nff() -> impl Strategy<Value = String> {
    let entity = prop_oneof![
        (vector(), vector()).prop_map(|(p, c)| format!("l {p} {c}")),
        (vector(), number(), number(), number(), number(), number())
            .prop_map(|(c, kd, ks, shine, t, ior)| format!("f {c} {kd} {ks} {shine} {t} {ior}")),
        (vector(), number()).prop_map(|(c, r)| format!("s {c} {r}")),
        (vector(), number(), vector(), number())
            .prop_map(|(b, r0, a, r1)| format!("c\n{b} {r0}\n{a} {r1}")),
        (vector(), vector(), vector()).prop_map(|(a, b, c)| format!("p 3\n{a}\n{b}\n{c}")),
        (vector(), vector(), vector(), vector())
            .prop_map(|(a, n, b, c)| format!("pp 3\n{a} {n}\n{b} {n}\n{c} {n}")),
        vector().prop_map(|c| format!("b {c}")),
    ];
    let angle = prop::sample::select(vec!["40", "1", "90", "1e-3", "179.999", "0", "180"]);
    (
        vector(),
        vector(),
        angle,
        prop::collection::vec(entity, 1..10),
    )
        .prop_map(|(from, at, angle, es)| {
            let head = format!(
                "v\nfrom {from}\nat {at}\nup 0 0 1\nangle {angle}\nhither 1\nresolution 8 8\n\
                 f 1 0.5 0.2 0.7 0.3 20 0.5 1.5"
            );
            keep_valid(&head, es, |src| {
                props::with_nff::<f32, _>(src, snell_dsl::nff_capacities(src), |_, _, _| ())
                    .map_err(|e| e.line)
            })
        })
}

proptest! {
    #![proptest_config(proptest_config::fuzz_config(256))]

    #[test]
    fn mutated_examples_and_spd_scenes_parse_or_fail_located(
        k in any::<prop::sample::Index>(),
        edits in prop::collection::vec(edit(), 1..6),
    ) {
        let (text, nff) = &seeds()[k.index(seeds().len())];
        let src = apply(text, &edits);
        if *nff { props::nff_text(&src) } else { props::snl_text(&src) }
    }

    #[test]
    fn mutated_examples_and_spd_scenes_render_finite(
        k in any::<prop::sample::Index>(),
        edits in prop::collection::vec(edit(), 1..6),
    ) {
        let (text, nff) = &seeds()[k.index(seeds().len())];
        props::render_text(&apply(text, &edits), *nff);
    }

    #[test]
    fn adversarial_statements_render_finite(src in adversarial_scene()) {
        props::snl_text(&src);
        props::render_text(&src, false);
    }

    #[test]
    fn adversarial_nff_entities_render_finite(src in adversarial_nff()) {
        props::nff_text(&src);
        props::render_text(&src, true);
    }

    #[test]
    fn arbitrary_bytes_reach_every_target(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        props::snl_parse(&bytes);
        props::nff_parse(&bytes);
        props::parse_render(&bytes);
        // The same bytes after a valid header, so that they get past it.
        let mut snl = b"\x00snell 1\n".to_vec();
        snl.extend_from_slice(&bytes);
        props::parse_render(&snl);
        let mut nff = b"\x01v\nfrom 0 -5 1\nat 0 0 0\nup 0 0 1\nangle 40\nhither 1\nresolution 4 4\n".to_vec();
        nff.extend_from_slice(&bytes);
        props::parse_render(&nff);
    }
}
