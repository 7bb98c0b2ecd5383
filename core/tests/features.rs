//! Compile-time features: a scene that needs one this build leaves out is refused by `Renderer::new`,
//! naming the feature and the material, and one that does not need it renders as before.
//!
//! Written against `f32` and the scene model alone, so that it builds with any set of features; CI runs it
//! with features off (`cargo test -p snell-core --no-default-features --features ... --test features`).

use snell_core::{
    BuildFeature, Component, Dielectric, Image, ImageTexture, Light, Lobe, Material, NoObserver,
    Object, Pattern, Renderer, Rgb, Scene, SceneError, Shape, Stats, TexelFormat, Texture,
    TextureBinding, TextureTarget, Transform, Vec3,
};

fn lambert() -> Component<f32> {
    Component {
        weight: 0.8,
        lobe: Lobe::Lambert {
            color: Rgb::splat(1.0),
            ka: 0.1,
        },
    }
}

fn glass() -> Component<f32> {
    Component {
        weight: 1.0,
        lobe: Lobe::Dielectric(Dielectric {
            ior: 1.5,
            absorption: Rgb::new(0.9, 0.8, 0.7),
            priority: 0,
        }),
    }
}

/// Material 0 is plain; material 1 is `m`.
fn check(m: Material<f32>, textures: &[Texture<'_, f32>]) -> Result<(), SceneError> {
    let materials = [Material::new(&[lambert()]).unwrap(), m];
    let objects = [
        Object {
            shape: Shape::sphere(Vec3::new(-1.0, 0.0, 0.0), 1.0).unwrap(),
            material: 0,
        },
        Object {
            shape: Shape::sphere(Vec3::new(1.0, 0.0, 0.0), 1.0).unwrap(),
            material: 1,
        },
    ];
    let lights = [Light {
        position: Vec3::new(0.0, 5.0, 5.0),
        intensity: Rgb::splat(1.0),
    }];
    let mut scene = Scene::new(&objects, &materials, &lights);
    scene.textures = textures;
    let renderer: Renderer<'_, '_, f32> = Renderer::new(&scene)?;
    // A scene that is accepted renders: finite pixels.
    let rays = renderer.camera_rays(8, 8).unwrap();
    let mut stats = Stats::default();
    for (x, y) in [(2, 4), (4, 4), (6, 4)] {
        let c = renderer.trace(rays.ray(x, y), &mut stats, &mut NoObserver);
        assert!(c.is_finite());
    }
    Ok(())
}

/// Accepted with the feature, refused naming it and material 1 without.
fn expect(feature: BuildFeature, result: Result<(), SceneError>) {
    if feature.enabled() {
        assert_eq!(result, Ok(()), "{feature} is in this build");
    } else {
        let e = result.unwrap_err();
        assert_eq!(
            e,
            SceneError::Disabled {
                feature,
                material: 1
            }
        );
        let message = e.to_string();
        assert!(
            message.contains(&format!("`{}` feature", feature.name()))
                && message.contains("material 1"),
            "{message}"
        );
    }
}

#[test]
fn the_features_are_the_cargo_features() {
    assert_eq!(BuildFeature::Textures.enabled(), cfg!(feature = "textures"));
    assert_eq!(
        BuildFeature::ImageTextures.enabled(),
        cfg!(feature = "image-textures")
    );
    assert_eq!(
        BuildFeature::Dielectrics.enabled(),
        cfg!(feature = "dielectrics")
    );
    // Image textures come with textures.
    assert!(!BuildFeature::ImageTextures.enabled() || BuildFeature::Textures.enabled());
}

#[test]
fn scenes_without_the_left_out_features_render() {
    let mirror = Component {
        weight: 0.5,
        lobe: Lobe::Mirror {
            color: Rgb::splat(0.9),
        },
    };
    let highlight = Component {
        weight: 0.3,
        lobe: Lobe::Highlight { exponent: 20.0 },
    };
    assert_eq!(
        check(Material::new(&[lambert(), mirror, highlight]).unwrap(), &[]),
        Ok(())
    );
}

#[test]
fn dielectrics_are_refused_without_their_feature() {
    expect(
        BuildFeature::Dielectrics,
        check(Material::new(&[glass()]).unwrap(), &[]),
    );
    // Also as one component of several.
    expect(
        BuildFeature::Dielectrics,
        check(Material::new(&[lambert(), glass()]).unwrap(), &[]),
    );
}

#[test]
fn textures_are_refused_without_their_feature() {
    let checker = [Texture::solid(
        Pattern::Checker([Rgb::splat(0.9), Rgb::splat(0.1)]),
        Transform::IDENTITY,
    )
    .unwrap()];
    for target in [
        TextureTarget::Color,
        TextureTarget::Weight,
        TextureTarget::InverseWeight,
    ] {
        let mut m = Material::new(&[lambert()]).unwrap();
        m.bind(TextureBinding {
            component: 0,
            target,
            texture: 0,
        })
        .unwrap();
        expect(BuildFeature::Textures, check(m, &checker));
    }
    // A selection of two whole materials by a texture (material 0 on both sides: a plain material).
    expect(
        BuildFeature::Textures,
        check(Material::select(0, [0, 0]), &checker),
    );
}

#[test]
fn image_textures_are_refused_without_their_feature() {
    static TEXELS: [u8; 12] = [255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255];
    let image = Image::new(&TEXELS, 2, 2, TexelFormat::Rgb888).unwrap();
    let textures = [Texture::Image(ImageTexture::new(image))];
    let mut m = Material::new(&[lambert()]).unwrap();
    m.bind(TextureBinding {
        component: 0,
        target: TextureTarget::Color,
        texture: 0,
    })
    .unwrap();
    // Without textures at all, the binding is what is refused.
    let feature = if BuildFeature::Textures.enabled() {
        BuildFeature::ImageTextures
    } else {
        BuildFeature::Textures
    };
    expect(feature, check(m, &textures));
    // An image that no material uses is no reason to refuse.
    assert_eq!(
        check(Material::new(&[lambert()]).unwrap(), &textures),
        Ok(())
    );
}
