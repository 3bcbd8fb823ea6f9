#include "naowalk/zmp_reference.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace naowalk {

ZmpReference::ZmpReference() : ZmpReference(Parameters{}) {}

ZmpReference::ZmpReference(const Parameters& p) : p_(p) {
  // Limits: the Nao sole reaches ~0.039 m inward / 0.05 m outward, 0.10 m to the toe, 0.05 m to the heel
  // (nao-facts.md §3.1); a reference outside the sole cannot be realised.
  if (!(std::isfinite(p.lateral_inward_offset) && std::fabs(p.lateral_inward_offset) <= 0.04))
    throw std::invalid_argument("ZmpReference::Parameters::lateral_inward_offset must be in [-0.04, 0.04] m");
  if (!(std::isfinite(p.forward_offset) && p.forward_offset >= -0.05 && p.forward_offset <= 0.10))
    throw std::invalid_argument("ZmpReference::Parameters::forward_offset must be in [-0.05, 0.10] m");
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

Eigen::Vector2d ZmpReference::atIndex(const StepPlan& plan, std::size_t i, double t) const noexcept {
  if (plan.empty()) return Eigen::Vector2d::Zero();
  const Step& s = plan[i];
  const Eigen::Vector2d target = point(s);
  if (!(s.double_support > 0.0) || !(t < s.t_begin + s.double_support)) return target;
  // Inside the double-support share: linear transfer from where the ZMP was (previous step's point;
  // the feet midpoint if the plan keeps no previous step).
  Eigen::Vector2d from;
  if (i > 0) {
    from = point(plan[i - 1]);
  } else {
    Step mid = s;
    mid.support = Support::Double;
    from = point(mid);
  }
  double a = (t - s.t_begin) / s.double_support;
  if (!(a > 0.0)) a = 0.0;  // also NaN
  if (a > 1.0) a = 1.0;
  return from + a * (target - from);
}

Eigen::Vector2d ZmpReference::at(const StepPlan& plan, double t) const noexcept {
  if (std::isnan(t)) t = plan.empty() ? 0.0 : plan.front().t_begin;
  return atIndex(plan, plan.indexAt(t), t);
}

void ZmpReference::fill(const StepPlan& plan, double t0, double dt, std::size_t n, double* x_out,
                        double* y_out) const noexcept {
  if (!x_out || !y_out) return;
  const bool monotone = std::isfinite(t0) && std::isfinite(dt) && dt > 0.0;
  std::size_t idx = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = t0 + dt * static_cast<double>(i + 1);
    Eigen::Vector2d z;
    if (monotone) {
      // Same rule as StepPlan::indexAt (first step not yet ended at t), scanned incrementally.
      while (idx + 1 < plan.size() && !(t < plan[idx].t_end)) ++idx;
      z = atIndex(plan, idx, t);
    } else {
      z = at(plan, t);
    }
    x_out[i] = z.x();
    y_out[i] = z.y();
  }
}

}  // namespace naowalk
