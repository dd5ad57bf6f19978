/* slicer.h -- the half-angle slicer's own state, shared by its three
 * files: render_slice.c (set-up and the slice loop), slice_rays.c (which
 * rays visit which slices) and slice_rows.c (each slice's rows). */
#ifndef UMBRA_SLICER_H
#define UMBRA_SLICER_H

#include "base/vec3.h"
#include "base/mem.h"
#include "base/pool.h"
#include "render/core/camera.h"
#include "render/core/sampler.h"
#include "render/core/classify.h"
#include "render/core/shade.h"
#include "render/frame/frame.h"
#include "render/frame/medium.h"
#include "render/skip/macrocell.h"
#include "render/skip/range_map.h"
#include "render/slice/slice.h"
#include "render/simd/table.h"
#include "umbra.h"

#include <math.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { ROWS_PER_TASK = 4, SLICE_RUNS = 6 };

/* The slicer's work arrays, in the renderer's scratch slots (kept between
 * frames). Event lists take six slots each, from EYE_ACT and LIGHT_ACT. */
enum { S_EYE, S_EYE_HOT, S_EYE_UV, S_EYE_REC, S_LIGHT, S_LIGHT_REC, S_L, S_TMP, S_CLIPPED, S_STAGE, S_EYE_SHIFT, S_ENTRY, S_EYE_ACT,
       S_LIGHT_ACT = S_EYE_ACT + 6, S_END = S_LIGHT_ACT + 6 };
_Static_assert((int)S_END <= (int)UM_SCRATCH_SLOTS, "the renderer has too few scratch slots");

/* The default light buffer's finest resolution (see light_buffer_setup). */
#define LIGHT_TEXELS_PER_VOXEL 1.5

/* One ray, eye or light, with everything the slice loop needs as linear
 * functions of its parameter t (world units): computed once per frame,
 * and kept only for the rays that may visit a slice (records).
 * The slice loop reads each active eye ray once per slice, so what it
 * needs on every slice is kept apart (slice_hot, 36 bytes): for the slices
 * whose whole segment lies inside the box the sample position is p0 + k dp.
 * Light rays need no such record: they are parallel, and their samples on
 * a slice lie evenly along each row of the light buffer. The rest
 * (slice_ray) is read only at the box's faces, where the segment is
 * clipped. The rays' runs over non-empty cells go straight into the event
 * lists. */
typedef struct {
    float p0[3], dp[3];       /* index-space sample position on slice k: p0 + k dp */
    float seg;                /* length of one slice's segment on this ray */
    int32_t kin, kout;        /* slices whose segment lies wholly inside the box */
} slice_hot;

typedef struct {
    float base[3], step[3];   /* index-space position: base + step * t */
    float t0, t1;             /* where it is inside the volume's box */
    float tk0, dtk;           /* slice k's plane is crossed at t = tk0 + k dtk */
    float ub, us, vb, vs;     /* eye rays: light-buffer texel coords at t */
    int32_t cap;              /* eye rays: the clipping plane whose cut face the ray enters by, its
                               * samples within a segment of t0 shaded with its normal; -1: none */
} slice_ray;

/* Pre-integrated classification (--classify preintegrated): per eye ray
 * (pixel) or light ray (texel), the value it sampled at its segment's end
 * towards the next slice, which is the next segment's end towards this
 * one (Engel, Kraus and Ertl 2001); k is that slice + 2, so that zeroed
 * memory (0) never matches a slice. */
typedef struct { float v; int32_t k; } slice_prev;

/* A ray's runs of slices over non-empty cells, in slice order. */
typedef struct { int n; int32_t kf[SLICE_RUNS], kl[SLICE_RUNS]; } slice_runs;

/* Eye rays: light-buffer texel coords on slice k (interior slices). */
typedef struct { float u0, du, v0, dv; } slice_uv;

/* Per row, what a slice has to visit. Each run of a ray over non-empty
 * cells is an event [kf, kl]; events enter the row's active list at their
 * first slice and leave after their last (or when their pixel is opaque),
 * so a slice costs what it samples, not the size of the image. */
