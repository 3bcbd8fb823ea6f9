// ControlEndpoint and ControlClient: see control_endpoint.hpp.
#include "naowalk/module/control_endpoint.hpp"

#include "naowalk/module/device_link.hpp"  // steadySeconds

#include <boost/asio/buffer.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/local/stream_protocol.hpp>
#include <boost/asio/read_until.hpp>
#include <boost/asio/streambuf.hpp>
#include <boost/asio/write.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <istream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

namespace naowalk::module {

// ------------------------------------------------------------------------------------------ commands

namespace {

std::vector<std::string> splitWords(const std::string& line) {
  std::vector<std::string> w;
  std::istringstream is(line);
  std::string s;
  while (is >> s) w.push_back(s);
  return w;
}

/// Strict number: the whole word must parse, and the value must be finite.
bool parseNumber(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno != ERANGE && std::isfinite(v);
}

const std::string& help() {
  static const std::string text =
      "commands: wakeUp | rest | moveInit | moveToward X Y T | move VX VY VT | walkOnSpot | stopMove | "
      "moveIsActive | getRobotPosition | config balance " + balanceModeList("|") + " | config rebuild_gains 1 | "
      "config NAME VALUE | status | help";
  return text;
}

std::string okOrFull(bool ok) { return ok ? "ok" : "error: mailbox full, try again"; }

}  // namespace

std::string executeControlLine(LocomotionModule& m, const std::string& line) {
  try {
    const std::vector<std::string> w = splitWords(line);
    if (w.empty()) return "error: empty line";
    const std::string& c = w[0];
    auto arity = [&](std::size_t n) { return w.size() == n + 1; };
    auto bad = [&](const char* usage) { return std::string("error: usage: ") + usage; };

    if (c == "wakeUp" || c == "rest" || c == "moveInit" || c == "stopMove" || c == "walkOnSpot" ||
        c == "status" || c == "help" || c == "moveIsActive" || c == "getRobotPosition") {
      if (!arity(0)) return "error: " + c + " takes no arguments";
      if (c == "wakeUp") return okOrFull(m.wakeUp());
      if (c == "rest") return okOrFull(m.rest());
      if (c == "moveInit") return okOrFull(m.moveInit());
      if (c == "stopMove") return okOrFull(m.stopMove());
      if (c == "walkOnSpot") return okOrFull(m.walkOnSpot());
      if (c == "status") return statusJson(m.status());
      if (c == "moveIsActive") return m.moveIsActive() ? "true" : "false";
      if (c == "getRobotPosition") {
        const Pose2 p = m.getRobotPosition();
        char buf[96];
        std::snprintf(buf, sizeof(buf), "%.6f %.6f %.6f", p.x, p.y, p.theta);
        return buf;
      }
      return help();
    }
    if (c == "moveToward" || c == "move") {
      const char* usage = c == "move" ? "move VX VY VT (m/s, m/s, rad/s)" : "moveToward X Y T (each -1..1)";
      if (!arity(3)) return bad(usage);
      double v[3];
      for (int i = 0; i < 3; ++i)
        if (!parseNumber(w[static_cast<std::size_t>(i) + 1], v[i]))
          return "error: not a finite number: " + w[static_cast<std::size_t>(i) + 1];
      return okOrFull(c == "move" ? m.move(v[0], v[1], v[2]) : m.moveToward(v[0], v[1], v[2]));
    }
    if (c == "config") {
      if (!arity(2)) return bad("config KEY VALUE");
      const std::string& key = w[1];
      const std::string& value = w[2];
      if (key == "balance") {
        BalanceMode b;
        if (!parseBalanceMode(value.c_str(), b)) return "error: balance must be " + balanceModeList(", ", " or ");
        return okOrFull(m.setBalanceMode(b));
      }
      if (key == "rebuild_gains") {
        if (value != "1" && value != "true") return "error: usage: config rebuild_gains 1";
        if (!m.rebuildGains()) return "error: no packet period measured yet (or the rebuild failed)";
        char buf[96];
        std::snprintf(buf, sizeof(buf), "ok: gains rebuilt for %.1f ms, swapped in when not walking",
                      std::round(m.status().measured_period * 1e4) / 10.0);
        return buf;
      }
      double v;
      if (!parseNumber(value, v)) return "error: not a finite number: " + value;
      std::string error;
      if (!m.setEngineParameter(key, v, error)) return "error: " + error;
      return "ok: engine rebuilt, swapped in when not walking";
    }
    return "error: unknown command: " + c + " (try help)";
  } catch (const std::exception& e) {  // allocation failure and the like: still one reply line
    return std::string("error: ") + e.what();
  }
}

void validate(const ControlEndpoint::Parameters& p) {
  if (p.max_line_length < 16 || p.max_line_length > 65536)
    throw std::invalid_argument("ControlEndpoint::Parameters: max_line_length must be in [16, 65536] bytes");
  if (p.max_clients < 1 || p.max_clients > 64)
    throw std::invalid_argument("ControlEndpoint::Parameters: max_clients must be in [1, 64]");
}

// ------------------------------------------------------------------------------------------ endpoint

namespace {

namespace asio = boost::asio;

template <class Protocol>
class Endpoint final : public ControlEndpoint {
 public:
  using Socket = typename Protocol::socket;
  using Acceptor = typename Protocol::acceptor;

