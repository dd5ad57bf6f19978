/* labels.h -- the label map in the vector kernels: the twin of
 * frame/medium.h's two-media sample for the ray caster's march and the
 * light grid's sweep rows.
 *
 * Per 8^3 macrocell um_frame.media says which media a sample there may
 * read. Lanes in cells of the TF alone keep the vector TF class (exactly
 * what um_medium_class computes there); the lanes of the other cells take
 * the scalar medium functions at the same points, so every lane's class,
 * gradient and light are the scalar code's and images stay bit-identical.
 * The label cells are where the overlay costs: there the scalar label
 * sample runs (label_field.h, with its per-cell shortcut), elsewhere the
 * vector code. */
#ifndef UMBRA_SIMD_LABELS_H
#define UMBRA_SIMD_LABELS_H

#include "render/simd/classify.h"
#include "render/frame/medium.h"
#include "render/frame/transmittance.h"

/* The UM_MEDIUM_ bits of the lanes' cells (um_medium_at's cell) in the
 * lanes of `live`, 0 elsewhere. fr->media has 3 bytes to spare (render.c). */
static inline VI media_of(const um_frame *fr, vec3 p, VM live)
{
    const um_macrocells *mc = fr->mc;
    const VI cx = cells_of(mc, p.x, 0), cy = cells_of(mc, p.y, 1), cz = cells_of(mc, p.z, 2);
    const VI idx = IADD(cx, IMUL(ISPLAT((int32_t)mc->n[0]), IADD(cy, IMUL(ISPLAT((int32_t)mc->n[1]), cz))));
    return IAND(GATHER_I(fr->media, idx, live, 1), ISPLAT(0xff));
}

#if SIMD_WIDTH == 8
#define ISRLV(a, n) _mm256_srlv_epi32(a, n)
#else
#define ISRLV(a, n) _mm512_srlv_epi32(a, n)
#endif

/* The lanes of `lanes` at whose cell (um_label_corners' cell) some
 * corner's label has extinction: the bit of the cell's first corner in
 * L->touch (label_cells.h). Elsewhere the labels add nothing (F = 0:
 * um_label_sample gives 0), and most samples of a label cell lie there:
 * the background's voxels, labels the table leaves clear. */
static inline int label_touch_lanes(const um_label_field *L, vec3 p, int lanes)
{
    if (!lanes) return 0;
    const VM live = M_FROM_BITS(lanes);
    const VI i = IMIN(CVTT(p.x), ISPLAT((int32_t)L->imax[0])), j = IMIN(CVTT(p.y), ISPLAT((int32_t)L->imax[1]));
    const VI k = IMIN(CVTT(p.z), ISPLAT((int32_t)L->imax[2]));
    const VI at = IADD(i, IADD(IMUL(j, ISPLAT((int32_t)L->stride[1])), IMUL(k, ISPLAT((int32_t)L->stride[2]))));
    const VI word = GATHER_I(L->touch, ISRL(at, 5), live, 4);
    const VI bit = IAND(ISRLV(word, IAND(at, ISPLAT(31))), ISPLAT(1));
    return M_BITS(M_AND(IGT(bit, IZERO()), live)) & lanes;
}

/* The lanes of `lanes` by their cells' media (um_frame.media): *media,
 * the lanes' media; *no_tf, the lanes whose cell holds something besides
 * the TF but lacks the TF; returns the touched lanes, whose cell holds
 * labels with a visible corner (label_touch_lanes): only there the labels
 * add anything. */
static inline int label_cells_lanes(const um_frame *fr, vec3 p, int lanes, VI *media, int *no_tf)
{
    const VM live = M_FROM_BITS(lanes);
    *media = media_of(fr, p, live);
    const int other = M_BITS(M_ANDNOT(live, IEQ(*media, ISPLAT(UM_MEDIUM_TF)))) & lanes;
    *no_tf = 0;
    if (!other) return 0;                  /* cells of the TF alone (the usual case) */
    *no_tf = other & ~M_BITS(IGT(IAND(*media, ISPLAT(UM_MEDIUM_TF)), IZERO()));
    const int lab = M_BITS(IGT(IAND(*media, ISPLAT(UM_MEDIUM_LABELS)), IZERO()));
    return label_touch_lanes(fr->labels, p, other & lab);
}

/* The visible lanes up to and with the one whose sample stops the ray
 * (the compositing's chain from tr: tr *= 1 - alpha, until tr <= tr_stop):
 * those after it are never composited, so their light (the light
 * lookup's march reads the labels lane by lane) is not needed. */
