// The field walk (issue 13): the simulated Nao, driven by the locomotion module through its socket, walks forward
// at 0.25 m/s, sideways (left) at 0.15 m/s and turns at 1.6 rad/s (and at 2 rad/s, on the spot within 0.03 m/s),
// each for 15 s from standing with both of the paper's balance controllers (`both`, the configuration) and
// default parameters. Each must still stand at the end, and the speed it really reached (ground-truth feet once per
// stride, robot frame, over the steady part from 3 s to 15 s: strideVelocity) must be within 15 % of the request
// along the requested axis. The requests are those of a field walk (B-Human walks 0.23 m/s forward, 0.19–0.20
// sideways, 1.57–1.75 rad/s; src/sim/model/README.md §8).
//
// A worn robot (issue 13, item 6): with 5° of play at every leg joint (src/sim/variants/play-worn.ini, B-Human's
// "worn joints" threshold) the defaults recognise the worn joints 0.1 s into the walk (joint_play_estimator.hpp)
// and walk a worn robot's walk: 7 mm more swing lift, turning from foot_separation and at most 1.2 rad/s. So it
// walks backward at 0.16 m/s (80 % of the field-walk target; with the lift adaptations off the hanging swing leg
// lifted its sole 4 mm of 13 and the robot fell after 4.4 s) and turns when asked for 1.6 rad/s (1.0 rad/s
// walked; with the detection off the turning stance fell after 3.2 s). The worn robot's parameter file
// tools/robot/worn-joints.ini (the worn walk from the first cycle) walks both too.
#include "check.hpp"

#if NAOWALK_SIM_HAS_SERVER
#include "naowalk/module/config.hpp"
#include "naowalk/sim/scenario.hpp"

#include "../../src/sim/walk_velocity.hpp"

#include <cmath>
#include <cstdio>
#include <string>

using namespace naowalk;
using namespace naowalk::sim;

namespace {

constexpr double kSeconds = 15.0;
constexpr double kSteadyFrom = 3.0;
constexpr double kTolerance = 0.15;  // of the request

/// The simulated robot and the engine's parameters: the defaults, or files (paths relative to test/, where the
/// tests run).
struct Robot {
  std::string sim_parameters;  ///< empty: the documented defaults
  std::string engine_config;   ///< empty: the engine's defaults
  std::string engine_text;     ///< one "[engine]" line applied on top of engine_config (empty: none)
};

/// Walk (vx, vy, vθ) for 15 s from standing (`both` unless told); print the outcome and the speed reached from 3 s.
RunResult walk(const char* what, double vx, double vy, double vtheta, const Robot& robot = {},
               BalanceMode balance = BalanceMode::Both) {
  Scenario s;
  s.name = what;
  s.balance = balance;
  s.seconds = kSeconds;
  ScenarioEvent e;
  e.time = 0.0;
  e.action = ScenarioEvent::Action::Move;
  e.vx = vx;
  e.vy = vy;
  e.vtheta = vtheta;
  s.events.push_back(e);
  RunOptions o;
  o.sim = loadSimParameters(robot.sim_parameters.empty() ? defaultParametersPath() : robot.sim_parameters);
  if (!robot.engine_config.empty() || !robot.engine_text.empty()) {
    module::ModuleConfig c =
        robot.engine_config.empty() ? module::ModuleConfig{} : module::loadConfigFile(robot.engine_config);
    module::applyConfigText("[engine]\n" + robot.engine_text + "\n", c, "test");
    o.engine = c.engine;
  }
  const RunResult r = runScenario(s, o);
  const WalkVelocity v = strideVelocity(r.trace, kSteadyFrom, kSeconds);
  const std::string on = (robot.sim_parameters.empty() ? "" : ", " + robot.sim_parameters) +
                         (robot.engine_config.empty() ? "" : ", " + robot.engine_config) +
                         (robot.engine_text.empty() ? "" : ", " + robot.engine_text);
  std::printf("%s (%s%s): requested (%.3f, %.3f, %.3f), fell %s, state %s; achieved from %.0f s (%.3f, %.3f, %.3f); "
              "torso at the end (%.3f, %.3f, %.3f)\n",
              what, balanceModeName(s.balance), on.c_str(), vx, vy, vtheta,
              r.fell ? ("at " + std::to_string(r.fall_time) + " s").c_str() : "no", r.final_state.c_str(), kSteadyFrom,
              v.vx, v.vy, v.vtheta, r.torso_end.x, r.torso_end.y, r.torso_end.theta);
  return r;
}

/// walk() and check: standing and walking at the end, no missed answer, the speed along `axis` (0 vx, 1 vy, 2 vθ)
/// within 15 % of the request, and with max_drift ≥ 0 the speed off that axis (turning: off the spot) at most that.
void fieldWalk(const char* what, double vx, double vy, double vtheta, int axis, double max_drift = -1.0,
               const Robot& robot = {}) {
  const RunResult r = walk(what, vx, vy, vtheta, robot);
  const WalkVelocity v = strideVelocity(r.trace, kSteadyFrom, kSeconds);
  const double requested[3] = {vx, vy, vtheta};
  const double achieved[3] = {v.vx, v.vy, v.vtheta};
  CHECK(!r.fell);
  CHECK(r.final_state == "walking");
  CHECK_EQ(r.missed_answers, 0u);
  CHECK(v.valid);
  CHECK_NEAR(achieved[axis], requested[axis], kTolerance * std::fabs(requested[axis]));
  if (max_drift >= 0.0) CHECK_LE(std::hypot(v.vx, v.vy), max_drift);
}

const Robot kWorn{"../src/sim/variants/play-worn.ini", "", ""};
const Robot kWornWithItsFile{"../src/sim/variants/play-worn.ini", "../tools/robot/worn-joints.ini", ""};

}  // namespace

