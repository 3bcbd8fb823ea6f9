// Push recovery regression (issue 14 item 6): at a fixed impulse per direction, open loop falls and the full
// controller (both of the paper's controllers plus step location) survives, on the spot and walking forward at
// 0.2 m/s. Each cell is one envelope run (experiments.hpp survivesPush: a 0.1 s push at the torso CoM height,
// `phase` after the first support exchange at or after the condition's start, survived = no fall within 3 s).
//
// The impulses were chosen from a scan at 0.1 N·s steps of each cell on the calibrated model (survival is not
// monotonic in the impulse everywhere, so the envelope's bisected limits alone do not pick a safe value); the
// rows marked * were re-scanned when the swing foot's faster rise (swing.rise_share 0.3) moved them, those marked †
// when the hip strategy (sagittal_balance.hpp) did:
//
// | condition | direction | phase | open survives … falls from | full survives up to | tested |
// |-----------|-----------|-------|----------------------------|---------------------|--------|
// | spot      | swing *   | 0.05  | 2.3 … 2.4 (to 3.2)         | 3.0                 | 2.7    |
// | spot      | forward   | 0.05  | 3.1 … 3.2 (to 4.2)         | 3.8                 | 3.5    |
// | spot      | backward  | 0.00  | 1.5 … 1.6 (to 2.0)         | 1.7                 | 1.7    |
// | walk_0.2  | support   | 0.00  | 0.8 … 0.9 (survives 1.4 and 1.7 once) | 1.7      | 1.1    |
// | walk_0.2  | swing     | 0.00  | falls 3.4–4.2 (survives 2.9, 3.0, 3.3) | 3.8 (falls 2.6) | 3.6 |
// | walk_0.2  | forward * | 0.10  | 2.2 … 2.3 (to 3.5)         | 3.3                 | 2.8    |
// | walk_0.2  | backward §| 0.05  | 1.8 … 1.9 … 2.0 (to 2.7)   | 2.3 (falls 2.4)     | 2.2    |
//
// (§ since the backward reach, below: the cell used before, 0.20 s at 1.7 N·s, fell with it.)
//
// Toward the support side on the spot no cell has open loop falling where full survives (the envelope's
// "full below open" cells, issue 14).
//
// The push lift (step_location_controller.hpp: the swing foot of a sagittally relocated step rises up to 10 mm
// higher) is pinned by cells where full survives only with it, from a scan at 0.1 N·s steps:
//
// | condition | direction | phase | full survives | full with push_lift 0 falls | tested |
// |-----------|-----------|-------|---------------|-----------------------------|--------|
// | spot      | forward ‡ | 0.00  | 3.8–4.5 (falls 3.7) | 4.1–4.7 (survives 4.8) | 4.3    |
// | spot      | backward  | 0.05  | to 2.2        | from 1.8 (to 2.4)           | 1.9    |
// | walk_0.2  | forward § | 0.00  | 2.6–3.0 (falls 3.1) | 2.8–3.1 (survives 2.7) | 2.9    |
// (before the hip strategy: 4.15, 1.75, 2.35 N·s. ‡ with the inertial lateral error the cell used before, spot
// forward at 0.05 s, survives 5.0 N·s without the lift too, and was replaced. § since the backward reach the cell
// used before, walking forward at 0.05 s, 2.9 N·s, survives without the lift too.)
//
// The backward reach (step_location_controller.hpp: max_backward 0.09 m and push_reach_backward 0.10 m, the CoM
// shift over the first max_sagittal only) likewise, full against full with max_backward 0.04 and
// push_reach_backward 0 (the forward limit and the box, as before):
//
// | condition | direction | phase | full survives | full without the backward reach falls | tested |
// |-----------|-----------|-------|---------------|----------------------------------------|--------|
// | spot      | backward  | 0.00  | 2.2–2.8 (falls 2.9) | from 2.2 (to 3.1)                | 2.5    |
// | walk_0.2  | backward  | 0.05  | 1.8–2.3       | from 2.2 (to 2.5)                      | 2.2    |
//
// The hip strategy (sagittal_balance.hpp: during a sagittal push the support hip turns the torso upright) likewise,
// full against full with sagittal.push_hip_gain 0:
//
// | condition | direction | phase | full survives | full with push_hip_gain 0 falls | tested |
// |-----------|-----------|-------|---------------|---------------------------------|--------|
// | spot      | forward   | 0.05  | to 5.1        | from 4.3 (to 5.4)               | 4.6    |
// | spot      | backward  | 0.05  | to 2.2        | from 1.9 (to 2.5)               | 2.05   |
//
// It costs one cell: walking backward at 0.15 s full survives to 1.6 N·s with it and to 1.8 without (open loop to
// 1.5), which is why the walking backward row above moved to 0.20 s.
//
// The walking delay cap (step_timing_controller.hpp: while walking, the step-timing rule delays a step by at most
// timing.max_delay_travel / |v_x|) likewise, from a scan at 0.1 N·s steps (full against full with the cap off,
// max_delay_travel 0, i.e. 0.5 s of delay at any speed):
//
// | condition | direction | phase | full survives | full with max_delay_travel 0 falls | tested |
// |-----------|-----------|-------|---------------|------------------------------------|--------|
// | walk_0.2  | support   | 0.05  | to 1.9        | from 1.7                           | 1.8 ‡  |
// | walk_0.2  | support   | 0.10  | to 2.3        | from 1.8                           | 1.95   |
// (‡ the 0.15 s cell used before survives 2.1 N·s without the cap since the inertial lateral error.)
//
// The inertial lateral error (state_estimator.hpp com_velocity_inertial, step_location_controller.hpp: the outward
// correction reads the accelerometer-fed lateral velocity) likewise, full against full with
// estimator.inertial_velocity_time 0 (the kinematic velocity, as before):
//
// | condition | direction | phase | full survives | full with inertial_velocity_time 0 falls | tested |
// |-----------|-----------|-------|---------------|------------------------------------------|--------|
// | walk_0.2  | swing     | 0.00  | to 4.1        | from 3.9 (to 4.6)                        | 4.0    |
// | walk_0.2  | swing     | 0.05  | to 3.8        | from 3.2 (to 4.4)                        | 3.5    |
// (On the spot it gains less than the scan's step since location.inertial_trigger is 0.08 m: swing side at 0.05 s
// full survives to 3.1, without to 3.0.)
#include "check.hpp"

