/* sampler.c -- the renderers' trilinear sampler and gradient: one function
 * per voxel type, so the hot loop makes one indirect call per sample and
 * the voxel reads are direct loads of the native type. */
#include "render/core/sampler.h"
#include "umbra.h"

/* Cell and fraction of x on an axis (x in [0, n-1]; the last node uses
 * the last cell with fraction 1; a one-voxel axis has imax 0, fraction 0). */
#define SPLIT(x, a, i, f)                                  \
    int64_t i = (int64_t)(x);                              \
    if (i > s->imax[a]) i = s->imax[a];                    \
    float f = (x) - (float)i

/* (1-f)a + f b rather than a + f(b-a): exact at both ends, so voxel values
 * are reproduced on every node, the last included. */
#define LERP(g, f, a, b) ((g) * (float)(a) + (f) * (float)(b))

#define SAMPLER(T, NAME)                                                          \
    static float NAME(const um_sampler *s, float x, float y, float z)          \
    {                                                                             \
        SPLIT(x, 0, i, fx);                                                       \
        SPLIT(y, 1, j, fy);                                                       \
        SPLIT(z, 2, k, fz);                                                       \
        const int64_t dx = s->d[0], dy = s->d[1], dz = s->d[2];                   \
        const T *p = (const T *)s->data + i + j * s->stride[1] + k * s->stride[2]; \
        float gx = 1.f - fx, gy = 1.f - fy;                                       \
        float c00 = LERP(gx, fx, p[0], p[dx]);                                    \
        float c10 = LERP(gx, fx, p[dy], p[dy + dx]);                              \
        float c01 = LERP(gx, fx, p[dz], p[dz + dx]);                              \
        float c11 = LERP(gx, fx, p[dz + dy], p[dz + dy + dx]);                    \
        float c0 = gy * c00 + fy * c10, c1 = gy * c01 + fy * c11;                 \
        return (1.f - fz) * c0 + fz * c1;                                         \
    }

/* One axis of the interior gradient: the central difference along stride
 * sa at the four corners spanned by strides sb and se, then bilinear. */
#define AXIS_DIFF(T, c, sa, sb, se, fa, fb, fe, out)                              \
    do {                                                                          \
        const float ga_ = 1.f - (fa);                                             \
        const T *r0_ = (c), *r1_ = (c) + (sb), *r2_ = (c) + (se), *r3_ = (c) + (sb) + (se); \
        float d0_ = LERP(ga_, fa, r0_[sa], r0_[2 * (sa)]) - LERP(ga_, fa, r0_[-(sa)], r0_[0]); \
        float d1_ = LERP(ga_, fa, r1_[sa], r1_[2 * (sa)]) - LERP(ga_, fa, r1_[-(sa)], r1_[0]); \
        float d2_ = LERP(ga_, fa, r2_[sa], r2_[2 * (sa)]) - LERP(ga_, fa, r2_[-(sa)], r2_[0]); \
        float d3_ = LERP(ga_, fa, r3_[sa], r3_[2 * (sa)]) - LERP(ga_, fa, r3_[-(sa)], r3_[0]); \
        float e0_ = (1.f - (fb)) * d0_ + (fb) * d1_, e1_ = (1.f - (fb)) * d2_ + (fb) * d3_; \
        (out) = (1.f - (fe)) * e0_ + (fe) * e1_;                                   \
    } while (0)

/* Gradient by central differences in the interior (1 <= p < n-2 on every
 * axis), where p +- e_a lies in the neighbouring cell with the same
 * fractions. Along x, f(p+ex) - f(p-ex) is, at each of the cell's four
 * (y,z) corners, lerp_x(v[i+1], v[i+2]) - lerp_x(v[i-1], v[i]), then
 * bilinear in y and z: 16 voxels per axis, 32 distinct in all, instead of
 * six full trilinear evaluations. Elsewhere the generic clamped path runs. */
