/* tiles.c -- the pixel loop in tiles (tiles.h). */
#include "render/ray/tiles.h"
#include "base/pool.h"

#include <stdatomic.h>

typedef struct {
    um_frame *fr;
    umbra_image *img;
    const char *phase;
    um_pixel_fn pixel;
    void *ctx;
    int tiles_x;
    int64_t ntiles;
    atomic_llong done;
} tile_job;

static void run_tile(void *arg, int64_t task, int worker)
{
    tile_job *job = arg;
    umbra_image *img = job->img;
    if (um_cancelled(job->fr)) return;
    const int tx = (int)(task % job->tiles_x), ty = (int)(task / job->tiles_x);
    const int x1 = (tx + 1) * UM_TILE < img->width ? (tx + 1) * UM_TILE : img->width;
    const int y1 = (ty + 1) * UM_TILE < img->height ? (ty + 1) * UM_TILE : img->height;
    for (int y = ty * UM_TILE; y < y1; y++)
        for (int x = tx * UM_TILE; x < x1; x++) job->pixel(job->ctx, x, y, img->rgba + 4 * ((size_t)y * img->width + x), worker);
    um_progress(job->fr, job->phase, atomic_fetch_add(&job->done, 1) + 1, job->ntiles, worker);
}

int um_render_tiles(um_frame *fr, umbra_image *img, const char *phase, um_pixel_fn pixel, void *ctx)
{
    tile_job job = {.fr = fr, .img = img, .phase = phase, .pixel = pixel, .ctx = ctx,
                    .tiles_x = (img->width + UM_TILE - 1) / UM_TILE};
    job.ntiles = (int64_t)job.tiles_x * ((img->height + UM_TILE - 1) / UM_TILE);
    atomic_init(&job.done, 0);
    um_pool_run(fr->pool, job.ntiles, run_tile, &job);
    return um_cancelled(fr) ? um_cancel_error() : 0;
}
