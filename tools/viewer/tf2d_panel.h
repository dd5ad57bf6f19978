/* tf2d_panel.h -- the arithmetic of the viewer's 2D-TF panel
 * (tf2d_panel.c), apart from the window: the (value, |grad|) histogram,
 * picking a widget's handle and dragging it, and writing the 2D TF. */
#ifndef UM_VIEWER_TF2D_PANEL_H
#define UM_VIEWER_TF2D_PANEL_H

#include "umbra.h"

enum { UM_TF2D_HIST_V = 256, UM_TF2D_HIST_G = 64 };

/* Log counts (0..1) of the voxels' (value, central-difference |grad|,
 * data units per world unit as the renderer's) over [vlo, vhi] x [0, gmax],
 * gmax the largest magnitude found; interior voxels, a stride of them in
 * volumes above 2^22. */
typedef struct {
    double vlo, vhi, gmax;
    float c[UM_TF2D_HIST_G][UM_TF2D_HIST_V];
} um_tf2d_hist;

void um_viewer_tf2d_hist(const umbra_volume *vol, um_tf2d_hist *h);

/* Handles: a rectangle's corners (v0,g0) (v1,g0) (v0,g1) (v1,g1); a
 * triangle's apex and its top's right end (width, gradient_max); inside a
 * widget, the whole widget. */
typedef enum { UM_TF2D_MOVE, UM_TF2D_C00, UM_TF2D_C10, UM_TF2D_C01, UM_TF2D_C11, UM_TF2D_APEX, UM_TF2D_TOP } um_tf2d_handle;

/* The widget under (v, g) and its handle: a handle within tol_v, tol_g of
 * it first (the panel's top gmax stands for an unbounded range), else the
 * last widget whose region holds the point; -1 if none. */
int um_viewer_tf2d_pick(const umbra_tf2d *t, double gmax, double v, double g, double tol_v, double tol_g,
                        um_tf2d_handle *handle);

/* w (a copy of the widget as the drag began) with its handle moved by
 * (dv, dg); a rectangle's top dragged to gmax or above becomes unbounded
 * again; ranges stay ordered and gradients non-negative. */
void um_viewer_tf2d_drag(umbra_tf2d_widget *w, um_tf2d_handle handle, double dv, double dg, double gmax);

/* Editing: each edit makes a new 2D TF (the old one stays as it is). */

/* The colours added widgets take and f cycles through (linear RGB), and
 * the one after rgb's (the first when rgb is none of them). */
enum { UM_TF2D_PALETTE = 8 };
void um_viewer_tf2d_palette(int k, double rgb[3]);
int um_viewer_tf2d_palette_next(const double rgb[3]);

/* The widget a click (or a key) adds at (v, g) of a panel over [vlo, vhi]
 * x [0, gmax]: a rectangle centred there, 1/8 of the value range wide and
 * 1/4 of gmax high (moved up to keep its gradients non-negative); or a
 * triangle with its apex at value v and its top at g (at least gmax/4),
 * 1/8 of the value range wide there. Opacity 0.5, palette colour k. */
umbra_tf2d_widget um_viewer_tf2d_default(umbra_tf2d_type type, double v, double g, double vlo, double vhi, double gmax,
                                         int k);

/* t with widget k replaced by *w, or (w NULL) without widget k; k == t->n
 * (or t NULL, k 0) appends *w. NULL with umbra_error set: a bad widget,
 * k out of range, or the last widget deleted (a 2D TF has one at least). */
umbra_tf2d *um_viewer_tf2d_edit(const umbra_tf2d *t, int k, const umbra_tf2d_widget *w);

/* An opacity one step (dir +1 or -1) up or down the 0.05 grid, in [0,1]. */
double um_viewer_tf2d_opacity_step(double a, int dir);

/* The file format of umbra_tf2d_load (exact: %.17g) written whole or not
 * at all (a temporary file renamed: never a half-written one); replace 0:
 * never over an existing file. 0, or -1 with umbra_error set. */
int um_viewer_write_tf2d_json(const umbra_tf2d *t, const char *path, int replace);

#endif
