/* render_slice.c -- half-angle slicing (Kniss, Premoze, Hansen, Ebert),
 * DESIGN 5. Slices are planes perpendicular to the half-angle vector s,
 * taken in order from the light side. For each slice, every view ray's
 * sample on that plane is shaded with the light read (bilinearly) from a
 * 2D light buffer perpendicular to l and composited into the eye buffer;
 * then the light buffer is attenuated by the slice. Eye rays are composited
 * front to back when the light is on the viewer's side (v.l >= 0), back to
 * front otherwise. Threads split each slice; slices stay in order.
 *
 * Each slice visits only the rays active on it (event lists, per row).
 * Light rays are parallel, and so are the eye rays of an orthographic
 * camera: a row's samples on a slice are then affine in the ray's place
 * in the row, and light_row / eye_row (vector kernels where the CPU has
 * them) take them W at a time. The rest -- segments the box clips,
 * perspective cameras, chromatic light -- goes through per-ray records
 * and batches (slice_sample, eye_flush). With --classify preintegrated
 * every eye sample takes that path (preint_sample, eye_flush_preint) and
 * every light sample the scalar light_row_preint: a segment runs between
 * consecutive slices, its end towards the previous one kept per pixel or
 * texel (slice_prev). */
#include "render/slice/slicer.h"

/* Where the light rays' samples lie: light ray (i, j) starts at texel
 * (i, j)'s centre, lbase + ts (i lu + j lv), and crosses slice k at
 * tk0 + k dtk (as ray_setup has it), so its sample there is affine in
 * i, j and k. */
static void light_geometry(slicer *sl)
{
    const umbra_volume *vol = sl->fr->vol;
    const double *l = sl->fr->l;
    double sd = v3_dot(l, sl->s), dtk = -sl->d / sd;
    double lbs = v3_dot(sl->lbase, sl->s), lus = v3_dot(sl->lu, sl->s), lvs = v3_dot(sl->lv, sl->s);
    sl->light_seg = (float)fabs(dtk);
    for (int a = 0; a < 3; a++) {
        double step = l[a] / vol->spacing[a];
        sl->light_p[a] = (sl->lbase[a] - vol->origin[a]) / vol->spacing[a] + step * (sl->c_top - lbs) / sd;
        sl->light_du[a] = sl->ts * (sl->lu[a] / vol->spacing[a] - step * lus / sd);
        sl->light_dv[a] = sl->ts * (sl->lv[a] / vol->spacing[a] - step * lvs / sd);
        sl->light_dk[a] = step * dtk;
        sl->light_half[a] = (float)fabs(0.5 * sl->light_dk[a]);
    }
    /* The kernels take one channel, whole segments of the table's length. */
    sl->light_vector = sl->fr->simd && sl->channels == 1 && sl->light_is_nominal && !sl->light_preint &&
                       fabsf(sl->light_seg - sl->fr->lut.d) < 1e-6f * sl->fr->lut.d;
}

/* With an orthographic camera the eye rays are parallel and start on a
 * plane, so (as for the light rays) their samples and light-buffer
 * coordinates are affine in x, y and k. The fast path takes one light
 * channel and whole segments of the table's length. */
