// Tests of StateEstimator on synthetic IMU/FSR signals: static tilt with gyro bias, rocking about the sole
// edge (the accelerometer sees the body's own acceleration), the lagged sole angle and its flat-contact
// zero reset, FSR hysteresis, the CoM transformation, NaN bursts and a stuck IMU.
#include <naowalk/state_estimator.hpp>

#include "allocation_counter.hpp"
#include "check.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

using namespace naowalk;

namespace {

constexpr double kT = 0.01;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kHalfDegree = 0.5 * M_PI / 180.0;

struct Noise {
  std::mt19937 rng{42};
  std::normal_distribution<double> n{0.0, 1.0};
  double operator()(double sigma) { return sigma * n(rng); }
};

// IMU of a torso with constant pitch and roll(t), rotating about a pivot `lever` m below the IMU along
// the torso z axis (lever = 0: rotation about the IMU itself). Gyro bias and white noise added.
void synthImu(SensorFrame& f, double roll, double roll_rate, double roll_acc, double pitch, double lever,
              const Eigen::Vector3d& bias, Noise& noise, double gyro_sigma = 0.003, double acc_sigma = 0.05) {
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  // IMU position p = Rx(roll)·(0, 0, L) for pitch = 0; its world acceleration (used with pitch = 0 only).
  const double c = std::cos(roll), s = std::sin(roll);
  const Eigen::Vector3d a_world(0.0, -lever * (c * roll_acc - s * roll_rate * roll_rate),
                                -lever * (s * roll_acc + c * roll_rate * roll_rate));
  f.accelerometer = R.transpose() * (a_world + Eigen::Vector3d(0, 0, kGravity));
  for (int i = 0; i < 3; ++i) f.accelerometer(i) += noise(acc_sigma);
  f.gyro = Eigen::Vector3d(roll_rate, 0.0, 0.0) + bias;  // rotation about x only: body rate = roll rate
  for (int i = 0; i < 3; ++i) f.gyro(i) += noise(gyro_sigma);
}

// Both feet flat on the ground, ~26 N each, all sensors loaded.
void flatFeet(SensorFrame& f) {
  for (double& v : f.fsr) v = 6.5;
}
// Left foot on its outer edge only (outer sensors FL, RL loaded), right foot in the air.
void leftOuterEdge(SensorFrame& f) {
  f.fsr = {{20.0, 0.0, 20.0, 0.0, 0.0, 0.0, 0.0, 0.0}};
}

EstimatorInput standingInput() {
  EstimatorInput in;
  in.standing = true;
  in.double_support = true;
  return in;
}

}  // namespace

TEST_CASE(static_tilt_with_gyro_bias) {
  StateEstimator est;
  Noise noise;
  const Eigen::Vector3d bias(0.02, -0.015, 0.01);
  SensorFrame f;
  flatFeet(f);
  const EstimatorInput in = standingInput();
  double max_roll = 0.0, max_pitch = 0.0;
  for (int k = 0; k < 800; ++k) {
    f.time = k * kT;
    synthImu(f, 0.1, 0.0, 0.0, -0.05, 0.0, bias, noise);
    const EstimatedState& s = est.update(f, in);
    if (k >= 700) {
      max_roll = std::max(max_roll, std::fabs(s.roll - 0.1));
      max_pitch = std::max(max_pitch, std::fabs(s.pitch + 0.05));
    }
  }
  std::printf("  static tilt: max |roll error| %.4f deg, |pitch error| %.4f deg, bias error %.2e rad/s\n",
              max_roll * 180 / M_PI, max_pitch * 180 / M_PI, (est.state().gyro_bias - bias).norm());
  CHECK_LT(max_roll, kHalfDegree);
  CHECK_LT(max_pitch, kHalfDegree);
  CHECK_LT((est.state().gyro_bias - bias).norm(), 1e-3);
  CHECK(est.state().bias_updating);
  CHECK(!est.state().anyFault());
}

