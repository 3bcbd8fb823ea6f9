#include "naowalk/walking_engine.hpp"

#include "naowalk/robot_model.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <tuple>

namespace naowalk {
namespace {

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("WalkingEngine: " + what);
}

StepLocationController::Parameters locationParameters(const WalkingEngine::Parameters& p) {
  StepLocationController::Parameters l = p.location;
  l.com_height = p.com_height;
  l.gravity = p.mpc.gravity;
  return l;
}

bool finite(double v) { return std::isfinite(v); }

PreviewMpc::Parameters mpcParameters(const WalkingEngine::Parameters& p) {
  // The cycle time and CoM height are engine-level facts; the MPC gains are derived from them here, at
  // start-up, so a 12 ms robot never runs 10 ms gains (gains derived for another period track the ZMP
  // reference with the wrong timing).
  PreviewMpc::Parameters m = p.mpc;
  m.cycle_time = p.cycle_time;
  m.com_height = p.com_height;
  return m;
}

// The estimator, the phase-space bounds and the LIPM of the timing rule share the engine's T and h.
StateEstimator::Parameters estimatorParameters(const WalkingEngine::Parameters& p) {
  StateEstimator::Parameters e = p.estimator;
  e.cycle_time = p.cycle_time;
  e.lag_cycles = p.lag_cycles;
  return e;
}
JointPlayEstimator::Parameters playParameters(const WalkingEngine::Parameters& p) {
  JointPlayEstimator::Parameters j = p.play;
  j.cycle_time = p.cycle_time;
  return j;
}
AngularVelocityController::Parameters avcParameters(const WalkingEngine::Parameters& p) {
  AngularVelocityController::Parameters a = p.avc;
  a.lag_cycles = p.lag_cycles;
  a.bounds.com_height = p.com_height;
  a.bounds.gravity = p.mpc.gravity;
  return a;
}
StepTimingController::Parameters timingParameters(const WalkingEngine::Parameters& p) {
  StepTimingController::Parameters t = p.timing;
  t.com_height = p.com_height;
  t.gravity = p.mpc.gravity;
  return t;
}

const WalkingEngine::Parameters& validated(const WalkingEngine::Parameters& p) {
  require(finite(p.cycle_time) && p.cycle_time > 0.0 && p.cycle_time <= 0.1,
          "cycle_time must be in (0, 0.1] s, got " + std::to_string(p.cycle_time));
  require(finite(p.com_height) && p.com_height >= 0.15 && p.com_height <= 0.32,
          "com_height must be in [0.15, 0.32] m (Nao leg geometry), got " + std::to_string(p.com_height));
  require(finite(p.torso_pitch) && std::fabs(p.torso_pitch) <= 0.5,
          "torso_pitch must be within ±0.5 rad, got " + std::to_string(p.torso_pitch));
  require(finite(p.leg_stiffness) && p.leg_stiffness >= 0.0 && p.leg_stiffness <= 1.0,
          "leg_stiffness must be in [0, 1], got " + std::to_string(p.leg_stiffness));
  require(finite(p.arm_stiffness) && p.arm_stiffness >= 0.0 && p.arm_stiffness <= 1.0,
          "arm_stiffness must be in [0, 1], got " + std::to_string(p.arm_stiffness));
  require(p.target_energy_source >= 0 && p.target_energy_source <= 2,
          "target_energy_source must be 0 (parameter), 1 (model) or 2 (model, then measured), got " +
              std::to_string(p.target_energy_source));
  require(p.com_placement_iterations >= 1 && p.com_placement_iterations <= 20,
          "com_placement_iterations must be in [1, 20], got " +
              std::to_string(p.com_placement_iterations));
  return p;
}

Eigen::Isometry3d groundPose(double x, double y, double z, double yaw) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(x, y, z);
  T.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

double yawOf(const Eigen::Isometry3d& T) { return std::atan2(T.linear()(1, 0), T.linear()(0, 0)); }

bool sameRequest(const WalkRequest& a, const WalkRequest& b) {
  return a.mode == b.mode && a.vx == b.vx && a.vy == b.vy && a.vtheta == b.vtheta;
}

}  // namespace

const char* balanceModeName(BalanceMode m) {
  switch (m) {
    case BalanceMode::Open: return "open";
    case BalanceMode::AngularVelocity: return "avc";
    case BalanceMode::StepTiming: return "timing";
    case BalanceMode::Both: return "both";
    case BalanceMode::Full: return "full";
  }
  return "?";
}

