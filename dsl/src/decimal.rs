//! Decimal literals to `f64`, correctly rounded (to nearest, ties to even), without allocating and
//! without the 10 KB table of powers of five that `core`'s `f64::from_str` links in (its Eisel-Lemire
//! step): `core`'s parser was about 17 KB of the Cortex-M0 firmware's 256 KiB of flash, the table
//! 10,416 bytes of it; this reader is about 4 KB.
//!
//! Three routes, all exact:
//! - **Clinger's fast path**: at most 19 significant digits whose integer `w` is at most 2^53, scaled by
//!   10^e with |e| <= 22. Then `w` and 10^|e| are both exact in `f64` and one IEEE multiplication or
//!   division rounds their exact product or quotient once, correctly. Nearly every number a scene
//!   is written with takes it.
//! - **Integer arithmetic in 128 bits** for up to 19 digits scaled by 10^e, |e| <= 19 (the 17-digit
//!   literals that programs print doubles with): a product below 2^128, or a 64-bit quotient with the
//!   remainder as a sticky bit, rounded once by `u128 as f64`.
//! - **Simple decimal conversion** (Nigel Tao's, after Ken Thompson's; the algorithm, not the code, of
//!   `core`'s slow path) for the rest: the digits are kept as a decimal of at most [`MAX_DIGITS`] digits
//!   and a flag for any non-zero digit beyond them, shifted by powers of two (exact in decimal) into
//!   [1/2, 1), then by the mantissa's width, and rounded. 768 digits decide every `f64`: an exact
//!   halfway point between two doubles has at most 767 significant digits.
//!
//! [`parse`] (`snell_dsl::parse_decimal`) agrees with `str::parse::<f64>` bit for bit on every literal
//! of the scene language's grammar; `dsl/tests/decimal.rs` checks it on seeded random literals, exact
//! halfway points between neighbouring doubles and their neighbours (cut to 19 digits too), and digit
//! strings longer than [`MAX_DIGITS`].

/// Digits the slow path keeps; the first non-zero digit beyond them only sets the `truncated` flag.
pub(crate) const MAX_DIGITS: usize = 768;
/// Digits one left shift of at most [`MAX_SHIFT`] bits can add (60 log10 2 < 19).
const GROWTH: usize = 19;
/// The largest shift per step: a digit shifted by it plus the carry stays below 2^64.
const MAX_SHIFT: u32 = 60;
/// The exponent of ten beyond which the value is zero or infinite whatever its digits (well past
/// `f64`'s range, so that nothing in range is clamped).
const DECIMAL_POINT_RANGE: i32 = 2047;

/// The value of a decimal literal `[+-] (digits [. [digits]] | . digits) [(e|E) [+-] digits]`, as
/// the scene language and the NFF reader read numbers: correctly rounded to nearest (ties to even),
/// infinite if it is too large for `f64`, `None` if `s` is not such a literal (`nan` and `inf`
/// included). The same value as `s.parse::<f64>()` for every such literal, without its 10 KB table.
///
/// ```
/// use snell_dsl::parse_decimal;
/// assert_eq!(parse_decimal("-1.5e3"), Some(-1500.0));
/// assert_eq!(parse_decimal("0.1"), Some(0.1));
/// assert_eq!(parse_decimal("1e400"), Some(f64::INFINITY));
/// assert_eq!(parse_decimal("nan"), None);
/// ```
pub fn parse(s: &str) -> Option<f64> {
    let b = s.as_bytes();
    let (negative, mut i) = match b.first() {
        Some(b'-') => (true, 1),
        Some(b'+') => (false, 1),
        _ => (false, 0),
    };
    // The significant digits (leading zeros skipped): up to 19 into `w`, and their count; the decimal
    // point's position after the first significant digit, `point` (value 0.d1 d2 ... x 10^point).
    let mut w: u64 = 0;
    let mut count: usize = 0;
    let mut significant = 0usize;
    let mut point: i64 = 0;
    let mut digits = 0usize;
    let start = i;
    while let Some(&c) = b.get(i).filter(|c| c.is_ascii_digit()) {
        take_digit(c, &mut w, &mut count, &mut significant, &mut point, true);
        i += 1;
        digits += 1;
    }
    let digits_end = i;
    let mut fraction = (i, i);
    if b.get(i) == Some(&b'.') {
        i += 1;
        let f0 = i;
        while let Some(&c) = b.get(i).filter(|c| c.is_ascii_digit()) {
            take_digit(c, &mut w, &mut count, &mut significant, &mut point, false);
            i += 1;
            digits += 1;
        }
        fraction = (f0, i);
    }
    if digits == 0 {
        return None;
    }
    let mut exponent: i64 = 0;
    if matches!(b.get(i), Some(b'e' | b'E')) {
        i += 1;
        let negative_exponent = match b.get(i) {
            Some(b'-') => {
                i += 1;
                true
            }
            Some(b'+') => {
                i += 1;
                false
            }
            _ => false,
        };
        let e0 = i;
        while let Some(&c) = b.get(i).filter(|c| c.is_ascii_digit()) {
            // Saturates far beyond any exponent that could matter.
            exponent = (exponent * 10 + i64::from(c - b'0')).min(1 << 40);
            i += 1;
        }
        if i == e0 {
            return None;
        }
        if negative_exponent {
            exponent = -exponent;
        }
    }
    if i != b.len() {
        return None;
    }
    let value = if significant == 0 {
        0.0
    } else {
        let point = point + exponent;
        match fast_path(w, significant, count, point) {
            Some(v) => v,
            None => slow_path(&b[start..digits_end], &b[fraction.0..fraction.1], point),
        }
    };
    Some(if negative { -value } else { value })
}

