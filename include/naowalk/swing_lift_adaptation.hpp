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
// FK of the measured joints). Per step the adaptation takes the apex A = max h_m over the step's single support
// and, at the next step's start, moves the extra lift e of the leg that swung by the shortfall against the
// target lift:
//
//   e_leg ← clamp(e_leg + gain · (target_apex − A), 0, max_extra)
//
// One e per leg: each leg has its own gears, and the two steps of a stride differ (turning, the toe-out step
// lifted 9.7 mm and the closing step 3.6 mm on the worn robot; one shared e swung with them and the robot fell).
// The new e applies from the next step, whose swing foot is still on the floor then (no jump in the command).
// Not adapted: the first step of a walk (it starts from the standing pose and lifts less on every robot: 5 mm
// of the 13 on the healthy simulated Nao), a step during which a push was being recovered, a step whose apex
// could not be measured (no single support, a non-finite height). With the healthy robot's apex above the
// target (≥ 8.9 mm at the field-walk targets), e stays 0 and the walk is exactly the one without it.
//
// Parameters (SwingLiftAdaptation::Parameters; the constructor throws std::invalid_argument naming the field):
// | name         | unit | default | meaning                                                           |
// |--------------|------|---------|-------------------------------------------------------------------|
// | target_apex  | m    | 0.008   | measured apex below which the lift is raised, [0, 0.1]            |
// | gain         | –    | 1.0     | extra lift per metre of shortfall, per step, [0, 2]               |
// | max_extra    | m    | 0.01    | largest extra lift, [0, 0.05]                                     |
// | enabled      | –    | true    | false: the extra lift stays 0                                     |
// target_apex 8 mm: 60 % of the default 13 mm lift, below the healthy robot's lowest apex (8.9 mm) and above the
// worn robot's (6.4 mm). An absolute target, not a share of step_height: a robot already given a higher lift
// (tools/robot/worn-joints.ini, 20 mm) reaches 8 mm and is left alone (with 60 % of 20 mm the adaptation
// raised it further and a worn robot's turn fell in one of six runs).
#pragma once

#include "naowalk/types.hpp"

#include <array>

namespace naowalk {

class SwingLiftAdaptation {
 public:
  struct Parameters {
    double target_apex = 0.008;
    double gain = 1.0;
    double max_extra = 0.01;
    bool enabled = true;
  };

  struct Input {
    double step_begin = 0.0;       ///< s, start of the step the cycle belongs to (identifies the step)
    bool single_support = false;   ///< one foot swings in this step now
    Side swing_side = Side::Left;  ///< the leg that swings in this step
    double measured_height = 0.0;  ///< m, swing sole above the support sole (FK of the measured joints)
    bool disturbed = false;        ///< a push is being recovered: this step does not adapt the lift
  };

  SwingLiftAdaptation();
  /// Validates `p`; throws std::invalid_argument naming the field and its limit.
  explicit SwingLiftAdaptation(const Parameters& p);

  void reset() noexcept;
  /// One cycle; a new step (step_begin changed) first adapts the extra lift of the leg that swung in the last.
  void update(const Input& in) noexcept;

  /// The extra lift of this leg's swing [m] (changes only when a new step begins).
  double extra(Side leg) const noexcept { return extra_[index(leg)]; }
  /// Apex measured over the last completed step [m] (NaN before the first one).
  double lastApex() const noexcept { return last_apex_; }
  const Parameters& parameters() const noexcept { return p_; }

 private:
  Parameters p_;
  std::array<double, 2> extra_{};
  double step_begin_ = 0.0;
  Side swing_side_ = Side::Left;  // of the step in progress
  double apex_ = 0.0;      // of the step in progress
  bool measured_ = false;  // apex_ holds at least one single-support sample
  bool previous_measured_ = false;  // the step before this one had single support
  bool disturbed_ = false;
  double last_apex_ = 0.0;
};

}  // namespace naowalk
