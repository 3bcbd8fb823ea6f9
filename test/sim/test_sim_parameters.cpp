// The documented parameter file, the struct defaults and the validation agree.
#include "check.hpp"

#include "naowalk/sim/sim_parameters.hpp"
#include "naowalk/sim/sim_robot.hpp"

#include <sstream>
#include <stdexcept>

using namespace naowalk::sim;

namespace {
void checkGroup(const ServoGroup& a, const ServoGroup& b) {
  CHECK_EQ(a.kp, b.kp);
  CHECK_EQ(a.kd, b.kd);
  CHECK_EQ(a.torque_max, b.torque_max);
  CHECK_EQ(a.damping, b.damping);
  CHECK_EQ(a.armature, b.armature);
  CHECK_EQ(a.frictionloss, b.frictionloss);
  CHECK_EQ(a.velocity_max, b.velocity_max);
  CHECK_EQ(a.play, b.play);
  CHECK_EQ(a.filter_time, b.filter_time);
  CHECK_EQ(a.filter_damping, b.filter_damping);
}
SimParameters parse(const std::string& text) {
  std::istringstream in(text);
  return parseSimParameters(in);
}
}  // namespace

TEST_CASE(ini_file_equals_struct_defaults) {
  const SimParameters f = loadSimParameters(defaultParametersPath());
  const SimParameters d;
  CHECK_EQ(f.physics_dt, d.physics_dt);
  CHECK_EQ(f.control_period, d.control_period);
  CHECK_EQ(f.delay_cycles, d.delay_cycles);
  CHECK_EQ(f.sensor_delay_cycles, d.sensor_delay_cycles);
  checkGroup(f.head, d.head);
  checkGroup(f.shoulder, d.shoulder);
  checkGroup(f.elbow, d.elbow);
  checkGroup(f.wrist, d.wrist);
  checkGroup(f.hand, d.hand);
  checkGroup(f.hip_yaw_pitch, d.hip_yaw_pitch);
  checkGroup(f.hip_roll, d.hip_roll);
  checkGroup(f.hip_pitch, d.hip_pitch);
  checkGroup(f.knee_pitch, d.knee_pitch);
  checkGroup(f.ankle_pitch, d.ankle_pitch);
  checkGroup(f.ankle_roll, d.ankle_roll);
  CHECK_EQ(f.gyro_noise, d.gyro_noise);
  CHECK_EQ(f.accelerometer_noise, d.accelerometer_noise);
  CHECK_EQ(f.angles_noise, d.angles_noise);
  CHECK_EQ(f.encoder_noise, d.encoder_noise);
  CHECK_EQ(f.encoder_resolution, d.encoder_resolution);
  CHECK_EQ(f.fsr_noise, d.fsr_noise);
  CHECK_EQ(f.seed, d.seed);
  CHECK_EQ(f.fsr_saturation, d.fsr_saturation);
  CHECK_EQ(f.friction, d.friction);
  CHECK_EQ(f.contact_timeconst, d.contact_timeconst);
  CHECK_EQ(f.contact_dampratio, d.contact_dampratio);
  CHECK_EQ(f.contact_threshold, d.contact_threshold);
  CHECK_EQ(f.settle_time, d.settle_time);
  CHECK_EQ(f.fall_tilt, d.fall_tilt);
  CHECK(f.solver.type == d.solver.type);
  CHECK_EQ(f.solver.iterations, d.solver.iterations);
  CHECK_EQ(f.solver.tolerance, d.solver.tolerance);
  CHECK_EQ(f.solver.warmstart, d.solver.warmstart);
  CHECK(f.solver.jacobian == d.solver.jacobian);
  CHECK_EQ(f.snapshots, d.snapshots);
  // The documented delay split: 2 cycles on the command side, 1 on the measurement side, 1 inherent.
  CHECK_EQ(d.delay_cycles, 4);
  CHECK_EQ(d.delay_cycles - 1 - d.sensor_delay_cycles, 2);
}

