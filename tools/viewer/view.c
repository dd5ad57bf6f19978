/* view.c -- umbra view INPUT [options]: an interactive viewer in an SDL2
 * window. The UI thread only handles events and presents the newest
 * finished frame; rendering happens on the workers of view_render.c
 * (previews at a reduced size while the user moves, then the full-quality
 * frame). Everything in the window (frame, overlay text in a built-in 5x8
 * font, the transfer-function strip) is drawn into one buffer on the CPU
 * and shown through one streaming texture. The --script files it replays
 * are read by script.c and played by replay.c. */
#include "ui.h"
#include "command.h"
#include "cropbox.h"
#include "strip.h"
#include "font.h"
#include "cli/rgba.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#define PI 3.14159265358979323846
enum { STRIP_H = 112, FONT_W = 6, LINE_H = 11 };
/* The user is taken to have stopped after this long without input (the
 * wheel), or this long holding the button still. */
#define SETTLE_S 0.15
#define SETTLE_HELD_S 0.4

/* ---------------------------------------------------------------- um_viewer */

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static double clampd(double v, double lo, double hi) { return v < lo ? lo : v > hi ? hi : v; }
static double rad(double d) { return d * PI / 180.0; }
static double deg(double r) { return r * 180.0 / PI; }

static void set_message(um_viewer *v, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static void set_message(um_viewer *v, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(v->message, sizeof v->message, fmt, ap);
    va_end(ap);
    v->message_until = now_s() + 4;
    v->dirty = 1;
}

/* The azimuth and elevation of a named view's camera in LPS (up to
 * rounding: the renderer builds the named views exactly). */
static const double view_angles[7][2] = {
    [UMBRA_VIEW_ANTERIOR] = {0, 0},    [UMBRA_VIEW_POSTERIOR] = {180, 0},
    [UMBRA_VIEW_LEFT] = {90, 0},       [UMBRA_VIEW_RIGHT] = {-90, 0},
    [UMBRA_VIEW_SUPERIOR] = {180, 90}, [UMBRA_VIEW_INFERIOR] = {0, -90},
};

/* A named view becomes its azimuth and elevation (to orbit from it). */
static void unname_view(umbra_render_options *o)
{
    if (o->named_view == UMBRA_VIEW_NONE || (unsigned)o->named_view > UMBRA_VIEW_INFERIOR) return;
    o->azimuth = view_angles[o->named_view][0];
    o->elevation = view_angles[o->named_view][1];
    o->named_view = UMBRA_VIEW_NONE;
}

/* The camera frame of azimuth/elevation (or the named view), as
 * src/render/core/camera.c builds it. */
static void camera_basis(const umbra_render_options *o, double f[3], double u[3], double r[3])
{
    umbra_render_options angles = *o;
    unname_view(&angles);
    o = &angles;
    double el = rad(o->elevation), az = rad(o->azimuth), ca = cos(az), sa = sin(az);
    double f0[3] = {0, cos(el), -sin(el)}, u0[3] = {0, sin(el), cos(el)}, r0[3] = {1, 0, 0};
    double *out[3] = {f, u, r}, *in[3] = {f0, u0, r0};
    for (int i = 0; i < 3; i++) {
        out[i][0] = ca * in[i][0] - sa * in[i][1];
        out[i][1] = sa * in[i][0] + ca * in[i][1];
        out[i][2] = in[i][2];
    }
}

/* The world direction towards the light (src/camera.c's rule). */
static void light_world(const umbra_render_options *o, double l[3])
{
    double f[3], u[3], r[3], n = 0;
    camera_basis(o, f, u, r);
    if (o->have_light_dir) {
        for (int a = 0; a < 3; a++) n += o->light_dir[a] * o->light_dir[a];
        if (n > 0) {
            for (int a = 0; a < 3; a++) l[a] = o->light_dir[a] / sqrt(n);
            return;
        }
    }
    double el = rad(o->light_elevation), az = rad(o->light_azimuth);
    for (int a = 0; a < 3; a++) l[a] = cos(el) * (-cos(az) * f[a] + sin(az) * r[a]) + sin(el) * u[a];
}

/* Light fixed in the world: the light grid is reused while only the camera moves. */
static void light_freeze(umbra_render_options *o)
{
    if (o->have_light_dir) return;
    light_world(o, o->light_dir);
    o->have_light_dir = 1;
}

/* Light relative to the view again (light_elevation/azimuth), where it is now. */
static void light_thaw(umbra_render_options *o)
{
    if (!o->have_light_dir) return;
    double l[3], f[3], u[3], r[3];
    light_world(o, l);
    camera_basis(o, f, u, r);
    double lu = l[0] * u[0] + l[1] * u[1] + l[2] * u[2];
    double lr = l[0] * r[0] + l[1] * r[1] + l[2] * r[2];
    double lf = l[0] * f[0] + l[1] * f[1] + l[2] * f[2];
    o->light_elevation = deg(asin(clampd(lu, -1, 1)));
    o->light_azimuth = deg(atan2(lr, -lf));
    o->have_light_dir = 0;
}

static void request(um_viewer *v, int interactive)
{
    v->gen = um_viewer_renderer_submit(v->vr, &v->ro, v->tf, interactive);
    v->last_input = now_s();
    v->moving = interactive;
    if (v->drag == UM_DRAG_LIGHT || v->drag == UM_DRAG_TF) v->dirty = 1;     /* the overlay shows them */
}

/* ------------------------------------------------------------ histogram */

static void histogram(const umbra_volume *vol, double out[256])
{
    double count[256] = {0}, lo = vol->min, hi = vol->max;
    int64_t n = umbra_volume_count(vol), stride = n > (1 << 24) ? n / (1 << 24) + 1 : 1;
    double scale = hi > lo ? 256.0 / (hi - lo) : 0;
#define HIST(T)                                                                   \
    do {                                                                          \
        const T *d = vol->data;                                                   \
        for (int64_t i = 0; i < n; i += stride) {                                 \
            double x = ((double)d[i] - lo) * scale;                               \
            int b = x >= 255 ? 255 : x > 0 ? (int)x : 0;                          \
            count[b]++;                                                           \
        }                                                                         \
    } while (0)
    switch (vol->type) {
    case UMBRA_UINT8: HIST(uint8_t); break;
    case UMBRA_INT8: HIST(int8_t); break;
    case UMBRA_UINT16: HIST(uint16_t); break;
    case UMBRA_INT16: HIST(int16_t); break;
    case UMBRA_UINT32: HIST(uint32_t); break;
    case UMBRA_INT32: HIST(int32_t); break;
    case UMBRA_FLOAT32: HIST(float); break;
    default: HIST(double); break;
    }
#undef HIST
    double mx = 0;
    for (int b = 0; b < 256; b++) if (count[b] > mx) mx = count[b];
    for (int b = 0; b < 256; b++) out[b] = mx > 0 ? log1p(count[b]) / log1p(mx) : 0;
}

/* -------------------------------------------------------------- drawing */

static void put(um_viewer *v, int x, int y, uint32_t c)
{
    if (x >= 0 && y >= 0 && x < v->win_w && y < v->win_h) v->fb[(size_t)y * v->win_w + x] = c;
}

static uint32_t blend(uint32_t dst, uint32_t src, int a)     /* a in 0..256 */
{
    uint32_t out = 0xFF000000u;
    for (int s = 0; s < 24; s += 8) {
        int d = (int)(dst >> s & 255), c = (int)(src >> s & 255);
        out |= (uint32_t)(d + ((c - d) * a >> 8)) << s;
    }
    return out;
}

static void fill(um_viewer *v, int x0, int y0, int w, int h, uint32_t c, int a)
{
    for (int y = y0 < 0 ? 0 : y0; y < y0 + h && y < v->win_h; y++)
        for (int x = x0 < 0 ? 0 : x0; x < x0 + w && x < v->win_w; x++) {
            uint32_t *p = &v->fb[(size_t)y * v->win_w + x];
            *p = a >= 256 ? c : blend(*p, c, a);
        }
}

static int text(um_viewer *v, int x, int y, uint32_t c, const char *s)
{
    for (; *s; s++, x += FONT_W) {
        unsigned ch = (unsigned char)*s;
        if (ch < 32 || ch > 126) ch = '?';
        for (int col = 0; col < 5; col++)
            for (int row = 0; row < 8; row++)
                if (um_viewer_font5x8[ch - 32][col] >> row & 1) put(v, x + col, y + row, c);
    }
    return x;
}

/* A line in the image area (the crop box's edges). */
static void line(um_viewer *v, double x0, double y0, double x1, double y1, uint32_t c)
{
    const double n = fmax(fabs(x1 - x0), fabs(y1 - y0));
    if (!(n < 1e5)) return;                       /* far off (or NaN): not drawn */
    for (int i = 0; i <= (int)n; i++) {
        const double t = n > 0 ? i / n : 0;
        const int x = (int)floor(x0 + t * (x1 - x0)), y = (int)floor(y0 + t * (y1 - y0));
        if (y < v->H && x < v->W) put(v, x, y, c);
    }
}

/* The crop box (x): its edges, and a handle at each face's centre, the
 * one being dragged filled. */
static void draw_cropbox(um_viewer *v)
{
    if (!v->ro.have_crop || !v->ro.crop_index) return;
    double c[8][2], h[6][2];
    if (um_cropbox_project(v->vol, &v->ro, v->ro.crop, c, h)) return;
    for (int a = 0; a < 8; a++)
        for (int bit = 1; bit < 8; bit <<= 1)
            if (!(a & bit)) line(v, c[a][0], c[a][1], c[a | bit][0], c[a | bit][1], 0xFFFFD040u);
    for (int f = 0; f < 6; f++) {
        const int x = (int)floor(h[f][0]), y = (int)floor(h[f][1]);
        const int on = v->drag == UM_DRAG_CROP && v->crop_face == f;
        fill(v, x - 3, y - 3, 7, 7, 0xFF000000u, 256);
        fill(v, x - 2, y - 2, 5, 5, on ? 0xFFFFFFFFu : 0xFFFFD040u, 256);
    }
}

/* Lines of text on a translucent box at (x, y). */
static void text_box(um_viewer *v, int x, int y, const char *const *lines, int n, uint32_t c)
{
    int w = 0;
    for (int i = 0; i < n; i++) {
        int l = (int)strlen(lines[i]) * FONT_W;
        if (l > w) w = l;
    }
    fill(v, x - 4, y - 3, w + 8, n * LINE_H + 4, 0x000000, 160);
    for (int i = 0; i < n; i++) text(v, x, y + i * LINE_H, c, lines[i]);
}

/* The frame, scaled bilinearly to the image area. */
static void draw_frame(um_viewer *v)
{
    const um_viewer_frame *f = v->shown;
    if (!f) {
        uint32_t bg = 0xFF000000u;
        for (int k = 0; k < 3; k++)
            bg |= (uint32_t)lrint(clampd(v->va->background[k], 0, 1) * 255) << (16 - 8 * k);
        fill(v, 0, 0, v->W, v->H, bg, 256);
        return;
    }
    if (f->width == v->W && f->height == v->H) {
        for (int y = 0; y < v->H; y++)
            memcpy(v->fb + (size_t)y * v->win_w, f->argb + (size_t)y * f->width, (size_t)v->W * 4);
        return;
    }
    double sx = (double)f->width / v->W, sy = (double)f->height / v->H;
    for (int y = 0; y < v->H; y++) {
        double fy = clampd((y + 0.5) * sy - 0.5, 0, f->height - 1);
        int y0 = (int)fy, y1 = y0 + 1 < f->height ? y0 + 1 : y0;
        int wy = (int)((fy - y0) * 256);
        const uint32_t *r0 = f->argb + (size_t)y0 * f->width, *r1 = f->argb + (size_t)y1 * f->width;
        uint32_t *out = v->fb + (size_t)y * v->win_w;
        for (int x = 0; x < v->W; x++) {
            double fx = clampd((x + 0.5) * sx - 0.5, 0, f->width - 1);
            int x0 = (int)fx, x1 = x0 + 1 < f->width ? x0 + 1 : x0;
            int wx = (int)((fx - x0) * 256);
            uint32_t top = blend(r0[x0], r0[x1], wx), bot = blend(r1[x0], r1[x1], wx);
            out[x] = blend(top, bot, wy);
        }
    }
}

typedef struct { int x0, x1, y0, y1; double lo, hi; } strip_geom;

/* The strip spans the data's range and the TF's points (strip.c). */
static strip_geom strip(const um_viewer *v)
{
    strip_geom g = {10, v->win_w - 10, v->H + 10, v->H + STRIP_H - 20, 0, 1};
    um_viewer_strip_range(v->vol->min, v->vol->max, v->tf, &g.lo, &g.hi);
    if (g.x1 <= g.x0 + 1) g.x1 = g.x0 + 2;
    return g;
}
static double strip_x(const strip_geom *g, double value) { return g->x0 + (value - g->lo) / (g->hi - g->lo) * (g->x1 - g->x0); }
static double strip_value(const strip_geom *g, double x) { return g->lo + (x - g->x0) / (g->x1 - g->x0) * (g->hi - g->lo); }
static double strip_y(const strip_geom *g, double a) { return g->y1 - a * (g->y1 - g->y0); }
static double strip_a(const strip_geom *g, double y) { return clampd((g->y1 - y) / (g->y1 - g->y0), 0, 1); }

static uint32_t rgb_to_argb(const double rgb[3])
{
    uint32_t c = 0xFF000000u;
    for (int k = 0; k < 3; k++) {
        double x = clampd(rgb[k], 0, 1);
        x = x <= 0.0031308 ? 12.92 * x : 1.055 * pow(x, 1 / 2.4) - 0.055;
        c |= (uint32_t)lrint(x * 255) << (16 - 8 * k);
    }
    return c;
}

/* The transfer-function strip: histogram (log counts), the TF's colour
 * under its opacity curve, the opacity points as handles. Where the strip
 * goes beyond the data's range (to show TF points outside it) its ground
 * is darker, without histogram, and those points are grey. */
static void draw_strip(um_viewer *v)
{
    strip_geom g = strip(v);
    const double dmin = v->vol->min, dmax = v->vol->max, dw = dmax > dmin ? dmax - dmin : 1;
    fill(v, 0, v->H, v->win_w, STRIP_H, 0xFF1C1C1Cu, 256);
    int prev_y = -1;
    for (int x = g.x0; x < g.x1; x++) {
        double s = strip_value(&g, x + 0.5), rgb[3], a;
        int inside = s >= dmin - 0.5 * (g.hi - g.lo) / (g.x1 - g.x0) && s <= dmax + 0.5 * (g.hi - g.lo) / (g.x1 - g.x0);
        fill(v, x, g.y0, 1, g.y1 - g.y0 + 1, inside ? 0xFF262626u : 0xFF141414u, 256);
        if (inside) {
            int b = (int)clampd((s - dmin) / dw * 256, 0, 255);
            int hh = (int)lrint(v->hist[b] * (g.y1 - g.y0));
            fill(v, x, g.y1 - hh + 1, 1, hh, 0xFF5A5A5Au, 256);
        }
        umbra_tf_eval(v->tf, s, rgb, &a);
        int y = (int)lrint(strip_y(&g, clampd(a, 0, 1)));
        fill(v, x, y, 1, g.y1 - y + 1, rgb_to_argb(rgb), 110);
        int ya = prev_y < 0 ? y : prev_y;
        for (int yy = ya < y ? ya : y; yy <= (ya < y ? y : ya); yy++) put(v, x, yy, 0xFFF0F0F0u);
        prev_y = y;
    }
    for (int i = 0; i < v->tf->nopacity; i++) {
        const umbra_tf_opacity_point *p = &v->tf->opacity[i];
        int outside = p->x < dmin || p->x > dmax;
        int x = (int)lrint(clampd(strip_x(&g, p->x), g.x0, g.x1));
        int y = (int)lrint(strip_y(&g, clampd(p->a, 0, 1)));
        uint32_t c = i == v->tf_sel ? 0xFFFFD040u : outside ? 0xFF808080u : 0xFFFFFFFFu;
        fill(v, x - 3, y - 3, 7, 7, 0xFF000000u, 256);
        fill(v, x - 2, y - 2, 5, 5, c, 256);
    }
    char buf[256];
    snprintf(buf, sizeof buf, "%.6g", g.lo);
    text(v, g.x0, g.y1 + 6, 0xFFB0B0B0u, buf);
    snprintf(buf, sizeof buf, "%.6g", g.hi);
    text(v, g.x1 - (int)strlen(buf) * FONT_W, g.y1 + 6, 0xFFB0B0B0u, buf);
    snprintf(buf, sizeof buf, "tf %s%s: drag the points, click to add, right-click to remove",
             v->tf->name[0] ? v->tf->name : "?", v->tf_edited ? " (edited)" : "");
    int w = (int)strlen(buf) * FONT_W;
    if (w > g.x1 - g.x0 - 100) {
        snprintf(buf, sizeof buf, "tf %s%s", v->tf->name[0] ? v->tf->name : "?", v->tf_edited ? " (edited)" : "");
        w = (int)strlen(buf) * FONT_W;
    }
    text(v, (v->win_w - w) / 2, g.y1 + 6, 0xFFB0B0B0u, buf);
}

/* The 2D-TF panel: value across (the data's range), gradient magnitude
 * up (0 .. the data's largest), in the strip's place. */
typedef struct { int x0, x1, y0, y1; double vlo, vhi, gmax; } panel_geom;

static panel_geom panel(const um_viewer *v)
{
    strip_geom s = strip(v);
    panel_geom g = {s.x0, s.x1, v->H + 4, s.y1, v->hist2d->vlo, v->hist2d->vhi, v->hist2d->gmax};
    return g;
}
static double panel_x(const panel_geom *g, double val) { return g->x0 + (val - g->vlo) / (g->vhi - g->vlo) * (g->x1 - g->x0); }
static double panel_y(const panel_geom *g, double gm) { return g->y1 - (gm < g->gmax ? gm : g->gmax) / g->gmax * (g->y1 - g->y0); }
static double panel_value(const panel_geom *g, double x) { return g->vlo + (x - g->x0) / (g->x1 - g->x0) * (g->vhi - g->vlo); }
static double panel_grad(const panel_geom *g, double y) { return (g->y1 - y) / (g->y1 - g->y0) * g->gmax; }

/* A line in the panel (line() keeps to the image area). */
static void panel_line(um_viewer *v, double xa, double ya, double xb, double yb, uint32_t c)
{
    const int n = (int)fmin(fmax(fabs(xb - xa), fabs(yb - ya)), 1e5) + 1;
    for (int i = 0; i <= n; i++) {
        const double t = (double)i / n;
        put(v, (int)lrint(xa + (xb - xa) * t), (int)lrint(ya + (yb - ya) * t), c);
    }
}

static void handle_box(um_viewer *v, double x, double y, uint32_t c)
{
    fill(v, (int)lrint(x) - 2, (int)lrint(y) - 2, 5, 5, 0xFF000000u, 256);
    fill(v, (int)lrint(x) - 1, (int)lrint(y) - 1, 3, 3, c, 256);
}

/* The (value, |grad|) histogram (log counts), each widget's outline in its
 * colour (the selected one yellow) with its handles. */
static void draw_tf2d(um_viewer *v)
{
    panel_geom g = panel(v);
    fill(v, 0, v->H, v->win_w, STRIP_H, 0xFF1C1C1Cu, 256);
    for (int y = g.y0; y <= g.y1; y++) {
        const double gm = panel_grad(&g, y + 0.5);
        int r = (int)(gm / g.gmax * UM_TF2D_HIST_G);
        r = r < 0 ? 0 : r > UM_TF2D_HIST_G - 1 ? UM_TF2D_HIST_G - 1 : r;
        for (int x = g.x0; x < g.x1; x++) {
            int b = (int)((panel_value(&g, x + 0.5) - g.vlo) / (g.vhi - g.vlo) * UM_TF2D_HIST_V);
            b = b < 0 ? 0 : b > UM_TF2D_HIST_V - 1 ? UM_TF2D_HIST_V - 1 : b;
            const uint32_t l = 0x20 + (uint32_t)lrint(v->hist2d->c[r][b] * 0xA0);
            put(v, x, y, 0xFF000000u | l << 16 | l << 8 | l);
        }
    }
    for (int k = 0; k < v->tf2d->n; k++) {
        const umbra_tf2d_widget *w = &v->tf2d->w[k];
        const uint32_t c = k == v->tf2d_sel ? 0xFFFFD040u : rgb_to_argb(w->color);
        if (w->type == UMBRA_TF2D_RECT) {
            const double xa = panel_x(&g, w->value[0]), xb = panel_x(&g, w->value[1]);
            const double ya = panel_y(&g, w->gradient[0]), yb = panel_y(&g, w->gradient[1]);
            panel_line(v, xa, ya, xb, ya, c); panel_line(v, xb, ya, xb, yb, c);
            panel_line(v, xb, yb, xa, yb, c); panel_line(v, xa, yb, xa, ya, c);
            handle_box(v, xa, ya, c); handle_box(v, xb, ya, c); handle_box(v, xa, yb, c); handle_box(v, xb, yb, c);
        } else {
            const double xc = panel_x(&g, w->value[0]), y0 = panel_y(&g, 0), yt = panel_y(&g, w->gradient[1]);
            const double xl = panel_x(&g, w->value[0] - 0.5 * w->width), xr = panel_x(&g, w->value[0] + 0.5 * w->width);
            panel_line(v, xc, y0, xl, yt, c); panel_line(v, xl, yt, xr, yt, c); panel_line(v, xr, yt, xc, y0, c);
            if (w->gradient[0] > 0) {
                const double f = w->gradient[0] / w->gradient[1], yc = panel_y(&g, w->gradient[0]);
                panel_line(v, xc + (xl - xc) * f, yc, xc + (xr - xc) * f, yc, c);
            }
            handle_box(v, xc, y0, c);
            handle_box(v, xr, yt, c);
        }
    }
    char buf[256];
    snprintf(buf, sizeof buf, "%.6g", g.vlo);
    text(v, g.x0, g.y1 + 6, 0xFFB0B0B0u, buf);
    snprintf(buf, sizeof buf, "%.6g", g.vhi);
    text(v, g.x1 - (int)strlen(buf) * FONT_W, g.y1 + 6, 0xFFB0B0B0u, buf);
    snprintf(buf, sizeof buf, "2D TF%s, |grad| to %.3g: click adds/selects, drag, Del, [ ] opacity, f colour",
             v->tf2d_edited ? " (edited)" : "", g.gmax);
    int w = (int)strlen(buf) * FONT_W;
    if (w > g.x1 - g.x0 - 100) {
        snprintf(buf, sizeof buf, "2D TF%s", v->tf2d_edited ? " (edited)" : "");
        w = (int)strlen(buf) * FONT_W;
    }
    text(v, (v->win_w - w) / 2, g.y1 + 6, 0xFFB0B0B0u, buf);
}

static const char *const help_lines[] = {
    "umbra view",
    "",
    "left drag        orbit (azimuth, elevation)",
    "right drag       pan",
    "wheel            zoom",
    "shift+drag       move the light (shadows follow)",
    "s                shadows: none/halfangle/",
    "                 lightvolume/raymarch",
    "m                shading: isotropic/phong/",
    "                 hybrid/phase",
    "t, T             next, previous transfer-function",
    "                 preset",
    "c                mode: composite/mip/minip/average",
    "                 (projections without shadows),",
    "                 iso with --iso (s: none/raymarch/",
    "                 lightvolume/halfangle)",
    "x                crop box on/off: drag a face's handle",
    "                 to move it (--crop-index)",
    "o                orientation marker on/off",
    "b                scalar bar (TF colours, values) on/off",
    "l                label overlay on/off (--labels,",
    "                 --tf labels)",
    "g                2D TF on/off (--tf2d starts it on):",
    "                 its panel replaces the TF strip",
    "p                screenshot (umbra-view-NNN.png)",
    "1..6             view from anterior, posterior, left,",
    "                 right, superior, inferior",
    "r                reset the view",
    "h                this help",
    "q, Esc           quit",
    "",
    "TF strip: drag the opacity points; click to add one,",
    "right-click to remove one",
    "2D TF panel (g): click a widget to select it, drag it",
    "to move it, a corner (a triangle's apex, top right)",
    "to reshape it; click empty space to add a rectangle",
    "a, A             add a rectangle, a triangle at the",
    "                 pointer",
    "Del, Backspace   delete the selected widget (or",
    "                 right-click it)",
    "[, ] or wheel    its opacity down, up (steps of 0.05)",
    "f                its colour: the next of 8",
    "Tab              select the next widget",
};

/* The help over the whole window, in as many columns as its height
 * needs (a column ends before a line that starts a key's entry), on
 * pages of the columns that fit side by side (h turns them). */
static void draw_help(um_viewer *v)
{
    const int nl = (int)(sizeof help_lines / sizeof help_lines[0]);
    const int most = (v->win_h - 56) / LINE_H > 8 ? (v->win_h - 56) / LINE_H : 8, cols = (nl + most - 1) / most;
    const int rows = (nl + cols - 1) / cols + 2 < most ? (nl + cols - 1) / cols + 2 : most;   /* balanced */
    int w = 0, start[64], ncol = 0;
    for (int i = 0; i < nl; i++)
        if ((int)strlen(help_lines[i]) * FONT_W > w) w = (int)strlen(help_lines[i]) * FONT_W;
    for (int i = 0; i < nl && ncol < 63; ncol++) {
        start[ncol] = i;
        int end = i + rows < nl ? i + rows : nl;
        while (end < nl && end > i + 1 && help_lines[end][0] == ' ') end--;
        i = end;
    }
    start[ncol] = nl;
    const int fit = (v->win_w - 16 + 16) / (w + 16) > 1 ? (v->win_w - 16 + 16) / (w + 16) : 1;
    v->help_pages = (ncol + fit - 1) / fit;
    const int page = (v->help - 1) % v->help_pages, c0 = page * fit, c1 = c0 + fit < ncol ? c0 + fit : ncol;
    const int total = (c1 - c0) * (w + 16) - 16, x0 = (v->win_w - total) / 2 > 8 ? (v->win_w - total) / 2 : 8;
    const int h = (ncol > 1 ? rows : nl) * LINE_H, y0 = (v->win_h - h) / 2 > 40 ? (v->win_h - h) / 2 : 40;
    for (int c = c0; c < c1; c++)
        text_box(v, x0 + (c - c0) * (w + 16), y0, help_lines + start[c], start[c + 1] - start[c], 0xFFFFFFFFu);
    char more[64];
    if (v->help_pages > 1) snprintf(more, sizeof more, "help %d/%d, h: %s", page + 1, v->help_pages,
                                    page + 1 < v->help_pages ? "more" : "close");
    else snprintf(more, sizeof more, "h: close");
    const char *m[1] = {more};
    text_box(v, v->win_w - (int)strlen(more) * FONT_W - 8, 8, m, 1, 0xFFC0C0C0u);
}

static void frame_desc(const um_viewer *v, char *buf, size_t n)
{
    const um_viewer_frame *f = v->shown;
    if (!f) { snprintf(buf, n, "rendering..."); return; }
    snprintf(buf, n, "%dx%d step %g%s | %.0f ms", f->width, f->height, f->step,
             f->level == UM_VIEWER_LEVEL_FULL ? "" : f->level == UM_VIEWER_LEVEL_HALF ? " (half)" : " (preview)",
             f->render_ms);
}

static void compose(um_viewer *v)
{
    draw_frame(v);
    draw_cropbox(v);
    char l1[256], l2[256], l3[256];
    snprintf(l1, sizeof l1, "%s | %s | %s%s", umbra_shadows_name(v->ro.shadows), umbra_shading_name(v->ro.shading),
             v->tf->name[0] ? v->tf->name : "tf", v->tf_edited ? " (edited)" : "");
    frame_desc(v, l2, sizeof l2);
    const char *lines[3] = {l1, l2, l3};
    int n = 2;
    if (v->drag == UM_DRAG_LIGHT || v->ro.have_light_dir) {
        if (v->ro.have_light_dir) {
            double l[3];
            light_world(&v->ro, l);
            snprintf(l3, sizeof l3, "light fixed in the world: %.2f,%.2f,%.2f", l[0], l[1], l[2]);
        } else {
            snprintf(l3, sizeof l3, "light: elevation %.0f, azimuth %.0f", v->ro.light_elevation, v->ro.light_azimuth);
        }
        n = 3;
    }
    text_box(v, 8, 8, lines, n, 0xFFFFFFFFu);
    if (!v->help) {
        const char *hint[1] = {"h: help"};
        text_box(v, v->W - 7 * FONT_W - 8, 8, hint, 1, 0xFFC0C0C0u);
    }
    if (v->message[0] && now_s() < v->message_until) {
        const char *m[1] = {v->message};
        text_box(v, 8, v->H - LINE_H - 6, m, 1, 0xFFFFE080u);
    }
    if (v->tf2d_on) draw_tf2d(v);
    else draw_strip(v);
    if (v->help) draw_help(v);
}

static void present(um_viewer *v)
{
    compose(v);
    SDL_UpdateTexture(v->tex, NULL, v->fb, v->win_w * 4);
    SDL_RenderClear(v->ren);
    SDL_RenderCopy(v->ren, v->tex, NULL, NULL);
    SDL_RenderPresent(v->ren);
    v->dirty = 0;
}

static void update_title(um_viewer *v)
{
    char d[256], t[512];
    frame_desc(v, d, sizeof d);
    const char *name = strrchr(v->va->input, '/');
    const umbra_render_options *o = v->shown ? &v->shown->ro : &v->ro;
    char view[64];
    if (o->named_view != UMBRA_VIEW_NONE) snprintf(view, sizeof view, "%s", umbra_view_name(o->named_view));
    else snprintf(view, sizeof view, "%.4g,%.4g", o->azimuth, o->elevation);
    snprintf(t, sizeof t, "umbra view - %s - %s, %s - view %s - %s", name ? name + 1 : v->va->input,
             umbra_shadows_name(o->shadows), umbra_shading_name(o->shading), view, d);
    SDL_SetWindowTitle(v->win, t);
}

/* -------------------------------------------------------------- actions */

/* Save the full-quality render of the view as path, or as the next free
 * umbra-view-NNN.png (never overwriting); the workers write it. */
void um_viewer_screenshot(um_viewer *v, const char *path_given)
{
    char path[64], tfpath[1100];
    const char *out = path_given;
    const char *tfarg = v->tf_arg;
    if (!out) {
        int i;
        for (i = v->next_shot; i < 100000; i++) {
            snprintf(path, sizeof path, "umbra-view-%03d.png", i);
            snprintf(tfpath, sizeof tfpath, "umbra-view-%03d-tf.json", i);
            if (v->tf_edited && access(tfpath, F_OK) == 0) continue;
            char tf2dpath[64];
            snprintf(tf2dpath, sizeof tf2dpath, "umbra-view-%03d-tf2d.json", i);
            if (v->tf2d_edited && access(tf2dpath, F_OK) == 0) continue;
            int fd = open(path, O_WRONLY | O_CREAT | O_EXCL, 0644);    /* reserve the name */
            if (fd >= 0) { close(fd); break; }
            if (errno != EEXIST) { i = 100000; break; }
        }
        if (i >= 100000) {
            set_message(v, "cannot save a screenshot here: %s", strerror(errno));
            fprintf(stderr, "umbra view: cannot save a screenshot in the current folder: %s\n", strerror(errno));
            return;
        }
        v->next_shot = i + 1;
        out = path;
    } else {
        const char *dot = strrchr(path_given, '.'), *slash = strrchr(path_given, '/');
        int stem = dot && (!slash || dot > slash) ? (int)(dot - path_given) : (int)strlen(path_given);
        snprintf(tfpath, sizeof tfpath, "%.*s-tf.json", stem > 1024 ? 1024 : stem, path_given);
    }
    if (v->tf_edited) {
        if (um_viewer_write_tf_json(v->tf, tfpath)) {
            fprintf(stderr, "umbra view: cannot write '%s': %s\n", tfpath, strerror(errno));
            tfarg = "(edited transfer function not saved)";
        } else {
            tfarg = tfpath;
        }
    }
    if (v->tf2d_edited && v->ro.tf2d && v->tf2d_saved != v->tf2d) {
        /* The edited 2D TF for the command: to --save-tf2d's file (replaced),
         * or beside the screenshot (a new file); once per edit. */
        char p2[1100];
        if (v->tf2d_out) {
            snprintf(p2, sizeof p2, "%s", v->tf2d_out);
        } else {
            const char *dot = strrchr(out, '.'), *slash = strrchr(out, '/');
            int stem = dot && (!slash || dot > slash) ? (int)(dot - out) : (int)strlen(out);
            snprintf(p2, sizeof p2, "%.*s-tf2d.json", stem > 1024 ? 1024 : stem, out);
        }
        if (um_viewer_write_tf2d_json(v->tf2d, p2, v->tf2d_out != NULL)) {
            fprintf(stderr, "umbra view: %s\n", umbra_error());
            v->va->tf2d_path = "(edited 2D transfer function not saved)";
        } else {
            snprintf(v->tf2d_path, sizeof v->tf2d_path, "%s", p2);
            v->va->tf2d_path = v->tf2d_path;
            v->tf2d_saved = v->tf2d;
        }
    }
    char *cmd = um_viewer_render_command(v->va, &v->ro, tfarg, out);
    const char *same = cmd ? cmd : "(out of memory)";
    size_t n = strlen(out) + strlen(same) + 64;
    char *ann = malloc(n);
    if (ann) snprintf(ann, n, "umbra view: saved %s\numbra view: the same image: %s", out, same);
    free(cmd);
    if (!ann || um_viewer_renderer_screenshot(v->vr, out, ann)) {
        fprintf(stderr, "umbra view: cannot save %s: out of memory\n", out);
        if (!path_given) remove(out);
    } else {
        v->pending_shots++;
        set_message(v, "saving %s ...", out);
    }
    free(ann);
}

static void set_tf(um_viewer *v, umbra_tf *tf, const char *arg, int edited)
{
    umbra_tf_free(v->tf);
    v->tf = tf;
    v->tf_edited = edited;
    if (arg) snprintf(v->tf_arg, sizeof v->tf_arg, "%s", arg);
    v->dirty = 1;
}

/* The next preset (dir 1) or the previous one (dir -1); from a TF that
 * is not a preset, the first or the last. */
static void next_preset(um_viewer *v, int dir)
{
    int count = 0;
    while (umbra_tf_preset_name(count)) count++;
    if (count == 0) return;
    v->preset = v->preset < 0 ? (dir > 0 ? 0 : count - 1) : ((v->preset + dir) % count + count) % count;
    const char *name = umbra_tf_preset_name(v->preset);
    umbra_tf *tf = umbra_tf_from_arg(name, v->vol);
    if (!tf) { set_message(v, "%s", umbra_error()); return; }
    set_tf(v, tf, name, 0);
    set_message(v, "transfer function %s", name);
    request(v, 0);
}

static void reset_view(um_viewer *v)
{
    umbra_render_options *o = &v->ro, *o0 = &v->ro0;
    o->azimuth = o0->azimuth;
    o->elevation = o0->elevation;
    o->named_view = o0->named_view;
    o->zoom = o0->zoom;
    o->pan[0] = o0->pan[0];
    o->pan[1] = o0->pan[1];
    o->light_elevation = o0->light_elevation;
    o->light_azimuth = o0->light_azimuth;
    o->have_light_dir = o0->have_light_dir;
    memcpy(o->light_dir, o0->light_dir, sizeof o->light_dir);
    v->dirty = 1;
    request(v, 0);
}

/* Keys 1..6: the named views, for a volume in a patient space. */
static void named_view(um_viewer *v, umbra_view view)
{
    umbra_render_options *o = &v->ro;
    if (v->vol->space == UMBRA_SPACE_NONE || o->index_space) {
        set_message(v, "%s", o->index_space ? "named views need --space world"
                                             : "the file names no anatomical space: no named views");
        return;
    }
    o->named_view = view;
    o->azimuth = o->elevation = 0;
    o->have_view_dir = 0;
    set_message(v, "view %s", umbra_view_name(view));
    request(v, 0);
}

/* The label map into the render options while the overlay is on and the
 * mode composite (projections refuse labels); off, --tf labels shows the
 * volume through the default TF. The channels likewise: the projections
 * show channel 0 alone. */
static void set_labels(um_viewer *v)
{
    const int on = v->labels && v->labels_on && v->ro.mode == UMBRA_MODE_COMPOSITE;
    v->ro.labels = on ? v->labels : NULL;
    v->ro.labels_only = on && v->labels_only;
    v->ro.nchannels = v->ro.mode == UMBRA_MODE_COMPOSITE ? v->nchannels : 0;
}

static void toggle_tf2d(um_viewer *v);
static void tf2d_change(um_viewer *v, int opacity_dir, int next_colour, int interactive);

static void on_key(um_viewer *v, SDL_Keycode k, Uint16 mod)
{
    if (k >= SDLK_1 && k <= SDLK_6) {
        named_view(v, (umbra_view)(UMBRA_VIEW_ANTERIOR + (k - SDLK_1)));
        return;
    }
    switch (k) {
    case SDLK_s:
        if (v->ro.mode == UMBRA_MODE_ISO) {      /* surfaces: none, raymarch, lightvolume, halfangle */
            v->ro.shadows = v->ro.shadows == UMBRA_SHADOWS_NONE ? UMBRA_SHADOWS_RAYMARCH
                          : v->ro.shadows == UMBRA_SHADOWS_RAYMARCH ? UMBRA_SHADOWS_LIGHTVOLUME
                          : v->ro.shadows == UMBRA_SHADOWS_LIGHTVOLUME ? UMBRA_SHADOWS_HALFANGLE : UMBRA_SHADOWS_NONE;
            set_message(v, "shadows %s", umbra_shadows_name(v->ro.shadows));
            request(v, 0);
            break;
        }
        if (v->ro.mode != UMBRA_MODE_COMPOSITE) {
            set_message(v, "%s has no shadows (c: back to composite)", umbra_mode_name(v->ro.mode));
            break;
        }
        v->ro.shadows = v->shadows = (umbra_shadows)((v->ro.shadows + 1) % 4);
        set_message(v, "shadows %s", umbra_shadows_name(v->ro.shadows));
        request(v, 0);
        break;
    case SDLK_c:
        if (v->ro.color[0]) { set_message(v, "--rgba colours are drawn in composite mode only"); break; }
        /* composite, mip, minip, average; the projections render without
         * shadows (and labels), composite again with the method it had;
         * iso among them when --iso gave values, with a shadow ray per hit. */
        v->ro.mode = (umbra_mode)((v->ro.mode + 1) % (v->ro.niso ? 5 : 4));
        v->ro.shadows = v->ro.mode == UMBRA_MODE_COMPOSITE ? v->shadows
                      : v->ro.mode == UMBRA_MODE_ISO ? UMBRA_SHADOWS_RAYMARCH : UMBRA_SHADOWS_NONE;
        set_labels(v);
        v->ro.tf2d = v->tf2d_on && v->ro.mode == UMBRA_MODE_COMPOSITE ? v->tf2d : NULL;   /* projections refuse a 2D TF */
        set_message(v, "mode %s", umbra_mode_name(v->ro.mode));
        request(v, 0);
        break;
    case SDLK_x:
        /* Off keeps the box, so x brings it back where it was. */
        if (!v->ro.have_crop || !v->ro.crop_index) {
            if (!v->ro.crop_index || !(v->ro.crop[1] > v->ro.crop[0])) um_cropbox_full(v->vol, v->ro.crop);
            v->ro.have_crop = v->ro.crop_index = 1;
        } else {
            v->ro.have_crop = 0;
        }
        set_message(v, v->ro.have_crop ? "crop box on: drag a face's handle" : "crop box off");
        request(v, 0);
        break;
    case SDLK_o:
        v->ro.orientation_marker = !v->ro.orientation_marker;
        set_message(v, "orientation marker %s", v->ro.orientation_marker ? "on" : "off");
        request(v, 0);
        break;
    case SDLK_b:
        v->ro.scalar_bar = !v->ro.scalar_bar;
        set_message(v, "scalar bar %s", v->ro.scalar_bar ? "on" : "off");
        request(v, 0);
        break;
    case SDLK_l:
        if (!v->labels) { set_message(v, "no label map (--labels FILE or --tf labels)"); break; }
        if (!v->labels_on && v->tf2d_on) { set_message(v, "a label map is not combined with a 2D TF (g turns it off)"); break; }
        v->labels_on = !v->labels_on;
        set_labels(v);
        set_message(v, "labels %s%s", v->labels_on ? "on" : "off",
                    v->labels_on && v->ro.mode != UMBRA_MODE_COMPOSITE ? " (shown in composite mode)" : "");
        request(v, 0);
        break;
    case SDLK_m:
        v->ro.shading = (umbra_shading)((v->ro.shading + 1) % 4);
        set_message(v, "shading %s", umbra_shading_name(v->ro.shading));
        request(v, 0);
        break;
    case SDLK_t: next_preset(v, (mod & KMOD_SHIFT) ? -1 : 1); break;
    case SDLK_g: toggle_tf2d(v); break;
    case SDLK_a:
        um_viewer_tf2d_add(v, (mod & KMOD_SHIFT) ? UMBRA_TF2D_TRIANGLE : UMBRA_TF2D_RECT, v->mouse_x, v->mouse_y);
        break;
    case SDLK_DELETE:
    case SDLK_BACKSPACE: um_viewer_tf2d_delete(v); break;
    case SDLK_LEFTBRACKET: tf2d_change(v, -1, 0, 0); break;
    case SDLK_RIGHTBRACKET: tf2d_change(v, 1, 0, 0); break;
    case SDLK_f: tf2d_change(v, 0, 1, 0); break;
    case SDLK_TAB:
        if (v->tf2d_on) {
            v->tf2d_sel = (v->tf2d_sel + 1) % v->tf2d->n;
            set_message(v, "widget %d of %d", v->tf2d_sel + 1, v->tf2d->n);
        }
        break;
    case SDLK_p: um_viewer_screenshot(v, NULL); break;
    case SDLK_r: reset_view(v); break;
    case SDLK_h: v->help = v->help >= v->help_pages ? 0 : v->help + 1; v->dirty = 1; break;
    case SDLK_q:
    case SDLK_ESCAPE: v->quitting = 1; break;
    default: break;
    }
}

/* TF editing: the opacity points as they are, with one changed. */
static void tf_replace_points(um_viewer *v, const umbra_tf_opacity_point *pts, int n)
{
    umbra_tf *tf = umbra_tf_new(v->tf->color, v->tf->ncolor, pts, n);
    if (!tf) { set_message(v, "%s", umbra_error()); return; }
    memcpy(tf->name, v->tf->name, sizeof tf->name);
    if (v->tf->ngradient > 0) umbra_tf_set_gradient_opacity(tf, v->tf->gradient, v->tf->ngradient);
    set_tf(v, tf, NULL, 1);
}

static int tf_pick(um_viewer *v, int x, int y)
{
    strip_geom g = strip(v);
    int best = -1;
    double bd = 8 * 8;
    for (int i = 0; i < v->tf->nopacity; i++) {
        const umbra_tf_opacity_point *p = &v->tf->opacity[i];
        double dx = clampd(strip_x(&g, p->x), g.x0, g.x1) - x, dy = strip_y(&g, clampd(p->a, 0, 1)) - y;
        if (dx * dx + dy * dy <= bd) { bd = dx * dx + dy * dy; best = i; }
    }
    return best;
}

static void tf_press(um_viewer *v, int button, int x, int y)
{
    strip_geom g = strip(v);
    int i = tf_pick(v, x, y);
    int n = v->tf->nopacity;
    umbra_tf_opacity_point *pts = malloc(((size_t)n + 1) * sizeof *pts);
    if (!pts) return;
    memcpy(pts, v->tf->opacity, (size_t)n * sizeof *pts);
    if (button == SDL_BUTTON_RIGHT) {
        if (i >= 0 && n > 1) {
            memmove(pts + i, pts + i + 1, (size_t)(n - i - 1) * sizeof *pts);
            tf_replace_points(v, pts, n - 1);
            request(v, 0);
        }
        free(pts);
        return;
    }
    if (i < 0) {
        if (x < g.x0 - 4 || x > g.x1 + 4 || y < g.y0 - 4 || y > g.y1 + 4) { free(pts); return; }
        double s = strip_value(&g, clampd(x, g.x0, g.x1)), half_px = 0.5 * (g.hi - g.lo) / (g.x1 - g.x0);
        umbra_tf_opacity_point *out = malloc(((size_t)n + 1) * sizeof *out);
        if (!out) { free(pts); return; }
        int m = um_viewer_strip_insert(pts, n, s, strip_a(&g, y), half_px, out, &i);
        tf_replace_points(v, out, m);
        free(out);
        request(v, 1);
    }
    free(pts);
    v->tf_sel = i;
    v->drag = UM_DRAG_TF;
    v->dirty = 1;
}

static void tf_move(um_viewer *v, int x, int y)
{
    strip_geom g = strip(v);
    int i = v->tf_sel, n = v->tf->nopacity;
    if (i < 0 || i >= n) return;
    umbra_tf_opacity_point *pts = malloc((size_t)n * sizeof *pts);
    if (!pts) return;
    memcpy(pts, v->tf->opacity, (size_t)n * sizeof *pts);
    /* Between the neighbours (so the order and the selection stay). */
    double eps = (g.hi - g.lo) * 1e-6, s = strip_value(&g, clampd(x, g.x0, g.x1));
    if (i > 0 && s < pts[i - 1].x + eps) s = pts[i - 1].x + eps;
    if (i + 1 < n && s > pts[i + 1].x - eps) s = pts[i + 1].x - eps;
    pts[i].x = s;
    pts[i].a = strip_a(&g, y);
    tf_replace_points(v, pts, n);
    free(pts);
    request(v, 1);
}

/* 2D-TF editing. A press picks a widget's handle (or the widget) and a
 * drag reshapes (or moves) it; a press on empty space adds a rectangle
 * there (and drags it); keys add, delete, change the selected widget.
 * Each edit is a new 2D TF (v->tf2d_old keeps the earlier ones alive for
 * the requests that hold them). */

/* The (value, |grad|) histogram the panel shows, made when first needed. */
static int ensure_hist2d(um_viewer *v)
{
    if (v->hist2d) return 0;
    if (!(v->hist2d = malloc(sizeof *v->hist2d))) { set_message(v, "out of memory"); return -1; }
    um_viewer_tf2d_hist(v->vol, v->hist2d);
    return 0;
}

static int panel_inside(const panel_geom *g, int x, int y) { return x >= g->x0 && x <= g->x1 && y >= g->y0 && y <= g->y1; }

/* An edit's new 2D TF in use (drawn in composite mode while it is on). */
static void set_tf2d(um_viewer *v, umbra_tf2d *t, int interactive)
{
    umbra_tf2d **old = realloc(v->tf2d_old, ((size_t)v->ntf2d_old + 1) * sizeof *old);
    if (!old) { umbra_tf2d_free(t); set_message(v, "out of memory"); return; }
    v->tf2d_old = old;
    v->tf2d_old[v->ntf2d_old++] = t;
    v->tf2d = t;
    v->tf2d_edited = 1;
    v->ro.tf2d = v->tf2d_on && v->ro.mode == UMBRA_MODE_COMPOSITE ? t : NULL;
    v->dirty = 1;
    request(v, interactive);
}

/* Why a 2D TF cannot classify with the options now (umbra_render refuses
 * these), or NULL. */
static const char *tf2d_conflict(const um_viewer *v)
{
    if (v->nchannels) return "a 2D TF is not combined with channels (--channel)";
    if (v->ro.color[0]) return "a 2D TF is not combined with colour volumes (--rgba)";
    if (v->labels && v->labels_on) return "a 2D TF is not combined with a label map (l turns the overlay off)";
    if (v->ro.classify == UMBRA_CLASSIFY_PREINTEGRATED) return "a 2D TF is not combined with --classify preintegrated";
    if (v->ro.chromatic) return "a 2D TF is not combined with --chromatic";
    return NULL;
}

/* g: the 2D TF on (a first rectangle in the panel's middle when there is
 * none yet) or off (the 1D TF and its strip again; the widgets stay). */
static void toggle_tf2d(um_viewer *v)
{
    if (v->tf2d_on) {
        v->tf2d_on = 0;
        v->ro.tf2d = NULL;
        set_message(v, "2D TF off: the 1D TF classifies (g: on again)");
        request(v, 0);
        return;
    }
    const char *why = tf2d_conflict(v);
    if (why) { set_message(v, "%s", why); return; }
    if (ensure_hist2d(v)) return;
    v->tf2d_on = 1;
    if (!v->tf2d) {
        const panel_geom g = panel(v);
        const umbra_tf2d_widget w = um_viewer_tf2d_default(UMBRA_TF2D_RECT, 0.5 * (g.vlo + g.vhi), 0.5 * g.gmax, g.vlo,
                                                           g.vhi, g.gmax, 0);
        umbra_tf2d *t = um_viewer_tf2d_edit(NULL, 0, &w);
        if (!t) { v->tf2d_on = 0; set_message(v, "%s", umbra_error()); return; }
        v->tf2d_sel = 0;
        set_tf2d(v, t, 0);
    } else {
        v->ro.tf2d = v->ro.mode == UMBRA_MODE_COMPOSITE ? v->tf2d : NULL;
        request(v, 0);
    }
    set_message(v, "2D TF on%s: click to select or add, h for the keys",
                v->ro.mode == UMBRA_MODE_COMPOSITE ? "" : " (drawn in composite mode)");
}

int um_viewer_tf2d_add(um_viewer *v, umbra_tf2d_type type, int x, int y)
{
    if (!v->tf2d_on) { set_message(v, "the 2D TF is off: g turns it on"); return -1; }
    const panel_geom g = panel(v);
    double val = 0.5 * (g.vlo + g.vhi), gm = 0.5 * g.gmax;
    if (panel_inside(&g, x, y)) {
        val = panel_value(&g, x + 0.5);
        gm = fmax(panel_grad(&g, y + 0.5), 0);
    }
    const umbra_tf2d_widget w = um_viewer_tf2d_default(type, val, gm, g.vlo, g.vhi, g.gmax, v->tf2d->n);
    umbra_tf2d *t = um_viewer_tf2d_edit(v->tf2d, v->tf2d->n, &w);
    if (!t) { set_message(v, "%s", umbra_error()); return -1; }
    v->tf2d_sel = t->n - 1;
    set_tf2d(v, t, 0);
    set_message(v, "widget %d: a new %s", t->n, type == UMBRA_TF2D_RECT ? "rectangle" : "triangle");
    return 0;
}

/* The selected widget's index, or -1 after saying there is none. */
static int tf2d_selected(um_viewer *v)
{
    if (!v->tf2d_on) { set_message(v, "the 2D TF is off: g turns it on"); return -1; }
    if (v->tf2d_sel < 0 || v->tf2d_sel >= v->tf2d->n) { set_message(v, "no widget selected: click one (or Tab)"); return -1; }
    return v->tf2d_sel;
}

int um_viewer_tf2d_delete(um_viewer *v)
{
    const int k = tf2d_selected(v);
    if (k < 0) return -1;
    umbra_tf2d *t = um_viewer_tf2d_edit(v->tf2d, k, NULL);
    if (!t) { set_message(v, "%s", umbra_error()); return -1; }
    v->tf2d_sel = -1;
    set_tf2d(v, t, 0);
    set_message(v, "widget %d deleted (%d left)", k + 1, t->n);
    return 0;
}

/* The selected widget's opacity a step up or down ([ ], the wheel), or
 * its colour the palette's next (f). */
static void tf2d_change(um_viewer *v, int opacity_dir, int next_colour, int interactive)
{
    const int k = tf2d_selected(v);
    if (k < 0) return;
    umbra_tf2d_widget w = v->tf2d->w[k];
    if (opacity_dir) w.opacity = um_viewer_tf2d_opacity_step(w.opacity, opacity_dir);
    if (next_colour) um_viewer_tf2d_palette(um_viewer_tf2d_palette_next(w.color), w.color);
    if (!next_colour && w.opacity == v->tf2d->w[k].opacity) return;      /* at 0 or 1 already */
    umbra_tf2d *t = um_viewer_tf2d_edit(v->tf2d, k, &w);
    if (!t) { set_message(v, "%s", umbra_error()); return; }
    set_tf2d(v, t, interactive);
    set_message(v, "widget %d: opacity %.2f, colour %.2f,%.2f,%.2f", k + 1, w.opacity, w.color[0], w.color[1],
                w.color[2]);
}

static void tf2d_press(um_viewer *v, int button, int x, int y)
{
    panel_geom g = panel(v);
    const double tv = 4.0 * (g.vhi - g.vlo) / (g.x1 - g.x0), tg = 4.0 * g.gmax / (g.y1 - g.y0);
    v->tf2d_v0 = panel_value(&g, x + 0.5);
    v->tf2d_g0 = panel_grad(&g, y + 0.5);
    um_tf2d_handle hd = UM_TF2D_MOVE;
    const int k = um_viewer_tf2d_pick(v->tf2d, g.gmax, v->tf2d_v0, v->tf2d_g0, tv, tg, &hd);
    if (button == SDL_BUTTON_RIGHT) {             /* as in the strip: right-click removes */
        if (k >= 0) { v->tf2d_sel = k; um_viewer_tf2d_delete(v); }
        return;
    }
    if (button != SDL_BUTTON_LEFT) return;
    if (k >= 0) {
        v->tf2d_sel = k;
        v->tf2d_handle = hd;
    } else if (panel_inside(&g, x, y) && um_viewer_tf2d_add(v, UMBRA_TF2D_RECT, x, y) == 0) {
        v->tf2d_handle = UM_TF2D_MOVE;            /* the new rectangle follows the drag */
    } else {
        v->tf2d_sel = -1;
        v->dirty = 1;
        return;
    }
    v->tf2d_start = v->tf2d->w[v->tf2d_sel];
    v->drag = UM_DRAG_TF2D;
    v->dirty = 1;
}

static void tf2d_move(um_viewer *v, int x, int y)
{
    if (v->tf2d_sel < 0 || v->tf2d_sel >= v->tf2d->n) return;
    panel_geom g = panel(v);
    umbra_tf2d_widget w = v->tf2d_start;
    um_viewer_tf2d_drag(&w, v->tf2d_handle, panel_value(&g, x + 0.5) - v->tf2d_v0,
                        panel_grad(&g, y + 0.5) - v->tf2d_g0, g.gmax);
    umbra_tf2d *t = um_viewer_tf2d_edit(v->tf2d, v->tf2d_sel, &w);
    if (!t) { set_message(v, "%s", umbra_error()); return; }
    set_tf2d(v, t, 1);
}

static void on_press(um_viewer *v, int button, int x, int y)
{
    if (v->drag != UM_DRAG_NONE) return;
    v->last_x = x;
    v->last_y = y;
    if (y >= v->H) {
        if (v->tf2d_on) tf2d_press(v, button, x, y);
        else tf_press(v, button, x, y);
        return;
    }
    int shift = (SDL_GetModState() & KMOD_SHIFT) || v->shift_script;
    v->shift_script = 0;               /* the script's shift holds for one press */
    const int face = button == SDL_BUTTON_LEFT && !shift && v->ro.have_crop && v->ro.crop_index
                         ? um_cropbox_pick(v->vol, &v->ro, v->ro.crop, x + 0.5, y + 0.5, 6.0) : -1;
    if (face >= 0) {
        v->crop_face = face;
        v->drag = UM_DRAG_CROP;
    } else if (button == SDL_BUTTON_LEFT && shift) {
        light_thaw(&v->ro);
        v->drag = UM_DRAG_LIGHT;
    } else if (button == SDL_BUTTON_LEFT) {
        /* The light stays where it is in the world while the camera turns
         * around the volume, so the light grid is reused. */
        if (v->ro.shadows == UMBRA_SHADOWS_LIGHTVOLUME) light_freeze(&v->ro);
        v->drag = UM_DRAG_ORBIT;
    } else if (button == SDL_BUTTON_RIGHT || button == SDL_BUTTON_MIDDLE) {
        v->drag = UM_DRAG_PAN;
    }
    v->dirty = 1;
}

static void on_motion(um_viewer *v, int x, int y)
{
    int dx = x - v->last_x, dy = y - v->last_y;
    if (v->drag == UM_DRAG_NONE || (dx == 0 && dy == 0)) return;
    v->last_x = x;
    v->last_y = y;
    double k = 250.0 / v->W;           /* degrees per pixel */
    umbra_render_options *o = &v->ro;
    switch (v->drag) {
    case UM_DRAG_ORBIT:
        unname_view(o);
        o->azimuth = fmod(o->azimuth - k * dx, 360.0);
        o->elevation = clampd(o->elevation + k * dy, -90, 90);
        break;
    case UM_DRAG_LIGHT:
        o->light_azimuth = fmod(o->light_azimuth + k * dx + 540.0, 360.0) - 180.0;
        o->light_elevation = clampd(o->light_elevation - k * dy, -90, 90);
        break;
    case UM_DRAG_PAN:
        o->pan[0] -= 2.0 * dx / v->H;
        o->pan[1] += 2.0 * dy / v->H;
        break;
    case UM_DRAG_TF: tf_move(v, x, y); return;
    case UM_DRAG_TF2D: tf2d_move(v, x, y); return;
    case UM_DRAG_CROP: um_cropbox_drag(v->vol, o, o->crop, v->crop_face, dx, dy); break;
    default: return;
    }
    request(v, 1);
}

static void on_release(um_viewer *v)
{
    if (v->drag == UM_DRAG_NONE) return;
    v->drag = UM_DRAG_NONE;
    v->dirty = 1;
    if (v->moving) {
        um_viewer_renderer_settle(v->vr);
        v->moving = 0;
    }
}

static void handle(um_viewer *v, const SDL_Event *e)
{
    switch (e->type) {
    case SDL_QUIT: v->quitting = 1; break;
    case SDL_KEYDOWN: if (!e->key.repeat) on_key(v, e->key.keysym.sym, e->key.keysym.mod); break;
    case SDL_MOUSEBUTTONDOWN:
        v->mouse_x = e->button.x;
        v->mouse_y = e->button.y;
        on_press(v, e->button.button, e->button.x, e->button.y);
        break;
    case SDL_MOUSEBUTTONUP: on_release(v); break;
    case SDL_MOUSEMOTION:
        v->mouse_x = e->motion.x;
        v->mouse_y = e->motion.y;
        on_motion(v, e->motion.x, e->motion.y);
        break;
    case SDL_MOUSEWHEEL: {
        int dy = e->wheel.direction == SDL_MOUSEWHEEL_FLIPPED ? -e->wheel.y : e->wheel.y;
        if (dy == 0) break;
        if (v->tf2d_on && v->mouse_y >= v->H) {        /* over the 2D-TF panel: the selected widget's opacity */
            for (int i = 0; i < abs(dy); i++) tf2d_change(v, dy > 0 ? 1 : -1, 0, 1);
            break;
        }
        v->ro.zoom = clampd(v->ro.zoom * pow(1.15, dy), 1e-2, 1e2);
        request(v, 1);
        break;
    }
    case SDL_WINDOWEVENT:
        if (e->window.event == SDL_WINDOWEVENT_EXPOSED) v->dirty = 1;
        break;
    default: break;
    }
}

/* A frame from the workers: shown if it is newer than what is shown. */
static void accept_frame(um_viewer *v, um_viewer_frame *f)
{
    const um_viewer_frame *s = v->shown;
    if (s && (f->gen < s->gen || (f->gen == s->gen && f->level < s->level))) {
        um_viewer_frame_free(f);
        return;
    }
    um_viewer_frame_free(v->shown);
    v->shown = f;
    v->dirty = 1;
    v->frames++;
    update_title(v);
    if (v->frame_log) {
        double t = now_s();
        printf("{\"frame\":%ld,\"t_ms\":%.1f,\"width\":%d,\"height\":%d,\"level\":%d,\"step\":%g,"
               "\"render_ms\":%.2f,\"since_input_ms\":%.1f,\"current\":%s,\"moving\":%s,\"dragging\":%s,"
               "\"shadows\":\"%s\",\"light_cached\":%s}\n",
               v->frames, 1e3 * (t - v->t0), f->width, f->height, f->level, f->step, f->render_ms,
               1e3 * (t - v->last_input), f->gen == v->gen ? "true" : "false", v->moving ? "true" : "false",
               v->drag != UM_DRAG_NONE ? "true" : "false", umbra_shadows_name(f->ro.shadows),
               f->light_cached ? "true" : "false");
        fflush(stdout);
    }
}

static void drain_messages(um_viewer *v)
{
    int failed;
    char *path, *m;
    while ((m = um_viewer_renderer_message(v->vr, &failed, &path))) {
        if (path) v->pending_shots--;
        if (failed) {
            fprintf(stderr, "umbra view: %s\n", m);
            set_message(v, "%s", m);
            if (path) {
                FILE *f = fopen(path, "rb");      /* an unused reserved name: remove it */
                if (f && fgetc(f) == EOF) remove(path);
                if (f) fclose(f);
                if (v->have_script) v->sc.failed = 1;
            }
        } else {
            printf("%s\n", m);
            fflush(stdout);
            if (path) set_message(v, "saved %s", path);
        }
        if (path && v->shot_wait && !strcmp(path, v->shot_wait)) {
            free(v->shot_wait);
            v->shot_wait = NULL;
        }
        free(path);
        free(m);
    }
}

/* ------------------------------------------------------------- command */

/* From the workers: something is ready (the loop polls; this only makes
 * it look at once). */
static void wake(void *user)
{
    um_viewer *v = user;
    SDL_Event e;
    memset(&e, 0, sizeof e);
    e.type = v->wake_event;
    SDL_PushEvent(&e);
}

/* The viewer's own options out of argv (the rest goes to the CLI parser). */
static int take_view_options(int *argc, char **argv, const char **script_path, int *frame_log, const char **tf2d_out)
{
    int n = 0;
    for (int i = 0; i < *argc; i++) {
        if (i >= 2 && !strcmp(argv[i], "--script")) {
            if (i + 1 >= *argc) { fputs("umbra view: --script needs a file\n", stderr); return 1; }
            *script_path = argv[++i];
        } else if (i >= 2 && !strcmp(argv[i], "--save-tf2d")) {
            if (i + 1 >= *argc || !argv[i + 1][0]) { fputs("umbra view: --save-tf2d needs a file\n", stderr); return 1; }
            *tf2d_out = argv[++i];
        } else if (i >= 2 && !strcmp(argv[i], "--frame-log")) {
            *frame_log = 1;
        } else {
            argv[n++] = argv[i];
        }
    }
    *argc = n;
    return 0;
}

int um_viewer_main(int argc, char **argv)
{
    um_viewer V, *v = &V;
    um_viewer_args va;
    memset(v, 0, sizeof *v);
    memset(&va, 0, sizeof va);
    const char *script_path = NULL;
    char **args = malloc(((size_t)argc + 1) * sizeof *args);
    if (!args) { fputs("umbra view: out of memory\n", stderr); return 1; }
    memcpy(args, argv, (size_t)argc * sizeof *args);
    args[argc] = NULL;
    int status = 1;
    umbra_volume *vol = NULL;
    if (take_view_options(&argc, args, &script_path, &v->frame_log, &v->tf2d_out)) goto out;
    if (script_path) {
        if (um_viewer_script_load(&v->sc, script_path)) goto out;
        v->have_script = 1;
    }
    if (um_viewer_setup(argc, args, &va, &vol)) goto out;
    v->va = &va;
    v->vol = vol;
    /* --rgba with an alpha component and no --tf: the alpha is the opacity
     * (as umbra render takes it; the command then has no --tf). */
    v->tf = va.rgba_alpha_tf ? um_cli_rgba_alpha_tf() : umbra_tf_from_arg(va.tf, vol);
    if (!v->tf) { fprintf(stderr, "umbra view: %s\n", umbra_error()); goto out; }
    if (va.rgba_alpha_tf) snprintf(v->tf->name, sizeof v->tf->name, "alpha");
    if (v->tf->ignored_gradient && !va.quiet)
        fprintf(stderr, "umbra view: warning: '%s' has a gradient opacity, which umbra does not apply\n", va.tf);
    snprintf(v->tf_arg, sizeof v->tf_arg, "%s", va.rgba_alpha_tf ? "" : va.tf);
    v->preset = -1;
    for (int i = 0; umbra_tf_preset_name(i); i++)
        if (!strcmp(umbra_tf_preset_name(i), va.tf)) v->preset = i;

    v->ro = va.ro;
    v->labels = va.ro.labels;
    v->labels_only = va.ro.labels_only;
    v->labels_on = v->labels != NULL;
    v->tf2d = va.ro.tf2d;
    v->tf2d_on = v->tf2d != NULL;
    v->nchannels = va.ro.nchannels;
    if (v->ro.have_view_dir) {
        /* The viewer orbits by azimuth/elevation: the same direction as those
         * (with +z up). */
        double *d = v->ro.view_dir, n = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        v->ro.elevation = deg(asin(clampd(-d[2] / n, -1, 1)));
        v->ro.azimuth = deg(atan2(-d[0], d[1]));
        v->ro.have_view_dir = 0;
        if (!va.quiet) fprintf(stderr, "umbra view: --view-dir becomes --view %.6g,%.6g (up is +z)\n",
                               v->ro.azimuth, v->ro.elevation);
    }
    /* The orientation marker is on in the viewer (o turns it off). */
    v->ro.orientation_marker = 1;
    v->shadows = v->ro.shadows;
    v->ro0 = v->ro;
    v->W = v->ro.width;
    v->H = v->ro.height;
    v->win_w = v->W;
    v->win_h = v->H + STRIP_H;
    v->tf_sel = -1;
    v->help_pages = 1;                 /* until the help is drawn (draw_help counts them) */
    histogram(vol, v->hist);
    v->tf2d_sel = -1;
    if (v->tf2d && ensure_hist2d(v)) { fprintf(stderr, "umbra view: out of memory\n"); goto out; }

    SDL_SetMainReady();
    /* Everything is drawn on the CPU, so the software renderer on a plain
     * X11 framebuffer is all it takes: no OpenGL is loaded (cheapest under
     * Xvfb, nothing of Mesa's to leak). SDL_RENDER_DRIVER and
     * SDL_FRAMEBUFFER_ACCELERATION in the environment override. */
    SDL_SetHintWithPriority(SDL_HINT_RENDER_DRIVER, "software", SDL_HINT_DEFAULT);
    SDL_SetHintWithPriority(SDL_HINT_FRAMEBUFFER_ACCELERATION, "0", SDL_HINT_DEFAULT);
    if (SDL_Init(SDL_INIT_VIDEO) != 0) {
        fprintf(stderr, "umbra view: cannot open a window: %s\n", SDL_GetError());
        goto out;
    }
    /* SDL falls back to an invisible window when there is no display; only
     * when asked for (SDL_VIDEODRIVER=offscreen) is that wanted. */
    const char *driver = SDL_GetCurrentVideoDriver();
    if (driver && (!strcmp(driver, "offscreen") || !strcmp(driver, "dummy")) && !getenv("SDL_VIDEODRIVER")) {
        fputs("umbra view: cannot open a window: no display (is DISPLAY set?)\n", stderr);
        goto quit_sdl;
    }
    v->wake_event = SDL_RegisterEvents(1);
    v->win = SDL_CreateWindow("umbra view", SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED, v->win_w, v->win_h, 0);
    if (v->win) v->ren = SDL_CreateRenderer(v->win, -1, 0);
    if (v->win && !v->ren) v->ren = SDL_CreateRenderer(v->win, -1, SDL_RENDERER_SOFTWARE);
    if (v->ren) v->tex = SDL_CreateTexture(v->ren, SDL_PIXELFORMAT_ARGB8888, SDL_TEXTUREACCESS_STREAMING,
                                           v->win_w, v->win_h);
    v->fb = malloc((size_t)v->win_w * v->win_h * sizeof *v->fb);
    if (!v->win || !v->ren || !v->tex || !v->fb || v->wake_event == (Uint32)-1) {
        fprintf(stderr, "umbra view: cannot open a %dx%d window: %s\n", v->win_w, v->win_h,
                v->fb ? SDL_GetError() : "out of memory");
        goto quit_sdl;
    }
    v->vr = um_viewer_renderer_start(vol, va.background, va.alpha, &va.debug, wake, v);
    if (!v->vr) { fputs("umbra view: cannot start the render threads\n", stderr); goto quit_sdl; }

    v->t0 = now_s();
    request(v, 0);
    present(v);
    v->running = 1;
    while (v->running) {
        /* Polling, not SDL_WaitEventTimeout: SDL's wake-up of a waiting
         * thread (an XSendEvent to the window from its own connection) can
         * race with the window's destruction and kill the process with a
         * BadWindow error at exit. A 4 ms nap costs nothing. */
        SDL_Event e;
        int any = 0;
        while (SDL_PollEvent(&e)) { handle(v, &e); any = 1; }
        if (!any && !v->dirty) SDL_Delay(4);
        double t = now_s();
        um_viewer_frame *f;
        while ((f = um_viewer_renderer_take(v->vr))) accept_frame(v, f);
        drain_messages(v);
        if (v->moving && t - v->last_input > (v->drag != UM_DRAG_NONE ? SETTLE_HELD_S : SETTLE_S)) {
            um_viewer_renderer_settle(v->vr);
            v->moving = 0;
        }
        if (v->have_script) um_viewer_script_tick(v, t);
        if (v->message[0] && t >= v->message_until) { v->message[0] = '\0'; v->dirty = 1; }
        if (v->quitting) {
            /* Screenshots asked for are still written; the window goes first. */
            if (v->pending_shots <= 0) v->running = 0;
            else SDL_HideWindow(v->win);
        }
        if (v->dirty && v->running) present(v);
    }
    status = v->have_script && v->sc.failed ? 1 : 0;
    /* --save-tf2d: the 2D TF as the user left it. */
    if (v->tf2d_out && v->tf2d_edited && v->tf2d_saved != v->tf2d) {
        if (um_viewer_write_tf2d_json(v->tf2d, v->tf2d_out, 1)) {
            fprintf(stderr, "umbra view: %s\n", umbra_error());
            status = 1;
        } else {
            printf("umbra view: saved the 2D TF %s\n", v->tf2d_out);
        }
    }
quit_sdl:
    /* The window goes at once (texture, renderer, window: in that order);
     * the workers then finish the frames they are rendering. */
    if (v->tex) SDL_DestroyTexture(v->tex);
    if (v->ren) SDL_DestroyRenderer(v->ren);
    if (v->win) SDL_DestroyWindow(v->win);
    um_viewer_renderer_stop(v->vr);
    SDL_Quit();
out:
    um_viewer_frame_free(v->shown);
    free(v->fb);
    free(v->shot_wait);
    umbra_tf_free(v->tf);
    for (int i = 0; i < v->ntf2d_old; i++) umbra_tf2d_free(v->tf2d_old[i]);
    free(v->tf2d_old);
    free(v->hist2d);
    um_viewer_args_free(&va);
    umbra_volume_free(vol);
    if (v->have_script) um_viewer_script_free(&v->sc);
    free(args);
    return status;
}
