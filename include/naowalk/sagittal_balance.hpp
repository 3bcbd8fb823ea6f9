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
// | enabled            | –         | true    | false: offsets 0 (the engine's `open` configuration keeps it on: see walking_engine.hpp) |
// Push gain: while the engine reports a push (the step location controller saw a capture-point error beyond push_error in this step, `full`), the
// gains are scaled by push_gain_scale. Measured on the calibrated simulated Nao: gains 0.1 throughout lift the push
// envelope (on the spot forward 3.18 → 3.64 N·s, backward 1.64 → 1.74), but cost the field walk (forward 0.3 m/s
// walked at 0.233 instead of 0.301 m/s, turning 2 rad/s fell); scaled only during a recovery they do neither.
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
    bool enabled = true;
  };

  struct Input {
    double pitch = 0.0;        ///< measured torso pitch [rad] (StateEstimator)
    double pitch_rate = 0.0;   ///< bias-corrected torso pitch rate ω_y [rad/s]
    double pitch_ref = 0.0;    ///< commanded torso pitch [rad]
    double dt = 0.01;          ///< s since the last update
    bool push_detected = false;  ///< a recovery is under way: gains × push_gain_scale
  };

  struct Output {
    double filtered_rate = 0.0;  ///< ω_f [rad/s]
    double ankle = 0.0;          ///< rad, added to the support AnklePitch
    double hip = 0.0;            ///< rad, added to the support HipPitch
    bool limited = false;        ///< an offset hit max_offset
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
