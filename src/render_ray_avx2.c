/* render_ray_avx2.c -- the ray caster's marching loop, eight consecutive
 * samples of a ray at a time, and the slicer's batches of eight samples
 * of one slice, with AVX2 (chosen at run time: only this file, the light
 * sweep's and the bench's roofline are compiled with -mavx2). It does the scalar code's arithmetic
 * operation for operation -- the same products and sums in the same
 * order, and no FMA, so that each is rounded as the scalar code rounds
 * it -- and so gives bit-identical images (test_render compares them).
 *
 * Where the gain comes from: the sample, the gradient, the
 * classification and the shading are done for eight samples at once. The
 * 8 voxels of a sample and the 32 of its gradient lie on twelve rows
 * along x, and a 32-bit gather reads four bytes of each: the voxels
 * x-1 .. x+2 of an 8-bit volume at once, two of a 16-bit one (avx2.h).
 * Volumes of 8-bit, 16-bit and float voxels are read so; other types
 * (32-bit integers, doubles) take the scalar path. */
#include "render.h"
#include "light_volume.h"
#include "macrocell.h"

#if defined(__AVX2__)
#include "avx2.h"

#include <math.h>

static int cpu_has_avx2(void)
{
    return __builtin_cpu_supports("avx2");
}

const char *umbra_simd_name(void) { return cpu_has_avx2() ? "avx2" : "scalar"; }

int umbra_avx2_usable(const umbra_frame *fr)
{
    const umbra_volume *vol = fr->vol;
    /* Voxel offsets and sample numbers must fit the gathers' int32. */
    return !fr->opt->no_simd && cpu_has_avx2() && sampler_for(vol->type) &&
           umbra_volume_count(vol) < ((int64_t)1 << 31) - 1;
}

/* umbra_lut_lookup for eight values. */
typedef struct { __m256 r, g, b, alpha, sigma; } classes;

static inline __m256 gather_lerp(const float *t, __m256i i, int32_t off, __m256 g, __m256 f)
{
    __m256 a = _mm256_i32gather_ps(t, _mm256_add_epi32(i, _mm256_set1_epi32(off)), 4);
    __m256 b = _mm256_i32gather_ps(t, _mm256_add_epi32(i, _mm256_set1_epi32(off + 3)), 4);
    return ADD(MUL(a, g), MUL(b, f));
}

/* Colour and opacity, as umbra_lut_lookup. */
static void classify_rest(const umbra_lut *lut, const lut_pos *q, classes *c)
{
    __m256i i3 = _mm256_mullo_epi32(q->i, _mm256_set1_epi32(3));
    c->r = gather_lerp(lut->rgb, i3, 0, q->g, q->f);
    c->g = gather_lerp(lut->rgb, i3, 1, q->g, q->f);
    c->b = gather_lerp(lut->rgb, i3, 2, q->g, q->f);
    __m256 a0 = _mm256_i32gather_ps(lut->alpha, q->i, 4);
    __m256 a1 = _mm256_i32gather_ps(lut->alpha, _mm256_add_epi32(q->i, _mm256_set1_epi32(1)), 4);
    c->alpha = ADD(MUL(a0, q->g), MUL(a1, q->f));
}

/* x^n as shade.c's ipow, lane by lane the same products. */
static inline __m256 ipow8(__m256 x, int n)
{
    __m256 r = SPLAT(1.f);
    while (n) {
        if (n & 1) r = MUL(r, x);
        x = MUL(x, x);
        n >>= 1;
    }
    return r;
}

/* umbra_shade for eight samples: colour (c.r, c.g, c.b), gradient g, light
 * transmittance T; out gets the shaded colour. */
