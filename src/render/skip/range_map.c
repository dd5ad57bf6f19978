/* range_map.c -- for every ray of a grid of parallel rays at once (an
 * orthographic camera's, a light buffer's), the stretch that passes
 * non-empty cells (macrocell.h).
 *
 * Walking each ray through the cells to find its first and last non-empty
 * one (um_macrocell_ray_range) costs a walk per ray; the map costs a pass
 * over the surface cells per frame. The first
 * non-empty cell a ray meets is the one it enters first, the last the one
 * it leaves last, so the stretch is the union over the non-empty cells of
 * where the ray is inside them. Only cells on the surface of the
 * non-empty region count: a ray reaches an inner cell (all six face
 * neighbours non-empty) through a neighbour's closed box, at the same t
 * or earlier, and leaves it the same way. A run of surface cells along x
 * is one box. The boxes are binned by the bands of the grid's rows their
 * projections cover, and each tile of the grid draws its band's boxes
 * into its pixels, row by row, in double. */
#include "base/vec3.h"
#include "render/core/camera.h"
#include "render/skip/range_map.h"
#include "render/skip/macrocell.h"
#include "umbra.h"

#include <stdio.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

typedef struct {
    double lo[3], hi[3];       /* index space, widened by eps */
    int x0, x1, y0, y1;        /* the pixels it may cover */
} range_box;

struct um_range_map {
    range_box *box;
    int64_t nbox;
    int band_rows, nbands;
    int64_t *band_start;           /* band b's boxes: band_box[band_start[b] .. band_start[b + 1]) */
    int32_t *band_box;
    double b00[3], bx[3], by[3];   /* ray base (index space) at pixel (x, y): b00 + x bx + y by */
    double inv[3];                 /* 1 / step, 0 where the ray is parallel to the axis */
};

static int surface_cell(const um_macrocells *mc, int64_t x, int64_t y, int64_t z)
{
    const int64_t c[3] = {x, y, z};
    for (int a = 0; a < 3; a++)
        for (int d = -1; d <= 1; d += 2) {
            int64_t q[3] = {c[0], c[1], c[2]};
            q[a] += d;
            if (q[a] < 0 || q[a] >= mc->n[a]) return 1;
            if (mc->empty[q[0] + mc->n[0] * (q[1] + mc->n[1] * q[2])]) return 1;
        }
    return 0;
}

/* The grid coordinates (x, y) of index point q: where a ray through it
 * starts, in pixels. */
static void project(const umbra_volume *vol, const um_ray_grid *g, const double q[3], double *x, double *y)
{
    double p[3];
    for (int a = 0; a < 3; a++) p[a] = vol->origin[a] + q[a] * vol->spacing[a] - g->o[a];
    *x = v3_dot(p, g->ox) / v3_dot(g->ox, g->ox);
    *y = v3_dot(p, g->oy) / v3_dot(g->oy, g->oy);
}

static void box_rect(const umbra_volume *vol, const um_ray_grid *g, range_box *b)
{
    double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
    for (int i = 0; i < 8; i++) {
        double q[3] = {i & 1 ? b->hi[0] : b->lo[0], i & 2 ? b->hi[1] : b->lo[1], i & 4 ? b->hi[2] : b->lo[2]}, x, y;
        project(vol, g, q, &x, &y);
        xmin = fmin(xmin, x); xmax = fmax(xmax, x);
        ymin = fmin(ymin, y); ymax = fmax(ymax, y);
    }
    /* A pixel further out than this misses the box by far more than any
     * rounding; clamp to the image, as doubles first: the ends may be far
     * out of int's range (x0 > x1: none). */
    const double w = g->width, h = g->height;
    b->x0 = (int)fmin(fmax(0.0, ceil(xmin - 1e-3)), w);
    b->x1 = (int)fmax(fmin(w - 1, floor(xmax + 1e-3)), -1.0);
    b->y0 = (int)fmin(fmax(0.0, ceil(ymin - 1e-3)), h);
    b->y1 = (int)fmax(fmin(h - 1, floor(ymax + 1e-3)), -1.0);
}

