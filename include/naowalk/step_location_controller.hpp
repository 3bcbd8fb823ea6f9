// naowalk — StepLocationController: the swing foot's target follows the measured capture point (beyond the
// paper; paper-notes.md §5, the paper's future work).
//
// The divergent component of the LIPM about the support foot, ξ = c + ċ/ω (ω = √(g/h)), moves away from the
// pivot as ξ(t + Δ) = ξ(t)·e^{ωΔ}. Between now and the exchange of the pendulum origin (the ZMP reference's
// jump onto the swing foot, zmp.lead_time before the touchdown) nothing but the foot placement can change
// where it ends up. A push shows as a gap between the measured and the commanded ξ; at the exchange that gap
// has grown to
//
//   e = (ξ_measured − ξ_commanded)·e^{ω·Δt_switch}                  (support-foot frame, x forward, y left)
//
// and a foot moved by e puts the new pendulum origin where the commanded gait would have had it relative to
// the CoM's divergent motion: the walk goes on from the displaced state instead of falling over it. The
// correction applied to the planned swing target is
//
//   Δu = gain · deadzone(e)   per axis,   lateral: outward only,   |Δu| ≤ max_*,   rate ≤ max_rate
//
// then the planner clips the moved target to the step box and the no-crossing rule
// (FootstepPlanner::relocateCurrentStep) and re-plans every later step from it, so the ZMP preview sees the
// moved foot at once and a second step follows the first where one was not enough (the error persists into
// the next step and is corrected there again).
//
// Why each part:
// * Outward only: a push toward the support side would ask for a step across the support leg. There the
//   step-timing rule (paper §4.2) delays the exchange instead; both work in the configuration `full`.
// * Deadzone: the compliant robot's measured CoM runs ~90 ms behind its command even undisturbed (paper
//   Fig. 8's phase lag), so e is never zero; inside the deadzone the planned steps are kept exactly, which
//   keeps the undisturbed walk (speeds, odometry) that of `both`. Not quite at speed: walking at 0.2 m/s the
//   window's first cycle (0.06 s into the step) sees e_x ≈ −0.03 … −0.04 m, so every undisturbed step's target
//   moves 5–10 mm back for one cycle (and the commanded CoM half that, com_shift) and returns the next; on the
//   spot none. Requiring the error beyond the deadzone for 3 cycles removes it but measured no better (walking
//   toward the support side 2.39 → 2.26 N·s, forward 3.41 → 3.44; tools/experiments/experiments.md, issue 14).
// * Window: the controller acts only in the last `window` seconds before the switch. At the start of a step
//   the measured CoM is still on its way back from the previous support foot (it runs ~90 ms behind its
//   command on the compliant robot), and that lag, carried over the whole step by e^{ωΔt}, shows as an
//   outward error of up to 0.08 m on every undisturbed step on the spot; 50 ms into the step it is inward
//   (the measured CoM swings wider over the support foot than commanded) and the deadzone holds. A push early
//   in the step is acted on once the window opens: its error persists and grows.
// * Rate limit: the swing foot is commanded along a Bezier from its lift-off pose to the target
//   (swing_foot_trajectory.hpp); a target that jumps makes the commanded foot jump by the same amount times
//   the progress of the swing. max_rate bounds that to max_rate·T per cycle.
// * com_shift: when the foot moves sagittally the commanded CoM (the MPC's state) moves along by half the
//   relocation (of its first max_sagittal: "Backward reach" below). Without it a robot pushed backward while walking at 0.2 m/s stepped back while its commanded
//   CoM walked on: 0.15 m ahead of the real one after 1 s, the torso pitched back and it fell (envelope walking
//   at 0.2 m/s, swing side: 0.83 → 0.89 of the fixed pose; on the spot forward 1.41 → 1.47).
//   On a robot with worn joints (joint_play_estimator.hpp) the engine uses worn_com_shift (0) instead: on the
//   simulated robot with 5° of play the CoM shift made `full` fall walking backward at 0.16 m/s (4.8 s) and
//   turning at 1.6 rad/s (3.4, 3.8 s), and its push limits on the spot were forward 1.86, backward 0.57 N·s
//   (means over the five phases); without it the walks hold and the limits are 3.13 and 1.77 N·s. (The
//   healthy robot keeps 0.5: without the shift forward 3.67 → 3.51, backward 1.68 → 1.75 N·s.)
// * push_detected: an error of more than push_error (0.12 m) is a push, not the gait's own lag (undisturbed
//   walking at 0.3 m/s or turning at 2 rad/s reaches |e| ≈ 0.10 m); the engine raises the sagittal gyro
//   balance gains for the rest of that step (sagittal_balance.hpp push_gain_scale). If the push lift's verdict
//   (below) finds it sagittal, Output::sagittal_push also turns the torso upright at the hips for the rest of the
//   step (sagittal_balance.hpp, the hip strategy).
//   Fast turns (FootstepPlanner, "Turning": above 1.5 rad/s) raise the threshold toward fast_turn_push_error:
//   there the turn's own error reaches 0.10-0.2 m (the robot leans back 0.06-0.14 rad, its soles slip), every
//   other step counted as a push, the doubled gyro gains and the frozen bias filter then made the configuration
//   `full` fall turning at 2 rad/s in 2 of 32 runs of 30 s (seeds 1-16 each way) and turn 1.42-1.75 rad/s; with
//   0.3 m at 2 rad/s all 32 hold at 1.70-1.89 rad/s (without the gain doubling both falls held too). Slower turns
//   and straight walking keep push_error (the push envelope is unchanged); a global 0.3 m cost it forward pushes
//   on the spot 3.67 → 3.38 N·s.
// * Push lift (push_lift, push_lift_ratio): while a sagittal push moves the swing foot, the foot also rises higher,
//   by push_lift · |Δu_x| / max_sagittal (Output::lift; the engine adds it to the apex of this swing). A robot
//   pushed forward or backward pitches with its torso (0.13–0.35 rad in the steps after a 4 N·s forward push on the
//   spot), so its swing sole, tilted with the leg and carried along by the falling CoM, meets the floor early, short
//   of the moved target. The same 4.1 N·s forward push 0.05 s after an exchange on the spot, with and without the
//   lift (tools/sim/scenarios/recovery-step.json at 4.1 N·s): the first recovery step's sole rose 7 → 15 mm, the
//   second's 25 → 32 mm, and the second landed 0.119 instead of 0.105 m ahead. In the envelope (the engine's own
//   loop) full survives that push only with the lift (test_push_recovery_regression), and the means rise on the
//   spot forward 3.67 → 3.75 and backward 1.68 → 1.79 N·s, walking at 0.2 m/s forward 2.77 → 3.05 N·s
//   (tools/experiments/experiments.md, issue 14). Proportional to the sagittal relocation, the lift is
//   rate-limited with it (max_rate: 10 mm in 40 ms) and held with it to the touchdown.
//   Sagittal only: the lift counts if |e_x| ≥ push_lift_ratio · |e_y| when the sagittal relocation starts, and
//   that verdict is kept for the step. A lateral push loads the swing foot (the robot tips onto it), and lifting
//   it then costs: with ratio 1 the envelope walking at 0.2 m/s toward the swing side fell from 2.86 to 2.74 N·s
//   (its 0.00 s cell 3.75 → 3.38); with ratio 2 no lateral cell lost beyond the bisection's noise. Judged every
//   cycle, the verdict flipped with the error's direction and the foot's command jumped by the lift; kept once
//   any cycle was sagittal, it cost walking (swing 2.76, support 2.07, forward 2.92 against 2.85, 2.16, 3.05 N·s).
//   Stepping earlier instead (the step shortened by 0.03 or 0.06 s on a detected push, a throw-away build) gained
//   nothing on the spot (forward 3.67 → 3.69 / 3.33 N·s) and cost walking forward (2.77 → 2.27 N·s).
// * Push reach (push_reach, engine): once a push is detected in a step, its relocated target may lie up to
//   push_reach (0.10 m) ahead of the support foot instead of the planning box's max_step_forward (0.08 m). Walking
//   forward at 0.2 m/s a step lands 0.05 m ahead, so a forward push's 0.04 m relocation met the box's front; with the
//   reach walking forward pushes rose 3.05 → 3.41 N·s (1.51 × the fixed pose, within 10 % of the spot's 1.67). For
//   every relocated step (not only pushed ones) it cost the 0.32 m/s forward walk (the speed sweep fell there: fast
//   undisturbed steps are relocated too, toward the legs' reach). The planned steps and the speed box keep the box.
// * Inertial lateral error (Input::inertial_lateral_velocity, Output::lateral_error, inertial_trigger): once the outward
//   capture-point error computed with the accelerometer-fed lateral CoM velocity (state_estimator.hpp
//   com_velocity_inertial) passes inertial_trigger (0.08 m) in a step, the outward correction reads it instead of e_y
//   for the rest of that step. Pushed toward its swing side the robot rolls onto the swing foot within 30–80 ms; the
//   kinematic velocity showed −0.13 m/s 50 ms into such a push where the ground truth was −0.31 (on the spot, 2.4 N·s
//   at 0.15 s), so e_y passed the deadzone only when the foot was already landing. Envelope, means over noise seeds
//   1–4: walking at 0.2 m/s toward the swing side 2.78 → 3.02, toward the support side 2.20 → 2.36 N·s; the spot and
//   the sagittal directions within ±0.05. Why the trigger: read from the first millimetre, it lifted the spot's swing
//   side too (2.76 → 3.05) but moved undisturbed steps — on the spot outward by up to 9 mm in 14 % of the cycles, at
//   0.3 m/s in 4 % (0.7 % with e_y): the inertial error shows more of the compliant robot's own lateral lag — and the
//   600 s random walks of `full` fell in 4 of seeds 1–16 (none with e_y). Trigger 0.05 m: 2 of 16 fell (spot swing
//   side 2.91); 0.06 m: none of seeds 1–16, 2 of 17–32; 0.08 m: none of seeds 1–48. Undisturbed walking on the spot
//   reaches 0.04 m. Only the outward correction: used for e as a whole (the push test, the lift's verdict, the sagittal
//   axis too), the larger lateral error judged sagittal pushes lateral, and the spot lost forward 4.41 → 4.19 and
//   backward 2.09 → 1.93 N·s (seed 1); the timing rule fed with it walked forward 0.30 instead of 0.32 m/s.
// * Frozen after the exchange of the pendulum origin (Δt_switch ≤ −after_switch, default 0): the ZMP reference is
//   already on the swing foot there; moving it then shifts the reference under a foot that carries the robot.
// * Gain 0.5 and at most 0.04 m sagittally: the measured CoM includes the torso's rotation, which the compliant
//   joints give back; with gain 1 forward pushes on the spot fell that 0.5 survived, and with 0.08 m a lateral
//   push while walking at 0.2 m/s (the torso pitches too) stepped 8 cm forward and fell (swing side walking:
//   0.74 of the fixed pose with 0.08 m, 0.83 with 0.04). Forward, that is; backward see the next point.
// * Backward reach (max_backward, push_reach_backward; the engine's CoM shift): backward the sole reaches 0.05 m
//   behind the ankle against 0.10 m ahead, and a robot pushed backward on the spot ran over its heels with
//   steps of 0.04 m (tools/experiments/experiments.md, issue 14). Backward corrections may therefore reach
//   max_backward (0.09 m), and a step relocated after a detected push may land push_reach_backward (0.10 m)
//   behind the support foot instead of the planning box's max_step_backward (0.05 m). The engine's CoM shift
//   (com_shift) follows only the first max_sagittal of a relocation from the planned target: with the whole
//   0.09 m shifted the commanded CoM jumped 4.5 cm back under a robot still moving forward, and walking at
//   0.2 m/s the robot pitched back and fell (walking backward pushes 1.82 → 1.70 N·s). Measured (`push-sweep
//   --balance full`, mean N·s over the five phases, noise seeds 1–4): backward on the spot 2.09 → 2.51 (1.26 →
//   1.51 × the fixed pose), walking at 0.2 m/s 1.82 → 2.04, walking forward 3.87 → 4.04, the others within 0.05.
//   Tried: max_backward 0.06 m (spot 2.30, seed 1, the whole relocation shifted), 0.08 m (spot 2.52, walking 1.86),
//   0.10 m (spot 2.43, walking 2.19, seeds 1–2); a quarter of the CoM shift for the part beyond max_sagittal
//   (walking 1.77 and 1.90, seeds 1–2). The random walks of `full` (600 s, seeds 1–48) do not fall. Cost: walking
//   forward at the speed box's 0.32 m/s the speed sweep fell with noise seed 3 too (0.31 m/s walked; seed 4 did
//   before), where a relocation of more than 0.04 m back was what fell; and walking backward at 80 % of its new
//   limit (2.0 N·s) the walk takes longer than the run to regain its speed (experiments.md, recovery).
// * Bias removal (bias_time): the measured CoM's offset from the commanded one has a slowly varying part that
//   is no push — after minutes of turning and changing requests the compliant robot's measured CoM trailed its
//   command by 2–4 cm along the walk for seconds on end. Carried to the switch by e^{ωΔt} that read as a
//   capture-point error of −0.07 … −0.24 m, and every step was shortened by the full max_sagittal until the
//   robot rocked over its sole's edge (random walk seed 1, 600 s, fell at 362.8 s; with gain 0 it held). The
//   controller therefore subtracts a first-order low-pass (time constant bias_time) of that offset from the
//   measured CoM, along the support foot's x: the lag points along the walk and turns with the robot (kept in
//   odometry, a turning robot's offset averaged out); laterally the gait's offset alternates with the support
//   side, and filtering it too changed no measured result. The filter holds while a push is detected; a push
//   is over in ~1 s, so the 5 s filter takes up less than a fifth of its error. Removing only the bias beyond
//   1 cm made seed 1 fall at 84.7 s: the filter works on the whole offset.
//
// Inputs are expressed in the support-foot frame. The measured state is the estimator's, lagged by the
// command→measurement delay; the caller carries it forward over that lag (lipmPredict) so that both states
// describe the same instant.
//
// Parameters (StepLocationController::Parameters; the constructor throws std::invalid_argument naming the field):
// | name              | unit | default | meaning                                                              |
// |-------------------|------|---------|----------------------------------------------------------------------|
// | com_height        | m    | 0.255   | h of the LIPM, ω = √(g/h) (the engine sets its own)                  |
// | gravity           | m/s² | 9.81    | g                                                                    |
// | gain              | –    | 0.5     | share of the predicted capture-point error moved into the footstep, [0, 2] |
// | deadzone_sagittal | m    | 0.02    | |e_x| below this moves nothing; above, the excess counts, [0, 0.2]    |
// | deadzone_lateral  | m    | 0.02    | the same for the outward e_y, [0, 0.2]                               |
// | max_sagittal      | m    | 0.04    | largest forward Δu_x, [0, 0.2] (the step box limits the target further); also the part of a relocation the CoM shift follows and the relocation of a full push lift |
// | max_backward      | m    | 0.09    | largest backward |Δu_x|, [0, 0.2] (see "Backward reach")              |
// | max_outward       | m    | 0.10    | largest outward Δu_y, [0, 0.2]                                       |
// | max_rate          | m/s  | 1.0     | largest change of Δu per second (per axis), (0, 10]                   |
// | com_shift         | –    | 0.5     | share of a sagittal relocation also applied to the commanded CoM (engine), [0, 1] |
// | worn_com_shift    | –    | 0.0     | com_shift on a robot with worn joints (engine), [0, 1]                 |
// | push_error        | m    | 0.12    | |e| beyond this counts as a push (Output::push_detected), > 0            |
// | fast_turn_push_error | m | 0.3     | the same in a fully fast turn (Input::fast_turn = 1; linear in f), ≥ push_error |
// | window            | s    | 0.16    | act only while Δt_switch ≤ window (earlier: Δu held at 0 or its value), [0, 1] |
// | after_switch      | s    | 0.0     | keep acting this long after the switch, [0, 0.2] (0.03 gained nothing on late swing-side pushes) |
// | bias_time         | s    | 5.0     | time constant of the sagittal measured − commanded CoM offset removed as bias, [0, 60]; 0: off |
// | push_lift         | m    | 0.01    | extra apex of the swing foot at a full sagittal relocation (max_sagittal), [0, 0.05]; 0: off |
// | push_reach        | m    | 0.10    | a step relocated after a detected push reaches this far ahead of the support foot (engine; the planning box's 0.08 m otherwise), [0, 0.2] |
// | push_reach_backward | m  | 0.10    | the same behind the support foot (engine; the box's 0.05 m otherwise), [0, 0.2] |
// | push_lift_ratio   | –    | 2.0     | the lift counts if |e_x| ≥ push_lift_ratio · |e_y| when the sagittal relocation starts, [0, 100] |
// | inertial_trigger  | m    | 0.08    | the outward correction reads the inertial lateral error once its outward part passes this (for the step), [0, 1] |
#pragma once

