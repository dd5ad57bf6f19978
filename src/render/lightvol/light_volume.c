/* light_volume.c -- pass 1 of the two-pass method (DESIGN 5): sweep the
 * grid in layers from the light side. The light at a node is the light at
 * the point `hop` layers nearer the light along l (bilinear in that layer,
 * 1 outside the grid), attenuated over the segment between them, marched
 * at the light step (the view step unless --shadow-step sets it; at half
 * the lookup's reach on grids coarser than that).
 * Nodes store it in 16 bits (light_grid.h, um_light_q16).
 *
 * Why hops of several layers: every bilinear lookup smears the light a
 * little (numerical diffusion), an error proportional to the number of
 * lookups along a light path. Hopping k layers costs k times the samples
 * per node but divides that error by k; tying k to 1/(light step) makes the grid
 * converge to the shadow-ray reference as the step shrinks, at a cost far
 * below refining the grid (8x the nodes per halving). Up to twice that
 * hop is taken where its offsets into the layer lie nearer whole nodes
 * (pick_hop). */
#include "render/lightvol/light_volume.h"
#include "render/core/tf2d_table.h"
#include "render/skip/macrocell.h"
#include "render/frame/medium.h"
#include "umbra.h"

#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static uint64_t fnv(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) { h ^= p[i]; h *= 1099511628211ull; }
    return h;
}

static void grid_dims_of(const int64_t dims[3], double f, int64_t n[3])
{
    for (int a = 0; a < 3; a++) {
        int64_t d = dims[a];
        n[a] = d <= 1 ? 1 : (int64_t)llround((double)(d - 1) * f) + 1;
        if (n[a] < 2 && d > 1) n[a] = 2;
    }
}

/* The volume whose box the grid covers: vol, or a brick render's whole. */
static const umbra_volume *box_of(const um_frame *fr)
{
    return fr->brick.on ? fr->brick.whole : fr->vol;
}

static void grid_dims(const um_frame *fr, int64_t n[3])
{
    grid_dims_of(box_of(fr)->dims, fr->opt->light_grid_scale, n);
}

/* The voxels beyond a brick's own region that its nodes' segments (hop
 * layers towards the light: at most hop / to_grid voxels along any axis,
 * as the sweep axis is the one l crosses fastest in grid units) and its
 * samples' lookups (two layers: 2 / to_grid) read, with the trilinear
 * cell and the gradient's neighbours, and a voxel for rounding. */
static int64_t ghost_voxels(int64_t hop, int64_t d, int64_t n)
{
    if (d <= 1 || n <= 1) return 2;
    const double to_grid = (double)(n - 1) / (double)(d - 1);
    return (int64_t)ceil((double)((hop > 2 ? hop : 2) + 3) / to_grid) + 2;
}

int64_t umbra_light_ghost(const int64_t whole_dims[3], const umbra_render_options *o)
{
    const double light_step = o->shadow_step > 0 ? o->shadow_step : o->step;
    int64_t n[3], k0 = light_step > 0 ? (int64_t)llround(1.0 / light_step) : 1, g = 2;
    if (k0 < 1) k0 = 1;
    grid_dims_of(whole_dims, o->light_grid_scale, n);
    for (int a = 0; a < 3; a++) {
        const int64_t v = ghost_voxels(2 * k0, whole_dims[a], n[a]);    /* pick_hop takes at most 2 k0 */
        if (v > g) g = v;
    }
    return g;
}

