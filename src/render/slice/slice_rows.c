/* slice_rows.c -- half-angle slicing, one slice: the image rows shaded
 * with the light buffer and composited, the light buffer's rows dimmed,
 * and the light's forward-scattering blur. */
#include "render/slice/slicer.h"

/* The optical depth of the light at texel coordinates (u, v) above the
 * top of the current slice, clamped to the buffer, which covers the whole
 * projected volume plus a margin: bilinear in the texels' depths. A texel
 * whose light ray enters the box below the slice's top (g = entry - top
 * < 0) has met nothing yet; it counts as if the box went on with the
 * sample's own extinction sig (per channel), -sig |g|, and the result is
 * clamped at 0. So where a face of the box
 * passes between the texels, the depth is as linear across it as the
 * light's own path is, not bent at the face (which drew the slices' bands
 * on flat opaque faces). */
static void light_depth(const slicer *sl, const um_own_light *own, float u, float v, const float sig[3], float tau[3])
{
    float umax = (float)(sl->lw - 1), vmax = (float)(sl->lh - 1);
    /* Written so that NaN clamps to 0 (never reaches the conversions). */
    u = u > 0.f ? (u < umax ? u : umax) : 0.f;
    v = v > 0.f ? (v < vmax ? v : vmax) : 0.f;
    int i = (int)u, j = (int)v;
    if (i > sl->lw - 2) i = sl->lw - 2;
    if (j > sl->lh - 2) j = sl->lh - 2;
    float fu = u - (float)i, fv = v - (float)j;
    int nc = sl->channels, dj = sl->lw * nc;
    const float *p = sl->tau + ((size_t)j * sl->lw + i) * nc, *e = sl->entry + (size_t)j * sl->lw + i;
    float g[4] = {e[0] - own->top, e[1] - own->top, e[sl->lw] - own->top, e[sl->lw + 1] - own->top};
    for (int c = 0; c < nc; c++) {
        float t00 = g[0] > 0.f ? p[c] : sig[c] * g[0], t10 = g[1] > 0.f ? p[c + nc] : sig[c] * g[1];
        float t01 = g[2] > 0.f ? p[c + dj] : sig[c] * g[2], t11 = g[3] > 0.f ? p[c + dj + nc] : sig[c] * g[3];
        float a = (1.f - fu) * t00 + fu * t10;
        float b = (1.f - fu) * t01 + fu * t11;
        float t = (1.f - fv) * a + fv * b;
        tau[c] = t > 0.f ? t : 0.f;
    }
    if (nc == 1) tau[1] = tau[2] = tau[0];
}

/* The sample of ray r (segments seg long) on slice k where the box clips
 * the segment: its length, midpoint (ray parameter) and index position,
 * unclamped; 0 when the segment misses the box. */
static int clipped_sample(const slice_ray *r, float seg, int32_t k, float *len, float *m, float p[3])
{
    float tk = r->tk0 + (float)k * r->dtk;
    float lo = tk - 0.5f * seg, hi = tk + 0.5f * seg;
    float a = lo > r->t0 ? lo : r->t0, b = hi < r->t1 ? hi : r->t1;
    if (!(b > a)) return 0;
    *len = b - a;
    *m = 0.5f * (a + b);
    p[0] = r->base[0] + r->step[0] * *m;
    p[1] = r->base[1] + r->step[1] * *m;
    p[2] = r->base[2] + r->step[2] * *m;
    return 1;
}

/* The sample of eye ray h/r on slice k: the length of its segment (clipped
 * to the box) and its index position. Returns 0 when the segment misses
 * the volume or the sample lies in an empty cell (it would contribute
 * nothing), 1 for a whole segment, 2 for a clipped one, whose midpoint
 * (ray parameter) is then *m. */
static inline int slice_sample(const slicer *sl, const slice_hot *h, const slice_ray *r, int32_t k,
                               float *len, float *m, float p[3])
{
    const um_sampler *smp = &sl->fr->smp;
    const int whole = k >= h->kin && k <= h->kout;
    float x, y, z;
    /* Written out per axis: with loops over small arrays the compiler kept
     * everything in memory, and this ran at a quarter of the slicer's time. */
    if (whole) {
        const float kf = (float)k;
        *len = h->seg;
        x = h->p0[0] + kf * h->dp[0];
        y = h->p0[1] + kf * h->dp[1];
        z = h->p0[2] + kf * h->dp[2];
    } else {
        float q[3];
        if (!clipped_sample(r, h->seg, k, len, m, q)) return 0;
        x = q[0]; y = q[1]; z = q[2];
    }
    x = x < 0.f ? 0.f : x > smp->hi[0] ? smp->hi[0] : x;
    y = y < 0.f ? 0.f : y > smp->hi[1] ? smp->hi[1] : y;
    z = z < 0.f ? 0.f : z > smp->hi[2] ? smp->hi[2] : z;
    p[0] = x; p[1] = y; p[2] = z;
    if (um_macrocell_empty_at(sl->fr->mc, x, y, z)) return 0;
    return whole ? 1 : 2;
}
/* One slice's samples, gathered from the active lists for the batch
 * kernels, with what compositing them needs. */
typedef struct {
    um_batch b;
    int got[UM_BATCH];             /* slice_sample's answer: 1 whole, 2 clipped */
    float len[UM_BATCH], m[UM_BATCH];
    float vf[UM_BATCH], vb[UM_BATCH];  /* pre-integration: the segment's front and back values */
    size_t at[UM_BATCH];           /* pixel or texel */
} slice_batch;

static void batch_add(slice_batch *bt, const float p[3], int got, float len, float m, size_t at)
{
    int j = bt->b.n++;
    for (int ax = 0; ax < 3; ax++) bt->b.p[ax][j] = p[ax];
    bt->got[j] = got;
    bt->len[j] = len;
    bt->m[j] = m;
    bt->at[j] = at;
}

