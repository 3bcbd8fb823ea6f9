// LocomotionModule: see locomotion_module.hpp for the design; comments here say why the details are so.
// This file: the engine seam, the parameters, the public API and the module's threads. The lifecycle state
// machine is in module_lifecycle.cpp, the cycle in module_cycle.cpp, the Impl they share in
// locomotion_module_impl.hpp.
#include "naowalk/module/locomotion_module.hpp"

#include "naowalk/module/config.hpp"
#include "naowalk/module/cycle_log.hpp"
#include "naowalk/module/device_link.hpp"
#include "naowalk/module/lola.hpp"

#include "locomotion_module_impl.hpp"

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

/// moveToward's ±1 per axis: the planner's speed box (footstep_planner.hpp), forward for x (a backward x is
/// clipped by the planner to its backward limit), sideways for y, turn for θ.
Eigen::Vector3d plannerMaxima(const FootstepPlanner::Parameters& p) {
  const SpeedBox b = speedBox(p);
  return {b.forward, b.sideways, b.turn};
}

/// The joint play error as the status and the journal report it.
double degrees(double rad) { return rad * 180.0 / M_PI; }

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
                "\"balance\":\"%s\",\"odometry\":{\"x\":%.4f,\"y\":%.4f,\"theta\":%.4f},"
                "\"joints_worn\":%s,\"joint_play_error_deg\":%.2f}",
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
                s.odometry.x, s.odometry.y, s.odometry.theta, s.joints_worn ? "true" : "false",
                degrees(s.joint_play_error));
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

// ------------------------------------------------------------------------------------------ Impl

LocomotionModule::Impl::Impl(const Parameters& p, const WalkingEngine::Parameters& ep, EngineFactory f)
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

LocomotionModule::Impl::~Impl() {
  delete pending.exchange(nullptr);
  delete retired.exchange(nullptr);
}

void LocomotionModule::Impl::message(const std::string& m) {
  std::function<void(const std::string&)> s;
  {
    std::lock_guard<std::mutex> g(config_mutex);
    s = sink;
  }
  if (s) s(m);
  else std::fprintf(stderr, "naowalk-module: %s\n", m.c_str());
}

void LocomotionModule::Impl::updateScale(const ModuleEngine& e) noexcept {
  const Eigen::Vector3d m = e.maxVelocity();
  scale_x.store(params.max_vx > 0.0 ? params.max_vx : m.x());
  scale_y.store(params.max_vy > 0.0 ? params.max_vy : m.y());
  scale_t.store(params.max_vtheta > 0.0 ? params.max_vtheta : m.z());
}

// ------------------------------------------------------------------------------------------ threads

void LocomotionModule::Impl::sleepFor(double s) {
  const double end = steadySeconds() + s;
  while (running.load() && steadySeconds() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(std::min(10, std::max(1, int(s * 1000)))));
}

void LocomotionModule::Impl::cycleLoop() {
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

void LocomotionModule::Impl::watchdogLoop() {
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

void LocomotionModule::Impl::serviceLoop() {
  bool mismatch_reported = false;
  bool worn_reported = false;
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
    if (s.joints_worn != worn_reported) {
      char buf[256];
      const double error_deg = degrees(s.joint_play_error);
      if (s.joints_worn)
        std::snprintf(buf, sizeof(buf),
                      "leg joints look worn: they stay %.1f deg from the commands on average; walking with more "
                      "swing lift and slower turns (engine play.*, lift.worn_extra, planner.worn_turn_speed)",
                      error_deg);
      else
        std::snprintf(buf, sizeof(buf), "leg joints no longer look worn (%.1f deg from the commands); normal walk",
                      error_deg);
      message(buf);
    }
    worn_reported = s.joints_worn;
  }
}

void LocomotionModule::Impl::logLoop() {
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

std::size_t LocomotionModule::logCapacity() noexcept { return detail::kLogRingSize; }

Eigen::Vector3d LocomotionModule::moveTowardScale() const noexcept {
  return {impl_->scale_x.load(), impl_->scale_y.load(), impl_->scale_t.load()};
}

std::vector<std::uint64_t> LocomotionModule::latencyHistogramUs() const {
  std::vector<std::uint64_t> h(detail::kHistogramBins);
  for (std::size_t i = 0; i < detail::kHistogramBins; ++i) h[i] = impl_->histogram[i].load(std::memory_order_relaxed);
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
  impl_->ring = std::make_unique<SpscRing<CycleLogRecord, detail::kLogRingSize>>();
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
