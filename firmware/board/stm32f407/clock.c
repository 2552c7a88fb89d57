/* 168 MHz from the 8 MHz HSE: PLLM 8 (1 MHz), PLLN 336 (VCO 336 MHz), PLLP 2 (168 MHz),
 * PLLQ 7 (48 MHz USB/SDIO); AHB 168, APB1 42 (÷4), APB2 84 (÷2); flash 5 wait states.
 * Every step waits a bounded time; if the crystal does not start, the PLL does not lock or the
 * switch does not take, the board stays on the 16 MHz HSI (AHB = APB1 = APB2 = 16 MHz) and
 * says so: the rest of the firmware computes its timings from the clock it got. */
#include "board.h"
#include "registers.h"

#define HSE_TIMEOUT_MS   100u     /* ST's HSE_STARTUP_TIMEOUT; a crystal starts in 2 ms or so */
#define PLL_TIMEOUT_MS   10u      /* lock takes about 0.1 ms */
#define SWITCH_TIMEOUT_MS 10u

static clock_info_t current = {HSI_CLOCK_HZ, HSI_CLOCK_HZ, HSI_CLOCK_HZ, 0};

static clock_info_t on_hsi(void)
{
    RCC_CFGR = 0u;                                        /* SW = HSI, all buses ÷1 */
    RCC_CR &= ~(RCC_CR_PLLON | RCC_CR_HSEON);
    current = (clock_info_t){HSI_CLOCK_HZ, HSI_CLOCK_HZ, HSI_CLOCK_HZ, 1};
    return current;
}

clock_info_t clock_init(void)
{
    RCC_CR |= RCC_CR_HSEON;
    if (!wait_flags(&RCC_CR, RCC_CR_HSERDY, RCC_CR_HSERDY, HSE_TIMEOUT_MS)) return on_hsi();

    RCC_APB1ENR |= RCC_APB1ENR_PWR;
    PWR_CR |= PWR_CR_VOS;                                 /* regulator scale 1 for 168 MHz */

    const uint32_t pllm = 8u, plln = 336u, pllp_bits = 0u /* ÷2 */, pllq = 7u;
    RCC_PLLCFGR = pllm | (plln << 6) | (pllp_bits << 16) | RCC_PLLCFGR_SRC_HSE | (pllq << 24);
    RCC_CR |= RCC_CR_PLLON;
    if (!wait_flags(&RCC_CR, RCC_CR_PLLRDY, RCC_CR_PLLRDY, PLL_TIMEOUT_MS)) return on_hsi();

    /* wait states before the clock rises (more than needed is only slower, never wrong) */
    FLASH_ACR = FLASH_ACR_LATENCY_5WS | FLASH_ACR_PRFTEN | FLASH_ACR_ICEN | FLASH_ACR_DCEN;
    RCC_CFGR = RCC_CFGR_PPRE1_DIV4 | RCC_CFGR_PPRE2_DIV2 | RCC_CFGR_SW_PLL;   /* AHB ÷1 */
    if (!wait_flags(&RCC_CFGR, RCC_CFGR_SWS_MASK, RCC_CFGR_SWS_PLL, SWITCH_TIMEOUT_MS)) return on_hsi();
    current = (clock_info_t){168000000u, 42000000u, 168000000u, 0};
    return current;
}

clock_info_t clock_current(void) { return current; }

void gpio_set_mode(uint32_t port, unsigned pin, unsigned mode, unsigned af)
{
    GPIO_MODER(port) = (GPIO_MODER(port) & ~(3u << (2u * pin))) | (mode << (2u * pin));
    GPIO_OSPEEDR(port) |= 2u << (2u * pin);               /* fast */
    if (mode == GPIO_MODE_AF) {
        if (pin < 8u) GPIO_AFRL(port) = (GPIO_AFRL(port) & ~(0xFu << (4u * pin))) | (af << (4u * pin));
        else GPIO_AFRH(port) = (GPIO_AFRH(port) & ~(0xFu << (4u * (pin - 8u)))) | (af << (4u * (pin - 8u)));
    }
}
