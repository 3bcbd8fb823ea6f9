// naowalk-replay — serve a recorded cycle log to a running naowalk-module and check its answers; or record
// the golden logs.
//
//   naowalk-replay LOG --device PATH [--control PATH | --control-port N] [--rate recorded|fast] [--tolerance X]
//       Listens on PATH as the device (start naowalk-module --device PATH --config <the log's config> after it,
//       or before: the module reconnects), feeds the logged sensor packets, re-issues the logged API calls
//       through the control endpoint, compares every answer with the recorded command. Prints a summary;
//       exit status 0 only if every answer matched within the tolerance and none was missed.
//   naowalk-replay LOG --print-config
//       The configuration to replay the log with (INI, for naowalk-module --config): the one it was recorded
//       with, the watchdog deadline at its maximum (module::replayConfig says why).
//   naowalk-replay --record OUT --scenario walk|push [--config FILE]
//       Record a golden log: an in-process module (config FILE or defaults, ramp_time 0.5 s) against an
//       in-process perfect-servo device paced at the engine's cycle_time, driven by a fixed script.
//       tools/regenerate-golden-logs.sh runs this.
#include "naowalk/module/config.hpp"
#include "naowalk/module/control_endpoint.hpp"
#include "naowalk/module/cycle_log.hpp"
#include "naowalk/module/device_link.hpp"
#include "naowalk/module/locomotion_module.hpp"
#include "naowalk/module/lola.hpp"

#include <boost/program_options.hpp>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>

namespace po = boost::program_options;
using namespace naowalk;
using namespace naowalk::module;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// The scripted scenarios of the golden logs. Everything is a function of the cycle index, so a
/// regeneration on the same build reproduces the same bytes (apart from the header's start time).
struct Scenario {
  int cycles = 0;
  void (*script)(LocomotionModule& m, int k) = nullptr;
  bool push = false;  // lateral disturbance in the IMU signals
};

void walkScript(LocomotionModule& m, int k) {
  if (k == 60) m.moveToward(0.6, 0.0, 0.0);
  if (k == 140) m.moveToward(0.3, 0.4, 0.3);
  if (k == 210) m.stopMove();
}

void pushScript(LocomotionModule& m, int k) {
  if (k == 0) m.setBalanceMode(BalanceMode::Both);
  if (k == 60) m.walkOnSpot();
  if (k == 200) m.stopMove();
}

bool scenarioByName(const std::string& name, Scenario& s) {
  // ~2.9 kB per record (raw packet, frame, command, telemetry): ≤ 300 records keeps a log < 1 MB.
  if (name == "walk") s = {280, walkScript, false};
  else if (name == "push") s = {260, pushScript, true};
  else return false;
  return true;
}

