/* Yaw Kalman filter: state [yaw, yaw rate, gyro bias]; the MPU6050 gyro measures rate + bias,
 * the wheels measure the rate (poorly, when they slip). Without the gyro it runs on the wheels. */
#ifndef DOMPI_YAW_FILTER_H
#define DOMPI_YAW_FILTER_H

#include <stdint.h>

#include "params.h"

/* The wheels' yaw rate is the mean over the odometry's speed window (params.speed_window_ms),
 * half a window late; the filter's recent rates say how far that is from the rate now. */
#define YAW_RATE_HISTORY 64     /* = SPEED_WINDOW_MAX */

typedef struct {
    float x[3];      /* yaw (rad, wrapped to ±π), rate (rad/s), bias (rad/s) */
    float P[3][3];
    float rate_history[YAW_RATE_HISTORY];   /* the rate estimate after each tick, a ring */
    uint32_t history_len;
    uint32_t history_pos;
} yaw_filter_t;

void yaw_filter_init(yaw_filter_t *f);
void yaw_filter_predict(yaw_filter_t *f, const chassis_params_t *p, float dt_s);
void yaw_filter_update_gyro(yaw_filter_t *f, const chassis_params_t *p, float gyro_rad_s);
void yaw_filter_update_wheels(yaw_filter_t *f, const chassis_params_t *p, float rate_rad_s);

#endif
