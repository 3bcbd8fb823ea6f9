// JointPlayEstimator: the filtered mean |measured − delayed command| of the leg joints at the best delay; a servo
// that follows with a delay (and a small offset) is healthy whatever its delay, one whose load holds every link
// at a side of a 5° dead zone is worn after min_walk_time; standing cycles, non-finite samples and the
// time before the command history is full are not counted; hysteresis; disabled; bad parameters named.
#include "naowalk/joint_play_estimator.hpp"

#include "check.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

using namespace naowalk;

namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr std::size_t kFirst = index(Joint::LHipYawPitch), kLast = index(Joint::RAnkleRoll);

// A walk's smooth leg command at cycle k: every leg joint swings with its own phase at 1 Hz, 0.1 rad.
JointArray command(int k) {
  JointArray q{};
  for (std::size_t j = kFirst; j <= kLast; ++j) q[j] = 0.1 * std::sin(2.0 * M_PI * 0.01 * k + 0.5 * j);
  return q;
}

// What a servo shows `delay` cycles after the command: with `load` false, `offset` (rad) off it (compliance);
// with `load` true, `offset` to the side the load holds the link in a dead zone of twice `offset`: the side
// changes with each 0.25 s step and alternates between the joints (support and swing leg), independent of
// the motion (so no delay can take it away).
JointArray measured(int k, int delay, double offset, bool load) {
  JointArray q = command(k - delay);
  for (std::size_t j = kFirst; j <= kLast; ++j) q[j] += load && ((k / 25 + j) % 2) ? -offset : offset;
  return q;
}

// Runs `cycles` cycles from cycle `k0`: the measurement first, then the command of that cycle is recorded.
void run(JointPlayEstimator& e, int k0, int cycles, int delay, double offset, bool load, bool walking = true) {
  for (int k = k0; k < k0 + cycles; ++k) {
    e.update(measured(k, delay, offset, load), walking);
    e.recordCommand(command(k));
  }
}

}  // namespace

TEST_CASE(a_delayed_servo_is_healthy_at_its_best_delay) {
  for (int delay : {2, 4, 7}) {
    JointPlayEstimator e;
    run(e, 0, 300, delay, 0.0, false);  // follows exactly, `delay` cycles late
    CHECK_EQ(e.output().delay_cycles, delay);
    CHECK_NEAR(e.output().error, 0.0, 1e-12);
    CHECK(!e.output().worn);
    CHECK_NEAR(e.output().walked_time, 3.0 - 0.12, 1e-9);  // the first 12 cycles fill the command history
    JointPlayEstimator off;
    run(off, 0, 300, delay, 0.5 * kDeg, false);  // and 0.5° off (compliance)
    CHECK_NEAR(off.output().error, 0.5 * kDeg, 0.01 * kDeg);
    CHECK(!off.output().worn);
  }
}

TEST_CASE(a_link_held_by_its_load_in_a_5_degree_dead_zone_is_worn_after_min_walk_time) {
  JointPlayEstimator e;  // worn above 1.7°, after 0.1 s of walking
  run(e, 0, 12, 4, 2.5 * kDeg, true);  // fills the command history: nothing counted yet
  CHECK_EQ(e.output().walked_time, 0.0);
  run(e, 12, 9, 4, 2.5 * kDeg, true);
  // No delay takes a dead zone away (the delays near the true one tie; 9 samples: within 0.1°).
  CHECK_NEAR(e.output().error, 2.5 * kDeg, 0.1 * kDeg);
  CHECK(!e.output().worn);                                // 0.09 s walked
  run(e, 21, 2, 4, 2.5 * kDeg, true);
  CHECK(e.output().worn);
  run(e, 23, 300, 4, 2.5 * kDeg, true);
  CHECK_NEAR(e.output().error, 2.5 * kDeg, 0.05 * kDeg);
  CHECK(e.output().worn);
}

TEST_CASE(standing_cycles_and_non_finite_samples_are_not_counted) {
  JointPlayEstimator e;
  run(e, 0, 300, 4, 2.5 * kDeg, true, false);  // standing
  CHECK_EQ(e.output().walked_time, 0.0);
  CHECK_EQ(e.output().error, 0.0);
  CHECK(!e.output().worn);
  JointArray bad = measured(300, 4, 0.0, false);
  bad[index(Joint::LKneePitch)] = std::numeric_limits<double>::quiet_NaN();
  e.update(bad, true);
  bad[index(Joint::LKneePitch)] = std::numeric_limits<double>::infinity();
  e.update(bad, true);
  CHECK_EQ(e.output().walked_time, 0.0);
  CHECK(std::isfinite(e.output().error));
}

TEST_CASE(the_verdict_has_hysteresis_and_reset_clears_it) {
  JointPlayEstimator e;  // worn above 1.72°, healthy again below 1.49°, filter 1 s
  const double level[] = {2.5, 1.6, 1.0, 1.6, 2.5};
  const bool worn[] = {true, true, false, false, true};  // 1.6° keeps the verdict it finds
  for (int i = 0; i < 5; ++i) {
    run(e, 600 * i, 600, 3, level[i] * kDeg, true);
    CHECK_NEAR(e.output().error, level[i] * kDeg, 0.05 * kDeg);
    CHECK_EQ(e.output().worn, worn[i]);
  }
  e.reset();
  CHECK(!e.output().worn);
  CHECK_EQ(e.output().walked_time, 0.0);
  run(e, 0, 5, 3, 2.5 * kDeg, true);
  CHECK(!e.output().worn);  // the history is refilled first
}

TEST_CASE(disabled_it_estimates_but_never_says_worn) {
  JointPlayEstimator::Parameters p;
  p.enabled = false;
  JointPlayEstimator e(p);
  run(e, 0, 300, 4, 2.5 * kDeg, true);
  CHECK_GT(e.output().error, p.worn_error);
  CHECK(!e.output().worn);
}

TEST_CASE(assume_worn_is_worn_from_the_start_unless_disabled) {
  JointPlayEstimator::Parameters p;
  p.assume_worn = true;
  JointPlayEstimator e(p);
  CHECK(e.output().worn);
  run(e, 0, 300, 4, 0.0, false);  // a servo that follows exactly
  CHECK(e.output().worn);
  e.reset();
  CHECK(e.output().worn);
  p.enabled = false;
  JointPlayEstimator off(p);
  CHECK(!off.output().worn);
  run(off, 0, 300, 4, 2.5 * kDeg, true);
  CHECK(!off.output().worn);
}

TEST_CASE(invalid_parameters_are_refused_with_the_field_named) {
  JointPlayEstimator::Parameters p;
  p.worn_error = 0.0;
  CHECK_THROWS_WITH(JointPlayEstimator{p}, std::invalid_argument, "worn_error");
  p = {};
  p.healthy_error = 0.04;  // above worn_error
  CHECK_THROWS_WITH(JointPlayEstimator{p}, std::invalid_argument, "healthy_error");
  p = {};
  p.filter_time = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(JointPlayEstimator{p}, std::invalid_argument, "filter_time");
  p = {};
  p.min_walk_time = -1.0;
  CHECK_THROWS_WITH(JointPlayEstimator{p}, std::invalid_argument, "min_walk_time");
  p = {};
  p.max_delay_cycles = JointPlayEstimator::kMaxDelayCycles + 1;
  CHECK_THROWS_WITH(JointPlayEstimator{p}, std::invalid_argument, "max_delay_cycles");
  p = {};
  p.cycle_time = 0.0;
  CHECK_THROWS_WITH(JointPlayEstimator{p}, std::invalid_argument, "cycle_time");
}

NAOWALK_TEST_MAIN()
