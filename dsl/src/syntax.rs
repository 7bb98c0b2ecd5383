//! The syntax: each statement is parsed into a small node that borrows the source and remembers where
//! every value was written; [`crate::build`] then validates the node into the scene.
//!
//! A statement is `KEYWORD ARGUMENTS` or `KEYWORD [NAME] { KEY VALUE ... }`. Blocks share one rule
//! ([`block`]); what differs per block is its table of keys.

use nom::branch::alt;
use nom::character::complete::char;
use nom::combinator::cut;
use nom::error::context;
use nom::sequence::preceded;
use nom::Parser;
use snell_core::{BuildFeature, FresnelModel};

use crate::error::{ErrorKind, Fail, PResult};
use crate::lex::{color, ident, integer, ior, keyword, number, vec3, word, ws};
#[cfg(feature = "textures")]
use crate::texture::{SelectNode, TextureNode};

/// A value and the text it was written as, to locate errors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Tok<'s, T> {
    /// The source text of the value.
    pub span: &'s str,
    /// The value.
    pub v: T,
}

/// A number with its span.
pub(crate) type Num<'s> = Tok<'s, f64>;
/// Three numbers with their span.
pub(crate) type Vec3Tok<'s> = Tok<'s, [f64; 3]>;
/// An integer with its span.
pub(crate) type Int<'s> = Tok<'s, u64>;
/// A name with its span.
pub(crate) type Name<'s> = Tok<'s, &'s str>;

/// `camera { ... }`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CameraNode<'s> {
    pub keyword: &'s str,
    pub eye: Option<Vec3Tok<'s>>,
    pub look_at: Option<Vec3Tok<'s>>,
    pub up: Option<Vec3Tok<'s>>,
    pub fov: Option<Num<'s>>,
}

/// `render { ... }`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct RenderNode<'s> {
    pub keyword: &'s str,
    pub max_depth: Option<Int<'s>>,
    pub min_contribution: Option<Num<'s>>,
    pub fresnel: Option<Tok<'s, FresnelModel>>,
    pub samples: Option<Int<'s>>,
    pub antialias: Option<Tok<'s, AntialiasKind>>,
    pub contrast: Option<Num<'s>>,
}

/// The value of `antialias` in `render { ... }`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum AntialiasKind {
    Stratified,
    Adaptive,
}

/// `light { ... }`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct LightNode<'s> {
    pub keyword: &'s str,
    pub position: Option<Vec3Tok<'s>>,
    pub intensity: Option<Vec3Tok<'s>>,
}

/// `sky { color C up V exponent N }`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SkyNode<'s> {
    pub keyword: &'s str,
    pub color: Option<Vec3Tok<'s>>,
    pub up: Option<Vec3Tok<'s>>,
    pub exponent: Option<Int<'s>>,
}

/// The shape statements.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ShapeKind {
    Sphere,
    Plane,
    Triangle,
    Parallelogram,
    Disk,
    Box,
    Cone,
    Cylinder,
}

impl ShapeKind {
    /// The shape's vector keys, in order; they fill [`ShapeNode::points`].
    pub fn points(self) -> &'static [&'static str] {
        match self {
            ShapeKind::Sphere => &["center"],
            ShapeKind::Plane => &["point", "normal"],
            ShapeKind::Triangle => &["a", "b", "c"],
            ShapeKind::Parallelogram => &["corner", "u", "v"],
            ShapeKind::Disk => &["center", "normal"],
            ShapeKind::Box => &["min", "max"],
            ShapeKind::Cone | ShapeKind::Cylinder => &["base", "apex"],
        }
    }

    /// True for shapes with a `radius`.
    pub fn has_radius(self) -> bool {
        matches!(
            self,
            ShapeKind::Sphere | ShapeKind::Disk | ShapeKind::Cone | ShapeKind::Cylinder
        )
    }

    /// What may come next inside the shape's block.
    fn expected(self) -> &'static str {
        match self {
            ShapeKind::Sphere => "a key of sphere (center, radius, material) or `}`",
            ShapeKind::Plane => "a key of plane (point, normal, material) or `}`",
            ShapeKind::Triangle => "a key of triangle (a, b, c, uv, material) or `}`",
            ShapeKind::Parallelogram => "a key of parallelogram (corner, u, v, material) or `}`",
            ShapeKind::Disk => "a key of disk (center, normal, radius, material) or `}`",
            ShapeKind::Box => "a key of box (min, max, material) or `}`",
            ShapeKind::Cone => "a key of cone (base, radius, apex, apex_radius, material) or `}`",
            ShapeKind::Cylinder => "a key of cylinder (base, apex, radius, material) or `}`",
        }
    }
}

