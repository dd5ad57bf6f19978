/* volume.h -- what the renderers and readers need of volumes beyond the
 * public API (volume.c). */
#ifndef UMBRA_DATA_VOLUME_H
#define UMBRA_DATA_VOLUME_H

#include "umbra.h"

/* Value of the flat voxel index converted to float. */
typedef float (*um_fetch_fn)(const void *data, int64_t index);
um_fetch_fn um_fetch_for(umbra_type type);
/* umbra_volume_stats on at most `threads` threads (0 = one per core). */
int um_volume_stats_threads(umbra_volume *vol, int threads);

/* The rotation (or rotation and reflection) from the volume's own frame,
 * origin + index * spacing, to the world: vol->directions when they are
 * orthonormal, else their nearest orthonormal matrix (the polar factor);
 * the identity when the directions are degenerate. Returns 0 when d is
 * exactly the identity (the world is the volume's own frame), else 1. */
int um_volume_frame(const umbra_volume *vol, double d[3][3]);

#endif