typedef struct { int32_t x, kf, kl; } slice_event;

/* A row's events and its progress through them. 16 bytes, so that the
 * rows of one task (ROWS_PER_TASK = 4) fill one cache line and two workers
 * never write the same line. */
typedef struct { int32_t count, entered, nactive, pad; } row_state;

/* The event lists. A row's set-up task places its events (start[y], as
 * the tasks finish) and sorts them; only what is placed is touched. */
typedef struct {
    int64_t *start;           /* per row: its first event */
    atomic_llong used;        /* events placed so far */
    int32_t *first;           /* per row: the first and last slice its events visit (so */
    int32_t *last;            /* that slices skip the rows they miss), first > last: none */
    slice_event *ev;          /* each row's events sorted by kf */
    row_state *row;           /* per row: how many events it has, have entered, are active */
    int32_t *x, *kl;          /* per active event: its pixel or texel in the row, its last slice */
} active_rows;

typedef struct {
    um_frame *fr;
    umbra_image *img;
    double s[3];             /* slice normal */
    int front;               /* eye front to back */
    double d;                /* slice spacing along s (world) */
    double c_top;            /* s.x of the first slice */
    int32_t k;               /* current slice */
    int32_t nslices;
    slice_ray *eye;          /* records: eye_rec[pixel] (-1: none) */
    slice_hot *eye_hot;
    slice_uv *eye_uv;
    int32_t *eye_rec;
    /* Eye ray (x, y) takes the ray caster's samples, at its entry into the
     * box + (j + 1/2) seg: its sample on slice k lies eye_shift[pixel]
     * (ray parameter, |shift| <= seg/2) off the slice's plane, whose
     * layer [t_k - seg/2, t_k + seg/2) holds it. Then a flat face is cut
     * into the same segments on every ray, not at the slices' phase. */
    float *eye_shift;
    um_own_light own;               /* the own light's geometry (own.top: slice 0's) */
    double own_top0, own_dtop;      /* own.top of slice k: own_top0 + k own_dtop */
    atomic_llong eye_used, light_used;  /* records placed so far */
    slice_event *stage;             /* per worker stage_cap: a row's events before they are placed */
    size_t stage_cap;
    active_rows eye_act, light_act;
    /* light buffer */
    int lw, lh, channels;
    double lu[3], lv[3], lbase[3];  /* texel (i,j) centre: lbase + ts (i lu + j lv) */
    double ts;                      /* texel size (world) */
    float sl;                       /* s.l */
    float *tau, *tmp;               /* light per texel as optical depth (channels each), blur scratch */
    float *entry;                   /* per texel: where its light ray enters the box, as own.top
                                     * measures it (-1e30: never) */
    slice_ray *light;               /* records: light_rec[texel] (-1: none) */
    int32_t *light_rec;
    /* Light ray (i, j)'s sample on slice k, where its segment is whole:
     * light_p + i light_du + j light_dv + k light_dk (index space). */
    double light_p[3], light_du[3], light_dv[3], light_dk[3];
    float light_seg, light_half[3]; /* a light segment's length; |half of it| per axis */
    int light_vector;               /* the vector kernels take the light rows */
    /* Orthographic camera: eye ray (x, y)'s sample on slice k, where its
     * segment is whole, is eye_p + x eye_du + y eye_dv + k eye_dk, and
     * its light-buffer texel coordinates likewise (u, v in uv[2]). */
    int eye_affine;                 /* eye_row takes the image rows */
    double eye_p[3], eye_du[3], eye_dv[3], eye_dk[3], eye_ds[3];   /* (ds: per unit of shift) */
    double uv_p[2], uv_du[2], uv_dv[2], uv_dk[2], uv_ds[2];
    float eye_half[3];
    um_range_map *light_ranges, *eye_ranges;  /* while the rays are set up (parallel rays, vector DDA) */
    int32_t *clipped;               /* per worker, nclipped_max: light_row's and eye_row's clipped ones */
    int32_t nclipped_max;           /* max(lw, image width) + UM_MAX_LANES */
    /* Forward-scattering blur: variance gained per slice, accumulated until
     * worth a blur; rows [blur_j0, blur_j1) are blurred. */
    double blur_var_per_slice, blur_var;
    um_view view;                /* orthographic: the same for every ray */
    int batch;                      /* samples per batch: the vector kernels' lanes */
    int light_is_nominal;           /* light segments have the table's length */
    /* Pre-integration: eye segments are classified by their two ends
     * through the 2D table (eye_prev per pixel); with light_preint the
     * light buffer's segments too (light_prev per texel). NULL: post. */
    slice_prev *eye_prev, *light_prev;
    int light_preint;
    /* The 2D table's mean extinction per entry, -ln(1 - alpha) / d (the
     * light's segments and own paths; slice_preint_sigma). */
    float *pre_sigma;
    /* Post-classification (not with a 2D TF): the 1D table's extinction
     * integrated over its entries (um_own_sigma); NULL otherwise. */
    float *cum;
    float *cum_ch[4];     /* the same for the channels after the first (fr->chan) */
    float *kernel;
    int kradius, blur_j0, blur_j1;
    int64_t eye_task0, light_task0; /* the current slice's first task with rows to visit */
} slicer;

