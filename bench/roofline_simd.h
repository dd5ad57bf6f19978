/* roofline_simd.h -- the roofline ray at the width SIMD_WIDTH (see
 * roofline.h), in the renderers' vector vocabulary. */
#include "roofline.h"
#include "render/simd/sample.h"

/* The sum of the values (and gradients, with grad) of the ns samples
 * base + st (k + 1/2) dt of a ray, W at a time, as the marcher takes them
 * but without classification or compositing. */
ALWAYS_INLINE float roof_ray_typed(umbra_type type, const um_sampler *s, const float base[3], const float st[3],
                                   float dt, int64_t ns, int grad)
{
    VF acc = FZERO();
    for (int64_t k = 0; k < ns; k += W) {
        const int n = ns - k < W ? (int)(ns - k) : W;
        VF m = MUL(ADD(CVT(IADD(ISPLAT((int32_t)k), IOTA())), SPLAT(0.5f)), SPLAT(dt));
        vec3 p = {clamp_to(ADD(SPLAT(base[0]), MUL(SPLAT(st[0]), m)), s->hi[0]),
                  clamp_to(ADD(SPLAT(base[1]), MUL(SPLAT(st[1]), m)), s->hi[1]),
                  clamp_to(ADD(SPLAT(base[2]), MUL(SPLAT(st[2]), m)), s->hi[2])};
        const VM in = interior(s, p);
        cellv q;
        VF v = value_typed(type, s, p, in, grad, &q, 0);
        if (grad) {
            vec3 g = gradient_typed(type, s, &q);
            v = ADD(v, ADD(ADD(g.x, g.y), g.z));
        }
        const int border = ~M_BITS(in) & ((1 << n) - 1);
        if (border || n < W) {
            float vv[W], px[W], py[W], pz[W];
            STOREU(vv, v);
            STOREU(px, p.x); STOREU(py, p.y); STOREU(pz, p.z);
            for (int j = 0; j < W; j++) {
                if (j >= n) { vv[j] = 0.f; continue; }
                if (!(border >> j & 1)) continue;
                vv[j] = s->sample(s, px[j], py[j], pz[j]);
                if (grad) {
                    float g[3];
                    um_sampler_gradient(s, px[j], py[j], pz[j], g);
                    vv[j] += g[0] + g[1] + g[2];
                }
            }
            v = LOADU(vv);
        }
        acc = ADD(acc, v);
    }
    float a[W], sum = 0.f;
    STOREU(a, acc);
    for (int j = 0; j < W; j++) sum += a[j];
    return sum;
}

static float roof_ray(const um_sampler *s, umbra_type type, const float base[3], const float st[3], float dt,
                      int64_t ns, int grad)
{
    BY_TYPE(type, RETURN_IT, roof_ray_typed, s, base, st, dt, ns, grad)
}