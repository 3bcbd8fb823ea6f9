// Tests of PreviewMpc against brute-force model propagation, the paper-notes.md §1 gain table and the
// ideal cart-table closed loop on the walking-on-the-spot reference.
#include <naowalk/preview_mpc.hpp>

#include "allocation_counter.hpp"
#include "check.hpp"

#include <Eigen/QR>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

using naowalk::PreviewMpc;

namespace {

PreviewMpc::Parameters params(double T, double h, int n, double r_over_q = 1e-7) {
  PreviewMpc::Parameters p;
  p.cycle_time = T;
  p.com_height = h;
  p.r_over_q = r_over_q;
  p.horizon = n;
  return p;
}

// Walking on the spot (feet 0.1 m apart, ZMP 0.01 m inward of the foot centre → ±0.04 m), 0.25 s
// steps, the first 5 % of each step a linear double-support transfer from the previous foot's ZMP.
// Standing (ZMP 0) before `start`. The first support foot is the left one (+y).
struct SpotReference {
  double T = 0.01;
  double step = 0.25;
  double ds_share = 0.05;
  double amplitude = 0.04;
  double start = 0.5;

  double target(int s) const { return s < 0 ? 0.0 : (s % 2 == 0 ? amplitude : -amplitude); }
  double at(int k) const {
    const double t = k * T - start;
    if (t < 0.0) return 0.0;
    const int s = static_cast<int>(std::floor(t / step + 1e-9));
    const double phase = (t - s * step) / step;  // 0..1 within step s
    if (phase < ds_share) {  // false for ds_share = 0: an instantaneous jump
      const double w = phase / ds_share;
      return target(s - 1) + (target(s) - target(s - 1)) * w;
    }
    return target(s);
  }
  // Middle half of the single-support phase (phase in [ds + (1−ds)/4, ds + 3(1−ds)/4]).
  bool midStep(int k) const {
    const double t = k * T - start;
    if (t < 0.0) return false;
    const int s = static_cast<int>(std::floor(t / step + 1e-9));
    const double phase = (t - s * step) / step;
    const double ss = 1.0 - ds_share;
    return phase >= ds_share + 0.25 * ss && phase <= ds_share + 0.75 * ss;
  }
};

struct Tracking {
  double rms = 0.0;
  double max_error = 0.0;
  double mid_rms = 0.0;
  double amplitude = 0.0;       // half of peak-to-peak CoM y in the last full period
  double peak_change = 0.0;     // |max CoM y of the 1st period after the skip − max of the 2nd|
};

// Ideal closed loop x̂_{k+1} = A x̂_k + B u_k, u_k from the MPC fed with p_{k+1+shift}..; the
// error at sample k+1 is zmp(x̂_{k+1}) − p_{k+1}. shift = 0 is the correct alignment, shift = −1
// feeds p_k..p_{k+N−1} (the misreading of Eq. 6).
Tracking simulate(const PreviewMpc& mpc, int shift, double ds_share = 0.05, double duration = 8.0,
                  double skip = 2.0) {
  SpotReference ref;
  ref.ds_share = ds_share;
  const int n = mpc.horizon();
  const int steps = static_cast<int>(std::lround(duration / ref.T));
  std::vector<double> p(static_cast<std::size_t>(steps + n + 2));
  for (std::size_t k = 0; k < p.size(); ++k) p[k] = ref.at(static_cast<int>(k));

  const int period = static_cast<int>(std::lround(2.0 * ref.step / ref.T));
  const int skip_k = static_cast<int>(std::lround(skip / ref.T));
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  double sum2 = 0.0, mid2 = 0.0;
  int count = 0, mid_count = 0;
  Tracking out;
  std::vector<double> com(static_cast<std::size_t>(steps + 1), 0.0);
  for (int k = 0; k < steps; ++k) {
    const int first = std::max(0, k + 1 + shift);
    x = mpc.advance(x, mpc.jerk(x, &p[static_cast<std::size_t>(first)]));
    com[static_cast<std::size_t>(k + 1)] = x(0);
    if (k + 1 < skip_k) continue;
    const double e = mpc.zmp(x) - p[static_cast<std::size_t>(k + 1)];
    sum2 += e * e;
    ++count;
    out.max_error = std::max(out.max_error, std::fabs(e));
    if (ref.midStep(k + 1)) {
      mid2 += e * e;
      ++mid_count;
    }
  }
  out.rms = std::sqrt(sum2 / count);
  out.mid_rms = std::sqrt(mid2 / mid_count);
  auto window_max = [&](int end) {
    return *std::max_element(com.begin() + (end - period), com.begin() + end);
  };
  auto window_min = [&](int end) {
    return *std::min_element(com.begin() + (end - period), com.begin() + end);
  };
  const int end = steps + 1;
  out.amplitude = 0.5 * (window_max(end) - window_min(end));
  // Steady state already reached when measuring starts: the two periods right after the skip agree.
  out.peak_change = std::fabs(window_max(skip_k + 2 * period) - window_max(skip_k + period));
  return out;
}

}  // namespace

