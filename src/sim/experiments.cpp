// naowalk::sim experiments (issue 6): see experiments.hpp.
#include "experiments.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace naowalk::sim {
namespace {

struct Lobe {
  int sign = 0;
  double start = 0.0;
  double peak = 0.0;
};

// Runs of one sign of the roll rate. A sample counts only above kLobeDeadband and at least `min_peak`:
// a lobe that never reaches min_peak is a wiggle, not motion, and the lobes of one sign on either side of
// it are one (a 0.05 rad/s bump right after the impact is not the rebound when 0.3 rad/s follows it).
std::vector<Lobe> lobes(const std::vector<LoopRow>& trace, double min_peak) {
  std::vector<Lobe> out;
  for (const LoopRow& r : trace) {
    const double w = r.roll_rate;
    const double a = std::fabs(w);
    if (!(a > kLobeDeadband && a >= min_peak)) continue;
    const int s = w > 0.0 ? 1 : -1;
    if (out.empty() || out.back().sign != s) out.push_back({s, r.time, 0.0});
    out.back().peak = std::max(out.back().peak, a);
  }
  return out;
}

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

const char* reasonName(int r) {
  switch (static_cast<DelayReason>(r)) {
    case DelayReason::EdgeBound: return "edge-bound";
    case DelayReason::HalfwayRule: return "halfway-rule";
    case DelayReason::CapReached: return "cap-reached";
    case DelayReason::None: break;
  }
  return "none";
}

}  // namespace

// ================================================================== experiment 1

TiltReleaseMetrics analyseTiltRelease(const LoopResult& run, double tilt, double rate_threshold,
                                      double flat_threshold) {
  TiltReleaseMetrics m;
  m.tilt_rad = tilt;
  m.fell = run.fell;
  const std::vector<Lobe> l = lobes(run.trace, rate_threshold);
  if (!l.empty()) m.fall_peak = l[0].peak;
  if (l.size() > 1) m.rebound_peak = l[1].peak;
  m.first_rebound_reduction = m.fall_peak > 0.0 ? 1.0 - m.rebound_peak / m.fall_peak : 0.0;
  m.oscillations = l.empty() ? 0 : static_cast<int>(l.size()) - 1;
  // Settled: the last sample that is not "still and flat" ends before the settle time.
  double last_unsettled = 0.0;
  for (const LoopRow& r : run.trace) {
    const bool flat = std::fabs(r.sole_roll[0]) < flat_threshold && std::fabs(r.sole_roll[1]) < flat_threshold &&
                      r.foot_force[0] > kFlatForce && r.foot_force[1] > kFlatForce;
    if (std::fabs(r.roll_rate) >= rate_threshold || !flat) last_unsettled = r.time;
  }
  const double end = run.trace.empty() ? 0.0 : run.trace.back().time;
  m.settle_time_s = (run.fell || last_unsettled >= end - 1e-9) ? -1.0 : last_unsettled;
  return m;
}

TiltReleaseMetrics tiltRelease(ClosedLoop& loop, BalanceMode mode, const TiltReleaseOptions& o,
                               LoopResult* out) {
  if (!(o.tilt > 0.0 && o.tilt <= 1.0)) throw std::invalid_argument("TiltReleaseOptions: tilt must be in (0, 1] rad");
  LoopConfig c;
  c.engine = o.engine;
  c.balance = mode;
  c.seconds = o.seconds;
  c.initial_roll = o.tilt;
  c.hold_open_loop = o.hold_open_loop;
  c.walk_start = -1.0;  // feet stay in place; the MPC holds the ZMP midway between the feet
  c.stop_after_fall = 0.0;
  LoopResult r = loop.run(c);
  TiltReleaseMetrics m = analyseTiltRelease(r, o.tilt, o.rate_threshold, o.flat_threshold);
  m.balance = mode;
  if (out) *out = std::move(r);
  return m;
}

