/* slice_labels_simd.h -- the label map in the slicer's vector kernels: the
 * twin of medium.h's two-media sample for slice_simd.h's batches, eye rows
 * and light rows (slice_rows.c's batch_classify, eye_row and light_row
 * take it through um_medium_class and um_medium_sigma).
 *
 * The lanes of a slicer row or batch are samples of different rays on one
 * slice, so unlike the ray caster's march (simd/labels.h's label_lanes)
 * there is no compositing chain across them: every sampled lane is
 * classified. Lanes in cells of the TF alone keep the vector TF class;
 * the others take label_lane (the TF's part from the lanes, the labels'
 * added lane by lane as medium.h adds them), where the touch bits say a
 * corner is visible; the light rows add the labels' extinction by
 * label_sigma_lanes. So images and counts are the scalar slicer's. */
#ifndef UMBRA_SLICE_LABELS_SIMD_H
#define UMBRA_SLICE_LABELS_SIMD_H

#include "render/simd/labels.h"

/* After sample_classify (value, *c, *grad: its outputs; visible: its
 * visible lanes among work): the lanes of `work` (the sampled ones) get
 * um_medium_class's class, *sigma the sum of the media's extinctions (the
 * scalar code's c.sigma, in every lane of work), and with WANT_GRADIENT
 * the label cells' visible lanes um_medium_gradient's gradient. Returns
 * the visible lanes of work (sigma > 0). */
ALWAYS_INLINE int slice_label_lanes(const um_frame *fr, vec3 p, int work, int visible, VF value, int want,
                                    classes *c, vec3 *grad, VF *sigma)
{
    const lut_pos lp = lut_pos_of(&fr->lut, value);
    *sigma = classify_sigma(&fr->lut, &lp);
    if (!work) return 0;
    VI media;
    int no_tf;
    const int touch = label_cells_lanes(fr, p, work, &media, &no_tf);
    /* Where the labels add nothing (no touch): the TF's class where the
     * cell has the TF, none where it lacks it. */
    no_tf &= ~touch;
    if (no_tf) {
        const VM keep = M_FROM_BITS(ALL_LANES & ~no_tf);
        *sigma = ZERO_UNLESS(keep, *sigma);
        c->alpha = ZERO_UNLESS(keep, c->alpha);
        visible &= ~no_tf;
    }
    if (!touch) return visible;
    classes tf;
    classify_colour(&fr->lut, &lp, &tf);
    label_spill s;
    label_spill_in(&s, p, c->alpha, &tf, *sigma, media);
    for (unsigned m = (unsigned)touch; m; m &= m - 1) visible = label_spill_lane(fr, &s, __builtin_ctz(m), visible);
    *sigma = LOADU(s.sig);
    label_spill_out(fr, &s, want, touch & visible, c, grad);
    return visible;
}

/* The light rows' extinction (um_medium_sigma's sum) at the sampled lanes
 * `work`, after sample_classify (value: its values): into *sigma; returns
 * the lanes of work where it is positive (those light_sample adds). */
ALWAYS_INLINE int slice_label_sigma(const um_frame *fr, vec3 p, int work, VF value, VF *sigma)
{
    const lut_pos lp = lut_pos_of(&fr->lut, value);
    *sigma = label_sigma_lanes(fr, p, work, classify_sigma(&fr->lut, &lp));
    return M_BITS(GT(*sigma, FZERO())) & work;
}

#endif
