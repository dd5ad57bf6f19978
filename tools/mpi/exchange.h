/* exchange.h -- the light grid's layers between the ranks of a
 * distributed light volume (exchange.c; umbra_light_exchange). */
#ifndef UM_MPI_EXCHANGE_H
#define UM_MPI_EXCHANGE_H

#include <mpi.h>
#include "umbra.h"

typedef struct {
    MPI_Comm comm;
    int rank, size;
    /* 0: the sweep has not begun (a failure before it: the caller agrees
     * on it as on any other); 1: every rank began it; -1: the ranks agreed
     * at its start that one failed (nothing collective follows). */
    int agreed;
    umbra_light_box box;      /* this rank's */
    int64_t *boxes;           /* every rank's own_lo, own_hi, box_lo, box_hi: 12 each */
    uint16_t **send;          /* per rank: the nodes sent it each layer (largest layer's) */
    uint16_t *recv;           /* the largest layer part received */
    MPI_Request *req;
    double ms_wait;           /* in MPI_Recv: waiting for the ranks nearer the light */
    double bytes_sent;
    char *msg;                /* the rank's message buffer (um_mpi_agree) */
    size_t msg_size;
} um_light_ex;

/* The exchange over comm, for umbra_render_options.light_exchange (*out
 * points at ex). */
void um_light_ex_init(um_light_ex *ex, umbra_light_exchange *out, MPI_Comm comm, char *msg, size_t msg_size);
void um_light_ex_free(um_light_ex *ex);

#endif