/* The surface cells' x runs, as boxes; NULL if out of memory. */
static range_box *surface_boxes(const umbra_volume *vol, const um_macrocells *mc, const um_ray_grid *g,
                                int64_t *nbox)
{
    const double S = (double)(1 << UM_CELL_SHIFT);
    /* Positions differ from the caster's floats by rounding: the boxes
     * are widened by far more than that. */
    double dmax = 1;
    for (int a = 0; a < 3; a++) dmax = fmax(dmax, (double)mc->vdims[a]);
    const double eps = fmax(1.0 / 64, dmax / 4096);
    int64_t cap = 64, n = 0;
    range_box *box = malloc((size_t)cap * sizeof *box);
    if (!box) return NULL;
    for (int64_t z = 0; z < mc->n[2]; z++)
        for (int64_t y = 0; y < mc->n[1]; y++)
            for (int64_t x = 0; x < mc->n[0]; x++) {
                if (mc->empty[x + mc->n[0] * (y + mc->n[1] * z)] || !surface_cell(mc, x, y, z)) continue;
                int64_t x1 = x;
                while (x1 + 1 < mc->n[0] && !mc->empty[x1 + 1 + mc->n[0] * (y + mc->n[1] * z)] &&
                       surface_cell(mc, x1 + 1, y, z))
                    x1++;
                if (n == cap) {
                    range_box *nb = realloc(box, (size_t)(cap *= 2) * sizeof *box);
                    if (!nb) { free(box); return NULL; }
                    box = nb;
                }
                range_box *b = &box[n++];
                const int64_t c0[3] = {x, y, z}, c1[3] = {x1, y, z};
                for (int a = 0; a < 3; a++) {   /* a cell's samples lie in [8c, 8c + 8], inside the volume */
                    b->lo[a] = (double)c0[a] * S - eps;
                    b->hi[a] = fmin((double)(c1[a] + 1) * S, (double)(mc->vdims[a] - 1)) + eps;
                }
                box_rect(vol, g, b);
                x = x1;
            }
    *nbox = n;
    return box;
}

/* Where the ray of pixel (x, y) is inside box b, for x in [xa, xb] of one
 * row y (row[2 (x - xa)] and the next float: its range so far):
 * along each axis a it is in the box's slab for t in [n_a(x), n_a(x) + w_a]
 * with n_a(x) = c_a + x d_a (axes the ray is parallel to: x limits
 * instead). The ray meets the box iff every slab's entry precedes every
 * other's exit: linear conditions on x, so the row's pixels that meet the
 * box are an interval, and the pixels in it need no test. */
