// naowalk::module — the LoLA wire protocol (NAO V6, NAOqi 2.8) and the ONE place where LoLA's
// conventions are converted to the library's SI `SensorFrame` / `MotorCommand` and back.
//
// Wire format (src/module/README.md): one MessagePack map per packet, string keys → arrays.
//
// Sensor packet (LoLA → client), 13 keys, encoded in the order observed on a real robot:
//   | key           | length | encoding we write            | content                                      |
//   |---------------|--------|------------------------------|----------------------------------------------|
//   | RobotConfig   | 4      | fixarray of fixstr           | BodyId (20 chars), BodyVersion (5), HeadId (20), HeadVersion (5) |
//   | Accelerometer | 3      | fixarray of float32          | x, y, z [m/s²], RAW sign: gravity direction (z ≈ −9.81 upright) |
//   | Angles        | 2      | fixarray of float32          | AngleX (roll), AngleY (pitch) [rad]          |
//   | Battery       | 4      | fixarray of float32          | Charge, Status, Current, Temperature         |
//   | Current       | 25     | array16 of float32           | joint currents [A], joint order              |
//   | FSR           | 8      | fixarray of float32          | L FL, FR, RL, RR, R FL, FR, RL, RR [kg]      |
//   | Gyroscope     | 3      | fixarray of float32          | x, y, z [rad/s]                              |
//   | Position      | 25     | array16 of float32           | joint angles [rad], joint order              |
//   | Sonar         | 2      | fixarray of float32          | left, right                                  |
//   | Stiffness     | 25     | array16 of float32           | 0..1, joint order                            |
//   | Temperature   | 25     | array16 of float32           | [°C], joint order                            |
//   | Touch         | 14     | fixarray of float32          | buttons / bumpers / touch, 0.0 or 1.0        |
//   | Status        | 25     | array16 of positive fixint   | 0 ok, 1 hot, 2 very hot, 3 critical          |
// With 20/5/20/5-character RobotConfig strings this is exactly kSensorPacketSize = 896 bytes, and
// every packet has the same byte layout (B-Human parses by offset, §5b "Layout constancy").
//
// Actuator packet (client → LoLA), up to 11 keys, encoded in B-Human's order:
//   Position 25, Stiffness 25 (array16 float32), REar 10, LEar 10 (fixarray), Chest 3,
//   LEye 24, REye 24 (array16), LFoot 3, RFoot 3, Skull 12 (fixarray float32), Sonar 2 (fixarray bool).
// All 11 keys: kActuatorPacketSize = 786 bytes; without Sonar: kActuatorPacketSizeNoSonar = 777.
//
// Decoding (both directions) is tolerant the way real peers need and strict where it matters:
//   * keys in any order; unknown keys are skipped (their values may be anything ≤ kMaxNestingDepth);
//   * numbers may be float32, float64 or any integer form; Status may be an integer or an integral
//     float in 0..255; actuator Sonar may be bool or a number (≠ 0 → true);
//   * every array must have exactly its LoLA length; NaN/inf, float64 beyond float range, duplicate
//     known keys, non-string keys, trailing bytes and packets > kMaxPacketSize are rejected;
//   * a sensor packet must carry all 13 keys; an actuator packet may carry any subset (the
//     simulator accepts what rUNSWift or B-Human send), `present` says which;
//   * all-or-nothing: the packet is decoded into a temporary and copied to `out` only on success.
//
// Conversions (toSensorFrame / toSensorPacket / toActuatorPacket / toMotorCommand):
//   | quantity      | LoLA                           | library (SensorFrame / MotorCommand)        |
//   |---------------|--------------------------------|---------------------------------------------|
//   | accelerometer | gravity direction, z ≈ −9.81   | proper acceleration, z ≈ +9.81: SI = −raw on all three axes (B-Human, HULKs; src/sim/model/README.md §4) |
//   | FSR           | kg, 8 values                   | N = kg × kGravity (9.81), same order (§3.3) |
//   | joints        | 25, LoLA order                 | the same 25, same order (Joint enum)        |
//   | HipYawPitch   | one entry, index 7             | index 7 = Joint::LHipYawPitch, the one shared motor; there is no RHipYawPitch anywhere |
//   | gyroscope     | rad/s about torso x, y, z      | unchanged (V6 z is right-handed, §4)        |
//   | Angles        | AngleX, AngleY [rad]           | imu_angles (roll, pitch), unchanged         |
// The V6 accelerometer-y and V5 gyro-z signs are unconfirmed on hardware (§4); if a robot shows
// otherwise, kAccelerometerSign / kGyroSign below are the only constants to change.
#pragma once

#include "naowalk/module/msgpack.hpp"
#include "naowalk/types.hpp"

#include <array>
#include <cstddef>
#include <cstdint>

