#include "naowalk/sim/device_server.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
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
  need(std::isfinite(p.reconnect_timeout) && p.reconnect_timeout >= 0.0 && p.reconnect_timeout <= 60.0,
       "reconnect_timeout must be in [0, 60] s");
  return path;
}

constexpr const char* kFaultNames[kFaultKindCount] = {
    "imu-nan", "imu-inf", "joint-nan", "joint-inf", "imu-stuck", "fsr-dropout", "fsr-saturation",
    "skip",    "late",    "duplicate", "truncated", "close",     "restart"};

// Marker values (never produced by the simulation) for the non-finite faults, and their wire replacements.
constexpr float kNanMark = -98765.4375f;
constexpr float kInfMark = -87654.3125f;
constexpr std::uint32_t kNanBits = 0x7fc00000u, kInfBits = 0x7f800000u;

std::uint32_t floatBits(float f) noexcept {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

/// Replace every float32 (0xca + 4 big-endian bytes) carrying a marker by NaN / +Inf. The packet's framing is
/// untouched (same length, same types): a well-framed packet with non-finite readings, as a broken device sends.
void markNonFinite(std::uint8_t* b, std::size_t n) noexcept {
  const std::uint32_t nan_mark = floatBits(kNanMark), inf_mark = floatBits(kInfMark);
  for (std::size_t i = 0; i + 5 <= n; ++i) {
    if (b[i] != 0xca) continue;
    const std::uint32_t u = (std::uint32_t(b[i + 1]) << 24) | (std::uint32_t(b[i + 2]) << 16) |
                            (std::uint32_t(b[i + 3]) << 8) | std::uint32_t(b[i + 4]);
    if (u != nan_mark && u != inf_mark) continue;
    const std::uint32_t r = u == nan_mark ? kNanBits : kInfBits;
    b[i + 1] = std::uint8_t(r >> 24), b[i + 2] = std::uint8_t(r >> 16), b[i + 3] = std::uint8_t(r >> 8),
    b[i + 4] = std::uint8_t(r);
    i += 4;
  }
}

void sleepSeconds(double s) noexcept {
  if (s > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(s));
}
}  // namespace

const char* faultKindName(FaultKind k) noexcept {
  const auto i = static_cast<std::size_t>(k);
  return i < kFaultKindCount ? kFaultNames[i] : "?";
}

bool parseFaultKind(const std::string& name, FaultKind& out) noexcept {
  for (std::size_t i = 0; i < kFaultKindCount; ++i) {
    if (name == kFaultNames[i]) {
      out = static_cast<FaultKind>(i);
      return true;
    }
  }
  return false;
}

std::string faultKindNames() {
  std::string s;
  for (const char* n : kFaultNames) s += (s.empty() ? "" : ", ") + std::string(n);
  return s;
}

void validate(const FaultSpec& f) {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("FaultSpec: ") + what);
  };
  need(static_cast<std::size_t>(f.kind) < kFaultKindCount, "kind is not a FaultKind");
  need(std::isfinite(f.time) && f.time >= 0.0, "time must be >= 0 s");
  need(f.cycles >= 1 && f.cycles <= 100000, "cycles must be in [1, 100000]");
  need(std::isfinite(f.late_delay) && f.late_delay > 0.0 && f.late_delay <= 1.0, "late_delay must be in (0, 1] s");
  need(f.truncate_bytes >= 1 && f.truncate_bytes <= static_cast<int>(module::kSensorPacketSize) - 1,
       "truncate_bytes must be in [1, 895]");
}

FaultSpec parseFaultSpec(const std::string& text) {
  // KIND@TIME[xCYCLES]
  const std::size_t at = text.find('@');
  if (at == std::string::npos)
    throw std::invalid_argument("--fault '" + text + "': expected KIND@TIME[xCYCLES] (kinds: " + faultKindNames() + ")");
  FaultSpec f;
  if (!parseFaultKind(text.substr(0, at), f.kind))
    throw std::invalid_argument("--fault '" + text + "': unknown kind (" + faultKindNames() + ")");
  const std::string rest = text.substr(at + 1);
  const std::size_t x = rest.find('x');
  try {
    std::size_t used = 0;
    const std::string t = rest.substr(0, x);
    f.time = std::stod(t, &used);
    if (used != t.size()) throw std::invalid_argument("time");
    if (x != std::string::npos) {
      const std::string c = rest.substr(x + 1);
      f.cycles = std::stoi(c, &used);
      if (used != c.size()) throw std::invalid_argument("cycles");
    }
  } catch (const std::exception&) {
    throw std::invalid_argument("--fault '" + text + "': TIME must be a number of seconds, CYCLES an integer");
  }
  validate(f);
  return f;
}

