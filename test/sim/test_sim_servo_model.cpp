// The simulated joint's motor model (naowalk/sim/servo_model.hpp): the reference filter (PT2, speed limit),
// the PD outside the gear play, the Stiffness torque limit, and the new parameters' validation.
#include "check.hpp"

#include "naowalk/sim/servo_model.hpp"
#include "naowalk/sim/sim_parameters.hpp"

#include <cmath>
#include <stdexcept>

using namespace naowalk::sim;

namespace {
ServoGroup servo(double play) {
  ServoGroup g;
  g.kp = 50.0;
  g.kd = 0.5;
  g.torque_max = 3.0;
  g.play = play;
  g.velocity_max = 0.0;
  g.filter_time = 0.0;
  return g;
}
double torque(const ServoGroup& g, double r, double q, double qd, double stiffness) {
  return servoTorque(g, ServoState{r, 0.0}, q, qd, stiffness);
}
}  // namespace

TEST_CASE(pd_and_the_stiffness_torque_limit) {
  const ServoGroup g = servo(0.0);
  CHECK_NEAR(torque(g, 0.01, 0.0, 0.0, 1.0), 0.5, 1e-12);
  CHECK_NEAR(torque(g, 0.0, 0.0, 2.0, 1.0), -1.0, 1e-12);
  CHECK_NEAR(servoTorque(g, ServoState{0.0, 2.0}, 0.0, 2.0, 1.0), 0.0, 1e-12);  // D on the error rate
  CHECK_NEAR(torque(g, 1.0, 0.0, 0.0, 1.0), 3.0, 1e-12);
  CHECK_NEAR(torque(g, -1.0, 0.0, 0.0, 0.5), -1.5, 1e-12);
  CHECK_EQ(torque(g, 1.0, 0.0, 0.0, 0.0), 0.0);
}

TEST_CASE(play_is_a_dead_zone_of_the_position_error) {
  const ServoGroup g = servo(0.02);  // ±0.01 rad
  CHECK_EQ(torque(g, 0.009, 0.0, 0.0, 1.0), 0.0);
  CHECK_EQ(torque(g, -0.0099, 0.0, 0.0, 1.0), 0.0);
  CHECK_NEAR(torque(g, 0.015, 0.0, 0.0, 1.0), 0.25, 1e-12);  // only the excess drives: 50 × 0.005
  CHECK_NEAR(torque(g, -0.015, 0.0, 0.0, 1.0), -0.25, 1e-12);
  CHECK_NEAR(torque(g, 0.0100001, 0.0, 0.0, 1.0), 0.0, 1e-5);  // continuous at the edge
}

TEST_CASE(reference_filter_is_a_pt2_with_a_speed_limit) {
  ServoGroup g = servo(0.0);
  // No filter, no limit: the reference is the command.
  ServoState s{0.0, 0.0};
  filterReference(g, 0.3, 0.001, s);
  CHECK_EQ(s.r, 0.3);
  // No filter, a speed limit: a ramp at velocity_max.
  g.velocity_max = 5.0;
  s = ServoState{0.0, 0.0};
  for (int k = 0; k < 10; ++k) filterReference(g, 1.0, 0.001, s);
  CHECK_NEAR(s.r, 0.05, 1e-12);
  CHECK_NEAR(s.rd, 5.0, 1e-9);
  // The PT2: a step settles at the command, overshoots for D < 1 and not for D ≥ 1, never faster than V.
  for (double D : {0.5, 1.2}) {
    g.filter_time = 0.02;
    g.filter_damping = D;
    g.velocity_max = 0.0;
    s = ServoState{0.0, 0.0};
    double peak = 0.0;
    for (int k = 0; k < 1000; ++k) {
      filterReference(g, 0.1, 0.001, s);
      peak = std::max(peak, s.r);
    }
    CHECK_NEAR(s.r, 0.1, 1e-6);
    if (D < 1.0) CHECK_NEAR(peak, 0.1 * (1.0 + std::exp(-M_PI * D / std::sqrt(1.0 - D * D))), 0.004);
    else CHECK(peak <= 0.1 + 1e-9);
  }
  g.velocity_max = 2.0;
  s = ServoState{0.0, 0.0};
  double fastest = 0.0;
  for (int k = 0; k < 500; ++k) {
    filterReference(g, 0.5, 0.001, s);
    fastest = std::max(fastest, std::fabs(s.rd));
  }
  CHECK(fastest <= 2.0 + 1e-12);
  CHECK_NEAR(s.r, 0.5, 0.01);
}

TEST_CASE(new_parameters_are_validated) {
  SimParameters p;
  p.hip_pitch.play = -0.01;
  CHECK_THROWS_WITH(validate(p), std::invalid_argument, "servo_hip_pitch.play must be in [0, 0.35] rad");
  p = SimParameters();
  p.ankle_roll.velocity_max = -1.0;
  CHECK_THROWS_WITH(validate(p), std::invalid_argument, "servo_ankle_roll.velocity_max must be >= 0");
  p = SimParameters();
  p.hip_roll.filter_time = 2.0;
  CHECK_THROWS_WITH(validate(p), std::invalid_argument, "servo_hip_roll.filter_time must be in [0, 1] s");
  p = SimParameters();
  p.knee_pitch.filter_damping = 0.0;
  CHECK_THROWS_WITH(validate(p), std::invalid_argument, "servo_knee_pitch.filter_damping must be in (0, 10]");
  p = SimParameters();
  p.knee_pitch.play = NAN;
  CHECK_THROWS_WITH(validate(p), std::invalid_argument, "servo_knee_pitch.play");
}

NAOWALK_TEST_MAIN()
