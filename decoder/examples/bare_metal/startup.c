/* Minimal Cortex-M start-up for the bare-metal example: a vector table, a reset handler that
 * copies .data and zeroes .bss, and ARM semihosting for output and the exit code. No C
 * library start-up (the image links with -nostartfiles) and no heap. */
#include <stddef.h>
#include <stdint.h>

int main(void);

extern uint32_t __data_load[], __data_start[], __data_end[], __bss_start[], __bss_end[], __stack_top[];

/* Semihosting call: BKPT 0xAB with the operation in r0 and its argument in r1. */
static uint32_t semihost(uint32_t op, const void* arg) {
  register uint32_t r0 __asm__("r0") = op;
  register const void* r1 __asm__("r1") = arg;
  __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}

void semihost_puts(const char* s) { semihost(0x04u /* SYS_WRITE0 */, s); }

/* The stack runs down from __stack_top towards .bss. Reset_Handler paints the free RAM in
 * between, so stack_used() can tell the deepest the stack went. */
#define STACK_PAINT 0x5AA5C33Cu

uint32_t stack_used(void) {
  const uint32_t* p = __bss_end;
  while (p < __stack_top && *p == STACK_PAINT) ++p;
  return (uint32_t)((uintptr_t)__stack_top - (uintptr_t)p);
}

static void __attribute__((noreturn)) semihost_exit(int status) {
  /* SYS_EXIT: ADP_Stopped_ApplicationExit is a clean exit (status 0), anything else is a
   * failure (ADP_Stopped_RunTimeErrorUnknown). */
  semihost(0x18u, (const void*)(uintptr_t)(status == 0 ? 0x20026u : 0x20023u));
  for (;;) {}
}

void Reset_Handler(void) {
#if defined(__ARM_FP)
  /* Hard-float build: enable the FPU (CP10 and CP11 full access) before any float code. */
  *(volatile uint32_t*)0xE000ED88u |= 0xFu << 20;
  __asm__ volatile("dsb\n\tisb" ::: "memory");
#endif
  for (uint32_t *s = __data_load, *d = __data_start; d < __data_end;) *d++ = *s++;
  for (uint32_t* d = __bss_start; d < __bss_end;) *d++ = 0;
  /* Up to 256 bytes below the current stack pointer (read as a number: pointer arithmetic
   * past a local object is undefined, and GCC warns about it). */
  uintptr_t sp;
  __asm__ volatile("mov %0, sp" : "=r"(sp));
  for (uint32_t* d = __bss_end; (uintptr_t)d + 256u < sp;) *d++ = STACK_PAINT;
  semihost_exit(main());
}

static void Fault_Handler(void) {
  semihost_puts("strata: fault\n");
  semihost_exit(1);
}

__attribute__((section(".vectors"), used)) static void (*const vectors[16])(void) = {
    (void (*)(void))__stack_top, Reset_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, 0, 0, 0, 0, Fault_Handler, Fault_Handler, 0, Fault_Handler,
    Fault_Handler};
