//! The one place that chooses the math backend (after glam's `f32/math.rs`).
//!
//! `core` has no `sqrt`, `exp` or `powf` for floats on stable Rust in `no_std`, so every float function
//! the tracer needs goes through `libm` here. Nothing else in the crate calls `libm` directly. The `f64`
//! functions that only `f64` as a numeric type needs come with its feature, `f64`; `sqrt`, `tan`, `atan2`
//! and `sin_cos` serve set-up code of every numeric type.

#[inline(always)]
pub(crate) fn sqrtf(x: f32) -> f32 {
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    return vsqrt(x);
    #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
    libm::sqrtf(x)
}

/// `sqrt(x)` by the FPU's `vsqrt.f32` on ARM with hard float (the Cortex-M4F's FPv4-SP, the M7's and the
/// M33's): IEEE 754's correctly rounded square root, so equal to `libm::sqrtf` for every input (NaN
/// payloads aside), in one instruction of 14 cycles. Stable Rust has no safe way to it in `no_std`
/// (`core::f32::math::sqrt` is unstable), hence the crate's only `unsafe`; and the FPU's register classes
/// need the `vfp2` target feature, which is unstable too, so the operands travel in core registers and
/// the assembly saves and restores the one FPU register it uses.
#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
#[allow(unsafe_code)]
#[inline(always)]
fn vsqrt(x: f32) -> f32 {
    let root: u32;
    // SAFETY: the block moves `x` into s0, takes its square root there, moves the result out and puts
    // s0's previous value back, so every register but the declared outputs is as it was. It touches no
    // memory and no stack; beyond its result it can only set FPSCR's cumulative exception bits (invalid,
    // for a negative input; inexact), which nothing reads. Every ARM eabihf target has these VFP
    // instructions (the ABI passes floats in them).
    unsafe {
        core::arch::asm!(
            "vmov {saved}, s0",
            "vmov s0, {x}",
            "vsqrt.f32 s0, s0",
            "vmov {root}, s0",
            "vmov s0, {saved}",
            x = in(reg) x.to_bits(),
            root = lateout(reg) root,
            saved = out(reg) _,
            options(pure, nomem, nostack),
        );
    }
    f32::from_bits(root)
}

#[inline(always)]
pub(crate) fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}
#[inline(always)]
pub(crate) fn expf(x: f32) -> f32 {
    libm::expf(x)
}
#[cfg(feature = "f64")]
#[inline(always)]
pub(crate) fn exp(x: f64) -> f64 {
    libm::exp(x)
}
#[inline(always)]
pub(crate) fn logf(x: f32) -> f32 {
    libm::logf(x)
}
#[cfg(feature = "f64")]
#[inline(always)]
pub(crate) fn log(x: f64) -> f64 {
    libm::log(x)
}
#[inline(always)]
pub(crate) fn powf(x: f32, y: f32) -> f32 {
    libm::powf(x, y)
}
#[cfg(feature = "f64")]
#[inline(always)]
pub(crate) fn pow(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}
#[inline(always)]
pub(crate) fn floorf(x: f32) -> f32 {
    libm::floorf(x)
}
#[cfg(feature = "f64")]
#[inline(always)]
pub(crate) fn floor(x: f64) -> f64 {
    libm::floor(x)
}
#[inline(always)]
pub(crate) fn tan(x: f64) -> f64 {
    libm::tan(x)
}
#[inline(always)]
pub(crate) fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}
#[inline(always)]
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    (libm::sin(x), libm::cos(x))
}

/// `atan2` of the float types by type, so that `Real`'s float implementations pick `atan2f` for `f32`.
pub(crate) trait Atan2: Sized {
    fn atan2(y: Self, x: Self) -> Self;
}
impl Atan2 for f32 {
    #[inline(always)]
    fn atan2(y: f32, x: f32) -> f32 {
        libm::atan2f(y, x)
    }
}
#[cfg(feature = "f64")]
impl Atan2 for f64 {
    #[inline(always)]
    fn atan2(y: f64, x: f64) -> f64 {
        libm::atan2(y, x)
    }
}
