// LocomotionModule: see locomotion_module.hpp for the design; comments here say why the details are so.
#include "naowalk/module/locomotion_module.hpp"

#include "naowalk/module/config.hpp"
#include "naowalk/module/cycle_log.hpp"
#include "naowalk/module/device_link.hpp"
#include "naowalk/module/lola.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <type_traits>

namespace naowalk::module {

// ------------------------------------------------------------------------------------------ engine seam

namespace {

/// The fastest request the planner accepts without clipping (footstep_planner.hpp, setRequest limits):
/// vx ≤ max_step_forward/T, |vy| ≤ (max_separation − foot_separation)/(2T), |vθ| ≤ max_step_turn/(2T).
Eigen::Vector3d plannerMaxima(const FootstepPlanner::Parameters& p) {
  const double t = p.step_duration > 0.0 ? p.step_duration : 1.0;
  return {p.max_step_forward / t, std::max(0.0, p.max_separation - p.foot_separation) / (2.0 * t),
          p.max_step_turn / (2.0 * t)};
}

}  // namespace

WalkingEngineAdapter::WalkingEngineAdapter(const WalkingEngine::Parameters& p)
    : engine_(p), max_velocity_(plannerMaxima(p.planner)) {}

EngineFactory walkingEngineFactory() {
  return [](const WalkingEngine::Parameters& p) -> std::unique_ptr<ModuleEngine> {
    return std::make_unique<WalkingEngineAdapter>(p);
  };
}

const char* moduleStateName(ModuleState s) noexcept {
  switch (s) {
    case ModuleState::Disconnected: return "disconnected";
    case ModuleState::Ramp: return "ramp";
    case ModuleState::Standing: return "standing";
    case ModuleState::Walking: return "walking";
    case ModuleState::Stopping: return "stopping";
    case ModuleState::Fallen: return "fallen";
    case ModuleState::Sitting: return "sitting";
    case ModuleState::Rest: return "rest";
  }
  return "unknown";
}

std::string statusJson(const ModuleStatus& s) {
  char buf[1024];
  std::snprintf(buf, sizeof(buf),
                "{\"state\":\"%s\",\"connected\":%s,\"cycles\":%llu,\"missed_deadlines\":%llu,"
                "\"invalid_commands\":%llu,\"decode_errors\":%llu,\"connects\":%llu,\"log_drops\":%llu,"
                "\"mailbox_drops\":%llu,\"imu_stuck\":%llu,\"fsr_faults\":%llu,\"packet_gaps\":%llu,"
                "\"duplicate_packets\":%llu,\"falls\":%llu,\"not_recoverable_falls\":%llu,\"last_cycle_us\":%.1f,\"max_cycle_us\":%.1f,"
                "\"measured_period_ms\":%.3f,\"engine_cycle_time_ms\":%.3f,\"period_mismatch\":%s,"
                "\"balance\":\"%s\",\"odometry\":{\"x\":%.4f,\"y\":%.4f,\"theta\":%.4f}}",
                moduleStateName(s.state), s.connected ? "true" : "false",
                static_cast<unsigned long long>(s.cycles), static_cast<unsigned long long>(s.missed_deadlines),
                static_cast<unsigned long long>(s.invalid_commands),
                static_cast<unsigned long long>(s.decode_errors), static_cast<unsigned long long>(s.connects),
                static_cast<unsigned long long>(s.log_drops), static_cast<unsigned long long>(s.mailbox_drops),
                static_cast<unsigned long long>(s.imu_stuck), static_cast<unsigned long long>(s.fsr_faults),
                static_cast<unsigned long long>(s.packet_gaps), static_cast<unsigned long long>(s.duplicate_packets),
                static_cast<unsigned long long>(s.falls), static_cast<unsigned long long>(s.not_recoverable_falls),
                s.last_cycle_time * 1e6, s.max_cycle_time * 1e6, s.measured_period * 1e3,
                s.engine_cycle_time * 1e3, s.period_mismatch ? "true" : "false", balanceModeName(s.balance),
                s.odometry.x, s.odometry.y, s.odometry.theta);
  return buf;
}

void validate(const LocomotionModule::Parameters& p) {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("LocomotionModule::Parameters: ") + what);
  };
  auto finite = [](double v) { return std::isfinite(v); };
  need(finite(p.ramp_time) && p.ramp_time >= 0.0 && p.ramp_time <= 10.0, "ramp_time must be in [0, 10] s");
  need(finite(p.rest_time) && p.rest_time >= 0.0 && p.rest_time <= 10.0, "rest_time must be in [0, 10] s");
  need(finite(p.rest_stiffness) && p.rest_stiffness >= 0.0 && p.rest_stiffness <= 1.0,
       "rest_stiffness must be in [0, 1]");
  need(finite(p.answer_deadline) && p.answer_deadline >= 0.0005 &&
           p.answer_deadline <= LocomotionModule::Parameters::kMaxAnswerDeadline,
       "answer_deadline must be in [0.0005, 1] s");
  need(finite(p.watchdog_poll) && p.watchdog_poll >= 0.0001 && p.watchdog_poll <= 0.01,
       "watchdog_poll must be in [0.0001, 0.01] s");
  need(finite(p.fall_angle) && p.fall_angle > 0.0 && p.fall_angle < 3.1416, "fall_angle must be in (0, pi) rad");
  need(p.fall_cycles >= 1 && p.fall_cycles <= 1000, "fall_cycles must be in [1, 1000]");
  need(p.fall_not_recoverable_cycles >= 0 && p.fall_not_recoverable_cycles <= 1000,
       "fall_not_recoverable_cycles must be in [0, 1000]");
  need(finite(p.fallen_stiffness) && p.fallen_stiffness >= 0.0 && p.fallen_stiffness <= 1.0,
       "fallen_stiffness must be in [0, 1]");
  need(finite(p.fallen_blend_time) && p.fallen_blend_time >= 0.0 && p.fallen_blend_time <= 10.0,
       "fallen_blend_time must be in [0, 10] s");
  need(finite(p.period_tolerance) && p.period_tolerance > 0.0 && p.period_tolerance < 1.0,
       "period_tolerance must be in (0, 1)");
  need(p.period_min_samples >= 2 && p.period_min_samples <= 100000, "period_min_samples must be in [2, 100000]");
  need(finite(p.max_vx) && p.max_vx >= 0.0 && p.max_vx <= 2.0, "max_vx must be in [0, 2] m/s");
  need(finite(p.max_vy) && p.max_vy >= 0.0 && p.max_vy <= 2.0, "max_vy must be in [0, 2] m/s");
  need(finite(p.max_vtheta) && p.max_vtheta >= 0.0 && p.max_vtheta <= 10.0, "max_vtheta must be in [0, 10] rad/s");
  need(finite(p.backoff_initial) && p.backoff_initial >= 0.001 && p.backoff_initial <= 10.0,
       "backoff_initial must be in [0.001, 10] s");
  need(finite(p.backoff_max) && p.backoff_max >= p.backoff_initial && p.backoff_max <= 60.0,
       "backoff_max must be in [backoff_initial, 60] s");
}

