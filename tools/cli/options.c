/* options.c -- the command line of umbra and umbra_viewer (options.h). */
#include "options.h"
#include "fail.h"
#include "numbers.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* --iso V[,V2...] and --iso-opacity A[,A2...]: 1 to 4 numbers (opacities
 * in [0,1], lo = 0; values any finite number, lo = -inf). */
static int parse_iso_list(const char *o, const char *v, double out[4], int *n, double lo)
{
    const char *q = v;
    int k = 0;
    for (;;) {
        char *end;
        if (k == 4) return um_cli_fail("%s takes at most 4 values ('%s')", o, v);
        const double x = strtod(q, &end);
        if (end == q || !isfinite(x) || (*end && *end != ','))
            return um_cli_fail("%s takes a list of 1 to 4 numbers, not '%s'", o, v);
        if (lo == 0.0 && !(x >= 0 && x <= 1)) return um_cli_fail("%s: opacities are in [0,1] (%g)", o, x);
        out[k++] = x;
        if (!*end) break;
        q = end + 1;
    }
    *n = k;
    return 0;
}

/* --channel N:TF: component N (0-based) drawn through TF (a preset or a
 * file, as --tf takes; not labels). */
static int parse_channel(um_cli *c, const char *v)
{
    if (c->nchannels == 4) return um_cli_fail("--channel: at most 4 channels");
    const char *colon = strchr(v, ':');
    if (!colon || colon == v || !colon[1])
        return um_cli_fail("--channel takes N:TF (a component and its transfer function), not '%s'", v);
    char num[32];
    const size_t n = (size_t)(colon - v);
    if (n >= sizeof num) return um_cli_fail("--channel: '%.*s' is not a component number", (int)n, v);
    memcpy(num, v, n);
    num[n] = '\0';
    int comp;
    if (um_cli_parse_int("--channel", num, 0, 1000000, &comp)) return 1;
    if (!strcmp(colon + 1, "labels"))
        return um_cli_fail("--channel %s: a channel is drawn through a TF; overlay a label map with --labels", v);
    c->channel_component[c->nchannels] = comp;
    c->channel_tf[c->nchannels++] = colon + 1;
    return 0;
}

