/* sample.h -- vector trilinear sampling and gradients, the twin of
 * render/core/sampler.c.
 *
 * The vector kernels are written once in vocab.h's words and compiled once
 * per width (render/kernels_avx2.c, kernels_avx512.c define SIMD_WIDTH).
 * Each does the scalar code's arithmetic operation for operation (the same
 * products and sums in the same order, no FMA), and hands to the scalar
 * functions whatever the scalar code branches on (samples near a face, a
 * shininess that is not whole, shadow rays), so images and sample counts
 * are bit-identical to the scalar code's (test_render compares them).
 *
 * The voxels: the 8 of a sample and the 32 of its gradient lie on twelve
 * rows along x, and a 32-bit gather reads four bytes of each, the voxels
 * x-1 .. x+2 of an 8-bit row at once, two of a 16-bit one. */
#ifndef UMBRA_SIMD_SAMPLE_H
#define UMBRA_SIMD_SAMPLE_H

#include "render/simd/vocab.h"
#include "render/core/sampler.h"
#include <math.h>

#define ALWAYS_INLINE static inline __attribute__((always_inline))

typedef struct { VF x, y, z; } vec3;

/* The bits of all W lanes. */
#define ALL_LANES ((1 << W) - 1)

/* Lanes whose value stage reads inside the volume: its rows run from
 * x-1 to x+2, y to y+1 and z to z+1, so 1 <= x < n-2 and 0 <= y, z < n-1
 * (there the vector cells are the scalar sampler's, which clamps a cell
 * only at n-1). Samples within a voxel of a face in y or z, common where
 * a CT's noise reaches the faces, then need the scalar code only for
 * their gradient, and only where they are visible. */
static inline VM value_readable(const um_sampler *s, vec3 p)
{
    VM in = M_AND(M_AND(GE(p.x, SPLAT(1.f)), GE(p.y, FZERO())), GE(p.z, FZERO()));
    return M_AND(in, M_AND(M_AND(LT(p.x, SPLAT(s->hi[0] - 1.f)), LT(p.y, SPLAT(s->hi[1]))), LT(p.z, SPLAT(s->hi[2]))));
}

/* value with the lanes in border (readable by no gather: near a face)
 * taken by the scalar sampler instead, at the same points. */
static inline VF value_border_lanes(const um_sampler *s, VF value, vec3 q, int border)
{
    if (!border) return value;
    float v[W], qx[W], qy[W], qz[W];
    STOREU(v, value);
    STOREU(qx, q.x); STOREU(qy, q.y); STOREU(qz, q.z);
    for (int j = 0; j < W; j++)
        if (border >> j & 1) v[j] = s->sample(s, qx[j], qy[j], qz[j]);
    return LOADU(v);
}

/* q < 0 ? 0 : q > hi ? hi : q, as the scalar loop clamps. */
static inline VF clamp_to(VF q, float hi)
{
    q = SELECT(LT(q, FZERO()), FZERO(), q);
    return SELECT(GT(q, SPLAT(hi)), SPLAT(hi), q);
}

/* Lanes whose points lie inside the gradient's interior (1 <= p < n-2 on
 * every axis), where the vector gradient reads; the scalar one does the
 * rest. */
static inline VM interior(const um_sampler *s, vec3 p)
{
    const VF one = SPLAT(1.f);
    VM in = M_AND(M_AND(GE(p.x, one), GE(p.y, one)), GE(p.z, one));
    return M_AND(in, M_AND(M_AND(LT(p.x, SPLAT(s->hi[0] - 1.f)), LT(p.y, SPLAT(s->hi[1] - 1.f))),
                           LT(p.z, SPLAT(s->hi[2] - 1.f))));
}

/* ---- voxels ---- */

/* Parts of 32-bit lanes as floats (macros: shift counts must be constants
 * even in unoptimised builds): byte n unsigned / signed, half n likewise. */
#define U8_AT(w, n) CVT(IAND(ISRL(w, 8 * (n)), ISPLAT(0xff)))
#define I8_AT(w, n) CVT(ISRA(ISLL(w, 24 - 8 * (n)), 24))
#define U16_AT(w, n) CVT(IAND(ISRL(w, 16 * (n)), ISPLAT(0xffff)))
#define I16_AT(w, n) CVT(ISRA(ISLL(w, 16 - 16 * (n)), 16))

