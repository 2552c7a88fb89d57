/* A classic CAN frame as the core sees it: the board layer and the simulator both speak this. */
#ifndef DOMPI_CAN_FRAME_H
#define DOMPI_CAN_FRAME_H

#include <stdint.h>

typedef struct {
    uint16_t id;      /* 11-bit standard identifier */
    uint8_t len;      /* DLC, 0..8 */
    uint8_t data[8];
} can_frame_t;

#endif
