/* project_line.c -- a projection ray's points, their cells, and the
 * extreme and mean over them (project_line.h).
 *
 * The cells: each coordinate of point m, p0 + m d clamped to the box, is
 * monotone in m (a float product and sum round monotonically), and so is
 * the cell the sampler reads it from, min(int(q), imax) >> 3. The walk
 * therefore splits m0 .. m1 into runs of points in one cell by finding,
 * per axis, the first point whose cell differs: a guess from the line's
 * equation, checked (and if need be bisected) on the points themselves.
 * Every point of a run reads only its cell's voxels, so its value lies in
 * the cell's [min, max]: the bound is exact, whatever the rounding. */
#include "render/ray/project_line.h"

#include <math.h>

void um_line_shape(const float step[3], double view_step, um_line_shape_t *sh)
{
    int ax = 0;
    for (int a = 1; a < 3; a++)
        if (fabsf(step[a]) > fabsf(step[ax])) ax = a;
    const double h = 1.0 / ceil(1.0 / fmin(1.0, view_step) - 1e-9);
    sh->ax = ax;
    sh->h = h;
    for (int a = 0; a < 3; a++) {
        sh->d[a] = a == ax ? (float)h : (float)((double)step[a] * h / (double)step[ax]);
        sh->inv_d[a] = sh->d[a] != 0.f ? 1.0 / sh->d[a] : 0.0;
    }
}

void um_line_place(const um_line_shape_t *sh, const float base[3], const float step[3], double t0, double t1,
                   um_line *l)
{
    const int ax = sh->ax;
    const double h = sh->h;
    double ia = base[ax] + step[ax] * t0, ib = base[ax] + step[ax] * t1;
    if (ia > ib) { const double x = ia; ia = ib; ib = x; }
    l->m0 = (int64_t)ceil(ia / h - 1e-4);
    l->m1 = (int64_t)floor((ib + 1e-4) / h);
    const double at = base[ax] / (double)step[ax];
    for (int a = 0; a < 3; a++) {
        l->p0[a] = a == ax ? 0.f : (float)(base[a] - (double)step[a] * at);
        l->d[a] = sh->d[a];
        l->inv_d[a] = sh->inv_d[a];
    }
}

void um_line_planes(const float base[3], const float step[3], double t0, double t1, double view_step, um_line *l)
{
    um_line_shape_t sh;
    um_line_shape(step, view_step, &sh);
    um_line_place(&sh, base, step, t0, t1, l);
}

void um_line_segments(const float base[3], const float step[3], double t0, double dt, int64_t nseg, um_line *l)
{
    l->m0 = 0;
    l->m1 = nseg - 2;
    for (int a = 0; a < 3; a++) {
        l->p0[a] = (float)(base[a] + (double)step[a] * (t0 + 0.5 * dt));
        l->d[a] = (float)((double)step[a] * dt);
        l->inv_d[a] = l->d[a] != 0.f ? 1.0 / l->d[a] : 0.0;
    }
}

void um_line_values_scalar(const um_sampler *s, umbra_type type, const um_line *l, int64_t m0, int n, float *out)
{
    (void)type;
    for (int j = 0; j < n; j++) {
        float p[3];
        um_line_point(s, l, m0 + j, p);
        out[j] = s->sample(s, p[0], p[1], p[2]);
    }
}

float um_line_extreme_scalar(const um_sampler *s, umbra_type type, const um_line *l, int64_t m0, int n, float sign,
                             float best, int64_t *arg)
{
    (void)type;
    for (int j = 0; j < n; j++) {
        float p[3];
        um_line_point(s, l, m0 + j, p);
        const float v = sign * s->sample(s, p[0], p[1], p[2]);
        if (v > best) { best = v; *arg = m0 + j; }
    }
    return best;
}

int64_t um_coarse_count(const um_macrocells *mc, int64_t n[3])
{
    for (int a = 0; a < 3; a++) n[a] = ((mc->n[a] - 1) >> UM_COARSE_SHIFT) + 1;
    return n[0] * n[1] * n[2];
}

void um_coarse_build(const um_macrocells *mc, um_coarse_cells *cc)
{
    cc->vmin = INFINITY;
    cc->vmax = -INFINITY;
    const int64_t count = um_coarse_count(mc, cc->n);
    for (int64_t i = 0; i < count; i++) {
        cc->minmax[2 * i] = INFINITY;
        cc->minmax[2 * i + 1] = -INFINITY;
    }
    for (int64_t k = 0; k < mc->n[2]; k++)
        for (int64_t j = 0; j < mc->n[1]; j++) {
            const float *f = mc->minmax + 2 * mc->n[0] * (j + mc->n[1] * k);
            float *b = cc->minmax + 2 * cc->n[0] * ((j >> UM_COARSE_SHIFT) + cc->n[1] * (k >> UM_COARSE_SHIFT));
            for (int64_t i = 0; i < mc->n[0]; i++) {
                float *o = b + 2 * (i >> UM_COARSE_SHIFT);
                if (f[2 * i] < o[0]) o[0] = f[2 * i];
                if (f[2 * i + 1] > o[1]) o[1] = f[2 * i + 1];
                if (f[2 * i] < cc->vmin) cc->vmin = f[2 * i];
                if (f[2 * i + 1] > cc->vmax) cc->vmax = f[2 * i + 1];
            }
        }
}

