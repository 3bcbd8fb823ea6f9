// naowalk-sim's in-process experiments as sweeps: see experiment_sweeps.hpp.
#include "experiment_sweeps.hpp"

#include "model_sensitivity.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace naowalk::sim {
namespace fs = std::filesystem;

namespace {

std::string tracePath(const fs::path& dir, const std::string& configuration) {
  return (dir / ("trace_" + configuration + ".csv")).string();
}

std::string exactList(const std::vector<double>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + exactNumber(v[i]);
  return s;
}

std::string modeList(const std::vector<BalanceMode>& modes) {
  std::string s;
  for (std::size_t i = 0; i < modes.size(); ++i) s += std::string(i ? "," : "") + balanceModeName(modes[i]);
  return s;
}

std::string directionList(const std::vector<LoopPush::Direction>& directions) {
  std::string s;
  for (std::size_t i = 0; i < directions.size(); ++i) s += std::string(i ? "," : "") + directionName(directions[i]);
  return s;
}

/// name:vx:earliest of each condition (all three decide the cells' runs).
std::string conditionList(const std::vector<EnvelopeCondition>& conditions) {
  std::string s;
  for (std::size_t i = 0; i < conditions.size(); ++i)
    s += (i ? "," : "") + conditions[i].name + ":" + exactNumber(conditions[i].vx) + ":" +
         exactNumber(conditions[i].earliest);
  return s;
}

/// What every experiment's results depend on: the engine and the simulator parameters.
Fields commonParameters(const ExperimentCliOptions& o) {
  Fields f = describeEngine(o.engine);
  if (!o.sim_parameters_path.empty()) {
    const Fields s = describeSimFile(o.sim_parameters_path, o.sim.seed);
    f.insert(f.end(), s.begin(), s.end());
  }
  return f;
}

// ------------------------------------------------------------------ tilt-release, push-walk-on-spot

/// One run per configuration: its metrics (JSON and the summary line) and its trace.
class ConfigurationSweep final : public Sweep {
 public:
  /// measure(loop, mode, trace) → {metrics JSON, summary line}.
  using Measure = std::function<std::pair<std::string, std::string>(ClosedLoop&, BalanceMode, LoopResult&)>;

  ConfigurationSweep(std::string name, std::vector<BalanceMode> modes, const SimParameters& sim, Fields params,
                     Measure measure)
      : name_(std::move(name)), modes_(std::move(modes)), sim_(sim), params_(std::move(params)),
        measure_(std::move(measure)) {}

  std::string name() const override { return name_; }
  Fields parameters() const override { return params_; }
  std::vector<std::string> runs() const override {
    std::vector<std::string> r;
    for (BalanceMode m : modes_) r.push_back(balanceModeName(m));
    return r;
  }
  const SimParameters& sim() const override { return sim_; }
  SweepResult run(std::size_t i, SweepWorker& w, const fs::path& dir) const override {
    const std::string cfg = balanceModeName(modes_[i]);
    LoopResult r;
    const auto [json, line] = measure_(w.loop(), modes_[i], r);
    {
      std::ofstream f(tracePath(dir, cfg));
      writeTraceCsv(f, r.trace);
      if (!f) throw std::runtime_error("cannot write " + tracePath(dir, cfg));
    }
    w.tick();
    SweepResult res;
    res.set("configuration", cfg);
    res.set("metrics", json);
    res.set("line", line);
    res.addFile("trace_" + cfg + ".csv");
    return res;
  }

