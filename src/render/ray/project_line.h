/* project_line.h -- the samples of a projection ray as a line of points
 * p0 + m d, m = m0 .. m1 (index space, each coordinate clamped to the
 * box), the cells those points fall in, and the extreme of the field over
 * them (project_line.c): the fast path that visits cells by their extreme
 * and the brute force it must equal bit for bit. The points are computed
 * in float as written here by the scalar code and by the vector kernel
 * (project_simd.h), so both sample the same points. */
#ifndef UMBRA_RENDER_PROJECT_LINE_H
#define UMBRA_RENDER_PROJECT_LINE_H

#include "render/core/sampler.h"
#include "render/skip/macrocell.h"

#include <stdint.h>

typedef struct um_line {
    float p0[3], d[3];
    int64_t m0, m1;          /* the points taken; none when m1 < m0 */
    double inv_d[3];         /* 1 / d (0 where d is): the cell walk's guesses */
} um_line;

/* MIP's and MinIP's points: where the ray base + t step (index space),
 * t in [t0, t1], crosses the planes m h of its main axis (the axis it
 * runs most along), h the view step `step` (voxels) made a whole
 * fraction of a voxel so that the voxels' own planes are among them (at
 * most 1); the ends with a margin of 1e-4 so that float rounding keeps
 * the box's faces. */
void um_line_planes(const float base[3], const float step[3], double t0, double t1, double view_step, um_line *l);
/* um_line_planes in two parts: what depends on the direction and the step
 * alone (the same for parallel rays), then each ray's p0, m0 and m1; the
 * same line, bit for bit. */
typedef struct { int ax; double h; float d[3]; double inv_d[3]; } um_line_shape_t;
void um_line_shape(const float step[3], double view_step, um_line_shape_t *sh);
void um_line_place(const um_line_shape_t *sh, const float base[3], const float step[3], double t0, double t1,
                   um_line *l);
/* The average's points: the midpoints of the segments [t0 + k dt,
 * t0 + (k+1) dt], k = 0 .. nseg-2 (the last, cut segment is sampled
 * apart). */
void um_line_segments(const float base[3], const float step[3], double t0, double dt, int64_t nseg, um_line *l);

/* Point m of the line, as both samplers compute it. */
static inline void um_line_point(const um_sampler *s, const um_line *l, int64_t m, float p[3])
{
    for (int a = 0; a < 3; a++) {
        const float q = l->p0[a] + (float)m * l->d[a];
        p[a] = q < 0.f ? 0.f : q > s->hi[a] ? s->hi[a] : q;
    }
}

/* The trilinear values at points m0 .. m0 + n - 1 of the line into out
 * (n <= UM_LINE_CHUNK): the scalar code, or a vector kernel's. */
typedef void (*um_line_values_fn)(const um_sampler *s, umbra_type type, const um_line *l, int64_t m0, int n,
                                  float *out);
enum { UM_LINE_CHUNK = 64 };
void um_line_values_scalar(const um_sampler *s, umbra_type type, const um_line *l, int64_t m0, int n, float *out);
/* The largest of best and sign * f at points m0 .. m0 + n - 1 (n <=
 * UM_LINE_CHUNK), *arg moved to the first point that raised it: the
 * scalar code, or a vector kernel's. */
typedef float (*um_line_extreme_fn)(const um_sampler *s, umbra_type type, const um_line *l, int64_t m0, int n,
                                    float sign, float best, int64_t *arg);
float um_line_extreme_scalar(const um_sampler *s, umbra_type type, const um_line *l, int64_t m0, int n, float sign,
                             float best, int64_t *arg);

/* A coarse level over the macrocells: min and max of each block of 4^3
 * cells (32^3 voxels), so that a ray steps over empty stretches in
 * blocks and enters a block only when it may hold the extreme. */
