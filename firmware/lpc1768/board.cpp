// The paper's microcontroller: the mbed LPC1768 (NXP LPC1768, Cortex-M3, 12 MHz crystal run
// at 100 MHz, 512 kB flash, 32 kB local RAM). Register addresses and sequences from NXP's
// UM10360 (LPC17xx user manual). UART0 (P0.2 TXD0, P0.3 RXD0) is the host's link: on the
// mbed it is the USB serial port of the interface chip. The joint servos and the tracks'
// motor drivers are the builder's to wire (docs/firmware.md, "What a builder wires"): until
// then the drivers below hold their outputs off and report the commanded state.
#include "../board.hpp"
#include "../cortex_m3.hpp"
#include "../ring_buffer.hpp"
#include "../startup.hpp"

namespace planegrip::firmware {
namespace {

using m3::Reg;

constexpr uint32_t kCoreHz = 100000000;
// System control (UM10360 ch. 3, 4): oscillator, PLL0, CPU clock divider, flash timing,
// peripheral clocks and power.
constexpr uint32_t kScs = 0x400FC1A0, kClkSrcSel = 0x400FC10C, kPll0Con = 0x400FC080,
                   kPll0Cfg = 0x400FC084, kPll0Stat = 0x400FC088, kPll0Feed = 0x400FC08C,
                   kCclkCfg = 0x400FC104, kFlashCfg = 0x400FC000, kPconp = 0x400FC0C4;
// Pins (ch. 8, 9): function select and GPIO port 2 (the motor drivers' enable on P2.4).
constexpr uint32_t kPinSel0 = 0x4002C000, kFio2Dir = 0x2009C040, kFio2Clr = 0x2009C05C;
constexpr uint32_t kMotorEnable = 1u << 4;
// UART0 (ch. 14): receive/transmit/divisor latch, interrupt enable, FIFO control, line
// control and status, fractional divider. PCLK = CCLK / 4 = 25 MHz.
constexpr uint32_t kU0 = 0x4000C000, kU0Rbr = kU0 + 0x00, kU0Thr = kU0 + 0x00, kU0Dll = kU0 + 0x00,
                   kU0Dlm = kU0 + 0x04, kU0Ier = kU0 + 0x04, kU0Iir = kU0 + 0x08,
                   kU0Fcr = kU0 + 0x08, kU0Lcr = kU0 + 0x0C, kU0Lsr = kU0 + 0x14,
                   kU0Fdr = kU0 + 0x28;
constexpr unsigned kUart0Irq = 5;
// The watchdog (ch. 28): mode, timeout, feed, clock select (the 4 MHz IRC, divided by 4).
constexpr uint32_t kWdMod = 0x40000000, kWdTc = 0x40000004, kWdFeed = 0x40000008,
                   kWdClkSel = 0x40000010;

RingBuffer<1024> g_rx;
RingBuffer<2048> g_tx;

void Feed(uint32_t feed_register) {
  Reg(feed_register) = 0xAA;
  Reg(feed_register) = 0x55;
}

// 12 MHz crystal -> PLL0 (M = 50, N = 3: 400 MHz) -> divided by 4: 100 MHz (UM10360 4.5.13).
void StartClocks() {
  Reg(kScs) = 0x20;  // the main oscillator, 1-20 MHz range
  while (!(Reg(kScs) & 0x40)) {
  }
  Reg(kClkSrcSel) = 1;  // PLL0 from the main oscillator
  Reg(kPll0Cfg) = (50 - 1) | ((3 - 1) << 16);
  Feed(kPll0Feed);
  Reg(kPll0Con) = 1;  // enable
  Feed(kPll0Feed);
  while (!(Reg(kPll0Stat) & (1u << 26))) {  // locked
  }
  Reg(kCclkCfg) = 4 - 1;
  Reg(kFlashCfg) = (Reg(kFlashCfg) & 0xFFF) | (4u << 12);  // 5 clocks: up to 100 MHz
  Reg(kPll0Con) = 3;                                       // enable and connect
  Feed(kPll0Feed);
}

// 460800 baud from PCLK 25 MHz: divisor 3 with the fractional divider 1 + 2/15 (0.3 % off).
void StartUart0() {
  Reg(kPconp) |= 1u << 3;
  Reg(kPinSel0) = (Reg(kPinSel0) & ~0xF0u) | 0x50u;  // P0.2 TXD0, P0.3 RXD0
  Reg(kU0Lcr) = 0x83;                                // 8N1, divisor latch open
  Reg(kU0Dll) = 3;
  Reg(kU0Dlm) = 0;
  Reg(kU0Fdr) = (15u << 4) | 2u;
  Reg(kU0Lcr) = 0x03;
  Reg(kU0Fcr) = 0x07;  // FIFOs on and cleared, receive interrupt at 1 byte
  Reg(kU0Ier) = 0x03;  // receive data and transmit holding register empty
  m3::EnableIrq(kUart0Irq);
}

void Drain() {
  uint8_t b;
  // The transmit holding register empty: the FIFO takes 16.
  if (!(Reg(kU0Lsr) & 0x20)) return;
  for (int i = 0; i < 16 && g_tx.Pop(&b); ++i) Reg(kU0Thr) = b;
}

// The drivers until the builder's are wired: outputs off (the enable low), the commanded
// joints reported as measured, odometry from the commanded track speeds.
class Lpc1768Drivers final : public controller::Hardware {
 public:
  void SetJointTargets(const int16_t target[link::kJoints]) override {
    for (int j = 0; j < link::kJoints; ++j) joints_[j] = target[j];
  }
  void SetBaseVelocity(int16_t forward_mm_s, int16_t yaw_mrad_s) override {
    forward_ = forward_mm_s, yaw_ = yaw_mrad_s;
  }
  void StartMove(const link::Move&) override { moving_ = false; }  // no tracks wired yet
  bool MoveActive() override { return moving_; }
  void StopMove() override { moving_ = false; }
  void ReadJoints(int16_t position[link::kJoints], int16_t effort[link::kJoints]) override {
    for (int j = 0; j < link::kJoints; ++j) position[j] = joints_[j], effort[j] = 0;
  }
  void ReadOdometry(int32_t* x_um, int32_t* y_um, int32_t* yaw_urad) override {
    *x_um = x_um_, *y_um = 0, *yaw_urad = 0;
  }
  void Cycle() { x_um_ += forward_ * 10; }  // mm/s over 10 ms, in um

