// An ideal robot for tests and benchmarks: the joints follow the command exactly, the IMU reports an upright
// (or a given roll) torso with a little noise, so it is never "stuck", and the support foot carries the weight.
// Enough for the state estimator and the balance controllers to run their real paths without a simulator.
#pragma once

#include "naowalk/walking_engine.hpp"

#include <cmath>
#include <cstdint>
#include <random>

namespace naowalk {

struct SyntheticRobot {
  explicit SyntheticRobot(std::uint32_t seed = 42) : rng(seed) {}

  std::mt19937 rng;
  std::normal_distribution<double> noise{0.0, 1e-4};
  double roll = 0.0;                // torso roll the IMU reports [rad]
  bool on_left_outer_edge = false;  // the robot rests on the outer (+y) edge of the left sole
  double mass = 5.3;                // kg carried by the FSRs

  SensorFrame sense(const MotorCommand& cmd, const Telemetry& t) {
    SensorFrame s;
    s.time = t.time;
    s.position = cmd.position;
    s.gyro = Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    s.accelerometer =
        Eigen::Vector3d(noise(rng), kGravity * std::sin(roll) + noise(rng), kGravity * std::cos(roll));
    const double w = mass * kGravity / 4.0;
    const double left = t.support == Support::Right ? 0.0 : (t.support == Support::Left ? 1.0 : 0.5);
    for (int i = 0; i < 4; ++i) {
      s.fsr[i] = left * w;
      s.fsr[4 + i] = (1.0 - left) * w;
    }
    if (on_left_outer_edge) {  // only the left foot's outer sensors (FrontLeft, RearLeft) carry the robot
      s.fsr = {};
      s.fsr[0] = s.fsr[2] = 2.0 * w;
    }
    return s;
  }
};

}  // namespace naowalk
