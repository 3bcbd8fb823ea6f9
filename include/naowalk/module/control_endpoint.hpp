// ControlEndpoint — a line-based text socket through which a behaviour process or a script drives the module.
//
// One command per line ('\n', an optional '\r' before it is ignored), one reply line per command:
//
// | command | reply | effect |
// |---|---|---|
// | `wakeUp` | `ok` | rest/fallen → stiffness ramp → standing |
// | `rest` | `ok` | sit down, then stiffness off |
// | `moveInit` | `ok` | as wakeUp when not awake |
// | `moveToward X Y T` | `ok` | normalised velocity, each in −1..1 (clipped), scaled by the planner's maxima |
// | `move VX VY VT` | `ok` | velocity in m/s, m/s, rad/s |
// | `walkOnSpot` | `ok` | step in place |
// | `stopMove` | `ok` | finish the step, close the feet, stand |
// | `moveIsActive` | `true` / `false` | walking or stopping |
// | `getRobotPosition` | `X Y THETA` | odometry [m, m, rad] |
// | `config balance open\|avc\|timing\|both` | `ok` | run-time balance configuration (paper §5) |
// | `config rebuild_gains 1` | `ok: …` | rebuild the MPC gains for the measured packet period |
// | `config NAME VALUE` | `ok` | rebuild the engine with one parameter changed (names of visitParameters) |
// | `status` | one-line JSON | state, cycles, missed deadlines, last cycle time, balance, odometry, … |
// | `help` | command list | |
// Anything else — unknown command, wrong argument count, a number that does not parse or is not finite —
// gets `error: <reason>`. A line longer than `max_line_length` gets `error: line too long` and the client is
// disconnected (its stream can no longer be split into lines reliably).
//
// Threading: the endpoint runs its own io_context on its own thread; it reaches the cycle only through the
// module's lock-free mailbox and status seqlock, so no client — slow, flooding or stalled — can delay a cycle.
// A client is served one line at a time (the next line is read after the reply is written), so a client that
// never reads its replies only stalls itself. At most `max_clients` are connected; more are told
// `error: too many clients` and closed.
//
// Parameters (`ControlEndpoint::Parameters`):
//
// | name | unit | default | meaning |
// |---|---|---|---|
// | max_line_length | bytes | 256 | longest accepted command line (without the newline), 16..65536 |
// | max_clients | – | 4 | simultaneous connections, 1..64 |
#pragma once

#include "naowalk/module/locomotion_module.hpp"

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace naowalk::module {

/// Execute one command line (without its newline) against `m`; returns the reply line (without newline).
/// This is the whole command language; the socket part only frames lines. Never throws.
std::string executeControlLine(LocomotionModule& m, const std::string& line);

/// ControlEndpoint::Parameters (outside the class so it can be a default argument of its members).
struct ControlEndpointParameters {
  std::size_t max_line_length = 256;
  int max_clients = 4;
};

class ControlEndpoint {
 public:
  using Parameters = ControlEndpointParameters;

  /// Listen on a UNIX stream socket at `path` (a stale socket file there is replaced).
  /// Throws std::invalid_argument for bad parameters, std::runtime_error if it cannot listen.
  static std::unique_ptr<ControlEndpoint> listenUnix(LocomotionModule& m, const std::string& path,
                                                     const Parameters& p = {});
  /// Listen on TCP 127.0.0.1:`port` (0: any free port, see port()). Loopback only: the protocol has no
  /// authentication.
  static std::unique_ptr<ControlEndpoint> listenTcp(LocomotionModule& m, std::uint16_t port,
                                                    const Parameters& p = {});

  virtual ~ControlEndpoint() = default;
  /// Start serving on the endpoint's own thread.
  virtual void start() = 0;
  /// Close every connection, stop and join the thread (idempotent; also done by the destructor).
  virtual void stop() = 0;
  /// The TCP port (0 for a UNIX socket).
  virtual std::uint16_t port() const noexcept = 0;
  virtual std::size_t clientCount() const noexcept = 0;
  /// Lines answered since start (all clients).
  virtual std::uint64_t linesServed() const noexcept = 0;
};

/// Validate endpoint parameters (throws std::invalid_argument naming the parameter and the limit).
void validate(const ControlEndpoint::Parameters& p);

/// A blocking client for the control socket (naowalk-replay, tests, scripts written in C++).
class ControlClient {
 public:
  ControlClient();
  ~ControlClient();
  ControlClient(const ControlClient&) = delete;
  ControlClient& operator=(const ControlClient&) = delete;
  bool connectUnix(const std::string& path);
  bool connectTcp(std::uint16_t port);
  /// Send `line` (a newline is appended) and wait up to `timeout` s for the reply line.
  /// Returns false on timeout, disconnect or error; `reply` is the line without its newline.
  bool request(const std::string& line, std::string& reply, double timeout = 2.0);
  /// Send raw bytes without waiting (tests: partial lines, floods).
  bool sendRaw(const std::string& bytes);
  /// Read one reply line (see request()).
  bool readLine(std::string& line, double timeout = 2.0);
  void close();
  int nativeHandle() const noexcept { return fd_; }

 private:
  int fd_ = -1;
  std::string pending_;
};

}  // namespace naowalk::module
