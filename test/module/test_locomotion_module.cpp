// LocomotionModule: lifecycle, stiffness ramp, safe hold, watchdog, device loss, allocation-free cycle.
// Most cases drive the module through processPacket with a scripted engine (so they test the module, not
// the walk); the socket cases run it against an in-test device server exactly like naowalk-module.
#include "allocation_counter.hpp"
#include "check.hpp"
#include "wait.hpp"

#include "naowalk/module/device_link.hpp"
#include "naowalk/module/locomotion_module.hpp"
#include "naowalk/module/lola.hpp"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <thread>

using namespace naowalk;
using namespace naowalk::module;

namespace {

/// What the scripted engine does; shared with the test after the module owns the engine.
struct Script {
  std::atomic<int> steps{0};
  std::atomic<int> nan_at{-1};       // step index that returns NaN
  std::atomic<int> block_at{-1};     // step index that overruns: it waits until `release` (bounded)
  std::atomic<bool> release{false};
  std::atomic<int> stop_after{3};    // cycles of "still walking" after a Stand request
  std::atomic<double> last_vx{0.0}, last_vy{0.0}, last_vt{0.0};
  std::atomic<int> last_mode{0};
  std::atomic<double> built_cycle_time{0.0};
  std::atomic<int> builds{0};
  std::atomic<int> resets{0};
  const Telemetry* telemetry = nullptr;  // what the engine reports (null: none), set before the module runs
};

JointArray standing() {
  JointArray q{};
  q[index(Joint::LHipPitch)] = q[index(Joint::RHipPitch)] = -0.4;
  q[index(Joint::LKneePitch)] = q[index(Joint::RKneePitch)] = 0.8;
  q[index(Joint::LAnklePitch)] = q[index(Joint::RAnklePitch)] = -0.4;
  q[index(Joint::LShoulderPitch)] = q[index(Joint::RShoulderPitch)] = 1.5;
  clampToLimits(q);  // elbow and shoulder rolls cannot be 0 on a Nao
  return q;
}

JointArray standingStiffness() {
  JointArray s;
  s.fill(0.3);
  for (std::size_t i = index(Joint::LHipYawPitch); i <= index(Joint::RAnkleRoll); ++i) s[i] = 0.8;
  return s;
}

class ScriptedEngine final : public ModuleEngine {
 public:
  ScriptedEngine(Script& s, double cycle) : s_(s), cycle_(cycle) {}
  MotorCommand step(const SensorFrame&, const WalkRequest& r) noexcept override {
    const int k = s_.steps++;
    s_.last_vx = r.vx;
    s_.last_vy = r.vy;
    s_.last_vt = r.vtheta;
    s_.last_mode = static_cast<int>(r.mode);
    if (r.mode != WalkRequest::Mode::Stand) {
      walking_left_ = s_.stop_after.load();
      phase_ += 0.1;
    } else if (walking_left_ > 0) {
      --walking_left_;
    }
    MotorCommand c;
    c.position = standing();
    c.stiffness = standingStiffness();
    if (walking_left_ > 0) c.position[index(Joint::LHipRoll)] = 0.05 * std::sin(phase_);
    odometry_.x += walking_left_ > 0 ? r.vx * cycle_ : 0.0;
    if (k == s_.block_at.load()) test::waitUntil([this] { return s_.release.load(); });
    if (k == s_.nan_at.load()) c.position[index(Joint::LKneePitch)] = std::numeric_limits<double>::quiet_NaN();
    return c;
  }
  void reset() noexcept override {
    ++s_.resets;
    walking_left_ = 0;
    odometry_ = {};
  }
  bool isWalking() const noexcept override { return walking_left_ > 0; }
  Pose2 odometry() const noexcept override { return odometry_; }
  void setBalanceMode(BalanceMode m) noexcept override { balance_ = m; }
  BalanceMode balanceMode() const noexcept override { return balance_; }
  double cycleTime() const noexcept override { return cycle_; }
  Eigen::Vector3d maxVelocity() const noexcept override { return {0.3, 0.1, 0.5}; }
  const Telemetry* telemetry() const noexcept override { return s_.telemetry; }

