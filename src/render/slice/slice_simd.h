/* slice_simd.h -- the slicer's vector kernels: batches of W samples of one
 * slice and rows of W rays of one image or light-buffer row, the twins of
 * render_slice.c's batch_classify, eye_row and light_row. */
#ifndef UMBRA_SLICE_SIMD_H
#define UMBRA_SLICE_SIMD_H

#include "render/slice/slice.h"
#include "render/simd/shade.h"
#include "render/slice/slice_labels_simd.h"

/* ---- the slicer's batches ---- */

ALWAYS_INLINE void batch_classify_typed(umbra_type type, const um_frame *fr, um_batch *b)
{
    vec3 p = {LOADU(b->p[0]), LOADU(b->p[1]), LOADU(b->p[2])};
    VF value;
    vec3 grad;
    classes c;
    const int want = fr->sh.needs_gradient ? WANT_GRADIENT : WANT_COLOUR;
    const int seen = sample_classify(type, fr, p, b->n, want, &value, &grad, &c, NULL);
    const lut_pos lp = lut_pos_of(&fr->lut, value);
    VF sigma = classify_sigma(&fr->lut, &lp);
    if (fr->labels) (void)slice_label_lanes(fr, p, (1 << b->n) - 1, seen, value, want, &c, &grad, &sigma);   /* slice_labels_simd.h */
    STOREU(b->value, value);
    STOREU(b->sigma, sigma);
    STOREU(b->alpha, c.alpha);
    STOREU(b->rgb[0], c.r); STOREU(b->rgb[1], c.g); STOREU(b->rgb[2], c.b);
    STOREU(b->grad[0], grad.x); STOREU(b->grad[1], grad.y); STOREU(b->grad[2], grad.z);
}

static void batch_classify(const um_frame *fr, um_batch *b)
{
    BY_TYPE(fr->vol->type, DO_IT, batch_classify_typed, fr, b)
}

static void batch_shade(const um_frame *fr, const um_view *vw, um_batch *b)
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
static inline int row_chunk(const um_slice_row *r, int32_t q, VI *X, VI *KL)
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
static inline int lanes_in_a_run(const um_slice_row *r, int32_t q, VI X)
{
    return r->n - q >= W && M_BITS(IEQ(X, IADD(ISPLAT(r->x[q]), IOTA()))) == ALL_LANES;
}

/* The samples' points of the lanes `on` (rays on the slice), as
 * render_slice.c's row_point does it: returns the lanes whose segment is
 * whole and whose sample lies in a non-empty cell, their points clamped
 * into the box in p (lanes without one at voxel (1, 1, 1), inside the
 * volume and, where there is one, in the interior the vector sampler
 * reads); *whole gets the lanes whose segment is whole. */
