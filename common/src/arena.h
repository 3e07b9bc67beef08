// Workspace carver: one layout routine runs in measure mode (base == nullptr: only sums the
// aligned sizes) and in carve mode, so the size query and the real layout cannot disagree.
// Overflow-checked 64-bit arithmetic; a failed reservation is sticky.
#pragma once
#include "deps.h"

#if defined(__SANITIZE_ADDRESS__)
#define STRATA_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define STRATA_ASAN 1
#endif
#endif
#ifdef STRATA_ASAN
extern "C" void __asan_poison_memory_region(void const volatile* addr, size_t size);
extern "C" void __asan_unpoison_memory_region(void const volatile* addr, size_t size);
#endif

namespace strata {

struct Arena {
  uint8_t* base;     // nullptr in measure mode
  uint64_t size;     // capacity in carve mode
  uint64_t used;
  bool failed;
  uint64_t redzone;  // poisoned gap after every reservation (ASan builds only)

  static constexpr uint64_t kAlign = 16;
#ifdef STRATA_ASAN
  static constexpr uint64_t kRedzone = 64;
#else
  static constexpr uint64_t kRedzone = 0;
#endif

  void init(void* b, uint64_t n) { base = (uint8_t*)b; size = n; used = 0; failed = false; redzone = kRedzone; }
  // Measure mode without redzones: the figure a stream header states for every build.
  void init_nominal() { init(nullptr, 0); redzone = 0; }

  // Reserves count * elem bytes. Returns nullptr in measure mode or on failure.
  void* take(uint64_t count, uint64_t elem) {
    if (failed) return nullptr;
    if (elem && count > (UINT64_MAX / 4) / elem) { failed = true; return nullptr; }
    uint64_t bytes = count * elem;
    uint64_t start = (used + kAlign - 1) & ~(kAlign - 1);
    uint64_t end = start + bytes + redzone;
    if (base && end > size) { failed = true; return nullptr; }
    used = end;
    if (!base) return nullptr;
#ifdef STRATA_ASAN
    __asan_unpoison_memory_region(base + start, bytes);
    if (redzone) __asan_poison_memory_region(base + start + bytes, redzone);
#endif
    return base + start;
  }
  template <class T>
  T* array(uint64_t count) { return (T*)take(count, sizeof(T)); }

  // Undo the poisoning before the caller gets the memory back.
  void release() {
#ifdef STRATA_ASAN
    if (base) __asan_unpoison_memory_region(base, size);
#endif
  }
};

}  // namespace strata
