// Snapshots (issue 12, item 5): a robot restored from a saved state, and a reset() served from the settled-state
// cache, continue bit-identically to the robot that computed the state itself.
#include "check.hpp"

#include "naowalk/sim/sim_robot.hpp"

#include <cmath>
#include <cstring>
#include <vector>

using namespace naowalk;
using namespace naowalk::sim;

namespace {

// Every raw sensor value and the ground truth of `periods` scripted periods (noise on, a push, a held phase
// when `hold`, a moving head, a stiffness change).
std::vector<double> script(SimRobot& robot, int periods, int from = 0, bool hold = false) {
  std::vector<double> out;
  JointArray target = defaultStandingPose(), stiff;
  stiff.fill(1.0);
  for (int k = from; k < from + periods; ++k) {
    if (hold) robot.setHeld(k < 30);
    target[index(Joint::HeadYaw)] = 0.5 * std::sin(0.05 * k);
    target[index(Joint::LHipRoll)] = 0.05 * std::sin(0.1 * k);
    stiff[index(Joint::LShoulderPitch)] = k < 60 ? 1.0 : 0.3;
    robot.setCommand(target, stiff);
    robot.stepControlPeriod();
    const RawSensors& s = robot.sensors();
    out.insert(out.end(), s.accelerometer.begin(), s.accelerometer.end());
    out.insert(out.end(), s.gyroscope.begin(), s.gyroscope.end());
    out.insert(out.end(), s.angles.begin(), s.angles.end());
    out.insert(out.end(), s.fsr.begin(), s.fsr.end());
    out.insert(out.end(), s.position.begin(), s.position.end());
    out.insert(out.end(), s.stiffness.begin(), s.stiffness.end());
    out.push_back(s.time);
    const GroundTruth t = robot.truth();
    const Eigen::Matrix4d T = t.torso.matrix();
    out.insert(out.end(), T.data(), T.data() + 16);
    out.insert(out.end(), {t.com.x(), t.com.y(), t.com.z(), t.com_velocity.y(), t.zmp.x(), t.zmp.y(),
                           t.foot_force[0], t.foot_force[1], static_cast<double>(t.contact_count),
                           t.fallen ? 1.0 : 0.0, robot.time()});
  }
  return out;
}

bool identical(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

SimParameters withSnapshots(bool on) {
  SimParameters p;  // defaults: noise on
  p.snapshots = on;
  return p;
}

}  // namespace

TEST_CASE(restored_state_continues_bit_identically) {
  SimRobot robot(withSnapshots(false));
  robot.push(Eigen::Vector3d(0.0, -25.0, 0.0), 0.05, 0.35, 0.1);  // active across the save point
  script(robot, 40);
  SimRobot::State saved;
  CHECK(saved.empty());
  robot.saveState(saved);
  CHECK(!saved.empty());
  const std::vector<double> a = script(robot, 120, 40);
  // The same robot, and a second robot of the same model, both from the saved state.
  robot.restoreState(saved);
  const std::vector<double> b = script(robot, 120, 40);
  SimRobot other(withSnapshots(false));
  other.restoreState(saved);
  const std::vector<double> c = script(other, 120, 40);
  CHECK(identical(a, b));
  CHECK(identical(a, c));
  // A copy of a state is the same state.
  const SimRobot::State copy = saved;
  robot.restoreState(copy);
  CHECK(identical(a, script(robot, 120, 40)));
  CHECK_THROWS_WITH(robot.restoreState(SimRobot::State()), std::invalid_argument, "empty state");
}

TEST_CASE(cached_settle_is_bit_identical_to_settling) {
  const JointArray pose = defaultStandingPose();
  for (double roll : {0.0, 0.08}) {
    SimRobot fresh(withSnapshots(false));
    fresh.reset(pose, roll);
    const std::vector<double> reference = script(fresh, 100, 0, roll != 0.0);
    CHECK_EQ(fresh.settleCacheHits(), 0);

    SimRobot cached(withSnapshots(true));  // the constructor settled the default pose (cached)
    cached.reset(pose, roll);              // roll 0: served from the constructor's settle
    script(cached, 50, 0, roll != 0.0);    // disturb it
    const int hits = cached.settleCacheHits();
    cached.reset(pose, roll);              // served from the cache
    CHECK_EQ(cached.settleCacheHits(), hits + 1);
    CHECK(identical(reference, script(cached, 100, 0, roll != 0.0)));
  }
}

TEST_CASE(cache_tells_start_conditions_apart) {
  SimRobot robot(withSnapshots(true));
  JointArray other = defaultStandingPose();
  other[index(Joint::LKneePitch)] += 0.1;
  robot.reset(other);
  const int hits = robot.settleCacheHits();
  SimRobot fresh(withSnapshots(false));
  fresh.reset(other);
  CHECK(identical(script(robot, 30), script(fresh, 30)));
  robot.reset(other, 0.05);  // another tilt: settles, no hit
  CHECK_EQ(robot.settleCacheHits(), hits);
  robot.reset(defaultStandingPose());
  CHECK_EQ(robot.settleCacheHits(), hits + 1);
}

NAOWALK_TEST_MAIN()
