/* label_field.h -- a label map classified voxel by voxel, then
 * interpolated (label_field.c builds its table). */
#ifndef UMBRA_RENDER_LABEL_FIELD_H
#define UMBRA_RENDER_LABEL_FIELD_H

#include "umbra.h"
#include <stdint.h>
#include <string.h>

/* A label volume on the intensity volume's grid, with per value
 * (0..nvals-1) its extinction sigma_L and sigma_L times its linear colour.
 * At a point the field is the trilinear interpolation of its voxels'
 * entries: the extinction sum w_i sigma_i and the extinction-weighted
 * colour sum w_i sigma_i c_i, which is the trilinear interpolation of
 * each label's indicator function weighted by its extinction. So a point
 * between label 1 and label 5 mixes their colours only, never those of
 * the values between. */
typedef struct um_label_field {
    const void *data;
    uint64_t generation;          /* the volume's (the light grid's cache key) */
    umbra_type type;
    int64_t stride[3];            /* 1, nx, nx*ny */
    int64_t imax[3];              /* last cell index per axis: max(n-2, 0) */
    int64_t d[3];                 /* offset to the next voxel per axis (0 if n = 1) */
    float hi[3];                  /* n-1 per axis */
    float inv_spacing[3];
    int nvals;                    /* values 0..nvals-1 have entries */
    float *tab;                   /* nvals*4: sigma, sigma r, sigma g, sigma b */
    float gnorm;                  /* the shading gradient's scale (um_label_gradient) */
    int only;                     /* the intensity TF is not drawn */
    const uint32_t *touch;        /* um_label_cells_touch's bits: where the field may not be 0 */
    int any_visible;              /* some value has extinction */
    int64_t nblk[3];              /* the gradient cache's blocks per axis (UM_LABEL_GBLK voxels a side) */
    struct um_label_gblock **gblk; /* per block, filled as shading asks (um_label_gradient) */
} um_label_field;

/* The shading gradient at the voxels (um_label_gradient_voxel), cached per
 * frame in blocks of 8^3 voxels made when a sample first needs one of
 * theirs: per voxel its three components' bits and a fourth word, 1 once
 * they are there. Threads that race on a voxel compute the same values. */
enum { UM_LABEL_GBLK = 8 };
typedef struct um_label_gblock {
    uint32_t g[UM_LABEL_GBLK * UM_LABEL_GBLK * UM_LABEL_GBLK][4];
} um_label_gblock;

/* The media of a point (um_frame.media): the TF's, the labels', and
 * channel k's (k = 1..3) UM_MEDIUM_CHANNEL << (k - 1). */
enum { UM_MEDIUM_TF = 1, UM_MEDIUM_LABELS = 2, UM_MEDIUM_CHANNEL = 4 };

/* The palette of label values without a table: value v >= 1 takes entry
 * (v - 1) % UM_PALETTE_SIZE (sRGB bytes), opaque; 0 is transparent. */
enum { UM_PALETTE_SIZE = 12 };
extern const unsigned char um_label_palette[UM_PALETTE_SIZE][3];

/* Set up the field of labels (values 0..maxval) with table (NULL: the
 * palette), the opacity scale, and the TF's conversion of an opacity to
 * an extinction (density_scale > 0: sigma = density_scale a; else
 * -ln(1 - a) / d_ref). gnorm: see um_label_gradient. */
int um_label_field_init(um_label_field *L, const umbra_volume *labels, int maxval, const umbra_labels *table,
                        double opacity, double density_scale, double d_ref, float gnorm);
void um_label_field_free(um_label_field *L);

/* The eight voxels of the cell that index point (x, y, z) falls in, as
 * the sampler chooses it, and the fractions. */
#define UM_LABEL_CORNERS(T)                                                              \
    static inline void um_label_corners_##T(const T *p, const int64_t d[3], int32_t v[8]) \
    {                                                                                    \
        v[0] = p[0];               v[1] = p[d[0]];                                       \
        v[2] = p[d[1]];            v[3] = p[d[1] + d[0]];                                \
        v[4] = p[d[2]];            v[5] = p[d[2] + d[0]];                                \
        v[6] = p[d[2] + d[1]];     v[7] = p[d[2] + d[1] + d[0]];                         \
    }