TEST_CASE(closed_forms_equal_brute_force_propagation) {
  for (const auto& p : {params(0.01, 0.255, 20), params(0.012, 0.26, 35), params(0.02, 0.3, 7)}) {
    const Eigen::Matrix3d a = PreviewMpc::systemMatrix(p.cycle_time);
    const Eigen::Vector3d b = PreviewMpc::inputMatrix(p.cycle_time);
    const Eigen::RowVector3d c(1.0, 0.0, -p.com_height / p.gravity);
    const Eigen::MatrixXd px = PreviewMpc::stateToZmp(p);
    const Eigen::MatrixXd pu = PreviewMpc::jerkToZmp(p);
    const int n = p.horizon;
    CHECK_EQ(px.rows(), n);
    CHECK_EQ(px.cols(), 3);
    CHECK_EQ(pu.rows(), n);
    CHECK_EQ(pu.cols(), n);
    // Px: ZMP at k+i from a unit initial state, zero input.
    for (int col = 0; col < 3; ++col) {
      Eigen::Vector3d x = Eigen::Vector3d::Unit(col);
      for (int i = 1; i <= n; ++i) {
        x = a * x;
        CHECK_NEAR(px(i - 1, col), c * x, 1e-12);
      }
    }
    // Pu: column j = ZMP response at k+1..k+N to a unit jerk u_{k+j−1}, zero initial state.
    double worst = 0.0;
    for (int j = 1; j <= n; ++j) {
      Eigen::Vector3d x = Eigen::Vector3d::Zero();
      for (int i = 1; i <= n; ++i) {
        x = a * x + b * (i == j ? 1.0 : 0.0);
        worst = std::max(worst, std::fabs(pu(i - 1, j - 1) - c * x));
      }
    }
    CHECK_LE(worst, 1e-12);
  }
  // The Eq. 4 corrections: top-left carries −T h/g; bottom-left is (1 − 3N + 3N²)T³/6 − T h/g.
  const auto p = params(0.01, 0.255, 150);
  const Eigen::MatrixXd pu = PreviewMpc::jerkToZmp(p);
  const double t = 0.01, hg = 0.255 / naowalk::kGravity, n = 150;
  CHECK_NEAR(pu(0, 0), t * t * t / 6.0 - t * hg, 1e-15);
  CHECK_NEAR(pu(149, 0), (1.0 - 3.0 * n + 3.0 * n * n) * t * t * t / 6.0 - t * hg, 1e-15);
  CHECK_EQ(pu(0, 1), 0.0);
}

