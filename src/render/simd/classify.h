/* classify.h -- vector classification through the TF table (the twin of
 * render/core/classify.h's lookups) and the empty-cell tests of skip/. */
#ifndef UMBRA_SIMD_CLASSIFY_H
#define UMBRA_SIMD_CLASSIFY_H

#include "render/simd/sample.h"
#include "render/frame/frame.h"
#include "render/skip/macrocell.h"

/* ---- classification ---- */

/* Where the values fall in the table, as um_lut_pos. */
typedef struct { VI i; VF f, g; } lut_pos;

static inline lut_pos lut_pos_of(const um_lut *lut, VF s)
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

/* Extinction, as um_lut_lookup. */
static inline VF classify_sigma(const um_lut *lut, const lut_pos *q)
{
    VF s0, s1;
    gather_pairs(lut->sigma, q->i, M_ALL(), &s0, &s1);
    return ADD(MUL(s0, q->g), MUL(s1, q->f));
}

typedef struct { VF r, g, b, alpha; } classes;

/* Opacity, as um_lut_lookup. */
static inline VF classify_alpha(const um_lut *lut, const lut_pos *q)
{
    VF a0, a1;
    gather_pairs(lut->alpha, q->i, M_ALL(), &a0, &a1);
    return ADD(MUL(a0, q->g), MUL(a1, q->f));
}

/* Colour, as um_lut_lookup. Entries i and i+1 are six floats side by
 * side (r g b r g b): three pair gathers read them. */
ALWAYS_INLINE void classify_colour(const um_lut *lut, const lut_pos *q, classes *c)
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
 * um_macrocell_index chooses it. */
static inline VI cells_of(const um_macrocells *mc, VF x, int a)
{
    return ISRL(IMIN(CVTT(x), ISPLAT((int32_t)mc->imax[a])), UM_CELL_SHIFT);
}

/* Bit j set where lane j's point lies in an empty cell, the cell chosen
 * as um_macrocell_index chooses it; only lanes in `live` are looked at
 * (their points inside the volume), the others read as empty. */
static inline int empty_cells(const um_macrocells *mc, vec3 p, VM live)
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
 * rows) by blends, more by a permute of a small table (a table written
 * lane by lane and then read as a vector waits for its stores to retire). */
static inline VI row_cell_bytes(const um_macrocells *mc, int64_t crow, int64_t cstride, VI c, VM live)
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
ALWAYS_INLINE int sample_classify(umbra_type type, const um_frame *fr, vec3 p, int n, int want, VF *value,
                                  vec3 *grad, classes *c, cellv *cell)
{
    const int want_grad = want == WANT_GRADIENT;
    const um_sampler *s = &fr->smp;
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
            um_sampler_gradient(s, px[j], py[j], pz[j], g);
            gx[j] = g[0]; gy[j] = g[1]; gz[j] = g[2];
        }
        *grad = (vec3){LOADU(gx), LOADU(gy), LOADU(gz)};
    }
    return visible;
}

/* um_frame_removed (frame.h) for W points, op for op: the lanes whose
 * point the clipping planes remove. */
ALWAYS_INLINE int removed_v(const um_frame *fr, vec3 p)
{
    VM r = M_NONE();
    for (int i = 0; i < fr->nplanes; i++) {
        const double *m = fr->planes[i];
        const VF d = ADD(ADD(MUL(SPLAT((float)m[0]), p.x), MUL(SPLAT((float)m[1]), p.y)), MUL(SPLAT((float)m[2]), p.z));
        r = M_OR(r, GT(d, SPLAT((float)m[3])));
    }
    return M_BITS(r);
}

#endif
