// naowalk — StateEstimator: torso orientation, foot contact, sole angle and measured CoM (paper §4.1,
// paper-notes.md §2; src/design.md "The library", step 1).
//
// Decoupled from kinematics: the engine computes, by forward kinematics of the *measured* joints, the CoM
// and the support sole pose in the torso frame and passes them in `EstimatorInput` together with what it
// commanded. The estimator does the rest:
//
// * Torso roll/pitch: gyro integration (Euler-rate form) fused with the accelerometer tilt in a
//   complementary filter of time constant `accel_time_constant`; the accelerometer is used only while
//   ||a| − g| < accel_gate (it sees the body's own accelerations while walking). Initialisation takes the
//   mean tilt of `init_cycles` consecutive frames at rest (||a| − g| < still_accel and |ω| < still_gyro
//   on every axis): a single frame within accel_gate can still point anywhere while the robot bounces
//   (a simulated robot dropped on a sole edge gave 0.34 rad for a 0.1 rad tilt). Until then the gyro is
//   integrated from zero; if no run of resting frames comes within init_timeout_cycles, the first frame
//   within accel_gate initialises it (never left uninitialised on a robot that never rests). Gyro bias: a first-order
//   average of the gyro (`bias_time_constant`) while the engine says it stands still AND the IMU agrees
//   (|ω − b| < still_gyro, ||a| − g| < still_accel).
// * Foot contact per foot: total FSR force with hysteresis (on above `contact_on`, off below
//   `contact_off`), so grazing contacts do not flicker. Flat contact: in contact and all four sensors of the
//   foot ≥ `flat_sensor` for `flat_cycles` consecutive cycles, with |roll rate| < flat_rate.
// * Sole angle (paper §4.1): θ_raw = −(measured torso roll − torso roll commanded `lag_cycles` before), in
//   the lateral sign convention θ > 0 = leaning toward +y, the input of AngularVelocityController. A flat
//   contact of a foot sets that foot's zero (θ_zero[foot] = θ_raw): the sole is flat, so whatever θ_raw
//   shows then is drift or model offset. θ = θ_raw − θ_zero[support]. `sole_angle_outward` = sign(support)·θ
//   (> 0 tipping over the outer edge of the support foot).
//   `sole_angle_source` 1 (kinematic) measures the sole itself instead: θ_raw = −roll of the support sole
//   in the world, R(roll, pitch)·R_torso→sole from the FK of the *measured* joints. The paper's torso roll
//   counts every deflection of the leg servos under load as tipping (two roll joints in series yield
//   ≈ 0.04 rad under the weight on one sole edge on the simulated Nao), and keeps changing while the sole
//   already lies flat; the kinematic angle does not, and needs no command lag line (the soles are always
//   commanded flat, the encoders are sampled with the IMU).
// * Measured CoM relative to the support sole point in the `support ground` frame (origin at the support
//   sole point, z vertical up, x along the support sole's heading): rotated by the estimated roll/pitch,
//   low-pass filtered (`com_time_constant`), velocity by differentiation and low-pass
//   (`velocity_time_constant`). When the support foot changes the differentiator restarts in the new frame
//   (no velocity spike). The measurement at cycle k reflects the command of cycle k − lag, so the estimator
//   also delays the commanded CoM by `lag_cycles`: compare `com_odometry` with `commanded_com_delayed`
//   (the first-order filters add a further ≈ com_time_constant of lag, documented, not compensated).
// * Inertial CoM velocity (`com_velocity_inertial`, not in the paper): the differentiated, low-passed kinematic
//   velocity runs 20–50 ms behind a push — the support sole stays flat while the push starts to move the robot, and
//   the velocity filter adds its τ. Measured on the simulated Nao (walking on the spot, 2.4 N·s toward the swing side
//   0.15 s after an exchange, seed 1): 50 ms into the push the ground-truth lateral CoM velocity was −0.31 m/s, the
//   kinematic estimate −0.13, the inertial one −0.27. The accelerometer sees the push at once. A complementary
//   filter integrates the accelerometer (rotated by the estimated roll/pitch, gravity removed) and pulls the result
//   toward the kinematic velocity with time constant `inertial_velocity_time`: the kinematics set the level, the
//   accelerometer the fast part. It works on the accelerometer's own point, which sits ≈ 0.1 m above the CoM: the
//   kinematic CoM velocity is moved there by ω × (p_accel − c) before the blend and the result back by the same term,
//   so the torso's rotation (1 rad/s in a push, the gait's rocking) is not read as CoM motion. Level frame, turned
//   with the yaw rate; expressed in the support ground frame like `com_velocity`. A bad or stuck accelerometer is not
//   integrated (the estimate relaxes to the kinematic one); `inertial_velocity_time` 0 makes it the kinematic
//   velocity. Used by the step location controller's lateral correction only (step_location_controller.hpp).
// * Robustness: a non-finite or out-of-range gyro (|ω_i| > max_gyro) is not integrated (the orientation is
//   held); a bad accelerometer (|a_i| > max_accel) is not used; a bad FSR value holds that sensor's last good
//   value; a bad time step uses cycle_time; non-finite kinematics or commands hold their last good value.
//   Each raises its flag for the cycle. A stuck IMU (gyro and accelerometer, all six values, bit-identical
//   to the previous frame for ≥ stuck_cycles consecutive frames, i.e. more than stuck_cycles identical
//   frames in a row, HTWK's rule) is flagged; the orientation is rolled back to its value before the
//   repeated frames and held while stuck. Caution: a noise-free simulator standing still can produce
//   bit-identical IMU frames; add sensor noise there or set stuck_cycles = 0 (disabled).
//
// Frames and signs: torso frame x forward, y left, z up. roll = rotation about x (right-hand: > 0 tilts the
// torso's z axis toward −y, i.e. leans right), pitch about y (> 0 leans forward); R = Ry(pitch)·Rx(roll).
//
// Parameters
// | name                   | unit   | default | meaning                                                     |
// |------------------------|--------|---------|-------------------------------------------------------------|
// | cycle_time             | s      | 0.01    | nominal T (used when the sensor clock is bad)               |
// | max_dt_factor          | –      | 5       | a time step > max_dt_factor·T or ≤ 0 is bad → T is used      |
// | accel_time_constant    | s      | 2.0     | complementary filter τ (accelerometer weight T/(τ+T))        |
// | accel_gate             | m/s²   | 1.0     | accelerometer used only if ||a| − g| < accel_gate            |
// | bias_time_constant     | s      | 1.0     | gyro-bias averaging τ while standing still                   |
// | still_gyro             | rad/s  | 0.1     | |ω − b| below this (each axis) counts as still               |
// | still_accel            | m/s²   | 0.3     | ||a| − g| below this counts as still                         |
// | init_cycles            | –      | 3       | consecutive resting frames averaged to initialise the tilt, 1 … 50 |
// | init_timeout_cycles    | –      | 100     | after this many frames, initialise from any frame within accel_gate |
// | max_gyro               | rad/s  | 8.7     | valid gyro range per axis (≈ 500 °/s, src/sim/model/README.md §4) |
// | max_accel              | m/s²   | 40      | valid accelerometer range per axis (2 g sensor, margin)      |
// | max_fsr                | N      | 60      | valid FSR range [−fsr_tolerance, max_fsr] (25 N rated)       |
// | fsr_tolerance          | N      | 2       | negative FSR readings down to −fsr_tolerance are valid (0)   |
// | contact_on             | N      | 8       | foot force above which the foot is in contact                |
// | contact_off            | N      | 4       | foot force below which contact is lost (hysteresis)          |
// | flat_sensor            | N      | 1.5     | every sensor of the foot at least this → flat contact        |
// | flat_cycles            | –      | 5       | consecutive flat cycles before the sole-angle zero is reset   |
// | flat_rate              | rad/s  | 0.2     | |roll rate| must be below this for a reset                    |
// | lag_cycles             | –      | 4       | system lag (paper §4.1: 4 × 10 ms), 0 … 32                   |
// | com_time_constant      | s      | 0.01    | CoM position low-pass τ (0: none)                            |
// | velocity_time_constant | s      | 0.03    | CoM velocity low-pass τ (0: none)                            |
// | inertial_velocity_time | s      | 0.1     | com_velocity_inertial: τ of the pull toward the kinematic velocity, [0, 10] (0: the kinematic one) |
// | stuck_cycles           | –      | 5       | repeated identical IMU frames that flag a stuck IMU (0: off) |
// | sole_angle_source      | –      | 1       | θ from 0: the torso roll (paper), 1: the support sole (kinematic) |
#pragma once

