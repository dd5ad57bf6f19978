/* test_jitter.c -- wood-grain rings (issue #22): jittered ray starts and
 * pre-integrated classification against post-classification, on a smooth
 * phantom with an opaque TF, measured against a fine-step reference.
 *
 * The phantom: a sphere, f = 24 - r voxels from the centre of a 64^3
 * volume, a TF whose opacity and colour ramp over f = 0..3 (red to white,
 * opaque from 3 on), Phong shading, no shadows, seen along +y: the box
 * face is perpendicular to the rays, so without jitter every ray's samples
 * lie on the same planes y = const and the surface's crossings of them are
 * concentric contour rings around the sphere's centre.
 *
 * Ring energy: the image's luminance error against the reference,
 * averaged over annuli around the sphere's centre (bins of half a pixel
 * of radius, from 0.15 to 0.9 of the disc's radius): rings are coherent
 * along the annuli and survive the average, noise does not. Its
 * high-pass (the profile minus its moving average over 21 bins, 10.5
 * pixels) squared and averaged over the bins, times 1e6: the power of
 * the error's radial high frequencies.
 *
 * `test_jitter --table` prints every step x method (RMSE, ring energy)
 * for docs/NOTES.md; the test asserts the claims with a margin. */
#include "testutil.h"

#include <stdio.h>

enum { SIZE = 160, N = 64 };
static const double CENTRE = 31.5, RADIUS = 24.0;

static double sphere(double x, double y, double z)
{
    double dx = x - CENTRE, dy = y - CENTRE, dz = z - CENTRE;
    return RADIUS - sqrt(dx * dx + dy * dy + dz * dz);
}

static umbra_tf *opaque_tf(void)
{
    umbra_tf_color_point c[2] = {{0, 1, 0.25, 0.1}, {3, 1, 1, 1}};
    umbra_tf_opacity_point o[3] = {{0, 0, 0.5, 0}, {3, 1, 0.5, 0}, {30, 1, 0.5, 0}};
    return umbra_tf_new(c, 2, o, 3);
}

static void options(umbra_render_options *o, double step, int jitter, umbra_classify classify)
{
    umbra_render_options_default(o);
    o->width = o->height = SIZE;
    o->shadows = UMBRA_SHADOWS_NONE;
    o->step = step;
    o->jitter = jitter;
    o->classify = classify;
    /* No early termination: its cut at 0.99 drops what is left of a ray
     * after the sample that crosses it, up to 1% of a pixel, and how much
     * depends on where the samples fall, so it makes rings of its own
     * (RMSE 0.007-0.01, ring energy 0.7-1 at every step and method). */
    o->ert_threshold = 1;
}

static double luminance(const umbra_image *img, int x, int y)
{
    const float *p = pixel(img, x, y);
    return (p[0] + p[1] + p[2]) / 3.0;
}

/* The sphere's centre and radius in the image, from its silhouette. */
static void disc_of(const umbra_image *ref, double *cx, double *cy, double *rad)
{
    double sx = 0, sy = 0, n = 0;
    for (int y = 0; y < ref->height; y++)
        for (int x = 0; x < ref->width; x++)
            if (pixel(ref, x, y)[3] > 0.5f) { sx += x; sy += y; n++; }
    *cx = sx / n;
    *cy = sy / n;
    *rad = sqrt(n / M_PI);
}

