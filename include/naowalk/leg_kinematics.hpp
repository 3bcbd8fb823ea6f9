// naowalk — analytic Nao leg kinematics: forward, inverse (one leg, 6 DoF) and the coupled two-leg
// inverse with ONE HipYawPitch motor (src/design.md step 8; src/sim/model/README.md §1.2–1.3).
//
// Chain of one leg, torso → sole (left leg; the right leg mirrors y and the HipYawPitch axis):
//   T = Trans(0, ±HipOffsetY, −HipOffsetZ) · Rot(u, hyp) · Rx(hip_roll) · Ry(hip_pitch)
//       · Trans(0, 0, −Thigh) · Ry(knee) · Trans(0, 0, −Tibia) · Ry(ankle_pitch) · Rx(ankle_roll)
//       · Trans(0, 0, −FootHeight)
//   u = (0, 1/√2, −1/√2) left, (0, 1/√2, +1/√2) right.
// The sole frame has the torso orientation at the zero pose; its origin is FootHeight below AnkleRoll.
//
// Inverse, geometry in brief (derivation in leg_kinematics.cpp):
//  * Ideal HipYawPitch of one leg (6-DoF solve). The three hip axes intersect at the hip point H and
//    the two ankle axes at the ankle point A, so the hip point seen from the ankle frame depends on
//    knee, ankle pitch and ankle roll only: knee from |A − H| by the law of cosines, ankle roll and
//    pitch from the direction of the ankle→hip vector in the foot frame; the remaining hip rotation
//    Rot(u, hyp)·Rx(roll)·Ry(pitch) is decomposed into its three angles (a Z-X-Y Euler decomposition
//    after rotating u onto the z axis).
//  * With HipYawPitch fixed (the value both legs share), each leg keeps 5 DoF: rotate the problem
//    into the HipYawPitch-rotated hip frame; knee from |A − H| (law of cosines), hip roll and pitch
//    from the direction of H→A, then ankle pitch and roll from the remaining rotation N = Ry(ap)·Rx(ar)
//    ·Rz(ψ). The sole position and the sole normal are met exactly; what cannot be met is ψ, a yaw of
//    the foot about its own sole normal: the HipYawPitch residual. ψ = 0 when the fixed value equals
//    the leg's ideal value.
//
// HipYawPitch policy (the two-leg inverse). Each leg's ideal value h_L, h_R is computed, then
//      hyp = clamp(w·h_L + (1 − w)·h_R, HipYawPitch limits),   w = left_weight ∈ [0, 1]
// and both legs are re-solved with hyp fixed. The recommended weight is w = 1 in left single support,
// w = 0 in right single support (the support foot then keeps its exact pose and the yaw residual
// lands on the swing foot, which is in the air and lands with it as a small turn error), and a ramp
// across double support; `leftWeightForSupport()` gives 1 / 0 / 0.5. Parameters::hip_yaw_pitch_blend
// is the weight used by the overload without an explicit weight. While walking straight (no foot yaw)
// both ideal values are ≈ 0 and the residual vanishes.
//
// Degenerate and unreachable targets (fail soft, never NaN, never outside jointLimit()):
//  * NaN/Inf anywhere in the target → the zero (straight) leg; reachable = false, limited = true,
//    position_error = rotation_error = +∞ (unknown). In the two-leg solve the other leg alone then
//    sets HipYawPitch.
//  * Ankle farther from the hip than Thigh + Tibia → the target is pulled toward the hip onto the
//    max-length sphere (straight knee); closer than the knee's bending limit allows → pushed out.
//  * Any angle outside its limit → clamped (limited = true).
//  position_error / rotation_error are then measured by forward kinematics of the returned angles.
//
// Per-call work is bounded (a few dozen trig calls), noexcept, no allocation.
#pragma once

#include "naowalk/robot_model.hpp"
#include "naowalk/types.hpp"

#include <Eigen/Geometry>

namespace naowalk {

/// The six angles of one leg [rad] (Nao names; for the right leg hip_yaw_pitch is the shared motor).
struct LegAngles {
  double hip_yaw_pitch = 0.0;
  double hip_roll = 0.0;
  double hip_pitch = 0.0;
  double knee_pitch = 0.0;
  double ankle_pitch = 0.0;
  double ankle_roll = 0.0;
};

class LegKinematics {
 public:
  /// | name                 | unit | default  | meaning                                                    |
  /// |----------------------|------|----------|------------------------------------------------------------|
  /// | hip_yaw_pitch_blend  | –    | 0.5      | left-leg weight w of the HipYawPitch blend for the overload |
  /// |                      |      |          | without an explicit weight; must be in [0, 1]               |
  /// | hip_offset_y         | m    | 0.050    | torso → hip point, ±y; in [0, 0.5]                          |
  /// | hip_offset_z         | m    | 0.085    | torso → hip point, −z; in [0, 0.5]                          |
  /// | thigh_length         | m    | 0.100    | HipPitch → KneePitch; in (0.01, 0.5]                        |
  /// | tibia_length         | m    | 0.1029   | KneePitch → AnklePitch; in (0.01, 0.5]                      |
  /// | foot_height          | m    | 0.04519  | AnkleRoll → sole point; in [0, 0.5]                         |
  /// Lengths default to robot_model.hpp (nao::k…); the only reason to change them is calibration.
  struct Parameters {
    double hip_yaw_pitch_blend = 0.5;
    double hip_offset_y = nao::kHipOffsetY;
    double hip_offset_z = nao::kHipOffsetZ;
    double thigh_length = nao::kThighLength;
    double tibia_length = nao::kTibiaLength;
    double foot_height = nao::kFootHeight;
  };

