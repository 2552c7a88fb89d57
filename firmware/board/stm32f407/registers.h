/* STM32F407 register map: only the peripherals this firmware uses, written from the reference
 * manual (RM0090) addresses and bit positions. */
#ifndef DOMPI_REGISTERS_H
#define DOMPI_REGISTERS_H

#include <stdint.h>

#define REG(addr) (*(volatile uint32_t *)(addr))

/* ---- RCC, FLASH, PWR ---- */
#define RCC_BASE        0x40023800u
#define RCC_CR          REG(RCC_BASE + 0x00u)
#define RCC_PLLCFGR     REG(RCC_BASE + 0x04u)
#define RCC_CFGR        REG(RCC_BASE + 0x08u)
#define RCC_AHB1ENR     REG(RCC_BASE + 0x30u)
#define RCC_APB1ENR     REG(RCC_BASE + 0x40u)
#define RCC_APB2ENR     REG(RCC_BASE + 0x44u)
#define RCC_APB1RSTR    REG(RCC_BASE + 0x20u)
#define RCC_CSR         REG(RCC_BASE + 0x74u)
#define RCC_CR_HSEON    (1u << 16)
#define RCC_CR_HSERDY   (1u << 17)
#define RCC_CR_PLLON    (1u << 24)
#define RCC_CR_PLLRDY   (1u << 25)
#define RCC_PLLCFGR_SRC_HSE (1u << 22)
#define RCC_CFGR_SW_PLL     2u
#define RCC_CFGR_SWS_MASK   (3u << 2)
#define RCC_CFGR_SWS_PLL    (2u << 2)
#define RCC_CFGR_PPRE1_DIV4 (5u << 10)
#define RCC_CFGR_PPRE2_DIV2 (4u << 13)
#define RCC_CSR_RMVF        (1u << 24)
#define RCC_CSR_IWDGRSTF    (1u << 29)
#define RCC_AHB1ENR_GPIOA   (1u << 0)
#define RCC_AHB1ENR_GPIOB   (1u << 1)
#define RCC_AHB1ENR_GPIOC   (1u << 2)
#define RCC_AHB1ENR_GPIOD   (1u << 3)
#define RCC_AHB1ENR_GPIOE   (1u << 4)
#define RCC_APB1ENR_TIM2    (1u << 0)
#define RCC_APB1ENR_TIM3    (1u << 1)
#define RCC_APB1ENR_TIM4    (1u << 2)
#define RCC_APB1ENR_TIM5    (1u << 3)
#define RCC_APB1ENR_I2C1    (1u << 21)
#define RCC_APB1ENR_CAN1    (1u << 25)
#define RCC_APB1ENR_PWR     (1u << 28)
#define RCC_APB1RSTR_I2C1   (1u << 21)
#define RCC_APB2ENR_TIM1    (1u << 0)
#define RCC_APB2ENR_ADC1    (1u << 8)

#define FLASH_ACR       REG(0x40023C00u)
#define FLASH_ACR_LATENCY_5WS (5u << 0)
#define FLASH_ACR_PRFTEN (1u << 8)
#define FLASH_ACR_ICEN   (1u << 9)
#define FLASH_ACR_DCEN   (1u << 10)

#define PWR_CR          REG(0x40007000u)
#define PWR_CR_VOS      (1u << 14)

/* ---- GPIO ---- */
#define GPIOA_BASE 0x40020000u
#define GPIOB_BASE 0x40020400u
#define GPIOC_BASE 0x40020800u
#define GPIOD_BASE 0x40020C00u
#define GPIOE_BASE 0x40021000u
#define GPIO_MODER(p)   REG((p) + 0x00u)
#define GPIO_OTYPER(p)  REG((p) + 0x04u)
#define GPIO_OSPEEDR(p) REG((p) + 0x08u)
#define GPIO_PUPDR(p)   REG((p) + 0x0Cu)
#define GPIO_IDR(p)     REG((p) + 0x10u)
#define GPIO_BSRR(p)    REG((p) + 0x18u)
#define GPIO_AFRL(p)    REG((p) + 0x20u)
#define GPIO_AFRH(p)    REG((p) + 0x24u)
#define GPIO_MODE_INPUT  0u
#define GPIO_MODE_OUTPUT 1u
#define GPIO_MODE_AF     2u
#define GPIO_MODE_ANALOG 3u

