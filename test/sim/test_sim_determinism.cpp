// Determinism: the same seed gives bit-identical traces (also when robots run in parallel threads);
// another seed changes only the sensor noise, not the physics.
#include "check.hpp"

#include "naowalk/sim/sim_robot.hpp"

#include <cmath>
#include <cstring>
#include <thread>
#include <vector>

using namespace naowalk;
using namespace naowalk::sim;

namespace {

struct Trace {
  std::vector<float> sensors;   // every raw sensor value of every frame
  std::vector<double> truth;    // torso pose, CoM, foot forces of every frame
};

// A scripted run with noise on: a push, a moving head, a changing stiffness.
Trace run(std::uint64_t seed) {
  SimParameters p;  // defaults, noise on
  p.seed = seed;
  SimRobot robot(p);
  robot.push(Eigen::Vector3d(0.0, -30.0, 0.0), 0.0, 0.3, 0.1);
  Trace tr;
  JointArray target = defaultStandingPose(), stiff;
  stiff.fill(1.0);
  for (int k = 0; k < 200; ++k) {
    target[index(Joint::HeadYaw)] = 0.5 * std::sin(0.05 * k);
    stiff[index(Joint::LShoulderPitch)] = k < 100 ? 1.0 : 0.3;
    robot.setCommand(target, stiff);
    robot.stepControlPeriod();
    const RawSensors& s = robot.sensors();
    tr.sensors.insert(tr.sensors.end(), s.accelerometer.begin(), s.accelerometer.end());
    tr.sensors.insert(tr.sensors.end(), s.gyroscope.begin(), s.gyroscope.end());
    tr.sensors.insert(tr.sensors.end(), s.angles.begin(), s.angles.end());
    tr.sensors.insert(tr.sensors.end(), s.fsr.begin(), s.fsr.end());
    for (double q : s.position) tr.sensors.push_back(static_cast<float>(q));
    const GroundTruth t = robot.truth();
    const Eigen::Matrix4d T = t.torso.matrix();
    tr.truth.insert(tr.truth.end(), T.data(), T.data() + 16);
    tr.truth.insert(tr.truth.end(), {t.com.x(), t.com.y(), t.com.z(), t.foot_force[0], t.foot_force[1]});
  }
  return tr;
}

bool identical(const Trace& a, const Trace& b) {
  return a.sensors.size() == b.sensors.size() && a.truth.size() == b.truth.size() &&
         std::memcmp(a.sensors.data(), b.sensors.data(), a.sensors.size() * sizeof(float)) == 0 &&
         std::memcmp(a.truth.data(), b.truth.data(), a.truth.size() * sizeof(double)) == 0;
}

}  // namespace

TEST_CASE(same_seed_same_trace) {
  const Trace a = run(7), b = run(7);
  CHECK_EQ(a.sensors.size(), 200u * (3 + 3 + 2 + 8 + 25));
  CHECK(identical(a, b));
}

TEST_CASE(other_seed_changes_noise_only) {
  const Trace a = run(7), c = run(8);
  CHECK(a.sensors != c.sensors);
  CHECK(std::memcmp(a.truth.data(), c.truth.data(), a.truth.size() * sizeof(double)) == 0);
}

TEST_CASE(parallel_runs_are_independent) {
  const Trace reference = run(3);
  Trace t1, t2;
  std::thread a([&] { t1 = run(3); });
  std::thread b([&] { t2 = run(3); });
  a.join();
  b.join();
  CHECK(identical(t1, reference));
  CHECK(identical(t2, reference));
}

TEST_CASE(reset_restarts_the_same_trace) {
  // reset() re-seeds the noise and restores the state: a second run on the same object repeats.
  SimRobot robot{SimParameters()};
  auto sample = [&robot] {
    std::vector<float> v;
    robot.reset(defaultStandingPose());
    for (int k = 0; k < 30; ++k) {
      robot.stepControlPeriod();
      v.push_back(robot.sensors().gyroscope[0]);
      v.push_back(robot.sensors().fsr[3]);
    }
    return v;
  };
  const std::vector<float> first = sample();
  CHECK(first == sample());
}

NAOWALK_TEST_MAIN()