TEST_CASE(gains_match_notes_table) {
  const PreviewMpc mpc150(params(0.01, 0.255, 150));
  const Eigen::RowVector3d kx = mpc150.stateGain();
  CHECK_EQ(mpc150.gainRow().size(), 150);
  CHECK_NEAR(kx(0), mpc150.gainRow().sum(), 1e-9);
  CHECK_NEAR(kx(0), 1996.1, 1996.1e-3);
  CHECK_NEAR(kx(1), 678.7, 678.7e-3);
  CHECK_NEAR(kx(2), 63.51, 63.51e-3);
  CHECK_NEAR(mpc150.spectralRadius(), 0.942, 1e-3);
  // paper-notes.md: the first two G_j are negative (non-minimum phase); the rest decay ≈ e^(−ωT) per sample.
  CHECK_LT(mpc150.gainRow()(0), 0.0);
  CHECK_LT(mpc150.gainRow()(1), 0.0);
  const double ratio = mpc150.gainRow()(30) / mpc150.gainRow()(20);
  CHECK_NEAR(ratio, std::pow(std::exp(-std::sqrt(naowalk::kGravity / 0.255) * 0.01), 10), 0.05);

  const PreviewMpc mpc100(params(0.01, 0.255, 100));
  CHECK_NEAR(mpc100.stateGain()(0), 1935.7, 1935.7e-3);
  CHECK_NEAR(mpc100.stateGain()(1), 668.3, 668.3e-3);
  CHECK_NEAR(mpc100.stateGain()(2), 63.38, 63.38e-3);
  CHECK_NEAR(mpc100.stateGain()(0), mpc100.gainRow().sum(), 1e-9);
  CHECK_NEAR(mpc100.spectralRadius(), 0.943, 1e-3);
  CHECK_EQ(mpc100.horizon(), 100);
  CHECK_EQ(mpc100.parameters().r_over_q, 1e-7);
}

TEST_CASE(gain_row_matches_qr_of_stacked_least_squares) {
  // Independent route to G: QR of [Pu; √(R/Q) I] solves the same least-squares problem without
  // forming H (paper-notes.md §1 cond(H) = 8.5e5 at N = 150).
  const auto p = params(0.01, 0.255, 150);
  const PreviewMpc mpc(p);
  const Eigen::MatrixXd pu = PreviewMpc::jerkToZmp(p);
  const int n = p.horizon;
  Eigen::MatrixXd stacked(2 * n, n);
  stacked << pu, std::sqrt(p.r_over_q) * Eigen::MatrixXd::Identity(n, n);
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(stacked);
  // U = argmin |stacked U − [z; 0]|; G row = first row of the pseudo-inverse restricted to the
  // top block: solve for each unit z and take U(0).
  Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(2 * n, n);
  rhs.topRows(n).setIdentity();
  const Eigen::MatrixXd sol = qr.solve(rhs);
  const Eigen::VectorXd g_qr = sol.row(0).transpose();
  const double rel = (g_qr - mpc.gainRow()).norm() / g_qr.norm();
  CHECK_LT(rel, 1e-8);
}

TEST_CASE(unstable_horizon_refused_with_message) {
  CHECK_THROWS_WITH(PreviewMpc(params(0.01, 0.255, 50)), std::invalid_argument, "horizon N=50");
  CHECK_THROWS_WITH(PreviewMpc(params(0.01, 0.255, 50)), std::invalid_argument,
                    "unstable closed loop (spectral radius 1.049");
  // The message reports the critical horizon it found (paper-notes.md §1: 67 at R/Q = 1e-7).
  CHECK_THROWS_WITH(PreviewMpc(params(0.01, 0.255, 50)), std::invalid_argument, "N≈67");
  CHECK_THROWS_WITH(PreviewMpc(params(0.01, 0.255, 60)), std::invalid_argument, "N≈67");
  CHECK_THROWS_WITH(PreviewMpc(params(0.01, 0.255, 66)), std::invalid_argument, "N≈67");
  CHECK_NOTHROW(PreviewMpc(params(0.01, 0.255, 67)));
  CHECK_NOTHROW(PreviewMpc(params(0.01, 0.255, 100)));
  // Other R/Q: paper-notes.md N* = 52 (1e-6) and 84 (1e-8).
  CHECK_THROWS_WITH(PreviewMpc(params(0.01, 0.255, 51, 1e-6)), std::invalid_argument, "N≈52");
  CHECK_NOTHROW(PreviewMpc(params(0.01, 0.255, 52, 1e-6)));
  CHECK_THROWS_WITH(PreviewMpc(params(0.01, 0.255, 83, 1e-8)), std::invalid_argument, "N≈84");
  CHECK_NOTHROW(PreviewMpc(params(0.01, 0.255, 84, 1e-8)));
}

