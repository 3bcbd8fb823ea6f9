// The simulator's device server speaks LoLA: one 896-byte sensor packet per cycle carrying the robot's
// sensors, partial actuator packets accepted (absent keys keep their last value), Position[7] drives both
// HipYawPitch joints, and a missing answer holds the previous command and is counted (lock-step and real time).
#include "check.hpp"

#if NAOWALK_SIM_HAS_SERVER
#include "naowalk/module/device_link.hpp"
#include "naowalk/module/lola.hpp"
#include "naowalk/sim/device_server.hpp"
#include "naowalk/sim/sim_robot.hpp"

#include <mujoco/mujoco.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>

using namespace naowalk;
using namespace naowalk::sim;
using namespace naowalk::module;

namespace {

std::string socketPath(const char* tag) {
  return "/tmp/naowalk-test-simsrv-" + std::to_string(::getpid()) + "-" + tag + ".sock";
}

MotorCommand holdOf(const JointArray& pose) {
  MotorCommand c;
  c.position = pose;
  c.stiffness.fill(1.0);
  return c;
}

double qpos(const SimRobot& robot, const char* joint) {
  const int j = mj_name2id(robot.model(), mjOBJ_JOINT, joint);
  return robot.data()->qpos[robot.model()->jnt_qposadr[j]];
}

/// A LoLA client: answers packet k with Position only (HeadYaw and HipYawPitch set), except the packets in
/// [skip_from, skip_to), which it reads and leaves unanswered.
struct Client {
  DeviceLink link;
  std::atomic<int> packets{0};
  std::atomic<int> bad_sizes{0};
  std::atomic<bool> stop{false};
  LolaSensorPacket first;
  int skip_from = -1, skip_to = -1;
  std::thread thread;

  explicit Client(const std::string& path) : link(path) {}
  void run() {
    thread = std::thread([this] {
      LolaActuatorPacket a;
      a.position = {};
      a.position[index(Joint::HeadYaw)] = 0.5f;
      a.position[index(Joint::LHipYawPitch)] = -0.3f;
      const JointArray pose = defaultStandingPose();
      for (std::size_t i = 0; i < kJointCount; ++i)
        if (i != index(Joint::HeadYaw) && i != index(Joint::LHipYawPitch)) a.position[i] = static_cast<float>(pose[i]);
      std::uint8_t out[kMaxPacketSize];
      const std::size_t n_out = encodeActuatorKeys(a, out, sizeof(out), kKeyPosition);
      while (!stop.load()) {
        const std::uint8_t* data = nullptr;
        std::size_t n = 0;
        const ReceiveStatus st = link.receive(0.05, data, n);
        if (st == ReceiveStatus::Timeout) continue;
        if (st != ReceiveStatus::Packet) break;
        if (n != kSensorPacketSize) ++bad_sizes;
        const int k = packets.load();
        if (k == 0) decodeSensorPacket(data, n, first);
        packets.store(k + 1);
        if (k >= skip_from && k < skip_to) continue;
        link.send(out, n_out);
      }
    });
  }
  ~Client() {
    stop = true;
    if (thread.joinable()) thread.join();
  }
};

}  // namespace

TEST_CASE(serves_896_byte_packets_with_the_robot_sensors) {
  SimRobot robot(SimParameters().noiseless());
  const JointArray pose = defaultStandingPose();
  const std::string path = socketPath("a");
  SimDeviceServer server(robot, path, holdOf(pose));
  Client client(path);
  CHECK(client.link.connect());
  CHECK(server.waitForClient(2.0));
  const RawSensors s0 = robot.sensors();
  client.run();
  for (int k = 0; k < 100; ++k) server.cycle();
  client.stop = true;
  client.thread.join();
  CHECK_EQ(client.packets.load(), 100);
  CHECK_EQ(client.bad_sizes.load(), 0);
  CHECK_EQ(server.cycles(), 100u);
  CHECK_EQ(server.missedAnswers(), 0u);
  CHECK_EQ(server.badAnswers(), 0u);
  // The first packet is the robot's frame 0, in raw LoLA conventions.
  CHECK_NEAR(client.first.accelerometer[2], s0.accelerometer[2], 1e-6);
  CHECK_NEAR(client.first.accelerometer[2], -9.81, 0.2);
  double fsr = 0.0;
  for (float f : client.first.fsr) fsr += f;
  CHECK_NEAR(fsr, robot.totalMass(), 0.02 * robot.totalMass());
  CHECK_NEAR(client.first.position[index(Joint::LKneePitch)], s0.position[index(Joint::LKneePitch)], 1e-6);
  CHECK_NEAR(client.first.stiffness[index(Joint::LKneePitch)], 1.0, 1e-6);
  // Position-only packets: the commanded HeadYaw and the shared hip motor moved, on both hip joints.
  CHECK_NEAR(robot.sensors().position[index(Joint::HeadYaw)], 0.5, 0.02);
  // (0.03: the hip's 1° of gear play and its sag under the legs' weight, measured −0.321)
  CHECK_NEAR(qpos(robot, "LHipYawPitch"), -0.3, 0.03);
  CHECK_NEAR(qpos(robot, "RHipYawPitch"), -0.3, 0.03);
  // Stiffness was never sent: the initial command's stiffness (1) is still in force.
  for (double st : server.command().stiffness) CHECK_NEAR(st, 1.0, 1e-6);
}

