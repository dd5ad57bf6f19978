/* tf_paraview.c -- transfer functions from ParaView colour-map JSON
 * (DESIGN 7): RGBPoints and Points with midpoint and sharpness. */
#include "tf.h"
#include "umbra.h"

#include <cjson/cJSON.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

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
