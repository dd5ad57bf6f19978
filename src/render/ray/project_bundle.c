/* project_bundle.c -- one walk for a bundle of parallel rays
 * (project_bundle.h).
 *
 * Lines with the same d have the same product m d at every point m, and a
 * float sum rounds monotonically, so along each axis the rays' points keep
 * the order of their p0: the smallest coordinate at m is that of the line
 * with the smallest p0 there, the largest that of the largest (the clamp
 * and the cell index are monotone too). Two lines, lo with each axis's
 * smallest p0 and hi with its largest, therefore bound every ray's cell at
 * every point: the box of cells from lo's to hi's holds them all, and its
 * key (the largest of its cells') bounds every ray's values there. The
 * walk follows lo's and hi's cell faces (um_line_first_change), once for
 * the bundle. */
#include "render/ray/project_bundle.h"

#include <math.h>
#include <string.h>

int um_bundle_run_cap(const um_macrocells *mc) { return 2 * um_line_run_cap(mc); }

/* Appends to runs[n..] the runs of points ma .. mb over which the box of
 * cells (level 0) or blocks (1) from lo's to hi's is the same, whose key
 * beats `beat`, in order; returns the new count. */
static int box_runs(const um_extreme_ctx *x, const um_line *lo, const um_line *hi, int level, int64_t ma, int64_t mb,
                    float sign, float beat, um_line_run *runs, int n)
{
    const int shift = UM_CELL_SHIFT + (level ? UM_COARSE_SHIFT : 0);
    const int64_t *ng = level ? x->cc->n : x->mc->n;
    const float *mm = level ? x->cc->minmax : x->mc->minmax;
    const um_line *ln[2] = {lo, hi};
    int64_t c[2][3], next[2][3], cn[2][3], m = ma;
    int two[3];
    for (int a = 0; a < 3; a++) {
        two[a] = lo->p0[a] != hi->p0[a];
        for (int s = 0; s < 1 + two[a]; s++) {
            c[s][a] = um_line_coord(x, ln[s], a, m, shift);
            next[s][a] = um_line_first_change(x, ln[s], a, c[s][a], m, mb, shift, &cn[s][a]);
        }
        if (!two[a]) { c[1][a] = c[0][a]; next[1][a] = INT64_MAX; }
    }
    const int off = sign > 0 ? 1 : 0;
    for (;;) {
        int64_t e = INT64_MAX;
        for (int s = 0; s < 2; s++)
            for (int a = 0; a < 3; a++) e = next[s][a] < e ? next[s][a] : e;
        float key = -INFINITY;
        for (int64_t k = c[0][2]; k <= c[1][2]; k++)
            for (int64_t j = c[0][1]; j <= c[1][1]; j++) {
                const float *row = mm + 2 * ng[0] * (j + ng[1] * k);
                for (int64_t i = c[0][0]; i <= c[1][0]; i++) {
                    const float v = sign * row[2 * i + off];
                    key = v > key ? v : key;
                }
            }
        if (key > beat) runs[n++] = (um_line_run){key, level, m, e - 1};
        if (e > mb) return n;
        m = e;
        for (int a = 0; a < 3; a++) {
            for (int s = 0; s < 1 + two[a]; s++)
                if (next[s][a] == e) {
                    c[s][a] = cn[s][a];
                    next[s][a] = um_line_first_change(x, ln[s], a, c[s][a], m, mb, shift, &cn[s][a]);
                }
            if (!two[a]) c[1][a] = c[0][a];
        }
    }
}

static int same_d(const um_line *a, const um_line *b) { return !memcmp(a->d, b->d, sizeof a->d); }

/* Samples ray r's points of the boxes runs[i0 .. i1) that beat its bound,
 * neighbours that do as one stretch, the bound rechecked before each. */
static void sample_stretch(const um_extreme_ctx *x, um_bundle_ray *r, float sign, int64_t ma, int64_t mb, float top)
{
    for (int64_t m = ma; m <= mb && r->best < top; m += UM_LINE_CHUNK) {
        const int k = mb - m + 1 < UM_LINE_CHUNK ? (int)(mb - m + 1) : UM_LINE_CHUNK;
        r->best = x->extreme(x->s, x->type, &r->l, m, k, sign, r->best, &r->arg);
        r->taken += k;
    }
}

