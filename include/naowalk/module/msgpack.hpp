// naowalk::module — a small MessagePack reader/writer of our own, sized for LoLA packets.
//
// Why our own: LoLA packets are a fixed, shallow shape (one map of string keys → arrays of numbers
// or strings, src/module/README.md), they arrive every 12 ms on the real-time path, and they come from a
// socket, i.e. they are untrusted. A general library allocates, throws, or recurses; this code does
// none of that. Every read is bounds-checked against the caller's buffer, never reads past it, never
// recurses, and reports a typed `DecodeError` instead of crashing on any input.
//
// Reader: a cursor over `[data, data + n)`. Each typed read either succeeds and advances the
// cursor, or returns an error and leaves the cursor where it was. Supported encodings (spec 2.0):
//   nil, false/true, positive/negative fixint, uint8/16/32/64, int8/16/32/64, float32, float64,
//   fixstr/str8/str16/str32 (and the old-spec raw16/raw32, which share the str16/str32 bytes),
//   bin8/16/32 and ext (skipped only), fixarray/array16/array32, fixmap/map16/map32.
// 0xc1 (never used) is reported as `DecodeError::Malformed`.
//
// Writer: appends into a caller buffer of fixed capacity. If a write would not fit, nothing more is
// written and `ok()` turns false for good (so a sequence of writes needs one check at the end).
// Headers use the smallest form (fixarray ≤ 15, array16 ≤ 65535, ...), which is exactly what LoLA
// uses: fixarray for the short arrays, array16 for the 25-element joint arrays.
// Strings: fixstr for ≤ 31 bytes (every LoLA key and RobotConfig value), str8 for 32..255 — LoLA's
// "old spec compatibility mode" has no str8, which is why no LoLA packet carries a string > 31 bytes.
#pragma once

#include <cstddef>
#include <cstdint>

namespace naowalk::module {

/// Why a MessagePack object or a LoLA packet was rejected. `describe()` gives the message.
enum class DecodeError : std::uint8_t {
  None = 0,
  Truncated,      ///< the input ends inside an object (for a stream: wait for more bytes)
  Oversized,      ///< larger than kMaxPacketSize, or a declared length beyond it
  NotAMap,        ///< the top-level object of a packet is not a map
  WrongType,      ///< a value has a type the field cannot take (e.g. a string where a float belongs)
  WrongLength,    ///< an array's length differs from the LoLA length of its key
  DuplicateKey,   ///< a known key appears twice in one packet
  NonFinite,      ///< a NaN or infinite number
  TooDeep,        ///< nesting deeper than kMaxNestingDepth
  MissingKey,     ///< a key the packet must carry is absent
  Malformed,      ///< a byte that is not a MessagePack type (0xc1)
  OutOfRange,     ///< a number outside what its field can hold (float overflow, Status not 0..255)
  StringTooLong,  ///< a RobotConfig string longer than kRobotConfigStringMax
  TrailingBytes,  ///< bytes after the end of the packet's map (frame the stream with scanMessage)
  BufferTooSmall, ///< (encoders) the output buffer cannot hold the packet
};

/// A clear, static, human-readable message for an error ("ok" for None). Never null.
const char* describe(DecodeError e) noexcept;

/// Hard bound on one packet (LoLA's are 896 and 786 bytes).
constexpr std::size_t kMaxPacketSize = 4096;
/// Hard bound on container nesting (LoLA needs 2: map → array). The top-level object is depth 1.
constexpr unsigned kMaxNestingDepth = 8;

namespace msgpack {

/// The family of the next value, from its first byte.
enum class Type : std::uint8_t { Nil, Bool, Int, Float, Str, Bin, Array, Map, Ext, Invalid };

class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t n) noexcept : data_(data), n_(data ? n : 0) {}

  std::size_t position() const noexcept { return pos_; }
  std::size_t remaining() const noexcept { return n_ - pos_; }
  bool atEnd() const noexcept { return pos_ >= n_; }