int um_line_run_cap(const um_macrocells *mc)
{
    int64_t n[3];
    um_coarse_count(mc, n);
    return (int)(mc->n[0] + mc->n[1] + mc->n[2] + n[0] + n[1] + n[2] + 8);
}

int64_t um_line_coord(const um_extreme_ctx *x, const um_line *l, int a, int64_t m, int shift)
{
    float q = l->p0[a] + (float)m * l->d[a];
    q = q < 0.f ? 0.f : q > x->s->hi[a] ? x->s->hi[a] : q;
    int64_t i = (int64_t)q;
    if (i > x->mc->imax[a]) i = x->mc->imax[a];
    return i >> shift;
}

int64_t um_line_first_change(const um_extreme_ctx *x, const um_line *l, int a, int64_t c, int64_t m, int64_t mend,
                            int shift, int64_t *cn)
{
    const float d = l->d[a];
    if (d == 0.f || m >= mend) return mend + 1;
    if (d > 0.f && ((c + 1) << shift) > x->mc->imax[a]) return mend + 1;     /* the last cell */
    if (d < 0.f && c == 0) return mend + 1;
    const double face = (double)((d > 0.f ? c + 1 : c) << shift);
    const double guess = (face - l->p0[a]) * l->inv_d[a];     /* where the line meets the face */
    int64_t lo = m, hi = mend + 1;          /* coord(lo) == c; hi changed, or past the end */
    int64_t g = guess <= (double)(lo + 1) ? lo + 1 : guess >= (double)hi ? hi : (int64_t)guess;
    if (g < hi && (double)g < guess) g++;   /* rounded up */
    int64_t cg = c;
    if (g == hi || (cg = um_line_coord(x, l, a, g, shift)) != c) {
        if (g - 1 == lo || um_line_coord(x, l, a, g - 1, shift) == c) {
            if (g < hi) *cn = cg;
            return g;
        }
        hi = g - 1;
    } else {
        if (g + 1 == hi) return hi;
        if ((cg = um_line_coord(x, l, a, g + 1, shift)) != c) { *cn = cg; return g + 1; }
        lo = g + 1;
    }
    while (hi - lo > 1) {
        const int64_t mid = lo + (hi - lo) / 2;
        if (um_line_coord(x, l, a, mid, shift) != c) hi = mid;
        else lo = mid;
    }
    if (hi <= mend) *cn = um_line_coord(x, l, a, hi, shift);
    return hi;
}

int um_line_runs(const um_extreme_ctx *x, const um_line *l, int level, int64_t ma, int64_t mb, float sign,
                     int how, float beat, um_line_run *runs, int n)
{
    const int shift = UM_CELL_SHIFT + (level ? UM_COARSE_SHIFT : 0);
    const int64_t *ng = level ? x->cc->n : x->mc->n;
    const float *mm = level ? x->cc->minmax : x->mc->minmax;
    int64_t c[3], next[3], cn[3], m = ma;
    for (int a = 0; a < 3; a++) {
        c[a] = um_line_coord(x, l, a, m, shift);
        next[a] = um_line_first_change(x, l, a, c[a], m, mb, shift, &cn[a]);
    }
    for (;;) {
        const int64_t e = next[0] < next[1] ? (next[0] < next[2] ? next[0] : next[2])
                                            : (next[1] < next[2] ? next[1] : next[2]);
        const int64_t i = c[0] + ng[0] * (c[1] + ng[1] * c[2]);
        const float key = how == UM_KEY_EXTREME ? (sign > 0 ? mm[2 * i + 1] : -mm[2 * i])
                                             : (mm[2 * i] == 0.f && mm[2 * i + 1] == 0.f ? -INFINITY : INFINITY);
        if (key > beat) runs[n++] = (um_line_run){key, level, m, e - 1};
        if (e > mb) return n;
        m = e;
        for (int a = 0; a < 3; a++)
            if (next[a] == e) {
                c[a] = cn[a];
                next[a] = um_line_first_change(x, l, a, c[a], m, mb, shift, &cn[a]);
            }
    }
}

