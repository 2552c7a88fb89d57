/* Bounded waits on hardware flags. The deadline is SysTick's millisecond count, which runs from
 * the first instruction on the reset clock (HSI), so a flag whose clock never starts (a dead
 * crystal, a CAN bus stuck dominant) costs its timeout, never the board. */
#include "board.h"

int wait_flags(volatile uint32_t *reg, uint32_t mask, uint32_t want, uint32_t timeout_ms)
{
    uint32_t start = systick_ms();
    while ((*reg & mask) != want) {
        if ((uint32_t)(systick_ms() - start) > timeout_ms) return (*reg & mask) == want;
    }
    return 1;
}
