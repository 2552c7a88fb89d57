#include "yaw_filter.h"

#include <string.h>

#define PI_F 3.14159265f

static float wrap_pi(float a)
{
    while (a > PI_F) a -= 2.0f * PI_F;
    while (a < -PI_F) a += 2.0f * PI_F;
    return a;
}

void yaw_filter_init(yaw_filter_t *f)
{
    memset(f, 0, sizeof(*f));
    f->P[0][0] = 1e-6f;     /* the start pose defines yaw = 0 */
    f->P[1][1] = 1e-2f;
    f->P[2][2] = 1e-3f;
}

void yaw_filter_predict(yaw_filter_t *f, const chassis_params_t *p, float dt_s)
{
    /* F = [[1 dt 0] [0 1 0] [0 0 1]] */
    f->x[0] = wrap_pi(f->x[0] + f->x[1] * dt_s);
    float P[3][3];
    memcpy(P, f->P, sizeof(P));
    f->P[0][0] = P[0][0] + dt_s * (P[1][0] + P[0][1]) + dt_s * dt_s * P[1][1];
    f->P[0][1] = P[0][1] + dt_s * P[1][1];
    f->P[0][2] = P[0][2] + dt_s * P[1][2];
    f->P[1][0] = f->P[0][1];
    f->P[2][0] = f->P[0][2];
    float qa = p->yaw_accel_noise_rad_s2 * p->yaw_accel_noise_rad_s2 * dt_s;
    float qb = p->gyro_bias_walk_rad_s * p->gyro_bias_walk_rad_s * dt_s;
    f->P[0][0] += qa * dt_s * dt_s / 3.0f;
    f->P[0][1] += qa * dt_s / 2.0f;
    f->P[1][0] += qa * dt_s / 2.0f;
    f->P[1][1] += qa;
    f->P[2][2] += qb;
}

/* Scalar update with measurement row h and variance r. */
static void update(yaw_filter_t *f, const float h[3], float z, float r)
{
    float ph[3];
    for (int i = 0; i < 3; i++) ph[i] = f->P[i][0] * h[0] + f->P[i][1] * h[1] + f->P[i][2] * h[2];
    float s = h[0] * ph[0] + h[1] * ph[1] + h[2] * ph[2] + r;
    if (!(s > 0.0f)) return;
    float innovation = z - (h[0] * f->x[0] + h[1] * f->x[1] + h[2] * f->x[2]);
    float k[3];
    for (int i = 0; i < 3; i++) k[i] = ph[i] / s;
    for (int i = 0; i < 3; i++) f->x[i] += k[i] * innovation;
    f->x[0] = wrap_pi(f->x[0]);
    /* P = P - K (H P), H P = ph^T since P is symmetric */
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) f->P[i][j] -= k[i] * ph[j];
}

void yaw_filter_update_gyro(yaw_filter_t *f, const chassis_params_t *p, float gyro_rad_s)
{
    const float h[3] = {0.0f, 1.0f, 1.0f};
    update(f, h, gyro_rad_s, p->gyro_noise_rad_s * p->gyro_noise_rad_s);
}

/* The wheels' rate is a mean over the last speed_window_ms ticks, half a window late: while the
 * rate changes (each reversal of a turn) it differs from the rate now by about half the change
 * over the window, which the filter would otherwise learn as gyro bias. That difference is added
 * to the measurement's variance: a steady turn is measured as before, a changing one barely. */
void yaw_filter_update_wheels(yaw_filter_t *f, const chassis_params_t *p, float rate_rad_s)
{
    const float h[3] = {0.0f, 1.0f, 0.0f};
    uint32_t window = p->speed_window_ms;
    if (window < 1u) window = 1u;
    if (window > YAW_RATE_HISTORY) window = YAW_RATE_HISTORY;
    float lag = 0.0f;
    if (f->history_len >= window)
        lag = 0.5f * (f->x[1] - f->rate_history[(f->history_pos + YAW_RATE_HISTORY - window) % YAW_RATE_HISTORY]);
    float sigma = p->wheel_rate_noise_rad_s;
    update(f, h, rate_rad_s, sigma * sigma + lag * lag);
    f->rate_history[f->history_pos] = f->x[1];
    f->history_pos = (f->history_pos + 1u) % YAW_RATE_HISTORY;
    if (f->history_len < YAW_RATE_HISTORY) f->history_len++;
}
