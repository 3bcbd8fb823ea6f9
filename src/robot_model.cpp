#include "naowalk/robot_model.hpp"

#include <algorithm>

#include <cmath>

namespace naowalk {
namespace nao {

namespace {
constexpr int kFixed = -1;
constexpr int J(Joint j) { return static_cast<int>(j); }
constexpr std::array<double, 3> kNoAxis{0.0, 0.0, 0.0};
constexpr std::array<double, 3> kX{1.0, 0.0, 0.0};
constexpr std::array<double, 3> kY{0.0, 1.0, 0.0};
constexpr std::array<double, 3> kZ{0.0, 0.0, 1.0};
constexpr std::array<double, 3> kZero3{0.0, 0.0, 0.0};
constexpr std::array<double, 6> kZero6{0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
}  // namespace

// src/sim/model/README.md §1.1 (offsets), §1.2 (leg axes), URDF5 nao_arms.xacro (arm axes: ShoulderPitch y,
// ShoulderRoll z, ElbowYaw x, ElbowRoll z, WristYaw x), §2.1 (mass, CoM, inertia about the CoM).
const std::array<LinkInfo, kLinkCount> kLinks{{
    {"torso", "", Link::Torso, kFixed, kZero3, kNoAxis, 1.04956, {-0.00413, 0.0, 0.04342},
     {3.0836e-03, 2.8835e-03, 1.5924e-03, 1.431e-05, -3.302e-05, -2.708e-05}},
    {"Neck", "HeadYaw", Link::Torso, J(Joint::HeadYaw), {0.0, 0.0, kNeckOffsetZ}, kZ, 0.07842,
     {-1e-05, 0.0, -0.02742}, {1.6032e-05, 1.7039e-05, 5.5337e-06, 1.570e-09, 3.163e-09, -5.295e-08}},
    // V6 head: mass and CoM from B-Human (UNCONFIRMED, src/sim/model/README.md §2.2); inertia: the V5 URDF head's.
    {"Head", "HeadPitch", Link::Neck, J(Joint::HeadPitch), kZero3, kY, kHeadV6Mass,
     {0.00109, 0.00146, 0.05719},
     {9.5777e-04, 8.1684e-04, 9.8498e-04, 8.788e-06, 5.337e-06, -2.996e-05}},
    // Left arm.
    {"LShoulder", "LShoulderPitch", Link::Torso, J(Joint::LShoulderPitch),
     {0.0, kShoulderOffsetY, kShoulderOffsetZ}, kY, 0.09304, {-0.00165, -0.02663, 0.00014},
     {1.8302e-05, 1.3901e-05, 2.0186e-05, 2.060e-06, 1.888e-09, -3.666e-07}},
    {"LBicep", "LShoulderRoll", Link::LShoulder, J(Joint::LShoulderRoll), kZero3, kZ, 0.15777,
     {0.02455, 0.00563, 0.0033},
     {8.7181e-05, 2.7471e-04, 2.4181e-04, -2.534e-05, -1.421e-05, 4.714e-07}},
    {"LElbow", "LElbowYaw", Link::LBicep, J(Joint::LElbowYaw), {kUpperArmLength, kElbowOffsetY, 0.0},
     kX, 0.06483, {-0.02744, 0.0, -0.00014},
     {5.5959e-06, 2.6618e-05, 2.7629e-05, 4.210e-09, 2.922e-07, -1.840e-09}},
    {"LForeArm", "LElbowRoll", Link::LElbow, J(Joint::LElbowRoll), kZero3, kZ, 0.07761,
     {0.02556, 0.00281, 0.00076},
     {2.4675e-05, 3.8384e-05, 3.5971e-05, 3.232e-06, 1.582e-06, 1.392e-07}},
    {"l_wrist", "LWristYaw", Link::LForeArm, J(Joint::LWristYaw), {kLowerArmLength, 0.0, 0.0}, kX,
     0.18533, {0.03434, -0.00088, 0.00308},
     {6.8648e-05, 1.3576e-04, 1.3323e-04, 1.155e-07, -2.873e-06, 2.675e-06}},
    // Right arm (y mirrored).
    {"RShoulder", "RShoulderPitch", Link::Torso, J(Joint::RShoulderPitch),
     {0.0, -kShoulderOffsetY, kShoulderOffsetZ}, kY, 0.09304, {-0.00165, 0.02663, 0.00014},
     {1.8302e-05, 1.3901e-05, 2.0186e-05, -2.060e-06, 1.888e-09, 3.666e-07}},
    {"RBicep", "RShoulderRoll", Link::RShoulder, J(Joint::RShoulderRoll), kZero3, kZ, 0.15777,
     {0.02455, -0.00563, 0.0033},
     {1.0340e-04, 2.7077e-04, 2.5453e-04, 5.488e-05, -1.326e-05, 9.167e-06}},
    {"RElbow", "RElbowYaw", Link::RBicep, J(Joint::RElbowYaw), {kUpperArmLength, -kElbowOffsetY, 0.0},
     kX, 0.06483, {-0.02744, 0.0, -0.00014},
     {5.5959e-06, 2.6618e-05, 2.7629e-05, 4.210e-09, 2.922e-07, -1.840e-09}},
    {"RForeArm", "RElbowRoll", Link::RElbow, J(Joint::RElbowRoll), kZero3, kZ, 0.07761,
     {0.02556, -0.00281, 0.00076},
     {2.4733e-05, 3.8472e-05, 3.5932e-05, -3.242e-06, 9.065e-07, -1.388e-07}},
    {"r_wrist", "RWristYaw", Link::RForeArm, J(Joint::RWristYaw), {kLowerArmLength, 0.0, 0.0}, kX,
     0.18533, {0.03434, 0.00088, 0.00308},
     {6.8648e-05, 1.3576e-04, 1.3323e-04, 1.132e-05, -2.873e-06, 3.680e-06}},
    // Left leg.
    {"LPelvis", "LHipYawPitch", Link::Torso, J(Joint::LHipYawPitch), {0.0, kHipOffsetY, -kHipOffsetZ},
     {0.0, kInvSqrt2, -kInvSqrt2}, 0.06981, {-0.00781, -0.01114, 0.02661},
     {2.3407e-05, 4.7636e-05, 4.9702e-05, 1.079e-06, -1.760e-06, 2.761e-06}},
    {"LHip", "LHipRoll", Link::LPelvis, J(Joint::LHipRoll), kZero3, kX, 0.14053,
     {-0.01549, 0.00029, -0.00515},
     {2.3844e-05, 6.0825e-05, 5.4369e-05, -6.536e-07, 7.129e-06, -2.141e-07}},
    {"LThigh", "LHipPitch", Link::LHip, J(Joint::LHipPitch), kZero3, kY, 0.38968,
     {0.00138, 0.00221, -0.05373},
     {5.0984e-04, 4.6536e-04, 3.0110e-04, 2.113e-06, 5.641e-05, -7.910e-06}},
    {"LTibia", "LKneePitch", Link::LThigh, J(Joint::LKneePitch), {0.0, 0.0, -kThighLength}, kY,
     0.30142, {0.00453, 0.00225, -0.04936},
     {4.4617e-04, 3.8808e-04, 1.8552e-04, 3.706e-06, -3.090e-05, 6.020e-06}},
    {"LAnklePitch", "LAnklePitch", Link::LTibia, J(Joint::LAnklePitch), {0.0, 0.0, -kTibiaLength}, kY,
     0.13416, {0.00045, 0.00029, 0.00685},
     {3.2203e-05, 6.7943e-05, 5.4827e-05, -8.832e-09, 4.275e-06, 2.848e-07}},
    {"l_ankle", "LAnkleRoll", Link::LAnklePitch, J(Joint::LAnkleRoll), kZero3, kX, 0.17184,
     {0.02542, 0.0033, -0.03239},
     {8.7291e-05, 3.5302e-04, 4.1285e-04, 8.719e-06, -2.106e-06, 3.735e-07}},
    // Right leg (y mirrored; the HipYawPitch axis mirrored, same motor angle).
    {"RPelvis", "RHipYawPitch", Link::Torso, J(Joint::LHipYawPitch), {0.0, -kHipOffsetY, -kHipOffsetZ},
     {0.0, kInvSqrt2, kInvSqrt2}, 0.06981, {-0.00781, 0.01114, 0.02661},
     {3.1877e-05, 5.1836e-05, 5.3966e-05, -1.072e-06, -1.773e-06, -7.007e-06}},
    {"RHip", "RHipRoll", Link::RPelvis, J(Joint::RHipRoll), kZero3, kX, 0.14053,
     {-0.01549, -0.00029, -0.00515},
     {2.3848e-05, 6.0824e-05, 5.4373e-05, 6.121e-07, 7.102e-06, 2.124e-07}},
    {"RThigh", "RHipPitch", Link::RHip, J(Joint::RHipPitch), kZero3, kY, 0.38968,
     {0.00138, -0.00221, -0.05373},
     {5.1061e-04, 4.6650e-04, 3.0133e-04, -2.028e-06, 5.699e-05, 7.096e-06}},
    {"RTibia", "RKneePitch", Link::RThigh, J(Joint::RKneePitch), {0.0, 0.0, -kThighLength}, kY,
     0.30142, {0.00453, -0.00225, -0.04936},
     {4.4692e-04, 3.8771e-04, 1.8374e-04, -3.969e-06, -3.940e-05, -5.000e-06}},
    {"RAnklePitch", "RAnklePitch", Link::RTibia, J(Joint::RAnklePitch), {0.0, 0.0, -kTibiaLength}, kY,
     0.13416, {0.00045, -0.00029, 0.00685},
     {3.2202e-05, 6.7988e-05, 5.4875e-05, 4.683e-08, 4.288e-06, -2.711e-07}},
    {"r_ankle", "RAnkleRoll", Link::RAnklePitch, J(Joint::RAnkleRoll), kZero3, kX, 0.17184,
     {0.02542, -0.0033, -0.03239},
     {8.7151e-05, 3.5216e-04, 4.1213e-04, -8.540e-06, -2.352e-06, -4.817e-07}},
    // Massless effector frames.
    {"l_sole", "", Link::LAnkle, kFixed, {0.0, 0.0, -kFootHeight}, kNoAxis, 0.0, kZero3, kZero6},
    {"r_sole", "", Link::RAnkle, kFixed, {0.0, 0.0, -kFootHeight}, kNoAxis, 0.0, kZero3, kZero6},
    {"l_gripper", "", Link::LWrist, kFixed, {kHandOffsetX, 0.0, -kHandOffsetZ}, kNoAxis, 0.0, kZero3,
     kZero6},
    {"r_gripper", "", Link::RWrist, kFixed, {kHandOffsetX, 0.0, -kHandOffsetZ}, kNoAxis, 0.0, kZero3,
     kZero6},
}};

double totalMassOfTable() {
  double m = 0.0;
  for (const LinkInfo& l : kLinks) m += l.mass;
  return m;
}

}  // namespace nao

namespace {

const double kTotalMass = nao::totalMassOfTable();

// The frame of `info` relative to its parent frame: translate to the joint origin, then rotate
// about the joint axis by the joint angle (zero-pose frames all share the torso orientation).
Eigen::Isometry3d localTransform(const LinkInfo& info, const JointArray& q) noexcept {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(info.origin[0], info.origin[1], info.origin[2]);
  if (info.joint >= 0) {
    const double a = q[static_cast<std::size_t>(info.joint)];
    const double angle = std::isfinite(a) ? a : 0.0;  // defined result for garbage input
    t.linear() =
        Eigen::AngleAxisd(angle, Eigen::Vector3d(info.axis[0], info.axis[1], info.axis[2]))
            .toRotationMatrix();
  }
  return t;
}

constexpr std::size_t idx(Link l) { return static_cast<std::size_t>(l); }

}  // namespace

const LinkInfo& linkInfo(Link link) noexcept { return nao::kLinks[idx(link)]; }

Eigen::Isometry3d linkPose(const JointArray& q, Link link) noexcept {
  // Walk up to the torso (depth ≤ 8), then compose from the torso down.
  std::array<std::size_t, 10> chain{};
  std::size_t n = 0;
  for (std::size_t i = idx(link); i != idx(Link::Torso) && n < chain.size();
       i = idx(nao::kLinks[i].parent)) {
    chain[n++] = i;
  }
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  while (n > 0) pose = pose * localTransform(nao::kLinks[chain[--n]], q);
  return pose;
}

void allLinkPoses(const JointArray& q, LinkPoses& out) noexcept {
  out[0] = Eigen::Isometry3d::Identity();
  // The table lists parents before children, so one forward pass suffices.
  for (std::size_t i = 1; i < kLinkCount; ++i) {
    const LinkInfo& info = nao::kLinks[i];
    out[i] = out[idx(info.parent)] * localTransform(info, q);
  }
}

namespace {

/// Rotation by `angle` about a unit axis: elementary rotations for the coordinate axes (every Nao joint but
/// HipYawPitch), Rodrigues otherwise. One sincos each; this is the hot path of the torso placement.
Eigen::Matrix3d axisRotation(const std::array<double, 3>& axis, double angle) noexcept {
  const double c = std::cos(angle), s = std::sin(angle);
  Eigen::Matrix3d R;
  if (axis[0] == 1.0 && axis[1] == 0.0 && axis[2] == 0.0) {
    R << 1, 0, 0, 0, c, -s, 0, s, c;
  } else if (axis[0] == 0.0 && axis[1] == 1.0 && axis[2] == 0.0) {
    R << c, 0, s, 0, 1, 0, -s, 0, c;
  } else if (axis[0] == 0.0 && axis[1] == 0.0 && axis[2] == 1.0) {
    R << c, -s, 0, s, c, 0, 0, 0, 1;
  } else {
    const Eigen::Vector3d a(axis[0], axis[1], axis[2]);
    Eigen::Matrix3d K;
    K << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
    R = Eigen::Matrix3d::Identity() + s * K + (1.0 - c) * K * K;
  }
  return R;
}

}  // namespace

Eigen::Vector3d massMoment(const JointArray& q, Link first, Link last) noexcept {
  const std::size_t begin = idx(first), end = std::min(idx(last) + 1, kMassLinkCount);
  // Frames as rotation + translation (cheaper than 4×4 products); only [begin, end) is filled, and a
  // parent outside the range is the torso (identity).
  std::array<Eigen::Matrix3d, kMassLinkCount> R;
  std::array<Eigen::Vector3d, kMassLinkCount> p;
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
  for (std::size_t i = begin; i < end; ++i) {
    const LinkInfo& info = nao::kLinks[i];
    const std::size_t parent = idx(info.parent);
    const Eigen::Vector3d origin(info.origin[0], info.origin[1], info.origin[2]);
    Eigen::Matrix3d local = Eigen::Matrix3d::Identity();
    if (info.joint >= 0) {
      const double a = q[static_cast<std::size_t>(info.joint)];
      local = axisRotation(info.axis, std::isfinite(a) ? a : 0.0);  // same non-finite rule as linkPose
    }
    if (i == idx(Link::Torso)) {
      R[i].setIdentity();
      p[i].setZero();
    } else if (parent < begin) {  // child of the torso, which is outside the range
      R[i] = local;
      p[i] = origin;
    } else {
      R[i] = R[parent] * local;
      p[i] = p[parent] + R[parent] * origin;
    }
    weighted += info.mass * (p[i] + R[i] * Eigen::Vector3d(info.com[0], info.com[1], info.com[2]));
  }
  return weighted;
}

Eigen::Vector3d centerOfMass(const JointArray& q) noexcept {
  return massMoment(q, Link::Torso, Link::RAnkle) / kTotalMass;
}

double totalMass() noexcept { return kTotalMass; }

JointArray standingPose() noexcept {
  // Legs: LegKinematics::inverse for soles at (0.017424, ±0.05, −0.298079) m in the torso frame,
  // flat and parallel to the torso, iterated until the CoM is 0.255 m above the soles (the paper's
  // CoM height, §5) and above the sole points in x. Arms: hanging at the sides, elbows slightly bent.
  JointArray q{};
  auto set = [&q](Joint j, double v) { q[index(j)] = v; };
  set(Joint::LShoulderPitch, 1.45);
  set(Joint::LShoulderRoll, 0.2);
  set(Joint::LElbowYaw, -1.2);
  set(Joint::LElbowRoll, -0.4);
  set(Joint::RShoulderPitch, 1.45);
  set(Joint::RShoulderRoll, -0.2);
  set(Joint::RElbowYaw, 1.2);
  set(Joint::RElbowRoll, 0.4);
  set(Joint::LHipPitch, -0.701311);
  set(Joint::LKneePitch, 1.176722);
  set(Joint::LAnklePitch, -0.475411);
  set(Joint::RHipPitch, -0.701311);
  set(Joint::RKneePitch, 1.176722);
  set(Joint::RAnklePitch, -0.475411);
  return q;
}

}  // namespace naowalk
