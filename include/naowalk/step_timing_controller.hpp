// naowalk — StepTimingController: lateral step-timing control by orbital energy (paper §4.2, Eqs. 8–15)
// and TargetEnergyCalibrator (E_t measured on the nominal gait, paper-notes.md §3).
//
// Normalised frame (paper-notes.md §3). Everything is evaluated on one lateral axis whose origin is the current
// pendulum origin and whose positive direction points toward the next pendulum origin, so the step S > 0
// for either support leg. The caller gives support-foot-frame values (y to the left); the controller
// mirrors them: ŷ = σ·y, Ŝ = σ·S_y with σ = −1 on left support (the next foot is to the right) and +1 on
// right support. In this frame the CoM normally sits at ŷ > 0 (inside, between the feet), decelerates
// toward the pivot, reaches the apex y0 (closest approach) and rebounds toward the next foot.
//
//   t_n = atanh(ẏ_n / (k y_n)) / k,   y0 = sign(y_n)·√(y_n² − ẏ_n²/k²)          (Eqs. 12, 13; k = √(g/h))
//   E_sw = ½[ẏ² − k²(y − S)²] = ½k²[2 y0 S cosh(kt) − y0² − S²]                 (Eq. 14, exact)
//   t_s = acosh((2E_t + k²(S² + y0²)) / (2 y0 k² S)) / k,   Δt_s = t_s − t_n      (Eq. 15)
//
// Δt_smin: the same with the pivot at the outer sole edge, y' = y + d_out, S' = S + d_out (E_sw is
// unchanged by the shift because y' − S' = y − S). The decision per cycle (paper §4.2):
//   1. if Δt_sch < Δt_smin: delay the exchange by one control cycle            (reason EdgeBound)
//   2. else, if the exchange is due this cycle (Δt_sch ≤ T) and the CoM has covered less than 45 % of
//      the distance to the next pendulum origin (ŷ < 0.45 Ŝ): delay one cycle  (reason HalfwayRule)
//   3. a requested delay that would take the total delay of this step beyond its cap is refused and the step
//      goes                                                                   (reason CapReached)
//      The cap is max_total_delay, and while walking forward or backward at most max_delay_travel / |v_x|
//      (not in the paper; delayCap). The rule is lateral, and while it holds the exchange the sagittal walk goes
//      on over the support foot: walking at 0.2 m/s, pushed toward the support side, the simulated Nao caught
//      the push on that foot and the rule held the step for the 0.5 s the cap allowed; the commanded CoM walked
//      on (the preview expects the step every cycle, so it never brakes), the CoM ended 0.15 m ahead of the
//      support ankle, the torso pitched 0.2 rad forward and the robot fell forward after it had absorbed the
//      lateral push. 0.04 m of travel (0.2 s at 0.2 m/s) raised the walking push limit toward the support side
//      2.11 → 2.39 N·s (mean over the phases 0–0.2 s; a flat 0.3 s cap: 2.17, 0.1 s: 2.18) with the other
//      directions within the bisection's noise. On the spot (v_x = 0) the cap stays max_total_delay: the rule
//      on the ideal LIPM (test_lateral_push_lipm) and the paper's push-walk-on-spot need its long delays.
//   0. (before 1 and 2; not in the paper) no delay once the swing foot is already loaded within
//      touchdown_window of the scheduled exchange (`touchdown`): the robot has put weight on it, the pivot
//      is no longer the support sole the rule assumes, and holding the exchange only keeps the ZMP
//      reference on the foot the robot is leaving. On the simulated Nao after a 3 N·s push the swing
//      foot touched down 40 ms early and the edge bound then held the exchange for 17 more cycles.
//
// Domain of Eqs. 12–15 (paper-notes.md §3 table), every case with a finite, defined result. The cases are told
// apart by the capture point ξ = ŷ + ẏ/k of the pivot (the divergent component of the LIPM), which makes
// the paper-notes.md rows mutually exclusive (the rows "y ≤ 0" and "ratio ≥ +1" overlap for y ≤ 0, ẏ > 0):
//
// | OrbitCase     | condition (pivot frame)               | result                                              |
// |---------------|---------------------------------------|-----------------------------------------------------|
// | NoRebound     | ξ ≤ 0 (ratio ≤ −1, or y ≤ 0 moving    | Δt = kNoExchange (finite sentinel, 1000 s): keep     |
// |               | outward / too slowly inward)          | delaying up to the cap; y0 = 0, t_n from the clamped |
// |               |                                       | ratio                                                |
// | NoApex        | ξ > 0 and |ẏ| ≥ k|ŷ| (ratio ≥ +1, or | Δt = 0: heading to the next foot with surplus       |
// |               | crossing the pivot inward)            | (step as soon as feasible; the 45 % rule still holds)|
// | TargetMet     | apex exists, acosh argument < 1       | Δt = 0: E_sw ≥ E_t at every instant                  |
// | Apex          | apex exists, argument ≥ 1             | Δt = max(0, t_s − t_n) (Eq. 15)                      |
// | Invalid       | S ≤ min_step or non-finite input      | Δt = 0, no delay, flag `invalid_input`               |
//
// Near |ratio| → 1 the ratio is clamped to ±(1 − ratio_clamp) inside atanh and y0 uses the √ form, so
// t_n stays finite (|t_n| ≤ atanh(1 − 1e-6)/k ≈ 1.17 s at h = 0.255 m).
//
// Parameters (StepTimingController::Parameters)
// | name             | unit  | default | meaning                                                              |
// |------------------|-------|---------|----------------------------------------------------------------------|
// | com_height       | m     | 0.255   | h of the LIPM, k = √(g/h) (paper §5)                                 |
// | gravity          | m/s²  | 9.81    | g                                                                    |
// | target_energy    | m²/s² | −0.037  | E_t relative to the next pendulum origin; paper-notes.md §3 value for the MPC |
// |                  |       |         | gait with S = 0.10 m. Replace by TargetEnergyCalibrator's result.   |
// | outer_edge       | m     | 0.050   | d_out, pivot → outer sole edge (src/sim/model/README.md §3.1: 50.0 mm) |
// | halfway_fraction | –     | 0.45    | share of the distance to the next origin the CoM must have covered   |
// | touchdown_window | s     | 0.10    | a loaded swing foot this close to the exchange stops delays (0: off) |
// | max_total_delay  | s     | 0.50    | cap on the delays added to one step; afterwards the step goes        |
// | max_delay_travel | m     | 0.04    | walking, the cap is at most this / |forward_speed| (0: no such cap)   |
// | ratio_clamp      | –     | 1e-6    | atanh argument is clamped to ±(1 − ratio_clamp)                       |
// | min_step         | m     | 0.005   | smallest Ŝ accepted; below it the input is flagged invalid           |
//
// Constraints checked by the constructor (std::invalid_argument names the parameter and the limit):
// com_height, gravity > 0; target_energy finite; outer_edge ∈ [0, 0.2]; halfway_fraction ∈ [0, 1];
// max_total_delay ∈ [0, 5]; max_delay_travel ∈ [0, 1]; ratio_clamp ∈ (0, 0.1]; min_step > 0.
#pragma once