double largestRecoverableTilt(ClosedLoop& loop, BalanceMode mode, TiltReleaseOptions o, double resolution,
                              double hi) {
  double lo = 0.0;
  o.tilt = hi;
  if (!tiltRelease(loop, mode, o).fell) return hi;
  while (hi - lo > resolution) {
    const double mid = 0.5 * (lo + hi);
    o.tilt = mid;
    (tiltRelease(loop, mode, o).fell ? hi : lo) = mid;
  }
  return lo;
}

// ================================================================== experiment 2

PushWalkMetrics analysePushWalk(const LoopResult& run, const PushWalkOptions& o, BalanceMode mode) {
  PushWalkMetrics m;
  m.balance = mode;
  m.fell = run.fell;
  m.fall_time_s = run.fall_time;
  m.push_impulse_ns = o.impulse;
  m.push_time_s = o.push_time;
  m.nominal_step_s = o.engine.planner.step_duration;
  m.exchanges = run.exchanges;

  // Delays: runs of consecutive delayed cycles with the same reason.
  for (std::size_t i = 0; i < run.trace.size(); ++i) {
    const LoopRow& r = run.trace[i];
    if (r.delay <= 0.0) continue;
    const std::string reason = reasonName(r.delay_reason);
    const bool continues = i > 0 && run.trace[i - 1].delay > 0.0 && !m.delays.empty() &&
                           m.delays.back().reason == reason;
    if (continues) ++m.delays.back().cycles;
    else m.delays.push_back({r.time, 1, reason});
  }

  // Per-step duration and one-gait-cycle lateral CoM amplitude.
  const std::vector<double>& e = run.exchanges;
  const std::size_t n = e.size();
  auto amplitude = [&](std::size_t i) {  // over [e_i, e_{i+2})
    double lo = 1e9, hi = -1e9;
    for (const LoopRow& r : run.trace)
      if (r.time >= e[i] && r.time < e[i + 2]) {
        lo = std::min(lo, r.com.y());
        hi = std::max(hi, r.com.y());
      }
    return hi >= lo ? 0.5 * (hi - lo) : 0.0;
  };
  double sum = 0.0;
  int count = 0;
  for (std::size_t i = 0; i + 2 < n; ++i)
    if (e[i] >= 1.0 && e[i + 2] <= o.push_time + 1e-9) {
      sum += amplitude(i);
      ++count;
    }
  m.nominal_amplitude_m = count > 0 ? sum / count : 0.0;
  if (run.fell || count == 0) return m;
  for (std::size_t i = 0; i + 4 < n; ++i) {
    if (e[i] < o.push_time - 1e-9) continue;
    bool regular = true;
    for (std::size_t j = i; j < i + 3 && regular; ++j) {
      const double d = e[j + 1] - e[j];
      regular = std::fabs(d - m.nominal_step_s) <= 0.010 + 1e-9 &&
                std::fabs(amplitude(j) - m.nominal_amplitude_m) <= 0.2 * m.nominal_amplitude_m;
    }
    if (regular) {
      m.pace_recovery_time_s = e[i] - o.push_time;
      break;
    }
  }
  return m;
}

PushWalkMetrics pushWalkOnSpot(ClosedLoop& loop, BalanceMode mode, const PushWalkOptions& o, LoopResult* out) {
  LoopConfig c;
  c.engine = o.engine;
  c.balance = mode;
  c.seconds = o.seconds;
  c.walk_start = 0.0;
  c.stop_after_fall = 0.5;
  LoopPush p;
  p.impulse = o.impulse;
  p.duration = o.duration;
  p.time = o.push_time;
  p.direction = LoopPush::Direction::Left;
  c.pushes.push_back(p);
  LoopResult r = loop.run(c);
  PushWalkMetrics m = analysePushWalk(r, o, mode);
  if (out) *out = std::move(r);
  return m;
}

// ================================================================== envelope

double Envelope::mean(const std::string& configuration, const std::string& direction) const {
  double s = 0.0;
  int n = 0;
  for (const EnvelopeCell& c : cells)
    if (c.configuration == configuration && (direction.empty() || c.direction == direction)) {
      s += c.max_impulse_ns;
      ++n;
    }
  return n > 0 ? s / n : 0.0;
}

