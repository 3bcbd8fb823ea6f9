// FootstepPlanner / StepPlan / Step: step box, no crossing, start and stop, request handling, velocity
// tracking, step-timing stretch, no allocation in the cycle path.
#include "naowalk/footstep_planner.hpp"

#include "allocation_counter.hpp"
#include "check.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

using namespace naowalk;

namespace {

constexpr double kDt = 0.01;
constexpr double kHorizon = 1.0;  // what the engine previews (N = 100 samples of 10 ms)
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

Pose2 nominalLeft() { return {0.0, 0.05, 0.0}; }
Pose2 nominalRight() { return {0.0, -0.05, 0.0}; }

/// Run the planner at 10 ms from t0 (inclusive) to t1 (exclusive); returns the time reached.
double run(FootstepPlanner& fp, double t0, double t1) {
  double t = t0;
  for (; t < t1 - 1e-12; t += kDt) fp.update(t, t + kHorizon);
  return t;
}

/// The corners of the foot rectangle (toe 0.10, heel 0.05, half width 0.045) of pose `p`.
std::array<Eigen::Vector2d, 4> corners(const Pose2& p) {
  return {p.toParent({0.10, 0.045}), p.toParent({0.10, -0.045}), p.toParent({-0.05, -0.045}),
          p.toParent({-0.05, 0.045})};
}

/// Separating-axis test for two oriented rectangles: true if they overlap (touching counts as apart).
bool overlap(const Pose2& a, const Pose2& b) {
  const auto ca = corners(a), cb = corners(b);
  for (const Pose2* p : {&a, &b}) {
    for (double ang : {p->theta, p->theta + M_PI / 2}) {
      const Eigen::Vector2d axis(std::cos(ang), std::sin(ang));
      double amin = 1e9, amax = -1e9, bmin = 1e9, bmax = -1e9;
      for (const auto& c : ca) { amin = std::min(amin, axis.dot(c)); amax = std::max(amax, axis.dot(c)); }
      for (const auto& c : cb) { bmin = std::min(bmin, axis.dot(c)); bmax = std::max(bmax, axis.dot(c)); }
      if (amax <= bmin || bmax <= amin) return false;
    }
  }
  return true;
}

/// Lane rule: every corner of `foot` lies beyond the inner edge line of `support` (plus clearance), on the
/// side `side` of it, in the support-foot frame. Returns the smallest margin [m] (≥ 0 when legal).
double laneMargin(const Pose2& support, const Pose2& foot, Side side) {
  double m = 1e9;
  for (const auto& c : corners(foot)) {
    const double y = sign(side) * support.toLocal(c).y();
    m = std::min(m, y - (0.045 + 0.005));
  }
  return m;
}

struct GeometryStats {
  long steps = 0;
  double max_x = -1e9, min_x = 1e9, max_sep = -1e9, min_sep = 1e9, max_turn = 0.0, min_lane = 1e9;
};

/// Without the acceleration limits: for tests of what one request does to the next steps.
FootstepPlanner::Parameters noRamp() {
  FootstepPlanner::Parameters p;
  p.max_acceleration_x = p.max_acceleration_y = p.max_acceleration_theta = 0.0;
  return p;
}

/// Every invariant of a plan made with `box`; `stats` collects the extremes over single-support steps.
void checkPlan(const StepPlan& plan, GeometryStats& stats, const FootstepPlanner::Parameters& box = {}) {
  CHECK_GE(plan.size(), std::size_t{1});
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const Step& s = plan[i];
    if (i + 1 < plan.size()) {
      const Step& n = plan[i + 1];
      CHECK_EQ(n.t_begin, s.t_end);  // contiguous in time
      const Pose2 l = s.leftAtEnd(), r = s.rightAtEnd();
      CHECK(n.left.x == l.x && n.left.y == l.y && n.left.theta == l.theta);  // feet carried over exactly
      CHECK(n.right.x == r.x && n.right.y == r.y && n.right.theta == r.theta);
      if (s.support != Support::Double && n.support != Support::Double) CHECK(n.swingSide() != s.swingSide());
      CHECK(std::isfinite(s.t_end));  // only the last step may be open-ended
    }
    if (s.support == Support::Double) continue;
    ++stats.steps;
    CHECK_NEAR(s.nominalDuration(), 0.25, 1e-12);
    // Fast turns (more than fast_turn_from of the box per step): the double support grows toward
    // turn_double_support_share with the stride's toe-out step (2·|vθ|·T), the box behind toward
    // turn_step_backward with the step's own turn.
    const auto fast = [&box](double turn) {
      return std::clamp((std::min(1.0, std::fabs(turn) / box.max_step_turn) - box.fast_turn_from) /
                            (box.fast_turn_full - box.fast_turn_from), 0.0, 1.0);
    };
    const double grow = fast(2.0 * s.speed.theta * box.step_duration);
    CHECK_NEAR(s.double_support,
               box.step_duration * (box.double_support_share +
                                    grow * (box.turn_double_support_share - box.double_support_share)), 1e-15);
    const Pose2 sup = s.supportFoot();
    const Side side = s.swingSide();
    const Pose2 rel = sup.relative(s.swing_target);
    const double sep = sign(side) * rel.y;
    // Nao step box (paper-notes.md §5).
    const double back = box.max_step_backward + fast(rel.theta) * std::max(0.0, box.turn_step_backward - box.max_step_backward);
    CHECK_GE(rel.x, -back - 1e-12);
    CHECK_LE(rel.x, box.max_step_forward + 1e-12);
    CHECK_GE(sep, box.min_separation - 1e-12);
    CHECK_LE(sep, box.max_separation + 1e-12);
    CHECK_LE(std::fabs(rel.theta), box.max_step_turn + 1e-12);
    stats.max_x = std::max(stats.max_x, rel.x);
    stats.min_x = std::min(stats.min_x, rel.x);
    stats.max_sep = std::max(stats.max_sep, sep);
    stats.min_sep = std::min(stats.min_sep, sep);
    stats.max_turn = std::max(stats.max_turn, std::fabs(rel.theta));
    // Legs never cross: swing foot on its own side at lift-off and touchdown, in both frames, and the
    // rectangles never overlap along the straight swing path.
    const double lane = std::min({laneMargin(sup, s.swing_target, side), laneMargin(sup, s.swingStart(), side),
                                  laneMargin(s.swing_target, sup, other(side))});
    CHECK_GE(lane, -1e-9);
    stats.min_lane = std::min(stats.min_lane, lane);
    const Pose2 a = sup.relative(s.swingStart()), b = rel;
    for (int k = 0; k <= 10; ++k) {
      const double u = k / 10.0;
      const Pose2 p{a.x + u * (b.x - a.x), a.y + u * (b.y - a.y), a.theta + u * wrapAngle(b.theta - a.theta)};
      CHECK(!overlap(Pose2{}, p));
    }
  }
}

/// Heading of the robot (mean yaw of both feet).
double heading(const Pose2& l, const Pose2& r) {
  return std::atan2(std::sin(l.theta) + std::sin(r.theta), std::cos(l.theta) + std::cos(r.theta));
}

Eigen::Vector2d centre(const Step& s) { return 0.5 * (s.left.position() + s.right.position()); }

}  // namespace

