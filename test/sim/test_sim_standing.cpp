// Standing: model mass and CoM, FSRs sum to m·g, IMU in raw LoLA conventions, coupled hip, no creep
// over 60 s with the fixed standing pose, and the model's kinematic frames.
#include "check.hpp"

#include "naowalk/sim/sim_robot.hpp"

#include <cmath>
#include <cstdio>

using namespace naowalk;
using namespace naowalk::sim;

namespace {
double fsrSum(const RawSensors& s) {
  double sum = 0.0;
  for (float f : s.fsr) sum += f;
  return sum;
}
double yaw(const Eigen::Isometry3d& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }
}  // namespace

TEST_CASE(mass_and_standing_com) {
  SimRobot robot(SimParameters().noiseless());
  // URDF5 link sums with the V6 head (src/sim/model/README.md §2.2: 5.305 kg V5 − 0.60533 + 0.65973 = 5.360 kg).
  CHECK_NEAR(robot.totalMass(), 5.35975, 1e-5);
  const GroundTruth t = robot.truth();
  std::printf("model mass %.5f kg, standing CoM (%.4f, %.4f, %.4f) m\n", robot.totalMass(), t.com.x(),
              t.com.y(), t.com.z());
  CHECK_GE(t.com.z(), 0.255);
  CHECK_LE(t.com.z(), 0.262);
  CHECK_NEAR(t.com.y(), 0.0, 0.002);
  // CoM over the feet, between heel (−0.05) and toe (+0.10) of the sole frames at x = 0.
  CHECK_GT(t.com.x(), -0.02);
  CHECK_LT(t.com.x(), 0.05);
  CHECK(t.foot_contact[0] && t.foot_contact[1]);
  CHECK(!t.fallen);
  CHECK_NEAR(t.foot_force[0] + t.foot_force[1], robot.totalMass() * 9.81, 0.01 * robot.totalMass() * 9.81);
}

TEST_CASE(fsr_sum_is_weight_and_reproduces_cop) {
  SimRobot robot(SimParameters().noiseless());
  const RawSensors& s = robot.sensors();
  const double m = robot.totalMass();
  std::printf("noiseless FSR sum %.4f kg (error %.3f %%)\n", fsrSum(s), 100.0 * (fsrSum(s) - m) / m);
  CHECK_NEAR(fsrSum(s), m, 0.02 * m);
  // Each foot carries about half; every sensor reads (the CoP is inside the FSR rectangle).
  for (int k = 0; k < 8; ++k) CHECK_GT(s.fsr[k], 0.2f);
  CHECK_NEAR(s.fsr[0] + s.fsr[1] + s.fsr[2] + s.fsr[3], 0.5 * m, 0.05 * m);
  // The FSR-weighted position (LoLA order FL, FR, RL, RR) is the foot's CoP: compare with the
  // ground-truth CoP of both feet (zmp) expressed via the sole frames.
  const double pos[2][4][2] = {
      {{0.07025, 0.0299}, {0.07025, -0.0231}, {-0.03025, 0.0299}, {-0.02965, -0.0191}},
      {{0.07025, 0.0231}, {0.07025, -0.0299}, {-0.03025, 0.0191}, {-0.02965, -0.0299}}};
  const GroundTruth t = robot.truth();
  Eigen::Vector2d cop = Eigen::Vector2d::Zero();
  double total = 0.0;
  for (int f = 0; f < 2; ++f)
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d p = t.sole[f] * Eigen::Vector3d(pos[f][k][0], pos[f][k][1], 0.0);
      cop += s.fsr[4 * f + k] * p.head<2>();
      total += s.fsr[4 * f + k];
    }
  cop /= total;
  std::printf("FSR CoP (%.4f, %.4f), true CoP (%.4f, %.4f)\n", cop.x(), cop.y(), t.zmp.x(), t.zmp.y());
  CHECK_NEAR(cop.x(), t.zmp.x(), 0.003);
  CHECK_NEAR(cop.y(), t.zmp.y(), 0.003);
}

