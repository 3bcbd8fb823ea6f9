// LocomotionModule — the 100 Hz robot-side process core (src/design.md "The module", issue 4).
//
// The device server owns the clock: every sensor packet that arrives is answered with exactly one actuator
// packet (src/module/README.md "Transport and timing": Pattern, Late/missing actuator packet). One cycle is
//
//   decode (lola.hpp) → lifecycle → ModuleEngine::step → validate → encode → single write
//
// and nothing in it allocates, locks, throws or does I/O other than the one socket write. Around the cycle:
//
// * Lifecycle: disconnected → ramp (≈1 s blend from the measured joint angles and stiffness to the engine's
//   standing output, so nothing jumps) → standing ⇄ walking → stopping → standing; fallen (torso tilt from the
//   IMU `Angles`, backed by the accelerometer) → protective posture, low stiffness; sitting → rest (stiffness 0,
//   the measured angles commanded). `wakeUp` leaves rest and fallen through the ramp. A fall is also declared when
//   the step-timing controller reports "not recoverable" (not even the outer-edge pivot rebounds, Eq. 12–14) for
//   `fall_not_recoverable_cycles` consecutive cycles — earlier than the tilt, while the robot is still tipping.
// * Sensor faults are counted (status and CycleFlags), not corrected: a bit-identical IMU (stuck), FSRs that read
//   nothing or more than any stance can load (dropout / saturation), an arrival gap (skipped or late packet), a
//   packet identical to the previous one (duplicate). Non-finite readings make the packet undecodable (hold).
// * Safe hold: if the engine's command is non-finite or out of range, the previous command that went out (or
//   the measured pose with the measured stiffness when there is none) is sent instead and counted. A watchdog
//   thread sends the same pre-encoded hold if no answer has left `answer_deadline` after the packet arrived
//   (a real deadline, not an after-the-fact count); exactly one of the two writes a given cycle's answer.
// * API calls (NAOqi ALMotion style) from any thread go through a bounded lock-free queue (Vyukov MPMC) that
//   the cycle drains at its start: callers never block the cycle and the cycle never waits for a caller.
// * Status goes out through a seqlock snapshot; log records through the cycle log's preallocated SPSC ring
//   (cycle_log.hpp) to a writer thread (never blocks, drops are counted).
// * Period: measured from the packet arrival times (running mean); a mismatch with the period the engine's
//   gains were derived for is reported by a service thread (not the cycle). `rebuildGains` and
//   `setEngineParameter` build a replacement engine on the caller's thread (e.g. the control endpoint's,
//   never the cycle's); the cycle swaps it in while not walking and blends to its output through the ramp;
//   the service thread deletes the old one.
// * Device loss: the link reconnects with exponential backoff; every new connection re-enters the ramp.
// * Time: LoLA packets carry no clock, so SensorFrame::time = (packets since connect) × cycle_time, which keeps
//   a replay bit-identical (arrival times are not).
// * Log records carry the raw packet, the frame, the command that went out (the hold if the watchdog won),
//   CycleFlags, and a telemetry blob = CycleEvents (state, applied API calls) + the engine's Telemetry.
//
// Parameters (`LocomotionModule::Parameters`):
//
// | name | unit | default | meaning |
// |---|---|---|---|
// | ramp_time | s | 1.0 | duration of the stiffness/pose blend after connect, wakeUp or an engine swap |
// | rest_time | s | 1.5 | duration of the sit-down blend before stiffness goes off |
// | rest_stiffness | 0..1 | 0.5 | stiffness while sitting down (rest itself is 0) |
// | answer_deadline | s | 0.006 | after a packet arrives, the watchdog sends the hold if no answer left yet |
// | watchdog_poll | s | 0.0005 | watchdog polling period (the hold goes out within deadline + poll) |
// | fall_angle | rad | 0.8 | torso tilt (larger of abs(roll), abs(pitch)) beyond which the robot counts as falling |
// | fall_cycles | – | 5 | consecutive cycles beyond fall_angle before the fallen state is entered |
// | fall_not_recoverable_cycles | – | 5 | consecutive cycles the step-timing controller flags "not recoverable" (Telemetry::timing.not_recoverable) before the fallen state is entered (not in `full`, where a capture step may still catch it); 0 disables |
// | fallen_stiffness | 0..1 | 0.1 | stiffness of the protective posture |
// | fallen_blend_time | s | 0.2 | blend from the last command into the protective posture |
// | period_tolerance | – | 0.1 | relative period mismatch (measured vs. engine cycle_time) that is reported |
// | period_min_samples | – | 50 | packet intervals measured before a period mismatch can be reported |
// | max_vx | m/s | 0 | moveToward's x = 1 speed; 0 derives it from the planner (ModuleEngine::maxVelocity) |
// | max_vy | m/s | 0 | moveToward's y = 1 speed; 0 derives it from the planner |
// | max_vtheta | rad/s | 0 | moveToward's theta = 1 speed; 0 derives it from the planner |
// | start_awake | bool | true | on connect, ramp up and stand (false: stay in rest until wakeUp) |
// | backoff_initial | s | 0.05 | first reconnect delay after the device is lost |
// | backoff_max | s | 1.0 | reconnect delay cap (doubling from backoff_initial) |
#pragma once

