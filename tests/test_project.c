/* test_project.c -- --mode mip, minip, average (issue 23): a volume with a
 * few bright (dark) points seen along an axis through the voxel centres
 * gives each point's exact value at its projection, the column's maximum
 * (minimum) where two line up, and the mean along the ray computed here;
 * the TF maps it; shadows are refused; thread counts agree; a TF's
 * transparent window skips cells without changing the image. */
#include "check.h"
#include "umbra.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

enum { N = 32 };

/* A grey ramp 0..255 with opacity 1: a pixel's grey is value / 255. */
static umbra_tf *ramp(void)
{
    umbra_tf_color_point c[2] = {{0, 0, 0, 0}, {255, 1, 1, 1}};
    umbra_tf_opacity_point o[2] = {{0, 1, 0.5, 0}, {255, 1, 0.5, 0}};
    return umbra_tf_new(c, 2, o, 2);
}

/* Rays along +y (the default view, from -y) through the voxel centres:
 * a 32x32 image whose pixel (i, 31-k) looks down the column x=i, z=k. */
static umbra_image *project(const umbra_volume *v, umbra_mode mode, int threads)
{
    umbra_tf *tf = ramp();
    umbra_render_options o;
    umbra_render_options_default(&o);
    o.width = o.height = N;
    o.parallel_scale = N / 2.0;
    o.mode = mode;
    o.shadows = UMBRA_SHADOWS_NONE;
    o.threads = threads;
    umbra_image *img = umbra_image_new(N, N);
    umbra_renderer *r = umbra_renderer_new();
    int rc = umbra_render(r, v, tf, &o, img, NULL);
    CHECK(rc == 0, "%s: %s", umbra_mode_name(mode), umbra_error());
    umbra_renderer_free(r);
    umbra_tf_free(tf);
    return img;
}

static float grey(const umbra_image *img, int i, int k) { return img->rgba[4 * ((size_t)(N - 1 - k) * N + i)]; }

/* A TF whose opacity hides the values up to lo (MIP) or from hi up
 * (MinIP) lets a ray skip the cells that cannot leave that window; its
 * colour is value / 255, so a visible pixel's colour / opacity is its
 * extreme. Against the same colours without the window (opacity 1
 * everywhere, every cell visited by its extreme): the same extreme where
 * the window shows one, and nothing where the unwindowed extreme lies in
 * the window. An odd-sized noisy volume from an oblique view, so rays
 * cross the last, partial cells. */
static void test_window(void)
{
    const int64_t dims[3] = {37, 29, 45};
    umbra_volume *v = umbra_volume_new(UMBRA_UINT8, dims);
    uint32_t seed = 12345;
    for (int64_t i = 0; i < 37 * 29 * 45; i++) {
        seed = seed * 1664525u + 1013904223u;
        ((uint8_t *)v->data)[i] = (uint8_t)((seed >> 24) % 120 + ((i % 37) > 30 ? 120 : 0));
    }
    umbra_volume_stats(v);
    umbra_tf_color_point c[2] = {{0, 0, 0, 0}, {255, 1, 1, 1}};
    for (int m = 0; m < 2; m++) {
        const umbra_mode mode = m ? UMBRA_MODE_MINIP : UMBRA_MODE_MIP;
        const double edge = m ? 60 : 150;
        /* MIP: transparent up to the edge; MinIP: from the edge up. */
        umbra_tf_opacity_point win[3] = {{0, m ? 1 : 0, 0.5, 0}, {edge, 0, 0.5, 0}, {255, m ? 0 : 1, 0.5, 0}};
        umbra_tf_opacity_point all[2] = {{0, 1, 0.5, 0}, {255, 1, 0.5, 0}};
        umbra_tf *tw = umbra_tf_new(c, 2, win, 3), *ta = umbra_tf_new(c, 2, all, 2);
        umbra_render_options o;
        umbra_render_options_default(&o);
        o.width = o.height = 80;
        o.mode = mode;
        o.shadows = UMBRA_SHADOWS_NONE;
        o.azimuth = 41;
        o.elevation = -27;
        umbra_image *iw = umbra_image_new(80, 80), *ia = umbra_image_new(80, 80);
        umbra_renderer *r = umbra_renderer_new();
        umbra_stats sw, sa;
        CHECK(umbra_render(r, v, tw, &o, iw, &sw) == 0 && umbra_render(r, v, ta, &o, ia, &sa) == 0, "%s", umbra_error());
        int shown = 0, bad = 0;
        for (int i = 0; i < 80 * 80; i++) {
            const float *w = iw->rgba + 4 * i, *a = ia->rgba + 4 * i;
            if (a[3] == 0) continue;                          /* misses the volume */
            const float ext = a[0] / a[3];
            const int in_window = m ? ext * 255 >= edge : ext * 255 <= edge;
            if (in_window) { bad += w[3] != 0; continue; }
            shown++;
            bad += !(w[3] > 0) || fabsf(w[0] / w[3] - ext) > 1e-6f;
        }
        CHECK(shown > 500 && bad == 0, "%s with a transparent window: %d of %d pixels differ", umbra_mode_name(mode),
              bad, shown);
        CHECK(sw.samples < sa.samples, "%s: the window saves no samples (%lld, %lld)", umbra_mode_name(mode),
              (long long)sw.samples, (long long)sa.samples);
        umbra_image_free(iw);
        umbra_image_free(ia);
        umbra_renderer_free(r);
        umbra_tf_free(tw);
        umbra_tf_free(ta);
    }
    umbra_volume_free(v);
}

