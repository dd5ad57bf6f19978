/* avx2.h -- the AVX2 building blocks the vector code shares (included
 * only by files compiled with -mavx2 and without FMA): eight lanes of
 * trilinear samples, gradients, table lookups and empty-cell tests, each
 * the scalar code's arithmetic operation for operation, so that results
 * are bit-identical. */
#ifndef UMBRA_AVX2_H
#define UMBRA_AVX2_H

#include "render.h"
#include "macrocell.h"

#include <immintrin.h>

#if !defined(__AVX2__) || defined(__FMA__)
#error "avx2.h needs -mavx2 and no FMA: its results must round as the scalar code's"
#endif

enum { LANES = 8 };

#define SPLAT(x) _mm256_set1_ps(x)
#define ADD(a, b) _mm256_add_ps(a, b)
#define SUB(a, b) _mm256_sub_ps(a, b)
#define MUL(a, b) _mm256_mul_ps(a, b)
#define LT(a, b) _mm256_cmp_ps(a, b, _CMP_LT_OQ)
#define GT(a, b) _mm256_cmp_ps(a, b, _CMP_GT_OQ)
#define GE(a, b) _mm256_cmp_ps(a, b, _CMP_GE_OQ)
#define SELECT(mask, yes, no) _mm256_blendv_ps(no, yes, mask)
/* g a + f b, as sampler.c's LERP */
#define LERP(g, f, a, b) ADD(MUL(g, a), MUL(f, b))
typedef struct { __m256 x, y, z; } vec3;

/* q < 0 ? 0 : q > hi ? hi : q, as the scalar loop clamps. */
static inline __m256 clamp_to(__m256 q, float hi)
{
    q = SELECT(LT(q, SPLAT(0.f)), SPLAT(0.f), q);
    return SELECT(GT(q, SPLAT(hi)), SPLAT(hi), q);
}

#define ALWAYS_INLINE static inline __attribute__((always_inline))
/* Parts of 32-bit lanes as floats (macros: shift counts must be constants
 * even in unoptimised builds): byte n unsigned / signed, half n likewise. */
#define U8_AT(w, n) _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srli_epi32(w, 8 * (n)), _mm256_set1_epi32(0xff)))
#define I8_AT(w, n) _mm256_cvtepi32_ps(_mm256_srai_epi32(_mm256_slli_epi32(w, 24 - 8 * (n)), 24))
#define U16_AT(w, n) _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srli_epi32(w, 16 * (n)), _mm256_set1_epi32(0xffff)))
#define I16_AT(w, n) _mm256_cvtepi32_ps(_mm256_srai_epi32(_mm256_slli_epi32(w, 16 - 16 * (n)), 16))

/* The voxels x-1, x, x+1, x+2 (v[0..3]) of the row `off` elements from
 * index c, in lanes where `in` is set (others 0); with full = 0 only x
 * and x+1 are needed. One gather reads four bytes, so a row costs one
 * gather for 8-bit voxels, one or two for 16-bit, two or four for float;
 * none reads outside the gradient's interior, where the caller uses them. */
ALWAYS_INLINE void load_row(umbra_type type, const void *data, __m256i c, int32_t off, __m256i in, int full,
                            __m256 v[4])
{
    const __m256i zero = _mm256_setzero_si256();
    const __m256i at = _mm256_add_epi32(c, _mm256_set1_epi32(off));
    const __m256i m1 = _mm256_add_epi32(at, _mm256_set1_epi32(-1)), p1 = _mm256_add_epi32(at, _mm256_set1_epi32(1));
    const int *base = (const int *)data;
    if (type == UMBRA_UINT8 || type == UMBRA_INT8) {
        __m256i w = _mm256_mask_i32gather_epi32(zero, base, m1, in, 1);
        if (type == UMBRA_UINT8) { v[0] = U8_AT(w, 0); v[1] = U8_AT(w, 1); v[2] = U8_AT(w, 2); v[3] = U8_AT(w, 3); }
        else { v[0] = I8_AT(w, 0); v[1] = I8_AT(w, 1); v[2] = I8_AT(w, 2); v[3] = I8_AT(w, 3); }
    } else if (type == UMBRA_UINT16 || type == UMBRA_INT16) {
        if (full) {
            __m256i lo = _mm256_mask_i32gather_epi32(zero, base, m1, in, 2);
            __m256i hi = _mm256_mask_i32gather_epi32(zero, base, p1, in, 2);
            if (type == UMBRA_UINT16) { v[0] = U16_AT(lo, 0); v[1] = U16_AT(lo, 1); v[2] = U16_AT(hi, 0); v[3] = U16_AT(hi, 1); }
            else { v[0] = I16_AT(lo, 0); v[1] = I16_AT(lo, 1); v[2] = I16_AT(hi, 0); v[3] = I16_AT(hi, 1); }
        } else {
            __m256i w = _mm256_mask_i32gather_epi32(zero, base, at, in, 2);
            if (type == UMBRA_UINT16) { v[1] = U16_AT(w, 0); v[2] = U16_AT(w, 1); }
            else { v[1] = I16_AT(w, 0); v[2] = I16_AT(w, 1); }
        }
    } else {                                                   /* float32 */
        const __m256 zf = _mm256_setzero_ps(), inf = _mm256_castsi256_ps(in);
        const float *f = (const float *)data;
        v[1] = _mm256_mask_i32gather_ps(zf, f, at, inf, 4);
        v[2] = _mm256_mask_i32gather_ps(zf, f, p1, inf, 4);
        if (full) {
            v[0] = _mm256_mask_i32gather_ps(zf, f, m1, inf, 4);
            v[3] = _mm256_mask_i32gather_ps(zf, f, _mm256_add_epi32(at, _mm256_set1_epi32(2)), inf, 4);
        }
    }
}

