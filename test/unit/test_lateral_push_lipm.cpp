// Idealised lateral push test of the step-timing controller (paper-notes.md §3, last paragraph).
//
// Plant: the lateral linear inverted pendulum ÿ = k²(y − p) integrated exactly over each cycle with a
// constant ZMP p. The ZMP is what the preview MPC (PreviewMpc, perfect state) commanded 4 cycles before
// (system lag), clipped to the support polygon of the moment: the sole of the support foot (outer edge
// 0.050 m, inner edge 0.039 m from the foot centre) in single support, both soles in double support.
// The MPC works on a Smith-predicted state (the measured state propagated through the 4 ZMP commands
// already on their way), so it compensates the lag exactly as long as nothing is clipped.
// Gait: walking on the spot, feet at ±0.05 m, 0.25 s steps, 5 % double support, ZMP reference 0.01 m
// inward of the foot centre, jumping at the support exchange (paper §5).
// Fall: the capture point ξ = y + ẏ/k leaves the outer sole edge of either foot (|ξ| > 0.10 m): from
// there no ZMP inside the soles can bring the CoM back, and the feet cannot be placed further out.
// Push: an instantaneous outward velocity change J/m on the new support foot, φ s after an exchange.
//
// Fixed timing: exchanges every 0.25 s whatever happens. Step timing: StepTimingController decides every
// single-support cycle; a delay shifts this and every later exchange by one cycle.
#include <naowalk/preview_mpc.hpp>
#include <naowalk/step_timing_controller.hpp>

#include "check.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace naowalk;

namespace {

constexpr double kT = 0.01;
constexpr double kH = 0.255;
constexpr double kMass = 5.3;         // kg, Nao (src/sim/model/README.md §2.2: 5.18–5.36 kg)
constexpr double kFootY = 0.05;       // feet 0.1 m apart
constexpr double kOuter = 0.050;      // sole outer edge from the foot centre
constexpr double kInner = 0.039;      // sole inner edge
constexpr double kZmpInward = 0.01;   // ZMP reference offset toward the robot centre
constexpr double kStep = 0.25;        // s per step
constexpr double kDsShare = 0.05;     // double-support share of a step
constexpr int kLag = 4;               // cycles between a command and its effect
constexpr double kStart = 0.5;        // first exchange (standing before)

struct Outcome {
  bool fell = false;
  double fall_time = 0.0;
  int delays = 0;
  double last_delay_time = -1.0;  // s, absolute
  int edge_delays = 0, halfway_delays = 0, cap_hits = 0;
  std::vector<double> exchange_energy;  // E_sw at the cycle before each exchange (nominal runs)
};

// Walking on the spot on the lateral axis. Exchange i switches support to foot i (0 = left).
class LateralWalkSim {
 public:
  LateralWalkSim(const PreviewMpc& mpc, const StepTimingController* timing)
      : mpc_(mpc), timing_(timing), k_(std::sqrt(kGravity / kH)) {
    for (int i = 0; i < kMaxExchanges; ++i) exchanges_[i] = kStart + i * kStep;
    ref_.resize(static_cast<std::size_t>(mpc_.horizon()));
  }

  // Exchange index in effect at time t (−1 before the first).
  int stepIndex(double t) const {
    int i = -1;
    while (i + 1 < kMaxExchanges && exchanges_[i + 1] <= t + 1e-9) ++i;
    return i;
  }
  static double footOf(int i) { return i < 0 ? 0.0 : (i % 2 == 0 ? kFootY : -kFootY); }
  double zmpReference(double t) const {
    const int i = stepIndex(t);
    if (i < 0) return 0.0;
    const double f = footOf(i);
    return f - (f > 0 ? kZmpInward : -kZmpInward);
  }
  bool doubleSupport(double t) const {
    const int i = stepIndex(t);
    return i < 0 || t < exchanges_[i] + kDsShare * kStep - 1e-9;
  }
  double clip(double p, double t) const {
    const int i = stepIndex(t);
    if (doubleSupport(t)) return std::clamp(p, -kFootY - kOuter, kFootY + kOuter);
    const double f = footOf(i);
    return f > 0 ? std::clamp(p, f - kInner, f + kOuter) : std::clamp(p, f - kOuter, f + kInner);
  }
  void integrate(double& y, double& v, double p) const {
    const double c = std::cosh(k_ * kT), s = std::sinh(k_ * kT);
    const double e = y - p;
    y = p + e * c + v / k_ * s;
    v = e * k_ * s + v * c;
  }

