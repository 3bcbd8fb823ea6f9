// Config loader: INI through Boost.PropertyTree, names from visitParameters / visitModuleParameters.
#include "check.hpp"

#include "naowalk/module/config.hpp"

#include <unistd.h>

#include <fstream>
#include <string>

using namespace naowalk;
using namespace naowalk::module;

TEST_CASE(values_land_in_the_named_fields) {
  ModuleConfig c;
  applyConfigText(
      "; a comment\n"
      "[engine]\n"
      "com_height = 0.26\n"
      "mpc.horizon = 120\n"
      "mpc.r_over_q = 1e-6\n"
      "balance = both\n"
      "[module]\n"
      "ramp_time = 0.5\n"
      "start_awake = false\n"
      "fall_cycles = 7\n"
      "[control]\n"
      "max_clients = 2\n"
      "[run]\n"
      "device = /tmp/sim-device\n"
      "control_port = 7000\n",
      c);
  CHECK_EQ(c.engine.com_height, 0.26);
  CHECK_EQ(c.engine.mpc.horizon, 120);
  CHECK_EQ(c.engine.mpc.r_over_q, 1e-6);
  CHECK(c.engine.balance == BalanceMode::Both);
  CHECK(c.balance_set);
  ModuleConfig only_params;
  applyConfigText("[engine]\nswing.step_height = 0.01\n", only_params, "t");
  CHECK(!only_params.balance_set);  // naowalk-sim keeps the scenario's configuration then
  CHECK(only_params.engine.balance == WalkingEngine::Parameters{}.balance);
  CHECK_EQ(c.module.ramp_time, 0.5);
  CHECK(!c.module.start_awake);
  CHECK_EQ(c.module.fall_cycles, 7);
  CHECK_EQ(c.control.max_clients, 2);
  CHECK_EQ(c.device, std::string("/tmp/sim-device"));
  CHECK_EQ(c.control_port, 7000);
  // Untouched keys keep their defaults.
  CHECK_EQ(c.engine.cycle_time, 0.01);
  CHECK_EQ(c.module.rest_time, 1.5);
}

TEST_CASE(full_dump_parses_back_to_the_same_values) {
  ModuleConfig a;
  a.engine.com_height = 0.2512345678901234;
  a.engine.torso_pitch = -0.05;
  a.engine.balance = BalanceMode::StepTiming;
  a.module.answer_deadline = 0.0075;
  a.module.start_awake = false;
  a.log_path = "/tmp/x.log";
  const std::string text = configToIni(a);
  CHECK(text.find("[engine]") != std::string::npos);
  CHECK(text.find("mpc.horizon = ") != std::string::npos);
  CHECK(text.find("balance = timing") != std::string::npos);
  ModuleConfig b;
  applyConfigText(text, b);
  CHECK_EQ(b.engine.com_height, a.engine.com_height);  // bit-exact through 17 digits
  CHECK_EQ(b.engine.torso_pitch, -0.05);
  CHECK(b.engine.balance == BalanceMode::StepTiming);
  CHECK_EQ(b.module.answer_deadline, 0.0075);
  CHECK(!b.module.start_awake);
  CHECK_EQ(b.log_path, std::string("/tmp/x.log"));
  CHECK_EQ(configToIni(b), text);
}

