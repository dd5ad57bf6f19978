/* march_simd.h -- the ray caster's vector march, W consecutive samples of a
 * ray: the twin of render_ray.c's cast_ray loop. */
#ifndef UMBRA_RAY_MARCH_SIMD_H
#define UMBRA_RAY_MARCH_SIMD_H

#include "render/ray/ray.h"
#include "render/frame/transmittance.h"
#include "render/simd/light_grid.h"
#include "render/simd/shade.h"
#include "render/simd/labels.h"

/* The points of samples k .. k+W-1 (k < kend), clamped into the box as
 * the scalar loop does; returns those of the first kend - k in empty
 * cells. */
ALWAYS_INLINE int round_points(const um_frame *fr, const um_ray *ray, int64_t k, int64_t kend, vec3 *p)
{
    const um_sampler *s = &fr->smp;
    const VF kf = CVT(IADD(ISPLAT((int32_t)k), IOTA()));
    if (fr->brick.on) {
        /* A brick render's points, as cast_brick_ray computes them: in
         * the whole box, clamped into it; only those in the brick's own
         * region are its samples (moved into the brick's coordinates,
         * exact: brick.c), the others read as empty, so the march stops
         * before them and the scalar loop passes them by. */
        VF q[3];
        VM own = M_ALL();
        for (int a = 0; a < 3; a++) {
            q[a] = clamp_to(ADD(SPLAT(ray->p0[a]), MUL(SPLAT(ray->dp[a]), kf)), fr->brick.hi[a]);
            const VF top = SPLAT(fr->brick.own_hi[a]);
            own = M_AND(own, M_AND(GE(q[a], SPLAT(fr->brick.lo[a])), fr->brick.closed[a] ? LE(q[a], top) : LT(q[a], top)));
        }
        *p = (vec3){SELECT(own, SUB(q[0], SPLAT(fr->brick.off[0])), FZERO()),
                    SELECT(own, SUB(q[1], SPLAT(fr->brick.off[1])), FZERO()),
                    SELECT(own, SUB(q[2], SPLAT(fr->brick.off[2])), FZERO())};
        const int n = kend - k < W ? (int)(kend - k) : W;
        return empty_cells(fr->mc, *p, own) & ((1 << n) - 1);
    }
    *p = (vec3){clamp_to(ADD(SPLAT(ray->p0[0]), MUL(SPLAT(ray->dp[0]), kf)), s->hi[0]),
                clamp_to(ADD(SPLAT(ray->p0[1]), MUL(SPLAT(ray->dp[1]), kf)), s->hi[1]),
                clamp_to(ADD(SPLAT(ray->p0[2]), MUL(SPLAT(ray->dp[2]), kf)), s->hi[2])};
    const int n = kend - k < W ? (int)(kend - k) : W;
    return empty_cells(fr->mc, *p, M_ALL()) & ((1 << n) - 1);
}

