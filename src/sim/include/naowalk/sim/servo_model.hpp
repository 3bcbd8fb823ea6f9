// naowalk::sim::ServoModel — the motor model of one simulated Nao joint: the motor board's reference filter
// (a PT2 with a speed limit) in front of a PD position servo behind a gearbox with play, whose torque is
// limited by LoLA's Stiffness.
//
// Why this form. B-Human's identification of real Nao leg joints (src/sim/model/README.md §7.1) shows a
// second-order, underdamped response (PT2: T 19–31 ms, D 0.64–0.97) with a speed limit V of 4–8.4 rad/s,
// nearly the same T for every leg joint although their link inertias differ fifty-fold, and their
// joint-play monitor (§7.2) rates a robot whose measured angles stray ≥ 5° from the commands while standing
// and walking as worn: the real joints are stiff under load. A PD servo alone matched to those fits in the
// air gets its stiffness from the inertia (kp = J/T², ~10 N·m/rad at the ankle pitch): such a robot leans
// ~6.7° forward standing (measured with this model), which the play monitor would call worn. So the
// response that the fits describe is put where its load independence says it comes from — a filter on the
// motor board between the commands — and the servo behind it keeps the stiffness that holds the robot up:
//
//   r̈ = (u − r − 2·D_f·T_f·ṙ) / T_f²,  |ṙ| ≤ velocity_max   reference filter (filter_time T_f > 0; else r = u,
//                                                            moving toward u at ≤ velocity_max if that is > 0)
//   e      = r − q                                          q: the link angle (the encoder is on the output)
//   e_play = e − clamp(e, −play/2, +play/2)                 the gear teeth engage only outside the play
//   τ      = kp·e_play + kd·(ṙ − q̇)                         the servo's PD on the filtered reference
//   result = clamp(τ, −L, L),  L = stiffness · torque_max   LoLA Stiffness is a torque limitation (§6)
//
// The calibration (naowalk-sim --scenario joint-response --calibrate) sets T_f, D_f and velocity_max per
// joint so that the simulated joint, fitted with the same PT2, matches the real fits; kp, kd stay.
#pragma once

#include "naowalk/sim/sim_parameters.hpp"

#include <algorithm>

namespace naowalk::sim {

/// One joint's servo state: the filtered reference and its rate.
struct ServoState {
  double r = 0.0;   ///< rad
  double rd = 0.0;  ///< rad/s
};

/// Advance the reference filter by dt [s] toward the command u [rad] (semi-implicit Euler).
inline void filterReference(const ServoGroup& g, double u, double dt, ServoState& s) noexcept {
  const double v = g.velocity_max > 0.0 ? g.velocity_max : 1e9;
  if (g.filter_time > 0.0) {
    const double T = g.filter_time;
    s.rd += dt * (u - s.r - 2.0 * g.filter_damping * T * s.rd) / (T * T);
    s.rd = std::clamp(s.rd, -v, v);
    s.r += dt * s.rd;
  } else {
    const double step = std::clamp(u - s.r, -v * dt, v * dt);
    s.rd = step / dt;
    s.r += step;
  }
}

/// Joint torque [N·m] for the filtered reference s, link angle q [rad], rate qd [rad/s], stiffness in [0, 1].
inline double servoTorque(const ServoGroup& g, const ServoState& s, double q, double qd, double stiffness) noexcept {
  const double e = s.r - q;
  const double half_play = 0.5 * g.play;
  const double e_play = e - std::clamp(e, -half_play, half_play);
  const double limit = stiffness * g.torque_max;
  return std::clamp(g.kp * e_play + g.kd * (s.rd - qd), -limit, limit);
}

}  // namespace naowalk::sim
