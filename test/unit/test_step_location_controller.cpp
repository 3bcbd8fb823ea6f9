// StepLocationController: the correction is gain × (capture-point error at the switch − deadzone), lateral
// outward only, bounded and rate-limited, acting only inside the window before the switch; a new step starts
// from zero; non-finite input or an inactive cycle holds the correction (a measuring-only cycle still computes the
// error and the push test); a sagittal relocation lifts the swing foot in proportion and marks a detected push
// sagittal; bad parameters are refused by name.
// FootstepPlanner::relocateCurrentStep moves the current target within the step box and re-plans what follows.
#include "naowalk/footstep_planner.hpp"
#include "naowalk/step_location_controller.hpp"

#include "check.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

using namespace naowalk;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A measured state ahead of the commanded one by `dx`, `dy` in capture point (velocity gap only).
StepLocationController::Input pushed(const StepLocationController& c, double dxi_x, double dxi_y, double to_switch,
                                     Side swing = Side::Left) {
  StepLocationController::Input in;
  in.measured_velocity = Eigen::Vector2d(dxi_x, dxi_y) * c.omega();
  in.time_to_switch = to_switch;
  in.swing_side = swing;
  in.step_begin = 1.0;
  in.active = true;
  return in;
}

}  // namespace

TEST_CASE(correction_is_the_gain_times_the_error_beyond_the_deadzone) {
  StepLocationController::Parameters p;
  p.max_rate = 10.0;  // one cycle reaches the target here
  StepLocationController c(p);
  CHECK_NEAR(c.omega(), std::sqrt(9.81 / 0.255), 1e-12);
  // ξ gap (0.02, 0.02) m, 0.1 s before the switch: e = gap · e^{ω·0.1} (≈ 1.86 × gap).
  const double grow = std::exp(c.omega() * 0.1);
  const StepLocationController::Output o = c.update(pushed(c, 0.02, 0.02, 0.1));
  CHECK_NEAR(o.error.x(), 0.02 * grow, 1e-12);
  CHECK_NEAR(o.error.y(), 0.02 * grow, 1e-12);
  CHECK_NEAR(o.correction.x(), 0.5 * (0.02 * grow - 0.02), 1e-12);
  CHECK_NEAR(o.correction.y(), 0.5 * (0.02 * grow - 0.02), 1e-12);
  CHECK(o.changed);
  CHECK(!o.frozen);
  // Inside the deadzone nothing moves.
  StepLocationController quiet(p);
  const StepLocationController::Output q = quiet.update(pushed(quiet, 0.005, 0.005, 0.1));
  CHECK_EQ(q.correction.x(), 0.0);
  CHECK_EQ(q.correction.y(), 0.0);
}

TEST_CASE(lateral_correction_is_outward_only) {
  StepLocationController::Parameters p;
  p.max_rate = 10.0;
  // Left swing foot: outward is +y; an error toward −y (the support side) moves nothing sideways.
  StepLocationController left(p);
  CHECK_EQ(left.update(pushed(left, 0.0, -0.05, 0.1, Side::Left)).correction.y(), 0.0);
  StepLocationController left2(p);
  CHECK_GT(left2.update(pushed(left2, 0.0, 0.05, 0.1, Side::Left)).correction.y(), 0.0);
  // Right swing foot: outward is −y.
  StepLocationController right(p);
  CHECK_EQ(right.update(pushed(right, 0.0, 0.05, 0.1, Side::Right)).correction.y(), 0.0);
  StepLocationController right2(p);
  CHECK_LT(right2.update(pushed(right2, 0.0, -0.05, 0.1, Side::Right)).correction.y(), 0.0);
  // Sagittal goes both ways.
  StepLocationController back(p);
  CHECK_LT(back.update(pushed(back, -0.05, 0.0, 0.1)).correction.x(), 0.0);
}