UM_LABEL_CORNERS(uint8_t) UM_LABEL_CORNERS(int8_t) UM_LABEL_CORNERS(uint16_t)
UM_LABEL_CORNERS(int16_t) UM_LABEL_CORNERS(uint32_t) UM_LABEL_CORNERS(int32_t)
#undef UM_LABEL_CORNERS

/* The offset of the first corner of the cell of index point p (inside)
 * and the fractions f within it. */
static inline int64_t um_label_at(const um_label_field *L, const float p[3], float f[3])
{
    int64_t i[3];
    for (int a = 0; a < 3; a++) {
        int64_t c = (int64_t)p[a];
        if (c > L->imax[a]) c = L->imax[a];
        i[a] = c;
        f[a] = p[a] - (float)c;
    }
    return i[0] + i[1] * L->stride[1] + i[2] * L->stride[2];
}

/* The eight corners' values of the cell whose first corner is at. */
static inline void um_label_corners_at(const um_label_field *L, int64_t at, int32_t v[8])
{
    switch (L->type) {
    case UMBRA_UINT8: um_label_corners_uint8_t((const uint8_t *)L->data + at, L->d, v); break;
    case UMBRA_INT8: um_label_corners_int8_t((const int8_t *)L->data + at, L->d, v); break;
    case UMBRA_UINT16: um_label_corners_uint16_t((const uint16_t *)L->data + at, L->d, v); break;
    case UMBRA_INT16: um_label_corners_int16_t((const int16_t *)L->data + at, L->d, v); break;
    case UMBRA_UINT32: um_label_corners_uint32_t((const uint32_t *)L->data + at, L->d, v); break;
    default: um_label_corners_int32_t((const int32_t *)L->data + at, L->d, v); break;
    }
}

/* The corners' values of the cell of index point p (inside) and the
 * fractions f within it. */
static inline void um_label_corners(const um_label_field *L, const float p[3], int32_t v[8], float f[3])
{
    um_label_corners_at(L, um_label_at(L, p, f), v);
}

/* Whether some corner of the cell at has a visible value (L->touch's bit,
 * label_cells.h; without the bits: yes). */
static inline int um_label_touches(const um_label_field *L, int64_t at)
{
    return !L->touch || (L->touch[at >> 5] >> (at & 31) & 1u);
}

/* The trilinear weights of the eight corners for fractions f. */
static inline void um_label_weights(const float f[3], float w[8])
{
    const float gx = 1.f - f[0], gy = 1.f - f[1], gz = 1.f - f[2];
    const float a00 = gy * gz, a10 = f[1] * gz, a01 = gy * f[2], a11 = f[1] * f[2];
    w[0] = gx * a00; w[1] = f[0] * a00; w[2] = gx * a10; w[3] = f[0] * a10;
    w[4] = gx * a01; w[5] = f[0] * a01; w[6] = gx * a11; w[7] = f[0] * a11;
}

/* The corners' values and trilinear weights at index point p (inside). */
static inline void um_label_cell(const um_label_field *L, const float p[3], int32_t v[8], float w[8])
{
    float f[3];
    um_label_corners(L, p, v, f);
    um_label_weights(f, w);
}

/* The one value of a cell whose eight corners hold it, else -1: there
 * the field is that value's entry (its indicator is 1 all through the
 * cell), read without the weights. */
static inline int32_t um_label_uniform(const int32_t v[8])
{
    const int32_t v0 = v[0];
    const int same = (v[1] == v0) & (v[2] == v0) & (v[3] == v0) & (v[4] == v0) & (v[5] == v0) & (v[6] == v0) &
                     (v[7] == v0);
    return same ? v0 : -1;
}

/* w where the corner's extinction e is positive, else +0, without a
 * branch (the corners' visibility changes at every surface, and the
 * branch mispredicted there): w's bits and a mask. */
static inline float um_label_keep(float w, float e)
{
    uint32_t b;
    memcpy(&b, &w, sizeof b);
    b &= -(uint32_t)(e > 0.f);
    memcpy(&w, &b, sizeof w);
    return w;
}

