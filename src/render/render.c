/* render.c -- umbra_render: checks the options, sets up the shared frame
 * (camera, light, sampler, classification, shader) and hands it to the
 * renderer of the chosen shadow method. */
#include "base/mem.h"
#include "base/sys.h"
#include "base/pool.h"
#include "render/core/camera.h"
#include "render/core/sampler.h"
#include "render/core/classify.h"
#include "render/core/tf2d_table.h"
#include "render/core/shade.h"
#include "render/frame/frame.h"
#include "render/frame/light_grid.h"
#include "render/skip/macrocell.h"
#include "render/skip/label_cells.h"
#include "render/core/label_field.h"
#include "render/ray/ray.h"
#include "render/ray/iso.h"
#include "render/slice/slice.h"
#include "render/kernels.h"
#include "render/lightvol/light_volume.h"
#include "render/marker.h"
#include "render/scalar_bar.h"
#include "render/brick.h"
#include "umbra.h"

#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

enum { MAX_IMAGE_SIDE = 32768, MAX_THREADS = 64 };

/* What the renderers' arithmetic holds. They work in float index space
 * (positions in voxels) and in world units along rays (t, extinctions per
 * world unit): with spacings and lengths between 1e-30 and 1e30 world
 * units every such float stays finite and normal (FLT_MAX is 3.4e38, the
 * smallest normal float 1.2e-38), the volume itself at most 1e35 long. Positions the rays start from stay
 * within MAX_VOXELS_AWAY voxels of the volume (float keeps a millionth of
 * that, far more than an image that far away needs), and a ray takes at
 * most MAX_RAY_SAMPLES samples (the slicer as many slices: a 4096^3
 * volume's diagonal at step 0.01 takes 7e5): past those the step counts,
 * cell and pixel indices and buffer sizes derived from them could
 * overflow their integer types, and nothing could render in any
 * reasonable time anyway. Spacings may differ by at most MAX_ANISOTROPY
 * between axes: the step is in units of the smallest, so a coarser axis
 * is sampled that many times per voxel (scans differ by tens at most). */
#define MIN_WORLD_LENGTH 1e-30
#define MAX_WORLD_LENGTH 1e30
#define MAX_WORLD_EXTENT 1e35
#define MAX_VOXELS_AWAY 1e12
#define MAX_RAY_SAMPLES 1e6
#define MAX_ANISOTROPY 1000.0

struct umbra_renderer {
    um_pool *pool;
    um_light_grid *grid;     /* cached between frames */
    um_macrocells *cells;    /* cached while the volume stays the same */
    um_label_cells *label_cells;  /* the label map's values per cell, cached likewise */
    um_macrocells *chan_cells[3]; /* the extra channels' min/max per cell, cached likewise */
    um_scratch scratch;      /* per-frame work arrays, reused */
    umbra_debug_options debug;  /* tests and benchmarks: vector width, skipping */
};

static const char *const shadow_names[] = {"none", "halfangle", "lightvolume", "raymarch"};
static const char *const shading_names[] = {"isotropic", "phong", "hybrid", "phase"};

const char *umbra_shadows_name(umbra_shadows s) { return (unsigned)s < 4 ? shadow_names[s] : "invalid"; }
const char *umbra_shading_name(umbra_shading s) { return (unsigned)s < 4 ? shading_names[s] : "invalid"; }

int umbra_shadows_parse(const char *name, umbra_shadows *s)
{
    for (int i = 0; i < 4; i++)
        if (!strcmp(name, shadow_names[i])) { *s = (umbra_shadows)i; return 0; }
    return -1;
}

int umbra_shading_parse(const char *name, umbra_shading *s)
{
    for (int i = 0; i < 4; i++)
        if (!strcmp(name, shading_names[i])) { *s = (umbra_shading)i; return 0; }
    return -1;
}

static const char *const view_names[] = {"none", "anterior", "posterior", "left", "right", "superior", "inferior"};
static const char *const classify_names[] = {"post", "preintegrated"};
static const char *const mode_names[] = {"composite", "mip", "minip", "average", "iso"};

const char *umbra_mode_name(umbra_mode m) { return (unsigned)m < 5 ? mode_names[m] : "invalid"; }

int umbra_mode_parse(const char *name, umbra_mode *m)
{
    for (int i = 0; i < 5; i++)
        if (!strcmp(name, mode_names[i])) { *m = (umbra_mode)i; return 0; }
    return -1;
}

