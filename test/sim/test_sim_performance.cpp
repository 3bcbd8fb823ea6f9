// Performance report: real-time factor of the physics alone and of the closed loop (command, step,
// read sensors and ground truth) at 1 ms and 2 ms physics steps. Prints the numbers; asserts only
// what is not timing (no timing assertions in tests: the machine is shared). The factor is computed
// from the thread's CPU time ("on one core"), so other processes competing for the cores do not
// distort it much; the wall-clock factor is printed as well.
#include "check.hpp"

#include "naowalk/sim/sim_robot.hpp"

#include <chrono>
#include <ctime>
#include <cmath>
#include <cstdio>

using namespace naowalk;
using namespace naowalk::sim;

namespace {

double threadSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Factor {
  double cpu = 0.0;   // simulated seconds per CPU second of this thread
  double wall = 0.0;  // simulated seconds per wall-clock second
};

Factor realTimeFactor(double physics_dt, bool closed_loop, double seconds = 20.0) {
  SimParameters p;
  p.physics_dt = physics_dt;
  SimRobot robot(p);
  CHECK_EQ(robot.physicsStepsPerPeriod(), static_cast<int>(std::lround(p.control_period / physics_dt)));
  JointArray target = defaultStandingPose(), stiff;
  stiff.fill(1.0);
  const int cycles = static_cast<int>(std::lround(seconds / p.control_period));
  double sink = 0.0;
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = threadSeconds();
  for (int k = 0; k < cycles; ++k) {
    if (closed_loop) {
      target[index(Joint::HeadYaw)] = 0.3 * std::sin(0.02 * k);
      robot.setCommand(target, stiff);
    }
    robot.stepControlPeriod();
    if (closed_loop) {
      sink += robot.sensors().fsr[0];
      sink += robot.truth().com.z();
    }
  }
  const double cpu = threadSeconds() - c0;
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(!robot.truth().fallen);
  CHECK(std::isfinite(sink));
  return {seconds / cpu, seconds / wall};
}

}  // namespace

TEST_CASE(real_time_factor_report) {
  const Factor phys1 = realTimeFactor(0.001, false), phys2 = realTimeFactor(0.002, false);
  const Factor loop1 = realTimeFactor(0.001, true), loop2 = realTimeFactor(0.002, true);
  std::printf("real-time factor per CPU second (wall clock in brackets), target >= 20x at 1 ms:\n"
              "  physics only: %.1fx (%.1fx) at 1 ms, %.1fx (%.1fx) at 2 ms\n"
              "  closed loop:  %.1fx (%.1fx) at 1 ms, %.1fx (%.1fx) at 2 ms\n",
              phys1.cpu, phys1.wall, phys2.cpu, phys2.wall, loop1.cpu, loop1.wall, loop2.cpu, loop2.wall);
  CHECK_GT(phys1.cpu, 0.0);
  CHECK_GT(loop2.cpu, 0.0);
}

NAOWALK_TEST_MAIN()
