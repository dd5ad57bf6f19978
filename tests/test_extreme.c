/* test_extreme.c -- the renderers on inputs at the edges of what the
 * library accepts: voxel spacings from float denormals (1e-45) to 1e30,
 * anisotropic mixes, extreme cameras, steps and light directions. Each
 * render must either give a finite image or return -1 with a message;
 * never crash or reach undefined behaviour (run it in the sanitizer builds,
 * clang's with -fsanitize=float-cast-overflow). */
#include "testutil.h"

#include <float.h>

static int finite_image(const umbra_image *img)
{
    size_t n = (size_t)img->width * img->height * 4;
    for (size_t i = 0; i < n; i++)
        if (!isfinite(img->rgba[i])) return 0;
    return 1;
}

/* Render; 1 for a finite image, 0 for a refusal with a message, and a
 * failed check for anything else. */
static int try_render(umbra_renderer *r, const umbra_volume *v, const umbra_tf *tf, const umbra_render_options *o,
                      const char *what)
{
    umbra_image *img = umbra_image_new(o->width, o->height);
    if (!img) { fprintf(stderr, "out of memory\n"); exit(2); }
    int rc = umbra_render(r, v, tf, o, img, NULL);
    int ok = -1;
    if (rc == 0) {
        ok = finite_image(img);
        CHECK(ok, "%s: the image has non-finite pixels", what);
        ok = 1;
    } else {
        const char *msg = umbra_error();
        CHECK(rc == -1 && msg && *msg, "%s: failed (%d) without a message", what, rc);
        ok = 0;
    }
    umbra_image_free(img);
    return ok;
}

static const umbra_simd_level levels[] = {UMBRA_SIMD_SCALAR, UMBRA_SIMD_AVX2, UMBRA_SIMD_AVX512};

/* Every shadow method, shading mode and vector width on one volume and
 * camera; returns how many rendered (the rest refused). */
static int all_methods(const umbra_volume *v, const umbra_tf *tf, const umbra_render_options *base, const char *what)
{
    umbra_renderer *r = umbra_renderer_new();
    int rendered = 0;
    for (int m = 0; m < 4; m++)
        for (int s = 0; s < 4; s++)
            for (int l = 0; l < 3; l++) {
                umbra_render_options o = *base;
                o.shadows = (umbra_shadows)m;
                o.shading = (umbra_shading)s;
                const umbra_debug_options d = {levels[l], 0};
                if (umbra_renderer_set_debug(r, &d)) exit(2);
                if (o.shadows == UMBRA_SHADOWS_RAYMARCH && o.step < 0.1) continue;   /* too slow, nothing new */
                char name[256];
                snprintf(name, sizeof name, "%s, %s, %s, %s", what, umbra_shadows_name(o.shadows),
                         umbra_shading_name(o.shading), umbra_simd_level_name(d.simd));
                rendered += try_render(r, v, tf, &o, name) == 1;
            }
    umbra_renderer_free(r);
    return rendered;
}

static umbra_volume *small_blobs(void)
{
    int64_t dims[3] = {13, 11, 9};
    umbra_volume *v = umbra_volume_new(UMBRA_UINT8, dims);
    if (!v) exit(2);
    for (int k = 0; k < 9; k++)
        for (int j = 0; j < 11; j++)
            for (int i = 0; i < 13; i++) {
                double d2 = (i - 6) * (i - 6) + (j - 5) * (j - 5) + (k - 4) * (k - 4);
                umbra_volume_set(v, i, j, k, 250 * exp(-d2 / 12.0));
            }
    umbra_volume_stats(v);
    return v;
}

static void base_options(umbra_render_options *o)
{
    umbra_render_options_default(o);
    o->width = 24;
    o->height = 20;
    o->threads = 2;
    o->view_dir[0] = 0.3; o->view_dir[1] = 1; o->view_dir[2] = -0.2;
    o->have_view_dir = 1;
}

/* Isotropic spacings from a float denormal to 1e30: the image is
 * independent of the scale (opacity unit: the min spacing), so every
 * spacing that renders gives the image of spacing 1 -- or a refusal. */