TEST_CASE(rocking_on_the_sole_edge_after_bias_estimation) {
  StateEstimator est;
  Noise noise;
  const Eigen::Vector3d bias(0.03, 0.01, -0.02);
  SensorFrame f;
  flatFeet(f);
  EstimatorInput in = standingInput();
  for (int k = 0; k < 500; ++k) {  // 5 s standing still: the bias is learned
    f.time = k * kT;
    synthImu(f, 0.0, 0.0, 0.0, 0.0, 0.3, bias, noise);
    est.update(f, in);
  }
  // Rocking 0.06 rad at 1 Hz about a pivot 0.3 m below the IMU: the accelerometer sees up to 0.7 m/s² of
  // tangential acceleration (a 4° false tilt), which the complementary filter must reject.
  in.standing = false;
  leftOuterEdge(f);
  const double A = 0.06, w = 2 * M_PI * 1.0;
  double max_err = 0.0, max_err_gyro_only = 0.0;
  for (int k = 0; k < 600; ++k) {
    const double t = k * kT;
    f.time = 5.0 + t;
    const double r = A * std::sin(w * t), rd = A * w * std::cos(w * t), rdd = -A * w * w * std::sin(w * t);
    synthImu(f, r, rd, rdd, 0.0, 0.3, bias, noise);
    const EstimatedState& s = est.update(f, in);
    if (k >= 300) max_err = std::max(max_err, std::fabs(s.roll - r));
    const double acc_tilt = std::atan2(f.accelerometer.y(), f.accelerometer.z());
    if (k >= 300) max_err_gyro_only = std::max(max_err_gyro_only, std::fabs(acc_tilt - r));
  }
  std::printf("  rocking: max |roll error| %.4f deg (raw accelerometer tilt error %.2f deg)\n",
              max_err * 180 / M_PI, max_err_gyro_only * 180 / M_PI);
  CHECK_LT(max_err, kHalfDegree);
  CHECK_GT(max_err_gyro_only, 5 * kHalfDegree);  // the test does stress the filter
}

StateEstimator::Parameters torsoSource() {
  StateEstimator::Parameters p;
  p.sole_angle_source = 0;  // the paper's θ: torso roll minus the lagged commanded torso roll
  return p;
}

TEST_CASE(sole_angle_uses_the_lagged_command_and_resets_on_flat_contact) {
  StateEstimator est(torsoSource());
  Noise noise;
  SensorFrame f;
  EstimatorInput in;
  in.support = Side::Left;
  // Torso roll = commanded roll of 4 cycles ago + a kinematic offset (0.03 rad, feet flat) − θ_true.
  const double offset = 0.03;
  auto cmd = [](int k) { return 0.05 * std::sin(2 * M_PI * 0.5 * k * kT); };
  auto cmdRate = [](int k) { return 0.05 * 2 * M_PI * 0.5 * std::cos(2 * M_PI * 0.5 * k * kT); };
  auto theta_true = [](int k) { return k < 600 ? 0.0 : 0.05 * std::sin(2 * M_PI * 1.0 * (k - 600) * kT); };
  auto theta_rate = [](int k) { return k < 600 ? 0.0 : 0.05 * 2 * M_PI * std::cos(2 * M_PI * 1.0 * (k - 600) * kT); };
  double before_reset = 0.0, after_reset = 0.0, max_err_tipping = 0.0;
  bool reset_seen = false;
  for (int k = 0; k < 1200; ++k) {
    f.time = k * kT;
    const double roll = cmd(k - 4) + offset - theta_true(k);
    synthImu(f, roll, cmdRate(k - 4) - theta_rate(k), 0.0, 0.0, 0.0, Eigen::Vector3d::Zero(), noise);
    in.commanded_torso_roll = cmd(k);
    // 0–2 s: left foot on its outer edge (no flat contact); 2–6 s: flat; 6–12 s: tipping on the edge.
    if (k < 200 || k >= 600) leftOuterEdge(f); else flatFeet(f);
    const EstimatedState& s = est.update(f, in);
    if (k == 190) before_reset = s.sole_angle;
    reset_seen = reset_seen || s.sole_zero_reset;
    if (k == 590) after_reset = s.sole_angle;
    if (k >= 700) max_err_tipping = std::max(max_err_tipping, std::fabs(s.sole_angle - theta_true(k)));
    if (k >= 700) CHECK(!s.sole_zero_reset);
  }
  std::printf("  sole angle: before reset %.3f deg (offset %.2f deg), after %.4f deg, tipping max error %.3f deg\n",
              before_reset * 180 / M_PI, -offset * 180 / M_PI, after_reset * 180 / M_PI,
              max_err_tipping * 180 / M_PI);
  CHECK_NEAR(before_reset, -offset, kHalfDegree);  // θ_raw carries the offset until a flat contact
  CHECK(reset_seen);
  CHECK_LT(std::fabs(after_reset), 0.1 * M_PI / 180);
  CHECK_NEAR(est.state().sole_zero[0], -offset, kHalfDegree);
  // With the 4-cycle lag compensated, θ follows the true sole angle while tipping (no reset then).
  CHECK_LT(max_err_tipping, kHalfDegree);
  CHECK_NEAR(est.state().sole_angle_outward, est.state().sole_angle, 1e-15);  // left: outward = +y
}

