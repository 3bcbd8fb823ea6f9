// WalkingEngine: the open-loop pipeline end to end — allocation-free cycle, joint limits under random
// requests, the pattern's tracking quality, the torso placement, start/stop, bad requests, bad parameters.
#include "allocation_counter.hpp"  // this binary counts heap allocations
#include "check.hpp"
#include "naowalk/leg_kinematics.hpp"
#include "naowalk/robot_model.hpp"
#include "naowalk/walking_engine.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

using namespace naowalk;

namespace {

LegAngles legOf(const JointArray& q, Side s) {
  if (s == Side::Left)
    return {q[index(Joint::LHipYawPitch)], q[index(Joint::LHipRoll)], q[index(Joint::LHipPitch)],
            q[index(Joint::LKneePitch)], q[index(Joint::LAnklePitch)], q[index(Joint::LAnkleRoll)]};
  return {q[index(Joint::LHipYawPitch)], q[index(Joint::RHipRoll)], q[index(Joint::RHipPitch)],
          q[index(Joint::RKneePitch)], q[index(Joint::RAnklePitch)], q[index(Joint::RAnkleRoll)]};
}

bool withinLimits(const JointArray& q) {
  for (std::size_t j = 0; j < kJointCount; ++j) {
    const JointLimit& l = jointLimit(static_cast<Joint>(j));
    if (!(q[j] >= l.min && q[j] <= l.max)) return false;
  }
  return true;
}

WalkRequest randomRequest(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  switch (std::uniform_int_distribution<int>(0, 5)(rng)) {
    case 0: return WalkRequest::stand();
    case 1: return WalkRequest::walkOnSpot();
    default:  // deliberately beyond the step box sometimes: the planner must clip
      return WalkRequest::velocity(0.4 * u(rng), 0.4 * u(rng), 2.0 * u(rng));
  }
}

}  // namespace

TEST_CASE(cycle_allocates_nothing_after_construction) {
  WalkingEngine engine;
  SensorFrame s;
  std::mt19937 rng(7);
  WalkRequest r = WalkRequest::walkOnSpot();
  for (int k = 0; k < 50; ++k) engine.step(s, r);  // warm-up
  AllocationCounter::reset();
  for (int k = 0; k < 6000; ++k) {
    if (k % 150 == 0) r = randomRequest(rng);
    s.position = engine.step(s, r).position;
  }
  CHECK_EQ(AllocationCounter::count(), 0L);
}

TEST_CASE(joints_stay_within_limits_over_60s_of_random_requests) {
  WalkingEngine engine;
  SensorFrame s;
  std::mt19937 rng(11);
  WalkRequest r = WalkRequest::walkOnSpot();
  int violations = 0, non_finite = 0;
  double max_residual = 0.0;
  for (int k = 0; k < 6000; ++k) {
    if (k % 97 == 0) r = randomRequest(rng);  // changes at arbitrary cycles, mid-step
    const MotorCommand cmd = engine.step(s, r);
    for (double q : cmd.position) non_finite += std::isfinite(q) ? 0 : 1;
    for (double v : cmd.stiffness) non_finite += (v >= 0.0 && v <= 1.0) ? 0 : 1;
    violations += withinLimits(cmd.position) ? 0 : 1;
    max_residual = std::max(max_residual, engine.telemetry().com_placement_residual);
  }
  CHECK_EQ(non_finite, 0);
  CHECK_EQ(violations, 0);
  CHECK_LT(max_residual, 2e-3);
}

TEST_CASE(walking_on_the_spot_tracks_the_zmp_and_sways_8_to_11_mm) {
  WalkingEngine engine;
  SensorFrame s;
  double y_min = 1e9, y_max = -1e9, max_err = 0.0, sq = 0.0;
  int n = 0;
  for (int k = 0; k < 1000; ++k) {
    engine.step(s, WalkRequest::walkOnSpot());
    const Telemetry& t = engine.telemetry();
    if (t.time < 4.0) continue;
    y_min = std::min(y_min, t.com_y.x());
    y_max = std::max(y_max, t.com_y.x());
    const double e = t.zmp.y() - t.zmp_reference.y();
    max_err = std::max(max_err, std::fabs(e));
    sq += e * e;
    ++n;
  }
  const double amplitude = 0.5 * (y_max - y_min);
  CHECK_GE(amplitude, 0.008);
  CHECK_LE(amplitude, 0.011);
  CHECK_LE(max_err, 0.030);
  CHECK_LT(std::sqrt(sq / n), 0.012);
  // Walking on the spot goes nowhere: the CoM stays over the ZMP offset 5 mm ahead of the feet.
  CHECK_NEAR(engine.telemetry().com_x.x(), 0.005, 1e-3);
  CHECK_NEAR(engine.telemetry().torso.theta, 0.0, 1e-9);
}