/* Where the visible labels' surface lies: F, the interpolated weight of
 * the cell's voxels that have extinction (the foreground's indicator),
 * scales the field by um_label_edge(F) / F, a smoothstep from F = 0.4 to
 * 0.6. So an opaque label's surface sits where its voxels and the
 * background's weigh the same, the nearest-label boundary, as marching
 * cubes puts it at 0.5 (the plain interpolation put it where F is small,
 * 0.65 voxel outside, and its surfaces showed the voxels' corners); inside
 * (F = 1) and between two labels the field is the plain interpolation,
 * and a semi-transparent region keeps its amount of matter. */
static inline float um_label_edge(float F)
{
    if (!(F > 0.4f)) return 0.f;
    if (F >= 0.6f) return 1.f;
    const float t = (F - 0.4f) * 5.f;
    return t * t * (3.f - 2.f * t);
}

/* The field at index point p (inside the box): out = the extinction and
 * the extinction-weighted colour (sigma, sigma r, sigma g, sigma b). The
 * voxels' values were checked to lie in 0..nvals-1 (label_cells.c). */
static inline void um_label_sample(const um_label_field *L, const float p[3], float out[4])
{
    int32_t v[8];
    float w[8], f[3], F = 0.f;
    const int64_t at = um_label_at(L, p, f);
    if (!um_label_touches(L, at)) {       /* no corner visible: F = 0 */
        out[0] = out[1] = out[2] = out[3] = 0.f;
        return;
    }
    um_label_corners_at(L, at, v);
    const int32_t one = um_label_uniform(v);
    if (one >= 0) {                       /* a cell of one value: its entry (F = 1 or 0) */
        const float *e = L->tab + 4 * (size_t)one;
        if (e[0] > 0.f) { out[0] = e[0]; out[1] = e[1]; out[2] = e[2]; out[3] = e[3]; }
        else out[0] = out[1] = out[2] = out[3] = 0.f;
        return;
    }
    um_label_weights(f, w);
    out[0] = out[1] = out[2] = out[3] = 0.f;
    /* A clear corner adds +0 (its entries are 0): the same sums, and no
     * branch on the corners' visibility, which mispredicted at every
     * surface. F first: where it is at most 0.4 the field is 0 (the
     * edge's smoothstep), as at two thirds of the samples that come here
     * in the TotalSegmentator example (those just before a surface). */
    float wk[8];
    for (int k = 0; k < 8; k++) {
        wk[k] = um_label_keep(w[k], L->tab[4 * (size_t)v[k]]);
        F += wk[k];
    }
    if (!(F > 0.4f)) return;
    for (int k = 0; k < 8; k++) {
        const float *e = L->tab + 4 * (size_t)v[k];
        out[0] += wk[k] * e[0];
        out[1] += wk[k] * e[1];
        out[2] += wk[k] * e[2];
        out[3] += wk[k] * e[3];
    }
    if (F < 1.f) {
        const float k = F > 0.f ? um_label_edge(F) / F : 0.f;
        for (int c = 0; c < 4; c++) out[c] *= k;
    }
}

/* The plain interpolation of the voxels' extinction, and F. */
static inline float um_label_sigma_plain(const um_label_field *L, const float p[3], float *F)
{
    int32_t v[8];
    float w[8], f[3], s = 0.f;
    const int64_t at = um_label_at(L, p, f);
    *F = 0.f;
    if (!um_label_touches(L, at)) return 0.f;
    um_label_corners_at(L, at, v);
    um_label_weights(f, w);
    for (int k = 0; k < 8; k++) {
        const float e = L->tab[4 * (size_t)v[k]];
        if (e > 0.f) { s += w[k] * e; *F += w[k]; }
    }
    return s;
}

