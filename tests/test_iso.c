/* test_iso.c -- --mode iso: the crossing search (render/ray/iso.h) finds
 * the trilinear field's root to 1e-3 voxel (an exact plane against its
 * analytic place; a sphere's distance field against a root found here in
 * double, and against the analytic sphere within the interpolation's
 * error), with and without the macrocells; a rendered sphere's shading
 * follows its normal; a sphere's shadow on a plane has the analytic
 * outline within a pixel (shadow ray) or about a voxel (light grid,
 * half-angle slicing, which is also held to raymarch's image by RMSE);
 * the composite render of a sharp step TF
 * converges to the isosurface; two nested spheres composite as computed
 * here under every shadow method, and a cut through them shows the
 * inner one, lit through the cut or not; bad options are
 * refused; threads agree. */
#include "check.h"
#include "base/pool.h"
#include "render/core/sampler.h"
#include "render/frame/iso_cross.h"
#include "render/skip/macrocell.h"
#include "umbra.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef double (*field_fn)(const double p[3], const void *user);

static umbra_volume *make(int n, field_fn f, const void *user)
{
    const int64_t dims[3] = {n, n, n};
    umbra_volume *v = umbra_volume_new(UMBRA_FLOAT32, dims);
    float *d = v->data;
    for (int k = 0; k < n; k++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) {
                const double p[3] = {i, j, k};
                d[i + (size_t)n * (j + (size_t)n * k)] = (float)f(p, user);
            }
    umbra_volume_modified(v);
    umbra_volume_stats(v);
    return v;
}

typedef struct { double c[3], r, z0; } shape;

static double dist(const double p[3], const double c[3])
{
    return sqrt((p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1]) + (p[2] - c[2]) * (p[2] - c[2]));
}
static double f_dist(const double p[3], const void *u) { return dist(p, ((const shape *)u)->c); }
static double f_plane(const double p[3], const void *u) { (void)u; return 0.3 * p[0] - 0.2 * p[1] + 0.5 * p[2]; }
/* A sphere floating over the half-space z < z0: the iso value 0 is both. */
static double f_ball_floor(const double p[3], const void *u)
{
    const shape *s = u;
    return fmin(dist(p, s->c) - s->r, p[2] - s->z0);
}

/* The trilinear field in double, written out here (not the renderer's). */
static double tri(const umbra_volume *v, const double p[3])
{
    const float *d = v->data;
    int64_t i0[3];
    double f[3];
    for (int a = 0; a < 3; a++) {
        double x = p[a] < 0 ? 0 : p[a] > v->dims[a] - 1 ? (double)(v->dims[a] - 1) : p[a];
        i0[a] = (int64_t)x;
        if (i0[a] > v->dims[a] - 2) i0[a] = v->dims[a] - 2;
        f[a] = x - (double)i0[a];
    }
    double s = 0;
    for (int c = 0; c < 8; c++) {
        double w = 1;
        int64_t idx = 0, mul = 1;
        for (int a = 0; a < 3; a++) {
            const int b = c >> a & 1;
            w *= b ? f[a] : 1 - f[a];
            idx += (i0[a] + b) * mul;
            mul *= v->dims[a];
        }
        s += w * d[idx];
    }
    return s;
}

/* The first root of tri - V along base + t step in [t0, t1]: fine steps
 * of 0.01 voxel, then bisection to 1e-12. */
static double root(const umbra_volume *v, const double base[3], const double step[3], double t0, double t1, double V)
{
    const double len = sqrt(step[0] * step[0] + step[1] * step[1] + step[2] * step[2]), h = 0.01 / len;
    double a = t0, p[3];
    for (int k = 0; k < 3; k++) p[k] = base[k] + step[k] * a;
    double ga = tri(v, p) - V;
    for (double b = t0 + h; a < t1; b += h) {
        if (b > t1) b = t1;
        for (int k = 0; k < 3; k++) p[k] = base[k] + step[k] * b;
        double gb = tri(v, p) - V;
        if ((ga >= 0) != (gb >= 0)) {
            double lo = a, hi = b;
            while ((hi - lo) * len > 1e-12) {
                const double m = 0.5 * (lo + hi);
                for (int k = 0; k < 3; k++) p[k] = base[k] + step[k] * m;
                if ((tri(v, p) - V >= 0) == (ga >= 0)) lo = m; else hi = m;
            }
            return 0.5 * (lo + hi);
        }
        a = b;
        ga = gb;
    }
    return NAN;
}