namespace naowalk::module {

constexpr std::size_t kSensorPacketSize = 896;
constexpr std::size_t kActuatorPacketSize = 786;
constexpr std::size_t kActuatorPacketSizeNoSonar = 777;

/// Longest RobotConfig entry we store (each entry is NUL-terminated in a char[24]).
constexpr std::size_t kRobotConfigStringMax = 23;

/// Per-axis factor raw LoLA accelerometer → proper acceleration (src/sim/model/README.md §4).
constexpr std::array<double, 3> kAccelerometerSign{-1.0, -1.0, -1.0};
/// Per-axis factor raw LoLA gyroscope → torso-frame angular velocity (src/sim/model/README.md §4).
constexpr std::array<double, 3> kGyroSign{1.0, 1.0, 1.0};
/// FSR kg → N (src/sim/model/README.md §3.3: LoLA reports kilograms).
constexpr double kFsrNewtonPerKg = kGravity;

/// Raw sensor packet: LoLA values, units and order. Defaults are a plausible idle robot
/// (src/module/README.md "Stand-in checklist") standing upright, so a default packet encodes to 896 bytes.
struct LolaSensorPacket {
  std::array<float, 3> accelerometer{0.0f, 0.0f, -9.81f};  ///< m/s², raw sign (gravity direction)
  std::array<float, 2> angles{};                            ///< AngleX, AngleY [rad]
  std::array<float, 4> battery{1.0f, -32708.0f, 0.0f, 0.0f};  ///< Charge, Status, Current, Temperature
  std::array<float, 25> current{};                          ///< A
  std::array<float, 8> fsr{};                               ///< kg
  std::array<float, 3> gyroscope{};                         ///< rad/s
  std::array<float, 25> position{};                         ///< rad (hands 0..1)
  std::array<float, 2> sonar{0.2f, 0.2f};
  std::array<float, 25> stiffness{};
  std::array<float, 25> temperature{};                      ///< °C
  std::array<float, 14> touch{};
  std::array<std::uint8_t, 25> status{};
  /// BodyId, BodyVersion, HeadId, HeadVersion; NUL-terminated, ≤ kRobotConfigStringMax chars.
  std::array<std::array<char, 24>, 4> robot_config{{{"P0000073A03S83I00011"}, {"6.0.0"},
                                                    {"P0000074A05S93I00033"}, {"6.0.0"}}};
};

/// Bits of LolaActuatorPacket::present, one per actuator key.
enum ActuatorKey : std::uint16_t {
  kKeyPosition = 1u << 0,
  kKeyStiffness = 1u << 1,
  kKeyREar = 1u << 2,
  kKeyLEar = 1u << 3,
  kKeyChest = 1u << 4,
  kKeyLEye = 1u << 5,
  kKeyREye = 1u << 6,
  kKeyLFoot = 1u << 7,
  kKeyRFoot = 1u << 8,
  kKeySkull = 1u << 9,
  kKeySonar = 1u << 10,
  kAllActuatorKeys = (1u << 11) - 1u,
  kAllActuatorKeysNoSonar = kAllActuatorKeys & ~(1u << 10),
};

/// Raw actuator packet: LoLA values and order (LED orders as in src/module/README.md).
struct LolaActuatorPacket {
  std::array<float, 25> position{};   ///< rad (hands 0..1)
  std::array<float, 25> stiffness{};  ///< 0..1
  std::array<float, 10> l_ear{}, r_ear{};
  std::array<float, 24> l_eye{}, r_eye{};
  std::array<float, 3> chest{}, l_foot{}, r_foot{};
  std::array<float, 12> skull{};
  std::array<bool, 2> sonar{true, true};
  /// Which keys were present when decoded (ActuatorKey bits). Encoders ignore it.
  std::uint16_t present = kAllActuatorKeys;
};

/// Decode one complete sensor packet (exactly `n` bytes; frame a stream with scanMessage first).
/// On any error `out` is left untouched.
DecodeError decodeSensorPacket(const std::uint8_t* data, std::size_t n, LolaSensorPacket& out) noexcept;
/// Decode one complete actuator packet (any subset of the 11 keys, `present` set accordingly).
/// Keys absent from the packet keep the values `out` had (LoLA keeps the last LED state too).
/// On error `out` is untouched.
DecodeError decodeActuatorPacket(const std::uint8_t* data, std::size_t n,
                                 LolaActuatorPacket& out) noexcept;

/// Encode in the real key order with LoLA's encodings; returns the byte count (896 with
/// 20/5/20/5-char RobotConfig strings), or 0 if `cap` is too small (nothing useful written).
/// Non-finite values are written as 0 and RobotConfig strings are cut at kRobotConfigStringMax so
/// the output is always decodable.
std::size_t encodeSensorPacket(const LolaSensorPacket& p, std::uint8_t* buf, std::size_t cap) noexcept;
/// All 10 LED/joint keys, plus Sonar if `with_sonar` (786 / 777 bytes); 0 if `cap` is too small.
std::size_t encodeActuatorPacket(const LolaActuatorPacket& p, std::uint8_t* buf, std::size_t cap,
                                 bool with_sonar) noexcept;
/// Only the keys in `keys` (ActuatorKey bits), in the same order; 0 if `cap` is too small.
std::size_t encodeActuatorKeys(const LolaActuatorPacket& p, std::uint8_t* buf, std::size_t cap,
                               std::uint16_t keys) noexcept;

/// LoLA → SI (table above). Non-finite inputs (only possible in a hand-built packet; the decoder
/// rejects them) become 0, so the frame never carries NaN; a non-finite `time` becomes 0.
SensorFrame toSensorFrame(const LolaSensorPacket& p, double time) noexcept;
/// SI → LoLA, for our own device servers (simulator, replay). Writes accelerometer, angles, fsr,
/// gyroscope, position and stiffness; leaves the other fields (battery, touch, ...) as they are.
/// Values beyond float range saturate at ±FLT_MAX; NaN becomes 0.
void toSensorPacket(const SensorFrame& f, LolaSensorPacket& p) noexcept;
/// Command → packet: writes position and stiffness, sets their `present` bits, leaves the LEDs.
/// A joint whose commanded position is non-finite gets position 0 AND stiffness 0 (a free joint
/// rather than a jump); a non-finite stiffness becomes 0.
void toActuatorPacket(const MotorCommand& c, LolaActuatorPacket& p) noexcept;
/// Packet → command (for device servers): position and stiffness widened to double; non-finite
/// entries (hand-built packets only) follow the rule of toActuatorPacket.
MotorCommand toMotorCommand(const LolaActuatorPacket& p) noexcept;

}  // namespace naowalk::module
