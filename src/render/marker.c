/* marker.c -- the orientation marker: the world's axes projected by the
 * camera's basis, drawn as lines from a centre in the image's lower left
 * corner, lettered at their ends from the built-in 5 x 7 font (font5x7.c). */
#include "render/marker.h"
#include "render/font5x7.h"

#include <math.h>
#include <stdlib.h>

/* The axes' colours, linear RGB: x red, y green, z blue. */
static const float colours[3][3] = {{0.90f, 0.08f, 0.06f}, {0.10f, 0.75f, 0.10f}, {0.15f, 0.35f, 1.00f}};

void um_orientation_marker_colour(int axis, int letter, float rgb[3])
{
    for (int ch = 0; ch < 3; ch++) rgb[ch] = letter ? 0.35f + 0.65f * colours[axis][ch] : colours[axis][ch];
}

static double clampd(double v, double lo, double hi) { return v < lo ? lo : v > hi ? hi : v; }

void um_orientation_marker_layout(int w, int h, const double right[3], const double up[3], const double forward[3],
                                  int anatomical, um_marker_layout *ly)
{
    const int small = w < h ? w : h;
    int side = (int)lround(0.12 * small);
    if (side < 40) side = 40;
    ly->x0 = 0;
    ly->x1 = side < w ? side : w;
    ly->y0 = h - side > 0 ? h - side : 0;
    ly->y1 = h;
    ly->cx = 0.5 * side;
    ly->cy = h - 0.5 * side;
    ly->scale = side >= 64 ? 2 : 1;
    const double gw = 5.0 * ly->scale, gh = 7.0 * ly->scale;
    /* The arms leave room for a letter and a gap at their ends. */
    const double arm = 0.5 * side - 0.5 * gh - 3;
    static const char pos[2][3] = {{'x', 'y', 'z'}, {'L', 'P', 'S'}}, neg[3] = {'R', 'A', 'I'};
    ly->n = 0;
    for (int a = 0; a < 3; a++)
        for (int sign = 1; sign >= -1; sign -= 2) {
            if (sign < 0 && !anatomical) continue;
            /* World axis a's end, in image pixels (y down). */
            double px = sign * right[a], py = -sign * up[a], len = sqrt(px * px + py * py);
            int k = ly->n++;
            ly->item[k].axis = a;
            ly->item[k].sign = sign;
            ly->item[k].letter = sign > 0 ? pos[anatomical ? 1 : 0][a] : neg[a];
            ly->item[k].ex = ly->cx + arm * px;
            ly->item[k].ey = ly->cy + arm * py;
            ly->item[k].depth = sign * forward[a];
            /* The letter beyond the end; an axis along the view keeps its
             * letter by the centre (the near end's is drawn last, on top). */
            double reach = arm * len + 0.5 * gh + 2;
            double lx = len > 1e-6 ? ly->cx + reach * px / len : ly->cx, ly_ = len > 1e-6 ? ly->cy + reach * py / len : ly->cy;
            ly->item[k].lx = clampd(lx, ly->x0 + 0.5 * gw + 1, ly->x0 + side - 0.5 * gw - 1);
            ly->item[k].ly = clampd(ly_, h - side + 0.5 * gh + 1, h - 0.5 * gh - 1);
        }
    /* Far first: the near parts are drawn over them. */
    for (int i = 1; i < ly->n; i++)
        for (int j = i; j > 0 && ly->item[j].depth > ly->item[j - 1].depth; j--) {
            um_marker_item t = ly->item[j];
            ly->item[j] = ly->item[j - 1];
            ly->item[j - 1] = t;
        }
}

/* Composite colour c (opaque) with coverage cov over pixel (x, y), if it
 * lies in the marker's corner. */
static void put(umbra_image *img, const um_marker_layout *ly, int x, int y, const float c[3], float cov)
{
    if (x < ly->x0 || x >= ly->x1 || y < ly->y0 || y >= ly->y1 || !(cov > 0.f)) return;
    if (cov > 1.f) cov = 1.f;
    float *p = img->rgba + 4 * ((size_t)y * img->width + x);
    for (int ch = 0; ch < 3; ch++) p[ch] = c[ch] * cov + p[ch] * (1.f - cov);
    p[3] = cov + p[3] * (1.f - cov);
}

