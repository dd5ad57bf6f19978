/* render.c -- umbra render and umbra demo: an image from a volume. */
#include "commands.h"
#include "cli/args.h"
#include "cli/fail.h"
#include "cli/channels.h"
#include "cli/input.h"
#include "cli/rgba.h"
#include "cli/options.h"
#include "animate.h"
#include "base/sys.h"
#include "umbra.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

/* Progress on stderr for renders that take more than a second, when
 * stderr is a terminal. */
typedef struct { double start, last; int shown; } progress_state;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

/* Never cancels: the CLI renders every frame it is asked for. */
static int show_progress(void *user, const char *phase, double fraction)
{
    progress_state *p = user;
    double t = now_s();
    if (t - p->start < 1.0 || t - p->last < 0.25) return 0;
    p->last = t;
    p->shown = 1;
    fprintf(stderr, "\rumbra: %s %3.0f%%   ", phase, 100 * fraction);
    return 0;
}

static void print_stats(const umbra_volume *vol, const umbra_render_options *ro, const umbra_stats *st)
{
    double secs = st->ms_render > 0 ? st->ms_render / 1e3 : 1e-9;
    printf("{\"dims\":[%lld,%lld,%lld],\"type\":\"%s\",\"size\":[%d,%d],\"shadows\":\"%s\","
           "\"shading\":\"%s\",\"step\":%g,\"threads\":%d,"
           "\"ms_setup\":%.3f,\"ms_light\":%.3f,\"ms_render\":%.3f,\"ms_total\":%.3f,"
           "\"rays\":%lld,\"samples\":%lld,\"light_samples\":%lld,\"samples_per_second\":%.4g,"
           "\"light_bytes\":%zu,\"light_cached\":%s,\"simd\":\"%s\",\"peak_rss_mib\":%.1f}\n",
           (long long)vol->dims[0], (long long)vol->dims[1], (long long)vol->dims[2],
           umbra_type_name(vol->type), ro->width, ro->height, umbra_shadows_name(ro->shadows),
           umbra_shading_name(ro->shading), ro->step, st->threads,
           st->ms_setup, st->ms_light, st->ms_render, st->ms_total,
           (long long)st->rays, (long long)st->samples, (long long)st->light_samples,
           (double)(st->samples + st->light_samples) / secs, st->light_bytes,
           st->light_cached ? "true" : "false", st->simd ? st->simd : "scalar", um_peak_rss_mib());
}

/* The outputs umbra_image_write knows, checked before the volume is loaded. */
static const char *const image_exts[] = {".png", ".pfm", NULL};

static int render_and_write(um_cli *c, const umbra_volume *vol, const char *tfname, um_path *path)
{
    /* --rgba with an alpha component and no --tf: the alpha is the opacity */
    umbra_tf *tf = c->rgba == 4 && !c->tf ? um_cli_rgba_alpha_tf() : umbra_tf_from_arg(tfname, vol);
    if (!tf) return um_cli_fail("%s", umbra_error());
    if (c->ngradient > 0) {
        if (umbra_tf_set_gradient_opacity(tf, c->gradient, c->ngradient)) {
            umbra_tf_free(tf);
            return um_cli_fail("%s", umbra_error());
        }
        tf->ignored_gradient = 0;
    }
    if (tf->ignored_gradient && !c->quiet)
        fprintf(stderr, "umbra: warning: '%s' has a gradient opacity, which umbra does not apply\n", tfname);
    char warning[512];
    if (!c->quiet && umbra_tf_check(tf, vol, warning, sizeof warning))
        fprintf(stderr, "umbra: warning: %s\n", warning);
    if (c->ro.named_view != UMBRA_VIEW_NONE && !c->ro.index_space && vol->space == UMBRA_SPACE_NONE) {
        umbra_tf_free(tf);
        return um_cli_fail("'%s' names no anatomical space (as NRRD space:, NIfTI qform/sform, DICOM or MetaImage "
                           "AnatomicalOrientation do), so it has no %s side: use --view AZ,EL", c->input,
                           umbra_view_name(c->ro.named_view));
    }
    if (!c->quiet && !c->ro.index_space && !umbra_volume_orthonormal(vol))
        fprintf(stderr, "umbra: warning: '%s': the axes' directions are not perpendicular (sheared); "
                "drawing the volume unsheared, turned by their nearest rotation\n", c->input);
    umbra_image *img = umbra_image_new(c->ro.width, c->ro.height);
    umbra_renderer *r = umbra_renderer_new();
    umbra_stats st;
    int rc = 1;
    progress_state prog = {now_s(), 0, 0};
    if (!c->quiet && isatty(2)) {
        c->ro.progress = show_progress;
        c->ro.progress_user = &prog;
    }
    if (!img || !r || umbra_renderer_set_debug(r, &c->debug)) { um_cli_fail("%s", umbra_error()); goto done; }
    if (c->turntable || path) {
        const um_animation an = {c->turntable, path, c->output, c->fps};
        c->ro.progress = NULL;       /* animate shows frames done instead */
        rc = um_animate(&an, vol, tf, r, &c->ro, c->background, c->alpha, c->quiet);
        goto done;
    }
    int failed = umbra_render(r, vol, tf, &c->ro, img, &st);
    if (prog.shown) fputs("\r                              \r", stderr);
    if (failed) { um_cli_fail("%s", umbra_error()); goto done; }
    if (umbra_image_write(img, c->output, c->background, c->alpha)) { um_cli_fail("%s", umbra_error()); goto done; }
    if (c->stats) { print_stats(vol, &c->ro, &st); fflush(stdout); }
    rc = 0;
done:
    umbra_renderer_free(r);
    umbra_image_free(img);
    umbra_tf_free(tf);
    return rc;
}

