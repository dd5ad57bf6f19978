/* volume.h -- what the renderers and readers need of volumes beyond the
 * public API (volume.c). */
#ifndef UMBRA_DATA_VOLUME_H
#define UMBRA_DATA_VOLUME_H

#include "umbra.h"

/* Value of the flat voxel index converted to float. */
typedef float (*umbra_fetch_fn)(const void *data, int64_t index);
umbra_fetch_fn umbra_fetch_for(umbra_type type);
/* umbra_volume_stats on at most `threads` threads (0 = one per core). */
int umbra_volume_stats_threads(umbra_volume *vol, int threads);

#endif
