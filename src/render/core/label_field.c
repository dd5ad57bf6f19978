/* label_field.c -- the table of a label map: each value's extinction and
 * extinction-weighted colour (label_field.h). */
#include "render/core/label_field.h"
#include "umbra.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Distinct colours that stay apart on grey and on one another (the first
 * twelve of Trubetskoy's "20 simple, distinct colours"). */
const unsigned char um_label_palette[UM_PALETTE_SIZE][3] = {
    {230, 25, 75},  {60, 180, 75},  {255, 225, 25}, {0, 130, 200},  {245, 130, 48}, {145, 30, 180},
    {70, 240, 240}, {240, 50, 230}, {210, 245, 60}, {250, 190, 212}, {0, 128, 128}, {170, 110, 40},
};

/* Tables give display (sRGB) colours; the renderer works in linear RGB,
 * so an opaque unlit label shows its table colour in the PNG. */
static double srgb_decode(double c)
{
    c = c < 0 ? 0 : c > 1 ? 1 : c;
    return c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4);
}

int um_label_field_init(um_label_field *L, const umbra_volume *labels, int maxval, const umbra_labels *table,
                        double opacity, double density_scale, double d_ref, float gnorm)
{
    memset(L, 0, sizeof *L);
    L->data = labels->data;
    L->generation = labels->generation;
    L->type = labels->type;
    L->stride[0] = 1;
    L->stride[1] = labels->dims[0];
    L->stride[2] = labels->dims[0] * labels->dims[1];
    for (int a = 0; a < 3; a++) {
        L->hi[a] = (float)(labels->dims[a] - 1);
        L->imax[a] = labels->dims[a] > 1 ? labels->dims[a] - 2 : 0;
        L->d[a] = labels->dims[a] > 1 ? L->stride[a] : 0;
        L->inv_spacing[a] = (float)(1.0 / labels->spacing[a]);
    }
    L->gnorm = gnorm;
    L->nvals = maxval + 1;
    if (!(L->tab = calloc((size_t)L->nvals * 4, sizeof(float))))
        return umbra_error_set("out of memory for the label table");
    for (int v = 0; v < L->nvals; v++) {
        double rgb[3], a;
        if (table) {
            const umbra_label *e = umbra_labels_find(table, v);
            if (!e) continue;                      /* not in the table: transparent */
            for (int c = 0; c < 3; c++) rgb[c] = e->rgba[c];
            a = e->rgba[3];
        } else {
            if (v == 0) continue;
            for (int c = 0; c < 3; c++) rgb[c] = um_label_palette[(v - 1) % UM_PALETTE_SIZE][c] / 255.0;
            a = 1;
        }
        a *= opacity;
        if (!(a > 0)) continue;
        /* The TF's conversion (classify.c): a per opacity unit, or density. */
        const double sigma = density_scale > 0 ? density_scale * a : -log1p(-fmin(a, 1.0 - 1e-6)) / d_ref;
        float *t = L->tab + 4 * (size_t)v;
        t[0] = (float)sigma;
        for (int c = 0; c < 3; c++) t[1 + c] = (float)(sigma * srgb_decode(rgb[c]));
        L->any_visible = 1;
    }
    float one = 0.f;                       /* the visible values' one extinction, -1 if they differ */
    for (int v = 0; v < L->nvals && one >= 0.f; v++) {
        const float e = L->tab[4 * (size_t)v];
        if (!(e > 0.f)) continue;
        one = v < 512 && (one == 0.f || e == one) ? e : -1.f;
        if (one > 0.f) L->vis[v >> 5] |= 1u << (v & 31);
    }
    L->one_sigma = one > 0.f ? one : 0.f;
    for (int a = 0; a < 3; a++) L->nblk[a] = (labels->dims[a] + UM_LABEL_GBLK - 1) / UM_LABEL_GBLK;
    if (!(L->gblk = calloc((size_t)(L->nblk[0] * L->nblk[1] * L->nblk[2]), sizeof *L->gblk))) {
        um_label_field_free(L);
        return umbra_error_set("out of memory for the label gradients");
    }
    return 0;
}

um_label_gblock *um_label_gblock_get(const um_label_field *L, const int64_t i[3])
{
    const int64_t b = um_label_gblock_index(L, i);
    um_label_gblock *B = __atomic_load_n(&L->gblk[b], __ATOMIC_ACQUIRE), *fresh = NULL;
    if (B) return B;
    if (!(fresh = calloc(1, sizeof *fresh))) return NULL;
    if (__atomic_compare_exchange_n(&L->gblk[b], &B, fresh, 0, __ATOMIC_ACQ_REL, __ATOMIC_ACQUIRE)) return fresh;
    free(fresh);                           /* another thread made it first: B is its block */
    return B;
}

void um_label_field_free(um_label_field *L)
{
    if (L->gblk) {
        for (int64_t b = 0; b < L->nblk[0] * L->nblk[1] * L->nblk[2]; b++) free(L->gblk[b]);
        free(L->gblk);
        L->gblk = NULL;
    }
    free(L->tab);
    L->tab = NULL;
}
