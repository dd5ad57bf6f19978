/* tf2d_panel.c -- the viewer's 2D-TF panel's arithmetic (tf2d_panel.h). */
#include "tf2d_panel.h"
#include "base/atomic.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

void um_viewer_tf2d_hist(const umbra_volume *vol, um_tf2d_hist *h)
{
    static double count[UM_TF2D_HIST_G][UM_TF2D_HIST_V];
    memset(count, 0, sizeof count);
    memset(h->c, 0, sizeof h->c);
    h->vlo = vol->min;
    h->vhi = vol->max > vol->min ? vol->max : vol->min + 1;
    const int64_t *n = vol->dims;
    const double inv[3] = {0.5 / vol->spacing[0], 0.5 / vol->spacing[1], 0.5 / vol->spacing[2]};
    const int64_t voxels = n[0] * n[1] * n[2], stride = voxels > (1 << 22) ? voxels / (1 << 22) + 1 : 1;
    /* Two passes over the same voxels: the largest magnitude, then the counts. */
    double gmax = 0;
    for (int pass = 0; pass < 2; pass++) {
        const double gs = gmax > 0 ? UM_TF2D_HIST_G / gmax : 0, vs = UM_TF2D_HIST_V / (h->vhi - h->vlo);
        for (int64_t idx = 0; idx < voxels; idx += stride) {
            const int64_t i = idx % n[0], j = idx / n[0] % n[1], k = idx / (n[0] * n[1]);
            if (i < 1 || j < 1 || k < 1 || i >= n[0] - 1 || j >= n[1] - 1 || k >= n[2] - 1) continue;
            const double gx = (umbra_volume_get(vol, i + 1, j, k) - umbra_volume_get(vol, i - 1, j, k)) * inv[0];
            const double gy = (umbra_volume_get(vol, i, j + 1, k) - umbra_volume_get(vol, i, j - 1, k)) * inv[1];
            const double gz = (umbra_volume_get(vol, i, j, k + 1) - umbra_volume_get(vol, i, j, k - 1)) * inv[2];
            const double g = sqrt(gx * gx + gy * gy + gz * gz);
            if (!isfinite(g)) continue;
            if (pass == 0) { if (g > gmax) gmax = g; continue; }
            const double x = (umbra_volume_get(vol, i, j, k) - h->vlo) * vs, y = g * gs;
            const int b = x >= UM_TF2D_HIST_V - 1 ? UM_TF2D_HIST_V - 1 : x > 0 ? (int)x : 0;
            const int r = y >= UM_TF2D_HIST_G - 1 ? UM_TF2D_HIST_G - 1 : y > 0 ? (int)y : 0;
            count[r][b]++;
        }
        if (pass == 0 && !(gmax > 0)) gmax = 1;
    }
    h->gmax = gmax;
    double mx = 0;
    for (int r = 0; r < UM_TF2D_HIST_G; r++)
        for (int b = 0; b < UM_TF2D_HIST_V; b++) mx = count[r][b] > mx ? count[r][b] : mx;
    for (int r = 0; r < UM_TF2D_HIST_G; r++)
        for (int b = 0; b < UM_TF2D_HIST_V; b++) h->c[r][b] = mx > 0 ? (float)(log1p(count[r][b]) / log1p(mx)) : 0.f;
}

static int near(double v, double g, double hv, double hg, double tv, double tg)
{
    return fabs(v - hv) <= tv && fabs(g - hg) <= tg;
}

