// naowalk::sim sweeps: the thread pool, sharding, the shard files and the merge (sweep.hpp).
#include "sweep.hpp"

#include "property_tree_json.hpp"

#include <boost/property_tree/ini_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace naowalk::sim {
namespace fs = std::filesystem;
using boost::property_tree::ptree;

namespace {

constexpr const char* kManifest = "shard-manifest.json";
constexpr const char* kResults = "shard-results.json";
constexpr int kFormat = 1;  // raise when the shard files change shape; merge refuses other formats
constexpr const char* kSplitRule = "run i (from 0, in run-list order) belongs to shard (i mod N) + 1";

}  // namespace

std::string jsonQuote(const std::string& s) {
  std::string o = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned char>(c));
      o += buf;
    } else {
      o += c;
    }
  }
  return o + "\"";
}

namespace {

std::string jsonObject(const Fields& f, const std::string& indent) {
  std::string o = "{";
  for (std::size_t i = 0; i < f.size(); ++i)
    o += (i ? ",\n" : "\n") + indent + "  " + jsonQuote(f[i].first) + ": " + jsonQuote(f[i].second);
  return o + (f.empty() ? "}" : "\n" + indent + "}");
}

std::string runListText(const std::vector<std::string>& keys) {
  std::string t;
  for (const std::string& k : keys) t += k + "\n";
  return t;
}

std::string parametersText(const Fields& p) {
  std::string t;
  for (const auto& [k, v] : p) t += k + "=" + v + "\n";
  return t;
}

/// One progress bar for the pool: steps done of the expected total, elapsed wall time.
class ProgressBar {
 public:
  ProgressBar(std::string label, int expected, bool on)
      : label_(std::move(label)), expected_(std::max(1, expected)), on_(on), t0_(std::chrono::steady_clock::now()) {}
  void tick() {
    const int done = ++done_;
    if (!on_) return;
    const double f = std::min(1.0, static_cast<double>(done) / expected_);
    const int width = 40, bar = static_cast<int>(f * width);
    std::lock_guard<std::mutex> lock(print_);
    std::fprintf(stderr, "\r%s [%.*s%*s] %3d%%  %d steps  %.0f s", label_.c_str(), bar,
                 "########################################", width - bar, "", static_cast<int>(100 * f), done,
                 seconds());
    std::fflush(stderr);
  }
  void finish() const {
    if (on_) std::fprintf(stderr, "\n");
  }
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