TEST_CASE(parameters_are_validated_with_the_field_name) {
  using P = FootstepPlanner::Parameters;
  CHECK_NOTHROW((void)FootstepPlanner{P{}});
  auto bad = [](auto mutate, const char* name) {
    P p;
    mutate(p);
    CHECK_THROWS_WITH((void)FootstepPlanner{p}, std::invalid_argument, name);
  };
  bad([](P& p) { p.step_duration = 0.0; }, "step_duration");
  bad([](P& p) { p.step_duration = kNaN; }, "step_duration");
  bad([](P& p) { p.double_support_share = 1.0; }, "double_support_share");
  bad([](P& p) { p.double_support_share = -0.1; }, "double_support_share");
  bad([](P& p) { p.foot_separation = 0.25; }, "foot_separation");
  bad([](P& p) { p.foot_separation = 0.09; }, "foot_separation");  // feet would overlap (< 0.095)
  bad([](P& p) { p.min_separation = 0.0; }, "min_separation");
  bad([](P& p) { p.max_separation = 0.08; }, "max_separation");
  bad([](P& p) { p.max_step_forward = -0.01; }, "max_step_forward");
  bad([](P& p) { p.max_step_backward = kInf; }, "max_step_backward");
  bad([](P& p) { p.max_step_turn = 1.2; }, "max_step_turn");
  bad([](P& p) { p.start_delay = -1.0; }, "start_delay");
  bad([](P& p) { p.stand_transfer = kNaN; }, "stand_transfer");
  bad([](P& p) { p.foot_toe = 0.0; }, "foot_toe");
  bad([](P& p) { p.foot_heel = -0.05; }, "foot_heel");
  bad([](P& p) { p.foot_half_width = 0.0; }, "foot_half_width");
  bad([](P& p) { p.foot_clearance = -0.001; }, "foot_clearance");
}

TEST_CASE(step_accessors) {
  Step s;
  s.support = Support::Left;
  s.left = {0.0, 0.05, 0.0};
  s.right = {-0.02, -0.05, 0.1};
  s.swing_target = {0.03, -0.05, 0.0};
  s.t_begin = 1.0;
  s.t_end = 1.28;
  s.stretch = 0.03;
  s.double_support = 0.0125;
  CHECK(s.swingSide() == Side::Right);
  CHECK_EQ(s.supportFoot().x, 0.0);
  CHECK_EQ(s.swingStart().x, -0.02);
  CHECK_EQ(s.rightAtEnd().x, 0.03);
  CHECK_EQ(s.leftAtEnd().y, 0.05);
  CHECK_NEAR(s.duration(), 0.28, 1e-12);
  CHECK_NEAR(s.nominalDuration(), 0.25, 1e-12);
  CHECK_NEAR(s.swingBegin(), 1.0125, 1e-12);
  CHECK_NEAR(s.nominalSwingDuration(), 0.2375, 1e-12);
  s.support = Support::Right;
  CHECK(s.swingSide() == Side::Left);
  CHECK_EQ(s.supportFoot().x, -0.02);
  CHECK_EQ(s.leftAtEnd().x, 0.03);
  CHECK_EQ(s.rightAtEnd().x, -0.02);
  s.support = Support::Double;  // documented: left supports, right "swings" without moving
  CHECK(s.swingSide() == Side::Right);
  CHECK_EQ(s.supportFoot().y, 0.05);
  CHECK_EQ(s.swingStart().y, -0.05);
  CHECK_EQ(s.leftAtEnd().x, 0.0);
  CHECK_EQ(s.rightAtEnd().x, -0.02);
}

TEST_CASE(step_plan_queue) {
  StepPlan plan;
  CHECK(plan.empty());
  CHECK_EQ(plan.indexAt(3.0), std::size_t{0});
  for (int i = 0; i < 40; ++i) {
    Step s;
    s.t_begin = 0.25 * i;
    s.t_end = 0.25 * (i + 1);
    const bool ok = plan.push(s);
    CHECK_EQ(ok, i < 32);
  }
  CHECK(plan.full());
  CHECK_EQ(plan.indexAt(-1.0), std::size_t{0});
  CHECK_EQ(plan.indexAt(0.0), std::size_t{0});
  CHECK_EQ(plan.indexAt(0.2499), std::size_t{0});
  CHECK_EQ(plan.indexAt(0.25), std::size_t{1});
  CHECK_EQ(plan.indexAt(7.9), std::size_t{31});
  CHECK_EQ(plan.indexAt(100.0), std::size_t{31});  // beyond: the last one
  CHECK_EQ(plan.indexAt(kNaN), std::size_t{0});
  plan.dropFront(3);
  CHECK_EQ(plan.size(), std::size_t{29});
  CHECK_EQ(plan[0].t_begin, 0.75);
  CHECK_EQ(plan[1000].t_begin, plan.back().t_begin);  // out of range clamps, no UB
  plan.truncate(2);
  CHECK_EQ(plan.endTime(), 1.25);
  plan.dropFront(10);
  CHECK(plan.empty());
}

TEST_CASE(standing_stays_standing) {
  FootstepPlanner fp;
  fp.reset(2.0, nominalLeft(), nominalRight());
  run(fp, 2.0, 5.0);
  CHECK_EQ(fp.plan().size(), std::size_t{1});
  CHECK(fp.plan()[0].support == Support::Double);
  CHECK(std::isinf(fp.plan()[0].t_end));
  CHECK_EQ(fp.current(4.0).left.y, 0.05);
}

TEST_CASE(start_sequence_first_foot_and_delay) {
  struct Case {
    WalkRequest r;
    Side first;
  };
  const Case cases[] = {
      {WalkRequest::velocity(0.0, 0.05, 0.0), Side::Left},  {WalkRequest::velocity(0.1, -0.05, 0.3), Side::Right},
      {WalkRequest::velocity(0.0, 0.0, -0.4), Side::Right}, {WalkRequest::velocity(0.0, 0.0, 0.4), Side::Left},
      {WalkRequest::velocity(0.1, 0.0, 0.0), Side::Left},   {WalkRequest::walkOnSpot(), Side::Left},
  };
  for (const Case& c : cases) {
    FootstepPlanner fp;
    fp.reset(1.0, nominalLeft(), nominalRight());
    run(fp, 1.0, 2.0);  // standing for a second
    CHECK_EQ(fp.plan().size(), std::size_t{1});
    fp.setRequest(c.r);
    CHECK(std::isinf(fp.plan()[0].t_end));  // nothing changes before the next update
    fp.update(2.0, 3.0);
    const StepPlan& p = fp.plan();
    CHECK(p[0].support == Support::Double);
    CHECK_NEAR(p[0].t_end, 2.25, 1e-12);  // start_delay after the request
    CHECK(p[1].support != Support::Double);
    CHECK(p[1].swingSide() == c.first);
    CHECK_NEAR(p[1].t_begin, 2.25, 1e-12);
    CHECK_NEAR(p[1].t_end, 2.5, 1e-12);
    CHECK_GT(p.endTime(), 3.0);  // covers the horizon
  }
  // Walking on the spot: the swing foot lands where it lifted.
  FootstepPlanner fp;
  fp.reset(0.0, nominalLeft(), nominalRight());
  fp.setRequest(WalkRequest::walkOnSpot());
  run(fp, 0.0, 3.0);
  for (std::size_t i = 0; i < fp.plan().size(); ++i) {
    const Step& s = fp.plan()[i];
    if (s.support == Support::Double) continue;
    CHECK_NEAR(s.swing_target.x, s.swingStart().x, 1e-15);
    CHECK_NEAR(s.swing_target.y, s.swingStart().y, 1e-15);
    CHECK_NEAR(s.swing_target.theta, s.swingStart().theta, 1e-15);
  }
}

