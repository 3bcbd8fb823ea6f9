// naowalk — PreviewMpc: construction of the analytic LMPC gains and the per-cycle law.
// See include/naowalk/preview_mpc.hpp and paper-notes.md §1.
#include <naowalk/preview_mpc.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace naowalk {
namespace {

bool positiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

[[noreturn]] void reject(const std::string& what) {
  throw std::invalid_argument("PreviewMpc: " + what);
}

// The structural parameters every closed form needs (the stability check comes later).
void validateShape(const PreviewMpc::Parameters& p) {
  auto need_positive = [](double v, const char* name, const char* unit) {
    if (!positiveFinite(v)) {
      std::ostringstream os;
      os << name << '=' << v << unit << " must be finite and > 0";
      reject(os.str());
    }
  };
  need_positive(p.cycle_time, "cycle_time T", " s");
  need_positive(p.com_height, "com_height h", " m");
  need_positive(p.gravity, "gravity g", " m/s^2");
  if (p.horizon < 1 || p.horizon > PreviewMpc::kMaxHorizon) {
    std::ostringstream os;
    os << "horizon N=" << p.horizon << " must be in [1, " << PreviewMpc::kMaxHorizon << "] samples";
    reject(os.str());
  }
}

void validateAll(const PreviewMpc::Parameters& p) {
  validateShape(p);
  if (!positiveFinite(p.r_over_q)) {
    std::ostringstream os;
    os << "r_over_q R/Q=" << p.r_over_q << " must be finite and > 0";
    reject(os.str());
  }
}

struct Gains {
  Eigen::VectorXd g;
  Eigen::RowVector3d kx;
  double radius = 0.0;
  bool ok = false;  // H factorised and all gains finite
};

// G = e₁ᵀ H⁻¹ Puᵀ with H = PuᵀPu + (R/Q)I (paper-notes.md §1). H is symmetric, so e₁ᵀH⁻¹ = (H⁻¹e₁)ᵀ and
// Gᵀ = Pu·(H⁻¹e₁): one Cholesky factorisation and one solve. cond(H) ≤ ~1e6 for N ≤ 150, far
// inside double precision (paper-notes.md §1); the test cross-checks against QR of [Pu; √(R/Q) I].
Gains computeGains(const PreviewMpc::Parameters& p) {
  Gains out;
  const int n = p.horizon;
  const Eigen::MatrixXd px = PreviewMpc::stateToZmp(p);
  const Eigen::MatrixXd pu = PreviewMpc::jerkToZmp(p);
  Eigen::MatrixXd h = Eigen::MatrixXd::Identity(n, n) * p.r_over_q;
  h.selfadjointView<Eigen::Lower>().rankUpdate(pu.transpose());
  const Eigen::LLT<Eigen::MatrixXd, Eigen::Lower> llt(h);
  if (llt.info() != Eigen::Success) return out;
  const Eigen::VectorXd v = llt.solve(Eigen::VectorXd::Unit(n, 0));
  out.g = pu * v;
  // Kx from the stored G, so Kx(0) = ΣG·1 exactly up to rounding (zero steady-state ZMP error).
  out.kx = out.g.transpose() * px;
  if (!out.g.allFinite() || !out.kx.allFinite()) return out;
  const Eigen::Matrix3d closed = PreviewMpc::systemMatrix(p.cycle_time) -
                                 PreviewMpc::inputMatrix(p.cycle_time) * out.kx;
  const Eigen::EigenSolver<Eigen::Matrix3d> es(closed, /*computeEigenvectors=*/false);
  if (es.info() != Eigen::Success) return out;
  out.radius = es.eigenvalues().cwiseAbs().maxCoeff();
  out.ok = std::isfinite(out.radius);
  return out;
}

bool stable(const PreviewMpc::Parameters& p) {
  const Gains g = computeGains(p);
  return g.ok && g.radius < 1.0;
}

// Smallest stable horizon ≥ p.horizon + 1, or 0 if none up to kMaxHorizon. Only used to write the
// error message. Doubling then bisection assumes stability is monotone in N above the critical
// horizon, which holds for this cost (paper-notes.md §1: N* = 52/67/84); hence the "≈" in the message.
int criticalHorizon(PreviewMpc::Parameters p) {
  int lo = p.horizon;  // known unstable
  int hi = lo;
  for (;;) {
    hi = hi * 2 > PreviewMpc::kMaxHorizon ? PreviewMpc::kMaxHorizon : hi * 2;
    p.horizon = hi;
    if (stable(p)) break;
    if (hi == PreviewMpc::kMaxHorizon) return 0;
    lo = hi;
  }
  while (hi - lo > 1) {
    const int mid = lo + (hi - lo) / 2;
    p.horizon = mid;
    (stable(p) ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace

Eigen::Matrix3d PreviewMpc::systemMatrix(double T) {
  Eigen::Matrix3d a;
  a << 1.0, T, T * T / 2.0,  //
      0.0, 1.0, T,           //
      0.0, 0.0, 1.0;
  return a;
}

Eigen::Vector3d PreviewMpc::inputMatrix(double T) {
  return Eigen::Vector3d(T * T * T / 6.0, T * T / 2.0, T);
}

Eigen::MatrixXd PreviewMpc::stateToZmp(const Parameters& p) {
  validateShape(p);
  const double t = p.cycle_time;
  const double hg = p.com_height / p.gravity;
  Eigen::MatrixXd px(p.horizon, 3);
  for (int i = 1; i <= p.horizon; ++i) {
    // Eq. 5: the ZMP at sample k+i seen from x̂_k.
    px(i - 1, 0) = 1.0;
    px(i - 1, 1) = i * t;
    px(i - 1, 2) = i * i * t * t / 2.0 - hg;
  }
  return px;
}

Eigen::MatrixXd PreviewMpc::jerkToZmp(const Parameters& p) {
  validateShape(p);
  const int n = p.horizon;
  const double t = p.cycle_time;
  const double hg = p.com_height / p.gravity;
  // Eq. 4 as corrected in paper-notes.md §1: every entry depends on d = i − j only (Toeplitz), and the
  // diagonal is T³/6 − T·h/g (the printed top-left lacks −T·h/g).
  Eigen::VectorXd column(n);
  for (int d = 0; d < n; ++d) {
    const double dd = d;
    column(d) = (1.0 + 3.0 * dd + 3.0 * dd * dd) * t * t * t / 6.0 - t * hg;
  }
  Eigen::MatrixXd pu = Eigen::MatrixXd::Zero(n, n);
  for (int j = 0; j < n; ++j) pu.col(j).tail(n - j) = column.head(n - j);
  return pu;
}

PreviewMpc::PreviewMpc(const Parameters& p) : params_(p) {
  validateAll(p);
  const Gains gains = computeGains(p);
  if (!gains.ok) {
    std::ostringstream os;
    os << "the gain computation failed (H = PuᵀPu + (R/Q)I not positive definite in double) for T="
       << p.cycle_time << ", h=" << p.com_height << ", g=" << p.gravity << ", R/Q=" << p.r_over_q
       << ", N=" << p.horizon << "; increase r_over_q or reduce the horizon";
    reject(os.str());
  }
  if (!(gains.radius < 1.0)) {
    const int critical = criticalHorizon(p);
    std::ostringstream os;
    os.precision(4);
    os << "horizon N=" << p.horizon << " gives an unstable closed loop (spectral radius "
       << gains.radius << " >= 1) for T=" << p.cycle_time << ", h=" << p.com_height
       << ", R/Q=" << p.r_over_q << "; ";
    if (critical > 0)
      os << "increase the horizon (critical N≈" << critical << " at R/Q=" << p.r_over_q << ")";
    else
      os << "no horizon up to N=" << kMaxHorizon << " is stable; change r_over_q";
    reject(os.str());
  }
  gain_row_ = gains.g;
  state_gain_ = gains.kx;
  spectral_radius_ = gains.radius;
  a_ = systemMatrix(p.cycle_time);
  b_ = inputMatrix(p.cycle_time);
  zmp_factor_ = p.com_height / p.gravity;
}

double PreviewMpc::jerk(const Eigen::Vector3d& state, const double* zmp_reference) const noexcept {
  double u = 0.0;
  if (zmp_reference != nullptr) {
    // A Map wraps the caller's samples without copying; Eigen's dot vectorises the N products.
    u = gain_row_.dot(Eigen::Map<const Eigen::VectorXd>(zmp_reference, params_.horizon));
  } else {
    // No preview: ask for the current ZMP for the whole horizon (Σ G_j · p_now).
    u = state_gain_(0) * zmp(state);
  }
  u -= state_gain_.dot(state);
  // NaN/inf input must not reach the joints: zero jerk keeps the current acceleration.
  return std::isfinite(u) ? u : 0.0;
}

Eigen::Vector3d PreviewMpc::advance(const Eigen::Vector3d& state, double jerk) const noexcept {
  const double u = std::isfinite(jerk) ? jerk : 0.0;
  const Eigen::Vector3d x = state.unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; });
  Eigen::Vector3d next = a_ * x + b_ * u;
  // Finite inputs of absurd magnitude can still overflow; keep the promise of a finite result.
  if (!next.allFinite()) next = x;
  return next;
}

double PreviewMpc::zmp(const Eigen::Vector3d& state) const noexcept {
  const double p = state(0) - zmp_factor_ * state(2);
  return std::isfinite(p) ? p : 0.0;
}

}  // namespace naowalk
