// naowalk::sim::achievedVelocity, strideVelocity — the speed a simulated walk really reached (internal to src/sim),
// in the robot's own frame, as a walk request states it (vx forward, vy left, vθ counter-clockwise), over a stretch
// of a trace: strideVelocity from the feet once per stride (the speed sweep, the field-walk regression and a
// scenario's metrics.json, issue 13), achievedVelocity from the torso every row (the velocity recovery below).
//
// achievedVelocity: vx, vy the sum of the torso's displacements between consecutive rows, each turned into the
// robot frame at its mid-yaw, over the stretch's duration — so a robot that turns while it walks forward counts its
// forward progress, not its chord in the start frame; walking straight the sideways sway of a step cancels over
// the steps of the stretch (turning it does not: strideVelocity). vθ: the unwrapped yaw difference over the
// duration. Rows are anything with `time` [s] and `torso` (Pose2, yaw unwrapped: TraceRow, LoopRow), for
// strideVelocity also `exchange`, `feet` and `feet_spread`. velocityRecoveryTime (issue 14): how soon after a push the robot walks its
// velocity request again (scenario metrics.json velocity_recovery_time_s).
#pragma once

#include "naowalk/types.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace naowalk::sim {

struct WalkVelocity {
  bool valid = false;  ///< the stretch held at least two rows
  double vx = 0.0;      ///< m/s, forward
  double vy = 0.0;      ///< m/s, left
  double vtheta = 0.0;  ///< rad/s, counter-clockwise
  double seconds = 0.0; ///< length of the stretch measured
};

/// The displacement from pose a to pose b turned into the robot frame at their mean heading, added to (fx, fy).
inline void addInRobotFrame(const Pose2& a, const Pose2& b, double& fx, double& fy) noexcept {
  const double dx = b.x - a.x, dy = b.y - a.y, yaw = 0.5 * (a.theta + b.theta);
  fx += std::cos(yaw) * dx + std::sin(yaw) * dy;
  fy += -std::sin(yaw) * dx + std::cos(yaw) * dy;
}

/// The mean velocity over the rows in [first, last) with from ≤ time ≤ to (invalid if fewer than two).
template <class It>
WalkVelocity achievedVelocity(It begin, It end, double from, double to) {
  WalkVelocity v;
  It first = end, last = end;
  double fx = 0.0, fy = 0.0;
  for (It r = begin; r != end; ++r) {
    if (r->time < from - 1e-9 || r->time > to + 1e-9) continue;
    if (last != end) {
      addInRobotFrame(last->torso, r->torso, fx, fy);
    } else {
      first = r;
    }
    last = r;
  }
  if (first == end || last == first || !(last->time > first->time)) return v;
  v.valid = true;
  v.seconds = last->time - first->time;
  v.vx = fx / v.seconds;
  v.vy = fy / v.seconds;
  v.vtheta = (last->torso.theta - first->torso.theta) / v.seconds;
  return v;
}

/// The mean velocity over the rows with from ≤ time ≤ to (invalid if fewer than two).
template <class Row>
WalkVelocity achievedVelocity(const std::vector<Row>& rows, double from, double to) {
  return achievedVelocity(rows.begin(), rows.end(), from, to);
}

/// The robot's velocity over the rows with from ≤ time ≤ to, from its feet: what the speed sweep and a scenario's
/// metrics.json report as the velocity reached (issue 13, item 2: tracking and drift). The robot frame of the
/// request (Row::feet: the soles' midpoint and mean yaw) is sampled once per stride, at every second support
/// exchange (Row::exchange) — of the two parities the one whose feet are the more parallel on average
/// (Row::feet_spread; turning, the closing steps) — and each stride's displacement, turned into the robot frame at
/// its mean heading, is summed over the time between the first and the last sample; vθ is the heading difference
/// over that time. Why not the torso (achievedVelocity): the simulated Nao's torso origin is 3 cm behind the
/// midpoint of its feet, so turning on the spot it circles that point — at 0.05 m/s at 1.7 rad/s, which the torso
/// measure reads as a drift — and its sway, faster turning over one support foot than the other, adds 0.01–0.02;
/// a request's velocity is the robot frame's, and sampled at one stride phase neither sway nor a swing foot in
/// flight enters. Invalid with fewer than two samples (a stride).
template <class Row>
WalkVelocity strideVelocity(const std::vector<Row>& rows, double from, double to) {
  std::vector<const Row*> exchanges;  // simulator side, after the run: not the control cycle
  for (const Row& r : rows)
    if (r.exchange && r.time >= from - 1e-9 && r.time <= to + 1e-9) exchanges.push_back(&r);
  double spread[2] = {0.0, 0.0};
  for (std::size_t i = 0; i < exchanges.size(); ++i) spread[i % 2] += exchanges[i]->feet_spread;
  const std::size_t n[2] = {(exchanges.size() + 1) / 2, exchanges.size() / 2};
  const std::size_t parity = (n[1] > 0 && spread[1] / n[1] < spread[0] / std::max<std::size_t>(n[0], 1)) ? 1 : 0;
  WalkVelocity v;
  const Row* first = nullptr;
  const Row* last = nullptr;
  double fx = 0.0, fy = 0.0;
  for (std::size_t i = parity; i < exchanges.size(); i += 2) {
    const Row* r = exchanges[i];
    if (last) {
      addInRobotFrame(last->feet, r->feet, fx, fy);
    } else {
      first = r;
    }
    last = r;
  }
  if (!first || last == first || !(last->time > first->time)) return v;
  v.valid = true;
  v.seconds = last->time - first->time;
  v.vx = fx / v.seconds;
  v.vy = fy / v.seconds;
  v.vtheta = (last->feet.theta - first->feet.theta) / v.seconds;
  return v;
}

