#pragma once

// The Cortex-M3 core's registers the boards use (ARMv7-M Architecture Reference Manual,
// B3): SysTick, the NVIC's enable bits, interrupt masking and sleep.

#include <cstdint>

namespace planegrip::firmware::m3 {

inline volatile uint32_t& Reg(uint32_t address) {
  return *reinterpret_cast<volatile uint32_t*>(address);
}

// SysTick (B3.3): control and status, reload, current value.
constexpr uint32_t kSysTickCsr = 0xE000E010, kSysTickRvr = 0xE000E014, kSysTickCvr = 0xE000E018;
// NVIC interrupt set-enable (B3.4): one bit per external interrupt.
constexpr uint32_t kNvicIser0 = 0xE000E100;

/// A SysTick interrupt every `core_hz / 1000` cycles of the core clock: 1 ms.
inline void StartMillisecondTick(uint32_t core_hz) {
  Reg(kSysTickRvr) = core_hz / 1000 - 1;
  Reg(kSysTickCvr) = 0;
  Reg(kSysTickCsr) = 0x7;  // the core clock, the interrupt, enabled
}

inline void EnableIrq(unsigned irq) { Reg(kNvicIser0 + 4 * (irq / 32)) = 1u << (irq % 32); }
inline void DisableInterrupts() { __asm__ volatile("cpsid i" ::: "memory"); }
inline void EnableInterrupts() { __asm__ volatile("cpsie i" ::: "memory"); }
inline void Wfi() { __asm__ volatile("wfi"); }

}  // namespace planegrip::firmware::m3
