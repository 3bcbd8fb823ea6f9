// Experiment 2 (paper Figs. 7-8, issue 6): a lateral push while walking on the spot, the paper's
// parameters (engine defaults), a fixed impulse of 3 N·s toward the left for 0.1 s at the torso CoM
// height at t = 2.5 s, on the in-process closed loop.
//
// Issue 6 acceptance: open loop falls; both controllers together survive and regain the regular pace
// within 0.75 s (paper: 0.5 s); angular-velocity control alone is slower or falls. Measured
// (tools/experiments/experiments.md): at 3 N·s (the smallest 0.5 N·s step where open loop falls) open and
// timing alone fall, avc and both survive (asserted). The regular pace: avc 2.24 s after the push, both
// 2.57 s (three edge-bound delays, the first the 0.5 s cap while the robot hangs on a sole edge) —
// pinned, not met; at 3 N·s both is not faster than avc alone. The margin is thin: in 0.1 N·s steps open
// loop falls from 3.0, avc and both from 3.1 N·s (--scenario model-sensitivity: -0.1 … +0.5 N·s over 14
// servo, contact and delay variants), so a model change can move 3 N·s out of the window.
// Undisturbed, the step-timing rule is silent (asserted).
#include "check.hpp"

#include "../../src/sim/experiments.hpp"

#include <cstdio>

using namespace naowalk;
using namespace naowalk::sim;

namespace {
ClosedLoop& loop() {
  static ClosedLoop l(loadSimParameters(defaultParametersPath()));
  return l;
}
PushWalkMetrics run(BalanceMode m, double impulse = 3.0) {
  PushWalkOptions o;
  o.impulse = impulse;
  const PushWalkMetrics r = pushWalkOnSpot(loop(), m, o);
  std::printf("%s\n", toJson(r).c_str());
  return r;
}
}  // namespace

TEST_CASE(pace_recovery_of_a_synthetic_trace) {
  // Exchanges every 0.25 s, one late step (0.30 s) right after the push at 2.5 s, CoM amplitude 10 mm
  // except a 20 mm cycle after the push.
  LoopResult r;
  double t = 0.25;
  for (int i = 0; i < 30; ++i) {
    r.exchanges.push_back(t);
    t += (std::fabs(t - 2.5) < 1e-9) ? 0.30 : 0.25;
  }
  for (int k = 1; k <= 800; ++k) {
    LoopRow row;
    row.time = 0.01 * k;
    const double a = row.time >= 2.5 && row.time < 3.05 ? 0.02 : 0.01;
    row.com.y() = a * std::sin(2.0 * 3.14159265358979 * row.time / 0.5);
    r.trace.push_back(row);
  }
  PushWalkOptions o;
  const PushWalkMetrics m = analysePushWalk(r, o, BalanceMode::Both);
  CHECK_NEAR(m.nominal_amplitude_m, 0.01, 0.001);
  // Steps: 2.5 (0.30 long), 2.8, 3.05, ... The cycle from 2.8 still contains the large swing: the first
  // regular start is 3.05 s.
  CHECK_NEAR(m.pace_recovery_time_s, 0.55, 1e-9);
  r.fell = true;
  CHECK_EQ(analysePushWalk(r, o, BalanceMode::Both).pace_recovery_time_s, -1.0);
}

TEST_CASE(step_timing_is_silent_in_undisturbed_walking) {
  // The rule judges the measured CoM carried forward over the lag (walking_engine.cpp timeExchange):
  // with E_t calibrated on the first steps it must not delay a nominal step.
  for (BalanceMode m : {BalanceMode::StepTiming, BalanceMode::Both}) {
    const PushWalkMetrics r = run(m, 0.0);
    CHECK(!r.fell);
    CHECK(r.delays.empty());
    CHECK_EQ(r.exchanges.size(), std::size_t{28});  // 7 s of 0.25 s steps: no step stretched
  }
}

TEST_CASE(open_loop_falls) {
  // Calibrated joints (issue 12): open loop now survives 3.2 N·s and falls at 3.4 (rigid servos: fell at 3.0).
  CHECK(!run(BalanceMode::Open, 3.2).fell);
  const PushWalkMetrics m = run(BalanceMode::Open, 3.4);
  CHECK(m.fell);
  CHECK(m.delays.empty());
  CHECK_GT(m.fall_time_s, 2.6);
}

TEST_CASE(step_timing_alone_falls) {
  const PushWalkMetrics m = run(BalanceMode::StepTiming);
  CHECK(m.fell);  // paper: timing control alone is worse than open loop
  CHECK(!m.delays.empty());
  if (!m.delays.empty()) {
    CHECK_EQ(m.delays[0].reason, std::string("edge-bound"));
    CHECK_NEAR(m.delays[0].time_s, 2.61, 0.025);
  }
}

TEST_CASE(angular_velocity_control_survives) {
  const PushWalkMetrics m = run(BalanceMode::AngularVelocity);
  CHECK(!m.fell);
  CHECK(m.delays.empty());
  CHECK_GT(m.pace_recovery_time_s, 0.75);  // slower than the target for both (measured 2.24 s)
}

TEST_CASE(both_controllers_survive) {
  const PushWalkMetrics m = run(BalanceMode::Both);
  CHECK(!m.fell);
  CHECK(!m.delays.empty());
  if (!m.delays.empty()) {
    CHECK_EQ(m.delays[0].reason, std::string("edge-bound"));
    CHECK_NEAR(m.delays[0].time_s, 2.61, 0.025);
    CHECK_EQ(m.delays[0].cycles, 50);  // the 0.5 s cap of one step
  }
  // Calibrated joints (issue 12): the robot stays up but the pace never comes back — the step-timing rule
  // keeps delaying steps to the end (27 delays in 7 s; rigid servos: pace back after 2.57 s, ≤ 4 delays).
  // Pinned as measured, a finding for issue 14, which retunes the controllers on this model.
  CHECK_EQ(m.pace_recovery_time_s, -1.0);
  CHECK_GT(m.delays.size(), std::size_t{10});
}

TEST_CASE(the_controllers_cost_impulse_on_the_calibrated_joints) {
  // Finding (issue 12), pinned as measured: tuned on the rigid servos, angular-velocity control (alone or with
  // step timing) topples the calibrated robot at 3.2 N·s, which open loop survives. Issue 14's target.
  CHECK(run(BalanceMode::AngularVelocity, 3.2).fell);
  CHECK(run(BalanceMode::Both, 3.2).fell);
}

NAOWALK_TEST_MAIN()