/* Only the extinction, the value um_label_sample gives. */
static inline float um_label_sigma(const um_label_field *L, const float p[3])
{
    int32_t v[8];
    float w[8], f[3], F = 0.f, s = 0.f;
    const int64_t at = um_label_at(L, p, f);
    if (!um_label_touches(L, at)) return 0.f;
    um_label_corners_at(L, at, v);
    const int32_t one = um_label_uniform(v);
    if (one >= 0) {
        const float e = L->tab[4 * (size_t)one];
        return e > 0.f ? e : 0.f;
    }
    um_label_weights(f, w);
    for (int k = 0; k < 8; k++) {         /* (as um_label_sample: no branch per corner) */
        const float e = L->tab[4 * (size_t)v[k]], wk = um_label_keep(w[k], e);
        s += wk * e;
        F += wk;
    }
    return F < 1.f ? (F > 0.f ? s * (um_label_edge(F) / F) : 0.f) : s;
}

/* The labels' shading gradient (um_label_gradient) before its scale, by
 * its definition (of the plain interpolation, whose direction is smooth
 * where the edge's smoothstep is steep): two voxels each way along the axis, each end the mean
 * of four trilinear samples half a voxel off across it, clamped to the
 * box. Two voxels each way and the smoothing across (a [1 2 1] filter, as
 * Sobel's): an opaque label's surface lies where its voxels' interpolated
 * weight is small, and there a one-voxel difference showed every voxel in
 * the normals (tests/test_label_render.c, the sphere: shading roughness
 * 2.6x the smooth field's, 1.3x with these). */
static inline float um_label_gradient_generic_axis(const um_label_field *L, const float p[3], int a)
{
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    float lo = p[a] - 2.f < 0.f ? 0.f : p[a] - 2.f, hi = p[a] + 2.f > L->hi[a] ? L->hi[a] : p[a] + 2.f;
    const float h = hi - lo;
    if (!(h > 0.f)) return 0.f;
    float d = 0.f;
    for (int k = 0; k < 4; k++) {
        float q0[3], q1[3];
        q0[a] = lo;
        q1[a] = hi;
        const float ob = p[b] + ((k & 1) ? 0.5f : -0.5f), oc = p[c] + ((k & 2) ? 0.5f : -0.5f);
        q0[b] = q1[b] = ob < 0.f ? 0.f : ob > L->hi[b] ? L->hi[b] : ob;
        q0[c] = q1[c] = oc < 0.f ? 0.f : oc > L->hi[c] ? L->hi[c] : oc;
        float F;
        d += um_label_sigma_plain(L, q1, &F) - um_label_sigma_plain(L, q0, &F);
    }
    return 0.25f * d / h * L->inv_spacing[a];
}

/* um_label_gradient_generic_axis with the voxels read by type and no
 * branch per corner: the same samples and sums (a clear corner adds +0;
 * without the touch bits, whose clear cells give the same 0). The
 * branches on the corners' visibility mispredicted at every surface: an
 * axis took 257 ns, now 120 (the example's surface points, alone). */
#define UM_LABEL_GRADIENT_GENERIC(T)                                                                         \
    static inline float um_label_plain_##T(const um_label_field *L, const T *data, const float q[3])         \
    {                                                                                                        \
        int32_t v[8];                                                                                        \
        float w[8], f[3], s = 0.f;                                                                           \
        um_label_corners_##T(data + um_label_at(L, q, f), L->d, v);                                          \
        um_label_weights(f, w);                                                                              \
        for (int k = 0; k < 8; k++) {      /* (+0 for a clear corner: the same sum, without branches) */   \
            const float e = L->tab[4 * (size_t)v[k]];                                                        \
            s += um_label_keep(w[k], e) * e;                                                                 \
        }                                                                                                    \
        return s;                                                                                            \
    }                                                                                                        \
    static inline float um_label_gradient_generic_axis_##T(const um_label_field *L, const T *data, const float p[3], int a) \
    {                                                                                                        \
        const int b = (a + 1) % 3, c = (a + 2) % 3;                                                          \
        float lo = p[a] - 2.f < 0.f ? 0.f : p[a] - 2.f, hi = p[a] + 2.f > L->hi[a] ? L->hi[a] : p[a] + 2.f;  \
        const float h = hi - lo;                                                                             \
        if (!(h > 0.f)) return 0.f;                                                                          \
        float d = 0.f;                                                                                       \
        for (int k = 0; k < 4; k++) {                                                                        \
            float q0[3], q1[3];                                                                              \
            q0[a] = lo;                                                                                      \
            q1[a] = hi;                                                                                      \
            const float ob = p[b] + ((k & 1) ? 0.5f : -0.5f), oc = p[c] + ((k & 2) ? 0.5f : -0.5f);          \
            q0[b] = q1[b] = ob < 0.f ? 0.f : ob > L->hi[b] ? L->hi[b] : ob;                                  \
            q0[c] = q1[c] = oc < 0.f ? 0.f : oc > L->hi[c] ? L->hi[c] : oc;                                  \
            d += um_label_plain_##T(L, data, q1) - um_label_plain_##T(L, data, q0);                          \
        }                                                                                                    \
        return 0.25f * d / h * L->inv_spacing[a];                                                            \
    }
