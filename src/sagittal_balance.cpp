#include "naowalk/sagittal_balance.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace naowalk {
namespace {

void require(bool ok, const char* name, const char* limit) {
  if (!ok) throw std::invalid_argument(std::string("SagittalBalance::Parameters::") + name + " must be " + limit);
}
bool in(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }

}  // namespace

SagittalBalance::SagittalBalance() : SagittalBalance(Parameters{}) {}

SagittalBalance::SagittalBalance(const Parameters& p) : p_(p) {
  require(in(p.ankle_gain, -1.0, 1.0), "ankle_gain", "in [-1, 1] rad/(rad/s)");
  require(in(p.ankle_angle_gain, -2.0, 2.0), "ankle_angle_gain", "in [-2, 2] rad/rad");
  require(in(p.hip_gain, -1.0, 1.0), "hip_gain", "in [-1, 1] rad/(rad/s)");
  require(in(p.gyro_time_constant, 0.0, 1.0), "gyro_time_constant", "in [0, 1] s");
  require(in(p.max_offset, 0.0, 0.5), "max_offset", "in [0, 0.5] rad");
  require(in(p.push_gain_scale, 0.0, 10.0), "push_gain_scale", "in [0, 10]");
  require(in(p.push_hip_gain, 0.0, 10.0), "push_hip_gain", "in [0, 10] rad/rad");
  require(in(p.push_hip_max_offset, 0.0, 1.0), "push_hip_max_offset", "in [0, 1] rad");
}

SagittalBalance::Output SagittalBalance::update(const Input& in) noexcept {
  Output out;
  const bool ok = std::isfinite(in.pitch) && std::isfinite(in.pitch_rate) && std::isfinite(in.pitch_ref) &&
                  std::isfinite(in.dt) && in.dt > 0.0;
  if (ok) {
    // First-order low-pass, exact discretisation (τ = 0: no filter).
    const double a = p_.gyro_time_constant > 0.0 ? 1.0 - std::exp(-in.dt / p_.gyro_time_constant) : 1.0;
    filtered_ += a * (in.pitch_rate - filtered_);
  }
  out.filtered_rate = filtered_;
  if (!p_.enabled) return out;
  const double e = ok ? in.pitch - in.pitch_ref : 0.0;
  const double s = in.push_detected ? p_.push_gain_scale : 1.0;
  const double ankle = s * (p_.ankle_gain * filtered_ + p_.ankle_angle_gain * e);
  // The hip strategy (header): the pitch error itself, while a sagittal push is recovered.
  const double hip_limit = in.sagittal_push ? std::max(p_.max_offset, p_.push_hip_max_offset) : p_.max_offset;
  out.push_hip = in.sagittal_push ? std::clamp(p_.push_hip_gain * e, -p_.push_hip_max_offset, p_.push_hip_max_offset)
                                  : 0.0;
  const double hip = s * p_.hip_gain * filtered_ + out.push_hip;
  out.ankle = std::clamp(ankle, -p_.max_offset, p_.max_offset);
  out.hip = std::clamp(hip, -hip_limit, hip_limit);
  out.limited = out.ankle != ankle || out.hip != hip;
  return out;
}

}  // namespace naowalk