ALWAYS_INLINE int row_points(const um_frame *fr, const um_slice_row *r, int on, VI X, const VF *shift, vec3 *p,
                             int *whole)
{
    const VF fx = CVT(X);
    VF q[3];
    VM in = M_ALL();
    for (int a = 0; a < 3; a++) {
        q[a] = ADD(SPLAT(r->base[a]), MUL(fx, SPLAT(r->du[a])));
        if (shift) q[a] = ADD(q[a], MUL(*shift, SPLAT(r->ds[a])));
        in = M_AND(in, M_AND(GE(SUB(q[a], SPLAT(r->half[a])), FZERO()),
                             LE(ADD(q[a], SPLAT(r->half[a])), SPLAT(r->hi[a]))));
    }
    for (int i = 0; i < r->nplanes; i++) {      /* row_point's plane test, op for op */
        const float *m = r->plane[i];
        const VF d = ADD(ADD(MUL(SPLAT(m[0]), q[0]), MUL(SPLAT(m[1]), q[1])), MUL(SPLAT(m[2]), q[2]));
        in = M_AND(in, LE(d, SPLAT(m[3])));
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
static inline void row_keep(um_slice_row *r, int stay, int whole, int work, VI X, VI KL, int32_t *keep)
{
    const int room = *keep + W <= r->n, clip = stay & ~whole;
    compress_store_i(r->kl + *keep, stay, KL, room);
    *keep += compress_store_i(r->x + *keep, stay, X, room);
    if (clip) r->nclipped += compress_store_i(r->clipped + r->nclipped, clip, X, 1);
    r->samples += __builtin_popcount((unsigned)work);
}

/* render_slice.c's light_row, W texels at a time. */
ALWAYS_INLINE void light_row_typed(umbra_type type, const um_frame *fr, um_light_row *lr)
{
    um_slice_row *r = &lr->r;
    const VF gone = SPLAT(UM_LIGHT_GONE_DEPTH), seg = SPLAT(lr->seg);
    int32_t keep = 0;
    for (int32_t q = 0; q < r->n; q += W) {
        VI X, KL;
        int whole;
        const int on = row_chunk(r, q, &X, &KL);
        /* Light that is gone leaves the list; as in eye_row, the samples
         * do not wait for the gather that tells. A run of neighbouring
         * texels (most chunks) is read and written whole. */
        const int run = lanes_in_a_run(r, q, X);
        float *const Lrun = lr->tau + r->x[q];      /* (row_keep below rewrites the list) */
        VF L = run ? LOADU(Lrun) : GATHER_F(lr->tau, X, M_FROM_BITS(on));
        const int dark = lr->fading ? on & M_BITS(GT(L, gone)) : 0, alive = on & ~dark;
        if (dark) {       /* (see UM_LIGHT_DARK_DEPTH) */
            L = SELECT(M_FROM_BITS(dark), SPLAT(UM_LIGHT_DARK_DEPTH), L);
            if (run) STOREU(Lrun, L);
            else scatter_f(lr->tau, X, dark, L);
        }
        vec3 p;
        const int sampled = row_points(fr, r, on, X, NULL, &p, &whole);
        if (!sampled) {
            row_keep(r, alive, whole, 0, X, KL, &keep);
            continue;
        }
        VF value;
        vec3 grad;
        classes c;
        const int seen = sample_classify(type, fr, p, W, WANT_ALPHA, &value, &grad, &c, NULL);
        const int work = sampled & alive;
        int visible = seen & work;
        row_keep(r, alive, whole, work, X, KL, &keep);
        VF sigma_l = FZERO();
        if (fr->labels) visible = slice_label_sigma(fr, p, work, value, &sigma_l);   /* slice_labels_simd.h */
        if (!visible) continue;
        const lut_pos lp = lut_pos_of(&fr->lut, value);
        const VF dimmed = ADD(L, MUL(fr->labels ? sigma_l : classify_sigma(&fr->lut, &lp), seg));
        if (run) STOREU(Lrun, SELECT(M_FROM_BITS(visible), dimmed, L));
        else scatter_f(lr->tau, X, visible, dimmed);
    }
    r->n = keep;
}

static void light_row(const um_frame *fr, um_light_row *lr)
{
    BY_TYPE(fr->vol->type, DO_IT, light_row_typed, fr, lr)
}

/* slice.h's um_own_light_path and um_exp_neg, W lanes at a time. */
static inline VF own_light_path_v(const um_own_light *o, vec3 p)
{
    VF t = SUB(SPLAT(o->top), ADD(ADD(MUL(SPLAT(o->tops[0]), p.x), MUL(SPLAT(o->tops[1]), p.y)),
                                  MUL(SPLAT(o->tops[2]), p.z)));
    const VF e0 = MUL(SUB(SPLAT(o->exit[0]), p.x), SPLAT(o->inv[0]));
    const VF e1 = MUL(SUB(SPLAT(o->exit[1]), p.y), SPLAT(o->inv[1]));
    const VF e2 = MUL(SUB(SPLAT(o->exit[2]), p.z), SPLAT(o->inv[2]));
    t = SELECT(LT(e0, t), e0, t);
    t = SELECT(LT(e1, t), e1, t);
    return SELECT(LT(e2, t), e2, t);
}

static inline VF exp_neg_v(VF x)
{
    VF t = MUL(x, SPLAT(1.44269504f));
    t = SELECT(GT(t, FZERO()), t, FZERO());
    t = SELECT(LT(t, SPLAT(126.f)), t, SPLAT(126.f));
    const VF n = FLOOR(ADD(t, SPLAT(0.5f))), h = MUL(SUB(t, n), SPLAT(-0.693147181f));
    VF e = SPLAT(1.f / 720.f);
    e = ADD(MUL(e, h), SPLAT(1.f / 120.f));
    e = ADD(MUL(e, h), SPLAT(1.f / 24.f));
    e = ADD(MUL(e, h), SPLAT(1.f / 6.f));
    e = ADD(MUL(e, h), SPLAT(0.5f));
    e = ADD(MUL(e, h), SPLAT(1.f));
    e = ADD(MUL(e, h), SPLAT(1.f));
    return MUL(e, AS_F(ISLL(CVTT(SUB(SPLAT(127.f), n)), 23)));
}

/* slice.h's um_cum_at and um_own_sigma, W lanes at a time. */
static inline VF cum_at_v(const um_lut *lut, const float *cum, VF u)
{
    const VF top = SPLAT((float)(lut->n - 1));
    const VF uc = SELECT(GT(u, FZERO()), SELECT(LT(u, top), u, top), FZERO());
    const VI i = IMIN(CVTT(uc), ISPLAT(lut->n - 2));
    const VF f = SUB(uc, CVT(i));
    VF s0, s1;
    gather_pairs(lut->sigma, i, M_ALL(), &s0, &s1);
    const VF c = GATHER_F(cum, i, M_ALL());
    const VF beyond = SELECT(LT(u, FZERO()), SPLAT(lut->sigma[0]), SPLAT(lut->sigma[lut->n - 1]));
    return ADD(ADD(c, MUL(f, ADD(s0, MUL(MUL(SPLAT(0.5f), f), SUB(s1, s0))))), MUL(SUB(u, uc), beyond));
}

static inline VF own_sigma_v(const um_lut *lut, const float *cum, VF va, VF vb)
{
    const VF ua = MUL(SUB(va, SPLAT(lut->lo)), SPLAT(lut->scale)), ub = MUL(SUB(vb, SPLAT(lut->lo)), SPLAT(lut->scale));
    const VF du = SUB(ub, ua);
    const VM near = M_AND(LT(du, SPLAT(1.f)), GT(du, SPLAT(-1.f)));
    const lut_pos mid = lut_pos_of(lut, MUL(SPLAT(0.5f), ADD(va, vb)));
    const VF whole = DIV(SUB(cum_at_v(lut, cum, ub), cum_at_v(lut, cum, ua)), du);
    return SELECT(near, classify_sigma(lut, &mid), whole);
}

/* slice_rows.c's own_path_sigma (the 1D table's case), for the lanes of
 * m: the value at the end of each own path (path long) towards the light. */
ALWAYS_INLINE VF own_path_sigma_v(umbra_type type, const um_frame *fr, const um_eye_row *er, vec3 p, VF path,
                                  VF value, VM m)
{
    const um_sampler *s = &fr->smp;
    const vec3 q = {clamp_to(ADD(p.x, MUL(SPLAT(er->own.step[0]), path)), s->hi[0]),
                    clamp_to(ADD(p.y, MUL(SPLAT(er->own.step[1]), path)), s->hi[1]),
                    clamp_to(ADD(p.z, MUL(SPLAT(er->own.step[2]), path)), s->hi[2])};
    const VM in = M_AND(value_readable(s, q), m);
    const int border = M_BITS(m) & ~M_BITS(in);
    cellv cq;
    const VF vq = value_border_lanes(s, value_typed(type, s, q, in, 0, &cq, 0), q, border);
    return own_sigma_v(&fr->lut, er->cum, vq, value);
}

/* own_path_sigma with a label map: the TF's part as above (none with the
 * labels alone), plus the trapezoid of the labels' extinction at the own
 * path's two ends, lane by lane as the scalar code adds it. */
ALWAYS_INLINE VF own_path_sigma_labels_v(umbra_type type, const um_frame *fr, const um_eye_row *er, vec3 p, VF path,
                                         VF value, VM m)
{
    const um_label_field *L = fr->labels;
    const um_sampler *s = &fr->smp;
    float ps[W], px[W], py[W], pz[W], qx[W], qy[W], qz[W];
    STOREU(ps, L->only ? FZERO() : own_path_sigma_v(type, fr, er, p, path, value, m));
    STOREU(px, p.x); STOREU(py, p.y); STOREU(pz, p.z);
    STOREU(qx, clamp_to(ADD(p.x, MUL(SPLAT(er->own.step[0]), path)), s->hi[0]));
    STOREU(qy, clamp_to(ADD(p.y, MUL(SPLAT(er->own.step[1]), path)), s->hi[1]));
    STOREU(qz, clamp_to(ADD(p.z, MUL(SPLAT(er->own.step[2]), path)), s->hi[2]));
    for (unsigned bits = (unsigned)M_BITS(m); bits; bits &= bits - 1) {
        const int j = __builtin_ctz(bits);
        ps[j] += 0.5f * (um_label_sigma(L, (const float[3]){qx[j], qy[j], qz[j]}) +
                         um_label_sigma(L, (const float[3]){px[j], py[j], pz[j]}));
    }
    return LOADU(ps);
}

/* The light's optical depth at texel coordinates (u, v) above the slice's
 * top, as render_slice.c's light_depth (one channel; sig: the samples'
 * extinction). */
static VF light_depth_v(const um_eye_row *er, VF u, VF v, VF sig, VM m)
{
    const VF one = SPLAT(1.f), top = SPLAT(er->own.top);
    u = clamp_to(u, (float)(er->lw - 1));
    v = clamp_to(v, (float)(er->lh - 1));
    VI i = IMIN(CVTT(u), ISPLAT(er->lw - 2)), j = IMIN(CVTT(v), ISPLAT(er->lh - 2));
    VF fu = SUB(u, CVT(i)), fv = SUB(v, CVT(j)), gu = SUB(one, fu);
    const VI t = IADD(IMUL(j, ISPLAT(er->lw)), i), t1 = IADD(t, ISPLAT(er->lw));
    VF l[4], g[4];
    gather_pairs(er->tau, t, m, &l[0], &l[1]);
    gather_pairs(er->tau, t1, m, &l[2], &l[3]);
    gather_pairs(er->entry, t, m, &g[0], &g[1]);
    gather_pairs(er->entry, t1, m, &g[2], &g[3]);
    for (int q = 0; q < 4; q++) {
        g[q] = SUB(g[q], top);
        l[q] = SELECT(GT(g[q], FZERO()), l[q], MUL(sig, g[q]));
    }
    VF a = ADD(MUL(gu, l[0]), MUL(fu, l[1])), b = ADD(MUL(gu, l[2]), MUL(fu, l[3]));
    const VF d = ADD(MUL(SUB(one, fv), a), MUL(fv, b));
    return SELECT(GT(d, FZERO()), d, FZERO());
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
ALWAYS_INLINE void eye_row_typed(umbra_type type, const um_frame *fr, um_eye_row *er)
{
    um_slice_row *r = &er->r;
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
        /* Each ray's samples lie its shift off the slice's planes. */
        const VF SH = lanes_in_a_run(r, q, X) ? LOADU(r->shift + r->x[q]) : GATHER_F(r->shift, X, M_FROM_BITS(on));
        vec3 p;
        const int sampled = row_points(fr, r, on, X, &SH, &p, &whole);
        if (!sampled) {
            row_keep(r, alive, whole, 0, X, KL, &keep);
            continue;
        }
        VF value;
        vec3 grad;
        classes c;
        const int seen =
            sample_classify(type, fr, p, W, fr->sh.needs_gradient ? WANT_GRADIENT : WANT_COLOUR, &value, &grad, &c, NULL);
        const int work = sampled & alive;
        int visible = seen & work;
        row_keep(r, alive, whole, work, X, KL, &keep);
        VF sigma_l = FZERO();
        if (fr->labels)                   /* slice_labels_simd.h */
            visible = slice_label_lanes(fr, p, work, visible, value, fr->sh.needs_gradient ? WANT_GRADIENT : WANT_COLOUR,
                                        &c, &grad, &sigma_l);
        if (!visible) continue;
        const VM vm = M_FROM_BITS(visible);
        /* The light that passed the slices above the previous one, dimmed
         * over this sample's own light path. */
        const VF fx = CVT(X);
        const VF u = ADD(ADD(SPLAT(er->u0), MUL(fx, SPLAT(er->dudx))), MUL(SH, SPLAT(er->duds)));
        const VF v = ADD(ADD(SPLAT(er->v0), MUL(fx, SPLAT(er->dvdx))), MUL(SH, SPLAT(er->dvds)));
        const lut_pos lp = lut_pos_of(&fr->lut, value);
        const VF sigma = fr->labels ? sigma_l : classify_sigma(&fr->lut, &lp);
        const VF path = own_light_path_v(&er->own, p);
        const VF ps = fr->labels ? own_path_sigma_labels_v(type, fr, er, p, path, value, vm)
                                 : own_path_sigma_v(type, fr, er, p, path, value, vm);
        const VF Tm = exp_neg_v(ADD(light_depth_v(er, u, v, sigma, vm), MUL(ps, path)));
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

static void eye_row(const um_frame *fr, um_eye_row *er)
{
    BY_TYPE(fr->vol->type, DO_IT, eye_row_typed, fr, er)
}

#endif