/* The voxels x-1, x, x+1, x+2 (v[0..3]) of the row `off` elements from
 * index c, in lanes where `in` is set (others 0); with full = 0 only x
 * and x+1 are needed. A row costs one 32-bit gather for 8-bit voxels,
 * one 32- or 64-bit gather for 16-bit, one or two 64-bit gathers for
 * float; none reads outside the gradient's interior, where the callers
 * use them. */
ALWAYS_INLINE void load_row(umbra_type type, const void *data, VI c, int32_t off, VM in, int full, VF v[4])
{
    const VI at = IADD(c, ISPLAT(off)), m1 = IADD(at, ISPLAT(-1)), p1 = IADD(at, ISPLAT(1));
    if (type == UMBRA_UINT8 || type == UMBRA_INT8) {
        VI w = GATHER_I(data, m1, in, 1);
        if (type == UMBRA_UINT8) { v[0] = U8_AT(w, 0); v[1] = U8_AT(w, 1); v[2] = U8_AT(w, 2); v[3] = U8_AT(w, 3); }
        else { v[0] = I8_AT(w, 0); v[1] = I8_AT(w, 1); v[2] = I8_AT(w, 2); v[3] = I8_AT(w, 3); }
    } else if (type == UMBRA_UINT16 || type == UMBRA_INT16) {
        if (full) {
            VI lo, hi;                                         /* x-1, x and x+1, x+2 */
            GATHER_PAIRS_I(data, m1, in, 2, &lo, &hi);
            if (type == UMBRA_UINT16) { v[0] = U16_AT(lo, 0); v[1] = U16_AT(lo, 1); v[2] = U16_AT(hi, 0); v[3] = U16_AT(hi, 1); }
            else { v[0] = I16_AT(lo, 0); v[1] = I16_AT(lo, 1); v[2] = I16_AT(hi, 0); v[3] = I16_AT(hi, 1); }
        } else {
            VI w = GATHER_I(data, at, in, 2);
            if (type == UMBRA_UINT16) { v[1] = U16_AT(w, 0); v[2] = U16_AT(w, 1); }
            else { v[1] = I16_AT(w, 0); v[2] = I16_AT(w, 1); }
        }
    } else {                                                   /* float32 */
        const float *f = (const float *)data;
        if (full) {
            gather_pairs(f, m1, in, &v[0], &v[1]);
            gather_pairs(f, p1, in, &v[2], &v[3]);
        } else {
            gather_pairs(f, at, in, &v[1], &v[2]);
        }
    }
}

/* load_row's x and x+1 (v[1], v[2]) where the W lanes' cells are W
 * neighbours along x (c, c+1, ...; cell c0 in lane 0) and all inside:
 * the row's voxels then lie side by side, and two loads read what a
 * gather does (the light grid's sweep, whose rows of nodes run along x).
 * The same voxels and conversions as load_row's, so the same floats. */
ALWAYS_INLINE void load_row_run(umbra_type type, const void *data, int32_t at, VF v[4])
{
#if SIMD_WIDTH == 8
    v[0] = v[3] = FZERO();
    for (int k = 1; k <= 2; k++) {            /* voxels at + j (v[1]) and at + j + 1 (v[2]) */
        const int32_t i = at + k - 1;
        if (type == UMBRA_UINT8 || type == UMBRA_INT8) {
            const __m128i x = _mm_loadl_epi64((const __m128i *)(const void *)((const uint8_t *)data + i));
            v[k] = CVT(type == UMBRA_UINT8 ? _mm256_cvtepu8_epi32(x) : _mm256_cvtepi8_epi32(x));
        } else if (type == UMBRA_UINT16 || type == UMBRA_INT16) {
            const __m128i x = _mm_loadu_si128((const __m128i *)(const void *)((const uint16_t *)data + i));
            v[k] = CVT(type == UMBRA_UINT16 ? _mm256_cvtepu16_epi32(x) : _mm256_cvtepi16_epi32(x));
        } else {                                                                    /* float32 */
            v[k] = LOADU((const float *)data + i);
        }
    }
#else
    (void)type; (void)data; (void)at; (void)v;
#endif
}

