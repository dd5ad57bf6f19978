/* channels.c -- the volumes and TFs of --channel N:TF (channels.h). */
#include "channels.h"
#include "fail.h"

#include <string.h>

int um_cli_load_channels(um_cli *c, um_cli_channels *ch)
{
    memset(ch, 0, sizeof *ch);
    if (!c->nchannels) return 0;
    for (int k = 1; k < c->nchannels; k++) {
        umbra_load_options lo = c->load;
        lo.have_component = 1;
        lo.component = c->channel_component[k];
        if (!(ch->vol[k] = umbra_volume_load(c->input, &lo)))
            return um_cli_fail("--channel %d:%s: %s", c->channel_component[k], c->channel_tf[k], umbra_error());
        if (!(ch->tf[k] = umbra_tf_from_arg(c->channel_tf[k], ch->vol[k])))
            return um_cli_fail("--channel %d:%s: %s", c->channel_component[k], c->channel_tf[k], umbra_error());
        c->ro.channel[k] = ch->vol[k];
        c->ro.channel_tf[k] = ch->tf[k];
    }
    c->ro.nchannels = c->nchannels;
    c->ro.channel[0] = NULL;
    c->ro.channel_tf[0] = NULL;
    return 0;
}

void um_cli_channels_free(um_cli_channels *ch)
{
    for (int k = 0; k < 4; k++) {
        umbra_volume_free(ch->vol[k]);
        umbra_tf_free(ch->tf[k]);
        ch->vol[k] = NULL;
        ch->tf[k] = NULL;
    }
}
