// naowalk::sim::SimDeviceServer — the simulated Nao behind the LoLA device socket (src/module/README.md).
//
// The server is the device end of a UNIX stream socket (module::DeviceServer, one client). One cycle():
//
//   sensors() of the SimRobot → LolaSensorPacket → one 896-byte write
//   → wait for the actuator packet (any subset of the 11 keys; absent keys keep their last value,
//     Position[7] drives both HipYawPitch joints — SimRobot::setCommand does the coupling)
//   → SimRobot::setCommand → SimRobot::stepControlPeriod (the physics of one control period).
//
// Two clocks (src/design.md: "the device server owns the clock"):
// * lock-step (default): the physics of a period starts only after the answer to its sensor packet has
//   arrived (or `answer_timeout` passed). Nothing depends on the wall clock, so a rerun with the same
//   seed is bit-identical — what tests and experiments need.
// * real time: packets leave every `control_period` of wall-clock time; the answer must arrive within
//   `answer_window` · period of the packet (what is left of the period is for the physics). A missing
//   answer is handled as the robot would: the previous command is held and the miss is counted. An answer
//   that arrives late is applied at the start of the next cycle (it is the newest command the device has).
//
// Parameters (`SimDeviceServer::Parameters`):
//
// | name           | unit | default | meaning                                                                  |
// |----------------|------|---------|--------------------------------------------------------------------------|
// | lock_step      | bool | true    | physics waits for each answer (false: wall-clock paced, real time)        |
// | answer_timeout | s    | 5.0     | lock-step: an answer not received by then is missed (command held); (0, 60] |
// | answer_window  | –    | 0.8     | real time: share of the period the answer may take; (0, 1]               |
//
// | reconnect_timeout | s  | 0.0     | a client was lost (or a fault closed it): wait this long for the next one at the next
//                                        cycle (lock-step; real time always polls without waiting); [0, 60] |
//
// Fault injection (issue 7; `setFaults`, scenario key `faults`, naowalk-sim `--fault`): each FaultSpec names a
// kind, a start (scenario time: robot time − the offset given to setFaults) and a number of cycles. Kinds:
//
// | kind           | what the device does during the fault's cycles                                            |
// |----------------|--------------------------------------------------------------------------------------------|
// | imu-nan        | Accelerometer, Gyroscope and Angles are NaN (the packet is still well framed)               |
// | imu-inf        | the same with +Inf                                                                          |
// | joint-nan      | every Position reading is NaN                                                               |
// | joint-inf      | every Position reading is +Inf                                                              |
// | imu-stuck      | the IMU values of the first faulty cycle are repeated bit-identically                       |
// | fsr-dropout    | all 8 FSR read 0                                                                            |
// | fsr-saturation | all 8 FSR read the sensor's saturation value (sim fsr.saturation, 25 N)                     |
// | skip           | no packet at all this cycle (the physics runs, the command is held); in lock-step the server |
// |                | also lets two periods of wall-clock time pass, so the module's arrival clock sees the gap    |
// | late           | the packet leaves `late_delay` s (wall clock) late                                          |
// | duplicate      | the packet is sent twice (two writes, identical bytes); both answers are awaited            |
// | truncated      | only the first `truncate_bytes` bytes are written (the stream continues with the next packet)|
// | close          | the server closes the connection at the start of the first faulty cycle; the `cycles` cycles |
// |                | run without a client (command held), then the server accepts the module again               |
// | restart        | the device restarts: the listening socket is closed and removed too, `cycles` cycles run     |
// |                | without a device, then it listens again on the same path and accepts the module            |
// Every faulty cycle is counted per kind (`faultCount`); answers that arrive after their cycle are drained before
// the next packet and counted (`staleAnswers`); `wellFormedSent` counts the complete packets written.
//
// Per-cycle work (cycle()) is noexcept and allocates nothing; the constructor, waitForClient and setFaults are
// not for the cycle path (a fault that closes or re-creates the socket allocates once, as the device would).
#pragma once

#include "naowalk/module/device_link.hpp"
#include "naowalk/module/lola.hpp"
#include "naowalk/sim/sim_robot.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace naowalk::sim {

