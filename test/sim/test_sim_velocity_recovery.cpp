// velocity_recovery_time_s (issue 14; src/sim/walk_velocity.hpp velocityRecoveryTime, scenario metrics.json): on
// synthetic traces, no simulation. A walk at 0.2 m/s with a step sway, slowed or pushed aside after a push, is
// back within 10 % once the stride-centred mean velocity stays within it for 0.5 s; its forward and sideways
// components each on their own (VelocityComponent) tell a slowed walk from a sideways drift.
#include "check.hpp"

#include "naowalk/sim/scenario.hpp"

#include "../../src/sim/walk_velocity.hpp"

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

using namespace naowalk;
using namespace naowalk::sim;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Row {
  double time = 0.0;
  Pose2 torso;
};

/// 100 Hz, `seconds` long: forward at `v` m/s along a heading `yaw`, a lateral sway of 1 cm with the 0.5 s
/// stride (cancels over a stride), and from `slow_from` to `slow_to` only `slow_factor` of the speed.
std::vector<Row> walk(double v, double seconds, double slow_from = 1e9, double slow_to = 1e9, double slow_factor = 1.0,
                      double yaw = 0.0) {
  std::vector<Row> rows;
  double s = 0.0;  // distance along the heading
  for (int i = 0; i <= static_cast<int>(std::lround(seconds * 100.0)); ++i) {
    const double t = 0.01 * i;
    if (i > 0) s += 0.01 * v * ((t > slow_from && t <= slow_to) ? slow_factor : 1.0);
    const double side = 0.01 * std::sin(2.0 * kPi * t / 0.5);
    Row r;
    r.time = t;
    r.torso = Pose2{std::cos(yaw) * s - std::sin(yaw) * side, std::sin(yaw) * s + std::cos(yaw) * side, yaw};
    rows.push_back(r);
  }
  return rows;
}

/// The number after "key": in a metrics.json text (NaN if the key is missing or null).
double jsonValue(const std::string& text, const std::string& key) {
  const std::size_t at = text.find("\"" + key + "\": ");
  if (at == std::string::npos) return std::nan("");
  const std::string rest = text.substr(at + key.size() + 4);
  return rest.rfind("null", 0) == 0 ? std::nan("") : std::stod(rest);
}

}  // namespace

TEST_CASE(a_steady_walk_is_within_the_request_at_once) {
  const std::vector<Row> rows = walk(0.2, 6.0);
  CHECK_NEAR(velocityRecoveryTime(rows, 3.0, 0.2, 0.0, 0.0), 0.0, 1e-9);
  // Along another heading: the velocity is the robot's own (vx forward), not the world's.
  CHECK_NEAR(velocityRecoveryTime(walk(0.2, 6.0, 1e9, 1e9, 1.0, 1.0), 3.0, 0.2, 0.0, 0.0), 0.0, 1e-9);
  // 15 % too slow throughout: never.
  CHECK_EQ(velocityRecoveryTime(rows, 3.0, 0.2 / 0.85, 0.0, 0.0), -1.0);
}

TEST_CASE(a_slowed_walk_recovers_when_the_centred_stride_is_back) {
  // From 3.0 to 4.0 s at 20 % of the speed, then 0.2 m/s again. The stride centred on t (±0.25 s) covers slow
  // time until t = 4.25 s; it is within 10 % (mean ≥ 0.18 m/s) once at most 1/8 of it is slow (0.8 · f ≤ 0.1):
  // t ≥ 4.25 − 0.0625 = 4.1875 s, the first row 4.19 s; from the push end at 3.0 s: 1.19 s.
  const std::vector<Row> rows = walk(0.2, 8.0, 3.0, 4.0, 0.2);
  CHECK_NEAR(velocityRecoveryTime(rows, 3.0, 0.2, 0.0, 0.0), 1.19, 0.011);
  // Slowed only: the forward component is what is late, the sideways one is within the tolerance at once.
  CHECK_NEAR(velocityRecoveryTime(rows, 3.0, 0.2, 0.0, 0.0, VelocityComponent::Forward), 1.19, 0.011);
  CHECK_NEAR(velocityRecoveryTime(rows, 3.0, 0.2, 0.0, 0.0, VelocityComponent::Sideways), 0.0, 1e-9);
  // The trace ends before the hold does: never (0.5 s hold + the half stride after 4.19 s: 4.94 s).
  const std::vector<Row> short_rows = walk(0.2, 4.9, 3.0, 4.0, 0.2);
  CHECK_EQ(velocityRecoveryTime(short_rows, 3.0, 0.2, 0.0, 0.0), -1.0);
  // Nothing to be within 10 % of: a zero request.
  CHECK_EQ(velocityRecoveryTime(rows, 3.0, 0.0, 0.0, 0.0), -1.0);
}

