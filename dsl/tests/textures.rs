//! Textures in the scene language: every kind parses into the texture it names, materials bind them,
//! `select` picks whole materials, triangles take per-vertex `uv`, and every mistake is located.
#![cfg(feature = "textures")]

mod common;

use common::{error, parse};
use snell_core::{
    ColorSpace, Filter, Image, Material, Pattern, Rgb, TexelFormat, Texture, TextureTarget,
    TriangleUv, Vec3, Wrap,
};
use snell_dsl::{capacities, image_files, parse_scene, MaterialName, NamedImage, SceneBuffers};

/// Parses `src` as `f64` with texture storage and a 2 x 2 image for every file it names, and hands
/// the textures, materials and triangle uv table to `f`.
fn with_textures<T>(
    src: &str,
    f: impl FnOnce(&[Texture<'_, f64>], &[Material<f64>], &[TriangleUv<f64>], &[MaterialName<'_>]) -> T,
) -> T {
    let caps = capacities(src);
    let mut o = vec![Default::default(); caps.objects];
    let mut m = vec![Material::default(); caps.materials];
    let mut l = vec![Default::default(); caps.lights];
    let mut n = vec![MaterialName::default(); caps.materials];
    let mut t = vec![Texture::default(); caps.textures];
    let mut tn = vec![MaterialName::default(); caps.textures];
    let mut uvs = vec![TriangleUv::default(); caps.triangle_uvs];
    let texels = [0u8, 0, 0, 255, 255, 255, 255, 255, 255, 0, 0, 0];
    let images: Vec<_> = image_files(src)
        .map(|name| NamedImage {
            name,
            image: Image::new(&texels, 2, 2, TexelFormat::Rgb888).unwrap(),
        })
        .collect();
    let buffers = SceneBuffers::new(&mut o, &mut m, &mut l, &mut n)
        .with_textures(&mut t, &mut tn, &mut uvs, &images);
    let p = parse_scene::<f64>(src, buffers).unwrap_or_else(|e| panic!("{}", e.report("t", src)));
    snell_core::Renderer::<f64>::new(&p.scene).unwrap();
    f(
        p.scene.textures,
        p.scene.materials,
        p.scene.triangle_uvs,
        p.texture_names,
    )
}

#[test]
fn every_kind_of_texture() {
    let src = r#"snell 1
texture plain uniform { color 0.5 0.25 1 }
texture checks checker { a 0.9 b 0.1 scale 0.5 offset 0 -0.25 0 }
texture lines stripes { a 1 0 0 b 0 0 1 rotate 0 0 90 }
texture grain wood { turbulence 0.1 scale 0.05 rotate 90 0 0 }
texture veins marble { a 0.2 b 0.9 0.9 0.85 turbulence 3 octaves 6 scale 0.3 }
texture fuzz noise { octaves 3 scale 1 2 3 }
texture map image { file "maps/e x.png" wrap repeat clamp filter nearest encoding linear scale 2 0.5 offset 1 0 }
material m { lambert { texture checks } }
"#;
    with_textures(src, |t, _, _, names| {
        assert_eq!(t.len(), 7);
        assert_eq!(
            names.iter().map(|n| n.name).collect::<Vec<_>>(),
            ["plain", "checks", "lines", "grain", "veins", "fuzz", "map"]
        );
        let at = |i: usize, p: [f64; 3]| t[i].value(Vec3::new(p[0], p[1], p[2]), (0.0, 0.0));
        assert_eq!(at(0, [7.0, 8.0, 9.0]), Rgb::new(0.5, 0.25, 1.0));
        // Squares of 0.5; the offset puts y = 0 mid-cell.
        assert_eq!(at(1, [0.25, 0.0, 0.25]), Rgb::splat(0.9));
        assert_eq!(at(1, [0.75, 0.0, 0.25]), Rgb::splat(0.1));
        // Stripes turned 90 degrees about z run across y.
        assert_eq!(at(2, [0.0, 0.5, 0.0]), Rgb::new(1.0, 0.0, 0.0));
        assert_eq!(at(2, [0.0, 1.5, 0.0]), Rgb::new(0.0, 0.0, 1.0));
        let Texture::Solid(s) = &t[4] else { panic!() };
        assert!(matches!(
            s.pattern(),
            Pattern::Marble { turbulence, octaves: 6, .. } if *turbulence == 3.0
        ));
        let Texture::Image(img) = &t[6] else { panic!() };
        assert_eq!(img.wrap, [Wrap::Repeat, Wrap::Clamp]);
        assert_eq!(img.filter, Filter::Nearest);
        assert_eq!(img.color_space, ColorSpace::Linear);
        assert_eq!(img.texture_coordinates((3.0, 0.25)), (1.0, 0.5));
    });
}