// ------------------------------------------------------------------------------------------ internals

namespace {

constexpr std::size_t kLogRingSize = 256;  // 2.5 s of records at 100 Hz before drops
constexpr std::size_t kHistogramBins = 10001;
constexpr std::size_t kMailboxSize = 64;

/// Vyukov's bounded MPMC queue: lock-free, no allocation; producers are API callers on any thread, the
/// consumer is the cycle. A full queue rejects the call instead of waiting.
class Mailbox {
 public:
  Mailbox() {
    for (std::size_t i = 0; i < kMailboxSize; ++i) cells_[i].seq.store(i, std::memory_order_relaxed);
  }
  bool push(const ModuleCommand& c) noexcept {
    std::size_t pos = enq_.load(std::memory_order_relaxed);
    for (;;) {
      Cell& cell = cells_[pos % kMailboxSize];
      const std::size_t seq = cell.seq.load(std::memory_order_acquire);
      const auto diff = static_cast<std::ptrdiff_t>(seq) - static_cast<std::ptrdiff_t>(pos);
      if (diff == 0) {
        if (enq_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) {
          cell.data = c;
          cell.seq.store(pos + 1, std::memory_order_release);
          return true;
        }
      } else if (diff < 0) {
        return false;  // full
      } else {
        pos = enq_.load(std::memory_order_relaxed);
      }
    }
  }
  bool pop(ModuleCommand& out) noexcept {
    std::size_t pos = deq_.load(std::memory_order_relaxed);
    for (;;) {
      Cell& cell = cells_[pos % kMailboxSize];
      const std::size_t seq = cell.seq.load(std::memory_order_acquire);
      const auto diff = static_cast<std::ptrdiff_t>(seq) - static_cast<std::ptrdiff_t>(pos + 1);
      if (diff == 0) {
        if (deq_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) {
          out = cell.data;
          cell.seq.store(pos + kMailboxSize, std::memory_order_release);
          return true;
        }
      } else if (diff < 0) {
        return false;  // empty
      } else {
        pos = deq_.load(std::memory_order_relaxed);
      }
    }
  }

 private:
  struct Cell {
    std::atomic<std::size_t> seq{0};
    ModuleCommand data;
  };
  std::array<Cell, kMailboxSize> cells_;
  alignas(64) std::atomic<std::size_t> enq_{0};
  alignas(64) std::atomic<std::size_t> deq_{0};
};

/// Seqlock over a status snapshot stored as words (each an atomic, so readers never race formally):
/// one writer (the cycle), any number of readers that retry while a write is in progress.
class StatusSeqlock {
 public:
  static constexpr std::size_t kWords = 26;
  // No fences (ThreadSanitizer cannot see them): each word is a release store / acquire load. A reader that
  // sees any word of a newer write thereby also sees that write's odd sequence number on its second read.
  void write(const ModuleStatus& s) noexcept {
    const std::uint64_t v = seq_.load(std::memory_order_relaxed);
    seq_.store(v + 1, std::memory_order_relaxed);
    std::uint64_t w[kWords];
    pack(s, w);
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(w[i], std::memory_order_release);
    seq_.store(v + 2, std::memory_order_release);
  }
  ModuleStatus read() const noexcept {
    std::uint64_t w[kWords];
    for (;;) {
      const std::uint64_t a = seq_.load(std::memory_order_acquire);
      if (a & 1u) {
        std::this_thread::yield();
        continue;
      }
      for (std::size_t i = 0; i < kWords; ++i) w[i] = words_[i].load(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == a) break;
    }
    ModuleStatus s;
    unpack(w, s);
    return s;
  }

