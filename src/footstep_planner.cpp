#include "naowalk/footstep_planner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace naowalk {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void require(bool ok, const char* field, const char* limit) {
  if (!ok)
    throw std::invalid_argument(std::string("FootstepPlanner::Parameters::") + field + " must be " + limit);
}

bool finite(const Pose2& p) { return std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta); }

bool sameRequest(const WalkRequest& a, const WalkRequest& b) {
  return a.mode == b.mode && a.vx == b.vx && a.vy == b.vy && a.vtheta == b.vtheta;
}

Support supportOf(Side s) { return s == Side::Left ? Support::Left : Support::Right; }

}  // namespace

// ---------------------------------------------------------------------------------------------- Step

Pose2 Step::supportFoot() const { return support == Support::Right ? right : left; }
Pose2 Step::swingStart() const { return support == Support::Left ? right : (support == Support::Right ? left : right); }
Side Step::swingSide() const { return support == Support::Right ? Side::Left : Side::Right; }
double Step::duration() const { return t_end - t_begin; }
double Step::nominalDuration() const { return duration() - stretch; }
double Step::swingBegin() const { return t_begin + double_support; }
double Step::nominalSwingDuration() const { return std::max(0.0, nominalDuration() - double_support); }
Pose2 Step::leftAtEnd() const { return support == Support::Right ? swing_target : left; }
Pose2 Step::rightAtEnd() const { return support == Support::Left ? swing_target : right; }

// ------------------------------------------------------------------------------------------ StepPlan

const Step& StepPlan::operator[](std::size_t i) const noexcept {
  return steps_[size_ == 0 ? 0 : std::min(i, size_ - 1)];
}

Step& StepPlan::at(std::size_t i) noexcept { return steps_[size_ == 0 ? 0 : std::min(i, size_ - 1)]; }

std::size_t StepPlan::indexAt(double t) const noexcept {
  if (size_ == 0 || std::isnan(t)) return 0;
  // Steps are sorted by time: the first one that has not ended at t is the one containing t (or the
  // first one when t precedes the plan).
  for (std::size_t i = 0; i < size_; ++i)
    if (t < steps_[i].t_end) return i;
  return size_ - 1;
}

double StepPlan::endTime() const noexcept { return size_ == 0 ? -kInf : steps_[size_ - 1].t_end; }

bool StepPlan::push(const Step& s) noexcept {
  if (size_ == kCapacity) return false;
  steps_[size_++] = s;
  return true;
}

void StepPlan::dropFront(std::size_t n) noexcept {
  if (n >= size_) {
    size_ = 0;
    return;
  }
  // At most kCapacity copies of a small POD: bounded, and it keeps operator[] a plain array index.
  std::copy(steps_.begin() + static_cast<std::ptrdiff_t>(n), steps_.begin() + static_cast<std::ptrdiff_t>(size_),
            steps_.begin());
  size_ -= n;
}

void StepPlan::truncate(std::size_t n) noexcept { size_ = std::min(n, size_); }

// ----------------------------------------------------------------------------------- FootstepPlanner

FootstepPlanner::FootstepPlanner() : FootstepPlanner(Parameters{}) {}

