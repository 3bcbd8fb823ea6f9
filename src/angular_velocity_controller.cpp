#include "naowalk/angular_velocity_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace naowalk {
namespace {

void require(bool ok, const char* who, const char* name, const char* limit) {
  if (!ok) throw std::invalid_argument(std::string(who) + ": " + name + " must be " + limit);
}

bool finite(double v) { return std::isfinite(v); }

}  // namespace

// ---- LateralPhaseBounds ----

LateralPhaseBounds::LateralPhaseBounds() : LateralPhaseBounds(Parameters{}) {}

LateralPhaseBounds::LateralPhaseBounds(const Parameters& p) : params_(p) {
  const char* who = "LateralPhaseBounds";
  require(finite(p.com_height) && p.com_height > 0.0, who, "com_height", "finite and > 0 m");
  require(finite(p.gravity) && p.gravity > 0.0, who, "gravity", "finite and > 0 m/s^2");
  require(finite(p.outer_edge) && p.outer_edge >= 0.0 && p.outer_edge <= 0.2, who, "outer_edge",
          "in [0, 0.2] m");
  require(finite(p.inner_reach) && p.inner_reach > 0.0 && p.inner_reach <= 0.5, who, "inner_reach",
          "in (0, 0.5] m");
  require(finite(p.max_velocity) && p.max_velocity > 0.0, who, "max_velocity", "finite and > 0 m/s");
  omega_ = std::sqrt(p.gravity / p.com_height);
}

Eigen::Vector3d LateralPhaseBounds::clamp(const Eigen::Vector3d& state, double foot_y, Side side,
                                          PhaseBoundReport* report) const noexcept {
  PhaseBoundReport rep;
  if (!finite(foot_y)) foot_y = 0.0;
  const double s = sign(side);  // outward = +y on the left foot, −y on the right foot
  double y = state.x(), v = state.y(), a = state.z();
  if (!finite(y)) {
    y = foot_y;
    rep.position_clamped = true;
  }
  if (!finite(v)) {
    v = 0.0;
    rep.velocity_clamped = true;
  }
  if (!finite(a)) a = 0.0;

  // Outward coordinates relative to the support sole centre. A component already inside its bound (with
  // the same 1e-12 tolerance as contains()) is returned bit-exactly, so clamping is idempotent.
  constexpr double eps = 1e-12;
  const double u = s * (y - foot_y);
  const double ud = s * v;
  double uc = u;
  if (u > params_.outer_edge + eps || u < -params_.inner_reach - eps) {
    uc = std::clamp(u, -params_.inner_reach, params_.outer_edge);
    rep.position_clamped = true;
    rep.position_excess = s * (uc - u);
    y = foot_y + s * uc;
  }
  // Capture point u + u̇/ω inside [−inner_reach, outer_edge] ⇔ u̇ ∈ ω·[−inner_reach − u, outer_edge − u];
  // intersected with |u̇| ≤ max_velocity. Both intervals contain 0 once u is inside, so this is never empty.
  const double lo = std::max(-params_.max_velocity, omega_ * (-params_.inner_reach - uc));
  const double hi = std::min(params_.max_velocity, omega_ * (params_.outer_edge - uc));
  const double tol = (omega_ + 1.0) * eps;
  if (ud > hi + tol || ud < lo - tol) {
    const double udc = std::clamp(ud, lo, hi);
    rep.velocity_clamped = true;
    rep.velocity_excess = s * (udc - ud);
    v = s * udc;
  }
  if (report) *report = rep;
  return {y, v, a};
}

bool LateralPhaseBounds::contains(const Eigen::Vector3d& state, double foot_y, Side side) const noexcept {
  if (!state.allFinite() || !finite(foot_y)) return false;
  const double s = sign(side);
  const double u = s * (state.x() - foot_y), ud = s * state.y();
  const double xi = u + ud / omega_;
  constexpr double eps = 1e-12;
  return u <= params_.outer_edge + eps && u >= -params_.inner_reach - eps &&
         xi <= params_.outer_edge + eps && xi >= -params_.inner_reach - eps &&
         std::fabs(ud) <= params_.max_velocity + eps;
}

// ---- AngularVelocityController ----

AngularVelocityController::AngularVelocityController() : AngularVelocityController(Parameters{}) {}

AngularVelocityController::AngularVelocityController(const Parameters& p)
    : params_(p), bounds_(p.bounds) {
  const char* who = "AngularVelocityController";
  require(finite(p.gain) && p.gain >= 0.0 && p.gain <= 10.0, who, "gain", "in [0, 10] m/rad");
  require(finite(p.standing_gain) && p.standing_gain >= 0.0 && p.standing_gain <= 10.0, who, "standing_gain",
          "in [0, 10] m/rad");
  require(finite(p.max_offset) && p.max_offset >= 0.0 && p.max_offset <= 0.2, who, "max_offset",
          "in [0, 0.2] m");
  require(finite(p.rate_time) && p.rate_time >= 0.0 && p.rate_time <= 1.0, who, "rate_time", "in [0, 1] s");
  require(finite(p.walking_rate_time) && p.walking_rate_time >= 0.0 && p.walking_rate_time <= 1.0, who,
          "walking_rate_time", "in [0, 1] s");
  require(p.lag_cycles >= 0 && p.lag_cycles <= kMaxLag, who, "lag_cycles", "in [0, 32]");
  reset();
}

void AngularVelocityController::reset(const Eigen::Vector3d& state) noexcept {
  const Eigen::Vector3d s = state.allFinite() ? state : Eigen::Vector3d::Zero();
  history_.fill(s);
  head_ = 0;
}

AngularVelocityOutput AngularVelocityController::update(const AngularVelocityInput& in) noexcept {
  AngularVelocityOutput out;
  double theta = in.sole_angle;
  if (!finite(theta)) {
    theta = 0.0;  // no sole-angle information: no correction rather than a wrong one
    out.input_invalid = true;
  }
  Eigen::Vector3d state = in.com_state;
  if (!state.allFinite()) {
    out.input_invalid = true;
    for (int i = 0; i < 3; ++i)
      if (!finite(state(i))) state(i) = i == 0 ? (finite(in.support_y) ? in.support_y : 0.0) : 0.0;
  }

  // Lag line of the commanded state: history_[head_] is the newest entry.
  head_ = (head_ + 1) % (kMaxLag + 1);
  history_[static_cast<std::size_t>(head_)] = state;
  const int old = (head_ - params_.lag_cycles + (kMaxLag + 1)) % (kMaxLag + 1);
  out.delayed_state = history_[static_cast<std::size_t>(old)];

  // Eq. 7, y_c = −K_c θ, limited to max_offset, plus the phase lead τ_d θ̇ (header): the 40 ms lag and
  // the MPC's own response put the proportional yield half a rocking period late on the simulated robot;
  // the lead gives the FZMP shift the phase paper §4.1 describes.
  const double rate = finite(in.sole_angle_rate) ? in.sole_angle_rate : 0.0;
  const double lead = in.walking ? params_.walking_rate_time : params_.rate_time;
  const double gain = in.walking ? params_.gain : params_.standing_gain;
  out.raw_offset = in.enabled ? -gain * (theta + lead * rate) : 0.0;
  out.offset = std::clamp(out.raw_offset, -params_.max_offset, params_.max_offset);
  out.offset_limited = out.offset != out.raw_offset;

  Eigen::Vector3d fused = state;
  fused.x() += out.offset;
  out.fused_state = bounds_.clamp(fused, in.support_y, in.support, &out.bounds);
  return out;
}

}  // namespace naowalk
