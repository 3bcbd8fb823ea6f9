// naowalk::sim::achievedVelocity — the speed a simulated walk really reached (internal to src/sim): the mean
// ground-truth torso velocity over a stretch of a trace, in the robot's own frame, as a walk request states it
// (vx forward, vy left, vθ counter-clockwise). Used by the speed sweep and the field-walk regression (issue 13).
//
// vx, vy: the sum of the torso's displacements between consecutive rows, each turned into the robot frame at its
// mid-yaw, over the stretch's duration — so a robot that turns while it walks forward counts its forward progress,
// not its chord in the start frame; the sideways sway of a step cancels over the steps of the stretch. vθ: the
// unwrapped yaw difference over the duration. Rows are anything with `time` [s] and `torso` (Pose2, yaw
// unwrapped: TraceRow, LoopRow).
#pragma once

#include "naowalk/types.hpp"

#include <cmath>
#include <vector>

namespace naowalk::sim {

struct WalkVelocity {
  bool valid = false;  ///< the stretch held at least two rows
  double vx = 0.0;      ///< m/s, forward
  double vy = 0.0;      ///< m/s, left
  double vtheta = 0.0;  ///< rad/s, counter-clockwise
  double seconds = 0.0; ///< length of the stretch measured
};

/// The mean velocity over the rows with from ≤ time ≤ to (invalid if fewer than two).
template <class Row>
WalkVelocity achievedVelocity(const std::vector<Row>& rows, double from, double to) {
  WalkVelocity v;
  const Row* first = nullptr;
  const Row* last = nullptr;
  double fx = 0.0, fy = 0.0;
  for (const Row& r : rows) {
    if (r.time < from - 1e-9 || r.time > to + 1e-9) continue;
    if (last) {
      const double dx = r.torso.x - last->torso.x, dy = r.torso.y - last->torso.y;
      const double yaw = 0.5 * (r.torso.theta + last->torso.theta);
      fx += std::cos(yaw) * dx + std::sin(yaw) * dy;
      fy += -std::sin(yaw) * dx + std::cos(yaw) * dy;
    } else {
      first = &r;
    }
    last = &r;
  }
  if (!first || last == first || !(last->time > first->time)) return v;
  v.valid = true;
  v.seconds = last->time - first->time;
  v.vx = fx / v.seconds;
  v.vy = fy / v.seconds;
  v.vtheta = (last->torso.theta - first->torso.theta) / v.seconds;
  return v;
}

}  // namespace naowalk::sim
