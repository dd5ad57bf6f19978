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
    /* When every visible value has the same extinction (one label
     * opacity, the usual case) and the values are below 512: that
     * extinction, and a bit per value whether it is visible (the vector
     * kernels' light passes then read no table). Else one_sigma is 0. */
    float one_sigma;
    uint32_t vis[16];
    int64_t nblk[3];              /* the gradient cache's blocks per axis (UM_LABEL_GBLK voxels a side) */
    struct um_label_gblock **gblk; /* per block, filled as shading asks (um_label_gradient) */
} um_label_field;

/* The shading gradient at the voxels (um_label_gradient_voxel), cached per
 * frame in blocks of 4^3 voxels made when a sample first needs one of
 * theirs: per voxel its three components' bits and a fourth word, 1 once
 * they are there. Threads that race on a voxel compute the same values.
 * 4^3 rather than 8^3: a surface touches a few voxels of each block, and
 * zeroing 8 KiB blocks for them cost more than the extra block lookups. */
enum { UM_LABEL_GBLK_LOG = 2, UM_LABEL_GBLK = 1 << UM_LABEL_GBLK_LOG, UM_LABEL_GBLK_MASK = UM_LABEL_GBLK - 1 };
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

/* The first corner i of the cell of index point p (inside), the
 * fractions f within it, and that corner's offset (returned). */
static inline int64_t um_label_corner(const um_label_field *L, const float p[3], int64_t i[3], float f[3])
{
    for (int a = 0; a < 3; a++) {
        int64_t c = (int64_t)p[a];
        if (c > L->imax[a]) c = L->imax[a];
        i[a] = c;
        f[a] = p[a] - (float)c;
    }
    return i[0] + i[1] * L->stride[1] + i[2] * L->stride[2];
}

/* The offset of the first corner of the cell of index point p (inside)
 * and the fractions f within it. */