 private:
  std::string name_;
  std::vector<BalanceMode> modes_;
  const SimParameters& sim_;
  Fields params_;
  Measure measure_;
};

/// metrics.json of tilt-release / push-walk-on-spot: the last configuration's metrics at the top level (the
/// one with the controller — avc / both — when all ran, else the one given), every one under
/// "configurations"; the summary lines on stdout. Returns the configurations in order.
std::vector<std::string> writeConfigurations(const char* scenario, const std::vector<SweepResult>& results,
                                             const fs::path& out) {
  if (results.empty()) throw std::runtime_error(std::string(scenario) + ": no results");
  std::vector<std::string> configs;
  for (const SweepResult& r : results) {
    std::printf("%s\n", r.text("line").c_str());
    configs.push_back(r.text("configuration"));
  }
  const std::string& j = results.back().text("metrics");
  std::ostringstream metrics;
  metrics << "{\"scenario\": \"" << scenario << "\", " << j.substr(1, j.size() - 2) << ", \"configurations\": {";
  for (std::size_t i = 0; i < results.size(); ++i)
    metrics << (i ? ", " : "") << "\"" << configs[i] << "\": " << results[i].text("metrics");
  metrics << "}}\n";
  writeTextFile(out / "metrics.json", metrics.str());
  std::printf("  metrics: %s\n", (out / "metrics.json").string().c_str());
  return configs;
}

void tiltReleaseReport(const std::vector<SweepResult>& results, const Fields&, const fs::path& out, bool figures) {
  const std::vector<std::string> configs = writeConfigurations("tilt-release", results, out);
  if (!figures) return;
  std::string plot = "set title 'Tilt and release: torso roll rate (paper Fig. 6)'\nset xlabel 'time after release [s]'\n"
                     "set ylabel 'roll rate [rad/s]'\nplot ";
  for (std::size_t i = 0; i < configs.size(); ++i)
    plot += std::string(i ? ", " : "") + "'" + tracePath(out, configs[i]) +
            "' using 'time':'roll_rate' with lines lw 2 title '" + configs[i] + "'";
  runGnuplot(out, "roll_rate", plot + "\n");
}

void pushWalkReport(const std::vector<SweepResult>& results, const Fields&, const fs::path& out, bool figures) {
  const std::vector<std::string> configs = writeConfigurations("push-walk-on-spot", results, out);
  if (!figures) return;
  std::string plot = "set multiplot layout " + std::to_string(configs.size()) +
                     ",1 title 'Push while walking on the spot: lateral CoM (paper Fig. 8)'\n"
                     "set ylabel 'y [m]'\nset yrange [-0.12:0.12]\n";
  for (const std::string& c : configs)
    plot += "set title '" + c + "'\nplot '" + tracePath(out, c) +
            "' using 'time':'com_y' with lines lw 2 title 'measured', '' using 'time':'com_cmd_y' with lines title 'commanded'\n";
  plot += "unset multiplot\n";
  runGnuplot(out, "com_lateral", "set terminal pngcairo size 900," + std::to_string(220 * configs.size() + 80) +
                                  " font ',9'\nset output '" + (out / "com_lateral.png").string() + "'\n" + plot);
  const std::string& tm = configs.back();
  runGnuplot(out, "step_timing",
          "set title 'Step timing signals, " + tm + " (paper Fig. 7)'\nset xlabel 'time [s]'\n"
          "set ylabel 'time [s]'\nset yrange [0:0.3]\nset xrange [2:5]\nplot '" + tracePath(out, tm) +
          "' using 'time':'time_to_exchange' with lines lw 2 title 'scheduled time to exchange', '' using 'time':'dt_s_min' "
          "with lines title 'dt_smin', '' using 'time':(column('delay')*10) with impulses title 'delay (x10)'\n");
}

std::vector<BalanceMode> modesOf(const ExperimentCliOptions& o, std::vector<BalanceMode> all) {
  return o.has_balance ? std::vector<BalanceMode>{o.balance} : all;
}

ConfigurationSweep tiltReleaseSweep(const ExperimentCliOptions& o) {
  TiltReleaseOptions t;
  t.engine = o.engine;
  if (o.tilt > 0.0) t.tilt = o.tilt;
  if (o.seconds > 0.0) t.seconds = o.seconds;
  Fields p{{"tilt", exactNumber(t.tilt)}, {"seconds", exactNumber(t.seconds)},
           {"tilt_search", o.tilt_search ? "true" : "false"}};
  const Fields common = commonParameters(o);
  p.insert(p.end(), common.begin(), common.end());
  const bool search = o.tilt_search;
  return ConfigurationSweep(
      "tilt-release", modesOf(o, {BalanceMode::Open, BalanceMode::AngularVelocity}), o.sim, std::move(p),
      [t, search](ClosedLoop& loop, BalanceMode m, LoopResult& r) {
        TiltReleaseMetrics tm = tiltRelease(loop, m, t, &r);
        if (search) tm.largest_recoverable_tilt_rad = largestRecoverableTilt(loop, m, t);
        char head[32];
        std::snprintf(head, sizeof head, "tilt-release %-6s ", balanceModeName(m));
        return std::make_pair(toJson(tm), head + toJson(tm));
      });
}

ConfigurationSweep pushWalkSweep(const ExperimentCliOptions& o) {
  PushWalkOptions p;
  p.engine = o.engine;
  if (std::isfinite(o.impulse)) p.impulse = o.impulse;
  if (o.seconds > 0.0) p.seconds = o.seconds;
  Fields f{{"impulse", exactNumber(p.impulse)}, {"seconds", exactNumber(p.seconds)}};
  const Fields common = commonParameters(o);
  f.insert(f.end(), common.begin(), common.end());
  return ConfigurationSweep(
      "push-walk-on-spot",
      modesOf(o, {kBalanceModes.begin(), kBalanceModes.end()}), o.sim,
      std::move(f), [p](ClosedLoop& loop, BalanceMode m, LoopResult& r) {
        const PushWalkMetrics pm = pushWalkOnSpot(loop, m, p, &r);
        char line[160];
        std::snprintf(line, sizeof line, "push-walk-on-spot %-6s fell %d pace_recovery_time_s %s delays %zu",
                      balanceModeName(m), pm.fell ? 1 : 0,
                      jsonMetric(pm.pace_recovery_time_s < 0 ? NAN : pm.pace_recovery_time_s).c_str(),
                      pm.delays.size());
        return std::make_pair(toJson(pm), std::string(line));
      });
}

// ------------------------------------------------------------------ push-sweep

/// One run per envelope cell (envelopeTasks order).
class PushSweep final : public Sweep {
 public:
  PushSweep(const SimParameters& sim, EnvelopeOptions o, Fields common)
      : sim_(sim), o_(std::move(o)), tasks_(envelopeTasks(o_)), common_(std::move(common)) {}

