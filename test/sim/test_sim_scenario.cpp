// The closed loop: the simulated Nao serving the LoLA socket to the real locomotion module (in-process, the
// same socket code as on the robot). Walking on the spot for 30 s in lock-step stays up with every packet
// answered; lock-step reruns are bit-identical; a too-strong push ends with "fell": true in metrics.json while
// a mild one does not; pushes after a support exchange land at the requested phase; scenario files parse.
#include "check.hpp"

#if NAOWALK_SIM_HAS_SERVER
#include "naowalk/sim/scenario.hpp"

#include "../../src/sim/property_tree_json.hpp"  // Boost's JSON parser without the placeholder message

#include <boost/property_tree/ptree.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

using namespace naowalk;
using namespace naowalk::sim;

namespace {

RunOptions options() {
  RunOptions o;
  o.sim = loadSimParameters(defaultParametersPath());  // the documented defaults, noise on
  return o;
}

std::vector<double> flatten(const RunResult& r) {
  std::vector<double> v;
  for (const TraceRow& w : r.trace) {
    v.insert(v.end(), {w.time, w.com.x(), w.com.y(), w.com.z(), w.com_velocity.x(), w.com_velocity.y(), w.zmp.x(),
                       w.zmp.y(), w.com_cmd.x(), w.com_cmd.y(), w.torso_roll, w.torso_pitch, w.roll_rate, w.gyro_x,
                       w.sole_roll[0], w.sole_roll[1], w.foot_force[0], w.foot_force[1], w.time_to_exchange,
                       w.dt_s_min, w.delay, w.sole_angle, w.avc_offset, w.push_force,
                       static_cast<double>(w.support), static_cast<double>(w.module_state),
                       static_cast<double>(w.telemetry)});
    v.insert(v.end(), w.command.begin(), w.command.end());
  }
  return v;
}

bool bitIdentical(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

boost::property_tree::ptree metricsOf(const RunResult& r) {
  std::stringstream s;
  writeMetricsJson(r, s);
  boost::property_tree::ptree t;
  boost::property_tree::read_json(s, t);
  return t;
}

/// A number as metrics.json writes it (%.9g).
std::string jsonText(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

Scenario pushedWalk(double impulse, BalanceMode mode) {
  Scenario s = builtinScenario("walk-on-spot");
  s.balance = mode;
  s.seconds = 5.0;
  PushSpec p;
  p.impulse = impulse;
  p.time = 2.5;
  s.pushes.push_back(p);
  return s;
}

}  // namespace

TEST_CASE(module_walks_on_the_spot_for_30_s_in_lock_step) {
  Scenario s = builtinScenario("walk-on-spot");
  s.seconds = 30.0;
  const RunResult r = runScenario(s, options());
  std::printf("walk on the spot 30 s: fell %d, %llu cycles, %llu answered by the module, %zu exchanges, "
              "%.1fx real time (closed loop, lock-step)\n",
              r.fell, static_cast<unsigned long long>(r.cycles), static_cast<unsigned long long>(r.module_cycles),
              r.exchanges.size(), r.realtimeFactor());
  CHECK(!r.fell);
  CHECK_NEAR(r.sim_seconds, 30.0, 1e-6);
  CHECK_EQ(r.trace.size(), 3000u);
  // Every packet answered: none missed at the device, none held by the module's watchdog.
  CHECK_EQ(r.missed_answers, 0u);
  CHECK_EQ(r.bad_answers, 0u);
  CHECK_EQ(r.module_watchdog, 0u);
  CHECK_EQ(r.module_cycles, r.cycles);
  CHECK(r.final_state == "walking");
  // The gait really steps: 0.25 s steps (paper §5), both feet leave the floor.
  CHECK_GE(r.exchanges.size(), 116u);
  CHECK_LE(r.exchanges.size(), 121u);
  double min_force[2] = {1e9, 1e9};
  for (const TraceRow& w : r.trace)
    if (w.time > 1.0)
      for (int f = 0; f < 2; ++f) min_force[f] = std::min(min_force[f], w.foot_force[f]);
  // Open loop on the calibrated joints (issue 12) the swing sole keeps ~3.4 N of the 52 N weight (its toe
  // scrapes: the 15 mm commanded lift arrives as a few mm through the joints' filter and play; the field walk,
  // issue 13, raises it); rigid servos: < 1 N.
  CHECK_LT(min_force[0], 5.0);
  CHECK_LT(min_force[1], 5.0);
  for (const TraceRow& w : r.trace) CHECK(w.telemetry);
  const auto m = metricsOf(r);
  CHECK(m.get<std::string>("fell") == "false");
  CHECK_NEAR(m.get<double>("mean_step_duration_s"), 0.25, 0.005);
}

// trace.csv's columns (README "The simulated Nao"): pinned here, with the ground-truth torso pose in the odometry
// frame at t = 0 (issue 13). Walking forward at 0.05 m/s the torso starts at 0 and moves as far as the CoM does
// (the trace's world frame starts aligned with the robot, so both are along x).
TEST_CASE(trace_csv_columns_and_the_ground_truth_torso_pose) {
  Scenario s = builtinScenario("walk");
  s.seconds = 4.0;
  const RunResult r = runScenario(s, options());
  std::ostringstream csv;
  writeTraceCsv(r, csv);
  const std::string text = csv.str();
  const std::string header = text.substr(0, text.find('\n'));
  CHECK(header.rfind("time,com_x,com_y,com_z,com_vy,zmp_x,zmp_y,com_cmd_x,com_cmd_y,zmp_ref_x,zmp_ref_y,torso_roll,"
                     "torso_pitch,torso_x,torso_y,torso_yaw,roll_rate,gyro_x,sole_roll_l,sole_roll_r,force_l,force_r,"
                     "support,time_to_exchange,dt_s_min,delay,delay_reason,step_stretch,sole_angle,avc_offset,exchange,"
                     "push_force,module_state,telemetry,fallen,q_HeadYaw,",
                     0) == 0);
  CHECK(!r.fell);
  if (r.trace.empty()) return;
  const TraceRow& a = r.trace.front();
  const TraceRow& b = r.trace.back();
  CHECK_EQ(a.torso.x, 0.0);
  CHECK_EQ(a.torso.y, 0.0);
  CHECK_EQ(a.torso.theta, 0.0);
  const double walked = b.torso.x;
  std::printf("walk 0.05 m/s, 4 s: torso (%.4f, %.4f, %.4f), CoM moved %.4f m\n", b.torso.x, b.torso.y,
              b.torso.theta, b.com.x() - a.com.x());
  // Requested 0.05 m/s for ~3.5 s after the start delay; on today's walk the robot covers 0.03 m (issue 13).
  CHECK_GT(walked, 0.01);
  CHECK_NEAR(walked, b.com.x() - a.com.x(), 0.005);  // the world frame starts aligned with the robot
  CHECK_LT(std::fabs(b.torso.theta), 0.2);

  // metrics.json: the ground truth at the end next to the module's odometry, and what they differ by.
  const auto m = metricsOf(r);
  CHECK_EQ(m.get<double>("torso_end.x"), std::stod(jsonText(b.torso.x)));
  CHECK_EQ(m.get<int>("requests"), 1);  // the walk's one move request
  CHECK_EQ(m.get<int>("falls"), 0);
  CHECK_NEAR(m.get<double>("applied_request.vx"), 0.05, 1e-9);  // inside the speed region: as asked
  CHECK_EQ(m.get<double>("applied_request.vtheta"), 0.0);
  const Pose2 moved = r.odometry_start.relative(r.odometry_end);
  CHECK(r.has_odometry);
  CHECK_LT(std::fabs(r.odometry_start.x) + std::fabs(r.odometry_start.y), 0.02);  // the engine starts at its origin
  CHECK_GT(moved.x, 0.05);  // the engine believes it walked what it was asked to (0.05 m/s for ~3.5 s)
  CHECK_NEAR(m.get<double>("odometry_error_end.x"), moved.x - b.torso.x, 1e-6);
  CHECK_NEAR(m.get<double>("odometry_error_end.distance"), std::hypot(moved.x - b.torso.x, moved.y - b.torso.y), 1e-6);
  CHECK_NEAR(m.get<double>("odometry_end.theta"), r.odometry_end.theta, 1e-6);
  std::printf("odometry %.4f %.4f %.4f -> %.4f %.4f %.4f; error at the end %.4f m\n", r.odometry_start.x,
              r.odometry_start.y, r.odometry_start.theta, r.odometry_end.x, r.odometry_end.y, r.odometry_end.theta,
              m.get<double>("odometry_error_end.distance"));
}

TEST_CASE(metrics_report_the_request_as_the_planner_applied_it) {
  // Forward 0.2 with 1.5 rad/s lies outside the p = 1 speed region (0.2 / 0.4 + 1.5 / 2 = 1.25): the planner walks
  // it scaled by 1 / 1.25, and metrics.json says so (tools/experiments/turning.sh reads it).
  Scenario s = builtinScenario("walk");
  s.seconds = 1.0;
  s.events.front().vx = 0.2;
  s.events.front().vtheta = 1.5;
  const auto m = metricsOf(runScenario(s, options()));
  CHECK_NEAR(m.get<double>("applied_request.vx"), 0.16, 1e-9);
  CHECK_NEAR(m.get<double>("applied_request.vy"), 0.0, 1e-9);
  CHECK_NEAR(m.get<double>("applied_request.vtheta"), 1.2, 1e-9);
}

TEST_CASE(lock_step_reruns_are_bit_identical) {
  const Scenario s = pushedWalk(1.0, BalanceMode::Both);
  const RunResult a = runScenario(s, options());
  const RunResult b = runScenario(s, options());
  CHECK_EQ(a.trace.size(), 500u);
  CHECK(bitIdentical(flatten(a), flatten(b)));
  CHECK_EQ(a.exchanges.size(), b.exchanges.size());
  // The comparison can fail: another noise seed changes the trace.
  RunOptions o = options();
  o.sim.seed = 2;
  const RunResult c = runScenario(s, o);
  CHECK(!bitIdentical(flatten(a), flatten(c)));
}

TEST_CASE(a_too_strong_push_ends_with_fell_true_in_metrics) {
  const RunResult strong = runScenario(pushedWalk(5.0, BalanceMode::Open), options());
  const auto m = metricsOf(strong);
  CHECK(m.get<std::string>("fell") == "true");
  CHECK_GT(m.get<double>("fall_time_s"), 2.5);
  CHECK_LT(m.get<double>("fall_time_s"), 4.0);
  CHECK_NEAR(m.get<double>("push_impulse_ns"), 5.0, 1e-9);
  CHECK(m.get<std::string>("scenario") == "walk-on-spot");
  CHECK(m.get<std::string>("configuration") == "open");
  // The run stops stop_after_fall (1 s) after the fall.
  CHECK_NEAR(strong.sim_seconds, strong.fall_time + 1.0, 0.02);
  // The same scenario with a mild push stays up: the metric is not constant.
  const RunResult mild = runScenario(pushedWalk(0.5, BalanceMode::Open), options());
  const auto n = metricsOf(mild);
  CHECK(n.get<std::string>("fell") == "false");
  CHECK(n.get<std::string>("fall_time_s") == "null");
  // The push was applied: 0.1 s of +5 N (0.5 N·s toward the left) in the trace.
  int pushed = 0;
  for (const TraceRow& w : mild.trace)
    if (w.push_force != 0.0) {
      ++pushed;
      CHECK_NEAR(w.push_force, 5.0, 1e-9);
    }
  CHECK_EQ(pushed, 10);
}

TEST_CASE(fixed_pose_push_stand_tips_and_falls_above_the_threshold) {
  Scenario s = builtinScenario("push-stand");
  s.pushes.front().impulse = 1.0;
  const RunResult mild = runScenario(s, options());
  CHECK(!mild.fell);
  CHECK_EQ(mild.missed_answers, 0u);
  // 1 N·s to the left rocks the robot onto the left sole's outer edge (its right foot lifts a little).
  double max_left_roll = 0.0;
  for (const TraceRow& w : mild.trace) max_left_roll = std::max(max_left_roll, std::fabs(w.sole_roll[0]));
  CHECK_GT(max_left_roll, 0.005);
  s.pushes.front().impulse = -6.0;
  const RunResult strong = runScenario(s, options());
  CHECK(strong.fell);
}

TEST_CASE(push_after_a_support_exchange_lands_at_the_phase) {
  Scenario s = builtinScenario("walk-on-spot");
  s.seconds = 3.0;
  PushSpec p;
  p.impulse = 0.3;
  p.time = 1.5;
  p.after_exchange = true;
  p.phase = 0.05;
  p.direction = PushSpec::Direction::Support;
  s.pushes.push_back(p);
  const RunResult r = runScenario(s, options());
  CHECK_EQ(r.pushes.size(), 1u);
  if (r.pushes.empty()) return;
  double exchange = -1.0;
  for (double e : r.exchanges)
    if (e >= 1.5 - 1e-9) {
      exchange = e;
      break;
    }
  CHECK_GE(exchange, 1.5);
  CHECK_LT(exchange, 1.76);
  CHECK_NEAR(r.pushes.front().time, exchange + 0.05, 1e-9);
  // Toward the support foot: the engine's support 0.1 s into the step is that side.
  int support = -1;
  for (const TraceRow& w : r.trace)
    if (std::fabs(w.time - (exchange + 0.1)) < 1e-6) support = w.support;
  CHECK(support == 0 || support == 1);
  CHECK_NEAR(r.pushes.front().impulse, support == 0 ? 0.3 : -0.3, 1e-12);
}

TEST_CASE(tilt_release_starts_on_the_sole_edge) {
  Scenario s = builtinScenario("tilt-release");
  s.seconds = 1.0;
  const RunResult r = runScenario(s, options());
  CHECK_EQ(r.trace.size(), 100u);
  // Released tilted 0.1 rad onto the outer edge of the right sole; the left foot is in the air.
  CHECK_NEAR(r.trace.front().sole_roll[1], 0.1, 0.01);
  CHECK_LT(r.trace.front().foot_force[0], 1e-6);
  CHECK_NEAR(r.trace.front().time, 0.0, 1e-12);
}

TEST_CASE(scenario_files_parse_json_and_ini) {
  std::istringstream json(R"({
    "name": "j", "controller": "module", "balance": "avc", "seconds": 3.5, "initial_roll": -0.05,
    "events": [ {"time": 0.5, "action": "move", "vx": 0.04, "vy": 0.0, "vtheta": 0.1},
                {"time": 2, "action": "stop"} ],
    "pushes": [ {"impulse": -1.5, "time": 1.0, "height": 0.05, "direction": "swing",
                 "after_exchange": true, "phase": 0.1} ],
    "engine": { "planner.step_duration": 0.3 },
    "module": { "ramp_time": 0.4 } })");
  const Scenario j = parseScenarioJson(json);
  CHECK(j.name == "j");
  CHECK(j.balance == BalanceMode::AngularVelocity);
  CHECK_EQ(j.seconds, 3.5);
  CHECK_EQ(j.initial_roll, -0.05);
  CHECK_EQ(j.events.size(), 2u);
  CHECK(j.events[0].action == ScenarioEvent::Action::Move);
  CHECK_EQ(j.events[0].vx, 0.04);
  CHECK_EQ(j.events[0].vtheta, 0.1);
  CHECK(j.events[1].action == ScenarioEvent::Action::Stop);
  CHECK_EQ(j.pushes.size(), 1u);
  CHECK_EQ(j.pushes[0].impulse, -1.5);
  CHECK_EQ(j.pushes[0].height, 0.05);
  CHECK(j.pushes[0].after_exchange);
  CHECK_EQ(j.pushes[0].phase, 0.1);
  CHECK(j.pushes[0].direction == PushSpec::Direction::Swing);
  CHECK_EQ(j.engine_overrides.size(), 1u);
  CHECK(j.engine_overrides[0].first == "planner.step_duration");
  CHECK_EQ(j.module_overrides[0].second, 0.4);

  std::istringstream ini("[scenario]\nname = i\ncontroller = fixed\nseconds = 2\n"
                         "[push.1]\nimpulse = 2.0\ntime = 0.3\n[event.1]\ntime = 1\naction = walk-on-spot\n");
  const Scenario i = parseScenarioIni(ini);
  CHECK(i.name == "i");
  CHECK(i.controller == Scenario::Controller::Fixed);
  CHECK_EQ(i.pushes.size(), 1u);
  CHECK_EQ(i.pushes[0].time, 0.3);
  CHECK_EQ(i.events.size(), 1u);

  std::istringstream typo(R"({"pushes": [ {"impuls": 1.0} ]})");
  CHECK_THROWS_WITH(parseScenarioJson(typo), std::invalid_argument, "pushes[0].impuls");
  std::istringstream bad_number("[scenario]\nseconds = fast\n");
  CHECK_THROWS_WITH(parseScenarioIni(bad_number), std::invalid_argument, "seconds");
  CHECK_THROWS_WITH(builtinScenario("moonwalk"), std::invalid_argument, "walk-on-spot");
  // An unknown engine parameter is reported when the run is set up.
  Scenario u = builtinScenario("stand");
  u.engine_overrides.emplace_back("avc.gian", 1.0);
  CHECK_THROWS_WITH(runScenario(u, options()), std::invalid_argument, "avc.gian");
}

TEST_CASE(the_device_side_reports_and_counts_a_lost_client) {
  // Two `close` faults: the device drops the module at 1.0 s for 3 cycles and at 2.0 s for 5; the module
  // reconnects after each. Every loss and every reconnect is one line with the scenario time; each stretch of
  // missed answers is one gap in metrics.json.
  Scenario s = builtinScenario("walk-on-spot");
  s.seconds = 3.0;
  for (const auto& [time, cycles] : {std::pair<double, int>{1.0, 3}, std::pair<double, int>{2.0, 5}}) {
    FaultSpec f;
    f.kind = FaultKind::Close;
    f.time = time;
    f.cycles = cycles;
    s.faults.push_back(f);
  }
  RunOptions o = options();
  std::vector<std::string> lines;
  o.device_messages = [&lines](const std::string& m) { lines.push_back(m); };
  const RunResult r = runScenario(s, o);
  CHECK(!r.fell);
  CHECK_EQ(r.missed_answers, 8u);  // the cycles without a client
  CHECK_EQ(r.client_disconnects, 2u);
  CHECK_EQ(r.client_reconnects, 2u);
  CHECK_EQ(r.answer_gaps, 2u);
  CHECK_EQ(r.longest_answer_gap, 5u);
  const boost::property_tree::ptree m = metricsOf(r);
  CHECK_EQ(m.get<int>("client_disconnects"), 2);
  CHECK_EQ(m.get<int>("client_reconnects"), 2);
  CHECK_EQ(m.get<int>("answer_gaps"), 2);
  CHECK_EQ(m.get<int>("longest_answer_gap_cycles"), 5);

  // Disconnected at the first faulty cycle, reconnected at the first cycle after the fault (T = 10 ms), with no
  // cycle answered in between: the count at the reconnect includes that cycle, the new connection's first.
  CHECK_EQ(lines.size(), 4u);
  if (lines.size() == 4) {
    const char* expected[] = {"disconnected at t = 1.000 s", "reconnected at t = 1.030 s",
                              "disconnected at t = 2.000 s", "reconnected at t = 2.050 s"};
    unsigned long long answered[4] = {0, 0, 0, 0};
    for (int i = 0; i < 4; ++i) {
      CHECK(lines[i].find(expected[i]) != std::string::npos);
      const std::size_t at = lines[i].find(", ");
      CHECK(at != std::string::npos && std::sscanf(lines[i].c_str() + at, ", %llu cycles answered", &answered[i]) == 1);
    }
    CHECK_EQ(answered[1], answered[0] + 1);
    CHECK_EQ(answered[3], answered[2] + 1);
    CHECK_GT(answered[2], answered[1] + 90);  // walking between the faults: about 97 cycles answered
  }

  // Without a fault: no line and no gap.
  Scenario plain = builtinScenario("stand");
  plain.seconds = 0.5;
  lines.clear();
  const RunResult q = runScenario(plain, o);
  CHECK_EQ(q.client_disconnects, 0u);
  CHECK_EQ(q.answer_gaps, 0u);
  CHECK_EQ(lines.size(), 0u);
}
#endif  // without the module library there is no closed loop to test

NAOWALK_TEST_MAIN()
