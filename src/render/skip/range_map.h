/* range_map.h -- for a grid of parallel rays, where each ray first enters
 * and last leaves the non-empty cells (range_map.c). */
#ifndef UMBRA_RANGE_MAP_H
#define UMBRA_RANGE_MAP_H

#include "render/core/camera.h"
#include "render/skip/macrocell.h"

/* A grid of parallel rays: the ray of pixel (x, y) is o + x ox + y oy
 * + t dir (world; dir a unit vector, ox, oy and dir perpendicular), for
 * x < width, y < height. An orthographic camera's, as um_camera_ray
 * gives its rays; the slicer's light buffer. */
typedef struct { double o[3], ox[3], oy[3], dir[3]; int width, height; } um_ray_grid;
void um_ray_grid_camera(const um_camera *cam, um_ray_grid *g);

/* For a grid of parallel rays, what um_macrocell_ray_range gives, for
 * every ray at once and unwidened (range_map.c). Built per frame for bands
 * of band_rows rows; then um_range_tile fills, for the w x h pixels
 * from (x0, y0), range[2 i] and range[2 i + 1] (i row-major in the tile):
 * where pixel i's ray (t as the grid's) first enters a non-empty cell and
 * last leaves one, +inf and -inf if it meets none. NULL (with the error
 * set) if out of memory. */
typedef struct um_range_map um_range_map;
/* One ray's range from the map, widened by the margin as
 * um_macrocell_ray_range widens it and clipped to [t0, t1]; 0 if the
 * ray meets no non-empty cell. */
int um_range_widen(const float range[2], const float step[3], float t0, float t1, float *ta, float *tb);
/* The same with the margin given (um_macrocell_margin of the step). */
int um_range_widen_by(const float range[2], float margin, float t0, float t1, float *ta, float *tb);
um_range_map *um_range_map_new(const umbra_volume *vol, const um_macrocells *mc, const um_ray_grid *g, int band_rows);
void um_range_tile(const um_range_map *map, int x0, int y0, int w, int h, float *range);
void um_range_map_free(um_range_map *map);

#endif
