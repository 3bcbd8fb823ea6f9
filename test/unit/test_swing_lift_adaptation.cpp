// SwingLiftAdaptation: a step whose measured apex stays below target_apex raises the extra lift of the leg that
// swung by gain × the shortfall (from the next step on), clamped to [0, max_extra]; the healthy apex leaves it at
// 0; the first step of a walk, a disturbed step and unmeasurable samples do not adapt; bad parameters are refused
// with the field named.
#include "naowalk/swing_lift_adaptation.hpp"

#include "check.hpp"

#include <limits>
#include <stdexcept>

using namespace naowalk;

namespace {

// One step of 0.25 s at 10 ms: double support until 0.05 s, then the swing, the apex `apex` at mid-step.
void walkStep(SwingLiftAdaptation& a, double begin, Side swing, double apex, bool disturbed = false) {
  for (int k = 0; k < 25; ++k) {
    const bool single = k >= 5;
    const double h = single ? apex * (k == 15 ? 1.0 : 0.5) : 0.0;
    a.update({begin, single, swing, h, disturbed && k == 10});
  }
}
// A step of double support only (standing between walks).
void standStep(SwingLiftAdaptation& a, double begin) {
  for (int k = 0; k < 25; ++k) a.update({begin, false, Side::Left, 0.0, false});
}

}  // namespace

TEST_CASE(a_healthy_apex_leaves_the_lift_alone) {
  SwingLiftAdaptation a;
  for (int i = 0; i < 20; ++i) walkStep(a, 0.25 * i, i % 2 ? Side::Right : Side::Left, 0.009);
  CHECK_EQ(a.extra(Side::Left), 0.0);
  CHECK_EQ(a.extra(Side::Right), 0.0);
  CHECK_NEAR(a.lastApex(), 0.009, 1e-15);
}

TEST_CASE(a_shortfall_raises_the_lift_of_the_leg_that_swung_from_the_next_step) {
  SwingLiftAdaptation a;  // target 8 mm, gain 1
  walkStep(a, 0.0, Side::Left, 0.004);   // the first step of the walk: not adapted
  walkStep(a, 0.25, Side::Right, 0.005);
  CHECK_EQ(a.extra(Side::Left), 0.0);
  CHECK_EQ(a.extra(Side::Right), 0.0);  // the step is still in progress: nothing changes mid-swing
  walkStep(a, 0.5, Side::Left, 0.004);  // its first cycle closes the right step
  CHECK_NEAR(a.extra(Side::Right), 0.003, 1e-15);
  CHECK_EQ(a.extra(Side::Left), 0.0);
  walkStep(a, 0.75, Side::Right, 0.007);
  CHECK_NEAR(a.extra(Side::Left), 0.004, 1e-15);
  walkStep(a, 1.0, Side::Left, 0.0095);  // closes the right step: 3 mm + 1 mm
  CHECK_NEAR(a.extra(Side::Right), 0.004, 1e-15);
  walkStep(a, 1.25, Side::Right, 0.0095);  // the left apex above the target: 4 mm − 1.5 mm
  CHECK_NEAR(a.extra(Side::Left), 0.0025, 1e-15);
}

TEST_CASE(a_leg_engages_only_after_engage_steps_low_steps_in_a_row) {
  SwingLiftAdaptation a;  // engage below 7.5 mm after 1 step, then keep 8 mm
  walkStep(a, 0.0, Side::Left, 0.009);
  for (int i = 1; i < 9; ++i) walkStep(a, 0.25 * i, i % 2 ? Side::Right : Side::Left, 0.0078);
  CHECK_EQ(a.extra(Side::Left), 0.0);  // short of 8 mm, but never low: not engaged
  CHECK_EQ(a.extra(Side::Right), 0.0);
  walkStep(a, 2.25, Side::Right, 0.007);  // low: the right leg engages
  walkStep(a, 2.5, Side::Left, 0.0078);
  CHECK_NEAR(a.extra(Side::Right), 0.001, 1e-15);
  walkStep(a, 2.75, Side::Right, 0.0078);
  walkStep(a, 3.0, Side::Left, 0.0078);
  CHECK_NEAR(a.extra(Side::Right), 0.0012, 1e-15);  // engaged, it keeps adapting toward 8 mm
  CHECK_EQ(a.extra(Side::Left), 0.0);

  SwingLiftAdaptation::Parameters p;
  p.engage_steps = 3;
  SwingLiftAdaptation three(p);
  walkStep(three, 0.0, Side::Left, 0.009);
  const double apex[] = {0.007, 0.007, 0.009, 0.007, 0.007, 0.007, 0.007};  // the right leg's steps
  for (int i = 0; i < 7; ++i) {
    walkStep(three, 0.5 * i + 0.25, Side::Right, apex[i]);
    walkStep(three, 0.5 * i + 0.5, Side::Left, 0.009);
    CHECK_NEAR(three.extra(Side::Right), i < 5 ? 0.0 : (i - 4) * 0.001, 1e-15);  // the third low step in a row engages
  }
}

TEST_CASE(the_extra_lift_stays_within_0_and_max_extra) {
  SwingLiftAdaptation::Parameters p;
  p.gain = 2.0;
  p.max_extra = 0.006;
  SwingLiftAdaptation a(p);
  for (int i = 0; i < 6; ++i) walkStep(a, 0.25 * i, i % 2 ? Side::Right : Side::Left, 0.0);
  CHECK_EQ(a.extra(Side::Left), 0.006);
  CHECK_EQ(a.extra(Side::Right), 0.006);
  for (int i = 6; i < 12; ++i) walkStep(a, 0.25 * i, i % 2 ? Side::Right : Side::Left, 0.05);
  CHECK_EQ(a.extra(Side::Left), 0.0);
  CHECK_EQ(a.extra(Side::Right), 0.0);
}

