/* rgba.h -- --rgba: a 3- or 4-component volume drawn with its own colours
 * (rgba.c). */
#ifndef UM_CLI_RGBA_H
#define UM_CLI_RGBA_H

#include "channels.h"

/* The input's components 0..2 as the colour volumes (kept in ch->vol[1..3]
 * and set into c->ro.color) and the volume whose opacity is drawn: with 4
 * components the alpha as float in [0,1] (uint8: A / 255), with 3 the
 * colours' luminance 0.2126 R + 0.7152 G + 0.0722 B (in the data's units)
 * through --tf's opacity. c->rgba becomes the count. NULL after printing
 * the error (data with another count of components is refused). */
umbra_volume *um_cli_load_rgba(um_cli *c, um_cli_channels *ch);
/* The TF of the alpha component (4 components, no --tf): opacity = alpha
 * per opacity unit, linear over [0,1]; NULL with umbra_error set. */
umbra_tf *um_cli_rgba_alpha_tf(void);

#endif