static inline int64_t um_label_at(const um_label_field *L, const float p[3], float f[3])
{
    int64_t i[3];
    return um_label_corner(L, p, i, f);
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
    /* The sums in locals: summed into out[], every corner's add waited for
     * the last one's store (a fifth of the label lanes' time). */
    float s0 = 0.f, s1 = 0.f, s2 = 0.f, s3 = 0.f;
    for (int k = 0; k < 8; k++) {
        const float *e = L->tab + 4 * (size_t)v[k];
        s0 += wk[k] * e[0];
        s1 += wk[k] * e[1];
        s2 += wk[k] * e[2];
        s3 += wk[k] * e[3];
    }
    if (F < 1.f) {
        const float k = F > 0.f ? um_label_edge(F) / F : 0.f;
        s0 *= k; s1 *= k; s2 *= k; s3 *= k;
    }
    out[0] = s0; out[1] = s1; out[2] = s2; out[3] = s3;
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

static inline void um_label_gradient_generic(const um_label_field *L, const float p[3], float g[3])
{
    for (int a = 0; a < 3; a++) g[a] = um_label_gradient_generic_axis(L, p, a);
}

/* The labels' gradient at voxel i: um_label_gradient_generic at that
 * point, as the 2 x 3 x 3 voxels each axis reads there: the ends two
 * voxels each way along the axis, smoothed [1 2 1]/4 on both cross axes
 * (the four samples half a voxel off across). Clamping the definition's
 * points to the box is there clamping these voxels' indices (at a face
 * the point half a voxel out is the face's voxel), and the ends' distance
 * shrinks with them. */
#define UM_LABEL_GRADIENT_VOXEL(T)                                                                           \
    static inline void um_label_gradient_voxel_##T(const um_label_field *L, const T *data, const int64_t i[3], float g[3]) \
    {                                                                                                         \
        const float *tab = L->tab;                                                                            \
        static const float w[3] = {0.25f, 0.5f, 0.25f};                                                      \
        int64_t x[3][3], lo[3], hi[3];     /* per axis: the voxels across (i-1, i, i+1) and the ends */       \
        for (int a = 0; a < 3; a++) {                                                                         \
            const int64_t n1 = (int64_t)L->hi[a];                                                             \
            x[a][0] = (i[a] > 0 ? i[a] - 1 : 0) * L->stride[a];                                               \
            x[a][1] = i[a] * L->stride[a];                                                                    \
            x[a][2] = (i[a] < n1 ? i[a] + 1 : n1) * L->stride[a];                                             \
            lo[a] = i[a] > 2 ? i[a] - 2 : 0;                                                                  \
            hi[a] = i[a] + 2 < n1 ? i[a] + 2 : n1;                                                            \
        }                                                                                                     \
        for (int a = 0; a < 3; a++) {                                                                         \
            const int b = (a + 1) % 3, c = (a + 2) % 3;                                                       \
            const int64_t h = hi[a] - lo[a];                                                                  \
            if (h <= 0) { g[a] = 0.f; continue; }                                                             \
            const T *pl = data + lo[a] * L->stride[a], *ph = data + hi[a] * L->stride[a];                     \
            float d = 0.f;                                                                                    \
            for (int k = 0; k < 3; k++)                                                                       \
                for (int j = 0; j < 3; j++) {                                                                 \
                    const int64_t o = x[b][j] + x[c][k];                                                      \
                    d += w[j] * w[k] * (tab[4 * (size_t)ph[o]] - tab[4 * (size_t)pl[o]]);                   \
                }                                                                                             \
            g[a] = d / (float)h * L->inv_spacing[a];                                                          \
        }                                                                                                     \
    }
UM_LABEL_GRADIENT_VOXEL(uint8_t) UM_LABEL_GRADIENT_VOXEL(int8_t) UM_LABEL_GRADIENT_VOXEL(uint16_t)
UM_LABEL_GRADIENT_VOXEL(int16_t) UM_LABEL_GRADIENT_VOXEL(uint32_t) UM_LABEL_GRADIENT_VOXEL(int32_t)
#undef UM_LABEL_GRADIENT_VOXEL

__attribute__((noinline)) static void um_label_gradient_voxel(const um_label_field *L, const int64_t i[3], float g[3])
{
    switch (L->type) {     /* the voxels are read by type */
    case UMBRA_UINT8: um_label_gradient_voxel_uint8_t(L, (const uint8_t *)L->data, i, g); break;
    case UMBRA_INT8: um_label_gradient_voxel_int8_t(L, (const int8_t *)L->data, i, g); break;
    case UMBRA_UINT16: um_label_gradient_voxel_uint16_t(L, (const uint16_t *)L->data, i, g); break;
    case UMBRA_INT16: um_label_gradient_voxel_int16_t(L, (const int16_t *)L->data, i, g); break;
    case UMBRA_UINT32: um_label_gradient_voxel_uint32_t(L, (const uint32_t *)L->data, i, g); break;
    default: um_label_gradient_voxel_int32_t(L, (const int32_t *)L->data, i, g); break;
    }
}

/* The cache's block of voxel i (made here when missing; NULL when out of
 * memory). */
um_label_gblock *um_label_gblock_get(const um_label_field *L, const int64_t i[3]);

/* Voxel i's gradient times w added to g (B: its block, NULL when none
 * could be made; k: its place there), computed the first time it is
 * asked for. The sums stay in registers (an array written by parts and
 * read whole stalled the store forwarding). */
__attribute__((always_inline)) static inline void um_label_gradient_add(const um_label_field *L, um_label_gblock *B, int k, const int64_t i[3],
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

/* The index of voxel i's block in L->gblk. */
static inline int64_t um_label_gblock_index(const um_label_field *L, const int64_t i[3])
{
    return (i[0] >> UM_LABEL_GBLK_LOG) +
           L->nblk[0] * ((i[1] >> UM_LABEL_GBLK_LOG) + L->nblk[1] * (i[2] >> UM_LABEL_GBLK_LOG));
}

/* Voxel i's place in its block. */
static inline int um_label_gblock_place(const int64_t i[3])
{
    return (int)((i[0] & UM_LABEL_GBLK_MASK) | (i[1] & UM_LABEL_GBLK_MASK) << UM_LABEL_GBLK_LOG |
                 (i[2] & UM_LABEL_GBLK_MASK) << 2 * UM_LABEL_GBLK_LOG);
}

static inline um_label_gblock *um_label_gblock_of(const um_label_field *L, const int64_t i[3])
{
    um_label_gblock *B = __atomic_load_n(&L->gblk[um_label_gblock_index(L, i)], __ATOMIC_ACQUIRE);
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
 * gradient is computed once a frame (the cache): in a 512x512 image of
 * the TotalSegmentator example 66k shaded samples read 18.6k voxels'
 * gradients, each about 28 times, and the interpolated normals are
 * smoother than the estimator taken at p (the sphere of
 * tests/test_label_render.c: shading roughness 1.02x the smooth field's,
 * 1.21x taken at p). */
static inline void um_label_gradient(const um_label_field *L, const float p[3], float g[3])
{
    int32_t v[8];
    float f[3], w[8], cmax = 0.f;
    int64_t i[3];
    um_label_corners_at(L, um_label_corner(L, p, i, f), v);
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
    if ((i[0] & UM_LABEL_GBLK_MASK) < UM_LABEL_GBLK_MASK && (i[1] & UM_LABEL_GBLK_MASK) < UM_LABEL_GBLK_MASK &&
        (i[2] & UM_LABEL_GBLK_MASK) < UM_LABEL_GBLK_MASK && L->d[0] && L->d[1] && L->d[2]) {
        /* The cell's eight voxels in one block (two thirds of the cells). */
        enum { GB = UM_LABEL_GBLK, GB2 = UM_LABEL_GBLK * UM_LABEL_GBLK };
        static const int16_t off[8] = {0, 1, GB, GB + 1, GB2, GB2 + 1, GB2 + GB, GB2 + GB + 1};
        um_label_gblock *B = um_label_gblock_of(L, i);
        const int k0 = um_label_gblock_place(i);
        for (int k = 0; k < 8; k++) {
            const int64_t c[3] = {i[0] + (k & 1), i[1] + (k >> 1 & 1), i[2] + (k >> 2)};
            um_label_gradient_add(L, B, k0 + off[k], c, w[k], &gx, &gy, &gz);
        }
    } else {
        const int64_t e[3] = {L->d[0] != 0, L->d[1] != 0, L->d[2] != 0};   /* the far corner per axis */
        for (int k = 0; k < 8; k++) {
            const int64_t c[3] = {i[0] + (k & 1 ? e[0] : 0), i[1] + (k & 2 ? e[1] : 0), i[2] + (k & 4 ? e[2] : 0)};
            um_label_gradient_add(L, um_label_gblock_of(L, c), um_label_gblock_place(c),
                                  c, w[k], &gx, &gy, &gz);
        }
    }
    const float scale = L->gnorm / cmax;
    g[0] = gx * scale;
    g[1] = gy * scale;
    g[2] = gz * scale;
}

#endif
