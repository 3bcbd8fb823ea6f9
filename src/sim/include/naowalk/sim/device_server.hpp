// naowalk::sim::SimDeviceServer — the simulated Nao behind the LoLA device socket (nao-facts.md §5b).
//
// The server is the device end of a UNIX stream socket (module::DeviceServer, one client). One cycle():
//
//   sensors() of the SimRobot → LolaSensorPacket → one 896-byte write
//   → wait for the actuator packet (any subset of the 11 keys; absent keys keep their last value,
//     Position[7] drives both HipYawPitch joints — SimRobot::setCommand does the coupling)
//   → SimRobot::setCommand → SimRobot::stepControlPeriod (the physics of one control period).
//
// Two clocks (DESIGN.md: "the device server owns the clock"):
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
// Per-cycle work (cycle()) is noexcept and allocates nothing; the constructor and waitForClient are not
// for the cycle path.
#pragma once

#include "naowalk/module/device_link.hpp"
#include "naowalk/module/lola.hpp"
#include "naowalk/sim/sim_robot.hpp"

#include <cstdint>
#include <string>

namespace naowalk::sim {

struct DeviceServerParameters {
  bool lock_step = true;
  double answer_timeout = 5.0;
  double answer_window = 0.8;
};

/// What happened in one cycle.
struct CycleOutcome {
  bool sent = false;      ///< the sensor packet went out (false: no client / write failed)
  bool answered = false;  ///< an answer to this cycle's packet arrived in time and decoded
  bool late_applied = false;  ///< real time: a late answer of an earlier cycle was applied first
  double sensor_time = 0.0;   ///< s, SimRobot time of the frame that was sent
};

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

 private:
  bool applyAnswer(const std::uint8_t* data, std::size_t n) noexcept;
  void fillPacket() noexcept;

  SimRobot& robot_;
  Parameters params_;
  module::DeviceServer server_;
  module::LolaSensorPacket packet_;
  module::LolaActuatorPacket actuator_;
  MotorCommand command_;
  std::uint8_t out_[module::kMaxPacketSize];
  std::uint64_t cycles_ = 0, missed_ = 0, bad_ = 0, late_ = 0;
  double next_send_ = -1.0;  // real time: steady-clock time of the next packet
};

}  // namespace naowalk::sim
