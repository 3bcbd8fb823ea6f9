// Tests of AngularVelocityController (paper Eq. 7) and LateralPhaseBounds (Fig. 5).
#include <naowalk/angular_velocity_controller.hpp>
#include <naowalk/preview_mpc.hpp>

#include "allocation_counter.hpp"
#include "check.hpp"

#include <cmath>
#include <limits>
#include <vector>

using namespace naowalk;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kOmega = std::sqrt(kGravity / 0.255);

AngularVelocityInput input(double theta, const Eigen::Vector3d& state, double foot_y = 0.05,
                           Side side = Side::Left) {
  AngularVelocityInput in;
  in.sole_angle = theta;
  in.com_state = state;
  in.support_y = foot_y;
  in.support = side;
  return in;
}
// The paper's K_c = 0.5 standing too (the default standing_gain is 0.8), without the standing phase lead.
AngularVelocityController::Parameters paperGain() {
  AngularVelocityController::Parameters p;
  p.standing_gain = p.gain;
  p.rate_time = 0.0;
  return p;
}
}  // namespace

TEST_CASE(eq7_sign_and_magnitude) {
  AngularVelocityController avc(paperGain());
  const Eigen::Vector3d x(0.0, 0.05, 0.1);  // CoM midway, moving left, on the left foot (y = 0.05)
  // θ = 0.02 rad (leaning toward +y): y_c = −0.5 · 0.02 = −0.01 m.
  AngularVelocityOutput o = avc.update(input(0.02, x));
  CHECK_NEAR(o.offset, -0.01, 1e-15);
  CHECK_NEAR(o.fused_state.x(), -0.01, 1e-15);
  CHECK_EQ(o.fused_state.y(), 0.05);  // only the position is offset
  CHECK_EQ(o.fused_state.z(), 0.1);
  CHECK(!o.bounds.any());
  o = avc.update(input(-0.04, x));
  CHECK_NEAR(o.offset, 0.02, 1e-15);
  CHECK(!o.offset_limited);
  // Flat sole: no correction at all.
  o = avc.update(input(0.0, x));
  CHECK_EQ(o.offset, 0.0);
  CHECK_EQ(o.fused_state.x(), x.x());
}

TEST_CASE(eq7_makes_the_mpc_yield_toward_the_lean) {
  // Fed to the MPC law u = ΣG p − Kx x̂, the offset changes the jerk by −Kx(0)·y_c = +Kx(0)·K_c·θ:
  // a lean toward +y accelerates the commanded CoM toward +y (paper §4.1, Fig. 3).
  PreviewMpc::Parameters mp;
  mp.horizon = 100;
  const PreviewMpc mpc(mp);
  std::vector<double> ref(100, 0.04);
  AngularVelocityController avc(paperGain());
  const Eigen::Vector3d x(0.01, 0.0, 0.0);
  const double theta = 0.03;
  const AngularVelocityOutput o = avc.update(input(theta, x));
  const double du = mpc.jerk(o.fused_state, ref.data()) - mpc.jerk(x, ref.data());
  CHECK_NEAR(du, mpc.stateGain()(0) * 0.5 * theta, 1e-9);
  CHECK_GT(du, 0.0);
  CHECK_GT(du, 25.0);  // Kx(0) ≈ 1936 (N = 100, paper-notes.md §1): ≈ 29 m/s³ for 0.03 rad
}