TEST_CASE(invalid_parameters_refused_naming_them) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(PreviewMpc(params(0.0, 0.255, 150)), std::invalid_argument, "cycle_time");
  CHECK_THROWS_WITH(PreviewMpc(params(-0.01, 0.255, 150)), std::invalid_argument, "cycle_time");
  CHECK_THROWS_WITH(PreviewMpc(params(nan, 0.255, 150)), std::invalid_argument, "cycle_time");
  CHECK_THROWS_WITH(PreviewMpc(params(0.01, 0.0, 150)), std::invalid_argument, "com_height");
  CHECK_THROWS_WITH(PreviewMpc(params(0.01, -1.0, 150)), std::invalid_argument, "com_height");
  CHECK_THROWS_WITH(PreviewMpc(params(0.01, inf, 150)), std::invalid_argument, "com_height");
  CHECK_THROWS_WITH(PreviewMpc(params(0.01, 0.255, 150, 0.0)), std::invalid_argument, "r_over_q");
  CHECK_THROWS_WITH(PreviewMpc(params(0.01, 0.255, 150, -1e-7)), std::invalid_argument, "r_over_q");
  CHECK_THROWS_WITH(PreviewMpc(params(0.01, 0.255, 150, nan)), std::invalid_argument, "r_over_q");
  CHECK_THROWS_WITH(PreviewMpc(params(0.01, 0.255, 0)), std::invalid_argument, "horizon N=0");
  CHECK_THROWS_WITH(PreviewMpc(params(0.01, 0.255, -5)), std::invalid_argument, "horizon N=-5");
  CHECK_THROWS_WITH(PreviewMpc(params(0.01, 0.255, 2001)), std::invalid_argument, "2000");
  auto p = params(0.01, 0.255, 150);
  p.gravity = 0.0;
  CHECK_THROWS_WITH(PreviewMpc{p}, std::invalid_argument, "gravity");
  CHECK_THROWS_WITH(PreviewMpc::jerkToZmp(params(0.01, 0.255, 0)), std::invalid_argument,
                    "horizon");
  CHECK_THROWS_WITH(PreviewMpc::stateToZmp(params(0.0, 0.255, 10)), std::invalid_argument,
                    "cycle_time");
}

TEST_CASE(walking_on_the_spot_tracking) {
  for (int n : {150, 100}) {
    const PreviewMpc mpc(params(0.01, 0.255, n));
    const Tracking t = simulate(mpc, 0);
    std::printf("  N=%d: RMS %.2f mm, max %.2f mm, mid-step RMS %.3f mm, CoM amplitude %.2f mm, "
                "peak change between periods %.2e mm\n",
                n, t.rms * 1e3, t.max_error * 1e3, t.mid_rms * 1e3, t.amplitude * 1e3,
                t.peak_change * 1e3);
    CHECK_LT(t.mid_rms, 1e-3);
    CHECK_LE(t.max_error, 0.030);
    CHECK_GT(t.max_error, 0.010);  // the jumps cannot be tracked with continuous jerk
    CHECK_LT(t.rms, 0.012);
    CHECK_GE(t.amplitude, 0.008);
    CHECK_LE(t.amplitude, 0.011);
    CHECK_LT(t.peak_change, 1e-4);
  }
}

TEST_CASE(pure_jump_reference_reproduces_notes_numbers) {
  // paper-notes.md §1 quotes RMS 7.9 mm, max 25 mm (N = 100) for the square wave without double support.
  const PreviewMpc mpc(params(0.01, 0.255, 100));
  const Tracking t = simulate(mpc, 0, 0.0);
  std::printf("  N=100, no DS: RMS %.2f mm, max %.2f mm, mid-step RMS %.3f mm, amplitude %.2f mm\n",
              t.rms * 1e3, t.max_error * 1e3, t.mid_rms * 1e3, t.amplitude * 1e3);
  CHECK_NEAR(t.rms, 0.0079, 0.0002);
  CHECK_NEAR(t.max_error, 0.025, 0.0005);
  CHECK_LT(t.mid_rms, 1e-3);
}

