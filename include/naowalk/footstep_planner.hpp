// naowalk — footstep planner: walk request → fixed-capacity queue of timed footsteps.
//
// The planner turns the behaviour layer's request (stand, walk on the spot, or a velocity (vx, vy, vθ))
// into a queue of `Step`s on the engine clock. Every step is one phase of the gait: which foot carries
// the robot, where both feet are when it begins, where the swing foot lands and when. The ZMP
// reference (zmp_reference.hpp), the swing-foot trajectory (swing_foot_trajectory.hpp) and the
// step-timing controller (paper §4.2, paper-notes.md §3, via `stretchCurrentStep`) all read this queue.
//
// Gait (paper §5): steps of `step_duration` (0.25 s), the first `double_support_share` (5 %) of each
// step with both feet on the ground, feet `foot_separation` (0.10 m) apart when walking on the spot.
//
// Geometry, all per step and relative to the support foot (paper-notes.md §5 "Nao step box"):
//   x ∈ [−max_step_backward, max_step_forward], |y| ∈ [min_separation, max_separation], |θ| ≤ max_step_turn;
//   a step that turns reaches further back, toward turn_step_backward in a fully fast turn ("Turning" below).
//   * Walk on the spot (= velocity 0): the swing foot lands parallel to the support foot at foot_separation,
//     i.e. where it lifted once the feet are at the nominal stance.
//   * Forward: the swing foot lands vx·T ahead of the support foot, so the robot centre advances vx·T per step.
//   * Lateral: only the leg on the side of motion opens, to foot_separation + 2·|vy|·T; the next step (other
//     leg) closes back to foot_separation. Two steps move the robot by 2·vy·T: average velocity vy.
//   * Turning: only the foot on the side of rotation turns (toe out) by 2·|vθ|·T about the point midway
//     between the feet; the next step brings the other foot parallel to it. Average yaw rate vθ.
//     Turning stance: about the midpoint of feet at foot_separation the toe-out step breaks the lane rule
//     below at any turn (its heel swings inward, and 0.10 m leaves 5 mm of margin), so limitStep widened it
//     — to 0.15 m at 1 rad — while the closing step came back to 0.10 m: every stride then moved the centre
//     outward by half the widening, and the robot circled instead of turning on the spot (2 rad/s: the feet's
//     midpoint moved 0.07 m forward and 0.12 m outward per second in its own frame, on a circle of ~8 cm).
//     Both steps of a turning walk therefore use the turning separation (turningSeparation): the smallest
//     separation of parallel feet from which the centred toe-out step of this request is legal (0.100 m at
//     0.2 rad/s, 0.121 at 1.0, 0.135 at 1.5, 0.151 at 2.0 with the defaults); walking straight it is
//     foot_separation exactly. The first step of a turn starts from the narrower stance and the centre moves
//     once by half the difference; the stop's closing step returns to foot_separation.
//     Measured on the simulated Nao (tools/experiments/experiments.md, "Turning"): off the spot 0.083 → 0.013 m/s
//     at 1.5 rad/s, 0.14 → 0.047 m/s at 2 rad/s, where the turn walked dropped from 1.79 to 1.66 rad/s.
//     The turning box: above 1.6 rad/s the centred toe-out step lands further behind the support foot than
//     max_step_backward (2 rad/s: 0.064 m); clipped there, the plan circled again (radius ≤ 0.03 m, the 0.047 m/s
//     above). Fast turns: a step that turns more than fast_turn_from (0.75) of max_step_turn — a walk turning
//     faster than 1.5 rad/s — is fast by the share f = (|θ|/max_step_turn − fast_turn_from)/(fast_turn_full −
//     fast_turn_from) ∈ [0, 1] (clamped; fast_turn_full 1: f = 1 at the box's 2 rad/s), and everything below
//     changes only with f, so that slower turns and straight walks keep their plan exactly. The box behind the
//     support foot grows with f from max_step_backward to turn_step_backward (0.065 m) at f = 1 — never
//     narrower than max_step_backward; the speed box (speedBox) keeps max_step_backward. A Nao reaches that far
//     back with a foot turned 1 rad out: the simulated one walks it.
//     Fast turns' double support: at 2 rad/s every stride turned the support sole back by 0.11 rad against
//     the turn, as the other foot lifted and the body's yaw began while the new support foot still carried
//     15-30 N of the robot's 52; a longer double support lets it take the weight first. The double-support
//     share of both steps of a fast turn's stride grows with the f of its toe-out step (2·|vθ|·T) from
//     double_support_share to turn_double_support_share (0.3), reached at fast_turn_full.
//     At 2 rad/s (balance both), both together: the turn walked 1.66 → 1.80-1.84 rad/s, 0.047 → 0.012-0.019 m/s
//     off the spot, and no swing sole touched the floor (6 of 210 steps did). The box alone: 1.54-1.56 rad/s,
//     0.026 m/s; the longer double support alone: 1.82-1.85 rad/s, circling at 0.05 m/s; 0.3 of the step was the
//     best of 0.2, 0.25, 0.28, 0.3, 0.33, 0.35, 0.4; with fast_turn_from 0 (growing from straight walking on)
//     1.5 rad/s lost 1.40 → 1.33-1.39 rad/s and drifted 0.021-0.024 instead of 0.013 m/s. Balance full (step
//     location) took the fast turn's own capture-point error for pushes (2 of 32 runs of 30 s fell); with its
//     push threshold raised in fast turns (step_location_controller.hpp, fast_turn_push_error; fastTurn below)
//     it turns 1.70-1.89 rad/s at 2 rad/s, ≤ 0.016 m/s off the spot, 0 of 32 fell (before the fast-turn rules:
//     1.57-1.76 rad/s, drifting 0.07 m/s).
//     fast_turn_full below 1 gives the turns between 1.5 and 2 rad/s the whole double support and box of the box's
//     fastest turn. With 0.85 (f = 1 from 1.7 rad/s) they walk more of the request (30 s, seeds 1-4 each way;
//     balance both: 1.7 rad/s 0.87-0.90 → 0.88-0.91, 1.8 0.85-0.88 → 0.91-0.92, 1.9 0.88-0.90 → 0.90-0.94,
//     1.6 0.91-0.92 → 0.90-0.91; balance full, seeds 1-3: 1.7 0.90-0.92 → 0.90-0.93, 1.8 0.88-0.91 → 0.93-0.94,
//     1.9 0.92 → 0.94-0.96), but seeded 10-minute random walks with balance both fell in 2 of 32 (seeds 2 and
//     32, at 194 and 400 s; the second reversing from a turn into 1.7 rad/s the other way), against 0 of 32 with
//     1; with full none of 32 fell (seeds 1-32; with 1, none of 16). So the default keeps 1 (turns between 1.5
//     and 2 rad/s walk 0.85-0.92 of the request), and 0.85 is a choice for a robot that turns fast more often.
//     turning_stance = false turns from foot_separation as before: a robot with worn joints (5° of play) turns
//     only from there (the simulated one fell turning at 1.6 rad/s from any stance of 0.105 m or wider).
//   * Worn joints (setWornJoints; the engine's JointPlayEstimator decides): the turn starts from foot_separation
//     whatever turning_stance says, and the turn request is clipped to worn_turn_speed. The simulated worn robot
//     (5° of play at every leg joint, 20 mm lift), balance `both`, asked for 1.6 rad/s fell in 6 of 12 runs of 30 s
//     (seeds 1–6 each way) and turned 0.96–1.07 rad/s in the others; asked for 1.4 it held 12 of 12 at
//     0.99–1.02 rad/s, but with `full` (step location) turning left fell in 2 of 3 runs (9.9 s); asked for 1.2
//     it held 12 of 12 with each (`both` 0.79–0.83 rad/s, `full` 0.75–1.04).
//   * No crossing ("lane" rule, stronger than rectangle non-overlap): every foot is a rectangle
//     (foot_toe ahead, foot_heel behind the foot frame, ±foot_half_width sideways). A swing target is
//     accepted only if (a) the whole swing-foot rectangle lies beyond the support foot's inner edge line
//     plus foot_clearance, in the support-foot frame, and (b) the support-foot rectangle lies beyond the
//     target foot's inner edge line plus foot_clearance, in the target-foot frame. (b) is (a) for the
//     *next* step, whose swing foot is today's support foot, so every step starts and ends legal and
//     the straight swing path (x, y, yaw interpolated in the support frame) stays on its own side.
//     The planner first widens the step (up to max_separation); if that is not enough it reduces the
//     turn (bisection, bounded). Hence the effective minimum separation of parallel feet is
//     max(min_separation, 2·foot_half_width + foot_clearance) = 0.095 m with the defaults.
//
// Speed region: each component within the step box's speed (speedBox: max_step_forward/T, max_step_backward/T,
// (max_separation − foot_separation)/(2T), max_step_turn/(2T)), and a combined request within the p-norm ball
// through those maxima (|vx/vx_max|^p + |vy/vy_max|^p + |vθ/vθ_max|^p ≤ 1, p = combination_exponent; outside it
// the request is scaled down along its own direction), where forward vx_max is combination_forward (1.25) times
// the box's 0.32 m/s: 0.4 m/s. p = 2 is the ellipsoid rUNSWift's walk clips its requests to; the default p = 1
// (the shares of the axes add up to at most 1: 0.2 m/s forward leaves 1.0 rad/s of turn, or 0.1 m/s sideways)
// is what the calibrated simulated Nao walks without falling. Measured with the ball through the box's 0.32 m/s
// (naowalk-sim --scenario random-walk, seeds 1-6, 300 s each, balance full): p = 2 fell in all six runs (after
// 15-204 s), p = 1.5 in four, p = 1.25 and p = 1.1 in two, p = 1 in none. Every fall came in a change of request while walking fast and turning at
// once, where the support sole slips in yaw (0.12-0.16 rad per step at 0.28 m/s with 1 rad/s; its normal force
// swings between about 30 and 85 N within 50 ms). Every axis alone keeps its whole range. Since the turning
// stance (below) p = 2 holds the first minute of seeds 1–16 (before: 10, 12, 13 and 14 fell in it), but seed 1
// still falls at 73 s with p = 2 and holds 600 s with p = 1: the default stays 1.
// Why the ball meets the forward axis beyond the box (combination_forward): through the box's own 0.32 m/s
// the combinations forward 0.2 + turn 1.0 rad/s and forward 0.2 + sideways 0.1 m/s were scaled to 89 %
// (balance both walked 0.170 m/s + 0.867 rad/s, 0.181 m/s). Through 0.4 m/s they are walked as asked (30 s;
// both, seeds 1-6: 0.178-0.192 m/s + 0.89-0.95 rad/s and 0.194-0.198 + 0.101-0.104 m/s; full, seeds 1-3:
// 0.192-0.197 + 0.95-0.98 and 0.199-0.200 + 0.103-0.104), and the random walks still hold (600 s, seeds 1-32
// with both, 1-16 with full: 0 falls). Forward alone stays clipped by the box; backward combinations keep its
// 0.2 m/s.
//
// Acceleration limits: each step walks `speed`, the previous step's speed moved toward the request by at
// most max_acceleration·step_duration per component (standing counts as speed 0). Standing → 0.3 m/s takes
// four steps (1 s) with the defaults; a Stand request first slows down the same way, then closes the feet.
// Why: a step that jumps from 0 to the full step length asks the CoM for the whole acceleration within one
// step, and the simulated Nao, like the real one, tipped over on such starts, stops and reversals; the
// defaults are about rUNSWift's per-step change limits (0.06 m/s forward, 0.1 m/s sideways per step).
//
// Start, stop and request changes:
//   * Standing is an open-ended Support::Double step (t_end = +∞). A walking request while standing ends
//     it `start_delay` after the first update() that sees the request; then stepping starts.
//     First swing foot: left if vy > 0, right if vy < 0; with vy == 0: right if vθ < 0, else left
//     (walk on the spot: left). Hence a lateral or turning start opens the leg on the side of motion.
//   * Stand while walking: the current step finishes, then at most one closing step puts the feet parallel
//     at foot_separation (skipped when they already are), then an open-ended Double step whose first
//     `stand_transfer` seconds the ZMP reference uses to move the ZMP to the midpoint.
//   * Stand while the start delay is running: the Double step becomes open-ended again (no step taken).
//   * A request change takes effect at the next update(): every step that has not started
//     (t_begin > t_now) is discarded and re-planned; started steps are never changed (except by
//     stretchCurrentStep and relocateCurrentStep). An unchanged request (the engine may repeat it every cycle) costs nothing.
//
// Parameters (FootstepPlanner::Parameters; the constructor throws std::invalid_argument naming the field):
// | name                 | unit | default | meaning                                                           |
// |----------------------|------|---------|-------------------------------------------------------------------|
// | step_duration        | s    | 0.25    | nominal duration T of one step, (0, 10]                            |
// | double_support_share | 1    | 0.05    | fraction of each step with both feet down at its start, [0, 1)    |
// | foot_separation      | m    | 0.10    | nominal distance between foot centres (standing, on the spot)      |
// | min_separation       | m    | 0.088   | minimum lateral distance swing↔support foot, support frame, > 0   |
// | max_separation       | m    | 0.20    | maximum lateral distance swing↔support foot, support frame (0.2 m/s sideways) |
// | max_step_forward     | m    | 0.08    | max swing-foot x ahead of the support foot per step, ≥ 0          |
// | max_step_backward    | m    | 0.05    | max swing-foot x behind the support foot per step, ≥ 0 (0.2 m/s)  |
// | max_step_turn        | rad  | 1.0     | max |yaw| of the swing foot relative to the support foot, [0, 1] (2.0 rad/s) |
// | start_delay          | s    | 0.25    | standing → first step: double support kept after the request, ≥ 0 |
// | stand_transfer       | s    | 0.0125  | ZMP transfer to the midpoint at the start of a final stand, ≥ 0   |
// | foot_toe             | m    | 0.10    | foot rectangle: extent ahead of the foot frame, > 0               |
// | foot_heel            | m    | 0.05    | foot rectangle: extent behind the foot frame, > 0                 |
// | foot_half_width      | m    | 0.045   | foot rectangle: half width, > 0                                   |
// | foot_clearance       | m    | 0.005   | minimum gap kept between the feet (lane rule above), ≥ 0          |
// | max_acceleration_x   | m/s² | 0.3     | vx changes by at most this × step_duration per step, ≥ 0 (0: none) |
// | max_acceleration_y   | m/s² | 0.4     | the same for vy                                                    |
// | max_acceleration_theta | rad/s² | 4.0 | the same for vθ                                                    |
// | combination_exponent | 1    | 1.0     | p of the combined-request limit (speed region below), [1, 16]      |
// | combination_forward  | 1    | 1.25    | vx_max of that limit / the box's forward speed (speed region below), [1, 4] |
// | turning_stance       | –    | true    | turn from the turning separation ("Turning" above); false: from foot_separation |
// | worn_turn_speed      | rad/s | 1.2    | largest turn request with worn joints ("Worn joints" above), > 0 |
// | fast_turn_from       | 1    | 0.75    | turn per step / max_step_turn above which a turn is fast ("Turning" above), [0, 0.99] |
// | fast_turn_full       | 1    | 1.0     | turn per step / max_step_turn from which a turn is fully fast (f = 1), (fast_turn_from, 1] |
// | turn_step_backward   | m    | 0.065   | the box behind the support foot for a fully fast step (never below max_step_backward), [0, 1] |
// | turn_double_support_share | 1 | 0.3  | double-support share of a fully fast turn, [0, 0.99] |
// Also: min_separation < max_separation, min_separation ≤ foot_separation ≤ max_separation and
// foot_separation ≥ 2·foot_half_width + foot_clearance (otherwise standing feet would overlap).
#pragma once

