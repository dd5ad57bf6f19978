/* test_defaults.c -- defaults that work on real data: the default "gray"
 * TF from the foreground's histogram (a sparse angiogram, a CT, an MRI)
 * and the default framing (the projected box fits the image with a 5%
 * margin). `test_defaults FILE...` prints the foreground of each file. */
#include "testutil.h"
#include "render/core/camera.h"

#include <stdint.h>

/* A deterministic generator (xorshift). */
static uint64_t rng = 88172645463325252ull;
static double uniform(void)
{
    rng ^= rng << 13; rng ^= rng >> 7; rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

/* Distance from p to the segment a-b. */
static double seg_dist(const double p[3], const double a[3], const double b[3])
{
    double ab[3], ap[3], t = 0, l2 = 0;
    for (int i = 0; i < 3; i++) { ab[i] = b[i] - a[i]; ap[i] = p[i] - a[i]; t += ab[i] * ap[i]; l2 += ab[i] * ab[i]; }
    t = t / l2 < 0 ? 0 : t / l2 > 1 ? 1 : t / l2;
    double d2 = 0;
    for (int i = 0; i < 3; i++) { double d = ap[i] - t * ab[i]; d2 += d * d; }
    return sqrt(d2);
}

enum { AN = 128, NTUBES = 4 };
/* Tubes in planes of constant y (so each projects, from -y, to a line). */
static const double tubes[NTUBES][2][3] = {
    {{10, 40, 20}, {118, 40, 30}}, {{20, 64, 100}, {110, 64, 90}},
    {{30, 90, 10}, {40, 90, 118}}, {{90, 30, 15}, {110, 30, 110}},
};

/* A sparse "angiogram": uint8, 99% of voxels 0 or 1 (noise), thin bright
 * tubes (radius ~1.5 voxels, 200 at the axis). noise 0 gives the tubes only. */
static umbra_volume *angiogram(int noise)
{
    int64_t dims[3] = {AN, AN, AN};
    umbra_volume *v = umbra_volume_new(UMBRA_UINT8, dims);
    int64_t tube = 0;
    for (int k = 0; k < AN; k++)
        for (int j = 0; j < AN; j++)
            for (int i = 0; i < AN; i++) {
                double p[3] = {i, j, k}, d = 1e9;
                for (int t = 0; t < NTUBES; t++) d = fmin(d, seg_dist(p, tubes[t][0], tubes[t][1]));
                double val = d < 3.5 ? 200 * exp(-d * d / (2 * 1.4 * 1.4)) : 0;
                if (val >= 2) tube++;
                else val = noise && uniform() < 0.5 ? 1 : 0;
                umbra_volume_set(v, i, j, k, val);
            }
    umbra_volume_stats(v);
    CHECK((double)tube / umbra_volume_count(v) < 0.01, "the angiogram's tubes are %.2f%% of it",
          100.0 * tube / umbra_volume_count(v));
    return v;
}

static double lum(const float *p) { return (p[0] + p[1] + p[2]) / 3; }

static void test_angiogram(void)
{
    umbra_volume *v = angiogram(1), *clean = angiogram(0);
    umbra_render_options o;
    umbra_render_options_default(&o);
    o.width = o.height = 256;
    o.shadows = UMBRA_SHADOWS_NONE;
    /* Which pixels a tube covers: the clean tubes through a fixed TF. */
    umbra_tf *mask_tf = ramp_tf(20, 60, 1, 1, 1, 1);
    umbra_image *mask = render(clean, mask_tf, &o, NULL);
    umbra_tf *tf = umbra_tf_preset("gray", v);
    umbra_image *img = render(v, tf, &o, NULL);
    double on = 0, off = 0, off_max = 0;
    int non = 0, noff = 0;
    for (int y = 0; y < o.height; y++)
        for (int x = 0; x < o.width; x++) {
            float a = pixel(mask, x, y)[3];
            double l = lum(pixel(img, x, y));
            if (a > 0.9) { on += l; non++; }
            else if (a < 0.001) { off += l; noff++; off_max = fmax(off_max, pixel(img, x, y)[3]); }
        }
    on /= non ? non : 1;
    off /= noff ? noff : 1;
    printf("angiogram: background <= %g, ramp %g..%g; tube pixels %d (mean grey %.3f), others %d "
           "(mean grey %.4f, max alpha %.3f)\n", v->background, v->fg_lo, v->fg_hi, non, on, noff, off, off_max);
    CHECK(v->background >= 1 && v->fg_lo > 1, "the noise is background (background %g, ramp from %g)",
          v->background, v->fg_lo);
    CHECK(non > 1000 && on > 0.15, "the tubes are visible: mean grey %.3f over %d pixels", on, non);
    CHECK(noff > 10000 && off < 0.02 && off_max < 0.1,
          "off the tubes the image stays black: mean grey %.4f, max alpha %.3f", off, off_max);
    /* The rule before this one, the ramp over the whole volume's 1st..99th
     * percentile, for the record: its noise is opaque. */
    double lo = v->p01, hi = v->p99 > v->p01 ? v->p99 : v->p01 + 1;
    umbra_tf_color_point oc[2] = {{lo, 0, 0, 0}, {hi, 1, 1, 1}};
    umbra_tf_opacity_point oo[3] = {{lo, 0, .5, 0}, {lo + .05 * (hi - lo), 0, .5, 0}, {hi, .8, .5, 0}};
    umbra_tf *old_tf = umbra_tf_new(oc, 2, oo, 3);
    umbra_image *old = render(v, old_tf, &o, NULL);
    double old_off = 0, old_alpha = 0;
    for (int y = 0; y < o.height; y++)
        for (int x = 0; x < o.width; x++)
            if (pixel(mask, x, y)[3] < 0.001) { old_off += lum(pixel(old, x, y)) / noff; old_alpha += pixel(old, x, y)[3] / noff; }
    printf("angiogram with the ramp over p01..p99 (%g..%g): mean grey off the tubes %.3f, mean alpha %.3f\n", lo, hi, old_off, old_alpha);
    umbra_image_free(old);
    umbra_tf_free(old_tf);
    umbra_image_free(img);
    umbra_image_free(mask);
    umbra_tf_free(tf);
    umbra_tf_free(mask_tf);
    umbra_volume_free(v);
    umbra_volume_free(clean);
}

/* A CT-like volume (int16): air at -1000 around a body of fat (-100) and
 * soft tissue (40) with a bone (700) core, noise of 20 HU; optionally a
 * scanner's padding of -3024 outside a cylinder. */
static umbra_volume *ct_like(int padding)
{
    enum { N = 96 };
    int64_t dims[3] = {N, N, N};
    umbra_volume *v = umbra_volume_new(UMBRA_INT16, dims);
    for (int k = 0; k < N; k++)
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++) {
                double x = i - N / 2.0, y = j - N / 2.0, r = sqrt(x * x + y * y);
                double val = r < 12 ? 700 : r < 28 ? 40 : r < 32 ? -100 : -1000;
                val += 20 * (uniform() + uniform() + uniform() - 1.5);
                if (padding && r > N / 2.0) val = -3024;
                umbra_volume_set(v, i, j, k, val);
            }
    umbra_volume_stats(v);
    return v;
}

