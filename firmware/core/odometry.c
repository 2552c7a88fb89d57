#include "odometry.h"

#include <string.h>

void odometry_init(odometry_t *o)
{
    memset(o, 0, sizeof(*o));
}

void odometry_update(odometry_t *o, const chassis_params_t *p, const uint16_t raw[WHEELS])
{
    uint32_t window = p->speed_window_ms;
    if (window < 1u) window = 1u;
    if (window > SPEED_WINDOW_MAX) window = SPEED_WINDOW_MAX;

    int16_t delta[WHEELS];
    for (int i = 0; i < WHEELS; i++) {
        delta[i] = o->started ? (int16_t)(uint16_t)(raw[i] - o->last_raw[i]) : 0;
        o->last_raw[i] = raw[i];
        o->counts[i] += delta[i];
    }
    o->started = 1;

    if (o->window_len == window) {                  /* full: the oldest tick leaves the sum */
        for (int i = 0; i < WHEELS; i++) o->window_sum[i] -= o->window[o->window_pos][i];
    } else {
        o->window_len++;
    }
    for (int i = 0; i < WHEELS; i++) {
        o->window[o->window_pos][i] = delta[i];
        o->window_sum[i] += delta[i];
    }
    o->window_pos = (o->window_pos + 1u) % window;
}

float odometry_wheel_speed(const odometry_t *o, const chassis_params_t *p, int wheel, float tick_s)
{
    if (o->window_len == 0u) return 0.0f;
    float revs = (float)o->window_sum[wheel] / p->counts_per_wheel_rev;
    return revs * 6.2831853f / ((float)o->window_len * tick_s);
}

int32_t odometry_side_travel_mm(const odometry_t *o, const chassis_params_t *p, int right)
{
    int base = right ? 2 : 0;
    double counts = 0.5 * ((double)o->counts[base] + (double)o->counts[base + 1]);
    double mm = counts / (double)p->counts_per_wheel_rev * 6.283185307179586 * (double)p->wheel_radius_m * 1000.0;
    /* int32 wrap by design: the bridge differences consecutive values modulo 2^32 */
    int64_t whole = (int64_t)(mm < 0.0 ? mm - 0.5 : mm + 0.5);
    return (int32_t)(uint32_t)(uint64_t)whole;
}
