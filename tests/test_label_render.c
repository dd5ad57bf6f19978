/* test_label_render.c -- label maps rendered and overlaid: voxels are
 * classified before they are interpolated (no colour of a label between
 * two others), the overlay reduces to either medium alone, shadows come
 * from both media, a labelled sphere's surface is smooth, bad inputs are
 * refused, and the TotalSegmentator example renders with its table. */
#define _DEFAULT_SOURCE
#include "testutil.h"
#include "render/core/label_field.h"

#include <stdio.h>

enum { N = 40 };

static const umbra_shadows methods[4] = {UMBRA_SHADOWS_NONE, UMBRA_SHADOWS_RAYMARCH, UMBRA_SHADOWS_LIGHTVOLUME,
                                         UMBRA_SHADOWS_HALFANGLE};

static umbra_volume *label_volume(umbra_type type, int n, int (*f)(int, int, int))
{
    int64_t dims[3] = {n, n, n};
    umbra_volume *v = umbra_volume_new(type, dims);
    if (!v) { fprintf(stderr, "%s\n", umbra_error()); exit(2); }
    for (int k = 0; k < n; k++)
        for (int j = 0; j < n; j++)
            for (int i = 0; i < n; i++) umbra_volume_set(v, i, j, k, f(i, j, k));
    umbra_volume_stats(v);
    return v;
}

/* Label 1 and label 5 side by side along x, touching at x = 19.5. */
static int two_blocks(int x, int y, int z)
{
    if (y < 8 || y > 31 || z < 8 || z > 31) return 0;
    return x >= 6 && x <= 19 ? 1 : x >= 20 && x <= 33 ? 5 : 0;
}

static void options(umbra_render_options *o, umbra_shadows m)
{
    umbra_render_options_default(o);
    o->width = o->height = 80;
    o->shadows = m;
    o->view_dir[0] = 0.3; o->view_dir[1] = 1; o->view_dir[2] = -0.2;
    o->have_view_dir = 1;
    o->specular = 0;                      /* a highlight is white: it would add green */
}

static umbra_labels *rgb_table(void)
{
    static const char json[] = "{\"1\": [1, 0, 0, 1, \"red\"], \"3\": [0, 1, 0, 1, \"green\"], "
                               "\"5\": [0, 0, 1, 1, \"blue\"]}";
    umbra_labels *t = umbra_labels_parse(json, sizeof json - 1, "test table");
    if (!t) { fprintf(stderr, "%s\n", umbra_error()); exit(2); }
    return t;
}

/* Red beside blue, label 3 (green) nowhere: no pixel of any method may
 * show green; pixels along the touching faces mix red and blue. */
static void test_no_between_label(void)
{
    umbra_volume *lab = label_volume(UMBRA_UINT8, N, two_blocks);
    umbra_labels *t = rgb_table();
    for (int mi = 0; mi < 4; mi++)
        for (int sh = 0; sh < 4; sh++) {
            umbra_render_options o;
            options(&o, methods[mi]);
            o.shading = (umbra_shading)sh;
            o.labels = lab;
            o.label_table = t;
            o.labels_only = 1;
            o.label_opacity = 0.3;        /* translucent: rays pass both blocks */
            umbra_tf *tf = constant_tf(1, 1, 1, 1);
            umbra_image *img = render(lab, tf, &o, NULL);
            double gmax = 0, rmax = 0, bmax = 0;
            int red = 0, blue = 0, both = 0;
            for (int i = 0; i < o.width * o.height; i++) {
                gmax = fmax(gmax, img->rgba[4 * i + 1]);
                rmax = fmax(rmax, img->rgba[4 * i]);
                bmax = fmax(bmax, img->rgba[4 * i + 2]);
            }
            for (int i = 0; i < o.width * o.height; i++) {    /* against the brightest: phase shading is dim */
                const float *p = img->rgba + 4 * i;
                red += p[0] > 0.1 * rmax;
                blue += p[2] > 0.1 * bmax;
                both += p[0] > 0.1 * rmax && p[2] > 0.1 * bmax;
            }
            CHECK(gmax == 0, "%s/%s: green %g where only labels 1 and 5 lie", umbra_shadows_name(methods[mi]),
                  umbra_shading_name(o.shading), gmax);
            if (getenv("UMBRA_TEST_VERBOSE")) printf("%s/%s: red %d blue %d mixed %d\n", umbra_shadows_name(methods[mi]), umbra_shading_name(o.shading), red, blue, both);
            CHECK(red > 100 && blue > 100 && both > 20, "%s: red %d, blue %d, mixed %d pixels",
                  umbra_shadows_name(methods[mi]), red, blue, both);
            umbra_image_free(img);
            umbra_tf_free(tf);
        }
    umbra_labels_free(t);
    umbra_volume_free(lab);
}

