// naowalk — SagittalBalance: gyro feedback at the ankles and hips in the pitch direction (not in the paper;
// the paper balances the lateral direction only).
//
// Walking at speed the calibrated simulated Nao pitches forward and back with the steps (±0.15 rad of torso
// pitch walking 0.2 m/s while turning 1 rad/s, then it falls): the sagittal cart-table plan is executed open
// loop. The usual remedy on the Nao (rUNSWift's Walk2014 and B-Human's walk feed the filtered pitch gyro into
// the support ankle) is a damping term that needs no model: when the torso pitches forward, the support
// ankle presses the toes down, which moves the centre of pressure forward and the reaction pitches the
// body back; the hips add the same in the opposite sense, straightening the torso.
//
//   ω_f     = low-pass(ω_y),  τ = gyro_time_constant                 (ω_y: bias-corrected torso pitch rate)
//   e       = pitch − pitch_ref                                       (measured minus commanded torso pitch)
//   ankle   = clamp(ankle_gain · ω_f + ankle_angle_gain · e, ±max_offset)   added to the support AnklePitch
//   hip     = clamp(hip_gain · ω_f, ±max_offset)                             added to the support HipPitch
//   push hip = clamp(push_hip_gain · e, ±push_hip_max_offset)     added to hip while Input::sagittal_push
// In double support both legs get the offsets (the ZMP is shared); the swing leg gets none (it would tilt
// the swing sole). Positive AnklePitch turns the toes down on the Nao (src/sim/model/README.md §2), so a
// forward pitch rate (ω_y > 0, AngleY > 0 leaning forward) needs a positive ankle offset.
//
// Parameters (SagittalBalance::Parameters; the constructor throws std::invalid_argument naming the field)
// | name               | unit      | default | meaning                                                  |
// |--------------------|-----------|---------|----------------------------------------------------------|
// | ankle_gain         | rad/(rad/s) | 0.05  | support AnklePitch per filtered pitch rate, [−1, 1]       |
// | ankle_angle_gain   | rad/rad   | 0.0     | support AnklePitch per pitch error, [−2, 2]              |
// | hip_gain           | rad/(rad/s) | 0.05  | support HipPitch per filtered pitch rate, [−1, 1]         |
// | gyro_time_constant | s         | 0.0     | low-pass of the pitch rate, [0, 1] (0: none)             |
// | max_offset         | rad       | 0.15    | limit of each offset, [0, 0.5]                           |
// | push_gain_scale    | –         | 2.0     | both gains × this while Input::push_detected, [0, 10]   |
// | push_hip_gain      | rad/rad   | 2.0     | support HipPitch per pitch error while Input::sagittal_push (the hip strategy), [0, 10] |
// | push_hip_max_offset | rad      | 0.4     | limit of the hip offset while Input::sagittal_push (else max_offset), [0, 1] |
// | enabled            | –         | true    | false: offsets 0 (the engine's `open` configuration keeps it on: see walking_engine.hpp) |
// Push gain: while the engine reports a push (the step location controller saw a capture-point error beyond push_error in this step, `full`), the
// gains are scaled by push_gain_scale. Measured on the calibrated simulated Nao: gains 0.1 throughout lift the push
// envelope (on the spot forward 3.18 → 3.64 N·s, backward 1.64 → 1.74), but cost the field walk (forward 0.3 m/s
// walked at 0.233 instead of 0.301 m/s, turning 2 rad/s fell); scaled only during a recovery they do neither.
//
// The hip strategy (push_hip_gain, push_hip_max_offset): a robot pushed forward or backward does not only move, it
// pitches — the push acts 0.04 m above the torso origin, the compliant joints yield, and the torso turns 0.2–0.5 rad
// over the next steps (tools/experiments/experiments.md, issue 14: spot, 2.0 N·s backward at 0.10 s, the pitch
// −0.14 → −0.53 rad in 0.5 s while the relocated steps landed 0.7, 6 and 8 cm further back; the CoM ran on past
// the heels).
// The upper body holds about 70 % of the mass above the hips, so its pitch carries the CoM with it (0.3 rad: roughly
// 2–3 cm) and the legs, placed relative to it, step where the pitched torso puts them. While a sagittal push is being recovered
// the support hip therefore turns the torso back toward upright, by push_hip_gain times the pitch error (2 rad/rad:
// −0.2 rad of pitch flexes the hip by 0.4 rad, the limit): the "hip strategy" of human balance (Horak and Nashner,
// J. Neurophysiol. 55, 1986), the trunk turned at the hips against its fall.
// Only while Input::sagittal_push (the step location controller's verdict for the step: a push was detected and
// its error was mostly sagittal when the sagittal relocation started, step_location_controller.hpp "Push lift"):
// the undisturbed walk and lateral pushes keep the offsets they had. The term follows that verdict without a ramp:
// it starts when the push is detected in a step's window and ends with the step, and a next step that still sees
// the push starts it again in its own window. Measured (`push-sweep --balance full`, mean N·s over the five
// phases, noise seeds 1–4): spot forward 3.78 → 4.39, backward 1.79 → 2.09, walking at 0.2 m/s forward
// 3.30 → 3.82, backward 1.85 → 1.82, toward the support side 2.28 → 2.20, swing side 2.77 → 2.78, the spot's
// lateral cells unchanged. Tried (seeds 1–4 unless said): gain 1.5 / 0.3 rad (spot backward 1.94), 3 / 0.4 rad
// (spot backward 2.17, walking backward 1.64); seed 1 only: held across steps until the pitch error is below
// 0.05 rad (spot backward 1.86), rate-limited to 5 rad/s (walking forward 3.46), the swing leg turned along (spot
// backward 1.52); seeds 1–2: without the push verdict, beyond a pitch deadzone of 0.08 rad (walking toward the
// support side 2.28 → 2.01: the walk's own pitch then moves the hips), and only in single support, not on both legs
// in double support (spot backward 2.11 → 1.96, walking backward 1.81 → 1.73).
#pragma once

