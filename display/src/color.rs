//! Linear radiance to display colours: a 16-bit linear quantisation that is the only step depending on the
//! numeric type, then integer-only conversions (sRGB transfer by table, BT.709 luma, ordered dithering), so
//! every target produces the same pixels from the same radiance.

#[cfg(feature = "mono")]
use embedded_graphics_core::pixelcolor::BinaryColor;
#[cfg(feature = "gray8")]
use embedded_graphics_core::pixelcolor::Gray8;
use embedded_graphics_core::pixelcolor::PixelColor;
#[cfg(feature = "rgb565")]
use embedded_graphics_core::pixelcolor::Rgb565;
#[cfg(any(feature = "rgb888", all(test, feature = "rgb565")))]
use embedded_graphics_core::pixelcolor::Rgb888;
use snell_core::{Real, Rgb};

/// Linear radiance clamped to `[0, 1]` and quantised to 16 bits per channel (`65535` is 1.0).
///
/// This is where the numeric type ends: [`LinearRgb16::from_rgb`] quantises as `f32` arithmetic does
/// ([`Real::to_unorm16`]: the value in `f32`, exact for every supported type in `[0, 1]`, or for fixed point
/// the same integers from its bits), and all that follows is integer arithmetic.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct LinearRgb16 {
    /// Red.
    pub r: u16,
    /// Green.
    pub g: u16,
    /// Blue.
    pub b: u16,
}

impl LinearRgb16 {
    /// Quantises linear radiance.
    ///
    /// # Examples
    /// ```
    /// use snell_core::Rgb;
    /// use snell_display::LinearRgb16;
    /// let c = LinearRgb16::from_rgb(Rgb::new(0.5f32, 2.0, -1.0));
    /// assert_eq!((c.r, c.g, c.b), (32768, 65535, 0));
    /// ```
    #[inline]
    pub fn from_rgb<R: Real>(c: Rgb<R>) -> Self {
        Self {
            r: c.r.to_unorm16(),
            g: c.g.to_unorm16(),
            b: c.b.to_unorm16(),
        }
    }

    /// Relative luminance (BT.709 / sRGB primaries: 0.2126 R + 0.7152 G + 0.0722 B), in linear light.
    #[inline]
    pub fn luma(self) -> u16 {
        // The weights scaled by 2^16; they sum to exactly 65536, so white stays 65535.
        let y = 13933 * self.r as u32 + 46871 * self.g as u32 + 4732 * self.b as u32;
        ((y + 32768) >> 16) as u16
    }
}

/// `SRGB8_THRESHOLDS[k - 1]` is the smallest 16-bit linear value whose 8-bit sRGB code is at least `k`
/// (IEC 61966-2-1 transfer, rounded to nearest, as the host's PNG writer does). Checked against the
/// formula for all 65536 inputs by a unit test.
const SRGB8_THRESHOLDS: [u16; 255] = [
    10, 30, 50, 70, 90, 110, 130, 150, 170, 189, 209, 230, 253, 276, 301, 327, 354, 382, 412, 443,
    475, 509, 544, 580, 618, 657, 698, 740, 783, 828, 875, 923, 972, 1023, 1075, 1129, 1185, 1242,
    1300, 1360, 1422, 1486, 1551, 1617, 1685, 1755, 1827, 1900, 1975, 2052, 2130, 2210, 2292, 2376,
    2461, 2548, 2637, 2727, 2820, 2914, 3010, 3108, 3208, 3309, 3412, 3518, 3625, 3734, 3844, 3957,
    4072, 4188, 4307, 4427, 4550, 4674, 4800, 4928, 5059, 5191, 5325, 5461, 5599, 5740, 5882, 6026,
    6173, 6321, 6471, 6624, 6778, 6935, 7094, 7255, 7418, 7583, 7750, 7919, 8091, 8265, 8440, 8618,
    8798, 8981, 9165, 9352, 9541, 9732, 9925, 10121, 10318, 10518, 10720, 10925, 11132, 11341,
    11552, 11765, 11981, 12199, 12420, 12643, 12868, 13095, 13325, 13557, 13791, 14028, 14267,
    14508, 14752, 14998, 15247, 15498, 15751, 16007, 16265, 16525, 16788, 17054, 17321, 17592,
    17864, 18139, 18417, 18697, 18980, 19264, 19552, 19842, 20134, 20429, 20727, 21027, 21329,
    21634, 21942, 22252, 22564, 22880, 23197, 23518, 23840, 24166, 24494, 24824, 25158, 25493,
    25832, 26173, 26516, 26862, 27211, 27563, 27917, 28273, 28633, 28995, 29359, 29727, 30097,
    30469, 30845, 31223, 31603, 31987, 32373, 32762, 33153, 33547, 33944, 34344, 34747, 35152,
    35560, 35970, 36384, 36800, 37219, 37640, 38065, 38492, 38922, 39355, 39790, 40229, 40670,
    41114, 41561, 42011, 42463, 42918, 43377, 43838, 44301, 44768, 45238, 45710, 46185, 46663,
    47144, 47628, 48115, 48605, 49097, 49593, 50091, 50592, 51096, 51604, 52114, 52627, 53142,
    53661, 54183, 54708, 55235, 55766, 56300, 56836, 57376, 57918, 58464, 59012, 59564, 60118,
    60675, 61236, 61799, 62366, 62935, 63508, 64083, 64662, 65244,
];

