#include "naowalk/step_timing_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace naowalk {
namespace {

void require(bool ok, const char* name, const char* limit) {
  if (!ok) throw std::invalid_argument(std::string("StepTimingController: ") + name + " must be " + limit);
}

void requireCal(bool ok, const char* name, const char* limit) {
  if (!ok)
    throw std::invalid_argument(std::string("TargetEnergyCalibrator: ") + name + " must be " + limit);
}

bool finite(double v) { return std::isfinite(v); }

}  // namespace

const char* delayReasonName(DelayReason r) {
  switch (r) {
    case DelayReason::None: return "none";
    case DelayReason::EdgeBound: return "edge_bound";
    case DelayReason::HalfwayRule: return "halfway_rule";
    case DelayReason::CapReached: return "cap_reached";
  }
  return "?";
}

const char* orbitCaseName(OrbitCase c) {
  switch (c) {
    case OrbitCase::Apex: return "apex";
    case OrbitCase::TargetMet: return "target_met";
    case OrbitCase::NoApex: return "no_apex";
    case OrbitCase::NoRebound: return "no_rebound";
    case OrbitCase::Invalid: return "invalid";
  }
  return "?";
}

StepTimingController::StepTimingController() : StepTimingController(Parameters{}) {}

StepTimingController::StepTimingController(const Parameters& p) : params_(p) {
  require(finite(p.com_height) && p.com_height > 0.0, "com_height", "finite and > 0 m");
  require(finite(p.gravity) && p.gravity > 0.0, "gravity", "finite and > 0 m/s^2");
  require(finite(p.target_energy), "target_energy", "finite");
  require(finite(p.outer_edge) && p.outer_edge >= 0.0 && p.outer_edge <= 0.2, "outer_edge",
          "in [0, 0.2] m");
  require(finite(p.halfway_fraction) && p.halfway_fraction >= 0.0 && p.halfway_fraction <= 1.0,
          "halfway_fraction", "in [0, 1]");
  require(finite(p.max_total_delay) && p.max_total_delay >= 0.0 && p.max_total_delay <= 5.0,
          "max_total_delay", "in [0, 5] s");
  require(finite(p.ratio_clamp) && p.ratio_clamp > 0.0 && p.ratio_clamp <= 0.1, "ratio_clamp",
          "in (0, 0.1]");
  require(finite(p.min_step) && p.min_step > 0.0, "min_step", "finite and > 0 m");
  require(finite(p.max_delay_travel) && p.max_delay_travel >= 0.0 && p.max_delay_travel <= 1.0,
          "max_delay_travel", "in [0, 1] m");
  require(finite(p.touchdown_window) && p.touchdown_window >= 0.0 && p.touchdown_window <= 1.0,
          "touchdown_window", "in [0, 1] s");
  k_ = std::sqrt(p.gravity / p.com_height);
}

void StepTimingController::setTargetEnergy(double e) noexcept {
  if (finite(e)) params_.target_energy = e;
}

double StepTimingController::orbitalEnergy(double y, double yd, double S, double k) noexcept {
  // Eq. 14 evaluated directly from the state: exact for any orbit, no domain restriction.
  const double e = 0.5 * (yd * yd - k * k * (y - S) * (y - S));
  return finite(e) ? e : 0.0;
}

double StepTimingController::energyOf(const StepTimingInput& in) const noexcept {
  return orbitalEnergy(in.com_y, in.com_vy, in.step_y, k_);
}

ExchangeTiming StepTimingController::solve(double y, double yd, double S, double k, double target_energy,
                                           double ratio_clamp) noexcept {
  ExchangeTiming r;
  if (!finite(y) || !finite(yd) || !finite(S) || !finite(k) || !finite(target_energy) || k <= 0.0 ||
      S <= 0.0 || !(ratio_clamp > 0.0 && ratio_clamp < 1.0)) {
    r.orbit = OrbitCase::Invalid;  // no decision possible: Δt = 0 (never delay on garbage)
    return r;
  }
  const double lim = 1.0 - ratio_clamp;
  const double yd_k = yd / k;
  // Ratio of Eq. 12, clamped (paper-notes.md §3 "ratio → ±1"). For y = 0 it is ±∞ (or 0/0): take the clamp
  // with the sign of ẏ so t_n stays finite and signed like the motion.
  double ratio = 0.0;
  if (y != 0.0) {
    ratio = yd_k / y;
  } else if (yd != 0.0) {
    ratio = yd > 0.0 ? lim : -lim;
  }
  ratio = std::clamp(ratio, -lim, lim);
  r.ratio = ratio;
  r.t_n = std::atanh(ratio) / k;

  const double xi = y + yd_k;  // capture point of this pivot (divergent component of the LIPM)
  if (xi <= 0.0) {
    // The CoM will not rebound toward the next foot: it stalls on the pivot or falls outward.
    r.orbit = OrbitCase::NoRebound;
    r.dt = kNoExchange;
    return r;
  }
  if (std::fabs(yd_k) >= std::fabs(y)) {
    // No apex (|ratio| ≥ 1 before clamping, ξ > 0): already heading to the next foot with surplus.
    r.orbit = OrbitCase::NoApex;
    r.dt = 0.0;
    return r;
  }
  // Apex case; here y > 0 necessarily (|ẏ/k| < |y| and y + ẏ/k > 0). Eq. 13 in its √ form.
  const double unclamped = yd_k / y;
  r.y0 = y * std::sqrt(std::max(0.0, (1.0 - unclamped) * (1.0 + unclamped)));
  const double denom = 2.0 * r.y0 * k * k * S;
  const double num = 2.0 * target_energy + k * k * (S * S + r.y0 * r.y0);
  if (!(denom > 0.0)) {
    // y0 underflowed to 0: the apex sits on the pivot, which never rebounds in finite time.
    r.orbit = OrbitCase::NoRebound;
    r.dt = kNoExchange;
    return r;
  }
  const double arg = num / denom;
  if (!(arg >= 1.0)) {
    // acosh argument < 1: E_sw ≥ E_t even at the apex, i.e. at every instant (paper-notes.md §3).
    r.orbit = OrbitCase::TargetMet;
    r.dt = 0.0;
    return r;
  }
  r.orbit = OrbitCase::Apex;
  double t_s = std::acosh(arg) / k;  // Eq. 15 (rising branch, t_s ≥ 0)
  if (!finite(t_s) || t_s > kNoExchange) t_s = kNoExchange;
  r.t_s = t_s;
  r.dt = std::clamp(t_s - r.t_n, 0.0, kNoExchange);  // already past E_t on the rising branch → 0
  return r;
}

