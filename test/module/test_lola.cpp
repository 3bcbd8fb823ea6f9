// Tests of the LoLA packet codec and the LoLA ⇄ SI conversion.
#include "allocation_counter.hpp"
#include "check.hpp"
#include "lola_test_packets.hpp"
#include "naowalk/module/lola.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using namespace naowalk;
using namespace naowalk::module;
using naowalk::module::msgpack::Writer;
using namespace naowalk::test_support;

namespace {

LolaActuatorPacket richActuator() {
  LolaActuatorPacket a;
  for (std::size_t i = 0; i < 25; ++i) {
    a.position[i] = -0.5f + 0.04f * static_cast<float>(i);
    a.stiffness[i] = 0.9f - 0.01f * static_cast<float>(i);
  }
  for (std::size_t i = 0; i < 10; ++i) {
    a.l_ear[i] = 0.1f * static_cast<float>(i);
    a.r_ear[i] = 1.0f - 0.1f * static_cast<float>(i);
  }
  for (std::size_t i = 0; i < 24; ++i) {
    a.l_eye[i] = static_cast<float>(i) / 24.0f;
    a.r_eye[i] = static_cast<float>(24 - i) / 24.0f;
  }
  a.chest = {1.0f, 0.5f, 0.25f};
  a.l_foot = {0.1f, 0.2f, 0.3f};
  a.r_foot = {0.4f, 0.5f, 0.6f};
  for (std::size_t i = 0; i < 12; ++i) a.skull[i] = 0.05f * static_cast<float>(i);
  a.sonar = {true, false};
  return a;
}

bool samePacket(const LolaSensorPacket& a, const LolaSensorPacket& b) {
  return sameBits(a.accelerometer, b.accelerometer) && sameBits(a.angles, b.angles) &&
         sameBits(a.battery, b.battery) && sameBits(a.current, b.current) && sameBits(a.fsr, b.fsr) &&
         sameBits(a.gyroscope, b.gyroscope) && sameBits(a.position, b.position) &&
         sameBits(a.sonar, b.sonar) && sameBits(a.stiffness, b.stiffness) &&
         sameBits(a.temperature, b.temperature) && sameBits(a.touch, b.touch) &&
         sameBits(a.status, b.status) && a.robot_config == b.robot_config;
}

bool samePacket(const LolaActuatorPacket& a, const LolaActuatorPacket& b) {
  return sameBits(a.position, b.position) && sameBits(a.stiffness, b.stiffness) &&
         sameBits(a.l_ear, b.l_ear) && sameBits(a.r_ear, b.r_ear) && sameBits(a.l_eye, b.l_eye) &&
         sameBits(a.r_eye, b.r_eye) && sameBits(a.chest, b.chest) && sameBits(a.l_foot, b.l_foot) &&
         sameBits(a.r_foot, b.r_foot) && sameBits(a.skull, b.skull) && a.sonar == b.sonar &&
         a.present == b.present;
}

// Encode the keys `order` (indices into kSensorKeys) with `mode`; `extra` writes additional entries
// before the first key and counts how many it wrote.
template <class Extra>
std::vector<std::uint8_t> buildSensor(const LolaSensorPacket& p, const std::vector<int>& order, Num mode,
                                      std::uint32_t extra_entries, Extra extra) {
  std::vector<std::uint8_t> buf(kMaxPacketSize);
  Writer w(buf.data(), buf.size());
  w.mapHeader(static_cast<std::uint32_t>(order.size()) + extra_entries);
  extra(w);
  for (int k : order) sensorValue(w, p, k, mode);
  CHECK(w.ok());
  buf.resize(w.size());
  return buf;
}

std::vector<std::uint8_t> buildSensor(const LolaSensorPacket& p, const std::vector<int>& order, Num mode) {
  return buildSensor(p, order, mode, 0, [](Writer&) {});
}

std::vector<int> allKeys() { return {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}; }

DecodeError decodeWithUntouchedCheck(const std::vector<std::uint8_t>& b) {
  LolaSensorPacket out = poisoned<LolaSensorPacket>();
  const Snapshot<LolaSensorPacket> snap(out);
  const DecodeError e = decodeSensorPacket(b.data(), b.size(), out);
  if (e != DecodeError::None) CHECK(snap.same(out));
  return e;
}

std::size_t find(const std::uint8_t* b, std::size_t n, const char* s) {
  const std::size_t len = std::strlen(s);
  for (std::size_t i = 0; i + len <= n; ++i)
    if (std::memcmp(b + i, s, len) == 0) return i;
  return n;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
TEST_CASE(sensor_packet_is_896_bytes_in_the_real_key_order) {
  const LolaSensorPacket p = richSensor();
  std::uint8_t buf[kMaxPacketSize];
  const std::size_t n = encodeSensorPacket(p, buf, sizeof buf);
  CHECK_EQ(n, kSensorPacketSize);
  CHECK_EQ(static_cast<int>(buf[0]), 0x8d);  // fixmap, 13 entries
  CHECK_EQ(static_cast<int>(buf[1]), 0xab);  // fixstr 11 "RobotConfig"
  CHECK(std::memcmp(buf + 2, "RobotConfig", 11) == 0);
  CHECK_EQ(static_cast<int>(buf[13]), 0x94);  // fixarray 4
  CHECK_EQ(static_cast<int>(buf[14]), 0xb4);  // fixstr 20 (BodyId)
  // Keys appear in the real robot's order.
  std::size_t last = 0;
  for (const char* k : {"RobotConfig", "Accelerometer", "Angles", "Battery", "Current", "FSR", "Gyroscope",
                        "Position", "Sonar", "Stiffness", "Temperature", "Touch", "Status"}) {
    const std::size_t at = find(buf, n, k);
    CHECK_LT(at, n);
    CHECK_GE(at, last);
    last = at;
  }
  // The tail: "Status" as fixstr, array16 of 25, then 25 positive fixints.
  CHECK_EQ(static_cast<int>(buf[n - 35]), 0xa6);
  CHECK(std::memcmp(buf + n - 34, "Status", 6) == 0);
  CHECK_EQ(static_cast<int>(buf[n - 25 - 3]), 0xdc);
  CHECK_EQ(static_cast<int>(buf[n - 25 - 2]), 0x00);
  CHECK_EQ(static_cast<int>(buf[n - 25 - 1]), 25);
  for (std::size_t i = 0; i < 25; ++i) CHECK_EQ(static_cast<int>(buf[n - 25 + i]), static_cast<int>(i % 4));
  // Position: array16 header and float32 elements (0xca).
  const std::size_t pos = find(buf, n, "Position");
  CHECK_EQ(static_cast<int>(buf[pos + 8]), 0xdc);
  CHECK_EQ(static_cast<int>(buf[pos + 11]), 0xca);

  // Layout constancy: a default packet has every key at the same offset (B-Human parses by offset).
  std::uint8_t def[kMaxPacketSize];
  CHECK_EQ(encodeSensorPacket(LolaSensorPacket{}, def, sizeof def), kSensorPacketSize);
  for (const char* k : {"Accelerometer", "Position", "Stiffness", "Status"})
    CHECK_EQ(find(def, kSensorPacketSize, k), find(buf, n, k));

  // Too small a buffer: 0, never a partial count.
  CHECK_EQ(encodeSensorPacket(p, buf, kSensorPacketSize - 1), 0u);
  CHECK_EQ(encodeSensorPacket(p, nullptr, 4096), 0u);
}

TEST_CASE(sensor_round_trip_is_bit_exact) {
  const LolaSensorPacket p = richSensor();
  std::uint8_t buf[kSensorPacketSize];
  CHECK_EQ(encodeSensorPacket(p, buf, sizeof buf), kSensorPacketSize);
  LolaSensorPacket q = poisoned<LolaSensorPacket>();
  CHECK(decodeSensorPacket(buf, kSensorPacketSize, q) == DecodeError::None);
  CHECK(samePacket(p, q));
  CHECK(std::strcmp(q.robot_config[0].data(), "P0000073A03S83I00011") == 0);
  CHECK(std::strcmp(q.robot_config[1].data(), "6.0.0") == 0);
  CHECK(std::strcmp(q.robot_config[2].data(), "P0000074A05S93I00033") == 0);
  CHECK(std::strcmp(q.robot_config[3].data(), "6.0.1") == 0);
  CHECK_EQ(q.position[7], p.position[7]);
  CHECK_EQ(q.battery[1], -32552.0f);
}

TEST_CASE(actuator_packets_are_786_and_777_bytes_and_round_trip) {
  const LolaActuatorPacket a = richActuator();
  std::uint8_t buf[kMaxPacketSize];
  const std::size_t full = encodeActuatorPacket(a, buf, sizeof buf, true);
  CHECK_EQ(full, kActuatorPacketSize);
  CHECK_EQ(static_cast<int>(buf[0]), 0x8b);  // fixmap 11
  CHECK(std::memcmp(buf + 2, "Position", 8) == 0);  // B-Human order starts with Position
  CHECK_EQ(static_cast<int>(buf[full - 2]), 0xc3);  // Sonar [true, false] at the end
  CHECK_EQ(static_cast<int>(buf[full - 1]), 0xc2);
  LolaActuatorPacket b = poisoned<LolaActuatorPacket>();
  CHECK(decodeActuatorPacket(buf, full, b) == DecodeError::None);
  CHECK(samePacket(a, b));
  CHECK_EQ(b.present, static_cast<std::uint16_t>(kAllActuatorKeys));

  const std::size_t nosonar = encodeActuatorPacket(a, buf, sizeof buf, false);
  CHECK_EQ(nosonar, kActuatorPacketSizeNoSonar);
  CHECK_EQ(static_cast<int>(buf[0]), 0x8a);  // fixmap 10
  LolaActuatorPacket c = richActuator();
  c.sonar = {false, true};  // absent key keeps the previous value
  CHECK(decodeActuatorPacket(buf, nosonar, c) == DecodeError::None);
  CHECK_EQ(c.present, static_cast<std::uint16_t>(kAllActuatorKeysNoSonar));
  CHECK((c.sonar == std::array<bool, 2>{false, true}));
  CHECK(sameBits(c.l_eye, a.l_eye));
  CHECK_EQ(encodeActuatorPacket(a, buf, kActuatorPacketSize - 1, true), 0u);
}

TEST_CASE(actuator_subset_as_rUNSWift_daemon_sends) {
  LolaActuatorPacket a = richActuator();
  std::uint8_t buf[kMaxPacketSize];
  const std::size_t n = encodeActuatorKeys(a, buf, sizeof buf, kKeyChest | kKeyLEar | kKeyREar);
  CHECK_EQ(n, 1u + 56u + 56u + 22u);
  LolaActuatorPacket prev;  // all zeros
  prev.position[3] = 0.7f;
  CHECK(decodeActuatorPacket(buf, n, prev) == DecodeError::None);
  CHECK_EQ(prev.present, static_cast<std::uint16_t>(kKeyChest | kKeyLEar | kKeyREar));
  CHECK(sameBits(prev.chest, a.chest));
  CHECK(sameBits(prev.l_ear, a.l_ear));
  CHECK_EQ(prev.position[3], 0.7f);  // not in the packet: kept
  CHECK_EQ(prev.l_foot[0], 0.0f);
  // An empty map is a valid (empty) actuator packet, but not a sensor packet.
  const std::uint8_t empty[1] = {0x80};
  CHECK(decodeActuatorPacket(empty, 1, prev) == DecodeError::None);
  CHECK_EQ(prev.present, 0u);
  LolaSensorPacket s;
  CHECK(decodeSensorPacket(empty, 1, s) == DecodeError::MissingKey);
}

TEST_CASE(other_key_order_and_number_encodings_decode_to_the_same_frame) {
  const LolaSensorPacket p = richSensor();
  std::uint8_t ref_buf[kSensorPacketSize];
  encodeSensorPacket(p, ref_buf, sizeof ref_buf);
  LolaSensorPacket ref;
  CHECK(decodeSensorPacket(ref_buf, sizeof ref_buf, ref) == DecodeError::None);
  const SensorFrame ref_frame = toSensorFrame(ref, 1.5);

  std::vector<int> reversed = allKeys();
  std::reverse(reversed.begin(), reversed.end());
  std::vector<int> alphabetical = {1, 2, 3, 4, 5, 6, 7, 0, 8, 12, 9, 10, 11};
  for (const auto& order : {reversed, alphabetical}) {
    for (Num mode : {Num::F32, Num::F64, Num::Int}) {
      const auto b = buildSensor(p, order, mode);
      if (mode == Num::F64) CHECK_GT(b.size(), kSensorPacketSize);  // really a different encoding
      LolaSensorPacket q;
      CHECK(decodeSensorPacket(b.data(), b.size(), q) == DecodeError::None);
      CHECK(samePacket(ref, q));
      const SensorFrame f = toSensorFrame(q, 1.5);
      CHECK(std::memcmp(f.position.data(), ref_frame.position.data(), sizeof f.position) == 0);
      CHECK(std::memcmp(f.fsr.data(), ref_frame.fsr.data(), sizeof f.fsr) == 0);
      CHECK_EQ(f.accelerometer.z(), ref_frame.accelerometer.z());
      CHECK_EQ(f.gyro.y(), ref_frame.gyro.y());
    }
  }
}

TEST_CASE(unknown_keys_are_skipped) {
  const LolaSensorPacket p = richSensor();
  const auto b = buildSensor(p, allKeys(), Num::F32, 4, [](Writer& w) {
    w.string("Future");  // nested unknown value, 3 levels below the top map
    w.mapHeader(2);
    w.string("a");
    w.arrayHeader(2);
    w.nil();
    w.mapHeader(1);
    w.string("b");
    w.float64(1.0);
    w.string("c");
    w.string("text");
    w.string("Positio");  // a near-miss of a real key is just unknown
    w.arrayHeader(25);
    for (int i = 0; i < 25; ++i) w.float32(99.0f);
    w.string("Flag");
    w.boolean(true);
    w.string("");
    w.integer(-5);
  });
  LolaSensorPacket q;
  CHECK(decodeSensorPacket(b.data(), b.size(), q) == DecodeError::None);
  CHECK(samePacket(p, q));
}

TEST_CASE(robot_config_strings) {
  LolaSensorPacket p = richSensor();
  std::snprintf(p.robot_config[0].data(), 24, "%s", "ABCDEFGHIJKLMNOPQRSTUVW");  // 23, the maximum
  std::snprintf(p.robot_config[1].data(), 24, "%s", "");
  std::uint8_t buf[kMaxPacketSize];
  const std::size_t n = encodeSensorPacket(p, buf, sizeof buf);
  CHECK_EQ(n, kSensorPacketSize + 3 - 5);
  LolaSensorPacket q;
  CHECK(decodeSensorPacket(buf, n, q) == DecodeError::None);
  CHECK(std::strcmp(q.robot_config[0].data(), "ABCDEFGHIJKLMNOPQRSTUVW") == 0);
  CHECK_EQ(q.robot_config[1][0], '\0');
  // A char[24] without terminator is cut at 23 characters by the encoder: always decodable.
  std::memset(p.robot_config[2].data(), 'Z', 24);
  const std::size_t n2 = encodeSensorPacket(p, buf, sizeof buf);
  CHECK(decodeSensorPacket(buf, n2, q) == DecodeError::None);
  CHECK_EQ(std::strlen(q.robot_config[2].data()), 23u);

  // str8 strings (new spec) are accepted; a 24-character entry is rejected.
  auto withConfig = [](const char* s0) {
    LolaSensorPacket base = richSensor();
    return buildSensor(base, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}, Num::F32, 1, [=](Writer& w) {
      w.string("RobotConfig");
      w.arrayHeader(4);
      w.string(s0);
      w.string("6.0.0");
      w.string("P0000074A05S93I00033");
      w.string("6.0.0");
    });
  };
  const auto ok = withConfig("P0000073A03S83I00011");
  CHECK(decodeWithUntouchedCheck(ok) == DecodeError::None);
  CHECK(decodeWithUntouchedCheck(withConfig("ABCDEFGHIJKLMNOPQRSTUVWX")) == DecodeError::StringTooLong);
  // str8 form of "6.0.0" spliced in place of the fixstr.
  std::vector<std::uint8_t> s8 = ok;
  const std::size_t at = find(s8.data(), s8.size(), "6.0.0") - 1;  // the 0xa5 header
  CHECK_EQ(static_cast<int>(s8[at]), 0xa5);
  s8[at] = 0x05;
  s8.insert(s8.begin() + static_cast<long>(at), 0xd9);
  LolaSensorPacket r;
  CHECK(decodeSensorPacket(s8.data(), s8.size(), r) == DecodeError::None);
  CHECK(std::strcmp(r.robot_config[1].data(), "6.0.0") == 0);
  // A number where a string belongs.
  const auto bad = buildSensor(richSensor(), {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12}, Num::F32, 1, [](Writer& w) {
    w.string("RobotConfig");
    w.arrayHeader(4);
    for (int i = 0; i < 4; ++i) w.integer(i);
  });
  CHECK(decodeWithUntouchedCheck(bad) == DecodeError::WrongType);
}

TEST_CASE(truncation_at_every_byte_is_rejected_untouched) {
  std::uint8_t buf[kSensorPacketSize];
  encodeSensorPacket(richSensor(), buf, sizeof buf);
  LolaSensorPacket out = poisoned<LolaSensorPacket>();
  const Snapshot<LolaSensorPacket> snap(out);
  int truncated = 0;
  for (std::size_t k = 0; k < kSensorPacketSize; ++k) {
    const DecodeError e = decodeSensorPacket(buf, k, out);
    truncated += e == DecodeError::Truncated;
    if (e != DecodeError::Truncated) std::printf("  prefix %zu: %s\n", k, describe(e));
  }
  CHECK_EQ(truncated, static_cast<int>(kSensorPacketSize));
  CHECK(snap.same(out));

  std::uint8_t abuf[kActuatorPacketSize];
  encodeActuatorPacket(richActuator(), abuf, sizeof abuf, true);
  LolaActuatorPacket aout = poisoned<LolaActuatorPacket>();
  const Snapshot<LolaActuatorPacket> asnap(aout);
  int atrunc = 0;
  for (std::size_t k = 0; k < kActuatorPacketSize; ++k)
    atrunc += decodeActuatorPacket(abuf, k, aout) == DecodeError::Truncated;
  CHECK_EQ(atrunc, static_cast<int>(kActuatorPacketSize));
  CHECK(asnap.same(aout));
}

TEST_CASE(random_corruptions_never_crash_and_never_half_apply) {
  std::uint8_t sensor[kSensorPacketSize];
  encodeSensorPacket(richSensor(), sensor, sizeof sensor);
  std::uint8_t act[kActuatorPacketSize];
  encodeActuatorPacket(richActuator(), act, sizeof act, true);

  std::mt19937 rng(20120623u);  // fixed seed: the run is reproducible
  std::uniform_int_distribution<int> byte(0, 255);
  long ok = 0, rejected = 0, untouched_violations = 0, nonfinite_accepted = 0, scan_violations = 0;
  long by_error[16] = {0};
  std::vector<std::uint8_t> b;
  const int kRuns = 120000;
  for (int run = 0; run < kRuns; ++run) {
    const bool is_sensor = run % 4 != 3;
    const std::uint8_t* src = is_sensor ? sensor : act;
    const std::size_t n = is_sensor ? kSensorPacketSize : kActuatorPacketSize;
    b.assign(src, src + n);
    const int mutations = 1 + static_cast<int>(rng() % 4);
    for (int m = 0; m < mutations; ++m) {
      const unsigned kind = rng() % 10;
      const std::size_t at = rng() % b.size();
      if (kind < 6) {
        b[at] = static_cast<std::uint8_t>(byte(rng));  // overwrite
      } else if (kind < 7) {
        b[at] ^= static_cast<std::uint8_t>(1u << (rng() % 8));  // bit flip
      } else if (kind < 8) {
        b.insert(b.begin() + static_cast<long>(at), static_cast<std::uint8_t>(byte(rng)));
      } else if (kind < 9 && b.size() > 1) {
        b.erase(b.begin() + static_cast<long>(at));
      } else {
        b.resize(at + 1);  // truncate
      }
    }
    const FrameScan fs = scanMessage(b.data(), b.size());
    if (fs.length > b.size() || (fs.length > 0 && fs.error != DecodeError::None)) ++scan_violations;
    DecodeError e;
    if (is_sensor) {
      LolaSensorPacket out = poisoned<LolaSensorPacket>();
      const Snapshot<LolaSensorPacket> snap(out);
      e = decodeSensorPacket(b.data(), b.size(), out);
      if (e != DecodeError::None && !snap.same(out)) ++untouched_violations;
      if (e == DecodeError::None) {
        for (float v : out.position) nonfinite_accepted += !std::isfinite(v);
        for (float v : out.fsr) nonfinite_accepted += !std::isfinite(v);
        for (float v : out.accelerometer) nonfinite_accepted += !std::isfinite(v);
      }
    } else {
      LolaActuatorPacket out = poisoned<LolaActuatorPacket>();
      const Snapshot<LolaActuatorPacket> snap(out);
      e = decodeActuatorPacket(b.data(), b.size(), out);
      if (e != DecodeError::None && !snap.same(out)) ++untouched_violations;
      if (e == DecodeError::None)
        for (float v : out.position) nonfinite_accepted += !std::isfinite(v);
    }
    if (e == DecodeError::None) ++ok;
    else ++rejected;
    ++by_error[static_cast<int>(e) & 15];
  }
  std::printf("  %d corrupted packets: %ld decoded, %ld rejected\n", kRuns, ok, rejected);
  for (int i = 0; i < 16; ++i)
    if (by_error[i] > 0) std::printf("    %-70s %ld\n", describe(static_cast<DecodeError>(i)), by_error[i]);
  CHECK_EQ(ok + rejected, static_cast<long>(kRuns));
  CHECK_EQ(untouched_violations, 0);
  CHECK_EQ(nonfinite_accepted, 0);
  CHECK_EQ(scan_violations, 0);
  // Both outcomes occur in bulk, so the loop really exercised the error paths and the value paths.
  CHECK_GT(ok, 5000);
  CHECK_GT(rejected, 50000);
  CHECK_GT(by_error[static_cast<int>(DecodeError::Truncated)], 1000);
  CHECK_GT(by_error[static_cast<int>(DecodeError::WrongType)], 1000);
  CHECK_GT(by_error[static_cast<int>(DecodeError::NonFinite)], 20);
}

TEST_CASE(wrong_types_lengths_duplicates_nan_depth_are_rejected) {
  const LolaSensorPacket p = richSensor();
  const std::vector<int> but_position = {0, 1, 2, 3, 4, 5, 6, 8, 9, 10, 11, 12};
  auto withPosition = [&](auto writeValue) {
    return buildSensor(p, but_position, Num::F32, 1, [&](Writer& w) {
      w.string("Position");
      writeValue(w);
    });
  };
  // Sanity: the builder with a proper Position decodes.
  CHECK(decodeWithUntouchedCheck(withPosition([](Writer& w) {
          w.arrayHeader(25);
          for (int i = 0; i < 25; ++i) w.float32(0.1f);
        })) == DecodeError::None);
  // Wrong types: the value, or one element.
  CHECK(decodeWithUntouchedCheck(withPosition([](Writer& w) { w.string("0.1"); })) == DecodeError::WrongType);
  CHECK(decodeWithUntouchedCheck(withPosition([](Writer& w) { w.float32(0.1f); })) == DecodeError::WrongType);
  CHECK(decodeWithUntouchedCheck(withPosition([](Writer& w) {
          w.arrayHeader(25);
          for (int i = 0; i < 24; ++i) w.float32(0.1f);
          w.boolean(true);
        })) == DecodeError::WrongType);
  // Oversized and short arrays.
  for (std::uint32_t len : {24u, 26u, 1000u}) {
    CHECK(decodeWithUntouchedCheck(withPosition([len](Writer& w) {
            w.arrayHeader(len);
            for (std::uint32_t i = 0; i < len; ++i) w.integer(0);
          })) == DecodeError::WrongLength);
  }
  // NaN / infinity / beyond float range.
  CHECK(decodeWithUntouchedCheck(withPosition([](Writer& w) {
          w.arrayHeader(25);
          for (int i = 0; i < 25; ++i) w.float32(i == 7 ? std::numeric_limits<float>::quiet_NaN() : 0.f);
        })) == DecodeError::NonFinite);
  CHECK(decodeWithUntouchedCheck(withPosition([](Writer& w) {
          w.arrayHeader(25);
          for (int i = 0; i < 25; ++i) w.float64(i == 24 ? -std::numeric_limits<double>::infinity() : 0.);
        })) == DecodeError::NonFinite);
  CHECK(decodeWithUntouchedCheck(withPosition([](Writer& w) {
          w.arrayHeader(25);
          for (int i = 0; i < 25; ++i) w.float64(i == 3 ? 1e300 : 0.);
        })) == DecodeError::OutOfRange);
  // Duplicate key (even with identical content).
  std::vector<int> dup = allKeys();
  dup.push_back(7);
  CHECK(decodeWithUntouchedCheck(buildSensor(p, dup, Num::F32)) == DecodeError::DuplicateKey);
  // Missing key.
  CHECK(decodeWithUntouchedCheck(buildSensor(p, but_position, Num::F32)) == DecodeError::MissingKey);
  // Not a map at the top; a non-string key.
  std::uint8_t arr[kSensorPacketSize];
  encodeSensorPacket(p, arr, sizeof arr);
  arr[0] = 0x9d;  // fixarray 13 instead of fixmap 13
  CHECK(decodeWithUntouchedCheck(std::vector<std::uint8_t>(arr, arr + sizeof arr)) == DecodeError::NotAMap);
  CHECK(decodeWithUntouchedCheck(buildSensor(p, allKeys(), Num::F32, 1, [](Writer& w) {
          w.integer(1);
          w.float32(0.f);
        })) == DecodeError::WrongType);
  // Deep nesting inside an unknown key: 8 levels below the top map is too deep (9 in total).
  CHECK(decodeWithUntouchedCheck(buildSensor(p, allKeys(), Num::F32, 1, [](Writer& w) {
          w.string("Deep");
          for (int i = 0; i < 7; ++i) w.arrayHeader(1);
          w.arrayHeader(0);
        })) == DecodeError::TooDeep);
  CHECK(decodeWithUntouchedCheck(buildSensor(p, allKeys(), Num::F32, 1, [](Writer& w) {
          w.string("Deep");
          for (int i = 0; i < 6; ++i) w.arrayHeader(1);
          w.arrayHeader(0);
        })) == DecodeError::None);
  // Status outside 0..255 or not integral.
  auto withStatus = [&](auto writeValue) {
    return buildSensor(p, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}, Num::F32, 1, [&](Writer& w) {
      w.string("Status");
      w.arrayHeader(25);
      for (int i = 0; i < 24; ++i) w.integer(0);
      writeValue(w);
    });
  };
  CHECK(decodeWithUntouchedCheck(withStatus([](Writer& w) { w.integer(256); })) == DecodeError::OutOfRange);
  CHECK(decodeWithUntouchedCheck(withStatus([](Writer& w) { w.integer(-1); })) == DecodeError::OutOfRange);
  CHECK(decodeWithUntouchedCheck(withStatus([](Writer& w) { w.float32(1.5f); })) == DecodeError::OutOfRange);
  {
    const auto b = withStatus([](Writer& w) { w.float32(2.0f); });
    LolaSensorPacket q;
    CHECK(decodeSensorPacket(b.data(), b.size(), q) == DecodeError::None);
    CHECK_EQ(static_cast<int>(q.status[24]), 2);
  }
  // Trailing bytes after the map; more than kMaxPacketSize bytes.
  std::vector<std::uint8_t> trailing(arr, arr + sizeof arr);
  trailing[0] = 0x8d;
  trailing.push_back(0xc0);
  CHECK(decodeWithUntouchedCheck(trailing) == DecodeError::TrailingBytes);
  std::vector<std::uint8_t> huge(kMaxPacketSize + 1, 0xc0);
  CHECK(decodeWithUntouchedCheck(huge) == DecodeError::Oversized);
  // Actuator: Sonar as numbers is accepted, as a string is not.
  std::uint8_t abuf[64];
  Writer w(abuf, sizeof abuf);
  w.mapHeader(1);
  w.string("Sonar");
  w.arrayHeader(2);
  w.integer(0);
  w.float32(1.0f);
  LolaActuatorPacket a;
  CHECK(decodeActuatorPacket(abuf, w.size(), a) == DecodeError::None);
  CHECK(!a.sonar[0]);
  CHECK(a.sonar[1]);
  CHECK_EQ(a.present, static_cast<std::uint16_t>(kKeySonar));
  Writer w2(abuf, sizeof abuf);
  w2.mapHeader(2);
  w2.string("Chest");
  w2.arrayHeader(3);
  for (int i = 0; i < 3; ++i) w2.float32(1.f);
  w2.string("Chest");
  w2.arrayHeader(3);
  for (int i = 0; i < 3; ++i) w2.float32(1.f);
  LolaActuatorPacket a2 = poisoned<LolaActuatorPacket>();
  const Snapshot<LolaActuatorPacket> s2(a2);
  CHECK(decodeActuatorPacket(abuf, w2.size(), a2) == DecodeError::DuplicateKey);
  CHECK(s2.same(a2));
}

