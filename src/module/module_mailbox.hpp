// The module's command mailbox: API calls from any thread to the cycle, lock-free and without allocation.
// Internal to src/module (locomotion_module_impl.hpp); not installed.
#pragma once

#include "naowalk/module/locomotion_module.hpp"

#include <array>
#include <atomic>
#include <cstddef>

namespace naowalk::module::detail {

constexpr std::size_t kMailboxSize = 64;

/// Vyukov's bounded MPMC queue: lock-free, no allocation; producers are API callers on any thread, the
/// consumer is the cycle. A full queue rejects the call instead of waiting.
class Mailbox {
 public:
  Mailbox() {
    for (std::size_t i = 0; i < kMailboxSize; ++i) cells_[i].seq.store(i, std::memory_order_relaxed);
  }
  bool push(const ModuleCommand& c) noexcept {
    std::size_t pos = enq_.load(std::memory_order_relaxed);
    for (;;) {
      Cell& cell = cells_[pos % kMailboxSize];
      const std::size_t seq = cell.seq.load(std::memory_order_acquire);
      const auto diff = static_cast<std::ptrdiff_t>(seq) - static_cast<std::ptrdiff_t>(pos);
      if (diff == 0) {
        if (enq_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) {
          cell.data = c;
          cell.seq.store(pos + 1, std::memory_order_release);
          return true;
        }
      } else if (diff < 0) {
        return false;  // full
      } else {
        pos = enq_.load(std::memory_order_relaxed);
      }
    }
  }
  bool pop(ModuleCommand& out) noexcept {
    std::size_t pos = deq_.load(std::memory_order_relaxed);
    for (;;) {
      Cell& cell = cells_[pos % kMailboxSize];
      const std::size_t seq = cell.seq.load(std::memory_order_acquire);
      const auto diff = static_cast<std::ptrdiff_t>(seq) - static_cast<std::ptrdiff_t>(pos + 1);
      if (diff == 0) {
        if (deq_.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) {
          out = cell.data;
          cell.seq.store(pos + kMailboxSize, std::memory_order_release);
          return true;
        }
      } else if (diff < 0) {
        return false;  // empty
      } else {
        pos = deq_.load(std::memory_order_relaxed);
      }
    }
  }

 private:
  struct Cell {
    std::atomic<std::size_t> seq{0};
    ModuleCommand data;
  };
  std::array<Cell, kMailboxSize> cells_;
  alignas(64) std::atomic<std::size_t> enq_{0};
  alignas(64) std::atomic<std::size_t> deq_{0};
};

}  // namespace naowalk::module::detail
