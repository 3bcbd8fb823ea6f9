// Sweeps beyond one machine (issue 12, item 6; src/sim/sweep.hpp): --shard K/N parsing and split, shard files
// and merge on a sweep that simulates nothing (fast, also under the sanitizers), the model-variants file.
// The end-to-end check with real sweeps through naowalk-sim (3 shards + merge == unsharded, byte for byte)
// is test/sim/sweep-shards.sh (CTest sim_sweep_shards).
#include "check.hpp"

#include "../../src/sim/experiment_sweeps.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

using namespace naowalk;
using namespace naowalk::sim;
namespace fs = std::filesystem;

namespace {

/// Seven runs; run i yields value i / 10 (not exact in binary: must survive the shard file bit for bit) and
/// every third run writes a file, as traces are written.
class CountingSweep final : public Sweep {
 public:
  explicit CountingSweep(std::string name = "counting", std::string param = "1") : name_(std::move(name)), param_(std::move(param)) {}
  std::string name() const override { return name_; }
  Fields parameters() const override { return {{"param", param_}}; }
  std::vector<std::string> runs() const override {
    std::vector<std::string> r;
    for (int i = 0; i < 7; ++i) r.push_back("run " + std::to_string(i));
    return r;
  }
  const SimParameters& sim() const override { return sim_; }
  SweepResult run(std::size_t i, SweepWorker& w, const fs::path& dir) const override {
    SweepResult r;
    r.set("value", static_cast<double>(i) / 10.0);
    r.set("text", "quote \" backslash \\ tab \t end");
    if (i % 3 == 0) {
      const std::string f = "file_" + std::to_string(i) + ".txt";
      std::ofstream(dir / f) << "file of run " << i << "\n";
      r.addFile(f);
    }
    w.tick();
    return r;
  }

