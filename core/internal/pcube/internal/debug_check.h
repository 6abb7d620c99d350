// Debug checks of the invariants inside core and simd (not the API's input checks, which return
// a Status): PCUBE_DCHECK(cond) aborts with the file, line and condition when cond is false in
// builds that define PCUBE_DCHECKS (the test, debug and asan presets); elsewhere it compiles to
// nothing and does not evaluate cond, so it may sit in the frame's inner loops.
#pragma once

#if defined(PCUBE_DCHECKS)
namespace pcube {
inline constexpr bool kDebugChecks = true;  // for checks that need more than a condition
}
#include <cstdio>
#include <cstdlib>
#define PCUBE_DCHECK(cond)                                                                 \
  do {                                                                                     \
    if (!(cond)) {                                                                         \
      std::fprintf(stderr, "%s:%d: PCUBE_DCHECK(%s) failed\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                        \
    }                                                                                      \
  } while (false)
#else
namespace pcube {
inline constexpr bool kDebugChecks = false;
}
#define PCUBE_DCHECK(cond) \
  do {                     \
  } while (false && (cond))
#endif