static void eye_geometry(slicer *sl)
{
    um_frame *fr = sl->fr;
    const umbra_volume *vol = fr->vol;
    double org[3], dir[3], ox[3], oy[3];
    um_camera_ray(&fr->cam, 0.5, 0.5, org, dir);
    um_camera_ray(&fr->cam, 1.5, 0.5, ox, dir);
    um_camera_ray(&fr->cam, 0.5, 1.5, oy, dir);
    for (int a = 0; a < 3; a++) { ox[a] -= org[a]; oy[a] -= org[a]; }
    double sd = v3_dot(dir, sl->s), dtk = -sl->d / sd, rel[3];
    if (fr->cam.perspective || fabs(sd) < 1e-9) return;
    double os = v3_dot(org, sl->s), oxs = v3_dot(ox, sl->s), oys = v3_dot(oy, sl->s);
    for (int a = 0; a < 3; a++) {
        double step = dir[a] / vol->spacing[a];
        sl->eye_p[a] = (org[a] - vol->origin[a]) / vol->spacing[a] + step * (sl->c_top - os) / sd;
        sl->eye_du[a] = ox[a] / vol->spacing[a] - step * oxs / sd;
        sl->eye_dv[a] = oy[a] / vol->spacing[a] - step * oys / sd;
        sl->eye_dk[a] = step * dtk;
        sl->eye_ds[a] = step;
        sl->eye_half[a] = (float)fabs(0.5 * sl->eye_dk[a]);
        rel[a] = org[a] - sl->lbase[a];
    }
    const double *axis[2] = {sl->lu, sl->lv};
    for (int c = 0; c < 2; c++) {
        double dl = v3_dot(dir, axis[c]) / sl->ts;
        sl->uv_p[c] = v3_dot(rel, axis[c]) / sl->ts + dl * (sl->c_top - os) / sd;
        sl->uv_du[c] = v3_dot(ox, axis[c]) / sl->ts - dl * oxs / sd;
        sl->uv_dv[c] = v3_dot(oy, axis[c]) / sl->ts - dl * oys / sd;
        sl->uv_dk[c] = dl * dtk;
        sl->uv_ds[c] = dl;
    }
    float seg = (float)fabs(dtk);
    /* (Pre-integration takes the records' path: eye_rows_preint.) */
    sl->eye_affine = !fr->lut.pre && sl->channels == 1 && sl->light_is_nominal && fabsf(seg - fr->lut.d) < 1e-6f * fr->lut.d &&
                     (uint64_t)sl->lw * sl->lh < (uint64_t)1 << 30 && (uint64_t)sl->img->width * 4 < (uint64_t)1 << 30;
}

/* The geometry of an eye sample's own light path (um_own_light): slice
 * k's layer spans c_k - d/2 .. c_k + d/2 along s (c = x.s), the light
 * side at c_k + d/2, and a light path of length t climbs t s.l in c. The
 * eye samples of slice k read the light buffer as it was at the top of
 * slice k - 1 (um_render_slices), so own.top of slice k is that top,
 * c_k + 3d/2. */
static void own_light_setup(slicer *sl)
{
    const um_frame *fr = sl->fr;
    const umbra_volume *vol = fr->vol;
    const double sl_ = v3_dot(sl->s, fr->l), c_org = v3_dot(vol->origin, sl->s);
    for (int a = 0; a < 3; a++) {
        sl->own.tops[a] = (float)(sl->s[a] * vol->spacing[a] / sl_);
        const double step = fr->l[a] / vol->spacing[a];   /* index units per unit of light path */
        sl->own.step[a] = (float)step;
        if (fabs(step) * fr->min_spacing < 1e-9) {
            sl->own.exit[a] = 1e30f;
            sl->own.inv[a] = 1.f;
        } else {
            sl->own.exit[a] = step > 0 ? fr->smp.hi[a] : 0.f;
            sl->own.inv[a] = (float)(1.0 / step);
        }
    }
    sl->own_top0 = (sl->c_top + 1.5 * sl->d - c_org) / sl_;
    sl->own_dtop = -sl->d / sl_;
}

/* The light buffer's plane (um_light_plane): perpendicular to l,
 * covering the projected volume plus a texel of margin each side, texels
 * square. */
