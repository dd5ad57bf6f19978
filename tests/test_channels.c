/* test_channels.c -- channels (render options nchannels, channel,
 * channel_tf) are independent media: two channels that no ray (view or
 * light) meets together render as the sum of their single renders; one
 * channel above another shadows it; a clear channel changes nothing;
 * empty-space skipping changes nothing; labels overlay channels;
 * a MetaImage's two channels and the carotid's three velocity components
 * render; bad channels are refused. Colour from the data (options color,
 * --rgba): constant colour volumes render as a TF of that colour. */
#define _DEFAULT_SOURCE
#include "testutil.h"
#include "testfiles.h"

#include <stdio.h>
#include <unistd.h>

enum { N = 40, W = 64 };

static const umbra_shadows methods[4] = {UMBRA_SHADOWS_NONE, UMBRA_SHADOWS_RAYMARCH, UMBRA_SHADOWS_LIGHTVOLUME,
                                         UMBRA_SHADOWS_HALFANGLE};

/* A ball of value 100 falling off to 0 over 3 voxels around c, 0 beyond:
 * nothing outside radius r + 3. */
static double ball_at(double x, double y, double z, double cx, double cy, double cz, double r)
{
    const double d = sqrt((x - cx) * (x - cx) + (y - cy) * (y - cy) + (z - cz) * (z - cz));
    return d <= r ? 100 : d >= r + 3 ? 0 : 100 * (r + 3 - d) / 3;
}

/* Two balls apart along x (left, right) and one above the left along z
 * (top): seen along y and lit along z, left and right share no ray. */
static double left(double x, double y, double z) { return ball_at(x, y, z, 11, 20, 14, 6); }
static double right(double x, double y, double z) { return ball_at(x, y, z, 29, 20, 14, 6); }
static double top(double x, double y, double z) { return ball_at(x, y, z, 11, 20, 30, 6); }

static void options(umbra_render_options *o, umbra_shadows m)
{
    umbra_render_options_default(o);
    o->width = o->height = W;
    o->shadows = m;
    o->view_dir[0] = 0; o->view_dir[1] = 1; o->view_dir[2] = 0;
    o->have_view_dir = 1;
    o->up[0] = 0; o->up[1] = 0; o->up[2] = 1;
    o->perspective_fov = 0;               /* parallel rays: no ray passes both balls */
    o->light_dir[0] = 0; o->light_dir[1] = 0; o->light_dir[2] = 1;
    o->have_light_dir = 1;
}

static double max_diff(const umbra_image *a, const umbra_image *b)
{
    double m = 0;
    for (size_t i = 0; i < (size_t)a->width * a->height * 4; i++) m = fmax(m, fabs(a->rgba[i] - b->rgba[i]));
    return m;
}

static double total(const umbra_image *a, int ch)
{
    double s = 0;
    for (size_t i = 0; i < (size_t)a->width * a->height; i++) s += a->rgba[4 * i + ch];
    return s;
}

/* Two channels in one pass: vol with tf, and b with tb. */
static umbra_image *render2(const umbra_volume *vol, const umbra_tf *tf, const umbra_volume *b, const umbra_tf *tb,
                            umbra_render_options *o)
{
    o->nchannels = 2;
    o->channel[0] = vol;
    o->channel_tf[0] = tf;
    o->channel[1] = b;
    o->channel_tf[1] = tb;
    umbra_image *img = render(vol, tf, o, NULL);
    o->nchannels = 0;
    return img;
}

/* Left and right never meet on a ray: the composite is the sum of the two
 * single renders (premultiplied RGBA), for every shadow method. */
