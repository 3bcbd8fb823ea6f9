// naowalk::sim — parameters of the simulated Nao (physics step, control period, delays, servos, sensor
// noise, contact and fall detection).
//
// The documented defaults live in ONE place as data: src/sim/sim_parameters.ini (installed next to the
// model). The struct below carries the same values as C++ defaults so tests and tools can build
// parameters in memory; a test (test_sim_parameters) checks that the file and the struct agree.
//
// Parameters (ini section.key, unit, default, meaning):
//
// | key                          | unit      | default   | meaning                                                        |
// |------------------------------|-----------|-----------|----------------------------------------------------------------|
// | timing.physics_dt            | s         | 0.001     | MuJoCo time step (Euler, implicit joint damping), (0, 0.005]   |
// | timing.control_period        | s         | 0.01      | one stepControlPeriod(); integer multiple of physics_dt (DCM 10 ms, LoLA 12 ms) |
// | timing.delay_cycles          | cycles    | 4         | command→measurement delay in total (paper: 4 × 10 ms): a command set after reading frame n first shows in frame n + delay_cycles; ≥ 1 + sensor_delay_cycles, ≤ 32 |
// | timing.sensor_delay_cycles   | cycles    | 1         | part of the delay on the measurement side (sensors() returns a sample this many periods old); the rest, delay_cycles − 1 − sensor_delay_cycles, delays the command |
// | servo_<group>.kp             | N·m/rad   | see below | position gain of the motor controller                          |
// | servo_<group>.kd             | N·m·s/rad | see below | velocity gain of the motor controller (inside the torque limit)|
// | servo_<group>.torque_max     | N·m       | see below | torque at Stiffness 1; Stiffness s limits |τ| to s·torque_max (ALD-STIFF) |
// | servo_<group>.damping        | N·m·s/rad | see below | passive joint damping (gearbox, back-EMF), also at Stiffness 0 |
// | servo_<group>.armature       | kg·m²     | see below | reflected rotor inertia (rotor ≈ 0.9 g·cm² × gear ratio², estimate) |
// | servo_<group>.frictionloss   | N·m       | see below | dry friction of the gearbox                                    |
// | servo_<group>.velocity_max   | rad/s     | see below | no-load speed of the motor's torque–speed line (servo_model.hpp); 0 = none |
// | servo_<group>.play           | rad       | see below | gear backlash: total width of the dead zone of the position error |
// | noise.gyro                   | rad/s     | 0.005     | std dev of the gyroscope noise                                 |
// | noise.accelerometer          | m/s²      | 0.05      | std dev of the accelerometer noise                             |
// | noise.angles                 | rad       | 0.002     | std dev of the IMU-board AngleX/AngleY noise                   |
// | noise.encoder                | rad       | 0         | std dev of the joint encoder noise (before quantisation)       |
// | noise.encoder_resolution     | rad       | 0.0015339808 | encoder quantum (12-bit magnetic encoder, 2π/4096); 0 = none |
// | noise.fsr                    | kg        | 0.02      | std dev of each FSR reading                                    |
// | noise.seed                   | –         | 1         | seed of the noise generator (reset() re-seeds it)              |
// | fsr.saturation               | N         | 25        | per-sensor range (ALD-FSR14: 0–25 N); ≤ 0 disables            |
// | contact.friction             | –         | 1.0       | sliding friction coefficient sole/floor (carpet-like)          |
// | contact.timeconst            | s         | 0.02      | MuJoCo contact solref time constant; ≥ 2·physics_dt so MuJoCo never clamps it (keeps results independent of the step) |
// | contact.dampratio            | –         | 1.0       | MuJoCo contact solref damping ratio                            |
// | contact.threshold            | N         | 1.0       | ground truth: a foot is "in contact" above this normal force   |
// | robot.settle_time            | s         | 1.0       | reset() holds the pose this long before time 0 (servo sag and contact settle) |
// | robot.fall_tilt              | rad       | 0.8       | ground truth "fallen": torso z-axis tilted more than this (≈ 46°), or any non-sole geom touches the floor |
// | solver.type                  | –         | newton    | MuJoCo constraint solver: newton, cg or pgs (mjModel opt.solver) |
// | solver.iterations            | –         | 100       | most solver iterations per physics step (opt.iterations), [1, 1000] |
// | solver.tolerance             | –         | 1e-8      | solver stops when the relative cost improvement is below this (opt.tolerance), [0, 1) |
// | solver.warmstart             | bool      | 1         | start each solve from the previous step's accelerations (0: mjDSBL_WARMSTART) |
// | solver.jacobian              | –         | sparse    | constraint Jacobian dense, sparse or auto (MuJoCo: dense below 60 dofs) (opt.jacobian); the same contact forces to ~1e-12, ~15 % less time than dense |
// | runtime.snapshots            | bool      | 1         | reuse settled states (SimRobot::reset) and, in the closed loop, the shared start of runs that differ only in a push; bit-identical to 0 |
//
//
// Servo groups (kp, kd, torque_max, damping, armature, frictionloss, velocity_max, play, filter_time,
// filter_damping). Head and arms: torque_max = URDF5 effort limits (src/sim/model/README.md §6), no filter,
// no speed limit, no play (no real-joint fits exist for them). Legs: a reference filter calibrated on
// B-Human's PT2 fits of real joints (naowalk-sim --scenario joint-response --calibrate; the air fits at
// Stiffness 0.8 match T within 20 %, D within ±0.1, V within 20 %) in front of the PD that holds the robot,
// torque_max = the motor's stall torque through the gear, play from B-Human's references (hip/knee pitch 1.4°,
// ankle pitch 1.0°; roll joints and HipYawPitch 1.0°: no reference, the smaller one). Why: servo_model.hpp;
// details: sim_parameters.ini; variants: src/sim/variants/.
//
// | group         | joints            | kp  | kd  | torque_max | damping | armature | frictionloss | velocity_max | play    | filter_time | filter_damping |
// |---------------|-------------------|-----|-----|------------|---------|----------|--------------|--------------|---------|-------------|----------------|
// | head          | HeadYaw, Pitch    | 10  | 0.05| 1.54       | 0.05    | 0.001    | 0.01         | 0            | 0       | 0           | 1              |
// | shoulder      | L/RShoulder*      | 20  | 0.1 | 1.33       | 0.05    | 0.001    | 0.01         | 0            | 0       | 0           | 1              |
// | elbow         | L/RElbow*         | 10  | 0.05| 1.53       | 0.05    | 0.001    | 0.01         | 0            | 0       | 0           | 1              |
// | wrist         | L/RWristYaw       | 2   | 0.01| 0.4075     | 0.01    | 0.0005   | 0.002        | 0            | 0       | 0           | 1              |
// | hand          | L/RHand           | 1   | 0.01| 0.292      | 0.01    | 0.0005   | 0.002        | 0            | 0       | 0           | 1              |
// | hip_yaw_pitch | HipYawPitch       | 80  | 1   | 11.97      | 0.2     | 0.0035   | 0.03         | 4.207        | 0.01745 | 0.01286     | 0.8224         |
// | hip_roll      | L/RHipRoll        | 150 | 1.5 | 11.97      | 0.2     | 0.0035   | 0.03         | 5.266        | 0.01745 | 0.007724    | 1.537          |
// | hip_pitch     | L/RHipPitch       | 120 | 1.2 | 7.78       | 0.2     | 0.0015   | 0.03         | 7.97         | 0.02443 | 0.008097    | 1.297          |
// | knee_pitch    | L/RKneePitch      | 80  | 0.3 | 7.78       | 0.2     | 0.0015   | 0.03         | 7.4          | 0.02443 | 0.012       | 0.758          |
// | ankle_pitch   | L/RAnklePitch     | 80  | 0.3 | 7.78       | 0.2     | 0.0015   | 0.03         | 8.21         | 0.01745 | 0.01624     | 0.6829         |
// | ankle_roll    | L/RAnkleRoll      | 80  | 0.3 | 11.97      | 0.2     | 0.0035   | 0.03         | 5.328        | 0.01745 | 0.01311     | 0.7893         |
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

