/* tf2d_panel.c -- the viewer's 2D-TF panel's arithmetic (tf2d_panel.h). */
#include "tf2d_panel.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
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

int um_viewer_write_tf2d_json(const umbra_tf2d *t, const char *path)
{
    int fd = open(path, O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd < 0) return -1;
    FILE *f = fdopen(fd, "w");
    if (!f) { close(fd); return -1; }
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
    const int bad = ferror(f);
    if (fclose(f) || bad) { if (!errno) errno = EIO; return -1; }
    return 0;
}
