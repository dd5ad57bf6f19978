/* medium.h -- what a sample holds: the intensity volume's class (its TF
 * and gradient opacity) and the label map's, two media in one point.
 * Every renderer's samples (view rays, shadow rays, the light grid's
 * sweep and lookup, the slicer's eye and light rows) classify through
 * these functions. */
#ifndef UMBRA_RENDER_MEDIUM_H
#define UMBRA_RENDER_MEDIUM_H

#include "render/frame/frame.h"
#include "render/core/classify.h"
#include "render/core/label_field.h"
#include "render/core/tf2d_table.h"
#include "render/core/sampler.h"
#include "render/skip/macrocell.h"

/* Which media may be visible at index point p (inside the box): the
 * macrocell's UM_MEDIUM_ bits. In a cell the TF leaves empty its class is
 * exactly 0 (macrocell.c), in one without a visible label the labels'
 * extinction is: so only the others are sampled, and the sums are the
 * same. */
static inline int um_medium_at(const um_frame *fr, const float p[3])
{
    return fr->labels->media[um_macrocell_coord(fr->mc, p[0], 0) +
                             fr->mc->n[0] * (um_macrocell_coord(fr->mc, p[1], 1) +
                                             fr->mc->n[1] * um_macrocell_coord(fr->mc, p[2], 2))];
}

/* The class of the sample at index point p (inside the box) for a
 * segment of the nominal length lut.d: c->sigma is the TF's extinction
 * (times the gradient-opacity multiplier) plus the labels', c->rgb their
 * extinction-weighted mean colour (sigma_tf c_tf + sigma_lab c_lab) /
 * sigma, c->alpha the opacity of the segment. Without labels (or where
 * they have no extinction) it is exactly the TF's class. *labels_lead is
 * 1 where the labels' extinction is at least the TF's (their gradient
 * then shades the sample, um_medium_gradient). Returns the intensity
 * value sampled (0 with labels_only). */
static inline float um_medium_class(const um_frame *fr, const float p[3], um_class *c, int *labels_lead)
{
    const um_sampler *s = &fr->smp;
    const um_label_field *L = fr->labels;
    float value = 0.f;
    *labels_lead = 0;
    const int media = L ? um_medium_at(fr, p) : UM_MEDIUM_TF;
    if (!(media & UM_MEDIUM_TF)) {
        c->rgb[0] = c->rgb[1] = c->rgb[2] = 0.f;
        c->sigma = c->alpha = 0.f;
    } else {
        value = s->sample(s, p[0], p[1], p[2]);
        if (fr->lut.tf2d) um_tf2d_class(fr->lut.tf2d, s, p, value, fr->lut.d, c);   /* 2D TF: (value, |grad|) */
        else um_lut_lookup(&fr->lut, value, c);
        if (fr->lut.ngrad > 0 && c->sigma > 0.f) {      /* gradient opacity: sigma' = sigma m */
            c->sigma *= um_lut_gradop_at(&fr->lut, s, p);
            c->alpha = um_alpha_for(c->sigma, fr->lut.d);
        }
    }
    if (!(media & UM_MEDIUM_LABELS)) return value;
    float q[4];
    um_label_sample(L, p, q);
    if (!(q[0] > 0.f)) return value;
    const float st = c->sigma > 0.f ? c->sigma : 0.f, sum = st + q[0];
    for (int k = 0; k < 3; k++) c->rgb[k] = (st * c->rgb[k] + q[1 + k]) / sum;
    c->sigma = sum;
    c->alpha = um_alpha_for(sum, fr->lut.d);
    *labels_lead = q[0] >= st;
    return value;
}

/* The extinction alone, for the light passes: the same sum. *value: the
 * intensity value (for the chromatic factors, which labels refuse). */
static inline float um_medium_sigma(const um_frame *fr, const float p[3], float *value)
{
    const um_sampler *s = &fr->smp;
    const um_label_field *L = fr->labels;
    float sigma = 0.f;
    *value = 0.f;
    const int media = L ? um_medium_at(fr, p) : UM_MEDIUM_TF;
    if (media & UM_MEDIUM_TF) {
        *value = s->sample(s, p[0], p[1], p[2]);
        sigma = fr->lut.tf2d ? um_tf2d_sigma(fr->lut.tf2d, s, p, *value) : um_lut_sigma(&fr->lut, *value);
        if (fr->lut.ngrad > 0 && sigma > 0.f) sigma *= um_lut_gradop_at(&fr->lut, s, p);
    }
    if (media & UM_MEDIUM_LABELS) sigma += um_label_sigma(L, p);
    return sigma;
}

/* Whether the sample at p has extinction before gradient opacity (the
 * slicer's test of where a ray meets a face that shows). */
static inline int um_medium_shows(const um_frame *fr, const float p[3])
{
    const um_sampler *s = &fr->smp;
    const um_label_field *L = fr->labels;
    const int media = L ? um_medium_at(fr, p) : UM_MEDIUM_TF;
    if ((media & UM_MEDIUM_TF) && um_lut_sigma(&fr->lut, s->sample(s, p[0], p[1], p[2])) > 0.f) return 1;
    return (media & UM_MEDIUM_LABELS) && um_label_sigma(L, p) > 0.f;
}

/* The shading gradient of a sample: the labels' (um_label_gradient)
 * where they lead, else the intensity volume's. */
static inline void um_medium_gradient(const um_frame *fr, const float p[3], int labels_lead, float g[3])
{
    if (labels_lead) um_label_gradient(fr->labels, p, g);
    else um_sampler_gradient(&fr->smp, p[0], p[1], p[2], g);
}

#endif
