// naowalk — JointPlayEstimator: recognises a robot whose leg gears are worn, from how its joints follow the commands
// (not in the paper).
//
// Why: a Nao with worn gears (about 5° of play per leg joint, B-Human's threshold for a "worn joints" warning)
// needs a different walk than a healthy one: on the simulated Nao with 5° of play at every leg joint the
// defaults fell turning at 1.6 rad/s (after 3.2 and 21.3 s; with `full` walking backward too), while a worn
// robot's settings (20 mm lift, turning from foot_separation) held every field-walk target. The same settings
// cost a healthy robot speed (a 20 mm lift: 0.303 → 0.273 m/s forward; the narrow turning stance: 1.79 → 1.66
// rad/s at 2 rad/s). So the engine has to know which robot it drives; on the worn verdict it walks the worn
// robot's walk (walking_engine.cpp step 2b: lift.worn_extra, planner.worn_turn_speed, location.worn_com_shift).
// B-Human's JointPlayProvider estimates the same thing from the difference between the measured and the
// (delayed) requested joint positions while walking; this class does that with its own statistic, below.
//
// What: the joint encoders sit on the link side of the gears, so a joint with play is measured where the load
// left it inside the dead zone, up to half the play away from where the motor is. For the n = 11 leg joints
// (LHipYawPitch … RAnkleRoll, the one HipYawPitch motor counted once) and every delay d = 1 … max_delay_cycles
// (d = 1: the command sent in the last cycle)
// the estimator low-passes, over the cycles in which the robot walks,
//
//   e_d = (1/n) Σ_j |q_meas,j(k) − q_cmd,j(k − d)|        (first-order, time constant filter_time, bias-corrected)
//
// and takes the best delay: error = min_d e_d. The best delay matters: the commands are smooth, so the servo's
// second-order lag acts on them like an extra delay of about 2·D·T (3 cycles) on top of the dead time, and
// the dead time itself differs between robots. Compared at the engine's lag_cycles (4) instead, the healthy
// simulated robot with a dead time of 6 cycles turning at 2 rad/s showed 3.3° (even counting only cycles in
// which the command moved slower than 0.2 rad/s), more than the worn robot's 2.5°. At its best delay (6–8
// cycles) a healthy servo's residual is its compliance under load and its overshoot; the dead zone of a worn
// gear is not a delay and stays.
// Measured on the simulated Nao (every variant of tools/experiments/model-variants.ini; the 8 field-walk targets
// at 80 % and on the spot; the default, T +30 % and dead-time-6 variants also at 100 %; balance both):
//   healthy variants (13, with and without the reference play of 1.0–1.4°; 141 runs): error ≤ 0.69° in the first
//   0.5 s of walking, ≤ 1.47° after (dead time 6 cycles, 2 rad/s); worn (5°, 24 runs): 1.88–2.1° and 2.06–2.61°.
//   worn_error 1.7° lies between; in 10-minute random walks the healthy robot stayed ≤ 0.96°.
// The verdict: worn once the walk has lasted min_walk_time and error > worn_error; healthy again when error
// falls below healthy_error (hysteresis, so the walk does not switch back and forth near the threshold).
// Why 0.1 s: the verdict then comes in the double support before the first lift-off (planner.start_delay
// 0.25 s), so the first step is already a worn robot's; decided after 0.5 s, the worn robot's first steps at
// 13 mm put its sideways walk on another cycle, and 2 of 6 such walks fell (seeds 1–3 each way).
// Only walking cycles count: standing, the error is the static load's, and a robot standing still is not
// walked by the settings this verdict chooses.
// Non-finite measured angles skip the cycle (the estimate holds); the commands are the engine's own (finite).
// Real-time: fixed arrays, no allocation; max_delay_cycles · 11 absolute differences per cycle.
//
// Parameters (JointPlayEstimator::Parameters; the constructor throws std::invalid_argument naming the field):
// | name             | unit   | default | meaning                                                           |
// |------------------|--------|---------|-------------------------------------------------------------------|
// | worn_error       | rad    | 0.030   | error above which the joints count as worn (1.7°), (0, 0.5]        |
// | healthy_error    | rad    | 0.026   | error below which a worn verdict is withdrawn, (0, worn_error]     |
// | filter_time      | s      | 1.0     | time constant of the error's low-pass, [cycle_time, 60]            |
// | min_walk_time    | s      | 0.1     | walking time before the first verdict, [0, 60]                     |
// | max_delay_cycles | cycles | 12      | largest command→measurement delay tried, [1, kMaxDelayCycles]      |
// | assume_worn      | –      | false   | worn from the start, whatever the error (a robot known to be worn) |
// | enabled          | –      | true    | false: never worn (the error is still estimated)                   |
// cycle_time (s) is the engine's.
#pragma once

#include "naowalk/types.hpp"

#include <array>
#include <cstddef>

namespace naowalk {

class JointPlayEstimator {
 public:
  static constexpr int kMaxDelayCycles = 15;
  /// The leg joints compared: LHipYawPitch … RAnkleRoll (contiguous in Joint).
  static constexpr std::size_t kLegJoints = index(Joint::RAnkleRoll) - index(Joint::LHipYawPitch) + 1;

  struct Parameters {
    double cycle_time = 0.01;     ///< s, the engine's control period
    double worn_error = 0.030;    ///< rad, error above which the joints count as worn
    double healthy_error = 0.026; ///< rad, error below which a worn verdict is withdrawn
    double filter_time = 1.0;     ///< s, time constant of the error's low-pass
    double min_walk_time = 0.1;   ///< s, walking time before the first verdict
    int max_delay_cycles = 12;    ///< cycles, largest delay tried
    bool assume_worn = false;     ///< worn from the start, whatever the error (tools/robot/worn-joints.ini)
    bool enabled = true;          ///< false: never worn (overrides assume_worn)
  };

  struct Output {
    double error = 0.0;      ///< rad, filtered mean |measured − delayed command| at the best delay (0 before any)
    int delay_cycles = 0;    ///< the best delay [cycles]
    double walked_time = 0;  ///< s of walking seen
    bool worn = false;       ///< the verdict
  };

  JointPlayEstimator();
  /// Validates `p`; throws std::invalid_argument naming the field and its limit.
  explicit JointPlayEstimator(const Parameters& p);

  void reset() noexcept;
  /// One cycle: the joints measured now, and whether the robot walks (only walking cycles are counted).
  const Output& update(const JointArray& measured, bool walking) noexcept;
  /// The command sent this cycle (after update): the history the next cycles compare against.
  void recordCommand(const JointArray& commanded) noexcept;

  const Output& output() const noexcept { return out_; }
  const Parameters& parameters() const noexcept { return p_; }

 private:
  using LegAngles = std::array<double, kLegJoints>;
  Parameters p_;
  std::array<LegAngles, kMaxDelayCycles + 1> history_{};  // ring buffer of commands, newest at head_
  std::size_t head_ = 0;
  int recorded_ = 0;                                      // commands in history_ (up to its size)
  std::array<double, kMaxDelayCycles + 1> filtered_{};    // low-passed e_d (not yet bias-corrected)
  double weight_ = 0.0;                                   // the low-pass's weight of its samples (bias correction)
  Output out_;
};

}  // namespace naowalk
