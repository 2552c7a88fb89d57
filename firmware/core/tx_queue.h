/* A fixed ring of outgoing frames; when full the newest is refused and counted. */
#ifndef DOMPI_TX_QUEUE_H
#define DOMPI_TX_QUEUE_H

#include <stdint.h>

#include "can_frame.h"

#define TX_QUEUE_SIZE 16u

typedef struct {
    can_frame_t frames[TX_QUEUE_SIZE];
    uint32_t head, count, dropped;
} tx_queue_t;

void tx_queue_init(tx_queue_t *q);
int tx_queue_push(tx_queue_t *q, const can_frame_t *f);
int tx_queue_pop(tx_queue_t *q, can_frame_t *f);

#endif
