// The README's parameter reference lists every engine parameter (names from visitParameters), and
// the visitor reaches every field it names (writing through it changes the struct).
#include "check.hpp"
#include "naowalk/walking_engine.hpp"

#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>

using namespace naowalk;

TEST_CASE(readme_lists_every_parameter) {
  std::ifstream in("../README.md");  // tests run in test/
  CHECK(in.good());
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string readme = ss.str();
  WalkingEngine::Parameters p;
  int count = 0;
  visitParameters(p, [&](const char* name, auto&, const char*, const char*) {
    ++count;
    const std::string cell = std::string("| `") + name + "` |";
    if (readme.find(cell) == std::string::npos)
      ::naowalk::test::fail(__FILE__, __LINE__, std::string("README.md lacks parameter ") + name);
  });
  CHECK_GE(count, 20);
}

TEST_CASE(visitor_names_are_unique_and_reach_the_fields) {
  WalkingEngine::Parameters p;
  std::set<std::string> names;
  visitParameters(p, [&](const char* name, auto& value, const char*, const char*) {
    CHECK(names.insert(name).second);
    using V = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<V, double>) value = 1234.5;
    else value = 77;
  });
  CHECK_EQ(p.mpc.r_over_q, 1234.5);
  CHECK_EQ(p.planner.step_duration, 1234.5);
  CHECK_EQ(p.mpc.horizon, 77);
  CHECK_EQ(p.com_placement_iterations, 77);
}

NAOWALK_TEST_MAIN()
