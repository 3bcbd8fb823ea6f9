// SwingFootTrajectory: cubic Bezier endpoints and end velocities, apex at mid-swing, continuity between
// 10 ms samples, analytic velocity = numerical derivative, stretched step waits at the apex.
#include "naowalk/swing_foot_trajectory.hpp"

#include "check.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

using namespace naowalk;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kT = 0.2375;  // nominal swing: 0.25 s step minus 5 % double support
constexpr double kH = 0.015;
const Pose2 kFrom{-0.05, 0.10, -0.2};
const Pose2 kTo{0.08, 0.13, 0.4};

bool finiteSample(const SwingFootTrajectory::Sample& s) {
  return s.position.allFinite() && s.velocity.allFinite() && std::isfinite(s.yaw) && std::isfinite(s.yaw_rate);
}

}  // namespace

TEST_CASE(parameters_are_validated) {
  SwingFootTrajectory::Parameters p;
  CHECK_NOTHROW((void)SwingFootTrajectory{p});
  for (double bad : {-0.01, 0.2, kNaN}) {
    p.step_height = bad;
    CHECK_THROWS_WITH((void)SwingFootTrajectory{p}, std::invalid_argument, "step_height");
  }
  p = SwingFootTrajectory::Parameters{};
  for (double bad : {0.05, 0.6, kNaN}) {
    p.rise_share = bad;
    CHECK_THROWS_WITH((void)SwingFootTrajectory{p}, std::invalid_argument, "rise_share");
  }
}

TEST_CASE(endpoints_exact_and_end_velocities_zero) {
  const SwingFootTrajectory sw;
  const auto a = sw.evaluate(kFrom, kTo, 0.0, kT, kT);
  CHECK_EQ(a.position.x(), kFrom.x);
  CHECK_EQ(a.position.y(), kFrom.y);
  CHECK_EQ(a.position.z(), 0.0);
  CHECK_EQ(a.yaw, kFrom.theta);
  CHECK_EQ(a.velocity.norm(), 0.0);
  CHECK_EQ(a.yaw_rate, 0.0);
  const auto b = sw.evaluate(kFrom, kTo, kT, kT, 0.0);
  CHECK_NEAR(b.position.x(), kTo.x, 1e-15);
  CHECK_NEAR(b.position.y(), kTo.y, 1e-15);
  CHECK_EQ(b.position.z(), 0.0);
  CHECK_NEAR(b.yaw, kTo.theta, 1e-15);
  CHECK_EQ(b.velocity.norm(), 0.0);
  CHECK_EQ(b.yaw_rate, 0.0);
  // Close to the ends the velocity vanishes quadratically-fast in position (b'(0) = 0).
  const auto c = sw.evaluate(kFrom, kTo, 1e-4, kT, kT - 1e-4);
  CHECK_LT(c.velocity.norm(), 0.01);
}

TEST_CASE(apex_reached_at_mid_swing) {
  const SwingFootTrajectory sw;
  const auto m = sw.evaluate(kFrom, kTo, 0.5 * kT, kT, 0.5 * kT);
  CHECK_NEAR(m.position.z(), kH, 1e-15);
  CHECK_EQ(m.velocity.z(), 0.0);
  // Horizontal midpoint of a symmetric Bezier; peak horizontal speed 1.5·distance/T there.
  CHECK_NEAR(m.position.x(), 0.5 * (kFrom.x + kTo.x), 1e-15);
  CHECK_NEAR(m.position.y(), 0.5 * (kFrom.y + kTo.y), 1e-15);
  CHECK_NEAR(m.yaw, 0.1, 1e-15);
  CHECK_NEAR(m.velocity.x(), 1.5 * (kTo.x - kFrom.x) / kT, 1e-12);
  CHECK_NEAR(m.yaw_rate, 1.5 * 0.6 / kT, 1e-12);
  // Everywhere else lower than the apex, never below the ground.
  for (int k = 0; k <= 100; ++k) {
    const double e = kT * k / 100.0;
    const double z = sw.evaluate(kFrom, kTo, e, kT, kT - e).position.z();
    CHECK_LE(z, kH + 1e-15);
    CHECK_GE(z, 0.0);
  }
  // Quarter swing: h·b(0.5) = h/2.
  CHECK_NEAR(sw.evaluate(kFrom, kTo, 0.25 * kT, kT, 0.75 * kT).position.z(), 0.5 * kH, 1e-15);
  // Custom height.
  const SwingFootTrajectory tall(SwingFootTrajectory::Parameters{0.03});
  CHECK_NEAR(tall.evaluate(kFrom, kTo, 0.5 * kT, kT, 0.5 * kT).position.z(), 0.03, 1e-15);
}

