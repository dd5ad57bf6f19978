/* slice_rays.c -- half-angle slicing: each eye and light ray's runs of
 * slices (its record), and the event lists that tell each row on each
 * slice which rays are active. */
#include "render/slice/slicer.h"
#include "render/core/jitter.h"

/* Narrow [t0, t1] of the ray org + t dir (the volume's own frame) to the
 * region the clipping planes keep, *enter the plane it enters by (-1:
 * none); 0 when none of it is kept. */
static int clip_to_planes(const um_frame *fr, const double org[3], const double dir[3], double *t0, double *t1,
                          int *enter)
{
    *enter = -1;
    return !fr->nplanes || um_clip_ray_own((const double (*)[4])fr->planes, fr->nplanes, fr->vol, org, dir, t0, t1, enter);
}

/* Fill r for a ray org + t dir crossing slices c_k = c_top - k d, and
 * its runs of slices (runs->n 0: it visits none); its runs of non-empty
 * cells from pre, or (NULL) found here. With shift (eye rays), the ray
 * takes its samples where the ray caster does, t0 + (j + 1/2 + f) seg
 * (f = *shift on entry: the pixel's jitter, 0 without), each in the
 * layer of the slice that takes it: tk0 moves by *shift (on return),
 * |*shift| <= seg/2 (so every slice still takes one sample). Then a surface, a
 * face of the box or one inside the volume, is cut at the same phase on
 * every ray, not at the slices' (which vary across the image, since the
 * slices are not perpendicular to the view); the light at each sample is
 * then taken so that it does not depend on that phase either (the own
 * light path, eye_light). */
static void ray_setup(const slicer *sl, const double org[3], const double dir[3], double t0, double t1,
                      int hit, int32_t nslices, slice_ray *r, slice_hot *h, const raw_runs *pre, slice_runs *runs,
                      float *shift)
{
    const umbra_volume *vol = sl->fr->vol;
    double so = v3_dot(org, sl->s), sd = v3_dot(dir, sl->s);
    const double jitter = shift ? *shift : 0.0;
    if (shift) *shift = 0.f;
    runs->n = 0;
    r->tk0 = r->dtk = 0.f;
    h->kin = 1;
    h->kout = 0;
    /* A ray with no events is never read again: nothing more to set. */
    if (!hit || fabs(sd) < 1e-9 || (pre && pre->n == 0)) return;
    for (int a = 0; a < 3; a++) {
        r->base[a] = (float)((org[a] - vol->origin[a]) / vol->spacing[a]);
        r->step[a] = (float)(dir[a] / vol->spacing[a]);
    }
    /* Slices are visited only where the ray passes non-empty cells; the
     * segments keep their geometry (clipped to the box, not to the cells). */
    float ta[SLICE_RUNS], tb[SLICE_RUNS];
    int n;
    if (pre) {
        memcpy(ta, pre->ta, (size_t)pre->n * sizeof *ta);
        memcpy(tb, pre->tb, (size_t)pre->n * sizeof *tb);
        n = um_macrocell_runs_widen(r->step, (float)t0, (float)t1, ta, tb, pre->n);
    } else {
        n = um_macrocell_ray_runs(sl->fr->mc, r->base, r->step, (float)t0, (float)t1, ta, tb, SLICE_RUNS);
    }
    if (n == 0) return;
    double tk0 = (sl->c_top - so) / sd, dtk = -sl->d / sd, seg = fabs(dtk);
    if (shift) {
        const double x = t0 + (0.5 + jitter) * seg - tk0, dl = x - seg * floor(x / seg + 0.5);
        *shift = (float)dl;
        tk0 += dl;
    }
    r->t0 = (float)t0;
    r->t1 = (float)t1;
    r->tk0 = (float)tk0;
    r->dtk = (float)dtk;
    h->seg = (float)seg;
    for (int a = 0; a < 3; a++) {
        h->p0[a] = (float)(r->base[a] + (double)r->step[a] * tk0);
        h->dp[a] = (float)((double)r->step[a] * dtk);
    }
    /* Interior slices: t0 + seg/2 <= tk0 + k dtk <= t1 - seg/2, kept a
     * hair inside so that rounding never counts a clipped segment whole. */
    double ka = (t0 + 0.5 * seg - tk0) / dtk, kb = (t1 - 0.5 * seg - tk0) / dtk;
    double klo = ceil(MIN2(ka, kb) + 1e-4), khi = floor(MAX2(ka, kb) - 1e-4);
    /* (NaN-proof: every bound is checked before a conversion) */
    h->kin = !(klo < nslices) ? nslices : klo < 0 ? 0 : (int32_t)klo;
    h->kout = !(khi > -1) ? -1 : khi > nslices - 1 ? nslices - 1 : (int32_t)khi;
    /* Slices whose segment [t_k - seg/2, t_k + seg/2] can meet each run;
     * one extra each way, the exact overlap is checked per sample. Slice
     * order runs against t when dtk < 0: store runs in slice order. */
    int32_t kf[SLICE_RUNS], kl[SLICE_RUNS];
    for (int i = 0; i < n; i++) {
        ka = (ta[i] - 0.5 * seg - tk0) / dtk;
        kb = (tb[i] + 0.5 * seg - tk0) / dtk;
        int slot = dtk > 0 ? i : n - 1 - i;
        /* Bounded on both sides before the conversions: a run past the
         * slices (kf > nslices, kl < -1) stays past them, and merges with
         * nothing, as it would unbounded. MAX2 and MIN2 take the bound
         * for NaN. */
        const double f = MAX2(floor(MIN2(ka, kb)) - 1, 0), g = MIN2(ceil(MAX2(ka, kb)) + 1, nslices - 1);
        kf[slot] = f > nslices + 1.0 ? nslices + 1 : (int32_t)f;
        kl[slot] = g < -2.0 ? -2 : (int32_t)g;
    }
    /* Neighbouring runs may overlap after the extra slices: merge them. */
    int m = 0;
    for (int i = 0; i < n; i++) {
        if (m > 0 && kf[i] <= runs->kl[m - 1] + 1) {
            if (kl[i] > runs->kl[m - 1]) runs->kl[m - 1] = kl[i];
            continue;
        }
        runs->kf[m] = kf[i];
        runs->kl[m++] = kl[i];
    }
    runs->n = m;
}


