#include "tx_queue.h"

#include <string.h>

void tx_queue_init(tx_queue_t *q) { memset(q, 0, sizeof(*q)); }

int tx_queue_push(tx_queue_t *q, const can_frame_t *f)
{
    if (q->count == TX_QUEUE_SIZE) {
        q->dropped++;
        return 0;
    }
    q->frames[(q->head + q->count) % TX_QUEUE_SIZE] = *f;
    q->count++;
    return 1;
}

int tx_queue_pop(tx_queue_t *q, can_frame_t *f)
{
    if (q->count == 0u) return 0;
    *f = q->frames[q->head];
    q->head = (q->head + 1u) % TX_QUEUE_SIZE;
    q->count--;
    return 1;
}
