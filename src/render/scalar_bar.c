/* scalar_bar.c -- the TF's colour bar with its data values: a vertical
 * strip along the image's right edge, its left half the TF's colour, its
 * right half the colour at the TF's opacity over a checkerboard, tick
 * labels in the built-in 5 x 7 font (font5x7.c). */
#include "render/scalar_bar.h"
#include "render/font5x7.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void um_scalar_bar_format(double v, char *buf, size_t n)
{
    char ref[32];
    snprintf(ref, sizeof ref, "%g", v);
    const double target = strtod(ref, NULL);
    /* The fewest characters that read back as %g's value (100, not 1e+02). */
    snprintf(buf, n, "%s", ref);
    for (int p = 1; p <= 6; p++) {
        char t[32];
        snprintf(t, sizeof t, "%.*g", p, v);
        if (strtod(t, NULL) == target && strlen(t) < strlen(buf)) snprintf(buf, n, "%s", t);
    }
    if (!strcmp(buf, "-0")) snprintf(buf, n, "0");
}

static int text_width(const char *s, int scale) { return s[0] ? (int)strlen(s) * 6 * scale - scale : 0; }

/* The ticks: the range's ends, and between them the multiples of the
 * least step 1, 2 or 5 x 10^k that gives at most max - 2 of them, each at
 * least gap (a fraction of the range) from the others and from the ends;
 * in ascending order into v, their count returned. */
static int nice_ticks(double lo, double hi, int max, double gap, double *v)
{
    int n = 0;
    v[n++] = lo;
    const double range = hi - lo, mant[3] = {1, 2, 5}, g = gap * range;
    double step = 0;
    /* The least step at least g apart whose multiples inside fit. */
    for (int e = (int)floor(log10(g)) - 1; step == 0 && e < 300; e++)
        for (int m = 0; m < 3 && step == 0; m++) {
            const double st = mant[m] * pow(10, e);
            if (st >= g && floor((hi - g) / st) - ceil((lo + g) / st) + 1 <= max - 2) step = st;
        }
    if (step > 0 && isfinite(step))
        for (double i = ceil((lo + g) / step); i <= floor((hi - g) / step) && n < max - 1; i++)
            v[n++] = i * step == 0 ? 0 : i * step;      /* no -0 */
    v[n++] = hi;
    return n;
}

void um_scalar_bar_layout_get(int w, int h, double lo, double hi, const char *name, um_scalar_bar_layout *ly)
{
    memset(ly, 0, sizeof *ly);
    if (!(hi > lo)) hi = lo + 1;
    ly->lo = lo;
    ly->hi = hi;
    ly->scale = h >= 480 && w >= 480 ? 2 : 1;
    const int s = ly->scale, th = 7 * s;
    int m = (int)lround(0.02 * w), bw = (int)lround(0.04 * w);
    if (m < 4) m = 4;
    if (bw < 6) bw = 6;
    const int bh = (int)lround(0.6 * h);
    ly->x1 = w - m;
    ly->x0 = ly->x1 - bw;
    ly->y0 = (h - bh) / 2;
    ly->y1 = ly->y0 + bh;
    /* Up to 5 ticks when their labels keep 4 pixels apart, else 3, else no bar. */
    ly->nticks = bh >= 4 * (th + 4) ? 5 : bh >= 2 * (th + 4) ? 3 : 0;
    if (ly->nticks == 0 || ly->x0 < 1 || ly->y0 < th / 2 + 2) return;
    /* Labels: right-aligned 9 pixels left of the bar; a tick of 3 pixels
     * between, 4 pixels clear of the label (so it is not read as a minus). */
    const int right = ly->x0 - 9;
    int left = right;
    ly->nticks = nice_ticks(lo, hi, ly->nticks, (double)(th + 4) / (bh - 1), ly->tick_value);
    for (int k = 0; k < ly->nticks; k++) {
        const double f = (ly->tick_value[k] - lo) / (hi - lo);
        um_scalar_bar_format(ly->tick_value[k], ly->label[k], sizeof ly->label[k]);
        ly->tick_y[k] = ly->y1 - 1 - (int)lround(f * (bh - 1));
        ly->label_x[k] = right - text_width(ly->label[k], s);
        if (ly->label_x[k] < left) left = ly->label_x[k];
    }
    if (left < 2) return;   /* the labels do not fit */
    ly->ok = 1;
    ly->ax0 = left - 1;
    ly->ax1 = ly->x1 + 1;
    ly->ay0 = ly->y0 - th / 2 - 2;
    ly->ay1 = ly->y1 + th / 2 + 2;
    if (ly->ay1 > h) ly->ay1 = h;
    /* The name above the top label, right-aligned with the bar, if it fits. */
    if (name && name[0]) {
        size_t i = 0;
        for (; name[i] && i < sizeof ly->name - 1; i++) {
            char c = (char)toupper((unsigned char)name[i]);
            ly->name[i] = um_font5x7_glyph(c) ? c : ' ';
        }
        ly->name[i] = 0;
        const int nw = text_width(ly->name, s);
        ly->name_x = ly->x1 - nw;
        ly->name_y = ly->y0 - th / 2 - 4 - th;
        if (ly->name_x >= 2 && ly->name_y >= 2) {
            ly->has_name = 1;
            if (ly->name_x - 1 < ly->ax0) ly->ax0 = ly->name_x - 1;
            ly->ay0 = ly->name_y - 1;
        }
    }
}