static void test_sum(void)
{
    umbra_volume *a = make_volume(N, N, N, left), *b = make_volume(N, N, N, right);
    umbra_tf *ta = ramp_tf(10, 90, 0.6, 1.0, 0.3, 0.2), *tb = ramp_tf(10, 90, 0.4, 0.2, 0.5, 1.0);
    for (int mi = 0; mi < 4; mi++)
        for (int sh = 0; sh < 2; sh++) {
            umbra_render_options o;
            options(&o, methods[mi]);
            o.shading = sh ? UMBRA_SHADING_PHONG : UMBRA_SHADING_ISOTROPIC;
            umbra_image *ia = render(a, ta, &o, NULL), *ib = render(b, tb, &o, NULL);
            umbra_image *both = render2(a, ta, b, tb, &o);
            double worst = 0, lit = 0;
            for (size_t i = 0; i < (size_t)W * W * 4; i++) {
                worst = fmax(worst, fabs(both->rgba[i] - (ia->rgba[i] + ib->rgba[i])));
                lit = fmax(lit, both->rgba[i]);
            }
            CHECK(worst < 1e-5 && lit > 0.2 && total(ia, 3) > 20 && total(ib, 3) > 20,
                  "%s/%s: composite - (left + right) up to %g (brightest %g)", umbra_shadows_name(methods[mi]),
                  umbra_shading_name(o.shading), worst, lit);
            umbra_image_free(ia);
            umbra_image_free(ib);
            umbra_image_free(both);
        }
    umbra_tf_free(ta);
    umbra_tf_free(tb);
    umbra_volume_free(a);
    umbra_volume_free(b);
}

/* The top ball lies between the light and the left one, in other pixels:
 * with raymarched shadows the left ball darkens by its shadow, without
 * shadows nothing changes. */
static void test_shadow(void)
{
    umbra_volume *a = make_volume(N, N, N, left), *t = make_volume(N, N, N, top);
    umbra_tf *ta = ramp_tf(10, 90, 0.6, 1.0, 1.0, 1.0), *tt = ramp_tf(10, 90, 0.9, 1.0, 1.0, 1.0);
    for (int sh = 0; sh < 2; sh++) {
        umbra_render_options o;
        options(&o, sh ? UMBRA_SHADOWS_RAYMARCH : UMBRA_SHADOWS_NONE);
        o.shading = UMBRA_SHADING_ISOTROPIC;
        umbra_image *ia = render(a, ta, &o, NULL), *it = render(t, tt, &o, NULL);
        umbra_image *both = render2(a, ta, t, tt, &o);
        /* The left ball's pixels: the lower half of the image (z < 20). */
        double alone = 0, with = 0, cover = 0;
        for (int y = W / 2; y < W; y++)
            for (int x = 0; x < W; x++) {
                alone += pixel(ia, x, y)[0];
                with += pixel(both, x, y)[0];
                cover += pixel(it, x, y)[3];
            }
        if (sh)
            CHECK(alone > 10 && with < 0.8 * alone && cover == 0,
                  "raymarch: the left ball under the top one %g, alone %g (top's cover there %g)", with, alone, cover);
        else
            CHECK(alone > 10 && fabs(with - alone) < 1e-4 * alone, "no shadows: the left ball %g, alone %g", with,
                  alone);
        umbra_image_free(ia);
        umbra_image_free(it);
        umbra_image_free(both);
    }
    umbra_tf_free(ta);
    umbra_tf_free(tt);
    umbra_volume_free(a);
    umbra_volume_free(t);
}

/* A channel whose TF is clear everywhere: the other channel alone, for
 * every method, even where the two overlap. */
static void test_clear(void)
{
    umbra_volume *a = make_volume(N, N, N, blobs), *b = make_volume(N, N, N, left);
    umbra_tf *ta = ramp_tf(20, 80, 0.4, 0.9, 0.8, 0.6), *clear = constant_tf(0, 1, 0, 0);
    for (int mi = 0; mi < 4; mi++) {
        umbra_render_options o;
        options(&o, methods[mi]);
        umbra_image *alone = render(a, ta, &o, NULL), *both = render2(a, ta, b, clear, &o);
        const double d = max_diff(alone, both);
        CHECK(d < 1e-6 && total(alone, 3) > 20, "%s: a clear channel changes the image by %g",
              umbra_shadows_name(methods[mi]), d);
        umbra_image_free(alone);
        umbra_image_free(both);
    }
    umbra_tf_free(ta);
    umbra_tf_free(clear);
    umbra_volume_free(a);
    umbra_volume_free(b);
}

/* Overlapping channels with empty-space skipping and without: the same
 * image (a cell is skipped only where every medium is empty). */