UM_LABEL_GRADIENT_GENERIC(uint8_t) UM_LABEL_GRADIENT_GENERIC(int8_t) UM_LABEL_GRADIENT_GENERIC(uint16_t)
UM_LABEL_GRADIENT_GENERIC(int16_t) UM_LABEL_GRADIENT_GENERIC(uint32_t) UM_LABEL_GRADIENT_GENERIC(int32_t)
#undef UM_LABEL_GRADIENT_GENERIC

/* Axis a of the gradient by its definition, the voxels read by type. */
static inline float um_label_gradient_generic_typed(const um_label_field *L, const float p[3], int a)
{
    switch (L->type) {
    case UMBRA_UINT8: return um_label_gradient_generic_axis_uint8_t(L, (const uint8_t *)L->data, p, a);
    case UMBRA_INT8: return um_label_gradient_generic_axis_int8_t(L, (const int8_t *)L->data, p, a);
    case UMBRA_UINT16: return um_label_gradient_generic_axis_uint16_t(L, (const uint16_t *)L->data, p, a);
    case UMBRA_INT16: return um_label_gradient_generic_axis_int16_t(L, (const int16_t *)L->data, p, a);
    case UMBRA_UINT32: return um_label_gradient_generic_axis_uint32_t(L, (const uint32_t *)L->data, p, a);
    default: return um_label_gradient_generic_axis_int32_t(L, (const int32_t *)L->data, p, a);
    }
}

static inline void um_label_gradient_generic(const um_label_field *L, const float p[3], float g[3])
{
    for (int a = 0; a < 3; a++) g[a] = um_label_gradient_generic_axis(L, p, a);
}

/* The same away from the box's faces (2.5 voxels and more inside on
 * every axis: nothing is clamped), as one weighted sum per axis over the
 * 4 x 3 x 3 voxels it reads: the mean of the trilinear weights of the
 * four samples across is separable, (1-f)/2, 1/2, f/2 over three voxels
 * on each cross axis. 108 voxels instead of the 24 samples' 192. Returns
 * 0 elsewhere. */
#define UM_LABEL_GRADIENT_INTERIOR(T)                                                                        \
    static inline float um_label_gradient_axis_##T(const um_label_field *L, const T *data, const float p[3], int a) \
    {                                                                                                        \
        const float *tab = L->tab;                                                                           \
        const int b = (a + 1) % 3, c = (a + 2) % 3;                                                          \
        const float xl = p[a] - 2.f, xh = p[a] + 2.f, yb = p[b] - 0.5f, zc = p[c] - 0.5f;                    \
        const int64_t il = (int64_t)xl, ih = (int64_t)xh, jb = (int64_t)yb, kc = (int64_t)zc;                \
        const float fl = xl - (float)il, fh = xh - (float)ih, fb = yb - (float)jb, fc = zc - (float)kc;      \
        const float wb[3] = {0.5f * (1.f - fb), 0.5f, 0.5f * fb}, wc[3] = {0.5f * (1.f - fc), 0.5f, 0.5f * fc}; \
        const int64_t sa = L->stride[a], sb = L->stride[b], sc = L->stride[c];                               \
        const int64_t base = jb * sb + kc * sc;                                                              \
        float d = 0.f;                                                                                       \
        for (int k = 0; k < 3; k++)                                                                          \
            for (int j = 0; j < 3; j++) {                                                                    \
                const T *row = data + base + j * sb + k * sc;                                                \
                const float hi = (1.f - fh) * tab[4 * (size_t)row[ih * sa]] + fh * tab[4 * (size_t)row[(ih + 1) * sa]]; \
                const float lo = (1.f - fl) * tab[4 * (size_t)row[il * sa]] + fl * tab[4 * (size_t)row[(il + 1) * sa]]; \
                d += wb[j] * wc[k] * (hi - lo);                                                              \
            }                                                                                                \
        return 0.25f * d * L->inv_spacing[a];                                                                \
    }
