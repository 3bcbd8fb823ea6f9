// The module's status snapshot: written by the cycle without waiting, read by any thread.
// Internal to src/module (locomotion_module_impl.hpp); not installed.
#pragma once

#include "naowalk/module/locomotion_module.hpp"

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <thread>

namespace naowalk::module::detail {

/// Seqlock over a status snapshot stored as words (each an atomic, so readers never race formally):
/// one writer (the cycle), any number of readers that retry while a write is in progress.
class StatusSeqlock {
 public:
  static constexpr std::size_t kWords = 26;
  // No fences (ThreadSanitizer cannot see them): each word is a release store / acquire load. A reader that
  // sees any word of a newer write thereby also sees that write's odd sequence number on its second read.
  void write(const ModuleStatus& s) noexcept {
    const std::uint64_t v = seq_.load(std::memory_order_relaxed);
    seq_.store(v + 1, std::memory_order_relaxed);
    std::uint64_t w[kWords];
    pack(s, w);
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(w[i], std::memory_order_release);
    seq_.store(v + 2, std::memory_order_release);
  }
  ModuleStatus read() const noexcept {
    std::uint64_t w[kWords];
    for (;;) {
      const std::uint64_t a = seq_.load(std::memory_order_acquire);
      if (a & 1u) {
        std::this_thread::yield();
        continue;
      }
      for (std::size_t i = 0; i < kWords; ++i) w[i] = words_[i].load(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == a) break;
    }
    ModuleStatus s;
    unpack(w, s);
    return s;
  }

 private:
  static std::uint64_t bits(double d) noexcept {
    std::uint64_t u;
    std::memcpy(&u, &d, sizeof u);
    return u;
  }
  static double real(std::uint64_t u) noexcept {
    double d;
    std::memcpy(&d, &u, sizeof d);
    return d;
  }
  static void pack(const ModuleStatus& s, std::uint64_t* w) noexcept {
    w[0] = static_cast<std::uint64_t>(s.state);
    w[1] = s.connected;
    w[2] = s.cycles;
    w[3] = s.missed_deadlines;
    w[4] = s.invalid_commands;
    w[5] = s.decode_errors;
    w[6] = s.connects;
    w[7] = s.log_drops;
    w[8] = s.mailbox_drops;
    w[9] = bits(s.last_cycle_time);
    w[10] = bits(s.max_cycle_time);
    w[11] = bits(s.measured_period);
    w[12] = bits(s.engine_cycle_time);
    w[13] = s.period_mismatch;
    w[14] = static_cast<std::uint64_t>(s.balance);
    w[15] = bits(s.odometry.x);
    w[16] = bits(s.odometry.y);
    w[17] = bits(s.odometry.theta);
    w[18] = s.imu_stuck;
    w[19] = s.fsr_faults;
    w[20] = s.packet_gaps;
    w[21] = s.duplicate_packets;
    w[22] = s.falls;
    w[23] = s.not_recoverable_falls;
    w[24] = s.joints_worn;
    w[25] = bits(s.joint_play_error);
  }
  static void unpack(const std::uint64_t* w, ModuleStatus& s) noexcept {
    s.state = static_cast<ModuleState>(w[0]);
    s.connected = w[1] != 0;
    s.cycles = w[2];
    s.missed_deadlines = w[3];
    s.invalid_commands = w[4];
    s.decode_errors = w[5];
    s.connects = w[6];
    s.log_drops = w[7];
    s.mailbox_drops = w[8];
    s.last_cycle_time = real(w[9]);
    s.max_cycle_time = real(w[10]);
    s.measured_period = real(w[11]);
    s.engine_cycle_time = real(w[12]);
    s.period_mismatch = w[13] != 0;
    s.balance = static_cast<BalanceMode>(w[14]);
    s.odometry = {real(w[15]), real(w[16]), real(w[17])};
    s.imu_stuck = w[18];
    s.fsr_faults = w[19];
    s.packet_gaps = w[20];
    s.duplicate_packets = w[21];
    s.falls = w[22];
    s.not_recoverable_falls = w[23];
    s.joints_worn = w[24] != 0;
    s.joint_play_error = real(w[25]);
  }
  std::atomic<std::uint64_t> seq_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_{};
};

}  // namespace naowalk::module::detail
