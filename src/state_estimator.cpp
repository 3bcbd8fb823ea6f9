#include "naowalk/state_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace naowalk {
namespace {

void require(bool ok, const char* name, const char* limit) {
  if (!ok) throw std::invalid_argument(std::string("StateEstimator: ") + name + " must be " + limit);
}

bool finite(double v) { return std::isfinite(v); }

bool inRange(const Eigen::Vector3d& v, double max_abs) {
  return v.allFinite() && v.cwiseAbs().maxCoeff() <= max_abs;
}

// First-order low-pass weight for a step dt and time constant tau (tau = 0: pass-through).
double lowPassWeight(double dt, double tau) { return tau > 0.0 ? dt / (tau + dt) : 1.0; }

int ringIndex(int head, int back, int size) { return ((head - back) % size + size) % size; }

}  // namespace

StateEstimator::StateEstimator() : StateEstimator(Parameters{}) {}

StateEstimator::StateEstimator(const Parameters& p) : params_(p) {
  require(finite(p.cycle_time) && p.cycle_time > 0.0 && p.cycle_time <= 0.1, "cycle_time", "in (0, 0.1] s");
  require(finite(p.max_dt_factor) && p.max_dt_factor >= 1.0, "max_dt_factor", ">= 1");
  require(finite(p.accel_time_constant) && p.accel_time_constant > 0.0, "accel_time_constant",
          "finite and > 0 s");
  require(finite(p.accel_gate) && p.accel_gate > 0.0, "accel_gate", "finite and > 0 m/s^2");
  require(finite(p.bias_time_constant) && p.bias_time_constant > 0.0, "bias_time_constant",
          "finite and > 0 s");
  require(finite(p.still_gyro) && p.still_gyro > 0.0, "still_gyro", "finite and > 0 rad/s");
  require(finite(p.still_accel) && p.still_accel > 0.0, "still_accel", "finite and > 0 m/s^2");
  require(p.init_cycles >= 1 && p.init_cycles <= 50, "init_cycles", "in [1, 50]");
  require(p.init_timeout_cycles >= p.init_cycles && p.init_timeout_cycles <= 100000, "init_timeout_cycles",
          "in [init_cycles, 100000]");
  require(finite(p.max_gyro) && p.max_gyro > 0.0, "max_gyro", "finite and > 0 rad/s");
  require(finite(p.max_accel) && p.max_accel > kGravity, "max_accel", "finite and > 9.81 m/s^2");
  require(finite(p.max_fsr) && p.max_fsr > 0.0, "max_fsr", "finite and > 0 N");
  require(finite(p.fsr_tolerance) && p.fsr_tolerance >= 0.0, "fsr_tolerance", "finite and >= 0 N");
  require(finite(p.contact_off) && p.contact_off >= 0.0, "contact_off", "finite and >= 0 N");
  require(finite(p.contact_on) && p.contact_on > p.contact_off, "contact_on", "finite and > contact_off");
  require(finite(p.flat_sensor) && p.flat_sensor >= 0.0, "flat_sensor", "finite and >= 0 N");
  require(p.flat_cycles >= 1, "flat_cycles", ">= 1");
  require(finite(p.flat_rate) && p.flat_rate > 0.0, "flat_rate", "finite and > 0 rad/s");
  require(p.lag_cycles >= 0 && p.lag_cycles <= kMaxLag, "lag_cycles", "in [0, 32]");
  require(finite(p.com_time_constant) && p.com_time_constant >= 0.0, "com_time_constant",
          "finite and >= 0 s");
  require(finite(p.velocity_time_constant) && p.velocity_time_constant >= 0.0, "velocity_time_constant",
          "finite and >= 0 s");
  require(finite(p.inertial_velocity_time) && p.inertial_velocity_time >= 0.0 && p.inertial_velocity_time <= 10.0,
          "inertial_velocity_time", "in [0, 10] s");
  require(p.stuck_cycles >= 0 && p.stuck_cycles <= kMaxStuck, "stuck_cycles", "in [0, 60]");
  require(p.sole_angle_source == 0 || p.sole_angle_source == 1, "sole_angle_source",
          "0 (torso roll) or 1 (kinematic: support sole)");
  reset();
}

