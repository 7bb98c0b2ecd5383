//! # snell-firmware
//!
//! What Snell's firmware examples share:
//! - [`Arena`]: typed slices carved out of one static byte array, sized per firmware, so a scene is
//!   parsed into exactly the storage [`snell_dsl::capacities`] asks for (as the host does with `Vec`s);
//! - [`stack`]: painting the free stack and measuring its high-water mark;
//! - [`icount`]: instruction counts from SysTick under QEMU's `-icount`, calibrated in the guest;
//! - [`render_scene`]: parse, set up and render one scene through `snell-display` into a checksum display,
//!   and report checksums, statistics and budgets as one `key=value` line, the same line the host's
//!   `checksum` example prints for the same scene and numeric type.
#![no_std]
#![deny(missing_docs)]
// The unsafe code here is the firmware's own: reading and writing the free stack below the stack
// pointer, and handing out the static arena once. Each block says why it is sound.
#![deny(unsafe_op_in_unsafe_fn)]

pub mod arena;
pub mod icount;
pub mod stack;

pub use arena::{Arena, ArenaFull};

use core::fmt::Write;

use embedded_graphics_core::geometry::Size;
use snell_core::Scene;
#[cfg(feature = "bvh")]
use snell_core::{Bvh, BvhNode, FLAT_LIST_MAX};
use snell_core::{Light, Material, Object, Real, Renderer, Rgb};
use snell_display::{for_display, ChecksumDisplay, DisplayColor, DisplaySink, RadianceChecksum};
use snell_dsl::{capacities, parse_scene, MaterialName, ParsedScene, SceneBuffers};

/// A scene built into a firmware: its name, its source, and the image size to render.
#[derive(Clone, Copy, Debug)]
pub struct SceneSpec {
    /// Short name, as in `examples/scenes/NAME.snl`.
    pub name: &'static str,
    /// The scene's source text.
    pub text: &'static str,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
}

/// Why a scene could not be rendered on the device.
#[derive(Clone, Copy, Debug)]
pub enum RunError {
    /// The arena cannot hold the scene, its BVH or the line buffer.
    ArenaFull(ArenaFull),
    /// The parser refused the scene (line and column).
    Parse(u32, u32),
    /// The scene or the BVH failed validation.
    Scene,
    /// The stack came within [`STACK_MARGIN`] bytes of the static data (bytes used).
    Stack(usize),
}

impl From<ArenaFull> for RunError {
    fn from(e: ArenaFull) -> Self {
        RunError::ArenaFull(e)
    }
}

/// How the display's colour type is named in reports.
pub trait ColorName {
    /// `rgb565`, `rgb888`, ...
    const NAME: &'static str;
}

impl ColorName for embedded_graphics_core::pixelcolor::Rgb565 {
    const NAME: &'static str = "rgb565";
}

impl ColorName for embedded_graphics_core::pixelcolor::Rgb888 {
    const NAME: &'static str = "rgb888";
}

/// Parses `text` into storage taken from `arena`: exactly what [`capacities`] counts, as the host does
/// with `Vec`s (textures too, with the feature `textures`).
///
/// # Errors
/// [`RunError::ArenaFull`] or [`RunError::Parse`].
// Not inlined: the parser's deep frames then stack on top of the caller's, instead of adding to a frame
// that lives on through the render.
#[inline(never)]
pub fn parse_in<'m, R: Real>(
    text: &'static str,
    arena: &mut Arena<'m>,
) -> Result<ParsedScene<'m, R>, RunError> {
    let caps = capacities(text);
    let objects = arena.take::<Object<R>>(caps.objects)?;
    let materials = arena.take::<Material<R>>(caps.materials)?;
    let lights = arena.take::<Light<R>>(caps.lights)?;
    let names = arena.take::<MaterialName<'static>>(caps.materials)?;
    let buffers = SceneBuffers::new(objects, materials, lights, names);
    // Solid textures (a firmware lends no images) and triangles' uv, when the scene has any.
    #[cfg(feature = "textures")]
    let buffers = {
        let textures = arena.take::<snell_core::Texture<'m, R>>(caps.textures)?;
        let texture_names = arena.take::<MaterialName<'static>>(caps.textures)?;
        let uvs = arena.take::<snell_core::TriangleUv<R>>(caps.triangle_uvs)?;
        buffers.with_textures(textures, texture_names, uvs, &[])
    };
    parse_scene::<R>(text, buffers).map_err(|e| RunError::Parse(e.line as u32, e.column as u32))
}