  Endpoint(LocomotionModule& m, const typename Protocol::endpoint& ep, const Parameters& p, std::string unlink_path)
      : module_(m), params_(p), acceptor_(io_), unlink_path_(std::move(unlink_path)) {
    validate(p);
    boost::system::error_code ec;
    acceptor_.open(ep.protocol(), ec);
    if (!ec && unlink_path_.empty()) acceptor_.set_option(asio::socket_base::reuse_address(true), ec);
    if (!ec) acceptor_.bind(ep, ec);
    if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
    if (ec) throw std::runtime_error("control endpoint: cannot listen: " + ec.message());
  }

  ~Endpoint() override {
    stop();
    if (!unlink_path_.empty()) ::unlink(unlink_path_.c_str());
  }

  void start() override {
    if (thread_.joinable()) return;
    doAccept();
    thread_ = std::thread([this] { io_.run(); });
  }

  void stop() override {
    if (!thread_.joinable()) return;
    asio::post(io_, [this] {
      boost::system::error_code ec;
      acceptor_.close(ec);
      for (auto* s : sessions_) s->close();
    });
    thread_.join();
  }

  std::uint16_t port() const noexcept override { return port_; }
  std::size_t clientCount() const noexcept override { return clients_.load(); }
  std::uint64_t linesServed() const noexcept override { return lines_.load(); }

  void setPort(std::uint16_t p) { port_ = p; }
  Acceptor& acceptor() { return acceptor_; }

 private:
  struct Session {
    Endpoint& owner;
    Socket socket;
    asio::streambuf in;
    std::string reply;
    bool closed = false;

    Session(Endpoint& o, Socket s) : owner(o), socket(std::move(s)), in(o.params_.max_line_length + 1) {}
    void close() {
      if (closed) return;
      closed = true;
      boost::system::error_code ec;
      socket.shutdown(Socket::shutdown_both, ec);
      socket.close(ec);
    }
  };

  void doAccept() {
    acceptor_.async_accept([this](const boost::system::error_code& ec, Socket s) {
      if (ec) return;  // closed by stop()
      if (static_cast<int>(sessions_.size()) >= params_.max_clients) {
        auto msg = std::make_shared<std::string>("error: too many clients\n");
        auto sock = std::make_shared<Socket>(std::move(s));
        asio::async_write(*sock, asio::buffer(*msg), [msg, sock](const boost::system::error_code&, std::size_t) {
          boost::system::error_code e;
          sock->close(e);
        });
      } else {
        auto* session = new Session(*this, std::move(s));
        sessions_.insert(session);
        clients_.store(sessions_.size());
        readLine(session);
      }
      doAccept();
    });
  }