TEST_CASE(forward_0_25_m_s) { fieldWalk("forward", 0.25, 0.0, 0.0, 0); }
TEST_CASE(sideways_left_0_15_m_s) { fieldWalk("sideways left", 0.0, 0.15, 0.0, 1); }
TEST_CASE(turn_1_6_rad_s) { fieldWalk("turn left", 0.0, 0.0, 1.6, 2); }
// The box's 2 rad/s on the spot (footstep_planner.hpp, "Turning": fast turns): measured 30 s 0.90–0.91 of the
// request, 0.016–0.019 m/s off the spot; without the fast-turn box and double support 0.83, drifting 0.047 m/s.
TEST_CASE(turn_right_2_0_rad_s_on_the_spot) { fieldWalk("turn right", 0.0, 0.0, -2.0, 2, 0.03); }

TEST_CASE(worn_robot_backward_0_16_m_s) {
  fieldWalk("worn, backward", -0.16, 0.0, 0.0, 0, -1.0, kWorn);  // measured −0.155 m/s over 30 s
  // The default configuration `full` too (with the CoM shift of its sagittal relocations it fell after 4.8 s).
  CHECK(!walk("worn, backward", -0.16, 0.0, 0.0, kWorn, BalanceMode::Full).fell);
  // With the lift adaptations off the feet drag and the robot tips over its heels.
  const Robot worn_fixed_lift{kWorn.sim_parameters, "", "lift.enabled = false"};
  CHECK(walk("worn, backward", -0.16, 0.0, 0.0, worn_fixed_lift).fell);
  fieldWalk("worn, backward", -0.16, 0.0, 0.0, 0, -1.0, kWornWithItsFile);
}

TEST_CASE(worn_robot_turn_1_6_rad_s) {
  // Recognised as worn, it turns at most 1.2 rad/s from foot_separation (30 s, seeds 1–6 each way: `both`
  // 0.79–0.83 rad/s walked, `full` — the default, with the worn robot's CoM shift off — 0.75–1.04), circling.
  for (const Robot& robot : {kWorn, kWornWithItsFile}) {
    const RunResult r = walk("worn, turn left", 0.0, 0.0, 1.6, robot);
    CHECK(!r.fell);
    CHECK(r.final_state == "walking");
    CHECK_EQ(r.missed_answers, 0u);
    CHECK(strideVelocity(r.trace, kSteadyFrom, kSeconds).vtheta > 0.6);
  }
  const RunResult full = walk("worn, turn left", 0.0, 0.0, 1.6, kWorn, BalanceMode::Full);
  CHECK(!full.fell);
  CHECK(strideVelocity(full.trace, kSteadyFrom, kSeconds).vtheta > 0.6);
  // Not recognised, the healthy robot's turning stance falls on the worn robot.
  CHECK(walk("worn, turn left", 0.0, 0.0, 1.6, Robot{kWorn.sim_parameters, "", "play.enabled = false"}).fell);
}

#endif  // without the module library there is no closed loop to test

NAOWALK_TEST_MAIN()