namespace naowalk {

class SagittalBalance {
 public:
  struct Parameters {
    double ankle_gain = 0.05;
    double ankle_angle_gain = 0.0;
    double hip_gain = 0.05;
    double gyro_time_constant = 0.0;
    double max_offset = 0.15;
    double push_gain_scale = 2.0;
    double push_hip_gain = 2.0;
    double push_hip_max_offset = 0.4;
    bool enabled = true;
  };

  struct Input {
    double pitch = 0.0;        ///< measured torso pitch [rad] (StateEstimator)
    double pitch_rate = 0.0;   ///< bias-corrected torso pitch rate ω_y [rad/s]
    double pitch_ref = 0.0;    ///< commanded torso pitch [rad]
    double dt = 0.01;          ///< s since the last update
    bool push_detected = false;  ///< a recovery is under way: gains × push_gain_scale
    bool sagittal_push = false;  ///< the push is sagittal (StepLocationController::Output): the hip strategy acts
  };

  struct Output {
    double filtered_rate = 0.0;  ///< ω_f [rad/s]
    double ankle = 0.0;          ///< rad, added to the support AnklePitch
    double hip = 0.0;            ///< rad, added to the support HipPitch (includes push_hip)
    double push_hip = 0.0;       ///< rad, the hip strategy's share of hip (0 unless Input::sagittal_push)
    bool limited = false;        ///< an offset hit its limit (max_offset; the hip push_hip_max_offset during a sagittal push)
  };

  SagittalBalance();
  explicit SagittalBalance(const Parameters& p);

  void reset() noexcept { filtered_ = 0.0; }
  /// One cycle. Non-finite inputs hold the filter and give the last finite output's filter state (never NaN).
  Output update(const Input& in) noexcept;

  const Parameters& parameters() const noexcept { return p_; }

 private:
  Parameters p_;
  double filtered_ = 0.0;
};

}  // namespace naowalk
