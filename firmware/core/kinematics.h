/* Four-wheel skid-steer kinematics: the two left wheels share one speed, the two right another. */
#ifndef DOMPI_KINEMATICS_H
#define DOMPI_KINEMATICS_H

#include "params.h"

typedef struct {
    float left_rad_s;
    float right_rad_s;
} wheel_speeds_t;

/* Body (v, ω) to wheel speeds; if one side would exceed the wheel limit both are scaled by the
 * same factor, so the commanded curvature is kept. */
wheel_speeds_t kinematics_inverse(const chassis_params_t *p, float v_mps, float w_rad_s);
/* Wheel speeds to body (v, ω). */
void kinematics_forward(const chassis_params_t *p, wheel_speeds_t ws, float *v_mps, float *w_rad_s);

#endif