/// `sphere { ... }` and the other shapes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ShapeNode<'s> {
    pub kind: ShapeKind,
    pub keyword: &'s str,
    /// The vectors named by [`ShapeKind::points`], in that order.
    pub points: [Option<Vec3Tok<'s>>; 3],
    pub radius: Option<Num<'s>>,
    /// A cone's `apex_radius`.
    pub apex_radius: Option<Num<'s>>,
    pub material: Option<Name<'s>>,
    /// A triangle's per-vertex texture coordinates `u0 v0 u1 v1 u2 v2`.
    pub uv: Option<Tok<'s, [f64; 6]>>,
}

/// The component blocks of a material.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum LobeKind {
    Lambert,
    Highlight,
    Mirror,
    Dielectric,
}

/// The fields a component block can set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Field {
    Color,
    Weight,
    Ka,
    Exponent,
    Ior,
    Absorption,
    Priority,
    Texture,
    Mask,
    InverseMask,
}

impl LobeKind {
    /// The keys of the component and the fields they set.
    fn keys(self) -> &'static [(&'static str, Field)] {
        match self {
            LobeKind::Lambert => &[
                ("color", Field::Color),
                ("kd", Field::Weight),
                ("ka", Field::Ka),
                ("texture", Field::Texture),
                ("mask", Field::Mask),
                ("inverse_mask", Field::InverseMask),
            ],
            LobeKind::Highlight => &[
                ("ks", Field::Weight),
                ("exponent", Field::Exponent),
                ("mask", Field::Mask),
                ("inverse_mask", Field::InverseMask),
            ],
            LobeKind::Mirror => &[
                ("color", Field::Color),
                ("weight", Field::Weight),
                ("texture", Field::Texture),
                ("mask", Field::Mask),
                ("inverse_mask", Field::InverseMask),
            ],
            LobeKind::Dielectric => &[
                ("ior", Field::Ior),
                ("absorption", Field::Absorption),
                ("priority", Field::Priority),
                ("weight", Field::Weight),
                ("mask", Field::Mask),
                ("inverse_mask", Field::InverseMask),
            ],
        }
    }

    /// The name of the component's weight key.
    pub fn weight_key(self) -> &'static str {
        match self {
            LobeKind::Lambert => "kd",
            LobeKind::Highlight => "ks",
            LobeKind::Mirror | LobeKind::Dielectric => "weight",
        }
    }

    /// What may come next inside the component's block.
    fn expected(self) -> &'static str {
        match self {
            LobeKind::Lambert => {
                "a key of lambert (color, kd, ka, texture, mask, inverse_mask) or `}`"
            }
            LobeKind::Highlight => "a key of highlight (ks, exponent, mask, inverse_mask) or `}`",
            LobeKind::Mirror => {
                "a key of mirror (color, weight, texture, mask, inverse_mask) or `}`"
            }
            LobeKind::Dielectric => {
                "a key of dielectric (ior, absorption, priority, weight, mask, inverse_mask) or `}`"
            }
        }
    }
}

/// `lambert { ... }` and the other components.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ComponentNode<'s> {
    pub kind: LobeKind,
    pub keyword: &'s str,
    pub color: Option<Vec3Tok<'s>>,
    /// `kd`, `ks` or `weight`.
    pub weight: Option<Num<'s>>,
    pub ka: Option<Num<'s>>,
    pub exponent: Option<Num<'s>>,
    pub ior: Option<Num<'s>>,
    pub absorption: Option<Vec3Tok<'s>>,
    pub priority: Option<Int<'s>>,
    /// A texture multiplying the colour.
    pub texture: Option<Name<'s>>,
    /// A texture multiplying the weight.
    pub mask: Option<Name<'s>>,
    /// A texture whose complement multiplies the weight.
    pub inverse_mask: Option<Name<'s>>,
}

/// `material NAME {`: the head of a material; the components follow as separate nodes, so that a
/// statement stays small on a device's stack.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct MaterialHead<'s> {
    pub keyword: &'s str,
    pub name: Name<'s>,
}

