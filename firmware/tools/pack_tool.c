/* Packs messages with the cantools-generated C code, for the Python cross-check test.
 * stdin:  one message per line: "Name signal=raw signal=raw ..." (raw integer values)
 * stdout: the packed bytes in hex, one line each ("error" when the name is unknown). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "chassis_can.h"

static long long field(const char *line, const char *name)
{
    char key[64];
    snprintf(key, sizeof(key), " %s=", name);
    const char *at = strstr(line, key);
    return at ? strtoll(at + strlen(key), NULL, 10) : 0;
}

#define F(s, n) (s).n = (__typeof__((s).n))field(line, #n)

static int pack(const char *line, uint8_t *out)
{
    if (strncmp(line, "MotionCommand ", 14) == 0) {
        struct chassis_can_motion_command_t s;
        F(s, linear_velocity); F(s, angular_velocity); F(s, quick_stop); F(s, counter);
        return chassis_can_motion_command_pack(out, &s, 8);
    }
    if (strncmp(line, "EStop ", 6) == 0) {
        struct chassis_can_e_stop_t s;
        F(s, engage);
        return chassis_can_e_stop_pack(out, &s, 8);
    }
    if (strncmp(line, "SystemState ", 12) == 0) {
        struct chassis_can_system_state_t s;
        F(s, vehicle_state); F(s, control_mode); F(s, battery_voltage);
        F(s, fault_command_timeout); F(s, fault_estop); F(s, fault_battery_low); F(s, fault_motor_stall);
        F(s, fault_imu); F(s, fault_can_rx); F(s, fault_watchdog_reset); F(s, fault_clock);
        F(s, fault_can_init); F(s, rx_error_count); F(s, counter);
        return chassis_can_system_state_pack(out, &s, 8);
    }
    if (strncmp(line, "MotionState ", 12) == 0) {
        struct chassis_can_motion_state_t s;
        F(s, linear_velocity); F(s, angular_velocity); F(s, counter);
        return chassis_can_motion_state_pack(out, &s, 8);
    }
    if (strncmp(line, "WheelOdometry ", 14) == 0) {
        struct chassis_can_wheel_odometry_t s;
        F(s, left_travel); F(s, right_travel);
        return chassis_can_wheel_odometry_pack(out, &s, 8);
    }
    if (strncmp(line, "Imu ", 4) == 0) {
        struct chassis_can_imu_t s;
        F(s, yaw_rate); F(s, yaw); F(s, gyro_ok); F(s, counter);
        return chassis_can_imu_pack(out, &s, 8);
    }
    if (strncmp(line, "ControlModeRequest ", 19) == 0) {
        struct chassis_can_control_mode_request_t s;
        F(s, control_mode);
        return chassis_can_control_mode_request_pack(out, &s, 8);
    }
    if (strncmp(line, "FaultClear ", 11) == 0) {
        struct chassis_can_fault_clear_t s;
        F(s, clear_faults); F(s, release_estop);
        return chassis_can_fault_clear_pack(out, &s, 8);
    }
    return -1;
}

int main(void)
{
    char line[512];
    while (fgets(line, sizeof(line), stdin)) {
        line[strcspn(line, "\n")] = ' ';
        uint8_t out[8];
        int n = pack(line, out);
        if (n < 0) {
            puts("error");
            continue;
        }
        for (int i = 0; i < n; i++) printf("%02x", out[i]);
        putchar('\n');
    }
    return 0;
}
