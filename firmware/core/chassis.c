#include "chassis.h"

#include <string.h>

#include "chassis_can.h"
#include "faults.h"

enum { TX_SYSTEM, TX_MOTION, TX_IMU };

static float clampf(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }
static float absf(float x) { return x < 0.0f ? -x : x; }
static float approach(float from, float to, float step)
{
    return to > from + step ? from + step : (to < from - step ? from - step : to);
}

static int16_t to_scaled16(float x, float scale)
{
    float s = clampf(x * scale, -32768.0f, 32767.0f);
    return (int16_t)(s < 0.0f ? s - 0.5f : s + 0.5f);
}

static uint32_t faults(const chassis_t *c) { return c->latched_faults | c->live_faults; }

void chassis_init(chassis_t *c, const chassis_params_t *params, int watchdog_reset, uint32_t now_ms)
{
    memset(c, 0, sizeof(*c));
    c->params = *params;
    c->control_mode = CONTROL_MODE_STANDBY;
    if (watchdog_reset) c->latched_faults |= FAULT_WATCHDOG_RESET;
    command_watchdog_init(&c->watchdog);
    for (int i = 0; i < WHEELS; i++) {
        pid_init(&c->pid[i], params->pid_kp, params->pid_ki, params->pid_kd, params->pid_feedforward,
                 -1.0f, 1.0f);
    }
    odometry_init(&c->odom);
    yaw_filter_init(&c->yaw);
    tx_queue_init(&c->tx);
    c->next_fast_ms = now_ms;
    c->next_slow_ms = now_ms;
    c->last_tick_ms = now_ms;
}

/* ---- transmit ------------------------------------------------------------------------- */

static void push(chassis_t *c, uint16_t id, const uint8_t *data, int len)
{
    if (len < 0) return;  /* the generated pack only fails on a short buffer */
    can_frame_t f;
    memset(&f, 0, sizeof(f));
    f.id = id;
    f.len = (uint8_t)len;
    memcpy(f.data, data, (size_t)len);
    tx_queue_push(&c->tx, &f);
}

static void send_system_state(chassis_t *c)
{
    struct chassis_can_system_state_t s;
    memset(&s, 0, sizeof(s));
    uint32_t f = faults(c);
    if (f & FAULT_ESTOP) s.vehicle_state = CHASSIS_CAN_SYSTEM_STATE_VEHICLE_STATE_ESTOP_CHOICE;
    else if (f & FAULTS_STOPPING) s.vehicle_state = CHASSIS_CAN_SYSTEM_STATE_VEHICLE_STATE_EXCEPTION_CHOICE;
    else s.vehicle_state = CHASSIS_CAN_SYSTEM_STATE_VEHICLE_STATE_NORMAL_CHOICE;
    s.control_mode = (uint8_t)c->control_mode;
    s.battery_voltage = (uint16_t)(clampf(c->battery_v, 0.0f, 6553.5f) * 10.0f + 0.5f);
    s.fault_command_timeout = (f & FAULT_COMMAND_TIMEOUT) != 0u;
    s.fault_estop = (f & FAULT_ESTOP) != 0u;
    s.fault_battery_low = (f & FAULT_BATTERY_LOW) != 0u;
    s.fault_motor_stall = (f & FAULT_MOTOR_STALL) != 0u;
    s.fault_imu = (f & FAULT_IMU) != 0u;
    s.fault_can_rx = (f & FAULT_CAN_RX) != 0u;
    s.fault_watchdog_reset = (f & FAULT_WATCHDOG_RESET) != 0u;
    s.fault_clock = (f & FAULT_CLOCK) != 0u;
    s.fault_can_init = (f & FAULT_CAN_INIT) != 0u;
    s.rx_error_count = (uint8_t)(c->counters.rx_malformed & 0xffu);
    s.counter = c->tx_counter[TX_SYSTEM]++;
    uint8_t buf[8];
    push(c, CHASSIS_CAN_SYSTEM_STATE_FRAME_ID, buf, chassis_can_system_state_pack(buf, &s, sizeof(buf)));
}

