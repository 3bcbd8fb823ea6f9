// The closed loop on the calibrated default simulated Nao, built once per test program: the experiment tests
// share its settled-state cache across their runs.
#pragma once

#include "../../src/sim/experiments.hpp"

namespace naowalk::sim {

inline ClosedLoop& calibratedLoop() {
  static ClosedLoop l(loadSimParameters(defaultParametersPath()));
  return l;
}

}  // namespace naowalk::sim