/// The 8-bit sRGB code of a 16-bit linear value (IEC 61966-2-1, rounded to nearest): a binary search of a
/// 255-entry threshold table (8 steps), equal to the formula for every input.
///
/// # Examples
/// ```
/// assert_eq!(snell_display::srgb8(0), 0);
/// assert_eq!(snell_display::srgb8(65535), 255);
/// // 18% grey.
/// assert_eq!(snell_display::srgb8((0.18f32 * 65535.0) as u16), 118);
/// ```
#[inline]
pub fn srgb8(linear: u16) -> u8 {
    SRGB8_THRESHOLDS.partition_point(|&t| t <= linear) as u8
}

/// `T[k - 1]` is the smallest 16-bit linear value whose 8-bit sRGB code, rounded to a channel of `max`
/// levels as embedded-graphics converts `Rgb888` to `Rgb565` (`(code * max + 127) / 255`), is at least
/// `k`: the conversion is monotonic, so one threshold table of the channel's depth gives the same value
/// as the sRGB table and the rounding, in a shorter search (tested for every input).
#[cfg(feature = "rgb565")]
const fn depth_thresholds<const N: usize>() -> [u16; N] {
    let max = N as u32;
    let mut t = [0u16; N];
    let mut code = 0u32;
    let mut k = 1;
    while k <= N {
        while (code * max + 127) / 255 < k as u32 {
            code += 1;
        }
        // code >= 1: code 0 rounds to 0.
        t[k - 1] = SRGB8_THRESHOLDS[code as usize - 1];
        k += 1;
    }
    t
}

#[cfg(feature = "rgb565")]
const RGB565_THRESHOLDS_5: [u16; 31] = depth_thresholds();
#[cfg(feature = "rgb565")]
const RGB565_THRESHOLDS_6: [u16; 63] = depth_thresholds();
/// The thresholds of each depth widened to `u32` and closed by 65536, above every 16-bit value.
#[cfg(feature = "rgb565")]
const RGB565_NEXT_5: [u32; 32] = padded(&RGB565_THRESHOLDS_5);
#[cfg(feature = "rgb565")]
const RGB565_NEXT_6: [u32; 64] = padded(&RGB565_THRESHOLDS_6);
/// Buckets of 128 linear values for the 5-bit channels and of 64 for the 6-bit one: the widest that hold
/// at most one threshold each (neighbouring thresholds are at least 163 and 79 apart), which
/// [`bucket_starts`] checks at compile time.
#[cfg(feature = "rgb565")]
const RGB565_STARTS_5: [u8; 512] = bucket_starts(&RGB565_THRESHOLDS_5, 7);
#[cfg(feature = "rgb565")]
const RGB565_STARTS_6: [u8; 1024] = bucket_starts(&RGB565_THRESHOLDS_6, 6);