static void send_fast_frames(chassis_t *c)
{
    uint8_t buf[8];

    struct chassis_can_motion_state_t m;
    memset(&m, 0, sizeof(m));
    m.linear_velocity = to_scaled16(c->measured_v, 1000.0f);
    m.angular_velocity = to_scaled16(c->measured_w, 1000.0f);
    m.counter = c->tx_counter[TX_MOTION]++;
    push(c, CHASSIS_CAN_MOTION_STATE_FRAME_ID, buf, chassis_can_motion_state_pack(buf, &m, sizeof(buf)));

    struct chassis_can_imu_t imu;
    memset(&imu, 0, sizeof(imu));
    imu.yaw_rate = to_scaled16(c->yaw.x[1], 1000.0f);
    imu.yaw = to_scaled16(c->yaw.x[0], 10000.0f);
    imu.gyro_ok = (faults(c) & FAULT_IMU) == 0u;
    imu.counter = c->tx_counter[TX_IMU]++;
    push(c, CHASSIS_CAN_IMU_FRAME_ID, buf, chassis_can_imu_pack(buf, &imu, sizeof(buf)));

    /* the wheel travel last: the bridge integrates odometry when it arrives, with this
       period's IMU yaw (sent first) rather than the last period's, 20 ms older */
    struct chassis_can_wheel_odometry_t o;
    o.left_travel = odometry_side_travel_mm(&c->odom, &c->params, 0);
    o.right_travel = odometry_side_travel_mm(&c->odom, &c->params, 1);
    push(c, CHASSIS_CAN_WHEEL_ODOMETRY_FRAME_ID, buf, chassis_can_wheel_odometry_pack(buf, &o, sizeof(buf)));
}

/* ---- receive -------------------------------------------------------------------------- */

static void malformed(chassis_t *c)
{
    c->counters.rx_malformed++;
    c->latched_faults |= FAULT_CAN_RX;
}

static void on_motion_command(chassis_t *c, const can_frame_t *f, uint32_t now_ms)
{
    struct chassis_can_motion_command_t m;
    if (f->len != CHASSIS_CAN_MOTION_COMMAND_LENGTH || chassis_can_motion_command_unpack(&m, f->data, f->len) < 0) {
        malformed(c);
        return;
    }
    if (c->have_cmd_counter && m.counter != (uint8_t)(c->last_cmd_counter + 1u)) c->counters.rx_counter_gaps++;
    c->have_cmd_counter = 1;
    c->last_cmd_counter = m.counter;
    if (c->control_mode != CONTROL_MODE_CAN) {
        c->counters.rx_rejected++;
        return;
    }
    c->target_v = clampf((float)m.linear_velocity / 1000.0f, -c->params.max_linear_mps, c->params.max_linear_mps);
    c->target_w = clampf((float)m.angular_velocity / 1000.0f, -c->params.max_angular_rad_s, c->params.max_angular_rad_s);
    c->quick_stop = m.quick_stop != 0u;
    command_watchdog_feed(&c->watchdog, now_ms);
}

static void on_control_mode(chassis_t *c, const can_frame_t *f)
{
    struct chassis_can_control_mode_request_t m;
    if (f->len != CHASSIS_CAN_CONTROL_MODE_REQUEST_LENGTH || chassis_can_control_mode_request_unpack(&m, f->data, f->len) < 0
        || !chassis_can_control_mode_request_control_mode_is_in_range(m.control_mode)) {
        malformed(c);
        return;
    }
    if (m.control_mode != c->control_mode) {
        c->control_mode = m.control_mode;
        c->target_v = 0.0f;
        c->target_w = 0.0f;
        command_watchdog_init(&c->watchdog);  /* a fresh command is needed in the new mode */
        send_system_state(c);
    }
}

static void on_estop(chassis_t *c, const can_frame_t *f)
{
    struct chassis_can_e_stop_t m;
    if (f->len != CHASSIS_CAN_E_STOP_LENGTH || chassis_can_e_stop_unpack(&m, f->data, f->len) < 0
        || !chassis_can_e_stop_engage_is_in_range(m.engage)) {
        malformed(c);
        return;
    }
    if (m.engage && !(c->latched_faults & FAULT_ESTOP)) {
        c->latched_faults |= FAULT_ESTOP;
        send_system_state(c);
    }
}