 private:
  Script& s_;
  double cycle_;
  int walking_left_ = 0;
  double phase_ = 0.0;
  Pose2 odometry_;
  BalanceMode balance_ = BalanceMode::Open;
};

EngineFactory scripted(Script& s) {
  return [&s](const WalkingEngine::Parameters& p) -> std::unique_ptr<ModuleEngine> {
    s.built_cycle_time = p.cycle_time;
    ++s.builds;
    return std::make_unique<ScriptedEngine>(s, p.cycle_time);
  };
}

/// A module with a scripted engine, fed through processPacket.
struct Rig {
  Script script;
  LocomotionModule::Parameters mp;
  std::unique_ptr<LocomotionModule> m;
  LolaSensorPacket sensors;
  std::uint8_t in[kMaxPacketSize];
  std::uint8_t out[kMaxPacketSize];
  double t = 100.0;

  explicit Rig(LocomotionModule::Parameters p = {}) : mp(p) {
    m = std::make_unique<LocomotionModule>(mp, WalkingEngine::Parameters{}, scripted(script));
    // A robot lying limp: every joint at 0.1 rad, stiffness 0.
    sensors.position.fill(0.1f);
    sensors.stiffness.fill(0.0f);
  }
  /// One cycle; returns the decoded command that went out.
  MotorCommand cycle(double dt = 0.01) {
    const std::size_t n = encodeSensorPacket(sensors, in, sizeof(in));
    t += dt;
    const std::size_t k = m->processPacket(in, n, t, out, sizeof(out));
    LolaActuatorPacket a;
    CHECK_EQ(k, kActuatorPacketSize);
    CHECK(decodeActuatorPacket(out, k, a) == DecodeError::None);
    return toMotorCommand(a);
  }
  /// Measured = commanded (a perfect servo), so the next packet reports where we sent the joints.
  void echo(const MotorCommand& c) {
    for (std::size_t i = 0; i < kJointCount; ++i) {
      sensors.position[i] = static_cast<float>(c.position[i]);
      sensors.stiffness[i] = static_cast<float>(c.stiffness[i]);
    }
  }
  void runEcho(int n) {
    for (int i = 0; i < n; ++i) echo(cycle());
  }
};

double maxAbsDiff(const JointArray& a, const JointArray& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < kJointCount; ++i) m = std::max(m, std::fabs(a[i] - b[i]));
  return m;
}

std::string socketPath(const char* tag) {
  return "/tmp/naowalk-test-" + std::string(tag) + "-" + std::to_string(::getpid()) + ".sock";
}

}  // namespace

TEST_CASE(ramp_blends_from_measured_pose_to_standing_without_jumps) {
  Rig r;  // ramp_time 1 s at 10 ms → 100 cycles
  // Where the joints are (0.1 rad each, clamped to the limits the way the module clamps measurements).
  const JointArray start = [&] { JointArray q; for (auto& v : q) v = 0.1f; clampToLimits(q); return q; }();
  MotorCommand prev;
  double max_step = 0.0, max_stiff_step = 0.0;
  for (int i = 0; i < 100; ++i) {
    const MotorCommand c = r.cycle();
    if (i == 0) {
      // The first command is (almost) where the joints are, at (almost) the stiffness they have.
      CHECK_LT(maxAbsDiff(c.position, start), 0.002);
      for (double s : c.stiffness) CHECK_LT(s, 0.001);
    } else {
      max_step = std::max(max_step, maxAbsDiff(c.position, prev.position));
      max_stiff_step = std::max(max_stiff_step, maxAbsDiff(c.stiffness, prev.stiffness));
    }
    CHECK(r.m->status().state == (i < 99 ? ModuleState::Ramp : ModuleState::Standing));
    prev = c;
  }
  // Ends exactly on the engine's standing output.
  CHECK_LT(maxAbsDiff(prev.position, standing()), 1e-6);
  CHECK_LT(maxAbsDiff(prev.stiffness, standingStiffness()), 1e-6);
  // Smoothstep over 100 cycles: the largest per-cycle change is 1.5 × distance / 100 (no jump anywhere).
  const double distance = maxAbsDiff(standing(), start);  // 1.4 rad (shoulder pitch 0.1 → 1.5)
  CHECK_LE(max_step, 1.5 * distance / 100.0 + 1e-6);
  CHECK_GT(max_step, 1.0 * distance / 100.0);  // it really moved along the way
  CHECK_LE(max_stiff_step, 1.5 * 0.8 / 100.0 + 1e-6);
  // The next cycle is the engine's own command: still no jump.
  CHECK_LT(maxAbsDiff(r.cycle().position, prev.position), 1e-6);
}

