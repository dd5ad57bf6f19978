/* table.h -- the vector kernels' table: what each width provides. The
 * kernels themselves live beside the scalar code they mirror, one header
 * per renderer (ray/march_simd.h, slice/slice_simd.h, lightvol/sweep_simd.h,
 * skip/walk_simd.h). */
#ifndef UMBRA_RENDER_SIMD_TABLE_H
#define UMBRA_RENDER_SIMD_TABLE_H

#include "render/frame/frame.h"

enum { UM_MAX_LANES = 16 };        /* the widest kernels' lanes (AVX-512) */

struct um_ray;
struct um_batch;
struct um_eye_row;
struct um_light_row;
struct um_sweep;
struct um_sweep_row;
struct um_line;

/* The vector kernels at one width (each renderer's *_simd.h, compiled per
 * width in render/kernels_avx2.c and kernels_avx512.c). Each gives the scalar code's results
 * bit for bit. */
typedef struct um_simd {
    const char *name;                 /* "avx2", "avx512" */
    int lanes;                        /* 8, 16 */
    int (*reads)(umbra_type type);    /* 1 for the voxel types it samples */
    /* March samples k .. kend-1 of a ray, none of them its last, cut one,
     * `lanes` at a time, exactly as the scalar loop does: stops at the
     * first sample in an empty cell and returns its index (the caller
     * leaps), or kend, or -1 when the ray terminated early. */
    int64_t (*march)(const um_frame *fr, struct um_ray *ray, int64_t k, int64_t kend);
    /* Value, class and gradient of a batch's samples (at most `lanes`), as
     * the scalar sampler, um_lut_lookup and um_sampler_gradient give
     * them (colour, opacity and gradient only where the extinction is not
     * 0). */
    void (*batch_classify)(const um_frame *fr, struct um_batch *b);
    /* um_shade of an eye batch. */
    void (*batch_shade)(const um_frame *fr, const um_view *vw, struct um_batch *b);
    /* An image row of the slicer on one slice, as render_slice.c's eye_row
     * (whole segments have the table's opacity). */
    void (*eye_row)(const um_frame *fr, struct um_eye_row *er);
    /* A row of the slicer's light buffer on one slice, as render_slice.c's
     * light_row (the light at whole segments is multiplied by 1 - alpha). */
    void (*light_row)(const um_frame *fr, struct um_light_row *lr);
    /* macrocell.c's walk over the cells of n <= UM_BATCH rays of one
     * direction, lane j from (bx, by, bz)[j] over [t0, t1][j] (index
     * space), `lanes` at a time: each ray's runs of non-empty cells, not
     * yet widened (um_macrocell_runs_widen), in ta/tb[j * max_runs ..],
     * their count in nruns[j]. */
    void (*walk_runs)(const struct um_macrocells *mc, const float step[3], const float *bx, const float *by,
                      const float *bz, const float *t0, const float *t1, int n, int max_runs, float *ta, float *tb,
                      int *nruns);
    /* A row of the light grid's sweep (one channel), as light_volume.c's
     * sweep_row; returns the light samples taken. */
    int64_t (*sweep_row)(const struct um_sweep *sw, const struct um_sweep_row *r);
    /* The trilinear values at points m0 .. m0+n-1 of a projection's line
     * (n <= UM_LINE_CHUNK), as project_line.c's um_line_values_scalar. */
    void (*line_values)(const um_sampler *s, umbra_type type, const struct um_line *l, int64_t m0, int n,
                        float *out);
    /* The largest of best and sign times those values, as project_line.c's
     * um_line_extreme_scalar. */
    float (*line_extreme)(const um_sampler *s, umbra_type type, const struct um_line *l, int64_t m0, int n,
                          float sign, float best, int64_t *arg);
} um_simd;

#endif
