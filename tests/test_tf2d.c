/* test_tf2d.c -- 2D transfer functions over (value, |grad|): the widgets'
 * opacity and mixing; a ramp with a step whose flat regions a gradient
 * threshold removes in every shadow method; the classification selects
 * exactly the voxels whose central-difference gradient lies in the
 * rectangle; empty-space skipping by the table's projection changes no
 * pixel; a rectangle over every gradient renders as the 1D TF; file
 * errors name the file; bad combinations are refused. */
#define _DEFAULT_SOURCE
#include "testutil.h"
#include "render/core/classify.h"
#include "render/core/sampler.h"
#include "render/core/tf2d_table.h"

#include <stdio.h>
#include <unistd.h>

enum { N = 48 };

/* A gentle ramp along x (0.3 over the box: 0.0064 per voxel) with a step
 * of 0.5 between x = 23 and 24. */
static double ramp_step(double x, double y, double z)
{
    (void)y; (void)z;
    return 0.3 * x / (N - 1) + (x >= N / 2 ? 0.5 : 0.0);
}

/* A ball of value 1 (radius 13 about the centre) in 0, on a ramp of 0.1
 * along z: boundary gradients in every direction. */
static double ball(double x, double y, double z)
{
    const double c = (N - 1) / 2.0, r2 = (x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c);
    return (r2 <= 13.0 * 13.0 ? 1.0 : 0.0) + 0.1 * z / (N - 1);
}

static umbra_tf2d_widget rect(double v0, double v1, double g0, double g1, double a, double r, double g, double b)
{
    umbra_tf2d_widget w;
    memset(&w, 0, sizeof w);
    w.type = UMBRA_TF2D_RECT;
    w.value[0] = v0; w.value[1] = v1;
    w.gradient[0] = g0; w.gradient[1] = g1;
    w.opacity = a;
    w.color[0] = r; w.color[1] = g; w.color[2] = b;
    return w;
}

static void options(umbra_render_options *o, umbra_shadows method)
{
    umbra_render_options_default(o);
    o->width = o->height = 64;
    o->shadows = method;
    o->shading = UMBRA_SHADING_ISOTROPIC;
    o->ambient = 0.3; o->diffuse = 0.7;
    o->have_view_dir = 1;                 /* along +y: the step is a plane seen edge-on */
    o->view_dir[0] = 0; o->view_dir[1] = 1; o->view_dir[2] = 0;
    o->have_light_dir = 1;
    o->light_dir[0] = -1; o->light_dir[1] = 0; o->light_dir[2] = 0.4;
    o->jitter = 0;
}

static double max_alpha(const umbra_image *img, int x0, int x1)
{
    double m = 0;
    for (int y = img->height / 4; y < 3 * img->height / 4; y++)
        for (int x = x0; x < x1; x++) m = fmax(m, pixel(img, x, y)[3]);
    return m;
}

static double max_diff(const umbra_image *a, const umbra_image *b)
{
    double m = 0;
    for (size_t i = 0; i < (size_t)a->width * a->height * 4; i++) m = fmax(m, fabs(a->rgba[i] - b->rgba[i]));
    return m;
}

