// Tests of the cycle log format (writer, reader, truncation and corruption handling) and SpscRing.
#include "allocation_counter.hpp"
#include "check.hpp"
#include "naowalk/module/cycle_log.hpp"
#include "naowalk/module/lola.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

using namespace naowalk;
using namespace naowalk::module;

namespace {

CycleLogHeader testHeader() {
  CycleLogHeader h;
  h.cycle_period = 0.012;
  h.start_unix_ns = 1700000000123456789ULL;
  h.telemetry_version = 3;
  h.telemetry_size = 0;
  h.metadata = "engine=naowalk\nmpc.N=100\nrobot=nao-v6\n";
  return h;
}

// Record i: a real sensor packet of the cycle, a frame and a command with distinct values
// (including -0.0, a subnormal and a NaN bit pattern, which must survive bit-exact), and a
// telemetry blob whose size varies with i.
std::unique_ptr<CycleLogRecord> makeRecord(std::uint64_t i) {
  auto r = std::make_unique<CycleLogRecord>();
  r->cycle = 1000 + i;
  r->receive_time = 0.012 * static_cast<double>(i) + 1e-9;
  r->flags = static_cast<std::uint32_t>(i * 2654435761u);
  LolaSensorPacket p;
  for (std::size_t j = 0; j < 25; ++j) p.position[j] = 0.001f * static_cast<float>(i + j);
  std::uint8_t buf[kSensorPacketSize];
  const std::size_t n = encodeSensorPacket(p, buf, sizeof buf);
  CHECK(r->setSensorBytes(buf, n));
  r->frame = toSensorFrame(p, 0.012 * static_cast<double>(i));
  r->frame.gyro = {-0.0, std::numeric_limits<double>::denorm_min(), 0.1 * static_cast<double>(i)};
  r->frame.imu_angles = {std::numeric_limits<double>::quiet_NaN(), -1e-300};
  for (std::size_t j = 0; j < kJointCount; ++j) {
    r->command.position[j] = std::sin(static_cast<double>(i * 25 + j));
    r->command.stiffness[j] = static_cast<double>(j) / 24.0;
  }
  std::vector<std::uint8_t> tel((i * 37) % 700);
  for (std::size_t j = 0; j < tel.size(); ++j) tel[j] = static_cast<std::uint8_t>(i + 7 * j);
  CHECK(r->setTelemetry(tel.data(), tel.size()));
  return r;
}

bool sameRecord(const CycleLogRecord& a, const CycleLogRecord& b) {
  const auto eqd = [](const void* x, const void* y, std::size_t n) { return std::memcmp(x, y, n) == 0; };
  bool same = a.cycle == b.cycle && eqd(&a.receive_time, &b.receive_time, 8) && a.flags == b.flags &&
              a.sensor_bytes_size == b.sensor_bytes_size &&
              eqd(a.sensor_bytes.data(), b.sensor_bytes.data(), a.sensor_bytes_size) &&
              a.telemetry_size == b.telemetry_size &&
              eqd(a.telemetry.data(), b.telemetry.data(), a.telemetry_size);
  same = same && eqd(&a.frame.time, &b.frame.time, 8) &&
         eqd(a.frame.position.data(), b.frame.position.data(), sizeof a.frame.position) &&
         eqd(a.frame.stiffness.data(), b.frame.stiffness.data(), sizeof a.frame.stiffness) &&
         eqd(a.frame.gyro.data(), b.frame.gyro.data(), 24) &&
         eqd(a.frame.accelerometer.data(), b.frame.accelerometer.data(), 24) &&
         eqd(a.frame.imu_angles.data(), b.frame.imu_angles.data(), 16) &&
         eqd(a.frame.fsr.data(), b.frame.fsr.data(), sizeof a.frame.fsr);
  same = same && eqd(a.command.position.data(), b.command.position.data(), sizeof a.command.position) &&
         eqd(a.command.stiffness.data(), b.command.stiffness.data(), sizeof a.command.stiffness);
  return same;
}

// A whole log in memory; `offsets[i]` is where record i starts, offsets.back() the file end.
struct Log {
  std::string bytes;
  std::vector<std::size_t> offsets;
};

Log writeLog(std::uint64_t n) {
  std::ostringstream os(std::ios::binary);
  Log log;
  CycleLogWriter w(os, testHeader());
  for (std::uint64_t i = 0; i < n; ++i) {
    log.offsets.push_back(static_cast<std::size_t>(os.tellp()));
    const auto r = makeRecord(i);
    CHECK(w.write(*r));
  }
  log.offsets.push_back(static_cast<std::size_t>(os.tellp()));
  CHECK_EQ(w.recordsWritten(), n);
  log.bytes = os.str();
  return log;
}

struct ReadResult {
  std::uint64_t records = 0;
  LogReadStatus last = LogReadStatus::Record;
  bool all_exact = true;
};

ReadResult readAll(const std::string& bytes) {
  std::istringstream is(bytes, std::ios::binary);
  CycleLogReader reader(is);
  ReadResult res;
  auto rec = std::make_unique<CycleLogRecord>();
  for (;;) {
    const LogReadStatus s = reader.next(*rec);
    if (s != LogReadStatus::Record) {
      res.last = s;
      break;
    }
    res.all_exact = res.all_exact && sameRecord(*rec, *makeRecord(res.records));
    ++res.records;
  }
  CHECK_EQ(reader.recordsRead(), res.records);
  return res;
}

}  // namespace