static void test_skipping(void)
{
    umbra_volume *a = make_volume(N, N, N, blobs), *b = make_volume(N, N, N, left), *t = make_volume(N, N, N, top);
    umbra_tf *ta = ramp_tf(60, 90, 0.4, 0.9, 0.8, 0.6), *tb = ramp_tf(10, 90, 0.5, 0.2, 0.4, 1.0),
             *tt = ramp_tf(10, 90, 0.5, 1.0, 0.4, 0.2);
    const umbra_debug_options none = {.no_empty_skip = 1};
    for (int mi = 0; mi < 4; mi++) {
        umbra_render_options o;
        options(&o, methods[mi]);
        o.nchannels = 3;
        o.channel[1] = b;
        o.channel_tf[1] = tb;
        o.channel[2] = t;
        o.channel_tf[2] = tt;
        umbra_image *skip = render(a, ta, &o, NULL), *all = render_debug(a, ta, &o, &none, NULL);
        const double d = max_diff(skip, all);
        CHECK(d < 1e-5 && total(skip, 3) > 20, "%s: 3 channels with and without skipping differ by %g",
              umbra_shadows_name(methods[mi]), d);
        umbra_image_free(skip);
        umbra_image_free(all);
    }
    umbra_tf_free(ta);
    umbra_tf_free(tb);
    umbra_tf_free(tt);
    umbra_volume_free(a);
    umbra_volume_free(b);
    umbra_volume_free(t);
}

/* A label map over two channels: at label opacity 0 the channels alone;
 * opaque labels change the image. */
static void test_with_labels(void)
{
    umbra_volume *a = make_volume(N, N, N, left), *b = make_volume(N, N, N, right);
    int64_t dims[3] = {N, N, N};
    umbra_volume *lab = umbra_volume_new(UMBRA_UINT8, dims);
    if (!lab) { CHECK(0, "label volume"); return; }
    for (int k = 0; k < N; k++)
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++) umbra_volume_set(lab, i, j, k, i >= 16 && i < 24 && k < 20);
    umbra_volume_stats(lab);
    umbra_tf *ta = ramp_tf(10, 90, 0.6, 1.0, 0.3, 0.2), *tb = ramp_tf(10, 90, 0.4, 0.2, 0.5, 1.0);
    for (int mi = 0; mi < 4; mi++) {
        umbra_render_options o;
        options(&o, methods[mi]);
        umbra_image *plain = render2(a, ta, b, tb, &o);
        o.labels = lab;
        o.label_opacity = 0;
        umbra_image *zero = render2(a, ta, b, tb, &o);
        o.label_opacity = 1;
        umbra_image *over = render2(a, ta, b, tb, &o);
        const double d0 = max_diff(plain, zero), d1 = max_diff(plain, over);
        CHECK(d0 < 1e-6 && d1 > 0.1, "%s: labels at opacity 0 change the channels by %g, opaque by %g",
              umbra_shadows_name(methods[mi]), d0, d1);
        umbra_image_free(plain);
        umbra_image_free(zero);
        umbra_image_free(over);
    }
    umbra_tf_free(ta);
    umbra_tf_free(tb);
    umbra_volume_free(a);
    umbra_volume_free(b);
    umbra_volume_free(lab);
}

static umbra_volume *load(const char *path, int comp)
{
    umbra_load_options o;
    umbra_load_options_default(&o);
    o.quiet = 1;
    o.have_component = 1;
    o.component = comp;
    return umbra_volume_load(path, &o);
}

/* A MetaImage with two interleaved channels: each channel through its own
 * TF, both in one image; red from channel 0, blue from channel 1. */
static void test_mhd(void)
{
    static uint8_t d[N * N * N * 2];
    for (int k = 0; k < N; k++)
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++) {
                const size_t at = 2 * (i + N * ((size_t)j + N * k));
                d[at] = (uint8_t)(2.5 * left(i, j, k));
                d[at + 1] = (uint8_t)(2.5 * right(i, j, k));
            }
    char head[300];
    snprintf(head, sizeof head, "ObjectType = Image\nNDims = 3\nDimSize = %d %d %d\nElementType = MET_UCHAR\n"
             "ElementNumberOfChannels = 2\nElementDataFile = two.raw\n", N, N, N);
    write_text("two.mhd", head);
    write_bytes("two.raw", d, sizeof d);
    umbra_volume *c0 = load(tmp_path("two.mhd"), 0), *c1 = load(tmp_path("two.mhd"), 1);
    CHECK(c0 && c1, "the two channels load: %s", umbra_error());
    if (!c0 || !c1) return;
    umbra_tf *red = ramp_tf(20, 250, 0.8, 1, 0, 0), *blue = ramp_tf(20, 250, 0.8, 0, 0, 1);
    umbra_render_options o;
    options(&o, UMBRA_SHADOWS_RAYMARCH);
    o.specular = 0;                       /* a highlight is white */
    umbra_image *img = render2(c0, red, c1, blue, &o);
    /* The balls lie apart across the view: red and blue each over many
     * pixels, never in one. */
    double red_sum = 0, blue_sum = 0;
    int mixed = 0;
    for (int i = 0; i < W * W; i++) {
        const float *p = img->rgba + 4 * i;
        red_sum += p[0];
        blue_sum += p[2];
        mixed += p[0] > 1e-4f && p[2] > 1e-4f;
        mixed += p[1] > 1e-4f;
    }
    CHECK(red_sum > 50 && blue_sum > 50 && mixed == 0, "two MetaImage channels: red %g, blue %g, %d pixels mixed",
          red_sum, blue_sum, mixed);
    umbra_image_free(img);
    umbra_tf_free(red);
    umbra_tf_free(blue);
    umbra_volume_free(c0);
    umbra_volume_free(c1);
}

