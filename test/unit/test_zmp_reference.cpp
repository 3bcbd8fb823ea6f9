// ZmpReference: paper §5 offsets (0.01 m inward, 0.005 m forward), jump at the support exchange with
// share 0, linear transfer inside the double-support share, standing midpoint, fill() == at().
#include "naowalk/zmp_reference.hpp"

#include "allocation_counter.hpp"
#include "check.hpp"

#include <array>
#include <cmath>
#include <limits>

using namespace naowalk;

namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Hand-built plan: standing [0, 1), right support [1, 1.25), left support [1.25, 1.5), standing from 1.5.
/// The feet are rotated and displaced so the offsets must really be applied in each foot's frame.
StepPlan handPlan(double ds) {
  StepPlan p;
  Step s;
  s.support = Support::Double;
  s.left = {0.0, 0.05, 0.0};
  s.right = {0.0, -0.05, 0.0};
  s.swing_target = s.right;
  s.t_begin = 0.0;
  s.t_end = 1.0;
  p.push(s);
  Step a;  // right supports, left swings to (0.03, 0.06, 0.3)
  a.support = Support::Right;
  a.left = s.left;
  a.right = s.right;
  a.swing_target = {0.03, 0.06, 0.3};
  a.t_begin = 1.0;
  a.t_end = 1.25;
  a.double_support = ds;
  p.push(a);
  Step b;  // left supports, right swings parallel
  b.support = Support::Left;
  b.left = a.swing_target;
  b.right = a.right;
  b.swing_target = b.left.compose({0.0, -0.10, 0.0});
  b.t_begin = 1.25;
  b.t_end = 1.5;
  b.double_support = ds;
  p.push(b);
  Step c;
  c.support = Support::Double;
  c.left = b.left;
  c.right = b.swing_target;
  c.swing_target = c.right;
  c.t_begin = 1.5;
  c.t_end = std::numeric_limits<double>::infinity();
  c.double_support = ds;
  p.push(c);
  return p;
}

/// The paper's reference: no lead of the weight shift (the default leads by 0.04 s, tested below).
ZmpReference paperReference() {
  ZmpReference::Parameters p;
  p.lead_time = 0.0;
  return ZmpReference(p);
}

}  // namespace

TEST_CASE(parameters_are_validated) {
  ZmpReference::Parameters p;
  CHECK_NOTHROW((void)ZmpReference{p});
  p.lateral_inward_offset = 0.05;
  CHECK_THROWS_WITH((void)ZmpReference{p}, std::invalid_argument, "lateral_inward_offset");
  p.lateral_inward_offset = kNaN;
  CHECK_THROWS_WITH((void)ZmpReference{p}, std::invalid_argument, "lateral_inward_offset");
  p = {};
  p.forward_offset = 0.2;
  CHECK_THROWS_WITH((void)ZmpReference{p}, std::invalid_argument, "forward_offset");
  p = {};
  for (double bad : {-0.01, 0.25, kNaN}) {
    p.lead_time = bad;
    CHECK_THROWS_WITH((void)ZmpReference{p}, std::invalid_argument, "lead_time");
  }
}

TEST_CASE(the_lead_samples_the_plan_ahead) {
  // The default reference at t is the paper's at t + lead_time: the weight reaches the new support foot
  // lead_time before the plan's exchange, so the jump of share 0 comes 0.04 s early.
  const ZmpReference paper = paperReference();
  const ZmpReference led;
  CHECK_EQ(led.parameters().lead_time, 0.04);
  const StepPlan p = handPlan(0.0125);
  for (double t : {0.5, 0.95, 0.97, 1.0, 1.1, 1.2, 1.22, 1.3, 1.47, 2.0}) {
    const Eigen::Vector2d a = led.at(p, t), b = paper.at(p, t + 0.04);
    CHECK_EQ(a.x(), b.x());
    CHECK_EQ(a.y(), b.y());
  }
  const StepPlan jump = handPlan(0.0);
  CHECK_NEAR(led.at(jump, 1.21 + 1e-9).y(), paper.point(jump[2]).y(), 1e-15);  // already on the left foot
  CHECK_NEAR(led.at(jump, 1.21 - 1e-9).y(), -0.04, 1e-15);                      // still on the right
}

