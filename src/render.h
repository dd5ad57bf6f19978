/* render.h -- the sampling, classification, camera and shading core that
 * every renderer (ray caster, half-angle slicer, light volume) shares. */
#ifndef UMBRA_RENDER_H
#define UMBRA_RENDER_H

#include "internal.h"
#include <math.h>

/* ---- camera (camera.c) ---- */
typedef struct {
    int perspective;
    int width, height;
    double eye[3];          /* perspective: eye; ortho: centre of a plane behind the volume */
    double forward[3];      /* look direction (unit) */
    double right[3], up[3]; /* image axes (unit) */
    double half_h, half_w;  /* ortho: world half extents; persp: tan(fov/2) and *aspect */
} umbra_camera;

/* Build the camera of DESIGN 6 for this volume. */
int umbra_camera_setup(umbra_camera *cam, const umbra_render_options *opt,
                       const umbra_volume *vol);
/* Ray through image point (px,py) (pixel units, y down): world origin and
 * unit direction. Inline with umbra_box_clip: the ray caster calls both
 * for every pixel (B1 ~2% of its instructions in the calls). */
static inline void umbra_camera_ray(const umbra_camera *cam, double px, double py, double org[3], double dir[3])
{
    double u = (2.0 * px / cam->width - 1.0) * cam->half_w;
    double v = (1.0 - 2.0 * py / cam->height) * cam->half_h;
    if (cam->perspective) {
        for (int a = 0; a < 3; a++) {
            org[a] = cam->eye[a];
            dir[a] = cam->forward[a] + u * cam->right[a] + v * cam->up[a];
        }
        v3_normalize(dir);
    } else {
        for (int a = 0; a < 3; a++) {
            org[a] = cam->eye[a] + u * cam->right[a] + v * cam->up[a];
            dir[a] = cam->forward[a];
        }
    }
}
/* The pixels x of image row y whose rays meet the volume's box, for an
 * orthographic camera: an interval [*xa, *xb] (*xa > *xb: none), found from
 * the box's projection and a bisection with umbra_camera_ray and
 * umbra_box_clip, so the very pixels a test of each finds (test_render
 * compares them): the renderers count the rays that meet the box per row,
 * and clip only the pixels whose rays may meet a non-empty cell. */
void umbra_camera_row_hits(const umbra_camera *cam, const umbra_volume *vol, int y, int *xa, int *xb);
/* Light direction (unit, world, towards the light) for these options. */
void umbra_light_direction(const umbra_camera *cam, const umbra_render_options *opt,
                           double l[3]);

/* Intersect a ray with the volume's box [origin, origin+(n-1)*spacing]:
 * returns 1 and the entry and exit parameters (t0 < t1, t0 >= tmin). */
static inline int umbra_box_clip(const umbra_volume *vol, const double org[3], const double dir[3],
                                 double tmin, double *t0, double *t1)
{
    double lo = tmin, hi = INFINITY;
    for (int a = 0; a < 3; a++) {
        double b0 = vol->origin[a], b1 = vol->origin[a] + (double)(vol->dims[a] - 1) * vol->spacing[a];
        if (fabs(dir[a]) < 1e-300) {
            if (org[a] < b0 || org[a] > b1) return 0;
            continue;
        }
        double ta = (b0 - org[a]) / dir[a], tb = (b1 - org[a]) / dir[a];
        if (ta > tb) { double t = ta; ta = tb; tb = t; }
        if (ta > lo) lo = ta;
        if (tb < hi) hi = tb;
    }
    if (!(lo < hi)) return 0;
    *t0 = lo;
    *t1 = hi;
    return 1;
}

/* ---- sampling (sampler.c) ---- */
typedef struct umbra_sampler {
    const void *data;
    int64_t n[3];                 /* dims */
    int64_t stride[3];            /* 1, nx, nx*ny */
    float hi[3];                  /* n-1 per axis */
    int64_t imax[3];              /* last cell index per axis: max(n-2, 0) */
    int64_t d[3];                 /* offset to the next voxel per axis (0 if n = 1) */
    float inv_spacing[3];
    /* Trilinear value at index coords inside [0,n-1]^3 (not checked). */
    float (*sample)(const struct umbra_sampler *s, float x, float y, float z);
    /* Gradient where p +- 1 stays inside on every axis; returns 0 elsewhere. */
    int (*gradient_interior)(const struct umbra_sampler *s, float x, float y, float z, float g[3]);
} umbra_sampler;

void umbra_sampler_init(umbra_sampler *s, const umbra_volume *vol);
/* Gradient in data units per world unit (DESIGN 1), at index coords inside. */
void umbra_sampler_gradient(const umbra_sampler *s, float x, float y, float z, float g[3]);

