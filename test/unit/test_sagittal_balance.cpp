// SagittalBalance: the offsets are the documented gains times the (filtered) pitch rate and pitch error,
// clamped to max_offset; during a sagittal push the hip adds the pitch error (the hip strategy); the low-pass is
// first order; non-finite input holds the filter; bad parameters are refused with the field named; off means zero
// offsets.
#include "naowalk/sagittal_balance.hpp"

#include "check.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

using namespace naowalk;

TEST_CASE(defaults_add_the_pitch_rate_times_the_gain_at_ankle_and_hip) {
  SagittalBalance b;
  const SagittalBalance::Output o = b.update({0.1, 0.4, 0.0, 0.01});  // no low-pass by default
  CHECK_EQ(o.filtered_rate, 0.4);
  CHECK_NEAR(o.ankle, 0.05 * 0.4, 1e-15);  // ankle_angle_gain 0: the pitch error adds nothing
  CHECK_NEAR(o.hip, 0.05 * 0.4, 1e-15);
  CHECK(!o.limited);
  const SagittalBalance::Output back = b.update({0.0, -0.6, 0.0, 0.01});  // pitching back: toes up
  CHECK_NEAR(back.ankle, -0.03, 1e-15);
}

TEST_CASE(angle_term_filter_and_limit) {
  SagittalBalance::Parameters p;
  p.ankle_angle_gain = 0.5;
  p.gyro_time_constant = 0.05;
  p.max_offset = 0.1;
  SagittalBalance b(p);
  SagittalBalance::Output o = b.update({0.12, 1.0, 0.02, 0.01});
  const double a = 1.0 - std::exp(-0.01 / 0.05);
  CHECK_NEAR(o.filtered_rate, a, 1e-12);
  CHECK_NEAR(o.ankle, 0.05 * a + 0.5 * (0.12 - 0.02), 1e-12);
  for (int k = 0; k < 200; ++k) o = b.update({0.12, 10.0, 0.02, 0.01});
  CHECK_EQ(o.ankle, 0.1);  // 0.05·10 + 0.05 clamped
  CHECK_EQ(o.hip, 0.1);
  CHECK(o.limited);
  b.reset();
  CHECK_EQ(b.update({0.02, 0.0, 0.02, 0.01}).filtered_rate, 0.0);
}

TEST_CASE(non_finite_input_holds_the_filter_and_never_gives_nan) {
  SagittalBalance b;
  b.update({0.0, 0.3, 0.0, 0.01});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const SagittalBalance::Input in : {SagittalBalance::Input{nan, 0.3, 0.0, 0.01},
                                          SagittalBalance::Input{0.0, nan, 0.0, 0.01},
                                          SagittalBalance::Input{0.0, 0.3, 0.0, 0.0}}) {
    const SagittalBalance::Output o = b.update(in);
    CHECK_EQ(o.filtered_rate, 0.3);
    CHECK(std::isfinite(o.ankle) && std::isfinite(o.hip));
    CHECK_NEAR(o.ankle, 0.015, 1e-15);
  }
}

TEST_CASE(disabled_gives_zero_offsets_and_bad_parameters_are_refused) {
  SagittalBalance::Parameters p;
  p.enabled = false;
  const SagittalBalance::Output o = SagittalBalance(p).update({0.2, 1.0, 0.0, 0.01});
  CHECK_EQ(o.ankle, 0.0);
  CHECK_EQ(o.hip, 0.0);
  CHECK_EQ(o.filtered_rate, 1.0);  // the filter still runs: switching on does not jump from a stale state
  auto bad = [](auto mutate, const char* name) {
    SagittalBalance::Parameters q;
    mutate(q);
    CHECK_THROWS_WITH((void)SagittalBalance{q}, std::invalid_argument, name);
  };
  bad([](SagittalBalance::Parameters& q) { q.ankle_gain = 2.0; }, "ankle_gain");
  bad([](SagittalBalance::Parameters& q) { q.hip_gain = std::nan(""); }, "hip_gain");
  bad([](SagittalBalance::Parameters& q) { q.ankle_angle_gain = -3.0; }, "ankle_angle_gain");
  bad([](SagittalBalance::Parameters& q) { q.gyro_time_constant = -0.1; }, "gyro_time_constant");
  bad([](SagittalBalance::Parameters& q) { q.max_offset = 1.0; }, "max_offset");
}