TEST_CASE(every_error_has_a_clear_message) {
  for (int i = 0; i <= static_cast<int>(DecodeError::BufferTooSmall); ++i) {
    const char* m = describe(static_cast<DecodeError>(i));
    CHECK(m != nullptr);
    CHECK_GT(std::strlen(m), 1u);
  }
  CHECK(std::strstr(describe(DecodeError::DuplicateKey), "duplicate") != nullptr);
  CHECK(std::strstr(describe(DecodeError::Truncated), "truncated") != nullptr);
  CHECK(std::strcmp(describe(DecodeError::None), "ok") == 0);
}

// ---- conversion --------------------------------------------------------------------------------
TEST_CASE(accelerometer_sign_fsr_units_and_hip_yaw_pitch) {
  LolaSensorPacket p;
  p.accelerometer = {8.67f, 0.29f, -5.49f};  // NaoTH's real dump: leaning forward (AngleY 0.99)
  p.angles = {0.0f, 0.99f};
  p.fsr = {1.25f, 0.5f, 0.0f, 2.0f, 0.1f, 0.2f, 0.3f, 0.4f};
  p.gyroscope = {0.1f, -0.2f, 0.3f};
  p.position[7] = 0.3f;  // LHipYawPitch: the one shared hip motor
  p.stiffness[7] = 0.8f;
  const SensorFrame f = toSensorFrame(p, 12.5);
  CHECK_EQ(f.time, 12.5);
  // Proper acceleration: +z up when upright, i.e. the negated raw value on every axis.
  CHECK_NEAR(f.accelerometer.x(), -8.67, 1e-6);
  CHECK_NEAR(f.accelerometer.y(), -0.29, 1e-6);
  CHECK_NEAR(f.accelerometer.z(), 5.49, 1e-6);
  LolaSensorPacket upright;
  CHECK_NEAR(toSensorFrame(upright, 0.0).accelerometer.z(), 9.81, 1e-6);
  // kg → N with g = 9.81.
  CHECK_NEAR(f.fsr[0], 12.2625, 1e-6);
  CHECK_NEAR(f.fsr[3], 19.62, 1e-6);
  CHECK_NEAR(f.fsr[7], 0.4 * 9.81, 1e-6);
  CHECK_EQ(f.fsr[2], 0.0);
  CHECK_NEAR(f.gyro.x(), 0.1, 1e-7);
  CHECK_NEAR(f.gyro.y(), -0.2, 1e-7);
  CHECK_NEAR(f.gyro.z(), 0.3, 1e-7);
  CHECK_NEAR(f.imu_angles.y(), 0.99, 1e-7);
  CHECK_NEAR(f.position[index(Joint::LHipYawPitch)], 0.3, 1e-7);
  CHECK_NEAR(f.stiffness[index(Joint::LHipYawPitch)], 0.8, 1e-7);
  CHECK_EQ(f.position[index(Joint::RHipRoll)], 0.0);  // index 13, not shifted by a phantom RHipYawPitch

  MotorCommand c;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    c.position[i] = 0.01 * static_cast<double>(i);
    c.stiffness[i] = 1.0;
  }
  LolaActuatorPacket a;
  a.present = 0;
  a.chest = {1.f, 0.f, 0.f};
  toActuatorPacket(c, a);
  CHECK_NEAR(a.position[7], 0.07, 1e-7);
  CHECK_NEAR(a.position[24], 0.24, 1e-7);
  CHECK_EQ(a.stiffness[0], 1.0f);
  CHECK_EQ(a.present, static_cast<std::uint16_t>(kKeyPosition | kKeyStiffness));
  CHECK_EQ(a.chest[0], 1.0f);  // LEDs untouched
  const MotorCommand back = toMotorCommand(a);
  for (std::size_t i = 0; i < kJointCount; ++i) CHECK_NEAR(back.position[i], c.position[i], 1e-7);
}