struct DeviceServerParameters {
  bool lock_step = true;
  double answer_timeout = 5.0;
  double answer_window = 0.8;
  double reconnect_timeout = 0.0;
};

/// Fault kinds of the simulated device (see the table in the header comment).
enum class FaultKind : std::uint8_t {
  ImuNan, ImuInf, JointNan, JointInf, ImuStuck, FsrDropout, FsrSaturation, Skip, Late, Duplicate, Truncated,
  Close, Restart,
};
constexpr std::size_t kFaultKindCount = 13;
/// The kind's name as used in scenario files and on the command line ("imu-nan", ...).
const char* faultKindName(FaultKind k) noexcept;
/// Parse a name; false if unknown.
bool parseFaultKind(const std::string& name, FaultKind& out) noexcept;
/// All names, comma separated (for messages).
std::string faultKindNames();

/// One injected fault.
///
/// | name           | unit  | default | meaning                                                    |
/// |----------------|-------|---------|------------------------------------------------------------|
/// | kind           | –     | imu-nan | see FaultKind                                               |
/// | time           | s     | 1.0     | scenario time of the first faulty cycle, ≥ 0                |
/// | cycles         | –     | 1       | consecutive faulty cycles (close/restart: cycles without a client), 1..100000 |
/// | late_delay     | s     | 0.03    | late: wall-clock delay of the packet, (0, 1]                |
/// | truncate_bytes | bytes | 448     | truncated: bytes written of the 896-byte packet, 1..895     |
struct FaultSpec {
  FaultKind kind = FaultKind::ImuNan;
  double time = 1.0;
  int cycles = 1;
  double late_delay = 0.03;
  int truncate_bytes = 448;
};
/// Throws std::invalid_argument naming the field and the limit.
void validate(const FaultSpec& f);
/// "KIND@TIME[xCYCLES]" (e.g. "imu-nan@2.5x3", "restart@3x20"), as naowalk-sim --fault takes it.
FaultSpec parseFaultSpec(const std::string& text);

/// What happened in one cycle.
struct CycleOutcome {
  bool sent = false;      ///< the sensor packet went out (false: no client / write failed)
  bool answered = false;  ///< an answer to this cycle's packet arrived in time and decoded
  bool late_applied = false;  ///< real time: a late answer of an earlier cycle was applied first
  double sensor_time = 0.0;   ///< s, SimRobot time of the frame that was sent
};

/// Copy the simulated robot's raw readings into a LoLA sensor packet (the fields LoLA carries; the rest keep
/// the packet's idle defaults). The one mapping shared by the device server and the in-process closed loop.
void fillSensorPacket(const RawSensors& s, module::LolaSensorPacket& p) noexcept;

class SimDeviceServer {
 public:
  using Parameters = DeviceServerParameters;

  /// Listens on `socket_path` (a stale socket file there is replaced). The first command in force is what
  /// the robot holds after its reset (`initial`). Throws std::invalid_argument for bad parameters,
  /// std::runtime_error if the socket cannot be created.
  SimDeviceServer(SimRobot& robot, const std::string& socket_path, const MotorCommand& initial,
                  const Parameters& p = {});
  ~SimDeviceServer();
  SimDeviceServer(const SimDeviceServer&) = delete;
  SimDeviceServer& operator=(const SimDeviceServer&) = delete;

  /// Wait up to `timeout` s for the module to connect. Not for the cycle path.
  bool waitForClient(double timeout);
  bool connected() const noexcept;
  const std::string& path() const noexcept;

  /// One control period (see the header comment): exchange() then advance(). Without a client the robot
  /// still advances, holding the last command, and the cycle counts as missed.
  CycleOutcome cycle() noexcept {
    const CycleOutcome o = exchange();
    advance();
    return o;
  }
  /// First half of a cycle: (real time: wait for the packet's time, apply late answers) send the current
  /// frame, wait for its answer and make it the command in force. The robot has not moved yet, so a caller
  /// can read the answer's effects (e.g. the module's telemetry) and schedule pushes from this frame's time.
  CycleOutcome exchange() noexcept;
  /// Second half: apply the command in force and run the physics of one control period.
  void advance() noexcept;

