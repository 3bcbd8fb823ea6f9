// Shared helpers of the libFuzzer harnesses (test/fuzz/README.md).
//
// An invariant violation must be a crash libFuzzer can minimise and save, so FUZZ_REQUIRE prints the
// condition and aborts (no exceptions: a harness must not be able to swallow its own failure).
#pragma once

#include "lola_test_packets.hpp"
#include "naowalk/module/lola.hpp"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#define FUZZ_REQUIRE(cond)                                                                        \
  do {                                                                                            \
    if (!(cond)) {                                                                                \
      std::fprintf(stderr, "%s:%d: invariant violated: %s\n", __FILE__, __LINE__, #cond);         \
      std::abort();                                                                               \
    }                                                                                             \
  } while (0)

namespace naowalk::fuzz {

using test_support::poisoned;
using test_support::sameBits;
using test_support::Snapshot;

/// RobotConfig entries are NUL-terminated; what follows the NUL is not part of the value.
inline bool sameStrings(const std::array<std::array<char, 24>, 4>& a, const std::array<std::array<char, 24>, 4>& b) {
  for (std::size_t i = 0; i < 4; ++i)
    if (std::strncmp(a[i].data(), b[i].data(), 24) != 0) return false;
  return true;
}

inline bool samePacket(const module::LolaSensorPacket& a, const module::LolaSensorPacket& b) {
  return sameBits(a.accelerometer, b.accelerometer) && sameBits(a.angles, b.angles) &&
         sameBits(a.battery, b.battery) && sameBits(a.current, b.current) && sameBits(a.fsr, b.fsr) &&
         sameBits(a.gyroscope, b.gyroscope) && sameBits(a.position, b.position) && sameBits(a.sonar, b.sonar) &&
         sameBits(a.stiffness, b.stiffness) && sameBits(a.temperature, b.temperature) &&
         sameBits(a.touch, b.touch) && sameBits(a.status, b.status) && sameStrings(a.robot_config, b.robot_config);
}

/// Field by field, `present` excluded (the callers compare it where it is defined).
inline bool sameFields(const module::LolaActuatorPacket& a, const module::LolaActuatorPacket& b) {
  return sameBits(a.position, b.position) && sameBits(a.stiffness, b.stiffness) && sameBits(a.l_ear, b.l_ear) &&
         sameBits(a.r_ear, b.r_ear) && sameBits(a.l_eye, b.l_eye) && sameBits(a.r_eye, b.r_eye) &&
         sameBits(a.chest, b.chest) && sameBits(a.l_foot, b.l_foot) && sameBits(a.r_foot, b.r_foot) &&
         sameBits(a.skull, b.skull) && a.sonar == b.sonar;
}

}  // namespace naowalk::fuzz
