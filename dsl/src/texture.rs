//! Textures in the scene language: the `texture` statement, a material's `select` item, and their
//! validation into [`snell_core::Texture`]s. Compiled with the feature `textures` only; without it the
//! statement and the item are refused (`ErrorKind::Disabled`).
//!
//! ```text
//! texture NAME KIND { KEY VALUE ... }
//! ```
//!
//! `KIND` is `uniform`, `checker`, `stripes`, `wood`, `marble`, `noise` (solid textures, placed by
//! `scale`, `rotate` and `offset`) or `image` (a picture on the surface's `uv`, from `file`).

use nom::error::context;
use nom::sequence::preceded;
use nom::Parser;
use snell_core::noise::MAX_OCTAVES;
use snell_core::{
    BuildFeature, ColorSpace, Filter, ImageTexture, Pattern, Real, Rgb, Texture, TextureError,
    Transform, Vec3, Wrap,
};

use crate::build::{color, int_in, real, required, vector, word_of, Checked};
use crate::error::{ErrorKind, Fail, PResult};
use crate::lex::{self, integer, number, vec3, word, ws};
use crate::syntax::{arg, block, name, set, Int, Name, Num, Statement, Tok, Vec3Tok};
use crate::NamedImage;

/// The kinds of texture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum TextureKind {
    Uniform,
    Checker,
    Stripes,
    Wood,
    Marble,
    Noise,
    Image,
}

impl TextureKind {
    fn expected(self) -> &'static str {
        match self {
            TextureKind::Uniform => "a key of a uniform texture (color) or `}`",
            TextureKind::Checker => "a key of checker (a, b, scale, rotate, offset) or `}`",
            TextureKind::Stripes => "a key of stripes (a, b, scale, rotate, offset) or `}`",
            TextureKind::Wood => "a key of wood (a, b, turbulence, scale, rotate, offset) or `}`",
            TextureKind::Marble => {
                "a key of marble (a, b, turbulence, octaves, scale, rotate, offset) or `}`"
            }
            TextureKind::Noise => "a key of noise (a, b, octaves, scale, rotate, offset) or `}`",
            TextureKind::Image => {
                "a key of image (file, wrap, filter, encoding, scale, offset) or `}`"
            }
        }
    }

    fn has_two_colors(self) -> bool {
        !matches!(self, TextureKind::Uniform | TextureKind::Image)
    }
}

/// `texture NAME KIND { ... }`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct TextureNode<'s> {
    pub keyword: &'s str,
    pub name: Name<'s>,
    pub kind: TextureKind,
    pub color: Option<Vec3Tok<'s>>,
    pub a: Option<Vec3Tok<'s>>,
    pub b: Option<Vec3Tok<'s>>,
    pub turbulence: Option<Num<'s>>,
    pub octaves: Option<Int<'s>>,
    /// Solid: one number or three. Image: one number or two (the third is unused).
    pub scale: Option<Vec3Tok<'s>>,
    pub rotate: Option<Vec3Tok<'s>>,
    /// Solid: three numbers. Image: two (the third is unused).
    pub offset: Option<Vec3Tok<'s>>,
    /// The quoted name, without its quotes; the span includes them.
    pub file: Option<Tok<'s, &'s str>>,
    pub wrap: Option<Tok<'s, [Wrap; 2]>>,
    pub filter: Option<Tok<'s, Filter>>,
    pub encoding: Option<Tok<'s, ColorSpace>>,
}

/// What may follow `texture NAME`.
const KINDS: &str = "a texture kind (uniform, checker, stripes, wood, marble, noise, image)";