TEST_CASE(sole_angle_without_lag_alignment_would_be_wrong) {
  // Control: the same commanded sway with lag_cycles = 0 leaves a large false sole angle, i.e. the lag
  // alignment in the test above is what makes θ right.
  StateEstimator::Parameters p = torsoSource();
  p.lag_cycles = 0;
  StateEstimator est(p);
  Noise noise;
  SensorFrame f;
  leftOuterEdge(f);
  EstimatorInput in;
  auto cmd = [](int k) { return 0.1 * std::sin(2 * M_PI * 1.0 * k * kT); };
  double max_false = 0.0;
  for (int k = 0; k < 400; ++k) {
    f.time = k * kT;
    synthImu(f, cmd(k - 4), 0.1 * 2 * M_PI * std::cos(2 * M_PI * (k - 4) * kT), 0.0, 0.0, 0.0,
             Eigen::Vector3d::Zero(), noise);
    in.commanded_torso_roll = cmd(k);
    const EstimatedState& s = est.update(f, in);
    if (k > 200) max_false = std::max(max_false, std::fabs(s.sole_angle));
  }
  CHECK_GT(max_false, 0.02);  // ≈ 0.1·2π·0.04 = 0.025 rad
}

TEST_CASE(kinematic_sole_angle_ignores_leg_deflection) {
  // The torso leans 0.05 rad (roll > 0: toward −y) but the measured legs are deflected by 0.03 rad under
  // the load, so the support sole itself is tipped by only 0.02 rad. The kinematic source reports the
  // sole (θ = −0.02), the paper's torso source the torso (θ = −0.05).
  const double torso_roll = 0.05, deflection = 0.03;
  for (int source = 0; source < 2; ++source) {
    StateEstimator::Parameters p;
    p.sole_angle_source = source;
    StateEstimator est(p);
    Noise noise;
    SensorFrame f;
    leftOuterEdge(f);
    EstimatorInput in;
    in.support_sole_torso = Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.05, -0.33));
    in.support_sole_torso.linear() = Eigen::AngleAxisd(-deflection, Eigen::Vector3d::UnitX()).toRotationMatrix();
    for (int k = 0; k < 50; ++k) {
      f.time = k * kT;
      // a little noise: bit-identical frames would be flagged as a stuck IMU
      synthImu(f, torso_roll, 0.0, 0.0, 0.02, 0.0, Eigen::Vector3d::Zero(), noise, 1e-4, 1e-3);
      est.update(f, in);
    }
    const double expected = source == 1 ? -(torso_roll - deflection) : -torso_roll;
    CHECK_NEAR(est.state().sole_angle, expected, 1e-3);
    CHECK_NEAR(est.state().sole_angle_rate, 0.0, 1e-3);  // both sources: the (still) gyro
  }
}

