// naowalk::sim speed sweep: directions, the bisection of one cell, the Sweep (speed_sweep.hpp). The report
// is in speed_report.cpp.
#include "speed_sweep.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace naowalk::sim {
namespace {

constexpr WalkDirection kDirections[] = {WalkDirection::Forward, WalkDirection::Backward, WalkDirection::Left,
                                         WalkDirection::Right,   WalkDirection::TurnLeft, WalkDirection::TurnRight};

std::string exactList(const std::vector<std::string>& v) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + v[i];
  return s;
}

}  // namespace

const char* walkDirectionName(WalkDirection d) noexcept {
  switch (d) {
    case WalkDirection::Forward: return "forward";
    case WalkDirection::Backward: return "backward";
    case WalkDirection::Left: return "left";
    case WalkDirection::Right: return "right";
    case WalkDirection::TurnLeft: return "turn_left";
    case WalkDirection::TurnRight: return "turn_right";
  }
  return "?";
}

bool parseWalkDirection(const std::string& text, WalkDirection& out) {
  for (WalkDirection d : kDirections)
    if (text == walkDirectionName(d)) {
      out = d;
      return true;
    }
  return false;
}

std::vector<WalkDirection> allWalkDirections() { return {std::begin(kDirections), std::end(kDirections)}; }

bool isTurn(WalkDirection d) { return d == WalkDirection::TurnLeft || d == WalkDirection::TurnRight; }

double directionBound(WalkDirection d, const SpeedBox& b) {
  switch (d) {
    case WalkDirection::Forward: return b.forward;
    case WalkDirection::Backward: return b.backward;
    case WalkDirection::Left:
    case WalkDirection::Right: return b.sideways;
    case WalkDirection::TurnLeft:
    case WalkDirection::TurnRight: return b.turn;
  }
  return 0.0;
}

WalkRequest directionRequest(WalkDirection d, double v) {
  switch (d) {
    case WalkDirection::Forward: return WalkRequest::velocity(v, 0.0, 0.0);
    case WalkDirection::Backward: return WalkRequest::velocity(-v, 0.0, 0.0);
    case WalkDirection::Left: return WalkRequest::velocity(0.0, v, 0.0);
    case WalkDirection::Right: return WalkRequest::velocity(0.0, -v, 0.0);
    case WalkDirection::TurnLeft: return WalkRequest::velocity(0.0, 0.0, v);
    case WalkDirection::TurnRight: return WalkRequest::velocity(0.0, 0.0, -v);
  }
  return WalkRequest::stand();
}

std::vector<BalanceMode> allBalanceModes() { return {kBalanceModes.begin(), kBalanceModes.end()}; }

void validate(const SpeedSweepOptions& o) {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("speed-sweep: " + what);
  };
  need(!o.modes.empty(), "give at least one configuration");
  need(!o.directions.empty(), "give at least one direction");
  need(std::isfinite(o.steady_from) && o.steady_from >= 0.0, "steady_from must be >= 0 s");
  need(std::isfinite(o.hold) && o.hold >= o.steady_from + 1.0 && o.hold <= 120.0,
       "--survive (the hold time) must be in [" + exactNumber(o.steady_from + 1.0) +
           ", 120] s: the achieved speed is measured from " + exactNumber(o.steady_from) + " s on");
  need(std::isfinite(o.resolution_linear) && o.resolution_linear > 0.0, "the linear resolution must be > 0 m/s");
  need(std::isfinite(o.resolution_angular) && o.resolution_angular > 0.0, "the angular resolution must be > 0 rad/s");
  need(std::isfinite(o.box_factor) && o.box_factor > 0.0 && o.box_factor <= 4.0, "box_factor must be in (0, 4]");
}