/// One statement.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Statement<'s> {
    Image {
        keyword: &'s str,
        width: Int<'s>,
        height: Int<'s>,
    },
    Background {
        keyword: &'s str,
        color: Vec3Tok<'s>,
    },
    Ambient {
        keyword: &'s str,
        color: Vec3Tok<'s>,
    },
    OutsideIor {
        keyword: &'s str,
        ior: Num<'s>,
    },
    Camera(CameraNode<'s>),
    Render(RenderNode<'s>),
    Light(LightNode<'s>),
    Sky(SkyNode<'s>),
    Material(MaterialHead<'s>),
    Shape(ShapeNode<'s>),
    #[cfg(feature = "textures")]
    Texture(TextureNode<'s>),
}

/// The text between `start` and `rest`, a suffix of it.
pub(crate) fn span<'s>(start: &'s str, rest: &'s str) -> &'s str {
    &start[..start.len() - rest.len()]
}

/// The header `snell 1`, after any blank lines and comments.
pub(crate) fn header(i: &str) -> PResult<'_, ()> {
    let (i, _) = ws(i)?;
    let (i, _) = context("the header `snell 1`", keyword("snell")).parse(i)?;
    let (i, _) = ws(i)?;
    let (rest, version) = cut(context("a version number", word)).parse(i)?;
    if version == "1" {
        Ok((rest, ()))
    } else if version.starts_with(|c: char| c.is_ascii_digit()) {
        Fail::failure(version, ErrorKind::UnsupportedVersion)
    } else {
        Fail::failure(i, ErrorKind::Expected("a version number"))
    }
}

/// A material name, such as `glass` (an identifier).
pub(crate) fn name(i: &str) -> PResult<'_, &str> {
    context("a material name", ident).parse(i)
}

/// `stratified` or `adaptive`.
fn antialias(i: &str) -> PResult<'_, AntialiasKind> {
    context(
        "`stratified` or `adaptive`",
        alt((
            keyword("stratified").map(|_| AntialiasKind::Stratified),
            keyword("adaptive").map(|_| AntialiasKind::Adaptive),
        )),
    )
    .parse(i)
}

/// `exact` or `schlick`.
fn fresnel(i: &str) -> PResult<'_, FresnelModel> {
    context(
        "`exact` or `schlick`",
        alt((
            keyword("exact").map(|_| FresnelModel::Exact),
            keyword("schlick").map(|_| FresnelModel::Schlick),
        )),
    )
    .parse(i)
}

/// ` VALUE`: an argument or a key's value, parsed by `p` (after `cut`: a keyword has been seen), with
/// its span.
pub(crate) fn arg<'s, T>(i: &'s str, p: fn(&'s str) -> PResult<'s, T>) -> PResult<'s, Tok<'s, T>> {
    let (start, _) = ws(i)?;
    let (rest, v) = cut(p).parse(start)?;
    Ok((
        rest,
        Tok {
            span: span(start, rest),
            v,
        },
    ))
}

/// ` VALUE` after `key` in a block: stored in `slot`; a key given twice is an error at the second.
pub(crate) fn set<'s, T>(
    slot: &mut Option<Tok<'s, T>>,
    key: &'s str,
    i: &'s str,
    p: fn(&'s str) -> PResult<'s, T>,
) -> PResult<'s, ()> {
    if slot.is_some() {
        return Fail::failure(key, ErrorKind::DuplicateKey);
    }
    let (rest, t) = arg(i, p)?;
    *slot = Some(t);
    Ok((rest, ()))
}

/// An item handler of a block: given the node, the item's key and the input after it, parses the rest
/// of the item, or returns `None` for a key the block does not have.
pub(crate) type Item<'s, N> = fn(&mut N, &'s str, &'s str) -> Option<PResult<'s, ()>>;

/// `{ ITEM* }`: a block whose items each start with a key and are handed to `item`; `expected` names the
/// keys for errors.
pub(crate) fn block<'s, N>(
    i: &'s str,
    node: &mut N,
    expected: &'static str,
    item: Item<'s, N>,
) -> PResult<'s, ()> {
    let (mut i, _) = cut(context("`{`", preceded(ws, char('{')))).parse(i)?;
    loop {
        let (at, _) = ws(i)?;
        if let Ok((rest, _)) = char::<_, Fail<'s>>('}').parse(at) {
            return Ok((rest, ()));
        }
        let Ok((after, key)) = word(at) else {
            return Fail::failure(at, ErrorKind::Expected(expected));
        };
        match item(node, key, after) {
            Some(r) => i = r?.0,
            None => return Fail::failure(at, ErrorKind::Expected(expected)),
        }
    }
}

