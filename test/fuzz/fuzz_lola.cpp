// libFuzzer harness: the LoLA wire codec on untrusted bytes (lola.hpp, msgpack.hpp).
//
// Every input goes through all four entry points a socket reaches — decodeSensorPacket,
// decodeActuatorPacket, scanMessage and the msgpack::Reader — and each checks its contract:
//   * decode fails  → the output object is bit-for-bit untouched, and describe() has a message;
//   * decode succeeds → the SI conversion is finite; encode → decode gives the same packet bit for bit,
//     and encoding that again gives the same bytes (the encoding is canonical); a packet that decodes is
//     exactly one complete MessagePack object (scanMessage frames all n bytes);
//   * scanMessage: length ≤ n and ≤ kMaxPacketSize; a framed object re-frames to the same length, every
//     strict prefix of it is "incomplete" (never an error: a split read must not kill a stream), and
//     Reader::skip agrees on where it ends;
//   * Reader: a typed read either advances the cursor or returns an error with the cursor unmoved.
#include "fuzz_common.hpp"

#include "naowalk/module/lola.hpp"
#include "naowalk/module/msgpack.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

using namespace naowalk;
using namespace naowalk::module;
using naowalk::fuzz::poisoned;
using naowalk::fuzz::Snapshot;

namespace {

bool finiteFrame(const SensorFrame& f) {
  bool ok = std::isfinite(f.time) && f.gyro.allFinite() && f.accelerometer.allFinite() && f.imu_angles.allFinite();
  for (double v : f.position) ok = ok && std::isfinite(v);
  for (double v : f.stiffness) ok = ok && std::isfinite(v);
  for (double v : f.fsr) ok = ok && std::isfinite(v);
  return ok;
}

bool finiteCommand(const MotorCommand& c) {
  for (std::size_t i = 0; i < kJointCount; ++i)
    if (!std::isfinite(c.position[i]) || !std::isfinite(c.stiffness[i])) return false;
  return true;
}

/// A valid actuator packet unlike the defaults (so "absent keys keep out's values" is visible).
LolaActuatorPacket sentinelActuator() {
  LolaActuatorPacket a;
  for (std::size_t i = 0; i < 25; ++i) {
    a.position[i] = 0.25f + 0.01f * static_cast<float>(i);
    a.stiffness[i] = 0.75f;
  }
  a.l_ear.fill(0.5f);
  a.r_eye.fill(0.125f);
  a.chest = {1.0f, 0.0f, 1.0f};
  a.skull.fill(0.375f);
  a.sonar = {false, true};
  a.present = 0x7ff;
  return a;
}

void checkSensor(const std::uint8_t* data, std::size_t n) {
  LolaSensorPacket out = poisoned<LolaSensorPacket>();
  const Snapshot<LolaSensorPacket> before(out);
  const DecodeError e = decodeSensorPacket(data, n, out);
  if (e != DecodeError::None) {
    FUZZ_REQUIRE(before.same(out));
    FUZZ_REQUIRE(describe(e) != nullptr && describe(e)[0] != '\0');
    return;
  }
  FUZZ_REQUIRE(finiteFrame(toSensorFrame(out, 0.0)));
  // A decodable packet is exactly one complete object.
  const FrameScan s = scanMessage(data, n);
  FUZZ_REQUIRE(s.error == DecodeError::None && s.length == n);

  std::uint8_t buf[kMaxPacketSize], buf2[kMaxPacketSize];
  const std::size_t m = encodeSensorPacket(out, buf, sizeof(buf));
  FUZZ_REQUIRE(m > 0);
  LolaSensorPacket again = poisoned<LolaSensorPacket>();
  FUZZ_REQUIRE(decodeSensorPacket(buf, m, again) == DecodeError::None);
  FUZZ_REQUIRE(fuzz::samePacket(out, again));
  const std::size_t m2 = encodeSensorPacket(again, buf2, sizeof(buf2));
  FUZZ_REQUIRE(m2 == m && std::memcmp(buf, buf2, m) == 0);
}

void checkActuator(const std::uint8_t* data, std::size_t n) {
  const LolaActuatorPacket sentinel = sentinelActuator();
  LolaActuatorPacket out = sentinel;
  const Snapshot<LolaActuatorPacket> before(out);
  const DecodeError e = decodeActuatorPacket(data, n, out);
  if (e != DecodeError::None) {
    FUZZ_REQUIRE(before.same(out));
    FUZZ_REQUIRE(describe(e) != nullptr && describe(e)[0] != '\0');
    return;
  }
  FUZZ_REQUIRE((out.present & ~static_cast<std::uint16_t>(kAllActuatorKeys)) == 0);
  FUZZ_REQUIRE(finiteCommand(toMotorCommand(out)));
  const FrameScan s = scanMessage(data, n);
  FUZZ_REQUIRE(s.error == DecodeError::None && s.length == n);

  // The keys that were present, re-encoded, decode to the same packet (absent keys keep the sentinel's).
  std::uint8_t buf[kMaxPacketSize], buf2[kMaxPacketSize];
  const std::size_t m = encodeActuatorKeys(out, buf, sizeof(buf), out.present);
  FUZZ_REQUIRE(m > 0);
  LolaActuatorPacket again = sentinel;
  FUZZ_REQUIRE(decodeActuatorPacket(buf, m, again) == DecodeError::None);
  FUZZ_REQUIRE(again.present == out.present);
  FUZZ_REQUIRE(fuzz::sameFields(out, again));
  const std::size_t m2 = encodeActuatorKeys(again, buf2, sizeof(buf2), again.present);
  FUZZ_REQUIRE(m2 == m && std::memcmp(buf, buf2, m) == 0);

  // The full packet (all 11 keys) round-trips too, whatever subset came in.
  const std::size_t full = encodeActuatorPacket(out, buf, sizeof(buf), true);
  FUZZ_REQUIRE(full == kActuatorPacketSize);
  LolaActuatorPacket all = sentinel;
  FUZZ_REQUIRE(decodeActuatorPacket(buf, full, all) == DecodeError::None);
  FUZZ_REQUIRE(all.present == kAllActuatorKeys);
  FUZZ_REQUIRE(fuzz::sameFields(out, all));
}

void checkScan(const std::uint8_t* data, std::size_t n) {
  const FrameScan s = scanMessage(data, n);
  FUZZ_REQUIRE(s.length <= n && s.length <= kMaxPacketSize);
  if (s.length == 0) {
    // Incomplete is only possible while the window is not full; otherwise it is Oversized.
    if (s.error == DecodeError::None) FUZZ_REQUIRE(n < kMaxPacketSize);
    return;
  }
  FUZZ_REQUIRE(s.error == DecodeError::None);
  const FrameScan again = scanMessage(data, s.length);
  FUZZ_REQUIRE(again.error == DecodeError::None && again.length == s.length);
  // Split reads: every strict prefix of a complete object asks for more bytes. Checking all of them is
  // quadratic; the last byte, the first byte and the middle are where framing bugs live.
  for (std::size_t k : {s.length - 1, s.length / 2, std::size_t{1}}) {
    if (k == 0 || k >= s.length) continue;
    const FrameScan p = scanMessage(data, k);
    FUZZ_REQUIRE(p.length == 0 && p.error == DecodeError::None);
  }
  msgpack::Reader r(data, s.length);
  FUZZ_REQUIRE(r.skip() == DecodeError::None);
  FUZZ_REQUIRE(r.position() == s.length);
}

/// Walk the input as a flat sequence of values with typed reads (containers: headers only).
void checkReader(const std::uint8_t* data, std::size_t n) {
  msgpack::Reader r(data, n);
  for (int step = 0; step < 256 && !r.atEnd(); ++step) {
    const std::size_t pos = r.position();
    DecodeError e = DecodeError::None;
    switch (r.peekType()) {
      case msgpack::Type::Nil: e = r.readNil(); break;
      case msgpack::Type::Bool: { bool b; e = r.readBool(b); break; }
      case msgpack::Type::Int: {
        std::int64_t i;
        e = r.readInt(i);
        if (e == DecodeError::None) {  // an integer is a number too, at the same length
          msgpack::Reader r2(data + pos, n - pos);
          double d;
          FUZZ_REQUIRE(r2.readNumber(d) == DecodeError::None && r2.position() == r.position() - pos);
        }
        break;
      }
      case msgpack::Type::Float: {
        double d;
        e = r.readFloat(d);
        if (e == DecodeError::None) {
          msgpack::Reader r2(data + pos, n - pos);
          double d2;
          const DecodeError e2 = r2.readNumber(d2);
          FUZZ_REQUIRE(std::isfinite(d) ? e2 == DecodeError::None : e2 == DecodeError::NonFinite);
        }
        break;
      }
      case msgpack::Type::Str: {
        const char* s = nullptr;
        std::uint32_t len = 0;
        e = r.readString(s, len);
        if (e == DecodeError::None) FUZZ_REQUIRE(s >= reinterpret_cast<const char*>(data) &&
                                                 s + len <= reinterpret_cast<const char*>(data) + n);
        break;
      }
      case msgpack::Type::Array: { std::uint32_t c; e = r.readArrayHeader(c); break; }
      case msgpack::Type::Map: { std::uint32_t c; e = r.readMapHeader(c); break; }
      case msgpack::Type::Bin:
      case msgpack::Type::Ext: e = r.skip(); break;
      case msgpack::Type::Invalid: {
        // 0xc1: every typed read refuses it without moving.
        std::int64_t i;
        FUZZ_REQUIRE(r.readInt(i) != DecodeError::None && r.position() == pos);
        return;
      }
    }
    if (e != DecodeError::None) {
      FUZZ_REQUIRE(r.position() == pos);
      return;
    }
    FUZZ_REQUIRE(r.position() > pos && r.position() <= n);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t n) {
  checkSensor(data, n);
  checkActuator(data, n);
  checkScan(data, n);
  checkReader(data, n);
  return 0;
}
