/* scalar_bar.h -- the scalar bar (render option scalar_bar): the TF's
 * colours and opacity over the data's value range, with tick labels of
 * the values and the TF's name, drawn along the image's right edge. */
#ifndef UMBRA_RENDER_SCALAR_BAR_H
#define UMBRA_RENDER_SCALAR_BAR_H

#include "umbra.h"

#define UM_SCALAR_BAR_MAXTICKS 5

/* Where the bar's parts go (pixels, x right, y down). The bar is
 * [x0, x1) x [y0, y1): about 4% of the width (at least 6 pixels), 60% of
 * the height, centred vertically, a margin (2% of the width, at least 4)
 * from the right edge. Its left half is the TF's colour, opaque; its right
 * half the colour at the TF's opacity over a checkerboard. Value lo is at
 * the bottom, hi at the top. Labels sit left of the bar, right-aligned,
 * centred on their ticks; the name (upper case) above the bar when it
 * fits. Only the area [ax0, ax1) x [ay0, ay1) changes. ok = 0: the image
 * is too small for the bar (it is skipped). */
typedef struct {
    int ok;
    int x0, y0, x1, y1;
    int ax0, ay0, ax1, ay1;
    int scale;                  /* glyph cells of scale x scale pixels */
    double lo, hi;
    int nticks;
    int tick_y[UM_SCALAR_BAR_MAXTICKS];        /* the tick's row */
    double tick_value[UM_SCALAR_BAR_MAXTICKS];
    char label[UM_SCALAR_BAR_MAXTICKS][32];
    int label_x[UM_SCALAR_BAR_MAXTICKS];       /* the label's left column */
    int has_name, name_x, name_y;             /* the name's top left corner */
    char name[64];
} um_scalar_bar_layout;

/* The layout for an image of w x h pixels, values lo..hi (hi <= lo: the
 * range lo..lo+1), name the TF's (NULL or empty: none). */
void um_scalar_bar_layout_get(int w, int h, double lo, double hi, const char *name, um_scalar_bar_layout *ly);

/* The value the bar shows in pixel row y (its centre y + 1/2). */
double um_scalar_bar_value(const um_scalar_bar_layout *ly, int y);

/* The shortest %.Ng form of v (fewest characters) that reads back as %g's
 * 6 digits: 127.5, 100, 1e-07, 1.23457e+06. */
void um_scalar_bar_format(double v, char *buf, size_t n);

/* Draw the bar of tf over lo..hi into img (linear premultiplied RGBA;
 * the bar's pixels are opaque, its labels composited). Nothing is drawn
 * when the image is too small. */
void um_draw_scalar_bar(umbra_image *img, const umbra_tf *tf, double lo, double hi);

#endif
