/* Four timers in encoder mode 3 (count on both edges of both channels, x4), 16-bit counts:
 * the core unwraps them. Wheel order FL (TIM2), RL (TIM3), FR (TIM4), RR (TIM5). */
#include "board.h"
#include "registers.h"

static const uint32_t timers[4] = {TIM2_BASE, TIM3_BASE, TIM4_BASE, TIM5_BASE};

void encoders_init(void)
{
    RCC_AHB1ENR |= RCC_AHB1ENR_GPIOA | RCC_AHB1ENR_GPIOB | RCC_AHB1ENR_GPIOD;
    RCC_APB1ENR |= RCC_APB1ENR_TIM2 | RCC_APB1ENR_TIM3 | RCC_APB1ENR_TIM4 | RCC_APB1ENR_TIM5;
    gpio_set_mode(GPIOA_BASE, 15u, GPIO_MODE_AF, 1u);   /* TIM2 CH1 */
    gpio_set_mode(GPIOB_BASE, 3u, GPIO_MODE_AF, 1u);    /* TIM2 CH2 */
    gpio_set_mode(GPIOA_BASE, 6u, GPIO_MODE_AF, 2u);    /* TIM3 CH1 */
    gpio_set_mode(GPIOA_BASE, 7u, GPIO_MODE_AF, 2u);    /* TIM3 CH2 */
    gpio_set_mode(GPIOD_BASE, 12u, GPIO_MODE_AF, 2u);   /* TIM4 CH1 */
    gpio_set_mode(GPIOD_BASE, 13u, GPIO_MODE_AF, 2u);   /* TIM4 CH2 */
    gpio_set_mode(GPIOA_BASE, 0u, GPIO_MODE_AF, 2u);    /* TIM5 CH1 */
    gpio_set_mode(GPIOA_BASE, 1u, GPIO_MODE_AF, 2u);    /* TIM5 CH2 */
    for (unsigned i = 0; i < 4u; i++) {
        uint32_t t = timers[i];
        TIM_SMCR(t) = 3u;                               /* SMS = encoder mode 3 */
        TIM_CCMR1(t) = (1u << 0) | (1u << 8)            /* CC1S = TI1, CC2S = TI2 */
                     | (3u << 4) | (3u << 12);          /* input filter: 8 samples */
        TIM_CCER(t) = 0u;                               /* both rising, non-inverted */
        TIM_ARR(t) = 0xFFFFu;
        TIM_CNT(t) = 0u;
        TIM_CR1(t) = TIM_CR1_CEN;
    }
}

void encoders_read(uint16_t counts[4])
{
    for (unsigned i = 0; i < 4u; i++) counts[i] = (uint16_t)TIM_CNT(timers[i]);
}