 private:
  std::string label_;
  int expected_;
  bool on_;
  std::chrono::steady_clock::time_point t0_;
  std::atomic<int> done_{0};
  std::mutex print_;
};

// ------------------------------------------------------------------ reading shard directories

/// One shard directory as read back: its manifest and its results.
struct ShardFiles {
  fs::path dir;
  int format = 0;
  std::string sweep;
  Shard shard;
  std::size_t runs_in_sweep = 0;
  std::string run_list_hash;
  std::string parameters_hash;
  Fields parameters;
  std::vector<std::pair<std::size_t, std::string>> runs;  // index, key (the manifest's list)
  std::vector<std::pair<std::size_t, SweepResult>> results;
};

ptree readJson(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error(p.parent_path().string() + ": not a shard output (no " + p.filename().string() + ")");
  ptree t;
  try {
    boost::property_tree::read_json(in, t);
  } catch (const std::exception& e) {
    throw std::runtime_error(p.string() + ": not readable as JSON: " + e.what());
  }
  return t;
}

std::size_t toIndex(const std::string& s, const fs::path& file) {
  char* end = nullptr;
  const unsigned long long v = std::strtoull(s.c_str(), &end, 10);
  if (s.empty() || *end != '\0') throw std::runtime_error(file.string() + ": run index '" + s + "' is not a number");
  return static_cast<std::size_t>(v);
}

ShardFiles readShard(const fs::path& dir) {
  ShardFiles s;
  s.dir = dir;
  const fs::path mp = dir / kManifest;
  const ptree m = readJson(mp);
  try {
    s.format = m.get<int>("format");
    if (s.format != kFormat)
      throw std::runtime_error("format " + std::to_string(s.format) + ", this naowalk-sim reads format " +
                               std::to_string(kFormat));
    s.sweep = m.get<std::string>("sweep");
    s.shard = parseShard(m.get<std::string>("shard"));
    s.runs_in_sweep = toIndex(m.get<std::string>("runs_in_sweep"), mp);
    s.run_list_hash = m.get<std::string>("run_list_hash");
    s.parameters_hash = m.get<std::string>("parameters_hash");
    for (const auto& [k, v] : m.get_child("parameters")) s.parameters.emplace_back(k, v.data());
    for (const auto& [_, r] : m.get_child("runs"))
      s.runs.emplace_back(toIndex(r.get<std::string>("index"), mp), r.get<std::string>("key"));
  } catch (const boost::property_tree::ptree_error& e) {
    throw std::runtime_error(mp.string() + ": not a shard manifest: " + e.what());
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(mp.string() + ": " + e.what());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(mp.string() + ": " + e.what());
  }
  const fs::path rp = dir / kResults;
  const ptree r = readJson(rp);
  try {
    for (const auto& [_, e] : r.get_child("results")) {
      SweepResult res;
      for (const auto& [k, v] : e.get_child("fields")) res.set(k, v.data());
      for (const auto& [__, f] : e.get_child("files")) res.addFile(f.data());
      s.results.emplace_back(toIndex(e.get<std::string>("index"), rp), std::move(res));
    }
  } catch (const boost::property_tree::ptree_error& e) {
    throw std::runtime_error(rp.string() + ": not a shard result file: " + e.what());
  }
  return s;
}

/// The first parameter in which two shards differ, as "name: a (dir a) vs b (dir b)"; empty if none.
std::string parameterDifference(const ShardFiles& a, const ShardFiles& b) {
  std::map<std::string, std::string> pa(a.parameters.begin(), a.parameters.end());
  std::map<std::string, std::string> pb(b.parameters.begin(), b.parameters.end());
  for (const auto& [k, v] : pa) {
    const auto it = pb.find(k);
    if (it == pb.end()) return k + " is in " + a.dir.string() + " only";
    if (it->second != v) return k + " = " + v + " in " + a.dir.string() + " but " + it->second + " in " + b.dir.string();
  }
  for (const auto& [k, v] : pb)
    if (!pa.count(k)) return k + " is in " + b.dir.string() + " only";
  return "";
}

}  // namespace

// ------------------------------------------------------------------ small types

Shard parseShard(const std::string& text) {
  const std::string what = "--shard '" + text + "': ";
  const std::size_t slash = text.find('/');
  auto integer = [&](const std::string& part, const char* name) {
    if (part.empty() || part.size() > 9 || part.find_first_not_of("0123456789") != std::string::npos)
      throw std::invalid_argument(what + "expected K/N, two whole numbers such as 2/8 (" + name + " is '" + part + "')");
    return std::stoi(part);
  };
  if (slash == std::string::npos) throw std::invalid_argument(what + "expected K/N, two whole numbers such as 2/8");
  Shard s;
  s.index = integer(text.substr(0, slash), "K");
  s.count = integer(text.substr(slash + 1), "N");
  if (s.count < 1 || s.count > kMaxShards)
    throw std::invalid_argument(what + "the shard count N must be in 1 … " + std::to_string(kMaxShards));
  if (s.index < 1 || s.index > s.count)
    throw std::invalid_argument(what + "K must be in 1 … N = " + std::to_string(s.count) + " (shards count from 1)");
  return s;
}