std::string balanceModeList(const char* separator, const char* last_separator) {
  std::string out;
  for (std::size_t i = 0; i < kBalanceModes.size(); ++i) {
    if (i > 0) out += (i + 1 == kBalanceModes.size() && last_separator) ? last_separator : separator;
    out += balanceModeName(kBalanceModes[i]);
  }
  return out;
}

bool parseBalanceMode(const char* text, BalanceMode& out) {
  if (!text) return false;
  for (BalanceMode m : kBalanceModes) {
    if (std::strcmp(text, balanceModeName(m)) == 0) {
      out = m;
      return true;
    }
  }
  return false;
}

WalkingEngine::WalkingEngine() : WalkingEngine(Parameters{}) {}

WalkingEngine::WalkingEngine(const Parameters& p)
    : params_(validated(p)),
      mpc_x_(mpcParameters(params_)),
      mpc_y_(mpcParameters(params_)),
      planner_(params_.planner),
      zmp_(params_.zmp),
      swing_(params_.swing),
      lift_(params_.lift),
      play_(playParameters(params_)),
      kinematics_(params_.kinematics),
      estimator_(estimatorParameters(params_)),
      avc_(avcParameters(params_)),
      timing_(timingParameters(params_)),
      sagittal_(params_.sagittal),
      location_(locationParameters(params_)),
      balance_(params_.balance),
      ref_x_(static_cast<std::size_t>(mpc_x_.horizon())),
      ref_y_(static_cast<std::size_t>(mpc_y_.horizon())) {
  // Arms and head as in the robot model's recommended stand (hanging, slightly abducted, clear of the legs).
  arm_pose_ = ::naowalk::standingPose();
  // The upper body does not move relative to the torso, so its mass moment is computed once; the
  // torso placement then only recomputes the legs (centerOfMass = (upper + legs) / M).
  upper_body_moment_ = massMoment(arm_pose_, Link::Torso, Link::RWrist);
  // E_t (paper-notes.md §3): the rule must be silent in undisturbed walking, so the target is the gait's own
  // exchange energy — first that of the ideal cart-table gait, later (source 2) the robot's measured one.
  model_target_energy_ = modelTargetEnergy();
  TargetEnergyCalibrator::Parameters cal = params_.calibration;
  cal.fallback = params_.target_energy_source == 0 ? params_.timing.target_energy : model_target_energy_;
  calibrator_ = TargetEnergyCalibrator(cal);
  reset();
  // The standing pose is part of the engine's contract (the module ramps into it): it must be reachable.
  require(!telemetry_.ik_unreachable,
          "the standing pose is unreachable: com_height " + std::to_string(params_.com_height) +
              " m with foot_separation " + std::to_string(params_.planner.foot_separation) + " m");
}

void WalkingEngine::reset() noexcept {
  const double half = 0.5 * params_.planner.foot_separation;
  planner_.reset(0.0, Pose2{0.0, half, 0.0}, Pose2{0.0, -half, 0.0});
  const Eigen::Vector2d zmp0 = zmp_.at(planner_.plan(), 0.0);
  state_x_ = Eigen::Vector3d(zmp0.x(), 0.0, 0.0);
  state_y_ = Eigen::Vector3d(zmp0.y(), 0.0, 0.0);
  cycle_ = 0;
  last_request_ = WalkRequest::stand();
  com_offset_torso_.setZero();
  telemetry_ = Telemetry{};
  estimator_.reset();
  avc_.reset(state_y_);
  sagittal_.reset();
  lift_.reset();
  play_.reset();
  location_.reset();
  location_step_ = -1.0;
  calibrator_.reset();
  timing_.setTargetEnergy(calibrator_.target());
  calibrated_step_begin_ = -1.0;

  JointArray q = arm_pose_;
  const FeetPose feet = feetAt(0.0);
  // Converge fully (construction time, not the cycle): the standing pose is the module's ramp target.
  for (int pass = 0; pass < 20; ++pass) {
    placeTorsoAndSolve({state_x_.x(), state_y_.x(), params_.com_height}, 0.0, feet, 0.5, q);
    if (telemetry_.com_placement_residual < 1e-9) break;
  }
  standing_pose_ = q;
  measured_heading_ = 0.0;
  commanded_heading_.fill(telemetry_.torso.theta);
  heading_head_ = 0;
  last_torso_ = telemetry_.torso.position();
  telemetry_.odometry = telemetry_.torso;
  telemetry_.heading_error = 0.0;
  telemetry_.com_x = state_x_;
  telemetry_.com_y = state_y_;
  telemetry_.com_z = params_.com_height;
  telemetry_.zmp_reference = zmp0;
  telemetry_.zmp = zmp0;
  telemetry_.balance = balance_;
}