TEST_CASE(bounds_rate_window_and_new_steps) {
  StepLocationController c;  // max_rate 1 m/s: 10 mm per 10 ms cycle
  StepLocationController::Output o = c.update(pushed(c, 0.2, 0.2, 0.1));
  CHECK_NEAR(o.correction.x(), 0.01, 1e-12);
  CHECK_NEAR(o.correction.y(), 0.01, 1e-12);
  CHECK(o.rate_limited);
  for (int k = 0; k < 30; ++k) o = c.update(pushed(c, 0.2, 0.2, 0.1));
  CHECK_NEAR(o.correction.x(), 0.04, 1e-12);  // max_sagittal
  CHECK_NEAR(o.correction.y(), 0.10, 1e-12);  // max_outward
  CHECK(o.saturated);
  CHECK(!o.changed);  // at the bound: the plan need not move again
  // Past the switch and before the window: held, frozen.
  for (double to_switch : {0.0, -0.01, 0.2}) {
    const StepLocationController::Output h = c.update(pushed(c, 0.0, 0.0, to_switch));
    CHECK(h.frozen);
    CHECK_NEAR(h.correction.y(), 0.10, 1e-12);
  }
  // Inactive or non-finite: held.
  StepLocationController::Input off = pushed(c, 0.0, 0.0, 0.1);
  off.active = false;
  CHECK_NEAR(c.update(off).correction.x(), 0.04, 1e-12);
  StepLocationController::Input bad = pushed(c, 0.0, 0.0, 0.1);
  bad.measured_com.x() = kNaN;
  const StepLocationController::Output b = c.update(bad);
  CHECK(b.frozen);
  CHECK(std::isfinite(b.error.x()));
  CHECK_NEAR(b.correction.x(), 0.04, 1e-12);
  // A new step starts from zero and says so (its plan must drop the old correction).
  StepLocationController::Input next = pushed(c, 0.0, 0.0, 0.1);
  next.step_begin = 1.25;
  const StepLocationController::Output n = c.update(next);
  CHECK(n.changed);
  CHECK_EQ(n.correction.x(), 0.0);
  CHECK_EQ(n.correction.y(), 0.0);
  c.reset();
  CHECK_EQ(c.update(pushed(c, 0.0, 0.0, 0.1)).correction.x(), 0.0);
}

TEST_CASE(parameters_are_validated_by_name) {
  auto with = [](auto set) {
    StepLocationController::Parameters p;
    set(p);
    return p;
  };
  CHECK_THROWS_WITH(StepLocationController(with([](auto& p) { p.com_height = 0.0; })), std::invalid_argument,
                    "com_height");
  CHECK_THROWS_WITH(StepLocationController(with([](auto& p) { p.gain = -0.1; })), std::invalid_argument, "gain");
  CHECK_THROWS_WITH(StepLocationController(with([](auto& p) { p.deadzone_lateral = kNaN; })),
                    std::invalid_argument, "deadzone_lateral");
  CHECK_THROWS_WITH(StepLocationController(with([](auto& p) { p.max_outward = 0.5; })), std::invalid_argument,
                    "max_outward");
  CHECK_THROWS_WITH(StepLocationController(with([](auto& p) { p.max_rate = 0.0; })), std::invalid_argument,
                    "max_rate");
  CHECK_THROWS_WITH(StepLocationController(with([](auto& p) { p.window = 2.0; })), std::invalid_argument,
                    "window");
  CHECK_THROWS_WITH(StepLocationController(with([](auto& p) { p.after_switch = -1.0; })), std::invalid_argument,
                    "after_switch");
  CHECK_THROWS_WITH(StepLocationController(with([](auto& p) { p.com_shift = 1.5; })), std::invalid_argument,
                    "com_shift");
  CHECK_THROWS_WITH(StepLocationController(with([](auto& p) { p.worn_com_shift = -0.1; })), std::invalid_argument,
                    "worn_com_shift");
  CHECK_THROWS_WITH(StepLocationController(with([](auto& p) { p.push_error = 0.0; })), std::invalid_argument,
                    "push_error");
  CHECK_THROWS_WITH(StepLocationController(with([](auto& p) { p.bias_time = -1.0; })), std::invalid_argument,
                    "bias_time");
  CHECK_THROWS_WITH(StepLocationController(with([](auto& p) { p.fast_turn_push_error = 0.1; })),
                    std::invalid_argument, "fast_turn_push_error");  // below push_error
  CHECK_THROWS_WITH(StepLocationController(with([](auto& p) { p.push_lift = 0.06; })), std::invalid_argument,
                    "push_lift");
  CHECK_THROWS_WITH(StepLocationController(with([](auto& p) { p.push_lift_ratio = kNaN; })),
                    std::invalid_argument, "push_lift_ratio");
  CHECK_THROWS_WITH(StepLocationController(with([](auto& p) { p.push_reach = 0.3; })), std::invalid_argument,
                    "push_reach");
  CHECK_THROWS_WITH(StepLocationController(with([](auto& p) { p.push_reach_backward = -0.01; })),
                    std::invalid_argument, "push_reach_backward");
  CHECK_THROWS_WITH(StepLocationController(with([](auto& p) { p.max_backward = kNaN; })), std::invalid_argument,
                    "max_backward");
  CHECK_THROWS_WITH(StepLocationController(with([](auto& p) { p.inertial_trigger = -0.01; })), std::invalid_argument,
                    "inertial_trigger");
  CHECK_THROWS_WITH(StepLocationController(with([](auto& p) { p.inertial_trigger = kNaN; })), std::invalid_argument,
                    "inertial_trigger");
}

