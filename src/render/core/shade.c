/* shade.c -- the shading models of DESIGN 3, shared by every renderer. */
#include "render/core/shade.h"
#include "base/vec3.h"
#include "umbra.h"

#include <stdio.h>
#include <math.h>

void um_shader_init(um_shader *sh, const umbra_render_options *opt,
                       const umbra_volume *vol, const double l[3])
{
    double min_spacing = fmin(vol->spacing[0], fmin(vol->spacing[1], vol->spacing[2]));
    double range = vol->have_stats ? vol->max - vol->min : 1.0;
    sh->mode = opt->shading;
    sh->ka = (float)opt->ambient;
    sh->kd = (float)opt->diffuse;
    sh->ks = (float)opt->specular;
    sh->shininess = (float)opt->shininess;
    sh->int_shininess = opt->shininess == floor(opt->shininess) && opt->shininess >= 1 && opt->shininess <= 1024
                      ? (int)opt->shininess : 0;
    sh->two_sided = opt->two_sided;
    for (int c = 0; c < 3; c++) {
        sh->light[c] = (float)(opt->light_color[c] * opt->light_intensity);
        sh->l[c] = (float)l[c];
    }
    /* Gradient magnitudes are in data units per world unit; "a tenth of
     * the data range per voxel" is a strong edge. */
    double strong = range > 0 ? 0.1 * range / min_spacing : 1.0;
    sh->gscale = (float)(opt->gradient_scale > 0 ? opt->gradient_scale : 1.0 / strong);
    sh->gmin = (float)(1e-4 * strong);
    sh->hg_g = (float)opt->phase_g;
    sh->needs_gradient = opt->shading == UMBRA_SHADING_PHONG || opt->shading == UMBRA_SHADING_HYBRID;
}

void um_view_init(const um_shader *sh, const float v[3], um_view *vw)
{
    float h[3] = {sh->l[0] + v[0], sh->l[1] + v[1], sh->l[2] + v[2]};
    float hn = sqrtf(h[0] * h[0] + h[1] * h[1] + h[2] * h[2]);
    for (int k = 0; k < 3; k++) {
        vw->v[k] = v[k];
        vw->h[k] = hn > 0.f ? h[k] / hn : 0.f;
    }
    /* cos(theta) between the light's travel (-l) and the way to the viewer (v). */
    float ct = -(sh->l[0] * v[0] + sh->l[1] * v[1] + sh->l[2] * v[2]);
    float g = sh->hg_g;
    if (g == 0.f) {
        vw->phase = (float)(1.0 / (4.0 * UM_PI));
    } else {
        float den = 1.f + g * g - 2.f * g * ct;
        vw->phase = (float)((1.0 - g * g) / (4.0 * UM_PI * den * sqrtf(den)));
    }
}

/* x^n for a whole n by repeated squaring: the usual shininess values are
 * whole numbers, and this is exact to rounding and far cheaper than powf. */
static float ipow(float x, int n)
{
    float r = 1.f;
    while (n) {
        if (n & 1) r *= x;
        x *= x;
        n >>= 1;
    }
    return r;
}

/* Blinn-Phong; returns 0 (and leaves out alone) where there is no normal. */
static int phong(const um_shader *sh, const um_view *vw, const float c[3], const float grad[3],
                 const float T[3], float mag, float out[3])
{
    if (mag < sh->gmin) return 0;
    float inv = -1.f / mag;                          /* n = -grad / |grad| */
    float n[3] = {grad[0] * inv, grad[1] * inv, grad[2] * inv};
    float nl = n[0] * sh->l[0] + n[1] * sh->l[1] + n[2] * sh->l[2];
    float nh = n[0] * vw->h[0] + n[1] * vw->h[1] + n[2] * vw->h[2];
    if (sh->two_sided && nl < 0.f) { nl = -nl; nh = -nh; }
    float diff = nl > 0.f ? nl : 0.f;
    float spec = nh > 0.f && sh->ks > 0.f ? (sh->int_shininess ? ipow(nh, sh->int_shininess) : powf(nh, sh->shininess)) : 0.f;
    for (int k = 0; k < 3; k++)
        out[k] = c[k] * (sh->ka + sh->kd * sh->light[k] * T[k] * diff)
               + sh->ks * sh->light[k] * T[k] * spec;
    return 1;
}

void um_shade(const um_shader *sh, const um_view *vw, const float c[3],
                 const float grad[3], const float T[3], float out[3])
{
    float iso[3];
    if (sh->mode == UMBRA_SHADING_PHASE) {
        for (int k = 0; k < 3; k++) out[k] = c[k] * vw->phase * sh->light[k] * T[k];
        return;
    }
    for (int k = 0; k < 3; k++) iso[k] = c[k] * (sh->ka + sh->kd * sh->light[k] * T[k]);
    if (sh->mode == UMBRA_SHADING_ISOTROPIC) {
        for (int k = 0; k < 3; k++) out[k] = iso[k];
        return;
    }
    float mag = sqrtf(grad[0] * grad[0] + grad[1] * grad[1] + grad[2] * grad[2]);
    float ph[3];
    if (!phong(sh, vw, c, grad, T, mag, ph)) {
        for (int k = 0; k < 3; k++) out[k] = iso[k];
        return;
    }
    if (sh->mode == UMBRA_SHADING_PHONG) {
        for (int k = 0; k < 3; k++) out[k] = ph[k];
        return;
    }
    float w = mag * sh->gscale;                       /* hybrid */
    if (w > 1.f) w = 1.f;
    for (int k = 0; k < 3; k++) out[k] = w * ph[k] + (1.f - w) * iso[k];
}
