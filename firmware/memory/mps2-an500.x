/* QEMU `-M mps2-an500` (Arm MPS2 with the AN500 FPGA image: Cortex-M7 with a
 * double-precision FPU). From QEMU's hw/arm/mps2.c (mps2_common_init, AN385/AN386/AN500
 * case): ZBT SSRAM1, 4 MiB at 0x0000_0000, holds the image; ZBT SSRAM2/3, 4 MiB at
 * 0x2000_0000, is the data RAM (the AN500's 16 MiB PSRAM at 0x6000_0000 is not used). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
