// Fault injection in the simulated device server (issue 7): the robot walks on the spot while the device
// sends non-finite, stuck, dropped-out or saturated readings, skips, delays, duplicates or truncates packets,
// closes the socket or restarts. For every fault: no NaN or out-of-limit joint command ever, every well-formed
// packet answered, the robot keeps walking (transient faults) or stands safely (connection faults: the module
// re-enters its ramp), each fault counted in the module's status and flagged in its cycle log.
#include "fault_support.hpp"

using namespace faulttest;

namespace {

using K = FaultKind;

/// The max per-cycle joint change over log records [from, to) and the ramp's own step bound.
struct Jump {
  double max_step = 0.0;   ///< rad, largest per-cycle change of any joint command
  double ramp_step = 0.0;  ///< rad, the ramp's largest step: 1.5 · D / n (smoothstep' ≤ 1.5), D its distance
  double boundary = 0.0;   ///< rad, first command of the new connection vs. the last one of the old
};

Jump reconnectJump(const Run& r, std::size_t start, int ramp_cycles) {
  Jump j;
  const std::size_t end = std::min(r.log.size(), start + static_cast<std::size_t>(ramp_cycles) + 100);
  const std::size_t ramp_end = std::min(r.log.size() - 1, start + static_cast<std::size_t>(ramp_cycles) - 1);
  double d = 0.0;
  for (std::size_t i = 0; i < kJointCount; ++i)
    d = std::max(d, std::fabs(r.log[ramp_end].command.position[i] - r.log[start].command.position[i]));
  j.ramp_step = 1.5 * d / ramp_cycles;
  for (std::size_t k = start + 1; k < end; ++k)
    for (std::size_t i = 0; i < kJointCount; ++i)
      j.max_step = std::max(j.max_step, std::fabs(r.log[k].command.position[i] - r.log[k - 1].command.position[i]));
  if (start > 0)
    for (std::size_t i = 0; i < kJointCount; ++i)
      j.boundary = std::max(j.boundary, std::fabs(r.log[start].command.position[i] - r.log[start - 1].command.position[i]));
  std::printf("  reconnect: max per-cycle change %.5f rad over %zu cycles, ramp step %.5f rad (D = %.4f rad), "
              "first command vs. last before the loss %.4f rad\n",
              j.max_step, end - start, j.ramp_step, d, j.boundary);
  return j;
}

std::vector<std::size_t> connectionStarts(const Run& r) {
  std::vector<std::size_t> v;
  for (std::size_t k = 0; k < r.log.size(); ++k)
    if (r.log[k].flags & kFlagConnectionStart) v.push_back(k);
  return v;
}

}  // namespace

TEST_CASE(non_finite_imu_and_joint_readings_are_held_and_counted) {
  const Run r = run(walkOnSpot(4.0, {inject(K::ImuNan, 1.0, 3), inject(K::ImuInf, 1.5, 3), inject(K::JointNan, 2.0, 2),
                                     inject(K::JointInf, 2.5, 2)}),
                    "nan");
  checkInvariants(r);
  CHECK_EQ(r.result.faults[static_cast<int>(K::ImuNan)], 3u);
  CHECK_EQ(r.result.faults[static_cast<int>(K::JointInf)], 2u);
  // Each non-finite packet is undecodable: answered with the hold, counted, flagged.
  CHECK_EQ(r.result.module_status.decode_errors, 10u);
  CHECK_EQ(r.flagged(kFlagDecodeError), 10u);
  CHECK_EQ(r.flagged(kFlagHold), 10u);
  checkKeptWalking(r, 2.6);
}

TEST_CASE(a_stuck_imu_is_counted_and_the_robot_keeps_walking) {
  const Run r = run(walkOnSpot(4.0, {inject(K::ImuStuck, 1.0, 40)}), "stuck");
  checkInvariants(r);
  CHECK_EQ(r.result.faults[static_cast<int>(K::ImuStuck)], 40u);
  // The first faulty packet carries the last real values; the 39 after it repeat them bit-identically.
  CHECK_GE(r.result.module_status.imu_stuck, 39u);
  CHECK_LE(r.result.module_status.imu_stuck, 41u);
  CHECK_EQ(r.flagged(kFlagImuStuck), r.result.module_status.imu_stuck);
  checkKeptWalking(r, 1.4);
}

