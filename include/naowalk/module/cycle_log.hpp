// naowalk::module — the cycle log: one record per control cycle (raw sensor packet bytes, the
// decoded SensorFrame, the MotorCommand sent, and the engine's telemetry as an opaque blob), in a
// documented, versioned binary format that naowalk-replay and offline tools read back bit-exact.
//
// Why binary with per-record length + CRC: a log is usually cut short (robot falls, power goes, the
// process is killed); the reader must still return every complete record and say precisely where
// and why it stopped. Doubles are stored as their IEEE-754 bit patterns, so a replay sees exactly
// the numbers the engine saw.
//
// Threading: nothing here runs in the cycle path. The module fills a `CycleLogRecord` in a slot of
// a preallocated `SpscRing` (lock-free, no allocation) and a writer thread drains the ring into a
// `CycleLogWriter`.
//
// ---- Format, version 1 (all integers little-endian; f64 = IEEE-754 binary64 bits, little-endian) --
// File header
//   | offset | size | field                                                                  |
//   |--------|------|------------------------------------------------------------------------|
//   | 0      | 8    | magic "NAOWLOG\0" (4E 41 4F 57 4C 4F 47 00)                            |
//   | 8      | 4    | u32 format version = 1                                                 |
//   | 12     | 4    | u32 L = header payload length (≤ kMaxLogHeaderPayload)                 |
//   | 16     | L    | header payload: f64 cycle_period [s]; u64 start_unix_ns;               |
//   |        |      | u32 telemetry_version; u32 telemetry_size; u32 M; M bytes metadata text |
//   | 16+L   | 4    | u32 CRC-32 (IEEE 802.3, as zlib) of the L payload bytes                |
// Records, back to back until end of file
//   | offset | size | field                                                                  |
//   |--------|------|------------------------------------------------------------------------|
//   | 0      | 4    | u32 record marker 0x4352574E ("NWRC" in file byte order)               |
//   | 4      | 4    | u32 P = payload length (kMinRecordPayload ≤ P ≤ kMaxRecordPayload)     |
//   | 8      | P    | payload:                                                               |
//   |        |      |   u64 cycle; f64 receive_time [s]; u32 flags                           |
//   |        |      |   u16 S; S bytes raw sensor packet (S ≤ kMaxPacketSize)                |
//   |        |      |   SensorFrame, 67 × f64: time, position[25], stiffness[25], gyro x y z, |
//   |        |      |     accelerometer x y z, imu_angles roll pitch, fsr[8]                 |
//   |        |      |   MotorCommand, 50 × f64: position[25], stiffness[25]                  |
//   |        |      |   u32 T; T bytes telemetry (T ≤ kMaxTelemetryBytes)                    |
//   | 8+P    | 4    | u32 CRC-32 of the P payload bytes                                      |
// Compatibility: a reader ignores bytes it does not know at the end of a length-delimited block
// (header payload, record payload), so fields may be appended without a version bump; any other
// change bumps the version, and a reader refuses versions it does not know.
#pragma once

#include "naowalk/module/msgpack.hpp"  // kMaxPacketSize
#include "naowalk/types.hpp"

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <type_traits>
#include <vector>

namespace naowalk::module {

constexpr std::uint32_t kCycleLogVersion = 1;
/// Telemetry blob bound per record (the engine's telemetry struct must fit; raise if it grows).
constexpr std::size_t kMaxTelemetryBytes = 8192;
/// Metadata text bound (parameters, versions, robot name...).
constexpr std::size_t kMaxLogMetadataBytes = 1u << 20;
constexpr std::size_t kMaxLogHeaderPayload = 28 + kMaxLogMetadataBytes;
constexpr std::size_t kSensorFrameDoubles = 67;
constexpr std::size_t kMotorCommandDoubles = 50;
constexpr std::size_t kMinRecordPayload = 8 + 8 + 4 + 2 + 8 * (kSensorFrameDoubles + kMotorCommandDoubles) + 4;
constexpr std::size_t kMaxRecordPayload = kMinRecordPayload + kMaxPacketSize + kMaxTelemetryBytes;
constexpr std::uint32_t kCycleLogRecordMarker = 0x4352574Eu;

/// CRC-32 (IEEE, reflected 0xEDB88320, as zlib's crc32): crc32("123456789") = 0xCBF43926.
/// Pass the previous result as `crc` to continue over several buffers.
std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc = 0) noexcept;