FootstepPlanner::FootstepPlanner(const Parameters& p) : p_(p) {
  const auto in = [](double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; };
  require(std::isfinite(p.step_duration) && p.step_duration > 0.0 && p.step_duration <= 10.0, "step_duration",
          "in (0, 10] s");
  require(std::isfinite(p.double_support_share) && p.double_support_share >= 0.0 && p.double_support_share < 1.0,
          "double_support_share", "in [0, 1)");
  require(std::isfinite(p.min_separation) && p.min_separation > 0.0, "min_separation", "> 0 m");
  require(std::isfinite(p.max_separation) && p.max_separation > p.min_separation, "max_separation",
          "finite and > min_separation");
  require(in(p.max_step_forward, 0.0, 1.0), "max_step_forward", "in [0, 1] m");
  require(in(p.max_step_backward, 0.0, 1.0), "max_step_backward", "in [0, 1] m");
  require(in(p.turn_step_backward, 0.0, 1.0), "turn_step_backward", "in [0, 1] m");
  require(in(p.turn_double_support_share, 0.0, 0.99), "turn_double_support_share", "in [0, 0.99]");
  require(in(p.fast_turn_from, 0.0, 0.99), "fast_turn_from", "in [0, 0.99]");
  require(p.fast_turn_full > p.fast_turn_from && p.fast_turn_full <= 1.0, "fast_turn_full", "in (fast_turn_from, 1]");
  // cos(θ) > 0 is what keeps the no-crossing rule a simple bound on the lateral distance.
  require(in(p.max_step_turn, 0.0, 1.0), "max_step_turn", "in [0, 1] rad");
  require(in(p.start_delay, 0.0, 10.0), "start_delay", "in [0, 10] s");
  require(in(p.stand_transfer, 0.0, 10.0), "stand_transfer", "in [0, 10] s");
  require(std::isfinite(p.foot_toe) && p.foot_toe > 0.0, "foot_toe", "> 0 m");
  require(std::isfinite(p.foot_heel) && p.foot_heel > 0.0, "foot_heel", "> 0 m");
  require(std::isfinite(p.foot_half_width) && p.foot_half_width > 0.0, "foot_half_width", "> 0 m");
  require(in(p.foot_clearance, 0.0, 1.0), "foot_clearance", "in [0, 1] m");
  require(in(p.max_acceleration_x, 0.0, 100.0), "max_acceleration_x", "in [0, 100] m/s^2");
  require(in(p.max_acceleration_y, 0.0, 100.0), "max_acceleration_y", "in [0, 100] m/s^2");
  require(in(p.max_acceleration_theta, 0.0, 1000.0), "max_acceleration_theta", "in [0, 1000] rad/s^2");
  require(in(p.combination_exponent, 1.0, 16.0), "combination_exponent", "in [1, 16]");
  require(in(p.combination_forward, 1.0, 4.0), "combination_forward", "in [1, 4]");
  require(in(p.worn_turn_speed, 0.0, 100.0) && p.worn_turn_speed > 0.0, "worn_turn_speed", "in (0, 100] rad/s");
  require(in(p.foot_separation, p.min_separation, p.max_separation), "foot_separation",
          "in [min_separation, max_separation]");
  require(p.foot_separation >= 2.0 * p.foot_half_width + p.foot_clearance, "foot_separation",
          ">= 2*foot_half_width + foot_clearance (standing feet must not overlap)");
  reset(0.0, Pose2{0.0, 0.5 * p_.foot_separation, 0.0}, Pose2{0.0, -0.5 * p_.foot_separation, 0.0});
}

void FootstepPlanner::reset(double t, const Pose2& left, const Pose2& right) noexcept {
  Step s;
  s.support = Support::Double;
  const bool ok = finite(left) && finite(right);
  s.left = ok ? left : Pose2{0.0, 0.5 * p_.foot_separation, 0.0};
  s.right = ok ? right : Pose2{0.0, -0.5 * p_.foot_separation, 0.0};
  s.swing_target = s.right;
  s.planned_target = s.swing_target;
  s.t_begin = std::isfinite(t) ? t : 0.0;
  s.t_end = kInf;
  s.double_support = 0.0;  // no previous step: the ZMP starts at the midpoint
  plan_.clear();
  plan_.push(s);
  // A reset is "standing at the origin": the request in force goes too. (Kept, a reset mid-walk — the module's
  // ramp after a device reconnect — left the planner stepping on its own while the engine, reset to a stand
  // request, never sent it a new one.)
  request_ = WalkRequest::stand();
  asked_ = request_;
  replan_pending_ = false;
}

