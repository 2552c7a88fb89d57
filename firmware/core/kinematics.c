#include "kinematics.h"

static float absf(float x) { return x < 0.0f ? -x : x; }

wheel_speeds_t kinematics_inverse(const chassis_params_t *p, float v_mps, float w_rad_s)
{
    float half_track = 0.5f * p->track_width_m;
    wheel_speeds_t ws;
    ws.left_rad_s = (v_mps - w_rad_s * half_track) / p->wheel_radius_m;
    ws.right_rad_s = (v_mps + w_rad_s * half_track) / p->wheel_radius_m;
    float peak = absf(ws.left_rad_s) > absf(ws.right_rad_s) ? absf(ws.left_rad_s) : absf(ws.right_rad_s);
    if (peak > p->max_wheel_speed_rad_s) {
        float scale = p->max_wheel_speed_rad_s / peak;
        ws.left_rad_s *= scale;
        ws.right_rad_s *= scale;
    }
    return ws;
}

void kinematics_forward(const chassis_params_t *p, wheel_speeds_t ws, float *v_mps, float *w_rad_s)
{
    float vl = ws.left_rad_s * p->wheel_radius_m;
    float vr = ws.right_rad_s * p->wheel_radius_m;
    *v_mps = 0.5f * (vl + vr);
    *w_rad_s = (vr - vl) / p->track_width_m;
}