std::string exactNumber(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string fnv1a64(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

void SweepResult::set(const std::string& name, const std::string& text) {
  for (auto& f : fields_)
    if (f.first == name) {
      f.second = text;
      return;
    }
  fields_.emplace_back(name, text);
}

void SweepResult::set(const std::string& name, double value) { set(name, exactNumber(value)); }

const std::string& SweepResult::text(const std::string& name) const {
  for (const auto& f : fields_)
    if (f.first == name) return f.second;
  throw std::runtime_error("sweep result: no field '" + name + "'");
}

double SweepResult::number(const std::string& name) const {
  const std::string& t = text(name);
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || *end != '\0') throw std::runtime_error("sweep result: field '" + name + "' = '" + t + "' is not a number");
  return v;
}

void SweepResult::addFile(const std::string& name) {
  if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..")
    throw std::runtime_error("sweep result: file '" + name + "' must be a plain file name");
  files_.push_back(name);
}

ClosedLoop& SweepWorker::loop() {
  if (!loop_) loop_ = std::make_unique<ClosedLoop>(sim_);
  return *loop_;
}

// ------------------------------------------------------------------ the pool

std::vector<std::pair<std::size_t, SweepResult>> runSweep(const Sweep& sweep, const Shard& shard, int threads,
                                                        bool progress, const fs::path& dir) {
  const std::size_t total = sweep.runs().size();
  std::vector<std::size_t> mine;
  int expected = 0;
  for (std::size_t i = 0; i < total; ++i)
    if (shard.contains(i)) {
      mine.push_back(i);
      expected += sweep.steps(i);
    }
  std::vector<SweepResult> results(mine.size());
  ProgressBar bar(sweep.name() + (shard.count > 1 ? " " + shard.text() : std::string()), expected,
                  progress && !mine.empty());
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_lock;
  auto worker = [&]() {
    try {
      SweepWorker w(sweep.sim(), [&bar] { bar.tick(); });
      for (std::size_t j = next++; j < mine.size(); j = next++) results[j] = sweep.run(mine[j], w, dir);
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_lock);
      if (!error) error = std::current_exception();
      next = mine.size();  // the others stop after their current run
    }
  };
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int n = std::max(1, std::min(threads > 0 ? threads : hw, static_cast<int>(mine.size())));
  std::vector<std::thread> pool;
  for (int i = 0; i < n; ++i) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  bar.finish();
  if (error) std::rethrow_exception(error);
  std::vector<std::pair<std::size_t, SweepResult>> out;
  for (std::size_t j = 0; j < mine.size(); ++j) out.emplace_back(mine[j], std::move(results[j]));
  return out;
}

void runSweepTo(const Sweep& sweep, const SweepReport& report, const SweepRunOptions& o, const fs::path& out) {
  fs::create_directories(out);
  const std::vector<std::string> keys = sweep.runs();
  const Shard shard = o.sharded ? o.shard : Shard{};
  const auto wall0 = std::chrono::steady_clock::now();
  auto results = runSweep(sweep, shard, o.threads, o.progress, out);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (!o.sharded) {
    std::vector<SweepResult> all;
    for (auto& r : results) all.push_back(std::move(r.second));
    report(all, sweep.parameters(), out, o.figures);
    std::printf("%s: %zu runs in %.0f s wall\n", sweep.name().c_str(), keys.size(), wall);
    return;
  }
  const Fields params = sweep.parameters();
  std::ostringstream m;
  m << "{\n  \"format\": " << kFormat << ",\n  \"sweep\": " << jsonQuote(sweep.name())
    << ",\n  \"shard\": " << jsonQuote(shard.text()) << ",\n  \"runs_in_sweep\": " << keys.size()
    << ",\n  \"run_list_hash\": " << jsonQuote(fnv1a64(runListText(keys)))
    << ",\n  \"parameters_hash\": " << jsonQuote(fnv1a64(parametersText(params)))
    << ",\n  \"split\": " << jsonQuote(kSplitRule) << ",\n  \"parameters\": " << jsonObject(params, "  ")
    << ",\n  \"runs\": [";
  std::ostringstream r;
  r << "{\n  \"results\": [";
  for (std::size_t j = 0; j < results.size(); ++j) {
    const auto& [i, res] = results[j];
    m << (j ? "," : "") << "\n    {\"index\": " << i << ", \"key\": " << jsonQuote(keys[i]) << "}";
    r << (j ? "," : "") << "\n    {\"index\": " << i << ", \"key\": " << jsonQuote(keys[i])
      << ",\n     \"fields\": " << jsonObject(res.fields(), "     ") << ",\n     \"files\": [";
    for (std::size_t f = 0; f < res.files().size(); ++f) r << (f ? ", " : "") << jsonQuote(res.files()[f]);
    r << "]}";
  }
  m << (results.empty() ? "]\n}\n" : "\n  ]\n}\n");
  r << (results.empty() ? "]\n}\n" : "\n  ]\n}\n");
  writeTextFile(out / kResults, r.str());
  writeTextFile(out / kManifest, m.str());  // last: a shard directory with a manifest is complete
  std::printf("%s shard %s: %zu of %zu runs in %.0f s wall, written to %s\n", sweep.name().c_str(),
              shard.text().c_str(), results.size(), keys.size(), wall, out.string().c_str());
}

