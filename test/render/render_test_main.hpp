// The main() of the render tests: without rendering in the build (no EGL headers at configure time) they
// report SKIPPED (CTest SKIP_RETURN_CODE 77) instead of failing.
#pragma once

#include "check.hpp"

#include <cstdio>

#if !NAOWALK_SIM_HAVE_EGL
#define NAOWALK_RENDER_TEST_MAIN()                                                                 \
  int main() {                                                                                     \
    std::printf("SKIPPED: this build has no rendering (EGL headers missing at configure time)\n"); \
    return 77;                                                                                     \
  }
#else
#define NAOWALK_RENDER_TEST_MAIN() NAOWALK_TEST_MAIN()
#endif
