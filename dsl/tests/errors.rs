//! Every error kind: exact `FILE:LINE:COL: error: MESSAGE` and, for some, the whole report.

mod common;

use common::{error, parse, parse_with, report};
use snell_dsl::ErrorKind;

/// Lines 1 and 2 of most cases: the header and a material `m`; the statement under test is line 3.
const H: &str = "snell 1\nmaterial m { lambert { color 1 } }\n";

fn line3(stmt: &str) -> String {
    error(&format!("{H}{stmt}\n"))
}

#[test]
fn syntax_error_with_report() {
    let src = format!("{H}sphere {{ center 1 2 x radius 1 material m }}\n");
    assert_eq!(
        report(&src),
        "t.snl:3:21: error: expected a number, found `x`\n\
         sphere { center 1 2 x radius 1 material m }\n                    ^\n"
    );
}

#[test]
fn long_lines_and_tokens_are_shown_in_part() {
    // A hostile file's line or word can be megabytes long: the report shows a window of the line
    // around the column and the first characters of the token, not the whole of either.
    let word = "a".repeat(100_000);
    let src = format!("{H}sphere {{ center 0 0 0 radius 1 material {word} }}\n");
    let r = report(&src);
    assert!(r.len() < 400, "{} bytes", r.len());
    let lines: Vec<&str> = r.lines().collect();
    assert_eq!(
        lines[0],
        format!(
            "t.snl:3:41: error: unknown material `{} ...` (materials must be defined before use)",
            "a".repeat(40)
        )
    );
    assert_eq!(
        lines[1],
        format!(
            "... {{ center 0 0 0 radius 1 material {} ...",
            "a".repeat(67)
        )
    );
    // The caret is under the token's first character.
    assert_eq!(lines[2].find('^'), lines[1].find("aaaa"));

    // An error at the end of a long line: the window ends with it, and the caret points into it.
    let stmt = "sphere { center 0 0 0 radius 1 material m } ".repeat(3);
    let src = format!("{H}{stmt}x\n");
    let r = report(&src);
    let lines: Vec<&str> = r.lines().collect();
    assert!(
        lines[0].starts_with("t.snl:3:133: error: expected a statement"),
        "{r}"
    );
    assert!(
        lines[1].starts_with("... ") && lines[1].ends_with("material m } x"),
        "{r}"
    );
    assert_eq!(lines[1].chars().count(), 104);
    assert_eq!(lines[2].len(), 104);
    assert!(lines[2].ends_with('^'));

    // Lines that fit are shown whole, as before.
    let src = format!("{H}sphere {{ center 1 2 x radius 1 material m }}\n");
    assert_eq!(
        report(&src).lines().nth(1),
        Some("sphere { center 1 2 x radius 1 material m }")
    );
}

#[test]
fn header() {
    assert_eq!(
        error("image 1 1\n"),
        "t.snl:1:1: error: expected the header `snell 1`, found `image`"
    );
    assert_eq!(
        error(""),
        "t.snl:1:1: error: expected the header `snell 1`, found end of input"
    );
    assert_eq!(
        error("snell 2\n"),
        "t.snl:1:7: error: expected version 1 (`snell 1`), found `2`"
    );
    assert_eq!(
        error("# scene\nsnell 1.0\n"),
        "t.snl:2:7: error: expected version 1 (`snell 1`), found `1.0`"
    );
    assert_eq!(
        error("snell\nimage 1 1\n"),
        "t.snl:2:1: error: expected a version number, found `image`"
    );
}

