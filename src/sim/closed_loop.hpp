// naowalk::sim::ClosedLoop — the fast in-process closed loop: SimRobot ⇄ WalkingEngine in lock-step,
// without sockets or threads, for experiments and regression tests (issue 6).
//
// One cycle k (the same conversions as the locomotion module, so what walks here walks there):
//
//   SimRobot::sensors() (RawSensors) → module::LolaSensorPacket → module::toSensorFrame(packet, k·T)
//   → WalkingEngine::step(frame, request) → module::toActuatorPacket → module::toMotorCommand (float32
//   on the way, like the wire) → SimRobot::setCommand → SimRobot::stepControlPeriod → ground truth.
//
// Sequence of a run (`run()`):
//   1. SimRobot::reset(engine standing pose) — the servos hold it for settle_time, then sim time 0.
//   2. Warm-up: `warmup` s of engine cycles standing (estimator initialised, gyro bias averaged), as
//      the module's ramp does; not part of the trace. The engine clock keeps running afterwards.
//   3. Scenario time 0: if initial_roll ≠ 0, SimRobot::reset(pose, initial_roll) tilts the robot onto a
//      sole's outer edge (settled held, contacts loaded). The warm-up then happens in the tilted pose
//      instead, with the simulated hand holding the torso (SimRobot::setHeld): `warmup` s of engine cycles
//      on the real sensor frames, in the run's configuration (hold_open_loop: in open loop, the
//      configuration starts at the release), then the hand lets go. (An instantaneous tilt of an engine
//      warmed up on the flat robot would be invisible to its gyro integration.)
//   4. `seconds` of cycles. The walk request is Stand before `walk_start` (< 0: never) and `walk` from it on
//      (WalkOnSpot by default; a velocity request walks: the speed sweep). A push is handed to the SimRobot when due (see LoopPush). A fall (GroundTruth::fallen)
//      ends the run `stop_after_fall` s later.
//   The fixed-pose reference (`fixed_pose = true`) runs no engine: the servos hold the standing pose.
//
// Resume points (SimParameters::snapshots): a run without a trace that has pushes keeps the state (robot,
// engine, loop) at the start of the cycle where a push is first scheduled after its triggering exchange (key:
// the config without the pushes' phase, impulse, direction, duration, height and without `seconds`) and where
// the first push is applied (key: the same with the phase). A later run of the same instance with an equal key
// continues from the latest such point — the cycles before it cannot depend on what the key leaves out — so
// a push-sweep bisection simulates the shared start of its runs once. Bit-identical to snapshots off
// (test_sim_resume).
//
// Support exchange: the cycle where the engine's time to exchange jumps up (a new step began). The
// support foot after an exchange is the new step's support leg (the foot that has just touched down).
//
// Trace rows (`LoopRow`) carry ground truth (CoM, ZMP, torso roll/rate, sole roll, foot forces) next to the
// engine telemetry (commanded CoM, support, step-timing signals, sole-angle estimate, AVC offset).
// The trace vector is reserved before the loop: the loop itself allocates nothing.
//
// LoopConfig fields:
// | name            | unit | default | meaning                                                          |
// |-----------------|------|---------|------------------------------------------------------------------|
// | engine          |      | paper   | WalkingEngine::Parameters (balance is overridden by `balance`)    |
// | balance         | –    | open    | BalanceMode of the run                                           |
// | fixed_pose      | bool | false   | no engine: servos hold the engine's standing pose (reference row) |
// | warmup          | s    | 1.0     | standing engine cycles before scenario time 0 (tilted: held frames), [0, 10] |
// | seconds         | s    | 6.0     | scenario length, (0, 120]                                        |
// | initial_roll    | rad  | 0       | ≠ 0: released tilted on a sole edge at time 0 (> 0: onto the right sole) |
// | hold_open_loop  | bool | false   | tilted: the engine runs open loop while held, the configuration from the release |
// | walk_start      | s    | 0       | walk (`walk`) from this scenario time; < 0: stand throughout     |
// | walk            |      | on spot | the request from walk_start on: WalkOnSpot, or Velocity (finite)  |
// | stop_after_fall | s    | 0.5     | simulated after a fall before the run ends, [0, 10]              |
// | record_trace    | bool | true    | keep one LoopRow per cycle                                       |
// | pushes          |      | none    | LoopPush list (at most SimRobot::kMaxPushes)                     |
#pragma once

