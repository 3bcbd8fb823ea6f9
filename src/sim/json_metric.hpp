// naowalk::sim::jsonMetric — how the simulator's JSON outputs write a measured value (internal to src/sim).
// In its own header because both the experiments (which need the module) and the joint identification
// (which needs only the simulated robot) write metrics this way.
#pragma once

#include <cmath>
#include <cstdio>
#include <string>

namespace naowalk::sim {

/// A metric for the JSON outputs: %.6g, null if not finite.
inline std::string jsonMetric(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace naowalk::sim
