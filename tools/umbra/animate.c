/* animate.c -- umbra render --turntable N / --path FILE: a sequence of
 * frames, written as numbered images or, through ffmpeg, as one movie
 * (animate.h). */
#define _DEFAULT_SOURCE
#include "animate.h"
#include "base/atomic.h"
#include "cli/fail.h"

#include <cjson/cJSON.h>
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#define MAX_FRAMES 100000
#define MAX_KEYS 1000

/* ------------------------------------------------------------ the path */

/* The options a key frame may set, interpolated linearly between the keys
 * that set them (held before the first and after the last). */
typedef struct { const char *name; size_t offset; int n; } path_field;
#define FIELD(name, member, n) {name, offsetof(umbra_render_options, member), n}
static const path_field fields[] = {
    FIELD("azimuth", azimuth, 1), FIELD("elevation", elevation, 1), FIELD("zoom", zoom, 1),
    FIELD("pan", pan, 2), FIELD("light_elevation", light_elevation, 1), FIELD("light_azimuth", light_azimuth, 1),
    FIELD("light_intensity", light_intensity, 1), FIELD("parallel_scale", parallel_scale, 1),
};
#define NFIELDS (sizeof fields / sizeof fields[0])

struct um_path {
    int frames, nkeys;
    int key_frame[MAX_KEYS];
    int has[MAX_KEYS][NFIELDS];
    double value[MAX_KEYS][NFIELDS][2];
};

static int path_fail(const char *file, const char *what)
{
    return um_cli_fail("'%s': %s (a path is {\"frames\": N, \"keys\": [{\"frame\": 0, \"azimuth\": 0, ...}, ...]})",
                       file, what);
}

um_path *um_path_load(const char *file)
{
    FILE *f = fopen(file, "rb");
    if (!f) { um_cli_fail("cannot open the path file '%s': %s", file, strerror(errno)); return NULL; }
    char *text = malloc(1 << 20);
    size_t n = text ? fread(text, 1, (1 << 20) - 1, f) : 0;
    int too_long = text && n == (1 << 20) - 1 && fgetc(f) != EOF;
    fclose(f);
    if (!text) { um_cli_fail("out of memory reading '%s'", file); return NULL; }
    text[n] = '\0';
    cJSON *root = too_long ? NULL : cJSON_Parse(text);
    free(text);
    um_path *p = calloc(1, sizeof *p);
    int bad = 1;
    if (!p) { um_cli_fail("out of memory reading '%s'", file); goto done; }
    if (too_long) { path_fail(file, "the file is over 1 MiB"); goto done; }
    if (!root || !cJSON_IsObject(root)) { path_fail(file, "not a JSON object"); goto done; }
    const cJSON *frames = cJSON_GetObjectItemCaseSensitive(root, "frames");
    const cJSON *keys = cJSON_GetObjectItemCaseSensitive(root, "keys");
    if (!cJSON_IsNumber(frames) || frames->valuedouble != floor(frames->valuedouble) ||
        frames->valuedouble < 1 || frames->valuedouble > MAX_FRAMES) {
        path_fail(file, "\"frames\" must be a whole number from 1 to 100000");
        goto done;
    }
    p->frames = (int)frames->valuedouble;
    if (!cJSON_IsArray(keys) || cJSON_GetArraySize(keys) < 1 || cJSON_GetArraySize(keys) > MAX_KEYS) {
        path_fail(file, "\"keys\" must be a list of 1 to 1000 key frames");
        goto done;
    }
    const cJSON *k;
    cJSON_ArrayForEach(k, keys) {
        int i = p->nkeys;
        if (!cJSON_IsObject(k)) { path_fail(file, "every key frame must be an object"); goto done; }
        const cJSON *fr = cJSON_GetObjectItemCaseSensitive(k, "frame");
        if (!cJSON_IsNumber(fr) || fr->valuedouble != floor(fr->valuedouble) || fr->valuedouble < 0 ||
            fr->valuedouble >= p->frames || (i > 0 && fr->valuedouble <= p->key_frame[i - 1])) {
            path_fail(file, "every key needs a \"frame\": a whole number below \"frames\", increasing from key to key");
            goto done;
        }
        p->key_frame[i] = (int)fr->valuedouble;
        const cJSON *item;
        cJSON_ArrayForEach(item, k) {
            if (!strcmp(item->string, "frame")) continue;
            size_t fi = 0;
            while (fi < NFIELDS && strcmp(fields[fi].name, item->string)) fi++;
            if (fi == NFIELDS) {
                char msg[256];
                snprintf(msg, sizeof msg, "unknown key field \"%.40s\" (known: azimuth, elevation, zoom, pan, "
                         "light_elevation, light_azimuth, light_intensity, parallel_scale)", item->string);
                path_fail(file, msg);
                goto done;
            }
            int m = fields[fi].n;
            for (int c = 0; c < m; c++) {
                const cJSON *v = m == 1 ? item : cJSON_GetArrayItem(item, c);
                if ((m > 1 && (!cJSON_IsArray(item) || cJSON_GetArraySize(item) != m)) || !cJSON_IsNumber(v) ||
                    !isfinite(v->valuedouble) || fabs(v->valuedouble) > 1e6) {
                    char msg[120];
                    snprintf(msg, sizeof msg, "\"%s\" must be %s within +-1e6", fields[fi].name,
                             m == 1 ? "a number" : "a list of 2 numbers");
                    path_fail(file, msg);
                    goto done;
                }
                p->value[i][fi][c] = v->valuedouble;
            }
            p->has[i][fi] = 1;
        }
        p->nkeys++;
    }
    bad = 0;
done:
    cJSON_Delete(root);
    if (bad) { free(p); return NULL; }
    return p;
}

