//! Errors: what went wrong ([`ErrorKind`]), where ([`ParseError`]), and the compiler-style
//! [`Report`] that prints it with the source line and a caret.

use core::fmt;

use snell_core::AntialiasError;

/// What went wrong. Syntax errors are [`ErrorKind::Expected`]; the rest are found while validating a
/// statement into the scene and point at the offending token.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ErrorKind {
    /// A syntax error: the parser expected this (a phrase such as `"a number"` or `` "`{`" ``).
    Expected(&'static str),
    /// The header names a version this reader does not know.
    UnsupportedVersion,
    /// A literal is NaN, infinite or too large for `f64` (`nan`, `inf`, `1e999`).
    NotFinite,
    /// A literal is finite in `f64` but outside the range the scene's numeric type traces in: `1e39` for
    /// `f32`, and `1e19` too, whose square would overflow (see `docs/scene-language.md`, "Numbers").
    OutOfRange {
        /// The numeric type (`"f32"`).
        ty: &'static str,
    },
    /// An integer outside its allowed range.
    IntegerRange {
        /// Smallest allowed value.
        min: u32,
        /// Largest allowed value.
        max: u32,
    },
    /// A value (colour channel, weight, coefficient) is negative.
    Negative {
        /// What the value is (`"kd"`, `"color"`).
        what: &'static str,
    },
    /// A value that must be at most 1 is larger (a transmittance).
    AboveOne {
        /// What the value is (`"absorption"`).
        what: &'static str,
    },
    /// A length that must be positive is zero or negative.
    NotPositive {
        /// What the value is (`"radius"`).
        what: &'static str,
    },
    /// An index of refraction below 1.
    IorBelowOne,
    /// A field of view not strictly between 0 and 180 degrees.
    BadFov,
    /// A vector that must have a direction is zero.
    ZeroVector {
        /// What the vector is (`"normal"`).
        what: &'static str,
    },
    /// A shape of zero area or volume.
    Degenerate {
        /// Why, in a few words (`"triangle corners are collinear"`).
        why: &'static str,
    },
    /// The camera's eye and look-at point coincide.
    CameraDirection,
    /// The camera's up vector is parallel to the view direction.
    CameraUp,
    /// A material name that has not been defined (yet).
    UnknownMaterial,
    /// A material name defined twice.
    DuplicateMaterial,
    /// A key given twice in one block.
    DuplicateKey,
    /// A statement that may appear once appears again.
    DuplicateStatement,
    /// A block lacks a key that has no default.
    MissingKey {
        /// The missing key.
        key: &'static str,
    },
    /// Storage is full.
    TooMany {
        /// What overflowed (`"objects"`, `"materials"`, `"lights"`).
        what: &'static str,
        /// The capacity that was exceeded.
        capacity: usize,
    },
    /// A material with more than [`snell_core::MAX_COMPONENTS`] components.
    TooManyComponents,
    /// A material with two dielectric components.
    TwoDielectrics,
    /// NFF: an object before any `f` entity, so without a material.
    NoMaterial,
    /// NFF: a polygon of fewer than three vertices.
    TooFewVertices,
    /// NFF: the file lacks a required entity.
    MissingEntity {
        /// The entity (`` "`v` (view)" ``).
        what: &'static str,
    },
    /// A shape outside the working range of the numeric type the scene is loaded for (fixed point).
    Limit(snell_core::LimitError),
    /// A texture name that has not been defined (yet).
    UnknownTexture,
    /// A texture name defined twice.
    DuplicateTexture,
    /// An image file name for which no texels were lent to the parser.
    UnknownImage,
    /// A texture scale of zero.
    ZeroScale,
    /// A `select` with other components in its material, or a component after it.
    SelectAlone,
    /// A `select` between materials one of which is a selection itself.
    SelectOfSelect,
    /// More than [`snell_core::MAX_BINDINGS`] textures on one material.
    TooManyTextures,
    /// A number of samples per pixel that the antialiasing mode does not take.
    Samples(snell_core::AntialiasError),
    /// `contrast` without `antialias adaptive`.
    ContrastNeedsAdaptive,
    /// The image has more sample positions across (pixels times samples per side) than the numeric type
    /// places exactly.
    GridTooFine {
        /// The numeric type (`"fixed"`).
        ty: &'static str,
        /// The most positions across it allows.
        max_positions: u32,
    },
    /// Something this build leaves out: a `texture` statement or binding, a `select`, an `image` texture
    /// or a `dielectric` (an NFF fill's `T` above 0) without that feature of snell-dsl.
    Disabled(snell_core::BuildFeature),
}

