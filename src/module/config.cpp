// Config loader: see config.hpp.
#include "naowalk/module/config.hpp"

#include <boost/property_tree/ini_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <type_traits>

namespace naowalk::module {

namespace {

namespace pt = boost::property_tree;

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

bool parseDouble(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno != ERANGE && std::isfinite(v);
}

bool parseBool(const std::string& s, bool& v) {
  if (s == "true" || s == "1" || s == "yes" || s == "on") return v = true, true;
  if (s == "false" || s == "0" || s == "no" || s == "off") return v = false, true;
  return false;
}

/// Assign `text` to a double/int/bool/size_t field; returns an error message or "" on success.
template <class T>
std::string assign(T& ref, const std::string& text) {
  if constexpr (std::is_same_v<T, bool>) {
    bool b;
    if (!parseBool(text, b)) return "not a boolean (true/false/1/0/yes/no/on/off): '" + text + "'";
    ref = b;
  } else {
    double v;
    if (!parseDouble(text, v)) return "not a finite number: '" + text + "'";
    if constexpr (std::is_integral_v<T>) {
      if (v != std::round(v)) return "not an integer: '" + text + "'";
      if (std::is_unsigned_v<T> && v < 0.0) return "must not be negative: '" + text + "'";
      if (std::fabs(v) > 1e9) return "out of range: '" + text + "'";
      ref = static_cast<T>(v);
    } else {
      ref = static_cast<T>(v);
    }
  }
  return "";
}

template <class Visit>
bool setByName(Visit&& visit, const std::string& key, const std::string& value, std::string& error) {
  bool found = false;
  visit([&](const char* name, auto& ref, const char*, const char*) {
    if (found || key != name) return;
    found = true;
    error = assign(ref, value);
  });
  return found;
}

template <class Visitor>
void visitControlParameters(ControlEndpoint::Parameters& p, Visitor&& v) {
  v("max_line_length", p.max_line_length, "bytes", "longest accepted control line");
  v("max_clients", p.max_clients, "-", "simultaneous control connections");
}

}  // namespace

void applyConfigText(const std::string& ini_text, ModuleConfig& config, const std::string& source) {
  pt::ptree tree;
  try {
    std::istringstream is(ini_text);
    pt::ini_parser::read_ini(is, tree);
  } catch (const pt::ini_parser_error& e) {
    throw std::invalid_argument(source + ": line " + std::to_string(e.line()) + ": " + e.message());
  }
  ModuleConfig c = config;  // all-or-nothing: `config` changes only if the whole file is good
  for (const auto& section : tree) {
    const std::string& sec = section.first;
    if (section.second.empty() && !section.second.data().empty())
      throw std::invalid_argument(source + ": key '" + sec + "' outside a section ([engine], [module], [control], [run])");
    for (const auto& kv : section.second) {
      const std::string key = kv.first;
      const std::string value = trim(kv.second.data());
      const std::string where = source + ": [" + sec + "] " + key + ": ";
      std::string error;
      bool found = false;
      if (sec == "engine") {
        if (key == "balance") {
          found = true;
          if (!parseBalanceMode(value.c_str(), c.engine.balance))
            error = "must be " + balanceModeList(", ", " or ") + ", not '" + value + "'";
          else
            c.balance_set = true;
        } else {
          found = setByName([&](auto&& f) { visitParameters(c.engine, f); }, key, value, error);
        }
      } else if (sec == "module") {
        found = setByName([&](auto&& f) { visitModuleParameters(c.module, f); }, key, value, error);
      } else if (sec == "control") {
        found = setByName([&](auto&& f) { visitControlParameters(c.control, f); }, key, value, error);
      } else if (sec == "run") {
        found = true;
        if (key == "device") c.device = value;
        else if (key == "control") c.control_path = value;
        else if (key == "log") c.log_path = value;
        else if (key == "control_port") {
          error = assign(c.control_port, value);
          if (error.empty() && (c.control_port < 0 || c.control_port > 65535)) error = "must be in [0, 65535]";
        } else {
          found = false;
        }
      } else {
        throw std::invalid_argument(source + ": unknown section [" + sec + "] (expected engine, module, control, run)");
      }
      if (!found) throw std::invalid_argument(where + "unknown key");
      if (!error.empty()) throw std::invalid_argument(where + error);
    }
  }
  config = c;
}

ModuleConfig loadConfigFile(const std::string& path) { return loadConfigFiles({path}); }

ModuleConfig loadConfigFiles(const std::vector<std::string>& paths, const ModuleConfig& base) {
  ModuleConfig c = base;
  for (const std::string& path : paths) {
    std::ifstream f(path);
    if (!f) throw std::runtime_error("cannot read config file " + path);
    std::stringstream ss;
    ss << f.rdbuf();
    applyConfigText(ss.str(), c, path);
  }
  return c;
}

std::string configToIni(const ModuleConfig& config) {
  ModuleConfig c = config;
  std::ostringstream os;
  os.precision(17);
  auto line = [&](const char* name, auto& v, const char* unit, const char* meaning) {
    using T = std::decay_t<decltype(v)>;
    os << "; " << meaning << " [" << unit << "]\n" << name << " = ";
    if constexpr (std::is_same_v<T, bool>) os << (v ? "true" : "false");
    else os << v;
    os << "\n";
  };
  os << "[engine]\n";
  visitParameters(c.engine, line);
  os << "; balance configuration: open | avc | timing | both | full\nbalance = " << balanceModeName(c.engine.balance)
     << "\n\n[module]\n";
  visitModuleParameters(c.module, line);
  os << "\n[control]\n";
  visitControlParameters(c.control, line);
  os << "\n[run]\n; device socket (UNIX stream)\ndevice = " << c.device
     << "\n; control socket path (empty: none)\ncontrol = " << c.control_path
     << "\n; control TCP port on 127.0.0.1 (0: none)\ncontrol_port = " << c.control_port
     << "\n; cycle log file (empty: none)\nlog = " << c.log_path << "\n";
  return os.str();
}

}  // namespace naowalk::module
