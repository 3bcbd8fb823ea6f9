// The engine's parameters by dotted name (included by walking_engine.hpp). One list serves the config-file
// loader, the `config KEY VALUE` control command and the README's parameter reference, so they cannot drift.
#pragma once

namespace naowalk {

template <class Visitor>
void visitParameters(WalkingEngine::Parameters& p, Visitor&& v) {
  v("cycle_time", p.cycle_time, "s", "control period T; MPC gains are derived from it at start-up");
  v("com_height", p.com_height, "m", "CoM height h above the soles (cart-table model)");
  v("torso_pitch", p.torso_pitch, "rad", "constant forward lean of the torso");
  v("leg_stiffness", p.leg_stiffness, "0..1", "stiffness of the leg joints");
  v("arm_stiffness", p.arm_stiffness, "0..1", "stiffness of the arm and head joints");
  v("lag_cycles", p.lag_cycles, "cycles", "command-to-measurement lag (paper: 4 cycles of 10 ms)");
  v("target_energy_source", p.target_energy_source, "-",
    "E_t: 0 = timing.target_energy, 1 = ideal gait at start-up, 2 = then measured on the first steps");
  v("com_placement_iterations", p.com_placement_iterations, "-",
    "fixed-point iterations placing the torso under the MPC CoM");
  v("mpc.r_over_q", p.mpc.r_over_q, "-", "jerk weight relative to ZMP tracking (paper: 1e-7)");
  v("mpc.horizon", p.mpc.horizon, "samples", "preview horizon N (unstable below ~67 at R/Q = 1e-7)");
  v("mpc.gravity", p.mpc.gravity, "m/s^2", "gravitational acceleration g");
  v("planner.step_duration", p.planner.step_duration, "s", "duration of one step (paper: 0.25)");
  v("planner.double_support_share", p.planner.double_support_share, "-",
    "fraction of each step with both feet down (paper: 0.05)");
  v("planner.foot_separation", p.planner.foot_separation, "m", "nominal distance between the feet (paper: 0.1)");
  v("planner.min_separation", p.planner.min_separation, "m", "step box: smallest foot separation");
  v("planner.max_separation", p.planner.max_separation, "m", "step box: largest foot separation");
  v("planner.max_step_forward", p.planner.max_step_forward, "m", "step box: swing foot ahead of support");
  v("planner.max_step_backward", p.planner.max_step_backward, "m", "step box: swing foot behind support");
  v("planner.fast_turn_from", p.planner.fast_turn_from, "-", "turn per step / max_step_turn above which a turn is fast");
  v("planner.fast_turn_full", p.planner.fast_turn_full, "-", "turn per step / max_step_turn from which a turn is fully fast");
  v("planner.turn_step_backward", p.planner.turn_step_backward, "m", "step box behind support for a fully fast turn");
  v("planner.turn_double_support_share", p.planner.turn_double_support_share, "-", "double_support_share of a fully fast turn");
  v("planner.max_step_turn", p.planner.max_step_turn, "rad", "step box: turn per step");
  v("planner.max_acceleration_x", p.planner.max_acceleration_x, "m/s^2", "vx change per step / step_duration (0: none)");
  v("planner.max_acceleration_y", p.planner.max_acceleration_y, "m/s^2", "vy change per step / step_duration (0: none)");
  v("planner.max_acceleration_theta", p.planner.max_acceleration_theta, "rad/s^2",
    "vtheta change per step / step_duration (0: none)");
  v("planner.combination_exponent", p.planner.combination_exponent, "-",
    "p of the combined-request limit: sum of (abs(v_i) / v_i,max)^p <= 1 (2: ellipsoid)");
  v("planner.combination_forward", p.planner.combination_forward, "-",
    "forward speed of the combined-request limit / the box's forward speed");
  v("planner.turning_stance", p.planner.turning_stance, "-",
    "turn from feet wide enough that the turning foot need not be moved out (false: from foot_separation)");
  v("planner.worn_turn_speed", p.planner.worn_turn_speed, "rad/s", "largest turn request while the joints are worn");
  v("planner.start_delay", p.planner.start_delay, "s", "double support between a walk request and lift-off");
  v("planner.stand_transfer", p.planner.stand_transfer, "s", "ZMP transfer into the midpoint when stopping");
  v("planner.foot_clearance", p.planner.foot_clearance, "m", "gap kept between the feet (no-crossing rule)");
  v("zmp.lateral_inward_offset", p.zmp.lateral_inward_offset, "m",
    "ZMP reference shifted toward the robot centre (paper: 0.01)");
  v("zmp.forward_offset", p.zmp.forward_offset, "m", "ZMP reference shifted forward of the foot (paper: 0.005)");
  v("zmp.lead_time", p.zmp.lead_time, "s", "the ZMP reference runs ahead of the footstep plan (weight shift before lift-off)");
  v("swing.step_height", p.swing.step_height, "m", "apex height of the swing foot");
  v("swing.travel_share", p.swing.travel_share, "-", "share of the swing in which the foot's horizontal motion completes");
  v("swing.rise_share", p.swing.rise_share, "-", "share of the swing in which the foot rises to its apex");
  v("lift.target_apex", p.lift.target_apex, "m", "measured swing apex the adaptation keeps once engaged");
  v("lift.engage_apex", p.lift.engage_apex, "m", "measured swing apex below which a step counts as low");
  v("lift.engage_steps", p.lift.engage_steps, "-", "consecutive low steps of a leg that engage its lift adaptation");
  v("lift.gain", p.lift.gain, "-", "extra lift per metre of measured shortfall, per step");
  v("lift.max_extra", p.lift.max_extra, "m", "largest extra lift");
  v("lift.enabled", p.lift.enabled, "-", "the measured lift raises the commanded one on/off");
  v("lift.worn_extra", p.lift.worn_extra, "m", "lift added while the joints are worn (play.*)");
  v("play.worn_error", p.play.worn_error, "rad", "leg joints' tracking error above which they count as worn");
  v("play.healthy_error", p.play.healthy_error, "rad", "tracking error below which a worn verdict is withdrawn");
  v("play.filter_time", p.play.filter_time, "s", "time constant of the tracking error's low-pass");
  v("play.min_walk_time", p.play.min_walk_time, "s", "walking time before the first worn-joints verdict");
  v("play.max_delay_cycles", p.play.max_delay_cycles, "cycles", "largest command-to-measurement delay tried");
  v("play.assume_worn", p.play.assume_worn, "-", "treat the joints as worn from the start (a robot known to be worn)");
  v("play.enabled", p.play.enabled, "-", "worn-joints detection on/off (the error is still estimated)");
  v("estimator.accel_time_constant", p.estimator.accel_time_constant, "s",
    "complementary filter: accelerometer correction time constant");
  v("estimator.bias_time_constant", p.estimator.bias_time_constant, "s", "gyro bias averaging while standing");
  v("estimator.contact_on", p.estimator.contact_on, "N", "foot force above which the foot is in contact");
  v("estimator.contact_off", p.estimator.contact_off, "N", "foot force below which contact is lost");
  v("estimator.flat_sensor", p.estimator.flat_sensor, "N", "every FSR of a foot at least this: flat contact");
  v("estimator.com_time_constant", p.estimator.com_time_constant, "s", "measured CoM low-pass");
  v("estimator.velocity_time_constant", p.estimator.velocity_time_constant, "s", "measured CoM velocity low-pass");
  v("estimator.inertial_velocity_time", p.estimator.inertial_velocity_time, "s",
    "inertial CoM velocity: pull toward the kinematic one (0: the kinematic one)");
  v("estimator.stuck_cycles", p.estimator.stuck_cycles, "cycles", "identical IMU frames that flag a stuck IMU");
  v("estimator.sole_angle_source", p.estimator.sole_angle_source, "-", "sole angle from 0 = torso roll (paper), 1 = support sole (kinematic)");
  v("avc.gain", p.avc.gain, "m/rad", "K_c of Eq. 7 while walking (paper: 0.5)");
  v("avc.standing_gain", p.avc.standing_gain, "m/rad", "K_c of Eq. 7 while standing");
  v("avc.max_offset", p.avc.max_offset, "m", "limit of the offset y_c");
  v("avc.rate_time", p.avc.rate_time, "s", "standing: y_c = -K_c (theta + rate_time dtheta/dt); 0 = Eq. 7");
  v("avc.walking_rate_time", p.avc.walking_rate_time, "s", "the same while walking (0: Eq. 7)");
  v("avc.bounds.outer_edge", p.avc.bounds.outer_edge, "m", "phase-space bound: CoM up to the outer sole edge");
  v("avc.bounds.inner_reach", p.avc.bounds.inner_reach, "m", "phase-space bound: inward reach of CoM/capture point");
  v("avc.bounds.max_velocity", p.avc.bounds.max_velocity, "m/s", "phase-space bound: lateral CoM speed");
  v("timing.target_energy", p.timing.target_energy, "m^2/s^2", "E_t when target_energy_source = 0");
  v("timing.outer_edge", p.timing.outer_edge, "m", "pivot of the minimum exchange time (outer sole edge)");
  v("timing.halfway_fraction", p.timing.halfway_fraction, "-", "share of the way to the next foot before exchange");
  v("timing.max_total_delay", p.timing.max_total_delay, "s", "cap on the delays added to one step");
  v("timing.max_delay_travel", p.timing.max_delay_travel, "m", "walking, the delay cap is at most this / the step's forward speed (0: none)");
  v("timing.touchdown_window", p.timing.touchdown_window, "s", "no delay once the swing foot is loaded this close to the exchange (0: off)");
  v("calibration.skip_exchanges", p.calibration.skip_exchanges, "-", "start-up exchanges ignored when measuring E_t");
  v("calibration.exchanges", p.calibration.exchanges, "-", "exchanges measured for E_t");
  v("calibration.margin", p.calibration.margin, "m^2/s^2", "E_t is set this far below the lowest measured energy");
  v("sagittal.ankle_gain", p.sagittal.ankle_gain, "rad/(rad/s)", "support AnklePitch per filtered pitch rate");
  v("sagittal.ankle_angle_gain", p.sagittal.ankle_angle_gain, "rad/rad", "support AnklePitch per torso pitch error");
  v("sagittal.hip_gain", p.sagittal.hip_gain, "rad/(rad/s)", "support HipPitch per filtered pitch rate");
  v("sagittal.gyro_time_constant", p.sagittal.gyro_time_constant, "s", "low-pass of the pitch rate");
  v("sagittal.max_offset", p.sagittal.max_offset, "rad", "limit of each sagittal offset");
  v("sagittal.push_gain_scale", p.sagittal.push_gain_scale, "-", "gains x this while a push is being recovered");
  v("sagittal.push_hip_gain", p.sagittal.push_hip_gain, "rad/rad", "support HipPitch per torso pitch error while a sagittal push is recovered (the hip strategy)");
  v("sagittal.push_hip_max_offset", p.sagittal.push_hip_max_offset, "rad", "limit of the hip offset while a sagittal push is recovered");
  v("sagittal.enabled", p.sagittal.enabled, "-", "pitch gyro feedback at the support ankle and hip on/off");
  v("location.gain", p.location.gain, "-", "share of the capture-point error at the switch moved into the step");
  v("location.deadzone_sagittal", p.location.deadzone_sagittal, "m", "sagittal error below this moves nothing");
  v("location.deadzone_lateral", p.location.deadzone_lateral, "m", "outward error below this moves nothing");
  v("location.max_sagittal", p.location.max_sagittal, "m", "largest forward step correction (and the CoM shift's reach)");
  v("location.max_backward", p.location.max_backward, "m", "largest backward step correction");
  v("location.max_outward", p.location.max_outward, "m", "largest outward step correction");
  v("location.max_rate", p.location.max_rate, "m/s", "largest change of the correction per second");
  v("location.window", p.location.window, "s", "act only this long before the switch of the pendulum origin");
  v("location.after_switch", p.location.after_switch, "s", "keep acting this long after the switch");
  v("location.com_shift", p.location.com_shift, "-", "share of a sagittal relocation applied to the commanded CoM");
  v("location.worn_com_shift", p.location.worn_com_shift, "-", "the same while the joints are worn (play.*)");
  v("location.push_error", p.location.push_error, "m", "capture-point error at the switch that counts as a push");
  v("location.fast_turn_push_error", p.location.fast_turn_push_error, "m", "the same in a fully fast turn (linear in the fast-turn share)");
  v("location.bias_time", p.location.bias_time, "s", "time constant of the CoM offset removed as bias (0: off)");
  v("location.push_lift", p.location.push_lift, "m", "extra swing apex at a full sagittal relocation (0: off)");
  v("location.push_reach", p.location.push_reach, "m", "a pushed step's reach ahead of the support foot (beyond the planning box)");
  v("location.push_reach_backward", p.location.push_reach_backward, "m", "a pushed step's reach behind the support foot (beyond the planning box)");
  v("location.inertial_trigger", p.location.inertial_trigger, "m", "outward inertial lateral error from which the outward correction reads it (for the step)");
  v("location.push_lift_ratio", p.location.push_lift_ratio, "-", "the lift counts if the sagittal error is this many times the lateral when the relocation starts");
  v("kinematics.hip_yaw_pitch_blend", p.kinematics.hip_yaw_pitch_blend, "0..1",
    "left-leg weight of the shared HipYawPitch when no support side is given");
}

}  // namespace naowalk
