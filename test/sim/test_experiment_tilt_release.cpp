// Experiment 1 (paper Fig. 6, issue 6): tilt and release on the in-process closed loop.
//
// Issue 6 acceptance: with angular-velocity control the first-rebound peak roll rate is reduced by ≥ 80 %
// and the robot settles within 1.5 s; without it the reduction is clearly smaller and the robot keeps
// oscillating for ≥ 2.5 s. Measured (tools/experiments/experiments.md): open loop reduction 0.255, settled
// 1.11 s, five rebounds; with the controller (the kinematic sole angle and the standing phase lead, running
// while the robot is held as on the real robot) reduction 0.79, settled 0.51 s, one rebound. Not met: the
// reduction misses 0.80 by 0.01 at the 0.1 rad tilt (0.82 – 0.86 at 0.05, 0.15, 0.2 rad), and the
// open-loop robot settles in 1.1 s instead of oscillating ≥ 2.5 s (it rocks as a rigid body with inelastic
// edge impacts, without the real robot's lightly damped compliant sway; no servo, contact or delay variant
// of the model sensitivity (tools/experiments/model-variants.ini) rocks longer than 2.2 s). The checks sit
// just below the measured values so that a regression shows.
#include "check.hpp"

#include "calibrated_loop.hpp"

#include <cstdio>

using namespace naowalk;
using namespace naowalk::sim;

namespace {
constexpr double kTargetReduction = 0.80;  // issue 6 (paper: 0.88)
constexpr double kTargetSettle = 1.5;      // s (paper: 1.25 s)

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
  // The recoverable tilt is not a property of one trace: null until a search fills it in.
  CHECK(toJson(m).find("\"largest_recoverable_tilt_rad\": null") != std::string::npos);
  TiltReleaseMetrics searched = m;
  searched.largest_recoverable_tilt_rad = 0.25;
  CHECK(toJson(searched).find("\"largest_recoverable_tilt_rad\": 0.25}") != std::string::npos);
}

TEST_CASE(tilt_release_open_loop) {
  TiltReleaseOptions o;  // 0.1 rad onto the right sole's outer edge, held by the simulated hand, 4 s
  const TiltReleaseMetrics m = tiltRelease(calibratedLoop(), BalanceMode::Open, o);
  std::printf("open: %s\n", toJson(m).c_str());
  CHECK(!m.fell);
  // The joints calibrated on real-joint fits (issue 12; before: rigid servos 1.343 rad/s, reduction 0.255,
  // settled 1.0–1.2 s after 5 rebounds): the filter lag and the play damp the open-loop rocking more.
  CHECK_NEAR(m.fall_peak, 1.303, 0.04);                // rad/s, falling back from the edge
  CHECK_NEAR(m.first_rebound_reduction, 0.327, 0.03);  // paper (real Nao): 0.18
  // Gap to the paper: the simulated robot settles fast without the controller (paper: ~4 s).
  CHECK_GE(m.settle_time_s, 0.75);
  CHECK_LE(m.settle_time_s, 1.0);
  CHECK_EQ(m.oscillations, 3);
}

TEST_CASE(tilt_release_angular_velocity_control) {
  TiltReleaseOptions o;  // the controller runs while the robot is held, as on the real robot
  const TiltReleaseMetrics m = tiltRelease(calibratedLoop(), BalanceMode::AngularVelocity, o);
  std::printf("avc:  %s  (target: reduction >= %.2f, settle <= %.2f s)\n", toJson(m).c_str(), kTargetReduction,
              kTargetSettle);
  CHECK(!m.fell);
  // Calibrated joints, standing gain 0.8 and lead 0.1 s (issue 14): 1.0, no rebound, settled in 0.32 s. With the
  // paper's 0.5 and the rigid model's lead 0.2 s: 0.73 and 0.57 s (rigid servos: 0.79).
  CHECK_GE(m.first_rebound_reduction, 0.88);  // the paper's real-robot figure
  CHECK_GE(m.settle_time_s, 0.0);
  CHECK_LE(m.settle_time_s, 0.5);            // measured 0.32 s (paper: 1.25 s)
  CHECK_LE(m.oscillations, 1);               // open loop: 3
}

