/* tiles.h -- one ray per pixel over the image in 16 x 16 tiles on the
 * pool's threads, with progress and cancelling (tiles.c): the loop the
 * projections (project.c) and the isosurfaces (iso.c) share. */
#ifndef UMBRA_RENDER_TILES_H
#define UMBRA_RENDER_TILES_H

#include "render/frame/frame.h"
#include "umbra.h"

/* The tiles' side: a tile's pixels run row by row on one worker. */
enum { UM_TILE = 16 };

/* The premultiplied colour of pixel (x, y) into out. */
typedef void (*um_pixel_fn)(void *ctx, int x, int y, float out[4], int worker);

/* Every pixel of img through pixel(ctx, ...), reported as phase; 0, or -1
 * (um_cancel_error) when the frame was cancelled. */
int um_render_tiles(um_frame *fr, umbra_image *img, const char *phase, um_pixel_fn pixel, void *ctx);

#endif