/* One axis of the interior gradient as sampler.c's AXIS_DIFF: at each of
 * the four corners (m1, z0, p1, p2 hold the voxels at -1, 0, +1, +2 along
 * the axis), lerp(+1, +2) - lerp(-1, 0), then bilinear over (fb, fe). */
static inline __m256 axis_diff(__m256 fa, __m256 fb, __m256 fe, const __m256 m1[4], const __m256 z0[4],
                               const __m256 p1[4], const __m256 p2[4])
{
    __m256 ga = SUB(SPLAT(1.f), fa), d[4];
    for (int c = 0; c < 4; c++) d[c] = SUB(LERP(ga, fa, p1[c], p2[c]), LERP(ga, fa, m1[c], z0[c]));
    __m256 gb = SUB(SPLAT(1.f), fb);
    __m256 e0 = ADD(MUL(gb, d[0]), MUL(fb, d[1])), e1 = ADD(MUL(gb, d[2]), MUL(fb, d[3]));
    return ADD(MUL(SUB(SPLAT(1.f), fe), e0), MUL(fe, e1));
}

/* What the gradient stage needs of the value stage: the cell, the
 * fractions and the four rows of the cell's corners. */
typedef struct {
    __m256i c, in;
    __m256 fx, fy, fz;
    __m256 r00[4], r10[4], r01[4], r11[4];   /* rows (y, z) = 00, 10, 01, 11 of the cell */
} cell8;

/* Trilinear value at the lanes' points, for lanes inside the gradient's
 * interior (the caller fills in the others). With full the rows are read
 * whole (x-1 .. x+2), for the gradient stage. */
ALWAYS_INLINE __m256 value_typed(umbra_type type, const umbra_sampler *s, vec3 p, __m256 inside, int full, cell8 *q)
{
    const int32_t sy = (int32_t)s->stride[1], sz = (int32_t)s->stride[2];
    q->in = _mm256_castps_si256(inside);
    __m256i i = _mm256_cvttps_epi32(p.x), j = _mm256_cvttps_epi32(p.y), k = _mm256_cvttps_epi32(p.z);
    q->fx = SUB(p.x, _mm256_cvtepi32_ps(i));
    q->fy = SUB(p.y, _mm256_cvtepi32_ps(j));
    q->fz = SUB(p.z, _mm256_cvtepi32_ps(k));
    q->c = _mm256_add_epi32(i, _mm256_add_epi32(_mm256_mullo_epi32(j, _mm256_set1_epi32(sy)),
                                                _mm256_mullo_epi32(k, _mm256_set1_epi32(sz))));
    load_row(type, s->data, q->c, 0, q->in, full, q->r00);
    load_row(type, s->data, q->c, sy, q->in, full, q->r10);
    load_row(type, s->data, q->c, sz, q->in, full, q->r01);
    load_row(type, s->data, q->c, sy + sz, q->in, full, q->r11);
    /* sampler.c's SAMPLER: lerp in x, then y, then z */
    const __m256 fx = q->fx, fy = q->fy, fz = q->fz;
    __m256 gx = SUB(SPLAT(1.f), fx), gy = SUB(SPLAT(1.f), fy);
    __m256 c00 = LERP(gx, fx, q->r00[1], q->r00[2]);
    __m256 c10 = LERP(gx, fx, q->r10[1], q->r10[2]);
    __m256 c01 = LERP(gx, fx, q->r01[1], q->r01[2]);
    __m256 c11 = LERP(gx, fx, q->r11[1], q->r11[2]);
    __m256 c0 = ADD(MUL(gy, c00), MUL(fy, c10)), c1 = ADD(MUL(gy, c01), MUL(fy, c11));
    return ADD(MUL(SUB(SPLAT(1.f), fz), c0), MUL(fz, c1));
}