TEST_CASE(a_walk_start_a_disturbed_step_and_bad_samples_do_not_adapt) {
  SwingLiftAdaptation a;
  walkStep(a, 0.0, Side::Left, 0.004);
  walkStep(a, 0.25, Side::Right, 0.004, true);  // a push was being recovered
  standStep(a, 0.5);                            // closes it: not adapted
  CHECK_EQ(a.extra(Side::Right), 0.0);
  walkStep(a, 0.75, Side::Left, 0.002);  // after standing: the first step of a new walk
  standStep(a, 1.0);
  CHECK_EQ(a.extra(Side::Left), 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  walkStep(a, 1.25, Side::Right, 0.009);
  for (int k = 0; k < 25; ++k) a.update({1.5, true, Side::Left, k % 2 ? nan : inf, false});  // never measured
  for (int k = 0; k < 25; ++k) a.update({nan, true, Side::Left, 0.0, false});  // no step: ignored
  walkStep(a, 1.75, Side::Right, 0.009);
  CHECK_EQ(a.extra(Side::Left), 0.0);
  CHECK_NEAR(a.lastApex(), 0.009, 1e-15);
}

TEST_CASE(disabled_the_lift_stays_and_reset_clears_it) {
  SwingLiftAdaptation::Parameters p;
  p.enabled = false;
  SwingLiftAdaptation off(p);
  for (int i = 0; i < 6; ++i) walkStep(off, 0.25 * i, i % 2 ? Side::Right : Side::Left, 0.0);
  CHECK_EQ(off.extra(Side::Left), 0.0);
  CHECK_EQ(off.lastApex(), 0.0);  // it still measures
  SwingLiftAdaptation on;
  for (int i = 0; i < 6; ++i) walkStep(on, 0.25 * i, i % 2 ? Side::Right : Side::Left, 0.0);
  CHECK_GT(on.extra(Side::Left), 0.0);
  on.reset();
  CHECK_EQ(on.extra(Side::Left), 0.0);
  CHECK_EQ(on.extra(Side::Right), 0.0);
}

TEST_CASE(worn_joints_add_worn_extra_to_both_legs_while_no_foot_swings) {
  SwingLiftAdaptation a;  // worn_extra 7 mm
  for (int i = 0; i < 4; ++i) walkStep(a, 0.25 * i, i % 2 ? Side::Right : Side::Left, 0.009);
  CHECK_EQ(a.extra(Side::Left), 0.0);
  // The verdict comes mid-swing: the foot in the air keeps its lift, the next step lifts both legs 7 mm more.
  for (int k = 0; k < 25; ++k) {
    const bool single = k >= 5;
    a.update({1.0, single, Side::Left, single ? 0.009 : 0.0, false, k >= 10});
    CHECK_EQ(a.extra(Side::Left), 0.0);  // before the verdict, and in the air after it: unchanged
  }
  a.update({1.25, false, Side::Right, 0.0, false, true});  // double support of the next step
  CHECK_NEAR(a.extra(Side::Left), 0.007, 1e-15);
  CHECK_NEAR(a.extra(Side::Right), 0.007, 1e-15);
  // The regulation goes on beneath: a low right step adds its shortfall on top.
  for (int k = 1; k < 25; ++k) a.update({1.25, k >= 5, Side::Right, k >= 5 ? 0.006 : 0.0, false, true});
  a.update({1.5, false, Side::Left, 0.0, false, true});
  CHECK_NEAR(a.extra(Side::Right), 0.007 + 0.002, 1e-15);
  CHECK_NEAR(a.extra(Side::Left), 0.007, 1e-15);
  // Healthy again: the worn share goes at the next double support; disabled, it never comes.
  a.update({1.75, false, Side::Right, 0.0, false, false});
  CHECK_NEAR(a.extra(Side::Right), 0.002, 1e-15);
  CHECK_EQ(a.extra(Side::Left), 0.0);
  SwingLiftAdaptation::Parameters p;
  p.enabled = false;
  SwingLiftAdaptation off(p);
  off.update({0.0, false, Side::Left, 0.0, false, true});
  CHECK_EQ(off.extra(Side::Left), 0.0);
}

TEST_CASE(invalid_parameters_are_refused_with_the_field_named) {
  SwingLiftAdaptation::Parameters p;
  p.target_apex = -0.001;
  CHECK_THROWS_WITH(SwingLiftAdaptation{p}, std::invalid_argument, "target_apex");
  p = {};
  p.gain = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(SwingLiftAdaptation{p}, std::invalid_argument, "gain");
  p = {};
  p.max_extra = 0.06;
  CHECK_THROWS_WITH(SwingLiftAdaptation{p}, std::invalid_argument, "max_extra");
  p = {};
  p.engage_apex = 0.009;  // above target_apex
  CHECK_THROWS_WITH(SwingLiftAdaptation{p}, std::invalid_argument, "engage_apex");
  p = {};
  p.engage_steps = 0;
  CHECK_THROWS_WITH(SwingLiftAdaptation{p}, std::invalid_argument, "engage_steps");
  p = {};
  p.worn_extra = -0.001;
  CHECK_THROWS_WITH(SwingLiftAdaptation{p}, std::invalid_argument, "worn_extra");
}

NAOWALK_TEST_MAIN()