static void on_fault_clear(chassis_t *c, const can_frame_t *f, int estop_input)
{
    struct chassis_can_fault_clear_t m;
    if (f->len != CHASSIS_CAN_FAULT_CLEAR_LENGTH || chassis_can_fault_clear_unpack(&m, f->data, f->len) < 0
        || (f->data[0] & 0xfcu) != 0u) {
        malformed(c);
        return;
    }
    if (m.clear_faults) c->latched_faults &= FAULT_ESTOP | c->board_faults;
    if (m.release_estop && !estop_input) c->latched_faults &= ~FAULT_ESTOP;
    for (int i = 0; i < WHEELS; i++) c->stall_ms[i] = 0u;
    send_system_state(c);
}

void chassis_on_frame(chassis_t *c, const can_frame_t *frame, uint32_t now_ms)
{
    c->counters.rx_frames++;
    if (frame->len > 8u) {
        malformed(c);
        return;
    }
    switch (frame->id) {
    case CHASSIS_CAN_MOTION_COMMAND_FRAME_ID: on_motion_command(c, frame, now_ms); break;
    case CHASSIS_CAN_CONTROL_MODE_REQUEST_FRAME_ID: on_control_mode(c, frame); break;
    case CHASSIS_CAN_E_STOP_FRAME_ID: on_estop(c, frame); break;
    case CHASSIS_CAN_FAULT_CLEAR_FRAME_ID: on_fault_clear(c, frame, c->estop_button); break;
    default: c->counters.rx_ignored++; break;
    }
}

/* ---- control tick --------------------------------------------------------------------- */

void chassis_set_board_faults(chassis_t *c, uint32_t present)
{
    c->board_faults = present & FAULTS_BOARD;
    c->latched_faults |= c->board_faults;
}

static void update_faults(chassis_t *c, const chassis_inputs_t *in, uint32_t dt_ms)
{
    c->estop_button = in->estop_input;
    if (in->estop_input) c->latched_faults |= FAULT_ESTOP;

    c->battery_v = in->battery_v;
    if (in->battery_v < c->params.battery_low_v) c->live_faults |= FAULT_BATTERY_LOW;
    else c->live_faults &= ~FAULT_BATTERY_LOW;

    if (in->gyro_ok) c->gyro_silent_ms = 0u;
    else if (c->gyro_silent_ms < GYRO_LOSS_MS) c->gyro_silent_ms += dt_ms;
    if (c->gyro_silent_ms >= GYRO_LOSS_MS) c->latched_faults |= FAULT_IMU;

    /* a timeout is commands that stopped coming: before the first one in CAN mode the motors
     * are off (see chassis_tick) but nothing has failed yet */
    if (c->watchdog.fed && c->control_mode == CONTROL_MODE_CAN
        && command_watchdog_expired(&c->watchdog, c->last_tick_ms, c->params.command_timeout_ms))
        c->live_faults |= FAULT_COMMAND_TIMEOUT;
    else
        c->live_faults &= ~FAULT_COMMAND_TIMEOUT;
}

static void detect_stall(chassis_t *c, const float duty[WHEELS], uint32_t dt_ms)
{
    for (int i = 0; i < WHEELS; i++) {
        if (absf(duty[i]) > c->params.stall_duty && absf(c->wheel_speed[i]) < c->params.stall_speed_rad_s) {
            c->stall_ms[i] += dt_ms;
            if (c->stall_ms[i] >= c->params.stall_time_ms) c->latched_faults |= FAULT_MOTOR_STALL;
        } else {
            c->stall_ms[i] = 0u;
        }
    }
}

