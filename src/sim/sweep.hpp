// naowalk::sim sweeps (issue 12, item 6): a sweep is a list of independent runs. On one machine a thread pool
// works through the list (one ClosedLoop per worker thread, a progress bar on stderr); across machines
// `--shard K/N` runs a deterministic part of the list and `--merge` puts the parts together into exactly
// what one unsharded run writes.
//
// Why the outputs are made from the results alone (SweepReport): an unsharded run and a merge of shards then
// go through the same function with the same results, so they cannot write different bytes. A run's result
// is text (numbers as %.17g, which reads back to the same double), so a shard file loses nothing.
//
// A new sweep (e.g. the speed sweep) implements Sweep — its name, the parameters its results depend on, its
// run list, one run — and a SweepReport; sharding, the pool, the manifests and the merge come with it.
//
// Shard output (`--shard K/N --out DIR`): DIR/shard-manifest.json (format, sweep, shard "K/N", runs in the
// whole sweep, the FNV-1a 64 hashes of the run list and of the parameters, the parameters themselves, the
// split rule and this shard's runs by index and key), DIR/shard-results.json (each run's index, key, result
// fields and files) and the files the runs wrote (e.g. traces). The sweep's own outputs (metrics.json, …)
// appear only in the unsharded run and in the merge.
#pragma once

