// naowalk::sim experiments (issue 6) on the in-process closed loop (closed_loop.hpp): the paper's two
// experiments (paper-notes.md §4) and the push envelope, as metrics the scenario runner writes to metrics.json /
// envelope.json and the regression tests check.
//
// Experiment 1 — tilt and release (paper Fig. 6). Standing (no steps, the MPC holds the ZMP midway
// between the feet), released at rest on the right sole's outer edge, tilted by `tilt` rad.
//   * first_rebound_reduction = 1 − P₂/P₁, P₁ = peak |roll rate| of the fall back toward flat (the first
//     lobe of the ground-truth torso roll rate), P₂ = peak |roll rate| of the first rebound (the next lobe,
//     opposite sign). A lobe is a run of samples of one sign with |ω| > kLobeDeadband and ≥ rate_threshold
//     (a bump that never reaches rate_threshold is not motion; see lobes() in experiments.cpp).
//   * settle_time_s: the first time from which on, until the end of the run, |roll rate| < rate_threshold
//     and both soles lie flat (|sole roll| < flat_threshold and foot force > kFlatForce for both feet);
//     −1 (JSON null) if never, or if the robot fell.
//   * oscillations: lobes after the first whose peak |ω| exceeds rate_threshold (the rebounds).
//   * largest recoverable tilt: bisection on the tilt (no fall within the run).
//
// Experiment 2 — push while walking on the spot (paper Figs. 7, 8). The paper's parameters are the engine
// defaults (R/Q 1e-7, h 0.255 m, feet 0.1 m, K_c 0.5, 0.25 s steps, 5 % double support, ZMP offsets
// 0.01 m inward / 0.005 m forward). Walk from t = 0, a lateral push of `impulse` N·s for 0.1 s at the
// torso CoM height at `push_time`.
//   * pace_recovery_time_s: step i starts at the support exchange e_i, lasts d_i = e_{i+1} − e_i; its
//     lateral CoM amplitude A_i = ½(max − min) of the ground-truth CoM y over one gait cycle
//     [e_i, e_{i+2}). A_nom = mean A_i of the cycles inside [1 s, push_time). The pace is back at the first
//     exchange e_i ≥ push_time with d_i, d_{i+1}, d_{i+2} within 10 ms of the nominal step duration and
//     A_i, A_{i+1}, A_{i+2} within 20 % of A_nom; the time is e_i − push_time (−1 / null: never, or fell).
//   * delays: runs of consecutive cycles in which the step-timing rule delayed the exchange for the same
//     reason: {time_s of the first, cycles, reason: edge-bound | halfway-rule | cap-reached}.
//
// The envelope: for each walking condition (walking on the spot: "spot"; walking forward at V m/s from t = 0:
// "walk_V"), each configuration (every BalanceMode of kBalanceModes: open, avc, timing, both, full) and each
// direction the largest impulse of a 0.1 s push at the torso CoM height survived (bisection, resolution
// ≤ 0.05 N·s), `phase` s after the first support exchange at or after the condition's `earliest`. Directions
// are relative to the ground-truth torso heading at the push start (LoopPush): lateral toward the support-leg
// side ("support") or the swing side ("swing"), sagittal along the heading ("forward") or against it
// ("backward"). Plus the fixed-pose standing robot (no controller; pushed at 0.5 s; the same value for every
// phase; "support" = toward −y, "swing" = toward +y — the standing robot is symmetric laterally, not
// sagittally, so forward and backward are measured each). The fixed pose is independent of the condition: its
// cells run once (EnvelopeCell::condition empty) and are reported under every condition. Survival: no fall
// within `survive` s after the push. Each cell (condition × configuration × direction × phase) is one run of
// the push-sweep (experiment_sweeps.hpp): the cells run in parallel on the sweep's thread pool, or sharded
// across machines.
//
// The walking condition's `earliest` (kWalkConditionEarliest = 4.0 s): the planner ramps the request up at
// 0.3 m/s² (0.67 s to 0.2 m/s), the ground-truth speed follows later (the CoM lags the plan): the stride-centred
// mean of the torso's forward speed of a walk at 0.2 m/s from standing is within 10 % of the request from 1.02 s
// (both) / 1.07 s (open) on, and stays within 0.19–0.21 m/s (measured on 8 s pushless runs, the window of
// velocityRecoveryTime). 4.0 s leaves the gait (step timing, sway) 3 s more to settle; the prefix is shared by
// a cell's runs (resume points), so it costs little.
#pragma once

