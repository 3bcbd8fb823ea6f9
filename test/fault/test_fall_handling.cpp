// Falling safely (issue 7): a push far beyond the envelope while walking on the spot. The module declares the
// fall (the step-timing controller's "not recoverable" verdict for fall_not_recoverable_cycles cycles, or the
// torso tilt), blends into the protective posture at low stiffness, and stays fallen until wakeUp.
#include "fault_support.hpp"

using namespace faulttest;

namespace {

Scenario pushedBeyondEnvelope(BalanceMode mode, double wake_up_at) {
  Scenario s = walkOnSpot(wake_up_at + 0.5, {});
  s.balance = mode;
  PushSpec p;
  p.impulse = 6.0;  // N·s: the envelope is 1.2–3.8 N·s (experiments report §4)
  p.time = 2.5;
  p.height = 0.043;
  s.pushes.push_back(p);
  ScenarioEvent w;
  w.time = wake_up_at;
  w.action = ScenarioEvent::Action::WakeUp;
  s.events.push_back(w);
  s.stop_after_fall = 10.0;  // keep simulating the robot on the floor until after the wakeUp
  return s;
}

struct FallTiming {
  double to_fallen = -1.0;     ///< s from the push start to the fallen state
  double to_low_stiff = -1.0;  ///< s from the push start until every joint's stiffness is ≤ fallen_stiffness
  double to_ground = -1.0;     ///< s from the push start to the ground-truth fall
};

FallTiming check(const Run& r, const std::string& mode) {
  checkInvariants(r);
  const double T = 0.01;
  const double push = r.result.pushes.empty() ? 2.5 : r.result.pushes.front().time;
  const std::size_t k_push = r.warmup + static_cast<std::size_t>(std::lround(push / T));
  FallTiming ft;
  std::size_t k_fall = 0;
  for (std::size_t k = k_push; k < r.log.size(); ++k) {
    if ((r.log[k].flags & kFlagFall) && ft.to_fallen < 0.0) {
      ft.to_fallen = static_cast<double>(k - k_push) * T;
      k_fall = k;
    }
    if (ft.to_fallen >= 0.0 && ft.to_low_stiff < 0.0) {
      bool low = true;
      for (double s : r.log[k].command.stiffness) low = low && s <= LocomotionModule::Parameters{}.fallen_stiffness + 1e-9;
      if (low) ft.to_low_stiff = static_cast<double>(k - k_push) * T;
    }
  }
  ft.to_ground = r.result.fell ? r.result.fall_time - push : -1.0;
  std::printf("  %s: fallen state %.2f s after the push (%s), stiffness <= 0.1 after %.2f s, ground truth fall "
              "after %.2f s\n",
              mode.c_str(), ft.to_fallen,
              r.result.module_status.not_recoverable_falls ? "step-timing not recoverable" : "torso tilt",
              ft.to_low_stiff, ft.to_ground);
  CHECK(r.result.fell);                          // ground truth: it really went down
  CHECK_GE(r.result.module_status.falls, 1u);
  CHECK_GE(ft.to_fallen, 0.0);
  CHECK_LE(ft.to_fallen, 1.0);                    // stated: the fallen state within 1 s of the push
  CHECK_GE(ft.to_low_stiff, ft.to_fallen);
  CHECK_LE(ft.to_low_stiff - ft.to_fallen, LocomotionModule::Parameters{}.fallen_blend_time + 0.011);
  // Fallen — and nothing else — from the fall until the wakeUp; the wakeUp (an API call logged in the cycle's
  // events) is the only way out: the next state is the ramp.
  const double wake = r.result.scenario.events.back().time;
  const std::size_t k_wake = r.warmup + static_cast<std::size_t>(std::lround(wake / T));
  bool stayed = k_fall > 0 && k_wake < r.log.size();
  for (std::size_t k = k_fall; k < k_wake && k < r.log.size(); ++k) stayed = stayed && r.log[k].state == ModuleState::Fallen;
  CHECK(stayed);
  if (k_wake < r.log.size()) CHECK(r.log[k_wake].state == ModuleState::Ramp);
  return ft;
}

}  // namespace

TEST_CASE(a_push_beyond_the_envelope_ends_in_the_protective_posture_open_loop) {
  const Run r = run(pushedBeyondEnvelope(BalanceMode::Open, 5.0), "fall-open");
  check(r, "open");
}

TEST_CASE(a_push_beyond_the_envelope_ends_in_the_protective_posture_both_controllers) {
  const Run r = run(pushedBeyondEnvelope(BalanceMode::Both, 5.0), "fall-both");
  check(r, "both");
}

TEST_CASE(the_nominal_gait_never_trips_the_fall_logic) {
  // False-positive guard for the not-recoverable wiring: undisturbed walking in every configuration.
  for (BalanceMode m : {BalanceMode::Open, BalanceMode::AngularVelocity, BalanceMode::StepTiming, BalanceMode::Both}) {
    Scenario s = walkOnSpot(5.0, {});
    s.balance = m;
    const Run r = run(s, std::string("nominal-") + balanceModeName(m));
    checkInvariants(r);
    CHECK(!r.result.fell);
    CHECK_EQ(r.result.module_status.falls, 0u);
    CHECK_EQ(r.result.final_state, std::string("walking"));
  }
}

NAOWALK_TEST_MAIN()