static inline int umbra_sampler_inside(const umbra_sampler *s, float x, float y, float z)
{
    return x >= 0.f && y >= 0.f && z >= 0.f && x <= s->hi[0] && y <= s->hi[1] && z <= s->hi[2];
}

/* ---- classification (classify.c) ---- */
/* The transfer function baked into a table over data values, with the
 * opacity correction of DESIGN 2 applied for one nominal segment length. */
typedef struct {
    int n;
    float lo, scale;        /* entry = (s - lo) * scale, clamped to [0, n-1] */
    float *rgb;             /* n*3: colour (albedo in phase mode) */
    float *sigma;           /* n: extinction per world unit */
    float *alpha;           /* n: opacity of a segment of length d */
    float *chroma;          /* n*3 or NULL: per-channel extinction factors
                               (chromatic attenuation of the light) */
    float d;                /* nominal segment length, world units */
    int all_clear;          /* no value has any opacity */
} umbra_lut;

int umbra_lut_build(umbra_lut *lut, const umbra_tf *tf, const umbra_volume *vol,
                    const umbra_render_options *opt, double d);
void umbra_lut_free(umbra_lut *lut);
/* Change the nominal segment length (recomputes alpha from sigma). */
void umbra_lut_set_length(umbra_lut *lut, double d);

typedef struct { float rgb[3]; float alpha; float sigma; } umbra_class;

/* Per-channel extinction factors of the light at value s (1,1,1 unless
 * chromatic attenuation is on). */
static inline void umbra_lut_chroma(const umbra_lut *lut, float s, float k[3])
{
    if (!lut->chroma) { k[0] = k[1] = k[2] = 1.f; return; }
    float u = (s - lut->lo) * lut->scale;
    if (!(u > 0.f)) u = 0.f;
    if (u > (float)(lut->n - 1)) u = (float)(lut->n - 1);
    int i = (int)(u + 0.5f);
    k[0] = lut->chroma[3 * i]; k[1] = lut->chroma[3 * i + 1]; k[2] = lut->chroma[3 * i + 2];
}

/* Where value s falls in the table: entry i (0..n-2) and fraction f. */
static inline int umbra_lut_pos(const umbra_lut *lut, float s, float *f)
{
    float u = (s - lut->lo) * lut->scale;
    if (!(u > 0.f)) u = 0.f;                      /* also catches NaN */
    if (u > (float)(lut->n - 1)) u = (float)(lut->n - 1);
    int i = (int)u;
    if (i > lut->n - 2) i = lut->n - 2;
    *f = u - (float)i;
    return i;
}

static inline void umbra_lut_lookup(const umbra_lut *lut, float s, umbra_class *c)
{
    float f;
    int i = umbra_lut_pos(lut, s, &f);
    float g = 1.f - f;
    const float *a = lut->rgb + 3 * i;
    c->rgb[0] = a[0] * g + a[3] * f;
    c->rgb[1] = a[1] * g + a[4] * f;
    c->rgb[2] = a[2] * g + a[5] * f;
    c->alpha = lut->alpha[i] * g + lut->alpha[i + 1] * f;
    c->sigma = lut->sigma[i] * g + lut->sigma[i + 1] * f;
}

/* Only the extinction (the light passes need nothing else); the same
 * value umbra_lut_lookup gives. */
static inline float umbra_lut_sigma(const umbra_lut *lut, float s)
{
    float f;
    int i = umbra_lut_pos(lut, s, &f);
    return lut->sigma[i] * (1.f - f) + lut->sigma[i + 1] * f;
}

/* The opacity of a nominal segment, as umbra_lut_lookup gives it. */
static inline float umbra_lut_alpha(const umbra_lut *lut, float s)
{
    float f;
    int i = umbra_lut_pos(lut, s, &f);
    return lut->alpha[i] * (1.f - f) + lut->alpha[i + 1] * f;
}

/* Opacity of a segment of length len given extinction sigma. */
static inline float umbra_alpha_for(float sigma, float len)
{
    return 1.f - expf(-sigma * len);
}

/* ---- shading (shade.c) ---- */
typedef struct {
    umbra_shading mode;
    float ka, kd, ks, shininess;
    int int_shininess;      /* the shininess if a whole number (else 0) */
    int two_sided;
    float light[3];         /* light colour * intensity */
    float l[3];             /* towards the light */
    float gscale;           /* hybrid weight per unit gradient magnitude */
    float gmin;             /* |grad| below this: no normal, isotropic */
    float hg_g;             /* phase: Henyey-Greenstein g */
    int needs_gradient;
} umbra_shader;

void umbra_shader_init(umbra_shader *sh, const umbra_render_options *opt,
                       const umbra_volume *vol, const double l[3]);

/* What shading needs of the view direction, computed once per ray (once
 * per frame for orthographic cameras). */
