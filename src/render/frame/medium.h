/* medium.h -- what a sample holds: the intensity volume's class (its TF
 * and gradient opacity), the label map's and the extra channels', up to
 * five media in one point.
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
 * extinction is, and likewise for a channel's TF in its own cells: so
 * only the others are sampled, and the sums are the same. */
static inline int um_medium_at(const um_frame *fr, const float p[3])
{
    return fr->media[um_macrocell_coord(fr->mc, p[0], 0) +
                     fr->mc->n[0] * (um_macrocell_coord(fr->mc, p[1], 1) +
                                     fr->mc->n[1] * um_macrocell_coord(fr->mc, p[2], 2))];
}

/* The class of extra channel ch at p: its TF's, with its gradient opacity. */
static inline void um_channel_class(const um_channel *ch, const float p[3], um_class *c)
{
    const float v = ch->smp.sample(&ch->smp, p[0], p[1], p[2]);
    um_lut_lookup(&ch->lut, v, c);
    if (ch->lut.ngrad > 0 && c->sigma > 0.f) c->sigma *= um_lut_gradop_at(&ch->lut, &ch->smp, p);
}

static inline float um_channel_sigma(const um_channel *ch, const float p[3])
{
    float sigma = um_lut_sigma(&ch->lut, ch->smp.sample(&ch->smp, p[0], p[1], p[2]));
    if (ch->lut.ngrad > 0 && sigma > 0.f) sigma *= um_lut_gradop_at(&ch->lut, &ch->smp, p);
    return sigma;
}

/* The colour of the data at p (options color): each component
 * interpolated, scaled to [0,1], decoded from sRGB for uint8 data. */
static inline void um_color_at(const um_color *col, const float p[3], float rgb[3])
{
    for (int k = 0; k < 3; k++) {
        const um_sampler *s = &col->smp[k];
        float v = s->sample(s, p[0], p[1], p[2]) * col->scale;
        v = v > 0.f ? (v < 1.f ? v : 1.f) : 0.f;
        if (col->srgb) {
            const float u = v * (float)UM_COLOR_TABLE;
            int i = (int)u;
            if (i > UM_COLOR_TABLE - 1) i = UM_COLOR_TABLE - 1;
            const float f = u - (float)i;
            v = col->decode[i] + f * (col->decode[i + 1] - col->decode[i]);
        }
        rgb[k] = v;
    }
}

/* Which medium shades a sample (um_medium_class's *lead): the TF's, the
 * labels', or extra channel k's (UM_LEAD_CHANNEL + k - 1). */
enum { UM_LEAD_TF = 0, UM_LEAD_LABELS = 1, UM_LEAD_CHANNEL = 2 };

/* The class of the sample at index point p (inside the box) for a
 * segment of the nominal length lut.d: c->sigma is the TF's extinction
 * (times the gradient-opacity multiplier) plus the labels' and the extra
 * channels', c->rgb their extinction-weighted mean colour (sum sigma_i
 * c_i) / sigma, c->alpha the opacity of the segment. Where only the TF
 * has extinction it is exactly the TF's class. *lead names the medium
 * with the largest extinction (its gradient then shades the sample,
 * um_medium_gradient; the labels lead at a tie with the TF). Returns the
 * intensity value sampled (0 with labels_only). */