#include <naowalk/types.hpp>

#include <cstdint>

namespace naowalk {

/// Why the exchange was delayed this cycle.
enum class DelayReason : std::uint8_t {
  None = 0,     ///< no delay
  EdgeBound,    ///< Δt_sch < Δt_smin (pivot at the outer sole edge)
  HalfwayRule,  ///< exchange due but the CoM has covered < 45 % of the distance to the next origin
  CapReached,   ///< a delay was wanted but the step already used max_total_delay: the step goes
};
const char* delayReasonName(DelayReason r);

/// Which branch of the Eq. 12–15 domain table applied (see the header comment).
enum class OrbitCase : std::uint8_t { Apex = 0, TargetMet, NoApex, NoRebound, Invalid };
const char* orbitCaseName(OrbitCase c);

/// Time to the target energy for one pivot (Eqs. 12–15), normalised frame.
struct ExchangeTiming {
  OrbitCase orbit = OrbitCase::Invalid;
  double ratio = 0.0;  ///< ẏ/(k y), clamped to ±(1 − ratio_clamp) (0 for y = 0)
  double t_n = 0.0;    ///< s, time since the apex (Eq. 12; negative before the apex)
  double y0 = 0.0;     ///< m, apex position (Eq. 13); 0 when there is no apex
  double t_s = 0.0;    ///< s, apex-relative time at which E_sw = E_t (Eq. 15); 0 if not applicable
  double dt = 0.0;     ///< s, remaining time Δt = t_s − t_n ≥ 0, or kNoExchange
};

/// Inputs of one cycle, support-foot frame (x forward, y left), SI.
struct StepTimingInput {
  double com_y = 0.0;       ///< m, lateral CoM relative to the current pendulum origin
  double com_vy = 0.0;      ///< m/s, lateral CoM velocity
  double step_y = 0.0;      ///< m, next pendulum origin relative to the current one (< 0 on left support)
  Side support = Side::Left;       ///< the leg carrying the robot now
  double time_to_exchange = 0.0;   ///< Δt_sch [s], scheduled time left until the support exchange
  double delay_applied = 0.0;      ///< s, total delay already added to this step
  double cycle_time = 0.01;        ///< T [s]
  bool swing_foot_loaded = false;  ///< the swing foot's FSRs report contact (StateEstimator hysteresis)
  double forward_speed = 0.0;      ///< m/s, the step's commanded sagittal speed (the delay cap; 0 on the spot)
};

/// Output of one cycle (also the telemetry of the rule).
struct StepTimingDecision {
  double delay = 0.0;                   ///< s to add to Δt_sch this cycle: 0 or cycle_time
  DelayReason reason = DelayReason::None;
  double dt_schedule = 0.0;             ///< Δt_sch as given [s]
  double dt_s = 0.0;                    ///< Δt_s, centre pivot [s] (kNoExchange when no rebound)
  double dt_s_min = 0.0;                ///< Δt_smin, outer-edge pivot [s]
  double energy = 0.0;                  ///< E_sw now, relative to the next origin [m²/s²] (Eq. 14)
  double target_energy = 0.0;           ///< E_t used [m²/s²]
  double t_n = 0.0;                     ///< s, centre pivot (Eq. 12)
  double y0 = 0.0;                      ///< m, centre pivot apex (Eq. 13)
  double progress = 0.0;                ///< ŷ/Ŝ, share of the distance to the next origin covered
  OrbitCase centre_case = OrbitCase::Invalid;
  OrbitCase edge_case = OrbitCase::Invalid;
  bool no_rebound = false;              ///< the CoM will not rebound from the centre pivot
  bool not_recoverable = false;         ///< not even from the outer-edge pivot: timing cannot save it
  bool invalid_input = false;           ///< non-finite input, T ≤ 0 or Ŝ ≤ min_step: no decision
  bool touchdown = false;               ///< swing foot already loaded near the exchange: no delay
};

class StepTimingController {
 public:
  struct Parameters {
    double com_height = 0.255;
    double gravity = kGravity;
    double target_energy = -0.037;
    double outer_edge = 0.050;
    double halfway_fraction = 0.45;
    double max_total_delay = 0.50;
    double max_delay_travel = 0.04;
    double ratio_clamp = 1e-6;
    double min_step = 0.005;
    double touchdown_window = 0.10;
  };