typedef struct {
    float v[3];             /* towards the viewer (unit) */
    float h[3];             /* Blinn's half vector normalize(l + v) */
    float phase;            /* phase function value for this v */
} umbra_view;

void umbra_view_init(const umbra_shader *sh, const float v[3], umbra_view *vw);
/* Shaded colour of a sample: c the TF colour, grad its gradient (only read
 * when sh->needs_gradient), T the light transmittance per channel. */
void umbra_shade(const umbra_shader *sh, const umbra_view *vw, const float c[3],
                 const float grad[3], const float T[3], float out[3]);

/* ---- the renderers ---- */
/* A worker's counters, a cache line each: workers add to them after every
 * task, and counters sharing a line made the slicer's two threads no
 * faster than one on sparse volumes (the line bounced on every task). */
typedef struct {
    _Alignas(64) int64_t rays;
    int64_t samples, light_samples;
} umbra_counters;

/* Everything a renderer needs for one frame, set up once by umbra_render. */
typedef struct umbra_frame {
    const umbra_volume *vol;
    const umbra_render_options *opt;
    umbra_camera cam;
    umbra_sampler smp;
    umbra_lut lut;           /* for view-ray spacing dt */
    umbra_shader sh;
    double l[3];             /* light direction (world, unit) */
    double dt;               /* view-ray sample spacing (world) */
    double min_spacing;
    float ert;               /* stop when A >= ert */
    umbra_pool *pool;
    struct umbra_light_grid *grid;   /* lightvolume only */
    const struct umbra_macrocells *mc; /* empty-space skipping */
    umbra_scratch *scratch;  /* the renderer's work arrays, kept between frames */
    /* progress over all tasks of the current phase (render.c) */
    struct { const char *phase; int64_t total; int64_t done; } prog;
    umbra_counters *count;   /* per worker, summed into the stats */
    const struct umbra_simd *simd;   /* the vector kernels, NULL: the scalar code */
} umbra_frame;

/* Report progress of the current phase (only the calling thread, worker
 * 0, reports; others' finished tasks count through the shared counter). */
void umbra_progress(umbra_frame *fr, const char *phase, int64_t done, int64_t total, int worker);

/* One view ray of the ray caster while it is marched: segment k spans
 * [t0 + k dt, t0 + (k+1) dt] and its sample sits at p0 + k dp (index
 * space), except the last, cut segment's. C is composited so far and tr
 * the transmittance, 1 - A: a sample adds tr alpha rgb to C and scales tr
 * by 1 - alpha, a chain of one product per sample where A += (1 - A) alpha
 * had three (a tenth of a B1 frame). */
typedef struct {
    float base[3], step[3];  /* p(t) = base + t step, t in world units */
    float p0[3], dp[3];
    umbra_view vw;
    float C[3], tr;
    int64_t nsamples, nlight;
} umbra_ray;

/* Up to UMBRA_BATCH independent samples for the vector kernels, in plain
 * arrays so that code compiled without vector instructions fills and
 * reads them: the slicer gathers the samples of one slice into batches
 * of the kernels' width. */
enum { UMBRA_BATCH = 16 };
enum { UMBRA_MAX_LANES = 16 };        /* the widest kernels' lanes (AVX-512) */
typedef struct {
    int n;
    float p[3][UMBRA_BATCH];          /* index-space points inside the volume */
    float value[UMBRA_BATCH];         /* out: the trilinear value */
    float sigma[UMBRA_BATCH], alpha[UMBRA_BATCH];
    float rgb[3][UMBRA_BATCH];        /* out: the TF colour */
    float grad[3][UMBRA_BATCH];       /* out, when shading needs it */
    float T[3][UMBRA_BATCH];          /* in for shading: the light at each sample */
    float out[3][UMBRA_BATCH];        /* out: the shaded colour */
} umbra_batch;

struct umbra_sweep;
struct umbra_sweep_row;

/* One row of the slicer (of the image or of the light buffer) on one
 * slice: its active rays take their samples there. The rays are parallel,
 * so a ray's sample on a whole segment (one the box does not clip) lies at
 * base + x du (index space), x its pixel or texel in the row. The kernels
 * and render_slice.c's scalar loops do exactly the same arithmetic. */
typedef struct {
    int32_t *x, *kl;          /* active rays and their last slices, compacted in place */
    int32_t n;                /* in: active rays; out: those still active */
    int32_t k;                /* the slice */
    float base[3], du[3];
    float half[3];            /* |half a segment| per axis: the whole-segment test */
    float hi[3];              /* the box, index space: [0, hi] */
    int32_t *clipped;         /* out: active rays whose segment the box clips (the caller's; room for
                               * UMBRA_MAX_LANES more than the row has rays) */
    int32_t nclipped;
    int64_t samples;          /* out: samples taken (not counting the clipped) */
} umbra_slice_row;

