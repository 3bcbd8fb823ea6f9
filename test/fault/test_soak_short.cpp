// The soak in small (issue 7; the hour-long one is tools/soak.sh): 2 minutes of simulated time, lock-step, random
// walking on the spot, velocity requests and pauses, sub-envelope lateral and sagittal pushes, random control-
// endpoint traffic. Zero falls, zero missed answers, no NaN / out-of-limit command, the log complete.
#include "fault_support.hpp"

using namespace faulttest;

TEST_CASE(two_minutes_of_random_walking_pushes_and_control_traffic) {
  const Scenario s = soakScenario(120.0, 2);
  CHECK_GE(s.pushes.size(), 10u);
  CHECK_GE(s.events.size(), 6u);
  RunOptions o = options();
  o.control_traffic_period = 0.01;
  std::uint64_t rows = 0;
  o.on_row = [&](const TraceRow&) { ++rows; };
  const Run r = run(s, "soak-short", o);
  checkInvariants(r);  // finite, in-limit commands; every packet answered; log complete
  CHECK_EQ(rows, 12000u);
  CHECK(!r.result.fell);
  CHECK_EQ(r.result.module_status.falls, 0u);
  CHECK_EQ(r.result.missed_answers, 0u);
  CHECK_GT(r.result.control_lines, 100u);
  CHECK_EQ(r.result.control_failures, 0u);
  std::printf("  %zu pushes, %llu control lines, VmRSS %ld -> %ld kB\n", r.result.pushes.size(),
              (unsigned long long)r.result.control_lines, r.result.rss_start_kb, r.result.rss_end_kb);
}

TEST_CASE(the_soak_scenario_is_reproducible_and_below_the_envelope) {
  const Scenario a = soakScenario(600.0, 5), b = soakScenario(600.0, 5), c = soakScenario(600.0, 6);
  CHECK_EQ(a.pushes.size(), b.pushes.size());
  CHECK(a.pushes.size() != c.pushes.size() || a.pushes.front().impulse != c.pushes.front().impulse);
  int lateral = 0, sagittal = 0;
  for (std::size_t i = 0; i < a.pushes.size(); ++i) {
    CHECK_EQ(a.pushes[i].impulse, b.pushes[i].impulse);
    CHECK_LE(std::fabs(a.pushes[i].impulse), 0.8);  // below the open-loop envelope (1.16 N s at its weakest)
    CHECK_GE(std::fabs(a.pushes[i].impulse), 0.3);
    if (i > 0) CHECK_GE(a.pushes[i].time - a.pushes[i - 1].time, 6.0);
    (a.pushes[i].direction == PushSpec::Direction::Forward ? sagittal : lateral)++;
  }
  CHECK_GT(lateral, 5);
  CHECK_GT(sagittal, 5);
}

NAOWALK_TEST_MAIN()
