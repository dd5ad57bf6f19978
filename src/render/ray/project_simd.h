/* project_simd.h -- the projections' vector sampler, the twin of
 * project_line.c's um_line_values_scalar: W points of a line at a time,
 * computed as um_line_point computes them (a float product and sum per
 * coordinate, then the clamp), sampled by simd/sample.h's value stage;
 * points next to a face go to the scalar sampler, as the march's do.
 * A chunk along an axis that keeps its other two coordinates (a view
 * along an axis) reads each layer's or row's voxels once for all its
 * points instead (axis_chunk), with the same arithmetic. */
#ifndef UMBRA_RAY_PROJECT_SIMD_H
#define UMBRA_RAY_PROJECT_SIMD_H

#include "render/ray/project_line.h"
#include "render/simd/sample.h"

#include <string.h>

/* The values at points m0 .. m0 + lanes - 1 of the line (the lanes given
 * by bits; the others undefined). */
ALWAYS_INLINE VF line_chunk_typed(umbra_type type, const um_sampler *s, const um_line *l, int64_t m0, int bits)
{
    const VF m = CVT(IADD(ISPLAT((int32_t)m0), IOTA()));
    const vec3 p = {clamp_to(ADD(SPLAT(l->p0[0]), MUL(m, SPLAT(l->d[0]))), s->hi[0]),
                    clamp_to(ADD(SPLAT(l->p0[1]), MUL(m, SPLAT(l->d[1]))), s->hi[1]),
                    clamp_to(ADD(SPLAT(l->p0[2]), MUL(m, SPLAT(l->d[2]))), s->hi[2])};
    const VM in = M_AND(value_readable(s, p), M_FROM_BITS(bits));
    cellv q;
    const VF v = value_typed(type, s, p, in, 0, &q, 1);
    return value_border_lanes(s, v, p, bits & ~M_BITS(in));
}

/* The first `lanes` lanes of v into out. */
static inline void store_lanes(float *out, VF v, int lanes)
{
    if (lanes == W) {
        STOREU(out, v);
    } else {
        float t[W];
        STOREU(t, v);
        memcpy(out, t, (size_t)lanes * sizeof(float));
    }
}

/* A chunk's values v at points m .. m + lanes - 1: into out where the
 * caller wants the values (line_values_typed's), else the extreme so far,
 * best (with the point, *arg), where sign v beats it, compared in point
 * order as the scalar code does. */
ALWAYS_INLINE float chunk_result(VF v, int lanes, int64_t m, float sign, float best, int64_t *arg, float *out)
{
    if (out) {
        store_lanes(out, v, lanes);
        return best;
    }
    const int bits = lanes == W ? ALL_LANES : (1 << lanes) - 1;
    v = MUL(SPLAT(sign), v);
    if (!(M_BITS(GT(v, SPLAT(best))) & bits)) return best;
    float t[W];
    STOREU(t, v);
    for (int j = 0; j < lanes; j++)
        if (t[j] > best) { best = t[j]; *arg = m + j; }
    return best;
}

/* Lane j: entry idx[j] (0 .. 2W-1) of the 2W floats lo, hi. */
static inline VF permute2(VF lo, VF hi, VI idx)
{
#if SIMD_WIDTH == 16
    return _mm512_permutex2var_ps(lo, idx, hi);
#else
    const VF a = _mm256_permutevar8x32_ps(lo, idx), b = _mm256_permutevar8x32_ps(hi, idx);
    return _mm256_blendv_ps(a, b, _mm256_castsi256_ps(_mm256_cmpgt_epi32(idx, _mm256_set1_epi32(7))));
#endif
}

/* The most blocks of W layers a chunk's points read (UM_LINE_CHUNK points
 * at most a voxel apart along the main axis, and the layer after). */
enum { AXIS_BLOCKS = UM_LINE_CHUNK / W + 3 };

/* line_extreme_typed's value (with out: the values, line_values_typed's)
 * for a chunk whose points keep x and the other axis o fixed (qx, qo:
 * readable by a gather) and move along the main axis ax (y or z) at most
 * a voxel a point. Every point then reads
 * two rows along x in each of two layers of its cell along ax (ax = y:
 * rows z = k and k + 1; ax = z: y = j and j + 1), and neighbouring points
 * share layers: each layer's x lerps (and for ax = z its y lerp, whose
 * fractions are fixed) are computed once, W layers a gather, and each
 * point takes its two layers' by a permute. The same products and sums
 * as value_typed, so the same floats. */
