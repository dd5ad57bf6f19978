/* channels.h -- the volumes and TFs of --channel N:TF beyond the first
 * (channels.c); the first is the input itself, read as its component. */
#ifndef UM_CLI_CHANNELS_H
#define UM_CLI_CHANNELS_H

#include "options.h"

typedef struct {
    umbra_volume *vol[4];       /* [0] unused: the input */
    umbra_tf *tf[4];            /* [0] unused: the input's TF */
} um_cli_channels;

/* Channels 1.. of c (nothing without --channel): each component read from
 * c->input with c's load options, its TF made from its name against it,
 * and all set into c->ro (nchannels, channel, channel_tf; channel[0] and
 * channel_tf[0] NULL: the input and its TF). 0, or 1 after printing the
 * error; ch is freed by um_cli_channels_free either way. */
int um_cli_load_channels(um_cli *c, um_cli_channels *ch);
void um_cli_channels_free(um_cli_channels *ch);

#endif