namespace naowalk::sim {

/// One motor type's servo and drive-train model.
struct ServoGroup {
  double kp = 80.0;            ///< N·m/rad
  double kd = 0.3;             ///< N·m·s/rad
  double torque_max = 3.0;     ///< N·m at Stiffness 1
  double damping = 0.2;        ///< N·m·s/rad, passive
  double armature = 0.002;     ///< kg·m²
  double frictionloss = 0.03;  ///< N·m
  double velocity_max = 0.0;   ///< rad/s, speed limit of the reference filter; 0 = none
  double play = 0.0;           ///< rad, gear backlash (total width of the dead zone)
  double filter_time = 0.0;    ///< s, T_f of the motor board's reference filter (servo_model.hpp); 0 = none
  double filter_damping = 1.0; ///< –, D_f of that filter
};

/// MuJoCo's constraint solver (section [solver]); only the cost of a step and the solver's residual
/// depend on these, not the model.
struct SolverParameters {
  enum class Type : int { PGS = 0, CG = 1, Newton = 2 };  ///< values of mjtSolver
  Type type = Type::Newton;
  int iterations = 100;
  double tolerance = 1e-8;
  bool warmstart = true;
  enum class Jacobian : int { Dense = 0, Sparse = 1, Auto = 2 };  ///< values of mjtJacobian
  Jacobian jacobian = Jacobian::Sparse;
};

struct SimParameters {
  // timing
  double physics_dt = 0.001;
  double control_period = 0.01;
  int delay_cycles = 4;
  int sensor_delay_cycles = 1;
  // servos
  ServoGroup head{10.0, 0.05, 1.54, 0.05, 0.001, 0.01};
  ServoGroup shoulder{20.0, 0.1, 1.33, 0.05, 0.001, 0.01};
  ServoGroup elbow{10.0, 0.05, 1.53, 0.05, 0.001, 0.01};
  ServoGroup wrist{2.0, 0.01, 0.4075, 0.01, 0.0005, 0.002};
  ServoGroup hand{1.0, 0.01, 0.292, 0.01, 0.0005, 0.002};
  // legs (left and right share a group: the targets are the mean of both sides)
  ServoGroup hip_yaw_pitch{80, 1, 11.97, 0.2, 0.0035, 0.03, 4.207, 0.01745, 0.01286, 0.8224};
  ServoGroup hip_roll{150, 1.5, 11.97, 0.2, 0.0035, 0.03, 5.266, 0.01745, 0.007724, 1.537};
  ServoGroup hip_pitch{120, 1.2, 7.78, 0.2, 0.0015, 0.03, 7.97, 0.02443, 0.008097, 1.297};
  ServoGroup knee_pitch{80, 0.3, 7.78, 0.2, 0.0015, 0.03, 7.4, 0.02443, 0.012, 0.758};
  ServoGroup ankle_pitch{80, 0.3, 7.78, 0.2, 0.0015, 0.03, 8.21, 0.01745, 0.01624, 0.6829};
  ServoGroup ankle_roll{80, 0.3, 11.97, 0.2, 0.0035, 0.03, 5.328, 0.01745, 0.01311, 0.7893};
  // sensor noise
  double gyro_noise = 0.005;
  double accelerometer_noise = 0.05;
  double angles_noise = 0.002;
  double encoder_noise = 0.0;
  double encoder_resolution = 0.0015339808;
  double fsr_noise = 0.02;
  std::uint64_t seed = 1;
  // FSR
  double fsr_saturation = 25.0;
  // contact
  double friction = 1.0;
  double contact_timeconst = 0.02;
  double contact_dampratio = 1.0;
  double contact_threshold = 1.0;
  // robot
  double settle_time = 1.0;
  double fall_tilt = 0.8;
  // constraint solver
  SolverParameters solver;
  // runtime: reuse of settled states and shared run prefixes (results are bit-identical either way)
  bool snapshots = true;

  /// Same parameters without any sensor noise or quantisation (for tests that compare exact values).
  SimParameters noiseless() const;
};

/// "newton" | "cg" | "pgs" (the ini spelling).
const char* solverTypeName(SolverParameters::Type t) noexcept;
bool parseSolverType(const std::string& name, SolverParameters::Type& out) noexcept;

/// Throw std::invalid_argument naming the first parameter outside its limit.
void validate(const SimParameters& p);

/// Parse the ini format of sim_parameters.ini. Keys not present keep their struct default; an unknown
/// section or key throws std::invalid_argument (a typo must not silently fall back to a default).
SimParameters parseSimParameters(std::istream& in);
/// Load and validate an ini file; throws std::invalid_argument (message names the file) if unreadable.
SimParameters loadSimParameters(const std::string& path);

/// The installed/default parameter file: $NAOWALK_SIM_PARAMETERS if set, else the build-time path.
std::string defaultParametersPath();

}  // namespace naowalk::sim
