// Tests of our MessagePack reader/writer and of scanMessage stream framing.
#include "check.hpp"
#include "naowalk/module/lola.hpp"
#include "naowalk/module/msgpack.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

using namespace naowalk::module;
using naowalk::module::msgpack::Reader;
using naowalk::module::msgpack::Type;
using naowalk::module::msgpack::Writer;

namespace {
std::vector<std::uint8_t> bytes(std::initializer_list<int> b) {
  std::vector<std::uint8_t> v;
  for (int x : b) v.push_back(static_cast<std::uint8_t>(x));
  return v;
}
}  // namespace

TEST_CASE(integers_use_the_smallest_form_and_round_trip) {
  struct Case {
    std::int64_t v;
    std::size_t size;
    int first_byte;
  };
  const Case cases[] = {
      {0, 1, 0x00},          {127, 1, 0x7f},           {128, 2, 0xcc},         {255, 2, 0xcc},
      {256, 3, 0xcd},        {65535, 3, 0xcd},         {65536, 5, 0xce},       {4294967295LL, 5, 0xce},
      {4294967296LL, 9, 0xcf}, {std::numeric_limits<std::int64_t>::max(), 9, 0xcf},
      {-1, 1, 0xff},         {-32, 1, 0xe0},           {-33, 2, 0xd0},         {-128, 2, 0xd0},
      {-129, 3, 0xd1},       {-32768, 3, 0xd1},        {-32769, 5, 0xd2},      {-2147483648LL, 5, 0xd2},
      {-2147483649LL, 9, 0xd3}, {std::numeric_limits<std::int64_t>::min(), 9, 0xd3},
  };
  for (const Case& c : cases) {
    std::uint8_t buf[16];
    Writer w(buf, sizeof buf);
    w.integer(c.v);
    CHECK(w.ok());
    CHECK_EQ(w.size(), c.size);
    CHECK_EQ(static_cast<int>(buf[0]), c.first_byte);
    Reader r(buf, w.size());
    CHECK(r.peekType() == Type::Int);
    std::int64_t back = 12345;
    CHECK(r.readInt(back) == DecodeError::None);
    CHECK_EQ(back, c.v);
    CHECK(r.atEnd());
    // Every integer is also a number.
    Reader r2(buf, w.size());
    double d = 0.5;
    CHECK(r2.readNumber(d) == DecodeError::None);
    CHECK_EQ(d, static_cast<double>(c.v));
  }
}

TEST_CASE(uint64_above_int64_max) {
  std::uint8_t buf[9];
  Writer w(buf, sizeof buf);
  w.uinteger(0xffffffffffffffffULL);
  CHECK_EQ(w.size(), 9u);
  Reader r(buf, 9);
  std::int64_t i = 7;
  CHECK(r.readInt(i) == DecodeError::OutOfRange);
  CHECK_EQ(i, 7);
  CHECK_EQ(r.position(), 0u);  // cursor untouched on error
  double d = 0.0;
  CHECK(r.readNumber(d) == DecodeError::None);
  CHECK_EQ(d, 18446744073709551615.0);
}

TEST_CASE(known_byte_encodings) {
  std::uint8_t buf[64];
  Writer w(buf, sizeof buf);
  w.float32(1.0f);
  w.string("abc");
  w.arrayHeader(25);
  w.arrayHeader(15);
  w.mapHeader(13);
  w.mapHeader(16);
  w.boolean(true);
  w.boolean(false);
  w.nil();
  w.float64(-2.0);
  CHECK(w.ok());
  const auto expect = bytes({0xca, 0x3f, 0x80, 0x00, 0x00, 0xa3, 'a', 'b', 'c', 0xdc, 0x00, 0x19, 0x9f,
                             0x8d, 0xde, 0x00, 0x10, 0xc3, 0xc2, 0xc0, 0xcb, 0xc0, 0, 0, 0, 0, 0, 0, 0});
  CHECK_EQ(w.size(), expect.size());
  CHECK(std::memcmp(buf, expect.data(), expect.size()) == 0);

  Reader r(buf, w.size());
  double f = 0;
  CHECK(r.readFloat(f) == DecodeError::None);
  CHECK_EQ(f, 1.0);
  const char* s = nullptr;
  std::uint32_t len = 0;
  CHECK(r.readString(s, len) == DecodeError::None);
  CHECK_EQ(len, 3u);
  CHECK(std::memcmp(s, "abc", 3) == 0);
  std::uint32_t n = 0;
  CHECK(r.readArrayHeader(n) == DecodeError::None);
  CHECK_EQ(n, 25u);
  CHECK(r.readArrayHeader(n) == DecodeError::None);
  CHECK_EQ(n, 15u);
  CHECK(r.readMapHeader(n) == DecodeError::None);
  CHECK_EQ(n, 13u);
  CHECK(r.readMapHeader(n) == DecodeError::None);
  CHECK_EQ(n, 16u);
  bool b = false;
  CHECK(r.readBool(b) == DecodeError::None);
  CHECK(b);
  CHECK(r.readBool(b) == DecodeError::None);
  CHECK(!b);
  CHECK(r.readNil() == DecodeError::None);
  CHECK(r.readNumber(f) == DecodeError::None);
  CHECK_EQ(f, -2.0);
  CHECK(r.atEnd());
}