static inline int stopped_lanes(int visible, VF alpha, float tr, float tr_stop)
{
    if (!visible) return 0;
    float a[W];
    STOREU(a, alpha);
    for (unsigned m = (unsigned)visible; m; m &= m - 1) {
        const int j = __builtin_ctz(m);
        tr *= 1.f - a[j];
        if (tr <= tr_stop) return visible & (int)((2u << j) - 1);
    }
    return visible;
}

/* um_medium_class at point p of a lane whose cell (media m) holds labels
 * with a visible corner (label_touch_lanes), its TF part from the lanes:
 * in, *sigma, *alpha and *r, *g, *b are the TF's class there; out, the
 * sample's (the TF's where the cell has it, else none, plus the labels'),
 * *lead the medium that shades it. */
static inline void label_lane(const um_frame *fr, const um_label_field *L, const float p[3], int m, float *sigma,
                              float *alpha, float *r, float *g, float *b, int32_t *lead)
{
    float st = 0.f, rgb[3] = {0.f, 0.f, 0.f}, a = 0.f;
    if (m & UM_MEDIUM_TF) { st = *sigma; a = *alpha; rgb[0] = *r; rgb[1] = *g; rgb[2] = *b; }
    float s = st;
    *lead = UM_LEAD_TF;
    if (!(st > 0.f)) st = 0.f;
    float q[4];
    um_label_sample(L, p, q);
    if (q[0] > 0.f) {
        float sum = st, w[3] = {st * rgb[0], st * rgb[1], st * rgb[2]};
        sum += q[0];
        for (int k = 0; k < 3; k++) w[k] += q[1 + k];
        if (q[0] >= st) *lead = UM_LEAD_LABELS;
        for (int k = 0; k < 3; k++) rgb[k] = w[k] / sum;
        s = sum;
        a = um_alpha_for(sum, fr->lut.d);
    }
    *sigma = s; *alpha = a; *r = rgb[0]; *g = rgb[1]; *b = rgb[2];
}

/* A chunk's lanes spilled for label_lane: the points, the class (the
 * TF's colour, the lanes' alpha and extinction), the media, and each
 * lane's leading medium (label_lane's output). */
typedef struct {
    float px[W], py[W], pz[W], a[W], r[W], g[W], b[W], sig[W];
    int32_t md[W], lead[W];
} label_spill;

static inline void label_spill_in(label_spill *s, vec3 p, VF alpha, const classes *tf, VF sigma, VI media)
{
    STOREU(s->px, p.x); STOREU(s->py, p.y); STOREU(s->pz, p.z);
    STOREU(s->a, alpha); STOREU(s->r, tf->r); STOREU(s->g, tf->g); STOREU(s->b, tf->b);
    STOREU(s->sig, sigma);
    STOREU_I(s->md, media);
}

/* um_medium_class at touched lane j (label_lane); returns visible with
 * lane j's bit set where its extinction is positive. */
static inline int label_spill_lane(const um_frame *fr, label_spill *s, int j, int visible)
{
    label_lane(fr, fr->labels, (const float[3]){s->px[j], s->py[j], s->pz[j]}, s->md[j], &s->sig[j], &s->a[j],
               &s->r[j], &s->g[j], &s->b[j], &s->lead[j]);
    return s->sig[j] > 0.f ? visible | 1 << j : visible & ~(1 << j);
}

/* The spilled class back into *c, and with WANT_GRADIENT the lanes of m
 * (label lanes that show) where the labels lead um_label_gradient's
 * gradient into *grad, the other lanes kept (where the TF leads the
 * sample is the TF's to see, sigma > 0, and its gradient the lanes' own). */
static inline void label_spill_out(const um_frame *fr, const label_spill *s, int want, int m, classes *c, vec3 *grad)
{
    c->alpha = LOADU(s->a); c->r = LOADU(s->r); c->g = LOADU(s->g); c->b = LOADU(s->b);
    if (want != WANT_GRADIENT || !m) return;
    float gx[W], gy[W], gz[W];
    STOREU(gx, grad->x); STOREU(gy, grad->y); STOREU(gz, grad->z);
    for (unsigned b = (unsigned)m; b; b &= b - 1) {
        const int j = __builtin_ctz(b);
        if (s->lead[j] != UM_LEAD_LABELS) continue;
        float d[3];
        um_label_gradient(fr->labels, (const float[3]){s->px[j], s->py[j], s->pz[j]}, d);
        gx[j] = d[0]; gy[j] = d[1]; gz[j] = d[2];
    }
    *grad = (vec3){LOADU(gx), LOADU(gy), LOADU(gz)};
}

