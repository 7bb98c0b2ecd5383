//! The host's side of the firmware determinism check: renders scenes exactly as Snell's firmware does
//! (`examples/firmware/common`: storage sized by `capacities`, solid textures included and no images,
//! the display's minimum contribution, a BVH above `FLAT_LIST_MAX` objects, one line buffer,
//! `RadianceChecksum` around a `DisplaySink` into a `ChecksumDisplay`) and prints the same report, up to
//! and including the statistics.
//!
//! Reads one job per line from standard input, `SCENE.snl WIDTHxHEIGHT DISPLAY NUMERIC [flat]`
//! (DISPLAY: rgb565 or rgb888; NUMERIC: f32, f64 or fixed), and prints one line per job:
//!
//! ```text
//! echo "examples/scenes/spheres.snl 32x18 rgb565 f32" | cargo run -p snell-display --example checksum
//! snell: scene=spheres numeric=f32 size=32x18 display=rgb565 checksum=0x... radiance=0x... stats=Stats { .. }
//! ```

use std::io::BufRead;
use std::path::Path;
use std::process::ExitCode;

use embedded_graphics::pixelcolor::{PixelColor, Rgb565, Rgb888};
use embedded_graphics::prelude::*;
use embedded_graphics_core::pixelcolor::raw::RawData;
use snell_core::{
    Bvh, BvhNode, Light, Material, Object, Real, Renderer, Rgb, Texture, TriangleUv, FLAT_LIST_MAX,
};
use snell_display::{for_display, ChecksumDisplay, DisplayColor, DisplaySink, RadianceChecksum};
use snell_dsl::{capacities, parse_scene, MaterialName, SceneBuffers};

fn report<R, C>(path: &Path, w: u32, h: u32, color: &str, bvh: bool) -> Result<String, String>
where
    R: Real,
    C: DisplayColor + Into<<C as PixelColor>::Raw>,
    <C::Raw as RawData>::Storage: Into<u32>,
{
    let src = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let caps = capacities(&src);
    let mut objects = vec![Object::<R>::default(); caps.objects];
    let mut materials = vec![Material::<R>::default(); caps.materials];
    let mut lights = vec![Light::<R>::default(); caps.lights];
    let mut names = vec![MaterialName::default(); caps.materials];
    let mut textures = vec![Texture::<R>::default(); caps.textures];
    let mut texture_names = vec![MaterialName::default(); caps.textures];
    let mut uvs = vec![TriangleUv::<R>::default(); caps.triangle_uvs];
    let buffers = SceneBuffers::new(&mut objects, &mut materials, &mut lights, &mut names)
        .with_textures(&mut textures, &mut texture_names, &mut uvs, &[]);
    let file = path.display().to_string();
    let parsed = parse_scene::<R>(&src, buffers).map_err(|e| e.report(&file, &src).to_string())?;
    let scene = for_display::<C, R>(&parsed.scene);
    let n = scene.objects.len();
    let (nn, ni) = snell_core::bvh::storage_for(n);
    let mut nodes = vec![BvhNode::<R>::default(); nn];
    let mut indices = vec![0u32; ni];
    let renderer: Renderer<'_, '_, R> = if bvh && n > FLAT_LIST_MAX {
        let bvh = Bvh::build(scene.objects, &mut nodes, &mut indices).map_err(|e| e.to_string())?;
        Renderer::with_bvh(&scene, bvh).map_err(|e| e.to_string())?
    } else {
        Renderer::new(&scene).map_err(|e| e.to_string())?
    };
    let mut line = vec![Rgb::<R>::BLACK; w as usize];
    let mut display = ChecksumDisplay::<C>::new(Size::new(w, h));
    let mut sink = RadianceChecksum::new(DisplaySink::new(&mut display));
    let stats = renderer
        .render(w, h, &mut line, &mut sink)
        .map_err(|e| format!("{e:?}"))?;
    let radiance = sink.checksum();
    if !display.is_complete() {
        return Err(format!(
            "{file}: the display did not get every pixel in order"
        ));
    }
    let name = path.file_stem().unwrap_or_default().to_string_lossy();
    Ok(format!(
        "snell: scene={name} numeric={} size={w}x{h} display={color} checksum=0x{:08x} \
         radiance=0x{radiance:08x} stats={stats:?}",
        R::NAME,
        display.checksum(),
    ))
}

fn job(line: &str) -> Result<String, String> {
    let words: Vec<&str> = line.split_whitespace().collect();
    let [path, size, color, numeric, rest @ ..] = words.as_slice() else {
        return Err(format!(
            "expected SCENE WxH DISPLAY NUMERIC [flat], found '{line}'"
        ));
    };
    let (w, h) = size
        .split_once('x')
        .and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?)))
        .ok_or_else(|| format!("bad size '{size}'"))?;
    let bvh = rest != ["flat"];
    let path = Path::new(path);
    match (*color, *numeric) {
        ("rgb565", "f32") => report::<f32, Rgb565>(path, w, h, color, bvh),
        ("rgb565", "f64") => report::<f64, Rgb565>(path, w, h, color, bvh),
        ("rgb888", "f32") => report::<f32, Rgb888>(path, w, h, color, bvh),
        ("rgb888", "f64") => report::<f64, Rgb888>(path, w, h, color, bvh),
        ("rgb565", "fixed") => report::<snell_core::Fixed, Rgb565>(path, w, h, color, bvh),
        ("rgb888", "fixed") => report::<snell_core::Fixed, Rgb888>(path, w, h, color, bvh),
        _ => Err(format!("unknown display or numeric type in '{line}'")),
    }
}

fn main() -> ExitCode {
    let mut ok = true;
    for line in std::io::stdin().lock().lines() {
        let line = line.expect("standard input");
        if line.trim().is_empty() {
            continue;
        }
        match job(&line) {
            Ok(r) => println!("{r}"),
            Err(e) => {
                eprintln!("checksum: error: {e}");
                ok = false;
            }
        }
    }
    if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
