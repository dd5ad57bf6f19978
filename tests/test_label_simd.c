/* test_label_simd.c -- labelled renders in the vector kernels equal the
 * scalar code's bit for bit, with the same sample counts: the overlay and
 * the labels alone, shadows none, raymarch, lightvolume and halfangle, with and
 * without gradient shading, on the TotalSegmentator example and on
 * generated phantoms (two labels side by side, a semi-transparent label
 * over a sphere of intensity, each label voxel type, an oblique and a
 * perspective camera, empty-space skipping off, a crop box through the
 * labels).
 *   test_label_simd --simd avx2|avx512 (exits 77 where the CPU or build
 *   runs no code of that width) */
#define _DEFAULT_SOURCE
#include "testutil.h"

#include <stdio.h>

static umbra_simd_level level;
static int compared;

static const umbra_shadows methods[4] = {UMBRA_SHADOWS_NONE, UMBRA_SHADOWS_RAYMARCH, UMBRA_SHADOWS_LIGHTVOLUME,
                                         UMBRA_SHADOWS_HALFANGLE};

/* The render with `level` against the scalar one; also that the vector
 * code ran (labels send no shadow method to the scalar code). */
static void check_same(const umbra_volume *v, const umbra_tf *tf, const umbra_render_options *o, int skip,
                       const char *what)
{
    umbra_stats slow, fast;
    umbra_debug_options d = {UMBRA_SIMD_SCALAR, 0};
    d.no_empty_skip = !skip;
    umbra_image *ref = render_debug(v, tf, o, &d, &slow);
    d.simd = level;
    umbra_image *a = render_debug(v, tf, o, &d, &fast);
    CHECK(!strcmp(fast.simd, umbra_simd_level_name(level)), "%s: asked for %s, %s ran", what,
          umbra_simd_level_name(level), fast.simd);
    CHECK(images_identical(a, ref) && fast.samples == slow.samples && fast.light_samples == slow.light_samples,
          "%s: the %s code's image or counts differ from the scalar code's (rel. RMSE %.3g, samples %lld / %lld, "
          "light %lld / %lld)", what, fast.simd, rel_rmse(a, ref), (long long)fast.samples, (long long)slow.samples,
          (long long)fast.light_samples, (long long)slow.light_samples);
    double cover = 0;
    for (int i = 0; i < o->width * o->height; i++) cover += ref->rgba[4 * i + 3] > 0.05f;
    CHECK(cover > 0.02 * o->width * o->height, "%s: only %g pixels show anything", what, cover);
    compared++;
    umbra_image_free(a);
    umbra_image_free(ref);
}

/* Every method, Phong (the labels' gradient) and isotropic shading. */
static void check_methods(const umbra_volume *v, const umbra_tf *tf, umbra_render_options *o, int skip,
                          const char *what)
{
    for (int mi = 0; mi < 4; mi++)
        for (int sh = 0; sh < 2; sh++) {
            o->shadows = methods[mi];
            o->shading = sh ? UMBRA_SHADING_ISOTROPIC : UMBRA_SHADING_PHONG;
            char name[200];
            snprintf(name, sizeof name, "%s, %s, %s", what, umbra_shadows_name(methods[mi]), sh ? "isotropic" : "phong");
            check_same(v, tf, o, skip, name);
        }
}

/* The abdominal CT with its segmentation: the overlay and the labels alone. */
static void test_totalseg(void)
{
    umbra_volume *vol = umbra_volume_load(UMBRA_SHARED_DATA "/totalseg_example/example_ct_sm.nii.gz", NULL);
    umbra_volume *lab = umbra_volume_load(UMBRA_SHARED_DATA "/totalseg_example/example_seg.nii.gz", NULL);
    umbra_labels *t = umbra_labels_load(UMBRA_SHARED_DATA "/totalseg_example/example_seg.nii.gz");
    if (!vol || !lab || !t) {
        CHECK(0, "cannot load the example: %s", umbra_error());
        return;
    }
    umbra_tf *tf = umbra_tf_preset("ct-bone", vol);
    umbra_render_options o;
    umbra_render_options_default(&o);
    o.width = o.height = 96;
    o.named_view = UMBRA_VIEW_ANTERIOR;
    o.labels = lab;
    o.label_table = t;
    check_methods(vol, tf, &o, 1, "totalseg overlay");
    o.label_opacity = 0.3;                /* rays go deeper: more label cells, more mixed samples */
    check_methods(vol, tf, &o, 1, "totalseg overlay, label opacity 0.3");
    o.label_opacity = 1;
    /* A crop box through the labels: the cut faces' samples take the
     * slicer's batches (capping) and its cut light. */
    o.have_crop = o.crop_index = 1;
    const double crop[6] = {20, 100, 0, 100, 4, 21};
    memcpy(o.crop, crop, sizeof crop);
    check_methods(vol, tf, &o, 1, "totalseg overlay, cropped");
    o.have_crop = o.crop_index = 0;
    /* The light volume's lookups with a march longer than a vector (a fine
     * light step), and through a clip plane whose cut lets the light in. */
    o.shadows = UMBRA_SHADOWS_LIGHTVOLUME;
    o.shadow_step = 0.05;
    check_same(vol, tf, &o, 1, "totalseg overlay, lightvolume, light step 0.05");
    o.shadow_step = 0;
    o.nclip = 1;
    const double plane[4] = {0, 1, 0, -150};   /* world y runs -311 .. -11 */
    memcpy(o.clip[0], plane, sizeof plane);
    check_same(vol, tf, &o, 1, "totalseg overlay, lightvolume, clipped");
    o.nclip = 0;
    o.labels_only = 1;
    check_methods(vol, tf, &o, 1, "totalseg labels alone");
    umbra_tf_free(tf);
    umbra_labels_free(t);
    umbra_volume_free(lab);
    umbra_volume_free(vol);
}