static void test_spacing_scales(void)
{
    umbra_volume *v = small_blobs();
    umbra_tf *tf = ramp_tf(20, 250, 0.8, 0.9, 0.7, 0.5);
    umbra_render_options o;
    base_options(&o);
    const double sp[] = {1e-45, 1.4e-45, 3e-45, 1e-40, 1e-38, 1e-30, 1e-20, 1e-5, 1, 1e5, 1e20, 1e30, 1e38,
                         1e200, 1e300, DBL_MAX, 5e-324, 1e-310};
    for (size_t i = 0; i < sizeof sp / sizeof sp[0]; i++) {
        for (int a = 0; a < 3; a++) v->spacing[a] = sp[i];
        char what[64];
        snprintf(what, sizeof what, "spacing %g", sp[i]);
        int n = all_methods(v, tf, &o, what);
        printf("%-20s %2d of 48 rendered\n", what, n);
        if (sp[i] >= 1e-20 && sp[i] <= 1e20) CHECK(n == 48, "%s: only %d of 48 renders worked", what, n);
    }
    /* Rendered at another scale, the image is the same up to rounding
     * (isotropic shading: Phong's gradient magnitudes, in data units per
     * world unit, are squared in float and over- or underflow at these
     * scales, so its normals are lost there). */
    const double same[] = {1e-30, 1e-20, 1e20, 1e30};
    o.shading = UMBRA_SHADING_ISOTROPIC;
    for (int m = 0; m < 4; m++) {
        o.shadows = (umbra_shadows)m;
        for (int a = 0; a < 3; a++) v->spacing[a] = 1;
        umbra_image *ref = render(v, tf, &o, NULL);
        for (size_t i = 0; i < sizeof same / sizeof same[0]; i++) {
            for (int a = 0; a < 3; a++) v->spacing[a] = same[i];
            umbra_image *img = render(v, tf, &o, NULL);
            double d = rel_rmse(img, ref);
            CHECK(d < 1e-3, "%s, spacing %g: %g relative RMSE from the image at spacing 1", umbra_shadows_name(o.shadows),
                  same[i], d);
            umbra_image_free(img);
        }
        umbra_image_free(ref);
    }
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

/* Anisotropic mixes: refused where a ray would need absurdly many samples. */
static void test_spacing_anisotropic(void)
{
    umbra_volume *v = small_blobs();
    umbra_tf *tf = ramp_tf(20, 250, 0.8, 0.9, 0.7, 0.5);
    umbra_render_options o;
    base_options(&o);
    const double sp[][3] = {{1e-30, 1, 1}, {1, 1e-30, 1}, {1, 1, 1e-45}, {1e30, 1, 1}, {1, 1e-38, 1e38},
                            {1e-20, 1e20, 1}, {1e-3, 1, 1}, {1, 1, 40}, {1e-45, 1e-45, 1e-44}};
    for (size_t i = 0; i < sizeof sp / sizeof sp[0]; i++) {
        for (int a = 0; a < 3; a++) v->spacing[a] = sp[i][a];
        char what[96];
        snprintf(what, sizeof what, "spacing %g,%g,%g", sp[i][0], sp[i][1], sp[i][2]);
        o.shadows = UMBRA_SHADOWS_NONE;
        int n = all_methods(v, tf, &o, what);
        printf("%-32s %2d of 48 rendered\n", what, n);
    }
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

/* Cameras, light directions, steps and origins at their extremes. */
static void test_extreme_views(void)
{
    umbra_volume *v = small_blobs();
    umbra_tf *tf = ramp_tf(20, 250, 0.8, 0.9, 0.7, 0.5);
    typedef struct { const char *what; double zoom, parallel_scale, fov, step, pan, origin, light_dir[3], opacity_unit; } setup;
    const setup cases[] = {
        {"zoom 1e-300", 1e-300, 0, 0, 0.5, 0, 0, {0, 0, 0}, 0},
        {"zoom 1e-12", 1e-12, 0, 0, 0.5, 0, 0, {0, 0, 0}, 0},
        {"zoom 1e300", 1e300, 0, 0, 0.5, 0, 0, {0, 0, 0}, 0},
        {"zoom 1e-12 perspective", 1e-12, 0, 30, 0.5, 0, 0, {0, 0, 0}, 0},
        {"zoom 1e300 perspective", 1e300, 0, 60, 0.5, 0, 0, {0, 0, 0}, 0},
        {"perspective fov 1e-300", 1, 0, 1e-300, 0.5, 0, 0, {0, 0, 0}, 0},
        {"perspective fov 179.9999", 1, 0, 179.9999, 0.5, 0, 0, {0, 0, 0}, 0},
        {"parallel scale 1e300", 1, 1e300, 0, 0.5, 0, 0, {0, 0, 0}, 0},
        {"parallel scale 1e-300", 1, 1e-300, 0, 0.5, 0, 0, {0, 0, 0}, 0},
        {"parallel scale DBL_MAX", 1, DBL_MAX, 0, 0.5, 0, 0, {0, 0, 0}, 0},
        {"pan 1e300", 1, 0, 0, 0.5, 1e300, 0, {0, 0, 0}, 0},
        {"pan 1e6 perspective", 1, 0, 40, 0.5, 1e6, 0, {0, 0, 0}, 0},
        {"step 0.001", 1, 0, 0, 0.001, 0, 0, {0, 0, 0}, 0},
        {"step 1e6", 1, 0, 0, 1e6, 0, 0, {0, 0, 0}, 0},
        {"origin 1e300", 1, 0, 0, 0.5, 0, 1e300, {0, 0, 0}, 0},
        {"origin -1e30", 1, 0, 0, 0.5, 0, -1e30, {0, 0, 0}, 0},
        {"origin 1e12", 1, 0, 0, 0.5, 0, 1e12, {0, 0, 0}, 0},
        {"light along x", 1, 0, 0, 0.5, 0, 0, {1, 0, 0}, 0},
        {"light along -view", 1, 0, 0, 0.5, 0, 0, {-0.3, -1, 0.2}, 0},
        {"light along view", 1, 0, 0, 0.5, 0, 0, {0.3, 1, -0.2}, 0},
        {"light 1e-300", 1, 0, 0, 0.5, 0, 0, {1e-300, 0, 1e-300}, 0},
        {"light 1e300", 1, 0, 0, 0.5, 0, 0, {1e300, 1e300, 1e300}, 0},
        {"light denormal", 1, 0, 0, 0.5, 0, 0, {5e-324, 0, 0}, 0},
        {"opacity unit 1e-300", 1, 0, 0, 0.5, 0, 0, {0, 0, 0}, 1e-300},
        {"opacity unit 1e300", 1, 0, 0, 0.5, 0, 0, {0, 0, 0}, 1e300},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const setup *c = &cases[i];
        umbra_render_options o;
        base_options(&o);
        o.zoom = c->zoom;
        o.parallel_scale = c->parallel_scale;
        o.perspective_fov = c->fov;
        o.step = c->step;
        o.pan[0] = o.pan[1] = c->pan;
        o.opacity_unit = c->opacity_unit;
        for (int a = 0; a < 3; a++) v->origin[a] = c->origin;
        if (c->light_dir[0] != 0 || c->light_dir[1] != 0 || c->light_dir[2] != 0) {
            o.have_light_dir = 1;
            memcpy(o.light_dir, c->light_dir, sizeof o.light_dir);
        }
        int n = all_methods(v, tf, &o, c->what);
        printf("%-28s %2d of 48 rendered\n", c->what, n);
    }
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

/* The physical mode's density scale at its extremes, with tiny and big
 * spacings. */
static void test_density_scale(void)
{
    umbra_volume *v = small_blobs();
    umbra_tf *tf = ramp_tf(20, 250, 0.8, 0.9, 0.7, 0.5);
    const double scales[] = {1e-300, 1e300, DBL_MAX};
    const double sp[] = {1e-30, 1, 1e30};
    for (size_t i = 0; i < 3; i++)
        for (size_t j = 0; j < 3; j++) {
            umbra_render_options o;
            base_options(&o);
            o.density_scale = scales[i];
            for (int a = 0; a < 3; a++) v->spacing[a] = sp[j];
            char what[96];
            snprintf(what, sizeof what, "density scale %g, spacing %g", scales[i], sp[j]);
            int n = all_methods(v, tf, &o, what);
            printf("%-40s %2d of 48 rendered\n", what, n);
        }
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

/* Tiny images and one-voxel-thick volumes. */
static void test_small_shapes(void)
{
    umbra_tf *tf = ramp_tf(0, 1, 0.8, 0.9, 0.7, 0.5);
    const int64_t shapes[][3] = {{1, 1, 1}, {1, 5, 5}, {2, 1, 1}, {1, 1, 7}};
    for (size_t i = 0; i < sizeof shapes / sizeof shapes[0]; i++) {
        umbra_volume *v = umbra_volume_new(UMBRA_FLOAT32, shapes[i]);
        for (int64_t n = 0; n < umbra_volume_count(v); n++) ((float *)v->data)[n] = 0.7f;
        umbra_volume_stats(v);
        umbra_render_options o;
        base_options(&o);
        o.width = 1;
        o.height = 3;
        char what[96];
        snprintf(what, sizeof what, "dims %lldx%lldx%lld", (long long)shapes[i][0], (long long)shapes[i][1],
                 (long long)shapes[i][2]);
        all_methods(v, tf, &o, what);
        for (int a = 0; a < 3; a++) v->spacing[a] = 1e-45;
        all_methods(v, tf, &o, what);
        umbra_volume_free(v);
    }
    umbra_tf_free(tf);
}

int main(void)
{
    setvbuf(stdout, NULL, _IOLBF, 0);
    test_spacing_scales();
    test_spacing_anisotropic();
    test_extreme_views();
    test_density_scale();
    test_small_shapes();
    return check_finish("test_extreme");
}
