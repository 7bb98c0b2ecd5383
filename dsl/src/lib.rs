//! # snell-dsl
//!
//! The Snell scene language (`.snl`, version 1): a compact text format for scenes written by hand,
//! parsed with nom without allocating. The parser borrows the source and fills storage the caller lends
//! (a `Vec`'s slice on a host, a static array on a device); see `docs/scene-language.md` for the
//! language.
//!
//! The crate also reads NFF, the format of Eric Haines' Standard Procedural Databases, the same way:
//! [`nff_capacities`] sizes the storage, [`parse_nff`] fills it; see `docs/nff.md`.
//!
//! ```
//! use snell_core::{Light, Material, Object, Renderer};
//! use snell_dsl::{capacities, parse_scene, MaterialName, SceneBuffers};
//!
//! let src = "snell 1
//! image 64 48
//! camera { eye 0 1 5 look_at 0 0 0 fov 40 }
//! material red { lambert { color 1 0.2 0.2 kd 0.8 } }
//! sphere { center 0 0 0 radius 1 material red }
//! light { position 5 5 5 intensity 1 }
//! ";
//! let caps = capacities(src);
//! let mut objects = vec![Object::default(); caps.objects];
//! let mut materials = vec![Material::default(); caps.materials];
//! let mut lights = vec![Light::default(); caps.lights];
//! let mut names = vec![MaterialName::default(); caps.materials];
//! let buffers = SceneBuffers::new(&mut objects, &mut materials, &mut lights, &mut names);
//! let parsed = parse_scene::<f32>(src, buffers).unwrap();
//! assert_eq!((parsed.width, parsed.height), (64, 48));
//! assert_eq!(parsed.material_names[0].name, "red");
//! let renderer: Renderer<f32> = Renderer::new(&parsed.scene).unwrap();
//! assert!(renderer.camera_rays(parsed.width, parsed.height).is_ok());
//! ```
//!
//! Errors print like a compiler's, with [`ParseError::report`]:
//!
//! ```text
//! scene.snl:5:30: error: expected a positive radius, found `-1`
//! sphere { center 0 0 0 radius -1 material red }
//!                              ^
//! ```
//!
//! # Features
//! As snell-core's, all on by default, each turning on snell-core's of the same name: `textures`,
//! `image-textures`, `dielectrics`, `bvh`, `fixed`, `f64`. One more, `fast-float-parse` (on by
//! default), reads numbers with `core`'s `f64::from_str` rather than the crate's own
//! [`parse_decimal`]: the same values, faster on long literals, about 12 KB more flash.
//!
//! Without `textures`, `image-textures` or `dielectrics` the parser refuses a scene that needs it at
//! the statement that does, with [`ErrorKind::Disabled`], so that it is never rendered without them:
//!
//! ```text
//! glass.snl:5:18: error: `dielectric` needs dielectrics, which this build leaves out (snell-dsl without its `dielectrics` feature)
//! ```
#![cfg_attr(not(test), no_std)]
#![forbid(unsafe_code)]
#![deny(missing_docs)]

mod build;
mod decimal;
mod error;
mod lex;
mod names;
mod nff;
mod syntax;
#[cfg(feature = "textures")]
mod texture;

use snell_core::{Image, Light, Material, Object, Pool, Real, Scene, Texture, TriangleUv};

pub use decimal::parse as parse_decimal;
pub use error::{ErrorKind, Message, ParseError, Report};
pub use names::MaterialName;
pub use nff::{
    nff_capacities, parse_nff, NffBuffers, NffCapacities, ParsedNff, NFF_AMBIENT,
    NFF_MAX_POLYGON_VERTICES, NFF_NO_HIGHLIGHT,
};

use error::Fail;

/// The version of the language this crate reads (`snell 1`).
pub const VERSION: u32 = 1;

/// Image width when the scene has no `image` statement.
pub const DEFAULT_WIDTH: u32 = 320;

/// Image height when the scene has no `image` statement.
pub const DEFAULT_HEIGHT: u32 = 240;

/// How much storage a scene needs: upper bounds from a cheap scan of the source (see [`capacities`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Capacities {
    /// Shapes.
    pub objects: usize,
    /// Materials (and material names).
    pub materials: usize,
    /// Lights.
    pub lights: usize,
    /// Textures (and texture names).
    pub textures: usize,
    /// Triangles with per-vertex `uv`.
    pub triangle_uvs: usize,
}

