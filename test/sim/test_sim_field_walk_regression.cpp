// The field walk (issue 13): the simulated Nao, driven by the locomotion module through its socket, walks forward
// at 0.25 m/s, sideways (left) at 0.15 m/s and turns at 1.6 rad/s, each for 15 s from standing with both of the
// paper's balance controllers (`both`, the configuration) and default parameters. Each must still stand at the end, and the speed it really reached
// (ground-truth feet once per stride, robot frame, over the steady part from 3 s to 15 s: strideVelocity) must be within 15 % of
// the request along the requested axis. The requests are those of a field walk (B-Human walks 0.23 m/s forward,
// 0.19–0.20 sideways, 1.57–1.75 rad/s; src/sim/model/README.md §8).
#include "check.hpp"

#if NAOWALK_SIM_HAS_SERVER
#include "naowalk/sim/scenario.hpp"

#include "../../src/sim/walk_velocity.hpp"

#include <cmath>
#include <cstdio>

using namespace naowalk;
using namespace naowalk::sim;

namespace {

constexpr double kSeconds = 15.0;
constexpr double kSteadyFrom = 3.0;
constexpr double kTolerance = 0.15;  // of the request

/// Walk (vx, vy, vθ) for 15 s from standing; check the end state and the achieved speed along `axis`
/// (0 vx, 1 vy, 2 vθ).
void fieldWalk(const char* what, double vx, double vy, double vtheta, int axis) {
  Scenario s;
  s.name = what;
  s.balance = BalanceMode::Both;
  s.seconds = kSeconds;
  ScenarioEvent e;
  e.time = 0.0;
  e.action = ScenarioEvent::Action::Move;
  e.vx = vx;
  e.vy = vy;
  e.vtheta = vtheta;
  s.events.push_back(e);
  RunOptions o;
  o.sim = loadSimParameters(defaultParametersPath());  // the documented defaults, noise on
  const RunResult r = runScenario(s, o);
  const WalkVelocity v = strideVelocity(r.trace, kSteadyFrom, kSeconds);
  const double requested[3] = {vx, vy, vtheta};
  const double achieved[3] = {v.vx, v.vy, v.vtheta};
  std::printf("%s (%s): requested (%.3f, %.3f, %.3f), fell %s, state %s; achieved from %.0f s (%.3f, %.3f, %.3f) "
              "= %.0f %% of the request; torso at the end (%.3f, %.3f, %.3f)\n",
              what, balanceModeName(s.balance), vx, vy, vtheta,
              r.fell ? ("at " + std::to_string(r.fall_time) + " s").c_str() : "no", r.final_state.c_str(), kSteadyFrom,
              v.vx, v.vy, v.vtheta, 100.0 * achieved[axis] / requested[axis], r.torso_end.x, r.torso_end.y,
              r.torso_end.theta);
  CHECK(!r.fell);
  CHECK(r.final_state == "walking");
  CHECK_EQ(r.missed_answers, 0u);
  CHECK(v.valid);
  CHECK_NEAR(achieved[axis], requested[axis], kTolerance * std::fabs(requested[axis]));
}

}  // namespace

TEST_CASE(forward_0_25_m_s) { fieldWalk("forward", 0.25, 0.0, 0.0, 0); }
TEST_CASE(sideways_left_0_15_m_s) { fieldWalk("sideways left", 0.0, 0.15, 0.0, 1); }
TEST_CASE(turn_1_6_rad_s) { fieldWalk("turn left", 0.0, 0.0, 1.6, 2); }

#endif  // without the module library there is no closed loop to test

NAOWALK_TEST_MAIN()