  /// Type of the next value; Invalid at the end of input or on 0xc1.
  Type peekType() const noexcept;

  DecodeError readNil() noexcept;
  DecodeError readBool(bool& v) noexcept;
  DecodeError readMapHeader(std::uint32_t& count) noexcept;
  DecodeError readArrayHeader(std::uint32_t& count) noexcept;
  /// Any signed or unsigned integer form; uint64 values above INT64_MAX → OutOfRange.
  DecodeError readInt(std::int64_t& v) noexcept;
  /// float32 or float64 (not integers), NaN/inf allowed here — policy is the caller's.
  DecodeError readFloat(double& v) noexcept;
  /// float32, float64 or any integer form, as a double. NaN/inf → NonFinite.
  DecodeError readNumber(double& v) noexcept;
  /// fixstr/str8/str16/str32: a view into the input buffer (not NUL-terminated).
  DecodeError readString(const char*& s, std::uint32_t& len) noexcept;
  /// Skip one complete value of any type, containers included, at most `max_depth` levels deep
  /// (iterative, no recursion). On error the cursor is left where it was.
  DecodeError skip(unsigned max_depth = kMaxNestingDepth) noexcept;

 private:
  bool has(std::size_t k) const noexcept { return n_ - pos_ >= k; }
  std::uint64_t be(std::size_t at, unsigned bytes) const noexcept;
  /// Map and array headers share one layout: a fix form (count in the low 4 bits of `fix`..`fix`+15), a
  /// 16-bit form (`tag16`) and a 32-bit form (`tag32`).
  DecodeError readContainerHeader(std::uint8_t fix, std::uint8_t tag16, std::uint8_t tag32,
                                  std::uint32_t& count) noexcept;

  const std::uint8_t* data_;
  std::size_t n_;
  std::size_t pos_ = 0;
};

class Writer {
 public:
  Writer(std::uint8_t* buf, std::size_t capacity) noexcept : buf_(buf), cap_(buf ? capacity : 0) {}

  bool ok() const noexcept { return ok_; }
  std::size_t size() const noexcept { return pos_; }

  void nil() noexcept;
  void boolean(bool v) noexcept;
  void mapHeader(std::uint32_t count) noexcept;
  void arrayHeader(std::uint32_t count) noexcept;
  void uinteger(std::uint64_t v) noexcept;  ///< smallest form: positive fixint, uint8..uint64
  void integer(std::int64_t v) noexcept;    ///< smallest form; non-negative values as uinteger
  void float32(float v) noexcept;           ///< always 0xca + 4 bytes (LoLA's encoding)
  void float64(double v) noexcept;          ///< always 0xcb + 8 bytes
  void string(const char* s, std::uint32_t len) noexcept;  ///< fixstr / str8 / str16 / str32
  void string(const char* s) noexcept;                     ///< NUL-terminated

 private:
  bool reserve(std::size_t k) noexcept;
  void put(std::uint8_t b) noexcept { buf_[pos_++] = b; }
  void putBe(std::uint64_t v, unsigned bytes) noexcept;

  std::uint8_t* buf_;
  std::size_t cap_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace msgpack

/// Result of `scanMessage`: `length` > 0 → one complete object of that many bytes starts the
/// input; `length` == 0 and `error` == None → incomplete, read more bytes; otherwise `error`.
struct FrameScan {
  std::size_t length;
  DecodeError error;
};

/// Stream framing: the length of the complete MessagePack object at the start of `data`.
/// Looks at no more than kMaxPacketSize bytes; an object that does not end within them (or declares
/// a string/bin longer than that) is Oversized; nesting beyond kMaxNestingDepth is TooDeep; 0xc1 is
/// Malformed. Bounded work (≤ one step per input byte), allocation-free.
FrameScan scanMessage(const std::uint8_t* data, std::size_t n) noexcept;

}  // namespace naowalk::module
