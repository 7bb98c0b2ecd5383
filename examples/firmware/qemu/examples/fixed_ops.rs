//! Instructions per Q16.16 multiplication and division on the target: Snell's own operations
//! (`snell_core::Fixed`'s `*` and `/`, rounded to nearest in one 64-bit step) against the `fixed` crate's
//! `I16F16::saturating_mul` / `saturating_div` (what `Fixed` would call instead) and their wrapping
//! variants, on the same operands; then Snell's other wide operations (`dot3`, `norm3`,
//! `sqrt_discriminant`, `sqrt`, `exp`, `ln`, `powf`). Prints one line per operation over semihosting and
//! exits.
//!
//! ```sh
//! cd examples/firmware
//! cargo run --profile size --example fixed_ops -p snell-qemu --target thumbv6m-none-eabi   # Cortex-M0
//! cargo run --release --example fixed_ops -p snell-qemu --target thumbv7em-none-eabihf     # Cortex-M4F
//! ```
//!
//! Each operation runs over [`N`] operand pairs in a loop that is not inlined into its caller; the same
//! loop around an operation that returns its first operand is subtracted, so what remains is the
//! operation (and its calls into compiler-builtins, if any). Counts come from SysTick under `-icount`,
//! calibrated in the guest (`snell_firmware::icount`), so they repeat to the instruction. The operands
//! are typical tracer values: products of magnitudes up to 16 and quotients of divisors from 1/16 to 16,
//! none of them saturating (saturation is the rare path).
#![no_std]
#![no_main]

use core::fmt::Write;
use core::hint::black_box;

use cortex_m as _;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::{debug, hio};
use snell_core::{Fixed, Real};
use snell_firmware::icount;

/// Operand pairs per operation.
const N: usize = 512;

#[exception]
fn SysTick() {
    icount::on_systick();
}

/// SplitMix32-style generator: the same operands on every target.
struct Rng(u32);

impl Rng {
    fn next(&mut self) -> u32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9);
        let mut z = self.0;
        z = (z ^ (z >> 16)).wrapping_mul(0x85EB_CA6B);
        z = (z ^ (z >> 13)).wrapping_mul(0xC2B2_AE35);
        z ^ (z >> 16)
    }
    /// Uniform bits in `[-2^(bits - 1), 2^(bits - 1))`.
    fn signed(&mut self, bits: u32) -> i32 {
        (self.next() >> (32 - bits)) as i32 - (1 << (bits - 1))
    }
}

/// Ticks for `f` over every pair. Not inlined: each operation gets its own copy of the loop, with the
/// operation inlined into it, as it is in the tracer.
#[inline(never)]
fn run(a: &[Fixed; N], b: &[Fixed; N], f: impl Fn(Fixed, Fixed) -> Fixed) -> u64 {
    let t0 = icount::now();
    let mut acc = 0i32;
    for i in 0..N {
        acc ^= f(black_box(a[i]), black_box(b[i])).to_bits();
    }
    black_box(acc);
    icount::now() - t0
}

