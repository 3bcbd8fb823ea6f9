// Tipping physics: a fixed-pose robot pushed sideways at the torso for 0.1 s rocks onto the outer edge
// of one sole and back below a threshold impulse, and falls above it; the threshold is the same at
// 1 ms and 2 ms physics steps. A robot released on its sole edge falls past the critical angle only.
#include "check.hpp"

#include "naowalk/sim/sim_robot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace naowalk;
using namespace naowalk::sim;

namespace {

constexpr double kPushStart = 0.5;
constexpr double kPushDuration = 0.1;

struct Outcome {
  bool fallen = false;
  double max_right_sole_roll = 0.0;  // rad, > 0: the right sole rolled onto its outer edge
  double min_left_foot_force = 1e9;  // N: 0 once the left foot has lifted
  double max_gyro_x = 0.0;           // rad/s, raw sensor
  GroundTruth initial_state;  // just before the push
  GroundTruth final_state;
};

// Push towards −y (the robot tips onto the right sole's outer edge) with impulse J [N·s].
Outcome pushTrial(SimRobot& robot, double J, double seconds = 4.0) {
  robot.reset(defaultStandingPose());
  robot.push(Eigen::Vector3d(0.0, -J / kPushDuration, 0.0), 0.0, kPushStart, kPushDuration);
  Outcome o;
  o.initial_state = robot.truth();
  const int cycles = static_cast<int>(std::lround(seconds / robot.parameters().control_period));
  for (int k = 0; k < cycles; ++k) {
    robot.stepControlPeriod();
    const GroundTruth t = robot.truth();
    o.max_right_sole_roll = std::max(o.max_right_sole_roll, t.sole_roll[1]);
    o.min_left_foot_force = std::min(o.min_left_foot_force, t.foot_force[0]);
    o.max_gyro_x = std::max(o.max_gyro_x, static_cast<double>(robot.sensors().gyroscope[0]));
    if (t.fallen) {
      o.fallen = true;
      break;
    }
  }
  o.final_state = robot.truth();
  return o;
}

// Bisection on the impulse; returns the threshold [N·s] to ±tol.
double threshold(double physics_dt, double tol = 0.002) {
  SimParameters p = SimParameters().noiseless();
  p.physics_dt = physics_dt;
  SimRobot robot(p);
  double lo = 1.0, hi = 8.0;
  CHECK(!pushTrial(robot, lo).fallen);
  CHECK(pushTrial(robot, hi).fallen);
  while (hi - lo > tol) {
    const double mid = 0.5 * (lo + hi);
    (pushTrial(robot, mid).fallen ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

TEST_CASE(push_threshold_is_stable_across_timesteps) {
  const double j1 = threshold(0.001);
  const double j2 = threshold(0.002);
  std::printf("fall threshold, 0.1 s lateral push at the torso origin, fixed pose: %.3f N*s (1 ms), "
              "%.3f N*s (2 ms), difference %.2f %%\n",
              j1, j2, 100.0 * std::fabs(j1 - j2) / j1);
  CHECK_NEAR(j2, j1, 0.02 * j1);
  // A physical range: the idealised lateral LIPM needs ~1.1 N·s to bring the ZMP to the edge
  // (paper-notes.md §1); tipping about the edge then carries a fixed pose a few times further.
  CHECK_GT(j1, 2.0);
  CHECK_LT(j1, 6.0);
}

TEST_CASE(below_threshold_rocks_back_above_falls) {
  const double j = threshold(0.001, 0.01);
  SimParameters p = SimParameters().noiseless();
  SimRobot robot(p);
  const Outcome below = pushTrial(robot, 0.9 * j);
  std::printf("0.9 x threshold: right sole roll up to %.3f rad, left foot force min %.2f N, gyro x max %.2f rad/s\n",
              below.max_right_sole_roll, below.min_left_foot_force, below.max_gyro_x);
  CHECK(!below.fallen);
  CHECK_GT(below.max_right_sole_roll, 0.1);    // really tipped onto the edge ...
  CHECK_LT(below.min_left_foot_force, 1e-6);   // ... with the other foot in the air
  CHECK_GT(below.max_gyro_x, 0.5);             // positive roll rate: top moves to −y
  // ... and came back: both feet down, soles flat, torso upright, nothing slid away.
  CHECK(below.final_state.foot_contact[0] && below.final_state.foot_contact[1]);
  CHECK_LT(std::fabs(below.final_state.sole_roll[0]), 0.01);
  CHECK_LT(std::fabs(below.final_state.sole_roll[1]), 0.01);
  CHECK_LT(below.final_state.torso_tilt, 0.02);
  const Eigen::Vector3d moved = below.final_state.torso.translation() - below.initial_state.torso.translation();
  std::printf("0.9 x threshold: torso displaced by (%.1f, %.1f) mm after rocking back\n", 1e3 * moved.x(), 1e3 * moved.y());
  CHECK_LT(moved.head<2>().norm(), 0.015);  // calibrated joints with gear play: 10.4 mm (rigid servos: < 10)
  const Outcome above = pushTrial(robot, 1.1 * j);
  CHECK(above.fallen);
}

TEST_CASE(release_on_sole_edge_falls_only_past_critical_angle) {
  // Critical angle of the fixed pose tipping about the right sole's outer edge: the CoM straight
  // above the edge. Measured from the model itself (zero-time reset, no physics).
  SimParameters p = SimParameters().noiseless();
  SimRobot robot(p);
  robot.reset(defaultStandingPose(), 1e-6);
  const GroundTruth t = robot.truth();
  const Eigen::Vector3d edge = t.sole[1] * Eigen::Vector3d(0.0, -0.050, 0.0);
  const double critical = std::atan2(t.com.y() - edge.y(), t.com.z() - edge.z());
  std::printf("critical tipping angle %.4f rad (%.2f deg)\n", critical, critical * 180.0 / M_PI);
  CHECK_GT(critical, 0.3);
  CHECK_LT(critical, 0.45);
  auto fallsFrom = [&](double roll) {
    robot.reset(defaultStandingPose(), roll);
    for (int k = 0; k < 300; ++k) {
      robot.stepControlPeriod();
      if (robot.truth().fallen) return true;
    }
    return false;
  };
  // Servo compliance and the released kinetic energy move the real threshold a little; the physics
  // must still put it close to the geometric angle.
  CHECK(!fallsFrom(critical - 0.08));
  CHECK(fallsFrom(critical + 0.08));
  // Mirror: negative roll rests on the left sole's outer edge and rocks back too.
  robot.reset(defaultStandingPose(), -(critical - 0.08));
  double left_roll = 0.0;
  for (int k = 0; k < 300; ++k) {
    robot.stepControlPeriod();
    left_roll = std::min(left_roll, robot.truth().sole_roll[0]);
  }
  CHECK(!robot.truth().fallen);
  CHECK_LT(left_roll, -0.1);
}

TEST_CASE(zero_stiffness_collapses) {
  SimRobot robot(SimParameters().noiseless());
  JointArray stiff{};
  robot.setCommand(defaultStandingPose(), stiff);
  bool fallen = false;
  for (int k = 0; k < 300 && !fallen; ++k) {
    robot.stepControlPeriod();
    fallen = robot.truth().fallen;
  }
  CHECK(fallen);
  const double com_z = robot.truth().com.z();
  CHECK_LT(com_z, 0.2);
}

NAOWALK_TEST_MAIN()