/* Value, class and gradient of a batch's samples. */
static void batch_classify(const slicer *sl, um_batch *b)
{
    const um_frame *fr = sl->fr;
    if (fr->simd) { fr->simd->batch_classify(fr, b); return; }
    for (int j = 0; j < b->n; j++) {
        float p[3] = {b->p[0][j], b->p[1][j], b->p[2][j]}, grad[3] = {0, 0, 0};
        um_class c;
        int lead;
        b->value[j] = um_medium_class(fr, p, &c, &lead);
        b->sigma[j] = c.sigma;
        b->alpha[j] = c.alpha;
        if (fr->sh.needs_gradient && c.sigma > 0.f) um_medium_gradient(fr, p, lead, grad);
        for (int ch = 0; ch < 3; ch++) {
            b->rgb[ch][j] = c.rgb[ch];
            b->grad[ch][j] = grad[ch];
        }
    }
}

/* Composite a sample of colour rgb and opacity alpha into pixel out. */
static inline void composite(float out[4], const float rgb[3], float alpha, int front)
{
    if (front) {
        float w = (1.f - out[3]) * alpha;
        out[0] += w * rgb[0];
        out[1] += w * rgb[1];
        out[2] += w * rgb[2];
        out[3] += w;
    } else {
        out[0] = alpha * rgb[0] + (1.f - alpha) * out[0];
        out[1] = alpha * rgb[1] + (1.f - alpha) * out[1];
        out[2] = alpha * rgb[2] + (1.f - alpha) * out[2];
        out[3] = alpha + (1.f - alpha) * out[3];
    }
}

/* Ray x's sample on a slicer row (r->k): 1 with its point p (clamped into
 * the box) when its segment is whole and the point in a non-empty cell,
 * 0 otherwise; a clipped segment goes to the row's clipped list. The
 * vector kernels' row_points does the same. */
static int row_point(const um_macrocells *mc, um_slice_row *r, int32_t x, float p[3])
{
    const float fx = (float)x, sh = r->shift ? r->shift[x] : 0.f;
    int whole = 1;
    for (int a = 0; a < 3; a++) {
        p[a] = r->shift ? r->base[a] + fx * r->du[a] + sh * r->ds[a] : r->base[a] + fx * r->du[a];
        whole &= p[a] - r->half[a] >= 0.f && p[a] + r->half[a] <= r->hi[a];
    }
    for (int i = 0; i < r->nplanes; i++) {
        const float *m = r->plane[i];
        whole &= m[0] * p[0] + m[1] * p[1] + m[2] * p[2] <= m[3];
    }
    if (!whole) {
        r->clipped[r->nclipped++] = x;
        return 0;
    }
    for (int a = 0; a < 3; a++) p[a] = p[a] < 0.f ? 0.f : p[a] > r->hi[a] ? r->hi[a] : p[a];
    if (um_macrocell_empty(mc, p)) return 0;
    r->samples++;
    return 1;
}

/* The mean extinction over eye sample p's own light path, path long (one
 * channel, before the chromatic factors; value and sigma: the sample's):
 * pre-integrated between the value where the path ends, towards the
 * light, and the sample's -- the 2D table's with pre-integration, the 1D
 * table's integral otherwise (um_own_sigma, times the sample's
 * gradient-opacity factor). A path that crosses a surface then takes the
 * part of it that lies in the matter, wherever the slices cut the
 * surface; the sample's own extinction times the path took it all or
 * none, and the light on the surface banded at the slices' period. With
 * gradient opacity or a 2D TF (no 1D table to integrate), and for labels:
 * the trapezoid, the mean of the two ends' extinctions. The vector
 * kernels' eye_row repeats the 1D case op for op. */
static float own_path_sigma(const slicer *sl, const float p[3], float path, float value, float sigma)
{
    const um_frame *fr = sl->fr;
    const um_sampler *smp = &fr->smp;
    float q[3];
    for (int a = 0; a < 3; a++) {
        const float x = p[a] + sl->own.step[a] * path;
        q[a] = x < 0.f ? 0.f : x > smp->hi[a] ? smp->hi[a] : x;
    }
    const float vq = smp->sample(smp, q[0], q[1], q[2]);
    if (fr->lut.pre) return slice_preint_sigma(sl, vq, value);
    float vm;
    if (!fr->media) {
        if (!sl->cum || fr->lut.ngrad > 0) return 0.5f * (um_medium_sigma(fr, q, &vm) + sigma);
        return um_own_sigma(&fr->lut, sl->cum, vq, value);
    }
    /* Labels and channels: each medium by its own rule, so that one that
     * adds nothing changes nothing (+0). */
    float ps = 0.f;
    if (!(fr->labels && fr->labels->only)) {
        const float vx = smp->sample(smp, p[0], p[1], p[2]);
        if (sl->cum && !(fr->lut.ngrad > 0)) {
            ps += um_own_sigma(&fr->lut, sl->cum, vq, vx);
        } else if (fr->lut.tf2d) {
            ps += 0.5f * (um_tf2d_sigma(fr->lut.tf2d, smp, q, vq) + um_tf2d_sigma(fr->lut.tf2d, smp, p, vx));
        } else {
            float sq = um_lut_sigma(&fr->lut, vq), sx = um_lut_sigma(&fr->lut, vx);
            if (fr->lut.ngrad > 0) {
                if (sq > 0.f) sq *= um_lut_gradop_at(&fr->lut, smp, q);
                if (sx > 0.f) sx *= um_lut_gradop_at(&fr->lut, smp, p);
            }
            ps += 0.5f * (sq + sx);
        }
    }
    if (fr->labels) ps += 0.5f * (um_label_sigma(fr->labels, q) + um_label_sigma(fr->labels, p));
    for (int k = 0; k < fr->nchan; k++) {
        const um_channel *ch = &fr->chan[k];
        if (sl->cum_ch[k] && !(ch->lut.ngrad > 0))
            ps += um_own_sigma(&ch->lut, sl->cum_ch[k], ch->smp.sample(&ch->smp, q[0], q[1], q[2]),
                               ch->smp.sample(&ch->smp, p[0], p[1], p[2]));
        else
            ps += 0.5f * (um_channel_sigma(ch, q) + um_channel_sigma(ch, p));
    }
    return ps;
}