int um_viewer_tf2d_pick(const umbra_tf2d *t, double gmax, double v, double g, double tol_v, double tol_g,
                        um_tf2d_handle *handle)
{
    for (int k = t->n - 1; k >= 0; k--) {
        const umbra_tf2d_widget *w = &t->w[k];
        if (w->type == UMBRA_TF2D_RECT) {
            const double top = w->gradient[1] < gmax ? w->gradient[1] : gmax;
            const double cv[4] = {w->value[0], w->value[1], w->value[0], w->value[1]};
            const double cg[4] = {w->gradient[0], w->gradient[0], top, top};
            for (int c = 0; c < 4; c++)
                if (near(v, g, cv[c], cg[c], tol_v, tol_g)) { *handle = (um_tf2d_handle)(UM_TF2D_C00 + c); return k; }
        } else {
            if (near(v, g, w->value[0], 0, tol_v, tol_g)) { *handle = UM_TF2D_APEX; return k; }
            if (near(v, g, w->value[0] + 0.5 * w->width, w->gradient[1], tol_v, tol_g)) { *handle = UM_TF2D_TOP; return k; }
        }
    }
    for (int k = t->n - 1; k >= 0; k--) {
        const umbra_tf2d_widget *w = &t->w[k];
        int in;
        if (w->type == UMBRA_TF2D_RECT)
            in = v >= w->value[0] && v <= w->value[1] && g >= w->gradient[0] && g <= w->gradient[1];
        else
            in = g >= w->gradient[0] && g <= w->gradient[1] && fabs(v - w->value[0]) <= 0.5 * w->width * g / w->gradient[1];
        if (in) { *handle = UM_TF2D_MOVE; return k; }
    }
    return -1;
}

void um_viewer_tf2d_drag(umbra_tf2d_widget *w, um_tf2d_handle handle, double dv, double dg, double gmax)
{
    if (handle == UM_TF2D_MOVE) {
        w->value[0] += dv;
        w->value[1] += dv;
        if (w->gradient[0] + dg < 0) dg = -w->gradient[0];
        w->gradient[0] += dg;
        if (isfinite(w->gradient[1])) w->gradient[1] += dg;
        return;
    }
    if (w->type == UMBRA_TF2D_TRIANGLE) {
        if (handle == UM_TF2D_APEX) { w->value[0] += dv; w->value[1] = w->value[0]; return; }
        w->width = fmax(w->width + 2 * dv, 1e-9 * (fabs(w->value[0]) + 1));
        w->gradient[1] = fmax(w->gradient[1] + dg, fmax(w->gradient[0], 1e-9 * gmax));
        return;
    }
    const int right = handle == UM_TF2D_C10 || handle == UM_TF2D_C11, top = handle == UM_TF2D_C01 || handle == UM_TF2D_C11;
    double *vs = &w->value[right ? 1 : 0], *gs = &w->gradient[top ? 1 : 0];
    *vs += dv;
    if (w->value[0] > w->value[1]) *vs = w->value[right ? 0 : 1];
    if (top) {
        const double g = (isfinite(*gs) ? *gs : gmax) + dg;
        *gs = g >= gmax ? INFINITY : g < w->gradient[0] ? w->gradient[0] : g;
    } else {
        *gs += dg;
        if (*gs < 0) *gs = 0;
        if (*gs > w->gradient[1]) *gs = w->gradient[1];
    }
}

static const double palette[UM_TF2D_PALETTE][3] = {
    {1, 0.45, 0.1}, {0.15, 0.45, 1}, {0.2, 0.8, 0.2}, {0.9, 0.1, 0.1},
    {1, 0.4, 0.7},  {0.8, 0.2, 0.9}, {1, 1, 1},      {0.1, 0.8, 0.8},   /* no yellow: the selection's */
};

void um_viewer_tf2d_palette(int k, double rgb[3])
{
    k = (k % UM_TF2D_PALETTE + UM_TF2D_PALETTE) % UM_TF2D_PALETTE;
    memcpy(rgb, palette[k], sizeof palette[k]);
}

int um_viewer_tf2d_palette_next(const double rgb[3])
{
    for (int k = 0; k < UM_TF2D_PALETTE; k++)
        if (rgb[0] == palette[k][0] && rgb[1] == palette[k][1] && rgb[2] == palette[k][2])
            return (k + 1) % UM_TF2D_PALETTE;
    return 0;
}