static int by_first_slice(const void *a, const void *b)
{
    int32_t ka = ((const slice_event *)a)->kf, kb = ((const slice_event *)b)->kf;
    return (ka > kb) - (ka < kb);
}

/* Place row y's n events (stage, in any order; its set-up task's): sorted
 * by their first slice, a counting sort over the row's range of slices,
 * or qsort where that range is wide. */
static void place_events(active_rows *ar, int64_t y, slice_event *stage, int32_t n)
{
    enum { SPAN_MAX = 4096 };
    int32_t lo = INT32_MAX, hi = INT32_MIN, last = -1;
    for (int32_t i = 0; i < n; i++) {
        if (stage[i].kf < lo) lo = stage[i].kf;
        if (stage[i].kf > hi) hi = stage[i].kf;
        if (stage[i].kl > last) last = stage[i].kl;
    }
    const int64_t at = atomic_fetch_add(&ar->used, n);
    ar->start[y] = at;
    ar->row[y] = (row_state){.count = n};
    ar->first[y] = n ? lo : INT32_MAX;
    ar->last[y] = last;
    if (!n) return;
    slice_event *e = ar->ev + at;
    const int64_t span = (int64_t)hi - lo + 1;
    if (span > SPAN_MAX) {
        qsort(stage, (size_t)n, sizeof *stage, by_first_slice);
        memcpy(e, stage, (size_t)n * sizeof *e);
        return;
    }
    int32_t pos[SPAN_MAX + 1];
    memset(pos, 0, (size_t)(span + 1) * sizeof *pos);
    for (int32_t i = 0; i < n; i++) pos[stage[i].kf - lo + 1]++;
    for (int64_t k = 0; k < span; k++) pos[k + 1] += pos[k];
    for (int32_t i = 0; i < n; i++) e[pos[stage[i].kf - lo]++] = stage[i];
}

/* The event lists of h rows, for at most `capacity` events (their rows'
 * set-up tasks place them). */
