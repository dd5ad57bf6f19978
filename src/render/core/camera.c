/* camera.c -- cameras, rays and the light direction (DESIGN 6). */
#include "render/core/camera.h"
#include "base/vec3.h"
#include "data/volume.h"
#include "umbra.h"

#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static double rad(double deg) { return deg * UM_PI / 180.0; }

/* v3_normalize, also for vectors whose squared length overflows or
 * underflows (components like 1e300 or 1e-200): those are scaled by their
 * largest component first. Others are normalized exactly as before. */
static double normalize_any(double a[3])
{
    double m = fmax(fabs(a[0]), fmax(fabs(a[1]), fabs(a[2])));
    double b[3] = {a[0], a[1], a[2]}, len = v3_normalize(b);
    if (!(m > 0) || !isfinite(m)) return m > 0 ? INFINITY : 0;    /* zero, inf or NaN: not a direction */
    if (!(len > 0) || !isfinite(len))
        for (int i = 0; i < 3; i++) b[i] = a[i] / m;
    if (!(len > 0) || !isfinite(len)) v3_normalize(b);
    for (int i = 0; i < 3; i++) a[i] = b[i];
    return len > 0 && isfinite(len) ? len : m;
}

static void volume_bounds(const umbra_volume *vol, double centre[3], double *radius)
{
    double r2 = 0;
    for (int a = 0; a < 3; a++) {
        double ext = (double)(vol->dims[a] - 1) * vol->spacing[a];
        centre[a] = vol->origin[a] + 0.5 * ext;
        r2 += 0.25 * ext * ext;
    }
    *radius = sqrt(r2) > 0 ? sqrt(r2) : 1.0;
}

/* The named views' cameras in LPS (DESIGN 6): forward and up; right is
 * forward x up. */
static const double named_axes[7][2][3] = {
    [UMBRA_VIEW_ANTERIOR] = {{0, 1, 0}, {0, 0, 1}},
    [UMBRA_VIEW_POSTERIOR] = {{0, -1, 0}, {0, 0, 1}},
    [UMBRA_VIEW_LEFT] = {{-1, 0, 0}, {0, 0, 1}},
    [UMBRA_VIEW_RIGHT] = {{1, 0, 0}, {0, 0, 1}},
    [UMBRA_VIEW_SUPERIOR] = {{0, 0, -1}, {0, -1, 0}},
    [UMBRA_VIEW_INFERIOR] = {{0, 0, 1}, {0, -1, 0}},
};

/* The camera's axes in the world. */
static int world_axes(um_camera *cam, const umbra_render_options *opt, const umbra_volume *vol)
{
    double *f = cam->world_forward, *up = cam->world_up, *right = cam->world_right;
    if (opt->named_view != UMBRA_VIEW_NONE) {
        const char *name = umbra_view_name(opt->named_view);
        if (opt->have_view_dir)
            return umbra_error_set("the named view '%s' and a view direction both set the camera: give one", name);
        if (opt->azimuth != 0 || opt->elevation != 0)
            return umbra_error_set("the named view '%s' sets the camera itself: azimuth and elevation go with "
                                   "--view AZ,EL only", name);
        if (opt->index_space)
            return umbra_error_set("the named view '%s' is a side of the patient, which the index frame "
                                   "(--space index) does not know: use --view AZ,EL", name);
        if (vol->space == UMBRA_SPACE_NONE)
            return umbra_error_set("the volume has no anatomical space (its file names none), so it has no %s "
                                   "side: use --view AZ,EL", name);
        memcpy(f, named_axes[opt->named_view][0], sizeof(double[3]));
        memcpy(up, named_axes[opt->named_view][1], sizeof(double[3]));
        v3_cross(f, up, right);
    } else if (opt->have_view_dir) {
        double ff[3] = {opt->view_dir[0], opt->view_dir[1], opt->view_dir[2]};
        double uu[3] = {opt->up[0], opt->up[1], opt->up[2]};
        double lf = normalize_any(ff), lu = normalize_any(uu);
        if (!(lf > 0 && isfinite(lf))) return umbra_error_set("the view direction is not a usable (nonzero, finite) vector");
        if (!(lu > 0 && isfinite(lu))) return umbra_error_set("the up vector is not a usable (nonzero, finite) vector");
        v3_cross(ff, uu, right);
        if (v3_normalize(right) < 1e-9)
            return umbra_error_set("the up vector is parallel to the view direction");
        v3_cross(right, ff, up);
        memcpy(f, ff, sizeof ff);
    } else {
        /* From -y looking +y with +z up; tilt by elevation about the right
         * axis, then turn everything by azimuth about +z. */
        double el = rad(opt->elevation), az = rad(opt->azimuth);
        double f0[3] = {0, cos(el), -sin(el)}, u0[3] = {0, sin(el), cos(el)}, r0[3] = {1, 0, 0};
        double ca = cos(az), sa = sin(az);
        double *out[3] = {f, up, right};
        double *in[3] = {f0, u0, r0};
        for (int i = 0; i < 3; i++) {
            out[i][0] = ca * in[i][0] - sa * in[i][1];
            out[i][1] = sa * in[i][0] + ca * in[i][1];
            out[i][2] = in[i][2];
        }
    }
    return 0;
}