TEST_CASE(contact_hysteresis_and_flat_detection) {
  StateEstimator est;
  SensorFrame f;
  EstimatorInput in;
  auto setLeft = [&](double total) { for (int i = 0; i < 4; ++i) f.fsr[i] = total / 4; };
  const double seq[] = {0.0, 10.0, 6.0, 3.0, 6.0, 9.0};
  const bool expected[] = {false, true, true, false, false, true};
  for (int i = 0; i < 6; ++i) {
    f.time = i * kT;
    setLeft(seq[i]);
    CHECK_EQ(est.update(f, in).contact[0], expected[i]);
  }
  // Grazing contact flickering between 4.5 and 7.5 N: the state never changes.
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(4.5, 7.5);
  int changes = 0;
  bool last = est.state().contact[0];
  for (int k = 0; k < 500; ++k) {
    f.time = (10 + k) * kT;
    setLeft(u(rng));
    const bool c = est.update(f, in).contact[0];
    changes += c != last;
    last = c;
  }
  CHECK_EQ(changes, 0);
  // Flat: all four sensors loaded; one unloaded sensor is an edge contact.
  f.fsr = {{5.0, 5.0, 5.0, 5.0, 0, 0, 0, 0}};
  const EstimatedState& s = est.update(f, in);
  CHECK(s.flat[0]);
  CHECK(!s.flat[1]);
  CHECK(!s.contact[1]);
  CHECK_NEAR(s.foot_force[0], 20.0, 1e-12);
  f.fsr = {{10.0, 0.5, 10.0, 5.0, 0, 0, 0, 0}};
  CHECK(!est.update(f, in).flat[0]);
}

TEST_CASE(com_in_support_ground_frame_and_velocity) {
  StateEstimator est;
  Noise noise;
  SensorFrame f;
  flatFeet(f);
  EstimatorInput in;
  in.support = Side::Left;
  in.support_sole_torso = Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.05, -0.33));
  in.support_pose = Pose2{0.2, 0.05, 0.0};
  const double roll = 0.1;
  Eigen::Vector3d expected;
  for (int k = 0; k < 300; ++k) {
    f.time = k * kT;
    synthImu(f, roll, 0.0, 0.0, 0.0, 0.0, Eigen::Vector3d::Zero(), noise);
    in.com_torso = Eigen::Vector3d(0.01, 0.1 * k * kT, -0.08);  // moving left at 0.1 m/s in the torso
    est.update(f, in);
  }
  const EstimatedState& s = est.state();
  const Eigen::Vector3d r = in.com_torso - in.support_sole_torso.translation();
  expected = Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()) * r;
  // The CoM lags the 0.1 m/s ramp by ≈ com_time_constant (1 mm); the orientation error adds < 0.5°·0.25 m.
  CHECK_LT((s.com - expected).norm(), 3e-3);
  CHECK_NEAR(s.com_velocity.y(), 0.1 * std::cos(roll), 2e-3);
  CHECK_NEAR(s.com_velocity.z(), 0.1 * std::sin(roll), 2e-3);
  CHECK_NEAR(s.com_odometry.x(), 0.2 + s.com.x(), 1e-12);
  CHECK_NEAR(s.com_odometry.y(), 0.05 + s.com.y(), 1e-12);
  // Support exchange: the frame jumps by the step (0.1 m), the velocity does not spike.
  const double v_before = s.com_velocity.y();
  in.support = Side::Right;
  in.support_sole_torso = Eigen::Isometry3d(Eigen::Translation3d(0.0, -0.05, -0.33));
  in.support_pose = Pose2{0.2, -0.05, 0.0};
  double max_dv = 0.0;
  for (int k = 300; k < 320; ++k) {
    f.time = k * kT;
    synthImu(f, roll, 0.0, 0.0, 0.0, 0.0, Eigen::Vector3d::Zero(), noise);
    in.com_torso = Eigen::Vector3d(0.01, 0.1 * k * kT, -0.08);
    max_dv = std::max(max_dv, std::fabs(est.update(f, in).com_velocity.y() - v_before));
  }
  CHECK_LT(max_dv, 0.01);
  // Now measured from the right sole.
  const Eigen::Vector3d expected_right =
      Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()) * (in.com_torso - in.support_sole_torso.translation());
  CHECK_LT((est.state().com - expected_right).norm(), 3e-3);
}

