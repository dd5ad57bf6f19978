/* command.c -- what umbra view writes beside a screenshot (command.h):
 * the umbra render command of the view, and the edited TF as ParaView
 * JSON. */
#include "command.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct { char *s; size_t n, cap; int oom; } sbuf;

static void sb_add(sbuf *b, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static void sb_add(sbuf *b, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int k = vsnprintf(NULL, 0, fmt, ap);
    va_end(ap);
    if (k < 0 || b->oom) return;
    if (b->n + (size_t)k + 1 > b->cap) {
        size_t cap = 2 * (b->n + (size_t)k + 1);
        char *s = realloc(b->s, cap);
        if (!s) { b->oom = 1; return; }
        b->s = s;
        b->cap = cap;
    }
    va_start(ap, fmt);
    vsnprintf(b->s + b->n, b->cap - b->n, fmt, ap);
    va_end(ap);
    b->n += (size_t)k;
}

/* One shell word: quoted when it holds anything but plain characters. */
static void sb_word(sbuf *b, const char *w)
{
    int plain = *w != '\0';
    for (const char *p = w; *p; p++)
        if (!strchr("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_./,=:+-@%", *p)) plain = 0;
    if (plain) { sb_add(b, " %s", w); return; }
    sb_add(b, " '");
    for (const char *p = w; *p; p++) {
        if (*p == '\'') sb_add(b, "'\\''");
        else sb_add(b, "%c", *p);
    }
    sb_add(b, "'");
}

const char *um_viewer_shortest(char buf[UM_SHORTEST_LEN], double x)
{
    /* %.15g first: 15 digits survive any double -> text -> double trip
     * back, so most values people type come out as typed; more digits
     * only where strtod would not give x back. */
    for (int digits = 15; digits <= 17; digits++) {
        snprintf(buf, UM_SHORTEST_LEN, "%.*g", digits, x);
        if (digits == 17 || strtod(buf, NULL) == x) break;
    }
    return buf;
}

static void sb_num(sbuf *b, const char *opt, double x)
{
    char t[UM_SHORTEST_LEN];
    sb_add(b, " %s %s", opt, um_viewer_shortest(t, x));
}
static void sb_vec(sbuf *b, const char *opt, const double *x, int n)
{
    char t[UM_SHORTEST_LEN];
    sb_add(b, " %s %s", opt, um_viewer_shortest(t, x[0]));
    for (int i = 1; i < n; i++) sb_add(b, ",%s", um_viewer_shortest(t, x[i]));
}

/* umbra render with every option that makes this view's full frame. */
char *um_viewer_render_command(const um_viewer_args *va, const umbra_render_options *o, const char *tfarg,
                               const char *out)
{
    const umbra_load_options *lo = &va->load;
    sbuf b = {0};
    sb_add(&b, "umbra render");
    sb_word(&b, va->input);
    if (lo->raw) {
        char raw[256];
        snprintf(raw, sizeof raw, "%lld,%lld,%lld,%s,%s", (long long)lo->raw_dims[0], (long long)lo->raw_dims[1],
                 (long long)lo->raw_dims[2], umbra_type_name(lo->raw_type), lo->raw_big_endian ? "big" : "little");
        sb_add(&b, " --raw %s", raw);
    }
    if (lo->have_spacing) sb_vec(&b, "--spacing", lo->spacing, 3);
    if (lo->have_origin) sb_vec(&b, "--origin", lo->origin, 3);
    if (lo->array) { sb_add(&b, " --array"); sb_word(&b, lo->array); }
    if (va->nchannels && o->nchannels) {   /* the channels choose the components; the first takes the viewer's TF */
        for (int k = 0; k < va->nchannels; k++) {
            char spec[1200];
            snprintf(spec, sizeof spec, "%d:%s", va->channel_component[k], k ? va->channel_tf[k] : tfarg);
            sb_add(&b, " --channel");
            sb_word(&b, spec);
        }
    } else {
        if (va->rgba && o->color[0]) sb_add(&b, " --rgba");
        else if (lo->have_component && lo->component < 0) sb_add(&b, " --component magnitude");
        else if (lo->have_component) sb_add(&b, " --component %d", lo->component);
        if (o->labels_only || tfarg[0]) {      /* "": --rgba's alpha TF, which is umbra render's without --tf */
            sb_add(&b, " --tf");
            sb_word(&b, o->labels_only ? "labels" : tfarg);
        }
    }
    if (o->labels && !o->labels_only && va->labels_path) { sb_add(&b, " --labels"); sb_word(&b, va->labels_path); }
    if (o->labels && va->label_table_path) { sb_add(&b, " --label-table"); sb_word(&b, va->label_table_path); }
    if (o->labels && o->label_opacity != 1) sb_num(&b, "--label-opacity", o->label_opacity);
    if (o->tf2d && va->tf2d_path) { sb_add(&b, " --tf2d"); sb_word(&b, va->tf2d_path); }
    sb_add(&b, " --size %dx%d --shadows %s --shading %s", o->width, o->height, umbra_shadows_name(o->shadows),
           umbra_shading_name(o->shading));
    sb_num(&b, "--ambient", o->ambient);
    sb_num(&b, "--diffuse", o->diffuse);
    sb_num(&b, "--specular", o->specular);
    sb_num(&b, "--shininess", o->shininess);
    if (o->two_sided) sb_add(&b, " --two-sided");
    if (o->gradient_scale > 0) sb_num(&b, "--gradient-scale", o->gradient_scale);
    sb_num(&b, "--step", o->step);
    if (o->opacity_unit > 0) sb_num(&b, "--opacity-unit", o->opacity_unit);
    sb_num(&b, "--ert", o->ert_threshold);
    if (va->debug.no_empty_skip) sb_add(&b, " --no-empty-skip");
    if (va->debug.simd != UMBRA_SIMD_AUTO) sb_add(&b, " --simd %s", umbra_simd_level_name(va->debug.simd));
    double ae[2] = {o->azimuth, o->elevation};
    if (o->named_view != UMBRA_VIEW_NONE) sb_add(&b, " --view %s", umbra_view_name(o->named_view));
    else sb_vec(&b, "--view", ae, 2);
    if (o->index_space) sb_add(&b, " --space index");
    if (!o->jitter) sb_add(&b, " --jitter off");
    if (o->mode != UMBRA_MODE_COMPOSITE) sb_add(&b, " --mode %s", umbra_mode_name(o->mode));
    if (o->mode == UMBRA_MODE_ISO) {
        sb_vec(&b, "--iso", o->iso, o->niso);
        sb_vec(&b, "--iso-opacity", o->iso_opacity, o->niso);
    }
    if (o->classify != UMBRA_CLASSIFY_POST) sb_add(&b, " --classify %s", umbra_classify_name(o->classify));
    if (o->parallel_scale > 0) sb_num(&b, "--parallel-scale", o->parallel_scale);
    sb_num(&b, "--zoom", o->zoom);
    if (o->pan[0] != 0 || o->pan[1] != 0) sb_vec(&b, "--pan", o->pan, 2);
    if (o->perspective_fov > 0) sb_num(&b, "--perspective", o->perspective_fov);
    if (o->have_light_dir) {
        sb_vec(&b, "--light-dir", o->light_dir, 3);
    } else {
        sb_num(&b, "--light-elevation", o->light_elevation);
        sb_num(&b, "--light-azimuth", o->light_azimuth);
    }
    sb_num(&b, "--light-intensity", o->light_intensity);
    sb_vec(&b, "--light-color", o->light_color, 3);
    if (o->density_scale > 0) sb_num(&b, "--density-scale", o->density_scale);
    sb_num(&b, "--phase-g", o->phase_g);
    if (o->light_buffer > 0) sb_add(&b, " --light-buffer %d", o->light_buffer);
    sb_num(&b, "--light-blur", o->light_blur);
    if (o->chromatic) sb_add(&b, " --chromatic");
    sb_num(&b, "--light-grid-scale", o->light_grid_scale);
    if (o->shadow_step > 0) sb_num(&b, "--shadow-step", o->shadow_step);
    sb_vec(&b, "--background", va->background, 3);
    for (int i = 0; i < o->nclip; i++) sb_vec(&b, "--clip", o->clip[i], 4);
    if (o->have_crop) sb_vec(&b, o->crop_index ? "--crop-index" : "--crop", o->crop, 6);
    if ((o->nclip || o->have_crop) && !o->clip_shadows) sb_add(&b, " --clip-shadows keep");
    if (o->orientation_marker) sb_add(&b, " --orientation-marker");
    if (o->scalar_bar) sb_add(&b, " --scalar-bar");
    if (va->alpha) sb_add(&b, " --alpha");
    sb_add(&b, " -o");
    sb_word(&b, out);
    if (b.oom) { free(b.s); return NULL; }
    return b.s;
}

/* ParaView colour-map JSON of a TF (exact: %.17g). */
int um_viewer_write_tf_json(const umbra_tf *tf, const char *path)
{
    FILE *f = fopen(path, "wx");
    if (!f) return -1;
    fprintf(f, "[{\"Name\": \"%s\", \"ColorSpace\": \"RGB\",\n \"RGBPoints\": [", "umbra-view");
    for (int i = 0; i < tf->ncolor; i++)
        fprintf(f, "%s%.17g, %.17g, %.17g, %.17g", i ? ",\n   " : "", tf->color[i].x, tf->color[i].r,
                tf->color[i].g, tf->color[i].b);
    fprintf(f, "],\n \"Points\": [");
    for (int i = 0; i < tf->nopacity; i++)
        fprintf(f, "%s%.17g, %.17g, %.17g, %.17g", i ? ",\n   " : "", tf->opacity[i].x, tf->opacity[i].a,
                tf->opacity[i].midpoint, tf->opacity[i].sharpness);
    fprintf(f, "]}]\n");
    return fclose(f) == 0 ? 0 : -1;
}