/* A world direction in the volume's own frame. */
static void to_own(const um_camera *cam, const double w[3], double o[3])
{
    if (!cam->oriented) {
        for (int a = 0; a < 3; a++) o[a] = w[a];
        return;
    }
    for (int a = 0; a < 3; a++)
        o[a] = cam->to_own[a][0] * w[0] + cam->to_own[a][1] * w[1] + cam->to_own[a][2] * w[2];
}

int um_camera_setup(um_camera *cam, const umbra_render_options *opt,
                       const umbra_volume *vol)
{
    double centre[3], radius;
    memset(cam, 0, sizeof *cam);
    cam->width = opt->width;
    cam->height = opt->height;
    volume_bounds(vol, centre, &radius);
    if (world_axes(cam, opt, vol)) return -1;
    /* Into the volume's own frame: forward, right and up are each taken
     * over (not rebuilt by cross products), so a directions matrix that
     * reflects gives a left-handed own-frame camera that draws the
     * world's image. */
    double d[3][3];
    cam->oriented = !opt->index_space && um_volume_frame(vol, d);
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 3; c++) cam->to_own[r][c] = cam->oriented ? d[c][r] : r == c;
    to_own(cam, cam->world_forward, cam->forward);
    to_own(cam, cam->world_right, cam->right);
    to_own(cam, cam->world_up, cam->up);

    double aspect = (double)opt->width / (double)opt->height;
    double zoom = opt->zoom > 0 ? opt->zoom : 1.0;
    /* The box's 8 corners relative to the centre, in the camera's frame:
     * u right, v up, w along the view. */
    double cu[8], cv[8], cw[8];
    for (int c = 0; c < 8; c++) {
        double p[3];
        for (int a = 0; a < 3; a++)
            p[a] = vol->origin[a] + ((c >> a) & 1) * (double)(vol->dims[a] - 1) * vol->spacing[a] - centre[a];
        cu[c] = v3_dot(p, cam->right);
        cv[c] = v3_dot(p, cam->up);
        cw[c] = v3_dot(p, cam->forward);
    }
    double dist = 0;
    if (opt->perspective_fov > 0) {
        if (opt->perspective_fov >= 180)
            return umbra_error_set("the perspective field of view must be below 180 degrees");
        double half = rad(opt->perspective_fov) / 2, th = tan(half), tw = th * aspect;
        /* The nearest eye from which every corner is inside the field of
         * view shrunk by the margin: |u| <= tw/M (dist + w), |v| likewise;
         * and at least a margin in front of the nearest corner. */
        for (int c = 0; c < 8; c++) {
            dist = fmax(dist, UM_FRAME_MARGIN * fabs(cu[c]) / tw - cw[c]);
            dist = fmax(dist, UM_FRAME_MARGIN * fabs(cv[c]) / th - cw[c]);
            dist = fmax(dist, -UM_FRAME_MARGIN * cw[c]);
        }
        if (!(dist > 0)) dist = radius / sin(half);      /* a box of one point */
        dist /= zoom;
        cam->perspective = 1;
        for (int a = 0; a < 3; a++) cam->eye[a] = centre[a] - cam->forward[a] * dist;
        cam->half_h = th;
    } else {
        /* The projected box's half extents, the wider one over the aspect,
         * times the margin. */
        double hu = 0, hv = 0;
        for (int c = 0; c < 8; c++) {
            hu = fmax(hu, fabs(cu[c]));
            hv = fmax(hv, fabs(cv[c]));
        }
        double fit = UM_FRAME_MARGIN * fmax(hv, hu / aspect);
        double scale = opt->parallel_scale > 0 ? opt->parallel_scale : fit > 0 ? fit : radius;
        for (int a = 0; a < 3; a++) cam->eye[a] = centre[a] - cam->forward[a] * 2 * radius;
        cam->half_h = scale / zoom;
    }
    cam->half_w = cam->half_h * aspect;
    /* Pan: move the eye in the image plane by pan * half the image height
     * (for perspective, measured at the volume centre's distance). */
    if (opt->pan[0] != 0 || opt->pan[1] != 0) {
        double unit = cam->perspective ? cam->half_h * dist : cam->half_h;
        for (int a = 0; a < 3; a++) cam->eye[a] += unit * (opt->pan[0] * cam->right[a] + opt->pan[1] * cam->up[a]);
    }
    return 0;
}

