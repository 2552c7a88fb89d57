/* A test plant: four first-order motors with quadrature encoders under the core. */
#ifndef DOMPI_TEST_PLANT_H
#define DOMPI_TEST_PLANT_H

#include "chassis.h"

typedef struct {
    double wheel_rad_s[WHEELS];
    double angle_counts[WHEELS];
    double time_constant_s;
} plant_t;

void plant_init(plant_t *p);
void plant_step(plant_t *p, const chassis_params_t *cp, const chassis_outputs_t *out, double dt_s);
void plant_inputs(const plant_t *p, const chassis_params_t *cp, chassis_inputs_t *in);
/* Run the core and the plant for ms milliseconds from *now. */
void plant_run(plant_t *p, chassis_t *c, uint32_t *now, uint32_t ms, chassis_inputs_t *in);

#endif