bool survivesPush(ClosedLoop& loop, const std::string& configuration, LoopPush::Direction direction,
                  double phase, double impulse, const EnvelopeOptions& o) {
  LoopConfig c;
  c.engine = o.engine;
  c.record_trace = false;
  c.stop_after_fall = 0.0;
  LoopPush p;
  p.impulse = impulse;
  if (configuration == "fixed") {
    // The standing robot is symmetric: "support" = toward −y, "swing" = toward +y.
    c.fixed_pose = true;
    c.walk_start = -1.0;
    p.time = 0.5;
    p.direction = LoopPush::Direction::Left;
    if (direction == LoopPush::Direction::Support) p.impulse = -impulse;
    c.seconds = p.time + p.duration + o.survive;
  } else {
    BalanceMode mode = BalanceMode::Open;
    if (!parseBalanceMode(configuration.c_str(), mode))
      throw std::invalid_argument("survivesPush: unknown configuration " + configuration);
    c.balance = mode;
    c.walk_start = 0.0;
    p.time = o.earliest;
    p.after_exchange = true;
    p.phase = phase;
    p.direction = direction;
    // The exchange comes within one (possibly delayed) step of `earliest`.
    c.seconds = o.earliest + 0.6 + phase + o.survive;
  }
  c.pushes.push_back(p);
  return !loop.run(c).fell;
}

Envelope pushEnvelope(const SimParameters& sim, const EnvelopeOptions& o) {
  if (!(o.resolution > 0.0) || !(o.max_impulse > o.resolution))
    throw std::invalid_argument("EnvelopeOptions: need resolution > 0 and max_impulse > resolution");
  struct Task {
    std::string configuration;
    LoopPush::Direction direction;
    double phase;
  };
  std::vector<Task> tasks;
  for (LoopPush::Direction d : {LoopPush::Direction::Support, LoopPush::Direction::Swing}) {
    if (o.include_fixed) tasks.push_back({"fixed", d, 0.0});
    for (BalanceMode m : o.modes)
      for (double ph : o.phases) tasks.push_back({balanceModeName(m), d, ph});
  }
  Envelope env;
  env.cells.resize(tasks.size());
  const int per_task = 3 + static_cast<int>(std::ceil(std::log2(o.max_impulse / o.resolution)));
  const int expected = per_task * static_cast<int>(tasks.size());
  std::atomic<std::size_t> next{0};
  std::atomic<int> runs{0};
  std::mutex print;
  const auto wall0 = std::chrono::steady_clock::now();
  auto progress = [&]() {
    if (!o.progress) return;
    const int done = runs.load();
    const double f = std::min(1.0, static_cast<double>(done) / expected);
    const int width = 40, bar = static_cast<int>(f * width);
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    std::lock_guard<std::mutex> lock(print);
    std::fprintf(stderr, "\rpush-sweep [%.*s%*s] %3d%%  %d runs  %.0f s", bar,
                 "########################################", width - bar, "", static_cast<int>(100 * f), done, el);
    std::fflush(stderr);
  };
  auto worker = [&]() {
    ClosedLoop loop(sim);
    for (std::size_t i = next++; i < tasks.size(); i = next++) {
      const Task& t = tasks[i];
      EnvelopeCell cell;
      cell.configuration = t.configuration;
      cell.direction = t.direction == LoopPush::Direction::Support ? "support" : "swing";
      cell.phase_s = t.phase;
      auto survives = [&](double J) {
        const bool s = survivesPush(loop, t.configuration, t.direction, t.phase, J, o);
        ++cell.runs;
        ++runs;
        progress();
        return s;
      };
      // Bracket: grow from 1 N·s by doubling, then bisect (assumes survival is monotonic in J; the
      // reported value is the largest impulse seen to survive below the first fall).
      double lo = 0.0, hi = std::min(1.0, o.max_impulse);
      while (survives(hi)) {
        lo = hi;
        if (hi >= o.max_impulse) break;
        hi = std::min(2.0 * hi, o.max_impulse);
      }
      if (lo < hi) {
        while (hi - lo > o.resolution) {
          const double mid = 0.5 * (lo + hi);
          (survives(mid) ? lo : hi) = mid;
        }
      }
      cell.max_impulse_ns = lo;
      cell.fall_impulse_ns = hi;
      env.cells[i] = cell;
    }
  };
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const int n = std::max(1, std::min<int>(o.threads > 0 ? o.threads : static_cast<int>(hw), static_cast<int>(tasks.size())));
  std::vector<std::thread> pool;
  for (int i = 0; i < n; ++i) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  if (o.progress) std::fprintf(stderr, "\n");
  env.runs = runs.load();
  env.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return env;
}