TEST_CASE(a_sagittal_relocation_lifts_the_swing_foot_in_proportion_and_a_lateral_one_does_not) {
  StepLocationController c;  // push_lift 0.01 m at max_sagittal 0.04 m, ratio 2, max_rate 1 m/s
  // A forward push: the lift follows |Δu_x| / max_sagittal, so it ramps with the rate-limited correction.
  StepLocationController::Output o = c.update(pushed(c, 0.2, 0.0, 0.1));
  CHECK_NEAR(o.correction.x(), 0.01, 1e-12);
  CHECK_NEAR(o.lift, 0.0025, 1e-12);
  for (int k = 0; k < 10; ++k) o = c.update(pushed(c, 0.2, 0.0, 0.1));
  CHECK_NEAR(o.lift, 0.01, 1e-12);  // saturated at max_sagittal: the whole push_lift
  // Held to the touchdown once the window has closed (the correction is held too), gone with the next step.
  CHECK_NEAR(c.update(pushed(c, 0.0, 0.0, -0.02)).lift, 0.01, 1e-12);
  StepLocationController::Input next = pushed(c, 0.0, 0.0, 0.1);
  next.step_begin = 1.25;
  CHECK_EQ(c.update(next).lift, 0.0);
  // Backward the same, up to max_backward (0.09 m); the lift saturates at max_sagittal.
  StepLocationController back;
  for (int k = 0; k < 10; ++k) o = back.update(pushed(back, -0.2, 0.0, 0.1));
  CHECK_NEAR(o.correction.x(), -0.09, 1e-12);
  CHECK_NEAR(o.lift, 0.01, 1e-12);
  StepLocationController::Parameters sp;
  sp.max_backward = 0.03;
  StepLocationController short_back(sp);
  for (int k = 0; k < 10; ++k) o = short_back.update(pushed(short_back, -0.2, 0.0, 0.1));
  CHECK_NEAR(o.correction.x(), -0.03, 1e-12);
  CHECK_NEAR(o.lift, 0.0075, 1e-12);
  // Mostly lateral (|e_x| < 2 |e_y|): the foot moves forward, but does not rise.
  StepLocationController side;
  for (int k = 0; k < 10; ++k) o = side.update(pushed(side, 0.2, 0.15, 0.1));
  CHECK_NEAR(o.correction.x(), 0.04, 1e-12);
  CHECK_EQ(o.lift, 0.0);
  // The direction is judged once, when the sagittal relocation starts, and kept for the step (no chattering).
  StepLocationController turns;
  o = turns.update(pushed(turns, 0.2, 0.0, 0.1));
  CHECK_GT(o.lift, 0.0);
  for (int k = 0; k < 10; ++k) o = turns.update(pushed(turns, 0.2, 0.3, 0.1));
  CHECK_NEAR(o.lift, 0.01, 1e-12);
  for (int k = 0; k < 10; ++k) o = side.update(pushed(side, 0.2, 0.0, 0.1));
  CHECK_EQ(o.lift, 0.0);
  // Measuring only (not `full`): nothing moves, nothing rises.
  StepLocationController measuring;
  StepLocationController::Input m = pushed(measuring, 0.2, 0.0, 0.1);
  m.active = false;
  m.measuring = true;
  CHECK_EQ(measuring.update(m).lift, 0.0);
  // push_lift 0: off.
  StepLocationController::Parameters p;
  p.push_lift = 0.0;
  StepLocationController off(p);
  for (int k = 0; k < 10; ++k) o = off.update(pushed(off, 0.2, 0.0, 0.1));
  CHECK_EQ(o.lift, 0.0);
}

