/* tf2d.c -- 2D transfer functions over (value, gradient magnitude):
 * the widgets, their opacity at a point, and their JSON files. */
#include "tf.h"
#include "umbra.h"
#include "base/files.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int check_widget(const umbra_tf2d_widget *w, const char *what, int k)
{
    const char *kind = w->type == UMBRA_TF2D_RECT ? "rect" : "triangle";
    if (w->type != UMBRA_TF2D_RECT && w->type != UMBRA_TF2D_TRIANGLE)
        return umbra_error_set("%s: widget %d has an unknown type", what, k + 1);
    if (!(w->opacity >= 0 && w->opacity <= 1))
        return umbra_error_set("%s: widget %d (%s): the opacity %g is outside [0,1]", what, k + 1, kind, w->opacity);
    for (int c = 0; c < 3; c++)
        if (!(w->color[c] >= 0 && w->color[c] <= 1))
            return umbra_error_set("%s: widget %d (%s): the colour %g is outside [0,1]", what, k + 1, kind, w->color[c]);
    if (!isfinite(w->value[0]) || (w->type == UMBRA_TF2D_RECT && !isfinite(w->value[1])))
        return umbra_error_set("%s: widget %d (%s): the value is not a finite number", what, k + 1, kind);
    if (!(w->gradient[0] >= 0 && isfinite(w->gradient[0])) || !(w->gradient[1] >= w->gradient[0]))
        return umbra_error_set("%s: widget %d (%s): the gradient range [%g, %g] is not 0 <= g0 <= g1", what, k + 1,
                               kind, w->gradient[0], w->gradient[1]);
    if (w->type == UMBRA_TF2D_RECT) {
        if (!(w->value[0] <= w->value[1]))
            return umbra_error_set("%s: widget %d (rect): the value range [%g, %g] is inverted", what, k + 1,
                                   w->value[0], w->value[1]);
        if (!(w->soft >= 0 && w->soft <= 0.5))
            return umbra_error_set("%s: widget %d (rect): soft %g is outside [0, 0.5]", what, k + 1, w->soft);
    } else {
        if (!(w->width > 0 && isfinite(w->width)))
            return umbra_error_set("%s: widget %d (triangle): the width %g is not a positive number", what, k + 1,
                                   w->width);
        if (!(w->gradient[1] > 0 && isfinite(w->gradient[1])))
            return umbra_error_set("%s: widget %d (triangle): gradient_max %g is not a positive number", what, k + 1,
                                   w->gradient[1]);
    }
    return 0;
}

static umbra_tf2d *tf2d_new(const umbra_tf2d_widget *w, int n, const char *what)
{
    if (n < 1 || n > 4096) {
        umbra_error_set("%s: a 2D transfer function takes 1 to 4096 widgets, not %d", what, n);
        return NULL;
    }
    for (int k = 0; k < n; k++)
        if (check_widget(&w[k], what, k)) return NULL;
    umbra_tf2d *t = calloc(1, sizeof *t);
    if (!t || !(t->w = malloc((size_t)n * sizeof *t->w))) {
        free(t);
        umbra_error_set("out of memory for a 2D transfer function");
        return NULL;
    }
    memcpy(t->w, w, (size_t)n * sizeof *w);
    t->n = n;
    return t;
}

umbra_tf2d *umbra_tf2d_new(const umbra_tf2d_widget *w, int n)
{
    return tf2d_new(w, n, "the 2D transfer function");
}

void umbra_tf2d_free(umbra_tf2d *t)
{
    if (!t) return;
    free(t->w);
    free(t);
}

/* The linear fall-off of a soft edge: 1 at distance ramp inside, 0 on it. */
static double fall(double inside, double ramp)
{
    if (inside < 0) return 0;
    return ramp > 0 && inside < ramp ? inside / ramp : 1;
}

/* One widget's opacity at (v, g). */
double um_tf2d_widget_opacity(const umbra_tf2d_widget *w, double v, double g)
{
    if (!(g >= w->gradient[0] && g <= w->gradient[1])) return 0;
    if (w->type == UMBRA_TF2D_RECT) {
        if (!(v >= w->value[0] && v <= w->value[1])) return 0;
        const double fv = fall(fmin(v - w->value[0], w->value[1] - v), w->soft * (w->value[1] - w->value[0]));
        const double gw = isfinite(w->gradient[1]) ? w->gradient[1] - w->gradient[0] : w->gradient[0];
        const double gi = isfinite(w->gradient[1]) ? fmin(g - w->gradient[0], w->gradient[1] - g) : g - w->gradient[0];
        return w->opacity * fv * fall(gi, w->soft * gw);
    }
    const double half = 0.5 * w->width * g / w->gradient[1], d = fabs(v - w->value[0]);
    if (!(half > 0)) return d == 0 ? w->opacity : 0;
    return d <= half ? w->opacity * (1 - d / half) : 0;
}

void umbra_tf2d_eval(const umbra_tf2d *t, double v, double g, double rgb[3], double *opacity)
{
    double keep = 1, wsum = 0, c[3] = {0, 0, 0};
    for (int k = 0; k < t->n; k++) {
        const double a = um_tf2d_widget_opacity(&t->w[k], v, g);
        if (!(a > 0)) continue;
        const double e = -log1p(-fmin(a, 1.0 - 1e-6));        /* its extinction, in opacity units */
        keep *= 1 - a;
        wsum += e;
        for (int i = 0; i < 3; i++) c[i] += e * t->w[k].color[i];
    }
    for (int i = 0; i < 3; i++) rgb[i] = wsum > 0 ? c[i] / wsum : 0;
    *opacity = 1 - keep;
}

