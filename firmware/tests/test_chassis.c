/* The core as the bridge sees it: frames in, frames and motor outputs out. */
#include <string.h>

#include "chassis.h"
#include "chassis_can.h"
#include "check.h"
#include "faults.h"
#include "plant.h"

static chassis_t core;
static plant_t plant;
static chassis_inputs_t in;
static uint32_t now;

static void setup(void)
{
    chassis_params_t p;
    chassis_default_params(&p);
    chassis_init(&core, &p, 0, 0u);
    plant_init(&plant);
    memset(&in, 0, sizeof(in));
    in.gyro_ok = 1;
    in.battery_v = 24.0f;
    now = 0u;
}

static void drain(void)
{
    can_frame_t f;
    while (chassis_pop_tx(&core, &f)) {}
}

static void send(uint16_t id, const uint8_t *data, uint8_t len)
{
    can_frame_t f;
    memset(&f, 0, sizeof(f));
    f.id = id;
    f.len = len;
    memcpy(f.data, data, len);
    chassis_on_frame(&core, &f, now);
}

static uint8_t cmd_counter;

static void command_q(float v, float w, int quick)
{
    struct chassis_can_motion_command_t m;
    memset(&m, 0, sizeof(m));
    m.linear_velocity = (int16_t)(v * 1000.0f);
    m.angular_velocity = (int16_t)(w * 1000.0f);
    m.quick_stop = (uint8_t)quick;
    m.counter = cmd_counter++;
    uint8_t buf[8];
    chassis_can_motion_command_pack(buf, &m, sizeof(buf));
    send(CHASSIS_CAN_MOTION_COMMAND_FRAME_ID, buf, 8);
}

static void command(float v, float w) { command_q(v, w, 0); }

static void mode(uint8_t m) { send(CHASSIS_CAN_CONTROL_MODE_REQUEST_FRAME_ID, &m, 1); }

/* Drive for ms milliseconds, commanding every 20 ms like the bridge. */
static void drive(float v, float w, uint32_t ms)
{
    for (uint32_t t = 0; t < ms; t += 20u) {
        command(v, w);
        plant_run(&plant, &core, &now, 20u, &in);
        drain();
    }
}

/* The last system state frame queued, unpacked. */
static int last_state(struct chassis_can_system_state_t *s)
{
    can_frame_t f;
    int found = 0;
    while (chassis_pop_tx(&core, &f)) {
        if (f.id == CHASSIS_CAN_SYSTEM_STATE_FRAME_ID) {
            chassis_can_system_state_unpack(s, f.data, f.len);
            found = 1;
        }
    }
    return found;
}

/* Run without commands for ms milliseconds, keeping the last system state frame seen. */
static int idle_collect(uint32_t ms, struct chassis_can_system_state_t *s)
{
    int found = 0;
    for (uint32_t t = 0; t < ms; t += 10u) {
        plant_run(&plant, &core, &now, 10u, &in);
        struct chassis_can_system_state_t tmp;
        if (last_state(&tmp)) {
            *s = tmp;
            found = 1;
        }
    }
    return found;
}

static void standby_ignores_motion_commands(void)
{
    setup();
    drive(0.5f, 0.0f, 200u);
    chassis_status_t st;
    chassis_get_status(&core, &st);
    CHECK(st.rx_rejected == 10u);
    CHECK(!st.motors_enabled);
    CHECK(fabs(plant.wheel_rad_s[0]) < 1e-9);
}

static void reaches_the_commanded_velocity(void)
{
    setup();
    mode(CONTROL_MODE_CAN);
    drive(0.6f, 0.5f, 1500u);
    chassis_status_t st;
    chassis_get_status(&core, &st);
    CHECK(st.motors_enabled);
    CHECK_NEAR(st.measured_v_mps, 0.6, 0.02);
    CHECK_NEAR(st.measured_w_rad_s, 0.5, 0.04);
    CHECK_NEAR(st.yaw_rate_rad_s, 0.5, 0.04);
    CHECK(st.left_travel_mm < st.right_travel_mm);
}

static void command_watchdog_stops_the_wheels(void)
{
    setup();
    mode(CONTROL_MODE_CAN);
    drive(0.8f, 0.0f, 1000u);
    CHECK(plant.wheel_rad_s[0] > 5.0);
    plant_run(&plant, &core, &now, 380u, &in);       /* stale after 150 ms: quick stop */
    CHECK(fabs(plant.wheel_rad_s[0]) < 0.2);
    chassis_status_t early;
    chassis_get_status(&core, &early);
    CHECK(early.motors_enabled);                     /* 400 ms: still holding zero speed */
    plant_run(&plant, &core, &now, 119u, &in);
    chassis_status_t st;
    chassis_get_status(&core, &st);
    CHECK(!st.motors_enabled);                       /* 519 ms since the last command */
    struct chassis_can_system_state_t s;
    CHECK(idle_collect(200u, &s) && s.fault_command_timeout == 1u);
    CHECK(fabs(plant.wheel_rad_s[0]) < 0.1);
    drive(0.3f, 0.0f, 500u);                          /* a fresh command clears it */
    chassis_get_status(&core, &st);
    CHECK(st.motors_enabled && !(st.faults & FAULT_COMMAND_TIMEOUT));
}