TEST_CASE(fsr_dropout_and_saturation_are_counted_and_the_robot_keeps_walking) {
  const Run r = run(walkOnSpot(4.0, {inject(K::FsrDropout, 1.0, 10), inject(K::FsrSaturation, 2.0, 10)}), "fsr");
  checkInvariants(r);
  CHECK_EQ(r.result.faults[static_cast<int>(K::FsrDropout)], 10u);
  CHECK_EQ(r.result.faults[static_cast<int>(K::FsrSaturation)], 10u);
  CHECK_EQ(r.result.module_status.fsr_faults, 20u);  // and none in the undisturbed cycles
  CHECK_EQ(r.flagged(kFlagFsrFault), 20u);
  checkKeptWalking(r, 2.1);
}

TEST_CASE(skipped_and_late_packets_are_counted_as_gaps) {
  FaultSpec late = inject(K::Late, 2.0);
  late.late_delay = 0.04;
  const Run r = run(walkOnSpot(4.0, {inject(K::Skip, 1.0, 2), inject(K::Skip, 1.5, 1), late, inject(K::Late, 2.5)}),
                    "gap");
  checkInvariants(r);
  CHECK_EQ(r.result.faults[static_cast<int>(K::Skip)], 3u);
  CHECK_EQ(r.result.faults[static_cast<int>(K::Late)], 2u);
  // Two skip episodes and two late packets: four long intervals (lock-step paces the skip by the wall clock).
  CHECK_GE(r.result.module_status.packet_gaps, 4u);
  CHECK_EQ(r.flagged(kFlagPacketGap), r.result.module_status.packet_gaps);
  CHECK_EQ(r.result.missed_answers, 0u);  // a skipped cycle sends nothing, so nothing is missing
  checkKeptWalking(r, 2.6);
}

TEST_CASE(duplicated_packets_are_each_answered_and_counted) {
  const Run r = run(walkOnSpot(4.0, {inject(K::Duplicate, 1.0, 5)}), "dup");
  checkInvariants(r);
  CHECK_EQ(r.result.faults[static_cast<int>(K::Duplicate)], 5u);
  CHECK_EQ(r.result.well_formed_sent, r.result.cycles + 5u);  // five packets went out twice ...
  CHECK_EQ(r.result.answers, r.result.cycles + 5u);           // ... and each copy was answered
  // Counted in the status and flagged in the log: the five, plus what the warm-up had (the robot at rest right
  // after its reset can send two identical frames before the physics moves it).
  const std::uint64_t warm = r.flagged(kFlagDuplicate) - r.flagged(kFlagDuplicate, r.warmup);
  CHECK_EQ(r.flagged(kFlagDuplicate, r.warmup), 5u);
  CHECK_EQ(r.result.module_status.duplicate_packets, 5u + warm);
  checkKeptWalking(r, 1.1);
}

TEST_CASE(truncated_packets_resynchronise_without_a_jump) {
  const Run r = run(walkOnSpot(4.0, {inject(K::Truncated, 1.0), inject(K::Truncated, 2.0)}), "trunc");
  checkInvariants(r);
  CHECK_EQ(r.result.faults[static_cast<int>(K::Truncated)], 2u);
  // The half packet and the next one are framed as garbage: undecodable, answered with the hold (the extra
  // answers are drained by the device as stale), then the stream is in step again.
  CHECK_GT(r.result.module_status.decode_errors, 0u);
  CHECK_EQ(r.flagged(kFlagDecodeError), r.result.module_status.decode_errors);
  CHECK_EQ(r.result.stale_answers + r.result.answers, r.result.module_status.cycles);
  if (r.result.module_status.connects == 1) {
    checkKeptWalking(r, 2.1);  // measured: resynchronised on the same connection
  } else {
    CHECK(!r.result.fell);  // or the module dropped the unframeable stream and stood up again
    CHECK_EQ(r.result.final_state, std::string("standing"));
  }
}

