/* demo.c -- the built-in procedural cloud: a cumulus-like union of soft
 * spheres with a flattened base, eroded by fractal value noise. Fixed
 * seed: the volume is the same on every machine. */
#include "umbra.h"

#include <stdio.h>
#include <math.h>

static uint32_t hash3(int32_t x, int32_t y, int32_t z)
{
    uint32_t h = (uint32_t)x * 0x8da6b343u ^ (uint32_t)y * 0xd8163841u ^ (uint32_t)z * 0xcb1ab31fu ^ 0x5bd1e995u;
    h ^= h >> 13; h *= 0x85ebca6bu; h ^= h >> 16; h *= 0xc2b2ae35u; h ^= h >> 15;
    return h;
}

static double lattice(int32_t x, int32_t y, int32_t z) { return hash3(x, y, z) / 4294967295.0; }

static double smooth(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }

/* Value noise in [0,1] with quintic interpolation between lattice points. */
static double value_noise(double x, double y, double z)
{
    double fx = floor(x), fy = floor(y), fz = floor(z);
    int32_t ix = (int32_t)fx, iy = (int32_t)fy, iz = (int32_t)fz;
    double u = smooth(x - fx), v = smooth(y - fy), w = smooth(z - fz);
    double c[2][2][2];
    for (int a = 0; a < 2; a++)
        for (int b = 0; b < 2; b++)
            for (int d = 0; d < 2; d++) c[a][b][d] = lattice(ix + a, iy + b, iz + d);
    double x00 = c[0][0][0] + u * (c[1][0][0] - c[0][0][0]), x10 = c[0][1][0] + u * (c[1][1][0] - c[0][1][0]);
    double x01 = c[0][0][1] + u * (c[1][0][1] - c[0][0][1]), x11 = c[0][1][1] + u * (c[1][1][1] - c[0][1][1]);
    double y0 = x00 + v * (x10 - x00), y1 = x01 + v * (x11 - x01);
    return y0 + w * (y1 - y0);
}

static double fbm(double x, double y, double z)
{
    double sum = 0, amp = 0.5, norm = 0;
    for (int o = 0; o < 5; o++) {
        sum += amp * value_noise(x, y, z);
        norm += amp;
        x = x * 2.03 + 17.1; y = y * 2.03 + 3.7; z = z * 2.03 + 9.2;
        amp *= 0.5;
    }
    return sum / norm;
}

umbra_volume *umbra_demo_cloud(int n)
{
    static const double puffs[][4] = {   /* centre x,y,z and radius, unit cube */
        {0.50, 0.50, 0.42, 0.26}, {0.30, 0.52, 0.38, 0.18}, {0.70, 0.46, 0.38, 0.19},
        {0.42, 0.40, 0.58, 0.17}, {0.60, 0.58, 0.60, 0.16}, {0.52, 0.50, 0.72, 0.12},
        {0.20, 0.45, 0.33, 0.11}, {0.80, 0.55, 0.33, 0.11},
    };
    int64_t dims[3] = {n, n, n};
    if (n < 8 || n > 1024) {
        umbra_error_set("the demo cloud size must be between 8 and 1024 voxels");
        return NULL;
    }
    umbra_volume *vol = umbra_volume_new(UMBRA_FLOAT32, dims);
    if (!vol) return NULL;
    float *d = vol->data;
    double h = 1.0 / (n - 1);
    for (int64_t k = 0; k < n; k++)
        for (int64_t j = 0; j < n; j++)
            for (int64_t i = 0; i < n; i++) {
                double x = i * h, y = j * h, z = k * h, shape = -1;
                for (size_t p = 0; p < sizeof puffs / sizeof puffs[0]; p++) {
                    double dx = x - puffs[p][0], dy = y - puffs[p][1], dz = (z - puffs[p][2]) * 1.15;
                    double s = 1 - sqrt(dx * dx + dy * dy + dz * dz) / puffs[p][3];
                    if (s > shape) shape = s;
                }
                /* A flat base, as cumulus clouds have at the condensation level. */
                double base = (z - 0.24) / 0.06;
                if (base < 1) shape -= (1 - (base < 0 ? 0 : base)) * 0.6;
                /* v below needs shape > -0.5 to be positive at all. */
                if (shape < -0.5) { d[i + n * (j + n * k)] = 0.f; continue; }
                double noise = fbm(x * 7, y * 7, z * 7);
                double v = (shape + 1.0 * (noise - 0.5)) * 2.5;
                d[i + n * (j + n * k)] = (float)(v < 0 ? 0 : v > 1 ? 1 : v);
            }
    if (umbra_volume_stats(vol)) { umbra_volume_free(vol); return NULL; }
    return vol;
}
