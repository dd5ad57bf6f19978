/* umbra.c -- the command-line tool (DESIGN 7): render, info, probe, demo,
 * presets. Every failure prints one sentence to stderr and exits 1; an
 * output file is only ever replaced whole. */
#include "base/atomic.h"
#include "umbra.h"
#include "base/sys.h"
#include "base/files.h"
#include "scene.h"
#include "view.h"

#include <errno.h>
#include <float.h>
#include <stdarg.h>
#include <stdint.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

/* From the library (not public API): remove temporary output files. */
void um_atomic_cleanup_all(void);

static const char *usage_text =
"umbra " UMBRA_VERSION " -- a volume renderer with volumetric shadows\n"
"\n"
"usage:\n"
"  umbra render INPUT -o OUT.png|OUT.pfm [options]   render a volume\n"
"  umbra view INPUT [options]                       interactive viewer (an SDL2 window)\n"
"  umbra info INPUT [--json] [input options]        dims, type, spacing, range, mean\n"
"  umbra probe INPUT X Y Z [input options]          trilinear value at index coords\n"
"  umbra demo [-o OUT.png] [options]                render the built-in procedural cloud\n"
"  umbra convert INPUT OUT.nrrd [input options]     write any readable volume as NRRD\n"
"  umbra presets                                    list the transfer-function presets\n"
"  umbra help | --help | --version\n"
"\n"
"Input formats: .nrrd/.nhdr (NRRD, Teem), .mhd/.mha (MetaImage), .nii/.nii.gz/.hdr (NIfTI,\n"
"ANALYZE), .vti (VTK XML image), .vtk (VTK legacy structured points), DICOM (a .dcm file or a\n"
"folder: the series, via GDCM), .tif/.tiff (a multi-page file or a folder of slices), .vvd\n"
"and .dat (Voreen, Inviwo), and headerless raw (--raw).\n"
"\n"
"input options:\n"
"  --raw NX,NY,NZ,TYPE[,little|big]  headerless raw input; TYPE is one of uint8 int8\n"
"                           uint16 int16 uint32 int32 float32 float64 (default little)\n"
"  --spacing SX,SY,SZ       voxel spacing (overrides the file's)\n"
"  --origin X,Y,Z           world position of voxel 0,0,0 (overrides the file's)\n"
"  --array NAME             the array to read from a file with several (VTK)\n"
"\n"
"render options:\n"
"  -o, --output FILE        output image: .png (8-bit sRGB) or .pfm (linear float)\n"
"  --tf PRESET|FILE         transfer function: a preset (umbra presets) or a ParaView\n"
"                           colour-map JSON file (default gray)\n"
"  --shadows none|halfangle|lightvolume|raymarch   (default halfangle)\n"
"  --shading isotropic|phong|hybrid|phase          (default phong; demo: isotropic)\n"
"  --ambient KA --diffuse KD --specular KS --shininess P   (default 0.2 0.8 0.3 32)\n"
"  --two-sided              light both sides of surfaces (phong, hybrid)\n"
"  --gradient-scale G       hybrid: weight of phong = |gradient| * G (default: 1 at a\n"
"                           gradient of a tenth of the data range per voxel)\n"
"  --size WxH               image size (default 512x512; at most 32768 a side)\n"
"  --step S                 view-ray sample spacing in voxels (default 0.5)\n"
"  --opacity-unit D         the TF's reference length d_ref, world units\n"
"                           (default: the smallest voxel spacing)\n"
"  --ert A                  early ray termination opacity (default 0.99)\n"
"  --no-empty-skip          testing: sample empty space too (slower; the same image)\n"
"  --simd auto|scalar|avx2|avx512\n"
"                           testing: the widest vector code to use (default auto: the\n"
"                           widest this CPU has); every level gives the same image\n"
"  --view AZ,EL             camera azimuth,elevation in degrees (default 0,0 = from -y)\n"
"  --view-dir X,Y,Z         or: the direction the camera looks (eye into the scene)\n"
"  --up X,Y,Z               the camera's up vector (default 0,0,1)\n"
"  --parallel-scale S       orthographic: half the image height in world units\n"
"                           (default: half the bounding-box diagonal)\n"
"  --zoom Z                 magnify by Z (default 1)\n"
"  --pan X,Y                move the view along the image's right and up, in units of\n"
"                           half the image height (default 0,0)\n"
"  --perspective FOV        perspective camera with this vertical field of view\n"
"  --light-elevation DEG    light angle above the view direction (default 45)\n"
"  --light-azimuth DEG      light angle to the right of the view direction (default 0)\n"
"  --light-dir X,Y,Z        or: world direction towards the light\n"
"  --light-intensity I      (default 1)\n"
"  --light-color R,G,B      (default 1,1,1)\n"
"  --density-scale S        physical mode: the TF opacity is a density, extinction\n"
"                           S * density per world unit\n"
"  --phase-g G              Henyey-Greenstein g for --shading phase (default 0)\n"
"  --light-buffer N         halfangle: light buffer size (default: the image's, at most\n"
"                           1.5 texels per voxel across the volume)\n"
"  --light-blur R           halfangle: forward scattering, the light spreading by R\n"
"                           light-buffer texels per voxel of depth (default 0)\n"
"  --chromatic              coloured light attenuation (light takes the medium's hue)\n"
"  --light-grid-scale F     lightvolume: light grid nodes per voxel (default 1;\n"
"                           0.5 halves the resolution, 2 doubles it)\n"
"  --background R,G,B       (default 0,0,0)\n"
"  --alpha                  PNG with an alpha channel instead of the background\n"
"  --threads N              threads for the render and the loader's statistics\n"
"                           (default: all cores; at most 64)\n"
"  --stats                  print one JSON line of timings, counts and peak memory\n"
"  --quiet                  no warnings or progress on stderr\n"
"  --scene FILE.json        read options from a scene file (keys are the option names\n"
"                           without dashes, \"input\" the volume, \"output\" the image;\n"
"                           its relative paths are relative to it); later options win\n"
"  --save-scene FILE.json   write this command's options as a scene file\n"
"\n"
"view options (umbra view takes every input and render option; --size is the image):\n"
"  --script FILE            replay events from FILE (lines: drag|pan|light X0 Y0 X1 Y1 STEPS [MS],\n"
"                           wheel N, key K, wait MS, refine [MS], screenshot OUT.png, mark TEXT,\n"
"                           quit)\n"
"  --frame-log              print one JSON line per frame shown (size, level, ms) on stdout\n"
"  in the window: left drag orbit, right drag pan, wheel zoom, shift+drag the light;\n"
"  keys s shadows, m shading, t TF preset, p screenshot (umbra-view-NNN.png), r reset,\n"
"  h help, q/Esc quit; drag the opacity points in the TF strip at the bottom\n"
"\n"
"Output files (images, --save-scene, convert): written whole or not at all, to\n"
"NAME.tmp-PID-XXXXXX beside NAME and renamed over it; an interrupted umbra removes it,\n"
"and one left by a killed umbra (whose PID is gone) is removed by the next umbra that\n"
"writes NAME. A symlink is followed: its target is written and the link kept. Only\n"
"regular files are written: a FIFO, device, socket or folder as the output is refused.\n"
"\n"
"Numbers: every value is read whole and must be a finite number within its option's\n"
"range; one that overflows (or is inf or nan) is refused.\n"
"\n"
"Limits: images up to 32768 pixels a side; a volume or image that would not fit in\n"
"the available memory (the least of MemAvailable, the room under ulimit -v and -d,\n"
"and the room under the cgroup's memory limit) is refused before anything is\n"
"allocated; steps below 0.001 voxels and more than 10 million half-angle slices are\n"
"refused. A file whose data cannot hold what its header claims (raw data shorter\n"
"than the volume, text with fewer values, compressed data beyond zlib's 1032:1) is\n"
"refused before allocation.\n"
"DICOM is decoded by GDCM in a child process limited to 1 GiB plus 32 times the\n"
"series' bytes of memory.\n";

