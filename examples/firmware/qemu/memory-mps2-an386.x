/* QEMU -machine mps2-an386: Cortex-M4F, 4 MiB code and 4 MiB data SRAM. The firmware is linked for
   1 MiB of flash and 256 KiB of RAM, as an STM32F4-class part has, so that what fits here fits there.

   flip-link's layout: the stack at the bottom of RAM, the static data above it. The stack grows down
   from the start of the statics towards 0x20000000, the bottom of RAM, so an overflow writes below RAM
   and faults (a MemManage fault: src/fault.rs forbids the 32 MiB below RAM with the MPU, as QEMU maps
   memory there) instead of overwriting the statics. The region RAM, where cortex-m-rt places .data,
   .bss and .uninit, holds the 32 KiB scene arena (ARENA_BYTES in src/main.rs) and a few words; the
   linker refuses statics that outgrow it. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 1M
  STACK : ORIGIN = 0x20000000, LENGTH = 256K - 32K - 256
  RAM   : ORIGIN = 0x20000000 + 256K - 32K - 256, LENGTH = 32K + 256
}

/* cortex-m-rt: the initial stack pointer, and the lowest address the stack may use (stack painting and
   the high-water mark read both). */
_stack_start = ORIGIN(RAM);
_stack_end = ORIGIN(STACK);