TEST_CASE(a_lasting_sagittal_com_offset_is_removed_as_bias_and_a_push_is_not) {
  StepLocationController::Parameters p;
  p.deadzone_sagittal = 0.0;
  p.max_rate = 10.0;
  StepLocationController c(p);
  const double a = 0.01 / p.bias_time;  // the filter's share per 10 ms cycle
  // The measured CoM trails the commanded one by 5 cm for 10 s (two time constants): the filter follows the
  // offset exactly, and what it holds is removed from the error at the switch.
  StepLocationController::Input in = pushed(c, 0.0, 0.0, 0.5);  // outside the window: the filter runs anyway
  in.measured_com = Eigen::Vector2d(-0.05, 0.03);
  const int n = 1000;
  StepLocationController::Output out;
  for (int i = 0; i < n; ++i) out = c.update(in);
  CHECK_NEAR(out.bias, -0.05 * (1.0 - std::pow(1.0 - a, n)), 1e-12);
  CHECK(out.frozen);
  in.time_to_switch = 0.1;
  out = c.update(in);
  const double grow = std::exp(c.omega() * 0.1);
  CHECK_NEAR(out.error.x(), (-0.05 - out.bias) * grow, 1e-12);
  CHECK_NEAR(out.error.y(), 0.03 * grow, 1e-12);  // a lateral offset is not filtered
  // A push (a capture-point gap that appears now) is seen whole, and while it is detected the filter holds.
  in.measured_velocity = Eigen::Vector2d(0.1, 0.0) * c.omega();
  out = c.update(in);
  CHECK(out.push_detected);
  const double held = out.bias;
  CHECK_NEAR(out.error.x(), (-0.05 - held + 0.1) * grow, 1e-12);
  in.measured_com = Eigen::Vector2d(-0.15, 0.0);
  for (int i = 0; i < 10; ++i) out = c.update(in);
  CHECK_EQ(out.bias, held);
  // Inactive cycles neither update nor report it; reset() forgets it.
  in.active = false;
  CHECK_EQ(c.update(in).bias, 0.0);
  in.active = true;
  c.reset();
  in.measured_velocity.setZero();
  CHECK_NEAR(c.update(in).bias, -0.15 * a, 1e-15);  // from 0 again

  // bias_time 0: nothing is removed.
  p.bias_time = 0.0;
  StepLocationController off(p);
  in.measured_com = Eigen::Vector2d(-0.05, 0.0);
  for (int i = 0; i < 100; ++i) out = off.update(in);
  CHECK_EQ(out.bias, 0.0);
  CHECK_NEAR(out.error.x(), -0.05 * grow, 1e-12);
}