  /// The command the device currently applies (the last decoded answer merged over the previous ones).
  const MotorCommand& command() const noexcept { return command_; }
  /// Replace the command in force (e.g. after SimRobot::reset between phases of a scenario).
  void setCommand(const MotorCommand& c) noexcept;

  std::uint64_t cycles() const noexcept { return cycles_; }                ///< cycle() calls
  std::uint64_t missedAnswers() const noexcept { return missed_; }         ///< no answer in time
  std::uint64_t badAnswers() const noexcept { return bad_; }               ///< answers that did not decode
  std::uint64_t lateAnswers() const noexcept { return late_; }             ///< real time: none within the window (may come later)
  const Parameters& parameters() const noexcept { return params_; }

  /// Replace the injected faults; their times are scenario times, scenario time = robot time − `time_offset`.
  /// Throws std::invalid_argument for an invalid spec. Not for the cycle path.
  void setFaults(const std::vector<FaultSpec>& faults, double time_offset);
  /// Faulty cycles of `k` so far (close/restart: the events, not the cycles without a client).
  std::uint64_t faultCount(FaultKind k) const noexcept { return fault_counts_[static_cast<std::size_t>(k)]; }
  std::uint64_t faultTotal() const noexcept;
  std::uint64_t wellFormedSent() const noexcept { return well_formed_; }  ///< complete packets written
  std::uint64_t answers() const noexcept { return answers_; }             ///< answers that decoded (in time or stale)
  std::uint64_t staleAnswers() const noexcept { return stale_; }          ///< answers drained before a later packet
  std::uint64_t accepts() const noexcept { return accepts_; }             ///< client connections accepted
  /// What the device side saw of its client: a lost connection (a `close`/`restart` fault, the client closing
  /// its end, a failed write) and a connection accepted after one; and the stretches of consecutive cycles whose
  /// answer was missed (a client that exits without coming back leaves one that lasts to the end of the run).
  /// Cycles that send no packet on purpose (`skip`, `truncated`) neither start nor end a stretch.
  std::uint64_t disconnects() const noexcept { return disconnects_; }
  std::uint64_t reconnects() const noexcept { return reconnects_; }
  std::uint64_t answeredCycles() const noexcept { return answered_cycles_; }  ///< cycles answered in time
  std::uint64_t answerGaps() const noexcept { return gaps_; }                 ///< stretches of missed answers
  std::uint64_t longestAnswerGap() const noexcept { return longest_gap_; }    ///< cycles of the longest stretch

 private:
  bool applyAnswer(const std::uint8_t* data, std::size_t n) noexcept;
  void fillPacket() noexcept;
  bool active(const FaultSpec& f, double t) const noexcept;
  bool corrupt(double t) noexcept;  // true: the packet carries non-finite markers
  bool waitAnswer(double deadline) noexcept;
  bool ensureClient(double t) noexcept;
  void dropClient() noexcept;

  SimRobot& robot_;
  Parameters params_;
  std::string path_;
  std::unique_ptr<module::DeviceServer> server_;  // null while a `restart` fault has the device down
  module::LolaSensorPacket packet_;
  module::LolaActuatorPacket actuator_;
  MotorCommand command_;
  std::uint8_t out_[module::kMaxPacketSize];
  std::uint64_t cycles_ = 0, missed_ = 0, bad_ = 0, late_ = 0;
  double next_send_ = -1.0;  // real time: steady-clock time of the next packet
  // Fault injection.
  std::vector<FaultSpec> faults_;
  double fault_offset_ = 0.0;
  std::array<std::uint64_t, kFaultKindCount> fault_counts_{};
  std::uint64_t well_formed_ = 0, answers_ = 0, stale_ = 0, accepts_ = 0;
  std::uint64_t disconnects_ = 0, reconnects_ = 0, answered_cycles_ = 0;
  std::uint64_t gaps_ = 0, gap_cycles_ = 0, longest_gap_ = 0;  // gap_cycles_: the current stretch (0: none)
  bool ever_connected_ = false;
  double down_until_ = -1.0;  // scenario time before which a close/restart keeps the device without a client
  bool stuck_valid_ = false;
  std::array<float, 3> stuck_acc_{}, stuck_gyro_{};
  std::array<float, 2> stuck_angles_{};
};

}  // namespace naowalk::sim
