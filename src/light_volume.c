/* light_volume.c -- pass 1 of the two-pass method (DESIGN 5): sweep the
 * grid in layers from the light side. The light at a node is the light at
 * the point `hop` layers nearer the light along l (bilinear in that layer,
 * 1 outside the grid), attenuated over the segment between them, marched
 * at the view step.
 *
 * Why hops of several layers: every bilinear lookup smears the light a
 * little (numerical diffusion), an error proportional to the number of
 * lookups along a light path. Hopping k layers costs k times the samples
 * per node but divides that error by k; tying k to 1/step makes the grid
 * converge to the shadow-ray reference as the step shrinks, at a cost far
 * below refining the grid (8x the nodes per halving). */
#include "light_volume.h"
#include "macrocell.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static uint64_t fnv(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) { h ^= p[i]; h *= 1099511628211ull; }
    return h;
}

static void grid_dims(const umbra_frame *fr, int64_t n[3])
{
    double f = fr->opt->light_grid_scale;
    for (int a = 0; a < 3; a++) {
        int64_t d = fr->vol->dims[a];
        n[a] = d <= 1 ? 1 : (int64_t)llround((double)(d - 1) * f) + 1;
        if (n[a] < 2 && d > 1) n[a] = 2;
    }
}

uint64_t umbra_light_grid_key(const umbra_frame *fr)
{
    uint64_t h = 14695981039346656037ull;
    int64_t n[3];
    grid_dims(fr, n);
    h = fnv(h, &fr->vol->data, sizeof fr->vol->data);
    h = fnv(h, fr->vol->dims, sizeof fr->vol->dims);
    h = fnv(h, fr->vol->spacing, sizeof fr->vol->spacing);
    h = fnv(h, n, sizeof n);
    h = fnv(h, fr->l, sizeof fr->l);
    h = fnv(h, &fr->dt, sizeof fr->dt);
    h = fnv(h, &fr->lut.lo, sizeof fr->lut.lo);
    h = fnv(h, &fr->lut.scale, sizeof fr->lut.scale);
    h = fnv(h, fr->lut.sigma, (size_t)fr->lut.n * sizeof(float));
    if (fr->lut.chroma) h = fnv(h, fr->lut.chroma, 3 * (size_t)fr->lut.n * sizeof(float));
    return h;
}

void umbra_light_grid_free(umbra_light_grid *g)
{
    if (!g) return;
    free(g->T);
    free(g);
}

size_t umbra_light_grid_bytes(const umbra_light_grid *g)
{
    return (size_t)(g->n[0] * g->n[1] * g->n[2]) * (size_t)g->channels * sizeof(float);
}

typedef struct {
    const umbra_frame *fr;
    umbra_light_grid *g;
    int m, u, w;             /* sweep axis and the two layer axes */
    int64_t layer, prev;     /* current layer and the one it reads, nearer the light */
    float lg[3];             /* l in grid units per world unit */
    float seg;               /* world length from a node to layer prev */
    int nsub;
    int64_t stride[3];       /* floats between neighbouring nodes per axis */
    /* Per layer: every node reads layer prev at the same fractional offset,
     * so the bilinear weights are the same for all of them. */
    int64_t off_u, off_w;    /* integer part of the offset, in nodes */
    float fu, fw;            /* fractional part */
    float dp[3];             /* volume index coords per unit of t along l */
    float from_grid[3];      /* volume index coords per grid coord */
    int64_t *counts;
} sweep;

static void layer_setup(sweep *sw)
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

/* Light arriving at node (iu, iw) of layer prev's neighbourhood: bilinear
 * at (iu + du, iw + dw), and 1 (unattenuated) where that point is off the
 * grid, where nothing has absorbed it. */
