// LegKinematics: FK spot checks, FK∘IK round trips (one leg and two legs with a shared HipYawPitch),
// the HipYawPitch blend policy and its residual, unreachable / garbage targets, no allocation.
#include "naowalk/leg_kinematics.hpp"
#include "naowalk/robot_model.hpp"

#include "allocation_counter.hpp"
#include "check.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

using namespace naowalk;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kLegLength = 0.085 + 0.1 + 0.1029 + 0.04519;  // torso origin → sole, straight leg

Joint legJoint(Side s, int i) {
  static constexpr Joint kL[6] = {Joint::LHipYawPitch, Joint::LHipRoll,     Joint::LHipPitch,
                                  Joint::LKneePitch,   Joint::LAnklePitch, Joint::LAnkleRoll};
  static constexpr Joint kR[6] = {Joint::LHipYawPitch, Joint::RHipRoll,     Joint::RHipPitch,
                                  Joint::RKneePitch,   Joint::RAnklePitch, Joint::RAnkleRoll};
  return s == Side::Left ? kL[i] : kR[i];
}

double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

/// Random angles within the joint limits. The knee is drawn from [0, max]: the analytic IK returns
/// the knee-forward branch (knee ≥ 0), and a negative knee (the Nao allows −0.09 rad) reaches the
/// same poses as some knee-forward configuration, which need not lie within the other limits.
LegAngles randomAngles(std::mt19937& rng, Side s) {
  double v[6];
  for (int i = 0; i < 6; ++i) {
    const JointLimit& l = jointLimit(legJoint(s, i));
    v[i] = uniform(rng, i == 3 ? 0.0 : l.min, l.max);
  }
  return {v[0], v[1], v[2], v[3], v[4], v[5]};
}

bool withinLimits(Side s, const LegAngles& a) {
  const double v[6] = {a.hip_yaw_pitch, a.hip_roll,    a.hip_pitch,
                       a.knee_pitch,    a.ankle_pitch, a.ankle_roll};
  for (int i = 0; i < 6; ++i) {
    const JointLimit& l = jointLimit(legJoint(s, i));
    if (!(v[i] >= l.min && v[i] <= l.max)) return false;
  }
  return true;
}

bool finite(const LegAngles& a) {
  return std::isfinite(a.hip_yaw_pitch) && std::isfinite(a.hip_roll) && std::isfinite(a.hip_pitch) &&
         std::isfinite(a.knee_pitch) && std::isfinite(a.ankle_pitch) && std::isfinite(a.ankle_roll);
}

/// Independent FK: the robot model's tree (robot_model.cpp), not LegKinematics::forward.
Eigen::Isometry3d modelSole(Side s, const LegAngles& a) {
  JointArray q{};
  LegKinematics::setLegAngles(q, s, a);
  return linkPose(q, s == Side::Left ? Link::LSole : Link::RSole);
}

double rotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

Eigen::Isometry3d pose(double x, double y, double z, double roll = 0, double pitch = 0,
                       double yaw = 0) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() << x, y, z;
  t.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  return t;
}

}  // namespace

