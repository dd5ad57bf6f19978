/* test_sampling.c -- trilinear interpolation and gradients (DESIGN 1),
 * for the public double-precision sampler and the renderers' float one. */
#include "testutil.h"
#include "render/core/sampler.h"

#include <pthread.h>
#include <stdlib.h>

static uint64_t rng = 0x9e3779b97f4a7c15ull;
static double rnd(void)
{
    rng ^= rng << 13; rng ^= rng >> 7; rng ^= rng << 17;
    return (double)(rng >> 11) / 9007199254740992.0;
}

/* The 8-term formula of DESIGN 1 in double precision. */
static double eight_term(const umbra_volume *v, double x, double y, double z)
{
    int64_t i = (int64_t)floor(x), j = (int64_t)floor(y), k = (int64_t)floor(z);
    if (i > v->dims[0] - 2) i = v->dims[0] - 2;
    if (j > v->dims[1] - 2) j = v->dims[1] - 2;
    if (k > v->dims[2] - 2) k = v->dims[2] - 2;
    double fx = x - i, fy = y - j, fz = z - k;
#define G(a, b, c) umbra_volume_get(v, i + a, j + b, k + c)
    return (1 - fx) * (1 - fy) * (1 - fz) * G(0, 0, 0) + (1 - fx) * (1 - fy) * fz * G(0, 0, 1)
         + (1 - fx) * fy * (1 - fz) * G(0, 1, 0) + (1 - fx) * fy * fz * G(0, 1, 1)
         + fx * (1 - fy) * (1 - fz) * G(1, 0, 0) + fx * (1 - fy) * fz * G(1, 0, 1)
         + fx * fy * (1 - fz) * G(1, 1, 0) + fx * fy * fz * G(1, 1, 1);
#undef G
}

static double random_field(double x, double y, double z) { (void)x; (void)y; (void)z; return rnd() * 200 - 100; }
static double linear_field(double x, double y, double z) { return 0.5 * x - 1.25 * y + 2.0 * z + 3.0; }

static void test_random_points(void)
{
    umbra_volume *v = make_volume(17, 13, 11, random_field);
    um_sampler s;
    um_sampler_init(&s, v);
    double worst = 0, worst_float = 0;
    for (int n = 0; n < 10000; n++) {
        double x = rnd() * 16, y = rnd() * 12, z = rnd() * 10, got;
        double want = eight_term(v, x, y, z);
        CHECK(umbra_volume_sample(v, x, y, z, &got), "inside point (%g,%g,%g) reported outside", x, y, z);
        /* Relative to the field's scale: values are in [-100, 100]. */
        double err = fabs(got - want) / fmax(fabs(want), 1.0);
        /* The float sampler's error is set by float positions (1e-6 voxel
         * at x=16 times slopes up to 200 per voxel): measure it against
         * the field's range of 200. */
        double errf = fabs(s.sample(&s, (float)x, (float)y, (float)z) - want) / 200.0;
        if (err > worst) worst = err;
        if (errf > worst_float) worst_float = errf;
    }
    CHECK(worst <= 1e-6, "public sampler: max relative error %g over 10000 points", worst);
    CHECK(worst_float <= 1e-5, "renderer sampler: max relative error %g over 10000 points", worst_float);

    /* Corner values are reproduced exactly. */
    int bad = 0;
    for (int k = 0; k < 11; k++)
        for (int j = 0; j < 13; j++)
            for (int i = 0; i < 17; i++) {
                double got;
                umbra_volume_sample(v, i, j, k, &got);
                if (got != umbra_volume_get(v, i, j, k)) bad++;
                if (s.sample(&s, (float)i, (float)j, (float)k) != (float)umbra_volume_get(v, i, j, k)) bad++;
            }
    CHECK(bad == 0, "%d voxel centres not reproduced exactly", bad);

    /* Outside on any axis: nothing. */
    double out;
    const double outside[][3] = {{-1e-9, 1, 1}, {16.0000001, 1, 1}, {1, -0.5, 1}, {1, 12.5, 1},
                                 {1, 1, -3}, {1, 1, 10.01}, {NAN, 1, 1}};
    for (size_t p = 0; p < sizeof outside / sizeof outside[0]; p++)
        CHECK(!umbra_volume_sample(v, outside[p][0], outside[p][1], outside[p][2], &out),
              "point (%g,%g,%g) should be outside", outside[p][0], outside[p][1], outside[p][2]);
    CHECK(umbra_volume_sample(v, 16, 12, 10, &out) && out == umbra_volume_get(v, 16, 12, 10),
          "the far corner is inside and exact");
    umbra_volume_free(v);
}

