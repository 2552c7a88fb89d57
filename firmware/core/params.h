/* Chassis parameters in physical units; defaults describe the dompi inspection robot. */
#ifndef DOMPI_PARAMS_H
#define DOMPI_PARAMS_H

#include <stdint.h>

typedef struct {
    float wheel_radius_m;          /* all four wheels */
    float track_width_m;           /* effective skid-steer track (> geometric: the wheels scrub) */
    float counts_per_wheel_rev;    /* quadrature counts (x4) per wheel revolution */
    float max_wheel_speed_rad_s;   /* wheel speed at full duty and nominal battery */
    float max_linear_mps;          /* commands are clamped to these */
    float max_angular_rad_s;
    float max_wheel_accel_rad_s2;  /* setpoint ramp in normal driving */
    float quick_stop_rad_s2;       /* setpoint ramp when the command went stale (CiA 402 quick stop) */
    float pid_kp;                  /* duty per rad/s of wheel-speed error */
    float pid_ki;                  /* duty per rad of accumulated error */
    float pid_kd;                  /* duty per rad/s² */
    float pid_feedforward;         /* duty per rad/s of setpoint */
    float motor_time_constant_s;   /* wheel speed lag: the acceleration feedforward is τ·dω/dt */
    uint32_t command_stale_ms;     /* no motion command for this long => brake to zero speed */
    uint32_t command_timeout_ms;   /* no motion command for this long => motors off */
    uint32_t speed_window_ms;      /* encoder speed is measured over this window */
    float stall_duty;              /* |duty| above this ... */
    float stall_speed_rad_s;       /* ... with the wheel slower than this ... */
    uint32_t stall_time_ms;        /* ... for this long => motor stall fault */
    float battery_low_v;
    float gyro_noise_rad_s;        /* yaw filter: gyro measurement σ */
    float wheel_rate_noise_rad_s;  /* yaw filter: wheel-derived yaw rate σ (slip makes it large) */
    float yaw_accel_noise_rad_s2;  /* yaw filter: process noise on the yaw rate */
    float gyro_bias_walk_rad_s;    /* yaw filter: bias random walk per √s */
} chassis_params_t;

void chassis_default_params(chassis_params_t *p);

#endif