enum { N = 36 };

/* Labels 1 and 2 side by side along x with a gap of background, a
 * thin slab of label 3 (left clear by the table) across them. */
static int two_labels(int x, int y, int z)
{
    if (z == 18) return 3;
    if (y < 6 || y > 29 || z < 6 || z > 29) return 0;
    return x >= 4 && x <= 16 ? 1 : x >= 19 && x <= 31 ? 2 : 0;
}

/* A ball of intensity that the labels partly cover. */
static double ball(int x, int y, int z)
{
    const double dx = x - 20.3, dy = y - 17.6, dz = z - 15.1, r = sqrt(dx * dx + dy * dy + dz * dz);
    return r < 12 ? 1000 - 40 * r : 0;
}

static void test_phantom(void)
{
    static const char json[] = "{\"1\": [1, 0.2, 0.1, 0.6, \"one\"], \"2\": [0.1, 0.3, 1, 1, \"two\"], "
                               "\"3\": [0, 1, 0, 0, \"clear\"]}";
    umbra_labels *t = umbra_labels_parse(json, sizeof json - 1, "test table");
    const int64_t dims[3] = {N, N - 3, N + 2};
    const umbra_type vtypes[2] = {UMBRA_INT16, UMBRA_FLOAT32};
    const umbra_type ltypes[3] = {UMBRA_UINT8, UMBRA_UINT16, UMBRA_INT32};
    umbra_tf_color_point c[2] = {{0, 1, 1, 1}, {1000, 1, 0.8, 0.6}};
    umbra_tf_opacity_point op[3] = {{0, 0, 0.5, 0}, {300, 0, 0.5, 0}, {900, 0.5, 0.5, 0}};
    umbra_tf *tf = umbra_tf_new(c, 2, op, 3);
    if (!t || !tf) { CHECK(0, "setup: %s", umbra_error()); return; }
    for (int vt = 0; vt < 2; vt++) {
        umbra_volume *vol = umbra_volume_new(vtypes[vt], dims);
        for (int k = 0; k < dims[2]; k++)
            for (int j = 0; j < dims[1]; j++)
                for (int i = 0; i < dims[0]; i++) umbra_volume_set(vol, i, j, k, ball(i, j, k));
        umbra_volume_stats(vol);
        for (int lt = 0; lt < 3; lt++) {
            umbra_volume *lab = umbra_volume_new(ltypes[lt], dims);
            for (int k = 0; k < dims[2]; k++)
                for (int j = 0; j < dims[1]; j++)
                    for (int i = 0; i < dims[0]; i++) umbra_volume_set(lab, i, j, k, two_labels(i, j, k));
            umbra_volume_stats(lab);
            umbra_render_options o;
            umbra_render_options_default(&o);
            o.width = 72;
            o.height = 64;
            o.view_dir[0] = 0.35; o.view_dir[1] = 1; o.view_dir[2] = -0.25;
            o.have_view_dir = 1;
            o.labels = lab;
            o.label_table = t;
            char what[160];
            snprintf(what, sizeof what, "phantom %s over %s", umbra_type_name(ltypes[lt]), umbra_type_name(vtypes[vt]));
            check_methods(vol, tf, &o, 1, what);
            if (lt == 0) {
                char w2[200];
                snprintf(w2, sizeof w2, "%s, no empty-space skipping", what);
                check_methods(vol, tf, &o, 0, w2);
                o.labels_only = 1;
                snprintf(w2, sizeof w2, "%s, labels alone", what);
                check_methods(vol, tf, &o, 1, w2);
                o.labels_only = 0;
                o.perspective_fov = 40;
                snprintf(w2, sizeof w2, "%s, perspective", what);
                check_methods(vol, tf, &o, 1, w2);
            }
            umbra_volume_free(lab);
        }
        umbra_volume_free(vol);
    }
    umbra_tf_free(tf);
    umbra_labels_free(t);
}

int main(int argc, char **argv)
{
    if (argc != 3 || strcmp(argv[1], "--simd") || umbra_simd_level_parse(argv[2], &level) ||
        level < UMBRA_SIMD_AVX2) {
        fprintf(stderr, "usage: test_label_simd --simd avx2|avx512\n");
        return 2;
    }
    const char *best = umbra_simd_name();
    if (!strcmp(best, "scalar") || (level == UMBRA_SIMD_AVX512 && strcmp(best, "avx512"))) {
        printf("test_label_simd: SKIPPED: this CPU (or build) runs no %s code (its best: %s)\n", argv[2], best);
        return 77;
    }
    test_totalseg();
    test_phantom();
    printf("test_label_simd: %d labelled renders of the %s code equal the scalar code's\n", compared, argv[2]);
    return check_finish("test_label_simd");
}