FootstepPlanner::RequestReport FootstepPlanner::setRequest(const WalkRequest& r) noexcept {
  RequestReport rep;
  WalkRequest a;
  switch (r.mode) {
    case WalkRequest::Mode::Stand: a = WalkRequest::stand(); break;
    case WalkRequest::Mode::WalkOnSpot: a = WalkRequest::walkOnSpot(); break;
    case WalkRequest::Mode::Velocity: {
      if (!std::isfinite(r.vx) || !std::isfinite(r.vy) || !std::isfinite(r.vtheta)) {
        rep.rejected = true;
        rep.applied = request_;
        return rep;
      }
      const double T = p_.step_duration;
      const SpeedBox box = speedBox(p_);
      const double turn = worn_ ? std::min(box.turn, p_.worn_turn_speed) : box.turn;  // "Worn joints"
      a = WalkRequest::velocity(std::clamp(r.vx, -box.backward, box.forward),
                                std::clamp(r.vy, -box.sideways, box.sideways), std::clamp(r.vtheta, -turn, turn));
      // Combined requests: inside the p-norm ball through the box's maxima on the axes (header comment).
      const double nx = a.vx / (a.vx >= 0.0 ? p_.combination_forward * box.forward : box.backward),
                   ny = a.vy / box.sideways,
                   nt = a.vtheta / box.turn;
      const double pe = p_.combination_exponent;
      const auto share = [pe](double n) { return std::isfinite(n) ? std::pow(std::fabs(n), pe) : 0.0; };
      const double norm = std::pow(share(nx) + share(ny) + share(nt), 1.0 / pe);
      if (norm > 1.0) a = WalkRequest::velocity(a.vx / norm, a.vy / norm, a.vtheta / norm);
      if (a.vtheta != 0.0) {
        // The turning step from parallel feet at this speed: if the no-crossing rule cannot be met even
        // at max_separation, limitStep reduces the turn; report the yaw rate that will really be walked.
        const Side side = a.vtheta > 0.0 ? Side::Left : Side::Right;
        const Pose2 want = desiredRelative(side, a);
        const Pose2 got = limitStep(side, want);
        if (std::fabs(got.theta) < std::fabs(want.theta) - 1e-12) a.vtheta = got.theta / (2.0 * T);
      }
      rep.clipped = a.vx != r.vx || a.vy != r.vy || a.vtheta != r.vtheta;
      break;
    }
    default:
      rep.rejected = true;
      rep.applied = request_;
      return rep;
  }
  rep.applied = a;
  asked_ = r;
  if (!sameRequest(a, request_)) {
    request_ = a;
    replan_pending_ = true;
  }
  return rep;
}

void FootstepPlanner::setWornJoints(bool worn) noexcept {
  if (worn == worn_) return;
  worn_ = worn;
  setRequest(asked_);
  replan_pending_ = true;
}

void FootstepPlanner::update(double t_now, double plan_until) noexcept {
  if (!std::isfinite(t_now)) return;
  if (std::isnan(plan_until) || plan_until < t_now) plan_until = t_now;
  if (replan_pending_) {
    replan(t_now);
    replan_pending_ = false;
  }
  const std::size_t c = plan_.indexAt(t_now);
  if (c > 1) plan_.dropFront(c - 1);  // keep the step before the current one for the ZMP transfer
  extend(t_now, plan_until);
}

void FootstepPlanner::replan(double t_now) noexcept {
  // Keep every step that has started; the first one is kept even if it lies in the future (after a
  // reset to a later time) so the plan is never empty.
  std::size_t keep = 1;
  while (keep < plan_.size() && plan_[keep].t_begin <= t_now) ++keep;
  plan_.truncate(keep);
  Step& last = plan_.at(keep - 1);
  // Stand requested while the start delay runs: nothing has moved yet, stay standing.
  if (last.support == Support::Double && !walkingRequested()) last.t_end = kInf;
}

