//! `parse_decimal`, the scene language's own number reader, against `str::parse::<f64>` bit for bit:
//! seeded random literals of every shape the grammar allows, the exact halfway points between
//! neighbouring doubles (where rounding to even decides) and their nearest decimal neighbours, and digit
//! strings longer than the 768 digits the reader keeps. A failure prints its input and the seed
//! (`PROPTEST_RNG_SEED` replays another; the default is fixed).

mod common;

use common::proptest_config::fuzz_config;
use proptest::prelude::*;
use snell_dsl::parse_decimal;

/// `parse_decimal` and the standard parser agree on `s` (both `None` where it is not a literal).
fn agree(s: &str) -> Result<(), TestCaseError> {
    let want = s.parse::<f64>().ok().map(f64::to_bits);
    let got = parse_decimal(s).map(f64::to_bits);
    prop_assert_eq!(got, want, "literal {}", s);
    Ok(())
}

/// The exact decimal expansion of a finite non-negative double in fixed notation: its integer digits
/// and its fraction digits to `places` (at least 1,075 keeps every double exact).
fn exact(x: f64, places: usize) -> (String, String) {
    let s = format!("{x:.places$}");
    let (i, f) = s.split_once('.').unwrap();
    (i.to_string(), f.to_string())
}

/// a + b of two digit strings of the same length (most significant first), one digit longer.
fn add(a: &[u8], b: &[u8]) -> Vec<u8> {
    let mut out = vec![0u8; a.len() + 1];
    let mut carry = 0;
    for k in (0..a.len()).rev() {
        let v = a[k] + b[k] + carry;
        out[k + 1] = v % 10;
        carry = v / 10;
    }
    out[0] = carry;
    out
}

/// Digits halved (exact when the last digit is even).
fn halve(a: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(a.len());
    let mut rem = 0;
    for &d in a {
        let v = rem * 10 + d;
        out.push(v / 2);
        rem = v % 2;
    }
    assert_eq!(rem, 0);
    out
}

/// Digits less one unit in the last place (the digits must not be all zeros).
fn decrement(a: &[u8]) -> Vec<u8> {
    let mut out = a.to_vec();
    for d in out.iter_mut().rev() {
        if *d > 0 {
            *d -= 1;
            break;
        }
        *d = 9;
    }
    out
}

fn text(digits: &[u8]) -> String {
    digits.iter().map(|d| char::from(b'0' + d)).collect()
}

/// The exact midpoint between `x` and the next double up, as an integer part and a fraction.
fn midpoint(x: f64) -> (String, String) {
    const PLACES: usize = 1_100;
    let next = f64::from_bits(x.to_bits() + 1);
    let (ia, fa) = exact(x, PLACES);
    let (ib, fb) = exact(next, PLACES);
    let width = ia.len().max(ib.len());
    let digits = |i: &str, f: &str| -> Vec<u8> {
        let mut s = "0".repeat(width - i.len());
        s.push_str(i);
        s.push_str(f);
        // One more place: the midpoint has one more binary place than its ends.
        s.push('0');
        s.bytes().map(|c| c - b'0').collect()
    };
    let sum = add(&digits(&ia, &fa), &digits(&ib, &fb));
    let mid = halve(&sum);
    let cut = mid.len() - (PLACES + 1);
    (text(&mid[..cut]), text(&mid[cut..]))
}

/// Doubles of every binade: random bits, positive, finite, below the largest.
fn finite_double() -> impl Strategy<Value = f64> {
    (0u64..0x7FEF_FFFF_FFFF_FFFF).prop_map(f64::from_bits)
}

