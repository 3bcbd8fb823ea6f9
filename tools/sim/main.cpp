// naowalk-sim — the simulated Nao (MuJoCo) serving the LoLA device socket to the locomotion module, running a
// scenario (walk requests, pushes, initial tilt, balance configuration) and writing metrics, trace and figures.
//
//   naowalk-sim --scenario NAME|FILE [--config FILE] [--out DIR] [--seed N] [--external]
//               [--balance open|avc|timing|both] [--seconds S] [--push-impulse NS] [--push-time T]
//               [--push-phase S] [--push-direction left|support|swing] [--tilt RAD]
//               [--physics-dt 0.001] [--period 0.01] [--realtime] [--no-figures]
//   naowalk-sim --list                    the built-in scenarios
//
// Outputs in --out (default out/sim/<scenario>): metrics.json, trace.csv, com_lateral.png, roll_rate.png,
// step_timing.png (gnuplot, when installed). One summary line on stdout.
#include "naowalk/module/config.hpp"
#include "naowalk/sim/scenario.hpp"
#include "naowalk/sim/sim_parameters.hpp"

#include <boost/program_options.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

namespace po = boost::program_options;
namespace fs = std::filesystem;
using namespace naowalk;
using namespace naowalk::sim;

namespace {

std::string gnuplotDir() {
  if (const char* d = std::getenv("NAOWALK_SIM_GNUPLOT_DIR")) return d;
  return NAOWALK_SIM_GNUPLOT_DIR;
}

std::string shellQuote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

/// Draw the figures with gnuplot; returns the PNGs written.
std::vector<std::string> drawFigures(const fs::path& out, const std::string& title) {
  std::vector<std::string> written;
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    std::fprintf(stderr, "naowalk-sim: gnuplot not found, no figures (install gnuplot-nox)\n");
    return written;
  }
  for (const char* name : {"com_lateral", "roll_rate", "step_timing"}) {
    const fs::path png = out / (std::string(name) + ".png");
    const std::string script = gnuplotDir() + "/" + name + ".gp";
    // gnuplot -e needs the values as gnuplot strings: single quotes inside are not expected in paths we make.
    const std::string cmd = "gnuplot -e " +
                            shellQuote("csv='" + (out / "trace.csv").string() + "'; png='" + png.string() +
                                       "'; label='" + title + "'") +
                            " " + shellQuote(script) + " 1>&2";
    if (std::system(cmd.c_str()) == 0) written.push_back(png.string());
    else std::fprintf(stderr, "naowalk-sim: gnuplot failed for %s\n", script.c_str());
  }
  return written;
}

}  // namespace

