/* strip.c -- the arithmetic of the viewer's transfer-function strip
 * (strip.h). */
#include "strip.h"

#include <math.h>
#include <string.h>

void um_viewer_strip_range(double dmin, double dmax, const umbra_tf *tf, double *lo, double *hi)
{
    double l = dmin, h = dmax;
    for (int i = 0; tf && i < tf->nopacity; i++) {
        double x = tf->opacity[i].x;
        if (!isfinite(x)) continue;
        if (x < l) l = x;
        if (x > h) h = x;
    }
    if (!(h > l)) { l -= 0.5; h += 0.5; }
    *lo = l;
    *hi = h;
}

int um_viewer_strip_insert(const umbra_tf_opacity_point *in, int n, double s, double a, double eps,
                           umbra_tf_opacity_point *out, int *at)
{
    memcpy(out, in, (size_t)n * sizeof *in);
    for (int i = 0; i < n; i++)
        if (fabs(in[i].x - s) <= eps) {
            out[i].a = a;
            *at = i;
            return n;
        }
    int k = 0;
    while (k < n && in[k].x < s) k++;
    memmove(out + k + 1, out + k, (size_t)(n - k) * sizeof *out);
    double mid = 0.5, sharp = 0;
    if (k > 0 && k < n) { mid = in[k - 1].midpoint; sharp = in[k - 1].sharpness; }
    out[k] = (umbra_tf_opacity_point){s, a, mid, sharp};
    *at = k;
    return n + 1;
}
