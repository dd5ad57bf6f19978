/* sampler.c -- the renderers' trilinear sampler: one function per voxel
 * type, so the hot loop makes one indirect call per sample and the eight
 * voxel reads are direct loads of the native type. */
#include "render.h"

static inline void split(float x, int64_t n, int64_t *i, float *f)
{
    int64_t c = (int64_t)x;            /* x >= 0: truncation is floor */
    if (c > n - 2) c = n - 2;
    if (c < 0) c = 0;
    *i = c;
    *f = n > 1 ? x - (float)c : 0.f;
}

#define SAMPLER(T, NAME)                                                          \
    static float NAME(const umbra_sampler *s, float x, float y, float z)          \
    {                                                                             \
        int64_t i, j, k;                                                          \
        float fx, fy, fz;                                                         \
        split(x, s->n[0], &i, &fx);                                               \
        split(y, s->n[1], &j, &fy);                                               \
        split(z, s->n[2], &k, &fz);                                               \
        int64_t dx = s->n[0] > 1 ? 1 : 0;                                         \
        int64_t dy = s->n[1] > 1 ? s->stride[1] : 0;                              \
        int64_t dz = s->n[2] > 1 ? s->stride[2] : 0;                              \
        const T *p = (const T *)s->data + i + j * s->stride[1] + k * s->stride[2]; \
        /* (1-f)a + f b rather than a + f(b-a): exact at both ends, so   \
         * voxel values are reproduced on every node, the last included. */ \
        float gx = 1.f - fx, gy = 1.f - fy;                                       \
        float c00 = gx * (float)p[0] + fx * (float)p[dx];                         \
        float c10 = gx * (float)p[dy] + fx * (float)p[dy + dx];                   \
        float c01 = gx * (float)p[dz] + fx * (float)p[dz + dx];                   \
        float c11 = gx * (float)p[dz + dy] + fx * (float)p[dz + dy + dx];         \
        float c0 = gy * c00 + fy * c10, c1 = gy * c01 + fy * c11;                 \
        return (1.f - fz) * c0 + fz * c1;                                               \
    }

/* Gradient by central differences in the interior (1 <= p < n-2 on every
 * axis): the six neighbours p +- e_a fall in the neighbouring cells with
 * the same fractions, so one set of weights serves all six trilinear
 * evaluations. Elsewhere the generic clamped path is used. */
#define GRADIENT(T, NAME)                                                         \
    static int NAME(const umbra_sampler *s, float x, float y, float z, float g[3]) \
    {                                                                             \
        if (!(x >= 1.f && y >= 1.f && z >= 1.f && x < s->hi[0] - 1.f &&            \
              y < s->hi[1] - 1.f && z < s->hi[2] - 1.f)) return 0;                \
        int64_t i = (int64_t)x, j = (int64_t)y, k = (int64_t)z;                   \
        float fx = x - (float)i, fy = y - (float)j, fz = z - (float)k;            \
        float gx = 1.f - fx, gy = 1.f - fy, gz = 1.f - fz;                        \
        int64_t sy = s->stride[1], sz = s->stride[2];                             \
        const T *c = (const T *)s->data + i + j * sy + k * sz;                    \
        const int64_t off[3] = {1, sy, sz};                                       \
        for (int a = 0; a < 3; a++) {                                             \
            float v[2];                                                           \
            for (int side = 0; side < 2; side++) {                                \
                const T *p = c + (side ? off[a] : -off[a]);                       \
                float c00 = gx * (float)p[0] + fx * (float)p[1];                  \
                float c10 = gx * (float)p[sy] + fx * (float)p[sy + 1];            \
                float c01 = gx * (float)p[sz] + fx * (float)p[sz + 1];            \
                float c11 = gx * (float)p[sz + sy] + fx * (float)p[sz + sy + 1];  \
                v[side] = gz * (gy * c00 + fy * c10) + fz * (gy * c01 + fy * c11); \
            }                                                                     \
            g[a] = (v[1] - v[0]) * 0.5f * s->inv_spacing[a];                      \
        }                                                                         \
        return 1;                                                                 \
    }

GRADIENT(uint8_t, grad_u8)   GRADIENT(int8_t, grad_i8)
GRADIENT(uint16_t, grad_u16) GRADIENT(int16_t, grad_i16)
GRADIENT(uint32_t, grad_u32) GRADIENT(int32_t, grad_i32)
GRADIENT(float, grad_f32)    GRADIENT(double, grad_f64)

SAMPLER(uint8_t, sample_u8)   SAMPLER(int8_t, sample_i8)
SAMPLER(uint16_t, sample_u16) SAMPLER(int16_t, sample_i16)
SAMPLER(uint32_t, sample_u32) SAMPLER(int32_t, sample_i32)
SAMPLER(float, sample_f32)    SAMPLER(double, sample_f64)

void umbra_sampler_init(umbra_sampler *s, const umbra_volume *vol)
{
    static float (*const fns[UMBRA_TYPE_COUNT])(const umbra_sampler *, float, float, float) = {
        sample_u8, sample_i8, sample_u16, sample_i16, sample_u32, sample_i32, sample_f32, sample_f64 };
    s->data = vol->data;
    for (int a = 0; a < 3; a++) {
        s->n[a] = vol->dims[a];
        s->hi[a] = (float)(vol->dims[a] - 1);
        s->inv_spacing[a] = (float)(1.0 / vol->spacing[a]);
    }
    s->stride[0] = 1;
    s->stride[1] = vol->dims[0];
    s->stride[2] = vol->dims[0] * vol->dims[1];
    static int (*const grads[UMBRA_TYPE_COUNT])(const umbra_sampler *, float, float, float, float *) = {
        grad_u8, grad_i8, grad_u16, grad_i16, grad_u32, grad_i32, grad_f32, grad_f64 };
    s->sample = fns[vol->type];
    s->gradient_interior = grads[vol->type];
}

void umbra_sampler_gradient(const umbra_sampler *s, float x, float y, float z, float g[3])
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