#[test]
fn unknown_statement_and_key() {
    assert_eq!(
        line3("spehre { }"),
        "t.snl:3:1: error: expected a statement (image, camera, background, sky, ambient, outside_ior, \
         render, light, texture, material, sphere, plane, triangle, parallelogram, disk, box, cone, \
         cylinder), found `spehre`"
    );
    assert_eq!(
        line3("sphere { centre 0 0 0 }"),
        "t.snl:3:10: error: expected a key of sphere (center, radius, material) or `}`, found `centre`"
    );
    assert_eq!(
        line3("box { radius 1 }"),
        "t.snl:3:7: error: expected a key of box (min, max, material) or `}`, found `radius`"
    );
    assert_eq!(
        line3("material g { phong { } }"),
        "t.snl:3:14: error: expected a component (lambert, highlight, mirror, dielectric, select) or `}`, \
         found `phong`"
    );
    assert_eq!(
        line3("material g { mirror { colour 1 } }"),
        "t.snl:3:23: error: expected a key of mirror (color, weight, texture, mask, inverse_mask) or `}`, found `colour`"
    );
    assert_eq!(
        line3("render { fresnel fast }"),
        "t.snl:3:18: error: expected `exact` or `schlick`, found `fast`"
    );
    assert_eq!(
        line3("sphere center"),
        "t.snl:3:8: error: expected `{`, found `center`"
    );
    assert_eq!(
        line3("material { }"),
        "t.snl:3:10: error: expected a material name, found `{`"
    );
}

#[test]
fn end_of_input_points_after_the_last_token() {
    assert_eq!(
        error(&format!("{H}sphere {{\n\n")),
        "t.snl:3:9: error: expected a key of sphere (center, radius, material) or `}`, \
         found end of input"
    );
    assert_eq!(
        error(&format!("{H}light {{ position 1 2")),
        "t.snl:3:21: error: expected a number, found end of input"
    );
}

#[test]
fn missing_and_duplicate_keys() {
    assert_eq!(
        line3("sphere { center 0 0 0 material m }"),
        "t.snl:3:1: error: `sphere` is missing the key `radius`"
    );
    assert_eq!(
        line3("disk { center 0 0 0 normal 0 1 0 radius 1 }"),
        "t.snl:3:1: error: `disk` is missing the key `material`"
    );
    assert_eq!(
        line3("material g { dielectric { weight 0.5 } }"),
        "t.snl:3:14: error: `dielectric` is missing the key `ior`"
    );
    assert_eq!(
        line3("light { intensity 1 }"),
        "t.snl:3:1: error: `light` is missing the key `position`"
    );
    assert_eq!(
        line3("sphere { radius 1 radius 2 }"),
        "t.snl:3:19: error: duplicate key `radius`"
    );
    assert_eq!(
        line3("camera { fov 30 fov 40 }"),
        "t.snl:3:17: error: duplicate key `fov`"
    );
}

#[test]
fn duplicate_statements() {
    assert_eq!(
        error(&format!("{H}image 1 1\nimage 2 2\n")),
        "t.snl:4:1: error: duplicate `image` statement (it may appear once)"
    );
    assert_eq!(
        error(&format!("{H}camera {{ }}\n camera {{ }}\n")),
        "t.snl:4:2: error: duplicate `camera` statement (it may appear once)"
    );
}

#[test]
fn material_names() {
    assert_eq!(
        line3("sphere { center 0 0 0 radius 1 material glass }"),
        "t.snl:3:41: error: unknown material `glass` (materials must be defined before use)"
    );
    assert_eq!(
        error(&format!(
            "{H}sphere {{ center 0 0 0 radius 1 material n }}\nmaterial n {{ }}\n"
        )),
        "t.snl:3:41: error: unknown material `n` (materials must be defined before use)"
    );
    assert_eq!(
        line3("material m { }"),
        "t.snl:3:10: error: material `m` is already defined"
    );
}