  std::string name() const override { return "push-sweep"; }
  Fields parameters() const override {
    Fields f{{"phases", exactList(o_.phases)},
             {"resolution", exactNumber(o_.resolution)},
             {"max_impulse", exactNumber(o_.max_impulse)},
             {"conditions", conditionList(o_.conditions)},
             {"directions", directionList(o_.directions)},
             {"survive", exactNumber(o_.survive)},
             {"include_fixed", o_.include_fixed ? "true" : "false"},
             {"configurations", modeList(o_.modes)}};
    f.insert(f.end(), common_.begin(), common_.end());
    return f;
  }
  std::vector<std::string> runs() const override {
    std::vector<std::string> r;
    for (const EnvelopeTask& t : tasks_)
      r.push_back((t.condition.name.empty() ? "" : t.condition.name + "/") + directionName(t.direction) + "/" +
                  t.configuration + "/" + exactNumber(t.phase));
    return r;
  }
  int steps(std::size_t) const override { return envelopeCellSteps(o_); }
  const SimParameters& sim() const override { return sim_; }
  SweepResult run(std::size_t i, SweepWorker& w, const fs::path&) const override {
    const EnvelopeCell c = envelopeCell(w.loop(), tasks_[i], o_, [&w] { w.tick(); });
    SweepResult r;
    r.set("condition", c.condition);
    r.set("configuration", c.configuration);
    r.set("direction", c.direction);
    r.set("phase_s", c.phase_s);
    r.set("max_impulse_ns", c.max_impulse_ns);
    r.set("fall_impulse_ns", c.fall_impulse_ns);
    r.set("fell_unpushed", c.fell_unpushed ? "true" : "false");
    r.set("runs", static_cast<double>(c.runs));
    return r;
  }

