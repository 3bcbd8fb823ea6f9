// The soak in small (issue 7; the hour-long one is tools/soak.sh): 2 minutes of simulated time, lock-step, random
// walking on the spot, velocity requests in the engine's whole speed box (issue 13) and pauses, sub-envelope
// pushes in the four directions (issue 14), random control-endpoint traffic. Zero falls, zero missed answers, no NaN /
// out-of-limit command, the log complete.
#include "fault_support.hpp"

#include "../../src/sim/property_tree_json.hpp"  // Boost's JSON parser without the placeholder message

#include <cmath>
#include <map>

using namespace faulttest;

namespace {

/// The default engine's speed box, as naowalk-sim passes it.
SpeedBox box() { return speedBox(WalkingEngine::Parameters{}.planner); }

/// Full's weakest cell per direction over every condition and phase of the committed envelope, to 0.01 N·s as
/// envelope.md prints it: the soak's push limits must be these (re-measure the soak when the envelope changes).
std::map<PushSpec::Direction, double> weakestFullCells() {
  boost::property_tree::ptree t;
  boost::property_tree::read_json("../tools/experiments/results/envelope.json", t);  // tests run in test/
  const std::map<std::string, PushSpec::Direction> names{{"support", PushSpec::Direction::Support},
                                                         {"swing", PushSpec::Direction::Swing},
                                                         {"forward", PushSpec::Direction::Forward},
                                                         {"backward", PushSpec::Direction::Backward}};
  std::map<PushSpec::Direction, double> weakest;
  for (const auto& [condition, configurations] : t)
    for (const auto& [direction, phases] : configurations.get_child("full"))
      for (const auto& [phase, cell] : phases)
        if (const auto v = cell.get_value_optional<double>()) {  // null: fell unpushed
          const PushSpec::Direction d = names.at(direction);
          weakest[d] = weakest.count(d) ? std::min(weakest[d], *v) : *v;
        }
  // Half-way cases to even, as printf rounds the exact binary value (1.625 prints 1.62).
  for (auto& [d, v] : weakest) v = std::nearbyint(v * 100.0) / 100.0;
  return weakest;
}

}  // namespace

TEST_CASE(two_minutes_of_random_walking_pushes_and_control_traffic) {
  const Scenario s = soakScenario(120.0, 2, box());
  CHECK_GE(s.pushes.size(), 10u);
  CHECK_GE(s.events.size(), 6u);
  RunOptions o = options();
  o.control_traffic_period = 0.01;
  std::uint64_t rows = 0;
  o.on_row = [&](const TraceRow&) { ++rows; };
  const Run r = run(s, "soak-short", o);
  checkInvariants(r);  // finite, in-limit commands; every packet answered; log complete
  CHECK_EQ(rows, 12000u);
  CHECK(!r.result.fell);
  CHECK_EQ(r.result.module_status.falls, 0u);
  CHECK_EQ(r.result.missed_answers, 0u);
  CHECK_GT(r.result.control_lines, 100u);
  CHECK_EQ(r.result.control_failures, 0u);
  std::printf("  %zu pushes, %llu control lines, VmRSS %ld -> %ld kB\n", r.result.pushes.size(),
              (unsigned long long)r.result.control_lines, r.result.rss_start_kb, r.result.rss_end_kb);
}

TEST_CASE(the_soak_scenario_is_reproducible_and_below_the_envelope) {
  const Scenario a = soakScenario(600.0, 5, box()), b = soakScenario(600.0, 5, box()),
                 c = soakScenario(600.0, 6, box());
  CHECK_EQ(a.pushes.size(), b.pushes.size());
  CHECK(a.pushes.size() != c.pushes.size() || a.pushes.front().impulse != c.pushes.front().impulse);
  // 30–80 % of full's weakest envelope cell per direction (the committed envelope.json; today support 1.81,
  // swing 2.12, forward 3.28, backward 1.62 N·s).
  std::map<PushSpec::Direction, double> limit = weakestFullCells();
  CHECK_EQ(limit.size(), 4u);
  std::map<PushSpec::Direction, int> count;
  for (std::size_t i = 0; i < a.pushes.size(); ++i) {
    CHECK_EQ(a.pushes[i].impulse, b.pushes[i].impulse);
    CHECK(limit.count(a.pushes[i].direction) == 1);
    const double l = limit[a.pushes[i].direction];
    CHECK_LE(a.pushes[i].impulse, 0.8 * l + 1e-12);
    CHECK_GE(a.pushes[i].impulse, 0.3 * l - 1e-12);
    if (i > 0) CHECK_GE(a.pushes[i].time - a.pushes[i - 1].time, 6.0);
    ++count[a.pushes[i].direction];
  }
  for (const auto& [d, n] : count) CHECK_GT(n, 3);
  CHECK_EQ(count.size(), 4u);
  // The velocity requests stay in the speed box and fill it: each axis reaches beyond 3/4 of its limit both ways,
  // and combinations (forward and turning at once) occur.
  const SpeedBox sb = box();
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  int moves = 0, forward_turning = 0;
  for (const ScenarioEvent& e : a.events) {
    if (e.action != ScenarioEvent::Action::Move) continue;
    ++moves;
    CHECK(e.vx >= -sb.backward && e.vx <= sb.forward);
    CHECK_LE(std::fabs(e.vy), sb.sideways);
    CHECK_LE(std::fabs(e.vtheta), sb.turn);
    const double v[3] = {e.vx, e.vy, e.vtheta};
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], v[k]), hi[k] = std::max(hi[k], v[k]);
    if (e.vx > 0.5 * sb.forward && std::fabs(e.vtheta) > 0.5 * sb.turn) ++forward_turning;
  }
  CHECK_GT(moves, 10);
  CHECK_GT(hi[0], 0.75 * sb.forward);
  CHECK_LT(lo[0], -0.75 * sb.backward);
  CHECK_GT(hi[1], 0.75 * sb.sideways);
  CHECK_LT(lo[1], -0.75 * sb.sideways);
  CHECK_GT(hi[2], 0.75 * sb.turn);
  CHECK_LT(lo[2], -0.75 * sb.turn);
  CHECK_GT(forward_turning, 0);
}

NAOWALK_TEST_MAIN()
