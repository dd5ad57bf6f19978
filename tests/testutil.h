/* testutil.h -- helpers shared by the rendering tests: synthetic volumes,
 * one-call rendering, image comparison. */
#ifndef UMBRA_TESTUTIL_H
#define UMBRA_TESTUTIL_H

#include "umbra.h"
#include "check.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

#include <math.h>
#include <stdlib.h>
#include <string.h>

#if defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wunused-function"
#endif

/* A float32 volume filled by f(x,y,z) at voxel indices. */
static umbra_volume *make_volume(int nx, int ny, int nz, double (*f)(double, double, double))
{
    int64_t dims[3] = {nx, ny, nz};
    umbra_volume *v = umbra_volume_new(UMBRA_FLOAT32, dims);
    if (!v) { fprintf(stderr, "make_volume: %s\n", umbra_error()); exit(2); }
    for (int k = 0; k < nz; k++)
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) umbra_volume_set(v, i, j, k, f(i, j, k));
    umbra_volume_stats(v);
    return v;
}

/* Fields for make_volume: constant 1 (slabs), and three soft blobs in a
 * 64^3 box (smooth, overlapping, values 0..~100). */
static double one(double x, double y, double z) { (void)x; (void)y; (void)z; return 1.0; }

static double blobs(double x, double y, double z)
{
    double a = exp(-((x - 20) * (x - 20) + (y - 24) * (y - 24) + (z - 30) * (z - 30)) / 120.0);
    double b = exp(-((x - 42) * (x - 42) + (y - 36) * (y - 36) + (z - 26) * (z - 26)) / 60.0);
    double c = exp(-((x - 32) * (x - 32) + (y - 30) * (y - 30) + (z - 44) * (z - 44)) / 40.0);
    return 100 * (a + 0.9 * b + 0.8 * c);
}

/* A TF of one colour and an opacity ramp 0 -> amax over [x0, x1]. */
static umbra_tf *ramp_tf(double x0, double x1, double amax, double r, double g, double b)
{
    umbra_tf_color_point c[2] = {{x0, r, g, b}, {x1, r, g, b}};
    umbra_tf_opacity_point o[2] = {{x0, 0, 0.5, 0}, {x1, amax, 0.5, 0}};
    return umbra_tf_new(c, 2, o, 2);
}

/* A TF with the same colour and reference opacity for every value. */
static umbra_tf *constant_tf(double a, double r, double g, double b)
{
    umbra_tf_color_point c[1] = {{0, r, g, b}};
    umbra_tf_opacity_point o[1] = {{0, a, 0.5, 0}};
    return umbra_tf_new(c, 1, o, 1);
}

/* Render with the given testing choices (NULL: the defaults) and return
 * the image (exits on failure). */
static umbra_image *render_debug(const umbra_volume *vol, const umbra_tf *tf, const umbra_render_options *o,
                                 const umbra_debug_options *debug, umbra_stats *st)
{
    umbra_image *img = umbra_image_new(o->width, o->height);
    umbra_renderer *r = umbra_renderer_new();
    if (!img || !r || umbra_renderer_set_debug(r, debug) || umbra_render(r, vol, tf, o, img, st)) {
        fprintf(stderr, "render failed: %s\n", umbra_error());
        exit(2);
    }
    umbra_renderer_free(r);
    return img;
}

/* Render and return the image (exits on failure). */
static umbra_image *render(const umbra_volume *vol, const umbra_tf *tf, const umbra_render_options *o,
                           umbra_stats *st)
{
    return render_debug(vol, tf, o, NULL, st);
}

/* Relative RMSE of a against the reference b over the RGB channels. */
static double rel_rmse(const umbra_image *a, const umbra_image *b)
{
    double num = 0, den = 0;
    size_t n = (size_t)a->width * a->height;
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++) {
            double d = a->rgba[4 * i + c] - b->rgba[4 * i + c];
            num += d * d;
            den += (double)b->rgba[4 * i + c] * b->rgba[4 * i + c];
        }
    return den > 0 ? sqrt(num / den) : sqrt(num);
}

static const float *pixel(const umbra_image *img, int x, int y)
{
    return img->rgba + 4 * ((size_t)y * img->width + x);
}

static int images_identical(const umbra_image *a, const umbra_image *b)
{
    return a->width == b->width && a->height == b->height &&
           memcmp(a->rgba, b->rgba, (size_t)a->width * a->height * 4 * sizeof(float)) == 0;
}

#endif
