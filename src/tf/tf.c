/* tf.c -- transfer functions: piecewise colour and opacity over data
 * values, and their evaluation (DESIGN 7). */
#include "tf.h"
#include "umbra.h"

#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static int cmp_color(const void *a, const void *b)
{
    double x = ((const umbra_tf_color_point *)a)->x, y = ((const umbra_tf_color_point *)b)->x;
    return (x > y) - (x < y);
}

static int cmp_opacity(const void *a, const void *b)
{
    double x = ((const umbra_tf_opacity_point *)a)->x, y = ((const umbra_tf_opacity_point *)b)->x;
    return (x > y) - (x < y);
}

umbra_tf *umbra_tf_new(const umbra_tf_color_point *color, int ncolor,
                       const umbra_tf_opacity_point *opacity, int nopacity)
{
    if (ncolor < 1 || nopacity < 1) {
        umbra_error_set("a transfer function needs at least one colour point and one opacity point");
        return NULL;
    }
    umbra_tf *tf = calloc(1, sizeof *tf);
    if (!tf) goto oom;
    tf->color = malloc((size_t)ncolor * sizeof *color);
    tf->opacity = malloc((size_t)nopacity * sizeof *opacity);
    if (!tf->color || !tf->opacity) goto oom;
    memcpy(tf->color, color, (size_t)ncolor * sizeof *color);
    memcpy(tf->opacity, opacity, (size_t)nopacity * sizeof *opacity);
    tf->ncolor = ncolor;
    tf->nopacity = nopacity;
    /* Stable order matters for equal x (a step): qsort is not stable, so
     * points with equal x keep their order only if we break ties by index.
     * Inputs are nearly always sorted already; sort only when they are not. */
    for (int i = 1; i < ncolor; i++)
        if (tf->color[i].x < tf->color[i - 1].x) { qsort(tf->color, ncolor, sizeof *color, cmp_color); break; }
    for (int i = 1; i < nopacity; i++)
        if (tf->opacity[i].x < tf->opacity[i - 1].x) { qsort(tf->opacity, nopacity, sizeof *opacity, cmp_opacity); break; }
    return tf;
oom:
    umbra_tf_free(tf);
    umbra_error_set("out of memory creating a transfer function");
    return NULL;
}

void umbra_tf_free(umbra_tf *tf)
{
    if (!tf) return;
    free(tf->color);
    free(tf->opacity);
    free(tf->gradient);
    free(tf);
}

static double clamp01(double v) { return v < 0 ? 0 : v > 1 ? 1 : v; }

int umbra_tf_set_gradient_opacity(umbra_tf *tf, const umbra_tf_gradient_point *points, int n)
{
    if (!tf || n < 0 || (n > 0 && !points)) return umbra_error_set("gradient opacity: bad arguments");
    umbra_tf_gradient_point *g = NULL;
    for (int i = 0; i < n; i++)
        if (!isfinite(points[i].g) || !isfinite(points[i].a))
            return umbra_error_set("gradient opacity: point %d is not finite", i + 1);
    if (n > 0) {
        if (!(g = malloc((size_t)n * sizeof *g))) return umbra_error_set("out of memory for a gradient opacity");
        memcpy(g, points, (size_t)n * sizeof *g);
        /* insertion sort: stable, so equal g (a step) keep their order */
        for (int i = 1; i < n; i++)
            for (int j = i; j > 0 && g[j].g < g[j - 1].g; j--) {
                umbra_tf_gradient_point t = g[j]; g[j] = g[j - 1]; g[j - 1] = t;
            }
        for (int i = 0; i < n; i++) g[i].a = clamp01(g[i].a);
    }
    free(tf->gradient);
    tf->gradient = g;
    tf->ngradient = n;
    return 0;
}

double umbra_tf_gradient_eval(const umbra_tf *tf, double g)
{
    const int n = tf->ngradient;
    const umbra_tf_gradient_point *p = tf->gradient;
    if (n < 1) return 1.0;
    if (!(g > p[0].g)) return p[0].a;
    if (g >= p[n - 1].g) return p[n - 1].a;
    int i = 0;
    while (i < n - 2 && g >= p[i + 1].g) i++;
    const double w = p[i + 1].g - p[i].g;
    return w > 0 ? p[i].a + (p[i + 1].a - p[i].a) * (g - p[i].g) / w : p[i + 1].a;
}

/* Between two opacity points, as vtkPiecewiseFunction does: the midpoint
 * moves where the value is half-way, the sharpness bends linear (0) towards
 * a step (1) through a Hermite curve. */