/* An MRI-like volume (uint16): dark Rician-like noise (0..~30) around a
 * head of CSF (300), grey (600) and white matter (800). */
static umbra_volume *mri_like(void)
{
    enum { N = 96 };
    int64_t dims[3] = {N, N, N};
    umbra_volume *v = umbra_volume_new(UMBRA_UINT16, dims);
    for (int k = 0; k < N; k++)
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++) {
                double x = i - N / 2.0, y = j - N / 2.0, z = k - N / 2.0, r = sqrt(x * x + y * y + z * z);
                double val = r < 18 ? 800 : r < 30 ? 600 : r < 33 ? 300 : 0;
                val += val > 0 ? 40 * (uniform() - 0.5) : 30 * uniform() * uniform();
                umbra_volume_set(v, i, j, k, val);
            }
    umbra_volume_stats(v);
    return v;
}

static void test_ct_mri(void)
{
    for (int padding = 0; padding <= 1; padding++) {
        umbra_volume *v = ct_like(padding);
        printf("CT-like%s: p01..p99 %g..%g, background <= %g, ramp %g..%g\n", padding ? " (padded)" : "",
               v->p01, v->p99, v->background, v->fg_lo, v->fg_hi);
        CHECK(v->background > -1000 && v->background < -150 && v->fg_lo > -200 && v->fg_lo < 60 && v->fg_hi > 600,
              "CT%s: the ramp (%g..%g) lands on the tissue, the air (below %g) is background",
              padding ? " with padding" : "", v->fg_lo, v->fg_hi, v->background);
        umbra_volume_free(v);
    }
    umbra_volume *v = mri_like();
    printf("MRI-like: p01..p99 %g..%g, background <= %g, ramp %g..%g\n", v->p01, v->p99, v->background, v->fg_lo, v->fg_hi);
    CHECK(v->background >= 20 && v->background < 280 && v->fg_lo > 250 && v->fg_hi > 750,
          "MRI: the ramp (%g..%g) lands on the tissue, the noise (below %g) is background", v->fg_lo, v->fg_hi,
          v->background);
    umbra_volume_free(v);
    /* A volume without a background peak keeps its 1st..99th percentile. */
    int64_t dims[3] = {100, 1, 1};
    v = umbra_volume_new(UMBRA_FLOAT32, dims);
    for (int i = 0; i < 100; i++) umbra_volume_set(v, i, 0, 0, 1000 + 10 * i);
    umbra_volume_stats(v);
    CHECK(v->background < v->min && v->fg_lo == v->p01 && v->fg_hi == v->p99, "no background: %g, %g..%g",
          v->background, v->fg_lo, v->fg_hi);
    umbra_volume_free(v);
}

