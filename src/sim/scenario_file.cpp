// Scenario files of naowalk-sim: JSON or INI onto a Scenario (naowalk/sim/scenario.hpp), every key checked.
#include "naowalk/sim/scenario.hpp"

#include "property_tree_json.hpp"
#include "scenario_detail.hpp"

#include <boost/property_tree/ini_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace naowalk::sim {

namespace pt = boost::property_tree;
using detail::checkScenario;

// ============================================================================ scenario files

namespace {

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& why) {
  throw std::invalid_argument(source + ": " + key + ": " + why);
}

double number(const pt::ptree& node, const std::string& source, const std::string& key) {
  const std::string text = node.get_value<std::string>();
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    while (used < text.size() && std::isspace(static_cast<unsigned char>(text[used]))) ++used;
    if (used != text.size() || !std::isfinite(v)) fail(source, key, "'" + text + "' is not a finite number");
    return v;
  } catch (const std::invalid_argument&) {
    fail(source, key, "'" + text + "' is not a finite number");
  } catch (const std::out_of_range&) {
    fail(source, key, "'" + text + "' is out of range");
  }
}

bool boolean(const pt::ptree& node, const std::string& source, const std::string& key) {
  const std::string t = node.get_value<std::string>();
  if (t == "true" || t == "1" || t == "yes" || t == "on") return true;
  if (t == "false" || t == "0" || t == "no" || t == "off") return false;
  fail(source, key, "'" + t + "' is not a boolean");
}

BalanceMode balanceMode(const std::string& text, const std::string& source, const std::string& key) {
  BalanceMode m;
  if (!parseBalanceMode(text.c_str(), m)) fail(source, key, "'" + text + "' is not " + balanceModeList("|"));
  return m;
}

ScenarioEvent parseEvent(const pt::ptree& node, const std::string& source, const std::string& where) {
  ScenarioEvent e;
  bool have_action = false;
  for (const auto& kv : node) {
    const std::string& k = kv.first;
    const std::string key = where + "." + k;
    if (k == "time") e.time = number(kv.second, source, key);
    else if (k == "vx" || k == "x") e.vx = number(kv.second, source, key);
    else if (k == "vy" || k == "y") e.vy = number(kv.second, source, key);
    else if (k == "vtheta" || k == "theta") e.vtheta = number(kv.second, source, key);
    else if (k == "mode") e.balance = balanceMode(kv.second.get_value<std::string>(), source, key);
    else if (k == "action") {
      const std::string a = kv.second.get_value<std::string>();
      have_action = true;
      using A = ScenarioEvent::Action;
      if (a == "walk-on-spot") e.action = A::WalkOnSpot;
      else if (a == "move") e.action = A::Move;
      else if (a == "move-toward") e.action = A::MoveToward;
      else if (a == "stop") e.action = A::Stop;
      else if (a == "balance") e.action = A::Balance;
      else if (a == "wake-up") e.action = A::WakeUp;
      else if (a == "rest") e.action = A::Rest;
      else fail(source, key, "'" + a + "' is not walk-on-spot|move|move-toward|stop|balance|wake-up|rest");
    } else {
      fail(source, key, "unknown key (time, action, vx, vy, vtheta, x, y, theta, mode)");
    }
  }
  if (!have_action) fail(source, where, "an event needs an action");
  if (e.time < 0.0) fail(source, where + ".time", "must be >= 0");
  return e;
}

PushSpec parsePush(const pt::ptree& node, const std::string& source, const std::string& where) {
  PushSpec p;
  for (const auto& kv : node) {
    const std::string& k = kv.first;
    const std::string key = where + "." + k;
    if (k == "impulse") p.impulse = number(kv.second, source, key);
    else if (k == "duration") p.duration = number(kv.second, source, key);
    else if (k == "height") p.height = number(kv.second, source, key);
    else if (k == "time") p.time = number(kv.second, source, key);
    else if (k == "phase") p.phase = number(kv.second, source, key);
    else if (k == "after_exchange") p.after_exchange = boolean(kv.second, source, key);
    else if (k == "direction") {
      const std::string d = kv.second.get_value<std::string>();
      if (d == "left") p.direction = PushSpec::Direction::Left;
      else if (d == "support") p.direction = PushSpec::Direction::Support;
      else if (d == "swing") p.direction = PushSpec::Direction::Swing;
      else if (d == "forward") p.direction = PushSpec::Direction::Forward;
      else if (d == "backward") p.direction = PushSpec::Direction::Backward;
      else fail(source, key, "'" + d + "' is not left|support|swing|forward|backward");
    } else {
      fail(source, key, "unknown key (impulse, duration, height, time, phase, after_exchange, direction)");
    }
  }
  if (p.duration <= 0.0 || p.duration > 5.0) fail(source, where + ".duration", "must be in (0, 5] s");
  if (p.time < 0.0) fail(source, where + ".time", "must be >= 0");
  if (p.phase < 0.0) fail(source, where + ".phase", "must be >= 0");
  return p;
}