/// A located error: 1-based line and column (in characters) of the offending token, and the token.
///
/// `Display` prints `LINE:COL: error: MESSAGE`; [`ParseError::report`] adds the file name, the source
/// line and a caret.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParseError<'src> {
    /// Line, from 1.
    pub line: usize,
    /// Column, from 1, counted in characters (a tab is one column).
    pub column: usize,
    /// Byte offset of the token in the source.
    pub offset: usize,
    /// What went wrong.
    pub kind: ErrorKind,
    /// The offending token (`""` at the end of the input).
    pub found: &'src str,
}

/// Writes a token for a message: `` `token` ``, or `end of input`; control characters are escaped, only
/// the first line of a multi-line token is shown, and only its first [`FOUND_CHARS`] characters.
struct Found<'a>(&'a str);

/// The most characters of an offending token a message shows (a hostile file can hold a word of
/// megabytes).
const FOUND_CHARS: usize = 40;

/// The most characters of the source line a [`Report`] shows, in a window around the column.
const LINE_CHARS: usize = 100;

impl fmt::Display for Found<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.0.is_empty() {
            return f.write_str("end of input");
        }
        let first = self.0.split('\n').next().unwrap_or("").trim_end();
        f.write_str("`")?;
        let mut shown = 0;
        for c in first.chars().take(FOUND_CHARS) {
            if c.is_control() {
                write!(f, "{}", c.escape_default())?;
            } else {
                write!(f, "{c}")?;
            }
            shown += c.len_utf8();
        }
        if shown < self.0.trim_end().len() {
            f.write_str(" ...")?;
        }
        f.write_str("`")
    }
}

impl ParseError<'_> {
    /// A compiler-style report of this error in `src` (the text that was parsed), read from `file_name`:
    ///
    /// ```text
    /// scene.snl:3:21: error: expected a number, found `x`
    /// sphere { center 1 2 x radius 1 material red }
    ///                     ^
    /// ```
    ///
    /// # Examples
    /// ```
    /// use snell_dsl::{parse_scene, SceneBuffers};
    /// let src = "snell 1\nimage 0 10\n";
    /// let buffers = SceneBuffers::<f32>::new(&mut [], &mut [], &mut [], &mut []);
    /// let e = parse_scene(src, buffers).unwrap_err();
    /// let text = format!("{}", e.report("a.snl", src));
    /// assert_eq!(
    ///     text,
    ///     "a.snl:2:7: error: expected an integer from 1 to 65535, found `0`\nimage 0 10\n      ^\n"
    /// );
    /// ```
    pub fn report<'a>(&'a self, file_name: &'a str, src: &'a str) -> Report<'a> {
        Report {
            error: self,
            file_name,
            src,
        }
    }

    /// The message alone, without location: `expected a number, found `x``.
    pub fn message(&self) -> Message<'_> {
        Message(self)
    }
}

/// The message of a [`ParseError`], without location (see [`ParseError::message`]).
#[derive(Clone, Copy, Debug)]
pub struct Message<'a>(&'a ParseError<'a>);