TEST_CASE(single_support_offsets_are_inward_and_forward_for_both_feet) {
  const ZmpReference zmp(paperReference());
  const StepPlan p = handPlan(0.0);
  // Right support, right foot at (0, −0.05, 0): inward = +y.
  Eigen::Vector2d z = zmp.at(p, 1.1);
  CHECK_NEAR(z.x(), 0.005, 1e-15);
  CHECK_NEAR(z.y(), -0.04, 1e-15);
  // Left support, left foot at (0.03, 0.06, 0.3): (0.005, −0.01) in the foot frame.
  z = zmp.at(p, 1.4);
  const double c = std::cos(0.3), s = std::sin(0.3);
  CHECK_NEAR(z.x(), 0.03 + 0.005 * c + 0.01 * s, 1e-15);
  CHECK_NEAR(z.y(), 0.06 + 0.005 * s - 0.01 * c, 1e-15);
  // Inward really points at the other foot: the ZMP is closer to the other foot than the foot centre is.
  const Pose2 r = p[2].right;
  CHECK_LT((z - r.position()).norm(), (p[2].left.position() - r.position()).norm());
  // Right foot mirrored in a rotated frame.
  Step step;
  step.support = Support::Right;
  step.right = {1.0, 2.0, M_PI / 2};
  step.left = {0.9, 2.0, M_PI / 2};
  z = zmp.point(step);
  CHECK_NEAR(z.x(), 1.0 - 0.01, 1e-15);  // foot's +y is world −x
  CHECK_NEAR(z.y(), 2.0 + 0.005, 1e-15);
  // Custom offsets are honoured.
  const ZmpReference other(ZmpReference::Parameters{0.02, -0.01});
  z = other.at(p, 1.1);
  CHECK_NEAR(z.x(), -0.01, 1e-15);
  CHECK_NEAR(z.y(), -0.03, 1e-15);
}

TEST_CASE(standing_uses_the_midpoint) {
  const ZmpReference zmp(paperReference());
  const StepPlan p = handPlan(0.0);
  Eigen::Vector2d z = zmp.at(p, 0.5);
  CHECK_NEAR(z.x(), 0.005, 1e-15);
  CHECK_NEAR(z.y(), 0.0, 1e-15);
  z = zmp.at(p, -3.0);  // before the plan: as at its start
  CHECK_NEAR(z.y(), 0.0, 1e-15);
  // Final stand: midpoint of the (rotated, parallel) feet, both offset forward.
  z = zmp.at(p, 5.0);
  const Eigen::Vector2d ml = p[3].left.toParent({0.005, 0.0}), mr = p[3].right.toParent({0.005, 0.0});
  CHECK_NEAR(z.x(), 0.5 * (ml.x() + mr.x()), 1e-15);
  CHECK_NEAR(z.y(), 0.5 * (ml.y() + mr.y()), 1e-15);
  CHECK(zmp.phase(p[3], 5.0) == Support::Double);
}

TEST_CASE(share_zero_jumps_at_the_support_exchange) {
  const ZmpReference zmp(paperReference());
  const StepPlan p = handPlan(0.0);
  const Eigen::Vector2d before = zmp.at(p, std::nextafter(1.25, 0.0));
  const Eigen::Vector2d after = zmp.at(p, 1.25);
  CHECK_NEAR(before.y(), -0.04, 1e-15);  // still on the right foot
  CHECK_NEAR(after.x(), zmp.point(p[2]).x(), 1e-15);
  CHECK_NEAR(after.y(), zmp.point(p[2]).y(), 1e-15);
  CHECK_GT((after - before).norm(), 0.08);  // a real jump (~0.09 m)
  // Standing → first step also jumps.
  CHECK_NEAR(zmp.at(p, std::nextafter(1.0, 0.0)).y(), 0.0, 1e-15);
  CHECK_NEAR(zmp.at(p, 1.0).y(), -0.04, 1e-15);
  CHECK(ZmpReference::phase(p[1], 1.0) == Support::Right);
}