/// Which part of the translation velocityRecoveryTime compares with the request: the whole (vx, vy) error, as
/// velocity_recovery_time_s does, or only its forward (vx) or sideways (vy) component, each against the same
/// tolerance · ‖request (vx, vy)‖ — what tells a robot that walks on at the requested speed but drifts sideways
/// (or yaws) after a push from one that has not regained its speed.
enum class VelocityComponent { Translation, Forward, Sideways };

/// velocity_recovery_time_s (issue 14): how long after `from` (a push's end) the robot walks the request
/// (vx, vy, vθ) again. The velocity at a row's time t is the mean over the stride centred on it,
/// [t − window/2, t + window/2] (achievedVelocity: the step's sway cancels). It is within 10 % (`tolerance`)
/// when ‖(vx, vy) − request‖ ≤ tolerance · ‖request (vx, vy)‖ (if the request translates; `component` Forward or
/// Sideways: |vx − request vx| or |vy − request vy| instead of the norm) and |vθ − request vθ| ≤ tolerance ·
/// |request vθ| (if it turns). Recovered at the first row time t ≥ from from which on the velocity stays within it
/// for `hold` s (every row of [t, t + hold]); the result is t − from.
/// −1: never (also: the trace ends before t + hold + window/2), or a zero request (nothing to be within 10 %
/// of). Rows: time-sorted, with `time` [s] and `torso` (Pose2, yaw unwrapped).
template <class Row>
double velocityRecoveryTime(const std::vector<Row>& rows, double from, double vx, double vy, double vtheta,
                            VelocityComponent component = VelocityComponent::Translation, double window = 0.5,
                            double hold = 0.5, double tolerance = 0.1) {
  const double speed = std::hypot(vx, vy);
  if (rows.empty() || (speed <= 0.0 && vtheta == 0.0)) return -1.0;
  const double half = 0.5 * window;
  const double last_centre = rows.back().time - half;
  // The rows of a window by bisection (the rows are sorted; achievedVelocity picks the exact ones from them).
  auto at = [&](double t) {
    return std::lower_bound(rows.begin(), rows.end(), t, [](const Row& r, double x) { return r.time < x; });
  };
  bool in_run = false;
  double run_start = 0.0;
  for (auto r = at(from - 1e-9); r != rows.end() && r->time <= last_centre + 1e-9; ++r) {
    const WalkVelocity v = achievedVelocity(at(r->time - half - 1e-6), at(r->time + half + 1e-6), r->time - half,
                                            r->time + half);
    const double error = component == VelocityComponent::Forward    ? std::fabs(v.vx - vx)
                         : component == VelocityComponent::Sideways ? std::fabs(v.vy - vy)
                                                                    : std::hypot(v.vx - vx, v.vy - vy);
    const bool within = v.valid && (speed <= 0.0 || error <= tolerance * speed) &&
                        (vtheta == 0.0 || std::fabs(v.vtheta - vtheta) <= tolerance * std::fabs(vtheta));
    if (!within) {
      in_run = false;
      continue;
    }
    if (!in_run) in_run = true, run_start = r->time;
    if (r->time - run_start >= hold - 1e-9) return run_start - from;
  }
  return -1.0;
}

}  // namespace naowalk::sim
