/* PID, kinematics, odometry and the yaw filter, each on its own. */
#include <string.h>

#include "check.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#include "kinematics.h"
#include "odometry.h"
#include "params.h"
#include "pid.h"
#include "yaw_filter.h"

static void pid_tracks_a_first_order_plant(void)
{
    wheel_pid_t pid;
    pid_init(&pid, 0.08f, 1.2f, 0.0f, 0.05f, -1.0f, 1.0f);
    double speed = 0.0;
    for (int i = 0; i < 2000; i++) {
        float duty = pid_step(&pid, 10.0f, (float)speed, 0.001f, 0.0f);
        speed += (duty * 20.0 * 0.8 - speed) * 0.001 / 0.05;  /* 20 % weaker than feedforward assumes */
    }
    CHECK_NEAR(speed, 10.0, 0.05);
}

static void pid_does_not_wind_up_in_saturation(void)
{
    wheel_pid_t pid;
    pid_init(&pid, 0.08f, 1.2f, 0.0f, 0.05f, -1.0f, 1.0f);
    for (int i = 0; i < 5000; i++) pid_step(&pid, 15.0f, 0.0f, 0.001f, 0.0f);   /* 5 s on a blocked wheel */
    CHECK(fabsf(pid.integral) < 0.05f);   /* a plain integrator would hold 1.0 (clamped) here */
    /* released: the setpoint drops to zero and the output leaves saturation at once */
    float out = pid_step(&pid, 0.0f, 0.0f, 0.001f, 0.0f);
    CHECK(fabsf(out) < 0.05f);
}

static void kinematics_round_trip_and_curvature(void)
{
    chassis_params_t p;
    chassis_default_params(&p);
    float v, w;
    wheel_speeds_t ws = kinematics_inverse(&p, 0.5f, 0.8f);
    kinematics_forward(&p, ws, &v, &w);
    CHECK_NEAR(v, 0.5, 1e-5);
    CHECK_NEAR(w, 0.8, 1e-5);
    CHECK(ws.right_rad_s > ws.left_rad_s);
    /* beyond the wheel limit both sides scale together: v/ω stays 2.0 */
    ws = kinematics_inverse(&p, 4.0f, 2.0f);
    kinematics_forward(&p, ws, &v, &w);
    CHECK(fabsf(ws.right_rad_s) <= p.max_wheel_speed_rad_s + 1e-4f);
    CHECK_NEAR(v / w, 2.0, 1e-4);
}

static void odometry_unwraps_the_16_bit_timer(void)
{
    chassis_params_t p;
    chassis_default_params(&p);
    odometry_t o;
    odometry_init(&o);
    uint16_t raw[WHEELS] = {65530u, 65530u, 10u, 10u};
    odometry_update(&o, &p, raw);
    for (int k = 0; k < 100; k++) {          /* +20 counts a tick on the left, -20 on the right */
        for (int i = 0; i < 2; i++) raw[i] = (uint16_t)(raw[i] + 20u);
        for (int i = 2; i < 4; i++) raw[i] = (uint16_t)(raw[i] - 20u);
        odometry_update(&o, &p, raw);
    }
    CHECK(o.counts[0] == 2000 && o.counts[3] == -2000);
    double mm = 2000.0 / p.counts_per_wheel_rev * 6.283185307 * p.wheel_radius_m * 1000.0;
    CHECK_NEAR(odometry_side_travel_mm(&o, &p, 0), mm, 0.5);
    CHECK_NEAR(odometry_side_travel_mm(&o, &p, 1), -mm, 0.5);
    double rad_s = 20.0 / p.counts_per_wheel_rev * 6.283185307 / 0.001;
    CHECK_NEAR(odometry_wheel_speed(&o, &p, 0, 0.001f), rad_s, 1e-3);
}

static void yaw_filter_learns_the_gyro_bias(void)
{
    chassis_params_t p;
    chassis_default_params(&p);
    yaw_filter_t f;
    yaw_filter_init(&f);
    const double rate = 0.3, bias = 0.02;
    for (int i = 0; i < 20000; i++) {        /* 20 s turning at 0.3 rad/s */
        yaw_filter_predict(&f, &p, 0.001f);
        yaw_filter_update_gyro(&f, &p, (float)(rate + bias));
        yaw_filter_update_wheels(&f, &p, (float)rate);
    }
    CHECK_NEAR(f.x[2], bias, 0.002);
    CHECK_NEAR(f.x[1], rate, 0.002);
    double truth = fmod(rate * 20.0 + M_PI, 2.0 * M_PI) - M_PI;
    CHECK_NEAR(f.x[0], truth, 0.05);
    CHECK(f.x[0] <= (float)M_PI && f.x[0] >= -(float)M_PI);
}

static void yaw_filter_runs_on_wheels_without_gyro(void)
{
    chassis_params_t p;
    chassis_default_params(&p);
    yaw_filter_t f;
    yaw_filter_init(&f);
    for (int i = 0; i < 1000; i++) {
        yaw_filter_predict(&f, &p, 0.001f);
        yaw_filter_update_wheels(&f, &p, 0.5f);
    }
    CHECK_NEAR(f.x[1], 0.5, 0.01);
    CHECK_NEAR(f.x[0], 0.5, 0.03);
}

static void yaw_filter_keeps_the_bias_through_turn_reversals(void)
{
    /* a slalom: ±1.5 rad/s, reversing every 1.2 s through the motors' lag; the gyro reads the
       rate + 0.01, the wheels the mean rate over the speed window (half a window late) */
    chassis_params_t p;
    chassis_default_params(&p);
    yaw_filter_t f;
    yaw_filter_init(&f);
    const double bias = 0.01, tau = p.motor_time_constant_s > 0 ? p.motor_time_constant_s : 0.05;
    double rate = 0.0, yaw = 0.0, window[64] = {0}, lo = 1.0, hi = -1.0, worst_yaw = 0.0;
    for (int i = 0; i < 10000; i++) {
        double target = ((i / 1200) % 2 == 0) ? 1.5 : -1.5;
        rate += (target - rate) * 0.001 / tau;
        yaw += rate * 0.001;
        window[i % p.speed_window_ms] = rate;
        double mean = 0.0;
        for (uint32_t k = 0; k < p.speed_window_ms; k++) mean += window[k];
        mean /= p.speed_window_ms;
        yaw_filter_predict(&f, &p, 0.001f);
        yaw_filter_update_gyro(&f, &p, (float)(rate + bias));
        yaw_filter_update_wheels(&f, &p, (float)mean);
        if (i >= 3000) {
            if (f.x[2] < lo) lo = f.x[2];
            if (f.x[2] > hi) hi = f.x[2];
            double e = fabs(remainder((double)f.x[0] - yaw, 2.0 * M_PI));
            if (e > worst_yaw) worst_yaw = e;
        }
    }
    CHECK_NEAR(lo, bias, 0.0015);        /* before: 0.0072 to 0.0129, the window's lag read as bias */
    CHECK_NEAR(hi, bias, 0.0015);
    CHECK(worst_yaw < 0.02);
}

void test_control(void)
{
    RUN(pid_tracks_a_first_order_plant);
    RUN(pid_does_not_wind_up_in_saturation);
    RUN(kinematics_round_trip_and_curvature);
    RUN(odometry_unwraps_the_16_bit_timer);
    RUN(yaw_filter_learns_the_gyro_bias);
    RUN(yaw_filter_runs_on_wheels_without_gyro);
    RUN(yaw_filter_keeps_the_bias_through_turn_reversals);
}
