/* The firmware's loop: one core tick per millisecond, the watchdog fed only after a tick has
 * run end to end (a hung sensor read or a stuck loop resets the board within 100 ms). */
#include "board.h"
#include "chassis.h"

static chassis_t core;

int main(void)
{
    int watchdog_reset = iwdg_caused_reset();
    clock_init();
    systick_init();
    encoders_init();
    motors_init();
    battery_init();
    estop_init();
    int gyro_present = mpu6050_init();
    can_init();

    chassis_params_t params;
    chassis_default_params(&params);
    chassis_init(&core, &params, watchdog_reset, systick_ms());
    iwdg_start();

    can_frame_t pending_tx;
    int have_pending = 0;
    for (;;) {
        if (!systick_take_tick()) continue;
        uint32_t now = systick_ms();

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

        /* one frame may wait for a free mailbox; it is sent before anything newer */
        for (;;) {
            if (!have_pending) have_pending = chassis_pop_tx(&core, &pending_tx);
            if (!have_pending || !can_transmit(&pending_tx)) break;
            have_pending = 0;
        }
        iwdg_feed();
    }
}
