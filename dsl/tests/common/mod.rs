//! Helpers shared by the integration tests: parse into `Vec`-backed storage sized by `capacities`. Those
//! in `f64` come with the feature `f64` (`features.rs` is built without it too).
#![allow(dead_code)]

use snell_core::{Light, Material, Object, Real, Renderer};
use snell_dsl::{capacities, parse_scene, MaterialName, ParseError, SceneBuffers};

pub mod proptest_config;

/// What a successful parse produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    pub width: u32,
    pub height: u32,
    pub objects: usize,
    pub materials: usize,
    pub lights: usize,
    pub names: Vec<String>,
}

/// Parses `src` with storage sized by `capacities`, and checks that the scene constructs a renderer and
/// camera rays.
pub fn parse<R: Real>(src: &str) -> Result<Summary, ParseError<'_>> {
    let caps = capacities(src);
    parse_with::<R>(src, caps.objects, caps.materials, caps.lights)
}

/// Parses `src` into storage of the given capacities.
pub fn parse_with<R: Real>(
    src: &str,
    objects: usize,
    materials: usize,
    lights: usize,
) -> Result<Summary, ParseError<'_>> {
    let mut o = vec![Object::<R>::default(); objects];
    let mut m = vec![Material::<R>::default(); materials];
    let mut l = vec![Light::<R>::default(); lights];
    let mut n = vec![MaterialName::default(); materials];
    // Textures sized by `capacities`; every image the scene names is lent as a 2 x 2 placeholder.
    let caps = capacities(src);
    let mut t = vec![snell_core::Texture::<R>::default(); caps.textures];
    let mut tn = vec![MaterialName::default(); caps.textures];
    let mut uvs = vec![snell_core::TriangleUv::<R>::default(); caps.triangle_uvs];
    let texels = [128u8; 12];
    let images: Vec<_> = snell_dsl::image_files(src)
        .map(|name| snell_dsl::NamedImage {
            name,
            image: snell_core::Image::new(&texels, 2, 2, snell_core::TexelFormat::Rgb888).unwrap(),
        })
        .collect();
    let buffers = SceneBuffers::new(&mut o, &mut m, &mut l, &mut n)
        .with_textures(&mut t, &mut tn, &mut uvs, &images);
    let p = parse_scene::<R>(src, buffers)?;
    let renderer: Renderer<R> = Renderer::new(&p.scene)
        .unwrap_or_else(|e| panic!("parsed scene does not construct a renderer: {e}\n{src}"));
    renderer
        .camera_rays(p.width, p.height)
        .unwrap_or_else(|e| panic!("parsed scene has no camera rays: {e}\n{src}"));
    renderer
        .sampler(p.width, p.height)
        .unwrap_or_else(|e| panic!("parsed scene has no sample grid: {e}\n{src}"));
    Ok(Summary {
        width: p.width,
        height: p.height,
        objects: p.scene.objects.len(),
        materials: p.scene.materials.len(),
        lights: p.scene.lights.len(),
        names: p
            .material_names
            .iter()
            .map(|n| n.name.to_string())
            .collect(),
    })
}

/// The full report of the error `src` gives (as `f64`), for the file `t.snl`.
#[cfg(feature = "f64")]
pub fn report(src: &str) -> String {
    match parse::<f64>(src) {
        Ok(s) => panic!("expected an error, parsed {s:?}:\n{src}"),
        Err(e) => e.report("t.snl", src).to_string(),
    }
}

/// The first line of the report.
#[cfg(feature = "f64")]
pub fn error(src: &str) -> String {
    report(src).lines().next().unwrap_or("").to_string()
}

/// What a successful NFF parse produced.
#[derive(Debug, Clone, PartialEq)]
pub struct NffSummary {
    pub width: u32,
    pub height: u32,
    pub objects: usize,
    pub materials: usize,
    pub lights: usize,
    pub primitives: usize,
    pub skipped: usize,
    pub primitive_of: Vec<u32>,
}

/// Parses NFF `src` with storage sized by `nff_capacities`, and checks that the scene constructs a
/// renderer and camera rays.
pub fn parse_nff<R: Real>(src: &str) -> Result<NffSummary, ParseError<'_>> {
    let caps = snell_dsl::nff_capacities(src);
    parse_nff_with::<R>(src, caps, caps.objects)
}

/// Parses NFF `src` into storage of the given capacities (`primitive_of` entries apart).
pub fn parse_nff_with<R: Real>(
    src: &str,
    caps: snell_dsl::NffCapacities,
    primitive_of: usize,
) -> Result<NffSummary, ParseError<'_>> {
    with_nff::<R, _>(src, caps, primitive_of, |parsed| NffSummary {
        width: parsed.width,
        height: parsed.height,
        objects: parsed.scene.objects.len(),
        materials: parsed.scene.materials.len(),
        lights: parsed.scene.lights.len(),
        primitives: parsed.primitives,
        skipped: parsed.skipped,
        primitive_of: parsed.primitive_of.to_vec(),
    })
}

/// Parses NFF `src` into storage of the given capacities, checks that the scene constructs a renderer
/// and camera rays, and hands the result to `f`.
pub fn with_nff<R: Real, T>(
    src: &str,
    caps: snell_dsl::NffCapacities,
    primitive_of: usize,
    f: impl FnOnce(&snell_dsl::ParsedNff<'_, R>) -> T,
) -> Result<T, ParseError<'_>> {
    use snell_core::Vec3;
    let mut o = vec![Object::<R>::default(); caps.objects];
    let mut m = vec![Material::<R>::default(); caps.materials];
    let mut l = vec![Light::<R>::default(); caps.lights];
    let mut p = vec![0u32; primitive_of];
    let mut vs = vec![Vec3::<R>::ZERO; caps.max_polygon_vertices];
    let mut ns = vec![Vec3::<R>::ZERO; caps.max_polygon_vertices];
    let mut is = vec![0u32; caps.max_polygon_vertices];
    let buffers =
        snell_dsl::NffBuffers::new(&mut o, &mut m, &mut l, &mut p, &mut vs, &mut ns, &mut is);
    let parsed = snell_dsl::parse_nff::<R>(src, buffers)?;
    let renderer: Renderer<R> = Renderer::new(&parsed.scene)
        .unwrap_or_else(|e| panic!("parsed NFF does not construct a renderer: {e}\n{src}"));
    renderer
        .camera_rays(parsed.width, parsed.height)
        .unwrap_or_else(|e| panic!("parsed NFF has no camera rays: {e}\n{src}"));
    Ok(f(&parsed))
}

/// The full report of the error NFF `src` gives (as `R`), for the file `t.nff`.
pub fn nff_report_as<R: Real>(src: &str) -> String {
    match parse_nff::<R>(src) {
        Ok(s) => panic!("expected an error, parsed {s:?}:\n{src}"),
        Err(e) => e.report("t.nff", src).to_string(),
    }
}

/// The full report of the error NFF `src` gives (as `f64`), for the file `t.nff`.
#[cfg(feature = "f64")]
pub fn nff_report(src: &str) -> String {
    nff_report_as::<f64>(src)
}

/// The first line of the report of the error NFF `src` gives (as `f64`).
#[cfg(feature = "f64")]
pub fn nff_error(src: &str) -> String {
    nff_report(src).lines().next().unwrap_or("").to_string()
}
