// naowalk::module — cycle log writer and reader (format documented in cycle_log.hpp).
#include "naowalk/module/cycle_log.hpp"

#include <cmath>
#include <cstring>
#include <istream>
#include <ostream>
#include <stdexcept>

namespace naowalk::module {
namespace {

constexpr std::uint8_t kMagic[8] = {'N', 'A', 'O', 'W', 'L', 'O', 'G', '\0'};

constexpr std::array<std::uint32_t, 256> makeCrcTable() {
  std::array<std::uint32_t, 256> t{};
  for (std::uint32_t i = 0; i < 256; ++i) {
    std::uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
    t[i] = c;
  }
  return t;
}
constexpr std::array<std::uint32_t, 256> kCrcTable = makeCrcTable();

// Little-endian writer into a bounded buffer.
struct Out {
  std::uint8_t* p;
  std::size_t cap;
  std::size_t pos = 0;
  bool ok = true;

  void bytes(const void* src, std::size_t n) noexcept {
    if (!ok || cap - pos < n) {
      ok = false;
      return;
    }
    if (n > 0) std::memcpy(p + pos, src, n);
    pos += n;
  }
  void le(std::uint64_t v, unsigned n) noexcept {
    std::uint8_t b[8];
    for (unsigned i = 0; i < n; ++i) b[i] = static_cast<std::uint8_t>(v >> (8u * i));
    bytes(b, n);
  }
  void u16(std::uint16_t v) noexcept { le(v, 2); }
  void u32(std::uint32_t v) noexcept { le(v, 4); }
  void u64(std::uint64_t v) noexcept { le(v, 8); }
  void f64(double v) noexcept {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    le(bits, 8);
  }
};

// Little-endian reader over a bounded buffer; reads past the end fail and return 0.
struct In {
  const std::uint8_t* p;
  std::size_t n;
  std::size_t pos = 0;
  bool ok = true;

