//! Compile-time features: a scene that needs one this build leaves out is refused where it first needs it,
//! located (`FILE:LINE:COL`) and naming the feature; with the feature it parses and renders.
//!
//! Written for `f32` so that it builds with any set of features; CI runs it with features off
//! (`cargo test -p snell-dsl --no-default-features --features ... --test features`).

mod common;

use snell_core::BuildFeature;
use snell_dsl::ErrorKind;

const HEAD: &str = "snell 1\nimage 8 8\ncamera { eye 0 0 5 look_at 0 0 0 fov 40 }\n\
                    light { position 5 5 5 intensity 1 }\n";

/// `body` after [`HEAD`] (four lines) parses with `feature`, and without it fails at `line:col` of the
/// whole text, with a report naming the feature.
fn expect(feature: BuildFeature, body: &str, line: usize, column: usize) {
    let src = format!("{HEAD}{body}");
    let result = common::parse::<f32>(&src);
    if feature.enabled() {
        if let Err(e) = result {
            panic!("{feature} is in this build:\n{}", e.report("t.snl", &src));
        }
        return;
    }
    let e = result.expect_err("parsed without the feature");
    assert_eq!(
        (e.line, e.column, e.kind),
        (line, column, ErrorKind::Disabled(feature)),
        "{}",
        e.report("t.snl", &src)
    );
    let report = e.report("t.snl", &src).to_string();
    let first = report.lines().next().unwrap();
    assert!(
        first.starts_with(&format!("t.snl:{line}:{column}: error: "))
            && first.contains(&format!("`{}` feature", feature.name())),
        "{report}"
    );
}

#[test]
fn dielectrics_are_refused_at_the_component() {
    expect(
        BuildFeature::Dielectrics,
        "material glass { dielectric { ior 1.5 } }\nsphere { center 0 0 0 radius 1 material glass }\n",
        5,
        18,
    );
    // After another component, at the second one.
    expect(
        BuildFeature::Dielectrics,
        "material m {\n  lambert { color 1 1 1 kd 0.2 }\n  dielectric { ior water }\n}\n\
         sphere { center 0 0 0 radius 1 material m }\n",
        7,
        3,
    );
}

#[test]
fn textures_are_refused_at_the_texture_statement() {
    expect(
        BuildFeature::Textures,
        "texture c checker { scale 0.5 }\nmaterial m { lambert { color 1 1 1 texture c } }\n\
         sphere { center 0 0 0 radius 1 material m }\n",
        5,
        1,
    );
}

#[test]
fn texture_bindings_and_selections_are_refused_without_textures() {
    // Without textures no texture can be defined, so the bindings are refused first at their keys (with
    // textures, the name is unknown).
    let src = format!("{HEAD}material m {{ lambert {{ color 1 1 1 mask t }} }}\n");
    let e = common::parse::<f32>(&src).unwrap_err();
    let kind = if BuildFeature::Textures.enabled() {
        ErrorKind::UnknownTexture
    } else {
        ErrorKind::Disabled(BuildFeature::Textures)
    };
    assert_eq!((e.line, e.kind), (5, kind));
    let src =
        format!("{HEAD}material a {{ }}\nmaterial m {{ select {{ texture t materials a a }} }}\n");
    let e = common::parse::<f32>(&src).unwrap_err();
    if BuildFeature::Textures.enabled() {
        assert_eq!((e.line, e.kind), (6, ErrorKind::UnknownTexture));
    } else {
        assert_eq!(
            (e.line, e.column, e.kind),
            (6, 14, ErrorKind::Disabled(BuildFeature::Textures))
        );
    }
}

#[test]
fn image_textures_are_refused_at_their_kind() {
    let body = "texture e image { file \"e.rgb\" }\nmaterial m { lambert { texture e } }\n\
                sphere { center 0 0 0 radius 1 material m }\n";
    if BuildFeature::Textures.enabled() {
        expect(BuildFeature::ImageTextures, body, 5, 11);
    } else {
        expect(BuildFeature::Textures, body, 5, 1);
    }
}

#[test]
fn nff_transparent_fills_are_refused_at_their_transmittance() {
    let src = "v\nfrom 0 0 5\nat 0 0 0\nup 0 1 0\nangle 40\nhither 1\nresolution 8 8\n\
               f 1 1 1 0.5 0 0 0.8 1.5\ns 0 0 0 1\n";
    let result = common::parse_nff::<f32>(src);
    if BuildFeature::Dielectrics.enabled() {
        assert!(result.is_ok(), "{:?}", result.err());
        return;
    }
    let e = result.unwrap_err();
    assert_eq!(
        (e.line, e.column, e.kind),
        (8, 17, ErrorKind::Disabled(BuildFeature::Dielectrics))
    );
    assert!(e
        .report("t.nff", src)
        .to_string()
        .contains("`dielectrics` feature"));
    // Opaque fills are fine.
    let opaque = src.replace("0.8 1.5", "0 1");
    assert!(common::parse_nff::<f32>(&opaque).is_ok());
}

#[test]
fn antialiasing_is_refused_at_its_keys() {
    // More samples than one: at the count.
    expect(BuildFeature::Antialias, "render { samples 4 }\n", 5, 18);
    // Adaptive sampling and its contrast: at the key.
    expect(
        BuildFeature::Antialias,
        "render { antialias adaptive }\n",
        5,
        10,
    );
    expect(
        BuildFeature::Antialias,
        "render { samples 16 antialias adaptive contrast 0.01 }\n",
        5,
        21,
    );
    expect(
        BuildFeature::Antialias,
        "render { max_depth 3 contrast 0.01 antialias adaptive }\n",
        5,
        22,
    );
    // One sample, the default, in every build.
    let src = format!("{HEAD}render {{ samples 1 max_depth 3 }}\n");
    // `common::parse` also builds a renderer and its camera rays.
    let scene =
        common::parse::<f32>(&src).unwrap_or_else(|e| panic!("{}", e.report("t.snl", &src)));
    assert_eq!((scene.width, scene.height, scene.objects), (8, 8, 0));
}