 private:
  const SimParameters& sim_;
  EnvelopeOptions o_;
  std::vector<EnvelopeTask> tasks_;
  Fields common_;
};

Envelope envelopeOf(const std::vector<SweepResult>& results) {
  Envelope env;
  for (const SweepResult& r : results) {
    EnvelopeCell c;
    c.condition = r.text("condition");
    c.configuration = r.text("configuration");
    c.direction = r.text("direction");
    c.phase_s = r.number("phase_s");
    c.max_impulse_ns = r.number("max_impulse_ns");
    c.fall_impulse_ns = r.number("fall_impulse_ns");
    c.fell_unpushed = r.text("fell_unpushed") == "true";
    c.runs = static_cast<int>(r.number("runs"));
    env.runs += c.runs;
    env.cells.push_back(c);
  }
  return env;
}

void pushSweepReport(const std::vector<SweepResult>& results, const Fields&, const fs::path& out, bool figures) {
  const Envelope env = envelopeOf(results);
  writeTextFile(out / "envelope.json", envelopeJson(env));
  const std::string md = envelopeMarkdown(env);
  writeTextFile(out / "envelope.md", md);
  std::printf("%s", md.c_str());
  std::printf("%d pushes simulated\n", env.runs);
  // Data for the figure: one block per condition and direction (condition-major, the directions in their
  // order), one column per configuration, one row per phase (in the order the cells have them: --phases).
  const std::vector<std::string> conditions = env.conditions();
  std::vector<std::string> configs, directions;
  std::vector<double> phases;
  for (const EnvelopeCell& c : env.cells) {
    if (std::find(configs.begin(), configs.end(), c.configuration) == configs.end()) configs.push_back(c.configuration);
    if (std::find(directions.begin(), directions.end(), c.direction) == directions.end())
      directions.push_back(c.direction);
    if (c.configuration != "fixed" && std::find(phases.begin(), phases.end(), c.phase_s) == phases.end())
      phases.push_back(c.phase_s);
  }
  std::ostringstream dat;
  for (const std::string& cond : conditions)
    for (const std::string& dir : directions) {
      dat << "phase";
      for (const std::string& c : configs) dat << "," << c;
      dat << "\n";
      for (double ph : phases) {
        dat << ph;
        for (const std::string& c : configs) {
          double v = 0.0;
          for (const EnvelopeCell& cell : env.cells)
            if (cell.configuration == c && cell.direction == dir && (cell.condition.empty() || cell.condition == cond) &&
                (c == "fixed" || cell.phase_s == ph))
              v = cell.fell_unpushed ? NAN : cell.max_impulse_ns;
          if (std::isnan(v)) dat << ",NaN";  // fell before the push: gnuplot leaves the point out
          else dat << "," << v;
        }
        dat << "\n";
      }
      dat << "\n\n";
    }
  writeTextFile(out / "envelope.csv", dat.str());
  // No wall time here: metrics.json is the same bytes for every run of the same sweep, sharded or not.
  std::ostringstream metrics;
  metrics << "{\"scenario\": \"push-sweep\", \"runs\": " << env.runs;
  for (const char* num : {"both", "full"}) {
    metrics << ", \"" << num << "_over_open\": {";
    for (std::size_t i = 0; i < conditions.size(); ++i)
      metrics << (i ? ", " : "") << "\"" << conditions[i] << "\": " << jsonMetric(envelopeRatio(env, num, conditions[i]));
    metrics << "}";
  }
  metrics << "}\n";
  writeTextFile(out / "metrics.json", metrics.str());
  std::printf("  metrics: %s\n", (out / "metrics.json").string().c_str());
  if (!figures) return;
  // One panel per condition (row) and direction (column).
  std::string plot = "set multiplot layout " + std::to_string(conditions.size()) + "," +
                     std::to_string(directions.size()) +
                     " title 'Largest push survived (0.1 s at the torso CoM height)'\n"
                     "set xlabel 'push phase after the support exchange [s]'\nset ylabel 'impulse [N s]'\n"
                     "set yrange [0:*]\nset key bottom right\n";
  int idx = 0;
  for (const std::string& cond : conditions)
    for (const std::string& dir : directions)
      plot += "set title '" + cond + ": " +  // noenhanced: the _ of walk_0.2 is no subscript
              (dir == "support" || dir == "swing" ? "toward the " + dir + " side" : dir) + "' noenhanced\nplot for [i=2:" +
              std::to_string(configs.size() + 1) + "] '" + (out / "envelope.csv").string() + "' index " +
              std::to_string(idx++) + " using 1:i with linespoints lw 2\n";
  plot += "unset multiplot\n";
  runGnuplot(out, "envelope", "set terminal pngcairo size " + std::to_string(400 * directions.size() + 100) + "," +
                               std::to_string(330 * conditions.size() + 60) + " font ',9'\nset output '" +
                               (out / "envelope.png").string() + "'\n" + plot);
}

EnvelopeOptions envelopeOptions(const ExperimentCliOptions& o) {
  EnvelopeOptions e;
  e.engine = o.engine;
  e.threads = o.threads;
  e.progress = o.progress;
  if (o.has_balance) e.modes = {o.balance};
  if (!o.phases.empty()) e.phases = o.phases;
  if (!o.push_directions.empty()) e.directions = o.push_directions;
  if (!o.conditions.empty()) {
    e.conditions.clear();
    for (const std::string& c : o.conditions) e.conditions.push_back(parseEnvelopeCondition(c));
  }
  if (o.resolution > 0.0) e.resolution = o.resolution;
  if (o.survive > 0.0) {
    if (o.survive > 10.0) throw std::invalid_argument("--survive: push-sweep: must be in (0, 10] s");
    e.survive = o.survive;
  }
  return e;
}

SpeedSweepOptions speedSweepOptions(const ExperimentCliOptions& o) {
  SpeedSweepOptions s;
  s.engine = o.engine;
  if (o.has_balance) s.modes = {o.balance};
  if (!o.directions.empty()) s.directions = o.directions;
  if (o.survive > 0.0) s.hold = o.survive;
  if (o.resolution > 0.0) s.resolution_linear = o.resolution;
  if (o.resolution_angular > 0.0) s.resolution_angular = o.resolution_angular;
  validate(s);
  return s;
}

}  // namespace

