/* 168 MHz from the 8 MHz HSE: PLLM 8 (1 MHz), PLLN 336 (VCO 336 MHz), PLLP 2 (168 MHz),
 * PLLQ 7 (48 MHz USB/SDIO); AHB 168, APB1 42 (÷4), APB2 84 (÷2); flash 5 wait states. */
#include "board.h"
#include "registers.h"

void clock_init(void)
{
    RCC_CR |= RCC_CR_HSEON;
    while (!(RCC_CR & RCC_CR_HSERDY)) {}

    RCC_APB1ENR |= RCC_APB1ENR_PWR;
    PWR_CR |= PWR_CR_VOS;                                 /* regulator scale 1 for 168 MHz */

    FLASH_ACR = FLASH_ACR_LATENCY_5WS | FLASH_ACR_PRFTEN | FLASH_ACR_ICEN | FLASH_ACR_DCEN;
    RCC_CFGR = RCC_CFGR_PPRE1_DIV4 | RCC_CFGR_PPRE2_DIV2;  /* AHB ÷1 */

    const uint32_t pllm = 8u, plln = 336u, pllp_bits = 0u /* ÷2 */, pllq = 7u;
    RCC_PLLCFGR = pllm | (plln << 6) | (pllp_bits << 16) | RCC_PLLCFGR_SRC_HSE | (pllq << 24);
    RCC_CR |= RCC_CR_PLLON;
    while (!(RCC_CR & RCC_CR_PLLRDY)) {}

    RCC_CFGR = (RCC_CFGR & ~3u) | RCC_CFGR_SW_PLL;
    while ((RCC_CFGR & RCC_CFGR_SWS_MASK) != RCC_CFGR_SWS_PLL) {}
}

void gpio_set_mode(uint32_t port, unsigned pin, unsigned mode, unsigned af)
{
    GPIO_MODER(port) = (GPIO_MODER(port) & ~(3u << (2u * pin))) | (mode << (2u * pin));
    GPIO_OSPEEDR(port) |= 2u << (2u * pin);               /* fast */
    if (mode == GPIO_MODE_AF) {
        if (pin < 8u) GPIO_AFRL(port) = (GPIO_AFRL(port) & ~(0xFu << (4u * pin))) | (af << (4u * pin));
        else GPIO_AFRH(port) = (GPIO_AFRH(port) & ~(0xFu << (4u * (pin - 8u)))) | (af << (4u * (pin - 8u)));
    }
}
