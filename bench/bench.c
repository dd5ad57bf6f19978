/* bench.c -- umbra's benchmark suite (see bench/README.md).
 *
 * Every input is generated in memory (fixed seed, nothing read from disk
 * except the optional real dataset of B4). Each timed row is one warm-up
 * render followed by N timed renders; the table gives the median and the
 * minimum wall time, the sample throughput from umbra_stats
 * ((samples + light_samples) / median time) and the peak resident set of
 * the scene (VmHWM, reset before every scene through /proc/self/clear_refs
 * where the kernel allows it, else the process's lifetime ru_maxrss).
 *
 * Timings are not tests: nothing here fails because something is slow. The
 * exit status is non-zero only when a render fails outright.
 *
 * The roofline microbenchmark uses the library's internal samplers
 * (src/render.h), the exact functions the renderers call: the scalar one
 * per sample and, where the CPU has them, the vector kernels.
 *
 * The cli scene runs the umbra program itself, a process per render, on
 * B1's scene written to a temporary folder: what one `umbra render` costs
 * from start to PNG. */
#define _DEFAULT_SOURCE        /* wait4: a child's CPU time */
#include "base/vec3.h"
#include "render/core/camera.h"
#include "render/core/sampler.h"
#include "render/simd/table.h"
#include "roofline.h"
#include "render/kernels.h"
#include "umbra.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <errno.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

#ifndef UMBRA_SHARED_DATA
#define UMBRA_SHARED_DATA "../shared/data"
#endif
#ifndef UMBRA_BENCH_BUILD
#define UMBRA_BENCH_BUILD "unknown"
#endif
#ifndef UMBRA_BENCH_TOOL
#define UMBRA_BENCH_TOOL "umbra"         /* the umbra program (CMake gives its path) */
#endif

enum { MAX_THREAD_COUNTS = 8, MAX_RUNS = 1000 };
#define BENCH_ELEVATION 30.0           /* camera elevation of every scene, degrees */

/* ------------------------------------------------------------ options */

typedef struct {
    int runs;
    int width, height;
    int n;                        /* base volume side (256; 128 with --quick) */
    int quick;
    int nthreads;                 /* thread counts to run the scalable scenes at */
    int threads[MAX_THREAD_COUNTS];
    int max_threads;
    char scenes[256];             /* comma-separated, or "all" */
    const char *data_dir;
} bench_options;

static int scene_wanted(const bench_options *o, const char *name)
{
    if (!strcmp(o->scenes, "all")) return 1;
    size_t len = strlen(name);
    for (const char *p = o->scenes; *p;) {
        const char *e = strchr(p, ',');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        if (n == len && !strncmp(p, name, n)) return 1;
        if (!e) break;
        p = e + 1;
    }
    return 0;
}

/* -------------------------------------------------------------- timing */

static double now_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec * 1e3 + (double)ts.tv_nsec * 1e-6;
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static double median_of(const double *v, int n)
{
    double tmp[MAX_RUNS + 64];
    if (n <= 0) return 0;
    memcpy(tmp, v, (size_t)n * sizeof *v);
    qsort(tmp, (size_t)n, sizeof *tmp, cmp_double);
    return n % 2 ? tmp[n / 2] : 0.5 * (tmp[n / 2 - 1] + tmp[n / 2]);
}

static double min_of(const double *v, int n)
{
    double m = n > 0 ? v[0] : 0;
    for (int i = 1; i < n; i++) if (v[i] < m) m = v[i];
    return m;
}

/* CPU time of the process (all threads), ms. */
static double cpu_ms(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) * 1e3 +
           (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-3;
}

/* The timed regions of one row: wall and CPU time, so the table can say
 * how much of the threads' time the process actually got (a shared machine
 * steals cores; idle workers waiting at a barrier also lower it). */
static struct { double wall, cpu, t0, c0; } meter;
static void meter_reset(void) { meter.wall = meter.cpu = 0; }
static void timed_begin(void) { meter.c0 = cpu_ms(); meter.t0 = now_ms(); }
static double timed_end(void)
{
    double dt = now_ms() - meter.t0;
    meter.wall += dt;
    meter.cpu += cpu_ms() - meter.c0;
    return dt;
}

/* -------------------------------------------------------------- memory */

static int hwm_resettable = -1;   /* unknown until the first reset */

static long status_kb(const char *key)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    long v = -1;
    size_t kl = strlen(key);
    if (!f) return -1;
    while (fgets(line, sizeof line, f))
        if (!strncmp(line, key, kl) && line[kl] == ':') { v = strtol(line + kl + 1, NULL, 10); break; }
    fclose(f);
    return v;
}

/* Start a new peak-RSS measurement (Linux: "5" > clear_refs resets VmHWM). */
static void peak_reset(void)
{
    FILE *f = fopen("/proc/self/clear_refs", "w");
    int ok = 0;
    if (f) {
        ok = fputs("5", f) >= 0;
        ok = (fclose(f) == 0) && ok;
    }
    if (hwm_resettable < 0) hwm_resettable = ok;
}

/* Peak RSS in MiB since the last reset (or of the process). */
static double peak_rss_mb(void)
{
    long kb = status_kb("VmHWM");
    if (kb < 0) {
        struct rusage ru;
        getrusage(RUSAGE_SELF, &ru);
        kb = ru.ru_maxrss;           /* kB on Linux */
    }
    return (double)kb / 1024.0;
}

static double rss_mb(void) { long kb = status_kb("VmRSS"); return kb < 0 ? 0 : (double)kb / 1024.0; }

/* ------------------------------------------------------ synthetic volumes */

static uint64_t rng = 0x9E3779B97F4A7C15ull;
static double rnd(void)                    /* xorshift64*, uniform [0,1) */
{
    rng ^= rng >> 12; rng ^= rng << 25; rng ^= rng >> 27;
    return (double)((rng * 2685821657736338717ull) >> 11) / 9007199254740992.0;
}
static double rnd_in(double a, double b) { return a + (b - a) * rnd(); }

typedef struct { double c[3], sigma, amp; } blob;

enum { SCENE_BLOBS, SCENE_SPARSE };

/* The blobs of a scene in normalized coordinates [0,1]^3; always the same
 * (the generator is reseeded), so every resolution shows the same shapes. */
static int scene_blobs(int kind, blob *b)
{
    int nb = kind == SCENE_BLOBS ? 6 : 5;
    rng = kind == SCENE_BLOBS ? 0x5EEDB10B5ull : 0x5AA45E5Eull;
    for (int i = 0; i < nb; i++) {
        if (kind == SCENE_BLOBS) {
            b[i].sigma = rnd_in(0.03, 0.09);         /* soft blobs of different sizes */
            b[i].c[0] = rnd_in(0.15, 0.85);
            b[i].c[1] = rnd_in(0.15, 0.85);
            b[i].c[2] = rnd_in(0.38, 0.78);          /* floating above the plate */
            b[i].amp = rnd_in(0.85, 1.0);
        } else {
            b[i].sigma = rnd_in(0.018, 0.04);       /* small: >90% of the volume stays 0 */
            b[i].c[0] = rnd_in(0.2, 0.8);
            b[i].c[1] = rnd_in(0.2, 0.8);
            b[i].c[2] = rnd_in(0.2, 0.8);
            b[i].amp = rnd_in(0.9, 1.0);
        }
    }
    return nb;
}

static double smoothstep01(double t)
{
    if (t <= 0) return 0;
    if (t >= 1) return 1;
    return t * t * (3 - 2 * t);
}

/* A box profile [a,b] with soft edges of width w. */
static double soft_box(double u, double a, double b, double w)
{
    return smoothstep01((u - a) / w) * smoothstep01((b - u) / w);
}

/* n^3 voxels of the given type (uint8: 0..255, uint16: 0..65535). The field
 * is separable per blob and for the plate, so it costs a few multiplies per
 * voxel even at 512^3. Statistics are computed, as a loader would. */