/* The gradient as sampler.c's GRADIENT, from the value stage's (full)
 * rows and eight more: the 32 voxels lie on twelve rows along x. */
ALWAYS_INLINE vec3 gradient_typed(umbra_type type, const umbra_sampler *s, const cell8 *q)
{
    const int32_t sy = (int32_t)s->stride[1], sz = (int32_t)s->stride[2];
    const __m256i c = q->c, in = q->in;
    /* rows -1 and +2 in y (m0, 20, m1, 21) and in z (0m, 02, 1m, 12) */
    __m256 rm0[4], r20[4], rm1[4], r21[4], r0m[4], r02[4], r1m[4], r12[4];
    load_row(type, s->data, c, -sy, in, 0, rm0);
    load_row(type, s->data, c, 2 * sy, in, 0, r20);
    load_row(type, s->data, c, sz - sy, in, 0, rm1);
    load_row(type, s->data, c, sz + 2 * sy, in, 0, r21);
    load_row(type, s->data, c, -sz, in, 0, r0m);
    load_row(type, s->data, c, 2 * sz, in, 0, r02);
    load_row(type, s->data, c, sy - sz, in, 0, r1m);
    load_row(type, s->data, c, sy + 2 * sz, in, 0, r12);
    const __m256 *r00 = q->r00, *r10 = q->r10, *r01 = q->r01, *r11 = q->r11;
    /* x: corners (y,z) = 00, 10, 01, 11 */
    const __m256 xm[4] = {r00[0], r10[0], r01[0], r11[0]}, x0[4] = {r00[1], r10[1], r01[1], r11[1]};
    const __m256 x1[4] = {r00[2], r10[2], r01[2], r11[2]}, x2[4] = {r00[3], r10[3], r01[3], r11[3]};
    /* y: corners (x,z) = 00, 10, 01, 11 */
    const __m256 ym[4] = {rm0[1], rm0[2], rm1[1], rm1[2]}, y0[4] = {r00[1], r00[2], r01[1], r01[2]};
    const __m256 y1[4] = {r10[1], r10[2], r11[1], r11[2]}, y2[4] = {r20[1], r20[2], r21[1], r21[2]};
    /* z: corners (x,y) = 00, 10, 01, 11 */
    const __m256 zm[4] = {r0m[1], r0m[2], r1m[1], r1m[2]}, z0[4] = {r00[1], r00[2], r10[1], r10[2]};
    const __m256 z1[4] = {r01[1], r01[2], r11[1], r11[2]}, z2[4] = {r02[1], r02[2], r12[1], r12[2]};
    const __m256 fx = q->fx, fy = q->fy, fz = q->fz;
    return (vec3){MUL(MUL(axis_diff(fx, fy, fz, xm, x0, x1, x2), SPLAT(0.5f)), SPLAT(s->inv_spacing[0])),
                  MUL(MUL(axis_diff(fy, fx, fz, ym, y0, y1, y2), SPLAT(0.5f)), SPLAT(s->inv_spacing[1])),
                  MUL(MUL(axis_diff(fz, fx, fy, zm, z0, z1, z2), SPLAT(0.5f)), SPLAT(s->inv_spacing[2]))};
}

/* Lanes whose points lie inside the gradient's interior (1 <= p < n-2 on
 * every axis), where the vector stages read; the scalar sampler does the
 * rest. */
static inline __m256 interior(const umbra_sampler *s, vec3 p)
{
    const __m256 one = SPLAT(1.f);
    __m256 in = _mm256_and_ps(_mm256_and_ps(GE(p.x, one), GE(p.y, one)), GE(p.z, one));
    return _mm256_and_ps(in, _mm256_and_ps(_mm256_and_ps(LT(p.x, SPLAT(s->hi[0] - 1.f)), LT(p.y, SPLAT(s->hi[1] - 1.f))),
                                           LT(p.z, SPLAT(s->hi[2] - 1.f))));
}

