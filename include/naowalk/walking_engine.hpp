// WalkingEngine — one control cycle of the Nao walk (src/design.md "The library"):
//
//   planner → ZMP reference → preview MPC (x and y) → swing foot → torso placement → leg IK → MotorCommand
//
// plus a Telemetry struct holding every intermediate signal of the cycle. The lateral balance controllers of
// the paper (§4: angular-velocity control, step-timing control) plug in at two points, both marked in the
// implementation: the CoM state the lateral MPC sees, and the time until the support exchange.
//
// Real-time contract: the constructor allocates and validates (throws std::invalid_argument with the name of
// the offending parameter); `step()` never allocates, never throws, does no I/O and has bounded work.
//
// Frames: `odometry` (world-fixed, ground plane z = 0, x forward at start), `torso` (Nao torso frame), `sole`
// (45.19 mm below AnkleRoll, the foot frame on the ground). The engine keeps its own clock t_k = k·cycle_time.
#pragma once

#include "naowalk/angular_velocity_controller.hpp"
#include "naowalk/footstep_planner.hpp"
#include "naowalk/joint_play_estimator.hpp"
#include "naowalk/leg_kinematics.hpp"
#include "naowalk/preview_mpc.hpp"
#include "naowalk/sagittal_balance.hpp"
#include "naowalk/state_estimator.hpp"
#include "naowalk/step_location_controller.hpp"
#include "naowalk/step_timing_controller.hpp"
#include "naowalk/swing_foot_trajectory.hpp"
#include "naowalk/swing_lift_adaptation.hpp"
#include "naowalk/types.hpp"
#include "naowalk/zmp_reference.hpp"

#include <Eigen/Geometry>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace naowalk {

/// The four configurations the paper compares (§5), and `Full`: both of the paper's controllers plus the
/// step location control (step_location_controller.hpp, beyond the paper). Switchable at run time.
enum class BalanceMode : std::uint8_t { Open = 0, AngularVelocity = 1, StepTiming = 2, Both = 3, Full = 4 };
/// Every configuration, in the order above (sweeps and tables iterate this).
inline constexpr std::array<BalanceMode, 5> kBalanceModes{BalanceMode::Open, BalanceMode::AngularVelocity,
                                                          BalanceMode::StepTiming, BalanceMode::Both,
                                                          BalanceMode::Full};
const char* balanceModeName(BalanceMode m);
/// The names of kBalanceModes joined for messages: balanceModeList("|") is "open|avc|timing|both|full",
/// balanceModeList(", ", " or ") is "open, avc, timing, both or full" (allocates: not for the control cycle).
std::string balanceModeList(const char* separator, const char* last_separator = nullptr);
/// Parse "open", "avc", "timing", "both", "full"; returns false (and leaves `out`) on anything else.
bool parseBalanceMode(const char* text, BalanceMode& out);
/// The configuration with this enum value (the LoLA/API call's number); false (and `out` left) outside kBalanceModes.
constexpr bool balanceModeOf(int value, BalanceMode& out) {
  if (value < 0 || value >= static_cast<int>(kBalanceModes.size())) return false;
  out = kBalanceModes[static_cast<std::size_t>(value)];
  return true;
}
/// Which controllers a configuration switches on.
constexpr bool usesAngularVelocityControl(BalanceMode m) {
  return m == BalanceMode::AngularVelocity || m == BalanceMode::Both || m == BalanceMode::Full;
}
constexpr bool usesStepTiming(BalanceMode m) {
  return m == BalanceMode::StepTiming || m == BalanceMode::Both || m == BalanceMode::Full;
}
constexpr bool usesStepLocation(BalanceMode m) { return m == BalanceMode::Full; }

