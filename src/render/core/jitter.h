/* jitter.h -- the per-pixel jitter of the samples' lattice, shared by the
 * ray caster and half-angle slicing (whose eye samples lie where the ray
 * caster's do). */
#ifndef UMBRA_RENDER_JITTER_H
#define UMBRA_RENDER_JITTER_H

#include <stdint.h>

/* A 64 x 64 blue-noise threshold map, each of 0 .. 4095 once
 * (render/ray/blue_noise.c, written by scripts/blue_noise.c). */
extern const uint16_t um_blue_noise[64 * 64];

/* The jitter of pixel (px, py), in (0, 1): the blue-noise map tiled over
 * the image. Neighbouring pixels get offsets far apart and the pattern
 * has no low frequencies, so the rings become fine, even grain. A
 * function of the pixel only, so images are the same for every tiling
 * and thread count, and the same for every shadow method. */
static inline double um_ray_jitter(int px, int py)
{
    return (um_blue_noise[(py & 63) * 64 + (px & 63)] + 0.5) / 4096.0;
}

#endif