/* One axis of the interior gradient as sampler.c's AXIS_DIFF: at each of
 * the four corners (m1, z0, p1, p2 hold the voxels at -1, 0, +1, +2 along
 * the axis), lerp(+1, +2) - lerp(-1, 0), then bilinear over (fb, fe). */
static inline VF axis_diff(VF fa, VF fb, VF fe, const VF m1[4], const VF z0[4], const VF p1[4], const VF p2[4])
{
    VF ga = SUB(SPLAT(1.f), fa), d[4];
    for (int c = 0; c < 4; c++) d[c] = SUB(LERP(ga, fa, p1[c], p2[c]), LERP(ga, fa, m1[c], z0[c]));
    VF gb = SUB(SPLAT(1.f), fb);
    VF e0 = ADD(MUL(gb, d[0]), MUL(fb, d[1])), e1 = ADD(MUL(gb, d[2]), MUL(fb, d[3]));
    return ADD(MUL(SUB(SPLAT(1.f), fe), e0), MUL(fe, e1));
}

/* What the gradient stage needs of the value stage: the cell, the
 * fractions and the four rows of the cell's corners. */
typedef struct {
    VI c;
    VM in;
    VF fx, fy, fz;
    VF r00[4], r10[4], r01[4], r11[4];   /* rows (y, z) = 00, 10, 01, 11 of the cell */
} cellv;

/* Trilinear value at the lanes' points, for lanes inside the gradient's
 * interior (the caller fills in the others). With full the rows are read
 * whole (x-1 .. x+2), for the gradient stage. With along_x (AVX2, value
 * only) lanes whose cells are neighbours along x read their rows by
 * loads (load_row_run). */
ALWAYS_INLINE VF value_typed(umbra_type type, const um_sampler *s, vec3 p, VM inside, int full, cellv *q,
                             int along_x)
{
    const int32_t sy = (int32_t)s->stride[1], sz = (int32_t)s->stride[2];
    q->in = inside;
    VI i = CVTT(p.x), j = CVTT(p.y), k = CVTT(p.z);
    q->fx = SUB(p.x, CVT(i));
    q->fy = SUB(p.y, CVT(j));
    q->fz = SUB(p.z, CVT(k));
    q->c = IADD(i, IADD(IMUL(j, ISPLAT(sy)), IMUL(k, ISPLAT(sz))));
    int32_t cx;
    if (SIMD_WIDTH == 8 && along_x && !full && M_BITS(inside) == ALL_LANES &&
        M_BITS(IEQ(q->c, IADD(ISPLAT(cx = LANE0_I(q->c)), IOTA()))) == ALL_LANES) {
        load_row_run(type, s->data, cx, q->r00);
        load_row_run(type, s->data, cx + sy, q->r10);
        load_row_run(type, s->data, cx + sz, q->r01);
        load_row_run(type, s->data, cx + sy + sz, q->r11);
    } else {
        load_row(type, s->data, q->c, 0, inside, full, q->r00);
        load_row(type, s->data, q->c, sy, inside, full, q->r10);
        load_row(type, s->data, q->c, sz, inside, full, q->r01);
        load_row(type, s->data, q->c, sy + sz, inside, full, q->r11);
    }
    /* sampler.c's SAMPLER: lerp in x, then y, then z */
    const VF fx = q->fx, fy = q->fy, fz = q->fz;
    VF gx = SUB(SPLAT(1.f), fx), gy = SUB(SPLAT(1.f), fy);
    VF c00 = LERP(gx, fx, q->r00[1], q->r00[2]);
    VF c10 = LERP(gx, fx, q->r10[1], q->r10[2]);
    VF c01 = LERP(gx, fx, q->r01[1], q->r01[2]);
    VF c11 = LERP(gx, fx, q->r11[1], q->r11[2]);
    VF c0 = ADD(MUL(gy, c00), MUL(fy, c10)), c1 = ADD(MUL(gy, c01), MUL(fy, c11));
    return ADD(MUL(SUB(SPLAT(1.f), fz), c0), MUL(fz, c1));
}

/* The gradient as sampler.c's GRADIENT, from the value stage's (full)
 * rows and eight more. */
