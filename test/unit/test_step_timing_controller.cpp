// Tests of StepTimingController (paper Eqs. 12–15, paper-notes.md §3) against forward integration of the LIPM,
// every domain case of the paper-notes.md §3 table, mirror symmetry, the decision rules and the E_t calibrator.
#include <naowalk/step_timing_controller.hpp>

#include "allocation_counter.hpp"
#include "check.hpp"

#include <cmath>
#include <limits>
#include <string>

using namespace naowalk;

namespace {

constexpr double kH = 0.255;
const double kK = std::sqrt(kGravity / kH);
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// RK4 integration of ÿ = k² y (pivot at the origin) for `duration` seconds in n steps.
void integrate(double& y, double& v, double duration, int n) {
  const double h = duration / n;
  for (int i = 0; i < n; ++i) {
    const double k1y = v, k1v = kK * kK * y;
    const double k2y = v + 0.5 * h * k1v, k2v = kK * kK * (y + 0.5 * h * k1y);
    const double k3y = v + 0.5 * h * k2v, k3v = kK * kK * (y + 0.5 * h * k2y);
    const double k4y = v + h * k3v, k4v = kK * kK * (y + h * k3y);
    y += h / 6.0 * (k1y + 2 * k2y + 2 * k3y + k4y);
    v += h / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v);
  }
}

bool allFinite(const StepTimingDecision& d) {
  return std::isfinite(d.delay) && std::isfinite(d.dt_s) && std::isfinite(d.dt_s_min) &&
         std::isfinite(d.energy) && std::isfinite(d.t_n) && std::isfinite(d.y0) && std::isfinite(d.progress);
}

StepTimingInput rightSupport(double y, double v, double sch = 0.1, double S = 0.1) {
  StepTimingInput in;
  in.support = Side::Right;
  in.com_y = y;
  in.com_vy = v;
  in.step_y = S;  // right support: the next (left) foot is at +y
  in.time_to_exchange = sch;
  in.cycle_time = 0.01;
  return in;
}

}  // namespace

TEST_CASE(eq15_exchange_time_matches_forward_integration) {
  const double et = -0.037, S = 0.10;
  // Before the apex (moving toward the pivot), at the apex, and after it.
  const double states[][2] = {{0.06, -0.20}, {0.045, -0.12}, {0.0406, 0.0}, {0.042, 0.08}, {0.03, -0.05}};
  for (const auto& s : states) {
    const ExchangeTiming r = StepTimingController::solve(s[0], s[1], S, kK, et);
    CHECK(r.orbit == OrbitCase::Apex);
    CHECK_GT(r.dt, 0.0);
    double y = s[0], v = s[1];
    integrate(y, v, r.dt, 20000);
    CHECK_NEAR(StepTimingController::orbitalEnergy(y, v, S, kK), et, 1e-6);
    CHECK_GT(v, 0.0);  // the crossing is on the rising branch (after the apex)
    // Apex-relative quantities of Eqs. 12, 13 agree with the closed-form trajectory y0·cosh(k t).
    CHECK_NEAR(r.y0 * std::cosh(kK * r.t_n), s[0], 1e-12);
    CHECK_NEAR(r.y0 * kK * std::sinh(kK * r.t_n), s[1], 1e-12);
    CHECK_NEAR(r.dt, r.t_s - r.t_n, 1e-15);
    // 10 ms earlier the target is not yet reached.
    double y2 = s[0], v2 = s[1];
    integrate(y2, v2, r.dt - 0.01, 20000);
    CHECK_LT(StepTimingController::orbitalEnergy(y2, v2, S, kK), et);
  }
}