TEST_CASE(sensor_frame_and_packet_conversions_are_inverse) {
  // packet → frame → packet is bit-exact (float → double → float).
  const LolaSensorPacket p = richSensor();
  LolaSensorPacket q = richSensor();
  q.position.fill(-7.f);
  q.fsr.fill(-7.f);
  q.accelerometer.fill(-7.f);
  toSensorPacket(toSensorFrame(p, 3.0), q);
  CHECK(samePacket(p, q));

  // frame → packet → frame is the identity up to float precision.
  SensorFrame f;
  f.time = 2.0;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    f.position[i] = -1.0 + 0.083 * static_cast<double>(i);
    f.stiffness[i] = 0.04 * static_cast<double>(i);
  }
  f.gyro = {0.3, -0.7, 1.1};
  f.accelerometer = {0.4, -0.2, 9.7};
  f.imu_angles = {0.02, -0.05};
  for (std::size_t i = 0; i < 8; ++i) f.fsr[i] = 3.3 * static_cast<double>(i);
  LolaSensorPacket r;
  toSensorPacket(f, r);
  CHECK_NEAR(r.accelerometer[2], -9.7, 1e-6);  // raw sign on the wire
  CHECK_NEAR(r.fsr[1], 3.3 / 9.81, 1e-7);       // kg on the wire
  const SensorFrame g = toSensorFrame(r, f.time);
  CHECK_EQ(g.time, 2.0);
  for (std::size_t i = 0; i < kJointCount; ++i) {
    CHECK_NEAR(g.position[i], f.position[i], 1e-7);
    CHECK_NEAR(g.stiffness[i], f.stiffness[i], 1e-7);
  }
  for (int a = 0; a < 3; ++a) {
    CHECK_NEAR(g.gyro[a], f.gyro[a], 1e-7);
    CHECK_NEAR(g.accelerometer[a], f.accelerometer[a], 1e-6);
  }
  for (int a = 0; a < 2; ++a) CHECK_NEAR(g.imu_angles[a], f.imu_angles[a], 1e-8);
  for (std::size_t i = 0; i < 8; ++i) CHECK_NEAR(g.fsr[i], f.fsr[i], 3e-6);
  // Battery, touch, status, ... are not part of the frame: toSensorPacket leaves them alone.
  CHECK_EQ(r.battery[1], -32708.0f);
  CHECK_EQ(r.sonar[0], 0.2f);
}