TEST_CASE(imu_reports_raw_lola_conventions) {
  SimRobot robot(SimParameters().noiseless());
  const RawSensors& s = robot.sensors();
  CHECK_NEAR(s.accelerometer[2], -9.81, 0.05);  // gravity direction, not proper acceleration
  // Upright within the legs' gear play (1–1.4°, src/sim/sim_parameters.ini): measured 0.0105 rad forward.
  CHECK_NEAR(s.accelerometer[0], 0.0, 0.2);
  CHECK_NEAR(s.accelerometer[1], 0.0, 0.1);
  for (float g : s.gyroscope) CHECK_NEAR(g, 0.0, 0.02);  // residual sway after settling < 0.01 rad/s
  CHECK_NEAR(s.angles[0], 0.0, 0.01);
  CHECK_NEAR(s.angles[1], 0.0, 0.02);
  // Lean forward 0.1 rad at the ankles (soles flat, shanks tilt forward): AngleY > 0 and
  // accelerometer x ≈ +g·sin(pitch) (src/sim/model/README.md §4).
  JointArray lean = defaultStandingPose();
  lean[index(Joint::LAnklePitch)] -= 0.1;
  lean[index(Joint::RAnklePitch)] -= 0.1;
  robot.reset(lean);
  const GroundTruth t = robot.truth();
  const RawSensors& s2 = robot.sensors();
  const double pitch = std::asin(-t.torso.linear()(2, 0));
  CHECK_NEAR(pitch, 0.1, 0.03);  // plus the servo sag under the forward load
  CHECK(!t.fallen);
  CHECK_NEAR(s2.angles[1], pitch, 1e-4);
  std::printf("lean: pitch %.4f rad, AngleY %.4f, accelerometer x %.3f (g sin(pitch) = %.3f), z %.3f\n", pitch,
              s2.angles[1], s2.accelerometer[0], 9.81 * std::sin(pitch), s2.accelerometer[2]);
  CHECK_NEAR(s2.accelerometer[0], 9.81 * std::sin(pitch), 0.15);
  CHECK_NEAR(s2.accelerometer[2], -9.81 * std::cos(pitch), 0.1);
}

TEST_CASE(no_creep_over_60_s_and_fsr_sum_with_noise) {
  SimRobot robot{SimParameters()};  // defaults, noise on
  const GroundTruth t0 = robot.truth();
  const double m = robot.totalMass();
  double sum_avg = 0.0;
  const int cycles = static_cast<int>(std::lround(60.0 / robot.parameters().control_period));
  for (int k = 0; k < cycles; ++k) {
    robot.stepControlPeriod();
    if (k >= cycles - 100) sum_avg += fsrSum(robot.sensors()) / 100.0;
  }
  const GroundTruth t1 = robot.truth();
  const Eigen::Vector3d dp = t1.torso.translation() - t0.torso.translation();
  const double dyaw = yaw(t1.torso) - yaw(t0.torso);
  std::printf("creep over 60 s: dx %.3f mm, dy %.3f mm, dz %.3f mm, dyaw %.4f mrad; FSR sum %.4f kg (%.2f %%)\n",
              1e3 * dp.x(), 1e3 * dp.y(), 1e3 * dp.z(), 1e3 * dyaw, sum_avg, 100.0 * (sum_avg - m) / m);
  CHECK_NEAR(t1.time, 60.0, 1e-6);
  CHECK(!t1.fallen);
  CHECK_LT(dp.head<2>().norm(), 0.001);
  CHECK_LT(std::fabs(dp.z()), 0.001);
  CHECK_LT(std::fabs(dyaw), 0.001);
  CHECK_NEAR(sum_avg, m, 0.02 * m);
}

