#include "naowalk/swing_lift_adaptation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace naowalk {
namespace {

void require(bool ok, const char* name, const char* limit) {
  if (!ok) throw std::invalid_argument(std::string("SwingLiftAdaptation::Parameters::") + name + " must be " + limit);
}
bool in(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

}  // namespace

SwingLiftAdaptation::SwingLiftAdaptation() : SwingLiftAdaptation(Parameters{}) {}

SwingLiftAdaptation::SwingLiftAdaptation(const Parameters& p) : p_(p) {
  require(in(p.target_apex, 0.0, 0.1), "target_apex", "in [0, 0.1] m");
  require(in(p.engage_apex, 0.0, p.target_apex), "engage_apex", "in [0, target_apex] m");
  require(p.engage_steps >= 1 && p.engage_steps <= 100, "engage_steps", "in [1, 100]");
  require(in(p.gain, 0.0, 2.0), "gain", "in [0, 2]");
  require(in(p.max_extra, 0.0, 0.05), "max_extra", "in [0, 0.05] m");
  require(in(p.worn_extra, 0.0, 0.05), "worn_extra", "in [0, 0.05] m");
  reset();
}

void SwingLiftAdaptation::reset() noexcept {
  extra_.fill(0.0);
  low_steps_.fill(0);
  engaged_.fill(false);
  step_begin_ = std::numeric_limits<double>::quiet_NaN();
  apex_ = 0.0;
  measured_ = false;
  previous_measured_ = false;
  disturbed_ = false;
  last_apex_ = std::numeric_limits<double>::quiet_NaN();
  worn_ = 0.0;
}

void SwingLiftAdaptation::update(const Input& in) noexcept {
  if (!std::isfinite(in.step_begin)) return;  // no step to attribute the sample to
  if (in.step_begin != step_begin_) {  // a new step (step_begin_ is NaN after reset: unequal)
    if (measured_) {
      last_apex_ = apex_;
      // Counted: not the first step of a walk (previous_measured_), no push detected during it (header).
      if (p_.enabled && !disturbed_ && previous_measured_) {
        const std::size_t leg = index(swing_side_);
        low_steps_[leg] = apex_ < p_.engage_apex ? low_steps_[leg] + 1 : 0;
        engaged_[leg] = engaged_[leg] || low_steps_[leg] >= p_.engage_steps;
        double& e = extra_[leg];
        if (engaged_[leg]) e = std::clamp(e + p_.gain * (p_.target_apex - apex_), 0.0, p_.max_extra);
      }
    }
    step_begin_ = in.step_begin;
    swing_side_ = in.swing_side;
    previous_measured_ = measured_;
    measured_ = false;
    disturbed_ = false;
  }
  // The worn share may change while the swing foot is on the floor (before its swing), so the first step of a
  // walk lifts it already when the verdict comes in the double support before lift-off.
  if (!in.single_support) worn_ = p_.enabled && in.worn ? p_.worn_extra : 0.0;
  disturbed_ = disturbed_ || in.disturbed;
  if (in.single_support && std::isfinite(in.measured_height)) {
    apex_ = measured_ ? std::max(apex_, in.measured_height) : in.measured_height;
    measured_ = true;
  }
}

}  // namespace naowalk