TEST_CASE(eq14_closed_form_equals_state_form) {
  const ExchangeTiming r = StepTimingController::solve(0.05, -0.1, 0.1, kK, -0.03);
  for (double t : {-0.1, 0.0, 0.07, 0.2}) {
    const double y = r.y0 * std::cosh(kK * t), v = r.y0 * kK * std::sinh(kK * t);
    const double closed = 0.5 * kK * kK * (2 * r.y0 * 0.1 * std::cosh(kK * t) - r.y0 * r.y0 - 0.01);
    CHECK_NEAR(StepTimingController::orbitalEnergy(y, v, 0.1, kK), closed, 1e-12);
  }
}

TEST_CASE(nominal_apex_gives_notes_edge_bound_and_silence) {
  // paper-notes.md §3: nominal walking at the apex, Δt_smin ≈ 0.056–0.068 s against 0.125 s scheduled. The MPC gait
  // (paper-notes.md §1) swings ±9.4 mm about the midline, so the apex is 0.05 − 0.0094 m from the foot centre.
  StepTimingController c;
  const StepTimingDecision d = c.update(rightSupport(0.0406, 0.0, 0.125));
  CHECK(d.centre_case == OrbitCase::Apex);
  CHECK(d.edge_case == OrbitCase::Apex);
  CHECK_NEAR(d.dt_s_min, 0.0553, 0.002);   // value for E_t = −0.037, h = 0.255, d_out = 0.05
  CHECK_GT(d.dt_s, d.dt_s_min);            // the edge pivot is the lower bound
  CHECK_NEAR(d.t_n, 0.0, 1e-15);
  CHECK_NEAR(d.y0, 0.0406, 1e-15);
  CHECK_EQ(d.delay, 0.0);
  CHECK(d.reason == DelayReason::None);
}

TEST_CASE(domain_no_rebound_ratio_below_minus_one) {
  // Moving toward the pivot faster than k·y: passes over it and falls outward (ξ = y + ẏ/k < 0).
  const ExchangeTiming r = StepTimingController::solve(0.03, -0.30, 0.1, kK, -0.037);
  CHECK(r.orbit == OrbitCase::NoRebound);
  CHECK_EQ(r.dt, StepTimingController::kNoExchange);
  CHECK_EQ(r.y0, 0.0);
  CHECK_NEAR(r.ratio, -(1.0 - 1e-6), 1e-15);
  CHECK_NEAR(r.t_n, std::atanh(-(1.0 - 1e-6)) / kK, 1e-12);
  CHECK(std::isfinite(r.t_n));
}

TEST_CASE(domain_no_rebound_outside_the_pivot) {
  // y ≤ 0: the CoM is outside the pivot and not moving inward fast enough.
  for (double v : {0.0, -0.1, 0.05}) {
    const ExchangeTiming r = StepTimingController::solve(-0.01, v, 0.1, kK, -0.037);
    CHECK(r.orbit == OrbitCase::NoRebound);
    CHECK_EQ(r.dt, StepTimingController::kNoExchange);
    CHECK(std::isfinite(r.t_n));
  }
  // Exactly on the pivot at rest: stalls, never rebounds; ratio defined as 0.
  const ExchangeTiming r0 = StepTimingController::solve(0.0, 0.0, 0.1, kK, -0.037);
  CHECK(r0.orbit == OrbitCase::NoRebound);
  CHECK_EQ(r0.t_n, 0.0);
  // Through the controller: centre pivot gives no rebound, but the outer-edge pivot still has an apex,
  // so Δt_smin is finite and the step is delayed (EdgeBound), recoverable by timing.
  StepTimingController c;
  const StepTimingDecision d = c.update(rightSupport(-0.01, 0.02, 0.1));
  CHECK(d.no_rebound);
  CHECK(!d.not_recoverable);
  CHECK_EQ(d.dt_s, StepTimingController::kNoExchange);
  CHECK(d.edge_case == OrbitCase::Apex);
  CHECK_GT(d.dt_s_min, 0.1);
  CHECK_LT(d.dt_s_min, 2.0);
  CHECK(d.reason == DelayReason::EdgeBound);
  CHECK_EQ(d.delay, 0.01);
  CHECK(allFinite(d));
}