impl fmt::Display for Message<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let found = Found(self.0.found);
        match self.0.kind {
            ErrorKind::Expected(what) => write!(f, "expected {what}, found {found}"),
            ErrorKind::UnsupportedVersion => {
                write!(f, "expected version 1 (`snell 1`), found {found}")
            }
            ErrorKind::NotFinite => write!(f, "expected a finite number, found {found}"),
            ErrorKind::OutOfRange { ty } => {
                write!(
                    f,
                    "expected a number within the range {ty} scenes may use, found {found}"
                )
            }
            ErrorKind::IntegerRange { min, max } => {
                write!(f, "expected an integer from {min} to {max}, found {found}")
            }
            ErrorKind::Negative { what } => {
                write!(f, "expected a non-negative {what}, found {found}")
            }
            ErrorKind::AboveOne { what } => {
                write!(f, "expected {what} of at most 1, found {found}")
            }
            ErrorKind::NotPositive { what } => {
                write!(f, "expected a positive {what}, found {found}")
            }
            ErrorKind::IorBelowOne => write!(
                f,
                "expected an index of refraction of at least 1, found {found}"
            ),
            ErrorKind::BadFov => write!(
                f,
                "expected a field of view between 0 and 180 degrees (exclusive), found {found}"
            ),
            ErrorKind::ZeroVector { what } => {
                write!(f, "expected a non-zero {what} vector, found {found}")
            }
            ErrorKind::Degenerate { why } => write!(f, "degenerate shape: {why}"),
            ErrorKind::CameraDirection => f.write_str("camera eye and look_at are the same point"),
            ErrorKind::CameraUp => f.write_str(
                "camera up vector is parallel to the view direction (give a different `up`)",
            ),
            ErrorKind::UnknownMaterial => write!(
                f,
                "unknown material {found} (materials must be defined before use)"
            ),
            ErrorKind::DuplicateMaterial => write!(f, "material {found} is already defined"),
            ErrorKind::DuplicateKey => write!(f, "duplicate key {found}"),
            ErrorKind::DuplicateStatement => {
                write!(f, "duplicate {found} statement (it may appear once)")
            }
            ErrorKind::MissingKey { key } => write!(f, "{found} is missing the key `{key}`"),
            ErrorKind::TooMany { what, capacity } => {
                write!(f, "too many {what} (capacity {capacity})")
            }
            ErrorKind::TooManyComponents => write!(
                f,
                "too many components (a material has at most {})",
                snell_core::MAX_COMPONENTS
            ),
            ErrorKind::TwoDielectrics => {
                f.write_str("a material can have at most one dielectric component")
            }
            ErrorKind::Limit(e) => write!(f, "{e}"),
            ErrorKind::NoMaterial => write!(
                f,
                "object {found} comes before any `f` entity, so it has no material"
            ),
            ErrorKind::TooFewVertices => write!(
                f,
                "expected a polygon of at least 3 vertices, found {found}"
            ),
            ErrorKind::MissingEntity { what } => write!(f, "the file has no {what} entity"),
            ErrorKind::UnknownTexture => write!(
                f,
                "unknown texture {found} (textures must be defined before use)"
            ),
            ErrorKind::DuplicateTexture => write!(f, "texture {found} is already defined"),
            ErrorKind::UnknownImage => write!(
                f,
                "no image {found} was lent to the parser (a host loads the files a scene names; a \
                 device lends its images by these names)"
            ),
            ErrorKind::ZeroScale => write!(f, "expected a non-zero scale, found {found}"),
            ErrorKind::SelectAlone => f.write_str(
                "a material with `select` has no other components (it is one of two whole materials)",
            ),
            ErrorKind::SelectOfSelect => write!(
                f,
                "material {found} selects between materials itself: select plain materials"
            ),
            ErrorKind::Disabled(feature) => write!(
                f,
                "{found} needs {}, which this build leaves out (snell-dsl without its `{}` feature)",
                feature.what(),
                feature.name()
            ),
            ErrorKind::TooManyTextures => write!(
                f,
                "too many textures on one material (at most {})",
                snell_core::MAX_BINDINGS
            ),
            ErrorKind::Samples(e) => match e {
                AntialiasError::NoSamples => {
                    write!(f, "expected at least 1 sample per pixel, found {found}")
                }
                AntialiasError::TooManySamples(_) => write!(
                    f,
                    "expected at most {} samples per pixel, found {found}",
                    snell_core::MAX_SAMPLES
                ),
                AntialiasError::NotSquare(_) => write!(
                    f,
                    "expected a square number of samples for stratified antialiasing (1, 4, 9, 16, \
                     ..., 256), found {found}"
                ),
                AntialiasError::NotPowerOfFour(_) => write!(
                    f,
                    "expected 1, 4, 16, 64 or 256 samples for adaptive antialiasing (squares per \
                     pixel at the finest subdivision), found {found}"
                ),
                AntialiasError::BadContrast => {
                    write!(f, "expected a finite, non-negative contrast, found {found}")
                }
                AntialiasError::Disabled => write!(
                    f,
                    "{found} needs more than one sample per pixel, which this build leaves out \
                     (snell-dsl without its `antialias` feature)"
                ),
            },
            ErrorKind::ContrastNeedsAdaptive => f.write_str(
                "`contrast` applies to adaptive antialiasing only (add `antialias adaptive`)",
            ),
            ErrorKind::GridTooFine { ty, max_positions } => write!(
                f,
                "too many sample positions across the image for {ty}: pixels times samples per side \
                 must be at most {max_positions}"
            ),
        }
    }
}

