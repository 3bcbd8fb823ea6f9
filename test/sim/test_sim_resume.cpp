// Resume points of the closed loop (issue 12, item 5): runs that differ only in their push continue from the
// state where the push begins, with results bit-identical to runs that start over (snapshots off).
#include "check.hpp"

#include "../../src/sim/closed_loop.hpp"

#include <cstring>

using namespace naowalk;
using namespace naowalk::sim;

namespace {

SimParameters withSnapshots(bool on) {
  SimParameters p;
  p.snapshots = on;
  return p;
}

LoopConfig pushedWalk(double impulse, double phase, LoopPush::Direction d) {
  LoopConfig c;
  c.balance = BalanceMode::Both;
  c.record_trace = false;
  c.stop_after_fall = 0.0;
  c.walk_start = 0.0;
  LoopPush p;
  p.impulse = impulse;
  p.time = 1.0;
  p.after_exchange = true;
  p.phase = phase;
  p.direction = d;
  c.pushes.push_back(p);
  c.seconds = 1.0 + 0.6 + phase + 1.5;
  return c;
}

bool same(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void checkSame(const LoopResult& a, const LoopResult& b) {
  CHECK_EQ(a.fell, b.fell);
  CHECK(same(a.fall_time, b.fall_time));
  CHECK(same(a.sim_seconds, b.sim_seconds));
  CHECK(same(a.target_energy, b.target_energy));
  CHECK_EQ(a.exchanges.size(), b.exchanges.size());
  for (std::size_t i = 0; i < a.exchanges.size() && i < b.exchanges.size(); ++i) CHECK(same(a.exchanges[i], b.exchanges[i]));
  CHECK_EQ(a.applied_pushes.size(), b.applied_pushes.size());
  for (std::size_t i = 0; i < a.applied_pushes.size() && i < b.applied_pushes.size(); ++i) {
    CHECK(same(a.applied_pushes[i].first, b.applied_pushes[i].first));
    CHECK(same(a.applied_pushes[i].second, b.applied_pushes[i].second));
  }
}

}  // namespace

TEST_CASE(resumed_runs_equal_fresh_runs) {
  using D = LoopPush::Direction;
  // A sequence as a push-sweep worker runs it: impulses of one cell, then another phase and direction.
  const LoopConfig runs[] = {pushedWalk(1.0, 0.05, D::Support), pushedWalk(6.0, 0.05, D::Support),
                             pushedWalk(3.0, 0.05, D::Support), pushedWalk(3.0, 0.15, D::Swing),
                             pushedWalk(6.0, 0.15, D::Swing)};
  ClosedLoop fresh(withSnapshots(false)), reuse(withSnapshots(true));
  bool some_fell = false, some_stood = false;
  for (const LoopConfig& c : runs) {
    const LoopResult a = fresh.run(c);
    const LoopResult b = reuse.run(c);
    checkSame(a, b);
    (a.fell ? some_fell : some_stood) = true;
  }
  CHECK(some_fell);   // both outcomes are covered
  CHECK(some_stood);
  CHECK_EQ(fresh.resumedRuns(), 0);
  CHECK_EQ(reuse.resumedRuns(), 4);  // all but the first: from B in the same cell, from A across phases
}

TEST_CASE(resume_points_keep_configurations_apart) {
  ClosedLoop fresh(withSnapshots(false)), reuse(withSnapshots(true));
  LoopConfig a = pushedWalk(2.0, 0.0, LoopPush::Direction::Support);
  LoopConfig b = a;
  b.balance = BalanceMode::Open;  // another configuration: its own prefix
  LoopConfig c = a;
  c.pushes[0].time = 1.3;  // another earliest exchange: its own prefix
  checkSame(fresh.run(a), reuse.run(a));
  checkSame(fresh.run(b), reuse.run(b));
  checkSame(fresh.run(c), reuse.run(c));
  CHECK_EQ(reuse.resumedRuns(), 0);
  // A run with a trace never resumes (it would copy the trace every cycle).
  LoopConfig traced = a;
  traced.record_trace = true;
  reuse.run(traced);
  CHECK_EQ(reuse.resumedRuns(), 0);
}

NAOWALK_TEST_MAIN()
