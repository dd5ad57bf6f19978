/* test_project_fast.c -- the projections' fast paths (issue 23) against
 * brute force over the same points, bit for bit: MIP and MinIP visiting
 * blocks and cells by their extreme (with and without the TF's
 * transparent window, with neighbours' hints good, bad and absent) equal
 * the maximum (minimum) over every point of the line; the average that
 * skips cells of zeros equals the sum over every point. Noisy volumes of
 * three voxel types and odd sizes (partial cells and blocks), rays from
 * every direction, axis-aligned and nearly so among them, several view
 * steps; each with the scalar sampler and every vector kernel this CPU
 * runs. Bundles of parallel rays sharing one walk (project_bundle.h)
 * likewise, ray by ray: rays through a box's edges, rays that leave the
 * box early or miss it, a ray not parallel to the others (each then walks
 * alone). Lines along each axis that keep their other coordinates (the
 * vector kernels' axis paths), chunk by chunk against the scalar code.
 *
 * test_project_fast --simd avx2|avx512: the projections' images and
 * sample counts with that width's kernels against the scalar code's
 * (skipped, exit 77, where the CPU cannot run it). */
#include "check.h"
#include "base/pool.h"
#include "base/sys.h"
#include "render/kernels.h"
#include "render/ray/project_bundle.h"
#include "render/ray/project_line.h"
#include "render/skip/macrocell.h"
#include "umbra.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static uint64_t rng = 0x9E3779B97F4A7C15ull;
static double uniform(void)
{
    rng = rng * 6364136223846793005ull + 1442695040888963407ull;
    return (double)(rng >> 11) / 9007199254740992.0;
}

/* Smooth blobs over noise, with a slab of zeros (cells the average skips
 * and the MIP's window hides), as type t: v = 0 .. 250. */
static umbra_volume *noisy(umbra_type t, int nx, int ny, int nz)
{
    const int64_t dims[3] = {nx, ny, nz};
    umbra_volume *v = umbra_volume_new(t, dims);
    const double c[3][4] = {{0.3, 0.4, 0.5, 0.18}, {0.7, 0.6, 0.3, 0.12}, {0.5, 0.8, 0.75, 0.1}};
    for (int k = 0; k < nz; k++)
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) {
                double x = (double)i / nx, y = (double)j / ny, z = (double)k / nz, f = 0;
                for (int b = 0; b < 3; b++) {
                    const double r2 = (x - c[b][0]) * (x - c[b][0]) + (y - c[b][1]) * (y - c[b][1]) +
                                      (z - c[b][2]) * (z - c[b][2]);
                    f += 200 * exp(-r2 / (c[b][3] * c[b][3]));
                }
                f += 40 * uniform();
                if (f > 250) f = 250;
                if (z > 0.8 || (x < 0.15 && y < 0.3)) f = 0;          /* zeros */
                umbra_volume_set(v, i, j, k, t == UMBRA_FLOAT32 ? f : floor(f));
            }
    umbra_volume_stats(v);
    return v;
}

/* A random unit direction: one in five along an axis, one in five nearly
 * so (a component of 1e-3 .. 1e-6). */
static void random_direction(double dir[3])
{
    double n = 0;
    const double kind = uniform();
    for (int a = 0; a < 3; a++) dir[a] = 2 * uniform() - 1;
    if (kind < 0.4) {
        const int ax = (int)(3 * uniform()) % 3;
        for (int a = 0; a < 3; a++)
            if (a != ax) dir[a] = kind < 0.2 ? 0 : dir[a] * pow(10, -3 - 3 * uniform());
    }
    for (int a = 0; a < 3; a++) n += dir[a] * dir[a];
    n = sqrt(n);
    for (int a = 0; a < 3; a++) dir[a] /= n;
}

/* A ray towards a random point of the box (index space, spacing 1), from
 * a random direction (random_direction); 0 when it misses. */