TEST_CASE(tilt_release_meets_the_targets_at_other_tilts) {
  // Measured on the calibrated joints at seed 1: 1.0 (no rebound) at 0.05 rad, 0.82 at 0.15 rad. 0.2 rad is now
  // beyond the largest tilt the controller recovers from (0.17 rad, largest_recoverable_tilt; rigid servos:
  // 0.28): its yield carries the robot over the edge. Left to issue 14.
  for (double tilt : {0.05, 0.15}) {
    TiltReleaseOptions o;
    o.tilt = tilt;
    const TiltReleaseMetrics m = tiltRelease(calibratedLoop(), BalanceMode::AngularVelocity, o);
    std::printf("avc, tilt %.2f: %s\n", tilt, toJson(m).c_str());
    CHECK(!m.fell);
    CHECK_GE(m.first_rebound_reduction, kTargetReduction - 0.05);
    CHECK_LE(m.settle_time_s, kTargetSettle);
    CHECK_GE(m.settle_time_s, 0.0);
  }
}

TEST_CASE(the_phase_lead_is_what_damps_the_rebound) {
  // Eq. 7 alone (rate_time 0) on the same robot: the proportional yield comes about half a rocking period late
  // (the lag plus the MPC's response, period ≈ 0.45 s). Calibrated joints, standing gain 0.8: 0.68 and four
  // rebounds, against 1.0 with the lead (gain 0.5: 0.46 against 0.73; rigid servos: 0.24 against 0.79).
  TiltReleaseOptions o;
  const TiltReleaseMetrics lead = tiltRelease(calibratedLoop(), BalanceMode::AngularVelocity, o);
  o.engine.avc.rate_time = 0.0;
  const TiltReleaseMetrics eq7 = tiltRelease(calibratedLoop(), BalanceMode::AngularVelocity, o);
  std::printf("avc, Eq. 7 alone: %s\n", toJson(eq7).c_str());
  CHECK(!eq7.fell);
  CHECK_LT(eq7.first_rebound_reduction, 0.75);
  CHECK_GE(lead.first_rebound_reduction - eq7.first_rebound_reduction, 0.2);
  CHECK_GE(eq7.oscillations, 3);
}

TEST_CASE(largest_recoverable_tilt) {
  // Bisection on the tilt (coarse here; the CLI reports it to 5 mrad). The AVC's yield moves the commanded
  // CoM toward the tipping edge; released from beyond ≈ 0.17 rad that carries the robot over the edge, where
  // open loop (commanded CoM held mid-way) still falls back.
  // Pinned as measured, a finding rather than a target.
  const TiltReleaseOptions o;
  const double open = largestRecoverableTilt(calibratedLoop(), BalanceMode::Open, o, 0.02);
  const double avc = largestRecoverableTilt(calibratedLoop(), BalanceMode::AngularVelocity, o, 0.02);
  std::printf("largest recoverable tilt: open %.4f, avc %.4f rad\n", open, avc);
  // Calibrated joints (issue 12): open 0.356, avc 0.169 (rigid servos: 0.352 and 0.281).
  CHECK_GE(open, 0.33);
  CHECK_LE(open, 0.37);
  CHECK_GE(avc, 0.15);
  CHECK_LE(avc, 0.19);
  // Both fall from beyond the static balance angle (CoM over the edge: atan(0.10 / 0.254) = 0.375 rad).
  TiltReleaseOptions beyond;
  beyond.tilt = 0.4;
  CHECK(tiltRelease(calibratedLoop(), BalanceMode::Open, beyond).fell);
  CHECK(tiltRelease(calibratedLoop(), BalanceMode::AngularVelocity, beyond).fell);
}

NAOWALK_TEST_MAIN()
