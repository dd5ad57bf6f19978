/* tf.c -- transfer functions: piecewise colour and opacity over data
 * values, ParaView colour-map JSON (DESIGN 7), evaluation. */
#include "internal.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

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
    free(tf);
}

static double clamp01(double v) { return v < 0 ? 0 : v > 1 ? 1 : v; }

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

/* ---- ParaView colour-map JSON ---- */

static int read_numbers(const cJSON *arr, const char *what, const char *key, int group,
                        double **out, int *count)
{
    if (!cJSON_IsArray(arr))
        return umbra_error_set("%s: \"%s\" is not an array of numbers", what, key);
    int n = cJSON_GetArraySize(arr);
    if (n == 0 || n % group != 0)
        return umbra_error_set("%s: \"%s\" has %d numbers; it needs a multiple of %d", what, key, n, group);
    double *v = malloc((size_t)n * sizeof *v);
    if (!v) return umbra_error_set("out of memory reading %s", what);
    int i = 0;
    const cJSON *e;
    cJSON_ArrayForEach(e, arr) {
        if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble)) {
            free(v);
            return umbra_error_set("%s: \"%s\" entry %d is not a finite number", what, key, i + 1);
        }
        v[i++] = e->valuedouble;
    }
    *out = v;
    *count = n / group;
    return 0;
}

umbra_tf *umbra_tf_parse(const char *json, size_t len, const char *what)
{
    umbra_tf *tf = NULL;
    double *rgbv = NULL, *opv = NULL;
    umbra_tf_color_point *cp = NULL;
    umbra_tf_opacity_point *op = NULL;
    int nc = 0, no = 0;
    cJSON *root = cJSON_ParseWithLength(json, len);
    if (!root) {
        umbra_error_set("%s is not valid JSON (near byte %ld)", what,
                        cJSON_GetErrorPtr() ? (long)(cJSON_GetErrorPtr() - json) : 0L);
        return NULL;
    }
    /* ParaView exports a list of colour maps; a single object is accepted too. */
    const cJSON *map = cJSON_IsArray(root) ? cJSON_GetArrayItem(root, 0) : root;
    if (!cJSON_IsObject(map)) {
        umbra_error_set("%s holds no colour-map object", what);
        goto done;
    }
    const cJSON *rgb = cJSON_GetObjectItemCaseSensitive(map, "RGBPoints");
    const cJSON *pts = cJSON_GetObjectItemCaseSensitive(map, "Points");
    if (!rgb) { umbra_error_set("%s has no \"RGBPoints\"", what); goto done; }
    if (read_numbers(rgb, what, "RGBPoints", 4, &rgbv, &nc)) goto done;
    if (pts) {
        if (read_numbers(pts, what, "Points", 4, &opv, &no)) goto done;
    }
    cp = malloc((size_t)nc * sizeof *cp);
    op = malloc((size_t)(no ? no : 2) * sizeof *op);
    if (!cp || !op) { umbra_error_set("out of memory reading %s", what); goto done; }
    for (int i = 0; i < nc; i++)
        cp[i] = (umbra_tf_color_point){rgbv[4 * i], rgbv[4 * i + 1], rgbv[4 * i + 2], rgbv[4 * i + 3]};
    for (int i = 0; i < no; i++)
        op[i] = (umbra_tf_opacity_point){opv[4 * i], opv[4 * i + 1], opv[4 * i + 2], opv[4 * i + 3]};
    if (!no) {
        /* A colour map without opacity: a linear ramp over its range, as
         * ParaView starts one. */
        op[0] = (umbra_tf_opacity_point){cp[0].x, 0, 0.5, 0};
        op[1] = (umbra_tf_opacity_point){cp[nc - 1].x, 1, 0.5, 0};
        no = 2;
    }
    tf = umbra_tf_new(cp, nc, op, no);
    if (tf) {
        const cJSON *name = cJSON_GetObjectItemCaseSensitive(map, "Name");
        snprintf(tf->name, sizeof tf->name, "%s", cJSON_IsString(name) ? name->valuestring : "file");
    }
done:
    free(rgbv); free(opv); free(cp); free(op);
    cJSON_Delete(root);
    return tf;
}

umbra_tf *umbra_tf_load(const char *path)
{
    if (umbra_tf_is_slicer_path(path)) return umbra_tf_load_slicer(path);
    char *data;
    size_t len;
    if (umbra_read_file(path, 64u << 20, &data, &len)) return NULL;
    umbra_tf *tf = umbra_tf_parse(data, len, path);
    free(data);
    return tf;
}

umbra_tf *umbra_tf_from_arg(const char *arg, const umbra_volume *vol)
{
    umbra_tf *tf = umbra_tf_preset(arg, vol);
    if (tf) return tf;
    /* file.xml#Name picks one of a Slicer presets file's properties. */
    if (access(arg, F_OK) != 0 && !(strchr(arg, '#') && umbra_tf_is_slicer_path(arg))) {
        umbra_error_set("'%s' is neither a transfer-function preset (see 'umbra presets') nor a file", arg);
        return NULL;
    }
    return umbra_tf_load(arg);
}
