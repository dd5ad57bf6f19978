/* exchange.c -- a distributed light volume's messages (exchange.h).
 * Every rank sweeps every layer of the whole grid in light order,
 * computing its own nodes (the library); after each layer it sends each
 * rank the part of its own nodes of that layer that the other's box
 * holds, and receives what its own box holds of the other ranks' nodes.
 * Every box is known to every rank after begin's one MPI_Allgather, so
 * both ends of every message compute the same rectangle: no negotiation.
 * Sends are MPI_Isend, all posted before any receive (a rank's nodes of
 * layer L read only layers nearer the light, which it already holds), so
 * no rank waits on another that waits on it; receives wait without
 * spinning (wait_quietly). */
#include "exchange.h"
#include "agree.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

enum { OWN_LO = 0, OWN_HI = 3, BOX_LO = 6, BOX_HI = 9, FIELDS = 12 };

/* The nodes of layer L in both a (own or box, at fa) and b (at fb) of
 * ranks i and j, as lo .. hi - 1; the count (0: none). */
static int64_t rect(const um_light_ex *ex, int i, int fa, int j, int fb, int64_t L, int64_t lo[3], int64_t hi[3])
{
    const int64_t *a = ex->boxes + (size_t)i * FIELDS, *b = ex->boxes + (size_t)j * FIELDS;
    int64_t count = 1;
    for (int k = 0; k < 3; k++) {
        lo[k] = a[fa + k] > b[fb + k] ? a[fa + k] : b[fb + k];
        hi[k] = a[fa + k + 3] < b[fb + k + 3] ? a[fa + k + 3] : b[fb + k + 3];
        if (k == ex->box.m) {
            if (L < lo[k] || L >= hi[k]) return 0;
            lo[k] = L;
            hi[k] = L + 1;
        }
        if (hi[k] <= lo[k]) return 0;
        count *= hi[k] - lo[k];
    }
    return count * ex->box.channels;
}

/* Copy the rectangle between the box and buf (to_buf: pack). */
static void copy_rect(const um_light_ex *ex, const int64_t lo[3], const int64_t hi[3], uint16_t *buf, int to_buf)
{
    const umbra_light_box *b = &ex->box;
    const int nc = b->channels;
    for (int64_t z = lo[2]; z < hi[2]; z++)
        for (int64_t y = lo[1]; y < hi[1]; y++)
            for (int64_t x = lo[0]; x < hi[0]; x++, buf += nc) {
                uint16_t *t = b->T + (x - b->box_lo[0]) * b->stride[0] + (y - b->box_lo[1]) * b->stride[1] +
                              (z - b->box_lo[2]) * b->stride[2];
                if (to_buf) memcpy(buf, t, (size_t)nc * sizeof *t);
                else memcpy(t, buf, (size_t)nc * sizeof *t);
            }
}

/* Wait for a receive without spinning: a rank behind others along the
 * light waits for most of their sweep, and MPI_Recv's busy polling took
 * the core from the ranks it waits for where ranks share cores (2.6x the
 * sweep's time with 2 ranks on this machine's 2 cores). A poll every
 * 50 us costs at most that per message. */
static void wait_quietly(MPI_Request *req)
{
    int done = 0;
    const struct timespec nap = {0, 50000};
    for (int polls = 0;; polls++) {
        MPI_Test(req, &done, MPI_STATUS_IGNORE);
        if (done) return;
        if (polls >= 8) nanosleep(&nap, NULL);
    }
}