static void test_linear_exact(void)
{
    umbra_volume *v = make_volume(9, 8, 7, linear_field);
    double worst = 0, worst_grad = 0;
    for (int n = 0; n < 2000; n++) {
        double x = rnd() * 8, y = rnd() * 7, z = rnd() * 6, got, g[3];
        umbra_volume_sample(v, x, y, z, &got);
        worst = fmax(worst, fabs(got - linear_field(x, y, z)));
        umbra_volume_gradient(v, x, y, z, g);
        worst_grad = fmax(worst_grad, fabs(g[0] - 0.5) + fabs(g[1] + 1.25) + fabs(g[2] - 2.0));
    }
    CHECK(worst < 1e-12, "linear function not reproduced: error %g", worst);
    /* Central (one-sided at the borders) differences are exact for linear fields. */
    CHECK(worst_grad < 1e-9, "gradient of a linear field wrong by %g", worst_grad);
    umbra_volume_free(v);
}

/* The renderers' float gradient (fast interior path and clamped border
 * path) against the public double one, on an anisotropic random volume. */
static void test_gradients(void)
{
    umbra_volume *v = make_volume(12, 9, 10, random_field);
    v->spacing[0] = 0.5; v->spacing[1] = 2; v->spacing[2] = 1.5;
    um_sampler s;
    um_sampler_init(&s, v);
    double worst = 0;
    for (int n = 0; n < 5000; n++) {
        /* Half the points near the faces, where the clamped path runs. */
        double x = n % 2 ? rnd() * 11 : (rnd() < 0.5 ? rnd() * 1.2 : 11 - rnd() * 1.2);
        double y = rnd() * 8, z = rnd() * 9, want[3];
        float got[3];
        umbra_volume_gradient(v, x, y, z, want);
        um_sampler_gradient(&s, (float)x, (float)y, (float)z, got);
        for (int a = 0; a < 3; a++) worst = fmax(worst, fabs(got[a] - want[a]) / 400.0);
    }
    CHECK(worst < 1e-5, "float gradient differs from the double one by %g of the range per voxel", worst);
    umbra_volume_free(v);
}

static void test_types(void)
{
    /* Every type keeps its native storage and samples the same values. */
    for (int t = 0; t < UMBRA_TYPE_COUNT; t++) {
        int64_t dims[3] = {3, 3, 3};
        umbra_volume *v = umbra_volume_new((umbra_type)t, dims);
        CHECK(v != NULL, "cannot make a %s volume", umbra_type_name((umbra_type)t));
        if (!v) continue;
        CHECK(umbra_volume_bytes(v) == 27 * umbra_type_size((umbra_type)t), "%s: bytes", umbra_type_name((umbra_type)t));
        for (int i = 0; i < 27; i++) umbra_volume_set(v, i % 3, (i / 3) % 3, i / 9, i + 1);
        double got;
        umbra_volume_sample(v, 0.5, 0, 0, &got);
        CHECK(fabs(got - 1.5) < 1e-12, "%s: midpoint %g", umbra_type_name((umbra_type)t), got);
        umbra_type back;
        CHECK(umbra_type_parse(umbra_type_name((umbra_type)t), &back) == 0 && back == (umbra_type)t, "type name round trip");
        umbra_volume_free(v);
    }
    int64_t zero[3] = {0, 4, 4}, huge[3] = {1ll << 40, 1ll << 40, 1ll << 40};
    CHECK(umbra_volume_new(UMBRA_UINT8, zero) == NULL, "a zero dimension must be refused");
    CHECK(umbra_volume_new(UMBRA_FLOAT64, huge) == NULL, "an overflowing size must be refused");
    CHECK(strstr(umbra_error(), "too large") != NULL, "overflow message: %s", umbra_error());
}