static int random_ray(const umbra_volume *v, float base[3], float step[3], double *t0, double *t1)
{
    double dir[3], org[3];
    random_direction(dir);
    for (int a = 0; a < 3; a++) {
        org[a] = uniform() * (double)(v->dims[a] - 1) - 200 * dir[a];
    }
    double lo = -INFINITY, hi = INFINITY;
    for (int a = 0; a < 3; a++) {
        if (dir[a] == 0) {
            if (org[a] < 0 || org[a] > v->dims[a] - 1) return 0;
            continue;
        }
        double ta = (0 - org[a]) / dir[a], tb = ((double)(v->dims[a] - 1) - org[a]) / dir[a];
        if (ta > tb) { const double x = ta; ta = tb; tb = x; }
        lo = ta > lo ? ta : lo;
        hi = tb < hi ? tb : hi;
    }
    if (!(hi > lo)) return 0;
    /* sometimes a part of the ray only, as clipping planes make it */
    if (uniform() < 0.3) lo += (hi - lo) * 0.5 * uniform();
    if (uniform() < 0.3) hi -= (hi - lo) * 0.5 * uniform();
    for (int a = 0; a < 3; a++) {
        base[a] = (float)org[a];
        step[a] = (float)dir[a];
    }
    *t0 = lo;
    *t1 = hi;
    return 1;
}

static int same_float(float a, float b) { return !memcmp(&a, &b, sizeof a); }
static int same_double(double a, double b) { return !memcmp(&a, &b, sizeof a); }

/* The samplers compared: the scalar code and the kernels this CPU runs. */
typedef struct { const char *name; um_line_values_fn fn; um_line_extreme_fn ext; } sampler_under_test;

static int samplers(const umbra_volume *v, sampler_under_test *out)
{
    int n = 0;
    out[n++] = (sampler_under_test){"scalar", um_line_values_scalar, um_line_extreme_scalar};
    const umbra_simd_level levels[2] = {UMBRA_SIMD_AVX2, UMBRA_SIMD_AVX512};
    for (int i = 0; i < 2; i++) {
        const um_simd *k = um_simd_for(v, levels[i]);
        if (k && !strcmp(k->name, umbra_simd_level_name(levels[i]))) out[n++] = (sampler_under_test){k->name, k->line_values, k->line_extreme};
    }
    return n;
}

/* What the line tests share: a noisy volume, its cells and coarse level,
 * a sampler and the samplers under test. */
typedef struct {
    umbra_volume *v;
    um_pool *pool;
    um_macrocells *mc;
    um_coarse_cells cc;
    um_sampler s;
    sampler_under_test sut[3];
    int ns;
} lines_fixture;

static void fixture_open(lines_fixture *f, umbra_type type, int nx, int ny, int nz)
{
    f->v = noisy(type, nx, ny, nz);
    f->pool = um_pool_new(1);
    f->mc = um_macrocells_build(f->v, f->pool);
    f->cc.minmax = malloc((size_t)um_coarse_count(f->mc, f->cc.n) * 2 * sizeof(float));
    um_coarse_build(f->mc, &f->cc);
    um_sampler_init(&f->s, f->v);
    f->ns = samplers(f->v, f->sut);
}

static void fixture_close(lines_fixture *f)
{
    free(f->cc.minmax);
    um_macrocells_free(f->mc);
    um_pool_free(f->pool);
    umbra_volume_free(f->v);
}

/* A ramp rising along +x, walked along x (and slightly obliquely) at a
 * fine step, without a hint: every cell of the block holding the maximum
 * beats the bound at the block's start, so the walk samples the block's
 * cells as one stretch of more points than a chunk (UM_LINE_CHUNK), across
 * cells and chunks; MIP must find the last point's value there and skip
 * every other block, MinIP the first point's, both bit for bit as brute
 * force, every sampler taking the same points. */
