// Command→measurement delay, stiffness as a torque limit, push impulse, and no allocation per cycle.
#include "allocation_counter.hpp"
#include "check.hpp"

#include "naowalk/sim/sim_robot.hpp"

#include <cmath>
#include <cstdio>

using namespace naowalk;
using namespace naowalk::sim;

namespace {

JointArray ones() {
  JointArray s;
  s.fill(1.0);
  return s;
}

// Frames until a HeadYaw step command shows in the measured position (first frame = 1).
int responseFrame(SimParameters p) {
  SimRobot robot(p);
  const double q0 = robot.sensors().position[index(Joint::HeadYaw)];
  JointArray target = defaultStandingPose();
  target[index(Joint::HeadYaw)] = 0.8;
  robot.setCommand(target, ones());
  for (int frame = 1; frame <= 20; ++frame) {
    robot.stepControlPeriod();
    if (std::fabs(robot.sensors().position[index(Joint::HeadYaw)] - q0) > 1e-4) return frame;
  }
  return -1;
}

}  // namespace

TEST_CASE(command_to_measurement_delay_is_delay_cycles) {
  const SimParameters base = SimParameters().noiseless();
  CHECK_EQ(responseFrame(base), 4);  // the default: 4 cycles in total
  SimParameters p = base;
  p.delay_cycles = 1;
  p.sensor_delay_cycles = 0;
  CHECK_EQ(responseFrame(p), 1);  // only the inherent cycle
  p.delay_cycles = 6;
  p.sensor_delay_cycles = 3;
  CHECK_EQ(responseFrame(p), 6);
  p = base;
  p.control_period = 0.012;  // LoLA cycle
  CHECK_EQ(responseFrame(p), 4);
}

TEST_CASE(sensor_delay_applies_to_every_sensor) {
  SimParameters p = SimParameters().noiseless();
  p.sensor_delay_cycles = 2;
  p.delay_cycles = 3;
  SimRobot robot(p);
  for (int k = 0; k < 5; ++k) robot.stepControlPeriod();
  // The reported sample was taken two periods before the current time.
  CHECK_NEAR(robot.sensors().time, robot.time() - 2 * p.control_period, 1e-9);
  CHECK_NEAR(robot.truth().time, robot.time(), 1e-12);
}

TEST_CASE(stiffness_scales_available_torque) {
  auto travel = [](double stiffness) {
    SimRobot robot(SimParameters().noiseless());
    JointArray target = defaultStandingPose(), stiff = ones();
    target[index(Joint::HeadYaw)] = 1.0;  // 1 rad error: kp·e = 10 N·m, far above the torque limit
    stiff[index(Joint::HeadYaw)] = stiffness;
    robot.setCommand(target, stiff);
    for (int k = 0; k < 3; ++k) robot.stepControlPeriod();  // 2 cycles command delay + 1 period of motion
    for (int k = 0; k < 1; ++k) robot.stepControlPeriod();  // report it (sensor delay 1)
    return robot.sensors().position[index(Joint::HeadYaw)];
  };
  const double full = travel(1.0), half = travel(0.5), none = travel(0.0);
  std::printf("HeadYaw travel in the first 10 ms: stiffness 1 %.4f rad, 0.5 %.4f rad, 0 %.6f rad\n", full, half, none);
  CHECK_GT(full, 0.01);
  CHECK_NEAR(half / full, 0.5, 0.1);  // saturated servo: travel ∝ torque limit (damping bends it a little)
  CHECK_NEAR(none, 0.0, 1e-4);        // no torque: only the sway of the body moves it
  // Stiffness is reported as applied (with the command delay).
  SimRobot robot(SimParameters().noiseless());
  JointArray stiff = ones();
  stiff[index(Joint::LHand)] = 0.25;
  robot.setCommand(defaultStandingPose(), stiff);
  robot.stepControlPeriod();
  CHECK_EQ(robot.sensors().stiffness[index(Joint::LHand)], 1.0);
  for (int k = 0; k < 3; ++k) robot.stepControlPeriod();
  CHECK_EQ(robot.sensors().stiffness[index(Joint::LHand)], 0.25);
}

TEST_CASE(bad_commands_are_sanitised) {
  SimRobot robot(SimParameters().noiseless());
  JointArray target = defaultStandingPose(), stiff = ones();
  target[index(Joint::HeadYaw)] = std::nan("");
  target[index(Joint::HeadPitch)] = 10.0;  // beyond the limit
  stiff[index(Joint::LHand)] = std::nan("");
  stiff[index(Joint::RHand)] = 7.0;
  robot.setCommand(target, stiff);
  for (int k = 0; k < 60; ++k) robot.stepControlPeriod();
  const RawSensors& s = robot.sensors();
  CHECK_NEAR(s.position[index(Joint::HeadYaw)], 0.0, 0.005);
  CHECK_NEAR(s.position[index(Joint::HeadPitch)], jointLimit(Joint::HeadPitch).max, 0.03);
  CHECK_EQ(s.stiffness[index(Joint::LHand)], 0.0);
  CHECK_EQ(s.stiffness[index(Joint::RHand)], 1.0);
  CHECK(!robot.truth().fallen);
  CHECK(!robot.push(Eigen::Vector3d(std::nan(""), 0, 0), 0.0, 1.0, 0.1));
  CHECK(!robot.push(Eigen::Vector3d(1, 0, 0), 0.0, 1.0, 0.0));
}

TEST_CASE(push_delivers_its_impulse) {
  // Push up with three times the weight for 20 ms: the robot lifts off, so (after the contact has
  // unloaded within a few ms) only the push and gravity change its momentum.
  SimRobot robot(SimParameters().noiseless());
  const double m = robot.totalMass();
  const double F = 3.0 * m * 9.81;  // lifts off: the floor carries nothing during the push
  robot.push(Eigen::Vector3d(0.0, 0.0, F), 0.0, 0.1, 0.02);
  for (int k = 0; k < 10; ++k) robot.stepControlPeriod();
  const double v0 = robot.truth().com_velocity.z();
  for (int k = 0; k < 2; ++k) robot.stepControlPeriod();
  const double v1 = robot.truth().com_velocity.z();
  // Impulse of push and gravity over 20 ms, divided by the mass (contact unloads within a step).
  const double expected = (F - m * 9.81) * 0.02 / m;
  std::printf("vertical push: dv %.4f m/s, expected %.4f m/s\n", v1 - v0, expected);
  CHECK_NEAR(v1 - v0, expected, 0.1 * expected);
}

TEST_CASE(per_cycle_methods_do_not_allocate) {
  SimRobot robot{SimParameters()};
  JointArray target = defaultStandingPose(), stiff = ones();
  robot.push(Eigen::Vector3d(0.0, -20.0, 0.0), 0.0, 0.05, 0.1);
  double acc = 0.0;
  AllocationCounter::reset();
  for (int k = 0; k < 50; ++k) {
    target[index(Joint::HeadYaw)] = 0.01 * k;
    robot.setCommand(target, stiff);
    robot.stepControlPeriod();
    acc += robot.sensors().fsr[0];
    acc += robot.truth().com.z();
  }
  robot.push(Eigen::Vector3d(0.0, 1.0, 0.0), 0.1, 1.0, 0.1);
  CHECK_EQ(AllocationCounter::count(), 0);
  CHECK(std::isfinite(acc));
}

NAOWALK_TEST_MAIN()
