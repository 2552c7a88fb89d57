/* TIM1 channels 1..4 drive the four H-bridges at 20 kHz (168 MHz / 8400, or 16 MHz / 800 on the
 * HSI); PD0..PD3 set each direction, PD4 enables the drivers. Disabled means duty 0 and drivers
 * off (wheels braked). */
#include "board.h"
#include "registers.h"

#define PWM_HZ 20000u

static uint32_t pwm_period = 8400u;

void motors_init(uint32_t timer_hz)
{
    pwm_period = timer_hz / PWM_HZ;
    RCC_AHB1ENR |= RCC_AHB1ENR_GPIOD | RCC_AHB1ENR_GPIOE;
    RCC_APB2ENR |= RCC_APB2ENR_TIM1;
    static const unsigned pwm_pins[4] = {9u, 11u, 13u, 14u};
    for (unsigned i = 0; i < 4u; i++) {
        gpio_set_mode(GPIOE_BASE, pwm_pins[i], GPIO_MODE_AF, 1u);
        gpio_set_mode(GPIOD_BASE, i, GPIO_MODE_OUTPUT, 0u);
    }
    gpio_set_mode(GPIOD_BASE, 4u, GPIO_MODE_OUTPUT, 0u);
    GPIO_BSRR(GPIOD_BASE) = 1u << (16u + 4u);            /* drivers off until the first tick */

    TIM_PSC(TIM1_BASE) = 0u;
    TIM_ARR(TIM1_BASE) = pwm_period - 1u;
    /* PWM mode 1 with preload on all four channels */
    TIM_CCMR1(TIM1_BASE) = (6u << 4) | (1u << 3) | (6u << 12) | (1u << 11);
    TIM_CCMR2(TIM1_BASE) = (6u << 4) | (1u << 3) | (6u << 12) | (1u << 11);
    TIM_CCER(TIM1_BASE) = (1u << 0) | (1u << 4) | (1u << 8) | (1u << 12);
    for (unsigned ch = 1; ch <= 4u; ch++) TIM_CCR(TIM1_BASE, ch) = 0u;
    TIM_BDTR(TIM1_BASE) = TIM_BDTR_MOE;
    TIM_CR1(TIM1_BASE) = TIM_CR1_ARPE;
    TIM_EGR(TIM1_BASE) = TIM_EGR_UG;
    TIM_CR1(TIM1_BASE) |= TIM_CR1_CEN;
}

void motors_apply(const float duty[4], int enable)
{
    for (unsigned i = 0; i < 4u; i++) {
        float d = enable ? duty[i] : 0.0f;
        int reverse = d < 0.0f;
        float mag = reverse ? -d : d;
        if (mag > 1.0f) mag = 1.0f;
        GPIO_BSRR(GPIOD_BASE) = reverse ? (1u << i) : (1u << (16u + i));
        TIM_CCR(TIM1_BASE, i + 1u) = (uint32_t)(mag * (float)(pwm_period - 1u));
    }
    GPIO_BSRR(GPIOD_BASE) = enable ? (1u << 4) : (1u << (16u + 4u));
}
