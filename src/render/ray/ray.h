/* ray.h -- the ray caster (render_ray.c, its vector march in march_simd.h). */
#ifndef UMBRA_RENDER_RAY_H
#define UMBRA_RENDER_RAY_H

#include "render/frame/frame.h"
#include "render/core/jitter.h"

#include <stdint.h>

/* One view ray of the ray caster while it is marched: segment k spans
 * [tl + k dt, tl + (k+1) dt] (tl: the box entry t0 plus the jitter's
 * offset) and its sample sits at p0 + k dp (index space), except the
 * last, cut segment's; its front is at b0 + k dp. C is composited so far and tr
 * the transmittance, 1 - A: a sample adds tr alpha rgb to C and scales tr
 * by 1 - alpha, a dependency chain of one product per sample where
 * A += (1 - A) alpha has three. */
typedef struct um_ray {
    float base[3], step[3];  /* p(t) = base + t step, t in world units */
    float p0[3], dp[3], b0[3];
    um_view vw;
    float C[3], tr;
    int64_t nsamples, nlight;
} um_ray;

/* Ray caster for none / raymarch / lightvolume (render_ray.c). */
int um_render_rays(um_frame *fr, umbra_image *img);
/* MIP, MinIP and average (project.c); with brute, every point of every
 * ray is sampled (the reference the skipping must equal). */
int um_render_projection(um_frame *fr, umbra_image *img, int brute);

#endif