double um_scalar_bar_value(const um_scalar_bar_layout *ly, int y)
{
    const double f = (ly->y1 - (y + 0.5)) / (ly->y1 - ly->y0);
    return ly->lo + f * (ly->hi - ly->lo);
}

/* Composite colour c (opaque) with coverage cov over pixel (x, y) of the
 * bar's area. */
static void put(umbra_image *img, const um_scalar_bar_layout *ly, int x, int y, const float c[3], float cov)
{
    if (x < ly->ax0 || x >= ly->ax1 || y < ly->ay0 || y >= ly->ay1 || x < 0 || y < 0 || x >= img->width ||
        y >= img->height)
        return;
    float *p = img->rgba + 4 * ((size_t)y * img->width + x);
    for (int ch = 0; ch < 3; ch++) p[ch] = c[ch] * cov + p[ch] * (1.f - cov);
    p[3] = cov + p[3] * (1.f - cov);
}

/* Text with its top left corner at (x0, y0), with a dark rim one pixel
 * wide so that it reads over any image. */
static void text(umbra_image *img, const um_scalar_bar_layout *ly, const char *str, int x0, int y0)
{
    static const float dark[3] = {0, 0, 0}, light[3] = {0.95f, 0.95f, 0.95f};
    const int s = ly->scale;
    for (int pass = 0; pass < 2; pass++)
        for (int i = 0; str[i]; i++) {
            const unsigned char *g = um_font5x7_glyph(str[i]);
            if (!g) continue;
            const int gx = x0 + i * 6 * s, m = pass == 0 ? 1 : 0;
            for (int r = 0; r < 7; r++)
                for (int col = 0; col < 5; col++) {
                    if (!(g[r] >> (4 - col) & 1)) continue;
                    for (int y = y0 + r * s - m; y < y0 + (r + 1) * s + m; y++)
                        for (int x = gx + col * s - m; x < gx + (col + 1) * s + m; x++)
                            put(img, ly, x, y, pass == 0 ? dark : light, pass == 0 ? 0.75f : 1.f);
                }
        }
}

void um_draw_scalar_bar(umbra_image *img, const umbra_tf *tf, double lo, double hi)
{
    if (!img || !img->rgba || !tf || img->width < 1 || img->height < 1) return;
    um_scalar_bar_layout ly;
    um_scalar_bar_layout_get(img->width, img->height, lo, hi, tf->name, &ly);
    if (!ly.ok) return;
    static const float dark[3] = {0, 0, 0}, light[3] = {0.95f, 0.95f, 0.95f};
    /* A dark frame one pixel round the bar. */
    for (int y = ly.y0 - 1; y <= ly.y1; y++)
        for (int x = ly.x0 - 1; x <= ly.x1; x++)
            if (y < ly.y0 || y >= ly.y1 || x < ly.x0 || x >= ly.x1) put(img, &ly, x, y, dark, 1.f);
    const int xm = (ly.x0 + ly.x1) / 2, cell = 2 + ly.scale * 2;
    for (int y = ly.y0; y < ly.y1; y++) {
        double rgb[3], a;
        umbra_tf_eval(tf, um_scalar_bar_value(&ly, y), rgb, &a);
        a = a < 0 ? 0 : a > 1 ? 1 : a;
        float c[3];
        for (int ch = 0; ch < 3; ch++) c[ch] = (float)rgb[ch];
        for (int x = ly.x0; x < ly.x1; x++) {
            if (x < xm) {
                put(img, &ly, x, y, c, 1.f);
                continue;
            }
            /* The checkerboard's cells are anchored at the bar's corner. */
            const float g = (((x - xm) / cell + (y - ly.y0) / cell) & 1) ? 0.45f : 0.12f, oa = (float)a;
            float q[3];
            for (int ch = 0; ch < 3; ch++) q[ch] = c[ch] * oa + g * (1.f - oa);
            put(img, &ly, x, y, q, 1.f);
        }
    }
    const int th = 7 * ly.scale;
    for (int k = 0; k < ly.nticks; k++) {
        for (int x = ly.x0 - 4; x < ly.x0 - 1; x++) put(img, &ly, x, ly.tick_y[k], light, 1.f);
        text(img, &ly, ly.label[k], ly.label_x[k], ly.tick_y[k] - th / 2);
    }
    if (ly.has_name) text(img, &ly, ly.name, ly.name_x, ly.name_y);
}
