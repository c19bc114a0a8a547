/* QEMU's mps2-an386 (Cortex-M4F, AN386 FPGA image): 4 MiB of code SSRAM at 0, 4 MiB of
   data SSRAM at 0x2000_0000. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM : ORIGIN = 0x20000000, LENGTH = 4M
}
