#include "plant.h"

#include <math.h>
#include <string.h>

void plant_init(plant_t *p)
{
    memset(p, 0, sizeof(*p));
    p->time_constant_s = 0.05;
}

void plant_step(plant_t *p, const chassis_params_t *cp, const chassis_outputs_t *out, double dt_s)
{
    for (int i = 0; i < WHEELS; i++) {
        double target = out->enable ? out->duty[i] * cp->max_wheel_speed_rad_s : 0.0;
        double tau = out->enable ? p->time_constant_s : p->time_constant_s / 2.0;  /* braking */
        p->wheel_rad_s[i] += (target - p->wheel_rad_s[i]) * dt_s / tau;
        p->angle_counts[i] += p->wheel_rad_s[i] * dt_s / 6.283185307179586 * cp->counts_per_wheel_rev;
    }
}

void plant_inputs(const plant_t *p, const chassis_params_t *cp, chassis_inputs_t *in)
{
    for (int i = 0; i < WHEELS; i++) {
        long long counts = (long long)floor(p->angle_counts[i]);
        in->encoder[i] = (uint16_t)(unsigned long long)counts;
    }
    double vl = 0.5 * (p->wheel_rad_s[0] + p->wheel_rad_s[1]) * cp->wheel_radius_m;
    double vr = 0.5 * (p->wheel_rad_s[2] + p->wheel_rad_s[3]) * cp->wheel_radius_m;
    in->gyro_z_rad_s = (float)((vr - vl) / cp->track_width_m);
}

void plant_run(plant_t *p, chassis_t *c, uint32_t *now, uint32_t ms, chassis_inputs_t *in)
{
    chassis_outputs_t out;
    for (uint32_t t = 0; t < ms; t++) {
        plant_inputs(p, &c->params, in);
        chassis_tick(c, in, *now, &out);
        plant_step(p, &c->params, &out, 0.001);
        (*now)++;
    }
}