#define GRADIENT(T, NAME)                                                         \
    static int NAME(const um_sampler *s, float x, float y, float z, float g[3]) \
    {                                                                             \
        if (!(x >= 1.f && y >= 1.f && z >= 1.f && x < s->hi[0] - 1.f &&            \
              y < s->hi[1] - 1.f && z < s->hi[2] - 1.f)) return 0;                \
        int64_t i = (int64_t)x, j = (int64_t)y, k = (int64_t)z;                   \
        const float fx = x - (float)i, fy = y - (float)j, fz = z - (float)k;      \
        const int64_t sy = s->stride[1], sz = s->stride[2];                       \
        const T *c = (const T *)s->data + i + j * sy + k * sz;                    \
        float gx, gy, gz;                                                         \
        AXIS_DIFF(T, c, 1, sy, sz, fx, fy, fz, gx);                               \
        AXIS_DIFF(T, c, sy, 1, sz, fy, fx, fz, gy);                               \
        AXIS_DIFF(T, c, sz, 1, sy, fz, fx, fy, gz);                               \
        g[0] = gx * 0.5f * s->inv_spacing[0];                                     \
        g[1] = gy * 0.5f * s->inv_spacing[1];                                     \
        g[2] = gz * 0.5f * s->inv_spacing[2];                                     \
        return 1;                                                                 \
    }

SAMPLER(uint8_t, sample_u8)   SAMPLER(int8_t, sample_i8)
SAMPLER(uint16_t, sample_u16) SAMPLER(int16_t, sample_i16)
SAMPLER(uint32_t, sample_u32) SAMPLER(int32_t, sample_i32)
SAMPLER(float, sample_f32)    SAMPLER(double, sample_f64)

GRADIENT(uint8_t, grad_u8)   GRADIENT(int8_t, grad_i8)
GRADIENT(uint16_t, grad_u16) GRADIENT(int16_t, grad_i16)
GRADIENT(uint32_t, grad_u32) GRADIENT(int32_t, grad_i32)
GRADIENT(float, grad_f32)    GRADIENT(double, grad_f64)

void um_sampler_init(um_sampler *s, const umbra_volume *vol)
{
    static float (*const fns[UMBRA_TYPE_COUNT])(const um_sampler *, float, float, float) = {
        sample_u8, sample_i8, sample_u16, sample_i16, sample_u32, sample_i32, sample_f32, sample_f64 };
    static int (*const grads[UMBRA_TYPE_COUNT])(const um_sampler *, float, float, float, float *) = {
        grad_u8, grad_i8, grad_u16, grad_i16, grad_u32, grad_i32, grad_f32, grad_f64 };
    s->data = vol->data;
    s->stride[0] = 1;
    s->stride[1] = vol->dims[0];
    s->stride[2] = vol->dims[0] * vol->dims[1];
    for (int a = 0; a < 3; a++) {
        s->n[a] = vol->dims[a];
        s->hi[a] = (float)(vol->dims[a] - 1);
        s->imax[a] = vol->dims[a] > 1 ? vol->dims[a] - 2 : 0;
        s->d[a] = vol->dims[a] > 1 ? s->stride[a] : 0;
        s->inv_spacing[a] = (float)(1.0 / vol->spacing[a]);
    }
    s->sample = fns[vol->type];
    s->gradient_interior = grads[vol->type];
}

void um_sampler_gradient(const um_sampler *s, float x, float y, float z, float g[3])
{
    if (s->gradient_interior(s, x, y, z, g)) return;
    const float p[3] = {x, y, z};
    for (int a = 0; a < 3; a++) {
        float q0[3] = {x, y, z}, q1[3] = {x, y, z};
        q0[a] = p[a] - 1.f < 0.f ? 0.f : p[a] - 1.f;
        q1[a] = p[a] + 1.f > s->hi[a] ? s->hi[a] : p[a] + 1.f;
        float h = q1[a] - q0[a];
        if (h <= 0.f) { g[a] = 0.f; continue; }
        float v1 = s->sample(s, q1[0], q1[1], q1[2]);
        float v0 = s->sample(s, q0[0], q0[1], q0[2]);
        g[a] = (v1 - v0) / h * s->inv_spacing[a];
    }
}
