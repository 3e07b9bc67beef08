#include "strata/common.h"

#ifdef STRATA_COUNT_DECISIONS
extern "C" unsigned long long strata_decision_counts[6];
unsigned long long strata_decision_counts[6] = {0, 0, 0, 0, 0, 0};  // rc.h: measurement builds only
#endif

extern "C" unsigned strata_version_number(void) { return STRATA_VERSION_NUMBER; }

extern "C" const char* strata_status_name(strata_status s) {
#ifdef STRATA_NO_ERROR_STRINGS
  return (int)s < 0 ? "STRATA_E" : "STRATA_OK";
#else
  switch (s) {
    case STRATA_OK: return "STRATA_OK";
    case STRATA_NEED_INPUT: return "STRATA_NEED_INPUT";
    case STRATA_LEVEL_READY: return "STRATA_LEVEL_READY";
    case STRATA_END: return "STRATA_END";
    case STRATA_IN_PROGRESS: return "STRATA_IN_PROGRESS";
    case STRATA_E_ARG: return "STRATA_E_ARG";
    case STRATA_E_STATE: return "STRATA_E_STATE";
    case STRATA_E_MAGIC: return "STRATA_E_MAGIC";
    case STRATA_E_VERSION: return "STRATA_E_VERSION";
    case STRATA_E_CORRUPT: return "STRATA_E_CORRUPT";
    case STRATA_E_CHECKSUM: return "STRATA_E_CHECKSUM";
    case STRATA_E_LIMIT: return "STRATA_E_LIMIT";
    case STRATA_E_WORKSPACE: return "STRATA_E_WORKSPACE";
    case STRATA_E_OUTPUT: return "STRATA_E_OUTPUT";
    case STRATA_E_TRUNCATED: return "STRATA_E_TRUNCATED";
    case STRATA_E_UNSUPPORTED: return "STRATA_E_UNSUPPORTED";
  }
  return "STRATA_E_UNKNOWN";
#endif
}
