// naowalk::sim — scenarios: the simulated Nao, the device server, the locomotion module and a script
// (walk requests, pushes, initial conditions, balance configuration), run to a trace and metrics.
//
// One run (`runScenario`):
//   1. SimRobot::reset with the engine's standing pose (the module's ramp then has nothing to move).
//   2. Controller "module": a LocomotionModule starts in-process on its own threads and connects to the
//      SimDeviceServer's socket — the same socket code as the real robot — (or, `external`, a separately
//      started naowalk-module connects and is driven through its control socket). The warm-up cycles run
//      until the module reports `standing` (its stiffness/pose ramp); they are not part of the trace.
//      Controller "fixed": no module, the pose is held by the servos (a reference without any controller).
//   3. Scenario time 0: optional tilt (SimRobot::reset(pose, initial_roll): resting on a sole edge, released
//      at rest), then `seconds` of control cycles. Before each cycle due events are posted to the module's API
//      (lock-step: an API call posted before packet k is applied in cycle k, so runs stay deterministic) and
//      due pushes are handed to the SimRobot.
//   4. After the fall (ground truth) the run continues `stop_after_fall` s, then ends.
//
// Pushes: a constant force for `duration` at `height` above the torso origin (along the torso z-axis),
// horizontal, perpendicular to the robot's heading (the ground-truth torso yaw) at the push start; force = impulse / duration; impulse
// > 0 is toward the robot's left (+y of the torso heading). Direction "support" / "swing" turns the sign
// toward the side of the support / swing foot at the push start ("forward" / "backward": sagittal instead, impulse
// > 0 along / against the heading) (the foot that touched down at the last
// support exchange is the support foot). Start: `time`, or with `after_exchange` the first support exchange
// at or after `time` plus `phase`. A support exchange is the cycle where the engine's time to exchange jumps
// up (a new step began); without engine telemetry (external module) the ground-truth touchdown of the
// swing foot is used.
//
// Scenario files (`loadScenarioFile`) are JSON (*.json) or INI (anything else), read with
// Boost.PropertyTree. Every key is optional and defaults to `Scenario{}`'s value; unknown keys are an error.
//
//   JSON                                              INI
//   {                                                 [scenario]
//     "name": "my-push", "description": "...",          name = my-push
//     "controller": "module",      // module | fixed    controller = module
//     "balance": "both",           // open|avc|timing|both|full   balance = both
//     "seconds": 6, "initial_roll": 0.0,                seconds = 6
//     "stop_after_fall": 1.0,                           [event.1]
//     "events": [ {"time": 0, "action": "walk-on-spot"},   time = 0
//                 {"time": 3, "action": "move",              action = walk-on-spot
//                  "vx": 0.05, "vy": 0, "vtheta": 0},  [push.1]
//                 {"time": 5, "action": "stop"},         impulse = 1.0
//                 {"time": 4, "action": "balance", "mode": "avc"} ],   time = 2.5
//     "pushes": [ {"impulse": 1.0, "time": 2.5, "duration": 0.1,       [engine]
//                  "height": 0.0, "direction": "left",                  avc.gain = 0.5
//                  "after_exchange": false, "phase": 0.0} ],
//     "engine": { "avc.gain": 0.5 },   // WalkingEngine parameters by their visitParameters names
//     "module": { "ramp_time": 0.5 },  // LocomotionModule parameters by name
//     "faults": [ {"kind": "imu-nan", "time": 2.0, "cycles": 3},      [fault.1]
//                 {"kind": "late", "time": 3.0, "late_delay": 0.03},   kind = restart
//                 {"kind": "restart", "time": 4.0, "cycles": 20} ]     time = 4.0
//   }                                                                  cycles = 20
// Faults (device_server.hpp, FaultSpec): kind (imu-nan, imu-inf, joint-nan, joint-inf, imu-stuck, fsr-dropout,
// fsr-saturation, skip, late, duplicate, truncated, close, restart), time [s], cycles, late_delay [s],
// truncate_bytes; on the command line `--fault KIND@TIME[xCYCLES]` (repeatable).
// Event actions: walk-on-spot, move (vx m/s, vy m/s, vtheta rad/s), move-toward (x, y, theta in −1..1),
// stop, balance (mode), wake-up, rest. Push directions: left (sign of impulse as given), support, swing, forward,
// backward.
//
// Built-in scenarios (`builtinScenario`):
//   stand          module standing still, 5 s
//   walk-on-spot   module walking on the spot from t = 0, 6 s
//   walk           module walking forward at 0.05 m/s from t = 0, 8 s
//   push-stand     fixed pose, no controller; a lateral push (impulse from --push-impulse, default 2 N·s) at 0.5 s, 4 s
//   tilt-release   module standing, released tilted 0.1 rad onto the right sole's outer edge, 4 s (issue 6)
//   push-walk-on-spot  walk on the spot from t = 0, push 1 N·s at 2.5 s, 6 s (issue 6, Figs. 7–8)
//   soak           (issue 7) `seconds` (default 3600) of random segments of 5–20 s: walking on the spot (40 %),
//                  velocity requests uniform in the engine's whole speed box (45 %; speedBox, footstep_planner.hpp:
//                  −backward ≤ vx ≤ forward, |vy| ≤ sideways, |vθ| ≤ turn, drawn independently, so forward + turn
//                  and the other combinations occur), standing pauses (15 %), a push every 6–12 s (lateral
//                  ≤ 0.8 N·s, sagittal ≤ 0.8 N·s: below the open-loop envelope of 1.16 N·s measured walking on the
//                  spot); generated by soakScenario(seconds, seed, box)
//   random-walk    (issue 13) `seconds` (default 600) of seeded random velocity traffic: a new request every
//                  0.5–3 s (uniform), 5 % `stop`, 5 % a zero request (stops too), else `move` (vx, vy, vθ uniform
//                  in the speed box as above) or `move-toward` (x uniform in [−backward/forward, 1], y and θ in
//                  [−1, 1]: the same box through the module's normalised scale), half each; no pushes; generated
//                  by randomWalkScenario(seconds, seed, box). metrics.json: falls, missed_answers, requests.
#pragma once