/// The log's header: what a reader needs to interpret the records.
struct CycleLogHeader {
  double cycle_period = 0.012;          ///< s, the device cycle (12 ms LoLA, 10 ms DCM)
  std::uint64_t start_unix_ns = 0;      ///< wall-clock start of the log, ns since 1970
  std::uint32_t telemetry_version = 0;  ///< layout version of the engine's telemetry struct
  std::uint32_t telemetry_size = 0;     ///< its size in bytes (0 = varies / none)
  std::string metadata;                 ///< free text, e.g. "key=value\n" lines (≤ kMaxLogMetadataBytes)
};

/// One cycle. Fixed-size storage (no allocation), so records can live in an SpscRing.
struct CycleLogRecord {
  std::uint64_t cycle = 0;     ///< cycle counter of the module
  double receive_time = 0.0;   ///< s, module monotonic clock when the sensor packet was complete
  std::uint32_t flags = 0;     ///< module-defined bits (e.g. safe hold sent), opaque here
  std::uint16_t sensor_bytes_size = 0;
  std::array<std::uint8_t, kMaxPacketSize> sensor_bytes{};  ///< the raw packet as received
  SensorFrame frame;           ///< as decoded and converted
  MotorCommand command;        ///< as sent
  std::uint32_t telemetry_size = 0;
  std::array<std::uint8_t, kMaxTelemetryBytes> telemetry{};  ///< opaque engine telemetry

  /// Copy the raw packet in; false (and size 0) if n > kMaxPacketSize or data is null with n > 0.
  bool setSensorBytes(const std::uint8_t* data, std::size_t n) noexcept;
  /// Copy the telemetry blob in; false (and size 0) if n > kMaxTelemetryBytes.
  bool setTelemetry(const void* data, std::size_t n) noexcept;
};

/// Serialized size of a record (marker + length + payload + CRC).
std::size_t serializedRecordSize(const CycleLogRecord& r) noexcept;
/// Serialize one record (marker … CRC) into `buf`; returns the byte count, 0 if `cap` is too small
/// or the record's sizes exceed their bounds. Allocation-free.
std::size_t serializeRecord(const CycleLogRecord& r, std::uint8_t* buf, std::size_t cap) noexcept;

/// Writes a log to a binary std::ostream (e.g. std::ofstream opened with std::ios::binary).
class CycleLogWriter {
 public:
  /// Writes the file header. Throws std::invalid_argument if header.metadata exceeds
  /// kMaxLogMetadataBytes or cycle_period is not finite and > 0, std::runtime_error if the
  /// stream fails.
  CycleLogWriter(std::ostream& out, const CycleLogHeader& header);
  /// Append one record; false if the record is invalid (sizes beyond bounds) or the stream failed.
  bool write(const CycleLogRecord& r);
  void flush();
  std::uint64_t recordsWritten() const noexcept { return written_; }

 private:
  std::ostream& out_;
  std::vector<std::uint8_t> buf_;  // one record, allocated once
  std::uint64_t written_ = 0;
};

/// What CycleLogReader::next found.
enum class LogReadStatus : std::uint8_t {
  Record,       ///< a complete, checksum-verified record was read into `out`
  End,          ///< clean end of file, after the last complete record
  Truncated,    ///< the file ends inside a record (typical of an interrupted log); stop here
  BadChecksum,  ///< a record's CRC does not match; it was skipped, the next call continues
  BadRecord,    ///< a marker or length is not plausible: framing is lost; stop here
};
const char* describe(LogReadStatus s) noexcept;

