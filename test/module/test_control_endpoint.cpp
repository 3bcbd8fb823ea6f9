// Control endpoint: the command language, line framing and limits, and that no client can delay the cycle.
#include "check.hpp"
#include "wait.hpp"

#include "naowalk/module/control_endpoint.hpp"
#include "naowalk/module/device_link.hpp"
#include "naowalk/module/lola.hpp"

#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <thread>

using namespace naowalk;
using namespace naowalk::module;

namespace {

/// A minimal engine: stands; walks while asked to. Remembers the last request.
class StandEngine final : public ModuleEngine {
 public:
  explicit StandEngine(double ct) : ct_(ct) {
    pose_[index(Joint::LKneePitch)] = pose_[index(Joint::RKneePitch)] = 0.5;
    clampToLimits(pose_);
  }
  MotorCommand step(const SensorFrame&, const WalkRequest& r) noexcept override {
    walking_ = r.mode != WalkRequest::Mode::Stand;
    last_vx = r.vx;
    MotorCommand c;
    c.position = pose_;
    c.stiffness.fill(0.5);
    return c;
  }
  void reset() noexcept override { walking_ = false; }
  bool isWalking() const noexcept override { return walking_; }
  Pose2 odometry() const noexcept override { return {0.5, -0.25, 0.125}; }
  void setBalanceMode(BalanceMode m) noexcept override { b_ = m; }
  BalanceMode balanceMode() const noexcept override { return b_; }
  double cycleTime() const noexcept override { return ct_; }
  Eigen::Vector3d maxVelocity() const noexcept override { return {0.2, 0.1, 0.4}; }
  const Telemetry* telemetry() const noexcept override { return nullptr; }
  static inline std::atomic<double> last_vx{0.0};

 private:
  double ct_;
  JointArray pose_{};
  bool walking_ = false;
  BalanceMode b_ = BalanceMode::Open;
};

EngineFactory standFactory() {
  return [](const WalkingEngine::Parameters& p) -> std::unique_ptr<ModuleEngine> {
    return std::make_unique<StandEngine>(p.cycle_time);
  };
}

struct Fed {
  LocomotionModule m{LocomotionModule::Parameters{}, WalkingEngine::Parameters{}, standFactory()};
  LolaSensorPacket sp;
  std::uint8_t in[kMaxPacketSize], out[kMaxPacketSize];
  double t = 0.0;
  void cycles(int n) {
    const std::size_t k = encodeSensorPacket(sp, in, sizeof(in));
    for (int i = 0; i < n; ++i) m.processPacket(in, k, t += 0.01, out, sizeof(out));
  }
};

std::string path(const char* tag) {
  return "/tmp/naowalk-test-ctl-" + std::string(tag) + "-" + std::to_string(::getpid()) + ".sock";
}

bool startsWith(const std::string& s, const char* p) { return s.rfind(p, 0) == 0; }

}  // namespace

TEST_CASE(commands_reach_the_cycle) {
  Fed f;
  f.cycles(100);  // ramp done
  CHECK_EQ(executeControlLine(f.m, "status").find("\"state\":\"standing\""), std::string("{").size());
  CHECK_EQ(executeControlLine(f.m, "moveToward 0.5 0 0"), std::string("ok"));
  f.cycles(1);
  CHECK_NEAR(StandEngine::last_vx.load(), 0.1, 1e-12);  // 0.5 × max 0.2 m/s
  CHECK_EQ(executeControlLine(f.m, "moveIsActive"), std::string("true"));
  CHECK_EQ(executeControlLine(f.m, "move 0.125 0 0"), std::string("ok"));
  f.cycles(1);
  CHECK_EQ(StandEngine::last_vx.load(), 0.125);
  CHECK_EQ(executeControlLine(f.m, "stopMove"), std::string("ok"));
  f.cycles(2);
  CHECK_EQ(executeControlLine(f.m, "moveIsActive"), std::string("false"));
  CHECK_EQ(executeControlLine(f.m, "getRobotPosition"), std::string("0.500000 -0.250000 0.125000"));
  CHECK_EQ(executeControlLine(f.m, "config balance both"), std::string("ok"));
  f.cycles(1);
  CHECK(f.m.status().balance == BalanceMode::Both);
  CHECK(executeControlLine(f.m, "status").find("\"balance\":\"both\"") != std::string::npos);
  CHECK_EQ(executeControlLine(f.m, "rest\r"), std::string("ok"));  // words split on whitespace
  f.cycles(1);
  CHECK(f.m.status().state == ModuleState::Sitting);
  CHECK_EQ(executeControlLine(f.m, "  wakeUp  "), std::string("ok"));
  f.cycles(1);
  CHECK(f.m.status().state == ModuleState::Ramp);
  CHECK(startsWith(executeControlLine(f.m, "config rebuild_gains 1"), "ok: gains rebuilt for 10.0 ms"));
  CHECK(startsWith(executeControlLine(f.m, "config com_height 0.26"), "ok"));
  CHECK_EQ(f.m.engineParameters().com_height, 0.26);
}

