#include "naowalk/swing_foot_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace naowalk {
namespace {

// Cubic Bezier with control values 0, 0, 1, 1 on u ∈ [0, 1]: b(u) = 3u² − 2u³, b'(u) = 6u(1 − u).
double bez(double u) { return u * u * (3.0 - 2.0 * u); }
double bezDot(double u) { return 6.0 * u * (1.0 - u); }

Pose2 sanitized(const Pose2& p) {
  return (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta)) ? p : Pose2{};
}

}  // namespace

SwingFootTrajectory::SwingFootTrajectory() : SwingFootTrajectory(Parameters{}) {}

SwingFootTrajectory::SwingFootTrajectory(const Parameters& p) : p_(p) {
  if (!(std::isfinite(p.step_height) && p.step_height >= 0.0 && p.step_height <= 0.1))
    throw std::invalid_argument("SwingFootTrajectory::Parameters::step_height must be in [0, 0.1] m");
  if (!(std::isfinite(p.travel_share) && p.travel_share > 0.0 && p.travel_share <= 1.0))
    throw std::invalid_argument("SwingFootTrajectory::Parameters::travel_share must be in (0, 1]");
  if (!(std::isfinite(p.rise_share) && p.rise_share >= 0.1 && p.rise_share <= 0.5))
    throw std::invalid_argument("SwingFootTrajectory::Parameters::rise_share must be in [0.1, 0.5]");
}

SwingFootTrajectory::Sample SwingFootTrajectory::evaluate(const Pose2& from_in, const Pose2& to_in, double elapsed,
                                                          double nominal_swing, double remaining,
                                                          double step_height) const noexcept {
  const Pose2 from = sanitized(from_in), to = sanitized(to_in);
  Sample out;
  const Eigen::Vector2d d = to.position() - from.position();
  const double dyaw = wrapAngle(to.theta - from.theta);

  if (!(std::isfinite(nominal_swing) && nominal_swing > 0.0)) {
    // No swing time: the foot is already where it must land.
    out.position = Eigen::Vector3d(to.x, to.y, 0.0);
    out.yaw = from.theta + dyaw;
    return out;
  }
  if (!(elapsed > 0.0)) elapsed = 0.0;  // negative or NaN
  if (std::isnan(remaining)) remaining = nominal_swing - elapsed;
  if (!(remaining > 0.0)) remaining = 0.0;

  // Horizontal: s = elapsed / (travel_share·T) clamped; the velocity is zero once clamped.
  const double T = nominal_swing;
  const double Th = p_.travel_share * T;
  const double s_raw = elapsed / Th;
  const double s = std::min(s_raw, 1.0);
  const double b = bez(s);
  const double bdot = s_raw < 1.0 ? bezDot(s) / Th : 0.0;
  out.position.x() = from.x + d.x() * b;
  out.position.y() = from.y + d.y() * b;
  out.yaw = from.theta + dyaw * b;
  out.velocity.x() = d.x() * bdot;
  out.velocity.y() = d.y() * bdot;
  out.yaw_rate = dyaw * bdot;

  // Height: rise over the first rise_share·T, descend over the last T/2 before touchdown, apex in between.
  const double rise = p_.rise_share * T;
  const double fall = 0.5 * T;
  const double u1 = std::min(elapsed / rise, 1.0);
  const double u2 = std::min(remaining / fall, 1.0);
  const double z1 = bez(u1), z2 = bez(u2);
  const double h = std::isfinite(step_height) && step_height > 0.0 ? step_height : 0.0;
  if (z1 <= z2) {
    out.position.z() = h * z1;
    out.velocity.z() = u1 < 1.0 ? h * bezDot(u1) / rise : 0.0;
  } else {
    out.position.z() = h * z2;
    out.velocity.z() = u2 < 1.0 ? -h * bezDot(u2) / fall : 0.0;  // remaining decreases with time
  }
  return out;
}

}  // namespace naowalk