static umbra_volume *make_volume(int kind, int n, umbra_type type)
{
    int64_t dims[3] = {n, n, n};
    umbra_volume *vol = umbra_volume_new(type, dims);
    if (!vol) return NULL;
    blob b[8];
    int nb = scene_blobs(kind, b);
    int plate = kind == SCENE_BLOBS;
    double maxval = type == UMBRA_UINT16 ? 65535.0 : 255.0;
    /* 1D factors: g[blob][axis][i], and the plate's profiles. */
    float *g = malloc(sizeof(float) * (size_t)nb * 3 * (size_t)n);
    float *pl = malloc(sizeof(float) * 3 * (size_t)n);
    if (!g || !pl) { free(g); free(pl); umbra_volume_free(vol); fprintf(stderr, "out of memory\n"); return NULL; }
    for (int i = 0; i < n; i++) {
        double u = n > 1 ? (double)i / (n - 1) : 0.5;
        for (int k = 0; k < nb; k++)
            for (int a = 0; a < 3; a++) {
                double d = (u - b[k].c[a]) / b[k].sigma;
                double v = exp(-0.5 * d * d);
                g[((size_t)k * 3 + a) * n + i] = v < 1e-7 ? 0.f : (float)v;
            }
        pl[i] = (float)soft_box(u, 0.06, 0.94, 0.02);
        pl[n + i] = (float)soft_box(u, 0.06, 0.94, 0.02);
        pl[2 * n + i] = (float)soft_box(u, 0.03, 0.13, 0.015);   /* thick plate near z = 0 */
    }
    uint8_t *d8 = vol->data;
    uint16_t *d16 = vol->data;
    for (int z = 0; z < n; z++) {
        int act[8], na = 0;
        float az[8];
        for (int k = 0; k < nb; k++) {
            float f = g[((size_t)k * 3 + 2) * n + z];
            if (f > 0.f) { act[na] = k; az[na] = f * (float)b[k].amp; na++; }
        }
        float pz = plate ? 0.7f * pl[2 * n + z] : 0.f;
        for (int y = 0; y < n; y++) {
            float ay[8];
            for (int q = 0; q < na; q++) ay[q] = az[q] * g[((size_t)act[q] * 3 + 1) * n + y];
            float py = pz * pl[n + y];
            size_t row = ((size_t)z * n + y) * n;
            for (int x = 0; x < n; x++) {
                float v = py * pl[x];
                for (int q = 0; q < na; q++) v += ay[q] * g[((size_t)act[q] * 3) * n + x];
                if (v > 1.f) v = 1.f;
                float s = v * (float)maxval + 0.5f;
                if (type == UMBRA_UINT16) d16[row + x] = (uint16_t)s;
                else d8[row + x] = (uint8_t)s;
            }
        }
    }
    free(g);
    free(pl);
    if (umbra_volume_stats(vol)) { umbra_volume_free(vol); return NULL; }
    return vol;
}

static double zero_fraction(const umbra_volume *vol)
{
    int64_t n = umbra_volume_count(vol), z = 0;
    const uint8_t *d = vol->data;
    if (vol->type != UMBRA_UINT8) return -1;
    for (int64_t i = 0; i < n; i++) z += d[i] == 0;
    return (double)z / (double)n;
}

/* Blobs and plate as opaque-ish warm surfaces: opacity ramps from value 40
 * to 200 (in uint8 units; scaled for uint16) up to 0.8. */
static umbra_tf *make_tf(double maxval)
{
    double k = maxval / 255.0;
    umbra_tf_color_point c[] = {
        {0 * k, 0.55, 0.25, 0.15}, {40 * k, 0.85, 0.45, 0.25}, {120 * k, 0.90, 0.75, 0.45},
        {200 * k, 0.95, 0.92, 0.85}, {255 * k, 1.0, 1.0, 0.95}};
    umbra_tf_opacity_point o[] = {
        {0 * k, 0, 0.5, 0}, {40 * k, 0, 0.5, 0}, {200 * k, 0.8, 0.5, 0}, {255 * k, 0.8, 0.5, 0}};
    umbra_tf *tf = umbra_tf_new(c, 5, o, 4);
    if (tf) snprintf(tf->name, sizeof tf->name, "bench-ramp");
    return tf;
}

/* ----------------------------------------------------------- the table */

static int failures = 0;
static const char *png_dir = NULL;     /* --png DIR: keep the last image of each row */

static void save_png(const umbra_image *img, const char *scene, const char *method, int threads)
{
    if (!png_dir) return;
    char path[1024], m[64];
    snprintf(m, sizeof m, "%s", method);
    for (char *c = m; *c; c++) if (*c == ' ' || *c == '(' || *c == ')') *c = '_';
    snprintf(path, sizeof path, "%s/%s_%s_t%d.png", png_dir, scene, m, threads);
    double bg[3] = {0, 0, 0};
    if (umbra_image_write(img, path, bg, 0)) fprintf(stderr, "bench: %s\n", umbra_error());
}

static void print_header_row(void)
{
    printf("%-5s %-22s %3s %9s %4s %10s %10s %5s %11s %8s  %s\n",
           "scene", "method", "thr", "image", "runs", "median_ms", "min_ms", "cpu%", "Msamples/s", "peakMiB", "notes");
    printf("%-5s %-22s %3s %9s %4s %10s %10s %5s %11s %8s  %s\n",
           "-----", "----------------------", "---", "---------", "----", "----------", "----------", "----",
           "-----------", "-------", "-----");
}

static void print_row(const char *scene, const char *method, int threads, int w, int h, int runs,
                      double med, double mn, double msps, double rss, const char *notes)
{
    char img[32];
    snprintf(img, sizeof img, "%dx%d", w, h);
    double cpu = meter.wall > 0 ? 100 * meter.cpu / (meter.wall * threads) : 0;
    printf("%-5s %-22s %3d %9s %4d %10.1f %10.1f %5.0f %11.2f %8.1f  %s\n",
           scene, method, threads, img, runs, med, mn, cpu, msps, rss, notes ? notes : "");
    fflush(stdout);
}

typedef struct {
    double med, min;           /* ms */
    double msps;               /* million samples per second at the median */
    umbra_stats last;
    int cached;                /* frames whose light grid was reused */
} series;

/* Warm-up (if asked) and then runs timed renders with one renderer. */
static int run_series(umbra_renderer *r, const umbra_volume *vol, const umbra_tf *tf,
                      const umbra_render_options *opt, int runs, int warmup, series *out,
                      const char *scene, const char *method)
{
    umbra_image *img = umbra_image_new(opt->width, opt->height);
    double t[MAX_RUNS];
    umbra_stats st;
    memset(out, 0, sizeof *out);
    if (!img) { fprintf(stderr, "bench: %s\n", umbra_error()); failures++; return -1; }
    if (warmup && umbra_render(r, vol, tf, opt, img, &st)) goto fail;
    meter_reset();
    for (int i = 0; i < runs; i++) {
        timed_begin();
        int rc = umbra_render(r, vol, tf, opt, img, &st);
        t[i] = timed_end();
        if (rc) goto fail;
        out->cached += st.light_cached;
    }
    out->med = median_of(t, runs);
    out->min = min_of(t, runs);
    out->last = st;
    out->msps = out->med > 0 ? (double)(st.samples + st.light_samples) / (out->med * 1e3) : 0;
    save_png(img, scene, method, opt->threads);
    umbra_image_free(img);
    return 0;
fail:
    fprintf(stderr, "bench: render failed: %s\n", umbra_error());
    failures++;
    umbra_image_free(img);
    return -1;
}

static void base_options(umbra_render_options *opt, const bench_options *bo, umbra_shadows sh, int threads)
{
    umbra_render_options_default(opt);
    opt->width = bo->width;
    opt->height = bo->height;
    opt->step = 0.5;
    opt->elevation = BENCH_ELEVATION;    /* look down on the plate: the blobs' shadows fall on it */
    opt->shading = UMBRA_SHADING_PHONG;
    opt->shadows = sh;
    opt->threads = threads;
}

/* B3's options: the light volume with a fixed world light (the default
 * light of azimuth 0), so that turning the camera keeps the grid valid. */
static void b3_options(umbra_render_options *opt, const bench_options *bo, int threads)
{
    base_options(opt, bo, UMBRA_SHADOWS_LIGHTVOLUME, threads);
    double el = BENCH_ELEVATION * UM_PI / 180, c45 = sqrt(0.5);
    opt->have_light_dir = 1;     /* cos45 * (towards viewer) + sin45 * up */
    opt->light_dir[0] = 0;
    opt->light_dir[1] = c45 * (-cos(el) + sin(el));
    opt->light_dir[2] = c45 * (sin(el) + cos(el));
}

/* How the next bench_row computes (vector width, skipping); reset after it. */
static umbra_debug_options row_debug;

/* One row: a fresh renderer, a warm-up render, runs timed renders. */
static int bench_row(const char *scene, const char *method, const umbra_volume *vol, const umbra_tf *tf,
                     const umbra_render_options *opt, int runs, series *s, const char *extra)
{
    umbra_renderer *r = umbra_renderer_new();
    int bad = !r || umbra_renderer_set_debug(r, &row_debug);
    memset(&row_debug, 0, sizeof row_debug);
    if (bad) { fprintf(stderr, "bench: %s\n", umbra_error()); failures++; umbra_renderer_free(r); return -1; }
    int rc = run_series(r, vol, tf, opt, runs, 1, s, scene, method);
    umbra_renderer_free(r);
    if (rc) return rc;
    char notes[256];
    snprintf(notes, sizeof notes, "rays %lld, samples %lld, light %lld%s%s",
             (long long)s->last.rays, (long long)s->last.samples, (long long)s->last.light_samples,
             extra ? "; " : "", extra ? extra : "");
    print_row(scene, method, opt->threads, opt->width, opt->height, runs, s->med, s->min, s->msps,
              peak_rss_mb(), notes);
    return 0;
}

/* ------------------------------------------------- --dump (for peers) */

