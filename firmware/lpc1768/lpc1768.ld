/* NXP LPC1768 (UM10360 ch. 2): 512 kB flash at 0, 32 kB local SRAM at 0x10000000 (the two
   32 kB AHB SRAM banks at 0x2007C000 are left to DMA buffers). */
MEMORY
{
  FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 512K
  RAM (rwx)  : ORIGIN = 0x10000000, LENGTH = 32K
}
INCLUDE cortex_m3_sections.ld
