//! Tokens: whitespace and comments, words, names, numbers, vectors and colours.
//!
//! The text is a sequence of *words* separated by whitespace, braces and comments; every value is one
//! word or a few. A rule for a value takes a whole word and checks its form, so `1x` is "expected a number,
//! found `1x`" rather than a number followed by garbage.

use nom::branch::alt;
use nom::bytes::complete::{take_till, take_till1, take_while1};
use nom::character::complete::{char, digit0, digit1, one_of};
use nom::combinator::{cut, opt, recognize, verify};
use nom::error::context;
use nom::multi::many0_count;
use nom::sequence::preceded;
use nom::Parser;

use crate::error::{ErrorKind, Fail, PResult};

/// True for the characters that end a word: whitespace, braces and the comment sign `#`.
pub(crate) fn is_delimiter(c: char) -> bool {
    c.is_whitespace() || matches!(c, '{' | '}' | '#')
}

/// `# anything` up to the end of the line (the newline is left).
pub(crate) fn comment(i: &str) -> PResult<'_, &str> {
    recognize((char('#'), take_till(|c| c == '\n'))).parse(i)
}

/// Whitespace and comments, possibly none.
pub(crate) fn ws(i: &str) -> PResult<'_, ()> {
    many0_count(alt((take_while1(char::is_whitespace), comment)))
        .map(|_| ())
        .parse(i)
}

/// A word: the characters up to the next delimiter (`1.5`, `crown-glass`, `look_at`).
pub(crate) fn word(i: &str) -> PResult<'_, &str> {
    take_till1(is_delimiter).parse(i)
}

/// True for a word that is an identifier: a letter or `_`, then letters, digits, `_` or `-`.
fn is_ident(w: &str) -> bool {
    let mut chars = w.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

/// An identifier: a name or keyword (`glass`, `crown-glass`, `look_at`). Unnamed in errors: its users
/// say what the identifier is for.
pub(crate) fn ident(i: &str) -> PResult<'_, &str> {
    verify(word, is_ident).parse(i)
}

/// The keyword `kw` as a whole word (`exact`, not `exactly`).
pub(crate) fn keyword<'s>(
    kw: &'static str,
) -> impl Parser<&'s str, Output = &'s str, Error = Fail<'s>> {
    verify(word, move |w: &str| w == kw)
}

/// The form of a decimal literal: `[+-] (digits [. [digits]] | . digits) [(e|E) [+-] digits]`.
fn decimal(i: &str) -> PResult<'_, &str> {
    recognize((
        opt(one_of("+-")),
        alt((
            recognize((digit1, opt((char('.'), digit0)))),
            recognize((char('.'), digit1)),
        )),
        opt((one_of("eE"), opt(one_of("+-")), digit1)),
    ))
    .parse(i)
}

/// True for the words Rust's float parser would read as NaN or infinity (`nan`, `-inf`, `Infinity`).
fn is_non_finite_word(w: &str) -> bool {
    let w = w.strip_prefix(['+', '-']).unwrap_or(w);
    ["nan", "inf", "infinity"]
        .iter()
        .any(|n| n.eq_ignore_ascii_case(w))
}

/// A decimal literal's value, correctly rounded: by `core`'s parser with the `fast-float-parse`
/// feature, else by the crate's own table-free one (the same value; see `decimal.rs`).
#[cfg(feature = "fast-float-parse")]
fn read_decimal(w: &str) -> Option<f64> {
    w.parse().ok()
}
#[cfg(not(feature = "fast-float-parse"))]
use crate::decimal::parse as read_decimal;

/// A finite number (`1`, `-0.5`, `1e-3`, `.5`). `nan`, `inf` and literals too large for `f64` are
/// errors at the literal, never values.
pub(crate) fn number(i: &str) -> PResult<'_, f64> {
    let (rest, w) = context("a number", word).parse(i)?;
    match number_value(w) {
        Ok(v) => Ok((rest, v)),
        Err(ErrorKind::NotFinite) => Fail::failure(w, ErrorKind::NotFinite),
        Err(_) => Fail::error(i, "a number"),
    }
}