TEST_CASE(stand_during_start_delay_cancels_the_start) {
  FootstepPlanner fp(noRamp());
  fp.reset(0.0, nominalLeft(), nominalRight());
  fp.setRequest(WalkRequest::velocity(0.1, 0.0, 0.0));
  run(fp, 0.0, 0.1);
  CHECK_GT(fp.plan().size(), std::size_t{2});
  fp.setRequest(WalkRequest::stand());
  run(fp, 0.1, 1.0);
  CHECK_EQ(fp.plan().size(), std::size_t{1});
  CHECK(std::isinf(fp.plan()[0].t_end));
  // A walk request during the start delay with another velocity keeps the delay running (not restarted).
  fp.setRequest(WalkRequest::velocity(0.1, 0.0, 0.0));
  run(fp, 1.0, 1.1);
  fp.setRequest(WalkRequest::velocity(0.2, 0.0, 0.0));
  fp.update(1.1, 2.1);
  CHECK_NEAR(fp.plan()[0].t_end, 1.25, 1e-12);
  CHECK_NEAR(fp.plan()[0].right.relative(fp.plan()[1].swing_target).x, 0.05, 1e-12);  // new speed used
}

TEST_CASE(stop_sequence_ends_parallel_in_double_support) {
  const WalkRequest walks[] = {WalkRequest::velocity(0.2, 0.0, 0.0), WalkRequest::velocity(0.15, 0.06, 0.4),
                               WalkRequest::velocity(-0.1, -0.08, -0.7), WalkRequest::walkOnSpot()};
  // Without acceleration limits: the stop itself (the deceleration before it is tested below).
  const FootstepPlanner::Parameters no_ramp = noRamp();
  for (const WalkRequest& w : walks) {
    for (double t_stop : {3.013, 3.131, 3.25, 3.378}) {
      FootstepPlanner fp(no_ramp);
      fp.reset(0.0, nominalLeft(), nominalRight());
      fp.setRequest(w);
      double t = run(fp, 0.0, t_stop);
      const Step before = fp.current(t);
      fp.setRequest(WalkRequest::stand());
      fp.update(t, t + kHorizon);
      const Step& now = fp.current(t);
      // The current step is finished as planned.
      CHECK_EQ(now.t_begin, before.t_begin);
      CHECK_EQ(now.t_end, before.t_end);
      CHECK_EQ(now.swing_target.x, before.swing_target.x);
      CHECK_EQ(now.swing_target.y, before.swing_target.y);
      // At most one closing step, then open-ended double support with parallel feet at 0.10 m.
      const StepPlan& p = fp.plan();
      const std::size_t c = p.indexAt(t);
      CHECK_LE(p.size() - c, std::size_t{3});
      const Step& last = p.back();
      CHECK(last.support == Support::Double);
      CHECK(std::isinf(last.t_end));
      const Pose2 rel = last.left.relative(last.right);
      CHECK_NEAR(rel.x, 0.0, 1e-9);
      CHECK_NEAR(rel.y, -0.10, 1e-9);
      CHECK_NEAR(rel.theta, 0.0, 1e-9);
      if (w.mode == WalkRequest::Mode::WalkOnSpot) CHECK_EQ(p.size() - c, std::size_t{2});  // no closing step
      GeometryStats st;
      checkPlan(p, st);
      // And it stays there.
      t = run(fp, t, t + 3.0);
      CHECK(fp.current(t).support == Support::Double);
      CHECK_NEAR(fp.current(t).left.relative(fp.current(t).right).y, -0.10, 1e-9);
    }
  }
}

/// The speeds of the single-support steps of the plan from its current step on, in order.
std::vector<Pose2> stepSpeeds(const FootstepPlanner& fp, double t) {
  std::vector<Pose2> v;
  const StepPlan& p = fp.plan();
  for (std::size_t i = p.indexAt(t); i < p.size(); ++i)
    if (p[i].support != Support::Double) v.push_back(p[i].speed);
  return v;
}

TEST_CASE(acceleration_limits_ramp_starts_stops_and_reversals) {
  // Defaults: 0.3 m/s², 0.4 m/s², 4 rad/s² at 0.25 s steps → at most 0.075 m/s, 0.1 m/s, 1 rad/s per step.
  FootstepPlanner fp;
  fp.reset(0.0, nominalLeft(), nominalRight());
  fp.setRequest(WalkRequest::velocity(0.3, 0.0, 0.0));
  fp.update(0.0, 3.0);
  const std::vector<Pose2> start = stepSpeeds(fp, 0.0);
  CHECK_GE(start.size(), std::size_t{6});
  const double expect_x[] = {0.075, 0.15, 0.225, 0.3, 0.3, 0.3};
  for (std::size_t i = 0; i < 6; ++i) CHECK_NEAR(start[i].x, expect_x[i], 1e-12);
  // The step lengths follow: the first step lands 0.075·T ahead of the support foot.
  const StepPlan& p = fp.plan();
  CHECK_NEAR(p[1].supportFoot().relative(p[1].swing_target).x, 0.075 * 0.25, 1e-12);

  // Reversal 0.3 → −0.2 m/s: through zero in steps of 0.075 m/s.
  double t = run(fp, 0.0, 3.0);
  fp.setRequest(WalkRequest::velocity(-0.2, 0.0, 0.0));
  fp.update(t, t + 3.0);
  const std::vector<Pose2> rev = stepSpeeds(fp, t);
  CHECK_NEAR(rev.front().x, 0.3, 1e-12);  // the step already started is kept
  for (std::size_t i = 1; i < rev.size(); ++i) CHECK_LE(std::fabs(rev[i].x - rev[i - 1].x), 0.075 + 1e-12);
  CHECK_NEAR(rev.back().x, -0.2, 1e-12);

  // Stand at speed: decelerate, then close the feet, then stand parallel.
  t = run(fp, t, t + 4.0);
  fp.setRequest(WalkRequest::stand());
  fp.update(t, t + 5.0);
  const std::vector<Pose2> stop = stepSpeeds(fp, t);
  CHECK_NEAR(stop.front().x, -0.2, 1e-12);
  CHECK_NEAR(stop[1].x, -0.125, 1e-12);
  CHECK_NEAR(stop[2].x, -0.05, 1e-12);
  CHECK_NEAR(stop[3].x, 0.0, 1e-12);  // the closing step
  CHECK(fp.plan().back().support == Support::Double);
  CHECK(std::isinf(fp.plan().back().t_end));
  GeometryStats st;
  checkPlan(fp.plan(), st);

  // Sideways and turning ramps; limit 0 switches a ramp off.
  FootstepPlanner::Parameters pp;
  pp.max_acceleration_x = 0.0;
  pp.combination_exponent = 2.0;
  FootstepPlanner free_x(pp);
  free_x.setRequest(WalkRequest::velocity(0.15, 0.12, 1.2));  // inside the speed ellipsoid (p = 2)
  free_x.update(0.0, 3.0);
  const std::vector<Pose2> v = stepSpeeds(free_x, 0.0);
  CHECK_NEAR(v[0].x, 0.15, 1e-12);
  CHECK_NEAR(v[0].y, 0.1, 1e-12);
  CHECK_NEAR(v[1].y, 0.12, 1e-12);
  CHECK_NEAR(v[0].theta, 1.0, 1e-12);
  CHECK_NEAR(v[1].theta, 1.2, 1e-12);
  pp.max_acceleration_x = -1.0;
  CHECK_THROWS_WITH((void)FootstepPlanner{pp}, std::invalid_argument, "max_acceleration_x");
}