static void test_eval(void)
{
    umbra_tf2d_widget w[3] = {rect(0, 1, 0.5, INFINITY, 0.5, 1, 0, 0), rect(0.5, 2, 0, 1, 0.75, 0, 0, 1)};
    w[2] = w[0];
    w[2].type = UMBRA_TF2D_TRIANGLE;
    w[2].value[0] = 5; w[2].width = 2; w[2].gradient[0] = 0; w[2].gradient[1] = 4;
    umbra_tf2d *t = umbra_tf2d_new(w, 3);
    CHECK(t != NULL, "new: %s", umbra_error());
    if (!t) return;
    double rgb[3], a;
    umbra_tf2d_eval(t, 0.25, 0.6, rgb, &a);
    CHECK(fabs(a - 0.5) < 1e-12 && rgb[0] == 1 && rgb[2] == 0, "inside one rect: %g (%g %g %g)", a, rgb[0], rgb[1], rgb[2]);
    umbra_tf2d_eval(t, 0.25, 0.4, rgb, &a);
    CHECK(a == 0, "below its gradient range: %g", a);
    umbra_tf2d_eval(t, 0.75, 0.75, rgb, &a);
    const double e0 = -log(0.5), e1 = -log(0.25);
    CHECK(fabs(a - (1 - 0.5 * 0.25)) < 1e-12 && fabs(rgb[0] - e0 / (e0 + e1)) < 1e-12 &&
          fabs(rgb[2] - e1 / (e0 + e1)) < 1e-12, "overlap: extinctions add, colours mix by them: %g (%g, %g)", a,
          rgb[0], rgb[2]);
    umbra_tf2d_eval(t, 5, 2, rgb, &a);
    CHECK(fabs(a - 0.5) < 1e-12, "triangle centre: %g", a);
    umbra_tf2d_eval(t, 5.25, 2, rgb, &a);              /* half-width 0.5 at g = 2 */
    CHECK(fabs(a - 0.25) < 1e-12, "triangle halfway to its side: %g", a);
    umbra_tf2d_eval(t, 5.6, 2, rgb, &a);
    CHECK(a == 0, "outside the triangle: %g", a);
    umbra_tf2d_free(t);
    umbra_tf2d_widget s = rect(0, 1, 0, 1, 1, 1, 1, 1);
    s.soft = 0.25;
    t = umbra_tf2d_new(&s, 1);
    umbra_tf2d_eval(t, 0.125, 0.5, rgb, &a);
    CHECK(fabs(a - 0.5) < 1e-12, "soft edge: half way through the fall-off: %g", a);
    umbra_tf2d_free(t);
}