#include "naowalk/sim/sim_parameters.hpp"
#include "naowalk/sim/sim_robot.hpp"
#include "naowalk/walking_engine.hpp"

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <utility>
#include <string>
#include <vector>

namespace naowalk::sim {

/// A push of the torso: constant force impulse/duration, horizontal, at `height` above the torso origin along
/// the torso z-axis. Its direction is fixed at the push start relative to the robot's heading there: the
/// ground-truth torso yaw (not the engine's odometry, whose drift would turn the push with the estimate's error;
/// walking straight from t = 0 the heading is ≈ 0). Lateral pushes act perpendicular to it, sagittal ones along it.
struct LoopPush {
  enum class Direction : std::uint8_t {
    Left,      ///< lateral: impulse > 0 toward the robot's left (+y of its heading), < 0 toward its right
    Support,   ///< lateral: |impulse| toward the side of the support foot at the push start
    Swing,     ///< lateral: |impulse| toward the side of the swing foot at the push start
    Forward,   ///< sagittal: |impulse| along the heading
    Backward,  ///< sagittal: |impulse| against the heading
  };
  double impulse = 1.0;    ///< N·s
  double duration = 0.1;   ///< s
  double height = kTorsoComHeight;  ///< m above the torso origin (default: the torso link's CoM)
  double time = 2.5;       ///< s scenario time: the start, or (after_exchange) the earliest exchange
  bool after_exchange = false;  ///< start `phase` s after the first support exchange at or after `time`
  double phase = 0.0;      ///< s
  Direction direction = Direction::Left;