impl fmt::Display for ParseError<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}: error: {}",
            self.line,
            self.column,
            self.message()
        )
    }
}

impl core::error::Error for ParseError<'_> {}

/// A [`ParseError`] printed as `FILE:LINE:COL: error: MESSAGE`, then the source line, then a caret under
/// the column, each line ending in `\n`. Tabs before the column are repeated in the caret line so the
/// caret lines up whatever the tab width; other characters count as one column each. A line longer than
/// 100 characters is shown as a window of 100 around the column, `...` marking what is
/// cut off.
#[derive(Clone, Copy, Debug)]
pub struct Report<'a> {
    error: &'a ParseError<'a>,
    file_name: &'a str,
    src: &'a str,
}

impl fmt::Display for Report<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let e = self.error;
        writeln!(f, "{}:{}", self.file_name, e)?;
        let line = self
            .src
            .split('\n')
            .nth(e.line.saturating_sub(1))
            .unwrap_or("");
        let line = line.strip_suffix('\r').unwrap_or(line);
        // The window of at most LINE_CHARS characters shown: the whole line when it fits, else one
        // that puts the column about a third of the way in.
        let (len, col) = (line.chars().count(), e.column.saturating_sub(1));
        let start = if len <= LINE_CHARS {
            0
        } else {
            col.saturating_sub(LINE_CHARS / 3).min(len - LINE_CHARS)
        };
        let end = (start + LINE_CHARS).min(len);
        let cut = if start > 0 { "... " } else { "" };
        f.write_str(cut)?;
        for c in line.chars().skip(start).take(end - start) {
            // Keep the terminal sane: show control characters (other than tabs) as a replacement sign.
            if c.is_control() && c != '\t' {
                f.write_str("\u{fffd}")?;
            } else {
                write!(f, "{c}")?;
            }
        }
        f.write_str(if end < len { " ...\n" } else { "\n" })?;
        f.write_str(&"    "[..cut.len()])?;
        for c in line.chars().skip(start).take(col.saturating_sub(start)) {
            f.write_str(if c == '\t' { "\t" } else { " " })?;
        }
        f.write_str("^\n")
    }
}

/// Where and what, inside the crate: `at` is the offending token (validation) or the rest of the input
/// where a rule failed (syntax; narrowed to its first token when located).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Fail<'s> {
    pub at: &'s str,
    pub kind: ErrorKind,
}

/// The "nothing named yet" expectation of a nom error, filled in by the nearest `context`.
const UNNAMED: &str = "";

impl<'s> Fail<'s> {
    pub(crate) fn new(at: &'s str, kind: ErrorKind) -> Self {
        Self { at, kind }
    }

    /// A `nom::Err::Failure` of this kind at `at`.
    pub(crate) fn failure<T>(at: &'s str, kind: ErrorKind) -> Result<T, nom::Err<Self>> {
        Err(nom::Err::Failure(Self::new(at, kind)))
    }

    /// A recoverable `nom::Err::Error` expecting `what` at `at`.
    pub(crate) fn error<T>(at: &'s str, what: &'static str) -> Result<T, nom::Err<Self>> {
        Err(nom::Err::Error(Self::new(at, ErrorKind::Expected(what))))
    }