UM_LABEL_GRADIENT_INTERIOR(uint8_t) UM_LABEL_GRADIENT_INTERIOR(int8_t) UM_LABEL_GRADIENT_INTERIOR(uint16_t)
UM_LABEL_GRADIENT_INTERIOR(int16_t) UM_LABEL_GRADIENT_INTERIOR(uint32_t) UM_LABEL_GRADIENT_INTERIOR(int32_t)
#undef UM_LABEL_GRADIENT_INTERIOR

/* Axis a of the gradient by that sum, where it reads no voxel outside the
 * box and clamps nothing: 2 <= p[a] < n-3 along the axis (voxels
 * floor(p-2) .. floor(p+2)+1) and 0.5 <= p < n-1.5 across it (voxels
 * floor(p-0.5) .. +2); else 0 (a box face is near: the generic form). */
static inline int um_label_gradient_axis(const um_label_field *L, const float p[3], int a, float *g)
{
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    if (!(p[a] >= 2.f && p[a] < L->hi[a] - 2.f && p[b] >= 0.5f && p[b] < L->hi[b] - 0.5f && p[c] >= 0.5f &&
          p[c] < L->hi[c] - 0.5f))
        return 0;
    switch (L->type) {     /* the voxels are read by type */
    case UMBRA_UINT8: *g = um_label_gradient_axis_uint8_t(L, (const uint8_t *)L->data, p, a); break;
    case UMBRA_INT8: *g = um_label_gradient_axis_int8_t(L, (const int8_t *)L->data, p, a); break;
    case UMBRA_UINT16: *g = um_label_gradient_axis_uint16_t(L, (const uint16_t *)L->data, p, a); break;
    case UMBRA_INT16: *g = um_label_gradient_axis_int16_t(L, (const int16_t *)L->data, p, a); break;
    case UMBRA_UINT32: *g = um_label_gradient_axis_uint32_t(L, (const uint32_t *)L->data, p, a); break;
    default: *g = um_label_gradient_axis_int32_t(L, (const int32_t *)L->data, p, a); break;
    }
    return 1;
}

/* The whole gradient by that sum where every axis may (2.5 voxels and
 * more inside every face), else 0. */
static inline int um_label_gradient_interior(const um_label_field *L, const float p[3], float g[3])
{
    for (int a = 0; a < 3; a++)
        if (!(p[a] >= 2.5f && p[a] < L->hi[a] - 2.5f)) return 0;
    for (int a = 0; a < 3; a++) um_label_gradient_axis(L, p, a, &g[a]);
    return 1;
}

/* The labels' gradient at voxel i: um_label_gradient_generic at that
 * point (two voxels each way along an axis, smoothed across by [1 2 1]/4
 * on each cross axis). Where an axis reads inside the box (2 <= i < n-2
 * along it, 1 <= i < n-1 across) as the 2 x 3 x 3 voxels it reads, else
 * by the definition (clamped to the box). */
#define UM_LABEL_GRADIENT_VOXEL(T)                                                                            \
    static inline float um_label_gradient_voxel_##T(const um_label_field *L, const T *data, const int64_t i[3], int a) \
    {                                                                                                          \
        const float *tab = L->tab;                                                                             \
        const int b = (a + 1) % 3, c = (a + 2) % 3;                                                            \
        const int64_t sa = 2 * L->stride[a], sb = L->stride[b], sc = L->stride[c];                             \
        const T *o = data + i[0] + i[1] * L->stride[1] + i[2] * L->stride[2];                                 \
        static const float w[3] = {0.25f, 0.5f, 0.25f};                                                       \
        float d = 0.f;                                                                                         \
        for (int k = 0; k < 3; k++)                                                                            \
            for (int j = 0; j < 3; j++) {                                                                      \
                const T *q = o + (j - 1) * sb + (k - 1) * sc;                                                  \
                d += w[j] * w[k] * (tab[4 * (size_t)q[sa]] - tab[4 * (size_t)q[-sa]]);                       \
            }                                                                                                  \
        return 0.25f * d * L->inv_spacing[a];                                                                  \
    }
