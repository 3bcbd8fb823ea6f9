// TorsoTrack (src/sim/torso_track.hpp), the ground truth behind the trace columns torso_x, torso_y, torso_yaw:
// poses are expressed in the frame of the start pose (x along its heading, y to its left), the torso pitch does
// not change the heading, and the yaw unwraps so that two full turns read 4π.
#include "check.hpp"

#include "../../src/sim/torso_track.hpp"

#include <cmath>

using namespace naowalk;
using naowalk::sim::TorsoTrack;

namespace {

Eigen::Isometry3d pose(double x, double y, double yaw, double pitch = 0.0) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(x, y, 0.3);
  return t;
}

}  // namespace

TEST_CASE(poses_are_relative_to_the_start_heading) {
  TorsoTrack track;
  CHECK(!track.started());
  // Start at (1, 2) facing +y (yaw π/2), pitched forward: "forward" is world +y, "left" is world −x.
  track.start(pose(1.0, 2.0, M_PI / 2, 0.2));
  CHECK(track.started());
  Pose2 p = track.update(pose(1.0, 2.5, M_PI / 2, 0.25));
  CHECK_NEAR(p.x, 0.5, 1e-12);
  CHECK_NEAR(p.y, 0.0, 1e-12);
  CHECK_NEAR(p.theta, 0.0, 1e-12);
  p = track.update(pose(0.7, 2.5, M_PI / 2 + 0.1, 0.25));
  CHECK_NEAR(p.x, 0.5, 1e-12);
  CHECK_NEAR(p.y, 0.3, 1e-12);
  CHECK_NEAR(p.theta, 0.1, 1e-12);
}

TEST_CASE(the_yaw_unwraps_over_full_turns) {
  TorsoTrack track;
  track.start(pose(0.0, 0.0, 3.0));
  // Two turns to the left in steps of 0.1 rad: the world heading wraps at ±π four times.
  double yaw = 3.0;
  Pose2 p;
  for (int k = 0; k < 126; ++k) {
    yaw += 0.1;
    p = track.update(pose(0.0, 0.0, std::remainder(yaw, 2.0 * M_PI)));
  }
  CHECK_NEAR(p.theta, 12.6, 1e-9);
  // And back, past the start, to the right.
  for (int k = 0; k < 130; ++k) {
    yaw -= 0.1;
    p = track.update(pose(0.0, 0.0, std::remainder(yaw, 2.0 * M_PI)));
  }
  CHECK_NEAR(p.theta, -0.4, 1e-9);
  // Without a start the first update is the start.
  TorsoTrack fresh;
  p = fresh.update(pose(3.0, -1.0, -2.0));
  CHECK_NEAR(p.x, 0.0, 1e-12);
  CHECK_NEAR(p.theta, 0.0, 1e-12);
}

NAOWALK_TEST_MAIN()
