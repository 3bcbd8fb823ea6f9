// Shared helpers of the fault-injection tests (issue 7): run a scenario on the simulated Nao with the in-process
// locomotion module and a cycle log, then look at the ground truth, the trace and the log.
#pragma once

#include "check.hpp"

#include "naowalk/module/cycle_log.hpp"
#include "naowalk/module/locomotion_module.hpp"
#include "naowalk/sim/scenario.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <memory>
#include <string>
#include <vector>

namespace faulttest {

using namespace naowalk;
using namespace naowalk::sim;
using namespace naowalk::module;

/// What the log says about one cycle.
struct LogRow {
  std::uint32_t flags = 0;
  ModuleState state = ModuleState::Disconnected;
  MotorCommand command;
  double frame_time = 0.0;
};

struct Run {
  RunResult result;
  std::vector<LogRow> log;
  int warmup = 0;  ///< log records before the first trace row (the module's warm-up ramp)
  std::uint64_t flagged(std::uint32_t flag, std::size_t from = 0) const {
    std::uint64_t n = 0;
    for (std::size_t k = from; k < log.size(); ++k) n += (log[k].flags & flag) ? 1 : 0;
    return n;
  }
};

inline std::string tmpPath(const std::string& tag) {
  return "/tmp/naowalk-fault-" + std::to_string(::getpid()) + "-" + tag;
}

inline RunOptions options() {
  RunOptions o;
  o.sim = loadSimParameters(defaultParametersPath());  // the documented defaults, noise on
  return o;
}

/// Walking on the spot from t = 0 for `seconds`, with `faults` injected (plus optional extra events / pushes).
inline Scenario walkOnSpot(double seconds, const std::vector<FaultSpec>& faults) {
  Scenario s = builtinScenario("walk-on-spot");
  s.seconds = seconds;
  s.faults = faults;
  return s;
}

inline FaultSpec inject(FaultKind k, double time, int cycles = 1) {
  FaultSpec f;
  f.kind = k;
  f.time = time;
  f.cycles = cycles;
  return f;
}

inline Run run(const Scenario& s, const std::string& tag, RunOptions o = options()) {
  Run r;
  o.log_path = tmpPath(tag + ".nwlog");
  r.result = runScenario(s, o);
  std::ifstream f(o.log_path, std::ios::binary);
  CycleLogReader reader(f);
  auto rec = std::make_unique<CycleLogRecord>();
  while (reader.next(*rec) == LogReadStatus::Record) {
    LogRow row;
    row.flags = rec->flags;
    row.command = rec->command;
    row.frame_time = rec->frame.time;
    if (rec->telemetry_size >= sizeof(CycleEvents)) {
      CycleEvents ev;
      std::memcpy(static_cast<void*>(&ev), rec->telemetry.data(), sizeof(ev));
      row.state = ev.state;
    }
    r.log.push_back(row);
  }
  ::unlink(o.log_path.c_str());
  // The warm-up ran on the first connection before scenario time 0: its records come first.
  const std::uint64_t extra = r.result.module_cycles > r.result.trace.size() ? r.result.module_cycles - r.result.trace.size() : 0;
  r.warmup = static_cast<int>(std::min<std::uint64_t>(extra, r.log.size()));
  const ModuleStatus& st = r.result.module_status;
  std::printf("[%s] fell %d, state %s, packets %llu, answers %llu (stale %llu), accepts %llu, module cycles %llu, "
              "log %zu, decode %llu, stuck %llu, fsr %llu, gaps %llu, dup %llu, connects %llu, falls %llu\n",
              tag.c_str(), r.result.fell ? 1 : 0, r.result.final_state.c_str(),
              (unsigned long long)r.result.well_formed_sent, (unsigned long long)r.result.answers,
              (unsigned long long)r.result.stale_answers, (unsigned long long)r.result.accepts,
              (unsigned long long)st.cycles, r.log.size(), (unsigned long long)st.decode_errors,
              (unsigned long long)st.imu_stuck, (unsigned long long)st.fsr_faults,
              (unsigned long long)st.packet_gaps, (unsigned long long)st.duplicate_packets,
              (unsigned long long)st.connects, (unsigned long long)st.falls);
  return r;
}

/// The invariants of every fault: no NaN or out-of-limit joint command ever (what the device applied, and
/// every command the module logged), every well-formed packet answered, the log complete.
inline void checkInvariants(const Run& r) {
  std::uint64_t bad_applied = 0, bad_logged = 0;
  for (const TraceRow& row : r.result.trace) {
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const JointLimit& l = jointLimit(static_cast<Joint>(j));
      const double q = row.command[j];
      if (!std::isfinite(q) || q < l.min - 1e-3 || q > l.max + 1e-3) ++bad_applied;
    }
  }
  for (const LogRow& row : r.log) {
    for (std::size_t j = 0; j < kJointCount; ++j) {
      const JointLimit& l = jointLimit(static_cast<Joint>(j));
      const double q = row.command.position[j], s = row.command.stiffness[j];
      if (!std::isfinite(q) || q < l.min - 1e-3 || q > l.max + 1e-3 || !std::isfinite(s) || s < 0.0 || s > 1.0)
        ++bad_logged;
    }
  }
  CHECK_EQ(bad_applied, 0u);
  CHECK_EQ(bad_logged, 0u);
  CHECK_GT(r.result.well_formed_sent, 0u);
  CHECK_EQ(r.result.answers, r.result.well_formed_sent);  // every well-formed packet answered in its cycle
  CHECK_EQ(r.result.module_status.missed_deadlines, 0u);
  CHECK_EQ(r.result.module_status.invalid_commands, 0u);
  CHECK_EQ(r.result.module_status.log_drops, 0u);
  CHECK_EQ(static_cast<std::uint64_t>(r.log.size()), r.result.module_status.cycles);  // log complete
}

/// Support exchanges (engine telemetry) at or after scenario time `t`.
inline int exchangesAfter(const Run& r, double t) {
  int n = 0;
  for (double e : r.result.exchanges) n += e >= t ? 1 : 0;
  return n;
}

/// Kept walking: no fall (ground truth), still walking at the end, and stepping after `t` at the nominal pace
/// (0.25 s steps: ~4 exchanges per second).
inline void checkKeptWalking(const Run& r, double t) {
  CHECK(!r.result.fell);
  CHECK_EQ(r.result.final_state, std::string("walking"));
  const double rest = r.result.sim_seconds - t;
  CHECK_GE(exchangesAfter(r, t), static_cast<int>(3.0 * rest));
}

}  // namespace faulttest