#[test]
fn materials_bind_textures_and_select() {
    let src = r#"snell 1
texture checks checker { }
texture dots noise { }
material glass { dielectric { ior 1.5 mask dots } lambert { color 0.2 inverse_mask dots } }
material chrome { mirror { texture checks weight 0.9 } highlight { ks 0.3 exponent 50 mask checks } }
material tiles { select { texture checks materials glass chrome } }
sphere { center 0 0 0 radius 1 material tiles }
"#;
    with_textures(src, |_, m, _, _| {
        let b = m[0].bindings();
        assert_eq!(b.len(), 2);
        assert_eq!(
            (b[0].component, b[0].target, b[0].texture),
            (0, TextureTarget::Weight, 1)
        );
        assert_eq!(
            (b[1].component, b[1].target),
            (1, TextureTarget::InverseWeight)
        );
        let b = m[1].bindings();
        assert_eq!(
            (b[0].component, b[0].target, b[0].texture),
            (0, TextureTarget::Color, 0)
        );
        assert_eq!((b[1].component, b[1].target), (1, TextureTarget::Weight));
        // A textured mirror's colour defaults to 1: the texture's colour as is.
        assert_eq!(
            m[1].components()[0].lobe,
            snell_core::Lobe::Mirror { color: Rgb::WHITE }
        );
        let s = m[2].selection().unwrap();
        assert_eq!((s.texture, s.materials), (0, [0, 1]));
        assert!(m[2].components().is_empty());
    });
}

#[test]
fn triangles_take_per_vertex_uv() {
    let src = "snell 1
material m { lambert { color 1 } }
triangle { a 0 0 0 b 1 0 0 c 0 1 0 material m }
triangle { a 0 0 0 b 1 0 0 c 0 1 0 uv 0 1  1 1  0 0 material m }
";
    assert_eq!(capacities(src).triangle_uvs, 1);
    with_textures(src, |_, _, uvs, _| {
        assert_eq!(uvs.len(), 1);
        assert_eq!(uvs[0].object, 1);
        assert_eq!(uvs[0].uv, [(0.0, 1.0), (1.0, 1.0), (0.0, 0.0)]);
    });
}

#[test]
fn image_files_are_the_quoted_strings() {
    let src = "snell 1\n# \"comment\"\ntexture a image { file \"a.png\" }\ntexture b image { file \"dir/b c.png\" } # \"x\"\n";
    assert_eq!(
        image_files(src).collect::<Vec<_>>(),
        ["a.png", "dir/b c.png"]
    );
    assert_eq!(image_files("\"unclosed").count(), 0);
    assert_eq!(capacities(src).textures, 2);
}