#[test]
fn ranges() {
    assert_eq!(
        line3("sphere { center 0 0 0 radius -1 material m }"),
        "t.snl:3:30: error: expected a positive radius, found `-1`"
    );
    assert_eq!(
        line3("disk { center 0 0 0 normal 0 0 1 radius 0 material m }"),
        "t.snl:3:41: error: expected a positive radius, found `0`"
    );
    assert_eq!(
        line3("material g { dielectric { ior 0.5 } }"),
        "t.snl:3:31: error: expected an index of refraction of at least 1, found `0.5`"
    );
    assert_eq!(
        line3("outside_ior 0.9"),
        "t.snl:3:13: error: expected an index of refraction of at least 1, found `0.9`"
    );
    assert_eq!(
        line3("background 0.1 -0.2 0.3"),
        "t.snl:3:16: error: expected a non-negative background colour, found `-0.2`"
    );
    assert_eq!(
        line3("ambient -1"),
        "t.snl:3:9: error: expected a non-negative ambient colour, found `-1`"
    );
    assert_eq!(
        line3("material g { lambert { color 1 kd -1 } }"),
        "t.snl:3:35: error: expected a non-negative kd, found `-1`"
    );
    assert_eq!(
        line3("material g { highlight { ks 1 exponent -2 } }"),
        "t.snl:3:40: error: expected a non-negative exponent, found `-2`"
    );
    assert_eq!(
        line3("material g { mirror { color 1 -1 1 } }"),
        "t.snl:3:31: error: expected a non-negative color, found `-1`"
    );
    assert_eq!(
        line3("material g { dielectric { ior 1.5 absorption 1 1.5 1 } }"),
        "t.snl:3:48: error: expected absorption of at most 1, found `1.5`"
    );
    assert_eq!(
        line3("light { position 0 0 0 intensity -1 }"),
        "t.snl:3:34: error: expected a non-negative intensity, found `-1`"
    );
    assert_eq!(
        line3("render { min_contribution -0.1 }"),
        "t.snl:3:27: error: expected a non-negative min_contribution, found `-0.1`"
    );
}

#[test]
fn integers() {
    assert_eq!(
        line3("image 0 10"),
        "t.snl:3:7: error: expected an integer from 1 to 65535, found `0`"
    );
    assert_eq!(
        line3("image 10 99999999999999999999999"),
        "t.snl:3:10: error: expected an integer from 1 to 65535, found `99999999999999999999999`"
    );
    assert_eq!(
        line3("image 1.5 10"),
        "t.snl:3:7: error: expected an integer, found `1.5`"
    );
    assert_eq!(
        line3("render { max_depth 256 }"),
        "t.snl:3:20: error: expected an integer from 0 to 255, found `256`"
    );
    assert_eq!(
        line3("material g { dielectric { ior 1.5 priority 300 } }"),
        "t.snl:3:44: error: expected an integer from 0 to 255, found `300`"
    );
}

#[test]
fn non_finite_literals() {
    assert_eq!(
        line3("background nan"),
        "t.snl:3:12: error: expected a finite number, found `nan`"
    );
    assert_eq!(
        line3("light { position 0 0 inf }"),
        "t.snl:3:22: error: expected a finite number, found `inf`"
    );
    assert_eq!(
        line3("light { position 0 -Infinity 0 }"),
        "t.snl:3:20: error: expected a finite number, found `-Infinity`"
    );
    assert_eq!(
        line3("sphere { center 0 0 0 radius 1e999 material m }"),
        "t.snl:3:30: error: expected a finite number, found `1e999`"
    );
    assert_eq!(
        line3("material g { dielectric { ior NaN } }"),
        "t.snl:3:31: error: expected a finite number, found `NaN`"
    );
}

#[test]
fn out_of_range_for_f32() {
    let src = format!("{H}light {{ position 1 1e39 0 }}\n");
    assert!(parse::<f64>(&src).is_ok());
    let e = parse::<f32>(&src).unwrap_err();
    assert_eq!(
        e.report("t.snl", &src).to_string().lines().next().unwrap(),
        "t.snl:3:20: error: expected a number within the range f32 scenes may use, found `1e39`"
    );
    assert_eq!(e.kind, ErrorKind::OutOfRange { ty: "f32" });
    // Tiny but non-zero in f64, zero in f32.
    let src = format!("{H}sphere {{ center 0 0 0 radius 1e-50 material m }}\n");
    assert!(parse::<f64>(&src).is_ok());
    let e = parse::<f32>(&src).unwrap_err();
    assert_eq!((e.line, e.column, e.found), (3, 30, "1e-50"));
    assert_eq!(e.kind, ErrorKind::NotPositive { what: "radius" });
}

