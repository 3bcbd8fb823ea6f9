// naowalk — SwingLiftAdaptation: raises the commanded lift of the swing foot when the measured lift falls short
// (not in the paper; the paper's Bezier swing foot is executed open loop).
//
// Why: a robot with worn gears (about 5° of play per leg joint, B-Human's threshold for a "worn joints" warning)
// lets its unloaded swing leg hang within the play. On the simulated Nao with 5° of play at every leg joint the
// swing sole rose 4 of the commanded 13 mm; walking backward it dragged the floor and the robot tipped over its
// heels (0.16 m/s fell after 4.4 s). A fixed higher lift is no remedy: 20 mm on a healthy robot costs the forward
// walk 10 % of its speed (0.3 m/s walked at 0.273 instead of 0.303 m/s).
//
// What: the joint encoders measure the link side of the gears, so the forward kinematics of the measured legs
// shows the lift the robot really makes: h_m = z of the swing sole in the support sole's frame (both from the
// FK of the measured joints). Per step the adaptation takes the apex A = max h_m over the step's single support.
// A leg whose apex fell below engage_apex in engage_steps counted steps in a row is engaged; from then on, at
// the start of each next step, the extra lift e of the leg that swung moves by its shortfall against the target:
//
//   e_leg ← clamp(e_leg + gain · (target_apex − A), 0, max_extra)
//
// One e per leg: each leg has its own gears, and the two steps of a stride differ (turning, the toe-out step
// lifted 9.7 mm and the closing step 3.6 mm on the worn robot).
// The new e applies from the next step, whose swing foot is still on the floor then (no jump in the command).
// Not counted: the first step of a walk (it starts from the standing pose and lifts less on every robot: 5 mm
// of the 13 on the healthy simulated Nao), a step in which a push was detected (the step location controller's
// capture-point test, which runs in every configuration), a step whose apex could not be measured (no single
// support, a non-finite height).
// Why the engagement: walking on the spot the healthy robot's apex is 8.3–8.6 mm, at the field-walk targets
// ≥ 8.9 mm, the worn robot's 5–6.5 mm. Adapting every robot toward 8 mm touched the healthy one's walk on the spot
// (push-walk-on-spot, avc: pace back after 1.99 instead of 1.74 s); with the engagement the speed sweep, the push
// envelope and the field-walk targets are unchanged (it engages in some turns at 1.5–1.6 rad/s, and on simulated
// robots whose contact or joints make the sole rise less: tools/experiments/experiments.md). One low step engages:
// the worn robot walking backward at 0.16 m/s, engaged after 2 or 3 low steps, fell after 6.5–8 s (seeds 1–3),
// after 1 it holds (−0.154 m/s). A target below 8 mm is too little for it (7 mm:
// fell after 7.1 s). The median of a leg's last three apexes instead of the engagement lagged: the worn robot's lift
// oscillated (0–10 mm, period ~3 s) and it fell walking backward after 7.2 s.
//
// Worn joints (JointPlayEstimator): on a robot the estimator finds worn, both legs lift worn_extra more, and the
// regulation above acts on top (13 + 7 = 20 mm: the lift the worn robot's parameter file used to set, which held
// every field-walk target on the simulated worn robot, where the regulation to 8 mm alone lost turns). The worn share
// changes only while no foot swings (Input::single_support false), so the foot being commanded never jumps.
//
// Parameters (SwingLiftAdaptation::Parameters; the constructor throws std::invalid_argument naming the field):
// | name         | unit | default | meaning                                                           |
// |--------------|------|---------|-------------------------------------------------------------------|
// | target_apex  | m    | 0.008   | measured apex the adaptation keeps, once engaged, [0, 0.1]        |
// | engage_apex  | m    | 0.0075  | apex below which a step counts as low, [0, target_apex]           |
// | engage_steps | –    | 1       | consecutive low steps of a leg that engage its adaptation, [1, 100] |
// | gain         | –    | 1.0     | extra lift per metre of shortfall, per step, [0, 2]               |
// | max_extra    | m    | 0.01    | largest extra lift, [0, 0.05]                                     |
// | worn_extra   | m    | 0.007   | lift added on a robot with worn joints, [0, 0.05]                 |
// | enabled      | –    | true    | false: the extra lift stays 0                                     |
// Absolute apexes, not shares of step_height: a robot already given a higher lift (the worn robot's 20 mm)
// reaches 8 mm and is left alone (aiming at 60 % of 20 mm the adaptation raised it further, and a worn
// robot's turn fell in one of six runs).
#pragma once

#include "naowalk/types.hpp"

#include <array>

namespace naowalk {

class SwingLiftAdaptation {
 public:
  struct Parameters {
    double target_apex = 0.008;   ///< m, measured apex an engaged leg is brought to
    double engage_apex = 0.0075;  ///< m, a counted step below this is low
    int engage_steps = 1;         ///< low steps in a row that engage a leg
    double gain = 1.0;            ///< extra lift per metre of shortfall, per step
    double max_extra = 0.01;      ///< m, largest extra lift
    double worn_extra = 0.007;    ///< m, lift added while the joints are worn (Input::worn)
    bool enabled = true;          ///< false: the extra lift stays 0 (the apex is still measured)
  };

  struct Input {
    double step_begin = 0.0;       ///< s, start of the step the cycle belongs to (identifies the step)
    bool single_support = false;   ///< one foot swings in this step now
    Side swing_side = Side::Left;  ///< the leg that swings in this step
    double measured_height = 0.0;  ///< m, swing sole above the support sole (FK of the measured joints)
    bool disturbed = false;        ///< a push is being recovered: this step does not adapt the lift
    bool worn = false;             ///< the joints are worn (JointPlayEstimator): worn_extra more lift
  };

  SwingLiftAdaptation();
  /// Validates `p`; throws std::invalid_argument naming the field and its limit.
  explicit SwingLiftAdaptation(const Parameters& p);

  void reset() noexcept;
  /// One cycle; a new step (step_begin changed) first adapts the extra lift of the leg that swung in the last.
  void update(const Input& in) noexcept;

  /// The extra lift of this leg's swing [m] (changes only while no foot swings).
  double extra(Side leg) const noexcept { return extra_[index(leg)] + worn_; }
  /// Apex measured over the last completed step with single support [m], counted or not (NaN before the first).
  double lastApex() const noexcept { return last_apex_; }
  const Parameters& parameters() const noexcept { return p_; }

 private:
  Parameters p_;
  std::array<double, 2> extra_{};  // the regulated extra per leg (extra() adds worn_)
  double step_begin_ = 0.0;
  Side swing_side_ = Side::Left;  // of the step in progress
  double apex_ = 0.0;      // of the step in progress
  bool measured_ = false;  // apex_ holds at least one single-support sample
  bool previous_measured_ = false;  // the step before this one had single support
  std::array<int, 2> low_steps_{};      // per leg, consecutive counted steps with the apex below engage_apex
  std::array<bool, 2> engaged_{};       // per leg, the adaptation acts (engage_steps low steps were seen)
  bool disturbed_ = false;
  double last_apex_ = 0.0;
  double worn_ = 0.0;  // worn_extra while the joints are worn (latched while no foot swings), else 0
};

}  // namespace naowalk