TEST_CASE(crc32_matches_the_standard_check_value) {
  CHECK_EQ(crc32("123456789", 9), 0xCBF43926u);
  CHECK_EQ(crc32("", 0), 0u);
  // Continuing over two buffers equals one pass.
  CHECK_EQ(crc32("6789", 4, crc32("12345", 5)), 0xCBF43926u);
}

TEST_CASE(log_round_trip_is_bit_exact) {
  const std::uint64_t kN = 60;
  const Log log = writeLog(kN);
  // Layout: magic, version, then records of exactly serializedRecordSize bytes.
  CHECK_EQ(log.bytes.compare(0, 8, std::string("NAOWLOG\0", 8)), 0);
  CHECK_EQ(static_cast<int>(static_cast<unsigned char>(log.bytes[8])), 1);
  const std::size_t header_size = 16 + 28 + testHeader().metadata.size() + 4;
  CHECK_EQ(log.offsets.front(), header_size);
  for (std::uint64_t i = 0; i < kN; ++i) {
    const auto r = makeRecord(i);
    CHECK_EQ(log.offsets[i + 1] - log.offsets[i], serializedRecordSize(*r));
    CHECK_EQ(serializedRecordSize(*r), 8 + kMinRecordPayload + kSensorPacketSize + r->telemetry_size + 4);
  }

  std::istringstream is(log.bytes, std::ios::binary);
  CycleLogReader reader(is);
  CHECK_EQ(reader.version(), 1u);
  const CycleLogHeader h = testHeader();
  CHECK_EQ(reader.header().cycle_period, h.cycle_period);
  CHECK_EQ(reader.header().start_unix_ns, h.start_unix_ns);
  CHECK_EQ(reader.header().telemetry_version, 3u);
  CHECK(reader.header().metadata == h.metadata);
  auto rec = std::make_unique<CycleLogRecord>();
  std::uint64_t count = 0;
  LogReadStatus s;
  while ((s = reader.next(*rec)) == LogReadStatus::Record) {
    CHECK(sameRecord(*rec, *makeRecord(count)));
    ++count;
  }
  CHECK(s == LogReadStatus::End);
  CHECK_EQ(count, kN);
  CHECK(reader.next(*rec) == LogReadStatus::End);  // stays at the end
  // The stored raw packet still decodes to the frame that was logged.
  const auto last = makeRecord(kN - 1);
  LolaSensorPacket p;
  CHECK(decodeSensorPacket(last->sensor_bytes.data(), last->sensor_bytes_size, p) == DecodeError::None);
  CHECK_EQ(static_cast<double>(p.position[0]), last->frame.position[0]);
}

TEST_CASE(truncated_log_returns_every_complete_record) {
  // Small log, cut at every byte past the header.
  const Log log = writeLog(3);
  for (std::size_t cut = log.offsets.front(); cut <= log.bytes.size(); ++cut) {
    std::uint64_t complete = 0;
    while (complete < 3 && log.offsets[complete + 1] <= cut) ++complete;
    const bool at_boundary = log.offsets[complete] == cut;
    const ReadResult r = readAll(log.bytes.substr(0, cut));
    CHECK_EQ(r.records, complete);
    CHECK(r.all_exact);
    CHECK(r.last == (at_boundary ? LogReadStatus::End : LogReadStatus::Truncated));
  }
  // A longer log, cut inside its 41st record.
  const Log big = writeLog(50);
  const ReadResult r = readAll(big.bytes.substr(0, big.offsets[40] + 500));
  CHECK_EQ(r.records, 40u);
  CHECK(r.last == LogReadStatus::Truncated);
  CHECK(r.all_exact);
}