#[entry]
fn main() -> ! {
    let Ok(mut out) = hio::hstdout() else {
        debug::exit(debug::EXIT_FAILURE);
        halt();
    };
    let core = cortex_m::Peripherals::take().unwrap();
    icount::start(core.SYST);
    icount::calibrate();

    let mut rng = Rng(1);
    // Factors: |x| < 16 (21 significant bits). Dividends |x| < 16, divisors 1/16 to 16 with either sign.
    let mut ma = [Fixed::default(); N];
    let mut mb = [Fixed::default(); N];
    let mut da = [Fixed::default(); N];
    let mut db = [Fixed::default(); N];
    for i in 0..N {
        ma[i] = Fixed::from_bits(rng.signed(21));
        mb[i] = Fixed::from_bits(rng.signed(21));
        da[i] = Fixed::from_bits(rng.signed(21));
        let m = (1 << 12) + (rng.next() >> 12) as i32 % ((1 << 20) - (1 << 12));
        db[i] = Fixed::from_bits(if rng.next() & 1 == 0 { m } else { -m });
    }

    let per_op = |ticks: u64, base: u64| {
        // Tenths of an instruction per operation.
        (icount::instructions(ticks.saturating_sub(base)) * 10 + N as u64 / 2) / N as u64
    };
    let base_mul = run(&ma, &mb, |x, _| x);
    let base_div = run(&da, &db, |x, _| x);
    let rows: [(&str, &str, u64, u64); 13] = [
        ("mul", "snell", run(&ma, &mb, |x, y| x * y), base_mul),
        (
            "mul",
            "fixed-saturating",
            run(&ma, &mb, |x, y| Fixed(x.0.saturating_mul(y.0))),
            base_mul,
        ),
        (
            "mul",
            "fixed-wrapping",
            run(&ma, &mb, |x, y| Fixed(x.0.wrapping_mul(y.0))),
            base_mul,
        ),
        ("div", "snell", run(&da, &db, |x, y| x / y), base_div),
        (
            "div",
            "fixed-saturating",
            // The crate panics on a zero divisor; the guard is what `Fixed` would need to stay panic-free.
            run(&da, &db, |x, y| {
                if y == Fixed::ZERO {
                    if x.to_bits() < 0 {
                        Fixed::MIN
                    } else {
                        Fixed::MAX
                    }
                } else {
                    Fixed(x.0.saturating_div(y.0))
                }
            }),
            base_div,
        ),
        (
            "div",
            "fixed-wrapping",
            run(&da, &db, |x, y| {
                if y == Fixed::ZERO {
                    Fixed::ZERO
                } else {
                    Fixed(x.0.wrapping_div(y.0))
                }
            }),
            base_div,
        ),
        // The wide operations of the tracer's geometry, on the factors: a dot product (three products
        // summed, rounded once), a length and a discriminant (an integer square root of a 64-bit sum), and
        // the Q16.16 square root (the `fixed` crate's).
        (
            "dot3",
            "snell",
            run(&ma, &mb, |x, y| Fixed::dot3([x, y, x], [y, x, y])),
            base_mul,
        ),
        (
            "norm3",
            "snell",
            run(&ma, &mb, |x, y| Fixed::norm3([x, y, x])),
            base_mul,
        ),
        (
            "sqrt_discriminant",
            "snell",
            run(&ma, &mb, |x, y| {
                Fixed::sqrt_discriminant(x, y, -x).unwrap_or(Fixed::ZERO)
            }),
            base_mul,
        ),
        (
            "sqrt",
            "snell",
            run(&ma, &mb, |x, _| x.abs().sqrt()),
            base_mul,
        ),
        // Beer-Lambert's attenuation: `exp` of the factors (|x| < 16, those above 10.4 saturate), `ln`
        // of their magnitudes, and `powf` as Phong's, a base below one to an exponent up to 16.
        ("exp", "snell", run(&ma, &mb, |x, _| x.exp()), base_mul),
        ("ln", "snell", run(&ma, &mb, |x, _| x.abs().ln()), base_mul),
        (
            "powf",
            "snell",
            run(&ma, &mb, |x, y| {
                Fixed::from_bits(x.to_bits().unsigned_abs() as i32 >> 4).powf(y.abs())
            }),
            base_mul,
        ),
    ];
    let target = if cfg!(machine = "microbit") {
        "cortex-m0"
    } else {
        "cortex-m4f"
    };
    for (op, imp, ticks, base) in rows {
        let t = per_op(ticks, base);
        let _ = writeln!(
            out,
            "fixed-ops: target={target} op={op} impl={imp} instructions_per_op={}.{}",
            t / 10,
            t % 10
        );
    }
    debug::exit(debug::EXIT_SUCCESS);
    halt()
}

/// Waits for ever (QEMU has exited by then).
fn halt() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo) -> ! {
    if let Ok(mut err) = hio::hstderr() {
        let _ = writeln!(err, "fixed-ops: panic: {info}");
    }
    debug::exit(debug::EXIT_FAILURE);
    halt()
}
