// The simulated joint's motor model (naowalk/sim/servo_model.hpp): PD inside the play's dead zone, the
// Stiffness torque limit and the torque–speed line, and the new parameters' validation.
#include "check.hpp"

#include "naowalk/sim/servo_model.hpp"
#include "naowalk/sim/sim_parameters.hpp"

#include <cmath>
#include <stdexcept>

using namespace naowalk::sim;

namespace {
ServoGroup servo(double play, double velocity_max) {
  ServoGroup g;
  g.kp = 50.0;
  g.kd = 0.5;
  g.torque_max = 3.0;
  g.play = play;
  g.velocity_max = velocity_max;
  return g;
}
}  // namespace

TEST_CASE(pd_without_play_or_speed_limit) {
  const ServoGroup g = servo(0.0, 0.0);
  CHECK_NEAR(servoTorque(g, 0.01, 0.0, 0.0, 1.0), 0.5, 1e-12);
  CHECK_NEAR(servoTorque(g, 0.0, 0.0, 2.0, 1.0), -1.0, 1e-12);
  // Stiffness limits the torque (LoLA: a torque limitation).
  CHECK_NEAR(servoTorque(g, 1.0, 0.0, 0.0, 1.0), 3.0, 1e-12);
  CHECK_NEAR(servoTorque(g, -1.0, 0.0, 0.0, 0.5), -1.5, 1e-12);
  CHECK_EQ(servoTorque(g, 1.0, 0.0, 0.0, 0.0), 0.0);
}

TEST_CASE(play_is_a_dead_zone_of_the_position_error) {
  const ServoGroup g = servo(0.02, 0.0);  // ±0.01 rad
  CHECK_EQ(servoTorque(g, 0.009, 0.0, 0.0, 1.0), 0.0);
  CHECK_EQ(servoTorque(g, -0.0099, 0.0, 0.0, 1.0), 0.0);
  // Outside the play only the excess error drives: 50 × 0.005.
  CHECK_NEAR(servoTorque(g, 0.015, 0.0, 0.0, 1.0), 0.25, 1e-12);
  CHECK_NEAR(servoTorque(g, -0.015, 0.0, 0.0, 1.0), -0.25, 1e-12);
  // Continuous at the edge of the play.
  CHECK_NEAR(servoTorque(g, 0.0100001, 0.0, 0.0, 1.0), 0.0, 1e-5);
}

TEST_CASE(torque_speed_line_leaves_no_driving_torque_at_the_no_load_speed) {
  const ServoGroup g = servo(0.0, 5.0);
  CHECK_NEAR(servoTorque(g, 1.0, 0.0, 0.0, 1.0), 3.0, 1e-12);    // stall torque at rest
  CHECK_NEAR(servoTorque(g, 1.0, 0.0, 2.5, 1.0), 1.5, 1e-12);    // half speed: half the torque
  CHECK_NEAR(servoTorque(g, 1.0, 0.0, 5.0, 1.0), 0.0, 1e-12);    // no-load speed: none
  CHECK_NEAR(servoTorque(g, 1.0, 0.0, 6.0, 1.0), -0.6, 1e-12);   // faster (driven by gravity): back-EMF brakes
  CHECK_NEAR(servoTorque(g, -1.0, 0.0, 2.5, 1.0), -3.0, 1e-12);  // braking: up to the full limit
  CHECK_NEAR(servoTorque(g, -1.0, 0.0, -5.0, 1.0), 0.0, 1e-12);  // the same line in the other direction
  CHECK_NEAR(servoTorque(g, -1.0, 0.0, -2.5, 0.5), -0.75, 1e-12);
}

TEST_CASE(new_parameters_are_validated) {
  SimParameters p;
  p.hip_pitch.play = -0.01;
  CHECK_THROWS_WITH(validate(p), std::invalid_argument, "servo_hip_pitch.play must be in [0, 0.35] rad");
  p = SimParameters();
  p.ankle_roll.velocity_max = -1.0;
  CHECK_THROWS_WITH(validate(p), std::invalid_argument, "servo_ankle_roll.velocity_max must be >= 0");
  p = SimParameters();
  p.knee_pitch.play = NAN;
  CHECK_THROWS_WITH(validate(p), std::invalid_argument, "servo_knee_pitch.play");
}

NAOWALK_TEST_MAIN()