void um_slice_light_plane(const um_frame *fr, int width, int height, um_light_plane *lp)
{
    const umbra_volume *vol = fr->vol;
    const double *l = fr->l;
    /* The buffer's rows run along the image's (u along the camera's right,
     * v down the image): the light an image row reads then lies in a few
     * buffer rows, not across the buffer, and on several threads mostly
     * in rows the same thread updates (the pool's shares fall alike for
     * both). */
    const double rl = v3_dot(fr->cam.right, l);
    for (int a = 0; a < 3; a++) lp->lu[a] = fr->cam.right[a] - rl * l[a];
    if (v3_normalize(lp->lu) < 0.1) {            /* light (nearly) along the image's rows */
        double helper[3] = {0, 0, 1};
        if (fabs(l[2]) > 0.9) { helper[0] = 1; helper[2] = 0; }
        v3_cross(l, helper, lp->lu);
        v3_normalize(lp->lu);
    }
    v3_cross(l, lp->lu, lp->lv);
    if (v3_dot(lp->lv, fr->cam.up) > 0) for (int a = 0; a < 3; a++) lp->lv[a] = -lp->lv[a];
    double umin = INFINITY, umax = -INFINITY, vmin = INFINITY, vmax = -INFINITY;
    for (int corner = 0; corner < 8; corner++) {
        double x[3];
        for (int a = 0; a < 3; a++)
            x[a] = vol->origin[a] + ((corner >> a) & 1) * (double)(vol->dims[a] - 1) * vol->spacing[a];
        double u = v3_dot(x, lp->lu), v = v3_dot(x, lp->lv);
        umin = fmin(umin, u); umax = fmax(umax, u);
        vmin = fmin(vmin, v); vmax = fmax(vmax, v);
    }
    double ext = fmax(umax - umin, vmax - vmin);
    if (!(ext > 0)) ext = 1;
    /* Default: the image's size, but no finer than LIGHT_TEXELS_PER_VOXEL
     * across the volume's projected extent: the light cannot vary faster
     * than the (trilinear) volume it passes, and a small volume in a big
     * image would otherwise pay for light samples that add nothing
     * (docs/NOTES.md, "The default light buffer"). */
    int n = fr->opt->light_buffer;
    if (n <= 0) {
        n = width > height ? width : height;
        double cap = ceil(LIGHT_TEXELS_PER_VOXEL * ext / fr->min_spacing) + 1;
        if (cap < n) n = (int)cap;
        if (n < 2) n = 2;
    }
    lp->ts = ext / (n > 1 ? n - 1 : 1);
    /* One texel of margin on each side so bilinear lookups at the edges
     * read light that has passed nothing. */
    lp->lw = (int)ceil((umax - umin) / lp->ts) + 3;
    lp->lh = (int)ceil((vmax - vmin) / lp->ts) + 3;
    for (int a = 0; a < 3; a++)
        lp->lbase[a] = (umin - lp->ts) * lp->lu[a] + (vmin - lp->ts) * lp->lv[a];
}

/* The light buffer: a plane perpendicular to l covering the projected
 * volume, texels square, the longer side light_buffer texels. */