/// Counts the statements of each kind in `src`, without parsing it: the number of shape keywords,
/// `material`, `light` and `texture` keywords outside any block, and of `uv` keys one level deep (comments
/// skipped). For every scene that parses these are upper bounds, and exact unless a material or texture is
/// named like a statement keyword, so a host can size its storage from them. Linear in the length of
/// `src`.
///
/// # Examples
/// ```
/// let caps = snell_dsl::capacities(
///     "snell 1 # material x\nmaterial m { } sphere { center 0 0 0 radius 1 material m }",
/// );
/// assert_eq!(
///     caps,
///     snell_dsl::Capacities { objects: 1, materials: 1, lights: 0, textures: 0, triangle_uvs: 0 }
/// );
/// ```
pub fn capacities(src: &str) -> Capacities {
    let mut caps = Capacities::default();
    let mut depth = 0usize;
    for line in src.split('\n') {
        let code = line.split('#').next().unwrap_or("");
        let mut rest = code;
        while !rest.is_empty() {
            let end = rest.find(lex::is_delimiter).unwrap_or(rest.len());
            let (word, after) = rest.split_at(end);
            if depth == 0 {
                match word {
                    "sphere" | "plane" | "triangle" | "parallelogram" | "disk" | "box" | "cone"
                    | "cylinder" => caps.objects += 1,
                    "material" => caps.materials += 1,
                    "light" => caps.lights += 1,
                    "texture" => caps.textures += 1,
                    _ => {}
                }
            } else if depth == 1 && word == "uv" {
                caps.triangle_uvs += 1;
            }
            let mut chars = after.chars();
            match chars.next() {
                Some('{') => depth += 1,
                Some('}') => depth = depth.saturating_sub(1),
                _ => {}
            }
            rest = chars.as_str();
        }
    }
    caps
}

/// Texels lent to the parser under the name a scene's `file "..."` gives: on a host the path as written
/// (the host reads the file), on a device any name the firmware chooses for data in flash.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NamedImage<'a> {
    /// The name, exactly as written between the quotes in the scene.
    pub name: &'a str,
    /// The texels.
    pub image: Image<'a>,
}

/// The storage a scene is parsed into. Each pool's capacity is a limit: a scene with more is an error
/// ([`ErrorKind::TooMany`]) at the statement that does not fit. The slots' current values are unused
/// (fill them with `Default::default()`).
#[derive(Debug)]
pub struct SceneBuffers<'b, 'src, R> {
    /// Shapes with their material index.
    pub objects: Pool<'b, Object<R>>,
    /// Materials, in definition order.
    pub materials: Pool<'b, Material<R>>,
    /// Point lights.
    pub lights: Pool<'b, Light<R>>,
    /// Material names (as many as materials).
    pub material_names: Pool<'b, MaterialName<'src>>,
    /// Textures, in definition order (none from [`SceneBuffers::new`]; see
    /// [`SceneBuffers::with_textures`]).
    pub textures: Pool<'b, Texture<'b, R>>,
    /// Texture names (as many as textures).
    pub texture_names: Pool<'b, MaterialName<'src>>,
    /// Per-vertex `uv` of triangles.
    pub triangle_uvs: Pool<'b, TriangleUv<R>>,
    /// The images that `file "NAME"` in a texture may name.
    pub images: &'b [NamedImage<'b>],
}

