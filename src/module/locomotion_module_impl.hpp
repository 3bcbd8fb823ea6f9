// LocomotionModule::Impl, shared by the files that implement the module (internal to src/module, not
// installed): the public API and threads (locomotion_module.cpp), the lifecycle state machine
// (module_lifecycle.cpp), the cycle (module_cycle.cpp). See locomotion_module.hpp for the design.
#pragma once

#include "naowalk/module/cycle_log.hpp"
#include "naowalk/module/device_link.hpp"
#include "naowalk/module/locomotion_module.hpp"
#include "naowalk/module/lola.hpp"

#include "module_mailbox.hpp"
#include "status_seqlock.hpp"

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace naowalk::module {

namespace detail {

constexpr std::size_t kLogRingSize = 256;  // 2.5 s of records at 100 Hz before drops
constexpr std::size_t kHistogramBins = 10001;

/// The sitting pose `rest()` blends to: deep squat, arms along the thighs (inside the V6 limits).
JointArray sittingPose();

/// The protective posture of the fallen state: head centred, arms forward to take an impact, knees bent.
JointArray protectivePose();

}  // namespace detail

struct LocomotionModule::Impl {
  // ---- configuration (constructor / service thread) ----
  Parameters params;
  EngineFactory factory;
  mutable std::mutex config_mutex;  // guards engine_params and the message sink; never taken by the cycle
  WalkingEngine::Parameters engine_params;
  std::function<void(const std::string&)> sink;

  // ---- engine: owned by the cycle; replacements arrive through `pending`, old ones leave through `retired`
  std::unique_ptr<ModuleEngine> engine;
  std::atomic<ModuleEngine*> pending{nullptr};
  std::atomic<ModuleEngine*> retired{nullptr};
  std::atomic<double> scale_x{0.0}, scale_y{0.0}, scale_t{0.0};

  detail::Mailbox mailbox;
  std::atomic<std::uint64_t> mailbox_drops{0};
  detail::StatusSeqlock status_lock;
  std::array<std::atomic<std::uint64_t>, detail::kHistogramBins> histogram{};

  // ---- cycle-thread state ----
  ModuleState state = ModuleState::Disconnected;
  bool awake = true;                  // wanted: standing (true) or resting (false) once connected
  bool connection_start = false;      // next packet is the first of a connection
  struct Blend {
    JointArray pos0{}, stiff0{};
    int i = 0, n = 1;
    bool from_measured = false;  // take pos0/stiff0 from the first decoded frame
  } blend;
  MotorCommand last_sent;
  bool have_last = false;
  bool have_frame = false;
  int tilt_cycles = 0;
  int not_recoverable_cycles = 0;
  // Fault detection: the previous packet of this connection (bytes and decoded IMU).
  std::array<std::uint8_t, kMaxPacketSize> prev_bytes{};
  std::size_t prev_size = 0;
  bool have_prev_imu = false;
  std::array<float, 3> prev_acc{}, prev_gyro{};
  std::array<float, 2> prev_angles{};
  WalkRequest request;
  BalanceMode balance = BalanceMode::Open;
  std::uint64_t connection_cycles = 0;
  double last_arrival = -1.0;
  double period_mean = 0.0;
  std::uint64_t period_samples = 0;
  LolaSensorPacket packet;
  LolaActuatorPacket actuator;
  SensorFrame frame;
  MotorCommand command;
  CycleEvents cycle_tel;
  Telemetry engine_tel;
  std::uint32_t flags = 0;
  ModuleStatus st;  // the cycle's own copy, published through status_lock
  const JointArray sit_pose = detail::sittingPose();
  const JointArray protective_pose = detail::protectivePose();

  // ---- watchdog (shared with the watchdog thread) ----
  std::atomic<std::uint64_t> armed_seq{0};
  std::atomic<double> armed_deadline{0.0};
  std::atomic<std::uint64_t> claimed{0};
  std::atomic<bool> wd_writing{false};
  std::atomic<int> wd_fd{-1};
  std::uint8_t hold_buf[kMaxPacketSize];
  std::atomic<std::size_t> hold_size{0};
  MotorCommand hold_cmd;
  std::uint64_t seq = 0;

  // ---- log ----
  std::unique_ptr<SpscRing<CycleLogRecord, detail::kLogRingSize>> ring;
  std::unique_ptr<std::ofstream> log_file;
  std::unique_ptr<CycleLogWriter> log_writer;
  std::atomic<std::uint64_t> log_drops{0};

  // ---- threads ----
  std::atomic<bool> running{false};
  std::thread cycle_thread, watchdog_thread, service_thread, log_thread;
  std::string device_path;

  Impl(const Parameters& p, const WalkingEngine::Parameters& ep, EngineFactory f);
  ~Impl();

  void message(const std::string& m);

  void updateScale(const ModuleEngine& e) noexcept;

  // ================================================================ the lifecycle (module_lifecycle.cpp)
  // Ramps, sit, protective pose, fall handling; called by the cycle (noexcept, no allocation).

  bool awakeState() const noexcept;

  void startBlend(int n, bool from_measured) noexcept;

  void startRamp(bool from_measured) noexcept;

  void onConnected() noexcept;

  void onDisconnected() noexcept;

  void apply(const ModuleCommand& c) noexcept;

  double tilt() const noexcept;

  void blendTo(const JointArray& pos1, const JointArray& stiff1, double s) noexcept;

  bool blendStep() noexcept;  // advances the blend; returns true when it has reached its end

  // FSR totals [N] outside which the readings are a sensor fault (see compute()).
  static constexpr double kFsrDropoutTotal = 2.0;
  static constexpr double kFsrSaturationTotal = 150.0;
  void enterFallen(bool not_recoverable) noexcept;

  /// The command of this cycle (into `command`); sets kFlagHold if the hold is used instead.
  void compute() noexcept;

  // ================================================================ the cycle (module_cycle.cpp)
  // noexcept, no allocation.

  /// Start of a cycle: API calls, engine swap, decode. Leaves the hold command in `hold_cmd`.
  void prepare(const std::uint8_t* in, std::size_t n, double arrival) noexcept;

  void publish() noexcept;

  /// After the answer left: bookkeeping, status, log record. `sent` is what actually went out.
  void finish(const MotorCommand& sent, const std::uint8_t* in, std::size_t n, double arrival,
              double sent_time) noexcept;

  std::size_t encode(const MotorCommand& c, std::uint8_t* out, std::size_t cap) noexcept;

  std::size_t processPacket(const std::uint8_t* in, std::size_t n, double arrival, std::uint8_t* out,
                            std::size_t cap) noexcept;

  void cycleOnce(DeviceLink& link, const std::uint8_t* in, std::size_t n, double arrival, std::uint8_t* out) noexcept;

  // ================================================================ threads (locomotion_module.cpp)

  void sleepFor(double s);

  void cycleLoop();

  void watchdogLoop();

  void serviceLoop();

  void logLoop();
};

}  // namespace naowalk::module