uint64_t um_light_grid_key(const um_frame *fr)
{
    uint64_t h = 14695981039346656037ull;
    int64_t n[3];
    grid_dims(fr, n);
    h = fnv(h, &fr->vol->data, sizeof fr->vol->data);
    h = fnv(h, &fr->vol->generation, sizeof fr->vol->generation);
    h = fnv(h, fr->vol->dims, sizeof fr->vol->dims);
    h = fnv(h, fr->vol->spacing, sizeof fr->vol->spacing);
    h = fnv(h, n, sizeof n);
    h = fnv(h, fr->l, sizeof fr->l);
    h = fnv(h, &fr->dt_light, sizeof fr->dt_light);
    h = fnv(h, &fr->lut.lo, sizeof fr->lut.lo);
    h = fnv(h, &fr->lut.scale, sizeof fr->lut.scale);
    h = fnv(h, fr->lut.sigma, (size_t)fr->lut.n * sizeof(float));
    if (fr->lut.chroma) h = fnv(h, fr->lut.chroma, 3 * (size_t)fr->lut.n * sizeof(float));
    h = fnv(h, &fr->lut.ngrad, sizeof fr->lut.ngrad);
    if (fr->lut.ngrad > 0) h = fnv(h, fr->lut.grad, 2 * (size_t)fr->lut.ngrad * sizeof(float));
    if (fr->lut.tf2d) h = fnv(h, fr->lut.tf2d->e, 4 * (size_t)fr->lut.tf2d->nv * fr->lut.tf2d->ng * sizeof(float));
    if (fr->labels) {                 /* the label map and its table */
        const um_label_field *L = fr->labels;
        h = fnv(h, &L->data, sizeof L->data);
        h = fnv(h, &L->generation, sizeof L->generation);
        h = fnv(h, &L->only, sizeof L->only);
        h = fnv(h, L->tab, 4 * (size_t)L->nvals * sizeof(float));
    }
    for (int k = 0; k < fr->nchan; k++) {    /* the extra channels and their tables */
        const um_channel *ch = &fr->chan[k];
        h = fnv(h, &ch->smp.data, sizeof ch->smp.data);
        h = fnv(h, &fr->opt->channel[k + 1]->generation, sizeof fr->opt->channel[k + 1]->generation);
        h = fnv(h, &ch->lut.lo, sizeof ch->lut.lo);
        h = fnv(h, &ch->lut.scale, sizeof ch->lut.scale);
        h = fnv(h, ch->lut.sigma, (size_t)ch->lut.n * sizeof(float));
        h = fnv(h, &ch->lut.ngrad, sizeof ch->lut.ngrad);
        if (ch->lut.ngrad > 0) h = fnv(h, ch->lut.grad, 2 * (size_t)ch->lut.ngrad * sizeof(float));
    }
    h = fnv(h, &fr->brick, sizeof fr->brick);     /* a brick's part of the grid */
    h = fnv(h, &fr->light_cut, sizeof fr->light_cut);
    if (fr->light_cut) h = fnv(h, fr->planes, (size_t)fr->nplanes * sizeof fr->planes[0]);
    if (fr->opt->mode == UMBRA_MODE_ISO) {       /* surfaces: their values and opacities */
        h = fnv(h, &fr->opt->mode, sizeof fr->opt->mode);
        h = fnv(h, &fr->opt->niso, sizeof fr->opt->niso);
        h = fnv(h, fr->opt->iso, (size_t)fr->opt->niso * sizeof(double));
        h = fnv(h, fr->opt->iso_opacity, (size_t)fr->opt->niso * sizeof(double));
    }
    return h;
}

static void layer_setup(um_sweep *sw)
{
    float du = sw->lg[sw->u] * sw->seg, dw = sw->lg[sw->w] * sw->seg;
    sw->off_u = (int64_t)floorf(du);
    sw->off_w = (int64_t)floorf(dw);
    sw->fu = du - (float)sw->off_u;
    sw->fw = dw - (float)sw->off_w;
    for (int a = 0; a < 3; a++) {
        sw->dp[a] = sw->lg[a] / sw->g->to_grid[a];
        sw->from_grid[a] = 1.f / sw->g->to_grid[a];
    }
}

