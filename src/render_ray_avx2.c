/* render_ray_avx2.c -- the ray caster's marching loop, eight consecutive
 * samples of a ray at a time, with AVX2 (chosen at run time: only this
 * file is compiled with -mavx2). It does the scalar code's arithmetic
 * operation for operation -- the same products and sums in the same
 * order, and no FMA, so that each is rounded as the scalar code rounds
 * it -- and so gives bit-identical images (test_render compares them).
 *
 * Where the gain comes from: the sample, the gradient, the
 * classification and the shading are done for eight samples at once. The
 * 8 voxels of a sample and the 32 of its gradient lie on twelve rows
 * along x, and a 32-bit gather reads four bytes of each: the voxels
 * x-1 .. x+2 of an 8-bit volume at once, two of a 16-bit one. Volumes of
 * 8-bit, 16-bit and float voxels are read so; other types (32-bit
 * integers, doubles) take the scalar path. */
#include "render.h"
#include "light_volume.h"
#include "macrocell.h"

#if defined(__AVX2__)
#include <immintrin.h>
#include <math.h>

#if defined(__FMA__)
#error "render_ray_avx2.c must be compiled without FMA: its results must round as the scalar code's"
#endif

enum { LANES = 8 };

static int cpu_has_avx2(void)
{
    return __builtin_cpu_supports("avx2");
}

const char *umbra_simd_name(void) { return cpu_has_avx2() ? "avx2" : "scalar"; }


#define SPLAT(x) _mm256_set1_ps(x)
#define ADD(a, b) _mm256_add_ps(a, b)
#define SUB(a, b) _mm256_sub_ps(a, b)
#define MUL(a, b) _mm256_mul_ps(a, b)
#define LT(a, b) _mm256_cmp_ps(a, b, _CMP_LT_OQ)
#define GT(a, b) _mm256_cmp_ps(a, b, _CMP_GT_OQ)
#define GE(a, b) _mm256_cmp_ps(a, b, _CMP_GE_OQ)
#define SELECT(mask, yes, no) _mm256_blendv_ps(no, yes, mask)
/* g a + f b, as sampler.c's LERP */
#define LERP(g, f, a, b) ADD(MUL(g, a), MUL(f, b))
typedef struct { __m256 x, y, z; } vec3;

/* q < 0 ? 0 : q > hi ? hi : q, as the scalar loop clamps. */
static inline __m256 clamp_to(__m256 q, float hi)
{
    q = SELECT(LT(q, SPLAT(0.f)), SPLAT(0.f), q);
    return SELECT(GT(q, SPLAT(hi)), SPLAT(hi), q);
}

#define ALWAYS_INLINE static inline __attribute__((always_inline))
/* Parts of 32-bit lanes as floats (macros: shift counts must be constants
 * even in unoptimised builds): byte n unsigned / signed, half n likewise. */
#define U8_AT(w, n) _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srli_epi32(w, 8 * (n)), _mm256_set1_epi32(0xff)))
#define I8_AT(w, n) _mm256_cvtepi32_ps(_mm256_srai_epi32(_mm256_slli_epi32(w, 24 - 8 * (n)), 24))
#define U16_AT(w, n) _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srli_epi32(w, 16 * (n)), _mm256_set1_epi32(0xffff)))
#define I16_AT(w, n) _mm256_cvtepi32_ps(_mm256_srai_epi32(_mm256_slli_epi32(w, 16 - 16 * (n)), 16))

/* The voxels x-1, x, x+1, x+2 (v[0..3]) of the row `off` elements from
 * index c, in lanes where `in` is set (others 0); with full = 0 only x
 * and x+1 are needed. One gather reads four bytes, so a row costs one
 * gather for 8-bit voxels, one or two for 16-bit, two or four for float;
 * none reads outside the gradient's interior, where the caller uses them. */