const char *umbra_view_name(umbra_view v) { return (unsigned)v < 7 ? view_names[v] : "invalid"; }
const char *umbra_classify_name(umbra_classify c) { return (unsigned)c < 2 ? classify_names[c] : "invalid"; }

int umbra_view_parse(const char *name, umbra_view *v)
{
    for (int i = 0; i < 7; i++)
        if (!strcmp(name, view_names[i])) { *v = (umbra_view)i; return 0; }
    return -1;
}

int umbra_classify_parse(const char *name, umbra_classify *c)
{
    for (int i = 0; i < 2; i++)
        if (!strcmp(name, classify_names[i])) { *c = (umbra_classify)i; return 0; }
    return -1;
}

void umbra_render_options_default(umbra_render_options *o)
{
    memset(o, 0, sizeof *o);
    o->struct_size = sizeof *o;
    o->width = o->height = 512;
    o->up[2] = 1;
    o->zoom = 1;
    o->light_elevation = 45;
    o->light_color[0] = o->light_color[1] = o->light_color[2] = 1;
    o->light_intensity = 1;
    o->shading = UMBRA_SHADING_PHONG;
    o->ambient = 0.2;
    o->diffuse = 0.8;
    o->specular = 0.3;
    o->shininess = 32;
    o->shadows = UMBRA_SHADOWS_HALFANGLE;
    o->light_grid_scale = 1;
    o->step = 0.5;
    o->ert_threshold = 0.99;
    o->jitter = 1;
    o->clip_shadows = 1;
    for (int i = 0; i < 4; i++) o->iso_opacity[i] = 1;
    o->label_opacity = 1;
}

umbra_renderer *umbra_renderer_new(void)
{
    umbra_renderer *r = calloc(1, sizeof *r);
    if (!r) umbra_error_set("out of memory creating a renderer");
    return r;
}

void umbra_renderer_free(umbra_renderer *r)
{
    if (!r) return;
    um_pool_free(r->pool);
    um_light_grid_free(r->grid);
    um_macrocells_free(r->cells);
    um_label_cells_free(r->label_cells);
    for (int k = 0; k < 3; k++) um_macrocells_free(r->chan_cells[k]);
    um_scratch_free(&r->scratch);
    free(r);
}

int umbra_renderer_set_debug(umbra_renderer *r, const umbra_debug_options *debug)
{
    if (debug && (unsigned)debug->simd > UMBRA_SIMD_AVX512) return umbra_error_set("unknown vector code level");
    if (debug) r->debug = *debug;
    else memset(&r->debug, 0, sizeof r->debug);
    return 0;
}

/* Isosurfaces: the values and opacities (every shadow method shadows
 * surfaces: a shadow ray per hit, the light grid swept with the same
 * crossings, or the slicer's light buffer dimmed by them). */
static int check_iso(const umbra_render_options *o)
{
    if (o->niso < 0 || o->niso > 4) return umbra_error_set("--iso takes 1 to 4 values, not %d", o->niso);
    if (o->mode != UMBRA_MODE_ISO) return 0;
    if (o->niso == 0) return umbra_error_set("--mode iso needs the surfaces' values: --iso V[,V2...] (1 to 4)");
    for (int i = 0; i < o->niso; i++) {
        if (!isfinite(o->iso[i])) return umbra_error_set("the iso value %g is not a usable number", o->iso[i]);
        if (!(o->iso_opacity[i] >= 0 && o->iso_opacity[i] <= 1))
            return umbra_error_set("the iso opacity %g is outside [0,1]", o->iso_opacity[i]);
    }
    return 0;
}

/* A 2D TF classifies composite rendering's samples, one by one. */
static int check_tf2d(const umbra_render_options *o)
{
    if (o->mode != UMBRA_MODE_COMPOSITE)
        return umbra_error_set("--mode %s projects the values through the 1D TF; a 2D transfer function (--tf2d) "
                               "classifies composite rendering only", umbra_mode_name(o->mode));
    if (o->labels)
        return umbra_error_set("a 2D transfer function (--tf2d) is not combined with label maps: drop --tf2d or "
                               "--labels");
    if (o->classify == UMBRA_CLASSIFY_PREINTEGRATED)
        return umbra_error_set("a 2D transfer function (--tf2d) classifies each sample, not segments: use --classify "
                               "post");
    if (o->chromatic)
        return umbra_error_set("chromatic attenuation takes the 1D TF's colours, which a 2D transfer function "
                               "(--tf2d) replaces: drop --chromatic or --tf2d");
    if (o->nchannels > 0 || o->color[0])
        return umbra_error_set("a 2D transfer function (--tf2d) is not combined with channels or colour volumes: "
                               "drop --tf2d, or --channel and --rgba");
    return 0;
}