/// The value of a whole word written as a number (see [`number`]): `Expected("a number")` if the word
/// is not one, `NotFinite` for `nan`, `inf` and literals too large for `f64`.
pub(crate) fn number_value(w: &str) -> Result<f64, ErrorKind> {
    match decimal(w) {
        Ok(("", _)) => match read_decimal(w) {
            Some(v) if v.is_finite() => Ok(v),
            _ => Err(ErrorKind::NotFinite),
        },
        _ if is_non_finite_word(w) => Err(ErrorKind::NotFinite),
        _ => Err(ErrorKind::Expected("a number")),
    }
}

/// A non-negative decimal integer (`640`); values beyond `u64` saturate, for the range check to report.
pub(crate) fn integer(i: &str) -> PResult<'_, u64> {
    let (rest, w) = context("an integer", word).parse(i)?;
    match integer_value(w) {
        Some(v) => Ok((rest, v)),
        None => Fail::error(i, "an integer"),
    }
}

/// The value of a whole word written as an integer (see [`integer`]), `None` if it is not one.
pub(crate) fn integer_value(w: &str) -> Option<u64> {
    (!w.is_empty() && w.bytes().all(|b| b.is_ascii_digit()))
        .then(|| w.parse::<u64>().unwrap_or(u64::MAX))
}

/// Three numbers (`1 2 3`).
pub(crate) fn vec3(i: &str) -> PResult<'_, [f64; 3]> {
    (number, preceded(ws, number), preceded(ws, number))
        .map(|(x, y, z)| [x, y, z])
        .parse(i)
}

/// A colour: three numbers, or one for a grey (`1 0.5 0.2`, `0.8`).
pub(crate) fn color(i: &str) -> PResult<'_, [f64; 3]> {
    let (i, r) = number(i)?;
    match opt(preceded(ws, number)).parse(i)? {
        (i, Some(g)) => {
            let (i, b) = cut(preceded(ws, number)).parse(i)?;
            Ok((i, [r, g, b]))
        }
        (i, None) => Ok((i, [r, r, r])),
    }
}

/// A quoted string, `"maps/earth.png"`; the value is the text between the quotes. It may not contain
/// `"`, `#`, braces or a line break (so that [`crate::capacities`], which scans words, is not misled), and
/// there are no escapes. Only textures (`file "..."`) have strings.
#[cfg(feature = "textures")]
pub(crate) fn string(i: &str) -> PResult<'_, &str> {
    let Some(body) = i.strip_prefix('"') else {
        return Fail::error(i, "a quoted string (`\"...\"`)");
    };
    match body.find(['"', '#', '{', '}', '\n']) {
        Some(k) if body.as_bytes()[k] == b'"' => Ok((&body[k + 1..], &body[..k])),
        _ => Fail::failure(
            i,
            ErrorKind::Expected(
                "a closing `\"` on the same line (no `#` or braces inside a string)",
            ),
        ),
    }
}

/// A preset index of refraction by name (`water`; see [`snell_core::optics::IOR_PRESETS`]).
fn ior_preset(i: &str) -> PResult<'_, f64> {
    ident.map_opt(snell_core::optics::ior_preset).parse(i)
}