TEST_CASE(socket_closed_mid_walk_reconnects_to_a_safe_stand_without_a_jump) {
  const Run r = run(walkOnSpot(4.0, {inject(K::Close, 1.5, 5)}), "close");
  checkInvariants(r);
  CHECK_EQ(r.result.faults[static_cast<int>(K::Close)], 1u);
  CHECK_EQ(r.result.accepts, 2u);
  CHECK_EQ(r.result.module_status.connects, 2u);
  const std::vector<std::size_t> starts = connectionStarts(r);
  CHECK_EQ(starts.size(), 2u);
  CHECK_EQ(r.result.missed_answers, 5u);  // the cycles without a client
  // Safe stand: the lost connection cancelled the walk; ground truth: upright, both feet loaded.
  CHECK(!r.result.fell);
  CHECK_EQ(r.result.final_state, std::string("standing"));
  const TraceRow& last = r.result.trace.back();
  CHECK_GT(last.foot_force[0], 10.0);
  CHECK_GT(last.foot_force[1], 10.0);
  CHECK_LT(std::fabs(last.torso_roll), 0.1);
  if (starts.size() == 2) {
    const int n = static_cast<int>(std::lround(simModuleParameters().ramp_time / 0.01));
    const Jump j = reconnectJump(r, starts[1], n);
    // + 3 mrad: after the ramp the default configuration's balance feedback (full: the angular-velocity
    // controller shifts the standing CoM) moves the commands by up to 5.4 mrad per cycle against a ramp step of
    // 3.2 (measured; open loop: within 1 mrad of the ramp step). A jump is tens of mrad.
    CHECK_LE(j.max_step, j.ramp_step + 3e-3);
    CHECK_LT(j.boundary, 0.1);  // the ramp starts at the measured pose, where the held command left the joints
  }
}

TEST_CASE(device_restart_reconnects_with_backoff_to_a_safe_stand_without_a_jump) {
  const Run r = run(walkOnSpot(5.0, {inject(K::Restart, 1.5, 30)}), "restart");
  checkInvariants(r);
  CHECK_EQ(r.result.faults[static_cast<int>(K::Restart)], 1u);
  CHECK_EQ(r.result.accepts, 2u);
  CHECK_GE(r.result.module_status.connects, 2u);  // (a connect racing the shutdown may count once more)
  CHECK_EQ(r.result.missed_answers, 30u);
  CHECK(!r.result.fell);
  CHECK_EQ(r.result.final_state, std::string("standing"));
  const std::vector<std::size_t> starts = connectionStarts(r);
  CHECK_GE(starts.size(), 2u);
  if (starts.size() >= 2) {
    const int n = static_cast<int>(std::lround(simModuleParameters().ramp_time / 0.01));
    const Jump j = reconnectJump(r, starts.back(), n);
    CHECK_LE(j.max_step, j.ramp_step + 1e-3);
    CHECK_LT(j.boundary, 0.1);
  }
}

TEST_CASE(fault_specs_parse_and_validate) {
  const FaultSpec f = parseFaultSpec("restart@3.5x20");
  CHECK(f.kind == K::Restart);
  CHECK_NEAR(f.time, 3.5, 1e-12);
  CHECK_EQ(f.cycles, 20);
  CHECK_EQ(parseFaultSpec("late@1").cycles, 1);
  CHECK_THROWS_WITH(parseFaultSpec("melt@1"), std::invalid_argument, "unknown kind");
  CHECK_THROWS_WITH(parseFaultSpec("skip"), std::invalid_argument, "KIND@TIME");
  CHECK_THROWS_WITH(parseFaultSpec("skip@1x0"), std::invalid_argument, "cycles");
  CHECK_THROWS_WITH(parseFaultSpec("skip@-1"), std::invalid_argument, "time");
  std::istringstream json(R"({"faults": [{"kind": "imu-stuck", "time": 2, "cycles": 7}]})");
  const Scenario s = parseScenarioJson(json, "t.json");
  CHECK_EQ(s.faults.size(), 1u);
  CHECK(s.faults[0].kind == K::ImuStuck);
  CHECK_EQ(s.faults[0].cycles, 7);
  std::istringstream ini("[fault.1]\nkind = truncated\ntime = 1\ntruncate_bytes = 900\n");
  CHECK_THROWS_WITH(parseScenarioIni(ini, "t.ini"), std::invalid_argument, "truncate_bytes");
}

NAOWALK_TEST_MAIN()