#include "naowalk/types.hpp"

#include <array>
#include <cstddef>

namespace naowalk {

/// One phase of the gait on the engine clock. For Support::Left/Right that foot carries the robot; the other
/// foot stays on the ground for the first `double_support` seconds (the double-support share, paper 5 % of
/// the step) and then swings from its start pose to `swing_target`, touching down at t_end.
/// Support::Double: standing (start/stop), both feet on the ground, t_end may be +infinity (open-ended);
/// `double_support` is then the time the ZMP reference takes to move into the midpoint of the feet.
struct Step {
  Support support = Support::Double;
  Pose2 left, right;          ///< both feet at t_begin, odometry frame (foot frame = ankle projection on the ground)
  Pose2 swing_target;         ///< swing foot pose at t_end (Double: equal to `right`, unused)
  Pose2 planned_target;       ///< swing_target as planned, before relocateCurrentStep moved it
  double t_begin = 0.0;       ///< s, engine clock
  double t_end = 0.0;         ///< s; t_end − t_begin = nominal duration + stretch (Double: may be +∞)
  double double_support = 0.0;  ///< s of double support at the start of the step
  double stretch = 0.0;         ///< s added to this step by the step-timing controller
  Pose2 speed;                  ///< (vx, vy, vθ) this step walks [m/s, m/s, rad/s], after the acceleration limits; 0 standing