/// Everything the engine computed in one cycle (plain data, for logs, plots and replay).
struct Telemetry {
  std::uint64_t cycle = 0;       ///< cycles since construction/reset
  double time = 0.0;             ///< s, engine clock
  Support support = Support::Double;  ///< who carries the robot now (Double inside the double-support share)
  double time_to_exchange = 0.0;      ///< s until the current step's touchdown (∞ standing → large value)
  Eigen::Vector2d zmp_reference = Eigen::Vector2d::Zero();  ///< p_{k+1} fed to the MPCs [m], odometry
  Eigen::Vector2d zmp = Eigen::Vector2d::Zero();            ///< ZMP of the cart-table state after the update [m]
  Eigen::Vector3d com_x = Eigen::Vector3d::Zero();  ///< commanded sagittal CoM state [x, ẋ, ẍ], odometry
  Eigen::Vector3d com_y = Eigen::Vector3d::Zero();  ///< commanded lateral CoM state [y, ẏ, ÿ], odometry
  double com_z = 0.0;                               ///< commanded CoM height [m]
  Eigen::Vector2d jerk = Eigen::Vector2d::Zero();   ///< MPC jerk per axis [m/s³]
  Eigen::Vector3d left_foot = Eigen::Vector3d::Zero();   ///< sole position [m], odometry
  Eigen::Vector3d right_foot = Eigen::Vector3d::Zero();  ///< sole position [m], odometry
  double left_yaw = 0.0, right_yaw = 0.0;                ///< sole yaw [rad], odometry
  Pose2 torso;                       ///< commanded torso ground projection and yaw, odometry
  Pose2 odometry;                    ///< the robot's pose estimate: `torso` corrected by the gyro's heading
  double heading_error = 0.0;        ///< rad, measured − commanded heading (lag-aligned), integrated gyro
  double torso_height = 0.0;         ///< torso origin above the ground [m]
  double com_placement_residual = 0.0;  ///< |CoM(joints) − CoM(MPC)| after torso placement [m]
  bool ik_unreachable = false;       ///< a foot target was clamped to the reachable set
  bool ik_limited = false;           ///< a joint limit was applied
  double hip_yaw_pitch_residual = 0.0;  ///< rad, from the one-motor HipYawPitch blend
  bool request_clipped = false;      ///< the walk request exceeded the step box
  WalkRequest request_applied;       ///< the last changed request as the planner applies it (scaled into its speed region)
  bool request_rejected = false;     ///< the walk request was NaN/Inf and ignored
  BalanceMode balance = BalanceMode::Open;

  // Lateral balance (paper §4). The component outputs are kept whole: every signal of Figs. 5–8.
  EstimatedState estimate;          ///< orientation, contacts, sole angle θ, measured CoM, fault flags
  AngularVelocityOutput avc;        ///< y_c = −K_c θ (Eq. 7), fused state, phase-space clamp report
  PhaseBoundReport commanded_bounds;  ///< the clamp of the commanded lateral state (Fig. 5)
  StepTimingDecision timing;        ///< Δt_sch, Δt_smin, Δt_s, E_sw, delay and its reason (Fig. 7)
  SagittalBalance::Output sagittal;  ///< the pitch gyro feedback at the support ankle and hip (not in the paper)
  StepLocationController::Output location;  ///< capture-point error and the swing target's correction (`full`)
  Pose2 location_target;            ///< the current step's swing target relative to its support foot, after it
  bool timing_active = false;       ///< the rule was evaluated this cycle (single support, mode on)
  double step_stretch = 0.0;        ///< s of delay added to the current step so far
  double target_energy = 0.0;       ///< E_t in use [m²/s²]
  bool target_energy_calibrated = false;  ///< E_t measured on this robot's nominal gait
  double swing_height_measured = 0.0;  ///< m, swing sole above the support sole, FK of the measured joints
  double lift_extra = 0.0;             ///< m, lift added to swing.step_height (SwingLiftAdaptation + push lift)
  JointPlayEstimator::Output play;     ///< tracking error of the leg joints and the worn-joints verdict
};

/// The engine's step-timing parameters: the paper's, with halfway_fraction 0.30 (WalkingEngine::Parameters::timing).
inline StepTimingController::Parameters engineTiming() {
  StepTimingController::Parameters t;
  t.halfway_fraction = 0.30;
  return t;
}

