// Writes the seed corpora of the fuzz harnesses: fuzz_make_seeds <dir> → <dir>/{lola,control_line,config}/.
// The committed test/fuzz/corpus/ is this program's output plus regression inputs (test/fuzz/README.md);
// rerun it after a codec change that alters the byte layout.
#include "lola_test_packets.hpp"
#include "naowalk/module/config.hpp"
#include "naowalk/module/lola.hpp"
#include "naowalk/module/msgpack.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace naowalk;
using namespace naowalk::module;
using msgpack::Writer;
using namespace naowalk::test_support;

namespace {

std::filesystem::path g_root;

void write(const std::string& sub, const std::string& name, const void* data, std::size_t n) {
  const auto dir = g_root / sub;
  std::filesystem::create_directories(dir);
  std::ofstream f(dir / name, std::ios::binary | std::ios::trunc);
  f.write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
  if (!f) {
    std::fprintf(stderr, "cannot write %s\n", (dir / name).c_str());
    std::exit(1);
  }
}
void write(const std::string& sub, const std::string& name, const std::string& s) {
  write(sub, name, s.data(), s.size());
}

std::vector<std::uint8_t> sensorMap(const LolaSensorPacket& p, const std::vector<int>& order, Num mode,
                                    bool unknown_keys) {
  std::vector<std::uint8_t> b(kMaxPacketSize);
  Writer w(b.data(), b.size());
  w.mapHeader(static_cast<std::uint32_t>(order.size()) + (unknown_keys ? 2u : 0u));
  if (unknown_keys) {  // what a newer NAOqi might add: a nested map and a nil
    w.string("Extra");
    w.mapHeader(1);
    w.string("nested");
    w.arrayHeader(2);
    w.boolean(true);
    w.float64(1.5);
    w.string("Nothing");
    w.nil();
  }
  for (int k : order) sensorValue(w, p, k, mode);
  if (!w.ok()) std::exit(2);
  b.resize(w.size());
  return b;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_make_seeds <corpus-dir>\n");
    return 2;
  }
  g_root = argv[1];
  std::uint8_t buf[kMaxPacketSize];

  // ---- lola: real-size packets, other orders and encodings, unknown keys, streams, truncations ----
  const LolaSensorPacket def;
  std::size_t n = encodeSensorPacket(def, buf, sizeof(buf));
  write("lola", "sensor-default-896", buf, n);
  const LolaSensorPacket rich = richSensor();
  n = encodeSensorPacket(rich, buf, sizeof(buf));
  write("lola", "sensor-rich-896", buf, n);
  std::vector<std::uint8_t> stream(buf, buf + n);
  stream.insert(stream.end(), buf, buf + n);
  write("lola", "sensor-stream-two-packets", stream.data(), stream.size());
  write("lola", "sensor-truncated-500", buf, 500);
  const std::vector<int> reversed = {12, 11, 10, 9, 8, 7, 6, 5, 4, 3, 2, 1, 0};
  const std::vector<int> shuffled = {7, 9, 0, 12, 1, 6, 2, 5, 3, 4, 8, 10, 11};
  auto v = sensorMap(rich, reversed, Num::F32, false);
  write("lola", "sensor-reversed-keys", v.data(), v.size());
  v = sensorMap(rich, shuffled, Num::F64, false);
  write("lola", "sensor-shuffled-float64", v.data(), v.size());
  v = sensorMap(rich, shuffled, Num::Int, true);
  write("lola", "sensor-integers-unknown-keys", v.data(), v.size());
  v = sensorMap(rich, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}, Num::F32, false);  // Status missing
  write("lola", "sensor-missing-status", v.data(), v.size());

  LolaActuatorPacket a;
  for (std::size_t i = 0; i < 25; ++i) {
    a.position[i] = -0.5f + 0.04f * static_cast<float>(i);
    a.stiffness[i] = 0.9f - 0.01f * static_cast<float>(i);
  }
  a.l_eye.fill(0.5f);
  a.chest = {1.0f, 0.5f, 0.25f};
  a.sonar = {true, false};
  n = encodeActuatorPacket(a, buf, sizeof(buf), true);
  write("lola", "actuator-all-786", buf, n);
  n = encodeActuatorPacket(a, buf, sizeof(buf), false);
  write("lola", "actuator-no-sonar-777", buf, n);
  n = encodeActuatorKeys(a, buf, sizeof(buf), kKeyPosition | kKeyStiffness);  // rUNSWift's daemon
  write("lola", "actuator-position-stiffness", buf, n);
  n = encodeActuatorKeys(a, buf, sizeof(buf), kKeyChest | kKeyLEye | kKeySonar);
  write("lola", "actuator-leds-sonar", buf, n);
  {  // Sonar as numbers, keys in reverse order
    Writer w(buf, sizeof(buf));
    w.mapHeader(3);
    w.string("Sonar");
    w.arrayHeader(2);
    w.integer(1);
    w.float32(0.0f);
    w.string("Stiffness");
    w.arrayHeader(25);
    for (int i = 0; i < 25; ++i) w.float64(0.5);
    w.string("Position");
    w.arrayHeader(25);
    for (int i = 0; i < 25; ++i) w.integer(0);
    write("lola", "actuator-reordered-numbers", buf, w.size());
  }

  // ---- control_line: sample sessions (one command per line) ----
  write("control_line", "session-walk",
        "wakeUp\nmoveToward 0.5 0 0\nmoveIsActive\ngetRobotPosition\nstopMove\nstatus\n");
  write("control_line", "session-move-crlf", "move 0.1 -0.05 0.2\r\nwalkOnSpot\r\nstopMove\r\nrest\r\n");
  write("control_line", "session-config",
        "config balance both\nconfig rebuild_gains 1\nconfig cycle_time 0.012\nconfig mpc.horizon 120\n"
        "config balance timing\n");
  write("control_line", "session-errors",
        "\nmove 1 2\nmove nan 0 0\nmoveToward 1e999 0 0\nconfig\nconfig nosuch 1\nwakeUp now\nhelp\nfrobnicate\n"
        "config cycle_time -1\nconfig rebuild_gains 0\n   \t  \n");
  write("control_line", "session-rest-fallen", "rest\nwakeUp\nmoveInit\nmoveToward -1 1 -1\nstatus\n");

  // ---- config: the full dump, the documented example, and broken files ----
  ModuleConfig c;
  write("config", "full-dump.ini", configToIni(c));
  write("config", "example.ini",
        "; naowalk-module parameters\n[engine]\ncycle_time = 0.01\nmpc.r_over_q = 1e-7\nbalance = open\n"
        "[module]\nramp_time = 1.0\nstart_awake = no\n[control]\nmax_line_length = 256\n"
        "[run]\ndevice = /tmp/robocup\ncontrol = /tmp/naowalk-control\ncontrol_port = 0\nlog =\n");
  write("config", "reordered.ini",
        "[run]\nlog = /tmp/x.nwlog\n[control]\nmax_clients = 2\n[module]\nfall_cycles = 7\n"
        "[engine]\nbalance = both\ncom_height = 0.26\nmpc.horizon = 120\n");
  write("config", "errors.ini", "[engine]\ncom_height = 0.26m\nmpc.horizon = 100.5\n[nosuch]\nx = 1\n");
  write("config", "outside-section.ini", "cycle_time = 0.01\n[engine\n");
  std::printf("seeds written to %s\n", argv[1]);
  return 0;
}
