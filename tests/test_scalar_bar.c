/* test_scalar_bar.c -- the scalar bar (render option scalar_bar,
 * src/render/scalar_bar.c): its colours at known rows are the TF's at the
 * row's value (a red-to-blue ramp: red at the bottom, blue at the top, the
 * midpoint colour in the middle), its right half shows the opacity over a
 * checkerboard, its labels and name are drawn, only its area changes, it
 * is off by default, and tiny images skip it without crashing.
 * Option --write: PNGs of what it draws. */
#include "testutil.h"
#include "render/scalar_bar.h"

#include <stdio.h>

static int write_pngs;

static void save(const umbra_image *img, const char *name)
{
    const double bg[3] = {0.25, 0.25, 0.25};
    if (write_pngs && umbra_image_write(img, name, bg, 0)) fprintf(stderr, "%s\n", umbra_error());
}

static umbra_tf *red_blue(double lo, double hi)
{
    const umbra_tf_color_point c[2] = {{lo, 1, 0, 0}, {hi, 0, 0, 1}};
    const umbra_tf_opacity_point a[2] = {{lo, 0, 0.5, 0}, {hi, 1, 0.5, 0}};
    umbra_tf *tf = umbra_tf_new(c, 2, a, 2);
    snprintf(tf->name, sizeof tf->name, "red-blue");
    return tf;
}

static void test_format(void)
{
    const struct { double v; const char *s; } cases[] = {
        {0, "0"}, {255, "255"}, {63.75, "63.75"}, {-1024, "-1024"}, {0.1, "0.1"}, {1e-7, "1e-07"},
        {3071, "3071"}, {1234567, "1.23457e+06"}, {-0.0, "0"}, {0.30000000000000004, "0.3"}, {100, "100"}, {50, "50"}, {1e6, "1e+06"}};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char buf[32];
        um_scalar_bar_format(cases[i].v, buf, sizeof buf);
        CHECK(!strcmp(buf, cases[i].s), "format %.17g: '%s', want '%s'", cases[i].v, buf, cases[i].s);
    }
}

static void test_layout(void)
{
    um_scalar_bar_layout ly;
    um_scalar_bar_layout_get(500, 400, 0, 255, "gray", &ly);
    CHECK(ly.ok && ly.x1 == 490 && ly.x1 - ly.x0 == 20 && ly.y1 - ly.y0 == 240 && ly.y0 == 80,
          "500x400: bar [%d,%d) x [%d,%d)", ly.x0, ly.x1, ly.y0, ly.y1);
    /* The range's ends, and round values between them. */
    CHECK(ly.nticks == 4 && !strcmp(ly.label[0], "0") && !strcmp(ly.label[1], "100") && !strcmp(ly.label[2], "200") &&
          !strcmp(ly.label[3], "255"), "ticks %d: %s %s %s %s", ly.nticks, ly.label[0], ly.label[1], ly.label[2],
          ly.label[3]);
    CHECK(ly.tick_y[0] == ly.y1 - 1 && ly.tick_y[3] == ly.y0, "ticks at the bar's ends: %d %d", ly.tick_y[0], ly.tick_y[3]);
    CHECK(abs(ly.tick_y[1] - (ly.y1 - 1 - (int)lround(100 / 255.0 * 239))) <= 0, "the tick of 100 where 100 is");
    CHECK(ly.has_name && !strcmp(ly.name, "GRAY") && ly.name_y >= ly.ay0, "name '%s'", ly.name);
    CHECK(ly.ax0 >= 0 && ly.ay0 >= 0 && ly.ax1 <= 500 && ly.ay1 <= 400 && ly.ax0 < ly.x0, "area [%d,%d) x [%d,%d)",
          ly.ax0, ly.ax1, ly.ay0, ly.ay1);
    CHECK(fabs(um_scalar_bar_value(&ly, ly.y0) - 255 * (239.5 / 240)) < 1e-9, "top row's value");
    const struct { double lo, hi; const char *labels; } nice[] = {
        {-1024, 3071, "-1024 0 1000 2000 3071"}, {0, 1, "0 0.5 1"}, {0.013, 0.0871, "0.013 0.05 0.0871"},
        {-5e6, 5e6, "-5e+06 0 5e+06"}, {7, 7.5, "7 7.2 7.4 7.5"}, {0, 0.3, "0 0.1 0.2 0.3"}};
    for (size_t i = 0; i < sizeof nice / sizeof nice[0]; i++) {
        um_scalar_bar_layout_get(500, 400, nice[i].lo, nice[i].hi, "gray", &ly);
        char got[200] = "";
        for (int k = 0; k < ly.nticks; k++)
            snprintf(got + strlen(got), sizeof got - strlen(got), "%s%s", k ? " " : "", ly.label[k]);
        int apart = 1;
        for (int k = 1; k < ly.nticks; k++) apart &= ly.tick_y[k - 1] - ly.tick_y[k] >= 11;
        CHECK(ly.ok && !strcmp(got, nice[i].labels) && apart, "range %g..%g: ticks '%s', want '%s' (apart %d)",
              nice[i].lo, nice[i].hi, got, nice[i].labels, apart);
    }
    um_scalar_bar_layout_get(30, 30, 0, 255, "gray", &ly);
    CHECK(!ly.ok, "30x30: no room, skipped");
    um_scalar_bar_layout_get(40, 100, -1024, 3071, "gray", &ly);
    CHECK(!ly.ok, "40x100: the labels do not fit, skipped");
    um_scalar_bar_layout_get(120, 60, 0, 255, "a-very-long-transfer-function-name", &ly);
    CHECK(ly.ok && ly.nticks == 3 && !ly.has_name, "120x60: %d ticks, name %d", ly.nticks, ly.has_name);
}