/// A texture kind, such as `checker`.
fn kind(i: &str) -> PResult<'_, TextureKind> {
    let (rest, w) = context(KINDS, word).parse(i)?;
    let k = match w {
        "uniform" => TextureKind::Uniform,
        "checker" => TextureKind::Checker,
        "stripes" => TextureKind::Stripes,
        "wood" => TextureKind::Wood,
        "marble" => TextureKind::Marble,
        "noise" => TextureKind::Noise,
        "image" if !cfg!(feature = "image-textures") => {
            return Fail::failure(w, ErrorKind::Disabled(BuildFeature::ImageTextures))
        }
        "image" => TextureKind::Image,
        _ => return Fail::error(i, KINDS),
    };
    Ok((rest, k))
}

/// `texture NAME KIND { ... }` (after the keyword).
pub(crate) fn statement<'s>(keyword: &'s str, i: &'s str) -> PResult<'s, Statement<'s>> {
    let (i, name) = arg(i, name)?;
    let (i, kind) = arg(i, kind)?;
    let mut n = TextureNode {
        keyword,
        name,
        kind: kind.v,
        color: None,
        a: None,
        b: None,
        turbulence: None,
        octaves: None,
        scale: None,
        rotate: None,
        offset: None,
        file: None,
        wrap: None,
        filter: None,
        encoding: None,
    };
    let (i, ()) = block(i, &mut n, kind.v.expected(), item)?;
    Ok((i, Statement::Texture(n)))
}

/// One number, or two (`2`, `2 1`), as `[u, v, 0]`.
fn one_or_two(i: &str) -> PResult<'_, [f64; 3]> {
    let (i, u) = number(i)?;
    match nom::combinator::opt(preceded(ws, number)).parse(i)? {
        (i, Some(v)) => Ok((i, [u, v, 0.0])),
        (i, None) => Ok((i, [u, u, 0.0])),
    }
}

/// Two numbers (`0.5 0`), as `[u, v, 0]`.
fn two(i: &str) -> PResult<'_, [f64; 3]> {
    let (i, u) = number(i)?;
    let (i, v) = preceded(ws, number).parse(i)?;
    Ok((i, [u, v, 0.0]))
}

/// `repeat` or `clamp`.
fn wrap_mode(i: &str) -> PResult<'_, Wrap> {
    let (rest, w) = context("`repeat` or `clamp`", word).parse(i)?;
    match w {
        "repeat" => Ok((rest, Wrap::Repeat)),
        "clamp" => Ok((rest, Wrap::Clamp)),
        _ => Fail::error(i, "`repeat` or `clamp`"),
    }
}

/// One wrap mode for both axes, or two (`repeat clamp`: along u, along v).
fn wrap(i: &str) -> PResult<'_, [Wrap; 2]> {
    let (i, u) = wrap_mode(i)?;
    match nom::combinator::opt(preceded(ws, wrap_mode)).parse(i)? {
        (i, Some(v)) => Ok((i, [u, v])),
        (i, None) => Ok((i, [u, u])),
    }
}

/// `bilinear` or `nearest`.
fn filter(i: &str) -> PResult<'_, Filter> {
    let (rest, w) = context("`bilinear` or `nearest`", word).parse(i)?;
    match w {
        "bilinear" => Ok((rest, Filter::Bilinear)),
        "nearest" => Ok((rest, Filter::Nearest)),
        _ => Fail::error(i, "`bilinear` or `nearest`"),
    }
}

/// `srgb` or `linear`.
fn encoding(i: &str) -> PResult<'_, ColorSpace> {
    let (rest, w) = context("`srgb` or `linear`", word).parse(i)?;
    match w {
        "srgb" => Ok((rest, ColorSpace::Srgb)),
        "linear" => Ok((rest, ColorSpace::Linear)),
        _ => Fail::error(i, "`srgb` or `linear`"),
    }
}