static int begin(void *user, const umbra_light_box *box)
{
    um_light_ex *ex = user;
    ex->box = *box;
    /* The ranks' verdict on everything before the sweep: one that failed
     * (its grid, its options) meets this Allreduce in its own um_mpi_agree
     * after umbra_render, and no rank enters the sweep. */
    ex->boxes = malloc((size_t)ex->size * FIELDS * sizeof *ex->boxes);
    int failed = !ex->boxes;
    if (failed) snprintf(ex->msg, ex->msg_size, "out of memory for the light sweep's boxes");
    if (um_mpi_agree(ex->comm, failed, ex->msg)) { ex->agreed = -1; return 1; }
    int64_t mine[FIELDS];
    for (int k = 0; k < 3; k++) {
        mine[OWN_LO + k] = box->own_lo[k];
        mine[OWN_HI + k] = box->own_hi[k];
        mine[BOX_LO + k] = box->box_lo[k];
        mine[BOX_HI + k] = box->box_hi[k];
    }
    MPI_Allgather(mine, FIELDS, MPI_INT64_T, ex->boxes, FIELDS, MPI_INT64_T, ex->comm);
    /* Buffers for the largest layer part each way (every layer of the
     * grid is tried: the parts differ only where a box is clamped). */
    ex->send = calloc((size_t)ex->size, sizeof *ex->send);
    ex->req = malloc((size_t)ex->size * sizeof *ex->req);
    failed = !ex->send || !ex->req;
    int64_t most_in = 0, lo[3], hi[3];
    for (int r = 0; r < ex->size && !failed; r++) {
        if (r == ex->rank) continue;
        int64_t most_out = 0;
        for (int64_t L = 0; L < box->n[box->m]; L++) {
            const int64_t out = rect(ex, ex->rank, OWN_LO, r, BOX_LO, L, lo, hi);
            const int64_t in = rect(ex, r, OWN_LO, ex->rank, BOX_LO, L, lo, hi);
            if (out > most_out) most_out = out;
            if (in > most_in) most_in = in;
        }
        if (most_out > 0 && !(ex->send[r] = malloc((size_t)most_out * sizeof(uint16_t)))) failed = 1;
    }
    if (!failed && most_in > 0 && !(ex->recv = malloc((size_t)most_in * sizeof(uint16_t)))) failed = 1;
    if (failed) snprintf(ex->msg, ex->msg_size, "out of memory for the light sweep's messages");
    if (um_mpi_agree(ex->comm, failed, ex->msg)) { ex->agreed = -1; return 1; }
    ex->agreed = 1;
    return 0;
}

static int layer(void *user, int64_t L)
{
    um_light_ex *ex = user;
    int64_t lo[3], hi[3], n;
    int nreq = 0;
    for (int r = 0; r < ex->size; r++) {
        if (r == ex->rank || !(n = rect(ex, ex->rank, OWN_LO, r, BOX_LO, L, lo, hi))) continue;
        copy_rect(ex, lo, hi, ex->send[r], 1);
        MPI_Isend(ex->send[r], (int)n, MPI_UINT16_T, r, 0, ex->comm, &ex->req[nreq++]);
        ex->bytes_sent += (double)n * sizeof(uint16_t);
    }
    for (int r = 0; r < ex->size; r++) {
        if (r == ex->rank || !(n = rect(ex, r, OWN_LO, ex->rank, BOX_LO, L, lo, hi))) continue;
        const double t0 = MPI_Wtime();
        MPI_Request rq;
        MPI_Irecv(ex->recv, (int)n, MPI_UINT16_T, r, 0, ex->comm, &rq);
        wait_quietly(&rq);
        ex->ms_wait += (MPI_Wtime() - t0) * 1e3;
        copy_rect(ex, lo, hi, ex->recv, 0);
    }
    MPI_Waitall(nreq, ex->req, MPI_STATUSES_IGNORE);
    return 0;
}

void um_light_ex_init(um_light_ex *ex, umbra_light_exchange *out, MPI_Comm comm, char *msg, size_t msg_size)
{
    memset(ex, 0, sizeof *ex);
    ex->comm = comm;
    MPI_Comm_rank(comm, &ex->rank);
    MPI_Comm_size(comm, &ex->size);
    ex->msg = msg;
    ex->msg_size = msg_size;
    out->begin = begin;
    out->layer = layer;
    out->user = ex;
}

void um_light_ex_free(um_light_ex *ex)
{
    if (ex->send)
        for (int r = 0; r < ex->size; r++) free(ex->send[r]);
    free(ex->send);
    free(ex->recv);
    free(ex->req);
    free(ex->boxes);
    ex->send = NULL;
    ex->recv = NULL;
    ex->req = NULL;
    ex->boxes = NULL;
}