/* Channels: 1 to 4 independent media, composited in composite mode with
 * post classification and grey light only. */
static int check_channel_options(const umbra_render_options *o)
{
    if (o->nchannels == 0) return 0;
    if (o->nchannels < 0 || o->nchannels > 4)
        return umbra_error_set("there are 1 to 4 channels (--channel N:TF, up to 4 times), not %d", o->nchannels);
    if (o->mode != UMBRA_MODE_COMPOSITE)
        return umbra_error_set("--mode %s projects one value per ray; channels are composited in composite mode only "
                               "(drop --mode or --channel)", umbra_mode_name(o->mode));
    if (o->classify == UMBRA_CLASSIFY_PREINTEGRATED)
        return umbra_error_set("channels are classified sample by sample, not pre-integrated: use --classify post "
                               "with --channel");
    if (o->chromatic)
        return umbra_error_set("chromatic attenuation is not done with channels: drop --chromatic or --channel");
    if (o->labels_only) return umbra_error_set("labels_only hides the first channel's TF: drop it with channels");
    for (int k = 1; k < o->nchannels; k++)
        if (!o->channel[k] || !o->channel_tf[k])
            return umbra_error_set("channel %d has no %s", k, o->channel[k] ? "transfer function" : "volume");
    return 0;
}

static int check_options(const umbra_render_options *o, const umbra_image *img)
{
    if (o->struct_size != sizeof *o)
        return umbra_error_set("the render options have struct_size %zu but this library's are %zu bytes: set them up "
                               "with umbra_render_options_default, and build against the umbra.h of the library "
                               "the program runs with", o->struct_size, sizeof *o);
    if (o->width < 1 || o->height < 1 || o->width > MAX_IMAGE_SIDE || o->height > MAX_IMAGE_SIDE)
        return umbra_error_set("image size %dx%d is outside 1x1 .. %dx%d",
                               o->width, o->height, MAX_IMAGE_SIDE, MAX_IMAGE_SIDE);
    if (img->width != o->width || img->height != o->height)
        return umbra_error_set("the image is %dx%d but the options ask for %dx%d",
                               img->width, img->height, o->width, o->height);
    if (!(o->step > 0) || o->step > 1e6) return umbra_error_set("the step must be a positive number of voxels");
    if (!(o->step >= 1e-3)) return umbra_error_set("a step below 0.001 voxels would take forever");
    if (!(o->shadow_step == 0 || (o->shadow_step >= 1e-3 && o->shadow_step <= 1e6)))
        return umbra_error_set("the shadow step must be 0 (the view step) or 0.001 .. 1e6 voxels");
    if (o->shadow_step > 0 && o->shadows == UMBRA_SHADOWS_HALFANGLE)
        return umbra_error_set("a shadow step is for raymarch and lightvolume: half-angle slicing's light advances "
                               "a slice at a time with the view (set the step instead)");
    if (o->opacity_unit < 0 || !isfinite(o->opacity_unit)) return umbra_error_set("the opacity unit must be positive");
    if (o->opacity_unit > 0 && !(o->opacity_unit >= MIN_WORLD_LENGTH && o->opacity_unit <= MAX_WORLD_LENGTH))
        return umbra_error_set("the opacity unit %g is outside %g .. %g world units", o->opacity_unit,
                               MIN_WORLD_LENGTH, MAX_WORLD_LENGTH);
    if (!(o->ert_threshold > 0 && o->ert_threshold <= 1)) return umbra_error_set("the early-termination threshold must be in (0,1]");
    if (o->density_scale < 0 || !isfinite(o->density_scale)) return umbra_error_set("the density scale must be positive");
    if (o->density_scale > 1.0 / MIN_WORLD_LENGTH)
        return umbra_error_set("the density scale %g is above %g per world unit", o->density_scale, 1.0 / MIN_WORLD_LENGTH);
    if (!(o->phase_g > -1 && o->phase_g < 1)) return umbra_error_set("the Henyey-Greenstein g must be in (-1,1)");
    if (o->light_blur < 0 || o->light_blur > 1000) return umbra_error_set("the light blur radius must be between 0 and 1000 texels");
    if (o->light_buffer < 0 || o->light_buffer > MAX_IMAGE_SIDE) return umbra_error_set("the light buffer size must be at most %d", MAX_IMAGE_SIDE);
    if (!(o->light_grid_scale >= 0.01 && o->light_grid_scale <= 8))
        return umbra_error_set("the light grid scale must be between 0.01 and 8");
    if (o->threads < 0) return umbra_error_set("the thread count must be positive");
    if ((unsigned)o->shadows > UMBRA_SHADOWS_RAYMARCH) return umbra_error_set("unknown shadow method");
    if ((unsigned)o->shading > UMBRA_SHADING_PHASE) return umbra_error_set("unknown shading mode");
    if ((unsigned)o->named_view > UMBRA_VIEW_INFERIOR) return umbra_error_set("unknown named view");
    if ((unsigned)o->classify > UMBRA_CLASSIFY_PREINTEGRATED) return umbra_error_set("unknown classification");
    if ((unsigned)o->mode > UMBRA_MODE_ISO) return umbra_error_set("unknown projection mode");
    if (check_iso(o)) return -1;
    if (o->mode != UMBRA_MODE_COMPOSITE && o->mode != UMBRA_MODE_ISO && o->shadows != UMBRA_SHADOWS_NONE)
        return umbra_error_set("--mode %s draws no light, so it has no shadows: use --shadows none", umbra_mode_name(o->mode));
    if (!(o->label_opacity >= 0 && o->label_opacity <= 1)) return umbra_error_set("the label opacity must be in [0,1]");
    if (o->labels_only && !o->labels) return umbra_error_set("labels_only needs a label map (labels)");
    if (o->labels && o->mode != UMBRA_MODE_COMPOSITE)
        return umbra_error_set("--mode %s projects the intensity values; a label map is drawn in composite mode "
                               "only (--labels and --tf labels need --mode composite)", umbra_mode_name(o->mode));
    if (o->labels && o->classify == UMBRA_CLASSIFY_PREINTEGRATED)
        return umbra_error_set("label maps are classified voxel by voxel, not pre-integrated: use --classify post "
                               "with --labels or --tf labels");
    if (o->labels && o->chromatic)
        return umbra_error_set("chromatic attenuation is not done with label maps: drop --chromatic or --labels");
    if (o->tf2d && check_tf2d(o)) return -1;
    if (check_channel_options(o)) return -1;
    if (o->color[0] || o->color[1] || o->color[2]) {
        if (!o->color[0] || !o->color[1] || !o->color[2])
            return umbra_error_set("colour from the data takes three volumes (red, green, blue): color[0..2]");
        if (o->mode != UMBRA_MODE_COMPOSITE)
            return umbra_error_set("--mode %s maps one value through the TF; colour from the data (--rgba) is "
                                   "drawn in composite mode only", umbra_mode_name(o->mode));
        if (o->classify == UMBRA_CLASSIFY_PREINTEGRATED)
            return umbra_error_set("colour from the data (--rgba) is not pre-integrated: use --classify post");
        if (o->chromatic) return umbra_error_set("chromatic attenuation is not done with --rgba: drop --chromatic");
        if (o->nchannels) return umbra_error_set("--rgba and --channel both choose the components: give one");
    }
    return 0;
}

