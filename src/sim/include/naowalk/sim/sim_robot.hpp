// naowalk::sim::SimRobot — a simulated Nao V6 in MuJoCo 2.2: physics, position servos with stiffness
// as a torque limit, command→measurement delay, virtual sensors in raw LoLA conventions, pushes, and
// ground truth for metrics.
//
// Model: src/sim/model/nao.xml (all 25 LoLA joints with V6 ranges, URDF5 masses and inertias about the
// CoM, V6 head, shared HipYawPitch motor as an equality constraint, box soles with the real extent,
// collision primitives on every limb). Parameters: naowalk/sim/sim_parameters.hpp.
//
// Timing (one control cycle = one stepControlPeriod()):
//   frame n  = what sensors() returns after the n-th stepControlPeriod() since reset() (frame 0 after reset)
//   a command passed to setCommand() after reading frame n first affects frame n + delay_cycles:
//   it drives the servos from period n + 1 + (delay_cycles − 1 − sensor_delay_cycles) on, and the sample
//   taken at the end of a period is reported sensor_delay_cycles frames later.
//
// Sensors (RawSensors) are what LoLA reports (src/sim/model/README.md §4, src/module/README.md): accelerometer = gravity direction
// (z ≈ −9.81 upright; the negated proper acceleration at the IMU accelerometer position), gyroscope in
// rad/s about the torso axes (right-handed, V6), Angles = [AngleX roll, AngleY pitch] of the torso,
// FSR in kg in LoLA order, joint encoders (quantised) and the stiffness in force. Virtual FSRs: the sole
// contact forces (box-plane contacts exist only at the box corners) are reduced to a normal force and a
// centre of pressure in the sole frame, which is distributed bilinearly onto the four real FSR
// positions, so the readings sum to the normal force and reproduce the centre of pressure.
//
// Snapshots: State holds everything a run continues from (MuJoCo's state — qpos, qvel, act, ctrl, applied
// forces, the solver's warm start, time, warning counters — and the robot's own: command and sample delay
// lines, pending command, pushes, hold, fall flags, the noise generator). restoreState() recomputes the rest
// of mjData with mj_forward from it, which is what the end of every period does, so a restored robot
// continues bit-identically to the one the state was saved from (test_sim_snapshot). With
// SimParameters::snapshots, reset() keeps the settled state of each (pose, tilt) it settled (a few) and
// restores it instead of settling again.
//
// Thread safety: every SimRobot owns its own mjModel and mjData; different SimRobots may run in
// different threads (model loading is serialised internally).
//
// Per-cycle methods (setCommand, stepControlPeriod, sensors, truth, push) are noexcept and allocate
// nothing. If MuJoCo detects a numerical instability it resets its state; this is reported in
// GroundTruth::physics_warning and the robot counts as fallen.
#pragma once

#include "naowalk/sim/servo_model.hpp"
#include "naowalk/sim/sim_parameters.hpp"
#include "naowalk/types.hpp"

#include <Eigen/Geometry>

#include <array>
#include <memory>
#include <random>
#include <string>
#include <vector>

struct mjModel_;
struct mjData_;

namespace naowalk::sim {

/// Raw LoLA conventions and units (src/module/README.md); the device server copies these into packets.
struct RawSensors {
  std::array<float, 3> accelerometer{};  ///< m/s², gravity direction: z ≈ −9.81 upright
  std::array<float, 3> gyroscope{};      ///< rad/s about torso x, y, z
  std::array<float, 2> angles{};         ///< [AngleX roll, AngleY pitch] rad; AngleY > 0 leaning forward
  std::array<float, 8> fsr{};            ///< kg: L FL, FR, RL, RR, R FL, FR, RL, RR
  JointArray position{};                 ///< rad (hands 0..1), LoLA order
  JointArray stiffness{};                ///< 0..1, the stiffness in force (delayed with the command)
  double time = 0.0;                     ///< s, simulation time when this sample was taken
};

/// One robot–floor contact (ground truth).
struct ContactPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< world [m]
  double normal_force = 0.0;                           ///< N, along the floor normal
  int foot = -1;                                       ///< 0 left sole, 1 right sole, −1 another geom
};

inline constexpr int kMaxTruthContacts = 24;

