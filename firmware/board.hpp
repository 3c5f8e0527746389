#pragma once

// What the firmware needs of its board (docs/firmware.md): each board (lpc1768/ for the
// paper's mbed LPC1768, mps2_an385/ for the Cortex-M3 board QEMU emulates) implements these
// over its own registers. Interrupts move the UART's bytes through lock-free rings; the main
// loop (firmware.cpp) runs the controller every 10 ms of the 1 ms tick.

#include <cstddef>
#include <cstdint>

#include "planegrip/controller/controller.hpp"

namespace planegrip::firmware {

/// Clocks, the host's UART, the 1 ms tick, the chip's watchdog; the motor drivers' outputs
/// safe (off) before anything else. Interrupts on at the end.
void BoardInit();
/// Milliseconds since BoardInit (the tick interrupt's count; wraps after 49 days).
uint32_t Millis();
/// Bytes the host sent, up to `capacity`; 0 when none waits.
size_t HostRead(uint8_t* out, size_t capacity);
/// Queues bytes for the host, all of them or (when they do not fit) none; false then.
bool HostWrite(const uint8_t* data, size_t n);
/// How many bytes HostWrite takes now.
size_t HostWriteSpace();
/// The motor and sensor drivers behind the controller's interface.
controller::Hardware& BoardDrivers();
/// Once per control cycle, after the controller's Tick: the drivers' own work (the plant
/// link's exchange in emulation).
void BoardCycle(uint32_t now_ms);
/// Feeds the chip's watchdog: a firmware that stops calling this is reset, motors off.
void WatchdogFeed();
/// Sleeps until the next interrupt.
void WaitForInterrupt();

}  // namespace planegrip::firmware