 private:
  static std::uint64_t bits(double d) noexcept {
    std::uint64_t u;
    std::memcpy(&u, &d, sizeof u);
    return u;
  }
  static double real(std::uint64_t u) noexcept {
    double d;
    std::memcpy(&d, &u, sizeof d);
    return d;
  }
  static void pack(const ModuleStatus& s, std::uint64_t* w) noexcept {
    w[0] = static_cast<std::uint64_t>(s.state);
    w[1] = s.connected;
    w[2] = s.cycles;
    w[3] = s.missed_deadlines;
    w[4] = s.invalid_commands;
    w[5] = s.decode_errors;
    w[6] = s.connects;
    w[7] = s.log_drops;
    w[8] = s.mailbox_drops;
    w[9] = bits(s.last_cycle_time);
    w[10] = bits(s.max_cycle_time);
    w[11] = bits(s.measured_period);
    w[12] = bits(s.engine_cycle_time);
    w[13] = s.period_mismatch;
    w[14] = static_cast<std::uint64_t>(s.balance);
    w[15] = bits(s.odometry.x);
    w[16] = bits(s.odometry.y);
    w[17] = bits(s.odometry.theta);
    w[18] = s.imu_stuck;
    w[19] = s.fsr_faults;
    w[20] = s.packet_gaps;
    w[21] = s.duplicate_packets;
    w[22] = s.falls;
    w[23] = s.not_recoverable_falls;
    w[24] = w[25] = 0;
  }
  static void unpack(const std::uint64_t* w, ModuleStatus& s) noexcept {
    s.state = static_cast<ModuleState>(w[0]);
    s.connected = w[1] != 0;
    s.cycles = w[2];
    s.missed_deadlines = w[3];
    s.invalid_commands = w[4];
    s.decode_errors = w[5];
    s.connects = w[6];
    s.log_drops = w[7];
    s.mailbox_drops = w[8];
    s.last_cycle_time = real(w[9]);
    s.max_cycle_time = real(w[10]);
    s.measured_period = real(w[11]);
    s.engine_cycle_time = real(w[12]);
    s.period_mismatch = w[13] != 0;
    s.balance = static_cast<BalanceMode>(w[14]);
    s.odometry = {real(w[15]), real(w[16]), real(w[17])};
    s.imu_stuck = w[18];
    s.fsr_faults = w[19];
    s.packet_gaps = w[20];
    s.duplicate_packets = w[21];
    s.falls = w[22];
    s.not_recoverable_falls = w[23];
  }
  std::atomic<std::uint64_t> seq_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_{};
};

/// The sitting pose `rest()` blends to: deep squat, arms along the thighs (inside the V6 limits).
JointArray sittingPose() {
  JointArray q{};
  q[index(Joint::LShoulderPitch)] = q[index(Joint::RShoulderPitch)] = 1.4;
  q[index(Joint::LShoulderRoll)] = 0.15;
  q[index(Joint::RShoulderRoll)] = -0.15;
  q[index(Joint::LElbowYaw)] = -1.2;
  q[index(Joint::RElbowYaw)] = 1.2;
  q[index(Joint::LElbowRoll)] = -0.5;
  q[index(Joint::RElbowRoll)] = 0.5;
  q[index(Joint::LHipPitch)] = q[index(Joint::RHipPitch)] = -0.9;
  q[index(Joint::LKneePitch)] = q[index(Joint::RKneePitch)] = 2.1;
  q[index(Joint::LAnklePitch)] = q[index(Joint::RAnklePitch)] = -1.18;
  clampToLimits(q);
  return q;
}

/// The protective posture of the fallen state: head centred, arms forward to take an impact, knees bent.
JointArray protectivePose() {
  JointArray q{};
  q[index(Joint::LShoulderPitch)] = q[index(Joint::RShoulderPitch)] = 0.3;
  q[index(Joint::LShoulderRoll)] = 0.2;
  q[index(Joint::RShoulderRoll)] = -0.2;
  q[index(Joint::LElbowRoll)] = -0.8;
  q[index(Joint::RElbowRoll)] = 0.8;
  q[index(Joint::LHipPitch)] = q[index(Joint::RHipPitch)] = -0.5;
  q[index(Joint::LKneePitch)] = q[index(Joint::RKneePitch)] = 1.0;
  q[index(Joint::LAnklePitch)] = q[index(Joint::RAnklePitch)] = -0.5;
  clampToLimits(q);
  return q;
}

bool commandValid(const MotorCommand& c) noexcept {
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const double p = c.position[i], s = c.stiffness[i];
    if (!std::isfinite(p) || !std::isfinite(s) || s < 0.0 || s > 1.0) return false;
    const JointLimit& l = jointLimit(static_cast<Joint>(i));
    // The engine clamps to the limits; allow rounding, reject anything an actuator would jump to.
    if (p < l.min - 1e-3 || p > l.max + 1e-3) return false;
  }
  return true;
}

/// 3s² − 2s³: zero slope at both ends, so a blend neither starts nor ends with a velocity step.
double smoothstep(double s) noexcept {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

int cyclesFor(double seconds, double cycle) noexcept {
  if (!(cycle > 0.0)) return 1;
  const double n = std::round(seconds / cycle);
  return n < 1.0 ? 1 : (n > 1e6 ? 1000000 : static_cast<int>(n));
}

}  // namespace

// ------------------------------------------------------------------------------------------ Impl

struct LocomotionModule::Impl {
  // ---- configuration (constructor / service thread) ----
  Parameters params;
  EngineFactory factory;
  mutable std::mutex config_mutex;  // guards engine_params and the message sink; never taken by the cycle
  WalkingEngine::Parameters engine_params;
  std::function<void(const std::string&)> sink;

  // ---- engine: owned by the cycle; replacements arrive through `pending`, old ones leave through `retired`
  std::unique_ptr<ModuleEngine> engine;
  std::atomic<ModuleEngine*> pending{nullptr};
  std::atomic<ModuleEngine*> retired{nullptr};
  std::atomic<double> scale_x{0.0}, scale_y{0.0}, scale_t{0.0};

  Mailbox mailbox;
  std::atomic<std::uint64_t> mailbox_drops{0};
  StatusSeqlock status_lock;
  std::array<std::atomic<std::uint64_t>, kHistogramBins> histogram{};

  // ---- cycle-thread state ----
  ModuleState state = ModuleState::Disconnected;
  bool awake = true;                  // wanted: standing (true) or resting (false) once connected
  bool connection_start = false;      // next packet is the first of a connection
  struct Blend {
    JointArray pos0{}, stiff0{};
    int i = 0, n = 1;
    bool from_measured = false;  // take pos0/stiff0 from the first decoded frame
  } blend;
  MotorCommand last_sent;
  bool have_last = false;
  bool have_frame = false;
  int tilt_cycles = 0;
  int not_recoverable_cycles = 0;
  // Fault detection: the previous packet of this connection (bytes and decoded IMU).
  std::array<std::uint8_t, kMaxPacketSize> prev_bytes{};
  std::size_t prev_size = 0;
  bool have_prev_imu = false;
  std::array<float, 3> prev_acc{}, prev_gyro{};
  std::array<float, 2> prev_angles{};
  WalkRequest request;
  BalanceMode balance = BalanceMode::Open;
  std::uint64_t connection_cycles = 0;
  double last_arrival = -1.0;
  double period_mean = 0.0;
  std::uint64_t period_samples = 0;
  LolaSensorPacket packet;
  LolaActuatorPacket actuator;
  SensorFrame frame;
  MotorCommand command;
  CycleEvents cycle_tel;
  Telemetry engine_tel;
  std::uint32_t flags = 0;
  ModuleStatus st;  // the cycle's own copy, published through status_lock
  const JointArray sit_pose = sittingPose();
  const JointArray protective_pose = protectivePose();

