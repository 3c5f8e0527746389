/* The sections of planegrip's firmware on any Cortex-M3 (each board's script gives MEMORY):
   the vector table first in flash, code and constants, the initialised data copied to RAM
   at reset (startup.cpp), .bss zeroed, the stack at the top of RAM. No heap. */
ENTRY(Reset_Handler)
SECTIONS
{
  .text : {
    KEEP(*(.vectors))
    *(.text*)
    *(.rodata*)
    . = ALIGN(4);
    __init_array_start = .;
    KEEP(*(.init_array*))
    __init_array_end = .;
  } > FLASH
  .ARM.exidx : { *(.ARM.exidx*) } > FLASH
  .data : {
    __data_start__ = .;
    *(.data*)
    . = ALIGN(4);
    __data_end__ = .;
  } > RAM AT > FLASH
  __data_load__ = LOADADDR(.data);
  .bss (NOLOAD) : {
    __bss_start__ = .;
    *(.bss*)
    *(COMMON)
    . = ALIGN(4);
    __bss_end__ = .;
  } > RAM
  __stack_top__ = ORIGIN(RAM) + LENGTH(RAM);
  /* At least 4 kB of stack above what the data take. */
  ASSERT(__bss_end__ + 4096 <= __stack_top__, "RAM: no room for a 4 kB stack")
}