#include "closed_loop.hpp"

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace naowalk::sim {

/// Named text values in a fixed order: a sweep's parameters, a run's result fields.
using Fields = std::vector<std::pair<std::string, std::string>>;

inline constexpr int kMaxShards = 100000;

/// `--shard K/N`: this process runs the runs i (from 0, in the sweep's run-list order) with i mod N = K − 1.
/// Round robin rather than blocks of the list: neighbouring runs are alike (the same configuration, the
/// next phase), so each shard gets a similar mix of cheap and expensive runs and they finish together.
struct Shard {
  int index = 1;  ///< K, 1 … count
  int count = 1;  ///< N, 1 … kMaxShards

  bool contains(std::size_t run) const { return static_cast<int>(run % static_cast<std::size_t>(count)) == index - 1; }
  std::string text() const { return std::to_string(index) + "/" + std::to_string(count); }
};

/// Parse "K/N" (decimal integers, 1 ≤ K ≤ N ≤ kMaxShards); throws std::invalid_argument saying what is
/// wrong with `text` (the message starts with "--shard '<text>':").
Shard parseShard(const std::string& text);

/// %.17g: the shortest form guaranteed to read back (strtod) as the same double.
std::string exactNumber(double v);
/// `s` as a JSON string literal (quotes, backslashes and control characters escaped).
std::string jsonQuote(const std::string& s);
/// FNV-1a, 64 bit, as 16 hex digits: a stable hash of the run list and the parameters (not a security measure).
std::string fnv1a64(const std::string& text);

/// The outcome of one run: named text fields and the files the run wrote into its directory.
class SweepResult {
 public:
  void set(const std::string& name, const std::string& text);
  void set(const std::string& name, double value);  ///< exactNumber(value)
  /// Throws std::runtime_error naming the field when the result has none of that name.
  const std::string& text(const std::string& name) const;
  double number(const std::string& name) const;
  /// A file name relative to the run's directory (no folders); merge copies it from the shard's output.
  void addFile(const std::string& name);
  const Fields& fields() const { return fields_; }
  const std::vector<std::string>& files() const { return files_; }

 private:
  Fields fields_;
  std::vector<std::string> files_;
};

/// What one worker thread hands its runs: a closed loop built on first use and kept for the thread's later
/// runs (building the model is the expensive part), and the progress tick.
class SweepWorker {
 public:
  SweepWorker(const SimParameters& sim, std::function<void()> tick) : sim_(sim), tick_(std::move(tick)) {}
  ClosedLoop& loop();
  /// One progress step (e.g. one simulation) done.
  void tick() { tick_(); }

 private:
  const SimParameters& sim_;
  std::function<void()> tick_;
  std::unique_ptr<ClosedLoop> loop_;
};

class Sweep {
 public:
  virtual ~Sweep() = default;
  /// The scenario name (push-sweep, …); merge finds the SweepReport by it.
  virtual std::string name() const = 0;
  /// Everything the results depend on besides the run list (options, engine and simulator parameters):
  /// shards to be merged must agree on every one.
  virtual Fields parameters() const = 0;
  /// The run list in its fixed order: one key per run, naming what it does (its hash ties the shards together).
  virtual std::vector<std::string> runs() const = 0;
  /// Progress steps run i takes (an estimate; it only scales the bar).
  virtual int steps(std::size_t) const { return 1; }
  /// The simulator parameters of the workers' loops.
  virtual const SimParameters& sim() const = 0;
  /// Run i, writing any files into `dir`. Called concurrently from the pool's threads.
  virtual SweepResult run(std::size_t i, SweepWorker& worker, const std::filesystem::path& dir) const = 0;
};

/// A sweep's outputs from all its results, in run-list order, and its parameters (the same for an unsharded
/// run and a merge).
using SweepReport = std::function<void(const std::vector<SweepResult>& results, const Fields& parameters,
                                       const std::filesystem::path& out, bool figures)>;

/// Run the runs of `shard` on `threads` threads (0: all cores), files into `dir`; returns their indices and
/// results in run-list order. An exception of a run stops the pool and is rethrown here.
std::vector<std::pair<std::size_t, SweepResult>> runSweep(const Sweep& sweep, const Shard& shard, int threads,
                                                        bool progress, const std::filesystem::path& dir);

/// | name     | default | meaning                                                                  |
/// |----------|---------|--------------------------------------------------------------------------|
/// | sharded  | false   | --shard given: write the shard files instead of the sweep's outputs      |
/// | shard    | 1/1     | which part of the run list                                               |
/// | threads  | 0       | worker threads (0: all cores)                                            |
/// | progress | true    | progress bar on stderr                                                   |
/// | figures  | true    | let the report draw its figures                                          |
struct SweepRunOptions {
  bool sharded = false;
  Shard shard;
  int threads = 0;
  bool progress = true;
  bool figures = true;
};

/// Run `sweep` into `out` (created): the outputs `report` writes, or with o.sharded the shard files.
void runSweepTo(const Sweep& sweep, const SweepReport& report, const SweepRunOptions& o,
                const std::filesystem::path& out);

/// `naowalk-sim --merge DIR... --out OUT`: read the shard outputs, refuse (std::runtime_error, saying which
/// directories and why) shards of different sweeps, parameters, shard counts or run lists, a missing or
/// duplicated shard, or results that do not match the manifests; then copy the runs' files into `out` and
/// write what the unsharded run writes with the report `reportFor(sweep name)` gives.
void mergeShards(const std::vector<std::filesystem::path>& dirs, const std::filesystem::path& out, bool figures,
                 const std::function<SweepReport(const std::string&)>& reportFor);

/// Write `text` to `p`; throws std::runtime_error naming the file when that fails.
void writeTextFile(const std::filesystem::path& p, const std::string& text);
/// A sweep's figure: gnuplot on the inline `script` (written to dir/name.gp, so there is no file to find at run
/// time), after a preamble that sets a 900×520 pngcairo terminal writing dir/name.png, comma-separated data, column
/// heads as titles and a grid (a script may set its own terminal and output after it). False if gnuplot is missing
/// or fails.
bool runGnuplot(const std::filesystem::path& dir, const std::string& name, const std::string& script);

/// The engine parameters by their dotted names ("engine.<name>", exactNumber) for Sweep::parameters.
Fields describeEngine(const WalkingEngine::Parameters& p);
/// A simulator parameter file as "sim.<section>.<key>" = its text (comments and layout left out), and the
/// effective noise seed as "sim.seed": shards that read different files or seeds do not merge.
Fields describeSimFile(const std::string& path, std::uint64_t seed);

}  // namespace naowalk::sim