TEST_CASE(a_faster_rise_waits_at_the_apex_and_descends_in_the_last_half) {
  SwingFootTrajectory::Parameters p;
  p.rise_share = 0.3;
  const SwingFootTrajectory sw(p);
  // Half the height after 0.15·T (b(0.5)), the apex from 0.3·T until mid-swing, the descent as before.
  CHECK_NEAR(sw.evaluate(kFrom, kTo, 0.15 * kT, kT, 0.85 * kT).position.z(), 0.5 * kH, 1e-15);
  CHECK_NEAR(sw.evaluate(kFrom, kTo, 0.15 * kT, kT, 0.85 * kT).velocity.z(), 1.5 * kH / (0.3 * kT), 1e-12);
  for (double e : {0.3, 0.4, 0.5}) {
    const auto s = sw.evaluate(kFrom, kTo, e * kT, kT, (1.0 - e) * kT);
    CHECK_NEAR(s.position.z(), kH, 1e-15);
    CHECK_EQ(s.velocity.z(), 0.0);
  }
  const SwingFootTrajectory mid;  // rise_share 0.5
  for (double e : {0.6, 0.75, 0.9, 1.0}) {
    const auto a = sw.evaluate(kFrom, kTo, e * kT, kT, (1.0 - e) * kT);
    const auto b = mid.evaluate(kFrom, kTo, e * kT, kT, (1.0 - e) * kT);
    CHECK_NEAR(a.position.z(), b.position.z(), 1e-15);
    CHECK_NEAR(a.velocity.z(), b.velocity.z(), 1e-15);
  }
  // Never lower than the mid-swing profile while rising: the point of it.
  for (int k = 0; k <= 50; ++k) {
    const double e = kT * k / 100.0;
    const double fast = sw.evaluate(kFrom, kTo, e, kT, kT - e).position.z();
    CHECK_GE(fast, mid.evaluate(kFrom, kTo, e, kT, kT - e).position.z() - 1e-15);
  }
}

TEST_CASE(no_jumps_between_10ms_samples) {
  const SwingFootTrajectory sw;
  // Peak speeds of b: 1.5 per unit parameter → horizontal 1.5·d/T, vertical 1.5·h/(T/2).
  const double dxy = (kTo.position() - kFrom.position()).norm();
  const double bound = 0.01 * std::hypot(1.5 * dxy / kT, 1.5 * kH / (0.5 * kT)) + 1e-12;
  double worst = 0.0;
  for (double stretch : {0.0, 0.05, 0.2}) {
    const double total = kT + stretch;
    Eigen::Vector3d prev = sw.evaluate(kFrom, kTo, 0.0, kT, total).position;
    for (double e = 0.01; e <= total + 1e-12; e += 0.01) {
      const Eigen::Vector3d p = sw.evaluate(kFrom, kTo, e, kT, total - e).position;
      worst = std::max(worst, (p - prev).norm());
      CHECK_LE((p - prev).norm(), bound);
      prev = p;
    }
  }
  std::printf("largest 10 ms position change %.5f m (bound %.5f m)\n", worst, bound);
  CHECK_GT(worst, 0.5 * bound);  // the bound is tight, not vacuous
}

TEST_CASE(analytic_velocity_matches_numerical_derivative) {
  const SwingFootTrajectory sw;
  const double eps = 1e-6;
  double worst = 0.0;
  for (double stretch : {0.0, 0.07}) {
    const double total = kT + stretch;
    for (int k = 1; k < 200; ++k) {
      const double e = total * k / 200.0;
      const auto s = sw.evaluate(kFrom, kTo, e, kT, total - e);
      const auto a = sw.evaluate(kFrom, kTo, e - eps, kT, total - e + eps);
      const auto b = sw.evaluate(kFrom, kTo, e + eps, kT, total - e - eps);
      const Eigen::Vector3d num = (b.position - a.position) / (2 * eps);
      const double num_yaw = (b.yaw - a.yaw) / (2 * eps);
      worst = std::max(worst, (num - s.velocity).norm());
      CHECK_LT((num - s.velocity).norm(), 1e-6);
      CHECK_NEAR(num_yaw, s.yaw_rate, 1e-6);
    }
  }
  std::printf("largest |numeric − analytic| velocity %.2e m/s\n", worst);
}