/// Takes one digit `c` of the literal: leading zeros move the point (after the decimal point) or
/// nothing (before it); significant ones count, the first 19 into `w`. `significant` is the count up to
/// the last non-zero digit, so that trailing zeros never count.
fn take_digit(
    c: u8,
    w: &mut u64,
    count: &mut usize,
    significant: &mut usize,
    point: &mut i64,
    integer_part: bool,
) {
    let d = c - b'0';
    if *count == 0 && d == 0 {
        if !integer_part {
            *point -= 1;
        }
        return;
    }
    *count += 1;
    if integer_part {
        *point += 1;
    }
    if *count <= 19 {
        *w = *w * 10 + u64::from(d);
    }
    if d != 0 {
        *significant = *count;
    }
}

/// The exact routes for a literal whose `significant` digits (of `count` taken, the rest zeros) all fit
/// in `w`, the value being 0.w x 10^point: Clinger's fast path, else [`wide_path`]. `None` for more than
/// 19 significant digits or a scale beyond both.
fn fast_path(w: u64, significant: usize, count: usize, point: i64) -> Option<f64> {
    if significant > 19 {
        return None;
    }
    // `w` took min(count, 19) digits; the trailing zeros among them scale it down exactly.
    let taken = count.min(19);
    let mut w = w;
    for _ in significant..taken {
        w /= 10;
    }
    // value = w x 10^(point - significant)
    let e = point - significant as i64;
    if w > 1 << 53 || !(-22..=22).contains(&e) {
        return wide_path(w, e);
    }
    // 10^k for k <= 22 is exact in f64, and so is every partial product on the way.
    let mut scale = 1.0f64;
    for _ in 0..e.unsigned_abs() {
        scale *= 10.0;
    }
    let w = w as f64;
    Some(if e >= 0 { w * scale } else { w / scale })
}

/// w x 10^e for any `w` of up to 19 digits and |e| <= 19, in exact integer arithmetic with one
/// rounding at the end (`u128 as f64` rounds to nearest, ties to even): the 17-digit literals that
/// programs print doubles with take it. For e >= 0 the product is an integer below 2^128. For e < 0,
/// w is first shifted left to fill 128 bits (w x 2^s), so that the quotient by 10^-e keeps at least 64
/// bits; the remainder's being non-zero becomes one more bit below them, which decides the rounding
/// as the exact quotient would (it is never a tie, and no tie lies between).
fn wide_path(w: u64, e: i64) -> Option<f64> {
    if w == 0 || !(-19..=19).contains(&e) {
        return None;
    }
    let p = 10u128.pow(e.unsigned_abs() as u32);
    if e >= 0 {
        return Some((u128::from(w) * p) as f64);
    }
    let s = w.leading_zeros() + 64;
    let n = u128::from(w) << s;
    let (q, r) = (n / p, n % p);
    let sticky = (q << 1) | u128::from(r != 0);
    // x 2^-(s + 1), exact: the value is at least 10^-19, far inside the normal range.
    let scale = f64::from_bits((1023 - u64::from(s + 1)) << 52);
    Some(sticky as f64 * scale)
}

/// The slow path for the literal's digits (integer and fraction digits, as written) whose value is
/// 0.d1 d2 ... x 10^point, `point` as [`parse`] found it: kept out of line, with its 800-byte decimal,
/// so that only a literal that needs it pays its stack.
#[inline(never)]
fn slow_path(integer: &[u8], fraction: &[u8], point: i64) -> f64 {
    let mut d = Decimal::new(integer.iter().chain(fraction).map(|c| c - b'0'), point);
    f64::from_bits(d.nearest_bits())
}