StepTimingDecision StepTimingController::update(const StepTimingInput& in) const noexcept {
  StepTimingDecision d;
  d.dt_schedule = finite(in.time_to_exchange) ? in.time_to_exchange : 0.0;
  d.target_energy = params_.target_energy;
  const bool finite_in = finite(in.com_y) && finite(in.com_vy) && finite(in.step_y) &&
                         finite(in.time_to_exchange) && finite(in.delay_applied) &&
                         finite(in.cycle_time) && in.cycle_time > 0.0;
  if (!finite_in) {
    d.invalid_input = true;
    return d;
  }
  // Mirror into the normalised frame: axis toward the next support foot (paper-notes.md §3).
  const double sigma = in.support == Side::Left ? -1.0 : 1.0;
  const double y = sigma * in.com_y;
  const double yd = sigma * in.com_vy;
  const double S = sigma * in.step_y;
  d.energy = orbitalEnergy(y, yd, S, k_);
  if (!(S >= params_.min_step)) {
    d.invalid_input = true;  // the next origin is not on the far side: Eq. 15 is undefined
    return d;
  }
  d.progress = y / S;

  const ExchangeTiming centre = solve(y, yd, S, k_, params_.target_energy, params_.ratio_clamp);
  const double e = params_.outer_edge;
  const ExchangeTiming edge = solve(y + e, yd, S + e, k_, params_.target_energy, params_.ratio_clamp);
  d.dt_s = centre.dt;
  d.dt_s_min = edge.dt;
  d.t_n = centre.t_n;
  d.y0 = centre.y0;
  d.centre_case = centre.orbit;
  d.edge_case = edge.orbit;
  d.no_rebound = centre.orbit == OrbitCase::NoRebound;
  d.not_recoverable = edge.orbit == OrbitCase::NoRebound;

  const double T = in.cycle_time;
  d.touchdown = in.swing_foot_loaded && in.time_to_exchange <= params_.touchdown_window;
  if (d.touchdown) return d;
  DelayReason want = DelayReason::None;
  if (in.time_to_exchange < edge.dt) {
    want = DelayReason::EdgeBound;  // paper §4.2: Δt_sch < Δt_smin → one more cycle
  } else if (in.time_to_exchange <= T * (1.0 + 1e-6) && d.progress < params_.halfway_fraction) {
    want = DelayReason::HalfwayRule;  // exchange due, CoM not yet 45 % of the way
  }
  if (want != DelayReason::None) {
    if (in.delay_applied + T > delayCap(in.forward_speed) + 1e-9) {
      d.reason = DelayReason::CapReached;
    } else {
      d.reason = want;
      d.delay = T;
    }
  }
  return d;
}

double StepTimingController::delayCap(double forward_speed) const noexcept {
  const double v = finite(forward_speed) ? std::fabs(forward_speed) : 0.0;
  if (params_.max_delay_travel > 0.0 && v * params_.max_total_delay > params_.max_delay_travel)
    return params_.max_delay_travel / v;
  return params_.max_total_delay;
}

// ---- TargetEnergyCalibrator ----

TargetEnergyCalibrator::TargetEnergyCalibrator() : TargetEnergyCalibrator(Parameters{}) {}

TargetEnergyCalibrator::TargetEnergyCalibrator(const Parameters& p) : params_(p) {
  requireCal(p.skip_exchanges >= 0, "skip_exchanges", ">= 0");
  requireCal(p.exchanges >= 1, "exchanges", ">= 1");
  requireCal(finite(p.margin) && p.margin >= 0.0, "margin", "finite and >= 0 m^2/s^2");
  requireCal(finite(p.fallback), "fallback", "finite");
  requireCal(finite(p.plausible_min) && finite(p.plausible_max) && p.plausible_min < p.plausible_max,
             "plausible_min", "finite and < plausible_max");
}

void TargetEnergyCalibrator::reset() noexcept {
  seen_ = 0;
  recorded_ = 0;
  min_ = max_ = 0.0;
}

bool TargetEnergyCalibrator::addExchange(double energy) noexcept {
  if (calibrated()) return false;
  if (!finite(energy) || energy < params_.plausible_min || energy > params_.plausible_max) return false;
  if (seen_ < params_.skip_exchanges) {
    ++seen_;
    return false;
  }
  ++seen_;
  if (recorded_ == 0) {
    min_ = max_ = energy;
  } else {
    min_ = std::min(min_, energy);
    max_ = std::max(max_, energy);
  }
  ++recorded_;
  return true;
}

double TargetEnergyCalibrator::target() const noexcept {
  return calibrated() ? min_ - params_.margin : params_.fallback;
}

}  // namespace naowalk
