//! Faults, and the stack guard they make: with the stack below the static data (flip-link's layout, in
//! `memory-*.x`), a stack overflow writes below the start of RAM and faults instead of overwriting the
//! statics: on the Cortex-M0 because nothing is mapped there, on the Cortex-M4F because the MPU forbids
//! the 32 MiB below RAM. The fault's entry cannot use the stack it was taken on (its exception frame may not even
//! have been pushed), so it moves the stack pointer back to the top of the stack region before any Rust
//! code runs, reports over semihosting and exits with a failure: the run stops loudly, with the statics
//! as they were.
//!
//! `stack-overflow-test` on the semihosting command line (QEMU's `-semihosting-config ...,arg=...`) makes
//! the firmware overflow its stack on purpose, after filling the scene arena with a pattern that the
//! fault handler then checks: `scripts/embedded-check.sh` runs each machine's firmware so and expects
//! that report and a failing exit code.

use core::fmt::Write;
use core::mem::MaybeUninit;
use core::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use cortex_m_semihosting::{debug, hio, nr};

// The entry, for HardFault (the only fault the Cortex-M0 has) and, on the Cortex-M4F, for MemManage,
// BusFault and UsageFault too, which `enable` turns on so that a fault while pushing the exception frame
// is taken by the handler instead of escalating (a fault on HardFault's own frame locks the core up). It takes the stack pointer at the fault as the argument, loads the top of the stack region
// (`_stack_start`, where `main`'s frames were: they are not returned to) and calls `snell_fault`. No
// instruction before that call touches memory through the stack pointer.
core::arch::global_asm!(
    ".section .text.snell_fault_entry, \"ax\"",
    ".global HardFault",
    ".type HardFault, %function",
    ".thumb_func",
    "HardFault:",
    "mrs r0, MSP",
    "ldr r1, =_stack_start",
    "mov sp, r1",
    "bl snell_fault",
    ".ltorg",
);
#[cfg(machine = "mps2_an386")]
core::arch::global_asm!(
    ".global MemoryManagement",
    ".thumb_set MemoryManagement, HardFault",
    ".global BusFault",
    ".thumb_set BusFault, HardFault",
    ".global UsageFault",
    ".thumb_set UsageFault, HardFault",
);

extern "C" {
    static _stack_start: u32;
    static _stack_end: u32;
}

/// Set by [`overflow_on_purpose`]: the fault handler then checks the arena's pattern.
static TESTING: AtomicBool = AtomicBool::new(false);
/// Where the arena is (start, length), for the check.
static ARENA_START: AtomicUsize = AtomicUsize::new(0);
static ARENA_LEN: AtomicUsize = AtomicUsize::new(0);
const PATTERN: u8 = 0xA5;

/// The MPU's no-access window below RAM on the Cortex-M4F: 32 MiB ending at 0x20000000, where the stack
/// ends. The boundary alone is not enough there: QEMU's MPS2 (like some parts) has memory below RAM, and
/// an overflow would write into it unchecked (it did, 82 MiB deep, before this window).
#[cfg(machine = "mps2_an386")]
const GUARD_BASE: u32 = 0x1E00_0000;
#[cfg(machine = "mps2_an386")]
const GUARD_LOG2_SIZE: u32 = 25;

/// Arms the guard. On the Cortex-M4F: the MPU window below RAM (region 0, no access, never executable;
/// the default memory map everywhere else, and the MPU off in HardFault so that its handler always
/// runs), and the MemManage, BusFault and UsageFault handlers, so that a fault on pushing an exception
/// frame is taken by the handler instead of escalating to a HardFault that could not push one either. On
/// the Cortex-M0 (the nRF51 has no MPU) the RAM boundary is the guard and there is nothing to arm.
pub fn enable(scb: &mut cortex_m::peripheral::SCB, mpu: &mut cortex_m::peripheral::MPU) {
    #[cfg(machine = "mps2_an386")]
    {
        use cortex_m::peripheral::scb::Exception;
        // SAFETY: region 0 is set up while the MPU is off, then the MPU is enabled; the window covers
        // no memory the firmware uses (the stack ends where it ends).
        unsafe {
            mpu.ctrl.write(0);
            mpu.rnr.write(0);
            mpu.rbar.write(GUARD_BASE);
            // XN (bit 28), AP = 0b000: no access (bits 26:24), SIZE = log2(size) - 1 (bits 5:1), ENABLE.
            mpu.rasr.write(1 << 28 | (GUARD_LOG2_SIZE - 1) << 1 | 1);
            // PRIVDEFENA (bit 2): the default map elsewhere; HFNMIENA (bit 1) clear; ENABLE.
            mpu.ctrl.write(1 << 2 | 1);
        }
        cortex_m::asm::dsb();
        cortex_m::asm::isb();
        scb.enable(Exception::MemoryManagement);
        scb.enable(Exception::BusFault);
        scb.enable(Exception::UsageFault);
    }
    let _ = (scb, mpu);
}