proptest! {
    #![proptest_config(fuzz_config(2_000))]

    /// Literals of every form the grammar allows: a sign, leading zeros, integer and fraction digits
    /// (up to 40), an exponent of either case and sign up to well past the range.
    #[test]
    fn random_literals(
        sign in prop::sample::select(vec!["", "-", "+"]),
        zeros in 0usize..4,
        int in "[0-9]{0,25}",
        frac in prop::option::of("[0-9]{0,40}"),
        exp in prop::option::of((prop::sample::select(vec!["e", "E"]), prop::sample::select(vec!["", "-", "+"]), 0u32..400)),
    ) {
        let mut s = format!("{sign}{}{int}", "0".repeat(zeros));
        if let Some(f) = &frac {
            s.push('.');
            s.push_str(f);
        }
        if let Some((e, es, v)) = exp {
            s.push_str(&format!("{e}{es}{v}"));
        }
        agree(&s)?;
    }

    /// Every double's shortest, scientific and 17-digit forms read back to it, as the standard's do.
    #[test]
    fn printed_doubles(x in finite_double(), negative in any::<bool>(), digits in 1usize..25) {
        let x = if negative { -x } else { x };
        for s in [format!("{x}"), format!("{x:e}"), format!("{x:.17e}"), format!("{x:.digits$e}")] {
            agree(&s)?;
        }
        prop_assert_eq!(parse_decimal(&format!("{x:e}")), Some(x));
    }

    /// The exact halfway point between a double and the next (ties to even), a unit below it in its
    /// last place, and just above it (a 1 appended past the halfway point's digits, beyond the 768 kept
    /// when the point is long), in fixed notation and as an integer with a negative exponent.
    #[test]
    fn halfway_points(x in finite_double()) {
        let (int, frac) = midpoint(x);
        let digits: Vec<u8> = format!("{int}{frac}").bytes().map(|c| c - b'0').collect();
        let below = text(&decrement(&digits));
        let (bi, bf) = below.split_at(int.len());
        // The inputs are what they claim: below rounds down, above up, the tie to the even end.
        let next = f64::from_bits(x.to_bits() + 1);
        let even = if x.to_bits() & 1 == 0 { x } else { next };
        prop_assert_eq!(format!("{int}.{frac}").parse::<f64>().ok(), Some(even));
        prop_assert_eq!(format!("{bi}.{bf}").parse::<f64>().ok(), Some(x));
        prop_assert_eq!(format!("{int}.{frac}1").parse::<f64>().ok(), Some(next));
        for s in [
            format!("{int}.{frac}"),
            format!("{bi}.{bf}"),
            format!("{int}.{frac}{}1", "0".repeat(40)),
            format!("{}e-{}", text(&digits), frac.len()),
        ] {
            agree(&s)?;
        }
    }

    /// Mantissas of 700 to 1,000 random digits (past the 768 the reader keeps, so its `truncated` flag
    /// decides the last place), at exponents across the range.
    #[test]
    fn long_mantissas(digits in "[1-9][0-9]{700,1000}", exp in -1_400i32..400) {
        agree(&format!("{digits}e{exp}"))?;
        agree(&format!("0.{digits}e{exp}"))?;
    }
}

/// The classic hard cases: the extremes of the range, the subnormal boundary, the first inexact
/// integer and the halfway points next to it, and the literals that sent other parsers into loops.
#[test]
fn hard_cases() {
    for s in [
        "2.2250738585072012e-308",
        "2.2250738585072011e-308",
        "4.9406564584124654e-324",
        "2.4703282292062327e-324",
        "2.4703282292062328e-324",
        "1.7976931348623157e308",
        "1.797693134862315807e308",
        "1.7976931348623158079e308",
        "9007199254740993",
        "9007199254740992.000000000000000000001",
        "9007199254740993.000000000000000000001",
        "9007199254740994.999999999999999999999",
        "0.1",
        "0.2",
        "0.3",
        "123456789012345678",
        "1e22",
        "1e23",
        "8.98846567431158e307",
        "4.35679e-10",
        "00000000000000000000000000000001.5",
        "0.000000000000000000000000000000000000000000000000000000000000000000001",
    ] {
        let want: f64 = s.parse().unwrap();
        assert_eq!(
            parse_decimal(s).map(f64::to_bits),
            Some(want.to_bits()),
            "{s}"
        );
    }
}
