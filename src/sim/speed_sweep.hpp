// naowalk::sim speed sweep (issue 13, `naowalk-sim --scenario speed-sweep`): for each balance configuration
// and walking direction, the largest commanded speed the simulated robot walks for `hold` seconds from standing
// without falling, by bisection; and what it really reached at that speed (ground truth).
//
// One cell (configuration × direction) is one run of the sweep (sweep.hpp): the bisection on one closed loop
// (closed_loop.hpp). A trial: ClosedLoop::run with walk_start = 0 and the velocity request `speed` along the
// direction (forward: vx = +speed, backward: vx = −speed, left / right: vy = ±speed, turn_left / turn_right:
// vθ = ±speed), `hold` s long, stopped at a fall. Survived = no fall (GroundTruth::fallen) within `hold`.
// Bracket: first the upper bracket box_factor × the planner's speed box along the direction (speedBox,
// footstep_planner.hpp: with box_factor 1 the planner's clip is the limit); if that survives, the limit is the
// box (reported `at_box`). Otherwise bisection in [0, upper] until hi − lo ≤ the resolution (linear for the
// translations, angular for the turns); the limit is lo, the largest speed seen to survive (0: none; walking at
// speed 0 is assumed to survive, as the push envelope assumes a push of 0). Assumes survival is monotonic in
// the speed.
//
// Achieved speed: for the limit's trial, strideVelocity (walk_velocity.hpp) over [steady_from, hold] — the
// robot-frame velocity of the ground-truth feet, once per stride, after the start — with the commanded axis and the
// two off-axis components (the drift).
//
// Outputs (speedSweepReport), in --out:
//   speeds.json         {configuration: {direction: max_speed}} (m/s for the translations, rad/s for the turns)
//   speeds_detail.json  per cell: max_speed, fall_speed (the smallest that fell; null if none did), upper_bracket,
//                       at_box, trials, achieved {vx, vy, vtheta} (null if no speed survived), on_axis (the
//                       achieved speed along the commanded axis, signed positive in its direction), on_axis_ratio
//                       (on_axis / max_speed), off_axis (the other two components); and the sweep's settings
//   speeds.md           the table (configurations, the box, the other teams' walks as reference rows from
//                       src/sim/model/README.md §8) and the achieved speeds
//   speeds.csv, speeds.png  the figure's data and the figure (gnuplot): a polar plot of the translation limits,
//                       one curve per configuration with the box and the references, and the turning limits
//   metrics.json        scenario, cells, trials, cells at the box
//
// SpeedSweepOptions:
// | name               | unit  | default                  | meaning                                          |
// |--------------------|-------|--------------------------|--------------------------------------------------|
// | modes              |       | every BalanceMode        | configurations (allBalanceModes)                 |
// | directions         |       | all six                  | forward, backward, left, right, turn_left, turn_right |
// | hold               | s     | 30                       | survived = no fall within this, [steady_from + 1, 120] |
// | steady_from        | s     | 3                        | achieved speed measured from here to `hold`      |
// | resolution_linear  | m/s   | 0.01                     | bisection resolution of the translations, > 0    |
// | resolution_angular | rad/s | 0.05                     | bisection resolution of the turns, > 0           |
// | box_factor         | 1     | 1.0                      | upper bracket = box_factor × speed box, (0, 4]   |
// | engine             |       | defaults                 | WalkingEngine parameters (the box comes from their planner) |
#pragma once

#include "sweep.hpp"
#include "walk_velocity.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace naowalk::sim {

enum class WalkDirection : std::uint8_t { Forward, Backward, Left, Right, TurnLeft, TurnRight };
const char* walkDirectionName(WalkDirection d) noexcept;
/// "forward", …, "turn_right"; false (out unchanged) for anything else.
bool parseWalkDirection(const std::string& text, WalkDirection& out);
std::vector<WalkDirection> allWalkDirections();
/// The direction's bound in `box` (m/s or rad/s).
double directionBound(WalkDirection d, const SpeedBox& box);
/// The walk request of `speed` (≥ 0) along `d`.
WalkRequest directionRequest(WalkDirection d, double speed);
bool isTurn(WalkDirection d);

/// Every balance configuration the engine names: the BalanceMode values whose balanceModeName parseBalanceMode
/// reads back (so a mode added there joins the sweep's default list by itself), in enum order.
std::vector<BalanceMode> allBalanceModes();

struct SpeedSweepOptions {
  std::vector<BalanceMode> modes = allBalanceModes();
  std::vector<WalkDirection> directions = allWalkDirections();
  double hold = 30.0;
  double steady_from = 3.0;
  double resolution_linear = 0.01;
  double resolution_angular = 0.05;
  double box_factor = 1.0;
  WalkingEngine::Parameters engine;
};
/// Throws std::invalid_argument naming the option and its limits.
void validate(const SpeedSweepOptions& o);

/// The result of one cell.
struct SpeedLimit {
  std::string configuration, direction;
  double upper_bracket = 0.0;  ///< box_factor × the speed box along the direction
  double max_speed = 0.0;      ///< the largest speed survived (0: none)
  double fall_speed = -1.0;    ///< the smallest speed that fell (−1: none fell, max_speed = upper_bracket)
  bool at_box = false;         ///< the upper bracket survived
  int trials = 0;
  WalkVelocity achieved;       ///< of the max_speed trial (invalid if max_speed = 0)
};

/// The bisection of one cell on `loop`; `tick` after each trial.
SpeedLimit speedLimit(ClosedLoop& loop, BalanceMode mode, WalkDirection d, const SpeedSweepOptions& o,
                      const std::function<void()>& tick);

/// The sweep (run list: every configuration with every direction, "configuration/direction") and its report.
std::unique_ptr<Sweep> makeSpeedSweep(const SimParameters& sim, const SpeedSweepOptions& o, Fields common);
void speedSweepReport(const std::vector<SweepResult>& results, const Fields& parameters,
                      const std::filesystem::path& out, bool figures);

}  // namespace naowalk::sim
