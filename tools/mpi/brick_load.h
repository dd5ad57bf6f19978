/* brick_load.h -- a rank's brick of the input volume and the whole
 * volume's statistics (brick_load.c). */
#ifndef UM_MPI_BRICK_LOAD_H
#define UM_MPI_BRICK_LOAD_H

#include <mpi.h>
#include "decompose.h"
#include "umbra.h"

/* This rank's brick of input (umbra_volume_load_box): the k-d tree of the
 * file's dims over the communicator's ranks into *kd, the brick's voxels
 * (its own region and ghosts: more for ro's light volume) with the file's header; raw-encoded files
 * are read only where the brick lies (*read_whole 0), others whole and
 * cut. No statistics yet (um_brick_stats). NULL with the error set. */
umbra_volume *um_brick_load(const char *input, const umbra_load_options *lo, const umbra_render_options *ro,
                            int rank, int ranks, um_kd *kd, int64_t whole_dims[3], int *read_whole);

/* The whole volume's statistics into every rank's brick, as
 * umbra_volume_stats gives them for the whole: each rank counts the voxels
 * of its own region (the regions partition the voxels), two Allreduces
 * combine them. Collective; 0, or -1 with msg set (every rank then fails
 * the same way or agrees on it through um_mpi_agree). */
int um_brick_stats(MPI_Comm comm, umbra_volume *brick, const um_brick *b, char *msg, size_t msg_size);

#endif