/// One item of a texture block.
fn item<'s>(n: &mut TextureNode<'s>, key: &'s str, i: &'s str) -> Option<PResult<'s, ()>> {
    use TextureKind as K;
    let solid = n.kind != K::Image;
    Some(match key {
        "color" if n.kind == K::Uniform => set(&mut n.color, key, i, lex::color),
        "a" if n.kind.has_two_colors() => set(&mut n.a, key, i, lex::color),
        "b" if n.kind.has_two_colors() => set(&mut n.b, key, i, lex::color),
        "turbulence" if matches!(n.kind, K::Wood | K::Marble) => {
            set(&mut n.turbulence, key, i, number)
        }
        "octaves" if matches!(n.kind, K::Marble | K::Noise) => set(&mut n.octaves, key, i, integer),
        "scale" if solid => set(&mut n.scale, key, i, lex::color),
        "scale" => set(&mut n.scale, key, i, one_or_two),
        "rotate" if solid => set(&mut n.rotate, key, i, vec3),
        "offset" if solid => set(&mut n.offset, key, i, vec3),
        "offset" => set(&mut n.offset, key, i, two),
        "file" if !solid => set(&mut n.file, key, i, lex::string),
        "wrap" if !solid => set(&mut n.wrap, key, i, wrap),
        "filter" if !solid => set(&mut n.filter, key, i, filter),
        "encoding" if !solid => set(&mut n.encoding, key, i, encoding),
        _ => return None,
    })
}

/// `select { texture NAME materials A B }` in a material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SelectNode<'s> {
    pub keyword: &'s str,
    pub texture: Option<Name<'s>>,
    /// The material where the texture is dark (mean below 1/2) and where it is light.
    pub materials: Option<(Name<'s>, Name<'s>)>,
    /// The `materials` key, for errors.
    pub materials_key: &'s str,
}

/// `select { ... }` (after the keyword).
pub(crate) fn select<'s>(keyword: &'s str, i: &'s str) -> PResult<'s, SelectNode<'s>> {
    let mut n = SelectNode {
        keyword,
        texture: None,
        materials: None,
        materials_key: keyword,
    };
    let (i, ()) = block(
        i,
        &mut n,
        "a key of select (texture, materials) or `}`",
        select_item,
    )?;
    Ok((i, n))
}

fn select_item<'s>(n: &mut SelectNode<'s>, key: &'s str, i: &'s str) -> Option<PResult<'s, ()>> {
    Some(match key {
        "texture" => set(&mut n.texture, key, i, name),
        "materials" => {
            if n.materials.is_some() {
                return Some(Fail::failure(key, ErrorKind::DuplicateKey));
            }
            let r = (|| {
                let (i, a) = arg(i, name)?;
                let (i, b) = arg(i, name)?;
                n.materials = Some((a, b));
                n.materials_key = key;
                Ok((i, ()))
            })();
            r
        }
        _ => return None,
    })
}

// ---------------------------------------------------------------------------------------------------
// Validation

/// A colour key with a default.
fn color_or<'s, R: Real>(
    t: Option<Vec3Tok<'s>>,
    what: &'static str,
    d: [f64; 3],
) -> Checked<'s, Rgb<R>> {
    match t {
        Some(t) => color::<R>(t, what),
        None => Ok(Rgb::from_f64(d)),
    }
}

/// The scale: no component zero (a negative scale mirrors the pattern).
fn scale<'s, R: Real>(t: Vec3Tok<'s>, n: usize) -> Checked<'s, Vec3<R>> {
    let v = vector::<R>(t)?;
    match (0..n).find(|&k| v[k] == R::ZERO) {
        None => Ok(v),
        Some(k) => Err(Fail::new(word_of(t.span, k), ErrorKind::ZeroScale)),
    }
}

/// The defaults of the two colours of each kind.
fn default_colors(kind: TextureKind) -> ([f64; 3], [f64; 3]) {
    match kind {
        TextureKind::Wood => ([0.3, 0.15, 0.05], [0.75, 0.5, 0.25]),
        TextureKind::Marble => ([0.15, 0.15, 0.15], [0.9, 0.9, 0.9]),
        TextureKind::Noise => ([0.0; 3], [1.0; 3]),
        _ => ([1.0; 3], [0.0; 3]),
    }
}

