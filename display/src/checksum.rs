//! A display that keeps nothing but a hash of the pixels it is sent.

use core::marker::PhantomData;

use embedded_graphics_core::draw_target::DrawTarget;
use embedded_graphics_core::geometry::{OriginDimensions, Size};
use embedded_graphics_core::pixelcolor::raw::RawData;
use embedded_graphics_core::pixelcolor::PixelColor;
use embedded_graphics_core::primitives::Rectangle;
use embedded_graphics_core::Pixel;
use snell_core::{PixelSink, Real, Rgb};

/// 32-bit FNV-1a (Fowler, Noll, Vo): tiny, fast on a Cortex-M0, and plenty to tell two images apart.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Fnv1a(u32);

impl Default for Fnv1a {
    fn default() -> Self {
        Self::new()
    }
}

impl Fnv1a {
    /// The hash of nothing (the FNV offset basis).
    pub const fn new() -> Self {
        Self(0x811c_9dc5)
    }

    /// Adds bytes.
    ///
    /// # Examples
    /// ```
    /// let mut h = snell_display::Fnv1a::new();
    /// h.write(b"a");
    /// assert_eq!(h.finish(), 0xe40c_292c);
    /// ```
    #[inline]
    pub fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ b as u32).wrapping_mul(0x0100_0193);
        }
    }

    /// Adds a 32-bit word in one step, `(h ^ w) * prime`: the FNV-1a step applied to the whole word
    /// (not FNV-1a of its four bytes). Each step is a bijection of the state for a given word, so two
    /// sequences that differ in one word always hash differently.
    ///
    /// # Examples
    /// ```
    /// let (mut a, mut b) = (snell_display::Fnv1a::new(), snell_display::Fnv1a::new());
    /// a.write_u32(1);
    /// b.write_u32(2);
    /// assert_ne!(a.finish(), b.finish());
    /// ```
    #[inline]
    pub fn write_u32(&mut self, w: u32) {
        self.0 = (self.0 ^ w).wrapping_mul(0x0100_0193);
    }

    /// The hash so far.
    pub const fn finish(&self) -> u32 {
        self.0
    }
}

/// A `width x height` display of colour `C` that hashes the raw value of each pixel (its
/// `ceil(bits / 8)` low bytes, little-endian) in the order it arrives. Pixels must arrive in row-major
/// order, each once, as [`crate::Order::Rows`] and [`Renderer::render`](snell_core::Renderer::render) send
/// them; any other pixel is counted in [`ChecksumDisplay::out_of_order`] and makes the checksum
/// meaningless.
#[derive(Clone, Copy, Debug)]
pub struct ChecksumDisplay<C> {
    size: Size,
    hash: Fnv1a,
    next: u64,
    out_of_order: u64,
    color: PhantomData<C>,
}

impl<C> ChecksumDisplay<C> {
    /// An empty display of the given size.
    pub const fn new(size: Size) -> Self {
        Self {
            size,
            hash: Fnv1a::new(),
            next: 0,
            out_of_order: 0,
            color: PhantomData,
        }
    }

    /// The hash of the pixels received so far.
    pub fn checksum(&self) -> u32 {
        self.hash.finish()
    }

    /// Pixels received in order.
    pub fn pixels(&self) -> u64 {
        self.next
    }

    /// Pixels that were not the next in row-major order, or lay outside the display.
    pub fn out_of_order(&self) -> u64 {
        self.out_of_order
    }

    /// True when every pixel arrived once, in order.
    pub fn is_complete(&self) -> bool {
        self.out_of_order == 0 && self.next == self.size.width as u64 * self.size.height as u64
    }
}

impl<C> ChecksumDisplay<C>
where
    C: PixelColor + Into<<C as PixelColor>::Raw>,
    <C::Raw as RawData>::Storage: Into<u32>,
{
    #[inline]
    fn take(&mut self, x: i32, y: i32, color: C) {
        let w = self.size.width as u64;
        let in_order = x >= 0 && y >= 0 && (x as u64) < w && y as u64 * w + x as u64 == self.next;
        if !in_order {
            self.out_of_order += 1;
            return;
        }
        self.next += 1;
        self.hash_color(color);
    }

    #[inline(always)]
    fn hash_color(&mut self, color: C) {
        let raw: u32 = Into::<C::Raw>::into(color).into_inner().into();
        let bytes = C::Raw::BITS_PER_PIXEL.div_ceil(8);
        self.hash.write(&raw.to_le_bytes()[..bytes]);
    }
}

