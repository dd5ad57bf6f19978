/* test_gradient_opacity.c -- opacity modulated by gradient magnitude: a
 * ramp volume with one sharp step, a TF of constant opacity and a gradient
 * opacity of 0 below a threshold and 1 above. The flat (ramp) regions
 * vanish, the step stays; every shadow method attenuates the light by the
 * same modulated opacity (they agree with raymarch); a 3D Slicer .vp with
 * a gradient opacity is applied. */
#define _DEFAULT_SOURCE
#include "testutil.h"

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

static const umbra_tf_gradient_point gop[2] = {{0.02, 0.0}, {0.05, 1.0}};

static void options(umbra_render_options *o, umbra_shadows method)
{
    umbra_render_options_default(o);
    o->width = o->height = 64;
    o->shadows = method;
    o->shading = UMBRA_SHADING_ISOTROPIC;
    o->ambient = 0.3; o->diffuse = 0.7;
    o->have_view_dir = 1;                 /* along +y: the step is a plane seen edge-on */
    o->view_dir[0] = 0; o->view_dir[1] = 1; o->view_dir[2] = 0;
    o->have_light_dir = 1;                /* the light from the -x side, through the flat part */
    o->light_dir[0] = -1; o->light_dir[1] = 0; o->light_dir[2] = 0.4;
    o->jitter = 0;
}

/* Largest alpha over the image columns [x0, x1) of the middle rows. */
static double max_alpha(const umbra_image *img, int x0, int x1)
{
    double m = 0;
    for (int y = img->height / 4; y < 3 * img->height / 4; y++)
        for (int x = x0; x < x1; x++) m = fmax(m, pixel(img, x, y)[3]);
    return m;
}

/* Mean red of the middle rows' step columns (the brightest column of each row). */
static double step_red(const umbra_image *img)
{
    double s = 0;
    int n = 0;
    for (int y = img->height / 4; y < 3 * img->height / 4; y++) {
        double m = 0;
        for (int x = img->width / 2 - 4; x < img->width / 2 + 4; x++) m = fmax(m, pixel(img, x, y)[0]);
        s += m;
        n++;
    }
    return s / n;
}

static void test_tf_api(void)
{
    umbra_tf *tf = constant_tf(0.5, 0.9, 0.9, 0.9);
    CHECK(tf->ngradient == 0 && umbra_tf_gradient_eval(tf, 3.0) == 1.0, "no gradient opacity: multiplier 1");
    umbra_tf_gradient_point unsorted[3] = {{1.0, 2.0}, {0.0, 0.0}, {0.5, 0.5}};
    CHECK(umbra_tf_set_gradient_opacity(tf, unsorted, 3) == 0, "set: %s", umbra_error());
    CHECK(tf->ngradient == 3 && tf->gradient[0].g == 0.0 && tf->gradient[2].g == 1.0 && tf->gradient[2].a == 1.0,
          "sorted and clamped");
    CHECK(fabs(umbra_tf_gradient_eval(tf, 0.25) - 0.25) < 1e-12, "linear between points: %g",
          umbra_tf_gradient_eval(tf, 0.25));
    CHECK(umbra_tf_gradient_eval(tf, 9.0) == 1.0 && umbra_tf_gradient_eval(tf, -1.0) == 0.0, "end points beyond");
    CHECK(umbra_tf_set_gradient_opacity(tf, NULL, 0) == 0 && tf->ngradient == 0, "removed");
    umbra_tf_free(tf);
}

