// Start-up common to the boards: the reset handler copies .data from flash, zeroes .bss, runs
// the static constructors and calls main(); an unexpected fault or interrupt waits for the
// chip's watchdog to reset it (its motor outputs then off); the SysTick interrupt (every
// 1 ms, started by each board) counts the milliseconds. Each board's board.cpp holds the
// vector table, which names these.
#include "startup.hpp"

#include "board.hpp"

namespace {
volatile uint32_t g_millis = 0;
}  // namespace

uint32_t planegrip::firmware::Millis() { return g_millis; }

extern "C" {
extern uint32_t __data_load__, __data_start__, __data_end__, __bss_start__, __bss_end__;
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();
int main();

[[noreturn]] void Reset_Handler() {
  for (uint32_t *from = &__data_load__, *to = &__data_start__; to < &__data_end__;) *to++ = *from++;
  for (uint32_t* p = &__bss_start__; p < &__bss_end__;) *p++ = 0;
  for (void (**f)() = __init_array_start; f < __init_array_end; ++f) (*f)();
  main();
  for (;;) {
  }
}

void SysTick_Handler() { g_millis = g_millis + 1; }

[[noreturn]] void Default_Handler() {
  for (;;) {  // the watchdog resets the chip
  }
}

// newlib's start files are not linked (-nostartfiles): nothing to do before main.
void _init() {}
void _fini() {}
}
