#pragma once

// The wire framing of planegrip's serial link (docs/protocol.md): a frame is
//   type (1 byte) | seq (1 byte) | body (fixed length per type) | CRC-32 of the above (4, LE)
// COBS-encoded and ended by a 0x00 byte. Portable: fixed-width types, no heap, no exceptions,
// no OS calls, so that a microcontroller build can use it.

#include <cstddef>
#include <cstdint>

namespace planegrip::link {

/// The longest body of any message, and the longest frame on the wire (type, seq, body and
/// CRC, COBS-encoded, with its 0x00 delimiter).
constexpr size_t kMaxBody = 120;
constexpr size_t kMaxRaw = 2 + kMaxBody + 4;
constexpr size_t kMaxEncoded = kMaxRaw + kMaxRaw / 254 + 1 + 1;

/// CRC-32 (IEEE 802.3: reflected polynomial 0xEDB88320, initial value and final XOR
/// 0xFFFFFFFF), of `n` bytes; Crc32("123456789") == 0xCBF43926.
uint32_t Crc32(const uint8_t* data, size_t n);

/// COBS-encodes `n` bytes into `out` (no delimiter): at most n + n / 254 + 1 bytes. Returns
/// the encoded length, or 0 when `capacity` is too small.
size_t CobsEncode(const uint8_t* in, size_t n, uint8_t* out, size_t capacity);

/// Decodes a COBS block (without its delimiter) into `out`. Returns the decoded length, or 0
/// when the block is not valid COBS (a zero byte, a code past the end) or `capacity` is too
/// small.
size_t CobsDecode(const uint8_t* in, size_t n, uint8_t* out, size_t capacity);

/// Writes one frame (type, seq, body, CRC; COBS; delimiter) into `out`. Returns its length, or
/// 0 when `body_length` exceeds kMaxBody or `capacity` is too small.
size_t EncodeFrame(uint8_t type, uint8_t seq, const uint8_t* body, size_t body_length, uint8_t* out,
                   size_t capacity);

/// A decoded frame: a view into the decoder's buffer, valid until the next Push().
struct Frame {
  uint8_t type = 0;
  uint8_t seq = 0;
  const uint8_t* body = nullptr;
  size_t body_length = 0;
};

/// Why the decoder dropped a frame.
enum class FrameError : uint8_t {
  kNone,
  kTooLong,    ///< more than kMaxEncoded bytes before a delimiter
  kBadCobs,    ///< not valid COBS
  kTooShort,   ///< fewer than type, seq and CRC
  kBadCrc,     ///< the CRC does not match
  kBadLength,  ///< the body's length is not its type's (checked by the caller's table)
};

/// What the decoder has seen, for the link's counters.
struct FrameCounters {
  uint32_t frames = 0;  ///< valid frames
  uint32_t too_long = 0, bad_cobs = 0, too_short = 0, bad_crc = 0, bad_length = 0;
  uint32_t dropped() const { return too_long + bad_cobs + too_short + bad_crc + bad_length; }
};

/// Reassembles frames from a byte stream. Bytes up to the next 0x00 form a block; a block
/// that is too long is discarded up to the next delimiter (resynchronising on it).
/// `body_length_of(type)` gives each type's body length, or -1 for an unknown type.
class FrameDecoder {
 public:
  using BodyLengthOf = int (*)(uint8_t type);
  explicit FrameDecoder(BodyLengthOf body_length_of) : body_length_of_(body_length_of) {}

  /// Feeds one byte. Returns true when it completed a valid frame, then in `*frame`.
  bool Push(uint8_t byte, Frame* frame);

  FrameError last_error() const { return last_error_; }
  const FrameCounters& counters() const { return counters_; }

 private:
  bool Finish(Frame* frame);
  void Drop(FrameError error);

  BodyLengthOf body_length_of_;
  uint8_t block_[kMaxEncoded];
  uint8_t raw_[kMaxRaw];
  size_t length_ = 0;
  bool overflowed_ = false;
  FrameError last_error_ = FrameError::kNone;
  FrameCounters counters_;
};

}  // namespace planegrip::link
