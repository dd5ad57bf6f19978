/* camera.h -- cameras and rays (DESIGN 6), the light direction, the volume's box. */
#ifndef UMBRA_RENDER_CAMERA_H
#define UMBRA_RENDER_CAMERA_H

#include "umbra.h"
#include "base/vec3.h"
#include <math.h>

typedef struct {
    int perspective;
    int width, height;
    double eye[3];          /* perspective: eye; ortho: centre of a plane behind the volume */
    double forward[3];      /* look direction (unit) */
    double right[3], up[3]; /* image axes (unit) */
    double half_h, half_w;  /* ortho: world half extents; persp: tan(fov/2) and *aspect */
    /* The renderers work in the volume's own frame, origin + index *
     * spacing, where eye, forward, right and up above are given. The world
     * (DESIGN 6) is that frame turned by the volume's directions D about
     * the origin: p_world = origin + D (p_own - origin). oriented: D is not
     * the identity (index_space 0 and a volume with directions); to_own is
     * D^T, which maps world directions into the own frame. */
    int oriented;
    double to_own[3][3];
    /* The camera's axes in world coordinates (for --orientation-marker:
     * world_right, world_up give where the patient's axes point on the
     * image); equal to forward, right, up when not oriented. */
    double world_forward[3], world_right[3], world_up[3];
} um_camera;

/* The default framing's margin: the volume's box, projected, spans
 * 1/UM_FRAME_MARGIN of the image on its tighter axis (NOTES, "Camera"). */
#define UM_FRAME_MARGIN 1.05

/* Build the camera of DESIGN 6 for this volume: its axes in the world
 * (view_dir and up, a named view, or azimuth and elevation), then taken
 * into the volume's own frame. */
int um_camera_setup(um_camera *cam, const umbra_render_options *opt,
                       const umbra_volume *vol);
/* Clipping (--clip, --crop): the kept region is the intersection of up to
 * UM_MAX_PLANES half-spaces m.q <= e in INDEX coordinates q (p_own =
 * origin + q spacing). A world plane n.x <= d becomes n' = D^T n (to_own),
 * m = n' * spacing (per axis), e = d - n.origin: p_world = origin + D
 * (p_own - origin) gives n.p_world = n.origin + n'.(p_own - origin). A
 * world crop box is six such planes (an oriented box in the own frame),
 * an index crop six axis planes. Returns the count (0: no clipping), -1
 * with the error set for unusable numbers. */
#define UM_MAX_PLANES 12
int um_clip_planes(const um_camera *cam, const umbra_volume *vol, const umbra_render_options *opt,
                   double planes[UM_MAX_PLANES][4]);

/* Cut the ray q(t) = base + t step (index space) to the kept region:
 * [*t0, *t1] shrinks to the planes' interval; *enter is the plane the ray
 * enters through (-1: the box's face or none). Returns 0 when nothing of
 * the ray is kept. */
static inline int um_clip_ray(const double (*planes)[4], int n, const double base[3], const double step[3],
                              double *t0, double *t1, int *enter)
{
    *enter = -1;
    for (int i = 0; i < n; i++) {
        const double *m = planes[i];
        const double den = m[0] * step[0] + m[1] * step[1] + m[2] * step[2];
        const double num = m[3] - (m[0] * base[0] + m[1] * base[1] + m[2] * base[2]);
        if (den == 0.0) {
            if (num < 0.0) return 0;
        } else if (den > 0.0) {
            const double t = num / den;
            if (t < *t1) *t1 = t;
        } else {
            const double t = num / den;
            if (t > *t0) { *t0 = t; *enter = i; }
        }
    }
    return *t0 < *t1;
}

/* Ray through image point (px,py) (pixel units, y down): world origin and
 * unit direction. Inline with um_box_clip: the ray caster calls both
 * for every pixel. */
/* um_clip_ray for the ray org + t dir of vol's own frame (t in world
 * units), the planes being in vol's index space (um_clip_planes): 1 with
 * [t0, t1] narrowed to the kept region, 0 when none of it is kept. */
static inline int um_clip_ray_own(const double (*planes)[4], int n, const umbra_volume *vol, const double org[3],
                                  const double dir[3], double *t0, double *t1, int *enter)
{
    double qb[3], qs[3];
    for (int a = 0; a < 3; a++) {
        qb[a] = (org[a] - vol->origin[a]) / vol->spacing[a];
        qs[a] = dir[a] / vol->spacing[a];
    }
    return um_clip_ray(planes, n, qb, qs, t0, t1, enter);
}

static inline void um_camera_ray(const um_camera *cam, double px, double py, double org[3], double dir[3])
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
 * the box's projection and a bisection with um_camera_ray and
 * um_box_clip, so the very pixels a test of each finds (test_render
 * compares them): the renderers count the rays that meet the box per row,
 * and clip only the pixels whose rays may meet a non-empty cell. */
void um_camera_row_hits(const um_camera *cam, const umbra_volume *vol, int y, int *xa, int *xb);
/* Light direction (unit, towards the light) for these options, in the
 * volume's own frame as the camera is (opt->light_dir is a world
 * direction). */
void um_light_direction(const um_camera *cam, const umbra_render_options *opt,
                           double l[3]);

/* Intersect a ray with the volume's box [origin, origin+(n-1)*spacing]:
 * returns 1 and the entry and exit parameters (t0 < t1, t0 >= tmin). */
static inline int um_box_clip(const umbra_volume *vol, const double org[3], const double dir[3],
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

#endif