class WalkingEngine {
 public:
  /// Engine parameters (each component documents its own table in its header).
  ///
  /// | name | unit | default | meaning |
  /// |---|---|---|---|
  /// | cycle_time | s | 0.01 | control period T; the MPC gains are derived from it at construction |
  /// | com_height | m | 0.255 | CoM height h above the soles (paper §5); the cart-table model and IK use it |
  /// | torso_pitch | rad | 0.0 | constant forward lean of the torso |
  /// | lag_cycles | cycles | 4 | command→measurement lag (paper §4.1), given to the estimator and the AVC |
  /// | leg_stiffness | 0..1 | 0.8 | stiffness of the leg joints while walking |
  /// | arm_stiffness | 0..1 | 0.3 | stiffness of arms and head |
  /// | com_placement_iterations | – | 2 | fixed-point iterations placing the torso under the MPC CoM (residual ≤ 0.2 mm) |
  /// | mpc.* | | | PreviewMpc::Parameters (r_over_q, horizon; T and h come from above) |
  /// | planner.* | | | FootstepPlanner::Parameters |
  /// | zmp.* | | | ZmpReference::Parameters |
  /// | swing.* | | | SwingFootTrajectory::Parameters (engine defaults step_height 0.013 m, travel_share 0.8, rise_share 0.3, see below) |
  /// | lift.* | | | SwingLiftAdaptation::Parameters (the measured lift raises the commanded one) |
  /// | play.* | | | JointPlayEstimator::Parameters (the worn-joints verdict, engine step 2b; cycle_time from above) |
  /// | kinematics.* | | | LegKinematics::Parameters |
  /// | estimator.* | | | StateEstimator::Parameters (cycle_time is taken from above) |
  /// | avc.* | | | AngularVelocityController::Parameters (bounds.com_height from above) |
  /// | timing.* | | | StepTimingController::Parameters (com_height from above) |
  /// | calibration.* | | | TargetEnergyCalibrator::Parameters |
  /// | sagittal.* | | | SagittalBalance::Parameters (pitch gyro feedback at the support ankle and hip; the hip strategy) |
  /// | location.* | | | StepLocationController::Parameters (configuration `full`; com_height from above) |
  /// | target_energy_source | – | 2 | E_t of the step-timing rule: 0 = timing.target_energy as given, 1 = measured on |
  /// |  |  |  | the ideal cart-table gait at start-up, 2 = that, then re-measured on the robot's first nominal steps |
  struct Parameters {
    double cycle_time = 0.01;
    double com_height = 0.255;
    double torso_pitch = 0.0;
    double leg_stiffness = 0.8;
    double arm_stiffness = 0.3;
    int com_placement_iterations = 2;
    int lag_cycles = 4;  ///< command→measurement lag in cycles (paper §4.1); estimator and AVC share it
    PreviewMpc::Parameters mpc;
    FootstepPlanner::Parameters planner;
    ZmpReference::Parameters zmp;
    /// Step height 13 mm (B-Human's; the component's own default is 15 mm). Issue 6 had chosen 6 mm because
    /// a higher lift rocked the robot over its sole edges; that rocking came from lifting a foot that was
    /// still loaded (the weight shift lagged the feet), which zmp.lead_time now removes. With 6 mm the swing
    /// foot of the calibrated simulated Nao scuffed the floor at every step of a forward walk.
    /// Travel share 0.8: the foot is over its target a fifth of the swing before touchdown. The support leg
    /// sags under the robot's weight and the swing foot, 50 ms behind its command, touched down while still
    /// short of its target: steps came out 80 % long (backward 0.2 m/s walked at 0.163, sideways 0.2 at
    /// 0.167 m/s; with 0.8: 0.193 and 0.209 m/s).
    /// Rise share 0.3: the sole leaves the floor only 60–100 ms into the swing, as the weight moves off it; with
    /// the apex at mid-swing (0.5) it was then 2–3 mm high and the sagging support leg put it back on the floor:
    /// over 30 s at each of issue 13's eight speed targets (`both`) 46 of 850 steps touched the floor between the
    /// sole's lift-off (1 mm clear) and 0.05 s before the planned touchdown, in four of them (down to −1.5 mm;
    /// tools/experiments/swing-clearance.sh). With 0.3: 2 of 857, both turning right at 2 rad/s, and the walk
    /// tracks better (speed sweep, `both`: forward 0.32 m/s walked at 0.317 instead of 0.300, right 0.2 at 0.209
    /// instead of 0.181). The descent keeps the last half: descending in 0.3 as well left no step touching but
    /// cost 0.3–0.4 N·s of the swing-side push envelope.
    SwingFootTrajectory::Parameters swing{0.013, 0.8, 0.3};
    SwingLiftAdaptation::Parameters lift;
    JointPlayEstimator::Parameters play;
    LegKinematics::Parameters kinematics;
    StateEstimator::Parameters estimator;
    AngularVelocityController::Parameters avc;
    /// The paper's rule with one change: the halfway fraction is 0.30 instead of the paper's 0.45. The rule
    /// is evaluated at the jump of the ZMP reference (zmp.lead_time before the touchdown), where the CoM of
    /// the calibrated simulated Nao, 90 ms behind its command, has covered only 0.3–0.45 of the way on
    /// undisturbed steps: at 0.45 the rule delayed nearly every step at speed (forward 0.2 m/s: 0.134 m/s
    /// walked, 0.3 m/s fell; with 0.30: 0.181 and 0.269 m/s).
    StepTimingController::Parameters timing = engineTiming();
    TargetEnergyCalibrator::Parameters calibration;
    /// Sagittal gyro balance (sagittal_balance.hpp): part of the walk in every configuration, since the paper's
    /// four configurations differ in the lateral controllers only; `sagittal.enabled = false` switches it off.
    SagittalBalance::Parameters sagittal;
    StepLocationController::Parameters location;
    int target_energy_source = 2;
    /// `full` by default: a user who does not choose gets every balance controller (issue 14).
    BalanceMode balance = BalanceMode::Full;
  };

