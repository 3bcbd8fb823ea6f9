// naowalk-sim's in-process experiments (experiments.hpp, model_sensitivity.hpp) as sweeps (sweep.hpp):
// every one is a list of independent runs, run on the thread pool, or a part of it with --shard K/N, and
// merged with --merge. The run lists, in their fixed order (run i goes to shard (i mod N) + 1):
//
// | sweep             | one run                                              | run list (order)                         |
// |-------------------|------------------------------------------------------|------------------------------------------|
// | tilt-release      | one configuration: the release (trace) and, unless --no-tilt-search, the bisection of the largest recoverable tilt | open, avc (or the --balance one) |
// | push-walk-on-spot | one configuration: the push while walking (trace)     | open, avc, timing, both (or --balance)   |
// | push-sweep        | one envelope cell: the impulse bisection              | each condition (spot, walk_0.2 or --conditions), in each each direction (support, swing, forward, backward or --directions): the fixed pose (under the first condition only), then each configuration (open, avc, timing, both, full or --balance) with each phase (--phases) |
// | model-sensitivity | one model variant: tilt-release open and avc, the impulse scan of open, avc, both, and avc and both at open's falling impulse | the variants in the order of the variants file |
// | speed-sweep       | one cell: the bisection of the largest speed walked (speed_sweep.hpp) | each configuration (every BalanceMode or --balance), in each the directions (forward, backward, left, right, turn_left, turn_right or --directions) |
//
// Hence for N shards: push-sweep's 204 default cells (4 fixed + 2 conditions × 4 directions × 5 configurations
// × 5 phases) go 68 to each of 3 shards; tilt-release has 2 runs, so
// shards beyond the second are empty (valid, merged like the others).
#pragma once

#include "experiments.hpp"
#include "model_sensitivity.hpp"
#include "speed_sweep.hpp"
#include "sweep.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace naowalk::sim {

/// What `naowalk-sim --scenario tilt-release | push-walk-on-spot | push-sweep | model-sensitivity | speed-sweep`
/// runs in process (no socket).
/// | name          | unit | default | meaning                                                                |
/// |---------------|------|---------|------------------------------------------------------------------------|
/// | out_dir       |      | –       | output directory (created)                                            |
/// | balance       |      | all     | one configuration (has_balance), else every one the experiment compares |
/// | tilt          | rad  | 0.1     | tilt-release, model-sensitivity: initial tilt (≤ 0: default)           |
/// | impulse       | N·s  | 3.0     | push-walk-on-spot: push impulse (NaN: default)                         |
/// | seconds       | s    | default | run length of tilt-release and push-walk-on-spot (≤ 0: the default)     |
/// | phases        | s    | default | push-sweep: push phases (empty: EnvelopeOptions' five)                  |
/// | resolution    | N·s  | 0.05    | push-sweep: bisection resolution (≤ 0: default); speed-sweep: m/s, 0.01 |
/// | resolution_angular | rad/s | 0.05 | speed-sweep: bisection resolution of the turns (≤ 0: default)        |
/// | survive       | s    | 3       | push-sweep: survived = no fall within this after the push (≤ 0: default), (0, 10]; speed-sweep: the hold time, 30 |
/// | directions    |      | all     | speed-sweep: the walking directions (empty: all six)                   |
/// | push_directions |    | all     | push-sweep: the push directions (--directions; empty: support, swing, forward, backward) |
/// | conditions    |      | all     | push-sweep: the walking conditions, "spot" | "walk_V" (empty: spot, walk_0.2) |
/// | variants_path |      | –       | model-sensitivity: the variants file (model_sensitivity.hpp)           |
/// | scan          | N·s  | 2:0.1:4 | model-sensitivity: the impulse scan                                    |
/// | threads       | –    | 0       | worker threads of the sweep's pool (0: all cores)                      |
/// | sharded/shard |      | no      | run only shard K/N of the run list and write the shard files           |
/// | figures       | bool | true    | draw the PNGs with gnuplot when it is installed                         |
/// | sim_parameters_path | | –      | the file `sim` was read from (its keys go into the shard manifest)      |
struct ExperimentCliOptions {
  std::string out_dir = ".";
  bool has_balance = false;
  BalanceMode balance = BalanceMode::Open;
  double tilt = 0.0;
  double impulse = 3.0;
  double seconds = 0.0;
  std::vector<double> phases;
  double resolution = 0.0;
  double resolution_angular = 0.0;
  double survive = 0.0;
  std::vector<WalkDirection> directions;
  std::vector<LoopPush::Direction> push_directions;
  std::vector<std::string> conditions;
  std::string variants_path;
  ImpulseScan scan;
  int threads = 0;
  bool sharded = false;
  Shard shard;
  bool progress = true;
  bool figures = true;
  bool tilt_search = true;  ///< tilt-release: also bisect the largest recoverable tilt per configuration
  std::string sim_parameters_path;
  SimParameters sim;
  WalkingEngine::Parameters engine;
};

/// Is `name` one of the in-process experiments above?
bool isExperiment(const std::string& name);
/// Run it (or its shard): tilt-release and push-walk-on-spot write metrics.json (the keys at the top
/// level for the configuration with the controller — avc / both — or the one given, every configuration
/// under "configurations"), trace_<configuration>.csv and the figures; push-sweep metrics.json,
/// envelope.json, envelope.md, envelope.csv, envelope.png; model-sensitivity metrics.json and
/// model-sensitivity.md; speed-sweep speeds.json, speeds_detail.json, speeds.md, speeds.csv, speeds.png and
/// metrics.json. Prints a summary on stdout. Returns 0. Throws on bad options or I/O errors.
int runExperimentCli(const std::string& name, const ExperimentCliOptions& o);
/// The report that writes an experiment's outputs from its runs' results (empty if `name` is none).
SweepReport experimentReport(const std::string& name);

}  // namespace naowalk::sim