static inline float um_medium_class(const um_frame *fr, const float p[3], um_class *c, int *lead)
{
    const um_sampler *s = &fr->smp;
    const um_label_field *L = fr->labels;
    float value = 0.f;
    *lead = UM_LEAD_TF;
    const int media = fr->media ? um_medium_at(fr, p) : UM_MEDIUM_TF;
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
        if (fr->color && c->sigma > 0.f) um_color_at(fr->color, p, c->rgb);
    }
    if (media == UM_MEDIUM_TF) return value;
    /* The other media: their extinctions add, their colours mix by
     * extinction. */
    const float st = c->sigma > 0.f ? c->sigma : 0.f;
    float sum = st, w[3] = {st * c->rgb[0], st * c->rgb[1], st * c->rgb[2]}, top = st;
    int added = 0;
    if (media & UM_MEDIUM_LABELS) {
        float q[4];
        um_label_sample(L, p, q);
        if (q[0] > 0.f) {
            sum += q[0];
            for (int k = 0; k < 3; k++) w[k] += q[1 + k];
            if (q[0] >= top) { top = q[0]; *lead = UM_LEAD_LABELS; }
            added = 1;
        }
    }
    for (int k = 0; k < fr->nchan; k++) {
        if (!(media & (UM_MEDIUM_CHANNEL << k))) continue;
        um_class q;
        um_channel_class(&fr->chan[k], p, &q);
        if (!(q.sigma > 0.f)) continue;
        sum += q.sigma;
        for (int j = 0; j < 3; j++) w[j] += q.sigma * q.rgb[j];
        if (q.sigma > top) { top = q.sigma; *lead = UM_LEAD_CHANNEL + k; }
        added = 1;
    }
    if (!added) return value;
    for (int k = 0; k < 3; k++) c->rgb[k] = w[k] / sum;
    c->sigma = sum;
    c->alpha = um_alpha_for(sum, fr->lut.d);
    return value;
}

/* The extinction alone, for the light passes: the same sum. *value: the
 * intensity value (for the chromatic factors, which labels and channels
 * refuse). */
static inline float um_medium_sigma(const um_frame *fr, const float p[3], float *value)
{
    const um_sampler *s = &fr->smp;
    float sigma = 0.f;
    *value = 0.f;
    const int media = fr->media ? um_medium_at(fr, p) : UM_MEDIUM_TF;
    if (media & UM_MEDIUM_TF) {
        *value = s->sample(s, p[0], p[1], p[2]);
        sigma = fr->lut.tf2d ? um_tf2d_sigma(fr->lut.tf2d, s, p, *value) : um_lut_sigma(&fr->lut, *value);
        if (fr->lut.ngrad > 0 && sigma > 0.f) sigma *= um_lut_gradop_at(&fr->lut, s, p);
    }
    if (media == UM_MEDIUM_TF) return sigma;
    if (media & UM_MEDIUM_LABELS) sigma += um_label_sigma(fr->labels, p);
    for (int k = 0; k < fr->nchan; k++)
        if (media & (UM_MEDIUM_CHANNEL << k)) sigma += um_channel_sigma(&fr->chan[k], p);
    return sigma;
}

/* Whether the sample at p has extinction before gradient opacity (the
 * slicer's test of where a ray meets a face that shows). */
static inline int um_medium_shows(const um_frame *fr, const float p[3])
{
    const um_sampler *s = &fr->smp;
    const int media = fr->media ? um_medium_at(fr, p) : UM_MEDIUM_TF;
    if ((media & UM_MEDIUM_TF) && um_lut_sigma(&fr->lut, s->sample(s, p[0], p[1], p[2])) > 0.f) return 1;
    if ((media & UM_MEDIUM_LABELS) && um_label_sigma(fr->labels, p) > 0.f) return 1;
    for (int k = 0; k < fr->nchan; k++) {
        const um_channel *ch = &fr->chan[k];
        if ((media & (UM_MEDIUM_CHANNEL << k)) && um_lut_sigma(&ch->lut, ch->smp.sample(&ch->smp, p[0], p[1], p[2])) > 0.f)
            return 1;
    }
    return 0;
}

/* The shading gradient of a sample: the leading medium's (the labels'
 * um_label_gradient, a channel's volume's, else the intensity volume's). */
static inline void um_medium_gradient(const um_frame *fr, const float p[3], int lead, float g[3])
{
    if (lead == UM_LEAD_LABELS) um_label_gradient(fr->labels, p, g);
    else if (lead >= UM_LEAD_CHANNEL) um_sampler_gradient(&fr->chan[lead - UM_LEAD_CHANNEL].smp, p[0], p[1], p[2], g);
    else um_sampler_gradient(&fr->smp, p[0], p[1], p[2], g);
}

#endif