static void no_timeout_fault_before_the_first_command(void)
{
    setup();
    mode(CONTROL_MODE_CAN);                          /* the bridge's start: mode, then commands */
    struct chassis_can_system_state_t s;
    CHECK(idle_collect(700u, &s) && s.fault_command_timeout == 0u);
    chassis_status_t st;
    chassis_get_status(&core, &st);
    CHECK(!st.motors_enabled);                       /* still off until commanded */
    drive(0.3f, 0.0f, 200u);
    CHECK(idle_collect(700u, &s) && s.fault_command_timeout == 1u);   /* commands that stopped */
}

/* Milliseconds to bring the wheels from 0.8 m/s to rest with zero commands (quick or not). */
static uint32_t stop_time_ms(int quick)
{
    setup();
    mode(CONTROL_MODE_CAN);
    drive(0.8f, 0.0f, 1000u);
    uint32_t t = 0;
    while (fabs(plant.wheel_rad_s[0]) > 0.2 && t < 2000u) {
        command_q(0.0f, 0.0f, quick);
        plant_run(&plant, &core, &now, 20u, &in);
        drain();
        t += 20u;
    }
    return t;
}

static void quick_stop_brakes_harder(void)
{
    uint32_t normal = stop_time_ms(0), quick = stop_time_ms(1);
    printf("  stop from 0.8 m/s: %u ms normal, %u ms quick\n", normal, quick);
    CHECK(quick < normal);
    CHECK(quick <= 200u && normal <= 300u);
}

static void command_watchdog_boundary(void)
{
    setup();
    mode(CONTROL_MODE_CAN);
    command(0.5f, 0.0f);
    plant_run(&plant, &core, &now, 499u, &in);
    chassis_status_t st;
    chassis_get_status(&core, &st);
    CHECK(st.motors_enabled);                        /* tick at 498 ms */
    plant_run(&plant, &core, &now, 3u, &in);
    chassis_get_status(&core, &st);
    CHECK(!st.motors_enabled);                       /* tick at 501 ms */
}

static void estop_latches_until_released(void)
{
    setup();
    mode(CONTROL_MODE_CAN);
    uint8_t one = 1u;
    send(CHASSIS_CAN_E_STOP_FRAME_ID, &one, 1);
    drive(0.5f, 0.0f, 300u);
    chassis_status_t st;
    chassis_get_status(&core, &st);
    CHECK(!st.motors_enabled && (st.faults & FAULT_ESTOP));
    uint8_t clear = 0x01u;                           /* clear_faults only: the e-stop stays */
    send(CHASSIS_CAN_FAULT_CLEAR_FRAME_ID, &clear, 1);
    struct chassis_can_system_state_t s;
    CHECK(last_state(&s) && s.fault_estop == 1u && s.vehicle_state == 1u);
    in.estop_input = 1;                              /* button held: release refused */
    plant_run(&plant, &core, &now, 1u, &in);
    uint8_t release = 0x02u;
    send(CHASSIS_CAN_FAULT_CLEAR_FRAME_ID, &release, 1);
    chassis_get_status(&core, &st);
    CHECK(st.faults & FAULT_ESTOP);
    in.estop_input = 0;
    plant_run(&plant, &core, &now, 1u, &in);
    send(CHASSIS_CAN_FAULT_CLEAR_FRAME_ID, &release, 1);
    drive(0.5f, 0.0f, 300u);
    chassis_get_status(&core, &st);
    CHECK(st.motors_enabled && !(st.faults & FAULT_ESTOP));
}

static void feedback_schedule(void)
{
    setup();
    int counts[4] = {0, 0, 0, 0};
    chassis_outputs_t out;
    for (uint32_t t = 0; t < 1000u; t++) {
        chassis_tick(&core, &in, now++, &out);
        can_frame_t f;
        while (chassis_pop_tx(&core, &f)) {
            if (f.id == CHASSIS_CAN_SYSTEM_STATE_FRAME_ID) counts[0]++;
            if (f.id == CHASSIS_CAN_MOTION_STATE_FRAME_ID) counts[1]++;
            if (f.id == CHASSIS_CAN_WHEEL_ODOMETRY_FRAME_ID) counts[2]++;
            if (f.id == CHASSIS_CAN_IMU_FRAME_ID) counts[3]++;
        }
    }
    CHECK(counts[0] == 10 && counts[1] == 50 && counts[2] == 50 && counts[3] == 50);
}