static void test_stats(void)
{
    int64_t dims[3] = {100, 10, 10};
    umbra_volume *v = umbra_volume_new(UMBRA_UINT16, dims);
    for (int k = 0; k < 10; k++)
        for (int j = 0; j < 10; j++)
            for (int i = 0; i < 100; i++) umbra_volume_set(v, i, j, k, i);
    umbra_volume_stats(v);
    CHECK(v->min == 0 && v->max == 99, "range %g..%g", v->min, v->max);
    CHECK(fabs(v->mean - 49.5) < 1e-12, "mean %g", v->mean);
    CHECK(v->p01 == 0 && v->p99 == 98, "percentiles %g %g", v->p01, v->p99);
    umbra_volume_free(v);
}

/* The loader's statistics on the threads it is given (umbra render
 * --threads N): the calls to pthread_create are counted by the linker's
 * --wrap (tests/core.cmake). The histogram takes a thread per 4 M voxels
 * of an 8-bit volume, so this one's 10.5 M could use two. */
static int threads_created;
int __real_pthread_create(pthread_t *t, const pthread_attr_t *a, void *(*fn)(void *), void *arg);
int __wrap_pthread_create(pthread_t *t, const pthread_attr_t *a, void *(*fn)(void *), void *arg)
{
    threads_created++;
    return __real_pthread_create(t, a, fn, arg);
}

static void test_stats_threads(void)
{
    enum { NX = 256, NY = 256, NZ = 160 };
    char path[] = "/tmp/umbra-stats-XXXXXX";
    int fd = mkstemp(path);
    CHECK(fd >= 0, "mkstemp");
    if (fd < 0) return;
    unsigned char *d = malloc((size_t)NX * NY * NZ);
    for (size_t i = 0; i < (size_t)NX * NY * NZ; i++) d[i] = (unsigned char)(rnd() * rnd() * 256);
    FILE *f = fdopen(fd, "wb");
    CHECK(f && fwrite(d, 1, (size_t)NX * NY * NZ, f) == (size_t)NX * NY * NZ && fclose(f) == 0, "write %s", path);
    free(d);
    double stats[3][5] = {{0}};
    const int threads[3] = {1, 2, 0}, created[3] = {0, 1, umbra_cpu_count() > 1 ? 1 : 0};
    for (int t = 0; t < 3; t++) {
        umbra_load_options lo;
        umbra_load_options_default(&lo);
        lo.raw = 1;
        lo.raw_dims[0] = NX; lo.raw_dims[1] = NY; lo.raw_dims[2] = NZ;
        lo.threads = threads[t];
        threads_created = 0;
        umbra_volume *v = umbra_volume_load(path, &lo);
        CHECK(v != NULL, "load %s: %s", path, umbra_error());
        if (!v) continue;
        CHECK(threads_created == created[t], "threads %d: the statistics started %d threads, not %d", threads[t],
              threads_created, created[t]);
        double *s = stats[t];
        s[0] = v->min; s[1] = v->max; s[2] = v->mean; s[3] = v->p01; s[4] = v->p99;
        if (t) CHECK(!memcmp(s, stats[0], sizeof stats[0]), "threads %d: other statistics than on one", threads[t]);
        umbra_volume_free(v);
    }
    remove(path);
}

int main(void)
{
    test_random_points();
    test_linear_exact();
    test_gradients();
    test_types();
    test_stats();
    test_stats_threads();
    return check_finish("test_sampling");
}
