/* decompose.h -- the k-d decomposition of a volume's index box into one
 * brick per rank, and the bricks' front-to-back order for a view
 * (decompose.c). */
#ifndef UM_MPI_DECOMPOSE_H
#define UM_MPI_DECOMPOSE_H

#include <stdint.h>

/* One brick: its own region (umbra_render_options.own_lo/own_hi: own_lo
 * <= p < own_hi per axis, closed at the whole box's last index) and the
 * voxels it holds, lo .. hi inclusive: the own region and the tree's
 * ghost voxels more each side (UM_GHOST, or umbra_light_ghost's for a
 * light volume), inside the volume. */
typedef struct {
    int64_t own_lo[3], own_hi[3];
    int64_t lo[3], hi[3];
} um_brick;

/* Ghost voxels: trilinear sampling reads one past a point's cell and the
 * central-difference gradient one more; brick.c needs at least 1. */
enum { UM_GHOST = 2 };

/* The k-d tree: node i splits its region along axis at index coordinate
 * split into child[0] (below) and child[1] (at and above); a leaf holds
 * brick (its rank), its axis is -1. Node 0 is the root. */
typedef struct {
    int axis, brick, child[2];
    int64_t split;
} um_kd_node;

typedef struct {
    int nbricks;
    int64_t ghost;
    um_brick *bricks;
    um_kd_node *nodes;    /* 2 nbricks - 1 */
} um_kd;

/* Split [0, dims - 1] into n bricks: each node cuts its region's longest
 * axis (the lowest of equals) at the point that gives its two halves
 * voxels in proportion to their ranks (n / 2 below, the rest above); each
 * brick holds ghost (>= UM_GHOST) voxels around its own region.
 * 0, or -1 (out of memory). */
int um_kd_build(um_kd *kd, const int64_t dims[3], int n, int64_t ghost);
void um_kd_free(um_kd *kd);

/* The bricks front to back: order[0] the nearest. Orthographic (eye NULL):
 * dir is the view direction in index coordinates; perspective: eye is the
 * eye's index coordinates. At each node the child on the viewer's side
 * comes first, which orders any rays' crossings of the two halves. */
void um_kd_order(const um_kd *kd, const double dir[3], const double *eye, int *order);

#endif
