/* simd_kernels.h -- the vector kernels, written once in simd.h's words and
 * included once per width by simd_avx2.c and simd_avx512.c (which define
 * SIMD_WIDTH and SIMD_TABLE, the umbra_simd they export):
 *
 *   - the ray caster's marching loop, W consecutive samples of a ray;
 *   - the slicer's batches, W samples of one slice;
 *   - rows of the light grid's sweep, W neighbouring nodes;
 *   - the bench's roofline ray.
 *
 * Each does the scalar code's arithmetic operation for operation (the same
 * products and sums in the same order, no FMA), and hands to the scalar
 * functions whatever the scalar code branches on (samples near a face, a
 * shininess that is not whole, shadow rays), so images and sample counts
 * are bit-identical to the scalar code's (test_render compares them).
 *
 * The voxels: the 8 of a sample and the 32 of its gradient lie on twelve
 * rows along x, and a 32-bit gather reads four bytes of each, the voxels
 * x-1 .. x+2 of an 8-bit row at once, two of a 16-bit one. */
#ifndef UMBRA_SIMD_KERNELS_H
#define UMBRA_SIMD_KERNELS_H

#include "render.h"
#include "light_volume.h"
#include "macrocell.h"
#include "simd.h"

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
static inline VM value_readable(const umbra_sampler *s, vec3 p)
{
    VM in = M_AND(M_AND(GE(p.x, SPLAT(1.f)), GE(p.y, FZERO())), GE(p.z, FZERO()));
    return M_AND(in, M_AND(M_AND(LT(p.x, SPLAT(s->hi[0] - 1.f)), LT(p.y, SPLAT(s->hi[1]))), LT(p.z, SPLAT(s->hi[2]))));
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
static inline VM interior(const umbra_sampler *s, vec3 p)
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
ALWAYS_INLINE VF value_typed(umbra_type type, const umbra_sampler *s, vec3 p, VM inside, int full, cellv *q,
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
ALWAYS_INLINE vec3 gradient_typed(umbra_type type, const umbra_sampler *s, const cellv *q)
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
static int reads_type(umbra_type type)
{
    return type == UMBRA_UINT8 || type == UMBRA_INT8 || type == UMBRA_UINT16 || type == UMBRA_INT16 ||
           type == UMBRA_FLOAT32;
}

/* The kernels that sample are written once for any of those types, which
 * they take as their first argument, and compiled once per type: the
 * dispatchers (BY_TYPE) switch on the volume's type and call them with a
 * constant, so the sampler's stages inline and a chunk's voxel rows stay
 * in registers. Called through a pointer per chunk, the stages passed the
 * rows through memory: B1 took ~1.1x as long, B3 (cached) ~1.05x, B2
 * ~1.04x. */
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

/* ---- classification ---- */

/* Where the values fall in the table, as umbra_lut_pos. */
typedef struct { VI i; VF f, g; } lut_pos;

static inline lut_pos lut_pos_of(const umbra_lut *lut, VF s)
{
    VF u = MUL(SUB(s, SPLAT(lut->lo)), SPLAT(lut->scale));
    u = ZERO_UNLESS(GT(u, FZERO()), u);                   /* !(u > 0) -> 0, NaN too */
    const float top = (float)(lut->n - 1);
    u = SELECT(GT(u, SPLAT(top)), SPLAT(top), u);
    lut_pos q;
    q.i = IMIN(CVTT(u), ISPLAT(lut->n - 2));
    q.f = SUB(u, CVT(q.i));
    q.g = SUB(SPLAT(1.f), q.f);
    return q;
}

/* Extinction, as umbra_lut_lookup. */
static inline VF classify_sigma(const umbra_lut *lut, const lut_pos *q)
{
    VF s0, s1;
    gather_pairs(lut->sigma, q->i, M_ALL(), &s0, &s1);
    return ADD(MUL(s0, q->g), MUL(s1, q->f));
}

typedef struct { VF r, g, b, alpha; } classes;

/* Opacity, as umbra_lut_lookup. */
static inline VF classify_alpha(const umbra_lut *lut, const lut_pos *q)
{
    VF a0, a1;
    gather_pairs(lut->alpha, q->i, M_ALL(), &a0, &a1);
    return ADD(MUL(a0, q->g), MUL(a1, q->f));
}

/* Colour, as umbra_lut_lookup. Entries i and i+1 are six floats side by
 * side (r g b r g b): three pair gathers read them. */
ALWAYS_INLINE void classify_colour(const umbra_lut *lut, const lut_pos *q, classes *c)
{
    const VI i3 = IMUL(q->i, ISPLAT(3));
    VF r0, g0, b0, r1, g1, b1;
    gather_pairs(lut->rgb, i3, M_ALL(), &r0, &g0);
    gather_pairs(lut->rgb, IADD(i3, ISPLAT(2)), M_ALL(), &b0, &r1);
    gather_pairs(lut->rgb, IADD(i3, ISPLAT(4)), M_ALL(), &g1, &b1);
    c->r = ADD(MUL(r0, q->g), MUL(r1, q->f));
    c->g = ADD(MUL(g0, q->g), MUL(g1, q->f));
    c->b = ADD(MUL(b0, q->g), MUL(b1, q->f));
}

/* The macrocell coordinate along axis a of index coordinates x >= 0, as
 * umbra_macrocell_index chooses it. */
static inline VI cells_of(const umbra_macrocells *mc, VF x, int a)
{
    return ISRL(IMIN(CVTT(x), ISPLAT((int32_t)mc->imax[a])), UMBRA_CELL_SHIFT);
}

/* Bit j set where lane j's point lies in an empty cell, the cell chosen
 * as umbra_macrocell_index chooses it; only lanes in `live` are looked at
 * (their points inside the volume), the others read as empty. */
static inline int empty_cells(const umbra_macrocells *mc, vec3 p, VM live)
{
    const VI cx = cells_of(mc, p.x, 0), cy = cells_of(mc, p.y, 1), cz = cells_of(mc, p.z, 2);
    VI idx = IADD(cx, IMUL(ISPLAT((int32_t)mc->n[0]), IADD(cy, IMUL(ISPLAT((int32_t)mc->n[1]), cz))));
    VI e = IAND(GATHER_I(mc->empty, idx, live, 1), ISPLAT(0xff));   /* mc->empty has 3 bytes to spare */
    return (~M_BITS(M_AND(IEQ(e, IZERO()), live))) & ALL_LANES;
}

/* The empty bytes of cells crow + c cstride (c per lane, cells along
 * one axis) in the lanes of `live` (0 elsewhere), where c does not
 * decrease from lane to lane: a row of the light grid's sweep, whose W
 * lanes span a few cells. Those are read one by one, which costs less
 * than a gather of W bytes, and spread to the lanes: one or two (most
 * rows) by blends, more by a permute of a small table. (A table written
 * lane by lane and then read as a vector waits for its stores to retire:
 * the blends made the sweep ~20% faster.) */
static inline VI row_cell_bytes(const umbra_macrocells *mc, int64_t crow, int64_t cstride, VI c, VM live)
{
    const int bits = M_BITS(live);
    if (!bits) return IZERO();
    int32_t cs[W];
    STOREU_I(cs, c);
    const int32_t c0 = cs[__builtin_ctz((unsigned)bits)], span = cs[31 - __builtin_clz((unsigned)bits)] - c0;
    if (span < 0 || span >= W) {
        const VI idx = IADD(ISPLAT((int32_t)crow), IMUL(c, ISPLAT((int32_t)cstride)));
        return IAND(GATHER_I(mc->empty, idx, live, 1), ISPLAT(0xff));   /* mc->empty has 3 bytes to spare */
    }
    const VI e0 = ISPLAT(mc->empty[crow + (int64_t)c0 * cstride]);
    if (span == 0) return SELECT_I(live, e0, IZERO());
    if (span == 1) {
        const VI e1 = ISPLAT(mc->empty[crow + (int64_t)(c0 + 1) * cstride]);
        return SELECT_I(live, SELECT_I(IEQ(c, ISPLAT(c0)), e0, e1), IZERO());
    }
    int32_t tbl[W] = {0};
    for (int32_t j = 0; j <= span; j++) tbl[j] = mc->empty[crow + (int64_t)(c0 + j) * cstride];
    return SELECT_I(live, PERMUTE_I(LOADU_I(tbl), IADD(c, ISPLAT(-c0))), IZERO());
}

/* What sample_classify computes beyond the value and opacity. */
enum { WANT_ALPHA, WANT_COLOUR, WANT_GRADIENT };

/* The value and opacity and, where any lane is visible (has opacity),
 * with WANT_COLOUR the colour too, with WANT_GRADIENT also the gradient,
 * at W points: lanes near the border by the scalar sampler; lanes from n
 * on are not needed. Returns the visible lanes; `cell`, unless NULL, gets
 * the value stage's cells (meaningful in the lanes of its `in`). */
ALWAYS_INLINE int sample_classify(umbra_type type, const umbra_frame *fr, vec3 p, int n, int want, VF *value,
                                  vec3 *grad, classes *c, cellv *cell)
{
    const int want_grad = want == WANT_GRADIENT;
    const umbra_sampler *s = &fr->smp;
    const VM inside = interior(s, p), readable = value_readable(s, p);
    const int need = (1 << n) - 1, border = ~M_BITS(inside) & need, unread = ~M_BITS(readable) & need;
    float px[W], py[W], pz[W];
    if (border) { STOREU(px, p.x); STOREU(py, p.y); STOREU(pz, p.z); }

    cellv q;
    *value = value_typed(type, s, p, readable, want_grad, &q, 0);
    q.in = inside;                                  /* the gradient stage's lanes */
    if (cell) *cell = q;
    if (unread) {
        float v[W];
        STOREU(v, *value);
        for (int j = 0; j < n; j++)
            if (unread >> j & 1) v[j] = s->sample(s, px[j], py[j], pz[j]);
        *value = LOADU(v);
    }
    const lut_pos lp = lut_pos_of(&fr->lut, *value);
    /* Visible: with opacity. The table's opacity is 1 - e^(-sigma d), so
     * it is positive exactly where the extinction is (but for extinctions
     * below 1e-45, whose samples add nothing either way): the scalar
     * code's sigma > 0 picks the same samples, and the extinction is not
     * needed here. */
    c->alpha = classify_alpha(&fr->lut, &lp);
    const int visible = M_BITS(GT(c->alpha, FZERO())) & need;
    *grad = (vec3){FZERO(), FZERO(), FZERO()};
    if (!visible || want == WANT_ALPHA) {          /* light samples: no colour */
        c->r = c->g = c->b = FZERO();
        return visible;
    }
    classify_colour(&fr->lut, &lp, c);
    if (!want_grad) return visible;
    *grad = gradient_typed(type, s, &q);
    if (border & visible) {
        float gx[W], gy[W], gz[W];
        STOREU(gx, grad->x); STOREU(gy, grad->y); STOREU(gz, grad->z);
        for (int j = 0; j < n; j++) {
            if (!((border & visible) >> j & 1)) continue;
            float g[3];
            umbra_sampler_gradient(s, px[j], py[j], pz[j], g);
            gx[j] = g[0]; gy[j] = g[1]; gz[j] = g[2];
        }
        *grad = (vec3){LOADU(gx), LOADU(gy), LOADU(gz)};
    }
    return visible;
}

/* ---- shading ---- */

/* x^n as shade.c's ipow, lane by lane the same products. */
static inline VF ipow_v(VF x, int n)
{
    VF r = SPLAT(1.f);
    while (n) {
        if (n & 1) r = MUL(r, x);
        x = MUL(x, x);
        n >>= 1;
    }
    return r;
}

/* umbra_shade for W samples: colour (c.r, c.g, c.b), gradient g, light
 * transmittance T; out gets the shaded colour. */
ALWAYS_INLINE void shade_v(const umbra_shader *sh, const umbra_view *vw, const classes *c, const vec3 *g,
                           const VF T[3], VF out[3])
{
    const VF col[3] = {c->r, c->g, c->b};
    if (sh->mode == UMBRA_SHADING_PHASE) {
        for (int k = 0; k < 3; k++) out[k] = MUL(MUL(MUL(col[k], SPLAT(vw->phase)), SPLAT(sh->light[k])), T[k]);
        return;
    }
    VF iso[3];
    for (int k = 0; k < 3; k++) iso[k] = MUL(col[k], ADD(SPLAT(sh->ka), MUL(SPLAT(sh->kd * sh->light[k]), T[k])));
    if (sh->mode == UMBRA_SHADING_ISOTROPIC) {
        for (int k = 0; k < 3; k++) out[k] = iso[k];
        return;
    }
    VF mag = SQRT(ADD(ADD(MUL(g->x, g->x), MUL(g->y, g->y)), MUL(g->z, g->z)));
    VM no_normal = LT(mag, SPLAT(sh->gmin));
    VF inv = DIV(SPLAT(-1.f), mag);
    VF nx = MUL(g->x, inv), ny = MUL(g->y, inv), nz = MUL(g->z, inv);
    VF nl = ADD(ADD(MUL(nx, SPLAT(sh->l[0])), MUL(ny, SPLAT(sh->l[1]))), MUL(nz, SPLAT(sh->l[2])));
    VF nh = ADD(ADD(MUL(nx, SPLAT(vw->h[0])), MUL(ny, SPLAT(vw->h[1]))), MUL(nz, SPLAT(vw->h[2])));
    if (sh->two_sided) {
        VM flip = LT(nl, FZERO());
        nl = NEG_WHERE(flip, nl);
        nh = NEG_WHERE(flip, nh);
    }
    VF diff = ZERO_UNLESS(GT(nl, FZERO()), nl), spec = FZERO();
    if (sh->ks > 0.f) {
        VM lit = GT(nh, FZERO());
        if (sh->int_shininess) {
            spec = ZERO_UNLESS(lit, ipow_v(nh, sh->int_shininess));
        } else if (M_BITS(lit)) {
            float h[W], o[W];
            STOREU(h, nh);
            for (int j = 0; j < W; j++) o[j] = h[j] > 0.f ? powf(h[j], sh->shininess) : 0.f;
            spec = LOADU(o);
        }
    }
    VF w = MUL(mag, SPLAT(sh->gscale));
    w = SELECT(GT(w, SPLAT(1.f)), SPLAT(1.f), w);
    for (int k = 0; k < 3; k++) {
        VF ph = ADD(MUL(col[k], ADD(SPLAT(sh->ka), MUL(MUL(SPLAT(sh->kd * sh->light[k]), T[k]), diff))),
                    MUL(MUL(SPLAT(sh->ks * sh->light[k]), T[k]), spec));
        if (sh->mode == UMBRA_SHADING_HYBRID) ph = ADD(MUL(w, ph), MUL(SUB(SPLAT(1.f), w), iso[k]));
        out[k] = SELECT(no_normal, iso[k], ph);
    }
}

/* ---- the ray caster ---- */

/* The trilinear light of the grid's nodes b (the first channel's offset)
 * with fractions f, at the lanes in `m` (the others read nothing and get
 * 1), as umbra_light_grid_lookup. */
ALWAYS_INLINE void light_trilinear(const umbra_light_grid *g, VI b, const VF f[3], VM m, VF T[3])
{
    const int32_t nc = g->channels;
    const int32_t sx = g->n[0] > 1 ? (int32_t)g->stride[0] : 0,
                  sy = g->n[1] > 1 ? (int32_t)g->stride[1] : 0,
                  sz = g->n[2] > 1 ? (int32_t)g->stride[2] : 0;
    for (int c = 0; c < nc; c++) {
        VF p000, p100, p010, p110, p001, p101, p011, p111;
        /* Neighbours side by side (along x, or along y in a grid laid out
         * y fastest): one gather reads both. */
        if (sx == 1) {
            gather_pairs(g->T, b, m, &p000, &p100);
            gather_pairs(g->T, IADD(b, ISPLAT(sy)), m, &p010, &p110);
            gather_pairs(g->T, IADD(b, ISPLAT(sz)), m, &p001, &p101);
            gather_pairs(g->T, IADD(b, ISPLAT(sz + sy)), m, &p011, &p111);
        } else if (sy == 1) {
            gather_pairs(g->T, b, m, &p000, &p010);
            gather_pairs(g->T, IADD(b, ISPLAT(sx)), m, &p100, &p110);
            gather_pairs(g->T, IADD(b, ISPLAT(sz)), m, &p001, &p011);
            gather_pairs(g->T, IADD(b, ISPLAT(sz + sx)), m, &p101, &p111);
        } else {
#define AT(off) GATHER_F(g->T, IADD(b, ISPLAT(c + (off))), m)
            p000 = AT(0); p100 = AT(sx); p010 = AT(sy); p110 = AT(sy + sx);
            p001 = AT(sz); p101 = AT(sz + sx); p011 = AT(sz + sy); p111 = AT(sz + sy + sx);
#undef AT
        }
        VF c00 = ADD(p000, MUL(f[0], SUB(p100, p000))), c10 = ADD(p010, MUL(f[0], SUB(p110, p010)));
        VF c01 = ADD(p001, MUL(f[0], SUB(p101, p001))), c11 = ADD(p011, MUL(f[0], SUB(p111, p011)));
        VF c0 = ADD(c00, MUL(f[1], SUB(c10, c00))), c1 = ADD(c01, MUL(f[1], SUB(c11, c01)));
        T[c] = SELECT(m, ADD(c0, MUL(f[2], SUB(c1, c0))), SPLAT(1.f));
    }
    if (nc == 1) T[1] = T[2] = T[0];
}

/* umbra_light_grid_lookup at the lanes in `m`, the same arithmetic. Only
 * the visible lanes read: gathering every lane's nodes of a grid four
 * times the volume's bytes made cached light-volume frames slower, not
 * faster. */
ALWAYS_INLINE void light_lookup_v(const umbra_light_grid *g, vec3 p, VM m, VF T[3])
{
    const VF q[3] = {MUL(p.x, SPLAT(g->to_grid[0])), MUL(p.y, SPLAT(g->to_grid[1])), MUL(p.z, SPLAT(g->to_grid[2]))};
    VI i[3];
    VF f[3];
    for (int a = 0; a < 3; a++) {
        i[a] = IMAX(IMIN(CVTT(q[a]), ISPLAT((int32_t)(g->n[a] - 2))), IZERO());
        f[a] = g->n[a] > 1 ? SUB(q[a], CVT(i[a])) : FZERO();
    }
    const VI b = IADD(IMUL(i[0], ISPLAT((int32_t)g->stride[0])),
                      IADD(IMUL(i[1], ISPLAT((int32_t)g->stride[1])), IMUL(i[2], ISPLAT((int32_t)g->stride[2]))));
    light_trilinear(g, b, f, m, T);
}

/* Whether the grid's nodes are the volume's voxels (one channel): then a
 * sample's light has the value stage's cell and fractions, for lanes
 * inside the gradient's interior (to_grid is 1, and the clamps to the
 * grid do nothing there). */
static inline int grid_on_voxels(const umbra_light_grid *g, const umbra_sampler *s)
{
    return g->channels == 1 && g->n[0] == s->n[0] && g->n[1] == s->n[1] && g->n[2] == s->n[2] && s->n[0] > 1 &&
           s->n[1] > 1 && s->n[2] > 1;
}

/* Whether a grid is laid out as the volume is (x fastest): on the voxels,
 * the value stage's cell is then its node's index too. */
static inline int grid_as_volume(const umbra_light_grid *g)
{
    return g->stride[0] == g->channels && g->stride[1] == g->n[0] * g->channels;
}

/* The node of the value stage's cell (p's integer part) in a grid on the
 * voxels laid out otherwise. */
static inline VI grid_node(const umbra_light_grid *g, vec3 p)
{
    return IADD(IMUL(CVTT(p.x), ISPLAT((int32_t)g->stride[0])),
                IADD(IMUL(CVTT(p.y), ISPLAT((int32_t)g->stride[1])), IMUL(CVTT(p.z), ISPLAT((int32_t)g->stride[2]))));
}

/* The points of samples k .. k+W-1 (k < kend), clamped into the box as
 * the scalar loop does; returns those of the first kend - k in empty
 * cells. */
ALWAYS_INLINE int round_points(const umbra_frame *fr, const umbra_ray *ray, int64_t k, int64_t kend, vec3 *p)
{
    const umbra_sampler *s = &fr->smp;
    const VF kf = CVT(IADD(ISPLAT((int32_t)k), IOTA()));
    *p = (vec3){clamp_to(ADD(SPLAT(ray->p0[0]), MUL(SPLAT(ray->dp[0]), kf)), s->hi[0]),
                clamp_to(ADD(SPLAT(ray->p0[1]), MUL(SPLAT(ray->dp[1]), kf)), s->hi[1]),
                clamp_to(ADD(SPLAT(ray->p0[2]), MUL(SPLAT(ray->dp[2]), kf)), s->hi[2])};
    const int n = kend - k < W ? (int)(kend - k) : W;
    return empty_cells(fr->mc, *p, M_ALL()) & ((1 << n) - 1);
}

ALWAYS_INLINE int64_t march_typed(umbra_type type, const umbra_frame *fr, umbra_ray *ray, int64_t k, int64_t kend)
{
    const umbra_shader *sh = &fr->sh;
    const umbra_shadows method = fr->opt->shadows;
    const int on_voxels = method == UMBRA_SHADOWS_LIGHTVOLUME && umbra_light_grid_fits_int32(fr->grid) &&
                          grid_on_voxels(fr->grid, &fr->smp),
              as_volume = on_voxels && grid_as_volume(fr->grid);
    const VF one = SPLAT(1.f);
    vec3 p;
    int empty = k < kend ? round_points(fr, ray, k, kend, &p) : 0;
    while (k < kend) {
        /* The run of samples before the first one in an empty cell: the
         * caller leaps over empty cells exactly as the scalar loop does. */
        int n = kend - k < W ? (int)(kend - k) : W;
        if (empty) n = __builtin_ctz((unsigned)empty);
        if (n == 0) return k;

        VF value;
        vec3 grad;
        classes c;
        cellv cell;
        const int visible =
            sample_classify(type, fr, p, n, sh->needs_gradient ? WANT_GRADIENT : WANT_COLOUR, &value, &grad, &c, &cell);
        if (!visible) {                   /* nothing to shade or composite */
            ray->nsamples += n;
            k += n;
            if (k < kend) empty = round_points(fr, ray, k, kend, &p);
            continue;
        }
        float px[W], py[W], pz[W], alpha[W];
        STOREU(px, p.x); STOREU(py, p.y); STOREU(pz, p.z);
        STOREU(alpha, c.alpha);

        if (method == UMBRA_SHADOWS_RAYMARCH) {
            /* A shadow ray per sample costs far more than all the rest:
             * cast them lane by lane, only until the ray terminates. */
            float cr[W], cg[W], cb[W], gx[W], gy[W], gz[W];
            STOREU(cr, c.r); STOREU(cg, c.g); STOREU(cb, c.b);
            STOREU(gx, grad.x); STOREU(gy, grad.y); STOREU(gz, grad.z);
            for (int j = 0; j < n; j++) {
                ray->nsamples++;
                if (!(visible >> j & 1)) continue;
                float q[3] = {px[j], py[j], pz[j]}, T[3], rgb[3];
                umbra_shadow_ray(fr, q, T, &ray->nlight);
                umbra_shade(sh, &ray->vw, (const float[3]){cr[j], cg[j], cb[j]}, (const float[3]){gx[j], gy[j], gz[j]},
                            T, rgb);
                float w = ray->tr * alpha[j];
                ray->C[0] += w * rgb[0]; ray->C[1] += w * rgb[1]; ray->C[2] += w * rgb[2];
                ray->tr *= 1.f - alpha[j];
                if (ray->tr <= 1.f - fr->ert) return -1;
            }
            k += n;
            if (k < kend) empty = round_points(fr, ray, k, kend, &p);
            continue;
        }

        VF T[3] = {one, one, one};
        if (on_voxels && !(visible & ~M_BITS(cell.in))) {      /* on_voxels: a light volume */
            const VF f[3] = {cell.fx, cell.fy, cell.fz};
            if (as_volume) light_trilinear(fr->grid, cell.c, f, M_FROM_BITS(visible), T);
            else light_trilinear(fr->grid, grid_node(fr->grid, p), f, M_FROM_BITS(visible), T);
        } else if (method == UMBRA_SHADOWS_LIGHTVOLUME && umbra_light_grid_fits_int32(fr->grid)) {
            light_lookup_v(fr->grid, p, M_FROM_BITS(visible), T);
        } else if (method == UMBRA_SHADOWS_LIGHTVOLUME) {
            float t[3][W];
            for (int j = 0; j < W; j++) {
                float q[3] = {px[j], py[j], pz[j]}, tj[3] = {1.f, 1.f, 1.f};
                if (visible >> j & 1) umbra_light_grid_lookup(fr->grid, q, tj);
                t[0][j] = tj[0]; t[1][j] = tj[1]; t[2][j] = tj[2];
            }
            for (int ch = 0; ch < 3; ch++) T[ch] = LOADU(t[ch]);
        }
        VF out[3];
        shade_v(sh, &ray->vw, &c, &grad, T, out);
        float rgb[3][W];
        for (int ch = 0; ch < 3; ch++) STOREU(rgb[ch], out[ch]);
        /* The next round's points and empty cells before the compositing:
         * their gather then overlaps its chain of products, not follows it
         * (the round's first wait, ~6% of B1). */
        const int64_t knext = k + n;
        vec3 pnext = p;
        const int empty_next = knext < kend ? round_points(fr, ray, knext, kend, &pnext) : 0;
        /* Front-to-back compositing, sample by sample as the scalar loop,
         * in locals: through the ray's fields every sample waited for the
         * last one's stores. */
        const float tr_stop = 1.f - fr->ert;
        float C0 = ray->C[0], C1 = ray->C[1], C2 = ray->C[2], tr = ray->tr, keep[W];
        STOREU(keep, SUB(one, c.alpha));
        int used = n, stop = 0;             /* samples up to and with the one that stops the ray */
        for (unsigned m = (unsigned)visible; m; m &= m - 1) {
            const int j = __builtin_ctz(m);
            float w = tr * alpha[j];
            C0 += w * rgb[0][j];
            C1 += w * rgb[1][j];
            C2 += w * rgb[2][j];
            tr *= keep[j];
            if (tr <= tr_stop) { used = j + 1; stop = 1; break; }
        }
        ray->C[0] = C0; ray->C[1] = C1; ray->C[2] = C2; ray->tr = tr;
        ray->nsamples += used;
        if (method == UMBRA_SHADOWS_LIGHTVOLUME) ray->nlight += __builtin_popcount((unsigned)visible & ((1u << used) - 1));
        if (stop) return -1;
        k = knext;
        p = pnext;
        empty = empty_next;
    }
    return k;
}

static int64_t march(const umbra_frame *fr, umbra_ray *ray, int64_t k, int64_t kend)
{
    BY_TYPE(fr->vol->type, RETURN_IT, march_typed, fr, ray, k, kend)
}

/* ---- the slicer's batches ---- */

ALWAYS_INLINE void batch_classify_typed(umbra_type type, const umbra_frame *fr, umbra_batch *b)
{
    vec3 p = {LOADU(b->p[0]), LOADU(b->p[1]), LOADU(b->p[2])};
    VF value;
    vec3 grad;
    classes c;
    (void)sample_classify(type, fr, p, b->n, fr->sh.needs_gradient ? WANT_GRADIENT : WANT_COLOUR, &value, &grad, &c, NULL);
    const lut_pos lp = lut_pos_of(&fr->lut, value);
    STOREU(b->value, value);
    STOREU(b->sigma, classify_sigma(&fr->lut, &lp));
    STOREU(b->alpha, c.alpha);
    STOREU(b->rgb[0], c.r); STOREU(b->rgb[1], c.g); STOREU(b->rgb[2], c.b);
    STOREU(b->grad[0], grad.x); STOREU(b->grad[1], grad.y); STOREU(b->grad[2], grad.z);
}

static void batch_classify(const umbra_frame *fr, umbra_batch *b)
{
    BY_TYPE(fr->vol->type, DO_IT, batch_classify_typed, fr, b)
}

static void batch_shade(const umbra_frame *fr, const umbra_view *vw, umbra_batch *b)
{
    classes c = {.r = LOADU(b->rgb[0]), .g = LOADU(b->rgb[1]), .b = LOADU(b->rgb[2])};
    vec3 g = {LOADU(b->grad[0]), LOADU(b->grad[1]), LOADU(b->grad[2])};
    VF T[3] = {LOADU(b->T[0]), LOADU(b->T[1]), LOADU(b->T[2])}, out[3];
    shade_v(&fr->sh, vw, &c, &g, T, out);
    for (int ch = 0; ch < 3; ch++) STOREU(b->out[ch], out[ch]);
}

/* ---- the slicer's rows ---- */

/* Chunk q (W rays) of a slicer row: their x and last slices in X, KL;
 * returns the lanes still on the slice. */
static inline int row_chunk(const umbra_slice_row *r, int32_t q, VI *X, VI *KL)
{
    const int m = r->n - q < W ? r->n - q : W;
    if (m == W) {
        *X = LOADU_I(r->x + q);
        *KL = LOADU_I(r->kl + q);
    } else {
        int32_t xs[W], kls[W];
        for (int j = 0; j < W; j++) {      /* the list's tail: no reads past its end */
            xs[j] = j < m ? r->x[q + j] : 0;
            kls[j] = j < m ? r->kl[q + j] : -1;
        }
        *X = LOADU_I(xs);
        *KL = LOADU_I(kls);
    }
    return M_BITS(IGT(*KL, ISPLAT(r->k - 1))) & ((1 << m) - 1);
}

/* Whether chunk q of a slicer row holds W neighbouring rays in order
 * (x, x+1, ...): their texels or pixels are then read and written as a
 * whole vector, where a gather and a scatter (emulated with AVX2) cost
 * far more. The chunk's rays are all the row's own, so writing back the
 * values of the lanes it leaves alone changes nothing. */
static inline int lanes_in_a_run(const umbra_slice_row *r, int32_t q, VI X)
{
    return r->n - q >= W && M_BITS(IEQ(X, IADD(ISPLAT(r->x[q]), IOTA()))) == ALL_LANES;
}

/* The samples' points of the lanes `on` (rays on the slice), as
 * render_slice.c's row_point does it: returns the lanes whose segment is
 * whole and whose sample lies in a non-empty cell, their points clamped
 * into the box in p (lanes without one at voxel (1, 1, 1), inside the
 * volume and, where there is one, in the interior the vector sampler
 * reads); *whole gets the lanes whose segment is whole. */
ALWAYS_INLINE int row_points(const umbra_frame *fr, const umbra_slice_row *r, int on, VI X, vec3 *p, int *whole)
{
    const VF fx = CVT(X);
    VF q[3];
    VM in = M_ALL();
    for (int a = 0; a < 3; a++) {
        q[a] = ADD(SPLAT(r->base[a]), MUL(fx, SPLAT(r->du[a])));
        in = M_AND(in, M_AND(GE(SUB(q[a], SPLAT(r->half[a])), FZERO()),
                             LE(ADD(q[a], SPLAT(r->half[a])), SPLAT(r->hi[a]))));
    }
    *whole = M_BITS(in);
    const int work = on & *whole;
    if (!work) return 0;
    /* A whole segment's point is in the box already (q - half >= 0 and
     * q + half <= hi with half >= 0, rounding included): no clamp. The
     * other lanes get a point the sampler reads safely. */
    const VM wm = M_FROM_BITS(work);
    for (int a = 0; a < 3; a++) q[a] = SELECT(wm, q[a], SPLAT(1.f > r->hi[a] ? r->hi[a] : 1.f));
    *p = (vec3){q[0], q[1], q[2]};
    return work & ~empty_cells(fr->mc, *p, wm);
}

/* The lanes `stay` stay in the row's list (at keep), and those of them
 * whose segment is not whole go to the row's clipped list; `work` (of
 * them) took their samples. The list is compacted in place, keep <= q:
 * W lanes stored at keep overwrite only entries already read, except past
 * the list's end (its last chunk). The clipped list has W spare lanes. */
static inline void row_keep(umbra_slice_row *r, int stay, int whole, int work, VI X, VI KL, int32_t *keep)
{
    const int room = *keep + W <= r->n, clip = stay & ~whole;
    compress_store_i(r->kl + *keep, stay, KL, room);
    *keep += compress_store_i(r->x + *keep, stay, X, room);
    if (clip) r->nclipped += compress_store_i(r->clipped + r->nclipped, clip, X, 1);
    r->samples += __builtin_popcount((unsigned)work);
}

/* render_slice.c's light_row, W texels at a time. */
ALWAYS_INLINE void light_row_typed(umbra_type type, const umbra_frame *fr, umbra_light_row *lr)
{
    umbra_slice_row *r = &lr->r;
    const VF gone = SPLAT(UMBRA_LIGHT_GONE), one = SPLAT(1.f);
    int32_t keep = 0;
    for (int32_t q = 0; q < r->n; q += W) {
        VI X, KL;
        int whole;
        const int on = row_chunk(r, q, &X, &KL);
        /* Light that is gone leaves the list; as in eye_row, the samples
         * do not wait for the gather that tells. A run of neighbouring
         * texels (most chunks) is read and written whole. */
        const int run = lanes_in_a_run(r, q, X);
        float *const Lrun = lr->L + r->x[q];      /* (row_keep below rewrites the list) */
        const VF L = run ? LOADU(Lrun) : GATHER_F(lr->L, X, M_FROM_BITS(on));
        const int alive = lr->fading ? on & ~M_BITS(LT(L, gone)) : on;
        vec3 p;
        const int sampled = row_points(fr, r, on, X, &p, &whole);
        if (!sampled) {
            row_keep(r, alive, whole, 0, X, KL, &keep);
            continue;
        }
        VF value;
        vec3 grad;
        classes c;
        const int seen = sample_classify(type, fr, p, W, WANT_ALPHA, &value, &grad, &c, NULL);
        const int work = sampled & alive, visible = seen & work;
        row_keep(r, alive, whole, work, X, KL, &keep);
        if (!visible) continue;
        const VF dimmed = MUL(L, SUB(one, c.alpha));
        if (run) STOREU(Lrun, SELECT(M_FROM_BITS(visible), dimmed, L));
        else scatter_f(lr->L, X, visible, dimmed);
    }
    r->n = keep;
}

static void light_row(const umbra_frame *fr, umbra_light_row *lr)
{
    BY_TYPE(fr->vol->type, DO_IT, light_row_typed, fr, lr)
}

/* The light buffer read bilinearly at texel coordinates (u, v), as
 * render_slice.c's light_at (one channel). */
static VF light_at_v(const umbra_eye_row *er, VF u, VF v, VM m)
{
    const VF one = SPLAT(1.f);
    u = clamp_to(u, (float)(er->lw - 1));
    v = clamp_to(v, (float)(er->lh - 1));
    VI i = IMIN(CVTT(u), ISPLAT(er->lw - 2)), j = IMIN(CVTT(v), ISPLAT(er->lh - 2));
    VF fu = SUB(u, CVT(i)), fv = SUB(v, CVT(j)), gu = SUB(one, fu);
    const VI t = IADD(IMUL(j, ISPLAT(er->lw)), i);
    VF l00, l10, l01, l11;
    gather_pairs(er->L, t, m, &l00, &l10);
    gather_pairs(er->L, IADD(t, ISPLAT(er->lw)), m, &l01, &l11);
    VF a = ADD(MUL(gu, l00), MUL(fu, l10)), b = ADD(MUL(gu, l01), MUL(fu, l11));
    return ADD(MUL(SUB(one, fv), a), MUL(fv, b));
}

/* The colour (r g b a) of a chunk's pixels in the lanes of m (the others
 * 0), and back in the lanes of `bits` (the others get `before`). Where
 * the chunk's pixels are neighbours (run, at run_px), AVX2 reads and
 * writes them whole, since it has to emulate a scatter lane by lane;
 * AVX-512 gathers and scatters them itself. */
ALWAYS_INLINE void pixels_get(const float *rgba, VI X4, VM m, const float *run_px, int run, VF px[4])
{
#if SIMD_WIDTH == 8
    if (run) { load_rgba_run(run_px, px); return; }
#else
    (void)run_px; (void)run;
#endif
    gather_pairs(rgba, X4, m, &px[0], &px[1]);
    gather_pairs(rgba, IADD(X4, ISPLAT(2)), m, &px[2], &px[3]);
}

ALWAYS_INLINE VF pixels_alpha(const float *rgba, VI X4, VM m, const float *run_px, int run)
{
    if (run) {
        VF px[4];
        pixels_get(rgba, X4, m, run_px, run, px);
        return px[3];
    }
    return GATHER_F(rgba, IADD(X4, ISPLAT(3)), m);
}

ALWAYS_INLINE void pixels_put(float *rgba, VI X4, int bits, float *run_px, int run, const VF px[4], const VF before[4])
{
#if SIMD_WIDTH == 8
    if (run) {
        VF c[4];
        for (int ch = 0; ch < 4; ch++) c[ch] = SELECT(M_FROM_BITS(bits), px[ch], before[ch]);
        store_rgba_run(run_px, c);
        return;
    }
#else
    (void)run_px; (void)run; (void)before;
#endif
    scatter_pairs(rgba, X4, bits, px[0], px[1]);
    scatter_pairs(rgba, IADD(X4, ISPLAT(2)), bits, px[2], px[3]);
}

/* render_slice.c's eye_row, W pixels at a time. */
ALWAYS_INLINE void eye_row_typed(umbra_type type, const umbra_frame *fr, umbra_eye_row *er)
{
    umbra_slice_row *r = &er->r;
    const VF one = SPLAT(1.f);
    int32_t keep = 0;
    for (int32_t q = 0; q < r->n; q += W) {
        VI X, KL;
        int whole;
        const int on = row_chunk(r, q, &X, &KL);
        const VI X4 = IMUL(X, ISPLAT(4));
        const int run = SIMD_WIDTH == 8 && lanes_in_a_run(r, q, X);   /* (see pixels_get) */
        float *const run_px = er->rgba + 4 * (size_t)r->x[q];   /* (row_keep below rewrites the list) */
        /* Front to back, the pixels' opacity decides early termination.
         * The samples do not wait for its gather (they did, a sixth of
         * this loop's time): a pixel that has just terminated takes one
         * sample in vain, and leaves the list. */
        const VF A = er->front ? pixels_alpha(er->rgba, X4, M_FROM_BITS(on), run_px, run) : FZERO();
        const int alive = er->front ? on & ~M_BITS(GE(A, SPLAT(fr->ert))) : on;
        vec3 p;
        const int sampled = row_points(fr, r, on, X, &p, &whole);
        if (!sampled) {
            row_keep(r, alive, whole, 0, X, KL, &keep);
            continue;
        }
        VF value;
        vec3 grad;
        classes c;
        const int seen =
            sample_classify(type, fr, p, W, fr->sh.needs_gradient ? WANT_GRADIENT : WANT_COLOUR, &value, &grad, &c, NULL);
        const int work = sampled & alive, visible = seen & work;
        row_keep(r, alive, whole, work, X, KL, &keep);
        if (!visible) continue;
        const VM vm = M_FROM_BITS(visible);
        /* The light that passed the slices before, dimmed by half this
         * sample's own segment. */
        const VF fx = CVT(X);
        VF Tm = light_at_v(er, ADD(SPLAT(er->u0), MUL(fx, SPLAT(er->dudx))), ADD(SPLAT(er->v0), MUL(fx, SPLAT(er->dvdx))), vm);
        Tm = MUL(Tm, SQRT(SUB(one, c.alpha)));
        VF T[3] = {Tm, Tm, Tm}, rgb[3];
        shade_v(&fr->sh, er->view, &c, &grad, T, rgb);
        VF before[4], out[4];
        pixels_get(er->rgba, X4, vm, run_px, run, before);
        for (int ch = 0; ch < 4; ch++) out[ch] = before[ch];
        const VF a = c.alpha;
        if (er->front) {
            VF w = MUL(SUB(one, out[3]), a);
            for (int ch = 0; ch < 3; ch++) out[ch] = ADD(out[ch], MUL(w, rgb[ch]));
            out[3] = ADD(out[3], w);
        } else {
            VF ga = SUB(one, a);
            for (int ch = 0; ch < 3; ch++) out[ch] = ADD(MUL(a, rgb[ch]), MUL(ga, out[ch]));
            out[3] = ADD(a, MUL(ga, out[3]));
        }
        pixels_put(er->rgba, X4, visible, run_px, run, out, before);
    }
    r->n = keep;
}

static void eye_row(const umbra_frame *fr, umbra_eye_row *er)
{
    BY_TYPE(fr->vol->type, DO_IT, eye_row_typed, fr, er)
}

/* ---- the macrocells' DDA ---- */

/* macrocell.c's walk (runs mode) for W rays in W lanes, each lane the
 * scalar loop's arithmetic step for step; a run's end stays in a register
 * while the run is open. */
static void walk_lanes(const umbra_macrocells *mc, const float step[3], const float *bx, const float *by, const float *bz,
                       const float *t0, const float *t1, int n, int max_runs, float *ta, float *tb, int *nruns)
{
    const float S = (float)(1 << UMBRA_CELL_SHIFT);
    const VF T0 = LOADU(t0), T1 = LOADU(t1), B[3] = {LOADU(bx), LOADU(by), LOADU(bz)};
    VI C[3], inc[3], cstep[3], lim[3];
    VF tnext[3], tdelta[3];
    const int32_t cs[3] = {1, (int32_t)mc->n[0], (int32_t)(mc->n[0] * mc->n[1])};
    for (int a = 0; a < 3; a++) {
        const VF p = ADD(B[a], MUL(SPLAT(step[a]), T0));
        VI c = CVTT(FLOOR(DIV(p, SPLAT(S))));
        c = IMIN(IMAX(c, IZERO()), ISPLAT((int32_t)mc->n[a] - 1));
        C[a] = c;
        lim[a] = ISPLAT((int32_t)mc->n[a]);
        if (step[a] > 0.f) {
            inc[a] = ISPLAT(1);
            tnext[a] = ADD(T0, DIV(SUB(MUL(CVT(IADD(c, ISPLAT(1))), SPLAT(S)), p), SPLAT(step[a])));
            tdelta[a] = SPLAT(S / step[a]);
        } else if (step[a] < 0.f) {
            inc[a] = ISPLAT(-1);
            tnext[a] = ADD(T0, DIV(SUB(MUL(CVT(c), SPLAT(S)), p), SPLAT(step[a])));
            tdelta[a] = SPLAT(-S / step[a]);
        } else {
            inc[a] = IZERO();
            tnext[a] = tdelta[a] = SPLAT(INFINITY);
        }
        cstep[a] = IMUL(inc[a], ISPLAT(cs[a]));
    }
    VI cell = IADD(C[0], IMUL(ISPLAT(cs[1]), IADD(C[1], IMUL(ISPLAT((int32_t)mc->n[1]), C[2]))));
    VF t = T0, tb_open = FZERO();
    int live = M_BITS(LT(t, T1)) & ((1 << n) - 1), open = 0;
    int nr[W];
    for (int j = 0; j < W; j++) nr[j] = 0;
    for (int guard = 0; live && guard < 1 << 20; guard++) {
        const VM lt_xy = LT(tnext[0], tnext[1]);
        const VM mx = M_AND(lt_xy, LT(tnext[0], tnext[2]));
        const VM my = M_ANDNOT(LT(tnext[1], tnext[2]), lt_xy);
        const VM mz = M_ANDNOT(M_ANDNOT(M_ALL(), mx), my);
        const VF tc = SELECT(mx, tnext[0], SELECT(my, tnext[1], tnext[2]));
        const VF tn = SELECT(GT(tc, T1), T1, tc);
        const VM lm = M_FROM_BITS(live);
        const int full = live & M_BITS(IEQ(IAND(GATHER_I(mc->empty, cell, lm, 1), ISPLAT(0xff)), IZERO()));
        const int starting = full & ~open, closing = open & live & ~full;
        if (starting | closing) {
            float tl[W], tbl[W];
            STOREU(tl, t);
            STOREU(tbl, tb_open);
            for (int bits = closing; bits; bits &= bits - 1) {
                int j = __builtin_ctz((unsigned)bits);
                tb[j * max_runs + nr[j] - 1] = tbl[j];
            }
            for (int bits = starting; bits; bits &= bits - 1) {
                int j = __builtin_ctz((unsigned)bits);
                if (nr[j] == max_runs) umbra_macrocell_merge_closest(ta + j * max_runs, tb + j * max_runs, &nr[j]);
                ta[j * max_runs + nr[j]++] = tl[j];
            }
            open = (open | starting) & ~closing;
        }
        tb_open = SELECT(M_FROM_BITS(full), tn, tb_open);
        /* One step along the axis whose boundary comes first. */
        const VM ms[3] = {mx, my, mz};
        int out = 0;
        VI dcell = IZERO();
        for (int a = 0; a < 3; a++) {
            C[a] = SELECT_I(ms[a], IADD(C[a], inc[a]), C[a]);
            out |= M_BITS(M_AND(ms[a], M_OR(IGT(IZERO(), C[a]), IGT(IADD(C[a], ISPLAT(1)), lim[a]))));
            dcell = SELECT_I(ms[a], cstep[a], dcell);
            tnext[a] = SELECT(ms[a], ADD(tnext[a], tdelta[a]), tnext[a]);
        }
        cell = IADD(cell, dcell);
        t = tc;
        const int ended = live & (out | ~M_BITS(LT(t, T1)));
        if (ended & open) {
            float tbl[W];
            STOREU(tbl, tb_open);
            for (int bits = ended & open; bits; bits &= bits - 1) {
                int j = __builtin_ctz((unsigned)bits);
                tb[j * max_runs + nr[j] - 1] = tbl[j];
            }
            open &= ~ended;
        }
        live &= ~ended;
    }
    if (open) {                           /* the guard stopped them */
        float tbl[W];
        STOREU(tbl, tb_open);
        for (int bits = open; bits; bits &= bits - 1) {
            int j = __builtin_ctz((unsigned)bits);
            tb[j * max_runs + nr[j] - 1] = tbl[j];
        }
    }
    for (int j = 0; j < n; j++) nruns[j] = nr[j];
}

static void walk_runs(const umbra_macrocells *mc, const float step[3], const float *bx, const float *by,
                      const float *bz, const float *t0, const float *t1, int n, int max_runs, float *ta, float *tb,
                      int *nruns)
{
    for (int j0 = 0; j0 < n; j0 += W)
        walk_lanes(mc, step, bx + j0, by + j0, bz + j0, t0 + j0, t1 + j0, n - j0 < W ? n - j0 : W, max_runs,
                   ta + j0 * max_runs, tb + j0 * max_runs, nruns + j0);
}

/* ---- the light grid's sweep ---- */

/* Layer prev read bilinearly at the lanes' nodes iu = i0 + lane, as
 * sweep_row reads it; 1 where the point is off the grid (lanes not in
 * `ok`). */
static VF prev_light(const umbra_sweep *sw, const umbra_sweep_row *r, int32_t i0, VI iu, VM ok)
{
    const int32_t stride_u = (int32_t)sw->g->stride[sw->u], su = (int32_t)r->su;
    const VF fu = SPLAT(sw->fu), fw = SPLAT(sw->fw);
    VI idx = IMUL(IADD(iu, ISPLAT((int32_t)sw->off_u)), ISPLAT(stride_u)), idx1 = IADD(idx, ISPLAT(su));
    VF a, as, b, bs;
    if (stride_u == 1 && (su == 0 || su == 1) && M_BITS(ok) == ALL_LANES) {
        /* W nodes side by side, all on the grid (most rows): loads */
        const int32_t at = i0 + (int32_t)sw->off_u;
        a = LOADU(r->r0 + at); as = LOADU(r->r0 + at + su);
        b = LOADU(r->r1 + at); bs = LOADU(r->r1 + at + su);
    } else if (su == 1) {     /* the two nodes side by side: one gather reads both */
        gather_pairs(r->r0, idx, ok, &a, &as);
        gather_pairs(r->r1, idx, ok, &b, &bs);
    } else if (su == 0) {     /* one node: the bilinear read weighs it twice */
        a = as = GATHER_F(r->r0, idx, ok);
        b = bs = GATHER_F(r->r1, idx, ok);
    } else {
        a = GATHER_F(r->r0, idx, ok); as = GATHER_F(r->r0, idx1, ok);
        b = GATHER_F(r->r1, idx, ok); bs = GATHER_F(r->r1, idx1, ok);
    }
    VF a0 = ADD(MUL(SUB(SPLAT(1.f), fu), a), MUL(fu, as));
    VF a1 = ADD(MUL(SUB(SPLAT(1.f), fu), b), MUL(fu, bs));
    VF T = ADD(MUL(SUB(SPLAT(1.f), fw), a0), MUL(fw, a1));
    return SELECT(ok, T, SPLAT(1.f));
}

/* The row's nodes, W at a time, as light_volume.c's sweep_row: each
 * marches its own segment, the W in step, substep by substep. */
ALWAYS_INLINE int64_t sweep_row_typed(umbra_type type, const umbra_sweep *sw, const umbra_sweep_row *r)
{
    const umbra_frame *fr = sw->fr;
    const umbra_sampler *s = &fr->smp;
    const umbra_macrocells *mc = fr->mc;
    const int m = sw->m, u = sw->u, w = sw->w, nsub = sw->nsub;
    const int64_t nu = sw->g->n[u], stride_u = sw->g->stride[u];
    const float seg = sw->seg, sub = seg / (float)nsub, from_u = sw->from_grid[u];
    const float *dp = sw->dp, *hi = s->hi;
    int64_t count = 0;

    for (int64_t i0 = 0; i0 < nu; i0 += W) {
        const int nl = nu - i0 < W ? (int)(nu - i0) : W;
        const VI iu = IADD(ISPLAT((int32_t)i0), IOTA());
        const VM real = IGT(ISPLAT(nl), IOTA());
        /* The light arriving from layer prev, where that point is on the grid. */
        VI u0 = IADD(iu, ISPLAT((int32_t)sw->off_u));
        VM ok = M_AND(M_AND(real, IGT(u0, ISPLAT(-1))), IGT(ISPLAT((int32_t)(nu - r->du)), u0));
        if (!r->prev_row_ok) ok = M_NONE();
        const VF T = prev_light(sw, r, (int32_t)i0, iu, ok);

        /* Each node's segment: inside the box when its far end is; in one
         * empty cell when both ends are (then the light passes as it is). */
        const VF p0u = MUL(CVT(iu), SPLAT(from_u));
        const VF p1u = ADD(p0u, MUL(SPLAT(dp[u]), SPLAT(seg)));
        VM inside = r->row_inside ? M_AND(M_AND(GE(p1u, FZERO()), LE(p1u, SPLAT(hi[u]))), real) : M_NONE();
        const VI c0 = cells_of(mc, p0u, u);
        VI k0 = IADD(ISPLAT((int32_t)r->crow0), IMUL(c0, ISPLAT((int32_t)r->cstride_u)));
        VI k1 = IADD(ISPLAT((int32_t)r->crow1), IMUL(cells_of(mc, p1u, u), ISPLAT((int32_t)r->cstride_u)));
        VI e0 = row_cell_bytes(mc, r->crow0, r->cstride_u, c0, inside);
        VM passes = M_ANDNOT(M_AND(inside, IEQ(k0, k1)), IEQ(e0, IZERO()));
        const VM marching = M_ANDNOT(real, passes);

        VF tau = FZERO();
        for (int k = 0; k < nsub && M_BITS(marching); k++) {
            float t = ((float)k + 0.5f) * sub;
            VF q[3];
            q[u] = ADD(p0u, MUL(SPLAT(dp[u]), SPLAT(t)));
            q[m] = SPLAT(r->p0[m] + dp[m] * t);
            q[w] = SPLAT(r->p0[w] + dp[w] * t);
            vec3 p = {q[0], q[1], q[2]};
            VM inbox = M_AND(M_AND(GE(p.x, FZERO()), GE(p.y, FZERO())), GE(p.z, FZERO()));
            inbox = M_AND(inbox, M_AND(M_AND(LE(p.x, SPLAT(hi[0])), LE(p.y, SPLAT(hi[1]))), LE(p.z, SPLAT(hi[2]))));
            VM live = M_AND(marching, M_OR(inside, inbox));
            if (!M_BITS(live)) continue;
            /* the live lanes' points lie in the box; only their u differs */
            const int64_t crow = umbra_macrocell_coord(mc, r->p0[m] + dp[m] * t, m) * r->cstride_m +
                                 umbra_macrocell_coord(mc, r->p0[w] + dp[w] * t, w) * r->cstride_w;
            const VI e = row_cell_bytes(mc, crow, r->cstride_u, cells_of(mc, q[u], u), live);
            int lm = M_BITS(M_AND(live, IEQ(e, IZERO())));
            if (!lm) continue;
            count += __builtin_popcount((unsigned)lm);
            /* the value: lanes where its rows lie in the volume by
             * gathers, the others (near a face) by the scalar sampler */
            const VM in = value_readable(s, p);
            const int border = lm & ~M_BITS(in);
            cellv cq;
            /* With all lanes readable every lane reads (the others' values
             * go unused), so that rows of nodes along x read by loads. */
            const VM read = M_BITS(in) == ALL_LANES ? in : M_AND(in, live);
            VF value = value_typed(type, s, p, read, 0, &cq, u == 0);
            if (border) {
                float v[W], px[W], py[W], pz[W];
                STOREU(v, value);
                STOREU(px, p.x); STOREU(py, p.y); STOREU(pz, p.z);
                for (int j = 0; j < W; j++)
                    if (border >> j & 1) v[j] = s->sample(s, px[j], py[j], pz[j]);
                value = LOADU(v);
            }
            lut_pos lp = lut_pos_of(&fr->lut, value);
            VF sigma = classify_sigma(&fr->lut, &lp);
            /* tau += sigma sub where a sample was taken (+0 elsewhere: exact) */
            tau = ADD(tau, ZERO_UNLESS(M_FROM_BITS(lm), MUL(sigma, SPLAT(sub))));
        }
        float Tv[W], tv[W];
        STOREU(Tv, T);
        STOREU(tv, tau);
        float *out = r->out + i0 * stride_u;
        if (stride_u == 1 && nl == W) {      /* a whole row of nodes side by side */
            STOREU(out, T);
            for (unsigned mt = (unsigned)M_BITS(GT(tau, FZERO())); mt; mt &= mt - 1) {
                const int j = __builtin_ctz(mt);
                out[j] = Tv[j] * expf(-tv[j]);
            }
            continue;
        }
        for (int j = 0; j < nl; j++, out += stride_u) out[0] = tv[j] == 0.f ? Tv[j] : Tv[j] * expf(-tv[j]);
    }
    return count;
}

static int64_t sweep_row(const umbra_sweep *sw, const umbra_sweep_row *r)
{
    BY_TYPE(sw->fr->vol->type, RETURN_IT, sweep_row_typed, sw, r)
}

/* ---- the bench's roofline ---- */

/* The sum of the values (and gradients, with grad) of the ns samples
 * base + st (k + 1/2) dt of a ray, W at a time, as the marcher takes them
 * but without classification or compositing. */
ALWAYS_INLINE float roof_ray_typed(umbra_type type, const umbra_sampler *s, const float base[3], const float st[3],
                                   float dt, int64_t ns, int grad)
{
    VF acc = FZERO();
    for (int64_t k = 0; k < ns; k += W) {
        const int n = ns - k < W ? (int)(ns - k) : W;
        VF m = MUL(ADD(CVT(IADD(ISPLAT((int32_t)k), IOTA())), SPLAT(0.5f)), SPLAT(dt));
        vec3 p = {clamp_to(ADD(SPLAT(base[0]), MUL(SPLAT(st[0]), m)), s->hi[0]),
                  clamp_to(ADD(SPLAT(base[1]), MUL(SPLAT(st[1]), m)), s->hi[1]),
                  clamp_to(ADD(SPLAT(base[2]), MUL(SPLAT(st[2]), m)), s->hi[2])};
        const VM in = interior(s, p);
        cellv q;
        VF v = value_typed(type, s, p, in, grad, &q, 0);
        if (grad) {
            vec3 g = gradient_typed(type, s, &q);
            v = ADD(v, ADD(ADD(g.x, g.y), g.z));
        }
        const int border = ~M_BITS(in) & ((1 << n) - 1);
        if (border || n < W) {
            float vv[W], px[W], py[W], pz[W];
            STOREU(vv, v);
            STOREU(px, p.x); STOREU(py, p.y); STOREU(pz, p.z);
            for (int j = 0; j < W; j++) {
                if (j >= n) { vv[j] = 0.f; continue; }
                if (!(border >> j & 1)) continue;
                vv[j] = s->sample(s, px[j], py[j], pz[j]);
                if (grad) {
                    float g[3];
                    umbra_sampler_gradient(s, px[j], py[j], pz[j], g);
                    vv[j] += g[0] + g[1] + g[2];
                }
            }
            v = LOADU(vv);
        }
        acc = ADD(acc, v);
    }
    float a[W], sum = 0.f;
    STOREU(a, acc);
    for (int j = 0; j < W; j++) sum += a[j];
    return sum;
}

static float roof_ray(const umbra_sampler *s, umbra_type type, const float base[3], const float st[3], float dt,
                      int64_t ns, int grad)
{
    BY_TYPE(type, RETURN_IT, roof_ray_typed, s, base, st, dt, ns, grad)
}

static const umbra_simd SIMD_TABLE = {SIMD_NAME,   W,       reads_type, march,     batch_classify, batch_shade,
                                      eye_row,     light_row, walk_runs, sweep_row, roof_ray};

#endif