#include "naowalk/module/locomotion_module.hpp"
#include "naowalk/sim/device_server.hpp"
#include "naowalk/sim/sim_parameters.hpp"
#include "naowalk/types.hpp"
#include "naowalk/walking_engine.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace naowalk::sim {

struct ScenarioEvent {
  enum class Action : std::uint8_t { WalkOnSpot, Move, MoveToward, Stop, Balance, WakeUp, Rest };
  double time = 0.0;  ///< s, scenario time
  Action action = Action::WalkOnSpot;
  double vx = 0.0, vy = 0.0, vtheta = 0.0;  ///< Move: m/s, m/s, rad/s; MoveToward: normalised −1..1
  BalanceMode balance = BalanceMode::Open;  ///< Balance
};
const char* actionName(ScenarioEvent::Action a) noexcept;

struct PushSpec {
  /// Forward / Backward: sagittal, along the heading (impulse > 0 forward / backward); the others are lateral.
  enum class Direction : std::uint8_t { Left, Support, Swing, Forward, Backward };
  double impulse = 1.0;      ///< N·s; > 0 toward the robot's left (Direction::Left), or toward the chosen side
  double duration = 0.1;     ///< s
  double height = 0.0;       ///< m above the torso origin along the torso z-axis
  double time = 2.5;         ///< s: start, or (after_exchange) the earliest time of the triggering exchange
  bool after_exchange = false;
  double phase = 0.0;        ///< s after the support exchange (after_exchange only)
  Direction direction = Direction::Left;
};

struct Scenario {
  enum class Controller : std::uint8_t { Module, Fixed };
  std::string name = "custom";
  std::string description;
  Controller controller = Controller::Module;
  BalanceMode balance = BalanceMode::Full;  // every balance controller unless the scenario chooses (issue 14)
  double seconds = 6.0;          ///< s of scenario time
  double initial_roll = 0.0;     ///< rad; ≠ 0: released tilted on a sole edge (> 0 onto the right sole)
  double stop_after_fall = 1.0;  ///< s simulated after the fall before the run ends
  std::vector<ScenarioEvent> events;
  std::vector<PushSpec> pushes;
  std::vector<std::pair<std::string, double>> engine_overrides;  ///< visitParameters name → value
  std::vector<std::pair<std::string, double>> module_overrides;  ///< visitModuleParameters name → value
  std::vector<FaultSpec> faults;  ///< injected by the device server (scenario times)
};

