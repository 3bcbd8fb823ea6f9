// naowalk::sim model sensitivity: see model_sensitivity.hpp.
#include "model_sensitivity.hpp"

#include "experiments.hpp"

#include <boost/property_tree/ini_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

namespace naowalk::sim {
namespace fs = std::filesystem;
using boost::property_tree::ptree;

namespace {

constexpr BalanceMode kScanned[] = {BalanceMode::Open, BalanceMode::AngularVelocity, BalanceMode::Both};

ptree readIni(const std::string& path, const char* what) {
  ptree t;
  try {
    boost::property_tree::ini_parser::read_ini(path, t);
  } catch (const boost::property_tree::ini_parser_error& e) {
    throw std::invalid_argument(std::string(what) + ": " + e.what());
  }
  return t;
}

std::string overridesText(const Fields& o) {
  std::string s;
  for (const auto& [k, v] : o) s += (s.empty() ? "" : " ") + k + "=" + v;
  return s;
}

/// Digits after the point that show the scan's step (0.1 → 1, 0.25 → 2), at least 1 ("2.0", as seq prints it).
int decimals(double step) {
  for (int d = 1; d < 9; ++d) {
    const double scaled = step * std::pow(10.0, d);
    if (std::fabs(scaled - std::round(scaled)) < 1e-6) return d;
  }
  return 9;
}

std::string impulseText(double j, int d) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", d, j);
  return buf;
}

/// One push-walk-on-spot outcome, as the table shows it: F (fell), never (pace not regained), or the time.
struct PushOutcome {
  bool fell = false;
  double pace = -1.0;
  std::string cell() const { return fell ? "F" : pace < 0.0 ? "never" : jsonMetric(pace) + " s"; }
  std::string json() const {
    return std::string("{\"fell\": ") + (fell ? "true" : "false") +
           ", \"pace_recovery_time_s\": " + (pace < 0.0 ? std::string("null") : jsonMetric(pace)) + "}";
  }
};

std::string tiltCell(const TiltReleaseMetrics& m) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.2f / %s / %d", m.first_rebound_reduction,
                m.settle_time_s < 0.0 ? "never" : (jsonMetric(m.settle_time_s) + " s").c_str(), m.oscillations);
  return buf;
}

const std::string& parameter(const Fields& p, const std::string& name) {
  for (const auto& [k, v] : p)
    if (k == name) return v;
  throw std::runtime_error("model-sensitivity: parameter '" + name + "' missing");
}

}  // namespace

std::vector<double> ImpulseScan::impulses() const {
  std::vector<double> j;
  const int n = static_cast<int>(std::floor((to - from) / step + 1e-9)) + 1;
  for (int k = 0; k < n; ++k) j.push_back(std::round((from + k * step) * 1e9) / 1e9);
  return j;
}

ImpulseScan parseImpulseScan(const std::string& text) {
  ImpulseScan s;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%lf:%lf:%lf%c", &s.from, &s.step, &s.to, &tail) != 3 || !std::isfinite(s.from) ||
      !std::isfinite(s.step) || !std::isfinite(s.to) || !(s.from > 0.0) || !(s.step > 0.0) || !(s.to >= s.from) ||
      (s.to - s.from) / s.step > 1000.0)
    throw std::invalid_argument("--scan-impulses '" + text +
                                "': expected FROM:STEP:TO in N s with 0 < FROM <= TO, STEP > 0, at most 1000 impulses");
  return s;
}

// Read by hand, not with Boost's INI parser: that one drops empty sections, and the unchanged model is one.
std::vector<ModelVariant> loadModelVariants(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("model variants: cannot read \"" + path + "\"");
  auto trim = [](const std::string& s) {
    const std::size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
    return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
  };
  std::vector<ModelVariant> out;
  std::string raw;
  for (int line = 1; std::getline(in, raw); ++line) {
    const std::string l = trim(raw);
    const std::string where = "model variants " + path + ":" + std::to_string(line) + ": ";
    if (l.empty() || l[0] == ';' || l[0] == '#') continue;
    if (l[0] == '[') {
      if (l.back() != ']' || trim(l.substr(1, l.size() - 2)).empty())
        throw std::invalid_argument(where + "expected [variant name]");
      const std::string name = trim(l.substr(1, l.size() - 2));
      for (const ModelVariant& v : out)
        if (v.name == name) throw std::invalid_argument(where + "variant [" + name + "] defined twice");
      out.push_back({name, {}});
      continue;
    }
    const std::size_t eq = l.find('=');
    if (eq == std::string::npos) throw std::invalid_argument(where + "expected section.key = value");
    if (out.empty()) throw std::invalid_argument(where + "key outside a [variant] section");
    const std::string key = trim(l.substr(0, eq)), value = trim(l.substr(eq + 1));
    if (key.empty() || value.empty()) throw std::invalid_argument(where + "expected section.key = value");
    for (const auto& o : out.back().overrides)
      if (o.first == key) throw std::invalid_argument(where + key + " given twice in [" + out.back().name + "]");
    out.back().overrides.emplace_back(key, value);
  }
  if (out.empty()) throw std::invalid_argument("model variants " + path + ": no [variant] section");
  return out;
}

