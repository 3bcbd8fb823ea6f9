// naowalk-sim — the simulated Nao (MuJoCo) serving the LoLA device socket to the locomotion module, running a
// scenario (walk requests, pushes, initial tilt, balance configuration) and writing metrics, trace and figures.
//
//   naowalk-sim --scenario NAME|FILE [--config FILE]... (later files override) [--out DIR] [--seed N] [--external]
//               [--balance open|avc|timing|both|full] [--seconds S] [--push-impulse NS] [--push-time T]
//               [--push-phase S] [--push-direction left|support|swing|forward|backward] [--tilt RAD]
//               [--physics-dt 0.001] [--period 0.01] [--realtime] [--no-figures]
//               [--fault KIND@TIME[xCYCLES]]...    (issue 7: fault injection in the device server)
//               [--video FILE.mp4] [--camera follow|side|front] [--frames N [--frames-at even|events]
//               [--frames-file FILE.png]]   (issue 16: a rendered video / frame sheet of the run; lock-step only;
//               tilt-release and push-walk-on-spot then run once, as scenarios, with --balance or both)
//   naowalk-sim --list                    the built-in scenarios
//   naowalk-sim --scenario tilt-release | push-walk-on-spot | push-sweep | model-sensitivity [--balance B]
//               [--threads N] [--no-tilt-search] [--phases LIST] [--resolution NS] [--survive S]
//               [--directions support,swing,forward,backward] [--conditions spot,walk_0.2]
//               [--variants FILE] [--scan-impulses FROM:STEP:TO] [--shard K/N]
//               the issue-6 experiments, in process on the closed loop (every configuration unless
//               --balance); tilt-release also bisects the largest recoverable tilt (unless
//               --no-tilt-search); push-sweep (per condition, configuration, push direction and phase
//               the largest impulse survived) writes envelope.json, envelope.md, envelope.csv and envelope.png;
//               model-sensitivity reruns tilt-release and push-walk-on-spot for each model variant of
//               FILE. Each is a sweep (src/sim/experiment_sweeps.hpp): --shard K/N runs part K of N of its
//               run list and writes a shard directory instead of the outputs
//   naowalk-sim --scenario speed-sweep [--balance B] [--directions LIST] [--survive S] [--resolution M_S[,RAD_S]]
//               [--threads N] [--shard K/N]   issue 13: per configuration and direction the largest commanded
//               speed walked S s (default 30) from standing without a fall, by bisection up to the planner's speed
//               box (src/sim/speed_sweep.hpp): speeds.json, speeds_detail.json, speeds.md, speeds.png
//   naowalk-sim --merge DIR... --out DIR  the shard directories of one sweep into its outputs, the same
//               bytes as the unsharded run
//   naowalk-sim --scenario soak [--seconds 3600] [--seed N]   the soak (tools/soak.sh): no trace, a cycle log,
//               random control traffic; prints a SOAK summary and exits 3 if any soak criterion fails
//   naowalk-sim --scenario random-walk [--seconds 600] [--seed N]   seeded random walk requests in the engine's
//               speed box (scenario.hpp); metrics.json: falls, missed answers, requests, odometry vs ground truth
//
// Fault kinds (device_server.hpp): imu-nan, imu-inf, joint-nan, joint-inf, imu-stuck, fsr-dropout,
// fsr-saturation, skip, late, duplicate, truncated, close, restart. TIME is scenario time [s], CYCLES the
// number of consecutive faulty cycles (close/restart: cycles without a client); e.g. --fault imu-nan@2x5
// --fault restart@3.5x30. Scenario files take the same as "faults": [{"kind": ..., "time": ..., "cycles": ...}].
//
// Outputs in --out (default out/sim/<scenario>): metrics.json, trace.csv, com_lateral.png, roll_rate.png,
// step_timing.png (gnuplot, when installed). One summary line on stdout.
#include "naowalk/module/config.hpp"
#include "naowalk/sim/run_recorder.hpp"
#include "naowalk/sim/scenario.hpp"
#include "naowalk/sim/sim_parameters.hpp"

