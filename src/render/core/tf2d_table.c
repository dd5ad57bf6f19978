/* tf2d_table.c -- a 2D transfer function baked per frame into a table
 * over (value, |grad|), and its projection onto the 1D table for the
 * empty-space test (tf2d_table.h). */
#include "render/core/tf2d_table.h"
#include "tf/tf.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { TF2D_VALUES = 256, TF2D_GRADIENTS = 256 };

void um_tf2d_table_free(um_tf2d_table *t)
{
    if (!t) return;
    free(t->e);
    free(t->live);
    free(t);
}

int um_tf2d_table_build(um_lut *lut, const umbra_tf2d *tf2d, const umbra_volume *vol,
                        const umbra_render_options *opt)
{
    /* Values over the data's range (the widgets' extent without
     * statistics); gradient magnitudes up to the largest central
     * difference (v(p+1) - v(p-1)) / 2 per axis that range allows. */
    double lo = INFINITY, hi = -INFINITY;
    if (vol->have_stats) {
        lo = vol->min;
        hi = vol->max;
    } else {
        for (int k = 0; k < tf2d->n; k++) {
            const umbra_tf2d_widget *w = &tf2d->w[k];
            const double h = w->type == UMBRA_TF2D_TRIANGLE ? 0.5 * w->width : 0;
            lo = fmin(lo, fmin(w->value[0], w->value[1]) - h);
            hi = fmax(hi, fmax(w->value[0], w->value[1]) + h);
        }
    }
    if (!(hi > lo)) hi = lo + 1.0;
    double inv2 = 0;
    for (int a = 0; a < 3; a++) inv2 += 1.0 / (vol->spacing[a] * vol->spacing[a]);
    double gmax = 0.5 * (hi - lo) * sqrt(inv2);
    if (!(gmax > 0) || !isfinite(gmax)) gmax = 1.0;
    const double min_spacing = fmin(vol->spacing[0], fmin(vol->spacing[1], vol->spacing[2]));
    const double d_ref = opt->opacity_unit > 0 ? opt->opacity_unit : min_spacing;

    um_tf2d_table *t = calloc(1, sizeof *t);
    const int nv = TF2D_VALUES, ng = TF2D_GRADIENTS;
    if (!t || !(t->e = malloc((size_t)nv * ng * 4 * sizeof(float))) || !(t->live = calloc((size_t)nv, 1))) {
        um_tf2d_table_free(t);
        return umbra_error_set("out of memory building the 2D transfer-function table");
    }
    t->nv = nv;
    t->ng = ng;
    t->lo = (float)lo;
    t->vscale = (float)((nv - 1) / (hi - lo));
    t->gscale = (float)((ng - 1) / gmax);
    float *rowmax = calloc((size_t)nv, sizeof(float));
    if (!rowmax) {
        um_tf2d_table_free(t);
        return umbra_error_set("out of memory building the 2D transfer-function table");
    }
    /* Each entry: the widgets' extinctions (the 1D TF's conversion of an
     * opacity per opacity unit, or density) summed, colours weighted by them. */
    for (int j = 0; j < ng; j++) {
        const double g = gmax * j / (ng - 1);
        for (int i = 0; i < nv; i++) {
            const double v = lo + (hi - lo) * i / (nv - 1);
            double sig = 0, c[3] = {0, 0, 0};
            for (int k = 0; k < tf2d->n; k++) {
                const double a = um_tf2d_widget_opacity(&tf2d->w[k], v, g);
                if (!(a > 0)) continue;
                const double s = opt->density_scale > 0 ? opt->density_scale * a : -log1p(-fmin(a, 1.0 - 1e-6)) / d_ref;
                sig += s;
                for (int q = 0; q < 3; q++) c[q] += s * tf2d->w[k].color[q];
            }
            float *e = t->e + 4 * ((size_t)j * nv + i);
            for (int q = 0; q < 3; q++) e[q] = (float)c[q];
            e[3] = (float)sig;
            if (e[3] > rowmax[i]) rowmax[i] = e[3];
        }
    }
    for (int i = 0; i + 1 < nv; i++) t->live[i] = rowmax[i] > 0.f || rowmax[i + 1] > 0.f;
    t->live[nv - 1] = t->live[nv - 2];

    /* The 1D table over the same values: entry m holds the largest
     * extinction of the 2D value entries either side of it, so wherever a
     * 2D lookup can have extinction the 1D one has too. */
    const int n = lut->n;
    lut->lo = (float)lo;
    lut->scale = (float)((n - 1) / (hi - lo));
    lut->all_clear = 1;
    for (int m = 0; m < n; m++) {
        const double u = (double)m * (nv - 1) / (n - 1);
        int i = (int)floor(u);
        if (i > nv - 1) i = nv - 1;
        const int i0 = i > 0 ? i - 1 : 0, i1 = i + 1 < nv ? i + 1 : nv - 1;
        float s = rowmax[i0];
        for (int q = i0 + 1; q <= i1; q++) s = rowmax[q] > s ? rowmax[q] : s;
        lut->sigma[m] = s;
        if (s > 0.f) lut->all_clear = 0;
    }
    free(rowmax);
    free(lut->grad);
    lut->grad = NULL;
    lut->ngrad = 0;
    lut->tf2d = t;
    um_lut_set_length(lut, lut->d);
    return 0;
}