/* Another volume (what: "the label map", "channel 2") lies on the
 * volume's grid: the same dims and, within a small tolerance, the same
 * index-to-world placement. */
static int check_grid(const umbra_volume *vol, const umbra_volume *lab, const char *what)
{
    if (lab == vol) return 0;
    if (lab->dims[0] != vol->dims[0] || lab->dims[1] != vol->dims[1] || lab->dims[2] != vol->dims[2])
        return umbra_error_set("%s is %lld x %lld x %lld voxels but the volume %lld x %lld x %lld: "
                               "they must share one grid", what, (long long)lab->dims[0], (long long)lab->dims[1],
                               (long long)lab->dims[2], (long long)vol->dims[0], (long long)vol->dims[1],
                               (long long)vol->dims[2]);
    const double smin = fmin(vol->spacing[0], fmin(vol->spacing[1], vol->spacing[2]));
    for (int a = 0; a < 3; a++) {
        if (!(fabs(lab->spacing[a] - vol->spacing[a]) <= 1e-4 * vol->spacing[a]))
            return umbra_error_set("%s's voxel spacing along axis %d is %g but the volume's %g: they must "
                                   "share one grid", what, a, lab->spacing[a], vol->spacing[a]);
        if (!(fabs(lab->origin[a] - vol->origin[a]) <= 1e-2 * smin))
            return umbra_error_set("%s's origin is (%g, %g, %g) but the volume's (%g, %g, %g): they must "
                                   "share one grid", what, lab->origin[0], lab->origin[1], lab->origin[2],
                                   vol->origin[0], vol->origin[1], vol->origin[2]);
        for (int b = 0; b < 3; b++)
            if (!(fabs(lab->directions[a][b] - vol->directions[a][b]) <= 1e-4))
                return umbra_error_set("%s's axis directions differ from the volume's: they must share "
                                       "one grid", what);
    }
    return 0;
}