/// The soak (issue 7): `seconds` of random segments (see the built-in list above), reproducible from `seed`;
/// the velocity requests fill `box` (naowalk-sim passes speedBox of the run's engine parameters).
Scenario soakScenario(double seconds, std::uint64_t seed, const SpeedBox& box);
/// The random walk (issue 13): `seconds` of random requests in `box` (see the built-in list above), reproducible
/// from `seed`.
Scenario randomWalkScenario(double seconds, std::uint64_t seed, const SpeedBox& box);

/// The built-in scenario `name`; throws std::invalid_argument listing the known names.
Scenario builtinScenario(const std::string& name);
/// Names of the built-in scenarios.
std::vector<std::string> builtinScenarioNames();
/// Read a scenario file (JSON if the name ends in .json, INI otherwise); throws std::invalid_argument
/// naming the file and the offending key.
Scenario loadScenarioFile(const std::string& path);
Scenario parseScenarioJson(std::istream& in, const std::string& source = "scenario");
Scenario parseScenarioIni(std::istream& in, const std::string& source = "scenario");

/// The module parameters a scenario starts from: the module's defaults with ramp_time 0.5 s (the robot
/// starts in the engine's standing pose, so the ramp has little to move). In lock-step runScenario also sets
/// answer_deadline to its maximum (1 s): the physics waits anyway, and a watchdog hold racing a slow cycle
/// on a loaded machine would make reruns differ.
module::LocomotionModule::Parameters simModuleParameters();

struct TraceRow;
class SimRobot;

/// What an observer of a run sees once per control cycle (RunOptions::observer): the simulated robot at the
/// frame's time and the cycle's trace row, read-only. For simulator-side tools such as the renderer
/// (naowalk/sim/render.hpp); never part of the control cycle.
struct CycleObservation {
  const SimRobot* robot = nullptr;  ///< state at row->time (after the period's mj_forward)
  const TraceRow* row = nullptr;
  Eigen::Vector3d push_force = Eigen::Vector3d::Zero();  ///< N, world: the pushes acting at row->time
  double push_height = 0.0;         ///< m above the torso origin of the (last) acting push
};

/// How to run it.
struct RunOptions {
  SimParameters sim;                         ///< physics_dt, control_period (= engine cycle_time), seed, ...
  WalkingEngine::Parameters engine;          ///< base engine parameters (cycle_time is set to sim.control_period)
  module::LocomotionModule::Parameters module = simModuleParameters();  ///< in-process module (see below)
  bool lock_step = true;                     ///< false: real time (wall-clock paced)
  bool external = false;                     ///< wait for a separately started naowalk-module
  std::string device_path;                   ///< socket path; empty: a private /tmp path (in-process only)
  std::string control_path;                  ///< external: the module's control socket (UNIX), for the script
  double connect_timeout = 30.0;             ///< s to wait for the module to connect
  double warmup_timeout = 5.0;               ///< s (simulated) for the module to reach `standing`
  std::string model_path;                    ///< empty: SimRobot::defaultModelPath()
  /// Called about every simulated 0.1 s with (scenario time, total) — a progress indicator.
  std::function<void(double, double)> progress;
  /// Messages of the in-process module (default: dropped; lock-step always trips its period-mismatch note).
  std::function<void(const std::string&)> module_messages;
  /// One line each time the device's client disconnects or reconnects, with the scenario time and the cycles
  /// answered so far (default: dropped; naowalk-sim prints them).
  std::function<void(const std::string&)> device_messages;
  /// false: keep no trace rows (a long soak); the metrics that need the trace are then empty.
  bool keep_trace = true;
  /// Called with every trace row (also when keep_trace is false).
  std::function<void(const TraceRow&)> on_row;
  /// Called every cycle after on_row, before the period's physics, with the robot read-only (rendering,
  /// issue 16). Lock-step only in practice: a slow observer in real time delays the device.
  std::function<void(const CycleObservation&)> observer;
  /// In-process module: log every cycle to this file (cycle_log format); RunResult::log_records counts them.
  std::string log_path;
  /// In-process module: serve a control endpoint and send it random read-only and malformed lines (a line
  /// every `control_traffic_period` s of wall-clock time from a second thread); 0: none.
  double control_traffic_period = 0.0;
  /// Lock-step: run at most this many times faster than real time (0: as fast as possible). The soak caps it so
  /// the module's log writer (a 256-record ring, sized for 100 Hz) keeps up with the disk.
  double max_realtime_factor = 0.0;
};

