// naowalk::sim::TorsoTrack — the simulated robot's ground-truth torso pose in the odometry frame at the start
// of a run (internal to src/sim): the trace columns torso_x, torso_y, torso_yaw of both the scenario runner
// and the closed loop, and what walked speeds and odometry errors are measured against.
//
// The frame: the ground projection of the torso at the start (origin under the torso origin, x along the
// torso's heading, y to its left, z up), which is what the engine's odometry is at its start (its `torso` pose,
// Telemetry::torso) up to the engine's own few millimetres of offset. The yaw is unwrapped (continued across
// ±π), so a full turn reads 2π and a yaw rate is a difference of two samples.
#pragma once

#include "naowalk/types.hpp"

#include <Eigen/Geometry>

#include <array>
#include <cmath>

namespace naowalk::sim {

class TorsoTrack {
 public:
  static constexpr double kTwoPi = 6.283185307179586;

  /// Heading of a torso pose: the yaw of its x axis projected on the ground (independent of the torso pitch).
  static double heading(const Eigen::Isometry3d& torso) noexcept {
    return std::atan2(torso.linear()(1, 0), torso.linear()(0, 0));
  }

  /// The heading of `frame` relative to the torso's, within ±π (world frames): added to the torso's unwrapped yaw
  /// it unwraps the frame's (a sole's yaw stays within ±π of the torso's).
  static double relativeHeading(const Eigen::Isometry3d& frame, const Eigen::Isometry3d& torso) noexcept {
    return std::remainder(heading(frame) - heading(torso), kTwoPi);
  }

  /// The start pose (world frame): the origin of every later pose().
  void start(const Eigen::Isometry3d& torso) noexcept {
    origin_ = torso.translation().head<2>();
    yaw0_ = heading(torso);
    last_heading_ = yaw0_;
    yaw_ = 0.0;
    started_ = true;
  }
  bool started() const noexcept { return started_; }

  /// The pose of `torso` (world frame) in the start frame, yaw unwrapped from the previous update. Updates must
  /// come at least every half turn of the torso (every control cycle does).
  Pose2 update(const Eigen::Isometry3d& torso) noexcept {
    if (!started_) start(torso);
    const double h = heading(torso);
    yaw_ += std::remainder(h - last_heading_, kTwoPi);
    last_heading_ = h;
    const Eigen::Vector2d p = toStart(torso.translation().head<2>());
    return {p.x(), p.y(), yaw_};
  }

  /// The robot frame a walk request is stated in, on the ground truth: midway between the two sole frames (world,
  /// left and right), with their mean heading, in the start frame; the yaw unwrapped with the torso's of the last
  /// update() (`torso`, world frame, the same cycle). *spread: the angle between the two soles [rad, ≥ 0].
  Pose2 feet(const Eigen::Isometry3d& torso, const std::array<Eigen::Isometry3d, 2>& sole, double* spread) const noexcept {
    const double l = relativeHeading(sole[0], torso), r = relativeHeading(sole[1], torso);
    if (spread) *spread = std::fabs(l - r);
    const Eigen::Vector2d p = toStart(0.5 * (sole[0].translation().head<2>() + sole[1].translation().head<2>()));
    return {p.x(), p.y(), yaw_ + 0.5 * (l + r)};
  }

  /// A world point in the start frame.
  Eigen::Vector2d toStart(const Eigen::Vector2d& world) const noexcept {
    const Eigen::Vector2d d = world - origin_;
    const double c = std::cos(yaw0_), s = std::sin(yaw0_);
    return {c * d.x() + s * d.y(), -s * d.x() + c * d.y()};
  }

 private:
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  double yaw0_ = 0.0;
  double last_heading_ = 0.0;
  double yaw_ = 0.0;
  bool started_ = false;
};

}  // namespace naowalk::sim