TEST_CASE(request_clipping_is_reported) {
  FootstepPlanner fp;
  auto r = fp.setRequest(WalkRequest::velocity(1.0, 0.0, 0.0));
  CHECK(!r.rejected);
  CHECK(r.clipped);
  CHECK_NEAR(r.applied.vx, 0.32, 1e-12);  // 0.08 m per 0.25 s step
  r = fp.setRequest(WalkRequest::velocity(-1.0, 0.0, 0.0));
  CHECK(r.clipped);
  CHECK_NEAR(r.applied.vx, -0.2, 1e-12);  // 0.05 m per step
  r = fp.setRequest(WalkRequest::velocity(0.0, -1.0, 0.0));
  CHECK(r.clipped);
  CHECK_NEAR(r.applied.vy, -0.2, 1e-12);  // open to 0.20 m every other step
  r = fp.setRequest(WalkRequest::velocity(0.0, 0.0, 5.0));
  CHECK(r.clipped);
  CHECK_NEAR(r.applied.vtheta, 2.0, 1e-12);  // 1.0 rad every other step
  r = fp.setRequest(WalkRequest::velocity(0.1, 0.02, 0.3));
  CHECK(!r.clipped);
  CHECK(!r.rejected);
  CHECK_EQ(r.applied.vx, 0.1);
  CHECK_EQ(r.applied.vy, 0.02);
  CHECK_EQ(r.applied.vtheta, 0.3);
  r = fp.setRequest(WalkRequest::stand());
  CHECK(!r.clipped);
  CHECK(r.applied.mode == WalkRequest::Mode::Stand);
  // Combined (default p = 1, the limit meeting the forward axis at 1.25 × 0.32 = 0.4 m/s): every axis at its
  // maximum is scaled along its direction until the axes' shares add up to 1 (0.8 + 1 + 1 = 2.8).
  r = fp.setRequest(WalkRequest::velocity(0.32, -0.2, 2.0));
  CHECK(r.clipped);
  CHECK_NEAR(r.applied.vx, 0.32 / 2.8, 1e-12);
  CHECK_NEAR(r.applied.vy, -0.2 / 2.8, 1e-12);
  CHECK_NEAR(r.applied.vtheta, 2.0 / 2.8, 1e-12);
  r = fp.setRequest(WalkRequest::velocity(-0.1, 0.05, 1.0));  // 0.5 + 0.25 + 0.5 > 1: scaled by 1/1.25
  CHECK(r.clipped);
  CHECK_NEAR(r.applied.vx, -0.08, 1e-12);
  CHECK_NEAR(r.applied.vy, 0.04, 1e-12);
  CHECK_NEAR(r.applied.vtheta, 0.8, 1e-12);
  r = fp.setRequest(WalkRequest::velocity(0.2, 0.0, 1.0));  // 0.5 + 0.5: on the limit, as asked
  CHECK(!r.clipped);
  CHECK_EQ(r.applied.vx, 0.2);
  CHECK_EQ(r.applied.vtheta, 1.0);
  r = fp.setRequest(WalkRequest::velocity(0.2, 0.1, 0.0));  // 0.5 + 0.5: as asked
  CHECK(!r.clipped);
  r = fp.setRequest(WalkRequest::velocity(0.5, 0.0, 0.0));  // forward alone: the box
  CHECK(r.clipped);
  CHECK_NEAR(r.applied.vx, 0.32, 1e-12);
  r = fp.setRequest(WalkRequest::velocity(0.32, 0.0, 1.0));  // 0.8 + 0.5: scaled by 1/1.3
  CHECK_NEAR(r.applied.vx, 0.32 / 1.3, 1e-12);
  CHECK_NEAR(r.applied.vtheta, 1.0 / 1.3, 1e-12);
  {
    // p = 2: the ellipsoid through the maxima (rUNSWift's clamp).
    FootstepPlanner::Parameters pe;
    pe.combination_exponent = 2.0;
    FootstepPlanner el(pe);
    r = el.setRequest(WalkRequest::velocity(0.32, -0.2, 2.0));  // 0.8² + 1 + 1
    CHECK_NEAR(r.applied.vx, 0.32 / std::sqrt(2.64), 1e-12);
    CHECK_NEAR(r.applied.vtheta, 2.0 / std::sqrt(2.64), 1e-12);
    r = el.setRequest(WalkRequest::velocity(-0.1, 0.1, 1.0));  // (0.5² + 0.5² + 0.5²) < 1: as asked
    CHECK(!r.clipped);
    CHECK_EQ(r.applied.vx, -0.1);
    pe.combination_exponent = 0.5;
    CHECK_THROWS_WITH((void)FootstepPlanner{pe}, std::invalid_argument, "combination_exponent");
  }
  {
    // combination_forward 1: the limit through the box's own forward speed (before issue 13's combinations
    // were walked as asked): forward 0.2 + turn 1.0 is scaled by 1/1.125, to 89 %.
    FootstepPlanner::Parameters pc;
    pc.combination_forward = 1.0;
    FootstepPlanner narrow_region(pc);
    r = narrow_region.setRequest(WalkRequest::velocity(0.2, 0.0, 1.0));
    CHECK(r.clipped);
    CHECK_NEAR(r.applied.vx, 0.2 / 1.125, 1e-12);
    CHECK_NEAR(r.applied.vtheta, 1.0 / 1.125, 1e-12);
    for (const double bad : {0.9, 4.5, std::nan("")}) {
      pc.combination_forward = bad;
      CHECK_THROWS_WITH((void)FootstepPlanner{pc}, std::invalid_argument, "combination_forward");
    }
  }

  // With a narrow step box the no-crossing rule limits the turn walking forward.
  FootstepPlanner::Parameters p;
  p.max_separation = 0.12;
  p.combination_exponent = 2.0;  // (0.25, 1.0) inside the ellipsoid: only the no-crossing rule clips
  FootstepPlanner narrow(p);
  r = narrow.setRequest(WalkRequest::velocity(0.25, 0.0, 1.0));
  CHECK(r.clipped);
  CHECK_LT(r.applied.vtheta, 0.9);
  CHECK_GT(r.applied.vtheta, 0.1);
  CHECK_EQ(r.applied.vx, 0.25);
  r = narrow.setRequest(WalkRequest::velocity(0.0, 0.0, 1.0));  // on the spot 0.5 rad fits in 0.12 m
  CHECK_NEAR(r.applied.vtheta, 1.0, 1e-12);
  narrow.setRequest(WalkRequest::velocity(0.32, 0.04, 1.0));
  double t = run(narrow, 0.0, 5.0);
  (void)t;
}