TEST_CASE(unknown_and_malformed_lines_are_rejected) {
  Fed f;
  auto err = [&](const char* line, const char* what) {
    const std::string r = executeControlLine(f.m, line);
    CHECK(startsWith(r, "error: "));
    CHECK(r.find(what) != std::string::npos);
  };
  err("", "empty line");
  err("jump", "unknown command: jump");
  err("WAKEUP", "unknown command");
  err("wakeUp now", "takes no arguments");
  err("moveToward 1 0", "usage: moveToward X Y T");
  err("moveToward 1 0 0 0", "usage");
  err("moveToward 1 x 0", "not a finite number: x");
  err("moveToward nan 0 0", "not a finite number: nan");
  err("move 1e999 0 0", "not a finite number");
  err("move 0.1 0 0.2rad", "0.2rad");
  err("config balance sideways", "open, avc, timing, both or full");
  err("config balance", "usage: config KEY VALUE");
  err("config rebuild_gains 1", "no packet period measured yet");
  err("config rebuild_gains yes", "usage");
  err("config no_such_param 1", "no_such_param");
  err("config com_height tall", "not a finite number");
  // Nothing reached the cycle.
  f.cycles(1);
  CHECK(f.m.status().balance == BalanceMode::Full);  // the default: no rejected line changed it
  CHECK(f.m.status().state == ModuleState::Ramp);
}

TEST_CASE(socket_framing_line_limit_and_client_limit) {
  Fed f;
  ControlEndpoint::Parameters p;
  p.max_line_length = 64;
  p.max_clients = 2;
  auto ep = ControlEndpoint::listenUnix(f.m, path("frame"), p);
  ep->start();
  ControlClient a, b, c;
  CHECK(a.connectUnix(path("frame")));
  std::string r;
  CHECK(a.request("wakeUp", r));
  CHECK_EQ(r, std::string("ok"));
  // Two lines in one write, then a line split across writes: one reply per line, in order.
  CHECK(a.sendRaw("stopMove\nbogus\nmov"));
  CHECK(a.readLine(r));
  CHECK_EQ(r, std::string("ok"));
  CHECK(a.readLine(r));
  CHECK(startsWith(r, "error: unknown command: bogus"));
  CHECK(a.sendRaw("e 0.1 0 0\r\n"));
  CHECK(a.readLine(r));
  CHECK_EQ(r, std::string("ok"));
  // Client limit: the third is told and closed.
  CHECK(b.connectUnix(path("frame")));
  CHECK(b.request("moveIsActive", r));
  CHECK(c.connectUnix(path("frame")));
  CHECK(c.readLine(r));
  CHECK_EQ(r, std::string("error: too many clients"));
  // Line too long: error, then the client is disconnected.
  CHECK(b.sendRaw(std::string(200, 'x')));
  CHECK(b.readLine(r));
  CHECK_EQ(r, std::string("error: line too long"));
  CHECK(!b.request("status", r, 0.5));
  CHECK(a.request("status", r));  // the others are unaffected
  CHECK(startsWith(r, "{\"state\":"));
  CHECK_EQ(ep->linesServed(), 6u);
  ep->stop();
}