TEST_CASE(strings_of_every_length_class) {
  std::vector<char> text(70000, 'x');
  for (std::uint32_t len : {0u, 31u, 32u, 255u, 256u, 65535u, 65536u}) {
    std::vector<std::uint8_t> buf(len + 8);
    Writer w(buf.data(), buf.size());
    w.string(text.data(), len);
    CHECK(w.ok());
    const std::size_t header = len <= 31 ? 1 : len <= 255 ? 2 : len <= 65535 ? 3 : 5;
    CHECK_EQ(w.size(), header + len);
    Reader r(buf.data(), w.size());
    const char* s = nullptr;
    std::uint32_t back = 99;
    CHECK(r.readString(s, back) == DecodeError::None);
    CHECK_EQ(back, len);
    CHECK(r.atEnd());
    // One byte short → Truncated, cursor unchanged.
    Reader cut(buf.data(), w.size() - 1);
    CHECK(cut.readString(s, back) == DecodeError::Truncated);
    CHECK_EQ(cut.position(), 0u);
  }
}

TEST_CASE(number_reads_reject_nan_and_wrong_types) {
  std::uint8_t buf[32];
  Writer w(buf, sizeof buf);
  w.float32(std::numeric_limits<float>::quiet_NaN());
  w.float64(std::numeric_limits<double>::infinity());
  w.string("1.0");
  CHECK(w.ok());
  Reader r(buf, w.size());
  double d = 42.0;
  CHECK(r.readNumber(d) == DecodeError::NonFinite);
  CHECK_EQ(r.position(), 0u);
  CHECK_EQ(d, 42.0);
  // readFloat leaves the NaN policy to the caller.
  CHECK(r.readFloat(d) == DecodeError::None);
  CHECK(std::isnan(d));
  d = 42.0;
  CHECK(r.readNumber(d) == DecodeError::NonFinite);
  CHECK_EQ(d, 42.0);
  CHECK(r.skip() == DecodeError::None);
  CHECK(r.peekType() == Type::Str);
  CHECK(r.readNumber(d) == DecodeError::WrongType);
  std::uint32_t n = 0;
  CHECK(r.readArrayHeader(n) == DecodeError::WrongType);
  CHECK(r.readMapHeader(n) == DecodeError::WrongType);
  bool b = false;
  CHECK(r.readBool(b) == DecodeError::WrongType);
  CHECK(r.readNil() == DecodeError::WrongType);
}

TEST_CASE(reserved_byte_c1_is_malformed) {
  const auto b = bytes({0xc1});
  Reader r(b.data(), b.size());
  CHECK(r.peekType() == Type::Invalid);
  double d = 0;
  CHECK(r.readNumber(d) == DecodeError::Malformed);
  CHECK(r.skip() == DecodeError::Malformed);
  const FrameScan s = scanMessage(b.data(), b.size());
  CHECK_EQ(s.length, 0u);
  CHECK(s.error == DecodeError::Malformed);
}