FaultSpec parseFault(const pt::ptree& node, const std::string& source, const std::string& where) {
  FaultSpec f;
  bool have_kind = false;
  for (const auto& kv : node) {
    const std::string& k = kv.first;
    const std::string key = where + "." + k;
    if (k == "kind") {
      const std::string v = kv.second.get_value<std::string>();
      if (!parseFaultKind(v, f.kind)) fail(source, key, "'" + v + "' is not one of " + faultKindNames());
      have_kind = true;
    } else if (k == "time") f.time = number(kv.second, source, key);
    else if (k == "cycles") f.cycles = static_cast<int>(number(kv.second, source, key));
    else if (k == "late_delay") f.late_delay = number(kv.second, source, key);
    else if (k == "truncate_bytes") f.truncate_bytes = static_cast<int>(number(kv.second, source, key));
    else fail(source, key, "unknown key (kind, time, cycles, late_delay, truncate_bytes)");
  }
  if (!have_kind) fail(source, where, "a fault needs a kind");
  try {
    validate(f);
  } catch (const std::invalid_argument& e) {
    fail(source, where, e.what());
  }
  return f;
}

void parseOverrides(const pt::ptree& node, const std::string& source, const std::string& where,
                    std::vector<std::pair<std::string, double>>& out) {
  for (const auto& kv : node) {
    const std::string key = where + "." + kv.first;
    const std::string t = kv.second.get_value<std::string>();
    double v;
    if (t == "true" || t == "false") v = t == "true" ? 1.0 : 0.0;
    else v = number(kv.second, source, key);
    out.emplace_back(kv.first, v);
  }
}

/// Top-level keys (JSON root / INI [scenario]) onto `s`.
void parseTopKey(Scenario& s, const std::string& k, const pt::ptree& v, const std::string& source) {
  if (k == "name") s.name = v.get_value<std::string>();
  else if (k == "description") s.description = v.get_value<std::string>();
  else if (k == "controller") {
    const std::string c = v.get_value<std::string>();
    if (c == "module") s.controller = Scenario::Controller::Module;
    else if (c == "fixed") s.controller = Scenario::Controller::Fixed;
    else fail(source, k, "'" + c + "' is not module|fixed");
  } else if (k == "balance") s.balance = balanceMode(v.get_value<std::string>(), source, k);
  else if (k == "seconds") s.seconds = number(v, source, k);
  else if (k == "initial_roll") s.initial_roll = number(v, source, k);
  else if (k == "stop_after_fall") s.stop_after_fall = number(v, source, k);
  else fail(source, k, "unknown key (name, description, controller, balance, seconds, initial_roll, "
                       "stop_after_fall, events, pushes, faults, engine, module)");
}

}  // namespace

namespace detail {

void checkScenario(const Scenario& s, const std::string& source) {
  if (!(s.seconds > 0.0 && s.seconds <= 3600.0)) fail(source, "seconds", "must be in (0, 3600]");
  if (!(std::fabs(s.initial_roll) <= 0.5)) fail(source, "initial_roll", "must be in [-0.5, 0.5] rad");
  if (!(s.stop_after_fall >= 0.0 && s.stop_after_fall <= 60.0)) fail(source, "stop_after_fall", "must be in [0, 60] s");
}

}  // namespace detail

Scenario parseScenarioJson(std::istream& in, const std::string& source) {
  pt::ptree root;
  try {
    pt::read_json(in, root);
  } catch (const pt::json_parser_error& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  Scenario s;
  for (const auto& kv : root) {
    const std::string& k = kv.first;
    if (k == "events" || k == "pushes" || k == "faults") {
      int i = 0;
      for (const auto& item : kv.second) {
        const std::string where = k + "[" + std::to_string(i++) + "]";
        if (k == "events") s.events.push_back(parseEvent(item.second, source, where));
        else if (k == "faults") s.faults.push_back(parseFault(item.second, source, where));
        else s.pushes.push_back(parsePush(item.second, source, where));
      }
    } else if (k == "engine") {
      parseOverrides(kv.second, source, k, s.engine_overrides);
    } else if (k == "module") {
      parseOverrides(kv.second, source, k, s.module_overrides);
    } else {
      parseTopKey(s, k, kv.second, source);
    }
  }
  checkScenario(s, source);
  return s;
}

Scenario parseScenarioIni(std::istream& in, const std::string& source) {
  pt::ptree root;
  try {
    pt::read_ini(in, root);
  } catch (const pt::ini_parser_error& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  Scenario s;
  for (const auto& kv : root) {
    const std::string& k = kv.first;
    if (k == "scenario") {
      for (const auto& t : kv.second) parseTopKey(s, t.first, t.second, source);
    } else if (k.rfind("event", 0) == 0) {
      s.events.push_back(parseEvent(kv.second, source, "[" + k + "]"));
    } else if (k.rfind("push", 0) == 0) {
      s.pushes.push_back(parsePush(kv.second, source, "[" + k + "]"));
    } else if (k.rfind("fault", 0) == 0) {
      s.faults.push_back(parseFault(kv.second, source, "[" + k + "]"));
    } else if (k == "engine") {
      parseOverrides(kv.second, source, "[engine]", s.engine_overrides);
    } else if (k == "module") {
      parseOverrides(kv.second, source, "[module]", s.module_overrides);
    } else {
      fail(source, "[" + k + "]", "unknown section (scenario, event*, push*, fault*, engine, module)");
    }
  }
  std::stable_sort(s.events.begin(), s.events.end(),
                   [](const ScenarioEvent& a, const ScenarioEvent& b) { return a.time < b.time; });
  checkScenario(s, source);
  return s;
}

Scenario loadScenarioFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open the scenario file");
  const bool json = path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  Scenario s = json ? parseScenarioJson(in, path) : parseScenarioIni(in, path);
  if (s.name == "custom") {
    std::string base = path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
    s.name = base.substr(0, base.find_last_of('.'));
  }
  return s;
}

}  // namespace naowalk::sim