TEST_CASE(fk_zero_pose_is_straight_leg_below_hip) {
  const LegKinematics lk;
  for (Side s : {Side::Left, Side::Right}) {
    const Eigen::Isometry3d t = lk.forward(s, LegAngles{});
    CHECK_NEAR(t.translation().x(), 0.0, 1e-15);
    CHECK_NEAR(t.translation().y(), sign(s) * 0.05, 1e-15);
    CHECK_NEAR(t.translation().z(), -0.085 - 0.1 - 0.1029 - 0.04519, 1e-15);
    CHECK_NEAR((t.linear() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-15);
  }
}

TEST_CASE(fk_hand_computed_knee_and_hip_yaw_pitch) {
  const LegKinematics lk;
  // Knee at 90°: the shank and foot point backwards (−x), the sole rotated by Ry(π/2).
  LegAngles a;
  a.knee_pitch = M_PI / 2;
  Eigen::Isometry3d t = lk.forward(Side::Left, a);
  CHECK_NEAR(t.translation().x(), -(0.1029 + 0.04519), 1e-12);
  CHECK_NEAR(t.translation().y(), 0.05, 1e-12);
  CHECK_NEAR(t.translation().z(), -0.085 - 0.1, 1e-12);
  CHECK_NEAR(t.linear()(0, 2), 1.0, 1e-12);  // sole z axis now points along +x

  // HipYawPitch alone, by Rodrigues on v = (0, 0, −L) about u = (0, 1/√2, ∓1/√2):
  // v' = (−L·sin a/√2, ±L(1 − cos a)/2, −L(1 + cos a)/2) relative to the hip (left +, right −):
  // the mirrored axes move both feet back and outward symmetrically.
  const double L = 0.1 + 0.1029 + 0.04519, h = 0.4;
  for (Side s : {Side::Left, Side::Right}) {
    LegAngles b;
    b.hip_yaw_pitch = h;
    t = lk.forward(s, b);
    CHECK_NEAR(t.translation().x(), -L * std::sin(h) / std::sqrt(2.0), 1e-12);
    CHECK_NEAR(t.translation().y(), sign(s) * (0.05 + L * (1 - std::cos(h)) / 2), 1e-12);
    CHECK_NEAR(t.translation().z(), -0.085 - L * (1 + std::cos(h)) / 2, 1e-12);
  }
  // A positive hip roll swings the left foot outward (+y) (src/sim/model/README.md §1.3).
  LegAngles c;
  c.hip_roll = 0.3;
  CHECK_NEAR(lk.forward(Side::Left, c).translation().y(), 0.05 + L * std::sin(0.3), 1e-12);
}

TEST_CASE(fk_agrees_with_robot_model_tree) {
  const LegKinematics lk;
  std::mt19937 rng(7);
  double worst = 0.0;
  for (int i = 0; i < 1000; ++i) {
    for (Side s : {Side::Left, Side::Right}) {
      const LegAngles a = randomAngles(rng, s);
      const Eigen::Isometry3d f = lk.forward(s, a), m = modelSole(s, a);
      worst = std::max(worst, (f.matrix() - m.matrix()).cwiseAbs().maxCoeff());
    }
  }
  CHECK_LT(worst, 1e-14);
}

TEST_CASE(single_leg_round_trip_10000_random_poses_per_leg) {
  const LegKinematics lk;
  std::mt19937 rng(12345);
  double max_pos = 0.0, max_rot = 0.0;
  int unreachable = 0;
  for (Side s : {Side::Left, Side::Right}) {
    for (int i = 0; i < 10000; ++i) {
      const LegAngles a = randomAngles(rng, s);
      const Eigen::Isometry3d target = modelSole(s, a);
      const LegKinematics::LegSolution sol = lk.inverse(s, target);
      const Eigen::Isometry3d got = modelSole(s, sol.angles);  // independent FK
      max_pos = std::max(max_pos, (got.translation() - target.translation()).norm());
      max_rot = std::max(max_rot, rotationAngle(got.linear(), target.linear()));
      unreachable += (sol.reachable && !sol.limited && withinLimits(s, sol.angles)) ? 0 : 1;
      CHECK_LE(sol.position_error, 1e-6);
    }
  }
  std::printf("    single leg, 2 x 10000 poses: max position error %.3g m, max rotation error %.3g rad\n",
              max_pos, max_rot);
  CHECK_LE(max_pos, 1e-6);
  CHECK_LE(max_rot, 1e-6);
  CHECK_EQ(unreachable, 0);
}

TEST_CASE(two_leg_round_trip_with_common_hip_yaw_pitch) {
  const LegKinematics lk;
  std::mt19937 rng(999);
  double max_pos = 0.0, max_rot = 0.0, max_hyp = 0.0, max_residual = 0.0;
  int bad = 0;
  for (int i = 0; i < 10000; ++i) {
    LegAngles l = randomAngles(rng, Side::Left), r = randomAngles(rng, Side::Right);
    r.hip_yaw_pitch = l.hip_yaw_pitch;  // one motor
    const Eigen::Isometry3d tl = modelSole(Side::Left, l), tr = modelSole(Side::Right, r);
    JointArray q{};
    q.fill(7.0);  // joints the solve must not touch
    const double w = uniform(rng, 0.0, 1.0);
    const LegKinematics::Solution sol = lk.inverse(tl, tr, w, q);
    const Eigen::Isometry3d gl = linkPose(q, Link::LSole), gr = linkPose(q, Link::RSole);
    max_pos = std::max({max_pos, (gl.translation() - tl.translation()).norm(),
                        (gr.translation() - tr.translation()).norm()});
    max_rot = std::max({max_rot, rotationAngle(gl.linear(), tl.linear()),
                        rotationAngle(gr.linear(), tr.linear())});
    max_hyp = std::max(max_hyp, std::fabs(q[index(Joint::LHipYawPitch)] - l.hip_yaw_pitch));
    max_residual = std::max(max_residual, sol.hip_yaw_pitch_residual);
    bad += (sol.reachable && !sol.limited) ? 0 : 1;
    bad += (q[0] == 7.0 && q[6] == 7.0 && q[18] == 7.0 && q[24] == 7.0) ? 0 : 1;
  }
  std::printf("    two legs, 10000 pose pairs: max position error %.3g m, max rotation error %.3g rad, "
              "max |hyp - true| %.3g rad, max residual %.3g rad\n",
              max_pos, max_rot, max_hyp, max_residual);
  CHECK_LE(max_pos, 1e-6);
  CHECK_LE(max_rot, 1e-6);
  CHECK_LE(max_hyp, 1e-6);
  CHECK_LE(max_residual, 1e-6);
  CHECK_EQ(bad, 0);
}

TEST_CASE(hip_yaw_pitch_blend_and_residual) {
  const LegKinematics lk;
  LegAngles l{0.3, 0.05, -0.5, 1.0, -0.5, -0.05};
  LegAngles r{-0.2, -0.05, -0.4, 0.9, -0.45, 0.05};
  const Eigen::Isometry3d tl = modelSole(Side::Left, l), tr = modelSole(Side::Right, r);
  CHECK_NEAR(lk.idealHipYawPitch(Side::Left, tl), 0.3, 1e-9);
  CHECK_NEAR(lk.idealHipYawPitch(Side::Right, tr), -0.2, 1e-9);

  for (double w : {0.0, 0.25, 0.5, 1.0}) {
    JointArray q{};
    const LegKinematics::Solution sol = lk.inverse(tl, tr, w, q);
    const double expected = w * 0.3 + (1 - w) * (-0.2);  // the documented blend
    CHECK_NEAR(sol.hip_yaw_pitch, expected, 1e-9);
    CHECK_NEAR(q[index(Joint::LHipYawPitch)], expected, 1e-9);
    CHECK_NEAR(sol.ideal_left, 0.3, 1e-9);
    CHECK_NEAR(sol.ideal_right, -0.2, 1e-9);
    CHECK(sol.reachable);
    // Each foot: position and sole normal exact; the only error is the yaw ψ about the sole normal,
    // and it equals the reported residual (checked by the independent FK).
    for (Side s : {Side::Left, Side::Right}) {
      const Eigen::Isometry3d target = s == Side::Left ? tl : tr;
      const Eigen::Isometry3d got = linkPose(q, s == Side::Left ? Link::LSole : Link::RSole);
      const LegKinematics::LegSolution& leg = s == Side::Left ? sol.left : sol.right;
      CHECK_LE((got.translation() - target.translation()).norm(), 1e-9);
      CHECK_LE(std::acos(std::min(1.0, got.linear().col(2).dot(target.linear().col(2)))), 1e-6);
      const Eigen::AngleAxisd err(got.linear().transpose() * target.linear());
      CHECK_NEAR(err.angle(), std::fabs(leg.yaw_residual), 1e-9);
      CHECK_NEAR(leg.rotation_error, std::fabs(leg.yaw_residual), 1e-9);
      if (err.angle() > 1e-6) CHECK_NEAR(std::fabs(err.axis().z()), 1.0, 1e-9);  // about sole z
    }
    CHECK_NEAR(sol.hip_yaw_pitch_residual,
               std::max(std::fabs(sol.left.yaw_residual), std::fabs(sol.right.yaw_residual)), 1e-15);
    // The support-leg ends of the blend are exact for that leg; elsewhere both feet carry a residual.
    if (w == 1.0) CHECK_LE(std::fabs(sol.left.yaw_residual), 1e-9);
    if (w == 0.0) CHECK_LE(std::fabs(sol.right.yaw_residual), 1e-9);
    if (w < 1.0) CHECK_GT(std::fabs(sol.left.yaw_residual), 0.05);
    if (w > 0.0) CHECK_GT(std::fabs(sol.right.yaw_residual), 0.05);
    std::printf("    w = %.2f: hyp %.4f, yaw residual left %.4f right %.4f rad\n", w, sol.hip_yaw_pitch,
                sol.left.yaw_residual, sol.right.yaw_residual);
  }
  // The overload without a weight uses Parameters::hip_yaw_pitch_blend.
  LegKinematics::Parameters p;
  p.hip_yaw_pitch_blend = 0.8;
  JointArray q{};
  CHECK_NEAR(LegKinematics(p).inverse(tl, tr, q).hip_yaw_pitch, 0.8 * 0.3 + 0.2 * (-0.2), 1e-9);
  // NaN weight → parameter; out-of-range weight → clamped.
  CHECK_NEAR(LegKinematics(p).inverse(tl, tr, kNaN, q).left_weight, 0.8, 0.0);
  CHECK_NEAR(lk.inverse(tl, tr, 3.0, q).hip_yaw_pitch, 0.3, 1e-9);
  CHECK_NEAR(lk.inverse(tl, tr, -3.0, q).hip_yaw_pitch, -0.2, 1e-9);
  CHECK_EQ(LegKinematics::leftWeightForSupport(Support::Left), 1.0);
  CHECK_EQ(LegKinematics::leftWeightForSupport(Support::Right), 0.0);
  CHECK_EQ(LegKinematics::leftWeightForSupport(Support::Double), 0.5);
}

TEST_CASE(blended_value_beyond_the_limit_is_clamped) {
  const LegKinematics lk;
  // A foot yawed so far that its ideal HipYawPitch lies beyond the −1.145 rad limit.
  const double y = 0.05;
  const Eigen::Isometry3d t = pose(0.0, y, -0.28, 0.0, 0.0, 1.6);
  const double ideal = lk.idealHipYawPitch(Side::Left, t);
  CHECK_LT(ideal, jointLimit(Joint::LHipYawPitch).min);
  const LegKinematics::LegSolution s = lk.inverse(Side::Left, t);
  CHECK(s.limited);
  CHECK(!s.reachable);
  CHECK_EQ(s.angles.hip_yaw_pitch, jointLimit(Joint::LHipYawPitch).min);
  CHECK(withinLimits(Side::Left, s.angles));
  CHECK_GT(s.rotation_error, 0.1);
}

TEST_CASE(too_far_target_is_pulled_onto_the_workspace) {
  const LegKinematics lk;
  for (Side s : {Side::Left, Side::Right}) {
    const Eigen::Isometry3d t = pose(0.0, sign(s) * 0.05, -1.0);
    const LegKinematics::LegSolution sol = lk.inverse(s, t);
    CHECK(!sol.reachable);
    CHECK(finite(sol.angles));
    CHECK(withinLimits(s, sol.angles));
    CHECK_NEAR(sol.angles.knee_pitch, 0.0, 1e-9);  // straight leg toward the target
    CHECK_NEAR(sol.angles.hip_pitch, 0.0, 1e-9);
    // Straight down: the sole stops at the full leg length, short of the target by the rest.
    CHECK_NEAR(sol.position_error, 1.0 - kLegLength, 1e-9);
    CHECK_NEAR(sol.rotation_error, 0.0, 1e-9);
  }
  // Diagonal: the leg points at the target.
  const Eigen::Isometry3d t = pose(0.5, 0.05, -0.5);
  const LegKinematics::LegSolution sol = lk.inverse(Side::Left, t);
  CHECK(!sol.reachable);
  const Eigen::Vector3d ankle = modelSole(Side::Left, sol.angles) * Eigen::Vector3d(0, 0, 0.04519);
  const Eigen::Vector3d hip(0, 0.05, -0.085);
  const Eigen::Vector3d want = (t * Eigen::Vector3d(0, 0, 0.04519) - hip).normalized();
  // Direction limited by the hip-pitch limit (−1.536 rad); it is reachable here (atan(0.5/0.37) ≈ 0.93).
  CHECK_NEAR((ankle - hip).normalized().dot(want), 1.0, 1e-9);
  CHECK_NEAR((ankle - hip).norm(), 0.2029, 1e-9);
}

TEST_CASE(too_close_and_rotated_beyond_limits_are_flagged_and_clamped) {
  const LegKinematics lk;
  const Eigen::Isometry3d cases[] = {
      pose(0.0, 0.05, -0.085 - 0.04519),            // ankle on the hip point
      pose(0.0, 0.05, -0.17),                       // closer than the knee limit allows
      pose(0.0, 0.05, -0.28, 1.2, 0.0, 0.0),        // rolled beyond the ankle and hip roll limits
      pose(0.0, 0.05, -0.28, 0.0, 2.5, 0.0),        // pitched far up
      pose(0.0, 0.05, -0.28, 0.0, 0.0, M_PI),       // turned around
      pose(0.0, 0.05, -0.28, M_PI, 0.0, 0.0),       // upside down
      pose(0.0, 0.05, 0.2),                         // above the hip
      pose(0.0, -0.3, -0.2),                        // far across the other leg
  };
  for (const Eigen::Isometry3d& t : cases) {
    for (Side s : {Side::Left, Side::Right}) {
      const LegKinematics::LegSolution sol = lk.inverse(s, t);
      CHECK(!sol.reachable);
      CHECK(finite(sol.angles));
      CHECK(withinLimits(s, sol.angles));
      CHECK(std::isfinite(sol.position_error) && std::isfinite(sol.rotation_error));
      CHECK(sol.position_error > 1e-4 || sol.rotation_error > 1e-4);  // it really is unreachable
    }
  }
}

TEST_CASE(non_finite_targets_give_the_straight_leg) {
  const LegKinematics lk;
  const double bad_values[] = {kNaN, kInf, -kInf};
  for (double bad : bad_values) {
    for (int entry = 0; entry < 12; ++entry) {
      Eigen::Isometry3d t = pose(0.0, 0.05, -0.28);
      t.matrix()(entry % 3, entry / 3) = bad;
      const LegKinematics::LegSolution sol = lk.inverse(Side::Left, t);
      CHECK(!sol.reachable);
      CHECK(sol.limited);
      CHECK_EQ(sol.angles.knee_pitch, 0.0);
      CHECK_EQ(sol.angles.hip_yaw_pitch, 0.0);
      CHECK_EQ(sol.position_error, kInf);
      // Two legs: the valid leg alone sets HipYawPitch and is solved exactly.
      const LegAngles r{0.2, -0.1, -0.4, 0.8, -0.4, 0.1};
      const Eigen::Isometry3d tr = modelSole(Side::Right, r);
      JointArray q{};
      const LegKinematics::Solution two = lk.inverse(t, tr, 0.5, q);
      CHECK(!two.reachable);
      CHECK_EQ(two.left_weight, 0.0);
      CHECK_NEAR(q[index(Joint::LHipYawPitch)], 0.2, 1e-9);
      CHECK(two.right.reachable);
      CHECK_LE(two.right.position_error, 1e-9);
      for (double v : q) CHECK(std::isfinite(v));
      CHECK_EQ(q[index(Joint::LKneePitch)], 0.0);
    }
  }
  JointArray q{};
  const Eigen::Isometry3d nan_pose = pose(kNaN, kNaN, kNaN);
  const LegKinematics::Solution both = lk.inverse(nan_pose, nan_pose, kNaN, q);
  CHECK(!both.reachable && both.limited);
  for (double v : q) CHECK_EQ(v, 0.0);
  // NaN angles in forward: treated as 0.
  const Eigen::Isometry3d f = lk.forward(Side::Left, LegAngles{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN});
  CHECK(f.matrix().allFinite());
  CHECK_NEAR(f.translation().z(), -kLegLength, 1e-15);
}

TEST_CASE(garbage_but_finite_targets_never_give_nan_or_out_of_limit_angles) {
  const LegKinematics lk;
  std::mt19937 rng(4242);
  int failures = 0;
  for (int i = 0; i < 5000; ++i) {
    Eigen::Isometry3d t;
    // Arbitrary (not even orthonormal) 3x4 matrices, and absurd magnitudes.
    const double mag = i % 10 == 0 ? 1e300 : 10.0;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 4; ++c) t.matrix()(r, c) = uniform(rng, -mag, mag);
    t.matrix().row(3) << 0, 0, 0, 1;
    JointArray q{};
    const LegKinematics::Solution sol = lk.inverse(t, t, uniform(rng, -1, 2), q);
    for (double v : q) failures += std::isfinite(v) ? 0 : 1;
    failures += withinLimits(Side::Left, sol.left.angles) ? 0 : 1;
    failures += withinLimits(Side::Right, sol.right.angles) ? 0 : 1;
    failures += std::isnan(sol.left.position_error) || std::isnan(sol.right.rotation_error) ||
                        std::isnan(sol.hip_yaw_pitch_residual)
                    ? 1
                    : 0;
  }
  CHECK_EQ(failures, 0);
}