 private:
  std::string name_, param_;
  SimParameters sim_;
};

void countingReport(const std::vector<SweepResult>& results, const Fields& params, const fs::path& out, bool) {
  std::ostringstream s;
  s << "param " << params.at(0).second << "\n";
  double sum = 0.0;
  for (const SweepResult& r : results) {
    s << r.text("value") << " " << r.text("text") << "\n";
    sum += r.number("value");
  }
  s << exactNumber(sum) << "\n";
  writeTextFile(out / "report.txt", s.str());
}

SweepReport lookup(const std::string& name) {
  return name == "counting" || name == "other" ? SweepReport(countingReport) : SweepReport();
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

const fs::path& scratchRoot() {
  static const fs::path root = fs::temp_directory_path() / ("naowalk-sweep-shards-" + std::to_string(::getpid()));
  return root;
}
struct RemoveScratch {  // a copy of the path: the static above may be gone when this runs
  fs::path root = scratchRoot();
  ~RemoveScratch() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
} remove_scratch;

fs::path scratch(const std::string& name) {
  const fs::path p = scratchRoot() / name;
  fs::remove_all(p);
  return p;
}

fs::path runShard(const Sweep& s, int k, int n, const std::string& dir) {
  SweepRunOptions o;
  o.sharded = true;
  o.shard = {k, n};
  o.threads = 2;
  o.progress = false;
  const fs::path out = scratch(dir);
  runSweepTo(s, countingReport, o, out);
  return out;
}

}  // namespace

TEST_CASE(shard_parsing) {
  const Shard s = parseShard("2/3");
  CHECK_EQ(s.index, 2);
  CHECK_EQ(s.count, 3);
  CHECK_EQ(parseShard("1/1").count, 1);
  CHECK_THROWS_WITH(parseShard("0/3"), std::invalid_argument, "--shard '0/3': K must be in 1 … N = 3");
  CHECK_THROWS_WITH(parseShard("4/3"), std::invalid_argument, "--shard '4/3': K must be in 1 … N = 3");
  CHECK_THROWS_WITH(parseShard("a/b"), std::invalid_argument, "--shard 'a/b': expected K/N, two whole numbers");
  CHECK_THROWS_WITH(parseShard("3"), std::invalid_argument, "--shard '3': expected K/N");
  CHECK_THROWS_WITH(parseShard("1/0"), std::invalid_argument, "the shard count N must be in 1");
  CHECK_THROWS_WITH(parseShard("-1/3"), std::invalid_argument, "expected K/N");
  CHECK_THROWS_WITH(parseShard("1/3x"), std::invalid_argument, "expected K/N");
  CHECK_THROWS_WITH(parseShard(""), std::invalid_argument, "expected K/N");
  CHECK_THROWS_WITH(parseShard("1/999999999"), std::invalid_argument, "the shard count N must be in 1");
}

TEST_CASE(the_split_is_round_robin) {
  // Run i (from 0) belongs to shard (i mod N) + 1: with 3 shards 0 3 6 | 1 4 | 2 5.
  for (std::size_t i = 0; i < 7; ++i)
    for (int k = 1; k <= 3; ++k) CHECK_EQ(Shard({k, 3}).contains(i), static_cast<int>(i % 3) == k - 1);
  const CountingSweep sweep;
  const auto part = runSweep(sweep, {2, 3}, 2, false, scratch("split"));
  CHECK_EQ(part.size(), std::size_t{2});
  if (part.size() == 2) {
    CHECK_EQ(part[0].first, std::size_t{1});
    CHECK_EQ(part[1].first, std::size_t{4});
  }
}

TEST_CASE(three_shards_merge_to_the_unsharded_bytes) {
  const CountingSweep sweep;
  SweepRunOptions whole;
  whole.progress = false;
  const fs::path one = scratch("whole");
  runSweepTo(sweep, countingReport, whole, one);
  const std::vector<fs::path> shards{runShard(sweep, 1, 3, "s1"), runShard(sweep, 2, 3, "s2"), runShard(sweep, 3, 3, "s3")};
  CHECK(!fs::exists(shards[0] / "report.txt"));  // a shard writes no outputs, only its part
  const fs::path merged = scratch("merged");
  mergeShards({shards[2], shards[0], shards[1]}, merged, false, lookup);  // any order
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(one)) {
    ++files;
    CHECK_EQ(slurp(merged / e.path().filename()), slurp(e.path()));
  }
  CHECK_EQ(files, std::size_t{4});  // report.txt and the files of runs 0, 3, 6
  CHECK_EQ(std::distance(fs::directory_iterator(merged), fs::directory_iterator()), 4);
  // 1/1 is a shard too: its merge is the unsharded run.
  const fs::path single = scratch("single-merged");
  mergeShards({runShard(sweep, 1, 1, "s11")}, single, false, lookup);
  CHECK_EQ(slurp(single / "report.txt"), slurp(one / "report.txt"));
}

TEST_CASE(merge_refuses_what_does_not_belong_together) {
  const CountingSweep sweep;
  const fs::path a = runShard(sweep, 1, 3, "r1"), b = runShard(sweep, 2, 3, "r2"), c = runShard(sweep, 3, 3, "r3");
  const fs::path out = scratch("refused");
  CHECK_THROWS_WITH(mergeShards({a, b}, out, false, lookup), std::runtime_error, "missing shard(s) 3/3 of counting");
  CHECK_THROWS_WITH(mergeShards({a, b, c, b}, out, false, lookup), std::runtime_error, "shard 2/3 given twice");
  const fs::path other_param = runShard(CountingSweep("counting", "2"), 3, 3, "p3");
  CHECK_THROWS_WITH(mergeShards({a, b, other_param}, out, false, lookup), std::runtime_error,
                    "different parameters: param = 1 in");
  const fs::path other_sweep = runShard(CountingSweep("other"), 3, 3, "o3");
  CHECK_THROWS_WITH(mergeShards({a, b, other_sweep}, out, false, lookup), std::runtime_error,
                    "shards of different sweeps");
  const fs::path four = runShard(sweep, 3, 4, "f3");
  CHECK_THROWS_WITH(mergeShards({a, b, four}, out, false, lookup), std::runtime_error, "different shard counts");
  CHECK_THROWS_WITH(mergeShards({a, b, scratch("nothing")}, out, false, lookup), std::runtime_error,
                    "not a shard output");
  CHECK_THROWS_WITH(mergeShards({a, b, c}, a, false, lookup), std::runtime_error, "is one of the shard directories");
  fs::remove(a / "file_3.txt");  // a run's file lost on the way
  CHECK_THROWS_WITH(mergeShards({a, b, c}, out, false, lookup), std::runtime_error, "file_3.txt is missing");
  CHECK(!fs::exists(out / "report.txt"));
}