static void range_row(const um_range_map *map, const range_box *b, int y, int xa, int xb, float *row)
{
    double c[3], d[3], w[3], xlo = b->x0 > xa ? b->x0 : xa, xhi = b->x1 < xb ? b->x1 : xb;
    for (int a = 0; a < 3; a++) {
        const double base = map->b00[a] + y * map->by[a];    /* at x = 0 */
        if (map->inv[a] == 0.0) {               /* lo <= base + x bx <= hi */
            c[a] = -1e300; d[a] = 0.0; w[a] = 2e300;
            const double bx = map->bx[a];
            if (bx == 0.0) {
                if (base < b->lo[a] || base > b->hi[a]) return;
            } else {
                const double ea = (b->lo[a] - base) / bx, eb = (b->hi[a] - base) / bx;
                xlo = fmax(xlo, ceil(ea < eb ? ea : eb));
                xhi = fmin(xhi, floor(ea < eb ? eb : ea));
            }
            continue;
        }
        const double near = map->inv[a] > 0 ? b->lo[a] : b->hi[a];
        c[a] = (near - base) * map->inv[a];
        d[a] = -map->bx[a] * map->inv[a];
        w[a] = (b->hi[a] - b->lo[a]) * fabs(map->inv[a]);
    }
    for (int a = 0; a < 3; a++)         /* entry a before exit e: x k <= r */
        for (int e = 0; e < 3; e++) {
            if (a == e || map->inv[a] == 0.0 || map->inv[e] == 0.0) continue;
            const double k = d[a] - d[e], r = c[e] + w[e] - c[a];
            if (k > 0) xhi = fmin(xhi, floor(r / k));
            else if (k < 0) xlo = fmax(xlo, ceil(r / k));
            else if (r < 0) return;
        }
    if (!(xlo <= xhi)) return;           /* (before the conversions: either may be far out of int's range) */
    /* Each pixel's float range takes the float of tin if tin is below it
     * (then that float is at or below it too: rounding to nearest keeps
     * the order with a float) and of tout if above: compared as floats,
     * without a branch. */
    float *r = row + 2 * ((int)xlo - xa);
    const int n = (int)xhi - (int)xlo + 1;
    if (d[0] == 0.0 && d[1] == 0.0 && d[2] == 0.0) {    /* the same at every pixel (a view along an axis) */
        const double f0 = c[0] + w[0], f1 = c[1] + w[1], f2 = c[2] + w[2];
        double tin = c[0] > c[1] ? c[0] : c[1], tout = f0 < f1 ? f0 : f1;
        tin = tin > c[2] ? tin : c[2];
        tout = tout < f2 ? tout : f2;
        const float a = (float)tin, b = (float)tout;
        for (int i = 0; i < n; i++) {
            r[2 * i] = a < r[2 * i] ? a : r[2 * i];
            r[2 * i + 1] = b > r[2 * i + 1] ? b : r[2 * i + 1];
        }
        return;
    }
    for (int i = 0; i < n; i++) {
        const int x = (int)xlo + i;
        double n0 = c[0] + x * d[0], n1 = c[1] + x * d[1], n2 = c[2] + x * d[2];
        double f0 = n0 + w[0], f1 = n1 + w[1], f2 = n2 + w[2];
        double tin = n0 > n1 ? n0 : n1, tout = f0 < f1 ? f0 : f1;
        tin = tin > n2 ? tin : n2;
        tout = tout < f2 ? tout : f2;
        const float a = (float)tin, b = (float)tout;
        r[2 * i] = a < r[2 * i] ? a : r[2 * i];
        r[2 * i + 1] = b > r[2 * i + 1] ? b : r[2 * i + 1];
    }
}

void um_range_tile(const um_range_map *map, int x0, int y0, int w, int h, float *range)
{
    for (int i = 0; i < 2 * w * h; i += 2) {
        range[i] = INFINITY;
        range[i + 1] = -INFINITY;
    }
    for (int band = y0 / map->band_rows; band <= (y0 + h - 1) / map->band_rows && band < map->nbands; band++)
        for (int64_t i = map->band_start[band]; i < map->band_start[band + 1]; i++) {
            const range_box *b = &map->box[map->band_box[i]];
            if (b->x1 < x0 || b->x0 > x0 + w - 1) continue;
            const int ya = b->y0 > y0 ? b->y0 : y0, yb = b->y1 < y0 + h - 1 ? b->y1 : y0 + h - 1;
            /* the band's boxes may start above it: each row once, in its own band */
            const int ra = ya > band * map->band_rows ? ya : band * map->band_rows;
            const int rb = yb < (band + 1) * map->band_rows - 1 ? yb : (band + 1) * map->band_rows - 1;
            for (int y = ra; y <= rb; y++) range_row(map, b, y, x0, x0 + w - 1, range + 2 * (size_t)(y - y0) * w);
        }
}

int um_range_widen(const float range[2], const float step[3], float t0, float t1, float *ta, float *tb)
{
    return um_range_widen_by(range, um_macrocell_margin(step), t0, t1, ta, tb);
}

int um_range_widen_by(const float range[2], float margin, float t0, float t1, float *ta, float *tb)
{
    if (!(range[0] <= range[1])) return 0;
    *ta = range[0] - margin > t0 ? range[0] - margin : t0;
    *tb = range[1] + margin < t1 ? range[1] + margin : t1;
    if (*tb < *ta) *tb = *ta;
    return 1;
}

