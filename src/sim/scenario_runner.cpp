// The scenario runner of naowalk-sim (naowalk/sim/scenario.hpp): the simulated Nao behind the LoLA socket,
// the real locomotion module (in process or external), the script, the pushes and the trace of every cycle.
#include "naowalk/sim/scenario.hpp"

#include "naowalk/module/control_endpoint.hpp"
#include "naowalk/module/cycle_log.hpp"
#include "naowalk/module/locomotion_module.hpp"
#include "naowalk/sim/sim_robot.hpp"

#include "scenario_detail.hpp"
#include "telemetry_tap.hpp"
#include "torso_track.hpp"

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
#include <stdexcept>
#include <thread>

namespace naowalk::sim {

using detail::checkScenario;
using detail::directionName;
using module::LocomotionModule;
using module::ModuleState;

namespace {

/// Along the heading (forward / backward), not across it.
bool isSagittal(PushSpec::Direction d) {
  return d == PushSpec::Direction::Forward || d == PushSpec::Direction::Backward;
}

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

bool isWalkRequest(ScenarioEvent::Action a) {
  using A = ScenarioEvent::Action;
  return a == A::WalkOnSpot || a == A::Move || a == A::MoveToward || a == A::Stop;
}

/// getRobotPosition through an external module's control socket ("X Y THETA").
bool readRemoteOdometry(module::ControlClient& c, Pose2& out) {
  std::string reply;
  return c.request("getRobotPosition", reply, 5.0) &&
         std::sscanf(reply.c_str(), "%lf %lf %lf", &out.x, &out.y, &out.theta) == 3;
}

struct PendingPush {
  PushSpec spec;
  bool triggered = false;  // after_exchange: the triggering exchange happened, `start` is set
  bool scheduled = false;  // handed to the SimRobot
  double start = 0.0;      // scenario time
  double force = 0.0;  // signed lateral force, + toward the robot's left
  Eigen::Vector3d force_world = Eigen::Vector3d::Zero();  // N, as handed to the SimRobot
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
  // Settled once, in the engine's standing pose (not first in the default pose and then again).
  SimRobot robot(opt.sim, opt.model_path.empty() ? SimRobot::defaultModelPath() : opt.model_path, pose);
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
  // Every answer the device received is one module cycle: a duplicated packet is two cycles of one exchange
  // (counting exchanges alone let the final status miss the last cycle under load: log 475, status 474 cycles).
  auto syncStatus = [&]() -> module::ModuleStatus {
    module::ModuleStatus st = mod->status();
    if (!opt.lock_step) return st;
    const std::uint64_t cycles = std::max(sent, server->answers() + server->staleAnswers());
    const double until = module::steadySeconds() + kPatience;
    while (st.cycles < cycles && module::steadySeconds() < until) {
      std::this_thread::yield();
      st = mod->status();
    }
    return st;
  };
  // The module's odometry: what getRobotPosition answers after the cycle answered last.
  auto readOdometry = [&](Pose2& out) {
    if (mod) {
      out = syncStatus().odometry;
      return true;
    }
    return driver.control && readRemoteOdometry(*driver.control, out);
  };
  // One line per change of the device's client, so a lost module is not only a silent stretch of missed answers.
  std::uint64_t seen_disconnects = 0, seen_reconnects = 0;
  auto reportClient = [&](double t) {
    if (!server) return;
    char when[48];
    if (std::isfinite(t)) std::snprintf(when, sizeof(when), "at t = %.3f s", t);
    else std::snprintf(when, sizeof(when), "during the warm-up");
    const auto answered = static_cast<unsigned long long>(server->answeredCycles());
    char line[160];
    // A reconnect is accepted at the start of an exchange, a loss happens later in one: report in that order.
    for (; seen_reconnects < server->reconnects(); ++seen_reconnects) {
      std::snprintf(line, sizeof(line), "device client reconnected %s, %llu cycles answered so far", when, answered);
      if (opt.device_messages) opt.device_messages(line);
    }
    for (; seen_disconnects < server->disconnects(); ++seen_disconnects) {
      std::snprintf(line, sizeof(line), "device client disconnected %s, %llu cycles answered so far", when, answered);
      if (opt.device_messages) opt.device_messages(line);
    }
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
      reportClient(std::numeric_limits<double>::quiet_NaN());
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
  res.has_odometry = readOdometry(res.odometry_start);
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
  TorsoTrack torso;  // started at the first frame (t = 0)

  for (int k = 0; k < cycles; ++k) {
    // Scenario time of this frame: k·T exactly (the robot's clock sums physics steps and drifts by ulps).
    const double t = static_cast<double>(k) * T;
    // 1. Script: events due now are applied by the module in this cycle.
    while (next_event < events.size() && events[next_event].time <= t + 1e-9) {
      const ScenarioEvent& e = events[next_event++];
      driver.post(e);
      if (isWalkRequest(e.action)) ++res.requests;
    }

    // 2. The packet of this frame and its answer.
    CycleOutcome out;
    if (server) out = exchangePacket();
    reportClient(t);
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
    row.torso = torso.update(g.torso);
    res.torso_end = row.torso;
    row.roll_rate = (R.transpose() * g.torso_angular_velocity).x();
    row.gyro_x = robot.sensors().gyroscope[0];
    row.sole_roll = g.sole_roll;
    row.sole_clearance = g.sole_clearance;
    for (int f = 0; f < 2; ++f) {
      row.sole_xy[f] = g.sole[f].translation().head<2>();
      // Unwrapped with the torso's: the sole's yaw relative to the torso stays within ±π.
      row.sole_yaw[f] = row.torso.theta + TorsoTrack::relativeHeading(g.sole[f], g.torso);
    }
    row.feet = torso.feet(g.torso, g.sole, &row.feet_spread);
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
      row.com_measured = tel.estimate.com_odometry;
      row.com_measured_vy = tel.estimate.com_velocity.y();
      row.sagittal_ankle = tel.sagittal.ankle;
      row.location_error = tel.location.error;
      row.location_correction = tel.location.correction;
      row.torso_yaw_cmd = tel.torso.theta;
      row.swing_height_measured = tel.swing_height_measured;
      row.lift_extra = tel.lift_extra;
      res.applied_request = tel.request_applied;
      row.play_error = tel.play.error;
      row.joints_worn = tel.play.worn;
      // A new step began: the time to the exchange jumps up (src/design.md step 3; walking only).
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
      } else if (p.spec.direction == PushSpec::Direction::Backward) {
        sign = -1.0;
      }
      p.scheduled = true;
      p.start = start;
      p.force = sign * p.spec.impulse / p.spec.duration;
      const bool sagittal = isSagittal(p.spec.direction);
      const Eigen::Vector3d f = sagittal ? Eigen::Vector3d(std::cos(heading) * p.force, std::sin(heading) * p.force, 0.0)
                                         : Eigen::Vector3d(-std::sin(heading) * p.force, std::cos(heading) * p.force, 0.0);
      p.force_world = f;
      robot.push(f, p.spec.height, t0 + start, p.spec.duration);
      res.pushes.push_back(PushRecord{start, sign * p.spec.impulse, p.force, p.spec.duration, p.spec.height,
                                      directionName(p.spec.direction)});
    }
    for (const PendingPush& p : pushes)
      if (p.scheduled && !isSagittal(p.spec.direction) && t + 1e-9 >= p.start &&
          t + 1e-9 < p.start + p.spec.duration)
        row.push_force += p.force;

    if (opt.on_row) opt.on_row(row);
    if (opt.observer) {
      CycleObservation ob;
      ob.robot = &robot;
      ob.row = &row;
      for (const PendingPush& p : pushes)
        if (p.scheduled && t + 1e-9 >= p.start && t + 1e-9 < p.start + p.spec.duration) {
          ob.push_force += p.force_world;
          ob.push_height = p.spec.height;
        }
      opt.observer(ob);
    }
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
    res.client_disconnects = server->disconnects();
    res.client_reconnects = server->reconnects();
    res.answer_gaps = server->answerGaps();
    res.longest_answer_gap = server->longestAnswerGap();
  } else {
    res.cycles = opt.keep_trace ? res.trace.size() : static_cast<std::uint64_t>(std::lround(res.sim_seconds / T));
  }
  res.rss_end_kb = residentKb();
  const std::size_t records = res.trace.size() * sizeof(TraceRow) + res.exchanges.size() * sizeof(double) +
                              res.delays.size() * sizeof(DelayRecord) + res.pushes.size() * sizeof(PushRecord);
  res.records_kb = static_cast<long>(records / 1024);
  res.has_odometry = readOdometry(res.odometry_end) && res.has_odometry;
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

}  // namespace naowalk::sim
