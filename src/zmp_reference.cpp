#include "naowalk/zmp_reference.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace naowalk {

ZmpReference::ZmpReference() : ZmpReference(Parameters{}) {}

ZmpReference::ZmpReference(const Parameters& p) : p_(p) {
  // Limits: the Nao sole reaches ~0.039 m inward / 0.05 m outward, 0.10 m to the toe, 0.05 m to the heel
  // (src/sim/model/README.md §3.1); a reference outside the sole cannot be realised.
  if (!(std::isfinite(p.lateral_inward_offset) && std::fabs(p.lateral_inward_offset) <= 0.04))
    throw std::invalid_argument("ZmpReference::Parameters::lateral_inward_offset must be in [-0.04, 0.04] m");
  if (!(std::isfinite(p.forward_offset) && p.forward_offset >= -0.05 && p.forward_offset <= 0.10))
    throw std::invalid_argument("ZmpReference::Parameters::forward_offset must be in [-0.05, 0.10] m");
  if (!(std::isfinite(p.lead_time) && p.lead_time >= 0.0 && p.lead_time <= 0.2))
    throw std::invalid_argument("ZmpReference::Parameters::lead_time must be in [0, 0.2] s");
}

Support ZmpReference::phase(const Step& s, double t) noexcept {
  if (s.support == Support::Double) return Support::Double;
  return t < s.t_begin + s.double_support ? Support::Double : s.support;
}

Eigen::Vector2d ZmpReference::point(const Step& s) const noexcept {
  switch (s.support) {
    case Support::Left: return s.left.toParent({p_.forward_offset, -p_.lateral_inward_offset});
    case Support::Right: return s.right.toParent({p_.forward_offset, p_.lateral_inward_offset});
    case Support::Double: break;
  }
  return 0.5 * (s.left.toParent({p_.forward_offset, 0.0}) + s.right.toParent({p_.forward_offset, 0.0}));
}

namespace {

// Inside the double-support share of `s`: the linear transfer from `from` (where the ZMP was) to `target`.
Eigen::Vector2d transfer(const Step& s, const Eigen::Vector2d& from, const Eigen::Vector2d& target,
                         double t) noexcept {
  if (!(s.double_support > 0.0) || !(t < s.t_begin + s.double_support)) return target;
  double a = (t - s.t_begin) / s.double_support;
  if (!(a > 0.0)) a = 0.0;  // also NaN
  if (a > 1.0) a = 1.0;
  return from + a * (target - from);
}

}  // namespace

Eigen::Vector2d ZmpReference::transferOrigin(const StepPlan& plan, std::size_t i) const noexcept {
  // The previous step's point; the feet midpoint if the plan keeps no previous step.
  if (i > 0) return point(plan[i - 1]);
  Step mid = plan[i];
  mid.support = Support::Double;
  return point(mid);
}

Eigen::Vector2d ZmpReference::atIndex(const StepPlan& plan, std::size_t i, double t) const noexcept {
  if (plan.empty()) return Eigen::Vector2d::Zero();
  return transfer(plan[i], transferOrigin(plan, i), point(plan[i]), t);
}

Eigen::Vector2d ZmpReference::at(const StepPlan& plan, double t) const noexcept {
  if (std::isnan(t)) t = plan.empty() ? 0.0 : plan.front().t_begin;
  t += p_.lead_time;
  return atIndex(plan, plan.indexAt(t), t);
}

void ZmpReference::fill(const StepPlan& plan, double t0, double dt, std::size_t n, double* x_out,
                        double* y_out) const noexcept {
  if (!x_out || !y_out) return;
  const bool monotone = std::isfinite(t0) && std::isfinite(dt) && dt > 0.0;
  if (!monotone || plan.empty()) {
    for (std::size_t i = 0; i < n; ++i) {
      const Eigen::Vector2d z = at(plan, t0 + dt * static_cast<double>(i + 1));  // at() adds the lead
      x_out[i] = z.x();
      y_out[i] = z.y();
    }
    return;
  }
  // Step by step rather than sample by sample: the step index follows StepPlan::indexAt (first step not
  // yet ended at t), and each step's two ZMP points (a trigonometric transform each) are computed once.
  // The arithmetic per sample is that of transfer(), so the result equals at() bit for bit.
  std::size_t i = 0, idx = 0;
  while (i < n) {
    const double t_first = t0 + dt * static_cast<double>(i + 1) + p_.lead_time;
    while (idx + 1 < plan.size() && !(t_first < plan[idx].t_end)) ++idx;
    const Step& step = plan[idx];
    const bool last = idx + 1 == plan.size();
    const Eigen::Vector2d from = transferOrigin(plan, idx), target = point(step);
    for (; i < n; ++i) {
      const double t = t0 + dt * static_cast<double>(i + 1) + p_.lead_time;  // as at() adds it
      if (!last && !(t < step.t_end)) break;
      const Eigen::Vector2d z = transfer(step, from, target, t);
      x_out[i] = z.x();
      y_out[i] = z.y();
    }
  }
}

}  // namespace naowalk