/* Whether pixel (x, y)'s ray meets the box, as the renderers decide it. */
static int pixel_hits(const um_camera *cam, const umbra_volume *vol, int x, int y)
{
    double org[3], dir[3], t0, t1;
    um_camera_ray(cam, x + 0.5, y + 0.5, org, dir);
    return um_box_clip(vol, org, dir, 0.0, &t0, &t1);
}

/* Along row y from pixel `hit` (whose ray meets the box) towards `miss`
 * (whose ray does not), the last pixel that hits, by bisection. */
static int last_hit(const um_camera *cam, const umbra_volume *vol, int y, int hit, int miss)
{
    while (abs(miss - hit) > 1) {
        const int mid = hit + (miss - hit) / 2;
        if (pixel_hits(cam, vol, mid, y)) hit = mid;
        else miss = mid;
    }
    return hit;
}

void um_camera_row_hits(const um_camera *cam, const umbra_volume *vol, int y, int *xa, int *xb)
{
    *xa = 1;
    *xb = 0;
    /* Where the row's line crosses the box's projection: between the
     * crossings of the segments between projected corners, widened by a
     * pixel each way (and the line by a hair), so that the pixels outside
     * miss the box by far more than rounding. */
    const double vrow = (1.0 - 2.0 * (y + 0.5) / cam->height) * cam->half_h;
    double pu[8], pv[8], vmin = INFINITY, vmax = -INFINITY;
    for (int c = 0; c < 8; c++) {
        double p[3];
        for (int a = 0; a < 3; a++)
            p[a] = vol->origin[a] + ((c >> a) & 1) * (double)(vol->dims[a] - 1) * vol->spacing[a] - cam->eye[a];
        pu[c] = v3_dot(p, cam->right);
        pv[c] = v3_dot(p, cam->up);
        vmin = fmin(vmin, pv[c]);
        vmax = fmax(vmax, pv[c]);
    }
    const double hair = 1e-9 * (vmax - vmin + cam->half_h);
    if (vrow < vmin - hair || vrow > vmax + hair) return;
    double umin = INFINITY, umax = -INFINITY;
    for (int i = 0; i < 8; i++)
        for (int j = i; j < 8; j++) {
            double lo = fmin(pv[i], pv[j]) - hair, hi = fmax(pv[i], pv[j]) + hair;
            if (vrow < lo || vrow > hi) continue;
            double dv = pv[j] - pv[i], f = fabs(dv) > 1e-300 ? (vrow - pv[i]) / dv : 0.5;
            f = f < 0 ? 0 : f > 1 ? 1 : f;
            double u = pu[i] + f * (pu[j] - pu[i]);
            umin = fmin(umin, u);
            umax = fmax(umax, u);
        }
    const double to_px = 0.5 * cam->width / cam->half_w;
    double fa = floor((umin + cam->half_w) * to_px - 0.5) - 1, fb = ceil((umax + cam->half_w) * to_px - 0.5) + 1;
    if (!(umin <= umax) || !(fa <= fb)) return;      /* (before the conversions: NaN where nothing crosses) */
    int pa = fa < 0 ? 0 : fa > cam->width - 1 ? cam->width - 1 : (int)fa;
    int pb = fb < 0 ? 0 : fb > cam->width - 1 ? cam->width - 1 : (int)fb;
    if (pa > pb) return;
    /* A pixel that hits: the middle, else (a crossing thinner than a pixel
     * or two) any of them. */
    int m = pa + (pb - pa) / 2;
    if (!pixel_hits(cam, vol, m, y))
        for (m = pa; m <= pb && !pixel_hits(cam, vol, m, y); m++) {}
    if (m > pb) return;
    /* The hits of a row are an interval (the box's projection is convex,
     * and rounding can move only its end pixels, each decided by the same
     * arithmetic): its ends by bisection. */
    *xa = pixel_hits(cam, vol, pa, y) ? pa : last_hit(cam, vol, y, m, pa);
    *xb = pixel_hits(cam, vol, pb, y) ? pb : last_hit(cam, vol, y, m, pb);
}

