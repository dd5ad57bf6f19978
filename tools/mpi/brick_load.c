/* brick_load.c -- a rank's brick and the whole volume's statistics
 * (brick_load.h). */
#include "brick_load.h"
#include "data/volume.h"

#include <stdio.h>
#include <string.h>

typedef struct { int rank, ranks, failed; um_kd *kd; const umbra_render_options *ro; } choice;

/* The box of umbra_volume_load_box: the rank's brick of the k-d tree of
 * dims, built here (the first moment the dims are known), with the ghost
 * a light volume's sweep and lookups read where it is one. */
static void choose_brick(void *user, const int64_t dims[3], int64_t lo[3], int64_t hi[3])
{
    choice *c = user;
    const int64_t ghost = c->ro->shadows == UMBRA_SHADOWS_LIGHTVOLUME ? umbra_light_ghost(dims, c->ro) : UM_GHOST;
    if (um_kd_build(c->kd, dims, c->ranks, ghost)) {
        c->failed = 1;
        for (int a = 0; a < 3; a++) lo[a] = hi[a] = 0;
        return;
    }
    const um_brick *b = &c->kd->bricks[c->rank];
    for (int a = 0; a < 3; a++) {
        lo[a] = b->lo[a];
        hi[a] = b->hi[a];
    }
}

umbra_volume *um_brick_load(const char *input, const umbra_load_options *lo, const umbra_render_options *ro,
                            int rank, int ranks, um_kd *kd, int64_t whole_dims[3], int *read_whole)
{
    choice c = {rank, ranks, 0, kd, ro};
    umbra_volume *v = umbra_volume_load_box(input, lo, choose_brick, &c, whole_dims, read_whole);
    if (v && c.failed) {
        umbra_volume_free(v);
        umbra_error_set("out of memory for the bricks");
        return NULL;
    }
    return v;
}

int um_brick_stats(MPI_Comm comm, umbra_volume *brick, const um_brick *b, char *msg, size_t msg_size)
{
    um_stats_parts p;
    int failed = um_stats_parts_init(&p, brick->type) != 0, any = 0;
    MPI_Allreduce(&failed, &any, 1, MPI_INT, MPI_MAX, comm);
    if (any) {
        snprintf(msg, msg_size, "%s", failed ? umbra_error() : "another rank failed");
        um_stats_parts_free(&p);
        return -1;
    }
    /* The own region's voxels, in the brick's indices: own_lo .. own_hi - 1,
     * and own_hi too where the region ends at the volume's last voxel
     * (where the brick, ghosts clamped, ends there too). An empty region
     * gives an empty box, which the passes count nothing of. */
    int64_t olo[3], ohi[3];
    for (int a = 0; a < 3; a++) {
        const int closed = b->own_hi[a] == b->hi[a];
        olo[a] = b->own_lo[a] - b->lo[a];
        ohi[a] = (closed ? b->own_hi[a] : b->own_hi[a] - 1) - b->lo[a];
    }
    um_stats_parts_range(&p, brick, olo, ohi);
    double lo = p.lo, hi = p.hi, sum = p.sum;
    int64_t finite = p.finite;
    MPI_Allreduce(&lo, &p.lo, 1, MPI_DOUBLE, MPI_MIN, comm);
    MPI_Allreduce(&hi, &p.hi, 1, MPI_DOUBLE, MPI_MAX, comm);
    MPI_Allreduce(&sum, &p.sum, 1, MPI_DOUBLE, MPI_SUM, comm);
    MPI_Allreduce(&finite, &p.finite, 1, MPI_INT64_T, MPI_SUM, comm);
    um_stats_parts_hist(&p, brick, olo, ohi);
    MPI_Allreduce(MPI_IN_PLACE, p.hist, p.bins, MPI_INT64_T, MPI_SUM, comm);
    um_stats_parts_finish(&p, brick);
    um_stats_parts_free(&p);
    return 0;
}