TEST_CASE(domain_not_recoverable_by_timing) {
  // Beyond the outer edge and moving outward: no apex even for the edge pivot.
  StepTimingController c;
  const StepTimingDecision d = c.update(rightSupport(-0.06, -0.1, 0.1));
  CHECK(d.no_rebound);
  CHECK(d.not_recoverable);
  CHECK_EQ(d.dt_s_min, StepTimingController::kNoExchange);
  CHECK(d.reason == DelayReason::EdgeBound);  // keep delaying up to the cap (paper-notes.md §3)
  StepTimingInput in = rightSupport(-0.06, -0.1, 0.1);
  in.delay_applied = 0.5;
  const StepTimingDecision capped = c.update(in);
  CHECK(capped.reason == DelayReason::CapReached);
  CHECK_EQ(capped.delay, 0.0);
  CHECK(allFinite(capped));
}

TEST_CASE(domain_no_apex_surplus_energy) {
  // ẏ/(k y) ≥ 1: no apex, heading to the next foot: Δt = 0.
  const ExchangeTiming r = StepTimingController::solve(0.03, 0.30, 0.1, kK, -0.037);
  CHECK(r.orbit == OrbitCase::NoApex);
  CHECK_EQ(r.dt, 0.0);
  CHECK_NEAR(r.ratio, 1.0 - 1e-6, 1e-15);
  CHECK(std::isfinite(r.t_n));
  // Crossing the pivot inward from outside (y < 0, ξ > 0) is the same case, not "no rebound".
  const ExchangeTiming c = StepTimingController::solve(-0.005, 0.2, 0.1, kK, -0.037);
  CHECK(c.orbit == OrbitCase::NoApex);
  CHECK_EQ(c.dt, 0.0);
  // y = 0 moving inward: ratio +∞ → clamped.
  const ExchangeTiming z = StepTimingController::solve(0.0, 0.1, 0.1, kK, -0.037);
  CHECK(z.orbit == OrbitCase::NoApex);
  CHECK_NEAR(z.ratio, 1.0 - 1e-6, 1e-15);
}

TEST_CASE(domain_acosh_argument_below_one) {
  // A target far below the apex energy: met at every instant → Δt = 0, even before the apex.
  const ExchangeTiming r = StepTimingController::solve(0.05, -0.1, 0.1, kK, -0.5);
  CHECK(r.orbit == OrbitCase::TargetMet);
  CHECK_EQ(r.dt, 0.0);
  CHECK_GT(r.y0, 0.0);
  CHECK_LT(r.t_n, 0.0);
  // Already past the target on the rising branch: Δt = 0, not negative.
  const ExchangeTiming past = StepTimingController::solve(0.045, 0.25, 0.1, kK, -0.037);  // E_sw = −0.027
  CHECK(past.orbit == OrbitCase::Apex);
  CHECK_EQ(past.dt, 0.0);
}

TEST_CASE(domain_ratio_near_plus_minus_one) {
  for (double sgn : {1.0, -1.0}) {
    const double y = 0.04;
    const double v = sgn * kK * y * (1.0 - 1e-12);  // |ratio| just below 1: atanh ≈ 14, clamped
    const ExchangeTiming r = StepTimingController::solve(y, v, 0.1, kK, -0.037);
    CHECK(std::isfinite(r.t_n));
    CHECK_LE(std::fabs(r.t_n), std::atanh(1.0 - 1e-6) / kK + 1e-12);
    CHECK(std::isfinite(r.y0));
    CHECK_GE(r.y0, 0.0);
    CHECK_LT(r.y0, 1e-6 * 0.04 * 10);  // √ form: y·√(1 − r²) ≈ 0.04·1.4e-6
    CHECK(std::isfinite(r.dt));
    CHECK_GE(r.dt, 0.0);
  }
  // Slightly inside, ratio −(1 − 1e-4): a valid apex far away, long finite wait.
  const ExchangeTiming far = StepTimingController::solve(0.04, -kK * 0.04 * (1 - 1e-4), 0.1, kK, -0.037);
  CHECK(far.orbit == OrbitCase::Apex);
  CHECK(std::isfinite(far.dt));
  CHECK_GT(far.dt, 0.5);
}