/* Parse one option at argv[*i]; returns 0, 1 on error, or -1 if unknown. */
static int parse_option(um_cli *c, int argc, char **argv, int *i)
{
    const char *o = argv[*i];
#define NEXT() ((*i + 1 < argc) ? argv[++*i] : (um_cli_fail("%s needs a value", o), (char *)NULL))
    const char *v;
    umbra_render_options *r = &c->ro;
    if (!strcmp(o, "--raw")) { if (!(v = NEXT())) return 1; return um_cli_parse_raw(v, &c->load); }
    if (!strcmp(o, "--spacing")) {
        if (!(v = NEXT()) || um_cli_parse_list(o, v, c->load.spacing, 3)) return 1;
        for (int a = 0; a < 3; a++)
            if (!(c->load.spacing[a] > 0)) return um_cli_fail("--spacing values must be positive");
        c->load.have_spacing = 1;
        return 0;
    }
    if (!strcmp(o, "--origin")) { if (!(v = NEXT()) || um_cli_parse_list(o, v, c->load.origin, 3)) return 1; c->load.have_origin = 1; return 0; }
    if (!strcmp(o, "--array")) { if (!(c->load.array = NEXT())) return 1; return 0; }
    if (!strcmp(o, "--component")) {
        if (!(v = NEXT())) return 1;
        c->load.have_component = 1;
        if (!strcmp(v, "magnitude")) { c->load.component = UMBRA_COMPONENT_MAGNITUDE; return 0; }
        return um_cli_parse_int(o, v, 0, 1000000, &c->load.component);
    }
    if (!strcmp(o, "--quiet")) { c->quiet = c->load.quiet = 1; return 0; }
    if (!strcmp(o, "--json")) { c->json = 1; return 0; }
    if (!strcmp(o, "-o") || !strcmp(o, "--output")) { if (!(c->output = NEXT())) return 1; return 0; }
    if (!strcmp(o, "--tf")) { if (!(c->tf = NEXT())) return 1; return 0; }
    if (!strcmp(o, "--labels")) { if (!(c->labels = NEXT())) return 1; return 0; }
    if (!strcmp(o, "--label-table")) { if (!(c->label_table = NEXT())) return 1; return 0; }
    if (!strcmp(o, "--tf2d")) {
        /* Loaded here, so every program that parses the options (and
         * Python's render) gets it in c->ro; the last one given wins. */
        if (!(v = NEXT())) return 1;
        umbra_tf2d *t = umbra_tf2d_load(v);
        if (!t) return um_cli_fail("--tf2d: %s", umbra_error());
        umbra_tf2d_free((umbra_tf2d *)r->tf2d);
        r->tf2d = t;
        c->tf2d = v;
        return 0;
    }
    if (!strcmp(o, "--channel")) { if (!(v = NEXT())) return 1; return parse_channel(c, v); }
    if (!strcmp(o, "--shadows")) {
        if (!(v = NEXT())) return 1;
        if (umbra_shadows_parse(v, &r->shadows)) return um_cli_fail("--shadows must be none, halfangle, lightvolume or raymarch, not '%s'", v);
        c->have_shadows = 1;
        return 0;
    }
    if (!strcmp(o, "--mode")) {
        if (!(v = NEXT())) return 1;
        if (umbra_mode_parse(v, &r->mode)) return um_cli_fail("--mode must be composite, mip, minip, average or iso, not '%s'", v);
        return 0;
    }
    if (!strcmp(o, "--iso")) {
        if (!(v = NEXT())) return 1;
        return parse_iso_list(o, v, r->iso, &r->niso, -INFINITY);
    }
    if (!strcmp(o, "--iso-opacity")) {
        if (!(v = NEXT())) return 1;
        return parse_iso_list(o, v, r->iso_opacity, &c->niso_opacity, 0.0);
    }
    if (!strcmp(o, "--shading")) {
        if (!(v = NEXT())) return 1;
        if (umbra_shading_parse(v, &r->shading)) return um_cli_fail("--shading must be isotropic, phong, hybrid or phase, not '%s'", v);
        return 0;
    }
    struct { const char *name; double *dst; double lo, hi; } nums[] = {
        {"--ambient", &r->ambient, 0, 1e6}, {"--diffuse", &r->diffuse, 0, 1e6},
        {"--specular", &r->specular, 0, 1e6}, {"--shininess", &r->shininess, 0, 1e6},
        {"--gradient-scale", &r->gradient_scale, 0, 1e30}, {"--step", &r->step, 1e-3, 1e6},
        {"--shadow-step", &r->shadow_step, 1e-3, 1e6},
        {"--opacity-unit", &r->opacity_unit, 1e-30, 1e30}, {"--ert", &r->ert_threshold, 1e-6, 1},
        {"--parallel-scale", &r->parallel_scale, 1e-30, 1e30}, {"--zoom", &r->zoom, 1e-6, 1e6},
        {"--perspective", &r->perspective_fov, 1e-3, 179}, {"--light-elevation", &r->light_elevation, -360, 360},
        {"--light-azimuth", &r->light_azimuth, -360, 360}, {"--light-intensity", &r->light_intensity, 0, 1e6},
        {"--density-scale", &r->density_scale, 1e-30, 1e30}, {"--phase-g", &r->phase_g, -0.999, 0.999},
        {"--light-blur", &r->light_blur, 0, 1000}, {"--light-grid-scale", &r->light_grid_scale, 0.01, 8},
        {"--label-opacity", &r->label_opacity, 0, 1},
    };
    for (size_t k = 0; k < sizeof nums / sizeof nums[0]; k++) {
        if (strcmp(o, nums[k].name)) continue;
        if (!(v = NEXT()) || um_cli_parse_number(o, v, nums[k].dst)) return 1;
        if (*nums[k].dst < nums[k].lo || *nums[k].dst > nums[k].hi)
            return um_cli_fail("%s must be between %g and %g, not %s", o, nums[k].lo, nums[k].hi, v);
        return 0;
    }
    /* Directions: components whose squares and sums stay finite and
     * normal, so that normalizing one can neither overflow nor divide by
     * nothing. */
    struct { const char *name; double *dst; int *flag; int direction; double lo, hi; } vecs[] = {
        {"--view-dir", r->view_dir, &r->have_view_dir, 1, -1e100, 1e100},
        {"--up", r->up, &c->have_up, 1, -1e100, 1e100},
        {"--light-dir", r->light_dir, &r->have_light_dir, 1, -1e100, 1e100},
        /* Colours: each channel in [0, 1]; brightness is --light-intensity. */
        {"--light-color", r->light_color, NULL, 0, 0, 1},
        {"--background", c->background, NULL, 0, 0, 1},
    };
    for (size_t k = 0; k < sizeof vecs / sizeof vecs[0]; k++) {
        if (strcmp(o, vecs[k].name)) continue;
        double *d = vecs[k].dst;
        if (!(v = NEXT()) || um_cli_parse_list_in(o, v, d, 3, vecs[k].lo, vecs[k].hi)) return 1;
        if (vecs[k].flag) *vecs[k].flag = 1;
        if (vecs[k].direction && !(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > 1e-200))
            return um_cli_fail("%s must not be the zero vector (or one too short to have a direction)", o);
        return 0;
    }
    if (!strcmp(o, "--pan")) {
        if (!(v = NEXT()) || um_cli_parse_list_in(o, v, r->pan, 2, -1e6, 1e6)) return 1;
        return 0;
    }
    if (!strcmp(o, "--view")) {
        double ae[2];
        if (!(v = NEXT())) return 1;
        if ((v[0] >= 'a' && v[0] <= 'z') || (v[0] >= 'A' && v[0] <= 'Z')) {
            if (umbra_view_parse(v, &r->named_view) || r->named_view == UMBRA_VIEW_NONE)
                return um_cli_fail("--view takes AZ,EL or anterior, posterior, left, right, superior or inferior, not '%s'", v);
            r->azimuth = r->elevation = 0;     /* the last --view wins */
            return 0;
        }
        r->named_view = UMBRA_VIEW_NONE;
        if (um_cli_parse_list_in(o, v, ae, 2, -1e6, 1e6)) return 1;
        r->azimuth = ae[0];
        r->elevation = ae[1];
        return 0;
    }
    if (!strcmp(o, "--size")) {
        int w = 0, h = 0;
        if (!(v = NEXT()) || um_cli_parse_size(v, &w, &h)) return 1;
        r->width = w;
        r->height = h;
        return 0;
    }
    if (!strcmp(o, "--threads")) {     /* the render's, and the loader's statistics' */
        if (!(v = NEXT())) return 1;
        if (um_cli_parse_int(o, v, 1, 64, &r->threads)) return 1;
        c->load.threads = r->threads;
        return 0;
    }
    if (!strcmp(o, "--turntable")) { if (!(v = NEXT())) return 1; return um_cli_parse_int(o, v, 1, 100000, &c->turntable); }
    if (!strcmp(o, "--path")) { if (!(c->path = NEXT())) return 1; return 0; }
    if (!strcmp(o, "--fps")) {
        if (!(v = NEXT()) || um_cli_parse_number(o, v, &c->fps)) return 1;
        if (!(c->fps >= 0.1 && c->fps <= 1000)) return um_cli_fail("--fps must be between 0.1 and 1000, not %s", v);
        return 0;
    }
    if (!strcmp(o, "--light-buffer")) { if (!(v = NEXT())) return 1; return um_cli_parse_int(o, v, 2, 32768, &r->light_buffer); }
    if (!strcmp(o, "--two-sided")) { r->two_sided = 1; return 0; }
    if (!strcmp(o, "--no-empty-skip")) { c->debug.no_empty_skip = 1; return 0; }
    if (!strcmp(o, "--simd")) {
        if (!(v = NEXT())) return 1;
        if (umbra_simd_level_parse(v, &c->debug.simd)) return um_cli_fail("--simd must be auto, scalar, avx2 or avx512, not '%s'", v);
        return 0;
    }
    if (!strcmp(o, "--chromatic")) { r->chromatic = 1; return 0; }
    if (!strcmp(o, "--orientation-marker")) { r->orientation_marker = 1; return 0; }
    if (!strcmp(o, "--scalar-bar")) { r->scalar_bar = 1; return 0; }
    if (!strcmp(o, "--gradient-opacity")) {
        if (!(v = NEXT())) return 1;
        double x[2 * UM_CLI_GRADIENT_MAX];
        int n = 0;
        const char *q = v;
        for (;;) {
            char *end;
            if (n == 2 * UM_CLI_GRADIENT_MAX)
                return um_cli_fail("--gradient-opacity: at most %d points", UM_CLI_GRADIENT_MAX);
            x[n] = strtod(q, &end);
            if (end == q || !isfinite(x[n]) || (*end && *end != ','))
                return um_cli_fail("--gradient-opacity G0,A0,G1,A1,...: '%s' is not a list of numbers", v);
            n++;
            if (!*end) break;
            q = end + 1;
        }
        if (n % 2) return um_cli_fail("--gradient-opacity G0,A0,G1,A1,...: pairs of gradient magnitude and opacity, not %d numbers", n);
        for (int i = 0; i < n / 2; i++) {
            if (x[2 * i] < 0) return um_cli_fail("--gradient-opacity: gradient magnitudes are not negative (%g)", x[2 * i]);
            if (x[2 * i + 1] < 0 || x[2 * i + 1] > 1)
                return um_cli_fail("--gradient-opacity: opacities are in [0,1] (%g)", x[2 * i + 1]);
            if (i > 0 && x[2 * i] < x[2 * i - 2])
                return um_cli_fail("--gradient-opacity: gradient magnitudes must not decrease");
            c->gradient[i] = (umbra_tf_gradient_point){x[2 * i], x[2 * i + 1]};
        }
        c->ngradient = n / 2;
        return 0;
    }
    if (!strcmp(o, "--clip")) {
        if (r->nclip == 6) return um_cli_fail("--clip: at most 6 planes");
        double *pl = r->clip[r->nclip];
        if (!(v = NEXT()) || um_cli_parse_list_in(o, v, pl, 4, -1e30, 1e30)) return 1;
        if (!(pl[0] * pl[0] + pl[1] * pl[1] + pl[2] * pl[2] > 1e-200))
            return um_cli_fail("--clip NX,NY,NZ,D: the normal must not be the zero vector");
        r->nclip++;
        return 0;
    }
    if (!strcmp(o, "--crop") || !strcmp(o, "--crop-index")) {
        if (!(v = NEXT()) || um_cli_parse_list_in(o, v, r->crop, 6, -1e30, 1e30)) return 1;
        for (int a = 0; a < 3; a++)
            if (!(r->crop[2 * a] < r->crop[2 * a + 1]))
                return um_cli_fail("%s X0,X1,Y0,Y1,Z0,Z1: each low bound must be below its high bound", o);
        r->have_crop = 1;
        r->crop_index = !strcmp(o, "--crop-index");
        return 0;
    }
    if (!strcmp(o, "--clip-shadows")) {
        if (!(v = NEXT())) return 1;
        if (strcmp(v, "cut") && strcmp(v, "keep")) return um_cli_fail("--clip-shadows must be cut or keep, not '%s'", v);
        r->clip_shadows = !strcmp(v, "cut");
        return 0;
    }
    if (!strcmp(o, "--space")) {
        if (!(v = NEXT())) return 1;
        if (strcmp(v, "world") && strcmp(v, "index")) return um_cli_fail("--space must be world or index, not '%s'", v);
        r->index_space = !strcmp(v, "index");
        return 0;
    }
    if (!strcmp(o, "--jitter")) {
        if (!(v = NEXT())) return 1;
        if (strcmp(v, "on") && strcmp(v, "off")) return um_cli_fail("--jitter must be on or off, not '%s'", v);
        r->jitter = !strcmp(v, "on");
        return 0;
    }
    if (!strcmp(o, "--classify")) {
        if (!(v = NEXT())) return 1;
        if (umbra_classify_parse(v, &r->classify)) return um_cli_fail("--classify must be post or preintegrated, not '%s'", v);
        return 0;
    }
    if (!strcmp(o, "--alpha")) { c->alpha = 1; return 0; }
    if (!strcmp(o, "--rgba")) { c->rgba = 1; return 0; }
    if (!strcmp(o, "--stats")) { c->stats = 1; return 0; }
    return -1;
#undef NEXT
}

