//! Arbitrary output variables: float images of depth, normals, object ids or unclamped radiance, written as
//! PFM or OpenEXR.

use std::io::{self, Write};
use std::path::Path;

use snell_core::{Real, Renderer, SceneError, Stats};

use crate::output::write_atomic;
use crate::render::{render_radiance, render_rows, FloatImage, RenderOptions};

/// Which quantity a float image holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aov {
    /// Linear radiance, unclamped (3 channels).
    Color,
    /// Distance from the eye along the unit primary ray to the first surface; `+inf` on a miss (1 channel).
    Depth,
    /// Unit geometric normal facing the ray; zero on a miss (3 channels).
    Normal,
    /// Index of the primitive hit, in file order (an NFF polygon's triangles share their polygon's index);
    /// `-1` on a miss (1 channel).
    Id,
}

impl Aov {
    /// Channels per pixel.
    pub fn channels(self) -> usize {
        match self {
            Aov::Color | Aov::Normal => 3,
            Aov::Depth | Aov::Id => 1,
        }
    }
}

/// Renders one AOV: colour sampled as the scene's antialiasing setting says ([`render_radiance`]), the
/// others of the primary ray through each pixel centre. `primitive_of` maps object indices to the file's primitive indices for [`Aov::Id`]
/// (empty: the same).
///
/// # Errors
/// [`SceneError`] when the camera cannot produce rays for this size.
pub fn render_aov<R: Real, const RAYS: usize, const MEDIA: usize>(
    renderer: &Renderer<'_, '_, R, RAYS, MEDIA>,
    width: u32,
    height: u32,
    aov: Aov,
    options: RenderOptions,
    primitive_of: &[u32],
) -> Result<(FloatImage, Stats), SceneError> {
    if aov == Aov::Color {
        return render_radiance(renderer, width, height, options);
    }
    let rays = renderer.camera_rays(width, height)?;
    Ok(render_rows(
        width,
        height,
        aov.channels(),
        options,
        |y, row, stats| {
            for x in 0..width {
                let ray = rays.ray(x, y);
                stats.primary_rays += 1;
                stats.pixels += 1;
                let hit = renderer.intersect(&ray, R::INFINITY);
                let px = &mut row[x as usize * aov.channels()..][..aov.channels()];
                match (aov, hit) {
                    (Aov::Depth, Some((h, _))) => px[0] = h.t.to_f32(),
                    (Aov::Depth, None) => px[0] = f32::INFINITY,
                    (Aov::Id, Some((_, id))) => {
                        px[0] = primitive_of.get(id).map_or(id as f32, |&p| p as f32)
                    }
                    (Aov::Id, None) => px[0] = -1.0,
                    (Aov::Normal, Some((h, _))) => {
                        let n = if h.n.dot(ray.d) > R::ZERO { -h.n } else { h.n };
                        px.copy_from_slice(&[n.x.to_f32(), n.y.to_f32(), n.z.to_f32()]);
                    }
                    (Aov::Normal, None) => px.fill(0.0),
                    (Aov::Color, _) => unreachable!("handled above"),
                }
            }
        },
    ))
}

/// Encodes a float image as PFM: `PF` (3 channels) or `Pf` (1), little-endian (scale `-1`), rows from the
/// bottom up as the format defines.
pub fn encode_pfm(img: &FloatImage) -> Vec<u8> {
    let tag = if img.channels == 3 { "PF" } else { "Pf" };
    let mut out = format!("{tag}\n{} {}\n-1.0\n", img.width, img.height).into_bytes();
    let row = img.width as usize * img.channels;
    for y in (0..img.height as usize).rev() {
        for v in &img.data[y * row..(y + 1) * row] {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    out
}

/// Writes a PFM atomically.
///
/// # Errors
/// The I/O error.
pub fn save_pfm(path: &Path, img: &FloatImage) -> io::Result<()> {
    let bytes = encode_pfm(img);
    write_atomic(path, |f| f.write_all(&bytes))
}

/// Writes an OpenEXR image (32-bit float RGB; a one-channel AOV is written to all three channels) atomically.
///
/// # Errors
/// The I/O or encoding error.
pub fn save_exr(path: &Path, img: &FloatImage) -> io::Result<()> {
    let rgb: Vec<f32> = if img.channels == 3 {
        img.data.clone()
    } else {
        img.data.iter().flat_map(|&v| [v, v, v]).collect()
    };
    let buf = image::Rgb32FImage::from_raw(img.width, img.height, rgb)
        .ok_or_else(|| io::Error::other("image buffer size mismatch"))?;
    write_atomic(path, |f| {
        let mut w = io::BufWriter::new(f);
        image::DynamicImage::ImageRgb32F(buf)
            .write_to(&mut w, image::ImageFormat::OpenExr)
            .map_err(io::Error::other)?;
        w.flush()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pfm_is_bottom_up_little_endian() {
        let img = FloatImage {
            width: 2,
            height: 2,
            channels: 1,
            data: vec![1.0, 2.0, 3.0, 4.0],
        };
        let b = encode_pfm(&img);
        let header = b"Pf\n2 2\n-1.0\n";
        assert_eq!(&b[..header.len()], header);
        let vals: Vec<f32> = b[header.len()..]
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        assert_eq!(vals, vec![3.0, 4.0, 1.0, 2.0]);
    }
}
