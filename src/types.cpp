#include "naowalk/types.hpp"

#include <algorithm>
#include <cmath>

namespace naowalk {
namespace {

constexpr const char* kNames[kJointCount] = {
    "HeadYaw",       "HeadPitch",     "LShoulderPitch", "LShoulderRoll", "LElbowYaw",
    "LElbowRoll",    "LWristYaw",     "LHipYawPitch",   "LHipRoll",      "LHipPitch",
    "LKneePitch",    "LAnklePitch",   "LAnkleRoll",     "RHipRoll",      "RHipPitch",
    "RKneePitch",    "RAnklePitch",   "RAnkleRoll",     "RShoulderPitch", "RShoulderRoll",
    "RElbowYaw",     "RElbowRoll",    "RWristYaw",      "LHand",         "RHand",
};

// V6 limits [rad] (src/sim/model/README.md §1.3: URDF5 radians; RKneePitch uses the V6 team value).
constexpr JointLimit kLimits[kJointCount] = {
    {-2.08567, 2.08567},     // HeadYaw
    {-0.671952, 0.514872},   // HeadPitch
    {-2.08567, 2.08567},     // LShoulderPitch
    {-0.314159, 1.32645},    // LShoulderRoll
    {-2.08567, 2.08567},     // LElbowYaw
    {-1.54462, -0.0349066},  // LElbowRoll
    {-1.82387, 1.82387},     // LWristYaw
    {-1.14529, 0.740718},    // LHipYawPitch (the shared motor)
    {-0.379435, 0.79046},    // LHipRoll
    {-1.53589, 0.48398},     // LHipPitch
    {-0.0923279, 2.11255},   // LKneePitch
    {-1.18944, 0.922581},    // LAnklePitch
    {-0.397761, 0.768992},   // LAnkleRoll
    {-0.79046, 0.379435},    // RHipRoll
    {-1.53589, 0.48398},     // RHipPitch
    {-0.103083, 2.120198},   // RKneePitch (V6)
    {-1.1863, 0.932006},     // RAnklePitch
    {-0.768992, 0.397761},   // RAnkleRoll
    {-2.08567, 2.08567},     // RShoulderPitch
    {-1.32645, 0.314159},    // RShoulderRoll
    {-2.08567, 2.08567},     // RElbowYaw
    {0.0349066, 1.54462},    // RElbowRoll
    {-1.82387, 1.82387},     // RWristYaw
    {0.0, 1.0},              // LHand (0 closed .. 1 open)
    {0.0, 1.0},              // RHand
};

}  // namespace

const char* jointName(Joint j) { return kNames[index(j)]; }

const JointLimit& jointLimit(Joint j) { return kLimits[index(j)]; }

bool clampToLimits(JointArray& q) {
  bool clamped = false;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const double v = std::clamp(q[i], kLimits[i].min, kLimits[i].max);
    clamped |= (v != q[i]);
    q[i] = v;
  }
  return clamped;
}

char supportLetter(Support s) {
  switch (s) {
    case Support::Left: return 'L';
    case Support::Right: return 'R';
    case Support::Double: return 'D';
  }
  return '?';
}

double wrapAngle(double a) {
  a = std::remainder(a, 2.0 * M_PI);  // [−π, π]
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

Eigen::Vector2d Pose2::toParent(const Eigen::Vector2d& local) const {
  const double c = std::cos(theta), s = std::sin(theta);
  return {x + c * local.x() - s * local.y(), y + s * local.x() + c * local.y()};
}

Eigen::Vector2d Pose2::toLocal(const Eigen::Vector2d& parent) const {
  const double c = std::cos(theta), s = std::sin(theta);
  const double dx = parent.x() - x, dy = parent.y() - y;
  return {c * dx + s * dy, -s * dx + c * dy};
}

Pose2 Pose2::compose(const Pose2& delta) const {
  const Eigen::Vector2d p = toParent(delta.position());
  return {p.x(), p.y(), wrapAngle(theta + delta.theta)};
}

Pose2 Pose2::relative(const Pose2& other) const {
  const Eigen::Vector2d p = toLocal(other.position());
  return {p.x(), p.y(), wrapAngle(other.theta - theta)};
}

}  // namespace naowalk