static void shade8(const umbra_shader *sh, const umbra_view *vw, const classes *c, const vec3 *g,
                   const __m256 T[3], __m256 out[3])
{
    const __m256 col[3] = {c->r, c->g, c->b};
    if (sh->mode == UMBRA_SHADING_PHASE) {
        for (int k = 0; k < 3; k++) out[k] = MUL(MUL(MUL(col[k], SPLAT(vw->phase)), SPLAT(sh->light[k])), T[k]);
        return;
    }
    __m256 iso[3];
    for (int k = 0; k < 3; k++)
        iso[k] = MUL(col[k], ADD(SPLAT(sh->ka), MUL(SPLAT(sh->kd * sh->light[k]), T[k])));
    if (sh->mode == UMBRA_SHADING_ISOTROPIC) {
        for (int k = 0; k < 3; k++) out[k] = iso[k];
        return;
    }
    __m256 mag = _mm256_sqrt_ps(ADD(ADD(MUL(g->x, g->x), MUL(g->y, g->y)), MUL(g->z, g->z)));
    __m256 no_normal = LT(mag, SPLAT(sh->gmin));
    __m256 inv = _mm256_div_ps(SPLAT(-1.f), mag);
    __m256 nx = MUL(g->x, inv), ny = MUL(g->y, inv), nz = MUL(g->z, inv);
    __m256 nl = ADD(ADD(MUL(nx, SPLAT(sh->l[0])), MUL(ny, SPLAT(sh->l[1]))), MUL(nz, SPLAT(sh->l[2])));
    __m256 nh = ADD(ADD(MUL(nx, SPLAT(vw->h[0])), MUL(ny, SPLAT(vw->h[1]))), MUL(nz, SPLAT(vw->h[2])));
    if (sh->two_sided) {
        __m256 flip = _mm256_and_ps(LT(nl, SPLAT(0.f)), SPLAT(-0.f));
        nl = _mm256_xor_ps(nl, flip);
        nh = _mm256_xor_ps(nh, flip);
    }
    __m256 diff = _mm256_and_ps(nl, GT(nl, SPLAT(0.f)));
    __m256 spec = _mm256_setzero_ps();
    if (sh->ks > 0.f) {
        __m256 lit = GT(nh, SPLAT(0.f));
        if (sh->int_shininess) {
            spec = _mm256_and_ps(ipow8(nh, sh->int_shininess), lit);
        } else if (_mm256_movemask_ps(lit)) {
            float h[LANES], o[LANES];
            _mm256_storeu_ps(h, nh);
            for (int j = 0; j < LANES; j++) o[j] = h[j] > 0.f ? powf(h[j], sh->shininess) : 0.f;
            spec = _mm256_loadu_ps(o);
        }
    }
    __m256 w = MUL(mag, SPLAT(sh->gscale));
    w = SELECT(GT(w, SPLAT(1.f)), SPLAT(1.f), w);
    for (int k = 0; k < 3; k++) {
        __m256 ph = ADD(MUL(col[k], ADD(SPLAT(sh->ka), MUL(MUL(SPLAT(sh->kd * sh->light[k]), T[k]), diff))),
                        MUL(MUL(SPLAT(sh->ks * sh->light[k]), T[k]), spec));
        if (sh->mode == UMBRA_SHADING_HYBRID) ph = ADD(MUL(w, ph), MUL(SUB(SPLAT(1.f), w), iso[k]));
        out[k] = SELECT(no_normal, iso[k], ph);
    }
}

/* The value and extinction at eight points and, where any lane is
 * visible (has extinction), the rest of the class and the gradient (if
 * wanted): lanes near the border by the scalar sampler; lanes from n on
 * are not needed. Returns the visible lanes. */
static int sample_classify(const umbra_frame *fr, vec3 p, int n, int want_grad, __m256 *value,
                           vec3 *grad, classes *c)
{
    const umbra_sampler *s = &fr->smp;
    const sampler8 *fn = sampler_for(fr->vol->type);
    const __m256 inside = interior(s, p);
    const int need = (1 << n) - 1, border = ~_mm256_movemask_ps(inside) & need;
    float px[LANES], py[LANES], pz[LANES];
    if (border) { _mm256_storeu_ps(px, p.x); _mm256_storeu_ps(py, p.y); _mm256_storeu_ps(pz, p.z); }

    cell8 q;
    *value = fn->value(s, p, inside, want_grad, &q);
    if (border) {
        /* Lanes near the border: the scalar sampler. */
        float v[LANES];
        _mm256_storeu_ps(v, *value);
        for (int j = 0; j < n; j++)
            if (border >> j & 1) v[j] = s->sample(s, px[j], py[j], pz[j]);
        *value = _mm256_loadu_ps(v);
    }
    lut_pos lp = lut_pos8(&fr->lut, *value);
    c->sigma = classify_sigma(&fr->lut, &lp);
    const int visible = _mm256_movemask_ps(GT(c->sigma, SPLAT(0.f))) & need;
    *grad = (vec3){_mm256_setzero_ps(), _mm256_setzero_ps(), _mm256_setzero_ps()};
    if (!visible) {                       /* the rest is never read */
        c->r = c->g = c->b = c->alpha = _mm256_setzero_ps();
        return 0;
    }
    classify_rest(&fr->lut, &lp, c);
    if (!want_grad) return visible;
    *grad = fn->gradient(s, &q);
    if (border & visible) {
        float gx[LANES], gy[LANES], gz[LANES];
        _mm256_storeu_ps(gx, grad->x); _mm256_storeu_ps(gy, grad->y); _mm256_storeu_ps(gz, grad->z);
        for (int j = 0; j < n; j++) {
            if (!((border & visible) >> j & 1)) continue;
            float g[3];
            umbra_sampler_gradient(s, px[j], py[j], pz[j], g);
            gx[j] = g[0]; gy[j] = g[1]; gz[j] = g[2];
        }
        *grad = (vec3){_mm256_loadu_ps(gx), _mm256_loadu_ps(gy), _mm256_loadu_ps(gz)};
    }
    return visible;
}

