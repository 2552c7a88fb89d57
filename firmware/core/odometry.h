/* Encoder odometry: 16-bit timer counts in, wheel speeds and cumulative side travel out.
 * Wheel order everywhere: 0 front-left, 1 rear-left, 2 front-right, 3 rear-right. */
#ifndef DOMPI_ODOMETRY_H
#define DOMPI_ODOMETRY_H

#include <stdint.h>

#include "params.h"

#define WHEELS 4
#define SPEED_WINDOW_MAX 64

typedef struct {
    uint16_t last_raw[WHEELS];
    int64_t counts[WHEELS];                     /* unwrapped since boot */
    int16_t window[SPEED_WINDOW_MAX][WHEELS];   /* per-tick deltas, a ring */
    int32_t window_sum[WHEELS];
    uint32_t window_len;                        /* ticks in the window (≤ params) */
    uint32_t window_pos;
    int started;
} odometry_t;

void odometry_init(odometry_t *o);
/* One 1 ms tick with the raw timer counts; a timer wraps at 65536 and a tick never moves a
 * wheel more than 32767 counts, so the signed 16-bit difference is the true motion. */
void odometry_update(odometry_t *o, const chassis_params_t *p, const uint16_t raw[WHEELS]);
float odometry_wheel_speed(const odometry_t *o, const chassis_params_t *p, int wheel, float tick_s);
/* Travel of a side (mean of its two wheels) in whole millimetres, wrapped to int32. */
int32_t odometry_side_travel_mm(const odometry_t *o, const chassis_params_t *p, int right);

#endif
