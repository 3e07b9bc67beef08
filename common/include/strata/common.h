/* Strata: progressive compression of arbitrary triangle meshes.
 * common.h: status codes, version and limits shared by the encoder and decoder.
 * Plain C99 header: includes only <stddef.h> and <stdint.h>. */
#ifndef STRATA_COMMON_H
#define STRATA_COMMON_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define STRATA_VERSION_MAJOR 0
#define STRATA_VERSION_MINOR 1
#define STRATA_VERSION_PATCH 0
#define STRATA_VERSION_NUMBER (STRATA_VERSION_MAJOR * 10000 + STRATA_VERSION_MINOR * 100 + STRATA_VERSION_PATCH)

/* The version of the library linked, as STRATA_VERSION_NUMBER: a program that may meet another
 * build of the library than the one its headers describe (a shared library, a plugin) checks
 * strata_version_number() == STRATA_VERSION_NUMBER before it calls anything else. Before 1.0
 * the public structs may change between any two versions. */
unsigned strata_version_number(void);

/* Status codes. The numbers are part of the ABI and are never renumbered.
 * Values >= 0 report progress, values < 0 are errors. */
typedef enum strata_status {
  STRATA_OK = 0,
  STRATA_NEED_INPUT = 1,   /* more bytes are needed to make progress */
  STRATA_LEVEL_READY = 2,  /* a level is complete and can be exported */
  STRATA_END = 3,          /* the whole stream has been decoded */
  STRATA_IN_PROGRESS = 4,  /* strata_decoder_step_budget spent its budget inside a packet: call
                            * step again (with any budget) to go on */

  STRATA_E_ARG = -1,         /* invalid argument (null pointer, bad size) */
  STRATA_E_STATE = -2,       /* call not valid in the decoder's current state */
  STRATA_E_MAGIC = -3,       /* not a Strata stream */
  STRATA_E_VERSION = -4,     /* stream version not supported by this decoder */
  STRATA_E_CORRUPT = -5,     /* stream is malformed */
  STRATA_E_CHECKSUM = -6,    /* a checksum did not match */
  STRATA_E_LIMIT = -7,       /* stream exceeds the caller's limits */
  STRATA_E_WORKSPACE = -8,   /* workspace too small or misaligned */
  STRATA_E_OUTPUT = -9,      /* output buffer too small */
  STRATA_E_TRUNCATED = -10,  /* the stream ended before it was complete */
  /* -11 is retired and never reused (it was E_NO_PROGRESS, which no function returned: a call
   * with input and room always makes progress, and a feed without room consumes 0 bytes and
   * returns OK). */
  STRATA_E_UNSUPPORTED = -12 /* a feature of the stream is not built in */
} strata_status;

static inline int strata_is_error(strata_status s) { return (int)s < 0; }

/* Human-readable name of a status ("STRATA_E_CORRUPT"). Never NULL. */
const char* strata_status_name(strata_status s);

/* Required alignment of the decoder workspace, in bytes. */
#define STRATA_WORKSPACE_ALIGN 16

#ifdef __cplusplus
}
#endif

#endif /* STRATA_COMMON_H */
