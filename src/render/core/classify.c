/* classify.c -- the transfer function baked into a lookup table of colour,
 * extinction and corrected opacity (DESIGN 2), shared by every renderer. */
#include "render/core/classify.h"
#include "render/core/tf2d_table.h"
#include "umbra.h"

#include <stdio.h>
#include <math.h>
#include <stdlib.h>

enum { LUT_ENTRIES = 4096, PREINT_ENTRIES = 256 };

/* The 2D table of um_preint for the nominal length d. Along the 1D
 * table's entries (unit u) colour and extinction are linear, so the
 * integrals S(u) of sigma and K(u) of c sigma from entry 0 are exact sums
 * of each entry's integral plus the part of the last. The values between
 * two 2D entries k and k+1 then have the mean extinction sigma_k =
 * (S(u_k+1) - S(u_k)) / du and the mean colour c_k = (K(u_k+1) - K(u_k))
 * / (S(u_k+1) - S(u_k)); a segment from entry i to entry j (m = |j - i|
 * apart) passes them in order, each over d / m of its length, and is
 * their front-to-back composite: the light of the segment's back is
 * attenuated by its front, which for opaque TFs decides its colour.
 * Where sigma is 0 between two values every part has opacity exactly 0
 * (the empty-space test relies on it). O(n^3 / 3) products and sums. */