// ================================================================== output

std::string toJson(const TiltReleaseMetrics& m) {
  std::ostringstream s;
  s << "{\"configuration\": \"" << balanceModeName(m.balance) << "\", \"fell\": " << (m.fell ? "true" : "false")
    << ", \"tilt_rad\": " << num(m.tilt_rad) << ", \"first_rebound_reduction\": " << num(m.first_rebound_reduction)
    << ", \"fall_peak_rad_s\": " << num(m.fall_peak) << ", \"rebound_peak_rad_s\": " << num(m.rebound_peak)
    << ", \"settle_time_s\": " << (m.settle_time_s < 0.0 ? std::string("null") : num(m.settle_time_s))
    << ", \"oscillations\": " << m.oscillations << ", \"largest_recoverable_tilt_rad\": "
    << (m.largest_recoverable_tilt_rad < 0.0 ? std::string("null") : num(m.largest_recoverable_tilt_rad)) << "}";
  return s.str();
}

std::string toJson(const PushWalkMetrics& m) {
  std::ostringstream s;
  s << "{\"configuration\": \"" << balanceModeName(m.balance) << "\", \"fell\": " << (m.fell ? "true" : "false")
    << ", \"fall_time_s\": " << (m.fall_time_s < 0.0 ? std::string("null") : num(m.fall_time_s))
    << ", \"push_impulse_ns\": " << num(m.push_impulse_ns) << ", \"push_time_s\": " << num(m.push_time_s)
    << ", \"pace_recovery_time_s\": "
    << (m.pace_recovery_time_s < 0.0 ? std::string("null") : num(m.pace_recovery_time_s))
    << ", \"nominal_amplitude_m\": " << num(m.nominal_amplitude_m) << ", \"delays\": [";
  for (std::size_t i = 0; i < m.delays.size(); ++i)
    s << (i ? ", " : "") << "{\"time_s\": " << num(m.delays[i].time_s) << ", \"cycles\": " << m.delays[i].cycles
      << ", \"reason\": \"" << m.delays[i].reason << "\"}";
  s << "]}";
  return s.str();
}

std::string envelopeJson(const Envelope& e) {
  std::map<std::string, std::map<std::string, std::vector<const EnvelopeCell*>>> by;
  std::vector<std::string> order;
  for (const EnvelopeCell& c : e.cells) {
    if (!by.count(c.configuration)) order.push_back(c.configuration);
    by[c.configuration][c.direction].push_back(&c);
  }
  std::ostringstream s;
  s << "{";
  for (std::size_t i = 0; i < order.size(); ++i) {
    s << (i ? ",\n " : "\n ") << "\"" << order[i] << "\": {";
    int d = 0;
    for (const char* dir : {"support", "swing"}) {
      s << (d++ ? ", " : "") << "\"" << dir << "\": {";
      const auto& cells = by[order[i]][dir];
      for (std::size_t k = 0; k < cells.size(); ++k) {
        char key[16];
        std::snprintf(key, sizeof key, "%.2f", cells[k]->phase_s);
        s << (k ? ", " : "") << "\"" << key << "\": " << num(cells[k]->max_impulse_ns);
      }
      s << "}";
    }
    s << "}";
  }
  s << "\n}\n";
  return s.str();
}

