/* test_bands.c -- half-angle slicing draws no slice bands on a flat opaque
 * face (issue #22, item 3). The case reported: a CT whose air lies above
 * the TF's opaque threshold, so the volume's own box is the opaque face.
 * The phantom: a block of constant value above an opaque threshold (0.9
 * per voxel) on the volume's front face, filling the whole volume or part
 * of it, lit 45 degrees above the view, seen head-on or tilted. Over the
 * face's pixels, the 8-bit grey's standard deviation under halfangle must
 * be within 1 of the shadow-ray reference's (raymarch) and its mean within
 * 1%. Before the fix: sd 2.1 (step 0.5) and 4.0 (step 1), mean +3.4%.
 * A face inside the volume (a block surrounded by air, its face a
 * trilinear step) is held at step 0.5: before its fix (the eye samples on
 * the ray caster's positions, the light buffer read one slice up, the own
 * light path pre-integrated: docs/NOTES.md) sd 6.7 and 5.1 grey levels
 * (post, preint), after 0.19 and 0.20, means +0.96% and +0.83%. At step 1
 * its sd is 0.46 and 0.36 but its mean -2.4% and -2.7%: raymarch's own
 * shadow rays at step 1 are 2% off their converged light there, and
 * half-angle's sit on the other side (measured only). Measured only too: a
 * view whose face mask also takes in a side face that the light grazes,
 * and the inside face tilted (azimuth 5, elevation 15: sd 1.9 and 1.6,
 * the light buffer's bilinear lookup near the surface; 0.3 with
 * --light-buffer 640).
 * Each scene also with --classify preintegrated, against raymarch
 * pre-integrated (the same limits). Options: --write (PNGs and a
 * difference map per scene). */
#include "testutil.h"

#include <stdio.h>

static double box_lo[3], box_hi[3];   /* the block, voxel indices */

static double box(double x, double y, double z)
{
    const double p[3] = {x, y, z};
    for (int a = 0; a < 3; a++)
        if (p[a] < box_lo[a] || p[a] > box_hi[a]) return 0.0;
    return 100.0;
}

/* linear -> 8-bit sRGB, as the PNG writer rounds (within half a level) */
static double srgb8(double c)
{
    c = c < 0 ? 0 : c > 1 ? 1 : c;
    double s = c <= 0.0031308 ? 12.92 * c : 1.055 * pow(c, 1 / 2.4) - 0.055;
    return floor(255 * s + 0.5);
}

static double grey8(const float *p) { return (srgb8(p[0]) + srgb8(p[1]) + srgb8(p[2])) / 3; }

/* The face seen at the image's centre: pixels whose every neighbour within
 * r pixels is opaque in the reference (the box's edges excluded) and whose
 * reference grey is the centre's (the other faces excluded). */
static void face_mask(const umbra_image *ref, int r, unsigned char *mask)
{
    int w = ref->width, h = ref->height;
    const double g0 = grey8(pixel(ref, w / 2, h / 2));
    unsigned char *face = malloc((size_t)w * h);
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            face[(size_t)y * w + x] = pixel(ref, x, y)[3] >= 0.98f && fabs(grey8(pixel(ref, x, y)) - g0) <= 0.5;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++) {
            int ok = x >= r && y >= r && x < w - r && y < h - r;
            for (int dy = -r; ok && dy <= r; dy++)
                for (int dx = -r; ok && dx <= r; dx++) ok = face[(size_t)(y + dy) * w + x + dx];
            mask[(size_t)y * w + x] = (unsigned char)ok;
        }
    free(face);
}

/* Mean and standard deviation of the 8-bit grey (mean of the R, G, B
 * levels) over the pixels in mask. */

static int face_stats(const umbra_image *img, const unsigned char *mask, double *mean, double *sd)
{
    double s = 0, s2 = 0;
    int n = 0;
    for (int y = 0; y < img->height; y++)
        for (int x = 0; x < img->width; x++) {
            if (!mask[(size_t)y * img->width + x]) continue;
            const float *p = pixel(img, x, y);
            double g = grey8(p);
            s += g; s2 += g * g; n++;
        }
    *mean = n ? s / n : 0;
    *sd = n ? sqrt(fmax(0, s2 / n - *mean * *mean)) : 0;
    return n;
}

typedef struct {
    const char *name;
    int n;                 /* volume side */
    double lo[3], hi[3];   /* the block */
    double azimuth, elevation;
    double step;
    umbra_shading shading;
    int held;              /* 0: measured only */
    umbra_classify classify;   /* both methods' */
} scene;