TEST_CASE(ini_overrides_and_rejects_unknown_keys) {
  const SimParameters p = parse("[timing]\nphysics_dt = 0.002\n[servo_hip_roll]\nkp = 55\n[noise]\nseed = 42\n");
  CHECK_EQ(p.physics_dt, 0.002);
  CHECK_EQ(p.hip_roll.kp, 55.0);
  CHECK_EQ(p.ankle_roll.kp, SimParameters().ankle_roll.kp);
  CHECK_EQ(p.seed, 42u);
  CHECK_THROWS_WITH(parse("[timing]\nphysics_step = 0.002\n"), std::invalid_argument, "timing.physics_step");
  CHECK_THROWS_WITH(parse("[servo_knee]\nkp = 1\n"), std::invalid_argument, "servo_knee.kp");
  CHECK_THROWS_WITH(parse("[timing]\nphysics_dt = fast\n"), std::invalid_argument, "timing.physics_dt");
  CHECK_THROWS_WITH(parse("[timing]\ndelay_cycles = 2.5\n"), std::invalid_argument, "integer");
  CHECK_THROWS_WITH(loadSimParameters("/nonexistent/sim.ini"), std::invalid_argument, "/nonexistent/sim.ini");
}

TEST_CASE(solver_and_runtime_sections) {
  const SimParameters p = parse("[solver]\ntype = cg\niterations = 20\ntolerance = 1e-6\nwarmstart = 0\n"
                                "jacobian = dense\n[runtime]\nsnapshots = 0\n");
  CHECK(p.solver.type == SolverParameters::Type::CG);
  CHECK_EQ(p.solver.iterations, 20);
  CHECK_EQ(p.solver.tolerance, 1e-6);
  CHECK(!p.solver.warmstart);
  CHECK(p.solver.jacobian == SolverParameters::Jacobian::Dense);
  CHECK(!p.snapshots);
  CHECK(parse("[solver]\ntype = pgs\n").solver.type == SolverParameters::Type::PGS);
  CHECK(parse("[solver]\njacobian = auto\n").solver.jacobian == SolverParameters::Jacobian::Auto);
  CHECK_THROWS_WITH(parse("[solver]\ntype = fast\n"), std::invalid_argument, "solver.type");
  CHECK_THROWS_WITH(parse("[solver]\njacobian = blocked\n"), std::invalid_argument, "solver.jacobian");
  CHECK_THROWS_WITH(parse("[solver]\nwarmstart = 2\n"), std::invalid_argument, "solver.warmstart");
  CHECK_THROWS_WITH(parse("[solver]\niterations = 2.5\n"), std::invalid_argument, "solver.iterations");
  CHECK_THROWS_WITH(parse("[runtime]\nsnapshots = yes\n"), std::invalid_argument, "runtime.snapshots");
  SimParameters q;
  q.solver.iterations = 0;
  CHECK_THROWS_WITH(validate(q), std::invalid_argument, "solver.iterations must be in [1, 1000]");
  q = SimParameters();
  q.solver.tolerance = -1.0;
  CHECK_THROWS_WITH(validate(q), std::invalid_argument, "solver.tolerance must be in [0, 1)");
}

TEST_CASE(validation_names_parameter_and_limit) {
  SimParameters p;
  p.physics_dt = 0.0;
  CHECK_THROWS_WITH(validate(p), std::invalid_argument, "timing.physics_dt must be in (0, 0.005]");
  p = SimParameters();
  p.control_period = 0.0125;  // not a multiple of 1 ms
  CHECK_THROWS_WITH(validate(p), std::invalid_argument, "integer multiple of physics_dt");
  p = SimParameters();
  p.delay_cycles = 1;  // needs 1 + sensor_delay_cycles = 2
  CHECK_THROWS_WITH(validate(p), std::invalid_argument, "timing.delay_cycles must be >= 1 + sensor_delay_cycles");
  p = SimParameters();
  p.knee_pitch.torque_max = 0.0;
  CHECK_THROWS_WITH(validate(p), std::invalid_argument, "servo_knee_pitch.torque_max must be > 0");
  p = SimParameters();
  p.physics_dt = 0.004;
  p.control_period = 0.012;
  p.contact_timeconst = 0.006;
  CHECK_THROWS_WITH(validate(p), std::invalid_argument, "contact.timeconst must be >= 2 * physics_dt");
  p = SimParameters();
  p.gyro_noise = -1.0;
  CHECK_THROWS_WITH(SimRobot robot(p), std::invalid_argument, "noise.gyro");
  p = SimParameters();
  p.control_period = 0.012;  // LoLA period is fine
  CHECK_NOTHROW(validate(p));
}

TEST_CASE(model_path_errors_are_reported) {
  CHECK_THROWS_WITH(SimRobot robot(SimParameters(), "/nonexistent/nao.xml"), std::runtime_error,
                    "/nonexistent/nao.xml");
}

NAOWALK_TEST_MAIN()