static void test_ramp(void)
{
    const int64_t dims[3] = {129, 12, 10};
    umbra_volume *v = umbra_volume_new(UMBRA_FLOAT32, dims);
    for (int k = 0; k < dims[2]; k++)
        for (int j = 0; j < dims[1]; j++)
            for (int i = 0; i < dims[0]; i++) umbra_volume_set(v, i, j, k, 3.0 * i + 0.25 * j + 0.125 * k);
    umbra_volume_stats(v);
    um_pool *pool = um_pool_new(1);
    um_macrocells *mc = um_macrocells_build(v, pool);
    um_coarse_cells cc;
    cc.minmax = malloc((size_t)um_coarse_count(mc, cc.n) * 2 * sizeof(float));
    um_coarse_build(mc, &cc);
    um_sampler s;
    um_sampler_init(&s, v);
    um_line_run *runs = malloc((size_t)um_line_run_cap(mc) * sizeof *runs);
    sampler_under_test sut[3];
    const int ns = samplers(v, sut);
    int bad = 0, cases = 0;
    const float slopes[3] = {0.f, 0.01f, -0.02f};
    for (int o = 0; o < 3; o++)
        for (int sg = 0; sg < 2; sg++) {
            const float sign = sg ? -1.f : 1.f;
            const float base[3] = {-5.f, 5.3f, 4.6f}, step[3] = {1.f, slopes[o], 0.5f * slopes[o]};
            um_line l;
            um_line_planes(base, step, 5.0, 133.0, 0.125, &l);
            const float want = um_line_extreme_brute(&s, &l, sign, -INFINITY);
            int64_t taken0 = -1;
            for (int k = 0; k < ns; k++) {
                um_extreme_ctx x = {&s, mc, &cc, UMBRA_FLOAT32, sut[k].fn, sut[k].ext, -INFINITY};
                int64_t arg, taken;
                const float got = um_line_extreme(&x, &l, sign, -1, runs, &arg, &taken);
                const int64_t want_arg = sg ? l.m0 : l.m1;   /* the ramp's ends */
                const int64_t block = 32 * 8;                /* a block's points at step 1/8 */
                cases++;
                if (!same_float(got, want) || arg != want_arg || taken > block + 1 || (k && taken != taken0)) {
                    if (bad++ < 5)
                        fprintf(stderr, "  %s %s slope %g: %.9g at %lld, %lld taken; brute force %.9g at %lld\n",
                                sut[k].name, sg ? "MinIP" : "MIP", slopes[o], got, (long long)arg, (long long)taken,
                                want, (long long)want_arg);
                }
                if (!k) taken0 = taken;
            }
        }
    CHECK(bad == 0, "ramp: %d of %d walks differ from brute force or took other points", bad, cases);
    printf("ramp: %d walks sample the extreme's block alone and equal brute force\n", cases);
    free(runs);
    free(cc.minmax);
    um_macrocells_free(mc);
    um_pool_free(pool);
    umbra_volume_free(v);
}

/* Lines along each axis whose other coordinates stay fixed (a view along
 * an axis: the vector kernels then take each layer's rows once, ray by
 * ray, line_extreme_axis in project_simd.h), at fixed coordinates on and
 * next to every face (where lanes go to the scalar sampler) and inside,
 * with the other slopes 0, or too small to move a point, or just large
 * enough to; their points run past both faces along the main axis (the
 * clamped points at the faces), forwards (the axis kernels) or, one in
 * four, backwards (the general kernel), as the average's segments may.
 * Every chunk of 1 .. UM_LINE_CHUNK points from anywhere on the line, with
 * an incoming best below, inside or above its values, gives each kernel's
 * extreme and argmax, and its values, equal to the scalar code's bit for
 * bit. */