/* The active pixels of one image row on one slice take their samples
 * (um_eye_row; orthographic camera, one light channel, segments of the
 * table's length); those whose segment the box clips are left to the
 * caller. The vector kernels' eye_row does the same arithmetic. */
static void eye_row(const slicer *sl, um_eye_row *er)
{
    const um_frame *fr = sl->fr;
    um_slice_row *r = &er->r;
    int32_t keep = 0;
    for (int32_t q = 0; q < r->n; q++) {
        const int32_t x = r->x[q];
        float *out = er->rgba + 4 * (size_t)x, p[3];
        if (r->k > r->kl[q] || (er->front && out[3] >= fr->ert)) continue;   /* done: leaves the list */
        r->x[keep] = x;
        r->kl[keep++] = r->kl[q];
        if (!row_point(fr->mc, r, x, p)) continue;
        um_class c;
        int lead;
        const float value = um_medium_class(fr, p, &c, &lead);
        if (!(c.sigma > 0.f)) continue;
        float grad[3] = {0, 0, 0}, T[3], rgb[3];
        if (fr->sh.needs_gradient) um_medium_gradient(fr, p, lead, grad);
        /* The light that passed the slices above the previous one, dimmed
         * over this sample's own light path. */
        const float sh = r->shift[x], sig[3] = {c.sigma, c.sigma, c.sigma};
        float tau[3];
        light_depth(sl, &er->own, er->u0 + (float)x * er->dudx + sh * er->duds, er->v0 + (float)x * er->dvdx + sh * er->dvds,
                    sig, tau);
        const float path = um_own_light_path(&er->own, p[0], p[1], p[2]);
        T[0] = T[1] = T[2] = um_exp_neg(tau[0] + own_path_sigma(sl, p, path, value, c.sigma) * path);
        um_shade(&fr->sh, er->view, c.rgb, grad, T, rgb);
        composite(out, rgb, c.alpha, er->front);
    }
    r->n = keep;
}

/* Add the optical depth of a texel's sample at index point p, len long,
 * to its depth tau (channels). */
static void light_sample(const slicer *sl, float *tau, const float p[3], float len)
{
    const um_frame *fr = sl->fr;
    float value, kc[3];
    const float sigma = um_medium_sigma(fr, p, &value);
    if (!(sigma > 0.f)) return;
    if (fr->lut.chroma) {
        um_lut_chroma(&fr->lut, value, kc);
        for (int ch = 0; ch < 3; ch++) tau[ch] += sigma * kc[ch] * len;
    } else {
        tau[0] += sigma * len;
    }
}

/* With --clip-shadows cut the light passes what the planes remove: an eye
 * sample's own light path (um_own_light_path) ends where it leaves the
 * kept region towards the light. The samples whose path can reach a plane
 * come here: the rows' fast path leaves them to the clipped list
 * (um_slice_row_at). */
static float cut_light_path(const um_frame *fr, float x, float y, float z, float path)
{
    const double *l = fr->l, *sp = fr->vol->spacing;
    for (int i = 0; i < fr->nplanes; i++) {
        const double *m = fr->planes[i];
        const double ml = m[0] * l[0] / sp[0] + m[1] * l[1] / sp[1] + m[2] * l[2] / sp[2];
        if (!(ml > 1e-12)) continue;
        const float t = (float)((m[3] - (m[0] * x + m[1] * y + m[2] * z)) / ml);
        path = t < path ? t : path;
    }
    return path;
}

/* The light at an eye sample (x, y, z) near a cut face the light enters
 * by (--clip-shadows cut): when its light ray leaves the kept region
 * within its own layer's path and one light segment more, the buffer is
 * not read (its texels beside the face hold light that has crossed the
 * matter above the face, and with an opaque TF light gone dark, which the
 * bilinear lookup would blend in); the optical depth tau is marched from
 * the sample to where the light enters, at the light segment's length,
 * as the shadow ray does (midpoints, the last segment cut). Returns 1
 * when it did. */
static int cut_light(const slicer *sl, const um_own_light *own, float x, float y, float z, float path, float tau[3])
{
    const um_frame *fr = sl->fr;
    um_own_light box = *own;
    box.top = 1e30f;
    float end = cut_light_path(fr, x, y, z, um_own_light_path(&box, x, y, z));
    if (!(end < path + sl->light_seg)) return 0;
    end = end > 0.f ? end : 0.f;
    float q[3], st[3];
    for (int a = 0; a < 3; a++) st[a] = (float)(fr->l[a] / fr->vol->spacing[a]);
    tau[0] = tau[1] = tau[2] = 0.f;
    const int n = (int)ceilf(end / sl->light_seg);
    for (int i = 0; i < n; i++) {
        const float a0 = (float)i * sl->light_seg, a1 = i == n - 1 ? end : a0 + sl->light_seg, t = 0.5f * (a0 + a1);
        const float p[3] = {x + st[0] * t, y + st[1] * t, z + st[2] * t};
        for (int a = 0; a < 3; a++) q[a] = p[a] < 0.f ? 0.f : p[a] > fr->smp.hi[a] ? fr->smp.hi[a] : p[a];
        light_sample(sl, tau, q, a1 - a0);
    }
    if (sl->channels == 1) tau[1] = tau[2] = tau[0];
    return 1;
}