void um_range_map_free(um_range_map *map)
{
    if (!map) return;
    free(map->box);
    free(map->band_start);
    free(map->band_box);
    free(map);
}

/* Bin the boxes by the bands of rows they cover. */
static int bin_boxes(um_range_map *map, int height)
{
    map->nbands = (height + map->band_rows - 1) / map->band_rows;
    if (!(map->band_start = calloc((size_t)map->nbands + 1, sizeof *map->band_start))) return -1;
    int64_t total = 0;
    for (int64_t i = 0; i < map->nbox; i++)
        if (map->box[i].y0 <= map->box[i].y1 && map->box[i].x0 <= map->box[i].x1)
            for (int b = map->box[i].y0 / map->band_rows; b <= map->box[i].y1 / map->band_rows; b++) {
                map->band_start[b + 1]++;
                total++;
            }
    for (int b = 0; b < map->nbands; b++) map->band_start[b + 1] += map->band_start[b];
    if (!(map->band_box = malloc((size_t)(total > 0 ? total : 1) * sizeof *map->band_box))) return -1;
    int64_t *fill = malloc(((size_t)map->nbands + 1) * sizeof *fill);
    if (!fill) return -1;
    for (int b = 0; b <= map->nbands; b++) fill[b] = map->band_start[b];
    for (int64_t i = 0; i < map->nbox; i++)
        if (map->box[i].y0 <= map->box[i].y1 && map->box[i].x0 <= map->box[i].x1)
            for (int b = map->box[i].y0 / map->band_rows; b <= map->box[i].y1 / map->band_rows; b++)
                map->band_box[fill[b]++] = (int32_t)i;
    free(fill);
    return 0;
}

void um_ray_grid_camera(const um_camera *cam, um_ray_grid *g)
{
    const double du = 2.0 / cam->width * cam->half_w, dv = -2.0 / cam->height * cam->half_h;
    const double u0 = (1.0 / cam->width - 1.0) * cam->half_w, v0 = (1.0 - 1.0 / cam->height) * cam->half_h;
    for (int a = 0; a < 3; a++) {
        g->o[a] = cam->eye[a] + u0 * cam->right[a] + v0 * cam->up[a];
        g->ox[a] = du * cam->right[a];
        g->oy[a] = dv * cam->up[a];
        g->dir[a] = cam->forward[a];
    }
    g->width = cam->width;
    g->height = cam->height;
}

um_range_map *um_range_map_new(const umbra_volume *vol, const um_macrocells *mc, const um_ray_grid *g,
                                     int band_rows)
{
    um_range_map *map = calloc(1, sizeof *map);
    if (!map) goto oom;
    map->band_rows = band_rows;
    if (!(map->box = surface_boxes(vol, mc, g, &map->nbox)) || map->nbox > INT32_MAX || bin_boxes(map, g->height)) goto oom;
    /* The ray of pixel (x, y) in index space: base(x, y) + step t. */
    double t_far = 0;
    for (int i = 0; i < 8; i++) {
        double p[3];
        for (int a = 0; a < 3; a++)
            p[a] = vol->origin[a] + ((i >> a) & 1 ? (double)(vol->dims[a] - 1) * vol->spacing[a] : 0.0) - g->o[a];
        t_far = fmax(t_far, fabs(v3_dot(p, g->dir)));
    }
    for (int a = 0; a < 3; a++) {
        map->b00[a] = (g->o[a] - vol->origin[a]) / vol->spacing[a];
        map->bx[a] = g->ox[a] / vol->spacing[a];
        map->by[a] = g->oy[a] / vol->spacing[a];
        /* An axis the ray moves less along than a thousandth of a voxel,
         * far less than the boxes' widening, is treated as parallel. */
        const double step = g->dir[a] / vol->spacing[a];
        map->inv[a] = fabs(step) * t_far < 1e-3 ? 0.0 : 1.0 / step;
    }
    return map;
oom:
    um_range_map_free(map);
    umbra_error_set("out of memory for the ray ranges");
    return NULL;
}