TEST_CASE(walk_stop_rest_wakeup_lifecycle) {
  Rig r;
  r.runEcho(100);
  CHECK(r.m->status().state == ModuleState::Standing);
  CHECK(!r.m->moveIsActive());
  CHECK(r.m->moveToward(1.0, -2.0, 0.5));  // y clipped to −1
  r.runEcho(1);
  CHECK(r.m->status().state == ModuleState::Walking);
  CHECK_NEAR(r.script.last_vx.load(), 0.3, 1e-12);
  CHECK_NEAR(r.script.last_vy.load(), -0.1, 1e-12);
  CHECK_NEAR(r.script.last_vt.load(), 0.25, 1e-12);
  CHECK(r.m->moveIsActive());
  r.runEcho(10);
  CHECK_GT(r.m->getRobotPosition().x, 0.02);  // 11 cycles × 0.3 m/s × 10 ms = 0.033 m
  CHECK(r.m->move(0.05, 0.0, 0.0));
  r.runEcho(1);
  CHECK_NEAR(r.script.last_vx.load(), 0.05, 1e-12);
  CHECK(r.m->stopMove());
  r.runEcho(1);
  CHECK(r.m->status().state == ModuleState::Stopping);  // the engine still finishes its steps
  CHECK_EQ(r.script.last_mode.load(), static_cast<int>(WalkRequest::Mode::Stand));
  r.runEcho(3);
  CHECK(r.m->status().state == ModuleState::Standing);

  CHECK(r.m->rest());
  MotorCommand c;
  for (int i = 0; i < 150; ++i) {  // rest_time 1.5 s
    c = r.cycle();
    r.echo(c);
  }
  CHECK(r.m->status().state == ModuleState::Rest);
  for (double s : c.stiffness) CHECK_NEAR(s, 0.5, 1e-6);  // sitting at rest_stiffness at the end of the blend
  c = r.cycle();
  for (double s : c.stiffness) CHECK_EQ(s, 0.0);          // then stiffness off, measured angles commanded
  CHECK_NEAR(c.position[index(Joint::LKneePitch)], r.sensors.position[index(Joint::LKneePitch)], 1e-6);
  CHECK_GT(c.position[index(Joint::LKneePitch)], 2.0);     // it did sit down (knees deeply bent)
  CHECK(r.m->moveToward(1, 0, 0));                         // ignored while resting
  r.echo(c);
  r.runEcho(1);
  CHECK(r.m->status().state == ModuleState::Rest);
  CHECK(r.m->wakeUp());
  r.runEcho(1);
  CHECK(r.m->status().state == ModuleState::Ramp);
  r.runEcho(99);
  CHECK(r.m->status().state == ModuleState::Standing);
}

