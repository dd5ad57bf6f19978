/* test_tf.c -- transfer functions: piecewise evaluation, ParaView JSON,
 * presets and the opacity correction of DESIGN 2. */
#include "testutil.h"
#include "render/core/classify.h"

static void test_eval(void)
{
    umbra_tf_color_point c[3] = {{0, 0, 0, 0}, {10, 1, 0.5, 0}, {20, 1, 1, 1}};
    umbra_tf_opacity_point o[3] = {{0, 0, 0.5, 0}, {10, 0.8, 0.5, 0}, {20, 0.2, 0.5, 0}};
    umbra_tf *tf = umbra_tf_new(c, 3, o, 3);
    double rgb[3], a;
    umbra_tf_eval(tf, 5, rgb, &a);
    CHECK(fabs(rgb[0] - 0.5) < 1e-12 && fabs(rgb[1] - 0.25) < 1e-12 && rgb[2] == 0, "colour at 5");
    CHECK(fabs(a - 0.4) < 1e-12, "opacity at 5: %g", a);
    umbra_tf_eval(tf, 15, rgb, &a);
    CHECK(fabs(a - 0.5) < 1e-12 && fabs(rgb[2] - 0.5) < 1e-12, "at 15: %g", a);
    umbra_tf_eval(tf, -5, rgb, &a);
    CHECK(a == 0 && rgb[0] == 0, "clamped below");
    umbra_tf_eval(tf, 99, rgb, &a);
    CHECK(fabs(a - 0.2) < 1e-12 && rgb[2] == 1, "clamped above");
    umbra_tf_free(tf);

    /* Midpoint 0.25: the value is half-way a quarter of the way along. */
    umbra_tf_opacity_point m[2] = {{0, 0, 0.25, 0}, {1, 1, 0.5, 0}};
    tf = umbra_tf_new(c, 1, m, 2);
    umbra_tf_eval(tf, 0.25, rgb, &a);
    CHECK(fabs(a - 0.5) < 1e-12, "midpoint: %g", a);
    umbra_tf_free(tf);
    /* Sharpness 1: a step at the midpoint. */
    umbra_tf_opacity_point s[2] = {{0, 0, 0.5, 1}, {1, 1, 0.5, 0}};
    tf = umbra_tf_new(c, 1, s, 2);
    umbra_tf_eval(tf, 0.49, rgb, &a);
    double below = a;
    umbra_tf_eval(tf, 0.51, rgb, &a);
    CHECK(below == 0 && a == 1, "sharpness 1 is a step: %g %g", below, a);
    umbra_tf_free(tf);
}

static void test_json(void)
{
    const char *good = "[{\"Name\":\"test\",\"ColorSpace\":\"RGB\","
                       "\"RGBPoints\":[0,0,0,1, 100,1,0,0],"
                       "\"Points\":[0,0,0.5,0, 50,0.5,0.5,0, 100,1,0.5,0]}]";
    umbra_tf *tf = umbra_tf_parse(good, strlen(good), "good.json");
    CHECK(tf != NULL, "parse: %s", umbra_error());
    if (tf) {
        double rgb[3], a;
        umbra_tf_eval(tf, 25, rgb, &a);
        CHECK(fabs(rgb[0] - 0.25) < 1e-12 && fabs(rgb[2] - 0.75) < 1e-12 && fabs(a - 0.25) < 1e-12, "eval");
        CHECK(!strcmp(tf->name, "test"), "name %s", tf->name);
        umbra_tf_free(tf);
    }
    const char *bad[] = {"[{\"RGBPoints\":[0,0,0]}]", "{\"Points\":[0,0,0.5,0]}", "[{\"RGBPoints\":[0,0,0,\"x\"]}]",
                         "[{\"RGBPoints\":[0,1,1,1],\"Points\":[0,1,0.5]}]", "[1,2", "[]"};
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        umbra_tf *t = umbra_tf_parse(bad[i], strlen(bad[i]), "bad.json");
        CHECK(t == NULL, "bad JSON %zu accepted", i);
        CHECK(strstr(umbra_error(), "bad.json") != NULL, "message names the file: %s", umbra_error());
        umbra_tf_free(t);
    }
}

static void test_presets(void)
{
    const char *required[] = {"gray", "ct-bone", "ct-soft-tissue", "ct-skin", "mr-default", "cloud"};
    for (size_t i = 0; i < sizeof required / sizeof required[0]; i++) {
        umbra_tf *tf = umbra_tf_preset(required[i], NULL);
        CHECK(tf != NULL, "preset %s missing", required[i]);
        umbra_tf_free(tf);
    }
    /* gray follows the data's 1st-99th percentile. */
    int64_t dims[3] = {100, 1, 1};
    umbra_volume *v = umbra_volume_new(UMBRA_FLOAT32, dims);
    for (int i = 0; i < 100; i++) umbra_volume_set(v, i, 0, 0, 1000 + 10 * i);
    umbra_volume_stats(v);
    umbra_tf *tf = umbra_tf_preset("gray", v);
    double rgb[3], a, rgb2[3], a2;
    umbra_tf_eval(tf, v->p01, rgb, &a);
    umbra_tf_eval(tf, v->p99, rgb2, &a2);
    CHECK(a == 0 && rgb[0] == 0 && rgb2[0] == 1 && a2 > 0.5, "gray ramp over p01..p99");
    umbra_tf_free(tf);
    umbra_volume_free(v);
    CHECK(umbra_tf_preset("no-such-preset", NULL) == NULL, "unknown preset");
}

/* DESIGN 2: a = 1 - (1 - a_ref)^(d / d_ref); density mode a = 1 - exp(-S rho d). */
static void test_opacity_correction(void)
{
    int64_t dims[3] = {2, 2, 2};
    umbra_volume *v = umbra_volume_new(UMBRA_FLOAT32, dims);
    v->spacing[0] = 2; v->spacing[1] = 3; v->spacing[2] = 4;   /* d_ref = 2 */
    umbra_volume_stats(v);
    umbra_tf *tf = constant_tf(0.3, 1, 1, 1);
    umbra_render_options o;
    umbra_render_options_default(&o);
    um_lut lut;
    const double ds[] = {0.1, 1, 2, 5};
    for (size_t i = 0; i < 4; i++) {
        um_lut_build(&lut, tf, v, &o, ds[i]);
        um_class c;
        um_lut_lookup(&lut, 0, &c);
        double want = 1 - pow(0.7, ds[i] / 2.0);
        CHECK(fabs(c.alpha - want) < 1e-6, "d=%g: alpha %g want %g", ds[i], c.alpha, want);
        um_lut_free(&lut);
    }
    o.opacity_unit = 0.5;
    um_lut_build(&lut, tf, v, &o, 1.0);
    CHECK(fabs(lut.alpha[0] - (1 - pow(0.7, 2.0))) < 1e-6, "opacity unit 0.5: %g", lut.alpha[0]);
    um_lut_free(&lut);
    o.density_scale = 4;
    um_lut_build(&lut, tf, v, &o, 0.25);
    CHECK(fabs(lut.alpha[0] - (1 - exp(-4 * 0.3 * 0.25))) < 1e-6, "density mode: %g", lut.alpha[0]);
    um_lut_free(&lut);
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

int main(void)
{
    test_eval();
    test_json();
    test_presets();
    test_opacity_correction();
    return check_finish("test_tf");
}