/* Where the box's corners land, in units of the half image (-1..1 inside):
 * the largest |x| and |y| of the projected corners. */
static void projected_corners(const um_camera *cam, const umbra_volume *v, double *mx, double *my)
{
    *mx = *my = 0;
    for (int c = 0; c < 8; c++) {
        double p[3];
        for (int a = 0; a < 3; a++)
            p[a] = v->origin[a] + ((c >> a) & 1) * (double)(v->dims[a] - 1) * v->spacing[a] - cam->eye[a];
        double u = v3_dot(p, cam->right), w = v3_dot(p, cam->up), d = v3_dot(p, cam->forward);
        if (cam->perspective) { u /= d; w /= d; }
        *mx = fmax(*mx, fabs(u) / cam->half_w);
        *my = fmax(*my, fabs(w) / cam->half_h);
    }
}

/* The default framing: the projected box fills 1/1.05 of the image on its
 * tighter axis and stays inside on the other, for a cube, a slab and a rod,
 * from several directions, orthographic and perspective, square and wide
 * images; and in a rendered image the opaque box's pixels reach as far. */
static void test_framing(void)
{
    const struct { int n[3]; double sp[3]; const char *what; } boxes[] = {
        {{64, 64, 64}, {1, 1, 1}, "cube"},
        {{128, 128, 8}, {1, 1, 1}, "flat slab"},
        {{12, 16, 160}, {1, 1, 1}, "rod"},
        {{40, 30, 20}, {0.5, 2, 7}, "anisotropic box"},
    };
    const double views[][2] = {{0, 0}, {90, 0}, {30, 20}, {-45, 60}, {0, 90}, {200, -35}};
    const int sizes[][2] = {{128, 128}, {160, 96}, {90, 150}};
    double worst_fill = 1, worst_out = 0, old_fill = 1;
    for (size_t b = 0; b < sizeof boxes / sizeof boxes[0]; b++) {
        int64_t dims[3] = {boxes[b].n[0], boxes[b].n[1], boxes[b].n[2]};
        umbra_volume *v = umbra_volume_new(UMBRA_UINT8, dims);
        for (int a = 0; a < 3; a++) { v->spacing[a] = boxes[b].sp[a]; v->origin[a] = 10 * a - 7; }
        memset(v->data, 200, umbra_volume_bytes(v));
        umbra_volume_stats(v);
        for (size_t k = 0; k < sizeof views / sizeof views[0]; k++)
            for (size_t z = 0; z < sizeof sizes / sizeof sizes[0]; z++)
                for (int persp = 0; persp <= 1; persp++) {
                    umbra_render_options o;
                    umbra_render_options_default(&o);
                    o.azimuth = views[k][0];
                    o.elevation = views[k][1];
                    if (views[k][1] == 90) { o.have_view_dir = 1; o.view_dir[0] = 0; o.view_dir[1] = 0; o.view_dir[2] = -1;
                                             o.up[0] = 0; o.up[1] = 1; o.up[2] = 0; }
                    o.width = sizes[z][0];
                    o.height = sizes[z][1];
                    if (persp) o.perspective_fov = 30;
                    um_camera cam;
                    CHECK(um_camera_setup(&cam, &o, v) == 0, "camera: %s", umbra_error());
                    double mx, my;
                    projected_corners(&cam, v, &mx, &my);
                    double fill = fmax(mx, my);
                    worst_fill = fmin(worst_fill, fill);
                    worst_out = fmax(worst_out, fill);
                    CHECK(fabs(fill - 1 / 1.05) < 1e-9, "%s, view %g,%g, %dx%d%s: the box reaches %.4f of the "
                          "half image on its tighter axis (want %.4f)", boxes[b].what, views[k][0], views[k][1],
                          o.width, o.height, persp ? ", perspective" : "", fill, 1 / 1.05);
                    if (!persp) {
                        /* The rule before: half the bounding-box diagonal. */
                        o.parallel_scale = 0;
                        double r2 = 0;
                        for (int a = 0; a < 3; a++) r2 += 0.25 * pow((dims[a] - 1) * v->spacing[a], 2);
                        old_fill = fmin(old_fill, fill * cam.half_h / sqrt(r2));
                    }
                    /* --parallel-scale still wins. */
                    o.parallel_scale = 1000;
                    o.perspective_fov = 0;
                    um_camera_setup(&cam, &o, v);
                    CHECK(cam.half_h == 1000, "--parallel-scale wins: half height %g", cam.half_h);
                }
        /* Rendered: the opaque box's pixels span the fitted extent, and the
         * image's border stays empty. */
        umbra_render_options o;
        umbra_render_options_default(&o);
        o.width = 160;
        o.height = 96;
        o.azimuth = 30;
        o.elevation = 20;
        o.shadows = UMBRA_SHADOWS_NONE;
        umbra_tf *tf = constant_tf(1, 1, 1, 1);
        umbra_image *img = render(v, tf, &o, NULL);
        int x0 = o.width, x1 = -1, y0 = o.height, y1 = -1;
        for (int y = 0; y < o.height; y++)
            for (int x = 0; x < o.width; x++)
                if (pixel(img, x, y)[3] > 0.5) {
                    x0 = x < x0 ? x : x0; x1 = x > x1 ? x : x1;
                    y0 = y < y0 ? y : y0; y1 = y > y1 ? y : y1;
                }
        double fx = (x1 - x0 + 1.0) / o.width, fy = (y1 - y0 + 1.0) / o.height;
        printf("framing, %s from 30,20 in 160x96: the box covers %.3f of the width, %.3f of the height\n",
               boxes[b].what, fx, fy);
        CHECK(x0 > 0 && y0 > 0 && x1 < o.width - 1 && y1 < o.height - 1, "%s: the box stays off the border "
              "(%d..%d, %d..%d)", boxes[b].what, x0, x1, y0, y1);
        CHECK(fmax(fx, fy) > 1 / 1.05 - 3.0 / o.height, "%s: the box spans %.3f x %.3f of the image",
              boxes[b].what, fx, fy);
        umbra_image_free(img);
        umbra_tf_free(tf);
        umbra_volume_free(v);
    }
    printf("framing: the projected box reaches %.4f..%.4f of the half image (1/1.05 = %.4f); half the "
           "diagonal gave as little as %.3f\n", worst_fill, worst_out, 1 / 1.05, old_fill);
}

static void print_files(int argc, char **argv)
{
    for (int i = 1; i < argc; i++) {
        umbra_load_options lo;
        umbra_load_options_default(&lo);
        lo.quiet = 1;
        umbra_volume *v = umbra_volume_load(argv[i], &lo);
        if (!v) { printf("%s: %s\n", argv[i], umbra_error()); continue; }
        if (!v->have_stats) umbra_volume_stats(v);
        printf("%s: %s range %g..%g, p01..p99 %g..%g, background <= %g, ramp %g..%g\n", argv[i],
               umbra_type_name(v->type), v->min, v->max, v->p01, v->p99, v->background, v->fg_lo, v->fg_hi);
        umbra_volume_free(v);
    }
}

int main(int argc, char **argv)
{
    if (argc > 1) { print_files(argc, argv); return 0; }
    test_angiogram();
    test_ct_mri();
    test_framing();
    return check_finish("test_defaults");
}