#include "../../src/sim/joint_response.hpp"  // joint identification (issue 12)
#include "../../src/sim/experiment_sweeps.hpp"  // tilt-release, push-walk-on-spot, push-sweep, model-sensitivity

#include <boost/program_options.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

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

/// A comma-separated list of numbers in [lo, hi] given to `option`, e.g. "0.8,1" (each at most once if
/// `unique`); throws std::invalid_argument naming the item that is not `what` (e.g. "a number") or is
/// repeated, or, with `noun`, that there is none.
std::vector<double> parseNumberList(const std::string& text, const std::string& option, const std::string& what,
                                    const std::string& noun, double lo = -HUGE_VAL, double hi = HUGE_VAL,
                                    bool unique = false) {
  std::vector<double> out;
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi)
      throw std::invalid_argument(option + " '" + text + "': '" + item + "' is not " + what);
    if (unique)
      for (double p : out)
        if (p == v) throw std::invalid_argument(option + " '" + text + "': " + item + " is given twice");
    out.push_back(v);
  }
  if (out.empty()) throw std::invalid_argument(option + ": give at least one " + noun);
  return out;
}

// naowalk-sim --scenario joint-response [--calibrate [N]] [--sim-parameters F] [--threads N] [--out DIR]
/// --balance NAME as a configuration; throws std::invalid_argument naming the accepted names.
BalanceMode balanceOption(const po::variables_map& vm) {
  const std::string b = vm["balance"].as<std::string>();
  BalanceMode m;
  if (!parseBalanceMode(b.c_str(), m)) throw std::invalid_argument("--balance: '" + b + "' is not " + balanceModeList("|"));
  return m;
}

int runJointResponseCli(const po::variables_map& vm) {
  SimParameters p = loadSimParameters(vm.count("sim-parameters") ? vm["sim-parameters"].as<std::string>()
                                                                 : defaultParametersPath());
  if (vm.count("seed")) p.seed = vm["seed"].as<std::uint64_t>();
  if (vm.count("period")) p.control_period = vm["period"].as<double>();
  const std::string out = vm.count("out") ? vm["out"].as<std::string>() : "out/sim/joint-response";
  if (vm.count("calibrate")) {
    p = calibrateServos(p, vm["calibrate"].as<int>(), std::cerr);
    std::cout << "; calibrated leg servos (naowalk-sim --scenario joint-response --calibrate)\n";
    writeLegServoSections(p, std::cout);
  }
  JointResponseOptions o;
  if (vm.count("threads")) o.threads = vm["threads"].as<int>();
  if (vm.count("conditions")) {  // e.g. "air": a comma-separated subset of air, standing
    o.conditions.clear();
    std::stringstream in(vm["conditions"].as<std::string>());
    for (std::string c; std::getline(in, c, ',');) o.conditions.push_back(c);
  }
  if (vm.count("stiffnesses")) o.stiffnesses = parseNumberList(vm["stiffnesses"].as<std::string>(), "--stiffnesses", "a number", "value");
  const std::vector<JointRun> runs = runJointResponse(p, o);
  writeJointResponse(runs, p, out, !vm.count("no-figures"));
  int met = 0, checked = 0;
  for (const JointRun& r : runs) {
    if (r.condition != "air" || r.stiffness != 0.8) continue;
    const Pt2Model t = calibrationTarget(r.joint), f = r.fit.model;
    const bool ok = meetsCalibrationTarget(r);
    met += ok;
    ++checked;
    std::fprintf(stderr, "%-13s air 0.8: T %.4f (target %.4f)  D %.3f (%.3f)  V %5.2f (%5.2f)  dead %.3f s  K %.3f  rms %.4f %s\n",
                 legJointName(r.joint), f.T, t.T, f.D, t.D, f.V, t.V, f.dead_time, f.K, r.fit.rms_error, ok ? "ok" : "MISSED");
  }
  std::fprintf(stderr, "joint-response: %d of %d leg joints meet the air / stiffness 0.8 targets; results in %s\n", met,
               checked, out.c_str());
  return 0;
}