static void prev_light(const sweep *sw, int64_t iu, int64_t iw, float T[3])
{
    const umbra_light_grid *g = sw->g;
    int64_t nu = g->n[sw->u], nw = g->n[sw->w];
    int64_t u0 = iu + sw->off_u, w0 = iw + sw->off_w;
    int64_t u1 = u0 + (sw->fu > 0.f), w1 = w0 + (sw->fw > 0.f);
    T[0] = T[1] = T[2] = 1.f;
    if (u0 < 0 || w0 < 0 || u1 > nu - 1 || w1 > nw - 1) return;
    const float *b = g->T + sw->prev * sw->stride[sw->m] + u0 * sw->stride[sw->u] + w0 * sw->stride[sw->w];
    int64_t su = (u1 - u0) * sw->stride[sw->u], sv = (w1 - w0) * sw->stride[sw->w];
    float fu = sw->fu, fw = sw->fw;
    for (int c = 0; c < g->channels; c++) {
        float a0 = (1.f - fu) * b[c] + fu * b[c + su];
        float a1 = (1.f - fu) * b[c + sv] + fu * b[c + sv + su];
        T[c] = (1.f - fw) * a0 + fw * a1;
    }
    if (g->channels == 1) T[1] = T[2] = T[0];
}

static void sweep_row(void *ctx, int64_t iw, int worker)
{
    sweep *sw = ctx;
    const umbra_frame *fr = sw->fr;
    const umbra_sampler *s = &fr->smp;
    umbra_light_grid *g = sw->g;
    int64_t nu = g->n[sw->u], count = 0;
    float sub = sw->seg / (float)sw->nsub;
    const int chroma = g->channels == 3;
    for (int64_t iu = 0; iu < nu; iu++) {
        int64_t idx[3];
        idx[sw->m] = sw->layer;
        idx[sw->u] = iu;
        idx[sw->w] = iw;
        float *out = g->T + idx[0] * sw->stride[0] + idx[1] * sw->stride[1] + idx[2] * sw->stride[2];
        float p0[3], p1[3], T[3], tau[3] = {0, 0, 0};
        int inside = 1;
        for (int a = 0; a < 3; a++) {
            p0[a] = (float)idx[a] * sw->from_grid[a];
            p1[a] = p0[a] + sw->dp[a] * sw->seg;
            if (!(p1[a] >= 0.f && p1[a] <= s->hi[a])) inside = 0;
        }
        prev_light(sw, iu, iw, T);
        /* A segment that starts and ends in the same empty cell lies in it
         * (cells are convex): nothing absorbs, the light passes as it is. */
        int64_t c0[3], c1[3];
        if (inside && umbra_macrocell_index(fr->mc, p0, c0) == umbra_macrocell_index(fr->mc, p1, c1) &&
            umbra_macrocell_empty(fr->mc, p0)) {
            out[0] = T[0];
            if (chroma) { out[1] = T[1]; out[2] = T[2]; }
            continue;
        }
        /* The segment is inside the box when its far end is (the box is
         * convex and the node is inside): then no substep needs a check. */
        for (int k = 0; k < sw->nsub; k++) {
            float t = ((float)k + 0.5f) * sub, p[3];
            for (int a = 0; a < 3; a++) p[a] = p0[a] + sw->dp[a] * t;
            if (!inside && !(p[0] >= 0.f && p[1] >= 0.f && p[2] >= 0.f &&
                             p[0] <= s->hi[0] && p[1] <= s->hi[1] && p[2] <= s->hi[2])) continue;
            if (umbra_macrocell_empty(fr->mc, p)) continue;
            float v = s->sample(s, p[0], p[1], p[2]), sigma = umbra_lut_sigma(&fr->lut, v);
            count++;
            if (chroma) {
                float kc[3];
                umbra_lut_chroma(&fr->lut, v, kc);
                for (int ch = 0; ch < 3; ch++) tau[ch] += sigma * kc[ch] * sub;
            } else {
                tau[0] += sigma * sub;
            }
        }
        if (!chroma) out[0] = tau[0] == 0.f ? T[0] : T[0] * expf(-tau[0]);
        else for (int ch = 0; ch < 3; ch++) out[ch] = T[ch] * expf(-tau[ch]);
    }
    sw->counts[worker] += count;
}