ALWAYS_INLINE float line_extreme_axis(umbra_type type, const um_sampler *s, const um_line *l, int64_t m0, int n,
                                      float sign, float best, int64_t *arg, int ax, float qx, float qo, float q_first,
                                      float q_last, float *out)
{
    const int o = 3 - ax;
    const int32_t sa = (int32_t)s->stride[ax], so = (int32_t)s->stride[o];
    const int32_t i = (int32_t)qx, ko = (int32_t)qo, l0 = (int32_t)q_first;
    const float fx = qx - (float)i, gx = 1.f - fx, fo = qo - (float)ko, go = 1.f - fo;
    const int32_t base = i + ko * so, top = (int32_t)s->hi[ax];   /* the last layer */
    const int nb = ((int32_t)q_last + 1 - l0) / W + 1;
    VF lp[AXIS_BLOCKS + 1], lq[AXIS_BLOCKS + 1];   /* per layer: rows o = ko, ko + 1 (ax = z: their y lerp in lp) */
    for (int b = 0; b < nb; b++) {
        const int32_t first = l0 + b * W;
        const int live = top - first + 1 < W ? top - first + 1 : W;
        const VM in = M_FROM_BITS(live <= 0 ? 0 : live == W ? ALL_LANES : (1 << live) - 1);
        const VI c = IADD(ISPLAT(base), IMUL(IADD(ISPLAT(first), IOTA()), ISPLAT(sa)));
        VF r0[4], r1[4];
        load_row(type, s->data, c, 0, in, 0, r0);
        load_row(type, s->data, c, so, in, 0, r1);
        const VF a = LERP(SPLAT(gx), SPLAT(fx), r0[1], r0[2]), q = LERP(SPLAT(gx), SPLAT(fx), r1[1], r1[2]);
        if (ax == 2) lp[b] = ADD(MUL(SPLAT(go), a), MUL(SPLAT(fo), q));
        else { lp[b] = a; lq[b] = q; }
    }
    lp[nb] = lq[nb] = FZERO();
    const float p0 = l->p0[ax], d = l->d[ax], hi = s->hi[ax];
    for (int k = 0; k < n; k += W) {
        const int lanes = n - k < W ? n - k : W;
        const int bits = lanes == W ? ALL_LANES : (1 << lanes) - 1;
        const VF m = CVT(IADD(ISPLAT((int32_t)(m0 + k)), IOTA()));
        const VF qa = clamp_to(ADD(SPLAT(p0), MUL(m, SPLAT(d))), hi);
        const VM in = M_AND(LT(qa, SPLAT(hi)), M_FROM_BITS(bits));
        const VI layer = CVTT(qa);
        const VF f = SUB(qa, CVT(layer)), g = SUB(SPLAT(1.f), f);
        const float q_lane0 = p0 + (float)(m0 + k) * d;
        const int32_t bf = ((int32_t)(q_lane0 < 0.f ? 0.f : q_lane0 > hi ? hi : q_lane0) - l0) / W;
        const VI at = IADD(layer, ISPLAT(-(l0 + bf * W))), at1 = IADD(at, ISPLAT(1));
        VF v;
        if (ax == 2) {
            const VF c0 = permute2(lp[bf], lp[bf + 1], at), c1 = permute2(lp[bf], lp[bf + 1], at1);
            v = ADD(MUL(g, c0), MUL(f, c1));
        } else {
            const VF c00 = permute2(lp[bf], lp[bf + 1], at), c10 = permute2(lp[bf], lp[bf + 1], at1);
            const VF c01 = permute2(lq[bf], lq[bf + 1], at), c11 = permute2(lq[bf], lq[bf + 1], at1);
            const VF c0 = ADD(MUL(g, c00), MUL(f, c10)), c1 = ADD(MUL(g, c01), MUL(f, c11));
            v = ADD(MUL(SPLAT(go), c0), MUL(SPLAT(fo), c1));
        }
        const int border = bits & ~M_BITS(in);
        if (border) {
            const vec3 p = {SPLAT(qx), ax == 1 ? qa : SPLAT(qo), ax == 2 ? qa : SPLAT(qo)};
            v = value_border_lanes(s, v, p, border);
        }
        best = chunk_result(v, lanes, m0 + k, sign, best, arg, out ? out + k : NULL);
    }
    return best;
}

/* Voxels first .. first + W - 1 of the row at index `row` as floats, as
 * load_row converts them; those past the row's last voxel `last` 0. */