#[test]
fn zero_vectors_and_degenerate_shapes() {
    assert_eq!(
        line3("plane { point 0 0 0 normal 0 0 0 material m }"),
        "t.snl:3:28: error: expected a non-zero normal vector, found `0 0 0`"
    );
    assert_eq!(
        line3("disk { center 0 0 0 normal 0 -0 0 radius 1 material m }"),
        "t.snl:3:28: error: expected a non-zero normal vector, found `0 -0 0`"
    );
    assert_eq!(
        line3("triangle { a 0 0 0 b 1 1 1 c 2 2 2 material m }"),
        "t.snl:3:1: error: degenerate shape: triangle corners are collinear (zero area)"
    );
    assert_eq!(
        line3("parallelogram { corner 0 0 0 u 1 0 0 v 2 0 0 material m }"),
        "t.snl:3:40: error: degenerate shape: parallelogram edges u and v are parallel (zero area)"
    );
    assert_eq!(
        line3("parallelogram { corner 0 0 0 u 0 0 0 v 2 0 0 material m }"),
        "t.snl:3:32: error: expected a non-zero u vector, found `0 0 0`"
    );
    assert_eq!(
        line3("box { min 0 0 0 max 1 0 1 material m }"),
        "t.snl:3:21: error: degenerate shape: box is flat (min and max share a coordinate)"
    );
    // A vector written over two lines is shown up to the line end.
    assert_eq!(
        line3("plane { point 0 0 0 normal 0\n 0 0 material m }"),
        "t.snl:3:28: error: expected a non-zero normal vector, found `0 ...`"
    );
}

#[test]
fn cones_and_cylinders() {
    assert_eq!(
        line3("cone { base 0 0 0 apex 0 1 0 radius -1 material m }"),
        "t.snl:3:37: error: expected a non-negative radius, found `-1`"
    );
    assert_eq!(
        line3("cone { base 0 0 0 apex 0 1 0 radius 1 apex_radius -0.5 material m }"),
        "t.snl:3:51: error: expected a non-negative apex_radius, found `-0.5`"
    );
    assert_eq!(
        line3("cone { base 0 0 0 apex 0 0 0 radius 1 material m }"),
        "t.snl:3:24: error: degenerate shape: base and apex are the same point"
    );
    assert_eq!(
        line3("cone { base 0 0 0 apex 0 1 0 radius 0 material m }"),
        "t.snl:3:37: error: degenerate shape: cone radius and apex_radius are both zero"
    );
    assert_eq!(
        line3("cone { base 0 0 0 apex 0 1 0 radius 0 apex_radius 0 material m }"),
        "t.snl:3:51: error: degenerate shape: cone radius and apex_radius are both zero"
    );
    assert_eq!(
        line3("cone { base 0 0 0 radius 1 material m }"),
        "t.snl:3:1: error: `cone` is missing the key `apex`"
    );
    assert_eq!(
        line3("cylinder { base 0 0 0 apex 0 1 0 radius 0 material m }"),
        "t.snl:3:41: error: expected a positive radius, found `0`"
    );
    assert_eq!(
        line3("cylinder { base 0 0 0 apex 0 1 0 material m }"),
        "t.snl:3:1: error: `cylinder` is missing the key `radius`"
    );
    assert_eq!(
        line3("cylinder { apex_radius 1 }"),
        "t.snl:3:12: error: expected a key of cylinder (base, apex, radius, material) or `}`, \
         found `apex_radius`"
    );
    // Beyond sqrt(MAX / 16) the tracer's squares would overflow: refused at the number.
    assert_eq!(
        line3("cylinder { base 0 0 0 apex 1e300 0 0 radius 1 material m }"),
        "t.snl:3:28: error: expected a number within the range f64 scenes may use, found `1e300`"
    );
    // Fine: a pointed cone (apex_radius 0 by default), a cone pointing down, a cylinder.
    let s = parse::<f32>(&format!(
        "{H}cone {{ base 0 0 0 apex 0 1 0 radius 1 material m }}\n\
         cone {{ base 0 1 0 apex 0 0 0 radius 0 apex_radius 0.5 material m }}\n\
         cylinder {{ material m radius 0.2 apex 1 1 1 base 0 0 0 }}\n"
    ))
    .unwrap();
    assert_eq!(s.objects, 3);
}