  WalkingEngine();  ///< paper defaults
  explicit WalkingEngine(const Parameters& p);

  /// Stand in double support at the odometry origin, CoM centred between the feet at rest.
  void reset() noexcept;

  /// One control cycle. The sensors feed the state estimator (always, for telemetry) and, depending on the
  /// balance mode, the angular-velocity and step-timing controllers.
  MotorCommand step(const SensorFrame& sensors, const WalkRequest& request) noexcept;

  const Telemetry& telemetry() const noexcept { return telemetry_; }
  const Parameters& parameters() const noexcept { return params_; }
  /// The joint angles of standing still (CoM at com_height, feet at the nominal separation).
  const JointArray& standingPose() const noexcept { return standing_pose_; }
  /// Switch the configuration at run time. The controllers only shape the MPC's feedback and the
  /// timing of future exchanges, so switching never makes the commands jump.
  void setBalanceMode(BalanceMode m) noexcept { balance_ = m; }
  BalanceMode balanceMode() const noexcept { return balance_; }
  /// Robot pose in the odometry frame (torso ground projection): the commanded torso motion, turned by the
  /// heading error the gyro measured (Telemetry::odometry). The commanded pose alone misses every slip of
  /// the feet on the floor: after 10 m at 0.3 m/s on the simulated Nao it was 0.185 rad and 1.4 m off.
  Pose2 odometry() const noexcept { return telemetry_.odometry; }
  /// True while steps are being made (false once standing in double support with no step planned).
  bool isWalking() const noexcept;

  const FootstepPlanner& planner() const noexcept { return planner_; }
  const PreviewMpc& mpcX() const noexcept { return mpc_x_; }
  const PreviewMpc& mpcY() const noexcept { return mpc_y_; }