TEST_CASE(phase_lead_standing_and_eq7_while_walking) {
  // Standing: y_c = −standing_gain (θ + rate_time·θ̇) (0.8, 0.1 s); walking: −gain (θ + walking_rate_time·θ̇)
  // (0.5, 0.15 s).
  AngularVelocityController avc;
  const Eigen::Vector3d x(0.0, 0.0, 0.0);
  AngularVelocityInput in = input(0.02, x);
  in.sole_angle_rate = -0.5;  // returning toward flat
  AngularVelocityOutput o = avc.update(in);
  CHECK_NEAR(o.raw_offset, -0.8 * (0.02 + 0.1 * -0.5), 1e-15);  // +0.024 m: the lead reverses the yield
  in.walking = true;
  o = avc.update(in);
  CHECK_NEAR(o.raw_offset, -0.5 * (0.02 + 0.15 * -0.5), 1e-15);
  AngularVelocityController::Parameters eq7;
  eq7.walking_rate_time = 0.0;  // pure Eq. 7 while walking
  CHECK_NEAR(AngularVelocityController(eq7).update(in).raw_offset, -0.5 * 0.02, 1e-15);
  in.walking = false;
  in.sole_angle_rate = std::numeric_limits<double>::quiet_NaN();  // a bad rate: no lead, θ still used
  o = avc.update(in);
  CHECK_NEAR(o.raw_offset, -0.8 * 0.02, 1e-15);
  AngularVelocityController::Parameters p;
  p.rate_time = -0.1;
  CHECK_THROWS_WITH(AngularVelocityController{p}, std::invalid_argument, "rate_time");
  p = AngularVelocityController::Parameters{};
  p.standing_gain = -1.0;
  CHECK_THROWS_WITH(AngularVelocityController{p}, std::invalid_argument, "standing_gain");
}

TEST_CASE(offset_limit_disable_and_invalid_inputs) {
  AngularVelocityController avc(paperGain());
  const Eigen::Vector3d x(0.0, 0.0, 0.0);
  AngularVelocityOutput o = avc.update(input(0.3, x));
  CHECK_NEAR(o.raw_offset, -0.15, 1e-15);
  CHECK_EQ(o.offset, -avc.parameters().max_offset);
  CHECK(o.offset_limited);
  AngularVelocityInput off = input(0.3, x);
  off.enabled = false;
  o = avc.update(off);
  CHECK_EQ(o.offset, 0.0);
  o = avc.update(input(kNaN, x));
  CHECK(o.input_invalid);
  CHECK_EQ(o.offset, 0.0);
  CHECK(o.fused_state.allFinite());
  o = avc.update(input(0.01, Eigen::Vector3d(kNaN, std::numeric_limits<double>::infinity(), 0.0)));
  CHECK(o.input_invalid);
  CHECK(o.fused_state.allFinite());
  CHECK_NEAR(o.fused_state.x(), 0.05 - 0.005, 1e-15);  // position replaced by the foot, then offset
  CHECK(o.delayed_state.allFinite());
}

TEST_CASE(delayed_state_is_lag_cycles_old) {
  AngularVelocityController avc;
  for (int k = 0; k < 10; ++k) {
    const AngularVelocityOutput o = avc.update(input(0.0, Eigen::Vector3d(0.001 * k, 0.0, 0.0)));
    const double expected = k >= 4 ? 0.001 * (k - 4) : 0.0;
    CHECK_NEAR(o.delayed_state.x(), expected, 1e-15);
  }
}

TEST_CASE(phase_bounds_specific_values) {
  const LateralPhaseBounds b;
  PhaseBoundReport r;
  // Left foot at +0.05: CoM 0.07 outside the centre → clamped to the outer edge (y = 0.10), velocity 0.
  Eigen::Vector3d c = b.clamp({0.12, 0.0, 0.3}, 0.05, Side::Left, &r);
  CHECK(r.position_clamped);
  CHECK_NEAR(c.x(), 0.10, 1e-15);
  CHECK_NEAR(r.position_excess, -0.02, 1e-15);
  CHECK_EQ(c.z(), 0.3);
  // Over the foot centre moving out at 0.5 m/s: capture point 0.05 + 0.081 beyond the edge →
  // velocity limited to ω·0.05 = 0.310 m/s.
  c = b.clamp({0.05, 0.5, 0.0}, 0.05, Side::Left, &r);
  CHECK(!r.position_clamped);
  CHECK(r.velocity_clamped);
  CHECK_NEAR(c.y(), kOmega * 0.05, 1e-12);
  // Mirror: right foot at −0.05, moving out (−y) at 0.5 m/s.
  c = b.clamp({-0.05, -0.5, 0.0}, -0.05, Side::Right, &r);
  CHECK(r.velocity_clamped);
  CHECK_NEAR(c.y(), -kOmega * 0.05, 1e-12);
  // Nominal walking states are inside and untouched (bit-exact).
  const Eigen::Vector3d nominal(-0.0094, -0.05, 0.5);
  c = b.clamp(nominal, 0.05, Side::Left, &r);
  CHECK(!r.any());
  CHECK(c == nominal);
  // Inward: the capture point may not pass the other foot's outer edge (0.15 m inward of this foot).
  c = b.clamp({-0.05, -0.9, 0.0}, 0.05, Side::Left, &r);
  CHECK(r.velocity_clamped);
  CHECK_NEAR(c.y(), -kOmega * 0.05, 1e-12);
  // Non-finite input gives a finite, bounded state.
  c = b.clamp({kNaN, kNaN, kNaN}, 0.05, Side::Left, &r);
  CHECK(c.allFinite());
  CHECK(b.contains(c, 0.05, Side::Left));
}

