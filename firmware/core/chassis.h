/* The chassis controller's portable core: CAN protocol, command watchdog, skid-steer
 * kinematics, wheel PID, odometry, yaw filter, e-stop latch and faults. No hardware here:
 * the STM32 board layer and the host simulator both drive it through this interface. */
#ifndef DOMPI_CHASSIS_H
#define DOMPI_CHASSIS_H

#include <stddef.h>
#include <stdint.h>

#include "can_frame.h"
#include "command_watchdog.h"
#include "kinematics.h"
#include "odometry.h"
#include "params.h"
#include "pid.h"
#include "tx_queue.h"
#include "yaw_filter.h"

#define CONTROL_MODE_STANDBY 0u
#define CONTROL_MODE_CAN 1u

#define FAST_PERIOD_MS 20u     /* MotionState, WheelOdometry, Imu */
#define SLOW_PERIOD_MS 100u    /* SystemState */
#define GYRO_LOSS_MS 50u       /* gyro silent this long => FAULT_IMU */

/* What the board samples once per 1 ms tick. */
typedef struct {
    uint16_t encoder[WHEELS];   /* raw encoder timer counts */
    float gyro_z_rad_s;
    int gyro_ok;                /* the last I2C read succeeded */
    float battery_v;
    int estop_input;            /* the physical e-stop button */
} chassis_inputs_t;

/* What the board applies after the tick. */
typedef struct {
    float duty[WHEELS];         /* -1..1, sign = direction */
    int enable;                 /* 0: bridges off and wheels braked */
} chassis_outputs_t;

/* A snapshot for tests, the simulator and debugging. */
typedef struct {
    uint32_t control_mode;
    uint32_t faults;
    uint32_t motors_enabled;
    uint32_t rx_frames;
    uint32_t rx_malformed;      /* wrong length or out-of-range value: counted, dropped */
    uint32_t rx_ignored;        /* identifiers that are not ours */
    uint32_t rx_rejected;       /* motion commands outside CAN mode */
    uint32_t rx_counter_gaps;   /* the motion command's rolling counter skipped */
    uint32_t tx_dropped;
    float target_v_mps, target_w_rad_s;
    float measured_v_mps, measured_w_rad_s;
    float yaw_rad, yaw_rate_rad_s, gyro_bias_rad_s;
    int32_t left_travel_mm, right_travel_mm;
} chassis_status_t;

typedef struct {
    chassis_params_t params;
    uint32_t control_mode;
    uint32_t latched_faults;
    uint32_t live_faults;
    chassis_status_t counters;  /* the counter fields only */
    int have_cmd_counter;
    uint8_t last_cmd_counter;
    command_watchdog_t watchdog;
    float target_v, target_w;
    int quick_stop;             /* the last command asked for the quick-stop ramp */
    float ramp[2];              /* ramped left/right wheel setpoints, rad/s */
    wheel_pid_t pid[WHEELS];
    odometry_t odom;
    yaw_filter_t yaw;
    float wheel_speed[WHEELS];
    float measured_v, measured_w;
    uint32_t stall_ms[WHEELS];
    uint32_t gyro_silent_ms;
    float battery_v;
    int estop_button;           /* last sampled physical e-stop: held down, it cannot be released */
    uint32_t board_faults;      /* FAULTS_BOARD conditions holding now */
    int motors_enabled;
    int ticked;
    uint32_t last_tick_ms;
    uint32_t next_fast_ms, next_slow_ms;
    uint8_t tx_counter[4];
    tx_queue_t tx;
} chassis_t;

void chassis_init(chassis_t *c, const chassis_params_t *params, int watchdog_reset, uint32_t now_ms);
/* One received frame; never fails: bad frames are counted and dropped. */
void chassis_on_frame(chassis_t *c, const can_frame_t *frame, uint32_t now_ms);
/* The 1 kHz control tick. */
void chassis_tick(chassis_t *c, const chassis_inputs_t *in, uint32_t now_ms, chassis_outputs_t *out);
/* The board's conditions holding now (FAULT_CLOCK, FAULT_CAN_INIT): latched, not cleared by a
 * fault clear while they hold; the motors stay off while CAN is not up. */
void chassis_set_board_faults(chassis_t *c, uint32_t present);
/* Next frame to transmit; 0 when none. */
int chassis_pop_tx(chassis_t *c, can_frame_t *frame);
void chassis_get_status(const chassis_t *c, chassis_status_t *s);

/* For bindings that allocate the state themselves (the host simulator). */
size_t chassis_sizeof(void);
size_t chassis_params_sizeof(void);
size_t chassis_status_sizeof(void);

#endif
