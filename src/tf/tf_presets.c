/* tf_presets.c -- the built-in transfer functions. CT presets are in
 * Hounsfield units; "relative" presets are in fractions of a range taken
 * from the data's histogram, so they suit any dataset: "gray" of the
 * foreground's 1st..99th percentile (the voxels above the background peak,
 * umbra_volume's fg_lo..fg_hi), mr-default of the whole volume's. */
#include "tf/tf.h"
#include "umbra.h"

#include <stdio.h>
#include <string.h>

typedef struct {
    const char *name, *description;
    int relative;                          /* x in [0,1] of: 1 p01..p99, 2 fg_lo..fg_hi */
    int ncolor, nopacity;
    umbra_tf_color_point color[8];
    umbra_tf_opacity_point opacity[8];
} preset;

static const preset presets[] = {
    {"gray", "grey ramp over the 1st-99th percentile of the voxels above the background "
             "(the histogram's peak at the low end: air, zeros); the default, fits any data", 2,
     2, 3, {{0, 0, 0, 0}, {1, 1, 1, 1}},
     {{0.0, 0, .5, 0}, {0.05, 0, .5, 0}, {1.0, 0.8, .5, 0}}},
    {"ct-bone", "CT, Hounsfield units: bone, ivory, soft tissue hidden", 0,
     4, 4, {{150, .55, .25, .15}, {300, .85, .65, .45}, {700, .95, .90, .80}, {2000, 1, 1, .95}},
     {{150, 0, .5, 0}, {250, .15, .5, 0}, {600, .7, .5, 0}, {2000, .95, .5, 0}}},
    {"ct-soft-tissue", "CT, Hounsfield units: muscle and organs (-100..300 HU), bone faint", 0,
     4, 5, {{-200, .55, .25, .15}, {0, .85, .45, .35}, {200, .95, .75, .6}, {1000, 1, 1, .9}},
     {{-200, 0, .5, 0}, {-80, 0, .5, 0}, {40, .25, .5, 0}, {300, .35, .5, 0}, {1500, .6, .5, 0}}},
    {"ct-skin", "CT, Hounsfield units: the skin surface (air/tissue boundary at -300 HU)", 0,
     3, 4, {{-600, .7, .45, .35}, {-200, .95, .75, .6}, {500, 1, .9, .8}},
     {{-600, 0, .5, 0}, {-400, 0, .5, 0}, {-200, .9, .5, 0}, {3000, 1, .5, 0}}},
    {"mr-default", "MRI: warm ramp over the data's 1st-99th percentile, dark background hidden", 1,
     4, 4, {{0, 0.1, 0.05, 0.05}, {0.3, .6, .35, .25}, {0.6, .9, .75, .6}, {1, 1, 1, .95}},
     {{0.0, 0, .5, 0}, {0.15, 0, .5, 0}, {0.5, .3, .5, 0}, {1.0, .7, .5, 0}}},
    {"cloud", "white cloud: density 0..1 mapped to opacity, for the demo and fog-like data", 0,
     2, 3, {{0, 1, 1, 1}, {1, 1, 1, 1}},
     {{0.0, 0, .5, 0}, {0.05, 0, .5, 0}, {1.0, 0.35, .5, 0}}},
};

enum { NPRESETS = sizeof presets / sizeof presets[0] };

const char *umbra_tf_preset_name(int i)
{
    return i >= 0 && i < NPRESETS ? presets[i].name
         : i >= NPRESETS ? um_tf_slicer_preset_name(i - NPRESETS) : NULL;
}

const char *umbra_tf_preset_description(int i)
{
    return i >= 0 && i < NPRESETS ? presets[i].description
         : i >= NPRESETS ? um_tf_slicer_preset_description(i - NPRESETS) : NULL;
}

umbra_tf *umbra_tf_preset(const char *name, const umbra_volume *vol)
{
    for (int i = 0; i < NPRESETS; i++) {
        const preset *p = &presets[i];
        if (strcmp(name, p->name) != 0) continue;
        umbra_tf_color_point c[8];
        umbra_tf_opacity_point o[8];
        memcpy(c, p->color, sizeof c);
        memcpy(o, p->opacity, sizeof o);
        if (p->relative) {
            double lo = 0, hi = 1;
            if (vol && vol->have_stats) {
                const int fg = p->relative == 2;
                const double a = fg ? vol->fg_lo : vol->p01, b = fg ? vol->fg_hi : vol->p99;
                lo = a;
                hi = b > a ? b : vol->max > a ? vol->max : a + 1;
            }
            for (int k = 0; k < p->ncolor; k++) c[k].x = lo + c[k].x * (hi - lo);
            for (int k = 0; k < p->nopacity; k++) o[k].x = lo + o[k].x * (hi - lo);
        }
        umbra_tf *tf = umbra_tf_new(c, p->ncolor, o, p->nopacity);
        if (tf) snprintf(tf->name, sizeof tf->name, "%s", p->name);
        if (tf) tf->hounsfield = strncmp(p->name, "ct-", 3) == 0;
        return tf;
    }
    umbra_tf *tf = um_tf_slicer_preset(name);      /* 3D Slicer's, after umbra's own */
    if (tf) tf->hounsfield = strncmp(tf->name, "ct-", 3) == 0;     /* Slicer's CT-* */
    return tf;
}