 private:
  int16_t joints_[link::kJoints] = {};
  int16_t forward_ = 0, yaw_ = 0;
  int32_t x_um_ = 0;
  bool moving_ = false;
};

Lpc1768Drivers g_drivers;

}  // namespace

void BoardInit() {
  // Motors safe first: the drivers' enable an output, low (at reset every pin is an input,
  // and the driver boards' pull-downs keep them off until here).
  Reg(kFio2Clr) = kMotorEnable;
  Reg(kFio2Dir) |= kMotorEnable;
  StartClocks();
  StartUart0();
  Reg(kWdClkSel) = 0;   // the IRC: 4 MHz / 4 = 1 MHz
  Reg(kWdTc) = 500000;  // 500 ms unfed: reset
  Reg(kWdMod) = 0x3;    // enable, reset on timeout
  Feed(kWdFeed);
  m3::StartMillisecondTick(kCoreHz);
  m3::EnableInterrupts();
}

size_t HostRead(uint8_t* out, size_t capacity) {
  size_t n = 0;
  while (n < capacity && g_rx.Pop(&out[n])) ++n;
  return n;
}

bool HostWrite(const uint8_t* data, size_t n) {
  if (g_tx.space() < n) return false;  // all or nothing: a frame is never cut
  for (size_t i = 0; i < n; ++i) g_tx.Push(data[i]);
  m3::DisableInterrupts();
  Drain();
  m3::EnableInterrupts();
  return true;
}

size_t HostWriteSpace() { return g_tx.space(); }

controller::Hardware& BoardDrivers() { return g_drivers; }
void BoardCycle(uint32_t) { g_drivers.Cycle(); }

void WatchdogFeed() {
  m3::DisableInterrupts();  // the feed sequence must not be split (UM10360 28.4.3)
  Feed(kWdFeed);
  m3::EnableInterrupts();
}

void WaitForInterrupt() { m3::Wfi(); }

}  // namespace planegrip::firmware

extern "C" {
void Uart0_Handler() {
  using planegrip::firmware::m3::Reg;
  const uint32_t iir = Reg(planegrip::firmware::kU0Iir);  // reading it clears the TX interrupt
  (void)iir;
  while (Reg(planegrip::firmware::kU0Lsr) & 0x01) {
    planegrip::firmware::g_rx.Push(static_cast<uint8_t>(Reg(planegrip::firmware::kU0Rbr)));
  }
  planegrip::firmware::Drain();
}

// The vector table (UM10360 table 50): the initial stack, the core's exceptions, then the
// chip's 35 interrupts (UART0 is 5). The boot ROM checks that the first eight words sum to
// zero: the linker does not, so the flashing tool (or `make firmware-check`) writes word 7.
__attribute__((section(".vectors"), used)) void (*const g_vectors[16 + 35])() = {
    reinterpret_cast<void (*)()>(&__stack_top__),
    Reset_Handler,
    Default_Handler,  // NMI
    Default_Handler,  // hard fault
    Default_Handler,  // memory management
    Default_Handler,  // bus fault
    Default_Handler,  // usage fault
    nullptr,          // the boot ROM's checksum
    nullptr,
    nullptr,
    nullptr,
    Default_Handler,  // SVCall
    Default_Handler,  // debug monitor
    nullptr,
    Default_Handler,  // PendSV
    SysTick_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,  // 0-4
    Uart0_Handler,    // 5
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,  // 6-10
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
};
}