  // ---- watchdog (shared with the watchdog thread) ----
  std::atomic<std::uint64_t> armed_seq{0};
  std::atomic<double> armed_deadline{0.0};
  std::atomic<std::uint64_t> claimed{0};
  std::atomic<bool> wd_writing{false};
  std::atomic<int> wd_fd{-1};
  std::uint8_t hold_buf[kMaxPacketSize];
  std::atomic<std::size_t> hold_size{0};
  MotorCommand hold_cmd;
  std::uint64_t seq = 0;

  // ---- log ----
  std::unique_ptr<SpscRing<CycleLogRecord, kLogRingSize>> ring;
  std::unique_ptr<std::ofstream> log_file;
  std::unique_ptr<CycleLogWriter> log_writer;
  std::atomic<std::uint64_t> log_drops{0};

  // ---- threads ----
  std::atomic<bool> running{false};
  std::thread cycle_thread, watchdog_thread, service_thread, log_thread;
  std::string device_path;

  Impl(const Parameters& p, const WalkingEngine::Parameters& ep, EngineFactory f)
      : params(p), factory(std::move(f)), engine_params(ep) {
    validate(p);
    if (!factory) throw std::invalid_argument("LocomotionModule: factory must not be empty");
    engine = factory(ep);
    if (!engine) throw std::invalid_argument("LocomotionModule: factory returned no engine");
    balance = ep.balance;
    engine->setBalanceMode(balance);
    awake = p.start_awake;
    updateScale(*engine);
    st.engine_cycle_time = engine->cycleTime();
    st.balance = balance;
    status_lock.write(st);
  }

  ~Impl() {
    delete pending.exchange(nullptr);
    delete retired.exchange(nullptr);
  }

  void message(const std::string& m) {
    std::function<void(const std::string&)> s;
    {
      std::lock_guard<std::mutex> g(config_mutex);
      s = sink;
    }
    if (s) s(m);
    else std::fprintf(stderr, "naowalk-module: %s\n", m.c_str());
  }

  void updateScale(const ModuleEngine& e) noexcept {
    const Eigen::Vector3d m = e.maxVelocity();
    scale_x.store(params.max_vx > 0.0 ? params.max_vx : m.x());
    scale_y.store(params.max_vy > 0.0 ? params.max_vy : m.y());
    scale_t.store(params.max_vtheta > 0.0 ? params.max_vtheta : m.z());
  }

  // ================================================================ the cycle (noexcept, no allocation)

  bool awakeState() const noexcept {
    return state == ModuleState::Ramp || state == ModuleState::Standing || state == ModuleState::Walking ||
           state == ModuleState::Stopping;
  }

  void startBlend(int n, bool from_measured) noexcept {
    blend.i = 0;
    blend.n = n < 1 ? 1 : n;
    blend.from_measured = from_measured;
    if (!from_measured) {
      blend.pos0 = last_sent.position;
      blend.stiff0 = last_sent.stiffness;
    }
  }

  void startRamp(bool from_measured) noexcept {
    engine->reset();
    request = WalkRequest::stand();
    tilt_cycles = 0;
    not_recoverable_cycles = 0;
    state = ModuleState::Ramp;
    startBlend(cyclesFor(params.ramp_time, engine->cycleTime()), from_measured || !have_last);
  }

  void onConnected() noexcept {
    connection_start = true;
    connection_cycles = 0;
    last_arrival = -1.0;
    have_frame = false;
    have_last = false;  // nothing we sent on an old connection says where the joints are now
    prev_size = 0;
    have_prev_imu = false;
    ++st.connects;
    st.connected = true;
    if (awake) {
      startRamp(true);
    } else {
      state = ModuleState::Rest;
    }
    publish();
  }

  void onDisconnected() noexcept {
    state = ModuleState::Disconnected;
    st.connected = false;
    request = WalkRequest::stand();
    publish();
  }

  void apply(const ModuleCommand& c) noexcept {
    switch (c.call) {
      case ApiCall::WakeUp:
        awake = true;
        if (state == ModuleState::Rest || state == ModuleState::Fallen || state == ModuleState::Sitting)
          startRamp(state == ModuleState::Rest || !have_last);
        break;
      case ApiCall::Rest:
        awake = false;
        if (state != ModuleState::Disconnected && state != ModuleState::Rest && state != ModuleState::Sitting) {
          request = WalkRequest::stand();
          state = ModuleState::Sitting;
          startBlend(cyclesFor(params.rest_time, engine->cycleTime()), !have_last);
        }
        break;
      case ApiCall::Move:
        if (c.a == 0.0 && c.b == 0.0 && c.c == 0.0) request = WalkRequest::stand();  // NAOqi: (0,0,0) stops
        else request = WalkRequest::velocity(c.a, c.b, c.c);
        break;
      case ApiCall::WalkOnSpot: request = WalkRequest::walkOnSpot(); break;
      case ApiCall::StopMove: request = WalkRequest::stand(); break;
      case ApiCall::Balance: {
        const int m = static_cast<int>(c.a);
        if (m >= 0 && m <= 3) {
          balance = static_cast<BalanceMode>(m);
          engine->setBalanceMode(balance);
        }
        break;
      }
      case ApiCall::None: break;
    }
  }