TEST_CASE(tcp_endpoint_on_loopback) {
  Fed f;
  auto ep = ControlEndpoint::listenTcp(f.m, 0);
  ep->start();
  CHECK_GT(ep->port(), 0);
  ControlClient a;
  CHECK(a.connectTcp(ep->port()));
  std::string r;
  CHECK(a.request("help", r));
  CHECK(startsWith(r, "commands: wakeUp"));
  CHECK(a.request("moveToward 2 0 0", r));
  CHECK_EQ(r, std::string("ok"));
}

TEST_CASE(parameters_are_validated) {
  Fed f;
  ControlEndpoint::Parameters p;
  p.max_line_length = 4;
  CHECK_THROWS_WITH(ControlEndpoint::listenUnix(f.m, path("bad"), p), std::invalid_argument, "max_line_length");
  p = {};
  p.max_clients = 0;
  CHECK_THROWS_WITH(ControlEndpoint::listenUnix(f.m, path("bad"), p), std::invalid_argument, "max_clients");
}

TEST_CASE(flooding_and_stalled_clients_do_not_delay_the_cycle) {
  // The module runs against a device server; one control client floods commands and never reads the
  // replies (its socket buffers fill, the endpoint stops reading it), one sends half a line and stalls.
  LocomotionModule::Parameters mp;
  // A deadline far beyond any preemption of a loaded machine (so a late cycle is not the machine's speed), yet a
  // cycle blocked by the endpoint — which the flooding client never lets go — still shows up as a hold.
  mp.answer_deadline = 0.5;
  LocomotionModule m(mp, {}, standFactory());
  m.setMessageSink([](const std::string&) {});
  DeviceServer device(path("dev"));
  m.start(path("dev"));
  CHECK(device.accept(5.0));
  auto ep = ControlEndpoint::listenUnix(m, path("flood"));
  ep->start();

  ControlClient flood, stalled, good;
  CHECK(flood.connectUnix(path("flood")));
  CHECK(stalled.connectUnix(path("flood")));
  CHECK(good.connectUnix(path("flood")));
  CHECK(stalled.sendRaw("moveTow"));
  std::atomic<bool> done{false};
  std::atomic<long> sent{0};
  std::thread flooder([&] {
    const std::string burst = [] { std::string s; for (int i = 0; i < 100; ++i) s += "status\n"; return s; }();
    int fd = flood.nativeHandle();
    while (!done.load()) {  // non-blocking sends: count what the endpoint's back-pressure lets through
      const ssize_t w = ::send(fd, burst.data(), burst.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
      if (w > 0) sent += w;
      else std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  // The cycles below run while the endpoint is flooded: wait for the flood (a loaded machine may not have given
  // the flooder the CPU yet) rather than for a time. It goes on, throttled by back-pressure only.
  CHECK(test::waitUntil([&] { return sent.load() > 10000; }));

  LolaSensorPacket sp;
  std::uint8_t in[kMaxPacketSize];
  const std::size_t n = encodeSensorPacket(sp, in, sizeof(in));
  int answered = 0;
  std::string r;
  for (int i = 0; i < 400; ++i) {
    CHECK(device.send(in, n));
    const std::uint8_t* a;
    std::size_t k;
    answered += device.receive(1.0, a, k) == ReceiveStatus::Packet ? 1 : 0;
    if (i % 50 == 0) {
      CHECK(good.request("moveIsActive", r));  // a well-behaved client is still served
    }
  }
  done = true;
  flooder.join();
  CHECK_EQ(answered, 400);
  CHECK(test::waitUntil([&] { return m.status().cycles >= 400; }));
  const ModuleStatus s = m.status();
  CHECK_EQ(s.cycles, 400u);
  CHECK_EQ(s.missed_deadlines, 0u);
  CHECK_EQ(ep->clientCount(), 3u);
  ep->stop();
  m.stop();
}

NAOWALK_TEST_MAIN()