/* Channel 0 is the volume and TF umbra_render draws (or NULL for them);
 * the others lie on its grid. */
static int check_channels(const umbra_volume *vol, const umbra_tf *tf, const umbra_render_options *o)
{
    if (o->nchannels == 0) return 0;
    if ((o->channel[0] && o->channel[0] != vol) || (o->channel_tf[0] && o->channel_tf[0] != tf))
        return umbra_error_set("channel 0 is the volume and TF passed to umbra_render: set channel[0] and "
                               "channel_tf[0] to them or to NULL");
    for (int k = 1; k < o->nchannels; k++) {
        char what[32];
        snprintf(what, sizeof what, "channel %d", k);
        if (check_grid(vol, o->channel[k], what)) return -1;
    }
    return 0;
}

/* The volume's geometry, before anything is derived from it. */
static int check_volume(const umbra_volume *vol, const umbra_render_options *o)
{
    double smin = INFINITY, diag2 = 0;
    for (int a = 0; a < 3; a++) {
        const double sp = vol->spacing[a], ext = (double)(vol->dims[a] - 1) * sp;
        if (vol->dims[a] < 1) return umbra_error_set("the volume's size along axis %d is %lld", a, (long long)vol->dims[a]);
        if (!(sp >= MIN_WORLD_LENGTH && sp <= MAX_WORLD_LENGTH))
            return umbra_error_set("the voxel spacing %g along axis %d is outside what the renderer handles (%g .. %g)",
                                   sp, a, MIN_WORLD_LENGTH, MAX_WORLD_LENGTH);
        if (!(fabs(vol->origin[a]) <= 1e300)) return umbra_error_set("the volume's origin %g is not a usable number", vol->origin[a]);
        if (!(ext <= MAX_WORLD_EXTENT)) return umbra_error_set("the volume is %g world units long, above %g", ext, MAX_WORLD_EXTENT);
        smin = fmin(smin, sp);
        diag2 += ext * ext;
    }
    double smax = fmax(vol->spacing[0], fmax(vol->spacing[1], vol->spacing[2]));
    if (!(smax <= MAX_ANISOTROPY * smin))
        return umbra_error_set("the voxel spacings %g, %g, %g differ by a factor of %.3g, more than the %g the renderer "
                               "takes (the step is in units of the smallest spacing); give --spacing or resample",
                               vol->spacing[0], vol->spacing[1], vol->spacing[2], smax / smin, MAX_ANISOTROPY);
    /* The longest ray's samples: the box's diagonal over the step. */
    const double samples = sqrt(diag2) / (o->step * smin);
    if (!(samples <= MAX_RAY_SAMPLES))
        return umbra_error_set("the step is too small for this volume's spacing: a ray across it would take %.3g samples "
                               "(at most %g; the step is in units of the smallest spacing, %g)", samples, MAX_RAY_SAMPLES, smin);
    return 0;
}

/* The camera and light, once set up: rays start within MAX_VOXELS_AWAY
 * voxels of the volume, the light is a unit vector. */