/* Capping (the ray caster's rule, cap_normal): a sample whose midpoint
 * lies within one segment of the cut face its ray enters by is shaded
 * with that plane's normal. Such samples all come here: the rows' fast
 * path leaves them to the clipped list (um_slice_row_at, planes 2). */
static void cap_sample(const slicer *sl, slice_batch *bt, int j, int32_t k)
{
    const int32_t rec = sl->eye_rec[bt->at[j]];
    const slice_ray *r = &sl->eye[rec];
    if (r->cap < 0) return;
    const float m = bt->got[j] == 2 ? bt->m[j] : r->tk0 + (float)k * r->dtk;
    if (!(m - r->t0 < sl->eye_hot[rec].seg)) return;
    float g[3];
    um_frame_cap_gradient(sl->fr, sl->fr->vol, r->cap, g);
    for (int a = 0; a < 3; a++) bt->b.grad[a][j] = g[a];
}

/* The light at eye sample j of a batch, whose extinction is sigma and
 * value value (chromatic factors): the buffer holds the light that passed
 * the slices before this one, then the light crosses the sample's own
 * slice from its top (or the box) to the sample. Into b->T. */
static void eye_light(const slicer *sl, slice_batch *bt, int j, const um_own_light *own, float sigma, float value)
{
    const um_frame *fr = sl->fr;
    um_batch *b = &bt->b;
    const int32_t k = sl->k;
    const int32_t rec = sl->eye_rec[bt->at[j]];
    const slice_ray *r = &sl->eye[rec];
    const slice_uv *uv = &sl->eye_uv[rec];
    float sig[3] = {sigma, sigma, sigma}, tau[3], T[3];
    if (fr->lut.chroma) {
        float kc[3];
        um_lut_chroma(&fr->lut, value, kc);
        for (int ch = 0; ch < 3; ch++) sig[ch] = sigma * kc[ch];
    }
    if (bt->got[j] == 1) light_depth(sl, own, uv->u0 + (float)k * uv->du, uv->v0 + (float)k * uv->dv, sig, tau);
    else light_depth(sl, own, r->ub + r->us * bt->m[j], r->vb + r->vs * bt->m[j], sig, tau);
    const float x = b->p[0][j], y = b->p[1][j], z = b->p[2][j];
    float path = um_own_light_path(own, x, y, z);
    if (fr->light_cut && cut_light(sl, own, x, y, z, path, tau)) path = 0.f;
    path = path > 0.f ? path : 0.f;
    /* The own path's mean extinction (own_path_sigma; with chromatic
     * light, in the sample's proportions across the channels). */
    if (path > 0.f) {
        const float ps = own_path_sigma(sl, (const float[3]){x, y, z}, path, value, sigma);
        for (int ch = 0; ch < 3; ch++) sig[ch] = sigma > 0.f ? ps * (sig[ch] / sigma) : ps;   /* (no overflow) */
    }
    for (int ch = 0; ch < 3; ch++) T[ch] = fr->lut.chroma ? expf(-(tau[ch] + sig[ch] * path)) : um_exp_neg(tau[ch] + sig[ch] * path);
    for (int ch = 0; ch < 3; ch++) b->T[ch][j] = T[ch];
}

/* Shade the batch's samples with positive sigma (b->rgb, b->grad, b->T)
 * and composite them (b->alpha) into their pixels; empties the batch. */
static void eye_shade_composite(const slicer *sl, slice_batch *bt)
{
    const um_frame *fr = sl->fr;
    um_batch *b = &bt->b;
    if (fr->simd && !fr->cam.perspective) fr->simd->batch_shade(fr, &sl->view, b);
    else
        for (int j = 0; j < b->n; j++) {
            if (!(b->sigma[j] > 0.f)) continue;
            um_view pv;
            const um_view *vw = &sl->view;
            if (fr->cam.perspective) {
                const slice_ray *r = &sl->eye[sl->eye_rec[bt->at[j]]];
                float v[3];
                for (int ax = 0; ax < 3; ax++) v[ax] = (float)(-r->step[ax] * fr->vol->spacing[ax]);
                um_view_init(&fr->sh, v, &pv);
                vw = &pv;
            }
            float rgb[3], c[3] = {b->rgb[0][j], b->rgb[1][j], b->rgb[2][j]};
            float g[3] = {b->grad[0][j], b->grad[1][j], b->grad[2][j]}, T[3] = {b->T[0][j], b->T[1][j], b->T[2][j]};
            um_shade(&fr->sh, vw, c, g, T, rgb);
            for (int ch = 0; ch < 3; ch++) b->out[ch][j] = rgb[ch];
        }
    for (int j = 0; j < b->n; j++) {
        if (!(b->sigma[j] > 0.f)) continue;
        float rgb[3] = {b->out[0][j], b->out[1][j], b->out[2][j]};
        composite(sl->img->rgba + 4 * bt->at[j], rgb, b->alpha[j], sl->front);
    }
    b->n = 0;
}

/* Shade and composite the eye samples of a batch into their pixels. */
static void eye_flush(const slicer *sl, slice_batch *bt)
{
    const um_frame *fr = sl->fr;
    um_batch *b = &bt->b;
    const int32_t k = sl->k;
    um_own_light own = sl->own;
    own.top = (float)(sl->own_top0 + (double)k * sl->own_dtop);
    batch_classify(sl, b);
    for (int j = 0; j < b->n; j++) {
        float sigma = b->sigma[j];
        if (!(sigma > 0.f)) { b->T[0][j] = b->T[1][j] = b->T[2][j] = 1.f; continue; }
        cap_sample(sl, bt, j, k);
        /* A whole segment of the nominal length has the table's opacity. */
        float len = bt->len[j];
        if (!(fabsf(len - fr->lut.d) < 1e-6f * fr->lut.d)) b->alpha[j] = um_alpha_for(sigma, len);
        eye_light(sl, bt, j, &own, sigma, b->value[j]);
    }
    eye_shade_composite(sl, bt);
}