/// True when `word` is one of the words of the semihosting command line.
pub fn command_line_has(word: &str) -> bool {
    command_line_any(|w| w == word.as_bytes())
}

/// True when one of the words of the semihosting command line satisfies `test`.
pub fn command_line_any(test: impl FnMut(&[u8]) -> bool) -> bool {
    let mut buf = [0u8; 128];
    // SYS_GET_CMDLINE: a block of the buffer's address and length; the host writes the command line
    // (NUL-terminated) and its length back.
    let mut block = [buf.as_mut_ptr() as usize, buf.len()];
    // SAFETY: the block and the buffer outlive the call, and the host writes only within the buffer.
    let failed =
        unsafe { cortex_m_semihosting::syscall1(nr::GET_CMDLINE, block.as_mut_ptr() as usize) };
    if failed != 0 {
        return false;
    }
    let line = &buf[..block[1].min(buf.len())];
    line.split(|&b| b == b' ' || b == 0).any(test)
}

/// Fills `arena` with a pattern and recurses until the stack overflows; the fault handler reports
/// whether the arena kept its pattern. Never returns.
pub fn overflow_on_purpose(arena: &'static mut [MaybeUninit<u8>], out: &mut impl Write) -> ! {
    for b in arena.iter_mut() {
        b.write(PATTERN);
    }
    ARENA_START.store(arena.as_ptr() as usize, Ordering::SeqCst);
    ARENA_LEN.store(arena.len(), Ordering::SeqCst);
    TESTING.store(true, Ordering::SeqCst);
    let _ = writeln!(
        out,
        "snell: stack-overflow-test: recursing until the stack overflows (stack {:#010x}..{:#010x})",
        bounds().0,
        bounds().1
    );
    let depth = recurse(0);
    // Not reached: the recursion has no end but the fault.
    let _ = writeln!(
        out,
        "snell: error: stack-overflow-test returned at depth {depth}"
    );
    debug::exit(debug::EXIT_FAILURE);
    super::halt()
}

/// 256 bytes of stack per call, with no way for the compiler to see that it never ends.
#[inline(never)]
fn recurse(depth: u32) -> u32 {
    let mut frame = [depth; 64];
    core::hint::black_box(&mut frame);
    if depth == core::hint::black_box(u32::MAX) {
        return frame[1];
    }
    recurse(depth + 1).wrapping_add(frame[2])
}

fn bounds() -> (usize, usize) {
    // Only the addresses of the linker symbols are taken, never their values.
    (
        core::ptr::addr_of!(_stack_end) as usize,
        core::ptr::addr_of!(_stack_start) as usize,
    )
}

/// What every fault ends in: a report over semihosting and a failing exit. `sp` is the stack pointer at
/// the fault, after the exception frame was pushed (or failed to be).
#[no_mangle]
extern "C" fn snell_fault(sp: usize) -> ! {
    let (bottom, top) = bounds();
    if let Ok(mut out) = hio::hstderr() {
        // An exception frame is 32 bytes: below `bottom + 32` it did not fit in the stack region.
        if sp < bottom + 32 {
            let _ = writeln!(
                out,
                "snell: stack overflow: fault with sp={sp:#010x}, the stack's end is {bottom:#010x} \
                 (stack {} bytes, statics from {top:#010x})",
                top - bottom
            );
        } else {
            // The frame is in RAM: the faulting instruction's address is its seventh word.
            // SAFETY: sp + 24 lies within the stack region, which is RAM.
            let pc = unsafe { core::ptr::read_volatile((sp + 24) as *const u32) };
            let _ = writeln!(out, "snell: fault: pc={pc:#010x} sp={sp:#010x}");
        }
        if TESTING.load(Ordering::SeqCst) {
            let (start, len) = (
                ARENA_START.load(Ordering::SeqCst),
                ARENA_LEN.load(Ordering::SeqCst),
            );
            // SAFETY: the arena is a static array in RAM; it is only read here.
            let intact = (start..start + len)
                .all(|a| unsafe { core::ptr::read_volatile(a as *const u8) } == PATTERN);
            let _ = writeln!(
                out,
                "snell: stack-overflow-test: arena {start:#010x}+{len} {}",
                if intact { "intact" } else { "CORRUPTED" }
            );
        }
    }
    debug::exit(debug::EXIT_FAILURE);
    super::halt()
}