static int check_view(const um_frame *fr, const umbra_volume *vol)
{
    const um_camera *cam = &fr->cam;
    double away = 0, len2 = 0;
    for (int a = 0; a < 3; a++) {
        const double centre = vol->origin[a] + 0.5 * (double)(vol->dims[a] - 1) * vol->spacing[a];
        away = fmax(away, fabs(cam->eye[a] - centre));
        len2 += fr->l[a] * fr->l[a];
    }
    if (!cam->perspective) away = fmax(away, fmax(cam->half_w, cam->half_h));
    away /= fr->min_spacing;
    if (!(away <= MAX_VOXELS_AWAY))
        return umbra_error_set("the camera is %.3g voxels from the volume (zoom, pan, field of view or parallel scale), "
                               "more than the renderer handles (%g)", away, MAX_VOXELS_AWAY);
    /* The image's half extents: a tangent (perspective) or world units. */
    const double unit = cam->perspective ? 1.0 : fr->min_spacing, lo = fmin(cam->half_w, cam->half_h) / unit;
    if (!(lo >= 1e-12 && fmax(cam->half_w, cam->half_h) / unit <= MAX_VOXELS_AWAY))
        return umbra_error_set("the camera's view is %s for the renderer", lo >= 1e-12 ? "too wide" : "too narrow");
    if (!(fabs(len2 - 1) < 1e-6)) return umbra_error_set("the light direction is not a usable direction");
    return 0;
}

/* The extra channels (options channel[1..]): each one's sampler and
 * table, its min/max cells (cached), and per macrocell the media that may
 * show (*media, made here without labels); a cell is empty only where
 * every medium is. The scalar code only. */
static int setup_channels(umbra_renderer *r, um_frame *fr, um_channel chan[3], uint8_t **media)
{
    const umbra_render_options *opt = fr->opt;
    const int64_t ncells = r->cells->n[0] * r->cells->n[1] * r->cells->n[2];
    if (!*media) {
        if (!(*media = malloc((size_t)ncells))) return umbra_error_set("out of memory for the channels' cells");
        for (int64_t c = 0; c < ncells; c++) (*media)[c] = r->cells->empty[c] ? 0 : UM_MEDIUM_TF;
    }
    for (int k = 1; k < opt->nchannels; k++) {
        um_channel *ch = &chan[k - 1];
        const umbra_volume *v = opt->channel[k];
        um_sampler_init(&ch->smp, v);
        if (um_lut_build(&ch->lut, opt->channel_tf[k], v, opt, fr->dt)) return -1;
        um_macrocells **mc = &r->chan_cells[k - 1];
        if (!um_macrocells_match(*mc, v)) {
            um_macrocells_free(*mc);
            if (!(*mc = um_macrocells_build(v, r->pool))) return -1;
        }
        um_macrocells_classify(*mc, &ch->lut, r->debug.no_empty_skip);
        for (int64_t c = 0; c < ncells; c++)
            if (!(*mc)->empty[c]) {
                (*media)[c] |= (uint8_t)(UM_MEDIUM_CHANNEL << (k - 1));
                r->cells->empty[c] = 0;
            }
    }
    fr->media = *media;
    fr->chan = chan;
    fr->nchan = opt->nchannels - 1;
    fr->simd = NULL;                         /* channels: the scalar code only */
    return 0;
}

/* The colour volumes' samplers and scale (uint8: /255, sRGB decoded). */
static um_color *setup_color(const umbra_render_options *opt)
{
    um_color *col = malloc(sizeof *col);
    if (!col) { umbra_error_set("out of memory for the colour volumes"); return NULL; }
    col->srgb = opt->color[0]->type == UMBRA_UINT8;
    col->scale = col->srgb ? 1.f / 255.f : 1.f;
    for (int k = 0; k < 3; k++) um_sampler_init(&col->smp[k], opt->color[k]);
    for (int i = 0; i <= UM_COLOR_TABLE; i++) {
        const double c = (double)i / UM_COLOR_TABLE;
        col->decode[i] = (float)(c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4));
    }
    return col;
}