umbra_light_grid *umbra_light_grid_build(const umbra_frame *fr, int64_t *nsamples)
{
    const umbra_volume *vol = fr->vol;
    umbra_light_grid *g = calloc(1, sizeof *g);
    if (!g) { umbra_error_set("out of memory for the light grid"); return NULL; }
    grid_dims(fr, g->n);
    g->channels = fr->lut.chroma ? 3 : 1;
    uint64_t bytes = (uint64_t)(g->n[0] * g->n[1] * g->n[2]) * (uint64_t)g->channels * sizeof(float);
    char what[96];
    snprintf(what, sizeof what, "the %lld x %lld x %lld light grid",
             (long long)g->n[0], (long long)g->n[1], (long long)g->n[2]);
    if (umbra_check_alloc(bytes, what) || !(g->T = malloc(bytes))) {
        if (g->T == NULL && umbra_error()[0] == '\0') umbra_error_set("out of memory for %s", what);
        free(g);
        return NULL;
    }
    g->key = umbra_light_grid_key(fr);

    sweep sw = {.fr = fr, .g = g};
    double best = -1;
    for (int a = 0; a < 3; a++) {
        g->to_grid[a] = vol->dims[a] > 1 ? (float)(g->n[a] - 1) / (float)(vol->dims[a] - 1) : 1.f;
        sw.lg[a] = (float)(fr->l[a] / vol->spacing[a]) * g->to_grid[a];
        if (g->n[a] > 1 && fabs(sw.lg[a]) > best) { best = fabs(sw.lg[a]); sw.m = a; }
    }
    sw.u = (sw.m + 1) % 3;
    sw.w = (sw.m + 2) % 3;
    sw.stride[0] = g->channels;
    sw.stride[1] = g->n[0] * g->channels;
    sw.stride[2] = g->n[0] * g->n[1] * g->channels;
    int64_t nm = g->n[sw.m];
    int towards = sw.lg[sw.m] > 0 ? 1 : -1;        /* the light is towards +m */
    int64_t hop = (int64_t)llround(1.0 / fr->opt->step);
    if (hop < 1) hop = 1;
    int nworkers = umbra_pool_threads(fr->pool);
    int64_t counts[64] = {0};
    sw.counts = counts;
    if (nworkers > 64) nworkers = 64;

    /* The layer nearest the light receives it unattenuated. */
    int64_t first = towards > 0 ? nm - 1 : 0;
    for (int64_t iw = 0; iw < g->n[sw.w]; iw++)
        for (int64_t iu = 0; iu < g->n[sw.u]; iu++) {
            int64_t idx[3];
            idx[sw.m] = first; idx[sw.u] = iu; idx[sw.w] = iw;
            float *t = g->T + idx[0] * sw.stride[0] + idx[1] * sw.stride[1] + idx[2] * sw.stride[2];
            for (int c = 0; c < g->channels; c++) t[c] = 1.f;
        }
    for (int64_t done = 1; done < nm; done++) {
        int64_t k = done < hop ? done : hop;      /* never past the first layer */
        sw.layer = towards > 0 ? nm - 1 - done : done;
        sw.prev = sw.layer + towards * k;
        sw.seg = (float)k / fabsf(sw.lg[sw.m]);
        sw.nsub = (int)ceil(sw.seg / fr->dt - 1e-6);
        if (sw.nsub < 1) sw.nsub = 1;
        layer_setup(&sw);
        umbra_progress((umbra_frame *)fr, "light grid", done, nm, 0);
        umbra_pool_run(fr->pool, g->n[sw.w], sweep_row, &sw);
    }
    for (int i = 0; i < 64; i++) *nsamples += counts[i];
    return g;
}