static double ring_energy(const umbra_image *img, const umbra_image *ref)
{
    double cx, cy, rad;
    disc_of(ref, &cx, &cy, &rad);
    enum { MAXB = 512, HALF = 10 };
    double sum[MAXB] = {0}, cnt[MAXB] = {0}, prof[MAXB];
    const double r0 = 0.15 * rad, r1 = 0.9 * rad;
    for (int y = 0; y < img->height; y++)
        for (int x = 0; x < img->width; x++) {
            const double r = hypot(x - cx, y - cy);
            if (r < r0 || r >= r1) continue;
            const int b = (int)((r - r0) * 2);
            if (b >= MAXB) continue;
            sum[b] += luminance(img, x, y) - luminance(ref, x, y);
            cnt[b]++;
        }
    int nb = (int)((r1 - r0) * 2);
    if (nb > MAXB) nb = MAXB;
    for (int b = 0; b < nb; b++) prof[b] = cnt[b] > 0 ? sum[b] / cnt[b] : 0;
    double e = 0;
    int ne = 0;
    for (int b = HALF; b + HALF < nb; b++) {
        double ma = 0;
        for (int k = -HALF; k <= HALF; k++) ma += prof[b + k];
        ma /= 2 * HALF + 1;
        e += (prof[b] - ma) * (prof[b] - ma);
        ne++;
    }
    return ne ? 1e6 * e / ne : 0;
}

typedef struct { double rmse, ring; } score;

static score measure(const umbra_volume *v, const umbra_tf *tf, const umbra_image *ref, double step, int jitter,
                     umbra_classify classify)
{
    umbra_render_options o;
    options(&o, step, jitter, classify);
    umbra_image *img = render(v, tf, &o, NULL);
    score s = {rel_rmse(img, ref), ring_energy(img, ref)};
    umbra_image_free(img);
    return s;
}

/* Half-angle slicing's reference for a light elevation: its own method
 * at step 0.05, post-classified (at that step pre-integration is 0.2%
 * from it, the 2D table's resolution: test_halfangle_preint). */
static umbra_image *halfangle_ref(const umbra_volume *v, const umbra_tf *tf, double light_elevation)
{
    umbra_render_options o;
    options(&o, 0.05, 0, UMBRA_CLASSIFY_POST);
    o.shadows = UMBRA_SHADOWS_HALFANGLE;
    o.light_elevation = light_elevation;
    return render(v, tf, &o, NULL);
}

/* Half-angle slicing's rings at a step, against ref (halfangle_ref), with
 * the jitter (its eye samples lie where the ray caster's do, jittered
 * alike). */
static score halfangle_score(const umbra_volume *v, const umbra_tf *tf, const umbra_image *ref, double step,
                             double light_elevation, umbra_classify classify)
{
    umbra_render_options o;
    options(&o, step, 1, classify);
    o.shadows = UMBRA_SHADOWS_HALFANGLE;
    o.light_elevation = light_elevation;
    umbra_image *img = render(v, tf, &o, NULL);
    score s = {rel_rmse(img, ref), ring_energy(img, ref)};
    umbra_image_free(img);
    return s;
}

static score halfangle_rings(const umbra_volume *v, const umbra_tf *tf, double step, double light_elevation)
{
    umbra_image *ref = halfangle_ref(v, tf, light_elevation);
    score s = halfangle_score(v, tf, ref, step, light_elevation, UMBRA_CLASSIFY_POST);
    umbra_image_free(ref);
    return s;
}

/* The half-angle rows of --table: post and preintegrated at each step,
 * the light 45 degrees above the view and at the viewer. */
static void print_halfangle_table(const umbra_volume *v, const umbra_tf *tf, const double *steps, int nsteps)
{
    const double elev[2] = {45, 0};
    printf("\n| halfangle step | post, light 45 | preint, light 45 | post, light at viewer | preint, light at viewer |\n");
    printf("| --- | --- | --- | --- | --- |\n");
    umbra_image *ref[2] = {halfangle_ref(v, tf, elev[0]), halfangle_ref(v, tf, elev[1])};
    for (int i = 0; i < nsteps; i++) {
        printf("| %g |", steps[i]);
        for (int e = 0; e < 2; e++)
            for (int c = 0; c < 2; c++) {
                score s = halfangle_score(v, tf, ref[e], steps[i], elev[e], (umbra_classify)c);
                printf(" %.4f / %.3g |", s.rmse, s.ring);
            }
        printf("\n");
    }
    umbra_image_free(ref[0]);
    umbra_image_free(ref[1]);
}