// A lateral push on a robot standing flat: the accelerometer sees it at once, the differentiated kinematics (and their
// low-pass) only later. Synthetic: the CoM, rigid with the torso, accelerates at 3 m/s² for 0.1 s (no rotation, so
// the lever arm plays no part).
TEST_CASE(inertial_velocity_sees_a_push_before_the_kinematics) {
  Noise noise;
  SensorFrame f;
  flatFeet(f);
  EstimatorInput in;
  in.support_sole_torso = Eigen::Isometry3d(Eigen::Translation3d(0.0, 0.05, -0.33));
  StateEstimator::Parameters off;
  off.inertial_velocity_time = 0.0;
  StateEstimator est, kin(off);
  double y = 0.0, v = 0.0;
  double at_30ms_inertial = 0.0, at_30ms_kinematic = 0.0, at_30ms_true = 0.0;
  for (int k = 0; k < 400; ++k) {
    const double a = k >= 100 && k < 110 ? 3.0 : 0.0;
    f.time = k * kT;
    synthImu(f, 0.0, 0.0, 0.0, 0.0, 0.0, Eigen::Vector3d::Zero(), noise, 0.0, 0.0);
    f.accelerometer.y() += a;
    v += a * kT;
    y += v * kT;
    in.com_torso = Eigen::Vector3d(0.0, y, -0.08);
    const EstimatedState& s = est.update(f, in);
    const EstimatedState& sk = kin.update(f, in);
    CHECK(s.com_velocity_inertial.allFinite());
    // Off: the inertial velocity is the kinematic one.
    CHECK_EQ(sk.com_velocity_inertial.y(), sk.com_velocity.y());
    if (k == 102) {
      at_30ms_inertial = s.com_velocity_inertial.y();
      at_30ms_kinematic = s.com_velocity.y();
      at_30ms_true = v;
    }
  }
  std::printf("  30 ms into the push: true %.3f, inertial %.3f, kinematic %.3f m/s\n", at_30ms_true, at_30ms_inertial,
              at_30ms_kinematic);
  // The pull toward the lagging kinematics (τ 0.1 s) takes a little of the fast part: 0.076 of 0.090 m/s, the
  // kinematic velocity 0.017.
  CHECK_GT(at_30ms_inertial, 0.8 * at_30ms_true);
  CHECK_LT(at_30ms_inertial, 1.05 * at_30ms_true);
  CHECK_LT(at_30ms_kinematic, 0.3 * at_30ms_true);
  // At constant velocity (2.9 s after the push) both agree with the truth.
  CHECK_NEAR(est.state().com_velocity_inertial.y(), 0.3, 0.005);
  CHECK_NEAR(est.state().com_velocity.y(), 0.3, 0.005);
}

// The torso rocking about the CoM (which stays put): the accelerometer, 0.107 m above it, swings with the rotation.
// The lever arm term takes that out; told the wrong lever (the accelerometer at the CoM), the estimate swings.
TEST_CASE(inertial_velocity_removes_the_torsos_rotation) {
  auto worst = [](const Eigen::Vector3d& accelerometer_torso) {
    Noise noise;
    SensorFrame f;
    flatFeet(f);
    EstimatorInput in;
    const Eigen::Vector3d com = nao::accelerometerPosition() - Eigen::Vector3d(0.0, 0.0, 0.107);
    in.com_torso = com;
    in.support_sole_torso = Eigen::Isometry3d(Eigen::Translation3d(com));  // the kinematic CoM velocity is 0
    in.accelerometer_torso = accelerometer_torso;
    StateEstimator est;
    double worst_v = 0.0;
    const double w = 2.0 * M_PI * 2.0, amp = 0.1;  // 2 Hz, 0.1 rad
    for (int k = 0; k < 500; ++k) {
      const double t = k >= 100 ? (k - 100) * kT : 0.0;
      f.time = k * kT;
      synthImu(f, amp * std::sin(w * t), amp * w * std::cos(w * t) * (k >= 100), -amp * w * w * std::sin(w * t),
               0.0, 0.107, Eigen::Vector3d::Zero(), noise, 0.0, 0.0);
      const EstimatedState& s = est.update(f, in);
      if (k >= 200) worst_v = std::max(worst_v, std::fabs(s.com_velocity_inertial.y()));
    }
    return worst_v;
  };
  const double right = worst(nao::accelerometerPosition());
  const double wrong = worst(nao::accelerometerPosition() - Eigen::Vector3d(0.0, 0.0, 0.107));
  std::printf("  rocking 0.1 rad at 2 Hz about the CoM: |v_inertial| up to %.3f m/s (lever arm), %.3f (none)\n", right,
              wrong);
  CHECK_LT(right, 0.02);
  CHECK_GT(wrong, 0.05);
}

