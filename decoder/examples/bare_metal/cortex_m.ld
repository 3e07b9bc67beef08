/* Memory map of the example image: the ARM MPS2 boards (AN386: Cortex-M4, as qemu-system-arm
 * models it), 4 MiB of code memory at 0 and 4 MiB of RAM at 0x20000000. A real part needs its
 * own sizes here; the static buffers in main.c set how much RAM the image needs (.bss). */
MEMORY
{
  FLASH (rx) : ORIGIN = 0x00000000, LENGTH = 4M
  RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 4M
}
ENTRY(Reset_Handler)
SECTIONS
{
  .text : {
    KEEP(*(.vectors))
    *(.text .text.*)
    *(.glue_7 .glue_7t .vfp11_veneer .v4_bx)
  } > FLASH
  /* The embedded stream, apart from the code, so that the size of .text is the code's. */
  .strata_stream : { KEEP(*(.strata_stream)) } > FLASH
  .rodata : { *(.rodata .rodata.*) . = ALIGN(4); } > FLASH
  .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH
  .data : {
    . = ALIGN(4);
    __data_start = .;
    *(.data .data.*)
    . = ALIGN(4);
    __data_end = .;
  } > RAM AT > FLASH
  __data_load = LOADADDR(.data);
  .bss (NOLOAD) : {
    . = ALIGN(16);
    __bss_start = .;
    *(.bss .bss.* COMMON)
    . = ALIGN(4);
    __bss_end = .;
  } > RAM
  __stack_top = ORIGIN(RAM) + LENGTH(RAM);
  /* startup.c runs no static constructors: there must be none. */
  .init_array : { __init_array_start = .; KEEP(*(.preinit_array* .init_array*)) __init_array_end = .; } > FLASH
  ASSERT(__init_array_end == __init_array_start, "a static constructor: the decoder must have none")
  /* No heap: no end/_end symbol for sbrk, so a link that pulls in malloc fails. */
}
