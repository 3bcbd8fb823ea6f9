// A worn robot (issue 13, item 6): the simulated Nao with 5° of play at every leg joint
// (src/sim/variants/play-worn.ini, B-Human's "worn joints" threshold) falls with the default parameters walking
// backward at 0.16 m/s and turning at 1.6 rad/s (80 % of the field-walk targets), and walks both with the worn
// robot's parameter file tools/robot/worn-joints.ini (a 20 mm swing lift: the hanging swing leg lifted its
// sole 4 mm of 13; no turning stance). Balance `both` and the module behind its socket, as the field-walk
// regression; 12 s from standing (the defaults fell after 4.4 and 2.3 s).
#include "check.hpp"

#if NAOWALK_SIM_HAS_SERVER
#include "naowalk/module/config.hpp"
#include "naowalk/sim/scenario.hpp"

#include "../../src/sim/walk_velocity.hpp"

#include <cmath>
#include <cstdio>

using namespace naowalk;
using namespace naowalk::sim;

namespace {

constexpr double kSeconds = 12.0;
constexpr double kSteadyFrom = 3.0;

/// Walk (vx, 0, vθ) for 12 s from standing on the worn robot; the parameter file on top of the defaults, or none.
RunResult wornWalk(double vx, double vtheta, bool worn_file) {
  Scenario s;
  s.name = "worn joints";
  s.balance = BalanceMode::Both;
  s.seconds = kSeconds;
  ScenarioEvent e;
  e.time = 0.0;
  e.action = ScenarioEvent::Action::Move;
  e.vx = vx;
  e.vtheta = vtheta;
  s.events.push_back(e);
  RunOptions o;
  o.sim = loadSimParameters("../src/sim/variants/play-worn.ini");  // tests run in test/
  if (worn_file) o.engine = module::loadConfigFile("../tools/robot/worn-joints.ini").engine;
  const RunResult r = runScenario(s, o);
  const WalkVelocity v = strideVelocity(r.trace, kSteadyFrom, kSeconds);
  std::printf("worn robot, %s: request (%.2f, 0, %.2f), fell %s, achieved (%.3f, %.3f, %.3f)\n",
              worn_file ? "worn-joints.ini" : "defaults", vx, vtheta,
              r.fell ? ("at " + std::to_string(r.fall_time) + " s").c_str() : "no", v.vx, v.vy, v.vtheta);
  return r;
}

}  // namespace

TEST_CASE(backward_0_16_m_s) {
  CHECK(wornWalk(-0.16, 0.0, false).fell);  // the contrast: the defaults drag the feet and tip over the heels
  const RunResult r = wornWalk(-0.16, 0.0, true);
  CHECK(!r.fell);
  CHECK(r.final_state == "walking");
  CHECK_EQ(r.missed_answers, 0u);
  CHECK_NEAR(strideVelocity(r.trace, kSteadyFrom, kSeconds).vx, -0.16, 0.15 * 0.16);  // measured −0.155
}

TEST_CASE(turn_1_6_rad_s) {
  CHECK(wornWalk(0.0, 1.6, false).fell);  // the contrast: the turning stance falls on the worn robot
  const RunResult r = wornWalk(0.0, 1.6, true);
  CHECK(!r.fell);
  CHECK(r.final_state == "walking");
  CHECK_EQ(r.missed_answers, 0u);
  CHECK(strideVelocity(r.trace, kSteadyFrom, kSeconds).vtheta > 0.8);  // measured 1.0 rad/s over 30 s: it holds, slower
}

#endif  // without the module library there is no closed loop to test

NAOWALK_TEST_MAIN()
