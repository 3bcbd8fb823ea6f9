#include "naowalk/joint_play_estimator.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace naowalk {
namespace {

void require(bool ok, const char* name, const char* limit) {
  if (!ok) throw std::invalid_argument(std::string("JointPlayEstimator::Parameters::") + name + " must be " + limit);
}
bool in(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

constexpr std::size_t kFirstLegJoint = index(Joint::LHipYawPitch);

}  // namespace

JointPlayEstimator::JointPlayEstimator() : JointPlayEstimator(Parameters{}) {}

JointPlayEstimator::JointPlayEstimator(const Parameters& p) : p_(p) {
  require(in(p.cycle_time, 1e-4, 0.1), "cycle_time", "in [0.0001, 0.1] s");
  require(in(p.worn_error, 0.0, 0.5) && p.worn_error > 0.0, "worn_error", "in (0, 0.5] rad");
  require(in(p.healthy_error, 0.0, p.worn_error) && p.healthy_error > 0.0, "healthy_error", "in (0, worn_error] rad");
  require(in(p.filter_time, p.cycle_time, 60.0), "filter_time", "in [cycle_time, 60] s");
  require(in(p.min_walk_time, 0.0, 60.0), "min_walk_time", "in [0, 60] s");
  require(p.max_delay_cycles >= 1 && p.max_delay_cycles <= kMaxDelayCycles, "max_delay_cycles",
          "in [1, 15] cycles");
  reset();
}

void JointPlayEstimator::reset() noexcept {
  for (LegAngles& a : history_) a.fill(0.0);
  head_ = 0;
  recorded_ = 0;
  filtered_.fill(0.0);
  weight_ = 0.0;
  out_ = Output{};
  out_.worn = p_.enabled && p_.assume_worn;
}

const JointPlayEstimator::Output& JointPlayEstimator::update(const JointArray& measured, bool walking) noexcept {
  // Every delay is compared from the same first sample on (a delay whose low-pass started later would look
  // better while it rises): nothing is counted before max_delay_cycles commands were recorded.
  if (!walking || recorded_ < p_.max_delay_cycles) return out_;
  LegAngles q;
  for (std::size_t j = 0; j < kLegJoints; ++j) {
    q[j] = measured[kFirstLegJoint + j];
    if (!std::isfinite(q[j])) return out_;  // a sensor fault: this cycle says nothing about the gears
  }
  // First-order low-pass per delay; the weight sum corrects the start-up bias (the estimate is the weighted
  // mean of the samples seen, not a ramp up from 0).
  const double a = p_.cycle_time / p_.filter_time;
  weight_ += a * (1.0 - weight_);
  double best = 0.0;
  int best_d = 0;
  const std::size_t n = history_.size();
  for (int d = 1; d <= p_.max_delay_cycles; ++d) {
    const LegAngles& c = history_[(head_ + n - static_cast<std::size_t>(d - 1)) % n];
    double s = 0.0;
    for (std::size_t j = 0; j < kLegJoints; ++j) s += std::fabs(q[j] - c[j]);
    double& f = filtered_[static_cast<std::size_t>(d)];
    f += a * (s / static_cast<double>(kLegJoints) - f);
    if (best_d == 0 || f < best) {
      best = f;
      best_d = d;
    }
  }
  out_.error = best / weight_;
  out_.delay_cycles = best_d;
  out_.walked_time += p_.cycle_time;
  // Disabled or assume_worn: the verdict reset() set stays.
  if (p_.enabled && !p_.assume_worn) {
    if (out_.walked_time >= p_.min_walk_time && out_.error > p_.worn_error) out_.worn = true;
    else if (out_.error < p_.healthy_error) out_.worn = false;
  }
  return out_;
}

void JointPlayEstimator::recordCommand(const JointArray& commanded) noexcept {
  head_ = (head_ + 1) % history_.size();
  for (std::size_t j = 0; j < kLegJoints; ++j) history_[head_][j] = commanded[kFirstLegJoint + j];
  if (recorded_ < static_cast<int>(history_.size())) ++recorded_;
}

}  // namespace naowalk