TEST_CASE(invalid_inputs_give_no_decision) {
  StepTimingController c;
  StepTimingInput bad = rightSupport(kNaN, 0.0);
  StepTimingDecision d = c.update(bad);
  CHECK(d.invalid_input);
  CHECK_EQ(d.delay, 0.0);
  CHECK(allFinite(d));
  bad = rightSupport(0.04, 0.0, 0.1, -0.1);  // next origin on the wrong side
  d = c.update(bad);
  CHECK(d.invalid_input);
  CHECK_EQ(d.delay, 0.0);
  bad = rightSupport(0.04, 0.0);
  bad.cycle_time = 0.0;
  CHECK(c.update(bad).invalid_input);
  bad = rightSupport(0.04, std::numeric_limits<double>::infinity());
  d = c.update(bad);
  CHECK(d.invalid_input);
  CHECK(allFinite(d));
  CHECK(StepTimingController::solve(0.04, 0.0, 0.0, kK, -0.037).orbit == OrbitCase::Invalid);
  CHECK_EQ(StepTimingController::orbitalEnergy(kNaN, 0, 0.1, kK), 0.0);
}

TEST_CASE(mirror_symmetry_left_and_right_support) {
  StepTimingController c;
  const double states[][3] = {{0.045, -0.12, 0.10}, {0.02, 0.3, 0.05}, {-0.01, 0.02, 0.2}, {0.05, -0.4, 0.01}};
  for (const auto& s : states) {
    StepTimingInput r = rightSupport(s[0], s[1], s[2]);
    StepTimingInput l = r;
    l.support = Side::Left;
    l.com_y = -r.com_y;
    l.com_vy = -r.com_vy;
    l.step_y = -r.step_y;
    const StepTimingDecision a = c.update(r), b = c.update(l);
    CHECK_EQ(a.dt_s, b.dt_s);
    CHECK_EQ(a.dt_s_min, b.dt_s_min);
    CHECK_EQ(a.energy, b.energy);
    CHECK_EQ(a.t_n, b.t_n);
    CHECK_EQ(a.y0, b.y0);
    CHECK_EQ(a.delay, b.delay);
    CHECK(a.reason == b.reason);
    CHECK(a.centre_case == b.centre_case);
  }
  // A left-support state written with the right-support signs is nonsense (next foot on the outside).
  StepTimingInput wrong = rightSupport(0.045, -0.12);
  wrong.support = Side::Left;
  CHECK(c.update(wrong).invalid_input);
}

TEST_CASE(halfway_rule_and_cap) {
  StepTimingController c;
  // Due this cycle, edge bound satisfied (surplus energy), CoM at 40 % of the way: hold one cycle.
  StepTimingDecision d = c.update(rightSupport(0.040, 0.3, 0.01));
  CHECK_EQ(d.dt_s_min, 0.0);
  CHECK_NEAR(d.progress, 0.40, 1e-12);
  CHECK(d.reason == DelayReason::HalfwayRule);
  CHECK_EQ(d.delay, 0.01);
  // At 46 % it goes.
  d = c.update(rightSupport(0.046, 0.3, 0.01));
  CHECK(d.reason == DelayReason::None);
  CHECK_EQ(d.delay, 0.0);
  // Not due yet (two cycles left): the 45 % rule does not act.
  d = c.update(rightSupport(0.040, 0.3, 0.02));
  CHECK(d.reason == DelayReason::None);
  // The cap refuses delays beyond max_total_delay.
  StepTimingInput in = rightSupport(0.040, 0.3, 0.01);
  in.delay_applied = 0.49;
  CHECK(c.update(in).reason == DelayReason::HalfwayRule);
  in.delay_applied = 0.495;
  d = c.update(in);
  CHECK(d.reason == DelayReason::CapReached);
  CHECK_EQ(d.delay, 0.0);
}