static void print_table(const umbra_volume *v, const umbra_tf *tf, const umbra_image *ref)
{
    const double steps[] = {0.25, 0.5, 1, 2};
    const struct { int jitter; umbra_classify c; const char *name; } m[] = {
        {0, UMBRA_CLASSIFY_POST, "post"}, {1, UMBRA_CLASSIFY_POST, "post+jitter"},
        {0, UMBRA_CLASSIFY_PREINTEGRATED, "preint"}, {1, UMBRA_CLASSIFY_PREINTEGRATED, "preint+jitter"}};
    printf("| step |");
    for (int j = 0; j < 4; j++) printf(" %s |", m[j].name);
    printf("\n| --- | --- | --- | --- | --- |\n");
    for (int i = 0; i < 4; i++) {
        printf("| %g |", steps[i]);
        for (int j = 0; j < 4; j++) {
            score s = measure(v, tf, ref, steps[i], m[j].jitter, m[j].c);
            printf(" %.4f / %.3g |", s.rmse, s.ring);
        }
        printf("\n");
    }
    print_halfangle_table(v, tf, steps, 4);
}

/* The images of print_table's scenes and their errors against the
 * reference (|luminance error| times 20, grey) as PNGs in dir. */
static void save_images(const umbra_volume *v, const umbra_tf *tf, const umbra_image *ref, const char *dir)
{
    const double bg[3] = {0, 0, 0}, steps[] = {0.5, 1, 2};
    char path[512];
    snprintf(path, sizeof path, "%s/ref.png", dir);
    umbra_image_write(ref, path, bg, 0);
    for (int i = 0; i < 3; i++)
        for (int m = 0; m < 4; m++) {
            umbra_render_options o;
            options(&o, steps[i], m & 1, m >> 1 ? UMBRA_CLASSIFY_PREINTEGRATED : UMBRA_CLASSIFY_POST);
            umbra_image *img = render(v, tf, &o, NULL), *err = umbra_image_new(SIZE, SIZE);
            for (int y = 0; y < SIZE; y++)
                for (int x = 0; x < SIZE; x++) {
                    float *e = err->rgba + 4 * ((size_t)y * SIZE + x);
                    e[0] = e[1] = e[2] = (float)fmin(1.0, 20 * fabs(luminance(img, x, y) - luminance(ref, x, y)));
                    e[3] = 1;
                }
            const char *name = m >> 1 ? (m & 1 ? "preint_jitter" : "preint") : (m & 1 ? "post_jitter" : "post");
            snprintf(path, sizeof path, "%s/%s_%g.png", dir, name, steps[i]);
            umbra_image_write(img, path, bg, 0);
            snprintf(path, sizeof path, "%s/%s_%g_err.png", dir, name, steps[i]);
            umbra_image_write(err, path, bg, 0);
            umbra_image_free(img);
            umbra_image_free(err);
        }
}

/* The claims of issue #22, with a margin over what is measured
 * (docs/NOTES.md, "Wood-grain"). */
