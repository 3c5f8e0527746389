/* MPS2 AN385 as QEMU emulates it: code in the 4 MB SSRAM at 0 (QEMU loads the ELF there, as
   the board's flash), data in the SSRAM at 0x20000000 (64 kB used, as the LPC1768 has). */
MEMORY
{
  FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 512K
  RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 64K
}
INCLUDE cortex_m3_sections.ld
