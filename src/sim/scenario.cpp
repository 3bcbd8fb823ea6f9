#include "naowalk/sim/scenario.hpp"

#include "naowalk/module/control_endpoint.hpp"
#include "naowalk/module/cycle_log.hpp"
#include "naowalk/module/locomotion_module.hpp"
#include "naowalk/sim/sim_robot.hpp"

#include <boost/property_tree/ini_parser.hpp>
#include <boost/property_tree/json_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <limits>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace naowalk::sim {

namespace pt = boost::property_tree;
using module::LocomotionModule;
using module::ModuleState;

// ============================================================================ names and built-ins

const char* actionName(ScenarioEvent::Action a) noexcept {
  switch (a) {
    case ScenarioEvent::Action::WalkOnSpot: return "walk-on-spot";
    case ScenarioEvent::Action::Move: return "move";
    case ScenarioEvent::Action::MoveToward: return "move-toward";
    case ScenarioEvent::Action::Stop: return "stop";
    case ScenarioEvent::Action::Balance: return "balance";
    case ScenarioEvent::Action::WakeUp: return "wake-up";
    case ScenarioEvent::Action::Rest: return "rest";
  }
  return "?";
}

namespace {

const char* directionName(PushSpec::Direction d) {
  switch (d) {
    case PushSpec::Direction::Left: return "left";
    case PushSpec::Direction::Support: return "support";
    case PushSpec::Direction::Swing: return "swing";
    case PushSpec::Direction::Forward: return "forward";
  }
  return "?";
}

ScenarioEvent event(double t, ScenarioEvent::Action a, double vx = 0.0, double vy = 0.0, double vt = 0.0) {
  ScenarioEvent e;
  e.time = t;
  e.action = a;
  e.vx = vx;
  e.vy = vy;
  e.vtheta = vt;
  return e;
}

}  // namespace

std::vector<std::string> builtinScenarioNames() {
  return {"stand", "walk-on-spot", "walk", "push-stand", "tilt-release", "push-walk-on-spot", "soak"};
}

Scenario builtinScenario(const std::string& name) {
  Scenario s;
  s.name = name;
  using A = ScenarioEvent::Action;
  if (name == "stand") {
    s.description = "the module standing still";
    s.seconds = 5.0;
  } else if (name == "walk-on-spot") {
    s.description = "the module walking on the spot from t = 0";
    s.seconds = 6.0;
    s.events.push_back(event(0.0, A::WalkOnSpot));
  } else if (name == "walk") {
    s.description = "the module walking forward at 0.05 m/s from t = 0";
    s.seconds = 8.0;
    s.events.push_back(event(0.0, A::Move, 0.05));
  } else if (name == "push-stand") {
    s.description = "fixed standing pose held by the servos (no controller), pushed sideways at 0.5 s";
    s.controller = Scenario::Controller::Fixed;
    s.seconds = 4.0;
    PushSpec p;
    p.impulse = 2.0;
    p.time = 0.5;
    s.pushes.push_back(p);
  } else if (name == "tilt-release") {
    s.description = "the module standing, released tilted 0.1 rad onto the outer edge of the right sole";
    s.seconds = 4.0;
    s.initial_roll = 0.1;
  } else if (name == "push-walk-on-spot") {
    s.description = "walking on the spot, a lateral push of 1 N s at 2.5 s (paper Figs. 7 and 8)";
    s.seconds = 6.0;
    s.events.push_back(event(0.0, A::WalkOnSpot));
    PushSpec p;
    p.impulse = 1.0;
    p.time = 2.5;
    s.pushes.push_back(p);
  } else if (name == "soak") {
    s = soakScenario(3600.0, 1);
  } else {
    std::string known;
    for (const std::string& n : builtinScenarioNames()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown scenario '" + name + "' (built-in: " + known +
                                "; or a scenario file *.json / *.ini)");
  }
  return s;
}

Scenario soakScenario(double seconds, std::uint64_t seed) {
  // Reproducible random segments (std::mt19937_64 is specified exactly; the distributions are drawn by hand so
  // the sequence does not depend on the standard library's distribution implementations).
  std::mt19937_64 rng(seed);
  auto uniform = [&rng](double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0));
  };
  Scenario s;
  s.name = "soak";
  s.description = "soak: random walking on the spot, velocity requests, pauses and sub-envelope pushes";
  s.seconds = seconds;
  using A = ScenarioEvent::Action;
  for (double t = 0.0; t < seconds;) {
    const double u = uniform(0.0, 1.0);
    if (u < 0.4) s.events.push_back(event(t, A::WalkOnSpot));
    else if (u < 0.85)
      s.events.push_back(event(t, A::Move, uniform(-0.02, 0.05), uniform(-0.02, 0.02), uniform(-0.2, 0.2)));
    else s.events.push_back(event(t, A::Stop));
    t += uniform(5.0, 20.0);
  }
  // Pushes: lateral |J| ≤ 0.8 N·s (open loop survives 1.16 N·s at its weakest phase, experiments report §4) or
  // sagittal |J| ≤ 0.8 N·s, at random times, not closer than 6 s to each other.
  for (double t = uniform(6.0, 12.0); t < seconds - 2.0; t += uniform(6.0, 12.0)) {
    PushSpec p;
    p.time = t;
    p.impulse = uniform(0.3, 0.8) * (uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0);
    p.direction = uniform(0.0, 1.0) < 0.5 ? PushSpec::Direction::Left : PushSpec::Direction::Forward;
    p.height = 0.043;  // the torso CoM height, as the envelope was measured
    s.pushes.push_back(p);
  }
  s.stop_after_fall = 1.0;
  return s;
}

// ============================================================================ scenario files

namespace {

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& why) {
  throw std::invalid_argument(source + ": " + key + ": " + why);
}

double number(const pt::ptree& node, const std::string& source, const std::string& key) {
  const std::string text = node.get_value<std::string>();
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    while (used < text.size() && std::isspace(static_cast<unsigned char>(text[used]))) ++used;
    if (used != text.size() || !std::isfinite(v)) fail(source, key, "'" + text + "' is not a finite number");
    return v;
  } catch (const std::invalid_argument&) {
    fail(source, key, "'" + text + "' is not a finite number");
  } catch (const std::out_of_range&) {
    fail(source, key, "'" + text + "' is out of range");
  }
}