int main(void)
{
    test_window();
    const int64_t dims[3] = {N, N, N};
    umbra_volume *v = umbra_volume_new(UMBRA_UINT8, dims);
    /* bright points; two in the column x=20, z=5 (the larger shows) */
    const int pts[][4] = {{3, 7, 9, 200}, {20, 2, 5, 90}, {20, 30, 5, 140}, {30, 31, 30, 255}, {0, 16, 0, 60}};
    for (size_t p = 0; p < sizeof pts / sizeof pts[0]; p++) umbra_volume_set(v, pts[p][0], pts[p][1], pts[p][2], pts[p][3]);
    umbra_volume_stats(v);

    umbra_image *mip = project(v, UMBRA_MODE_MIP, 2);
    CHECK(fabsf(grey(mip, 3, 9) - 200 / 255.f) < 1e-6f, "MIP at (3,9): %g, want %g", grey(mip, 3, 9), 200 / 255.);
    CHECK(fabsf(grey(mip, 20, 5) - 140 / 255.f) < 1e-6f, "MIP at (20,5): %g (the column's larger)", grey(mip, 20, 5));
    CHECK(fabsf(grey(mip, 30, 30) - 1.f) < 1e-6f, "MIP at the back face: %g", grey(mip, 30, 30));
    CHECK(fabsf(grey(mip, 0, 0) - 60 / 255.f) < 1e-6f, "MIP at the near corner: %g", grey(mip, 0, 0));
    int others = 0;
    for (int i = 0; i < N; i++)
        for (int k = 0; k < N; k++) {
            int point = (i == 3 && k == 9) || (i == 20 && k == 5) || (i == 30 && k == 30) || (i == 0 && k == 0);
            if (!point && grey(mip, i, k) != 0.f) others++;
        }
    CHECK(others == 0, "%d pixels away from the points are not black", others);
    umbra_image *mip1 = project(v, UMBRA_MODE_MIP, 1);
    CHECK(!memcmp(mip->rgba, mip1->rgba, sizeof(float) * 4 * N * N), "MIP differs between 1 and 2 threads");

    /* MinIP: the inverse volume (255 - value) shows the points' complements. */
    umbra_volume *inv = umbra_volume_new(UMBRA_UINT8, dims);
    for (int k = 0; k < N; k++)
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++) umbra_volume_set(inv, i, j, k, 255 - umbra_volume_get(v, i, j, k));
    umbra_volume_stats(inv);
    umbra_image *minip = project(inv, UMBRA_MODE_MINIP, 2);
    CHECK(fabsf(grey(minip, 3, 9) - 55 / 255.f) < 1e-6f, "MinIP at (3,9): %g, want %g", grey(minip, 3, 9), 55 / 255.);
    CHECK(fabsf(grey(minip, 20, 5) - 115 / 255.f) < 1e-6f, "MinIP at (20,5): %g", grey(minip, 20, 5));
    CHECK(fabsf(grey(minip, 10, 10) - 1.f) < 1e-6f, "MinIP elsewhere: %g", grey(minip, 10, 10));

    /* Average: along a ray through voxel centres the field is linear
     * between them, so its mean over [0, 31] is the trapezoid rule's. */
    umbra_image *avg = project(v, UMBRA_MODE_AVERAGE, 2);
    for (int c = 0; c < 2; c++) {
        const int i = c ? 20 : 3, k = c ? 5 : 9;
        double sum = 0;
        for (int j = 0; j < N - 1; j++) sum += 0.5 * (umbra_volume_get(v, i, j, k) + umbra_volume_get(v, i, j + 1, k));
        const double want = sum / (N - 1) / 255;
        CHECK(fabs(grey(avg, i, k) - want) < 1e-5, "average at (%d,%d): %g, want %g", i, k, grey(avg, i, k), want);
    }

    /* Oblique MIP against brute force: no pixel exceeds the volume's max,
     * and the brightest point shows at full value somewhere. */
    {
        umbra_tf *tf = ramp();
        umbra_render_options o;
        umbra_render_options_default(&o);
        o.width = o.height = 96;
        o.mode = UMBRA_MODE_MIP;
        o.shadows = UMBRA_SHADOWS_NONE;
        o.azimuth = 33;
        o.elevation = 21;
        umbra_image *img = umbra_image_new(96, 96);
        umbra_renderer *r = umbra_renderer_new();
        CHECK(umbra_render(r, v, tf, &o, img, NULL) == 0, "%s", umbra_error());
        float hi = 0;
        for (int i = 0; i < 96 * 96; i++) hi = fmaxf(hi, img->rgba[4 * i]);
        CHECK(hi <= 1.f && hi > 0.5f, "oblique MIP's brightest pixel %g", hi);
        o.shadows = UMBRA_SHADOWS_HALFANGLE;
        CHECK(umbra_render(r, v, tf, &o, img, NULL) != 0 && strstr(umbra_error(), "--shadows none"),
              "a projection with shadows: %s", umbra_error());
        umbra_image_free(img);
        umbra_renderer_free(r);
        umbra_tf_free(tf);
    }

    umbra_image_free(mip);
    umbra_image_free(mip1);
    umbra_image_free(minip);
    umbra_image_free(avg);
    umbra_volume_free(v);
    umbra_volume_free(inv);
    return check_finish("test_project");
}
