/* The board layer's functions: each file owns one peripheral. Pin map (STM32F407VG):
 *   CAN1 RX/TX  PB8/PB9 (AF9)         TIM1 PWM CH1..4  PE9/PE11/PE13/PE14 (AF1), 20 kHz
 *   motor dir   PD0..PD3, driver enable PD4          encoders TIM2 PA15/PB3, TIM3 PA6/PA7,
 *   TIM4 PD12/PD13, TIM5 PA0/PA1 (wheel order FL, RL, FR, RR)
 *   I2C1 MPU6050 PB6/PB7 (AF4)        e-stop PC13 (active low)   battery PC0 = ADC1_IN10 (÷11)
 *   status LED PC8 */
#ifndef DOMPI_BOARD_H
#define DOMPI_BOARD_H

#include <stdint.h>

#include "can_frame.h"

#define HSI_CLOCK_HZ 16000000u      /* the reset clock, and the fallback */

typedef struct {
    uint32_t core_hz;                        /* AHB = core = SysTick */
    uint32_t apb1_hz;                        /* bxCAN, I2C */
    uint32_t apb2_timer_hz;                  /* TIM1 (PWM) */
    int fault;                               /* HSE or PLL failed: running on the HSI */
} clock_info_t;

clock_info_t clock_init(void);               /* 8 MHz HSE -> PLL -> 168 MHz, else the HSI */
clock_info_t clock_current(void);
void gpio_set_mode(uint32_t port, unsigned pin, unsigned mode, unsigned af);

void systick_init(uint32_t core_hz);         /* 1 kHz from this core clock */
uint32_t systick_ms(void);
int systick_take_tick(void);                 /* 1 once per elapsed millisecond */
/* 1 once (*reg & mask) == want, 0 when timeout_ms (SysTick) passed first */
int wait_flags(volatile uint32_t *reg, uint32_t mask, uint32_t want, uint32_t timeout_ms);

void can_init(void);                         /* pins, clock and filters: once */
int can_start(uint32_t apb1_hz);             /* init mode, 500 kbit/s, run: 1 when the bus is up */
int can_service(uint32_t apb1_hz);           /* from the loop while down: 1 once it is up */
int can_receive(can_frame_t *frame);         /* from the interrupt-filled ring */
int can_transmit(const can_frame_t *frame);  /* 0 if all three mailboxes are busy */
int can_bus_off(void);
uint32_t can_rx_overruns(void);

void encoders_init(void);
void encoders_read(uint16_t counts[4]);

void motors_init(uint32_t timer_hz);         /* TIM1's clock */
void motors_apply(const float duty[4], int enable);

int mpu6050_init(void);                      /* 1 when WHO_AM_I answered */
int mpu6050_read_gyro_z(float *rad_s);       /* 1 on success */

void battery_init(void);
float battery_read_v(void);

int iwdg_caused_reset(void);
void iwdg_start(uint32_t timeout_ms);        /* started, or its timeout changed (4..4095 ms) */
void iwdg_feed(void);

void estop_init(void);
int estop_pressed(void);

#endif
