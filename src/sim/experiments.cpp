// naowalk::sim experiments (issue 6): see experiments.hpp.
#include "experiments.hpp"
#include "pace_recovery.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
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

  // The regular pace (pace_recovery.hpp).
  const PaceRecovery pace = paceRecovery(run.exchanges, run.trace, o.push_time, m.nominal_step_s, run.fell);
  m.nominal_amplitude_m = pace.nominal_amplitude_m;
  m.pace_recovery_time_s = pace.recovery_time_s;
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

EnvelopeCondition parseEnvelopeCondition(const std::string& name) {
  EnvelopeCondition c;
  if (name == "spot") {
    c.earliest = kSpotConditionEarliest;
    return c;
  }
  const std::string prefix = "walk_";
  char* end = nullptr;
  const double v = name.compare(0, prefix.size(), prefix) == 0 ? std::strtod(name.c_str() + prefix.size(), &end) : NAN;
  if (!end || *end != '\0' || end == name.c_str() + prefix.size() || !(v > 0.0 && v <= 0.5))
    throw std::invalid_argument("--conditions: '" + name + "' is not spot or walk_V (V: forward speed in (0, 0.5] m/s)");
  char canonical[32];
  std::snprintf(canonical, sizeof canonical, "walk_%g", v);  // walk_0.20 and walk_0.2 are one condition
  c.name = canonical;
  c.vx = v;
  c.earliest = kWalkConditionEarliest;
  return c;
}

std::vector<EnvelopeCondition> defaultEnvelopeConditions() {
  return {parseEnvelopeCondition("spot"), parseEnvelopeCondition("walk_0.2")};
}

double Envelope::mean(const std::string& configuration, const std::string& direction,
                      const std::string& condition) const {
  double s = 0.0;
  int n = 0;
  for (const EnvelopeCell& c : cells)
    if (c.configuration == configuration && (direction.empty() || c.direction == direction) &&
        (condition.empty() || c.condition.empty() || c.condition == condition) && !c.fell_unpushed) {
      s += c.max_impulse_ns;
      ++n;
    }
  return n > 0 ? s / n : NAN;
}

std::vector<std::string> Envelope::conditions() const {
  std::vector<std::string> out;
  for (const EnvelopeCell& c : cells)
    if (!c.condition.empty() && std::find(out.begin(), out.end(), c.condition) == out.end()) out.push_back(c.condition);
  return out;
}

bool survivesPush(ClosedLoop& loop, const EnvelopeTask& t, double impulse, const EnvelopeOptions& o,
                  bool* fell_unpushed) {
  LoopConfig c;
  c.engine = o.engine;
  c.record_trace = false;
  c.stop_after_fall = 0.0;
  LoopPush p;
  p.impulse = impulse;
  p.direction = t.direction;
  if (t.configuration == "fixed") {
    // The standing robot is symmetric laterally: "support" = toward −y, "swing" = toward +y. Sagittal pushes
    // keep their direction (it has no steps, so no support side, but a front and a back).
    c.fixed_pose = true;
    c.walk_start = -1.0;
    p.time = 0.5;
    if (t.direction == LoopPush::Direction::Support || t.direction == LoopPush::Direction::Swing) {
      p.direction = LoopPush::Direction::Left;
      if (t.direction == LoopPush::Direction::Support) p.impulse = -impulse;
    }
    c.seconds = p.time + p.duration + o.survive;
  } else {
    BalanceMode mode = BalanceMode::Open;
    if (!parseBalanceMode(t.configuration.c_str(), mode))
      throw std::invalid_argument("survivesPush: unknown configuration " + t.configuration);
    c.balance = mode;
    c.walk_start = 0.0;
    if (t.condition.vx > 0.0) c.walk = WalkRequest::velocity(t.condition.vx, 0.0, 0.0);
    p.time = t.condition.earliest;
    p.after_exchange = true;
    p.phase = t.phase;
    // The exchange comes within one (possibly delayed) step of `earliest`.
    c.seconds = t.condition.earliest + 0.6 + t.phase + o.survive;
  }
  c.pushes.push_back(p);
  const LoopResult r = loop.run(c);
  if (fell_unpushed)
    *fell_unpushed = r.fell && (r.applied_pushes.empty() || r.fall_time <= r.applied_pushes.front().first + 1e-9);
  return !r.fell;
}

