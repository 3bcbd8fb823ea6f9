// The push envelope's run list and outputs (issue 14 item 2; experiments.hpp): conditions, directions and
// configurations in their fixed order, refused options, envelope.json's layout and envelope.md's ratios on a
// synthetic envelope. No simulation (the sweep itself: test/sim/sweep-shards.sh).
#include "check.hpp"

#include "../../src/sim/experiments.hpp"

#include <cmath>
#include <string>

using namespace naowalk;
using namespace naowalk::sim;

namespace {

EnvelopeCell cell(const std::string& condition, const std::string& configuration, const std::string& direction,
                  double phase, double impulse) {
  EnvelopeCell c;
  c.condition = condition;
  c.configuration = configuration;
  c.direction = direction;
  c.phase_s = phase;
  c.max_impulse_ns = impulse;
  return c;
}

}  // namespace

TEST_CASE(the_default_run_list_covers_every_condition_direction_and_configuration) {
  const EnvelopeOptions o;
  const std::vector<EnvelopeTask> t = envelopeTasks(o);
  CHECK_EQ(t.size(), std::size_t{4 + 2 * 4 * kBalanceModes.size() * 5});
  // The first condition's first direction: the fixed pose (no condition), then open at each phase.
  CHECK_EQ(t[0].configuration, std::string("fixed"));
  CHECK(t[0].condition.name.empty());
  CHECK(t[0].direction == LoopPush::Direction::Support);
  CHECK_EQ(t[1].configuration, std::string("open"));
  CHECK_EQ(t[1].condition.name, std::string("spot"));
  CHECK_NEAR(t[1].condition.earliest, kSpotConditionEarliest, 0.0);
  int fixed = 0, walking = 0;
  for (const EnvelopeTask& k : t) {
    if (k.configuration == "fixed") ++fixed;
    if (k.condition.name == "walk_0.2") {
      ++walking;
      CHECK_NEAR(k.condition.vx, 0.2, 0.0);
      CHECK_NEAR(k.condition.earliest, kWalkConditionEarliest, 0.0);
    }
    if (k.configuration == "full") CHECK(k.condition.name == "spot" || k.condition.name == "walk_0.2");
  }
  CHECK_EQ(fixed, 4);  // once per direction: it does not depend on the condition
  CHECK_EQ(walking, static_cast<int>(4 * kBalanceModes.size() * 5));
  CHECK(t.back().direction == LoopPush::Direction::Backward);
  CHECK_EQ(t.back().configuration, std::string("full"));
}

TEST_CASE(conditions_are_parsed_and_bad_options_refused) {
  const EnvelopeCondition w = parseEnvelopeCondition("walk_0.20");
  CHECK_EQ(w.name, std::string("walk_0.2"));  // one name for one condition
  CHECK_NEAR(w.vx, 0.2, 1e-12);
  CHECK_EQ(parseEnvelopeCondition("spot").vx, 0.0);
  for (const char* bad : {"walk_", "walk_x", "walk_0.2x", "walk_0.6", "walk_-0.1", "run", ""})
    CHECK_THROWS_WITH(parseEnvelopeCondition(bad), std::invalid_argument, "--conditions");
  EnvelopeOptions o;
  o.directions = {LoopPush::Direction::Left};
  CHECK_THROWS_WITH(envelopeTasks(o), std::invalid_argument, "left is not an envelope direction");
  o = EnvelopeOptions{};
  o.directions = {LoopPush::Direction::Forward, LoopPush::Direction::Forward};
  CHECK_THROWS_WITH(envelopeTasks(o), std::invalid_argument, "forward is given twice");
  o = EnvelopeOptions{};
  o.conditions = {parseEnvelopeCondition("spot"), parseEnvelopeCondition("spot")};
  CHECK_THROWS_WITH(envelopeTasks(o), std::invalid_argument, "spot is given twice");
  o = EnvelopeOptions{};
  o.conditions.clear();
  CHECK_THROWS_WITH(envelopeTasks(o), std::invalid_argument, "conditions: give at least one");
}