/* The ray's stretch inside the box [0, n-1]^3. */
static int box(int n, const double base[3], const double step[3], double *t0, double *t1)
{
    *t0 = -INFINITY;
    *t1 = INFINITY;
    for (int a = 0; a < 3; a++) {
        if (step[a] == 0) { if (base[a] < 0 || base[a] > n - 1) return 0; continue; }
        double e = (0 - base[a]) / step[a], x = (n - 1 - base[a]) / step[a];
        if (e > x) { double t = e; e = x; x = t; }
        *t0 = fmax(*t0, e);
        *t1 = fmin(*t1, x);
    }
    return *t1 > *t0;
}

/* A pseudo-random number in [0, 1). */
static double rnd(unsigned *s)
{
    *s = *s * 1664525u + 1013904223u;
    return (*s >> 8) / 16777216.0;
}

static void test_hits(void)
{
    um_pool *pool = um_pool_new(1);
    enum { N = 48 };
    const shape sph = {{23.3, 24.1, 22.7}, 15, 0};
    umbra_volume *vs = make(N, f_dist, &sph), *vp = make(N, f_plane, NULL);
    um_sampler ss, sp;
    um_sampler_init(&ss, vs);
    um_sampler_init(&sp, vp);
    um_macrocells *mcs = um_macrocells_build(vs, pool), *mcp = um_macrocells_build(vp, pool);
    um_iso_field fs = {&ss, mcs, 1, {sph.r}, {1}}, fs0 = fs, fp = {&sp, mcp, 1, {5.0}, {1}};
    fs0.mc = NULL;
    unsigned seed = 7;
    double worst_tri = 0, worst_sphere = 0, worst_plane = 0, worst_skip = 0;
    int nsphere = 0, nplane = 0;
    for (int r = 0; r < 400; r++) {
        /* From a random point outside, towards a random point near the centre. */
        double from[3], to[3], step[3], len = 0, t0, t1;
        for (int a = 0; a < 3; a++) {
            from[a] = 24 + 60 * (rnd(&seed) - 0.5);
            to[a] = sph.c[a] + 24 * (rnd(&seed) - 0.5);
        }
        from[r % 3] = r & 1 ? -3 : N + 2;
        for (int a = 0; a < 3; a++) len += (to[a] - from[a]) * (to[a] - from[a]);
        for (int a = 0; a < 3; a++) step[a] = (to[a] - from[a]) / sqrt(len) * (0.7 + 0.6 * rnd(&seed));
        const double slen = sqrt(step[0] * step[0] + step[1] * step[1] + step[2] * step[2]);
        if (!box(N, from, step, &t0, &t1)) continue;
        const double dt = 0.5 / slen;      /* half a voxel */
        um_iso_hit h[UM_ISO_MAX], h0[UM_ISO_MAX];
        int64_t ns = 0;
        const int nh = um_iso_hits(&fs, from, step, t0, t1, dt, 1, 0.01, h, &ns);
        const int nh0 = um_iso_hits(&fs0, from, step, t0, t1, dt, 1, 0.01, h0, &ns);
        const double ref = root(vs, from, step, t0, t1, sph.r);
        CHECK(nh == nh0, "ray %d: %d hits with the cells, %d without", r, nh, nh0);
        if (!isnan(ref) && nh == 1) {
            worst_tri = fmax(worst_tri, fabs(h[0].t - ref) * slen);
            if (nh0 == 1) worst_skip = fmax(worst_skip, fabs(h[0].t - h0[0].t) * slen);
            /* Against the exact sphere where the ray meets it within 60
             * degrees of its normal (the depth error is the value's error
             * over the cosine). */
            double p[3], n[3], cosv = 0;
            for (int a = 0; a < 3; a++) p[a] = from[a] + step[a] * h[0].t;
            const double d = dist(p, sph.c);
            for (int a = 0; a < 3; a++) { n[a] = (p[a] - sph.c[a]) / d; cosv -= n[a] * step[a] / slen; }
            if (cosv > 0.5) { worst_sphere = fmax(worst_sphere, fabs(d - sph.r) / cosv); nsphere++; }
        } else {
            /* A grazing ray may pass between the samples of a double
             * crossing; then the reference's fine steps may see it. */
            CHECK(isnan(ref) || nh == 0, "ray %d: %d hits, reference %g", r, nh, ref);
        }
        /* The plane 0.3x - 0.2y + 0.5z = 5: trilinear is exact for it. */
        const int np = um_iso_hits(&fp, from, step, t0, t1, dt, 1, 0.01, h, &ns);
        double a0 = 0, a1 = 0;
        const double g[3] = {0.3, -0.2, 0.5};
        for (int a = 0; a < 3; a++) { a0 += g[a] * from[a]; a1 += g[a] * step[a]; }
        const double tp = (5.0 - a0) / a1;
        if (tp > t0 + 1e-6 && tp < t1 - 1e-6) {
            CHECK(np == 1, "ray %d: the plane missed (%d hits)", r, np);
            if (np == 1) { worst_plane = fmax(worst_plane, fabs(h[0].t - tp) * slen); nplane++; }
        }
    }
    printf("hits: trilinear root %.2e voxel, plane %.2e (%d rays), sphere %.3f (%d rays), cells vs none %.2e\n",
           worst_tri, worst_plane, nplane, worst_sphere, nsphere, worst_skip);
    CHECK(worst_tri <= 1e-3, "the hit is %g voxel from the trilinear field's root", worst_tri);
    CHECK(worst_plane <= 1e-3, "the hit is %g voxel from the plane", worst_plane);
    CHECK(nplane > 100 && nsphere > 100, "too few rays: %d, %d", nplane, nsphere);
    /* Trilinear interpolation of |x - c| is off by at most sum_a h^2/8
     * f_aa <= 3/(8R) voxel; at 60 degrees the depth is off twice that. */
    CHECK(worst_sphere <= 2 * 3.0 / (8 * sph.r), "the hit is %g voxel from the sphere", worst_sphere);
    CHECK(worst_skip <= 1e-3, "skipping moves a hit by %g voxel", worst_skip);

    /* Several values: each value's first crossing, in ray order. */
    um_iso_field f3 = {&ss, mcs, 3, {14, 5, 9}, {0.1, 0.1, 0.1}};
    const double base[3] = {sph.c[0], sph.c[1], -5}, st[3] = {0, 0, 1};
    double t0, t1;
    box(N, base, st, &t0, &t1);
    um_iso_hit h[UM_ISO_MAX];
    int64_t ns = 0;
    const int nh = um_iso_hits(&f3, base, st, t0, t1, 0.5, 1, 0.0, h, &ns);
    CHECK(nh == 3 && h[0].which == 0 && h[1].which == 2 && h[2].which == 1, "three values: %d hits, order %d %d %d",
          nh, h[0].which, h[1].which, h[2].which);
    for (int i = 0; i < nh; i++)
        CHECK(fabs(h[i].t - (sph.c[2] - f3.v[h[i].which] - base[2])) < 0.1, "value %g at z %g",
              f3.v[h[i].which], h[i].t + base[2]);
    um_macrocells_free(mcs);
    um_macrocells_free(mcp);
    umbra_volume_free(vs);
    umbra_volume_free(vp);
    um_pool_free(pool);
}