// ------------------------------------------------------------------ merge

void mergeShards(const std::vector<fs::path>& dirs, const fs::path& out, bool figures,
                 const std::function<SweepReport(const std::string&)>& reportFor) {
  if (dirs.empty()) throw std::runtime_error("--merge: no shard directories given");
  std::vector<ShardFiles> shards;
  for (const fs::path& d : dirs) {
    std::error_code ec;
    if (fs::exists(out, ec) && fs::equivalent(d, out, ec))
      throw std::runtime_error("--merge: the output " + out.string() + " is one of the shard directories");
    shards.push_back(readShard(d));
  }
  const ShardFiles& first = shards.front();
  for (const ShardFiles& s : shards) {
    if (s.sweep != first.sweep)
      throw std::runtime_error("--merge: shards of different sweeps: " + first.dir.string() + " is " + first.sweep +
                               ", " + s.dir.string() + " is " + s.sweep);
    if (s.shard.count != first.shard.count)
      throw std::runtime_error("--merge: different shard counts: " + first.dir.string() + " is shard " +
                               first.shard.text() + ", " + s.dir.string() + " is shard " + s.shard.text());
    if (s.parameters_hash != first.parameters_hash || !parameterDifference(first, s).empty()) {
      const std::string d = parameterDifference(first, s);
      throw std::runtime_error("--merge: shards of the same sweep with different parameters: " +
                               (d.empty() ? first.dir.string() + " and " + s.dir.string() + " differ" : d));
    }
    if (s.run_list_hash != first.run_list_hash || s.runs_in_sweep != first.runs_in_sweep)
      throw std::runtime_error("--merge: shards with different run lists (" + std::to_string(first.runs_in_sweep) +
                               " runs, hash " + first.run_list_hash + " in " + first.dir.string() + "; " +
                               std::to_string(s.runs_in_sweep) + " runs, hash " + s.run_list_hash + " in " +
                               s.dir.string() + ")");
  }
  const int n = first.shard.count;
  std::map<int, const ShardFiles*> by_index;
  for (const ShardFiles& s : shards) {
    const auto [it, fresh] = by_index.emplace(s.shard.index, &s);
    if (!fresh)
      throw std::runtime_error("--merge: shard " + s.shard.text() + " given twice: " + it->second->dir.string() +
                               " and " + s.dir.string());
  }
  std::string missing;
  for (int k = 1; k <= n; ++k)
    if (!by_index.count(k)) missing += (missing.empty() ? "" : ", ") + Shard{k, n}.text();
  if (!missing.empty())
    throw std::runtime_error("--merge: missing shard(s) " + missing + " of " + first.sweep + " (" +
                             std::to_string(shards.size()) + " of " + std::to_string(n) + " given)");

  // Every run exactly once, in the shard the split rule gives it, with the manifest's key; the keys in
  // order must hash to the run list all manifests name.
  std::vector<const SweepResult*> results(first.runs_in_sweep, nullptr);
  std::vector<std::string> keys(first.runs_in_sweep);
  std::vector<const ShardFiles*> owner(first.runs_in_sweep, nullptr);
  for (const ShardFiles& s : shards) {
    if (s.runs.size() != s.results.size())
      throw std::runtime_error("--merge: " + s.dir.string() + ": the manifest lists " + std::to_string(s.runs.size()) +
                               " runs, the results hold " + std::to_string(s.results.size()));
    for (std::size_t j = 0; j < s.runs.size(); ++j) {
      const std::size_t i = s.runs[j].first;
      if (i >= first.runs_in_sweep || !s.shard.contains(i) || s.results[j].first != i || results[i])
        throw std::runtime_error("--merge: " + s.dir.string() + ": run " + std::to_string(i) +
                                 " does not belong to shard " + s.shard.text() + " or is there twice");
      results[i] = &s.results[j].second;
      keys[i] = s.runs[j].second;
      owner[i] = &s;
    }
  }
  for (std::size_t i = 0; i < results.size(); ++i)
    if (!results[i]) throw std::runtime_error("--merge: run " + std::to_string(i) + " is in no shard's results");
  if (fnv1a64(runListText(keys)) != first.run_list_hash)
    throw std::runtime_error("--merge: the runs' keys do not hash to the manifests' run list " + first.run_list_hash);

  const SweepReport report = reportFor(first.sweep);
  if (!report) throw std::runtime_error("--merge: this naowalk-sim does not know the sweep '" + first.sweep + "'");
  fs::create_directories(out);
  std::map<std::string, std::size_t> file_run;
  std::vector<SweepResult> all;
  for (std::size_t i = 0; i < results.size(); ++i) {
    for (const std::string& f : results[i]->files()) {
      if (!file_run.emplace(f, i).second)
        throw std::runtime_error("--merge: runs " + std::to_string(file_run[f]) + " and " + std::to_string(i) +
                                 " both wrote " + f);
      const fs::path from = owner[i]->dir / f;
      if (!fs::is_regular_file(from)) throw std::runtime_error("--merge: " + from.string() + " is missing");
      fs::copy_file(from, out / f, fs::copy_options::overwrite_existing);
    }
    all.push_back(*results[i]);
  }
  report(all, first.parameters, out, figures);
  std::printf("merged %d shards of %s (%zu runs) into %s\n", n, first.sweep.c_str(), results.size(),
              out.string().c_str());
}