SimParameters variantParameters(const std::string& base_path, const ModelVariant& v, std::uint64_t seed) {
  const std::string what = "model variant [" + v.name + "]";
  ptree t = readIni(base_path, ("simulator parameters " + base_path).c_str());
  for (const auto& [key, value] : v.overrides) {
    const std::size_t dot = key.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == key.size() || key.find('.', dot + 1) != std::string::npos)
      throw std::invalid_argument(what + ": '" + key + "' is not section.key of sim_parameters.ini");
    const std::string section = key.substr(0, dot), name = key.substr(dot + 1);
    ptree* s = nullptr;
    for (auto& [n, child] : t)
      if (n == section) s = &child;
    if (!s) s = &t.push_back(ptree::value_type(section, ptree()))->second;
    const auto it = s->find(name);
    if (it != s->not_found()) it->second.data() = value;
    else s->push_back(ptree::value_type(name, ptree(value)));
  }
  std::stringstream ini;
  boost::property_tree::ini_parser::write_ini(ini, t);
  try {
    SimParameters p = parseSimParameters(ini);
    p.seed = seed;
    validate(p);
    return p;
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(what + ": " + e.what());
  }
}

ModelSensitivitySweep::ModelSensitivitySweep(ModelSensitivityOptions o, Fields common)
    : o_(std::move(o)), common_(std::move(common)) {
  variants_ = loadModelVariants(o_.variants_path);
  for (const ModelVariant& v : variants_) sims_.push_back(variantParameters(o_.sim_parameters_path, v, o_.seed));
  base_ = variantParameters(o_.sim_parameters_path, ModelVariant{}, o_.seed);
  if (!(o_.tilt > 0.0 && o_.tilt <= 1.0)) throw std::invalid_argument("model-sensitivity: tilt must be in (0, 1] rad");
}

Fields ModelSensitivitySweep::parameters() const {
  TiltReleaseOptions t;
  PushWalkOptions p;
  Fields f{{"tilt", exactNumber(o_.tilt)},
           {"tilt_seconds", exactNumber(o_.tilt_seconds > 0.0 ? o_.tilt_seconds : t.seconds)},
           {"push_seconds", exactNumber(o_.push_seconds > 0.0 ? o_.push_seconds : p.seconds)},
           {"push_time", exactNumber(p.push_time)},
           {"scan_from", exactNumber(o_.scan.from)},
           {"scan_step", exactNumber(o_.scan.step)},
           {"scan_to", exactNumber(o_.scan.to)}};
  f.insert(f.end(), common_.begin(), common_.end());
  return f;
}

std::vector<std::string> ModelSensitivitySweep::runs() const {
  std::vector<std::string> r;
  for (const ModelVariant& v : variants_) r.push_back(v.name + " | " + overridesText(v.overrides));
  return r;
}

int ModelSensitivitySweep::steps(std::size_t) const {
  // Two releases, about half the scan per configuration, two pushes at open loop's falling impulse.
  return 4 + static_cast<int>(3 * o_.scan.impulses().size() / 2);
}