// speedBox (the sim's speed sweep and random walks take their limits from it) is what setRequest clips to:
// for the defaults and for a changed step box and step duration, a request far beyond the box on one axis is
// clipped exactly to the box, one just inside is walked as asked, one just outside is clipped.
TEST_CASE(speed_box_is_where_set_request_clips) {
  FootstepPlanner::Parameters changed;
  changed.step_duration = 0.3;
  changed.max_step_forward = 0.06;
  changed.max_step_backward = 0.03;
  changed.max_separation = 0.15;
  changed.foot_separation = 0.11;
  changed.max_step_turn = 0.4;
  for (const FootstepPlanner::Parameters& p : {FootstepPlanner::Parameters{}, changed}) {
    const SpeedBox b = speedBox(p);
    FootstepPlanner fp(p);
    CHECK_NEAR(fp.setRequest(WalkRequest::velocity(10.0, 0.0, 0.0)).applied.vx, b.forward, 1e-12);
    CHECK_NEAR(fp.setRequest(WalkRequest::velocity(-10.0, 0.0, 0.0)).applied.vx, -b.backward, 1e-12);
    CHECK_NEAR(fp.setRequest(WalkRequest::velocity(0.0, 10.0, 0.0)).applied.vy, b.sideways, 1e-12);
    CHECK_NEAR(fp.setRequest(WalkRequest::velocity(0.0, -10.0, 0.0)).applied.vy, -b.sideways, 1e-12);
    CHECK_NEAR(fp.setRequest(WalkRequest::velocity(0.0, 0.0, 10.0)).applied.vtheta, b.turn, 1e-12);
    CHECK_NEAR(fp.setRequest(WalkRequest::velocity(0.0, 0.0, -10.0)).applied.vtheta, -b.turn, 1e-12);
    const double in = 0.999, out = 1.001;
    CHECK(!fp.setRequest(WalkRequest::velocity(in * b.forward, 0.0, 0.0)).clipped);
    CHECK(!fp.setRequest(WalkRequest::velocity(-in * b.backward, 0.0, 0.0)).clipped);
    CHECK(!fp.setRequest(WalkRequest::velocity(0.0, in * b.sideways, 0.0)).clipped);
    CHECK(!fp.setRequest(WalkRequest::velocity(0.0, 0.0, in * b.turn)).clipped);
    CHECK(fp.setRequest(WalkRequest::velocity(out * b.forward, 0.0, 0.0)).clipped);
    CHECK(fp.setRequest(WalkRequest::velocity(-out * b.backward, 0.0, 0.0)).clipped);
    CHECK(fp.setRequest(WalkRequest::velocity(0.0, out * b.sideways, 0.0)).clipped);
    CHECK(fp.setRequest(WalkRequest::velocity(0.0, 0.0, out * b.turn)).clipped);
  }
  // The defaults' box (footstep_planner.hpp): 0.08 m, 0.05 m, 0.10 m and 1.0 rad per 0.25 s step.
  const SpeedBox d = speedBox(FootstepPlanner::Parameters{});
  CHECK_NEAR(d.forward, 0.32, 1e-12);
  CHECK_NEAR(d.backward, 0.20, 1e-12);
  CHECK_NEAR(d.sideways, 0.20, 1e-12);
  CHECK_NEAR(d.turn, 2.0, 1e-12);
  FootstepPlanner::Parameters bad;
  bad.step_duration = 0.0;
  CHECK_EQ(speedBox(bad).forward, 0.0);
}

TEST_CASE(limit_step_widens_then_reduces_the_turn) {
  FootstepPlanner fp;
  bool clipped = false;
  // Parallel nominal step: untouched.
  Pose2 q = fp.limitStep(Side::Left, {0.05, 0.10, 0.0}, &clipped);
  CHECK(!clipped);
  CHECK_EQ(q.y, 0.10);
  // Toe-out 0.25 rad at 0.10 m: the heel would swing into the support foot → widened (to 0.1094 m).
  q = fp.limitStep(Side::Left, {0.0, 0.10, 0.25}, &clipped);
  CHECK(clipped);
  CHECK_EQ(q.theta, 0.25);
  CHECK_NEAR(q.y, (0.05 + 0.045 * std::cos(0.25) + 0.05 * std::sin(0.25)) / std::cos(0.25), 1e-12);
  CHECK_GE(laneMargin(Pose2{}, q, Side::Left), -1e-12);
  CHECK_GE(laneMargin(q, Pose2{}, Side::Right), -1e-12);
  // Full forward step with full toe-out: even 0.20 m is not enough → the turn is reduced.
  q = fp.limitStep(Side::Left, {0.08, 0.10, 1.0}, &clipped);
  CHECK(clipped);
  CHECK_LT(q.theta, 1.0);
  CHECK_GT(q.theta, 0.4);
  CHECK_NEAR(q.y, 0.20, 1e-9);
  CHECK_GE(laneMargin(Pose2{}, q, Side::Left), -1e-9);
  CHECK_GE(laneMargin(q, Pose2{}, Side::Right), -1e-9);
  // Mirror image for the right foot.
  const Pose2 m = fp.limitStep(Side::Right, {0.08, -0.10, -1.0});
  CHECK_NEAR(m.x, q.x, 1e-15);
  CHECK_NEAR(m.y, -q.y, 1e-15);
  CHECK_NEAR(m.theta, -q.theta, 1e-15);
  // Crossing request (left foot on the right side) → moved back to its own side; box limits.
  q = fp.limitStep(Side::Left, {0.3, -0.05, 2.0}, &clipped);
  CHECK(clipped);
  CHECK_EQ(q.x, 0.08);
  CHECK_GE(q.y, 0.095);
  CHECK_LE(q.theta, 1.0);
  q = fp.limitStep(Side::Left, {kNaN, 0.1, 0.0}, &clipped);
  CHECK(clipped);
  CHECK_EQ(q.x, 0.0);
  CHECK_EQ(q.y, 0.10);
}

TEST_CASE(non_finite_request_is_rejected_and_previous_kept) {
  FootstepPlanner a, b;
  for (FootstepPlanner* fp : {&a, &b}) {
    fp->reset(0.0, nominalLeft(), nominalRight());
    fp->setRequest(WalkRequest::velocity(0.1, 0.0, 0.2));
  }
  run(a, 0.0, 1.0);
  run(b, 0.0, 1.0);
  for (const WalkRequest& bad : {WalkRequest::velocity(kNaN, 0.0, 0.0), WalkRequest::velocity(0.0, kInf, 0.0),
                                 WalkRequest::velocity(0.0, 0.0, -kInf)}) {
    const auto r = a.setRequest(bad);
    CHECK(r.rejected);
    CHECK_EQ(r.applied.vx, 0.1);
    CHECK_EQ(r.applied.vtheta, 0.2);
    CHECK_EQ(a.request().vx, 0.1);
  }
  run(a, 1.0, 3.0);
  run(b, 1.0, 3.0);
  CHECK_EQ(a.plan().size(), b.plan().size());
  for (std::size_t i = 0; i < a.plan().size(); ++i) {
    CHECK_EQ(a.plan()[i].swing_target.x, b.plan()[i].swing_target.x);
    CHECK_EQ(a.plan()[i].swing_target.y, b.plan()[i].swing_target.y);
    CHECK_EQ(a.plan()[i].t_end, b.plan()[i].t_end);
  }
}

TEST_CASE(request_change_applies_from_the_next_unstarted_step) {
  FootstepPlanner fp(noRamp());
  fp.reset(0.0, nominalLeft(), nominalRight());
  fp.setRequest(WalkRequest::velocity(0.1, 0.0, 0.0));
  const double t = run(fp, 0.0, 1.13);  // mid-step (steps begin at 0.25 + k·0.25)
  const StepPlan before = fp.plan();
  const std::size_t c = before.indexAt(t);
  CHECK_GT(before.size(), c + 2);
  for (std::size_t i = c + 1; i < before.size(); ++i) {
    if (before[i].support == Support::Double) continue;
    CHECK_NEAR(before[i].supportFoot().relative(before[i].swing_target).x, 0.025, 1e-12);
  }
  fp.setRequest(WalkRequest::velocity(0.2, 0.0, 0.0));
  fp.update(t, t + kHorizon);
  const StepPlan& after = fp.plan();
  const std::size_t c2 = after.indexAt(t);
  CHECK_EQ(after[c2].t_begin, before[c].t_begin);
  // Started steps unchanged.
  for (std::size_t i = 0; i <= c2; ++i) {
    CHECK_EQ(after[i].swing_target.x, before[i + (c - c2)].swing_target.x);
    CHECK_EQ(after[i].t_end, before[i + (c - c2)].t_end);
  }
  // Every unstarted step uses the new speed: 0.05 m ahead of its support foot.
  CHECK_GT(after.size(), c2 + 2);
  for (std::size_t i = c2 + 1; i < after.size(); ++i) {
    CHECK_GT(after[i].t_begin, t);
    CHECK_NEAR(after[i].supportFoot().relative(after[i].swing_target).x, 0.05, 1e-12);
  }
  // Side alternation continues across the change.
  CHECK(after[c2 + 1].swingSide() != after[c2].swingSide());
}