void um_path_free(um_path *p) { free(p); }

int um_path_frames(const um_path *p) { return p->frames; }

/* Frame f's options: base with every field the keys set interpolated. */
static void path_apply(const um_path *p, int f, umbra_render_options *o)
{
    for (size_t fi = 0; fi < NFIELDS; fi++) {
        int before = -1, after = -1;
        for (int i = 0; i < p->nkeys; i++) {
            if (!p->has[i][fi]) continue;
            if (p->key_frame[i] <= f) before = i;
            if (p->key_frame[i] >= f && after < 0) after = i;
        }
        if (before < 0 && after < 0) continue;
        if (before < 0) before = after;
        if (after < 0) after = before;
        double t = p->key_frame[after] == p->key_frame[before]
                       ? 0 : (double)(f - p->key_frame[before]) / (p->key_frame[after] - p->key_frame[before]);
        double *dst = (double *)((char *)o + fields[fi].offset);
        for (int c = 0; c < fields[fi].n; c++)
            dst[c] = p->value[before][fi][c] + t * (p->value[after][fi][c] - p->value[before][fi][c]);
    }
}

/* ------------------------------------------------------------ outputs */

static int is_movie(const char *path)
{
    const char *dot = strrchr(path, '.');
    return dot && (!strcasecmp(dot, ".mp4") || !strcasecmp(dot, ".webm"));
}

int um_animate_is_movie(const char *path) { return is_movie(path); }

/* 1 if prog is an executable on PATH. */
static int on_path(const char *prog)
{
    const char *path = getenv("PATH");
    char dir[4096];
    while (path && *path) {
        size_t n = strcspn(path, ":");
        if (n > 0 && n < sizeof dir - 64) {
            snprintf(dir, sizeof dir, "%.*s/%s", (int)n, path, prog);
            if (access(dir, X_OK) == 0) return 1;
        }
        path += n + (path[n] == ':');
    }
    return 0;
}

/* Frame f's file name for numbered images: OUT's printf-style %d / %0Nd
 * if it has one (checked by um_animate_check), else OUT with _NNN before
 * its extension. */