  /// The foot carrying the robot. Double: the left foot (so "support frame" is always defined).
  Pose2 supportFoot() const;
  /// The swing foot at t_begin. Double: the right foot (which does not move).
  Pose2 swingStart() const;
  /// The side of the swing foot. Double: Side::Right (consistent with supportFoot()/swingStart()).
  Side swingSide() const;
  /// t_end − t_begin (+∞ for an open-ended Double step).
  double duration() const;
  /// duration() − stretch: what the planner scheduled.
  double nominalDuration() const;
  /// t_begin + double_support: lift-off time of the swing foot.
  double swingBegin() const;
  /// nominalDuration() − double_support (≥ 0): the nominal swing time SwingFootTrajectory expects.
  double nominalSwingDuration() const;
  /// Feet poses at t_end (support foot unchanged, swing foot at swing_target; Double: unchanged).
  Pose2 leftAtEnd() const;
  Pose2 rightAtEnd() const;
};

/// Fixed-capacity queue of steps (no allocation). Element 0 may be the step BEFORE the current one: the
/// planner keeps one finished step so the ZMP transfer of the current step knows where it comes from.
/// Steps are contiguous in time (step i+1 begins at step i's t_end) when built by FootstepPlanner.
/// The mutating members are public so that tests and tools can build plans by hand.
class StepPlan {
 public:
  static constexpr std::size_t kCapacity = 32;