TEST_CASE(a_detected_push_scales_both_gains) {
  SagittalBalance b;
  SagittalBalance::Input in{0.1, 0.4, 0.0, 0.01};
  in.push_detected = true;
  const SagittalBalance::Output o = b.update(in);
  CHECK_NEAR(o.ankle, 2.0 * 0.05 * 0.4, 1e-15);  // push_gain_scale 2
  CHECK_NEAR(o.hip, 2.0 * 0.05 * 0.4, 1e-15);
  SagittalBalance::Parameters p;
  p.push_gain_scale = -1.0;
  CHECK_THROWS_WITH(SagittalBalance{p}, std::invalid_argument, "push_gain_scale");
}

TEST_CASE(a_sagittal_push_turns_the_torso_upright_at_the_hip) {
  // The hip strategy: push_hip_gain 2 rad/rad × the pitch error, clamped to push_hip_max_offset 0.4 rad, added to
  // the hip only while Input::sagittal_push; the ankle keeps its gyro term.
  SagittalBalance b;
  SagittalBalance::Input in{-0.15, 0.0, 0.0, 0.01};  // pitched back 0.15 rad, no rate
  in.push_detected = true;
  CHECK_EQ(b.update(in).hip, 0.0);  // a push that is not sagittal: the gyro term only (rate 0)
  in.sagittal_push = true;
  SagittalBalance::Output o = b.update(in);
  CHECK_NEAR(o.push_hip, -0.3, 1e-15);
  CHECK_NEAR(o.hip, -0.3, 1e-15);  // beyond max_offset 0.15: the push limit applies
  CHECK_EQ(o.ankle, 0.0);
  CHECK(!o.limited);
  in.pitch = -0.3;
  in.pitch_rate = -2.0;  // pitching back faster: the doubled gyro term adds −0.2
  o = b.update(in);
  CHECK_EQ(o.push_hip, -0.4);
  CHECK_EQ(o.hip, -0.4);
  CHECK(o.limited);
  in.pitch = 0.1;
  in.pitch_rate = 0.0;
  CHECK_NEAR(b.update(in).hip, 0.2, 1e-15);  // forward the other way
  // Without the push verdict nothing of it, and the usual limit.
  in.sagittal_push = false;
  in.pitch_rate = 5.0;
  o = b.update(in);
  CHECK_EQ(o.push_hip, 0.0);
  CHECK_EQ(o.hip, 0.15);
  // Gain 0: off. Bad parameters refused by name.
  SagittalBalance::Parameters p;
  p.push_hip_gain = 0.0;
  SagittalBalance off(p);
  in.sagittal_push = true;
  in.pitch_rate = 0.0;
  CHECK_EQ(off.update(in).hip, 0.0);
  p.push_hip_gain = 11.0;
  CHECK_THROWS_WITH(SagittalBalance{p}, std::invalid_argument, "push_hip_gain");
  p.push_hip_gain = 2.0;
  p.push_hip_max_offset = std::nan("");
  CHECK_THROWS_WITH(SagittalBalance{p}, std::invalid_argument, "push_hip_max_offset");
  // Non-finite pitch: no error term, never NaN.
  SagittalBalance::Input bad{std::nan(""), 0.0, 0.0, 0.01};
  bad.push_detected = bad.sagittal_push = true;
  o = SagittalBalance{}.update(bad);
  CHECK_EQ(o.push_hip, 0.0);
  CHECK(std::isfinite(o.hip));
}

NAOWALK_TEST_MAIN()