TEST_CASE(fall_detected_from_torso_angles_gives_protective_posture) {
  Rig r;
  r.runEcho(100);
  CHECK(r.m->walkOnSpot());
  r.runEcho(5);
  r.sensors.angles = {0.0f, 1.3f};  // lying on the front (AngleY > 1.2)
  for (int i = 0; i < 4; ++i) r.echo(r.cycle());
  CHECK(r.m->status().state == ModuleState::Walking);  // 4 tilted cycles: not yet (fall_cycles = 5)
  r.echo(r.cycle());
  CHECK(r.m->status().state == ModuleState::Fallen);
  MotorCommand c;
  for (int i = 0; i < 25; ++i) r.echo(c = r.cycle());
  for (double s : c.stiffness) CHECK_NEAR(s, 0.1, 1e-6);
  CHECK_NEAR(c.position[index(Joint::LKneePitch)], 1.0, 1e-6);
  CHECK(r.m->wakeUp());
  r.sensors.angles = {0.0f, 0.0f};
  r.runEcho(1);
  CHECK(r.m->status().state == ModuleState::Ramp);
  // Accelerometer backup: the IMU angles stay 0 but gravity points along torso x (lying on the back).
  r.runEcho(99);
  r.sensors.accelerometer = {-9.81f, 0.0f, 0.0f};
  r.runEcho(5);
  CHECK(r.m->status().state == ModuleState::Fallen);
}

TEST_CASE(non_finite_engine_command_gives_the_previous_command) {
  Rig r;
  r.runEcho(100);
  const MotorCommand before = r.cycle();
  r.script.nan_at = r.script.steps.load();
  const MotorCommand held = r.cycle();
  CHECK_EQ(maxAbsDiff(held.position, before.position), 0.0);
  CHECK_EQ(maxAbsDiff(held.stiffness, before.stiffness), 0.0);
  CHECK_EQ(r.m->status().invalid_commands, 1u);
  const MotorCommand next = r.cycle();
  CHECK(std::isfinite(next.position[index(Joint::LKneePitch)]));
  CHECK_EQ(r.m->status().invalid_commands, 1u);
}

TEST_CASE(undecodable_packet_is_answered_with_the_hold) {
  Rig r;
  r.runEcho(100);
  const MotorCommand before = r.cycle();
  std::uint8_t junk[40] = {0x81, 0xa3, 'F', 'S', 'R'};  // a map whose value is missing
  const std::size_t k = r.m->processPacket(junk, 5, r.t += 0.01, r.out, sizeof(r.out));
  CHECK_EQ(k, kActuatorPacketSize);
  LolaActuatorPacket a;
  CHECK(decodeActuatorPacket(r.out, k, a) == DecodeError::None);
  CHECK_EQ(maxAbsDiff(toMotorCommand(a).position, before.position), 0.0);
  CHECK_EQ(r.m->status().decode_errors, 1u);
  CHECK_EQ(r.m->status().cycles, 102u);
}

TEST_CASE(packet_period_mismatch_is_reported_and_gains_rebuilt) {
  Rig r;
  for (int i = 0; i < 120; ++i) r.echo(r.cycle(0.012));  // a V6 device with 10 ms gains
  ModuleStatus s = r.m->status();
  CHECK_NEAR(s.measured_period, 0.012, 1e-9);
  CHECK_NEAR(s.engine_cycle_time, 0.01, 1e-12);
  CHECK(s.period_mismatch);
  CHECK(r.m->rebuildGains());
  CHECK_NEAR(r.script.built_cycle_time.load(), 0.012, 1e-12);
  r.echo(r.cycle(0.012));
  s = r.m->status();
  CHECK_NEAR(s.engine_cycle_time, 0.012, 1e-12);
  CHECK(!s.period_mismatch);
  CHECK(s.state == ModuleState::Ramp);  // the swap blends to the new engine's output
}

