// naowalk-module — the robot-side locomotion process: connects to the LoLA device socket, answers every
// sensor packet with one actuator packet from the WalkingEngine, serves the control endpoint, logs cycles.
//
//   naowalk-module [--device PATH] [--control PATH | --control-port N] [--config FILE] [--log FILE]
//   naowalk-module --print-config [--config FILE]      the full configuration as INI (every key documented)
//   naowalk-module --bench N [--config FILE]           latency benchmark against an in-process device server
//
// Runs until SIGINT/SIGTERM. Messages (connects, device loss, period mismatch) go to stderr.
#include "allocation_counter.hpp"  // counts heap allocations for --bench (this binary only)

#include "naowalk/module/config.hpp"
#include "naowalk/module/control_endpoint.hpp"
#include "naowalk/module/device_link.hpp"
#include "naowalk/module/locomotion_module.hpp"
#include "naowalk/module/lola.hpp"

#include <boost/program_options.hpp>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <thread>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <numeric>
#include <string>
#include <vector>

namespace po = boost::program_options;
using namespace naowalk;
using namespace naowalk::module;

namespace {

double percentileOfHistogram(const std::vector<std::uint64_t>& h, double q) {
  const std::uint64_t total = std::accumulate(h.begin(), h.end(), std::uint64_t{0});
  if (total == 0) return 0.0;
  const auto target = static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(total)));
  std::uint64_t seen = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    seen += h[i];
    if (seen >= target) return static_cast<double>(i) + 1.0;  // upper edge of the 1 µs bin
  }
  return static_cast<double>(h.size());
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(q * double(v.size()))) - 1);
  return v[i];
}

