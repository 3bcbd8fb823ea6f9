#include "naowalk/step_location_controller.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace naowalk {
namespace {

void require(bool ok, const char* name, const char* limit) {
  if (!ok)
    throw std::invalid_argument(std::string("StepLocationController::Parameters::") + name + " must be " + limit);
}

bool finite(const Eigen::Vector2d& v) { return v.allFinite(); }

// The excess of |v| over the deadzone, with v's sign.
double beyond(double v, double deadzone) { return v > deadzone ? v - deadzone : (v < -deadzone ? v + deadzone : 0.0); }

}  // namespace

StepLocationController::StepLocationController() : StepLocationController(Parameters{}) {}

StepLocationController::StepLocationController(const Parameters& p) : p_(p) {
  require(std::isfinite(p.com_height) && p.com_height > 0.0, "com_height", "> 0 m");
  require(std::isfinite(p.gravity) && p.gravity > 0.0, "gravity", "> 0 m/s²");
  require(std::isfinite(p.gain) && p.gain >= 0.0 && p.gain <= 2.0, "gain", "in [0, 2]");
  require(std::isfinite(p.deadzone_sagittal) && p.deadzone_sagittal >= 0.0 && p.deadzone_sagittal <= 0.2,
          "deadzone_sagittal", "in [0, 0.2] m");
  require(std::isfinite(p.deadzone_lateral) && p.deadzone_lateral >= 0.0 && p.deadzone_lateral <= 0.2,
          "deadzone_lateral", "in [0, 0.2] m");
  require(std::isfinite(p.max_sagittal) && p.max_sagittal >= 0.0 && p.max_sagittal <= 0.2, "max_sagittal",
          "in [0, 0.2] m");
  require(std::isfinite(p.max_backward) && p.max_backward >= 0.0 && p.max_backward <= 0.2, "max_backward",
          "in [0, 0.2] m");
  require(std::isfinite(p.max_outward) && p.max_outward >= 0.0 && p.max_outward <= 0.2, "max_outward",
          "in [0, 0.2] m");
  require(std::isfinite(p.max_rate) && p.max_rate > 0.0 && p.max_rate <= 10.0, "max_rate", "in (0, 10] m/s");
  require(std::isfinite(p.window) && p.window >= 0.0 && p.window <= 1.0, "window", "in [0, 1] s");
  require(std::isfinite(p.com_shift) && p.com_shift >= 0.0 && p.com_shift <= 1.0, "com_shift", "in [0, 1]");
  require(std::isfinite(p.worn_com_shift) && p.worn_com_shift >= 0.0 && p.worn_com_shift <= 1.0, "worn_com_shift",
          "in [0, 1]");
  require(std::isfinite(p.push_error) && p.push_error > 0.0, "push_error", "> 0 m");
  require(std::isfinite(p.fast_turn_push_error) && p.fast_turn_push_error >= p.push_error, "fast_turn_push_error",
          ">= push_error");
  require(std::isfinite(p.after_switch) && p.after_switch >= 0.0 && p.after_switch <= 0.2, "after_switch",
          "in [0, 0.2] s");
  require(std::isfinite(p.bias_time) && p.bias_time >= 0.0 && p.bias_time <= 60.0, "bias_time", "in [0, 60] s");
  require(std::isfinite(p.push_reach) && p.push_reach >= 0.0 && p.push_reach <= 0.2, "push_reach", "in [0, 0.2] m");
  require(std::isfinite(p.push_reach_backward) && p.push_reach_backward >= 0.0 && p.push_reach_backward <= 0.2,
          "push_reach_backward", "in [0, 0.2] m");
  require(std::isfinite(p.inertial_trigger) && p.inertial_trigger >= 0.0 && p.inertial_trigger <= 1.0,
          "inertial_trigger", "in [0, 1] m");
  require(std::isfinite(p.push_lift) && p.push_lift >= 0.0 && p.push_lift <= 0.05, "push_lift", "in [0, 0.05] m");
  require(std::isfinite(p.push_lift_ratio) && p.push_lift_ratio >= 0.0 && p.push_lift_ratio <= 100.0,
          "push_lift_ratio", "in [0, 100]");
  omega_ = std::sqrt(p.gravity / p.com_height);
}

void StepLocationController::reset() noexcept {
  correction_.setZero();
  bias_ = 0.0;
  step_begin_ = -1.0;
  push_ = false;
  sagittal_ = false;
}

double StepLocationController::lift() const noexcept {
  // Push lift (header): proportional to the sagittal relocation, so it ramps and holds with it.
  if (!sagittal_ || !(p_.max_sagittal > 0.0)) return 0.0;
  return p_.push_lift * std::min(1.0, std::fabs(correction_.x()) / p_.max_sagittal);
}

