// The board QEMU emulates (`qemu-system-arm -M mps2-an385`: Arm's MPS2 with the AN385
// Cortex-M3 image, 25 MHz): hardware in the loop (docs/firmware.md). UART0 is the host's
// link; UART1 the plant link, whose other end is the simulator (`planegrip emulator
// --plant`), so the drivers are PlantDrivers. Registers from Arm's CMSDK (DDI 0479): the
// APB UART and the APB watchdog.
#include "../board.hpp"
#include "../cortex_m3.hpp"
#include "../plant_drivers.hpp"
#include "../ring_buffer.hpp"
#include "../startup.hpp"

namespace planegrip::firmware {
namespace {

using m3::Reg;

constexpr uint32_t kCoreHz = 25000000;
// CMSDK APB UART: data, state (bit 0 TX full, bit 1 RX full), control (TX/RX enable,
// TX/RX interrupt enable), interrupt status/clear (bit 0 TX, bit 1 RX), baud divider.
constexpr uint32_t kUart0 = 0x40004000, kUart1 = 0x40005000;
constexpr uint32_t kData = 0x0, kState = 0x4, kCtrl = 0x8, kIntClear = 0xC, kBaudDiv = 0x10;
constexpr uint32_t kTxFull = 1, kRxFull = 2;
constexpr uint32_t kTxEn = 1, kRxEn = 2, kTxInt = 4, kRxInt = 8;
// Interrupts on AN385: UART0 RX 0, TX 1; UART1 RX 2, TX 3.
constexpr unsigned kUart0RxIrq = 0, kUart0TxIrq = 1, kUart1RxIrq = 2, kUart1TxIrq = 3;
// CMSDK APB watchdog: load, control (bit 0 interrupt, bit 1 reset), interrupt clear (which
// reloads), lock. It counts down from LOAD; the first time it reaches 0 it interrupts (NMI
// here), the second time, unfed, it resets the chip.
constexpr uint32_t kWdog = 0x40008000, kWdogLoad = 0x0, kWdogCtrl = 0x8, kWdogIntClr = 0xC,
                   kWdogLock = 0xC00, kWdogUnlock = 0x1ACCE551;

// One UART: its rings, filled and drained by its interrupts.
struct Uart {
  uint32_t base;
  RingBuffer<1024> rx;
  RingBuffer<2048> tx;

  void Init() {
    Reg(base + kBaudDiv) = kCoreHz / 115200;  // QEMU ignores it, a real CMSDK UART does not
    Reg(base + kCtrl) = kTxEn | kRxEn | kRxInt;
  }
  void OnRx() {
    Reg(base + kIntClear) = kRxFull;
    while (Reg(base + kState) & kRxFull) rx.Push(static_cast<uint8_t>(Reg(base + kData)));
  }
  // Moves queued bytes into the UART while it takes them; the TX interrupt brings the rest.
  void Drain() {
    uint8_t b;
    while (!(Reg(base + kState) & kTxFull) && tx.Pop(&b)) Reg(base + kData) = b;
    Reg(base + kCtrl) =
        tx.size() > 0 ? (kTxEn | kRxEn | kRxInt | kTxInt) : (kTxEn | kRxEn | kRxInt);
  }
  void OnTx() {
    Reg(base + kIntClear) = 1;
    Drain();
  }
  bool Write(const uint8_t* data, size_t n) {
    if (tx.space() < n) return false;  // all or nothing: a frame is never cut
    for (size_t i = 0; i < n; ++i) tx.Push(data[i]);
    m3::DisableInterrupts();  // the TX interrupt drains too: one at a time
    Drain();
    m3::EnableInterrupts();
    return true;
  }
  size_t Read(uint8_t* out, size_t capacity) {
    size_t n = 0;
    while (n < capacity && rx.Pop(&out[n])) ++n;
    return n;
  }
};

Uart g_host{kUart0, {}, {}};
Uart g_plant{kUart1, {}, {}};

bool PlantWrite(const uint8_t* data, size_t n) { return g_plant.Write(data, n); }
PlantDrivers g_drivers(PlantWrite);

}  // namespace

void BoardInit() {
  // The drivers are the plant's: nothing moves until the controller says so.
  g_host.Init();
  g_plant.Init();
  m3::EnableIrq(kUart0RxIrq);
  m3::EnableIrq(kUart0TxIrq);
  m3::EnableIrq(kUart1RxIrq);
  m3::EnableIrq(kUart1TxIrq);
  Reg(kWdog + kWdogLock) = kWdogUnlock;
  Reg(kWdog + kWdogLoad) = kCoreHz / 4;  // 250 ms to the interrupt, 500 ms to the reset
  Reg(kWdog + kWdogCtrl) = 0x3;
  Reg(kWdog + kWdogLock) = 0;
  m3::StartMillisecondTick(kCoreHz);
  m3::EnableInterrupts();
}

size_t HostRead(uint8_t* out, size_t capacity) { return g_host.Read(out, capacity); }
bool HostWrite(const uint8_t* data, size_t n) { return g_host.Write(data, n); }
size_t HostWriteSpace() { return g_host.tx.space(); }
controller::Hardware& BoardDrivers() { return g_drivers; }

void BoardCycle(uint32_t) {
  uint8_t in[128];
  for (size_t n; (n = g_plant.Read(in, sizeof in)) > 0;) g_drivers.Receive(in, n);
  g_drivers.Cycle();
}

void WatchdogFeed() {
  Reg(kWdog + kWdogLock) = kWdogUnlock;
  Reg(kWdog + kWdogIntClr) = 1;
  Reg(kWdog + kWdogLock) = 0;
}

void WaitForInterrupt() { m3::Wfi(); }

}  // namespace planegrip::firmware

extern "C" {
void Nmi_Handler() {}  // the watchdog's first warning; unfed, its second resets the chip
void Uart0Rx_Handler() { planegrip::firmware::g_host.OnRx(); }
void Uart0Tx_Handler() { planegrip::firmware::g_host.OnTx(); }
void Uart1Rx_Handler() { planegrip::firmware::g_plant.OnRx(); }
void Uart1Tx_Handler() { planegrip::firmware::g_plant.OnTx(); }

// The vector table (ARMv7-M B1.5.3): the initial stack, the core's exceptions, then the
// board's interrupts from 0.
__attribute__((section(".vectors"), used)) void (*const g_vectors[16 + 32])() = {
    reinterpret_cast<void (*)()>(&__stack_top__),
    Reset_Handler,
    Nmi_Handler,
    Default_Handler,  // hard fault
    Default_Handler,  // memory management
    Default_Handler,  // bus fault
    Default_Handler,  // usage fault
    nullptr,
    nullptr,
    nullptr,
    nullptr,
    Default_Handler,  // SVCall
    Default_Handler,  // debug monitor
    nullptr,
    Default_Handler,  // PendSV
    SysTick_Handler,
    Uart0Rx_Handler,
    Uart0Tx_Handler,
    Uart1Rx_Handler,
    Uart1Tx_Handler,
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
    Default_Handler,
    Default_Handler,
    Default_Handler,
    Default_Handler,
};
}