void um_sweep_row_setup(const um_sweep *sw, int64_t iw, um_sweep_row *r)
{
    const um_frame *fr = sw->fr;
    const um_macrocells *mc = fr->mc;
    const um_light_grid *g = sw->g;
    const int m = sw->m, u = sw->u, w = sw->w;
    const float *dp = sw->dp;
    r->p0[m] = (float)sw->layer * sw->from_grid[m];
    r->p0[w] = (float)iw * sw->from_grid[w];
    r->p1[m] = r->p0[m] + dp[m] * sw->seg;
    r->p1[w] = r->p0[w] + dp[w] * sw->seg;
    r->p0[u] = r->p1[u] = 0.f;
    r->row_inside = r->p1[m] >= 0.f && r->p1[m] <= sw->hi[m] && r->p1[w] >= 0.f && r->p1[w] <= sw->hi[w];
    const int64_t cstride[3] = {1, mc->n[0], mc->n[0] * mc->n[1]};
    r->cstride_m = cstride[m];
    r->cstride_u = cstride[u];
    r->cstride_w = cstride[w];
    const float *off = sw->off;
    r->crow0 = um_macrocell_coord(mc, r->p0[m] - off[m], m) * cstride[m] +
               um_macrocell_coord(mc, r->p0[w] - off[w], w) * cstride[w];
    r->crow1 = r->row_inside ? um_macrocell_coord(mc, r->p1[m] - off[m], m) * cstride[m] +
                               um_macrocell_coord(mc, r->p1[w] - off[w], w) * cstride[w] : 0;
    /* Layer prev is read bilinearly at (iu + off_u + fu, iw + off_w + fw):
     * two rows of it, and 1 (unattenuated) where that point is off the
     * grid, where nothing has absorbed the light. */
    const int64_t w0 = iw + sw->off_w, w1 = w0 + (sw->fw > 0.f);
    r->du = sw->fu > 0.f;
    r->su = r->du * g->stride[u];
    r->prev_row_ok = w0 >= 0 && w1 <= g->n[w] - 1;
    const uint16_t *prev = g->T + (sw->prev - g->org[m]) * g->stride[m];
    r->r0 = r->prev_row_ok ? prev + (w0 - g->org[w]) * g->stride[w] : prev;
    r->r1 = r->prev_row_ok ? prev + (w1 - g->org[w]) * g->stride[w] : prev;
    r->out = g->T + (sw->layer - g->org[m]) * g->stride[m] + (iw - g->org[w]) * g->stride[w] +
             (sw->ulo - g->org[u]) * g->stride[u];
}

/* One row of nodes (along u) of the current layer. Everything that is the
 * same along the row is worked out once, and the sweep's fields are copied
 * into locals: the compiler must otherwise reload them after every store
 * into the grid (a float store may alias them). */
