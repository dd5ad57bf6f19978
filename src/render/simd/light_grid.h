/* light_grid.h -- vector lookups of the light grid, the twins of
 * render/frame/light_grid.h's um_light_grid_lookup and transmittance.c's
 * um_light_volume_at (the light the ray caster's samples get). */
#ifndef UMBRA_SIMD_LIGHT_GRID_H
#define UMBRA_SIMD_LIGHT_GRID_H

#include "render/simd/sample.h"
#include "render/frame/light_grid.h"
#include "render/frame/transmittance.h"
#include "render/simd/classify.h"
#include "render/simd/labels.h"

/* ---- the light grid ---- */

/* The trilinear light of the grid's nodes b (the first channel's offset)
 * with fractions f, at the lanes in `m` (the others read nothing and get
 * 1), as um_light_grid_lookup. */
ALWAYS_INLINE void light_trilinear(const um_light_grid *g, VI b, const VF f[3], VM m, VF T[3])
{
    const int32_t nc = g->channels;
    const int32_t sx = g->n[0] > 1 ? (int32_t)g->stride[0] : 0,
                  sy = g->n[1] > 1 ? (int32_t)g->stride[1] : 0,
                  sz = g->n[2] > 1 ? (int32_t)g->stride[2] : 0;
    for (int c = 0; c < nc; c++) {
        VF p000, p100, p010, p110, p001, p101, p011, p111;
        /* Neighbours side by side (along x, or along y in a grid laid out
         * y fastest): one 32-bit gather reads both 16-bit values (the
         * grid has 8 bytes of padding after its last value). */
#define PAIR(off, a, b) do { const VI w_ = GATHER_I(g->T, IADD(b0, ISPLAT(off)), m, 2); \
                             a = MUL(U16_AT(w_, 0), unit); b = MUL(U16_AT(w_, 1), unit); } while (0)
#define AT(off) MUL(U16_AT(GATHER_I(g->T, IADD(b0, ISPLAT(off)), m, 2), 0), unit)
        const VI b0 = IADD(b, ISPLAT(c));
        const VF unit = SPLAT(1.f / 65535.f);
        if (sx == 1) {
            PAIR(0, p000, p100); PAIR(sy, p010, p110); PAIR(sz, p001, p101); PAIR(sz + sy, p011, p111);
        } else if (sy == 1) {
            PAIR(0, p000, p010); PAIR(sx, p100, p110); PAIR(sz, p001, p011); PAIR(sz + sx, p101, p111);
        } else {
            p000 = AT(0); p100 = AT(sx); p010 = AT(sy); p110 = AT(sy + sx);
            p001 = AT(sz); p101 = AT(sz + sx); p011 = AT(sz + sy); p111 = AT(sz + sy + sx);
        }
#undef AT
#undef PAIR
        VF c00 = ADD(p000, MUL(f[0], SUB(p100, p000))), c10 = ADD(p010, MUL(f[0], SUB(p110, p010)));
        VF c01 = ADD(p001, MUL(f[0], SUB(p101, p001))), c11 = ADD(p011, MUL(f[0], SUB(p111, p011)));
        VF c0 = ADD(c00, MUL(f[1], SUB(c10, c00))), c1 = ADD(c01, MUL(f[1], SUB(c11, c01)));
        T[c] = SELECT(m, ADD(c0, MUL(f[2], SUB(c1, c0))), SPLAT(1.f));
    }
    if (nc == 1) T[1] = T[2] = T[0];
}

/* um_light_grid_lookup at the lanes in `m`, the same arithmetic. Only
 * the visible lanes read: the grid can be far larger than the caches, and
 * a gather of lanes that contribute nothing still misses them. */
ALWAYS_INLINE void light_lookup_v(const um_light_grid *g, vec3 p, VM m, VF T[3])
{
    const VF q[3] = {MUL(p.x, SPLAT(g->to_grid[0])), MUL(p.y, SPLAT(g->to_grid[1])), MUL(p.z, SPLAT(g->to_grid[2]))};
    VI i[3];
    VF f[3];
    for (int a = 0; a < 3; a++) {
        i[a] = IMAX(IMIN(CVTT(q[a]), ISPLAT((int32_t)(g->n[a] - 2))), IZERO());
        f[a] = g->n[a] > 1 ? SUB(q[a], CVT(i[a])) : FZERO();
    }
    /* Offsets within the stored box (org: 0, or a brick's node box). */
    for (int a = 0; a < 3; a++) i[a] = IADD(i[a], ISPLAT((int32_t)-g->org[a]));
    const VI b = IADD(IMUL(i[0], ISPLAT((int32_t)g->stride[0])),
                      IADD(IMUL(i[1], ISPLAT((int32_t)g->stride[1])), IMUL(i[2], ISPLAT((int32_t)g->stride[2]))));
    light_trilinear(g, b, f, m, T);
}

