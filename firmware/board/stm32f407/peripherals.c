/* The small ones: battery ADC, independent watchdog, e-stop input. */
#include "board.h"
#include "registers.h"

#define BATTERY_DIVIDER 11.0f     /* 100 k / 10 k */
#define ADC_FULL_SCALE_V 3.3f

void battery_init(void)
{
    RCC_AHB1ENR |= RCC_AHB1ENR_GPIOC;
    RCC_APB2ENR |= RCC_APB2ENR_ADC1;
    gpio_set_mode(GPIOC_BASE, 0u, GPIO_MODE_ANALOG, 0u);
    ADC_CCR = (ADC_CCR & ~(3u << 16)) | (1u << 16);       /* ADC clock = APB2 / 4 = 21 MHz */
    ADC_SMPR1 = 7u;                                       /* channel 10: 480 cycles */
    ADC_SQR3 = 10u;
    ADC_CR2 = ADC_CR2_ADON;
    ADC_CR2 |= ADC_CR2_SWSTART;
}

/* Returns the last conversion and starts the next: never waits in the control tick. */
float battery_read_v(void)
{
    static float last_v = 0.0f;
    if (ADC_SR & ADC_SR_EOC) {
        last_v = (float)(ADC_DR & 0xFFFu) / 4095.0f * ADC_FULL_SCALE_V * BATTERY_DIVIDER;
        ADC_CR2 |= ADC_CR2_SWSTART;
    }
    return last_v;
}

int iwdg_caused_reset(void)
{
    int caused = (RCC_CSR & RCC_CSR_IWDGRSTF) != 0u;
    RCC_CSR |= RCC_CSR_RMVF;
    return caused;
}

/* LSI ≈ 32 kHz ÷ 8 = 4 kHz; reload 400 => 100 ms. */
void iwdg_start(void)
{
    IWDG_KR = 0x5555u;
    IWDG_PR = 1u;
    IWDG_RLR = 400u;
    while (IWDG_SR & 3u) {}
    IWDG_KR = 0xCCCCu;
}

void iwdg_feed(void) { IWDG_KR = 0xAAAAu; }

void estop_init(void)
{
    RCC_AHB1ENR |= RCC_AHB1ENR_GPIOC;
    gpio_set_mode(GPIOC_BASE, 13u, GPIO_MODE_INPUT, 0u);
    GPIO_PUPDR(GPIOC_BASE) = (GPIO_PUPDR(GPIOC_BASE) & ~(3u << 26)) | (1u << 26);   /* pull-up */
}

int estop_pressed(void) { return (GPIO_IDR(GPIOC_BASE) & (1u << 13)) == 0u; }