/* After sample_classify (value: its values): the lanes among the first n
 * whose cell holds labels (or lacks the TF) get um_medium_class's class,
 * the TF's from the vector lookup and the labels' added lane by lane as
 * medium.h adds them (the vector kernels run without channels, colour
 * volumes, 2D TFs and gradient opacity: render.c). The lanes are taken in
 * ray order with the compositing's transmittance (tr, from the ray's):
 * from the one that stops the ray (tr <= tr_stop) on none is composited,
 * so none after it is classified and their visible bits are cleared; with
 * WANT_GRADIENT the visible lanes where the labels lead get their gradient
 * (label_spill_out). Returns the visible lanes (the scalar code's sigma >
 * 0). */
ALWAYS_INLINE int label_lanes(const um_frame *fr, vec3 p, int n, int want, int visible, VF value, float tr,
                              float tr_stop, classes *c, vec3 *grad)
{
    const int need = (1 << n) - 1;
    VI media;
    int no_tf;
    const int touch = label_cells_lanes(fr, p, need, &media, &no_tf);
    /* Where the labels add nothing (no touch), the TF's class where the
     * cell has the TF (the lanes' own), none where it lacks it. */
    no_tf &= ~touch;
    if (no_tf) {
        c->alpha = ZERO_UNLESS(M_FROM_BITS(ALL_LANES & ~no_tf), c->alpha);
        visible &= ~no_tf;
    }
    if (!touch) return stopped_lanes(visible, c->alpha, tr, tr_stop);
    const lut_pos lp = lut_pos_of(&fr->lut, value);
    classes tf;
    classify_colour(&fr->lut, &lp, &tf);
    label_spill s;
    label_spill_in(&s, p, c->alpha, &tf, classify_sigma(&fr->lut, &lp), media);
    /* Only the touched lanes take label_lane (a third of the label
     * cells' lanes in the TotalSegmentator example); the others keep
     * their class (above). Lanes neither touched nor visible add nothing
     * to the chain. */
    int used = n;
    for (unsigned m = (unsigned)((visible | touch) & need); m; m &= m - 1) {
        const int j = __builtin_ctz(m);
        if (touch >> j & 1) visible = label_spill_lane(fr, &s, j, visible);   /* its TF part from the lanes */
        if (visible >> j & 1) {               /* the compositing's chain */
            tr *= 1.f - s.a[j];
            if (tr <= tr_stop) { used = j + 1; break; }
        }
    }
    visible &= (1 << used) - 1;
    label_spill_out(fr, &s, want, touch & visible, c, grad);
    return visible;
}

/* The extinction of the label values v at the lanes of m (others 0): by
 * the visibility bits where every visible value has one extinction
 * (L->one_sigma; values below 32 W, one word per lane), else from the
 * table. The same floats either way. */
static inline VF label_value_sigma(const um_label_field *L, VI v, VM m)
{
    if (L->one_sigma > 0.f && L->nvals <= 32 * W) {
        const VI word = PERMUTE_I(LOADU_I(L->vis), ISRL(v, 5));
        const VI bit = IAND(ISRLV(word, IAND(v, ISPLAT(31))), ISPLAT(1));
        return ZERO_UNLESS(M_AND(m, IGT(bit, IZERO())), SPLAT(L->one_sigma));
    }
    return GATHER_F(L->tab, ISLL(v, 2), m);
}

/* um_label_sigma in the lanes of `lanes` (cells that touch a visible
 * label), +0 in the others, the same arithmetic in the same order. 8- and
 * 16-bit labels whose x neighbours lie side by side: each pair of corners
 * along x by one 32-bit gather (8-bit: from two voxels before the pair,
 * so lanes whose cell starts at voxel 0 or 1 take the scalar function,
 * as do 32-bit labels). Where every lane's cell holds one value (inside
 * the labels, most of the light sweep's samples there) one table gather
 * serves. */