ALWAYS_INLINE vec3 gradient_typed(umbra_type type, const um_sampler *s, const cellv *q)
{
    const int32_t sy = (int32_t)s->stride[1], sz = (int32_t)s->stride[2];
    const VI c = q->c;
    const VM in = q->in;
    /* rows -1 and +2 in y (m0, 20, m1, 21) and in z (0m, 02, 1m, 12) */
    VF rm0[4], r20[4], rm1[4], r21[4], r0m[4], r02[4], r1m[4], r12[4];
    load_row(type, s->data, c, -sy, in, 0, rm0);
    load_row(type, s->data, c, 2 * sy, in, 0, r20);
    load_row(type, s->data, c, sz - sy, in, 0, rm1);
    load_row(type, s->data, c, sz + 2 * sy, in, 0, r21);
    load_row(type, s->data, c, -sz, in, 0, r0m);
    load_row(type, s->data, c, 2 * sz, in, 0, r02);
    load_row(type, s->data, c, sy - sz, in, 0, r1m);
    load_row(type, s->data, c, sy + 2 * sz, in, 0, r12);
    const VF *r00 = q->r00, *r10 = q->r10, *r01 = q->r01, *r11 = q->r11;
    /* x: corners (y,z) = 00, 10, 01, 11 */
    const VF xm[4] = {r00[0], r10[0], r01[0], r11[0]}, x0[4] = {r00[1], r10[1], r01[1], r11[1]};
    const VF x1[4] = {r00[2], r10[2], r01[2], r11[2]}, x2[4] = {r00[3], r10[3], r01[3], r11[3]};
    /* y: corners (x,z) = 00, 10, 01, 11 */
    const VF ym[4] = {rm0[1], rm0[2], rm1[1], rm1[2]}, y0[4] = {r00[1], r00[2], r01[1], r01[2]};
    const VF y1[4] = {r10[1], r10[2], r11[1], r11[2]}, y2[4] = {r20[1], r20[2], r21[1], r21[2]};
    /* z: corners (x,y) = 00, 10, 01, 11 */
    const VF zm[4] = {r0m[1], r0m[2], r1m[1], r1m[2]}, z0[4] = {r00[1], r00[2], r10[1], r10[2]};
    const VF z1[4] = {r01[1], r01[2], r11[1], r11[2]}, z2[4] = {r02[1], r02[2], r12[1], r12[2]};
    const VF fx = q->fx, fy = q->fy, fz = q->fz;
    return (vec3){MUL(MUL(axis_diff(fx, fy, fz, xm, x0, x1, x2), SPLAT(0.5f)), SPLAT(s->inv_spacing[0])),
                  MUL(MUL(axis_diff(fy, fx, fz, ym, y0, y1, y2), SPLAT(0.5f)), SPLAT(s->inv_spacing[1])),
                  MUL(MUL(axis_diff(fz, fx, fy, zm, z0, z1, z2), SPLAT(0.5f)), SPLAT(s->inv_spacing[2]))};
}

/* The types the kernels read (the scalar code reads the others). */
static inline int reads_type(umbra_type type)
{
    return type == UMBRA_UINT8 || type == UMBRA_INT8 || type == UMBRA_UINT16 || type == UMBRA_INT16 ||
           type == UMBRA_FLOAT32;
}

/* The kernels that sample are written once for any of those types, which
 * they take as their first argument, and compiled once per type: the
 * dispatchers (BY_TYPE) switch on the volume's type and call them with a
 * constant, so the sampler's stages inline and a chunk's voxel rows stay
 * in registers (called through a pointer per chunk, the stages would pass
 * the rows through memory). */
#define RETURN_IT(call) return call
#define DO_IT(call) do { call; return; } while (0)
#define BY_TYPE(type, HOW, kernel, ...)                         \
    switch (type) {                                             \
    case UMBRA_UINT8: HOW(kernel(UMBRA_UINT8, __VA_ARGS__));    \
    case UMBRA_INT8: HOW(kernel(UMBRA_INT8, __VA_ARGS__));      \
    case UMBRA_UINT16: HOW(kernel(UMBRA_UINT16, __VA_ARGS__));  \
    case UMBRA_INT16: HOW(kernel(UMBRA_INT16, __VA_ARGS__));    \
    default: HOW(kernel(UMBRA_FLOAT32, __VA_ARGS__));           \
    }                                          /* (reads_type admits no other) */

#endif
