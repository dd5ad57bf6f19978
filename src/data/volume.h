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

/* Statistics of a volume held in parts (distributed rendering: each rank
 * a brick, umbra_volume_load_box), equal to umbra_volume_stats of the
 * whole: every part initialises one, adds its voxels (a box of its
 * volume; the parts' boxes partition the whole) by _range, then the
 * parts' lo (min), hi (max), sum and finite (sums) are combined into
 * every one; then _hist, the parts' hist combined (summed); then _finish
 * sets vol's statistics. The mean may differ in the last bits (the sum's
 * order). */
typedef struct {
    umbra_type type;
    int exact, bins;
    double base, scale;
    double lo, hi, sum;
    int64_t finite;
    int64_t *hist;          /* bins counts */
} um_stats_parts;
int um_stats_parts_init(um_stats_parts *p, umbra_type type);
void um_stats_parts_range(um_stats_parts *p, const umbra_volume *vol, const int64_t lo[3], const int64_t hi[3]);
void um_stats_parts_hist(um_stats_parts *p, const umbra_volume *vol, const int64_t lo[3], const int64_t hi[3]);
void um_stats_parts_finish(const um_stats_parts *p, umbra_volume *vol);
void um_stats_parts_free(um_stats_parts *p);

/* The rotation (or rotation and reflection) from the volume's own frame,
 * origin + index * spacing, to the world: vol->directions when they are
 * orthonormal, else their nearest orthonormal matrix (the polar factor);
 * the identity when the directions are degenerate. Returns 0 when d is
 * exactly the identity (the world is the volume's own frame), else 1. */
int um_volume_frame(const umbra_volume *vol, double d[3][3]);

#endif