static void test_axis_lines(umbra_type type, int nx, int ny, int nz, int trials)
{
    lines_fixture f;
    fixture_open(&f, type, nx, ny, nz);
    const double steps[6] = {0.5, 1, 0.3, 0.25, 1.0 / 3, 0.125};
    const float slopes[4] = {0.f, 1e-9f, -1e-9f, 3e-4f};
    int bad = 0, chunks = 0;
    for (int t = 0; t < trials; t++) {
        const int ax = t % 3;
        um_line l;
        const double h = steps[(t / 3) % 6];
        const int back = uniform() < 0.25;
        for (int a = 0; a < 3; a++) {
            const float hi = f.s.hi[a];
            const float spots[10] = {0.f, 0.25f, 1.f, 1.5f, hi - 2.f, hi - 1.f, hi - 0.75f, hi - 0.5f, hi,
                                     (float)(uniform() * hi)};
            l.p0[a] = a == ax ? (back ? hi : 0.f) : spots[(int)(10 * uniform()) % 10];
            l.d[a] = a == ax ? (float)(back ? -h : h) : slopes[(int)(4 * uniform()) % 4];
            l.inv_d[a] = l.d[a] != 0.f ? 1.0 / l.d[a] : 0.0;
        }
        l.m0 = (int64_t)floor(-3 / h);
        l.m1 = (int64_t)ceil((f.s.hi[ax] + 3) / h);
        for (int c = 0; c < 8; c++) {
            const int n = 1 + (int)(uniform() * UM_LINE_CHUNK) % UM_LINE_CHUNK;
            const int64_t m = l.m0 + (int64_t)(uniform() * (double)(l.m1 - l.m0 - n + 2));
            float want_v[UM_LINE_CHUNK], got_v[UM_LINE_CHUNK];
            um_line_values_scalar(&f.s, type, &l, m, n, want_v);
            for (int k = 1; k < f.ns; k++) {
                f.sut[k].fn(&f.s, type, &l, m, n, got_v);
                chunks++;
                if (memcmp(got_v, want_v, (size_t)n * sizeof(float)) && bad++ < 5)
                    fprintf(stderr, "  %s axis %d p0 %g %g %g d %g %g %g, %d points from %lld: values differ\n",
                            f.sut[k].name, ax, l.p0[0], l.p0[1], l.p0[2], l.d[0], l.d[1], l.d[2], n, (long long)m);
            }
            for (int sg = 0; sg < 2; sg++) {
                const float sign = sg ? -1.f : 1.f;
                const double u = uniform();
                const float best0 = u < 0.3 ? -INFINITY : (float)(sign * 250 * uniform());
                int64_t want_arg = -1;
                const float want = um_line_extreme_scalar(&f.s, type, &l, m, n, sign, best0, &want_arg);
                for (int k = 1; k < f.ns; k++) {
                    int64_t arg = -1;
                    const float got = f.sut[k].ext(&f.s, type, &l, m, n, sign, best0, &arg);
                    chunks++;
                    if (!same_float(got, want) || arg != want_arg) {
                        if (bad++ < 5)
                            fprintf(stderr, "  %s axis %d p0 %g %g %g d %g %g %g, %d points from %lld: %.9g at %lld, "
                                    "scalar %.9g at %lld\n", f.sut[k].name, ax, l.p0[0], l.p0[1], l.p0[2], l.d[0],
                                    l.d[1], l.d[2], n, (long long)m, got, (long long)arg, want, (long long)want_arg);
                    }
                }
            }
        }
    }
    CHECK(bad == 0, "%s axis lines: %d of %d chunks differ from the scalar code", umbra_type_name(type), bad, chunks);
    printf("%s %dx%dx%d: %d chunks of axis lines equal the scalar code with %d kernel%s\n", umbra_type_name(type), nx,
           ny, nz, chunks, f.ns - 1, f.ns == 2 ? "" : "s");
    fixture_close(&f);
}

static void test_lines(umbra_type type, int nx, int ny, int nz, int trials)
{
    lines_fixture f;
    fixture_open(&f, type, nx, ny, nz);
    um_line_run *runs = malloc((size_t)um_line_run_cap(f.mc) * sizeof *runs);
    const double steps[5] = {0.5, 1, 0.3, 0.25, 0.7};
    int rays = 0, bad = 0, bad_avg = 0, bad_count = 0, saved = 0;
    for (int t = 0; t < trials; t++) {
        float base[3], step[3];
        double t0, t1;
        if (!random_ray(f.v, base, step, &t0, &t1)) continue;
        rays++;
        const double vs = steps[t % 5];
        um_line l;
        um_line_planes(base, step, t0, t1, vs, &l);
        for (int sg = 0; sg < 2; sg++) {
            const float sign = sg ? -1.f : 1.f;
            const double u = uniform();
            const float floor_key = u < 0.4 ? -INFINITY : (float)(sign * 250 * uniform());
            const double hu = uniform();
            const int64_t hint = hu < 0.3 ? -1 : (int64_t)(l.m0 - 3 + (l.m1 - l.m0 + 7) * uniform());
            const float want = um_line_extreme_brute(&f.s, &l, sign, floor_key);
            int64_t taken0 = -1, arg0 = -2;
            for (int k = 0; k < f.ns; k++) {
                um_extreme_ctx x = {&f.s, f.mc, &f.cc, type, f.sut[k].fn, f.sut[k].ext, floor_key};
                int64_t arg, taken;
                const float got = um_line_extreme(&x, &l, sign, hint, runs, &arg, &taken);
                if (!same_float(got, want)) {
                    if (bad++ < 5)
                        fprintf(stderr, "  %s %s ray %d: %.9g, brute force %.9g\n", f.sut[k].name, sg ? "MinIP" : "MIP", t,
                                got, want);
                }
                if (k == 0) { taken0 = taken; arg0 = arg; saved += taken < l.m1 - l.m0 + 1; }
                else bad_count += taken != taken0 || arg != arg0;
            }
        }
        /* the average over the view step's lattice */
        int64_t nseg = (int64_t)ceil((t1 - t0) / vs - 1e-9);
        if (nseg < 1) nseg = 1;
        um_line_segments(base, step, t0, vs, nseg, &l);
        float q[3];
        const double tq = 0.5 * (t0 + (double)(nseg - 1) * vs + t1);
        for (int a = 0; a < 3; a++) {
            const float p = base[a] + step[a] * (float)tq;
            q[a] = p < 0.f ? 0.f : p > f.s.hi[a] ? f.s.hi[a] : p;
        }
        const double want = um_line_average_brute(&f.s, &l, t0, t1, vs, nseg, q);
        for (int k = 0; k < f.ns; k++) {
            um_extreme_ctx x = {&f.s, f.mc, &f.cc, type, f.sut[k].fn, f.sut[k].ext, -INFINITY};
            int64_t taken;
            const double got = um_line_average(&x, &l, t0, t1, vs, nseg, q, runs, &taken);
            if (!same_double(got, want)) {
                if (bad_avg++ < 5) fprintf(stderr, "  %s average ray %d: %.17g, brute force %.17g\n", f.sut[k].name, t, got, want);
            }
        }
    }
    CHECK(rays > trials / 2 && bad == 0 && bad_avg == 0,
          "%s %dx%dx%d: of %d rays, %d extremes and %d means differ from brute force", umbra_type_name(type), nx, ny,
          nz, rays, bad, bad_avg);
    CHECK(bad_count == 0, "%s: %d rays took other samples with a vector kernel than with the scalar code",
          umbra_type_name(type), bad_count);
    CHECK(saved > rays / 2, "%s: only %d of %d rays skipped any point", umbra_type_name(type), saved, rays);
    printf("%s %dx%dx%d: %d rays, MIP, MinIP and average equal brute force with %d sampler%s (", umbra_type_name(type),
           nx, ny, nz, rays, f.ns, f.ns > 1 ? "s" : "");
    for (int k = 0; k < f.ns; k++) printf("%s%s", k ? ", " : "", f.sut[k].name);
    printf(")\n");
    free(runs);
    fixture_close(&f);
}