  std::uint64_t le(unsigned k) noexcept {
    if (!ok || n - pos < k) {
      ok = false;
      return 0;
    }
    std::uint64_t v = 0;
    for (unsigned i = 0; i < k; ++i) v |= static_cast<std::uint64_t>(p[pos + i]) << (8u * i);
    pos += k;
    return v;
  }
  std::uint16_t u16() noexcept { return static_cast<std::uint16_t>(le(2)); }
  std::uint32_t u32() noexcept { return static_cast<std::uint32_t>(le(4)); }
  std::uint64_t u64() noexcept { return le(8); }
  double f64() noexcept {
    const std::uint64_t bits = le(8);
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  bool bytes(void* dst, std::size_t k) noexcept {
    if (!ok || n - pos < k) return ok = false;
    if (k > 0) std::memcpy(dst, p + pos, k);
    pos += k;
    return true;
  }
};

std::uint32_t getU32(const std::uint8_t* b) noexcept {
  return static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8 |
         static_cast<std::uint32_t>(b[2]) << 16 | static_cast<std::uint32_t>(b[3]) << 24;
}

void writeFrame(Out& o, const SensorFrame& f) noexcept {
  o.f64(f.time);
  for (double v : f.position) o.f64(v);
  for (double v : f.stiffness) o.f64(v);
  for (int i = 0; i < 3; ++i) o.f64(f.gyro[i]);
  for (int i = 0; i < 3; ++i) o.f64(f.accelerometer[i]);
  for (int i = 0; i < 2; ++i) o.f64(f.imu_angles[i]);
  for (double v : f.fsr) o.f64(v);
}

void readFrame(In& in, SensorFrame& f) noexcept {
  f.time = in.f64();
  for (double& v : f.position) v = in.f64();
  for (double& v : f.stiffness) v = in.f64();
  for (int i = 0; i < 3; ++i) f.gyro[i] = in.f64();
  for (int i = 0; i < 3; ++i) f.accelerometer[i] = in.f64();
  for (int i = 0; i < 2; ++i) f.imu_angles[i] = in.f64();
  for (double& v : f.fsr) v = in.f64();
}

std::size_t payloadSize(const CycleLogRecord& r) noexcept {
  return kMinRecordPayload + r.sensor_bytes_size + r.telemetry_size;
}

std::uint64_t readCount(std::istream& in, void* dst, std::size_t n) {
  in.read(static_cast<char*>(dst), static_cast<std::streamsize>(n));
  return static_cast<std::uint64_t>(in.gcount());
}

}  // namespace

std::uint32_t crc32(const void* data, std::size_t n, std::uint32_t crc) noexcept {
  const auto* p = static_cast<const std::uint8_t*>(data);
  crc = ~crc;
  for (std::size_t i = 0; i < n; ++i) crc = kCrcTable[(crc ^ p[i]) & 0xffu] ^ (crc >> 8);
  return ~crc;
}

bool CycleLogRecord::setSensorBytes(const std::uint8_t* data, std::size_t n) noexcept {
  if (n > kMaxPacketSize || (!data && n > 0)) {
    sensor_bytes_size = 0;
    return false;
  }
  if (n > 0) std::memcpy(sensor_bytes.data(), data, n);
  sensor_bytes_size = static_cast<std::uint16_t>(n);
  return true;
}

bool CycleLogRecord::setTelemetry(const void* data, std::size_t n) noexcept {
  if (n > kMaxTelemetryBytes || (!data && n > 0)) {
    telemetry_size = 0;
    return false;
  }
  if (n > 0) std::memcpy(telemetry.data(), data, n);
  telemetry_size = static_cast<std::uint32_t>(n);
  return true;
}

std::size_t serializedRecordSize(const CycleLogRecord& r) noexcept { return 8 + payloadSize(r) + 4; }

std::size_t serializeRecord(const CycleLogRecord& r, std::uint8_t* buf, std::size_t cap) noexcept {
  if (r.sensor_bytes_size > kMaxPacketSize || r.telemetry_size > kMaxTelemetryBytes || !buf) return 0;
  Out o{buf, cap};
  o.u32(kCycleLogRecordMarker);
  o.u32(static_cast<std::uint32_t>(payloadSize(r)));
  const std::size_t payload_start = o.pos;
  o.u64(r.cycle);
  o.f64(r.receive_time);
  o.u32(r.flags);
  o.u16(r.sensor_bytes_size);
  o.bytes(r.sensor_bytes.data(), r.sensor_bytes_size);
  writeFrame(o, r.frame);
  for (double v : r.command.position) o.f64(v);
  for (double v : r.command.stiffness) o.f64(v);
  o.u32(r.telemetry_size);
  o.bytes(r.telemetry.data(), r.telemetry_size);
  if (!o.ok) return 0;
  o.u32(crc32(buf + payload_start, o.pos - payload_start));
  return o.ok ? o.pos : 0;
}

// ---------------------------------------------------------------------------------------------
CycleLogWriter::CycleLogWriter(std::ostream& out, const CycleLogHeader& header) : out_(out) {
  if (header.metadata.size() > kMaxLogMetadataBytes)
    throw std::invalid_argument("CycleLogHeader::metadata: longer than kMaxLogMetadataBytes (1 MiB)");
  if (!(std::isfinite(header.cycle_period) && header.cycle_period > 0.0))
    throw std::invalid_argument("CycleLogHeader::cycle_period: must be finite and > 0 s");
  const std::size_t payload = 28 + header.metadata.size();
  std::vector<std::uint8_t> head(16 + payload + 4);
  Out o{head.data(), head.size()};
  o.bytes(kMagic, sizeof kMagic);
  o.u32(kCycleLogVersion);
  o.u32(static_cast<std::uint32_t>(payload));
  o.f64(header.cycle_period);
  o.u64(header.start_unix_ns);
  o.u32(header.telemetry_version);
  o.u32(header.telemetry_size);
  o.u32(static_cast<std::uint32_t>(header.metadata.size()));
  o.bytes(header.metadata.data(), header.metadata.size());
  o.u32(crc32(head.data() + 16, payload));
  out_.write(reinterpret_cast<const char*>(head.data()), static_cast<std::streamsize>(o.pos));
  if (!out_) throw std::runtime_error("CycleLogWriter: writing the log header failed");
  buf_.resize(8 + kMaxRecordPayload + 4);
}

bool CycleLogWriter::write(const CycleLogRecord& r) {
  const std::size_t n = serializeRecord(r, buf_.data(), buf_.size());
  if (n == 0) return false;
  out_.write(reinterpret_cast<const char*>(buf_.data()), static_cast<std::streamsize>(n));
  if (!out_) return false;
  ++written_;
  return true;
}

void CycleLogWriter::flush() { out_.flush(); }

// ---------------------------------------------------------------------------------------------
const char* describe(LogReadStatus s) noexcept {
  switch (s) {
    case LogReadStatus::Record: return "record read";
    case LogReadStatus::End: return "end of log";
    case LogReadStatus::Truncated: return "log truncated inside a record (all earlier records are valid)";
    case LogReadStatus::BadChecksum: return "record checksum mismatch (record skipped)";
    case LogReadStatus::BadRecord: return "bad record marker or length: framing lost";
  }
  return "unknown log status";
}

CycleLogReader::CycleLogReader(std::istream& in) : in_(in) {
  std::uint8_t fixed[16];
  if (readCount(in_, fixed, sizeof fixed) != sizeof fixed)
    throw std::runtime_error("cycle log: file shorter than its 16-byte header (truncated or empty)");
  if (std::memcmp(fixed, kMagic, sizeof kMagic) != 0)
    throw std::runtime_error("cycle log: bad magic, not a naowalk cycle log (expected \"NAOWLOG\")");
  version_ = getU32(fixed + 8);
  if (version_ != kCycleLogVersion)
    throw std::runtime_error("cycle log: unsupported format version " + std::to_string(version_) +
                             " (this reader reads version " + std::to_string(kCycleLogVersion) + ")");
  const std::uint32_t payload = getU32(fixed + 12);
  if (payload < 28 || payload > kMaxLogHeaderPayload)
    throw std::runtime_error("cycle log: implausible header length " + std::to_string(payload));
  std::vector<std::uint8_t> head(payload + 4u);
  if (readCount(in_, head.data(), head.size()) != head.size())
    throw std::runtime_error("cycle log: header truncated");
  if (crc32(head.data(), payload) != getU32(head.data() + payload))
    throw std::runtime_error("cycle log: header checksum mismatch (corrupt header)");
  In h{head.data(), payload};
  header_.cycle_period = h.f64();
  header_.start_unix_ns = h.u64();
  header_.telemetry_version = h.u32();
  header_.telemetry_size = h.u32();
  const std::uint32_t m = h.u32();
  if (!h.ok || m > payload - h.pos || m > kMaxLogMetadataBytes)
    throw std::runtime_error("cycle log: header metadata length exceeds the header");
  header_.metadata.assign(reinterpret_cast<const char*>(head.data() + h.pos), m);
  pos_ = 16u + payload + 4u;
  buf_.resize(kMaxRecordPayload + 4);
}

LogReadStatus CycleLogReader::next(CycleLogRecord& out) {
  if (sticky_ != LogReadStatus::Record) return sticky_;
  record_offset_ = pos_;
  std::uint8_t head[8];
  const std::uint64_t got = readCount(in_, head, sizeof head);
  pos_ += got;
  if (got == 0) return sticky_ = LogReadStatus::End;
  if (got < sizeof head) return sticky_ = LogReadStatus::Truncated;
  const std::uint32_t marker = getU32(head);
  const std::uint32_t payload = getU32(head + 4);
  if (marker != kCycleLogRecordMarker || payload < kMinRecordPayload || payload > kMaxRecordPayload)
    return sticky_ = LogReadStatus::BadRecord;
  const std::uint64_t body = readCount(in_, buf_.data(), payload + 4u);
  pos_ += body;
  if (body < payload + 4u) return sticky_ = LogReadStatus::Truncated;
  if (crc32(buf_.data(), payload) != getU32(buf_.data() + payload)) return LogReadStatus::BadChecksum;

  // The CRC matched, so the bytes are as written; still check every length against its bound.
  In p{buf_.data(), payload};
  CycleLogRecord& r = out;
  const std::uint64_t cycle = p.u64();
  const double receive_time = p.f64();
  const std::uint32_t flags = p.u32();
  const std::uint16_t s = p.u16();
  if (!p.ok || s > kMaxPacketSize || s > payload - p.pos) return sticky_ = LogReadStatus::BadRecord;
  // From here on every field fits (payload ≥ kMinRecordPayload + s checked below), so `out` is
  // only written once the record is known to be complete.
  if (payload < kMinRecordPayload + s) return sticky_ = LogReadStatus::BadRecord;
  const std::size_t telemetry_at = p.pos + s + 8 * (kSensorFrameDoubles + kMotorCommandDoubles);
  const std::uint32_t t = getU32(buf_.data() + telemetry_at);
  if (t > kMaxTelemetryBytes || t > payload - (telemetry_at + 4)) return sticky_ = LogReadStatus::BadRecord;

  r.cycle = cycle;
  r.receive_time = receive_time;
  r.flags = flags;
  r.sensor_bytes_size = s;
  p.bytes(r.sensor_bytes.data(), s);
  readFrame(p, r.frame);
  for (double& v : r.command.position) v = p.f64();
  for (double& v : r.command.stiffness) v = p.f64();
  r.telemetry_size = p.u32();
  p.bytes(r.telemetry.data(), t);
  ++read_;
  return LogReadStatus::Record;
}

}  // namespace naowalk::module
