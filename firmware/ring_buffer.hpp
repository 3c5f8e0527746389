#pragma once

// A lock-free ring of bytes between one producer and one consumer: an interrupt handler and
// the main loop (a UART's receive and transmit). Indices only grow (mod 2^32); the capacity
// is a power of two. On a Cortex-M3 the 32-bit atomics are plain loads and stores with
// barriers: no lock, no interrupts disabled.

#include <atomic>
#include <cstddef>
#include <cstdint>

namespace planegrip::firmware {

template <size_t N>
class RingBuffer {
  static_assert(N >= 2 && (N & (N - 1)) == 0, "the capacity is a power of two");

 public:
  /// Producer: false (and nothing stored) when full.
  bool Push(uint8_t b) {
    const uint32_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) == N) return false;
    data_[head % N] = b;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  /// Consumer: false when empty.
  bool Pop(uint8_t* b) {
    const uint32_t tail = tail_.load(std::memory_order_relaxed);
    if (head_.load(std::memory_order_acquire) == tail) return false;
    *b = data_[tail % N];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  size_t size() const {
    return head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire);
  }
  static constexpr size_t capacity() { return N; }
  size_t space() const { return N - size(); }

 private:
  std::atomic<uint32_t> head_{0}, tail_{0};
  uint8_t data_[N] = {};
};

}  // namespace planegrip::firmware
