/* QEMU `-M mps2-an386` (Arm MPS2 with the AN386 FPGA image: Cortex-M4 with FPU).
 * From QEMU's hw/arm/mps2.c (mps2_common_init, AN385/AN386/AN500 case): ZBT SSRAM1, 4 MiB at
 * 0x0000_0000, holds the image (QEMU loads the ELF there and boots from its vector table);
 * ZBT SSRAM2/3, 4 MiB at 0x2000_0000, is the data RAM. On the real board SSRAM1 is RAM
 * loaded by the board's firmware; here it stands for flash. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}