TEST_CASE(stretched_step_waits_at_apex) {
  const SwingFootTrajectory sw;
  const double stretch = 0.1, total = kT + stretch;
  // Rising phase unchanged by the stretch.
  CHECK_NEAR(sw.evaluate(kFrom, kTo, 0.25 * kT, kT, total - 0.25 * kT).position.z(), 0.5 * kH, 1e-15);
  // Apex plateau from T/2 until T/2 before the new touchdown.
  for (double e = 0.5 * kT; e <= 0.5 * kT + stretch + 1e-12; e += 0.01) {
    const auto s = sw.evaluate(kFrom, kTo, e, kT, total - e);
    CHECK_NEAR(s.position.z(), kH, 1e-15);
    CHECK_EQ(s.velocity.z(), 0.0);
  }
  // Descends only in the last T/2: halfway down a quarter swing before touchdown, with negative velocity.
  const auto d = sw.evaluate(kFrom, kTo, total - 0.25 * kT, kT, 0.25 * kT);
  CHECK_NEAR(d.position.z(), 0.5 * kH, 1e-15);
  CHECK_LT(d.velocity.z(), -0.1);
  // Horizontally it has arrived at the target after the nominal swing, and lands there.
  const auto h = sw.evaluate(kFrom, kTo, kT + 0.01, kT, total - kT - 0.01);
  CHECK_NEAR(h.position.x(), kTo.x, 1e-15);
  CHECK_EQ(h.velocity.x(), 0.0);
  const double u = (total - kT - 0.01) / (0.5 * kT);  // still in the air, descending: h·b(remaining/(T/2))
  CHECK_NEAR(h.position.z(), kH * u * u * (3 - 2 * u), 1e-15);
  CHECK_GT(h.position.z(), 0.8 * kH);
  const auto td = sw.evaluate(kFrom, kTo, total, kT, 0.0);
  CHECK_EQ(td.position.z(), 0.0);
  CHECK_EQ(td.velocity.norm(), 0.0);
  CHECK_NEAR(td.position.y(), kTo.y, 1e-15);
}

TEST_CASE(yaw_goes_the_short_way_round) {
  const SwingFootTrajectory sw;
  const Pose2 a{0.0, 0.1, 3.1}, b{0.0, 0.1, -3.1};
  const auto m = sw.evaluate(a, b, 0.5 * kT, kT, 0.5 * kT);
  CHECK_NEAR(wrapAngle(m.yaw), wrapAngle(3.1 + 0.5 * (2 * M_PI - 6.2)), 1e-12);
  CHECK_GT(std::fabs(m.yaw), 3.1);  // passes through π, not 0
}

TEST_CASE(degenerate_inputs_are_finite_and_defined) {
  const SwingFootTrajectory sw;
  for (double T : {0.0, -1.0, kNaN, std::numeric_limits<double>::infinity()}) {
    const auto s = sw.evaluate(kFrom, kTo, 0.1, T, 0.1);
    CHECK(finiteSample(s));
    CHECK_EQ(s.position.x(), kTo.x);  // already where it must land
    CHECK_EQ(s.position.z(), 0.0);
    CHECK_EQ(s.velocity.norm(), 0.0);
  }
  auto s = sw.evaluate(kFrom, kTo, kNaN, kT, kNaN);  // → elapsed 0, remaining T
  CHECK(finiteSample(s));
  CHECK_EQ(s.position.x(), kFrom.x);
  CHECK_EQ(s.position.z(), 0.0);
  s = sw.evaluate(kFrom, kTo, -0.5, kT, kT + 0.5);
  CHECK_EQ(s.position.x(), kFrom.x);
  CHECK_EQ(s.position.z(), 0.0);
  s = sw.evaluate(kFrom, kTo, 0.5 * kT, kT, -1.0);  // touchdown overdue: on the ground
  CHECK(finiteSample(s));
  CHECK_EQ(s.position.z(), 0.0);
  s = sw.evaluate(kFrom, kTo, 10.0, kT, 0.0);  // long after
  CHECK_NEAR(s.position.x(), kTo.x, 1e-15);
  s = sw.evaluate(Pose2{kNaN, 0.0, 0.0}, kTo, 0.5 * kT, kT, 0.5 * kT);
  CHECK(finiteSample(s));
  CHECK_NEAR(s.position.x(), 0.5 * kTo.x, 1e-15);  // NaN pose treated as the zero pose
}

NAOWALK_TEST_MAIN()