bool WalkingEngine::isWalking() const noexcept {
  const StepPlan& plan = planner_.plan();
  const double now = static_cast<double>(cycle_) * params_.cycle_time;
  for (std::size_t i = plan.indexAt(now); i < plan.size(); ++i)
    if (plan[i].support != Support::Double) return true;
  return false;
}

WalkingEngine::FeetPose WalkingEngine::feetAt(double t) const noexcept {
  const StepPlan& plan = planner_.plan();
  const Step& step = plan[plan.indexAt(t)];
  if (step.support == Support::Double) {
    return {groundPose(step.left.x, step.left.y, 0.0, step.left.theta),
            groundPose(step.right.x, step.right.y, 0.0, step.right.theta)};
  }
  const Pose2 support = step.supportFoot();
  const Pose2 from = step.swingStart();
  Eigen::Isometry3d swing = groundPose(from.x, from.y, 0.0, from.theta);
  if (t > step.swingBegin()) {
    const SwingFootTrajectory::Sample s =
        swing_.evaluate(support.relative(from), support.relative(step.swing_target), t - step.swingBegin(),
                        step.nominalSwingDuration(), std::max(0.0, step.t_end - t),
                        params_.swing.step_height + lift_.extra(step.swingSide()) + pushLift(step));
    const Eigen::Vector2d p = support.toParent(s.position.head<2>());
    swing = groundPose(p.x(), p.y(), s.position.z(), support.theta + s.yaw);
  }
  const Eigen::Isometry3d stance = groundPose(support.x, support.y, 0.0, support.theta);
  return step.support == Support::Left ? FeetPose{stance, swing} : FeetPose{swing, stance};
}

double WalkingEngine::pushLift(const Step& step) const noexcept {
  // The step location controller's push lift (step_location_controller.hpp) belongs to the step it was computed
  // in; the feet may be evaluated one cycle into the next.
  return step.t_begin == location_step_ ? telemetry_.location.lift : 0.0;
}

double WalkingEngine::modelTargetEnergy() const {
  // Walk on the spot with the ideal cart-table model for a few steps and record E_sw (Eq. 14) at each
  // exchange, exactly as the online calibration does with the measured CoM (construction only: allocates).
  FootstepPlanner planner(params_.planner);
  const double half = 0.5 * params_.planner.foot_separation;
  planner.reset(0.0, Pose2{0.0, half, 0.0}, Pose2{0.0, -half, 0.0});
  planner.setRequest(WalkRequest::walkOnSpot());
  const double T = params_.cycle_time;
  const std::size_t N = ref_x_.size();
  std::vector<double> rx(N), ry(N);
  Eigen::Vector3d y = Eigen::Vector3d::Zero();
  TargetEnergyCalibrator cal(params_.calibration);
  double last_begin = -1.0;
  for (int k = 0; k < 1500 && !cal.calibrated(); ++k) {
    const double t = k * T;
    planner.update(t, t + static_cast<double>(N + 1) * T + params_.zmp.lead_time);
    zmp_.fill(planner.plan(), t, T, N, rx.data(), ry.data());
    y = mpc_y_.advance(y, mpc_y_.jerk(y, ry.data()));
    const StepPlan& plan = planner.plan();
    // The exchange as timeExchange sees it: the ZMP reference's jump, zmp.lead_time before the touchdown.
    const double ts = t + T + params_.zmp.lead_time;
    const Step& st = plan[plan.indexAt(ts)];
    if (st.support == Support::Double || st.t_end - ts > T + 1e-9 || st.t_begin == last_begin) continue;
    last_begin = st.t_begin;
    const Pose2 sup = st.supportFoot();
    cal.addExchange(StepTimingController::orbitalEnergy(y.x() - sup.y, y.y(), st.swing_target.y - sup.y,
                                                        timing_.k()));
  }
  return cal.calibrated() ? cal.target() : params_.timing.target_energy;
}

