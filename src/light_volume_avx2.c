/* light_volume_avx2.c -- rows of the light grid's sweep (pass 1), eight
 * neighbouring nodes at a time with AVX2 (chosen at run time). Each node
 * marches its own segment towards the light; the eight march in step,
 * substep by substep, with the scalar sweep's arithmetic in the same
 * order, so that the grid is bit-identical (test_render compares the
 * images). One channel only: chromatic light takes the scalar rows. */
#include "light_volume.h"

#if defined(__AVX2__)
#include "avx2.h"

#include <math.h>

/* Layer prev read bilinearly at the lanes' nodes, as sweep_row reads it;
 * 1 where the point is off the grid (lanes not in `ok`). */
static __m256 prev_light(const umbra_sweep *sw, const umbra_sweep_row *r, __m256i iu, __m256i ok)
{
    const int32_t stride_u = (int32_t)sw->stride[sw->u], su = (int32_t)r->su;
    const __m256 okf = _mm256_castsi256_ps(ok), fu = SPLAT(sw->fu), fw = SPLAT(sw->fw), zero = _mm256_setzero_ps();
    __m256i idx = _mm256_mullo_epi32(_mm256_add_epi32(iu, _mm256_set1_epi32((int32_t)sw->off_u)),
                                     _mm256_set1_epi32(stride_u));
    __m256i idx1 = _mm256_add_epi32(idx, _mm256_set1_epi32(su));
    __m256 a = _mm256_mask_i32gather_ps(zero, r->r0, idx, okf, 4), as = _mm256_mask_i32gather_ps(zero, r->r0, idx1, okf, 4);
    __m256 b = _mm256_mask_i32gather_ps(zero, r->r1, idx, okf, 4), bs = _mm256_mask_i32gather_ps(zero, r->r1, idx1, okf, 4);
    __m256 a0 = ADD(MUL(SUB(SPLAT(1.f), fu), a), MUL(fu, as));
    __m256 a1 = ADD(MUL(SUB(SPLAT(1.f), fu), b), MUL(fu, bs));
    __m256 T = ADD(MUL(SUB(SPLAT(1.f), fw), a0), MUL(fw, a1));
    return SELECT(okf, T, SPLAT(1.f));
}