static int light_buffer_setup(slicer *sl, int32_t nslices)
{
    um_frame *fr = sl->fr;
    double *l = fr->l;
    um_light_plane lp;
    um_slice_light_plane(fr, sl->img->width, sl->img->height, &lp);
    memcpy(sl->lu, lp.lu, sizeof lp.lu);
    memcpy(sl->lv, lp.lv, sizeof lp.lv);
    memcpy(sl->lbase, lp.lbase, sizeof lp.lbase);
    sl->ts = lp.ts;
    sl->lw = lp.lw;
    sl->lh = lp.lh;
    sl->channels = fr->lut.chroma ? 3 : 1;
    size_t texels = (size_t)sl->lw * sl->lh;
    if (texels > INT32_MAX) return umbra_error_set("a light buffer of %d x %d texels is too large", sl->lw, sl->lh);
    uint64_t bytes = (uint64_t)texels * (sizeof(slice_ray) + sizeof(int32_t) + (2 * sl->channels + 1) * sizeof(float));
    if (um_check_alloc(bytes, "the light buffer")) return -1;
    /* Everything the slicer allocates, counted together (each array is
     * also checked alone): the light buffer's records and light, the eye
     * rays' records, both event lists at their capacity (SLICE_RUNS runs
     * a ray). Only the records of rays that meet a non-empty cell and the
     * events placed are touched (docs/NOTES.md, "What a half-angle frame
     * holds"), but a dense volume touches nearly all of it. */
    const uint64_t npix = (uint64_t)sl->img->width * sl->img->height, event = sizeof(slice_event) + 2 * sizeof(int32_t);
    const uint64_t eye = sizeof(slice_ray) + sizeof(slice_hot) + sizeof(slice_uv) + sizeof(int32_t) + sizeof(float);
    const uint64_t total = bytes + (uint64_t)texels * SLICE_RUNS * event + npix * (eye + SLICE_RUNS * event);
    if (um_check_alloc(total, "half-angle slicing's light buffer, ray records and event lists")) return -1;
    um_scratch *sc = fr->scratch;
    const char *what = "the light buffer";
    sl->tau = um_scratch_get(sc, S_L, texels * sl->channels * sizeof(float), what);
    sl->entry = um_scratch_get(sc, S_ENTRY, texels * sizeof(float), what);
    sl->light = um_scratch_get(sc, S_LIGHT, texels * sizeof(slice_ray), what);
    sl->light_rec = um_scratch_get(sc, S_LIGHT_REC, texels * sizeof(int32_t), what);
    sl->stage_cap = (size_t)(sl->lw > sl->img->width ? sl->lw : sl->img->width) * SLICE_RUNS;
    sl->stage = um_scratch_get(sc, S_STAGE, (size_t)um_pool_threads(fr->pool) * sl->stage_cap * sizeof(slice_event),
                                  what);
    /* + UM_MAX_LANES: the kernels store whole vectors at the list's end. */
    sl->nclipped_max = (sl->lw > sl->img->width ? sl->lw : sl->img->width) + UM_MAX_LANES;
    sl->clipped = um_scratch_get(sc, S_CLIPPED, (size_t)um_pool_threads(fr->pool) * sl->nclipped_max * sizeof(int32_t), what);
    if (fr->opt->light_blur > 0) sl->tmp = um_scratch_get(sc, S_TMP, texels * sl->channels * sizeof(float), what);
    if (!sl->tau || !sl->entry || !sl->light || !sl->light_rec || !sl->stage || !sl->clipped || (fr->opt->light_blur > 0 && !sl->tmp) ||
        um_slice_active_alloc(&sl->light_act, sl->lh, (int64_t)texels * SLICE_RUNS, sc, S_LIGHT_ACT))
        return -1;
    for (size_t t = 0; t < texels * sl->channels; t++) sl->tau[t] = 0.f;
    light_geometry(sl);
    eye_geometry(sl);
    um_ray_grid g = {.width = sl->lw, .height = sl->lh};
    for (int a = 0; a < 3; a++) {
        g.o[a] = sl->lbase[a];
        g.ox[a] = sl->ts * sl->lu[a];
        g.oy[a] = sl->ts * sl->lv[a];
        g.dir[a] = l[a];
    }
    if (fr->simd && !(sl->light_ranges = um_range_map_new(fr->vol, fr->mc, &g, 1))) return -1;
    um_pool_run(fr->pool, sl->lh, um_slice_light_ray_row, sl);
    um_range_map_free(sl->light_ranges);
    sl->light_ranges = NULL;
    /* --light-blur R: R texels of spread (standard deviation) per voxel of
     * depth the light travels; one slice is d / s.l of depth. */
    double R = fr->opt->light_blur;
    sl->blur_var_per_slice = R * R * (sl->d / sl->sl) / fr->min_spacing;
    return 0;
}

/* The tasks (ROWS_PER_TASK rows each, of h) from the first to the last
 * with a row that slice k visits: how many, the first in *first. The
 * pool splits a run's tasks evenly between the threads, so the split
 * follows the rows that have work, not the whole image's. */
static int64_t slice_tasks(const active_rows *ar, int h, int32_t k, int64_t *first)
{
    int ya = -1, yb = -1;
    for (int y = 0; y < h; y++)
        if (k >= ar->first[y] && k <= ar->last[y]) {
            if (ya < 0) ya = y;
            yb = y;
        }
    *first = ya < 0 ? 0 : ya / ROWS_PER_TASK;
    return ya < 0 ? 0 : yb / ROWS_PER_TASK - *first + 1;
}

/* The extinction of lut integrated from entry 0 to each entry (the
 * trapezoid of a piecewise linear function: exact), for um_own_sigma;
 * NULL when out of memory. */
static float *cum_table(const um_lut *lut)
{
    float *cum = malloc((size_t)lut->n * sizeof *cum);
    if (!cum) return NULL;
    double acc = 0;
    cum[0] = 0.f;
    for (int i = 1; i < lut->n; i++) {
        acc += 0.5 * ((double)lut->sigma[i - 1] + lut->sigma[i]);
        cum[i] = (float)acc;
    }
    return cum;
}

