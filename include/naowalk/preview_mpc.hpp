// naowalk — PreviewMpc: Wieber's analytic linear model predictive control of the ZMP (one axis).
//
// Implements paper Eqs. 1–6 (Alcaraz-Jiménez et al. 2012, after Wieber, Humanoids 2006) with the
// corrections of paper-notes.md §1:
//
//   x̂_{k+1} = A x̂_k + B u_k        x̂ = [c, ċ, c̈]ᵀ (CoM position, velocity, acceleration), u = jerk  (Eq. 1)
//   p_k     = [1, 0, −h/g] x̂_k      ZMP of the cart-table model                                   (Eq. 2)
//   Z_{k+1..k+N} = Px x̂_k + Pu U_k                                                                (Eqs. 3–5)
//   U_k = −(PuᵀPu + (R/Q) I)⁻¹ Puᵀ (Px x̂_k − Z^ref_{k+1..k+N})                                     (Eq. 6)
//
// Only the first jerk of U_k is applied and the Hessian is constant, so the whole law collapses to one
// gain row G = e₁ᵀ(PuᵀPu + (R/Q)I)⁻¹Puᵀ (1×N) and a state gain Kx = G·Px (1×3), both computed once at
// construction in double precision:
//
//   u_k = Σ_{j=1..N} G_j p^ref_{k+j} − Kx x̂_k            (N + 3 multiply-adds per cycle)
//
// The reference column is p_{k+1}..p_{k+N} (paper-notes.md §1: the garbled Eq. 6 reads as p_k..p_{k+N−1},
// which lags one sample and doubles the peak error at the support jumps). Kx is derived from the
// stored G, so Kx(0) == ΣG and a constant reference is tracked with zero steady-state error.
//
// One instance serves one axis: construct one for x (sagittal) and one for y (lateral); with the
// same parameters the two are identical and one instance may be shared.
//
// Parameters
// | name       | unit   | default  | meaning                                                          |
// |------------|--------|----------|------------------------------------------------------------------|
// | cycle_time | s      | 0.01     | T, control period (10 ms DCM; use 0.012 on a V6 with LoLA)        |
// | com_height | m      | 0.255    | h, constant CoM height of the cart-table / LIPM model             |
// | gravity    | m/s²   | 9.81     | g                                                                 |
// | r_over_q   | –      | 1e-7     | R/Q, weight of the jerk relative to ZMP tracking (paper: 1e-7)   |
// | horizon    | samples| 150      | N, preview length (N·T = 1.5 s by default); 1 ≤ N ≤ 2000          |
//
// Stability: the receding-horizon law has no terminal cost, so it is unstable below a critical
// horizon (paper-notes.md §1: N* = 52 / 67 / 84 at R/Q = 1e-6 / 1e-7 / 1e-8, h = 0.255 m, T = 0.01 s; the
// closed loop A − B·Kx has spectral radius 1.049 at N = 50). The constructor computes the spectral
// radius and refuses an unstable combination with std::invalid_argument naming the horizon and the
// critical value it found. Use N ≥ 100; beyond ~150 samples the gains equal infinite-horizon LQ
// preview control (they decay by e^(−ωT) ≈ 0.94 per sample).
#pragma once

#include <naowalk/types.hpp>

#include <Eigen/Core>

namespace naowalk {

class PreviewMpc {
 public:
  struct Parameters {
    double cycle_time = 0.01;   ///< T [s]
    double com_height = 0.255;  ///< h [m]
    double gravity = kGravity;  ///< g [m/s²]
    double r_over_q = 1e-7;     ///< R/Q jerk weight relative to ZMP tracking
    int horizon = 150;          ///< N samples of preview
  };

  /// Largest accepted horizon: the construction is O(N³) and the gains are negligible long before.
  static constexpr int kMaxHorizon = 2000;

  /// Validates `p` (finite positive T, h, g, R/Q; 1 ≤ N ≤ kMaxHorizon; stable closed loop) and
  /// computes G and Kx. Throws std::invalid_argument naming the offending parameter and the limit.
  explicit PreviewMpc(const Parameters& p);

  /// The law u_k = Σ_{j=1..N} G_j p_{k+j} − Kx x̂_k. `zmp_reference` points to N contiguous samples
  /// p_{k+1}..p_{k+N} (the ZMP wanted at the next N sampling instants). Bounded work (N + 3
  /// multiply-adds), no allocation. Degenerate input: a null `zmp_reference` means "hold the current
  /// ZMP of `state`"; a non-finite result (NaN/inf in the input) yields 0 (keep the acceleration).
  double jerk(const Eigen::Vector3d& state, const double* zmp_reference) const noexcept;

  /// One step of the model, A x̂ + B u (Eq. 1). A non-finite jerk is treated as 0 and non-finite
  /// state components as 0, so the result is always finite for finite-magnitude inputs.
  Eigen::Vector3d advance(const Eigen::Vector3d& state, double jerk) const noexcept;

  /// ZMP of the cart-table model, [1, 0, −h/g] x̂ (Eq. 2). Returns 0 for a non-finite state.
  double zmp(const Eigen::Vector3d& state) const noexcept;

  /// G (length N): weight of p_{k+j} in the law, j = 1..N.
  const Eigen::VectorXd& gainRow() const noexcept { return gain_row_; }
  /// Kx = G·Px (1×3); Kx(0) == ΣG.
  const Eigen::RowVector3d& stateGain() const noexcept { return state_gain_; }
  /// Spectral radius of the closed loop A − B·Kx (computed at construction, < 1).
  double spectralRadius() const noexcept { return spectral_radius_; }
  int horizon() const noexcept { return params_.horizon; }
  const Parameters& parameters() const noexcept { return params_; }

  /// A for period T (Eq. 1).
  static Eigen::Matrix3d systemMatrix(double T);
  /// B for period T (Eq. 1).
  static Eigen::Vector3d inputMatrix(double T);
  /// Px (N×3), row i (1-based) = [1, iT, i²T²/2 − h/g] (Eq. 5). Validates T, h, g, N.
  static Eigen::MatrixXd stateToZmp(const Parameters& p);
  /// Pu (N×N) lower-triangular Toeplitz, Pu(i,j) = (1 + 3d + 3d²)T³/6 − T·h/g with d = i − j ≥ 0
  /// (Eq. 4 with the paper-notes.md §1 corrections). Validates T, h, g, N.
  static Eigen::MatrixXd jerkToZmp(const Parameters& p);

 private:
  Parameters params_;
  Eigen::VectorXd gain_row_;
  Eigen::RowVector3d state_gain_;
  Eigen::Matrix3d a_;
  Eigen::Vector3d b_;
  double zmp_factor_ = 0.0;  // h/g
  double spectral_radius_ = 0.0;
};

}  // namespace naowalk