TEST_CASE(odometry_turns_the_commanded_motion_by_the_measured_heading_error) {
  // Walking forward at 0.2 m/s while the gyro reports a yaw rate the plan does not have (the feet slip
  // round): the odometry heading follows the gyro and the path bends with it; a NaN gyro holds the error.
  WalkingEngine engine;
  SensorFrame s;
  const WalkRequest fwd = WalkRequest::velocity(0.2, 0.0, 0.0);
  for (int k = 0; k < 200; ++k) engine.step(s, fwd);  // ramping up, gyro 0: odometry = commanded
  CHECK_NEAR(engine.odometry().theta, 0.0, 1e-9);
  CHECK_NEAR(engine.odometry().x, engine.telemetry().torso.x, 1e-9);
  s.gyro.z() = 0.1;  // rad/s of unplanned turn
  for (int k = 0; k < 300; ++k) {
    s.accelerometer.z() = kGravity + (k % 2 ? 1e-4 : -1e-4);  // a live IMU (identical frames read as stuck)
    engine.step(s, fwd);
  }
  const Telemetry& t = engine.telemetry();
  CHECK_NEAR(t.heading_error, 0.3, 0.01);  // 3 s × 0.1 rad/s
  CHECK_NEAR(engine.odometry().theta, t.torso.theta + t.heading_error, 1e-9);
  CHECK_NEAR(t.torso.theta, 0.0, 1e-9);           // the plan itself walks straight
  CHECK_GT(engine.odometry().y, 0.02);            // the odometry path bends to the left
  CHECK_LT(engine.odometry().x, t.torso.x - 1e-3);
  s.gyro.z() = std::numeric_limits<double>::quiet_NaN();
  const double held = t.heading_error;
  for (int k = 0; k < 50; ++k) {
    s.accelerometer.z() = kGravity + (k % 2 ? 1e-4 : -1e-4);
    engine.step(s, fwd);
  }
  CHECK_NEAR(engine.telemetry().heading_error, held, 1e-9);
  CHECK(std::isfinite(engine.odometry().x) && std::isfinite(engine.odometry().y));
}