/* The flat regions vanish, the step stays, in every shadow method. */
static void test_step(void)
{
    umbra_volume *v = make_volume(N, N, N, ramp_step);
    umbra_tf *tf = constant_tf(0.5, 0.9, 0.9, 0.9);
    umbra_tf2d_widget w = rect(-1, 2, 0.05, INFINITY, 0.5, 0.9, 0.9, 0.9);
    umbra_tf2d *t = umbra_tf2d_new(&w, 1);
    const umbra_shadows methods[] = {UMBRA_SHADOWS_NONE, UMBRA_SHADOWS_RAYMARCH, UMBRA_SHADOWS_LIGHTVOLUME,
                                     UMBRA_SHADOWS_HALFANGLE};
    for (int m = 0; m < 4; m++) {
        umbra_render_options o;
        options(&o, methods[m]);
        umbra_image *plain = render(v, tf, &o, NULL);
        o.tf2d = t;
        umbra_stats st;
        umbra_image *img = render(v, tf, &o, &st);
        const double flat_plain = fmin(max_alpha(plain, 8, 24), max_alpha(plain, 40, 56));
        const double flat = fmax(max_alpha(img, 8, 24), max_alpha(img, 40, 56)), step = max_alpha(img, 30, 34);
        printf("%-11s flat alpha %.4f with the 1D TF, %.2g with the 2D TF; the step %.4f (%s code)\n",
               umbra_shadows_name(methods[m]), flat_plain, flat, step, st.simd);
        CHECK(flat_plain > 0.99, "%s: the 1D TF fills the box: %g", umbra_shadows_name(methods[m]), flat_plain);
        CHECK(flat < 1e-6, "%s: the flat regions vanish: %g", umbra_shadows_name(methods[m]), flat);
        CHECK(step > 0.9, "%s: the boundary stays: %g", umbra_shadows_name(methods[m]), step);
        CHECK(!strcmp(st.simd, "scalar"), "%s: the scalar code: %s", umbra_shadows_name(methods[m]), st.simd);
        umbra_image_free(plain);
        umbra_image_free(img);
    }
    umbra_tf2d_free(t);
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

/* At every voxel, the classification is opaque exactly where the
 * central difference's magnitude (computed here in double) lies in the
 * rectangle, but for voxels within one table entry of its edges (the
 * bilinear lookup's blur). */
static void test_select(void)
{
    umbra_volume *v = make_volume(N, N, N, ball);
    umbra_tf *tf = constant_tf(0.5, 1, 1, 1);
    const double g0 = 0.2, v1 = 0.5;           /* the boundary's outer (low-value) voxels */
    umbra_tf2d_widget w = rect(-1, v1, g0, INFINITY, 0.5, 1, 1, 1);
    umbra_tf2d *t = umbra_tf2d_new(&w, 1);
    umbra_render_options o;
    umbra_render_options_default(&o);
    um_lut lut;
    CHECK(um_lut_build(&lut, tf, v, &o, 0.5) == 0 && um_tf2d_table_build(&lut, t, v, &o) == 0, "tables: %s",
          umbra_error());
    um_sampler s;
    um_sampler_init(&s, v);
    const um_tf2d_table *tab = lut.tf2d;
    const double gband = 1.0 / tab->gscale, vband = 1.0 / tab->vscale;
    int64_t want = 0, got = 0, wrong = 0, banded = 0;
    for (int k = 1; k < N - 1; k++)
        for (int j = 1; j < N - 1; j++)
            for (int i = 1; i < N - 1; i++) {
                const double gx = (umbra_volume_get(v, i + 1, j, k) - umbra_volume_get(v, i - 1, j, k)) / 2;
                const double gy = (umbra_volume_get(v, i, j + 1, k) - umbra_volume_get(v, i, j - 1, k)) / 2;
                const double gz = (umbra_volume_get(v, i, j, k + 1) - umbra_volume_get(v, i, j, k - 1)) / 2;
                const double g = sqrt(gx * gx + gy * gy + gz * gz), val = umbra_volume_get(v, i, j, k);
                const int in = g >= g0 && val <= v1;
                const float p[3] = {(float)i, (float)j, (float)k};
                um_class c;
                um_tf2d_class(tab, &s, p, (float)val, lut.d, &c);
                const int opaque = c.sigma > 0.f;
                want += in;
                got += opaque;
                if (fabs(g - g0) <= gband || fabs(val - v1) <= vband) { banded += in != opaque; continue; }
                wrong += in != opaque;
            }
    printf("select: %lld voxels in the rectangle, %lld classified opaque; %lld differ away from its edges, %lld "
           "within a table entry of them\n", (long long)want, (long long)got, (long long)wrong, (long long)banded);
    CHECK(want > 1000 && wrong == 0, "the classification selects the rectangle's voxels: %lld of %lld differ",
          (long long)wrong, (long long)want);
    CHECK(banded <= want / 20, "few edge voxels differ: %lld", (long long)banded);
    /* The projection: every value a voxel shows has 1D extinction. */
    int64_t missed = 0;
    for (int k = 1; k < N - 1; k++)
        for (int j = 1; j < N - 1; j++)
            for (int i = 1; i < N - 1; i++) {
                const float p[3] = {(float)i, (float)j, (float)k}, val = (float)umbra_volume_get(v, i, j, k);
                um_class c;
                um_tf2d_class(tab, &s, p, val, lut.d, &c);
                missed += c.sigma > 0.f && !(um_lut_sigma(&lut, val) > 0.f);
            }
    CHECK(missed == 0, "the 1D projection covers every visible voxel: %lld missed", (long long)missed);
    um_lut_free(&lut);

    /* Empty-space skipping by the projection changes no pixel. */
    umbra_render_options r;
    options(&r, UMBRA_SHADOWS_RAYMARCH);
    r.have_view_dir = 0;
    r.tf2d = t;
    umbra_debug_options noskip;
    memset(&noskip, 0, sizeof noskip);
    noskip.no_empty_skip = 1;
    umbra_image *a = render(v, tf, &r, NULL), *b = render_debug(v, tf, &r, &noskip, NULL);
    CHECK(images_identical(a, b), "skipping by the projection changes the image: max diff %g", max_diff(a, b));
    CHECK(max_alpha(a, 0, 64) > 0.9, "the ball's boundary shows: %g", max_alpha(a, 0, 64));
    umbra_image_free(a);
    umbra_image_free(b);
    umbra_tf2d_free(t);
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

/* A rectangle over every gradient magnitude is a 1D TF: constant, and a
 * tent (soft 0.5) against the 1D tent TF. */
static void test_equals_1d(void)
{
    umbra_volume *v = make_volume(64, 64, 64, blobs);
    const umbra_shadows methods[] = {UMBRA_SHADOWS_NONE, UMBRA_SHADOWS_RAYMARCH, UMBRA_SHADOWS_HALFANGLE};
    umbra_tf *flat = constant_tf(0.05, 0.8, 0.5, 0.3);
    umbra_tf_color_point cp[1] = {{0, 0.8, 0.5, 0.3}};
    umbra_tf_opacity_point op[3] = {{20, 0, 0.5, 0}, {50, 0.3, 0.5, 0}, {80, 0, 0.5, 0}};
    umbra_tf *tent = umbra_tf_new(cp, 1, op, 3);
    umbra_tf2d_widget wf = rect(-1e9, 1e9, 0, INFINITY, 0.05, 0.8, 0.5, 0.3);
    umbra_tf2d_widget wt = rect(20, 80, 0, INFINITY, 0.3, 0.8, 0.5, 0.3);
    wt.soft = 0.5;
    umbra_tf2d *tf2d_flat = umbra_tf2d_new(&wf, 1), *tf2d_tent = umbra_tf2d_new(&wt, 1);
    for (int m = 0; m < 3; m++) {
        umbra_render_options o;
        umbra_render_options_default(&o);
        o.width = o.height = 64;
        o.shadows = methods[m];
        o.jitter = 0;
        umbra_debug_options scalar;
        memset(&scalar, 0, sizeof scalar);
        scalar.simd = UMBRA_SIMD_SCALAR;
        umbra_image *a = render_debug(v, flat, &o, &scalar, NULL);
        o.tf2d = tf2d_flat;
        umbra_image *b = render(v, flat, &o, NULL);
        const double df = max_diff(a, b);
        umbra_image_free(a);
        umbra_image_free(b);
        o.tf2d = NULL;
        a = render_debug(v, tent, &o, &scalar, NULL);
        o.tf2d = tf2d_tent;
        b = render(v, tent, &o, NULL);
        const double dt = max_diff(a, b), e = rel_rmse(b, a);
        printf("%-11s 2D vs 1D TF: constant max |diff| %.2g; tent max |diff| %.2g, rel. RMSE %.2g\n",
               umbra_shadows_name(methods[m]), df, dt, e);
        CHECK(df < 1e-5, "%s: a constant rectangle renders as the constant 1D TF: %g", umbra_shadows_name(methods[m]), df);
        CHECK(dt < 0.003 && e < 0.001, "%s: the tent rectangle renders as the 1D tent: %g, %g",
              umbra_shadows_name(methods[m]), dt, e);
        umbra_image_free(a);
        umbra_image_free(b);
    }
    umbra_tf2d_free(tf2d_flat);
    umbra_tf2d_free(tf2d_tent);
    umbra_tf_free(flat);
    umbra_tf_free(tent);
    umbra_volume_free(v);
}

/* A file's parse error: one message naming the file. */
static void expect_error(const char *text, const char *word)
{
    char path[] = "/tmp/umbra_tf2d_XXXXXX.json";
    int fd = mkstemps(path, 5);
    FILE *f = fd >= 0 ? fdopen(fd, "w") : NULL;
    if (f) { fputs(text, f); fclose(f); }
    umbra_tf2d *t = umbra_tf2d_load(path);
    const char *e = umbra_error();
    CHECK(!t && strstr(e, path) && strstr(e, word) && !strchr(e, '\n'), "%s: '%s'", text, e);
    umbra_tf2d_free(t);
    unlink(path);
}

static void test_errors(void)
{
    umbra_tf2d *t = umbra_tf2d_load("/nonexistent/tf2d.json");
    CHECK(!t && strstr(umbra_error(), "/nonexistent/tf2d.json"), "missing file: %s", umbra_error());
    expect_error("{\"tf2d\": [", "not valid JSON");
    expect_error("{\"tf\": []}", "\"tf2d\"");
    expect_error("{\"tf2d\": []}", "empty");
    expect_error("{\"tf2d\": [{\"type\": \"rect\", \"value\": [0, 1], \"color\": [1, 1, 1], \"opacity\": -0.5}]}",
                 "opacity");
    expect_error("{\"tf2d\": [{\"type\": \"rect\", \"value\": [1, 0], \"color\": [1, 1, 1], \"opacity\": 0.5}]}",
                 "inverted");
    expect_error("{\"tf2d\": [{\"type\": \"rect\", \"value\": [0, 1], \"gradient\": [2, 1], \"color\": [1, 1, 1], "
                 "\"opacity\": 0.5}]}", "gradient range");
    expect_error("{\"tf2d\": [{\"type\": \"rect\", \"value\": [0, 1], \"opacity\": 0.5}]}", "no \"color\"");
    expect_error("{\"tf2d\": [{\"type\": \"triangle\", \"value\": 1, \"color\": [1, 1, 1], \"opacity\": 0.5}]}",
                 "no \"width\"");
    expect_error("{\"tf2d\": [{\"type\": \"disc\", \"color\": [1, 1, 1], \"opacity\": 0.5}]}", "unknown type");
    const char *good = "{\"tf2d\": [{\"type\": \"rect\", \"value\": [0, 1], \"gradient\": [0.5, \"inf\"], "
                       "\"color\": [1, 0, 0], \"opacity\": 0.5, \"soft\": 0.1},"
                       "{\"type\": \"triangle\", \"value\": 2, \"width\": 1, \"gradient_max\": 3, \"color\": [0, 1, 0], "
                       "\"opacity\": 1}]}";
    t = umbra_tf2d_parse(good, strlen(good), "good");
    CHECK(t && t->n == 2 && t->w[0].gradient[1] == INFINITY && t->w[0].soft == 0.1 &&
          t->w[1].type == UMBRA_TF2D_TRIANGLE && t->w[1].gradient[1] == 3 && t->w[1].width == 1,
          "a good file parses: %s", t ? "" : umbra_error());

    /* Refusals, one sentence each. */
    umbra_volume *v = make_volume(16, 16, 16, blobs);
    umbra_tf *tf = constant_tf(0.5, 1, 1, 1);
    umbra_image *img = umbra_image_new(16, 16);
    umbra_renderer *r = umbra_renderer_new();
    umbra_render_options o;
    umbra_render_options_default(&o);
    o.width = o.height = 16;
    o.tf2d = t;
    o.shadows = UMBRA_SHADOWS_NONE;
    o.mode = UMBRA_MODE_MIP;
    CHECK(umbra_render(r, v, tf, &o, img, NULL) && strstr(umbra_error(), "--mode mip"), "mip: %s", umbra_error());
    o.mode = UMBRA_MODE_COMPOSITE;
    o.labels = v;
    CHECK(umbra_render(r, v, tf, &o, img, NULL) && strstr(umbra_error(), "label maps"), "labels: %s", umbra_error());
    o.labels = NULL;
    o.classify = UMBRA_CLASSIFY_PREINTEGRATED;
    CHECK(umbra_render(r, v, tf, &o, img, NULL) && strstr(umbra_error(), "classify post"), "preintegrated: %s",
          umbra_error());
    o.classify = UMBRA_CLASSIFY_POST;
    o.chromatic = 1;
    CHECK(umbra_render(r, v, tf, &o, img, NULL) && strstr(umbra_error(), "chromatic"), "chromatic: %s", umbra_error());
    o.chromatic = 0;
    CHECK(umbra_render(r, v, tf, &o, img, NULL) == 0, "composite renders: %s", umbra_error());
    umbra_renderer_free(r);
    umbra_image_free(img);
    umbra_tf_free(tf);
    umbra_volume_free(v);
    umbra_tf2d_free(t);
}

int main(void)
{
    test_eval();
    test_step();
    test_select();
    test_equals_1d();
    test_errors();
    return check_finish("test_tf2d");
}
