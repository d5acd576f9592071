// A property check for fuzz targets: on failure, prints where and what, then aborts, which
// libFuzzer reports as a crash and saves the input that caused it.
#ifndef UAVCR_TESTS_FUZZ_FUZZ_CHECK_H_
#define UAVCR_TESTS_FUZZ_FUZZ_CHECK_H_

#include <cstdio>
#include <cstdlib>

#define UAVCR_FUZZ_CHECK(cond, ...)                                                    \
  do {                                                                                 \
    if (!(cond)) {                                                                     \
      std::fprintf(stderr, "%s:%d: property failed: %s: ", __FILE__, __LINE__, #cond); \
      std::fprintf(stderr, __VA_ARGS__);                                               \
      std::fprintf(stderr, "\n");                                                      \
      std::abort();                                                                    \
    }                                                                                  \
  } while (false)

#endif  // UAVCR_TESTS_FUZZ_FUZZ_CHECK_H_