ALWAYS_INLINE int64_t march_typed(umbra_type type, const um_frame *fr, um_ray *ray, int64_t k, int64_t kend)
{
    const um_shader *sh = &fr->sh;
    const umbra_shadows method = fr->opt->shadows;
    const VF one = SPLAT(1.f);
    vec3 p;
    int empty = k < kend ? round_points(fr, ray, k, kend, &p) : 0;
    while (k < kend) {
        /* The run of samples before the first one in an empty cell: the
         * caller leaps over empty cells exactly as the scalar loop does. */
        int n = kend - k < W ? (int)(kend - k) : W;
        if (empty) n = __builtin_ctz((unsigned)empty);
        if (n == 0) return k;

        VF value;
        vec3 grad;
        classes c;
        cellv cell;
        int visible =
            sample_classify(type, fr, p, n, sh->needs_gradient ? WANT_GRADIENT : WANT_COLOUR, &value, &grad, &c, &cell);
        if (fr->labels)                   /* the label cells' lanes: the two-media class (labels.h) */
            visible = label_lanes(fr, p, n, sh->needs_gradient ? WANT_GRADIENT : WANT_COLOUR, visible, value, ray->tr,
                                  1.f - fr->ert, &c, &grad);
        if (!visible) {                   /* nothing to shade or composite */
            ray->nsamples += n;
            k += n;
            if (k < kend) empty = round_points(fr, ray, k, kend, &p);
            continue;
        }
        float px[W], py[W], pz[W], alpha[W];
        STOREU(px, p.x); STOREU(py, p.y); STOREU(pz, p.z);
        STOREU(alpha, c.alpha);

        if (method == UMBRA_SHADOWS_RAYMARCH) {
            /* A shadow ray per sample costs far more than all the rest:
             * cast them lane by lane, only until the ray terminates. */
            float cr[W], cg[W], cb[W], gx[W], gy[W], gz[W];
            STOREU(cr, c.r); STOREU(cg, c.g); STOREU(cb, c.b);
            STOREU(gx, grad.x); STOREU(gy, grad.y); STOREU(gz, grad.z);
            for (int j = 0; j < n; j++) {
                ray->nsamples++;
                if (!(visible >> j & 1)) continue;
                float q[3] = {px[j], py[j], pz[j]}, T[3], rgb[3];
                um_shadow_ray(fr, q, T, &ray->nlight);
                um_shade(sh, &ray->vw, (const float[3]){cr[j], cg[j], cb[j]}, (const float[3]){gx[j], gy[j], gz[j]},
                            T, rgb);
                float w = ray->tr * alpha[j];
                ray->C[0] += w * rgb[0]; ray->C[1] += w * rgb[1]; ray->C[2] += w * rgb[2];
                ray->tr *= 1.f - alpha[j];
                if (ray->tr <= 1.f - fr->ert) return -1;
            }
            k += n;
            if (k < kend) empty = round_points(fr, ray, k, kend, &p);
            continue;
        }

        VF T[3] = {one, one, one};
        if (method == UMBRA_SHADOWS_LIGHTVOLUME) {
            if (fr->labels) label_light(type, fr, p, visible, T);   /* its near march reads the labels */
            else grid_light_v(type, fr, p, M_FROM_BITS(visible), T);
        }
        VF out[3];
        shade_v(sh, &ray->vw, &c, &grad, T, out);
        float rgb[3][W];
        for (int ch = 0; ch < 3; ch++) STOREU(rgb[ch], out[ch]);
        /* The next round's points and empty cells before the compositing:
         * their gather then overlaps its chain of products, not follows it. */
        const int64_t knext = k + n;
        vec3 pnext = p;
        const int empty_next = knext < kend ? round_points(fr, ray, knext, kend, &pnext) : 0;
        /* Front-to-back compositing, sample by sample as the scalar loop,
         * in locals: through the ray's fields every sample waited for the
         * last one's stores. */
        const float tr_stop = 1.f - fr->ert;
        float C0 = ray->C[0], C1 = ray->C[1], C2 = ray->C[2], tr = ray->tr, keep[W];
        STOREU(keep, SUB(one, c.alpha));
        int used = n, stop = 0;             /* samples up to and with the one that stops the ray */
        for (unsigned m = (unsigned)visible; m; m &= m - 1) {
            const int j = __builtin_ctz(m);
            float w = tr * alpha[j];
            C0 += w * rgb[0][j];
            C1 += w * rgb[1][j];
            C2 += w * rgb[2][j];
            tr *= keep[j];
            if (tr <= tr_stop) { used = j + 1; stop = 1; break; }
        }
        ray->C[0] = C0; ray->C[1] = C1; ray->C[2] = C2; ray->tr = tr;
        ray->nsamples += used;
        if (method == UMBRA_SHADOWS_LIGHTVOLUME) ray->nlight += __builtin_popcount((unsigned)visible & ((1u << used) - 1));
        if (stop) return -1;
        k = knext;
        p = pnext;
        empty = empty_next;
    }
    return k;
}

static int64_t march(const um_frame *fr, um_ray *ray, int64_t k, int64_t kend)
{
    BY_TYPE(fr->vol->type, RETURN_IT, march_typed, fr, ray, k, kend)
}

#endif