static void test_draw(void)
{
    const int w = 500, h = 400;
    umbra_tf *tf = red_blue(0, 100);
    umbra_image *img = umbra_image_new(w, h);
    for (size_t k = 0; k < (size_t)w * h * 4; k++) img->rgba[k] = 0.0625f;
    um_draw_scalar_bar(img, tf, 0, 100);
    save(img, "scalar_bar_blank.png");
    um_scalar_bar_layout ly;
    um_scalar_bar_layout_get(w, h, 0, 100, tf->name, &ly);
    const int xl = ly.x0 + 1, xr = ly.x1 - 1, ymid = (ly.y0 + ly.y1) / 2;
    const float *top = pixel(img, xl, ly.y0), *bottom = pixel(img, xl, ly.y1 - 1), *mid = pixel(img, xl, ymid);
    CHECK(top[2] > 0.99f && top[0] < 0.01f && top[3] == 1.f, "top blue: %g %g %g %g", top[0], top[1], top[2], top[3]);
    CHECK(bottom[0] > 0.99f && bottom[2] < 0.01f && bottom[3] == 1.f, "bottom red: %g %g %g", bottom[0], bottom[1],
          bottom[2]);
    /* Every row of the left half is the TF's colour at the row's value. */
    int wrong = 0;
    for (int y = ly.y0; y < ly.y1; y++) {
        double rgb[3], a;
        umbra_tf_eval(tf, um_scalar_bar_value(&ly, y), rgb, &a);
        for (int x = ly.x0; x < (ly.x0 + ly.x1) / 2; x++)
            for (int c = 0; c < 3; c++) wrong += pixel(img, x, y)[c] != (float)rgb[c];
    }
    CHECK(wrong == 0, "%d channel values of the left half differ from the TF", wrong);
    double rgb[3], a;
    umbra_tf_eval(tf, 50, rgb, &a);
    CHECK(fabsf(mid[0] - (float)rgb[0]) < 0.01f && fabsf(mid[2] - (float)rgb[2]) < 0.01f,
          "middle: %g %g %g, the TF at 50 %g %g %g", mid[0], mid[1], mid[2], rgb[0], rgb[1], rgb[2]);
    /* The right half: opacity 1 at the top (blue), 0 at the bottom (grey). */
    const float *rt = pixel(img, xr, ly.y0), *rb = pixel(img, xr, ly.y1 - 1);
    CHECK(rt[2] > 0.99f && rt[0] < 0.01f, "right top opaque blue: %g %g %g", rt[0], rt[1], rt[2]);
    CHECK(fabsf(rb[1] - rb[2]) < 1e-3f && rb[0] - rb[1] < 0.01f && rb[1] > 0.1f && rb[1] < 0.5f,
          "right bottom nearly transparent over the grey checkerboard: %g %g %g", rb[0],
          rb[1], rb[2]);
    /* Labels: light pixels in each label's box; the name's too. */
    for (int k = 0; k < ly.nticks; k++) {
        int n = 0;
        const int lw = (int)strlen(ly.label[k]) * 6 * ly.scale;
        for (int y = ly.tick_y[k] - 4 * ly.scale; y < ly.tick_y[k] + 4 * ly.scale; y++)
            for (int x = ly.label_x[k]; x < ly.label_x[k] + lw; x++) n += pixel(img, x, y)[0] > 0.9f;
        CHECK(n >= 8, "label %s: %d pixels", ly.label[k], n);
    }
    int nn = 0;
    for (int y = ly.name_y; y < ly.name_y + 7 * ly.scale; y++)
        for (int x = ly.name_x; x < ly.x1; x++) nn += pixel(img, x, y)[1] > 0.9f;
    CHECK(ly.has_name && nn >= 30, "name: %d pixels", nn);
    int outside = 0;
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            if (x < ly.ax0 || x >= ly.ax1 || y < ly.ay0 || y >= ly.ay1)
                for (int c = 0; c < 4; c++) outside += pixel(img, x, y)[c] != 0.0625f;
    CHECK(outside == 0, "%d values changed outside the bar's area", outside);
    umbra_image_free(img);
    umbra_tf_free(tf);
}

