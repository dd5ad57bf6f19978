/* classify.c -- the transfer function baked into a lookup table of colour,
 * extinction and corrected opacity (DESIGN 2), shared by every renderer. */
#include "render/core/classify.h"
#include "umbra.h"

#include <stdio.h>
#include <math.h>
#include <stdlib.h>

enum { LUT_ENTRIES = 4096 };

int um_lut_build(um_lut *lut, const umbra_tf *tf, const umbra_volume *vol,
                    const umbra_render_options *opt, double d)
{
    /* The table spans the TF's points, narrowed to the data's range where
     * the statistics are known: values outside it never occur, and
     * clamping to the TF's end points is what the TF does anyway. */
    double lo = fmin(tf->color[0].x, tf->opacity[0].x);
    double hi = fmax(tf->color[tf->ncolor - 1].x, tf->opacity[tf->nopacity - 1].x);
    if (vol->have_stats) {
        if (vol->min > lo) lo = vol->min;
        if (vol->max < hi) hi = vol->max;
        if (hi < lo) lo = hi = vol->min < tf->opacity[0].x ? vol->max : vol->min;
    }
    if (!(hi > lo)) hi = lo + 1.0;

    double min_spacing = fmin(vol->spacing[0], fmin(vol->spacing[1], vol->spacing[2]));
    double d_ref = opt->opacity_unit > 0 ? opt->opacity_unit : min_spacing;

    lut->n = LUT_ENTRIES;
    lut->lo = (float)lo;
    lut->scale = (float)((LUT_ENTRIES - 1) / (hi - lo));
    lut->rgb = malloc(3 * LUT_ENTRIES * sizeof(float));
    lut->sigma = malloc(LUT_ENTRIES * sizeof(float));
    lut->alpha = malloc(LUT_ENTRIES * sizeof(float));
    if (!lut->rgb || !lut->sigma || !lut->alpha) {
        um_lut_free(lut);
        return umbra_error_set("out of memory building the transfer-function table");
    }
    lut->chroma = NULL;
    if (opt->chromatic && !(lut->chroma = malloc(3 * LUT_ENTRIES * sizeof(float)))) {
        um_lut_free(lut);
        return umbra_error_set("out of memory building the transfer-function table");
    }
    lut->all_clear = 1;
    for (int i = 0; i < LUT_ENTRIES; i++) {
        double s = lo + (hi - lo) * i / (LUT_ENTRIES - 1), rgb[3], a;
        umbra_tf_eval(tf, s, rgb, &a);
        for (int c = 0; c < 3; c++) lut->rgb[3 * i + c] = (float)rgb[c];
        double sigma;
        if (opt->density_scale > 0)
            sigma = opt->density_scale * a;               /* physical: density */
        else
            sigma = -log1p(-fmin(a, 1.0 - 1e-6)) / d_ref; /* a_ref over d_ref */
        lut->sigma[i] = (float)sigma;
        if (lut->chroma) {
            /* Light passing a medium keeps the medium's colour: a channel
             * the medium reflects weakly is absorbed more. Grey media
             * attenuate all channels alike (factors 1). */
            double mean = (rgb[0] + rgb[1] + rgb[2]) / 3;
            for (int c = 0; c < 3; c++) {
                double k = (1.02 - rgb[c]) / (1.02 - mean);
                lut->chroma[3 * i + c] = (float)(k < 0.1 ? 0.1 : k > 4 ? 4 : k);
            }
        }
        if (sigma > 0) lut->all_clear = 0;
    }
    um_lut_set_length(lut, d);
    return 0;
}

void um_lut_set_length(um_lut *lut, double d)
{
    lut->d = (float)d;
    for (int i = 0; i < lut->n; i++)
        lut->alpha[i] = (float)-expm1(-(double)lut->sigma[i] * d);
}

void um_lut_free(um_lut *lut)
{
    free(lut->rgb);
    free(lut->sigma);
    free(lut->alpha);
    free(lut->chroma);
    lut->rgb = lut->sigma = lut->alpha = lut->chroma = NULL;
}
