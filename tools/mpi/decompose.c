/* decompose.c -- the k-d decomposition and its visibility order
 * (decompose.h). */
#include "decompose.h"

#include <math.h>
#include <stdlib.h>

typedef struct { um_kd *kd; int nnodes; const int64_t *dims; } builder;

/* Node for the region lo .. hi (index coordinates) shared by ranks
 * first .. first + n - 1; returns its index. */
static int build(builder *b, const int64_t lo[3], const int64_t hi[3], int first, int n)
{
    const int id = b->nnodes++;
    um_kd_node *node = &b->kd->nodes[id];
    if (n == 1) {
        um_brick *br = &b->kd->bricks[first];
        for (int a = 0; a < 3; a++) {
            br->own_lo[a] = lo[a];
            br->own_hi[a] = hi[a];
            const int64_t G = b->kd->ghost;
            br->lo[a] = lo[a] - G > 0 ? lo[a] - G : 0;
            br->hi[a] = hi[a] + G < b->dims[a] - 1 ? hi[a] + G : b->dims[a] - 1;
        }
        *node = (um_kd_node){-1, first, {-1, -1}, 0};
        return id;
    }
    int axis = 0;
    for (int a = 1; a < 3; a++)
        if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
    const int nl = n / 2;
    /* The region's extent along the axis, hi - lo, is what its samples
     * cover: split it in proportion. */
    const int64_t split = lo[axis] + (int64_t)llround((double)(hi[axis] - lo[axis]) * nl / n);
    int64_t hl[3] = {hi[0], hi[1], hi[2]}, lh[3] = {lo[0], lo[1], lo[2]};
    hl[axis] = split;
    lh[axis] = split;
    const int c0 = build(b, lo, hl, first, nl);
    const int c1 = build(b, lh, hi, first + nl, n - nl);
    node = &b->kd->nodes[id];
    *node = (um_kd_node){axis, -1, {c0, c1}, split};
    return id;
}

int um_kd_build(um_kd *kd, const int64_t dims[3], int n, int64_t ghost)
{
    kd->nbricks = n;
    kd->ghost = ghost > UM_GHOST ? ghost : UM_GHOST;
    kd->bricks = calloc((size_t)n, sizeof *kd->bricks);
    kd->nodes = calloc((size_t)(2 * n - 1), sizeof *kd->nodes);
    if (!kd->bricks || !kd->nodes) { um_kd_free(kd); return -1; }
    builder b = {kd, 0, dims};
    const int64_t lo[3] = {0, 0, 0}, hi[3] = {dims[0] - 1, dims[1] - 1, dims[2] - 1};
    build(&b, lo, hi, 0, n);
    return 0;
}

void um_kd_free(um_kd *kd)
{
    free(kd->bricks);
    free(kd->nodes);
    kd->bricks = NULL;
    kd->nodes = NULL;
}

static void visit(const um_kd *kd, int id, const double dir[3], const double *eye, int *order, int *n)
{
    const um_kd_node *node = &kd->nodes[id];
    if (node->axis < 0) { order[(*n)++] = node->brick; return; }
    /* The viewer is below the plane: rays cross the lower half first. */
    const int below = eye ? eye[node->axis] < (double)node->split : dir[node->axis] > 0;
    visit(kd, node->child[below ? 0 : 1], dir, eye, order, n);
    visit(kd, node->child[below ? 1 : 0], dir, eye, order, n);
}

void um_kd_order(const um_kd *kd, const double dir[3], const double *eye, int *order)
{
    int n = 0;
    visit(kd, 0, dir, eye, order, &n);
}