  /// Start of a cycle: API calls, engine swap, decode. Leaves the hold command in `hold_cmd`.
  void prepare(const std::uint8_t* in, std::size_t n, double arrival) noexcept {
    flags = 0;
    cycle_tel.event_count = 0;
    if (state == ModuleState::Disconnected) onConnected();  // processPacket without a link
    if (connection_start) flags |= kFlagConnectionStart;
    connection_start = false;

    ModuleCommand c;
    while (cycle_tel.event_count < CycleEvents::kMaxEvents && mailbox.pop(c)) {
      cycle_tel.events[cycle_tel.event_count++] = c;
      apply(c);
    }

    // A rebuilt engine is swapped in only while not walking (a mid-step swap would restart the gait);
    // the ramp then blends from what was sent last to the new engine's standing output.
    if (ModuleEngine* fresh = pending.load(std::memory_order_acquire)) {
      if (state != ModuleState::Walking && state != ModuleState::Stopping &&
          retired.load(std::memory_order_acquire) == nullptr) {
        pending.store(nullptr, std::memory_order_release);
        retired.store(engine.release(), std::memory_order_release);
        engine.reset(fresh);
        engine->setBalanceMode(balance);
        updateScale(*engine);
        st.engine_cycle_time = engine->cycleTime();
        flags |= kFlagEngineSwap;
        if (awakeState()) startRamp(!have_last);
      }
    }

    // Period from the packet timing: running mean over the last ~100 intervals; gaps > 0.5 s are
    // reconnects or pauses, not the device cycle.
    if (last_arrival >= 0.0) {
      const double dt = arrival - last_arrival;
      // A skipped or late packet shows only as a longer interval (LoLA packets carry no sequence number).
      if (dt > 1.5 * engine->cycleTime()) {
        flags |= kFlagPacketGap;
        ++st.packet_gaps;
      }
      if (dt > 0.0 && dt < 0.5) {
        ++period_samples;
        const double w = 1.0 / static_cast<double>(std::min<std::uint64_t>(period_samples, 100));
        period_mean += w * (dt - period_mean);
      }
    }
    last_arrival = arrival;
    st.measured_period = period_mean;
    const double ct = engine->cycleTime();
    st.period_mismatch = period_samples >= static_cast<std::uint64_t>(params.period_min_samples) &&
                         std::fabs(period_mean - ct) > params.period_tolerance * ct;

    // A duplicate: the same bytes as the previous packet (a real device's encoder noise never repeats all of
    // them). Counted only; it is answered like any packet.
    if (prev_size == n && n > 0 && std::memcmp(prev_bytes.data(), in, n) == 0) {
      flags |= kFlagDuplicate;
      ++st.duplicate_packets;
    }
    prev_size = std::min(n, prev_bytes.size());
    if (n > 0) std::memcpy(prev_bytes.data(), in, prev_size);

    const DecodeError e = decodeSensorPacket(in, n, packet);
    if (e == DecodeError::None) {
      // A stuck IMU: all eight values bit-identical to the previous packet's (noise makes that impossible for a
      // working one). A duplicate packet is counted as such, not again here.
      const bool same_imu = have_prev_imu &&
                            std::memcmp(prev_acc.data(), packet.accelerometer.data(), sizeof(prev_acc)) == 0 &&
                            std::memcmp(prev_gyro.data(), packet.gyroscope.data(), sizeof(prev_gyro)) == 0 &&
                            std::memcmp(prev_angles.data(), packet.angles.data(), sizeof(prev_angles)) == 0;
      if (same_imu && !(flags & kFlagDuplicate)) {
        flags |= kFlagImuStuck;
        ++st.imu_stuck;
      }
      prev_acc = packet.accelerometer;
      prev_gyro = packet.gyroscope;
      prev_angles = packet.angles;
      have_prev_imu = true;
      // The device has no clock in the packet: time is the connection's cycle count × the engine period,
      // which keeps replays bit-identical (arrival times are not).
      frame = toSensorFrame(packet, static_cast<double>(connection_cycles) * ct);
      have_frame = true;
    } else {
      flags |= kFlagDecodeError | kFlagHold;
      ++st.decode_errors;
    }
    ++connection_cycles;

    // Hold = the previous command that went out; with none, the measured pose at the measured stiffness;
    // with no frame either, free joints (stiffness 0) — never a jump.
    if (have_last) {
      hold_cmd = last_sent;
    } else if (have_frame) {
      // Measured angles can sit a little outside the limits (sensor offsets): clamp, or the hold — and a
      // blend starting from it — would be rejected as invalid.
      hold_cmd.position = frame.position;
      clampToLimits(hold_cmd.position);
      hold_cmd.stiffness = frame.stiffness;
      for (double& s : hold_cmd.stiffness) s = std::clamp(s, 0.0, 1.0);
    } else {
      hold_cmd = MotorCommand{};
    }
  }

  double tilt() const noexcept {
    const double angles = std::max(std::fabs(frame.imu_angles.x()), std::fabs(frame.imu_angles.y()));
    // Backup from the accelerometer (proper acceleration, +z up when upright): angle between it and the
    // torso z axis; only trusted when its magnitude is near g (not during an impact).
    const double a = frame.accelerometer.norm();
    double acc = 0.0;
    if (a > 0.5 * kGravity && a < 1.5 * kGravity)
      acc = std::acos(std::clamp(frame.accelerometer.z() / a, -1.0, 1.0));
    return std::max(angles, acc);
  }

  void blendTo(const JointArray& pos1, const JointArray& stiff1, double s) noexcept {
    for (std::size_t i = 0; i < kJointCount; ++i) {
      command.position[i] = blend.pos0[i] + s * (pos1[i] - blend.pos0[i]);
      command.stiffness[i] = blend.stiff0[i] + s * (stiff1[i] - blend.stiff0[i]);
    }
  }

  bool blendStep() noexcept {  // advances the blend; returns true when it has reached its end
    if (blend.from_measured) {
      blend.pos0 = hold_cmd.position;  // the measured pose and stiffness (no command sent yet)
      blend.stiff0 = hold_cmd.stiffness;
      blend.from_measured = false;
    }
    ++blend.i;
    return blend.i >= blend.n;
  }

  // FSR totals [N] outside which the readings are a sensor fault (see compute()).
  static constexpr double kFsrDropoutTotal = 2.0;
  static constexpr double kFsrSaturationTotal = 150.0;

  void enterFallen(bool not_recoverable) noexcept {
    state = ModuleState::Fallen;
    request = WalkRequest::stand();
    tilt_cycles = 0;
    not_recoverable_cycles = 0;
    flags |= kFlagFall;
    ++st.falls;
    if (not_recoverable) ++st.not_recoverable_falls;
    startBlend(cyclesFor(params.fallen_blend_time, engine->cycleTime()), !have_last);
  }