int record(const std::string& out, const std::string& scenario_name, ModuleConfig cfg) {
  Scenario sc;
  if (!scenarioByName(scenario_name, sc)) {
    std::fprintf(stderr, "naowalk-replay: unknown scenario '%s' (walk, push)\n", scenario_name.c_str());
    return 2;
  }
  const std::string path = "/tmp/naowalk-record-" + std::to_string(::getpid()) + ".sock";
  DeviceServer server(path);
  LocomotionModule m(cfg.module, cfg.engine);
  m.setMessageSink([](const std::string&) {});
  m.openLog(out);
  m.start(path);
  if (!server.accept(5.0)) {
    std::fprintf(stderr, "naowalk-replay: the module did not connect\n");
    return 1;
  }
  LolaSensorPacket sensors;
  sensors.fsr.fill(0.625f);  // 5 kg over 8 sensors
  LolaActuatorPacket act;
  std::uint8_t in[kMaxPacketSize];
  int answered = 0;
  const double t0 = steadySeconds();
  for (int k = 0; k < sc.cycles; ++k) {
    // Paced like a device at the engine's period, so the log's receive times (and --rate recorded) are real.
    const double due = t0 + k * cfg.engine.cycle_time - steadySeconds();
    if (due > 0.0) std::this_thread::sleep_for(std::chrono::duration<double>(due));
    sc.script(m, k);  // in the mailbox before packet k is sent → applied in cycle k
    if (sc.push) {
      // A lateral push: the torso rolls out by up to 0.08 rad and back over 0.3 s (cycles 110..140).
      const double i = k - 110.0;
      const double roll = (i >= 0.0 && i <= 30.0) ? 0.08 * std::sin(kPi * i / 30.0) : 0.0;
      const double rate = (i >= 0.0 && i <= 30.0) ? 0.08 * kPi / (30.0 * cfg.engine.cycle_time) *
                                                        std::cos(kPi * i / 30.0)
                                                  : 0.0;
      sensors.angles[0] = static_cast<float>(roll);
      sensors.gyroscope[0] = static_cast<float>(rate);
      // Raw LoLA accelerometer = the gravity direction in the torso frame (src/sim/model/README.md §4).
      sensors.accelerometer = {0.0f, static_cast<float>(-kGravity * std::sin(roll)),
                               static_cast<float>(-kGravity * std::cos(roll))};
    }
    const std::size_t n = encodeSensorPacket(sensors, in, sizeof(in));
    if (!server.send(in, n)) break;
    const std::uint8_t* a = nullptr;
    std::size_t na = 0;
    if (server.receive(1.0, a, na) != ReceiveStatus::Packet) continue;
    ++answered;
    if (decodeActuatorPacket(a, na, act) == DecodeError::None) {  // a perfect servo, one cycle late
      sensors.position = act.position;
      sensors.stiffness = act.stiffness;
    }
  }
  const ModuleStatus s = m.status();
  m.stop();
  std::printf("recorded %s: scenario %s, %d cycles answered, final state %s, odometry %.3f %.3f %.3f, "
              "missed deadlines %llu\n",
              out.c_str(), scenario_name.c_str(), answered, moduleStateName(s.state), s.odometry.x, s.odometry.y,
              s.odometry.theta, static_cast<unsigned long long>(s.missed_deadlines));
  return answered == sc.cycles && s.missed_deadlines == 0 ? 0 : 1;
}

void printSummary(const ReplayResult& r, double tolerance) {
  std::printf("replay: %llu records, %llu answers compared, %llu mismatched (tolerance %g), %llu missed answers, "
              "%llu undecodable, %llu skipped, %llu API calls re-issued\n",
              static_cast<unsigned long long>(r.records), static_cast<unsigned long long>(r.compared),
              static_cast<unsigned long long>(r.mismatched), tolerance,
              static_cast<unsigned long long>(r.missed_answers), static_cast<unsigned long long>(r.bad_answers),
              static_cast<unsigned long long>(r.skipped), static_cast<unsigned long long>(r.events));
  if (r.mismatched > 0)
    std::printf("first mismatch at log cycle %llu\n", static_cast<unsigned long long>(r.first_mismatch));
  std::printf("max deviation per joint (position rad / stiffness):\n");
  for (std::size_t j = 0; j < kJointCount; ++j)
    std::printf("  %-15s %.3g / %.3g\n", jointName(static_cast<Joint>(j)), r.max_position_deviation[j],
                r.max_stiffness_deviation[j]);
  if (!r.error.empty()) std::printf("stopped early: %s\n", r.error.c_str());
  std::printf("%s\n", r.passed() ? "PASS" : "FAIL");
}

}  // namespace