impl<C> OriginDimensions for ChecksumDisplay<C> {
    fn size(&self) -> Size {
        self.size
    }
}

impl<C> DrawTarget for ChecksumDisplay<C>
where
    C: PixelColor + Into<<C as PixelColor>::Raw>,
    <C::Raw as RawData>::Storage: Into<u32>,
{
    type Color = C;
    type Error = core::convert::Infallible;

    fn draw_iter<I>(&mut self, pixels: I) -> Result<(), Self::Error>
    where
        I: IntoIterator<Item = Pixel<C>>,
    {
        for Pixel(p, c) in pixels {
            self.take(p.x, p.y, c);
        }
        Ok(())
    }

    fn fill_contiguous<I>(&mut self, area: &Rectangle, colors: I) -> Result<(), Self::Error>
    where
        I: IntoIterator<Item = C>,
    {
        // Row by row, as `take` per pixel would see them, without a division per pixel: a row that lies
        // on the display and starts at the next pixel expected is taken whole, in order.
        let (x0, w) = (area.top_left.x, area.size.width);
        if w == 0 {
            // No pixel, however many rows.
            return Ok(());
        }
        let mut colors = colors.into_iter();
        for dy in 0..area.size.height {
            let y = area.top_left.y.wrapping_add(dy as i32);
            let in_order = x0 >= 0
                && y >= 0
                && x0 as u64 + w as u64 <= self.size.width as u64
                && y as u64 * self.size.width as u64 + x0 as u64 == self.next;
            for dx in 0..w {
                let Some(c) = colors.next() else {
                    return Ok(());
                };
                if in_order {
                    self.next += 1;
                    self.hash_color(c);
                } else {
                    self.take(x0.wrapping_add(dx as i32), y, c);
                }
            }
        }
        Ok(())
    }
}

/// A [`PixelSink`] that hashes the linear radiance of every pixel, bit for bit (each channel's own bit
/// pattern, [`Real::to_bit_pattern`], as 32-bit words by [`Fnv1a::write_u32`]: one for `f32` and fixed
/// point, the low then the high word for `f64`; in the order the spans arrive), then passes the span on
/// to `inner`. Two renders of one numeric type with
/// the same hash computed the same numbers, whatever the target.
#[derive(Debug)]
pub struct RadianceChecksum<S> {
    inner: S,
    hash: Fnv1a,
}

impl<S> RadianceChecksum<S> {
    /// Wraps a sink.
    pub const fn new(inner: S) -> Self {
        Self {
            inner,
            hash: Fnv1a::new(),
        }
    }

    /// The hash of the radiance received so far.
    pub fn checksum(&self) -> u32 {
        self.hash.finish()
    }

    /// The wrapped sink.
    pub fn into_inner(self) -> S {
        self.inner
    }
}

impl<R: Real, S: PixelSink<R>> PixelSink<R> for RadianceChecksum<S> {
    type Error = S::Error;

