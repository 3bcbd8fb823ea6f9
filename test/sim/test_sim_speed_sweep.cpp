// The speed sweep's parts (issue 13, src/sim/speed_sweep.hpp): directions and their requests, the default list of
// configurations, the option checks, the achieved-velocity measure on synthetic traces, and one real cell's
// bisection (its bracket and its invariants). The sweep as a whole, sharded and merged, is sim_sweep_shards.
#include "check.hpp"

#if NAOWALK_SIM_HAS_SERVER
#include "../../src/sim/speed_sweep.hpp"

#include <cmath>
#include <cstdio>
#include <vector>

using namespace naowalk;
using namespace naowalk::sim;

namespace {

struct Row {
  double time;
  Pose2 torso;
};

struct StrideRow {
  double time;
  Pose2 torso;
  bool exchange;
  Pose2 feet;
  double feet_spread;
};

/// Turning on the spot at w rad/s about (cx, cy), 0.25 s steps sampled every 10 ms: the swing foot turns 2wT
/// about the centre (the midpoint moves by half its travel and back); the torso 3 cm behind the centre, as the
/// simulated Nao's is, sways 3 cm toward each support foot.
std::vector<StrideRow> turnOnTheSpot(double w, double cx, double cy) {
  std::vector<StrideRow> rows;
  for (int k = 0; k <= 2000; ++k) {
    const double t = 0.01 * k, yaw = w * t;
    const int step = k / 25;
    const double phase = (k % 25) / 25.0;
    const double side = (step % 2 == 0) ? -1.0 : 1.0;  // support right, then left
    // Midpoint of the feet: centred after a closing step, 2 cm off after an opening one (back and forth).
    const double off = 0.02 * ((step % 2 == 0) ? std::sin(M_PI * phase * 0.5) : std::cos(M_PI * phase * 0.5));
    const Pose2 feet{cx - off * std::sin(yaw), cy + off * std::cos(yaw), yaw};
    const double ty = 0.03 * side * std::sin(M_PI * phase);  // robot frame: (−0.03, ty)
    const Pose2 torso{cx - 0.03 * std::cos(yaw) - ty * std::sin(yaw), cy - 0.03 * std::sin(yaw) + ty * std::cos(yaw), yaw};
    rows.push_back({t, torso, k % 25 == 0 && k > 0, feet, (step % 2 == 0) ? 2.0 * w * 0.25 * phase : 0.01});
  }
  return rows;
}

}  // namespace

TEST_CASE(directions_requests_and_configurations) {
  const std::vector<WalkDirection> all = allWalkDirections();
  CHECK_EQ(all.size(), 6u);
  for (WalkDirection d : all) {
    WalkDirection back = WalkDirection::Forward;
    CHECK(parseWalkDirection(walkDirectionName(d), back));
    CHECK(back == d);
  }
  WalkDirection untouched = WalkDirection::Left;
  CHECK(!parseWalkDirection("sideways", untouched));
  CHECK(untouched == WalkDirection::Left);
  const WalkRequest r = directionRequest(WalkDirection::Right, 0.1);
  CHECK(r.mode == WalkRequest::Mode::Velocity);
  CHECK_EQ(r.vy, -0.1);
  CHECK_EQ(directionRequest(WalkDirection::Backward, 0.1).vx, -0.1);
  CHECK_EQ(directionRequest(WalkDirection::TurnRight, 0.5).vtheta, -0.5);
  CHECK_EQ(directionRequest(WalkDirection::TurnLeft, 0.5).vtheta, 0.5);
  const SpeedBox box = speedBox(FootstepPlanner::Parameters{});
  CHECK_EQ(directionBound(WalkDirection::Backward, box), box.backward);
  CHECK_EQ(directionBound(WalkDirection::Right, box), box.sideways);
  CHECK_EQ(directionBound(WalkDirection::TurnRight, box), box.turn);
  // The configurations the engine names, in enum order.
  const std::vector<BalanceMode> modes = allBalanceModes();
  CHECK_EQ(modes.size(), 5u);
  if (modes.size() == 5) {
    CHECK(modes[0] == BalanceMode::Open);
    CHECK(modes[3] == BalanceMode::Both);
    CHECK(modes[4] == BalanceMode::Full);
  }
}

TEST_CASE(options_are_checked) {
  SpeedSweepOptions o;
  validate(o);  // the defaults are valid
  o.hold = 3.5;  // shorter than the steady start + 1 s
  CHECK_THROWS_WITH(validate(o), std::invalid_argument, "--survive (the hold time) must be in [4, 120] s");
  o = SpeedSweepOptions{};
  o.resolution_angular = 0.0;
  CHECK_THROWS_WITH(validate(o), std::invalid_argument, "angular resolution");
  o = SpeedSweepOptions{};
  o.directions.clear();
  CHECK_THROWS_WITH(validate(o), std::invalid_argument, "at least one direction");
}

