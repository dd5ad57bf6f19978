/* fuzz_tf.c -- transfer functions: every input goes to the ParaView JSON
 * parser and to the 3D Slicer parser (a .vp text or a presets.xml; then
 * also the XML reader asked for a property by name), and every TF that
 * parses is evaluated over and between its points. */
#include "fuzz_common.h"
#include "tf/tf.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static void check(umbra_tf *tf)
{
    if (!tf) {
        if (!umbra_error()[0]) abort();
        return;
    }
    if (tf->ncolor < 1 || tf->nopacity < 1) abort();
    double lo = fmin(tf->color[0].x, tf->opacity[0].x);
    double hi = fmax(tf->color[tf->ncolor - 1].x, tf->opacity[tf->nopacity - 1].x);
    for (int i = 0; i <= 16; i++) {
        double rgb[3], a;
        double s = lo + (hi - lo) * (i / 16.0);
        if (!isfinite(s)) s = i;
        umbra_tf_eval(tf, s, rgb, &a);
        if (!(a >= 0 && a <= 1)) abort();
        for (int k = 0; k < 3; k++)
            if (!(rgb[k] >= 0 && rgb[k] <= 1)) abort();
    }
    for (int i = 0; i < tf->nopacity && i < 64; i++) {
        double rgb[3], a;
        umbra_tf_eval(tf, tf->opacity[i].x, rgb, &a);
        umbra_tf_eval(tf, nextafter(tf->opacity[i].x, INFINITY), rgb, &a);
    }
    umbra_tf_free(tf);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    umbra_error_set("%s", "");
    check(umbra_tf_parse((const char *)data, size, "fuzz.json"));
    umbra_error_set("%s", "");
    check(umbra_tf_parse_slicer((const char *)data, size, "fuzz.vp"));
    if (fuzz_contains(data, size, "<")) {
        umbra_error_set("%s", "");
        check(um_tf_parse_slicer_xml((const char *)data, size, "fuzz.xml", "CT-AAA"));
        /* The file path way, with a property name after '#'. */
        const char *path = fuzz_write("in.xml", data, size);
        if (path) {
            char named[1100];
            snprintf(named, sizeof named, "%s#CT-Bone", path);
            umbra_error_set("%s", "");
            check(umbra_tf_load(named));
        }
    }
    return 0;
}