/* The two stages for each type they read, the type a constant in each. */
typedef struct {
    __m256 (*value)(const umbra_sampler *, vec3, __m256, int, cell8 *);
    vec3 (*gradient)(const umbra_sampler *, const cell8 *);
} sampler8;
#define SAMPLER8(NAME, TYPE)                                                                          \
    static __m256 NAME##_value(const umbra_sampler *s, vec3 p, __m256 inside, int full, cell8 *q)     \
    {                                                                                                 \
        return value_typed(TYPE, s, p, inside, full, q);                                              \
    }                                                                                                 \
    static vec3 NAME##_gradient(const umbra_sampler *s, const cell8 *q) { return gradient_typed(TYPE, s, q); }
SAMPLER8(u8, UMBRA_UINT8)
SAMPLER8(i8, UMBRA_INT8)
SAMPLER8(u16, UMBRA_UINT16)
SAMPLER8(i16, UMBRA_INT16)
SAMPLER8(f32, UMBRA_FLOAT32)

static const sampler8 *sampler_for(umbra_type type)
{
    static const sampler8 fns[] = {{u8_value, u8_gradient}, {i8_value, i8_gradient}, {u16_value, u16_gradient},
                                   {i16_value, i16_gradient}, {f32_value, f32_gradient}};
    switch (type) {
    case UMBRA_UINT8: return &fns[0];
    case UMBRA_INT8: return &fns[1];
    case UMBRA_UINT16: return &fns[2];
    case UMBRA_INT16: return &fns[3];
    case UMBRA_FLOAT32: return &fns[4];
    default: return NULL;
    }
}

/* Where eight values fall in the table, as umbra_lut_pos. */
typedef struct { __m256i i; __m256 f, g; } lut_pos;

static inline lut_pos lut_pos8(const umbra_lut *lut, __m256 s)
{
    __m256 u = MUL(SUB(s, SPLAT(lut->lo)), SPLAT(lut->scale));
    u = _mm256_and_ps(u, GT(u, SPLAT(0.f)));              /* !(u > 0) -> 0, NaN too */
    const float top = (float)(lut->n - 1);
    u = SELECT(GT(u, SPLAT(top)), SPLAT(top), u);
    lut_pos q;
    q.i = _mm256_min_epi32(_mm256_cvttps_epi32(u), _mm256_set1_epi32(lut->n - 2));
    q.f = SUB(u, _mm256_cvtepi32_ps(q.i));
    q.g = SUB(SPLAT(1.f), q.f);
    return q;
}

/* The extinction first: most samples of a sparse volume have none, and
 * then need nothing else. */
static inline __m256 classify_sigma(const umbra_lut *lut, const lut_pos *q)
{
    __m256 s0 = _mm256_i32gather_ps(lut->sigma, q->i, 4);
    __m256 s1 = _mm256_i32gather_ps(lut->sigma, _mm256_add_epi32(q->i, _mm256_set1_epi32(1)), 4);
    return ADD(MUL(s0, q->g), MUL(s1, q->f));
}

/* The macrocell coordinate along axis a of index coordinates x >= 0, as
 * umbra_macrocell_index chooses it. */
static inline __m256i cells_of(const umbra_macrocells *mc, __m256 x, int a)
{
    return _mm256_srli_epi32(_mm256_min_epi32(_mm256_cvttps_epi32(x), _mm256_set1_epi32((int32_t)mc->imax[a])),
                             UMBRA_CELL_SHIFT);
}

/* Bit j set where lane j's point lies in an empty cell, the cell chosen
 * as umbra_macrocell_index chooses it; only lanes in `live` are looked at
 * (their points inside the volume), the others read as empty. */
static inline int empty_cells(const umbra_macrocells *mc, vec3 p, __m256i live)
{
    const __m256i c[3] = {cells_of(mc, p.x, 0), cells_of(mc, p.y, 1), cells_of(mc, p.z, 2)};
    __m256i idx = _mm256_add_epi32(c[0], _mm256_mullo_epi32(_mm256_set1_epi32((int32_t)mc->n[0]),
                  _mm256_add_epi32(c[1], _mm256_mullo_epi32(_mm256_set1_epi32((int32_t)mc->n[1]), c[2]))));
    __m256i e = _mm256_mask_i32gather_epi32(_mm256_set1_epi32(1), (const int *)(const void *)mc->empty, idx, live, 1);
    __m256i none = _mm256_cmpeq_epi32(_mm256_and_si256(e, _mm256_set1_epi32(0xff)), _mm256_setzero_si256());
    return ~_mm256_movemask_ps(_mm256_castsi256_ps(none)) & 0xff;
}

#endif