  std::size_t size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  bool full() const noexcept { return size_ == kCapacity; }
  /// Step i; an index ≥ size() returns the last stored step (a default Step if empty), never UB.
  const Step& operator[](std::size_t i) const noexcept;
  const Step& front() const noexcept { return (*this)[0]; }
  const Step& back() const noexcept { return (*this)[size_ == 0 ? 0 : size_ - 1]; }
  /// Index of the step with t_begin <= t < t_end: the first step whose t_end is > t; the last one if t is
  /// beyond the plan; 0 if t is before the plan, the plan is empty, or t is NaN.
  std::size_t indexAt(double t) const noexcept;
  /// t_end of the last step (−∞ if empty).
  double endTime() const noexcept;

  void clear() noexcept { size_ = 0; }
  /// Append a step; false (and nothing changes) when full.
  bool push(const Step& s) noexcept;
  /// Remove the first n steps (all if n ≥ size()).
  void dropFront(std::size_t n) noexcept;
  /// Keep only the first n steps.
  void truncate(std::size_t n) noexcept;
  /// Mutable step i (clamped like operator[]).
  Step& at(std::size_t i) noexcept;

 private:
  std::array<Step, kCapacity> steps_{};
  std::size_t size_ = 0;
};

/// Walk request → footstep queue. See the file comment for the gait, geometry and parameter table.
class FootstepPlanner {
 public:
  struct Parameters {
    double step_duration = 0.25;
    double double_support_share = 0.05;
    double foot_separation = 0.10;
    double min_separation = 0.088;
    double max_separation = 0.20;
    double max_step_forward = 0.08;
    double max_step_backward = 0.05;
    double max_step_turn = 1.0;
    double start_delay = 0.25;
    double stand_transfer = 0.0125;
    double foot_toe = 0.10;
    double foot_heel = 0.05;
    double foot_half_width = 0.045;
    double foot_clearance = 0.005;
    double max_acceleration_x = 0.3;      ///< m/s², change of vx between steps (0: none)
    double max_acceleration_y = 0.4;      ///< m/s², change of vy between steps (0: none)
    double max_acceleration_theta = 4.0;  ///< rad/s², change of vθ between steps (0: none)
    double combination_exponent = 1.0;    ///< p of the combined-request limit Σ|v_i/v_i,max|^p ≤ 1, [1, 16]
    double combination_forward = 1.25;    ///< vx_max of that limit as a multiple of the box's forward speed, [1, 4]
    bool turning_stance = true;           ///< turn from the turning separation (turningSeparation); false: foot_separation
    double worn_turn_speed = 1.2;         ///< rad/s, largest turn request while the joints are worn (setWornJoints)
    double fast_turn_from = 0.75;             ///< share of max_step_turn per step above which a turn is fast ("Turning")
    double fast_turn_full = 1.0;              ///< share of max_step_turn per step from which a turn is fully fast
    double turn_double_support_share = 0.3;   ///< double_support_share at a turn of max_step_turn per step
    double turn_step_backward = 0.065;        ///< m, max_step_backward for a step turning max_step_turn
  };