TEST_CASE(achieved_velocity_is_in_the_robot_frame) {
  // Walking a circle: 0.2 m/s forward while turning at 0.5 rad/s, sampled every 10 ms. In the start frame the
  // chord is shorter than the path; in the robot frame the walk is 0.2 m/s forward, 0 sideways.
  std::vector<Row> rows;
  const double v = 0.2, w = 0.5;
  for (int k = 0; k <= 1000; ++k) {
    const double t = 0.01 * k, yaw = w * t;
    rows.push_back({t, {v / w * std::sin(yaw), v / w * (1.0 - std::cos(yaw)), yaw}});
  }
  const WalkVelocity a = achievedVelocity(rows, 2.0, 10.0);
  CHECK(a.valid);
  CHECK_NEAR(a.seconds, 8.0, 1e-9);
  CHECK_NEAR(a.vx, v, 1e-4);
  CHECK_NEAR(a.vy, 0.0, 1e-4);
  CHECK_NEAR(a.vtheta, w, 1e-9);
  // Sideways with a sway of ±3 cm per 0.5 s gait cycle: the sway cancels over whole cycles.
  rows.clear();
  for (int k = 0; k <= 1000; ++k) {
    const double t = 0.01 * k;
    rows.push_back({t, {0.0, 0.1 * t + 0.03 * std::sin(2.0 * M_PI * t / 0.5), 0.0}});
  }
  const WalkVelocity s = achievedVelocity(rows, 1.0, 9.0);
  CHECK_NEAR(s.vy, 0.1, 1e-9);
  CHECK(!achievedVelocity(rows, 20.0, 30.0).valid);  // no rows there
}

TEST_CASE(stride_velocity_reads_the_feet_once_per_stride) {
  // Turning on the spot: the feet stay centred on (0.3, -0.2); the torso, 3 cm behind that centre, circles it at
  // 0.06 m/s — the torso measure reads that as a sideways drift, the stride measure reads none.
  const std::vector<StrideRow> turn = turnOnTheSpot(2.0, 0.3, -0.2);
  const WalkVelocity feet = strideVelocity(turn, 3.0, 20.0);
  const WalkVelocity torso = achievedVelocity(turn, 3.0, 20.0);
  std::printf("turning on the spot at 2 rad/s: feet (%.4f, %.4f, %.4f), torso (%.4f, %.4f, %.4f)\n", feet.vx, feet.vy,
              feet.vtheta, torso.vx, torso.vy, torso.vtheta);
  CHECK(feet.valid);
  CHECK_NEAR(feet.vx, 0.0, 1e-9);
  CHECK_NEAR(feet.vy, 0.0, 1e-9);
  CHECK_NEAR(feet.vtheta, 2.0, 1e-9);
  CHECK_NEAR(torso.vx, 0.0, 1e-3);
  CHECK_NEAR(torso.vy, -2.0 * 0.03, 1e-3);
  // Walking a circle, 0.2 m/s forward at 0.5 rad/s: per stride the chord of 0.25 rad, 0.26 % short of the arc.
  std::vector<StrideRow> rows;
  const double v = 0.2, w = 0.5;
  for (int k = 0; k <= 1000; ++k) {
    const double t = 0.01 * k, yaw = w * t;
    const Pose2 p{v / w * std::sin(yaw), v / w * (1.0 - std::cos(yaw)), yaw};
    rows.push_back({t, p, k % 25 == 0 && k > 0, p, 0.0});
  }
  const WalkVelocity c = strideVelocity(rows, 2.0, 10.0);
  CHECK(c.valid);
  CHECK_NEAR(c.seconds, 8.0, 1e-9);
  CHECK_NEAR(c.vx, v * std::sin(0.125) / 0.125, 1e-9);
  CHECK_NEAR(c.vy, 0.0, 1e-9);
  CHECK_NEAR(c.vtheta, w, 1e-9);
  CHECK(!strideVelocity(rows, 2.0, 2.3).valid);  // one exchange: no stride
}

TEST_CASE(one_cell_brackets_the_largest_speed) {
  SimParameters sim = loadSimParameters(defaultParametersPath());
  ClosedLoop loop(sim);
  SpeedSweepOptions o;
  o.hold = 4.0;
  o.resolution_linear = 0.04;
  int ticks = 0;
  const SpeedLimit c = speedLimit(loop, BalanceMode::Open, WalkDirection::Forward, o, [&ticks] { ++ticks; });
  std::printf("open forward, 4 s holds: max %.3f m/s, fell at %.3f, %d trials, achieved vx %.3f\n", c.max_speed,
              c.fall_speed, c.trials, c.achieved.vx);
  CHECK(c.configuration == "open");
  CHECK(c.direction == "forward");
  CHECK_NEAR(c.upper_bracket, 0.32, 1e-12);  // the default planner's box, factor 1
  CHECK_EQ(ticks, c.trials);
  CHECK_GE(c.max_speed, 0.0);
  CHECK_LE(c.max_speed, c.upper_bracket);
  if (c.at_box) {
    CHECK_EQ(c.trials, 1);
    CHECK_EQ(c.max_speed, c.upper_bracket);
    CHECK_EQ(c.fall_speed, -1.0);
  } else {
    CHECK_GT(c.fall_speed, c.max_speed);
    CHECK_LE(c.fall_speed - c.max_speed, o.resolution_linear + 1e-12);
    CHECK_EQ(c.trials, 1 + 3);  // the box, then 0.32 halved down to 0.04 in three steps
  }
  CHECK_EQ(c.achieved.valid, c.max_speed > 0.0);
  if (c.achieved.valid) CHECK_NEAR(c.achieved.seconds, 1.0, 0.02);  // from 3 s to the 4 s hold
}

#endif  // without the module library there is no closed loop to test

NAOWALK_TEST_MAIN()
