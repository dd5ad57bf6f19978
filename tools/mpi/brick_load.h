/* brick_load.h -- a rank's brick of the input volume (brick_load.c). */
#ifndef UM_MPI_BRICK_LOAD_H
#define UM_MPI_BRICK_LOAD_H

#include "decompose.h"
#include "umbra.h"

/* The voxels b->lo .. b->hi of whole as a volume of their own with whole's
 * header (origin, spacing, directions, space, statistics), as
 * umbra_render_options.have_brick takes it. NULL with the error set. */
umbra_volume *um_brick_extract(const umbra_volume *whole, const um_brick *b);

#endif
