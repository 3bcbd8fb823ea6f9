// naowalk::sim::TelemetryTap — how the scenario runner sees the in-process module's engine (internal to src/sim):
// the real engine behind the module's seam (TappedEngine) publishes its telemetry after every step, and the
// runner reads it for the trace without ever making the module's cycle thread wait.
#pragma once

#include "naowalk/module/locomotion_module.hpp"

#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>
#include <utility>

namespace naowalk::sim {

/// The engine's telemetry of the last step, published by the module's cycle thread (seqlock: the writer
/// never waits; the reader retries). In lock-step the cycle thread is idle while the runner reads.
struct TelemetryTap {
  std::atomic<std::uint64_t> seq{0};  // odd while writing
  std::atomic<std::uint64_t> steps{0};
  Telemetry tel;

  void publish(const Telemetry& t) noexcept {
    const std::uint64_t s = seq.load(std::memory_order_relaxed);
    seq.store(s + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    tel = t;
    steps.store(steps.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    seq.store(s + 2, std::memory_order_release);
  }
  /// Copy the latest telemetry; returns the step count it belongs to (0: none yet / torn after retries).
  std::uint64_t read(Telemetry& out) const noexcept {
    for (int attempt = 0; attempt < 100; ++attempt) {
      const std::uint64_t s1 = seq.load(std::memory_order_acquire);
      if (s1 & 1u) {
        std::this_thread::yield();
        continue;
      }
      out = tel;
      const std::uint64_t n = steps.load(std::memory_order_relaxed);
      std::atomic_thread_fence(std::memory_order_acquire);
      if (seq.load(std::memory_order_relaxed) == s1) return n;
    }
    return 0;
  }
};

/// The real engine behind the module's seam, publishing its telemetry after every step.
class TappedEngine final : public module::ModuleEngine {
 public:
  TappedEngine(std::unique_ptr<module::ModuleEngine> inner, std::shared_ptr<TelemetryTap> tap)
      : inner_(std::move(inner)), tap_(std::move(tap)) {}
  MotorCommand step(const SensorFrame& s, const WalkRequest& r) noexcept override {
    const MotorCommand c = inner_->step(s, r);
    if (const Telemetry* t = inner_->telemetry()) tap_->publish(*t);
    return c;
  }
  void reset() noexcept override { inner_->reset(); }
  bool isWalking() const noexcept override { return inner_->isWalking(); }
  Pose2 odometry() const noexcept override { return inner_->odometry(); }
  void setBalanceMode(BalanceMode m) noexcept override { inner_->setBalanceMode(m); }
  BalanceMode balanceMode() const noexcept override { return inner_->balanceMode(); }
  double cycleTime() const noexcept override { return inner_->cycleTime(); }
  Eigen::Vector3d maxVelocity() const noexcept override { return inner_->maxVelocity(); }
  const Telemetry* telemetry() const noexcept override { return inner_->telemetry(); }

 private:
  std::unique_ptr<module::ModuleEngine> inner_;
  std::shared_ptr<TelemetryTap> tap_;
};

}  // namespace naowalk::sim