/* Bundles of parallel rays (one walk, project_bundle.h) against brute
 * force ray by ray: n = 1 .. 16 rays on a grid across a random direction
 * (one in five along an axis, one in five nearly so), spaced 0.1 to 4
 * voxels (so that a bundle spans one cell or several), each clipped to
 * the box on its own (rays through the box's edges leave early or miss
 * it), some cut shorter still as clipping planes cut them; hints good,
 * bad and absent; with and without a transparent window; sometimes one
 * ray tilted off the others (then each ray walks alone). Each ray's value
 * equals brute force bit for bit, with every sampler taking the same
 * points and finding the same argmax. */
static void test_bundles(umbra_type type, int nx, int ny, int nz, int trials)
{
    lines_fixture f;
    fixture_open(&f, type, nx, ny, nz);
    um_line_run *runs = malloc((size_t)um_bundle_run_cap(f.mc) * sizeof *runs);
    const double steps[4] = {0.5, 1, 0.3, 0.25};
    int bundles = 0, rays = 0, bad = 0, bad_count = 0, partial = 0, empty = 0, saved = 0;
    for (int t = 0; t < trials; t++) {
        double dir[3], n = 0, e1[3], e2[3];
        random_direction(dir);
        /* two directions across the rays */
        const int ax = fabs(dir[0]) < fabs(dir[1]) ? (fabs(dir[0]) < fabs(dir[2]) ? 0 : 2) : (fabs(dir[1]) < fabs(dir[2]) ? 1 : 2);
        double u[3] = {0, 0, 0};
        u[ax] = 1;
        e1[0] = dir[1] * u[2] - dir[2] * u[1]; e1[1] = dir[2] * u[0] - dir[0] * u[2]; e1[2] = dir[0] * u[1] - dir[1] * u[0];
        n = sqrt(e1[0] * e1[0] + e1[1] * e1[1] + e1[2] * e1[2]);
        for (int a = 0; a < 3; a++) e1[a] /= n;
        e2[0] = dir[1] * e1[2] - dir[2] * e1[1]; e2[1] = dir[2] * e1[0] - dir[0] * e1[2]; e2[2] = dir[0] * e1[1] - dir[1] * e1[0];
        const int bw = 1 + (int)(4 * uniform()) % 4, bh = 1 + (int)(4 * uniform()) % 4;
        const double spacing = 0.1 + 3.9 * uniform() * uniform(), vs = steps[t % 4];
        double centre[3];
        for (int a = 0; a < 3; a++) centre[a] = (uniform() * 1.2 - 0.1) * (double)(f.v->dims[a] - 1) - 300 * dir[a];
        const int tilt = uniform() < 0.1 ? (int)(bw * bh * uniform()) : -1;
        um_bundle_ray r[UM_BUNDLE_MAX];
        int nr = 0;
        for (int j = 0; j < bh; j++)
            for (int i = 0; i < bw; i++) {
                float base[3], step[3];
                for (int a = 0; a < 3; a++) {
                    base[a] = (float)(centre[a] + spacing * ((i - 1.5) * e1[a] + (j - 1.5) * e2[a]));
                    step[a] = (float)dir[a];
                }
                if (nr == tilt) step[(ax + 1) % 3] += 0.01f;
                /* the box, ray by ray, in double as the renderer clips */
                double lo = -INFINITY, hi = INFINITY;
                int miss = 0;
                for (int a = 0; a < 3; a++) {
                    if (step[a] == 0.f) {
                        if (base[a] < 0 || base[a] > f.v->dims[a] - 1) miss = 1;
                        continue;
                    }
                    double ta = (0 - base[a]) / (double)step[a], tb = ((double)(f.v->dims[a] - 1) - base[a]) / (double)step[a];
                    if (ta > tb) { const double x = ta; ta = tb; tb = x; }
                    lo = ta > lo ? ta : lo;
                    hi = tb < hi ? tb : hi;
                }
                if (!miss && hi > lo && uniform() < 0.2) hi -= (hi - lo) * 0.7 * uniform();
                if (miss || !(hi > lo)) {
                    r[nr].l.m0 = 0;
                    r[nr].l.m1 = -1;
                } else {
                    um_line_planes(base, step, lo, hi, vs, &r[nr].l);
                }
                nr++;
            }
        for (int sg = 0; sg < 2; sg++) {
            const float sign = sg ? -1.f : 1.f;
            const float floor_key = uniform() < 0.4 ? -INFINITY : (float)(sign * 250 * uniform());
            float want[UM_BUNDLE_MAX];
            int64_t hint[UM_BUNDLE_MAX], total = 0;
            for (int k = 0; k < nr; k++) {
                const um_line *l = &r[k].l;
                want[k] = um_line_extreme_brute(&f.s, l, sign, floor_key);
                const double hu = uniform();
                hint[k] = hu < 0.3 || l->m1 < l->m0 ? -1 : (int64_t)(l->m0 - 3 + (l->m1 - l->m0 + 7) * uniform());
                empty += l->m1 < l->m0;
                partial += k && l->m1 >= l->m0 && r[0].l.m1 >= r[0].l.m0 && l->m1 != r[0].l.m1;
                total += l->m1 >= l->m0 ? l->m1 - l->m0 + 1 : 0;
            }
            int64_t taken0[UM_BUNDLE_MAX], arg0[UM_BUNDLE_MAX], took = 0;
            for (int q = 0; q < f.ns; q++) {
                um_extreme_ctx x = {&f.s, f.mc, &f.cc, type, f.sut[q].fn, f.sut[q].ext, floor_key};
                for (int k = 0; k < nr; k++) r[k].hint = hint[k];
                um_bundle_extreme(&x, r, nr, sign, runs);
                for (int k = 0; k < nr; k++) {
                    if (!same_float(r[k].best, want[k]) && bad++ < 5)
                        fprintf(stderr, "  %s %s bundle %d ray %d of %dx%d: %.9g, brute force %.9g\n", f.sut[q].name,
                                sg ? "MinIP" : "MIP", t, k, bw, bh, r[k].best, want[k]);
                    if (!q) { taken0[k] = r[k].taken; arg0[k] = r[k].arg; took += r[k].taken; }
                    else bad_count += r[k].taken != taken0[k] || r[k].arg != arg0[k];
                }
            }
            saved += took < total;
            rays += nr;
        }
        bundles++;
    }
    CHECK(bad == 0, "%s: of %d rays in %d bundles, %d differ from brute force", umbra_type_name(type), rays, bundles, bad);
    CHECK(bad_count == 0, "%s: %d bundle rays took other samples with a vector kernel than with the scalar code",
          umbra_type_name(type), bad_count);
    CHECK(partial > 0 && empty > 0, "%s: no bundle with rays that end apart (%d) or miss the box (%d)",
          umbra_type_name(type), partial, empty);
    CHECK(saved > bundles / 2, "%s: only %d of %d bundle walks skipped any point", umbra_type_name(type), saved,
          2 * bundles);
    printf("%s %dx%dx%d: %d bundles (%d rays; %d end apart from the first, %d miss the box) equal brute force ray "
           "by ray\n", umbra_type_name(type), nx, ny, nz, bundles, rays, partial, empty);
    free(runs);
    fixture_close(&f);
}