void um_light_direction(const um_camera *cam, const umbra_render_options *opt, double l[3])
{
    if (opt->have_light_dir) {
        double w[3] = {opt->light_dir[0], opt->light_dir[1], opt->light_dir[2]};
        to_own(cam, w, l);
        const double len = normalize_any(l);
        if (len > 0 && isfinite(len)) return;
    }
    /* Rotate the direction towards the viewer up by the elevation and to
     * the right by the azimuth. */
    double el = rad(opt->light_elevation), az = rad(opt->light_azimuth);
    for (int a = 0; a < 3; a++)
        l[a] = cos(el) * (-cos(az) * cam->forward[a] + sin(az) * cam->right[a]) + sin(el) * cam->up[a];
    v3_normalize(l);
}


int um_clip_planes(const um_camera *cam, const umbra_volume *vol, const umbra_render_options *opt,
                   double planes[UM_MAX_PLANES][4])
{
    int n = 0;
    if (opt->nclip < 0 || opt->nclip > 6) return umbra_error_set("at most 6 clipping planes (got %d)", opt->nclip);
    double world[12][4];
    int nw = 0;
    for (int i = 0; i < opt->nclip; i++) {
        const double *c = opt->clip[i];
        double len = sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
        if (!(len > 0) || !isfinite(len) || !isfinite(c[3]))
            return umbra_error_set("clipping plane %d (%g,%g,%g,%g) needs a nonzero normal and finite numbers", i + 1,
                                   c[0], c[1], c[2], c[3]);
        for (int a = 0; a < 4; a++) world[nw][a] = c[a] / len;
        nw++;
    }
    if (opt->have_crop) {
        for (int a = 0; a < 3; a++) {
            const double lo = opt->crop[2 * a], hi = opt->crop[2 * a + 1];
            if (!isfinite(lo) || !isfinite(hi) || !(lo <= hi))
                return umbra_error_set("the crop box's range %g .. %g along axis %d is not an interval", lo, hi, a);
            double (*dst)[4] = opt->crop_index ? planes : world;
            int *k = opt->crop_index ? &n : &nw;
            for (int s = 0; s < 2; s++) {
                double *q = dst[(*k)++];
                q[0] = q[1] = q[2] = 0.0;
                q[a] = s ? 1.0 : -1.0;
                q[3] = s ? hi : -lo;
            }
        }
    }
    for (int i = 0; i < nw; i++) {
        const double *w = world[i];
        double *q = planes[n++];
        double e = w[3];
        for (int a = 0; a < 3; a++) {
            double na = 0;
            for (int b = 0; b < 3; b++) na += cam->to_own[a][b] * w[b];
            q[a] = na * vol->spacing[a];
            e -= w[a] * vol->origin[a];
        }
        q[3] = e;
    }
    /* A plane on whose kept side the whole box lies removes nothing: it is
     * dropped, so a crop box around the whole volume costs nothing (no
     * per-sample tests, no scalar route). */
    int kept = 0;
    for (int i = 0; i < n; i++) {
        double reach = 0;
        for (int a = 0; a < 3; a++) reach += fmax(0.0, planes[i][a] * (double)(vol->dims[a] - 1));
        if (reach <= planes[i][3]) continue;
        if (kept != i) memcpy(planes[kept], planes[i], sizeof planes[0]);
        kept++;
    }
    return kept;
}