int um_slice_active_alloc(active_rows *ar, int h, int64_t capacity, um_scratch *sc, int slot)
{
    const char *what = "the slicer's event lists";
    if (um_check_alloc((uint64_t)capacity * (sizeof(slice_event) + 2 * sizeof(int32_t)), what)) return -1;
    ar->start = um_scratch_get(sc, slot, (size_t)h * sizeof(int64_t), what);
    ar->row = um_scratch_get(sc, slot + 1, (size_t)h * sizeof(row_state), what);
    ar->first = um_scratch_get(sc, slot + 2, (size_t)h * 2 * sizeof(int32_t), what);
    ar->ev = um_scratch_get(sc, slot + 3, (size_t)capacity * sizeof(slice_event), what);
    ar->x = um_scratch_get(sc, slot + 4, (size_t)capacity * sizeof(int32_t), what);
    ar->kl = um_scratch_get(sc, slot + 5, (size_t)capacity * sizeof(int32_t), what);
    if (!ar->start || !ar->row || !ar->first || !ar->ev || !ar->x || !ar->kl) return -1;
    ar->last = ar->first + h;
    atomic_init(&ar->used, 0);
    return 0;
}

/* Add the events of row y whose first slice is k to the row's list, which
 * starts at x + start[y] and kl + start[y]; returns its length. */
int32_t um_slice_active_update(active_rows *ar, int y, int32_t k)
{
    const slice_event *ev = ar->ev + ar->start[y];
    const int32_t count = ar->row[y].count;
    int32_t *x = ar->x + ar->start[y], *kl = ar->kl + ar->start[y];
    int32_t e = ar->row[y].entered, n = ar->row[y].nactive;
    for (; e < count && ev[e].kf <= k; e++, n++) {
        x[n] = ev[e].x;
        kl[n] = ev[e].kl;
    }
    ar->row[y].entered = e;
    ar->row[y].nactive = n;
    return n;
}

um_slice_row um_slice_row_at(const slicer *sl, active_rows *ar, int y, int32_t k, const double p[3],
                                   const double du[3], const double dv[3], const double dk[3], const float half[3],
                                   int planes, int worker)
{
    um_slice_row r = {.n = um_slice_active_update(ar, y, k), .k = k, .x = ar->x + ar->start[y],
                         .kl = ar->kl + ar->start[y], .clipped = sl->clipped + (size_t)worker * sl->nclipped_max};
    for (int a = 0; a < 3; a++) {
        r.base[a] = (float)(p[a] + (double)y * dv[a] + (double)k * dk[a]);
        r.du[a] = (float)du[a];
        r.half[a] = half[a];
        r.hi[a] = sl->fr->smp.hi[a];
    }
    r.nplanes = planes ? sl->fr->nplanes : 0;
    for (int i = 0; i < r.nplanes; i++) {
        const double *m = sl->fr->planes[i];
        /* The margin takes the segment's half and float rounding of m.q:
         * a segment that is not surely kept goes to the exact clipped path.
         * With capping (planes 2) three halves: the samples within a
         * segment of a cut face go there too, where eye_flush caps them. */
        double mh = (planes == 2 ? 1.5 : 0.5) * fabs(m[0] * dk[0] + m[1] * dk[1] + m[2] * dk[2]);
        /* Eye rows with light through the cut: also the samples whose own
         * light path (at most d / s.l long) can leave the kept region by
         * this plane (eye_flush ends it there). */
        if (ar == &sl->eye_act && sl->fr->light_cut) {
            const double *l = sl->fr->l, *sp = sl->fr->vol->spacing;
            const double ml = m[0] * l[0] / sp[0] + m[1] * l[1] / sp[1] + m[2] * l[2] / sp[2];
            if (ml > 0) mh += ml * sl->d / sl->sl;
        }
        const double mq = fabs(m[0]) * sl->fr->smp.hi[0] + fabs(m[1]) * sl->fr->smp.hi[1] + fabs(m[2]) * sl->fr->smp.hi[2];
        for (int a = 0; a < 3; a++) r.plane[i][a] = (float)m[a];
        r.plane[i][3] = (float)(m[3] - mh - 1e-5 * (mq + fabs(m[3])));
    }
    return r;
}

/* Up to UM_BATCH rays of one direction: their origins, where they meet
 * the box, and their runs. */