/* ---- bxCAN1 ---- */
#define CAN1_BASE       0x40006400u
#define CAN_MCR         REG(CAN1_BASE + 0x000u)
#define CAN_MSR         REG(CAN1_BASE + 0x004u)
#define CAN_TSR         REG(CAN1_BASE + 0x008u)
#define CAN_RF0R        REG(CAN1_BASE + 0x00Cu)
#define CAN_IER         REG(CAN1_BASE + 0x014u)
#define CAN_ESR         REG(CAN1_BASE + 0x018u)
#define CAN_BTR         REG(CAN1_BASE + 0x01Cu)
#define CAN_TIR(n)      REG(CAN1_BASE + 0x180u + 0x10u * (n))
#define CAN_TDTR(n)     REG(CAN1_BASE + 0x184u + 0x10u * (n))
#define CAN_TDLR(n)     REG(CAN1_BASE + 0x188u + 0x10u * (n))
#define CAN_TDHR(n)     REG(CAN1_BASE + 0x18Cu + 0x10u * (n))
#define CAN_RI0R        REG(CAN1_BASE + 0x1B0u)
#define CAN_RDT0R       REG(CAN1_BASE + 0x1B4u)
#define CAN_RDL0R       REG(CAN1_BASE + 0x1B8u)
#define CAN_RDH0R       REG(CAN1_BASE + 0x1BCu)
#define CAN_FMR         REG(CAN1_BASE + 0x200u)
#define CAN_FM1R        REG(CAN1_BASE + 0x204u)
#define CAN_FS1R        REG(CAN1_BASE + 0x20Cu)
#define CAN_FFA1R       REG(CAN1_BASE + 0x214u)
#define CAN_FA1R        REG(CAN1_BASE + 0x21Cu)
#define CAN_FR1(bank)   REG(CAN1_BASE + 0x240u + 8u * (bank))
#define CAN_FR2(bank)   REG(CAN1_BASE + 0x244u + 8u * (bank))
#define CAN_MCR_INRQ    (1u << 0)
#define CAN_MCR_SLEEP   (1u << 1)
#define CAN_MCR_TXFP    (1u << 2)
#define CAN_MCR_ABOM    (1u << 6)
#define CAN_MSR_INAK    (1u << 0)
#define CAN_TSR_TME0    (1u << 26)
#define CAN_RF0R_FMP0   (3u << 0)
#define CAN_RF0R_FOVR0  (1u << 4)
#define CAN_RF0R_RFOM0  (1u << 5)
#define CAN_IER_FMPIE0  (1u << 1)
#define CAN_ESR_EPVF    (1u << 1)
#define CAN_ESR_BOFF    (1u << 2)
#define CAN_FMR_FINIT   (1u << 0)
#define CAN_TIR_TXRQ    (1u << 0)
#define CAN_RIR_IDE     (1u << 2)
#define CAN_RIR_RTR     (1u << 1)

/* ---- timers ---- */
#define TIM1_BASE 0x40010000u
#define TIM2_BASE 0x40000000u
#define TIM3_BASE 0x40000400u
#define TIM4_BASE 0x40000800u
#define TIM5_BASE 0x40000C00u
#define TIM_CR1(t)   REG((t) + 0x00u)
#define TIM_SMCR(t)  REG((t) + 0x08u)
#define TIM_EGR(t)   REG((t) + 0x14u)
#define TIM_CCMR1(t) REG((t) + 0x18u)
#define TIM_CCMR2(t) REG((t) + 0x1Cu)
#define TIM_CCER(t)  REG((t) + 0x20u)
#define TIM_CNT(t)   REG((t) + 0x24u)
#define TIM_PSC(t)   REG((t) + 0x28u)
#define TIM_ARR(t)   REG((t) + 0x2Cu)
#define TIM_CCR(t, ch) REG((t) + 0x30u + 4u * (ch))   /* ch 1..4 */
#define TIM_BDTR(t)  REG((t) + 0x44u)
#define TIM_CR1_CEN  (1u << 0)
#define TIM_CR1_ARPE (1u << 7)
#define TIM_EGR_UG   (1u << 0)
#define TIM_BDTR_MOE (1u << 15)

/* ---- I2C1 ---- */
#define I2C1_BASE   0x40005400u
#define I2C_CR1     REG(I2C1_BASE + 0x00u)
#define I2C_CR2     REG(I2C1_BASE + 0x04u)
#define I2C_DR      REG(I2C1_BASE + 0x10u)
#define I2C_SR1     REG(I2C1_BASE + 0x14u)
#define I2C_SR2     REG(I2C1_BASE + 0x18u)
#define I2C_CCR     REG(I2C1_BASE + 0x1Cu)
#define I2C_TRISE   REG(I2C1_BASE + 0x20u)
#define I2C_CR1_PE    (1u << 0)
#define I2C_CR1_START (1u << 8)
#define I2C_CR1_STOP  (1u << 9)
#define I2C_CR1_ACK   (1u << 10)
#define I2C_CR1_SWRST (1u << 15)
#define I2C_SR1_SB    (1u << 0)
#define I2C_SR1_ADDR  (1u << 1)
#define I2C_SR1_BTF   (1u << 2)
#define I2C_SR1_RXNE  (1u << 6)
#define I2C_SR1_TXE   (1u << 7)
#define I2C_SR1_AF    (1u << 10)
#define I2C_CCR_FS    (1u << 15)

/* ---- ADC1 ---- */
#define ADC1_BASE   0x40012000u
#define ADC_SR      REG(ADC1_BASE + 0x00u)
#define ADC_CR2     REG(ADC1_BASE + 0x08u)
#define ADC_SMPR1   REG(ADC1_BASE + 0x0Cu)
#define ADC_SQR3    REG(ADC1_BASE + 0x34u)
#define ADC_DR      REG(ADC1_BASE + 0x4Cu)
#define ADC_CCR     REG(0x40012304u)
#define ADC_SR_EOC     (1u << 1)
#define ADC_CR2_ADON   (1u << 0)
#define ADC_CR2_SWSTART (1u << 30)

/* ---- IWDG ---- */
#define IWDG_KR   REG(0x40003000u)
#define IWDG_PR   REG(0x40003004u)
#define IWDG_RLR  REG(0x40003008u)
#define IWDG_SR   REG(0x4000300Cu)

/* ---- Cortex-M4 core ---- */
#define SYST_CSR   REG(0xE000E010u)
#define SYST_RVR   REG(0xE000E014u)
#define SYST_CVR   REG(0xE000E018u)
#define NVIC_ISER(n) REG(0xE000E100u + 4u * (n))
#define SCB_VTOR   REG(0xE000ED08u)
#define SCB_CPACR  REG(0xE000ED88u)

#define IRQ_CAN1_RX0 20u

#endif