#[test]
fn camera() {
    assert_eq!(
        line3("camera { eye 0 5 0 look_at 0 0 0 }"),
        "t.snl:3:1: error: camera up vector is parallel to the view direction (give a different `up`)"
    );
    assert_eq!(
        line3("camera { eye 0 0 5 up 0 0 1 }"),
        "t.snl:3:23: error: camera up vector is parallel to the view direction (give a different `up`)"
    );
    assert_eq!(
        line3("camera { eye 1 1 1 look_at 1 1 1 }"),
        "t.snl:3:28: error: camera eye and look_at are the same point"
    );
    assert_eq!(
        line3("camera { eye 0 0 0 }"),
        "t.snl:3:14: error: camera eye and look_at are the same point"
    );
    assert_eq!(
        line3("camera { up 0 0 0 }"),
        "t.snl:3:13: error: expected a non-zero up vector, found `0 0 0`"
    );
    assert_eq!(
        line3("camera { fov 180 }"),
        "t.snl:3:14: error: expected a field of view between 0 and 180 degrees (exclusive), \
         found `180`"
    );
    assert_eq!(
        line3("camera { fov -5 }"),
        "t.snl:3:14: error: expected a field of view between 0 and 180 degrees (exclusive), \
         found `-5`"
    );
}

#[test]
fn capacity_exceeded() {
    let two_spheres = format!(
        "{H}sphere {{ center 0 0 0 radius 1 material m }}\n\
         sphere {{ center 0 0 3 radius 1 material m }}\n"
    );
    let e = parse_with::<f32>(&two_spheres, 1, 1, 0).unwrap_err();
    assert_eq!(
        e.report("t.snl", &two_spheres).to_string(),
        "t.snl:4:1: error: too many objects (capacity 1)\n\
         sphere { center 0 0 3 radius 1 material m }\n^\n"
    );
    let e = parse_with::<f32>(&two_spheres, 2, 0, 0).unwrap_err();
    assert_eq!(e.to_string(), "2:1: error: too many materials (capacity 0)");
    let lights = "snell 1\nlight { position 0 0 0 }\nlight { position 1 0 0 }\n";
    let e = parse_with::<f64>(lights, 0, 0, 1).unwrap_err();
    assert_eq!(e.to_string(), "3:1: error: too many lights (capacity 1)");
    assert_eq!(
        e.kind,
        ErrorKind::TooMany {
            what: "lights",
            capacity: 1
        }
    );
}

#[test]
fn components() {
    assert_eq!(
        line3(
            "material g { lambert{color 1} mirror{color 1} highlight{exponent 1} \
             lambert{color 1} mirror{color 1} }"
        ),
        "t.snl:3:86: error: too many components (a material has at most 4)"
    );
    assert_eq!(
        line3("material g { dielectric { ior 1.5 } dielectric { ior 1.3 } }"),
        "t.snl:3:37: error: a material can have at most one dielectric component"
    );
}

#[test]
fn columns_count_characters_and_tabs_keep_the_caret_aligned() {
    // U+3000 is whitespace of three bytes: the column counts it once.
    let src = "snell 1\n\tbackground\u{3000}1 x\n";
    assert_eq!(
        report(src),
        "t.snl:2:15: error: expected a statement (image, camera, background, sky, ambient, outside_ior, \
         render, light, texture, material, sphere, plane, triangle, parallelogram, disk, box, cone, \
         cylinder), found `x`\n\
         \tbackground\u{3000}1 x\n\t             ^\n"
    );
    let e = parse::<f64>(src).unwrap_err();
    assert_eq!(e.offset, src.find('x').unwrap());
    // Non-ASCII tokens and control characters in messages.
    assert_eq!(
        line3("ambient é"),
        "t.snl:3:9: error: expected a number, found `é`"
    );
    assert_eq!(
        line3("ambient \u{1}"),
        "t.snl:3:9: error: expected a number, found `\\u{1}`"
    );
}

