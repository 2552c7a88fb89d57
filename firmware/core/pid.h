/* Wheel-speed PID with feedforward and anti-windup by conditional integration:
 * the integrator only grows while the output is not saturated in the same direction. */
#ifndef DOMPI_PID_H
#define DOMPI_PID_H

typedef struct {
    float kp, ki, kd, kff;
    float out_min, out_max;
    float integral;      /* in output units */
    float prev_error;
    int has_prev;
} wheel_pid_t;

void pid_init(wheel_pid_t *pid, float kp, float ki, float kd, float kff, float out_min, float out_max);
void pid_reset(wheel_pid_t *pid);
/* ``extra_ff`` is added to the feedforward (duty units): the acceleration term, say. */
float pid_step(wheel_pid_t *pid, float setpoint, float measured, float dt_s, float extra_ff);

#endif