#include <naowalk/robot_model.hpp>
#include <naowalk/types.hpp>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>

namespace naowalk {

/// What the engine computed this cycle (forward kinematics of the measured joints) and what it commanded.
struct EstimatorInput {
  /// Whole-body CoM in the torso frame [m], from the measured joint angles.
  Eigen::Vector3d com_torso = Eigen::Vector3d(0.0, 0.0, -0.08);
  /// Pose of the support sole frame (the sole point, x forward along the foot) in the torso frame, from the
  /// measured joint angles.
  Eigen::Isometry3d support_sole_torso = Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.05, -0.33));
  /// Position of the accelerometer in the torso frame [m]: the lever arm of the inertial CoM velocity.
  Eigen::Vector3d accelerometer_torso = nao::accelerometerPosition();
  /// Torso roll [rad] (right-hand about x, relative to the ground assuming flat soles) commanded this
  /// cycle; the estimator delays it by lag_cycles.
  double commanded_torso_roll = 0.0;
  /// Commanded CoM ground position (x, y) this cycle, odometry [m]; delayed by lag_cycles.
  Eigen::Vector2d commanded_com = Eigen::Vector2d::Zero();
  /// Commanded pose of the current support sole in odometry (to express the measured CoM there).
  Pose2 support_pose;
  Side support = Side::Left;   ///< the foot the sole angle and the measured CoM refer to
  bool double_support = false;
  bool standing = false;       ///< the engine is standing still: gyro-bias estimation allowed
};