void StateEstimator::reset() noexcept {
  state_ = EstimatedState{};
  roll_cmd_.fill(0.0);
  com_cmd_.fill(Eigen::Vector2d::Zero());
  head_ = 0;
  lag_primed_ = false;
  last_roll_cmd_delayed_ = 0.0;
  last_time_ = 0.0;
  have_time_ = false;
  last_gyro_raw_.setZero();
  last_accel_raw_.setZero();
  have_imu_ = false;
  fsr_good_.fill(0.0);
  last_input_ = EstimatorInput{};
  orient_hist_.fill(Eigen::Vector2d::Zero());
  orient_head_ = 0;
  flat_count_ = {{0, 0}};
  init_run_ = 0;
  init_seen_ = 0;
  init_sum_.setZero();
  have_com_ = false;
  com_side_ = Side::Left;
  com_raw_prev_.setZero();
  accel_point_velocity_.setZero();
  have_inertial_ = false;
}

const EstimatedState& StateEstimator::update(const SensorFrame& s, const EstimatorInput& raw_in) noexcept {
  EstimatedState& st = state_;
  st.gyro_invalid = st.accel_invalid = st.fsr_invalid = st.time_invalid = st.input_invalid = false;
  st.sole_zero_reset = false;
  st.accel_used = st.bias_updating = false;

  // ---- time step ----
  const double T = params_.cycle_time;
  double dt = T;
  if (!finite(s.time)) {
    st.time_invalid = true;
    last_time_ = have_time_ ? last_time_ + T : 0.0;
  } else if (have_time_) {
    const double d = s.time - last_time_;
    if (d > 0.0 && d <= params_.max_dt_factor * T) {
      dt = d;
    } else {
      st.time_invalid = true;  // clock jump or going backwards: nominal step, resynchronise
    }
    last_time_ = s.time;
  } else {
    last_time_ = s.time;
  }
  have_time_ = true;
  st.time = last_time_;
  st.dt = dt;

  // ---- inputs: replace non-finite fields by their last good value ----
  EstimatorInput in = raw_in;
  if (!in.com_torso.allFinite()) {
    in.com_torso = last_input_.com_torso;
    st.input_invalid = true;
  }
  if (!in.support_sole_torso.matrix().allFinite()) {
    in.support_sole_torso = last_input_.support_sole_torso;
    st.input_invalid = true;
  }
  if (!finite(in.commanded_torso_roll)) {
    in.commanded_torso_roll = last_input_.commanded_torso_roll;
    st.input_invalid = true;
  }
  if (!in.accelerometer_torso.allFinite()) {
    in.accelerometer_torso = last_input_.accelerometer_torso;
    st.input_invalid = true;
  }
  if (!in.commanded_com.allFinite()) {
    in.commanded_com = last_input_.commanded_com;
    st.input_invalid = true;
  }
  if (!finite(in.support_pose.x) || !finite(in.support_pose.y) || !finite(in.support_pose.theta)) {
    in.support_pose = last_input_.support_pose;
    st.input_invalid = true;
  }
  last_input_ = in;

  // ---- lag line of the commands (paper §4.1: the commands are delayed by the system lag) ----
  if (!lag_primed_) {
    roll_cmd_.fill(in.commanded_torso_roll);
    com_cmd_.fill(in.commanded_com);
    lag_primed_ = true;
  }
  head_ = (head_ + 1) % (kMaxLag + 1);
  roll_cmd_[static_cast<std::size_t>(head_)] = in.commanded_torso_roll;
  com_cmd_[static_cast<std::size_t>(head_)] = in.commanded_com;
  const auto delayed = static_cast<std::size_t>(ringIndex(head_, params_.lag_cycles, kMaxLag + 1));

  updateContact(s);
  updateOrientation(s, in, dt);

  // ---- sole angle, lateral sign: the support sole's own roll, or (source 0, paper-notes.md §2) θ = −(measured
  //      roll − delayed commanded roll) ----
  const double roll_cmd_delayed = roll_cmd_[delayed];
  const double roll_rate = st.imu_stuck || st.gyro_invalid ? 0.0 : st.angular_velocity.x();
  st.commanded_torso_roll_delayed = roll_cmd_delayed;
  // Torso orientation without yaw (R = Ry(pitch)·Rx(roll)): the sole angle and the measured CoM use it.
  const Eigen::Matrix3d tilt =
      (Eigen::AngleAxisd(st.pitch, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(st.roll, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  if (params_.sole_angle_source == 1) {
    // The support sole's z axis in the (yaw-free) world frame; roll > 0 tilts it toward −y.
    const Eigen::Vector3d z = tilt * in.support_sole_torso.linear().col(2);
    st.sole_angle_raw = -std::atan2(-z.y(), z.z());
  } else {
    st.sole_angle_raw = -(st.roll - roll_cmd_delayed);
  }
  // The rate for both sources: the gyro less the rate of the delayed commanded torso roll (what the legs
  // were told to do), not the differentiated encoders, which would amplify their 1.5 mrad quantisation to
  // 0.15 rad/s at 100 Hz.
  st.sole_angle_rate = -(roll_rate - (roll_cmd_delayed - last_roll_cmd_delayed_) / dt);
  last_roll_cmd_delayed_ = roll_cmd_delayed;
  for (int f = 0; f < 2; ++f) {
    // Reset the zero of a foot lying flat (all four FSRs loaded), while the torso is not rotating: the
    // accelerometer cannot contain the drift on its own (paper §4.1).
    const bool ok = st.flat[static_cast<std::size_t>(f)] && std::fabs(roll_rate) < params_.flat_rate &&
                    st.initialised && !st.imu_stuck && !st.gyro_invalid;
    int& n = flat_count_[static_cast<std::size_t>(f)];
    n = ok ? std::min(n + 1, params_.flat_cycles) : 0;
    if (n >= params_.flat_cycles) {
      st.sole_zero[static_cast<std::size_t>(f)] = st.sole_angle_raw;
      st.sole_zero_reset = true;
    }
  }
  st.sole_angle = st.sole_angle_raw - st.sole_zero[index(in.support)];
  st.sole_angle_outward = sign(in.support) * st.sole_angle;

  const double heading = updateCom(in, tilt, dt);
  updateInertialVelocity(s, in, tilt, heading, dt);

  // ---- commanded CoM delayed by the lag, for comparison with the measurement ----
  st.commanded_com_delayed = com_cmd_[delayed];
  st.commanded_com_delayed_support = in.support_pose.toLocal(st.commanded_com_delayed);
  return st;
}

void StateEstimator::updateContact(const SensorFrame& s) noexcept {
  EstimatedState& st = state_;
  for (std::size_t i = 0; i < 8; ++i) {
    const double v = s.fsr[i];
    if (finite(v) && v >= -params_.fsr_tolerance && v <= params_.max_fsr) {
      fsr_good_[i] = std::max(v, 0.0);
    } else {
      st.fsr_invalid = true;  // hold this sensor's last good value
    }
    st.fsr[i] = fsr_good_[i];
  }
  for (std::size_t f = 0; f < 2; ++f) {
    double sum = 0.0;
    bool all = true;
    for (std::size_t j = 0; j < 4; ++j) {
      sum += fsr_good_[4 * f + j];
      all = all && fsr_good_[4 * f + j] >= params_.flat_sensor;
    }
    st.foot_force[f] = sum;
    // Hysteresis: grazing contacts between contact_off and contact_on keep the previous state.
    if (sum > params_.contact_on) st.contact[f] = true;
    if (sum < params_.contact_off) st.contact[f] = false;
    st.flat[f] = st.contact[f] && all;
  }
}

void StateEstimator::updateOrientation(const SensorFrame& s, const EstimatorInput& in, double dt) noexcept {
  EstimatedState& st = state_;
  const bool gyro_ok = inRange(s.gyro, params_.max_gyro);
  const bool accel_ok = inRange(s.accelerometer, params_.max_accel);
  st.gyro_invalid = !gyro_ok;
  st.accel_invalid = !accel_ok;

  // Orientation before this cycle's integration, for the stuck-IMU roll-back.
  orient_head_ = (orient_head_ + 1) % (kMaxStuck + 1);
  orient_hist_[static_cast<std::size_t>(orient_head_)] = Eigen::Vector2d(st.roll, st.pitch);

  // Stuck IMU: all six values bit-identical to the previous valid frame (HTWK's rule).
  if (gyro_ok && accel_ok) {
    const bool same = have_imu_ && s.gyro == last_gyro_raw_ && s.accelerometer == last_accel_raw_;
    st.imu_repeats = same ? st.imu_repeats + 1 : 0;
    last_gyro_raw_ = s.gyro;
    last_accel_raw_ = s.accelerometer;
    have_imu_ = true;
  }
  const bool was_stuck = st.imu_stuck;
  st.imu_stuck = params_.stuck_cycles > 0 && st.imu_repeats >= static_cast<std::uint32_t>(params_.stuck_cycles);
  if (st.imu_stuck && !was_stuck) {
    // The repeats 1 … n−1 were integrated before the rule could tell: undo them.
    const int back = params_.stuck_cycles - 1;
    const Eigen::Vector2d& o = orient_hist_[static_cast<std::size_t>(ringIndex(orient_head_, back, kMaxStuck + 1))];
    st.roll = o.x();
    st.pitch = o.y();
  }
  if (st.imu_stuck) return;  // hold the orientation (and the last good angular velocity)

  const double g = kGravity;
  const double a_norm = accel_ok ? s.accelerometer.norm() : 0.0;

  // Gyro bias: average the gyro while standing still (engine says so and the IMU agrees).
  if (in.standing && gyro_ok && accel_ok && std::fabs(a_norm - g) < params_.still_accel &&
      ((s.gyro - st.gyro_bias).cwiseAbs().maxCoeff() < params_.still_gyro)) {
    st.gyro_bias += lowPassWeight(dt, params_.bias_time_constant) * (s.gyro - st.gyro_bias);
    st.bias_updating = true;
  }

  if (gyro_ok) {
    const Eigen::Vector3d w = s.gyro - st.gyro_bias;
    st.angular_velocity = w;
    // Euler-angle rates for R = Ry(pitch)·Rx(roll) (yaw irrelevant); pitch kept off ±90° in tan.
    const double sr = std::sin(st.roll), cr = std::cos(st.roll);
    const double tp = std::tan(std::clamp(st.pitch, -1.4, 1.4));
    const double roll_dot = w.x() + sr * tp * w.y() + cr * tp * w.z();
    const double pitch_dot = cr * w.y() - sr * w.z();
    st.roll = wrapAngle(st.roll + dt * roll_dot);
    st.pitch = std::clamp(st.pitch + dt * pitch_dot, -M_PI / 2, M_PI / 2);
  }

  // Tilt from the proper acceleration f = Rᵀ(0, 0, g) = g(−sin p, sin r cos p, cos r cos p).
  auto tiltOf = [](const Eigen::Vector3d& a, double& roll, double& pitch) {
    roll = std::atan2(a.y(), a.z());
    pitch = std::atan2(-a.x(), std::hypot(a.y(), a.z()));
  };
  if (!st.initialised) {
    // Initialise only from a run of frames at rest (see the header): the mean of init_cycles of them.
    ++init_seen_;
    const bool resting = gyro_ok && accel_ok && std::fabs(a_norm - g) < params_.still_accel &&
                         s.gyro.cwiseAbs().maxCoeff() < params_.still_gyro;
    init_run_ = resting ? init_run_ + 1 : 0;
    init_sum_ = resting ? Eigen::Vector3d(init_sum_ + s.accelerometer) : Eigen::Vector3d::Zero();
    const bool timeout = init_seen_ >= params_.init_timeout_cycles && accel_ok &&
                         std::fabs(a_norm - g) < params_.accel_gate;
    if (init_run_ >= params_.init_cycles || timeout) {
      tiltOf(init_run_ >= params_.init_cycles ? Eigen::Vector3d(init_sum_ / init_run_) : s.accelerometer,
             st.roll, st.pitch);
      st.initialised = true;
      st.accel_used = true;
    }
    return;
  }
  if (accel_ok && std::fabs(a_norm - g) < params_.accel_gate) {
    const Eigen::Vector3d& a = s.accelerometer;
    double roll_a = 0.0, pitch_a = 0.0;
    tiltOf(a, roll_a, pitch_a);
    // Complementary filter (time constant accel_time_constant).
    const double w = lowPassWeight(dt, params_.accel_time_constant);
    st.roll = wrapAngle(st.roll + w * wrapAngle(roll_a - st.roll));
    st.pitch += w * (pitch_a - st.pitch);
    st.accel_used = true;
  }
}

double StateEstimator::updateCom(const EstimatorInput& in, const Eigen::Matrix3d& tilt, double dt) noexcept {
  EstimatedState& st = state_;
  // Rotate the torso-frame vector sole → CoM into the gravity-aligned frame (`tilt`), then about z into the
  // heading of the support sole: the "support ground" frame.
  const Eigen::Vector3d r = tilt * (in.com_torso - in.support_sole_torso.translation());
  const Eigen::Vector3d heading = tilt * in.support_sole_torso.linear().col(0);
  const double psi = (std::fabs(heading.x()) + std::fabs(heading.y()) > 1e-9) ? std::atan2(heading.y(), heading.x()) : 0.0;
  const double c = std::cos(psi), sn = std::sin(psi);
  const Eigen::Vector3d raw(c * r.x() + sn * r.y(), -sn * r.x() + c * r.y(), r.z());

  if (!have_com_ || in.support != com_side_) {
    // New frame (start or support exchange): restart position filter and differentiator there; keep the
    // velocity (it is continuous across the exchange, the position jumps by the step).
    st.com = raw;
    if (!have_com_) st.com_velocity.setZero();
    com_raw_prev_ = raw;
    com_side_ = in.support;
    have_com_ = true;
  } else {
    const Eigen::Vector3d v_raw = (raw - com_raw_prev_) / dt;
    com_raw_prev_ = raw;
    st.com_velocity += lowPassWeight(dt, params_.velocity_time_constant) * (v_raw - st.com_velocity);
    st.com += lowPassWeight(dt, params_.com_time_constant) * (raw - st.com);
  }
  st.com_odometry = in.support_pose.toParent(st.com.head<2>());
  return psi;
}

void StateEstimator::updateInertialVelocity(const SensorFrame& s, const EstimatorInput& in, const Eigen::Matrix3d& tilt,
                                            double heading, double dt) noexcept {
  // Complementary filter on the accelerometer's point (header): ∫a for the fast part, the kinematic velocity moved to
  // that point by ω × (p_accel − c) for the level.
  EstimatedState& st = state_;
  if (!(params_.inertial_velocity_time > 0.0)) {  // off: exactly the kinematic velocity
    st.com_velocity_inertial = st.com_velocity.head<2>();
    return;
  }
  const bool gyro_ok = !st.gyro_invalid && !st.imu_stuck;
  const bool accel_ok = !st.accel_invalid && !st.imu_stuck && st.initialised;
  const Eigen::Vector3d w = gyro_ok ? Eigen::Vector3d(tilt * st.angular_velocity) : Eigen::Vector3d::Zero();
  const Eigen::Vector2d lever = w.cross(tilt * (in.accelerometer_torso - in.com_torso)).head<2>();
  const Eigen::Rotation2Dd to_level(heading);
  const Eigen::Vector2d kinematic = to_level * st.com_velocity.head<2>() + lever;
  if (!have_inertial_) {
    accel_point_velocity_ = kinematic;
    have_inertial_ = true;
  } else {
    accel_point_velocity_ = Eigen::Rotation2Dd(-w.z() * dt) * accel_point_velocity_;  // the level frame yaws with the torso
    if (accel_ok) accel_point_velocity_ += dt * (tilt * s.accelerometer).head<2>();  // gravity is along z only
    accel_point_velocity_ += lowPassWeight(dt, params_.inertial_velocity_time) * (kinematic - accel_point_velocity_);
  }
  st.com_velocity_inertial = to_level.inverse() * (accel_point_velocity_ - lever);
}

}  // namespace naowalk
