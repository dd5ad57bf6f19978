/* brick_layout.c -- would bricks make the vector kernels' volume reads
 * faster? (issue 4: "a cache-friendly volume layout (bricks) if it
 * measures faster"). An experiment, not part of umbra: it needs AVX-512F.
 *
 * It replays the ray caster's read pattern -- B1's orthographic camera,
 * 512^2 pixels in 16x16 tiles, rounds of 16 consecutive samples of a ray
 * (step 0.5), and per round the 12 row gathers of a sample and its
 * gradient, 32 bits each (the voxels x-1 .. x+2 of a row) -- on two
 * layouts of the same uint8 volume:
 *   - linear, x fastest (umbra's);
 *   - bricks of 8^3 voxels, each stored with an apron (1 voxel below, 2
 *     above) so that every gather's 4 bytes and every neighbouring row
 *     stay inside one brick: 11^3 bytes per brick, 2.6x the volume.
 * Without an apron a gather at a brick's edge would cross into the next
 * brick, so each row would need a gather per voxel (4x as many).
 *
 *   build/bench/um_brick_layout [N] [volume.raw]
 *
 * N: the volume's size (default 256; a pseudo-random volume unless a raw
 * N^3 uint8 file is given, e.g. B1's from `umbra_bench --dump DIR`).
 * Prints ns per round for each layout, three times, alternating. */
#include <immintrin.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

enum { B = 8, A = B + 3 };

static double now_ns(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return t.tv_sec * 1e9 + t.tv_nsec;
}

typedef struct {
    int n, nb;                 /* voxels and bricks per axis */
    const uint8_t *linear, *bricks;
} layouts;

static uint8_t *make_bricks(const uint8_t *v, int n, int nb)
{
    uint8_t *out = malloc((size_t)nb * nb * nb * A * A * A);
    if (!out) return NULL;
    for (int bz = 0; bz < nb; bz++)
        for (int by = 0; by < nb; by++)
            for (int bx = 0; bx < nb; bx++) {
                uint8_t *d = out + (size_t)(bx + nb * (by + nb * bz)) * A * A * A;
                for (int z = 0; z < A; z++)
                    for (int y = 0; y < A; y++)
                        for (int x = 0; x < A; x++) {
                            int g[3] = {bx * B + x - 1, by * B + y - 1, bz * B + z - 1};
                            for (int a = 0; a < 3; a++) g[a] = g[a] < 0 ? 0 : g[a] >= n ? n - 1 : g[a];
                            d[(z * A + y) * A + x] = v[g[0] + (size_t)n * (g[1] + (size_t)n * g[2])];
                        }
            }
    return out;
}

/* The rows (dy, dz) of a sample's 8 voxels and its gradient's 24 more. */
static const int rows[12][2] = {{0, 0}, {1, 0}, {0, 1},  {1, 1},  {-1, 0}, {2, 0},
                                {-1, 1}, {2, 1}, {0, -1}, {0, 2}, {1, -1}, {1, 2}};

