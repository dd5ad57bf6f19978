/* classify.h -- the transfer function baked into a table (classify.c). */
#ifndef UMBRA_RENDER_CLASSIFY_H
#define UMBRA_RENDER_CLASSIFY_H

#include "umbra.h"
#include <math.h>

/* The transfer function baked into a table over data values, with the
 * opacity correction of DESIGN 2 applied for one nominal segment length. */
typedef struct {
    int n;
    float lo, scale;        /* entry = (s - lo) * scale, clamped to [0, n-1] */
    float *rgb;             /* n*3: colour (albedo in phase mode) */
    float *sigma;           /* n: extinction per world unit */
    float *alpha;           /* n: opacity of a segment of length d */
    float *chroma;          /* n*3 or NULL: per-channel extinction factors
                               (chromatic attenuation of the light) */
    float d;                /* nominal segment length, world units */
    int all_clear;          /* no value has any opacity */
} um_lut;

int um_lut_build(um_lut *lut, const umbra_tf *tf, const umbra_volume *vol,
                    const umbra_render_options *opt, double d);
void um_lut_free(um_lut *lut);
/* Change the nominal segment length (recomputes alpha from sigma). */
void um_lut_set_length(um_lut *lut, double d);

typedef struct { float rgb[3]; float alpha; float sigma; } um_class;

/* Per-channel extinction factors of the light at value s (1,1,1 unless
 * chromatic attenuation is on). */
static inline void um_lut_chroma(const um_lut *lut, float s, float k[3])
{
    if (!lut->chroma) { k[0] = k[1] = k[2] = 1.f; return; }
    float u = (s - lut->lo) * lut->scale;
    if (!(u > 0.f)) u = 0.f;
    if (u > (float)(lut->n - 1)) u = (float)(lut->n - 1);
    int i = (int)(u + 0.5f);
    k[0] = lut->chroma[3 * i]; k[1] = lut->chroma[3 * i + 1]; k[2] = lut->chroma[3 * i + 2];
}

/* Where value s falls in the table: entry i (0..n-2) and fraction f. */
static inline int um_lut_pos(const um_lut *lut, float s, float *f)
{
    float u = (s - lut->lo) * lut->scale;
    if (!(u > 0.f)) u = 0.f;                      /* also catches NaN */
    if (u > (float)(lut->n - 1)) u = (float)(lut->n - 1);
    int i = (int)u;
    if (i > lut->n - 2) i = lut->n - 2;
    *f = u - (float)i;
    return i;
}

static inline void um_lut_lookup(const um_lut *lut, float s, um_class *c)
{
    float f;
    int i = um_lut_pos(lut, s, &f);
    float g = 1.f - f;
    const float *a = lut->rgb + 3 * i;
    c->rgb[0] = a[0] * g + a[3] * f;
    c->rgb[1] = a[1] * g + a[4] * f;
    c->rgb[2] = a[2] * g + a[5] * f;
    c->alpha = lut->alpha[i] * g + lut->alpha[i + 1] * f;
    c->sigma = lut->sigma[i] * g + lut->sigma[i + 1] * f;
}

/* Only the extinction (the light passes need nothing else); the same
 * value um_lut_lookup gives. */
static inline float um_lut_sigma(const um_lut *lut, float s)
{
    float f;
    int i = um_lut_pos(lut, s, &f);
    return lut->sigma[i] * (1.f - f) + lut->sigma[i + 1] * f;
}

/* The opacity of a nominal segment, as um_lut_lookup gives it. */
static inline float um_lut_alpha(const um_lut *lut, float s)
{
    float f;
    int i = um_lut_pos(lut, s, &f);
    return lut->alpha[i] * (1.f - f) + lut->alpha[i + 1] * f;
}

/* Opacity of a segment of length len given extinction sigma. */
static inline float um_alpha_for(float sigma, float len)
{
    return 1.f - expf(-sigma * len);
}

#endif