  void finish(Session* s) {
    s->close();
    sessions_.erase(s);
    clients_.store(sessions_.size());
    delete s;
  }

  void readLine(Session* s) {
    asio::async_read_until(s->socket, s->in, '\n', [this, s](const boost::system::error_code& ec, std::size_t n) {
      if (ec == asio::error::not_found) {  // the streambuf's max_size was reached without a newline
        s->reply = "error: line too long\n";
        asio::async_write(s->socket, asio::buffer(s->reply),
                          [this, s](const boost::system::error_code&, std::size_t) { finish(s); });
        return;
      }
      if (ec || s->closed) {
        finish(s);
        return;
      }
      std::string line(asio::buffers_begin(s->in.data()), asio::buffers_begin(s->in.data()) + n - 1);
      s->in.consume(n);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      s->reply = executeControlLine(module_, line);
      s->reply.push_back('\n');
      ++lines_;
      asio::async_write(s->socket, asio::buffer(s->reply), [this, s](const boost::system::error_code& e, std::size_t) {
        if (e || s->closed) {
          finish(s);
          return;
        }
        readLine(s);
      });
    });
  }

  LocomotionModule& module_;
  Parameters params_;
  asio::io_context io_;
  Acceptor acceptor_;
  std::string unlink_path_;
  std::thread thread_;
  std::set<Session*> sessions_;  // touched only on the io thread
  std::atomic<std::size_t> clients_{0};
  std::atomic<std::uint64_t> lines_{0};
  std::uint16_t port_ = 0;
};

}  // namespace

std::unique_ptr<ControlEndpoint> ControlEndpoint::listenUnix(LocomotionModule& m, const std::string& path,
                                                             const Parameters& p) {
  ::unlink(path.c_str());
  using P = asio::local::stream_protocol;
  return std::make_unique<Endpoint<P>>(m, P::endpoint(path), p, path);
}

std::unique_ptr<ControlEndpoint> ControlEndpoint::listenTcp(LocomotionModule& m, std::uint16_t port,
                                                            const Parameters& p) {
  using P = asio::ip::tcp;
  auto e = std::make_unique<Endpoint<P>>(m, P::endpoint(asio::ip::address_v4::loopback(), port), p, "");
  e->setPort(e->acceptor().local_endpoint().port());
  return e;
}

// ------------------------------------------------------------------------------------------ client

ControlClient::ControlClient() = default;
ControlClient::~ControlClient() { close(); }

void ControlClient::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  pending_.clear();
}

bool ControlClient::connectUnix(const std::string& path) {
  close();
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  if (path.size() >= sizeof(a.sun_path)) return false;
  std::memcpy(a.sun_path, path.c_str(), path.size() + 1);
  fd_ = ::socket(AF_UNIX, SOCK_STREAM, 0);
  if (fd_ < 0) return false;
  if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) {
    close();
    return false;
  }
  return true;
}

bool ControlClient::connectTcp(std::uint16_t port) {
  close();
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd_ < 0) return false;
  if (::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) {
    close();
    return false;
  }
  return true;
}

bool ControlClient::sendRaw(const std::string& bytes) {
  return sendAll(fd_, reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
}

bool ControlClient::readLine(std::string& line, double timeout) {
  const double end = steadySeconds() + timeout;
  for (;;) {
    const std::size_t nl = pending_.find('\n');
    if (nl != std::string::npos) {
      line = pending_.substr(0, nl);
      pending_.erase(0, nl + 1);
      return true;
    }
    if (fd_ < 0) return false;
    const double left = end - steadySeconds();
    if (left <= 0.0) return false;
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(std::ceil(left * 1000.0)));
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    char buf[4096];
    const ssize_t got = ::recv(fd_, buf, sizeof(buf), 0);
    if (got <= 0) return false;
    pending_.append(buf, static_cast<std::size_t>(got));
  }
}

bool ControlClient::request(const std::string& line, std::string& reply, double timeout) {
  if (!sendRaw(line + "\n")) return false;
  return readLine(reply, timeout);
}

}  // namespace naowalk::module