SimDeviceServer::SimDeviceServer(SimRobot& robot, const std::string& socket_path, const MotorCommand& initial,
                                 const Parameters& p)
    : robot_(robot),
      params_(p),
      path_(checkedPath(p, socket_path)),
      server_(std::make_unique<module::DeviceServer>(socket_path)) {
  // Plausible idle values for what the simulation does not model (src/module/README.md "Stand-in checklist"): joints warm,
  // battery full, nothing touched, all statuses normal.
  packet_.temperature.fill(30.0f);
  setCommand(initial);
}

SimDeviceServer::~SimDeviceServer() = default;

bool SimDeviceServer::waitForClient(double timeout) {
  if (!server_) return false;
  const bool ok = server_->accept(timeout);
  if (ok) {
    ++accepts_;
    ever_connected_ = true;
  }
  return ok;
}
bool SimDeviceServer::connected() const noexcept { return server_ && server_->connected(); }
const std::string& SimDeviceServer::path() const noexcept { return path_; }

void SimDeviceServer::setFaults(const std::vector<FaultSpec>& faults, double time_offset) {
  for (const FaultSpec& f : faults) validate(f);
  faults_ = faults;
  fault_offset_ = time_offset;
  stuck_valid_ = false;
}

std::uint64_t SimDeviceServer::faultTotal() const noexcept {
  std::uint64_t n = 0;
  for (std::uint64_t c : fault_counts_) n += c;
  return n;
}

bool SimDeviceServer::active(const FaultSpec& f, double t) const noexcept {
  // Cycle-index window [time, time + cycles·T): half a period of slack absorbs the robot clock's ulp drift.
  const double T = robot_.parameters().control_period;
  return t >= f.time - 0.5 * T && t < f.time + (static_cast<double>(f.cycles) - 0.5) * T;
}

bool SimDeviceServer::corrupt(double t) noexcept {
  bool stuck_now = false, non_finite = false;
  for (const FaultSpec& f : faults_) {
    if (!active(f, t)) continue;
    // The LoLA encoder writes non-finite values as 0 (our side never sends NaN), so the fault writes marker
    // values here and encodeFaulty() replaces their float32 bytes on the wire by NaN / +Inf.
    const float nan = kNanMark, inf = kInfMark;
    switch (f.kind) {
      case FaultKind::ImuNan:
      case FaultKind::ImuInf: {
        const float v = f.kind == FaultKind::ImuNan ? nan : inf;
        packet_.accelerometer.fill(v);
        packet_.gyroscope.fill(v);
        packet_.angles.fill(v);
        non_finite = true;
        break;
      }
      case FaultKind::JointNan: packet_.position.fill(nan), non_finite = true; break;
      case FaultKind::JointInf: packet_.position.fill(inf), non_finite = true; break;
      case FaultKind::ImuStuck:
        if (!stuck_valid_) {  // the values of the first faulty cycle, then bit-identical repeats
          stuck_acc_ = packet_.accelerometer;
          stuck_gyro_ = packet_.gyroscope;
          stuck_angles_ = packet_.angles;
          stuck_valid_ = true;
        }
        packet_.accelerometer = stuck_acc_;
        packet_.gyroscope = stuck_gyro_;
        packet_.angles = stuck_angles_;
        stuck_now = true;
        break;
      case FaultKind::FsrDropout: packet_.fsr.fill(0.0f); break;
      case FaultKind::FsrSaturation: {
        const double sat = robot_.parameters().fsr_saturation;
        packet_.fsr.fill(static_cast<float>((sat > 0.0 ? sat : 25.0) / kGravity));
        break;
      }
      default: continue;  // not a packet-content fault
    }
    ++fault_counts_[static_cast<std::size_t>(f.kind)];
  }
  if (!stuck_now) stuck_valid_ = false;
  return non_finite;
}