static void sweep_row(void *ctx, int64_t task, int worker)
{
    const um_sweep *sw = ctx;
    const int64_t iw = sw->wlo + task;
    um_sweep_row row;
    um_sweep_row_setup(sw, iw, &row);
    if (sw->simd) {
        sw->counts[worker].light_samples += sw->simd->sweep_row(sw, &row);
        return;
    }
    const um_frame *fr = sw->fr;
    const um_macrocells *mc = fr->mc;
    const um_light_grid *g = sw->g;
    const int u = sw->u, nc = g->channels, chroma = nc == 3, nsub = sw->nsub;
    const int64_t nu = g->n[u], stride_u = g->stride[u], org_u = g->org[u];
    const float seg = sw->seg, sub = seg / (float)nsub, fu = sw->fu, fw = sw->fw;
    const float dp[3] = {sw->dp[0], sw->dp[1], sw->dp[2]}, hi[3] = {sw->hi[0], sw->hi[1], sw->hi[2]};
    const float off[3] = {sw->off[0], sw->off[1], sw->off[2]};
    const float from_u = sw->from_grid[u];
    float p0[3] = {row.p0[0], row.p0[1], row.p0[2]}, p1[3] = {row.p1[0], row.p1[1], row.p1[2]};
    const int row_inside = row.row_inside, prev_row_ok = row.prev_row_ok;
    const int64_t crow0 = row.crow0, crow1 = row.crow1, cstride_u = row.cstride_u, du = row.du, su = row.su;
    const uint16_t *r0 = row.r0, *r1 = row.r1;
    int64_t count = 0;

    uint16_t *out = row.out;
    for (int64_t iu = sw->ulo; iu < sw->uhi; iu++, out += stride_u) {
        float T[3] = {1.f, 1.f, 1.f}, tau[3] = {0, 0, 0};
        int64_t u0 = iu + sw->off_u;
        if (prev_row_ok && u0 >= 0 && u0 + du <= nu - 1) {
            const uint16_t *a = r0 + (u0 - org_u) * stride_u, *b = r1 + (u0 - org_u) * stride_u;
            for (int c = 0; c < nc; c++) {
                float a0 = (1.f - fu) * um_light_unq(a[c]) + fu * um_light_unq(a[c + su]);
                float a1 = (1.f - fu) * um_light_unq(b[c]) + fu * um_light_unq(b[c + su]);
                T[c] = (1.f - fw) * a0 + fw * a1;
            }
            if (!chroma) T[1] = T[2] = T[0];
        }
        p0[u] = (float)iu * from_u;
        p1[u] = p0[u] + dp[u] * seg;
        /* The segment is inside the box when its far end is (the box is
         * convex and the node is inside): then no substep needs a check. */
        const int inside = row_inside && p1[u] >= 0.f && p1[u] <= hi[u];
        /* A segment that starts and ends in the same empty cell lies in it
         * (cells are convex): nothing absorbs, the light passes as it is.
         * (A brick's cells are its own, a lattice shifted from the whole's:
         * in an empty cell sigma is exactly 0, so either lattice's
         * decisions give the same sums.) */
        if (inside) {
            int64_t k0 = crow0 + um_macrocell_coord(mc, p0[u] - off[u], u) * cstride_u;
            if (k0 == crow1 + um_macrocell_coord(mc, p1[u] - off[u], u) * cstride_u && mc->empty[k0]) {
                out[0] = um_light_q16(T[0]);
                if (chroma) { out[1] = um_light_q16(T[1]); out[2] = um_light_q16(T[2]); }
                continue;
            }
        }
        for (int k = 0; k < nsub; k++) {
            float t = ((float)k + 0.5f) * sub, p[3];
            for (int a = 0; a < 3; a++) p[a] = p0[a] + dp[a] * t;
            if (!inside && !(p[0] >= 0.f && p[1] >= 0.f && p[2] >= 0.f &&
                             p[0] <= hi[0] && p[1] <= hi[1] && p[2] <= hi[2])) continue;
            if (fr->light_cut && um_frame_removed(fr, p)) continue;
            for (int a = 0; a < 3; a++) p[a] -= off[a];     /* exact: brick.c */
            if (um_macrocell_empty(mc, p)) continue;
            float v, sigma = um_medium_sigma(fr, p, &v);
            count++;
            if (chroma) {
                float kc[3];
                um_lut_chroma(&fr->lut, v, kc);
                for (int ch = 0; ch < 3; ch++) tau[ch] += sigma * kc[ch] * sub;
            } else {
                tau[0] += sigma * sub;
            }
        }
        if (!chroma) out[0] = um_light_q16(tau[0] == 0.f ? T[0] : T[0] * expf(-tau[0]));
        else for (int ch = 0; ch < 3; ch++) out[ch] = um_light_q16(T[ch] * expf(-tau[ch]));
    }
    sw->counts[worker].light_samples += count;
}

/* The hop, in layers: at least k0 = round(1/step) (see the top), and up
 * to 2 k0 where a longer hop's offsets within layer prev lie nearer whole
 * nodes. A bilinear read at fractions (fu, fw) spreads the light by a
 * variance of fu(1 - fu) + fw(1 - fw) node spacings squared; per unit of
 * depth that is D(k) / k. The hop with the least is taken, a longer one
 * only where it gains at least a quarter (it costs in proportion). */
static int64_t pick_hop(int64_t k0, const um_sweep *sw)
{
    if (k0 < 1) k0 = 1;
    const float lm = fabsf(sw->lg[sw->m]);
    int64_t best = k0;
    double best_d = INFINITY;
    for (int64_t k = k0; k <= 2 * k0; k++) {
        double d = 0;
        for (int i = 0; i < 2; i++) {
            const int a = i ? sw->w : sw->u;
            const double off = (double)sw->lg[a] / lm * (double)k, f = off - floor(off);
            d += f * (1 - f);
        }
        d /= (double)k;
        if (d < 0.75 * best_d) { best_d = d; best = k; }
    }
    return best;
}

/* A brick's nodes along one axis (whole_dims W, n nodes, own region
 * lo .. hi): those whose points i (W - 1) / (n - 1) lie in it, lo <= x <
 * hi (closed at W - 1), as ilo <= i < ihi. In integers, so the bricks'
 * node ranges partition the grid as their regions partition the box. */