#[test]
fn crlf_line_ends() {
    let src = "snell 1\r\nimage 0 1\r\n";
    assert_eq!(
        report(src),
        "t.snl:2:7: error: expected an integer from 1 to 65535, found `0`\nimage 0 1\n      ^\n"
    );
}

#[test]
fn antialiasing() {
    assert_eq!(
        line3("render { samples 0 }"),
        "t.snl:3:18: error: expected at least 1 sample per pixel, found `0`"
    );
    assert_eq!(
        line3("render { samples 1000 }"),
        "t.snl:3:18: error: expected at most 256 samples per pixel, found `1000`"
    );
    assert_eq!(
        line3("render { samples 99999999999999999999999 }"),
        "t.snl:3:18: error: expected at most 256 samples per pixel, found \
         `99999999999999999999999`"
    );
    assert_eq!(
        line3("render { samples 8 }"),
        "t.snl:3:18: error: expected a square number of samples for stratified antialiasing \
         (1, 4, 9, 16, ..., 256), found `8`"
    );
    assert_eq!(
        line3("render { antialias adaptive samples 9 }"),
        "t.snl:3:37: error: expected 1, 4, 16, 64 or 256 samples for adaptive antialiasing \
         (squares per pixel at the finest subdivision), found `9`"
    );
    assert_eq!(
        line3("render { samples 4 contrast 0.01 }"),
        "t.snl:3:29: error: `contrast` applies to adaptive antialiasing only (add `antialias \
         adaptive`)"
    );
    assert_eq!(
        line3("render { antialias adaptive contrast -1 }"),
        "t.snl:3:38: error: expected a non-negative contrast, found `-1`"
    );
    assert_eq!(
        line3("render { antialias jittered }"),
        "t.snl:3:20: error: expected `stratified` or `adaptive`, found `jittered`"
    );
    assert_eq!(
        line3("render { samples 4 samples 4 }"),
        "t.snl:3:20: error: duplicate key `samples`"
    );
}

#[test]
fn sample_grids_too_fine_for_fixed_point() {
    use snell_core::Fixed;
    let fixed = |src: &str| match common::parse::<Fixed>(src) {
        Ok(s) => panic!("expected an error, parsed {s:?}"),
        Err(e) => format!("{}", e.report("t.snl", src))
            .lines()
            .next()
            .unwrap()
            .to_string(),
    };
    // 1024 pixels of 16 x 16 samples: 16384 positions across, one more than Q16.16 places exactly.
    assert_eq!(
        fixed("snell 1\nimage 1024 8\nrender { samples 256 }\n"),
        "t.snl:3:18: error: too many sample positions across the image for fixed: pixels times \
         samples per side must be at most 16383"
    );
    assert_eq!(
        fixed("snell 1\nimage 20000 8\n"),
        "t.snl:2:1: error: too many sample positions across the image for fixed: pixels times \
         samples per side must be at most 16383"
    );
    assert!(common::parse::<Fixed>("snell 1\nimage 1023 8\nrender { samples 256 }\n").is_ok());
    assert!(common::parse::<f32>("snell 1\nimage 20000 8\nrender { samples 256 }\n").is_ok());
}

#[test]
fn sky() {
    assert_eq!(
        line3("sky { up 0 0 1 }"),
        "t.snl:3:1: error: `sky` is missing the key `color`"
    );
    assert_eq!(
        line3("sky { color 1 exponent 17 }"),
        "t.snl:3:24: error: expected an integer from 0 to 16, found `17`"
    );
    assert_eq!(
        line3("sky { color 1 up 0 0 0 }"),
        "t.snl:3:18: error: expected a non-zero sky up vector, found `0 0 0`"
    );
    assert_eq!(
        line3("sky { color 1 -1 1 }"),
        "t.snl:3:15: error: expected a non-negative sky colour, found `-1`"
    );
    assert_eq!(
        error(&format!("{H}sky {{ color 1 }}\nsky {{ color 1 }}\n")),
        "t.snl:4:1: error: duplicate `sky` statement (it may appear once)"
    );
    assert_eq!(
        line3("sky { color 1 shade 2 }"),
        "t.snl:3:15: error: expected a key of sky (color, up, exponent) or `}`, found `shade`"
    );
}