/// The estimate after one cycle (also telemetry).
struct EstimatedState {
  double time = 0.0;  ///< s, sensor time (or the last good time + T)
  double dt = 0.0;    ///< s, time step used
  bool initialised = false;  ///< orientation initialised from a valid accelerometer frame

  // Orientation
  double roll = 0.0;   ///< torso roll [rad]
  double pitch = 0.0;  ///< torso pitch [rad]
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  ///< bias-corrected gyro [rad/s] (held if bad)
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();         ///< rad/s
  bool accel_used = false;    ///< the accelerometer corrected the tilt this cycle
  bool bias_updating = false; ///< standing still: the bias estimate moved this cycle

  // Sole angle (paper §4.1)
  double sole_angle = 0.0;          ///< θ [rad], lateral sign (> 0 leans toward +y), zero-corrected
  double sole_angle_outward = 0.0;  ///< sign(support)·θ: > 0 tipping over the support foot's outer edge
  double sole_angle_rate = 0.0;     ///< dθ/dt [rad/s]
  double sole_angle_raw = 0.0;      ///< θ before the zero correction [rad]
  std::array<double, 2> sole_zero{{0.0, 0.0}};  ///< zero of each foot (index Side) [rad]
  bool sole_zero_reset = false;     ///< a zero was reset this cycle

  // Contact (index by Side: 0 left, 1 right)
  std::array<double, 2> foot_force{{0.0, 0.0}};  ///< N, sum of the foot's 4 FSRs (sanitised)
  std::array<bool, 2> contact{{false, false}};   ///< with hysteresis
  std::array<bool, 2> flat{{false, false}};      ///< all four sensors loaded (this cycle)
  std::array<double, 8> fsr{};                   ///< sanitised FSR values [N]

  // CoM
  Eigen::Vector3d com = Eigen::Vector3d::Zero();           ///< measured CoM, support ground frame [m], filtered
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();  ///< its velocity [m/s], filtered
  /// (x, y) CoM velocity from the accelerometer, complementary to com_velocity [m/s], support ground frame (header)
  Eigen::Vector2d com_velocity_inertial = Eigen::Vector2d::Zero();
  Eigen::Vector2d com_odometry = Eigen::Vector2d::Zero();  ///< com (x, y) in odometry via support_pose
  Eigen::Vector2d commanded_com_delayed = Eigen::Vector2d::Zero();  ///< commanded CoM lag cycles ago, odometry
  Eigen::Vector2d commanded_com_delayed_support = Eigen::Vector2d::Zero();  ///< same, support ground frame
  double commanded_torso_roll_delayed = 0.0;               ///< rad