static double max_diff(const umbra_image *a, const umbra_image *b)
{
    double m = 0;
    for (size_t i = 0; i < (size_t)a->width * a->height * 4; i++) m = fmax(m, fabs(a->rgba[i] - b->rgba[i]));
    return m;
}

/* Label opacity 0: the intensity render alone; a clear TF: the labels
 * alone. Both within float rounding (the overlay takes the scalar code,
 * whose twins are bit-identical). */
static void test_overlay_limits(void)
{
    umbra_volume *vol = make_volume(N, N, N, blobs);
    umbra_volume *lab = label_volume(UMBRA_UINT8, N, two_blocks);
    umbra_labels *t = rgb_table();
    umbra_tf *tf = ramp_tf(20, 80, 0.4, 0.9, 0.8, 0.6), *clear = constant_tf(0, 1, 1, 1);
    for (int mi = 0; mi < 4; mi++) {
        umbra_render_options o;
        options(&o, methods[mi]);
        umbra_image *alone = render(vol, tf, &o, NULL);
        o.labels = lab;
        o.label_table = t;
        o.label_opacity = 0;
        umbra_image *zero = render(vol, tf, &o, NULL);
        CHECK(max_diff(zero, alone) < 1e-6, "%s: label opacity 0 differs from the intensity alone by %g",
              umbra_shadows_name(methods[mi]), max_diff(zero, alone));
        o.label_opacity = 0.5;
        umbra_image *over = render(vol, clear, &o, NULL);
        o.labels_only = 1;
        umbra_image *only = render(vol, tf, &o, NULL);
        CHECK(max_diff(over, only) < 1e-6, "%s: a clear TF's overlay differs from the labels alone by %g",
              umbra_shadows_name(methods[mi]), max_diff(over, only));
        CHECK(rel_rmse(only, alone) > 0.1, "%s: the labels drew nothing", umbra_shadows_name(methods[mi]));
        umbra_image_free(alone);
        umbra_image_free(zero);
        umbra_image_free(over);
        umbra_image_free(only);
    }
    umbra_tf_free(tf);
    umbra_tf_free(clear);
    umbra_labels_free(t);
    umbra_volume_free(lab);
    umbra_volume_free(vol);
}

/* An intensity slab facing the viewer (y 24..30) and, between it and the
 * light (above, on the viewer's side), a label block (y 12..18, z 30..36,
 * x 4..16) whose shadow falls on the slab about 18 voxels lower. */
static double slab(double x, double y, double z) { (void)x; (void)z; return y >= 24 && y <= 30 ? 1.0 : 0.0; }
static int front_block(int x, int y, int z) { return x >= 4 && x <= 16 && y >= 12 && y <= 18 && z >= 30 && z <= 36 ? 2 : 0; }

/* The slab's pixels (opaque, grey: the label is pure red) that are less
 * than half as bright (green) as without the block. */
static int darkened(const umbra_image *img, const umbra_image *ref)
{
    int n = 0;
    for (int i = 0; i < img->width * img->height; i++) {
        const float *p = img->rgba + 4 * i, *q = ref->rgba + 4 * i;
        if (p[3] > 0.9f && p[1] > 0.f && p[0] - p[1] < 0.01f && p[1] < 0.5f * q[1]) n++;
    }
    return n;
}

static void test_shadows_from_both(void)
{
    umbra_volume *vol = make_volume(N, N, N, slab);
    umbra_volume *lab = label_volume(UMBRA_INT16, N, front_block);
    umbra_tf *tf = ramp_tf(0.2, 0.5, 1, 1, 1, 1);
    static const char json[] = "{\"2\": [1, 0, 0, 1, \"red\"]}";
    umbra_labels *red = umbra_labels_parse(json, sizeof json - 1, "red");
    for (int mi = 0; mi < 4; mi++) {
        umbra_render_options o;
        options(&o, methods[mi]);
        o.view_dir[0] = 0; o.view_dir[1] = 1; o.view_dir[2] = 0;
        o.shading = UMBRA_SHADING_ISOTROPIC;
        o.ambient = 0.1; o.diffuse = 0.9;
        o.have_light_dir = 1;
        o.light_dir[0] = 0; o.light_dir[1] = -0.5; o.light_dir[2] = 1;
        o.labels = lab;
        o.label_table = red;
        o.label_opacity = 0;
        umbra_image *ref = render(vol, tf, &o, NULL);
        o.label_opacity = 1;
        umbra_image *img = render(vol, tf, &o, NULL);
        const int n = darkened(img, ref);
        printf("shadows from both: %s darkens %d slab pixels\n", umbra_shadows_name(methods[mi]), n);
        if (methods[mi] == UMBRA_SHADOWS_NONE) CHECK(n == 0, "none: %d slab pixels darkened", n);
        else CHECK(n > 150, "%s: the label block darkens %d of the slab's pixels", umbra_shadows_name(methods[mi]), n);
        umbra_image_free(img);
        umbra_image_free(ref);
    }
    umbra_labels_free(red);
    umbra_tf_free(tf);
    umbra_volume_free(lab);
    umbra_volume_free(vol);
}

