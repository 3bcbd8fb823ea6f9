// DeviceLink / DeviceServer: see device_link.hpp.
#include "naowalk/module/device_link.hpp"

#include "naowalk/module/cycle_log.hpp"
#include "naowalk/module/lola.hpp"

#include <boost/asio/io_context.hpp>
#include <boost/asio/local/stream_protocol.hpp>

#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <thread>
#include <utility>

namespace naowalk::module {

namespace local = boost::asio::local;

double steadySeconds() noexcept {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

namespace {

/// poll() for readability; returns >0 readable, 0 timeout, <0 error. EINTR retried with the rest of the time.
int waitReadable(int fd, double timeout) noexcept {
  const double end = steadySeconds() + (timeout > 0.0 ? timeout : 0.0);
  for (;;) {
    const double left = end - steadySeconds();
    const int ms = left > 0.0 ? static_cast<int>(std::ceil(left * 1000.0)) : 0;
    pollfd p{fd, POLLIN, 0};
    const int r = ::poll(&p, 1, ms);
    if (r < 0 && errno == EINTR) continue;
    if (r > 0 && (p.revents & (POLLIN | POLLHUP | POLLERR)) == 0) return 0;
    return r;
  }
}

}  // namespace

bool sendAll(int fd, const std::uint8_t* data, std::size_t n) noexcept {
  if (fd < 0) return false;
  std::size_t done = 0;
  while (done < n) {
    const ssize_t w = ::send(fd, data + done, n - done, MSG_NOSIGNAL);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    done += static_cast<std::size_t>(w);
  }
  return true;
}

ReceiveStatus MessageStream::receive(int fd, double timeout, const std::uint8_t*& data, std::size_t& n) noexcept {
  // Drop the message handed out last time (bounded memmove of at most the buffer).
  if (consumed_ > 0) {
    std::memmove(buf_, buf_ + consumed_, have_ - consumed_);
    have_ -= consumed_;
    consumed_ = 0;
  }
  const double end = steadySeconds() + (timeout > 0.0 ? timeout : 0.0);
  for (;;) {
    if (have_ > 0) {
      const FrameScan s = scanMessage(buf_, have_);
      if (s.length > 0) {
        consumed_ = s.length;
        data = buf_;
        n = s.length;
        return ReceiveStatus::Packet;
      }
      if (s.error != DecodeError::None) {
        framing_error_ = s.error;
        return ReceiveStatus::Error;
      }
    }
    if (fd < 0) return ReceiveStatus::Error;
    if (have_ == sizeof(buf_)) {  // cannot happen (scanMessage reports Oversized first); defensive
      framing_error_ = DecodeError::Oversized;
      return ReceiveStatus::Error;
    }
    // One deadline for the whole message: a packet split across reads waits only for the rest.
    const int r = waitReadable(fd, end - steadySeconds());
    if (r == 0) return ReceiveStatus::Timeout;
    if (r < 0) return ReceiveStatus::Error;
    const ssize_t got = ::recv(fd, buf_ + have_, sizeof(buf_) - have_, 0);
    if (got == 0) {
      clear();
      return ReceiveStatus::Closed;
    }
    if (got < 0) {
      if (errno == EINTR || errno == EAGAIN) continue;
      clear();
      return ReceiveStatus::Closed;
    }
    have_ += static_cast<std::size_t>(got);
  }
}

// ---------------------------------------------------------------- DeviceLink

struct DeviceLink::Impl {
  boost::asio::io_context io;
  local::stream_protocol::socket socket{io};
};

DeviceLink::DeviceLink(std::string path) : path_(std::move(path)), impl_(std::make_unique<Impl>()) {}
DeviceLink::~DeviceLink() { close(); }

bool DeviceLink::connect() noexcept {
  close();
  boost::system::error_code ec;
  try {
    impl_->socket.connect(local::stream_protocol::endpoint(path_), ec);
  } catch (...) {  // an over-long path throws from the endpoint constructor
    return false;
  }
  if (ec) {
    impl_->socket.close(ec);
    return false;
  }
  stream_.clear();
  return true;
}

bool DeviceLink::connected() const noexcept { return impl_->socket.is_open(); }

void DeviceLink::close() noexcept {
  boost::system::error_code ec;
  if (impl_->socket.is_open()) {
    impl_->socket.shutdown(local::stream_protocol::socket::shutdown_both, ec);
    impl_->socket.close(ec);
  }
  stream_.clear();
}

int DeviceLink::nativeHandle() const noexcept {
  return impl_->socket.is_open() ? const_cast<Impl&>(*impl_).socket.native_handle() : -1;
}

ReceiveStatus DeviceLink::receive(double timeout, const std::uint8_t*& data, std::size_t& n) noexcept {
  if (!connected()) return ReceiveStatus::Closed;
  const ReceiveStatus s = stream_.receive(nativeHandle(), timeout, data, n);
  if (s == ReceiveStatus::Closed || s == ReceiveStatus::Error) {
    last_error_ = stream_.framingError();
    close();  // a stream that cannot be framed cannot be resynchronised: start a new connection
  }
  return s;
}

bool DeviceLink::send(const std::uint8_t* data, std::size_t n) noexcept {
  if (!sendAll(nativeHandle(), data, n)) {
    close();
    return false;
  }
  return true;
}

// ---------------------------------------------------------------- DeviceServer

struct DeviceServer::Impl {
  boost::asio::io_context io;
  local::stream_protocol::acceptor acceptor{io};
  local::stream_protocol::socket client{io};
};

DeviceServer::DeviceServer(std::string path) : path_(std::move(path)), impl_(std::make_unique<Impl>()) {
  ::unlink(path_.c_str());
  boost::system::error_code ec;
  const local::stream_protocol::endpoint ep(path_);
  impl_->acceptor.open(ep.protocol(), ec);
  if (!ec) impl_->acceptor.bind(ep, ec);
  if (!ec) impl_->acceptor.listen(4, ec);
  if (ec) throw std::runtime_error("DeviceServer: cannot listen on " + path_ + ": " + ec.message());
}

DeviceServer::~DeviceServer() {
  closeClient();
  boost::system::error_code ec;
  impl_->acceptor.close(ec);
  ::unlink(path_.c_str());
}

bool DeviceServer::accept(double timeout) noexcept {
  closeClient();
  if (waitReadable(impl_->acceptor.native_handle(), timeout) <= 0) return false;
  boost::system::error_code ec;
  impl_->acceptor.accept(impl_->client, ec);
  if (ec) return false;
  stream_.clear();
  return true;
}

bool DeviceServer::connected() const noexcept { return impl_->client.is_open(); }

void DeviceServer::closeClient() noexcept {
  boost::system::error_code ec;
  if (impl_->client.is_open()) {
    impl_->client.shutdown(local::stream_protocol::socket::shutdown_both, ec);
    impl_->client.close(ec);
  }
  stream_.clear();
}

int DeviceServer::clientHandle() const noexcept {
  return impl_->client.is_open() ? const_cast<Impl&>(*impl_).client.native_handle() : -1;
}

bool DeviceServer::send(const std::uint8_t* data, std::size_t n) noexcept {
  return sendAll(clientHandle(), data, n);
}

ReceiveStatus DeviceServer::receive(double timeout, const std::uint8_t*& data, std::size_t& n) noexcept {
  if (!connected()) return ReceiveStatus::Closed;
  return stream_.receive(clientHandle(), timeout, data, n);
}

// ---------------------------------------------------------------- replay

std::string controlLineFor(const ModuleCommand& c) {
  char buf[128];
  switch (c.call) {
    case ApiCall::WakeUp: return "wakeUp";
    case ApiCall::Rest: return "rest";
    case ApiCall::WalkOnSpot: return "walkOnSpot";
    case ApiCall::StopMove: return "stopMove";
    case ApiCall::Move:
      // 17 significant digits: the module parses back exactly the doubles it logged.
      std::snprintf(buf, sizeof(buf), "move %.17g %.17g %.17g", c.a, c.b, c.c);
      return buf;
    case ApiCall::Balance: {
      BalanceMode m;
      if (!balanceModeOf(static_cast<int>(c.a), m)) return "";
      return std::string("config balance ") + balanceModeName(m);
    }
    case ApiCall::None: break;
  }
  return "";
}

ModuleConfig replayConfig(const std::string& log_path) {
  std::ifstream file(log_path, std::ios::binary);
  if (!file) throw std::runtime_error("cannot open log " + log_path);
  CycleLogReader reader(file);
  ModuleConfig c;
  applyConfigText(reader.header().metadata, c, log_path);
  c.module.answer_deadline = LocomotionModule::Parameters::kMaxAnswerDeadline;
  return c;
}

ReplayResult replayLog(const std::string& log_path, DeviceServer& server, const ReplayOptions& o) {
  std::ifstream file(log_path, std::ios::binary);
  if (!file) throw std::runtime_error("cannot open log " + log_path);
  CycleLogReader reader(file);
  const CycleLogHeader& h = reader.header();
  if (h.telemetry_version != CycleEvents::kVersion) {
    ReplayResult res;
    res.error = "log telemetry version " + std::to_string(h.telemetry_version) + ", this build reads version " +
                std::to_string(CycleEvents::kVersion) + " (regenerate the log)";
    return res;
  }
  ReplayResult res;
  auto record = std::make_unique<CycleLogRecord>();  // ~13 KB: not on the stack
  LolaActuatorPacket answer;
  double last_send = 0.0, last_recorded = 0.0;
  bool first = true;
  for (;;) {
    const LogReadStatus st = reader.next(*record);
    if (st == LogReadStatus::End) break;
    if (st == LogReadStatus::BadChecksum) {
      res.error = "log record with a bad checksum at byte " + std::to_string(reader.offset());
      break;
    }
    if (st != LogReadStatus::Record) {
      // An interrupted log ends inside its last record: replay what is complete, but say so.
      if (st != LogReadStatus::Truncated || res.records == 0)
        res.error = std::string("log: ") + describe(st) + " at byte " + std::to_string(reader.offset());
      break;
    }
    ++res.records;
    const CycleLogRecord& r = *record;

    if ((r.flags & kFlagConnectionStart) || first || !server.connected()) {
      if (!first || !server.connected()) {
        if (!server.accept(o.connect_timeout)) {
          res.error = "the module did not connect to " + server.path();
          break;
        }
      }
    }
    first = false;

    if (r.telemetry_size < sizeof(CycleEvents)) {
      res.error = "record " + std::to_string(r.cycle) + " has no module events (telemetry too short)";
      break;
    }
    CycleEvents ev;
    std::memcpy(static_cast<void*>(&ev), r.telemetry.data(), sizeof(ev));
    for (std::uint8_t i = 0; i < ev.event_count && i < CycleEvents::kMaxEvents; ++i) {
      const std::string line = controlLineFor(ev.events[i]);
      if (line.empty()) continue;
      if (!o.control) {
        res.error = "the log has API calls (" + line + ") but no control connection was given";
        break;
      }
      if (!o.control(line)) {
        res.error = "control command rejected: " + line;
        break;
      }
      ++res.events;
    }
    if (!res.error.empty()) break;

    if (o.recorded_rate && res.records > 1) {
      const double wait = (r.receive_time - last_recorded) - (steadySeconds() - last_send);
      if (wait > 0.0 && wait < 1.0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
    }
    last_recorded = r.receive_time;
    last_send = steadySeconds();
    if (!server.send(r.sensor_bytes.data(), r.sensor_bytes_size)) {
      res.error = "the module disconnected";
      break;
    }
    const std::uint8_t* a = nullptr;
    std::size_t n = 0;
    if (server.receive(o.answer_timeout, a, n) != ReceiveStatus::Packet) {
      ++res.missed_answers;
      continue;
    }
    if (decodeActuatorPacket(a, n, answer) != DecodeError::None) {
      ++res.bad_answers;
      continue;
    }
    if (r.flags & kFlagWatchdog) {  // the recording itself missed this deadline: nothing to compare with
      ++res.skipped;
      continue;
    }
    const MotorCommand sent = toMotorCommand(answer);
    bool bad = false;
    for (std::size_t j = 0; j < kJointCount; ++j) {
      // The recorded command went out as float32 too: compare what the wire can carry.
      const double dp = std::fabs(sent.position[j] - double(static_cast<float>(r.command.position[j])));
      const double ds = std::fabs(sent.stiffness[j] - double(static_cast<float>(r.command.stiffness[j])));
      res.max_position_deviation[j] = std::max(res.max_position_deviation[j], dp);
      res.max_stiffness_deviation[j] = std::max(res.max_stiffness_deviation[j], ds);
      bad = bad || !(dp <= o.tolerance) || !(ds <= o.tolerance);
    }
    ++res.compared;
    if (bad) {
      if (res.mismatched == 0) res.first_mismatch = r.cycle;
      ++res.mismatched;
    }
  }
  return res;
}

}  // namespace naowalk::module