/* Numbers of a JSON array into out[0..n); "inf" is INFINITY where allowed. */
static int numbers(const cJSON *arr, int n, double *out, int allow_inf, const char *what, int k, const char *key)
{
    if (!cJSON_IsArray(arr) || cJSON_GetArraySize(arr) != n)
        return umbra_error_set("%s: widget %d: \"%s\" must be an array of %d numbers", what, k + 1, key, n);
    for (int i = 0; i < n; i++) {
        const cJSON *e = cJSON_GetArrayItem(arr, i);
        if (allow_inf && cJSON_IsString(e) && !strcmp(e->valuestring, "inf")) { out[i] = INFINITY; continue; }
        if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble))
            return umbra_error_set("%s: widget %d: \"%s\" entry %d is not a finite number%s", what, k + 1, key, i + 1,
                                   allow_inf ? " (or \"inf\")" : "");
        out[i] = e->valuedouble;
    }
    return 0;
}

static int number(const cJSON *obj, const char *key, double *out, int required, const char *what, int k)
{
    const cJSON *e = cJSON_GetObjectItemCaseSensitive(obj, key);
    if (!e) return required ? umbra_error_set("%s: widget %d has no \"%s\"", what, k + 1, key) : 0;
    if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble))
        return umbra_error_set("%s: widget %d: \"%s\" is not a finite number", what, k + 1, key);
    *out = e->valuedouble;
    return 0;
}

static int parse_widget(const cJSON *o, umbra_tf2d_widget *w, const char *what, int k)
{
    memset(w, 0, sizeof *w);
    if (!cJSON_IsObject(o)) return umbra_error_set("%s: widget %d is not an object", what, k + 1);
    const cJSON *type = cJSON_GetObjectItemCaseSensitive(o, "type");
    if (!cJSON_IsString(type)) return umbra_error_set("%s: widget %d has no \"type\" (\"rect\" or \"triangle\")", what, k + 1);
    if (!strcmp(type->valuestring, "rect")) w->type = UMBRA_TF2D_RECT;
    else if (!strcmp(type->valuestring, "triangle")) w->type = UMBRA_TF2D_TRIANGLE;
    else return umbra_error_set("%s: widget %d: unknown type \"%s\" (\"rect\" or \"triangle\")", what, k + 1,
                                type->valuestring);
    const cJSON *col = cJSON_GetObjectItemCaseSensitive(o, "color");
    if (!col) return umbra_error_set("%s: widget %d has no \"color\"", what, k + 1);
    if (numbers(col, 3, w->color, 0, what, k, "color")) return -1;
    if (number(o, "opacity", &w->opacity, 1, what, k)) return -1;
    if (w->type == UMBRA_TF2D_RECT) {
        const cJSON *val = cJSON_GetObjectItemCaseSensitive(o, "value");
        if (!val) return umbra_error_set("%s: widget %d has no \"value\"", what, k + 1);
        if (numbers(val, 2, w->value, 0, what, k, "value")) return -1;
        const cJSON *gr = cJSON_GetObjectItemCaseSensitive(o, "gradient");
        w->gradient[1] = INFINITY;
        if (gr && numbers(gr, 2, w->gradient, 1, what, k, "gradient")) return -1;
        if (w->gradient[0] == INFINITY) return umbra_error_set("%s: widget %d: the gradient range starts at \"inf\"", what, k + 1);
        if (number(o, "soft", &w->soft, 0, what, k)) return -1;
    } else {
        if (number(o, "value", &w->value[0], 1, what, k) || number(o, "width", &w->width, 1, what, k) ||
            number(o, "gradient_max", &w->gradient[1], 1, what, k) ||
            number(o, "gradient_min", &w->gradient[0], 0, what, k))
            return -1;
        w->value[1] = w->value[0];
    }
    return 0;
}

umbra_tf2d *umbra_tf2d_parse(const char *json, size_t len, const char *what)
{
    cJSON *root = cJSON_ParseWithLength(json, len);
    if (!root) {
        umbra_error_set("%s is not valid JSON (near byte %ld)", what,
                        cJSON_GetErrorPtr() ? (long)(cJSON_GetErrorPtr() - json) : 0L);
        return NULL;
    }
    umbra_tf2d *t = NULL;
    umbra_tf2d_widget *w = NULL;
    const cJSON *list = cJSON_IsObject(root) ? cJSON_GetObjectItemCaseSensitive(root, "tf2d") : NULL;
    if (!cJSON_IsArray(list)) {
        umbra_error_set("%s has no \"tf2d\" list of widgets", what);
        goto done;
    }
    const int n = cJSON_GetArraySize(list);
    if (n < 1) { umbra_error_set("%s: the \"tf2d\" list is empty", what); goto done; }
    if (n > 4096) { umbra_error_set("%s: %d widgets, more than 4096", what, n); goto done; }
    if (!(w = malloc((size_t)n * sizeof *w))) { umbra_error_set("out of memory reading %s", what); goto done; }
    int k = 0;
    const cJSON *e;
    cJSON_ArrayForEach(e, list) {
        if (parse_widget(e, &w[k], what, k)) goto done;
        k++;
    }
    t = tf2d_new(w, n, what);
done:
    free(w);
    cJSON_Delete(root);
    return t;
}

umbra_tf2d *umbra_tf2d_load(const char *path)
{
    char *data;
    size_t len;
    if (um_read_file(path, 16u << 20, &data, &len)) return NULL;
    umbra_tf2d *t = umbra_tf2d_parse(data, len, path);
    free(data);
    return t;
}
