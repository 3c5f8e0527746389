// The motor controller's firmware (docs/firmware.md): the portable controller library on a
// Cortex-M3 board. The main loop hands the host's bytes to the controller as they come, and
// every 10 ms of the tick runs its cycle (watchdog, ramps, moves), the drivers' cycle and a
// telemetry frame; the chip's watchdog is fed only from here, so a hung loop resets the chip
// with the motors off.
#include "board.hpp"

namespace {

constexpr uint32_t kControlPeriodMs = 10;
constexpr size_t kTelemetryRoom = 2 * planegrip::link::kMaxEncoded;

}  // namespace

int main() {
  using namespace planegrip;
  firmware::BoardInit();
  static controller::Controller controller(&firmware::BoardDrivers(),
                                           controller::DefaultControllerConfig());
  uint32_t next = firmware::Millis();
  for (;;) {
    uint8_t in[64];
    for (size_t n; (n = firmware::HostRead(in, sizeof in)) > 0;) {
      controller.Receive(in, n, firmware::Millis());
    }
    const uint32_t now = firmware::Millis();
    if (static_cast<int32_t>(now - next) >= 0) {
      next += kControlPeriodMs;
      if (static_cast<int32_t>(now - next) > 0) next = now + kControlPeriodMs;  // no bursts
      controller.Tick(now);
      firmware::BoardCycle(now);
      // Telemetry streams, the latest wins: none is queued behind a UART that cannot send
      // (a pty nobody reads), so the acknowledgements never wait behind stale frames.
      if (firmware::HostWriteSpace() >= kTelemetryRoom) controller.QueueTelemetry(now);
      // Only what the transmit ring takes: the rest stays queued in the controller, whole
      // frames (a UART that cannot send, as a pty nobody reads, never cuts a frame).
      uint8_t out[128];
      for (size_t room, n;
           (room = firmware::HostWriteSpace()) > 0 &&
           (n = controller.Transmit(out, room < sizeof out ? room : sizeof out)) > 0;) {
        firmware::HostWrite(out, n);
      }
      firmware::WatchdogFeed();
    }
    firmware::WaitForInterrupt();
  }
}