/// A decimal 0.d1 d2 ... dn x 10^point of at most [`MAX_DIGITS`] digits (each 0 to 9, d1 > 0 unless
/// the value is 0, dn > 0), `truncated` if a non-zero digit was dropped beyond them. The array has
/// [`GROWTH`] digits more, the room a left shift writes into before it is cut back.
struct Decimal {
    n: usize,
    point: i32,
    truncated: bool,
    d: [u8; MAX_DIGITS + GROWTH],
}

impl Decimal {
    /// The decimal of `digits` (leading zeros included, which it skips) at `point`.
    fn new(digits: impl Iterator<Item = u8>, point: i64) -> Self {
        let mut x = Decimal {
            n: 0,
            point: 0,
            truncated: false,
            d: [0; MAX_DIGITS + GROWTH],
        };
        let mut count = 0usize;
        for digit in digits.skip_while(|&d| d == 0) {
            if count < MAX_DIGITS {
                x.d[count] = digit;
            } else if digit != 0 {
                x.truncated = true;
            }
            count += 1;
        }
        x.n = count.min(MAX_DIGITS);
        x.trim();
        if x.n > 0 {
            x.point = point.clamp(-i64::from(i32::MAX / 2), i64::from(i32::MAX / 2)) as i32;
        }
        x
    }

    /// Drops trailing zeros.
    fn trim(&mut self) {
        while self.n > 0 && self.d[self.n - 1] == 0 {
            self.n -= 1;
        }
    }

    /// The nearest `f64`'s bits (ties to even, past the kept digits by `truncated`).
    fn nearest_bits(&mut self) -> u64 {
        const MANTISSA_BITS: u32 = 52;
        const MIN_EXPONENT: i32 = -1022;
        const INFINITY: u64 = 0x7FF << MANTISSA_BITS;
        if self.n == 0 || self.point < -330 {
            return 0;
        }
        if self.point > 310 {
            return INFINITY;
        }
        // The largest s with 2^s < 10^k (k >= 1): a value below 10^k stays at least 1/2 of one after
        // a right shift by it; and the same for left shifts from below 10^-k.
        const SHIFTS: [u8; 19] = [
            0, 3, 6, 9, 13, 16, 19, 23, 26, 29, 33, 36, 39, 43, 46, 49, 53, 56, 59,
        ];
        let shift_for = |k: i32| -> u32 {
            match usize::try_from(k) {
                Ok(k) if k < SHIFTS.len() => u32::from(SHIFTS[k]),
                _ => MAX_SHIFT,
            }
        };
        let mut exp2: i32 = 0;
        // Down into [1/2, 1): the value is d x 2^exp2 throughout.
        while self.point > 0 {
            let s = shift_for(self.point);
            self.right_shift(s);
            if self.point < -DECIMAL_POINT_RANGE {
                return 0;
            }
            exp2 += s as i32;
        }
        while self.point <= 0 {
            let s = if self.point == 0 {
                match self.d[0] {
                    5.. => break,
                    0 | 1 => 2,
                    _ => 1,
                }
            } else {
                shift_for(-self.point)
            };
            self.left_shift(s);
            if self.point > DECIMAL_POINT_RANGE {
                return INFINITY;
            }
            exp2 -= s as i32;
        }
        // In [1/2, 1); the binary form is [1, 2).
        exp2 -= 1;
        // Subnormal: shift the value down to the smallest exponent.
        while exp2 < MIN_EXPONENT {
            let s = ((MIN_EXPONENT - exp2) as u32).min(MAX_SHIFT);
            self.right_shift(s);
            exp2 += s as i32;
        }
        if exp2 - MIN_EXPONENT + 1 >= 0x7FF {
            return INFINITY;
        }
        self.left_shift(MANTISSA_BITS + 1);
        let mut mantissa = self.round();
        if mantissa >= 1 << (MANTISSA_BITS + 1) {
            // Rounded up into the next binade.
            self.right_shift(1);
            exp2 += 1;
            mantissa = self.round();
            if exp2 - MIN_EXPONENT + 1 >= 0x7FF {
                return INFINITY;
            }
        }
        let mut biased = exp2 - MIN_EXPONENT + 1;
        if mantissa < 1 << MANTISSA_BITS {
            // Subnormal (or rounded up from one into the smallest normal, which the hidden bit shows).
            biased -= 1;
        }
        (mantissa & ((1 << MANTISSA_BITS) - 1)) | ((biased as u64) << MANTISSA_BITS)
    }

