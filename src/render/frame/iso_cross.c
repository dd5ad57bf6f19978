/* iso_cross.c -- the crossings of iso values along a ray (iso_cross.h):
 * sampled at the view step, skipping the cells whose [min, max] holds no
 * value looked for, refined on the trilinear field; and the light through
 * them, by shadow ray or light grid. */
#include "render/frame/iso_cross.h"
#include "render/frame/light_grid.h"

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

/* A walk through the macrocells along q(t) (Amanatides and Woo): the
 * cell c, and per axis the t of its next face and the t between faces.
 * The cells' faces are where um_macrocell_coord changes cell; the last
 * cell along an axis runs to the box's end. */
typedef struct {
    int64_t c[3], n[3];
    double next[3], delta[3];
    int dir[3];
} cell_walk;

static void walk_face(cell_walk *w, const double base[3], const double step[3], int a)
{
    if (step[a] == 0 || (w->dir[a] > 0 && w->c[a] == w->n[a] - 1) || (w->dir[a] < 0 && w->c[a] == 0)) {
        w->next[a] = INFINITY;
        return;
    }
    w->next[a] = ((double)((w->c[a] + (w->dir[a] > 0)) << UM_CELL_SHIFT) - base[a]) / step[a];
}

/* The walk from the cell q(t) lies in just after t. */
static void walk_init(cell_walk *w, const um_macrocells *mc, const um_sampler *s, const double base[3],
                      const double step[3], double t)
{
    float p[3];
    for (int a = 0; a < 3; a++) {
        const double q = base[a] + step[a] * t;
        p[a] = (float)(q < 0 ? 0 : q > s->hi[a] ? s->hi[a] : q);
    }
    um_macrocell_index(mc, p, w->c);
    for (int a = 0; a < 3; a++) {
        w->n[a] = mc->n[a];
        w->dir[a] = step[a] > 0 ? 1 : step[a] < 0 ? -1 : 0;
        w->delta[a] = step[a] != 0 ? (double)(1 << UM_CELL_SHIFT) / fabs(step[a]) : INFINITY;
        walk_face(w, base, step, a);
    }
}

static int64_t walk_cell(const cell_walk *w) { return w->c[0] + w->n[0] * (w->c[1] + w->n[1] * w->c[2]); }

/* The t at which the walk leaves its cell. */
static double walk_exit(const cell_walk *w)
{
    const double x = w->next[0] < w->next[1] ? w->next[0] : w->next[1];
    return x < w->next[2] ? x : w->next[2];
}

