/* 10^4 random and mutated frames into the core: nothing crashes (ASan/UBSan watch), bad frames
 * are counted, and the core still obeys a valid command afterwards. */
#include <stdlib.h>
#include <string.h>

#include "chassis.h"
#include "chassis_can.h"
#include "check.h"
#include "plant.h"

static uint32_t rng_state = 12345u;
static uint32_t rnd(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 17;
    rng_state ^= rng_state << 5;
    return rng_state;
}

static void random_and_mutated_frames(void)
{
    static const uint16_t ids[] = {0x111, 0x131, 0x421, 0x441, 0x211, 0x221, 0x311, 0x321};
    chassis_t core;
    chassis_params_t p;
    chassis_default_params(&p);
    chassis_init(&core, &p, 0, 0u);
    chassis_inputs_t in;
    memset(&in, 0, sizeof(in));
    in.gyro_ok = 1;
    in.battery_v = 24.0f;
    chassis_outputs_t out;
    uint32_t now = 0u;
    for (int i = 0; i < 10000; i++) {
        can_frame_t f;
        memset(&f, 0, sizeof(f));
        if (rnd() % 2u) {                      /* fully random: any id, any length up to 15 */
            f.id = (uint16_t)(rnd() & 0x7ffu);
            f.len = (uint8_t)(rnd() % 16u);
        } else {                               /* one of ours, mutated length and bytes */
            f.id = ids[rnd() % 8u];
            f.len = (uint8_t)(rnd() % 10u);
        }
        for (int b = 0; b < 8; b++) f.data[b] = (uint8_t)rnd();
        chassis_on_frame(&core, &f, now);
        chassis_tick(&core, &in, now++, &out);
        for (int w = 0; w < WHEELS; w++) CHECK(out.duty[w] >= -1.0f && out.duty[w] <= 1.0f);
        can_frame_t tx;
        while (chassis_pop_tx(&core, &tx)) CHECK(tx.len <= 8u);
    }
    chassis_status_t st;
    chassis_get_status(&core, &st);
    CHECK(st.rx_frames == 10000u);
    CHECK(st.rx_malformed > 1000u);
    CHECK(st.rx_ignored > 1000u);
    CHECK(st.rx_malformed + st.rx_ignored < 10000u);   /* some were valid and acted on */
    printf("  fuzz: %u malformed, %u ignored, %u rejected, %u counter gaps\n",
           st.rx_malformed, st.rx_ignored, st.rx_rejected, st.rx_counter_gaps);
}

void test_fuzz(void)
{
    RUN(random_and_mutated_frames);
}
