/* brick.h -- a brick render's set-up (umbra_render_options.have_brick,
 * brick.c): the options checked and the frame's brick filled. */
#ifndef UMBRA_RENDER_BRICK_H
#define UMBRA_RENDER_BRICK_H

#include "render/frame/frame.h"
#include "umbra.h"

/* With o->have_brick: checks the brick's options against vol, writes into
 * *whole vol's header with the whole volume's dims and no data, and fills
 * fr->brick (its whole pointing at *whole). 0, or -1 with the error set. */
int um_brick_setup(um_frame *fr, const umbra_render_options *o, const umbra_volume *vol, umbra_volume *whole);

#endif
