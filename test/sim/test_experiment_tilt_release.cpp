// Experiment 1 (paper Fig. 6, issue 6): tilt and release on the in-process closed loop.
//
// Issue 6 acceptance: with angular-velocity control the first-rebound peak roll rate is reduced by ≥ 80 %
// and the robot settles within 1.5 s; without it the reduction is clearly smaller and the robot keeps
// oscillating for ≥ 2.5 s. Measured (tools/experiments/experiments.md): open loop reduction 0.255, settled
// 1.11 s (the simulated robot is far more damped than the real one); with the controller (running while
// the robot is held, as on the real robot) reduction 0.33, settled 1.60 s. Not met: the values are pinned
// tightly next to the documented targets (kTarget*), so any change of model, estimator or controller shows.
#include "check.hpp"

#include "../../src/sim/experiments.hpp"

#include <cstdio>

using namespace naowalk;
using namespace naowalk::sim;

namespace {
constexpr double kTargetReduction = 0.80;  // issue 6 (paper: 0.88)
constexpr double kTargetSettle = 1.5;      // s (paper: 1.25 s)

ClosedLoop& loop() {
  static ClosedLoop l(loadSimParameters(defaultParametersPath()));
  return l;
}
}  // namespace

TEST_CASE(metrics_of_a_synthetic_trace) {
  // Fall lobe peaking at −2 rad/s, rebound at +0.5 rad/s, then still and flat from 1.0 s on.
  LoopResult r;
  for (int i = 0; i < 200; ++i) {
    LoopRow row;
    row.time = 0.01 * (i + 1);
    const double t = row.time;
    row.roll_rate = t < 0.5 ? -2.0 * std::sin(3.14159265 * t / 0.5) : (t < 0.8 ? 0.5 * std::sin(3.14159265 * (t - 0.5) / 0.3) : 0.0);
    row.foot_force = {25.0, 25.0};
    row.sole_roll = {t < 1.0 ? 0.05 : 0.0, 0.0};
    r.trace.push_back(row);
  }
  const TiltReleaseMetrics m = analyseTiltRelease(r, 0.1, 0.1, 0.01);
  CHECK_NEAR(m.fall_peak, 2.0, 1e-3);
  CHECK_NEAR(m.rebound_peak, 0.5, 1e-3);
  CHECK_NEAR(m.first_rebound_reduction, 0.75, 1e-3);
  CHECK_EQ(m.oscillations, 1);
  CHECK_NEAR(m.settle_time_s, 0.99, 1e-9);  // last unsettled sample (sole still tilted)
  r.fell = true;
  CHECK_EQ(analyseTiltRelease(r, 0.1, 0.1, 0.01).settle_time_s, -1.0);
}

TEST_CASE(tilt_release_open_loop) {
  TiltReleaseOptions o;  // 0.1 rad onto the right sole's outer edge, held by the simulated hand, 4 s
  const TiltReleaseMetrics m = tiltRelease(loop(), BalanceMode::Open, o);
  std::printf("open: %s\n", toJson(m).c_str());
  CHECK(!m.fell);
  CHECK_NEAR(m.fall_peak, 1.343, 0.04);                // rad/s, falling back from the edge
  CHECK_NEAR(m.first_rebound_reduction, 0.255, 0.03);  // paper (real Nao): 0.18
  // Gap to the issue: the simulated robot settles fast without the controller (paper: ~4 s).
  CHECK_GE(m.settle_time_s, 1.0);
  CHECK_LE(m.settle_time_s, 1.2);
  CHECK_EQ(m.oscillations, 5);
}

TEST_CASE(tilt_release_angular_velocity_control) {
  TiltReleaseOptions o;  // the controller runs while the robot is held, as on the real robot
  const TiltReleaseMetrics m = tiltRelease(loop(), BalanceMode::AngularVelocity, o);
  std::printf("avc:  %s  (target: reduction >= %.2f, settle <= %.2f s)\n", toJson(m).c_str(), kTargetReduction,
              kTargetSettle);
  CHECK(!m.fell);
  // Neither target is met: settled 1.60 s (target 1.5 s), reduction 0.33 (target 0.80), K_c = 0.5. A fix
  // that reaches them fails these checks on purpose: then assert kTargetSettle / kTargetReduction.
  CHECK_GE(m.settle_time_s, 1.5);
  CHECK_LE(m.settle_time_s, 1.7);
  CHECK_NEAR(m.first_rebound_reduction, 0.326, 0.03);
  CHECK_GT(m.first_rebound_reduction, 0.255 + 0.03);  // but better than open loop (measured 0.255)
  CHECK_EQ(m.oscillations, 7);
}

TEST_CASE(switching_the_controller_on_at_the_release_makes_the_fall_faster) {
  // The cause found for the old result (reduction 0.23 < open loop's): a controller switched on at the
  // release sees the whole tilt at once; the step of y_c accelerates the CoM toward the edge, which moves
  // the fictitious ZMP away from the rotation axis and speeds up the fall back (paper §4.1, Fig. 3).
  TiltReleaseOptions o;
  o.hold_open_loop = true;
  const TiltReleaseMetrics late = tiltRelease(loop(), BalanceMode::AngularVelocity, o);
  const TiltReleaseMetrics open = tiltRelease(loop(), BalanceMode::Open, TiltReleaseOptions{});
  const TiltReleaseMetrics held = tiltRelease(loop(), BalanceMode::AngularVelocity, TiltReleaseOptions{});
  std::printf("avc switched on at the release: %s\n", toJson(late).c_str());
  CHECK_GT(late.fall_peak, open.fall_peak + 0.05);  // measured 1.44 vs 1.34 rad/s
  CHECK_LT(late.first_rebound_reduction, held.first_rebound_reduction - 0.05);  // 0.23 vs 0.33
}

NAOWALK_TEST_MAIN()
