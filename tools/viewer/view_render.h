/* view_render.h -- the render workers of umbra view (view_render.c).
 *
 * Two threads, each with its own umbra_renderer (so each keeps its own
 * light grid and empty-space cells between frames):
 *   - the preview worker renders every new request at once at a reduced
 *     resolution and a larger step (level 0: adaptive, ~1/4 of the window;
 *     level 1, once the user stops: 1/2 of the window);
 *   - the refine worker renders the request the user stopped at with the
 *     user's own options (level 2: full size, normal step) and writes the
 *     screenshots. While the preview worker is busy it pauses between
 *     slices (through the progress callback), so previews keep their
 *     frame rate.
 * Requests are never queued: a worker always takes the newest one, and a
 * frame of an older request than the one shown is dropped. The UI thread
 * only submits requests and takes finished frames; wake() tells it that
 * something is ready (it is called from the workers). */
#ifndef UMBRA_VIEW_RENDER_H
#define UMBRA_VIEW_RENDER_H

#include "umbra.h"

#include <stdint.h>

enum { UM_VIEWER_LEVEL_PREVIEW = 0, UM_VIEWER_LEVEL_HALF = 1, UM_VIEWER_LEVEL_FULL = 2 };

typedef struct um_viewer_frame {
    int width, height;          /* pixels of this frame */
    int level;                  /* UM_VIEWER_LEVEL_* */
    unsigned long gen;          /* the request it shows */
    double step;                /* the step it was rendered with */
    double render_ms;           /* umbra_render's wall time */
    int light_cached;           /* lightvolume: the light grid was reused */
    umbra_render_options ro;    /* the request's (full-quality) options */
    uint32_t *argb;             /* 0xAARRGGBB, over the background, sRGB as the PNG */
} um_viewer_frame;

typedef struct um_viewer_renderer um_viewer_renderer;

/* Start the workers on vol (which must outlive them). background and alpha
 * are for the screenshots (and the background of the frames). */
um_viewer_renderer *um_viewer_renderer_start(const umbra_volume *vol, const double background[3], int alpha,
                                   const umbra_debug_options *debug,
                                   void (*wake)(void *user), void *wake_user);
/* Stop the workers (each finishes the frame it is rendering) and free. */
void um_viewer_renderer_stop(um_viewer_renderer *vr);

/* A new request (ro and tf are copied); returns its generation.
 * interactive: the user is still moving, so only previews are rendered
 * until um_viewer_renderer_settle(). */
unsigned long um_viewer_renderer_submit(um_viewer_renderer *vr, const umbra_render_options *ro,
                                   const umbra_tf *tf, int interactive);
/* The user stopped: refine the newest request. */
void um_viewer_renderer_settle(um_viewer_renderer *vr);

/* The best frame finished since the last call (newest request, highest
 * level), or NULL. The caller owns it. */
um_viewer_frame *um_viewer_renderer_take(um_viewer_renderer *vr);
void um_viewer_frame_free(um_viewer_frame *f);

/* Write the full-quality render of the newest request to path (PNG or
 * PFM) in the background; announce is printed on success. The outcome
 * arrives through um_viewer_renderer_message(). */
int um_viewer_renderer_screenshot(um_viewer_renderer *vr, const char *path, const char *announce);
/* The next message from the workers, or NULL; *failed says whether it is
 * an error, *path which screenshot it is about. The caller frees both. */
char *um_viewer_renderer_message(um_viewer_renderer *vr, int *failed, char **path);

#endif