/// `t` followed by 65536.
#[cfg(feature = "rgb565")]
const fn padded<const N: usize, const M: usize>(t: &[u16; N]) -> [u32; M] {
    assert!(M == N + 1);
    let mut out = [65536u32; M];
    let mut k = 0;
    while k < N {
        out[k] = t[k] as u32;
        k += 1;
    }
    out
}

/// For the sorted thresholds `t`, `starts[b]` is how many are at most `b << shift`, the first value of the
/// `b`-th bucket of `1 << shift` linear values; fails to compile unless every bucket holds at most one
/// threshold after its first value, so that a value's count is its bucket's start plus one comparison.
#[cfg(feature = "rgb565")]
const fn bucket_starts<const N: usize, const B: usize>(t: &[u16; N], shift: u32) -> [u8; B] {
    assert!(B << shift == 1 << 16);
    let mut starts = [0u8; B];
    let mut b = 0;
    while b < B {
        let (first, end) = ((b as u32) << shift, (b as u32 + 1) << shift);
        let mut k = 0;
        while k < N && t[k] as u32 <= first {
            k += 1;
        }
        starts[b] = k as u8;
        let mut inside = 0;
        while k < N && (t[k] as u32) < end {
            inside += 1;
            k += 1;
        }
        assert!(
            inside <= 1,
            "a bucket holds two thresholds: narrow the buckets"
        );
        b += 1;
    }
    starts
}

/// How many of the sorted thresholds are at most `v`: `v`'s bucket start, plus one if the next threshold
/// (`next`, padded: [`padded`]) is at most `v` ([`bucket_starts`]). `M` is a power of two, so the mask keeps
/// the index in bounds without a check (`starts` never exceeds `M - 1`).
#[cfg(feature = "rgb565")]
#[inline(always)]
fn thresholds_at_most<const M: usize, const B: usize>(
    next: &[u32; M],
    starts: &[u8; B],
    shift: u32,
    v: u16,
) -> u8 {
    let k = starts[usize::from(v) >> shift];
    k + u8::from(next[usize::from(k) & (M - 1)] <= u32::from(v))
}

/// The 8x8 Bayer matrix (recursive index matrix), values `0..64`.
#[cfg(feature = "mono")]
const BAYER8: [[u8; 8]; 8] = [
    [0, 32, 8, 40, 2, 34, 10, 42],
    [48, 16, 56, 24, 50, 18, 58, 26],
    [12, 44, 4, 36, 14, 46, 6, 38],
    [60, 28, 52, 20, 62, 30, 54, 22],
    [3, 35, 11, 43, 1, 33, 9, 41],
    [51, 19, 59, 27, 49, 17, 57, 25],
    [15, 47, 7, 39, 13, 45, 5, 37],
    [63, 31, 55, 23, 61, 29, 53, 21],
];

/// A display colour the renderer can produce.
///
/// Conversion is split in two so that a block of pixels sharing one traced value (a progressive pass)
/// converts once: [`DisplayColor::encode`] per traced pixel, [`DisplayColor::at`] per displayed pixel
/// (where ordered dithering uses the position).
pub trait DisplayColor: PixelColor {
    /// Distinguishable levels of the coarsest channel, less one (31 for `Rgb565`'s red and blue; 64 for
    /// 8x8-dithered black and white). The scene's minimum contribution is scaled by `255 / LEVELS`; see
    /// [`crate::min_contribution_for`].
    const LEVELS: u16;
    /// The per-pixel value between the two steps.
    type Encoded: Copy;
    /// Converts quantised linear radiance.
    fn encode(linear: LinearRgb16) -> Self::Encoded;
    /// The colour shown at display position `(x, y)`.
    fn at(encoded: Self::Encoded, x: i32, y: i32) -> Self;
}