/// Ground truth, for metrics only (a controller must not read it). World frame: z up, floor at z = 0.
struct GroundTruth {
  double time = 0.0;                                              ///< s
  Eigen::Isometry3d torso = Eigen::Isometry3d::Identity();        ///< torso frame in world
  Eigen::Vector3d torso_velocity = Eigen::Vector3d::Zero();       ///< m/s, torso origin, world
  Eigen::Vector3d torso_angular_velocity = Eigen::Vector3d::Zero();  ///< rad/s, world
  Eigen::Vector3d com = Eigen::Vector3d::Zero();                  ///< whole-robot CoM [m]
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();         ///< m/s
  Eigen::Vector2d zmp = Eigen::Vector2d::Zero();  ///< centre of pressure of the floor reaction (CoM xy if airborne)
  std::array<Eigen::Isometry3d, 2> sole{Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity()};
  std::array<double, 2> sole_roll{};   ///< rad, sole frame roll about world x (left, right)
  std::array<double, 2> sole_pitch{};  ///< rad
  std::array<double, 2> sole_clearance{};  ///< m, lowest corner of the sole box above the floor (≤ 0 touching)
  std::array<double, 2> foot_force{};  ///< N, vertical floor reaction on each sole
  std::array<bool, 2> foot_contact{};  ///< foot_force > contact.threshold
  double torso_tilt = 0.0;             ///< rad, angle between torso z-axis and world z
  std::array<ContactPoint, kMaxTruthContacts> contacts{};
  int contact_count = 0;               ///< robot–floor contacts listed in `contacts`
  bool fallen = false;                 ///< latched since reset(): tilt > fall_tilt or a non-sole geom hit the floor
  bool physics_warning = false;        ///< MuJoCo reported an instability (latched since reset())
};

/// A constant force applied to the torso during [start, start + duration).
struct Push {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< N, world frame
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< application point in the torso frame [m]
  double start = 0.0;                               ///< s (simulation time)
  double duration = 0.0;                            ///< s
};

class SimRobot {
 public:
  static constexpr int kMaxPushes = 16;
  static constexpr int kMaxDelay = 32;

  /// Loads the model; throws std::invalid_argument (bad parameter) or std::runtime_error (model).
  explicit SimRobot(const SimParameters& p, const std::string& model_path = defaultModelPath());
  /// The same, settled in `initial_pose` (= reset(initial_pose)) instead of defaultStandingPose(): one settle
  /// instead of two for a caller that resets to its own pose at once.
  SimRobot(const SimParameters& p, const std::string& model_path, const JointArray& initial_pose);
  ~SimRobot();
  SimRobot(const SimRobot&) = delete;
  SimRobot& operator=(const SimRobot&) = delete;

  /// Put the robot on the floor in `pose` (LoLA order; [7] drives both HipYawPitch joints), soles level
  /// and centred on the world origin, commands = pose at stiffness 1, clears pushes, re-seeds the noise.
  /// initial_roll = 0: hold the pose for settle_time, then time restarts at 0. initial_roll ≠ 0 [rad]:
  /// the whole robot is rotated about world x by that angle around the outer bottom edge of the sole it
  /// tilts onto (> 0 lifts the left side, the robot rests on the right sole's outer edge) and released
  /// and released at rest: a hand (see setHeld) holds it there for settle_time while the servos and the
  /// sole contacts take up the load — turning it further about the edge until the sole itself rests at
  /// initial_roll (the legs yield under the load) — then lets go and time restarts at 0. (Releasing it before the
  /// contacts carry the weight made the first ~0.15 s of accelerometer frames garbage: free fall for two
  /// frames, then 0.4–1.4 g in odd directions while the contact springs loaded.)
  void reset(const JointArray& pose, double initial_roll = 0.0);

  /// A hand holding the torso: while held, a stiff spring-damper wrench on the torso keeps its
  /// orientation and its horizontal position at the values they had when setHeld(true) was called; the
  /// height is free, so the weight rests on the sole contacts (the accelerometer reads gravity, the FSRs
  /// the weight). setHeld(false) releases it at rest. Used to hold a tilted robot on a sole edge while a
  /// controller warms up on real sensor frames (tilt-release).
  void setHeld(bool held) noexcept;
  bool held() const noexcept { return held_; }
  /// The hand lifts the robot `lift` m straight up (feet off the floor, at rest) and holds the torso's whole
  /// pose, height included, against gravity: the legs hang free, for joint identification in the air
  /// (joint-response). setHeld(false) releases it (it falls). Not for the control loop.
  void holdInAir(double lift);

  /// Joint targets and stiffness (LoLA order). Positions are clamped to the joint limits, stiffness to
  /// [0, 1]; a non-finite position keeps the previous target, a non-finite stiffness counts as 0.
  void setCommand(const JointArray& position, const JointArray& stiffness) noexcept;
  void setCommand(const MotorCommand& command) noexcept { setCommand(command.position, command.stiffness); }

  /// Schedule a push (simulation time). Returns false (and ignores it) if kMaxPushes are queued or an
  /// argument is not finite / duration ≤ 0. Forces of overlapping pushes add up.
  bool push(const Push& p) noexcept;
  /// Convenience: push at `height` [m] above the torso origin along the torso z-axis.
  bool push(const Eigen::Vector3d& force, double height, double start, double duration) noexcept;

  /// Advance one control period: apply the (delayed) command through the servos, pushes, physics.
  void stepControlPeriod() noexcept;

  /// Everything needed to continue a run (see "Snapshots" above). Copyable; a few kB.
  class State {
   public:
    State();
    ~State();
    State(const State&);
    State& operator=(const State&);
    bool empty() const noexcept;

