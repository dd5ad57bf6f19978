/* tf_slicer_presets.c -- 3D Slicer's volume-rendering presets, kept as
 * Slicer's own strings and parsed by tf_slicer.c when asked for.
 *
 * Source of the strings: the <VolumeProperty> elements of
 *   Slicer/Slicer  Modules/Loadable/VolumeRendering/Resources/presets.xml
 *   (commit 1a889b0d8dc3b034ac11631a237a54ada115ef7e; identical values at
 *   69b1cebac91245b258ddf8fa6cedb06ff4aad8dc),
 * except CT-Air, which that version lacks; it is taken from the same file of
 * the Slicer fork yulaomao/cjyx (commit 8fa7144093f20a2222e8c5020b55aaff2a1c4379),
 * whose other presets match Slicer's.
 * Slicer's shading (ambient/diffuse/specular/specularPower, shade on or off)
 * and interpolation are not used by umbra; they are noted in the
 * descriptions. All gradient opacities here are 1 everywhere. */
#include "tf/tf.h"
#include "umbra.h"

#include <stdio.h>
#include <string.h>

typedef struct {
    const char *name;          /* umbra's name */
    const char *alias;         /* another accepted name, or NULL */
    const char *slicer;        /* Slicer's name, accepted too */
    const char *description;
    const char *scalar_opacity, *gradient_opacity, *color_transfer;
} slicer_preset;

