/* project_simd.h -- the projections' vector sampler, the twin of
 * project_line.c's um_line_values_scalar: W points of a line at a time,
 * computed as um_line_point computes them (a float product and sum per
 * coordinate, then the clamp), sampled by simd/sample.h's value stage;
 * points next to a face go to the scalar sampler, as the march's do. */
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

ALWAYS_INLINE void line_values_typed(umbra_type type, const um_sampler *s, const um_line *l, int64_t m0, int n,
                                     float *out)
{
    for (int k = 0; k < n; k += W) {
        const int lanes = n - k < W ? n - k : W;
        const int bits = lanes == W ? ALL_LANES : (1 << lanes) - 1;
        const VF v = line_chunk_typed(type, s, l, m0 + k, bits);
        if (lanes == W) {
            STOREU(out + k, v);
        } else {
            float t[W];
            STOREU(t, v);
            memcpy(out + k, t, (size_t)lanes * sizeof(float));
        }
    }
}

/* um_line_extreme_scalar's: the lanes' values, and the scalar code's
 * comparisons in point order only in a chunk where some lane beats best. */
ALWAYS_INLINE float line_extreme_typed(umbra_type type, const um_sampler *s, const um_line *l, int64_t m0, int n,
                                       float sign, float best, int64_t *arg)
{
    for (int k = 0; k < n; k += W) {
        const int lanes = n - k < W ? n - k : W;
        const int bits = lanes == W ? ALL_LANES : (1 << lanes) - 1;
        const VF v = MUL(SPLAT(sign), line_chunk_typed(type, s, l, m0 + k, bits));
        if (!(M_BITS(GT(v, SPLAT(best))) & bits)) continue;
        float t[W];
        STOREU(t, v);
        for (int j = 0; j < lanes; j++)
            if (t[j] > best) { best = t[j]; *arg = m0 + k + j; }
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