std::string envelopeMarkdown(const Envelope& e) {
  std::vector<double> phases;
  std::vector<std::string> configs;
  for (const EnvelopeCell& c : e.cells) {
    if (c.configuration != "fixed" && std::find(phases.begin(), phases.end(), c.phase_s) == phases.end())
      phases.push_back(c.phase_s);
    if (std::find(configs.begin(), configs.end(), c.configuration) == configs.end())
      configs.push_back(c.configuration);
  }
  std::sort(phases.begin(), phases.end());
  std::ostringstream s;
  char buf[64];
  s << "| configuration | direction |";
  for (double p : phases) {
    std::snprintf(buf, sizeof buf, " %.2f s |", p);
    s << buf;
  }
  s << " mean |\n|---|---|";
  for (std::size_t i = 0; i < phases.size(); ++i) s << "---|";
  s << "---|\n";
  for (const std::string& cfg : configs)
    for (const char* dir : {"support", "swing"}) {
      s << "| " << cfg << " | " << dir << " |";
      for (double p : phases) {
        double v = -1.0;
        for (const EnvelopeCell& c : e.cells)
          if (c.configuration == cfg && c.direction == dir && (cfg == "fixed" || c.phase_s == p)) v = c.max_impulse_ns;
        std::snprintf(buf, sizeof buf, " %.2f |", v);
        s << buf;
      }
      std::snprintf(buf, sizeof buf, " %.2f |\n", e.mean(cfg, dir));
      s << buf;
    }
  const double open = e.mean("open"), both = e.mean("both");
  if (open > 0.0) {
    std::snprintf(buf, sizeof buf, "\nboth / open (mean over phases and directions): %.2f", both / open);
    s << buf;
    for (const char* dir : {"support", "swing"}) {
      const double o = e.mean("open", dir);
      std::snprintf(buf, sizeof buf, "; %s: %.2f", dir, o > 0.0 ? e.mean("both", dir) / o : 0.0);
      s << buf;
    }
    s << "\n";
  }
  return s.str();
}

// ================================================================== naowalk-sim entry point

namespace {

void writeFile(const std::filesystem::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + p.string());
}

void writeTrace(const std::filesystem::path& p, const LoopResult& r) {
  std::ofstream f(p);
  writeTraceCsv(f, r.trace);
  if (!f) throw std::runtime_error("cannot write " + p.string());
}

// gnuplot on an inline script (no files to find at run time); false if gnuplot is missing or fails.
bool gnuplot(const std::filesystem::path& dir, const std::string& name, const std::string& script) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) return false;
  const std::filesystem::path gp = dir / (name + ".gp");
  writeFile(gp, "set terminal pngcairo size 900,520 font ',10'\nset output '" + (dir / (name + ".png")).string() +
                    "'\nset datafile separator ','\nset key autotitle columnhead\nset grid\n" + script);
  const std::string cmd = "gnuplot '" + gp.string() + "' 1>&2";
  return std::system(cmd.c_str()) == 0;
}

std::string csvPath(const std::filesystem::path& dir, BalanceMode m) {
  return (dir / (std::string("trace_") + balanceModeName(m) + ".csv")).string();
}

/// The per-configuration loop of tilt-release and push-walk-on-spot, written once: for each configuration
/// `run(loop, mode, trace)` gives its metrics and trace (one ClosedLoop for all, as the runs are
/// independent of each other), the trace goes to trace_<configuration>.csv, `line(metrics)` is printed; then
/// metrics.json's text: the last configuration's metrics at the top level (the one with the controller —
/// avc / both — when all ran, else the one given), every configuration's under "configurations".
template <class Metrics, class Run, class Line>
std::string runConfigurations(const char* scenario, const std::vector<BalanceMode>& modes,
                              const std::filesystem::path& out, const SimParameters& sim, Run run, Line line) {
  ClosedLoop loop(sim);
  std::vector<Metrics> ms;
  for (BalanceMode m : modes) {
    LoopResult r;
    ms.push_back(run(loop, m, r));
    writeTrace(csvPath(out, m), r);
    line(ms.back());
  }
  const std::string j = toJson(ms.back());
  std::ostringstream metrics;
  metrics << "{\"scenario\": \"" << scenario << "\", " << j.substr(1, j.size() - 2) << ", \"configurations\": {";
  for (std::size_t i = 0; i < ms.size(); ++i)
    metrics << (i ? ", " : "") << "\"" << balanceModeName(ms[i].balance) << "\": " << toJson(ms[i]);
  metrics << "}}\n";
  return metrics.str();
}

