/* cropbox.h -- the viewer's crop box (cropbox.c, no SDL): an index box
 * [x0,x1]x[y0,y1]x[z0,z1] (--crop-index) drawn over the image, with a
 * handle at each face's centre that drags the face along its axis. */
#ifndef UM_VIEWER_CROPBOX_H
#define UM_VIEWER_CROPBOX_H

#include "umbra.h"

/* The whole volume: 0 .. n-1 on each axis. */
void um_cropbox_full(const umbra_volume *vol, double box[6]);
/* The image positions of the box's 8 corners (corner c has x from bit 0,
 * y bit 1, z bit 2: 0 low, 1 high) and of its 6 face handles (face f =
 * 2 axis + side). 0, or -1 (a point behind a perspective eye). */
int um_cropbox_project(const umbra_volume *vol, const umbra_render_options *opt, const double box[6],
                       double corner[8][2], double handle[6][2]);
/* The face whose handle lies within radius pixels of (x, y), the nearest;
 * -1 for none. */
int um_cropbox_pick(const umbra_volume *vol, const umbra_render_options *opt, const double box[6], double x,
                    double y, double radius);
/* Move face f by the image motion (dx, dy) in pixels: along its axis by
 * the motion's component on the axis's image direction, kept inside the
 * volume and at least one voxel from the opposite face. */
void um_cropbox_drag(const umbra_volume *vol, const umbra_render_options *opt, double box[6], int f, double dx,
                     double dy);

#endif