/* Whole images: the renderer's projections (range map, blocks, cells,
 * hints, kernels) against the same renderer sampling every point of every
 * ray (umbra_debug_options.no_empty_skip), bit for bit, for each mode,
 * with a TF that hides low values, one that hides high values and one
 * that hides none, orthographic along an axis, oblique, perspective (one
 * ray at a time) and cut by a clipping plane (bundles whose rays end at
 * the plane), at sizes that leave partial tiles and bundles (83 x 71: 3
 * and 7 pixels over; 49 x 33: a tile of one pixel); and fewer samples. */
static void test_images_brute(void)
{
    const umbra_mode modes[3] = {UMBRA_MODE_MIP, UMBRA_MODE_MINIP, UMBRA_MODE_AVERAGE};
    umbra_tf_color_point c[2] = {{0, 0.1, 0.2, 0.3}, {250, 1, 0.9, 0.8}};
    umbra_tf_opacity_point win[3][3] = {{{0, 0, 0.5, 0}, {60, 0, 0.5, 0}, {250, 1, 0.5, 0}},
                                        {{0, 1, 0.5, 0}, {150, 0, 0.5, 0}, {250, 0, 0.5, 0}},
                                        {{0, 0.5, 0.5, 0}, {120, 1, 0.5, 0}, {250, 0.7, 0.5, 0}}};
    umbra_volume *v = noisy(UMBRA_UINT8, 57, 43, 61);
    const int sizes[2][2] = {{83, 71}, {49, 33}};
    int compared = 0, bad = 0, fewer = 0;
    for (int w = 0; w < 6; w++) {
        umbra_tf *tf = umbra_tf_new(c, 2, win[w % 3], 3);
        for (int m = 0; m < 3; m++)
            for (int view = 0; view < 4; view++) {
                umbra_render_options opt;
                umbra_render_options_default(&opt);
                opt.width = sizes[w / 3][0];
                opt.height = sizes[w / 3][1];
                opt.mode = modes[m];
                opt.shadows = UMBRA_SHADOWS_NONE;
                opt.azimuth = view == 0 ? 0 : 17 + 50 * view;
                opt.elevation = view == 0 ? 0 : -20 + 15 * view;
                opt.perspective_fov = view == 2 ? 40 : 0;
                opt.step = view == 3 ? 0.3 : 0.5;
                if (view == 3) {
                    opt.nclip = 1;
                    opt.clip[0][0] = 1; opt.clip[0][1] = 0.3; opt.clip[0][2] = 0.2; opt.clip[0][3] = 30;
                }
                opt.threads = 2;
                umbra_stats st[2];
                umbra_image *img[2];
                for (int k = 0; k < 2; k++) {
                    umbra_debug_options d = {UMBRA_SIMD_AUTO, k};
                    umbra_renderer *r = umbra_renderer_new();
                    img[k] = umbra_image_new(opt.width, opt.height);
                    CHECK(umbra_renderer_set_debug(r, &d) == 0 && umbra_render(r, v, tf, &opt, img[k], &st[k]) == 0,
                          "%s", umbra_error());
                    umbra_renderer_free(r);
                }
                const int same = !memcmp(img[0]->rgba, img[1]->rgba, sizeof(float) * 4 * (size_t)opt.width * opt.height);
                if (!same && bad++ < 5)
                    fprintf(stderr, "  %s, TF %d, %dx%d, view %d: the image differs from brute force\n",
                            umbra_mode_name(modes[m]), w % 3, opt.width, opt.height, view);
                fewer += st[0].samples < st[1].samples;
                compared++;
                umbra_image_free(img[0]);
                umbra_image_free(img[1]);
            }
        umbra_tf_free(tf);
    }
    umbra_volume_free(v);
    CHECK(bad == 0, "%d of %d projection images differ from brute force", bad, compared);
    CHECK(fewer == compared, "only %d of %d projections took fewer samples than brute force", fewer, compared);
    printf("projections: %d images equal brute force, each with fewer samples\n", compared);
}