/// Sensor packet received → actuator packet sent, over the UNIX socket, the real engine walking on the spot.
int bench(const ModuleConfig& cfg, long cycles) {
  const std::string path = "/tmp/naowalk-bench-" + std::to_string(::getpid()) + ".sock";
  DeviceServer server(path);
  LocomotionModule m(cfg.module, cfg.engine);
  m.setMessageSink([](const std::string&) {});
  m.start(path);
  if (!server.accept(5.0)) {
    std::fprintf(stderr, "bench: the module did not connect\n");
    return 1;
  }
  LolaSensorPacket sensors;
  LolaActuatorPacket act;
  std::uint8_t in[kMaxPacketSize];
  std::vector<double> rtt(static_cast<std::size_t>(cycles));
  long missing = 0;
  auto run = [&](long n, bool record, bool walk_at_start) {
    for (long i = 0; i < n; ++i) {
      if (walk_at_start && i == 0) m.walkOnSpot();
      const std::size_t k = encodeSensorPacket(sensors, in, sizeof(in));
      const double t0 = steadySeconds();
      server.send(in, k);
      const std::uint8_t* a = nullptr;
      std::size_t na = 0;
      if (server.receive(1.0, a, na) != ReceiveStatus::Packet) {
        ++missing;
        continue;
      }
      const double t1 = steadySeconds();
      if (record) rtt[static_cast<std::size_t>(i)] = t1 - t0;
      // A perfect servo: the next packet measures what was commanded.
      if (decodeActuatorPacket(a, na, act) == DecodeError::None) {
        sensors.position = act.position;
        sensors.stiffness = act.stiffness;
      }
    }
  };
  const long ramp = static_cast<long>(std::ceil(cfg.module.ramp_time / cfg.engine.cycle_time)) + 10;
  run(ramp, false, false);
  run(200, false, true);  // into the walk on the spot
  // Lock-step "as fast as answered" is far from the engine's period, so the service thread reports a period
  // mismatch (one message, which allocates): let that happen before the measured window.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::vector<std::uint64_t> h0 = m.latencyHistogramUs();
  const ModuleStatus s0 = m.status();
  AllocationCounter::reset();
  run(cycles, true, false);
  const long allocations = AllocationCounter::count();
  const ModuleStatus s1 = m.status();
  std::vector<std::uint64_t> h = m.latencyHistogramUs();
  for (std::size_t i = 0; i < h.size(); ++i) h[i] -= h0[i];
  m.stop();
  for (double& v : rtt) v *= 1e6;
  std::printf("naowalk-module --bench: %ld cycles, state %s, engine walking on the spot, lock-step as fast as answered\n",
              cycles, moduleStateName(s1.state));
  std::printf("  module: packet received -> answer written  p50 %.0f us  p99 %.0f us  p99.9 %.0f us  max %.1f us\n",
              percentileOfHistogram(h, 0.5), percentileOfHistogram(h, 0.99), percentileOfHistogram(h, 0.999),
              s1.max_cycle_time * 1e6);
  std::printf("  device: packet sent -> answer received    p50 %.1f us  p99 %.1f us  max %.1f us\n",
              percentile(rtt, 0.5), percentile(rtt, 0.99), *std::max_element(rtt.begin(), rtt.end()));
  std::printf("  heap allocations during the measured cycles (all threads): %ld\n", allocations);
  std::printf("  missed answers %ld, watchdog holds %llu, invalid commands %llu\n", missing,
              static_cast<unsigned long long>(s1.missed_deadlines - s0.missed_deadlines),
              static_cast<unsigned long long>(s1.invalid_commands - s0.invalid_commands));
  return missing == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  po::options_description opts("naowalk-module options");
  opts.add_options()
      ("help,h", "show this help")
      ("device", po::value<std::string>(), "LoLA device socket (UNIX stream; default /tmp/robocup)")
      ("control", po::value<std::string>(), "control endpoint on a UNIX socket at PATH")
      ("control-port", po::value<int>(), "control endpoint on TCP 127.0.0.1:N")
      ("config", po::value<std::vector<std::string>>(), "INI file with engine and module parameters (see --print-config); repeatable, later files override earlier ones")
      ("log", po::value<std::string>(), "write every cycle to this cycle log (naowalk-replay reads it)")
      ("print-config", "print the full configuration as INI and exit")
      ("bench", po::value<long>(), "latency benchmark: N cycles against an in-process device server");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, opts), vm);
    po::notify(vm);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "naowalk-module: %s\n(try --help)\n", e.what());
    return 2;
  }
  if (vm.count("help")) {
    std::cout << "naowalk-module: the Nao locomotion process (LoLA device socket, control endpoint, cycle log)\n\n"
              << opts << "\nControl commands (one per line, one reply line each): wakeUp, rest, moveInit,\n"
              << "moveToward X Y T, move VX VY VT, walkOnSpot, stopMove, moveIsActive, getRobotPosition,\n"
              << "config balance " << naowalk::balanceModeList("|") << ", config rebuild_gains 1, config NAME VALUE, status, help\n";
    return 0;
  }
  if (vm.count("control") && vm.count("control-port")) {
    std::fprintf(stderr, "naowalk-module: --control and --control-port are exclusive\n");
    return 2;
  }
  ModuleConfig cfg;
  try {
    if (vm.count("config")) cfg = loadConfigFiles(vm["config"].as<std::vector<std::string>>());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "naowalk-module: %s\n", e.what());
    return 2;
  }
  if (vm.count("device")) cfg.device = vm["device"].as<std::string>();
  if (vm.count("control")) cfg.control_path = vm["control"].as<std::string>(), cfg.control_port = 0;
  if (vm.count("control-port")) {
    const int port = vm["control-port"].as<int>();
    if (port < 1 || port > 65535) {
      std::fprintf(stderr, "naowalk-module: --control-port must be in [1, 65535]\n");
      return 2;
    }
    cfg.control_port = port;
    cfg.control_path.clear();
  }
  if (vm.count("log")) cfg.log_path = vm["log"].as<std::string>();
  if (vm.count("print-config")) {
    std::cout << configToIni(cfg);
    return 0;
  }
  ::signal(SIGPIPE, SIG_IGN);
  try {
    if (vm.count("bench")) {
      const long n = vm["bench"].as<long>();
      if (n < 1) {
        std::fprintf(stderr, "naowalk-module: --bench needs N >= 1\n");
        return 2;
      }
      return bench(cfg, n);
    }
    // Block the stop signals before any thread exists, so only sigwait below receives them.
    sigset_t stop_signals;
    sigemptyset(&stop_signals);
    sigaddset(&stop_signals, SIGINT);
    sigaddset(&stop_signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

    LocomotionModule module(cfg.module, cfg.engine);
    if (!cfg.log_path.empty()) module.openLog(cfg.log_path);
    std::unique_ptr<ControlEndpoint> control;
    if (!cfg.control_path.empty()) control = ControlEndpoint::listenUnix(module, cfg.control_path, cfg.control);
    else if (cfg.control_port > 0)
      control = ControlEndpoint::listenTcp(module, static_cast<std::uint16_t>(cfg.control_port), cfg.control);
    module.start(cfg.device);
    if (control) control->start();
    std::fprintf(stderr, "naowalk-module: device %s, control %s, cycle %.1f ms%s%s\n", cfg.device.c_str(),
                 control ? (cfg.control_path.empty() ? ("127.0.0.1:" + std::to_string(control->port())).c_str()
                                                     : cfg.control_path.c_str())
                         : "none",
                 cfg.engine.cycle_time * 1e3, cfg.log_path.empty() ? "" : ", log ", cfg.log_path.c_str());
    int sig = 0;
    sigwait(&stop_signals, &sig);
    std::fprintf(stderr, "naowalk-module: signal %d, stopping\n", sig);
    if (control) control->stop();
    module.stop();
    std::fprintf(stderr, "naowalk-module: %s\n", statusJson(module.status()).c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "naowalk-module: %s\n", e.what());
    return 1;
  }
  return 0;
}