TEST_CASE(the_outward_correction_reads_the_inertial_lateral_error_once_it_passes_the_trigger) {
  StepLocationController::Parameters p;
  p.max_rate = 10.0;
  const double grow = std::exp(StepLocationController(p).omega() * 0.1);  // e = ξ gap · grow, 0.1 s before the switch
  // The kinematic estimate shows no lateral error yet; the inertial one shows the push: a ξ gap of 0.05 m outward,
  // e = 0.093 m > inertial_trigger 0.08 m.
  StepLocationController c(p);
  StepLocationController::Input in = pushed(c, 0.0, 0.0, 0.1, Side::Left);
  in.inertial_lateral_velocity = 0.05 * c.omega();
  StepLocationController::Output o = c.update(in);
  CHECK_NEAR(o.lateral_error, 0.05 * grow, 1e-12);
  CHECK_NEAR(o.correction.y(), 0.5 * (0.05 * grow - 0.02), 1e-12);
  CHECK_EQ(o.error.y(), 0.0);  // e, the push test and the lift's verdict keep the kinematic velocity
  CHECK(!o.push_detected);
  CHECK_EQ(o.correction.x(), 0.0);
  // Latched for the step: the inertial error keeps counting once below the trigger (0.03 m gap: e = 0.056 m) ...
  in.inertial_lateral_velocity = 0.03 * c.omega();
  o = c.update(in);
  CHECK_NEAR(o.lateral_error, 0.03 * grow, 1e-12);
  CHECK_NEAR(o.correction.y(), 0.5 * (0.03 * grow - 0.02), 1e-12);
  // ... until the next step, which starts from the kinematic error again.
  in.step_begin = 1.25;
  o = c.update(in);
  CHECK_EQ(o.lateral_error, 0.0);
  CHECK_EQ(o.correction.y(), 0.0);
  // Below the trigger (undisturbed walking reaches 0.04 m on the spot), and inward however large, the kinematic e_y
  // counts: a kinematic outward error moves the foot as it did without the inertial velocity.
  StepLocationController k(p);
  in = pushed(k, 0.0, 0.1, 0.1, Side::Left);
  in.inertial_lateral_velocity = -0.2 * k.omega();
  o = k.update(in);
  CHECK_NEAR(o.lateral_error, 0.1 * grow, 1e-12);
  CHECK_GT(o.correction.y(), 0.0);
  CHECK(o.push_detected);
  // A right swing foot: outward is −y.
  StepLocationController r(p);
  in = pushed(r, 0.0, 0.0, 0.1, Side::Right);
  in.inertial_lateral_velocity = -0.05 * r.omega();
  o = r.update(in);
  CHECK_NEAR(o.lateral_error, -0.05 * grow, 1e-12);
  CHECK_LT(o.correction.y(), 0.0);
  // Not finite (not given, or a bad estimate): the kinematic velocity, as without it.
  for (double bad : {kNaN, std::numeric_limits<double>::infinity()}) {
    StepLocationController f(p);
    in = pushed(f, 0.0, 0.05, 0.1, Side::Left);
    in.inertial_lateral_velocity = bad;
    o = f.update(in);
    CHECK_NEAR(o.lateral_error, o.error.y(), 1e-15);
    CHECK_NEAR(o.correction.y(), 0.5 * (0.05 * grow - 0.02), 1e-12);
  }
}

TEST_CASE(a_push_is_an_error_beyond_push_error_latched_for_the_step) {
  StepLocationController c;
  const double grow = std::exp(c.omega() * 0.1);
  CHECK(!c.update(pushed(c, 0.10 / grow, 0.0, 0.1)).push_detected);  // |e| = 0.10 m: the gait's own lag
  CHECK(c.update(pushed(c, -0.13 / grow, 0.0, 0.1)).push_detected);  // 0.13 m: a push
  CHECK(c.update(pushed(c, 0.0, 0.0, 0.1)).push_detected);           // latched ...
  CHECK(c.update(pushed(c, 0.0, 0.0, 0.0)).push_detected);           // ... past the switch too
  StepLocationController::Input next = pushed(c, 0.0, 0.0, 0.1);
  next.step_begin = 1.25;
  CHECK(!c.update(next).push_detected);  // until the next step
}

TEST_CASE(a_sagittal_push_is_a_detected_push_the_lift_verdict_finds_sagittal) {
  // The hip strategy's trigger (sagittal_balance.hpp): push_detected and the push lift's verdict, for the step.
  StepLocationController c;
  StepLocationController::Output o = c.update(pushed(c, -0.2, 0.0, 0.1));  // |e| ≈ 0.33 m backward
  CHECK(o.push_detected);
  CHECK(o.sagittal_push);
  CHECK(c.update(pushed(c, 0.0, 0.0, -0.02)).sagittal_push);  // held past the switch (frozen) ...
  StepLocationController::Input next = pushed(c, 0.0, 0.0, 0.1);
  next.step_begin = 1.25;
  CHECK(!c.update(next).sagittal_push);  // ... until the next step
  // A lateral push (|e_x| < 2 |e_y| when the sagittal relocation starts) is no sagittal push.
  StepLocationController side;
  o = side.update(pushed(side, 0.2, 0.15, 0.1));
  CHECK(o.push_detected);
  CHECK(!o.sagittal_push);
  // An error below push_error moves the foot but is no push.
  StepLocationController small;
  o = small.update(pushed(small, 0.05, 0.0, 0.01));
  CHECK_GT(o.correction.x(), 0.0);
  CHECK(!o.push_detected);
  CHECK(!o.sagittal_push);
  // Measuring only (not `full`): the relocation never starts, so there is no verdict.
  StepLocationController measuring;
  StepLocationController::Input m = pushed(measuring, -0.2, 0.0, 0.1);
  m.active = false;
  m.measuring = true;
  o = measuring.update(m);
  CHECK(o.push_detected);
  CHECK(!o.sagittal_push);
}