// ------------------------------------------------------------------ parameter descriptions

void writeTextFile(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + p.string());
}

bool runGnuplot(const fs::path& dir, const std::string& name, const std::string& script) {
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) return false;
  const fs::path gp = dir / (name + ".gp");
  writeTextFile(gp, "set terminal pngcairo size 900,520 font ',10'\nset output '" + (dir / (name + ".png")).string() +
                        "'\nset datafile separator ','\nset key autotitle columnhead\nset grid\n" + script);
  const std::string cmd = "gnuplot '" + gp.string() + "' 1>&2";
  return std::system(cmd.c_str()) == 0;
}

Fields describeEngine(const WalkingEngine::Parameters& p) {
  WalkingEngine::Parameters copy = p;
  Fields f;
  visitParameters(copy, [&](const char* name, auto& ref, const char*, const char*) {
    f.emplace_back(std::string("engine.") + name, exactNumber(static_cast<double>(ref)));
  });
  f.emplace_back("engine.balance", balanceModeName(p.balance));
  return f;
}

Fields describeSimFile(const std::string& path, std::uint64_t seed) {
  ptree t;
  try {
    boost::property_tree::ini_parser::read_ini(path, t);
  } catch (const boost::property_tree::ini_parser_error& e) {
    throw std::invalid_argument("sweep: cannot read the simulator parameters " + path + ": " + e.what());
  }
  Fields f;
  for (const auto& [section, keys] : t)
    for (const auto& [key, value] : keys) f.emplace_back("sim." + section + "." + key, value.data());
  f.emplace_back("sim.seed", std::to_string(seed));
  return f;
}

}  // namespace naowalk::sim
