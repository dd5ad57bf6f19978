/* transmittance.h -- the light reaching a sample: the one place every renderer
 * asks for it. The shadow ray (raymarch) marches to the box; the light
 * grid (lightvolume, light_grid.h) is read by trilinear lookup; the
 * half-angle slicer carries its own light buffer (slice/). */
#ifndef UMBRA_RENDER_TRANSMITTANCE_H
#define UMBRA_RENDER_TRANSMITTANCE_H

#include "render/frame/frame.h"

/* Transmittance from index point p towards the light to the volume
 * boundary, by marching a shadow ray (transmittance.c); light per channel. */
void um_shadow_ray(const um_frame *fr, const float p[3], float T[3], int64_t *nsamples);

/* The light volume's light at index point p (inside the volume): the grid
 * read one node spacing nearer the light, attenuated over that segment by
 * marching it (transmittance.c); light per channel. */
void um_light_volume_at(const um_frame *fr, const float p[3], float T[3]);

#endif