TEST_CASE(hip_yaw_pitch_is_one_motor) {
  SimRobot robot(SimParameters().noiseless());
  JointArray pose = defaultStandingPose();
  pose[index(Joint::LHipYawPitch)] = -0.3;
  JointArray stiff;
  stiff.fill(1.0);
  robot.setCommand(pose, stiff);
  for (int k = 0; k < 100; ++k) robot.stepControlPeriod();
  // The right joint follows through the equality constraint: the legs turn symmetrically, so the
  // soles are mirror images (yaw opposite, same x).
  const GroundTruth t = robot.truth();
  const Eigen::Isometry3d l = t.torso.inverse() * t.sole[0], r = t.torso.inverse() * t.sole[1];
  std::printf("HipYawPitch -0.3: sole yaw L %.4f R %.4f, x L %.4f R %.4f\n", yaw(l), yaw(r),
              l.translation().x(), r.translation().x());
  CHECK_NEAR(robot.sensors().position[index(Joint::LHipYawPitch)], -0.3, 0.03);
  CHECK_NEAR(l.translation().z(), r.translation().z(), 0.001);
  CHECK_NEAR(yaw(l), -yaw(r), 0.002);
  CHECK_GT(std::fabs(yaw(l)), 0.1);
  CHECK_NEAR(l.translation().x(), r.translation().x(), 0.002);
  CHECK_NEAR(l.translation().y(), -r.translation().y(), 0.002);
}

TEST_CASE(kinematic_frames_match_nao_dimensions) {
  // Zero pose, no settling: the sole sites sit exactly at the documented offsets (src/sim/model/README.md §1.1).
  SimParameters p = SimParameters().noiseless();
  p.settle_time = 0.0;
  SimRobot robot(p);
  JointArray zero{};
  zero[index(Joint::LElbowRoll)] = -0.1;
  zero[index(Joint::RElbowRoll)] = 0.1;
  robot.reset(zero);
  const Eigen::Isometry3d torso = robot.bodyPose("torso");
  const Eigen::Isometry3d l = torso.inverse() * robot.sitePose("l_sole");
  const Eigen::Isometry3d r = torso.inverse() * robot.sitePose("r_sole");
  const double z = -(0.085 + 0.100 + 0.1029 + 0.04519);
  CHECK_NEAR((l.translation() - Eigen::Vector3d(0.0, 0.05, z)).norm(), 0.0, 1e-9);
  CHECK_NEAR((r.translation() - Eigen::Vector3d(0.0, -0.05, z)).norm(), 0.0, 1e-9);
  CHECK_NEAR((l.linear() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-9);
  const Eigen::Isometry3d head = torso.inverse() * robot.bodyPose("Head");
  CHECK_NEAR((head.translation() - Eigen::Vector3d(0.0, 0.0, 0.1265)).norm(), 0.0, 1e-9);
  const Eigen::Isometry3d sh = torso.inverse() * robot.bodyPose("LShoulder");
  CHECK_NEAR((sh.translation() - Eigen::Vector3d(0.0, 0.098, 0.100)).norm(), 0.0, 1e-9);
  // Knee bent by 0.6 rad: the ankle moves on a circle of radius TibiaLength about the knee.
  JointArray bent = zero;
  bent[index(Joint::LKneePitch)] = 0.6;
  robot.reset(bent);
  const Eigen::Isometry3d thigh = robot.bodyPose("LThigh"), ankle = robot.bodyPose("l_ankle");
  const Eigen::Vector3d d = thigh.inverse() * ankle.translation() - Eigen::Vector3d(0.0, 0.0, -0.100);
  CHECK_NEAR(d.norm(), 0.1029, 1e-9);
  CHECK_NEAR(d.x(), -0.1029 * std::sin(0.6), 1e-9);  // shank tilts backwards for a positive knee angle
  CHECK_THROWS_WITH(robot.bodyPose("LKnee"), std::invalid_argument, "LKnee");
}

NAOWALK_TEST_MAIN()