Side WalkingEngine::estimate(const SensorFrame& sensors, const Step& current, double t, bool walking) noexcept {
  // Which foot the sole angle and the measured CoM refer to: the support foot. While standing, the foot
  // that carries clearly more of the measured weight (> 60 % of the FSR total): that is the foot the robot
  // pivots on when it tips (paper §4.1, the tilt-and-release experiment). Only when the load is shared
  // (both soles flat, θ ≈ 0 either way) the foot the commanded CoM is closer to. (Choosing by the
  // commanded CoM alone made the angular-velocity controller chatter on a robot resting on one sole edge:
  // its own CoM shift flipped the reference foot, and with it the sole-angle zero, every few cycles.)
  Side side = current.support == Support::Right ? Side::Right : Side::Left;
  if (current.support == Support::Double) {
    double fl = 0.0, fr = 0.0;
    for (std::size_t i = 0; i < 4; ++i) {
      fl += finite(sensors.fsr[i]) ? std::max(0.0, sensors.fsr[i]) : 0.0;
      fr += finite(sensors.fsr[i + 4]) ? std::max(0.0, sensors.fsr[i + 4]) : 0.0;
    }
    const double total = fl + fr;
    if (total > params_.estimator.contact_on && fl > 0.6 * total) side = Side::Left;
    else if (total > params_.estimator.contact_on && fr > 0.6 * total) side = Side::Right;
    else
      side = std::fabs(state_y_.x() - current.left.y) <= std::fabs(state_y_.x() - current.right.y) ? Side::Left
                                                                                                  : Side::Right;
  }
  EstimatorInput in;
  // Measured legs; the upper body is taken at its commanded, fixed pose (the walk never moves it), which
  // halves the cost of the measured CoM.
  in.com_torso = (upper_body_moment_ + massMoment(sensors.position, Link::LPelvis, Link::RAnkle)) / totalMass();
  in.support_sole_torso = kinematics_.forward(side, LegKinematics::legAngles(sensors.position, side));
  // The lift the swing leg really makes (the encoders measure the link side of the gears; SwingLiftAdaptation).
  const Side swing_side = other(side);
  const Eigen::Isometry3d swing_sole_torso =
      kinematics_.forward(swing_side, LegKinematics::legAngles(sensors.position, swing_side));
  telemetry_.swing_height_measured =
      (in.support_sole_torso.inverse(Eigen::Isometry) * swing_sole_torso).translation().z();
  in.commanded_torso_roll = 0.0;  // the torso is commanded upright (yaw and a constant pitch only)
  in.commanded_com = Eigen::Vector2d(state_x_.x(), state_y_.x());
  in.support_pose = side == Side::Left ? current.left : current.right;
  in.support = side;
  in.double_support = ZmpReference::phase(current, t) == Support::Double;
  in.standing = current.support == Support::Double && !walking;
  telemetry_.estimate = estimator_.update(sensors, in);
  return side;
}

void WalkingEngine::timeExchange(const Step& current, double t) noexcept {
  telemetry_.timing = StepTimingDecision{};
  telemetry_.timing_active = false;
  // The rule times the exchange of the pendulum origin, i.e. the jump of the ZMP reference, which runs
  // zmp.lead_time ahead of the foot's touchdown (zmp_reference.hpp): Δt_sch counts to that jump, E_t is
  // measured there, and once the reference has moved to the next foot the step is no longer delayed (a
  // delay then would pull the reference back onto the foot the robot is leaving).
  const double to_switch = current.t_end - params_.zmp.lead_time - t;
  if (current.support == Support::Double || t < current.swingBegin() || !(to_switch > 0.0)) return;
  const EstimatedState& e = telemetry_.estimate;
  StepTimingInput in;
  // Measured CoM relative to the support sole point (the pendulum origin). The measurement shows the
  // robot lag_cycles ago (paper §4.1: four 10 ms cycles) plus the low-pass of the estimator, while the
  // scheduled time to exchange Δt_sch is counted from now: the rule compares the two only once the state
  // is carried forward over that lag, on the same LIPM about the same pivot the rule itself uses (Eqs.
  // 12–14: y(t+L) = y cosh kL + ẏ/k sinh kL). Without it the 45 % rule and the edge bound judged a
  // ~50 ms old CoM and delayed almost every undisturbed step on the simulated robot.
  Eigen::Vector2d com, com_v;
  measuredComNow(com, com_v);
  in.com_y = com.y();
  in.com_vy = com_v.y();
  in.step_y = current.supportFoot().relative(current.swing_target).y;
  in.support = current.support == Support::Left ? Side::Left : Side::Right;
  in.time_to_exchange = to_switch;
  in.delay_applied = current.stretch;
  in.cycle_time = params_.cycle_time;
  in.swing_foot_loaded = e.contact[index(other(in.support))];
  in.forward_speed = current.speed.x;  // the delay cap while walking (step_timing_controller.hpp)
  StepTimingDecision d = timing_.update(in);

  // Online calibration of E_t on the first nominal exchanges; the rule stays silent until it is done.
  const bool calibrating = params_.target_energy_source == 2 && !calibrator_.calibrated();
  if (calibrating) {
    if (in.time_to_exchange <= params_.cycle_time + 1e-9 && current.stretch == 0.0 &&
        current.t_begin != calibrated_step_begin_) {
      calibrated_step_begin_ = current.t_begin;
      calibrator_.addExchange(timing_.energyOf(in));
      if (calibrator_.calibrated()) timing_.setTargetEnergy(calibrator_.target());
    }
    d.delay = 0.0;
    d.reason = DelayReason::None;
  }
  telemetry_.timing = d;
  telemetry_.timing_active = usesStepTiming(balance_) && !calibrating;
  if (telemetry_.timing_active && d.delay > 0.0) planner_.stretchCurrentStep(t, d.delay);
}

