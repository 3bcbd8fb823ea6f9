// naowalk — ZMP reference: the footstep queue → the ZMP the preview MPC must track (paper §3 and §5).
//
// Paper §5: "The reference trajectories for the ZMP jump from one foot to the other at the support
// exchange time and have an offset of 0.01 m towards center of the robot in the lateral dimension and an
// offset of 0.005 m in forward direction with respect to the center of the foot." 5 % of each step is
// double support; we let the ZMP move linearly from the previous support point to the new one during
// that share (share 0 reproduces the paper's jump exactly).
//
//   * Single support on foot F: the point (forward_offset, −sign(F)·lateral_inward_offset) of F's frame,
//     in the odometry frame (inward = towards the other foot: −y for the left foot, +y for the right).
//   * Support::Double step (standing): the midpoint of both feet's points (forward_offset, 0). No lateral
//     offset is needed there: the two inward offsets cancel at the midpoint for parallel feet anyway.
//   * During the first `double_support` seconds of a step: linear transfer from the previous step's point
//     (or from this step's own feet midpoint if the plan holds no previous step) to this step's point.
//   * Before the plan: as at its first instant; beyond its end: the last step's point. NaN t → plan start.
//   * Lead: the reference at time t is the plan's ZMP at t + lead_time. The simulated Nao's CoM follows
//     the commanded CoM about 90 ms late, its legs their joint commands about 50 ms late (the servo lag of
//     the calibrated joints plus their compliance under the body's weight): without a lead the weight
//     reaches the new support foot only after the swing foot has begun to lift, so the swing foot drags,
//     slips and the robot rocks onto it. Leading the weight shift by the difference lets the foot lift
//     unloaded (forward 0.2 m/s on the simulated Nao: 0.107 → 0.209 m/s measured; experiments.md).
//
// Parameters (ZmpReference::Parameters; the constructor throws std::invalid_argument naming the field):
// | name                  | unit | default | meaning                                                        |
// |-----------------------|------|---------|----------------------------------------------------------------|
// | lateral_inward_offset | m    | 0.01    | ZMP offset from the foot centre towards the other foot, [−0.04, 0.04] |
// | forward_offset        | m    | 0.005   | ZMP offset from the foot centre along the foot's x, [−0.05, 0.10]     |
// | lead_time             | s    | 0.04    | the ZMP reference runs this far ahead of the footstep plan, [0, 0.2]  |
#pragma once

#include "naowalk/footstep_planner.hpp"
#include "naowalk/types.hpp"

#include <Eigen/Core>

#include <cstddef>

namespace naowalk {

class ZmpReference {
 public:
  struct Parameters {
    double lateral_inward_offset = 0.01;  // paper §5
    double forward_offset = 0.005;        // paper §5
    double lead_time = 0.04;              // not in the paper: the weight shift leads the feet (see above)
  };

  /// Default parameters (paper values).
  ZmpReference();
  /// Validates `p`; throws std::invalid_argument naming the field and its limit.
  explicit ZmpReference(const Parameters& p);

  /// ZMP reference at time t [s], odometry frame [m].
  Eigen::Vector2d at(const StepPlan& plan, double t) const noexcept;

  /// Samples at t0 + dt·(i+1), i = 0..n−1 (the MPC needs p_{k+1}..p_{k+N}); allocation-free, O(n + size).
  /// Every sample equals at(plan, t0 + dt·(i+1)) exactly. Null outputs: nothing is written.
  void fill(const StepPlan& plan, double t0, double dt, std::size_t n, double* x_out, double* y_out) const noexcept;

  /// Double during the double-support share [t_begin, t_begin + double_support) or for a Double step,
  /// else the step's support.
  static Support phase(const Step& s, double t) noexcept;

  /// The ZMP target of a step once its transfer is over (single-support point or standing midpoint).
  Eigen::Vector2d point(const Step& s) const noexcept;

  const Parameters& parameters() const noexcept { return p_; }

 private:
  /// Where the transfer into step i starts: the previous step's point (the feet midpoint if none).
  Eigen::Vector2d transferOrigin(const StepPlan& plan, std::size_t i) const noexcept;
  Eigen::Vector2d atIndex(const StepPlan& plan, std::size_t i, double t) const noexcept;

  Parameters p_;
};

}  // namespace naowalk
