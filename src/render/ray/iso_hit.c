/* iso_hit.c -- the crossings of iso values along a ray (iso.h): sampled
 * at the view step, skipping the cells whose [min, max] holds no value
 * looked for, refined on the trilinear field. */
#include "render/ray/iso.h"

#include <math.h>

/* The trilinear field at q(t), clamped into the box as every sample is. */
static double field_at(const um_sampler *s, const double base[3], const double step[3], double t)
{
    float p[3];
    for (int a = 0; a < 3; a++) {
        const double q = base[a] + step[a] * t;
        p[a] = (float)(q < 0 ? 0 : q > s->hi[a] ? s->hi[a] : q);
    }
    return s->sample(s, p[0], p[1], p[2]);
}

/* The macrocell q(t) lies in just after t (the cell the ray goes on in),
 * and the t at which the ray leaves it (t1 at the latest). */
static int64_t cell_after(const um_macrocells *mc, const um_sampler *s, const double base[3], const double step[3],
                          double t, double t1, double eps, double *tx)
{
    float p[3];
    for (int a = 0; a < 3; a++) {
        const double q = base[a] + step[a] * (t + eps);
        p[a] = (float)(q < 0 ? 0 : q > s->hi[a] ? s->hi[a] : q);
    }
    int64_t c[3];
    const int64_t i = um_macrocell_index(mc, p, c);
    double x = t1;
    for (int a = 0; a < 3; a++) {
        if (step[a] == 0) continue;
        if (step[a] > 0 && c[a] == mc->n[a] - 1) continue;   /* the last cell runs to the box's end */
        if (step[a] < 0 && c[a] == 0) continue;
        /* the cell's faces along a, as um_macrocell_coord assigns voxels */
        const double face = (double)((c[a] + (step[a] > 0)) << UM_CELL_SHIFT), e = (face - base[a]) / step[a];
        if (e > t && e < x) x = e;
    }
    *tx = x > t ? x : t1;
    return i;
}

/* Whether cell i's range holds a value of the mask want: elsewhere the
 * trilinear field, a blend of the cell's voxels, stays on one side. */
static int cell_holds(const um_iso_field *f, int64_t i, unsigned want)
{
    const float lo = f->mc->minmax[2 * i], hi = f->mc->minmax[2 * i + 1];
    for (int k = 0; k < f->n; k++)
        if ((want >> k & 1) && f->v[k] >= lo && f->v[k] <= hi) return 1;
    return 0;
}

/* The crossing of value v in [a, b], where g = f - v changes sign. */
static double refine(const um_sampler *s, const double base[3], const double step[3], double v, double a, double b,
                     double ga, double gb, double len, int64_t *n)
{
    /* Bisection to 1e-4 voxel, then the secant in the last bracket: the
     * field is smooth there, so the result is far inside 1e-3 voxel. */
    for (int it = 0; it < 64 && (b - a) * len > 1e-4; it++) {
        const double m = 0.5 * (a + b), gm = field_at(s, base, step, m) - v;
        (*n)++;
        if ((gm >= 0) == (ga >= 0)) { a = m; ga = gm; }
        else { b = m; gb = gm; }
    }
    return a + (b - a) * (ga / (ga - gb));
}

int um_iso_hits(const um_iso_field *f, const double base[3], const double step[3], double t0, double t1,
                double dt, int refine_hits, double tr_stop, um_iso_hit hits[UM_ISO_MAX], int64_t *nsamples)
{
    const um_sampler *s = f->s;
    const double len = sqrt(step[0] * step[0] + step[1] * step[1] + step[2] * step[2]);
    const double eps = 1e-7 * (t1 - t0 > 0 ? t1 - t0 : 1);
    unsigned want = (1u << f->n) - 1;
    double tr = 1;
    int nh = 0;
    int64_t n = 0;
    double t = t0;
    while (t < t1 && want) {
        /* The next stretch [ra, rb] of cells that may hold a crossing. */
        double ra = t0, rb = t1;
        if (f->mc) {
            double tx;
            while (t < t1 && !cell_holds(f, cell_after(f->mc, s, base, step, t, t1, eps, &tx), want)) t = tx;
            if (t >= t1) break;
            ra = t;
            while (t < t1 && cell_holds(f, cell_after(f->mc, s, base, step, t, t1, eps, &tx), want)) t = tx;
            rb = t < t1 ? t : t1;
        }
        t = rb;
        /* Samples at ra, the lattice t0 + k dt inside, and rb. */
        double ta = ra, g[UM_ISO_MAX];
        const double fa = field_at(s, base, step, ta);
        n++;
        for (int k = 0; k < f->n; k++) g[k] = fa - f->v[k];
        int64_t j = (int64_t)floor((ra - t0) / dt) + 1;
        while (ta < rb && want) {
            double tb = t0 + (double)j * dt;
            if (tb <= ta) { j++; continue; }
            if (tb > rb) tb = rb;
            const double fb = field_at(s, base, step, tb);
            n++;
            const int first = nh;
            for (int k = 0; k < f->n; k++) {
                const double gb = fb - f->v[k];
                if ((want >> k & 1) && (g[k] >= 0) != (gb >= 0)) {
                    hits[nh].t = refine_hits ? refine(s, base, step, f->v[k], ta, tb, g[k], gb, len, &n) : tb;
                    hits[nh].which = k;
                    /* in ray order among this bracket's hits */
                    for (int m = nh; m > first && hits[m].t < hits[m - 1].t; m--) {
                        const um_iso_hit x = hits[m];
                        hits[m] = hits[m - 1];
                        hits[m - 1] = x;
                    }
                    nh++;
                    want &= ~(1u << k);
                    tr *= 1 - f->opacity[k];
                }
                g[k] = gb;
            }
            if (tr <= tr_stop) { want = 0; break; }
            ta = tb;
            j++;
        }
    }
    *nsamples += n;
    return nh;
}