  /// "Never" as a finite number of seconds (no rebound: the exchange cannot be timed by energy).
  static constexpr double kNoExchange = 1000.0;

  StepTimingController();  ///< default Parameters
  explicit StepTimingController(const Parameters& p);

  /// One cycle of the rule. Pure (no state), bounded work, no allocation, never NaN.
  StepTimingDecision update(const StepTimingInput& in) const noexcept;

  /// The most delay one step may get at this sagittal speed [s]: max_total_delay, and while walking
  /// (|forward_speed| > 0, max_delay_travel > 0) at most max_delay_travel / |forward_speed|. A non-finite speed
  /// counts as 0.
  double delayCap(double forward_speed) const noexcept;

  /// Eqs. 12–15 for one pivot in the normalised frame (y, ẏ relative to the pivot, S to the next
  /// origin, all along the axis toward the next foot). Every domain case gives a finite result.
  static ExchangeTiming solve(double y, double yd, double S, double k, double target_energy,
                              double ratio_clamp = 1e-6) noexcept;

  /// Eq. 14, E_sw = ½[ẏ² − k²(y − S)²] (normalised or not: it is mirror invariant). 0 if non-finite.
  static double orbitalEnergy(double y, double yd, double S, double k) noexcept;

  /// E_sw of an input (mirroring is irrelevant for the energy). 0 for a non-finite input.
  double energyOf(const StepTimingInput& in) const noexcept;