int um_cli_parse(um_cli *c, int argc, char **argv, int first)
{
    for (int i = first; i < argc; i++) {
        const char *a = argv[i];
        if (a[0] == '-' && a[1] != '\0' && !(a[1] >= '0' && a[1] <= '9') && a[1] != '.') {
            int rc = parse_option(c, argc, argv, &i);
            if (rc > 0) return 1;
            if (rc < 0) return um_cli_fail("unknown option '%s' (see umbra --help)", a);
        } else {
            if (c->positional_count == 4) return um_cli_fail("too many arguments ('%s')", a);
            c->positional[c->positional_count++] = a;
        }
    }
    /* --view AZ,EL (and the default view, 0,0) turns the camera whose up
     * is +z (DESIGN 6), so another up would be ignored: refuse it rather
     * than draw something else than asked. +z itself is accepted. */
    const double *u = c->ro.up;
    if (c->have_up && !c->ro.have_view_dir && !(u[0] == 0 && u[1] == 0 && u[2] > 0))
        return um_cli_fail("--up needs --view-dir: --view AZ,EL turns the camera about +z with +z up, "
                           "so give the direction as --view-dir X,Y,Z with --up");
    if (c->turntable && c->path) return um_cli_fail("--turntable and --path both move the camera: give one");
    /* A projection draws no light: without --shadows it takes none (and
     * umbra_render refuses one given). */
    if (c->ro.mode != UMBRA_MODE_COMPOSITE && c->ro.mode != UMBRA_MODE_ISO && !c->have_shadows)
        c->ro.shadows = UMBRA_SHADOWS_NONE;
    /* Isosurfaces: the values go with the mode, one opacity per value;
     * their shadows are a shadow ray per hit unless --shadows says else. */
    if (c->ro.niso && c->ro.mode != UMBRA_MODE_ISO) return um_cli_fail("--iso needs --mode iso");
    if (c->niso_opacity && !c->ro.niso) return um_cli_fail("--iso-opacity needs --mode iso with --iso");
    if (c->ro.mode == UMBRA_MODE_ISO) {
        if (!c->ro.niso) return um_cli_fail("--mode iso needs the surfaces' values: --iso V[,V2...] (1 to 4)");
        if (c->niso_opacity && c->niso_opacity != c->ro.niso)
            return um_cli_fail("--iso-opacity gives %d opacities for %d iso values: one per value", c->niso_opacity, c->ro.niso);
        if (!c->have_shadows) c->ro.shadows = UMBRA_SHADOWS_RAYMARCH;
    }
    if (c->rgba && c->nchannels) return um_cli_fail("--rgba and --channel both choose the components: give one");
    if (c->rgba && c->load.have_component)
        return um_cli_fail("--component with --rgba: the colours are components 0, 1, 2 (and the alpha 3)");
    if (c->rgba && (c->labels || (c->tf && !strcmp(c->tf, "labels"))))
        return um_cli_fail("--rgba draws colours, not a label map: drop --labels or --tf labels");
    /* Channels choose the components and their TFs: the input is read as
     * the first channel's component and drawn through its TF. */
    if (c->nchannels) {
        if (c->tf) return um_cli_fail("--tf with --channel: each channel has its own TF (--channel N:TF)");
        if (c->load.have_component)
            return um_cli_fail("--component with --channel: the channels choose the components (--channel N:TF)");
        c->load.have_component = 1;
        c->load.component = c->channel_component[0];
        c->tf = c->channel_tf[0];
    }
    return 0;
}

void um_cli_free(um_cli *c)
{
    umbra_tf2d_free((umbra_tf2d *)c->ro.tf2d);
    c->ro.tf2d = NULL;
}

void um_cli_init(um_cli *c)
{
    memset(c, 0, sizeof *c);
    umbra_load_options_default(&c->load);
    umbra_render_options_default(&c->ro);
    c->fps = 24;
}