static void test_step(void)
{
    umbra_volume *v = make_volume(N, N, N, ramp_step);
    umbra_tf *plain = constant_tf(0.5, 0.9, 0.9, 0.9), *tf = constant_tf(0.5, 0.9, 0.9, 0.9);
    umbra_tf_set_gradient_opacity(tf, gop, 2);
    umbra_render_options o;
    /* The flat regions: columns well away from the step (x within 8.5
     * world units of the faces and 7 of the step... by the camera's scale
     * of sqrt(3) 47 / 64 = 1.27 world units per pixel). */
    const int a0 = 8, a1 = 24, b0 = 40, b1 = 56;
    options(&o, UMBRA_SHADOWS_NONE);
    umbra_image *without = render(v, plain, &o, NULL), *with = render(v, tf, &o, NULL);
    double flat_without = fmin(max_alpha(without, a0, a1), max_alpha(without, b0, b1));
    double flat_with = fmax(max_alpha(with, a0, a1), max_alpha(with, b0, b1));
    double step_with = max_alpha(with, 30, 34);
    printf("flat regions: alpha %.4f without gradient opacity, %.2g with; the step %.4f\n", flat_without, flat_with,
           step_with);
    CHECK(flat_without > 0.99, "without gradient opacity the box is opaque: %g", flat_without);
    CHECK(flat_with < 1e-3, "the flat regions vanish: alpha %g", flat_with);
    CHECK(step_with > 0.9, "the step stays: alpha %g", step_with);
    umbra_image_free(without);
    umbra_image_free(with);

    /* Light passes the flat part unattenuated in every method: each agrees
     * with raymarch; preintegrated classification too. */
    options(&o, UMBRA_SHADOWS_RAYMARCH);
    umbra_image *ref = render(v, tf, &o, NULL);
    options(&o, UMBRA_SHADOWS_NONE);
    umbra_image *unlit = render(v, tf, &o, NULL);
    double red_ref = step_red(ref), red_none = step_red(unlit);
    printf("step brightness: raymarch %.4f, no shadows %.4f\n", red_ref, red_none);
    CHECK(red_ref > 0.5 * red_none, "raymarch: the flat part casts no shadow on the step (%g vs %g)", red_ref, red_none);
    const umbra_shadows others[] = {UMBRA_SHADOWS_LIGHTVOLUME, UMBRA_SHADOWS_HALFANGLE};
    const double tol[] = {0.08, 0.08};   /* as test_shadows' opaque cube over a floor; 0.050 and 0.066 here */
    for (int m = 0; m < 2; m++) {
        options(&o, others[m]);
        umbra_image *img = render(v, tf, &o, NULL);
        double e = rel_rmse(img, ref), red = step_red(img);
        printf("%-11s vs raymarch: rel. RMSE %.4f, step brightness %.4f\n", umbra_shadows_name(others[m]), e, red);
        CHECK(e < tol[m], "%s disagrees with raymarch: %g", umbra_shadows_name(others[m]), e);
        umbra_image_free(img);
    }
    options(&o, UMBRA_SHADOWS_RAYMARCH);
    o.classify = UMBRA_CLASSIFY_PREINTEGRATED;
    umbra_image *pre = render(v, tf, &o, NULL);
    double e = rel_rmse(pre, ref);
    printf("preintegrated vs post: rel. RMSE %.4f, flat alpha %.2g\n", e, fmax(max_alpha(pre, a0, a1), max_alpha(pre, b0, b1)));
    CHECK(e < 0.05 && fmax(max_alpha(pre, a0, a1), max_alpha(pre, b0, b1)) < 1e-3, "preintegrated: %g", e);
    umbra_image_free(pre);

    /* A 3D Slicer .vp with the same gradient opacity gives the same image. */
    options(&o, UMBRA_SHADOWS_RAYMARCH);
    char path[] = "/tmp/umbra_gradop_XXXXXX.vp";
    int fd = mkstemps(path, 3);
    CHECK(fd >= 0, "temporary file");
    if (fd >= 0) {
        FILE *f = fdopen(fd, "w");
        fprintf(f, "1\n1\n0.3\n0.7\n0\n1\n4 0 0.5 1 0.5\n4 0.02 0 0.05 1\n8 0 0.9 0.9 0.9 1 0.9 0.9 0.9\n");
        fclose(f);
        umbra_tf *vp = umbra_tf_load(path);
        CHECK(vp && vp->ngradient == 2 && vp->ignored_gradient == 0, "the .vp's gradient opacity is applied (%s)",
              vp ? "" : umbra_error());
        if (vp) {
            umbra_image *img = render(v, vp, &o, NULL);
            double d = rel_rmse(img, ref);
            printf(".vp vs the TF from points: rel. RMSE %.2g\n", d);
            CHECK(d < 1e-3, ".vp renders as its points: %g", d);
            umbra_image_free(img);
        }
        umbra_tf_free(vp);
        /* The CLI applies it: no warning that the gradient opacity is not
         * applied; --gradient-opacity parses. */
        char nrrd[] = "/tmp/umbra_gradop_XXXXXX.nrrd", cmd[1024], err[4096] = "";
        int nfd = mkstemps(nrrd, 5);
        CHECK(nfd >= 0 && umbra_volume_save_nrrd(v, nrrd) == 0, "write the volume: %s", umbra_error());
        if (nfd >= 0) close(nfd);
        const char *extra[2] = {"", "--gradient-opacity 0.02,0,0.05,1"};
        for (int k = 0; k < 2; k++) {
            snprintf(cmd, sizeof cmd, "'%s' render '%s' -o '%s.png' --tf '%s' --size 32x32 %s 2>&1 >/dev/null",
                     UMBRA_TOOL, nrrd, nrrd, path, extra[k]);
            FILE *pp = popen(cmd, "r");
            size_t got = pp ? fread(err, 1, sizeof err - 1, pp) : 0;
            err[got] = 0;
            CHECK(pp && pclose(pp) == 0 && !strstr(err, "gradient opacity"), "the CLI fails or warns: %s", err);
        }
        snprintf(cmd, sizeof cmd, "'%s' render '%s' -o /dev/null.png --size 8x8 --gradient-opacity 0,0,1 2>&1", UMBRA_TOOL, nrrd);
        FILE *pp = popen(cmd, "r");
        size_t got = pp ? fread(err, 1, sizeof err - 1, pp) : 0;
        err[got] = 0;
        CHECK(pp && pclose(pp) != 0 && strstr(err, "pairs"), "odd --gradient-opacity refused: %s", err);
        snprintf(cmd, sizeof cmd, "%s.png", nrrd);
        unlink(cmd);
        unlink(nrrd);
        unlink(path);
    }
    umbra_image_free(ref);
    umbra_image_free(unlit);
    umbra_tf_free(tf);
    umbra_tf_free(plain);
    umbra_volume_free(v);
}

int main(void)
{
    test_tf_api();
    test_step();
    return check_finish("test_gradient_opacity");
}