SpeedLimit speedLimit(ClosedLoop& loop, BalanceMode mode, WalkDirection d, const SpeedSweepOptions& o,
                      const std::function<void()>& tick) {
  SpeedLimit cell;
  cell.configuration = balanceModeName(mode);
  cell.direction = walkDirectionName(d);
  cell.upper_bracket = o.box_factor * directionBound(d, speedBox(o.engine.planner));
  const double resolution = isTurn(d) ? o.resolution_angular : o.resolution_linear;
  LoopConfig c;
  c.engine = o.engine;
  c.balance = mode;
  c.seconds = o.hold;
  c.walk_start = 0.0;
  c.stop_after_fall = 0.0;
  auto survives = [&](double v) {
    c.walk = directionRequest(d, v);
    const LoopResult r = loop.run(c);
    ++cell.trials;
    if (tick) tick();
    if (!r.fell) cell.achieved = strideVelocity(r.trace, o.steady_from, o.hold);
    return !r.fell;
  };
  double lo = 0.0, hi = cell.upper_bracket;
  if (hi > 0.0 && survives(hi)) {
    cell.at_box = true;
    lo = hi;
  } else {
    // The achieved speed belongs to lo: keep the last surviving trial's, drop a failed one's.
    WalkVelocity at_lo;
    // A relative margin: 0.32 m/s halved three times is 0.04 up to rounding, which must not cost a fourth trial.
    while (hi - lo > resolution * (1.0 + 1e-9)) {
      const double mid = 0.5 * (lo + hi);
      if (survives(mid)) {
        lo = mid;
        at_lo = cell.achieved;
      } else {
        hi = mid;
      }
    }
    cell.achieved = at_lo;
    cell.fall_speed = hi;
  }
  cell.max_speed = lo;
  return cell;
}

namespace {

/// One run per cell, configurations outer, directions inner.
class SpeedSweep final : public Sweep {
 public:
  SpeedSweep(const SimParameters& sim, SpeedSweepOptions o, Fields common)
      : sim_(sim), o_(std::move(o)), common_(std::move(common)) {
    validate(o_);
  }

  std::string name() const override { return "speed-sweep"; }
  Fields parameters() const override {
    std::vector<std::string> modes, dirs;
    for (BalanceMode m : o_.modes) modes.push_back(balanceModeName(m));
    for (WalkDirection d : o_.directions) dirs.push_back(walkDirectionName(d));
    Fields f{{"configurations", exactList(modes)},
             {"directions", exactList(dirs)},
             {"hold", exactNumber(o_.hold)},
             {"steady_from", exactNumber(o_.steady_from)},
             {"resolution_linear", exactNumber(o_.resolution_linear)},
             {"resolution_angular", exactNumber(o_.resolution_angular)},
             {"box_factor", exactNumber(o_.box_factor)}};
    f.insert(f.end(), common_.begin(), common_.end());
    return f;
  }
  std::vector<std::string> runs() const override {
    std::vector<std::string> r;
    for (BalanceMode m : o_.modes)
      for (WalkDirection d : o_.directions) r.push_back(std::string(balanceModeName(m)) + "/" + walkDirectionName(d));
    return r;
  }
  int steps(std::size_t i) const override {
    const WalkDirection d = o_.directions[i % o_.directions.size()];
    const double bound = o_.box_factor * directionBound(d, speedBox(o_.engine.planner));
    const double res = isTurn(d) ? o_.resolution_angular : o_.resolution_linear;
    return 1 + (bound > res ? static_cast<int>(std::ceil(std::log2(bound / res) - 1e-9)) : 0);
  }
  const SimParameters& sim() const override { return sim_; }
  SweepResult run(std::size_t i, SweepWorker& w, const std::filesystem::path&) const override {
    const BalanceMode m = o_.modes[i / o_.directions.size()];
    const WalkDirection d = o_.directions[i % o_.directions.size()];
    const SpeedLimit c = speedLimit(w.loop(), m, d, o_, [&w] { w.tick(); });
    SweepResult r;
    r.set("configuration", c.configuration);
    r.set("direction", c.direction);
    r.set("upper_bracket", c.upper_bracket);
    r.set("max_speed", c.max_speed);
    r.set("fall_speed", c.fall_speed);
    r.set("at_box", c.at_box ? "true" : "false");
    r.set("trials", static_cast<double>(c.trials));
    r.set("measured", c.achieved.valid ? "true" : "false");
    const double nan = std::numeric_limits<double>::quiet_NaN();
    r.set("achieved_vx", c.achieved.valid ? c.achieved.vx : nan);
    r.set("achieved_vy", c.achieved.valid ? c.achieved.vy : nan);
    r.set("achieved_vtheta", c.achieved.valid ? c.achieved.vtheta : nan);
    return r;
  }

 private:
  const SimParameters& sim_;
  SpeedSweepOptions o_;
  Fields common_;
};

}  // namespace

std::unique_ptr<Sweep> makeSpeedSweep(const SimParameters& sim, const SpeedSweepOptions& o, Fields common) {
  return std::make_unique<SpeedSweep>(sim, o, std::move(common));
}

}  // namespace naowalk::sim
