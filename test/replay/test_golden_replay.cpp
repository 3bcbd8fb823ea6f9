// Golden-log replay: the module rebuilt from each log's own configuration must answer every recorded sensor
// packet with the recorded command; the same module with one engine parameter perturbed must fail the check.
// Regenerate the logs with tools/regenerate-golden-logs.sh after a deliberate behaviour change.
#include "check.hpp"

#include "naowalk/module/config.hpp"
#include "naowalk/module/control_endpoint.hpp"
#include "naowalk/module/cycle_log.hpp"
#include "naowalk/module/device_link.hpp"
#include "naowalk/module/locomotion_module.hpp"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <functional>
#include <string>

using namespace naowalk;
using namespace naowalk::module;

namespace {

// CTest runs these with the test/ source directory as the working directory.
const char* kLogs[] = {"data/golden-walk.nwlog", "data/golden-push.nwlog"};

/// The replayed module: the log's configuration, the watchdog deadline at its maximum (replayConfig says why).
ModuleConfig configOf(const std::string& log) { return replayConfig(log); }

/// How the logged API calls reach the replayed module.
enum class Calls {
  Direct,          ///< executeControlLine on the test's thread
  ControlSocket,   ///< through the module's control endpoint (a UNIX socket)
  Swallowed,       ///< none: acknowledged but not executed
  BalanceSwallowed ///< all but `config balance`
};

struct Replayed {
  ReplayResult result;
  ModuleStatus status;  ///< the module's status after the replay (missed_deadlines: watchdog holds)
};

/// Replay `log` against an in-process module built from `cfg`.
Replayed replay(const std::string& log, const ModuleConfig& cfg, Calls calls = Calls::Direct) {
  const std::string tag = std::to_string(::getpid());
  const std::string dev = "/tmp/naowalk-test-replay-" + tag + ".sock";
  const std::string ctl = "/tmp/naowalk-test-replay-ctl-" + tag + ".sock";
  DeviceServer server(dev);
  LocomotionModule m(cfg.module, cfg.engine);
  m.setMessageSink([](const std::string&) {});
  std::unique_ptr<ControlEndpoint> endpoint;
  ControlClient client;
  ReplayOptions o;
  o.answer_timeout = 30.0;  // a bound for a hung module only: an answer is due in microseconds to milliseconds
  switch (calls) {
    case Calls::Direct:
      o.control = [&](const std::string& line) { return executeControlLine(m, line) == "ok"; };
      break;
    case Calls::ControlSocket:
      endpoint = ControlEndpoint::listenUnix(m, ctl);
      endpoint->start();
      client.connectUnix(ctl);
      o.control = [&](const std::string& line) {
        std::string reply;
        return client.request(line, reply) && reply == "ok";
      };
      break;
    case Calls::Swallowed: o.control = [](const std::string&) { return true; }; break;
    case Calls::BalanceSwallowed:
      o.control = [&](const std::string& line) {
        return line.rfind("config balance", 0) == 0 ? true : executeControlLine(m, line) == "ok";
      };
      break;
  }
  m.start(dev);
  Replayed r{replayLog(log, server, o), {}};
  m.stop();
  r.status = m.status();
  return r;
}

double maxOf(const JointArray& a) { return *std::max_element(a.begin(), a.end()); }

std::uint64_t recordsIn(const std::string& log) {
  std::ifstream f(log, std::ios::binary);
  CycleLogReader reader(f);
  CycleLogRecord* r = new CycleLogRecord;
  std::uint64_t n = 0;
  while (reader.next(*r) == LogReadStatus::Record) ++n;
  delete r;
  return n;
}

}  // namespace

TEST_CASE(golden_logs_replay_exactly) {
  for (const char* log : kLogs) {
    const ModuleConfig cfg = configOf(log);
    const std::uint64_t n = recordsIn(log);
    CHECK_GE(n, 250u);
    const Replayed replayed = replay(log, cfg);
    const ReplayResult& r = replayed.result;
    CHECK_EQ(replayed.status.missed_deadlines, 0u);  // no watchdog hold stood in for an engine answer
    CHECK(r.passed());
    CHECK_EQ(r.error, std::string());
    CHECK_EQ(r.records, n);
    CHECK_EQ(r.compared, n);
    CHECK_EQ(r.missed_answers, 0u);
    CHECK_EQ(r.mismatched, 0u);
    CHECK_GE(r.events, 3u);  // the scripted API calls were re-issued (walk: 3, push: 3)
    CHECK_LE(maxOf(r.max_position_deviation), 1e-5);
    CHECK_LE(maxOf(r.max_stiffness_deviation), 1e-5);
  }
}

TEST_CASE(golden_log_replays_through_the_control_socket) {
  const ReplayResult r = replay(kLogs[0], configOf(kLogs[0]), Calls::ControlSocket).result;
  CHECK(r.passed());
  CHECK_EQ(r.events, 3u);
}

TEST_CASE(perturbed_engine_parameter_fails_the_replay) {
  for (const char* log : kLogs) {
    ModuleConfig cfg = configOf(log);
    cfg.engine.com_height += 0.005;  // 5 mm: a different standing pose and a different cart-table model
    const ReplayResult r = replay(log, cfg).result;
    CHECK(!r.passed());
    CHECK_GT(r.mismatched, 100u);
    CHECK_GT(maxOf(r.max_position_deviation), 1e-3);
    CHECK_EQ(r.missed_answers, 0u);  // it fails on the values, not on the protocol
  }
}

TEST_CASE(missing_api_calls_fail_the_replay) {
  // Without re-issuing the logged calls the module never walks: the check must notice.
  const ReplayResult r = replay(kLogs[0], configOf(kLogs[0]), Calls::Swallowed).result;
  CHECK(!r.passed());
  CHECK_GT(r.mismatched, 50u);
}

TEST_CASE(push_log_exercises_the_balance_controllers) {
  // The push log switches to `both` at cycle 0 and rolls the torso at cycles 110..140: replayed in open
  // loop (the balance switch swallowed), the commands must differ — so the log really covers paper §4.
  const ReplayResult r = replay(kLogs[1], configOf(kLogs[1]), Calls::BalanceSwallowed).result;
  CHECK(!r.passed());
  CHECK_GT(r.mismatched, 10u);
  CHECK_GT(r.first_mismatch, 100u);  // identical until the push
}

TEST_CASE(control_lines_for_logged_calls_round_trip_exactly) {
  CHECK_EQ(controlLineFor({ApiCall::Move, 0.1, -0.05, 1.0 / 3.0}),
           std::string("move 0.10000000000000001 -0.050000000000000003 0.33333333333333331"));
  CHECK_EQ(controlLineFor({ApiCall::Balance, 3.0, 0, 0}), std::string("config balance both"));
  CHECK_EQ(controlLineFor({ApiCall::WakeUp, 0, 0, 0}), std::string("wakeUp"));
  CHECK_EQ(controlLineFor({ApiCall::None, 0, 0, 0}), std::string());
}

NAOWALK_TEST_MAIN()