int main(int argc, char** argv) {
  po::options_description opts("naowalk-replay options");
  opts.add_options()
      ("help,h", "show this help")
      ("log", po::value<std::string>(), "the cycle log to replay (also the first positional argument)")
      ("device", po::value<std::string>(), "listen as the device on this UNIX socket path")
      ("control", po::value<std::string>(), "the module's control endpoint (UNIX socket path)")
      ("control-port", po::value<int>(), "the module's control endpoint (TCP port on 127.0.0.1)")
      ("rate", po::value<std::string>()->default_value("fast"), "recorded | fast (as fast as the module answers)")
      ("tolerance", po::value<double>()->default_value(1e-5), "largest accepted deviation per joint")
      ("timeout", po::value<double>()->default_value(1.0), "seconds to wait for each answer")
      ("print-config", "print the configuration to replay the log with (INI) and exit: the recorded one, the "
                       "watchdog deadline at its maximum")
      ("record", po::value<std::string>(), "record a golden log to this file (with --scenario)")
      ("scenario", po::value<std::string>(), "walk | push (for --record)")
      ("config", po::value<std::string>(), "module configuration for --record (INI)");
  po::positional_options_description pos;
  pos.add("log", 1);
  po::variables_map vm;
  try {
    po::store(po::command_line_parser(argc, argv).options(opts).positional(pos).run(), vm);
    po::notify(vm);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "naowalk-replay: %s\n(try --help)\n", e.what());
    return 2;
  }
  if (vm.count("help")) {
    std::cout << "naowalk-replay LOG --device PATH [--control PATH | --control-port N] [--rate recorded|fast]\n"
              << "naowalk-replay LOG --print-config\n"
              << "naowalk-replay --record OUT --scenario walk|push [--config FILE]\n\n"
              << opts;
    return 0;
  }
  ::signal(SIGPIPE, SIG_IGN);
  try {
    if (vm.count("record")) {
      if (!vm.count("scenario")) {
        std::fprintf(stderr, "naowalk-replay: --record needs --scenario walk|push\n");
        return 2;
      }
      ModuleConfig cfg;
      cfg.module.ramp_time = 0.5;  // the golden logs stay < 1 MB: a shorter ramp leaves more cycles to walk
      if (vm.count("config")) applyConfigText([&] {
          std::ifstream f(vm["config"].as<std::string>());
          if (!f) throw std::runtime_error("cannot read " + vm["config"].as<std::string>());
          return std::string(std::istreambuf_iterator<char>(f), {});
        }(), cfg, vm["config"].as<std::string>());
      return record(vm["record"].as<std::string>(), vm["scenario"].as<std::string>(), cfg);
    }
    if (!vm.count("log")) {
      std::fprintf(stderr, "naowalk-replay: no log given (try --help)\n");
      return 2;
    }
    const std::string log = vm["log"].as<std::string>();
    if (vm.count("print-config")) {
      std::cout << "; the configuration " << log << " was recorded with; answer_deadline at its maximum for a\n"
                   "; replay (a watchdog hold on a slow or loaded machine must not stand in for an answer)\n"
                << configToIni(replayConfig(log));
      return 0;
    }
    if (!vm.count("device")) {
      std::fprintf(stderr, "naowalk-replay: --device PATH is required\n");
      return 2;
    }
    const std::string rate = vm["rate"].as<std::string>();
    if (rate != "recorded" && rate != "fast") {
      std::fprintf(stderr, "naowalk-replay: --rate must be recorded or fast\n");
      return 2;
    }
    ReplayOptions o;
    o.recorded_rate = rate == "recorded";
    o.tolerance = vm["tolerance"].as<double>();
    o.answer_timeout = vm["timeout"].as<double>();
    DeviceServer server(vm["device"].as<std::string>());
    std::fprintf(stderr, "naowalk-replay: serving %s on %s; start naowalk-module --device %s\n", log.c_str(),
                 server.path().c_str(), server.path().c_str());
    ControlClient control;
    bool control_connected = false;
    const bool have_control = vm.count("control") || vm.count("control-port");
    if (have_control) {
      o.control = [&](const std::string& line) {
        for (int attempt = 0; !control_connected && attempt < 50; ++attempt) {
          control_connected = vm.count("control") ? control.connectUnix(vm["control"].as<std::string>())
                                                  : control.connectTcp(static_cast<std::uint16_t>(
                                                        vm["control-port"].as<int>()));
          if (!control_connected) usleep(100000);
        }
        std::string reply;
        return control_connected && control.request(line, reply) && reply.rfind("ok", 0) == 0;
      };
    }
    const ReplayResult r = replayLog(log, server, o);
    printSummary(r, o.tolerance);
    return r.passed() ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "naowalk-replay: %s\n", e.what());
    return 2;
  }
}