TEST_CASE(phase_bounds_hold_on_a_grid) {
  const LateralPhaseBounds b;
  int clamped = 0, total = 0;
  for (Side side : {Side::Left, Side::Right}) {
    const double foot = side == Side::Left ? 0.05 : -0.05;
    for (double y = -0.4; y <= 0.4; y += 0.01) {
      for (double v = -2.0; v <= 2.0; v += 0.05) {
        PhaseBoundReport r;
        const Eigen::Vector3d c = b.clamp({y, v, 0.0}, foot, side, &r);
        ++total;
        clamped += r.any() ? 1 : 0;
        CHECK(b.contains(c, foot, side));
        if (b.contains({y, v, 0.0}, foot, side)) CHECK(!r.any());
        // Idempotent.
        PhaseBoundReport r2;
        const Eigen::Vector3d c2 = b.clamp(c, foot, side, &r2);
        CHECK(!r2.any());
        CHECK(c2 == c);
      }
    }
  }
  CHECK_GT(clamped, total / 4);  // the grid does exercise the bounds
  CHECK_LT(clamped, total);
}

TEST_CASE(fused_state_is_bounded_and_reported) {
  AngularVelocityController avc(paperGain());
  // Left foot at 0.05, commanded CoM already 0.02 outside the centre, leaning right (θ < 0): the yield
  // +0.025 would carry the fed state 0.045 outside the centre and the capture point past the edge.
  const AngularVelocityOutput o = avc.update(input(-0.05, Eigen::Vector3d(0.07, 0.1, 0.0)));
  CHECK_NEAR(o.offset, 0.025, 1e-15);
  CHECK(o.bounds.velocity_clamped);
  CHECK(avc.phaseBounds().contains(o.fused_state, 0.05, Side::Left));
  CHECK_NEAR(o.fused_state.y(), kOmega * (0.05 - 0.045), 1e-12);
  PhaseBoundReport r;
  const Eigen::Vector3d next = avc.bound({0.2, 0.0, 0.0}, 0.05, Side::Left, &r);
  CHECK(r.position_clamped);
  CHECK_NEAR(next.x(), 0.10, 1e-15);
}

TEST_CASE(update_is_allocation_free) {
  AngularVelocityController avc;
  AllocationCounter::reset();
  double acc = 0.0;
  for (int k = 0; k < 1000; ++k) acc += avc.update(input(1e-4 * k, Eigen::Vector3d(0.0, 0.1, 0.0))).offset;
  CHECK_EQ(AllocationCounter::count(), 0L);
  CHECK(std::isfinite(acc));
}

TEST_CASE(parameter_validation) {
  AngularVelocityController::Parameters p;
  p.gain = -1.0;
  CHECK_THROWS_WITH(AngularVelocityController{p}, std::invalid_argument, "gain");
  p = {};
  p.lag_cycles = 40;
  CHECK_THROWS_WITH(AngularVelocityController{p}, std::invalid_argument, "lag_cycles");
  p = {};
  p.bounds.outer_edge = kNaN;
  CHECK_THROWS_WITH(AngularVelocityController{p}, std::invalid_argument, "outer_edge");
  LateralPhaseBounds::Parameters q;
  q.max_velocity = 0.0;
  CHECK_THROWS_WITH(LateralPhaseBounds{q}, std::invalid_argument, "max_velocity");
}

NAOWALK_TEST_MAIN()