std::string tiltReleaseCli(const ExperimentCliOptions& o, const std::filesystem::path& out) {
  std::vector<BalanceMode> modes{BalanceMode::Open, BalanceMode::AngularVelocity};
  if (o.has_balance) modes = {o.balance};
  TiltReleaseOptions t;
  t.engine = o.engine;
  if (o.tilt > 0.0) t.tilt = o.tilt;
  if (o.seconds > 0.0) t.seconds = o.seconds;
  const std::string metrics = runConfigurations<TiltReleaseMetrics>(
      "tilt-release", modes, out, o.sim,
      [&](ClosedLoop& loop, BalanceMode m, LoopResult& r) {
        TiltReleaseMetrics tm = tiltRelease(loop, m, t, &r);
        if (o.tilt_search) tm.largest_recoverable_tilt_rad = largestRecoverableTilt(loop, m, t);
        return tm;
      },
      [](const TiltReleaseMetrics& m) {
        std::printf("tilt-release %-6s %s\n", balanceModeName(m.balance), toJson(m).c_str());
      });
  if (o.figures) {
    std::string plot = "set title 'Tilt and release: torso roll rate (paper Fig. 6)'\nset xlabel 'time after release [s]'\n"
                       "set ylabel 'roll rate [rad/s]'\nplot ";
    for (std::size_t i = 0; i < modes.size(); ++i)
      plot += std::string(i ? ", " : "") + "'" + csvPath(out, modes[i]) + "' using 'time':'roll_rate' with lines lw 2 title '" +
              balanceModeName(modes[i]) + "'";
    gnuplot(out, "roll_rate", plot + "\n");
  }
  return metrics;
}

std::string pushWalkCli(const ExperimentCliOptions& o, const std::filesystem::path& out) {
  std::vector<BalanceMode> modes{BalanceMode::Open, BalanceMode::AngularVelocity, BalanceMode::StepTiming,
                                 BalanceMode::Both};
  if (o.has_balance) modes = {o.balance};
  PushWalkOptions p;
  p.engine = o.engine;
  if (std::isfinite(o.impulse)) p.impulse = o.impulse;
  if (o.seconds > 0.0) p.seconds = o.seconds;
  const std::string metrics = runConfigurations<PushWalkMetrics>(
      "push-walk-on-spot", modes, out, o.sim,
      [&](ClosedLoop& loop, BalanceMode m, LoopResult& r) { return pushWalkOnSpot(loop, m, p, &r); },
      [](const PushWalkMetrics& m) {
        std::printf("push-walk-on-spot %-6s fell %d pace_recovery_time_s %s delays %zu\n", balanceModeName(m.balance),
                    m.fell ? 1 : 0, num(m.pace_recovery_time_s < 0 ? NAN : m.pace_recovery_time_s).c_str(),
                    m.delays.size());
      });
  if (o.figures) {
    std::string plot = "set multiplot layout " + std::to_string(modes.size()) + ",1 title 'Push while walking on the spot: lateral CoM (paper Fig. 8)'\n"
                       "set ylabel 'y [m]'\nset yrange [-0.12:0.12]\n";
    for (BalanceMode m : modes)
      plot += std::string("set title '") + balanceModeName(m) + "'\nplot '" + csvPath(out, m) +
              "' using 'time':'com_y' with lines lw 2 title 'measured', '' using 'time':'com_cmd_y' with lines title 'commanded'\n";
    plot += "unset multiplot\n";
    gnuplot(out, "com_lateral", "set terminal pngcairo size 900," + std::to_string(220 * modes.size() + 80) + " font ',9'\nset output '" +
                                    (out / "com_lateral.png").string() + "'\n" + plot);
    const BalanceMode tm = modes.back();
    gnuplot(out, "step_timing",
            "set title 'Step timing signals, " + std::string(balanceModeName(tm)) + " (paper Fig. 7)'\nset xlabel 'time [s]'\n"
            "set ylabel 'time [s]'\nset yrange [0:0.3]\nset xrange [2:5]\nplot '" + csvPath(out, tm) +
            "' using 'time':'time_to_exchange' with lines lw 2 title 'scheduled time to exchange', '' using 'time':'dt_s_min' "
            "with lines title 'dt_smin', '' using 'time':(column('delay')*10) with impulses title 'delay (x10)'\n");
  }
  return metrics;
}