#include "naowalk/types.hpp"

#include <Eigen/Core>

#include <cmath>
#include <limits>

namespace naowalk {

/// The LIPM about the origin carried forward by dt: x(dt) = x cosh ωdt + ẋ/ω sinh ωdt and its derivative
/// (paper Eqs. 12–14 use the same solution). Used to bring a lagged measurement to the present.
inline void lipmPredict(double x, double v, double omega, double dt, double& x_out, double& v_out) noexcept {
  const double ch = std::cosh(omega * dt), sh = std::sinh(omega * dt);
  x_out = x * ch + v / omega * sh;
  v_out = x * omega * sh + v * ch;
}

class StepLocationController {
 public:
  struct Parameters {
    double com_height = 0.255;
    double gravity = 9.81;
    double gain = 0.5;
    double deadzone_sagittal = 0.02;
    double deadzone_lateral = 0.02;
    double max_sagittal = 0.04;
    double max_backward = 0.09;
    double max_outward = 0.10;
    double max_rate = 1.0;
    double window = 0.16;
    double after_switch = 0.0;
    double com_shift = 0.5;
    double worn_com_shift = 0.0;  ///< com_shift while the joints are worn (JointPlayEstimator)
    double push_error = 0.12;
    double fast_turn_push_error = 0.3;
    double bias_time = 5.0;
    double push_lift = 0.01;
    double push_lift_ratio = 2.0;
    double push_reach = 0.10;
    double push_reach_backward = 0.10;
    double inertial_trigger = 0.08;
  };