/* A sphere of radius R about the box's centre: a label, and the same
 * sphere as a smooth field (1 inside, 0 outside, linear over a voxel). */
enum { S = 48 };
#define R 15.3
static double dist_c(double x, double y, double z)
{
    const double c = (S - 1) / 2.0;
    return sqrt((x - c) * (x - c) + (y - c) * (y - c) + (z - c) * (z - c));
}
static int sphere_label(int x, int y, int z) { return dist_c(x, y, z) <= R ? 1 : 0; }
static double sphere_field(double x, double y, double z) { return fmin(1, fmax(0, R + 0.5 - dist_c(x, y, z))); }

/* The silhouette's radius (alpha 0.5, interpolated along the ray from the
 * image centre) at 720 angles: its mean and its RMS about the mean. */
static void silhouette(const umbra_image *img, double *mean, double *rms)
{
    double r[720], s = 0, s2 = 0;
    const double cx = img->width / 2.0, cy = img->height / 2.0;
    for (int k = 0; k < 720; k++) {
        const double a = k * M_PI / 360, dx = cos(a), dy = sin(a);
        double prev = 1, rr = 0;
        for (double t = 0; t < cx; t += 0.25) {
            const int x = (int)(cx + t * dx), y = (int)(cy + t * dy);
            const double al = pixel(img, x, y)[3];
            if (al < 0.5) { rr = t - 0.25 * (0.5 - al) / fmax(prev - al, 1e-9); break; }
            prev = al;
        }
        r[k] = rr;
        s += rr;
    }
    *mean = s / 720;
    for (int k = 0; k < 720; k++) s2 += (r[k] - *mean) * (r[k] - *mean);
    *rms = sqrt(s2 / 720);
}

/* Shading roughness: the mean absolute difference of red between
 * neighbouring pixels well inside the disc (radius below rmax). */
static double roughness(const umbra_image *img, double rmax)
{
    double s = 0;
    int n = 0;
    for (int y = 1; y < img->height; y++)
        for (int x = 1; x < img->width; x++) {
            const double dx = x - img->width / 2.0, dy = y - img->height / 2.0;
            if (dx * dx + dy * dy > rmax * rmax) continue;
            s += fabs(pixel(img, x, y)[0] - pixel(img, x - 1, y)[0]) + fabs(pixel(img, x, y)[0] - pixel(img, x, y - 1)[0]);
            n += 2;
        }
    return s / n;
}

