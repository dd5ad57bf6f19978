/* iso.h -- the renderer of --mode iso (iso.c); the crossings it looks
 * for are frame/iso_cross.h's. */
#ifndef UMBRA_RENDER_ISO_H
#define UMBRA_RENDER_ISO_H

#include "render/frame/frame.h"
#include "umbra.h"

/* Every pixel's surfaces; no_skip turns the macrocells off. */
int um_render_iso(um_frame *fr, umbra_image *img, int no_skip);

#endif