/// "0,0.05,0.1": the push-sweep phases [s], each finite, >= 0 and given once.
std::vector<double> parsePhases(const std::string& text) {
  return parseNumberList(text, "--phases", "a phase in [0, 1] s", "phase", 0.0, 1.0, true);
}

}  // namespace

int main(int argc, char** argv) {
  po::options_description opts("naowalk-sim options");
  opts.add_options()
      ("help,h", "show this help")
      ("list", "list the built-in scenarios and exit")
      ("scenario", po::value<std::string>()->default_value("walk-on-spot"),
       "built-in scenario name, or a scenario file (*.json, or INI)")
      ("config", po::value<std::vector<std::string>>(), "naowalk-module INI file (engine and module parameters); repeatable, later files override earlier ones")
      ("sim-parameters", po::value<std::string>(), "simulator parameter file (default: the documented sim_parameters.ini)")
      ("out", po::value<std::string>(), "output directory (default out/sim/<scenario>)")
      ("seed", po::value<std::uint64_t>(), "sensor-noise seed")
      ("external", "serve a separately started naowalk-module instead of starting one in-process")
      ("device", po::value<std::string>(), "device socket path (default: private path; --external: /tmp/robocup)")
      ("control", po::value<std::string>(), "--external: the module's control socket, for the scenario's walk requests")
      ("balance", po::value<std::string>(), "open | avc | timing | both | full")
      ("seconds", po::value<double>(), "scenario duration [s]")
      ("push-impulse", po::value<double>(), "lateral push impulse [N s] (+ = toward the robot's left; 0 = no push)")
      ("push-time", po::value<double>(), "push start [s] (with --push-phase: earliest support exchange)")
      ("push-phase", po::value<double>(), "push N s after a support exchange (at or after --push-time)")
      ("push-direction", po::value<std::string>(), "left (sign of the impulse) | support | swing | forward | backward "
       "(forward, backward: along the heading, + forward / backward)")
      ("push-duration", po::value<double>(), "push duration [s] (default 0.1)")
      ("push-height", po::value<double>(), "push height above the torso origin [m] (default 0)")
      ("tilt", po::value<double>(), "initial roll onto a sole edge [rad] (> 0: onto the right sole)")
      ("fault", po::value<std::vector<std::string>>()->composing(),
       "inject a device fault KIND@TIME[xCYCLES] (repeatable; kinds: imu-nan imu-inf joint-nan joint-inf imu-stuck "
       "fsr-dropout fsr-saturation skip late duplicate truncated close restart)")
      ("physics-dt", po::value<double>(), "MuJoCo time step [s] (default 0.001)")
      ("period", po::value<double>(), "control period [s] (default 0.01; 0.012 for a V6 with LoLA)")
      ("realtime", "pace the device by the wall clock (default: lock-step, deterministic)")
      ("no-figures", "do not run gnuplot")
      ("threads", po::value<int>(), "sweeps: worker threads (default: all cores)")
      ("shard", po::value<std::string>(), "sweeps: run part K of N of the run list (K/N, 1 <= K <= N) and write a shard directory")
      ("merge", po::value<std::vector<std::string>>()->multitoken(),
       "merge the shard directories DIR... of one sweep into --out (what the unsharded run writes)")
      ("phases", po::value<std::string>(), "push-sweep: push phases after the support exchange [s], comma-separated")
      ("resolution", po::value<std::string>(), "push-sweep: bisection resolution [N s] (default 0.05); speed-sweep: "
       "M_S[,RAD_S] for the translations and the turns (default 0.01,0.05)")
      ("survive", po::value<double>(), "push-sweep: survived = no fall within this after the push [s] (default 3); "
       "speed-sweep: the hold time [s] (default 30)")
      ("directions", po::value<std::string>(), "speed-sweep: walking directions, comma-separated (default forward,"
       "backward,left,right,turn_left,turn_right); push-sweep: push directions (default support,swing,forward,backward: "
       "lateral toward the support / swing foot, along / against the torso heading)")
      ("variants", po::value<std::string>(), "model-sensitivity: the variants file (default tools/experiments/model-variants.ini)")
      ("scan-impulses", po::value<std::string>(), "model-sensitivity: impulses tried FROM:STEP:TO [N s] (default 2.0:0.1:4.0)")
      ("no-tilt-search", "tilt-release: skip the bisection for the largest recoverable tilt")
      ("verbose", "print the in-process module's messages")
      ("calibrate", po::value<int>()->implicit_value(6),
       "joint-response: calibrate the leg servos on the real-joint fits first (N iterations, default 6) and "
       "print the sim_parameters.ini sections")
      ("conditions", po::value<std::string>(), "joint-response: conditions to run, comma-separated (default air,standing); "
       "push-sweep: walking conditions (default spot,walk_0.2: on the spot, pushed after 2.5 s; forward at V m/s "
       "with walk_V, V in (0, 0.5], pushed after 4 s)")
      ("stiffnesses", po::value<std::string>(), "joint-response: stiffnesses, comma-separated (default 0.8,1.0)")
      ("video", po::value<std::string>(), "render the run headless into this .mp4 (30 fps of simulated time; ffmpeg)")
      ("camera", po::value<std::string>()->default_value("follow"), "video/frames camera: follow | side | front")
      ("frames", po::value<int>(), "write a PNG sheet of N frames of the run (default <out>/frames.png)")
      ("frames-at", po::value<std::string>()->default_value("even"),
       "frames of the sheet: even (evenly spaced) | events (push start, recovery steps, fall)")
      ("frames-file", po::value<std::string>(), "path of the frame sheet (default <out>/frames.png)");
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
    if (vm.count("merge")) {
      if (!vm.count("out")) throw std::invalid_argument("--merge: give the output directory with --out DIR");
      std::vector<fs::path> dirs;
      for (const std::string& d : vm["merge"].as<std::vector<std::string>>()) dirs.emplace_back(d);
      mergeShards(dirs, vm["out"].as<std::string>(), !vm.count("no-figures"), experimentReport);
      return 0;
    }
    if (name == "joint-response") return runJointResponseCli(vm);
    // Issue 16: a video or frame sheet shows one run; the experiments' single-run scenarios then run as
    // built-in scenarios on the module path (as with --external), the sweeps and the soak are not filmed.
    const bool record = vm.count("video") || vm.count("frames");
    if (record && name == "soak") throw std::invalid_argument("--video/--frames film one run; 'soak' is an hour");
    if (record && vm.count("realtime"))
      throw std::invalid_argument("--video/--frames need lock-step (rendering a frame takes ~60 ms, which in "
                                  "--realtime would delay the device and change the run)");
    const bool many_runs = name == "push-sweep" || name == "model-sensitivity" || name == "speed-sweep";
    const bool experiment = isExperiment(name) && (many_runs || !vm.count("external"));
    if (vm.count("shard") && !experiment)
      throw std::invalid_argument("--shard: '" + name + "' is not a sweep run in process (sweeps: tilt-release, "
                                  "push-walk-on-spot, push-sweep, model-sensitivity, speed-sweep; not with --external)");
    // Issue 6 experiments: in process on the closed loop (src/sim/experiments.hpp), every configuration
    // unless --balance; the module behind the socket is the other scenarios' path (and --external's).
    if (record && experiment && many_runs)
      throw std::invalid_argument("--video/--frames film one run; '" + name + "' is many runs");
    if (experiment && !record) {
      ExperimentCliOptions x;
      x.out_dir = vm.count("out") ? vm["out"].as<std::string>() : (fs::path("out/sim") / name).string();
      x.sim_parameters_path = vm.count("sim-parameters") ? vm["sim-parameters"].as<std::string>() : defaultParametersPath();
      x.sim = loadSimParameters(x.sim_parameters_path);
      if (vm.count("seed")) x.sim.seed = vm["seed"].as<std::uint64_t>();
      if (vm.count("config")) x.engine = module::loadConfigFiles(vm["config"].as<std::vector<std::string>>()).engine;
      if (vm.count("balance")) {
        x.balance = balanceOption(vm);
        x.has_balance = true;
      }
      if (vm.count("tilt")) x.tilt = vm["tilt"].as<double>();
      if (vm.count("push-impulse")) x.impulse = vm["push-impulse"].as<double>();
      if (vm.count("seconds")) x.seconds = vm["seconds"].as<double>();
      if (vm.count("threads")) x.threads = vm["threads"].as<int>();
      if (vm.count("shard")) {
        x.shard = parseShard(vm["shard"].as<std::string>());
        x.sharded = true;
      }
      if (vm.count("phases")) x.phases = parsePhases(vm["phases"].as<std::string>());
      if (vm.count("resolution")) {
        // push-sweep: one impulse [N s]; speed-sweep: LINEAR[,ANGULAR] [m/s, rad/s], one value for both.
        const bool speeds = name == "speed-sweep";
        const std::vector<double> r = parseNumberList(vm["resolution"].as<std::string>(), "--resolution",
                                                      speeds ? "a speed > 0" : "an impulse > 0 N s", "value", 1e-9);
        if (r.size() > (speeds ? 2u : 1u))
          throw std::invalid_argument(speeds ? "--resolution: speed-sweep takes M_S or M_S,RAD_S"
                                             : "--resolution: one impulse [N s]");
        x.resolution = r.front();
        x.resolution_angular = r.back();
      }
      if (vm.count("survive")) {
        x.survive = vm["survive"].as<double>();
        if (!(x.survive > 0.0)) throw std::invalid_argument("--survive: must be > 0 s");
      }
      if (vm.count("directions") && name == "push-sweep") {
        std::stringstream in(vm["directions"].as<std::string>());
        for (std::string d; std::getline(in, d, ',');) {
          LoopPush::Direction p;
          if (!parsePushDirection(d, p) || p == LoopPush::Direction::Left)
            throw std::invalid_argument("--directions: push-sweep: '" + d + "' is not support|swing|forward|backward");
          for (LoopPush::Direction seen : x.push_directions)
            if (seen == p) throw std::invalid_argument("--directions: " + d + " is given twice");
          x.push_directions.push_back(p);
        }
        if (x.push_directions.empty()) throw std::invalid_argument("--directions: give at least one direction");
      } else if (vm.count("directions")) {
        std::stringstream in(vm["directions"].as<std::string>());
        for (std::string d; std::getline(in, d, ',');) {
          WalkDirection w;
          if (!parseWalkDirection(d, w))
            throw std::invalid_argument("--directions: '" + d + "' is not forward|backward|left|right|turn_left|turn_right");
          for (WalkDirection seen : x.directions)
            if (seen == w) throw std::invalid_argument("--directions: " + d + " is given twice");
          x.directions.push_back(w);
        }
        if (x.directions.empty()) throw std::invalid_argument("--directions: give at least one direction");
      }
      if (vm.count("conditions")) {
        if (name != "push-sweep") throw std::invalid_argument("--conditions: '" + name + "' takes none (push-sweep, joint-response do)");
        std::stringstream in(vm["conditions"].as<std::string>());
        for (std::string c; std::getline(in, c, ',');) {
          const std::string canonical = parseEnvelopeCondition(c).name;  // throws on a bad name
          for (const std::string& seen : x.conditions)
            if (seen == canonical) throw std::invalid_argument("--conditions: " + c + " is given twice");
          x.conditions.push_back(canonical);
        }
        if (x.conditions.empty()) throw std::invalid_argument("--conditions: give at least one condition");
      }
      x.variants_path = vm.count("variants") ? vm["variants"].as<std::string>() : std::string(NAOWALK_SIM_VARIANTS_PATH);
      if (vm.count("scan-impulses")) x.scan = parseImpulseScan(vm["scan-impulses"].as<std::string>());
      x.progress = ::isatty(2) != 0;
      x.figures = !vm.count("no-figures");
      x.tilt_search = !vm.count("no-tilt-search");
      return runExperimentCli(name, x);
    }
    Scenario sc = fs::exists(name) && !fs::is_directory(name) ? loadScenarioFile(name) : builtinScenario(name);

    RunOptions opt;
    opt.sim = loadSimParameters(vm.count("sim-parameters") ? vm["sim-parameters"].as<std::string>()
                                                           : defaultParametersPath());
    if (vm.count("config")) {
      // On top of the in-process module's own defaults (RunOptions::module): a file of engine keys alone
      // must not change the module (its ramp_time 1.0 instead of the simulator's 0.5 moved every start).
      module::ModuleConfig base;
      base.module = opt.module;
      const module::ModuleConfig cfg = module::loadConfigFiles(vm["config"].as<std::vector<std::string>>(), base);
      opt.engine = cfg.engine;
      opt.module = cfg.module;
      // The scenario names its configuration; a config file overrides it only where it says `balance` (a file
      // of engine parameters alone made a `both` scenario run open loop), and --balance overrides both.
      if (cfg.balance_set) sc.balance = cfg.engine.balance;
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
    // The device side's view of its client, always: a lost module shows as a line, not only as missed answers.
    opt.device_messages = [](const std::string& m) { std::fprintf(stderr, "\nnaowalk-sim: %s\n", m.c_str()); };
    if (vm.count("verbose"))
      opt.module_messages = [](const std::string& m) { std::fprintf(stderr, "\nnaowalk-module: %s\n", m.c_str()); };

    if (vm.count("balance")) sc.balance = balanceOption(vm);
    const bool soak = name == "soak";
    if (soak || name == "random-walk") {
      // The random requests are drawn for the requested length and seed, in the speed box of this run's engine.
      const BalanceMode b = sc.balance;
      const double seconds = vm.count("seconds") ? vm["seconds"].as<double>() : sc.seconds;
      const SpeedBox box = speedBox(opt.engine.planner);
      sc = soak ? soakScenario(seconds, opt.sim.seed, box) : randomWalkScenario(seconds, opt.sim.seed, box);
      sc.balance = b;
    }
    if (vm.count("seconds")) sc.seconds = vm["seconds"].as<double>();
    if (vm.count("fault"))
      for (const std::string& f : vm["fault"].as<std::vector<std::string>>()) sc.faults.push_back(parseFaultSpec(f));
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
        else if (d == "forward") p.direction = PushSpec::Direction::Forward;
        else if (d == "backward") p.direction = PushSpec::Direction::Backward;
        else throw std::invalid_argument("--push-direction: '" + d + "' is not left|support|swing|forward|backward");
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
    if (soak) {
      // An hour of trace rows would be ~200 MB: the soak keeps none, checks every row instead, logs every cycle.
      opt.keep_trace = false;
      opt.log_path = (out / "soak.nwlog").string();
      opt.control_traffic_period = 0.02;
      opt.max_realtime_factor = 6.0;  // ~10 min for an hour; the log writer keeps up (14x dropped 125 records)
    }
    std::uint64_t rows = 0, non_finite = 0, out_of_limits = 0;
    opt.on_row = [&](const TraceRow& row) {
      ++rows;
      for (std::size_t j = 0; j < kJointCount; ++j) {
        const double q = row.command[j];
        const JointLimit& l = jointLimit(static_cast<Joint>(j));
        if (!std::isfinite(q)) ++non_finite;
        else if (q < l.min - 1e-3 || q > l.max + 1e-3) ++out_of_limits;
      }
    };
    // Issue 16: the recorder observes the run read-only (RunOptions::observer); it never changes it.
    RecordOptions rec;
    if (vm.count("video")) rec.video_path = vm["video"].as<std::string>();
    if (vm.count("frames")) {
      rec.sheet_frames = vm["frames"].as<int>();
      if (rec.sheet_frames < 1 || rec.sheet_frames > 64) throw std::invalid_argument("--frames: N must be in 1..64");
      rec.sheet_path = vm.count("frames-file") ? vm["frames-file"].as<std::string>() : (out / "frames.png").string();
      const std::string at = vm["frames-at"].as<std::string>();
      if (at != "even" && at != "events") throw std::invalid_argument("--frames-at: '" + at + "' is not even|events");
      rec.sheet_events = at == "events";
    }
    if (!parseCameraView(vm["camera"].as<std::string>(), rec.camera))
      throw std::invalid_argument("--camera: '" + vm["camera"].as<std::string>() + "' is not follow|side|front");
    rec.note = sc.name + " (" + balanceModeName(sc.balance) + ")";
    RunRecorder recorder(rec);
    if (recorder.active()) opt.observer = recorder.observer();
    const RunResult r = runScenario(sc, opt);
    const RecordSummary recorded = recorder.finish();
    if (printed && tty) std::fprintf(stderr, "\n");
    if (soak) {
      const module::ModuleStatus& st = r.module_status;
      // The leak check: the RSS growth less what the run records by design (RunResult::records_kb).
      const long growth = r.rss_end_kb - r.rss_start_kb - r.records_kb;
      const bool log_complete = r.log_records >= 0 && static_cast<std::uint64_t>(r.log_records) == st.cycles &&
                                st.log_drops == 0;
      const bool ok = !r.fell && st.falls == 0 && r.missed_answers == 0 && st.missed_deadlines == 0 &&
                      non_finite == 0 && out_of_limits == 0 && log_complete && growth < 1024 &&
                      r.control_failures == 0 && r.answers == r.well_formed_sent;
      std::printf("SOAK %s: %.1f s simulated (lock-step %s) in %.0f s wall, %llu cycles, %zu pushes, %zu events\n"
                  "  falls %s (module falls %llu), final state %s\n"
                  "  packets %llu, answers %llu, missed answers %llu, watchdog holds %llu, invalid commands %llu\n"
                  "  command rows %llu: non-finite %llu, out of limits %llu\n"
                  "  log %s: %lld records for %llu module cycles, %llu drops\n"
                  "  control endpoint: %llu lines answered, %llu failures\n"
                  "  VmRSS %ld kB after warm-up, %ld kB at the end, %ld kB of it the run's records: growth %ld kB "
                  "(limit 1024)\n",
                  ok ? "PASSED" : "FAILED", r.sim_seconds, r.lock_step ? "yes" : "no", r.wall_seconds,
                  static_cast<unsigned long long>(r.cycles), r.pushes.size(), sc.events.size(),
                  r.fell ? ("FELL at " + std::to_string(r.fall_time) + " s").c_str() : "0",
                  static_cast<unsigned long long>(st.falls), r.final_state.c_str(),
                  static_cast<unsigned long long>(r.well_formed_sent), static_cast<unsigned long long>(r.answers),
                  static_cast<unsigned long long>(r.missed_answers),
                  static_cast<unsigned long long>(st.missed_deadlines),
                  static_cast<unsigned long long>(st.invalid_commands), static_cast<unsigned long long>(rows),
                  static_cast<unsigned long long>(non_finite), static_cast<unsigned long long>(out_of_limits),
                  log_complete ? "complete" : "INCOMPLETE", static_cast<long long>(r.log_records),
                  static_cast<unsigned long long>(st.cycles), static_cast<unsigned long long>(st.log_drops),
                  static_cast<unsigned long long>(r.control_lines),
                  static_cast<unsigned long long>(r.control_failures), r.rss_start_kb, r.rss_end_kb, r.records_kb, growth);
      std::ofstream f(out / "metrics.json");
      writeMetricsJson(r, f);
      std::printf("  metrics: %s\n", (out / "metrics.json").string().c_str());
      std::error_code ec;
      fs::remove(opt.log_path, ec);  // ~1.4 GB for an hour; its completeness is what was checked
      return ok ? 0 : 3;
    }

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
    for (const std::string& m : recorded.messages) {
      const bool failed = m.rfind("no ", 0) == 0;  // "no video: ..." — said clearly, but the run succeeded
      std::fprintf(failed ? stderr : stdout, failed ? "naowalk-sim: %s\n" : "  %s\n", m.c_str());
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "naowalk-sim: %s\n", e.what());
    return 1;
  }
}