/* Before loading anything: the key-frame path read, and every output
 * writable (one image; the frames of --turntable or --path; a movie).
 * 0, or 1 after printing the error. */
static int check_outputs(um_cli *c, um_path **path)
{
    if (c->path && !(*path = um_path_load(c->path))) return 1;
    int frames = *path ? um_path_frames(*path) : c->turntable;
    if (frames) return um_animate_check(c->output, frames);
    if (um_animate_is_movie(c->output))
        return um_cli_fail("'%s': a movie needs frames: --turntable N or --path FILE", c->output);
    return um_cli_check_output(c->output, image_exts);
}

int um_cmd_render(int argc, char **argv)
{
    um_cli c;
    um_cli_init(&c);
    if (um_cli_parse(&c, argc, argv, 2)) return 1;
    if (c.positional_count != 1) return um_cli_fail("render needs one INPUT (usage: umbra render INPUT -o OUT.png)");
    if (!c.output) return um_cli_fail("render needs an output: -o OUT.png or -o OUT.pfm");
    c.input = c.positional[0];
    um_path *path = NULL;
    umbra_volume *vol = NULL;
    um_cli_channels chans;
    memset(&chans, 0, sizeof chans);
    if (!check_outputs(&c, &path) && !um_cli_save_scene())
        vol = c.rgba ? um_cli_load_rgba(&c, &chans) : um_cli_load_input(&c);
    umbra_volume *lab = NULL;
    umbra_labels *table = NULL;
    /* (--rgba's colour volumes are in chans already; the CLI refuses it with --channel) */
    int rc = vol && !um_cli_load_labels(&c, vol, &lab, &table) && (c.rgba || !um_cli_load_channels(&c, &chans))
                 ? render_and_write(&c, vol, c.tf ? c.tf : "gray", path)
                 : 1;
    um_cli_channels_free(&chans);
    um_cli_labels_free(lab, table);
    umbra_volume_free(vol);
    um_path_free(path);
    um_cli_free(&c);
    return rc;
}

int um_cmd_demo(int argc, char **argv)
{
    um_cli c;
    um_cli_init(&c);
    /* A cumulus in the afternoon sun: warm light from the upper right, the
     * sky's blue behind, shadowed undersides. */
    c.ro.shading = UMBRA_SHADING_ISOTROPIC;
    c.ro.ambient = 0.25;
    c.ro.diffuse = 1.0;
    c.ro.light_elevation = 55;
    c.ro.light_azimuth = 40;
    c.ro.light_color[0] = 1.0; c.ro.light_color[1] = 0.95; c.ro.light_color[2] = 0.85;
    c.ro.light_intensity = 1.15;
    c.ro.elevation = 12;
    c.ro.zoom = 1.6;
    c.background[0] = 0.32; c.background[1] = 0.50; c.background[2] = 0.78;
    if (um_cli_parse(&c, argc, argv, 2)) return 1;
    if (c.positional_count) return um_cli_fail("demo takes no input file (it makes its own)");
    if (!c.output) c.output = "umbra-demo.png";
    um_path *path = NULL;
    if (check_outputs(&c, &path) || um_cli_save_scene()) { um_path_free(path); return 1; }
    umbra_volume *vol = umbra_demo_cloud(160);
    if (!vol) { um_path_free(path); return um_cli_fail("%s", umbra_error()); }
    vol->spacing[0] = vol->spacing[1] = vol->spacing[2] = 1.0 / 159;
    int rc = render_and_write(&c, vol, c.tf ? c.tf : "cloud", path);
    if (!rc && !c.quiet && !path && !c.turntable) fprintf(stderr, "umbra: wrote %s\n", c.output);
    umbra_volume_free(vol);
    um_path_free(path);
    um_cli_free(&c);
    return rc;
}