static const char *prog_cmd = "umbra";

static int fail(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

static int fail(const char *fmt, ...)
{
    va_list ap;
    fprintf(stderr, "%s: ", prog_cmd);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    return 1;
}

/* Every signal whose default action ends the process and that a handler
 * may catch (not the faults, which belong to the sanitizers): the
 * temporary output file is removed first, then the signal kills as it
 * would have. */
static const int fatal_signals[] = {
    SIGHUP, SIGINT, SIGQUIT, SIGTERM, SIGUSR1, SIGUSR2, SIGALRM, SIGPIPE, SIGVTALRM, SIGPROF,
    SIGXCPU, SIGXFSZ,
#ifdef SIGPWR
    SIGPWR,
#endif
#ifdef SIGSTKFLT
    SIGSTKFLT,
#endif
#ifdef SIGPOLL
    SIGPOLL,
#endif
};

static void on_signal(int sig)
{
    um_atomic_cleanup_all();
    signal(sig, SIG_DFL);
    raise(sig);       /* delivered, by the default action, when the handler returns */
}

/* A signal ignored by whoever started umbra (nohup, a shell's background
 * job) stays ignored. */
static void catch_fatal_signals(void)
{
    for (size_t i = 0; i < sizeof fatal_signals / sizeof fatal_signals[0]; i++) {
        struct sigaction old, sa;
        if (sigaction(fatal_signals[i], NULL, &old) != 0 || old.sa_handler == SIG_IGN) continue;
        memset(&sa, 0, sizeof sa);
        sa.sa_handler = on_signal;
        sigfillset(&sa.sa_mask);
        sigaction(fatal_signals[i], &sa, NULL);
    }
}

/* ---- argument parsing ---- */

/* Numbers are read whole: no copy into a fixed buffer that could cut a
 * long argument, no value that overflows (inf, or beyond a double's range)
 * or is not a number, and each option's range is checked by its caller. */

enum { NUM_OK, NUM_NONE, NUM_RANGE, NUM_INFINITE };

/* One number at s, ending at *end: NUM_OK, NUM_NONE if there is none,
 * NUM_RANGE if it overflows (or underflows) a double, NUM_INFINITE for inf
 * and nan. */
static int scan_double(const char *s, char **end, double *out)
{
    errno = 0;
    double v = strtod(s, end);
    if (*end == s) return NUM_NONE;
    if (errno == ERANGE) return NUM_RANGE;
    if (!isfinite(v)) return NUM_INFINITE;
    *out = v;
    return NUM_OK;
}

static const char *const num_problem[] = {"", "", "is out of range", "is not a finite number"};

static int parse_number(const char *opt, const char *s, double *out)
{
    char *end;
    double v;
    int st = scan_double(s, &end, &v);
    if (st == NUM_OK && *end == '\0') { *out = v; return 0; }
    if (st != NUM_NONE && *end == '\0') return fail("%s: '%s' %s", opt, s, num_problem[st]);
    return fail("%s expects a number, not '%s'", opt, s);
}

/* Up to 60 characters of s, for messages about arguments of any length. */
static const char *shown(const char *s, char buf[80])
{
    size_t n = strlen(s);
    if (n <= 60) return s;
    snprintf(buf, 80, "%.28s...%s (%zu characters)", s, s + n - 12, n);
    return buf;
}

/* Exactly n comma-separated numbers, each within [lo, hi]. */
static int parse_list_in(const char *opt, const char *s, double *out, int n, double lo, double hi)
{
    char show[80];
    const char *p = s;
    for (int i = 0; i < n; i++) {
        char *end;
        double v;
        int st = scan_double(p, &end, &v);
        if (st == NUM_NONE) break;
        if (st != NUM_OK) {
            if (*end != (i == n - 1 ? '\0' : ',')) break;
            return fail("%s: value %d of '%s' %s", opt, i + 1, shown(s, show), num_problem[st]);
        }
        if (*end != (i == n - 1 ? '\0' : ',')) break;
        if (v < lo || v > hi)
            return fail("%s: value %d of '%s' must be between %g and %g", opt, i + 1, shown(s, show), lo, hi);
        out[i] = v;
        p = end + 1;
        if (i == n - 1) return 0;
    }
    return fail("%s expects %d comma-separated numbers, not '%s'", opt, n, shown(s, show));
}

static int parse_list(const char *opt, const char *s, double *out, int n)
{
    return parse_list_in(opt, s, out, n, -DBL_MAX, DBL_MAX);
}

static int parse_int(const char *opt, const char *s, int lo, int hi, int *out)
{
    double v;
    if (parse_number(opt, s, &v)) return 1;
    if (v != floor(v) || v < lo || v > hi) return fail("%s expects a whole number from %d to %d, not '%s'", opt, lo, hi, s);
    *out = (int)v;
    return 0;
}

/* Decimal digits only (no sign, no spaces), at most max; 0 or -1. */
static int scan_count(const char *s, const char **end, long long max, long long *out)
{
    long long v = 0;
    const char *p = s;
    for (; *p >= '0' && *p <= '9'; p++) {
        if (v > (max - (*p - '0')) / 10) v = max + 1;    /* saturate: out of range */
        else v = v * 10 + (*p - '0');
    }
    *end = p;
    if (p == s || v > max) return -1;
    *out = v;
    return 0;
}

/* WxH, each side from 1 to 32768. */
static int parse_size(const char *s, int *w, int *h)
{
    char show[80];
    const char *p;
    long long a, b;
    if (scan_count(s, &p, 32768, &a) || a < 1 || *p != 'x' ||
        scan_count(p + 1, &p, 32768, &b) || b < 1 || *p != '\0')
        return fail("--size expects WxH with each side from 1 to 32768, not '%s'", shown(s, show));
    *w = (int)a;
    *h = (int)b;
    return 0;
}

static int parse_raw(const char *s, umbra_load_options *lo)
{
    char show[80];
    const char *p = s;
    for (int a = 0; a < 3; a++) {
        long long v;
        const char *end;
        if (scan_count(p, &end, INT32_MAX, &v) || v < 1 || *end != ',') {
            while (*end && *end != ',') end++;
            return fail("--raw: dimension '%.*s' is not a whole number from 1 to %d (NX,NY,NZ,TYPE[,little|big])",
                        (int)(end - p > 40 ? 40 : end - p), p, INT32_MAX);
        }
        lo->raw_dims[a] = v;
        p = end + 1;
    }
    const char *comma = strchr(p, ',');
    size_t nt = comma ? (size_t)(comma - p) : strlen(p);
    char type[16];
    if (nt >= sizeof type || (memcpy(type, p, nt), type[nt] = '\0', umbra_type_parse(type, &lo->raw_type)))
        return fail("--raw: unknown type '%.*s' (uint8 int8 uint16 int16 uint32 int32 float32 float64)",
                    (int)(nt > 40 ? 40 : nt), p);
    if (comma) {
        if (!strcmp(comma + 1, "big")) lo->raw_big_endian = 1;
        else if (strcmp(comma + 1, "little"))
            return fail("--raw: byte order must be little or big, not '%s'", shown(comma + 1, show));
    }
    lo->raw = 1;
    return 0;
}

typedef struct {
    const char *input, *output, *tf;
    umbra_load_options load;
    umbra_render_options ro;
    umbra_debug_options debug;
    double background[3];
    int alpha, stats, json, quiet;
    int positional_count;
    const char *positional[4];
} cli;

/* Parse one option at argv[*i]; returns 0, 1 on error, or -1 if unknown. */
static int parse_option(cli *c, int argc, char **argv, int *i)
{
    const char *o = argv[*i];
#define NEXT() ((*i + 1 < argc) ? argv[++*i] : (fail("%s needs a value", o), (char *)NULL))
    const char *v;
    umbra_render_options *r = &c->ro;
    if (!strcmp(o, "--raw")) { if (!(v = NEXT())) return 1; return parse_raw(v, &c->load); }
    if (!strcmp(o, "--spacing")) {
        if (!(v = NEXT()) || parse_list(o, v, c->load.spacing, 3)) return 1;
        for (int a = 0; a < 3; a++)
            if (!(c->load.spacing[a] > 0)) return fail("--spacing values must be positive");
        c->load.have_spacing = 1;
        return 0;
    }
    if (!strcmp(o, "--origin")) { if (!(v = NEXT()) || parse_list(o, v, c->load.origin, 3)) return 1; c->load.have_origin = 1; return 0; }
    if (!strcmp(o, "--array")) { if (!(c->load.array = NEXT())) return 1; return 0; }
    if (!strcmp(o, "--quiet")) { c->quiet = c->load.quiet = 1; return 0; }
    if (!strcmp(o, "--json")) { c->json = 1; return 0; }
    if (!strcmp(o, "-o") || !strcmp(o, "--output")) { if (!(c->output = NEXT())) return 1; return 0; }
    if (!strcmp(o, "--tf")) { if (!(c->tf = NEXT())) return 1; return 0; }
    if (!strcmp(o, "--shadows")) {
        if (!(v = NEXT())) return 1;
        if (umbra_shadows_parse(v, &r->shadows)) return fail("--shadows must be none, halfangle, lightvolume or raymarch, not '%s'", v);
        return 0;
    }
    if (!strcmp(o, "--shading")) {
        if (!(v = NEXT())) return 1;
        if (umbra_shading_parse(v, &r->shading)) return fail("--shading must be isotropic, phong, hybrid or phase, not '%s'", v);
        return 0;
    }
    struct { const char *name; double *dst; double lo, hi; } nums[] = {
        {"--ambient", &r->ambient, 0, 1e6}, {"--diffuse", &r->diffuse, 0, 1e6},
        {"--specular", &r->specular, 0, 1e6}, {"--shininess", &r->shininess, 0, 1e6},
        {"--gradient-scale", &r->gradient_scale, 0, 1e30}, {"--step", &r->step, 1e-3, 1e6},
        {"--opacity-unit", &r->opacity_unit, 1e-30, 1e30}, {"--ert", &r->ert_threshold, 1e-6, 1},
        {"--parallel-scale", &r->parallel_scale, 1e-30, 1e30}, {"--zoom", &r->zoom, 1e-6, 1e6},
        {"--perspective", &r->perspective_fov, 1e-3, 179}, {"--light-elevation", &r->light_elevation, -360, 360},
        {"--light-azimuth", &r->light_azimuth, -360, 360}, {"--light-intensity", &r->light_intensity, 0, 1e6},
        {"--density-scale", &r->density_scale, 1e-30, 1e30}, {"--phase-g", &r->phase_g, -0.999, 0.999},
        {"--light-blur", &r->light_blur, 0, 1000}, {"--light-grid-scale", &r->light_grid_scale, 0.01, 8},
    };
    for (size_t k = 0; k < sizeof nums / sizeof nums[0]; k++) {
        if (strcmp(o, nums[k].name)) continue;
        if (!(v = NEXT()) || parse_number(o, v, nums[k].dst)) return 1;
        if (*nums[k].dst < nums[k].lo || *nums[k].dst > nums[k].hi)
            return fail("%s must be between %g and %g, not %s", o, nums[k].lo, nums[k].hi, v);
        return 0;
    }
    /* Directions: components whose squares and sums stay finite and
     * normal, so that normalizing one can neither overflow nor divide by
     * nothing. */
    struct { const char *name; double *dst; int *flag; int direction; double lo, hi; } vecs[] = {
        {"--view-dir", r->view_dir, &r->have_view_dir, 1, -1e100, 1e100},
        {"--up", r->up, NULL, 1, -1e100, 1e100},
        {"--light-dir", r->light_dir, &r->have_light_dir, 1, -1e100, 1e100},
        {"--light-color", r->light_color, NULL, 0, 0, 1e6},
        {"--background", c->background, NULL, 0, 0, 1e6},
    };
    for (size_t k = 0; k < sizeof vecs / sizeof vecs[0]; k++) {
        if (strcmp(o, vecs[k].name)) continue;
        double *d = vecs[k].dst;
        if (!(v = NEXT()) || parse_list_in(o, v, d, 3, vecs[k].lo, vecs[k].hi)) return 1;
        if (vecs[k].flag) *vecs[k].flag = 1;
        if (vecs[k].direction && !(d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > 1e-200))
            return fail("%s must not be the zero vector (or one too short to have a direction)", o);
        return 0;
    }
    if (!strcmp(o, "--pan")) {
        if (!(v = NEXT()) || parse_list_in(o, v, r->pan, 2, -1e6, 1e6)) return 1;
        return 0;
    }
    if (!strcmp(o, "--view")) {
        double ae[2];
        if (!(v = NEXT()) || parse_list_in(o, v, ae, 2, -1e6, 1e6)) return 1;
        r->azimuth = ae[0];
        r->elevation = ae[1];
        return 0;
    }
    if (!strcmp(o, "--size")) {
        int w = 0, h = 0;
        if (!(v = NEXT()) || parse_size(v, &w, &h)) return 1;
        r->width = w;
        r->height = h;
        return 0;
    }
    if (!strcmp(o, "--threads")) {     /* the render's, and the loader's statistics' */
        if (!(v = NEXT())) return 1;
        if (parse_int(o, v, 1, 64, &r->threads)) return 1;
        c->load.threads = r->threads;
        return 0;
    }
    if (!strcmp(o, "--light-buffer")) { if (!(v = NEXT())) return 1; return parse_int(o, v, 2, 32768, &r->light_buffer); }
    if (!strcmp(o, "--two-sided")) { r->two_sided = 1; return 0; }
    if (!strcmp(o, "--no-empty-skip")) { c->debug.no_empty_skip = 1; return 0; }
    if (!strcmp(o, "--simd")) {
        if (!(v = NEXT())) return 1;
        if (umbra_simd_level_parse(v, &c->debug.simd)) return fail("--simd must be auto, scalar, avx2 or avx512, not '%s'", v);
        return 0;
    }
    if (!strcmp(o, "--chromatic")) { r->chromatic = 1; return 0; }
    if (!strcmp(o, "--alpha")) { c->alpha = 1; return 0; }
    if (!strcmp(o, "--stats")) { c->stats = 1; return 0; }
    return -1;
#undef NEXT
}

static int parse_args(cli *c, int argc, char **argv, int first)
{
    for (int i = first; i < argc; i++) {
        const char *a = argv[i];
        if (a[0] == '-' && a[1] != '\0' && !(a[1] >= '0' && a[1] <= '9') && a[1] != '.') {
            int rc = parse_option(c, argc, argv, &i);
            if (rc > 0) return 1;
            if (rc < 0) return fail("unknown option '%s' (see umbra --help)", a);
        } else {
            if (c->positional_count == 4) return fail("too many arguments ('%s')", a);
            c->positional[c->positional_count++] = a;
        }
    }
    return 0;
}

static void cli_init(cli *c)
{
    memset(c, 0, sizeof *c);
    umbra_load_options_default(&c->load);
    umbra_render_options_default(&c->ro);
}

#ifdef UMBRA_NO_MAIN
/* For tests without exec (fuzz/fuzz_cli.c compiles this file with
 * -DUMBRA_NO_MAIN): parse argv[first..] as the commands do; 0, or 1 after
 * printing the error. */
int um_cli_parse(int argc, char **argv, int first)
{
    cli c;
    cli_init(&c);
    return parse_args(&c, argc, argv, first);
}
#endif

/* --save-scene: the expanded options of this command (set by main). */
static const char *save_scene_path;
static int scene_argc;
static char **scene_argv;

static int maybe_save_scene(void)
{
    char err[1024] = "";
    if (save_scene_path && scene_save(save_scene_path, scene_argc, scene_argv, err, sizeof err))
        return fail("%s", err);
    return 0;
}

/* Progress on stderr for renders that take more than a second, when
 * stderr is a terminal. */
typedef struct { double start, last; int shown; } progress_state;

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void show_progress(void *user, const char *phase, double fraction)
{
    progress_state *p = user;
    double t = now_s();
    if (t - p->start < 1.0 || t - p->last < 0.25) return;
    p->last = t;
    p->shown = 1;
    fprintf(stderr, "\rumbra: %s %3.0f%%   ", phase, 100 * fraction);
}

static umbra_volume *load_input(cli *c)
{
    umbra_volume *vol = umbra_volume_load(c->input, &c->load);
    if (!vol) fail("%s", umbra_error());
    return vol;
}

/* ---- commands ---- */

/* This process's peak resident set (VmHWM) in MiB, -1 where unknown. Not
 * getrusage's ru_maxrss: after exec that also counts the parent's. */
static double peak_rss_mib(void)
{
    FILE *f = fopen("/proc/self/status", "r");
    char line[256];
    double kb = -1;
    while (f && fgets(line, sizeof line, f))
        if (!strncmp(line, "VmHWM:", 6)) kb = strtod(line + 6, NULL);
    if (f) fclose(f);
    return kb < 0 ? -1 : kb / 1024.0;
}

static void print_stats(const umbra_volume *vol, const umbra_render_options *ro, const umbra_stats *st)
{
    double secs = st->ms_render > 0 ? st->ms_render / 1e3 : 1e-9;
    printf("{\"dims\":[%lld,%lld,%lld],\"type\":\"%s\",\"size\":[%d,%d],\"shadows\":\"%s\","
           "\"shading\":\"%s\",\"step\":%g,\"threads\":%d,"
           "\"ms_setup\":%.3f,\"ms_light\":%.3f,\"ms_render\":%.3f,\"ms_total\":%.3f,"
           "\"rays\":%lld,\"samples\":%lld,\"light_samples\":%lld,\"samples_per_second\":%.4g,"
           "\"light_bytes\":%zu,\"light_cached\":%s,\"simd\":\"%s\",\"peak_rss_mib\":%.1f}\n",
           (long long)vol->dims[0], (long long)vol->dims[1], (long long)vol->dims[2],
           umbra_type_name(vol->type), ro->width, ro->height, umbra_shadows_name(ro->shadows),
           umbra_shading_name(ro->shading), ro->step, st->threads,
           st->ms_setup, st->ms_light, st->ms_render, st->ms_total,
           (long long)st->rays, (long long)st->samples, (long long)st->light_samples,
           (double)(st->samples + st->light_samples) / secs, st->light_bytes,
           st->light_cached ? "true" : "false", st->simd ? st->simd : "scalar", peak_rss_mib());
}

static int render_and_write(cli *c, const umbra_volume *vol, const char *tfname)
{
    umbra_tf *tf = umbra_tf_from_arg(tfname, vol);
    if (!tf) return fail("%s", umbra_error());
    if (tf->ignored_gradient && !c->quiet)
        fprintf(stderr, "umbra: warning: '%s' has a gradient opacity, which umbra does not apply\n", tfname);
    umbra_image *img = umbra_image_new(c->ro.width, c->ro.height);
    umbra_renderer *r = umbra_renderer_new();
    umbra_stats st;
    int rc = 1;
    progress_state prog = {now_s(), 0, 0};
    if (!c->quiet && isatty(2)) {
        c->ro.progress = show_progress;
        c->ro.progress_user = &prog;
    }
    if (!img || !r || umbra_renderer_set_debug(r, &c->debug)) { fail("%s", umbra_error()); goto done; }
    int failed = umbra_render(r, vol, tf, &c->ro, img, &st);
    if (prog.shown) fputs("\r                              \r", stderr);
    if (failed) { fail("%s", umbra_error()); goto done; }
    if (umbra_image_write(img, c->output, c->background, c->alpha)) { fail("%s", umbra_error()); goto done; }
    if (c->stats) { print_stats(vol, &c->ro, &st); fflush(stdout); }
    rc = 0;
done:
    umbra_renderer_free(r);
    umbra_image_free(img);
    umbra_tf_free(tf);
    return rc;
}

static int cmd_render(int argc, char **argv)
{
    cli c;
    cli_init(&c);
    if (parse_args(&c, argc, argv, 2)) return 1;
    if (c.positional_count != 1) return fail("render needs one INPUT (usage: umbra render INPUT -o OUT.png)");
    if (!c.output) return fail("render needs an output: -o OUT.png or -o OUT.pfm");
    c.input = c.positional[0];
    if (maybe_save_scene()) return 1;
    umbra_volume *vol = load_input(&c);
    if (!vol) return 1;
    int rc = render_and_write(&c, vol, c.tf ? c.tf : "gray");
    umbra_volume_free(vol);
    return rc;
}

/* For umbra view (tools/view.c, see view.h): parse and load as cmd_render. */
int cli_view_setup(int argc, char **argv, view_args *va, umbra_volume **vol)
{
    cli c;
    cli_init(&c);
    if (parse_args(&c, argc, argv, 2)) return 1;
    if (c.positional_count != 1) return fail("view needs one INPUT (usage: umbra view INPUT [options])");
    c.input = c.positional[0];
    if (maybe_save_scene()) return 1;
    if (!(*vol = load_input(&c))) return 1;
    va->input = c.input;
    va->tf = c.tf ? c.tf : "gray";
    va->load = c.load;
    va->ro = c.ro;
    va->debug = c.debug;
    memcpy(va->background, c.background, sizeof va->background);
    va->alpha = c.alpha;
    va->quiet = c.quiet;
    return 0;
}

static int cmd_demo(int argc, char **argv)
{
    cli c;
    cli_init(&c);
    /* A cumulus in the afternoon sun: warm light from the upper right, the
     * sky's blue behind, shadowed undersides. */
    c.ro.shading = UMBRA_SHADING_ISOTROPIC;
    c.ro.ambient = 0.25;
    c.ro.diffuse = 1.0;
    c.ro.light_elevation = 55;
    c.ro.light_azimuth = 40;
    c.ro.light_color[0] = 1.0; c.ro.light_color[1] = 0.95; c.ro.light_color[2] = 0.85;
    c.ro.light_intensity = 1.15;
    c.ro.elevation = 12;
    c.ro.zoom = 1.6;
    c.background[0] = 0.32; c.background[1] = 0.50; c.background[2] = 0.78;
    if (parse_args(&c, argc, argv, 2)) return 1;
    if (c.positional_count) return fail("demo takes no input file (it makes its own)");
    if (!c.output) c.output = "umbra-demo.png";
    if (maybe_save_scene()) return 1;
    umbra_volume *vol = umbra_demo_cloud(160);
    if (!vol) return fail("%s", umbra_error());
    vol->spacing[0] = vol->spacing[1] = vol->spacing[2] = 1.0 / 159;
    int rc = render_and_write(&c, vol, c.tf ? c.tf : "cloud");
    if (!rc && !c.quiet) fprintf(stderr, "umbra: wrote %s\n", c.output);
    umbra_volume_free(vol);
    return rc;
}

static int cmd_info(int argc, char **argv)
{
    cli c;
    cli_init(&c);
    if (parse_args(&c, argc, argv, 2)) return 1;
    if (c.positional_count != 1) return fail("info needs one INPUT");
    c.input = c.positional[0];
    umbra_volume *vol = load_input(&c);
    if (!vol) return 1;
    const double *s = vol->spacing, *o = vol->origin;
    if (c.json) {
        printf("{\"file\":\"");
        for (const char *p = c.input; *p; p++) {
            if (*p == '"' || *p == '\\') putchar('\\');
            if ((unsigned char)*p >= 0x20) putchar(*p);
        }
        printf("\",\"dims\":[%lld,%lld,%lld],\"type\":\"%s\",\"spacing\":[%.9g,%.9g,%.9g],"
               "\"origin\":[%.9g,%.9g,%.9g],\"range\":[%.9g,%.9g],\"mean\":%.9g,"
               "\"percentiles\":{\"p01\":%.9g,\"p99\":%.9g},\"bytes\":%zu,\"index_to_world\":[",
               (long long)vol->dims[0], (long long)vol->dims[1], (long long)vol->dims[2],
               umbra_type_name(vol->type), s[0], s[1], s[2], o[0], o[1], o[2],
               vol->min, vol->max, vol->mean, vol->p01, vol->p99, umbra_volume_bytes(vol));
        for (int r = 0; r < 4; r++)
            printf("%s[%.9g,%.9g,%.9g,%.9g]", r ? "," : "",
                   r < 3 ? vol->directions[r][0] * s[0] : 0, r < 3 ? vol->directions[r][1] * s[1] : 0,
                   r < 3 ? vol->directions[r][2] * s[2] : 0, r < 3 ? o[r] : 1);
        printf("]}\n");
    } else {
        printf("file:     %s\n", c.input);
        printf("dims:     %lld x %lld x %lld\n", (long long)vol->dims[0], (long long)vol->dims[1], (long long)vol->dims[2]);
        printf("type:     %s (%zu bytes)\n", umbra_type_name(vol->type), umbra_volume_bytes(vol));
        printf("spacing:  %.9g %.9g %.9g\n", s[0], s[1], s[2]);
        printf("origin:   %.9g %.9g %.9g\n", o[0], o[1], o[2]);
        printf("range:    %.9g .. %.9g\n", vol->min, vol->max);
        printf("mean:     %.9g\n", vol->mean);
        printf("p01..p99: %.9g .. %.9g\n", vol->p01, vol->p99);
        printf("index to world:\n");
        for (int r = 0; r < 3; r++)
            printf("  %12.6g %12.6g %12.6g %12.6g\n", vol->directions[r][0] * s[0],
                   vol->directions[r][1] * s[1], vol->directions[r][2] * s[2], o[r]);
    }
    umbra_volume_free(vol);
    return 0;
}

static int cmd_probe(int argc, char **argv)
{
    cli c;
    cli_init(&c);
    if (parse_args(&c, argc, argv, 2)) return 1;
    if (c.positional_count != 4) return fail("probe needs INPUT X Y Z (index coordinates)");
    c.input = c.positional[0];
    double p[3];
    for (int a = 0; a < 3; a++)
        if (parse_number("probe", c.positional[1 + a], &p[a])) return 1;
    umbra_volume *vol = load_input(&c);
    if (!vol) return 1;
    double value;
    int inside = umbra_volume_sample(vol, p[0], p[1], p[2], &value);
    int rc = 0;
    if (inside) printf("%.9g\n", value);
    else rc = fail("point (%g, %g, %g) is outside the volume (index range 0..%lld, 0..%lld, 0..%lld)",
                   p[0], p[1], p[2], (long long)vol->dims[0] - 1, (long long)vol->dims[1] - 1,
                   (long long)vol->dims[2] - 1);
    umbra_volume_free(vol);
    return rc;
}

static int cmd_convert(int argc, char **argv)
{
    cli c;
    cli_init(&c);
    if (parse_args(&c, argc, argv, 2)) return 1;
    if (c.positional_count != 2) return fail("convert needs INPUT and OUT.nrrd");
    c.input = c.positional[0];
    const char *out = c.positional[1];
    size_t n = strlen(out);
    if (n < 5 || strcmp(out + n - 5, ".nrrd") != 0) return fail("'%s': the output must end in .nrrd", out);
    umbra_volume *vol = load_input(&c);
    if (!vol) return 1;
    int rc = umbra_volume_save_nrrd(vol, out) ? fail("%s", umbra_error()) : 0;
    umbra_volume_free(vol);
    return rc;
}

static int cmd_presets(void)
{
    for (int i = 0; umbra_tf_preset_name(i); i++)
        printf("%-28s %s\n", umbra_tf_preset_name(i), umbra_tf_preset_description(i));
    return 0;
}

static int run_command(const char *cmd, int argc, char **argv);
#ifdef UMBRA_VIEWER_PATH
static int run_viewer(char **argv);
#endif

#ifdef UMBRA_NO_MAIN
#define main um_cli_main      /* compiled, but not the program's main */
#endif
int main(int argc, char **argv)
{
    catch_fatal_signals();
    if (argc < 2) { fputs(usage_text, stderr); return 1; }
    const char *cmd = argv[1];
    for (int i = 2; i < argc; i++)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) { fputs(usage_text, stdout); return 0; }
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) { fputs(usage_text, stdout); return 0; }
    if (!strcmp(cmd, "--version")) { printf("umbra %s\n", UMBRA_VERSION); return 0; }
    static char name[64];
    snprintf(name, sizeof name, "umbra %s", cmd);
    prog_cmd = name;