  // Robustness flags (this cycle)
  bool gyro_invalid = false;
  bool accel_invalid = false;
  bool fsr_invalid = false;
  bool time_invalid = false;
  bool input_invalid = false;  ///< a non-finite EstimatorInput field was replaced by its last good value
  bool imu_stuck = false;
  std::uint32_t imu_repeats = 0;  ///< consecutive IMU frames identical to their predecessor
  bool anyFault() const noexcept {
    return gyro_invalid || accel_invalid || fsr_invalid || time_invalid || input_invalid || imu_stuck;
  }
};

class StateEstimator {
 public:
  struct Parameters {
    double cycle_time = 0.01;
    double max_dt_factor = 5.0;
    double accel_time_constant = 2.0;
    double accel_gate = 1.0;
    double bias_time_constant = 1.0;
    double still_gyro = 0.1;
    double still_accel = 0.3;
    int init_cycles = 3;
    int init_timeout_cycles = 100;
    double max_gyro = 8.7;
    double max_accel = 40.0;
    double max_fsr = 60.0;
    double fsr_tolerance = 2.0;
    double contact_on = 8.0;
    double contact_off = 4.0;
    double flat_sensor = 1.5;
    int flat_cycles = 5;
    double flat_rate = 0.2;
    int lag_cycles = 4;
    double com_time_constant = 0.01;
    double velocity_time_constant = 0.03;
    double inertial_velocity_time = 0.1;
    int stuck_cycles = 5;
    int sole_angle_source = 1;
  };
  static constexpr int kMaxLag = 32;
  static constexpr int kMaxStuck = 60;

  StateEstimator();  ///< default Parameters
  explicit StateEstimator(const Parameters& p);

  /// Forget everything (orientation re-initialises from the next valid accelerometer frame).
  void reset() noexcept;

  /// One cycle. noexcept, no allocation, bounded work; every output finite.
  const EstimatedState& update(const SensorFrame& sensors, const EstimatorInput& in) noexcept;

  const EstimatedState& state() const noexcept { return state_; }
  const Parameters& parameters() const noexcept { return params_; }

 private:
  void updateOrientation(const SensorFrame& s, const EstimatorInput& in, double dt) noexcept;
  void updateContact(const SensorFrame& s) noexcept;
  /// Returns the support sole's heading in the level frame (the support ground frame's rotation).
  double updateCom(const EstimatorInput& in, const Eigen::Matrix3d& tilt, double dt) noexcept;
  void updateInertialVelocity(const SensorFrame& s, const EstimatorInput& in, const Eigen::Matrix3d& tilt,
                              double heading, double dt) noexcept;

  Parameters params_;
  EstimatedState state_;

  // lag line of the commanded torso roll and CoM (newest at head_)
  std::array<double, kMaxLag + 1> roll_cmd_{};
  std::array<Eigen::Vector2d, kMaxLag + 1> com_cmd_{};
  int head_ = 0;
  bool lag_primed_ = false;
  double last_roll_cmd_delayed_ = 0.0;

  // last good values
  double last_time_ = 0.0;
  bool have_time_ = false;
  Eigen::Vector3d last_gyro_raw_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_accel_raw_ = Eigen::Vector3d::Zero();
  bool have_imu_ = false;
  std::array<double, 8> fsr_good_{};
  EstimatorInput last_input_;

  // stuck-IMU roll-back history of (roll, pitch) before each cycle's integration
  std::array<Eigen::Vector2d, kMaxStuck + 1> orient_hist_{};
  int orient_head_ = 0;

  std::array<int, 2> flat_count_{{0, 0}};

  // initialisation: running sums of the resting frames in the current run, frames seen so far
  int init_run_ = 0;
  int init_seen_ = 0;
  Eigen::Vector3d init_sum_ = Eigen::Vector3d::Zero();

  // CoM differentiator
  bool have_com_ = false;
  Side com_side_ = Side::Left;
  Eigen::Vector3d com_raw_prev_ = Eigen::Vector3d::Zero();
  // inertial CoM velocity: the accelerometer point's (x, y) velocity in the level frame
  Eigen::Vector2d accel_point_velocity_ = Eigen::Vector2d::Zero();
  bool have_inertial_ = false;
};

}  // namespace naowalk
