// LocomotionModule's cycle: one sensor packet in, one actuator packet out, with the watchdog's hold armed
// before the engine runs. noexcept, no allocation. Why the details are so: comments here; the design:
// locomotion_module.hpp.
#include "locomotion_module_impl.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace naowalk::module {

void LocomotionModule::Impl::prepare(const std::uint8_t* in, std::size_t n, double arrival) noexcept {
  flags = 0;
  cycle_tel.event_count = 0;
  if (state == ModuleState::Disconnected) onConnected();  // processPacket without a link
  if (connection_start) flags |= kFlagConnectionStart;
  connection_start = false;

  ModuleCommand c;
  while (cycle_tel.event_count < CycleEvents::kMaxEvents && mailbox.pop(c)) {
    cycle_tel.events[cycle_tel.event_count++] = c;
    apply(c);
  }

  // A rebuilt engine is swapped in only while not walking (a mid-step swap would restart the gait);
  // the ramp then blends from what was sent last to the new engine's standing output.
  if (ModuleEngine* fresh = pending.load(std::memory_order_acquire)) {
    if (state != ModuleState::Walking && state != ModuleState::Stopping &&
        retired.load(std::memory_order_acquire) == nullptr) {
      pending.store(nullptr, std::memory_order_release);
      retired.store(engine.release(), std::memory_order_release);
      engine.reset(fresh);
      engine->setBalanceMode(balance);
      updateScale(*engine);
      st.engine_cycle_time = engine->cycleTime();
      flags |= kFlagEngineSwap;
      if (awakeState()) startRamp(!have_last);
    }
  }

  // Period from the packet timing: running mean over the last ~100 intervals; gaps > 0.5 s are
  // reconnects or pauses, not the device cycle.
  if (last_arrival >= 0.0) {
    const double dt = arrival - last_arrival;
    // A skipped or late packet shows only as a longer interval (LoLA packets carry no sequence number).
    if (dt > 1.5 * engine->cycleTime()) {
      flags |= kFlagPacketGap;
      ++st.packet_gaps;
    }
    if (dt > 0.0 && dt < 0.5) {
      ++period_samples;
      const double w = 1.0 / static_cast<double>(std::min<std::uint64_t>(period_samples, 100));
      period_mean += w * (dt - period_mean);
    }
  }
  last_arrival = arrival;
  st.measured_period = period_mean;
  const double ct = engine->cycleTime();
  st.period_mismatch = period_samples >= static_cast<std::uint64_t>(params.period_min_samples) &&
                       std::fabs(period_mean - ct) > params.period_tolerance * ct;

  // A duplicate: the same bytes as the previous packet (a real device's encoder noise never repeats all of
  // them). Counted only; it is answered like any packet.
  if (prev_size == n && n > 0 && std::memcmp(prev_bytes.data(), in, n) == 0) {
    flags |= kFlagDuplicate;
    ++st.duplicate_packets;
  }
  prev_size = std::min(n, prev_bytes.size());
  if (n > 0) std::memcpy(prev_bytes.data(), in, prev_size);

  const DecodeError e = decodeSensorPacket(in, n, packet);
  if (e == DecodeError::None) {
    // A stuck IMU: all eight values bit-identical to the previous packet's (noise makes that impossible for a
    // working one). A duplicate packet is counted as such, not again here.
    const bool same_imu = have_prev_imu &&
                          std::memcmp(prev_acc.data(), packet.accelerometer.data(), sizeof(prev_acc)) == 0 &&
                          std::memcmp(prev_gyro.data(), packet.gyroscope.data(), sizeof(prev_gyro)) == 0 &&
                          std::memcmp(prev_angles.data(), packet.angles.data(), sizeof(prev_angles)) == 0;
    if (same_imu && !(flags & kFlagDuplicate)) {
      flags |= kFlagImuStuck;
      ++st.imu_stuck;
    }
    prev_acc = packet.accelerometer;
    prev_gyro = packet.gyroscope;
    prev_angles = packet.angles;
    have_prev_imu = true;
    // The device has no clock in the packet: time is the connection's cycle count × the engine period,
    // which keeps replays bit-identical (arrival times are not).
    frame = toSensorFrame(packet, static_cast<double>(connection_cycles) * ct);
    have_frame = true;
  } else {
    flags |= kFlagDecodeError | kFlagHold;
    ++st.decode_errors;
  }
  ++connection_cycles;

  // Hold = the previous command that went out; with none, the measured pose at the measured stiffness;
  // with no frame either, free joints (stiffness 0) — never a jump.
  if (have_last) {
    hold_cmd = last_sent;
  } else if (have_frame) {
    // Measured angles can sit a little outside the limits (sensor offsets): clamp, or the hold — and a
    // blend starting from it — would be rejected as invalid.
    hold_cmd.position = frame.position;
    clampToLimits(hold_cmd.position);
    hold_cmd.stiffness = frame.stiffness;
    for (double& s : hold_cmd.stiffness) s = std::clamp(s, 0.0, 1.0);
  } else {
    hold_cmd = MotorCommand{};
  }
}