TEST_CASE(every_read_on_empty_or_null_input_is_truncated) {
  Reader r(nullptr, 10);  // a null buffer has no bytes, whatever n says
  CHECK_EQ(r.remaining(), 0u);
  double d;
  std::int64_t i;
  std::uint32_t n;
  bool b;
  const char* s;
  CHECK(r.readNumber(d) == DecodeError::Truncated);
  CHECK(r.readFloat(d) == DecodeError::Truncated);
  CHECK(r.readInt(i) == DecodeError::Truncated);
  CHECK(r.readMapHeader(n) == DecodeError::Truncated);
  CHECK(r.readArrayHeader(n) == DecodeError::Truncated);
  CHECK(r.readBool(b) == DecodeError::Truncated);
  CHECK(r.readNil() == DecodeError::Truncated);
  CHECK(r.readString(s, n) == DecodeError::Truncated);
  CHECK(r.skip() == DecodeError::Truncated);
  // Multi-byte headers cut after their first byte.
  for (int first : {0xcd, 0xce, 0xcf, 0xd1, 0xd3, 0xca, 0xcb, 0xdc, 0xdd, 0xde, 0xdf, 0xd9, 0xda}) {
    const std::uint8_t one = static_cast<std::uint8_t>(first);
    Reader c(&one, 1);
    CHECK(c.skip() == DecodeError::Truncated);
    CHECK_EQ(c.position(), 0u);
  }
}

TEST_CASE(skip_walks_nested_values_and_bounds_depth) {
  std::uint8_t buf[256];
  Writer w(buf, sizeof buf);
  // {"a": [1, {"b": [2.5, "x", nil, true]}, bin-less], "c": {}} followed by a sentinel 7
  w.mapHeader(2);
  w.string("a");
  w.arrayHeader(2);
  w.integer(1);
  w.mapHeader(1);
  w.string("b");
  w.arrayHeader(4);
  w.float64(2.5);
  w.string("x");
  w.nil();
  w.boolean(true);
  w.string("c");
  w.mapHeader(0);
  const std::size_t first_end = w.size();
  w.integer(7);
  CHECK(w.ok());
  Reader r(buf, w.size());
  CHECK(r.skip() == DecodeError::None);
  CHECK_EQ(r.position(), first_end);
  std::int64_t seven = 0;
  CHECK(r.readInt(seven) == DecodeError::None);
  CHECK_EQ(seven, 7);

  // Depth: that object is 4 containers deep (map, array, map, array).
  Reader r3(buf, first_end);
  CHECK(r3.skip(3) == DecodeError::TooDeep);
  CHECK_EQ(r3.position(), 0u);
  Reader r4(buf, first_end);
  CHECK(r4.skip(4) == DecodeError::None);

  // 9 nested arrays exceed kMaxNestingDepth (8); 8 do not. Empty containers count too.
  std::vector<std::uint8_t> deep(9, 0x91);
  deep.back() = 0x90;
  Reader d9(deep.data(), deep.size());
  CHECK(d9.skip() == DecodeError::TooDeep);
  Reader d8(deep.data() + 1, deep.size() - 1);
  CHECK(d8.skip() == DecodeError::None);
  CHECK(scanMessage(deep.data(), deep.size()).error == DecodeError::TooDeep);
  CHECK_EQ(scanMessage(deep.data() + 1, deep.size() - 1).length, 8u);
}

TEST_CASE(skip_handles_bin_and_ext) {
  const auto b = bytes({0x93, 0xc4, 0x02, 0xaa, 0xbb, 0xd4, 0x01, 0x05, 0xc7, 0x03, 0x09, 1, 2, 3, 0x2a});
  Reader r(b.data(), b.size());
  CHECK(r.peekType() == Type::Array);
  CHECK(r.skip() == DecodeError::None);
  CHECK_EQ(r.position(), b.size() - 1);
  std::int64_t v = 0;
  CHECK(r.readInt(v) == DecodeError::None);
  CHECK_EQ(v, 42);
}

TEST_CASE(writer_stops_cleanly_when_full) {
  std::uint8_t buf[8] = {0};
  Writer w(buf, 7);
  w.float32(1.0f);  // 5 bytes
  CHECK(w.ok());
  w.float32(2.0f);  // would need 10
  CHECK(!w.ok());
  CHECK_EQ(w.size(), 5u);
  w.integer(1);  // once failed, stays failed and writes nothing
  CHECK(!w.ok());
  CHECK_EQ(w.size(), 5u);
  CHECK_EQ(static_cast<int>(buf[5]), 0);
  Writer none(nullptr, 100);
  none.nil();
  CHECK(!none.ok());
}