TEST_CASE(lock_step_missing_answers_hold_the_command_and_are_counted) {
  // Each unanswered packet costs the whole answer_timeout; the answered ones must never come near it, also on
  // a slow, loaded machine: a timeout of 1 s and three packets left unanswered.
  SimRobot robot(SimParameters().noiseless());
  const JointArray pose = defaultStandingPose();
  const std::string path = socketPath("b");
  SimDeviceServer::Parameters p;
  p.answer_timeout = 1.0;
  SimDeviceServer server(robot, path, holdOf(pose), p);
  Client client(path);
  client.skip_from = 0;  // the first 3 packets stay unanswered
  client.skip_to = 3;
  CHECK(client.link.connect());
  CHECK(server.waitForClient(2.0));
  client.run();
  for (int k = 0; k < 3; ++k) server.cycle();
  CHECK_EQ(server.missedAnswers(), 3u);
  // Held: the initial pose (HeadYaw 0), not the client's 0.5.
  CHECK_NEAR(robot.sensors().position[index(Joint::HeadYaw)], pose[index(Joint::HeadYaw)], 0.01);
  for (int k = 0; k < 60; ++k) server.cycle();
  CHECK_EQ(server.missedAnswers(), 3u);
  CHECK_EQ(server.cycles(), 63u);
  CHECK_NEAR(robot.sensors().position[index(Joint::HeadYaw)], 0.5, 0.02);
}

TEST_CASE(real_time_without_answers_holds_and_counts_every_cycle) {
  SimRobot robot(SimParameters().noiseless());
  const JointArray pose = defaultStandingPose();
  const std::string path = socketPath("c");
  SimDeviceServer::Parameters p;
  p.lock_step = false;
  SimDeviceServer server(robot, path, holdOf(pose), p);
  Client client(path);
  client.skip_from = 0;
  client.skip_to = 1 << 30;
  CHECK(client.link.connect());
  CHECK(server.waitForClient(2.0));
  client.run();
  const double t0 = steadySeconds();
  for (int k = 0; k < 20; ++k) server.cycle();
  const double wall = steadySeconds() - t0;
  std::printf("real time: 20 cycles of 10 ms in %.3f s wall\n", wall);
  CHECK_EQ(server.missedAnswers(), 20u);
  CHECK_EQ(server.lateAnswers(), 20u);
  CHECK_NEAR(robot.time(), 0.2, 1e-9);
  CHECK_NEAR(robot.sensors().position[index(Joint::HeadYaw)], pose[index(Joint::HeadYaw)], 0.01);
  // Paced by the wall clock, not as fast as possible (a lower bound only: no upper timing assertion).
  CHECK_GE(wall, 0.18);
}

TEST_CASE(without_a_client_the_robot_advances_holding_the_command) {
  SimRobot robot(SimParameters().noiseless());
  const JointArray pose = defaultStandingPose();
  SimDeviceServer server(robot, socketPath("d"), holdOf(pose));
  for (int k = 0; k < 10; ++k) {
    const CycleOutcome o = server.cycle();
    CHECK(!o.sent);
    CHECK(!o.answered);
  }
  CHECK_EQ(server.missedAnswers(), 10u);
  CHECK_NEAR(robot.time(), 0.1, 1e-9);
  CHECK(!robot.truth().fallen);
}

TEST_CASE(bad_parameters_are_rejected) {
  SimRobot robot(SimParameters().noiseless());
  SimDeviceServer::Parameters p;
  p.answer_timeout = 0.0;
  CHECK_THROWS_WITH(SimDeviceServer(robot, socketPath("e"), holdOf(defaultStandingPose()), p),
                    std::invalid_argument, "answer_timeout");
  p = {};
  p.answer_window = 1.5;
  CHECK_THROWS_WITH(SimDeviceServer(robot, socketPath("e"), holdOf(defaultStandingPose()), p),
                    std::invalid_argument, "answer_window");
}
#endif  // without the module library there is no device server to test (naowalk_sim is the robot alone)

NAOWALK_TEST_MAIN()