/// 8 bits per channel, sRGB encoded: the same codes as the host's PNG output.
#[cfg(feature = "rgb888")]
impl DisplayColor for Rgb888 {
    const LEVELS: u16 = 255;
    type Encoded = Rgb888;
    #[inline]
    fn encode(c: LinearRgb16) -> Rgb888 {
        Rgb888::new(srgb8(c.r), srgb8(c.g), srgb8(c.b))
    }
    #[inline]
    fn at(encoded: Rgb888, _x: i32, _y: i32) -> Rgb888 {
        encoded
    }
}

/// 5-6-5 bits, sRGB encoded: the 8-bit code rounded to the channel's depth (embedded-graphics' own
/// conversion).
#[cfg(feature = "rgb565")]
impl DisplayColor for Rgb565 {
    const LEVELS: u16 = 31;
    type Encoded = Rgb565;
    #[inline]
    fn encode(c: LinearRgb16) -> Rgb565 {
        // `Rgb888::new(srgb8(c.r), srgb8(c.g), srgb8(c.b)).into()`, by tables of the channels' depths,
        // indexed by each value's bucket (its top 9 bits for red and blue, 10 for green).
        Rgb565::new(
            thresholds_at_most(&RGB565_NEXT_5, &RGB565_STARTS_5, 7, c.r),
            thresholds_at_most(&RGB565_NEXT_6, &RGB565_STARTS_6, 6, c.g),
            thresholds_at_most(&RGB565_NEXT_5, &RGB565_STARTS_5, 7, c.b),
        )
    }
    #[inline]
    fn at(encoded: Rgb565, _x: i32, _y: i32) -> Rgb565 {
        encoded
    }
}

/// Luminance of linear light, sRGB encoded to 8 bits.
#[cfg(feature = "gray8")]
impl DisplayColor for Gray8 {
    const LEVELS: u16 = 255;
    type Encoded = Gray8;
    #[inline]
    fn encode(c: LinearRgb16) -> Gray8 {
        Gray8::new(srgb8(c.luma()))
    }
    #[inline]
    fn at(encoded: Gray8, _x: i32, _y: i32) -> Gray8 {
        encoded
    }
}

