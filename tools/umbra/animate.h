/* animate.h -- umbra render --turntable N / --path FILE (animate.c): the
 * frames of a camera moving around the volume, written as numbered images
 * (OUT_000.png, ..., or OUT's own %03d) or, through ffmpeg, as one .mp4 or
 * .webm, each file whole or not at all. */
#ifndef UM_UMBRA_ANIMATE_H
#define UM_UMBRA_ANIMATE_H

#include "umbra.h"

/* A key-frame path: {"frames": N, "keys": [{"frame": F, "azimuth": ...,
 * "elevation": ..., "zoom": ..., "pan": [x, y], "light_elevation": ...,
 * "light_azimuth": ..., "light_intensity": ..., "parallel_scale": ...}]}:
 * each field interpolated linearly between the keys that set it, held
 * before the first and after the last, the command line's value where no
 * key sets it. */
typedef struct um_path um_path;
um_path *um_path_load(const char *file);      /* NULL after printing the error */
void um_path_free(um_path *p);
int um_path_frames(const um_path *p);

typedef struct {
    int turntable;              /* frames around the up axis (without a path) */
    um_path *path;              /* or the key frames */
    const char *output;         /* -o */
    double fps;                 /* movies' frame rate */
} um_animation;

/* 1 if out is a movie (.mp4, .webm). */
int um_animate_is_movie(const char *out);
/* Before loading: the outputs can be written (the first frame's name, or
 * the movie and ffmpeg on the PATH); 0, or 1 after printing the error. */
int um_animate_check(const char *out, int frames);
/* Render and write every frame; 0, or 1 after printing the error. Frames
 * written before a failure stay (each whole); a movie is written only
 * when every frame is. */
int um_animate(const um_animation *an, const umbra_volume *vol, const umbra_tf *tf, umbra_renderer *r,
               const umbra_render_options *base, const double background[3], int alpha, int quiet);

#endif
