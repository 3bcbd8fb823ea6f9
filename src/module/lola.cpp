// naowalk::module — LoLA packets: decode, encode, and the LoLA ⇄ SI conversion (see lola.hpp).
#include "naowalk/module/lola.hpp"

#include <cfloat>
#include <cmath>
#include <cstring>

namespace naowalk::module {
namespace {

using msgpack::Reader;
using msgpack::Type;
using msgpack::Writer;

struct KeyName {
  const char* name;
  std::uint32_t len;
};

template <std::size_t N>
constexpr KeyName key(const char (&s)[N]) {
  return {s, static_cast<std::uint32_t>(N - 1)};
}

// Sensor keys in the order a real robot sends them (src/module/README.md); the index is the `seen` bit.
enum SensorKeyIndex : unsigned {
  kSRobotConfig, kSAccelerometer, kSAngles, kSBattery, kSCurrent, kSFsr, kSGyroscope,
  kSPosition, kSSonar, kSStiffness, kSTemperature, kSTouch, kSStatus, kSensorKeyCount
};
constexpr KeyName kSensorKeys[kSensorKeyCount] = {
    key("RobotConfig"), key("Accelerometer"), key("Angles"),   key("Battery"), key("Current"),
    key("FSR"),         key("Gyroscope"),     key("Position"), key("Sonar"),   key("Stiffness"),
    key("Temperature"), key("Touch"),         key("Status")};

// Actuator keys in B-Human's order; bit i of `present` is entry i (matches ActuatorKey).
constexpr unsigned kActuatorKeyCount = 11;
constexpr KeyName kActuatorKeys[kActuatorKeyCount] = {
    key("Position"), key("Stiffness"), key("REar"),  key("LEar"),  key("Chest"), key("LEye"),
    key("REye"),     key("LFoot"),     key("RFoot"), key("Skull"), key("Sonar")};

template <std::size_t N>
int findKey(const KeyName (&table)[N], const char* s, std::uint32_t len) noexcept {
  for (std::size_t i = 0; i < N; ++i)
    if (table[i].len == len && std::memcmp(table[i].name, s, len) == 0) return static_cast<int>(i);
  return -1;
}

// A float field: exactly `expected` numbers, finite, representable as float.
template <std::size_t N>
DecodeError readFloats(Reader& r, std::array<float, N>& dst) noexcept {
  std::uint32_t count = 0;
  DecodeError e = r.readArrayHeader(count);
  if (e != DecodeError::None) return e;
  if (count != N) return DecodeError::WrongLength;
  for (std::size_t i = 0; i < N; ++i) {
    double d = 0.0;
    e = r.readNumber(d);
    if (e != DecodeError::None) return e;
    // A float64 beyond float range would be UB to convert (and is no LoLA value).
    if (d > static_cast<double>(FLT_MAX) || d < -static_cast<double>(FLT_MAX))
      return DecodeError::OutOfRange;
    dst[i] = static_cast<float>(d);
  }
  return DecodeError::None;
}

// Status: positive fixint on the wire; any integer form or an integral float in 0..255 accepted.
DecodeError readStatus(Reader& r, std::array<std::uint8_t, 25>& dst) noexcept {
  std::uint32_t count = 0;
  DecodeError e = r.readArrayHeader(count);
  if (e != DecodeError::None) return e;
  if (count != dst.size()) return DecodeError::WrongLength;
  for (auto& v : dst) {
    double d = 0.0;
    e = r.readNumber(d);
    if (e != DecodeError::None) return e;
    if (!(d >= 0.0 && d <= 255.0) || d != std::floor(d)) return DecodeError::OutOfRange;
    v = static_cast<std::uint8_t>(d);
  }
  return DecodeError::None;
}

DecodeError readRobotConfig(Reader& r, std::array<std::array<char, 24>, 4>& dst) noexcept {
  std::uint32_t count = 0;
  DecodeError e = r.readArrayHeader(count);
  if (e != DecodeError::None) return e;
  if (count != dst.size()) return DecodeError::WrongLength;
  for (auto& entry : dst) {
    const char* s = nullptr;
    std::uint32_t len = 0;
    e = r.readString(s, len);
    if (e != DecodeError::None) return e;
    if (len > kRobotConfigStringMax) return DecodeError::StringTooLong;
    entry.fill('\0');
    if (len > 0) std::memcpy(entry.data(), s, len);
  }
  return DecodeError::None;
}

DecodeError readSonarEnable(Reader& r, std::array<bool, 2>& dst) noexcept {
  std::uint32_t count = 0;
  DecodeError e = r.readArrayHeader(count);
  if (e != DecodeError::None) return e;
  if (count != dst.size()) return DecodeError::WrongLength;
  for (auto& v : dst) {
    if (r.peekType() == Type::Bool) {
      e = r.readBool(v);
    } else {
      double d = 0.0;
      e = r.readNumber(d);
      v = d != 0.0;
    }
    if (e != DecodeError::None) return e;
  }
  return DecodeError::None;
}

// The map header and one key of a packet. Keys must be strings.
DecodeError readTopMap(const std::uint8_t* data, std::size_t n, Reader& r, std::uint32_t& count) noexcept {
  if (n > kMaxPacketSize) return DecodeError::Oversized;
  if (!data || n == 0) return DecodeError::Truncated;
  const DecodeError e = r.readMapHeader(count);
  return e == DecodeError::WrongType ? DecodeError::NotAMap : e;
}

DecodeError readKey(Reader& r, const char*& s, std::uint32_t& len) noexcept {
  return r.readString(s, len);  // a non-string key is WrongType
}

float finiteOrZero(float v) noexcept { return std::isfinite(v) ? v : 0.0f; }

// double → float without UB: NaN → 0, beyond range → ±FLT_MAX.
float toFloat(double v) noexcept {
  if (std::isnan(v)) return 0.0f;
  if (v > static_cast<double>(FLT_MAX)) return FLT_MAX;
  if (v < -static_cast<double>(FLT_MAX)) return -FLT_MAX;
  return static_cast<float>(v);
}

double finiteOrZero(double v) noexcept { return std::isfinite(v) ? v : 0.0; }

template <std::size_t N>
void writeFloats(Writer& w, const KeyName& k, const std::array<float, N>& a) noexcept {
  w.string(k.name, k.len);
  w.arrayHeader(static_cast<std::uint32_t>(N));
  for (float v : a) w.float32(finiteOrZero(v));
}

}  // namespace

// ---------------------------------------------------------------------------------------------
DecodeError decodeSensorPacket(const std::uint8_t* data, std::size_t n, LolaSensorPacket& out) noexcept {
  Reader r(data, n);
  std::uint32_t count = 0;
  DecodeError e = readTopMap(data, n, r, count);
  if (e != DecodeError::None) return e;

  LolaSensorPacket tmp;  // all-or-nothing: `out` is written only after full success
  unsigned seen = 0;
  for (std::uint32_t i = 0; i < count; ++i) {
    const char* s = nullptr;
    std::uint32_t len = 0;
    e = readKey(r, s, len);
    if (e != DecodeError::None) return e;
    const int k = findKey(kSensorKeys, s, len);
    if (k < 0) {
      e = r.skip(kMaxNestingDepth - 1);  // unknown key: any value, below the top-level map
      if (e != DecodeError::None) return e;
      continue;
    }
    const unsigned bit = 1u << k;
    if (seen & bit) return DecodeError::DuplicateKey;
    seen |= bit;
    switch (static_cast<SensorKeyIndex>(k)) {
      case kSRobotConfig: e = readRobotConfig(r, tmp.robot_config); break;
      case kSAccelerometer: e = readFloats(r, tmp.accelerometer); break;
      case kSAngles: e = readFloats(r, tmp.angles); break;
      case kSBattery: e = readFloats(r, tmp.battery); break;
      case kSCurrent: e = readFloats(r, tmp.current); break;
      case kSFsr: e = readFloats(r, tmp.fsr); break;
      case kSGyroscope: e = readFloats(r, tmp.gyroscope); break;
      case kSPosition: e = readFloats(r, tmp.position); break;
      case kSSonar: e = readFloats(r, tmp.sonar); break;
      case kSStiffness: e = readFloats(r, tmp.stiffness); break;
      case kSTemperature: e = readFloats(r, tmp.temperature); break;
      case kSTouch: e = readFloats(r, tmp.touch); break;
      case kSStatus: e = readStatus(r, tmp.status); break;
      case kSensorKeyCount: break;
    }
    if (e != DecodeError::None) return e;
  }
  if (!r.atEnd()) return DecodeError::TrailingBytes;
  if (seen != (1u << kSensorKeyCount) - 1u) return DecodeError::MissingKey;
  out = tmp;
  return DecodeError::None;
}

DecodeError decodeActuatorPacket(const std::uint8_t* data, std::size_t n,
                                 LolaActuatorPacket& out) noexcept {
  Reader r(data, n);
  std::uint32_t count = 0;
  DecodeError e = readTopMap(data, n, r, count);
  if (e != DecodeError::None) return e;

  LolaActuatorPacket tmp = out;  // absent keys keep the caller's previous values
  std::uint16_t seen = 0;
  for (std::uint32_t i = 0; i < count; ++i) {
    const char* s = nullptr;
    std::uint32_t len = 0;
    e = readKey(r, s, len);
    if (e != DecodeError::None) return e;
    const int k = findKey(kActuatorKeys, s, len);
    if (k < 0) {
      e = r.skip(kMaxNestingDepth - 1);
      if (e != DecodeError::None) return e;
      continue;
    }
    const auto bit = static_cast<std::uint16_t>(1u << k);
    if (seen & bit) return DecodeError::DuplicateKey;
    seen = static_cast<std::uint16_t>(seen | bit);
    switch (k) {
      case 0: e = readFloats(r, tmp.position); break;
      case 1: e = readFloats(r, tmp.stiffness); break;
      case 2: e = readFloats(r, tmp.r_ear); break;
      case 3: e = readFloats(r, tmp.l_ear); break;
      case 4: e = readFloats(r, tmp.chest); break;
      case 5: e = readFloats(r, tmp.l_eye); break;
      case 6: e = readFloats(r, tmp.r_eye); break;
      case 7: e = readFloats(r, tmp.l_foot); break;
      case 8: e = readFloats(r, tmp.r_foot); break;
      case 9: e = readFloats(r, tmp.skull); break;
      default: e = readSonarEnable(r, tmp.sonar); break;
    }
    if (e != DecodeError::None) return e;
  }
  if (!r.atEnd()) return DecodeError::TrailingBytes;
  tmp.present = seen;
  out = tmp;
  return DecodeError::None;
}

// ---------------------------------------------------------------------------------------------
std::size_t encodeSensorPacket(const LolaSensorPacket& p, std::uint8_t* buf, std::size_t cap) noexcept {
  Writer w(buf, cap);
  w.mapHeader(kSensorKeyCount);
  w.string(kSensorKeys[kSRobotConfig].name, kSensorKeys[kSRobotConfig].len);
  w.arrayHeader(static_cast<std::uint32_t>(p.robot_config.size()));
  for (const auto& entry : p.robot_config) {
    std::uint32_t len = 0;
    while (len < kRobotConfigStringMax && entry[len] != '\0') ++len;
    w.string(entry.data(), len);
  }
  writeFloats(w, kSensorKeys[kSAccelerometer], p.accelerometer);
  writeFloats(w, kSensorKeys[kSAngles], p.angles);
  writeFloats(w, kSensorKeys[kSBattery], p.battery);
  writeFloats(w, kSensorKeys[kSCurrent], p.current);
  writeFloats(w, kSensorKeys[kSFsr], p.fsr);
  writeFloats(w, kSensorKeys[kSGyroscope], p.gyroscope);
  writeFloats(w, kSensorKeys[kSPosition], p.position);
  writeFloats(w, kSensorKeys[kSSonar], p.sonar);
  writeFloats(w, kSensorKeys[kSStiffness], p.stiffness);
  writeFloats(w, kSensorKeys[kSTemperature], p.temperature);
  writeFloats(w, kSensorKeys[kSTouch], p.touch);
  w.string(kSensorKeys[kSStatus].name, kSensorKeys[kSStatus].len);
  w.arrayHeader(static_cast<std::uint32_t>(p.status.size()));
  for (std::uint8_t v : p.status) w.uinteger(v);  // 0..127 → positive fixint, as LoLA
  return w.ok() ? w.size() : 0;
}

std::size_t encodeActuatorKeys(const LolaActuatorPacket& p, std::uint8_t* buf, std::size_t cap,
                               std::uint16_t keys) noexcept {
  keys = static_cast<std::uint16_t>(keys & kAllActuatorKeys);
  std::uint32_t count = 0;
  for (unsigned i = 0; i < kActuatorKeyCount; ++i) count += (keys >> i) & 1u;
  Writer w(buf, cap);
  w.mapHeader(count);
  const auto want = [keys](unsigned i) { return ((keys >> i) & 1u) != 0; };
  if (want(0)) writeFloats(w, kActuatorKeys[0], p.position);
  if (want(1)) writeFloats(w, kActuatorKeys[1], p.stiffness);
  if (want(2)) writeFloats(w, kActuatorKeys[2], p.r_ear);
  if (want(3)) writeFloats(w, kActuatorKeys[3], p.l_ear);
  if (want(4)) writeFloats(w, kActuatorKeys[4], p.chest);
  if (want(5)) writeFloats(w, kActuatorKeys[5], p.l_eye);
  if (want(6)) writeFloats(w, kActuatorKeys[6], p.r_eye);
  if (want(7)) writeFloats(w, kActuatorKeys[7], p.l_foot);
  if (want(8)) writeFloats(w, kActuatorKeys[8], p.r_foot);
  if (want(9)) writeFloats(w, kActuatorKeys[9], p.skull);
  if (want(10)) {
    w.string(kActuatorKeys[10].name, kActuatorKeys[10].len);
    w.arrayHeader(2);
    w.boolean(p.sonar[0]);
    w.boolean(p.sonar[1]);
  }
  return w.ok() ? w.size() : 0;
}

std::size_t encodeActuatorPacket(const LolaActuatorPacket& p, std::uint8_t* buf, std::size_t cap,
                                 bool with_sonar) noexcept {
  return encodeActuatorKeys(p, buf, cap, with_sonar ? kAllActuatorKeys : kAllActuatorKeysNoSonar);
}

// ---------------------------------------------------------------------------------------------
SensorFrame toSensorFrame(const LolaSensorPacket& p, double time) noexcept {
  SensorFrame f;
  f.time = finiteOrZero(time);
  // Joint order is identical (Joint enum = LoLA order); index 7 is the one HipYawPitch motor.
  for (std::size_t i = 0; i < kJointCount; ++i) {
    f.position[i] = finiteOrZero(static_cast<double>(p.position[i]));
    f.stiffness[i] = finiteOrZero(static_cast<double>(p.stiffness[i]));
  }
  for (int a = 0; a < 3; ++a) {
    // Raw LoLA reports the gravity direction; the library wants proper acceleration (§4).
    f.accelerometer[a] = kAccelerometerSign[a] * finiteOrZero(static_cast<double>(p.accelerometer[a]));
    f.gyro[a] = kGyroSign[a] * finiteOrZero(static_cast<double>(p.gyroscope[a]));
  }
  f.imu_angles = {finiteOrZero(static_cast<double>(p.angles[0])),
                  finiteOrZero(static_cast<double>(p.angles[1]))};
  for (std::size_t i = 0; i < f.fsr.size(); ++i)  // kg → N (§3.3)
    f.fsr[i] = kFsrNewtonPerKg * finiteOrZero(static_cast<double>(p.fsr[i]));
  return f;
}

void toSensorPacket(const SensorFrame& f, LolaSensorPacket& p) noexcept {
  for (std::size_t i = 0; i < kJointCount; ++i) {
    p.position[i] = toFloat(f.position[i]);
    p.stiffness[i] = toFloat(f.stiffness[i]);
  }
  for (int a = 0; a < 3; ++a) {
    p.accelerometer[a] = toFloat(f.accelerometer[a] / kAccelerometerSign[a]);
    p.gyroscope[a] = toFloat(f.gyro[a] / kGyroSign[a]);
  }
  p.angles = {toFloat(f.imu_angles[0]), toFloat(f.imu_angles[1])};
  for (std::size_t i = 0; i < p.fsr.size(); ++i) p.fsr[i] = toFloat(f.fsr[i] / kFsrNewtonPerKg);
}

void toActuatorPacket(const MotorCommand& c, LolaActuatorPacket& p) noexcept {
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const bool position_ok = std::isfinite(c.position[i]);
    p.position[i] = position_ok ? toFloat(c.position[i]) : 0.0f;
    p.stiffness[i] = position_ok && std::isfinite(c.stiffness[i]) ? toFloat(c.stiffness[i]) : 0.0f;
  }
  p.present = static_cast<std::uint16_t>(p.present | kKeyPosition | kKeyStiffness);
}

MotorCommand toMotorCommand(const LolaActuatorPacket& p) noexcept {
  MotorCommand c;
  for (std::size_t i = 0; i < kJointCount; ++i) {
    const bool position_ok = std::isfinite(p.position[i]);
    c.position[i] = position_ok ? static_cast<double>(p.position[i]) : 0.0;
    c.stiffness[i] =
        position_ok && std::isfinite(p.stiffness[i]) ? static_cast<double>(p.stiffness[i]) : 0.0;
  }
  return c;
}

}  // namespace naowalk::module
