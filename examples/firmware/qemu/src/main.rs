//! Snell on an emulated Cortex-M part. Each scene below is embedded as text, parsed on the device with the
//! no_std parser into a static arena, rendered row by row through `snell-display` into a checksum
//! display, and reported over semihosting with its checksums, statistics, instruction counts, peak stack
//! and arena use. Exits with the semihosting exit code: 0 when every scene rendered. A fault (a stack
//! overflow among them: the stack lies below the statics, see `memory-*.x` and `fault.rs`) is reported
//! and exits with 1.
//!
//! `cargo run --release --target thumbv6m-none-eabi` (QEMU micro:bit, Cortex-M0) or
//! `--target thumbv7em-none-eabihf` (QEMU MPS2 AN386, Cortex-M4F); see docs/embedded.md.
#![no_std]
#![no_main]

use core::fmt::Write;
use core::mem::MaybeUninit;

// Links cortex-m's critical-section implementation.
use cortex_m as _;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::{debug, hio};
use embedded_graphics_core::pixelcolor::Rgb565;
use snell_core::Real;
use snell_firmware::{icount, render_scene, stack, Arena, RunError, SceneSpec};

mod fault;

/// The scenes, as in `examples/scenes/`; each machine renders some of them.
#[allow(dead_code)]
mod scenes {
    pub const SPHERES: &str = include_str!("../../../scenes/spheres.snl");
    pub const MIRROR_LIGHTS: &str = include_str!("../../../scenes/mirror-lights.snl");
    pub const PRISM: &str = include_str!("../../../scenes/prism.snl");
    pub const ABSORPTION: &str = include_str!("../../../scenes/absorption.snl");
    pub const GLASS_OF_WATER: &str = include_str!("../../../scenes/glass-of-water.snl");
    pub const BUSINESS_CARD: &str = include_str!("../../../scenes/peers/business-card.snl");
}

/// The replica of Heckbert's business card ray tracer (five objects, a checkered floor, two bounces), at
/// the peer's 320x240: the instructions per pixel to set against the peer's (docs/embedded.md, "Business
/// card against its peer"). Both parts render it, in f32 and fixed point.
const BUSINESS_CARD: SceneSpec = SceneSpec {
    name: "business-card",
    text: scenes::BUSINESS_CARD,
    width: 320,
    height: 240,
};

/// Scenes with a few objects: both parts render them at the same sizes, so their checksums agree across
/// the two targets and with the host. Small images, so that the Cortex-M0's soft float stays quick.
const SMALL_SCENES: &[SceneSpec] = &[
    SceneSpec {
        name: "mirror-lights",
        text: scenes::MIRROR_LIGHTS,
        width: 64,
        height: 36,
    },
    SceneSpec {
        name: "absorption",
        text: scenes::ABSORPTION,
        width: 64,
        height: 32,
    },
];

/// Scenes with a striped wall of 24 parallelograms (33 objects and a BVH: about 8.3 KiB of storage).
#[cfg(machine = "mps2_an386")]
const STRIPED_SCENES: &[SceneSpec] = &[
    SceneSpec {
        name: "spheres",
        text: scenes::SPHERES,
        width: 64,
        height: 36,
    },
    SceneSpec {
        name: "prism",
        text: scenes::PRISM,
        width: 64,
        height: 36,
    },
];

/// What runs on the micro:bit: 16 KiB of RAM, soft float.
#[cfg(machine = "microbit")]
mod machine {
    use snell_firmware::SceneSpec;

