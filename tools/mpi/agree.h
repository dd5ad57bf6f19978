/* agree.h -- the ranks' verdict on a phase before the next collective
 * step (agree.c). */
#ifndef UM_MPI_AGREE_H
#define UM_MPI_AGREE_H

#include <mpi.h>

/* Every rank calls it with its outcome (failed != 0, msg its one-sentence
 * cause). Returns 0 when every rank succeeded; else 1 on every rank, after
 * the lowest failing rank printed "umbra-mpi: rank R: MSG" (one message
 * however many failed). */
int um_mpi_agree(MPI_Comm comm, int failed, const char *msg);

#endif