bool boolean(const pt::ptree& node, const std::string& source, const std::string& key) {
  const std::string t = node.get_value<std::string>();
  if (t == "true" || t == "1" || t == "yes" || t == "on") return true;
  if (t == "false" || t == "0" || t == "no" || t == "off") return false;
  fail(source, key, "'" + t + "' is not a boolean");
}

BalanceMode balanceMode(const std::string& text, const std::string& source, const std::string& key) {
  BalanceMode m;
  if (!parseBalanceMode(text.c_str(), m)) fail(source, key, "'" + text + "' is not open|avc|timing|both");
  return m;
}

ScenarioEvent parseEvent(const pt::ptree& node, const std::string& source, const std::string& where) {
  ScenarioEvent e;
  bool have_action = false;
  for (const auto& kv : node) {
    const std::string& k = kv.first;
    const std::string key = where + "." + k;
    if (k == "time") e.time = number(kv.second, source, key);
    else if (k == "vx" || k == "x") e.vx = number(kv.second, source, key);
    else if (k == "vy" || k == "y") e.vy = number(kv.second, source, key);
    else if (k == "vtheta" || k == "theta") e.vtheta = number(kv.second, source, key);
    else if (k == "mode") e.balance = balanceMode(kv.second.get_value<std::string>(), source, key);
    else if (k == "action") {
      const std::string a = kv.second.get_value<std::string>();
      have_action = true;
      using A = ScenarioEvent::Action;
      if (a == "walk-on-spot") e.action = A::WalkOnSpot;
      else if (a == "move") e.action = A::Move;
      else if (a == "move-toward") e.action = A::MoveToward;
      else if (a == "stop") e.action = A::Stop;
      else if (a == "balance") e.action = A::Balance;
      else if (a == "wake-up") e.action = A::WakeUp;
      else if (a == "rest") e.action = A::Rest;
      else fail(source, key, "'" + a + "' is not walk-on-spot|move|move-toward|stop|balance|wake-up|rest");
    } else {
      fail(source, key, "unknown key (time, action, vx, vy, vtheta, x, y, theta, mode)");
    }
  }
  if (!have_action) fail(source, where, "an event needs an action");
  if (e.time < 0.0) fail(source, where + ".time", "must be >= 0");
  return e;
}

PushSpec parsePush(const pt::ptree& node, const std::string& source, const std::string& where) {
  PushSpec p;
  for (const auto& kv : node) {
    const std::string& k = kv.first;
    const std::string key = where + "." + k;
    if (k == "impulse") p.impulse = number(kv.second, source, key);
    else if (k == "duration") p.duration = number(kv.second, source, key);
    else if (k == "height") p.height = number(kv.second, source, key);
    else if (k == "time") p.time = number(kv.second, source, key);
    else if (k == "phase") p.phase = number(kv.second, source, key);
    else if (k == "after_exchange") p.after_exchange = boolean(kv.second, source, key);
    else if (k == "direction") {
      const std::string d = kv.second.get_value<std::string>();
      if (d == "left") p.direction = PushSpec::Direction::Left;
      else if (d == "support") p.direction = PushSpec::Direction::Support;
      else if (d == "swing") p.direction = PushSpec::Direction::Swing;
      else if (d == "forward") p.direction = PushSpec::Direction::Forward;
      else fail(source, key, "'" + d + "' is not left|support|swing|forward");
    } else {
      fail(source, key, "unknown key (impulse, duration, height, time, phase, after_exchange, direction)");
    }
  }
  if (p.duration <= 0.0 || p.duration > 5.0) fail(source, where + ".duration", "must be in (0, 5] s");
  if (p.time < 0.0) fail(source, where + ".time", "must be >= 0");
  if (p.phase < 0.0) fail(source, where + ".phase", "must be >= 0");
  return p;
}

FaultSpec parseFault(const pt::ptree& node, const std::string& source, const std::string& where) {
  FaultSpec f;
  bool have_kind = false;
  for (const auto& kv : node) {
    const std::string& k = kv.first;
    const std::string key = where + "." + k;
    if (k == "kind") {
      const std::string v = kv.second.get_value<std::string>();
      if (!parseFaultKind(v, f.kind)) fail(source, key, "'" + v + "' is not one of " + faultKindNames());
      have_kind = true;
    } else if (k == "time") f.time = number(kv.second, source, key);
    else if (k == "cycles") f.cycles = static_cast<int>(number(kv.second, source, key));
    else if (k == "late_delay") f.late_delay = number(kv.second, source, key);
    else if (k == "truncate_bytes") f.truncate_bytes = static_cast<int>(number(kv.second, source, key));
    else fail(source, key, "unknown key (kind, time, cycles, late_delay, truncate_bytes)");
  }
  if (!have_kind) fail(source, where, "a fault needs a kind");
  try {
    validate(f);
  } catch (const std::invalid_argument& e) {
    fail(source, where, e.what());
  }
  return f;
}

void parseOverrides(const pt::ptree& node, const std::string& source, const std::string& where,
                    std::vector<std::pair<std::string, double>>& out) {
  for (const auto& kv : node) {
    const std::string key = where + "." + kv.first;
    const std::string t = kv.second.get_value<std::string>();
    double v;
    if (t == "true" || t == "false") v = t == "true" ? 1.0 : 0.0;
    else v = number(kv.second, source, key);
    out.emplace_back(kv.first, v);
  }
}

/// Top-level keys (JSON root / INI [scenario]) onto `s`.
void parseTopKey(Scenario& s, const std::string& k, const pt::ptree& v, const std::string& source) {
  if (k == "name") s.name = v.get_value<std::string>();
  else if (k == "description") s.description = v.get_value<std::string>();
  else if (k == "controller") {
    const std::string c = v.get_value<std::string>();
    if (c == "module") s.controller = Scenario::Controller::Module;
    else if (c == "fixed") s.controller = Scenario::Controller::Fixed;
    else fail(source, k, "'" + c + "' is not module|fixed");
  } else if (k == "balance") s.balance = balanceMode(v.get_value<std::string>(), source, k);
  else if (k == "seconds") s.seconds = number(v, source, k);
  else if (k == "initial_roll") s.initial_roll = number(v, source, k);
  else if (k == "stop_after_fall") s.stop_after_fall = number(v, source, k);
  else fail(source, k, "unknown key (name, description, controller, balance, seconds, initial_roll, "
                       "stop_after_fall, events, pushes, faults, engine, module)");
}