    /// The integer part, rounded to nearest, ties to even; the value must be below 2^64.
    fn round(&self) -> u64 {
        if self.n == 0 || self.point < 0 {
            return 0;
        }
        if self.point >= 20 {
            return u64::MAX;
        }
        let p = self.point as usize;
        let mut v: u64 = 0;
        for k in 0..p {
            let digit = if k < self.n { self.d[k] } else { 0 };
            v = v.wrapping_mul(10).wrapping_add(u64::from(digit));
        }
        if p < self.n {
            let next = self.d[p];
            let up = if next == 5 && p + 1 == self.n {
                // Exactly half, unless a dropped digit was not zero: to even.
                self.truncated || (v & 1 == 1)
            } else {
                next >= 5
            };
            if up {
                v = v.wrapping_add(1);
            }
        }
        v
    }

    /// Multiplies by 2^s (s <= [`MAX_SHIFT`]): from the last digit to the first, into room for
    /// [`GROWTH`] new leading digits, then moved back to the front.
    fn left_shift(&mut self, s: u32) {
        if self.n == 0 {
            return;
        }
        let mut carry: u64 = 0;
        let mut write = self.n + GROWTH;
        for read in (0..self.n).rev() {
            let v = (u64::from(self.d[read]) << s) + carry;
            carry = v / 10;
            write -= 1;
            self.d[write] = (v - carry * 10) as u8;
        }
        while carry > 0 {
            let next = carry / 10;
            write -= 1;
            self.d[write] = (carry - next * 10) as u8;
            carry = next;
        }
        let total = self.n + GROWTH - write;
        self.d.copy_within(write..write + total, 0);
        self.point += (total - self.n) as i32;
        if total > MAX_DIGITS {
            if self.d[MAX_DIGITS..total].iter().any(|&x| x != 0) {
                self.truncated = true;
            }
            self.n = MAX_DIGITS;
        } else {
            self.n = total;
        }
        self.trim();
    }

    /// Divides by 2^s (s <= [`MAX_SHIFT`]), exactly but for digits beyond [`MAX_DIGITS`].
    fn right_shift(&mut self, s: u32) {
        let mut read = 0usize;
        let mut write = 0usize;
        let mut v: u64 = 0;
        // Read digits until the running value reaches 2^s: the first digit of the quotient.
        while v >> s == 0 {
            if read < self.n {
                v = v * 10 + u64::from(self.d[read]);
                read += 1;
            } else if v == 0 {
                return;
            } else {
                while v >> s == 0 {
                    v *= 10;
                    read += 1;
                }
                break;
            }
        }
        self.point -= read as i32 - 1;
        if self.point < -DECIMAL_POINT_RANGE {
            self.n = 0;
            self.point = 0;
            self.truncated = false;
            return;
        }
        let mask = (1u64 << s) - 1;
        while read < self.n {
            let digit = (v >> s) as u8;
            v = 10 * (v & mask) + u64::from(self.d[read]);
            read += 1;
            self.d[write] = digit;
            write += 1;
        }
        while v > 0 {
            let digit = (v >> s) as u8;
            v = 10 * (v & mask);
            if write < MAX_DIGITS {
                self.d[write] = digit;
                write += 1;
            } else if digit > 0 {
                self.truncated = true;
            }
        }
        self.n = write;
        self.trim();
    }
}

#[cfg(test)]
mod tests {
    use super::parse;

    #[test]
    fn reads_what_the_standard_parser_reads() {
        for s in [
            "0",
            "-0",
            "1",
            "+1",
            "1.",
            ".5",
            "0.1",
            "1e10",
            "1E-10",
            "123456789012345678901234567890",
            "2.2250738585072014e-308",
            "2.2250738585072011e-308",
            "4.9e-324",
            "2.4e-324",
            "2.5e-324",
            "1.7976931348623157e308",
            "1.7976931348623158e308",
            "1.7976931348623159e308",
            "1e309",
            "1e-400",
            "9007199254740993",
            "9007199254740992.5",
            "0.000000000000000000000000001",
            "00000.00000",
            "100000000000000000000000",
            "3.14159265358979323846264338327950288",
        ] {
            let want: f64 = s.parse().unwrap();
            assert_eq!(parse(s).map(f64::to_bits), Some(want.to_bits()), "{s}");
        }
    }

    #[test]
    fn refuses_what_is_not_a_literal() {
        for s in [
            "", "-", ".", "e5", "1e", "1e+", "1.2.3", "1x", "nan", "inf", " 1",
        ] {
            assert_eq!(parse(s), None, "{s:?}");
        }
    }
}
