// naowalk — AngularVelocityController (paper §4.1, Eq. 7, Fig. 4) and LateralPhaseBounds (Fig. 5).
//
// Eq. 7:  y_c = −K_c θ,  θ = estimated sole angle (StateEstimator: by default the support sole's own
// angle from the IMU and the measured legs; sole_angle_source 0 is the paper's lag-aligned form, the
// measured torso roll minus the torso roll commanded `lag` cycles before, paper-notes.md §2).
//
// Phase lead (not in the paper): while standing y_c = −K_c (θ + τ_d θ̇). On the simulated Nao the
// proportional yield acts through the MPC after the 40 ms lag and arrives about half a rocking period
// (≈ 0.45 s) late; the lead restores the phase paper §4.1 asks for (FZMP away from the rotation axis while
// θ grows, toward it while θ shrinks): tilt-release rebound reduction 0.24 → 0.79
// (tools/experiments/experiments.md). While walking the lead is walking_rate_time (0.15 s): on the calibrated
// simulated Nao (compliant joints with gear play) the robot rocks on its sole edges at the step frequency with
// about 2.5 times the commanded sway; Eq. 7 alone acts on that rocking half a period late and made it worse
// (torso roll 0.081 rad on the spot against 0.050 open loop), the lead damps it (0.026 rad; forward 0.3 m/s
// 0.022 against 0.070 rad; sideways 0.2 m/s walked at 0.166 against 0.117 m/s).
//
// Sign convention. θ is signed in the lateral plane: θ > 0 when the sole has rotated so that the robot
// leans toward +y (left). The offset y_c [m] is added to the lateral CoM position of the state the lateral
// MPC sees (fused_state = [y + y_c, ẏ, ÿ]). With the MPC law u = Σ G p − Kx x̂ and Kx(0) > 0, a lean to +y
// (θ > 0, y_c < 0) makes the MPC believe the CoM is further right than it is and accelerate it to +y:
// the yielding motion "away from the pushing force" of paper §4.1, which shifts the fictitious ZMP away
// from the rotation axis while θ grows and toward it while θ shrinks (Fig. 3).
//
// How the engine uses it (Fig. 4): the MPC keeps its own commanded state x̂ (its integrator). Each cycle
//   out = avc.update({θ, x̂, support sole y, support side})
//   u   = mpc.jerk(out.fused_state, reference)          // the offset only enters the feedback law
//   x̂   = avc.bound(mpc.advance(x̂, u), support y, side) // the commanded state is bounded (Fig. 5)
// The offset is not integrated into x̂: it is a function of the current θ (not accumulating), so y_c = 0
// whenever the sole is flat. The lag alignment lives in θ (the commanded torso roll is delayed by the lag
// before the difference is formed), which is what the paper's "delay the actuator commands before fusing"
// requires; `delayed_state` (x̂ of `lag` cycles ago) is output for comparison with the measured CoM.
//
// LateralPhaseBounds (Fig. 5). In the outward coordinate of the support foot, u = σ(y − y_foot) with
// σ = +1 on the left foot and −1 on the right (u > 0 toward the outer sole edge), with ω = √(g/h):
//   position   −inner_reach ≤ u ≤ outer_edge     the CoM may not pass beyond the outer sole edge (from
//                                                 there no ZMP inside the sole can return it) nor beyond
//                                                 the far edge of the other foot
//   capture    −inner_reach ≤ u + u̇/ω ≤ outer_edge   the capture point stays where a ZMP inside the support
//                                                 polygon (outer edge of this sole … outer edge of the other
//                                                 foot) can bring the CoM to rest
//   velocity   |u̇| ≤ max_velocity
// Clamping moves the position into its interval first, then the velocity into the intersection of the
// capture and velocity intervals (never empty: it always contains 0 once the position is inside). The
// acceleration is left untouched. Each clamp is reported.
//
// Parameters (LateralPhaseBounds::Parameters)
// | name         | unit | default | meaning                                                            |
// |--------------|------|---------|--------------------------------------------------------------------|
// | com_height   | m    | 0.255   | h, ω = √(g/h) of the capture point                                  |
// | gravity      | m/s² | 9.81    | g                                                                  |
// | outer_edge   | m    | 0.050   | support sole centre → outer edge (src/sim/model/README.md §3.1: 50.0 mm) |
// | inner_reach  | m    | 0.150   | how far inward the CoM / capture point may go: nominal foot         |
// |              |      |         | separation 0.10 m + the other sole's outer edge 0.05 m              |
// | max_velocity | m/s  | 1.0     | |u̇| limit (an order above nominal ≈ 0.1 m/s)                       |
//
// Parameters (AngularVelocityController::Parameters)
// | name       | unit  | default | meaning                                                              |
// |------------|-------|---------|----------------------------------------------------------------------|
// | gain       | m/rad | 0.5     | K_c of Eq. 7 (paper §5), while walking                               |
// | standing_gain | m/rad | 0.8  | K_c while standing. On the calibrated simulated Nao (compliant joints, ~2 cycles |
// |            |       |         | more lag) the paper's 0.5 with τ_d 0.2 s cut the tilt-release rebound by 0.73 only; |
// |            |       |         | 0.8 with τ_d 0.1 s cuts it by 1.0 and settles in 0.32 s (paper, real Nao: 0.88, 1.25 s) |
// | max_offset | m     | 0.10    | |y_c| limit (one sole width; 0.05 cost 0.2 of tilt-release reduction) |
// | rate_time  | s     | 0.1     | standing: phase lead τ_d, y_c = −K_c (θ + τ_d θ̇) (0: Eq. 7 alone)    |
// | walking_rate_time | s | 0.15 | the same while walking (damps the gait's own rocking, see above)     |
// | lag_cycles | –     | 4       | system lag (paper §4.1: 4 cycles of 10 ms), for `delayed_state`      |
// | bounds     |       |         | LateralPhaseBounds::Parameters, applied to fused and commanded state |
#pragma once