void checkScenario(const Scenario& s, const std::string& source) {
  if (!(s.seconds > 0.0 && s.seconds <= 3600.0)) fail(source, "seconds", "must be in (0, 3600]");
  if (!(std::fabs(s.initial_roll) <= 0.5)) fail(source, "initial_roll", "must be in [-0.5, 0.5] rad");
  if (!(s.stop_after_fall >= 0.0 && s.stop_after_fall <= 60.0)) fail(source, "stop_after_fall", "must be in [0, 60] s");
}

}  // namespace

Scenario parseScenarioJson(std::istream& in, const std::string& source) {
  pt::ptree root;
  try {
    pt::read_json(in, root);
  } catch (const pt::json_parser_error& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  Scenario s;
  for (const auto& kv : root) {
    const std::string& k = kv.first;
    if (k == "events" || k == "pushes" || k == "faults") {
      int i = 0;
      for (const auto& item : kv.second) {
        const std::string where = k + "[" + std::to_string(i++) + "]";
        if (k == "events") s.events.push_back(parseEvent(item.second, source, where));
        else if (k == "faults") s.faults.push_back(parseFault(item.second, source, where));
        else s.pushes.push_back(parsePush(item.second, source, where));
      }
    } else if (k == "engine") {
      parseOverrides(kv.second, source, k, s.engine_overrides);
    } else if (k == "module") {
      parseOverrides(kv.second, source, k, s.module_overrides);
    } else {
      parseTopKey(s, k, kv.second, source);
    }
  }
  checkScenario(s, source);
  return s;
}

Scenario parseScenarioIni(std::istream& in, const std::string& source) {
  pt::ptree root;
  try {
    pt::read_ini(in, root);
  } catch (const pt::ini_parser_error& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  Scenario s;
  for (const auto& kv : root) {
    const std::string& k = kv.first;
    if (k == "scenario") {
      for (const auto& t : kv.second) parseTopKey(s, t.first, t.second, source);
    } else if (k.rfind("event", 0) == 0) {
      s.events.push_back(parseEvent(kv.second, source, "[" + k + "]"));
    } else if (k.rfind("push", 0) == 0) {
      s.pushes.push_back(parsePush(kv.second, source, "[" + k + "]"));
    } else if (k.rfind("fault", 0) == 0) {
      s.faults.push_back(parseFault(kv.second, source, "[" + k + "]"));
    } else if (k == "engine") {
      parseOverrides(kv.second, source, "[engine]", s.engine_overrides);
    } else if (k == "module") {
      parseOverrides(kv.second, source, "[module]", s.module_overrides);
    } else {
      fail(source, "[" + k + "]", "unknown section (scenario, event*, push*, fault*, engine, module)");
    }
  }
  std::stable_sort(s.events.begin(), s.events.end(),
                   [](const ScenarioEvent& a, const ScenarioEvent& b) { return a.time < b.time; });
  checkScenario(s, source);
  return s;
}

Scenario loadScenarioFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open the scenario file");
  const bool json = path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  Scenario s = json ? parseScenarioJson(in, path) : parseScenarioIni(in, path);
  if (s.name == "custom") {
    std::string base = path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
    s.name = base.substr(0, base.find_last_of('.'));
  }
  return s;
}

// ============================================================================ the telemetry tap

namespace {

/// The engine's telemetry of the last step, published by the module's cycle thread (seqlock: the writer
/// never waits; the reader retries). In lock-step the cycle thread is idle while the runner reads.
struct TelemetryTap {
  std::atomic<std::uint64_t> seq{0};  // odd while writing
  std::atomic<std::uint64_t> steps{0};
  Telemetry tel;

  void publish(const Telemetry& t) noexcept {
    const std::uint64_t s = seq.load(std::memory_order_relaxed);
    seq.store(s + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    tel = t;
    steps.store(steps.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    seq.store(s + 2, std::memory_order_release);
  }
  /// Copy the latest telemetry; returns the step count it belongs to (0: none yet / torn after retries).
  std::uint64_t read(Telemetry& out) const noexcept {
    for (int attempt = 0; attempt < 100; ++attempt) {
      const std::uint64_t s1 = seq.load(std::memory_order_acquire);
      if (s1 & 1u) {
        std::this_thread::yield();
        continue;
      }
      out = tel;
      const std::uint64_t n = steps.load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (seq.load(std::memory_order_relaxed) == s1) return n;
    }
    return 0;
  }
};

/// The real engine behind the module's seam, publishing its telemetry after every step.
class TappedEngine final : public module::ModuleEngine {
 public:
  TappedEngine(std::unique_ptr<module::ModuleEngine> inner, std::shared_ptr<TelemetryTap> tap)
      : inner_(std::move(inner)), tap_(std::move(tap)) {}
  MotorCommand step(const SensorFrame& s, const WalkRequest& r) noexcept override {
    const MotorCommand c = inner_->step(s, r);
    if (const Telemetry* t = inner_->telemetry()) tap_->publish(*t);
    return c;
  }
  void reset() noexcept override { inner_->reset(); }
  bool isWalking() const noexcept override { return inner_->isWalking(); }
  Pose2 odometry() const noexcept override { return inner_->odometry(); }
  void setBalanceMode(BalanceMode m) noexcept override { inner_->setBalanceMode(m); }
  BalanceMode balanceMode() const noexcept override { return inner_->balanceMode(); }
  double cycleTime() const noexcept override { return inner_->cycleTime(); }
  Eigen::Vector3d maxVelocity() const noexcept override { return inner_->maxVelocity(); }
  const Telemetry* telemetry() const noexcept override { return inner_->telemetry(); }

 private:
  std::unique_ptr<module::ModuleEngine> inner_;
  std::shared_ptr<TelemetryTap> tap_;
};

template <class T>
void assignValue(T& ref, double v) {
  if constexpr (std::is_same_v<T, bool>) ref = v != 0.0;
  else ref = static_cast<T>(v);
}

void applyEngineOverrides(WalkingEngine::Parameters& p, const std::vector<std::pair<std::string, double>>& o) {
  for (const auto& [name, value] : o) {
    bool found = false;
    visitParameters(p, [&](const char* n, auto& ref, const char*, const char*) {
      if (name == n) {
        assignValue(ref, value);
        found = true;
      }
    });
    if (!found) throw std::invalid_argument("scenario: engine." + name + ": unknown engine parameter");
  }
}

void applyModuleOverrides(LocomotionModule::Parameters& p, const std::vector<std::pair<std::string, double>>& o) {
  for (const auto& [name, value] : o) {
    bool found = false;
    module::visitModuleParameters(p, [&](const char* n, auto& ref, const char*, const char*) {
      if (name == n) {
        assignValue(ref, value);
        found = true;
      }
    });
    if (!found) throw std::invalid_argument("scenario: module." + name + ": unknown module parameter");
  }
}

double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double yawOf(const Eigen::Matrix3d& R) { return std::atan2(R(1, 0), R(0, 0)); }

/// VmRSS of this process [kB] from /proc/self/status (0 if unavailable).
long residentKb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  return 0;
}

std::atomic<int> g_run_counter{0};

// How long the runner waits for the module's other threads — its status after a lock-step answer, its log
// writer, a control reply — before it gives up. A correct module needs microseconds to milliseconds; the bound
// is there so that a broken one ends the run, and is far beyond any slow, loaded or sanitizer-built machine.
constexpr double kPatience = 30.0;  // s

/// The script's side of the module: the in-process API, or the external module's control socket.
struct Driver {
  LocomotionModule* module = nullptr;
  module::ControlClient* control = nullptr;

  void post(const ScenarioEvent& e) {
    using A = ScenarioEvent::Action;
    if (module) {
      switch (e.action) {
        case A::WalkOnSpot: module->walkOnSpot(); break;
        case A::Move: module->move(e.vx, e.vy, e.vtheta); break;
        case A::MoveToward: module->moveToward(e.vx, e.vy, e.vtheta); break;
        case A::Stop: module->stopMove(); break;
        case A::Balance: module->setBalanceMode(e.balance); break;
        case A::WakeUp: module->wakeUp(); break;
        case A::Rest: module->rest(); break;
      }
      return;
    }
    if (!control) return;
    char buf[160];
    switch (e.action) {
      case A::WalkOnSpot: std::snprintf(buf, sizeof(buf), "walkOnSpot"); break;
      case A::Move: std::snprintf(buf, sizeof(buf), "move %.17g %.17g %.17g", e.vx, e.vy, e.vtheta); break;
      case A::MoveToward:
        std::snprintf(buf, sizeof(buf), "moveToward %.17g %.17g %.17g", e.vx, e.vy, e.vtheta);
        break;
      case A::Stop: std::snprintf(buf, sizeof(buf), "stopMove"); break;
      case A::Balance: std::snprintf(buf, sizeof(buf), "config balance %s", balanceModeName(e.balance)); break;
      case A::WakeUp: std::snprintf(buf, sizeof(buf), "wakeUp"); break;
      case A::Rest: std::snprintf(buf, sizeof(buf), "rest"); break;
    }
    std::string reply;
    if (!control->request(buf, reply, 5.0) || reply.rfind("ok", 0) != 0)
      throw std::runtime_error(std::string("naowalk-sim: control command '") + buf + "' failed: " + reply);
  }
};

struct PendingPush {
  PushSpec spec;
  bool triggered = false;  // after_exchange: the triggering exchange happened, `start` is set
  bool scheduled = false;  // handed to the SimRobot
  double start = 0.0;      // scenario time
  double force = 0.0;  // signed lateral force, + toward the robot's left
};

}  // namespace

// ============================================================================ the run

module::LocomotionModule::Parameters simModuleParameters() {
  module::LocomotionModule::Parameters p;
  p.ramp_time = 0.5;
  return p;
}

RunResult runScenario(const Scenario& s, const RunOptions& opt) {
  checkScenario(s, "scenario " + s.name);
  RunResult res;
  res.scenario = s;
  res.lock_step = opt.lock_step;
  res.physics_dt = opt.sim.physics_dt;
  res.period = opt.sim.control_period;
  res.seed = opt.sim.seed;

  const bool use_module = s.controller == Scenario::Controller::Module;
  const double T = opt.sim.control_period;

  WalkingEngine::Parameters ep = opt.engine;
  ep.cycle_time = T;  // the gains are derived for the device's period
  ep.balance = s.balance;
  applyEngineOverrides(ep, s.engine_overrides);
  LocomotionModule::Parameters mp = opt.module;
  applyModuleOverrides(mp, s.module_overrides);
  // The watchdog must never race the cycle in lock-step (the device waits for every answer, so the machine's
  // speed must not decide what goes out): after the scenario's overrides, which cannot lower it.
  if (opt.lock_step) mp.answer_deadline = LocomotionModule::Parameters::kMaxAnswerDeadline;

  const JointArray pose = WalkingEngine(ep).standingPose();
  SimRobot robot(opt.sim, opt.model_path.empty() ? SimRobot::defaultModelPath() : opt.model_path);
  robot.reset(pose);
  MotorCommand hold;
  hold.position = pose;
  hold.stiffness.fill(1.0);

  const auto tap = std::make_shared<TelemetryTap>();
  std::unique_ptr<LocomotionModule> mod;
  std::unique_ptr<SimDeviceServer> server;
  module::ControlClient control;
  Driver driver;

  const double wall0 = module::steadySeconds();

  if (use_module) {
    std::string path = opt.device_path;
    if (path.empty()) {
      if (opt.external) throw std::invalid_argument("runScenario: external needs a device_path");
      path = "/tmp/naowalk-sim-" + std::to_string(::getpid()) + "-" + std::to_string(g_run_counter++) + ".sock";
    }
    SimDeviceServer::Parameters sp;
    sp.lock_step = opt.lock_step;
    // A lost connection (a `close`/`restart` fault, or the module dropping an unframeable stream): lock-step
    // waits for the module's reconnect (its backoff is ≤ backoff_max = 1 s by default).
    sp.reconnect_timeout = opt.lock_step ? 10.0 : 0.0;
    server = std::make_unique<SimDeviceServer>(robot, path, hold, sp);
    if (!opt.external) {
      module::EngineFactory base = module::walkingEngineFactory();
      module::EngineFactory tapped = [base, tap](const WalkingEngine::Parameters& p) {
        return std::unique_ptr<module::ModuleEngine>(std::make_unique<TappedEngine>(base(p), tap));
      };
      mod = std::make_unique<LocomotionModule>(mp, ep, tapped);
      mod->setMessageSink(opt.module_messages ? opt.module_messages : [](const std::string&) {});
      if (!opt.log_path.empty()) mod->openLog(opt.log_path);
      mod->start(path);
      driver.module = mod.get();
    } else if (!opt.control_path.empty()) {
      if (!control.connectUnix(opt.control_path))
        throw std::runtime_error("naowalk-sim: cannot connect to the module's control socket " + opt.control_path);
      driver.control = &control;
    }
    if (!server->waitForClient(opt.connect_timeout))
      throw std::runtime_error("naowalk-sim: no module connected to " + path + " within " +
                               std::to_string(opt.connect_timeout) + " s");
    if (opt.external && driver.control) {
      ScenarioEvent b;
      b.action = ScenarioEvent::Action::Balance;
      b.balance = s.balance;
      driver.post(b);
    }
  }

  std::uint64_t sent = 0;
  // Lock-step and in-process: wait until the module has published the status of the cycle it just
  // answered (it publishes right after its write), so what the trace shows does not depend on thread timing.
  auto syncStatus = [&]() -> module::ModuleStatus {
    module::ModuleStatus st = mod->status();
    if (!opt.lock_step) return st;
    const double until = module::steadySeconds() + kPatience;
    while (st.cycles < sent && module::steadySeconds() < until) {
      std::this_thread::yield();
      st = mod->status();
    }
    return st;
  };
  auto exchangePacket = [&]() -> CycleOutcome {
    // Lock-step and in-process: the device is the clock and can wait for the module's log writer too, so a
    // log is complete however slow the writer's disk or CPU share (in real time the module drops and counts).
    if (mod && opt.lock_step && mod->logBacklog() > module::LocomotionModule::logCapacity() / 2) {
      const double until = module::steadySeconds() + kPatience;
      while (mod->logBacklog() > module::LocomotionModule::logCapacity() / 4 && module::steadySeconds() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    const CycleOutcome o = server->exchange();
    if (o.sent) ++sent;
    return o;
  };

  // ---- warm-up: the module's ramp, not part of the trace (a fixed number of cycles: deterministic)
  if (use_module) {
    const double ramp = opt.external ? 1.0 : mp.ramp_time;
    const int warm = static_cast<int>(std::ceil((ramp + 0.2) / T));
    const int max_warm = static_cast<int>(std::ceil(opt.warmup_timeout / T));
    for (int k = 0; k < max_warm; ++k) {
      exchangePacket();
      server->advance();
      if (k + 1 < warm) continue;
      if (!mod) break;
      if (syncStatus().state == ModuleState::Standing) break;
    }
    if (mod && syncStatus().state != ModuleState::Standing)
      throw std::runtime_error(std::string("naowalk-sim: the module did not reach standing during warm-up (state ") +
                               module::moduleStateName(mod->status().state) + ")");
  }
  if (s.initial_roll != 0.0) {
    robot.reset(pose, s.initial_roll);
    // The command in force stays the module's last one: only the robot is put onto the sole edge.
  }
  const double t0 = robot.time();
  if (server) server->setFaults(s.faults, t0);  // fault times are scenario times
  // Random control-endpoint traffic from a second thread (soak): read-only commands, malformed and over-long
  // lines; every request must get its reply.
  std::unique_ptr<module::ControlEndpoint> endpoint;
  std::thread traffic;
  std::atomic<bool> traffic_stop{false};
  std::atomic<std::uint64_t> traffic_lines{0}, traffic_failures{0};
  if (mod && opt.control_traffic_period > 0.0) {
    const std::string cpath = "/tmp/naowalk-sim-ctl-" + std::to_string(::getpid()) + "-" +
                              std::to_string(g_run_counter++) + ".sock";
    endpoint = module::ControlEndpoint::listenUnix(*mod, cpath);
    endpoint->start();
    traffic = std::thread([&, cpath] {
      std::mt19937_64 rng(opt.sim.seed + 7);
      const char* lines[] = {"status", "moveIsActive", "getRobotPosition", "help", "bogus", "move 1 2",
                             "move nan 0 0", "config no_such_parameter 1", "moveToward 0 0"};
      const std::string too_long(400, 'x');  // > max_line_length: error reply, then the endpoint disconnects
      module::ControlClient c;
      bool connected = false;
      while (!traffic_stop.load()) {
        if (!connected) connected = c.connectUnix(cpath);
        if (connected) {
          std::string reply;
          const std::uint64_t pick = rng() % 40;
          if (pick == 0) {
            if (c.request(too_long, reply, kPatience) && reply == "error: line too long") ++traffic_lines;
            else ++traffic_failures;
            c.close();
            connected = false;
          } else if (c.request(lines[pick % (sizeof(lines) / sizeof(lines[0]))], reply, kPatience) &&
                     !reply.empty()) {
            ++traffic_lines;
          } else {
            ++traffic_failures;
            c.close();
            connected = false;
          }
        }
        std::this_thread::sleep_for(std::chrono::duration<double>(opt.control_traffic_period));
      }
    });
  }
  res.rss_start_kb = residentKb();
  // The real-time factor is the closed loop's (physics + module + socket) over the scenario's cycles; module
  // start, connection and warm-up are reported separately.
  res.setup_seconds = module::steadySeconds() - wall0;
  const double loop_wall0 = module::steadySeconds();
  const double loop_cpu0 = processCpuSeconds();

  std::vector<PendingPush> pushes;
  for (const PushSpec& p : s.pushes) pushes.push_back(PendingPush{p});
  std::vector<ScenarioEvent> events = s.events;
  std::stable_sort(events.begin(), events.end(),
                   [](const ScenarioEvent& a, const ScenarioEvent& b) { return a.time < b.time; });
  std::size_t next_event = 0;

  const int cycles = static_cast<int>(std::lround(s.seconds / T));
  if (opt.keep_trace) res.trace.reserve(static_cast<std::size_t>(cycles) + 1);
  Telemetry tel;
  std::uint64_t last_steps = tap->steps.load();
  double prev_tte = std::numeric_limits<double>::quiet_NaN();
  int last_single = -1;
  std::array<int, 2> airborne_cycles{0, 0};
  double last_exchange = -1.0;
  double fall_seen = -1.0;
  double next_progress = 0.1;
  bool in_delay = false;

  for (int k = 0; k < cycles; ++k) {
    // Scenario time of this frame: k·T exactly (the robot's clock sums physics steps and drifts by ulps).
    const double t = static_cast<double>(k) * T;
    // 1. Script: events due now are applied by the module in this cycle.
    while (next_event < events.size() && events[next_event].time <= t + 1e-9) driver.post(events[next_event++]);

    // 2. The packet of this frame and its answer.
    CycleOutcome out;
    if (server) out = exchangePacket();
    TraceRow row;
    row.time = t;
    if (mod) {
      const module::ModuleStatus st = syncStatus();
      row.module_state = static_cast<int>(st.state);
      const std::uint64_t n = tap->read(tel);
      row.telemetry = n != 0 && n != last_steps;
      last_steps = n;
    }
    row.command = server ? server->command().position : hold.position;

    // 3. Ground truth at the frame's time.
    const GroundTruth g = robot.truth();
    const Eigen::Matrix3d R = g.torso.linear();
    row.com = g.com;
    row.com_velocity = g.com_velocity;
    row.zmp = g.zmp;
    row.torso_roll = std::atan2(R(2, 1), R(2, 2));
    row.torso_pitch = std::asin(std::clamp(-R(2, 0), -1.0, 1.0));
    row.roll_rate = (R.transpose() * g.torso_angular_velocity).x();
    row.gyro_x = robot.sensors().gyroscope[0];
    row.sole_roll = g.sole_roll;
    row.foot_force = g.foot_force;
    row.fallen = g.fallen;

    // 4. Engine signals and the support exchange.
    bool exchange = false;
    if (row.telemetry) {
      row.support = static_cast<int>(tel.support);
      row.time_to_exchange = tel.time_to_exchange;
      row.com_cmd = Eigen::Vector2d(tel.com_x.x(), tel.com_y.x());
      row.zmp_ref = tel.zmp_reference;
      row.dt_s_min = tel.timing.dt_s_min;
      row.delay = tel.timing.delay;
      row.delay_reason = static_cast<int>(tel.timing.reason);
      row.step_stretch = tel.step_stretch;
      row.sole_angle = tel.estimate.sole_angle;
      row.avc_offset = tel.avc.offset;
      // A new step began: the time to the exchange jumps up (DESIGN.md step 3; walking only).
      exchange = std::isfinite(prev_tte) && tel.time_to_exchange < 1e3 && tel.time_to_exchange > prev_tte + 0.5 * T;
      prev_tte = tel.time_to_exchange;
      if (tel.support != Support::Double && !exchange) last_single = static_cast<int>(tel.support);
      if (row.delay > 0.0) {
        if (!in_delay) res.delays.push_back(DelayRecord{t, 0, delayReasonName(tel.timing.reason)});
        ++res.delays.back().cycles;
      }
      in_delay = row.delay > 0.0;
    } else if (!mod) {
      // No engine telemetry: the ground-truth touchdown of a foot that was in the air.
      for (int f = 0; f < 2; ++f) {
        if (g.foot_contact[f] && airborne_cycles[f] >= 3) exchange = true;
        airborne_cycles[f] = g.foot_contact[f] ? 0 : airborne_cycles[f] + 1;
      }
    }
    if (exchange) {
      row.exchange = true;
      res.exchanges.push_back(t);
      last_exchange = t;
    }

    // 5. Pushes that start within this period (SimRobot applies them at their exact start time).
    const double heading = yawOf(R);
    for (PendingPush& p : pushes) {
      if (p.scheduled) continue;
      if (p.spec.after_exchange && !p.triggered && exchange && t + 1e-9 >= p.spec.time) {
        p.triggered = true;
        p.start = t + p.spec.phase;
      }
      if (p.spec.after_exchange && !p.triggered) continue;
      double start = p.spec.after_exchange ? p.start : p.spec.time;
      if (start >= t + T - 1e-9) continue;
      start = std::max(start, t);
      double sign = 1.0;
      if (p.spec.direction == PushSpec::Direction::Support || p.spec.direction == PushSpec::Direction::Swing) {
        // The support foot: the engine's single support if it shows one, else the foot that touched down at
        // the last exchange (the step's support), else the more loaded foot.
        int support = row.support == 0 || row.support == 1 ? row.support : -1;
        if (support < 0 && last_single >= 0 && last_exchange >= 0.0) support = 1 - last_single;
        if (support < 0) support = g.foot_force[0] >= g.foot_force[1] ? 0 : 1;
        const double toward_support = support == 0 ? 1.0 : -1.0;
        sign = p.spec.direction == PushSpec::Direction::Support ? toward_support : -toward_support;
      }
      p.scheduled = true;
      p.start = start;
      p.force = sign * p.spec.impulse / p.spec.duration;
      const bool sagittal = p.spec.direction == PushSpec::Direction::Forward;
      const Eigen::Vector3d f = sagittal ? Eigen::Vector3d(std::cos(heading) * p.force, std::sin(heading) * p.force, 0.0)
                                         : Eigen::Vector3d(-std::sin(heading) * p.force, std::cos(heading) * p.force, 0.0);
      robot.push(f, p.spec.height, t0 + start, p.spec.duration);
      res.pushes.push_back(PushRecord{start, sign * p.spec.impulse, p.force, p.spec.duration, p.spec.height,
                                      directionName(p.spec.direction)});
    }
    for (const PendingPush& p : pushes)
      if (p.scheduled && p.spec.direction != PushSpec::Direction::Forward && t + 1e-9 >= p.start &&
          t + 1e-9 < p.start + p.spec.duration)
        row.push_force += p.force;

    if (opt.on_row) opt.on_row(row);
    if (opt.keep_trace) res.trace.push_back(row);

    // 6. Physics of this period.
    if (server) server->advance();
    else robot.stepControlPeriod();
    if (opt.max_realtime_factor > 0.0) {
      const double due = loop_wall0 + static_cast<double>(k + 1) * T / opt.max_realtime_factor;
      const double wait = due - module::steadySeconds();
      if (wait > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
    }

    if (g.fallen && fall_seen < 0.0) {
      fall_seen = t;
      res.fell = true;
      res.fall_time = t;
    }
    if (fall_seen >= 0.0 && t - fall_seen >= s.stop_after_fall) break;
    if (opt.progress && t >= next_progress) {
      opt.progress(t, s.seconds);
      next_progress += 0.1;
    }
  }
  res.sim_seconds = robot.time() - t0;
  res.wall_seconds = module::steadySeconds() - loop_wall0;
  res.cpu_seconds = processCpuSeconds() - loop_cpu0;
  if (server) {
    res.cycles = server->cycles();
    res.missed_answers = server->missedAnswers();
    res.bad_answers = server->badAnswers();
    for (std::size_t i = 0; i < kFaultKindCount; ++i) res.faults[i] = server->faultCount(static_cast<FaultKind>(i));
    res.well_formed_sent = server->wellFormedSent();
    res.answers = server->answers();
    res.stale_answers = server->staleAnswers();
    res.accepts = server->accepts();
  } else {
    res.cycles = opt.keep_trace ? res.trace.size() : static_cast<std::uint64_t>(std::lround(res.sim_seconds / T));
  }
  res.rss_end_kb = residentKb();
  if (traffic.joinable()) {
    traffic_stop = true;
    traffic.join();
    res.control_lines = traffic_lines.load();
    res.control_failures = traffic_failures.load();
  }
  if (endpoint) endpoint->stop();
  if (mod) {
    const module::ModuleStatus st = syncStatus();
    res.module_status = st;
    res.module_cycles = st.cycles;
    res.module_watchdog = st.missed_deadlines;
    res.final_state = module::moduleStateName(st.state);
    mod->stop();  // flushes the log
    if (!opt.log_path.empty()) {
      std::ifstream f(opt.log_path, std::ios::binary);
      module::CycleLogReader reader(f);
      auto rec = std::make_unique<module::CycleLogRecord>();
      res.log_records = 0;
      while (reader.next(*rec) == module::LogReadStatus::Record) ++res.log_records;
    }
  }
  if (opt.progress) opt.progress(res.sim_seconds, s.seconds);
  return res;
}

// ============================================================================ outputs

namespace {

void num(std::ostream& o, double v) {
  if (!std::isfinite(v)) {
    o << "nan";
    return;
  }
  char b[32];
  std::snprintf(b, sizeof(b), "%.9g", v);
  o << b;
}

std::string jsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof(b), "%.9g", v);
  return b;
}

std::string jsonString(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\', o += c;
    else if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof(b), "\\u%04x", c);
      o += b;
    } else o += c;
  }
  return o + "\"";
}

}  // namespace

