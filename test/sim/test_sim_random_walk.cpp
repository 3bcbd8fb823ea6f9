// The random walk (issue 13, scenario.hpp): seeded random move / move-toward requests every 0.5–3 s anywhere in
// the engine's speed box, combinations included, about 10 % stops; reproducible from the seed. A short run through
// the module counts its requests and answers every packet.
#include "check.hpp"

#if NAOWALK_SIM_HAS_SERVER
#include "naowalk/sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

using namespace naowalk;
using namespace naowalk::sim;

namespace {

SpeedBox defaultBox() { return speedBox(WalkingEngine::Parameters{}.planner); }

bool sameEvents(const Scenario& a, const Scenario& b) {
  if (a.events.size() != b.events.size()) return false;
  for (std::size_t i = 0; i < a.events.size(); ++i) {
    const ScenarioEvent &x = a.events[i], &y = b.events[i];
    if (x.time != y.time || x.action != y.action || x.vx != y.vx || x.vy != y.vy || x.vtheta != y.vtheta) return false;
  }
  return true;
}

}  // namespace

TEST_CASE(requests_fill_the_speed_box_at_random_intervals) {
  const SpeedBox box = defaultBox();
  const Scenario s = randomWalkScenario(600.0, 3, box);
  CHECK(s.name == "random-walk");
  CHECK_EQ(s.seconds, 600.0);
  CHECK(s.pushes.empty());
  CHECK(sameEvents(s, randomWalkScenario(600.0, 3, box)));
  CHECK(!sameEvents(s, randomWalkScenario(600.0, 4, box)));
  CHECK_GT(s.events.size(), 300u);  // 600 s / 1.75 s on average ≈ 343
  CHECK_EQ(s.events.front().time, 0.0);
  using A = ScenarioEvent::Action;
  int stops = 0, moves = 0, towards = 0, combined = 0;
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  for (std::size_t i = 0; i < s.events.size(); ++i) {
    const ScenarioEvent& e = s.events[i];
    CHECK_LT(e.time, 600.0);
    if (i > 0) {
      CHECK_GE(e.time - s.events[i - 1].time, 0.5);
      CHECK_LE(e.time - s.events[i - 1].time, 3.0);
    }
    const bool zero = e.vx == 0.0 && e.vy == 0.0 && e.vtheta == 0.0;
    if (e.action == A::Stop || zero) {
      ++stops;
      continue;
    }
    CHECK(e.action == A::Move || e.action == A::MoveToward);
    // As velocities: move-toward's normalised values scaled like the module does (x, y, θ = ±1: the box's forward,
    // sideways and turn speeds).
    const bool toward = e.action == A::MoveToward;
    (toward ? towards : moves)++;
    const double v[3] = {toward ? e.vx * box.forward : e.vx, toward ? e.vy * box.sideways : e.vy,
                         toward ? e.vtheta * box.turn : e.vtheta};
    CHECK(v[0] >= -box.backward - 1e-12 && v[0] <= box.forward + 1e-12);
    CHECK_LE(std::fabs(v[1]), box.sideways + 1e-12);
    CHECK_LE(std::fabs(v[2]), box.turn + 1e-12);
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], v[k]), hi[k] = std::max(hi[k], v[k]);
    if (v[0] > 0.5 * box.forward && std::fabs(v[2]) > 0.5 * box.turn) ++combined;
  }
  const double n = static_cast<double>(s.events.size());
  std::printf("random walk, 600 s, seed 3: %zu requests: %d move, %d move-toward, %d stops (%.1f %%), %d fast forward "
              "+ fast turn\n", s.events.size(), moves, towards, stops, 100.0 * stops / n, combined);
  CHECK_GT(stops / n, 0.05);
  CHECK_LT(stops / n, 0.16);
  CHECK_GT(moves, 100);
  CHECK_GT(towards, 100);
  CHECK_GT(combined, 5);
  CHECK_GT(hi[0], 0.95 * box.forward);
  CHECK_LT(lo[0], -0.95 * box.backward);
  CHECK_GT(hi[1], 0.95 * box.sideways);
  CHECK_LT(lo[1], -0.95 * box.sideways);
  CHECK_GT(hi[2], 0.95 * box.turn);
  CHECK_LT(lo[2], -0.95 * box.turn);
  // Another box scales the requests with it.
  SpeedBox half = box;
  half.forward *= 0.5;
  for (const ScenarioEvent& e : randomWalkScenario(600.0, 3, half).events)
    if (e.action == A::Move) CHECK_LE(e.vx, half.forward);
}

TEST_CASE(built_in_and_a_short_run_through_the_module) {
  const std::vector<std::string> names = builtinScenarioNames();
  CHECK(std::find(names.begin(), names.end(), "random-walk") != names.end());
  const Scenario b = builtinScenario("random-walk");
  CHECK_EQ(b.seconds, 600.0);
  CHECK(sameEvents(b, randomWalkScenario(600.0, 1, defaultBox())));

  Scenario s = randomWalkScenario(12.0, 7, defaultBox());
  RunOptions o;
  o.sim = loadSimParameters(defaultParametersPath());
  const RunResult r = runScenario(s, o);
  std::size_t due = 0;  // the requests whose time came before the run ended (a fall ends it early)
  for (const ScenarioEvent& e : s.events)
    if (e.time <= r.trace.back().time + 1e-9) ++due;
  std::printf("random walk 12 s, seed 7: %llu requests, fell %d, missed answers %llu, torso at (%.3f, %.3f, %.3f)\n",
              static_cast<unsigned long long>(r.requests), r.fell, static_cast<unsigned long long>(r.missed_answers),
              r.torso_end.x, r.torso_end.y, r.torso_end.theta);
  CHECK_EQ(r.requests, due);
  CHECK_GE(r.requests, 1u);  // the first at t = 0
  CHECK_EQ(r.missed_answers, 0u);
  CHECK_EQ(r.module_watchdog, 0u);
  CHECK(r.has_odometry);
}

TEST_CASE(a_minute_of_the_random_walk_holds_with_the_p1_speed_region) {
  // Regression of issue 13's random walk, in the default configuration `full`: seed 12 holds the minute with the
  // default p = 1 speed region (footstep_planner.hpp). It fell at 13.8 s with p = 2 until the planner's turning
  // stance; since then p = 2 holds the first minute of seeds 1–16 here, and tells the regions apart only over
  // 600 s (naowalk-sim --scenario random-walk --seed N, seeds 1–8: p = 2 fell in 7, after 69–486 s; p = 1 in none),
  // too long for a unit test.
  RunOptions o;
  o.sim = loadSimParameters(defaultParametersPath());
  Scenario s = randomWalkScenario(60.0, 12, defaultBox());
  s.balance = BalanceMode::Full;
  const RunResult held = runScenario(s, o);
  std::printf("random walk 60 s, seed 12 (%s): fell %d, missed answers %llu\n", balanceModeName(s.balance), held.fell,
              static_cast<unsigned long long>(held.missed_answers));
  CHECK(!held.fell);
  CHECK_EQ(held.missed_answers, 0u);
}

#endif  // without the module library there is no closed loop to test

NAOWALK_TEST_MAIN()