/* An image row, orthographic camera: samples shaded with the light
 * buffer's light (one channel), read at texel coordinates
 * (u0 + x dudx, v0 + x dvdx), and composited. */
typedef struct {
    umbra_slice_row r;
    float *rgba;              /* the image row */
    float u0, dudx, v0, dvdx;
    const float *L;           /* the light buffer, lw x lh texels */
    int32_t lw, lh;
    int front;                /* composite front to back (else back to front) */
    const umbra_view *view;
} umbra_eye_row;

/* The slicer's light below this is treated as gone (0.1%: well under what
 * an 8-bit image shows, like early ray termination for the eye). */
#define UMBRA_LIGHT_GONE 1e-3f

/* A row of the light buffer (one channel): samples dim the light. */
typedef struct {
    umbra_slice_row r;
    float *L;                 /* the row's light */
    int fading;               /* texels whose light is gone leave the list */
} umbra_light_row;

/* The vector kernels at one width (simd_kernels.h, compiled per width in
 * simd_avx2.c and simd_avx512.c). Each gives the scalar code's results
 * bit for bit. */
typedef struct umbra_simd {
    const char *name;                 /* "avx2", "avx512" */
    int lanes;                        /* 8, 16 */
    int (*reads)(umbra_type type);    /* 1 for the voxel types it samples */
    /* March samples k .. kend-1 of a ray, none of them its last, cut one,
     * `lanes` at a time, exactly as the scalar loop does: stops at the
     * first sample in an empty cell and returns its index (the caller
     * leaps), or kend, or -1 when the ray terminated early. */
    int64_t (*march)(const umbra_frame *fr, umbra_ray *ray, int64_t k, int64_t kend);
    /* Value, class and gradient of a batch's samples (at most `lanes`), as
     * the scalar sampler, umbra_lut_lookup and umbra_sampler_gradient give
     * them (colour, opacity and gradient only where the extinction is not
     * 0). */
    void (*batch_classify)(const umbra_frame *fr, umbra_batch *b);
    /* umbra_shade of an eye batch. */
    void (*batch_shade)(const umbra_frame *fr, const umbra_view *vw, umbra_batch *b);
    /* An image row of the slicer on one slice, as render_slice.c's eye_row
     * (whole segments have the table's opacity). */
    void (*eye_row)(const umbra_frame *fr, umbra_eye_row *er);
    /* A row of the slicer's light buffer on one slice, as render_slice.c's
     * light_row (the light at whole segments is multiplied by 1 - alpha). */
    void (*light_row)(const umbra_frame *fr, umbra_light_row *lr);
    /* macrocell.c's walk over the cells of n <= UMBRA_BATCH rays of one
     * direction, lane j from (bx, by, bz)[j] over [t0, t1][j] (index
     * space), `lanes` at a time: each ray's runs of non-empty cells, not
     * yet widened (umbra_macrocell_runs_widen), in ta/tb[j * max_runs ..],
     * their count in nruns[j]. */
    void (*walk_runs)(const struct umbra_macrocells *mc, const float step[3], const float *bx, const float *by,
                      const float *bz, const float *t0, const float *t1, int n, int max_runs, float *ta, float *tb,
                      int *nruns);
    /* A row of the light grid's sweep (one channel), as light_volume.c's
     * sweep_row; returns the light samples taken. */
    int64_t (*sweep_row)(const struct umbra_sweep *sw, const struct umbra_sweep_row *r);
    /* The bench's roofline: the sum of the values (and gradients) of the
     * ns samples base + st (k + 1/2) dt of a ray. */
    float (*roof_ray)(const umbra_sampler *s, umbra_type type, const float base[3], const float st[3], float dt,
                      int64_t ns, int grad);
} umbra_simd;

/* Each width's kernels, NULL where the compiler cannot build them. */
const umbra_simd *umbra_simd_avx2(void);
const umbra_simd *umbra_simd_avx512(void);
/* The widest kernels this CPU runs, at most `level`, that read this
 * volume (simd.c); NULL for the scalar code. */
const umbra_simd *umbra_simd_for(const umbra_volume *vol, umbra_simd_level level);

/* Ray caster for none / raymarch / lightvolume (render_ray.c). */
int umbra_render_rays(umbra_frame *fr, umbra_image *img);
/* Half-angle slicing (render_slice.c). */
int umbra_render_slices(umbra_frame *fr, umbra_image *img, umbra_stats *st);

/* Transmittance from index point p towards the light to the volume
 * boundary, by marching a shadow ray (render_ray.c); light per channel. */
void umbra_shadow_ray(const umbra_frame *fr, const float p[3], float T[3], int64_t *nsamples);

#endif