/* The projections' images and sample counts with the kernels of `level`
 * against the scalar code's. */
static int test_images(umbra_simd_level level)
{
    const umbra_type types[3] = {UMBRA_UINT8, UMBRA_INT16, UMBRA_FLOAT32};
    const umbra_mode modes[3] = {UMBRA_MODE_MIP, UMBRA_MODE_MINIP, UMBRA_MODE_AVERAGE};
    umbra_tf_color_point c[2] = {{0, 0.1, 0.2, 0.3}, {250, 1, 0.9, 0.8}};
    umbra_tf_opacity_point o[3] = {{0, 0, 0.5, 0}, {60, 0, 0.5, 0}, {250, 1, 0.5, 0}};
    umbra_tf *tf = umbra_tf_new(c, 2, o, 3);
    int compared = 0;
    for (int t = 0; t < 3; t++) {
        umbra_volume *v = noisy(types[t], 45, 38, 33);
        for (int m = 0; m < 3; m++)
            for (int view = 0; view < 3; view++) {
                umbra_render_options opt;
                umbra_render_options_default(&opt);
                opt.width = 61;
                opt.height = 47;
                opt.mode = modes[m];
                opt.shadows = UMBRA_SHADOWS_NONE;
                opt.azimuth = view == 0 ? 0 : 20 + 40 * view;
                opt.elevation = view == 0 ? 0 : 25;
                opt.perspective_fov = view == 2 ? 35 : 0;
                opt.threads = 2;
                umbra_stats st[2];
                umbra_image *img[2];
                for (int k = 0; k < 2; k++) {
                    umbra_debug_options d = {k ? level : UMBRA_SIMD_SCALAR, 0};
                    umbra_renderer *r = umbra_renderer_new();
                    img[k] = umbra_image_new(opt.width, opt.height);
                    CHECK(umbra_renderer_set_debug(r, &d) == 0 && umbra_render(r, v, tf, &opt, img[k], &st[k]) == 0,
                          "%s", umbra_error());
                    umbra_renderer_free(r);
                }
                const char *expect = um_simd_for(v, level) ? umbra_simd_level_name(level) : "scalar";
                CHECK(!strcmp(st[1].simd, expect), "asked for %s, %s ran", umbra_simd_level_name(level), st[1].simd);
                CHECK(!memcmp(img[0]->rgba, img[1]->rgba, sizeof(float) * 4 * (size_t)opt.width * opt.height) &&
                          st[0].samples == st[1].samples,
                      "%s %s view %d: the %s image or samples (%lld) differ from the scalar code's (%lld)",
                      umbra_type_name(types[t]), umbra_mode_name(modes[m]), view, st[1].simd,
                      (long long)st[1].samples, (long long)st[0].samples);
                compared += strcmp(st[1].simd, "scalar") != 0;
                umbra_image_free(img[0]);
                umbra_image_free(img[1]);
            }
        umbra_volume_free(v);
    }
    umbra_tf_free(tf);
    printf("projections: %d images of the %s code equal the scalar code's\n", compared, umbra_simd_level_name(level));
    return compared;
}

