#include "planegrip/link/frame.hpp"

namespace planegrip::link {
namespace {

// CRC-32 four bits at a time: 16 words of table, small enough for any microcontroller.
constexpr uint32_t kCrcNibble[16] = {
    0x00000000, 0x1DB71064, 0x3B6E20C8, 0x26D930AC, 0x76DC4190, 0x6B6B51F4, 0x4DB26158, 0x5005713C,
    0xEDB88320, 0xF00F9344, 0xD6D6A3E8, 0xCB61B38C, 0x9B64C2B0, 0x86D3D2D4, 0xA00AE278, 0xBDBDF21C};

void PutU32(uint32_t v, uint8_t* out) {
  for (int i = 0; i < 4; ++i) out[i] = static_cast<uint8_t>(v >> (8 * i));
}

uint32_t GetU32(const uint8_t* in) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<uint32_t>(in[i]) << (8 * i);
  return v;
}

}  // namespace

uint32_t Crc32(const uint8_t* data, size_t n) {
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    crc = (crc >> 4) ^ kCrcNibble[crc & 0x0F];
    crc = (crc >> 4) ^ kCrcNibble[crc & 0x0F];
  }
  return crc ^ 0xFFFFFFFFu;
}

size_t CobsEncode(const uint8_t* in, size_t n, uint8_t* out, size_t capacity) {
  if (capacity < n + n / 254 + 1) return 0;
  size_t code_at = 0, o = 1;
  uint8_t code = 1;
  for (size_t i = 0; i < n; ++i) {
    if (in[i] == 0) {
      out[code_at] = code;
      code_at = o++;
      code = 1;
      continue;
    }
    out[o++] = in[i];
    if (++code == 0xFF) {
      out[code_at] = code;
      code_at = o++;
      code = 1;
    }
  }
  out[code_at] = code;
  return o;
}

size_t CobsDecode(const uint8_t* in, size_t n, uint8_t* out, size_t capacity) {
  size_t i = 0, o = 0;
  while (i < n) {
    const uint8_t code = in[i++];
    if (code == 0 || i + code - 1 > n) return 0;
    for (uint8_t k = 1; k < code; ++k) {
      if (in[i] == 0 || o >= capacity) return 0;
      out[o++] = in[i++];
    }
    // A code below 0xFF stands for a zero, except after the last group.
    if (code != 0xFF && i < n) {
      if (o >= capacity) return 0;
      out[o++] = 0;
    }
  }
  return o;
}

size_t EncodeFrame(uint8_t type, uint8_t seq, const uint8_t* body, size_t body_length, uint8_t* out,
                   size_t capacity) {
  if (body_length > kMaxBody) return 0;
  uint8_t raw[kMaxRaw];
  raw[0] = type;
  raw[1] = seq;
  for (size_t i = 0; i < body_length; ++i) raw[2 + i] = body[i];
  PutU32(Crc32(raw, 2 + body_length), raw + 2 + body_length);
  if (capacity == 0) return 0;
  const size_t encoded = CobsEncode(raw, 2 + body_length + 4, out, capacity - 1);
  if (encoded == 0) return 0;
  out[encoded] = 0x00;
  return encoded + 1;
}

bool FrameDecoder::Push(uint8_t byte, Frame* frame) {
  if (byte != 0x00) {
    if (length_ >= kMaxEncoded) {
      overflowed_ = true;  // discard up to the next delimiter
    } else {
      block_[length_++] = byte;
    }
    return false;
  }
  const bool ok = Finish(frame);
  length_ = 0;
  overflowed_ = false;
  return ok;
}

void FrameDecoder::Drop(FrameError error) {
  last_error_ = error;
  switch (error) {
    case FrameError::kTooLong:
      ++counters_.too_long;
      break;
    case FrameError::kBadCobs:
      ++counters_.bad_cobs;
      break;
    case FrameError::kTooShort:
      ++counters_.too_short;
      break;
    case FrameError::kBadCrc:
      ++counters_.bad_crc;
      break;
    case FrameError::kBadLength:
      ++counters_.bad_length;
      break;
    case FrameError::kNone:
      break;
  }
}

bool FrameDecoder::Finish(Frame* frame) {
  if (length_ == 0 && !overflowed_) return false;  // back-to-back delimiters: idle line
  if (overflowed_) {
    Drop(FrameError::kTooLong);
    return false;
  }
  const size_t n = CobsDecode(block_, length_, raw_, sizeof raw_);
  if (n == 0) {
    Drop(FrameError::kBadCobs);
    return false;
  }
  if (n < 2 + 4) {
    Drop(FrameError::kTooShort);
    return false;
  }
  if (Crc32(raw_, n - 4) != GetU32(raw_ + n - 4)) {
    Drop(FrameError::kBadCrc);
    return false;
  }
  const int expected = body_length_of_(raw_[0]);
  if (expected < 0 || static_cast<size_t>(expected) != n - 6) {
    Drop(FrameError::kBadLength);
    return false;
  }
  frame->type = raw_[0];
  frame->seq = raw_[1];
  frame->body = raw_ + 2;
  frame->body_length = n - 6;
  last_error_ = FrameError::kNone;
  ++counters_.frames;
  return true;
}

}  // namespace planegrip::link