enum { UM_COARSE_SHIFT = 2 };
typedef struct {
    int64_t n[3];
    float *minmax;           /* 2 per block, x fastest */
    float vmin, vmax;        /* over all blocks */
} um_coarse_cells;
int64_t um_coarse_count(const um_macrocells *mc, int64_t n[3]);
void um_coarse_build(const um_macrocells *mc, um_coarse_cells *cc);

/* What the extreme search reads. */
typedef struct {
    const um_sampler *s;
    const um_macrocells *mc;
    const um_coarse_cells *cc;
    umbra_type type;         /* the volume's, for the kernel */
    um_line_values_fn values;
    um_line_extreme_fn extreme;
    float floor_key;         /* keys at or below it need no samples (project.c) */
} um_extreme_ctx;

/* A stretch of the line's points in one cell (or block), with sign times
 * its max (MIP) or min (MinIP) as key. */
typedef struct { float key; int level; int64_t ma, mb; } um_line_run;
/* The runs a ray can hold: its cells along each axis, at both levels. */
int um_line_run_cap(const um_macrocells *mc);

/* The walk's parts, for the bundles' walk (project_bundle.c). The cell
 * coordinate along axis a of point m at a level's shift (3: cells, 5:
 * blocks), as the sampler picks its cell. */
int64_t um_line_coord(const um_extreme_ctx *x, const um_line *l, int a, int64_t m, int shift);
/* The first point after m (up to mend) whose coordinate along a is not c,
 * with that coordinate in *cn; or mend + 1. */
int64_t um_line_first_change(const um_extreme_ctx *x, const um_line *l, int a, int64_t c, int64_t m, int64_t mend,
                             int shift, int64_t *cn);
/* Appends to runs[n..] the runs of points ma .. mb at a level (0: cells,
 * 1: blocks) whose key beats `beat`, in order; returns the new count.
 * UM_KEY_EXTREME: sign times the max (MIP) or -min (MinIP);
 * UM_KEY_NONZERO: +inf unless every voxel is 0. */
enum { UM_KEY_EXTREME, UM_KEY_NONZERO };
int um_line_runs(const um_extreme_ctx *x, const um_line *l, int level, int64_t ma, int64_t mb, float sign, int how,
                 float beat, um_line_run *runs, int n);

/* The largest sign * f over the line's points (sign 1: MIP, -1: MinIP),
 * or -inf when it is at or below floor_key (then it is not computed: the
 * pixel is transparent whatever it is). Visits the blocks by key, highest
 * first, and a block's cells that can beat the largest found in order
 * (neighbours sampled as one stretch), and stops when no block left can
 * beat it; point `hint` (a neighbour's argmax, ignored outside m0 .. m1 or
 * when negative) is taken first so that the bound rises early. *arg gets
 * the first point holding the extreme (-1 without), *taken the samples
 * taken. runs: um_line_run_cap of them. */
float um_line_extreme(const um_extreme_ctx *x, const um_line *l, float sign, int64_t hint, um_line_run *runs,
                      int64_t *arg, int64_t *taken);
/* The same by sampling every point. */
float um_line_extreme_brute(const um_sampler *s, const um_line *l, float sign, float floor_key);

/* The length-weighted mean of --mode average: point k is segment k's
 * midpoint (the line's m0 .. m1 within 0 .. nseg-2: points left out are
 * known to be 0), weight w(k) = (t0 + k dt + dt) - (t0 + k dt);
 * the last segment, [t0 + (nseg-1) dt, t1], is sampled at its midpoint
 * q_last with its length; the mean divides by t1 - t0. Points in cells
 * whose voxels are all 0 are not sampled (their value is exactly 0, and
 * adds exactly nothing to the sum). runs: um_line_run_cap of them. */
double um_line_average(const um_extreme_ctx *x, const um_line *l, double t0, double t1, double dt, int64_t nseg,
                       const float q_last[3], um_line_run *runs, int64_t *taken);
double um_line_average_brute(const um_sampler *s, const um_line *l, double t0, double t1, double dt, int64_t nseg,
                             const float q_last[3]);

#endif