/* Write the B1 volume, its transfer function and its render options to
 * DIR, so that another renderer (bench/peers/) renders exactly what B1
 * renders: DIR/b1.raw (n^3 uint8, x fastest, spacing 1, origin 0),
 * DIR/b1_tf.json (ParaView colour-map JSON of tf8) and DIR/b1_camera.json
 * (the options of a B1 row and the camera and light umbra derives from
 * them). Returns 0, or 1 with a message. */
static int dump_b1(const bench_options *bo, const char *dir, int quiet)
{
    char path[1024];
    int rc = 1;
    FILE *f = NULL;
    umbra_volume *vol = make_volume(SCENE_BLOBS, bo->n, UMBRA_UINT8);
    umbra_tf *tf = make_tf(255.0);
    if (!vol || !tf) { fprintf(stderr, "umbra_bench: %s\n", umbra_error()); goto done; }
    if (mkdir(dir, 0777) && errno != EEXIST) { fprintf(stderr, "umbra_bench: cannot create %s\n", dir); goto done; }
    snprintf(path, sizeof path, "%s/b1.raw", dir);
    if (umbra_volume_save_raw(vol, path)) { fprintf(stderr, "umbra_bench: %s\n", umbra_error()); goto done; }

    snprintf(path, sizeof path, "%s/b1_tf.json", dir);
    if (!(f = fopen(path, "w"))) { fprintf(stderr, "umbra_bench: cannot write %s\n", path); goto done; }
    fprintf(f, "[\n  {\n    \"Name\": \"%s\",\n    \"ColorSpace\": \"RGB\",\n    \"RGBPoints\": [", tf->name);
    for (int i = 0; i < tf->ncolor; i++)
        fprintf(f, "%s\n      %.17g, %.17g, %.17g, %.17g", i ? "," : "", tf->color[i].x, tf->color[i].r,
                tf->color[i].g, tf->color[i].b);
    fprintf(f, "\n    ],\n    \"Points\": [");
    for (int i = 0; i < tf->nopacity; i++)
        fprintf(f, "%s\n      %.17g, %.17g, %.17g, %.17g", i ? "," : "", tf->opacity[i].x, tf->opacity[i].a,
                tf->opacity[i].midpoint, tf->opacity[i].sharpness);
    fprintf(f, "\n    ]\n  }\n]\n");
    if (fclose(f)) { f = NULL; fprintf(stderr, "umbra_bench: cannot write %s\n", path); goto done; }
    f = NULL;

    umbra_render_options opt;
    um_camera cam;
    double l[3];
    base_options(&opt, bo, UMBRA_SHADOWS_NONE, bo->max_threads);
    if (um_camera_setup(&cam, &opt, vol)) { fprintf(stderr, "umbra_bench: %s\n", umbra_error()); goto done; }
    um_light_direction(&cam, &opt, l);
    double minsp = fmin(vol->spacing[0], fmin(vol->spacing[1], vol->spacing[2])), centre[3];
    for (int a = 0; a < 3; a++) centre[a] = vol->origin[a] + 0.5 * (double)(vol->dims[a] - 1) * vol->spacing[a];
    snprintf(path, sizeof path, "%s/b1_camera.json", dir);
    if (!(f = fopen(path, "w"))) { fprintf(stderr, "umbra_bench: cannot write %s\n", path); goto done; }
#define V3(v) (v)[0], (v)[1], (v)[2]
    fprintf(f,
            "{\n"
            "  \"scene\": \"B1\",\n"
            "  \"volume\": {\"file\": \"b1.raw\", \"dims\": [%lld, %lld, %lld], \"type\": \"uint8\", "
            "\"spacing\": [%.17g, %.17g, %.17g], \"origin\": [%.17g, %.17g, %.17g]},\n"
            "  \"tf\": \"b1_tf.json\",\n"
            "  \"width\": %d, \"height\": %d,\n"
            "  \"azimuth\": %.17g, \"elevation\": %.17g,\n"
            "  \"projection\": \"orthographic\",\n"
            "  \"view_dir\": [%.17g, %.17g, %.17g],\n"
            "  \"up\": [%.17g, %.17g, %.17g],\n"
            "  \"right\": [%.17g, %.17g, %.17g],\n"
            "  \"focal_point\": [%.17g, %.17g, %.17g],\n"
            "  \"parallel_scale\": %.17g,\n"
            "  \"step\": %.17g, \"sample_distance\": %.17g, \"opacity_unit\": %.17g,\n"
            "  \"shading\": \"%s\", \"ambient\": %.17g, \"diffuse\": %.17g, \"specular\": %.17g, \"shininess\": %.17g,\n"
            "  \"two_sided\": %d,\n"
            "  \"light_dir\": [%.17g, %.17g, %.17g],\n"
            "  \"light_color\": [%.17g, %.17g, %.17g], \"light_intensity\": %.17g,\n"
            "  \"shadows\": \"%s\", \"ert_threshold\": %.17g, \"background\": [0, 0, 0],\n"
            "  \"threads\": %d\n"
            "}\n",
            (long long)vol->dims[0], (long long)vol->dims[1], (long long)vol->dims[2], V3(vol->spacing),
            V3(vol->origin), opt.width, opt.height, opt.azimuth, opt.elevation, V3(cam.forward), V3(cam.up),
            V3(cam.right), V3(centre), cam.half_h, opt.step, opt.step * minsp, minsp,
            umbra_shading_name(opt.shading), opt.ambient, opt.diffuse, opt.specular, opt.shininess,
            opt.two_sided, V3(l), V3(opt.light_color), opt.light_intensity, umbra_shadows_name(opt.shadows),
            opt.ert_threshold, opt.threads);
#undef V3
    if (fclose(f)) { f = NULL; fprintf(stderr, "umbra_bench: cannot write %s\n", path); goto done; }
    f = NULL;
    if (!quiet)
        printf("umbra_bench: wrote %s/b1.raw (%lld^3 uint8), %s/b1_tf.json, %s/b1_camera.json\n", dir,
               (long long)bo->n, dir, dir);
    rc = 0;
done:
    if (f) fclose(f);
    umbra_tf_free(tf);
    umbra_volume_free(vol);
    return rc;
}

/* ------------------------------------- cli: one-shot umbra render runs */

/* One run of the program argv[0] (its standard output to the file out,
 * its errors to /dev/null): wall and CPU time (ms). 0, or -1 when it did
 * not exit 0. */