impl<'b, 'src, R> SceneBuffers<'b, 'src, R> {
    /// Pools over the given storage.
    pub fn new(
        objects: &'b mut [Object<R>],
        materials: &'b mut [Material<R>],
        lights: &'b mut [Light<R>],
        material_names: &'b mut [MaterialName<'src>],
    ) -> Self {
        Self {
            objects: Pool::new(objects),
            materials: Pool::new(materials),
            lights: Pool::new(lights),
            material_names: Pool::new(material_names),
            textures: Pool::new(&mut []),
            texture_names: Pool::new(&mut []),
            triangle_uvs: Pool::new(&mut []),
            images: &[],
        }
    }

    /// Adds storage for textures, their names and triangles' per-vertex `uv`, and the images the scene
    /// may name (see [`image_files`]).
    ///
    /// # Examples
    /// ```
    /// # #[cfg(feature = "image-textures")] {
    /// use snell_core::{Image, TexelFormat, Texture, TriangleUv};
    /// use snell_dsl::{parse_scene, MaterialName, NamedImage, SceneBuffers};
    ///
    /// static TEXELS: [u8; 12] = [255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255];
    /// let images = [NamedImage {
    ///     name: "flag.rgb",
    ///     image: Image::new(&TEXELS, 2, 2, TexelFormat::Rgb888).unwrap(),
    /// }];
    /// let src = "snell 1
    /// texture flag image { file \"flag.rgb\" }
    /// material m { lambert { texture flag } }
    /// parallelogram { corner -1 1 0 u 2 0 0 v 0 -2 0 material m }";
    /// let (mut o, mut m, mut n) = ([Default::default()], [Default::default()], [Default::default()]);
    /// let mut t = [Texture::<f32>::default()];
    /// let mut tn = [MaterialName::default()];
    /// let buffers = SceneBuffers::new(&mut o, &mut m, &mut [], &mut n).with_textures(
    ///     &mut t,
    ///     &mut tn,
    ///     &mut [],
    ///     &images,
    /// );
    /// let parsed = parse_scene::<f32>(src, buffers).unwrap();
    /// assert_eq!(parsed.scene.textures.len(), 1);
    /// assert_eq!(parsed.texture_names[0].name, "flag");
    /// # }
    /// ```
    pub fn with_textures(
        mut self,
        textures: &'b mut [Texture<'b, R>],
        texture_names: &'b mut [MaterialName<'src>],
        triangle_uvs: &'b mut [TriangleUv<R>],
        images: &'b [NamedImage<'b>],
    ) -> Self {
        self.textures = Pool::new(textures);
        self.texture_names = Pool::new(texture_names);
        self.triangle_uvs = Pool::new(triangle_uvs);
        self.images = images;
        self
    }
}

/// The image files a scene names (`file "..."` in its textures), in order, each as often as it is
/// written: a host reads them and lends their texels as [`NamedImage`]s under these names. Every quoted
/// string outside comments is taken; a scene that does not parse may yield names that are not files.
///
/// # Examples
/// ```
/// let src = "snell 1 # \"not this\"\ntexture e image { file \"maps/earth.png\" }";
/// assert_eq!(snell_dsl::image_files(src).collect::<Vec<_>>(), ["maps/earth.png"]);
/// ```
pub fn image_files(src: &str) -> impl Iterator<Item = &str> {
    src.split('\n').flat_map(|line| {
        let code = line.split('#').next().unwrap_or("");
        code.split('"')
            .skip(1)
            .step_by(2)
            .take(code.matches('"').count() / 2)
    })
}

/// A parsed scene.
#[derive(Clone, Copy, Debug)]
pub struct ParsedScene<'b, R> {
    /// The scene, over the storage that was lent. It passes [`snell_core::Renderer::new`] and its camera
    /// produces rays for `width x height`.
    pub scene: Scene<'b, R>,
    /// Image width from the `image` statement, else [`DEFAULT_WIDTH`].
    pub width: u32,
    /// Image height from the `image` statement, else [`DEFAULT_HEIGHT`].
    pub height: u32,
    /// Entry `i` names material `i` (the names borrow the source, which outlives the storage).
    pub material_names: &'b [MaterialName<'b>],
    /// Entry `i` names texture `i`.
    pub texture_names: &'b [MaterialName<'b>],
}

/// Parses a scene from `src` into `buffers`.
///
/// The parser is linear in the length of the input (material names are looked up in `O(log^2 n)`),
/// never panics and allocates nothing.
///
/// # Errors
/// The first syntax or validation error, located at the offending token; print it with
/// [`ParseError::report`].
pub fn parse_scene<'src, 'b, R: Real>(
    src: &'src str,
    buffers: SceneBuffers<'b, 'src, R>,
) -> Result<ParsedScene<'b, R>, ParseError<'src>> {
    parse(src, buffers).map_err(|e| e.locate(src))
}

/// The parser proper, with crate-internal errors.
fn parse<'src, 'b, R: Real>(
    src: &'src str,
    buffers: SceneBuffers<'b, 'src, R>,
) -> Result<ParsedScene<'b, R>, Fail<'src>> {
    let mut builder = build::Builder::<R>::new(buffers);
    // A byte-order mark, as some editors write, is not part of the text.
    let text = src.strip_prefix('\u{feff}').unwrap_or(src);
    let (mut i, ()) = syntax::header(text).map_err(from_nom(src))?;
    loop {
        let (at, ()) = lex::ws(i).map_err(from_nom(src))?;
        if at.is_empty() {
            break;
        }
        let (mut rest, statement) = syntax::statement(at).map_err(from_nom(src))?;
        let is_material = matches!(statement, syntax::Statement::Material(_));
        builder.statement(statement)?;
        if is_material {
            // A material's components, one node each, up to its `}`.
            loop {
                let (r, item) = syntax::material_item(rest).map_err(from_nom(src))?;
                rest = r;
                match item {
                    Some(syntax::MaterialItem::Component(c)) => builder.component(c)?,
                    #[cfg(feature = "textures")]
                    Some(syntax::MaterialItem::Select(n)) => builder.select(n)?,
                    None => break,
                }
            }
            builder.end_material()?;
        }
        i = rest;
    }
    builder.finish(src)
}