/// The statement keywords, for errors.
const STATEMENTS: &str =
    "a statement (image, camera, background, sky, ambient, outside_ior, render, \
     light, texture, material, sphere, plane, triangle, parallelogram, disk, box, cone, cylinder)";

/// One statement: a keyword and what follows it (`image 640 480`, `sphere { ... }`).
pub(crate) fn statement(i: &str) -> PResult<'_, Statement<'_>> {
    let Ok((r, keyword)) = word(i) else {
        return Fail::error(i, STATEMENTS);
    };
    let shape = |kind| shape(kind, keyword, r);
    match keyword {
        "image" => image(keyword, r),
        "camera" => camera(keyword, r),
        "background" => {
            arg(r, color).map(|(r, color)| (r, Statement::Background { keyword, color }))
        }
        "sky" => sky(keyword, r),
        "ambient" => arg(r, color).map(|(r, color)| (r, Statement::Ambient { keyword, color })),
        "outside_ior" => arg(r, ior).map(|(r, ior)| (r, Statement::OutsideIor { keyword, ior })),
        "render" => render(keyword, r),
        "light" => light(keyword, r),
        "material" => material(keyword, r),
        #[cfg(feature = "textures")]
        "texture" => crate::texture::statement(keyword, r),
        #[cfg(not(feature = "textures"))]
        "texture" => Fail::failure(keyword, ErrorKind::Disabled(BuildFeature::Textures)),
        "sphere" => shape(ShapeKind::Sphere),
        "plane" => shape(ShapeKind::Plane),
        "triangle" => shape(ShapeKind::Triangle),
        "parallelogram" => shape(ShapeKind::Parallelogram),
        "disk" => shape(ShapeKind::Disk),
        "box" => shape(ShapeKind::Box),
        "cone" => shape(ShapeKind::Cone),
        "cylinder" => shape(ShapeKind::Cylinder),
        _ => Fail::error(i, STATEMENTS),
    }
}

/// `image WIDTH HEIGHT` (after the keyword).
fn image<'s>(keyword: &'s str, i: &'s str) -> PResult<'s, Statement<'s>> {
    let (i, width) = arg(i, integer)?;
    let (i, height) = arg(i, integer)?;
    Ok((
        i,
        Statement::Image {
            keyword,
            width,
            height,
        },
    ))
}

/// `camera { eye V look_at V up V fov DEGREES }` (after the keyword).
fn camera<'s>(keyword: &'s str, i: &'s str) -> PResult<'s, Statement<'s>> {
    let mut n = CameraNode {
        keyword,
        eye: None,
        look_at: None,
        up: None,
        fov: None,
    };
    let (i, ()) = block(
        i,
        &mut n,
        "a key of camera (eye, look_at, up, fov) or `}`",
        camera_item,
    )?;
    Ok((i, Statement::Camera(n)))
}

/// One item of `camera { ... }`.
fn camera_item<'s>(n: &mut CameraNode<'s>, key: &'s str, i: &'s str) -> Option<PResult<'s, ()>> {
    Some(match key {
        "eye" => set(&mut n.eye, key, i, vec3),
        "look_at" => set(&mut n.look_at, key, i, vec3),
        "up" => set(&mut n.up, key, i, vec3),
        "fov" => set(&mut n.fov, key, i, number),
        _ => return None,
    })
}

/// `render { max_depth N min_contribution X fresnel exact|schlick samples N
/// antialias stratified|adaptive contrast X }` (after the keyword).
fn render<'s>(keyword: &'s str, i: &'s str) -> PResult<'s, Statement<'s>> {
    let mut n = RenderNode {
        keyword,
        max_depth: None,
        min_contribution: None,
        fresnel: None,
        samples: None,
        antialias: None,
        contrast: None,
    };
    let (i, ()) = block(
        i,
        &mut n,
        "a key of render (max_depth, min_contribution, fresnel, samples, antialias, contrast) or `}`",
        render_item,
    )?;
    Ok((i, Statement::Render(n)))
}