TEST_CASE(walking_caps_the_delay_by_the_sagittal_travel) {
  StepTimingController c;  // max_total_delay 0.5 s, max_delay_travel 0.04 m
  CHECK_EQ(c.delayCap(0.0), 0.5);
  CHECK_NEAR(c.delayCap(0.2), 0.2, 1e-12);   // 0.04 m at 0.2 m/s
  CHECK_NEAR(c.delayCap(-0.2), 0.2, 1e-12);  // backward the same
  CHECK_EQ(c.delayCap(0.05), 0.5);           // 0.8 s of travel: max_total_delay still caps
  CHECK_EQ(c.delayCap(kNaN), 0.5);
  CHECK_EQ(c.delayCap(kInf), 0.5);
  // Walking at 0.2 m/s the 45 % rule delays up to 0.2 s of this step, then the step goes.
  StepTimingInput in = rightSupport(0.040, 0.3, 0.01);
  in.forward_speed = 0.2;
  in.delay_applied = 0.19;
  CHECK(c.update(in).reason == DelayReason::HalfwayRule);
  in.delay_applied = 0.195;
  const StepTimingDecision d = c.update(in);
  CHECK(d.reason == DelayReason::CapReached);
  CHECK_EQ(d.delay, 0.0);
  // The same on the spot still delays.
  in.forward_speed = 0.0;
  CHECK(c.update(in).reason == DelayReason::HalfwayRule);
  // max_delay_travel 0: no travel cap.
  StepTimingController::Parameters p;
  p.max_delay_travel = 0.0;
  CHECK_EQ(StepTimingController{p}.delayCap(0.3), 0.5);
}

TEST_CASE(edge_bound_delays_only_below_the_bound) {
  StepTimingController c;
  const StepTimingDecision probe = c.update(rightSupport(0.045, -0.12, 1.0));
  CHECK_GT(probe.dt_s_min, 0.02);
  const double bound = probe.dt_s_min;
  CHECK(c.update(rightSupport(0.045, -0.12, bound - 0.005)).reason == DelayReason::EdgeBound);
  CHECK(c.update(rightSupport(0.045, -0.12, bound + 0.005)).reason == DelayReason::None);
}

TEST_CASE(a_loaded_swing_foot_near_the_exchange_stops_delays) {
  StepTimingController c;
  // Edge bound and 45 % rule would both hold the exchange (CoM at 40 % moving outward, due this cycle).
  StepTimingInput in = rightSupport(0.040, -0.12, 0.01);
  CHECK(c.update(in).reason != DelayReason::None);
  in.swing_foot_loaded = true;  // the swing foot already carries weight
  StepTimingDecision d = c.update(in);
  CHECK(d.touchdown);
  CHECK(d.reason == DelayReason::None);
  CHECK_EQ(d.delay, 0.0);
  // Loaded but earlier than touchdown_window before the exchange: a scuff, not a touchdown — the rule acts.
  StepTimingController::Parameters p;
  p.touchdown_window = 0.05;
  const double bound = c.update(rightSupport(0.040, -0.12, 1.0)).dt_s_min;  // ≈ 0.097 s
  CHECK_GT(bound, 0.08);
  in.time_to_exchange = 0.08;
  d = StepTimingController(p).update(in);
  CHECK(!d.touchdown);
  CHECK(d.reason == DelayReason::EdgeBound);
  // touchdown_window 0 disables the rule.
  p.touchdown_window = 0.0;
  in.time_to_exchange = 0.01;
  CHECK(StepTimingController(p).update(in).reason != DelayReason::None);
}

