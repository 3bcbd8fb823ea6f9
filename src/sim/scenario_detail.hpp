// What the scenario files share (internal to src/sim, not installed): scenario_library.cpp,
// scenario_file.cpp, scenario_runner.cpp, scenario_outputs.cpp implement naowalk/sim/scenario.hpp.
#pragma once

#include "naowalk/sim/scenario.hpp"

#include <string>

namespace naowalk::sim::detail {

/// The JSON / trace name of a push direction ("left", "support", "swing", "forward", "backward").
const char* directionName(PushSpec::Direction d);

/// The limits every scenario must meet, built-in or from a file; throws std::invalid_argument naming
/// `source` and the key.
void checkScenario(const Scenario& s, const std::string& source);

}  // namespace naowalk::sim::detail