ALWAYS_INLINE VF row_block(umbra_type type, const void *data, int64_t row, int32_t first, int32_t last)
{
    const int64_t at = row + first;
    if (first + W - 1 <= last) {
        if (type == UMBRA_FLOAT32) return LOADU((const float *)data + at);
#if SIMD_WIDTH == 16
        if (type == UMBRA_UINT8) return CVT(_mm512_cvtepu8_epi32(_mm_loadu_si128((const __m128i *)(const void *)((const uint8_t *)data + at))));
        if (type == UMBRA_INT8) return CVT(_mm512_cvtepi8_epi32(_mm_loadu_si128((const __m128i *)(const void *)((const int8_t *)data + at))));
        if (type == UMBRA_UINT16) return CVT(_mm512_cvtepu16_epi32(_mm256_loadu_si256((const __m256i *)(const void *)((const uint16_t *)data + at))));
        return CVT(_mm512_cvtepi16_epi32(_mm256_loadu_si256((const __m256i *)(const void *)((const int16_t *)data + at))));
#else
        if (type == UMBRA_UINT8) return CVT(_mm256_cvtepu8_epi32(_mm_loadl_epi64((const __m128i *)(const void *)((const uint8_t *)data + at))));
        if (type == UMBRA_INT8) return CVT(_mm256_cvtepi8_epi32(_mm_loadl_epi64((const __m128i *)(const void *)((const int8_t *)data + at))));
        if (type == UMBRA_UINT16) return CVT(_mm256_cvtepu16_epi32(_mm_loadu_si128((const __m128i *)(const void *)((const uint16_t *)data + at))));
        return CVT(_mm256_cvtepi16_epi32(_mm_loadu_si128((const __m128i *)(const void *)((const int16_t *)data + at))));
#endif
    }
    float v[W];
    for (int t = 0; t < W; t++) {
        const int64_t q = at + t;
        v[t] = first + t > last ? 0.f
             : type == UMBRA_UINT8 ? (float)((const uint8_t *)data)[q]
             : type == UMBRA_INT8 ? (float)((const int8_t *)data)[q]
             : type == UMBRA_UINT16 ? (float)((const uint16_t *)data)[q]
             : type == UMBRA_INT16 ? (float)((const int16_t *)data)[q] : ((const float *)data)[q];
    }
    return LOADU(v);
}

/* line_extreme_axis's twin for chunks along x that keep y and z (qy, qz,
 * each below its last voxel): the four rows of the points' cells lie along
 * the line, so W voxels of each are one load, and each point takes its
 * cell's voxels x and x + 1 of every row by a permute. */
ALWAYS_INLINE float line_extreme_x(umbra_type type, const um_sampler *s, const um_line *l, int64_t m0, int n,
                                   float sign, float best, int64_t *arg, float qy, float qz, float q_first,
                                   float q_last, float *out)
{
    const int64_t sy = s->stride[1], sz = s->stride[2];
    const int32_t j = (int32_t)qy, k = (int32_t)qz, l0 = (int32_t)q_first, top = (int32_t)s->hi[0];
    const float fy = qy - (float)j, gy = 1.f - fy, fz = qz - (float)k, gz = 1.f - fz;
    const int64_t row[4] = {j * sy + k * sz, (j + 1) * sy + k * sz, j * sy + (k + 1) * sz, (j + 1) * sy + (k + 1) * sz};
    const int nb = ((int32_t)q_last + 1 - l0) / W + 1;
    VF r[4][AXIS_BLOCKS + 1];    /* rows (y, z) = 00, 10, 01, 11 */
    for (int b = 0; b < nb; b++)
        for (int c = 0; c < 4; c++) r[c][b] = row_block(type, s->data, row[c], l0 + b * W, top);
    for (int c = 0; c < 4; c++) r[c][nb] = FZERO();
    const float d = l->d[0], hi = s->hi[0];
    for (int kk = 0; kk < n; kk += W) {
        const int lanes = n - kk < W ? n - kk : W;
        const int bits = lanes == W ? ALL_LANES : (1 << lanes) - 1;
        const VF m = CVT(IADD(ISPLAT((int32_t)(m0 + kk)), IOTA()));
        const VF qa = clamp_to(ADD(SPLAT(l->p0[0]), MUL(m, SPLAT(d))), hi);
        const VM in = M_AND(LT(qa, SPLAT(hi)), M_FROM_BITS(bits));
        const VI cell = CVTT(qa);
        const VF fx = SUB(qa, CVT(cell)), gx = SUB(SPLAT(1.f), fx);
        const float q_lane0 = l->p0[0] + (float)(m0 + kk) * d;
        const int32_t bf = ((int32_t)(q_lane0 < 0.f ? 0.f : q_lane0 > hi ? hi : q_lane0) - l0) / W;
        const VI at = IADD(cell, ISPLAT(-(l0 + bf * W))), at1 = IADD(at, ISPLAT(1));
        VF cc[4];
        for (int c = 0; c < 4; c++)
            cc[c] = LERP(gx, fx, permute2(r[c][bf], r[c][bf + 1], at), permute2(r[c][bf], r[c][bf + 1], at1));
        const VF c0 = ADD(MUL(SPLAT(gy), cc[0]), MUL(SPLAT(fy), cc[1]));
        const VF c1 = ADD(MUL(SPLAT(gy), cc[2]), MUL(SPLAT(fy), cc[3]));
        VF v = ADD(MUL(SPLAT(gz), c0), MUL(SPLAT(fz), c1));
        const int border = bits & ~M_BITS(in);
        if (border) v = value_border_lanes(s, v, (vec3){qa, SPLAT(qy), SPLAT(qz)}, border);
        best = chunk_result(v, lanes, m0 + kk, sign, best, arg, out ? out + kk : NULL);
    }
    return best;
}