bool SimDeviceServer::waitAnswer(double deadline) noexcept {
  for (;;) {
    // Lock-step: past the deadline the socket is still read once without waiting, so an answer that arrived in
    // time while this thread was not scheduled is not a missed one. Real time: the window is the wall clock's.
    const double left = std::max(0.0, deadline - module::steadySeconds());
    if (left <= 0.0 && !params_.lock_step) return false;
    const std::uint8_t* data = nullptr;
    std::size_t n = 0;
    const module::ReceiveStatus st = server_->receive(left, data, n);
    if (st == module::ReceiveStatus::Packet) return applyAnswer(data, n);
    if (st == module::ReceiveStatus::Closed || st == module::ReceiveStatus::Error) {
      dropClient();
      return false;
    }
    if (left <= 0.0) return false;
  }
}

bool SimDeviceServer::ensureClient(double t) noexcept {
  // Device-side faults: close the connection, or take the whole device down, at the first faulty cycle.
  for (const FaultSpec& f : faults_) {
    if ((f.kind != FaultKind::Close && f.kind != FaultKind::Restart) || !active(f, t)) continue;
    if (t < f.time + 0.5 * robot_.parameters().control_period) {
      ++fault_counts_[static_cast<std::size_t>(f.kind)];
      dropClient();
      if (f.kind == FaultKind::Restart) server_.reset();  // closes the listener, removes the socket file
    }
  }
  bool down = false;
  for (const FaultSpec& f : faults_)
    if ((f.kind == FaultKind::Close || f.kind == FaultKind::Restart) && active(f, t)) down = true;
  if (down) return false;
  if (!server_) {
    // The device is back: listen again on the same path (allocates once, as the restarting device would).
    try {
      server_ = std::make_unique<module::DeviceServer>(path_);
    } catch (...) {
      return false;
    }
  }
  if (server_->connected()) return true;
  if (!ever_connected_) return false;  // nobody ever connected: the old behaviour (advance without a client)
  const bool ok = server_->accept(params_.lock_step ? params_.reconnect_timeout : 0.0);
  if (ok) {
    ++accepts_;
    ++reconnects_;  // ever_connected_: this one follows a lost connection
  }
  return ok;
}

void SimDeviceServer::dropClient() noexcept {
  // Every lost connection ends here, so each is counted once (a client that closed its end is seen as a failed
  // read or write first).
  if (!server_ || !server_->connected()) return;
  server_->closeClient();
  ++disconnects_;
}

void SimDeviceServer::setCommand(const MotorCommand& c) noexcept {
  module::toActuatorPacket(c, actuator_);
  command_ = module::toMotorCommand(actuator_);
}

void fillSensorPacket(const RawSensors& s, module::LolaSensorPacket& p) noexcept {
  p.accelerometer = s.accelerometer;
  p.gyroscope = s.gyroscope;
  p.angles = s.angles;
  p.fsr = s.fsr;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    p.position[i] = static_cast<float>(s.position[i]);
    p.stiffness[i] = static_cast<float>(s.stiffness[i]);
  }
}

