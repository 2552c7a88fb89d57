#include "pid.h"

static float clampf(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }

void pid_init(wheel_pid_t *pid, float kp, float ki, float kd, float kff, float out_min, float out_max)
{
    pid->kp = kp;
    pid->ki = ki;
    pid->kd = kd;
    pid->kff = kff;
    pid->out_min = out_min;
    pid->out_max = out_max;
    pid_reset(pid);
}

void pid_reset(wheel_pid_t *pid)
{
    pid->integral = 0.0f;
    pid->prev_error = 0.0f;
    pid->has_prev = 0;
}

float pid_step(wheel_pid_t *pid, float setpoint, float measured, float dt_s, float extra_ff)
{
    float error = setpoint - measured;
    float derivative = 0.0f;
    if (pid->has_prev && dt_s > 0.0f) {
        derivative = (error - pid->prev_error) / dt_s;
    }
    pid->prev_error = error;
    pid->has_prev = 1;

    float unsat = pid->kff * setpoint + extra_ff + pid->kp * error + pid->integral + pid->kd * derivative;
    float out = clampf(unsat, pid->out_min, pid->out_max);
    /* integrate unless that would push further into saturation */
    int pushing_high = unsat >= pid->out_max && error > 0.0f;
    int pushing_low = unsat <= pid->out_min && error < 0.0f;
    if (!pushing_high && !pushing_low) {
        pid->integral += pid->ki * error * dt_s;
        pid->integral = clampf(pid->integral, pid->out_min, pid->out_max);
    }
    return out;
}