TEST_CASE(corrupt_record_is_skipped_and_framing_loss_stops) {
  const Log log = writeLog(5);
  // A flipped byte inside record 2's payload: record 2 reports BadChecksum, 3 and 4 still read.
  std::string bad = log.bytes;
  bad[log.offsets[2] + 100] = static_cast<char>(bad[log.offsets[2] + 100] ^ 0x10);
  {
    std::istringstream is(bad, std::ios::binary);
    CycleLogReader reader(is);
    auto rec = std::make_unique<CycleLogRecord>();
    CHECK(reader.next(*rec) == LogReadStatus::Record);
    CHECK(reader.next(*rec) == LogReadStatus::Record);
    CHECK_EQ(rec->cycle, 1001u);
    CHECK(reader.next(*rec) == LogReadStatus::BadChecksum);
    CHECK_EQ(reader.offset(), log.offsets[2]);
    CHECK_EQ(rec->cycle, 1001u);  // untouched
    CHECK(reader.next(*rec) == LogReadStatus::Record);
    CHECK(sameRecord(*rec, *makeRecord(3)));
    CHECK(reader.next(*rec) == LogReadStatus::Record);
    CHECK(reader.next(*rec) == LogReadStatus::End);
    CHECK_EQ(reader.recordsRead(), 4u);
  }
  // A broken marker: framing is lost, reading stops there (and stays stopped).
  std::string lost = log.bytes;
  lost[log.offsets[1]] = 'X';
  {
    std::istringstream is(lost, std::ios::binary);
    CycleLogReader reader(is);
    auto rec = std::make_unique<CycleLogRecord>();
    CHECK(reader.next(*rec) == LogReadStatus::Record);
    CHECK(reader.next(*rec) == LogReadStatus::BadRecord);
    CHECK(reader.next(*rec) == LogReadStatus::BadRecord);
  }
  // An implausible length (beyond kMaxRecordPayload).
  std::string len = log.bytes;
  len[log.offsets[0] + 7] = static_cast<char>(0x7f);
  CHECK(readAll(len).last == LogReadStatus::BadRecord);
  CHECK(std::strstr(describe(LogReadStatus::Truncated), "truncated") != nullptr);
}

TEST_CASE(bad_headers_throw_clear_errors) {
  const Log log = writeLog(1);
  auto open = [](const std::string& bytes) {
    std::istringstream is(bytes, std::ios::binary);
    CycleLogReader r(is);
  };
  std::string magic = log.bytes;
  magic[0] = 'M';
  CHECK_THROWS_WITH(open(magic), std::runtime_error, "bad magic");
  std::string version = log.bytes;
  version[8] = 2;
  CHECK_THROWS_WITH(open(version), std::runtime_error, "unsupported format version 2");
  CHECK_THROWS_WITH(open(log.bytes.substr(0, 10)), std::runtime_error, "16-byte header");
  CHECK_THROWS_WITH(open(log.bytes.substr(0, 30)), std::runtime_error, "header truncated");
  std::string crc = log.bytes;
  crc[20] = static_cast<char>(crc[20] ^ 1);
  CHECK_THROWS_WITH(open(crc), std::runtime_error, "header checksum");
  CHECK_THROWS_WITH(open(""), std::runtime_error, "empty");

  std::ostringstream os;
  CycleLogHeader h = testHeader();
  h.cycle_period = 0.0;
  CHECK_THROWS_WITH(CycleLogWriter(os, h), std::invalid_argument, "cycle_period");
  h.cycle_period = std::numeric_limits<double>::quiet_NaN();
  CHECK_THROWS_WITH(CycleLogWriter(os, h), std::invalid_argument, "cycle_period");
  h = testHeader();
  h.metadata.assign(kMaxLogMetadataBytes + 1, 'm');
  CHECK_THROWS_WITH(CycleLogWriter(os, h), std::invalid_argument, "metadata");
}