  struct Input {
    Eigen::Vector2d measured_com = Eigen::Vector2d::Zero();       ///< m, support-foot frame, at the present
    Eigen::Vector2d measured_velocity = Eigen::Vector2d::Zero();  ///< m/s, support-foot frame
    Eigen::Vector2d commanded_com = Eigen::Vector2d::Zero();      ///< m, support-foot frame
    Eigen::Vector2d commanded_velocity = Eigen::Vector2d::Zero(); ///< m/s, support-foot frame
    double time_to_switch = 0.0;  ///< s until the pendulum origin moves to the swing foot
    Side swing_side = Side::Left;
    double step_begin = 0.0;      ///< t_begin of the current step: a new value starts from Δu = 0
    double cycle_time = 0.01;     ///< s
    bool measuring = false;       ///< single support, measurement valid: e, the bias and the push detection run
    bool active = false;          ///< measuring and configuration `full`: the swing target is moved
    double fast_turn = 0.0;       ///< the stride's fast-turn share f ∈ [0, 1] (FootstepPlanner::fastTurn)
    /// m/s, support-foot frame, at the present: the lateral CoM velocity from the accelerometer
    /// (StateEstimator com_velocity_inertial) for the outward correction; not finite: measured_velocity.y()
    double inertial_lateral_velocity = std::numeric_limits<double>::quiet_NaN();
  };