UM_LABEL_GRADIENT_VOXEL(uint8_t) UM_LABEL_GRADIENT_VOXEL(int8_t) UM_LABEL_GRADIENT_VOXEL(uint16_t)
UM_LABEL_GRADIENT_VOXEL(int16_t) UM_LABEL_GRADIENT_VOXEL(uint32_t) UM_LABEL_GRADIENT_VOXEL(int32_t)
#undef UM_LABEL_GRADIENT_VOXEL

static inline void um_label_gradient_voxel(const um_label_field *L, const int64_t i[3], float g[3])
{
    for (int a = 0; a < 3; a++) {
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        if (i[a] >= 2 && (float)i[a] <= L->hi[a] - 2.f && i[b] >= 1 && (float)i[b] <= L->hi[b] - 1.f && i[c] >= 1 &&
            (float)i[c] <= L->hi[c] - 1.f) {
            switch (L->type) {     /* the voxels are read by type */
            case UMBRA_UINT8: g[a] = um_label_gradient_voxel_uint8_t(L, (const uint8_t *)L->data, i, a); break;
            case UMBRA_INT8: g[a] = um_label_gradient_voxel_int8_t(L, (const int8_t *)L->data, i, a); break;
            case UMBRA_UINT16: g[a] = um_label_gradient_voxel_uint16_t(L, (const uint16_t *)L->data, i, a); break;
            case UMBRA_INT16: g[a] = um_label_gradient_voxel_int16_t(L, (const int16_t *)L->data, i, a); break;
            case UMBRA_UINT32: g[a] = um_label_gradient_voxel_uint32_t(L, (const uint32_t *)L->data, i, a); break;
            default: g[a] = um_label_gradient_voxel_int32_t(L, (const int32_t *)L->data, i, a); break;
            }
        } else {
            const float q[3] = {(float)i[0], (float)i[1], (float)i[2]};
            g[a] = um_label_gradient_generic_typed(L, q, a);
        }
    }
}

/* The cache's block of voxel i (made here when missing; NULL when out of
 * memory). */
um_label_gblock *um_label_gblock_get(const um_label_field *L, const int64_t i[3]);

/* Voxel i's gradient times w added to g (B: its block, NULL when none
 * could be made; k: its place there), computed the first time it is
 * asked for. The sums stay in registers (an array written by parts and
 * read whole stalled the store forwarding). */
static inline void um_label_gradient_add(const um_label_field *L, um_label_gblock *B, int k, const int64_t i[3],
                                         float w, float *gx, float *gy, float *gz)
{
    float d0, d1, d2;
    if (B && __atomic_load_n(&B->g[k][3], __ATOMIC_ACQUIRE)) {
        const uint32_t u0 = __atomic_load_n(&B->g[k][0], __ATOMIC_RELAXED);
        const uint32_t u1 = __atomic_load_n(&B->g[k][1], __ATOMIC_RELAXED);
        const uint32_t u2 = __atomic_load_n(&B->g[k][2], __ATOMIC_RELAXED);
        memcpy(&d0, &u0, 4); memcpy(&d1, &u1, 4); memcpy(&d2, &u2, 4);
    } else {
        float d[3];
        um_label_gradient_voxel(L, i, d);
        d0 = d[0]; d1 = d[1]; d2 = d[2];
        if (B) {
            uint32_t u0, u1, u2;
            memcpy(&u0, &d0, 4); memcpy(&u1, &d1, 4); memcpy(&u2, &d2, 4);
            __atomic_store_n(&B->g[k][0], u0, __ATOMIC_RELAXED);
            __atomic_store_n(&B->g[k][1], u1, __ATOMIC_RELAXED);
            __atomic_store_n(&B->g[k][2], u2, __ATOMIC_RELAXED);
            __atomic_store_n(&B->g[k][3], 1u, __ATOMIC_RELEASE);
        }
    }
    *gx += w * d0;
    *gy += w * d1;
    *gz += w * d2;
}