TEST_CASE(measuring_only_computes_the_error_and_the_push_but_never_moves_the_target) {
  // Every configuration but `full` measures (Input::measuring): e, the bias and push_detected as `full` would
  // see them (the engine's swing lift adaptation skips pushed steps), with the correction held at zero.
  StepLocationController::Parameters p;
  p.max_rate = 10.0;
  StepLocationController measuring(p), full(p);
  const double grow = std::exp(measuring.omega() * 0.1);
  StepLocationController::Input in = pushed(measuring, 0.13 / grow, 0.05 / grow, 0.1);
  const StepLocationController::Output f = full.update(in);
  in.active = false;
  in.measuring = true;
  const StepLocationController::Output m = measuring.update(in);
  CHECK_NEAR(m.error.x(), f.error.x(), 1e-15);
  CHECK_NEAR(m.error.y(), f.error.y(), 1e-15);
  CHECK(m.push_detected);
  CHECK(f.push_detected);
  CHECK_GT(f.correction.norm(), 0.0);
  CHECK_EQ(m.correction.x(), 0.0);
  CHECK_EQ(m.correction.y(), 0.0);
  CHECK(m.frozen);
  // Neither measuring nor active: nothing is computed.
  StepLocationController idle(p);
  in.measuring = false;
  const StepLocationController::Output i = idle.update(in);
  CHECK_EQ(i.error.x(), 0.0);
  CHECK(!i.push_detected);
}

TEST_CASE(a_fast_turn_raises_the_push_threshold) {
  // push_error 0.12 m walking straight or turning up to 1.5 rad/s (f = 0), fast_turn_push_error 0.3 m at the box's
  // 2 rad/s (f = 1), linear in between: 0.21 m at f = 0.5. Non-finite f counts as 0, f outside [0, 1] is clamped.
  const auto detected = [](double error, double f) {
    StepLocationController c;
    StepLocationController::Input in = pushed(c, error / std::exp(c.omega() * 0.1), 0.0, 0.1);
    in.fast_turn = f;
    return c.update(in).push_detected;
  };
  CHECK(detected(0.13, 0.0));
  CHECK(!detected(0.13, 1.0));
  CHECK(!detected(0.29, 1.0));
  CHECK(detected(0.31, 1.0));
  CHECK(!detected(0.20, 0.5));
  CHECK(detected(0.22, 0.5));
  CHECK(!detected(0.29, 7.0));
  CHECK(detected(0.13, kNaN));
}

TEST_CASE(lipm_prediction_is_the_closed_form_solution) {
  const double w = 6.2, x = 0.01, v = 0.05, dt = 0.05;
  double x1 = 0.0, v1 = 0.0;
  lipmPredict(x, v, w, dt, x1, v1);
  CHECK_NEAR(x1, x * std::cosh(w * dt) + v / w * std::sinh(w * dt), 1e-15);
  CHECK_NEAR(v1, x * w * std::sinh(w * dt) + v * std::cosh(w * dt), 1e-15);
  // The capture point x + v/ω grows by e^{ωdt}.
  CHECK_NEAR(x1 + v1 / w, (x + v / w) * std::exp(w * dt), 1e-12);
}

