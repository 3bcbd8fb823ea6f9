// The balance controllers inside WalkingEngine: every configuration allocation-free, silent in ideal
// undisturbed walking (calibrated E_t), switchable without a command jump, Eq. 7's sign at the engine
// level, step timing stretching a step when the measured CoM is thrown outward, faults flagged.
#include "allocation_counter.hpp"  // this binary counts heap allocations
#include "check.hpp"
#include "naowalk/walking_engine.hpp"
#include "synthetic_robot.hpp"

#include <algorithm>
#include <cmath>

using namespace naowalk;

namespace {

constexpr BalanceMode kModes[] = {BalanceMode::Open, BalanceMode::AngularVelocity, BalanceMode::StepTiming,
                                  BalanceMode::Both};

using IdealRobot = SyntheticRobot;  // src/support/synthetic_robot.hpp, seed 42

double maxJointStep(const MotorCommand& a, const MotorCommand& b) {
  double m = 0.0;
  for (std::size_t j = 0; j < kJointCount; ++j) m = std::max(m, std::fabs(a.position[j] - b.position[j]));
  return m;
}

}  // namespace

TEST_CASE(every_configuration_allocates_nothing_per_cycle) {
  for (BalanceMode m : kModes) {
    WalkingEngine engine;
    engine.setBalanceMode(m);
    IdealRobot robot;
    MotorCommand cmd = engine.step(SensorFrame{}, WalkRequest::walkOnSpot());
    for (int k = 0; k < 50; ++k) cmd = engine.step(robot.sense(cmd, engine.telemetry()), WalkRequest::walkOnSpot());
    AllocationCounter::reset();
    for (int k = 0; k < 2000; ++k) {
      const WalkRequest r = k < 1000 ? WalkRequest::walkOnSpot() : WalkRequest::velocity(0.1, 0.02, 0.2);
      cmd = engine.step(robot.sense(cmd, engine.telemetry()), r);
    }
    CHECK_EQ(AllocationCounter::count(), 0L);
  }
}

TEST_CASE(calibrated_step_timing_is_silent_in_20s_of_ideal_walking_on_the_spot) {
  for (BalanceMode m : {BalanceMode::StepTiming, BalanceMode::Both}) {
    WalkingEngine engine;
    engine.setBalanceMode(m);
    IdealRobot robot;
    MotorCommand cmd = engine.step(SensorFrame{}, WalkRequest::walkOnSpot());
    int delays = 0, active = 0;
    double max_stretch = 0.0;
    for (int k = 0; k < 2000; ++k) {
      cmd = engine.step(robot.sense(cmd, engine.telemetry()), WalkRequest::walkOnSpot());
      const Telemetry& t = engine.telemetry();
      delays += t.timing_active && t.timing.delay > 0.0 ? 1 : 0;
      active += t.timing_active ? 1 : 0;
      max_stretch = std::max(max_stretch, t.step_stretch);
    }
    CHECK(engine.telemetry().target_energy_calibrated);
    CHECK_GT(active, 1000);  // the rule really ran
    CHECK_EQ(delays, 0);
    CHECK_EQ(max_stretch, 0.0);
    // The measured target is near the ideal gait's (paper-notes.md §3: ≈ −0.037 m²/s² for S = 0.10 m). The rule
    // sees the measured CoM carried forward over the lag (timeExchange), whose filtered velocity still lags:
    // measured −0.026 (−0.048 before the lag was carried forward).
    CHECK_LT(engine.telemetry().target_energy, -0.02);
    CHECK_GT(engine.telemetry().target_energy, -0.07);
  }
}

TEST_CASE(switching_configuration_mid_walk_does_not_jump_the_commands) {
  WalkingEngine engine;
  IdealRobot robot;
  robot.roll = -0.03;  // a sole angle for the angular-velocity controller to act on
  MotorCommand prev = engine.step(SensorFrame{}, WalkRequest::walkOnSpot());
  double nominal = 0.0, at_switch = 0.0;
  for (int k = 1; k < 1200; ++k) {
    if (k % 300 == 0) engine.setBalanceMode(kModes[(k / 300) % 4]);
    const MotorCommand cmd = engine.step(robot.sense(prev, engine.telemetry()), WalkRequest::walkOnSpot());
    const double d = maxJointStep(cmd, prev);
    if (k % 300 == 0)
      at_switch = std::max(at_switch, d);
    else if (k > 100)
      nominal = std::max(nominal, d);
    prev = cmd;
  }
  CHECK_GT(nominal, 0.0);
  CHECK_LE(at_switch, nominal);  // a switch cycle is no larger a step than an ordinary walking cycle
}

