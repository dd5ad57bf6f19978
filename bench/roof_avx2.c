/* roof_avx2.c -- the roofline's AVX2 ray (compiled with -mavx2, no FMA):
 * the samples of one ray eight at a time, positions, clamping, trilinear
 * value and (with grad) gradient exactly as the renderer's AVX2 marcher
 * computes them, without classification or compositing: what the machine
 * can sample when nothing else is done. */
#include "roof_avx2.h"

#if defined(__AVX2__)
#include "avx2.h"

float roof_ray_avx2(const umbra_sampler *s, umbra_type type, const float base[3], const float st[3], float dt,
                    int64_t ns, int grad)
{
    const sampler8 *fn = sampler_for(type);
    const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    __m256 acc = _mm256_setzero_ps();
    for (int64_t k = 0; k < ns; k += LANES) {
        const int n = ns - k < LANES ? (int)(ns - k) : LANES;
        __m256 kf = _mm256_cvtepi32_ps(_mm256_add_epi32(_mm256_set1_epi32((int32_t)k), lane));
        __m256 m = MUL(ADD(kf, SPLAT(0.5f)), SPLAT(dt));
        vec3 p = {clamp_to(ADD(SPLAT(base[0]), MUL(SPLAT(st[0]), m)), s->hi[0]),
                  clamp_to(ADD(SPLAT(base[1]), MUL(SPLAT(st[1]), m)), s->hi[1]),
                  clamp_to(ADD(SPLAT(base[2]), MUL(SPLAT(st[2]), m)), s->hi[2])};
        const __m256 in = interior(s, p);
        cell8 q;
        __m256 v = fn->value(s, p, in, grad, &q);
        if (grad) {
            vec3 g = fn->gradient(s, &q);
            v = ADD(v, ADD(ADD(g.x, g.y), g.z));
        }
        const int border = ~_mm256_movemask_ps(in) & ((1 << n) - 1);
        if (border || n < LANES) {
            float vv[LANES], px[LANES], py[LANES], pz[LANES];
            _mm256_storeu_ps(vv, v);
            _mm256_storeu_ps(px, p.x); _mm256_storeu_ps(py, p.y); _mm256_storeu_ps(pz, p.z);
            for (int j = 0; j < LANES; j++) {
                if (j >= n) { vv[j] = 0.f; continue; }
                if (!(border >> j & 1)) continue;
                vv[j] = s->sample(s, px[j], py[j], pz[j]);
                if (grad) {
                    float g[3];
                    umbra_sampler_gradient(s, px[j], py[j], pz[j], g);
                    vv[j] += g[0] + g[1] + g[2];
                }
            }
            v = _mm256_loadu_ps(vv);
        }
        acc = ADD(acc, v);
    }
    float a[LANES], sum = 0.f;
    _mm256_storeu_ps(a, acc);
    for (int j = 0; j < LANES; j++) sum += a[j];
    return sum;
}

#else

float roof_ray_avx2(const umbra_sampler *s, umbra_type type, const float base[3], const float st[3], float dt,
                    int64_t ns, int grad)
{
    (void)s; (void)type; (void)base; (void)st; (void)dt; (void)ns; (void)grad;
    return 0.f;
}

#endif
