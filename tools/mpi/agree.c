/* agree.c -- one MPI_Allreduce per phase (agree.h): a rank that fails
 * reaches it as the others do, so no rank waits in a collective for one
 * that has given up. */
#include "agree.h"

#include <stdio.h>

int um_mpi_agree(MPI_Comm comm, int failed, const char *msg)
{
    int rank, size;
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
    int mine = failed ? rank : size, first = size;
    if (MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, comm) != MPI_SUCCESS) MPI_Abort(comm, 1);
    if (first == size) return 0;
    if (rank == first) {
        fprintf(stderr, "umbra-mpi: rank %d: %s\n", rank, msg && msg[0] ? msg : "failed");
        fflush(stderr);
    }
    return 1;
}
