// LocomotionModule's lifecycle state machine: the ramps to standing, sitting down to rest, the protective
// pose and the fall handling. Runs inside the cycle: noexcept, no allocation. Why the details are so:
// comments here; the design: locomotion_module.hpp.
#include "locomotion_module_impl.hpp"

#include <algorithm>
#include <cmath>

namespace naowalk::module {

namespace detail {

/// The sitting pose `rest()` blends to: deep squat, arms along the thighs (inside the V6 limits).
JointArray sittingPose() {
  JointArray q{};
  q[index(Joint::LShoulderPitch)] = q[index(Joint::RShoulderPitch)] = 1.4;
  q[index(Joint::LShoulderRoll)] = 0.15;
  q[index(Joint::RShoulderRoll)] = -0.15;
  q[index(Joint::LElbowYaw)] = -1.2;
  q[index(Joint::RElbowYaw)] = 1.2;
  q[index(Joint::LElbowRoll)] = -0.5;
  q[index(Joint::RElbowRoll)] = 0.5;
  q[index(Joint::LHipPitch)] = q[index(Joint::RHipPitch)] = -0.9;
  q[index(Joint::LKneePitch)] = q[index(Joint::RKneePitch)] = 2.1;
  q[index(Joint::LAnklePitch)] = q[index(Joint::RAnklePitch)] = -1.18;
  clampToLimits(q);
  return q;
}

/// The protective posture of the fallen state: head centred, arms forward to take an impact, knees bent.
JointArray protectivePose() {
  JointArray q{};
  q[index(Joint::LShoulderPitch)] = q[index(Joint::RShoulderPitch)] = 0.3;
  q[index(Joint::LShoulderRoll)] = 0.2;
  q[index(Joint::RShoulderRoll)] = -0.2;
  q[index(Joint::LElbowRoll)] = -0.8;
  q[index(Joint::RElbowRoll)] = 0.8;
  q[index(Joint::LHipPitch)] = q[index(Joint::RHipPitch)] = -0.5;
  q[index(Joint::LKneePitch)] = q[index(Joint::RKneePitch)] = 1.0;
  q[index(Joint::LAnklePitch)] = q[index(Joint::RAnklePitch)] = -0.5;
  clampToLimits(q);
  return q;
}

}  // namespace detail

namespace {

bool commandValid(const MotorCommand& c) noexcept {
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const double p = c.position[i], s = c.stiffness[i];
    if (!std::isfinite(p) || !std::isfinite(s) || s < 0.0 || s > 1.0) return false;
    const JointLimit& l = jointLimit(static_cast<Joint>(i));
    // The engine clamps to the limits; allow rounding, reject anything an actuator would jump to.
    if (p < l.min - 1e-3 || p > l.max + 1e-3) return false;
  }
  return true;
}

/// 3s² − 2s³: zero slope at both ends, so a blend neither starts nor ends with a velocity step.
double smoothstep(double s) noexcept {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

int cyclesFor(double seconds, double cycle) noexcept {
  if (!(cycle > 0.0)) return 1;
  const double n = std::round(seconds / cycle);
  return n < 1.0 ? 1 : (n > 1e6 ? 1000000 : static_cast<int>(n));
}

}  // namespace

bool LocomotionModule::Impl::awakeState() const noexcept {
  return state == ModuleState::Ramp || state == ModuleState::Standing || state == ModuleState::Walking ||
         state == ModuleState::Stopping;
}

void LocomotionModule::Impl::startBlend(int n, bool from_measured) noexcept {
  blend.i = 0;
  blend.n = n < 1 ? 1 : n;
  blend.from_measured = from_measured;
  if (!from_measured) {
    blend.pos0 = last_sent.position;
    blend.stiff0 = last_sent.stiffness;
  }
}

void LocomotionModule::Impl::startRamp(bool from_measured) noexcept {
  engine->reset();
  request = WalkRequest::stand();
  tilt_cycles = 0;
  not_recoverable_cycles = 0;
  state = ModuleState::Ramp;
  startBlend(cyclesFor(params.ramp_time, engine->cycleTime()), from_measured || !have_last);
}

void LocomotionModule::Impl::onConnected() noexcept {
  connection_start = true;
  connection_cycles = 0;
  last_arrival = -1.0;
  have_frame = false;
  have_last = false;  // nothing we sent on an old connection says where the joints are now
  prev_size = 0;
  have_prev_imu = false;
  ++st.connects;
  st.connected = true;
  if (awake) {
    startRamp(true);
  } else {
    state = ModuleState::Rest;
  }
  publish();
}

void LocomotionModule::Impl::onDisconnected() noexcept {
  state = ModuleState::Disconnected;
  st.connected = false;
  request = WalkRequest::stand();
  publish();
}

void LocomotionModule::Impl::apply(const ModuleCommand& c) noexcept {
  switch (c.call) {
    case ApiCall::WakeUp:
      awake = true;
      if (state == ModuleState::Rest || state == ModuleState::Fallen || state == ModuleState::Sitting)
        startRamp(state == ModuleState::Rest || !have_last);
      break;
    case ApiCall::Rest:
      awake = false;
      if (state != ModuleState::Disconnected && state != ModuleState::Rest && state != ModuleState::Sitting) {
        request = WalkRequest::stand();
        state = ModuleState::Sitting;
        startBlend(cyclesFor(params.rest_time, engine->cycleTime()), !have_last);
      }
      break;
    case ApiCall::Move:
      if (c.a == 0.0 && c.b == 0.0 && c.c == 0.0) request = WalkRequest::stand();  // NAOqi: (0,0,0) stops
      else request = WalkRequest::velocity(c.a, c.b, c.c);
      break;
    case ApiCall::WalkOnSpot: request = WalkRequest::walkOnSpot(); break;
    case ApiCall::StopMove: request = WalkRequest::stand(); break;
    case ApiCall::Balance:
      if (balanceModeOf(static_cast<int>(c.a), balance)) engine->setBalanceMode(balance);
      break;
    case ApiCall::None: break;
  }
}

double LocomotionModule::Impl::tilt() const noexcept {
  const double angles = std::max(std::fabs(frame.imu_angles.x()), std::fabs(frame.imu_angles.y()));
  // Backup from the accelerometer (proper acceleration, +z up when upright): angle between it and the
  // torso z axis; only trusted when its magnitude is near g (not during an impact).
  const double a = frame.accelerometer.norm();
  double acc = 0.0;
  if (a > 0.5 * kGravity && a < 1.5 * kGravity)
    acc = std::acos(std::clamp(frame.accelerometer.z() / a, -1.0, 1.0));
  return std::max(angles, acc);
}

void LocomotionModule::Impl::blendTo(const JointArray& pos1, const JointArray& stiff1, double s) noexcept {
  for (std::size_t i = 0; i < kJointCount; ++i) {
    command.position[i] = blend.pos0[i] + s * (pos1[i] - blend.pos0[i]);
    command.stiffness[i] = blend.stiff0[i] + s * (stiff1[i] - blend.stiff0[i]);
  }
}

bool LocomotionModule::Impl::blendStep() noexcept {
  if (blend.from_measured) {
    blend.pos0 = hold_cmd.position;  // the measured pose and stiffness (no command sent yet)
    blend.stiff0 = hold_cmd.stiffness;
    blend.from_measured = false;
  }
  ++blend.i;
  return blend.i >= blend.n;
}

void LocomotionModule::Impl::enterFallen(bool not_recoverable) noexcept {
  state = ModuleState::Fallen;
  request = WalkRequest::stand();
  tilt_cycles = 0;
  not_recoverable_cycles = 0;
  flags |= kFlagFall;
  ++st.falls;
  if (not_recoverable) ++st.not_recoverable_falls;
  startBlend(cyclesFor(params.fallen_blend_time, engine->cycleTime()), !have_last);
}

void LocomotionModule::Impl::compute() noexcept {
  cycle_tel.engine_stepped = false;
  if (flags & kFlagDecodeError) {
    command = hold_cmd;
    return;
  }
  // Fall detection while the robot is supposed to stand or walk.
  if (awakeState()) {
    // FSR plausibility: the stance always loads the soles with about the robot's weight (5.3 kg ≈ 52 N), an
    // impact with at most a few times that; 8 saturated sensors (8 × 25 N) or nothing at all is a sensor fault.
    double fsr_total = 0.0;
    for (double f : frame.fsr) fsr_total += f;
    if (fsr_total < kFsrDropoutTotal || fsr_total > kFsrSaturationTotal) {
      flags |= kFlagFsrFault;
      ++st.fsr_faults;
    }
    tilt_cycles = tilt() > params.fall_angle ? tilt_cycles + 1 : 0;
    if (tilt_cycles >= params.fall_cycles) enterFallen(false);
  }
  switch (state) {
    case ModuleState::Ramp: {
      const MotorCommand target = engine->step(frame, WalkRequest::stand());
      cycle_tel.engine_stepped = true;
      const bool done = blendStep();
      blendTo(target.position, target.stiffness, smoothstep(double(blend.i) / double(blend.n)));
      if (done) state = ModuleState::Standing;
      break;
    }
    case ModuleState::Standing:
    case ModuleState::Walking:
    case ModuleState::Stopping: {
      command = engine->step(frame, request);
      cycle_tel.engine_stepped = true;
      if (request.mode != WalkRequest::Mode::Stand) state = ModuleState::Walking;
      else state = engine->isWalking() ? ModuleState::Stopping : ModuleState::Standing;
      // The step-timing controller's verdict (Eqs. 12–14, outer-edge pivot): the CoM will not rebound even
      // from the sole's outer edge. N consecutive verdicts declare the fall before the tilt shows it; this
      // cycle's engine command still goes out, the protective blend starts from it next cycle.
      // With step location (`full`) the verdict is not final: a step placed at the capture point can still
      // catch the robot (walking at 0.2 m/s, a 3 N·s push declared a fall this way the step would have caught),
      // so there only the tilt declares the fall.
      if (const Telemetry* tel = engine->telemetry()) {
        const bool verdict = tel->timing.not_recoverable && !usesStepLocation(tel->balance);
        not_recoverable_cycles = verdict ? not_recoverable_cycles + 1 : 0;
        if (tel->timing.not_recoverable) flags |= kFlagNotRecoverable;
        if (params.fall_not_recoverable_cycles > 0 &&
            not_recoverable_cycles >= params.fall_not_recoverable_cycles) {
          enterFallen(true);
          blend.pos0 = command.position;  // blend from what goes out now, not from last cycle's command
          blend.stiff0 = command.stiffness;
          blend.from_measured = false;
        }
      }
      break;
    }
    case ModuleState::Fallen: {
      JointArray stiff;
      stiff.fill(params.fallen_stiffness);
      blendStep();
      blendTo(protective_pose, stiff, smoothstep(double(blend.i) / double(blend.n)));
      break;
    }
    case ModuleState::Sitting: {
      JointArray stiff;
      stiff.fill(params.rest_stiffness);
      const bool done = blendStep();
      blendTo(sit_pose, stiff, smoothstep(double(blend.i) / double(blend.n)));
      if (done) state = ModuleState::Rest;
      break;
    }
    case ModuleState::Rest:
    case ModuleState::Disconnected: {
      // Stiffness off; the measured angle is commanded so nothing moves when stiffness comes back.
      command.position = frame.position;
      clampToLimits(command.position);
      command.stiffness.fill(0.0);
      break;
    }
  }
  if (!commandValid(command)) {
    command = hold_cmd;
    flags |= kFlagHold;
    ++st.invalid_commands;
  }
}

}  // namespace naowalk::module
