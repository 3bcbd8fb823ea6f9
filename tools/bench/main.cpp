// naowalk-bench — cost of the engine cycle, measured: ≥ 100 000 cycles of walking with changing requests in
// each balance configuration (open, avc, timing, both), wall time per cycle (median, p99, max), the MPC
// update and the two-leg IK alone, and heap allocations per cycle (counted by a replaced operator new).
// Prints one JSON object; the top-level cycle_ns is the open-loop configuration.
//
//   naowalk-bench [--cycles N]
#include "allocation_counter.hpp"  // replaces global operator new for this binary: counts allocations
#include "naowalk/leg_kinematics.hpp"
#include "naowalk/preview_mpc.hpp"
#include "naowalk/walking_engine.hpp"
#include "synthetic_robot.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

double ns(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::nano>(b - a).count();
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

/// The request for cycle k: 5 s blocks of walking on the spot, forward at full speed, forward while turning,
/// turning at full speed, sideways at full speed, standing (the field walk's speed box, issue 13).
naowalk::WalkRequest requestAt(long k) {
  switch ((k / 500) % 6) {
    case 0: return naowalk::WalkRequest::walkOnSpot();
    case 1: return naowalk::WalkRequest::velocity(0.3, 0.0, 0.0);
    case 2: return naowalk::WalkRequest::velocity(0.2, 0.0, 1.0);
    case 3: return naowalk::WalkRequest::velocity(0.0, 0.0, 2.0);
    case 4: return naowalk::WalkRequest::velocity(0.0, 0.2, 0.0);
    default: return naowalk::WalkRequest::stand();
  }
}

struct CycleCost {
  double median, p99, max;
  long allocations;
};

CycleCost measureConfiguration(naowalk::BalanceMode mode, long cycles, std::vector<double>& cycle_ns) {
  using namespace naowalk;
  WalkingEngine engine;
  engine.setBalanceMode(mode);
  SyntheticRobot robot(1);
  MotorCommand cmd = engine.step(SensorFrame{}, WalkRequest::walkOnSpot());
  for (long k = 0; k < 200; ++k) cmd = engine.step(robot.sense(cmd, engine.telemetry()), requestAt(k));  // warm-up
  AllocationCounter::reset();
  for (long k = 0; k < cycles; ++k) {
    const SensorFrame s = robot.sense(cmd, engine.telemetry());  // not timed: the robot's side
    const Clock::time_point a = Clock::now();
    cmd = engine.step(s, requestAt(k));
    const Clock::time_point b = Clock::now();
    cycle_ns[static_cast<std::size_t>(k)] = ns(a, b);
  }
  const long allocations = AllocationCounter::count();
  return {percentile(cycle_ns, 0.5), percentile(cycle_ns, 0.99),
          *std::max_element(cycle_ns.begin(), cycle_ns.end()), allocations};
}

}  // namespace

int main(int argc, char** argv) {
  using namespace naowalk;
  long cycles = 100000;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--cycles" && i + 1 < argc) {
      cycles = std::strtol(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr, "usage: naowalk-bench [--cycles N]   (N >= 1000)\n");
      return 2;
    }
  }
  if (cycles < 1000) {
    std::fprintf(stderr, "naowalk-bench: --cycles must be >= 1000\n");
    return 2;
  }

  WalkingEngine::Parameters params;
  const WalkingEngine engine(params);
  std::vector<double> cycle_ns(static_cast<std::size_t>(cycles));  // allocated before any timed cycle
  const auto& modes = kBalanceModes;
  constexpr std::size_t kModes = kBalanceModes.size();
  CycleCost cost[kModes];
  long allocations = 0;
  for (std::size_t m = 0; m < kModes; ++m) {
    cost[m] = measureConfiguration(modes[m], cycles, cycle_ns);
    allocations += cost[m].allocations;
  }

  // MPC update alone (the N + 3 multiply-adds), timed in batches to get above the clock resolution.
  PreviewMpc::Parameters mp = params.mpc;
  mp.cycle_time = params.cycle_time;
  mp.com_height = params.com_height;
  const PreviewMpc mpc(mp);
  std::vector<double> window(static_cast<std::size_t>(mpc.horizon()));
  for (std::size_t i = 0; i < window.size(); ++i) window[i] = 0.04 * std::sin(0.1 * static_cast<double>(i));
  Eigen::Vector3d state(0.01, 0.02, 0.0);
  constexpr int kBatch = 100;
  std::vector<double> mpc_ns;
  volatile double sink = 0.0;
  for (int r = 0; r < 2000; ++r) {
    const Clock::time_point a = Clock::now();
    for (int i = 0; i < kBatch; ++i) {
      const double u = mpc.jerk(state, window.data());
      state = mpc.advance(state, u) * 0.999;  // keep it bounded and data-dependent
      sink = sink + u;
    }
    mpc_ns.push_back(ns(a, Clock::now()) / kBatch);
  }

  // Two-leg IK alone, on targets sampled from the walk.
  const LegKinematics ik(params.kinematics);
  std::vector<double> ik_ns;
  JointArray q = engine.standingPose();
  for (int r = 0; r < 20000; ++r) {
    const double s = 0.01 * std::sin(0.01 * r);
    Eigen::Isometry3d l = Eigen::Isometry3d::Identity(), rr = Eigen::Isometry3d::Identity();
    l.translation() = Eigen::Vector3d(s, 0.05 + s, -0.30 + 0.5 * s);
    rr.translation() = Eigen::Vector3d(-s, -0.05 + s, -0.30 - 0.5 * s);
    const Clock::time_point a = Clock::now();
    const LegKinematics::Solution sol = ik.inverse(l, rr, 0.5, q);
    ik_ns.push_back(ns(a, Clock::now()));
    sink = sink + (sol.reachable ? 1.0 : 0.0);
  }

  std::string configurations;
  for (std::size_t m = 0; m < kModes; ++m) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "%s\"%s\":{\"median\":%.0f,\"p99\":%.0f,\"max\":%.0f,\"allocations\":%ld}",
                  m ? "," : "", balanceModeName(modes[m]), cost[m].median, cost[m].p99, cost[m].max,
                  cost[m].allocations);
    configurations += buf;
  }
  std::printf(
      "{\"cycles\":%ld,\"cycle_ns\":{\"median\":%.0f,\"p99\":%.0f,\"max\":%.0f},"
      "\"configurations\":{%s},"
      "\"mpc_ns\":{\"median\":%.1f},\"ik_ns\":{\"median\":%.0f},\"allocations_per_cycle\":%.6f,"
      "\"horizon\":%d,\"cycle_time_s\":%.4f,\"compiler\":\"%s\",\"flags\":\"%s\"}\n",
      cycles, cost[0].median, cost[0].p99, cost[0].max, configurations.c_str(), percentile(mpc_ns, 0.5),
      percentile(ik_ns, 0.5), static_cast<double>(allocations) / static_cast<double>(4 * cycles),
      mpc.horizon(), params.cycle_time,
      NAOWALK_COMPILER, NAOWALK_CXX_FLAGS);
  return allocations == 0 ? 0 : 1;
}