static int run_program(char *const argv[], const char *out, double *wall, double *cpu)
{
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, out, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    posix_spawn_file_actions_addopen(&fa, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
    const double t0 = now_ms();
    pid_t pid;
    int rc = posix_spawn(&pid, argv[0], &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc) return -1;
    int status;
    struct rusage ru;
    while (wait4(pid, &status, 0, &ru) < 0)
        if (errno != EINTR) return -1;
    *wall = now_ms() - t0;
    *cpu = (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) * 1e3 +
           (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec) * 1e-3;
    return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : -1;
}

/* "peak_rss_mib" of the umbra --stats line in file path, or -1. (The
 * child's ru_maxrss would not do: after exec it counts the bench's own
 * peak too.) */
static double stats_peak_mib(const char *path)
{
    char text[4096];
    FILE *f = fopen(path, "r");
    size_t n = f ? fread(text, 1, sizeof text - 1, f) : 0;
    if (f) fclose(f);
    text[n] = '\0';
    const char *p = strstr(text, "\"peak_rss_mib\":");
    return p ? strtod(p + strlen("\"peak_rss_mib\":"), NULL) : -1;
}

/* Rows "cli": `umbra render` of B1's scene (written to a temporary folder
 * as --dump writes it), a process per render after one warm-up run (the
 * file then in the page cache), for each shadow method and thread count. */
static void cli_scene(const bench_options *bo)
{
    if (access(UMBRA_BENCH_TOOL, X_OK) != 0) {
        printf("cli   (skipped: no umbra program at %s)\n", UMBRA_BENCH_TOOL);
        return;
    }
    const char *tmp = getenv("TMPDIR");
    char dir[1024], vol[1100], tf[1100], out[1100], stats[1100], raw[64], size[64], view[64], threads[16];
    snprintf(dir, sizeof dir, "%s/umbra-bench-XXXXXX", tmp && *tmp ? tmp : "/tmp");
    if (!mkdtemp(dir)) { fprintf(stderr, "bench: cli: cannot make a temporary folder in %s\n", dir); failures++; return; }
    snprintf(vol, sizeof vol, "%s/b1.raw", dir);
    snprintf(tf, sizeof tf, "%s/b1_tf.json", dir);
    snprintf(out, sizeof out, "%s/out.png", dir);
    snprintf(stats, sizeof stats, "%s/stats.json", dir);
    snprintf(raw, sizeof raw, "%d,%d,%d,uint8", bo->n, bo->n, bo->n);
    snprintf(size, sizeof size, "%dx%d", bo->width, bo->height);
    snprintf(view, sizeof view, "0,%g", BENCH_ELEVATION);
    if (dump_b1(bo, dir, 1) == 0) {
        static const char *methods[] = {"none", "halfangle", "lightvolume"};
        for (int m = 0; m < 3; m++)
            for (int i = 0; i < bo->nthreads; i++) {
                snprintf(threads, sizeof threads, "%d", bo->threads[i]);
                char *argv[] = {UMBRA_BENCH_TOOL, "render", vol, "--raw", raw, "--tf", tf, "--shadows",
                                (char *)methods[m], "--shading", "phong", "--step", "0.5", "--view", view, "--size",
                                size, "--threads", threads, "-o", out, "--stats", NULL};
                double t[MAX_RUNS], cpu = 0, peak = 0, c;
                int ok = run_program(argv, stats, &t[0], &c) == 0;        /* warm-up */
                meter_reset();
                for (int k = 0; ok && k < bo->runs; k++) {
                    ok = run_program(argv, stats, &t[k], &c) == 0;
                    meter.wall += t[k];
                    cpu += c;
                    const double p = stats_peak_mib(stats);
                    if (p > peak) peak = p;
                }
                meter.cpu = cpu;
                char method[32];
                snprintf(method, sizeof method, "%s, one-shot", methods[m]);
                if (ok)
                    print_row("cli", method, bo->threads[i], bo->width, bo->height, bo->runs, median_of(t, bo->runs),
                              min_of(t, bo->runs), 0, peak,
                              "a process per render: start, load, set up, render, write the PNG");
                else {
                    fprintf(stderr, "bench: cli: %s render %s failed\n", UMBRA_BENCH_TOOL, methods[m]);
                    failures++;
                }
            }
    } else {
        failures++;
    }
    const char *names[] = {"b1.raw", "b1_tf.json", "b1_camera.json", "out.png", "stats.json"};
    for (int k = 0; k < 5; k++) {
        char f[1100];
        snprintf(f, sizeof f, "%s/%s", dir, names[k]);
        unlink(f);
    }
    rmdir(dir);
}

/* Renders with a new renderer each time (nothing cached), after one
 * such warm-up: t[k] the wall times, tl_ms[k] (unless NULL) the light
 * phase's; 0, or -1 (said on stderr, for scene) when a render failed. */
static int first_frames(const char *scene, const umbra_volume *v, const umbra_tf *tf,
                        const umbra_render_options *opt, int runs, double *t, double *tl_ms, umbra_stats *st)
{
    umbra_image *img = umbra_image_new(opt->width, opt->height);
    int ok = img != NULL;
    for (int k = -1; ok && k < runs; k++) {        /* k = -1: warm-up */
        umbra_renderer *r = umbra_renderer_new();
        if (k == 0) meter_reset();
        timed_begin();
        ok = r && umbra_render(r, v, tf, opt, img, st) == 0;
        double dt = timed_end();
        umbra_renderer_free(r);
        if (ok && k >= 0) {
            t[k] = dt;
            if (tl_ms) tl_ms[k] = st->ms_light;
        }
    }
    umbra_image_free(img);
    if (!ok) fprintf(stderr, "bench: %s render failed: %s\n", scene, umbra_error());
    return ok ? 0 : -1;
}

/* ---------------------------------------------------- paired rounds */

/* The ratios issue 4's targets are stated in (B2 and B3 cached against
 * B1, more threads against one), measured so that the machine's slow
 * spells cancel: each round renders one frame of every configuration
 * back to back, in an order that turns by one each round, and a ratio is
 * the median over the rounds of each round's own ratio. The rows above
 * come one after another, and on a shared machine two rows' medians can
 * fall in spells 1.5x apart. The report is kept for the end of the
 * table. */
enum { PAIR_METHODS = 3 };
static const char *const pair_names[PAIR_METHODS] = {"B1 none", "B2 halfangle", "B3 lightvolume cached"};

typedef struct {
    umbra_renderer *r;
    umbra_image *img;
    umbra_render_options opt;
    int cached;                 /* frames whose light grid was reused */
    double t[MAX_RUNS];
} paired;

static char pairs_report[16384];   /* up to 8 thread counts: ~70 lines */

#define REPORT(...) snprintf(pairs_report + strlen(pairs_report), sizeof pairs_report - strlen(pairs_report), __VA_ARGS__)

/* "what: median ratio a/b (quartiles)" over the rounds. */
static void report_ratio(const char *what, const paired *a, const paired *b, int rounds)
{
    double q[MAX_RUNS];
    for (int k = 0; k < rounds; k++) q[k] = a->t[k] / b->t[k];
    qsort(q, (size_t)rounds, sizeof *q, cmp_double);
    REPORT("#   %-44s %5.2fx   (quartiles %.2f-%.2f)\n", what, median_of(q, rounds), q[rounds / 4],
           q[3 * rounds / 4]);
}

static void paired_rounds(const bench_options *bo, const umbra_volume *v, const umbra_tf *tf)
{
    const int rounds = 2 * bo->runs + 1 < MAX_RUNS ? 2 * bo->runs + 1 : MAX_RUNS;
    const int n = bo->nthreads * PAIR_METHODS;
    paired *c = calloc((size_t)n, sizeof *c);
    umbra_stats st;
    int ok = c != NULL;
    for (int i = 0; ok && i < n; i++) {
        const int threads = bo->threads[i / PAIR_METHODS], m = i % PAIR_METHODS;
        if (m == 2) b3_options(&c[i].opt, bo, threads);
        else base_options(&c[i].opt, bo, m ? UMBRA_SHADOWS_HALFANGLE : UMBRA_SHADOWS_NONE, threads);
        c[i].r = umbra_renderer_new();
        c[i].img = umbra_image_new(bo->width, bo->height);
        /* The warm-up; B3's builds its grid. */
        ok = c[i].r && c[i].img && umbra_render(c[i].r, v, tf, &c[i].opt, c[i].img, &st) == 0;
    }
    for (int k = 0; ok && k < rounds; k++)
        for (int j = 0; ok && j < n; j++) {
            paired *p = &c[(j + k) % n];
            timed_begin();
            ok = umbra_render(p->r, v, tf, &p->opt, p->img, &st) == 0;
            p->t[k] = timed_end();
            p->cached += st.light_cached;
        }
    if (ok) {
        REPORT("\n# Paired rounds: %d rounds, each one frame of every configuration back to back (the order turning "
               "each round); a ratio is the median of the rounds' own ratios\n", rounds);
        for (int i = 0; i < n; i++) {
            const paired *p = &c[i];
            REPORT("#   %-22s %d thread%s: median %.1f ms, min %.1f", pair_names[i % PAIR_METHODS], p->opt.threads,
                   p->opt.threads > 1 ? "s" : " ", median_of(p->t, rounds), min_of(p->t, rounds));
            if (i % PAIR_METHODS == 2) REPORT(" (grid reused in %d/%d)", p->cached, rounds);
            REPORT("\n");
        }
        char what[128];
        for (int t = 0; t < bo->nthreads; t++)
            for (int m = 1; m < PAIR_METHODS; m++) {
                snprintf(what, sizeof what, "%s / B1, %d thread%s:", pair_names[m], bo->threads[t],
                         bo->threads[t] > 1 ? "s" : "");
                report_ratio(what, &c[t * PAIR_METHODS + m], &c[t * PAIR_METHODS], rounds);
            }
        for (int t = 1; t < bo->nthreads; t++)
            for (int m = 0; m < PAIR_METHODS; m++) {
                snprintf(what, sizeof what, "%s, %d thread%s / %d threads:", pair_names[m], bo->threads[0],
                         bo->threads[0] > 1 ? "s" : "", bo->threads[t]);
                report_ratio(what, &c[m], &c[t * PAIR_METHODS + m], rounds);
            }
    } else {
        fprintf(stderr, "bench: paired rounds: %s\n", c ? umbra_error() : "out of memory");
        failures++;
    }
    for (int i = 0; c && i < n; i++) {
        umbra_renderer_free(c[i].r);
        umbra_image_free(c[i].img);
    }
    free(c);
}

/* ----------------------------------------------------- the roofline */

/* Rates of the scalar sampler and, where the CPU has them, the vector kernels. */
typedef struct {
    double samples_per_s, shaded_per_s, simd_samples_per_s, simd_shaded_per_s;
    const char *simd_name;
} roofline_result;

static volatile float roof_sink;

/* Coherent parallel rays (an orthographic camera at azimuth 30, elevation
 * 20, rays width/2 x height/2 over the bounding sphere) marched at step 0.5
 * through the volume, single-threaded: 'grad' = 0 takes one trilinear
 * sample per step, 'grad' = 1 also the central-difference gradient (the
 * work of one phong-shaded sample: 7 trilinear samples). With simd its
 * kernels take the ray's samples `lanes` at a time, as the renderers do
 * where the CPU has the instructions; else the scalar sampler takes them
 * one by one. */
static double roofline_pass(const um_sampler *smp, bench_roof_ray_fn simd, umbra_type type, int nr, int grad,
                            int64_t *count)
{
    double n[3] = {(double)smp->hi[0], (double)smp->hi[1], (double)smp->hi[2]};
    double ctr[3] = {0.5 * n[0], 0.5 * n[1], 0.5 * n[2]};
    double radius = 0.5 * sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    double az = 30 * UM_PI / 180, el = 20 * UM_PI / 180;
    double f[3] = {sin(az) * cos(el), cos(az) * cos(el), -sin(el)};
    double rt[3] = {cos(az), -sin(az), 0};
    double up[3] = {f[1] * rt[2] - f[2] * rt[1], f[2] * rt[0] - f[0] * rt[2], f[0] * rt[1] - f[1] * rt[0]};
    const float dt = 0.5f;
    int64_t total = 0;
    float acc = 0.f;
    timed_begin();
    for (int py = 0; py < nr; py++)
        for (int px = 0; px < nr; px++) {
            double u = (2.0 * (px + 0.5) / nr - 1.0) * radius, v = (1.0 - 2.0 * (py + 0.5) / nr) * radius;
            double o[3], lo = -INFINITY, hi = INFINITY;
            for (int a = 0; a < 3; a++) {
                o[a] = ctr[a] + u * rt[a] + v * up[a] - 2 * radius * f[a];
                if (fabs(f[a]) < 1e-12) { if (o[a] < 0 || o[a] > n[a]) { lo = 1; hi = 0; } continue; }
                double ta = (0 - o[a]) / f[a], tb = (n[a] - o[a]) / f[a];
                if (ta > tb) { double t = ta; ta = tb; tb = t; }
                if (ta > lo) lo = ta;
                if (tb < hi) hi = tb;
            }
            if (!(lo < hi)) continue;
            float base[3] = {(float)(o[0] + lo * f[0]), (float)(o[1] + lo * f[1]), (float)(o[2] + lo * f[2])};
            float st[3] = {(float)f[0], (float)f[1], (float)f[2]};
            int64_t ns = (int64_t)((hi - lo) / dt);
            float sum = 0.f;
            if (simd) {
                acc += simd(smp, type, base, st, dt, ns, grad);
                total += ns;
                continue;
            }
            for (int64_t k = 0; k < ns; k++) {
                float m = ((float)k + 0.5f) * dt, p[3];
                for (int a = 0; a < 3; a++) {      /* clamp as the renderers do (no libm call) */
                    float q = base[a] + st[a] * m;
                    p[a] = q < 0.f ? 0.f : q > smp->hi[a] ? smp->hi[a] : q;
                }
                sum += smp->sample(smp, p[0], p[1], p[2]);
                if (grad) {
                    float g[3];
                    um_sampler_gradient(smp, p[0], p[1], p[2], g);
                    sum += g[0] + g[1] + g[2];
                }
            }
            acc += sum;
            total += ns;
        }
    double ms = timed_end();
    roof_sink = acc;
    *count = total;
    return ms;
}

static void roofline(const umbra_volume *vol, int runs, int nr, roofline_result *res)
{
    um_sampler smp;
    um_sampler_init(&smp, vol);
    double t[MAX_RUNS];
    int64_t count = 0;
    const um_simd *best = um_simd_for(vol, UMBRA_SIMD_AUTO);
    for (int pass = 0; pass < (best ? 4 : 2); pass++) {
        int g = pass & 1;
        bench_roof_ray_fn simd = NULL;
        if (pass >= 2 && best) simd = !strcmp(best->name, "avx512") ? bench_roof_ray_avx512() : bench_roof_ray_avx2();
        roofline_pass(&smp, simd, vol->type, nr, g, &count);             /* warm-up */
        meter_reset();
        for (int i = 0; i < runs; i++) t[i] = roofline_pass(&smp, simd, vol->type, nr, g, &count);
        double med = median_of(t, runs), mn = min_of(t, runs);
        double rate = (double)count / (med * 1e-3);
        char method[64], notes[200];
        snprintf(method, sizeof method, "%s%s%s", g ? "sample+gradient" : "trilinear", simd ? " " : "",
                 simd ? best->name : "");
        if (g == 0) {
            *(simd ? &res->simd_samples_per_s : &res->samples_per_s) = rate;
            snprintf(notes, sizeof notes, "%d^2 coherent rays, step 0.5, %lld trilinear samples, no TF/compositing%s",
                     nr, (long long)count, simd ? ", vector kernels" : "");
        } else {
            *(simd ? &res->simd_shaded_per_s : &res->shaded_per_s) = rate;
            snprintf(notes, sizeof notes, "same rays, sample + central-difference gradient (7 trilinear) per step%s",
                     simd ? ", vector kernels" : "");
        }
        print_row("roof", method, 1, nr, nr, runs, med, mn, rate * 1e-6, peak_rss_mb(), notes);
    }
    res->simd_name = best ? best->name : "scalar";
}

/* ------------------------------------------------------------- scenes */

typedef struct { int threads; double msps; } b1_result;

/* ------------------------------------------- LV: the light volume's error */

/* Relative RMSE of a against the reference b over the RGB channels. */
static double rel_rmse(const umbra_image *a, const umbra_image *b)
{
    double num = 0, den = 0;
    size_t n = (size_t)a->width * a->height;
    for (size_t i = 0; i < n; i++)
        for (int c = 0; c < 3; c++) {
            double d = (double)a->rgba[4 * i + c] - b->rgba[4 * i + c];
            num += d * d;
            den += (double)b->rgba[4 * i + c] * b->rgba[4 * i + c];
        }
    return den > 0 ? sqrt(num / den) : sqrt(num);
}

/* Whether a scene was named in --scenes (LV is not part of "all": its
 * ray-marched references take tens of seconds). */
static int scene_named(const bench_options *o, const char *name)
{
    if (!strcmp(o->scenes, "all")) return 0;
    return scene_wanted(o, name);
}

enum { LV_METHODS = 8, LV_TIMED = 6 };

/* One LV scene: the error of every shadow method and grid scale against
 * raymarch at the same options and against raymarch with its light
 * converged (--shadow-step an eighth of the step: at the view step a
 * shadow ray through opaque bone is itself some % off), and the time of a
 * frame whose light grid
 * is rebuilt (the default light, which turns with the camera: every frame
 * turns the camera by 0.25 degrees, back and forth, for every method
 * alike), from interleaved rounds at the largest thread count. */
static void lv_scene(const bench_options *bo, const char *scene, const umbra_volume *vol, const umbra_tf *tf,
                     double el, const char *what)
{
    static const struct { umbra_shadows sh; double scale, shadow_step; const char *name; } m[LV_METHODS] = {
        {UMBRA_SHADOWS_NONE, 1, 0, "none"},
        {UMBRA_SHADOWS_HALFANGLE, 1, 0, "halfangle"},
        {UMBRA_SHADOWS_HALFANGLE, 1, 0, "halfangle preint"},
        {UMBRA_SHADOWS_LIGHTVOLUME, 1, 0, "lightvolume 1"},
        {UMBRA_SHADOWS_LIGHTVOLUME, 0.5, 0, "lightvolume 0.5"},
        {UMBRA_SHADOWS_LIGHTVOLUME, 0.25, 0, "lightvolume 0.25"},
        {UMBRA_SHADOWS_RAYMARCH, 1, 0, "raymarch"},
        {UMBRA_SHADOWS_RAYMARCH, 1, 0.5 / 8, "raymarch, light/8"},
    };
    enum { REF = LV_METHODS - 2, CONVERGED = LV_METHODS - 1 };
    umbra_render_options opt[LV_METHODS];
    umbra_renderer *r[LV_METHODS] = {0};
    umbra_image *img[LV_METHODS] = {0};
    double err[LV_METHODS], err_conv[LV_METHODS], first[LV_METHODS], ms_light[LV_METHODS], t[LV_METHODS][MAX_RUNS],
        ratio[LV_METHODS][MAX_RUNS];
    size_t light_bytes[LV_METHODS];
    umbra_stats st;
    int ok = 1;
    for (int i = 0; i < LV_METHODS && ok; i++) {
        base_options(&opt[i], bo, m[i].sh, bo->max_threads);
        opt[i].elevation = el;
        opt[i].light_grid_scale = m[i].scale;
        opt[i].shadow_step = m[i].shadow_step;
        /* (--classify preintegrated: the one row named so) */
        if (strstr(m[i].name, "preint")) opt[i].classify = UMBRA_CLASSIFY_PREINTEGRATED;
        r[i] = umbra_renderer_new();
        img[i] = umbra_image_new(opt[i].width, opt[i].height);
        timed_begin();
        ok = r[i] && img[i] && umbra_render(r[i], vol, tf, &opt[i], img[i], &st) == 0;
        first[i] = timed_end();
        ms_light[i] = st.ms_light;
        light_bytes[i] = st.light_bytes;
        if (ok) save_png(img[i], scene, m[i].name, opt[i].threads);
    }
    if (!ok) { fprintf(stderr, "bench: %s: %s\n", scene, umbra_error()); failures++; goto done; }
    for (int i = 0; i < LV_METHODS; i++) {
        err[i] = rel_rmse(img[i], img[REF]);
        err_conv[i] = rel_rmse(img[i], img[CONVERGED]);
    }
    /* Rounds: every method but the raymarches once, the order turning by one. */
    const int rounds = 2 * bo->runs + 1;
    for (int k = 0; k < rounds && ok; k++) {
        for (int j = 0; j < LV_TIMED && ok; j++) {
            int i = (j + k) % LV_TIMED;
            opt[i].azimuth = k % 2 ? 0.0 : 0.25;     /* the first frames were at 0 */
            timed_begin();
            ok = umbra_render(r[i], vol, tf, &opt[i], img[i], &st) == 0;
            t[i][k] = timed_end();
            if (ok && m[i].sh == UMBRA_SHADOWS_LIGHTVOLUME && st.light_cached) {
                fprintf(stderr, "bench: %s: the light grid was not rebuilt\n", scene);
            }
        }
    }
    if (!ok) { fprintf(stderr, "bench: %s: %s\n", scene, umbra_error()); failures++; goto done; }
    for (int i = 0; i < LV_TIMED; i++)
        for (int k = 0; k < rounds; k++) ratio[i][k] = t[i][k] / t[0][k];
    printf("\n# %s: %s; %d threads, %dx%d, step 0.5, phong, the default light; relative RMSE against raymarch\n"
           "# (same options) and against raymarch with --shadow-step 1/16 (conv%%), frame ms (light grid rebuilt\n"
           "# every frame) median of %d interleaved rounds\n",
           scene, what, bo->max_threads, bo->width, bo->height, rounds);
    printf("#   %-18s %9s %9s %10s %10s %9s %10s\n", "method", "rmse%", "conv%", "median_ms", "x none", "grid_ms",
           "grid_MiB");
    for (int i = 0; i < LV_METHODS; i++) {
        if (i >= LV_TIMED) {
            printf("#   %-18s %9s %9.2f %10.1f %10s\n", m[i].name, i == REF ? "ref" : "", 100 * err_conv[i], first[i],
                   "(1 frame)");
            continue;
        }
        printf("#   %-18s %9.2f %9.2f %10.1f %10.2f", m[i].name, 100 * err[i], 100 * err_conv[i],
               median_of(t[i], rounds), median_of(ratio[i], rounds));
        if (m[i].sh == UMBRA_SHADOWS_LIGHTVOLUME)
            printf(" %9.1f %10.1f", ms_light[i], (double)light_bytes[i] / (1024.0 * 1024.0));
        printf("\n");
    }
    fflush(stdout);
done:
    for (int i = 0; i < LV_METHODS; i++) { umbra_renderer_free(r[i]); umbra_image_free(img[i]); }
}

static void usage(FILE *f)
{
    fprintf(f,
        "usage: umbra_bench [--scenes LIST] [--runs N] [--size WxH] [--threads LIST] [--quick] [--data DIR] [--png DIR]\n"
        "                   [--dump DIR]\n"
        "  --scenes LIST   comma-separated: roof,B1,B2,B3,B3r,B4,B5,B6,B7,pairs,cli (default all),\n"
        "                  and LV (named only: the light volume's error and time per grid scale)\n"
        "  --runs N        timed renders per row after one warm-up (default 5; 3 with --quick)\n"
        "  --size WxH      image size (default 512x512; 256x256 with --quick)\n"
        "  --threads LIST  thread counts for the scaling rows (default 1 and all cores)\n"
        "  --quick         smoke test: 128^3 volumes, 256x256, 3 runs\n"
        "  --data DIR      the shared data folder (for B4; default %s)\n"
        "  --png DIR       write the last image of each row to DIR, an existing folder (to check the scenes)\n"
        "  --dump DIR      write B1's volume, transfer function and render options to DIR\n"
        "                  (b1.raw, b1_tf.json, b1_camera.json; for bench/peers/) and exit\n", UMBRA_SHARED_DATA);
}

static int parse_threads(const char *s, bench_options *o)
{
    o->nthreads = 0;
    while (*s && o->nthreads < MAX_THREAD_COUNTS) {
        char *end;
        long v = strtol(s, &end, 10);
        if (end == s || v < 1 || v > 64) return -1;
        o->threads[o->nthreads++] = (int)v;
        if (*end == ',') end++;
        else if (*end) return -1;
        s = end;
    }
    return o->nthreads > 0 ? 0 : -1;
}

static void cpu_model(char *out, size_t n)
{
    FILE *f = fopen("/proc/cpuinfo", "r");
    char line[512];
    snprintf(out, n, "unknown");
    if (!f) return;
    while (fgets(line, sizeof line, f)) {
        if (strncmp(line, "model name", 10)) continue;
        char *c = strchr(line, ':');
        if (!c) continue;
        c++;
        while (*c == ' ' || *c == '\t') c++;
        c[strcspn(c, "\n")] = '\0';
        snprintf(out, n, "%s", c);
        break;
    }
    fclose(f);
}

int main(int argc, char **argv)
{
    bench_options bo;
    memset(&bo, 0, sizeof bo);
    int runs_set = 0, size_set = 0, threads_set = 0;
    const char *dump_dir = NULL;
    snprintf(bo.scenes, sizeof bo.scenes, "all");
    bo.data_dir = UMBRA_SHARED_DATA;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *val = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(a, "--help") || !strcmp(a, "-h")) { usage(stdout); return 0; }
        else if (!strcmp(a, "--quick")) bo.quick = 1;
        else if (!strcmp(a, "--scenes") && val) { snprintf(bo.scenes, sizeof bo.scenes, "%s", val); i++; }
        else if (!strcmp(a, "--runs") && val) {
            char *end;
            long v = strtol(val, &end, 10);
            if (*end || v < 1 || v > MAX_RUNS) { fprintf(stderr, "umbra_bench: --runs must be 1..%d\n", MAX_RUNS); return 2; }
            bo.runs = (int)v; runs_set = 1; i++;
        } else if (!strcmp(a, "--size") && val) {
            if (sscanf(val, "%dx%d", &bo.width, &bo.height) != 2 || bo.width < 8 || bo.height < 8 ||
                bo.width > 16384 || bo.height > 16384) {
                fprintf(stderr, "umbra_bench: --size must be WxH, 8..16384 each\n");
                return 2;
            }
            size_set = 1; i++;
        } else if (!strcmp(a, "--threads") && val) {
            if (parse_threads(val, &bo)) { fprintf(stderr, "umbra_bench: --threads must be a list like 1,2\n"); return 2; }
            threads_set = 1; i++;
        } else if (!strcmp(a, "--data") && val) { bo.data_dir = val; i++; }
        else if (!strcmp(a, "--png") && val) { png_dir = val; i++; }
        else if (!strcmp(a, "--dump") && val) { dump_dir = val; i++; }
        else { fprintf(stderr, "umbra_bench: unknown or incomplete option '%s'\n", a); usage(stderr); return 2; }
    }
    struct stat png_st;
    if (png_dir && (stat(png_dir, &png_st) != 0 || !S_ISDIR(png_st.st_mode))) {
        fprintf(stderr, "umbra_bench: --png %s: not a folder (create it first)\n", png_dir);
        return 2;
    }
    int cores = umbra_cpu_count();
    bo.n = bo.quick ? 128 : 256;
    if (!runs_set) bo.runs = bo.quick ? 3 : 5;
    if (!size_set) bo.width = bo.height = bo.quick ? 256 : 512;
    if (!threads_set) {
        bo.nthreads = 0;
        bo.threads[bo.nthreads++] = 1;
        if (cores > 1) bo.threads[bo.nthreads++] = cores > 64 ? 64 : cores;
    }
    bo.max_threads = 1;
    for (int i = 0; i < bo.nthreads; i++) if (bo.threads[i] > bo.max_threads) bo.max_threads = bo.threads[i];
    if (dump_dir) return dump_b1(&bo, dump_dir, 0);

    char cpu[256], tl[64] = "";
    cpu_model(cpu, sizeof cpu);
    for (int i = 0; i < bo.nthreads; i++) {
        size_t l = strlen(tl);
        snprintf(tl + l, sizeof tl - l, "%s%d", i ? "," : "", bo.threads[i]);
    }
    printf("# umbra %s bench (%s build) | CPU: %s | %d online cores | threads: %s (max %d)\n",
           UMBRA_VERSION, UMBRA_BENCH_BUILD, cpu, cores, tl, bo.max_threads);
    printf("# volumes %d^3 (B5: %d^3 uint16), image %dx%d, step 0.5, phong, %d timed runs after 1 warm-up%s\n",
           bo.n, bo.quick ? bo.n : 2 * bo.n, bo.width, bo.height, bo.runs, bo.quick ? " (--quick)" : "");
    peak_reset();
    printf("# RSS at start %.1f MiB (code, shared libraries); ", rss_mb());
    printf("Msamples/s = (samples + light_samples) / median time; peakMiB = %s\n",
           hwm_resettable ? "peak RSS of the scene (VmHWM, reset before each scene)"
                          : "peak RSS of the process so far (VmHWM/ru_maxrss; no per-scene reset)");
    printf("\n");
    print_header_row();

    umbra_tf *tf8 = make_tf(255.0);
    if (!tf8) { fprintf(stderr, "bench: %s\n", umbra_error()); return 1; }

    /* The B1 volume serves roof, B1, B2, B3, B3r, B7 and pairs. */
    int need_b1 = scene_wanted(&bo, "roof") || scene_wanted(&bo, "B1") || scene_wanted(&bo, "B2") ||
                  scene_wanted(&bo, "B3") || scene_wanted(&bo, "B3r") || scene_wanted(&bo, "B7") ||
                  scene_wanted(&bo, "pairs");
    umbra_volume *v1 = NULL;
    double t_gen = 0;
    if (need_b1) {
        double t0 = now_ms();
        v1 = make_volume(SCENE_BLOBS, bo.n, UMBRA_UINT8);
        t_gen = now_ms() - t0;
        if (!v1) { fprintf(stderr, "bench: cannot make the B1 volume: %s\n", umbra_error()); return 1; }
    }

    roofline_result roof = {0, 0, 0, 0, "scalar"};
    b1_result b1[MAX_THREAD_COUNTS];
    int nb1 = 0;
    double ratio_ms[3][MAX_THREAD_COUNTS] = {{0}};   /* medians of B1, B2, B3 cached (B1's view) per --threads entry */
    series s;
    umbra_render_options opt;

    if (scene_wanted(&bo, "roof")) {
        peak_reset();
        roofline(v1, bo.runs, bo.width / 2, &roof);
    }

    if (scene_wanted(&bo, "B1")) {
        peak_reset();
        for (int i = 0; i < bo.nthreads; i++) {
            base_options(&opt, &bo, UMBRA_SHADOWS_NONE, bo.threads[i]);
            char extra[64];
            snprintf(extra, sizeof extra, "volume made in %.0f ms", t_gen);
            if (bench_row("B1", "none", v1, tf8, &opt, bo.runs, &s, i == 0 ? extra : NULL) == 0) {
                ratio_ms[0][i] = s.med;
                b1[nb1].threads = bo.threads[i];
                b1[nb1].msps = s.msps;
                nb1++;
            }
        }
        /* First frames, as one `umbra render` of a loaded volume pays
         * them: a new renderer, so the empty-space cells are built too. */
        for (int i = 0; i < bo.nthreads; i++) {
            base_options(&opt, &bo, UMBRA_SHADOWS_NONE, bo.threads[i]);
            double t[MAX_RUNS];
            umbra_stats st;
            if (first_frames("B1", v1, tf8, &opt, bo.runs, t, NULL, &st)) {
                failures++;
                continue;
            }
            const double med = median_of(t, bo.runs);
            print_row("B1", "none, first frame", opt.threads, opt.width, opt.height, bo.runs, med, min_of(t, bo.runs),
                      (double)st.samples / (med * 1e3), peak_rss_mb(), "a new renderer each frame: builds the cells");
        }
        /* Narrower vector code on the same scene: what each width gains
         * (the images are identical). */
        const umbra_simd_level narrower[2] = {UMBRA_SIMD_AVX2, UMBRA_SIMD_SCALAR};
        const char *best = umbra_simd_name();
        for (int i = 0; i < 2; i++) {
            if (i == 0 && strcmp(best, "avx512")) continue;        /* avx2 is already the best */
            if (i == 1 && !strcmp(best, "scalar")) continue;
            base_options(&opt, &bo, UMBRA_SHADOWS_NONE, bo.threads[0]);
            row_debug.simd = narrower[i];
            char method[64];
            snprintf(method, sizeof method, "none --simd %s", umbra_simd_level_name(narrower[i]));
            bench_row("B1", method, v1, tf8, &opt, bo.runs, &s, i ? "the portable scalar code" : "8 lanes");
        }
    }

    if (scene_wanted(&bo, "B2")) {
        peak_reset();
        for (int i = 0; i < bo.nthreads; i++) {
            base_options(&opt, &bo, UMBRA_SHADOWS_HALFANGLE, bo.threads[i]);
            if (bench_row("B2", "halfangle", v1, tf8, &opt, bo.runs, &s, NULL) == 0) ratio_ms[1][i] = s.med;
        }
    }

    if (scene_wanted(&bo, "B3")) {
        peak_reset();
        for (int i = 0; i < bo.nthreads; i++) {
            b3_options(&opt, &bo, bo.threads[i]);

            /* First frames: a new renderer each time, so the grid is built. */
            double t[MAX_RUNS], tl_ms[MAX_RUNS];
            umbra_stats st;
            if (first_frames("B3", v1, tf8, &opt, bo.runs, t, tl_ms, &st)) {
                failures++;
                continue;
            }
            double med = median_of(t, bo.runs);
            char notes[256];
            snprintf(notes, sizeof notes, "builds the grid: ms_light median %.1f, grid %.1f MiB, light samples %lld",
                     median_of(tl_ms, bo.runs), (double)st.light_bytes / (1 << 20), (long long)st.light_samples);
            print_row("B3", "lightvolume first", opt.threads, opt.width, opt.height, bo.runs, med,
                      min_of(t, bo.runs), (double)(st.samples + st.light_samples) / (med * 1e3),
                      peak_rss_mb(), notes);

            /* Cached frames, one renderer: first at B1's own view (so the
             * ratio to B1 compares like with like: B1's view looks along
             * a volume axis, and turned a few degrees the same frame
             * takes ~6% longer), then with the camera turned 1 degree a
             * frame, the grid still valid. */
            umbra_renderer *r = umbra_renderer_new();
            umbra_image *img = umbra_image_new(opt.width, opt.height);
            int ok = r && img && umbra_render(r, v1, tf8, &opt, img, &st) == 0;     /* builds */
            for (int turning = 0; ok && turning < 2; turning++) {
                int cached = 0;
                meter_reset();
                for (int k = 0; ok && k < bo.runs; k++) {
                    opt.azimuth = turning ? k + 1 : 0;
                    timed_begin();
                    ok = umbra_render(r, v1, tf8, &opt, img, &st) == 0;
                    t[k] = timed_end();
                    cached += st.light_cached;
                }
                if (!ok) break;
                if (!turning) save_png(img, "B3", "lightvolume", opt.threads);
                med = median_of(t, bo.runs);
                if (!turning) ratio_ms[2][i] = med;
                snprintf(notes, sizeof notes, "grid reused in %d/%d frames%s (%s, fixed world light)", cached, bo.runs,
                         cached == bo.runs ? "" : " -- EXPECTED ALL", turning ? "camera +1 deg/frame" : "B1's view");
                print_row("B3", turning ? "lightvolume turning" : "lightvolume cached", opt.threads,
                          opt.width, opt.height, bo.runs, med, min_of(t, bo.runs),
                          (double)(st.samples + st.light_samples) / (med * 1e3), peak_rss_mb(), notes);
            }
            umbra_renderer_free(r);
            umbra_image_free(img);
            if (!ok) { fprintf(stderr, "bench: B3 render failed: %s\n", umbra_error()); failures++; continue; }
        }
    }

    if (scene_wanted(&bo, "B3r")) {
        peak_reset();
        base_options(&opt, &bo, UMBRA_SHADOWS_RAYMARCH, bo.max_threads);
        opt.width = bo.width / 4 > 8 ? bo.width / 4 : 8;
        opt.height = bo.height / 4 > 8 ? bo.height / 4 : 8;
        umbra_renderer *r = umbra_renderer_new();
        if (r && run_series(r, v1, tf8, &opt, 1, 0, &s, "B3r", "raymarch") == 0) {
            char notes[200];
            snprintf(notes, sizeof notes, "1 render, no warm-up; samples %lld, shadow-ray samples %lld (%.0f per view sample)",
                     (long long)s.last.samples, (long long)s.last.light_samples,
                     s.last.samples ? (double)s.last.light_samples / (double)s.last.samples : 0.0);
            print_row("B3r", "raymarch", opt.threads, opt.width, opt.height, 1, s.med, s.min, s.msps,
                      peak_rss_mb(), notes);
        }
        umbra_renderer_free(r);
    }

    if (scene_wanted(&bo, "B7")) {
        peak_reset();
        base_options(&opt, &bo, UMBRA_SHADOWS_HALFANGLE, bo.max_threads);
        umbra_renderer *r = umbra_renderer_new();
        umbra_image *img = umbra_image_new(opt.width, opt.height);
        umbra_stats st;
        double t[36];
        int64_t samples = 0;
        int ok = r && img && umbra_render(r, v1, tf8, &opt, img, &st) == 0;   /* warm-up */
        double t_all = now_ms();
        meter_reset();
        for (int k = 0; ok && k < 36; k++) {
            opt.azimuth = 10.0 * k;
            timed_begin();
            ok = umbra_render(r, v1, tf8, &opt, img, &st) == 0;
            t[k] = timed_end();
            samples += st.samples + st.light_samples;
        }
        t_all = now_ms() - t_all;
        if (ok) {
            char notes[200];
            snprintf(notes, sizeof notes, "turntable az 0..350 step 10: total %.2f s, one renderer", t_all * 1e-3);
            save_png(img, "B7", "turntable_az350", opt.threads);
            print_row("B7", "halfangle turntable", opt.threads, opt.width, opt.height, 36, median_of(t, 36),
                      min_of(t, 36), (double)samples / (t_all * 1e3), peak_rss_mb(), notes);
        } else {
            fprintf(stderr, "bench: B7 render failed: %s\n", umbra_error());
            failures++;
        }
        umbra_image_free(img);
        umbra_renderer_free(r);
    }

    if (scene_wanted(&bo, "pairs")) {
        peak_reset();
        paired_rounds(&bo, v1, tf8);
    }

    umbra_volume_free(v1);
    v1 = NULL;

    if (scene_wanted(&bo, "B4")) {
        peak_reset();
        char path[1024];
        snprintf(path, sizeof path, "%s/bonsai/bonsai.vti", bo.data_dir);
        umbra_load_options lo;
        umbra_load_options_default(&lo);
        lo.quiet = 1;
        umbra_volume *vb = umbra_volume_load(path, &lo);
        if (!vb) {
            printf("B4 skipped: %s\n", umbra_error());
        } else {
            umbra_tf *tfb = vb->type == UMBRA_UINT16 ? make_tf(65535.0) : make_tf(255.0);
            char extra[160];
            snprintf(extra, sizeof extra, "bonsai %lldx%lldx%lld %s", (long long)vb->dims[0],
                     (long long)vb->dims[1], (long long)vb->dims[2], umbra_type_name(vb->type));
            for (int m = 0; tfb && m < 2; m++) {
                base_options(&opt, &bo, m ? UMBRA_SHADOWS_HALFANGLE : UMBRA_SHADOWS_NONE, bo.max_threads);
                bench_row("B4", m ? "halfangle" : "none", vb, tfb, &opt, bo.runs, &s, extra);
            }
            umbra_tf_free(tfb);
            umbra_volume_free(vb);
        }
    }

    if (scene_named(&bo, "LV")) {
        peak_reset();
        umbra_volume *vl = make_volume(SCENE_BLOBS, bo.n, UMBRA_UINT8);
        char what[160];
        snprintf(what, sizeof what, "B1's blobs over the floor, %d^3 uint8", bo.n);
        if (vl) lv_scene(&bo, "LV-B1", vl, tf8, BENCH_ELEVATION, what);
        umbra_volume_free(vl);
        static const char *const ct_tf[] = {"ct-skin", "ct-bone"};
        char path[1024];
        snprintf(path, sizeof path, "%s/totalseg_aorta_ct/ct_cropped.nii.gz", bo.data_dir);
        umbra_load_options lo;
        umbra_load_options_default(&lo);
        lo.quiet = 1;
        umbra_volume *vc = umbra_volume_load(path, &lo);
        if (!vc) printf("LV-CT skipped: %s\n", umbra_error());
        for (int i = 0; vc && i < 2; i++) {
            umbra_tf *tfc = umbra_tf_preset(ct_tf[i], vc);
            snprintf(what, sizeof what, "totalseg_aorta_ct %lldx%lldx%lld int16, --tf %s", (long long)vc->dims[0],
                     (long long)vc->dims[1], (long long)vc->dims[2], ct_tf[i]);
            if (tfc) lv_scene(&bo, i ? "LV-CTb" : "LV-CTs", vc, tfc, BENCH_ELEVATION, what);
            umbra_tf_free(tfc);
        }
        umbra_volume_free(vc);
    }

    if (scene_wanted(&bo, "B6")) {
        peak_reset();
        umbra_volume *v6 = make_volume(SCENE_SPARSE, bo.n, UMBRA_UINT8);
        if (!v6) { fprintf(stderr, "bench: cannot make the B6 volume: %s\n", umbra_error()); failures++; }
        else {
            char extra[96];
            snprintf(extra, sizeof extra, "%.1f%% of voxels zero", 100 * zero_fraction(v6));
            for (int m = 0; m < 2; m++)
                for (int i = 0; i < bo.nthreads; i++) {
                    base_options(&opt, &bo, m ? UMBRA_SHADOWS_HALFANGLE : UMBRA_SHADOWS_NONE, bo.threads[i]);
                    bench_row("B6", m ? "halfangle" : "none", v6, tf8, &opt, bo.runs, &s, extra);
                }
            /* What empty-space skipping saves: the same, sampling everything. */
            for (int m = 0; m < 2; m++) {
                base_options(&opt, &bo, m ? UMBRA_SHADOWS_HALFANGLE : UMBRA_SHADOWS_NONE, bo.max_threads);
                row_debug.no_empty_skip = 1;
                bench_row("B6", m ? "halfangle, no skip" : "none, no skip", v6, tf8, &opt, bo.runs, &s,
                          "umbra_debug_options.no_empty_skip = 1");
            }
            umbra_volume_free(v6);
        }
    }

    if (scene_wanted(&bo, "B5")) {
        /* Last, with everything else freed, so the peak is this scene's.
         * glibc keeps freed heap (the earlier scenes' renderers' arrays)
         * mapped: hand it back first, or it counts towards this peak. */
#ifdef __GLIBC__
        malloc_trim(0);
#endif
        peak_reset();
        double rss0 = rss_mb();
        int n5 = bo.quick ? bo.n : 2 * bo.n;
        double t0 = now_ms();
        umbra_volume *v5 = make_volume(SCENE_BLOBS, n5, UMBRA_UINT16);
        double tg = now_ms() - t0;
        umbra_tf *tf16 = make_tf(65535.0);
        if (!v5 || !tf16) { fprintf(stderr, "bench: cannot make the B5 volume: %s\n", umbra_error()); failures++; }
        else {
            base_options(&opt, &bo, UMBRA_SHADOWS_NONE, bo.max_threads);
            umbra_renderer *r = umbra_renderer_new();
            if (r && run_series(r, v5, tf16, &opt, bo.runs, 1, &s, "B5", "none") == 0) {
                double vol_mb = (double)umbra_volume_bytes(v5) / (1 << 20);
                double img_mb = (double)opt.width * opt.height * 4 * sizeof(float) / (1 << 20);
                double peak = peak_rss_mb();
                char notes[256];
                snprintf(notes, sizeof notes,
                         "%d^3 uint16 made in %.0f ms; volume %.1f MiB + image %.1f MiB; peak/(vol+img) = %.3f, "
                         "(peak - %.1f MiB before)/(vol+img) = %.3f",
                         n5, tg, vol_mb, img_mb, peak / (vol_mb + img_mb), rss0,
                         (peak - rss0) / (vol_mb + img_mb));
                print_row("B5", "none (uint16)", opt.threads, opt.width, opt.height, bo.runs, s.med, s.min,
                          s.msps, peak, notes);
            }
            umbra_renderer_free(r);
        }
        umbra_tf_free(tf16);
        umbra_volume_free(v5);
    }

    if (scene_wanted(&bo, "cli")) cli_scene(&bo);

    if (roof.samples_per_s > 0 && nb1 > 0) {
        /* Against the fastest sampler this CPU runs (the renderer's own):
         * the widest vector kernels, else the scalar one. */
        const int simd = roof.simd_samples_per_s > 0;
        const double tri = simd ? roof.simd_samples_per_s : roof.samples_per_s;
        const double shaded = simd ? roof.simd_shaded_per_s : roof.shaded_per_s;
        printf("\n# B1 against the roofline (single-core samples/s of the %s sampler, the renderer's own)\n",
               roof.simd_name);
        for (int i = 0; i < nb1; i++) {
            double per_core = b1[i].msps * 1e6 / b1[i].threads;
            printf("#   B1 none, %d thread%s: %.2f Msamples/s per core = %.1f%% of %.1f M trilinear/s, "
                   "%.1f%% of %.1f M sample+gradient/s\n",
                   b1[i].threads, b1[i].threads > 1 ? "s" : "", per_core * 1e-6,
                   100 * per_core / tri, tri * 1e-6, 100 * per_core / shaded, shaded * 1e-6);
        }
    }
    if (ratio_ms[0][0] > 0 && (ratio_ms[1][0] > 0 || ratio_ms[2][0] > 0)) {
        printf("\n# Shadows against B1 (the same view and thread count; the rows' medians: see the paired rounds)\n");
        for (int i = 0; i < bo.nthreads; i++) {
            if (!(ratio_ms[0][i] > 0)) continue;
            printf("#   %d thread%s:", bo.threads[i], bo.threads[i] > 1 ? "s" : "");
            if (ratio_ms[1][i] > 0) printf(" B2 halfangle %.2fx", ratio_ms[1][i] / ratio_ms[0][i]);
            if (ratio_ms[2][i] > 0) printf(" B3 lightvolume cached %.2fx", ratio_ms[2][i] / ratio_ms[0][i]);
            printf("\n");
        }
    }
    fputs(pairs_report, stdout);
    umbra_tf_free(tf8);
    if (failures) fprintf(stderr, "umbra_bench: %d render%s failed\n", failures, failures > 1 ? "s" : "");
    return failures ? 1 : 0;
}