/* A TF of constant colour rgb, or a colour ramp over 0..20 (rgb NULL). */
static umbra_tf *flat_tf(const double rgb[3])
{
    umbra_tf_color_point c[2] = {{0, 1, 0, 0}, {20, 0, 0, 1}};
    if (rgb) {
        c[0] = (umbra_tf_color_point){-1e3, rgb[0], rgb[1], rgb[2]};
        c[1] = (umbra_tf_color_point){1e3, rgb[0], rgb[1], rgb[2]};
    }
    umbra_tf_opacity_point o[2] = {{-1e3, 1, 0.5, 0}, {1e3, 1, 0.5, 0}};
    return umbra_tf_new(c, 2, o, 2);
}

/* An orthographic view down -z, +y up, a pixel of `pix` voxels: pixel
 * (i, j)'s ray passes x = cx + (i + 0.5 - w/2) pix, y = cy - (j + 0.5 - w/2) pix. */
static void top_view(umbra_render_options *o, int w, double pix)
{
    umbra_render_options_default(o);
    o->width = o->height = w;
    o->have_view_dir = 1;
    o->view_dir[0] = o->view_dir[1] = 0;
    o->view_dir[2] = -1;
    o->up[0] = 0; o->up[1] = 1; o->up[2] = 0;
    o->parallel_scale = w * pix / 2;
    o->mode = UMBRA_MODE_ISO;
    o->shadows = UMBRA_SHADOWS_NONE;
    o->threads = 2;
}

