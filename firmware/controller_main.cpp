// The firmware's shape, for make firmware-check: the portable controller library on a
// Cortex-M3 with stub drivers (the real firmware replaces them with the LPC1768's PWM, ADC,
// encoders and UART). It is compiled and linked to measure code and RAM; it is not run.
#include "planegrip/controller/controller.hpp"

namespace {

class StubDrivers : public planegrip::controller::Hardware {
 public:
  void SetJointTargets(const int16_t target[planegrip::link::kJoints]) override {
    for (int j = 0; j < planegrip::link::kJoints; ++j) pwm_[j] = target[j];
  }
  void SetBaseVelocity(int16_t forward, int16_t yaw) override { tracks_ = forward + yaw; }
  void StartMove(const planegrip::link::Move& m) override { moving_ = m.distance_um != 0; }
  bool MoveActive() override { return moving_; }
  void StopMove() override { moving_ = false; }
  void ReadJoints(int16_t p[planegrip::link::kJoints], int16_t e[planegrip::link::kJoints]) override {
    for (int j = 0; j < planegrip::link::kJoints; ++j) p[j] = pwm_[j], e[j] = 0;
  }
  void ReadOdometry(int32_t* x, int32_t* y, int32_t* yaw) override { *x = tracks_, *y = 0, *yaw = 0; }

 private:
  volatile int16_t pwm_[planegrip::link::kJoints] = {};
  volatile int32_t tracks_ = 0;
  bool moving_ = false;
};

StubDrivers drivers;
volatile uint8_t uart_rx[64], uart_tx[256];
volatile uint32_t ticks_ms;

}  // namespace

int main() {
  static planegrip::controller::Controller controller(&drivers,
                                                      planegrip::controller::DefaultControllerConfig());
  for (;;) {
    uint8_t rx[64];
    for (int i = 0; i < 64; ++i) rx[i] = uart_rx[i];
    controller.Receive(rx, sizeof rx, ticks_ms);
    controller.Tick(ticks_ms);
    controller.QueueTelemetry(ticks_ms);
    uint8_t tx[256];
    const size_t n = controller.Transmit(tx, sizeof tx);
    for (size_t i = 0; i < n; ++i) uart_tx[i] = tx[i];
  }
}