static inline VF label_sigma_v(const um_label_field *L, vec3 p, int lanes)
{
    const VM live = M_FROM_BITS(lanes);
    const VI ix = IMIN(CVTT(p.x), ISPLAT((int32_t)L->imax[0])), iy = IMIN(CVTT(p.y), ISPLAT((int32_t)L->imax[1]));
    const VI iz = IMIN(CVTT(p.z), ISPLAT((int32_t)L->imax[2]));
    const VI at = IADD(ix, IADD(IMUL(iy, ISPLAT((int32_t)L->stride[1])), IMUL(iz, ISPLAT((int32_t)L->stride[2]))));
    const int byte = L->type == UMBRA_UINT8 || L->type == UMBRA_INT8;
    const int pairs = (byte || L->type == UMBRA_UINT16 || L->type == UMBRA_INT16) && L->d[0] == 1;
    const int vec = pairs ? (byte ? M_BITS(M_AND(IGT(at, ISPLAT(1)), live)) & lanes : lanes) : 0;
    float out[W];
    STOREU(out, FZERO());
    if (vec) {
        const VM m = M_FROM_BITS(vec);
        const int32_t d1 = (int32_t)L->d[1], d2 = (int32_t)L->d[2];
        const int32_t off[4] = {0, d1, d2, d2 + d1};
        VI v[8];
        for (int k = 0; k < 4; k++) {
            if (byte) {
                const VI w = GATHER_I(L->data, IADD(at, ISPLAT(off[k] - 2)), m, 1);
                v[2 * k] = IAND(ISRL(w, 16), ISPLAT(0xff));
                v[2 * k + 1] = ISRL(w, 24);
            } else {
                const VI w = GATHER_I(L->data, IADD(at, ISPLAT(off[k])), m, 2);
                v[2 * k] = IAND(w, ISPLAT(0xffff));
                v[2 * k + 1] = ISRL(w, 16);
            }
        }
        VM same = M_ALL();
        for (int k = 1; k < 8; k++) same = M_AND(same, IEQ(v[k], v[0]));
        /* a cell of one value: its entry (where visible) */
        const VF e0 = label_value_sigma(L, v[0], m), one_value = ZERO_UNLESS(GT(e0, FZERO()), e0);
        VF r = one_value;
        if ((M_BITS(same) & vec) != vec) {     /* not every cell of one value, as inside a label */
            VF e[8];
            e[0] = e0;
            for (int k = 1; k < 8; k++) e[k] = label_value_sigma(L, v[k], m);
            const VF fx = SUB(p.x, CVT(ix)), fy = SUB(p.y, CVT(iy)), fz = SUB(p.z, CVT(iz));
            const VF one = SPLAT(1.f), gx = SUB(one, fx), gy = SUB(one, fy), gz = SUB(one, fz);
            const VF a00 = MUL(gy, gz), a10 = MUL(fy, gz), a01 = MUL(gy, fz), a11 = MUL(fy, fz);
            const VF w[8] = {MUL(gx, a00), MUL(fx, a00), MUL(gx, a10), MUL(fx, a10),
                             MUL(gx, a01), MUL(fx, a01), MUL(gx, a11), MUL(fx, a11)};
            VF sum = FZERO(), F = FZERO();
            for (int k = 0; k < 8; k++) {
                const VF wk = ZERO_UNLESS(GT(e[k], FZERO()), w[k]);
                sum = ADD(sum, MUL(wk, e[k]));
                F = ADD(F, wk);
            }
            /* um_label_edge(F) / F where 0 < F < 1 */
            const VF t = MUL(SUB(F, SPLAT(0.4f)), SPLAT(5.f));
            VF edge = MUL(MUL(t, t), SUB(SPLAT(3.f), MUL(SPLAT(2.f), t)));
            edge = SELECT(GE(F, SPLAT(0.6f)), one, ZERO_UNLESS(GT(F, SPLAT(0.4f)), edge));
            const VF scaled = ZERO_UNLESS(GT(F, FZERO()), MUL(sum, DIV(edge, F)));
            r = SELECT(same, one_value, SELECT(LT(F, one), scaled, sum));
        }
        STOREU(out, ZERO_UNLESS(m, r));
    }
    const int rest = lanes & ~vec;
    if (rest) {
        float px[W], py[W], pz[W];
        STOREU(px, p.x); STOREU(py, p.y); STOREU(pz, p.z);
        for (unsigned b = (unsigned)rest; b; b &= b - 1) {
            const int j = __builtin_ctz(b);
            out[j] = um_label_sigma(L, (const float[3]){px[j], py[j], pz[j]});
        }
    }
    return LOADU(out);
}

/* The light passes' extinction (the sweep's rows, the light lookup's
 * near march) at the lanes of lm (sigma: the TF's), as um_medium_sigma:
 * the TF's where the cell has the TF (else 0) plus the labels' where it
 * has labels (and a corner with a visible one: elsewhere theirs is 0). */
static inline VF label_sigma_lanes(const um_frame *fr, vec3 p, int lm, VF sigma)
{
    VI media;
    int no_tf;
    const int touch = label_cells_lanes(fr, p, lm, &media, &no_tf);
    if (no_tf) sigma = ZERO_UNLESS(M_FROM_BITS(ALL_LANES & ~no_tf), sigma);
    if (!touch) return sigma;
    return ADD(sigma, label_sigma_v(fr->labels, p, touch));    /* +0 where not touched: exact */
}

#endif
