/* The 1 kHz time base: the handler counts milliseconds; the main loop takes one tick at a time. */
#include "board.h"
#include "registers.h"

static volatile uint32_t ms;
static volatile uint32_t pending;

void SysTick_Handler(void)
{
    ms++;
    pending++;
}

void systick_init(uint32_t core_hz)
{
    SYST_RVR = core_hz / 1000u - 1u;
    SYST_CVR = 0u;
    SYST_CSR = (1u << 2) | (1u << 1) | (1u << 0);         /* core clock, interrupt, enable */
}

uint32_t systick_ms(void) { return ms; }

int systick_take_tick(void)
{
    if (pending == 0u) return 0;
    __asm volatile("cpsid i");
    pending--;
    __asm volatile("cpsie i");
    return 1;
}