 private:
  struct FeetPose {
    Eigen::Isometry3d left, right;  // soles in odometry
  };
  double pushLift(const Step& step) const noexcept;  ///< extra apex of this step's swing (push lift)
  FeetPose feetAt(double t) const noexcept;
  /// Place the torso so that the whole-body CoM lands on `com` (odometry) and solve the legs into `q`.
  /// Step 2 of the cycle: the state estimator fed with the forward kinematics of the measured joints.
  /// Returns the foot the estimate refers to (the support foot; standing: the one nearer the CoM).
  Side estimate(const SensorFrame& sensors, const Step& current, double t, bool walking) noexcept;
  /// Step 3: the step-timing rule for the current step; may stretch it (planner_.stretchCurrentStep).
  void timeExchange(const Step& current, double t) noexcept;
  /// Step 3b: step location control for the current step; may move its swing target
  /// (planner_.relocateCurrentStep) and re-plan the steps after it.
  void locateStep(const Step& current, double t) noexcept;
  /// How far the plan must reach at time t (the end of the ZMP preview).
  double planUntil(double t) const noexcept;
  /// The estimator's measured CoM (support ground frame), carried forward over the measurement lag on the
  /// LIPM about the support foot: position and velocity of the present, per axis; optionally also the lateral
  /// velocity of the same prediction from the inertial velocity (state_estimator.hpp).
  void measuredComNow(Eigen::Vector2d& position, Eigen::Vector2d& velocity,
                      double* inertial_lateral_velocity = nullptr) const noexcept;
  /// E_t of the ideal cart-table gait walking on the spot (the fallback before online calibration).
  double modelTargetEnergy() const;
  /// The odometry of the cycle from the commanded torso pose and the measured yaw rate.
  void updateOdometry(const EstimatedState& est) noexcept;
  void placeTorsoAndSolve(const Eigen::Vector3d& com, double torso_yaw, const FeetPose& feet,
                          double left_weight, JointArray& q) noexcept;

  Parameters params_;
  PreviewMpc mpc_x_, mpc_y_;
  FootstepPlanner planner_;
  ZmpReference zmp_;
  SwingFootTrajectory swing_;
  SwingLiftAdaptation lift_;
  JointPlayEstimator play_;
  LegKinematics kinematics_;
  StateEstimator estimator_;
  AngularVelocityController avc_;
  StepTimingController timing_;
  TargetEnergyCalibrator calibrator_;
  SagittalBalance sagittal_;
  StepLocationController location_;
  BalanceMode balance_;

  std::vector<double> ref_x_, ref_y_;  // the preview windows p_{k+1..k+N}, allocated once
  Eigen::Vector3d state_x_, state_y_;  // cart-table states [c, ċ, c̈]
  std::uint64_t cycle_ = 0;
  WalkRequest last_request_;
  double model_target_energy_ = 0.0;
  double calibrated_step_begin_ = -1.0;  // t_begin of the last step whose exchange energy was recorded
  double location_step_ = -1.0;  // t_begin of the step telemetry_.location belongs to (pushLift)
  JointArray standing_pose_{};
  JointArray arm_pose_{};
  Eigen::Vector3d upper_body_moment_ = Eigen::Vector3d::Zero();  // Σ m·c of torso, head, arms [kg·m]
  Eigen::Vector3d com_offset_torso_ = Eigen::Vector3d::Zero();  // CoM in torso frame, warm start
  // Odometry: the measured heading (gyro), the commanded headings of the last lag cycles (the gyro shows the
  // command lag_cycles later), the previous commanded torso position.
  double measured_heading_ = 0.0;
  std::array<double, StateEstimator::kMaxLag + 1> commanded_heading_{};  // lag_cycles ≤ kMaxLag (validated there)
  std::size_t heading_head_ = 0;
  Eigen::Vector2d last_torso_ = Eigen::Vector2d::Zero();
  Telemetry telemetry_;
};

/// Visit every engine parameter by its dotted name, for config files and documentation:
/// `v(name, value_ref, unit, description)` with value_ref a double&, int& or bool&.
template <class Visitor>
void visitParameters(WalkingEngine::Parameters& p, Visitor&& v);

}  // namespace naowalk

#include "naowalk/walking_engine_parameters.inl"
