/* Command watchdog, VESC-style: every accepted motion command feeds it; when it starves the
 * motors are switched off until the next command. Wrap-safe on a 32-bit millisecond clock. */
#ifndef DOMPI_COMMAND_WATCHDOG_H
#define DOMPI_COMMAND_WATCHDOG_H

#include <stdint.h>

typedef struct {
    uint32_t last_feed_ms;
    int fed;
} command_watchdog_t;

static inline void command_watchdog_init(command_watchdog_t *w) { w->last_feed_ms = 0u; w->fed = 0; }
static inline void command_watchdog_feed(command_watchdog_t *w, uint32_t now_ms) { w->last_feed_ms = now_ms; w->fed = 1; }
static inline int command_watchdog_expired(const command_watchdog_t *w, uint32_t now_ms, uint32_t timeout_ms)
{
    return !w->fed || (uint32_t)(now_ms - w->last_feed_ms) >= timeout_ms;
}

#endif
