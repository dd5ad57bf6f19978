/* test_render.c -- the ray caster against DESIGN 2-4: the analytic slab,
 * convergence of the opacity correction, an independent reference
 * compositor, thread-count determinism and the demo. */
#include "testutil.h"
#include "base/vec3.h"
#include "base/pool.h"
#include "render/core/camera.h"
#include "render/frame/frame.h"
#include "render/skip/macrocell.h"
#include "render/skip/range_map.h"
#include "render/slice/slice.h"
#include "render/simd/table.h"
#include "render/kernels.h"


/* DESIGN 5, shadows none: a homogeneous slab of thickness L viewed head-on
 * gives (ka + kd) c (1 - e^(-sigma L)) at the centre. */
static void test_slab_none(void)
{
    umbra_volume *v = make_volume(64, 16, 64, one);
    const double a_ref = 0.1, L = 15.0, sigma = -log(1 - a_ref);
    const double c[3] = {0.8, 0.6, 0.4};
    umbra_tf *tf = constant_tf(a_ref, c[0], c[1], c[2]);
    umbra_render_options o;
    umbra_render_options_default(&o);
    o.width = o.height = 33;
    o.shadows = UMBRA_SHADOWS_NONE;
    o.shading = UMBRA_SHADING_ISOTROPIC;
    o.ambient = 0.3;
    o.diffuse = 0.6;
    const double steps[] = {1.0, 0.5, 0.3, 0.25, 0.7};
    for (size_t s = 0; s < sizeof steps / sizeof steps[0]; s++) {
        o.step = steps[s];
        umbra_image *img = render(v, tf, &o, NULL);
        const float *p = pixel(img, 16, 16);
        for (int ch = 0; ch < 3; ch++) {
            double want = (o.ambient + o.diffuse) * c[ch] * (1 - exp(-sigma * L));
            CHECK(fabs(p[ch] - want) <= 0.005 * want, "step %g channel %d: %g, want %g", o.step, ch, p[ch], want);
        }
        CHECK(fabs(p[3] - (1 - exp(-sigma * L))) < 1e-4, "step %g: alpha %g", o.step, p[3]);
        umbra_image_free(img);
    }
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

/* The opacity correction makes images converge as the step shrinks. */
static void test_step_convergence(void)
{
    umbra_volume *v = make_volume(64, 64, 64, blobs);
    umbra_tf *tf = ramp_tf(10, 90, 0.6, 0.9, 0.7, 0.5);
    umbra_render_options o;
    umbra_render_options_default(&o);
    o.width = o.height = 96;
    o.shadows = UMBRA_SHADOWS_NONE;
    o.shading = UMBRA_SHADING_PHONG;
    o.view_dir[0] = 0.3; o.view_dir[1] = 1; o.view_dir[2] = -0.2;
    o.have_view_dir = 1;
    o.step = 1;    umbra_image *i1 = render(v, tf, &o, NULL);
    o.step = 0.5;  umbra_image *i2 = render(v, tf, &o, NULL);
    o.step = 0.25; umbra_image *i4 = render(v, tf, &o, NULL);
    o.step = 0.125; umbra_image *i8 = render(v, tf, &o, NULL);
    double d12 = rel_rmse(i1, i2), d24 = rel_rmse(i2, i4), d48 = rel_rmse(i4, i8);
    printf("step convergence: |1-0.5| %.5f  |0.5-0.25| %.5f  |0.25-0.125| %.5f\n", d12, d24, d48);
    CHECK(d24 < d12 && d48 < d24, "differences must shrink: %g %g %g", d12, d24, d48);
    CHECK(d24 < 0.01, "0.5 vs 0.25 differs by %g relative RMSE", d24);
    umbra_image_free(i1); umbra_image_free(i2); umbra_image_free(i4); umbra_image_free(i8);
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

/* An independent, obvious implementation of DESIGN 1-4 for one pixel of an
 * orthographic head-on view (rays along +y): isotropic shading, no shadows.
 * Samples at segment midpoints from the entry face, the last segment cut
 * at the exit face. */
static void reference_pixel(const umbra_volume *v, const umbra_tf *tf, double x, double z, double dt,
                            double ka, double kd, double out[4])
{
    double C[3] = {0, 0, 0}, A = 0, L = (double)(v->dims[1] - 1);
    for (double a = 0; a < L - 1e-12; a += dt) {
        double b = fmin(a + dt, L), val, rgb[3], aref;
        umbra_volume_sample(v, x, 0.5 * (a + b), z, &val);
        umbra_tf_eval(tf, val, rgb, &aref);
        double alpha = 1 - pow(1 - aref, (b - a) / 1.0);
        for (int c = 0; c < 3; c++) C[c] += (1 - A) * alpha * rgb[c] * (ka + kd);
        A += (1 - A) * alpha;
        if (A >= 0.99) break;
    }
    out[0] = C[0]; out[1] = C[1]; out[2] = C[2]; out[3] = A;
}

static void test_reference_compositing(void)
{
    umbra_volume *v = make_volume(64, 64, 64, blobs);
    umbra_tf_color_point c[3] = {{0, 0.2, 0.3, 0.9}, {50, 0.9, 0.5, 0.2}, {100, 1, 1, 1}};
    umbra_tf_opacity_point op[3] = {{5, 0, 0.5, 0}, {40, 0.15, 0.5, 0}, {100, 0.5, 0.5, 0}};
    umbra_tf *tf = umbra_tf_new(c, 3, op, 3);
    umbra_render_options o;
    umbra_render_options_default(&o);
    /* Parallel scale 32 over 64 pixels: pixel centres at x = i + 0.5 - 32 + 31.5. */
    o.width = o.height = 64;
    o.parallel_scale = 32;
    o.shadows = UMBRA_SHADOWS_NONE;
    o.shading = UMBRA_SHADING_ISOTROPIC;
    o.ambient = 0.25; o.diffuse = 0.5;
    o.step = 0.5;
    umbra_image *img = render(v, tf, &o, NULL);
    double worst = 0;
    for (int py = 4; py < 64; py += 7)
        for (int px = 3; px < 64; px += 6) {
            double x = px + 0.5 - 32 + 31.5, z = 31.5 - (py + 0.5 - 32), want[4];
            reference_pixel(v, tf, x, z, 0.5, o.ambient, o.diffuse, want);
            const float *p = pixel(img, px, py);
            for (int ch = 0; ch < 4; ch++) worst = fmax(worst, fabs(p[ch] - want[ch]));
        }
    CHECK(worst < 2e-3, "renderer differs from the reference compositor by %g", worst);
    umbra_image_free(img);
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

static void test_determinism(void)
{
    umbra_volume *v = umbra_demo_cloud(48);
    umbra_tf *tf = umbra_tf_preset("cloud", v);
    umbra_render_options o;
    umbra_render_options_default(&o);
    o.width = 80; o.height = 61;
    for (int m = 0; m < 4; m++) {
        o.shadows = (umbra_shadows)m;
        o.shading = m == 2 ? UMBRA_SHADING_HYBRID : UMBRA_SHADING_PHONG;
        o.threads = 1; umbra_image *a = render(v, tf, &o, NULL);
        o.threads = 2; umbra_image *b = render(v, tf, &o, NULL);
        o.threads = 3; umbra_image *c = render(v, tf, &o, NULL);
        o.threads = 7; umbra_image *d = render(v, tf, &o, NULL);
        CHECK(images_identical(a, b) && images_identical(a, c) && images_identical(a, d),
              "%s: images differ between 1, 2, 3 and 7 threads", umbra_shadows_name(o.shadows));
        umbra_image_free(a); umbra_image_free(b); umbra_image_free(c); umbra_image_free(d);
    }
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

/* Empty-space skipping leaves every image bit-identical, for every method,
 * on a sparse scene whose TF hides most values. */
static void test_empty_skip_identical(void)
{
    umbra_volume *v = umbra_demo_cloud(56);
    umbra_tf *tf = ramp_tf(0.3, 0.9, 0.6, 1, 0.9, 0.8);
    umbra_render_options o;
    umbra_render_options_default(&o);
    o.width = 72; o.height = 64;
    o.azimuth = 25; o.elevation = 20;
    for (int persp = 0; persp < 2; persp++)
        for (int m = 0; m < 4; m++) {
            o.perspective_fov = persp ? 40 : 0;
            o.shadows = (umbra_shadows)m;
            umbra_stats fast, slow;
            const umbra_debug_options no_skip = {UMBRA_SIMD_AUTO, 1};
            umbra_image *a = render(v, tf, &o, &fast);
            umbra_image *b = render_debug(v, tf, &o, &no_skip, &slow);
            CHECK(images_identical(a, b), "%s%s: skipping empty space changed the image",
                  umbra_shadows_name(o.shadows), persp ? " (perspective)" : "");
            CHECK(fast.samples < slow.samples, "%s: skipping took %lld samples, not fewer than %lld",
                  umbra_shadows_name(o.shadows), (long long)fast.samples, (long long)slow.samples);
            umbra_image_free(a);
            umbra_image_free(b);
        }
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

/* blobs() rescaled to 0..255 with a plate on the z = 0 face, so that
 * samples lie near every border (where the AVX2 code hands lanes to the
 * scalar sampler), stored as type as a * v + b. */
static umbra_volume *blobs_typed(umbra_type type, double a, double b, int nx, int ny, int nz)
{
    int64_t dims[3] = {nx, ny, nz};
    umbra_volume *v = umbra_volume_new(type, dims);
    if (!v) { fprintf(stderr, "blobs_typed: %s\n", umbra_error()); exit(2); }
    for (int k = 0; k < nz; k++)
        for (int j = 0; j < ny; j++)
            for (int i = 0; i < nx; i++) {
                double f = 2.4 * blobs(i * 64.0 / nx, j * 64.0 / ny, k * 64.0 / nz) + (k < 2 ? 140 : 0);
                umbra_volume_set(v, i, j, k, a * floor(f > 255 ? 255 : f) + b);
            }
    umbra_volume_stats(v);
    return v;
}

/* The vector width the SIMD tests compare with the scalar code (main's
 * argument), and how many comparisons they made. */
static umbra_simd_level simd_under_test;
static int simd_compared;

/* Render with the vector width under test and with the scalar code: the
 * images and the sample counts must be the same. */
static void check_simd_same(const umbra_volume *v, const umbra_tf *tf, const umbra_render_options *opt,
                            const char *what)
{
    umbra_stats slow, fast;
    umbra_debug_options d = {UMBRA_SIMD_SCALAR, 0};
    umbra_image *ref = render_debug(v, tf, opt, &d, &slow);
    d.simd = simd_under_test;
    umbra_image *a = render_debug(v, tf, opt, &d, &fast);
    /* (a voxel type the kernels do not read runs the scalar code) */
    const char *expect = um_simd_for(v, simd_under_test) ? umbra_simd_level_name(simd_under_test) : "scalar";
    CHECK(!strcmp(fast.simd, expect), "%s: asked for %s, %s ran", what, umbra_simd_level_name(simd_under_test),
          fast.simd);
    if (strcmp(fast.simd, "scalar")) simd_compared++;
    CHECK(images_identical(a, ref) && fast.samples == slow.samples && fast.light_samples == slow.light_samples,
          "%s: the %s code's image or counts differ from the scalar code's (samples %lld / %lld, light %lld / %lld)",
          what, fast.simd, (long long)fast.samples, (long long)slow.samples, (long long)fast.light_samples,
          (long long)slow.light_samples);
    umbra_image_free(a);
    umbra_image_free(ref);
}

/* The AVX2 code (the ray caster's marcher, the slicer's batches, the
 * light grid's sweep) gives
 * the scalar code's images bit for bit, and the same sample counts: every
 * voxel type it reads (and one it leaves to the scalar code), every
 * shadow method, every shading mode, both cameras, one- and two-sided, a
 * shininess that is not a whole number, chromatic light, light from
 * behind (with white light too), blurred light, early termination at every
 * lane. */
static void test_simd_identical(void)
{
    const struct { umbra_type type; double a, b; } types[] = {
        {UMBRA_UINT8, 1, 0}, {UMBRA_INT8, 1, -128}, {UMBRA_UINT16, 250, 3}, {UMBRA_INT16, 100, -15000},
        {UMBRA_FLOAT32, 0.01, -0.7}, {UMBRA_INT32, 1000, -50000}};
    int cases = 0;
    for (size_t t = 0; t < sizeof types / sizeof types[0]; t++) {
        umbra_volume *v = blobs_typed(types[t].type, types[t].a, types[t].b, 45, 38, 33);
        umbra_tf *tf = ramp_tf(60 * types[t].a + types[t].b, 200 * types[t].a + types[t].b, 0.9, 0.9, 0.7, 0.5);
        /* every combination on 8-bit voxels; the other types share all but
         * the voxel reads, so phong and isotropic without shadows suffice */
        int full = t == 0;
        for (int m = 0; m < (full ? 4 : 1); m++)
            for (int shading = 0; shading < (full ? 4 : 2); shading++)
                for (int variant = 0; variant < 4; variant++) {
                    umbra_render_options o;
                    umbra_render_options_default(&o);
                    o.width = 61; o.height = 47;
                    o.azimuth = 20 + 40 * variant; o.elevation = 25;
                    o.shadows = (umbra_shadows)m;
                    o.shading = (umbra_shading)shading;
                    o.perspective_fov = variant == 1 ? 35 : 0;
                    o.two_sided = variant == 2;
                    o.shininess = variant == 2 ? 12.5 : 32;
                    o.chromatic = variant == 2;
                    o.light_azimuth = variant >= 2 ? 160 : 0;     /* light behind: back to front */
                    o.light_blur = variant == 1 ? 1.5 : 0;
                    o.threads = 2;
                    char what[160];
                    snprintf(what, sizeof what, "%s voxels, %s, %s, variant %d", umbra_type_name(types[t].type),
                             umbra_shadows_name(o.shadows), umbra_shading_name(o.shading), variant);
                    check_simd_same(v, tf, &o, what);
                    cases++;
                }
        umbra_tf_free(tf);
        umbra_volume_free(v);
    }
    /* Each level runs what it names, where the CPU has it. */
    {
        umbra_volume *v = blobs_typed(UMBRA_UINT8, 1, 0, 20, 20, 20);
        umbra_tf *tf = ramp_tf(60, 200, 0.9, 0.9, 0.7, 0.5);
        const char *best = umbra_simd_name();
        const struct { umbra_simd_level level; const char *expect; } runs[] = {
            {UMBRA_SIMD_AUTO, best}, {UMBRA_SIMD_SCALAR, "scalar"},
            {UMBRA_SIMD_AVX2, strcmp(best, "scalar") ? "avx2" : "scalar"}, {UMBRA_SIMD_AVX512, best}};
        for (int i = 0; i < 4; i++) {
            umbra_render_options o;
            umbra_render_options_default(&o);
            o.width = o.height = 16;
            const umbra_debug_options d = {runs[i].level, 0};
            umbra_stats st;
            umbra_image_free(render_debug(v, tf, &o, &d, &st));
            CHECK(!strcmp(st.simd, runs[i].expect), "--simd %s ran %s, not %s", umbra_simd_level_name(runs[i].level),
                  st.simd, runs[i].expect);
        }
        umbra_tf_free(tf);
        umbra_volume_free(v);
    }
    /* The light grid's sweep runs along the light's dominant axis, both
     * ways: every axis and sign, and a grid coarser than the volume; with
     * a grid on the voxels its rows read voxels by type (load_row_run). */
    const double dirs[6][3] = {{1, 0.3, 0.2}, {-1, 0.2, -0.4}, {0.3, 1, 0.1}, {-0.2, -1, 0.5}, {0.4, 0.2, 1}, {0.1, -0.3, -1}};
    for (size_t t = 0; t < sizeof types / sizeof types[0]; t++) {
        umbra_volume *v = blobs_typed(types[t].type, types[t].a, types[t].b, 45, 38, 33);
        umbra_tf *tf = ramp_tf(60 * types[t].a + types[t].b, 200 * types[t].a + types[t].b, 0.9, 0.9, 0.7, 0.5);
        for (int d = 0; d < 6; d++) {
            umbra_render_options o;
            umbra_render_options_default(&o);
            o.width = 53; o.height = 41;
            o.shadows = UMBRA_SHADOWS_LIGHTVOLUME;
            o.have_light_dir = 1;
            for (int a = 0; a < 3; a++) o.light_dir[a] = dirs[d][a];
            o.light_grid_scale = d % 2 ? 0.6 : 1;
            char what[160];
            snprintf(what, sizeof what, "%s: light grid towards (%g, %g, %g)", umbra_type_name(types[t].type), dirs[d][0],
                     dirs[d][1], dirs[d][2]);
            check_simd_same(v, tf, &o, what);
            cases++;
        }
        umbra_tf_free(tf);
        umbra_volume_free(v);
    }
    printf("simd: %d cases, the %s code against the scalar code\n", cases, umbra_simd_level_name(simd_under_test));
}

/* Views at whole quarter turns, where the trigonometry leaves components
 * of 1e-16 instead of 0 (the light buffer's range map once wrote out of
 * bounds at azimuth 180 from such a component; test_cli renders the demo
 * there): every method, the vector code against the scalar code. */
static void test_quarter_turns(void)
{
    umbra_volume *v = umbra_demo_cloud(64);
    umbra_tf *tf = umbra_tf_preset("cloud", v);
    for (int az = 0; az < 360; az += 90)
        for (int el = -30; el <= 60; el += 30)
            for (int m = 0; m < 3; m++) {
                umbra_render_options o;
                umbra_render_options_default(&o);
                o.width = 64; o.height = 48;
                o.azimuth = az; o.elevation = el;
                o.shadows = (umbra_shadows)m;
                o.threads = 2;
                char what[96];
                snprintf(what, sizeof what, "%s at azimuth %d, elevation %d", umbra_shadows_name(o.shadows), az, el);
                check_simd_same(v, tf, &o, what);
            }
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

/* The empty-space cells' min and max (folded row by row) against each
 * cell's voxels one by one, for every voxel type, shapes with partial and
 * single-voxel cells, NaN voxels (never counted) and 1 and 2 threads. */
static void test_macrocell_minmax(void)
{
    const int64_t shapes[4][3] = {{37, 21, 18}, {1, 9, 17}, {16, 1, 1}, {9, 8, 10}};
    for (int t = 0; t < UMBRA_TYPE_COUNT; t++)
        for (int sh = 0; sh < 4; sh++) {
            const int64_t *d = shapes[sh];
            umbra_volume *v = umbra_volume_new((umbra_type)t, d);
            const int64_t n = d[0] * d[1] * d[2];
            unsigned char *b = v->data;
            for (size_t i = 0; i < (size_t)n * umbra_type_size(v->type); i++) b[i] = (unsigned char)((i * 2654435761u) >> 13);
            for (int64_t i = 0; i < n; i++) {
                if (v->type == UMBRA_FLOAT32) ((float *)v->data)[i] = i % 97 == 5 ? NAN : (float)((i * 37) % 1001) - 500.f;
                if (v->type == UMBRA_FLOAT64) ((double *)v->data)[i] = (double)((i * 53) % 999) * 0.25;
            }
            um_pool *pool = um_pool_new(1 + sh % 2);
            um_macrocells *mc = um_macrocells_build(v, pool);
            int bad = 0;
            for (int64_t ck = 0; mc && ck < mc->n[2]; ck++)
                for (int64_t cj = 0; cj < mc->n[1]; cj++)
                    for (int64_t ci = 0; ci < mc->n[0]; ci++) {
                        const int64_t c[3] = {ci, cj, ck};
                        int64_t lo[3], hi[3];
                        for (int a = 0; a < 3; a++) {
                            lo[a] = c[a] << UM_CELL_SHIFT;
                            hi[a] = lo[a] + (1 << UM_CELL_SHIFT) < d[a] - 1 ? lo[a] + (1 << UM_CELL_SHIFT) : d[a] - 1;
                        }
                        float mn = INFINITY, mx = -INFINITY;
                        for (int64_t z = lo[2]; z <= hi[2]; z++)
                            for (int64_t y = lo[1]; y <= hi[1]; y++)
                                for (int64_t x = lo[0]; x <= hi[0]; x++) {
                                    const float val = (float)umbra_volume_get(v, x, y, z);
                                    if (val < mn) mn = val;
                                    if (val > mx) mx = val;
                                }
                        const float *o = mc->minmax + 2 * (ci + mc->n[0] * (cj + mc->n[1] * ck));
                        bad += o[0] != mn || o[1] != mx;
                    }
            CHECK(mc && bad == 0, "type %d, %lldx%lldx%lld: %d cells' min or max wrong", t, (long long)d[0],
                  (long long)d[1], (long long)d[2], bad);
            um_macrocells_free(mc);
            um_pool_free(pool);
            umbra_volume_free(v);
        }
}

/* The vector DDA (the slicer's ray set-up) finds exactly the scalar DDA's
 * runs of non-empty cells, bit for bit: random rays of random directions
 * (some along an axis) through a random grid of cells, starting inside
 * and outside it, more runs than a ray keeps. */
static void test_simd_walk(void)
{
    int64_t d[3] = {60, 45, 52};
    umbra_volume *v = umbra_volume_new(UMBRA_UINT8, d);
    um_macrocells mc = {.n = {8, 6, 7}};
    int64_t cells = mc.n[0] * mc.n[1] * mc.n[2];
    mc.empty = calloc((size_t)cells + 3, 1);
    srand(7);
    for (int64_t c = 0; c < cells; c++) mc.empty[c] = rand() % 3 != 0;
    int tried = 0;
    {
        const um_simd *simd = um_simd_for(v, simd_under_test);
        CHECK(simd && !strcmp(simd->name, umbra_simd_level_name(simd_under_test)), "no %s kernels to compare",
              umbra_simd_level_name(simd_under_test));
        if (!simd) return;
        enum { N = UM_BATCH, R = 4 };
        for (int trial = 0; trial < 400; trial++) {
            float step[3], b[3][N], t0[N], t1[N], ta[N * R], tb[N * R];
            int nr[N], n = 1 + trial % N;
            /* every other trial: round numbers, so that rays cross cell
             * edges and corners exactly (ties between the axes) */
            const int round = trial % 2, nice[6] = {-2, -1, 1, 2, 4, 0};
            for (int a = 0; a < 3; a++)
                step[a] = trial % 7 == a ? 0.f : round ? (float)nice[rand() % 6] * 0.5f : (float)(rand() % 2001 - 1000) / 731.f;
            for (int q = 0; q < N; q++) {
                for (int a = 0; a < 3; a++) b[a][q] = round ? (float)(rand() % 160 - 40) : (float)(rand() % 900 - 200) / 10.f;
                t0[q] = (float)(rand() % 100) / 7.f;
                t1[q] = t0[q] + (float)(rand() % 1000) / 9.f;
            }
            simd->walk_runs(&mc, step, b[0], b[1], b[2], t0, t1, n, R, ta, tb, nr);
            for (int q = 0; q < n; q++) {
                float sa[R], sb[R], base[3] = {b[0][q], b[1][q], b[2][q]};
                int ns = um_macrocell_ray_runs(&mc, base, step, t0[q], t1[q], sa, sb, R);
                int nv = um_macrocell_runs_widen(step, t0[q], t1[q], ta + q * R, tb + q * R, nr[q]);
                int same = ns == nv;
                for (int i = 0; same && i < ns; i++) same = sa[i] == ta[q * R + i] && sb[i] == tb[q * R + i];
                CHECK(same, "%s DDA, trial %d ray %d: %d runs, the scalar DDA %d", simd->name, trial, q, nv, ns);
                tried++;
            }
        }
    }
    printf("simd DDA: %d rays against the scalar DDA\n", tried);
    free(mc.empty);
    umbra_volume_free(v);
}

/* The range map (orthographic cameras' first and last non-empty cell per
 * pixel, drawn box by box, tile by tile) holds every sample that lies in
 * a non-empty cell, as the ray caster places its samples, and is as tight
 * as the DDA's range: random grids of cells, random and axis-aligned
 * views, anisotropic spacing, an offset origin, odd image sizes, pan and
 * zoom, bands and tiles of odd sizes; then grids of parallel rays of any
 * direction, pitch and origin (as light buffers are; some rays start
 * inside the volume). */
static void test_range_map(void)
{
    int64_t d[3] = {60, 45, 52};
    umbra_volume *v = umbra_volume_new(UMBRA_UINT8, d);
    const double spacing[4][3] = {{1, 1, 1}, {0.7, 1.3, 2.1}, {2, 2, 0.5}, {1, 1, 1}};
    um_macrocells mc = {0};
    for (int a = 0; a < 3; a++) {    /* as um_macrocells_build sizes the grid */
        mc.vdims[a] = d[a];
        mc.imax[a] = d[a] - 2;
        mc.n[a] = (mc.imax[a] >> UM_CELL_SHIFT) + 1;
    }
    int64_t cells = mc.n[0] * mc.n[1] * mc.n[2];
    mc.empty = calloc((size_t)cells, 1);
    um_pool *pool = um_pool_new(2);
    srand(11);
    int64_t samples = 0, loose = 0, rays = 0;
    for (int trial = 0; trial < 40; trial++) {
        const int camera = trial < 24;       /* then: grids of any direction, origin and pitch (light buffers) */
        for (int64_t c = 0; c < cells; c++) mc.empty[c] = rand() % (trial % 3 + 2) != 0;
        for (int a = 0; a < 3; a++) {
            v->spacing[a] = spacing[trial % 4][a];
            v->origin[a] = trial % 4 == 3 ? (double)(rand() % 21 - 10) : 0.0;
        }
        umbra_render_options o;
        umbra_render_options_default(&o);
        o.width = 37 + trial % 5;
        o.height = 29 + trial % 3;
        o.azimuth = rand() % 360;
        o.elevation = rand() % 180 - 90;
        if (trial % 6 == 1) { o.zoom = 1.7; o.pan[0] = 0.3; o.pan[1] = -0.2; }
        if (trial % 6 >= 3) {                /* along axes and the diagonal */
            const double dirs[3][3] = {{0, 1, 0}, {-1, 0, 0}, {1, 1, 1}}, ups[3][3] = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
            o.have_view_dir = 1;
            for (int a = 0; a < 3; a++) { o.view_dir[a] = dirs[trial % 6 - 3][a]; o.up[a] = ups[trial % 6 - 3][a]; }
        }
        um_frame fr;
        memset(&fr, 0, sizeof fr);
        fr.vol = v;
        fr.mc = &mc;
        fr.pool = pool;
        CHECK(um_camera_setup(&fr.cam, &o, v) == 0, "camera: %s", umbra_error());
        /* bands and tiles of odd sizes, that do not line up */
        um_ray_grid grid;
        um_ray_grid_camera(&fr.cam, &grid);
        if (!camera) {
            double dir[3], u[3], w[3], any[3] = {0.3, -0.8, 0.5};
            for (int a = 0; a < 3; a++) dir[a] = (double)(rand() % 2001 - 1000);
            if (trial % 4 == 0) dir[trial / 4 % 3] = 0;          /* parallel to an axis's planes */
            if (v3_normalize(dir) == 0) dir[2] = 1;
            v3_cross(dir, any, u);
            v3_normalize(u);
            if (trial % 4 == 1) {        /* the grid's x along an axis but for rounding, as at azimuth 180 */
                const int k = trial / 4 % 3;
                const double th = (rand() % 628) / 100.0;
                for (int a = 0; a < 3; a++) {
                    u[a] = a == k ? 1.0 : a == (k + 1) % 3 ? 1.2e-16 : 0.0;
                    dir[a] = a == k ? 0.0 : a == (k + 1) % 3 ? cos(th) : sin(th);
                }
            }
            v3_cross(dir, u, w);
            const double pitch = 0.4 + (rand() % 100) / 40.0, shift = rand() % 301 - 150;
            grid.width = o.width;
            grid.height = o.height;
            for (int a = 0; a < 3; a++) {
                grid.dir[a] = dir[a];
                grid.ox[a] = pitch * u[a];
                grid.oy[a] = pitch * w[a];
                grid.o[a] = v->origin[a] + 0.5 * (double)(d[a] - 1) * v->spacing[a] + shift * dir[a] -
                            0.5 * o.width * grid.ox[a] - 0.5 * o.height * grid.oy[a];
            }
        }
        um_range_map *map = um_range_map_new(fr.vol, fr.mc, &grid, 3 + trial % 5);
        CHECK(map != NULL, "range map: %s", umbra_error());
        float *range = malloc((size_t)o.width * o.height * 2 * sizeof *range), tile[2 * 9 * 11];
        const int tw = 1 + trial % 9, th = 1 + trial * 7 % 11;
        for (int ty = 0; map && ty < o.height; ty += th)
            for (int tx = 0; tx < o.width; tx += tw) {
                const int cw = tw < o.width - tx ? tw : o.width - tx, ch = th < o.height - ty ? th : o.height - ty;
                um_range_tile(map, tx, ty, cw, ch, tile);
                for (int y = 0; y < ch; y++)
                    for (int x = 0; x < cw; x++)
                        for (int e = 0; e < 2; e++)
                            range[2 * ((size_t)(ty + y) * o.width + tx + x) + e] = tile[2 * (y * cw + x) + e];
            }
        um_range_map_free(map);
        const double dt = 0.5 * fmin(v->spacing[0], fmin(v->spacing[1], v->spacing[2]));
        const float hi[3] = {(float)(d[0] - 1), (float)(d[1] - 1), (float)(d[2] - 1)};
        for (int py = 0; py < o.height; py++)
            for (int px = 0; px < o.width; px++) {
                const float *r = range + 2 * ((size_t)py * o.width + px);
                double org[3], dir[3], t0, t1;
                if (camera) {
                    um_camera_ray(&fr.cam, px + 0.5, py + 0.5, org, dir);
                } else {
                    for (int a = 0; a < 3; a++) {
                        org[a] = grid.o[a] + px * grid.ox[a] + py * grid.oy[a];
                        dir[a] = grid.dir[a];
                    }
                }
                if (!um_box_clip(v, org, dir, camera ? 0.0 : -INFINITY, &t0, &t1)) continue;
                float base[3], step[3], p0[3], dp[3];
                for (int a = 0; a < 3; a++) {      /* as cast_ray places its samples */
                    base[a] = (float)((org[a] - v->origin[a]) / v->spacing[a]);
                    step[a] = (float)(dir[a] / v->spacing[a]);
                    p0[a] = base[a] + step[a] * (float)(t0 + 0.5 * dt);
                    dp[a] = step[a] * (float)dt;
                }
                const int64_t nseg = (int64_t)ceil((t1 - t0) / dt - 1e-9);
                const float last_m = (float)(t1 - 0.5 * (t1 - (t0 + (double)(nseg - 1) * dt)));
                int bad = 0;
                for (int64_t k = 0; k < nseg && !bad; k++) {
                    const int last = k == nseg - 1;    /* the cut segment's sample sits at its midpoint */
                    float p[3];
                    for (int a = 0; a < 3; a++) {
                        float q = last ? base[a] + step[a] * last_m : p0[a] + dp[a] * (float)k;
                        p[a] = q < 0.f ? 0.f : q > hi[a] ? hi[a] : q;
                    }
                    if (um_macrocell_empty(&mc, p)) continue;
                    samples++;
                    const double t = last ? last_m : t0 + (k + 0.5) * dt;
                    bad = !(t >= r[0] && t <= r[1]);
                    CHECK(!bad, "trial %d pixel %d,%d: sample %lld (t %.6f) in a non-empty cell outside the map's %g..%g",
                          trial, px, py, (long long)k, t, r[0], r[1]);
                }
                /* As tight as the DDA's, but for rays that graze a cell
                 * within the boxes' widening (1/64 voxel). */
                float ta, tb;
                rays++;
                if (um_macrocell_ray_range(&mc, base, step, (float)t0, (float)t1, &ta, &tb)) {
                    const float m = um_macrocell_margin(step);
                    const float ra = fmaxf(r[0], (float)t0), rb = fminf(r[1], (float)t1);  /* as cast_ray clamps */
                    loose += ra < ta - 1e-3f * m || rb > tb + 1e-3f * m;
                } else {
                    loose += r[0] <= r[1];
                }
            }
        free(range);
    }
    CHECK(samples > 100000, "range map: only %lld samples in non-empty cells tried", (long long)samples);
    CHECK(loose * 50 < rays, "range map: %lld of %lld rays have wider ranges than the DDA's", (long long)loose,
          (long long)rays);
    printf("range map: %lld samples in non-empty cells, all inside; %lld of %lld rays wider than the DDA's\n",
           (long long)samples, (long long)loose, (long long)rays);
    um_pool_free(pool);
    free(mc.empty);
    umbra_volume_free(v);
}

/* One renderer reused across frames (it keeps its work arrays) gives the
 * images of fresh renderers, for every method, also after a bigger frame
 * and with the camera and threads changing in between. */
static void test_renderer_reuse(void)
{
    umbra_volume *v = umbra_demo_cloud(40);
    umbra_tf *tf = umbra_tf_preset("cloud", v);
    umbra_renderer *r = umbra_renderer_new();
    const int sizes[4][2] = {{64, 48}, {96, 80}, {64, 48}, {33, 70}};
    for (int m = 0; m < 4; m++)
        for (int f = 0; f < 4; f++) {
            umbra_render_options o;
            umbra_render_options_default(&o);
            o.shadows = (umbra_shadows)m;
            o.width = sizes[f][0];
            o.height = sizes[f][1];
            o.azimuth = 30 * f;
            o.threads = 1 + f % 3;
            umbra_image *fresh = render(v, tf, &o, NULL), *img = umbra_image_new(o.width, o.height);
            CHECK(img && umbra_render(r, v, tf, &o, img, NULL) == 0 && images_identical(fresh, img),
                  "%s, frame %d: a reused renderer's image differs from a fresh one's",
                  umbra_shadows_name(o.shadows), f);
            umbra_image_free(fresh);
            umbra_image_free(img);
        }
    umbra_renderer_free(r);
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

/* The default half-angle light buffer stops at 1.5 texels per voxel: for a
 * small volume in a big image it takes far fewer light samples than a
 * buffer of the image's size, for an image that differs little. */
static void test_light_buffer_default(void)
{
    umbra_volume *v = umbra_demo_cloud(32);
    umbra_tf *tf = umbra_tf_preset("cloud", v);
    umbra_render_options o;
    umbra_render_options_default(&o);
    o.width = o.height = 256;
    umbra_stats capped, full;
    umbra_image *a = render(v, tf, &o, &capped);
    o.light_buffer = 256;
    umbra_image *b = render(v, tf, &o, &full);
    CHECK(capped.light_samples * 4 < full.light_samples,
          "default light buffer: %lld light samples, not under a quarter of the image-sized buffer's %lld",
          (long long)capped.light_samples, (long long)full.light_samples);
    double e = rel_rmse(a, b);
    CHECK(e < 0.01, "default light buffer: image differs by %.4f from the image-sized buffer's", e);
    printf("light buffer default: %lld vs %lld light samples, images %.3f%% apart\n",
           (long long)capped.light_samples, (long long)full.light_samples, 100 * e);
    umbra_image_free(a);
    umbra_image_free(b);
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

static void test_demo(void)
{
    umbra_volume *v = umbra_demo_cloud(64);
    CHECK(v && v->min >= 0 && v->max <= 1 && v->max > 0.5 && v->mean > 0.005 && v->mean < 0.5,
          "demo cloud values: %g..%g mean %g", v->min, v->max, v->mean);
    umbra_tf *tf = umbra_tf_preset("cloud", v);
    umbra_render_options o;
    umbra_render_options_default(&o);
    o.width = o.height = 64;
    o.shading = UMBRA_SHADING_ISOTROPIC;
    umbra_stats st;
    umbra_image *img = render(v, tf, &o, &st);
    int covered = 0;
    double lo = 1e9, hi = -1e9;
    for (int i = 0; i < 64 * 64; i++)
        if (img->rgba[4 * i + 3] > 0.5) {
            covered++;
            lo = fmin(lo, img->rgba[4 * i]);
            hi = fmax(hi, img->rgba[4 * i]);
        }
    CHECK(covered > 64 * 64 / 20, "the demo covers only %d pixels", covered);
    /* Lit tops and shadowed undersides: a real spread of brightness. */
    CHECK(hi - lo > 0.25, "demo brightness spread %g..%g", lo, hi);
    CHECK(st.samples > 0 && st.rays > 0, "stats count samples and rays");
    umbra_image_free(img);
    umbra_tf_free(tf);
    umbra_volume_free(v);
}

/* um_camera_row_hits against a test of every pixel: the same first and
 * last pixel per row, and every pixel between them hits (the interval the
 * renderers count), for views at random angles, zooms, pans and image
 * sizes, along axes and diagonals (edges on pixel centres), boxes of
 * uneven spacing, off the origin, and one voxel thin. */
static void test_row_hits(void)
{
    const int64_t dims[4][3] = {{60, 45, 52}, {1, 30, 20}, {40, 1, 1}, {2, 2, 2}};
    srand(5);
    int64_t rows = 0, hits = 0, bad = 0;
    for (int trial = 0; trial < 240; trial++) {
        umbra_volume *v = umbra_volume_new(UMBRA_UINT8, dims[trial % 4]);
        for (int a = 0; a < 3; a++) {
            v->spacing[a] = trial % 3 ? 0.25 + (rand() % 100) / 40.0 : 1.0;
            v->origin[a] = trial % 5 == 0 ? (double)(rand() % 41 - 20) : 0.0;
        }
        umbra_render_options o;
        umbra_render_options_default(&o);
        o.width = 16 + rand() % 90;
        o.height = 16 + rand() % 70;
        o.azimuth = trial % 8 < 2 ? 90.0 * (rand() % 4) : rand() % 3600 / 10.0;     /* quarter turns: edges on pixel centres */
        o.elevation = trial % 8 < 2 ? 0.0 : rand() % 1800 / 10.0 - 90;
        if (trial % 7 == 3) o.elevation = 90;
        if (trial % 4 == 1) { o.zoom = 0.5 + rand() % 40 / 10.0; o.pan[0] = rand() % 21 / 10.0 - 1; o.pan[1] = rand() % 21 / 10.0 - 1; }
        um_camera cam;
        CHECK(um_camera_setup(&cam, &o, v) == 0, "camera: %s", umbra_error());
        for (int y = 0; y < o.height; y++) {
            int xa, xb, first = -1, last = -2, gap = 0;
            um_camera_row_hits(&cam, v, y, &xa, &xb);
            for (int x = 0; x < o.width; x++) {
                double org[3], dir[3], t0, t1;
                um_camera_ray(&cam, x + 0.5, y + 0.5, org, dir);
                if (!um_box_clip(v, org, dir, 0.0, &t0, &t1)) { gap |= first >= 0; continue; }
                if (first < 0) first = x;
                else if (gap) gap = 2;               /* a hit after a miss after a hit */
                last = x;
            }
            rows++;
            hits += last - first + 1 > 0 ? last - first + 1 : 0;
            const int same = first < 0 ? xa > xb : xa == first && xb == last;
            if ((!same || gap == 2) && bad++ < 5)
                fprintf(stderr, "  trial %d row %d: [%d, %d], each pixel [%d, %d]%s\n", trial, y, xa, xb, first, last,
                        gap == 2 ? ", not an interval" : "");
        }
        umbra_volume_free(v);
    }
    CHECK(bad == 0, "row hits are the pixels whose rays meet the box: %lld of %lld rows differ", (long long)bad,
          (long long)rows);
    CHECK(hits > rows, "the views hit the box (%lld pixels in %lld rows)", (long long)hits, (long long)rows);
    printf("row hits: %lld rows, %lld pixels that meet the box, all as a test of each finds them\n", (long long)rows,
           (long long)hits);
}

/* test_render: everything but the vector code's equality.
 * test_render --simd avx2|avx512: the vector code of that width against
 * the scalar code; exits 77 (CTest's skip) where this CPU or build cannot
 * run that width, so that a width never compared is never a pass. */
int main(int argc, char **argv)
{
    if (argc == 3 && !strcmp(argv[1], "--simd")) {
        if (umbra_simd_level_parse(argv[2], &simd_under_test) || simd_under_test < UMBRA_SIMD_AVX2) {
            fprintf(stderr, "test_render: --simd takes avx2 or avx512\n");
            return 2;
        }
        const char *best = umbra_simd_name();
        if (!strcmp(best, "scalar") || (simd_under_test == UMBRA_SIMD_AVX512 && strcmp(best, "avx512"))) {
            printf("test_render: SKIPPED: this CPU (or build) runs no %s code (its best: %s), so it is not compared\n",
                   argv[2], best);
            return 77;
        }
        test_simd_identical();
        test_simd_walk();
        test_quarter_turns();
        printf("test_render: compared the %s code with the scalar code in %d renders (and the scalar code with itself\n"
               "for the voxel types those kernels leave to it)\n", argv[2], simd_compared);
        return check_finish("test_render --simd");
    }
    test_slab_none();
    test_step_convergence();
    test_reference_compositing();
    test_determinism();
    test_empty_skip_identical();
    test_renderer_reuse();
    test_macrocell_minmax();
    test_range_map();
    test_row_hits();
    test_light_buffer_default();
    test_demo();
    return check_finish("test_render");
}
