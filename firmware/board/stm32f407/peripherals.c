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

/* LSI ≈ 32 kHz ÷ 32 = 1 kHz, so the reload is the timeout in ms. Started before the clocks
 * (the LSI needs nothing else) with a timeout long enough for the bounded bring-up, then
 * shortened for the loop. It runs from the first write (0xCCCC, reset timeout 512 ms); the
 * prescaler and reload are written once a previous update has been taken (PVU/RVU clear),
 * and those waits are bounded too, by SysTick, which must already run. */
void iwdg_start(uint32_t timeout_ms)
{
    if (timeout_ms < 4u) timeout_ms = 4u;
    if (timeout_ms > 4095u) timeout_ms = 4095u;
    IWDG_KR = 0xCCCCu;
    (void)wait_flags(&IWDG_SR, 3u, 0u, 20u);
    IWDG_KR = 0x5555u;
    IWDG_PR = 3u;                                         /* ÷32 */
    IWDG_RLR = timeout_ms;
    (void)wait_flags(&IWDG_SR, 3u, 0u, 20u);
    IWDG_KR = 0xAAAAu;
}

void iwdg_feed(void) { IWDG_KR = 0xAAAAu; }

void estop_init(void)
{
    RCC_AHB1ENR |= RCC_AHB1ENR_GPIOC;
    gpio_set_mode(GPIOC_BASE, 13u, GPIO_MODE_INPUT, 0u);
    GPIO_PUPDR(GPIOC_BASE) = (GPIO_PUPDR(GPIOC_BASE) & ~(3u << 26)) | (1u << 26);   /* pull-up */
}

int estop_pressed(void) { return (GPIO_IDR(GPIOC_BASE) & (1u << 13)) == 0u; }
