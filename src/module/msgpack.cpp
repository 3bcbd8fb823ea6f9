// naowalk::module — MessagePack reader/writer (see msgpack.hpp for the contract).
#include "naowalk/module/msgpack.hpp"

#include <cmath>
#include <cstring>
#include <limits>

namespace naowalk::module {

const char* describe(DecodeError e) noexcept {
  switch (e) {
    case DecodeError::None: return "ok";
    case DecodeError::Truncated: return "truncated: the input ends inside a MessagePack object";
    case DecodeError::Oversized: return "oversized: the packet exceeds kMaxPacketSize (4096 bytes)";
    case DecodeError::NotAMap: return "not a map: a LoLA packet must be a MessagePack map";
    case DecodeError::WrongType: return "wrong type: a value has a type its LoLA key cannot take";
    case DecodeError::WrongLength: return "wrong length: an array differs from its LoLA key's length";
    case DecodeError::DuplicateKey: return "duplicate key: a LoLA key appears twice in one packet";
    case DecodeError::NonFinite: return "non-finite number: NaN or infinity in a packet";
    case DecodeError::TooDeep: return "too deep: nesting exceeds kMaxNestingDepth (8)";
    case DecodeError::MissingKey: return "missing key: a required LoLA key is absent";
    case DecodeError::Malformed: return "malformed: byte 0xc1 is not a MessagePack type";
    case DecodeError::OutOfRange: return "out of range: a number does not fit its field";
    case DecodeError::StringTooLong: return "string too long: a RobotConfig entry exceeds 23 bytes";
    case DecodeError::TrailingBytes: return "trailing bytes after the packet's map";
    case DecodeError::BufferTooSmall: return "buffer too small for the encoded packet";
  }
  return "unknown decode error";
}

namespace {

// The shape of one value's header, from its first byte(s): how many header bytes, how many payload
// bytes follow (strings, bins, numbers), and how many child values a container holds (maps: 2n).
struct Header {
  std::size_t header_len = 1;
  std::uint64_t payload_len = 0;
  std::uint64_t children = 0;
  bool container = false;
};

std::uint64_t readBe(const std::uint8_t* p, unsigned bytes) noexcept {
  std::uint64_t v = 0;
  for (unsigned i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}

// Decode the header at data[pos]; only reads bytes that exist (Truncated otherwise).
DecodeError headerAt(const std::uint8_t* data, std::size_t n, std::size_t pos, Header& h) noexcept {
  if (pos >= n) return DecodeError::Truncated;
  const std::uint8_t b = data[pos];
  const std::size_t avail = n - pos;
  h = Header{};
  // Fixed-size forms first.
  if (b <= 0x7f || b >= 0xe0 || b == 0xc0 || b == 0xc2 || b == 0xc3) return DecodeError::None;
  if (b >= 0x80 && b <= 0x8f) {  // fixmap
    h.container = true;
    h.children = 2u * (b & 0x0fu);
    return DecodeError::None;
  }
  if (b >= 0x90 && b <= 0x9f) {  // fixarray
    h.container = true;
    h.children = b & 0x0fu;
    return DecodeError::None;
  }
  if (b >= 0xa0 && b <= 0xbf) {  // fixstr
    h.payload_len = b & 0x1fu;
    return DecodeError::None;
  }
  // Forms whose length is in the following bytes.
  unsigned len_bytes = 0;
  switch (b) {
    case 0xc1: return DecodeError::Malformed;
    case 0xcc: case 0xd0: h.payload_len = 1; return DecodeError::None;
    case 0xcd: case 0xd1: h.payload_len = 2; return DecodeError::None;
    case 0xca: case 0xce: case 0xd2: h.payload_len = 4; return DecodeError::None;
    case 0xcb: case 0xcf: case 0xd3: h.payload_len = 8; return DecodeError::None;
    case 0xd4: h.payload_len = 2; return DecodeError::None;   // fixext1: type + 1
    case 0xd5: h.payload_len = 3; return DecodeError::None;   // fixext2
    case 0xd6: h.payload_len = 5; return DecodeError::None;   // fixext4
    case 0xd7: h.payload_len = 9; return DecodeError::None;   // fixext8
    case 0xd8: h.payload_len = 17; return DecodeError::None;  // fixext16
    case 0xc4: case 0xd9: len_bytes = 1; break;               // bin8, str8
    case 0xc5: case 0xda: len_bytes = 2; break;               // bin16, str16
    case 0xc6: case 0xdb: len_bytes = 4; break;               // bin32, str32
    case 0xc7: len_bytes = 1; break;                          // ext8
    case 0xc8: len_bytes = 2; break;                          // ext16
    case 0xc9: len_bytes = 4; break;                          // ext32
    case 0xdc: case 0xde: len_bytes = 2; break;               // array16, map16
    case 0xdd: case 0xdf: len_bytes = 4; break;               // array32, map32
    default: return DecodeError::Malformed;                   // unreachable: all bytes covered
  }
  if (avail < 1u + len_bytes) return DecodeError::Truncated;
  const std::uint64_t len = readBe(data + pos + 1, len_bytes);
  h.header_len = 1u + len_bytes;
  if (b == 0xdc || b == 0xdd) {
    h.container = true;
    h.children = len;
  } else if (b == 0xde || b == 0xdf) {
    h.container = true;
    h.children = 2u * len;  // len < 2^32, no overflow in 64 bits
  } else if (b >= 0xc7 && b <= 0xc9) {
    h.payload_len = len + 1u;  // ext: type byte + data
    h.header_len = 1u + len_bytes;
  } else {
    h.payload_len = len;
  }
  return DecodeError::None;
}

// Walk one complete value starting at `pos` without recursion: `todo[d]` counts the children still
// to read in the open container at depth d. Bounded: every step consumes ≥ 1 input byte.
// `early_limit` > 0 makes declared sizes beyond it fail fast as Oversized (stream framing).
DecodeError walkValue(const std::uint8_t* data, std::size_t n, std::size_t pos, unsigned max_depth,
                      std::size_t early_limit, std::size_t& end) noexcept {
  std::uint64_t todo[kMaxNestingDepth + 1];
  if (max_depth > kMaxNestingDepth) max_depth = kMaxNestingDepth;
  unsigned depth = 0;
  do {
    if (depth > 0) --todo[depth - 1];
    Header h;
    const DecodeError e = headerAt(data, n, pos, h);
    if (e != DecodeError::None) return e;
    if (early_limit > 0 && (h.payload_len > early_limit || h.children > early_limit))
      return DecodeError::Oversized;
    const std::size_t avail = n - pos;
    if (h.header_len > avail || h.payload_len > avail - h.header_len) return DecodeError::Truncated;
    pos += h.header_len + static_cast<std::size_t>(h.payload_len);
    if (h.container) {
      if (depth + 1 > max_depth) return DecodeError::TooDeep;
      if (h.children > 0) todo[depth++] = h.children;
    }
    while (depth > 0 && todo[depth - 1] == 0) --depth;
  } while (depth > 0);
  end = pos;
  return DecodeError::None;
}

}  // namespace

namespace msgpack {

std::uint64_t Reader::be(std::size_t at, unsigned bytes) const noexcept {
  return readBe(data_ + at, bytes);
}

Type Reader::peekType() const noexcept {
  if (atEnd()) return Type::Invalid;
  const std::uint8_t b = data_[pos_];
  if (b <= 0x7f || b >= 0xe0) return Type::Int;
  if (b <= 0x8f) return Type::Map;
  if (b <= 0x9f) return Type::Array;
  if (b <= 0xbf) return Type::Str;
  switch (b) {
    case 0xc0: return Type::Nil;
    case 0xc2: case 0xc3: return Type::Bool;
    case 0xc4: case 0xc5: case 0xc6: return Type::Bin;
    case 0xca: case 0xcb: return Type::Float;
    case 0xd9: case 0xda: case 0xdb: return Type::Str;
    case 0xdc: case 0xdd: return Type::Array;
    case 0xde: case 0xdf: return Type::Map;
    case 0xc1: return Type::Invalid;
    default: break;
  }
  if ((b >= 0xcc && b <= 0xd3)) return Type::Int;
  return Type::Ext;  // 0xc7..0xc9, 0xd4..0xd8
}

DecodeError Reader::readNil() noexcept {
  if (!has(1)) return DecodeError::Truncated;
  if (data_[pos_] != 0xc0) return DecodeError::WrongType;
  ++pos_;
  return DecodeError::None;
}

DecodeError Reader::readBool(bool& v) noexcept {
  if (!has(1)) return DecodeError::Truncated;
  const std::uint8_t b = data_[pos_];
  if (b != 0xc2 && b != 0xc3) return DecodeError::WrongType;
  v = b == 0xc3;
  ++pos_;
  return DecodeError::None;
}

DecodeError Reader::readContainerHeader(std::uint8_t fix, std::uint8_t tag16, std::uint8_t tag32,
                                        std::uint32_t& count) noexcept {
  if (!has(1)) return DecodeError::Truncated;
  const std::uint8_t b = data_[pos_];
  if (b >= fix && b <= fix + 0x0f) {
    count = b & 0x0fu;
    pos_ += 1;
  } else if (b == tag16) {
    if (!has(3)) return DecodeError::Truncated;
    count = static_cast<std::uint32_t>(be(pos_ + 1, 2));
    pos_ += 3;
  } else if (b == tag32) {
    if (!has(5)) return DecodeError::Truncated;
    count = static_cast<std::uint32_t>(be(pos_ + 1, 4));
    pos_ += 5;
  } else {
    return b == 0xc1 ? DecodeError::Malformed : DecodeError::WrongType;
  }
  return DecodeError::None;
}

DecodeError Reader::readMapHeader(std::uint32_t& count) noexcept {
  return readContainerHeader(0x80, 0xde, 0xdf, count);
}

DecodeError Reader::readArrayHeader(std::uint32_t& count) noexcept {
  return readContainerHeader(0x90, 0xdc, 0xdd, count);
}

DecodeError Reader::readInt(std::int64_t& v) noexcept {
  if (!has(1)) return DecodeError::Truncated;
  const std::uint8_t b = data_[pos_];
  if (b <= 0x7f) {
    v = b;
    pos_ += 1;
    return DecodeError::None;
  }
  if (b >= 0xe0) {
    v = static_cast<std::int64_t>(b) - 256;
    pos_ += 1;
    return DecodeError::None;
  }
  unsigned bytes = 0;
  bool is_signed = false;
  switch (b) {
    case 0xcc: bytes = 1; break;
    case 0xcd: bytes = 2; break;
    case 0xce: bytes = 4; break;
    case 0xcf: bytes = 8; break;
    case 0xd0: bytes = 1; is_signed = true; break;
    case 0xd1: bytes = 2; is_signed = true; break;
    case 0xd2: bytes = 4; is_signed = true; break;
    case 0xd3: bytes = 8; is_signed = true; break;
    default: return b == 0xc1 ? DecodeError::Malformed : DecodeError::WrongType;
  }
  if (!has(1u + bytes)) return DecodeError::Truncated;
  const std::uint64_t raw = be(pos_ + 1, bytes);
  if (is_signed) {
    // Sign-extend without relying on implementation-defined narrowing conversions.
    const unsigned bits = 8u * bytes;
    const std::uint64_t sign_bit = std::uint64_t{1} << (bits - 1);
    if (raw & sign_bit) {
      const std::uint64_t magnitude = (bits == 64 ? ~raw : (~raw & ((sign_bit << 1) - 1))) + 1u;
      // magnitude ≤ 2^63; −2^63 is representable.
      v = magnitude == (std::uint64_t{1} << 63) ? std::numeric_limits<std::int64_t>::min()
                                                 : -static_cast<std::int64_t>(magnitude);
    } else {
      v = static_cast<std::int64_t>(raw);
    }
  } else {
    if (raw > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      return DecodeError::OutOfRange;
    v = static_cast<std::int64_t>(raw);
  }
  pos_ += 1u + bytes;
  return DecodeError::None;
}

DecodeError Reader::readFloat(double& v) noexcept {
  if (!has(1)) return DecodeError::Truncated;
  const std::uint8_t b = data_[pos_];
  if (b == 0xca) {
    if (!has(5)) return DecodeError::Truncated;
    const auto bits = static_cast<std::uint32_t>(be(pos_ + 1, 4));
    float f;
    std::memcpy(&f, &bits, sizeof f);
    v = f;
    pos_ += 5;
    return DecodeError::None;
  }
  if (b == 0xcb) {
    if (!has(9)) return DecodeError::Truncated;
    const std::uint64_t bits = be(pos_ + 1, 8);
    std::memcpy(&v, &bits, sizeof v);
    pos_ += 9;
    return DecodeError::None;
  }
  return b == 0xc1 ? DecodeError::Malformed : DecodeError::WrongType;
}

DecodeError Reader::readNumber(double& v) noexcept {
  const Type t = peekType();
  if (t == Type::Float) {
    double d = 0.0;
    const std::size_t before = pos_;
    const DecodeError e = readFloat(d);
    if (e != DecodeError::None) return e;
    if (!std::isfinite(d)) {
      pos_ = before;
      return DecodeError::NonFinite;
    }
    v = d;
    return DecodeError::None;
  }
  if (t == Type::Int) {
    // uint64 above INT64_MAX is still a valid number here.
    if (data_[pos_] == 0xcf) {
      if (!has(9)) return DecodeError::Truncated;
      v = static_cast<double>(be(pos_ + 1, 8));
      pos_ += 9;
      return DecodeError::None;
    }
    std::int64_t i = 0;
    const DecodeError e = readInt(i);
    if (e != DecodeError::None) return e;
    v = static_cast<double>(i);
    return DecodeError::None;
  }
  if (atEnd()) return DecodeError::Truncated;
  return data_[pos_] == 0xc1 ? DecodeError::Malformed : DecodeError::WrongType;
}

DecodeError Reader::readString(const char*& s, std::uint32_t& len) noexcept {
  if (!has(1)) return DecodeError::Truncated;
  const std::uint8_t b = data_[pos_];
  std::size_t header = 1;
  std::uint64_t l = 0;
  if (b >= 0xa0 && b <= 0xbf) {
    l = b & 0x1fu;
  } else if (b == 0xd9 || b == 0xda || b == 0xdb) {
    const unsigned bytes = b == 0xd9 ? 1u : (b == 0xda ? 2u : 4u);
    if (!has(1u + bytes)) return DecodeError::Truncated;
    l = be(pos_ + 1, bytes);
    header = 1u + bytes;
  } else {
    return b == 0xc1 ? DecodeError::Malformed : DecodeError::WrongType;
  }
  if (remaining() - header < l) return DecodeError::Truncated;
  s = reinterpret_cast<const char*>(data_ + pos_ + header);
  len = static_cast<std::uint32_t>(l);
  pos_ += header + static_cast<std::size_t>(l);
  return DecodeError::None;
}

DecodeError Reader::skip(unsigned max_depth) noexcept {
  std::size_t end = pos_;
  const DecodeError e = walkValue(data_, n_, pos_, max_depth, 0, end);
  if (e == DecodeError::None) pos_ = end;
  return e;
}

// ---------------------------------------------------------------------------------------------
bool Writer::reserve(std::size_t k) noexcept {
  if (!ok_ || cap_ - pos_ < k) {
    ok_ = false;
    return false;
  }
  return true;
}

void Writer::putBe(std::uint64_t v, unsigned bytes) noexcept {
  for (unsigned i = bytes; i-- > 0;) put(static_cast<std::uint8_t>(v >> (8u * i)));
}

void Writer::nil() noexcept {
  if (reserve(1)) put(0xc0);
}

void Writer::boolean(bool v) noexcept {
  if (reserve(1)) put(v ? 0xc3 : 0xc2);
}

void Writer::mapHeader(std::uint32_t count) noexcept {
  if (count <= 15) {
    if (reserve(1)) put(static_cast<std::uint8_t>(0x80u | count));
  } else if (count <= 0xffff) {
    if (reserve(3)) { put(0xde); putBe(count, 2); }
  } else if (reserve(5)) {
    put(0xdf);
    putBe(count, 4);
  }
}

void Writer::arrayHeader(std::uint32_t count) noexcept {
  if (count <= 15) {
    if (reserve(1)) put(static_cast<std::uint8_t>(0x90u | count));
  } else if (count <= 0xffff) {
    if (reserve(3)) { put(0xdc); putBe(count, 2); }
  } else if (reserve(5)) {
    put(0xdd);
    putBe(count, 4);
  }
}

void Writer::uinteger(std::uint64_t v) noexcept {
  if (v <= 0x7f) {
    if (reserve(1)) put(static_cast<std::uint8_t>(v));
  } else if (v <= 0xff) {
    if (reserve(2)) { put(0xcc); putBe(v, 1); }
  } else if (v <= 0xffff) {
    if (reserve(3)) { put(0xcd); putBe(v, 2); }
  } else if (v <= 0xffffffffu) {
    if (reserve(5)) { put(0xce); putBe(v, 4); }
  } else if (reserve(9)) {
    put(0xcf);
    putBe(v, 8);
  }
}

void Writer::integer(std::int64_t v) noexcept {
  if (v >= 0) {
    uinteger(static_cast<std::uint64_t>(v));
    return;
  }
  // Two's complement bit pattern of v, written big-endian in the chosen width.
  const auto bits = static_cast<std::uint64_t>(v);
  if (v >= -32) {
    if (reserve(1)) put(static_cast<std::uint8_t>(bits & 0xffu));
  } else if (v >= -128) {
    if (reserve(2)) { put(0xd0); putBe(bits, 1); }
  } else if (v >= -32768) {
    if (reserve(3)) { put(0xd1); putBe(bits, 2); }
  } else if (v >= -2147483648LL) {
    if (reserve(5)) { put(0xd2); putBe(bits, 4); }
  } else if (reserve(9)) {
    put(0xd3);
    putBe(bits, 8);
  }
}

void Writer::float32(float v) noexcept {
  if (!reserve(5)) return;
  std::uint32_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  put(0xca);
  putBe(bits, 4);
}

void Writer::float64(double v) noexcept {
  if (!reserve(9)) return;
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  put(0xcb);
  putBe(bits, 8);
}

void Writer::string(const char* s, std::uint32_t len) noexcept {
  if (!s && len > 0) {
    ok_ = false;
    return;
  }
  std::size_t header = 1;
  if (len <= 31) {
    if (!reserve(1u + len)) return;
    put(static_cast<std::uint8_t>(0xa0u | len));
  } else {
    header = len <= 0xff ? 2 : (len <= 0xffff ? 3 : 5);
    if (!reserve(header + len)) return;
    if (len <= 0xff) { put(0xd9); putBe(len, 1); }
    else if (len <= 0xffff) { put(0xda); putBe(len, 2); }
    else { put(0xdb); putBe(len, 4); }
  }
  if (len > 0) std::memcpy(buf_ + pos_, s, len);
  pos_ += len;
}

void Writer::string(const char* s) noexcept {
  string(s, s ? static_cast<std::uint32_t>(std::strlen(s)) : 0u);
}

}  // namespace msgpack

FrameScan scanMessage(const std::uint8_t* data, std::size_t n) noexcept {
  if (!data || n == 0) return {0, DecodeError::None};
  const std::size_t window = n < kMaxPacketSize ? n : kMaxPacketSize;
  std::size_t end = 0;
  const DecodeError e = walkValue(data, window, 0, kMaxNestingDepth, kMaxPacketSize, end);
  if (e == DecodeError::None) return {end, DecodeError::None};
  if (e == DecodeError::Truncated)  // incomplete: wait for more, unless the window is full already
    return {0, n >= kMaxPacketSize ? DecodeError::Oversized : DecodeError::None};
  return {0, e};
}

}  // namespace naowalk::module