/* Which kernel the chunk m0 .. m0 + n - 1 of the line takes, with its
 * first and last points in qa, qb: 1 along x with y and z fixed, 2 along y
 * with x and z fixed, 3 along z with x and y fixed (each moving forwards
 * at most a voxel a point, the fixed coordinates readable as the kernel
 * reads them), 0 the general kernel. The coordinates are monotone in m:
 * equal at both ends, the same throughout. */
ALWAYS_INLINE int axis_chunk(const um_sampler *s, const um_line *l, int64_t m0, int n, float qa[3], float qb[3])
{
    um_line_point(s, l, m0, qa);
    um_line_point(s, l, m0 + n - 1, qb);
    if (qa[1] == qb[1] && qa[2] == qb[2] && l->d[0] > 0.f && l->d[0] <= 1.f && qa[1] >= 0.f && qa[1] < s->hi[1] &&
        qa[2] >= 0.f && qa[2] < s->hi[2])
        return 1;
    for (int ax = 1; ax <= 2; ax++) {
        const int o = 3 - ax;
        if (qa[0] == qb[0] && qa[o] == qb[o] && l->d[ax] > 0.f && l->d[ax] <= 1.f && qa[0] >= 1.f &&
            qa[0] < s->hi[0] - 1.f && qa[o] >= 0.f && qa[o] < s->hi[o])
            return 1 + ax;
    }
    return 0;
}

/* The values at points m0 .. m0 + n - 1 (um_line_values_scalar's): a
 * chunk along an axis that keeps its other coordinates by the axis
 * kernels, which store the values with out. */
ALWAYS_INLINE void line_values_typed(umbra_type type, const um_sampler *s, const um_line *l, int64_t m0, int n,
                                     float *out)
{
    float qa[3], qb[3];
    int64_t arg;
    switch (axis_chunk(s, l, m0, n, qa, qb)) {
    case 1: line_extreme_x(type, s, l, m0, n, 1.f, 0.f, &arg, qa[1], qa[2], qa[0], qb[0], out); return;
    case 2: line_extreme_axis(type, s, l, m0, n, 1.f, 0.f, &arg, 1, qa[0], qa[2], qa[1], qb[1], out); return;
    case 3: line_extreme_axis(type, s, l, m0, n, 1.f, 0.f, &arg, 2, qa[0], qa[1], qa[2], qb[2], out); return;
    default: break;
    }
    for (int k = 0; k < n; k += W) {
        const int lanes = n - k < W ? n - k : W;
        store_lanes(out + k, line_chunk_typed(type, s, l, m0 + k, lanes == W ? ALL_LANES : (1 << lanes) - 1), lanes);
    }
}

/* um_line_extreme_scalar's: the lanes' values, and the scalar code's
 * comparisons in point order only in a chunk where some lane beats best.
 * A chunk along an axis whose other coordinates stay fixed (a view along
 * an axis) goes to line_extreme_x or line_extreme_axis. */
ALWAYS_INLINE float line_extreme_typed(umbra_type type, const um_sampler *s, const um_line *l, int64_t m0, int n,
                                       float sign, float best, int64_t *arg)
{
    float qa[3], qb[3];
    switch (axis_chunk(s, l, m0, n, qa, qb)) {
    case 1: return line_extreme_x(type, s, l, m0, n, sign, best, arg, qa[1], qa[2], qa[0], qb[0], NULL);
    case 2: return line_extreme_axis(type, s, l, m0, n, sign, best, arg, 1, qa[0], qa[2], qa[1], qb[1], NULL);
    case 3: return line_extreme_axis(type, s, l, m0, n, sign, best, arg, 2, qa[0], qa[1], qa[2], qb[2], NULL);
    default: break;
    }
    for (int k = 0; k < n; k += W) {
        const int lanes = n - k < W ? n - k : W;
        const int bits = lanes == W ? ALL_LANES : (1 << lanes) - 1;
        best = chunk_result(line_chunk_typed(type, s, l, m0 + k, bits), lanes, m0 + k, sign, best, arg, NULL);
    }
    return best;
}

static float line_extreme(const um_sampler *s, umbra_type type, const um_line *l, int64_t m0, int n, float sign,
                          float best, int64_t *arg)
{
    BY_TYPE(type, RETURN_IT, line_extreme_typed, s, l, m0, n, sign, best, arg)
}

static void line_values(const um_sampler *s, umbra_type type, const um_line *l, int64_t m0, int n, float *out)
{
    BY_TYPE(type, DO_IT, line_values_typed, s, l, m0, n, out)
}

#endif