void umbra_batch_classify_avx2(const umbra_frame *fr, umbra_batch *b, int eye)
{
    vec3 p = {_mm256_loadu_ps(b->p[0]), _mm256_loadu_ps(b->p[1]), _mm256_loadu_ps(b->p[2])};
    __m256 value;
    vec3 grad;
    classes c;
    (void)sample_classify(fr, p, b->n, eye && fr->sh.needs_gradient, &value, &grad, &c);
    _mm256_storeu_ps(b->value, value);
    _mm256_storeu_ps(b->sigma, c.sigma);
    _mm256_storeu_ps(b->alpha, c.alpha);
    if (!eye) return;
    _mm256_storeu_ps(b->rgb[0], c.r); _mm256_storeu_ps(b->rgb[1], c.g); _mm256_storeu_ps(b->rgb[2], c.b);
    _mm256_storeu_ps(b->grad[0], grad.x); _mm256_storeu_ps(b->grad[1], grad.y); _mm256_storeu_ps(b->grad[2], grad.z);
}

void umbra_batch_shade_avx2(const umbra_frame *fr, const umbra_view *vw, umbra_batch *b)
{
    classes c = {.r = _mm256_loadu_ps(b->rgb[0]), .g = _mm256_loadu_ps(b->rgb[1]), .b = _mm256_loadu_ps(b->rgb[2])};
    vec3 g = {_mm256_loadu_ps(b->grad[0]), _mm256_loadu_ps(b->grad[1]), _mm256_loadu_ps(b->grad[2])};
    __m256 T[3] = {_mm256_loadu_ps(b->T[0]), _mm256_loadu_ps(b->T[1]), _mm256_loadu_ps(b->T[2])}, out[3];
    shade8(&fr->sh, vw, &c, &g, T, out);
    for (int ch = 0; ch < 3; ch++) _mm256_storeu_ps(b->out[ch], out[ch]);
}