/// Reads a log written by CycleLogWriter.
class CycleLogReader {
 public:
  /// Reads and checks the file header; throws std::runtime_error naming the problem (bad magic,
  /// unsupported version, truncated header, header checksum mismatch, implausible sizes).
  explicit CycleLogReader(std::istream& in);

  const CycleLogHeader& header() const noexcept { return header_; }
  std::uint32_t version() const noexcept { return version_; }

  /// Read the next record into `out` (written only when the result is Record). After Truncated
  /// or BadRecord every further call returns the same status.
  LogReadStatus next(CycleLogRecord& out);

  std::uint64_t recordsRead() const noexcept { return read_; }
  /// Byte offset in the file of the record last attempted (where a problem was found).
  std::uint64_t offset() const noexcept { return record_offset_; }

 private:
  std::istream& in_;
  CycleLogHeader header_;
  std::uint32_t version_ = 0;
  std::vector<std::uint8_t> buf_;  // one payload, allocated once
  std::uint64_t read_ = 0;
  std::uint64_t pos_ = 0;
  std::uint64_t record_offset_ = 0;
  LogReadStatus sticky_ = LogReadStatus::Record;  // Truncated/BadRecord/End once reached
};

/// Single-producer / single-consumer lock-free ring of N slots (N a power of two). One thread
/// pushes (the cycle thread), one thread pops (the log writer). No allocation, no locks: push and
/// pop are wait-free. T lives in the ring; fill it in place to avoid copying large records:
///   if (T* slot = ring.beginPush()) { fill(*slot); ring.commitPush(); } else ++dropped;
///   while (const T* r = ring.front()) { write(*r); ring.pop(); }
/// The ring is large for big T: allocate it once (std::make_unique) before the cycle starts.
template <class T, std::size_t N>
class SpscRing {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "SpscRing: N must be a power of two >= 2");
  static_assert(std::atomic<std::size_t>::is_always_lock_free, "SpscRing needs lock-free atomics");

 public:
  static constexpr std::size_t capacity() noexcept { return N; }

  // ---- producer thread ----
  /// The next free slot, or nullptr if the ring is full. Call commitPush() after filling it.
  T* beginPush() noexcept {
    const std::size_t h = head_.load(std::memory_order_relaxed);
    if (h - tail_.load(std::memory_order_acquire) >= N) return nullptr;
    return &slots_[h & (N - 1)];
  }
  /// Publish the slot returned by beginPush() (must have returned non-null).
  void commitPush() noexcept { head_.store(head_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }
  /// Copy `v` in; false if full.
  bool tryPush(const T& v) noexcept(std::is_nothrow_copy_assignable_v<T>) {
    T* slot = beginPush();
    if (!slot) return false;
    *slot = v;
    commitPush();
    return true;
  }

  // ---- consumer thread ----
  /// The oldest element, or nullptr if the ring is empty. Call pop() when done with it.
  const T* front() noexcept {
    const std::size_t t = tail_.load(std::memory_order_relaxed);
    if (head_.load(std::memory_order_acquire) == t) return nullptr;
    return &slots_[t & (N - 1)];
  }
  /// Release the element returned by front() (must have returned non-null).
  void pop() noexcept { tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }
  /// Copy the oldest element out; false if empty.
  bool tryPop(T& out) noexcept(std::is_nothrow_copy_assignable_v<T>) {
    const T* r = front();
    if (!r) return false;
    out = *r;
    pop();
    return true;
  }

  /// Number of elements (exact from either thread for its own view; approximate otherwise).
  std::size_t size() const noexcept {
    // tail first: the head read afterwards is never behind it, so the difference cannot wrap.
    const std::size_t t = tail_.load(std::memory_order_acquire);
    return head_.load(std::memory_order_acquire) - t;
  }
  bool empty() const noexcept { return size() == 0; }

 private:
  alignas(64) std::atomic<std::size_t> head_{0};  // next slot to write; written by the producer only
  alignas(64) std::atomic<std::size_t> tail_{0};  // next slot to read; written by the consumer only
  alignas(64) std::array<T, N> slots_{};
};

}  // namespace naowalk::module