TEST_CASE(angular_velocity_term_follows_eq7_at_the_engine) {
  // The torso (and so the sole) leans toward +y: roll about x negative. Eq. 7: y_c = −K_c θ < 0, so the
  // lateral MPC sees the CoM further right and accelerates it toward the lean (+y) — the yielding motion.
  WalkingEngine::Parameters eq7;
  eq7.avc.rate_time = 0.0;  // Eq. 7 alone (the standing phase lead is checked in its own unit test)
  eq7.avc.standing_gain = eq7.avc.gain;  // at the paper's K_c
  eq7.balance = BalanceMode::Open;
  WalkingEngine open(eq7), avc(eq7);
  avc.setBalanceMode(BalanceMode::AngularVelocity);
  IdealRobot ro, ra;
  ro.roll = ra.roll = -0.04;
  ro.on_left_outer_edge = ra.on_left_outer_edge = true;  // no flat contact: the sole-angle zero stays
  MotorCommand co, ca;
  co.position = ca.position = open.standingPose();
  // The first frame already shows the tilt: the orientation filter initialises from it.
  for (int k = 0; k < 20; ++k) {
    co = open.step(ro.sense(co, open.telemetry()), WalkRequest::stand());
    ca = avc.step(ra.sense(ca, avc.telemetry()), WalkRequest::stand());
  }
  const Telemetry& ta = avc.telemetry();
  CHECK_NEAR(ta.estimate.sole_angle, 0.04, 0.004);
  CHECK_NEAR(ta.avc.offset, -0.5 * ta.estimate.sole_angle, 1e-12);
  CHECK_GT(ta.com_y.y(), open.telemetry().com_y.y() + 0.01);   // moving toward the lean, m/s
  CHECK_GT(ta.com_y.x(), open.telemetry().com_y.x() + 0.001);  // and already displaced toward it
  CHECK_EQ(open.telemetry().avc.offset, 0.0);
}

TEST_CASE(step_timing_stretches_the_step_when_the_measured_com_is_thrown_outward) {
  // A "push": from mid-step on, the measured joints show the torso sliding outward over the support
  // foot (both hip rolls and ankle rolls opened as a parallelogram), i.e. the measured CoM moves out.
  double stretch[2] = {0.0, 0.0};
  int edge_delays[2] = {0, 0};
  for (int run = 0; run < 2; ++run) {
    WalkingEngine engine;
    engine.setBalanceMode(run == 0 ? BalanceMode::Open : BalanceMode::StepTiming);
    IdealRobot robot;
    MotorCommand cmd = engine.step(SensorFrame{}, WalkRequest::walkOnSpot());
    double push_start = -1.0, shift = 0.0;
    for (int k = 0; k < 900; ++k) {
      const Telemetry& t = engine.telemetry();
      SensorFrame s = robot.sense(cmd, t);
      if (push_start < 0.0 && t.time > 4.0 && t.support == Support::Left && t.time_to_exchange < 0.15)
        push_start = t.time;
      if (push_start > 0.0 && t.time < push_start + 0.5) shift = std::min(0.12, shift + 0.006);
      else shift = std::max(0.0, shift - 0.006);
      // A torso shift to −y over parallel legs: hips roll −, ankles roll + (left support: outward is +y for
      // the CoM relative to the foot when the torso moves... measured, not assumed: the test checks it).
      for (Joint j : {Joint::LHipRoll, Joint::RHipRoll}) s.position[index(j)] -= shift;
      for (Joint j : {Joint::LAnkleRoll, Joint::RAnkleRoll}) s.position[index(j)] += shift;
      cmd = engine.step(s, WalkRequest::walkOnSpot());
      const Telemetry& tn = engine.telemetry();
      stretch[run] = std::max(stretch[run], tn.step_stretch);
      edge_delays[run] += tn.timing_active && tn.timing.reason == DelayReason::EdgeBound ? 1 : 0;
    }
    CHECK_GT(push_start, 0.0);
  }
  CHECK_EQ(stretch[0], 0.0);  // open loop never delays
  CHECK_GE(stretch[1], 0.02);  // at least two cycles of delay
  CHECK_GT(edge_delays[1], 1);
}

TEST_CASE(sensor_faults_are_flagged_and_never_reach_the_commands) {
  for (BalanceMode m : kModes) {
    WalkingEngine engine;
    engine.setBalanceMode(m);
    IdealRobot robot;
    MotorCommand cmd = engine.step(SensorFrame{}, WalkRequest::walkOnSpot());
    bool flagged_nan = false, flagged_stuck = false;
    SensorFrame frozen;
    for (int k = 0; k < 800; ++k) {
      SensorFrame s = robot.sense(cmd, engine.telemetry());
      if (k >= 300 && k < 320) s.gyro.x() = std::nan("");
      if (k >= 320 && k < 325) s.accelerometer.y() = INFINITY;
      if (k >= 400 && k < 430) s.fsr[2] = std::nan("");
      if (k == 500) frozen = s;
      if (k >= 500 && k < 540) {  // a stuck IMU: bit-identical readings
        s.gyro = frozen.gyro;
        s.accelerometer = frozen.accelerometer;
      }
      cmd = engine.step(s, WalkRequest::walkOnSpot());
      const Telemetry& t = engine.telemetry();
      flagged_nan |= t.estimate.gyro_invalid;
      flagged_stuck |= t.estimate.imu_stuck;
      for (double q : cmd.position) CHECK(std::isfinite(q));
      CHECK(std::isfinite(t.estimate.sole_angle));
      CHECK(std::isfinite(t.com_y.x()));
    }
    CHECK(flagged_nan);
    CHECK(flagged_stuck);
  }
}

NAOWALK_TEST_MAIN()