TEST_CASE(scan_message_on_split_and_concatenated_streams) {
  LolaSensorPacket p;
  for (std::size_t i = 0; i < 25; ++i) p.position[i] = 0.01f * static_cast<float>(i);
  std::uint8_t one[kSensorPacketSize];
  CHECK_EQ(encodeSensorPacket(p, one, sizeof one), kSensorPacketSize);
  LolaActuatorPacket a;
  std::uint8_t act[kActuatorPacketSize];
  CHECK_EQ(encodeActuatorPacket(a, act, sizeof act, true), kActuatorPacketSize);

  // Every proper prefix: "need more bytes", never an error.
  for (std::size_t k = 0; k < kSensorPacketSize; ++k) {
    const FrameScan s = scanMessage(one, k);
    CHECK_EQ(s.length, 0u);
    CHECK(s.error == DecodeError::None);
  }
  // Sensor, actuator, sensor back to back, fed in odd-sized chunks as a socket would.
  std::vector<std::uint8_t> stream(one, one + kSensorPacketSize);
  stream.insert(stream.end(), act, act + kActuatorPacketSize);
  stream.insert(stream.end(), one, one + kSensorPacketSize);
  std::vector<std::uint8_t> pending;
  std::vector<std::size_t> lengths;
  std::size_t fed = 0;
  const std::size_t chunks[] = {1, 500, 395, 3, 1000, 777, 64};
  std::size_t ci = 0;
  while (fed < stream.size()) {
    const std::size_t k = std::min(chunks[ci++ % 7], stream.size() - fed);
    pending.insert(pending.end(), stream.begin() + static_cast<long>(fed),
                   stream.begin() + static_cast<long>(fed + k));
    fed += k;
    for (;;) {
      const FrameScan s = scanMessage(pending.data(), pending.size());
      CHECK(s.error == DecodeError::None);
      if (s.length == 0) break;
      lengths.push_back(s.length);
      pending.erase(pending.begin(), pending.begin() + static_cast<long>(s.length));
    }
  }
  CHECK(pending.empty());
  CHECK_EQ(lengths.size(), 3u);
  if (lengths.size() == 3) {
    CHECK_EQ(lengths[0], kSensorPacketSize);
    CHECK_EQ(lengths[1], kActuatorPacketSize);
    CHECK_EQ(lengths[2], kSensorPacketSize);
  }
}

TEST_CASE(scan_message_oversized) {
  // A str32 that declares 10 000 bytes: rejected at once, without waiting for the bytes.
  const auto big = bytes({0xdb, 0x00, 0x00, 0x27, 0x10});
  const FrameScan s = scanMessage(big.data(), big.size());
  CHECK(s.error == DecodeError::Oversized);
  // A map32 that declares 2^31 entries cannot fit in 4096 bytes either.
  const auto huge = bytes({0xdf, 0x80, 0x00, 0x00, 0x00});
  CHECK(scanMessage(huge.data(), huge.size()).error == DecodeError::Oversized);
  // So does an array16 of 65535 nils (more children than bytes in the window).
  const auto many = bytes({0xdc, 0xff, 0xff});
  CHECK(scanMessage(many.data(), many.size()).error == DecodeError::Oversized);
  // An array16 of 2000 three-byte strings: plausible header, but the object runs past the
  // 4096-byte window — only decidable once the window is full.
  std::vector<std::uint8_t> strs = bytes({0xdc, 0x07, 0xd0});
  for (int i = 0; i < 2000; ++i) strs.insert(strs.end(), {0xa2, 'a', 'b'});
  const FrameScan n1 = scanMessage(strs.data(), 4000);
  CHECK(n1.error == DecodeError::None);  // not yet decidable: wait for more
  CHECK_EQ(n1.length, 0u);
  const FrameScan n2 = scanMessage(strs.data(), strs.size());
  CHECK(n2.error == DecodeError::Oversized);
  CHECK_EQ(n2.length, 0u);
  // An object of exactly 4096 bytes is still accepted.
  std::vector<std::uint8_t> exact = bytes({0xdc, 0x0f, 0xfd});
  exact.resize(4096, 0xc0);
  CHECK_EQ(scanMessage(exact.data(), exact.size()).length, 4096u);
}

NAOWALK_TEST_MAIN()