#include <naowalk/types.hpp>

#include <Eigen/Core>

#include <array>

namespace naowalk {

/// What a phase-space clamp did.
struct PhaseBoundReport {
  bool position_clamped = false;  ///< the lateral position was outside [−inner_reach, outer_edge]
  bool velocity_clamped = false;  ///< the velocity violated the capture-point or |u̇| bound
  double position_excess = 0.0;   ///< m, clamped − original position along +y (0 if not clamped)
  double velocity_excess = 0.0;   ///< m/s, clamped − original velocity along +y
  bool any() const noexcept { return position_clamped || velocity_clamped; }
};

class LateralPhaseBounds {
 public:
  struct Parameters {
    double com_height = 0.255;
    double gravity = kGravity;
    double outer_edge = 0.050;
    double inner_reach = 0.150;
    double max_velocity = 1.0;
  };

  LateralPhaseBounds();  ///< default Parameters
  explicit LateralPhaseBounds(const Parameters& p);

  /// Clamp a lateral CoM state [y, ẏ, ÿ] (odometry / support-foot-aligned lateral axis) for the support
  /// foot at lateral position `foot_y` on `side`. Non-finite components are replaced: position by the
  /// foot position, velocity and acceleration by 0 (reported as clamped). noexcept, no allocation.
  Eigen::Vector3d clamp(const Eigen::Vector3d& state, double foot_y, Side side,
                        PhaseBoundReport* report = nullptr) const noexcept;
  /// True if the state satisfies every bound (within 1e-12).
  bool contains(const Eigen::Vector3d& state, double foot_y, Side side) const noexcept;
  double omega() const noexcept { return omega_; }
  const Parameters& parameters() const noexcept { return params_; }

 private:
  Parameters params_;
  double omega_ = 0.0;
};

/// Inputs of one cycle.
struct AngularVelocityInput {
  double sole_angle = 0.0;  ///< θ [rad], lateral sign (θ > 0 leans toward +y), lag-aligned (StateEstimator)
  double sole_angle_rate = 0.0;  ///< dθ/dt [rad/s] (the phase lead; torso gyro, StateEstimator)
  Eigen::Vector3d com_state = Eigen::Vector3d::Zero();  ///< commanded lateral CoM [y, ẏ, ÿ] of the MPC
  double support_y = 0.0;   ///< lateral position of the support sole centre [m], same axis as com_state
  Side support = Side::Left;
  bool enabled = true;      ///< false: y_c = 0 (open loop), bounds still applied and the lag line fed
  bool walking = false;     ///< selects walking_rate_time instead of rate_time
};

/// Outputs of one cycle (also telemetry).
struct AngularVelocityOutput {
  double offset = 0.0;          ///< y_c = −K_c θ after the |y_c| limit [m]
  double raw_offset = 0.0;      ///< −K_c θ before the limit [m]
  bool offset_limited = false;  ///< |−K_c θ| exceeded max_offset
  bool input_invalid = false;   ///< θ or the state was non-finite (θ treated as 0, state replaced)
  Eigen::Vector3d fused_state = Eigen::Vector3d::Zero();    ///< [y + y_c, ẏ, ÿ] bounded: feed PreviewMpc::jerk
  Eigen::Vector3d delayed_state = Eigen::Vector3d::Zero();  ///< com_state of lag_cycles ago
  PhaseBoundReport bounds;      ///< what the clamp of the fused state did
};

class AngularVelocityController {
 public:
  struct Parameters {
    double gain = 0.5;
    double standing_gain = 0.8;
    double max_offset = 0.10;
    double rate_time = 0.1;
    double walking_rate_time = 0.15;
    int lag_cycles = 4;
    LateralPhaseBounds::Parameters bounds;
  };
  static constexpr int kMaxLag = 32;

  AngularVelocityController();  ///< default Parameters
  explicit AngularVelocityController(const Parameters& p);

  /// Forget the lag history (fills it with `state`).
  void reset(const Eigen::Vector3d& state = Eigen::Vector3d::Zero()) noexcept;

  /// Eq. 7 and the fusion with the MPC state. noexcept, no allocation, never NaN.
  AngularVelocityOutput update(const AngularVelocityInput& in) noexcept;

  /// Bound a commanded state in phase space (Fig. 5): use on the MPC's next state.
  Eigen::Vector3d bound(const Eigen::Vector3d& state, double support_y, Side side,
                        PhaseBoundReport* report = nullptr) const noexcept {
    return bounds_.clamp(state, support_y, side, report);
  }

  const LateralPhaseBounds& phaseBounds() const noexcept { return bounds_; }
  const Parameters& parameters() const noexcept { return params_; }

 private:
  Parameters params_;
  LateralPhaseBounds bounds_;
  std::array<Eigen::Vector3d, kMaxLag + 1> history_{};
  int head_ = 0;
};

}  // namespace naowalk