double WalkingEngine::planUntil(double t) const noexcept {
  // The ZMP preview p_{k+1..k+N} samples the plan zmp.lead_time ahead of its own instants.
  return t + static_cast<double>(ref_x_.size() + 1) * params_.cycle_time + params_.zmp.lead_time;
}

void WalkingEngine::measuredComNow(Eigen::Vector2d& position, Eigen::Vector2d& velocity,
                                   double* inertial_lateral_velocity) const noexcept {
  const EstimatedState& e = telemetry_.estimate;
  const double lag = params_.lag_cycles * params_.cycle_time + params_.estimator.com_time_constant;
  for (int i = 0; i < 2; ++i) lipmPredict(e.com[i], e.com_velocity[i], timing_.k(), lag, position[i], velocity[i]);
  if (inertial_lateral_velocity) {
    // Only the velocity of this prediction is used: the controller pairs it with the kinematic prediction's position,
    // so of the velocity's weight in that capture point e^{ωL} the kinematic velocity keeps sinh(ωL) (23 % at L = 50 ms).
    // The consistent form, (y + v_inertial/ω)·e^{ωL}, measured the same envelope within 0.03 N·s (experiments.md).
    double y = 0.0;
    lipmPredict(e.com.y(), e.com_velocity_inertial.y(), timing_.k(), lag, y, *inertial_lateral_velocity);
  }
}

void WalkingEngine::locateStep(const Step& current, double t) noexcept {
  // Capture-point step location (step_location_controller.hpp), on the same clock as the timing rule: the
  // error is carried to the jump of the ZMP reference, zmp.lead_time before the touchdown.
  const bool single = current.support != Support::Double && !std::isinf(current.t_end);
  const Pose2 support = current.supportFoot();
  StepLocationController::Input in;
  in.cycle_time = params_.cycle_time;
  in.step_begin = current.t_begin;
  if (single) {
    measuredComNow(in.measured_com, in.measured_velocity, &in.inertial_lateral_velocity);
    in.commanded_com = support.toLocal(Eigen::Vector2d(state_x_.x(), state_y_.x()));
    in.commanded_velocity = Eigen::Rotation2Dd(-support.theta) * Eigen::Vector2d(state_x_.y(), state_y_.y());
    in.time_to_switch = current.t_end - params_.zmp.lead_time - t;
    in.swing_side = current.swingSide();
    in.fast_turn = planner_.fastTurn(current);
  }
  in.measuring = single && !telemetry_.estimate.anyFault();
  in.active = in.measuring && usesStepLocation(balance_);
  telemetry_.location = location_.update(in);
  if (single && telemetry_.location.changed) {
    const Pose2 before = support.relative(current.swing_target);
    // A pushed step may reach push_reach ahead of and push_reach_backward behind the support foot, beyond the
    // planning box (step_location_controller.hpp).
    const bool pushed = telemetry_.location.push_detected;
    const double reach = pushed ? params_.location.push_reach : params_.planner.max_step_forward;
    const double reach_back = pushed ? params_.location.push_reach_backward : 0.0;
    const Pose2 after = planner_.relocateCurrentStep(t, telemetry_.location.correction, reach, reach_back, nullptr);
    planner_.update(t, planUntil(t));
    // The commanded CoM moves with the foot along the support foot's x by com_shift of the relocation, of its
    // first max_sagittal from the planned target only (worn joints: worn_com_shift; step_location_controller.hpp).
    const double shift = telemetry_.play.worn ? params_.location.worn_com_shift : params_.location.com_shift;
    const double planned = support.relative(current.planned_target).x, m = params_.location.max_sagittal;
    const double moved = std::clamp(after.x - planned, -m, m) - std::clamp(before.x - planned, -m, m);
    const Eigen::Vector2d d = Eigen::Rotation2Dd(support.theta) * Eigen::Vector2d(shift * moved, 0.0);
    state_x_.x() += d.x();
    state_y_.x() += d.y();
  }
  telemetry_.location_target = support.relative(current.swing_target);
  location_step_ = current.t_begin;
}