  /// What setRequest did. `rejected`: Velocity mode with a non-finite component, or an invalid mode; the
  /// previous request is kept. (Stand and WalkOnSpot ignore the velocity fields, so they are never rejected.)
  /// `clipped`: the velocity was limited to what the step box and the no-crossing rule allow.
  /// `applied`: the request now in force (Stand/WalkOnSpot with zero velocities).
  struct RequestReport {
    bool rejected = false;
    bool clipped = false;
    WalkRequest applied;
  };

  /// Default parameters (paper values).
  FootstepPlanner();
  /// Validates `p`; throws std::invalid_argument naming the field and its limit.
  explicit FootstepPlanner(const Parameters& p);

  /// Standing double support from t on, feet at `left`/`right` (non-finite inputs are replaced by t = 0
  /// and nominal feet about the origin). The request in force is kept: if it is a walk, stepping starts
  /// start_delay after the next update().
  void reset(double t, const Pose2& left, const Pose2& right) noexcept;

  /// Set the request; applied from the next step that has not started, at the next update().
  /// Limits per step: vx ∈ [−max_step_backward, max_step_forward]/T, |vy| ≤ (max_separation −
  /// foot_separation)/(2T), |vθ| ≤ max_step_turn/(2T), and vθ further reduced if the turning step would
  /// violate the no-crossing rule even at max_separation (checked from parallel feet).
  RequestReport setRequest(const WalkRequest& r) noexcept;