umbra_tf2d_widget um_viewer_tf2d_default(umbra_tf2d_type type, double v, double g, double vlo, double vhi, double gmax,
                                         int k)
{
    umbra_tf2d_widget w;
    memset(&w, 0, sizeof w);
    const double dv = (vhi > vlo ? vhi - vlo : 1) / 8, gm = gmax > 0 ? gmax : 1;
    w.type = type;
    w.opacity = 0.5;
    um_viewer_tf2d_palette(k, w.color);
    if (type == UMBRA_TF2D_RECT) {
        w.value[0] = v - 0.5 * dv;
        w.value[1] = v + 0.5 * dv;
        w.gradient[0] = fmax(g - gm / 8, 0);
        w.gradient[1] = w.gradient[0] + gm / 4;
    } else {
        w.value[0] = w.value[1] = v;
        w.width = dv;
        w.gradient[1] = fmax(g, gm / 4);
    }
    return w;
}

umbra_tf2d *um_viewer_tf2d_edit(const umbra_tf2d *t, int k, const umbra_tf2d_widget *w)
{
    const int n = t ? t->n : 0;
    if (k < 0 || k > n || (k == n && !w)) {
        umbra_error_set("the 2D TF has no widget %d", k + 1);
        return NULL;
    }
    if (!w && n == 1) {
        umbra_error_set("a 2D TF keeps one widget at least (g turns it off)");
        return NULL;
    }
    umbra_tf2d_widget *ws = malloc(((size_t)n + 1) * sizeof *ws);
    if (!ws) { umbra_error_set("out of memory for a 2D transfer function"); return NULL; }
    if (n) memcpy(ws, t->w, (size_t)n * sizeof *ws);
    int m = n;
    if (k == n) ws[m++] = *w;
    else if (w) ws[k] = *w;
    else memmove(ws + k, ws + k + 1, (size_t)(--m - k) * sizeof *ws);
    umbra_tf2d *out = umbra_tf2d_new(ws, m);
    free(ws);
    return out;
}

double um_viewer_tf2d_opacity_step(double a, int dir)
{
    const double s = round(a * 20) + (dir > 0 ? 1 : -1);
    return s <= 0 ? 0 : s >= 20 ? 1 : s / 20;
}

int um_viewer_write_tf2d_json(const umbra_tf2d *t, const char *path, int replace)
{
    if (!replace && access(path, F_OK) == 0) {
        errno = EEXIST;
        return umbra_error_set("'%s' exists: a 2D TF is never written over a file", path);
    }
    um_atomic_file af;
    if (um_atomic_open(&af, path)) return -1;
    FILE *f = af.f;
    errno = 0;
    fprintf(f, "{\"tf2d\": [\n");
    for (int k = 0; k < t->n; k++) {
        const umbra_tf2d_widget *w = &t->w[k];
        if (w->type == UMBRA_TF2D_RECT) {
            char g1[32];
            if (isfinite(w->gradient[1])) snprintf(g1, sizeof g1, "%.17g", w->gradient[1]);
            else snprintf(g1, sizeof g1, "\"inf\"");
            fprintf(f, "  {\"type\": \"rect\", \"value\": [%.17g, %.17g], \"gradient\": [%.17g, %s], \"soft\": %.17g,",
                    w->value[0], w->value[1], w->gradient[0], g1, w->soft);
        } else {
            fprintf(f, "  {\"type\": \"triangle\", \"value\": %.17g, \"width\": %.17g, \"gradient_min\": %.17g, "
                       "\"gradient_max\": %.17g,", w->value[0], w->width, w->gradient[0], w->gradient[1]);
        }
        fprintf(f, " \"color\": [%.17g, %.17g, %.17g], \"opacity\": %.17g}%s\n", w->color[0], w->color[1], w->color[2],
                w->opacity, k + 1 < t->n ? "," : "");
    }
    fprintf(f, "]}\n");
    if (ferror(f)) {
        umbra_error_set("cannot write '%s': %s", path, strerror(errno ? errno : EIO));
        um_atomic_abort(&af);
        return -1;
    }
    return um_atomic_commit(&af);
}