/// One control cycle of the trace. World frame: z up, floor z = 0, the feet centred on the origin at the
/// start; the engine's odometry frame coincides with it at the start (both centred between the feet).
struct TraceRow {
  double time = 0.0;                     ///< s, scenario time of the sensor frame
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< ground-truth CoM [m]
  Eigen::Vector3d com_velocity = Eigen::Vector3d::Zero();
  Eigen::Vector2d zmp = Eigen::Vector2d::Zero();      ///< ground-truth centre of pressure [m]
  Eigen::Vector2d com_cmd = Eigen::Vector2d::Zero();  ///< commanded CoM (engine telemetry) [m]
  Eigen::Vector2d zmp_ref = Eigen::Vector2d::Zero();  ///< engine's ZMP reference [m]
  double torso_roll = 0.0, torso_pitch = 0.0;         ///< rad, ground truth
  /// Ground-truth torso pose in the odometry frame at t = 0: the torso's ground projection at the start (x
  /// forward, y left) [m], and its yaw since then, unwrapped (a full turn reads 2π) [rad].
  Pose2 torso;
  double roll_rate = 0.0;                             ///< rad/s, ground-truth angular velocity about torso x
  double gyro_x = 0.0;                                ///< rad/s, the raw sensor value sent
  std::array<double, 2> sole_roll{};                  ///< rad, ground truth, left/right
  std::array<Eigen::Vector2d, 2> sole_xy{Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};  ///< m, sole frames, world
  std::array<double, 2> sole_clearance{};             ///< m, lowest sole corner above the floor, left/right
  std::array<double, 2> sole_yaw{};                   ///< rad, ground-truth sole yaw in the odometry frame, unwrapped
  /// Ground-truth robot frame of the walk request: midway between the soles, their mean yaw, in the frame of
  /// `torso` (walk_velocity.hpp strideVelocity) [m, m, rad]; feet_spread: the angle between the soles [rad].
  Pose2 feet;
  double feet_spread = 0.0;
  double torso_yaw_cmd = 0.0;                         ///< rad, the engine's commanded torso yaw (odometry frame)
  double swing_height_measured = 0.0;  ///< m, swing sole above the support sole, FK of the measured joints (engine)
  double lift_extra = 0.0;             ///< m, lift the engine adds to swing.step_height (SwingLiftAdaptation, push lift)
  double play_error = 0.0;             ///< rad, the leg joints' tracking error (JointPlayEstimator)
  bool joints_worn = false;            ///< the engine's worn-joints verdict
  Eigen::Vector2d com_measured = Eigen::Vector2d::Zero();  ///< m, the engine's measured CoM (odometry frame)
  double com_measured_vy = 0.0;                        ///< m/s, its lateral velocity (support ground frame)
  double sagittal_ankle = 0.0;                         ///< rad, the sagittal gyro balance's support-ankle offset
  Eigen::Vector2d location_error = Eigen::Vector2d::Zero();       ///< m, step location: capture-point error at the switch
  Eigen::Vector2d location_correction = Eigen::Vector2d::Zero();  ///< m, step location: the swing target's correction
  std::array<double, 2> foot_force{};                 ///< N, ground truth
  int support = -1;                ///< engine: 0 left, 1 right, 2 double; −1 no telemetry
  double time_to_exchange = 0.0;   ///< s, engine (Δt_sch)
  double dt_s_min = 0.0;           ///< s, step-timing Δt_smin
  double delay = 0.0;              ///< s added this cycle by the step-timing rule
  int delay_reason = 0;            ///< DelayReason
  double step_stretch = 0.0;       ///< s added to the current step so far
  double sole_angle = 0.0;         ///< rad, estimated θ
  double avc_offset = 0.0;         ///< m, y_c
  bool exchange = false;           ///< a support exchange happened in this cycle
  double push_force = 0.0;         ///< N, signed lateral push force (+: toward the robot's left; sagittal: 0)
  int module_state = -1;           ///< ModuleState, −1 none/unknown
  bool telemetry = false;          ///< the engine telemetry columns are this cycle's
  bool fallen = false;
  JointArray command{};            ///< joint positions in force this cycle [rad]
};

struct PushRecord {
  double time = 0.0, impulse = 0.0, force = 0.0, duration = 0.0, height = 0.0;  ///< signed force/impulse: + left
                                                                                  ///< (lateral), + forward (sagittal)
  std::string direction;
};