  /// The command of this cycle (into `command`); sets kFlagHold if the hold is used instead.
  void compute() noexcept {
    cycle_tel.engine_stepped = false;
    if (flags & kFlagDecodeError) {
      command = hold_cmd;
      return;
    }
    // Fall detection while the robot is supposed to stand or walk.
    if (awakeState()) {
      // FSR plausibility: the stance always loads the soles with about the robot's weight (5.3 kg ≈ 52 N), an
      // impact with at most a few times that; 8 saturated sensors (8 × 25 N) or nothing at all is a sensor fault.
      double fsr_total = 0.0;
      for (double f : frame.fsr) fsr_total += f;
      if (fsr_total < kFsrDropoutTotal || fsr_total > kFsrSaturationTotal) {
        flags |= kFlagFsrFault;
        ++st.fsr_faults;
      }
      tilt_cycles = tilt() > params.fall_angle ? tilt_cycles + 1 : 0;
      if (tilt_cycles >= params.fall_cycles) enterFallen(false);
    }
    switch (state) {
      case ModuleState::Ramp: {
        const MotorCommand target = engine->step(frame, WalkRequest::stand());
        cycle_tel.engine_stepped = true;
        const bool done = blendStep();
        blendTo(target.position, target.stiffness, smoothstep(double(blend.i) / double(blend.n)));
        if (done) state = ModuleState::Standing;
        break;
      }
      case ModuleState::Standing:
      case ModuleState::Walking:
      case ModuleState::Stopping: {
        command = engine->step(frame, request);
        cycle_tel.engine_stepped = true;
        if (request.mode != WalkRequest::Mode::Stand) state = ModuleState::Walking;
        else state = engine->isWalking() ? ModuleState::Stopping : ModuleState::Standing;
        // The step-timing controller's verdict (Eqs. 12–14, outer-edge pivot): the CoM will not rebound even
        // from the sole's outer edge. N consecutive verdicts declare the fall before the tilt shows it; this
        // cycle's engine command still goes out, the protective blend starts from it next cycle.
        if (const Telemetry* tel = engine->telemetry()) {
          not_recoverable_cycles = tel->timing.not_recoverable ? not_recoverable_cycles + 1 : 0;
          if (tel->timing.not_recoverable) flags |= kFlagNotRecoverable;
          if (params.fall_not_recoverable_cycles > 0 &&
              not_recoverable_cycles >= params.fall_not_recoverable_cycles) {
            enterFallen(true);
            blend.pos0 = command.position;  // blend from what goes out now, not from last cycle's command
            blend.stiff0 = command.stiffness;
            blend.from_measured = false;
          }
        }
        break;
      }
      case ModuleState::Fallen: {
        JointArray stiff;
        stiff.fill(params.fallen_stiffness);
        blendStep();
        blendTo(protective_pose, stiff, smoothstep(double(blend.i) / double(blend.n)));
        break;
      }
      case ModuleState::Sitting: {
        JointArray stiff;
        stiff.fill(params.rest_stiffness);
        const bool done = blendStep();
        blendTo(sit_pose, stiff, smoothstep(double(blend.i) / double(blend.n)));
        if (done) state = ModuleState::Rest;
        break;
      }
      case ModuleState::Rest:
      case ModuleState::Disconnected: {
        // Stiffness off; the measured angle is commanded so nothing moves when stiffness comes back.
        command.position = frame.position;
        clampToLimits(command.position);
        command.stiffness.fill(0.0);
        break;
      }
    }
    if (!commandValid(command)) {
      command = hold_cmd;
      flags |= kFlagHold;
      ++st.invalid_commands;
    }
  }

  void publish() noexcept {
    st.state = state;
    st.balance = balance;
    st.odometry = engine->odometry();
    st.log_drops = log_drops.load(std::memory_order_relaxed);
    st.mailbox_drops = mailbox_drops.load(std::memory_order_relaxed);
    status_lock.write(st);
  }

  /// After the answer left: bookkeeping, status, log record. `sent` is what actually went out.
  void finish(const MotorCommand& sent, const std::uint8_t* in, std::size_t n, double arrival,
              double sent_time) noexcept {
    last_sent = sent;
    have_last = true;
    ++st.cycles;
    const double dt = sent_time - arrival;
    st.last_cycle_time = dt;
    st.max_cycle_time = std::max(st.max_cycle_time, dt);
    const double us = dt * 1e6;
    const std::size_t bin = us <= 0.0 ? 0 : std::min<std::size_t>(static_cast<std::size_t>(us), kHistogramBins - 1);
    histogram[bin].fetch_add(1, std::memory_order_relaxed);
    publish();
    if (ring) {
      if (CycleLogRecord* r = ring->beginPush()) {
        r->cycle = st.cycles - 1;
        r->receive_time = arrival;
        r->flags = flags;
        r->setSensorBytes(in, n);
        r->frame = frame;
        r->command = sent;
        cycle_tel.state = state;
        cycle_tel.balance = balance;
        cycle_tel.request = request;
        if (cycle_tel.engine_stepped) {
          if (const Telemetry* t = engine->telemetry()) engine_tel = *t;
        }
        static_assert(kCycleTelemetrySize <= kMaxTelemetryBytes, "raise kMaxTelemetryBytes");
        std::memcpy(r->telemetry.data(), static_cast<const void*>(&cycle_tel), sizeof(cycle_tel));
        std::memcpy(r->telemetry.data() + sizeof(cycle_tel), static_cast<const void*>(&engine_tel),
                    sizeof(engine_tel));
        r->telemetry_size = static_cast<std::uint32_t>(kCycleTelemetrySize);
        ring->commitPush();
      } else {
        log_drops.fetch_add(1, std::memory_order_relaxed);
      }
    }
  }

  std::size_t encode(const MotorCommand& c, std::uint8_t* out, std::size_t cap) noexcept {
    toActuatorPacket(c, actuator);
    return encodeActuatorPacket(actuator, out, cap, true);
  }

  std::size_t processPacket(const std::uint8_t* in, std::size_t n, double arrival, std::uint8_t* out,
                            std::size_t cap) noexcept {
    prepare(in, n, arrival);
    compute();
    const std::size_t m = encode(command, out, cap);
    finish(command, in, n, arrival, steadySeconds());
    return m;
  }

  // ================================================================ threads

  void sleepFor(double s) {
    const double end = steadySeconds() + s;
    while (running.load() && steadySeconds() < end)
      std::this_thread::sleep_for(std::chrono::milliseconds(std::min(10, std::max(1, int(s * 1000)))));
  }

