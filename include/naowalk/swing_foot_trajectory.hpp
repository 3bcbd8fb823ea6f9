// naowalk — swing-foot trajectory: cubic Bezier curves from lift-off to touchdown (paper §2: "The
// trajectory that a foot follows in the air is calculated by the Swing-Foot Pattern Generator by means of
// Bezier curves ... positions ... of the nonsupporting foot in the support-foot frame").
//
// Horizontal x, y and yaw: cubic Bezier with control points P0 = P1 = from, P2 = P3 = to, on
// s = clamp(elapsed / nominal_swing, 0, 1), i.e. from + (to − from)·b(s) with b(s) = 3s² − 2s³: zero
// velocity at lift-off and touchdown, continuous position and velocity. Yaw goes the short way round
// (the difference is wrapped to (−π, π]).
//
// Height: z = h · min(b(elapsed / (rise_share·nominal_swing)), b(remaining / (nominal_swing/2))), b on a
// clamped argument: the foot rises in the first rise_share of the swing (0.5: the apex only at mid-swing),
// waits at the apex and descends in the last half. Zero vertical velocity at lift-off, apex and touchdown.
// When the step-timing controller stretches the step (remaining > nominal_swing − elapsed) the foot waits at
// apex height and descends only in the last nominal_swing/2 before the new touchdown; horizontally it still
// arrives at `to` after nominal_swing, so a delayed touchdown lands vertically on the planned spot.
// Why a faster rise than descent: a compliant robot's swing sole leaves the floor only as its weight moves off
// it, 60–100 ms after the support exchange; a foot that rises only in the first half of the swing is then 2–3 mm
// high and falls back onto the floor when the support leg sags (walking_engine.hpp gives the numbers). A descent
// as fast as the rise kept the soles clear as well but cost 0.3–0.4 N·s of the swing-side push envelope.
//
// Degenerate inputs give finite, defined results: nominal_swing ≤ 0 or non-finite → the foot is at `to`
// on the ground with zero velocity; NaN or negative elapsed → 0 (at `from`); NaN remaining →
// nominal_swing − elapsed; negative remaining → 0; non-finite poses → treated as the zero pose.
//
// Parameters (SwingFootTrajectory::Parameters; the constructor throws std::invalid_argument naming the field):
// | name        | unit | default | meaning                                     |
// |-------------|------|---------|---------------------------------------------|
// | step_height | m    | 0.015   | apex height h of the swing foot, [0, 0.1]   |
// | travel_share | –   | 1.0     | the horizontal motion completes after this share of the nominal swing, (0, 1] |
// | rise_share  | –    | 0.5     | the foot reaches its apex after this share of the nominal swing, [0.1, 0.5] |
#pragma once

#include "naowalk/types.hpp"

#include <Eigen/Core>

namespace naowalk {

class SwingFootTrajectory {
 public:
  struct Parameters {
    double step_height = 0.015;  ///< m, apex height of the swing foot
    double travel_share = 1.0;   ///< share of the nominal swing in which the horizontal motion completes, (0, 1]
    double rise_share = 0.5;     ///< share of the nominal swing in which the foot rises to its apex, [0.1, 0.5]
  };

  /// Default parameters.
  SwingFootTrajectory();
  /// Validates `p`; throws std::invalid_argument naming the field and its limit.
  explicit SwingFootTrajectory(const Parameters& p);

  struct Sample {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< m, support-foot frame (z above the ground)
    double yaw = 0.0;                                    ///< rad, relative to the support foot
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  ///< m/s, support-foot frame
    double yaw_rate = 0.0;                               ///< rad/s
  };

  /// Swing foot at `elapsed` s after lift-off, in the support-foot frame. `nominal_swing` = nominal swing
  /// duration, `remaining` = time left until touchdown (= nominal_swing − elapsed unless the step was
  /// stretched). Velocities are the analytic time derivatives, with `remaining` decreasing as time goes on.
  Sample evaluate(const Pose2& from, const Pose2& to, double elapsed, double nominal_swing,
                  double remaining) const noexcept {
    return evaluate(from, to, elapsed, nominal_swing, remaining, p_.step_height);
  }
  /// The same with the apex height `step_height` instead of the parameter's (a non-finite or negative one: 0).
  Sample evaluate(const Pose2& from, const Pose2& to, double elapsed, double nominal_swing, double remaining,
                  double step_height) const noexcept;

  const Parameters& parameters() const noexcept { return p_; }

 private:
  Parameters p_;
};

}  // namespace naowalk