/// A renderer for `scene`; with `use_bvh` and more than [`snell_core::FLAT_LIST_MAX`] objects, with a BVH built into
/// storage taken from `arena` (the host's policy). Without the feature `bvh` (snell-core's) there is no
/// BVH and `use_bvh` is ignored: every query walks the object list.
///
/// # Errors
/// [`RunError::ArenaFull`] or [`RunError::Scene`].
#[inline(never)]
pub fn renderer_in<'s, 'a, 'm: 's, R: Real, const RAYS: usize, const MEDIA: usize>(
    scene: &'s Scene<'a, R>,
    arena: &mut Arena<'m>,
    use_bvh: bool,
) -> Result<Renderer<'s, 'a, R, RAYS, MEDIA>, RunError> {
    let n = scene.objects.len();
    #[cfg(feature = "bvh")]
    if use_bvh && n > FLAT_LIST_MAX {
        let (nodes, indices) = snell_core::bvh::storage_for(n);
        let nodes = arena.take::<BvhNode<R>>(nodes)?;
        let indices = arena.take::<u32>(indices)?;
        let bvh = Bvh::build(scene.objects, nodes, indices).map_err(|_| RunError::Scene)?;
        return Renderer::with_bvh(scene, bvh).map_err(|_| RunError::Scene);
    }
    let _ = (n, arena, use_bvh);
    Renderer::new(scene).map_err(|_| RunError::Scene)
}

/// Free stack that must remain below the high-water mark: closer than this to the static data, and a
/// deeper path could overwrite it (the Cortex-M0 has no stack limit register), so the run fails.
pub const STACK_MARGIN: usize = 256;

/// Parses `spec` into `arena` with numeric type `R`, renders it row by row through `snell-display` into
/// a [`ChecksumDisplay`] of colour `C` (spans of `span` pixels, from the arena; rows are split into
/// spans when they are longer), with ray and IOR stacks of `RAYS` and `MEDIA` entries, and writes one
/// report line to `out`:
///
/// `snell: scene=.. numeric=.. size=WxH display=.. checksum=0x.. radiance=0x.. stats=Stats { .. }`
/// followed by the measurements (`parse_instructions`, `render_instructions`, `instructions_per_pixel`,
/// `stack`, `arena`). The part up to and including `stats` is what the host computes too.
///
/// With `use_bvh`, scenes above [`snell_core::FLAT_LIST_MAX`] objects get a BVH, as on the host. The host renders
/// with stacks of 16 rays and 8 media; smaller ones give the same pixels as long as they do not
/// overflow, which the statistics would show (and the determinism check catch).
///
/// # Errors
/// [`RunError`]; nothing is written then.
// Not inlined: the firmware's stack peak is then this function's frame and its callees', not a merged
// frame of every numeric type's copy (which overflowed the micro:bit's stack).
#[inline(never)]
pub fn render_scene<R, C, W, const RAYS: usize, const MEDIA: usize>(
    spec: &SceneSpec,
    arena: &mut Arena<'_>,
    use_bvh: bool,
    span: usize,
    out: &mut W,
) -> Result<(), RunError>
where
    R: Real,
    C: DisplayColor + ColorName + Into<<C as embedded_graphics_core::pixelcolor::PixelColor>::Raw>,
    <C::Raw as embedded_graphics_core::pixelcolor::raw::RawData>::Storage: Into<u32>,
    W: Write,
{
    stack::repaint();
    let t0 = icount::now();
    let parsed = parse_in::<R>(spec.text, arena)?;
    let t_parsed = icount::now();
    // Painting and scanning the stack are not counted: on the MPS2 they touch 224 KiB.
    let stack_parse = stack::high_water();
    stack::repaint();
    let t_setup = icount::now();
    let scene = for_display::<C, R>(&parsed.scene);
    let renderer = renderer_in::<R, RAYS, MEDIA>(&scene, arena, use_bvh)?;
    let line = arena.take::<Rgb<R>>(span.clamp(1, spec.width as usize))?;
    let t1 = icount::now();
    let stack_setup = stack::high_water();
    stack::repaint();
    let t_render = icount::now();

    let mut display = ChecksumDisplay::<C>::new(Size::new(spec.width, spec.height));
    let mut sink = RadianceChecksum::new(DisplaySink::new(&mut display));
    let stats = renderer
        .render(spec.width, spec.height, line, &mut sink)
        .map_err(|_| RunError::Scene)?;
    let t2 = icount::now();
    let radiance = sink.checksum();
    let stack_render = stack::high_water();
    let stack = stack_parse.max(stack_setup).max(stack_render);
    if stack + STACK_MARGIN > stack::size() {
        return Err(RunError::Stack(stack));
    }

    let pixels = stats.pixels.max(1);
    let setup = icount::instructions((t_parsed - t0) + (t1 - t_setup));
    let render = icount::instructions(t2 - t_render);
    // A display that saw pixels out of order makes the checksum meaningless: say so in the report.
    let complete = if display.is_complete() {
        ""
    } else {
        " INCOMPLETE"
    };
    let _ = writeln!(
        out,
        "snell: scene={} numeric={} size={}x{} display={} checksum=0x{:08x} radiance=0x{:08x} \
         stats={:?} setup_instructions={} render_instructions={} instructions_per_pixel={} \
         stack={} stack_parse={} stack_setup={} stack_render={} arena={}{}",
        spec.name,
        R::NAME,
        spec.width,
        spec.height,
        C::NAME,
        display.checksum(),
        radiance,
        stats,
        setup,
        render,
        render / pixels,
        stack,
        stack_parse,
        stack_setup,
        stack_render,
        arena.used(),
        complete,
    );
    Ok(())
}