  /// Torso link CoM above the torso origin in the model (nao.xml, URDF5 torso inertial z).
  static constexpr double kTorsoComHeight = 0.04342;
};
const char* directionName(LoopPush::Direction d) noexcept;
/// "left" | "support" | "swing" | "forward" | "backward" → d; false if `name` is none of them.
bool parsePushDirection(const std::string& name, LoopPush::Direction& d) noexcept;

struct LoopConfig {
  WalkingEngine::Parameters engine;
  BalanceMode balance = BalanceMode::Open;
  bool fixed_pose = false;
  double warmup = 1.0;
  double seconds = 6.0;
  double initial_roll = 0.0;
  bool hold_open_loop = false;
  double walk_start = 0.0;
  WalkRequest walk = WalkRequest::walkOnSpot();
  double stop_after_fall = 0.5;
  bool record_trace = true;
  std::vector<LoopPush> pushes;
};

/// One control cycle (after the physics of the cycle). World frame: z up, floor z = 0, feet centred on
/// the origin at the start (the engine's odometry frame coincides with it).
struct LoopRow {
  double time = 0.0;                                   ///< s, scenario time at the end of the cycle
  Eigen::Vector3d com = Eigen::Vector3d::Zero();       ///< ground-truth CoM [m]
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();  ///< m/s
  Eigen::Vector2d zmp = Eigen::Vector2d::Zero();       ///< ground-truth centre of pressure [m]
  Eigen::Vector2d com_cmd = Eigen::Vector2d::Zero();   ///< commanded CoM (x, y) [m] (engine)
  Eigen::Vector2d zmp_ref = Eigen::Vector2d::Zero();   ///< ZMP reference [m] (engine)
  double torso_roll = 0.0, torso_pitch = 0.0;          ///< rad, ground truth
  /// Ground-truth torso pose in the odometry frame at scenario time 0 (the torso's ground projection then; yaw
  /// unwrapped) [m, m, rad] (torso_track.hpp).
  Pose2 torso;
  double roll_rate = 0.0;   ///< rad/s, ground-truth torso angular velocity about world x
  double gyro_x = 0.0;      ///< rad/s, raw gyroscope x sent to the engine (delayed, noisy)
  std::array<double, 2> sole_roll{};    ///< rad, ground truth (left, right)
  std::array<double, 2> foot_force{};   ///< N, ground truth (left, right)
  std::array<double, 2> sole_z{};       ///< m, ground-truth height of each sole frame origin
  /// Ground-truth robot frame of the walk request (TraceRow::feet: the soles' midpoint and mean yaw, in the frame
  /// of `torso`) and the angle between the soles [rad].
  Pose2 feet;
  double feet_spread = 0.0;
  std::array<double, 2> foot_cmd_z{};   ///< m, commanded sole height (engine swing trajectory)
  std::array<double, 2> roll_error{};   ///< rad, HipRoll + AnkleRoll (command − measured), left/right
  int support = -1;                ///< engine phase: 0 left, 1 right, 2 double; −1 no engine
  bool exchange = false;           ///< a support exchange happened this cycle (a new step began)
  double time_to_exchange = 0.0;   ///< s, scheduled (engine)
  double dt_s = 0.0;               ///< s, Δt_s (centre pivot)
  double dt_s_min = 0.0;           ///< s, Δt_smin (outer-edge pivot)
  double delay = 0.0;              ///< s of delay added this cycle
  int delay_reason = 0;            ///< DelayReason as int
  double step_stretch = 0.0;       ///< s added to the current step so far
  double sole_angle = 0.0;         ///< θ estimate [rad]
  double avc_offset = 0.0;         ///< y_c [m]
  double push_force_y = 0.0;       ///< N, world y component of the applied push force (lateral: the push)
  bool fallen = false;             ///< ground truth, latched
};

struct LoopResult {
  bool fell = false;
  double fall_time = -1.0;     ///< s scenario time (−1: did not fall)
  double sim_seconds = 0.0;    ///< scenario seconds simulated
  double wall_seconds = 0.0;
  std::vector<LoopRow> trace;  ///< one row per cycle (record_trace)
  /// Pushes actually applied: start time [s] and world y force [N] (after resolving the direction; ≈ 0 for
  /// a sagittal push of a robot heading along x).
  std::vector<std::pair<double, double>> applied_pushes;
  std::vector<double> exchanges;  ///< s, scenario times of the support exchanges
  bool target_energy_calibrated = false;
  double target_energy = 0.0;     ///< E_t at the end of the run [m²/s²]
};

/// Runs closed-loop scenarios. One instance owns one SimRobot (one MuJoCo model and data): use one
/// instance per thread. Reusing an instance for many runs avoids reloading the model.
class ClosedLoop {
 public:
  /// Throws std::invalid_argument (bad parameter: names it) or std::runtime_error (model).
  explicit ClosedLoop(const SimParameters& sim = SimParameters(),
                      const std::string& model_path = SimRobot::defaultModelPath());
  ~ClosedLoop();
  ClosedLoop(const ClosedLoop&) = delete;
  ClosedLoop& operator=(const ClosedLoop&) = delete;

  /// One run with the simulator parameters given at construction. engine.cycle_time is set to the
  /// simulator's control period. Throws std::invalid_argument for an invalid config.
  LoopResult run(const LoopConfig& config);

  const SimRobot& robot() const noexcept { return *robot_; }
  const SimParameters& simParameters() const noexcept { return sim_; }
  /// Runs that continued from a resume point (SimParameters::snapshots; tests, benchmarks).
  int resumedRuns() const noexcept { return resumed_runs_; }

 private:
  struct RunState;
  struct ResumePoint;
  std::string prefixKey(const LoopConfig& c, bool without_phase) const;
  void remember(const std::string& key, const SimRobot::State& robot, const RunState& run);

  SimParameters sim_;
  std::string model_path_;
  std::unique_ptr<SimRobot> robot_;
  std::vector<ResumePoint> resume_;  // oldest first
  int resumed_runs_ = 0;
};

/// Validate a LoopConfig (throws std::invalid_argument naming the field and its limit).
void validate(const LoopConfig& c);

/// Trace as CSV (header + one line per row).
void writeTraceCsv(std::ostream& out, const std::vector<LoopRow>& trace);

}  // namespace naowalk::sim