#include "calibrated_loop.hpp"

#include <cstdio>
#include <tuple>

using namespace naowalk;
using namespace naowalk::sim;

namespace {


bool survives(const char* condition, const char* configuration, LoopPush::Direction d, double phase, double J,
              const EnvelopeOptions& o = {}) {
  EnvelopeTask t{parseEnvelopeCondition(condition), configuration, d, phase};
  bool fell_unpushed = false;
  const bool s = survivesPush(calibratedLoop(), t, J, o, &fell_unpushed);
  std::printf("  %-8s %-5s %-8s phase %.2f s, %.2f N s, push lift %.3f m, delay travel %.3f m, push hip gain %.1f, "
              "inertial velocity time %.2f s: %s\n",
              condition, configuration, directionName(d), phase, J, o.engine.location.push_lift,
              o.engine.timing.max_delay_travel, o.engine.sagittal.push_hip_gain, o.engine.estimator.inertial_velocity_time,
              fell_unpushed ? "fell before the push" : (s ? "survived" : "fell"));
  CHECK(!fell_unpushed);
  return s;
}

void openFallsFullSurvives(const char* condition, LoopPush::Direction d, double phase, double J) {
  CHECK(!survives(condition, "open", d, phase, J));
  CHECK(survives(condition, "full", d, phase, J));
}

/// `full` survives the push, and `full` with one of its parts switched off (`without`) falls.
void onlyFullWithItSurvives(const EnvelopeOptions& without, const char* condition, LoopPush::Direction d, double phase,
                            double J) {
  CHECK(!survives(condition, "full", d, phase, J, without));
  CHECK(survives(condition, "full", d, phase, J));
}

}  // namespace

TEST_CASE(on_the_spot) {
  openFallsFullSurvives("spot", LoopPush::Direction::Swing, 0.05, 2.7);
  openFallsFullSurvives("spot", LoopPush::Direction::Forward, 0.05, 3.5);
  openFallsFullSurvives("spot", LoopPush::Direction::Backward, 0.0, 1.7);
}

TEST_CASE(walking_forward_at_0_2) {
  openFallsFullSurvives("walk_0.2", LoopPush::Direction::Support, 0.0, 1.1);
  openFallsFullSurvives("walk_0.2", LoopPush::Direction::Swing, 0.0, 3.6);
  openFallsFullSurvives("walk_0.2", LoopPush::Direction::Forward, 0.10, 2.8);
  openFallsFullSurvives("walk_0.2", LoopPush::Direction::Backward, 0.05, 2.2);
}

TEST_CASE(the_push_lift_saves_sagittal_pushes_that_full_without_it_does_not) {
  EnvelopeOptions without;
  without.engine.location.push_lift = 0.0;
  for (auto [condition, d, phase, J] : {std::tuple{"spot", LoopPush::Direction::Forward, 0.0, 4.3},
                                        std::tuple{"spot", LoopPush::Direction::Backward, 0.05, 1.9},
                                        std::tuple{"walk_0.2", LoopPush::Direction::Forward, 0.0, 2.9}})
    onlyFullWithItSurvives(without, condition, d, phase, J);
}

TEST_CASE(the_backward_reach_saves_backward_pushes_that_full_without_it_does_not) {
  EnvelopeOptions without;
  without.engine.location.max_backward = without.engine.location.max_sagittal;
  without.engine.location.push_reach_backward = 0.0;
  for (auto [condition, phase, J] : {std::tuple{"spot", 0.0, 2.5}, std::tuple{"walk_0.2", 0.05, 2.2}})
    onlyFullWithItSurvives(without, condition, LoopPush::Direction::Backward, phase, J);
}

TEST_CASE(the_walking_delay_cap_saves_support_side_pushes_that_full_without_it_does_not) {
  EnvelopeOptions without;
  without.engine.timing.max_delay_travel = 0.0;
  for (auto [phase, J] : {std::tuple{0.05, 1.8}, std::tuple{0.10, 1.95}})
    onlyFullWithItSurvives(without, "walk_0.2", LoopPush::Direction::Support, phase, J);
}

TEST_CASE(the_hip_strategy_saves_sagittal_pushes_that_full_without_it_does_not) {
  EnvelopeOptions without;
  without.engine.sagittal.push_hip_gain = 0.0;
  for (auto [d, J] : {std::tuple{LoopPush::Direction::Forward, 4.6}, std::tuple{LoopPush::Direction::Backward, 2.05}})
    onlyFullWithItSurvives(without, "spot", d, 0.05, J);
}

TEST_CASE(the_inertial_lateral_error_saves_swing_side_pushes_that_full_without_it_does_not) {
  EnvelopeOptions without;
  without.engine.estimator.inertial_velocity_time = 0.0;
  for (auto [phase, J] : {std::tuple{0.0, 4.0}, std::tuple{0.05, 3.5}})
    onlyFullWithItSurvives(without, "walk_0.2", LoopPush::Direction::Swing, phase, J);
}

NAOWALK_TEST_MAIN()