/* The carotid's velocity, its three components as red, green and blue
 * channels over their symmetric range. */
static void test_carotid(void)
{
    const char *path = UMBRA_SHARED_DATA "/carotid/carotid.vtk";
    if (access(path, R_OK)) { printf("carotid: not found, skipped\n"); return; }
    umbra_volume *c[3];
    umbra_tf *tf[3];
    for (int k = 0; k < 3; k++) {
        c[k] = load(path, k);
        CHECK(c[k] != NULL, "carotid component %d: %s", k, umbra_error());
        if (!c[k]) return;
        const double m = fmax(fabs(c[k]->min), fabs(c[k]->max));
        umbra_tf_color_point col[1] = {{0, k == 0, k == 1, k == 2}};
        umbra_tf_opacity_point op[3] = {{-m, 0.6, 0.5, 0}, {0, 0, 0.5, 0}, {m, 0.6, 0.5, 0}};
        tf[k] = umbra_tf_new(col, 1, op, 3);
    }
    umbra_render_options o;
    umbra_render_options_default(&o);
    o.width = o.height = W;
    o.shadows = UMBRA_SHADOWS_LIGHTVOLUME;
    o.nchannels = 3;
    for (int k = 0; k < 3; k++) {
        o.channel[k] = c[k];
        o.channel_tf[k] = tf[k];
    }
    umbra_image *img = render(c[0], tf[0], &o, NULL);
    CHECK(total(img, 0) > 1 && total(img, 1) > 1 && total(img, 2) > 1, "carotid: red %g, green %g, blue %g",
          total(img, 0), total(img, 1), total(img, 2));
    umbra_image_free(img);
    for (int k = 0; k < 3; k++) {
        umbra_tf_free(tf[k]);
        umbra_volume_free(c[k]);
    }
}

static void refused(const umbra_volume *vol, const umbra_tf *tf, const umbra_render_options *o, const char *what,
                    const char *says)
{
    umbra_image *img = umbra_image_new(o->width, o->height);
    umbra_renderer *r = umbra_renderer_new();
    const int rc = umbra_render(r, vol, tf, o, img, NULL);
    CHECK(rc == -1 && strstr(umbra_error(), says), "%s refused: %s", what, rc ? umbra_error() : "rendered");
    umbra_renderer_free(r);
    umbra_image_free(img);
}

