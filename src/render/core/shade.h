/* shade.h -- the shading models (shade.c). */
#ifndef UMBRA_RENDER_SHADE_H
#define UMBRA_RENDER_SHADE_H

#include "umbra.h"

typedef struct {
    umbra_shading mode;
    float ka, kd, ks, shininess;
    int int_shininess;      /* the shininess if a whole number (else 0) */
    int two_sided;
    float light[3];         /* light colour * intensity */
    float l[3];             /* towards the light */
    float gscale;           /* hybrid weight per unit gradient magnitude */
    float gmin;             /* |grad| below this: no normal, isotropic */
    float hg_g;             /* phase: Henyey-Greenstein g */
    int needs_gradient;
} um_shader;

void um_shader_init(um_shader *sh, const umbra_render_options *opt,
                       const umbra_volume *vol, const double l[3]);

/* What shading needs of the view direction, computed once per ray (once
 * per frame for orthographic cameras). */
typedef struct {
    float v[3];             /* towards the viewer (unit) */
    float h[3];             /* Blinn's half vector normalize(l + v) */
    float phase;            /* phase function value for this v */
} um_view;

void um_view_init(const um_shader *sh, const float v[3], um_view *vw);
/* Shaded colour of a sample: c the TF colour, grad its gradient (only read
 * when sh->needs_gradient), T the light transmittance per channel. */
void um_shade(const um_shader *sh, const um_view *vw, const float c[3],
                 const float grad[3], const float T[3], float out[3]);

#endif
