// Config — every engine and module parameter of naowalk-module in one INI file, parsed by
// Boost.PropertyTree's INI parser (no hand-written parser). Names come from naowalk::visitParameters
// (engine) and visitModuleParameters (module), so the file, the `config NAME VALUE` control command and
// the documentation cannot drift apart.
//
//   [engine]                 ; WalkingEngine::Parameters by dotted name
//   cycle_time = 0.01
//   mpc.r_over_q = 1e-7
//   balance = full           ; open | avc | timing | both | full
//   [module]                 ; LocomotionModule::Parameters
//   ramp_time = 1.0
//   [control]                ; ControlEndpoint::Parameters
//   max_line_length = 256
//   [run]                    ; defaults for the command line (the command line wins)
//   device = /tmp/robocup
//   control = /tmp/naowalk-control
//   control_port = 0
//   log =
//
// Every key is optional (defaults apply); an unknown section or key, a value that does not parse
// (numbers must parse completely and be finite; integers integral; booleans true/false/1/0/yes/no/on/off)
// is an error naming the section, key and value. Range checks are the components' own: the loader
// constructs nothing, the constructors validate.
#pragma once

#include "naowalk/module/control_endpoint.hpp"
#include "naowalk/module/locomotion_module.hpp"
#include "naowalk/walking_engine.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace naowalk::module {

struct ModuleConfig {
  WalkingEngine::Parameters engine;
  LocomotionModule::Parameters module;
  ControlEndpoint::Parameters control;
  std::string device = "/tmp/robocup";  ///< [run] device
  std::string control_path;             ///< [run] control (UNIX socket; empty: none)
  int control_port = 0;                 ///< [run] control_port (TCP on 127.0.0.1; 0: none)
  std::string log_path;                 ///< [run] log (empty: no log)
  /// [engine] balance was given in the text (a tool whose own input also names a configuration, such as a
  /// naowalk-sim scenario, lets the file override it only then).
  bool balance_set = false;
};

/// Parse INI text on top of `config` (keys not in the text keep their values). Throws
/// std::invalid_argument with "<source>: [section] key: reason" on any problem.
void applyConfigText(const std::string& ini_text, ModuleConfig& config, const std::string& source = "config");
/// Read a file and applyConfigText it. Throws std::runtime_error if the file cannot be read.
ModuleConfig loadConfigFile(const std::string& path);
/// The files in order on top of `base`, each applied on top of the ones before it: a robot's own file (a worn
/// robot's tools/robot/worn-joints.ini) after the platform's (tools/robot/v6.ini). Throws as loadConfigFile.
ModuleConfig loadConfigFiles(const std::vector<std::string>& paths, const ModuleConfig& base = ModuleConfig{});
/// The full configuration as INI text (every key, with unit and meaning as comments); parses back to itself.
std::string configToIni(const ModuleConfig& config);

}  // namespace naowalk::module