static void sample_runs(const um_extreme_ctx *x, um_bundle_ray *r, float sign, const um_line_run *runs, int i0,
                        int i1, float top)
{
    const um_line *l = &r->l;
    const float fk = x->floor_key;
    for (int i = i0; i < i1 && r->best < top;) {
        const float b = r->best > fk ? r->best : fk;
        if (runs[i].mb < l->m0 || runs[i].ma > l->m1 || !(runs[i].key > b)) { i++; continue; }
        const int64_t ma = runs[i].ma > l->m0 ? runs[i].ma : l->m0;
        int64_t mb = runs[i].mb;
        for (i++; i < i1 && runs[i].ma == mb + 1 && runs[i].ma <= l->m1 && runs[i].key > b; i++) mb = runs[i].mb;
        sample_stretch(x, r, sign, ma, mb < l->m1 ? mb : l->m1, top);
    }
}

void um_bundle_extreme(const um_extreme_ctx *x, um_bundle_ray *r, int n, float sign, um_line_run *runs)
{
    const float fk = x->floor_key, top = sign > 0 ? x->cc->vmax : -x->cc->vmin;
    const um_line *first = NULL;
    for (int i = 0; i < n; i++) {
        if (r[i].l.m1 < r[i].l.m0) continue;
        if (!first) first = &r[i].l;
        else if (!same_d(first, &r[i].l)) {         /* not parallel: one walk a ray */
            for (int k = 0; k < n; k++)
                r[k].best = um_line_extreme(x, &r[k].l, sign, r[k].hint, runs, &r[k].arg, &r[k].taken);
            return;
        }
    }
    um_line lo, hi;
    int64_t m0 = INT64_MAX, m1 = INT64_MIN;
    int live[UM_BUNDLE_MAX], nl = 0;
    for (int i = 0; i < n; i++) {
        um_bundle_ray *q = &r[i];
        const um_line *l = &q->l;
        q->best = -INFINITY;
        q->arg = -1;
        q->taken = 0;
        if (l->m1 < l->m0) continue;
        if (q->hint >= l->m0 && q->hint <= l->m1) {
            /* as um_line_extreme: one point by the scalar sampler; nothing
             * beats the volume's extreme */
            float p[3];
            um_line_point(x->s, l, q->hint, p);
            q->best = sign * x->s->sample(x->s, p[0], p[1], p[2]);
            q->arg = q->hint;
            q->taken = 1;
            if (q->best >= top) continue;
        }
        if (!nl) { lo = *l; hi = *l; }
        for (int a = 0; a < 3; a++) {
            lo.p0[a] = l->p0[a] < lo.p0[a] ? l->p0[a] : lo.p0[a];
            hi.p0[a] = l->p0[a] > hi.p0[a] ? l->p0[a] : hi.p0[a];
        }
        m0 = l->m0 < m0 ? l->m0 : m0;
        m1 = l->m1 > m1 ? l->m1 : m1;
        live[nl++] = i;
    }
    if (nl) {
        float bound = INFINITY;
        for (int k = 0; k < nl; k++) {
            const float b = r[live[k]].best > fk ? r[live[k]].best : fk;
            bound = b < bound ? b : bound;
        }
        int nb = box_runs(x, &lo, &hi, 1, m0, m1, sign, bound, runs, 0);
        for (;;) {
            bound = INFINITY;
            for (int k = 0; k < nl; k++) {
                const float b = r[live[k]].best > fk ? r[live[k]].best : fk;
                bound = b < bound ? b : bound;
            }
            int ci = -1;
            for (int i = 0; i < nb; i++)
                if (runs[i].key > bound && (ci < 0 || runs[i].key > runs[ci].key)) ci = i;
            if (ci < 0) break;
            const um_line_run blk = runs[ci];
            runs[ci] = runs[--nb];
            const int nc = box_runs(x, &lo, &hi, 0, blk.ma, blk.mb, sign, bound, runs, nb);
            for (int k = 0; k < nl; k++) sample_runs(x, &r[live[k]], sign, runs, nb, nc, top);
        }
    }
    for (int i = 0; i < n; i++) r[i].best = r[i].best > fk ? r[i].best : -INFINITY;
}