static const slicer_preset presets[] = {
    {"ct-aaa", NULL, "CT-AAA",
     "3D Slicer CT-AAA (HU): contrast-filled aorta and bone (Slicer shades it)",
     "12 -3024 0 143.556 0 166.222 0.686275 214.389 0.696078 419.736 0.833333 3071 0.803922",
     "4 0 1 255 1",
     "24 -3024 0 0 0 143.556 0.615686 0.356863 0.184314 166.222 0.882353 0.603922 0.290196 "
     "214.389 1 1 1 419.736 1 0.937033 0.954531 3071 0.827451 0.658824 1"},
    {"ct-bones", NULL, "CT-Bones",
     "3D Slicer CT-Bones (HU): bone, translucent, coloured by density (Slicer shades it)",
     "8 -1000 0 152.19 0 278.93 0.190476 952 0.2",
     "4 0 1 985.12 1",
     "20 -1000 0.3 0.3 1 -488 0.3 1 0.3 463.28 1 0 0 659.15 1 0.912535 0.0374849 953 1 0.3 0.3"},
    {"ct-cardiac", NULL, "CT-Cardiac",
     "3D Slicer CT-Cardiac (HU): contrast-enhanced heart (Slicer shades it)",
     "12 -3024 0 -77.6875 0 94.9518 0.285714 179.052 0.553571 260.439 0.848214 3071 0.875",
     "4 0 1 255 1",
     "24 -3024 0 0 0 -77.6875 0.54902 0.25098 0.14902 94.9518 0.882353 0.603922 0.290196 "
     "179.052 1 0.937033 0.954531 260.439 0.615686 0 0 3071 0.827451 0.658824 1"},
    {"ct-chest-contrast-enhanced", "ct-chest-contrast", "CT-Chest-Contrast-Enhanced",
     "3D Slicer CT-Chest-Contrast-Enhanced (HU; alias ct-chest-contrast): vessels and bone (shaded)",
     "10 -3024 0 67.0106 0 251.105 0.446429 439.291 0.625 3071 0.616071",
     "4 0 1 255 1",
     "20 -3024 0 0 0 67.0106 0.54902 0.25098 0.14902 251.105 0.882353 0.603922 0.290196 "
     "439.291 1 0.937033 0.954531 3071 0.827451 0.658824 1"},
    {"ct-coronary-arteries", NULL, "CT-Coronary-Arteries",
     "3D Slicer CT-Coronary-Arteries (HU): contrast vessels, grey to white (unshaded in Slicer)",
     "12 -2048 0 136.47 0 159.215 0.258929 318.43 0.571429 478.693 0.776786 3661 1",
     "4 0 1 255 1",
     "24 -2048 0 0 0 136.47 0 0 0 159.215 0.159804 0.159804 0.159804 318.43 0.764706 0.764706 0.764706 "
     "478.693 1 1 1 3661 1 1 1"},
    {"ct-lung", NULL, "CT-Lung",
     "3D Slicer CT-Lung (HU): lung parenchyma, -600..-400 HU (Slicer shades it)",
     "12 -1000 0 -600 0 -599 0.15 -400 0.15 -399 0 2952 0",
     "6 0 1 985.12 1 988 1",
     "24 -1000 0.3 0.3 1 -600 0 0 1 -530 0.134704 0.781726 0.0724558 -460 0.929244 1 0.109473 "
     "-400 0.888889 0.254949 0.0240258 2952 1 0.3 0.3"},
    {"ct-muscle", NULL, "CT-Muscle",
     "3D Slicer CT-Muscle (HU): muscle and soft tissue, bone (Slicer shades it)",
     "10 -3024 0 -155.407 0 217.641 0.676471 419.736 0.833333 3071 0.803922",
     "4 0 1 255 1",
     "20 -3024 0 0 0 -155.407 0.54902 0.25098 0.14902 217.641 0.882353 0.603922 0.290196 "
     "419.736 1 0.937033 0.954531 3071 0.827451 0.658824 1"},
    {"ct-air", NULL, "CT-Air",
     "3D Slicer CT-Air (HU): air spaces (airways, sinuses) opaque, tissue hidden (shaded)",
     "8 -3024 0.705882 -900.0 0.715686 -500.0 0 3071 0",
     "4 0 1 255 1",
     "16 -3024 1 1 1 -900.0 0.2 1.0 1.0 -500.0 0.3 0.3 1.0 3071 0 0 0 "},
    {"ct-fat", NULL, "CT-Fat",
     "3D Slicer CT-Fat (HU): fat only, -100..-60 HU (unshaded in Slicer)",
     "14 -1000 0 -100 0 -99 0.15 -60 0.15 -59 0 101.2 0 952 0",
     "6 0 1 985.12 1 988 1",
     "36 -1000 0.3 0.3 1 -497.5 0.3 1 0.3 -99 0 0 1 -76.946 0 1 0 -65.481 0.835431 0.888889 0.0165387 "
     "83.89 1 0 0 463.28 1 0 0 659.15 1 0.912535 0.0374849 2952 1 0.300267 0.299886"},
    {"ct-liver-vasculature", NULL, "CT-Liver-Vasculature",
     "3D Slicer CT-Liver-Vasculature (HU): contrast vessels, brown to white (unshaded in Slicer)",
     "14 -2048 0 149.113 0 157.884 0.482143 339.96 0.660714 388.526 0.830357 1197.95 0.839286 3661 0.848214",
     "4 0 1 255 1",
     "28 -2048 0 0 0 149.113 0 0 0 157.884 0.501961 0.25098 0 339.96 0.695386 0.59603 0.36886 "
     "388.526 0.854902 0.85098 0.827451 1197.95 1 1 1 3661 1 1 1"},
    {"mr-angio", NULL, "MR-Angio",
     "3D Slicer MR-Angio (raw MR values ~150-200): bright vessels (Slicer shades it)",
     "12 -2048 0 151.354 0 158.279 0.4375 190.112 0.580357 200.873 0.732143 3661 0.741071",
     "4 0 1 255 1",
     "24 -2048 0 0 0 151.354 0 0 0 158.279 0.74902 0.376471 0 190.112 1 0.866667 0.733333 "
     "200.873 0.937255 0.937255 0.937255 3661 1 1 1"},
    {"mr-t2-brain", NULL, "MR-T2-Brain",
     "3D Slicer MR-T2-Brain (raw MR values 0..641): T2 brain, yellow to blue (Slicer shades it)",
     "10 0 0 36.05 0 218.302 0.171429 412.406 1 641 1",
     "4 0 1 160.25 1",
     "16 0 0 0 0 98.7223 0.956863 0.839216 0.192157 412.406 0 0.592157 0.807843 641 1 1 1"},
    {"slicer-mr-default", NULL, "MR-Default",
     "3D Slicer MR-Default (raw MR values 0..1024, not data-relative like mr-default; shaded)",
     "12 0 0 20 0 40 0.15 120 0.3 220 0.375 1024 0.5",
     "4 0 1 255 1",
     "24 0 0 0 0 20 0.168627 0 0 40 0.403922 0.145098 0.0784314 120 0.780392 0.607843 0.380392 "
     "220 0.847059 0.835294 0.788235 1024 1 1 1"},
    {"mr-mip", NULL, "MR-MIP",
     "3D Slicer MR-MIP (raw MR values): white ramp 98..417, made for maximum-intensity projection",
     "8 0 0 98.3725 0 416.637 1 2800 1",
     "4 0 1 255 1",
     "16 0 1 1 1 98.3725 1 1 1 416.637 1 1 1 2800 1 1 1"},
};

enum { NSLICER = sizeof presets / sizeof presets[0] };

const char *um_tf_slicer_preset_name(int i)
{
    return i >= 0 && i < NSLICER ? presets[i].name : NULL;
}

const char *um_tf_slicer_preset_description(int i)
{
    return i >= 0 && i < NSLICER ? presets[i].description : NULL;
}

umbra_tf *um_tf_slicer_preset(const char *name)
{
    for (int i = 0; i < NSLICER; i++) {
        const slicer_preset *p = &presets[i];
        if (strcmp(name, p->name) && strcmp(name, p->slicer) && (!p->alias || strcmp(name, p->alias)))
            continue;
        char what[96];
        snprintf(what, sizeof what, "preset %s (3D Slicer %s)", p->name, p->slicer);
        umbra_tf *tf = um_tf_slicer_strings(p->scalar_opacity, p->gradient_opacity, p->color_transfer, what);
        if (tf) snprintf(tf->name, sizeof tf->name, "%s", p->name);
        return tf;
    }
    return NULL;
}