static __m512i replay(const layouts *L, int bricked, long *rounds)
{
    const int n = L->n, width = 512;
    const float dir[3] = {0, 0.8660254f, -0.5f}, up[3] = {0, 0.5f, 0.8660254f};
    const float px = 2 * 0.8660254f * n / width, c = 0.5f * n;
    float o0[3], ox[3] = {px, 0, 0}, oy[3];
    for (int a = 0; a < 3; a++) {
        oy[a] = -up[a] * px;
        o0[a] = c - dir[a] * n - 0.5f * width * (ox[a] + oy[a]);
    }
    const __m512 iota = _mm512_setr_ps(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    __m512i acc = _mm512_setzero_si512();
    for (int ty = 0; ty < width; ty += 16)
        for (int tx = 0; tx < width; tx += 16)
            for (int y = ty; y < ty + 16; y++)
                for (int x = tx; x < tx + 16; x++) {
                    float o[3], t0 = -1e30f, t1 = 1e30f;
                    for (int a = 0; a < 3; a++) {
                        o[a] = o0[a] + x * ox[a] + y * oy[a];
                        if (dir[a] == 0.f) {
                            if (o[a] < 1 || o[a] > n - 3) t1 = -1e30f;
                            continue;
                        }
                        float lo = (1 - o[a]) / dir[a], hi = (n - 3 - o[a]) / dir[a];
                        if (lo > hi) { float t = lo; lo = hi; hi = t; }
                        if (lo > t0) t0 = lo;
                        if (hi < t1) t1 = hi;
                    }
                    if (!(t0 < t1)) continue;
                    int ns = (int)((t1 - t0) / 0.5f);
                    if (ns > 64) ns = 64;           /* B1's rays stop early */
                    for (int k = 0; k + 16 <= ns; k += 16) {
                        __m512 t = _mm512_add_ps(_mm512_set1_ps(t0),
                                                 _mm512_mul_ps(_mm512_add_ps(iota, _mm512_set1_ps((float)k)), _mm512_set1_ps(0.5f)));
                        __m512i i = _mm512_cvttps_epi32(_mm512_add_ps(_mm512_set1_ps(o[0]), _mm512_mul_ps(t, _mm512_set1_ps(dir[0]))));
                        __m512i j = _mm512_cvttps_epi32(_mm512_add_ps(_mm512_set1_ps(o[1]), _mm512_mul_ps(t, _mm512_set1_ps(dir[1]))));
                        __m512i l = _mm512_cvttps_epi32(_mm512_add_ps(_mm512_set1_ps(o[2]), _mm512_mul_ps(t, _mm512_set1_ps(dir[2]))));
                        __m512i base;
                        int sy, sz;
                        const uint8_t *mem;
                        if (!bricked) {
                            base = _mm512_add_epi32(i, _mm512_add_epi32(_mm512_mullo_epi32(j, _mm512_set1_epi32(n)),
                                                                        _mm512_mullo_epi32(l, _mm512_set1_epi32(n * n))));
                            sy = n; sz = n * n; mem = L->linear;
                        } else {
                            const __m512i nb = _mm512_set1_epi32(L->nb), m7 = _mm512_set1_epi32(7), one = _mm512_set1_epi32(1);
                            __m512i b = _mm512_add_epi32(_mm512_srli_epi32(i, 3),
                                                         _mm512_mullo_epi32(nb, _mm512_add_epi32(_mm512_srli_epi32(j, 3),
                                                                                                 _mm512_mullo_epi32(nb, _mm512_srli_epi32(l, 3)))));
                            __m512i lx = _mm512_add_epi32(_mm512_and_si512(i, m7), one);
                            __m512i ly = _mm512_add_epi32(_mm512_and_si512(j, m7), one);
                            __m512i lz = _mm512_add_epi32(_mm512_and_si512(l, m7), one);
                            __m512i loc = _mm512_add_epi32(lx, _mm512_add_epi32(_mm512_mullo_epi32(ly, _mm512_set1_epi32(A)),
                                                                                _mm512_mullo_epi32(lz, _mm512_set1_epi32(A * A))));
                            base = _mm512_add_epi32(_mm512_mullo_epi32(b, _mm512_set1_epi32(A * A * A)), loc);
                            sy = A; sz = A * A; mem = L->bricks;
                        }
                        for (int r = 0; r < 12; r++) {
                            __m512i at = _mm512_add_epi32(base, _mm512_set1_epi32(rows[r][0] * sy + rows[r][1] * sz - 1));
                            acc = _mm512_add_epi32(acc, _mm512_i32gather_epi32(at, (const void *)mem, 1));
                        }
                        (*rounds)++;
                    }
                }
    return acc;
}

int main(int argc, char **argv)
{
    if (!__builtin_cpu_supports("avx512f")) {
        fprintf(stderr, "umbra_brick_layout: this CPU has no AVX-512F\n");
        return 1;
    }
    layouts L = {.n = argc > 1 ? atoi(argv[1]) : 256};
    if (L.n < 16 || L.n > 1024 || L.n % B) {
        fprintf(stderr, "umbra_brick_layout: N must be a multiple of 8 in 16..1024\n");
        return 1;
    }
    L.nb = L.n / B;
    const size_t voxels = (size_t)L.n * L.n * L.n;
    uint8_t *v = malloc(voxels);
    if (!v) { fprintf(stderr, "umbra_brick_layout: out of memory\n"); return 1; }
    if (argc > 2) {
        FILE *f = fopen(argv[2], "rb");
        if (!f || fread(v, 1, voxels, f) != voxels) {
            fprintf(stderr, "umbra_brick_layout: %s: cannot read %zu bytes\n", argv[2], voxels);
            return 1;
        }
        fclose(f);
    } else {
        for (size_t q = 0; q < voxels; q++) v[q] = (uint8_t)((q * 2654435761u) >> 24);
    }
    L.linear = v;
    if (!(L.bricks = make_bricks(v, L.n, L.nb))) { fprintf(stderr, "umbra_brick_layout: out of memory\n"); return 1; }
    printf("N %d: linear %.1f MiB, bricks of 8^3 with apron %.1f MiB\n", L.n, voxels / 1048576.0,
           (double)L.nb * L.nb * L.nb * A * A * A / 1048576.0);
    for (int rep = 0; rep < 3; rep++)
        for (int bricked = 0; bricked < 2; bricked++) {
            long rounds = 0;
            double t = now_ns();
            __m512i s = replay(&L, bricked, &rounds);
            t = now_ns() - t;
            int out[16];
            _mm512_storeu_si512(out, s);
            printf("  %s %7.2f ns per round (%ld rounds, %.1f ms)%s\n", bricked ? "bricks" : "linear", t / rounds,
                   rounds, t / 1e6, out[0] == 12345 ? " " : "");
        }
    free((void *)L.bricks);
    free(v);
    return 0;
}
