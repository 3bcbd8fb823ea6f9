// naowalk::sim experiments (issue 6): see experiments.hpp.
#include "experiments.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>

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

std::vector<EnvelopeTask> envelopeTasks(const EnvelopeOptions& o) {
  if (!(o.resolution > 0.0) || !(o.max_impulse > o.resolution))
    throw std::invalid_argument("EnvelopeOptions: need resolution > 0 and max_impulse > resolution");
  std::vector<EnvelopeTask> tasks;
  for (LoopPush::Direction d : {LoopPush::Direction::Support, LoopPush::Direction::Swing}) {
    if (o.include_fixed) tasks.push_back({"fixed", d, 0.0});
    for (BalanceMode m : o.modes)
      for (double ph : o.phases) tasks.push_back({balanceModeName(m), d, ph});
  }
  return tasks;
}

int envelopeCellSteps(const EnvelopeOptions& o) {
  return 3 + static_cast<int>(std::ceil(std::log2(o.max_impulse / o.resolution)));
}

EnvelopeCell envelopeCell(ClosedLoop& loop, const EnvelopeTask& t, const EnvelopeOptions& o,
                          const std::function<void()>& tick) {
  EnvelopeCell cell;
  cell.configuration = t.configuration;
  cell.direction = t.direction == LoopPush::Direction::Support ? "support" : "swing";
  cell.phase_s = t.phase;
  auto survives = [&](double J) {
    const bool s = survivesPush(loop, t.configuration, t.direction, t.phase, J, o);
    ++cell.runs;
    if (tick) tick();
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
  return cell;
}

// ================================================================== output

std::string toJson(const TiltReleaseMetrics& m) {
  std::ostringstream s;
  s << "{\"configuration\": \"" << balanceModeName(m.balance) << "\", \"fell\": " << (m.fell ? "true" : "false")
    << ", \"tilt_rad\": " << jsonMetric(m.tilt_rad) << ", \"first_rebound_reduction\": " << jsonMetric(m.first_rebound_reduction)
    << ", \"fall_peak_rad_s\": " << jsonMetric(m.fall_peak) << ", \"rebound_peak_rad_s\": " << jsonMetric(m.rebound_peak)
    << ", \"settle_time_s\": " << (m.settle_time_s < 0.0 ? std::string("null") : jsonMetric(m.settle_time_s))
    << ", \"oscillations\": " << m.oscillations << ", \"largest_recoverable_tilt_rad\": "
    << (m.largest_recoverable_tilt_rad < 0.0 ? std::string("null") : jsonMetric(m.largest_recoverable_tilt_rad)) << "}";
  return s.str();
}

std::string toJson(const PushWalkMetrics& m) {
  std::ostringstream s;
  s << "{\"configuration\": \"" << balanceModeName(m.balance) << "\", \"fell\": " << (m.fell ? "true" : "false")
    << ", \"fall_time_s\": " << (m.fall_time_s < 0.0 ? std::string("null") : jsonMetric(m.fall_time_s))
    << ", \"push_impulse_ns\": " << jsonMetric(m.push_impulse_ns) << ", \"push_time_s\": " << jsonMetric(m.push_time_s)
    << ", \"pace_recovery_time_s\": "
    << (m.pace_recovery_time_s < 0.0 ? std::string("null") : jsonMetric(m.pace_recovery_time_s))
    << ", \"nominal_amplitude_m\": " << jsonMetric(m.nominal_amplitude_m) << ", \"delays\": [";
  for (std::size_t i = 0; i < m.delays.size(); ++i)
    s << (i ? ", " : "") << "{\"time_s\": " << jsonMetric(m.delays[i].time_s) << ", \"cycles\": " << m.delays[i].cycles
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
        s << (k ? ", " : "") << "\"" << key << "\": " << jsonMetric(cells[k]->max_impulse_ns);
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

}  // namespace naowalk::sim