/* The mean extinction of a pre-integrated segment from value sf to sb
 * (either order: it is symmetric): sl->pre_sigma bilinear, as
 * um_preint_lookup reads its table. */
static inline float slice_preint_sigma(const slicer *sl, float sf, float sb)
{
    const um_preint *t = sl->fr->lut.pre;
    float fu, fv;
    const float *a = sl->pre_sigma + um_preint_cell(t, sf, sb, &fu, &fv), *b = a + t->n;
    return (a[0] * (1.f - fv) + a[1] * fv) * (1.f - fu) + (b[0] * (1.f - fv) + b[1] * fv) * fu;
}

/* fmin and fmax of numbers (never NaN here), without the library calls. */
#define MIN2(a, b) ((a) < (b) ? (a) : (b))
#define MAX2(a, b) ((a) > (b) ? (a) : (b))

/* A ray's runs of non-empty cells as the vector DDA found them, not yet
 * widened. */
typedef struct { const float *ta, *tb; int n; } raw_runs;

/* ---- render_slice.c ---- */
/* The light buffer's plane: texel (i, j)'s centre lbase + ts (i lu + j lv),
 * lw x lh texels; its size as the options and the image ask. */
typedef struct { double lu[3], lv[3], lbase[3], ts; int lw, lh; } um_light_plane;
void um_slice_light_plane(const um_frame *fr, int width, int height, um_light_plane *lp);

/* ---- slice_rays.c: which rays visit which slices ---- */
int um_slice_active_alloc(active_rows *ar, int h, int64_t capacity, um_scratch *sc, int slot);
/* Advance row y's event list to slice k; returns the row's active rays. */
int32_t um_slice_active_update(active_rows *ar, int y, int32_t k);
/* A slicer row's list and geometry on slice k: row y of active list ar,
 * whose sample of ray x lies at p + y dv + k dk + x du (whole segments);
 * with planes, it honours the clipping planes (um_slice_row.plane), and
 * with planes 2 also sends the samples within a segment of a plane to the
 * clipped list (capping). */
um_slice_row um_slice_row_at(const slicer *sl, active_rows *ar, int y, int32_t k, const double p[3],
                                   const double du[3], const double dv[3], const double dk[3], const float half[3],
                                   int planes, int worker);
/* Pool tasks: set up the rays of light-buffer row j / image row y. */
void um_slice_light_ray_row(void *ctx, int64_t j, int worker);
void um_slice_eye_ray_row(void *ctx, int64_t y, int worker);

/* ---- slice_rows.c: one slice's work ---- */
/* Pool tasks: the image rows and the light-buffer rows of the current slice. */
void um_slice_eye_rows(void *ctx, int64_t task, int worker);
void um_slice_light_rows(void *ctx, int64_t task, int worker);
/* The forward-scattering blur of the light buffer once it is owed (last:
 * the final slice). */
int um_slice_blur_light(slicer *sl, int last);

#endif