  void cycleLoop() {
    DeviceLink link(device_path);
    double backoff = params.backoff_initial;
    std::uint8_t out[kMaxPacketSize];
    bool reported_wait = false;
    while (running.load()) {
      if (!link.connected()) {
        if (!link.connect()) {
          if (!reported_wait) message("waiting for the device at " + device_path);
          reported_wait = true;
          sleepFor(backoff);
          backoff = std::min(backoff * 2.0, params.backoff_max);
          continue;
        }
        reported_wait = false;
        backoff = params.backoff_initial;
        wd_fd.store(link.nativeHandle());
        onConnected();
        message("connected to " + device_path);
      }
      const std::uint8_t* in = nullptr;
      std::size_t n = 0;
      const ReceiveStatus r = link.receive(0.1, in, n);
      if (r == ReceiveStatus::Timeout) continue;
      if (r != ReceiveStatus::Packet) {
        wd_fd.store(-1);
        onDisconnected();
        if (r == ReceiveStatus::Error && link.framingError() != DecodeError::None)
          message(std::string("device stream cannot be framed (") + describe(link.framingError()) +
                  "): reconnecting");
        else
          message("device lost: reconnecting");
        continue;
      }
      const double arrival = steadySeconds();
      cycleOnce(link, in, n, arrival, out);
    }
    wd_fd.store(-1);
    link.close();
    if (state != ModuleState::Disconnected) onDisconnected();
  }

  void cycleOnce(DeviceLink& link, const std::uint8_t* in, std::size_t n, double arrival, std::uint8_t* out) noexcept {
    prepare(in, n, arrival);
    // Arm the watchdog with the pre-encoded hold before the engine runs.
    const std::uint64_t my = ++seq;
    hold_size.store(encode(hold_cmd, hold_buf, sizeof(hold_buf)), std::memory_order_relaxed);
    armed_deadline.store(arrival + params.answer_deadline, std::memory_order_relaxed);
    armed_seq.store(my, std::memory_order_seq_cst);
    compute();
    const std::size_t m = encode(command, out, kMaxPacketSize);
    std::uint64_t expected = my - 1;
    const bool mine = claimed.compare_exchange_strong(expected, my);
    while (wd_writing.load()) {  // the watchdog is writing this cycle's hold: µs, bounded by one send()
    }
    bool ok = true;
    if (mine) {
      ok = link.send(out, m);
      finish(command, in, n, arrival, steadySeconds());
    } else {
      flags |= kFlagWatchdog | kFlagHold;
      ++st.missed_deadlines;
      finish(hold_cmd, in, n, arrival, steadySeconds());
    }
    if (!ok) {
      wd_fd.store(-1);
      onDisconnected();
      message("device lost while sending: reconnecting");
    }
  }

  void watchdogLoop() {
    const auto poll = std::chrono::nanoseconds(static_cast<long long>(params.watchdog_poll * 1e9));
    while (running.load()) {
      std::this_thread::sleep_for(poll);
      const std::uint64_t s = armed_seq.load();
      if (s == 0 || claimed.load() >= s) continue;
      if (steadySeconds() < armed_deadline.load(std::memory_order_relaxed)) continue;
      wd_writing.store(true);
      std::uint64_t expected = s - 1;
      if (claimed.compare_exchange_strong(expected, s)) sendAll(wd_fd.load(), hold_buf, hold_size.load());
      wd_writing.store(false);
    }
  }

  void serviceLoop() {
    bool mismatch_reported = false;
    while (running.load()) {
      sleepFor(0.1);
      delete retired.exchange(nullptr);
      const ModuleStatus s = status_lock.read();
      if (s.period_mismatch && !mismatch_reported) {
        char buf[256];
        std::snprintf(buf, sizeof(buf),
                      "measured packet period %.3f ms differs from the %.3f ms the gains were derived for; "
                      "send `config rebuild_gains 1` to rebuild them",
                      s.measured_period * 1e3, s.engine_cycle_time * 1e3);
        message(buf);
      }
      mismatch_reported = s.period_mismatch;
    }
  }

  void logLoop() {
    std::uint64_t since_flush = 0;
    for (;;) {
      bool any = false;
      while (const CycleLogRecord* r = ring->front()) {
        log_writer->write(*r);
        ring->pop();
        any = true;
        if (++since_flush >= 100) {
          log_writer->flush();
          since_flush = 0;
        }
      }
      if (!running.load() && ring->empty()) break;
      if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    log_writer->flush();
  }
};

// ------------------------------------------------------------------------------------------ public API

LocomotionModule::LocomotionModule(const Parameters& p, const WalkingEngine::Parameters& engine,
                                   EngineFactory factory)
    : impl_(std::make_unique<Impl>(p, engine, std::move(factory))) {}

LocomotionModule::~LocomotionModule() { stop(); }

bool LocomotionModule::post(const ModuleCommand& c) noexcept {
  if (impl_->mailbox.push(c)) return true;
  impl_->mailbox_drops.fetch_add(1, std::memory_order_relaxed);
  return false;
}

bool LocomotionModule::wakeUp() noexcept { return post({ApiCall::WakeUp, 0, 0, 0}); }
bool LocomotionModule::rest() noexcept { return post({ApiCall::Rest, 0, 0, 0}); }
bool LocomotionModule::moveInit() noexcept { return wakeUp(); }
bool LocomotionModule::stopMove() noexcept { return post({ApiCall::StopMove, 0, 0, 0}); }
bool LocomotionModule::walkOnSpot() noexcept { return post({ApiCall::WalkOnSpot, 0, 0, 0}); }

bool LocomotionModule::moveToward(double x, double y, double theta) noexcept {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(theta)) return false;
  const Eigen::Vector3d k = moveTowardScale();
  return move(std::clamp(x, -1.0, 1.0) * k.x(), std::clamp(y, -1.0, 1.0) * k.y(),
              std::clamp(theta, -1.0, 1.0) * k.z());
}

bool LocomotionModule::move(double vx, double vy, double vtheta) noexcept {
  if (!std::isfinite(vx) || !std::isfinite(vy) || !std::isfinite(vtheta)) return false;
  return post({ApiCall::Move, vx, vy, vtheta});
}

bool LocomotionModule::setBalanceMode(BalanceMode m) noexcept {
  return post({ApiCall::Balance, static_cast<double>(static_cast<int>(m)), 0, 0});
}

