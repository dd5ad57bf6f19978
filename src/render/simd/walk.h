/* walk.h -- the macrocells' DDA for W parallel rays, the twin of
 * render/skip/macrocell.c's walk. */
#ifndef UMBRA_SIMD_WALK_H
#define UMBRA_SIMD_WALK_H

#include "render/simd/sample.h"
#include "render/skip/macrocell.h"

/* ---- the macrocells' DDA ---- */

/* macrocell.c's walk (runs mode) for W rays in W lanes, each lane the
 * scalar loop's arithmetic step for step; a run's end stays in a register
 * while the run is open. */
static void walk_lanes(const um_macrocells *mc, const float step[3], const float *bx, const float *by, const float *bz,
                       const float *t0, const float *t1, int n, int max_runs, float *ta, float *tb, int *nruns)
{
    const float S = (float)(1 << UM_CELL_SHIFT);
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
                if (nr[j] == max_runs) um_macrocell_merge_closest(ta + j * max_runs, tb + j * max_runs, &nr[j]);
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

static void walk_runs(const um_macrocells *mc, const float step[3], const float *bx, const float *by,
                      const float *bz, const float *t0, const float *t1, int n, int max_runs, float *ta, float *tb,
                      int *nruns)
{
    for (int j0 = 0; j0 < n; j0 += W)
        walk_lanes(mc, step, bx + j0, by + j0, bz + j0, t0 + j0, t1 + j0, n - j0 < W ? n - j0 : W, max_runs,
                   ta + j0 * max_runs, tb + j0 * max_runs, nruns + j0);
}

#endif