static void test_rings(const umbra_volume *v, const umbra_tf *tf, const umbra_image *ref)
{
    const score post = measure(v, tf, ref, 0.5, 0, UMBRA_CLASSIFY_POST);
    const score jit = measure(v, tf, ref, 0.5, 1, UMBRA_CLASSIFY_POST);
    const score post1 = measure(v, tf, ref, 1, 0, UMBRA_CLASSIFY_POST);
    const score pre1 = measure(v, tf, ref, 1, 0, UMBRA_CLASSIFY_PREINTEGRATED);
    const score prej1 = measure(v, tf, ref, 1, 1, UMBRA_CLASSIFY_PREINTEGRATED);
    const score pre05 = measure(v, tf, ref, 0.5, 1, UMBRA_CLASSIFY_PREINTEGRATED);
    printf("step 0.5 post %.4f / %.3g, +jitter %.4f / %.3g; step 1 post %.4f / %.3g, preint %.4f / %.3g, "
           "+jitter %.4f / %.3g; step 0.5 preint+jitter %.4f / %.3g (RMSE / ring energy)\n",
           post.rmse, post.ring, jit.rmse, jit.ring, post1.rmse, post1.ring, pre1.rmse, pre1.ring, prej1.rmse,
           prej1.ring, pre05.rmse, pre05.ring);
    /* measured: 0.229 -> 0.0046 (50x); RMSE 0.0022 */
    CHECK(jit.ring * 20 < post.ring, "jitter at step 0.5: ring energy %g against %g without", jit.ring, post.ring);
    CHECK(jit.rmse < 0.004, "jitter at step 0.5: RMSE %g against the step-0.05 reference", jit.rmse);
    /* measured: RMSE 0.0018 (post 0.0089), ring energy 0.0048 (post 6.35 at step 1, 0.229 at 0.5) */
    CHECK(pre1.rmse < 0.003, "preintegrated at step 1: RMSE %g against the step-0.05 reference", pre1.rmse);
    CHECK(pre1.rmse * 3 < post1.rmse, "preintegrated at step 1: RMSE %g, post %g", pre1.rmse, post1.rmse);
    CHECK(pre1.ring * 20 < post.ring, "preintegrated at step 1: ring energy %g against post's %g at step 0.5",
          pre1.ring, post.ring);
    CHECK(pre1.ring * 300 < post1.ring, "preintegrated at step 1: ring energy %g against post's %g", pre1.ring,
          post1.ring);
    /* measured: 0.000225 (1000x) */
    CHECK(prej1.ring * 300 < post.ring, "preintegrated+jitter at step 1: ring energy %g", prej1.ring);
    const score ha = halfangle_rings(v, tf, 0.5, 45), ha0 = halfangle_rings(v, tf, 0.5, 0);
    /* Half-angle slicing's eye samples lie where the ray caster's do,
     * jittered alike (their light does not depend on where the slices cut
     * a surface: test_bands' inside face), so its rings fall as the ray
     * caster's do. Measured: 0.0017 (0.0182 without the jitter; with the
     * samples on the slices, whose phase changed across the image, 0.0035
     * at RMSE 0.0094); with the light at the viewer 0.055 (printed). */
    printf("halfangle step 0.5: light 45 deg above %.4f / %.3g, light at the viewer %.4f / %.3g\n", ha.rmse, ha.ring,
           ha0.rmse, ha0.ring);
    CHECK(ha.ring * 20 < post.ring && ha.rmse < 0.015, "half-angle at step 0.5, default light: %g / %g",
          ha.rmse, ha.ring);
}

/* The jitter is the pixel's: the same for any thread count; skipping
 * leaves pre-integrated images bit for bit as they are; every ray-cast
 * shadow method takes both. */