TEST_CASE(commanded_joints_put_the_com_and_feet_where_the_pattern_says) {
  WalkingEngine engine;
  SensorFrame s;
  const LegKinematics fk(engine.parameters().kinematics);
  double worst_com = 0.0, worst_foot = 0.0;
  for (int k = 0; k < 400; ++k) {
    const MotorCommand cmd = engine.step(s, WalkRequest::velocity(0.1, 0.0, 0.2));
    const Telemetry& t = engine.telemetry();
    if (t.ik_unreachable) continue;
    // Rebuild the torso pose from the telemetry and check the whole chain: FK of the commanded legs.
    Eigen::Isometry3d torso = Eigen::Isometry3d::Identity();
    torso.translation() = Eigen::Vector3d(t.torso.x, t.torso.y, t.torso_height);
    torso.linear() = (Eigen::AngleAxisd(t.torso.theta, Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(engine.parameters().torso_pitch, Eigen::Vector3d::UnitY()))
                         .toRotationMatrix();
    const Eigen::Vector3d com = torso * centerOfMass(cmd.position);
    worst_com = std::max(worst_com, (com - Eigen::Vector3d(t.com_x.x(), t.com_y.x(), t.com_z)).norm());
    const Eigen::Vector3d lf = (torso * fk.forward(Side::Left, legOf(cmd.position, Side::Left))).translation();
    const Eigen::Vector3d rf = (torso * fk.forward(Side::Right, legOf(cmd.position, Side::Right))).translation();
    worst_foot = std::max({worst_foot, (lf - t.left_foot).norm(), (rf - t.right_foot).norm()});
  }
  CHECK_LT(worst_com, 2e-3);
  // The shared HipYawPitch motor costs some swing-foot yaw when turning; positions stay within 2 mm.
  CHECK_LT(worst_foot, 2e-3);
}

TEST_CASE(starts_from_and_stops_to_standing_double_support) {
  WalkingEngine engine;
  SensorFrame s;
  CHECK(!engine.isWalking());
  for (int k = 0; k < 10; ++k) engine.step(s, WalkRequest::stand());
  CHECK_EQ(engine.telemetry().support, Support::Double);
  bool lifted = false;
  for (int k = 0; k < 300; ++k) {
    engine.step(s, WalkRequest::velocity(0.1, 0.0, 0.0));
    lifted |= engine.telemetry().left_foot.z() > 0.005 || engine.telemetry().right_foot.z() > 0.005;
  }
  CHECK(engine.isWalking());
  CHECK(lifted);
  for (int k = 0; k < 300; ++k) engine.step(s, WalkRequest::stand());
  const Telemetry& t = engine.telemetry();
  CHECK(!engine.isWalking());
  CHECK_EQ(t.support, Support::Double);
  CHECK_NEAR(t.left_foot.z(), 0.0, 1e-12);
  CHECK_NEAR(t.right_foot.z(), 0.0, 1e-12);
  CHECK_NEAR(t.left_foot.x(), t.right_foot.x(), 1e-6);  // parallel feet again
  CHECK_NEAR(std::fabs(t.com_y.y()), 0.0, 0.002);       // and the CoM comes to rest
}

TEST_CASE(nan_request_is_rejected_and_reported) {
  WalkingEngine engine;
  SensorFrame s;
  for (int k = 0; k < 100; ++k) engine.step(s, WalkRequest::walkOnSpot());
  const MotorCommand cmd = engine.step(s, WalkRequest::velocity(std::nan(""), 0.0, 0.0));
  CHECK(engine.telemetry().request_rejected);
  for (double q : cmd.position) CHECK(std::isfinite(q));
  engine.step(s, WalkRequest::velocity(5.0, 0.0, 0.0));
  CHECK(engine.telemetry().request_clipped);
}

TEST_CASE(invalid_parameters_are_refused_with_the_parameter_named) {
  WalkingEngine::Parameters p;
  p.mpc.horizon = 50;
  CHECK_THROWS_WITH(WalkingEngine{p}, std::invalid_argument, "horizon");
  p = {};
  p.cycle_time = 0.0;
  CHECK_THROWS_WITH(WalkingEngine{p}, std::invalid_argument, "cycle_time");
  p = {};
  p.com_height = 0.40;
  CHECK_THROWS_WITH(WalkingEngine{p}, std::invalid_argument, "com_height");
  p = {};
  p.leg_stiffness = 1.5;
  CHECK_THROWS_WITH(WalkingEngine{p}, std::invalid_argument, "leg_stiffness");
}

TEST_CASE(gains_follow_the_cycle_time) {
  WalkingEngine::Parameters p;
  p.cycle_time = 0.012;  // a V6 with LoLA
  const WalkingEngine e12(p);
  const WalkingEngine e10;
  CHECK_NEAR(e12.mpcY().parameters().cycle_time, 0.012, 1e-15);
  CHECK(std::fabs(e12.mpcY().stateGain()(0) - e10.mpcY().stateGain()(0)) > 1.0);
}

TEST_CASE(standing_pose_centres_the_com_at_the_requested_height) {
  WalkingEngine engine;
  const JointArray& q = engine.standingPose();
  CHECK(withinLimits(q));
  const LegKinematics fk(engine.parameters().kinematics);
  const Eigen::Vector3d com = centerOfMass(q);
  const Eigen::Vector3d lf = fk.forward(Side::Left, legOf(q, Side::Left)).translation();
  const Eigen::Vector3d rf = fk.forward(Side::Right, legOf(q, Side::Right)).translation();
  CHECK_NEAR(com.z() - 0.5 * (lf.z() + rf.z()), engine.parameters().com_height, 1e-4);
  CHECK_NEAR(lf.y() - rf.y(), engine.parameters().planner.foot_separation, 1e-6);
  // Parallel legs: the only lateral asymmetry is the V6 head CoM (y = 1.46 mm), which shifts the torso
  // sideways a fraction of a millimetre, i.e. equal and tiny hip rolls.
  CHECK_NEAR(q[index(Joint::LHipRoll)], q[index(Joint::RHipRoll)], 1e-6);
  CHECK_LT(std::fabs(q[index(Joint::LHipRoll)]), 0.01);
}

TEST_CASE(balance_mode_names_round_trip) {
  for (BalanceMode m : {BalanceMode::Open, BalanceMode::AngularVelocity, BalanceMode::StepTiming,
                        BalanceMode::Both}) {
    BalanceMode parsed = BalanceMode::Open;
    CHECK(parseBalanceMode(balanceModeName(m), parsed));
    CHECK_EQ(static_cast<int>(parsed), static_cast<int>(m));
  }
  BalanceMode untouched = BalanceMode::Both;
  CHECK(!parseBalanceMode("sideways", untouched));
  CHECK_EQ(static_cast<int>(untouched), static_cast<int>(BalanceMode::Both));
}

NAOWALK_TEST_MAIN()

TEST_CASE(a_swing_leg_measured_low_gets_a_higher_commanded_lift) {
  // Echoed joints: the measured lift is the commanded 13 mm, above the 8 mm target: the lift stays as planned.
  // Joints measured at the standing pose: the swing sole never rises, so each leg's lift grows by the shortfall
  // per step up to max_extra (swing_lift_adaptation.hpp).
  // (Joints that do not follow at all also count as worn, joint_play_estimator.hpp: its response is off here.)
  for (const bool echo : {true, false}) {
    WalkingEngine::Parameters p;
    p.play.enabled = false;
    WalkingEngine engine(p);
    SensorFrame s;
    s.position = engine.standingPose();
    double apex = 0.0, extra = 0.0;
    for (int k = 0; k < 600; ++k) {
      const MotorCommand cmd = engine.step(s, WalkRequest::walkOnSpot());
      if (echo) s.position = cmd.position;
      const Telemetry& t = engine.telemetry();
      if (t.time < 4.0) continue;
      apex = std::max({apex, t.left_foot.z(), t.right_foot.z()});
      extra = std::max(extra, t.lift_extra);
    }
    if (echo) {
      CHECK_EQ(extra, 0.0);
      CHECK_NEAR(apex, 0.013, 1e-9);
    } else {
      CHECK_EQ(extra, 0.01);
      CHECK_NEAR(apex, 0.023, 1e-9);
    }
  }
}

TEST_CASE(joints_measured_inside_a_dead_zone_make_the_walk_a_worn_robots) {
  // The measured joints are the commands of 4 cycles ago; worn, each leg joint is also held 2.5° to one side
  // (the side alternating between the joints and with each step, as the load changes): half of a 5° dead zone.
  // Healthy: the lift stays 13 mm and the 2 rad/s turn is planned. Worn: the verdict comes ~0.1 s into the walk,
  // before the first lift-off, so every step lifts 13 + 7 mm, and the turn is clipped to 1.2 rad/s.
  constexpr double kHalfPlay = 2.5 * M_PI / 180.0;
  for (const bool worn : {false, true}) {
    WalkingEngine engine;
    std::array<JointArray, 4> sent;
    sent.fill(engine.standingPose());
    SensorFrame s;
    double apex = 0.0, first_worn = -1.0;
    for (int k = 0; k < 420; ++k) {
      s.position = sent[k % 4];
      if (worn)
        for (std::size_t j = index(Joint::LHipYawPitch); j <= index(Joint::RAnkleRoll); ++j)
          s.position[j] += (k / 25 + j) % 2 ? kHalfPlay : -kHalfPlay;
      // 0.2 s of standing first (the module's ramp on a robot): the command history is full when the walk starts.
      const WalkRequest r = k < 20 ? WalkRequest::stand() : WalkRequest::velocity(0.0, 0.0, 2.0);
      sent[k % 4] = engine.step(s, r).position;
      const Telemetry& t = engine.telemetry();
      if (t.play.worn && first_worn < 0.0) first_worn = t.time;
      apex = std::max({apex, t.left_foot.z(), t.right_foot.z()});
      CHECK(std::isfinite(t.play.error));
    }
    const Telemetry& t = engine.telemetry();
    std::printf("%s: tracking error %.2f deg at a delay of %d cycles, worn from %.2f s, apex %.1f mm\n",
                worn ? "worn" : "healthy", t.play.error * 180.0 / M_PI, t.play.delay_cycles, first_worn, 1000.0 * apex);
    CHECK_EQ(t.play.worn, worn);
    CHECK_EQ(engine.planner().wornJoints(), worn);
    CHECK_NEAR(engine.planner().request().vtheta, worn ? 1.2 : 2.0, 1e-12);
    CHECK_NEAR(apex, worn ? 0.020 : 0.013, 1e-9);
    if (worn) {
      CHECK_GT(first_worn, 0.2);
      CHECK_LT(first_worn, 0.2 + engine.parameters().planner.start_delay);  // before the first foot leaves the floor
    } else {
      CHECK_EQ(t.play.delay_cycles, 4);
      CHECK_LT(t.play.error, 1e-9);
    }
  }
}