static double opacity_between(const umbra_tf_opacity_point *p, const umbra_tf_opacity_point *q, double x)
{
    double s = (x - p->x) / (q->x - p->x);
    double m = p->midpoint, sh = p->sharpness;
    if (m < 1e-5) m = 1e-5;
    if (m > 1 - 1e-5) m = 1 - 1e-5;
    s = s < m ? 0.5 * s / m : 0.5 + 0.5 * (s - m) / (1 - m);
    double v1 = p->a, v2 = q->a;
    if (sh > 0.99) return s < 0.5 ? v1 : v2;
    if (sh < 0.01) return (1 - s) * v1 + s * v2;
    if (s < 0.5) s = 0.5 * pow(s * 2, 1 + 10 * sh);
    else if (s > 0.5) s = 1 - 0.5 * pow((1 - s) * 2, 1 + 10 * sh);
    double ss = s * s, sss = ss * s;
    double h1 = 2 * sss - 3 * ss + 1, h2 = -2 * sss + 3 * ss, h3 = sss - 2 * ss + s, h4 = sss - ss;
    double t = (1 - sh) * (v2 - v1);
    double v = h1 * v1 + h2 * v2 + h3 * t + h4 * t;
    double lo = fmin(v1, v2), hi = fmax(v1, v2);
    return v < lo ? lo : v > hi ? hi : v;
}

void umbra_tf_eval(const umbra_tf *tf, double s, double rgb[3], double *opacity)
{
    const umbra_tf_color_point *c = tf->color;
    int n = tf->ncolor, i = 0;
    if (s <= c[0].x || n == 1) {
        rgb[0] = c[0].r; rgb[1] = c[0].g; rgb[2] = c[0].b;
    } else if (s >= c[n - 1].x) {
        rgb[0] = c[n - 1].r; rgb[1] = c[n - 1].g; rgb[2] = c[n - 1].b;
    } else {
        while (i + 2 < n && c[i + 1].x <= s) i++;
        double w = c[i + 1].x > c[i].x ? (s - c[i].x) / (c[i + 1].x - c[i].x) : 1.0;
        rgb[0] = c[i].r + w * (c[i + 1].r - c[i].r);
        rgb[1] = c[i].g + w * (c[i + 1].g - c[i].g);
        rgb[2] = c[i].b + w * (c[i + 1].b - c[i].b);
    }
    for (int k = 0; k < 3; k++) rgb[k] = clamp01(rgb[k]);

    const umbra_tf_opacity_point *o = tf->opacity;
    n = tf->nopacity;
    i = 0;
    if (s <= o[0].x || n == 1) *opacity = o[0].a;
    else if (s >= o[n - 1].x) *opacity = o[n - 1].a;
    else {
        while (i + 2 < n && o[i + 1].x <= s) i++;
        *opacity = o[i + 1].x > o[i].x ? opacity_between(&o[i], &o[i + 1], s) : o[i + 1].a;
    }
    *opacity = clamp01(*opacity);
}

int umbra_tf_check(const umbra_tf *tf, const umbra_volume *vol, char *msg, size_t size)
{
    if (size) msg[0] = 0;
    if (!tf || !vol || !vol->have_stats || !size) return 0;
    size_t len = 0;
    const char *name = tf->name[0] ? tf->name : "the transfer function";
    if (tf->hounsfield) {
        const char *why = vol->max < -1024 || vol->min > 3071 ? "it does not meet -1024..3071 HU"
                        : vol->min >= 0 && vol->max < 2000 ? "no value is below 0 (CT air is near -1000 HU) "
                                                             "and none reaches 2000"
                        : NULL;
        if (why)
            len += (size_t)snprintf(msg, size, "'%s' is in Hounsfield units, but the data (%s, range %.6g..%.6g) "
                                    "cannot be: %s; try the default TF (gray)",
                                    name, umbra_type_name(vol->type), vol->min, vol->max, why);
    }
    int inside = 0;
    for (int k = 0; k < tf->nopacity; k++)
        inside += tf->opacity[k].x >= vol->min && tf->opacity[k].x <= vol->max;
    if (tf->nopacity && !inside && len < size)
        len += (size_t)snprintf(msg + len, size - len,
                                "%sno opacity point of '%s' (%.6g..%.6g) lies in the data's range %.6g..%.6g: "
                                "over the data its opacity is one ramp or constant",
                                len ? "; " : "", name, tf->opacity[0].x, tf->opacity[tf->nopacity - 1].x,
                                vol->min, vol->max);
    return msg[0] != 0;
}