TEST_CASE(planner_relocates_the_current_step_within_the_box_and_replans_after_it) {
  FootstepPlanner fp;
  fp.setRequest(WalkRequest::walkOnSpot());
  double t = 0.0;
  for (; t < 1.0; t += 0.01) fp.update(t, t + 1.0);
  const std::size_t c = fp.plan().indexAt(t);
  const Step before = fp.plan()[c];
  CHECK(before.support != Support::Double);
  const Pose2 sup = before.supportFoot();
  const double out = before.swingSide() == Side::Left ? 1.0 : -1.0;
  bool clipped = true;
  Pose2 rel = fp.relocateCurrentStep(t, Eigen::Vector2d(0.03, out * 0.04), &clipped);
  CHECK(!clipped);
  CHECK_NEAR(rel.x, 0.03, 1e-12);
  CHECK_NEAR(std::fabs(rel.y), 0.10 + 0.04, 1e-12);
  CHECK_EQ(fp.plan().size(), c + 1);  // later steps dropped ...
  fp.update(t, t + 1.0);
  const Step& next = fp.plan()[c + 1];  // ... and re-planned from the moved foot
  const Pose2 moved = sup.compose(rel);
  const Pose2 next_start = before.swingSide() == Side::Left ? next.left : next.right;
  CHECK_NEAR(next_start.x, moved.x, 1e-12);
  CHECK_NEAR(next_start.y, moved.y, 1e-12);
  // A correction replaces the previous one (it is relative to the planned target), and the box clips it.
  rel = fp.relocateCurrentStep(t, Eigen::Vector2d(0.5, out * 0.5), &clipped);
  CHECK(clipped);
  CHECK_NEAR(rel.x, fp.parameters().max_step_forward, 1e-12);
  // A pushed step may reach further (the engine passes location.push_reach and push_reach_backward); never less
  // than the box, NaN → the box.
  CHECK_NEAR(fp.relocateCurrentStep(t, Eigen::Vector2d(0.5, 0.0), 0.10, 0.0, &clipped).x, 0.10, 1e-12);
  CHECK_NEAR(fp.relocateCurrentStep(t, Eigen::Vector2d(0.5, 0.0), 0.02, 0.0, &clipped).x, 0.08, 1e-12);
  CHECK_NEAR(fp.relocateCurrentStep(t, Eigen::Vector2d(0.5, 0.0), kNaN, 0.0, &clipped).x, 0.08, 1e-12);
  const double box_back = fp.parameters().max_step_backward;
  CHECK_NEAR(fp.relocateCurrentStep(t, Eigen::Vector2d(-0.5, 0.0), &clipped).x, -box_back, 1e-12);
  CHECK_NEAR(fp.relocateCurrentStep(t, Eigen::Vector2d(-0.5, 0.0), 0.0, 0.10, &clipped).x, -0.10, 1e-12);
  CHECK_NEAR(fp.relocateCurrentStep(t, Eigen::Vector2d(-0.07, 0.0), 0.0, 0.10, &clipped).x, -0.07, 1e-12);
  CHECK(!clipped);
  CHECK_NEAR(fp.relocateCurrentStep(t, Eigen::Vector2d(-0.5, 0.0), 0.0, 0.02, &clipped).x, -box_back, 1e-12);
  CHECK_NEAR(fp.relocateCurrentStep(t, Eigen::Vector2d(-0.5, 0.0), 0.0, kNaN, &clipped).x, -box_back, 1e-12);
  rel = fp.relocateCurrentStep(t, Eigen::Vector2d(0.5, out * 0.5), &clipped);
  CHECK_NEAR(std::fabs(rel.y), fp.parameters().max_separation, 1e-12);
  CHECK_EQ(fp.plan()[c].planned_target.x, before.planned_target.x);
  // Non-finite input or standing: nothing changes.
  const Pose2 target = fp.plan()[c].swing_target;
  fp.relocateCurrentStep(t, Eigen::Vector2d(kNaN, 0.0));
  CHECK_EQ(fp.plan()[c].swing_target.x, target.x);
  FootstepPlanner standing;
  standing.relocateCurrentStep(0.0, Eigen::Vector2d(0.05, 0.05), &clipped);
  CHECK(!clipped);
  CHECK(standing.plan()[0].support == Support::Double);
}

NAOWALK_TEST_MAIN()
