// Push recovery regression (issue 14 item 6): at a fixed impulse per direction, open loop falls and the full
// controller (both of the paper's controllers plus step location) survives, on the spot and walking forward at
// 0.2 m/s. Each cell is one envelope run (experiments.hpp survivesPush: a 0.1 s push at the torso CoM height,
// `phase` after the first support exchange at or after the condition's start, survived = no fall within 3 s).
//
// The impulses were chosen from a scan at 0.1 N·s steps of each cell on the calibrated model (survival is not
// monotonic in the impulse everywhere, so the envelope's bisected limits alone do not pick a safe value); the
// rows marked * were re-scanned when the swing foot's faster rise (swing.rise_share 0.3) moved them:
//
// | condition | direction | phase | open survives … falls from | full survives up to | tested |
// |-----------|-----------|-------|----------------------------|---------------------|--------|
// | spot      | swing *   | 0.05  | 2.3 … 2.4 (to 3.2)         | 3.0                 | 2.7    |
// | spot      | forward   | 0.05  | 3.1 … 3.2 (to 4.2)         | 3.8                 | 3.5    |
// | spot      | backward  | 0.00  | 1.5 … 1.6 (to 2.0)         | 1.7                 | 1.7    |
// | walk_0.2  | support   | 0.00  | 0.8 … 0.9 (survives 1.4 and 1.7 once) | 1.7      | 1.1    |
// | walk_0.2  | swing     | 0.00  | falls 3.4–4.2 (survives 2.9, 3.0, 3.3) | 3.8 (falls 2.6) | 3.6 |
// | walk_0.2  | forward * | 0.10  | 2.2 … 2.3 (to 3.5)         | 3.3                 | 2.8    |
// | walk_0.2  | backward *| 0.15  | 1.5 … 1.6 (to 2.0)         | 1.8                 | 1.7    |
//
// Toward the support side on the spot no cell has open loop falling where full survives (the envelope's
// "full below open" cells, issue 14).
#include "check.hpp"

#include "calibrated_loop.hpp"

#include <cstdio>

using namespace naowalk;
using namespace naowalk::sim;

namespace {


bool survives(const char* condition, const char* configuration, LoopPush::Direction d, double phase, double J) {
  EnvelopeOptions o;
  EnvelopeTask t{parseEnvelopeCondition(condition), configuration, d, phase};
  bool fell_unpushed = false;
  const bool s = survivesPush(calibratedLoop(), t, J, o, &fell_unpushed);
  std::printf("  %-8s %-5s %-8s phase %.2f s, %.2f N s: %s\n", condition, configuration, directionName(d), phase, J,
              fell_unpushed ? "fell before the push" : (s ? "survived" : "fell"));
  CHECK(!fell_unpushed);
  return s;
}

void openFallsFullSurvives(const char* condition, LoopPush::Direction d, double phase, double J) {
  CHECK(!survives(condition, "open", d, phase, J));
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
  openFallsFullSurvives("walk_0.2", LoopPush::Direction::Backward, 0.15, 1.7);
}

NAOWALK_TEST_MAIN()