static void test_determinism(const umbra_volume *v, const umbra_tf *tf)
{
    umbra_render_options o;
    options(&o, 0.7, 1, UMBRA_CLASSIFY_POST);
    o.width = o.height = 64;
    o.view_dir[0] = 0.3; o.view_dir[1] = 1; o.view_dir[2] = -0.4;
    o.have_view_dir = 1;
    for (int c = 0; c < 2; c++)
        for (int pers = 0; pers < 2; pers++) {
            o.classify = (umbra_classify)c;
            o.perspective_fov = pers ? 30 : 0;
            o.threads = 1;
            umbra_image *a = render(v, tf, &o, NULL);
            o.threads = 3;
            umbra_image *b = render(v, tf, &o, NULL);
            umbra_debug_options d = {0};
            d.no_empty_skip = 1;
            umbra_image *e = render_debug(v, tf, &o, &d, NULL);
            CHECK(images_identical(a, b), "%s, perspective %d: 1 and 3 threads differ", umbra_classify_name(o.classify), pers);
            CHECK(images_identical(a, e), "%s, perspective %d: empty-space skipping changes the image",
                  umbra_classify_name(o.classify), pers);
            umbra_image_free(a);
            umbra_image_free(b);
            umbra_image_free(e);
        }

    /* Every ray-cast method: preintegrated at step 1 near post at step 0.25. */
    const umbra_shadows methods[] = {UMBRA_SHADOWS_NONE, UMBRA_SHADOWS_RAYMARCH, UMBRA_SHADOWS_LIGHTVOLUME};
    const umbra_shading shadings[] = {UMBRA_SHADING_PHONG, UMBRA_SHADING_ISOTROPIC, UMBRA_SHADING_HYBRID};
    for (int m = 0; m < 3; m++) {
        options(&o, 0.25, 1, UMBRA_CLASSIFY_POST);
        o.width = o.height = 48;
        o.shadows = methods[m];
        o.shading = shadings[m];
        umbra_image *ref = render(v, tf, &o, NULL);
        o.step = 1;
        o.classify = UMBRA_CLASSIFY_PREINTEGRATED;
        umbra_image *img = render(v, tf, &o, NULL);
        const double e = rel_rmse(img, ref);
        CHECK(e < 0.06, "%s, %s: preintegrated at step 1 is %g from post at step 0.25",
              umbra_shadows_name(o.shadows), umbra_shading_name(o.shading), e);
        umbra_image_free(ref);
        umbra_image_free(img);
    }

}

static double max_diff(const umbra_image *a, const umbra_image *b)
{
    double m = 0;
    for (size_t i = 0; i < (size_t)a->width * a->height * 4; i++) m = fmax(m, fabs(a->rgba[i] - b->rgba[i]));
    return m;
}

/* Half-angle slicing with pre-integration (docs/NOTES.md, "Pre-integrated
 * classification"): against its own method at step 0.05, against
 * post-classified half-angle at the same step, against raymarch
 * pre-integrated (the same segments and shading; only the light's path
 * differs), and the same image for any thread count, vector width and
 * with empty-space skipping off. */