/* The optical depth of the light march's pieces of length sub centred at
 * P + walk t (P in the whole box's coordinates; clamped into the box of
 * hi; a brick's offset taken off for sampling) at the lanes of m, +0 in
 * the others: um_light_volume_at's step, op for op. */
ALWAYS_INLINE VF light_march_step(umbra_type type, const um_frame *fr, const VF P[3], VF t, VF sub, const float *hi,
                                  VM m)
{
    const um_sampler *s = &fr->smp;
    const um_light_grid *g = fr->grid;
    const vec3 qw = {clamp_to(ADD(P[0], MUL(SPLAT(g->walk[0]), t)), hi[0]),
                     clamp_to(ADD(P[1], MUL(SPLAT(g->walk[1]), t)), hi[1]),
                     clamp_to(ADD(P[2], MUL(SPLAT(g->walk[2]), t)), hi[2])};
    const vec3 q = fr->brick.on ? (vec3){SUB(qw.x, SPLAT(fr->brick.off[0])), SUB(qw.y, SPLAT(fr->brick.off[1])),
                                         SUB(qw.z, SPLAT(fr->brick.off[2]))}
                                : qw;
    const VM in = M_AND(value_readable(s, q), m);
    const int border = M_BITS(m) & ~M_BITS(in);
    cellv cq;
    const VF value = value_border_lanes(s, value_typed(type, s, q, in, 0, &cq, 0), q, border);
    lut_pos lp = lut_pos_of(&fr->lut, value);
    VF sigma = classify_sigma(&fr->lut, &lp);
    if (fr->labels) sigma = label_sigma_lanes(fr, q, M_BITS(m), sigma);   /* um_medium_sigma's sum */
    VF dtau = MUL(sigma, sub);
    if (fr->light_cut) dtau = ZERO_UNLESS(M_FROM_BITS(ALL_LANES & ~removed_v(fr, qw)), dtau);   /* +0: exact */
    return dtau;
}

/* um_light_volume_at (transmittance.c) at the lanes in `m`, the same
 * arithmetic: the grid read `reach` nearer the light, times the
 * attenuation of the segment between, marched. Chromatic grids, and
 * grids too large for int32 gathers, go lane by lane to the scalar
 * function. A brick render's march and lookup run in the whole box's
 * coordinates (p + off, exact: brick.c), its samples back in the brick's,
 * as in the scalar function. Lanes outside m get 1. */
ALWAYS_INLINE void grid_light_v(umbra_type type, const um_frame *fr, vec3 p, VM m, VF T[3])
{
    const um_light_grid *g = fr->grid;
    if (g->channels != 1 || !um_light_grid_fits_int32(g)) {
        float px[W], py[W], pz[W], t[3][W];
        STOREU(px, p.x); STOREU(py, p.y); STOREU(pz, p.z);
        const int mb = M_BITS(m);
        for (int j = 0; j < W; j++) {
            float q[3] = {px[j], py[j], pz[j]}, tj[3] = {1.f, 1.f, 1.f};
            if (mb >> j & 1) um_light_volume_at(fr, q, tj);
            t[0][j] = tj[0]; t[1][j] = tj[1]; t[2][j] = tj[2];
        }
        for (int c = 0; c < 3; c++) T[c] = LOADU(t[c]);
        return;
    }
    const um_sampler *s = &fr->smp;
    const int brick = fr->brick.on;
    const float *hi = brick ? fr->brick.hi : s->hi;
    VF P[3] = {p.x, p.y, p.z};
    if (brick)
        for (int a = 0; a < 3; a++) P[a] = ADD(P[a], SPLAT(fr->brick.off[a]));
    VF tmax = SPLAT(INFINITY);
    for (int a = 0; a < 3; a++) {
        if (g->walk[a] == 0.f) continue;
        const VF e = g->walk[a] > 0.f ? MUL(SUB(SPLAT(hi[a]), P[a]), SPLAT(g->exit_scale[a]))
                                      : MUL(P[a], SPLAT(g->exit_scale[a]));
        tmax = SELECT(LT(e, tmax), e, tmax);
    }
    const VM reach = GT(tmax, SPLAT(g->reach));         /* not cut at the box */
    const VF len = SELECT(reach, SPLAT(g->reach), tmax), sub = DIV(len, SPLAT((float)g->nreach));
    VF tau = FZERO();
    for (int k = 0; k < g->nreach; k++)
        tau = ADD(tau, light_march_step(type, fr, P, MUL(SPLAT((float)k + 0.5f), sub), sub, hi, m));
    vec3 q = {clamp_to(ADD(P[0], MUL(SPLAT(g->walk[0]), len)), hi[0]),
              clamp_to(ADD(P[1], MUL(SPLAT(g->walk[1]), len)), hi[1]),
              clamp_to(ADD(P[2], MUL(SPLAT(g->walk[2]), len)), hi[2])};
    VF L[3];
    light_lookup_v(g, q, M_AND(m, reach), L);
    float l0[W], tv[W];
    STOREU(l0, L[0]);
    STOREU(tv, tau);
    /* exp only where it changes something: e^-0 is 1 exactly */
    for (unsigned mt = (unsigned)M_BITS(M_AND(m, GT(tau, FZERO()))); mt; mt &= mt - 1) {
        const int j = __builtin_ctz(mt);
        l0[j] = l0[j] * expf(-tv[j]);
    }
    T[0] = T[1] = T[2] = SELECT(m, LOADU(l0), SPLAT(1.f));
}