StepLocationController::Output& StepLocationController::withState(Output& out) const noexcept {
  // What every cycle reports of the step's state, whichever way update() ends.
  out.correction = correction_;
  out.push_detected = push_;
  out.sagittal_push = push_ && sagittal_;
  out.lift = lift();
  return out;
}

StepLocationController::Output StepLocationController::update(const Input& in) noexcept {
  Output out;
  if (in.step_begin != step_begin_) {  // a new step is planned from its own target
    step_begin_ = in.step_begin;
    correction_.setZero();
    push_ = false;
    sagittal_ = false;
    inertial_ = false;
    out.changed = true;  // the previous step's correction is not this step's
  }
  const bool valid = finite(in.measured_com) && finite(in.measured_velocity) && finite(in.commanded_com) &&
                     finite(in.commanded_velocity) && std::isfinite(in.time_to_switch) &&
                     std::isfinite(in.cycle_time) && in.cycle_time > 0.0;
  // The slowly varying sagittal offset of the measured CoM (header: bias removal), along the support foot: the
  // lag it comes from points along the walk, which the robot turns with.
  const bool measuring = (in.measuring || in.active) && valid;
  if (measuring && p_.bias_time > 0.0 && !push_) {  // a detected push is no bias
    const double a = std::min(1.0, in.cycle_time / p_.bias_time);
    bias_ += a * (in.measured_com.x() - in.commanded_com.x() - bias_);
  }
  if (measuring) out.bias = bias_;
  if (!measuring || !(in.time_to_switch > -p_.after_switch) || in.time_to_switch > p_.window) {
    out.frozen = true;
    return withState(out);
  }
  // e = (ξ_measured − ξ_commanded)·e^{ωΔt}: the capture-point gap carried to the exchange (header).
  const Eigen::Vector2d xi_m = in.measured_com - Eigen::Vector2d(out.bias, 0.0) + in.measured_velocity / omega_;
  const Eigen::Vector2d xi_c = in.commanded_com + in.commanded_velocity / omega_;
  const double growth = std::exp(omega_ * std::clamp(in.time_to_switch, 0.0, 1.0));
  out.error = (xi_m - xi_c) * growth;
  // The outward correction reads the inertial lateral error once its outward part has passed inertial_trigger in this
  // step (header: "Inertial lateral error"); detection, the lift's verdict and the sagittal correction keep e.
  const double sign = in.swing_side == Side::Left ? 1.0 : -1.0;  // outward: +y for a left swing foot
  out.lateral_error = out.error.y();
  if (std::isfinite(in.inertial_lateral_velocity)) {
    const double inertial = (in.measured_com.y() + in.inertial_lateral_velocity / omega_ - xi_c.y()) * growth;
    inertial_ = inertial_ || sign * inertial > p_.inertial_trigger;
    if (inertial_) out.lateral_error = inertial;
  }
  const double f = std::isfinite(in.fast_turn) ? std::clamp(in.fast_turn, 0.0, 1.0) : 0.0;
  push_ = push_ || out.error.cwiseAbs().maxCoeff() > p_.push_error + f * (p_.fast_turn_push_error - p_.push_error);
  if (!in.active) {  // measuring only: the target stays where it is
    out.frozen = true;
    return withState(out);
  }

  Eigen::Vector2d want(p_.gain * beyond(out.error.x(), p_.deadzone_sagittal), 0.0);
  want.y() = sign * p_.gain * std::max(0.0, beyond(sign * out.lateral_error, p_.deadzone_lateral));
  const Eigen::Vector2d limit(want.x() < 0.0 ? p_.max_backward : p_.max_sagittal, p_.max_outward);
  for (int i = 0; i < 2; ++i) {
    if (std::fabs(want[i]) > limit[i]) {
      want[i] = std::copysign(limit[i], want[i]);
      out.saturated = true;
    }
    const double step = p_.max_rate * in.cycle_time;
    const double d = want[i] - correction_[i];
    if (std::fabs(d) > step) {
      want[i] = correction_[i] + std::copysign(step, d);
      out.rate_limited = true;
    }
  }
  // The push lift's direction test is made once, when the sagittal relocation starts, and kept for the step: tested
  // every cycle it flipped with the error's direction and the swing foot's command jumped by the lift.
  if (correction_.x() == 0.0 && want.x() != 0.0)
    sagittal_ = std::fabs(out.error.x()) >= p_.push_lift_ratio * std::fabs(out.error.y());
  out.changed = out.changed || want != correction_;
  correction_ = want;
  return withState(out);
}

}  // namespace naowalk