TEST_CASE(engine_parameter_change_is_validated_and_swapped_in) {
  Rig r;
  std::string error;
  CHECK(!r.m->setEngineParameter("no_such_parameter", 1.0, error));
  CHECK(error.find("no_such_parameter") != std::string::npos);
  CHECK(!r.m->setEngineParameter("mpc.horizon", 1.5, error));  // an int parameter
  CHECK(r.m->setEngineParameter("com_height", 0.26, error));
  CHECK_NEAR(r.m->engineParameters().com_height, 0.26, 1e-15);
  CHECK_EQ(r.script.builds.load(), 2);
}

TEST_CASE(module_parameters_are_validated) {
  Script s;
  LocomotionModule::Parameters p;
  p.ramp_time = -1.0;
  CHECK_THROWS_WITH(LocomotionModule(p, {}, scripted(s)), std::invalid_argument, "ramp_time");
  p = {};
  p.fall_cycles = 0;
  CHECK_THROWS_WITH(LocomotionModule(p, {}, scripted(s)), std::invalid_argument, "fall_cycles");
  p = {};
  p.backoff_max = 0.01;
  CHECK_THROWS_WITH(LocomotionModule(p, {}, scripted(s)), std::invalid_argument, "backoff_max");
}

TEST_CASE(status_json_has_the_documented_fields) {
  Rig r;
  r.runEcho(3);
  const std::string j = statusJson(r.m->status());
  CHECK(j.find("\"state\":\"ramp\"") != std::string::npos);
  CHECK(j.find("\"cycles\":3") != std::string::npos);
  CHECK(j.find("\"missed_deadlines\":0") != std::string::npos);
  CHECK(j.find("\"last_cycle_us\":") != std::string::npos);
  CHECK(j.find("\"balance\":\"full\"") != std::string::npos);
  CHECK(j.find("\"odometry\":{\"x\":") != std::string::npos);
  CHECK(j.find("\"joints_worn\":false,\"joint_play_error_deg\":0.00}") != std::string::npos);  // no telemetry
  CHECK_EQ(j.find('\n'), std::string::npos);
}

TEST_CASE(the_engines_worn_joints_verdict_reaches_the_status) {
  Telemetry worn;
  worn.play.worn = true;
  worn.play.error = 2.29 * M_PI / 180.0;
  Rig r;
  r.script.telemetry = &worn;
  r.runEcho(3);
  const ModuleStatus s = r.m->status();  // through the status snapshot the cycle publishes
  CHECK(s.joints_worn);
  CHECK_NEAR(s.joint_play_error, worn.play.error, 1e-15);
  CHECK(statusJson(s).find("\"joints_worn\":true,\"joint_play_error_deg\":2.29}") != std::string::npos);
}

TEST_CASE(cycle_allocates_nothing_in_steady_state) {
  Rig r;
  r.runEcho(100);
  CHECK(r.m->walkOnSpot());
  r.runEcho(10);
  const std::size_t n = encodeSensorPacket(r.sensors, r.in, sizeof(r.in));
  AllocationCounter::reset();
  for (int i = 0; i < 1000; ++i) {
    if (i == 500) r.m->move(0.1, 0.0, 0.0);
    r.m->processPacket(r.in, n, r.t += 0.01, r.out, sizeof(r.out));
  }
  CHECK_EQ(AllocationCounter::count(), 0);
  CHECK(r.m->status().state == ModuleState::Walking);
}

// ------------------------------------------------------------------ against an in-test device server

namespace {

/// Module parameters of the socket cases that are not about the watchdog: its deadline at the maximum, so that a
/// cycle preempted on a loaded machine is not answered with the hold (watchdog_sends_the_hold_… tests that).
LocomotionModule::Parameters patientParameters() {
  LocomotionModule::Parameters p;
  p.answer_deadline = LocomotionModule::Parameters::kMaxAnswerDeadline;
  return p;
}

struct SocketRig {
  Script script;
  std::string path;
  std::unique_ptr<DeviceServer> server;
  std::unique_ptr<LocomotionModule> m;
  LolaSensorPacket sensors;
  std::uint8_t in[kMaxPacketSize];
  std::size_t n = 0;

