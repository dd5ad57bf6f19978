/* view.h -- umbra view, the interactive viewer (tools/view.c: window,
 * events, overlay, TF strip; tools/view_render.c: the render workers).
 * The command line is parsed by tools/umbra.c exactly as umbra render
 * parses it (cli_view_setup); the viewer takes out its own options
 * (--script, --frame-log) first.
 *
 * The viewer is a program of its own, umbra_viewer: tools/umbra.c built
 * with these files and SDL2. The umbra program does not link SDL2 (it and
 * the ~40 libraries it loads cost every process ~15 ms at start); its
 * `umbra view` runs umbra_viewer in its place with the same arguments. */
#ifndef UMBRA_VIEW_H
#define UMBRA_VIEW_H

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
} view_args;

/* tools/umbra.c: parse argv[2..] as umbra render does (one INPUT; -o is
 * not needed and ignored) and load the volume. Returns 0, or 1 after
 * printing the error (the same one-line message as umbra render's). */
int cli_view_setup(int argc, char **argv, view_args *va, umbra_volume **vol);

#ifdef UMBRA_NO_MAIN
/* Builds of tools/umbra.c without its main (the fuzz targets) link no
 * viewer and must never open a window. */
static inline int cmd_view(int argc, char **argv) { (void)argc; (void)argv; return 1; }
#else
/* tools/view.c: umbra view INPUT [options]; the exit status. */
int cmd_view(int argc, char **argv);
#endif

#endif
