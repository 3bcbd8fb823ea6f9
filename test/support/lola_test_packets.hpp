// naowalk tests — LoLA packets for the codec tests, the fuzz harnesses and the seed generator: rich
// packets, a hand-rolled sensor-map writer for key orders and number encodings LoLA itself never sends,
// bitwise comparison and "the decoder wrote nothing" snapshots. Header-only; no framework.
#pragma once

#include "naowalk/module/lola.hpp"
#include "naowalk/module/msgpack.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace naowalk::test_support {

/// Bitwise equality of two std::arrays: round trips must be exact, and -0.0 / 0.0 count as different.
template <class A>
bool sameBits(const A& a, const A& b) {
  return std::memcmp(a.data(), b.data(), sizeof(a)) == 0;
}

/// The raw bytes of an object, to prove that a failed decode wrote nothing at all (padding included).
template <class T>
struct Snapshot {
  unsigned char bytes[sizeof(T)];
  explicit Snapshot(const T& t) { std::memcpy(bytes, &t, sizeof(T)); }
  bool same(const T& t) const { return std::memcmp(bytes, &t, sizeof(T)) == 0; }
};

/// An object whose every byte is 0x5a: any write by a decoder that should not write shows.
template <class T>
T poisoned() {
  T t;
  std::memset(static_cast<void*>(&t), 0x5a, sizeof(T));
  return t;
}

/// A sensor packet in which every field differs from the defaults and from each other.
inline module::LolaSensorPacket richSensor() {
  module::LolaSensorPacket p;
  p.accelerometer = {0.5f, -0.25f, -9.81f};
  p.angles = {0.05f, -0.1f};
  p.battery = {0.99f, -32552.0f, 0.016f, 3.6f};
  for (std::size_t i = 0; i < 25; ++i) {
    const float f = static_cast<float>(i);
    p.current[i] = 0.01f * f + 0.001f;
    p.position[i] = 0.1f * f - 1.2f;
    p.stiffness[i] = f / 25.0f;
    p.temperature[i] = 30.0f + f;  // integral: exercised as integers by Num::Int
    p.status[i] = static_cast<std::uint8_t>(i % 4);
  }
  for (std::size_t i = 0; i < 8; ++i) p.fsr[i] = 0.1f * static_cast<float>(i + 1) + 0.03f;
  p.gyroscope = {0.01f, -0.02f, 0.03f};
  p.sonar = {0.2f, 0.3f};
  for (std::size_t i = 0; i < 14; ++i) p.touch[i] = static_cast<float>(i % 2);
  std::snprintf(p.robot_config[3].data(), 24, "6.0.1");
  return p;
}

// ---- a hand-rolled sensor map writer, for orders and encodings LoLA itself never sends ----

/// How numbers are written. Int: integer form where the value is integral, else float64.
enum class Num { F32, F64, Int };
/// The sensor keys in LoLA's order; sensorValue's `k` indexes this.
inline const char* const kSensorKeys[13] = {"RobotConfig", "Accelerometer", "Angles",   "Battery", "Current",
                                            "FSR",         "Gyroscope",     "Position", "Sonar",   "Stiffness",
                                            "Temperature", "Touch",         "Status"};

template <std::size_t N>
void nums(module::msgpack::Writer& w, const std::array<float, N>& a, Num mode) {
  w.arrayHeader(N);
  for (float v : a) {
    if (mode == Num::F32) {
      w.float32(v);
    } else if (mode == Num::Int && v == std::floor(v) && std::fabs(v) < 1e9f) {
      w.integer(static_cast<std::int64_t>(v));
    } else {
      w.float64(static_cast<double>(v));
    }
  }
}

/// Key kSensorKeys[k] and its value from `p`.
inline void sensorValue(module::msgpack::Writer& w, const module::LolaSensorPacket& p, int k, Num mode) {
  w.string(kSensorKeys[k]);
  switch (k) {
    case 0:
      w.arrayHeader(4);
      for (const auto& s : p.robot_config) w.string(s.data());
      break;
    case 1: nums(w, p.accelerometer, mode); break;
    case 2: nums(w, p.angles, mode); break;
    case 3: nums(w, p.battery, mode); break;
    case 4: nums(w, p.current, mode); break;
    case 5: nums(w, p.fsr, mode); break;
    case 6: nums(w, p.gyroscope, mode); break;
    case 7: nums(w, p.position, mode); break;
    case 8: nums(w, p.sonar, mode); break;
    case 9: nums(w, p.stiffness, mode); break;
    case 10: nums(w, p.temperature, mode); break;
    case 11: nums(w, p.touch, mode); break;
    default:
      w.arrayHeader(25);
      for (std::uint8_t v : p.status) {
        if (mode == Num::F32) w.float32(v);  // naolola parses Status as float: accept integral floats
        else if (mode == Num::F64) w.float64(v);
        else w.integer(v);
      }
      break;
  }
}

}  // namespace naowalk::test_support