float um_line_extreme(const um_extreme_ctx *x, const um_line *l, float sign, int64_t hint, um_line_run *runs,
                      int64_t *arg, int64_t *taken)
{
    *arg = -1;
    *taken = 0;
    if (l->m1 < l->m0) return -INFINITY;
    const float floor_key = x->floor_key;
    float best = -INFINITY;
    if (hint >= l->m0 && hint <= l->m1) {
        /* one point: the scalar sampler (the vector kernel's twin) costs
         * less than a vector call with one lane */
        float p[3];
        um_line_point(x->s, l, hint, p);
        best = sign * x->s->sample(x->s, p[0], p[1], p[2]);
        *arg = hint;
        ++*taken;
        /* nothing in the volume beats it: a background at the volume's
         * extreme (MinIP of air) needs no walk */
        if (best >= (sign > 0 ? x->cc->vmax : -x->cc->vmin)) return best > floor_key ? best : -INFINITY;
    }
    int n = um_line_runs(x, l, 1, l->m0, l->m1, sign, UM_KEY_EXTREME, best > floor_key ? best : floor_key, runs, 0);
    for (;;) {
        const float beat = best > floor_key ? best : floor_key;
        int ci = -1;
        for (int i = 0; i < n; i++)
            if (runs[i].key > beat && (ci < 0 || runs[i].key > runs[ci].key)) ci = i;
        if (ci < 0) break;
        const um_line_run r = runs[ci];
        runs[ci] = runs[--n];
        /* a block: its cells that may beat the bound, in order, each
         * stretch of such cells next to each other sampled in one go (the
         * vector kernel's lanes stay full; a cell's run is often shorter
         * than a vector), the bound rechecked before each stretch */
        const int nc = um_line_runs(x, l, 0, r.ma, r.mb, sign, UM_KEY_EXTREME, beat, runs, n);
        for (int i = n; i < nc;) {
            const float b = best > floor_key ? best : floor_key;
            if (!(runs[i].key > b)) { i++; continue; }
            const int64_t ma = runs[i].ma;
            int64_t mb = runs[i].mb;
            for (i++; i < nc && runs[i].ma == mb + 1 && runs[i].key > b; i++) mb = runs[i].mb;
            for (int64_t m = ma; m <= mb; m += UM_LINE_CHUNK) {
                const int k = mb - m + 1 < UM_LINE_CHUNK ? (int)(mb - m + 1) : UM_LINE_CHUNK;
                best = x->extreme(x->s, x->type, l, m, k, sign, best, arg);
                *taken += k;
            }
        }
    }
    return best > floor_key ? best : -INFINITY;
}

float um_line_extreme_brute(const um_sampler *s, const um_line *l, float sign, float floor_key)
{
    float best = -INFINITY;
    for (int64_t m = l->m0; m <= l->m1; m++) {
        float p[3];
        um_line_point(s, l, m, p);
        const float v = sign * s->sample(s, p[0], p[1], p[2]);
        if (v > best) best = v;
    }
    return best > floor_key ? best : -INFINITY;
}

/* Segment k's weight, its length as the lattice rounds it. */
static inline double seg_weight(double t0, double dt, int64_t k)
{
    const double a = t0 + (double)k * dt;
    return (a + dt) - a;
}

static double last_segment(const um_sampler *s, double t0, double t1, double dt, int64_t nseg, const float q[3])
{
    return (t1 - (t0 + (double)(nseg - 1) * dt)) * s->sample(s, q[0], q[1], q[2]);
}

double um_line_average(const um_extreme_ctx *x, const um_line *l, double t0, double t1, double dt, int64_t nseg,
                       const float q_last[3], um_line_run *runs, int64_t *taken)
{
    /* runs: the blocks first, then one block's cells at a time after them */
    double sum = 0;
    int64_t took = 1;
    if (l->m1 >= l->m0) {
        const int nb = um_line_runs(x, l, 1, l->m0, l->m1, 1.f, UM_KEY_NONZERO, -INFINITY, runs, 0);
        float vals[UM_LINE_CHUNK + 16];
        for (int b = 0; b < nb; b++) {
            const int nc = um_line_runs(x, l, 0, runs[b].ma, runs[b].mb, 1.f, UM_KEY_NONZERO, -INFINITY, runs, nb);
            for (int c = nb; c < nc;) {
                /* neighbouring cells' runs as one stretch (the same points in the same order) */
                const int64_t ma = runs[c].ma;
                int64_t mb = runs[c].mb;
                for (c++; c < nc && runs[c].ma == mb + 1; c++) mb = runs[c].mb;
                for (int64_t m = ma; m <= mb; m += UM_LINE_CHUNK) {
                    const int k = mb - m + 1 < UM_LINE_CHUNK ? (int)(mb - m + 1) : UM_LINE_CHUNK;
                    x->values(x->s, x->type, l, m, k, vals);
                    took += k;
                    for (int j = 0; j < k; j++) sum += seg_weight(t0, dt, m + j) * vals[j];
                }
            }
        }
    }
    sum += last_segment(x->s, t0, t1, dt, nseg, q_last);
    *taken = took;
    return sum / (t1 - t0);
}

double um_line_average_brute(const um_sampler *s, const um_line *l, double t0, double t1, double dt, int64_t nseg,
                             const float q_last[3])
{
    double sum = 0;
    for (int64_t m = l->m0; m <= l->m1; m++) {
        float p[3];
        um_line_point(s, l, m, p);
        sum += seg_weight(t0, dt, m) * s->sample(s, p[0], p[1], p[2]);
    }
    sum += last_segment(s, t0, t1, dt, nseg, q_last);
    return sum / (t1 - t0);
}