#include "naowalk/types.hpp"
#include "naowalk/walking_engine.hpp"

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace naowalk::module {

/// What the module needs from an engine. `WalkingEngineAdapter` wraps the real `WalkingEngine`; tests put a
/// scripted engine here to inject non-finite commands or overruns.
class ModuleEngine {
 public:
  virtual ~ModuleEngine() = default;
  /// One control cycle; same contract as WalkingEngine::step (noexcept, no allocation, bounded).
  virtual MotorCommand step(const SensorFrame& sensors, const WalkRequest& request) noexcept = 0;
  /// Back to standing at the odometry origin (noexcept, no allocation).
  virtual void reset() noexcept = 0;
  virtual bool isWalking() const noexcept = 0;
  virtual Pose2 odometry() const noexcept = 0;
  virtual void setBalanceMode(BalanceMode m) noexcept = 0;
  virtual BalanceMode balanceMode() const noexcept = 0;
  /// The period the gains were derived for [s].
  virtual double cycleTime() const noexcept = 0;
  /// Largest forward, lateral [m/s] and turning [rad/s] speed the planner accepts (moveToward's ±1).
  virtual Eigen::Vector3d maxVelocity() const noexcept = 0;
  /// The telemetry of the last step, or nullptr if the engine has none.
  virtual const Telemetry* telemetry() const noexcept = 0;
};

/// The real engine behind the seam.
class WalkingEngineAdapter final : public ModuleEngine {
 public:
  explicit WalkingEngineAdapter(const WalkingEngine::Parameters& p);
  MotorCommand step(const SensorFrame& s, const WalkRequest& r) noexcept override { return engine_.step(s, r); }
  void reset() noexcept override { engine_.reset(); }
  bool isWalking() const noexcept override { return engine_.isWalking(); }
  Pose2 odometry() const noexcept override { return engine_.odometry(); }
  void setBalanceMode(BalanceMode m) noexcept override { engine_.setBalanceMode(m); }
  BalanceMode balanceMode() const noexcept override { return engine_.balanceMode(); }
  double cycleTime() const noexcept override { return engine_.parameters().cycle_time; }
  Eigen::Vector3d maxVelocity() const noexcept override { return max_velocity_; }
  const Telemetry* telemetry() const noexcept override { return &engine_.telemetry(); }
  const WalkingEngine& engine() const noexcept { return engine_; }

 private:
  WalkingEngine engine_;
  Eigen::Vector3d max_velocity_;
};

/// Builds an engine for a given parameter set (called at construction and by the service thread; may
/// allocate and throw). The default factory builds a WalkingEngineAdapter.
using EngineFactory = std::function<std::unique_ptr<ModuleEngine>(const WalkingEngine::Parameters&)>;
EngineFactory walkingEngineFactory();

/// Lifecycle states (names as reported by `status`).
enum class ModuleState : std::uint8_t {
  Disconnected = 0,
  Ramp,       ///< blending from the measured pose to the engine's standing output
  Standing,
  Walking,
  Stopping,   ///< stopMove requested, the engine finishes its steps
  Fallen,     ///< protective posture, low stiffness
  Sitting,    ///< rest requested: blending to the sitting pose
  Rest,       ///< stiffness off
};
const char* moduleStateName(ModuleState s) noexcept;

/// A consistent copy of the module's counters and state (read with `LocomotionModule::status()`).
struct ModuleStatus {
  ModuleState state = ModuleState::Disconnected;
  bool connected = false;
  std::uint64_t cycles = 0;            ///< sensor packets answered since start (all connections)
  std::uint64_t missed_deadlines = 0;  ///< answers the watchdog had to send (hold) because the cycle was late
  std::uint64_t invalid_commands = 0;  ///< engine commands rejected (non-finite / out of range) → hold sent
  std::uint64_t decode_errors = 0;     ///< sensor packets that did not decode → hold sent
  std::uint64_t connects = 0;          ///< successful device connections
  std::uint64_t log_drops = 0;         ///< log records dropped because the writer fell behind
  std::uint64_t mailbox_drops = 0;     ///< API calls rejected because the mailbox was full
  std::uint64_t imu_stuck = 0;         ///< packets whose IMU values are bit-identical to the previous packet's
  std::uint64_t fsr_faults = 0;        ///< awake packets with an implausible FSR total (dropout / saturation)
  std::uint64_t packet_gaps = 0;       ///< packet intervals > 1.5 engine cycle times (skipped or late packets)
  std::uint64_t duplicate_packets = 0; ///< packets byte-identical to the previous one
  std::uint64_t falls = 0;             ///< entries into the fallen state
  std::uint64_t not_recoverable_falls = 0;  ///< of these, declared by the step-timing "not recoverable" flag
  double last_cycle_time = 0.0;        ///< s, packet received → answer written, last cycle
  double max_cycle_time = 0.0;         ///< s, worst since start
  double measured_period = 0.0;        ///< s, mean packet interval (0 until measured)
  double engine_cycle_time = 0.0;      ///< s, the period the gains were derived for
  bool period_mismatch = false;        ///< |measured − engine| > period_tolerance · engine
  BalanceMode balance = BalanceMode::Open;
  Pose2 odometry;
  bool joints_worn = false;            ///< the engine judges the leg gears worn (joint_play_estimator.hpp)
  double joint_play_error = 0.0;       ///< rad, its measure: leg joints' mean distance to the delayed commands
};

/// One line of JSON describing `s` (no trailing newline), e.g. for the control endpoint's `status`.
std::string statusJson(const ModuleStatus& s);

/// An API call as it travels through the mailbox (velocities already in m/s, rad/s).
enum class ApiCall : std::uint8_t { None = 0, WakeUp, Rest, Move, WalkOnSpot, StopMove, Balance };
struct ModuleCommand {
  ApiCall call = ApiCall::None;
  double a = 0.0, b = 0.0, c = 0.0;  ///< Move: vx, vy, vtheta; Balance: a = BalanceMode
};

/// Bits of CycleLogRecord::flags written by the module.
enum CycleFlags : std::uint32_t {
  kFlagConnectionStart = 1u << 0,  ///< first packet of a device connection
  kFlagHold = 1u << 1,             ///< the safe hold went out (invalid engine command or undecodable packet)
  kFlagWatchdog = 1u << 2,         ///< the watchdog sent the hold because the cycle missed its deadline
  kFlagDecodeError = 1u << 3,      ///< the sensor packet did not decode (the frame is the previous one)
  kFlagEngineSwap = 1u << 4,       ///< a rebuilt engine was swapped in at this cycle
  kFlagImuStuck = 1u << 5,         ///< IMU values bit-identical to the previous packet's
  kFlagFsrFault = 1u << 6,         ///< FSR total implausible while awake (dropout or saturation)
  kFlagPacketGap = 1u << 7,        ///< the packet arrived > 1.5 cycle times after the previous one
  kFlagDuplicate = 1u << 8,        ///< the packet is byte-identical to the previous one
  kFlagFall = 1u << 9,             ///< the fallen state was entered in this cycle
  kFlagNotRecoverable = 1u << 10,  ///< the step-timing controller flagged "not recoverable" in this cycle
};

/// The module's part of a cycle-log record's telemetry blob. The blob (CycleLogHeader::telemetry_version =
/// kVersion) is this struct's bytes followed by the engine's `Telemetry` bytes, so a reader needs only this
/// prefix to stay valid when the engine's telemetry grows. `events` are the API calls applied at the start of
/// the cycle, in order — what naowalk-replay re-issues to reproduce the run.
struct CycleEvents {
  static constexpr std::uint32_t kVersion = 1;
  static constexpr std::size_t kMaxEvents = 4;  ///< API calls applied per cycle (the rest wait a cycle)
  ModuleState state = ModuleState::Disconnected;  ///< state after this cycle
  BalanceMode balance = BalanceMode::Open;
  std::uint8_t event_count = 0;
  bool engine_stepped = false;  ///< the blob's Telemetry is this cycle's (false: ramp/fallen/rest without a step)
  std::array<ModuleCommand, kMaxEvents> events{};
  WalkRequest request;          ///< the request in force this cycle
};
/// Size of the whole blob: CycleEvents then Telemetry.
constexpr std::size_t kCycleTelemetrySize = sizeof(CycleEvents) + sizeof(Telemetry);

class LocomotionModule {
 public:
  struct Parameters {
    double ramp_time = 1.0;
    double rest_time = 1.5;
    double rest_stiffness = 0.5;
    double answer_deadline = 0.006;
    /// The largest accepted answer_deadline. A replay runs its module with it, so that the comparison of
    /// every answer with the log does not depend on the replaying machine's speed or load.
    static constexpr double kMaxAnswerDeadline = 1.0;
    double watchdog_poll = 0.0005;
    double fall_angle = 0.8;
    int fall_cycles = 5;
    int fall_not_recoverable_cycles = 5;
    double fallen_stiffness = 0.1;
    double fallen_blend_time = 0.2;
    double period_tolerance = 0.1;
    int period_min_samples = 50;
    double max_vx = 0.0;
    double max_vy = 0.0;
    double max_vtheta = 0.0;
    bool start_awake = true;
    double backoff_initial = 0.05;
    double backoff_max = 1.0;
  };

  /// Builds the engine through `factory` (default: the real WalkingEngine). Throws std::invalid_argument
  /// naming the offending parameter.
  LocomotionModule(const Parameters& p, const WalkingEngine::Parameters& engine,
                   EngineFactory factory = walkingEngineFactory());
  ~LocomotionModule();
  LocomotionModule(const LocomotionModule&) = delete;
  LocomotionModule& operator=(const LocomotionModule&) = delete;

  // ---- NAOqi ALMotion-style API: any thread, never blocks, returns false if the mailbox is full. ----
  bool wakeUp() noexcept;   ///< rest/fallen/sitting → ramp → standing
  bool rest() noexcept;     ///< sit down, then stiffness off
  bool moveInit() noexcept; ///< as NAOqi: make the robot ready to walk (= wakeUp when not awake)
  /// Normalised velocity (−1..1 each, clipped) scaled by the planner's maxima; (0, 0, 0) stops.
  bool moveToward(double x, double y, double theta) noexcept;
  /// The m/s variant: velocity in m/s and rad/s (the engine's planner clips it to its step box).
  bool move(double vx, double vy, double vtheta) noexcept;
  bool walkOnSpot() noexcept;
  bool stopMove() noexcept;
  bool setBalanceMode(BalanceMode m) noexcept;
  bool moveIsActive() const noexcept;  ///< walking or stopping
  Pose2 getRobotPosition() const noexcept;
  ModuleStatus status() const noexcept;
  /// The velocities moveToward(±1, ±1, ±1) maps to [m/s, m/s, rad/s].
  Eigen::Vector3d moveTowardScale() const noexcept;
  /// Packet received → answer written, per cycle since start, in 1 µs bins; the last bin holds ≥ 10 ms.
  std::vector<std::uint64_t> latencyHistogramUs() const;
  /// Post an already-converted call (what the API functions do; naowalk-replay re-issues logged events).
  bool post(const ModuleCommand& c) noexcept;

  // ---- configuration (not the cycle path; may allocate; the cycle swaps the new engine in) ----
  /// Rebuild the engine with cycle_time = the measured packet period (false if none measured yet).
  bool rebuildGains();
  /// Rebuild the engine with one parameter changed (a visitParameters name). False + `error` if unknown/invalid.
  bool setEngineParameter(const std::string& name, double value, std::string& error);
  WalkingEngine::Parameters engineParameters() const;

  /// Log every cycle to `path` (cycle_log format). Call before start(); throws std::runtime_error on I/O errors.
  void openLog(const std::string& path);
  /// Log records the cycle has queued that the writer thread has not written yet (0 without a log). A device
  /// that can wait — the simulator in lock-step — keeps this below logCapacity() so its log drops nothing.
  std::size_t logBacklog() const noexcept;
  /// Records the log's ring holds: beyond them the cycle drops records (counted in ModuleStatus::log_drops).
  static std::size_t logCapacity() noexcept;
  /// Messages from outside the cycle path (period mismatch, connects, engine swaps). Default: stderr.
  void setMessageSink(std::function<void(const std::string&)> sink);

  // ---- running against a device socket ----
  /// Start the cycle, watchdog and service threads, connecting to the UNIX stream socket `device_path`.
  void start(const std::string& device_path);
  /// Stop and join all threads (idempotent; also done by the destructor).
  void stop();

  // ---- one cycle without sockets (tests, benchmarks): decode `in`, compute, encode into `out`. ----
  /// Returns the number of bytes written to `out` (0 only if `capacity` is too small). Never fails otherwise:
  /// a packet that does not decode is answered with the hold. `arrival` is the steady-clock time [s].
  std::size_t processPacket(const std::uint8_t* in, std::size_t n, double arrival, std::uint8_t* out,
                            std::size_t capacity) noexcept;
  /// Tell the cycle that a new device connection starts (re-enters the ramp); processPacket users call it once.
  void onConnected() noexcept;
  void onDisconnected() noexcept;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// Validate module parameters (throws std::invalid_argument naming the parameter and the limit).
void validate(const LocomotionModule::Parameters& p);

/// Visit every module parameter by name, like naowalk::visitParameters for the engine.
template <class Visitor>
void visitModuleParameters(LocomotionModule::Parameters& p, Visitor&& v) {
  v("ramp_time", p.ramp_time, "s", "stiffness/pose blend after connect, wakeUp or an engine swap");
  v("rest_time", p.rest_time, "s", "sit-down blend before stiffness goes off");
  v("rest_stiffness", p.rest_stiffness, "0..1", "stiffness while sitting down");
  v("answer_deadline", p.answer_deadline, "s", "watchdog sends the hold if no answer left by then");
  v("watchdog_poll", p.watchdog_poll, "s", "watchdog polling period");
  v("fall_angle", p.fall_angle, "rad", "torso tilt beyond which the robot counts as falling");
  v("fall_cycles", p.fall_cycles, "-", "consecutive tilted cycles before the fallen state");
  v("fall_not_recoverable_cycles", p.fall_not_recoverable_cycles, "-",
    "consecutive step-timing 'not recoverable' cycles before the fallen state (0: off)");
  v("fallen_stiffness", p.fallen_stiffness, "0..1", "stiffness of the protective posture");
  v("fallen_blend_time", p.fallen_blend_time, "s", "blend into the protective posture");
  v("period_tolerance", p.period_tolerance, "-", "relative period mismatch that is reported");
  v("period_min_samples", p.period_min_samples, "-", "packet intervals before a mismatch is reported");
  v("max_vx", p.max_vx, "m/s", "moveToward x = 1 (0: from the planner)");
  v("max_vy", p.max_vy, "m/s", "moveToward y = 1 (0: from the planner)");
  v("max_vtheta", p.max_vtheta, "rad/s", "moveToward theta = 1 (0: from the planner)");
  v("start_awake", p.start_awake, "bool", "ramp up and stand on connect (false: rest until wakeUp)");
  v("backoff_initial", p.backoff_initial, "s", "first reconnect delay");
  v("backoff_max", p.backoff_max, "s", "reconnect delay cap");
}

}  // namespace naowalk::module
