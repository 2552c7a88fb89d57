/* Fault bits, in the order of the SystemState fault signals in firmware/can/chassis.dbc
 * (bits 0..7: byte 4, start bit 32 + k; bit 8: byte 6, start bit 48, byte 5 being the receive
 * error count). */
#ifndef DOMPI_FAULTS_H
#define DOMPI_FAULTS_H

#define FAULT_COMMAND_TIMEOUT  (1u << 0)   /* live: no motion command for the timeout */
#define FAULT_ESTOP            (1u << 1)   /* latched until FaultClear.release_estop */
#define FAULT_BATTERY_LOW      (1u << 2)   /* live */
#define FAULT_MOTOR_STALL      (1u << 3)   /* latched: a wheel driven hard did not turn */
#define FAULT_IMU              (1u << 4)   /* latched: the gyro stopped answering */
#define FAULT_CAN_RX           (1u << 5)   /* latched: a malformed frame arrived */
#define FAULT_WATCHDOG_RESET   (1u << 6)   /* latched: the last reset was the IWDG */
#define FAULT_CLOCK            (1u << 7)   /* board: HSE or PLL failed, running on the 16 MHz HSI */
#define FAULT_CAN_INIT         (1u << 8)   /* board: bxCAN could not enter or leave init mode */

/* Board faults are conditions the board reports while they hold (chassis_set_board_faults):
 * latched, so a bus that came up late is still told, and never cleared while present. */
#define FAULTS_BOARD    (FAULT_CLOCK | FAULT_CAN_INIT)

#define FAULTS_LIVE     (FAULT_COMMAND_TIMEOUT | FAULT_BATTERY_LOW)
#define FAULTS_STOPPING (FAULT_ESTOP | FAULT_MOTOR_STALL)

#endif