    /// Locates the error in `src`, of which `at` is a part.
    pub(crate) fn locate(self, src: &'s str) -> ParseError<'s> {
        // `at` always lies in `src`; were it not (a bug), the error goes to the end, without a panic.
        let (start, span) = match offset_in(src, self.at) {
            Some(start) => (start, &src[start..start + self.at.len()]),
            None => (src.len(), ""),
        };
        let found = match self.kind {
            // Syntax errors: `at` is the rest of the input; show its first token.
            ErrorKind::Expected(_) => first_token(span),
            _ => span,
        };
        // At the end of the input, point just after the last thing written rather than at an empty line.
        let offset = if found.is_empty() {
            src[..start].trim_end().len()
        } else {
            start
        };
        let line_start = src[..offset].rfind('\n').map_or(0, |n| n + 1);
        ParseError {
            line: src[..line_start].matches('\n').count() + 1,
            // A byte-order mark is not a column.
            column: src[line_start..offset]
                .trim_start_matches('\u{feff}')
                .chars()
                .count()
                + 1,
            offset,
            kind: self.kind,
            found,
        }
    }
}

/// Byte offset of `part` in `whole`, if `part` is a sub-slice of `whole`.
fn offset_in(whole: &str, part: &str) -> Option<usize> {
    let off = (part.as_ptr() as usize).wrapping_sub(whole.as_ptr() as usize);
    let end = off.checked_add(part.len())?;
    (end <= whole.len() && whole.is_char_boundary(off) && whole.is_char_boundary(end))
        .then_some(off)
}

/// The first token of `s`: a word, or a single other character (`{`, `}`, ...).
pub(crate) fn first_token(s: &str) -> &str {
    let end = s.find(crate::lex::is_delimiter).unwrap_or(s.len());
    if end > 0 {
        &s[..end]
    } else {
        let n = s.chars().next().map_or(0, char::len_utf8);
        &s[..n]
    }
}

impl<'s> nom::error::ParseError<&'s str> for Fail<'s> {
    fn from_error_kind(input: &'s str, _: nom::error::ErrorKind) -> Self {
        Self::new(input, ErrorKind::Expected(UNNAMED))
    }

    fn append(_: &'s str, _: nom::error::ErrorKind, other: Self) -> Self {
        other
    }

    /// Of two alternatives, the one that got further; when both failed at the same place, an unnamed
    /// error, so that the enclosing `context` names the whole choice.
    fn or(self, other: Self) -> Self {
        use core::cmp::Ordering::*;
        match self.at.len().cmp(&other.at.len()) {
            Less => self,
            Greater => other,
            Equal => Self::new(self.at, ErrorKind::Expected(UNNAMED)),
        }
    }
}

impl<'s> nom::error::ContextError<&'s str> for Fail<'s> {
    /// The innermost context wins: it is the most specific.
    fn add_context(_: &'s str, ctx: &'static str, other: Self) -> Self {
        match other.kind {
            ErrorKind::Expected(UNNAMED) => Self::new(other.at, ErrorKind::Expected(ctx)),
            _ => other,
        }
    }
}

/// The result of a rule.
pub(crate) type PResult<'s, T> = nom::IResult<&'s str, T, Fail<'s>>;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens() {
        assert_eq!(first_token("radius 1 }"), "radius");
        assert_eq!(first_token("}x"), "}");
        assert_eq!(first_token("é{"), "é");
        assert_eq!(first_token(""), "");
    }

    #[test]
    fn locate_lines_and_columns() {
        let src = "ab\n\tcé d\n";
        let at = &src[src.find('d').unwrap()..];
        let e = Fail::new(at, ErrorKind::Expected("x")).locate(src);
        assert_eq!((e.line, e.column, e.offset, e.found), (2, 5, 8, "d"));
        // At the end of the input: just after the last token.
        let e = Fail::new(&src[src.len()..], ErrorKind::Expected("x")).locate(src);
        assert_eq!((e.line, e.column, e.found), (2, 6, ""));
        // A slice from elsewhere (a bug) still gives a location, not a panic.
        let e = Fail::new("elsewhere", ErrorKind::DuplicateKey).locate(src);
        assert_eq!((e.offset, e.found), (src.trim_end().len(), ""));
    }

    #[test]
    fn or_prefers_the_alternative_that_got_further() {
        use nom::error::ParseError as _;
        let src = "abc";
        let a = Fail::new(&src[1..], ErrorKind::Expected("a"));
        let b = Fail::new(&src[2..], ErrorKind::Expected("b"));
        assert_eq!(a.or(b), b);
        assert_eq!(b.or(a), b);
        assert_eq!(a.or(a).kind, ErrorKind::Expected(UNNAMED));
    }
}