Envelope pushEnvelope(const SimParameters& sim, const EnvelopeOptions& o) {
  const auto wall0 = std::chrono::steady_clock::now();
  const PushSweep sweep(sim, o, {});
  std::vector<SweepResult> results;
  for (auto& r : runSweep(sweep, Shard{}, o.threads, o.progress, ".")) results.push_back(std::move(r.second));
  Envelope env = envelopeOf(results);
  env.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return env;
}

bool isExperiment(const std::string& name) {
  return name == "tilt-release" || name == "push-walk-on-spot" || name == "push-sweep" || name == "model-sensitivity" ||
         name == "speed-sweep";
}

SweepReport experimentReport(const std::string& name) {
  if (name == "tilt-release") return tiltReleaseReport;
  if (name == "push-walk-on-spot") return pushWalkReport;
  if (name == "push-sweep") return pushSweepReport;
  if (name == "model-sensitivity") return modelSensitivityReport;
  if (name == "speed-sweep") return speedSweepReport;
  return {};
}

int runExperimentCli(const std::string& name, const ExperimentCliOptions& o) {
  if (!isExperiment(name)) throw std::invalid_argument("runExperimentCli: not an experiment: " + name);
  SweepRunOptions r;
  r.sharded = o.sharded;
  r.shard = o.shard;
  r.threads = o.threads;
  r.progress = o.progress;
  r.figures = o.figures;
  const fs::path out(o.out_dir);
  const SweepReport report = experimentReport(name);
  if (name == "tilt-release") runSweepTo(tiltReleaseSweep(o), report, r, out);
  else if (name == "push-walk-on-spot") runSweepTo(pushWalkSweep(o), report, r, out);
  else if (name == "push-sweep") runSweepTo(PushSweep(o.sim, envelopeOptions(o), commonParameters(o)), report, r, out);
  else if (name == "speed-sweep") runSweepTo(*makeSpeedSweep(o.sim, speedSweepOptions(o), commonParameters(o)), report, r, out);
  else {
    ModelSensitivityOptions m;
    m.variants_path = o.variants_path;
    m.sim_parameters_path = o.sim_parameters_path;
    m.seed = o.sim.seed;
    m.engine = o.engine;
    if (o.tilt > 0.0) m.tilt = o.tilt;
    m.tilt_seconds = o.seconds;
    m.push_seconds = o.seconds;
    m.scan = o.scan;
    Fields common = commonParameters(o);
    runSweepTo(ModelSensitivitySweep(m, std::move(common)), report, r, out);
  }
  return 0;
}

}  // namespace naowalk::sim