#ifdef UMBRA_VIEWER_PATH
    if (!strcmp(cmd, "view")) return run_viewer(argv);
#endif

    /* Expand --scene files in place and take --save-scene out. */
    scene_args ex = {0};
    char err[1024] = "";
    int bad = 0;
    for (int i = 0; i < argc && !bad; i++) {
        if (i >= 2 && !strcmp(argv[i], "--scene")) {
            if (i + 1 >= argc) { bad = fail("--scene needs a file"); break; }
            if (scene_expand(argv[++i], &ex, err, sizeof err)) bad = fail("%s", err);
        } else if (i >= 2 && !strcmp(argv[i], "--save-scene")) {
            if (i + 1 >= argc) { bad = fail("--save-scene needs a file"); break; }
            save_scene_path = argv[++i];
        } else {
            if (scene_args_push(&ex, argv[i])) bad = fail("out of memory");
        }
    }
    if (bad) { scene_args_free(&ex); return 1; }
    argc = ex.argc;
    argv = ex.argv;
    scene_argc = argc - 2;
    scene_argv = argv + 2;
    int rc = run_command(cmd, argc, argv);
    scene_args_free(&ex);
    return rc;
}

#ifdef UMBRA_VIEWER_PATH
/* umbra view: the viewer program in this one's place (see view.h). */
static int run_viewer(char **argv)
{
    char path[4096 + 32];
    um_find_program("UMBRA_VIEWER", "umbra_viewer", UMBRA_VIEWER_PATH, path, sizeof path);
    argv[0] = path;
    execv(path, argv);
    return fail("cannot run the viewer %s: %s (build it, or set UMBRA_VIEWER to its path)", path, strerror(errno));
}
#endif

static int run_command(const char *cmd, int argc, char **argv)
{
    if (!strcmp(cmd, "render")) return cmd_render(argc, argv);
    if (!strcmp(cmd, "view")) return cmd_view(argc, argv);
    if (!strcmp(cmd, "demo")) return cmd_demo(argc, argv);
    if (!strcmp(cmd, "info")) return cmd_info(argc, argv);
    if (!strcmp(cmd, "probe")) return cmd_probe(argc, argv);
    if (!strcmp(cmd, "convert")) return cmd_convert(argc, argv);
    if (!strcmp(cmd, "presets")) return cmd_presets();
    prog_cmd = "umbra";
    return fail("unknown command '%s' (render, info, probe, demo, presets; see umbra --help)", cmd);
}
