//! Image files for textures: PNG (or any format `image` reads) to the raw texels the core borrows
//! ([`snell_core::Image`]), for the host's own renders and, written to a file, for firmware to
//! `include_bytes!`.

use std::path::Path;

use snell_core::TexelFormat;

use crate::load::CliError;

/// Decoded texels, owned: `width * height` texels of `format`, rows from the top.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Texels {
    /// Width in texels.
    pub width: u16,
    /// Height in texels.
    pub height: u16,
    /// The layout of `bytes`.
    pub format: TexelFormat,
    /// The texel data.
    pub bytes: Vec<u8>,
}

impl Texels {
    /// The texels as the core's borrowed image.
    pub fn image(&self) -> snell_core::Image<'_> {
        // The constructor's checks hold by construction (see `convert`).
        snell_core::Image::new(&self.bytes, self.width, self.height, self.format)
            .expect("texels are width x height x bytes per texel")
    }
}

/// Packs 8-bit RGB into RGB565 (red in the top 5 bits), rounding each channel to nearest.
pub fn rgb565(r: u8, g: u8, b: u8) -> u16 {
    let q = |c: u8, bits: u32| -> u16 {
        let max = (1u32 << bits) - 1;
        ((c as u32 * max + 127) / 255) as u16
    };
    (q(r, 5) << 11) | (q(g, 6) << 5) | q(b, 5)
}

/// Converts decoded 8-bit RGB rows to `format`.
///
/// # Errors
/// A [`CliError`] when a side is 0 or above 65535, or `rgb` is not `width * height * 3` bytes.
pub fn convert(
    rgb: &[u8],
    width: u32,
    height: u32,
    format: TexelFormat,
) -> Result<Texels, CliError> {
    if width == 0 || height == 0 || width > u16::MAX as u32 || height > u16::MAX as u32 {
        return Err(CliError::new(format!(
            "image is {width}x{height}: texture sides must be 1 to 65535 texels"
        )));
    }
    if rgb.len() != width as usize * height as usize * 3 {
        return Err(CliError::new("image data does not match its size"));
    }
    let bytes = match format {
        TexelFormat::Rgb888 => rgb.to_vec(),
        TexelFormat::Rgb565Le | TexelFormat::Rgb565Be => rgb
            .chunks_exact(3)
            .flat_map(|p| {
                let v = rgb565(p[0], p[1], p[2]);
                if format == TexelFormat::Rgb565Le {
                    v.to_le_bytes()
                } else {
                    v.to_be_bytes()
                }
            })
            .collect(),
    };
    Ok(Texels {
        width: width as u16,
        height: height as u16,
        format,
        bytes,
    })
}

/// Reads an image file (PNG, or any format the `image` crate was built with) into texels of `format`.
///
/// # Errors
/// A [`CliError`] naming the file: unreadable, not an image, or too large.
pub fn load(path: &Path, format: TexelFormat) -> Result<Texels, CliError> {
    load_or_why(path, format)
        .map_err(|why| CliError::new(format!("{}: error: {why}", path.display())))
}

/// [`load`], failing with the reason alone (`cannot read image: ...`, or why the texels cannot hold it),
/// for a caller that says where the file was named.
pub fn load_or_why(path: &Path, format: TexelFormat) -> Result<Texels, String> {
    let img = image::open(path).map_err(|e| format!("cannot read image: {e}"))?;
    let rgb = img.to_rgb8();
    convert(rgb.as_raw(), rgb.width(), rgb.height(), format).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn packs_rgb565() {
        assert_eq!(rgb565(255, 0, 0), 0xF800);
        assert_eq!(rgb565(0, 255, 0), 0x07E0);
        assert_eq!(rgb565(0, 0, 255), 0x001F);
        assert_eq!(rgb565(255, 255, 255), 0xFFFF);
        assert_eq!(rgb565(0, 0, 0), 0);
        // Round trip through the core's widening is within half a step of 5 or 6 bits.
        for c in 0..=255u8 {
            let v = rgb565(c, c, c);
            let bytes = v.to_le_bytes();
            let img = snell_core::Image::new(&bytes, 1, 1, TexelFormat::Rgb565Le).unwrap();
            let [r, g, b] = img.texel(0, 0);
            assert!((r as i32 - c as i32).abs() <= 4, "{c} -> {r}");
            assert!((g as i32 - c as i32).abs() <= 2, "{c} -> {g}");
            assert!((b as i32 - c as i32).abs() <= 4, "{c} -> {b}");
        }
    }

    #[test]
    fn converts_and_checks_sizes() {
        let rgb = [255u8, 0, 0, 0, 0, 255];
        let t = convert(&rgb, 2, 1, TexelFormat::Rgb565Be).unwrap();
        assert_eq!(t.bytes, [0xF8, 0x00, 0x00, 0x1F]);
        assert_eq!(t.image().texel(1, 0), [0, 0, 255]);
        let t = convert(&rgb, 2, 1, TexelFormat::Rgb888).unwrap();
        assert_eq!(t.bytes, rgb);
        assert!(convert(&rgb, 3, 1, TexelFormat::Rgb888).is_err());
        assert!(convert(&[], 0, 0, TexelFormat::Rgb888).is_err());
    }
}