/// One item of `render { ... }`.
fn render_item<'s>(n: &mut RenderNode<'s>, key: &'s str, i: &'s str) -> Option<PResult<'s, ()>> {
    Some(match key {
        "max_depth" => set(&mut n.max_depth, key, i, integer),
        "min_contribution" => set(&mut n.min_contribution, key, i, number),
        "fresnel" => set(&mut n.fresnel, key, i, fresnel),
        "samples" => set(&mut n.samples, key, i, integer),
        // Without the feature only `samples 1` remains (refused otherwise when the scene is built).
        "antialias" | "contrast" if !cfg!(feature = "antialias") => {
            Fail::failure(key, ErrorKind::Disabled(BuildFeature::Antialias))
        }
        "antialias" => set(&mut n.antialias, key, i, antialias),
        "contrast" => set(&mut n.contrast, key, i, number),
        _ => return None,
    })
}

/// `light { position V intensity COLOR }` (after the keyword).
fn light<'s>(keyword: &'s str, i: &'s str) -> PResult<'s, Statement<'s>> {
    let mut n = LightNode {
        keyword,
        position: None,
        intensity: None,
    };
    let (i, ()) = block(
        i,
        &mut n,
        "a key of light (position, intensity) or `}`",
        light_item,
    )?;
    Ok((i, Statement::Light(n)))
}

/// One item of `light { ... }`.
fn light_item<'s>(n: &mut LightNode<'s>, key: &'s str, i: &'s str) -> Option<PResult<'s, ()>> {
    Some(match key {
        "position" => set(&mut n.position, key, i, vec3),
        "intensity" => set(&mut n.intensity, key, i, color),
        _ => return None,
    })
}

/// `sky { color C up V exponent N }` (after the keyword).
fn sky<'s>(keyword: &'s str, i: &'s str) -> PResult<'s, Statement<'s>> {
    let mut n = SkyNode {
        keyword,
        color: None,
        up: None,
        exponent: None,
    };
    let (i, ()) = block(
        i,
        &mut n,
        "a key of sky (color, up, exponent) or `}`",
        sky_item,
    )?;
    Ok((i, Statement::Sky(n)))
}

/// One item of `sky { ... }`.
fn sky_item<'s>(n: &mut SkyNode<'s>, key: &'s str, i: &'s str) -> Option<PResult<'s, ()>> {
    Some(match key {
        "color" => set(&mut n.color, key, i, color),
        "up" => set(&mut n.up, key, i, vec3),
        "exponent" => set(&mut n.exponent, key, i, integer),
        _ => return None,
    })
}

/// `sphere { center V radius R material NAME }` and the other shapes (after the keyword).
fn shape<'s>(kind: ShapeKind, keyword: &'s str, i: &'s str) -> PResult<'s, Statement<'s>> {
    let mut n = ShapeNode {
        kind,
        keyword,
        points: [None; 3],
        radius: None,
        apex_radius: None,
        material: None,
        uv: None,
    };
    let (i, ()) = block(i, &mut n, kind.expected(), shape_item)?;
    Ok((i, Statement::Shape(n)))
}

/// One item of a shape block.
fn shape_item<'s>(n: &mut ShapeNode<'s>, key: &'s str, i: &'s str) -> Option<PResult<'s, ()>> {
    if let Some(k) = n.kind.points().iter().position(|&p| p == key) {
        return Some(set(&mut n.points[k], key, i, vec3));
    }
    Some(match key {
        "radius" if n.kind.has_radius() => set(&mut n.radius, key, i, number),
        "apex_radius" if n.kind == ShapeKind::Cone => set(&mut n.apex_radius, key, i, number),
        "uv" if n.kind == ShapeKind::Triangle => set(&mut n.uv, key, i, uv6),
        "material" => set(&mut n.material, key, i, name),
        _ => return None,
    })
}

/// Six numbers: a triangle's `u v` at its three vertices.
fn uv6(i: &str) -> PResult<'_, [f64; 6]> {
    let (i, a) = vec3(i)?;
    let (i, b) = preceded(ws, vec3).parse(i)?;
    Ok((i, [a[0], a[1], a[2], b[0], b[1], b[2]]))
}