  /// The robot's joints are worn (joint_play_estimator.hpp) or not: worn, it turns from foot_separation and at
  /// most worn_turn_speed ("Worn joints" above). A change applies like a new request, from the next step that
  /// has not started; the last request is clipped again (request() changes).
  void setWornJoints(bool worn) noexcept;
  bool wornJoints() const noexcept { return worn_; }

  /// Re-plan if the request changed, drop old steps (keep one before the current), extend the plan so it
  /// covers [t_now, plan_until] (plan().endTime() > plan_until), bounded by StepPlan::kCapacity.
  /// Non-finite t_now: no-op. NaN or plan_until < t_now: plan_until = t_now.
  void update(double t_now, double plan_until) noexcept;

  /// Step-timing control: the step current at t_now ends `extra` s later (stretch += extra) and every later
  /// step shifts by `extra`. Only delays: extra ≤ 0, non-finite, or an open-ended step → no-op.
  void stretchCurrentStep(double t_now, double extra) noexcept;

  /// Step location control (step_location_controller.hpp): the step current at t_now lands at its planned
  /// target moved by `correction` (support-foot frame, m; replaces any earlier correction of this step),
  /// clipped to the step box and the no-crossing rule (*clipped set when it had to be). Every later step is
  /// dropped and re-planned from the moved foot at the next update(). Returns the target relative to the
  /// support foot. Double support, an open-ended step or non-finite input → no-op (returns the zero pose).
  Pose2 relocateCurrentStep(double t_now, const Eigen::Vector2d& correction, bool* clipped = nullptr) noexcept {
    return relocateCurrentStep(t_now, correction, p_.max_step_forward, 0.0, clipped);
  }
  /// The same with the box's front at `forward` (≥ max_step_forward, else max_step_forward) and its back at
  /// `backward` (≥ the box's back at the step's turn, else the box's): a pushed robot's step may reach further than
  /// the planning box (StepLocationController push_reach, push_reach_backward).
  Pose2 relocateCurrentStep(double t_now, const Eigen::Vector2d& correction, double forward, double backward,
                            bool* clipped) noexcept;

  /// Clip a swing-foot pose `relative` to the support foot (support-foot frame) for a swing foot on
  /// `swing_side` to the step box and the no-crossing rule (widen first, then reduce the turn). Sets
  /// *clipped (if given) when the pose had to change. Non-finite input → nominal parallel pose.
  Pose2 limitStep(Side swing_side, const Pose2& relative, bool* clipped = nullptr) const noexcept;
  /// The same with the box's front at least `forward` ahead of and its back at least `backward` behind the support
  /// foot (smaller or non-finite: the box's front or back).
  Pose2 limitStep(Side swing_side, const Pose2& relative, double forward, double backward,
                  bool* clipped) const noexcept;