void WalkingEngine::updateOdometry(const EstimatedState& est) noexcept {
  // Heading: integrate the world yaw rate of the bias-corrected gyro (ZYX Euler rates), compare with the
  // commanded heading of lag_cycles ago (what the gyro sees now), and turn the commanded torso motion by
  // the difference, which is what the feet slipped. An invalid gyro sample holds the difference.
  const double T = params_.cycle_time;
  const Pose2& cmd = telemetry_.torso;
  const std::size_t n = commanded_heading_.size();
  const double delayed = commanded_heading_[(heading_head_ + n - static_cast<std::size_t>(params_.lag_cycles)) % n];
  const double error_before = telemetry_.heading_error;
  const double cp = std::cos(est.pitch);
  if (!est.gyro_invalid && !est.imu_stuck && std::fabs(cp) > 0.1) {
    const Eigen::Vector3d& w = est.angular_velocity;
    measured_heading_ += T * (std::sin(est.roll) * w.y() + std::cos(est.roll) * w.z()) / cp;
  } else {
    measured_heading_ = delayed + error_before;
  }
  heading_head_ = (heading_head_ + 1) % n;
  commanded_heading_[heading_head_] = cmd.theta;
  telemetry_.heading_error = wrapAngle(measured_heading_ - delayed);
  const Eigen::Vector2d step = Eigen::Rotation2Dd(telemetry_.heading_error) * (cmd.position() - last_torso_);
  last_torso_ = cmd.position();
  Pose2& odo = telemetry_.odometry;
  odo = Pose2{odo.x + step.x(), odo.y + step.y(), wrapAngle(cmd.theta + telemetry_.heading_error)};
}

void WalkingEngine::placeTorsoAndSolve(const Eigen::Vector3d& com, double torso_yaw,
                                       const FeetPose& feet, double left_weight,
                                       JointArray& q) noexcept {
  // Fixed point: the torso position p satisfies p + R·c(q(p)) = com, where c is the whole-body CoM in
  // the torso frame and q(p) the leg IK for that torso position. Only the legs (≈ 30 % of the mass) move
  // with p, so the iteration contracts quickly; the warm start makes one pass nearly exact.
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(torso_yaw, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(params_.torso_pitch, Eigen::Vector3d::UnitY()))
                                .toRotationMatrix();
  Eigen::Vector3d c = com_offset_torso_;
  Eigen::Isometry3d torso = Eigen::Isometry3d::Identity();
  torso.linear() = R;
  bool unreachable = false, limited = false;
  double hyp_residual = 0.0;
  for (int i = 0; i < params_.com_placement_iterations; ++i) {
    torso.translation() = com - R * c;
    const Eigen::Isometry3d inv = torso.inverse(Eigen::Isometry);
    const LegKinematics::Solution sol =
        kinematics_.inverse(inv * feet.left, inv * feet.right, left_weight, q);
    unreachable = !sol.reachable;
    limited = sol.limited;
    hyp_residual = sol.hip_yaw_pitch_residual;
    c = (upper_body_moment_ + massMoment(q, Link::LPelvis, Link::RAnkle)) / totalMass();
  }
  com_offset_torso_ = c;
  telemetry_.com_placement_residual = (torso.translation() + R * c - com).norm();
  telemetry_.ik_unreachable = unreachable;
  telemetry_.ik_limited = limited;
  telemetry_.hip_yaw_pitch_residual = hyp_residual;
  telemetry_.torso = Pose2{torso.translation().x(), torso.translation().y(), torso_yaw};
  telemetry_.torso_height = torso.translation().z();
}

