// DeviceLink / DeviceServer — the two ends of the LoLA device socket (src/module/README.md "Transport and timing").
//
// LoLA is a UNIX *stream* socket server at /tmp/robocup with one client; it pushes one sensor packet per
// cycle and expects one actuator packet back. A stream has no message boundaries, so both ends frame
// the byte stream with `scanMessage` (msgpack.hpp): a buffered partial packet waits for its remaining bytes,
// two packets read at once are handed out one at a time, a stream that cannot be framed (garbage, or a
// packet > kMaxPacketSize) is reported so the owner drops the connection.
//
// `DeviceLink` is the module's (client) end: connect, receive with a timeout (poll, then one read), send
// each packet in a single write (§5b checklist: public clients break on split or merged packets). Receive
// and send never allocate, never throw and are safe to call from the real-time cycle. Boost.Asio provides
// the sockets; the real-time path uses them synchronously (poll + read_some), so no handler is ever queued.
//
// `DeviceServer` is the device's (server) end, for our own device servers: naowalk-replay, the module
// tests, the latency benchmark. It listens on a path (replacing a stale socket file), accepts one client.
//
// `replayLog` is naowalk-replay's core: a DeviceServer that feeds a recorded cycle log to a running module
// and checks every answer against the recorded command.
#pragma once

#include "naowalk/module/config.hpp"             // ModuleConfig (replay)
#include "naowalk/module/locomotion_module.hpp"  // ModuleCommand (replay)
#include "naowalk/module/msgpack.hpp"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

namespace naowalk::module {

/// Outcome of a receive call.
enum class ReceiveStatus : std::uint8_t {
  Packet,   ///< one complete message is available
  Timeout,  ///< nothing complete within the timeout (a partial message stays buffered)
  Closed,   ///< the peer closed the connection (a partial message is discarded)
  Error,    ///< framing error (see `framingError()`) or socket error: drop the connection
};

/// Frames a byte stream into MessagePack messages (shared by both ends). Fixed buffer, no allocation.
class MessageStream {
 public:
  /// Wait up to `timeout` seconds (≤ 0: do not wait) on `fd` for one complete message.
  /// On Packet, [data, data + n) stays valid until the next call.
  ReceiveStatus receive(int fd, double timeout, const std::uint8_t*& data, std::size_t& n) noexcept;
  /// True if bytes beyond the last returned message are already buffered (the peer is ahead of us).
  bool hasBufferedBytes() const noexcept { return have_ > consumed_; }
  DecodeError framingError() const noexcept { return framing_error_; }
  void clear() noexcept { have_ = consumed_ = 0; framing_error_ = DecodeError::None; }

 private:
  std::uint8_t buf_[2 * kMaxPacketSize];
  std::size_t have_ = 0;
  std::size_t consumed_ = 0;
  DecodeError framing_error_ = DecodeError::None;
};

/// Write all `n` bytes with one send() call (looping only if the kernel takes fewer). MSG_NOSIGNAL: a
/// vanished peer is an error return, not SIGPIPE. Returns false on error.
bool sendAll(int fd, const std::uint8_t* data, std::size_t n) noexcept;

/// The module's end of the device socket.
class DeviceLink {
 public:
  explicit DeviceLink(std::string path);
  ~DeviceLink();
  DeviceLink(const DeviceLink&) = delete;
  DeviceLink& operator=(const DeviceLink&) = delete;

  const std::string& path() const noexcept { return path_; }
  /// One connection attempt (closes a previous connection first). Not for the cycle path.
  bool connect() noexcept;
  bool connected() const noexcept;
  void close() noexcept;
  /// See MessageStream::receive. On Closed/Error the link closes itself.
  ReceiveStatus receive(double timeout, const std::uint8_t*& data, std::size_t& n) noexcept;
  /// One packet, one write. On failure the link closes itself and returns false.
  bool send(const std::uint8_t* data, std::size_t n) noexcept;
  /// The socket descriptor (−1 when closed), e.g. for a watchdog that must write the hold itself.
  int nativeHandle() const noexcept;
  /// Why the last receive returned Error (None for a socket error).
  DecodeError framingError() const noexcept { return last_error_; }
  bool hasBufferedBytes() const noexcept { return stream_.hasBufferedBytes(); }