/* On to the next cell. */
static void walk_step(cell_walk *w, const double base[3], const double step[3])
{
    int a = 0;
    if (w->next[1] < w->next[a]) a = 1;
    if (w->next[2] < w->next[a]) a = 2;
    w->c[a] += w->dir[a];
    walk_face(w, base, step, a);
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

/* A search's state: the values still looked for, the hits so far and
 * their transmittance; with all, every crossing counts (and none is
 * recorded). */
typedef struct {
    const um_iso_field *f;
    const double *base, *step;
    double t0, dt, len, tr_stop, tr;
    int refine, nh, all;
    unsigned want;
    um_iso_hit *hits;
    int64_t n;
} search;

/* The samples of the stretch [ra, rb]: at ra, the lattice t0 + k dt
 * inside, and rb; returns 1 when the search is over. */
static int march(search *q, double ra, double rb)
{
    const um_iso_field *f = q->f;
    const um_sampler *s = f->s;
    double ta = ra, g[UM_ISO_MAX];
    const double fa = field_at(s, q->base, q->step, ta);
    q->n++;
    for (int k = 0; k < f->n; k++) g[k] = fa - f->v[k];
    int64_t j = (int64_t)floor((ra - q->t0) / q->dt) + 1;
    while (ta < rb) {
        double tb = q->t0 + (double)j * q->dt;
        j++;
        if (tb <= ta) continue;
        if (tb > rb) tb = rb;
        const double fb = field_at(s, q->base, q->step, tb);
        q->n++;
        const int first = q->nh;
        for (int k = 0; k < f->n; k++) {
            const double gb = fb - f->v[k];
            if (q->all && (g[k] >= 0) != (gb >= 0)) {
                q->tr *= 1 - f->opacity[k];
            } else if ((q->want >> k & 1) && (g[k] >= 0) != (gb >= 0)) {
                um_iso_hit *h = q->hits;
                int m = q->nh++;
                h[m].t = q->refine ? refine(s, q->base, q->step, f->v[k], ta, tb, g[k], gb, q->len, &q->n) : tb;
                h[m].which = k;
                for (; m > first && h[m].t < h[m - 1].t; m--) {    /* in ray order among this bracket's */
                    const um_iso_hit x = h[m];
                    h[m] = h[m - 1];
                    h[m - 1] = x;
                }
                q->want &= ~(1u << k);
                q->tr *= 1 - f->opacity[k];
            }
            g[k] = gb;
        }
        if (!q->want || q->tr <= q->tr_stop) return 1;
        ta = tb;
    }
    return 0;
}

/* The cell coordinates of q(t), clamped into the box. */
static void cell_of(const um_iso_field *f, const double base[3], const double step[3], double t, int64_t c[3])
{
    float p[3];
    for (int a = 0; a < 3; a++) {
        const double x = base[a] + step[a] * t;
        p[a] = (float)(x < 0 ? 0 : x > f->s->hi[a] ? f->s->hi[a] : x);
    }
    um_macrocell_index(f->mc, p, c);
}

/* Whether a cell with coordinates between c0's and c1's on every axis
 * (the cells a segment from c0 to c1 can pass: they are boxes) holds a
 * value still looked for. */
static int cells_hold(const um_iso_field *f, const int64_t c0[3], const int64_t c1[3], unsigned want)
{
    const um_macrocells *mc = f->mc;
    int64_t lo[3], hi[3];
    for (int a = 0; a < 3; a++) {
        lo[a] = c0[a] < c1[a] ? c0[a] : c1[a];
        hi[a] = c0[a] < c1[a] ? c1[a] : c0[a];
    }
    for (int64_t z = lo[2]; z <= hi[2]; z++)
        for (int64_t y = lo[1]; y <= hi[1]; y++)
            for (int64_t x = lo[0]; x <= hi[0]; x++)
                if (cell_holds(f, x + mc->n[0] * (y + mc->n[1] * z), want)) return 1;
    return 0;
}

/* Run search q over [t0, t1]. */
static void run(search *q, double t0, double t1)
{
    const um_iso_field *f = q->f;
    if (!(t1 > t0)) return;
    if (!f->mc) {
        march(q, t0, t1);
        return;
    }
    /* A segment shorter than a cell (the light grid's, and the light
     * lookup's) passes at most the 2 x 2 x 2 cells between its ends' (it
     * is marched whole if one of them may hold a crossing), cheaper than
     * walking. */
    if ((t1 - t0) * q->len <= (double)(1 << UM_CELL_SHIFT)) {
        int64_t c0[3], c1[3];
        cell_of(f, q->base, q->step, t0, c0);
        cell_of(f, q->base, q->step, t1, c1);
        if (cells_hold(f, c0, c1, q->want)) march(q, t0, t1);
        return;
    }
    /* Stretches of cells whose range holds a value still looked for. */
    cell_walk w;
    walk_init(&w, f->mc, f->s, q->base, q->step, t0 + 1e-7 * (t1 - t0));
    double t = t0, ra = 0;
    int in = 0;
    while (t < t1) {
        const int holds = cell_holds(f, walk_cell(&w), q->want);
        if (holds && !in) { ra = t; in = 1; }
        else if (!holds && in) {
            in = 0;
            if (march(q, ra, t)) return;
        }
        const double tx = walk_exit(&w);
        if (!(tx < t1)) {
            if (in) march(q, ra, t1);
            return;
        }
        t = tx > t ? tx : t;
        walk_step(&w, q->base, q->step);
    }
}

static double norm3(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

int um_iso_hits(const um_iso_field *f, const double base[3], const double step[3], double t0, double t1,
                double dt, int refine_hits, double tr_stop, um_iso_hit hits[UM_ISO_MAX], int64_t *nsamples)
{
    search q = {f, base, step, t0, dt, norm3(step), tr_stop, 1, refine_hits, 0, 0, (1u << f->n) - 1, hits, 0};
    run(&q, t0, t1);
    *nsamples += q.n;
    return q.nh;
}

float um_iso_transmittance(const um_iso_field *f, const double base[3], const double step[3], double t0, double t1,
                           double dt, int64_t *nsamples)
{
    search q = {f, base, step, t0, dt, norm3(step), 0.0, 1, 0, 0, 1, (1u << f->n) - 1, NULL, 0};
    run(&q, t0, t1);
    *nsamples += q.n;
    return (float)q.tr;
}

void um_iso_field_init(um_iso_field *f, const um_frame *fr, int no_skip)
{
    const umbra_render_options *o = fr->opt;
    f->s = &fr->smp;
    f->mc = no_skip ? NULL : fr->mc;
    f->n = o->niso;
    for (int k = 0; k < o->niso; k++) {
        f->v[k] = o->iso[k];
        f->opacity[k] = o->iso_opacity[k];
    }
}

/* The shadow ray from p: its direction (index units per world unit), its
 * start a hundredth of a voxel off p, its end at the box or, with
 * --clip-shadows cut, where it leaves the kept region; 0 if empty. */
static int light_ray(const um_frame *fr, const double p[3], double step[3], double *t0, double *t1)
{
    const um_sampler *s = &fr->smp;
    *t1 = INFINITY;
    for (int a = 0; a < 3; a++) {
        step[a] = fr->l[a] / fr->vol->spacing[a];
        if (step[a] > 0) *t1 = fmin(*t1, (s->hi[a] - p[a]) / step[a]);
        else if (step[a] < 0) *t1 = fmin(*t1, -p[a] / step[a]);
    }
    *t0 = 1e-2 / norm3(step);
    if (fr->nplanes && fr->opt->clip_shadows) {
        int enter;
        if (!um_clip_ray((const double (*)[4])fr->planes, fr->nplanes, p, step, t0, t1, &enter)) return 0;
    }
    return *t1 > *t0;
}

float um_iso_shadow_ray(const um_frame *fr, const um_iso_field *f, const double p[3], int64_t *nsamples)
{
    double step[3], t0, t1;
    if (!light_ray(fr, p, step, &t0, &t1)) return 1.f;
    return um_iso_transmittance(f, p, step, t0, t1, fr->dt_light, nsamples);
}

float um_iso_light_volume_at(const um_frame *fr, const um_iso_field *f, const double p[3], int64_t *nsamples)
{
    const um_light_grid *g = fr->grid;
    double step[3], t0, t1;
    if (!light_ray(fr, p, step, &t0, &t1)) return 1.f;
    /* the grid one node spacing nearer the light (1 past the box) */
    float L[3] = {1.f, 1.f, 1.f};
    const double reach = g->reach;
    if (reach < t1) {
        float q[3];
        for (int a = 0; a < 3; a++) {
            const double x = p[a] + step[a] * reach;
            q[a] = (float)(x < 0 ? 0 : x > f->s->hi[a] ? f->s->hi[a] : x);
        }
        um_light_grid_lookup(g, q, L);
        t1 = reach;
    }
    return t1 > t0 ? L[0] * um_iso_transmittance(f, p, step, t0, t1, fr->dt_light, nsamples) : L[0];
}