static void own_nodes(int64_t W, int64_t n, int64_t lo, int64_t hi, int64_t *ilo, int64_t *ihi)
{
    if (W <= 1 || n <= 1) { *ilo = 0; *ihi = n; return; }
    const int64_t d = W - 1, k = n - 1;
    *ilo = (lo * k + d - 1) / d;                     /* the least i with i d >= lo k */
    *ihi = hi == W - 1 ? n : (hi * k + d - 1) / d;
}

/* A brick render's part of the grid (options light_exchange): its own
 * nodes olo .. ohi - 1 and the box it stores, org .. org + bn - 1: those
 * and a halo of max(hop, 2) + 3 nodes (what its nodes' bilinear reads, hop
 * layers and at most hop + 1 nodes across away, and its samples' lookups,
 * two layers and the trilinear cell, reach), inside the grid. Checks that the brick holds the
 * voxels its segments and lookups sample (ghost_voxels). 0, or -1 with
 * the error set. */
static int brick_nodes(const um_frame *fr, um_light_grid *g, int64_t hop, int64_t olo[3], int64_t ohi[3])
{
    const umbra_render_options *o = fr->opt;
    const umbra_volume *vol = fr->vol;
    int empty = 0;
    for (int a = 0; a < 3; a++) {
        own_nodes(o->whole_dims[a], g->n[a], o->own_lo[a], o->own_hi[a], &olo[a], &ohi[a]);
        empty |= olo[a] >= ohi[a];
    }
    const int64_t H = (hop > 2 ? hop : 2) + 3;
    for (int a = 0; a < 3; a++) {
        const int64_t lo = empty ? olo[a] : olo[a] - H > 0 ? olo[a] - H : 0;
        const int64_t hi = empty ? olo[a] : ohi[a] + H < g->n[a] ? ohi[a] + H : g->n[a];
        g->org[a] = lo;
        g->bn[a] = hi - lo;
        if (empty) continue;
        const int64_t W = o->whole_dims[a], need = ghost_voxels(hop, W, g->n[a]);
        const int64_t vlo = o->own_lo[a] - need > 0 ? o->own_lo[a] - need : 0;
        const int64_t vhi = o->own_hi[a] + need < W - 1 ? o->own_hi[a] + need : W - 1;
        const int64_t off = o->brick_offset[a];
        if (off > vlo || off + vol->dims[a] - 1 < vhi)
            return umbra_error_set("the brick (voxels %lld .. %lld along axis %d) must hold its own region and %lld "
                                   "voxels more each side for the light volume, %lld .. %lld (umbra_light_ghost)",
                                   (long long)off, (long long)(off + vol->dims[a] - 1), a, (long long)need,
                                   (long long)vlo, (long long)vhi);
    }
    return 0;
}

