/* sweep_simd.h -- the light grid sweep's vector rows, W neighbouring nodes:
 * the twin of light_volume.c's sweep_row. */
#ifndef UMBRA_SWEEP_SIMD_H
#define UMBRA_SWEEP_SIMD_H

#include "render/lightvol/light_volume.h"
#include "render/simd/classify.h"
#include "render/simd/labels.h"

/* ---- the light grid's sweep ---- */

/* W consecutive 16-bit values as floats (exact). */
static inline VF load_u16(const uint16_t *p)
{
#if SIMD_WIDTH == 8
    return CVT(_mm256_cvtepu16_epi32(_mm_loadu_si128((const __m128i *)(const void *)p)));
#else
    return CVT(_mm512_cvtepu16_epi32(_mm256_loadu_si256((const __m256i *)(const void *)p)));
#endif
}

/* Layer prev read bilinearly at the lanes' nodes iu = i0 + lane, as
 * sweep_row reads it; 1 where the point is off the grid (lanes not in
 * `ok`). Rows r0 and r1 start at the stored box's first node along u. */
static VF prev_light(const um_sweep *sw, const um_sweep_row *r, int32_t i0, VI iu, VM ok)
{
    const int32_t stride_u = (int32_t)sw->g->stride[sw->u], su = (int32_t)r->su;
    const int32_t shift = (int32_t)(sw->off_u - sw->g->org[sw->u]);
    const VF fu = SPLAT(sw->fu), fw = SPLAT(sw->fw);
    VI idx = IMUL(IADD(iu, ISPLAT(shift)), ISPLAT(stride_u)), idx1 = IADD(idx, ISPLAT(su));
    const VF unit = SPLAT(1.f / 65535.f);
    VF a, as, b, bs;
    if (stride_u == 1 && (su == 0 || su == 1) && M_BITS(ok) == ALL_LANES) {
        /* W nodes side by side, all on the grid (most rows): loads */
        const int32_t at = i0 + shift;
        a = MUL(load_u16(r->r0 + at), unit); as = MUL(load_u16(r->r0 + at + su), unit);
        b = MUL(load_u16(r->r1 + at), unit); bs = MUL(load_u16(r->r1 + at + su), unit);
    } else if (su == 1) {     /* the two nodes side by side: one 32-bit gather reads both */
        const VI wa = GATHER_I(r->r0, idx, ok, 2), wb = GATHER_I(r->r1, idx, ok, 2);
        a = MUL(U16_AT(wa, 0), unit); as = MUL(U16_AT(wa, 1), unit);
        b = MUL(U16_AT(wb, 0), unit); bs = MUL(U16_AT(wb, 1), unit);
    } else if (su == 0) {     /* one node: the bilinear read weighs it twice */
        a = as = MUL(U16_AT(GATHER_I(r->r0, idx, ok, 2), 0), unit);
        b = bs = MUL(U16_AT(GATHER_I(r->r1, idx, ok, 2), 0), unit);
    } else {
        a = MUL(U16_AT(GATHER_I(r->r0, idx, ok, 2), 0), unit); as = MUL(U16_AT(GATHER_I(r->r0, idx1, ok, 2), 0), unit);
        b = MUL(U16_AT(GATHER_I(r->r1, idx, ok, 2), 0), unit); bs = MUL(U16_AT(GATHER_I(r->r1, idx1, ok, 2), 0), unit);
    }
    VF a0 = ADD(MUL(SUB(SPLAT(1.f), fu), a), MUL(fu, as));
    VF a1 = ADD(MUL(SUB(SPLAT(1.f), fu), b), MUL(fu, bs));
    VF T = ADD(MUL(SUB(SPLAT(1.f), fw), a0), MUL(fw, a1));
    return SELECT(ok, T, SPLAT(1.f));
}

/* The row's nodes ulo .. uhi - 1, W at a time, as light_volume.c's
 * sweep_row: each marches its own segment, the W in step, substep by
 * substep. The segments run in the box of sw->hi and are sampled at
 * their points minus sw->off (0, or a brick's offset: exact, brick.c). */
ALWAYS_INLINE int64_t sweep_row_typed(umbra_type type, const um_sweep *sw, const um_sweep_row *r)
{
    const um_frame *fr = sw->fr;
    const um_sampler *s = &fr->smp;
    const um_macrocells *mc = fr->mc;
    const int m = sw->m, u = sw->u, w = sw->w, nsub = sw->nsub;
    const int64_t nu = sw->g->n[u], stride_u = sw->g->stride[u];
    const float seg = sw->seg, sub = seg / (float)nsub, from_u = sw->from_grid[u];
    const float *dp = sw->dp, *hi = sw->hi, *off = sw->off;
    int64_t count = 0;

    for (int64_t i0 = sw->ulo; i0 < sw->uhi; i0 += W) {
        const int nl = sw->uhi - i0 < W ? (int)(sw->uhi - i0) : W;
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
        const VI c0 = cells_of(mc, SUB(p0u, SPLAT(off[u])), u);
        VI k0 = IADD(ISPLAT((int32_t)r->crow0), IMUL(c0, ISPLAT((int32_t)r->cstride_u)));
        VI k1 = IADD(ISPLAT((int32_t)r->crow1), IMUL(cells_of(mc, SUB(p1u, SPLAT(off[u])), u), ISPLAT((int32_t)r->cstride_u)));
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
            int lm = M_BITS(live);
            if (fr->light_cut) lm &= ~removed_v(fr, p);    /* --clip-shadows cut */
            if (!lm) continue;
            /* the live lanes' points lie in the box; only their u differs */
            p = (vec3){SUB(p.x, SPLAT(off[0])), SUB(p.y, SPLAT(off[1])), SUB(p.z, SPLAT(off[2]))};
            const VF qu = u == 0 ? p.x : u == 1 ? p.y : p.z;
            const int64_t crow = um_macrocell_coord(mc, r->p0[m] + dp[m] * t - off[m], m) * r->cstride_m +
                                 um_macrocell_coord(mc, r->p0[w] + dp[w] * t - off[w], w) * r->cstride_w;
            const VI e = row_cell_bytes(mc, crow, r->cstride_u, cells_of(mc, qu, u), M_FROM_BITS(lm));
            lm &= M_BITS(IEQ(e, IZERO()));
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
            const VF value = value_border_lanes(s, value_typed(type, s, p, read, 0, &cq, u == 0), p, border);
            lut_pos lp = lut_pos_of(&fr->lut, value);
            VF sigma = classify_sigma(&fr->lut, &lp);
            if (fr->labels) sigma = label_sigma_lanes(fr, p, lm, sigma);   /* the label cells (labels.h) */
            /* tau += sigma sub where a sample was taken (+0 elsewhere: exact) */
            tau = ADD(tau, ZERO_UNLESS(M_FROM_BITS(lm), MUL(sigma, SPLAT(sub))));
        }
        float Tv[W], tv[W];
        STOREU(Tv, T);
        STOREU(tv, tau);
        uint16_t *out = r->out + (i0 - sw->ulo) * stride_u;
        for (int j = 0; j < nl; j++, out += stride_u) out[0] = um_light_q16(tv[j] == 0.f ? Tv[j] : Tv[j] * expf(-tv[j]));
    }
    return count;
}

static int64_t sweep_row(const um_sweep *sw, const um_sweep_row *r)
{
    BY_TYPE(sw->fr->vol->type, RETURN_IT, sweep_row_typed, sw, r)
}

#endif