bool LocomotionModule::moveIsActive() const noexcept {
  const ModuleState s = impl_->status_lock.read().state;
  return s == ModuleState::Walking || s == ModuleState::Stopping;
}

Pose2 LocomotionModule::getRobotPosition() const noexcept { return impl_->status_lock.read().odometry; }
ModuleStatus LocomotionModule::status() const noexcept { return impl_->status_lock.read(); }

std::size_t LocomotionModule::logBacklog() const noexcept { return impl_->ring ? impl_->ring->size() : 0; }

std::size_t LocomotionModule::logCapacity() noexcept { return kLogRingSize; }

Eigen::Vector3d LocomotionModule::moveTowardScale() const noexcept {
  return {impl_->scale_x.load(), impl_->scale_y.load(), impl_->scale_t.load()};
}

std::vector<std::uint64_t> LocomotionModule::latencyHistogramUs() const {
  std::vector<std::uint64_t> h(kHistogramBins);
  for (std::size_t i = 0; i < kHistogramBins; ++i) h[i] = impl_->histogram[i].load(std::memory_order_relaxed);
  return h;
}

WalkingEngine::Parameters LocomotionModule::engineParameters() const {
  std::lock_guard<std::mutex> g(impl_->config_mutex);
  return impl_->engine_params;
}

namespace {

/// Set one engine parameter by name (visitParameters names); false if unknown or not representable.
bool assignParameter(WalkingEngine::Parameters& p, const std::string& name, double value) {
  bool found = false, ok = true;
  visitParameters(p, [&](const char* n, auto& ref, const char*, const char*) {
    if (name != n) return;
    found = true;
    using T = std::decay_t<decltype(ref)>;
    if constexpr (std::is_same_v<T, bool>) {
      ref = value != 0.0;
    } else if constexpr (std::is_integral_v<T>) {
      if (value != std::round(value) || std::fabs(value) > 1e9) ok = false;
      else ref = static_cast<T>(value);
    } else {
      ref = static_cast<T>(value);
    }
  });
  return found && ok;
}

}  // namespace

bool LocomotionModule::setEngineParameter(const std::string& name, double value, std::string& error) {
  WalkingEngine::Parameters p = engineParameters();
  if (!assignParameter(p, name, value)) {
    error = "unknown engine parameter or not an integer: " + name;
    return false;
  }
  std::unique_ptr<ModuleEngine> e;
  try {
    e = impl_->factory(p);
  } catch (const std::exception& ex) {
    error = ex.what();
    return false;
  }
  {
    std::lock_guard<std::mutex> g(impl_->config_mutex);
    impl_->engine_params = p;
  }
  delete impl_->pending.exchange(e.release());
  return true;
}

bool LocomotionModule::rebuildGains() {
  const ModuleStatus s = status();
  if (!(s.measured_period > 0.0)) return false;
  // 0.1 ms resolution: the device period is nominally 10 or 12 ms; jitter must not end up in the gains.
  const double period = std::round(s.measured_period * 1e4) / 1e4;
  std::string error;
  if (!setEngineParameter("cycle_time", period, error)) {
    impl_->message("rebuilding gains failed: " + error);
    return false;
  }
  char buf[128];
  std::snprintf(buf, sizeof(buf), "rebuilding the gains for a %.1f ms cycle", period * 1e3);
  impl_->message(buf);
  return true;
}

void LocomotionModule::setMessageSink(std::function<void(const std::string&)> sink) {
  std::lock_guard<std::mutex> g(impl_->config_mutex);
  impl_->sink = std::move(sink);
}

void LocomotionModule::openLog(const std::string& path) {
  if (impl_->running.load()) throw std::runtime_error("openLog: call before start()");
  auto file = std::make_unique<std::ofstream>(path, std::ios::binary | std::ios::trunc);
  if (!*file) throw std::runtime_error("cannot open log file " + path);
  CycleLogHeader h;
  h.cycle_period = impl_->engine->cycleTime();
  h.start_unix_ns = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
          .count());
  h.telemetry_version = CycleEvents::kVersion;
  h.telemetry_size = static_cast<std::uint32_t>(kCycleTelemetrySize);
  // The metadata is the configuration as INI ([engine] and [module]), so a replay can rebuild the module
  // exactly as it was: naowalk-replay --print-config LOG > run.ini; naowalk-module --config run.ini.
  ModuleConfig cfg;
  cfg.engine = engineParameters();
  cfg.module = impl_->params;
  std::string meta = "; recorded by naowalk-module: the configuration of the run\n" + configToIni(cfg);
  h.metadata = meta;
  impl_->log_writer = std::make_unique<CycleLogWriter>(*file, h);
  impl_->log_file = std::move(file);
  impl_->ring = std::make_unique<SpscRing<CycleLogRecord, kLogRingSize>>();
}

void LocomotionModule::start(const std::string& device_path) {
  Impl& m = *impl_;
  if (m.running.exchange(true)) throw std::logic_error("LocomotionModule::start: already running");
  m.device_path = device_path;
  m.cycle_thread = std::thread([&m] { m.cycleLoop(); });
  m.watchdog_thread = std::thread([&m] { m.watchdogLoop(); });
  m.service_thread = std::thread([&m] { m.serviceLoop(); });
  if (m.ring) m.log_thread = std::thread([&m] { m.logLoop(); });
}

void LocomotionModule::stop() {
  Impl& m = *impl_;
  m.running.store(false);
  for (std::thread* t : {&m.cycle_thread, &m.watchdog_thread, &m.service_thread, &m.log_thread})
    if (t->joinable()) t->join();
  if (m.log_writer && m.ring) {  // processPacket users without start(): drain what is left
    while (const CycleLogRecord* r = m.ring->front()) {
      m.log_writer->write(*r);
      m.ring->pop();
    }
    m.log_writer->flush();
  }
}

std::size_t LocomotionModule::processPacket(const std::uint8_t* in, std::size_t n, double arrival,
                                            std::uint8_t* out, std::size_t capacity) noexcept {
  return impl_->processPacket(in, n, arrival, out, capacity);
}

void LocomotionModule::onConnected() noexcept { impl_->onConnected(); }
void LocomotionModule::onDisconnected() noexcept { impl_->onDisconnected(); }

}  // namespace naowalk::module