/* A pre-integrated segment's midpoint pm and ends pa, pb clamped into the
 * box; whether both ends lie in one empty cell (then the segment, convex
 * in a convex cell, absorbs nothing). */
static int clamp_segment(const um_sampler *smp, const um_macrocells *mc, float pm[3], float pa[3], float pb[3])
{
    for (int a = 0; a < 3; a++) {
        const float hi = smp->hi[a];
        pm[a] = pm[a] < 0.f ? 0.f : pm[a] > hi ? hi : pm[a];
        pa[a] = pa[a] < 0.f ? 0.f : pa[a] > hi ? hi : pa[a];
        pb[a] = pb[a] < 0.f ? 0.f : pb[a] > hi ? hi : pb[a];
    }
    int64_t ca[3], cb[3];
    const int64_t ia = um_macrocell_index(mc, pa, ca), ib = um_macrocell_index(mc, pb, cb);
    return ia == ib && mc->empty[ia];
}
/* Pre-integrated classification: the segment of eye ray h/r on slice k
 * (its layer [t_k - seg/2, t_k + seg/2], clipped to the box) runs from
 * its end towards the previous slice, which the previous slice's segment
 * sampled (prev, when that slice took one), to its end towards the next,
 * sampled here and kept in prev. Its length and midpoint (p, clamped; *m
 * the ray parameter when clipped), and its values at the front and back
 * as the eye sees them (vf, vb). Returns 0 when the segment misses the
 * box or both its ends lie in one empty cell (then it adds exactly
 * nothing: the cells' ranges are widened by the table's entry width), 1
 * for a whole segment, 2 for a clipped one; *nsamples counts the values
 * sampled. */
static int preint_sample(const slicer *sl, const slice_hot *h, const slice_ray *r, int32_t k, slice_prev *prev,
                         float *len, float *m, float p[3], float *vf, float *vb, int64_t *nsamples)
{
    const um_sampler *smp = &sl->fr->smp;
    const um_macrocells *mc = sl->fr->mc;
    const int whole = k >= h->kin && k <= h->kout;
    float pa[3], pb[3];                 /* its ends towards the previous slice and the next */
    if (whole) {
        const float kf = (float)k;
        *len = h->seg;
        for (int a = 0; a < 3; a++) {
            p[a] = h->p0[a] + kf * h->dp[a];
            pa[a] = p[a] - 0.5f * h->dp[a];
            pb[a] = p[a] + 0.5f * h->dp[a];
        }
    } else {
        const float tk = r->tk0 + (float)k * r->dtk, lo = tk - 0.5f * h->seg, hi = tk + 0.5f * h->seg;
        const float ta = lo > r->t0 ? lo : r->t0, tb = hi < r->t1 ? hi : r->t1;
        if (!(tb > ta)) return 0;
        *len = tb - ta;
        *m = 0.5f * (ta + tb);
        const float t_prev = r->dtk > 0.f ? ta : tb, t_next = r->dtk > 0.f ? tb : ta;
        for (int a = 0; a < 3; a++) {
            p[a] = r->base[a] + r->step[a] * *m;
            pa[a] = r->base[a] + r->step[a] * t_prev;
            pb[a] = r->base[a] + r->step[a] * t_next;
        }
    }
    if (clamp_segment(smp, mc, p, pa, pb)) return 0;
    float va;
    if (prev->k == k + 1) {
        va = prev->v;
    } else {
        va = smp->sample(smp, pa[0], pa[1], pa[2]);
        (*nsamples)++;
    }
    const float vn = smp->sample(smp, pb[0], pb[1], pb[2]);
    (*nsamples)++;
    prev->v = vn;
    prev->k = k + 2;
    *vf = r->dtk > 0.f ? va : vn;
    *vb = r->dtk > 0.f ? vn : va;
    return whole ? 1 : 2;
}

/* The batch's pre-integrated segments (vf, vb: their ends' values):
 * classified through the 2D table, the opacity for their length (and
 * gradient opacity at the midpoint, as the ray caster's), shaded at their
 * midpoints with the light there, composited. The light there: the
 * buffer's (pre-integrated light segments), then the own path in the
 * slice pre-integrated from the midpoint's value (sampled) to the value
 * where the path leaves the slice (eye_light). With the own path's
 * extinction taken at the midpoint, as post-classification does, the
 * RMSE on test_jitter's sphere at step 1 was 0.034, pre-integrated 0.0054
 * (docs/NOTES.md). */
static void eye_flush_preint(const slicer *sl, slice_batch *bt)
{
    const um_frame *fr = sl->fr;
    const um_sampler *smp = &fr->smp;
    um_batch *b = &bt->b;
    const int32_t k = sl->k;
    um_own_light own = sl->own;
    own.top = (float)(sl->own_top0 + (double)k * sl->own_dtop);
    for (int j = 0; j < b->n; j++) {
        const float p[3] = {b->p[0][j], b->p[1][j], b->p[2][j]}, len = bt->len[j];
        um_class c;
        um_preint_lookup(&fr->lut, bt->vf[j], bt->vb[j], &c);
        float alpha = c.alpha;
        if (alpha > 0.f && !(fabsf(len - fr->lut.d) < 1e-6f * fr->lut.d)) alpha = um_alpha_part(c.alpha, len, fr->lut.d);
        if (alpha > 0.f && fr->lut.ngrad > 0) {
            const float gm = um_lut_gradop_at(&fr->lut, smp, p);
            alpha = gm > 0.f ? um_alpha_part(c.alpha, gm * len, fr->lut.d) : 0.f;
        }
        b->sigma[j] = alpha > 0.f ? 1.f : 0.f;
        if (!(alpha > 0.f)) { b->T[0][j] = b->T[1][j] = b->T[2][j] = 1.f; continue; }
        b->alpha[j] = alpha;
        float grad[3] = {0, 0, 0}, value;
        if (fr->sh.needs_gradient) um_sampler_gradient(smp, p[0], p[1], p[2], grad);
        for (int ch = 0; ch < 3; ch++) {
            b->rgb[ch][j] = c.rgb[ch];
            b->grad[ch][j] = grad[ch];
        }
        cap_sample(sl, bt, j, k);
        const float sigma = um_medium_sigma(fr, p, &value);
        eye_light(sl, bt, j, &own, sigma, value);
    }
    eye_shade_composite(sl, bt);
}

