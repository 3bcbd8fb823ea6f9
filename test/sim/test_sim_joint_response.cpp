// Joint identification (issue 12, src/sim/joint_response.hpp): the PT2 fit recovers known parameters, bad
// options are refused, and the calibrated leg servos meet the real-joint fits in the air at Stiffness 0.8.
#include "check.hpp"

#include "../../src/sim/joint_response.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

using namespace naowalk::sim;

TEST_CASE(fit_recovers_a_known_pt2) {
  // The command of one run (steps and chirp) through a PT2 with known parameters, fitted back.
  JointResponseOptions o;
  const std::vector<double> cmd = jointResponseCommand(o, 2, 0.0, 0.01, true);
  Pt2Model truth;
  truth.T = 0.024;
  truth.D = 0.7;
  truth.K = 0.97;
  truth.V = 5.5;
  truth.dead_time = 0.025;
  const std::vector<double> y = simulatePt2(truth, cmd, 0.01);
  const Pt2Fit f = fitPt2(cmd, y, 0.01);
  std::printf("fit: T %.4f D %.3f K %.3f V %.2f dead %.4f rms %.2g\n", f.model.T, f.model.D, f.model.K, f.model.V,
              f.model.dead_time, f.rms_error);
  CHECK_NEAR(f.model.T, truth.T, 0.001);
  CHECK_NEAR(f.model.D, truth.D, 0.02);
  CHECK_NEAR(f.model.K, truth.K, 0.01);
  CHECK_NEAR(f.model.V, truth.V, 0.1);
  CHECK_NEAR(f.model.dead_time, truth.dead_time, 0.002);
  CHECK_LT(f.rms_error, 1e-3);
}

TEST_CASE(pt2_difference_equation) {
  // From rest, a unit step: the first sample still 0 (the Euler form moves y one step after x), then the
  // speed limit caps each step at V·dt, and the response settles at K.
  Pt2Model m;
  m.T = 0.02;
  m.D = 1.0;
  m.K = 1.0;
  m.V = 2.0;
  m.dead_time = 0.0;
  const std::vector<double> y = simulatePt2(m, std::vector<double>(300, 1.0), 0.01);
  CHECK_EQ(y[0], 0.0);
  CHECK_EQ(y[1], 0.0);
  for (std::size_t k = 1; k < y.size(); ++k) CHECK_LE(y[k] - y[k - 1], 2.0 * 0.01 + 1e-12);
  CHECK_NEAR(y.back(), 1.0, 1e-3);
  CHECK_THROWS_WITH(fitPt2({1.0, 2.0}, {1.0, 2.0}, 0.01), std::invalid_argument, "same length >= 10");
}

TEST_CASE(bad_options_are_refused) {
  JointResponseOptions o;
  o.conditions = {"floating"};
  CHECK_THROWS_WITH(runJointResponse(SimParameters(), o), std::invalid_argument, "unknown condition \"floating\"");
  o = JointResponseOptions();
  o.stiffnesses = {1.5};
  CHECK_THROWS_WITH(runJointResponse(SimParameters(), o), std::invalid_argument, "stiffness must be in (0, 1]");
  o = JointResponseOptions();
  o.joints = {12};
  CHECK_THROWS_WITH(runJointResponse(SimParameters(), o), std::invalid_argument, "joint index out of range");
}

TEST_CASE(calibrated_leg_joints_meet_the_real_joint_fits_in_the_air) {
  // Item 2 of issue 12 on the documented parameters: every leg joint, air, Stiffness 0.8.
  JointResponseOptions o;
  o.conditions = {"air"};
  o.stiffnesses = {0.8};
  const std::vector<JointRun> runs = runJointResponse(SimParameters(), o);
  CHECK_EQ(runs.size(), std::size_t{kLegJointCount});
  for (const JointRun& r : runs) {
    const Pt2Model t = calibrationTarget(r.joint), f = r.fit.model;
    std::printf("%-13s T %.4f (%.4f)  D %.3f (%.3f)  V %.2f (%.2f)  dead %.3f s\n", legJointName(r.joint), f.T, t.T,
                f.D, t.D, f.V, t.V, f.dead_time);
    CHECK(meetsCalibrationTarget(r));
    // The dead time of the chosen pipeline (4 cycles command -> measurement, of which the PT2's own Euler
    // step is one): 2-3 cycles.
    CHECK_GE(f.dead_time, 0.015);
    CHECK_LE(f.dead_time, 0.035);
    CHECK_LT(r.fit.rms_error, 0.015);
    CHECK(!r.fell);
  }
}

TEST_CASE(standing_steps_do_not_topple_the_robot) {
  // The standing condition must identify the loaded joints, not a fall: 0.2 rad at one ankle pitch tipped the
  // unbalanced robot, so standing uses step_large_standing (0.1 rad). Under load every joint is slower and
  // overdamped compared with the air (measured D 1.2–2.2).
  JointResponseOptions o;
  o.conditions = {"standing"};
  o.stiffnesses = {0.8};
  for (const JointRun& r : runJointResponse(SimParameters(), o)) {
    CHECK(!r.fell);
    CHECK_GT(r.fit.model.D, 1.0);
  }
}

NAOWALK_TEST_MAIN()