/* um_light_volume_at at one point (p) of a one-channel grid, the march's
 * samples in the lanes, W at a time: a few lookups (a ray's last samples
 * before opaque labels stop it) go one after another at full width instead
 * of in a vector of mostly idle lanes or one sample at a time. The same
 * arithmetic as the scalar function, the optical depth summed in its
 * order. */
ALWAYS_INLINE float point_light_v(umbra_type type, const um_frame *fr, const float p_in[3])
{
    const um_light_grid *g = fr->grid;
    float p[3], len, sub, tau = 0.f, dt[W], L[3];
    const int cut = um_light_segment(fr, p_in, p, &len, &sub);
    const VF P[3] = {SPLAT(p[0]), SPLAT(p[1]), SPLAT(p[2])};
    const float *hi = fr->brick.on ? fr->brick.hi : fr->smp.hi;
    for (int k0 = 0; k0 < g->nreach; k0 += W) {
        const int n = g->nreach - k0 < W ? g->nreach - k0 : W;
        const VF t = MUL(ADD(CVT(IADD(ISPLAT(k0), IOTA())), SPLAT(0.5f)), SPLAT(sub));
        STOREU(dt, light_march_step(type, fr, P, t, SPLAT(sub), hi, M_FROM_BITS((int)((1u << n) - 1))));
        for (int j = 0; j < n; j++) tau += dt[j];
    }
    um_light_far(fr, p, len, cut, L);
    return L[0] * expf(-tau);
}

/* The light of the visible lanes: a few (the common case where labels
 * are opaque: a ray's last samples) one after another, each lookup's march
 * in the lanes (point_light_v; chromatic grids by the scalar lookup); more
 * by grid_light_v (which adds the labels). The same values either way. */
ALWAYS_INLINE void label_light(umbra_type type, const um_frame *fr, vec3 p, int visible, VF T[3])
{
    if (__builtin_popcount((unsigned)visible) * 4 > W) {
        grid_light_v(type, fr, p, M_FROM_BITS(visible), T);
        return;
    }
    float px[W], py[W], pz[W], t[3][W];
    STOREU(px, p.x); STOREU(py, p.y); STOREU(pz, p.z);
    for (int j = 0; j < W; j++) t[0][j] = t[1][j] = t[2][j] = 1.f;
    const int one = fr->grid->channels == 1;
    for (unsigned m = (unsigned)visible; m; m &= m - 1) {
        const int j = __builtin_ctz(m);
        const float q[3] = {px[j], py[j], pz[j]};
        if (one) {
            t[0][j] = t[1][j] = t[2][j] = point_light_v(type, fr, q);
            continue;
        }
        float tj[3];
        um_light_volume_at(fr, q, tj);
        t[0][j] = tj[0]; t[1][j] = tj[1]; t[2][j] = tj[2];
    }
    for (int c = 0; c < 3; c++) T[c] = LOADU(t[c]);
}

#endif