int um_render_slices(um_frame *fr, umbra_image *img, umbra_stats *st)
{
    slicer sl;
    memset(&sl, 0, sizeof sl);
    atomic_init(&sl.eye_used, 0);
    atomic_init(&sl.light_used, 0);
    sl.fr = fr;
    sl.img = img;
    const umbra_volume *vol = fr->vol;
    double v[3] = {-fr->cam.forward[0], -fr->cam.forward[1], -fr->cam.forward[2]};
    sl.front = v3_dot(v, fr->l) >= 0;
    for (int a = 0; a < 3; a++) sl.s[a] = fr->l[a] + (sl.front ? v[a] : -v[a]);
    if (v3_normalize(sl.s) < 1e-9) for (int a = 0; a < 3; a++) sl.s[a] = fr->l[a];  /* light exactly behind */
    sl.sl = (float)v3_dot(sl.s, fr->l);
    if (fr->cam.perspective && fr->opt->perspective_fov >= 90)
        return umbra_error_set("half-angle shadows need a perspective field of view below 90 degrees");
    /* Slice spacing: the view-ray spacing at the image centre is the step.
     * Since |s.v| = s.l, light segments are then exactly dt long too. */
    sl.d = fr->dt * fabs(v3_dot(sl.s, v));
    sl.light_is_nominal = fabs(sl.d / sl.sl - fr->dt) < 1e-6 * fr->dt;
    float vf[3] = {(float)v[0], (float)v[1], (float)v[2]};
    um_view_init(&fr->sh, vf, &sl.view);
    sl.batch = fr->simd ? fr->simd->lanes : UM_BATCH;

    double cmin = INFINITY, cmax = -INFINITY;
    for (int corner = 0; corner < 8; corner++) {
        double x[3];
        for (int a = 0; a < 3; a++)
            x[a] = vol->origin[a] + ((corner >> a) & 1) * (double)(vol->dims[a] - 1) * vol->spacing[a];
        double c = v3_dot(x, sl.s);
        cmin = fmin(cmin, c);
        cmax = fmax(cmax, c);
    }
    /* Slices at the centres of layers of thickness d, from the light side. */
    double nsl = ceil((cmax - cmin) / sl.d) + 1;
    if (nsl > 1e7) return umbra_error_set("the step is too small: %.3g slices", nsl);
    int32_t nslices = (int32_t)nsl;
    sl.c_top = cmax + 0.5 * ((double)nslices * sl.d - (cmax - cmin)) - 0.5 * sl.d;

    sl.nslices = nslices;
    own_light_setup(&sl);
    /* Pre-integration: the light buffer's segments too (on test_jitter's
     * sphere at step 1, RMSE 0.0054 against 0.0142 with post-classified
     * light; docs/NOTES.md). */
    sl.light_preint = fr->lut.pre != NULL;
    if (light_buffer_setup(&sl, nslices)) return -1;
    size_t npix = (size_t)img->width * img->height;
    size_t eye_bytes = sizeof(slice_ray) + sizeof(slice_hot) + sizeof(slice_uv) + sizeof(int32_t) + sizeof(float);
    if (npix > INT32_MAX) return umbra_error_set("half-angle slicing takes at most %d pixels", INT32_MAX);
    if (um_check_alloc((uint64_t)npix * eye_bytes, "the slicer's eye rays")) return -1;
    um_scratch *sc = fr->scratch;
    sl.eye = um_scratch_get(sc, S_EYE, npix * sizeof(slice_ray), "the eye rays");
    sl.eye_hot = um_scratch_get(sc, S_EYE_HOT, npix * sizeof(slice_hot), "the eye rays");
    sl.eye_uv = um_scratch_get(sc, S_EYE_UV, npix * sizeof(slice_uv), "the eye rays");
    sl.eye_rec = um_scratch_get(sc, S_EYE_REC, npix * sizeof(int32_t), "the eye rays");
    sl.eye_shift = um_scratch_get(sc, S_EYE_SHIFT, npix * sizeof(float), "the eye rays");
    if (!sl.eye || !sl.eye_hot || !sl.eye_uv || !sl.eye_rec || !sl.eye_shift ||
        um_slice_active_alloc(&sl.eye_act, img->height, (int64_t)npix * SLICE_RUNS, sc, S_EYE_ACT))
        return -1;
    if (fr->simd && !fr->cam.perspective) {
        um_ray_grid g;
        um_ray_grid_camera(&fr->cam, &g);
        if (!(sl.eye_ranges = um_range_map_new(fr->vol, fr->mc, &g, 1))) return -1;
    }
    um_pool_run(fr->pool, img->height, um_slice_eye_ray_row, &sl);
    um_range_map_free(sl.eye_ranges);
    sl.eye_ranges = NULL;
    st->light_bytes = (size_t)sl.lw * sl.lh * (sizeof(slice_ray) + ((size_t)sl.channels * (sl.tmp ? 2 : 1) + 1) * sizeof(float));

    if (fr->lut.pre) {
        /* Zeroed: no ray has sampled an end yet (slice_prev). */
        if (um_check_alloc((uint64_t)npix * sizeof(slice_prev), "the pre-integrated eye values")) return -1;
        if (!(sl.eye_prev = calloc(npix, sizeof *sl.eye_prev)))
            return umbra_error_set("out of memory for the pre-integrated eye values");
        const um_preint *t = fr->lut.pre;
        sl.light_prev = calloc((size_t)sl.lw * sl.lh, sizeof *sl.light_prev);
        sl.pre_sigma = malloc((size_t)t->n * t->n * sizeof *sl.pre_sigma);
        if (!sl.light_prev || !sl.pre_sigma) {
            free(sl.eye_prev);
            free(sl.light_prev);
            free(sl.pre_sigma);
            return umbra_error_set("out of memory for the pre-integrated light values");
        }
        /* Opaque entries are held at alpha 1 - 6e-8 (depth 16.6 per d):
         * far past UM_LIGHT_GONE_DEPTH, and finite. */
        for (size_t e = 0; e < (size_t)t->n * t->n; e++) {
            const double a = t->rgba[4 * e + 3];
            sl.pre_sigma[e] = a > 0 ? (float)(-log1p(-fmin(a, 1 - 6e-8)) / fr->lut.d) : 0.f;
        }
    }

    /* The 1D tables' extinction integrated over their entries: the own
     * light paths' mean extinction with post-classification (slice.h's
     * um_own_sigma). */
    int rc = 0;
    if (!fr->lut.pre) {
        if (!fr->lut.tf2d) rc |= !(sl.cum = cum_table(&fr->lut));
        for (int k = 0; k < fr->nchan && k < 4; k++) rc |= !(sl.cum_ch[k] = cum_table(&fr->chan[k].lut));
        if (rc) rc = umbra_error_set("out of memory for the light's extinction tables");
    }

    /* Slice k's eye samples are taken before the light passes slice k - 1:
     * they read the buffer at the top of slice k - 1 and cross the rest
     * by their own light path, at least a slice long (docs/NOTES.md, "No
     * slice bands on surfaces inside the volume"). The last slice's light
     * pass would light nothing. */
    for (int32_t k = 0; k < nslices && !rc; k++) {
        if (um_progress(fr, "slicing", k, nslices, 0)) { rc = um_cancel_error(); break; }
        sl.k = k;                       /* the slice the rows work on */
        um_pool_run(fr->pool, slice_tasks(&sl.eye_act, img->height, k, &sl.eye_task0), um_slice_eye_rows, &sl);
        if (k == 0) continue;
        sl.k = k - 1;
        um_pool_run(fr->pool, slice_tasks(&sl.light_act, sl.lh, k - 1, &sl.light_task0), um_slice_light_rows, &sl);
        if (sl.blur_var_per_slice > 0) rc = um_slice_blur_light(&sl, k == nslices - 1);
    }
    free(sl.kernel);
    free(sl.cum);
    for (int k = 0; k < 4; k++) free(sl.cum_ch[k]);
    free(sl.eye_prev);
    free(sl.light_prev);
    free(sl.pre_sigma);
    return rc;
}