MotorCommand WalkingEngine::step(const SensorFrame& sensors, const WalkRequest& request) noexcept {
  const double T = params_.cycle_time;
  const double t = static_cast<double>(cycle_) * T;
  const std::size_t N = ref_x_.size();

  // 1. Footstep planner: a changed request applies from the next step that has not started.
  telemetry_.request_clipped = false;
  telemetry_.request_rejected = false;
  if (!sameRequest(request, last_request_)) {
    const FootstepPlanner::RequestReport report = planner_.setRequest(request);
    telemetry_.request_clipped = report.clipped;
    telemetry_.request_rejected = report.rejected;
    telemetry_.request_applied = report.applied;
    last_request_ = request;
  }
  planner_.update(t, planUntil(t));

  // 2. State estimation from the measured joints and the IMU/FSRs (always: it is telemetry too).
  const Step& now = planner_.plan()[planner_.plan().indexAt(t)];
  const bool walking = isWalking();  // the estimator's bias gate and the AVC's lead both depend on it
  const Side side = estimate(sensors, now, t, walking);
  // 2b. Worn joints (joint_play_estimator.hpp): a robot with worn gears turns from foot_separation and at most
  //     planner.worn_turn_speed (from the next step not started), and lifts its feet lift.worn_extra higher (3c,
  //     from the next swing).
  telemetry_.play = play_.update(sensors.position, walking);
  planner_.setWornJoints(telemetry_.play.worn);

  // 3. Step-timing control (paper §4.2): may move this step's exchange, and with it every later step,
  //    one cycle later — before the ZMP preview is sampled, so the preview shifts too.
  timeExchange(now, t);
  // 3b. Step location (beyond the paper, `full`): may move this step's swing target toward the measured capture
  //     point; the steps after it are re-planned from the moved foot, again before the preview is sampled.
  locateStep(now, t);
  // 3c. The lift of the next steps from the lift the swing leg really made (swing_lift_adaptation.hpp).
  const bool single = now.support != Support::Double;
  lift_.update({now.t_begin, single && t >= now.swingBegin(), single ? now.swingSide() : Side::Left,
                telemetry_.swing_height_measured, telemetry_.location.push_detected, telemetry_.play.worn});
  telemetry_.lift_extra = single ? lift_.extra(now.swingSide()) + pushLift(now) : 0.0;

  // 4. ZMP reference p_{k+1} .. p_{k+N} (paper-notes.md §1: the column starts one sample ahead).
  zmp_.fill(planner_.plan(), t, T, N, ref_x_.data(), ref_y_.data());

  // 5. Preview MPC, one per axis (paper Eq. 2 in gain-row form, paper-notes.md §1). The lateral MPC sees its
  //    commanded state shifted by the angular-velocity controller's y_c = −K_c·θ (Eq. 7, Fig. 4; plus the
  //    phase lead while standing); the offset enters the feedback only, and the commanded state is
  //    bounded in phase space (Fig. 5).
  //    The controller works on the support foot's lateral axis n = (−sin ψ, cos ψ) (its sole angle is a roll of
  //    that foot): after a turn the odometry y axis is no longer the robot's lateral direction, and an offset
  //    along it pushed a turned robot forward or backward (it fell turning at 1 rad/s with the controller on).
  const bool avc_on = usesAngularVelocityControl(balance_);
  const Pose2& support_pose = side == Side::Left ? now.left : now.right;
  const Eigen::Vector2d n(-std::sin(support_pose.theta), std::cos(support_pose.theta));
  const double support_lat = n.x() * support_pose.x + n.y() * support_pose.y;
  const EstimatedState& est = telemetry_.estimate;
  const Eigen::Vector3d lat = n.x() * state_x_ + n.y() * state_y_;
  telemetry_.avc = avc_.update({est.sole_angle, est.sole_angle_rate, lat, support_lat, side, avc_on, walking});
  Eigen::Vector3d seen_x = state_x_, seen_y = state_y_;
  if (avc_on) {
    const Eigen::Vector3d d = telemetry_.avc.fused_state - lat;
    seen_x += n.x() * d;
    seen_y += n.y() * d;
  }
  const double ux = mpc_x_.jerk(seen_x, ref_x_.data());
  const double uy = mpc_y_.jerk(seen_y, ref_y_.data());
  state_x_ = mpc_x_.advance(state_x_, ux);
  state_y_ = mpc_y_.advance(state_y_, uy);
  telemetry_.commanded_bounds = PhaseBoundReport{};
  if (avc_on) {
    const Eigen::Vector3d lat1 = n.x() * state_x_ + n.y() * state_y_;
    const Eigen::Vector3d d = avc_.bound(lat1, support_lat, side, &telemetry_.commanded_bounds) - lat1;
    state_x_ += n.x() * d;
    state_y_ += n.y() * d;
  }

  // 6. Feet at the commanded instant t_{k+1}.
  const double t1 = t + T;
  const StepPlan& plan = planner_.plan();
  const Step& current = plan[plan.indexAt(t1)];
  const FeetPose feet = feetAt(t1);

  // 7. Torso placement and leg IK. HipYawPitch weight: the support leg's ideal value, blended linearly
  //    from the previous support during the double-support share.
  const Support phase = ZmpReference::phase(current, t1);
  double left_weight = LegKinematics::leftWeightForSupport(current.support);
  const std::size_t ci = plan.indexAt(t1);
  if (current.support != Support::Double && ci > 0 && current.double_support > 0.0 &&
      t1 < current.t_begin + current.double_support) {
    const double s = (t1 - current.t_begin) / current.double_support;
    left_weight = LegKinematics::leftWeightForSupport(plan[ci - 1].support) * (1.0 - s) + left_weight * s;
  }
  const double left_yaw = yawOf(feet.left), right_yaw = yawOf(feet.right);
  const double torso_yaw = left_yaw + 0.5 * wrapAngle(right_yaw - left_yaw);
  JointArray q = arm_pose_;
  placeTorsoAndSolve({state_x_.x(), state_y_.x(), params_.com_height}, torso_yaw, feet, left_weight, q);

  updateOdometry(est);

  // 8. Sagittal gyro balance on the legs that carry the robot (both in double support, never the swing leg); during
  //    a sagittal push also the hip strategy (sagittal_balance.hpp).
  const bool push = usesStepLocation(balance_) && telemetry_.location.push_detected;
  const bool sagittal_push = push && telemetry_.location.sagittal_push;
  telemetry_.sagittal =
      sagittal_.update({est.pitch, est.angular_velocity.y(), params_.torso_pitch, T, push, sagittal_push});
  const bool left_loaded = phase != Support::Right, right_loaded = phase != Support::Left;
  for (const auto& [loaded, hip, ankle] : {std::tuple{left_loaded, Joint::LHipPitch, Joint::LAnklePitch},
                                         std::tuple{right_loaded, Joint::RHipPitch, Joint::RAnklePitch}}) {
    if (!loaded) continue;
    q[index(hip)] += telemetry_.sagittal.hip;
    q[index(ankle)] += telemetry_.sagittal.ankle;
  }

  // 9. Output.
  MotorCommand cmd;
  cmd.position = q;
  play_.recordCommand(q);
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const bool leg = i >= index(Joint::LHipYawPitch) && i <= index(Joint::RAnkleRoll);
    cmd.stiffness[i] = leg ? params_.leg_stiffness : params_.arm_stiffness;
  }

  Telemetry& tm = telemetry_;
  tm.cycle = ++cycle_;
  tm.time = t1;
  tm.support = phase;
  tm.time_to_exchange = current.t_end - t1;
  tm.zmp_reference = Eigen::Vector2d(ref_x_[0], ref_y_[0]);
  tm.zmp = Eigen::Vector2d(mpc_x_.zmp(state_x_), mpc_y_.zmp(state_y_));
  tm.com_x = state_x_;
  tm.com_y = state_y_;
  tm.com_z = params_.com_height;
  tm.jerk = Eigen::Vector2d(ux, uy);
  tm.left_foot = feet.left.translation();
  tm.right_foot = feet.right.translation();
  tm.left_yaw = left_yaw;
  tm.right_yaw = right_yaw;
  tm.balance = balance_;
  tm.step_stretch = current.stretch;
  tm.target_energy = timing_.targetEnergy();
  tm.target_energy_calibrated = params_.target_energy_source == 2 ? calibrator_.calibrated() : false;
  return cmd;
}

}  // namespace naowalk