/* Image row y on the current slice with an orthographic camera: eye_row
 * (the vector kernels' where there are), then the clipped segments the
 * general way. Returns the samples taken. */
static int64_t eye_row_affine(slicer *sl, int y, int worker, slice_batch *bt)
{
    um_frame *fr = sl->fr;
    umbra_image *img = sl->img;
    const int32_t k = sl->k;
    um_eye_row er = {.rgba = img->rgba + 4 * (size_t)y * img->width, .tau = sl->tau, .entry = sl->entry, .lw = sl->lw, .lh = sl->lh,
                        .front = sl->front, .view = &sl->view};
    er.r = um_slice_row_at(sl, &sl->eye_act, y, k, sl->eye_p, sl->eye_du, sl->eye_dv, sl->eye_dk, sl->eye_half,
                           fr->sh.needs_gradient ? 2 : 1, worker);
    er.u0 = (float)(sl->uv_p[0] + (double)y * sl->uv_dv[0] + (double)k * sl->uv_dk[0]);
    er.v0 = (float)(sl->uv_p[1] + (double)y * sl->uv_dv[1] + (double)k * sl->uv_dk[1]);
    er.dudx = (float)sl->uv_du[0];
    er.dvdx = (float)sl->uv_du[1];
    er.duds = (float)sl->uv_ds[0];
    er.dvds = (float)sl->uv_ds[1];
    er.r.shift = sl->eye_shift + (size_t)y * img->width;
    for (int a = 0; a < 3; a++) er.r.ds[a] = (float)sl->eye_ds[a];
    er.own = sl->own;
    er.own.top = (float)(sl->own_top0 + (double)k * sl->own_dtop);
    er.cum = sl->cum;
    if (fr->simd) fr->simd->eye_row(fr, &er);
    else eye_row(sl, &er);
    sl->eye_act.row[y].nactive = er.r.n;
    int64_t nsamples = er.r.samples;
    for (int32_t q = 0; q < er.r.nclipped; q++) {
        size_t pix = (size_t)y * img->width + er.r.clipped[q];
        const int32_t rec = sl->eye_rec[pix];
        float len, m = 0.f, p[3];
        int got = slice_sample(sl, &sl->eye_hot[rec], &sl->eye[rec], k, &len, &m, p);
        if (!got) continue;
        nsamples++;
        batch_add(bt, p, got, len, m, pix);
        if (bt->b.n == sl->batch) eye_flush(sl, bt);
    }
    return nsamples;
}

void um_slice_eye_rows(void *ctx, int64_t task, int worker)
{
    slicer *sl = ctx;
    task += sl->eye_task0;
    um_frame *fr = sl->fr;
    umbra_image *img = sl->img;
    const int32_t k = sl->k;
    int64_t nsamples = 0;
    slice_batch bt;
    memset(&bt, 0, sizeof bt);
    int y1 = (int)(task + 1) * ROWS_PER_TASK;
    if (y1 > img->height) y1 = img->height;
    for (int y = (int)task * ROWS_PER_TASK; y < y1; y++) {
        if (k < sl->eye_act.first[y] || k > sl->eye_act.last[y]) continue;
        if (sl->eye_affine) {
            nsamples += eye_row_affine(sl, y, worker, &bt);
            continue;
        }
        int32_t n = um_slice_active_update(&sl->eye_act, y, k), keep = 0;
        int32_t *xs = sl->eye_act.x + sl->eye_act.start[y], *kls = sl->eye_act.kl + sl->eye_act.start[y];
        for (int32_t q = 0; q < n; q++) {
            size_t pix = (size_t)y * img->width + xs[q];
            if (k > kls[q] || (sl->front && img->rgba[4 * pix + 3] >= fr->ert)) continue;  /* done: leaves the list */
            xs[keep] = xs[q];
            kls[keep++] = kls[q];
            const int32_t rec = sl->eye_rec[pix];
            float len, m = 0.f, p[3];
            if (sl->eye_prev) {
                float vf, vb;
                int got = preint_sample(sl, &sl->eye_hot[rec], &sl->eye[rec], k, &sl->eye_prev[pix], &len, &m, p, &vf,
                                        &vb, &nsamples);
                if (!got) continue;
                bt.vf[bt.b.n] = vf;
                bt.vb[bt.b.n] = vb;
                batch_add(&bt, p, got, len, m, pix);
                if (bt.b.n == sl->batch) eye_flush_preint(sl, &bt);
                continue;
            }
            int got = slice_sample(sl, &sl->eye_hot[rec], &sl->eye[rec], k, &len, &m, p);
            if (!got) continue;
            nsamples++;
            batch_add(&bt, p, got, len, m, pix);
            if (bt.b.n == sl->batch) eye_flush(sl, &bt);
        }
        sl->eye_act.row[y].nactive = keep;
    }
    if (bt.b.n) {
        if (sl->eye_prev) eye_flush_preint(sl, &bt);
        else eye_flush(sl, &bt);
    }
    fr->count[worker].samples += nsamples;
}

/* The active texels of one light row on one slice take their samples
 * (um_light_row); those whose segment the box clips are left to the
 * caller. The vector kernels' light_row does the same arithmetic. */