  explicit SocketRig(const char* tag, LocomotionModule::Parameters p = patientParameters()) : path(socketPath(tag)) {
    server = std::make_unique<DeviceServer>(path);
    m = std::make_unique<LocomotionModule>(p, WalkingEngine::Parameters{}, scripted(script));
    m->setMessageSink([](const std::string&) {});
    n = encodeSensorPacket(sensors, in, sizeof(in));
    m->start(path);
  }
  ~SocketRig() { m->stop(); }
  /// Send one packet and wait for exactly one answer.
  bool roundTrip(MotorCommand* out = nullptr, double timeout = 1.0) {
    if (!server->send(in, n)) return false;
    const std::uint8_t* a = nullptr;
    std::size_t k = 0;
    if (server->receive(timeout, a, k) != ReceiveStatus::Packet) return false;
    LolaActuatorPacket p;
    if (k != kActuatorPacketSize || decodeActuatorPacket(a, k, p) != DecodeError::None) return false;
    if (out) *out = toMotorCommand(p);
    return true;
  }
  /// The status is published right after the answer is written: wait (bounded) until it shows `cycles`.
  ModuleStatus statusAfter(std::uint64_t cycles) {
    test::waitUntil([&] { return m->status().cycles >= cycles; });
    return m->status();
  }
  bool nothingMore(double wait) {
    const std::uint8_t* a = nullptr;
    std::size_t k = 0;
    return server->receive(wait, a, k) == ReceiveStatus::Timeout;
  }
};

}  // namespace

TEST_CASE(every_packet_is_answered_exactly_once_over_the_socket) {
  SocketRig r("once");
  CHECK(r.server->accept(5.0));
  int answered = 0;
  for (int i = 0; i < 300; ++i) answered += r.roundTrip() ? 1 : 0;
  CHECK_EQ(answered, 300);
  CHECK(r.nothingMore(0.05));
  const ModuleStatus s = r.statusAfter(300);
  CHECK_EQ(s.cycles, 300u);
  CHECK_EQ(s.connects, 1u);
  CHECK_EQ(s.missed_deadlines, 0u);
  CHECK(s.state == ModuleState::Standing);
  // Two packets in one write (a device ahead of us): still one answer each.
  std::uint8_t two[2 * kMaxPacketSize];
  std::memcpy(two, r.in, r.n);
  std::memcpy(two + r.n, r.in, r.n);
  CHECK(r.server->send(two, 2 * r.n));
  const std::uint8_t* a;
  std::size_t k;
  CHECK(r.server->receive(1.0, a, k) == ReceiveStatus::Packet);
  CHECK(r.server->receive(1.0, a, k) == ReceiveStatus::Packet);
  CHECK(r.nothingMore(0.05));
  CHECK_EQ(r.statusAfter(302).cycles, 302u);
}

TEST_CASE(disconnect_mid_packet_then_reconnect_reenters_the_ramp) {
  LocomotionModule::Parameters p = patientParameters();
  p.backoff_initial = 0.01;
  p.backoff_max = 0.05;
  SocketRig r("reconnect", p);
  CHECK(r.server->accept(5.0));
  for (int i = 0; i < 120; ++i) CHECK(r.roundTrip());
  CHECK(r.statusAfter(120).state == ModuleState::Standing);
  CHECK(r.server->send(r.in, r.n / 2));  // half a packet, then the device goes away
  r.server->closeClient();
  CHECK(r.server->accept(5.0));           // the module comes back by itself
  MotorCommand c;
  CHECK(r.roundTrip(&c));
  const ModuleStatus s = r.statusAfter(121);
  CHECK_EQ(s.connects, 2u);
  CHECK_EQ(s.decode_errors, 0u);  // the half packet was dropped, never decoded
  CHECK_EQ(s.cycles, 121u);
  CHECK(s.state == ModuleState::Ramp);
  // The new ramp starts at the measured pose (all zeros at stiffness 0 in the default packet).
  for (double v : c.stiffness) CHECK_LT(v, 0.001);
  for (int i = 0; i < 99; ++i) CHECK(r.roundTrip());
  CHECK(r.statusAfter(220).state == ModuleState::Standing);
}

