/* composite.h -- the ranks' images blended into one with IceT
 * (composite.c). */
#ifndef UM_MPI_COMPOSITE_H
#define UM_MPI_COMPOSITE_H

#include <mpi.h>
#include "umbra.h"

typedef struct {
    double ms;          /* IceT's compositing time on this rank */
    double bytes;       /* bytes this rank sent */
} um_composite_stats;

/* Blend every rank's premultiplied RGBA float image front to back in
 * order (order[0]: the rank of the nearest brick) with IceT (BLEND,
 * ORDERED_COMPOSITE), no background; rank 0's img becomes the composite.
 * Every rank calls it with the same order and image size. 0, or -1 with a
 * message in msg. */
int um_mpi_composite(MPI_Comm comm, const int *order, umbra_image *img, um_composite_stats *st,
                     char *msg, size_t msg_size);

#endif
