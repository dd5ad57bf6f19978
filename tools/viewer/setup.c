/* setup.c -- the viewer's command line (see view.h): parsed and loaded
 * by tools/cli as umbra render's is. */
#include "view.h"
#include "cli/args.h"
#include "cli/channels.h"
#include "cli/fail.h"
#include "cli/input.h"
#include "cli/options.h"
#include "cli/rgba.h"

#include <stdio.h>
#include <string.h>

int um_viewer_setup(int argc, char **argv, um_viewer_args *va, umbra_volume **vol)
{
    um_cli c;
    um_cli_init(&c);
    if (um_cli_parse(&c, argc, argv, 2)) return 1;
    if (c.positional_count != 1) return um_cli_fail("view needs one INPUT (usage: umbra view INPUT [options])");
    c.input = c.positional[0];
    if (um_cli_save_scene()) return 1;
    um_cli_channels rgb;
    memset(&rgb, 0, sizeof rgb);
    *vol = c.rgba ? um_cli_load_rgba(&c, &rgb) : um_cli_load_input(&c);
    memcpy(va->channel_vol, rgb.vol, sizeof rgb.vol);      /* --rgba's colours, freed with the channels */
    if (!*vol) { um_viewer_args_free(va); return 1; }
    if (c.ro.named_view != UMBRA_VIEW_NONE && !c.ro.index_space && (*vol)->space == UMBRA_SPACE_NONE) {
        um_viewer_args_free(va);
        umbra_volume_free(*vol);
        *vol = NULL;
        return um_cli_fail("'%s' names no anatomical space (as NRRD space:, NIfTI qform/sform, DICOM or MetaImage "
                           "AnatomicalOrientation do), so it has no %s side: use --view AZ,EL", c.input,
                           umbra_view_name(c.ro.named_view));
    }
    if (um_cli_load_labels(&c, *vol, &va->labels, &va->label_table)) {
        um_viewer_args_free(va);
        umbra_volume_free(*vol);
        *vol = NULL;
        return 1;
    }
    um_cli_channels ch;
    memset(&ch, 0, sizeof ch);
    const int failed = !c.rgba && um_cli_load_channels(&c, &ch);     /* the CLI refuses both together */
    if (!c.rgba) {
        memcpy(va->channel_vol, ch.vol, sizeof ch.vol);
        memcpy(va->channel_own_tf, ch.tf, sizeof ch.tf);
    }
    if (failed) {
        um_viewer_args_free(va);
        umbra_volume_free(*vol);
        *vol = NULL;
        return 1;
    }
    va->nchannels = c.nchannels;
    memcpy(va->channel_component, c.channel_component, sizeof va->channel_component);
    memcpy(va->channel_tf, c.channel_tf, sizeof va->channel_tf);
    va->labels_path = c.labels;
    va->label_table_path = c.label_table;
    va->tf2d_path = c.tf2d;
    va->input = c.input;
    va->tf = c.tf ? c.tf : "gray";
    va->rgba = c.rgba;
    va->rgba_alpha_tf = c.rgba == 4 && !c.tf;
    va->load = c.load;
    va->ro = c.ro;
    va->debug = c.debug;
    memcpy(va->background, c.background, sizeof va->background);
    va->alpha = c.alpha;
    va->quiet = c.quiet;
    if (c.ngradient > 0 && !c.quiet)
        fprintf(stderr, "umbra view: warning: --gradient-opacity is not applied by the viewer (a TF file's is)\n");
    if (c.ro.tf2d && !c.quiet)
        fprintf(stderr, "umbra view: note: --tf2d classifies composite frames; the projections and the scalar bar "
                        "take the 1D TF (g turns the 2D TF off and shows the 1D TF's strip)\n");
    return 0;
}

void um_viewer_args_free(um_viewer_args *va)
{
    um_cli_labels_free(va->labels, va->label_table);
    umbra_tf2d_free((umbra_tf2d *)va->ro.tf2d);
    va->ro.tf2d = NULL;
    va->labels = NULL;
    va->label_table = NULL;
    um_cli_channels ch;
    memcpy(ch.vol, va->channel_vol, sizeof ch.vol);
    memcpy(ch.tf, va->channel_own_tf, sizeof ch.tf);
    um_cli_channels_free(&ch);
    memset(va->channel_vol, 0, sizeof va->channel_vol);
    memset(va->channel_own_tf, 0, sizeof va->channel_own_tf);
}