// A bad accelerometer is not integrated: the estimate stays finite and relaxes to the kinematic velocity.
TEST_CASE(inertial_velocity_with_a_bad_accelerometer) {
  Noise noise;
  SensorFrame f;
  flatFeet(f);
  EstimatorInput in;
  StateEstimator est;
  for (int k = 0; k < 300; ++k) {
    f.time = k * kT;
    synthImu(f, 0.0, 0.0, 0.0, 0.0, 0.0, Eigen::Vector3d::Zero(), noise);
    if (k >= 100 && k < 200) f.accelerometer.y() = k % 2 ? kNaN : 1e6;
    in.com_torso = Eigen::Vector3d(0.0, 0.1 * k * kT, -0.08);
    const EstimatedState& s = est.update(f, in);
    CHECK(s.com_velocity_inertial.allFinite());
    if (k == 199) CHECK_NEAR(s.com_velocity_inertial.y(), s.com_velocity.y(), 1e-3);
  }
  CHECK_NEAR(est.state().com_velocity_inertial.y(), 0.1, 0.01);
}

TEST_CASE(commanded_com_is_delayed_by_the_lag) {
  StateEstimator est;
  SensorFrame f;
  EstimatorInput in;
  in.support_pose = Pose2{0.0, 0.05, 0.0};
  for (int k = 0; k < 20; ++k) {
    f.time = k * kT;
    in.commanded_com = Eigen::Vector2d(0.001 * k, -0.002 * k);
    const EstimatedState& s = est.update(f, in);
    const int d = std::max(0, k - 4);
    CHECK_NEAR(s.commanded_com_delayed.x(), 0.001 * d, 1e-15);
    CHECK_NEAR(s.commanded_com_delayed.y(), -0.002 * d, 1e-15);
    CHECK_NEAR(s.commanded_com_delayed_support.y(), -0.002 * d - 0.05, 1e-15);
  }
}

TEST_CASE(nan_bursts_are_flagged_and_held) {
  StateEstimator est;
  Noise noise;
  SensorFrame f;
  flatFeet(f);
  EstimatorInput in = standingInput();
  for (int k = 0; k < 300; ++k) {
    f.time = k * kT;
    synthImu(f, 0.05, 0.0, 0.0, 0.0, 0.0, Eigen::Vector3d::Zero(), noise);
    est.update(f, in);
  }
  const double roll_before = est.state().roll;
  const double theta_before = est.state().sole_angle;
  for (int k = 300; k < 310; ++k) {  // 10 cycles of garbage on every channel
    f.time = k * kT;
    f.gyro = Eigen::Vector3d(kNaN, 0.0, 0.0);
    f.accelerometer = Eigen::Vector3d(0.0, std::numeric_limits<double>::infinity(), 9.81);
    f.fsr[2] = kNaN;
    f.fsr[5] = 1e6;  // out of range
    EstimatorInput bad = in;
    bad.com_torso.x() = kNaN;
    bad.commanded_torso_roll = kNaN;
    const EstimatedState& s = est.update(f, bad);
    CHECK(s.gyro_invalid);
    CHECK(s.accel_invalid);
    CHECK(s.fsr_invalid);
    CHECK(s.input_invalid);
    CHECK_EQ(s.roll, roll_before);  // held, not integrated
    CHECK_EQ(s.sole_angle, theta_before);
    CHECK(std::isfinite(s.sole_angle_rate));
    CHECK(s.com.allFinite() && s.com_velocity.allFinite());
    CHECK_EQ(s.fsr[2], 6.5);  // last good value held
    CHECK_EQ(s.fsr[5], 6.5);
    CHECK(s.flat[0] && s.flat[1]);
  }
  // Bad clock: nominal step used and flagged.
  flatFeet(f);
  f.time = kNaN;
  synthImu(f, 0.05, 0.0, 0.0, 0.0, 0.0, Eigen::Vector3d::Zero(), noise);
  CHECK(est.update(f, in).time_invalid);
  CHECK_EQ(est.state().dt, kT);
  f.time = 2.0;  // a jump backwards
  CHECK(est.update(f, in).time_invalid);
  double max_err = 0.0;
  for (int k = 0; k < 100; ++k) {
    f.time = 2.0 + (k + 1) * kT;
    synthImu(f, 0.05, 0.0, 0.0, 0.0, 0.0, Eigen::Vector3d::Zero(), noise);
    const EstimatedState& s = est.update(f, in);
    CHECK(!s.anyFault());
    max_err = std::max(max_err, std::fabs(s.roll - 0.05));
  }
  CHECK_LT(max_err, kHalfDegree);
}