typedef struct {
    int n;
    double org[UM_BATCH][3], t0[UM_BATCH], t1[UM_BATCH];
    int hit[UM_BATCH], enter[UM_BATCH];
    int have_runs;                           /* the vector DDA found them */
    float ta[UM_BATCH * SLICE_RUNS], tb[UM_BATCH * SLICE_RUNS];
    int nruns[UM_BATCH];
    const float *range;                      /* the range map's for the batch's rays, or NULL */
    float ranges[2 * UM_BATCH];           /* (where range points) */
} ray_batch;

/* The batch's runs by the vector DDA, where there is one (ray_setup's
 * scalar DDA finds them otherwise): the same runs, W rays at a time.
 * With a range map (ranges), each ray walks only the stretch between its
 * first and last non-empty cell, and rays that meet none are not walked. */
static void batch_runs(const slicer *sl, const double dir[3], ray_batch *rb)
{
    const um_frame *fr = sl->fr;
    const umbra_volume *vol = fr->vol;
    const um_macrocells *mc = fr->mc;
    rb->have_runs = fr->simd && (double)mc->n[0] * (double)mc->n[1] * (double)mc->n[2] < 2147483647.0;
    if (!rb->have_runs) return;
    float step[3], b[3][UM_BATCH] = {{0}}, t0[UM_BATCH] = {0}, t1[UM_BATCH] = {0};
    const int crosses = !(fabs(v3_dot(dir, sl->s)) < 1e-9);   /* as ray_setup decides */
    for (int a = 0; a < 3; a++) step[a] = (float)(dir[a] / vol->spacing[a]);
    for (int q = 0; q < rb->n; q++) {
        for (int a = 0; a < 3; a++) b[a][q] = (float)((rb->org[q][a] - vol->origin[a]) / vol->spacing[a]);
        if (!rb->hit[q] || !crosses) continue;
        t0[q] = (float)rb->t0[q];
        t1[q] = (float)rb->t1[q];
        if (rb->range && !um_range_widen(rb->range + 2 * q, step, t0[q], t1[q], &t0[q], &t1[q]))
            t0[q] = t1[q] = 0.f;
    }
    fr->simd->walk_runs(mc, step, b[0], b[1], b[2], t0, t1, rb->n, SLICE_RUNS, rb->ta, rb->tb, rb->nruns);
}

/* ray_setup for ray q of the batch, ray x of its row: its runs become
 * events at stage + *nev. Returns whether it has any. */
static int batch_ray_setup(const slicer *sl, const ray_batch *rb, int q, const double dir[3], slice_ray *r,
                           slice_hot *h, int32_t x, slice_event *stage, int32_t *nev, float *shift)
{
    raw_runs pre = {rb->ta + q * SLICE_RUNS, rb->tb + q * SLICE_RUNS, rb->nruns[q]};
    slice_runs runs;
    ray_setup(sl, rb->org[q], dir, rb->t0[q], rb->t1[q], rb->hit[q], sl->nslices, r, h, rb->have_runs ? &pre : NULL,
              &runs, shift);
    for (int i = 0; i < runs.n; i++) stage[(*nev)++] = (slice_event){x, runs.kf[i], runs.kl[i]};
    return runs.n > 0;
}

/* Row y of a range map (2 floats a ray), malloc'd; NULL without a map or
 * memory (the rays then walk all of the box). */
static float *ranges_row(const um_range_map *map, int width, int y)
{
    float *r = map ? malloc((size_t)width * 2 * sizeof *r) : NULL;
    if (r) um_range_tile(map, 0, y, width, 1, r);
    return r;
}

/* Whether a ray whose range (2 floats, or NULL: none known) is this may
 * meet a non-empty cell. */
static int may_meet(const float *range)
{
    return !range || range[0] <= range[1];
}

/* Place the records of a row of w rays, ranges as ranges_row gives them:
 * rec[x] gets ray x's record, -1 for those that meet no non-empty cell.
 * Only rays with a record are set up, so a frame touches the records of
 * the rays that can see something, not of every pixel. */
static void place_records(atomic_llong *used, const float *ranges, int w, int32_t *rec)
{
    int32_t n = 0;
    for (int x = 0; x < w; x++) n += may_meet(ranges ? ranges + 2 * x : NULL);
    int32_t at = (int32_t)atomic_fetch_add(used, n);
    for (int x = 0; x < w; x++) rec[x] = may_meet(ranges ? ranges + 2 * x : NULL) ? at++ : -1;
}

