// naowalk — shared vocabulary: joints (in LoLA order), sides, planar poses, sensor frames and commands.
//
// Everything inside the library is SI (m, s, rad, N). Conversions from the device's raw conventions
// (FSR in kg, accelerometer reporting the gravity direction, ...) happen at the device boundary only
// (naowalk::module), never here.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>

namespace naowalk {

inline constexpr double kGravity = 9.81;  ///< m/s², as in the paper and paper-notes.md

/// The 25 Nao joints, in LoLA array order (src/module/README.md). Index 7 is the single physical
/// HipYawPitch motor shared by both legs; there is no separate RHipYawPitch entry.
enum class Joint : std::uint8_t {
  HeadYaw = 0,
  HeadPitch,
  LShoulderPitch,
  LShoulderRoll,
  LElbowYaw,
  LElbowRoll,
  LWristYaw,
  LHipYawPitch,
  LHipRoll,
  LHipPitch,
  LKneePitch,
  LAnklePitch,
  LAnkleRoll,
  RHipRoll,
  RHipPitch,
  RKneePitch,
  RAnklePitch,
  RAnkleRoll,
  RShoulderPitch,
  RShoulderRoll,
  RElbowYaw,
  RElbowRoll,
  RWristYaw,
  LHand,
  RHand,
};

inline constexpr std::size_t kJointCount = 25;

/// Joint values indexed by `Joint` (LoLA order).
using JointArray = std::array<double, kJointCount>;

constexpr std::size_t index(Joint j) { return static_cast<std::size_t>(j); }

/// Nao name of a joint ("HeadYaw", ..., "RHand"); the LoLA/NAOqi spelling.
const char* jointName(Joint j);

/// Joint position limits [rad] (hands: 0..1), V6 values from src/sim/model/README.md §1.3.
struct JointLimit {
  double min;
  double max;
};
const JointLimit& jointLimit(Joint j);

/// Clamp every entry of `q` into its joint limit; returns true if anything had to be clamped.
bool clampToLimits(JointArray& q);

/// A foot or robot side. Left is +y in every frame we use.
enum class Side : std::uint8_t { Left = 0, Right = 1 };
constexpr Side other(Side s) { return s == Side::Left ? Side::Right : Side::Left; }
/// Index of per-foot arrays (left 0, right 1).
constexpr std::size_t index(Side s) { return static_cast<std::size_t>(s); }
/// +1 for the left side, −1 for the right side: the direction of "outward" along y.
constexpr double sign(Side s) { return s == Side::Left ? 1.0 : -1.0; }

/// Which feet carry the robot during a phase of the gait.
enum class Support : std::uint8_t { Left = 0, Right = 1, Double = 2 };
/// 'L', 'R' or 'D', as written in the pattern CSV.
char supportLetter(Support s);

/// A pose in the ground plane: position (x, y) [m] and yaw θ [rad].
struct Pose2 {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;

  Eigen::Vector2d position() const { return {x, y}; }
  /// Express a point given in this pose's frame in the parent frame.
  Eigen::Vector2d toParent(const Eigen::Vector2d& local) const;
  /// Express a point given in the parent frame in this pose's frame.
  Eigen::Vector2d toLocal(const Eigen::Vector2d& parent) const;
  /// This pose composed with a relative pose `delta` expressed in this pose's frame.
  Pose2 compose(const Pose2& delta) const;
  /// The pose `other` expressed in this pose's frame.
  Pose2 relative(const Pose2& other) const;
};

/// Wrap an angle to (−π, π].
double wrapAngle(double a);

/// One cycle's sensor input, SI units, torso frame for the IMU (x forward, y left, z up).
struct SensorFrame {
  double time = 0.0;                                  ///< s, device clock
  JointArray position{};                              ///< measured joint angles [rad], LoLA order
  JointArray stiffness{};                             ///< measured stiffness 0..1, LoLA order
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();     ///< angular velocity [rad/s], torso frame
  /// Proper acceleration [m/s²] in the torso frame: +9.81 along z when upright and still.
  Eigen::Vector3d accelerometer = Eigen::Vector3d(0.0, 0.0, kGravity);
  Eigen::Vector2d imu_angles = Eigen::Vector2d::Zero();  ///< IMU board's roll, pitch [rad]
  /// Foot pressure sensors [N]: left FL, FR, RL, RR, then right FL, FR, RL, RR.
  std::array<double, 8> fsr{};
};

/// One cycle's actuator output: 25 joint positions and stiffnesses in LoLA order.
struct MotorCommand {
  JointArray position{};   ///< rad (hands 0..1)
  JointArray stiffness{};  ///< 0..1
};

/// What the behaviour layer asks the walk for.
struct WalkRequest {
  enum class Mode : std::uint8_t {
    Stand,       ///< stop walking (finish the current step, close the feet) and stand
    WalkOnSpot,  ///< step in place
    Velocity,    ///< walk with (vx, vy, vtheta)
  };
  Mode mode = Mode::Stand;
  double vx = 0.0;      ///< m/s, forward
  double vy = 0.0;      ///< m/s, left
  double vtheta = 0.0;  ///< rad/s, counter-clockwise

  static WalkRequest stand() { return {}; }
  static WalkRequest walkOnSpot() { return {Mode::WalkOnSpot, 0.0, 0.0, 0.0}; }
  static WalkRequest velocity(double vx, double vy, double vtheta) {
    return {Mode::Velocity, vx, vy, vtheta};
  }
};

}  // namespace naowalk