int main(int argc, char** argv) {
  po::options_description opts("naowalk-sim options");
  opts.add_options()
      ("help,h", "show this help")
      ("list", "list the built-in scenarios and exit")
      ("scenario", po::value<std::string>()->default_value("walk-on-spot"),
       "built-in scenario name, or a scenario file (*.json, or INI)")
      ("config", po::value<std::string>(), "naowalk-module INI file (engine and module parameters)")
      ("sim-parameters", po::value<std::string>(), "simulator parameter file (default: the documented sim_parameters.ini)")
      ("out", po::value<std::string>(), "output directory (default out/sim/<scenario>)")
      ("seed", po::value<std::uint64_t>(), "sensor-noise seed")
      ("external", "serve a separately started naowalk-module instead of starting one in-process")
      ("device", po::value<std::string>(), "device socket path (default: private path; --external: /tmp/robocup)")
      ("control", po::value<std::string>(), "--external: the module's control socket, for the scenario's walk requests")
      ("balance", po::value<std::string>(), "open | avc | timing | both")
      ("seconds", po::value<double>(), "scenario duration [s]")
      ("push-impulse", po::value<double>(), "lateral push impulse [N s] (+ = toward the robot's left; 0 = no push)")
      ("push-time", po::value<double>(), "push start [s] (with --push-phase: earliest support exchange)")
      ("push-phase", po::value<double>(), "push N s after a support exchange (at or after --push-time)")
      ("push-direction", po::value<std::string>(), "left (sign of the impulse) | support | swing")
      ("push-duration", po::value<double>(), "push duration [s] (default 0.1)")
      ("push-height", po::value<double>(), "push height above the torso origin [m] (default 0)")
      ("tilt", po::value<double>(), "initial roll onto a sole edge [rad] (> 0: onto the right sole)")
      ("physics-dt", po::value<double>(), "MuJoCo time step [s] (default 0.001)")
      ("period", po::value<double>(), "control period [s] (default 0.01; 0.012 for a V6 with LoLA)")
      ("realtime", "pace the device by the wall clock (default: lock-step, deterministic)")
      ("no-figures", "do not run gnuplot")
      ("verbose", "print the in-process module's messages");
  po::variables_map vm;
  try {
    po::store(po::parse_command_line(argc, argv, opts), vm);
    po::notify(vm);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "naowalk-sim: %s\n(try --help)\n", e.what());
    return 2;
  }
  if (vm.count("help")) {
    std::cout << "naowalk-sim: the simulated Nao serving the LoLA device socket, with scenarios, traces, figures\n\n"
              << opts << "\nBuilt-in scenarios:";
    for (const std::string& n : builtinScenarioNames()) std::cout << ' ' << n;
    std::cout << "\nScenario file format: see src/sim/include/naowalk/sim/scenario.hpp\n";
    return 0;
  }
  if (vm.count("list")) {
    for (const std::string& n : builtinScenarioNames())
      std::printf("%-18s %s\n", n.c_str(), builtinScenario(n).description.c_str());
    return 0;
  }

  try {
    const std::string name = vm["scenario"].as<std::string>();
    Scenario sc = fs::exists(name) && !fs::is_directory(name) ? loadScenarioFile(name) : builtinScenario(name);

    RunOptions opt;
    opt.sim = loadSimParameters(vm.count("sim-parameters") ? vm["sim-parameters"].as<std::string>()
                                                           : defaultParametersPath());
    if (vm.count("config")) {
      const module::ModuleConfig cfg = module::loadConfigFile(vm["config"].as<std::string>());
      opt.engine = cfg.engine;
      opt.module = cfg.module;
      sc.balance = cfg.engine.balance;
    }
    if (vm.count("physics-dt")) opt.sim.physics_dt = vm["physics-dt"].as<double>();
    if (vm.count("period")) opt.sim.control_period = vm["period"].as<double>();
    if (vm.count("seed")) opt.sim.seed = vm["seed"].as<std::uint64_t>();
    validate(opt.sim);
    opt.lock_step = !vm.count("realtime");
    opt.external = vm.count("external") > 0;
    if (vm.count("device")) opt.device_path = vm["device"].as<std::string>();
    else if (opt.external) opt.device_path = "/tmp/robocup";
    if (vm.count("control")) opt.control_path = vm["control"].as<std::string>();
    if (opt.external && opt.control_path.empty() && !sc.events.empty())
      std::fprintf(stderr, "naowalk-sim: --external without --control: the scenario's walk requests are not sent\n");
    if (vm.count("verbose"))
      opt.module_messages = [](const std::string& m) { std::fprintf(stderr, "\nnaowalk-module: %s\n", m.c_str()); };

    if (vm.count("balance")) {
      const std::string b = vm["balance"].as<std::string>();
      if (!parseBalanceMode(b.c_str(), sc.balance)) throw std::invalid_argument("--balance: '" + b + "' is not open|avc|timing|both");
    }
    if (vm.count("seconds")) sc.seconds = vm["seconds"].as<double>();
    if (vm.count("tilt")) sc.initial_roll = vm["tilt"].as<double>();
    const bool push_option = vm.count("push-impulse") || vm.count("push-time") || vm.count("push-phase") ||
                             vm.count("push-direction") || vm.count("push-duration") || vm.count("push-height");
    if (push_option) {
      if (sc.pushes.empty()) sc.pushes.push_back(PushSpec{});
      PushSpec& p = sc.pushes.front();
      if (vm.count("push-impulse")) p.impulse = vm["push-impulse"].as<double>();
      if (vm.count("push-time")) p.time = vm["push-time"].as<double>();
      if (vm.count("push-phase")) {
        p.after_exchange = true;
        p.phase = vm["push-phase"].as<double>();
      }
      if (vm.count("push-duration")) p.duration = vm["push-duration"].as<double>();
      if (vm.count("push-height")) p.height = vm["push-height"].as<double>();
      if (vm.count("push-direction")) {
        const std::string d = vm["push-direction"].as<std::string>();
        if (d == "left") p.direction = PushSpec::Direction::Left;
        else if (d == "support") p.direction = PushSpec::Direction::Support;
        else if (d == "swing") p.direction = PushSpec::Direction::Swing;
        else throw std::invalid_argument("--push-direction: '" + d + "' is not left|support|swing");
      }
      if (!std::isfinite(p.impulse) || !(p.duration > 0.0) || !std::isfinite(p.time) || p.time < 0.0)
        throw std::invalid_argument("--push-*: the impulse must be finite, the duration > 0 and the time >= 0");
      if (p.impulse == 0.0) sc.pushes.erase(sc.pushes.begin());
    }

    const fs::path out = vm.count("out") ? fs::path(vm["out"].as<std::string>()) : fs::path("out/sim") / sc.name;
    fs::create_directories(out);

    // Progress on stderr once a run takes more than a couple of seconds of wall-clock time.
    const double wall0 = module::steadySeconds();
    double last_print = 0.0;
    bool printed = false;
    const bool tty = ::isatty(2) != 0;
    opt.progress = [&](double t, double total) {
      const double now = module::steadySeconds() - wall0;
      if (now < 2.0 || (printed && now - last_print < (tty ? 0.2 : 5.0))) return;
      last_print = now;
      printed = true;
      std::fprintf(stderr, tty ? "\r  simulating %s: %5.1f / %.1f s " : "  simulating %s: %5.1f / %.1f s\n",
                   sc.name.c_str(), t, total);
    };

    if (opt.external)
      std::fprintf(stderr, "naowalk-sim: waiting for naowalk-module on %s (start it with --device %s)\n",
                   opt.device_path.c_str(), opt.device_path.c_str());
    const RunResult r = runScenario(sc, opt);
    if (printed && tty) std::fprintf(stderr, "\n");

    {
      std::ofstream f(out / "trace.csv");
      writeTraceCsv(r, f);
      if (!f) throw std::runtime_error("cannot write " + (out / "trace.csv").string());
    }
    {
      std::ofstream f(out / "metrics.json");
      writeMetricsJson(r, f);
      if (!f) throw std::runtime_error("cannot write " + (out / "metrics.json").string());
    }
    std::vector<std::string> figures;
    if (!vm.count("no-figures"))
      figures = drawFigures(out, sc.name + " (" + balanceModeName(sc.balance) + ")");

    std::printf("%s\n", summaryLine(r).c_str());
    std::printf("  metrics: %s\n  trace:   %s\n", (out / "metrics.json").string().c_str(),
                (out / "trace.csv").string().c_str());
    for (const std::string& f : figures) std::printf("  figure:  %s\n", f.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "naowalk-sim: %s\n", e.what());
    return 1;
  }
}