TEST_CASE(errors_name_section_key_and_value) {
  ModuleConfig c;
  CHECK_THROWS_WITH(applyConfigText("[engine]\ncom_hieght = 0.26\n", c, "robot.ini"), std::invalid_argument,
                    "robot.ini: [engine] com_hieght: unknown key");
  CHECK_THROWS_WITH(applyConfigText("[engine]\ncom_height = abc\n", c), std::invalid_argument,
                    "[engine] com_height: not a finite number: 'abc'");
  CHECK_THROWS_WITH(applyConfigText("[engine]\ncom_height = 0.26m\n", c), std::invalid_argument, "0.26m");
  CHECK_THROWS_WITH(applyConfigText("[engine]\ncom_height = nan\n", c), std::invalid_argument, "not a finite");
  CHECK_THROWS_WITH(applyConfigText("[engine]\nmpc.horizon = 100.5\n", c), std::invalid_argument,
                    "[engine] mpc.horizon: not an integer");
  CHECK_THROWS_WITH(applyConfigText("[engine]\nbalance = fast\n", c), std::invalid_argument,
                    "must be open, avc, timing, both or full");
  CHECK_THROWS_WITH(applyConfigText("[module]\nstart_awake = maybe\n", c), std::invalid_argument, "not a boolean");
  CHECK_THROWS_WITH(applyConfigText("[motion]\nx = 1\n", c), std::invalid_argument, "unknown section [motion]");
  CHECK_THROWS_WITH(applyConfigText("[run]\ncontrol_port = 70000\n", c), std::invalid_argument, "[0, 65535]");
  CHECK_THROWS_WITH(applyConfigText("[engine]\ncom_height = 0.2\ncom_height = 0.3\n", c), std::invalid_argument,
                    "line");  // duplicate key: PropertyTree's own error, with the line number
  CHECK_THROWS_WITH(applyConfigText("[engine\n", c), std::invalid_argument, "line 1");
}

TEST_CASE(a_bad_file_changes_nothing) {
  ModuleConfig c;
  CHECK_THROWS_WITH(applyConfigText("[engine]\ncom_height = 0.3\nbogus = 1\n", c), std::invalid_argument, "bogus");
  CHECK_EQ(c.engine.com_height, 0.255);
}

TEST_CASE(load_from_file) {
  const std::string path = "/tmp/naowalk-test-config-" + std::to_string(::getpid()) + ".ini";
  {
    std::ofstream f(path);
    f << "[engine]\ncycle_time = 0.012\n[run]\nlog = /tmp/run.log\n";
  }
  const ModuleConfig c = loadConfigFile(path);
  CHECK_EQ(c.engine.cycle_time, 0.012);
  CHECK_EQ(c.log_path, std::string("/tmp/run.log"));
  ::unlink(path.c_str());
  CHECK_THROWS_WITH(loadConfigFile(path), std::runtime_error, "cannot read config file");
}

TEST_CASE(later_files_override_earlier_ones) {
  const std::string base = "/tmp/naowalk-test-config-base-" + std::to_string(::getpid()) + ".ini";
  const std::string robot = "/tmp/naowalk-test-config-robot-" + std::to_string(::getpid()) + ".ini";
  {
    std::ofstream(base) << "[engine]\ncycle_time = 0.012\nswing.step_height = 0.015\n";
    std::ofstream(robot) << "[engine]\nswing.step_height = 0.02\n";
  }
  const ModuleConfig c = loadConfigFiles({base, robot});
  CHECK_EQ(c.engine.cycle_time, 0.012);           // the first file's, untouched by the second
  CHECK_EQ(c.engine.swing.step_height, 0.02);     // the second file's
  CHECK_EQ(loadConfigFiles({robot, base}).engine.swing.step_height, 0.015);  // order decides
  CHECK_EQ(loadConfigFiles({}).engine.swing.step_height, ModuleConfig{}.engine.swing.step_height);
  ModuleConfig defaults;
  defaults.module.ramp_time = 0.5;  // a tool's own defaults (naowalk-sim's in-process module) stay under the files
  CHECK_EQ(loadConfigFiles({robot}, defaults).module.ramp_time, 0.5);
  CHECK_EQ(loadConfigFiles({robot}, defaults).engine.swing.step_height, 0.02);
  ::unlink(robot.c_str());
  CHECK_THROWS_WITH(loadConfigFiles({base, robot}), std::runtime_error, robot.c_str());  // names the missing file
  ::unlink(base.c_str());
}

TEST_CASE(the_shipped_robot_files_load) {
  // Tests run in test/: the platform's file and the worn robot's on top of it, as the worn file's header says.
  const ModuleConfig c = loadConfigFiles({"../tools/robot/v6.ini", "../tools/robot/worn-joints.ini"});
  CHECK_EQ(c.engine.cycle_time, 0.012);
  CHECK(c.engine.play.assume_worn);
  CHECK_EQ(c.engine.swing.step_height, 0.013);  // the worn walk comes from the verdict, not from the file
}

NAOWALK_TEST_MAIN()
