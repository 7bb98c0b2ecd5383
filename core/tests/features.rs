//! Compile-time features: a scene that needs one this build leaves out is refused by `Renderer::new`,
//! naming the feature and the material, and one that does not need it renders as before.
//!
//! Written against `f32` and the scene model alone, so that it builds with any set of features; CI runs it
//! with features off (`cargo test -p snell-core --no-default-features --features ... --test features`).

use snell_core::{
    Antialias, AntialiasError, BuildFeature, Component, Dielectric, Image, ImageTexture, Light,
    Lobe, Material, NoObserver, Object, Pattern, PixelSink, Renderer, Rgb, Scene, SceneError,
    Shape, Stats, TexelFormat, Texture, TextureBinding, TextureTarget, Transform, Vec3,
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
    assert_eq!(
        BuildFeature::Antialias.enabled(),
        cfg!(feature = "antialias")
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

/// Collects an 8 x 8 image.
struct Collect([Rgb<f32>; 64]);

impl PixelSink<f32> for Collect {
    type Error = ();
    fn write_span(&mut self, x0: u32, y: u32, pixels: &[Rgb<f32>]) -> Result<(), ()> {
        let at = (y * 8 + x0) as usize;
        self.0[at..at + pixels.len()].copy_from_slice(pixels);
        Ok(())
    }
}

#[test]
fn antialiasing_is_refused_without_its_feature_and_one_sample_renders_alike() {
    let on = BuildFeature::Antialias.enabled();
    // The constructors: one sample in every build, more only with the feature.
    assert_eq!(Antialias::<f32>::stratified(1), Ok(Antialias::ONE_SAMPLE));
    let four = Antialias::<f32>::stratified(4);
    let adaptive = Antialias::<f32>::adaptive(1, 1.0 / 255.0);
    if on {
        assert_eq!(four, Ok(Antialias::Stratified { side: 2 }));
        assert!(adaptive.is_ok());
    } else {
        assert_eq!(four, Err(AntialiasError::Disabled));
        assert_eq!(adaptive, Err(AntialiasError::Disabled));
        // Range errors still come first.
        assert_eq!(
            Antialias::<f32>::stratified(8),
            Err(AntialiasError::NotSquare(8))
        );
    }

    let materials = [Material::new(&[lambert()]).unwrap()];
    let objects = [Object {
        shape: Shape::sphere(Vec3::new(0.0, 0.0, 0.0), 1.0).unwrap(),
        material: 0,
    }];
    let lights = [Light {
        position: Vec3::new(0.0, 5.0, 5.0),
        intensity: Rgb::splat(1.0),
    }];
    let mut scene = Scene::new(&objects, &materials, &lights);
    scene.camera.eye = Vec3::new(0.0, 0.0, 4.0);

    // One sample: `Renderer::render` is the camera ray through each pixel centre, bit for bit.
    let renderer: Renderer<'_, '_, f32> = Renderer::new(&scene).unwrap();
    let mut sink = Collect([Rgb::BLACK; 64]);
    let mut buffer = [Rgb::BLACK; 3];
    let stats = renderer.render(8, 8, &mut buffer, &mut sink).unwrap();
    assert_eq!(stats.pixels, 64);
    let rays = renderer.camera_rays(8, 8).unwrap();
    let mut alone = Stats::default();
    let mut lit = 0;
    for (i, px) in sink.0.iter().enumerate() {
        let (x, y) = (i as u32 % 8, i as u32 / 8);
        let c = renderer.trace(rays.ray(x, y), &mut alone, &mut NoObserver);
        assert_eq!(
            [c.r.to_bits(), c.g.to_bits(), c.b.to_bits()],
            [px.r.to_bits(), px.g.to_bits(), px.b.to_bits()],
            "pixel ({x}, {y})"
        );
        lit += usize::from(c.r > 0.0);
    }
    assert!(lit > 0 && lit < 64, "the sphere covers part of the image");

    // More samples: rendered with the feature, refused by `Renderer::new` without.
    scene.settings.antialias = Antialias::Stratified { side: 2 };
    match Renderer::<f32>::new(&scene) {
        Ok(r) => {
            assert!(on, "accepted without the feature");
            let mut sink = Collect([Rgb::BLACK; 64]);
            let stats = r.render(8, 8, &mut buffer, &mut sink).unwrap();
            assert_eq!(stats.pixels, 64);
            assert!(sink.0.iter().all(|c| c.is_finite()));
        }
        Err(e) => {
            assert!(!on, "refused with the feature: {e}");
            assert_eq!(e, SceneError::Antialias(AntialiasError::Disabled));
            let message = e.to_string();
            assert!(message.contains("`antialias` feature"), "{message}");
        }
    }
}