static void test_refusals(void)
{
    umbra_volume *a = make_volume(N, N, N, left), *b = make_volume(N, N, N, right), *small = make_volume(N, N, 20, right);
    umbra_tf *tf = ramp_tf(10, 90, 0.6, 1, 1, 1);
    umbra_render_options o;
    options(&o, UMBRA_SHADOWS_NONE);
    o.nchannels = 2;
    o.channel[1] = b;
    o.channel_tf[1] = tf;
    o.nchannels = 5;
    refused(a, tf, &o, "5 channels", "1 to 4 channels");
    o.nchannels = 2;
    o.mode = UMBRA_MODE_MIP;
    refused(a, tf, &o, "mip with channels", "composite mode only");
    o.mode = UMBRA_MODE_ISO;
    o.niso = 1;
    o.iso[0] = 50;
    refused(a, tf, &o, "iso with channels", "composite mode only");
    o.mode = UMBRA_MODE_COMPOSITE;
    o.niso = 0;
    o.channel[1] = small;
    refused(a, tf, &o, "a channel on another grid", "channel 1 is 40 x 40 x 20");
    o.channel[1] = b;
    o.channel[0] = b;
    refused(a, tf, &o, "channel 0 not the volume", "channel 0 is the volume");
    o.channel[0] = NULL;
    o.channel_tf[1] = NULL;
    refused(a, tf, &o, "a channel without a TF", "channel 1 has no transfer function");
    o.channel_tf[1] = tf;
    o.classify = UMBRA_CLASSIFY_PREINTEGRATED;
    refused(a, tf, &o, "pre-integration with channels", "not pre-integrated");
    o.classify = UMBRA_CLASSIFY_POST;
    o.chromatic = 1;
    refused(a, tf, &o, "chromatic with channels", "chromatic");
    o.chromatic = 0;
    o.nchannels = 0;
    o.labels = b;                        /* a float volume, but the mode is refused first */
    o.mode = UMBRA_MODE_AVERAGE;
    refused(a, tf, &o, "average with labels", "composite mode only");
    umbra_tf_free(tf);
    umbra_volume_free(a);
    umbra_volume_free(b);
    umbra_volume_free(small);
}

static umbra_volume *filled(umbra_type type, double value)
{
    int64_t dims[3] = {N, N, N};
    umbra_volume *v = umbra_volume_new(type, dims);
    if (!v) { fprintf(stderr, "%s\n", umbra_error()); exit(2); }
    for (int k = 0; k < N; k++)
        for (int j = 0; j < N; j++)
            for (int i = 0; i < N; i++) umbra_volume_set(v, i, j, k, value);
    umbra_volume_stats(v);
    return v;
}

/* Colour volumes of constant values: the image of a TF whose colour is
 * theirs (float: the values; uint8: 255 * sRGB, decoded), every method. */
static void test_color(void)
{
    umbra_volume *a = make_volume(N, N, N, blobs);
    const double lin[3] = {0.2, 0.5, 0.8}, bytes[3] = {128, 64, 230};
    for (int t = 0; t < 2; t++) {
        umbra_volume *col[3];
        double want[3];
        for (int k = 0; k < 3; k++) {
            col[k] = t ? filled(UMBRA_UINT8, bytes[k]) : filled(UMBRA_FLOAT32, lin[k]);
            const double c = bytes[k] / 255.0;
            want[k] = t ? (c <= 0.04045 ? c / 12.92 : pow((c + 0.055) / 1.055, 2.4)) : lin[k];
        }
        umbra_tf *white = ramp_tf(20, 80, 0.5, 1, 1, 1), *same = ramp_tf(20, 80, 0.5, want[0], want[1], want[2]);
        for (int mi = 0; mi < 4; mi++) {
            umbra_render_options o;
            options(&o, methods[mi]);
            umbra_image *ref = render(a, same, &o, NULL);
            for (int k = 0; k < 3; k++) o.color[k] = col[k];
            umbra_image *img = render(a, white, &o, NULL);
            const double d = max_diff(ref, img);
            CHECK(d < 2e-4 && total(ref, 3) > 20, "%s colour volumes, %s: %g from the TF of their colour",
                  t ? "uint8" : "float", umbra_shadows_name(methods[mi]), d);
            umbra_image_free(ref);
            umbra_image_free(img);
        }
        umbra_render_options o;
        options(&o, UMBRA_SHADOWS_NONE);
        for (int k = 0; k < 3; k++) o.color[k] = col[k];
        o.mode = UMBRA_MODE_MIP;
        refused(a, white, &o, "mip with colour volumes", "composite mode only");
        o.mode = UMBRA_MODE_COMPOSITE;
        o.color[2] = NULL;
        refused(a, white, &o, "two colour volumes", "three volumes");
        umbra_tf_free(white);
        umbra_tf_free(same);
        for (int k = 0; k < 3; k++) umbra_volume_free(col[k]);
    }
    umbra_volume_free(a);
}

int main(void)
{
    snprintf(tmpdir, sizeof tmpdir, "/tmp/umbra-channels-XXXXXX");
    if (!mkdtemp(tmpdir)) { perror("mkdtemp"); return 2; }
    test_sum();
    test_shadow();
    test_clear();
    test_skipping();
    test_with_labels();
    test_mhd();
    test_carotid();
    test_refusals();
    test_color();
    if (!check_failures) remove_tree(tmpdir);
    return check_finish("test_channels");
}