ALWAYS_INLINE void load_row(umbra_type type, const void *data, __m256i c, int32_t off, __m256i in, int full,
                            __m256 v[4])
{
    const __m256i zero = _mm256_setzero_si256();
    const __m256i at = _mm256_add_epi32(c, _mm256_set1_epi32(off));
    const __m256i m1 = _mm256_add_epi32(at, _mm256_set1_epi32(-1)), p1 = _mm256_add_epi32(at, _mm256_set1_epi32(1));
    const int *base = (const int *)data;
    if (type == UMBRA_UINT8 || type == UMBRA_INT8) {
        __m256i w = _mm256_mask_i32gather_epi32(zero, base, m1, in, 1);
        if (type == UMBRA_UINT8) { v[0] = U8_AT(w, 0); v[1] = U8_AT(w, 1); v[2] = U8_AT(w, 2); v[3] = U8_AT(w, 3); }
        else { v[0] = I8_AT(w, 0); v[1] = I8_AT(w, 1); v[2] = I8_AT(w, 2); v[3] = I8_AT(w, 3); }
    } else if (type == UMBRA_UINT16 || type == UMBRA_INT16) {
        if (full) {
            __m256i lo = _mm256_mask_i32gather_epi32(zero, base, m1, in, 2);
            __m256i hi = _mm256_mask_i32gather_epi32(zero, base, p1, in, 2);
            if (type == UMBRA_UINT16) { v[0] = U16_AT(lo, 0); v[1] = U16_AT(lo, 1); v[2] = U16_AT(hi, 0); v[3] = U16_AT(hi, 1); }
            else { v[0] = I16_AT(lo, 0); v[1] = I16_AT(lo, 1); v[2] = I16_AT(hi, 0); v[3] = I16_AT(hi, 1); }
        } else {
            __m256i w = _mm256_mask_i32gather_epi32(zero, base, at, in, 2);
            if (type == UMBRA_UINT16) { v[1] = U16_AT(w, 0); v[2] = U16_AT(w, 1); }
            else { v[1] = I16_AT(w, 0); v[2] = I16_AT(w, 1); }
        }
    } else {                                                   /* float32 */
        const __m256 zf = _mm256_setzero_ps(), inf = _mm256_castsi256_ps(in);
        const float *f = (const float *)data;
        v[1] = _mm256_mask_i32gather_ps(zf, f, at, inf, 4);
        v[2] = _mm256_mask_i32gather_ps(zf, f, p1, inf, 4);
        if (full) {
            v[0] = _mm256_mask_i32gather_ps(zf, f, m1, inf, 4);
            v[3] = _mm256_mask_i32gather_ps(zf, f, _mm256_add_epi32(at, _mm256_set1_epi32(2)), inf, 4);
        }
    }
}

/* One axis of the interior gradient as sampler.c's AXIS_DIFF: at each of
 * the four corners (m1, z0, p1, p2 hold the voxels at -1, 0, +1, +2 along
 * the axis), lerp(+1, +2) - lerp(-1, 0), then bilinear over (fb, fe). */
static inline __m256 axis_diff(__m256 fa, __m256 fb, __m256 fe, const __m256 m1[4], const __m256 z0[4],
                               const __m256 p1[4], const __m256 p2[4])
{
    __m256 ga = SUB(SPLAT(1.f), fa), d[4];
    for (int c = 0; c < 4; c++) d[c] = SUB(LERP(ga, fa, p1[c], p2[c]), LERP(ga, fa, m1[c], z0[c]));
    __m256 gb = SUB(SPLAT(1.f), fb);
    __m256 e0 = ADD(MUL(gb, d[0]), MUL(fb, d[1])), e1 = ADD(MUL(gb, d[2]), MUL(fb, d[3]));
    return ADD(MUL(SUB(SPLAT(1.f), fe), e0), MUL(fe, e1));
}

/* What the gradient stage needs of the value stage: the cell, the
 * fractions and the four rows of the cell's corners. */
typedef struct {
    __m256i c, in;
    __m256 fx, fy, fz;
    __m256 r00[4], r10[4], r01[4], r11[4];   /* rows (y, z) = 00, 10, 01, 11 of the cell */
} cell8;

/* Trilinear value at the lanes' points, for lanes inside the gradient's
 * interior (the caller fills in the others). With full the rows are read
 * whole (x-1 .. x+2), for the gradient stage. */
ALWAYS_INLINE __m256 value_typed(umbra_type type, const umbra_sampler *s, vec3 p, __m256 inside, int full, cell8 *q)
{
    const int32_t sy = (int32_t)s->stride[1], sz = (int32_t)s->stride[2];
    q->in = _mm256_castps_si256(inside);
    __m256i i = _mm256_cvttps_epi32(p.x), j = _mm256_cvttps_epi32(p.y), k = _mm256_cvttps_epi32(p.z);
    q->fx = SUB(p.x, _mm256_cvtepi32_ps(i));
    q->fy = SUB(p.y, _mm256_cvtepi32_ps(j));
    q->fz = SUB(p.z, _mm256_cvtepi32_ps(k));
    q->c = _mm256_add_epi32(i, _mm256_add_epi32(_mm256_mullo_epi32(j, _mm256_set1_epi32(sy)),
                                                _mm256_mullo_epi32(k, _mm256_set1_epi32(sz))));
    load_row(type, s->data, q->c, 0, q->in, full, q->r00);
    load_row(type, s->data, q->c, sy, q->in, full, q->r10);
    load_row(type, s->data, q->c, sz, q->in, full, q->r01);
    load_row(type, s->data, q->c, sy + sz, q->in, full, q->r11);
    /* sampler.c's SAMPLER: lerp in x, then y, then z */
    const __m256 fx = q->fx, fy = q->fy, fz = q->fz;
    __m256 gx = SUB(SPLAT(1.f), fx), gy = SUB(SPLAT(1.f), fy);
    __m256 c00 = LERP(gx, fx, q->r00[1], q->r00[2]);
    __m256 c10 = LERP(gx, fx, q->r10[1], q->r10[2]);
    __m256 c01 = LERP(gx, fx, q->r01[1], q->r01[2]);
    __m256 c11 = LERP(gx, fx, q->r11[1], q->r11[2]);
    __m256 c0 = ADD(MUL(gy, c00), MUL(fy, c10)), c1 = ADD(MUL(gy, c01), MUL(fy, c11));
    return ADD(MUL(SUB(SPLAT(1.f), fz), c0), MUL(fz, c1));
}