    fn write_span(&mut self, x0: u32, y: u32, pixels: &[Rgb<R>]) -> Result<(), S::Error> {
        let wide = core::mem::size_of::<R>() > 4;
        for p in pixels {
            for v in [p.r, p.g, p.b] {
                let bits = v.to_bit_pattern();
                self.hash.write_u32(bits as u32);
                if wide {
                    self.hash.write_u32((bits >> 32) as u32);
                }
            }
        }
        self.inner.write_span(x0, y, pixels)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use embedded_graphics_core::geometry::Point;
    use embedded_graphics_core::pixelcolor::{Rgb565, Rgb888};

    #[test]
    fn hashes_raw_bytes_in_order() {
        let mut d = ChecksumDisplay::<Rgb565>::new(Size::new(2, 1));
        let area = Rectangle::new(Point::zero(), Size::new(2, 1));
        d.fill_contiguous(&area, [Rgb565::new(31, 0, 0), Rgb565::new(0, 0, 1)])
            .unwrap();
        let mut h = Fnv1a::new();
        h.write(&[0x00, 0xf8, 0x01, 0x00]);
        assert_eq!(d.checksum(), h.finish());
        assert!(d.is_complete());
    }

    /// A sink that keeps nothing.
    struct Discard;
    impl<R> PixelSink<R> for Discard {
        type Error = ();
        fn write_span(&mut self, _: u32, _: u32, _: &[Rgb<R>]) -> Result<(), ()> {
            Ok(())
        }
    }

    /// Each channel's own bit pattern, little-endian: 4 bytes in `f32` and fixed point, 8 in `f64`.
    #[test]
    fn radiance_hashes_each_types_own_bits() {
        fn hash<R: Real>(c: Rgb<R>) -> u32 {
            let mut sink = RadianceChecksum::new(Discard);
            sink.write_span(0, 0, &[c]).unwrap();
            sink.checksum()
        }
        let mut want = Fnv1a::new();
        for v in [0.25f32, 1.0, 3.5] {
            want.write_u32(v.to_bits());
        }
        assert_eq!(hash(Rgb::new(0.25f32, 1.0, 3.5)), want.finish());
        let mut want = Fnv1a::new();
        for v in [0.25f64, 1.0, 3.5] {
            want.write_u32(v.to_bits() as u32);
            want.write_u32((v.to_bits() >> 32) as u32);
        }
        assert_eq!(hash(Rgb::new(0.25f64, 1.0, 3.5)), want.finish());
        let c = Rgb::new(
            snell_core::Fixed::from_f64(0.25),
            snell_core::Fixed::ONE,
            snell_core::Fixed::from_bits(-1),
        );
        let mut want = Fnv1a::new();
        for bits in [0x4000i32, 0x1_0000, -1] {
            want.write_u32(bits as u32);
        }
        assert_eq!(hash(c), want.finish());
        // One bit apart, two hashes.
        assert_ne!(
            hash(Rgb::new(0.25f32, 1.0, 3.5)),
            hash(Rgb::new(0.25f32.next_up(), 1.0, 3.5))
        );
    }

    #[test]
    fn filling_an_area_takes_its_pixels_as_one_by_one() {
        // Areas on and off a 7x5 display, in and out of order, with fewer colours than pixels too:
        // `fill_contiguous` (whole rows at a time) must count and hash as `draw_iter` does per pixel.
        let mut state = 0x2545_f491_u32;
        let mut next = |n: u32| {
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            state % n
        };
        for case in 0..500 {
            let mut whole = ChecksumDisplay::<Rgb565>::new(Size::new(7, 5));
            let mut single = whole;
            for _ in 0..4 {
                let area = Rectangle::new(
                    Point::new(next(10) as i32 - 2, next(8) as i32 - 2),
                    Size::new(next(9), next(4)),
                );
                let n = (area.size.width * area.size.height + 2) as usize;
                let short = next(3) == 0;
                let colors: std::vec::Vec<Rgb565> = (0..n)
                    .map(|_| Rgb565::new(next(32) as u8, next(64) as u8, next(32) as u8))
                    .take(if short { n / 2 } else { n })
                    .collect();
                whole
                    .fill_contiguous(&area, colors.iter().copied())
                    .unwrap();
                let (x0, y0, w) = (area.top_left.x, area.top_left.y, area.size.width);
                let points = (0..area.size.height).flat_map(|dy| {
                    (0..w).map(move |dx| Point::new(x0 + dx as i32, y0 + dy as i32))
                });
                let pixels = points.zip(colors.iter().copied()).map(|(p, c)| Pixel(p, c));
                single.draw_iter(pixels).unwrap();
                assert_eq!(
                    (whole.checksum(), whole.pixels(), whole.out_of_order()),
                    (single.checksum(), single.pixels(), single.out_of_order()),
                    "case {case}: {area:?}"
                );
            }
        }
    }

    #[test]
    fn an_area_without_columns_takes_nothing_at_once() {
        // Four billion empty rows: nothing to hash, and no walk over the rows either.
        let mut d = ChecksumDisplay::<Rgb565>::new(Size::new(7, 5));
        let before = d.checksum();
        let area = Rectangle::new(Point::zero(), Size::new(0, u32::MAX));
        d.fill_contiguous(&area, core::iter::repeat(Rgb565::new(1, 2, 3)))
            .unwrap();
        assert_eq!((d.checksum(), d.pixels(), d.out_of_order()), (before, 0, 0));
    }

    #[test]
    fn counts_pixels_out_of_order() {
        let mut d = ChecksumDisplay::<Rgb888>::new(Size::new(2, 2));
        d.draw_iter([Pixel(Point::new(1, 0), Rgb888::new(1, 2, 3))])
            .unwrap();
        assert_eq!((d.pixels(), d.out_of_order()), (0, 1));
        assert!(!d.is_complete());
    }
}