static void test_render_hook(void)
{
    umbra_volume *v = make_volume(64, 64, 64, blobs);
    umbra_tf *tf = ramp_tf(20, 80, 0.4, 0.9, 0.8, 0.7);
    umbra_render_options o;
    umbra_render_options_default(&o);
    CHECK(o.scalar_bar == 0, "off by default");
    o.width = 360;
    o.height = 300;
    umbra_image *plain = render(v, tf, &o, NULL);
    o.scalar_bar = 1;
    umbra_image *bar = render(v, tf, &o, NULL);
    save(bar, "scalar_bar_render.png");
    um_scalar_bar_layout ly;
    um_scalar_bar_layout_get(o.width, o.height, v->min, v->max, tf->name, &ly);
    int outside = 0, inside = 0;
    for (int y = 0; y < o.height; y++)
        for (int x = 0; x < o.width; x++) {
            const int in = x >= ly.ax0 && x < ly.ax1 && y >= ly.ay0 && y < ly.ay1;
            *(in ? &inside : &outside) += memcmp(pixel(plain, x, y), pixel(bar, x, y), 4 * sizeof(float)) != 0;
        }
    CHECK(ly.ok && outside == 0 && inside > 1000, "%d pixels changed outside the bar's area, %d inside", outside, inside);
    double rgb[3], a;
    umbra_tf_eval(tf, um_scalar_bar_value(&ly, ly.y0 + 10), rgb, &a);
    const float *p = pixel(bar, ly.x0, ly.y0 + 10);
    CHECK(p[0] == (float)rgb[0] && p[1] == (float)rgb[1] && p[2] == (float)rgb[2] && p[3] == 1.f,
          "the rendered bar's colour is the TF's over the data's range");
    umbra_image_free(plain);
    umbra_image_free(bar);
    /* Tiny images: skipped or clipped, nothing crashes, nothing unbounded. */
    const int sizes[][2] = {{1, 1}, {2, 3}, {7, 5}, {39, 39}, {64, 48}, {80, 60}, {300, 20}, {20, 300}};
    for (size_t i = 0; i < sizeof sizes / sizeof sizes[0]; i++) {
        o.width = sizes[i][0];
        o.height = sizes[i][1];
        o.scalar_bar = 1;
        umbra_image *img = render(v, tf, &o, NULL);
        o.scalar_bar = 0;
        umbra_image *ref = render(v, tf, &o, NULL);
        int bad = 0;
        for (size_t k = 0; k < (size_t)o.width * o.height * 4; k++) bad += !(img->rgba[k] >= 0 && img->rgba[k] <= 1);
        um_scalar_bar_layout_get(o.width, o.height, v->min, v->max, tf->name, &ly);
        CHECK(bad == 0, "%dx%d: %d values outside [0, 1]", o.width, o.height, bad);
        if (!ly.ok) CHECK(images_identical(img, ref), "%dx%d: the bar is skipped", o.width, o.height);
        umbra_image_free(img);
        umbra_image_free(ref);
    }
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

int main(int argc, char **argv)
{
    write_pngs = argc > 1 && strcmp(argv[1], "--write") == 0;
    test_format();
    test_layout();
    test_draw();
    test_render_hook();
    return check_finish("test_scalar_bar");
}