 private:
  struct Impl;
  std::string path_;
  std::unique_ptr<Impl> impl_;
  MessageStream stream_;
  DecodeError last_error_ = DecodeError::None;
};

/// The device's end: a listening UNIX stream socket serving one client at a time.
class DeviceServer {
 public:
  /// Listens on `path` (an existing socket file there is removed first). Throws std::runtime_error.
  explicit DeviceServer(std::string path);
  ~DeviceServer();  ///< closes everything and removes the socket file
  DeviceServer(const DeviceServer&) = delete;
  DeviceServer& operator=(const DeviceServer&) = delete;

  const std::string& path() const noexcept { return path_; }
  /// Wait up to `timeout` s for a client (drops a previous one). True once one is connected.
  bool accept(double timeout) noexcept;
  bool connected() const noexcept;
  void closeClient() noexcept;
  bool send(const std::uint8_t* data, std::size_t n) noexcept;
  ReceiveStatus receive(double timeout, const std::uint8_t*& data, std::size_t& n) noexcept;
  int clientHandle() const noexcept;

 private:
  struct Impl;
  std::string path_;
  std::unique_ptr<Impl> impl_;
  MessageStream stream_;
};

/// Seconds on the steady clock (the module's and the servers' common time base).
double steadySeconds() noexcept;

}  // namespace naowalk::module

// ------------------------------------------------------------------------------------------------- replay
namespace naowalk::module {

/// How `replayLog` feeds a recorded cycle log to a running module.
///
/// | name | unit | default | meaning |
/// |---|---|---|---|
/// | recorded_rate | bool | false | pace packets at the recorded intervals (false: as fast as the module answers) |
/// | tolerance | rad, 0..1 | 1e-5 | largest accepted |sent − recorded| per joint position and stiffness |
/// | answer_timeout | s | 1.0 | an answer not received by then is a missed answer |
/// | connect_timeout | s | 10.0 | wait for the module to (re)connect |
/// | control | – | empty | issues one control line, true if the reply is "ok"; re-issues the logged API calls |
struct ReplayOptions {
  bool recorded_rate = false;
  double tolerance = 1e-5;
  double answer_timeout = 1.0;
  double connect_timeout = 10.0;
  std::function<bool(const std::string& line)> control;
};

struct ReplayResult {
  std::uint64_t records = 0;             ///< records read from the log
  std::uint64_t compared = 0;            ///< answers compared with the recorded command
  std::uint64_t mismatched = 0;          ///< cycles with a deviation beyond the tolerance
  std::uint64_t missed_answers = 0;      ///< no answer within answer_timeout
  std::uint64_t bad_answers = 0;         ///< an answer that did not decode
  std::uint64_t skipped = 0;             ///< recorded cycles not comparable (watchdog hold in the recording)
  std::uint64_t events = 0;              ///< API calls re-issued
  std::uint64_t first_mismatch = 0;      ///< log cycle of the first mismatch (valid if mismatched > 0)
  JointArray max_position_deviation{};   ///< per joint [rad]
  JointArray max_stiffness_deviation{};  ///< per joint
  std::string error;                     ///< why the replay stopped early (empty: it ran to the end)
  bool passed() const noexcept {
    return error.empty() && mismatched == 0 && missed_answers == 0 && bad_answers == 0 && compared > 0;
  }
};

/// The module configuration to replay a log with: the one it was recorded with (the log header's metadata),
/// except the watchdog deadline, at its maximum. A replay compares every answer bit for bit, and a watchdog
/// hold is the module's defined answer to a cycle that is late on the replaying machine (slow, loaded, or
/// running sanitizer code): with the recorded 6 ms one preempted cycle answers with the previous command, and
/// the replay would judge the machine's speed instead of the behaviour. Throws std::runtime_error if the log
/// cannot be opened or its header read, std::invalid_argument if its metadata is not a valid configuration.
ModuleConfig replayConfig(const std::string& log_path);

/// The control line that reproduces a logged API call ("wakeUp", "move 0.1 0 0" with 17 digits, ...).
std::string controlLineFor(const ModuleCommand& c);

/// Serve the log's sensor packets (bytes exactly as recorded) on `server` to a module, re-issue the logged
/// API calls through `options.control` just before the packet of the cycle they were applied in, and compare
/// each answer with the recorded command. A connection start in the log (other than the first) closes the
/// client and waits for the module to reconnect. Throws std::runtime_error if the log cannot be opened.
ReplayResult replayLog(const std::string& log_path, DeviceServer& server, const ReplayOptions& options);

}  // namespace naowalk::module