int umbra_render(umbra_renderer *r, const umbra_volume *vol, const umbra_tf *tf,
                 const umbra_render_options *opt, umbra_image *img, umbra_stats *stats)
{
    double t_start = um_now_ms();
    um_frame fr;
    umbra_stats st;
    int rc = -1;
    memset(&fr, 0, sizeof fr);
    memset(&st, 0, sizeof st);
    atomic_init(&fr.cancelled, 0);
    if (check_options(opt, img)) return -1;
    /* A brick render: the whole volume's box (its header, no data) sets
     * the camera, the framing and the clipping; vol is sampled. */
    umbra_volume whole;
    const umbra_volume *box = vol;
    if (opt->have_brick) {
        if (um_brick_setup(&fr, opt, vol, &whole)) return -1;
        box = &whole;
    }
    if (check_volume(box, opt)) return -1;
    if (opt->labels && check_grid(vol, opt->labels, "the label map")) return -1;
    if (check_channels(vol, tf, opt)) return -1;
    static const char *const color_names[3] = {"the red volume", "the green volume", "the blue volume"};
    for (int k = 0; k < 3; k++)
        if (opt->color[k] && check_grid(vol, opt->color[k], color_names[k])) return -1;
    um_color *color = NULL;
    um_label_field labels;
    memset(&labels, 0, sizeof labels);
    um_channel chan[3];
    memset(chan, 0, sizeof chan);
    uint8_t *media = NULL;
    um_counters *counters = NULL;

    int threads = opt->threads > 0 ? opt->threads : umbra_cpu_count();
    if (threads > MAX_THREADS) threads = MAX_THREADS;
    if (!r->pool || um_pool_threads(r->pool) != threads) {
        um_pool_free(r->pool);
        if (!(r->pool = um_pool_new(threads))) return -1;
    }
    fr.pool = r->pool;
    fr.vol = vol;
    fr.tf = tf;
    fr.opt = opt;
    fr.min_spacing = fmin(vol->spacing[0], fmin(vol->spacing[1], vol->spacing[2]));
    fr.dt = opt->step * fr.min_spacing;
    fr.dt_light = (opt->shadow_step > 0 ? opt->shadow_step : opt->step) * fr.min_spacing;
    fr.ert = (float)opt->ert_threshold;
    if (um_camera_setup(&fr.cam, opt, box)) return -1;
    if ((fr.nplanes = um_clip_planes(&fr.cam, box, opt, fr.planes)) < 0) return -1;
    fr.light_cut = fr.nplanes > 0 && opt->clip_shadows;
    fr.space = opt->index_space ? UMBRA_SPACE_NONE : vol->space;
    um_light_direction(&fr.cam, opt, fr.l);
    if (check_view(&fr, box)) return -1;
    um_sampler_init(&fr.smp, vol);
    if (um_lut_build(&fr.lut, tf, vol, opt, fr.dt)) return -1;
    if (opt->tf2d && um_tf2d_table_build(&fr.lut, opt->tf2d, vol, opt)) { um_lut_free(&fr.lut); return -1; }
    um_shader_init(&fr.sh, opt, vol, fr.l);
    if (!um_macrocells_match(r->cells, vol)) {
        um_macrocells_free(r->cells);
        if (!(r->cells = um_macrocells_build(vol, r->pool))) { um_lut_free(&fr.lut); return -1; }
    }
    um_macrocells_classify(r->cells, &fr.lut, r->debug.no_empty_skip);
    fr.mc = r->cells;
    fr.scratch = &r->scratch;
    fr.simd = um_simd_for(vol, r->debug.simd);
    if (fr.lut.ngrad > 0) fr.simd = NULL;   /* gradient opacity: the scalar code only */
    if (fr.lut.tf2d) fr.simd = NULL;        /* a 2D TF: the scalar code only */
    if (opt->labels) {
        /* The label map: its values per cell (cached), its table for this
         * frame, and the cells its visible labels make non-empty. */
        if (!um_label_cells_match(r->label_cells, opt->labels)) {
            um_label_cells_free(r->label_cells);
            if (!(r->label_cells = um_label_cells_build(opt->labels, r->pool))) { um_lut_free(&fr.lut); return -1; }
        }
        const double d_ref = opt->opacity_unit > 0 ? opt->opacity_unit : fr.min_spacing;
        if (um_label_field_init(&labels, opt->labels, r->label_cells->maxval, opt->label_table, opt->label_opacity,
                                opt->density_scale, d_ref, (float)(2.0 * fr.min_spacing / fr.sh.gscale))) {
            um_lut_free(&fr.lut);
            return -1;
        }
        labels.only = opt->labels_only;
        /* Every vector kernel takes labels: the ray caster's and the
         * light sweep's (simd/labels.h), the slicer's rows and batches
         * (slice/slice_labels_simd.h). */
        if (!(labels.touch = um_label_cells_touch(r->label_cells, opt->labels, labels.tab, labels.nvals, r->pool))) {
            um_label_field_free(&labels);
            um_lut_free(&fr.lut);
            return -1;
        }
        const size_t ncells = (size_t)(r->cells->n[0] * r->cells->n[1] * r->cells->n[2]);
        if (!(media = malloc(ncells + 3))) {   /* 3 to spare: the vector kernels read 4 bytes a lane */
            um_label_field_free(&labels);
            um_lut_free(&fr.lut);
            return umbra_error_set("out of memory for the label cells");
        }
        /* Which medium each cell may show: medium.h samples only those
         * (without skipping: both, everywhere). */
        if (!r->debug.no_empty_skip)
            um_label_cells_mark(r->label_cells, labels.tab, labels.nvals, r->cells->empty, labels.only, media);
        else
            memset(media, labels.only ? UM_MEDIUM_LABELS : UM_MEDIUM_TF | UM_MEDIUM_LABELS, ncells);
        fr.media = media;
        fr.labels = &labels;
    }
    if (opt->nchannels > 1 && setup_channels(r, &fr, chan, &media)) goto done;
    if (opt->color[0]) {
        if (!(color = setup_color(opt))) goto done;
        fr.color = color;
        fr.simd = NULL;                     /* colour from the data: the scalar code only */
    }
    int nw = um_pool_threads(r->pool);
    counters = um_alloc_big((size_t)nw * sizeof *counters);
    if (!counters) { umbra_error_set("out of memory"); goto done; }
    memset(counters, 0, (size_t)nw * sizeof *counters);
    fr.count = counters;
    /* The slicer composites into the image; the ray caster writes every pixel. */
    if (opt->shadows == UMBRA_SHADOWS_HALFANGLE) memset(img->rgba, 0, (size_t)img->width * img->height * 4 * sizeof(float));
    double t_setup = um_now_ms();
    st.ms_setup = t_setup - t_start;

    if (opt->shadows == UMBRA_SHADOWS_LIGHTVOLUME) {
        uint64_t key = um_light_grid_key(&fr);
        /* A brick's grid is never reused: the bricks sweep together. */
        if (r->grid && r->grid->key == key && !fr.brick.on) {
            st.light_cached = 1;
        } else {
            um_light_grid_free(r->grid);
            r->grid = NULL;
            int64_t n = 0;
            if (!(r->grid = um_light_grid_build(&fr, &n))) goto done;
            st.light_samples += n;
        }
        fr.grid = r->grid;
        st.light_bytes = um_light_grid_bytes(r->grid);
    }
    double t_light = um_now_ms();
    st.ms_light = t_light - t_setup;

    if (opt->mode == UMBRA_MODE_ISO && opt->shadows == UMBRA_SHADOWS_HALFANGLE)
        rc = um_render_slice_iso(&fr, img, r->debug.no_empty_skip);
    else if (opt->mode == UMBRA_MODE_ISO) rc = um_render_iso(&fr, img, r->debug.no_empty_skip);
    else if (opt->mode != UMBRA_MODE_COMPOSITE) rc = um_render_projection(&fr, img, r->debug.no_empty_skip);
    else if (opt->shadows == UMBRA_SHADOWS_HALFANGLE) rc = um_render_slices(&fr, img, &st);
    else rc = um_render_rays(&fr, img);
    if (rc) goto done;
    /* The world's axes as the camera sees them; patient letters for LPS. */
    if (opt->orientation_marker)
        um_draw_orientation_marker(img, fr.cam.world_right, fr.cam.world_up, fr.cam.world_forward,
                                   fr.space == UMBRA_SPACE_LPS);
    /* The TF's colours over the data's range, labelled, at the right edge
     * (not when the TF is not drawn: labels_only). */
    if (opt->scalar_bar && !opt->labels_only) um_draw_scalar_bar(img, fr.tf, vol->min, vol->max);

    st.ms_render = um_now_ms() - t_light;
    st.threads = nw;
    st.simd = fr.simd ? fr.simd->name : "scalar";
    for (int i = 0; i < nw; i++) {
        st.rays += fr.count[i].rays;
        st.samples += fr.count[i].samples;
        st.light_samples += fr.count[i].light_samples;
    }
    st.ms_total = um_now_ms() - t_start;
    if (stats) *stats = st;
done:
    free(counters);
    um_lut_free(&fr.lut);
    um_label_field_free(&labels);
    for (int k = 0; k < 3; k++) um_lut_free(&chan[k].lut);
    free(media);
    free(color);
    return rc;
}