#include "closed_loop.hpp"
#include "json_metric.hpp"

#include <functional>
#include <string>
#include <vector>

namespace naowalk::sim {

inline constexpr double kLobeDeadband = 0.02;  ///< rad/s, roll-rate lobes start above this
inline constexpr double kFlatForce = 5.0;      ///< N, a flat sole must carry at least this

// ------------------------------------------------------------------ experiment 1: tilt and release

/// | name            | unit  | default | meaning                                              |
/// |-----------------|-------|---------|------------------------------------------------------|
/// | tilt            | rad   | 0.1     | initial tilt onto the right sole's outer edge, (0, 1] |
/// | seconds         | s     | 4.0     | run length after the release                         |
/// | rate_threshold  | rad/s | 0.1     | settled: |roll rate| below this                       |
/// | flat_threshold  | rad   | 0.01    | settled: |sole roll| of both feet below this          |
/// | hold_open_loop  | bool  | false   | open loop while held, the configuration from the release |
/// | engine          |       | paper   | WalkingEngine parameters                             |
struct TiltReleaseOptions {
  double tilt = 0.1;
  double seconds = 4.0;
  double rate_threshold = 0.1;
  double flat_threshold = 0.01;
  bool hold_open_loop = false;
  WalkingEngine::Parameters engine;
};

struct TiltReleaseMetrics {
  BalanceMode balance = BalanceMode::Open;
  double tilt_rad = 0.0;
  bool fell = false;
  double fall_peak = 0.0;     ///< rad/s, P₁
  double rebound_peak = 0.0;  ///< rad/s, P₂
  double first_rebound_reduction = 0.0;  ///< 1 − P₂/P₁ (fraction; < 0 if the rebound is faster)
  double settle_time_s = -1.0;           ///< −1: never settled (JSON null)
  int oscillations = 0;
  /// Largest tilt [rad] this configuration is released from without a fall (largestRecoverableTilt);
  /// −1: not searched (JSON null). Filled by the CLI, not by tiltRelease.
  double largest_recoverable_tilt_rad = -1.0;
};

/// Metrics of a tilt-release trace (pure function of the trace; exposed for tests).
TiltReleaseMetrics analyseTiltRelease(const LoopResult& run, double tilt, double rate_threshold,
                                      double flat_threshold);
/// One tilt-release run in `mode`; the trace is returned in `out` if given.
TiltReleaseMetrics tiltRelease(ClosedLoop& loop, BalanceMode mode, const TiltReleaseOptions& o,
                               LoopResult* out = nullptr);
/// Largest tilt [rad] released without a fall, by bisection in [0, hi] to `resolution`.
double largestRecoverableTilt(ClosedLoop& loop, BalanceMode mode, TiltReleaseOptions o,
                              double resolution = 0.005, double hi = 0.6);

// ------------------------------------------------------------------ experiment 2: push walking on the spot

/// | name       | unit | default | meaning                                                   |
/// |------------|------|---------|-----------------------------------------------------------|
/// | impulse    | N·s  | 2.0     | push impulse (0.1 s); > 0 toward the robot's left (+y)     |
/// | duration   | s    | 0.1     | push duration                                             |
/// | push_time  | s    | 2.5     | push start (paper: 2.5 s)                                 |
/// | seconds    | s    | 7.0     | run length                                                |
/// | engine     |      | paper   | WalkingEngine parameters (the paper's are the defaults)   |
struct PushWalkOptions {
  double impulse = 2.0;
  double duration = 0.1;
  double push_time = 2.5;
  double seconds = 7.0;
  WalkingEngine::Parameters engine;
};

struct PushDelay {
  double time_s = 0.0;  ///< scenario time of the first delayed cycle
  int cycles = 0;       ///< consecutive delayed cycles
  std::string reason;   ///< edge-bound | halfway-rule | cap-reached
};

struct PushWalkMetrics {
  BalanceMode balance = BalanceMode::Open;
  bool fell = false;
  double fall_time_s = -1.0;
  double push_impulse_ns = 0.0;
  double push_time_s = 0.0;
  double pace_recovery_time_s = -1.0;  ///< −1: never (JSON null)
  std::vector<PushDelay> delays;
  double nominal_step_s = 0.25;
  double nominal_amplitude_m = 0.0;    ///< A_nom
  std::vector<double> exchanges;       ///< s
};

PushWalkMetrics analysePushWalk(const LoopResult& run, const PushWalkOptions& o, BalanceMode mode);
PushWalkMetrics pushWalkOnSpot(ClosedLoop& loop, BalanceMode mode, const PushWalkOptions& o,
                               LoopResult* out = nullptr);

// ------------------------------------------------------------------ the push envelope

/// What the robot does before and after an envelope push.
struct EnvelopeCondition {
  std::string name = "spot";  ///< "spot" | "walk_V" (V as %g): the key in envelope.json
  double vx = 0.0;            ///< m/s; 0: walk on the spot, else the Velocity request (vx, 0, 0) from t = 0
  double earliest = 2.5;      ///< s, the triggering exchange is the first at or after this
};
inline constexpr double kSpotConditionEarliest = 2.5;  ///< s, as the paper's push (2.5 s)
inline constexpr double kWalkConditionEarliest = 4.0;  ///< s, walking steadily by then (see above)
/// "spot" or "walk_V" with V in (0, 0.5] m/s → the condition; throws std::invalid_argument naming --conditions.
EnvelopeCondition parseEnvelopeCondition(const std::string& name);
/// spot, walk_0.2.
std::vector<EnvelopeCondition> defaultEnvelopeConditions();

/// | name       | unit | default                  | meaning                                        |
/// |------------|------|--------------------------|------------------------------------------------|
/// | phases     | s    | 0, 0.05, 0.10, 0.15, 0.20 | push start after the support exchange         |
/// | resolution | N·s  | 0.05                     | bisection stops when hi − lo ≤ resolution      |
/// | max_impulse| N·s  | 8                        | search ceiling                                 |
/// | conditions |      | spot, walk_0.2           | walking conditions (their own `earliest`)      |
/// | directions |      | support, swing, forward, backward | push directions (not left)            |
/// | modes      |      | kBalanceModes            | configurations                                 |
/// | survive    | s    | 3.0                      | no fall within this after the push start       |
/// | threads    | –    | 0                        | worker threads (0: std::thread::hardware_concurrency) |
/// | progress   | bool | true                     | progress bar on stderr                         |
struct EnvelopeOptions {
  std::vector<double> phases{0.0, 0.05, 0.10, 0.15, 0.20};
  double resolution = 0.05;
  double max_impulse = 8.0;
  std::vector<EnvelopeCondition> conditions = defaultEnvelopeConditions();
  std::vector<LoopPush::Direction> directions{LoopPush::Direction::Support, LoopPush::Direction::Swing,
                                              LoopPush::Direction::Forward, LoopPush::Direction::Backward};
  double survive = 3.0;
  int threads = 0;
  bool progress = true;
  bool include_fixed = true;
  std::vector<BalanceMode> modes{kBalanceModes.begin(), kBalanceModes.end()};
  WalkingEngine::Parameters engine;
};

struct EnvelopeCell {
  std::string condition;      ///< spot | walk_V; empty for the fixed pose (the same under every condition)
  std::string configuration;  ///< fixed | open | avc | timing | both | full
  std::string direction;      ///< support | swing | forward | backward
  double phase_s = 0.0;
  double max_impulse_ns = 0.0;  ///< largest impulse survived (lower bisection bound)
  double fall_impulse_ns = 0.0; ///< smallest impulse that fell (upper bound; max_impulse if none)
  /// The walk fell before the push (then the cell is one run; both impulses 0): the configuration does not
  /// walk this condition. JSON null, "fell" in the table, left out of the means.
  bool fell_unpushed = false;
  int runs = 0;
};

struct Envelope {
  std::vector<EnvelopeCell> cells;
  double wall_seconds = 0.0;
  int runs = 0;
  /// Mean of max_impulse_ns over the cells of one configuration (and direction, and condition, if not empty;
  /// the fixed pose's cells, of no condition, count under every condition; fell_unpushed cells do not); NaN
  /// if no cell counts.
  double mean(const std::string& configuration, const std::string& direction = "",
              const std::string& condition = "") const;
  /// The conditions of the cells, in their order (the fixed pose's none left out).
  std::vector<std::string> conditions() const;
};

/// One cell of the envelope.
struct EnvelopeTask {
  EnvelopeCondition condition;  ///< ignored (name empty) for the fixed pose
  std::string configuration;    ///< fixed | open | avc | timing | both | full
  LoopPush::Direction direction;
  double phase;
};
/// The cells in their fixed order: for each condition of o.conditions, for each direction of o.directions,
/// the fixed pose (if included; under the first condition only: it does not depend on it), then each
/// configuration of o.modes with each phase of o.phases. Throws std::invalid_argument on a bad resolution /
/// max_impulse, no or repeated conditions, directions, configurations or phases, or the direction left.
std::vector<EnvelopeTask> envelopeTasks(const EnvelopeOptions& o);
/// The bisection of one cell on `loop`; `tick` after each simulated push.
EnvelopeCell envelopeCell(ClosedLoop& loop, const EnvelopeTask& t, const EnvelopeOptions& o,
                          const std::function<void()>& tick);
/// The most pushes one cell's bisection takes (scales the progress bar).
int envelopeCellSteps(const EnvelopeOptions& o);

/// Does the robot survive the push of cell `t` with `impulse` N·s? (one run; exposed for tests and tools)
/// `fell_unpushed` (if given): it fell before the push was applied.
bool survivesPush(ClosedLoop& loop, const EnvelopeTask& t, double impulse, const EnvelopeOptions& o,
                  bool* fell_unpushed = nullptr);
/// Every cell on the sweep's thread pool (o.threads, o.progress), in envelopeTasks order.
Envelope pushEnvelope(const SimParameters& sim, const EnvelopeOptions& o);

// ------------------------------------------------------------------ output

/// metrics.json fragments with the keys (an object without the surrounding scenario keys).
std::string toJson(const TiltReleaseMetrics& m);
std::string toJson(const PushWalkMetrics& m);
/// envelope.json: {condition: {configuration: {direction: {phase_s: max_impulse_ns}}}}, the conditions,
/// configurations and directions in the cells' order; the fixed pose under every condition as
/// "fixed": {direction: {"0.00": max_impulse_ns}}; null: fell before the push (EnvelopeCell::fell_unpushed).
std::string envelopeJson(const Envelope& e);
/// Per condition: a Markdown table (rows: configuration × direction, columns: phases, mean); the ratios
/// mean / the fixed pose's mean in the same direction (rows: configuration, columns: directions, all); the
/// both / open and full / open ratios of the means (all directions, then each).
std::string envelopeMarkdown(const Envelope& e);
/// mean(numerator) / mean(open) under `condition` over all directions; NaN without open (or open 0).
double envelopeRatio(const Envelope& e, const std::string& numerator, const std::string& condition,
                     const std::string& direction = "");
}  // namespace naowalk::sim