static void frame_name(const char *out, int frames, int f, char *name, size_t size)
{
    const char *pct = strchr(out, '%');
    if (pct) {
        int width = 0;
        const char *q = pct + 1;
        if (*q == '0') q++;
        while (*q >= '0' && *q <= '9' && width < 100) width = width * 10 + (*q++ - '0');
        if (width > 9) width = 9;     /* um_animate_check allows one digit */
        snprintf(name, size, "%.*s%0*d%s", (int)(pct - out), out, width, f, q + 1);
        return;
    }
    int digits = 3;
    for (int m = 1000; frames > m && digits < 9; m *= 10) digits++;
    const char *dot = strrchr(out, '.');
    snprintf(name, size, "%.*s_%0*d%s", (int)(dot - out), out, digits, f, dot);
}

int um_animate_check(const char *out, int frames)
{
    if (is_movie(out)) {
        if (!on_path("ffmpeg"))
            return um_cli_fail("'%s': writing a movie needs ffmpeg on the PATH (install ffmpeg), or write numbered "
                               "images with -o FRAME.png", out);
        if (um_atomic_check(out)) return um_cli_fail("%s", umbra_error());
        return 0;
    }
    /* A pattern: one %d or %0Nd (N below 10), nothing else with a %. */
    const char *pct = strchr(out, '%');
    if (pct) {
        const char *q = pct + 1;
        if (*q == '0') q++;
        if (*q >= '1' && *q <= '9') q++;
        if (*q != 'd' || strchr(q, '%'))
            return um_cli_fail("'%s': a frame pattern has one %%d or %%03d-style number and no other %%", out);
    }
    char first[4096];
    frame_name(out, frames, 0, first, sizeof first);
    if (um_atomic_check(first)) return um_cli_fail("%s", umbra_error());
    return 0;
}

