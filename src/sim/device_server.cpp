#include "naowalk/sim/device_server.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

namespace naowalk::sim {

namespace {
void need(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("SimDeviceServer: ") + what);
}

const std::string& checkedPath(const DeviceServerParameters& p, const std::string& path) {
  need(std::isfinite(p.answer_timeout) && p.answer_timeout > 0.0 && p.answer_timeout <= 60.0,
       "answer_timeout must be in (0, 60] s");
  need(std::isfinite(p.answer_window) && p.answer_window > 0.0 && p.answer_window <= 1.0,
       "answer_window must be in (0, 1]");
  return path;
}
}  // namespace

SimDeviceServer::SimDeviceServer(SimRobot& robot, const std::string& socket_path, const MotorCommand& initial,
                                 const Parameters& p)
    : robot_(robot), params_(p), server_(checkedPath(p, socket_path)) {
  // Plausible idle values for what the simulation does not model (nao-facts §5b checklist): joints warm,
  // battery full, nothing touched, all statuses normal.
  packet_.temperature.fill(30.0f);
  setCommand(initial);
}

SimDeviceServer::~SimDeviceServer() = default;

bool SimDeviceServer::waitForClient(double timeout) { return server_.accept(timeout); }
bool SimDeviceServer::connected() const noexcept { return server_.connected(); }
const std::string& SimDeviceServer::path() const noexcept { return server_.path(); }

void SimDeviceServer::setCommand(const MotorCommand& c) noexcept {
  module::toActuatorPacket(c, actuator_);
  command_ = module::toMotorCommand(actuator_);
}

void SimDeviceServer::fillPacket() noexcept {
  const RawSensors& s = robot_.sensors();
  packet_.accelerometer = s.accelerometer;
  packet_.gyroscope = s.gyroscope;
  packet_.angles = s.angles;
  packet_.fsr = s.fsr;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    packet_.position[i] = static_cast<float>(s.position[i]);
    packet_.stiffness[i] = static_cast<float>(s.stiffness[i]);
  }
}

bool SimDeviceServer::applyAnswer(const std::uint8_t* data, std::size_t n) noexcept {
  // decodeActuatorPacket merges: keys absent from this packet keep their previous values (LoLA keeps the
  // last state too), so rUNSWift-style partial packets work. On error `actuator_` is untouched.
  if (module::decodeActuatorPacket(data, n, actuator_) != module::DecodeError::None) {
    ++bad_;
    return false;
  }
  command_ = module::toMotorCommand(actuator_);
  return true;
}

CycleOutcome SimDeviceServer::exchange() noexcept {
  CycleOutcome out;
  out.sensor_time = robot_.time();
  ++cycles_;
  const double period = robot_.parameters().control_period;

  if (!params_.lock_step) {
    // Wall-clock pacing: the packet of this cycle leaves at next_send_.
    const double now = module::steadySeconds();
    if (next_send_ < 0.0 || now > next_send_ + 0.5) next_send_ = now;  // first cycle, or a long stall
    while (module::steadySeconds() < next_send_)
      std::this_thread::sleep_for(std::chrono::duration<double>(next_send_ - module::steadySeconds()));
    // A late answer of an earlier cycle is still the newest command the device has: apply it first.
    if (server_.connected()) {
      const std::uint8_t* data = nullptr;
      std::size_t n = 0;
      while (server_.receive(0.0, data, n) == module::ReceiveStatus::Packet) {
        if (applyAnswer(data, n)) out.late_applied = true;
      }
    }
  }

  if (server_.connected()) {
    fillPacket();
    const std::size_t k = module::encodeSensorPacket(packet_, out_, sizeof(out_));
    out.sent = k > 0 && server_.send(out_, k);  // one packet, one write (§5b checklist)
    if (!out.sent) server_.closeClient();
  }

  if (out.sent) {
    const double deadline = params_.lock_step ? module::steadySeconds() + params_.answer_timeout
                                              : next_send_ + params_.answer_window * period;
    for (;;) {
      const double left = deadline - module::steadySeconds();
      if (left <= 0.0) break;
      const std::uint8_t* data = nullptr;
      std::size_t n = 0;
      const module::ReceiveStatus st = server_.receive(left, data, n);
      if (st == module::ReceiveStatus::Packet) {
        out.answered = applyAnswer(data, n);
        break;
      }
      if (st == module::ReceiveStatus::Closed || st == module::ReceiveStatus::Error) {
        server_.closeClient();
        break;
      }
    }
  }
  if (!out.answered) {
    ++missed_;  // the previous command is held (command_ unchanged)
    if (!params_.lock_step && out.sent) ++late_;
  }

  return out;
}

void SimDeviceServer::advance() noexcept {
  robot_.setCommand(command_);
  robot_.stepControlPeriod();
  if (!params_.lock_step) next_send_ += robot_.parameters().control_period;
}

}  // namespace naowalk::sim
