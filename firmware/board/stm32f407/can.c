/* bxCAN1 at 500 kbit/s: APB1 42 MHz ÷ 6 = 7 MHz time quanta, 14 tq a bit (1 + 11 + 2), sample
 * point 85.7 %; on the HSI, 16 MHz ÷ 2 = 8 MHz, 16 tq (1 + 13 + 2), 87.5 %. SJW 1. Automatic
 * bus-off recovery (ABOM). Received frames go from the FIFO 0 interrupt into a ring so bursts
 * never overrun the three-deep hardware FIFO.
 *
 * Init mode is entered and left with bounded waits. bxCAN leaves it only after 11 recessive
 * bits, so a bus unplugged or stuck dominant at power-up leaves it pending: the hardware goes on
 * by itself once the bus is free, and can_service() (from the loop) notices; a controller that
 * never even entered init mode is started again there. */
#include "board.h"
#include "chassis_can.h"
#include "registers.h"

#define RX_RING 32u
#define INIT_TIMEOUT_MS 10u       /* entering takes a frame at most; leaving 11 bits, 22 µs */
#define RETRY_TIMEOUT_MS 1u       /* from the loop: a tick or two, not ten */

static can_frame_t ring[RX_RING];
static volatile uint32_t ring_head, ring_tail, overruns;
static enum { CAN_DOWN, CAN_LEAVING, CAN_UP } state = CAN_DOWN;

static uint32_t std_filter16(uint32_t id) { return id << 5; }   /* STID[10:0] in bits 15:5 */

void can_init(void)
{
    RCC_AHB1ENR |= RCC_AHB1ENR_GPIOB;
    RCC_APB1ENR |= RCC_APB1ENR_CAN1;
    gpio_set_mode(GPIOB_BASE, 8u, GPIO_MODE_AF, 9u);
    gpio_set_mode(GPIOB_BASE, 9u, GPIO_MODE_AF, 9u);

    /* bank 0: 16-bit list mode, the four identifiers the chassis obeys, into FIFO 0 (the filters
     * have their own init bit, FINIT, and need no wait) */
    CAN_FMR |= CAN_FMR_FINIT;
    CAN_FA1R &= ~1u;
    CAN_FS1R &= ~1u;
    CAN_FM1R |= 1u;
    CAN_FFA1R &= ~1u;
    CAN_FR1(0) = std_filter16(CHASSIS_CAN_MOTION_COMMAND_FRAME_ID) | (std_filter16(CHASSIS_CAN_E_STOP_FRAME_ID) << 16);
    CAN_FR2(0) = std_filter16(CHASSIS_CAN_CONTROL_MODE_REQUEST_FRAME_ID) | (std_filter16(CHASSIS_CAN_FAULT_CLEAR_FRAME_ID) << 16);
    CAN_FA1R |= 1u;
    CAN_FMR &= ~CAN_FMR_FINIT;

    CAN_IER |= CAN_IER_FMPIE0;
    NVIC_ISER(IRQ_CAN1_RX0 / 32u) = 1u << (IRQ_CAN1_RX0 % 32u);
}

static int start(uint32_t apb1_hz, uint32_t timeout_ms)
{
    CAN_MCR = (CAN_MCR & ~CAN_MCR_SLEEP) | CAN_MCR_INRQ;
    if (!wait_flags(&CAN_MSR, CAN_MSR_INAK, CAN_MSR_INAK, timeout_ms)) {
        state = CAN_DOWN;
        return 0;
    }
    CAN_MCR |= CAN_MCR_ABOM | CAN_MCR_TXFP;
    const uint32_t tq = apb1_hz % (14u * 500000u) == 0u ? 14u : 16u;   /* 42 or 16 MHz */
    const uint32_t brp = apb1_hz / (tq * 500000u), ts1 = tq - 3u, ts2 = 2u, sjw = 1u;
    CAN_BTR = ((sjw - 1u) << 24) | ((ts2 - 1u) << 20) | ((ts1 - 1u) << 16) | (brp - 1u);
    CAN_MCR &= ~CAN_MCR_INRQ;
    state = wait_flags(&CAN_MSR, CAN_MSR_INAK, 0u, timeout_ms) ? CAN_UP : CAN_LEAVING;
    return state == CAN_UP;
}

int can_start(uint32_t apb1_hz) { return start(apb1_hz, INIT_TIMEOUT_MS); }

int can_service(uint32_t apb1_hz)
{
    if (state == CAN_LEAVING && !(CAN_MSR & CAN_MSR_INAK)) state = CAN_UP;
    else if (state == CAN_DOWN) (void)start(apb1_hz, RETRY_TIMEOUT_MS);
    return state == CAN_UP;
}

void CAN1_RX0_IRQHandler(void)
{
    while (CAN_RF0R & CAN_RF0R_FMP0) {
        uint32_t rir = CAN_RI0R;
        can_frame_t f;
        f.id = (uint16_t)(rir >> 21);
        f.len = (uint8_t)(CAN_RDT0R & 0xFu);
        uint32_t lo = CAN_RDL0R, hi = CAN_RDH0R;
        for (unsigned i = 0; i < 4u; i++) {
            f.data[i] = (uint8_t)(lo >> (8u * i));
            f.data[4u + i] = (uint8_t)(hi >> (8u * i));
        }
        CAN_RF0R = CAN_RF0R_RFOM0;
        if (rir & (CAN_RIR_IDE | CAN_RIR_RTR)) continue;  /* not ours: extended or remote */
        uint32_t next = (ring_head + 1u) % RX_RING;
        if (next == ring_tail) {
            overruns++;
            continue;
        }
        ring[ring_head] = f;
        ring_head = next;
    }
    if (CAN_RF0R & CAN_RF0R_FOVR0) {
        overruns++;
        CAN_RF0R = CAN_RF0R_FOVR0;
    }
}

int can_receive(can_frame_t *frame)
{
    if (ring_tail == ring_head) return 0;
    *frame = ring[ring_tail];
    ring_tail = (ring_tail + 1u) % RX_RING;
    return 1;
}

int can_transmit(const can_frame_t *frame)
{
    for (unsigned mb = 0; mb < 3u; mb++) {
        if (!(CAN_TSR & (CAN_TSR_TME0 << mb))) continue;
        uint32_t lo = 0u, hi = 0u;
        for (unsigned i = 0; i < 4u; i++) {
            lo |= (uint32_t)frame->data[i] << (8u * i);
            hi |= (uint32_t)frame->data[4u + i] << (8u * i);
        }
        CAN_TDTR(mb) = frame->len & 0xFu;
        CAN_TDLR(mb) = lo;
        CAN_TDHR(mb) = hi;
        CAN_TIR(mb) = ((uint32_t)frame->id << 21) | CAN_TIR_TXRQ;
        return 1;
    }
    return 0;
}

int can_bus_off(void) { return (CAN_ESR & CAN_ESR_BOFF) != 0u; }
uint32_t can_rx_overruns(void) { return overruns; }