  /// Replace E_t (e.g. with TargetEnergyCalibrator::target()); non-finite values are ignored.
  void setTargetEnergy(double e) noexcept;
  double targetEnergy() const noexcept { return params_.target_energy; }
  double k() const noexcept { return k_; }
  const Parameters& parameters() const noexcept { return params_; }

 private:
  Parameters params_;
  double k_ = 0.0;
};

/// Measures the target orbital energy E_t on the nominal (undisturbed) gait: the engine reports E_sw at
/// each support exchange of the first steps; the first `skip_exchanges` (gait start-up) are ignored,
/// the next `exchanges` are recorded, and E_t = min(recorded) − margin. Taking the minimum minus a small
/// margin keeps Δt_smin below Δt_sch at every nominal exchange, so the rule is silent in undisturbed
/// walking (paper-notes.md §3: the uncalibrated pure-LIPM target adds ~20 ms to every nominal step).
/// The margin is 0.02 m²/s², not a hair: the first steps are measured while the planner still accelerates,
/// and the calibrated simulated Nao's exchange energy scatters by about that much from step to step at
/// speed; with 0.001 the edge bound fired on undisturbed steps and the 0.3 m/s walk fell (experiments.md).
///
/// Parameters
/// | name           | unit  | default | meaning                                                 |
/// |----------------|-------|---------|---------------------------------------------------------|
/// | skip_exchanges | –     | 2       | start-up exchanges ignored                              |
/// | exchanges      | –     | 4       | exchanges recorded before the target is fixed (≥ 1)     |
/// | margin         | m²/s² | 0.02    | E_t is set this far below the smallest recorded energy  |
/// | fallback       | m²/s² | −0.037  | target() before calibration completes (paper-notes.md §3 value)  |
/// | plausible_min  | m²/s² | −1.0    | samples outside [plausible_min, plausible_max] rejected |
/// | plausible_max  | m²/s² | 0.5     |                                                         |
class TargetEnergyCalibrator {
 public:
  struct Parameters {
    int skip_exchanges = 2;
    int exchanges = 4;
    double margin = 0.02;
    double fallback = -0.037;
    double plausible_min = -1.0;
    double plausible_max = 0.5;
  };

  TargetEnergyCalibrator();  ///< default Parameters
  explicit TargetEnergyCalibrator(const Parameters& p);

  /// Forget every sample (e.g. the gait restarts); target() returns the fallback again.
  void reset() noexcept;
  /// Report E_sw at one nominal support exchange. Returns true if the sample was recorded (false when
  /// skipped, non-finite, implausible, or calibration already complete). No allocation.
  bool addExchange(double energy) noexcept;
  bool calibrated() const noexcept { return recorded_ >= params_.exchanges; }
  /// E_t: the calibrated value once calibrated(), else `fallback`.
  double target() const noexcept;
  int recorded() const noexcept { return recorded_; }
  double minimum() const noexcept { return min_; }
  double maximum() const noexcept { return max_; }
  const Parameters& parameters() const noexcept { return params_; }

 private:
  Parameters params_;
  int seen_ = 0;
  int recorded_ = 0;
  double min_ = 0.0;
  double max_ = 0.0;
};

}  // namespace naowalk