TEST_CASE(watchdog_sends_the_hold_when_the_engine_overruns) {
  // The engine of cycle 111 blocks until the test releases it: only the watchdog can answer that cycle, so the
  // hold is proven without racing a sleep against the deadline.
  LocomotionModule::Parameters p;
  p.answer_deadline = 0.004;
  SocketRig r("watchdog", p);
  CHECK(r.server->accept(5.0));
  MotorCommand before, held;
  for (int i = 0; i < 110; ++i) CHECK(r.roundTrip(&before));
  // A warm-up cycle preempted beyond 4 ms on a loaded machine is a (correct) hold too: count from here.
  const std::uint64_t missed_before = r.statusAfter(110).missed_deadlines;
  r.script.block_at = r.script.steps.load();
  r.script.nan_at = r.script.steps.load();  // and its late answer would be garbage anyway
  CHECK(r.roundTrip(&held, test::kPatience));  // the watchdog's answer, while the engine is still blocked
  CHECK_EQ(maxAbsDiff(held.position, before.position), 0.0);
  r.script.release = true;
  const ModuleStatus s = r.statusAfter(111);  // published after the late result was (not) sent
  CHECK_EQ(s.missed_deadlines, missed_before + 1);
  CHECK(r.nothingMore(0.02));  // the late engine result is not sent on top
  CHECK(r.roundTrip());
  CHECK_EQ(r.statusAfter(112).cycles, 112u);
}

TEST_CASE(socket_cycle_allocates_nothing_in_steady_state) {
  // Counted over every thread of the process (cycle, watchdog, service, this device server). Lock-step runs
  // far faster than the 10 ms cycle, and the service thread's one-off period-mismatch message allocates:
  // keep it out of the window.
  LocomotionModule::Parameters p = patientParameters();
  p.period_min_samples = 100000;
  SocketRig r("alloc", p);
  CHECK(r.server->accept(5.0));
  for (int i = 0; i < 150; ++i) CHECK(r.roundTrip());
  CHECK(r.m->walkOnSpot());
  for (int i = 0; i < 10; ++i) CHECK(r.roundTrip());
  AllocationCounter::reset();
  int ok = 0;
  for (int i = 0; i < 500; ++i) ok += r.roundTrip() ? 1 : 0;
  const long allocations = AllocationCounter::count();
  CHECK_EQ(ok, 500);
  CHECK_EQ(allocations, 0);
}

TEST_CASE(module_keeps_running_without_a_device) {
  LocomotionModule::Parameters p;
  p.backoff_initial = 0.01;
  p.backoff_max = 0.02;
  Script s;
  LocomotionModule m(p, {}, scripted(s));
  m.setMessageSink([](const std::string&) {});
  const std::string path = socketPath("absent");
  ::unlink(path.c_str());
  m.start(path);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  CHECK(m.status().state == ModuleState::Disconnected);
  CHECK(m.wakeUp());
  DeviceServer server(path);  // the device appears late
  CHECK(server.accept(5.0));
  LolaSensorPacket sp;
  std::uint8_t in[kMaxPacketSize];
  const std::size_t n = encodeSensorPacket(sp, in, sizeof(in));
  CHECK(server.send(in, n));
  const std::uint8_t* a;
  std::size_t k;
  CHECK(server.receive(2.0, a, k) == ReceiveStatus::Packet);
  CHECK_EQ(k, kActuatorPacketSize);
  CHECK(test::waitUntil([&] { return m.status().cycles >= 1; }));
  CHECK(m.status().state == ModuleState::Ramp);
  m.stop();
}

NAOWALK_TEST_MAIN()
