/* ui.h -- the state of umbra view's window, shared by view.c (events,
 * drawing, actions) and replay.c (the --script playback, which acts
 * through the same events as the user). */
#ifndef UM_VIEWER_UI_H
#define UM_VIEWER_UI_H

#define SDL_MAIN_HANDLED
#include <SDL.h>

#include "script.h"
#include "tf2d_panel.h"
#include "view.h"
#include "view_render.h"

#include <stdint.h>

typedef enum { UM_DRAG_NONE, UM_DRAG_ORBIT, UM_DRAG_PAN, UM_DRAG_LIGHT, UM_DRAG_TF, UM_DRAG_CROP, UM_DRAG_TF2D } um_viewer_drag;

typedef struct {
    um_viewer_args *va;
    const umbra_volume *vol;
    um_viewer_renderer *vr;
    int W, H, win_w, win_h;        /* image area; window */

    umbra_render_options ro, ro0;  /* the view now; as it started (for r) */
    umbra_shadows shadows;         /* the shadow method composite frames use (projections take none) */
    int labels_on;                 /* the label overlay is drawn (l; composite mode only) */
    const umbra_volume *labels;    /* the label map of --labels or --tf labels, NULL without */
    int labels_only;               /* --tf labels: the labels alone */
    const umbra_tf2d *tf2d;        /* --tf2d or made by g, NULL without */
    int tf2d_on;                   /* g: it classifies (composite mode only), its panel replaces the strip */
    /* Its panel: the histogram, the selected widget, the handle being
     * dragged with the widget and point where the drag began; each edit
     * makes a new 2D TF, and the old ones stay alive until the viewer
     * ends (a request's options may still point at them; a widget is
     * ~100 bytes). */
    um_tf2d_hist *hist2d;
    int tf2d_sel, tf2d_edited, ntf2d_old;
    um_tf2d_handle tf2d_handle;
    umbra_tf2d_widget tf2d_start;
    double tf2d_v0, tf2d_g0;
    umbra_tf2d **tf2d_old;
    const char *tf2d_out;          /* --save-tf2d FILE: where the edited 2D TF goes (NULL: beside each screenshot) */
    const umbra_tf2d *tf2d_saved;  /* the 2D TF last written, to tf2d_path */
    char tf2d_path[1100];
    int nchannels;                 /* --channel: how many (drawn in composite mode only) */
    umbra_tf *tf;
    char tf_arg[1024];             /* --tf for the equivalent command */
    int tf_edited, preset;
    unsigned long gen;             /* the newest request */

    um_viewer_drag drag;
    int last_x, last_y, tf_sel, shift_script;
    int mouse_x, mouse_y;          /* where the pointer was last seen (a, A and the wheel over the 2D-TF panel) */
    int crop_face;                 /* the crop box face being dragged (cropbox.h) */
    double last_input;
    int moving;                    /* the newest request is interactive */

    um_viewer_frame *shown;
    int help, help_pages, dirty;   /* help: 0 off, else the page shown (of help_pages) */
    char message[512];
    double message_until;
    uint32_t *fb;
    double hist[256];

    int frame_log;
    long frames;
    double t0;
    int next_shot, pending_shots, running, quitting, status;
    char *shot_wait;               /* script: the screenshot it waits for */

    SDL_Window *win;
    SDL_Renderer *ren;
    SDL_Texture *tex;
    Uint32 wake_event;
    um_viewer_script sc;
    int have_script;
} um_viewer;

/* view.c: write a screenshot of the full-quality frame to path_given, or
 * (NULL) to the next free umbra-view-NNN.png, with the umbra render
 * command that makes it. */
void um_viewer_screenshot(um_viewer *v, const char *path_given);
/* view.c: 2D-TF editing, as the keys and clicks do it (the script's
 * tf2d-add and tf2d-delete): a widget of type added at window pixel (x, y)
 * of the panel (the panel's centre when (x, y) is outside it), selected;
 * the selected widget deleted. 0, or -1 after saying why in the window. */
int um_viewer_tf2d_add(um_viewer *v, umbra_tf2d_type type, int x, int y);
int um_viewer_tf2d_delete(um_viewer *v);
/* replay.c: run the script as far as it can go at time t (seconds; it
 * never blocks the loop). */
void um_viewer_script_tick(um_viewer *v, double t);

#endif
