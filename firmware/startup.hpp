#pragma once

// What startup.cpp gives each board's vector table: the stack's top (from the linker script),
// the reset handler, the handler of what should not happen, and the 1 ms tick's (SysTick),
// which counts Millis().

#include <cstdint>

extern "C" {
extern uint32_t __stack_top__;
[[noreturn]] void Reset_Handler();
[[noreturn]] void Default_Handler();
void SysTick_Handler();
}