struct DelayRecord {
  double time = 0.0;  ///< s, first delayed cycle
  int cycles = 0;     ///< consecutive delayed cycles
  std::string reason;
};

struct RunResult {
  Scenario scenario;
  std::vector<TraceRow> trace;
  std::vector<PushRecord> pushes;
  std::vector<DelayRecord> delays;
  std::vector<double> exchanges;    ///< s, support exchange times
  bool fell = false;
  double fall_time = -1.0;          ///< s (−1: did not fall)
  double sim_seconds = 0.0;         ///< s simulated after the warm-up (the scenario's time)
  double wall_seconds = 0.0;        ///< s of wall-clock time those cycles took (closed loop)
  double cpu_seconds = 0.0;         ///< process CPU time of those cycles (all threads)
  double setup_seconds = 0.0;       ///< wall-clock time of model load, module start, connection and warm-up
  std::uint64_t cycles = 0;
  std::uint64_t missed_answers = 0;
  std::uint64_t bad_answers = 0;
  std::uint64_t module_cycles = 0;  ///< packets the module answered (in-process), 0 otherwise
  std::uint64_t module_watchdog = 0;
  module::ModuleStatus module_status;  ///< the in-process module's status at the end
  std::array<std::uint64_t, kFaultKindCount> faults{};  ///< device-side fault counts per FaultKind
  std::uint64_t well_formed_sent = 0;   ///< complete sensor packets written by the device
  std::uint64_t answers = 0;            ///< decoded answers (in time, or stale and drained)
  std::uint64_t stale_answers = 0;
  std::uint64_t accepts = 0;            ///< module connections accepted (1 + reconnects)
  std::uint64_t client_disconnects = 0;   ///< connections the device lost (SimDeviceServer::disconnects)
  std::uint64_t client_reconnects = 0;    ///< connections accepted after a lost one
  std::uint64_t answer_gaps = 0;          ///< stretches of consecutive missed answers
  std::uint64_t longest_answer_gap = 0;   ///< cycles of the longest stretch
  std::int64_t log_records = -1;        ///< records in RunOptions::log_path after the run (−1: no log)
  std::uint64_t control_lines = 0;      ///< control-endpoint lines answered (control_traffic_period > 0)
  std::uint64_t control_failures = 0;   ///< control requests without a reply
  long rss_start_kb = 0, rss_end_kb = 0;  ///< VmRSS after the warm-up and at the end of the run
  /// What this result's own records (trace, exchanges, delays, pushes) hold at the end [kB]: part of the RSS
  /// growth by design (an hour's soak records ~11 000 exchanges and up to ~10 000 delays, ~0.5 MB), not a leak.
  long records_kb = 0;
  std::string final_state;          ///< module state at the end ("" for no module)
  std::uint64_t requests = 0;       ///< walk requests posted to the module: walk-on-spot, move, move-toward, stop
  Pose2 torso_end;                  ///< ground-truth torso pose of the last cycle (TraceRow::torso), also untraced
  WalkRequest applied_request;      ///< the engine's last request as its planner applied it (Telemetry::request_applied)
  /// The module's odometry (getRobotPosition: the engine's torso pose in its odometry frame, θ wrapped to
  /// (−π, π]) after the warm-up (t = 0) and after the last cycle [m, m, rad]; has_odometry: they were read (an
  /// in-process module, or an external one with a control socket).
  bool has_odometry = false;
  Pose2 odometry_start, odometry_end;
  bool lock_step = true;
  double physics_dt = 0.0, period = 0.0;
  std::uint64_t seed = 0;
  double realtimeFactor() const noexcept { return wall_seconds > 0.0 ? sim_seconds / wall_seconds : 0.0; }
};

/// Run one scenario. Throws std::runtime_error if the module does not connect or does not stand up, and
/// std::invalid_argument for bad parameters.
RunResult runScenario(const Scenario& s, const RunOptions& options);