static umbra_image *render(const umbra_volume *v, const umbra_tf *tf, const umbra_render_options *o)
{
    umbra_image *img = umbra_image_new(o->width, o->height);
    umbra_renderer *r = umbra_renderer_new();
    CHECK(umbra_render(r, v, tf, o, img, NULL) == 0, "render: %s", umbra_error());
    umbra_renderer_free(r);
    return img;
}

/* Diffuse light from the viewer: a pixel's grey is n.v, sqrt(R^2 - r^2)/R. */
static void test_shading(void)
{
    enum { N = 48, W = 64 };
    const shape sph = {{22.6, 25.2, 23.9}, 14, 0};
    umbra_volume *v = make(N, f_dist, &sph);
    const double white[3] = {1, 1, 1};
    umbra_tf *tf = flat_tf(white);
    umbra_render_options o;
    top_view(&o, W, 0.75);
    o.niso = 1;
    o.iso[0] = sph.r;
    o.ambient = 0;
    o.diffuse = 1;
    o.specular = 0;
    o.light_elevation = 0;
    umbra_image *img = render(v, tf, &o);
    const double cx = (N - 1) / 2.0, cy = (N - 1) / 2.0;
    double worst = 0;
    int n = 0;
    for (int j = 0; j < W; j++)
        for (int i = 0; i < W; i++) {
            const double x = cx + (i + 0.5 - W / 2.0) * 0.75, y = cy - (j + 0.5 - W / 2.0) * 0.75;
            const double r2 = (x - sph.c[0]) * (x - sph.c[0]) + (y - sph.c[1]) * (y - sph.c[1]);
            const float *px = img->rgba + 4 * ((size_t)j * W + i);
            if (r2 < 0.81 * sph.r * sph.r) {          /* within 0.9 R: the normal within 64 degrees of v */
                worst = fmax(worst, fabs(px[0] - sqrt(sph.r * sph.r - r2) / sph.r));
                n++;
                CHECK(px[3] == 1.f, "pixel %d,%d alpha %g", i, j, px[3]);
            } else if (r2 > (sph.r + 1) * (sph.r + 1)) {
                CHECK(px[3] == 0.f, "pixel %d,%d off the sphere has alpha %g", i, j, px[3]);
            }
        }
    printf("shading: n.v off by %.4f at most (%d pixels)\n", worst, n);
    CHECK(n > 800 && worst < 0.01, "the shading's n.v is off by %g", worst);
    /* 1 and 2 threads; with and without empty-space skipping */
    o.threads = 1;
    umbra_image *one = render(v, tf, &o);
    CHECK(!memcmp(one->rgba, img->rgba, (size_t)W * W * 4 * sizeof(float)), "1 and 2 threads differ");
    umbra_renderer *r = umbra_renderer_new();
    umbra_debug_options dbg = {0};
    dbg.no_empty_skip = 1;
    umbra_renderer_set_debug(r, &dbg);
    CHECK(umbra_render(r, v, tf, &o, one, NULL) == 0, "%s", umbra_error());
    double dmax = 0;
    for (size_t k = 0; k < (size_t)W * W * 4; k++) dmax = fmax(dmax, fabs(one->rgba[k] - img->rgba[k]));
    CHECK(dmax < 1e-3, "skipping changes a pixel by %g", dmax);
    umbra_renderer_free(r);
    umbra_image_free(one);
    umbra_image_free(img);
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

/* The shadow of a sphere on the plane z = z0 under the light l: the plane
 * point q is shadowed when the line q + s l (s > 0) passes within R of
 * the centre; its outline is where that distance is R. The shadow ray
 * finds it within a pixel (half a voxel); the light grid, whose nodes
 * are a voxel apart and read by trilinear lookup, within `tol` voxels. */
static umbra_image *test_shadow(umbra_shadows method, double tol, int max_wrong)
{
    enum { N = 64, W = 128 };
    const shape s = {{16, 32, 32}, 10, 12};
    umbra_volume *v = make(N, f_ball_floor, &s);
    const double white[3] = {1, 1, 1};
    umbra_tf *tf = flat_tf(white);
    umbra_render_options o;
    const double pix = 0.5;
    top_view(&o, W, pix);
    o.niso = 1;
    o.iso[0] = 0;
    o.ambient = 0;
    o.diffuse = 1;
    o.specular = 0;
    o.shadows = method;
    o.have_light_dir = 1;
    const double l[3] = {-1 / sqrt(2), 0, 1 / sqrt(2)};
    memcpy(o.light_dir, l, sizeof l);
    umbra_image *img = render(v, tf, &o);
    const double cx = (N - 1) / 2.0, cy = (N - 1) / 2.0;
    int shadowed = 0, wrong = 0, far_wrong = 0;
    for (int j = 0; j < W; j++)
        for (int i = 0; i < W; i++) {
            const double x = cx + (i + 0.5 - W / 2.0) * pix, y = cy - (j + 0.5 - W / 2.0) * pix;
            /* the plane's pixels: outside the sphere's disc by two pixels, inside the box */
            if (hypot(x - s.c[0], y - s.c[1]) < s.r + 2 * pix || x < 1 || y < 1 || x > N - 2 || y > N - 2) continue;
            const double q[3] = {x, y, s.z0}, d[3] = {s.c[0] - q[0], s.c[1] - q[1], s.c[2] - q[2]};
            const double along = d[0] * l[0] + d[1] * l[1] + d[2] * l[2];
            const double miss = sqrt(fmax(0, d[0] * d[0] + d[1] * d[1] + d[2] * d[2] - along * along)) - s.r;
            const int want = along > 0 && miss < 0;
            const int got = img->rgba[4 * ((size_t)j * W + i)] < 0.5 * l[2];
            shadowed += got;
            if (got != want) {
                wrong++;
                /* miss changes by at most 1 per unit of x or y: a pixel
                 * farther than one pixel from the outline is wrong. */
                if (fabs(miss) > tol) far_wrong++;
            }
        }
    printf("shadow %s: %d shadowed pixels, %d on the wrong side of the outline, %d of them more than %g voxel away\n",
           umbra_shadows_name(method), shadowed, wrong, far_wrong, tol);
    CHECK(shadowed > 1000, "only %d shadowed pixels", shadowed);
    CHECK(far_wrong == 0, "%s: %d pixels more than %g voxel off the shadow's outline", umbra_shadows_name(method),
          far_wrong, tol);
    CHECK(max_wrong < 0 || wrong <= max_wrong, "%s: %d pixels on the wrong side of the outline (at most %d)",
          umbra_shadows_name(method), wrong, max_wrong);
    if (method == UMBRA_SHADOWS_HALFANGLE) {      /* the same image on one thread */
        o.threads = 1;
        umbra_image *one = render(v, tf, &o);
        CHECK(!memcmp(one->rgba, img->rgba, (size_t)W * W * 4 * sizeof(float)), "half-angle iso: 1 and 2 threads differ");
        umbra_image_free(one);
    }
    umbra_tf_free(tf);
    umbra_volume_free(v);
    return img;
}

/* The RMSE of two images' colour channels. */
static double rmse3(const umbra_image *a, const umbra_image *b)
{
    double se = 0;
    const size_t n = (size_t)a->width * a->height;
    for (size_t k = 0; k < n; k++)
        for (int ch = 0; ch < 3; ch++) se += pow(a->rgba[4 * k + ch] - b->rgba[4 * k + ch], 2);
    return sqrt(se / (3.0 * n));
}

/* The same scene under half-angle slicing: its outline within `tol`
 * voxels, as the light grid's, at most 64 pixels on its wrong side, and the whole image (sphere, plane and
 * shadow) within `bound` RMSE of raymarch's (the light grid's is 0.037:
 * both soften the outline over a texel or a node). */
static void test_shadow_halfangle(const umbra_image *ray, double tol, double bound)
{
    umbra_image *img = test_shadow(UMBRA_SHADOWS_HALFANGLE, tol, 64);
    const double rmse = rmse3(img, ray);
    printf("shadow halfangle vs raymarch: RMSE %.4f\n", rmse);
    CHECK(rmse < bound, "half-angle iso differs from raymarch by RMSE %g", rmse);
    umbra_image_free(img);
}

/* A step TF, transparent below V and opaque above, composited at a fine
 * step: its surface is the isosurface V, up to the step. */
static double f_inv(const double p[3], const void *u) { return 100 - f_dist(p, u); }
static void test_converge(void)
{
    enum { N = 48, W = 64 };
    const shape sph = {{22.6, 25.2, 23.9}, 14, 0};
    umbra_volume *v = make(N, f_inv, &sph);
    const double V = 100 - sph.r;
    umbra_tf_color_point c[2] = {{0, 1, 1, 1}, {100, 1, 1, 1}};
    umbra_tf_opacity_point op[4] = {{0, 0, 0.5, 0}, {V - 1e-3, 0, 0.5, 0}, {V, 1, 0.5, 0}, {100, 1, 0.5, 0}};
    umbra_tf *tf = umbra_tf_new(c, 2, op, 4);
    umbra_render_options o;
    top_view(&o, W, 0.75);
    o.niso = 1;
    o.iso[0] = V;
    o.light_elevation = 20;
    umbra_image *iso = render(v, tf, &o);
    o.mode = UMBRA_MODE_COMPOSITE;
    o.niso = 0;
    o.jitter = 0;
    o.step = 0.02;
    o.ert_threshold = 1;
    umbra_image *comp = render(v, tf, &o);
    double se = 0, sea = 0;
    for (int k = 0; k < W * W; k++) {
        for (int ch = 0; ch < 3; ch++) se += pow(iso->rgba[4 * k + ch] - comp->rgba[4 * k + ch], 2);
        sea += pow(iso->rgba[4 * k + 3] - comp->rgba[4 * k + 3], 2);
    }
    const double rmse = sqrt(se / (3.0 * W * W)), rmse_a = sqrt(sea / (W * W));
    printf("converge: RMSE iso vs composite of a step TF at step 0.02: colour %.4f, alpha %.4f\n", rmse, rmse_a);
    CHECK(rmse < 0.01 && rmse_a < 0.02, "iso and the sharp composite differ: RMSE %g, alpha %g", rmse, rmse_a);
    umbra_image_free(iso);
    umbra_image_free(comp);
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

/* Two concentric spheres seen through their centre, light from the
 * viewer: the outer (opacity 0.5) over the inner (opacity 1), each Phong
 * shaded with n = l = v (so n.l = n.h = 1): c (ka + kd T) + ks T. With
 * raymarch and lightvolume the inner is lit through the outer: T = 0.5.
 * A shadow counts every crossing: a shell crossed twice dims twice. */
static void test_nested(void)
{
    enum { N = 41, W = 33 };
    const shape sph = {{20, 20, 20}, 0, 0};
    umbra_volume *v = make(N, f_dist, &sph);
    umbra_tf *tf = flat_tf(NULL);
    umbra_render_options o;
    top_view(&o, W, 1);
    o.niso = 2;
    o.iso[0] = 16;
    o.iso[1] = 8;
    o.iso_opacity[0] = 0.5;
    o.iso_opacity[1] = 1;
    o.light_elevation = 0;
    double c16[3], c8[3], a;
    umbra_tf_eval(tf, 16, c16, &a);
    umbra_tf_eval(tf, 8, c8, &a);
    const umbra_shadows methods[4] = {UMBRA_SHADOWS_NONE, UMBRA_SHADOWS_RAYMARCH, UMBRA_SHADOWS_LIGHTVOLUME,
                                      UMBRA_SHADOWS_HALFANGLE};
    for (int sh = 0; sh < 4; sh++) {
        o.shadows = methods[sh];
        umbra_image *img = render(v, tf, &o);
        const float *px = img->rgba + 4 * ((size_t)(W / 2) * W + W / 2);
        const double T = sh ? 0.5 : 1.0;
        for (int ch = 0; ch < 3; ch++) {
            const double outer = c16[ch] * (o.ambient + o.diffuse) + o.specular;
            const double inner = c8[ch] * (o.ambient + o.diffuse * T) + o.specular * T;
            const double want = 0.5 * outer + 0.5 * inner;
            CHECK(fabs(px[ch] - want) < 1e-3, "%s: channel %d is %g, want %g", umbra_shadows_name(o.shadows), ch,
                  px[ch], want);
        }
        CHECK(fabsf(px[3] - 1.f) < 1e-6f, "alpha %g", px[3]);
        umbra_image_free(img);
    }
    /* Both at opacity 0.5, lit two-sided from straight behind (h = 0: no
     * highlight): the outer's front is lit through the inner twice and the
     * outer's back once, T = 1/8; the inner's front through its back and
     * the outer's back, T = 1/4. */
    o.iso_opacity[1] = 0.5;
    o.two_sided = 1;
    o.light_azimuth = 180;
    for (int sh = 1; sh < 4; sh++) {
        o.shadows = methods[sh];
        umbra_image *img = render(v, tf, &o);
        const float *px = img->rgba + 4 * ((size_t)(W / 2) * W + W / 2);
        for (int ch = 0; ch < 3; ch++) {
            const double want = 0.5 * c16[ch] * (o.ambient + o.diffuse / 8) + 0.25 * c8[ch] * (o.ambient + o.diffuse / 4);
            CHECK(fabs(px[ch] - want) < 1e-3, "%s from behind: channel %d is %g, want %g", umbra_shadows_name(o.shadows),
                  ch, px[ch], want);
        }
        CHECK(fabsf(px[3] - 0.75f) < 1e-6f, "alpha %g, want 0.75", px[3]);
        umbra_image_free(img);
    }
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

/* The nested spheres cut by z <= 20 through their centre (a clip plane,
 * or an index crop box): seen from above, the rays start inside the
 * inner sphere and meet it from within, in its colour, not the outer's. */
static void test_clip(void)
{
    enum { N = 41, W = 33 };
    const shape sph = {{20, 20, 20}, 0, 0};
    umbra_volume *v = make(N, f_dist, &sph);
    umbra_tf *tf = flat_tf(NULL);
    umbra_render_options o;
    top_view(&o, W, 1);
    o.niso = 2;
    o.iso[0] = 16;
    o.iso[1] = 8;
    o.specular = 0;
    double c16[3], c8[3], a;
    umbra_tf_eval(tf, 16, c16, &a);
    umbra_tf_eval(tf, 8, c8, &a);
    umbra_image *img[3];
    for (int k = 0; k < 3; k++) {
        o.nclip = k == 1;
        o.clip[0][0] = o.clip[0][1] = 0;
        o.clip[0][2] = 1;
        o.clip[0][3] = 20;
        o.have_crop = o.crop_index = k == 2;
        const double crop[6] = {0, 40, 0, 40, 0, 20};
        memcpy(o.crop, crop, sizeof crop);
        img[k] = render(v, tf, &o);
        const float *px = img[k]->rgba + 4 * ((size_t)(W / 2) * W + W / 2);
        const double *c = k ? c8 : c16;
        CHECK(px[3] == 1.f && fabs(px[0] / px[2] - c[0] / c[2]) < 1e-3, "%s: the centre shows %g %g %g, want the "
              "colour of %g", k == 0 ? "uncut" : k == 1 ? "clip" : "crop", px[0], px[1], px[2], k ? 8.0 : 16.0);
    }
    double d = 0;
    for (size_t k = 0; k < (size_t)W * W * 4; k++) d = fmax(d, fabs(img[1]->rgba[k] - img[2]->rgba[k]));
    CHECK(d < 1e-5, "the clip plane and the crop box differ by %g", d);
    /* Lit from the viewer, the inner sphere's inside is lit through the
     * cut (--clip-shadows cut: n.l = 1, c (ka + kd)) or shadowed by its
     * removed half (keep: ambient only, c ka), by shadow ray and light
     * grid alike. */
    o.nclip = 1;
    o.have_crop = 0;
    o.light_elevation = 0;
    const umbra_shadows lit[3] = {UMBRA_SHADOWS_RAYMARCH, UMBRA_SHADOWS_LIGHTVOLUME, UMBRA_SHADOWS_HALFANGLE};
    for (int m = 0; m < 3; m++)
        for (int cut = 0; cut < 2; cut++) {
            o.shadows = lit[m];
            o.clip_shadows = cut;
            umbra_image *sh = render(v, tf, &o);
            const float *px = sh->rgba + 4 * ((size_t)(W / 2) * W + W / 2);
            for (int ch = 0; ch < 3; ch += 2) {
                const double want = c8[ch] * (cut ? o.ambient + o.diffuse : o.ambient);
                CHECK(fabs(px[ch] - want) < 1e-3, "%s, clip-shadows %s: channel %d is %g, want %g",
                      umbra_shadows_name(o.shadows), cut ? "cut" : "keep", ch, px[ch], want);
            }
            umbra_image_free(sh);
        }
    for (int k = 0; k < 3; k++) umbra_image_free(img[k]);
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

static void refused(const umbra_volume *v, const umbra_tf *tf, const umbra_render_options *o, const char *word,
                    const char *what)
{
    umbra_image *img = umbra_image_new(o->width, o->height);
    umbra_renderer *r = umbra_renderer_new();
    const int rc = umbra_render(r, v, tf, o, img, NULL);
    CHECK(rc != 0 && strstr(umbra_error(), word), "%s: rc %d, '%s' (want '%s')", what, rc, umbra_error(), word);
    umbra_renderer_free(r);
    umbra_image_free(img);
}

static void test_refused(void)
{
    const shape sph = {{8, 8, 8}, 0, 0};
    umbra_volume *v = make(16, f_dist, &sph);
    const double white[3] = {1, 1, 1};
    umbra_tf *tf = flat_tf(white);
    umbra_render_options o;
    top_view(&o, 8, 1);
    o.niso = 0;
    refused(v, tf, &o, "--iso", "mode iso without values");
    o.niso = 5;
    refused(v, tf, &o, "1 to 4", "five values");
    o.niso = 1;
    o.iso[0] = 3;
    o.shadows = UMBRA_SHADOWS_RAYMARCH;
    o.iso_opacity[0] = 1.5;
    refused(v, tf, &o, "[0,1]", "an opacity above 1");
    o.iso_opacity[0] = 1;
    o.iso[0] = NAN;
    refused(v, tf, &o, "iso value", "a NaN value");
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

int main(void)
{
    test_hits();
    test_shading();
    umbra_image *ray = test_shadow(UMBRA_SHADOWS_RAYMARCH, 0.5, -1);
    umbra_image *lv = test_shadow(UMBRA_SHADOWS_LIGHTVOLUME, 1.0, -1);
    printf("shadow lightvolume vs raymarch: RMSE %.4f\n", rmse3(lv, ray));
    umbra_image_free(lv);
    test_shadow_halfangle(ray, 1.0, 0.035);
    umbra_image_free(ray);
    test_converge();
    test_nested();
    test_clip();
    test_refused();
    return check_finish("test_iso");
}
