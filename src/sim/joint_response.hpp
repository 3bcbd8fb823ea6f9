// naowalk::sim joint identification (issue 12): step and chirp responses of each simulated leg joint, fitted
// with the PT2 model B-Human fitted to real Nao joints, and the calibration of the servo model on those fits.
//
// The PT2 (src/sim/model/README.md §7.1, B-Human's PT2.cpp difference equation, integrated once per frame,
// dt = the control period): with x = T·ẏ,
//     y[k+1] = y[k] + min(dt/T·x[k], dt·V)            (also ≥ −dt·V here: the speed limit is symmetric)
//     x[k+1] = x[k] + dt/T·(K·u[k − d] − y[k] − 2·D·x[k]),  then |x| ≤ T·V
// u is the command, y the measured angle, d the dead time (fractional frames: linear interpolation of u).
// The fit uses exactly this discrete form because the real-robot targets are parameters of it: at
// dt = 10 ms and T ≈ 20 ms the Euler steps are coarse, and a continuous PT2 with the same T, D responds
// differently. Targets are deviations from the pose held before the first step (y − y₀, u − u₀).
//
// The experiment (naowalk-sim --scenario joint-response): for each of the 12 leg joints (RHipYawPitch is
// the second half of the one HipYawPitch motor: commanded through LHipYawPitch, measured at its own joint,
// which LoLA does not report), each stiffness and each condition, one run from the standing pose:
//     rest 0.3 s | step +small 0.6 s | back 0.6 s | step +large 0.6 s | back 0.6 s |
//     (air only) step +speed 0.6 s | back 0.6 s | chirp | rest 0.4 s
// the steps toward the joint's outer side (right roll joints negative), the chirp a sine of amplitude
// chirp_amplitude whose frequency rises exponentially from chirp_f0 to chirp_f1. The speed step (0.5 rad)
// is there because a linear PT2 with the real joints' T and D reaches only ~4.5 rad/s on a 0.2 rad step,
// below their fitted V of 4–8.4 rad/s: without a larger step V would not be identified at all. Standing, the
// steps must not topple the unbalanced robot: the speed step is left out and the large step is
// step_large_standing (0.1 rad: 0.2 rad at one ankle pitch tips the robot over 0.35 s after the step back).
// Conditions:
//     air      — a hand holds the torso 0.1 m above the floor (SimRobot::holdInAir): the legs hang free
//     standing — the robot stands on the floor, only the one joint moves
// "measured" is the joint angle as the device reports it (RawSensors::position: delayed, quantised).
#pragma once

#include "naowalk/sim/sim_parameters.hpp"
#include "naowalk/types.hpp"

#include <array>
#include <iosfwd>
#include <string>
#include <vector>