TEST_CASE(envelope_json_nests_condition_configuration_direction_phase) {
  Envelope e;
  e.cells = {cell("", "fixed", "support", 0.0, 3.0),      cell("", "fixed", "forward", 0.0, 2.0),
             cell("spot", "open", "support", 0.1, 1.5),    cell("spot", "full", "support", 0.1, 3.0),
             cell("spot", "open", "forward", 0.1, 1.0),    cell("spot", "full", "forward", 0.1, 1.5),
             cell("walk_0.2", "open", "support", 0.1, 1.0), cell("walk_0.2", "full", "support", 0.1, 2.0),
             cell("walk_0.2", "open", "forward", 0.1, 0.5), cell("walk_0.2", "full", "forward", 0.1, 1.0)};
  CHECK_EQ(envelopeJson(e), std::string("{\n"
                                        " \"spot\": {\n"
                                        "  \"fixed\": {\"support\": {\"0.00\": 3}, \"forward\": {\"0.00\": 2}},\n"
                                        "  \"open\": {\"support\": {\"0.10\": 1.5}, \"forward\": {\"0.10\": 1}},\n"
                                        "  \"full\": {\"support\": {\"0.10\": 3}, \"forward\": {\"0.10\": 1.5}}\n"
                                        " },\n"
                                        " \"walk_0.2\": {\n"
                                        "  \"fixed\": {\"support\": {\"0.00\": 3}, \"forward\": {\"0.00\": 2}},\n"
                                        "  \"open\": {\"support\": {\"0.10\": 1}, \"forward\": {\"0.10\": 0.5}},\n"
                                        "  \"full\": {\"support\": {\"0.10\": 2}, \"forward\": {\"0.10\": 1}}\n"
                                        " }\n"
                                        "}\n"));
  // The fixed pose counts under every condition; the others only under their own.
  CHECK_NEAR(e.mean("fixed", "forward", "walk_0.2"), 2.0, 1e-12);
  CHECK_NEAR(e.mean("open", "", "spot"), 1.25, 1e-12);
  CHECK_NEAR(envelopeRatio(e, "full", "walk_0.2"), 2.0, 1e-12);
  CHECK_NEAR(envelopeRatio(e, "full", "spot", "forward"), 1.5, 1e-12);
  const std::string md = envelopeMarkdown(e);
  CHECK(md.find("### spot") != std::string::npos);
  CHECK(md.find("### walk_0.2") != std::string::npos);
  CHECK(md.find("| full | forward | 1.50 | 1.50 |") != std::string::npos);
  // mean / fixed: spot full support 3 / 3, forward 1.5 / 2, all 2.25 / 2.5.
  CHECK(md.find("| full | 1.00 | 0.75 | 0.90 |") != std::string::npos);
  CHECK(md.find("full / open (mean over phases and directions): 2.00; support: 2.00; forward: 2.00") !=
        std::string::npos);
}

TEST_CASE(a_walk_that_falls_before_the_push_has_no_envelope) {
  Envelope e;
  e.cells = {cell("", "fixed", "support", 0.0, 3.0), cell("walk_0.2", "open", "support", 0.1, 1.0),
             cell("walk_0.2", "timing", "support", 0.1, 0.0)};
  e.cells.back().fell_unpushed = true;
  CHECK(envelopeJson(e).find("\"timing\": {\"support\": {\"0.10\": null}}") != std::string::npos);
  CHECK(std::isnan(e.mean("timing", "", "walk_0.2")));  // left out of the means: none left
  const std::string md = envelopeMarkdown(e);
  CHECK(md.find("| timing | support | fell | – |") != std::string::npos);
  CHECK(md.find("fell: the robot fell before the push") != std::string::npos);
  CHECK(md.find("| timing | – |") != std::string::npos);  // no ratio to the fixed pose
}

NAOWALK_TEST_MAIN()
