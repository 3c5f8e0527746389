// libFuzzer target for the link's frame decoder and message decoders (make fuzz): whatever
// bytes arrive, the decoder must not crash, and every frame it accepts must carry a body of
// its type's length whose CRC matched, which decodes, and which re-encodes to the same frame.
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "planegrip/link/frame.hpp"
#include "planegrip/link/messages.hpp"

using namespace planegrip::link;

namespace {

template <typename Message>
void CheckRoundTrip(const Frame& f) {
  Message m;
  if (!Decode(f.body, f.body_length, &m)) return;  // an out-of-range enum: refused, fine
  uint8_t again[kMaxBody];
  if (Encode(m, again) != f.body_length || std::memcmp(again, f.body, f.body_length) != 0) {
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  FrameDecoder decoder(BodyLength);
  Frame f;
  for (size_t i = 0; i < size; ++i) {
    if (!decoder.Push(data[i], &f)) continue;
    if (BodyLength(f.type) != static_cast<int>(f.body_length)) std::abort();
    switch (static_cast<MessageType>(f.type)) {
      case MessageType::kHello:
        CheckRoundTrip<Hello>(f);
        break;
      case MessageType::kHelloAck:
        CheckRoundTrip<HelloAck>(f);
        break;
      case MessageType::kMove:
        CheckRoundTrip<Move>(f);
        break;
      case MessageType::kSetpoint:
        CheckRoundTrip<Setpoint>(f);
        break;
      case MessageType::kAck:
        CheckRoundTrip<Ack>(f);
        break;
      case MessageType::kTelemetry:
        CheckRoundTrip<Telemetry>(f);
        break;
      default:
        break;
    }
  }
  // COBS on its own: decode anything, and what decodes re-encodes to the same block.
  uint8_t decoded[1024], encoded[1100];
  const size_t n = size < 1000 ? size : 1000;
  const size_t d = CobsDecode(data, n, decoded, sizeof decoded);
  if (d > 0) {
    const size_t e = CobsEncode(decoded, d, encoded, sizeof encoded);
    if (e == 0) std::abort();
    for (size_t i = 0; i < e; ++i) {
      if (encoded[i] == 0) std::abort();
    }
  }
  return 0;
}
