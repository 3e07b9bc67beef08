// Shared by the fuzz targets: an invariant check that aborts (libFuzzer reports a deadly
// signal with the stack; the replay driver dies with SIGABRT) and names the failed condition.
#pragma once
#include <cstdio>
#include <cstdlib>

#define FUZZ_CHECK(cond)                                                                   \
  do {                                                                                     \
    if (!(cond)) {                                                                         \
      std::fprintf(stderr, "%s:%d: invariant violated: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                        \
    }                                                                                      \
  } while (0)