void writeTraceCsv(const RunResult& r, std::ostream& o) {
  o << "time,com_x,com_y,com_z,com_vy,zmp_x,zmp_y,com_cmd_x,com_cmd_y,zmp_ref_x,zmp_ref_y,torso_roll,torso_pitch,"
       "roll_rate,gyro_x,sole_roll_l,sole_roll_r,force_l,force_r,support,time_to_exchange,dt_s_min,delay,"
       "delay_reason,step_stretch,sole_angle,avc_offset,exchange,push_force,module_state,telemetry,fallen";
  for (std::size_t j = 0; j < kJointCount; ++j) o << ",q_" << jointName(static_cast<Joint>(j));
  o << '\n';
  for (const TraceRow& w : r.trace) {
    const double vals[] = {w.time, w.com.x(), w.com.y(), w.com.z(), w.com_velocity.y(), w.zmp.x(), w.zmp.y(),
                           w.com_cmd.x(), w.com_cmd.y(), w.zmp_ref.x(), w.zmp_ref.y(), w.torso_roll, w.torso_pitch,
                           w.roll_rate, w.gyro_x, w.sole_roll[0], w.sole_roll[1], w.foot_force[0], w.foot_force[1]};
    bool first = true;
    for (double v : vals) {
      if (!first) o << ',';
      first = false;
      num(o, v);
    }
    o << ',' << w.support << ',';
    num(o, w.time_to_exchange < 1e3 ? w.time_to_exchange : std::numeric_limits<double>::quiet_NaN());
    o << ',';
    num(o, w.dt_s_min < 1e3 ? w.dt_s_min : std::numeric_limits<double>::quiet_NaN());
    o << ',';
    num(o, w.delay);
    o << ',' << w.delay_reason << ',';
    num(o, w.step_stretch);
    o << ',';
    num(o, w.sole_angle);
    o << ',';
    num(o, w.avc_offset);
    o << ',' << (w.exchange ? 1 : 0) << ',';
    num(o, w.push_force);
    o << ',' << w.module_state << ',' << (w.telemetry ? 1 : 0) << ',' << (w.fallen ? 1 : 0);
    for (double q : w.command) {
      o << ',';
      num(o, q);
    }
    o << '\n';
  }
}