    pub const NAME: &str = "m0-microbit";
    /// Ray stack: the scenes go 10 bounces deep at most (`max_depth + 1` entries suffice).
    pub const RAYS: usize = 12;
    /// IOR stack: these scenes nest one medium at most.
    pub const MEDIA: usize = 4;
    /// Pixels traced per span: a quarter row, to leave the stack room.
    pub const SPAN: usize = 16;
    /// Static storage for one scene: the larger (mirror-lights, 9 objects and a BVH, 16-pixel span)
    /// needs 2844 bytes. The stack gets the rest of the 16 KiB and needs most of it: the scene parser
    /// peaks near 8 KiB in fixed point (rendering needs 4), which leaves no room for the striped scenes'
    /// 8.3 KiB of storage.
    pub const ARENA_BYTES: usize = 4 * 1024;
    pub const SCENES: &[SceneSpec] = super::SMALL_SCENES;
    /// Rendered in f32 and fixed point only.
    pub const LARGE_SCENES: &[SceneSpec] = &[super::BUSINESS_CARD];
}

/// What runs on the MPS2 AN386: a Cortex-M4F, linked for 256 KiB of RAM.
#[cfg(machine = "mps2_an386")]
mod machine {
    use super::scenes::*;
    use snell_firmware::SceneSpec;

    pub const NAME: &str = "m4f-mps2-an386";
    /// The host's stack sizes.
    pub const RAYS: usize = 16;
    pub const MEDIA: usize = 8;
    /// A whole row of the widest image (the business card's).
    pub const SPAN: usize = 320;
    /// Room for the striped scenes in f64 with a 240-pixel line (about 19 KiB) and more.
    pub const ARENA_BYTES: usize = 32 * 1024;
    /// Each rendered in every numeric type compiled in.
    pub const SCENES: &[SceneSpec] = &[
        super::SMALL_SCENES[0],
        super::SMALL_SCENES[1],
        super::STRIPED_SCENES[0],
        super::STRIPED_SCENES[1],
    ];
    /// Rendered in f32 and fixed point only (not f64): the glass of water at the size of a 240x240
    /// ST7789 panel, about 6 billion instructions, and the business card.
    pub const LARGE_SCENES: &[SceneSpec] = &[
        SceneSpec {
            name: "glass-of-water",
            text: GLASS_OF_WATER,
            width: 240,
            height: 240,
        },
        super::BUSINESS_CARD,
    ];
}

/// The scene storage: handed out once, to one [`Arena`] per scene. Not zeroed at start-up (`.uninit`);
/// the arena initialises what it hands out.
#[link_section = ".uninit.ARENA"]
static mut ARENA: [MaybeUninit<u8>; machine::ARENA_BYTES] =
    [MaybeUninit::uninit(); machine::ARENA_BYTES];

#[exception]
fn SysTick() {
    icount::on_systick();
}

/// Whether to render `scene` in `numeric`: all are, unless the semihosting command line names some with
/// `only=SCENE` and `numeric=TYPE` words (for profiling one render: docs/embedded.md).
fn wanted(scene: &str, numeric: &str) -> bool {
    let named = |key: &[u8], value: &str| {
        let any = fault::command_line_any(|w| w.starts_with(key));
        !any || fault::command_line_any(|w| {
            w.starts_with(key) && &w[key.len()..] == value.as_bytes()
        })
    };
    named(b"only=", scene) && named(b"numeric=", numeric)
}

/// `divide=N` on the semihosting command line: every image is rendered at a size N times smaller (the
/// same view, fewer pixels), for profiling under QEMU's slow logging; 1 without it.
fn divisor() -> u32 {
    let mut d = 1;
    fault::command_line_any(|w| {
        let n = w
            .strip_prefix(b"divide=")
            .and_then(|n| core::str::from_utf8(n).ok());
        if let Some(n) = n.and_then(|n| n.parse::<u32>().ok()) {
            d = n.max(1);
        }
        false
    });
    d
}