static inline um_label_gblock *um_label_gblock_of(const um_label_field *L, const int64_t i[3])
{
    const int64_t b = (i[0] >> 3) + L->nblk[0] * ((i[1] >> 3) + L->nblk[1] * (i[2] >> 3));
    um_label_gblock *B = __atomic_load_n(&L->gblk[b], __ATOMIC_ACQUIRE);
    return B ? B : um_label_gblock_get(L, i);
}

/* The shading gradient of the labels at index point p: the trilinear
 * interpolation of the gradients at the eight voxels of p's cell
 * (um_label_gradient_voxel: central differences two voxels each way,
 * smoothed across; per world unit), divided by the largest extinction
 * among those voxels and times gnorm (the smallest spacing over the
 * shader's gradient scale), so that a sharp edge between a label and the
 * background has about the magnitude of the shader's strong edge whatever
 * the label's opacity; 0 where no voxel of the cell has any. A voxel's
 * gradient is computed once a frame (the cache): about 16 rays of a
 * 512x512 image of the TotalSegmentator example share a voxel, and the
 * interpolated normals are smoother than the estimator taken at p (the
 * sphere of tests/test_label_render.c: shading roughness 1.02x the
 * smooth field's, 1.21x). */
static inline void um_label_gradient(const um_label_field *L, const float p[3], float g[3])
{
    int32_t v[8];
    float f[3], w[8], cmax = 0.f;
    int64_t i[3];
    for (int a = 0; a < 3; a++) {
        int64_t c = (int64_t)p[a];
        if (c > L->imax[a]) c = L->imax[a];
        i[a] = c;
        f[a] = p[a] - (float)c;
    }
    um_label_corners_at(L, i[0] + i[1] * L->stride[1] + i[2] * L->stride[2], v);
    for (int k = 0; k < 8; k++) {
        const float e = L->tab[4 * (size_t)v[k]];
        if (e > cmax) cmax = e;
    }
    if (!(cmax > 0.f)) {
        g[0] = g[1] = g[2] = 0.f;
        return;
    }
    um_label_weights(f, w);
    float gx = 0.f, gy = 0.f, gz = 0.f;
    if ((i[0] & 7) < 7 && (i[1] & 7) < 7 && (i[2] & 7) < 7 && L->d[0] && L->d[1] && L->d[2]) {
        /* The cell's eight voxels in one block (two thirds of the cells). */
        static const int8_t off[8] = {0, 1, 8, 9, 64, 65, 72, 73};
        um_label_gblock *B = um_label_gblock_of(L, i);
        const int k0 = (int)((i[0] & 7) | (i[1] & 7) << 3 | (i[2] & 7) << 6);
        for (int k = 0; k < 8; k++) {
            const int64_t c[3] = {i[0] + (k & 1), i[1] + (k >> 1 & 1), i[2] + (k >> 2)};
            um_label_gradient_add(L, B, k0 + off[k], c, w[k], &gx, &gy, &gz);
        }
    } else {
        const int64_t e[3] = {L->d[0] != 0, L->d[1] != 0, L->d[2] != 0};   /* the far corner per axis */
        for (int k = 0; k < 8; k++) {
            const int64_t c[3] = {i[0] + (k & 1 ? e[0] : 0), i[1] + (k & 2 ? e[1] : 0), i[2] + (k & 4 ? e[2] : 0)};
            um_label_gradient_add(L, um_label_gblock_of(L, c), (int)((c[0] & 7) | (c[1] & 7) << 3 | (c[2] & 7) << 6),
                                  c, w[k], &gx, &gy, &gz);
        }
    }
    const float scale = L->gnorm / cmax;
    g[0] = gx * scale;
    g[1] = gy * scale;
    g[2] = gz * scale;
}

#endif