TEST_CASE(random_request_sequences_respect_box_and_never_cross) {
  GeometryStats st;
  long cycles = 0, changes = 0, stretches = 0;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> U(0.0, 1.0);
    FootstepPlanner fp;
    fp.reset(0.0, nominalLeft(), nominalRight());
    double cur_begin = kNaN;
    Pose2 cur_target;
    double t = 0.0;
    for (int k = 0; k < 2500; ++k, t += kDt) {
      if (U(rng) < 0.03) {
        ++changes;
        const double m = U(rng);
        WalkRequest r;
        if (m < 0.1) r = WalkRequest::stand();
        else if (m < 0.2) r = WalkRequest::walkOnSpot();
        else {
          // Often beyond the limits, often with one axis at zero, turning and lateral included.
          const double vx = U(rng) < 0.2 ? 0.0 : -0.4 + 1.0 * U(rng);
          const double vy = U(rng) < 0.3 ? 0.0 : -0.2 + 0.4 * U(rng);
          const double vt = U(rng) < 0.3 ? 0.0 : -1.5 + 3.0 * U(rng);
          r = WalkRequest::velocity(vx, vy, vt);
        }
        const auto rep = fp.setRequest(r);
        CHECK(!rep.rejected);
      }
      if (U(rng) < 0.01) {
        fp.stretchCurrentStep(t, 0.01 + 0.04 * U(rng));
        ++stretches;
      }
      fp.update(t, t + kHorizon);
      ++cycles;
      const StepPlan& p = fp.plan();
      CHECK(p.endTime() > t + kHorizon || std::isinf(p.endTime()) || p.full());
      CHECK_LE(p.indexAt(t), std::size_t{1});  // one finished step kept at most
      if (k % 5 == 0) checkPlan(p, st);
      // A started step never changes its target.
      const Step& cur = fp.current(t);
      if (cur.t_begin == cur_begin) {
        CHECK_EQ(cur.swing_target.x, cur_target.x);
        CHECK_EQ(cur.swing_target.y, cur_target.y);
        CHECK_EQ(cur.swing_target.theta, cur_target.theta);
      }
      cur_begin = cur.t_begin;
      cur_target = cur.swing_target;
    }
  }
  std::printf("random: %ld cycles, %ld request changes, %ld stretches, %ld single-support step checks\n", cycles,
              changes, stretches, st.steps);
  std::printf("random: x in [%.4f, %.4f] m, separation in [%.4f, %.4f] m, max |turn| %.4f rad, min lane margin %.2e m\n",
              st.min_x, st.max_x, st.min_sep, st.max_sep, st.max_turn, st.min_lane);
  CHECK_GT(st.steps, 10000);
  CHECK_GT(st.max_turn, 0.4);  // the random requests really exercised turning...
  CHECK_GT(st.max_sep, 0.15);  // ...and lateral opening
}

TEST_CASE(velocity_tracking_forward_and_lateral) {
  struct Case {
    WalkRequest r;
    Eigen::Vector2d expect;  // after 10 s
  };
  const Case cases[] = {{WalkRequest::velocity(0.1, 0.0, 0.0), {1.0, 0.0}},
                        {WalkRequest::velocity(-0.1, 0.0, 0.0), {-1.0, 0.0}},
                        {WalkRequest::velocity(0.0, 0.05, 0.0), {0.0, 0.5}},
                        {WalkRequest::velocity(0.0, -0.1, 0.0), {0.0, -1.0}}};
  for (const Case& c : cases) {
    FootstepPlanner fp;
    fp.reset(0.0, nominalLeft(), nominalRight());
    fp.setRequest(c.r);
    run(fp, 0.0, 0.25 + 10.0 + 0.005);  // stepping starts at 0.25 s
    const Step& s = fp.current(0.25 + 10.0 + 0.001);  // feet after exactly 40 steps
    const Eigen::Vector2d moved = centre(s);
    std::printf("velocity (%.2f, %.2f): moved (%.4f, %.4f) m in 10 s\n", c.r.vx, c.r.vy, moved.x(), moved.y());
    CHECK_NEAR(moved.x(), c.expect.x(), 0.03);
    CHECK_NEAR(moved.y(), c.expect.y(), 0.03);
    CHECK_NEAR(heading(s.left, s.right), 0.0, 1e-12);
  }
  // Steady state: forward, every step lands exactly vx·T ahead of the support foot.
  FootstepPlanner fp;
  fp.setRequest(WalkRequest::velocity(0.1, 0.0, 0.0));
  run(fp, 0.0, 3.0);
  const Step& s = fp.current(3.0);
  CHECK_NEAR(s.supportFoot().relative(s.swing_target).x, 0.025, 1e-12);
  CHECK_NEAR(std::fabs(s.supportFoot().relative(s.swing_target).y), 0.10, 1e-12);
}

TEST_CASE(turning_tracks_the_yaw_rate) {
  // vθ = 0.5 rad/s for 4π s turns 2π (the brief's "6.28 s → 2π" would need 1 rad/s; both are checked).
  for (double vt : {0.5, 1.0, -0.5}) {
    const double D = 2.0 * M_PI / std::fabs(vt);
    FootstepPlanner fp;
    fp.reset(0.0, nominalLeft(), nominalRight());
    fp.setRequest(WalkRequest::velocity(0.0, 0.0, vt));
    double turned = 0.0, last = 0.0;
    Eigen::Vector2d start = Eigen::Vector2d::Zero();
    double t = 0.0;
    double seen_begin = -1.0;
    for (; t < 0.25 + D; t += kDt) {
      fp.update(t, t + kHorizon);
      const Step& s = fp.current(t);
      if (s.t_begin != seen_begin) {
        seen_begin = s.t_begin;
        const double h = heading(s.left, s.right);
        turned += wrapAngle(h - last);
        last = h;
      }
    }
    const Step& s = fp.current(t);
    const Eigen::Vector2d drift = centre(s) - start;
    std::printf("turn %.1f rad/s for %.3f s: turned %.4f rad (expected %.4f), centre drift %.4f m\n", vt, D, turned,
                std::copysign(2.0 * M_PI, vt), drift.norm());
    CHECK_NEAR(turned, std::copysign(2.0 * M_PI, vt), 0.15);
    CHECK_LT(drift.norm(), 0.1);
  }
  // And the brief's literal case: 0.5 rad/s for 6.28 s is half a turn.
  FootstepPlanner fp;
  fp.setRequest(WalkRequest::velocity(0.0, 0.0, 0.5));
  run(fp, 0.0, 0.25 + 6.28 + 0.005);
  const Step& s = fp.current(0.25 + 6.0 + 0.001);  // after exactly 24 steps: 24 · 0.125 rad
  CHECK_NEAR(heading(s.left, s.right), 3.0, 1e-9);
}

