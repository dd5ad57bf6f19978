/* iso.c -- isosurfaces (--mode iso): each pixel composites, front to
 * back, the first crossing of each iso value along its ray (iso_hit.c),
 * each surface with the TF's colour at its value and its own opacity,
 * shaded with the trilinear field's gradient turned towards the viewer
 * and lit through the surfaces between it and the light, each crossing
 * dimming it by 1 - its opacity: by shadow ray (raymarch) or light grid
 * (lightvolume; frame/iso_cross.c). Scalar code only. */
#include "base/pool.h"
#include "render/core/camera.h"
#include "render/core/sampler.h"
#include "render/core/shade.h"
#include "render/frame/frame.h"
#include "render/frame/iso_cross.h"
#include "render/ray/iso.h"
#include "render/ray/tiles.h"
#include "umbra.h"

#include <math.h>

typedef struct {
    um_frame *fr;
    um_iso_field field;
    float rgb[UM_ISO_MAX][3];     /* the TF's colour at each value */
} iso_job;

static void iso_ray(void *ctx, int px, int py, float out[4], int worker)
{
    iso_job *job = ctx;
    um_frame *fr = job->fr;
    const umbra_volume *vol = fr->vol;
    const um_sampler *s = &fr->smp;
    double org[3], dir[3], t0, t1;
    out[0] = out[1] = out[2] = out[3] = 0.f;
    um_camera_ray(&fr->cam, px + 0.5, py + 0.5, org, dir);
    if (!um_box_clip(vol, org, dir, 0.0, &t0, &t1)) return;
    fr->count[worker].rays++;
    double base[3], step[3];
    for (int a = 0; a < 3; a++) {
        base[a] = (org[a] - vol->origin[a]) / vol->spacing[a];
        step[a] = dir[a] / vol->spacing[a];
    }
    if (fr->nplanes) {              /* the kept region's interval, as the ray caster */
        int enter;
        if (!um_clip_ray((const double (*)[4])fr->planes, fr->nplanes, base, step, &t0, &t1, &enter)) return;
    }
    um_iso_hit hits[UM_ISO_MAX];
    int64_t nsamples = 0, nlight = 0;
    const int nh = um_iso_hits(&job->field, base, step, t0, t1, fr->dt, 1, 1.0 - fr->ert, hits, &nsamples);
    um_view vw;
    const float v[3] = {(float)-dir[0], (float)-dir[1], (float)-dir[2]};
    if (nh) um_view_init(&fr->sh, v, &vw);
    float C[3] = {0, 0, 0}, tr = 1.f;
    for (int i = 0; i < nh; i++) {
        const int k = hits[i].which;
        double q[3];
        float p[3], grad[3] = {0, 0, 0}, rgb[3];
        for (int a = 0; a < 3; a++) {
            q[a] = base[a] + step[a] * hits[i].t;
            q[a] = q[a] < 0 ? 0 : q[a] > s->hi[a] ? s->hi[a] : q[a];
            p[a] = (float)q[a];
        }
        if (fr->sh.needs_gradient) {
            /* The normal (-grad) faces the viewer: a surface is seen from
             * whichever side the ray meets it. */
            um_sampler_gradient(s, p[0], p[1], p[2], grad);
            if (grad[0] * dir[0] + grad[1] * dir[1] + grad[2] * dir[2] < 0)
                for (int a = 0; a < 3; a++) grad[a] = -grad[a];
        }
        float T = 1.f;
        if (fr->opt->shadows == UMBRA_SHADOWS_RAYMARCH) T = um_iso_shadow_ray(fr, &job->field, q, &nlight);
        else if (fr->opt->shadows == UMBRA_SHADOWS_LIGHTVOLUME) T = um_iso_light_volume_at(fr, &job->field, q, &nlight);
        const float T3[3] = {T, T, T};
        um_shade(&fr->sh, &vw, job->rgb[k], grad, T3, rgb);
        const float w = tr * (float)job->field.opacity[k];
        for (int c = 0; c < 3; c++) C[c] += w * rgb[c];
        tr *= 1.f - (float)job->field.opacity[k];
    }
    fr->count[worker].samples += nsamples;
    fr->count[worker].light_samples += nlight;
    out[0] = C[0]; out[1] = C[1]; out[2] = C[2]; out[3] = 1.f - tr;
}

int um_render_iso(um_frame *fr, umbra_image *img, int no_skip)
{
    iso_job job = {.fr = fr};
    um_iso_field_init(&job.field, fr, no_skip);
    for (int k = 0; k < job.field.n; k++) {
        double rgb[3], a;
        umbra_tf_eval(fr->tf, job.field.v[k], rgb, &a);
        for (int c = 0; c < 3; c++) job.rgb[k][c] = (float)rgb[c];
    }
    return um_render_tiles(fr, img, "isosurfaces", iso_ray, &job);
}
