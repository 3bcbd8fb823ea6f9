#include "naowalk/sim/sim_parameters.hpp"

#include <boost/property_tree/ini_parser.hpp>
#include <boost/property_tree/ptree.hpp>

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

#ifndef NAOWALK_SIM_PARAMETERS_PATH
#define NAOWALK_SIM_PARAMETERS_PATH "sim_parameters.ini"
#endif

namespace naowalk::sim {
namespace {

[[noreturn]] void fail(const std::string& name, const std::string& limit, double value) {
  std::ostringstream os;
  os.precision(10);
  os << "SimParameters: " << name << " must be " << limit << " (got " << value << ")";
  throw std::invalid_argument(os.str());
}

void require(bool ok, const std::string& name, const std::string& limit, double value) {
  if (!ok || !std::isfinite(value)) fail(name, limit, value);
}

void validateGroup(const ServoGroup& g, const std::string& n) {
  require(g.kp >= 0.0, n + ".kp", ">= 0", g.kp);
  require(g.kd >= 0.0, n + ".kd", ">= 0", g.kd);
  require(g.torque_max > 0.0, n + ".torque_max", "> 0", g.torque_max);
  require(g.damping >= 0.0, n + ".damping", ">= 0", g.damping);
  require(g.armature >= 0.0, n + ".armature", ">= 0", g.armature);
  require(g.frictionloss >= 0.0, n + ".frictionloss", ">= 0", g.frictionloss);
  require(g.velocity_max >= 0.0, n + ".velocity_max", ">= 0 (0 = no limit)", g.velocity_max);
  require(g.play >= 0.0 && g.play <= 0.35, n + ".play", "in [0, 0.35] rad", g.play);
  require(g.filter_time >= 0.0 && g.filter_time <= 1.0, n + ".filter_time", "in [0, 1] s (0 = no filter)", g.filter_time);
  require(g.filter_damping > 0.0 && g.filter_damping <= 10.0, n + ".filter_damping", "in (0, 10]", g.filter_damping);
}

// Every ini key, bound to its struct field: one table drives parsing, so the key list cannot drift.
using Setter = std::function<void(SimParameters&, const std::string&)>;

double toDouble(const std::string& key, const std::string& v) {
  std::size_t used = 0;
  double x = 0.0;
  try {
    x = std::stod(v, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  while (used < v.size() && std::isspace(static_cast<unsigned char>(v[used]))) ++used;
  if (used == 0 || used != v.size())
    throw std::invalid_argument("SimParameters: " + key + " is not a number: \"" + v + "\"");
  return x;
}

std::map<std::string, Setter> setters() {
  std::map<std::string, Setter> s;
  auto dbl = [&s](const std::string& key, double SimParameters::*field) {
    s[key] = [key, field](SimParameters& p, const std::string& v) { p.*field = toDouble(key, v); };
  };
  auto integer = [&s](const std::string& key, int SimParameters::*field) {
    s[key] = [key, field](SimParameters& p, const std::string& v) {
      const double x = toDouble(key, v);
      if (x != std::floor(x) || std::fabs(x) > 1e6)
        throw std::invalid_argument("SimParameters: " + key + " must be an integer");
      p.*field = static_cast<int>(x);
    };
  };
  auto group = [&s](const std::string& name, ServoGroup SimParameters::*g) {
    const std::pair<const char*, double ServoGroup::*> fields[] = {
        {"kp", &ServoGroup::kp},           {"kd", &ServoGroup::kd},
        {"torque_max", &ServoGroup::torque_max}, {"damping", &ServoGroup::damping},
        {"armature", &ServoGroup::armature}, {"frictionloss", &ServoGroup::frictionloss},
        {"velocity_max", &ServoGroup::velocity_max}, {"play", &ServoGroup::play},
        {"filter_time", &ServoGroup::filter_time}, {"filter_damping", &ServoGroup::filter_damping}};
    for (const auto& [k, f] : fields) {
      const std::string key = "servo_" + name + "." + k;
      s[key] = [key, g, f = f](SimParameters& p, const std::string& v) { (p.*g).*f = toDouble(key, v); };
    }
  };
  dbl("timing.physics_dt", &SimParameters::physics_dt);
  dbl("timing.control_period", &SimParameters::control_period);
  integer("timing.delay_cycles", &SimParameters::delay_cycles);
  integer("timing.sensor_delay_cycles", &SimParameters::sensor_delay_cycles);
  group("head", &SimParameters::head);
  group("shoulder", &SimParameters::shoulder);
  group("elbow", &SimParameters::elbow);
  group("wrist", &SimParameters::wrist);
  group("hand", &SimParameters::hand);
  group("hip_yaw_pitch", &SimParameters::hip_yaw_pitch);
  group("hip_roll", &SimParameters::hip_roll);
  group("hip_pitch", &SimParameters::hip_pitch);
  group("knee_pitch", &SimParameters::knee_pitch);
  group("ankle_pitch", &SimParameters::ankle_pitch);
  group("ankle_roll", &SimParameters::ankle_roll);
  dbl("noise.gyro", &SimParameters::gyro_noise);
  dbl("noise.accelerometer", &SimParameters::accelerometer_noise);
  dbl("noise.angles", &SimParameters::angles_noise);
  dbl("noise.encoder", &SimParameters::encoder_noise);
  dbl("noise.encoder_resolution", &SimParameters::encoder_resolution);
  dbl("noise.fsr", &SimParameters::fsr_noise);
  s["noise.seed"] = [](SimParameters& p, const std::string& v) {
    try {
      std::size_t used = 0;
      p.seed = std::stoull(v, &used);
      if (used != v.size()) throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw std::invalid_argument("SimParameters: noise.seed must be a non-negative integer");
    }
  };
  dbl("fsr.saturation", &SimParameters::fsr_saturation);
  dbl("contact.friction", &SimParameters::friction);
  dbl("contact.timeconst", &SimParameters::contact_timeconst);
  dbl("contact.dampratio", &SimParameters::contact_dampratio);
  dbl("contact.threshold", &SimParameters::contact_threshold);
  dbl("robot.settle_time", &SimParameters::settle_time);
  dbl("robot.fall_tilt", &SimParameters::fall_tilt);
  s["solver.type"] = [](SimParameters& p, const std::string& v) {
    if (!parseSolverType(v, p.solver.type))
      throw std::invalid_argument("SimParameters: solver.type must be newton, cg or pgs (got \"" + v + "\")");
  };
  s["solver.iterations"] = [](SimParameters& p, const std::string& v) {
    const double x = toDouble("solver.iterations", v);
    if (x != std::floor(x) || std::fabs(x) > 1e6)
      throw std::invalid_argument("SimParameters: solver.iterations must be an integer");
    p.solver.iterations = static_cast<int>(x);
  };
  s["solver.tolerance"] = [](SimParameters& p, const std::string& v) {
    p.solver.tolerance = toDouble("solver.tolerance", v);
  };
  s["solver.warmstart"] = [](SimParameters& p, const std::string& v) {
    const double x = toDouble("solver.warmstart", v);
    if (x != 0.0 && x != 1.0) throw std::invalid_argument("SimParameters: solver.warmstart must be 0 or 1");
    p.solver.warmstart = x != 0.0;
  };
  s["solver.jacobian"] = [](SimParameters& p, const std::string& v) {
    std::string w = v;
    while (!w.empty() && std::isspace(static_cast<unsigned char>(w.back()))) w.pop_back();
    if (w == "dense") p.solver.jacobian = SolverParameters::Jacobian::Dense;
    else if (w == "sparse") p.solver.jacobian = SolverParameters::Jacobian::Sparse;
    else if (w == "auto") p.solver.jacobian = SolverParameters::Jacobian::Auto;
    else throw std::invalid_argument("SimParameters: solver.jacobian must be dense, sparse or auto (got \"" + v + "\")");
  };
  s["runtime.snapshots"] = [](SimParameters& p, const std::string& v) {
    const double x = toDouble("runtime.snapshots", v);
    if (x != 0.0 && x != 1.0) throw std::invalid_argument("SimParameters: runtime.snapshots must be 0 or 1");
    p.snapshots = x != 0.0;
  };
  return s;
}

}  // namespace

const char* solverTypeName(SolverParameters::Type t) noexcept {
  switch (t) {
    case SolverParameters::Type::PGS: return "pgs";
    case SolverParameters::Type::CG: return "cg";
    case SolverParameters::Type::Newton: return "newton";
  }
  return "?";
}

bool parseSolverType(const std::string& name, SolverParameters::Type& out) noexcept {
  std::string v = name;
  while (!v.empty() && std::isspace(static_cast<unsigned char>(v.back()))) v.pop_back();
  for (SolverParameters::Type t : {SolverParameters::Type::PGS, SolverParameters::Type::CG, SolverParameters::Type::Newton})
    if (v == solverTypeName(t)) {
      out = t;
      return true;
    }
  return false;
}

SimParameters SimParameters::noiseless() const {
  SimParameters p = *this;
  p.gyro_noise = p.accelerometer_noise = p.angles_noise = p.encoder_noise = 0.0;
  p.encoder_resolution = 0.0;
  p.fsr_noise = 0.0;
  return p;
}

void validate(const SimParameters& p) {
  require(p.physics_dt > 0.0 && p.physics_dt <= 0.005, "timing.physics_dt", "in (0, 0.005] s", p.physics_dt);
  require(p.control_period >= p.physics_dt && p.control_period <= 1.0, "timing.control_period",
          "in [physics_dt, 1] s", p.control_period);
  const double ratio = p.control_period / p.physics_dt;
  require(std::fabs(ratio - std::round(ratio)) < 1e-6 * ratio, "timing.control_period",
          "an integer multiple of physics_dt", p.control_period);
  require(p.sensor_delay_cycles >= 0 && p.sensor_delay_cycles <= 31, "timing.sensor_delay_cycles",
          "in [0, 31]", p.sensor_delay_cycles);
  require(p.delay_cycles >= 1 + p.sensor_delay_cycles && p.delay_cycles <= 32, "timing.delay_cycles",
          ">= 1 + sensor_delay_cycles and <= 32", p.delay_cycles);
  validateGroup(p.head, "servo_head");
  validateGroup(p.shoulder, "servo_shoulder");
  validateGroup(p.elbow, "servo_elbow");
  validateGroup(p.wrist, "servo_wrist");
  validateGroup(p.hand, "servo_hand");
  validateGroup(p.hip_yaw_pitch, "servo_hip_yaw_pitch");
  validateGroup(p.hip_roll, "servo_hip_roll");
  validateGroup(p.hip_pitch, "servo_hip_pitch");
  validateGroup(p.knee_pitch, "servo_knee_pitch");
  validateGroup(p.ankle_pitch, "servo_ankle_pitch");
  validateGroup(p.ankle_roll, "servo_ankle_roll");
  require(p.gyro_noise >= 0.0, "noise.gyro", ">= 0", p.gyro_noise);
  require(p.accelerometer_noise >= 0.0, "noise.accelerometer", ">= 0", p.accelerometer_noise);
  require(p.angles_noise >= 0.0, "noise.angles", ">= 0", p.angles_noise);
  require(p.encoder_noise >= 0.0, "noise.encoder", ">= 0", p.encoder_noise);
  require(p.encoder_resolution >= 0.0, "noise.encoder_resolution", ">= 0", p.encoder_resolution);
  require(p.fsr_noise >= 0.0, "noise.fsr", ">= 0", p.fsr_noise);
  require(p.fsr_saturation == p.fsr_saturation, "fsr.saturation", "a number", p.fsr_saturation);
  require(p.friction > 0.0 && p.friction <= 10.0, "contact.friction", "in (0, 10]", p.friction);
  require(p.contact_timeconst >= 2.0 * p.physics_dt, "contact.timeconst", ">= 2 * physics_dt",
          p.contact_timeconst);
  require(p.contact_dampratio > 0.0, "contact.dampratio", "> 0", p.contact_dampratio);
  require(p.contact_threshold >= 0.0, "contact.threshold", ">= 0", p.contact_threshold);
  require(p.settle_time >= 0.0 && p.settle_time <= 100.0, "robot.settle_time", "in [0, 100] s", p.settle_time);
  require(p.fall_tilt > 0.0 && p.fall_tilt < M_PI, "robot.fall_tilt", "in (0, pi) rad", p.fall_tilt);
  const int type = static_cast<int>(p.solver.type);
  require(type >= 0 && type <= 2, "solver.type", "newton, cg or pgs", type);
  require(p.solver.iterations >= 1 && p.solver.iterations <= 1000, "solver.iterations", "in [1, 1000]",
          p.solver.iterations);
  const int jac = static_cast<int>(p.solver.jacobian);
  require(jac >= 0 && jac <= 2, "solver.jacobian", "dense, sparse or auto", jac);
  require(p.solver.tolerance >= 0.0 && p.solver.tolerance < 1.0, "solver.tolerance", "in [0, 1)", p.solver.tolerance);
}

SimParameters parseSimParameters(std::istream& in) {
  boost::property_tree::ptree tree;
  try {
    boost::property_tree::ini_parser::read_ini(in, tree);
  } catch (const boost::property_tree::ini_parser_error& e) {
    throw std::invalid_argument(std::string("SimParameters: ini syntax error: ") + e.what());
  }
  static const std::map<std::string, Setter> table = setters();
  SimParameters p;
  for (const auto& [section, keys] : tree) {
    if (keys.empty() && !keys.data().empty())
      throw std::invalid_argument("SimParameters: key \"" + section + "\" outside a section");
    for (const auto& [key, value] : keys) {
      const std::string full = section + "." + key;
      const auto it = table.find(full);
      if (it == table.end()) throw std::invalid_argument("SimParameters: unknown parameter \"" + full + "\"");
      it->second(p, value.data());
    }
  }
  return p;
}

SimParameters loadSimParameters(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("SimParameters: cannot read \"" + path + "\"");
  SimParameters p;
  try {
    p = parseSimParameters(in);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(e.what()) + " in \"" + path + "\"");
  }
  validate(p);
  return p;
}

std::string defaultParametersPath() {
  const char* env = std::getenv("NAOWALK_SIM_PARAMETERS");
  return env && *env ? std::string(env) : std::string(NAOWALK_SIM_PARAMETERS_PATH);
}

}  // namespace naowalk::sim
