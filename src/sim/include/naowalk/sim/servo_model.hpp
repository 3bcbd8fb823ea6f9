// naowalk::sim::servoTorque — the motor model of one simulated Nao joint: a position servo behind a
// gearbox with play, a torque limit set by LoLA's Stiffness and a DC motor's torque–speed line.
//
// Why this form: B-Human's identification of real Nao leg joints (src/sim/model/README.md §7.1) shows a
// second-order, *underdamped* response (PT2, D 0.64–0.97) with a speed limit V of 4–8 rad/s, and their
// joint-play references (§7.2) show ~1–1.4° of play at the pitch joints. A servo that is a spring-damper
// on a rigid gear train reproduces neither the speed limit nor the play; this model adds both with one
// parameter each, and the calibration (naowalk-sim --scenario joint-response --calibrate) sets kp, kd and
// velocity_max per joint so that the simulated joint, fitted with the same PT2 model, matches those fits.
//
//   e      = q_ref − q                                  position error at the joint (the encoder is on
//                                                        the output shaft, so q is the link angle)
//   e_play = e − clamp(e, −play/2, +play/2)              the gear teeth engage only outside the play:
//                                                        inside it the servo cannot move the link
//   τ      = kp·e_play − kd·q̇                            the motor board's PD (kd acts through the gears)
//   L      = stiffness · torque_max                      LoLA Stiffness is a torque limitation (§6)
//   τ_max  = min(L, L·(1 − q̇/velocity_max))              motor voltage saturation: no driving torque left
//   τ_min  = max(−L, −L·(1 + q̇/velocity_max))            at the no-load speed; braking up to L
//   result = clamp(τ, τ_min, τ_max)                      (velocity_max = 0: no speed limit, ±L)
#pragma once

#include "naowalk/sim/sim_parameters.hpp"

#include <algorithm>

namespace naowalk::sim {

/// Joint torque [N·m] of the servo model above; q_ref, q [rad], qd [rad/s], stiffness in [0, 1].
inline double servoTorque(const ServoGroup& g, double q_ref, double q, double qd, double stiffness) noexcept {
  const double e = q_ref - q;
  const double half_play = 0.5 * g.play;
  const double e_play = e - std::clamp(e, -half_play, half_play);
  const double tau = g.kp * e_play - g.kd * qd;
  const double limit = stiffness * g.torque_max;
  double hi = limit, lo = -limit;
  if (g.velocity_max > 0.0) {
    hi = std::min(limit, limit * (1.0 - qd / g.velocity_max));
    lo = std::max(-limit, -limit * (1.0 + qd / g.velocity_max));
  }
  return std::clamp(tau, lo, hi);
}

}  // namespace naowalk::sim