/* The next batch of a row's rays with records, from *x on: their x in
 * xs (rb->n of them, 0 at the row's end), their ranges in the batch (from
 * the row's ranges, or none). The rays passed over meet no non-empty
 * cell: they are not walked or set up at all (sparse volumes have many). */
static int next_batch(const int32_t *rec, const float *ranges, int w, int *x, ray_batch *rb, int32_t *xs)
{
    rb->n = 0;
    for (; *x < w && rb->n < UM_BATCH; (*x)++) {
        if (rec[*x] < 0) continue;
        if (ranges) memcpy(rb->ranges + 2 * rb->n, ranges + 2 * *x, 2 * sizeof(float));
        xs[rb->n++] = *x;
    }
    rb->range = ranges ? rb->ranges : NULL;
    return rb->n;
}

/* Set up light ray j's row of the light buffer (a pool task). */
void um_slice_light_ray_row(void *ctx, int64_t j, int worker)
{
    slicer *sl = ctx;
    const double *l = sl->fr->l;
    ray_batch rb;
    float *ranges = ranges_row(sl->light_ranges, sl->lw, (int)j);
    int32_t *rec = sl->light_rec + (size_t)j * sl->lw, nev = 0;
    slice_event *stage = sl->stage + (size_t)worker * sl->stage_cap;
    place_records(&sl->light_used, ranges, sl->lw, rec);
    /* Where each texel's light ray enters the box (light_depth), as
     * um_own_light's top measures it: (c - c_origin) / s.l where the ray
     * leaves the last of the box's slabs towards the light. Rays that miss
     * the box get the same (the faces' planes extended), so that the entry
     * is linear across the texels of one face and continues past its edges. */
    const umbra_volume *vol = sl->fr->vol;
    const int cut = sl->fr->opt->clip_shadows;    /* light passes what the planes remove */
    const double c_org = v3_dot(vol->origin, sl->s), sl_ = v3_dot(sl->s, l);
    for (int i = 0; i < sl->lw; i++) {
        double org[3], t = INFINITY;
        for (int a = 0; a < 3; a++) org[a] = sl->lbase[a] + sl->ts * (i * sl->lu[a] + (double)j * sl->lv[a]);
        for (int a = 0; a < 3; a++) {
            if (fabs(l[a]) < 1e-12) continue;
            double b0 = vol->origin[a], b1 = vol->origin[a] + (double)(vol->dims[a] - 1) * vol->spacing[a];
            double ta = (b0 - org[a]) / l[a], tb = (b1 - org[a]) / l[a];
            t = fmin(t, fmax(ta, tb));
        }
        /* With light through the cut, where the light enters the kept
         * region: a plane m.q <= e (index space q = (x - origin) / spacing)
         * the ray leaves towards the light ends it sooner. */
        for (int k = 0; cut && k < sl->fr->nplanes; k++) {
            const double *m = sl->fr->planes[k];
            double nl = 0, nq = 0;
            for (int a = 0; a < 3; a++) {
                nl += m[a] / vol->spacing[a] * l[a];
                nq += m[a] * (org[a] - vol->origin[a]) / vol->spacing[a];
            }
            if (nl > 1e-12) t = fmin(t, (m[3] - nq) / nl);
        }
        double x[3] = {org[0] + t * l[0], org[1] + t * l[1], org[2] + t * l[2]};
        sl->entry[(size_t)j * sl->lw + i] = (float)((v3_dot(x, sl->s) - c_org) / sl_);
    }
    int32_t xs[UM_BATCH];
    for (int i = 0; i < sl->lw;) {
        if (!next_batch(rec, ranges, sl->lw, &i, &rb, xs)) break;
        for (int q = 0; q < rb.n; q++) {
            for (int a = 0; a < 3; a++)
                rb.org[q][a] = sl->lbase[a] + sl->ts * (xs[q] * sl->lu[a] + (double)j * sl->lv[a]);
            rb.t0[q] = rb.t1[q] = 0;
            rb.hit[q] = um_box_clip(sl->fr->vol, rb.org[q], l, -INFINITY, &rb.t0[q], &rb.t1[q]) &&
                        (!cut || clip_to_planes(sl->fr, rb.org[q], l, &rb.t0[q], &rb.t1[q], &rb.enter[q]));
        }
        batch_runs(sl, l, &rb);
        for (int q = 0; q < rb.n; q++) {
            slice_hot unused;   /* light rays' samples come from light_p... */
            batch_ray_setup(sl, &rb, q, l, &sl->light[rec[xs[q]]], &unused, xs[q], stage, &nev, NULL);
        }
    }
    free(ranges);
    place_events(&sl->light_act, j, stage, nev);
}

