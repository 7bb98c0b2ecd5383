/* QEMU -machine microbit: nRF51822, Cortex-M0, 256 KiB flash, 16 KiB RAM at 0x20000000.

   flip-link's layout: the stack at the bottom of RAM, the static data above it. The stack grows down
   from the start of the statics towards 0x20000000, the bottom of RAM, so an overflow writes below RAM
   and faults (a bus error, taken as a HardFault) instead of overwriting the statics. The nRF51 has no
   MPU, so this boundary is the only guard. The region RAM, where cortex-m-rt places .data, .bss and
   .uninit, holds the 4 KiB scene arena (ARENA_BYTES in src/main.rs) and a few words; the linker
   refuses statics that outgrow it. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 256K
  STACK : ORIGIN = 0x20000000, LENGTH = 16K - 4K - 256
  RAM   : ORIGIN = 0x20000000 + 16K - 4K - 256, LENGTH = 4K + 256
}

/* cortex-m-rt: the initial stack pointer, and the lowest address the stack may use (stack painting and
   the high-water mark read both). */
_stack_start = ORIGIN(RAM);
_stack_end = ORIGIN(STACK);
