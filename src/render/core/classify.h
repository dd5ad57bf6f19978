/* classify.h -- the transfer function baked into a table (classify.c). */
#ifndef UMBRA_RENDER_CLASSIFY_H
#define UMBRA_RENDER_CLASSIFY_H

#include "umbra.h"
#include "render/core/sampler.h"
#include <math.h>

/* Pre-integrated classification (Engel, Kraus and Ertl 2001): for a
 * segment of the nominal length d whose value runs linearly from sf (its
 * front) to sb (its back), the opacity 1 - exp(-d mean(sigma)) and the
 * extinction-weighted mean colour, mean(c sigma) / mean(sigma), the means
 * over the values from sf to sb; built from the 1D table's (piecewise
 * linear) colour and extinction by their exact integrals. n x n entries
 * over the data's value range (beyond the TF's points the TF is its end
 * points'), bilinear between them. */
typedef struct {
    int n;
    float lo, hi;           /* the values of entries 0 and n-1 */
    float scale;            /* entry = (s - lo) * scale, clamped to [0, n-1] */
    float *rgba;            /* n*n*4: [(front * n + back) * 4]: colour, opacity */
} um_preint;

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
    um_preint *pre;         /* classify preintegrated: the 2D table, else NULL */
    float margin;           /* table entries the empty-space test widens a
                               cell's range by beyond the 1D lookup's own:
                               the 2D table's entry width, 0 without it */
    int ngrad;              /* gradient-opacity points (0: none, multiplier 1) */
    float *grad;            /* ngrad pairs (|grad|, multiplier), sorted */
    /* A 2D TF's table (tf2d_table.h), which then classifies every sample;
     * NULL without. */
    struct um_tf2d_table *tf2d;
} um_lut;

/* The 1D table, and the 2D one too when opt->classify is preintegrated. */
int um_lut_build(um_lut *lut, const umbra_tf *tf, const umbra_volume *vol,
                    const umbra_render_options *opt, double d);
void um_lut_free(um_lut *lut);
/* Change the nominal segment length (recomputes alpha from sigma, and the
 * 2D table where there is one; returns -1 if out of memory for it). */
int um_lut_set_length(um_lut *lut, double d);

typedef struct { float rgb[3]; float alpha; float sigma; } um_class;

/* The gradient-opacity multiplier at gradient magnitude g (1 without
 * points): the TF's piecewise linear function, its end points' beyond. */
static inline float um_lut_gradop(const um_lut *lut, float g)
{
    const int n = lut->ngrad;
    const float *q = lut->grad;
    if (n < 1) return 1.f;
    if (!(g > q[0])) return q[1];
    if (g >= q[2 * (n - 1)]) return q[2 * (n - 1) + 1];
    int i = 0;
    while (i < n - 2 && g >= q[2 * (i + 1)]) i++;
    const float w = q[2 * i + 2] - q[2 * i];
    return w > 0.f ? q[2 * i + 1] + (q[2 * i + 3] - q[2 * i + 1]) * ((g - q[2 * i]) / w) : q[2 * i + 3];
}

/* The gradient-opacity multiplier of the sample at index point p (inside
 * the box): um_lut_gradop at the magnitude of um_sampler_gradient. Every
 * method scales the sample's extinction by it, sigma' = sigma m (so the
 * opacity of a segment of length len is 1 - exp(-sigma m len)), on view
 * rays and light paths alike. */
static inline float um_lut_gradop_at(const um_lut *lut, const um_sampler *s, const float p[3])
{
    float g[3];
    um_sampler_gradient(s, p[0], p[1], p[2], g);
    return um_lut_gradop(lut, sqrtf(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]));
}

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

/* The pre-integrated table's cell (offset of its first entry, in entries)
 * holding the segment from value sf to sb, and the fractions within it. */
static inline size_t um_preint_cell(const um_preint *t, float sf, float sb, float *fu, float *fv)
{
    const float top = (float)(t->n - 1);
    float u = (sf - t->lo) * t->scale, v = (sb - t->lo) * t->scale;
    if (!(u > 0.f)) u = 0.f;                      /* also catches NaN */
    if (u > top) u = top;
    if (!(v > 0.f)) v = 0.f;
    if (v > top) v = top;
    int i = (int)u, j = (int)v;
    if (i > t->n - 2) i = t->n - 2;
    if (j > t->n - 2) j = t->n - 2;
    *fu = u - (float)i;
    *fv = v - (float)j;
    return (size_t)i * t->n + j;
}

/* The pre-integrated class of a segment from value sf to value sb, of
 * the nominal length: colour and opacity (sigma is 1 where the opacity
 * is positive, else 0: only its sign is meant). */
static inline void um_preint_lookup(const um_lut *lut, float sf, float sb, um_class *c)
{
    const um_preint *t = lut->pre;
    float fu, fv;
    const size_t at = um_preint_cell(t, sf, sb, &fu, &fv);
    const float gu = 1.f - fu, gv = 1.f - fv;
    const float *a = t->rgba + 4 * at, *b = a + 4 * (size_t)t->n;
    float out[4];
    for (int k = 0; k < 4; k++) out[k] = (a[k] * gv + a[k + 4] * fv) * gu + (b[k] * gv + b[k + 4] * fv) * fu;
    c->rgb[0] = out[0]; c->rgb[1] = out[1]; c->rgb[2] = out[2];
    c->alpha = out[3];
    c->sigma = out[3] > 0.f ? 1.f : 0.f;
}

/* The opacity of a part len of a segment of the nominal length d whose
 * whole opacity is alpha: 1 - (1 - alpha)^(len / d). */
static inline float um_alpha_part(float alpha, float len, float d)
{
    return alpha >= 1.f ? 1.f : -expm1f(log1pf(-alpha) * (len / d));
}

/* Opacity of a segment of length len given extinction sigma. */
static inline float um_alpha_for(float sigma, float len)
{
    return 1.f - expf(-sigma * len);
}

#endif