static void test_halfangle_preint(const umbra_volume *v, const umbra_tf *tf)
{
    umbra_image *ref45 = halfangle_ref(v, tf, 45), *ref0 = halfangle_ref(v, tf, 0);
    const score post05 = halfangle_score(v, tf, ref45, 0.5, 45, UMBRA_CLASSIFY_POST);
    const score post1 = halfangle_score(v, tf, ref45, 1, 45, UMBRA_CLASSIFY_POST);
    const score pre05 = halfangle_score(v, tf, ref45, 0.5, 45, UMBRA_CLASSIFY_PREINTEGRATED);
    const score pre1 = halfangle_score(v, tf, ref45, 1, 45, UMBRA_CLASSIFY_PREINTEGRATED);
    const score pre005 = halfangle_score(v, tf, ref45, 0.05, 45, UMBRA_CLASSIFY_PREINTEGRATED);
    const score vpost1 = halfangle_score(v, tf, ref0, 1, 0, UMBRA_CLASSIFY_POST);
    const score vpre1 = halfangle_score(v, tf, ref0, 1, 0, UMBRA_CLASSIFY_PREINTEGRATED);
    const score vpost2 = halfangle_score(v, tf, ref0, 2, 0, UMBRA_CLASSIFY_POST);
    const score vpre2 = halfangle_score(v, tf, ref0, 2, 0, UMBRA_CLASSIFY_PREINTEGRATED);
    printf("halfangle, light 45 deg above: step 0.5 post %.4f / %.3g, preint %.4f / %.3g; step 1 post %.4f / %.3g, "
           "preint %.4f / %.3g; step 0.05 preint %.4f\n", post05.rmse, post05.ring, pre05.rmse, pre05.ring, post1.rmse,
           post1.ring, pre1.rmse, pre1.ring, pre005.rmse);
    printf("halfangle, light at the viewer: step 1 post %.4f / %.3g, preint %.4f / %.3g; step 2 post %.4f / %.3g, "
           "preint %.4f / %.3g\n", vpost1.rmse, vpost1.ring, vpre1.rmse, vpre1.ring, vpost2.rmse, vpost2.ring,
           vpre2.rmse, vpre2.ring);
    /* measured: step 0.05 0.0018 (the 2D table's 256 entries: the ray caster's preintegrated at step 0.25 is
     * 0.0013 from its post reference) */
    CHECK(pre005.rmse < 0.003, "halfangle preintegrated at step 0.05: RMSE %g against post", pre005.rmse);
    /* measured: 0.0037 (post 0.0036) at step 0.5, 0.0072 (post 0.0104) at step 1. Post-classified light is
     * pre-integrated over each eye sample's own light path too (docs/NOTES.md), so post is as good as
     * pre-integration at step 0.5 (before that: preint 0.0028, post 0.0094; 0.0051 and 0.0363 at step 1). */
    CHECK(pre05.rmse < 0.0045 && post05.rmse < 0.0045, "halfangle at step 0.5: RMSE preintegrated %g, post %g",
          pre05.rmse, post05.rmse);
    CHECK(pre1.rmse < 0.008 && pre1.rmse * 1.3 < post1.rmse, "halfangle preintegrated at step 1: RMSE %g, post %g",
          pre1.rmse, post1.rmse);
    /* measured ring energy: light 45 deg, step 1: 0.0087 against 0.025 (2.8x); light at the viewer, where the
     * slices face the view: step 1 0.045 against 0.90 (20x), step 2 0.42 against 1.53 (3.7x) */
    CHECK(pre1.ring * 2 < post1.ring, "halfangle preintegrated at step 1: ring energy %g, post %g", pre1.ring,
          post1.ring);
    CHECK(vpre1.ring * 1.2 < vpost1.ring && vpre2.ring * 3 < vpost2.ring,
          "halfangle preintegrated, light at the viewer: ring energy %g (step 1), %g (step 2); post %g, %g", vpre1.ring,
          vpre2.ring, vpost1.ring, vpost2.ring);
    umbra_image_free(ref45);
    umbra_image_free(ref0);

    /* Convergence to raymarch pre-integrated at the same step. */
    const double steps[3] = {1, 0.5, 0.25};
    double conv[3][2];
    for (int i = 0; i < 3; i++)
        for (int c = 0; c < 2; c++) {
            umbra_render_options o;
            options(&o, steps[i], 0, (umbra_classify)c);
            o.shadows = UMBRA_SHADOWS_RAYMARCH;
            umbra_image *rm = render(v, tf, &o, NULL);
            o.shadows = UMBRA_SHADOWS_HALFANGLE;
            umbra_image *ha = render(v, tf, &o, NULL);
            conv[i][c] = rel_rmse(ha, rm);
            umbra_image_free(rm);
            umbra_image_free(ha);
        }
    printf("halfangle against raymarch, same step and classification: step 1 post %.4f preint %.4f; 0.5 post %.4f "
           "preint %.4f; 0.25 post %.4f preint %.4f\n", conv[0][0], conv[0][1], conv[1][0], conv[1][1], conv[2][0],
           conv[2][1]);
    CHECK(conv[2][1] < 0.01 && conv[2][1] < conv[1][1] && conv[1][1] < conv[0][1],
          "halfangle preintegrated against raymarch preintegrated: %g, %g, %g at steps 1, 0.5, 0.25", conv[0][1],
          conv[1][1], conv[2][1]);

    /* The same image on 1 and 3 threads, vector and scalar code, and
     * within float rounding without empty-space skipping (a segment after
     * a skipped one samples its first end afresh, not from the previous
     * slice). Orthographic and perspective, from the light's side and
     * against it. */
    for (int pers = 0; pers < 2; pers++)
        for (int back = 0; back < 2; back++) {
            umbra_render_options o;
            options(&o, 0.7, 0, UMBRA_CLASSIFY_PREINTEGRATED);
            o.width = o.height = 64;
            o.shadows = UMBRA_SHADOWS_HALFANGLE;
            o.view_dir[0] = 0.3; o.view_dir[1] = 1; o.view_dir[2] = -0.4;
            o.have_view_dir = 1;
            o.perspective_fov = pers ? 30 : 0;
            o.light_azimuth = back ? 150 : 30;
            o.threads = 1;
            umbra_image *a = render(v, tf, &o, NULL);
            o.threads = 3;
            umbra_image *b = render(v, tf, &o, NULL);
            umbra_debug_options d = {UMBRA_SIMD_SCALAR, 0};
            umbra_image *sc = render_debug(v, tf, &o, &d, NULL);
            d.simd = UMBRA_SIMD_AUTO;
            d.no_empty_skip = 1;
            umbra_image *e = render_debug(v, tf, &o, &d, NULL);
            const double de = max_diff(a, e);
            CHECK(images_identical(a, b), "halfangle preintegrated, perspective %d, back %d: 1 and 3 threads differ",
                  pers, back);
            CHECK(images_identical(a, sc), "halfangle preintegrated, perspective %d, back %d: scalar code differs",
                  pers, back);
            CHECK(de < 1e-4 && a->rgba[4 * (32 * 64 + 32) + 3] > 0.5f,
                  "halfangle preintegrated, perspective %d, back %d: empty-space skipping changes the image by %g",
                  pers, back, de);
            umbra_image_free(a);
            umbra_image_free(b);
            umbra_image_free(sc);
            umbra_image_free(e);
        }

    /* Every shading mode: at step 1, about as far as post-classification
     * from post at step 0.25 (measured: phong 0.031 against 0.030;
     * isotropic, hybrid and phase 10-12% further than post's 0.044-0.075:
     * at 48^2 the silhouette's pixels and the light carry the error, and
     * post's light is pre-integrated over each sample's own light path as
     * pre-integration's is). */
    const umbra_shading shadings[] = {UMBRA_SHADING_PHONG, UMBRA_SHADING_ISOTROPIC, UMBRA_SHADING_HYBRID,
                                      UMBRA_SHADING_PHASE};
    for (int m = 0; m < 4; m++) {
        umbra_render_options o;
        options(&o, 0.25, 0, UMBRA_CLASSIFY_POST);
        o.width = o.height = 48;
        o.shadows = UMBRA_SHADOWS_HALFANGLE;
        o.shading = shadings[m];
        umbra_image *ref = render(v, tf, &o, NULL);
        o.step = 1;
        umbra_image *post = render(v, tf, &o, NULL);
        o.classify = UMBRA_CLASSIFY_PREINTEGRATED;
        umbra_image *img = render(v, tf, &o, NULL);
        const double e = rel_rmse(img, ref), ep = rel_rmse(post, ref);
        printf("halfangle %s at step 1, against post at step 0.25: preintegrated %.4f, post %.4f\n",
               umbra_shading_name(o.shading), e, ep);
        CHECK(e < 0.09 && e < 1.2 * ep, "halfangle, %s at step 1: preintegrated %g from post at step 0.25, post %g",
              umbra_shading_name(o.shading), e, ep);
        umbra_image_free(ref);
        umbra_image_free(post);
        umbra_image_free(img);
    }
}

int main(int argc, char **argv)
{
    umbra_volume *v = make_volume(N, N, N, sphere);
    umbra_tf *tf = opaque_tf();
    umbra_render_options o;
    options(&o, 0.05, 0, UMBRA_CLASSIFY_POST);
    umbra_image *ref = render(v, tf, &o, NULL);
    if (argc > 1 && !strcmp(argv[1], "--table")) {
        print_table(v, tf, ref);
    } else if (argc > 2 && !strcmp(argv[1], "--save")) {
        save_images(v, tf, ref, argv[2]);
    } else {
        test_rings(v, tf, ref);
        test_determinism(v, tf);
        test_halfangle_preint(v, tf);
    }
    umbra_image_free(ref);
    umbra_tf_free(tf);
    umbra_volume_free(v);
    return check_finish("test_jitter");
}
