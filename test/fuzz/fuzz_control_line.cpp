// libFuzzer harness: the control-endpoint command language (executeControlLine, control_endpoint.hpp)
// and the module's API/mailbox path behind it, without sockets.
//
// The input is split into lines exactly as the endpoint frames a stream ('\n', one '\r' before it
// dropped); at most kMaxLines lines per input. Each line is executed against a fresh LocomotionModule and
// must give exactly one non-empty reply line (no '\n', bounded size). After every line one cycle runs
// through processPacket, so whatever the line posted is applied by the cycle, and the answer must be a
// decodable actuator packet with finite positions inside the joint limits and stiffness in 0..1.
//
// The engine behind the module is a stub: building the real WalkingEngine takes ~25 ms (Release, more
// under ASan), which would make `config NAME VALUE` lines — the interesting ones for the parser — run at a
// few executions per second. The stub factory applies the engine's own cycle_time rule (the one parameter
// the module itself uses); the real engine's parameter validation is covered by the unit tests.
#include "fuzz_common.hpp"

#include "naowalk/module/control_endpoint.hpp"
#include "naowalk/module/locomotion_module.hpp"
#include "naowalk/module/lola.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

using namespace naowalk;
using namespace naowalk::module;

namespace {

constexpr int kMaxLines = 32;
/// A reply never needs more than the line it answers (echoed in errors) plus the longest fixed text
/// (`status` JSON, `help`).
constexpr std::size_t kReplySlack = 2048;

JointArray standingPose() {
  JointArray q{};
  q[index(Joint::LHipPitch)] = q[index(Joint::RHipPitch)] = -0.4;
  q[index(Joint::LKneePitch)] = q[index(Joint::RKneePitch)] = 0.8;
  q[index(Joint::LAnklePitch)] = q[index(Joint::RAnklePitch)] = -0.4;
  q[index(Joint::LShoulderPitch)] = q[index(Joint::RShoulderPitch)] = 1.5;
  clampToLimits(q);
  return q;
}

class StubEngine final : public ModuleEngine {
 public:
  explicit StubEngine(double cycle) : cycle_(cycle) {}
  MotorCommand step(const SensorFrame&, const WalkRequest& r) noexcept override {
    walking_ = r.mode != WalkRequest::Mode::Stand;
    if (walking_) odometry_.x += std::clamp(r.vx, -0.3, 0.3) * cycle_;
    MotorCommand c;
    c.position = standingPose();
    c.stiffness.fill(0.8);
    return c;
  }
  void reset() noexcept override { walking_ = false; odometry_ = {}; }
  bool isWalking() const noexcept override { return walking_; }
  Pose2 odometry() const noexcept override { return odometry_; }
  void setBalanceMode(BalanceMode m) noexcept override { balance_ = m; }
  BalanceMode balanceMode() const noexcept override { return balance_; }
  double cycleTime() const noexcept override { return cycle_; }
  Eigen::Vector3d maxVelocity() const noexcept override { return {0.3, 0.1, 0.5}; }
  const Telemetry* telemetry() const noexcept override { return nullptr; }

 private:
  double cycle_;
  bool walking_ = false;
  Pose2 odometry_;
  BalanceMode balance_ = BalanceMode::Open;
};

std::unique_ptr<ModuleEngine> stubFactory(const WalkingEngine::Parameters& p) {
  if (!(p.cycle_time > 0.0 && p.cycle_time <= 0.1))  // WalkingEngine's rule
    throw std::invalid_argument("WalkingEngine: cycle_time must be in (0, 0.1] s");
  return std::make_unique<StubEngine>(p.cycle_time);
}

struct Device {
  LolaSensorPacket sensors;
  std::uint8_t in[kMaxPacketSize];
  std::uint8_t out[kMaxPacketSize];
  std::size_t in_size = 0;
  double t = 1000.0;

  Device() {
    const JointArray q = standingPose();
    for (std::size_t i = 0; i < kJointCount; ++i) {
      sensors.position[i] = static_cast<float>(q[i]);
      sensors.stiffness[i] = 0.8f;
    }
    in_size = encodeSensorPacket(sensors, in, sizeof(in));
    FUZZ_REQUIRE(in_size == kSensorPacketSize);
  }

  /// One cycle at a regular 10 ms period; checks the answer that goes to the robot.
  void cycle(LocomotionModule& m) {
    t += 0.01;
    const std::size_t k = m.processPacket(in, in_size, t, out, sizeof(out));
    FUZZ_REQUIRE(k > 0);
    LolaActuatorPacket a;
    FUZZ_REQUIRE(decodeActuatorPacket(out, k, a) == DecodeError::None);
    FUZZ_REQUIRE((a.present & (kKeyPosition | kKeyStiffness)) == (kKeyPosition | kKeyStiffness));
    for (std::size_t i = 0; i < kJointCount; ++i) {
      const JointLimit& lim = jointLimit(static_cast<Joint>(i));
      const double q = a.position[i], s = a.stiffness[i];
      FUZZ_REQUIRE(std::isfinite(q) && q >= lim.min - 1e-5 && q <= lim.max + 1e-5);
      FUZZ_REQUIRE(std::isfinite(s) && s >= 0.0 && s <= 1.0);
    }
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t n) {
  LocomotionModule::Parameters mp;
  mp.ramp_time = 0.03;  // a few cycles, so short inputs reach standing and walking
  mp.period_min_samples = 2;
  LocomotionModule m(mp, WalkingEngine::Parameters{}, stubFactory);
  m.setMessageSink([](const std::string&) {});
  Device device;
  for (int i = 0; i < 4; ++i) device.cycle(m);  // connected, ramping; a period has been measured

  const char* p = reinterpret_cast<const char*>(data);
  const char* end = p + n;
  for (int lines = 0; lines < kMaxLines && p < end; ++lines) {
    const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
    const char* stop = nl ? nl : end;
    std::string line(p, stop);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    p = nl ? nl + 1 : end;

    const std::string reply = executeControlLine(m, line);
    FUZZ_REQUIRE(!reply.empty());
    FUZZ_REQUIRE(reply.find('\n') == std::string::npos);
    FUZZ_REQUIRE(reply.size() <= line.size() + kReplySlack);
    if (reply[0] == '{') FUZZ_REQUIRE(reply.back() == '}' && reply.find("nan") == std::string::npos);
    double x, y, th;
    char extra;
    if (std::sscanf(reply.c_str(), "%lf %lf %lf%c", &x, &y, &th, &extra) == 3)  // getRobotPosition
      FUZZ_REQUIRE(std::isfinite(x) && std::isfinite(y) && std::isfinite(th));
    device.cycle(m);
    const ModuleStatus s = m.status();
    FUZZ_REQUIRE(std::isfinite(s.odometry.x) && std::isfinite(s.odometry.y) && std::isfinite(s.odometry.theta));
  }
  return 0;
}