void FootstepPlanner::extend(double t_now, double plan_until) noexcept {
  while (true) {
    Step& last = plan_.at(plan_.size() - 1);
    if (std::isinf(last.t_end)) {
      if (!walkingRequested()) return;  // keep standing
      // Standing and asked to walk: the double support ends start_delay from now (the MPC meanwhile
      // previews the first transfer and shifts the CoM over the first support foot).
      last.t_end = std::max(last.t_begin, t_now) + p_.start_delay;
    }
    if (last.t_end > plan_until || plan_.full()) return;
    const Step next = nextStep(last);
    plan_.push(next);
    if (std::isinf(next.t_end)) return;  // stopped
  }
}

bool FootstepPlanner::parallelAtNominal(const Pose2& left, const Pose2& right) const noexcept {
  const Pose2 rel = left.relative(right);
  constexpr double kTol = 1e-9;
  return std::fabs(rel.x) <= kTol && std::fabs(rel.y + p_.foot_separation) <= kTol && std::fabs(rel.theta) <= kTol;
}

namespace {
// `from` moved toward `to` by at most `limit` (limit 0: no limit).
double ramp(double from, double to, double limit) {
  if (!(limit > 0.0)) return to;
  return from + std::clamp(to - from, -limit, limit);
}
}  // namespace

Pose2 FootstepPlanner::rampedSpeed(const Step& last) const noexcept {
  const Pose2 from = last.support == Support::Double ? Pose2{} : last.speed;
  const WalkRequest& r = request_;
  const bool moving = r.mode == WalkRequest::Mode::Velocity;
  const double T = p_.step_duration;
  return Pose2{ramp(from.x, moving ? r.vx : 0.0, p_.max_acceleration_x * T),
               ramp(from.y, moving ? r.vy : 0.0, p_.max_acceleration_y * T),
               ramp(from.theta, moving ? r.vtheta : 0.0, p_.max_acceleration_theta * T)};
}

Step FootstepPlanner::nextStep(const Step& last) const noexcept {
  Step n;
  n.t_begin = last.t_end;
  n.left = last.leftAtEnd();
  n.right = last.rightAtEnd();

  const Pose2 speed = rampedSpeed(last);
  const bool slowing = speed.x != 0.0 || speed.y != 0.0 || speed.theta != 0.0;  // a stop decelerates first
  const bool walking = walkingRequested() || slowing;
  if (!walking && (last.support == Support::Double || parallelAtNominal(n.left, n.right))) {
    // Stop: feet already parallel at nominal separation → open-ended standing.
    n.support = Support::Double;
    n.swing_target = n.right;
    n.planned_target = n.swing_target;
    n.t_end = kInf;
    n.double_support = p_.stand_transfer;
    return n;
  }

  Side swing;
  if (last.support == Support::Double) {
    // First step from standing: open the leg on the side of the motion (documented in the header).
    const WalkRequest& r = request_;
    swing = (r.vy > 0.0) ? Side::Left : (r.vy < 0.0 ? Side::Right : (r.vtheta < 0.0 ? Side::Right : Side::Left));
  } else {
    swing = other(last.swingSide());  // alternate
  }
  const Side sup = other(swing);
  const Pose2 support_pose = sup == Side::Left ? n.left : n.right;
  n.support = supportOf(sup);
  n.speed = walking ? speed : Pose2{};
  const Pose2 rel = walking ? limitStep(swing, desiredRelative(swing, WalkRequest::velocity(speed.x, speed.y,
                                                                                           speed.theta)))
                            : Pose2{0.0, sign(swing) * p_.foot_separation, 0.0};  // closing step of a stop
  n.swing_target = support_pose.compose(rel);
  n.planned_target = n.swing_target;
  n.t_end = n.t_begin + p_.step_duration;
  n.double_support = doubleSupportShare(speed.theta) * p_.step_duration;
  n.stretch = 0.0;
  return n;
}