void SimDeviceServer::fillPacket() noexcept { fillSensorPacket(robot_.sensors(), packet_); }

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
  const double t = out.sensor_time - fault_offset_;  // scenario time of the fault windows
  bool skip = false, late = false, duplicate = false, truncated = false;
  double late_delay = 0.0;
  int truncate_bytes = 0;
  for (const FaultSpec& f : faults_) {
    if (!active(f, t)) continue;
    switch (f.kind) {
      case FaultKind::Skip: skip = true; break;
      case FaultKind::Late: late = true, late_delay = std::max(late_delay, f.late_delay); break;
      case FaultKind::Duplicate: duplicate = true; break;
      case FaultKind::Truncated: truncated = true, truncate_bytes = f.truncate_bytes; break;
      default: break;
    }
  }
  const bool have_client = ensureClient(t);
  if (params_.lock_step && have_client && server_) {
    // Answers that arrived after their cycle (e.g. to the packet following a truncated one): the newest
    // command the device has; counted, so every answer is accounted for.
    const std::uint8_t* data = nullptr;
    std::size_t n = 0;
    while (server_->connected() && server_->receive(0.0, data, n) == module::ReceiveStatus::Packet) {
      if (applyAnswer(data, n)) ++stale_;
    }
  }
  if (skip) {
    ++fault_counts_[static_cast<std::size_t>(FaultKind::Skip)];
    // Lock-step: let two periods of wall-clock time pass (on the robot the interval around a missing packet is
    // two periods), so the module's arrival clock sees the gap. Real time paces by the wall clock anyway.
    if (params_.lock_step) sleepSeconds(2.0 * period);
    return out;  // nothing sent, nothing missed: the command in force is held through advance()
  }
  if (late) {
    ++fault_counts_[static_cast<std::size_t>(FaultKind::Late)];
    sleepSeconds(late_delay);
  }

  if (!params_.lock_step) {
    // Wall-clock pacing: the packet of this cycle leaves at next_send_.
    const double now = module::steadySeconds();
    if (next_send_ < 0.0 || now > next_send_ + 0.5) next_send_ = now;  // first cycle, or a long stall
    while (module::steadySeconds() < next_send_)
      std::this_thread::sleep_for(std::chrono::duration<double>(next_send_ - module::steadySeconds()));
    // A late answer of an earlier cycle is still the newest command the device has: apply it first.
    if (connected()) {
      const std::uint8_t* data = nullptr;
      std::size_t n = 0;
      while (server_->receive(0.0, data, n) == module::ReceiveStatus::Packet) {
        if (applyAnswer(data, n)) out.late_applied = true;
      }
    }
  }

  std::size_t sent_size = 0;
  if (connected()) {
    fillPacket();
    const bool non_finite = corrupt(t);
    const std::size_t k = module::encodeSensorPacket(packet_, out_, sizeof(out_));
    if (non_finite) markNonFinite(out_, k);
    if (truncated && k > static_cast<std::size_t>(truncate_bytes)) {
      // Only the first bytes go out; no answer can come (the module waits for the rest of the message).
      ++fault_counts_[static_cast<std::size_t>(FaultKind::Truncated)];
      if (!server_->send(out_, static_cast<std::size_t>(truncate_bytes))) dropClient();
      return out;
    }
    out.sent = k > 0 && server_->send(out_, k);  // one packet, one write (§5b checklist)
    sent_size = k;
    if (!out.sent) dropClient();
  }

  if (out.sent) {
    ++well_formed_;
    const double deadline = params_.lock_step ? module::steadySeconds() + params_.answer_timeout
                                              : next_send_ + params_.answer_window * period;
    out.answered = waitAnswer(deadline);
    if (duplicate && connected()) {
      // The same bytes once more: a second, identical packet that must be answered too.
      ++fault_counts_[static_cast<std::size_t>(FaultKind::Duplicate)];
      // out_ still holds the packet just sent (the answer does not touch it).
      if (server_->send(out_, sent_size)) {
        ++well_formed_;
        const double d2 = params_.lock_step ? module::steadySeconds() + params_.answer_timeout : deadline;
        if (waitAnswer(d2)) ++answers_;
        else ++missed_;
      } else {
        dropClient();
      }
    }
  }
  if (out.answered) {
    ++answers_;
    ++answered_cycles_;
    gap_cycles_ = 0;
  }
  if (!out.answered) {
    ++missed_;  // the previous command is held (command_ unchanged)
    if (!params_.lock_step && out.sent) ++late_;
    if (gap_cycles_++ == 0) ++gaps_;
    longest_gap_ = std::max(longest_gap_, gap_cycles_);
  }

  return out;
}

void SimDeviceServer::advance() noexcept {
  robot_.setCommand(command_);
  robot_.stepControlPeriod();
  if (!params_.lock_step) next_send_ += robot_.parameters().control_period;
}

}  // namespace naowalk::sim