  // push_time < 0: no push. Runs until `end`.
  Outcome run(double push_time, double impulse, double end) {
    Outcome out;
    double y = 0.0, v = 0.0;
    std::array<double, kLag> queue{};  // ZMP commands for cycles k .. k+lag−1
    double last_cmd = 0.0;
    double delay_this_step = 0.0;
    int delay_step = -2;
    const int cycles = static_cast<int>(std::lround(end / kT));
    const int push_cycle = push_time < 0 ? -1 : static_cast<int>(std::lround(push_time / kT));
    for (int c = 0; c < cycles; ++c) {
      const double t = c * kT;
      const int i = stepIndex(t);
      if (c == push_cycle) v += impulse / kMass * (footOf(i) >= 0 ? 1.0 : -1.0);  // outward

      // Step timing: single support only, perfect state relative to the support foot centre.
      if (i >= 0 && !doubleSupport(t) && i + 1 < kMaxExchanges) {
        StepTimingInput in;
        const double f = footOf(i);
        in.support = f > 0 ? Side::Left : Side::Right;
        in.com_y = y - f;
        in.com_vy = v;
        in.step_y = footOf(i + 1) - f;
        in.time_to_exchange = exchanges_[i + 1] - t;
        if (delay_step != i) {
          delay_step = i;
          delay_this_step = 0.0;
        }
        in.delay_applied = delay_this_step;
        in.cycle_time = kT;
        if (in.time_to_exchange <= kT * (1 + 1e-6))
          out.exchange_energy.push_back(StepTimingController::orbitalEnergy(
              in.com_y * -sign(in.support), in.com_vy * -sign(in.support),
              in.step_y * -sign(in.support), k_));
        if (timing_) {
          const StepTimingDecision d = timing_->update(in);
          if (d.reason == DelayReason::CapReached) ++out.cap_hits;
          if (d.delay > 0.0) {
            for (int j = i + 1; j < kMaxExchanges; ++j) exchanges_[j] += d.delay;
            delay_this_step += d.delay;
            ++out.delays;
            out.last_delay_time = t;
            if (d.reason == DelayReason::EdgeBound) ++out.edge_delays;
            if (d.reason == DelayReason::HalfwayRule) ++out.halfway_delays;
          }
        }
      }

      // Smith predictor: the state at k + lag after the commands already queued.
      double yp = y, vp = v;
      for (int j = 0; j < kLag; ++j) integrate(yp, vp, clip(queue[j], t + j * kT));
      const Eigen::Vector3d state(yp, vp, k_ * k_ * (yp - last_cmd));
      const double tp = t + kLag * kT;
      for (int j = 0; j < mpc_.horizon(); ++j) ref_[j] = zmpReference(tp + (j + 1) * kT);
      const double u = mpc_.jerk(state, ref_.data());
      const double p_new = mpc_.zmp(mpc_.advance(state, u));
      last_cmd = p_new;

      // Apply this cycle's ZMP (commanded lag cycles ago), clipped to today's support polygon.
      integrate(y, v, clip(queue[0], t));
      for (int j = 0; j + 1 < kLag; ++j) queue[j] = queue[j + 1];
      queue[kLag - 1] = p_new;

      const double xi = y + v / k_;
      if (std::fabs(xi) > kFootY + kOuter || !std::isfinite(xi)) {
        out.fell = true;
        out.fall_time = t + kT;
        return out;
      }
    }
    return out;
  }

  double exchange(int i) const { return exchanges_[i]; }

 private:
  static constexpr int kMaxExchanges = 64;
  const PreviewMpc& mpc_;
  const StepTimingController* timing_;
  double k_;
  std::array<double, kMaxExchanges> exchanges_{};
  std::vector<double> ref_;
};

PreviewMpc makeMpc() {
  PreviewMpc::Parameters p;
  p.cycle_time = kT;
  p.com_height = kH;
  p.r_over_q = 1e-7;
  p.horizon = 150;
  return PreviewMpc(p);
}

constexpr int kPushExchange = 8;  // push after the 9th exchange (t = 2.5 s), onto the left foot
constexpr double kAfterPush = 3.0;

double pushTime(double phase) { return kStart + kPushExchange * kStep + phase; }

struct Scan {
  double max_survived = 0.0;           // N·s, every smaller scanned impulse survived
  double max_capfree = 0.0;            // N·s, largest survived impulse whose delays never hit the cap
  double worst_end_below = 0.0;        // s, latest end of the delays among pushes <= `limit`
  Outcome at_max;                      // outcome of the strongest survived push
};

// Scan the impulse upward in 0.02 N·s steps until the first fall.
Scan scanImpulse(const PreviewMpc& mpc, const StepTimingController* timing, double phase,
                 double limit = 0.0) {
  Scan scan;
  for (double j = 0.02; j < 8.0; j += 0.02) {
    LateralWalkSim sim(mpc, timing);
    const Outcome o = sim.run(pushTime(phase), j, pushTime(phase) + kAfterPush);
    if (o.fell) break;
    scan.max_survived = j;
    scan.at_max = o;
    if (o.cap_hits == 0) scan.max_capfree = j;
    if (j <= limit + 1e-9 && o.delays > 0)
      scan.worst_end_below = std::max(scan.worst_end_below, o.last_delay_time + kT - pushTime(phase));
  }
  return scan;
}

double calibratedTarget(const PreviewMpc& mpc, TargetEnergyCalibrator& cal) {
  LateralWalkSim sim(mpc, nullptr);
  const Outcome o = sim.run(-1.0, 0.0, 3.0);
  for (double e : o.exchange_energy) cal.addExchange(e);
  return cal.target();
}

/// The ideal LIPM gait repeats its exchange energy to a fraction of a percent: the tight margin of the ideal case
/// (the default 0.02 m²/s² is for the scatter of a real or simulated robot, step_timing_controller.hpp).
TargetEnergyCalibrator::Parameters idealCalibration() {
  TargetEnergyCalibrator::Parameters p;
  p.margin = 0.001;
  return p;
}

}  // namespace