/// Ordered (8x8 Bayer) dithering of linear luminance: over an 8x8 block the fraction of lit pixels is the
/// luminance to within 1/64, so a monochrome OLED emits the right amount of light on average. The pattern
/// is fixed to display coordinates, so it does not crawl when a region is redrawn.
#[cfg(feature = "mono")]
impl DisplayColor for BinaryColor {
    const LEVELS: u16 = 64;
    type Encoded = u16;
    #[inline]
    fn encode(c: LinearRgb16) -> u16 {
        c.luma()
    }
    #[inline]
    fn at(luma: u16, x: i32, y: i32) -> BinaryColor {
        let t = BAYER8[(y & 7) as usize][(x & 7) as usize] as u32;
        // Threshold at the centre of the matrix cell: (t + 1/2) / 64 of full scale.
        let threshold = (2 * t + 1) * 512;
        BinaryColor::from(luma as u32 > threshold)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The host's reference: IEC 61966-2-1 in f64, rounded to nearest.
    fn srgb8_reference(linear: f64) -> u8 {
        let v = linear.clamp(0.0, 1.0);
        let e = if v <= 0.003_130_8 {
            v * 12.92
        } else {
            1.055 * v.powf(1.0 / 2.4) - 0.055
        };
        (e * 255.0 + 0.5) as u8
    }

    #[test]
    fn srgb_table_matches_formula_for_every_input() {
        for l in 0..=u16::MAX {
            assert_eq!(srgb8(l), srgb8_reference(l as f64 / 65535.0), "linear {l}");
        }
    }

    #[test]
    fn quantisation_clamps_and_rounds() {
        let q = |v: f32| LinearRgb16::from_rgb(Rgb::splat(v)).r;
        assert_eq!(q(f32::NAN), 0);
        assert_eq!(q(-0.0), 0);
        assert_eq!(q(f32::INFINITY), 65535);
        assert_eq!(q(1.0), 65535);
        assert_eq!(q(1.0 / 65535.0), 1);
        assert_eq!(q(0.49 / 65535.0), 0);
        assert_eq!(LinearRgb16::from_rgb(Rgb::splat(0.25f64)).g, 16384);
    }

    #[test]
    fn luma_keeps_white_and_black() {
        let w = LinearRgb16 {
            r: 65535,
            g: 65535,
            b: 65535,
        };
        assert_eq!(w.luma(), 65535);
        assert_eq!(LinearRgb16::default().luma(), 0);
        let g = LinearRgb16 {
            r: 0,
            g: 65535,
            b: 0,
        };
        assert_eq!(g.luma(), 46870); // 0.7152 of full scale
    }

    #[cfg(feature = "mono")]
    #[test]
    fn dither_lights_the_right_fraction() {
        for level in 0..=64u32 {
            let luma = (level * 65535 / 64) as u16;
            let mut on = 0;
            for y in 0..8 {
                for x in 0..8 {
                    on += BinaryColor::at(luma, x, y).is_on() as u32;
                }
            }
            assert_eq!(on, level, "luma {luma}");
        }
        // The pattern is tied to display coordinates, negative ones included.
        assert_eq!(
            BinaryColor::at(30000, -8, -16),
            BinaryColor::at(30000, 0, 0)
        );
    }

    /// The depth tables give, for every linear value, the channels of the sRGB code converted by
    /// embedded-graphics (channels are independent, so this covers every colour).
    #[cfg(feature = "rgb565")]
    #[test]
    fn rgb565_tables_equal_the_srgb_code_converted() {
        use embedded_graphics_core::pixelcolor::RgbColor;
        for l in 0..=u16::MAX {
            let want: Rgb565 = Rgb888::new(srgb8(l), srgb8(l), srgb8(l)).into();
            let got = Rgb565::encode(LinearRgb16 { r: l, g: l, b: l });
            assert_eq!(
                (got.r(), got.g(), got.b()),
                (want.r(), want.g(), want.b()),
                "linear {l}"
            );
        }
    }

    /// Each bucket start counts the thresholds at or below the bucket's first value, and the next
    /// threshold is the only one that can lie inside the bucket.
    #[cfg(feature = "rgb565")]
    #[test]
    fn rgb565_buckets_hold_at_most_one_threshold() {
        fn check<const N: usize, const M: usize, const B: usize>(
            t: &[u16; N],
            next: &[u32; M],
            starts: &[u8; B],
        ) {
            let width = (1u32 << 16) / B as u32;
            assert_eq!(&next[..N], &t.map(u32::from)[..]);
            assert_eq!(next[N], 65536);
            for b in 0..B as u32 {
                let (first, end) = (b * width, (b + 1) * width);
                let inside = t
                    .iter()
                    .filter(|&&x| first < x as u32 && (x as u32) < end)
                    .count();
                assert!(inside <= 1, "bucket {b}: {inside}");
                assert_eq!(
                    starts[b as usize] as usize,
                    t.partition_point(|&x| x as u32 <= first)
                );
            }
        }
        check(&RGB565_THRESHOLDS_5, &RGB565_NEXT_5, &RGB565_STARTS_5);
        check(&RGB565_THRESHOLDS_6, &RGB565_NEXT_6, &RGB565_STARTS_6);
    }

    #[cfg(feature = "rgb565")]
    #[test]
    fn rgb565_rounds_the_srgb_code() {
        use embedded_graphics_core::pixelcolor::RgbColor;
        let c = Rgb565::encode(LinearRgb16 {
            r: 65535,
            g: 0,
            b: 10,
        });
        assert_eq!((c.r(), c.g(), c.b()), (31, 0, 0));
        let c = Rgb565::encode(LinearRgb16 {
            r: 65535,
            g: 65535,
            b: 65535,
        });
        assert_eq!((c.r(), c.g(), c.b()), (31, 63, 31));
    }
}