namespace {

/// Turning on the spot at vθ for `seconds` from the nominal stance: the closing steps (whose swing foot is the one
/// on the far side of the turn), in order, and the centre of the feet after each.
std::vector<Step> closingSteps(const FootstepPlanner::Parameters& p, double vtheta, double seconds) {
  FootstepPlanner fp(p);
  fp.reset(0.0, nominalLeft(), nominalRight());
  fp.setRequest(WalkRequest::velocity(0.0, 0.0, vtheta));
  std::vector<Step> closing;
  double seen_begin = -1.0;
  for (double t = 0.0; t < seconds; t += kDt) {
    fp.update(t, t + kHorizon);
    const Step& s = fp.current(t);
    if (s.t_begin == seen_begin || s.support == Support::Double) continue;
    seen_begin = s.t_begin;
    if ((s.swingSide() == Side::Left) == (vtheta < 0.0)) closing.push_back(s);
  }
  return closing;
}

Eigen::Vector2d centreAfter(const Step& s) { return 0.5 * (s.leftAtEnd().position() + s.rightAtEnd().position()); }

}  // namespace

TEST_CASE(turning_on_the_spot_keeps_its_centre) {
  // The turning stance (header, "Turning"): from the second stride on, the feet after every closing step are
  // parallel at the turning separation, centred on one point. Before it, limitStep widened each toe-out step
  // and the closing step narrowed back: 1.5 rad/s moved the centre 0.02 m per stride, on a circle. Up to
  // 2 rad/s the centre stays exactly: there the centred toe-out step lands 0.064 m behind the support foot,
  // inside the turning box (turn_step_backward 0.065); clipped to the straight box's max_step_backward (0.05 m)
  // the plan circles (radius ≤ 0.03 m).
  struct Case {
    double vtheta, separation;
  };
  for (const Case c : {Case{0.2, 0.10}, Case{1.0, 0.1209}, Case{1.5, 0.1350}, Case{-1.5, 0.1350}, Case{2.0, 0.1511}}) {
    const std::vector<Step> closing = closingSteps(FootstepPlanner::Parameters{}, c.vtheta, 12.0);
    CHECK(closing.size() > 20);
    // The stride at full speed (the ramp takes up to 2 steps at 4 rad/s²): the centre after closing step k.
    const Eigen::Vector2d c0 = centreAfter(closing[3]);
    double worst = 0.0;
    for (std::size_t k = 3; k < closing.size(); ++k) {
      const Step& s = closing[k];
      const Pose2 rel = s.supportFoot().relative(s.swing_target);
      CHECK_NEAR(rel.theta, 0.0, 1e-9);  // parallel
      CHECK_NEAR(std::fabs(rel.y), c.separation, 0.001);
      CHECK_NEAR(rel.x, 0.0, 1e-9);
      worst = std::max(worst, (centreAfter(s) - c0).norm());
    }
    std::printf("turn %.1f rad/s on the spot: separation %.4f m, centre moves at most %.2e m over %zu strides\n",
                c.vtheta, std::fabs(closing.back().supportFoot().relative(closing.back().swing_target).y), worst,
                closing.size() - 3);
    CHECK_LT(worst, 1e-9);
  }
  // The straight box while turning (turn_step_backward = max_step_backward): at 2 rad/s the clipped toe-out
  // step moves the centre every stride.
  {
    FootstepPlanner::Parameters p;
    p.turn_step_backward = p.max_step_backward;
    const std::vector<Step> closing = closingSteps(p, 2.0, 12.0);
    double worst = 0.0;
    for (std::size_t k = 3; k < closing.size(); ++k) worst = std::max(worst, (centreAfter(closing[k]) - centreAfter(closing[3])).norm());
    CHECK_GT(worst, 0.01);
    CHECK_LT(worst, 0.06);
  }
  // turning_stance = false: the turn starts from foot_separation again, the toe-out step is widened and the
  // closing step narrows back to 0.10 m — the plan circles (the behaviour before the turning stance).
  {
    FootstepPlanner::Parameters p;
    p.turning_stance = false;
    std::vector<Eigen::Vector2d> centres;
    for (const Step& s : closingSteps(p, 1.5, 6.0)) {
      CHECK_NEAR(std::fabs(s.supportFoot().relative(s.swing_target).y), 0.10, 1e-12);
      centres.push_back(centreAfter(s));
    }
    CHECK(centres.size() > 8);
    CHECK_GT((centres[8] - centres[4]).norm(), 0.01);
  }
  // Walking straight the stance is the nominal one.
  FootstepPlanner fp;
  fp.reset(0.0, nominalLeft(), nominalRight());
  fp.setRequest(WalkRequest::velocity(0.2, 0.0, 0.0));
  run(fp, 0.0, 3.0);
  const Step& s = fp.current(2.9);
  CHECK_NEAR(std::fabs(s.supportFoot().relative(s.swing_target).y), 0.10, 1e-12);
}

TEST_CASE(worn_joints_turn_from_foot_separation_and_at_most_worn_turn_speed) {
  // The worn response (header, "Worn joints"): the request in force is clipped again to worn_turn_speed (1.2),
  // the steps not started are re-planned from foot_separation; healthy again, the request asked for returns.
  FootstepPlanner fp;
  fp.reset(0.0, nominalLeft(), nominalRight());
  fp.setRequest(WalkRequest::velocity(0.02, 0.0, 1.8));
  double t = run(fp, 0.0, 3.0);
  CHECK_NEAR(fp.request().vtheta, 1.8, 1e-12);
  const auto closingSeparation = [&](double until) {
    double sep = 0.0;
    for (; t < until; t += kDt) {
      fp.update(t, t + kHorizon);
      const Step& s = fp.current(t);
      if (s.support != Support::Double && s.swingSide() == Side::Right)  // the closing step of a left turn
        sep = std::fabs(s.supportFoot().relative(s.swing_target).y);
    }
    return sep;
  };
  CHECK_GT(closingSeparation(4.0), 0.13);  // the turning stance
  fp.setWornJoints(true);
  CHECK(fp.wornJoints());
  CHECK_NEAR(fp.request().vtheta, 1.2, 1e-12);
  CHECK_NEAR(fp.request().vx, 0.02, 1e-12);
  CHECK_NEAR(closingSeparation(7.0), 0.10, 1e-12);
  // Every step turns at most 2·1.2·T (the acceleration limit ramps down to it).
  for (std::size_t i = 0; i < fp.plan().size(); ++i)
    if (fp.plan()[i].t_begin > t) CHECK_LE(std::fabs(fp.plan()[i].speed.theta), 1.2 + 1e-12);
  FootstepPlanner::RequestReport r = fp.setRequest(WalkRequest::velocity(0.0, 0.0, -2.0));
  CHECK(r.clipped);
  CHECK_NEAR(r.applied.vtheta, -1.2, 1e-12);
  fp.setWornJoints(false);
  CHECK_NEAR(fp.request().vtheta, -2.0, 1e-12);
}