static int preint_build(um_lut *lut, double d)
{
    const int n = lut->n, N = PREINT_ENTRIES;
    um_preint *t = lut->pre;
    t->n = N;
    t->scale = (float)((N - 1) / ((double)t->hi - t->lo));
    if (!t->rgba && !(t->rgba = malloc((size_t)N * N * 4 * sizeof(float)))) return -1;
    double *ps = malloc(((size_t)4 * n + 8 * N) * sizeof(double));
    float *keep = malloc((size_t)N * N * sizeof(float));
    if (!ps || !keep) { free(ps); free(keep); return -1; }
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
    /* The 2D table spans the data's values, which may reach beyond the
     * 1D table's (the TF's points): there the TF is its end points'. In
     * 1D entries u from umin <= 0 to umax >= n - 1. */
    const double umin = ((double)t->lo - lut->lo) * lut->scale, umax = ((double)t->hi - lut->lo) * lut->scale;
    const double du = (umax - umin) / (N - 1);
    const double S0 = -umin * lut->sigma[0];
    double K0[3];
    for (int c = 0; c < 3; c++) K0[c] = -umin * lut->rgb[c] * lut->sigma[0];
    for (int i = 0; i < N; i++) {
        const double u = umin + i * du;
        if (u <= 0 || u >= n - 1) {                /* beyond the TF's points */
            const int e = u <= 0 ? 0 : n - 1;
            const double se = lut->sigma[e], w = u <= 0 ? u - umin : u - (n - 1);
            S[i] = (u <= 0 ? 0 : S0 + ps[n - 1]) + w * se;
            sig[i] = se;
            for (int c = 0; c < 3; c++) {
                const double ce = lut->rgb[3 * e + c];
                K[3 * i + c] = (u <= 0 ? 0 : K0[c] + pk[3 * (n - 1) + c]) + w * ce * se;
                col[3 * i + c] = ce;
            }
            continue;
        }
        int k = (int)u;
        if (k > n - 2) k = n - 2;
        const double f = u - k, s0 = lut->sigma[k], ds = lut->sigma[k + 1] - s0;
        S[i] = S0 + ps[k] + s0 * f + ds * f * f / 2;
        sig[i] = s0 + ds * f;
        for (int c = 0; c < 3; c++) {
            const double c0 = lut->rgb[3 * k + c], dc = lut->rgb[3 * k + 3 + c] - c0;
            K[3 * i + c] = K0[c] + pk[3 * k + c] + c0 * s0 * f +
                           (c0 * ds + dc * s0) * f * f / 2 + dc * ds * f * f * f / 3;
            col[3 * i + c] = c0 + dc * f;
        }
    }
    /* diag: the segments within one value (i = j); then the parts
     * between entries k and k+1: mean extinction (per world unit) in
     * sig[k] (the values at the entries are no longer needed) and colour
     * pc; keep[k * N + m]: the transmittance of part k over d / m. */
    float *pc = malloc((size_t)N * 3 * sizeof(float));
    float *diag = malloc((size_t)N * 4 * sizeof(float));
    if (!pc || !diag) { free(ps); free(keep); free(pc); free(diag); return -1; }
    for (int k = 0; k < N; k++) {
        for (int c = 0; c < 3; c++) diag[4 * k + c] = (float)col[3 * k + c];
        diag[4 * k + 3] = sig[k] > 0 ? (float)-expm1(-sig[k] * d) : 0.f;
    }
    for (int k = 0; k + 1 < N; k++) {
        const double dS = S[k + 1] - S[k];
        sig[k] = dS / du;
        for (int c = 0; c < 3; c++) {
            const double v = dS != 0 ? (K[3 * (k + 1) + c] - K[3 * k + c]) / dS : 0;
            pc[3 * k + c] = (float)(v < 0 ? 0 : v > 1 ? 1 : v);
        }
    }
    for (int k = 0; k + 1 < N; k++)
        for (int m = 1; m < N; m++) keep[(size_t)k * N + m] = sig[k] > 0 ? (float)exp(-sig[k] * d / m) : 1.f;
    /* Row i (front i): every back j = i +- m at once, part by part from
     * the front, so the inner loop runs over m (contiguous, vectorised);
     * each entry still composites its parts in order. */
    float *acc = malloc((size_t)N * 4 * sizeof(float));
    if (!acc) { free(ps); free(keep); free(pc); free(diag); return -1; }
    float *restrict T = acc, *restrict C0 = acc + N, *restrict C1 = acc + 2 * N, *restrict C2 = acc + 3 * N;
    for (int i = 0; i < N; i++) {
        float *row = t->rgba + 4 * (size_t)i * N;
        for (int c = 0; c < 4; c++) row[4 * i + c] = diag[4 * i + c];
        for (int dir = -1; dir <= 1; dir += 2) {
            const int mmax = dir > 0 ? N - 1 - i : i;        /* backs j = i + dir m, m = 1 .. mmax */
            for (int m = 1; m <= mmax; m++) { T[m] = 1.f; C0[m] = C1[m] = C2[m] = 0.f; }
            /* parts i .. N-2 upwards (for j > k), i-1 .. 0 downwards (for j <= k) */
            for (int q = 1; q <= mmax; q++) {
                const int k = dir > 0 ? i + q - 1 : i - q;
                const float *restrict kp = keep + (size_t)k * N;
                const float r = pc[3 * k], g = pc[3 * k + 1], b = pc[3 * k + 2];
                for (int m = q; m <= mmax; m++) {
                    const float w = T[m] * (1.f - kp[m]);
                    C0[m] += w * r;
                    C1[m] += w * g;
                    C2[m] += w * b;
                    T[m] *= kp[m];
                }
            }
            for (int m = 1; m <= mmax; m++) {
                const int j = i + dir * m;
                const float a = 1.f - T[m];
                float *e = row + 4 * j;
                if (a > 0.f) { e[0] = C0[m] / a; e[1] = C1[m] / a; e[2] = C2[m] / a; }
                else for (int c = 0; c < 3; c++) e[c] = 0.5f * (diag[4 * i + c] + diag[4 * j + c]);
                for (int c = 0; c < 3; c++) e[c] = e[c] > 1.f ? 1.f : e[c];
                e[3] = a;
            }
        }
    }
    free(acc);
    free(ps);
    free(keep);
    free(pc);
    free(diag);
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
    lut->ngrad = 0;
    lut->grad = NULL;
    lut->tf2d = NULL;
    lut->rgb = lut->sigma = lut->alpha = lut->chroma = NULL;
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
    if (tf->ngradient > 0) {
        if (!(lut->grad = malloc(2 * (size_t)tf->ngradient * sizeof(float)))) {
            um_lut_free(lut);
            return umbra_error_set("out of memory building the transfer-function table");
        }
        lut->ngrad = tf->ngradient;
        for (int i = 0; i < tf->ngradient; i++) {
            lut->grad[2 * i] = (float)tf->gradient[i].g;
            lut->grad[2 * i + 1] = (float)tf->gradient[i].a;
        }
    }
    if (opt->classify == UMBRA_CLASSIFY_PREINTEGRATED) {
        if (!(lut->pre = calloc(1, sizeof *lut->pre))) {
            um_lut_free(lut);
            return umbra_error_set("out of memory building the transfer-function table");
        }
        /* Segments run between the data's values, whatever the TF's. */
        double plo = lo, phi = hi;
        if (vol->have_stats && vol->min < plo) plo = vol->min;
        if (vol->have_stats && vol->max > phi) phi = vol->max;
        lut->pre->lo = (float)plo;
        lut->pre->hi = (float)phi;
        if (!(lut->pre->hi > lut->pre->lo)) lut->pre->hi = lut->pre->lo + 1.f;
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
    free(lut->grad);
    lut->grad = NULL;
    lut->ngrad = 0;
    um_tf2d_table_free(lut->tf2d);
    lut->tf2d = NULL;
    if (lut->pre) free(lut->pre->rgba);
    free(lut->pre);
    lut->pre = NULL;
    lut->rgb = lut->sigma = lut->alpha = lut->chroma = NULL;
}
