/* The firmware's loop: one core tick per millisecond, the watchdog fed only after a tick has
 * run end to end (a hung sensor read or a stuck loop resets the board within 100 ms).
 *
 * Bring-up never waits without bound: SysTick runs first, on the reset clock, as the time base
 * of every wait on a hardware flag; the independent watchdog next, with a timeout the bounded
 * bring-up fits in, fed after each step. A dead crystal leaves the board on the HSI with
 * FAULT_CLOCK; a CAN controller that cannot leave init mode leaves FAULT_CAN_INIT (motors off)
 * and is serviced from the loop until the bus comes up. */
#include "board.h"
#include "chassis.h"
#include "faults.h"

#define BOOT_WATCHDOG_MS 1000u    /* HSE 100 + PLL 10 + switch 10 + CAN 20 + I2C, with room */
#define LOOP_WATCHDOG_MS 100u
#define CAN_RETRY_MS 100u

static chassis_t core;

static uint32_t board_faults(const clock_info_t *clk, int can_up)
{
    return (clk->fault ? FAULT_CLOCK : 0u) | (can_up ? 0u : FAULT_CAN_INIT);
}

int main(void)
{
    int watchdog_reset = iwdg_caused_reset();
    systick_init(HSI_CLOCK_HZ);
    iwdg_start(BOOT_WATCHDOG_MS);
    clock_info_t clk = clock_init();
    systick_init(clk.core_hz);
    iwdg_feed();
    encoders_init();
    motors_init(clk.apb2_timer_hz);
    battery_init();
    estop_init();
    iwdg_feed();
    int gyro_present = mpu6050_init();
    iwdg_feed();
    can_init();
    int can_up = can_start(clk.apb1_hz);
    iwdg_feed();

    chassis_params_t params;
    chassis_default_params(&params);
    chassis_init(&core, &params, watchdog_reset, systick_ms());
    chassis_set_board_faults(&core, board_faults(&clk, can_up));
    iwdg_start(LOOP_WATCHDOG_MS);

    can_frame_t pending_tx;
    int have_pending = 0;
    uint32_t last_can_try = systick_ms();
    while (systick_take_tick()) {}     /* the bring-up's milliseconds are not ticks to catch up */
    for (;;) {
        if (!systick_take_tick()) continue;
        uint32_t now = systick_ms();

        if (!can_up && now - last_can_try >= CAN_RETRY_MS) {
            last_can_try = now;
            can_up = can_service(clk.apb1_hz);
            chassis_set_board_faults(&core, board_faults(&clk, can_up));
        }

        can_frame_t rx;
        while (can_receive(&rx)) chassis_on_frame(&core, &rx, now);

        chassis_inputs_t in;
        encoders_read(in.encoder);
        in.gyro_ok = gyro_present && mpu6050_read_gyro_z(&in.gyro_z_rad_s);
        if (!in.gyro_ok) in.gyro_z_rad_s = 0.0f;
        in.battery_v = battery_read_v();
        in.estop_input = estop_pressed();

        chassis_outputs_t out;
        chassis_tick(&core, &in, now, &out);
        motors_apply(out.duty, out.enable);

        /* one frame may wait for a free mailbox; it is sent before anything newer (while CAN is
         * down the core's queue fills and counts what it drops) */
        for (;;) {
            if (!can_up) break;
            if (!have_pending) have_pending = chassis_pop_tx(&core, &pending_tx);
            if (!have_pending || !can_transmit(&pending_tx)) break;
            have_pending = 0;
        }
        iwdg_feed();
    }
}