   private:
    friend class SimRobot;
    struct Data;
    std::unique_ptr<Data> data_;
  };
  /// Save / restore the complete state (allocates; not for the control cycle). restoreState throws
  /// std::invalid_argument for an empty state or one of another model size.
  void saveState(State& out) const;
  void restoreState(const State& s);
  /// How many reset() calls were served from the settled-state cache (tests, benchmarks).
  int settleCacheHits() const noexcept { return settle_cache_hits_; }

  /// The frame of the latest period (delayed by sensor_delay_cycles), raw LoLA conventions.
  const RawSensors& sensors() const noexcept;
  GroundTruth truth() const noexcept;
  double time() const noexcept;
  double totalMass() const noexcept { return total_mass_; }
  int physicsStepsPerPeriod() const noexcept { return steps_per_period_; }
  const SimParameters& parameters() const noexcept { return params_; }

  /// Pose of a model body / site by name (tests, e.g. FK against the `l_sole` / `r_sole` sites).
  /// Throws std::invalid_argument for an unknown name. Not for the control loop.
  Eigen::Isometry3d bodyPose(const std::string& name) const;
  Eigen::Isometry3d sitePose(const std::string& name) const;

  /// The underlying MuJoCo model and data (read-only), e.g. for rendering.
  const mjModel_* model() const noexcept { return model_; }
  const mjData_* data() const noexcept { return data_; }

  /// Default model file: $NAOWALK_SIM_MODEL if set, else the path compiled in.
  static std::string defaultModelPath();

 private:
  struct Command {
    JointArray position{};
    JointArray stiffness{};
  };

  static constexpr double kHandLinearDamping = 150.0;  // N·s/m, the hand's damper (setHeld, holdInAir)
  static constexpr double kHandAngularDamping = 30.0;  // N·m·s/rad
  void applyParameters();
  void setFreeJointDamping(double linear, double angular) noexcept;
  void physicsPeriod(const Command& applied, bool forwarded) noexcept;
  /// mj_forward + mj_subtreeVel for the sampled state (end of a period, of reset(), restoreState()).
  void forwardSampled() noexcept;
  void sample(RawSensors& out) noexcept;
  void footForces(int foot, double& normal, Eigen::Vector2d& cop_local) const noexcept;
  bool nonSoleFloorContact() const noexcept;
  /// The 8 corners of a sole box in world coordinates (at the current kinematics).
  void soleCorners(int foot, Eigen::Vector3d out[8]) const noexcept;
  void updateFallen() noexcept;
  double gauss(double sd) noexcept;

  SimParameters params_;
  mjModel_* model_ = nullptr;
  mjData_* data_ = nullptr;
  int steps_per_period_ = 1;
  int command_delay_ = 0;
  double total_mass_ = 0.0;

  // model indices
  std::array<int, kJointCount> qpos_adr_{};
  std::array<int, kJointCount> dof_adr_{};
  int r_hyp_qpos_ = -1;
  int torso_body_ = -1;
  int floor_geom_ = -1;
  std::array<int, 2> sole_geom_{};
  std::array<int, 2> sole_site_{};
  int gyro_adr_ = -1;
  int accel_adr_ = -1;
  std::array<const ServoGroup*, kJointCount> servo_{};
  // FSR rectangle per foot in the sole frame: x_front, x_rear, y_left, y_right
  std::array<std::array<double, 4>, 2> fsr_box_{};

  // Settled states by start condition (SimParameters::snapshots), oldest first.
  struct SettledEntry;
  std::vector<SettledEntry> settled_;
  int settle_cache_hits_ = 0;

  // state — every member from here on is copied by saveState()/restoreState() (SimRobot::State::Data):
  // a new one must be added there, or a restored run diverges (test_sim_snapshot catches it).
  std::vector<double> forward_qpos_;       // qpos before the last mj_forward (it normalises the quaternion)
  std::vector<double> forward_warmstart_;  // qacc_warmstart the last mj_forward started from
  Command pending_{};
  std::array<Command, kMaxDelay + 1> commands_{};
  std::array<ServoState, kJointCount> servo_state_{};  // the servos' reference filters (servo_model.hpp)
  int command_head_ = 0;
  std::array<RawSensors, kMaxDelay + 1> samples_{};
  int sample_head_ = 0;
  std::array<Push, kMaxPushes> pushes_{};
  int push_count_ = 0;
  bool fallen_ = false;
  bool warning_ = false;
  bool held_ = false;
  Eigen::Matrix3d held_orientation_ = Eigen::Matrix3d::Identity();
  Eigen::Vector2d held_position_ = Eigen::Vector2d::Zero();
  double held_height_ = 0.0;   // holdInAir: torso height held [m]
  bool held_in_air_ = false;
  Eigen::Vector3d hold_pivot_ = Eigen::Vector3d::Zero();  // sole edge of a tilted reset
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

/// Knee-bent standing pose: knee 1.0 rad, hip and ankle pitch −0.5 rad (soles level under an upright
/// torso), arms hanging at the sides; CoM ≈ 0.26 m above the soles.
JointArray defaultStandingPose();

}  // namespace naowalk::sim