TEST_CASE(degenerate_values_never_become_nan) {
  LolaSensorPacket p;
  p.position[3] = std::numeric_limits<float>::quiet_NaN();
  p.fsr[0] = std::numeric_limits<float>::infinity();
  p.gyroscope[1] = -std::numeric_limits<float>::infinity();
  const SensorFrame f = toSensorFrame(p, std::numeric_limits<double>::quiet_NaN());
  CHECK_EQ(f.time, 0.0);
  CHECK_EQ(f.position[3], 0.0);
  CHECK_EQ(f.fsr[0], 0.0);
  CHECK_EQ(f.gyro.y(), 0.0);

  SensorFrame big;
  big.position[0] = 1e300;
  big.position[1] = -1e300;
  big.fsr[0] = std::numeric_limits<double>::quiet_NaN();
  LolaSensorPacket q;
  toSensorPacket(big, q);
  CHECK_EQ(q.position[0], FLT_MAX);
  CHECK_EQ(q.position[1], -FLT_MAX);
  CHECK_EQ(q.fsr[0], 0.0f);

  // A NaN joint target goes out as a free joint (stiffness 0), not as a jump at full stiffness.
  MotorCommand c;
  c.stiffness.fill(1.0);
  c.position[9] = std::numeric_limits<double>::quiet_NaN();
  c.stiffness[10] = std::numeric_limits<double>::infinity();
  LolaActuatorPacket a;
  toActuatorPacket(c, a);
  CHECK_EQ(a.position[9], 0.0f);
  CHECK_EQ(a.stiffness[9], 0.0f);
  CHECK_EQ(a.stiffness[10], 0.0f);
  CHECK_EQ(a.stiffness[11], 1.0f);
  LolaActuatorPacket hand;
  hand.position[2] = std::numeric_limits<float>::quiet_NaN();
  hand.stiffness.fill(0.5f);
  const MotorCommand m = toMotorCommand(hand);
  CHECK_EQ(m.position[2], 0.0);
  CHECK_EQ(m.stiffness[2], 0.0);
  CHECK_EQ(m.stiffness[3], 0.5);
  // Encoding a hand-built NaN writes 0, so the packet stays decodable.
  std::uint8_t buf[kMaxPacketSize];
  const std::size_t n = encodeSensorPacket(p, buf, sizeof buf);
  LolaSensorPacket d;
  CHECK(decodeSensorPacket(buf, n, d) == DecodeError::None);
  CHECK_EQ(d.position[3], 0.0f);
}