  struct Output {
    Eigen::Vector2d error = Eigen::Vector2d::Zero();       ///< e: capture-point error at the switch [m]
    double lateral_error = 0.0;  ///< e_y the outward correction uses: the inertial one once triggered, else e_y [m]
    Eigen::Vector2d correction = Eigen::Vector2d::Zero();  ///< Δu applied to the planned target [m]
    double bias = 0.0;        ///< sagittal CoM offset removed as bias [m], along the support foot's x
    bool changed = false;     ///< Δu differs from the previous cycle's (the plan must be moved)
    bool frozen = false;      ///< outside the window, past the switch, or inactive: Δu held
    bool rate_limited = false;
    bool saturated = false;   ///< a max_* bound was applied
    bool push_detected = false;  ///< |e| exceeded push_error in this step (latched until the next step)
    bool sagittal_push = false;  ///< push_detected, and the push lift's verdict found it sagittal (the hip strategy, sagittal_balance.hpp)
    double lift = 0.0;           ///< m, extra apex of this step's swing foot (push lift, header)
  };

  StepLocationController();
  explicit StepLocationController(const Parameters& p);

  /// One cycle. Non-finite inputs hold the previous correction (frozen), never propagate. While measuring the
  /// bias filter follows the sagittal measured − commanded CoM offset, also outside the window, and e and
  /// push_detected are computed in the window in every configuration (the engine's swing lift adaptation skips
  /// pushed steps); only while active does the correction move.
  Output update(const Input& in) noexcept;
  /// Forget the correction and the bias (a new walk).
  void reset() noexcept;

  double omega() const noexcept { return omega_; }
  const Parameters& parameters() const noexcept { return p_; }

 private:
  double lift() const noexcept;
  /// Fills out's correction, push_detected, sagittal_push and lift from the state; returns out.
  Output& withState(Output& out) const noexcept;

  Parameters p_;
  double omega_;
  Eigen::Vector2d correction_ = Eigen::Vector2d::Zero();
  double bias_ = 0.0;  ///< sagittal, along the support foot [m]
  double step_begin_ = -1.0;
  bool push_ = false;
  bool sagittal_ = false;  ///< push lift: the error was sagittal when the sagittal relocation started (kept for the step)
  bool inertial_ = false;  ///< the outward inertial lateral error passed inertial_trigger in this step (kept for the step)
};

}  // namespace naowalk