static void run(const scene *sc, int write)
{
    memcpy(box_lo, sc->lo, sizeof box_lo);
    memcpy(box_hi, sc->hi, sizeof box_hi);
    umbra_volume *v = make_volume(sc->n, sc->n, sc->n, box);
    umbra_tf *tf = ramp_tf(40, 60, 0.9, 0.9, 0.75, 0.6);
    umbra_render_options o;
    umbra_render_options_default(&o);
    o.width = o.height = 160;
    o.azimuth = sc->azimuth;
    o.elevation = sc->elevation;
    o.step = sc->step;
    o.shading = sc->shading;
    o.classify = sc->classify;
    o.shadows = UMBRA_SHADOWS_RAYMARCH;
    /* The reference on the step's lattice: jitter would turn its uniform
     * face into fine grain (each pixel's first segment a different length)
     * and hide the bands this test measures. */
    o.jitter = 0;
    umbra_image *ref = render(v, tf, &o, NULL);
    o.shadows = UMBRA_SHADOWS_HALFANGLE;
    umbra_image *img = render(v, tf, &o, NULL);
    unsigned char *mask = malloc((size_t)o.width * o.height);
    face_mask(ref, 4, mask);
    double mr, sr, mh, sh;
    int n = face_stats(ref, mask, &mr, &sr);
    face_stats(img, mask, &mh, &sh);
    printf("bands %-16s %-5s step %-4g: %5d face pixels; raymarch mean %7.3f sd %5.3f; halfangle mean %7.3f "
           "(%+.2f%%) sd %5.3f%s\n", sc->name, sc->classify ? "preint" : "post", sc->step, n, mr, sr, mh,
           100 * (mh - mr) / mr, sh,
           sc->held ? "" : "  (measured only)");
    if (write) {
        char path[256];
        const char *cl = sc->classify ? "_preint" : "";
        snprintf(path, sizeof path, "bands_%s%s_step%g_diff.pgm", sc->name, cl, sc->step);
        FILE *f = fopen(path, "wb");
        fprintf(f, "P5 %d %d 255\n", o.width, o.height);
        for (int y = 0; y < o.height; y++)
            for (int x = 0; x < o.width; x++) {
                double d = mask[(size_t)y * o.width + x] ? 128 + 16 * (grey8(pixel(img, x, y)) - grey8(pixel(ref, x, y))) : 0;
                fputc(d < 0 ? 0 : d > 255 ? 255 : (int)d, f);
            }
        fclose(f);
        const double bg[3] = {0, 0, 0};
        snprintf(path, sizeof path, "bands_%s%s_step%g_ref.png", sc->name, cl, sc->step);
        umbra_image_write(ref, path, bg, 0);
        snprintf(path, sizeof path, "bands_%s%s_step%g_half.png", sc->name, cl, sc->step);
        umbra_image_write(img, path, bg, 0);
    }
    CHECK(n > 1000, "%s: %d face pixels", sc->name, n);
    /* The vector kernels are the scalar code's twins, jitter or not. */
    const umbra_debug_options scalar = {.simd = UMBRA_SIMD_SCALAR};
    for (int jit = 0; jit < 2; jit++) {
        o.jitter = jit;
        umbra_image *a = jit ? render(v, tf, &o, NULL) : img, *b = render_debug(v, tf, &o, &scalar, NULL);
        CHECK(images_identical(a, b), "%s %s step %g, jitter %d: the vector code differs from the scalar", sc->name,
              umbra_classify_name(sc->classify), sc->step, jit);
        if (jit) umbra_image_free(a);
        umbra_image_free(b);
    }
    if (sc->held) {
        const char *cl = umbra_classify_name(sc->classify);
        CHECK(sh <= sr + 1, "%s %s step %g: halfangle's sd %.3f, raymarch's %.3f", sc->name, cl, sc->step, sh, sr);
        CHECK(fabs(mh - mr) <= 0.01 * mr, "%s %s step %g: halfangle's mean %.3f, raymarch's %.3f (%+.2f%%)", sc->name,
              cl, sc->step, mh, mr, 100 * (mh - mr) / mr);
    }
    free(mask);
    umbra_image_free(ref);
    umbra_image_free(img);
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

int main(int argc, char **argv)
{
    int write = argc > 1 && strcmp(argv[1], "--write") == 0;
    const double all_lo[3] = {0, 0, 0}, all_hi[3] = {47, 47, 47};
    const double part_lo[3] = {6.4, 0, 5.6}, part_hi[3] = {41.3, 30.5, 40.7};   /* on the front face (y = 0) */
    const double in_lo[3] = {12.3, 12.3, 12.3}, in_hi[3] = {51.7, 51.7, 51.7};  /* in a 64^3 volume */
    const scene scenes[] = {
        {"whole", 48, {0}, {0}, 0, 0, 0.5, UMBRA_SHADING_PHONG, 1, UMBRA_CLASSIFY_POST},
        {"whole", 48, {0}, {0}, 0, 0, 1, UMBRA_SHADING_PHONG, 1, UMBRA_CLASSIFY_POST},
        {"whole-tilted", 48, {0}, {0}, 0, 20, 0.5, UMBRA_SHADING_PHONG, 1, UMBRA_CLASSIFY_POST},
        {"whole-tilted", 48, {0}, {0}, 0, 30, 1, UMBRA_SHADING_PHONG, 1, UMBRA_CLASSIFY_POST},
        {"whole-grazing", 48, {0}, {0}, 10, 30, 1, UMBRA_SHADING_PHONG, 0, UMBRA_CLASSIFY_POST},   /* with a side face the light grazes */
        {"part", 48, {0}, {0}, 0, 0, 0.5, UMBRA_SHADING_PHONG, 1, UMBRA_CLASSIFY_POST},
        {"part-iso", 48, {0}, {0}, 0, 0, 0.5, UMBRA_SHADING_ISOTROPIC, 1, UMBRA_CLASSIFY_POST},
        {"part-tilted", 48, {0}, {0}, 5, 15, 0.5, UMBRA_SHADING_PHONG, 1, UMBRA_CLASSIFY_POST},
        {"inside", 64, {0}, {0}, 0, 0, 0.5, UMBRA_SHADING_PHONG, 1, UMBRA_CLASSIFY_POST},
        {"inside", 64, {0}, {0}, 0, 0, 1, UMBRA_SHADING_PHONG, 0, UMBRA_CLASSIFY_POST},
        {"inside-tilted", 64, {0}, {0}, 5, 15, 0.5, UMBRA_SHADING_PHONG, 0, UMBRA_CLASSIFY_POST},
        /* Pre-integrated, against raymarch pre-integrated. */
        {"whole", 48, {0}, {0}, 0, 0, 0.5, UMBRA_SHADING_PHONG, 1, UMBRA_CLASSIFY_PREINTEGRATED},
        {"whole", 48, {0}, {0}, 0, 0, 1, UMBRA_SHADING_PHONG, 1, UMBRA_CLASSIFY_PREINTEGRATED},
        {"whole-tilted", 48, {0}, {0}, 0, 20, 0.5, UMBRA_SHADING_PHONG, 1, UMBRA_CLASSIFY_PREINTEGRATED},
        {"whole-tilted", 48, {0}, {0}, 0, 30, 1, UMBRA_SHADING_PHONG, 1, UMBRA_CLASSIFY_PREINTEGRATED},
        {"part", 48, {0}, {0}, 0, 0, 0.5, UMBRA_SHADING_PHONG, 1, UMBRA_CLASSIFY_PREINTEGRATED},
        {"part-iso", 48, {0}, {0}, 0, 0, 0.5, UMBRA_SHADING_ISOTROPIC, 1, UMBRA_CLASSIFY_PREINTEGRATED},
        {"part-tilted", 48, {0}, {0}, 5, 15, 0.5, UMBRA_SHADING_PHONG, 1, UMBRA_CLASSIFY_PREINTEGRATED},
        {"inside", 64, {0}, {0}, 0, 0, 0.5, UMBRA_SHADING_PHONG, 1, UMBRA_CLASSIFY_PREINTEGRATED},
        {"inside", 64, {0}, {0}, 0, 0, 1, UMBRA_SHADING_PHONG, 0, UMBRA_CLASSIFY_PREINTEGRATED},
        {"inside-tilted", 64, {0}, {0}, 5, 15, 0.5, UMBRA_SHADING_PHONG, 0, UMBRA_CLASSIFY_PREINTEGRATED},
    };
    for (size_t i = 0; i < sizeof scenes / sizeof scenes[0]; i++) {
        scene sc = scenes[i];
        const double *lo = sc.n == 64 ? in_lo : strncmp(sc.name, "part", 4) == 0 ? part_lo : all_lo;
        const double *hi = sc.n == 64 ? in_hi : strncmp(sc.name, "part", 4) == 0 ? part_hi : all_hi;
        memcpy(sc.lo, lo, sizeof sc.lo);
        memcpy(sc.hi, hi, sizeof sc.hi);
        run(&sc, write);
    }
    return check_finish("test_bands");
}
