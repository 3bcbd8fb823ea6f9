// naowalk — the Nao H25 (V5/V6) robot model: the one place the robot's numbers live.
//
// Link offsets, joint axes, the per-link mass table, the sole outline and the FSR positions, as
// constexpr data; plus forward kinematics of every link frame and the whole-body centre of mass.
// The leg IK (leg_kinematics.hpp), the MuJoCo model writer and the state estimator all read their
// numbers from here, so the simulated robot and the controller's model cannot drift apart.
//
// Sources. The numbers are facts of the real robot, collected with their public sources in the model
// fact sheet src/sim/model/README.md (cited below as "model facts §N"; §0 frames, §1.1–1.2 offsets and
// axes, §2.1–2.2 masses, §3.1–3.2 sole and FSRs). The table below names, for each constant of this
// header, its original public source, because the header is installed without the sheet. Short keys
// (ALD-…, URDF5, BH-…) are those of the sheet's Sources table, which gives the URL or the repository
// and commit; URDF5 = the Aldebaran-generated V5 URDF in github.com/ros-naoqi/nao_robot. Units: m, kg,
// kg·m², rad.
//
// | constant(s)                               | value                     | source (model facts)                          |
// |-------------------------------------------|---------------------------|-----------------------------------------------|
// | kNeckOffsetZ                              | 0.1265 m                  | §1.1 Aldebaran "H25 Links V3.3" (ALD-L33), ros-naoqi V5 URDF (URDF5) |
// | kShoulderOffsetY / Z                      | 0.098 / 0.100 m           | §1.1 ALD-L33, URDF5                           |
// | kUpperArmLength, kElbowOffsetY            | 0.105, 0.015 m            | §1.1 ALD-L33, URDF5                           |
// | kLowerArmLength, kHandOffsetX / Z         | 0.05595, 0.05775 / 0.01231 m | §1.1 ALD-L33, URDF5                        |
// | kHipOffsetY / Z                           | 0.050 / 0.085 m           | §1.1 ALD-L33, URDF5 (B-Human, NaoTH, rUNSWift agree) |
// | kThighLength, kTibiaLength                | 0.100, 0.1029 m           | §1.1 ALD-L33, URDF5                           |
// | kFootHeight                               | 0.04519 m (URDF: 0.04511) | §1.1 ALD-L33; NaoTH "checked for V6"; B-Human, HULKs |
// | kAccelerometerPosition                    | (−0.008, 0.00606, 0.027) m | §1.1 Aldebaran "Inertial unit" (ALD-IMU), URDF5, B-Human SimRobot (BH-SIM) |
// | HipYawPitch axes, one shared motor        | (0, 1/√2, ∓1/√2)          | §1.2 URDF5; Aldebaran "Body parts" (ALD-BP)   |
// | kLinks mass, CoM, inertia about the CoM   | V5 URDF values            | §2.1 URDF5 (B-Human's V6 model agrees, BH-SIM) |
// | kHeadV6Mass (UNCONFIRMED)                 | 0.65973 kg                | §2.2 B-Human V6 SimRobot model (BH-SIM)       |
// | kHeadV5Mass                               | 0.60533 kg                | §2.2 URDF5                                    |
// | kSole toe / heel (UNCONFIRMED, ±5 mm)     | 0.10 / 0.05 m             | §3.1 B-Human, HULKs, Nao Devils robot dimensions |
// | kSole outer / inner                       | 0.050 / 0.039 m           | §3.1 B-Human, HULKs (two teams agree)         |
// | kFsrPositions                             | see the array             | §3.2 Aldebaran "FSR" page (ALD-FSR14), URDF5  |
//
// Frames. The torso frame (x forward, y left, z up) has its origin 126.5 mm below HeadYaw, on the
// body mid-plane (model facts §0). Every link frame is the frame of the joint that moves the link; at
// the zero pose (straight legs, arms pointing forward) all link frames have the torso orientation
// (Aldebaran's convention, model facts §0). The sole frame sits kFootHeight below AnkleRoll, with the
// AnkleRoll orientation.
//
// HipYawPitch. LHipYawPitch and RHipYawPitch are one physical motor (LoLA index 7, model facts §1.2);
// the model drives both pelvis links with q[Joint::LHipYawPitch]. Their axes are mirrored,
// (0, +1/√2, −1/√2) left and (0, +1/√2, +1/√2) right, so one angle moves both legs symmetrically.
//
// Mass table. V5 Aldebaran-generated URDF values (model facts §2.1): mass, CoM in the link frame and
// inertia tensor ABOUT THE CoM in link-frame axes (URDF / MuJoCo `fullinertia` convention), except
// the head, which carries the V6 value (B-Human, model facts §2.2) — see kHeadV6Mass below.
#pragma once

#include "naowalk/types.hpp"

#include <Eigen/Geometry>

#include <array>
#include <cstddef>
#include <cstdint>

