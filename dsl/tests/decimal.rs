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

    /// Up to 19 digits at scales of 10^-25 to 10^25: Clinger's path, the 128-bit one (more than 2^53,
    /// or 20 to 22 places) and the slow one beyond, in integer and point forms; and the doubles of a
    /// scene's range printed with 15 to 19 digits, as programs write them.
    #[test]
    fn short_literals(
        w in prop_oneof![0u64..10_000_000_000_000_000_000, 9_007_199_254_740_000u64..9_007_199_254_750_000],
        e in -25i32..25,
        x in 1e-4f64..1e5,
        digits in 14usize..19,
    ) {
        agree(&format!("{w}e{e}"))?;
        let t = w.to_string();
        let cut = t.len().saturating_sub((e.unsigned_abs() as usize) % 20);
        agree(&format!("{}.{}e{e}", &t[..cut], &t[cut..]))?;
        agree(&format!("{x:.digits$e}"))?;
        agree(&format!("{x:.digits$}"))?;
    }

    /// Halfway points with few digits, where the 128-bit path's rounding decides the tie: doubles of
    /// 2^50 to 2^64, whose neighbours are 1/4 to 4,096 apart, so that the midpoint has at most 20
    /// digits.
    #[test]
    fn short_halfway_points(x in (0x4310_0000_0000_0000u64..0x43F0_0000_0000_0000).prop_map(f64::from_bits)) {
        let (int, frac) = midpoint(x);
        let frac = frac.trim_end_matches('0');
        let s = if frac.is_empty() { int.clone() } else { format!("{int}.{frac}") };
        let s = s.trim_start_matches('0').to_string();
        let next = f64::from_bits(x.to_bits() + 1);
        let even = if x.to_bits() & 1 == 0 { x } else { next };
        prop_assert_eq!(s.parse::<f64>().ok(), Some(even), "{}", s);
        agree(&s)?;
    }

    /// Just past and just short of the halfway points between the doubles of 2^53 to 2^56 (integers
    /// 2 to 16 apart, so that the midpoint is an integer of 16 or 17 digits): a thousandth or less past
    /// it still rounds away from the tie (the 128-bit path with a few places of fraction).
    #[test]
    fn just_past_short_halfway_points(
        x in (0x4340_0000_0000_0000u64..0x4370_0000_0000_0000).prop_map(f64::from_bits),
        places in 1usize..4,
    ) {
        let ulp = f64::from_bits(x.to_bits() + 1) - x;
        let mid = x as u64 + ulp as u64 / 2;
        let zeros = "0".repeat(places - 1);
        let nines = "9".repeat(places);
        agree(&format!("{mid}.{zeros}1"))?;
        agree(&format!("{}.{nines}", mid - 1))?;
        agree(&format!("{mid}{zeros}1e-{places}"))?;
    }

    /// The halfway points between doubles of 10^-3 to 1 cut to their first 19 significant digits,
    /// rounded down and up: a 19-digit literal within about 2^-10 of a unit in the last place of the tie,
    /// on either side, where the 128-bit path's quotient has about 64 bits and its sticky bit decides.
    #[test]
    fn halfway_points_cut_to_19_digits(x in 1e-3f64..1.0) {
        let (_, frac) = midpoint(x);
        let lead = frac.len() - frac.trim_start_matches('0').len();
        let (head, tail) = frac.split_at(lead + 19);
        prop_assume!(tail.bytes().any(|c| c != b'0'));
        let down: Vec<u8> = head.bytes().map(|c| c - b'0').collect();
        let mut up = down.clone();
        for d in up.iter_mut().rev() {
            if *d < 9 {
                *d += 1;
                break;
            }
            *d = 0;
        }
        agree(&format!("0.{}", text(&down)))?;
        agree(&format!("0.{}", text(&up)))?;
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
        "4503599627370496.5",
        "4503599627370497.5",
        "18014398509481993",
        "0.12345678901234567",
        "1234567890123456789e-19",
        "9999999999999999999e19",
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