TEST_CASE(linear_transfer_inside_the_double_support_share) {
  const ZmpReference zmp(paperReference());
  const double ds = 0.0125;  // 5 % of 0.25 s
  const StepPlan p = handPlan(ds);
  const Eigen::Vector2d from = zmp.point(p[1]), to = zmp.point(p[2]);
  for (double a : {0.0, 0.2, 0.5, 0.8}) {
    const Eigen::Vector2d z = zmp.at(p, 1.25 + a * ds);
    const Eigen::Vector2d expect = from + a * (to - from);
    CHECK_NEAR(z.x(), expect.x(), 1e-12);
    CHECK_NEAR(z.y(), expect.y(), 1e-12);
    CHECK(ZmpReference::phase(p[2], 1.25 + a * ds) == Support::Double);
  }
  CHECK_NEAR(zmp.at(p, 1.25 + ds).y(), to.y(), 1e-15);
  CHECK(ZmpReference::phase(p[2], 1.25 + ds) == Support::Left);
  // Standing → first step: from the midpoint.
  CHECK_NEAR(zmp.at(p, 1.0 + 0.5 * ds).y(), 0.5 * (0.0 + -0.04), 1e-12);
  // Last step → final stand: into the midpoint.
  const Eigen::Vector2d mid = zmp.point(p[3]);
  const Eigen::Vector2d z = zmp.at(p, 1.5 + 0.5 * ds);
  CHECK_NEAR(z.y(), 0.5 * (to.y() + mid.y()), 1e-12);
  // A plan whose first step is single support transfers from its own feet's midpoint.
  StepPlan q;
  q.push(p[1]);
  CHECK_NEAR(zmp.at(q, 1.0 + 0.5 * ds).y(), -0.02, 1e-12);
  CHECK_NEAR(zmp.at(q, 1.0 + 0.5 * ds).x(), 0.005, 1e-12);
}

TEST_CASE(fill_equals_at_and_does_not_allocate) {
  const ZmpReference zmp;
  // A planner-made plan with stretch, lateral, turning and a stop, and the hand plan.
  FootstepPlanner fp;
  fp.setRequest(WalkRequest::velocity(0.1, 0.05, 0.4));
  double t = 0.0;
  for (; t < 2.0; t += 0.01) fp.update(t, t + 1.5);
  fp.stretchCurrentStep(t, 0.05);
  fp.setRequest(WalkRequest::stand());
  fp.update(t, t + 1.5);
  const StepPlan plans[] = {fp.plan(), handPlan(0.0125), handPlan(0.0)};
  std::array<double, 150> x{}, y{};
  for (const StepPlan& p : plans) {
    for (double t0 : {-0.5, 0.0, 0.993, 1.237, 1.9, t - 0.3, t}) {
      AllocationCounter::reset();
      zmp.fill(p, t0, 0.01, x.size(), x.data(), y.data());
      CHECK_EQ(AllocationCounter::count(), 0L);
      int mismatches = 0;
      for (std::size_t i = 0; i < x.size(); ++i) {
        const Eigen::Vector2d z = zmp.at(p, t0 + 0.01 * static_cast<double>(i + 1));
        mismatches += (z.x() != x[i] || z.y() != y[i]) ? 1 : 0;
      }
      CHECK_EQ(mismatches, 0);
    }
  }
  // The planner plan really moves the ZMP between the feet.
  zmp.fill(plans[0], t - 0.3, 0.01, x.size(), x.data(), y.data());
  double ymin = 1.0, ymax = -1.0;
  for (double v : y) {
    ymin = std::min(ymin, v);
    ymax = std::max(ymax, v);
  }
  CHECK_GT(ymax - ymin, 0.07);
  // Degenerate: dt ≤ 0 or NaN still defined; null output untouched; n = 0 writes nothing.
  zmp.fill(plans[1], 1.1, 0.0, 3, x.data(), y.data());
  CHECK_NEAR(y[2], -0.04, 1e-15);
  zmp.fill(plans[1], kNaN, 0.01, 3, x.data(), y.data());
  CHECK(std::isfinite(x[0]) && std::isfinite(y[0]));
  x[0] = 42.0;
  zmp.fill(plans[1], 0.0, 0.01, 0, x.data(), y.data());
  zmp.fill(plans[1], 0.0, 0.01, 5, nullptr, y.data());
  CHECK_EQ(x[0], 42.0);
  const StepPlan empty;
  CHECK_EQ(zmp.at(empty, 1.0).norm(), 0.0);
  CHECK(std::isfinite(zmp.at(plans[0], kNaN).x()));
}

NAOWALK_TEST_MAIN()