/// `material NAME {` (after the keyword): the head of a material; its components follow, read one at
/// a time with [`material_item`].
fn material<'s>(keyword: &'s str, i: &'s str) -> PResult<'s, Statement<'s>> {
    let (i, name) = arg(i, name)?;
    let (i, _) = cut(context("`{`", preceded(ws, char('{')))).parse(i)?;
    Ok((i, Statement::Material(MaterialHead { keyword, name })))
}

/// What may come next inside a material's block.
const COMPONENTS: &str = "a component (lambert, highlight, mirror, dielectric, select) or `}`";

/// One item of a material's block.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum MaterialItem<'s> {
    /// A lobe.
    Component(ComponentNode<'s>),
    /// `select { ... }`: the material is one of two by a texture.
    #[cfg(feature = "textures")]
    Select(SelectNode<'s>),
}

/// The next item of a material's block: a component (`lambert { ... }`, `highlight { ... }`,
/// `mirror { ... }`, `dielectric { ... }`, `select { ... }`), or `None` for the closing `}`.
pub(crate) fn material_item(i: &str) -> PResult<'_, Option<MaterialItem<'_>>> {
    let (at, _) = ws(i)?;
    if let Ok((rest, _)) = char::<_, Fail<'_>>('}').parse(at) {
        return Ok((rest, None));
    }
    let Ok((after, keyword)) = word(at) else {
        return Fail::failure(at, ErrorKind::Expected(COMPONENTS));
    };
    let kind = match keyword {
        "lambert" => LobeKind::Lambert,
        "highlight" => LobeKind::Highlight,
        "mirror" => LobeKind::Mirror,
        "dielectric" if !cfg!(feature = "dielectrics") => {
            return Fail::failure(keyword, ErrorKind::Disabled(BuildFeature::Dielectrics))
        }
        "dielectric" => LobeKind::Dielectric,
        #[cfg(feature = "textures")]
        "select" => {
            let (rest, n) = crate::texture::select(keyword, after)?;
            return Ok((rest, Some(MaterialItem::Select(n))));
        }
        #[cfg(not(feature = "textures"))]
        "select" => return Fail::failure(keyword, ErrorKind::Disabled(BuildFeature::Textures)),
        _ => return Fail::failure(at, ErrorKind::Expected(COMPONENTS)),
    };
    let mut c = ComponentNode {
        kind,
        keyword,
        color: None,
        weight: None,
        ka: None,
        exponent: None,
        ior: None,
        absorption: None,
        priority: None,
        texture: None,
        mask: None,
        inverse_mask: None,
    };
    let (rest, ()) = block(after, &mut c, kind.expected(), component_item)?;
    Ok((rest, Some(MaterialItem::Component(c))))
}