int main(int argc, char **argv)
{
    if (argc == 3 && !strcmp(argv[1], "--simd")) {
        umbra_simd_level level;
        if (umbra_simd_level_parse(argv[2], &level) || level < UMBRA_SIMD_AVX2) {
            fprintf(stderr, "test_project_fast: --simd takes avx2 or avx512\n");
            return 2;
        }
        const char *best = umbra_simd_name();
        if (!strcmp(best, "scalar") || (level == UMBRA_SIMD_AVX512 && strcmp(best, "avx512"))) {
            printf("test_project_fast --simd %s: skipped, this CPU runs %s\n", argv[2], best);
            return 77;
        }
        CHECK(test_images(level) > 0, "no image compared with the %s code", argv[2]);
        return check_finish("test_project_fast --simd");
    }
    test_ramp();
    test_axis_lines(UMBRA_UINT8, 37, 29, 45, 3000);
    test_axis_lines(UMBRA_UINT16, 21, 70, 19, 1500);
    test_axis_lines(UMBRA_INT16, 70, 41, 66, 1500);
    test_axis_lines(UMBRA_FLOAT32, 33, 64, 20, 1500);
    test_lines(UMBRA_UINT8, 37, 29, 45, 3000);
    test_lines(UMBRA_INT16, 70, 41, 66, 1500);
    test_lines(UMBRA_FLOAT32, 33, 64, 20, 1500);
    test_bundles(UMBRA_UINT8, 37, 29, 45, 1500);
    test_bundles(UMBRA_INT16, 70, 41, 66, 700);
    test_bundles(UMBRA_FLOAT32, 33, 64, 20, 700);
    test_images_brute();
    return check_finish("test_project_fast");
}
