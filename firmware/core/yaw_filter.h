/* Yaw Kalman filter: state [yaw, yaw rate, gyro bias]; the MPU6050 gyro measures rate + bias,
 * the wheels measure the rate (poorly, when they slip). Without the gyro it runs on the wheels. */
#ifndef DOMPI_YAW_FILTER_H
#define DOMPI_YAW_FILTER_H

#include "params.h"

typedef struct {
    float x[3];      /* yaw (rad, wrapped to ±π), rate (rad/s), bias (rad/s) */
    float P[3][3];
} yaw_filter_t;

void yaw_filter_init(yaw_filter_t *f);
void yaw_filter_predict(yaw_filter_t *f, const chassis_params_t *p, float dt_s);
void yaw_filter_update_gyro(yaw_filter_t *f, const chassis_params_t *p, float gyro_rad_s);
void yaw_filter_update_wheels(yaw_filter_t *f, const chassis_params_t *p, float rate_rad_s);

#endif