static void gyro_loss_and_battery_faults(void)
{
    setup();
    in.gyro_ok = 0;
    in.battery_v = 20.0f;
    plant_run(&plant, &core, &now, 60u, &in);
    chassis_status_t st;
    chassis_get_status(&core, &st);
    CHECK(st.faults & FAULT_IMU);
    CHECK(st.faults & FAULT_BATTERY_LOW);
    in.gyro_ok = 1;
    in.battery_v = 24.0f;
    plant_run(&plant, &core, &now, 10u, &in);
    chassis_get_status(&core, &st);
    CHECK((st.faults & FAULT_IMU) && !(st.faults & FAULT_BATTERY_LOW));   /* IMU latched */
    uint8_t clear = 0x01u;
    send(CHASSIS_CAN_FAULT_CLEAR_FRAME_ID, &clear, 1);
    chassis_get_status(&core, &st);
    CHECK(!(st.faults & FAULT_IMU));
}

static void stalled_wheel_latches_a_fault(void)
{
    setup();
    mode(CONTROL_MODE_CAN);
    plant.time_constant_s = 1e9;   /* the motors do not move whatever the duty */
    drive(1.0f, 0.0f, 1200u);
    chassis_status_t st;
    chassis_get_status(&core, &st);
    CHECK((st.faults & FAULT_MOTOR_STALL) && !st.motors_enabled);
}

static void watchdog_reset_is_reported(void)
{
    chassis_params_t p;
    chassis_default_params(&p);
    chassis_init(&core, &p, 1, 0u);
    chassis_status_t st;
    chassis_get_status(&core, &st);
    CHECK(st.faults & FAULT_WATCHDOG_RESET);
}

static void clock_fault_is_reported_and_not_cleared_while_it_holds(void)
{
    setup();
    chassis_set_board_faults(&core, FAULT_CLOCK);      /* HSE dead: the board runs on the HSI */
    mode(CONTROL_MODE_CAN);
    drive(0.4f, 0.0f, 300u);
    command(0.4f, 0.0f);
    plant_run(&plant, &core, &now, 100u, &in);        /* one SystemState period, undrained */
    struct chassis_can_system_state_t s;
    CHECK(last_state(&s) && s.fault_clock == 1u && s.fault_can_init == 0u);
    chassis_status_t st;
    chassis_get_status(&core, &st);
    CHECK(st.motors_enabled);                          /* on the HSI the rest works */
    uint8_t clear = 0x01u;
    send(CHASSIS_CAN_FAULT_CLEAR_FRAME_ID, &clear, 1);
    CHECK(last_state(&s) && s.fault_clock == 1u);      /* still on the HSI: still told */
    chassis_get_status(&core, &st);
    CHECK(st.faults & FAULT_CLOCK);
}

static void can_init_timeout_keeps_the_motors_off_until_the_bus_comes_up(void)
{
    setup();
    chassis_set_board_faults(&core, FAULT_CAN_INIT);   /* bus stuck dominant at power-up */
    mode(CONTROL_MODE_CAN);                            /* (the frames a test can still inject) */
    drive(0.4f, 0.0f, 300u);
    chassis_status_t st;
    chassis_get_status(&core, &st);
    CHECK(!st.motors_enabled && (st.faults & FAULT_CAN_INIT));
    uint8_t clear = 0x01u;
    send(CHASSIS_CAN_FAULT_CLEAR_FRAME_ID, &clear, 1);
    chassis_get_status(&core, &st);
    CHECK(st.faults & FAULT_CAN_INIT);                 /* a clear cannot clear what still holds */
    chassis_set_board_faults(&core, 0u);               /* the bus appeared */
    drive(0.4f, 0.0f, 300u);
    struct chassis_can_system_state_t s;
    chassis_get_status(&core, &st);
    CHECK(st.motors_enabled);                          /* goes on as at a normal start */
    command(0.4f, 0.0f);
    plant_run(&plant, &core, &now, 100u, &in);
    CHECK(last_state(&s) && s.fault_can_init == 1u);   /* latched: the late bus is told */
    send(CHASSIS_CAN_FAULT_CLEAR_FRAME_ID, &clear, 1);
    CHECK(last_state(&s) && s.fault_can_init == 0u);   /* gone now, so the clear clears it */
    chassis_set_board_faults(&core, 0xFFFFFFFFu);      /* only board bits are taken */
    chassis_get_status(&core, &st);
    CHECK((st.faults & ~(FAULTS_BOARD | FAULT_COMMAND_TIMEOUT)) == 0u);
}

void test_chassis(void)
{
    RUN(standby_ignores_motion_commands);
    RUN(reaches_the_commanded_velocity);
    RUN(command_watchdog_stops_the_wheels);
    RUN(command_watchdog_boundary);
    RUN(no_timeout_fault_before_the_first_command);
    RUN(quick_stop_brakes_harder);
    RUN(estop_latches_until_released);
    RUN(feedback_schedule);
    RUN(gyro_loss_and_battery_faults);
    RUN(stalled_wheel_latches_a_fault);
    RUN(watchdog_reset_is_reported);
    RUN(clock_fault_is_reported_and_not_cleared_while_it_holds);
    RUN(can_init_timeout_keeps_the_motors_off_until_the_bus_comes_up);
}
