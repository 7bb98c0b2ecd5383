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
pub fn to_srgb8(linear: f32) -> u8 {
    // NaN, negative values and zero: code 0, as `srgb_encode` makes them; 1 and above: 255.
    if linear.is_nan() || linear <= 0.0 {
        return 0;
    }
    if linear >= 1.0 {
        return 255;
    }
    let (steps, starts) = srgb8_tables();
    let mut code = starts[(linear.to_bits() >> 16) as usize] as usize;
    while code < 255 && steps[code] <= linear {
        code += 1;
    }
    code as u8
}

/// [`to_srgb8`] by the transfer function itself.
fn to_srgb8_direct(linear: f32) -> u8 {
    (srgb_encode(linear) * 255.0 + 0.5) as u8
}

/// For each code `k` in 1..=255, the smallest linear value whose code is at least `k` (the code is a
/// non-decreasing function of the value; the tests check that the search agrees with the function);
/// and for each range of 2^16 bit patterns below 1, the code of its first value.
fn srgb8_tables() -> &'static ([f32; 255], Vec<u8>) {
    static TABLES: std::sync::OnceLock<([f32; 255], Vec<u8>)> = std::sync::OnceLock::new();
    TABLES.get_or_init(|| {
        let steps = srgb8_steps();
        let starts = (0..1f32.to_bits() >> 16)
            .map(|b| steps.partition_point(|&t| t <= f32::from_bits(b << 16)) as u8)
            .collect();
        (steps, starts)
    })
}

/// The steps of [`srgb8_tables`], by bisection.
fn srgb8_steps() -> [f32; 255] {
    let mut steps = [0f32; 255];
    for (k, step) in steps.iter_mut().enumerate() {
        let code = k as u8 + 1;
        // Bisection on the bit patterns of [0, 1], which are ordered like the values.
        let (mut lo, mut hi) = (0u32, 1f32.to_bits());
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if to_srgb8_direct(f32::from_bits(mid)) >= code {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
        *step = f32::from_bits(lo);
    }
    steps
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
    /// The image as 8-bit sRGB.
    pub fn to_srgb8(&self) -> image::RgbImage {
        let mut img = image::RgbImage::new(self.width, self.height);
        for (dst, src) in img.pixels_mut().zip(&self.pixels) {
            *dst = image::Rgb([to_srgb8(src[0]), to_srgb8(src[1]), to_srgb8(src[2])]);
        }
        img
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
        let steps = &srgb8_tables().0;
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