void chassis_tick(chassis_t *c, const chassis_inputs_t *in, uint32_t now_ms, chassis_outputs_t *out)
{
    uint32_t dt_ms = c->ticked ? (uint32_t)(now_ms - c->last_tick_ms) : 1u;
    if (dt_ms == 0u) dt_ms = 1u;
    if (dt_ms > 50u) dt_ms = 50u;  /* a stalled loop must not look like a huge motion step */
    float dt = (float)dt_ms / 1000.0f;
    c->ticked = 1;
    c->last_tick_ms = now_ms;

    odometry_update(&c->odom, &c->params, in->encoder);
    for (int i = 0; i < WHEELS; i++) c->wheel_speed[i] = odometry_wheel_speed(&c->odom, &c->params, i, 0.001f);
    wheel_speeds_t measured = {0.5f * (c->wheel_speed[0] + c->wheel_speed[1]),
                               0.5f * (c->wheel_speed[2] + c->wheel_speed[3])};
    kinematics_forward(&c->params, measured, &c->measured_v, &c->measured_w);

    update_faults(c, in, dt_ms);
    yaw_filter_predict(&c->yaw, &c->params, dt);
    if (in->gyro_ok) yaw_filter_update_gyro(&c->yaw, &c->params, in->gyro_z_rad_s);
    yaw_filter_update_wheels(&c->yaw, &c->params, c->measured_w);

    int stopped = (faults(c) & (FAULTS_STOPPING | FAULT_COMMAND_TIMEOUT)) != 0u
                  || (c->board_faults & FAULT_CAN_INIT) != 0u
                  || c->control_mode != CONTROL_MODE_CAN
                  || command_watchdog_expired(&c->watchdog, now_ms, c->params.command_timeout_ms);
    c->motors_enabled = !stopped;
    if (stopped) {
        for (int i = 0; i < WHEELS; i++) {
            out->duty[i] = 0.0f;
            pid_reset(&c->pid[i]);
            c->stall_ms[i] = 0u;
        }
        c->ramp[0] = measured.left_rad_s;      /* re-enabling starts from where the wheels are */
        c->ramp[1] = measured.right_rad_s;
        out->enable = 0;
    } else {
        /* a stale command brakes to zero under speed control before the drivers go off, so
         * the wheels are already still when the timeout cuts them */
        int stale = command_watchdog_expired(&c->watchdog, now_ms, c->params.command_stale_ms);
        wheel_speeds_t sp = stale ? (wheel_speeds_t){0.0f, 0.0f}
                                  : kinematics_inverse(&c->params, c->target_v, c->target_w);
        float step = (stale || c->quick_stop ? c->params.quick_stop_rad_s2 : c->params.max_wheel_accel_rad_s2) * dt;
        float before[2] = {c->ramp[0], c->ramp[1]};
        c->ramp[0] = approach(c->ramp[0], sp.left_rad_s, step);
        c->ramp[1] = approach(c->ramp[1], sp.right_rad_s, step);
        for (int i = 0; i < WHEELS; i++) {
            int side = i < 2 ? 0 : 1;
            float setpoint = c->ramp[side];
            float accel_ff = c->params.pid_feedforward * c->params.motor_time_constant_s
                           * (c->ramp[side] - before[side]) / dt;
            out->duty[i] = pid_step(&c->pid[i], setpoint, c->wheel_speed[i], dt, accel_ff);
        }
        out->enable = 1;
        detect_stall(c, out->duty, dt_ms);
    }

    if ((int32_t)(now_ms - c->next_fast_ms) >= 0) {
        send_fast_frames(c);
        c->next_fast_ms = now_ms + FAST_PERIOD_MS;
    }
    if ((int32_t)(now_ms - c->next_slow_ms) >= 0) {
        send_system_state(c);
        c->next_slow_ms = now_ms + SLOW_PERIOD_MS;
    }
}

int chassis_pop_tx(chassis_t *c, can_frame_t *frame) { return tx_queue_pop(&c->tx, frame); }

void chassis_get_status(const chassis_t *c, chassis_status_t *s)
{
    *s = c->counters;
    s->control_mode = c->control_mode;
    s->faults = faults(c);
    s->motors_enabled = (uint32_t)c->motors_enabled;
    s->tx_dropped = c->tx.dropped;
    s->target_v_mps = c->target_v;
    s->target_w_rad_s = c->target_w;
    s->measured_v_mps = c->measured_v;
    s->measured_w_rad_s = c->measured_w;
    s->yaw_rad = c->yaw.x[0];
    s->yaw_rate_rad_s = c->yaw.x[1];
    s->gyro_bias_rad_s = c->yaw.x[2];
    s->left_travel_mm = odometry_side_travel_mm(&c->odom, &c->params, 0);
    s->right_travel_mm = odometry_side_travel_mm(&c->odom, &c->params, 1);
}

size_t chassis_sizeof(void) { return sizeof(chassis_t); }
size_t chassis_params_sizeof(void) { return sizeof(chassis_params_t); }
size_t chassis_status_sizeof(void) { return sizeof(chassis_status_t); }