int64_t umbra_sweep_row_avx2(const umbra_sweep *sw, const umbra_sweep_row *r)
{
    const umbra_frame *fr = sw->fr;
    const umbra_sampler *s = &fr->smp;
    const umbra_macrocells *mc = fr->mc;
    const sampler8 *fn = sampler_for(fr->vol->type);
    const int m = sw->m, u = sw->u, w = sw->w, nsub = sw->nsub;
    const int64_t nu = sw->g->n[u], stride_u = sw->stride[u];
    const float seg = sw->seg, sub = seg / (float)nsub, from_u = sw->from_grid[u];
    const float *dp = sw->dp, *hi = s->hi;
    const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7), all = _mm256_set1_epi32(-1);
    const __m256 zero = _mm256_setzero_ps();
    int64_t count = 0;

    for (int64_t i0 = 0; i0 < nu; i0 += LANES) {
        const int nl = nu - i0 < LANES ? (int)(nu - i0) : LANES;
        const __m256i iu = _mm256_add_epi32(_mm256_set1_epi32((int32_t)i0), lane);
        const __m256i real = _mm256_cmpgt_epi32(_mm256_set1_epi32(nl), lane);
        /* The light arriving from layer prev. */
        __m256i u0 = _mm256_add_epi32(iu, _mm256_set1_epi32((int32_t)sw->off_u));
        __m256i ok = _mm256_and_si256(real, _mm256_cmpgt_epi32(u0, _mm256_set1_epi32(-1)));
        ok = _mm256_and_si256(ok, _mm256_cmpgt_epi32(_mm256_set1_epi32((int32_t)(nu - r->du)), u0));
        if (!r->prev_row_ok) ok = _mm256_setzero_si256();
        const __m256 T = prev_light(sw, r, iu, ok);

        /* Each node's segment: inside the box when its far end is; in one
         * empty cell when both ends are (then the light passes as it is). */
        const __m256 p0u = MUL(_mm256_cvtepi32_ps(iu), SPLAT(from_u));
        const __m256 p1u = ADD(p0u, MUL(SPLAT(dp[u]), SPLAT(seg)));
        __m256 inside = _mm256_and_ps(GE(p1u, zero), _mm256_cmp_ps(p1u, SPLAT(hi[u]), _CMP_LE_OQ));
        if (!r->row_inside) inside = zero;
        __m256i k0 = _mm256_add_epi32(_mm256_set1_epi32((int32_t)r->crow0),
                                      _mm256_mullo_epi32(cells_of(mc, p0u, u), _mm256_set1_epi32((int32_t)r->cstride_u)));
        __m256i k1 = _mm256_add_epi32(_mm256_set1_epi32((int32_t)r->crow1),
                                      _mm256_mullo_epi32(cells_of(mc, p1u, u), _mm256_set1_epi32((int32_t)r->cstride_u)));
        __m256i in_i = _mm256_and_si256(_mm256_castps_si256(inside), real);
        __m256i e0 = _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), (const int *)(const void *)mc->empty, k0, in_i, 1);
        __m256i passes = _mm256_and_si256(_mm256_and_si256(in_i, _mm256_cmpeq_epi32(k0, k1)),
                                          _mm256_xor_si256(_mm256_cmpeq_epi32(_mm256_and_si256(e0, _mm256_set1_epi32(0xff)),
                                                                              _mm256_setzero_si256()), all));
        const __m256i marching = _mm256_andnot_si256(passes, real);

        __m256 tau = zero;
        for (int k = 0; k < nsub && _mm256_movemask_ps(_mm256_castsi256_ps(marching)); k++) {
            float t = ((float)k + 0.5f) * sub;
            float pm = r->p0[m] + dp[m] * t, pw = r->p0[w] + dp[w] * t;
            __m256 q[3];
            q[u] = ADD(p0u, MUL(SPLAT(dp[u]), SPLAT(t)));
            q[m] = SPLAT(pm);
            q[w] = SPLAT(pw);
            vec3 p = {q[0], q[1], q[2]};
            __m256 inbox = _mm256_and_ps(_mm256_and_ps(GE(p.x, zero), GE(p.y, zero)), GE(p.z, zero));
            inbox = _mm256_and_ps(inbox, _mm256_and_ps(_mm256_and_ps(_mm256_cmp_ps(p.x, SPLAT(hi[0]), _CMP_LE_OQ),
                                                                     _mm256_cmp_ps(p.y, SPLAT(hi[1]), _CMP_LE_OQ)),
                                                       _mm256_cmp_ps(p.z, SPLAT(hi[2]), _CMP_LE_OQ)));
            __m256i live = _mm256_and_si256(marching, _mm256_castps_si256(_mm256_or_ps(inside, inbox)));
            int lm = _mm256_movemask_ps(_mm256_castsi256_ps(live));
            lm &= ~empty_cells(mc, p, live);
            if (!lm) continue;
            count += __builtin_popcount((unsigned)lm);
            /* the value: lanes inside the gradient's interior by gathers,
             * the others (near the border) by the scalar sampler */
            const __m256 in = interior(s, p);
            const int border = lm & ~_mm256_movemask_ps(in);
            cell8 cq;
            __m256 value = fn->value(s, p, _mm256_and_ps(in, _mm256_castsi256_ps(live)), 0, &cq);
            if (border) {
                float v[LANES], px[LANES], py[LANES], pz[LANES];
                _mm256_storeu_ps(v, value);
                _mm256_storeu_ps(px, p.x); _mm256_storeu_ps(py, p.y); _mm256_storeu_ps(pz, p.z);
                for (int j = 0; j < LANES; j++)
                    if (border >> j & 1) v[j] = s->sample(s, px[j], py[j], pz[j]);
                value = _mm256_loadu_ps(v);
            }
            lut_pos lp = lut_pos8(&fr->lut, value);
            __m256 sigma = classify_sigma(&fr->lut, &lp);
            /* tau += sigma sub where a sample was taken (+0 elsewhere: exact) */
            const __m256 taken = _mm256_castsi256_ps(_mm256_cmpgt_epi32(
                _mm256_and_si256(_mm256_set1_epi32(lm), _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128)), _mm256_setzero_si256()));
            tau = ADD(tau, _mm256_and_ps(MUL(sigma, SPLAT(sub)), taken));
        }
        float Tv[LANES], tv[LANES];
        _mm256_storeu_ps(Tv, T);
        _mm256_storeu_ps(tv, tau);
        float *out = r->out + i0 * stride_u;
        for (int j = 0; j < nl; j++, out += stride_u) out[0] = tv[j] == 0.f ? Tv[j] : Tv[j] * expf(-tv[j]);
    }
    return count;
}

#else /* no AVX2 in this compiler or on this architecture: never called */

int64_t umbra_sweep_row_avx2(const umbra_sweep *sw, const umbra_sweep_row *r)
{
    (void)sw; (void)r;
    return 0;
}

#endif