um_light_grid *um_light_grid_build(const um_frame *fr, int64_t *nsamples)
{
    const umbra_volume *vol = box_of(fr);
    const int brick = fr->brick.on;
    const umbra_light_exchange *ex = brick ? fr->opt->light_exchange : NULL;
    um_light_grid *g = calloc(1, sizeof *g);
    if (!g) { umbra_error_set("out of memory for the light grid"); return NULL; }
    grid_dims(fr, g->n);
    /* --mode iso: the surfaces' light, one channel, by the scalar rows. */
    const int iso = fr->opt->mode == UMBRA_MODE_ISO;
    um_iso_field field;
    if (iso) um_iso_field_init(&field, fr, 0);
    g->channels = fr->lut.chroma && !iso ? 3 : 1;
    g->key = um_light_grid_key(fr);

    um_sweep sw = {.fr = fr, .g = g, .iso = iso ? &field : NULL};
    double best = -1;
    for (int a = 0; a < 3; a++) {
        g->to_grid[a] = vol->dims[a] > 1 ? (float)(g->n[a] - 1) / (float)(vol->dims[a] - 1) : 1.f;
        sw.lg[a] = (float)(fr->l[a] / vol->spacing[a]) * g->to_grid[a];
        if (g->n[a] > 1 && fabs(sw.lg[a]) > best) { best = fabs(sw.lg[a]); sw.m = a; }
    }
    /* A layer's rows of nodes run along u, and lie side by side in the
     * grid: u is x unless the sweep runs along x (the vector rows then
     * read their voxels by loads, load_row_run); then u is y, and the grid
     * is laid out y fastest, then z, then x (x fastest put every node of
     * such a row a cache line apart, and the sweep took 3-4x as long). */
    sw.u = sw.m == 0 ? 1 : 0;
    sw.w = 3 - sw.m - sw.u;
    /* The lookup's reach: two node spacings along the sweep axis, in world
     * units along l, marched at the light step. One is the least that keeps
     * a surface's dark nodes out of its samples' lookups; two also marches
     * exactly the occluders just in front of a surface, whose shadows are
     * the sharpest (B1 at grid scale 1: 1.71% -> 1.06% RMSE against
     * raymarch), and lets the sweep march at a node spacing (below), so a
     * frame costs no more (NOTES.md, "lightvolume, the lookup"). */
    g->reach = 2.f / fabsf(sw.lg[sw.m]);
    /* At most UM_LIGHT_REACH_MAX samples: the midpoint rule's error over
     * two node spacings is then far below the grid's own, and a very fine
     * view step (0.001) costs O(1/step) per frame, not O(1/step^2). */
    const double nreach = ceil(g->reach / fr->dt_light - 1e-6);
    g->nreach = nreach < 1 ? 1 : nreach > UM_LIGHT_REACH_MAX ? UM_LIGHT_REACH_MAX : (int)nreach;
    for (int a = 0; a < 3; a++) {
        g->walk[a] = (float)(fr->l[a] / vol->spacing[a]);
        g->exit_scale[a] = g->walk[a] != 0.f ? 1.f / g->walk[a] : 0.f;
        if (g->exit_scale[a] < 0.f) g->exit_scale[a] = -g->exit_scale[a];
    }
    int64_t nm = g->n[sw.m];
    int towards = sw.lg[sw.m] > 0 ? 1 : -1;        /* the light is towards +m */
    /* The sweep marches at the light step, or at half the lookup's reach
     * (a node spacing) where that is longer: what lies within the reach of
     * a sample is marched at the light step by the lookup itself. */
    const double light_step = fmax(fr->dt_light, 0.5 * (double)g->reach);
    int64_t hop = pick_hop((int64_t)llround(1.0 / (fr->opt->shadow_step > 0 ? fr->opt->shadow_step : fr->opt->step)), &sw);
    /* Substeps per node: a node's segment crosses at most k layers on
     * every axis, but over very anisotropic voxels that can still be
     * more view steps than anything renders (or an int holds). Checked
     * for the longest segment before anything is swept (so every brick
     * of a distributed sweep fails alike, before its first message). */
    if (nm > 1) {
        const double nsub_max = ceil((float)(hop < nm - 1 ? hop : nm - 1) / fabsf(sw.lg[sw.m]) / light_step - 1e-6);
        if (!(nsub_max <= 1e7)) {
            umbra_error_set("the light grid would take %.3g samples per node (at most 1e7): the voxels are too "
                            "anisotropic for this step", nsub_max);
            free(g);
            return NULL;
        }
    }

    /* The nodes this frame computes (olo .. ohi - 1) and stores (org ..
     * org + bn - 1): the whole grid, or a brick's part. */
    int64_t olo[3] = {0, 0, 0}, ohi[3] = {g->n[0], g->n[1], g->n[2]};
    for (int a = 0; a < 3; a++) g->bn[a] = g->n[a];
    if (brick && brick_nodes(fr, g, hop, olo, ohi)) { free(g); return NULL; }
    /* 16-bit values, and 8 bytes after the last: the vector lookups read
     * two neighbours by one 32-bit gather. */
    uint64_t bytes = (uint64_t)(g->bn[0] * g->bn[1] * g->bn[2]) * (uint64_t)g->channels * sizeof(uint16_t) + 8;
    char what[96];
    snprintf(what, sizeof what, "the %lld x %lld x %lld light grid",
             (long long)g->bn[0], (long long)g->bn[1], (long long)g->bn[2]);
    if (um_check_alloc(bytes, what) || !(g->T = um_alloc_big(bytes))) {
        if (g->T == NULL && umbra_error()[0] == '\0') umbra_error_set("out of memory for %s", what);
        free(g);
        return NULL;
    }
    static const int x_fastest[3] = {0, 1, 2}, y_fastest[3] = {1, 2, 0};
    const int *order = sw.m == 0 ? y_fastest : x_fastest;
    int64_t s = g->channels;
    for (int i = 0; i < 3; s *= g->bn[order[i]], i++) g->stride[order[i]] = s;
    /* The vector rows: one channel, and node offsets within int32. */
    const int simd_rows = fr->simd && !fr->lut.chroma && !iso && um_light_grid_fits_int32(g);
    sw.simd = simd_rows ? fr->simd : NULL;
    for (int a = 0; a < 3; a++) {
        sw.hi[a] = brick ? fr->brick.hi[a] : fr->smp.hi[a];
        sw.off[a] = brick ? fr->brick.off[a] : 0.f;
    }
    sw.wlo = olo[sw.w];
    sw.ulo = olo[sw.u];
    sw.uhi = ohi[sw.u];
    int nworkers = um_pool_threads(fr->pool);
    um_counters counts[64];
    memset(counts, 0, sizeof counts);
    sw.counts = counts;
    if (nworkers > 64) nworkers = 64;

    /* The layer nearest the light receives it unattenuated (the box's
     * nodes of it: every brick sets its own and its halo alike). */
    int64_t first = towards > 0 ? nm - 1 : 0;
    if (first >= g->org[sw.m] && first < g->org[sw.m] + g->bn[sw.m])
        for (int64_t iw = 0; iw < g->bn[sw.w]; iw++)
            for (int64_t iu = 0; iu < g->bn[sw.u]; iu++) {
                uint16_t *t = g->T + (first - g->org[sw.m]) * g->stride[sw.m] + iu * g->stride[sw.u] +
                              iw * g->stride[sw.w];
                for (int c = 0; c < g->channels; c++) t[c] = UM_LIGHT_ONE;
            }
    if (ex) {
        umbra_light_box b = {.m = sw.m, .towards = towards, .channels = g->channels, .T = g->T};
        for (int a = 0; a < 3; a++) {
            b.n[a] = g->n[a];
            b.own_lo[a] = olo[a];
            b.own_hi[a] = ohi[a];
            b.box_lo[a] = g->org[a];
            b.box_hi[a] = g->org[a] + g->bn[a];
            b.stride[a] = g->stride[a];
        }
        if (ex->begin(ex->user, &b)) {
            umbra_error_set("the distributed light sweep did not start (another brick failed)");
            um_light_grid_free(g);
            return NULL;
        }
    }
    const int own_m = olo[0] < ohi[0] && olo[1] < ohi[1] && olo[2] < ohi[2];
    for (int64_t done = 1; done < nm; done++) {
        int64_t k = done < hop ? done : hop;      /* never past the first layer */
        sw.layer = towards > 0 ? nm - 1 - done : done;
        sw.prev = sw.layer + towards * k;
        sw.seg = (float)k / fabsf(sw.lg[sw.m]);
        const double nsub = ceil(sw.seg / light_step - 1e-6);
        sw.nsub = nsub < 1 ? 1 : (int)nsub;
        layer_setup(&sw);
        /* A distributed sweep runs to its end on every brick (the others
         * wait for its layers): a cancel stops the ray casting after it. */
        if (um_progress((um_frame *)fr, "light grid", done, nm, 0) && !ex) {
            um_cancel_error();
            um_light_grid_free(g);
            return NULL;
        }
        if (own_m && sw.layer >= olo[sw.m] && sw.layer < ohi[sw.m])
            um_pool_run(fr->pool, ohi[sw.w] - olo[sw.w], iso ? um_iso_sweep_row : sweep_row, &sw);
        if (ex && ex->layer(ex->user, sw.layer)) {
            umbra_error_set("the distributed light sweep failed at layer %lld", (long long)sw.layer);
            um_light_grid_free(g);
            return NULL;
        }
    }
    for (int i = 0; i < 64; i++) *nsamples += counts[i].light_samples;
    return g;
}
