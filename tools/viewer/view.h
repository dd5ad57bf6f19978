/* view.h -- umbra_viewer, the program behind umbra view: an interactive
 * viewer in an SDL2 window.
 *   main.c         the program: signals, --help, --scene, then the viewer
 *   setup.c        its command line, through tools/cli exactly as umbra
 *                  render parses it, and the volume
 *   view.c         window, events, drawing, the TF strip, the actions
 *   ui.h           the window's state, shared by view.c and replay.c
 *   script.c       reading --script files; replay.c plays them
 *   command.c      the umbra render command and TF file of a screenshot
 *   strip.c        the TF strip's range and point insertion (no SDL)
 *   cropbox.c      the crop box's corners, handles and dragging (no SDL)
 *   font.c         the overlay's glyphs
 *   view_render.c  the render workers
 *
 * The umbra program does not link SDL2 (it and the ~40 libraries it loads
 * cost every process ~15 ms at start); its `umbra view` runs umbra_viewer
 * in its place with the same arguments. */
#ifndef UM_VIEWER_VIEW_H
#define UM_VIEWER_VIEW_H

#include "umbra.h"

/* What the command line gives the viewer. */
typedef struct {
    const char *input;          /* the INPUT argument */
    const char *tf;             /* --tf (default "gray") */
    umbra_load_options load;
    umbra_render_options ro;    /* width/height: the image area of the window */
    umbra_debug_options debug;  /* --simd, --no-empty-skip */
    double background[3];
    int alpha, quiet;
    /* --labels / --tf labels: the label map and its table (loaded by
     * setup, kept for the whole session; freed by um_viewer_args_free). */
    const char *labels_path, *label_table_path;
    umbra_volume *labels;
    umbra_labels *label_table;
    /* --tf2d: its file (ro.tf2d holds it, kept for the session). */
    const char *tf2d_path;
    /* --channel N:TF: the components and TF names, and channels 1..'s
     * volumes and TFs (set into ro; channel 0 is the input and the
     * viewer's TF). */
    int nchannels;
    int channel_component[4];
    const char *channel_tf[4];
    umbra_volume *channel_vol[4];
    umbra_tf *channel_own_tf[4];
    /* --rgba: 3 or 4 (the input's components), 0 without; the colour
     * volumes are channel_vol[1..3] (as um_cli_load_rgba keeps them, set
     * into ro.color), the volume loaded the alpha or the luminance.
     * rgba_alpha_tf: 4 components and no --tf, so the alpha is the
     * opacity (um_cli_rgba_alpha_tf) and the command has no --tf. */
    int rgba, rgba_alpha_tf;
} um_viewer_args;

/* setup.c: parse argv[2..] as umbra render does (one INPUT; -o is not
 * needed and ignored), write the --save-scene file and load the volume.
 * argv is without the viewer's own options (--script, --frame-log), which
 * view.c takes out first.
 * Returns 0, or 1 after printing the error (the same one-line message as
 * umbra render's). */
int um_viewer_setup(int argc, char **argv, um_viewer_args *va, umbra_volume **vol);

void um_viewer_args_free(um_viewer_args *va);

/* view.c: umbra view INPUT [options] (argv[1] is "view", --scene already
 * expanded); the exit status. */
int um_viewer_main(int argc, char **argv);

#endif