TEST_CASE(a_sideways_drift_counts_against_the_request) {
  // Pushed aside: 0.1 m/s to the left on top of the walk from 3.0 to 3.5 s (‖error‖ 0.1 > 0.02 m/s).
  std::vector<Row> rows = walk(0.2, 8.0);
  double drift = 0.0;
  for (Row& r : rows) {
    if (r.time > 3.0 && r.time <= 3.5 + 1e-9) drift += 0.01 * 0.1;
    r.torso.y += drift;
  }
  // The centred stride holds ≤ 0.1 s of drift (≤ 0.02 m/s mean) from t ≥ 3.65 s on (0.25 s window edge + 0.1 s).
  CHECK_NEAR(velocityRecoveryTime(rows, 3.0, 0.2, 0.0, 0.0), 0.65, 0.011);
  // The drift is sideways: the forward speed never left the request, the sideways component takes the 0.65 s.
  CHECK_NEAR(velocityRecoveryTime(rows, 3.0, 0.2, 0.0, 0.0, VelocityComponent::Forward), 0.0, 1e-9);
  CHECK_NEAR(velocityRecoveryTime(rows, 3.0, 0.2, 0.0, 0.0, VelocityComponent::Sideways), 0.65, 0.011);
}

TEST_CASE(a_scenario_result_takes_the_request_in_force_at_the_push_end) {
  RunResult r;
  ScenarioEvent move;
  move.time = 0.0;
  move.action = ScenarioEvent::Action::Move;
  move.vx = 0.2;
  ScenarioEvent balance;
  balance.time = 1.0;
  balance.action = ScenarioEvent::Action::Balance;  // leaves the request as it is
  r.scenario.events = {move, balance};
  for (const Row& w : walk(0.2, 8.0, 3.1, 4.1, 0.2)) {
    TraceRow t;
    t.time = w.time;
    t.torso = w.torso;
    r.trace.push_back(t);
  }
  CHECK_EQ(velocityRecoveryTime(r), -1.0);  // no push
  PushRecord p;
  p.time = 3.0;
  p.duration = 0.1;
  r.pushes.push_back(p);
  CHECK_NEAR(velocityRecoveryTime(r), 1.19, 0.011);
  // metrics.json carries the time and its two components: slowed, not pushed aside.
  std::ostringstream json;
  writeMetricsJson(r, json);
  CHECK_NEAR(jsonValue(json.str(), "velocity_recovery_time_s"), 1.19, 0.011);
  CHECK_NEAR(jsonValue(json.str(), "forward_velocity_recovery_time_s"), 1.19, 0.011);
  CHECK_NEAR(jsonValue(json.str(), "sideways_velocity_recovery_time_s"), 0.0, 1e-9);
  r.fell = true;
  CHECK_EQ(velocityRecoveryTime(r), -1.0);  // a fall
  r.fell = false;
  ScenarioEvent spot;
  spot.time = 2.0;
  spot.action = ScenarioEvent::Action::WalkOnSpot;
  r.scenario.events.push_back(spot);
  CHECK_EQ(velocityRecoveryTime(r), -1.0);  // walking on the spot at the push
}

NAOWALK_TEST_MAIN()