  const StepPlan& plan() const noexcept { return plan_; }
  /// The fast-turn share f ∈ [0, 1] of the stride `s` belongs to ("Turning": 0 up to 1.5 rad/s, 1 at 2 rad/s),
  /// from the speed it walks; the step location controller raises its push threshold with it.
  double fastTurn(const Step& s) const noexcept { return fastTurnShare(2.0 * s.speed.theta * p_.step_duration); }
  const Step& current(double t) const noexcept { return plan_[plan_.indexAt(t)]; }
  const Parameters& parameters() const noexcept { return p_; }
  /// The request in force (as reported in RequestReport::applied).
  const WalkRequest& request() const noexcept { return request_; }
  /// True when the request in force makes the robot step (WalkOnSpot or Velocity).
  bool walkingRequested() const noexcept { return request_.mode != WalkRequest::Mode::Stand; }

 private:
  void replan(double t_now) noexcept;
  void extend(double t_now, double plan_until) noexcept;
  Step nextStep(const Step& last) const noexcept;
  /// The speed of the step after `last`: last's speed moved toward the request within the acceleration limits.
  Pose2 rampedSpeed(const Step& last) const noexcept;
  Pose2 desiredRelative(Side swing_side, const WalkRequest& r) const noexcept;
  double requiredSeparation(double x, double theta) const noexcept;  // canonical (left swing) frame
  /// Separation of parallel feet while walking `r`: foot_separation, or wider where the turn's toe-out step
  /// about the midpoint of parallel feet at foot_separation would break the lane rule (header, "Turning").
  double turningSeparation(const WalkRequest& r) const noexcept;
  /// How fast a turn of step_turn per step is: 0 up to fast_turn_from of max_step_turn, 1 from fast_turn_full.
  double fastTurnShare(double step_turn) const noexcept;
  /// double_support_share for a walk turning at vθ: toward turn_double_support_share with the stride's turn.
  double doubleSupportShare(double vtheta) const noexcept;
  /// The box's limit behind the support foot for a step that turns by step_turn: toward turn_step_backward.
  double stepBackward(double step_turn) const noexcept;
  bool parallelAtNominal(const Pose2& left, const Pose2& right) const noexcept;

  Parameters p_;
  StepPlan plan_;
  WalkRequest request_;
  WalkRequest asked_;  // the last accepted request before clipping (setWornJoints clips it again)
  bool worn_ = false;   // setWornJoints
  bool replan_pending_ = false;
};

/// The planner's speed box: the largest walk request per axis that setRequest accepts without clipping, from
/// the per-step limits above (one step of step_duration T moves the robot by vx·T; sideways and turning need
/// two steps, the opening and the closing one). A request on one axis inside the box is walked as asked; a combined
/// one must also lie inside the p-norm ball through these maxima (file comment), and a turn may be reduced further
/// by the no-crossing rule (setRequest reports both as clipped).
/// | name      | unit  | value                                       |
/// |-----------|-------|---------------------------------------------|
/// | forward   | m/s   | max_step_forward / T                        |
/// | backward  | m/s   | max_step_backward / T (a magnitude, ≥ 0)    |
/// | sideways  | m/s   | (max_separation − foot_separation) / (2T)   |
/// | turn      | rad/s | max_step_turn / (2T)                        |
/// Defaults: 0.32, 0.20, 0.20 m/s and 2.0 rad/s. Parameters that FootstepPlanner would reject give what the
/// formulas give (T ≤ 0: all zero), so callers can show the box of a configuration they have not validated.
struct SpeedBox {
  double forward = 0.0;
  double backward = 0.0;
  double sideways = 0.0;
  double turn = 0.0;
};
inline SpeedBox speedBox(const FootstepPlanner::Parameters& p) noexcept {
  const double T = p.step_duration;
  if (!(T > 0.0)) return {};
  const double side = p.max_separation - p.foot_separation;
  return {p.max_step_forward / T, p.max_step_backward / T, (side > 0.0 ? side : 0.0) / (2.0 * T),
          p.max_step_turn / (2.0 * T)};
}

}  // namespace naowalk