namespace naowalk::sim {

/// Parameters of the discrete PT2 with dead time (see above).
struct Pt2Model {
  double T = 0.025;          ///< s
  double D = 0.8;            ///< –
  double K = 1.0;            ///< –
  double V = 6.0;            ///< rad/s
  double dead_time = 0.03;   ///< s
};

/// Response of the model to the command samples u (one per dt), from rest at y(0) = 0, u given as
/// deviations from the initial pose.
std::vector<double> simulatePt2(const Pt2Model& m, const std::vector<double>& u, double dt);

struct Pt2Fit {
  Pt2Model model;
  double rms_error = 0.0;  ///< rad, over every sample of every signal
};

/// Least-squares fit of T, D, K, V and the dead time to (u, y) deviation samples at dt (Nelder–Mead from
/// several dead-time starts; T ∈ [2 ms, 0.5 s], D ∈ [0.05, 5], K ∈ [0.2, 1.5], V ∈ [0.2, 60] rad/s,
/// dead time ∈ [0, 0.1] s). u and y must have the same length ≥ 10.
Pt2Fit fitPt2(const std::vector<double>& u, const std::vector<double>& y, double dt);

/// The 12 leg joints in the order of the report (left, then right; RHipYawPitch is commanded through
/// LHipYawPitch, the one motor, and is not a LoLA joint).
inline constexpr int kLegJointCount = 12;
const char* legJointName(int leg_joint);

/// B-Human's PT2 fit of the real joint (src/sim/model/README.md §7.1; K = 1).
Pt2Model realJointFit(int leg_joint);
/// The calibration target of a joint: the mean of the left and right fits.
Pt2Model calibrationTarget(int leg_joint);

/// | name            | unit | default        | meaning                                          |
/// |-----------------|------|----------------|--------------------------------------------------|
/// | conditions      | –    | air, standing  | which conditions to run                          |
/// | stiffnesses     | –    | 0.8, 1.0       | LoLA Stiffness of the moving joint (others 1)     |
/// | joints          | –    | all 12         | indices into legJointName                        |
/// | step_small      | rad  | 0.05           | first step                                       |
/// | step_large      | rad  | 0.2            | second step                                      |
/// | step_large_standing | rad | 0.1         | second step while standing (0.2 topples the robot) |
/// | step_speed      | rad  | 0.5            | third step, air only (identifies V); 0: none      |
/// | chirp_amplitude | rad  | 0.05           | chirp sine amplitude                             |
/// | chirp_f0 / f1   | Hz   | 0.5 / 10       | chirp start / end frequency (exponential sweep)  |
/// | chirp_seconds   | s    | 4.0            | chirp duration                                   |
/// | threads         | –    | 0              | worker threads (0: all cores)                    |
struct JointResponseOptions {
  std::vector<std::string> conditions{"air", "standing"};
  std::vector<double> stiffnesses{0.8, 1.0};
  std::vector<int> joints{0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
  double step_small = 0.05;
  double step_large = 0.2;
  double step_large_standing = 0.1;  ///< the second step while standing
  double step_speed = 0.5;  ///< air only; 0: none
  double chirp_amplitude = 0.05;
  double chirp_f0 = 0.5;
  double chirp_f1 = 10.0;
  double chirp_seconds = 4.0;
  int threads = 0;
};

/// One run: a joint, a stiffness, a condition; samples once per frame.
struct JointRun {
  std::string condition;
  int joint = 0;
  double stiffness = 1.0;
  std::vector<double> t, command, measured;  ///< s, rad, rad (absolute angles)
  bool fell = false;                         ///< standing: the robot fell (the fit uses the samples before)
  Pt2Fit fit;
};

/// Item 2 of issue 12, for an air run: fitted T within 20 %, D within ±0.1 and V within 20 % of
/// calibrationTarget(joint).
bool meetsCalibrationTarget(const JointRun& r);

/// The command sequence of one run (absolute angles) for a joint whose pose angle is q0, in the air (with the
/// speed step) or standing (the smaller large step, no speed step).
std::vector<double> jointResponseCommand(const JointResponseOptions& o, int leg_joint, double q0, double dt,
                                         bool air);

/// Run and fit every (condition, joint, stiffness). Throws std::invalid_argument for a bad option.
std::vector<JointRun> runJointResponse(const SimParameters& p, const JointResponseOptions& o);

/// joint-response.json, joint-response_trace.csv and (figures) joint-response_<group>.png in `dir`.
void writeJointResponse(const std::vector<JointRun>& runs, const SimParameters& p, const std::string& dir,
                        bool figures);

/// Calibrate the reference filter (filter_time, filter_damping, velocity_max) of the six leg servo groups so
/// that the air fits at stiffness 0.8 match calibrationTarget (damped fixed-point iteration, the left
/// joints); the rest of `p` (kp, kd, play, delays…) is kept. Progress lines go to `log`.
SimParameters calibrateServos(SimParameters p, int iterations, std::ostream& log);

/// The six leg servo groups of `p` as sim_parameters.ini sections.
void writeLegServoSections(const SimParameters& p, std::ostream& out);

}  // namespace naowalk::sim