TEST_CASE(record_bounds) {
  auto r = std::make_unique<CycleLogRecord>();
  std::vector<std::uint8_t> big(kMaxTelemetryBytes + 1, 1);
  CHECK(r->setTelemetry(big.data(), 10));
  CHECK_EQ(r->telemetry_size, 10u);
  CHECK(!r->setTelemetry(big.data(), big.size()));
  CHECK_EQ(r->telemetry_size, 0u);
  CHECK(r->setTelemetry(big.data(), kMaxTelemetryBytes));
  CHECK(!r->setSensorBytes(big.data(), kMaxPacketSize + 1));
  CHECK_EQ(r->sensor_bytes_size, 0u);
  CHECK(!r->setSensorBytes(nullptr, 5));
  CHECK(r->setSensorBytes(big.data(), kMaxPacketSize));
  // The largest record fits the bound and round-trips.
  std::ostringstream os(std::ios::binary);
  CycleLogWriter w(os, testHeader());
  CHECK(w.write(*r));
  CHECK_EQ(serializedRecordSize(*r), 8 + kMaxRecordPayload + 4);
  const std::string bytes = os.str();
  std::istringstream is(bytes, std::ios::binary);
  CycleLogReader reader(is);
  auto back = std::make_unique<CycleLogRecord>();
  CHECK(reader.next(*back) == LogReadStatus::Record);
  CHECK(sameRecord(*r, *back));
  // A record whose size fields were set out of bounds by hand is refused, not written.
  r->telemetry_size = kMaxTelemetryBytes + 1;
  CHECK(!w.write(*r));
  CHECK_EQ(w.recordsWritten(), 1u);
  std::vector<std::uint8_t> small(100);
  r->telemetry_size = 0;
  CHECK_EQ(serializeRecord(*r, small.data(), small.size()), 0u);
}

TEST_CASE(spsc_ring_single_thread_semantics) {
  SpscRing<int, 4> ring;
  CHECK_EQ(ring.capacity(), 4u);
  CHECK(ring.empty());
  CHECK(ring.front() == nullptr);
  for (int i = 0; i < 4; ++i) CHECK(ring.tryPush(i));
  CHECK(!ring.tryPush(99));  // full
  CHECK(ring.beginPush() == nullptr);
  CHECK_EQ(ring.size(), 4u);
  int v = -1;
  CHECK(ring.tryPop(v));
  CHECK_EQ(v, 0);
  CHECK(ring.tryPush(4));  // wraps around
  for (int expect = 1; expect <= 4; ++expect) {
    CHECK(ring.tryPop(v));
    CHECK_EQ(v, expect);
  }
  CHECK(!ring.tryPop(v));
  CHECK_EQ(v, 4);
}

TEST_CASE(spsc_ring_two_threads_keep_order_and_lose_nothing) {
  constexpr std::uint64_t kCount = 200000;
  auto ring = std::make_unique<SpscRing<std::uint64_t, 64>>();
  std::uint64_t received = 0, out_of_order = 0, sum = 0;
  std::thread consumer([&] {
    std::uint64_t expect = 0;
    while (expect < kCount) {
      const std::uint64_t* v = ring->front();
      if (!v) {
        std::this_thread::yield();
        continue;
      }
      out_of_order += *v != expect;
      sum += *v;
      ring->pop();
      ++expect;
      ++received;
    }
  });
  for (std::uint64_t i = 0; i < kCount;) {
    if (std::uint64_t* slot = ring->beginPush()) {
      *slot = i++;
      ring->commitPush();
    } else {
      std::this_thread::yield();
    }
  }
  consumer.join();
  CHECK_EQ(received, kCount);
  CHECK_EQ(out_of_order, 0u);
  CHECK_EQ(sum, kCount * (kCount - 1) / 2);
  CHECK(ring->empty());
}

TEST_CASE(record_path_allocates_nothing) {
  // What the cycle thread does: fill a ring slot in place. What the writer thread does with the
  // record before the stream: serialize into a preallocated buffer.
  auto ring = std::make_unique<SpscRing<CycleLogRecord, 8>>();
  std::vector<std::uint8_t> out(8 + kMaxRecordPayload + 4);
  LolaSensorPacket p;
  std::uint8_t packet[kSensorPacketSize];
  const std::size_t n = encodeSensorPacket(p, packet, sizeof packet);
  const double telemetry[16] = {1, 2, 3};
  std::size_t bytes = 0;
  naowalk::AllocationCounter::reset();
  for (int i = 0; i < 20; ++i) {
    CycleLogRecord* slot = ring->beginPush();
    CHECK(slot != nullptr);
    if (!slot) break;
    slot->cycle = static_cast<std::uint64_t>(i);
    slot->setSensorBytes(packet, n);
    slot->frame = toSensorFrame(p, 0.012 * i);
    slot->setTelemetry(telemetry, sizeof telemetry);
    ring->commitPush();
    const CycleLogRecord* r = ring->front();
    bytes += serializeRecord(*r, out.data(), out.size());
    ring->pop();
  }
  const long allocations = naowalk::AllocationCounter::count();
  CHECK_EQ(allocations, 0);
  CHECK_EQ(bytes, 20u * (8 + kMinRecordPayload + kSensorPacketSize + sizeof telemetry + 4));
}

NAOWALK_TEST_MAIN()
