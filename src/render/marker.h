/* marker.h -- the orientation marker (render option orientation_marker):
 * a triad of the world's axes as the camera sees them, drawn over the
 * image's lower left corner. */
#ifndef UMBRA_RENDER_MARKER_H
#define UMBRA_RENDER_MARKER_H

#include "umbra.h"

/* Where the marker's parts go (pixels, x right, y down, pixel (x, y)'s
 * centre at x + 1/2, y + 1/2). The marker is the square [x0, x1) x [y0, y1)
 * of the image (its corner, clipped to the image): side about 12% of the
 * image's smaller side, at least 40 pixels. Items are the axes' ends,
 * far ones first (the order they are drawn in). */
typedef struct {
    int axis, sign;            /* world axis 0, 1, 2 (x, y, z), and which end (+1, -1) */
    char letter;               /* 'L' 'P' 'S' / 'R' 'A' 'I', or 'x' 'y' 'z' (positive ends only) */
    double ex, ey;             /* the line's end (from the centre) */
    double lx, ly;             /* the letter's centre */
    double depth;              /* along forward: larger is farther */
} um_marker_item;

typedef struct {
    int x0, y0, x1, y1;        /* the corner the marker may change */
    double cx, cy;             /* the triad's centre */
    int scale;                 /* letters: 5 x 7 cells of scale x scale pixels */
    int n;
    um_marker_item item[6];
} um_marker_layout;

/* The layout for an image of w x h pixels. right, up, forward: the
 * camera's unit vectors in world coordinates (the image's x is right, y
 * up). anatomical: the world is LPS (+x left, +y posterior, +z superior),
 * so both ends are lettered; else only the positive ends, x y z. */
void um_orientation_marker_layout(int w, int h, const double right[3], const double up[3], const double forward[3],
                                  int anatomical, um_marker_layout *ly);

/* The colour (linear RGB) of axis a's lines (letter 0) or letters (1). */
void um_orientation_marker_colour(int axis, int letter, float rgb[3]);

/* Draw the marker over img (linear premultiplied RGBA, composited over
 * what is there): each axis a line from the centre, x red, y green, z
 * blue, its end lettered from a built-in 5 x 7 font; an axis along the
 * view is drawn short. Only pixels of the layout's corner change. */
void um_draw_orientation_marker(umbra_image *img, const double right[3], const double up[3], const double forward[3],
                                int anatomical);

#endif
