// The built-in scenarios of naowalk-sim (naowalk/sim/scenario.hpp) and the names of their parts.
#include "naowalk/sim/scenario.hpp"

#include "scenario_detail.hpp"

#include <Eigen/Core>

#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace naowalk::sim {

const char* actionName(ScenarioEvent::Action a) noexcept {
  switch (a) {
    case ScenarioEvent::Action::WalkOnSpot: return "walk-on-spot";
    case ScenarioEvent::Action::Move: return "move";
    case ScenarioEvent::Action::MoveToward: return "move-toward";
    case ScenarioEvent::Action::Stop: return "stop";
    case ScenarioEvent::Action::Balance: return "balance";
    case ScenarioEvent::Action::WakeUp: return "wake-up";
    case ScenarioEvent::Action::Rest: return "rest";
  }
  return "?";
}

namespace detail {

const char* directionName(PushSpec::Direction d) {
  switch (d) {
    case PushSpec::Direction::Left: return "left";
    case PushSpec::Direction::Support: return "support";
    case PushSpec::Direction::Swing: return "swing";
    case PushSpec::Direction::Forward: return "forward";
    case PushSpec::Direction::Backward: return "backward";
  }
  return "?";
}

}  // namespace detail

namespace {

/// Reproducible draws (std::mt19937_64 is specified exactly; the uniform numbers are made by hand so the sequence
/// does not depend on the standard library's distribution implementations).
class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0));
  }

 private:
  std::mt19937_64 rng_;
};

/// The default engine's speed box, for the built-in list (naowalk-sim draws the run's own from its engine).
SpeedBox defaultSpeedBox() { return speedBox(WalkingEngine::Parameters{}.planner); }

ScenarioEvent event(double t, ScenarioEvent::Action a, double vx = 0.0, double vy = 0.0, double vt = 0.0) {
  ScenarioEvent e;
  e.time = t;
  e.action = a;
  e.vx = vx;
  e.vy = vy;
  e.vtheta = vt;
  return e;
}

/// A velocity event with (vx, vy, vθ) drawn uniformly from [lo, hi] per component. The draws are sequenced θ, y,
/// x: function arguments are evaluated in an unspecified order, and the order GCC used (right to left) is kept so
/// that every seed measured so far stays the same scenario.
ScenarioEvent drawnEvent(double t, ScenarioEvent::Action a, Draw& draw, const Eigen::Vector3d& lo,
                         const Eigen::Vector3d& hi) {
  const double vt = draw.uniform(lo.z(), hi.z());
  const double vy = draw.uniform(lo.y(), hi.y());
  const double vx = draw.uniform(lo.x(), hi.x());
  return event(t, a, vx, vy, vt);
}

}  // namespace

std::vector<std::string> builtinScenarioNames() {
  return {"stand", "walk-on-spot", "walk", "push-stand", "tilt-release", "push-walk-on-spot", "soak", "random-walk"};
}