/// A texture from its node. Images are looked up in `images` by the name in `file`.
pub(crate) fn texture<'s, 'b, R: Real>(
    n: &TextureNode<'s>,
    images: &[NamedImage<'b>],
) -> Checked<'s, Texture<'b, R>> {
    let out_of_range = |at: &'s str| Fail::new(at, ErrorKind::OutOfRange { ty: R::NAME });
    if n.kind == TextureKind::Image {
        let file = required(n.file, n.keyword, "file")?;
        let image = images
            .iter()
            .find(|m| m.name == file.v)
            .ok_or(Fail::new(file.span, ErrorKind::UnknownImage))?
            .image;
        let wrap = n.wrap.map_or([Wrap::Clamp; 2], |t| t.v);
        let mut t = ImageTexture::new(image)
            .with_wrap(wrap[0], wrap[1])
            .with_filter(n.filter.map_or(Filter::Bilinear, |t| t.v))
            .with_color_space(n.encoding.map_or(ColorSpace::Srgb, |t| t.v));
        if n.scale.is_some() || n.offset.is_some() {
            let s = match n.scale {
                Some(t) => scale::<R>(t, 2)?,
                None => Vec3::splat(R::ONE),
            };
            let o = match n.offset {
                Some(t) => vector::<R>(t)?,
                None => Vec3::ZERO,
            };
            let at = n.scale.map_or(n.keyword, |t| t.span);
            t = t
                .with_placement((s.x, s.y), (o.x, o.y))
                .map_err(|_| out_of_range(at))?;
        }
        return Ok(Texture::Image(t));
    }
    let (da, db) = default_colors(n.kind);
    let a = color_or::<R>(n.a, "color", da)?;
    let b = color_or::<R>(n.b, "color", db)?;
    let octaves = |d: u8| match n.octaves {
        Some(t) => int_in(t, 1, MAX_OCTAVES as u32).map(|v| v as u8),
        None => Ok(d),
    };
    let turbulence = |d: f64| n.turbulence.map_or(Ok(R::from_f64(d)), real::<R>);
    let pattern = match n.kind {
        TextureKind::Uniform => {
            Pattern::Uniform(color::<R>(required(n.color, n.keyword, "color")?, "color")?)
        }
        TextureKind::Checker => Pattern::Checker([a, b]),
        TextureKind::Stripes => Pattern::Stripes([a, b]),
        TextureKind::Wood => Pattern::Wood {
            colors: [a, b],
            turbulence: turbulence(0.0)?,
        },
        TextureKind::Marble => Pattern::Marble {
            colors: [a, b],
            turbulence: turbulence(1.0)?,
            octaves: octaves(4)?,
        },
        TextureKind::Noise | TextureKind::Image => Pattern::Noise {
            colors: [a, b],
            octaves: octaves(1)?,
        },
    };
    let s = match n.scale {
        Some(t) => scale::<R>(t, 3)?,
        None => Vec3::splat(R::ONE),
    };
    let rotate = n.rotate.map_or(Ok(Vec3::ZERO), vector::<R>)?;
    let offset = n.offset.map_or(Ok(Vec3::ZERO), vector::<R>)?;
    let transform = Transform::new(s, rotate, offset).map_err(|e| match e {
        TextureError::BadScale => out_of_range(n.scale.map_or(n.keyword, |t| t.span)),
        _ => out_of_range(n.keyword),
    })?;
    // Colours and turbulence were checked above; a failure here is a value out of the type's range.
    Texture::solid(pattern, transform).map_err(|_| out_of_range(n.keyword))
}

#[cfg(test)]
mod tests {
    use super::*;
    use snell_core::Image;

    fn node(src: &str) -> TextureNode<'_> {
        let (rest, s) = crate::syntax::statement(src).unwrap();
        assert_eq!(rest, " x");
        let Statement::Texture(n) = s else {
            panic!("{s:?}")
        };
        n
    }

    #[test]
    fn texture_statements() {
        let n = node("texture t checker { a 1 0 0 b 0.5 scale 0.5 offset 0 0.5 0 } x");
        assert_eq!(n.kind, TextureKind::Checker);
        assert_eq!(n.name.v, "t");
        assert_eq!(n.a.unwrap().v, [1.0, 0.0, 0.0]);
        assert_eq!(n.b.unwrap().v, [0.5; 3]);
        assert_eq!(n.scale.unwrap().v, [0.5; 3]);
        let t = texture::<f64>(&n, &[]).unwrap();
        assert_eq!(
            t.value(Vec3::new(0.5, 0.0, 0.25), (0.0, 0.0)),
            Rgb::new(1.0, 0.0, 0.0)
        );
        let n = node(
            "texture e image { file \"maps/e.png\" wrap repeat clamp filter nearest scale 2 1 } x",
        );
        assert_eq!(n.file.unwrap().v, "maps/e.png");
        assert_eq!(n.file.unwrap().span, "\"maps/e.png\"");
        assert_eq!(n.wrap.unwrap().v, [Wrap::Repeat, Wrap::Clamp]);
        assert_eq!(n.scale.unwrap().v, [2.0, 1.0, 0.0]);
        let texels = [0u8; 12];
        let images = [NamedImage {
            name: "maps/e.png",
            image: Image::new(&texels, 2, 2, snell_core::TexelFormat::Rgb888).unwrap(),
        }];
        assert!(texture::<f32>(&n, &images).unwrap().uses_uv());
        let e = texture::<f32>(&n, &[]).unwrap_err();
        assert_eq!((e.at, e.kind), ("\"maps/e.png\"", ErrorKind::UnknownImage));
        let n = node("texture w wood { turbulence 0.2 rotate 90 0 0 scale 0.1 0.1 0.2 } x");
        assert!(texture::<f32>(&n, &[]).is_ok());
        let n = node("texture w marble { octaves 9 } x");
        assert_eq!(
            texture::<f32>(&n, &[]).unwrap_err().kind,
            ErrorKind::IntegerRange { min: 1, max: 8 }
        );
        let n = node("texture w noise { scale 1 0 1 } x");
        let e = texture::<f32>(&n, &[]).unwrap_err();
        assert_eq!((e.at, e.kind), ("0", ErrorKind::ZeroScale));
        let n = node("texture u uniform { } x");
        let e = texture::<f32>(&n, &[]).unwrap_err();
        assert_eq!(e.kind, ErrorKind::MissingKey { key: "color" });
    }

    #[test]
    fn texture_syntax_errors() {
        let e = |src| match crate::syntax::statement(src) {
            Err(nom::Err::Failure(f)) | Err(nom::Err::Error(f)) => (f.at, f.kind),
            other => panic!("{other:?}"),
        };
        assert_eq!(
            e("texture t plaid { }"),
            ("plaid { }", ErrorKind::Expected(KINDS))
        );
        assert_eq!(
            e("texture t checker { file \"x\" }"),
            (
                "file \"x\" }",
                ErrorKind::Expected(TextureKind::Checker.expected())
            )
        );
        assert_eq!(
            e("texture t image { wrap sideways }"),
            ("sideways }", ErrorKind::Expected("`repeat` or `clamp`"))
        );
        assert_eq!(e("texture t image { file x.png }").0, "x.png }");
    }

    #[test]
    fn select_items() {
        let (rest, n) = select("select", " { texture t materials glass chrome } x").unwrap();
        assert_eq!(rest, " x");
        assert_eq!(n.texture.unwrap().v, "t");
        let (a, b) = n.materials.unwrap();
        assert_eq!((a.v, b.v), ("glass", "chrome"));
        let r = select("select", " { materials a b materials c d }");
        assert!(matches!(r, Err(nom::Err::Failure(f)) if f.kind == ErrorKind::DuplicateKey));
    }
}
