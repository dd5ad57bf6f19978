/* iso_sweep.c -- the light grid's sweep for --mode iso (light_volume.c's
 * structure, scalar code): a node's light is the light read in layer prev
 * (bilinear, 1 off the grid), times 1 - opacity for every crossing of an
 * iso value on the segment between (um_iso_transmittance: the crossing
 * rule of the view rays, sampled at the sweep's substep; with
 * --clip-shadows cut, on the part of it the planes keep). */
#include "render/core/camera.h"
#include "render/frame/iso_cross.h"
#include "render/lightvol/light_volume.h"
#include "umbra.h"

void um_iso_sweep_row(void *ctx, int64_t task, int worker)
{
    const um_sweep *sw = ctx;
    const int64_t iw = sw->wlo + task;     /* the whole grid's rows (no brick renders in iso mode) */
    um_sweep_row row;
    um_sweep_row_setup(sw, iw, &row);
    const um_frame *fr = sw->fr;
    const um_sampler *s = &fr->smp;
    const um_light_grid *g = sw->g;
    const int u = sw->u;
    const int64_t nu = g->n[u], stride_u = g->stride[u];
    const double seg = sw->seg, sub = seg / sw->nsub;
    const double step[3] = {sw->dp[0], sw->dp[1], sw->dp[2]};
    double p0[3] = {row.p0[0], row.p0[1], row.p0[2]};
    int64_t count = 0;
    uint16_t *out = row.out;
    for (int64_t iu = 0; iu < nu; iu++, out += stride_u) {
        float T = 1.f;
        const int64_t u0 = iu + sw->off_u;
        if (row.prev_row_ok && u0 >= 0 && u0 + row.du <= nu - 1) {
            const uint16_t *a = row.r0 + u0 * stride_u, *b = row.r1 + u0 * stride_u;
            const float a0 = (1.f - sw->fu) * um_light_unq(a[0]) + sw->fu * um_light_unq(a[row.su]);
            const float a1 = (1.f - sw->fu) * um_light_unq(b[0]) + sw->fu * um_light_unq(b[row.su]);
            T = (1.f - sw->fw) * a0 + sw->fw * a1;
        }
        p0[u] = (double)((float)iu * sw->from_grid[u]);
        /* The segment from the node towards the light, cut at the box. */
        double t1 = seg;
        for (int a = 0; a < 3; a++) {
            if (step[a] > 0 && (s->hi[a] - p0[a]) / step[a] < t1) t1 = (s->hi[a] - p0[a]) / step[a];
            if (step[a] < 0 && -p0[a] / step[a] < t1) t1 = -p0[a] / step[a];
        }
        /* --clip-shadows cut: only the kept region (convex: one stretch) dims it. */
        double t0 = 0.0;
        int enter, kept = 1;
        if (fr->light_cut) kept = um_clip_ray((const double (*)[4])fr->planes, fr->nplanes, p0, step, &t0, &t1, &enter);
        if (T > 0.f && kept && t1 > t0) T *= um_iso_transmittance(sw->iso, p0, step, t0, t1, sub, &count);
        out[0] = um_light_q16(T);
    }
    sw->counts[worker].light_samples += count;
}