TEST_CASE(nominal_gait_calibration_and_silence) {
  const PreviewMpc mpc = makeMpc();
  TargetEnergyCalibrator cal(idealCalibration());
  const double et = calibratedTarget(mpc, cal);
  CHECK(cal.calibrated());
  std::printf("  calibrated E_t = %.5f m^2/s^2 (recorded min %.5f max %.5f)\n", et, cal.minimum(),
              cal.maximum());
  // paper-notes.md §3: the MPC gait's energy at exchange is ≈ −0.037 m²/s² relative to the next foot centre
  // (S = 0.10 m); the nominal exchanges of an undisturbed gait repeat to within a fraction of a percent.
  CHECK_NEAR(et, -0.037, 0.006);
  CHECK_LT(cal.maximum() - cal.minimum(), 0.002);

  // With the calibrated target the rule is silent on the undisturbed gait...
  StepTimingController::Parameters sp;
  sp.target_energy = et;
  const StepTimingController timing(sp);
  LateralWalkSim sim(mpc, &timing);
  const Outcome o = sim.run(-1.0, 0.0, 4.0);
  CHECK(!o.fell);
  CHECK_EQ(o.delays, 0);
  // ...and with the pure-LIPM target (−0.028, paper-notes.md §3) it is not: it delays nominal steps.
  sp.target_energy = -0.028;
  const StepTimingController uncalibrated(sp);
  LateralWalkSim sim2(mpc, &uncalibrated);
  const Outcome o2 = sim2.run(-1.0, 0.0, 4.0);
  std::printf("  uncalibrated target: %d delay cycles in 4 s of nominal walking\n", o2.delays);
  CHECK_GT(o2.delays, 0);
}

TEST_CASE(step_timing_raises_the_survivable_outward_push) {
  const PreviewMpc mpc = makeMpc();
  TargetEnergyCalibrator cal(idealCalibration());
  StepTimingController::Parameters sp;
  sp.target_energy = calibratedTarget(mpc, cal);
  const StepTimingController timing(sp);

  double worst_ratio = 1e9, worst_end = 0.0;
  for (double phase : {0.0, 0.05, 0.10, 0.15, 0.20}) {
    const Scan fixed = scanImpulse(mpc, nullptr, phase);
    // Delay end times are bounded for every push up to 1.2× the fixed-timing limit (pushes fixed timing
    // does not survive); at the survival limit itself they are reported.
    const Scan timed = scanImpulse(mpc, &timing, phase, 1.2 * fixed.max_survived);
    const Outcome& o = timed.at_max;
    const double end_at_max = o.delays > 0 ? o.last_delay_time + kT - pushTime(phase) : 0.0;
    std::printf("  phase %.2f s: fixed %.2f N*s, step timing %.2f N*s (x%.2f); at the max: %d delay "
                "cycles (%d edge, %d 45%%, %d refused by the cap), last %.2f s after the push; "
                "no cap reached up to %.2f N*s; pushes <= %.2f N*s: delays end <= %.2f s after the push\n",
                phase, fixed.max_survived, timed.max_survived,
                timed.max_survived / std::max(fixed.max_survived, 1e-9), o.delays, o.edge_delays,
                o.halfway_delays, o.cap_hits, end_at_max, timed.max_capfree, 1.2 * fixed.max_survived,
                timed.worst_end_below);
    CHECK_GT(fixed.max_survived, 0.5);  // the plant is not trivially fragile
    CHECK_GE(timed.max_survived, 1.4 * fixed.max_survived);
    CHECK_GT(o.delays, 0);
    CHECK_GT(o.edge_delays, 0);
    CHECK_GT(timed.max_capfree, 1.2 * fixed.max_survived);
    CHECK_LE(timed.worst_end_below, 0.7);
    worst_ratio = std::min(worst_ratio, timed.max_survived / fixed.max_survived);
    worst_end = std::max(worst_end, timed.worst_end_below);
  }
  std::printf("  worst ratio x%.2f, latest delay end (pushes <= 1.2x fixed limit) %.2f s after the push\n",
              worst_ratio, worst_end);
}

NAOWALK_TEST_MAIN()