Pose2 FootstepPlanner::desiredRelative(Side swing, const WalkRequest& r) const noexcept {
  // Canonical frame: mirror so that the swing foot is on +y; toe-out turn is +θ.
  const double sg = sign(swing);
  const double T = p_.step_duration;
  const double open = (r.vy * sg > 0.0) ? 2.0 * std::fabs(r.vy) * T : 0.0;       // lateral: only this leg opens
  const double th = (r.vtheta * sg > 0.0) ? 2.0 * std::fabs(r.vtheta) * T : 0.0;  // turning: only this foot turns
  // The swing foot turns by th about the point midway between parallel feet at the turning stance (keeps
  // turning on the spot centred), then the centre advances vx·T along the support foot's x. Both steps of a
  // turning stride use the same stance, so the closing step puts the feet back where the next toe-out is legal.
  const double half = 0.5 * turningSeparation(r);
  const double x = r.vx * T - std::sin(th) * (half + open);
  const double y = half + std::cos(th) * (half + open);
  return Pose2{x, sg * y, sg * th};
}

double FootstepPlanner::turningSeparation(const WalkRequest& r) const noexcept {
  // The toe-out step of this turn rate (the side of the turn, canonical frame), its lateral opening if the
  // request moves to that side too, from parallel feet at separation s: legal when its y reaches
  // requiredSeparation. y grows with s and the requirement does not (x falls with s), so the smallest legal s
  // is found by bisection; a turn that is legal at foot_separation (every straight walk) keeps it exactly.
  const double T = p_.step_duration;
  const double th = std::min(2.0 * std::fabs(r.vtheta) * T, p_.max_step_turn);
  const double open = (r.vy * r.vtheta > 0.0) ? 2.0 * std::fabs(r.vy) * T : 0.0;
  const auto legal = [&](double s) {
    const double x = r.vx * T - std::sin(th) * (0.5 * s + open);
    return 0.5 * s + std::cos(th) * (0.5 * s + open) >= requiredSeparation(x, th);
  };
  if (!p_.turning_stance || worn_ || !(th > 0.0) || legal(p_.foot_separation)) return p_.foot_separation;
  if (!legal(p_.max_separation)) return p_.max_separation;  // limitStep widens and reduces the turn from there
  double lo = p_.foot_separation, hi = p_.max_separation;  // illegal at lo, legal at hi
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (legal(mid)) hi = mid;
    else lo = mid;
  }
  return hi;
}

double FootstepPlanner::requiredSeparation(double x, double th) const noexcept {
  // Canonical frame: support foot at the origin (its inner edge at y = +w), swing foot at (x, Y, th).
  // (a) lowest swing-foot corner above the support's edge line:  Y − w·cos th − g ≥ w + c
  // (b) the support foot beyond the target's inner edge line, in the target frame:
  //     x·sin th − Y·cos th + g + w·cos th ≤ −(w + c)
  // with g = max(heel·sin th, −toe·sin th) the reach of the heel (toe-out) or toe (toe-in) corner.
  const double w = p_.foot_half_width, c = p_.foot_clearance;
  const double co = std::cos(th), si = std::sin(th);
  const double g = std::max(p_.foot_heel * si, -p_.foot_toe * si);
  const double a = w + c + w * co + g;
  return std::max(a, (a + x * si) / co);
}

double FootstepPlanner::fastTurnShare(double step_turn) const noexcept {
  if (!(p_.max_step_turn > 0.0)) return 0.0;
  const double turn = std::min(1.0, std::fabs(step_turn) / p_.max_step_turn);
  return std::clamp((turn - p_.fast_turn_from) / (p_.fast_turn_full - p_.fast_turn_from), 0.0, 1.0);
}

double FootstepPlanner::doubleSupportShare(double vtheta) const noexcept {
  // The toe-out step of this turn rate turns by 2·|vθ|·T (desiredRelative); both steps of the stride share it.
  const double share = fastTurnShare(2.0 * vtheta * p_.step_duration);
  return p_.double_support_share + share * (p_.turn_double_support_share - p_.double_support_share);
}