static void light_row(const slicer *sl, um_light_row *lr)
{
    um_slice_row *r = &lr->r;
    const int nc = sl->channels;
    int32_t keep = 0;
    for (int32_t q = 0; q < r->n; q++) {
        const int32_t x = r->x[q];
        if (r->k > r->kl[q]) continue;
        /* Light that is (almost) gone stays gone: further slices could
         * only dim it more. Not with the blur, which brings light back. */
        float *tau = lr->tau + (size_t)x * nc, p[3];
        if (lr->fading && tau[0] > UM_LIGHT_GONE_DEPTH &&
            (nc == 1 || (tau[1] > UM_LIGHT_GONE_DEPTH && tau[2] > UM_LIGHT_GONE_DEPTH))) {
            for (int c = 0; c < nc; c++) tau[c] = UM_LIGHT_DARK_DEPTH;
            continue;
        }
        r->x[keep] = x;
        r->kl[keep++] = r->kl[q];
        if (row_point(sl->fr->mc, r, x, p)) light_sample(sl, tau, p, lr->seg);
    }
    r->n = keep;
}

/* Pre-integrated light (sl->light_preint): the optical depth of a light
 * segment len long from index point pa (its end towards the previous
 * slice) to pb, added to tau (channels): the 2D table's mean extinction
 * for the two ends' values (slice_preint_sigma) times len (and the gradient-opacity multiplier at
 * the midpoint pm). prev keeps the value at pb for the next slice, as the
 * eye's (preint_sample). Returns the values sampled. */
static int light_preint_segment(const slicer *sl, float *tau, float pa[3], float pb[3], float pm[3], float len,
                                slice_prev *prev, int32_t k)
{
    const um_frame *fr = sl->fr;
    const um_sampler *smp = &fr->smp;
    const um_macrocells *mc = fr->mc;
    if (clamp_segment(smp, mc, pm, pa, pb)) return 0;
    int n = 1;
    float va;
    if (prev->k == k + 1) va = prev->v;
    else { va = smp->sample(smp, pa[0], pa[1], pa[2]); n++; }
    const float vn = smp->sample(smp, pb[0], pb[1], pb[2]);
    prev->v = vn;
    prev->k = k + 2;
    float depth = slice_preint_sigma(sl, va, vn);
    if (!(depth > 0.f)) return n;
    depth *= len;
    if (fr->lut.ngrad > 0) depth *= um_lut_gradop_at(&fr->lut, smp, pm);
    if (fr->lut.chroma) {
        float kc[3];
        um_lut_chroma(&fr->lut, 0.5f * (va + vn), kc);
        for (int ch = 0; ch < 3; ch++) tau[ch] += depth * kc[ch];
    } else {
        tau[0] += depth;
    }
    return n;
}

/* light_row with pre-integration: each texel's whole segment, its
 * midpoint base + x du, runs half a slice step (light_dk) each way; the
 * clipped ones are left to the caller, as light_row's. Light row j. */
static void light_row_preint(const slicer *sl, um_light_row *lr, int j)
{
    um_slice_row *r = &lr->r;
    const int nc = sl->channels;
    int32_t keep = 0;
    float hk[3];
    for (int a = 0; a < 3; a++) hk[a] = (float)(0.5 * sl->light_dk[a]);
    for (int32_t q = 0; q < r->n; q++) {
        const int32_t x = r->x[q];
        if (r->k > r->kl[q]) continue;
        float *tau = lr->tau + (size_t)x * nc;
        if (lr->fading && tau[0] > UM_LIGHT_GONE_DEPTH &&
            (nc == 1 || (tau[1] > UM_LIGHT_GONE_DEPTH && tau[2] > UM_LIGHT_GONE_DEPTH))) {
            for (int c = 0; c < nc; c++) tau[c] = UM_LIGHT_DARK_DEPTH;
            continue;
        }
        r->x[keep] = x;
        r->kl[keep++] = r->kl[q];
        float p[3], pa[3], pb[3];
        int whole = 1;
        for (int a = 0; a < 3; a++) {
            p[a] = r->base[a] + (float)x * r->du[a];
            whole &= p[a] - r->half[a] >= 0.f && p[a] + r->half[a] <= r->hi[a];
        }
        for (int i = 0; i < r->nplanes; i++) {
            const float *m = r->plane[i];
            whole &= m[0] * p[0] + m[1] * p[1] + m[2] * p[2] <= m[3];
        }
        if (!whole) {
            r->clipped[r->nclipped++] = x;
            continue;
        }
        for (int a = 0; a < 3; a++) {
            pa[a] = p[a] - hk[a];
            pb[a] = p[a] + hk[a];
        }
        r->samples += light_preint_segment(sl, tau, pa, pb, p, lr->seg, &sl->light_prev[(size_t)j * sl->lw + x], r->k);
    }
    r->n = keep;
}

