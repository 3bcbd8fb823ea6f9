// libFuzzer harness: the parameter-file loader (applyConfigText, config.hpp) on arbitrary text.
//
// The loader either returns valid parameters or a clean error:
//   * the only exception it may throw is std::invalid_argument, whose message starts with the source name
//     (anything else — boost::property_tree errors, std::out_of_range, ... — escapes to libFuzzer, which
//     reports it as a crash), and then the configuration it was given is unchanged (all-or-nothing);
//   * on success every parameter is finite, integers are integral (by type), control_port is a port, and
//     the configuration dumped with configToIni parses back to exactly the same dump;
//   * the components' own validators accept the result or reject it with std::invalid_argument.
// loadConfigFile is a file read around applyConfigText; the harness stays in memory (no I/O per input).
#include "fuzz_common.hpp"

#include "naowalk/module/config.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>

using namespace naowalk;
using namespace naowalk::module;

namespace {

struct FiniteCheck {
  bool ok = true;
  template <class T>
  void operator()(const char*, T& v, const char*, const char*) {
    if constexpr (std::is_floating_point_v<T>) ok = ok && std::isfinite(v);
  }
};

/// A configuration unlike the defaults, so "unchanged after an error" cannot pass by accident.
ModuleConfig startingConfig() {
  ModuleConfig c;
  c.engine.cycle_time = 0.012;
  c.module.ramp_time = 0.75;
  c.control.max_clients = 3;
  c.device = "/tmp/fuzz-device";
  c.log_path = "/tmp/fuzz.nwlog";
  return c;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t n) {
  const std::string text(reinterpret_cast<const char*>(data), n);
  ModuleConfig c = startingConfig();
  const std::string before = configToIni(c);
  try {
    applyConfigText(text, c, "fuzz.ini");
  } catch (const std::invalid_argument& e) {
    FUZZ_REQUIRE(std::string(e.what()).rfind("fuzz.ini: ", 0) == 0);
    FUZZ_REQUIRE(configToIni(c) == before);
    return 0;
  }

  FiniteCheck finite;
  visitParameters(c.engine, finite);
  visitModuleParameters(c.module, finite);
  FUZZ_REQUIRE(finite.ok);
  FUZZ_REQUIRE(c.control_port >= 0 && c.control_port <= 65535);

  // Round trip: the dump is a complete, loadable description of the configuration.
  const std::string dump = configToIni(c);
  ModuleConfig d;
  try {
    applyConfigText(dump, d, "dump");
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "the dump of a loaded configuration does not load: %s\n", e.what());
    FUZZ_REQUIRE(false);
  }
  FUZZ_REQUIRE(configToIni(d) == dump);

  // Range checks are the components'; they must decide cleanly on whatever the loader let through.
  try {
    validate(c.module);
  } catch (const std::invalid_argument&) {
  }
  try {
    validate(c.control);
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