static void test_smooth_sphere(void)
{
    int64_t dims[3] = {S, S, S};
    umbra_volume *lab = umbra_volume_new(UMBRA_UINT8, dims);
    for (int k = 0; k < S; k++)
        for (int j = 0; j < S; j++)
            for (int i = 0; i < S; i++) umbra_volume_set(lab, i, j, k, sphere_label(i, j, k));
    umbra_volume_stats(lab);
    umbra_volume *field = make_volume(S, S, S, sphere_field);
    static const char json[] = "{\"1\": [1, 1, 1, 1, \"white\"]}";
    umbra_labels *t = umbra_labels_parse(json, sizeof json - 1, "white");
    umbra_tf *tf = ramp_tf(0.3, 0.5, 1, 1, 1, 1);
    umbra_render_options o;
    options(&o, UMBRA_SHADOWS_NONE);
    o.width = o.height = 160;
    o.view_dir[0] = 0.37; o.view_dir[1] = 1; o.view_dir[2] = -0.21;
    o.jitter = 0;
    umbra_image *smooth = render(field, tf, &o, NULL);
    o.labels = lab;
    o.label_table = t;
    o.labels_only = 1;
    umbra_image *img = render(lab, tf, &o, NULL);
    if (getenv("UMBRA_TEST_DUMP")) {          /* to look at them */
        umbra_image_write(smooth, "/tmp/label_sphere_field.png", NULL, 0);
        umbra_image_write(img, "/tmp/label_sphere_label.png", NULL, 0);
    }
    double m0, r0, m1, r1;
    silhouette(smooth, &m0, &r0);
    silhouette(img, &m1, &r1);
    /* pixels per voxel: the image's 160 pixels span the box's projection */
    const double ppv = 2 * m0 / (2 * R + 1);
    const double g0 = roughness(smooth, 0.8 * m0), g1 = roughness(img, 0.8 * m0);
    printf("sphere: silhouette radius %.2f px (label) vs %.2f (field), RMS %.3f vs %.3f px (%.2f px per voxel); "
           "shading roughness %.4f vs %.4f\n", m1, m0, r1, r0, ppv, g1, g0);
    /* The surface at the nearest-label boundary (um_label_edge): measured
     * 0.11 px off, 0.04 voxel (the plain interpolation: 1.6 px). */
    CHECK(fabs(m1 - m0) < 0.2 * ppv, "the labelled sphere's radius %g px is off the field's %g", m1, m0);
    CHECK(r1 < 0.25 * ppv, "the labelled sphere's silhouette is a staircase: RMS %g px (%g px per voxel)", r1, ppv);
    CHECK(g1 < 1.6 * g0 + 0.002, "the labelled sphere's shading is rough: %g against the field's %g", g1, g0);
    umbra_image_free(img);
    umbra_image_free(smooth);
    umbra_tf_free(tf);
    umbra_labels_free(t);
    umbra_volume_free(field);
    umbra_volume_free(lab);
}

/* The labels' gradient at the voxels (one weighted sum over the voxels,
 * what the shading interpolates) is its definition's (24 trilinear
 * samples clamped to the box), to float rounding, at every voxel of a
 * field of many labels, the faces' included. */
static int speckle(int x, int y, int z) { return (x * 7 + y * 13 + z * 5) % 11 < 4 ? (x + y + z) % 6 : 0; }

static void test_gradient_forms(void)
{
    umbra_volume *lab = label_volume(UMBRA_UINT16, 24, speckle);
    um_label_field L;
    if (um_label_field_init(&L, lab, 5, NULL, 0.7, 0, 1, 1.f)) { CHECK(0, "%s", umbra_error()); return; }
    double vworst = 0;
    for (int64_t z = 0; z < 24; z++)
        for (int64_t y = 0; y < 24; y++)
            for (int64_t x = 0; x < 24; x++) {
                const int64_t i[3] = {x, y, z};
                const float p[3] = {(float)x, (float)y, (float)z};
                float a[3], b[3];
                um_label_gradient_voxel(&L, i, a);
                um_label_gradient_generic(&L, p, b);
                for (int k = 0; k < 3; k++) vworst = fmax(vworst, fabs(a[k] - b[k]));
            }
    CHECK(vworst < 1e-4, "at the voxels the forms differ by %g", vworst);
    um_label_field_free(&L);
    umbra_volume_free(lab);
}

static int render_fails(const umbra_volume *vol, const umbra_render_options *o, const char *words)
{
    umbra_tf *tf = constant_tf(0.5, 1, 1, 1);
    umbra_image *img = umbra_image_new(o->width, o->height);
    umbra_renderer *r = umbra_renderer_new();
    const int rc = umbra_render(r, vol, tf, o, img, NULL);
    const int ok = rc != 0 && strstr(umbra_error(), words) != NULL;
    if (!ok) fprintf(stderr, "expected a refusal with '%s', got %d: %s\n", words, rc, umbra_error());
    umbra_renderer_free(r);
    umbra_image_free(img);
    umbra_tf_free(tf);
    return ok;
}

static int neg(int x, int y, int z) { return x == 3 && y == 4 && z == 5 ? -1 : 1; }