TEST_CASE(reference_column_starts_at_next_sample) {
  const PreviewMpc mpc(params(0.01, 0.255, 100));
  for (double ds : {0.05, 0.0}) {
    const Tracking right = simulate(mpc, 0, ds);
    const Tracking lagged = simulate(mpc, -1, ds);
    std::printf("  DS %.0f %%: max error with p_{k+1}.. %.2f mm, with p_k.. %.2f mm\n", ds * 100,
                right.max_error * 1e3, lagged.max_error * 1e3);
    CHECK_LT(right.max_error, lagged.max_error);
    CHECK_LT(1.5 * right.max_error, lagged.max_error);  // paper-notes.md: 0.025 → 0.056 m
  }
}

TEST_CASE(constant_reference_has_zero_steady_state_error) {
  const PreviewMpc mpc(params(0.01, 0.255, 150));
  std::vector<double> p(150, 0.03);
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (int k = 0; k < 600; ++k) x = mpc.advance(x, mpc.jerk(x, p.data()));
  CHECK_NEAR(mpc.zmp(x), 0.03, 1e-9);
  CHECK_NEAR(x(0), 0.03, 1e-9);
  CHECK_NEAR(x(1), 0.0, 1e-9);
  // At rest on the reference the law asks for no jerk (Kx(0) == ΣG).
  CHECK_NEAR(mpc.jerk(Eigen::Vector3d(0.03, 0.0, 0.0), p.data()), 0.0, 1e-9);
}

TEST_CASE(jerk_allocates_nothing_and_is_finite) {
  const PreviewMpc mpc(params(0.01, 0.255, 150));
  std::vector<double> p(150);
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = 0.04 * std::sin(0.1 * static_cast<double>(i));
  Eigen::Vector3d x(0.01, -0.05, 0.3);
  naowalk::AllocationCounter::reset();
  double u = 0.0, z = 0.0;
  for (int k = 0; k < 100; ++k) {
    u = mpc.jerk(x, p.data());
    x = mpc.advance(x, u);
    z += mpc.zmp(x);
  }
  CHECK_EQ(naowalk::AllocationCounter::count(), 0L);
  CHECK(std::isfinite(u));
  CHECK(std::isfinite(z));
  CHECK(x.allFinite());
  // The law itself, by hand: Σ G_j p_j − Kx x̂.
  const Eigen::Vector3d s(0.01, -0.05, 0.3);
  double expect = -mpc.stateGain().dot(s);
  for (int j = 0; j < 150; ++j) expect += mpc.gainRow()(j) * p[static_cast<std::size_t>(j)];
  CHECK_NEAR(mpc.jerk(s, p.data()), expect, 1e-9 * std::fabs(expect) + 1e-12);
}

TEST_CASE(degenerate_inputs_have_defined_results) {
  const PreviewMpc mpc(params(0.01, 0.255, 150));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> p(150, 0.02);
  CHECK_EQ(mpc.jerk(Eigen::Vector3d(nan, 0.0, 0.0), p.data()), 0.0);
  p[7] = nan;
  CHECK_EQ(mpc.jerk(Eigen::Vector3d::Zero(), p.data()), 0.0);
  // Null reference: hold the current ZMP → a state resting on its ZMP gets zero jerk.
  CHECK_NEAR(mpc.jerk(Eigen::Vector3d(0.02, 0.0, 0.0), nullptr), 0.0, 1e-9);
  // Moving state, null reference: the same as an explicit reference equal to the current ZMP.
  const Eigen::Vector3d s(0.02, 0.1, 0.5);
  std::vector<double> hold(150, mpc.zmp(s));
  CHECK_NEAR(mpc.jerk(s, nullptr), mpc.jerk(s, hold.data()), 1e-9);
  const Eigen::Vector3d next = mpc.advance(Eigen::Vector3d(0.0, 1.0, nan), nan);
  CHECK(next.allFinite());
  CHECK_NEAR(next(0), 0.01, 1e-15);
  CHECK_EQ(mpc.zmp(Eigen::Vector3d(nan, 0.0, 0.0)), 0.0);
  const double h_over_g = 0.255 / naowalk::kGravity;
  CHECK_NEAR(mpc.zmp(Eigen::Vector3d(0.1, 3.0, 1.0)), 0.1 - h_over_g, 1e-15);
}

NAOWALK_TEST_MAIN()