TEST_CASE(stuck_imu_is_flagged_and_rolled_back) {
  StateEstimator est;
  Noise noise;
  SensorFrame f;
  leftOuterEdge(f);
  EstimatorInput in;
  for (int k = 0; k < 200; ++k) {
    f.time = k * kT;
    synthImu(f, 0.02, 0.0, 0.0, 0.0, 0.0, Eigen::Vector3d::Zero(), noise);
    est.update(f, in);
  }
  // The IMU freezes on a frame reading 0.5 rad/s of roll rate: 21 bit-identical frames.
  synthImu(f, 0.02, 0.5, 0.0, 0.0, 0.0, Eigen::Vector3d::Zero(), noise);
  f.time = 2.0;
  const double after_first = est.update(f, in).roll;  // the first occurrence is a legitimate sample
  int first_flag = -1;
  for (int r = 1; r <= 20; ++r) {
    f.time = 2.0 + r * kT;
    const EstimatedState& s = est.update(f, in);
    if (s.imu_stuck && first_flag < 0) first_flag = r;
    if (r >= 5) {
      CHECK(s.imu_stuck);
      CHECK_NEAR(s.roll, after_first, 1e-15);  // the repeats never reach the output
    }
  }
  CHECK_EQ(first_flag, 5);  // > 5 identical frames (the original + 5 repeats)
  CHECK_EQ(est.state().imu_repeats, 20u);
  // Live again: the flag clears at the first differing frame.
  f.time = 2.21;
  synthImu(f, 0.02, 0.0, 0.0, 0.0, 0.0, Eigen::Vector3d::Zero(), noise);
  CHECK(!est.update(f, in).imu_stuck);
}

TEST_CASE(update_is_allocation_free) {
  StateEstimator est;
  Noise noise;
  SensorFrame f;
  flatFeet(f);
  EstimatorInput in = standingInput();
  f.time = 0.0;
  synthImu(f, 0.0, 0.0, 0.0, 0.0, 0.0, Eigen::Vector3d::Zero(), noise);
  est.update(f, in);
  AllocationCounter::reset();
  double acc = 0.0;
  for (int k = 1; k < 500; ++k) {
    f.time = k * kT;
    f.gyro.x() = 0.001 * (k % 7);
    if (k % 50 == 0) f.gyro.y() = kNaN; else f.gyro.y() = 0.0;
    in.support = (k / 25) % 2 ? Side::Right : Side::Left;
    acc += est.update(f, in).sole_angle;
  }
  CHECK_EQ(AllocationCounter::count(), 0L);
  CHECK(std::isfinite(acc));
}

TEST_CASE(parameter_validation) {
  StateEstimator::Parameters p;
  p.contact_on = 2.0;  // below contact_off
  CHECK_THROWS_WITH(StateEstimator{p}, std::invalid_argument, "contact_on");
  p = {};
  p.lag_cycles = 33;
  CHECK_THROWS_WITH(StateEstimator{p}, std::invalid_argument, "lag_cycles");
  p = {};
  p.accel_time_constant = 0.0;
  CHECK_THROWS_WITH(StateEstimator{p}, std::invalid_argument, "accel_time_constant");
  p = {};
  p.stuck_cycles = 100;
  CHECK_THROWS_WITH(StateEstimator{p}, std::invalid_argument, "stuck_cycles");
  p = {};
  p.sole_angle_source = 2;
  CHECK_THROWS_WITH(StateEstimator{p}, std::invalid_argument, "sole_angle_source");
  p = {};
  p.cycle_time = kNaN;
  CHECK_THROWS_WITH(StateEstimator{p}, std::invalid_argument, "cycle_time");
  for (double bad : {-0.1, 11.0, kNaN}) {
    p = {};
    p.inertial_velocity_time = bad;
    CHECK_THROWS_WITH(StateEstimator{p}, std::invalid_argument, "inertial_velocity_time");
  }
}

NAOWALK_TEST_MAIN()