/// trace.csv: one header line, one line per TraceRow (columns named in the header): time, com_x/y/z, com_vy,
/// zmp_x/y, com_cmd_x/y, zmp_ref_x/y, torso_roll, torso_pitch, torso_x, torso_y, torso_yaw (TraceRow::torso: the
/// ground-truth torso pose in the odometry frame at t = 0, m and rad, yaw unwrapped), roll_rate, gyro_x,
/// sole_roll_l/r, force_l/r, support, time_to_exchange, dt_s_min, delay, delay_reason, step_stretch, sole_angle,
/// avc_offset, exchange, push_force, module_state, telemetry, fallen, then q_<joint> for the 25 joints (LoLA order),
/// then (issue 13) sole_l_x/y, sole_r_x/y (ground-truth sole frames, world), clearance_l/r (lowest corner of each
/// sole box above the floor, ≈ −1 mm when loaded: contact penetration), com_meas_x/y (the engine's measured CoM,
/// odometry frame), com_meas_vy (its lateral velocity, support frame) and sagittal_ankle (rad, the sagittal gyro
/// balance's support-ankle offset), then (issue 14) location_error_x/y (the step location controller's
/// capture-point error at the switch, support-foot frame) and location_dx/dy (its correction of the swing target),
/// then sole_yaw_l/r (ground-truth sole yaw, unwrapped with torso_yaw: a support sole slipping in yaw shows) and
/// torso_yaw_cmd (the engine's commanded torso yaw, odometry frame, wrapped to ±π), then swing_height_meas (m, the
/// swing sole above the support sole from the FK of the measured joints) and lift_extra (m, the lift the engine's
/// SwingLiftAdaptation and push lift add to swing.step_height), then play_error (rad, the engine's JointPlayEstimator: mean
/// |measured − commanded| of the leg joints at the best delay) and joints_worn (0/1, its verdict).
void writeTraceCsv(const RunResult& r, std::ostream& out);
/// metrics.json (always: scenario, configuration, fell, fall_time_s, sim_seconds, wall_seconds,
/// realtime_factor, missed_answers; plus the scenario metrics, see writeMetricsJson in scenario_outputs.cpp).
/// Odometry against ground truth (issue 13): "torso_end" {x, y, yaw} (RunResult::torso_end), "odometry_start" and
/// "odometry_end" {x, y, theta} as the module reported them, and "odometry_error_end" {x, y, theta, distance}: the
/// odometry's displacement since t = 0 (odometry_end in the frame of odometry_start) minus torso_end, θ wrapped
/// (the three are null without odometry); "requests" (RunResult::requests) and "falls" (ground truth: 0 or 1,
/// the run ends stop_after_fall after a fall); "applied_request" {vx, vy, vtheta}: the last request as the engine's
/// planner applied it, scaled into its speed region (RunResult::applied_request; zeros for a stand or walk-on-spot). The velocity reached from 3 s to the end (issue 13, item 2):
/// "velocity" {vx, vy, vtheta, from_s, seconds}, the robot frame's (the feet once per stride, walk_velocity.hpp
/// strideVelocity; what the speed sweep reports), and "torso_velocity" the ground-truth torso's
/// (achievedVelocity); null where the run has less than a stride (or two rows) after 3 s.
void writeMetricsJson(const RunResult& r, std::ostream& out);
/// metrics.json "velocity_recovery_time_s" (issue 14): for the first push, when a velocity request (`move`)
/// is in force at its end, the time from the push's end until the ground-truth robot-frame velocity (the mean
/// over the 0.5 s stride centred on each instant) stays within 10 % of the request for 0.5 s (src/sim/
/// walk_velocity.hpp velocityRecoveryTime); −1 (JSON null): no push, no or a zero velocity request then (walking
/// on the spot, standing, move-toward), a fall, or never within the trace. metrics.json also has
/// "forward_velocity_recovery_time_s" and "sideways_velocity_recovery_time_s": the same for the forward (vx) or the
/// sideways (vy) error alone, each within 10 % of the request's speed (walk_velocity.hpp VelocityComponent): whether a
/// robot that misses the target has not regained its speed or drifts sideways.
double velocityRecoveryTime(const RunResult& r);
/// metrics.json "pace_recovery_time_s" (issue 6's definition, src/sim/pace_recovery.hpp): from the first push until
/// the exchange from which three steps are regular again (duration within 10 ms of the mean step before the push,
/// lateral sway within 20 % of its amplitude before the push); −1 (JSON null): no push, no steps before it, a
/// fall, or never within the trace.
double paceRecoveryTime(const RunResult& r);
/// One summary line (no newline).
std::string summaryLine(const RunResult& r);

}  // namespace naowalk::sim