SweepResult ModelSensitivitySweep::run(std::size_t i, SweepWorker& w, const fs::path&) const {
  const ModelVariant& v = variants_[i];
  ClosedLoop loop(sims_[i]);
  TiltReleaseOptions t;
  t.engine = o_.engine;
  t.tilt = o_.tilt;
  if (o_.tilt_seconds > 0.0) t.seconds = o_.tilt_seconds;
  const TiltReleaseMetrics open_t = tiltRelease(loop, BalanceMode::Open, t);
  w.tick();
  const TiltReleaseMetrics avc_t = tiltRelease(loop, BalanceMode::AngularVelocity, t);
  w.tick();

  PushWalkOptions p;
  p.engine = o_.engine;
  if (o_.push_seconds > 0.0) p.seconds = o_.push_seconds;
  const std::vector<double> js = o_.scan.impulses();
  std::map<std::pair<BalanceMode, std::size_t>, PushOutcome> seen;  // runs are deterministic: never run twice
  auto push = [&](BalanceMode m, std::size_t k) {
    const auto key = std::make_pair(m, k);
    if (!seen.count(key)) {
      p.impulse = js[k];
      const PushWalkMetrics r = pushWalkOnSpot(loop, m, p);
      seen[key] = PushOutcome{r.fell, r.pace_recovery_time_s};
      w.tick();
    }
    return seen[key];
  };
  std::map<BalanceMode, int> first_fall;  // index into js; −1: none fell
  for (BalanceMode m : kScanned) {
    first_fall[m] = -1;
    for (std::size_t k = 0; k < js.size(); ++k)
      if (push(m, k).fell) {
        first_fall[m] = static_cast<int>(k);
        break;
      }
  }

  const int d = decimals(o_.scan.step);
  auto fallText = [&](BalanceMode m) {
    return first_fall[m] < 0 ? "> " + impulseText(o_.scan.to, d) : impulseText(js[first_fall[m]], d);
  };
  auto fallJson = [&](BalanceMode m) { return first_fall[m] < 0 ? std::string("null") : jsonMetric(js[first_fall[m]]); };
  std::string at_fall = "– | –", at_fall_json = "null";
  if (first_fall[BalanceMode::Open] >= 0) {
    const std::size_t k = static_cast<std::size_t>(first_fall[BalanceMode::Open]);
    const PushOutcome a = push(BalanceMode::AngularVelocity, k), b = push(BalanceMode::Both, k);
    at_fall = a.cell() + " | " + b.cell();
    at_fall_json = "{\"impulse_ns\": " + jsonMetric(js[k]) + ", \"avc\": " + a.json() + ", \"both\": " + b.json() + "}";
  }

  const std::string shown = overridesText(v.overrides);
  SweepResult r;
  r.set("variant", v.name);
  r.set("row", "| " + v.name + " | `" + (shown.empty() ? "–" : shown) + "` | " + tiltCell(open_t) + " | " +
                   tiltCell(avc_t) + " | " + fallText(BalanceMode::Open) + " / " +
                   fallText(BalanceMode::AngularVelocity) + " / " + fallText(BalanceMode::Both) + " | " + at_fall + " |");
  std::string overrides_json = "{";
  for (std::size_t k = 0; k < v.overrides.size(); ++k)
    overrides_json += (k ? ", " : "") + jsonQuote(v.overrides[k].first) + ": " + jsonQuote(v.overrides[k].second);
  overrides_json += "}";
  r.set("json", "{\"variant\": " + jsonQuote(v.name) + ", \"overrides\": " + overrides_json + ", \"tilt_release\": {\"open\": " +
                    toJson(open_t) + ", \"avc\": " + toJson(avc_t) + "}, \"first_fall_ns\": {\"open\": " +
                    fallJson(BalanceMode::Open) + ", \"avc\": " + fallJson(BalanceMode::AngularVelocity) +
                    ", \"both\": " + fallJson(BalanceMode::Both) + "}, \"at_open_first_fall\": " + at_fall_json + "}");
  return r;
}

void modelSensitivityReport(const std::vector<SweepResult>& results, const Fields& parameters, const fs::path& out,
                            bool) {
  ImpulseScan scan;
  scan.from = std::stod(parameter(parameters, "scan_from"));
  scan.step = std::stod(parameter(parameters, "scan_step"));
  scan.to = std::stod(parameter(parameters, "scan_to"));
  const int d = decimals(scan.step);
  const std::vector<double> js = scan.impulses();
  std::string scan_text = impulseText(js.front(), d);
  if (js.size() > 1) scan_text += ", " + impulseText(js[1], d);
  if (js.size() > 2) scan_text += " … " + impulseText(js.back(), d);
  std::ostringstream md;
  md << "# Model sensitivity (naowalk-sim --scenario model-sensitivity)\n\n"
     << "Tilt-release at " << jsonMetric(std::stod(parameter(parameters, "tilt")))
     << " rad: first-rebound reduction / settle time / oscillations. Push-walk-on-spot\n"
     << "(push at " << jsonMetric(std::stod(parameter(parameters, "push_time"))) << " s toward +y): the smallest impulse of "
     << scan_text << " N·s that topples open loop / avc /\n"
     << "both, and avc's and both's pace recovery at open loop's (F: fell). Each variant changes the simulator\n"
     << "parameters shown (keys of src/sim/sim_parameters.ini), everything else as in the parameter file; the\n"
     << "variants are tools/experiments/model-variants.ini unless --variants says otherwise.\n\n"
     << "| variant | sim_parameters changed | open: reduction / settle / osc. | avc: reduction / settle / osc. | "
        "falls at [N·s]: open / avc / both | avc at open's | both at open's |\n"
     << "|---|---|---|---|---|---|---|\n";
  std::ostringstream json;
  json << "{\"scenario\": \"model-sensitivity\", \"variants\": [";
  for (std::size_t i = 0; i < results.size(); ++i) {
    md << results[i].text("row") << "\n";
    json << (i ? ",\n " : "\n ") << results[i].text("json");
  }
  json << "\n]}\n";
  writeTextFile(out / "model-sensitivity.md", md.str());
  writeTextFile(out / "metrics.json", json.str());
  std::printf("%s  metrics: %s\n", md.str().c_str(), (out / "metrics.json").string().c_str());
}

}  // namespace naowalk::sim