/// One item of a component block.
fn component_item<'s>(
    c: &mut ComponentNode<'s>,
    key: &'s str,
    i: &'s str,
) -> Option<PResult<'s, ()>> {
    let &(_, field) = c.kind.keys().iter().find(|(k, _)| *k == key)?;
    let texture = matches!(field, Field::Texture | Field::Mask | Field::InverseMask);
    if texture && !cfg!(feature = "textures") {
        return Some(Fail::failure(
            key,
            ErrorKind::Disabled(BuildFeature::Textures),
        ));
    }
    Some(match field {
        Field::Color => set(&mut c.color, key, i, color),
        Field::Weight => set(&mut c.weight, key, i, number),
        Field::Ka => set(&mut c.ka, key, i, number),
        Field::Exponent => set(&mut c.exponent, key, i, number),
        Field::Ior => set(&mut c.ior, key, i, ior),
        Field::Absorption => set(&mut c.absorption, key, i, color),
        Field::Priority => set(&mut c.priority, key, i, integer),
        Field::Texture => set(&mut c.texture, key, i, name),
        Field::Mask => set(&mut c.mask, key, i, name),
        Field::InverseMask => set(&mut c.inverse_mask, key, i, name),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tok<T>(span: &str, v: T) -> Tok<'_, T> {
        Tok { span, v }
    }

    #[test]
    fn header_rule() {
        assert_eq!(header("# c\nsnell 1\nimage"), Ok(("\nimage", ())));
        assert!(matches!(
            header("snell 2"),
            Err(nom::Err::Failure(Fail {
                at: "2",
                kind: ErrorKind::UnsupportedVersion
            }))
        ));
        assert!(matches!(
            header("image 1 1"),
            Err(nom::Err::Error(Fail {
                kind: ErrorKind::Expected("the header `snell 1`"),
                ..
            }))
        ));
    }

    #[test]
    fn image_statement() {
        let (rest, s) = statement("image 640 480 x").unwrap();
        assert_eq!(rest, " x");
        assert_eq!(
            s,
            Statement::Image {
                keyword: "image",
                width: tok("640", 640),
                height: tok("480", 480),
            }
        );
    }

    #[test]
    fn sphere_statement() {
        let (rest, s) = statement("sphere { center 1 2 3 radius 0.5 material red } x").unwrap();
        assert_eq!(rest, " x");
        let Statement::Shape(n) = s else {
            panic!("{s:?}")
        };
        assert_eq!(n.kind, ShapeKind::Sphere);
        assert_eq!(n.points[0], Some(tok("1 2 3", [1.0, 2.0, 3.0])));
        assert_eq!(n.radius, Some(tok("0.5", 0.5)));
        assert_eq!(n.material, Some(tok("red", "red")));
    }

    // Its glass material needs dielectrics.
    #[cfg(feature = "dielectrics")]
    #[test]
    fn material_statement() {
        let src = "material glass { dielectric { ior water } highlight{ks 0.5 exponent 20} }x";
        let (rest, s) = statement(src).unwrap();
        assert_eq!(
            rest,
            " dielectric { ior water } highlight{ks 0.5 exponent 20} }x"
        );
        let Statement::Material(m) = s else {
            panic!("{s:?}")
        };
        assert_eq!(m.name, tok("glass", "glass"));
        let component = |r| match material_item(r) {
            Ok((rest, Some(MaterialItem::Component(c)))) => (rest, c),
            other => panic!("{other:?}"),
        };
        let (rest, c) = component(rest);
        assert_eq!(rest, " highlight{ks 0.5 exponent 20} }x");
        assert_eq!(c.ior, Some(tok("water", 1.33)));
        let (rest, c) = component(rest);
        assert_eq!(rest, " }x");
        assert_eq!(c.weight, Some(tok("0.5", 0.5)));
        assert_eq!(material_item(rest), Ok(("x", None)));
    }

    // Its adaptive sampling needs antialiasing.
    #[cfg(feature = "antialias")]
    #[test]
    fn render_and_light_statements() {
        let (rest, s) = statement("render { fresnel schlick max_depth 3 } #").unwrap();
        assert_eq!(rest, " #");
        let Statement::Render(r) = s else {
            panic!("{s:?}")
        };
        assert_eq!(r.fresnel, Some(tok("schlick", FresnelModel::Schlick)));
        assert_eq!(r.max_depth, Some(tok("3", 3)));
        let (rest, s) =
            statement("render { samples 16 antialias adaptive contrast 0.01 }\n").unwrap();
        assert_eq!(rest, "\n");
        let Statement::Render(r) = s else {
            panic!("{s:?}")
        };
        assert_eq!(r.samples, Some(tok("16", 16)));
        assert_eq!(r.antialias, Some(tok("adaptive", AntialiasKind::Adaptive)));
        assert_eq!(r.contrast, Some(tok("0.01", 0.01)));
        let (rest, s) = statement("light { position 0 1 2 intensity 0.5 }\n").unwrap();
        assert_eq!(rest, "\n");
        let Statement::Light(l) = s else {
            panic!("{s:?}")
        };
        assert_eq!(l.intensity, Some(tok("0.5", [0.5; 3])));
    }

    #[test]
    fn block_errors() {
        let e = |src| match statement(src) {
            Err(nom::Err::Failure(f)) => (f.at, f.kind),
            other => panic!("{other:?}"),
        };
        assert_eq!(
            e("sphere { radius 1 radius 2 }"),
            ("radius", ErrorKind::DuplicateKey)
        );
        assert_eq!(
            e("sphere { rad 1 }"),
            ("rad 1 }", ErrorKind::Expected(ShapeKind::Sphere.expected()))
        );
        assert_eq!(e("sphere radius"), ("radius", ErrorKind::Expected("`{`")));
        assert_eq!(
            e("box { center 0 0 0 }").1,
            ErrorKind::Expected(ShapeKind::Box.expected())
        );
    }
}