/* ffmpeg -i DIR/%06d.png ... TMP, then TMP copied over out whole. */
static int encode_movie(const char *dir, int frames, double fps, const char *out)
{
    const char *dot = strrchr(out, '.');
    char input[4200], movie[4200], rate[32];
    snprintf(input, sizeof input, "%s/%%06d.png", dir);
    snprintf(movie, sizeof movie, "%s/movie%s", dir, dot);
    snprintf(rate, sizeof rate, "%g", fps);
    int webm = !strcasecmp(dot, ".webm");
    char *argv[] = {"ffmpeg", "-loglevel", "error", "-y", "-framerate", rate, "-i", input,
                    "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-c:v", webm ? "libvpx-vp9" : "libx264",
                    "-pix_fmt", "yuv420p", movie, NULL};
    pid_t pid = fork();
    if (pid < 0) return um_cli_fail("cannot start ffmpeg: %s", strerror(errno));
    if (pid == 0) {
        execvp("ffmpeg", argv);
        _exit(127);
    }
    int status;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {}
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
        return um_cli_fail("'%s': ffmpeg failed to encode the %d frames (status %d)", out, frames,
                           WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    FILE *in = fopen(movie, "rb");
    if (!in) return um_cli_fail("'%s': ffmpeg wrote no movie", out);
    um_atomic_file af;
    if (um_atomic_open(&af, out)) { fclose(in); return um_cli_fail("%s", umbra_error()); }
    char buf[1 << 16];
    size_t n;
    int bad = 0;
    while ((n = fread(buf, 1, sizeof buf, in)) > 0) bad |= fwrite(buf, 1, n, af.f) != n;
    bad |= ferror(in);
    fclose(in);
    if (bad) { um_atomic_abort(&af); return um_cli_fail("'%s': cannot write the movie", out); }
    if (um_atomic_commit(&af)) return um_cli_fail("%s", umbra_error());
    return 0;
}

static void remove_dir(const char *dir)
{
    DIR *d = opendir(dir);
    struct dirent *e;
    char name[4400];
    while (d && (e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        snprintf(name, sizeof name, "%s/%s", dir, e->d_name);
        unlink(name);
    }
    if (d) closedir(d);
    rmdir(dir);
}

/* ------------------------------------------------------------ frames */

/* v rotated by angle (radians) about the unit axis (right-handed). */
static void rotate(double v[3], const double axis[3], double angle)
{
    double c = cos(angle), s = sin(angle), d = v[0] * axis[0] + v[1] * axis[1] + v[2] * axis[2];
    double x[3] = {axis[1] * v[2] - axis[2] * v[1], axis[2] * v[0] - axis[0] * v[2], axis[0] * v[1] - axis[1] * v[0]};
    for (int a = 0; a < 3; a++) v[a] = v[a] * c + x[a] * s + axis[a] * d * (1 - c);
}

/* Frame f of a turntable of n: the camera turned about the up axis by
 * 360 f / n degrees, counter-clockwise seen from above (as --view's
 * azimuth); the light, when it follows the camera, with it. */
static void turntable_apply(int n, int f, umbra_render_options *o)
{
    double deg = 360.0 * f / n;
    if (o->named_view != UMBRA_VIEW_NONE) {
        /* A named view is this azimuth/elevation pair in LPS (NOTES.md),
         * from which the turntable turns. */
        static const double angles[][2] = {{0, 0}, {0, 0}, {180, 0}, {90, 0}, {-90, 0}, {180, 90}, {0, -90}};
        o->azimuth = angles[o->named_view][0];
        o->elevation = angles[o->named_view][1];
        o->named_view = UMBRA_VIEW_NONE;
    }
    if (!o->have_view_dir) {
        o->azimuth += deg;
        return;
    }
    double up[3] = {o->up[0], o->up[1], o->up[2]};
    double len = sqrt(up[0] * up[0] + up[1] * up[1] + up[2] * up[2]);
    for (int a = 0; a < 3; a++) up[a] /= len;
    rotate(o->view_dir, up, deg * M_PI / 180);
}

int um_animate(const um_animation *an, const umbra_volume *vol, const umbra_tf *tf, umbra_renderer *r,
               const umbra_render_options *base, const double background[3], int alpha, int quiet)
{
    const int frames = an->path ? um_path_frames(an->path) : an->turntable;
    if (base->named_view != UMBRA_VIEW_NONE && (vol->space == UMBRA_SPACE_NONE || base->index_space))
        return um_cli_fail("--view %s needs a volume in a patient space, and this one has none: use --view AZ,EL",
                           umbra_view_name(base->named_view));
    const int movie = is_movie(an->output), tty = !quiet && isatty(2);
    char dir[4096] = "";
    if (movie) {
        const char *tmp = getenv("TMPDIR");
        snprintf(dir, sizeof dir, "%s/umbra-frames-XXXXXX", tmp && *tmp ? tmp : "/tmp");
        if (!mkdtemp(dir)) return um_cli_fail("cannot make a folder for the frames in %s: %s", dir, strerror(errno));
    }
    umbra_image *img = umbra_image_new(base->width, base->height);
    int rc = img ? 0 : um_cli_fail("%s", umbra_error());
    for (int f = 0; !rc && f < frames; f++) {
        umbra_render_options o = *base;
        if (an->path) path_apply(an->path, f, &o);
        else turntable_apply(frames, f, &o);
        char name[4400];
        if (movie) snprintf(name, sizeof name, "%s/%06d.png", dir, f);
        else frame_name(an->output, frames, f, name, sizeof name);
        if (umbra_render(r, vol, tf, &o, img, NULL) || umbra_image_write(img, name, background, alpha))
            rc = um_cli_fail("frame %d of %d: %s", f, frames, umbra_error());
        if (tty) fprintf(stderr, "\rumbra: frame %d of %d   ", f + 1, frames);
    }
    if (tty) fputs("\r                              \r", stderr);
    if (!rc && movie) rc = encode_movie(dir, frames, an->fps, an->output);
    if (movie) remove_dir(dir);
    if (!rc && !quiet)
        fprintf(stderr, "umbra: wrote %d frames%s%s\n", frames, movie ? " into " : "", movie ? an->output : "");
    umbra_image_free(img);
    return rc;
}