/// An index of refraction: a number or a preset name (`1.5`, `crown-glass`).
pub(crate) fn ior(i: &str) -> PResult<'_, f64> {
    context(
        "an index of refraction (a number or one of vacuum, air, water, acrylic, crown-glass, diamond)",
        alt((number, ior_preset)),
    )
    .parse(i)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kind<T: core::fmt::Debug>(r: PResult<'_, T>) -> (usize, ErrorKind, bool) {
        match r {
            Err(nom::Err::Error(e)) => (e.at.len(), e.kind, false),
            Err(nom::Err::Failure(e)) => (e.at.len(), e.kind, true),
            other => panic!("expected an error, got {other:?}"),
        }
    }

    #[test]
    fn whitespace_and_comments() {
        assert_eq!(ws("  # c\n\t x"), Ok(("x", ())));
        assert_eq!(ws("x"), Ok(("x", ())));
        assert_eq!(ws("# only"), Ok(("", ())));
        assert_eq!(comment("# a b\nx"), Ok(("\nx", "# a b")));
    }

    #[test]
    fn words_and_names() {
        assert_eq!(word("look_at{"), Ok(("{", "look_at")));
        assert_eq!(word("a#b"), Ok(("#b", "a")));
        assert_eq!(ident("crown-glass x"), Ok((" x", "crown-glass")));
        assert_eq!(ident("_x1 y"), Ok((" y", "_x1")));
        assert!(ident("1abc").is_err());
        assert!(ident("a.b").is_err());
        assert!(ident("").is_err());
        assert_eq!(keyword("exact").parse("exact }"), Ok((" }", "exact")));
        assert!(keyword("exact").parse("exactly").is_err());
    }

    #[test]
    fn numbers() {
        assert_eq!(number("1 x"), Ok((" x", 1.0)));
        assert_eq!(number("-0.5}"), Ok(("}", -0.5)));
        assert_eq!(number("1e-3 x"), Ok((" x", 1e-3)));
        assert_eq!(number("+2.E2"), Ok(("", 200.0)));
        assert_eq!(number(".25#c"), Ok(("#c", 0.25)));
        assert_eq!(number("3."), Ok(("", 3.0)));
        assert_eq!(
            kind(number("1x")),
            (2, ErrorKind::Expected("a number"), false)
        );
        assert_eq!(
            kind(number("x")),
            (1, ErrorKind::Expected("a number"), false)
        );
        assert_eq!(
            kind(number("")),
            (0, ErrorKind::Expected("a number"), false)
        );
        assert_eq!(kind(number("nan 1")), (3, ErrorKind::NotFinite, true));
        assert_eq!(kind(number("-Infinity")), (9, ErrorKind::NotFinite, true));
        assert_eq!(kind(number("1e999")), (5, ErrorKind::NotFinite, true));
        assert_eq!(
            kind(number("1e")),
            (2, ErrorKind::Expected("a number"), false)
        );
    }

    #[test]
    fn integers() {
        assert_eq!(integer("640 480"), Ok((" 480", 640)));
        assert_eq!(integer("99999999999999999999999 x"), Ok((" x", u64::MAX)));
        assert!(integer("-1").is_err());
        assert!(integer("1.5").is_err());
    }

    #[test]
    fn vectors() {
        assert_eq!(vec3("1 2 3 x"), Ok((" x", [1.0, 2.0, 3.0])));
        assert_eq!(vec3("1\n# c\n2 3}"), Ok(("}", [1.0, 2.0, 3.0])));
        assert_eq!(
            kind(vec3("1 2 x")),
            (1, ErrorKind::Expected("a number"), false)
        );
    }

    #[test]
    fn colors() {
        assert_eq!(color("0.5 radius"), Ok((" radius", [0.5; 3])));
        assert_eq!(color("1 0.5 0.25 }"), Ok((" }", [1.0, 0.5, 0.25])));
        assert_eq!(color("1}"), Ok(("}", [1.0; 3])));
        assert_eq!(
            kind(color("1 2 }")),
            (1, ErrorKind::Expected("a number"), true)
        );
    }

    #[cfg(feature = "textures")]
    #[test]
    fn strings() {
        assert_eq!(string("\"a b.png\" x"), Ok((" x", "a b.png")));
        assert_eq!(string("\"\"}"), Ok(("}", "")));
        assert_eq!(
            kind(string("x")).1,
            ErrorKind::Expected("a quoted string (`\"...\"`)")
        );
        assert!(kind(string("\"abc")).2);
        assert!(kind(string("\"a\nb\"")).2);
        assert!(kind(string("\"a#b\"")).2);
    }

    #[test]
    fn iors() {
        assert_eq!(ior("1.5 x"), Ok((" x", 1.5)));
        assert_eq!(ior("water x"), Ok((" x", 1.33)));
        assert_eq!(ior("crown_glass"), Ok(("", 1.52)));
        let (left, k, _) = kind(ior("wter"));
        assert_eq!(left, 4);
        assert!(matches!(k, ErrorKind::Expected(s) if s.starts_with("an index of refraction")));
        assert_eq!(kind(ior("inf")), (3, ErrorKind::NotFinite, true));
    }
}
