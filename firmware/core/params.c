#include "params.h"

void chassis_default_params(chassis_params_t *p)
{
    p->wheel_radius_m = 0.085f;
    p->track_width_m = 0.55f;
    p->counts_per_wheel_rev = 16384.0f;
    p->max_wheel_speed_rad_s = 20.0f;
    p->max_linear_mps = 1.2f;
    p->max_angular_rad_s = 2.5f;
    p->max_wheel_accel_rad_s2 = 50.0f;   /* 4.25 m/s² at the rim: the planner asks for less; stops need it */
    p->quick_stop_rad_s2 = 70.0f;        /* 6 m/s²: stopped from 1 m/s in 0.17 s */
    p->pid_kp = 0.2f;
    p->pid_ki = 6.0f;
    p->pid_kd = 0.0f;
    p->pid_feedforward = 1.0f / 20.0f;
    p->motor_time_constant_s = 0.05f;
    p->command_stale_ms = 150u;
    p->command_timeout_ms = 500u;
    p->speed_window_ms = 10u;
    p->stall_duty = 0.6f;
    p->stall_speed_rad_s = 0.5f;
    p->stall_time_ms = 500u;
    p->battery_low_v = 21.0f;
    p->gyro_noise_rad_s = 0.005f;
    p->wheel_rate_noise_rad_s = 0.05f;
    p->yaw_accel_noise_rad_s2 = 5.0f;
    p->gyro_bias_walk_rad_s = 0.0005f;
}