/* The gradient as sampler.c's GRADIENT, from the value stage's (full)
 * rows and eight more: the 32 voxels lie on twelve rows along x. */
ALWAYS_INLINE vec3 gradient_typed(umbra_type type, const umbra_sampler *s, const cell8 *q)
{
    const int32_t sy = (int32_t)s->stride[1], sz = (int32_t)s->stride[2];
    const __m256i c = q->c, in = q->in;
    /* rows -1 and +2 in y (m0, 20, m1, 21) and in z (0m, 02, 1m, 12) */
    __m256 rm0[4], r20[4], rm1[4], r21[4], r0m[4], r02[4], r1m[4], r12[4];
    load_row(type, s->data, c, -sy, in, 0, rm0);
    load_row(type, s->data, c, 2 * sy, in, 0, r20);
    load_row(type, s->data, c, sz - sy, in, 0, rm1);
    load_row(type, s->data, c, sz + 2 * sy, in, 0, r21);
    load_row(type, s->data, c, -sz, in, 0, r0m);
    load_row(type, s->data, c, 2 * sz, in, 0, r02);
    load_row(type, s->data, c, sy - sz, in, 0, r1m);
    load_row(type, s->data, c, sy + 2 * sz, in, 0, r12);
    const __m256 *r00 = q->r00, *r10 = q->r10, *r01 = q->r01, *r11 = q->r11;
    /* x: corners (y,z) = 00, 10, 01, 11 */
    const __m256 xm[4] = {r00[0], r10[0], r01[0], r11[0]}, x0[4] = {r00[1], r10[1], r01[1], r11[1]};
    const __m256 x1[4] = {r00[2], r10[2], r01[2], r11[2]}, x2[4] = {r00[3], r10[3], r01[3], r11[3]};
    /* y: corners (x,z) = 00, 10, 01, 11 */
    const __m256 ym[4] = {rm0[1], rm0[2], rm1[1], rm1[2]}, y0[4] = {r00[1], r00[2], r01[1], r01[2]};
    const __m256 y1[4] = {r10[1], r10[2], r11[1], r11[2]}, y2[4] = {r20[1], r20[2], r21[1], r21[2]};
    /* z: corners (x,y) = 00, 10, 01, 11 */
    const __m256 zm[4] = {r0m[1], r0m[2], r1m[1], r1m[2]}, z0[4] = {r00[1], r00[2], r10[1], r10[2]};
    const __m256 z1[4] = {r01[1], r01[2], r11[1], r11[2]}, z2[4] = {r02[1], r02[2], r12[1], r12[2]};
    const __m256 fx = q->fx, fy = q->fy, fz = q->fz;
    return (vec3){MUL(MUL(axis_diff(fx, fy, fz, xm, x0, x1, x2), SPLAT(0.5f)), SPLAT(s->inv_spacing[0])),
                  MUL(MUL(axis_diff(fy, fx, fz, ym, y0, y1, y2), SPLAT(0.5f)), SPLAT(s->inv_spacing[1])),
                  MUL(MUL(axis_diff(fz, fx, fy, zm, z0, z1, z2), SPLAT(0.5f)), SPLAT(s->inv_spacing[2]))};
}

/* The two stages for each type they read, the type a constant in each. */
typedef struct {
    __m256 (*value)(const umbra_sampler *, vec3, __m256, int, cell8 *);
    vec3 (*gradient)(const umbra_sampler *, const cell8 *);
} sampler8;
#define SAMPLER8(NAME, TYPE)                                                                          \
    static __m256 NAME##_value(const umbra_sampler *s, vec3 p, __m256 inside, int full, cell8 *q)     \
    {                                                                                                 \
        return value_typed(TYPE, s, p, inside, full, q);                                              \
    }                                                                                                 \
    static vec3 NAME##_gradient(const umbra_sampler *s, const cell8 *q) { return gradient_typed(TYPE, s, q); }