int64_t umbra_march_avx2(const umbra_frame *fr, umbra_ray *ray, int64_t k, int64_t kend)
{
    const umbra_sampler *s = &fr->smp;
    const umbra_shader *sh = &fr->sh;
    const umbra_shadows method = fr->opt->shadows;
    const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    const __m256 one = SPLAT(1.f);
    while (k < kend) {
        /* The samples k .. k+7, clamped into the box as the scalar loop does. */
        __m256 kf = _mm256_cvtepi32_ps(_mm256_add_epi32(_mm256_set1_epi32((int32_t)k), lane));
        vec3 p = {clamp_to(ADD(SPLAT(ray->p0[0]), MUL(SPLAT(ray->dp[0]), kf)), s->hi[0]),
                  clamp_to(ADD(SPLAT(ray->p0[1]), MUL(SPLAT(ray->dp[1]), kf)), s->hi[1]),
                  clamp_to(ADD(SPLAT(ray->p0[2]), MUL(SPLAT(ray->dp[2]), kf)), s->hi[2])};
        /* The run of samples before the first one in an empty cell: the
         * caller leaps over empty cells exactly as the scalar loop does. */
        int n = kend - k < LANES ? (int)(kend - k) : LANES;
        int empty = empty_cells(fr->mc, p, _mm256_set1_epi32(-1)) & ((1 << n) - 1);
        if (empty) n = __builtin_ctz((unsigned)empty);
        if (n == 0) return k;
        float px[LANES], py[LANES], pz[LANES];
        _mm256_storeu_ps(px, p.x);
        _mm256_storeu_ps(py, p.y);
        _mm256_storeu_ps(pz, p.z);

        __m256 value;
        vec3 grad;
        classes c;
        const int visible = sample_classify(fr, p, n, sh->needs_gradient, &value, &grad, &c);
        if (!visible) {                   /* nothing to shade or composite */
            ray->nsamples += n;
            k += n;
            continue;
        }
        float sigma[LANES], alpha[LANES];
        _mm256_storeu_ps(sigma, c.sigma);
        _mm256_storeu_ps(alpha, c.alpha);

        if (method == UMBRA_SHADOWS_RAYMARCH) {
            /* A shadow ray per sample costs far more than all the rest:
             * cast them lane by lane, only until the ray terminates. */
            float cr[LANES], cg[LANES], cb[LANES], gx[LANES], gy[LANES], gz[LANES];
            _mm256_storeu_ps(cr, c.r); _mm256_storeu_ps(cg, c.g); _mm256_storeu_ps(cb, c.b);
            _mm256_storeu_ps(gx, grad.x); _mm256_storeu_ps(gy, grad.y); _mm256_storeu_ps(gz, grad.z);
            for (int j = 0; j < n; j++) {
                ray->nsamples++;
                if (!(visible >> j & 1)) continue;
                float q[3] = {px[j], py[j], pz[j]}, T[3], rgb[3];
                umbra_shadow_ray(fr, q, T, &ray->nlight);
                umbra_shade(sh, &ray->vw, (const float[3]){cr[j], cg[j], cb[j]},
                            (const float[3]){gx[j], gy[j], gz[j]}, T, rgb);
                float w = (1.f - ray->A) * alpha[j];
                ray->C[0] += w * rgb[0]; ray->C[1] += w * rgb[1]; ray->C[2] += w * rgb[2];
                ray->A += w;
                if (ray->A >= fr->ert) return -1;
            }
            k += n;
            continue;
        }

        __m256 T[3] = {one, one, one};
        if (method == UMBRA_SHADOWS_LIGHTVOLUME) {
            float t[3][LANES];
            for (int j = 0; j < LANES; j++) {
                float q[3] = {px[j], py[j], pz[j]}, tj[3] = {1.f, 1.f, 1.f};
                if (visible >> j & 1) umbra_light_grid_lookup(fr->grid, q, tj);
                t[0][j] = tj[0]; t[1][j] = tj[1]; t[2][j] = tj[2];
            }
            for (int ch = 0; ch < 3; ch++) T[ch] = _mm256_loadu_ps(t[ch]);
        }
        __m256 out[3];
        shade8(sh, &ray->vw, &c, &grad, T, out);
        float rgb[3][LANES];
        for (int ch = 0; ch < 3; ch++) _mm256_storeu_ps(rgb[ch], out[ch]);
        /* Front-to-back compositing, sample by sample as the scalar loop. */
        for (int j = 0; j < n; j++) {
            ray->nsamples++;
            if (!(visible >> j & 1)) continue;
            if (method == UMBRA_SHADOWS_LIGHTVOLUME) ray->nlight++;
            float w = (1.f - ray->A) * alpha[j];
            ray->C[0] += w * rgb[0][j];
            ray->C[1] += w * rgb[1][j];
            ray->C[2] += w * rgb[2][j];
            ray->A += w;
            if (ray->A >= fr->ert) return -1;
        }
        k += n;
    }
    return k;
}

#else /* no AVX2 in this compiler or on this architecture */

const char *umbra_simd_name(void) { return "scalar"; }
void umbra_batch_classify_avx2(const umbra_frame *fr, umbra_batch *b, int eye) { (void)fr; (void)b; (void)eye; }
void umbra_batch_shade_avx2(const umbra_frame *fr, const umbra_view *vw, umbra_batch *b)
{
    (void)fr; (void)vw; (void)b;
}
int umbra_avx2_usable(const umbra_frame *fr) { (void)fr; return 0; }
int64_t umbra_march_avx2(const umbra_frame *fr, umbra_ray *ray, int64_t k, int64_t kend)
{
    (void)fr; (void)ray; (void)kend;
    return k;
}

#endif