Scenario builtinScenario(const std::string& name) {
  Scenario s;
  s.name = name;
  using A = ScenarioEvent::Action;
  if (name == "stand") {
    s.description = "the module standing still";
    s.seconds = 5.0;
  } else if (name == "walk-on-spot") {
    s.description = "the module walking on the spot from t = 0";
    s.seconds = 6.0;
    s.events.push_back(event(0.0, A::WalkOnSpot));
  } else if (name == "walk") {
    s.description = "the module walking forward at 0.05 m/s from t = 0";
    s.seconds = 8.0;
    s.events.push_back(event(0.0, A::Move, 0.05));
  } else if (name == "push-stand") {
    s.description = "fixed standing pose held by the servos (no controller), pushed sideways at 0.5 s";
    s.controller = Scenario::Controller::Fixed;
    s.seconds = 4.0;
    PushSpec p;
    p.impulse = 2.0;
    p.time = 0.5;
    s.pushes.push_back(p);
  } else if (name == "tilt-release") {
    s.description = "the module standing, released tilted 0.1 rad onto the outer edge of the right sole";
    s.seconds = 4.0;
    s.initial_roll = 0.1;
  } else if (name == "push-walk-on-spot") {
    s.description = "walking on the spot, a lateral push of 1 N s at 2.5 s (paper Figs. 7 and 8)";
    s.seconds = 6.0;
    s.events.push_back(event(0.0, A::WalkOnSpot));
    PushSpec p;
    p.impulse = 1.0;
    p.time = 2.5;
    s.pushes.push_back(p);
  } else if (name == "soak") {
    s = soakScenario(3600.0, 1, defaultSpeedBox());
  } else if (name == "random-walk") {
    s = randomWalkScenario(600.0, 1, defaultSpeedBox());
  } else {
    std::string known;
    for (const std::string& n : builtinScenarioNames()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown scenario '" + name + "' (built-in: " + known +
                                "; or a scenario file *.json / *.ini)");
  }
  return s;
}

Scenario soakScenario(double seconds, std::uint64_t seed, const SpeedBox& box) {
  Draw draw(seed);
  auto uniform = [&draw](double lo, double hi) { return draw.uniform(lo, hi); };
  Scenario s;
  s.name = "soak";
  s.balance = BalanceMode::Full;  // the default configuration, the one the push envelope limits below are of
  s.description = "soak: random walking on the spot, velocity requests in the whole speed box, pauses and "
                  "sub-envelope pushes";
  s.seconds = seconds;
  using A = ScenarioEvent::Action;
  for (double t = 0.0; t < seconds;) {
    const double u = uniform(0.0, 1.0);
    if (u < 0.4) s.events.push_back(event(t, A::WalkOnSpot));
    else if (u < 0.85)
      s.events.push_back(drawnEvent(t, A::Move, draw, {-box.backward, -box.sideways, -box.turn},
                                    {box.forward, box.sideways, box.turn}));
    else s.events.push_back(event(t, A::Stop));
    t += uniform(5.0, 20.0);
  }
  // Pushes in the four directions of the envelope, up to 80 % of full's weakest cell in that direction over both
  // conditions and every phase (tools/experiments/results/envelope.md: support 1.72, swing 2.12, forward 3.59,
  // backward 1.47 N·s), at random times, not closer than 6 s to each other (issue 14 item 7).
  struct Limit {
    PushSpec::Direction direction;
    double impulse;
  };
  constexpr Limit kLimits[] = {{PushSpec::Direction::Support, 1.72}, {PushSpec::Direction::Swing, 2.12},
                               {PushSpec::Direction::Forward, 3.59}, {PushSpec::Direction::Backward, 1.47}};
  for (double t = uniform(6.0, 12.0); t < seconds - 2.0; t += uniform(6.0, 12.0)) {
    PushSpec p;
    p.time = t;
    const Limit& l = kLimits[std::min<std::size_t>(3, static_cast<std::size_t>(uniform(0.0, 4.0)))];
    p.impulse = uniform(0.3, 0.8) * l.impulse;
    p.direction = l.direction;
    p.height = 0.043;  // the torso CoM height, as the envelope was measured
    s.pushes.push_back(p);
  }
  s.stop_after_fall = 1.0;
  return s;
}

Scenario randomWalkScenario(double seconds, std::uint64_t seed, const SpeedBox& box) {
  Draw draw(seed);
  Scenario s;
  s.name = "random-walk";
  s.balance = BalanceMode::Both;  // the configuration the field walk is measured in (issue 13)
  s.description = "seeded random velocity requests (move, move-toward) in the whole speed box every 0.5-3 s, ~10 % stops";
  s.seconds = seconds;
  using A = ScenarioEvent::Action;
  // moveToward's x = −1 is the forward maximum backwards (the module's scale), which the planner clips: drawing
  // x from −backward/forward keeps the normalised requests inside the box too.
  const double back = box.forward > 0.0 ? box.backward / box.forward : 0.0;
  for (double t = 0.0; t < seconds; t += draw.uniform(0.5, 3.0)) {
    const double u = draw.uniform(0.0, 1.0);
    const bool toward = draw.uniform(0.0, 1.0) < 0.5;
    const A a = toward ? A::MoveToward : A::Move;
    if (u < 0.05) s.events.push_back(event(t, A::Stop));
    else if (u < 0.10) s.events.push_back(event(t, a));  // a zero request: stops as well (NAOqi convention)
    else if (toward)
      s.events.push_back(drawnEvent(t, a, draw, {-back, -1.0, -1.0}, {1.0, 1.0, 1.0}));
    else
      s.events.push_back(drawnEvent(t, a, draw, {-box.backward, -box.sideways, -box.turn},
                                    {box.forward, box.sideways, box.turn}));
  }
  s.stop_after_fall = 1.0;
  return s;
}

}  // namespace naowalk::sim