TEST_CASE(set_target_energy_and_energy_of) {
  StepTimingController c;
  c.setTargetEnergy(-0.05);
  CHECK_EQ(c.targetEnergy(), -0.05);
  c.setTargetEnergy(kNaN);
  CHECK_EQ(c.targetEnergy(), -0.05);
  const StepTimingInput in = rightSupport(0.05, 0.1);
  CHECK_NEAR(c.energyOf(in), 0.5 * (0.01 - kK * kK * 0.0025), 1e-15);
  CHECK_EQ(c.update(in).target_energy, -0.05);
}

TEST_CASE(update_is_allocation_free) {
  StepTimingController c;
  StepTimingInput in = rightSupport(0.045, -0.12);
  AllocationCounter::reset();
  double acc = 0.0;
  for (int i = 0; i < 1000; ++i) {
    in.com_y = 0.045 + 1e-5 * i;
    acc += c.update(in).dt_s_min;
  }
  CHECK_EQ(AllocationCounter::count(), 0L);
  CHECK(std::isfinite(acc));
}

TEST_CASE(calibrator_min_minus_margin) {
  TargetEnergyCalibrator::Parameters p;
  p.skip_exchanges = 2;
  p.exchanges = 3;
  p.margin = 0.001;
  TargetEnergyCalibrator cal(p);
  CHECK_EQ(cal.target(), -0.037);  // fallback
  CHECK(!cal.addExchange(-0.02));  // skipped (start-up)
  CHECK(!cal.addExchange(-0.02));
  CHECK(!cal.addExchange(kNaN));   // rejected, not counted
  CHECK(!cal.addExchange(5.0));    // implausible
  CHECK(cal.addExchange(-0.040));
  CHECK(cal.addExchange(-0.038));
  CHECK(!cal.calibrated());
  CHECK(cal.addExchange(-0.039));
  CHECK(cal.calibrated());
  CHECK_NEAR(cal.target(), -0.041, 1e-15);
  CHECK_NEAR(cal.maximum(), -0.038, 1e-15);
  CHECK(!cal.addExchange(-0.1));  // complete: further samples ignored
  CHECK_NEAR(cal.target(), -0.041, 1e-15);
  cal.reset();
  CHECK(!cal.calibrated());
  CHECK_EQ(cal.target(), -0.037);
}

TEST_CASE(parameter_validation_touchdown_window) {
  StepTimingController::Parameters p;
  p.touchdown_window = -0.1;
  CHECK_THROWS_WITH(StepTimingController{p}, std::invalid_argument, "touchdown_window");
}

TEST_CASE(parameter_validation) {
  StepTimingController::Parameters p;
  p.com_height = 0.0;
  CHECK_THROWS_WITH(StepTimingController{p}, std::invalid_argument, "com_height");
  p = {};
  p.halfway_fraction = 1.5;
  CHECK_THROWS_WITH(StepTimingController{p}, std::invalid_argument, "halfway_fraction");
  p = {};
  p.outer_edge = -0.01;
  CHECK_THROWS_WITH(StepTimingController{p}, std::invalid_argument, "outer_edge");
  p = {};
  p.max_total_delay = kNaN;
  CHECK_THROWS_WITH(StepTimingController{p}, std::invalid_argument, "max_total_delay");
  for (double bad : {kNaN, -0.01, 1.5}) {
    StepTimingController::Parameters q;
    q.max_delay_travel = bad;
    CHECK_THROWS_WITH(StepTimingController{q}, std::invalid_argument, "max_delay_travel");
  }
  p = {};
  p.target_energy = kNaN;
  CHECK_THROWS_WITH(StepTimingController{p}, std::invalid_argument, "target_energy");
  TargetEnergyCalibrator::Parameters q;
  q.exchanges = 0;
  CHECK_THROWS_WITH(TargetEnergyCalibrator{q}, std::invalid_argument, "exchanges");
  CHECK_NOTHROW(StepTimingController{});
  CHECK_EQ(std::string(delayReasonName(DelayReason::HalfwayRule)), std::string("halfway_rule"));
}

NAOWALK_TEST_MAIN()