/* An anti-aliased line from (ax, ay) to (bx, by), width wd, opacity op. */
static void line(umbra_image *img, const um_marker_layout *ly, double ax, double ay, double bx, double by, double wd,
                 const float c[3], float op)
{
    const double dx = bx - ax, dy = by - ay, l2 = dx * dx + dy * dy, r = 0.5 * wd + 1;
    int xa = (int)floor(fmin(ax, bx) - r), xb = (int)ceil(fmax(ax, bx) + r);
    int ya = (int)floor(fmin(ay, by) - r), yb = (int)ceil(fmax(ay, by) + r);
    xa = xa > ly->x0 ? xa : ly->x0;
    xb = xb < ly->x1 - 1 ? xb : ly->x1 - 1;
    ya = ya > ly->y0 ? ya : ly->y0;
    yb = yb < ly->y1 - 1 ? yb : ly->y1 - 1;
    for (int y = ya; y <= yb; y++)
        for (int x = xa; x <= xb; x++) {
            double qx = x + 0.5 - ax, qy = y + 0.5 - ay;
            double t = l2 > 0 ? clampd((qx * dx + qy * dy) / l2, 0, 1) : 0;
            double ex = qx - t * dx, ey = qy - t * dy, dist = sqrt(ex * ex + ey * ey);
            put(img, ly, x, y, c, op * (float)clampd(0.5 * wd + 0.5 - dist, 0, 1));
        }
}

/* Letter ch centred at (cx, cy), cells of s x s pixels, with a dark rim
 * one pixel wide so that it reads over any image. */
static void letter(umbra_image *img, const um_marker_layout *ly, char ch, double cx, double cy, int s, const float c[3])
{
    const unsigned char *g = um_font5x7_glyph(ch);
    if (!g) return;
    const int x0 = (int)lround(cx - 2.5 * s), y0 = (int)lround(cy - 3.5 * s);
    static const float dark[3] = {0, 0, 0};
    for (int pass = 0; pass < 2; pass++)
        for (int r = 0; r < 7; r++)
            for (int col = 0; col < 5; col++) {
                if (!(g[r] >> (4 - col) & 1)) continue;
                const int m = pass == 0 ? 1 : 0;   /* the rim: each cell grown by a pixel */
                for (int y = y0 + r * s - m; y < y0 + (r + 1) * s + m; y++)
                    for (int x = x0 + col * s - m; x < x0 + (col + 1) * s + m; x++)
                        put(img, ly, x, y, pass == 0 ? dark : c, pass == 0 ? 0.75f : 1.f);
            }
}

void um_draw_orientation_marker(umbra_image *img, const double right[3], const double up[3], const double forward[3],
                                int anatomical)
{
    if (!img || !img->rgba || img->width < 1 || img->height < 1) return;
    um_marker_layout ly;
    um_orientation_marker_layout(img->width, img->height, right, up, forward, anatomical, &ly);
    const double wd = ly.scale > 1 ? 2.5 : 1.6;
    /* The lines, far first, then the letters over them (far first too):
     * a letter by the centre (an axis along the view) stays legible. */
    for (int i = 0; i < ly.n; i++) {
        float c[3];
        um_orientation_marker_colour(ly.item[i].axis, 0, c);
        /* Negative ends (anatomical only): a thinner, fainter line. */
        const int neg = ly.item[i].sign < 0;
        line(img, &ly, ly.cx, ly.cy, ly.item[i].ex, ly.item[i].ey, neg ? 0.6 * wd : wd, c, neg ? 0.6f : 1.f);
    }
    for (int i = 0; i < ly.n; i++) {
        float lc[3];
        um_orientation_marker_colour(ly.item[i].axis, 1, lc);
        letter(img, &ly, ly.item[i].letter, ly.item[i].lx, ly.item[i].ly, ly.scale, lc);
    }
}