void writeMetricsJson(const RunResult& r, std::ostream& o) {
  const Scenario& s = r.scenario;
  // Scenario metrics from the trace.
  double max_com_y = 0.0, max_roll_rate = 0.0, max_tilt = 0.0;
  std::array<double, 2> max_sole_roll{0.0, 0.0};
  for (const TraceRow& w : r.trace) {
    max_com_y = std::max(max_com_y, std::fabs(w.com.y()));
    max_roll_rate = std::max(max_roll_rate, std::fabs(w.roll_rate));
    max_tilt = std::max(max_tilt, std::fabs(w.torso_roll));
    for (int f = 0; f < 2; ++f) max_sole_roll[f] = std::max(max_sole_roll[f], std::fabs(w.sole_roll[f]));
  }
  // Lateral CoM amplitude (half peak-to-peak) over the second before the first push (or the last second).
  const double t_ref = r.pushes.empty() ? (r.trace.empty() ? 0.0 : r.trace.back().time) : r.pushes.front().time;
  double lo = 1e9, hi = -1e9;
  for (const TraceRow& w : r.trace)
    if (w.time >= t_ref - 1.0 && w.time < t_ref) lo = std::min(lo, w.com.y()), hi = std::max(hi, w.com.y());
  const double amplitude = hi >= lo ? 0.5 * (hi - lo) : std::numeric_limits<double>::quiet_NaN();
  double mean_step = std::numeric_limits<double>::quiet_NaN();
  if (r.exchanges.size() >= 2)
    mean_step = (r.exchanges.back() - r.exchanges.front()) / static_cast<double>(r.exchanges.size() - 1);

  o << "{\n";
  o << "  \"scenario\": " << jsonString(s.name) << ",\n";
  o << "  \"description\": " << jsonString(s.description) << ",\n";
  o << "  \"configuration\": " << jsonString(balanceModeName(s.balance)) << ",\n";
  o << "  \"controller\": " << jsonString(s.controller == Scenario::Controller::Module ? "module" : "fixed") << ",\n";
  o << "  \"fell\": " << (r.fell ? "true" : "false") << ",\n";
  o << "  \"fall_time_s\": " << (r.fell ? jsonNumber(r.fall_time) : "null") << ",\n";
  o << "  \"sim_seconds\": " << jsonNumber(r.sim_seconds) << ",\n";
  o << "  \"wall_seconds\": " << jsonNumber(r.wall_seconds) << ",\n";
  o << "  \"cpu_seconds\": " << jsonNumber(r.cpu_seconds) << ",\n";
  o << "  \"setup_seconds\": " << jsonNumber(r.setup_seconds) << ",\n";
  o << "  \"realtime_factor\": " << jsonNumber(r.realtimeFactor()) << ",\n";
  o << "  \"cpu_realtime_factor\": " << jsonNumber(r.cpu_seconds > 0.0 ? r.sim_seconds / r.cpu_seconds : 0.0)
    << ",\n";
  o << "  \"missed_answers\": " << r.missed_answers << ",\n";
  o << "  \"bad_answers\": " << r.bad_answers << ",\n";
  o << "  \"cycles\": " << r.cycles << ",\n";
  o << "  \"module_cycles\": " << r.module_cycles << ",\n";
  o << "  \"module_watchdog_holds\": " << r.module_watchdog << ",\n";
  o << "  \"module_final_state\": " << jsonString(r.final_state) << ",\n";
  // Fault injection and robustness (issue 7): what the device injected, what the module counted.
  o << "  \"faults\": {";
  for (std::size_t i = 0; i < kFaultKindCount; ++i)
    o << (i ? ", " : "") << jsonString(faultKindName(static_cast<FaultKind>(i))) << ": " << r.faults[i];
  o << "},\n";
  o << "  \"well_formed_sent\": " << r.well_formed_sent << ",\n";
  o << "  \"answers\": " << r.answers << ",\n";
  o << "  \"stale_answers\": " << r.stale_answers << ",\n";
  o << "  \"accepts\": " << r.accepts << ",\n";
  o << "  \"module_status\": " << module::statusJson(r.module_status) << ",\n";
  o << "  \"log_records\": " << r.log_records << ",\n";
  o << "  \"control_lines\": " << r.control_lines << ",\n";
  o << "  \"control_failures\": " << r.control_failures << ",\n";
  o << "  \"rss_start_kb\": " << r.rss_start_kb << ",\n";
  o << "  \"rss_end_kb\": " << r.rss_end_kb << ",\n";
  o << "  \"lock_step\": " << (r.lock_step ? "true" : "false") << ",\n";
  o << "  \"physics_dt\": " << jsonNumber(r.physics_dt) << ",\n";
  o << "  \"period\": " << jsonNumber(r.period) << ",\n";
  o << "  \"seed\": " << r.seed << ",\n";
  o << "  \"initial_roll_rad\": " << jsonNumber(s.initial_roll) << ",\n";
  o << "  \"push_impulse_ns\": " << jsonNumber(r.pushes.empty() ? 0.0 : r.pushes.front().impulse) << ",\n";
  o << "  \"pushes\": [";
  for (std::size_t i = 0; i < r.pushes.size(); ++i) {
    const PushRecord& p = r.pushes[i];
    o << (i ? ", " : "") << "{\"time_s\": " << jsonNumber(p.time) << ", \"impulse_ns\": " << jsonNumber(p.impulse)
      << ", \"force_n\": " << jsonNumber(p.force) << ", \"duration_s\": " << jsonNumber(p.duration)
      << ", \"height_m\": " << jsonNumber(p.height) << ", \"direction\": " << jsonString(p.direction) << "}";
  }
  o << "],\n";
  o << "  \"delays\": [";
  for (std::size_t i = 0; i < r.delays.size(); ++i) {
    const DelayRecord& d = r.delays[i];
    o << (i ? ", " : "") << "{\"time_s\": " << jsonNumber(d.time) << ", \"cycles\": " << d.cycles
      << ", \"reason\": " << jsonString(d.reason) << "}";
  }
  o << "],\n";
  o << "  \"support_exchanges\": " << r.exchanges.size() << ",\n";
  o << "  \"mean_step_duration_s\": " << jsonNumber(mean_step) << ",\n";
  o << "  \"com_lateral_amplitude_before_push_m\": " << jsonNumber(amplitude) << ",\n";
  o << "  \"max_abs_com_y_m\": " << jsonNumber(max_com_y) << ",\n";
  o << "  \"max_abs_roll_rate_rad_s\": " << jsonNumber(max_roll_rate) << ",\n";
  o << "  \"max_abs_torso_roll_rad\": " << jsonNumber(max_tilt) << ",\n";
  o << "  \"max_abs_sole_roll_rad\": [" << jsonNumber(max_sole_roll[0]) << ", " << jsonNumber(max_sole_roll[1])
    << "]\n";
  o << "}\n";
}

std::string summaryLine(const RunResult& r) {
  char b[512];
  std::snprintf(b, sizeof(b),
                "naowalk-sim: %s [%s%s] %.2f s simulated in %.2f s (%.1fx real time), %s%s, %llu cycles, "
                "%llu missed answers, %zu push(es), %zu exchanges",
                r.scenario.name.c_str(), balanceModeName(r.scenario.balance),
                r.scenario.controller == Scenario::Controller::Fixed ? ", fixed pose" : "", r.sim_seconds,
                r.wall_seconds, r.realtimeFactor(), r.fell ? "FELL at " : "stayed up",
                r.fell ? (jsonNumber(r.fall_time) + " s").c_str() : "", static_cast<unsigned long long>(r.cycles),
                static_cast<unsigned long long>(r.missed_answers), r.pushes.size(), r.exchanges.size());
  return b;
}

}  // namespace naowalk::sim
