/* options.h -- the command line of umbra and umbra_viewer (options.c):
 * the input, load, render and debug options, the background and the
 * flags, as DESIGN 7 and umbra --help give them. */
#ifndef UM_CLI_OPTIONS_H
#define UM_CLI_OPTIONS_H

#include "umbra.h"

enum { UM_CLI_GRADIENT_MAX = 64 };

typedef struct {
    const char *input, *output, *tf;
    umbra_load_options load;
    umbra_render_options ro;
    umbra_debug_options debug;
    double background[3];
    int alpha, stats, json, quiet;
    int have_up;                /* --up was given */
    int have_shadows;           /* --shadows was given */
    int turntable;              /* --turntable N: frames around the up axis */
    const char *path;           /* --path FILE: key frames */
    double fps;                 /* --fps (movies; default 24) */
    int niso_opacity;           /* --iso-opacity: how many given, 0 if not */
    int ngradient;              /* --gradient-opacity G0,A0,G1,A1,...: points, 0 if not given */
    umbra_tf_gradient_point gradient[UM_CLI_GRADIENT_MAX];
    const char *labels;         /* --labels FILE: a label map overlaid */
    const char *label_table;    /* --label-table FILE */
    const char *tf2d;           /* --tf2d FILE (loaded into ro.tf2d) */
    int nchannels;              /* --channel N:TF, up to 4 times: component N through TF */
    int channel_component[4];
    const char *channel_tf[4];
    int rgba;                   /* --rgba: 1; after loading, the count of components (3, 4) */
    int positional_count;
    const char *positional[4];
} um_cli;

/* The defaults: the library's load and render options, nothing else set. */
void um_cli_init(um_cli *c);
/* What parsing allocated (the 2D TF of --tf2d). */
void um_cli_free(um_cli *c);
/* Parse argv[first..] into c (options anywhere, up to 4 positional
 * arguments); 0, or 1 after printing the error. */
int um_cli_parse(um_cli *c, int argc, char **argv, int first);

#endif
