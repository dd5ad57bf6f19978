/* strip.h -- the arithmetic of the viewer's transfer-function strip
 * (strip.c), apart from the window so that it can be tested alone. */
#ifndef UM_VIEWER_STRIP_H
#define UM_VIEWER_STRIP_H

#include "umbra.h"

/* The values the strip spans: the union of the data range [dmin, dmax]
 * and every opacity point of tf (so that no point is drawn stacked at an
 * edge); widened to a unit around a single value. */
void um_viewer_strip_range(double dmin, double dmax, const umbra_tf *tf, double *lo, double *hi);

/* The opacity points in[0..n) with a point (s, a) added, into out (room
 * for n + 1); returns the new count and the index of the added (or
 * changed) point in *at. A point already at s (within eps) takes the
 * opacity a instead of getting a twin at the same value: with a twin the
 * curve would jump at s, to the later twin's opacity, which a click at
 * the strip's end (where a preset often has a point at the data's
 * maximum) would show as a jump at the range's end. A new point splits
 * its segment and keeps that segment's midpoint and sharpness. */
int um_viewer_strip_insert(const umbra_tf_opacity_point *in, int n, double s, double a, double eps,
                           umbra_tf_opacity_point *out, int *at);

#endif