/// Renders one scene in numeric type `R`; true on success. Not inlined, so that the copies for each
/// numeric type do not share one large frame in `main`.
#[inline(never)]
fn run<R: Real>(spec: &SceneSpec, memory: &mut [MaybeUninit<u8>], out: &mut impl Write) -> bool {
    if !wanted(spec.name, R::NAME) {
        return true;
    }
    let divided;
    let spec = match divisor() {
        1 => spec,
        d => {
            divided = SceneSpec {
                width: (spec.width / d).max(1),
                height: (spec.height / d).max(1),
                ..*spec
            };
            &divided
        }
    };
    let mut arena = Arena::new(memory);
    let bvh = cfg!(feature = "bvh");
    let done = render_scene::<R, Rgb565, _, { machine::RAYS }, { machine::MEDIA }>(
        spec,
        &mut arena,
        bvh,
        machine::SPAN,
        out,
    );
    match done {
        Ok(()) => true,
        Err(e) => {
            let why = match e {
                RunError::ArenaFull(f) => {
                    let _ = writeln!(
                        out,
                        "snell: error: scene={} numeric={}: arena full ({} bytes needed, {} free)",
                        spec.name,
                        R::NAME,
                        f.needed,
                        f.free
                    );
                    return false;
                }
                RunError::Stack(used) => {
                    let _ = writeln!(
                        out,
                        "snell: error: scene={} numeric={}: stack overflow risk ({} of {} bytes used)",
                        spec.name,
                        R::NAME,
                        used,
                        stack::size()
                    );
                    return false;
                }
                RunError::Parse(line, column) => (line, column),
                RunError::Scene => (0, 0),
            };
            let _ = writeln!(
                out,
                "snell: error: scene={} numeric={}: does not parse or validate (line {}, column {})",
                spec.name,
                R::NAME,
                why.0,
                why.1
            );
            false
        }
    }
}

#[entry]
fn main() -> ! {
    let Ok(mut out) = hio::hstdout() else {
        debug::exit(debug::EXIT_FAILURE);
        halt();
    };
    let mut core = cortex_m::Peripherals::take().unwrap();
    fault::enable(&mut core.SCB, &mut core.MPU);
    icount::start(core.SYST);
    let ticks = icount::calibrate();
    // SAFETY: `main` runs once and nothing else names `ARENA`: this is its only reference.
    let memory: &'static mut [MaybeUninit<u8>] = unsafe { &mut *core::ptr::addr_of_mut!(ARENA) };
    let _ = writeln!(
        out,
        "snell: firmware={} calibration_ticks={} calibration_instructions={} arena_size={} stack_size={}",
        machine::NAME,
        ticks,
        icount::CALIBRATION_INSTRUCTIONS,
        memory.len(),
        stack::size(),
    );
    if fault::command_line_has("stack-overflow-test") {
        fault::overflow_on_purpose(memory, &mut out);
    }
    let mut failures = 0u32;
    for spec in machine::SCENES {
        // One line per numeric type compiled in.
        #[cfg(feature = "f32")]
        if !run::<f32>(spec, memory, &mut out) {
            failures += 1;
        }
        #[cfg(feature = "f64")]
        if !run::<f64>(spec, memory, &mut out) {
            failures += 1;
        }
        #[cfg(feature = "fixed")]
        if !run::<snell_core::Fixed>(spec, memory, &mut out) {
            failures += 1;
        }
    }
    for spec in machine::LARGE_SCENES {
        // Not in f64: the glass of water would take ten times the f32 instructions.
        let _ = spec;
        #[cfg(feature = "f32")]
        if !run::<f32>(spec, memory, &mut out) {
            failures += 1;
        }
        #[cfg(feature = "fixed")]
        if !run::<snell_core::Fixed>(spec, memory, &mut out) {
            failures += 1;
        }
    }
    let _ = writeln!(out, "snell: done failures={failures}");
    debug::exit(if failures == 0 {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    halt()
}

/// Waits for ever (QEMU has exited by then; a board without a debugger stops here).
fn halt() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    if let Ok(mut err) = hio::hstderr() {
        let _ = writeln!(err, "snell: panic: {info}");
    }
    debug::exit(debug::EXIT_FAILURE);
    halt()
}