double FootstepPlanner::stepBackward(double step_turn) const noexcept {
  // Only ever wider than max_step_backward: a box set wider for straight walking stays that wide turning.
  return p_.max_step_backward +
         fastTurnShare(step_turn) * std::max(0.0, p_.turn_step_backward - p_.max_step_backward);
}

Pose2 FootstepPlanner::limitStep(Side swing, const Pose2& rel, bool* clipped) const noexcept {
  return limitStep(swing, rel, 0.0, 0.0, clipped);
}

Pose2 FootstepPlanner::limitStep(Side swing, const Pose2& rel, double forward, double backward,
                                 bool* clipped) const noexcept {
  const double sg = sign(swing);
  bool changed = false;
  double x = rel.x, y = sg * rel.y, th = sg * rel.theta;
  if (!finite(rel)) {
    x = 0.0;
    y = p_.foot_separation;
    th = 0.0;
    changed = true;
  }
  const auto clampTo = [&changed](double v, double lo, double hi) {
    const double r = std::clamp(v, lo, hi);
    changed |= (r != v);
    return r;
  };
  th = clampTo(th, -p_.max_step_turn, p_.max_step_turn);
  // A reach beyond the box extends it; a smaller or non-finite one leaves the box's front and back.
  const double front = std::isfinite(forward) ? std::max(forward, p_.max_step_forward) : p_.max_step_forward;
  const double back = std::isfinite(backward) ? std::max(stepBackward(th), backward) : stepBackward(th);
  x = clampTo(x, -back, front);
  y = clampTo(y, p_.min_separation, p_.max_separation);
  if (requiredSeparation(x, th) > p_.max_separation) {
    // Even the widest step crosses: reduce the turn. th = 0 is always feasible (validated
    // foot_separation ≥ 2w + c), so bisection keeps a feasible `lo`. 40 halvings: < 1e-12 rad.
    double lo = 0.0, hi = th;
    for (int i = 0; i < 40; ++i) {
      const double mid = 0.5 * (lo + hi);
      if (requiredSeparation(x, mid) <= p_.max_separation) lo = mid;
      else hi = mid;
    }
    th = lo;
    changed = true;
  }
  const double need = requiredSeparation(x, th);
  if (y < need) {
    y = std::min(need, p_.max_separation);
    changed = true;
  }
  if (clipped) *clipped = changed;
  return Pose2{x, sg * y, sg * th};
}

Pose2 FootstepPlanner::relocateCurrentStep(double t_now, const Eigen::Vector2d& correction, double forward,
                                           double backward, bool* clipped) noexcept {
  if (clipped) *clipped = false;
  if (!std::isfinite(t_now) || !correction.allFinite() || plan_.empty()) return Pose2{};
  const std::size_t i = plan_.indexAt(t_now);
  Step& s = plan_.at(i);
  if (s.support == Support::Double || std::isinf(s.t_end)) return Pose2{};
  const Pose2 support = s.supportFoot();
  Pose2 rel = support.relative(s.planned_target);
  rel.x += correction.x();
  rel.y += correction.y();
  rel = limitStep(s.swingSide(), rel, forward, backward, clipped);
  s.swing_target = support.compose(rel);
  // Every later step starts from the moved foot: drop them, the next update() plans them again from it.
  plan_.truncate(i + 1);
  return rel;
}

void FootstepPlanner::stretchCurrentStep(double t_now, double extra) noexcept {
  if (!std::isfinite(t_now) || !std::isfinite(extra) || !(extra > 0.0) || plan_.empty()) return;
  const std::size_t i = plan_.indexAt(t_now);
  Step& s = plan_.at(i);
  if (std::isinf(s.t_end)) return;
  s.t_end += extra;
  s.stretch += extra;
  for (std::size_t j = i + 1; j < plan_.size(); ++j) {
    plan_.at(j).t_begin += extra;
    plan_.at(j).t_end += extra;  // +∞ stays +∞
  }
}

}  // namespace naowalk