TEST_CASE(parameters_are_validated) {
  LegKinematics::Parameters p;
  p.hip_yaw_pitch_blend = 1.5;
  CHECK_THROWS_WITH(LegKinematics{p}, std::invalid_argument, "hip_yaw_pitch_blend must be in [0, 1]");
  p = {};
  p.thigh_length = 0.0;
  CHECK_THROWS_WITH(LegKinematics{p}, std::invalid_argument, "thigh_length");
  p = {};
  p.tibia_length = kNaN;
  CHECK_THROWS_WITH(LegKinematics{p}, std::invalid_argument, "tibia_length");
  p = {};
  p.foot_height = -0.01;
  CHECK_THROWS_WITH(LegKinematics{p}, std::invalid_argument, "foot_height");
  p = {};
  p.hip_offset_y = 0.6;
  CHECK_THROWS_WITH(LegKinematics{p}, std::invalid_argument, "hip_offset_y must be in [0, 0.5]");
  p = {};
  p.hip_offset_z = -1.0;
  CHECK_THROWS_WITH(LegKinematics{p}, std::invalid_argument, "hip_offset_z");
  CHECK_NOTHROW(LegKinematics{});
}

TEST_CASE(inverse_does_not_allocate_and_timing_report) {
  const LegKinematics lk;
  const Eigen::Isometry3d tl = pose(0.02, 0.05, -0.29, 0.02, -0.03, 0.1);
  const Eigen::Isometry3d tr = pose(-0.03, -0.06, -0.30, -0.01, 0.02, -0.05);
  JointArray q{};
  double sink = 0.0;
  AllocationCounter::reset();
  for (int i = 0; i < 1000; ++i) {
    const LegKinematics::Solution s = lk.inverse(tl, tr, (i % 3) * 0.5, q);
    const LegKinematics::LegSolution one = lk.inverse(Side::Left, tl);
    const LegKinematics::LegSolution bad = lk.inverse(Side::Right, pose(kNaN, 0, 0));
    sink += s.hip_yaw_pitch_residual + one.position_error + bad.angles.knee_pitch + q[10];
  }
  CHECK_EQ(AllocationCounter::count(), 0);
  CHECK(std::isfinite(sink));

  // Informational timing (no assertion: unit tests make no timing claims).
  const int n = 20000;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) {
    Eigen::Isometry3d l = tl;
    l.translation().x() += 1e-6 * (i % 7);
    sink += lk.inverse(l, tr, 0.5, q).hip_yaw_pitch;
  }
  const auto t1 = std::chrono::steady_clock::now();
  std::printf("    two-leg IK: %.2f us per call (%.3g)\n",
              std::chrono::duration<double, std::micro>(t1 - t0).count() / n, sink);
}

NAOWALK_TEST_MAIN()