void um_slice_light_rows(void *ctx, int64_t task, int worker)
{
    slicer *sl = ctx;
    task += sl->light_task0;
    um_frame *fr = sl->fr;
    const int32_t k = sl->k;
    const int nc = sl->channels;
    int64_t nsamples = 0;
    int j1 = (int)(task + 1) * ROWS_PER_TASK;
    if (j1 > sl->lh) j1 = sl->lh;
    for (int j = (int)task * ROWS_PER_TASK; j < j1; j++) {
        if (k < sl->light_act.first[j] || k > sl->light_act.last[j]) continue;
        um_light_row lr = {.tau = sl->tau + (size_t)j * sl->lw * nc, .seg = sl->light_seg,
                           .fading = sl->blur_var_per_slice == 0};
        lr.r = um_slice_row_at(sl, &sl->light_act, j, k, sl->light_p, sl->light_du, sl->light_dv, sl->light_dk,
                         sl->light_half, fr->opt->clip_shadows, worker);
        if (sl->light_prev) light_row_preint(sl, &lr, j);
        else if (sl->light_vector) fr->simd->light_row(fr, &lr);
        else light_row(sl, &lr);
        sl->light_act.row[j].nactive = lr.r.n;
        nsamples += lr.r.samples;
        for (int32_t q = 0; q < lr.r.nclipped; q++) {
            size_t t = (size_t)j * sl->lw + lr.r.clipped[q];
            float len, m, p[3];
            if (sl->light_prev) {
                const slice_ray *r = &sl->light[sl->light_rec[t]];
                const float tk = r->tk0 + (float)k * r->dtk, lo = tk - 0.5f * sl->light_seg, hi = tk + 0.5f * sl->light_seg;
                const float ta = lo > r->t0 ? lo : r->t0, tb = hi < r->t1 ? hi : r->t1;
                if (!(tb > ta)) continue;
                const float t_prev = r->dtk > 0.f ? ta : tb, t_next = r->dtk > 0.f ? tb : ta, tm = 0.5f * (ta + tb);
                float pa[3], pb[3];
                for (int a = 0; a < 3; a++) {
                    pa[a] = r->base[a] + r->step[a] * t_prev;
                    pb[a] = r->base[a] + r->step[a] * t_next;
                    p[a] = r->base[a] + r->step[a] * tm;
                }
                nsamples += light_preint_segment(sl, sl->tau + t * nc, pa, pb, p, tb - ta, &sl->light_prev[t], k);
                continue;
            }
            if (!clipped_sample(&sl->light[sl->light_rec[t]], sl->light_seg, k, &len, &m, p)) continue;
            for (int a = 0; a < 3; a++) p[a] = p[a] < 0.f ? 0.f : p[a] > lr.r.hi[a] ? lr.r.hi[a] : p[a];
            if (um_macrocell_empty(fr->mc, p)) continue;
            nsamples++;
            light_sample(sl, sl->tau + t * nc, p, len);
        }
    }
    fr->count[worker].light_samples += nsamples;
}

/* Forward scattering (Kniss et al. 2003): light spreads as it goes deeper.
 * The spread is a diffusion, so blurs compose by adding variances: the
 * variance owed per slice is accumulated and paid in one separable Gaussian
 * blur once it reaches two texels^2 -- the same total spread as a blur per
 * slice at a fraction of the cost. Only rows near the volume's footprint
 * are blurred; elsewhere the buffer is uniform and a blur changes nothing. */
static void blur_rows(void *ctx, int64_t task, int worker)
{
    slicer *sl = ctx;
    int nc = sl->channels, r = sl->kradius, j = sl->blur_j0 + (int)task;
    (void)worker;
    /* The light, not its optical depth, spreads: the row's depths become
     * light in place (this task's row alone; blur_cols writes depths back). */
    float *row = sl->tau + (size_t)j * sl->lw * nc;
    for (int i = 0; i < sl->lw * nc; i++) row[i] = expf(-row[i]);
    for (int i = 0; i < sl->lw; i++)
        for (int c = 0; c < nc; c++) {
            float acc = 0.f, wsum = 0.f;
            for (int q = -r; q <= r; q++) {
                int ii = i + q;
                if (ii < 0 || ii >= sl->lw) continue;
                acc += sl->kernel[q + r] * row[(size_t)ii * nc + c];
                wsum += sl->kernel[q + r];
            }
            sl->tmp[((size_t)j * sl->lw + i) * nc + c] = acc / wsum;
        }
}

static void blur_cols(void *ctx, int64_t i, int worker)
{
    slicer *sl = ctx;
    int nc = sl->channels, r = sl->kradius;
    (void)worker;
    for (int j = sl->blur_j0; j < sl->blur_j1; j++)
        for (int c = 0; c < nc; c++) {
            float acc = 0.f, wsum = 0.f;
            for (int q = -r; q <= r; q++) {
                int jj = j + q;
                if (jj < sl->blur_j0 || jj >= sl->blur_j1) continue;
                acc += sl->kernel[q + r] * sl->tmp[((size_t)jj * sl->lw + i) * nc + c];
                wsum += sl->kernel[q + r];
            }
            const float L = acc / wsum;
            sl->tau[((size_t)j * sl->lw + i) * nc + c] = L > 1e-30f ? -logf(L) : 69.f;
        }
}

int um_slice_blur_light(slicer *sl, int last)
{
    sl->blur_var += sl->blur_var_per_slice;
    if (sl->blur_var < 2.0 && !(last && sl->blur_var > 0)) return 0;
    double sigma = sqrt(sl->blur_var);
    sl->blur_var = 0;
    sl->kradius = (int)ceil(3 * sigma);
    free(sl->kernel);
    sl->kernel = malloc((size_t)(2 * sl->kradius + 1) * sizeof(float));
    if (!sl->kernel) return umbra_error_set("out of memory for the light blur");
    for (int q = -sl->kradius; q <= sl->kradius; q++)
        sl->kernel[q + sl->kradius] = (float)exp(-0.5 * q * q / (sigma * sigma));
    /* Rows the light has met so far, plus the kernel's reach. */
    int j0 = sl->lh, j1 = 0;
    for (int j = 0; j < sl->lh; j++)
        if (sl->light_act.first[j] <= sl->k) { if (j < j0) j0 = j; j1 = j + 1; }
    sl->blur_j0 = j0 - sl->kradius < 0 ? 0 : j0 - sl->kradius;
    sl->blur_j1 = j1 + sl->kradius > sl->lh ? sl->lh : j1 + sl->kradius;
    if (sl->blur_j1 <= sl->blur_j0) return 0;
    um_pool_run(sl->fr->pool, sl->blur_j1 - sl->blur_j0, blur_rows, sl);
    um_pool_run(sl->fr->pool, sl->lw, blur_cols, sl);
    return 0;
}
