// naowalk::sim model sensitivity (`naowalk-sim --scenario model-sensitivity`): how much do the issue-6 results
// depend on the simulated robot's servo, contact and delay model? A sweep (sweep.hpp) with one run per model
// variant; the variants are data, so redefining them is editing a file, not code.
//
// The variants file (default tools/experiments/model-variants.ini, `--variants FILE`) is INI: one section per
// variant, its name the section name, its keys the simulator parameters it changes, by their keys in
// src/sim/sim_parameters.ini (`section.key = value`); an empty section is the unchanged model. Every other
// parameter comes from the simulator parameter file (`--sim-parameters`, default the documented one).
//
//   [knee and ankle kp 40]
//   servo_knee_pitch.kp = 40
//   servo_ankle_pitch.kp = 40
//
// Variant names are unique (a duplicate section is an error), every override must name a known key with a
// valid value (checked for all variants before anything runs), the order of the sections is the run order.
//
// One run per variant, on a closed loop built with the variant's parameters:
//   * tilt-release (open, avc) from `tilt` rad, without the tilt bisection: first-rebound reduction / settle
//     time / oscillations;
//   * push-walk-on-spot (push at 2.5 s toward +y) for open, avc and both at the impulses of the scan in
//     order until the first fall: the smallest impulse that topples each;
//   * avc and both at open loop's falling impulse: their pace recovery (or fall).
// Outputs: model-sensitivity.md (one table row per variant) and metrics.json (the same data per variant).
#pragma once

#include "sweep.hpp"

#include <string>
#include <vector>

namespace naowalk::sim {

/// The impulse scan: from, from + step, … ≤ to [N·s] (`--scan-impulses FROM:STEP:TO`).
struct ImpulseScan {
  double from = 2.0;
  double step = 0.1;
  double to = 4.0;
  /// The impulses, each rounded to 1e-9 N·s so that 2.0 + 3 × 0.1 is the double of "2.3".
  std::vector<double> impulses() const;
};
/// Parse FROM:STEP:TO (0 < FROM ≤ TO, STEP > 0, at most 1000 impulses); throws std::invalid_argument.
ImpulseScan parseImpulseScan(const std::string& text);

struct ModelVariant {
  std::string name;
  Fields overrides;  ///< "section.key" → value text, in file order
};

/// Read a variants file; throws std::invalid_argument naming the file (and the line for INI syntax errors).
std::vector<ModelVariant> loadModelVariants(const std::string& path);
/// The parameters of `base_path` with the variant's overrides, noise seed `seed`, validated; throws
/// std::invalid_argument naming the variant and the key.
SimParameters variantParameters(const std::string& base_path, const ModelVariant& v, std::uint64_t seed);

/// | name                | unit | default   | meaning                                                 |
/// |---------------------|------|-----------|---------------------------------------------------------|
/// | variants_path       |      | –         | the variants file                                       |
/// | sim_parameters_path |      | –         | the simulator parameters the variants change            |
/// | seed                | –    | 1         | sensor-noise seed of every variant                      |
/// | tilt                | rad  | 0.1       | tilt-release's initial tilt                             |
/// | tilt_seconds        | s    | 4         | tilt-release's run length (≤ 0: TiltReleaseOptions')    |
/// | push_seconds        | s    | 7         | push-walk-on-spot's run length (≤ 0: PushWalkOptions')  |
/// | scan                | N·s  | 2:0.1:4   | the impulses tried, in order, until the first fall      |
/// | engine              |      | paper     | WalkingEngine parameters                                |
struct ModelSensitivityOptions {
  std::string variants_path;
  std::string sim_parameters_path;
  std::uint64_t seed = 1;
  double tilt = 0.1;
  double tilt_seconds = 0.0;
  double push_seconds = 0.0;
  ImpulseScan scan;
  WalkingEngine::Parameters engine;
};

class ModelSensitivitySweep final : public Sweep {
 public:
  /// Loads and checks every variant; `common` are the engine and simulator parameters for the manifest.
  ModelSensitivitySweep(ModelSensitivityOptions o, Fields common);

  std::string name() const override { return "model-sensitivity"; }
  Fields parameters() const override;
  /// "name | key=value key=value" per variant.
  std::vector<std::string> runs() const override;
  int steps(std::size_t) const override;
  const SimParameters& sim() const override { return base_; }
  SweepResult run(std::size_t i, SweepWorker& worker, const std::filesystem::path& dir) const override;

 private:
  ModelSensitivityOptions o_;
  Fields common_;
  std::vector<ModelVariant> variants_;
  std::vector<SimParameters> sims_;
  SimParameters base_;
};

/// model-sensitivity.md and metrics.json from the variants' results (SweepReport).
void modelSensitivityReport(const std::vector<SweepResult>& results, const Fields& parameters,
                            const std::filesystem::path& out, bool figures);

}  // namespace naowalk::sim