/* Set up the eye rays of image row y (a pool task). */
void um_slice_eye_ray_row(void *ctx, int64_t y, int worker)
{
    slicer *sl = ctx;
    um_frame *fr = sl->fr;
    ray_batch rb;
    double dir[3];
    float *ranges = ranges_row(sl->eye_ranges, sl->img->width, (int)y);
    int32_t *rec = sl->eye_rec + (size_t)y * sl->img->width, nev = 0;
    slice_event *stage = sl->stage + (size_t)worker * sl->stage_cap;
    place_records(&sl->eye_used, ranges, sl->img->width, rec);
    memset(sl->eye_shift + (size_t)y * sl->img->width, 0, (size_t)sl->img->width * sizeof(float));
    /* The rays that meet the box, as the ray caster counts them: an
     * orthographic camera's by the row (its rays without a record are not
     * clipped at all), a perspective one's (all rays have records) by the
     * batches. */
    int64_t hits = 0;
    if (!fr->cam.perspective) {
        int xa, xb;
        um_camera_row_hits(&fr->cam, fr->vol, (int)y, &xa, &xb);
        hits = xb >= xa ? xb - xa + 1 : 0;
    }
    int32_t xs[UM_BATCH];
    for (int x = 0; x < sl->img->width;) {
        if (!next_batch(rec, ranges, sl->img->width, &x, &rb, xs)) break;
        for (int q = 0; q < rb.n; q++) {
            um_camera_ray(&fr->cam, xs[q] + 0.5, (double)y + 0.5, rb.org[q], dir);
            rb.t0[q] = rb.t1[q] = 0;
            rb.hit[q] = um_box_clip(fr->vol, rb.org[q], dir, 0.0, &rb.t0[q], &rb.t1[q]) &&
                        clip_to_planes(fr, rb.org[q], dir, &rb.t0[q], &rb.t1[q], &rb.enter[q]);
            if (fr->cam.perspective) hits += rb.hit[q];
        }
        rb.have_runs = 0;
        if (!fr->cam.perspective) batch_runs(sl, dir, &rb);   /* one direction for all */
        for (int q = 0; q < rb.n; q++) {
            const int32_t at = rec[xs[q]];
            slice_ray *r = &sl->eye[at];
            double rel[3];
            if (fr->cam.perspective) um_camera_ray(&fr->cam, xs[q] + 0.5, (double)y + 0.5, rb.org[q], dir);
            float *shift = sl->eye_shift + (size_t)y * sl->img->width + xs[q];
            *shift = fr->opt->jitter ? (float)um_ray_jitter(xs[q], (int)y) : 0.f;   /* as the ray caster's */
            if (!batch_ray_setup(sl, &rb, q, dir, r, &sl->eye_hot[at], xs[q], stage, &nev, shift))
                continue;  /* never visited */
            /* Capping, as the ray caster's (cap_normal): phong and hybrid
             * shade the samples at the cut face the ray enters by with the
             * plane's normal. */
            r->cap = fr->sh.needs_gradient && rb.hit[q] ? rb.enter[q] : -1;
            for (int a = 0; a < 3; a++) rel[a] = rb.org[q][a] - sl->lbase[a];
            r->ub = (float)(v3_dot(rel, sl->lu) / sl->ts);
            r->us = (float)(v3_dot(dir, sl->lu) / sl->ts);
            r->vb = (float)(v3_dot(rel, sl->lv) / sl->ts);
            r->vs = (float)(v3_dot(dir, sl->lv) / sl->ts);
            slice_uv *uv = &sl->eye_uv[at];
            uv->u0 = (float)(r->ub + (double)r->us * r->tk0);
            uv->du = (float)((double)r->us * r->dtk);
            uv->v0 = (float)(r->vb + (double)r->vs * r->tk0);
            uv->dv = (float)((double)r->vs * r->dtk);
        }
    }
    free(ranges);
    fr->count[worker].rays += hits;
    place_events(&sl->eye_act, y, stage, nev);
}