/// The error of a failed rule (the parsers are complete: `Incomplete` does not occur, but maps to an
/// error at the end of the input).
fn from_nom<'s>(src: &'s str) -> impl Fn(nom::Err<Fail<'s>>) -> Fail<'s> + 's {
    move |e| match e {
        nom::Err::Error(f) | nom::Err::Failure(f) => f,
        nom::Err::Incomplete(_) => Fail::new(&src[src.len()..], ErrorKind::Expected("more input")),
    }
}

// Written in `f64`, the reference type: without its feature they are left out.
#[cfg(all(test, feature = "f64"))]
mod tests {
    use super::*;
    use snell_core::Renderer;

    fn parse_f64(src: &str) -> Result<(u32, u32, usize), ParseError<'_>> {
        let caps = capacities(src);
        let mut o = vec![Object::<f64>::default(); caps.objects];
        let mut m = vec![Material::<f64>::default(); caps.materials];
        let mut l = vec![Light::<f64>::default(); caps.lights];
        let mut n = vec![MaterialName::default(); caps.materials];
        let p = parse_scene(src, SceneBuffers::new(&mut o, &mut m, &mut l, &mut n))?;
        Renderer::<f64>::new(&p.scene).unwrap();
        Ok((p.width, p.height, p.scene.objects.len()))
    }

    #[test]
    fn minimal_scene() {
        assert_eq!(parse_f64("snell 1"), Ok((320, 240, 0)));
        assert_eq!(parse_f64("\u{feff}snell 1\nimage 2 3"), Ok((2, 3, 0)));
        let e = parse_f64("\u{feff}snell 1 x").unwrap_err();
        assert_eq!((e.line, e.column, e.offset), (1, 9, 11));
        assert_eq!(parse_f64("# x\n\nsnell 1 # y\n"), Ok((320, 240, 0)));
    }

    #[test]
    fn cones_and_cylinders() {
        let src = "snell 1\nmaterial m { }\n\
                   cone { base 0 0 0 apex 0 2 0 radius 1 apex_radius 0.25 material m }\n\
                   cone { base 0 0 0 apex 0 2 0 radius 1 material m }\n\
                   cylinder { base 1 0 0 apex 1 0 3 radius 0.5 material m }";
        let mut o = [Object::<f64>::default(); 3];
        let mut m = [Material::default()];
        let mut n = [MaterialName::default()];
        let p = parse_scene(src, SceneBuffers::new(&mut o, &mut m, &mut [], &mut n)).unwrap();
        let cones: Vec<_> = p
            .scene
            .objects
            .iter()
            .map(|o| match o.shape {
                snell_core::Shape::Cone(c) => (c.base, c.height, c.r0, c.r1, c.inside_out),
                s => panic!("{s:?}"),
            })
            .collect();
        let v = snell_core::Vec3::new;
        assert_eq!(
            cones,
            [
                (v(0.0, 0.0, 0.0), 2.0, 1.0, 0.25, false),
                (v(0.0, 0.0, 0.0), 2.0, 1.0, 0.0, false),
                (v(1.0, 0.0, 0.0), 3.0, 0.5, 0.5, false)
            ]
        );
        assert_eq!(capacities(src).objects, 3);
    }

    #[test]
    fn capacities_count_top_level_keywords() {
        let src =
            "snell 1\nmaterial sphere { lambert { color 1 } }\n# light\nlight{position 0 0 0}\
                   light{position 1 1 1}box{min 0 0 0 max 1 1 1 material sphere}";
        assert_eq!(
            capacities(src),
            Capacities {
                objects: 2,
                materials: 1,
                lights: 2,
                textures: 0,
                triangle_uvs: 0,
            }
        );
        assert_eq!(parse_f64(src), Ok((320, 240, 1)));
    }
}
