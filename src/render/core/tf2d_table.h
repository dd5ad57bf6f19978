/* tf2d_table.h -- a 2D transfer function baked into a table over
 * (value, gradient magnitude) for one frame (tf2d_table.c). */
#ifndef UMBRA_RENDER_TF2D_TABLE_H
#define UMBRA_RENDER_TF2D_TABLE_H

#include "umbra.h"
#include "render/core/classify.h"
#include "render/core/sampler.h"
#include <math.h>

/* nv x ng entries: value entry i = (v - lo) * vscale over the data's
 * range, gradient entry j = |grad| * gscale over [0, gmax]; each holds
 * the extinction per world unit sigma and sigma x colour (so the
 * bilinear mix of colours is weighted by extinction, as two media's). */
typedef struct um_tf2d_table {
    int nv, ng;
    float lo, vscale, gscale;
    float *e;              /* ng * nv * 4: [(j * nv + i) * 4]: sigma r, sigma g, sigma b, sigma */
    unsigned char *live;   /* nv: 1 if value entry i or i+1 has extinction at some |grad| */
} um_tf2d_table;

/* Bake tf2d for this frame into lut->tf2d, and replace lut's 1D
 * extinction by the table's projection (the largest extinction of each
 * value over every gradient magnitude, widened to the table's
 * neighbouring entries), so the empty-space test and the slicer's
 * face test see every value some gradient makes visible. The 1D TF's
 * gradient opacity is dropped. 0, or -1 with the error set. */
int um_tf2d_table_build(um_lut *lut, const umbra_tf2d *tf2d, const umbra_volume *vol,
                        const umbra_render_options *opt);
void um_tf2d_table_free(um_tf2d_table *t);

/* Where value v falls: entry i (0..nv-2) and fraction *f. */
static inline int um_tf2d_pos(const um_tf2d_table *t, float v, float *f)
{
    float u = (v - t->lo) * t->vscale;
    const float ut = (float)(t->nv - 1);
    if (!(u > 0.f)) u = 0.f;                      /* also catches NaN */
    if (u > ut) u = ut;
    int i = (int)u;
    if (i > t->nv - 2) i = t->nv - 2;
    *f = u - (float)i;
    return i;
}

/* Bilinear lookup at value entry i + fu, gradient magnitude g: out[0..3]
 * as e. */
static inline void um_tf2d_lookup(const um_tf2d_table *t, int i, float fu, float g, float out[4])
{
    float w = g * t->gscale;
    const float wt = (float)(t->ng - 1);
    if (!(w > 0.f)) w = 0.f;
    if (w > wt) w = wt;
    int j = (int)w;
    if (j > t->ng - 2) j = t->ng - 2;
    const float fw = w - (float)j, gu = 1.f - fu, gw = 1.f - fw;
    const float *a = t->e + 4 * ((size_t)j * t->nv + i), *b = a + 4 * (size_t)t->nv;
    for (int k = 0; k < 4; k++) out[k] = (a[k] * gu + a[k + 4] * fu) * gw + (b[k] * gu + b[k + 4] * fu) * fw;
}

static inline float um_tf2d_gradmag(const um_sampler *s, const float p[3])
{
    float g[3];
    um_sampler_gradient(s, p[0], p[1], p[2], g);
    return sqrtf(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
}

/* The class of the sample at index point p of value v for a segment of
 * length d, as um_lut_lookup gives a 1D TF's. */
static inline void um_tf2d_class(const um_tf2d_table *t, const um_sampler *s, const float p[3], float v, float d,
                                 um_class *c)
{
    float e[4] = {0.f, 0.f, 0.f, 0.f}, f;
    const int i = um_tf2d_pos(t, v, &f);
    if (t->live[i]) um_tf2d_lookup(t, i, f, um_tf2d_gradmag(s, p), e);   /* the gradient only where it matters */
    c->sigma = e[3];
    if (e[3] > 0.f) {
        for (int k = 0; k < 3; k++) c->rgb[k] = e[k] / e[3];
        c->alpha = um_alpha_for(e[3], d);
    } else {
        c->rgb[0] = c->rgb[1] = c->rgb[2] = 0.f;
        c->alpha = c->sigma = 0.f;
    }
}

/* Only the extinction, for the light passes. */
static inline float um_tf2d_sigma(const um_tf2d_table *t, const um_sampler *s, const float p[3], float v)
{
    float e[4], f;
    const int i = um_tf2d_pos(t, v, &f);
    if (!t->live[i]) return 0.f;
    um_tf2d_lookup(t, i, f, um_tf2d_gradmag(s, p), e);
    return e[3];
}

#endif