TEST_CASE(model_variants_file) {
  const fs::path dir = scratch("variants");
  fs::create_directories(dir);
  auto file = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  };
  const std::vector<ModelVariant> v =
      loadModelVariants(file("ok.ini", "; comment\n[default]\n\n[leg kp 40]\nservo_hip_roll.kp = 40\n"
                                       "servo_knee_pitch.kp = 40\n[delay 5 cycles]\ntiming.delay_cycles=5\n"));
  CHECK_EQ(v.size(), std::size_t{3});  // the empty section (the unchanged model) is a variant
  if (v.size() == 3) {
    CHECK_EQ(v[0].name, std::string("default"));
    CHECK(v[0].overrides.empty());
    CHECK_EQ(v[1].overrides.size(), std::size_t{2});
    CHECK_EQ(v[2].overrides[0].second, std::string("5"));
    const std::string base = defaultParametersPath();
    CHECK_EQ(variantParameters(base, v[1], 7).knee_pitch.kp, 40.0);
    CHECK_EQ(variantParameters(base, v[1], 7).seed, std::uint64_t{7});
    CHECK_EQ(variantParameters(base, v[2], 1).delay_cycles, 5);
    CHECK_EQ(variantParameters(base, v[0], 1).knee_pitch.kp, 80.0);
  }
  CHECK_THROWS_WITH(loadModelVariants(file("dup.ini", "[a]\n[a]\n")), std::invalid_argument, "dup.ini:2: variant [a] defined twice");
  CHECK_THROWS_WITH(loadModelVariants(file("out.ini", "contact.dampratio = 1\n")), std::invalid_argument, "outside a [variant]");
  CHECK_THROWS_WITH(loadModelVariants(file("key.ini", "[a]\nx = 1\nx = 2\n")), std::invalid_argument, "x given twice");
  CHECK_THROWS_WITH(loadModelVariants(file("none.ini", "; nothing\n")), std::invalid_argument, "no [variant] section");
  CHECK_THROWS_WITH(loadModelVariants((dir / "absent.ini").string()), std::invalid_argument, "cannot read");
  const ModelVariant typo{"typo", {{"servo_hip_roll.kq", "40"}}};
  CHECK_THROWS_WITH(variantParameters(defaultParametersPath(), typo, 1), std::invalid_argument,
                    "model variant [typo]: SimParameters: unknown parameter \"servo_hip_roll.kq\"");
  const ModelVariant bad{"bad", {{"timing.delay_cycles", "0"}}};
  CHECK_THROWS_WITH(variantParameters(defaultParametersPath(), bad, 1), std::invalid_argument,
                    "model variant [bad]: SimParameters: timing.delay_cycles");
  const ModelVariant flat{"flat", {{"contact", "1"}}};
  CHECK_THROWS_WITH(variantParameters(defaultParametersPath(), flat, 1), std::invalid_argument, "is not section.key");
}

TEST_CASE(impulse_scan) {
  const std::vector<double> j = parseImpulseScan("2.0:0.1:4.0").impulses();
  CHECK_EQ(j.size(), std::size_t{21});
  if (j.size() == 21) {
    CHECK_EQ(j[3], 2.3);  // the double of "2.3", as the shell script's seq 2.0 0.1 4.0 passed it
    CHECK_EQ(j[20], 4.0);
  }
  CHECK_EQ(parseImpulseScan("3:1:3").impulses().size(), std::size_t{1});
  CHECK_THROWS_WITH(parseImpulseScan("4:0.1:2"), std::invalid_argument, "--scan-impulses '4:0.1:2'");
  CHECK_THROWS_WITH(parseImpulseScan("2:0:4"), std::invalid_argument, "STEP > 0");
  CHECK_THROWS_WITH(parseImpulseScan("2:0.1"), std::invalid_argument, "FROM:STEP:TO");
  CHECK_THROWS_WITH(parseImpulseScan("2:0.1:4x"), std::invalid_argument, "FROM:STEP:TO");
}

NAOWALK_TEST_MAIN()
