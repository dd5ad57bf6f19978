/* classify.c -- the transfer function baked into a lookup table of colour,
 * extinction and corrected opacity (DESIGN 2), shared by every renderer. */
#include "render/core/classify.h"
#include "umbra.h"

#include <stdio.h>
#include <math.h>
#include <stdlib.h>

enum { LUT_ENTRIES = 4096, PREINT_ENTRIES = 512 };

/* The 2D table of um_preint for the nominal length lut->d. Along the
 * 1D table's entries (unit u) colour and extinction are linear, so the
 * integrals S(u) of sigma and K(u) of c sigma from entry 0 are exact sums
 * of each entry's integral plus the part of the last; a segment from u_f
 * to u_b then has mean(sigma) = (S(u_b) - S(u_f)) / (u_b - u_f) and mean
 * colour (K(u_b) - K(u_f)) / (S(u_b) - S(u_f)). Where sigma is 0 between
 * two values, both sums hold the same terms, so the opacity is exactly 0
 * (the empty-space test relies on it). */
static int preint_build(um_lut *lut, double d)
{
    const int n = lut->n, N = PREINT_ENTRIES;
    um_preint *t = lut->pre;
    if (!t && !(t = lut->pre = calloc(1, sizeof *t))) return -1;
    t->n = N;
    t->scale = lut->scale * (float)(N - 1) / (float)(n - 1);
    if (!t->rgba && !(t->rgba = malloc((size_t)N * N * 4 * sizeof(float)))) return -1;
    double *ps = malloc((size_t)(n + 4 * N) * 4 * sizeof(double));
    if (!ps) return -1;
    double *pk = ps + n, *S = pk + 3 * (size_t)n, *K = S + N, *sig = K + 3 * (size_t)N, *col = sig + N;
    ps[0] = pk[0] = pk[1] = pk[2] = 0;
    for (int i = 0; i + 1 < n; i++) {
        const double s0 = lut->sigma[i], s1 = lut->sigma[i + 1];
        ps[i + 1] = ps[i] + 0.5 * (s0 + s1);
        for (int c = 0; c < 3; c++) {
            const double c0 = lut->rgb[3 * i + c], c1 = lut->rgb[3 * i + 3 + c];
            pk[3 * (i + 1) + c] = pk[3 * i + c] + (c0 * s0 + c1 * s1) / 3 + (c0 * s1 + c1 * s0) / 6;
        }
    }
    const double du = (double)(n - 1) / (N - 1);
    for (int i = 0; i < N; i++) {
        double u = i * du;
        int k = (int)u;
        if (k > n - 2) k = n - 2;
        const double f = u - k, s0 = lut->sigma[k], ds = lut->sigma[k + 1] - s0;
        S[i] = ps[k] + s0 * f + ds * f * f / 2;
        sig[i] = s0 + ds * f;
        for (int c = 0; c < 3; c++) {
            const double c0 = lut->rgb[3 * k + c], dc = lut->rgb[3 * k + 3 + c] - c0;
            K[3 * i + c] = pk[3 * k + c] + c0 * s0 * f + (c0 * ds + dc * s0) * f * f / 2 + dc * ds * f * f * f / 3;
            col[3 * i + c] = c0 + dc * f;
        }
    }
    for (int i = 0; i < N; i++) {
        float *row = t->rgba + 4 * (size_t)i * N;
        for (int j = 0; j < N; j++) {
            double mean, rgb[3];
            const double dS = S[j] - S[i];
            if (i == j) {
                mean = sig[i];
                for (int c = 0; c < 3; c++) rgb[c] = col[3 * i + c];
            } else {
                mean = dS / ((j - i) * du);
                for (int c = 0; c < 3; c++)
                    rgb[c] = dS != 0 ? (K[3 * j + c] - K[3 * i + c]) / dS : 0.5 * (col[3 * i + c] + col[3 * j + c]);
            }
            for (int c = 0; c < 3; c++) row[4 * j + c] = (float)(rgb[c] < 0 ? 0 : rgb[c] > 1 ? 1 : rgb[c]);
            row[4 * j + 3] = mean > 0 ? (float)-expm1(-mean * d) : 0.f;
        }
    }
    free(ps);
    /* A lookup reads 2D entries up to one beyond its values each way,
     * each du 1D entries wide; one more for rounding. */
    lut->margin = (float)du + 1.f;
    return 0;
}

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

    lut->pre = NULL;
    lut->margin = 0.f;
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
    if (opt->classify == UMBRA_CLASSIFY_PREINTEGRATED && !(lut->pre = calloc(1, sizeof *lut->pre))) {
        um_lut_free(lut);
        return umbra_error_set("out of memory building the transfer-function table");
    }
    if (um_lut_set_length(lut, d)) {
        um_lut_free(lut);
        return umbra_error_set("out of memory building the pre-integrated transfer-function table");
    }
    return 0;
}

int um_lut_set_length(um_lut *lut, double d)
{
    lut->d = (float)d;
    for (int i = 0; i < lut->n; i++)
        lut->alpha[i] = (float)-expm1(-(double)lut->sigma[i] * d);
    return lut->pre ? preint_build(lut, d) : 0;
}

void um_lut_free(um_lut *lut)
{
    free(lut->rgb);
    free(lut->sigma);
    free(lut->alpha);
    free(lut->chroma);
    if (lut->pre) free(lut->pre->rgba);
    free(lut->pre);
    lut->pre = NULL;
    lut->rgb = lut->sigma = lut->alpha = lut->chroma = NULL;
}