void LocomotionModule::Impl::publish() noexcept {
  st.state = state;
  st.balance = balance;
  st.odometry = engine->odometry();
  if (const Telemetry* t = engine->telemetry()) {
    st.joints_worn = t->play.worn;
    st.joint_play_error = t->play.error;
  }
  st.log_drops = log_drops.load(std::memory_order_relaxed);
  st.mailbox_drops = mailbox_drops.load(std::memory_order_relaxed);
  status_lock.write(st);
}

void LocomotionModule::Impl::finish(const MotorCommand& sent, const std::uint8_t* in, std::size_t n,
                                    double arrival, double sent_time) noexcept {
  last_sent = sent;
  have_last = true;
  ++st.cycles;
  const double dt = sent_time - arrival;
  st.last_cycle_time = dt;
  st.max_cycle_time = std::max(st.max_cycle_time, dt);
  const double us = dt * 1e6;
  const std::size_t bin =
      us <= 0.0 ? 0 : std::min<std::size_t>(static_cast<std::size_t>(us), detail::kHistogramBins - 1);
  histogram[bin].fetch_add(1, std::memory_order_relaxed);
  publish();
  if (ring) {
    if (CycleLogRecord* r = ring->beginPush()) {
      r->cycle = st.cycles - 1;
      r->receive_time = arrival;
      r->flags = flags;
      r->setSensorBytes(in, n);
      r->frame = frame;
      r->command = sent;
      cycle_tel.state = state;
      cycle_tel.balance = balance;
      cycle_tel.request = request;
      if (cycle_tel.engine_stepped) {
        if (const Telemetry* t = engine->telemetry()) engine_tel = *t;
      }
      static_assert(kCycleTelemetrySize <= kMaxTelemetryBytes, "raise kMaxTelemetryBytes");
      std::memcpy(r->telemetry.data(), static_cast<const void*>(&cycle_tel), sizeof(cycle_tel));
      std::memcpy(r->telemetry.data() + sizeof(cycle_tel), static_cast<const void*>(&engine_tel),
                  sizeof(engine_tel));
      r->telemetry_size = static_cast<std::uint32_t>(kCycleTelemetrySize);
      ring->commitPush();
    } else {
      log_drops.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

std::size_t LocomotionModule::Impl::encode(const MotorCommand& c, std::uint8_t* out, std::size_t cap) noexcept {
  toActuatorPacket(c, actuator);
  return encodeActuatorPacket(actuator, out, cap, true);
}

std::size_t LocomotionModule::Impl::processPacket(const std::uint8_t* in, std::size_t n, double arrival,
                                                  std::uint8_t* out, std::size_t cap) noexcept {
  prepare(in, n, arrival);
  compute();
  const std::size_t m = encode(command, out, cap);
  finish(command, in, n, arrival, steadySeconds());
  return m;
}

void LocomotionModule::Impl::cycleOnce(DeviceLink& link, const std::uint8_t* in, std::size_t n, double arrival,
                                       std::uint8_t* out) noexcept {
  prepare(in, n, arrival);
  // Arm the watchdog with the pre-encoded hold before the engine runs.
  const std::uint64_t my = ++seq;
  hold_size.store(encode(hold_cmd, hold_buf, sizeof(hold_buf)), std::memory_order_relaxed);
  armed_deadline.store(arrival + params.answer_deadline, std::memory_order_relaxed);
  armed_seq.store(my, std::memory_order_seq_cst);
  compute();
  const std::size_t m = encode(command, out, kMaxPacketSize);
  std::uint64_t expected = my - 1;
  const bool mine = claimed.compare_exchange_strong(expected, my);
  while (wd_writing.load()) {  // the watchdog is writing this cycle's hold: µs, bounded by one send()
  }
  bool ok = true;
  if (mine) {
    ok = link.send(out, m);
    finish(command, in, n, arrival, steadySeconds());
  } else {
    flags |= kFlagWatchdog | kFlagHold;
    ++st.missed_deadlines;
    finish(hold_cmd, in, n, arrival, steadySeconds());
  }
  if (!ok) {
    wd_fd.store(-1);
    onDisconnected();
    message("device lost while sending: reconnecting");
  }
}

}  // namespace naowalk::module