namespace {

// Each entry of `v` once (what `name` lists: the option that gave it).
template <class T, class Name>
void requireDistinct(const std::vector<T>& v, const char* option, Name name) {
  if (v.empty()) throw std::invalid_argument(std::string("EnvelopeOptions: ") + option + ": give at least one");
  for (std::size_t i = 0; i < v.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (name(v[i]) == name(v[j]))
        throw std::invalid_argument(std::string("EnvelopeOptions: ") + option + ": " + name(v[i]) + " is given twice");
}

}  // namespace

std::vector<EnvelopeTask> envelopeTasks(const EnvelopeOptions& o) {
  if (!(o.resolution > 0.0) || !(o.max_impulse > o.resolution))
    throw std::invalid_argument("EnvelopeOptions: need resolution > 0 and max_impulse > resolution");
  requireDistinct(o.conditions, "conditions", [](const EnvelopeCondition& c) { return c.name; });
  requireDistinct(o.directions, "directions", [](LoopPush::Direction d) { return std::string(directionName(d)); });
  requireDistinct(o.modes, "configurations", [](BalanceMode m) { return std::string(balanceModeName(m)); });
  requireDistinct(o.phases, "phases", [](double ph) { return std::to_string(ph); });
  for (LoopPush::Direction d : o.directions)
    if (d == LoopPush::Direction::Left)
      throw std::invalid_argument("EnvelopeOptions: directions: left is not an envelope direction "
                                  "(support, swing, forward, backward)");
  std::vector<EnvelopeTask> tasks;
  for (std::size_t ci = 0; ci < o.conditions.size(); ++ci)
    for (LoopPush::Direction d : o.directions) {
      if (o.include_fixed && ci == 0) tasks.push_back({EnvelopeCondition{"", 0.0, 0.0}, "fixed", d, 0.0});
      for (BalanceMode m : o.modes)
        for (double ph : o.phases) tasks.push_back({o.conditions[ci], balanceModeName(m), d, ph});
    }
  return tasks;
}

int envelopeCellSteps(const EnvelopeOptions& o) {
  return 3 + static_cast<int>(std::ceil(std::log2(o.max_impulse / o.resolution)));
}

EnvelopeCell envelopeCell(ClosedLoop& loop, const EnvelopeTask& t, const EnvelopeOptions& o,
                          const std::function<void()>& tick) {
  EnvelopeCell cell;
  cell.condition = t.condition.name;
  cell.configuration = t.configuration;
  cell.direction = directionName(t.direction);
  cell.phase_s = t.phase;
  bool fell_unpushed = false;
  auto survives = [&](double J) {
    const bool s = survivesPush(loop, t, J, o, &fell_unpushed);
    ++cell.runs;
    if (tick) tick();
    return s;
  };
  // Bracket: grow from 1 N·s by doubling, then bisect (assumes survival is monotonic in J; the
  // reported value is the largest impulse seen to survive below the first fall).
  double lo = 0.0, hi = std::min(1.0, o.max_impulse);
  bool survived = survives(hi);
  // A fall before the push ends the cell: every impulse falls the same way (the runs are one until the push),
  // and 0 N·s would read as "survives no push".
  cell.fell_unpushed = fell_unpushed;
  if (cell.fell_unpushed) return cell;
  while (survived) {
    lo = hi;
    if (hi >= o.max_impulse) break;
    hi = std::min(2.0 * hi, o.max_impulse);
    survived = survives(hi);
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

namespace {

// What the envelope's tables iterate over, in the cells' order: configurations (the fixed pose first when it
// ran), directions, and the phases of the walking configurations (sorted: the table's columns).
struct EnvelopeAxes {
  std::vector<std::string> conditions, configurations, directions;
  std::vector<double> phases;
};

EnvelopeAxes axesOf(const Envelope& e) {
  EnvelopeAxes a;
  a.conditions = e.conditions();
  auto add = [](std::vector<std::string>& v, const std::string& x) {
    if (std::find(v.begin(), v.end(), x) == v.end()) v.push_back(x);
  };
  for (const EnvelopeCell& c : e.cells) {
    add(a.configurations, c.configuration);
    add(a.directions, c.direction);
    if (c.configuration != "fixed" && std::find(a.phases.begin(), a.phases.end(), c.phase_s) == a.phases.end())
      a.phases.push_back(c.phase_s);
  }
  std::sort(a.phases.begin(), a.phases.end());
  return a;
}

/// A table entry: "%.2f", "–" for no number (NaN: nothing to average or divide by).
std::string numberText(double v) {
  if (std::isnan(v)) return "–";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  return buf;
}

std::string impulseText(const EnvelopeCell& c) { return c.fell_unpushed ? "fell" : numberText(c.max_impulse_ns); }

/// The cells of one row of a condition's table (the fixed pose's under every condition).
std::vector<const EnvelopeCell*> rowCells(const Envelope& e, const std::string& condition,
                                          const std::string& configuration, const std::string& direction) {
  std::vector<const EnvelopeCell*> out;
  for (const EnvelopeCell& c : e.cells)
    if (c.configuration == configuration && c.direction == direction &&
        (c.condition.empty() || c.condition == condition))
      out.push_back(&c);
  return out;
}

}  // namespace

double envelopeRatio(const Envelope& e, const std::string& numerator, const std::string& condition,
                     const std::string& direction) {
  const double open = e.mean("open", direction, condition);
  return open > 0.0 ? e.mean(numerator, direction, condition) / open : NAN;  // NaN > 0 is false
}

std::string envelopeJson(const Envelope& e) {
  const EnvelopeAxes a = axesOf(e);
  std::ostringstream s;
  s << "{";
  for (std::size_t ci = 0; ci < a.conditions.size(); ++ci) {
    s << (ci ? ",\n " : "\n ") << "\"" << a.conditions[ci] << "\": {";
    for (std::size_t i = 0; i < a.configurations.size(); ++i) {
      s << (i ? ",\n  " : "\n  ") << "\"" << a.configurations[i] << "\": {";
      for (std::size_t d = 0; d < a.directions.size(); ++d) {
        s << (d ? ", " : "") << "\"" << a.directions[d] << "\": {";
        const auto cells = rowCells(e, a.conditions[ci], a.configurations[i], a.directions[d]);
        for (std::size_t k = 0; k < cells.size(); ++k) {
          char key[16];
          std::snprintf(key, sizeof key, "%.2f", cells[k]->phase_s);
          s << (k ? ", " : "") << "\"" << key << "\": " << (cells[k]->fell_unpushed ? "null" : jsonMetric(cells[k]->max_impulse_ns));
        }
        s << "}";
      }
      s << "}";
    }
    s << "\n }";
  }
  s << "\n}\n";
  return s.str();
}

std::string envelopeMarkdown(const Envelope& e) {
  const EnvelopeAxes a = axesOf(e);
  std::ostringstream s;
  char buf[96];
  for (const std::string& cond : a.conditions) {
    bool fell = false;  // some cell's walk fell before its push
    s << (cond == a.conditions.front() ? "" : "\n") << "### " << cond << "\n\n| configuration | direction |";
    for (double p : a.phases) {
      std::snprintf(buf, sizeof buf, " %.2f s |", p);
      s << buf;
    }
    s << " mean |\n|---|---|";
    for (std::size_t i = 0; i < a.phases.size(); ++i) s << "---|";
    s << "---|\n";
    for (const std::string& cfg : a.configurations)
      for (const std::string& dir : a.directions) {
        s << "| " << cfg << " | " << dir << " |";
        const auto cells = rowCells(e, cond, cfg, dir);
        for (double p : a.phases) {
          const EnvelopeCell* cell = nullptr;
          for (const EnvelopeCell* c : cells)
            if (cfg == "fixed" || c->phase_s == p) cell = c;
          s << " " << (cell ? impulseText(*cell) : "–") << " |";
        }
        s << " " << numberText(e.mean(cfg, dir, cond)) << " |\n";
        for (const EnvelopeCell* c : cells) fell = fell || c->fell_unpushed;
      }
    if (fell) s << "\nfell: the robot fell before the push, walking unpushed (no envelope; left out of the means)\n";
    // Against the fixed pose: how much the walking robot takes relative to the one that only stands.
    if (std::find(a.configurations.begin(), a.configurations.end(), "fixed") != a.configurations.end()) {
      s << "\nmean / fixed pose's mean in the same direction:\n\n| configuration |";
      for (const std::string& dir : a.directions) s << " " << dir << " |";
      s << " all |\n|---|";
      for (std::size_t i = 0; i <= a.directions.size(); ++i) s << "---|";
      s << "\n";
      for (const std::string& cfg : a.configurations) {
        if (cfg == "fixed") continue;
        s << "| " << cfg << " |";
        std::vector<std::string> cols = a.directions;
        cols.push_back("");
        for (const std::string& dir : cols) {
          const double f = e.mean("fixed", dir, cond);
          s << " " << numberText(f > 0.0 ? e.mean(cfg, dir, cond) / f : NAN) << " |";
        }
        s << "\n";
      }
    }
    for (const char* num : {"both", "full"}) {
      if (!(e.mean("open", "", cond) > 0.0) ||
          std::find(a.configurations.begin(), a.configurations.end(), num) == a.configurations.end())
        continue;
      s << "\n" << num << " / open (mean over phases and directions): " << numberText(envelopeRatio(e, num, cond));
      for (const std::string& dir : a.directions) s << "; " << dir << ": " << numberText(envelopeRatio(e, num, cond, dir));
      s << "\n";
    }
  }
  return s.str();
}

}  // namespace naowalk::sim
