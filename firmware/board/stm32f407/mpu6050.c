/* MPU6050 gyro over I2C1 at 400 kHz, polled with a bounded wait at every step: a missing or
 * hung sensor costs one failed read (the core latches FAULT_IMU), never a stuck control loop. */
#include "board.h"
#include "registers.h"

#define MPU_ADDR         0x68u
#define REG_SMPLRT_DIV   0x19u
#define REG_CONFIG       0x1Au
#define REG_GYRO_CONFIG  0x1Bu
#define REG_GYRO_ZOUT_H  0x47u
#define REG_PWR_MGMT_1   0x6Bu
#define REG_WHO_AM_I     0x75u
#define LSB_PER_DPS      65.5f            /* ±500 °/s full scale */
#define WAIT_LOOPS       2000u            /* ≈ 50 µs at 168 MHz per step, 0.5 ms on the HSI */

static int wait_sr1(uint32_t bits)
{
    for (uint32_t i = 0; i < WAIT_LOOPS; i++) {
        uint32_t sr1 = I2C_SR1;
        if (sr1 & I2C_SR1_AF) return 0;
        if (sr1 & bits) return 1;
    }
    return 0;
}

static void bus_reset(void)
{
    I2C_CR1 |= I2C_CR1_STOP;
    I2C_CR1 = I2C_CR1_SWRST;
    I2C_CR1 = 0u;
    uint32_t apb1_hz = clock_current().apb1_hz;          /* 42 MHz, or 16 on the HSI */
    I2C_CR2 = apb1_hz / 1000000u;
    I2C_CCR = I2C_CCR_FS | (apb1_hz / (3u * 400000u));
    I2C_TRISE = apb1_hz / 1000000u * 300u / 1000u + 1u;
    I2C_CR1 = I2C_CR1_PE;
}

static int start(uint8_t addr_rw)
{
    I2C_CR1 |= I2C_CR1_START;
    if (!wait_sr1(I2C_SR1_SB)) return 0;
    I2C_DR = addr_rw;
    if (!wait_sr1(I2C_SR1_ADDR)) return 0;
    (void)I2C_SR2;                         /* reading SR2 clears ADDR */
    return 1;
}

static int write_reg(uint8_t reg, uint8_t value)
{
    if (!start((uint8_t)(MPU_ADDR << 1))) goto fail;
    I2C_DR = reg;
    if (!wait_sr1(I2C_SR1_TXE)) goto fail;
    I2C_DR = value;
    if (!wait_sr1(I2C_SR1_BTF)) goto fail;
    I2C_CR1 |= I2C_CR1_STOP;
    return 1;
fail:
    bus_reset();
    return 0;
}

static int read_regs(uint8_t reg, uint8_t *out, unsigned n)
{
    if (!start((uint8_t)(MPU_ADDR << 1))) goto fail;
    I2C_DR = reg;
    if (!wait_sr1(I2C_SR1_BTF)) goto fail;
    I2C_CR1 |= I2C_CR1_ACK;
    if (!start((uint8_t)((MPU_ADDR << 1) | 1u))) goto fail;
    for (unsigned i = 0; i < n; i++) {
        if (i + 1u == n) {
            I2C_CR1 &= ~I2C_CR1_ACK;
            I2C_CR1 |= I2C_CR1_STOP;
        }
        if (!wait_sr1(I2C_SR1_RXNE)) goto fail;
        out[i] = (uint8_t)I2C_DR;
    }
    return 1;
fail:
    bus_reset();
    return 0;
}

int mpu6050_init(void)
{
    RCC_AHB1ENR |= RCC_AHB1ENR_GPIOB;
    RCC_APB1ENR |= RCC_APB1ENR_I2C1;
    for (unsigned pin = 6u; pin <= 7u; pin++) {
        gpio_set_mode(GPIOB_BASE, pin, GPIO_MODE_AF, 4u);
        GPIO_OTYPER(GPIOB_BASE) |= 1u << pin;            /* open drain */
        GPIO_PUPDR(GPIOB_BASE) = (GPIO_PUPDR(GPIOB_BASE) & ~(3u << (2u * pin))) | (1u << (2u * pin));
    }
    bus_reset();
    uint8_t who = 0u;
    if (!read_regs(REG_WHO_AM_I, &who, 1u) || who != 0x68u) return 0;
    return write_reg(REG_PWR_MGMT_1, 0x01u)                /* wake, PLL on the X gyro */
        && write_reg(REG_SMPLRT_DIV, 0x00u)                /* 1 kHz with the DLPF on */
        && write_reg(REG_CONFIG, 0x03u)                    /* DLPF 44 Hz */
        && write_reg(REG_GYRO_CONFIG, 0x08u);              /* ±500 °/s */
}

int mpu6050_read_gyro_z(float *rad_s)
{
    uint8_t raw[2];
    if (!read_regs(REG_GYRO_ZOUT_H, raw, 2u)) return 0;
    int16_t counts = (int16_t)(uint16_t)(((uint16_t)raw[0] << 8) | raw[1]);
    *rad_s = (float)counts / LSB_PER_DPS * 0.0174532925f;
    return 1;
}