#[test]
fn texture_errors_are_located() {
    let t = "snell 1\ntexture t checker { }\n";
    assert_eq!(
        error(&format!("{t}texture t wood {{ }}")),
        "t.snl:3:9: error: texture `t` is already defined"
    );
    assert_eq!(
        error("snell 1\nmaterial m { lambert { texture nope } }"),
        "t.snl:2:32: error: unknown texture `nope` (textures must be defined before use)"
    );
    assert_eq!(
        error("snell 1\ntexture t plaid { }"),
        "t.snl:2:11: error: expected a texture kind (uniform, checker, stripes, wood, marble, noise, \
         image), found `plaid`"
    );
    assert_eq!(
        error("snell 1\ntexture t checker { scale 1 0 1 }"),
        "t.snl:2:29: error: expected a non-zero scale, found `0`"
    );
    assert_eq!(
        error("snell 1\ntexture t marble { octaves 0 }"),
        "t.snl:2:28: error: expected an integer from 1 to 8, found `0`"
    );
    assert_eq!(
        error("snell 1\ntexture t checker { a -1 }"),
        "t.snl:2:23: error: expected a non-negative color, found `-1`"
    );
    assert_eq!(
        error("snell 1\ntexture t image { wrap repeat }"),
        "t.snl:2:1: error: `texture` is missing the key `file`"
    );
    assert_eq!(
        error("snell 1\ntexture t image { file \"x.png }"),
        "t.snl:2:24: error: expected a closing `\"` on the same line (no `#` or braces inside a \
         string), found `\"x.png`"
    );
    assert_eq!(
        error("snell 1\ntexture t checker { file \"x\" }"),
        "t.snl:2:21: error: expected a key of checker (a, b, scale, rotate, offset) or `}`, found \
         `file`"
    );
    assert_eq!(
        error(&format!("{t}material m {{ highlight {{ exponent 2 texture t }} }}")),
        "t.snl:3:37: error: expected a key of highlight (ks, exponent, mask, inverse_mask) or `}`, \
         found `texture`"
    );
    // A lambert lobe without a colour needs a texture.
    assert_eq!(
        error("snell 1\nmaterial m { lambert { kd 1 } }"),
        "t.snl:2:14: error: `lambert` is missing the key `color`"
    );
}

#[test]
fn select_errors_are_located() {
    let head = "snell 1\ntexture t checker { }\nmaterial a { lambert { color 1 } }\n";
    assert_eq!(
        error(&format!(
            "{head}material s {{ lambert {{ color 1 }} select {{ texture t materials a a }} }}"
        )),
        "t.snl:4:34: error: a material with `select` has no other components (it is one of two \
         whole materials)"
    );
    assert_eq!(
        error(&format!(
            "{head}material s {{ select {{ texture t materials a a }} mirror {{ color 1 }} }}"
        )),
        "t.snl:4:49: error: a material with `select` has no other components (it is one of two \
         whole materials)"
    );
    assert_eq!(
        error(&format!(
            "{head}material s {{ select {{ texture t materials a b }} }}"
        )),
        "t.snl:4:45: error: unknown material `b` (materials must be defined before use)"
    );
    assert_eq!(
        error(&format!(
            "{head}material s {{ select {{ texture t materials a a }} }}\nmaterial u {{ select {{ texture t materials a s }} }}"
        )),
        "t.snl:5:45: error: material `s` selects between materials itself: select plain materials"
    );
    assert_eq!(
        error(&format!(
            "{head}material s {{ select {{ materials a a }} }}"
        )),
        "t.snl:4:14: error: `select` is missing the key `texture`"
    );
}

#[test]
fn a_device_lends_images_by_name_and_storage_limits_hold() {
    // No image lent under that name: the error points at the name.
    let caps = "snell 1\ntexture e image { file \"earth\" }\n";
    let mut t = [Texture::<f32>::default()];
    let mut tn = [MaterialName::default()];
    let buffers = SceneBuffers::new(&mut [], &mut [], &mut [], &mut []).with_textures(
        &mut t,
        &mut tn,
        &mut [],
        &[],
    );
    let e = parse_scene::<f32>(caps, buffers).unwrap_err();
    assert_eq!(
        e.to_string(),
        "2:24: error: no image `\"earth\"` was lent to the parser (a host loads the files a scene \
         names; a device lends its images by these names)"
    );
    // Without texture storage (SceneBuffers::new alone) a texture is a capacity error.
    let src = "snell 1\ntexture t checker { }";
    let e =
        parse_scene::<f32>(src, SceneBuffers::new(&mut [], &mut [], &mut [], &mut [])).unwrap_err();
    assert_eq!(e.to_string(), "2:1: error: too many textures (capacity 0)");
    // The shared helper lends storage sized by `capacities`: the same scene parses.
    assert!(parse::<f32>(src).is_ok());
}