  /// Default parameters (the Nao's lengths, blend 0.5).
  LegKinematics();
  /// Throws std::invalid_argument naming the parameter and its limit.
  explicit LegKinematics(const Parameters& p);

  const Parameters& parameters() const noexcept { return p_; }

  /// Sole pose (kFootHeight below AnkleRoll, torso orientation at the zero pose) relative to the
  /// torso. Angles are used as given (no clamping); non-finite angles are treated as 0.
  Eigen::Isometry3d forward(Side side, const LegAngles& a) const noexcept;

  struct LegSolution {
    LegAngles angles;              ///< within jointLimit() (right leg: hip_yaw_pitch uses LHipYawPitch's)
    bool reachable = false;        ///< the target lies in the workspace, was finite, and needed no clamping
    bool limited = false;          ///< some angle was clamped to its joint limit (or the input was NaN/Inf)
    double position_error = 0.0;   ///< |p_fk − p_target| of the sole point [m]
    double rotation_error = 0.0;   ///< angle of R_fkᵀ·R_target [rad]
    double yaw_residual = 0.0;     ///< ψ: foot yaw about its sole normal left by a fixed HipYawPitch [rad]
  };

  /// Analytic 6-DoF IK of one leg for a sole pose relative to the torso (exact when reachable).
  LegSolution inverse(Side side, const Eigen::Isometry3d& sole_in_torso) const noexcept;

  /// 5-DoF IK of one leg with HipYawPitch fixed to `hip_yaw_pitch` (clamped to its limit): sole
  /// position and sole normal exact when reachable, the foot yaw error is reported as yaw_residual.
  LegSolution inverseWithHipYawPitch(Side side, const Eigen::Isometry3d& sole_in_torso,
                                     double hip_yaw_pitch) const noexcept;

  /// The HipYawPitch value that lets this leg reach `sole_in_torso` exactly (unclamped; 0 for a
  /// non-finite target). Targets outside the leg's workspace are first pulled onto it.
  double idealHipYawPitch(Side side, const Eigen::Isometry3d& sole_in_torso) const noexcept;

  struct Solution {
    LegSolution left;
    LegSolution right;
    double hip_yaw_pitch = 0.0;        ///< the one value written to q[LHipYawPitch]
    double ideal_left = 0.0;           ///< left leg's ideal HipYawPitch h_L [rad]
    double ideal_right = 0.0;          ///< right leg's ideal HipYawPitch h_R [rad]
    double left_weight = 0.5;          ///< the weight w actually used (after clamping to [0, 1])
    /// max(|ψ_L|, |ψ_R|): the larger foot yaw error caused by sharing one HipYawPitch value [rad].
    double hip_yaw_pitch_residual = 0.0;
    bool reachable = false;            ///< both legs reachable (the yaw residual is reported separately)
    bool limited = false;              ///< either leg limited
  };

  /// Both legs with ONE HipYawPitch (LoLA index 7): ideal values, blend with weight `left_weight`
  /// (clamped to [0, 1]; NaN → Parameters::hip_yaw_pitch_blend), clamp to the limit, re-solve each
  /// leg's other five joints with it. Writes q[7..17] (LHipYawPitch … RAnkleRoll), nothing else.
  Solution inverse(const Eigen::Isometry3d& left_sole, const Eigen::Isometry3d& right_sole,
                   double left_weight, JointArray& q) const noexcept;
  /// Same, with w = Parameters::hip_yaw_pitch_blend.
  Solution inverse(const Eigen::Isometry3d& left_sole, const Eigen::Isometry3d& right_sole,
                   JointArray& q) const noexcept;

  /// The recommended weight for a support phase: Left → 1, Right → 0, Double → 0.5.
  static constexpr double leftWeightForSupport(Support s) noexcept {
    return s == Support::Left ? 1.0 : (s == Support::Right ? 0.0 : 0.5);
  }

  /// Read one leg's six angles from / write them into a JointArray (LoLA indices; the right leg's
  /// hip_yaw_pitch is read from and written to index 7, the shared motor).
  static LegAngles legAngles(const JointArray& q, Side side) noexcept;
  static void setLegAngles(JointArray& q, Side side, const LegAngles& a) noexcept;

 private:
  Parameters p_;
};

}  // namespace naowalk