std::string pushSweepCli(const ExperimentCliOptions& o, const std::filesystem::path& out) {
  std::ostringstream metrics;
  EnvelopeOptions e;
  e.engine = o.engine;
  e.threads = o.threads;
  if (o.has_balance) e.modes = {o.balance};
  const Envelope env = pushEnvelope(o.sim, e);
  writeFile(out / "envelope.json", envelopeJson(env));
  const std::string md = envelopeMarkdown(env);
  writeFile(out / "envelope.md", md);
  std::printf("%s", md.c_str());
  std::printf("%d runs, %.0f s wall\n", env.runs, env.wall_seconds);
  // Data for the figure: one block per direction, one column per configuration.
  std::vector<std::string> configs;
  for (const EnvelopeCell& c : env.cells)
    if (std::find(configs.begin(), configs.end(), c.configuration) == configs.end()) configs.push_back(c.configuration);
  std::ostringstream dat;
  for (const char* dir : {"support", "swing"}) {
    dat << "phase";
    for (const std::string& c : configs) dat << "," << c;
    dat << "\n";
    for (double ph : e.phases) {
      dat << ph;
      for (const std::string& c : configs) {
        double v = 0.0;
        for (const EnvelopeCell& cell : env.cells)
          if (cell.configuration == c && cell.direction == dir && (c == "fixed" || cell.phase_s == ph)) v = cell.max_impulse_ns;
        dat << "," << v;
      }
      dat << "\n";
    }
    dat << "\n\n";
  }
  writeFile(out / "envelope.csv", dat.str());
  metrics << "{\"scenario\": \"push-sweep\", \"runs\": " << env.runs << ", \"wall_seconds\": " << num(env.wall_seconds)
          << ", \"both_over_open\": " << num(env.mean("open") > 0 ? env.mean("both") / env.mean("open") : NAN) << "}\n";
  if (o.figures) {
    std::string plot = "set multiplot layout 1,2 title 'Largest lateral push survived (0.1 s at the torso CoM height)'\n"
                       "set xlabel 'push phase after the support exchange [s]'\nset ylabel 'impulse [N s]'\nset yrange [0:*]\nset key bottom right\n";
    int idx = 0;
    for (const char* dir : {"support", "swing"}) {
      plot += std::string("set title 'toward the ") + dir + " side'\nplot for [i=2:" + std::to_string(configs.size() + 1) + "] '" +
              (out / "envelope.csv").string() + "' index " + std::to_string(idx++) + " using 1:i with linespoints lw 2\n";
    }
    plot += "unset multiplot\n";
    gnuplot(out, "envelope", "set terminal pngcairo size 1000,450 font ',10'\nset output '" + (out / "envelope.png").string() +
                                 "'\n" + plot);
  }
  return metrics.str();
}

}  // namespace

bool isExperiment(const std::string& name) {
  return name == "tilt-release" || name == "push-walk-on-spot" || name == "push-sweep";
}

int runExperimentCli(const std::string& name, const ExperimentCliOptions& o) {
  namespace fs = std::filesystem;
  if (!isExperiment(name)) throw std::invalid_argument("runExperimentCli: not an experiment: " + name);
  const fs::path out(o.out_dir);
  fs::create_directories(out);
  const std::string metrics = name == "tilt-release"        ? tiltReleaseCli(o, out)
                              : name == "push-walk-on-spot" ? pushWalkCli(o, out)
                                                            : pushSweepCli(o, out);
  writeFile(out / "metrics.json", metrics);
  std::printf("  metrics: %s\n", (out / "metrics.json").string().c_str());
  return 0;
}

}  // namespace naowalk::sim