TEST_CASE(codec_and_conversion_allocate_nothing) {
  const LolaSensorPacket p = richSensor();
  const LolaActuatorPacket a = richActuator();
  std::uint8_t sbuf[kMaxPacketSize], abuf[kMaxPacketSize];
  LolaSensorPacket sp;
  LolaActuatorPacket ap;
  std::size_t total = 0;
  naowalk::AllocationCounter::reset();
  for (int i = 0; i < 100; ++i) {
    const std::size_t sn = encodeSensorPacket(p, sbuf, sizeof sbuf);
    const std::size_t an = encodeActuatorPacket(a, abuf, sizeof abuf, i % 2 == 0);
    total += scanMessage(sbuf, sn).length;
    total += decodeSensorPacket(sbuf, sn, sp) == DecodeError::None;
    total += decodeActuatorPacket(abuf, an, ap) == DecodeError::None;
    total += decodeSensorPacket(sbuf, sn - 1, sp) == DecodeError::Truncated;  // error path too
    const SensorFrame f = toSensorFrame(sp, 0.012 * i);
    MotorCommand c = toMotorCommand(ap);
    c.position[0] = f.position[0];
    toActuatorPacket(c, ap);
    toSensorPacket(f, sp);
  }
  const long allocations = naowalk::AllocationCounter::count();
  CHECK_EQ(allocations, 0);
  CHECK_EQ(total, 100u * (kSensorPacketSize + 3));
}

NAOWALK_TEST_MAIN()