namespace naowalk {

namespace nao {

// ---- Link offsets [m] (model facts §1.1; identical for V3.3 … V6) ----
inline constexpr double kNeckOffsetZ = 0.1265;      ///< torso → HeadYaw (+z)
inline constexpr double kShoulderOffsetY = 0.098;   ///< torso → ShoulderPitch (±y)
inline constexpr double kShoulderOffsetZ = 0.100;   ///< torso → ShoulderPitch (+z)
inline constexpr double kUpperArmLength = 0.105;    ///< ShoulderRoll → ElbowYaw (+x)
inline constexpr double kElbowOffsetY = 0.015;      ///< ShoulderRoll → ElbowYaw (±y: +left, −right)
inline constexpr double kLowerArmLength = 0.05595;  ///< ElbowRoll → WristYaw (+x)
inline constexpr double kHandOffsetX = 0.05775;     ///< WristYaw → hand effector (+x)
inline constexpr double kHandOffsetZ = 0.01231;     ///< WristYaw → hand effector (−z)
inline constexpr double kHipOffsetY = 0.050;        ///< torso → HipYawPitch (±y)
inline constexpr double kHipOffsetZ = 0.085;        ///< torso → HipYawPitch (−z)
inline constexpr double kThighLength = 0.100;       ///< HipPitch → KneePitch (−z)
inline constexpr double kTibiaLength = 0.1029;      ///< KneePitch → AnklePitch (−z)
/// AnkleRoll → sole (−z). The V3.3+ value 45.19 mm (the ros-naoqi URDFs still carry 45.11 mm).
inline constexpr double kFootHeight = 0.04519;
/// The IMU's accelerometer in the torso frame (the simulated model's `imu_accel` site is the same point).
inline constexpr double kAccelerometerPosition[3] = {-0.008, 0.00606, 0.027};
inline Eigen::Vector3d accelerometerPosition() noexcept {
  return {kAccelerometerPosition[0], kAccelerometerPosition[1], kAccelerometerPosition[2]};
}
/// 1/√2: the HipYawPitch axis is inclined exactly 45° (the URDF prints it rounded as 0.707106).
inline constexpr double kInvSqrt2 = 0.70710678118654752440;

/// Height of the torso origin above the soles at the zero pose (straight legs): 0.33309 m.
inline constexpr double kZeroPoseTorsoHeight = kHipOffsetZ + kThighLength + kTibiaLength + kFootHeight;

// ---- Head mass variants (model facts §2.2) ----
/// V6 head [kg] as used in the table: B-Human's V6 model (0.65973 kg; their other file says 0.65937).
/// UNCONFIRMED: one team's value, no Aldebaran V6 masses page retrieved. The V6 head inertia is not
/// published at all; the table keeps the V5 head's inertia about the CoM.
inline constexpr double kHeadV6Mass = 0.65973;
inline constexpr double kHeadV5Mass = 0.60533;  ///< V5 head [kg] (URDF5), CoM (−1.12, 0, 52.58) mm

// ---- Sole outline (model facts §3.1), relative to the sole point, in the sole frame ----
/// Extents of the sole rectangle from the sole point [m]. The table values (toe 0.10, heel 0.05,
/// outer 0.050, inner 0.039) are the two-team consensus; toe and heel are UNCONFIRMED (±5 mm spread).
struct SoleGeometry {
  double toe;    ///< front edge, +x
  double heel;   ///< back edge, distance towards −x (positive number)
  double outer;  ///< outer edge distance (+y on the left foot, −y on the right foot)
  double inner;  ///< inner edge distance (−y on the left foot, +y on the right foot)
};
inline constexpr SoleGeometry kSole{0.10, 0.05, 0.050, 0.039};

/// The sole rectangle of one foot in its sole frame [m]; the right foot is the y-mirror of the left.
struct SoleRect {
  double x_min, x_max, y_min, y_max;
};
constexpr SoleRect soleRect(Side side) {
  return side == Side::Left ? SoleRect{-kSole.heel, kSole.toe, -kSole.inner, kSole.outer}
                            : SoleRect{-kSole.heel, kSole.toe, -kSole.outer, kSole.inner};
}

// ---- FSR positions (model facts §3.2, Aldebaran values; NOT the exact mirror for the right rear pair) ----
/// Position of one FSR in its foot's sole frame [m] (in the AnkleRoll frame: same x, y, z = −kFootHeight).
struct FsrPosition {
  double x, y;
};
/// In SensorFrame::fsr order: left FL, FR, RL, RR, then right FL, FR, RL, RR.
inline constexpr std::array<FsrPosition, 8> kFsrPositions{{
    {0.07025, 0.0299},    // LFoot FrontLeft
    {0.07025, -0.0231},   // LFoot FrontRight
    {-0.03025, 0.0299},   // LFoot RearLeft
    {-0.02965, -0.0191},  // LFoot RearRight
    {0.07025, 0.0231},    // RFoot FrontLeft
    {0.07025, -0.0299},   // RFoot FrontRight
    {-0.03025, 0.0191},   // RFoot RearLeft
    {-0.02965, -0.0299},  // RFoot RearRight
}};

}  // namespace nao

/// Every frame of the model, parents before children. The first kMassLinkCount entries carry mass
/// (the 25 URDF links); the rest are massless effector frames.
enum class Link : std::uint8_t {
  Torso = 0,
  Neck,       ///< HeadYaw
  Head,       ///< HeadPitch
  LShoulder,  ///< LShoulderPitch
  LBicep,     ///< LShoulderRoll
  LElbow,     ///< LElbowYaw
  LForeArm,   ///< LElbowRoll
  LWrist,     ///< LWristYaw (URDF l_wrist: the hand)
  RShoulder,
  RBicep,
  RElbow,
  RForeArm,
  RWrist,
  LPelvis,       ///< LHipYawPitch
  LHip,          ///< LHipRoll
  LThigh,        ///< LHipPitch
  LTibia,        ///< LKneePitch
  LAnklePitch,   ///< LAnklePitch
  LAnkle,        ///< LAnkleRoll (URDF l_ankle: the foot)
  RPelvis,       ///< RHipYawPitch, driven by q[LHipYawPitch]
  RHip,
  RThigh,
  RTibia,
  RAnklePitch,
  RAnkle,
  LSole,     ///< massless: kFootHeight below LAnkleRoll
  RSole,     ///< massless
  LGripper,  ///< massless: NAOqi arm effector (HandOffsetX, 0, −HandOffsetZ) from LWristYaw
  RGripper,  ///< massless
};
inline constexpr std::size_t kLinkCount = 29;
inline constexpr std::size_t kMassLinkCount = 25;

/// One frame of the kinematic tree and the rigid body attached to it.
struct LinkInfo {
  const char* name;        ///< URDF link name
  const char* joint_name;  ///< the joint whose frame this is ("" for the torso / fixed frames)
  Link parent;             ///< parent frame (the torso is its own parent)
  int joint;               ///< LoLA index of the driving angle, −1 if fixed (RPelvis: 7, the shared motor)
  std::array<double, 3> origin;  ///< joint origin in the parent frame at the zero pose [m]
  std::array<double, 3> axis;    ///< unit rotation axis in the parent (= own, at zero) frame
  double mass;                   ///< [kg]
  std::array<double, 3> com;     ///< centre of mass in this frame [m]
  std::array<double, 6> inertia; ///< about the CoM, this frame's axes: ixx iyy izz ixy ixz iyz [kg·m²]
};

namespace nao {
/// The model table, indexed by Link (model facts §1.1, §1.2, §2.1; head = V6, see kHeadV6Mass).
extern const std::array<LinkInfo, kLinkCount> kLinks;

/// Sum of kLinks masses [kg] (V5 table with the V6 head: 5.35961 kg).
double totalMassOfTable();
}  // namespace nao

/// The table entry of one link.
const LinkInfo& linkInfo(Link link) noexcept;

/// Poses of all kLinkCount frames relative to the torso, indexed by Link.
using LinkPoses = std::array<Eigen::Isometry3d, kLinkCount>;

/// Forward kinematics of one frame relative to the torso for the 25 joint angles `q` (LoLA order).
/// RHipYawPitch = q[LHipYawPitch]. Non-finite angles are treated as 0 (a defined result: the
/// caller's validity check, not this function, decides whether such a frame is usable).
/// Bounded work (≤ 8 joint transforms), no allocation.
Eigen::Isometry3d linkPose(const JointArray& q, Link link) noexcept;

/// Forward kinematics of every frame at once (one pass down the tree); cheaper than 29 linkPose calls.
void allLinkPoses(const JointArray& q, LinkPoses& out) noexcept;

/// Whole-robot centre of mass in the torso frame [m]: Σ mᵢ (pᵢ + Rᵢ cᵢ) / Σ mᵢ over the 25 links.
/// Same non-finite rule as linkPose. No allocation.
Eigen::Vector3d centerOfMass(const JointArray& q) noexcept;

/// Mass moment Σ mᵢ (pᵢ + Rᵢ cᵢ) [kg·m] in the torso frame over the table range [first, last]. Every link
/// of the range must have its parent inside the range or be a child of the torso (true for the upper
/// body Torso..RWrist and for the legs LPelvis..RAnkle). Lets a caller whose arms do not move recompute
/// only the legs: centerOfMass = (massMoment(upper) + massMoment(legs)) / totalMass(). No allocation.
Eigen::Vector3d massMoment(const JointArray& q, Link first, Link last) noexcept;

/// Total mass of the model [kg] (5.35961 kg: V5 URDF links with the V6 head).
double totalMass() noexcept;

/// Recommended default standing pose (within the V6 limits): feet parallel 0.1 m apart (sole points at
/// y = ±0.05 m), soles flat and parallel to the torso (torso upright), knees bent (1.1767 rad) so that
/// the whole-body CoM is 0.255 m above the soles — the paper's CoM height (§5) — and above the
/// midpoint of the sole points in x (sole points at x = +0.0174 m, z = −0.2981 m in the torso frame).
/// Arms hang at the sides, elbows slightly bent; head straight. Computed with LegKinematics from this
/// model; test_robot_model.cpp checks the CoM height and the foot placement.
JointArray standingPose() noexcept;

}  // namespace naowalk