TEST_CASE(stretch_shifts_current_end_and_all_later_steps) {
  FootstepPlanner fp;
  fp.setRequest(WalkRequest::velocity(0.1, 0.0, 0.0));
  const double t = run(fp, 0.0, 1.13);
  const StepPlan before = fp.plan();
  const std::size_t c = before.indexAt(t);
  fp.stretchCurrentStep(t, 0.03);
  const StepPlan& p = fp.plan();
  CHECK_EQ(p.size(), before.size());
  for (std::size_t i = 0; i < c; ++i) CHECK_EQ(p[i].t_end, before[i].t_end);
  CHECK_EQ(p[c].t_begin, before[c].t_begin);
  CHECK_NEAR(p[c].t_end, before[c].t_end + 0.03, 1e-12);
  CHECK_NEAR(p[c].stretch, 0.03, 1e-15);
  CHECK_NEAR(p[c].nominalDuration(), 0.25, 1e-12);
  for (std::size_t i = c + 1; i < p.size(); ++i) {
    CHECK_NEAR(p[i].t_begin, before[i].t_begin + 0.03, 1e-12);
    CHECK_NEAR(p[i].t_end, before[i].t_end + 0.03, 1e-12);
    CHECK_EQ(p[i].stretch, 0.0);
    CHECK_EQ(p[i].swing_target.x, before[i].swing_target.x);
  }
  // Accumulates; only delays are accepted.
  fp.stretchCurrentStep(t, 0.01);
  CHECK_NEAR(p[c].stretch, 0.04, 1e-15);
  const double end = p[c].t_end;
  for (double bad : {-0.01, 0.0, kNaN, kInf}) fp.stretchCurrentStep(t, bad);
  fp.stretchCurrentStep(kNaN, 0.01);
  CHECK_EQ(p[c].t_end, end);
  // The stretched step survives a re-plan, the plan stays contiguous.
  fp.setRequest(WalkRequest::velocity(0.05, 0.0, 0.0));
  fp.update(t + kDt, t + kDt + kHorizon);
  CHECK_NEAR(fp.current(t + kDt).stretch, 0.04, 1e-15);
  GeometryStats st;
  checkPlan(fp.plan(), st);
  // Standing open-ended step: no-op.
  FootstepPlanner standing;
  standing.stretchCurrentStep(0.0, 0.1);
  CHECK(std::isinf(standing.plan()[0].t_end));
  CHECK_EQ(standing.plan()[0].stretch, 0.0);
}

TEST_CASE(degenerate_inputs) {
  FootstepPlanner fp;
  fp.reset(kNaN, Pose2{kNaN, 0.0, 0.0}, nominalRight());
  CHECK_EQ(fp.plan()[0].t_begin, 0.0);
  CHECK_EQ(fp.plan()[0].left.y, 0.05);
  fp.setRequest(WalkRequest::velocity(0.1, 0.0, 0.0));
  fp.update(kNaN, 1.0);  // ignored
  CHECK_EQ(fp.plan().size(), std::size_t{1});
  fp.update(0.0, kNaN);  // horizon = now: the start is scheduled
  CHECK_NEAR(fp.plan()[0].t_end, 0.25, 1e-12);
  fp.update(0.01, kInf);  // as far as the capacity allows
  CHECK(fp.plan().full());
  GeometryStats st;
  checkPlan(fp.plan(), st);
}

TEST_CASE(no_allocation_in_the_cycle_path) {
  FootstepPlanner fp;
  fp.reset(0.0, nominalLeft(), nominalRight());
  const WalkRequest reqs[] = {WalkRequest::velocity(0.2, 0.05, 0.5), WalkRequest::stand(), WalkRequest::walkOnSpot(),
                              WalkRequest::velocity(-0.3, -0.2, -2.0), WalkRequest::velocity(kNaN, 0.0, 0.0)};
  AllocationCounter::reset();
  double t = 0.0;
  for (int k = 0; k < 3000; ++k, t += kDt) {
    if (k % 97 == 0) fp.setRequest(reqs[(k / 97) % 5]);
    if (k % 41 == 0) fp.stretchCurrentStep(t, 0.02);
    fp.update(t, t + kHorizon);
    (void)fp.current(t);
    (void)fp.limitStep(Side::Left, {0.08, 0.1, 0.5});
  }
  const long n = AllocationCounter::count();
  CHECK_EQ(n, 0L);
}

TEST_CASE(fast_turns_get_more_double_support) {
  // turn_double_support_share (0.3) from fast_turn_from (0.75 of max_step_turn per step, 1.5 rad/s) up to
  // fast_turn_full (the box's 2 rad/s by default; 0.85, 1.7 rad/s, below); straight walking and turns up to
  // 1.5 rad/s keep double_support_share (0.05).
  struct Case {
    double fast_turn_full, vx, vtheta, share;
  };
  for (const Case c : {Case{1.0, 0.2, 0.0, 0.05}, Case{1.0, 0.0, 1.0, 0.05}, Case{1.0, 0.0, 1.5, 0.05},
                       Case{1.0, 0.0, 1.75, 0.175}, Case{1.0, 0.0, 2.0, 0.3}, Case{1.0, 0.0, -2.0, 0.3},
                       Case{0.85, 0.0, 1.5, 0.05}, Case{0.85, 0.0, 1.6, 0.175}, Case{0.85, 0.0, -1.6, 0.175},
                       Case{0.85, 0.0, 1.7, 0.3}, Case{0.85, 0.0, 1.8, 0.3}, Case{0.85, 0.0, 2.0, 0.3}}) {
    FootstepPlanner::Parameters p = noRamp();
    p.fast_turn_full = c.fast_turn_full;
    FootstepPlanner fp(p);
    fp.reset(0.0, nominalLeft(), nominalRight());
    fp.setRequest(WalkRequest::velocity(c.vx, 0.0, c.vtheta));
    run(fp, 0.0, 2.0);
    const Step& s = fp.current(1.9);
    CHECK(s.support != Support::Double);
    CHECK_NEAR(s.double_support, c.share * 0.25, 1e-15);
    CHECK_NEAR(fp.fastTurn(s), (c.share - 0.05) / 0.25, 1e-12);  // the share f the double support grew with
    CHECK_NEAR(s.nominalSwingDuration(), (1.0 - c.share) * 0.25, 1e-15);
  }
  // Turns up to 1.5 rad/s, walking in any direction, plan exactly as without the fast-turn rules.
  FootstepPlanner::Parameters off;
  off.turn_double_support_share = off.double_support_share;
  off.turn_step_backward = off.max_step_backward;
  for (const WalkRequest r : {WalkRequest::velocity(-0.15, 0.0, 0.5), WalkRequest::velocity(0.1, 0.0, -1.5),
                              WalkRequest::velocity(-0.05, 0.05, 1.0), WalkRequest::velocity(0.3, 0.0, 0.0)}) {
    FootstepPlanner a, b(off);
    a.reset(0.0, nominalLeft(), nominalRight());
    b.reset(0.0, nominalLeft(), nominalRight());
    a.setRequest(r);
    b.setRequest(r);
    run(a, 0.0, 3.0);
    run(b, 0.0, 3.0);
    CHECK_EQ(a.plan().size(), b.plan().size());
    for (std::size_t i = 0; i < a.plan().size(); ++i) {
      const Step &x = a.plan()[i], &y = b.plan()[i];
      CHECK(x.swing_target.x == y.swing_target.x && x.swing_target.y == y.swing_target.y &&
            x.swing_target.theta == y.swing_target.theta && x.double_support == y.double_support);
    }
  }
  // The parameters are checked.
  FootstepPlanner::Parameters p;
  p.turn_double_support_share = 1.0;
  CHECK_THROWS_WITH(FootstepPlanner{p}, std::invalid_argument, "turn_double_support_share");
  p = FootstepPlanner::Parameters{};
  p.fast_turn_from = -0.1;
  CHECK_THROWS_WITH(FootstepPlanner{p}, std::invalid_argument, "fast_turn_from");
  p = FootstepPlanner::Parameters{};
  p.fast_turn_full = p.fast_turn_from;  // must lie above it
  CHECK_THROWS_WITH(FootstepPlanner{p}, std::invalid_argument, "fast_turn_full");
  p.fast_turn_full = 1.1;
  CHECK_THROWS_WITH(FootstepPlanner{p}, std::invalid_argument, "fast_turn_full");
  p = FootstepPlanner::Parameters{};
  p.turn_step_backward = 2.0;
  CHECK_THROWS_WITH(FootstepPlanner{p}, std::invalid_argument, "turn_step_backward");
}

NAOWALK_TEST_MAIN()