static void test_refused(void)
{
    umbra_volume *vol = make_volume(N, N, N, blobs);
    umbra_volume *lab = label_volume(UMBRA_UINT8, N, two_blocks);
    umbra_render_options o;
    options(&o, UMBRA_SHADOWS_NONE);
    int64_t d2[3] = {N, N, N - 1};
    umbra_volume *small = umbra_volume_new(UMBRA_UINT8, d2);
    o.labels = small;
    CHECK(render_fails(vol, &o, "share one grid"), "a label map of other dims");
    umbra_volume *moved = label_volume(UMBRA_UINT8, N, two_blocks);
    moved->origin[1] = 2.5;
    o.labels = moved;
    CHECK(render_fails(vol, &o, "origin"), "a label map elsewhere");
    o.labels = vol;                       /* float data */
    CHECK(render_fails(vol, &o, "integers"), "a float label map");
    umbra_volume *bad = label_volume(UMBRA_INT16, N, neg);
    o.labels = bad;
    CHECK(render_fails(vol, &o, "-1"), "a negative label");
    o.labels = lab;
    o.mode = UMBRA_MODE_MIP;
    CHECK(render_fails(vol, &o, "composite"), "labels with --mode mip");
    o.mode = UMBRA_MODE_COMPOSITE;
    o.label_opacity = 1.5;
    CHECK(render_fails(vol, &o, "label opacity"), "label opacity 1.5");
    o.label_opacity = 1;
    o.classify = UMBRA_CLASSIFY_PREINTEGRATED;
    CHECK(render_fails(vol, &o, "pre-integrated"), "labels pre-integrated");
    o.classify = UMBRA_CLASSIFY_POST;
    o.labels = NULL;
    o.labels_only = 1;
    CHECK(render_fails(vol, &o, "label map"), "labels_only without labels");
    umbra_volume_free(bad);
    umbra_volume_free(moved);
    umbra_volume_free(small);
    umbra_volume_free(lab);
    umbra_volume_free(vol);
}

/* The abdominal CT with its TotalSegmentator map: 117 labels with names
 * and colours; the overlay renders with every method; with only the
 * spleen left visible its table colour (pure green) is what shows, on the
 * patient's left (the image's right seen from anterior). */
static void test_totalseg(void)
{
    const char *ct = UMBRA_SHARED_DATA "/totalseg_example/example_ct_sm.nii.gz";
    const char *seg = UMBRA_SHARED_DATA "/totalseg_example/example_seg.nii.gz";
    umbra_volume *vol = umbra_volume_load(ct, NULL), *lab = umbra_volume_load(seg, NULL);
    umbra_labels *t = umbra_labels_load(seg);
    if (!vol || !lab || !t) {
        CHECK(0, "cannot load the example: %s", umbra_error());
        return;
    }
    CHECK(t->count == 117, "%d labels", t->count);
    const umbra_label *spleen = umbra_labels_find(t, 1);
    CHECK(spleen && !strcmp(spleen->name, "spleen"), "label 1 is '%s'", spleen ? spleen->name : "(none)");
    umbra_tf *tf = umbra_tf_preset("ct-bone", vol);
    umbra_render_options o;
    for (int mi = 0; mi < 4; mi++) {
        options(&o, methods[mi]);
        o.have_view_dir = 0;
        o.named_view = UMBRA_VIEW_ANTERIOR;
        o.labels = lab;
        o.label_table = t;
        umbra_image *img = render(vol, tf, &o, NULL);
        double cover = 0;
        for (int i = 0; i < o.width * o.height; i++) cover += img->rgba[4 * i + 3] > 0.5f;
        CHECK(cover > 0.1 * o.width * o.height, "%s: the overlay covers %g pixels", umbra_shadows_name(methods[mi]), cover);
        umbra_image_free(img);
    }
    for (int i = 0; i < t->count; i++)
        if (t->label[i].value != 1) t->label[i].rgba[3] = 0;
    options(&o, UMBRA_SHADOWS_NONE);
    o.have_view_dir = 0;
    o.named_view = UMBRA_VIEW_ANTERIOR;
    o.shading = UMBRA_SHADING_ISOTROPIC;
    o.ambient = 1;
    o.diffuse = 0;
    o.labels = lab;
    o.label_table = t;
    o.labels_only = 1;
    umbra_image *img = render(vol, tf, &o, NULL);
    int green = 0, other = 0, right = 0;
    for (int y = 0; y < o.height; y++)
        for (int x = 0; x < o.width; x++) {
            const float *p = pixel(img, x, y);
            if (p[3] < 0.5f) continue;
            if (p[3] > 0.98f && fabs(p[1] - p[3]) < 0.02 && p[0] < 0.01f && p[2] < 0.01f) {
                green++;
                right += x > o.width / 2;
            } else if (p[0] > 0.01f || p[2] > 0.01f) {
                other++;
            }
        }
    CHECK(green > 30 && other == 0 && right == green, "the spleen: %d green pixels (%d on the right), %d others",
          green, right, other);
    umbra_image_free(img);
    umbra_tf_free(tf);
    umbra_labels_free(t);
    umbra_volume_free(lab);
    umbra_volume_free(vol);
}

int main(void)
{
    test_no_between_label();
    test_overlay_limits();
    test_shadows_from_both();
    test_smooth_sphere();
    test_gradient_forms();
    test_refused();
    test_totalseg();
    return check_finish("test_label_render");
}
