//! Turning linear radiance into files: the sRGB transfer, 8-bit quantisation, and atomic writes.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// The sRGB transfer function (IEC 61966-2-1) of a linear value, clamped to `[0, 1]` first.
pub fn srgb_encode(linear: f32) -> f32 {
    let v = if linear.is_nan() {
        0.0
    } else {
        linear.clamp(0.0, 1.0)
    };
    if v <= 0.003_130_8 {
        v * 12.92
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

/// The inverse of [`srgb_encode`].
pub fn srgb_decode(encoded: f32) -> f32 {
    let v = encoded.clamp(0.0, 1.0);
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// A linear value as an 8-bit sRGB code (round to nearest): [`srgb_encode`], scaled and rounded, found
/// without it from the linear values where the code steps up (computed once from it): a table gives the
/// code at the start of the value's range of 2^16 bit patterns, and the steps inside that range (at most
/// a few) are counted.
#[inline]
pub fn to_srgb8(linear: f32) -> u8 {
    srgb8_tables().code(linear)
}

/// [`to_srgb8`]'s tables.
struct Srgb8Tables {
    /// `steps[k - 1]`, for each code `k` in 1..=255, is the smallest linear value whose code is at least
    /// `k` (the code is a non-decreasing function of the value; the tests check that the search agrees
    /// with the function); `steps[255]` is infinite, so that every search ends by 255.
    steps: [f32; 256],
    /// For each range of 2^16 bit patterns below 1 (`0x3f80` of them), the code of its first value.
    starts: Box<[u8; STARTS]>,
}

/// The entries of [`Srgb8Tables::starts`]: a power of two, so that an index masked to it needs no
/// bounds check; those from `1f32.to_bits() >> 16` on are never read.
const STARTS: usize = 1 << 14;

impl Srgb8Tables {
    #[inline(always)]
    fn code(&self, linear: f32) -> u8 {
        let bits = linear.to_bits();
        // At or above the bits of 1.0: 1 to +inf give 255; +NaN, and every negative value and NaN (the
        // sign bit set), 0. Below them, zero and positive values under 1.
        if bits >= 1f32.to_bits() {
            return if bits <= f32::INFINITY.to_bits() {
                255
            } else {
                0
            };
        }
        let mut code = self.starts[(bits >> 16) as usize & (STARTS - 1)];
        while self.steps[usize::from(code)] <= linear {
            code += 1;
        }
        code
    }
}

/// [`to_srgb8`] by the transfer function itself.
fn to_srgb8_direct(linear: f32) -> u8 {
    (srgb_encode(linear) * 255.0 + 0.5) as u8
}

/// [`to_srgb8`]'s tables, computed on first use.
fn srgb8_tables() -> &'static Srgb8Tables {
    static TABLES: std::sync::OnceLock<Srgb8Tables> = std::sync::OnceLock::new();
    TABLES.get_or_init(|| {
        let found = srgb8_steps();
        let mut steps = [f32::INFINITY; 256];
        steps[..255].copy_from_slice(&found);
        let mut starts = Box::new([0u8; STARTS]);
        for (b, start) in starts
            .iter_mut()
            .enumerate()
            .take((1f32.to_bits() >> 16) as usize)
        {
            *start = found.partition_point(|&t| t <= f32::from_bits((b as u32) << 16)) as u8;
        }
        Srgb8Tables { steps, starts }
    })
}

/// The steps of [`srgb8_tables`]: for each code, the smallest bit pattern in `[0, 1]` whose code is at
/// least it (bit patterns of non-negative floats are ordered like their values), searched from the
/// inverse transfer's estimate, so that a few evaluations of [`srgb_encode`] find each (a bisection of
/// the whole range took 31 each, about 0.8 M instructions at every start).
fn srgb8_steps() -> [f32; 255] {
    let mut steps = [0f32; 255];
    for (k, step) in steps.iter_mut().enumerate() {
        *step = f32::from_bits(srgb8_step(k as u8 + 1));
    }
    steps
}

/// The smallest bit pattern `b` in `[0, 1f32.to_bits()]` with `to_srgb8_direct(f32::from_bits(b)) >=
/// code`, for `code >= 1` (0 has code 0 and 1.0 has 255, so it exists and is above 0): a bracket grown
/// from the estimate by doubling steps, then bisection inside it.
fn srgb8_step(code: u8) -> u32 {
    let one = 1f32.to_bits();
    let at_least = |bits: u32| to_srgb8_direct(f32::from_bits(bits)) >= code;
    let guess = srgb_decode((f32::from(code) - 0.5) / 255.0)
        .to_bits()
        .min(one);
    // The answer lies in lo..=hi, and `at_least(hi)`.
    let (mut lo, mut hi);
    let mut step = 1u32;
    if at_least(guess) {
        hi = guess;
        lo = guess.saturating_sub(step);
        while lo > 0 && at_least(lo) {
            hi = lo;
            step = step.saturating_mul(2);
            lo = lo.saturating_sub(step);
        }
    } else {
        lo = guess + 1;
        hi = guess.saturating_add(step).min(one);
        while !at_least(hi) {
            lo = hi + 1;
            step = step.saturating_mul(2);
            hi = hi.saturating_add(step).min(one);
        }
    }
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if at_least(mid) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    lo
}

/// Linear RGB pixels, row-major, top row first.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height` RGB triples.
    pub pixels: Vec<[f32; 3]>,
}

impl LinearImage {
    /// The image as 8-bit sRGB ([`to_srgb8`] of each channel), converted in bands on the current rayon
    /// pool (the global one, unless called inside another: `snell render` converts on the pool of its
    /// `--threads`).
    pub fn to_srgb8(&self) -> image::RgbImage {
        use rayon::prelude::*;
        let tables = srgb8_tables();
        // Sized by the dimensions, as `RgbImage::new` is, whatever the length of `pixels`.
        let mut bytes = vec![0u8; self.width as usize * self.height as usize * 3];
        const BAND: usize = 4096;
        bytes
            .par_chunks_mut(3 * BAND)
            .zip(self.pixels.par_chunks(BAND))
            .for_each(|(dst, src)| {
                for (d, s) in dst.chunks_exact_mut(3).zip(src) {
                    d[0] = tables.code(s[0]);
                    d[1] = tables.code(s[1]);
                    d[2] = tables.code(s[2]);
                }
            });
        image::RgbImage::from_raw(self.width, self.height, bytes)
            .expect("the buffer holds width x height pixels")
    }
}

/// Writes `bytes` to `path` atomically: into a temporary file beside it, then renamed over it. A failure
/// leaves no file behind (and an existing file untouched).
///
/// # Errors
/// The I/O error, with the path it concerned.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut fs::File) -> io::Result<()>,
) -> io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "output path names no file"))?;
    let tmp = dir.join(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        write(&mut f)?;
        f.flush()?;
        f.sync_all()?;
        drop(f);
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// Encodes an image as PNG into `path` atomically.
///
/// # Errors
/// The I/O or encoding error.
pub fn save_png(path: &Path, img: &image::RgbImage) -> io::Result<()> {
    write_atomic(path, |f| {
        let mut buf = io::BufWriter::new(f);
        img.write_to(&mut buf, image::ImageFormat::Png)
            .map_err(io::Error::other)?;
        buf.flush()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trip_and_ends() {
        assert_eq!(to_srgb8(0.0), 0);
        assert_eq!(to_srgb8(1.0), 255);
        assert_eq!(to_srgb8(7.0), 255);
        assert_eq!(to_srgb8(-1.0), 0);
        assert_eq!(to_srgb8(f32::NAN), 0);
        // 18% grey is about code 118 in sRGB.
        assert_eq!(to_srgb8(0.18), 118);
        for i in 0..=100 {
            let v = i as f32 / 100.0;
            assert!((srgb_decode(srgb_encode(v)) - v).abs() < 1e-5);
        }
    }

    /// The table search gives the code of the transfer function: on every 61st bit pattern of
    /// `[0, 1]` (17 million values), on the 2,000 patterns either side of each step, and on values
    /// outside `[0, 1]`, infinities and NaN.
    #[test]
    fn srgb8_steps_equal_a_bisection_of_the_whole_range() {
        for code in 1..=255u8 {
            let (mut lo, mut hi) = (0u32, 1f32.to_bits());
            while lo < hi {
                let mid = lo + (hi - lo) / 2;
                if to_srgb8_direct(f32::from_bits(mid)) >= code {
                    hi = mid;
                } else {
                    lo = mid + 1;
                }
            }
            assert_eq!(srgb8_step(code), lo, "code {code}");
        }
    }

    #[test]
    fn srgb8_by_table_is_the_transfer_function() {
        let one = 1f32.to_bits();
        let check = |v: f32| {
            assert_eq!(
                to_srgb8(v),
                to_srgb8_direct(v),
                "{v:e} (bits {:#x})",
                v.to_bits()
            );
        };
        for b in (0..=one).step_by(61) {
            check(f32::from_bits(b));
        }
        let steps = &srgb8_tables().steps[..255];
        for &t in steps {
            let b = t.to_bits();
            for d in b.saturating_sub(2000)..=(b + 2000).min(one) {
                check(f32::from_bits(d));
            }
        }
        for v in [
            -0.0,
            -1e-30,
            -1.0,
            1.0,
            1.000_001,
            7.0,
            f32::MAX,
            f32::INFINITY,
        ] {
            check(v);
        }
        check(f32::NEG_INFINITY);
        check(f32::NAN);
        // Every code is reached, and the steps climb.
        assert!(steps.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(to_srgb8(steps[0]), 1);
        assert_eq!(to_srgb8(steps[254]), 255);
    }

    #[test]
    fn image_conversion_is_each_pixels_code_in_place() {
        // More pixels than one band of the parallel conversion, each channel its own value.
        let (width, height) = (70u32, 65u32);
        let pixels: Vec<[f32; 3]> = (0..width * height)
            .map(|i| {
                let v = i as f32 / (width * height) as f32;
                [v, 1.0 - v, (v * 7.3).fract() * 1.2 - 0.1]
            })
            .collect();
        let img = LinearImage {
            width,
            height,
            pixels: pixels.clone(),
        }
        .to_srgb8();
        assert_eq!(img.dimensions(), (width, height));
        for (i, p) in pixels.iter().enumerate() {
            let (x, y) = (i as u32 % width, i as u32 / width);
            let want = [to_srgb8(p[0]), to_srgb8(p[1]), to_srgb8(p[2])];
            assert_eq!(img.get_pixel(x, y).0, want, "pixel ({x}, {y})");
        }
    }

    #[test]
    fn atomic_write_leaves_nothing_on_failure() {
        let dir = std::env::temp_dir().join(format!("snell-atomic-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let target = dir.join("x.bin");
        let err = write_atomic(&target, |_| Err(io::Error::other("boom")));
        assert!(err.is_err());
        assert!(!target.exists());
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 0);
        write_atomic(&target, |f| f.write_all(b"ok")).unwrap();
        assert_eq!(fs::read(&target).unwrap(), b"ok");
        fs::remove_dir_all(&dir).unwrap();
    }
}