SAMPLER8(u8, UMBRA_UINT8)
SAMPLER8(i8, UMBRA_INT8)
SAMPLER8(u16, UMBRA_UINT16)
SAMPLER8(i16, UMBRA_INT16)
SAMPLER8(f32, UMBRA_FLOAT32)

static const sampler8 *sampler_for(umbra_type type)
{
    static const sampler8 fns[] = {{u8_value, u8_gradient}, {i8_value, i8_gradient}, {u16_value, u16_gradient},
                                   {i16_value, i16_gradient}, {f32_value, f32_gradient}};
    switch (type) {
    case UMBRA_UINT8: return &fns[0];
    case UMBRA_INT8: return &fns[1];
    case UMBRA_UINT16: return &fns[2];
    case UMBRA_INT16: return &fns[3];
    case UMBRA_FLOAT32: return &fns[4];
    default: return NULL;
    }
}

int umbra_march_avx2_usable(const umbra_frame *fr)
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

/* Where eight values fall in the table, as umbra_lut_pos. */
typedef struct { __m256i i; __m256 f, g; } lut_pos;

static inline lut_pos lut_pos8(const umbra_lut *lut, __m256 s)
{
    __m256 u = MUL(SUB(s, SPLAT(lut->lo)), SPLAT(lut->scale));
    u = _mm256_and_ps(u, GT(u, SPLAT(0.f)));              /* !(u > 0) -> 0, NaN too */
    const float top = (float)(lut->n - 1);
    u = SELECT(GT(u, SPLAT(top)), SPLAT(top), u);
    lut_pos q;
    q.i = _mm256_min_epi32(_mm256_cvttps_epi32(u), _mm256_set1_epi32(lut->n - 2));
    q.f = SUB(u, _mm256_cvtepi32_ps(q.i));
    q.g = SUB(SPLAT(1.f), q.f);
    return q;
}

/* The extinction first: most samples of a sparse volume have none, and
 * then need nothing else. */
static inline __m256 classify_sigma(const umbra_lut *lut, const lut_pos *q)
{
    __m256 s0 = _mm256_i32gather_ps(lut->sigma, q->i, 4);
    __m256 s1 = _mm256_i32gather_ps(lut->sigma, _mm256_add_epi32(q->i, _mm256_set1_epi32(1)), 4);
    return ADD(MUL(s0, q->g), MUL(s1, q->f));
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

/* Bit j set where lane j's point lies in an empty cell, the cell chosen
 * as umbra_macrocell_index chooses it. */
static inline int empty_cells(const umbra_macrocells *mc, vec3 p)
{
    __m256i c[3];
    const __m256 q[3] = {p.x, p.y, p.z};
    for (int a = 0; a < 3; a++)
        c[a] = _mm256_srli_epi32(_mm256_min_epi32(_mm256_cvttps_epi32(q[a]), _mm256_set1_epi32((int32_t)mc->imax[a])),
                                 UMBRA_CELL_SHIFT);
    __m256i idx = _mm256_add_epi32(c[0], _mm256_mullo_epi32(_mm256_set1_epi32((int32_t)mc->n[0]),
                  _mm256_add_epi32(c[1], _mm256_mullo_epi32(_mm256_set1_epi32((int32_t)mc->n[1]), c[2]))));
    __m256i e = _mm256_and_si256(_mm256_i32gather_epi32((const int *)(const void *)mc->empty, idx, 1),
                                 _mm256_set1_epi32(0xff));
    __m256i none = _mm256_cmpeq_epi32(e, _mm256_setzero_si256());
    return ~_mm256_movemask_ps(_mm256_castsi256_ps(none)) & 0xff;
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
    const __m256 one = SPLAT(1.f);
    const __m256 hix = SPLAT(s->hi[0] - 1.f), hiy = SPLAT(s->hi[1] - 1.f), hiz = SPLAT(s->hi[2] - 1.f);
    __m256 inside = _mm256_and_ps(_mm256_and_ps(GE(p.x, one), GE(p.y, one)), GE(p.z, one));
    inside = _mm256_and_ps(inside, _mm256_and_ps(_mm256_and_ps(LT(p.x, hix), LT(p.y, hiy)), LT(p.z, hiz)));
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
        int empty = empty_cells(fr->mc, p) & ((1 << n) - 1);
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
int umbra_march_avx2_usable(const umbra_frame *fr) { (void)fr; return 0; }
int64_t umbra_march_avx2(const umbra_frame *fr, umbra_ray *ray, int64_t k, int64_t kend)
{
    (void)fr; (void)ray; (void)kend;
    return k;
}

#endif
