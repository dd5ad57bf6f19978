/* image.c -- framebuffers and their output: PNG (libpng, 8-bit sRGB) and
 * PFM (linear float), always through a temporary file and a rename (the
 * one writer of every output: images, scenes, NRRD). */
#define _GNU_SOURCE
#include "internal.h"

#include <ctype.h>
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <math.h>
#include <png.h>
#include <pthread.h>
#include <setjmp.h>
#include <signal.h>   /* kill: is a temporary file's writer alive */
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

umbra_image *umbra_image_new(int width, int height)
{
    if (width < 1 || height < 1 || width > 65536 || height > 65536) {
        umbra_error_set("image size %dx%d is not possible", width, height);
        return NULL;
    }
    uint64_t bytes = (uint64_t)width * (uint64_t)height * 4u * sizeof(float);
    char what[64];
    snprintf(what, sizeof what, "a %dx%d image", width, height);
    if (umbra_check_alloc(bytes, what)) return NULL;
    umbra_image *img = calloc(1, sizeof *img);
    if (img) img->rgba = umbra_zalloc_big((size_t)bytes);
    if (!img || !img->rgba) {
        free(img);
        umbra_error_set("out of memory for %s", what);
        return NULL;
    }
    img->width = width;
    img->height = height;
    return img;
}

void umbra_image_free(umbra_image *img)
{
    if (!img) return;
    free(img->rgba);
    free(img);
}

/* ---- temporary files, removed on failure (and by signal handlers) ----
 *
 * An output is written to TARGET.tmp-PID-XXXXXX beside its target and
 * renamed over it, so that it is replaced whole or not at all. That is
 * only right for a regular file (or a name that does not exist yet): a
 * symlink is followed and its target written (the link stays), and a
 * folder, FIFO, socket or device is refused, never replaced by a file. */

enum { MAX_OPEN_TMP = 16, MAX_LINKS = 40 };
static char *open_tmp[MAX_OPEN_TMP];
static pthread_mutex_t tmp_mu = PTHREAD_MUTEX_INITIALIZER;

static void tmp_register(char *name, int add)
{
    pthread_mutex_lock(&tmp_mu);
    for (int i = 0; i < MAX_OPEN_TMP; i++) {
        if (add && !open_tmp[i]) { open_tmp[i] = name; break; }
        if (!add && open_tmp[i] == name) { open_tmp[i] = NULL; break; }
    }
    pthread_mutex_unlock(&tmp_mu);
}

void umbra_atomic_cleanup_all(void)
{
    /* Async-signal-safe: unlink only, no locks. */
    for (int i = 0; i < MAX_OPEN_TMP; i++)
        if (open_tmp[i]) unlink(open_tmp[i]);
}

/* dir part of path ("." if none), malloc'd. */
static char *dir_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    if (!slash) return strdup(".");
    if (slash == path) return strdup("/");
    return strndup(path, (size_t)(slash - path));
}

/* The contents of symlink path, malloc'd (NULL with errno set). */
static char *read_link(const char *path)
{
    for (size_t cap = 256; cap <= (1u << 20); cap *= 2) {
        char *buf = malloc(cap);
        if (!buf) return NULL;
        ssize_t n = readlink(path, buf, cap);
        if (n < 0) { free(buf); return NULL; }
        if ((size_t)n < cap) { buf[n] = '\0'; return buf; }
        free(buf);
    }
    errno = ENAMETOOLONG;
    return NULL;
}

/* The file that writing to path means: path, or the end of its chain of
 * symlinks (which need not exist yet). Malloc'd; NULL with the error set. */
static char *resolve_target(const char *path)
{
    char *cur = strdup(path);
    for (int hops = 0; cur; hops++) {
        struct stat st;
        if (lstat(cur, &st) != 0 || !S_ISLNK(st.st_mode)) return cur;
        if (hops == MAX_LINKS) { errno = ELOOP; break; }
        char *link = read_link(cur);
        if (!link) break;
        char *next = link;
        if (link[0] != '/') {
            char *dir = dir_of(cur);
            size_t n = dir ? strlen(dir) + strlen(link) + 2 : 0;
            next = dir ? malloc(n) : NULL;
            if (next) snprintf(next, n, "%s/%s", dir, link);
            free(dir);
            free(link);
            if (!next) break;
        }
        free(cur);
        cur = next;
    }
    umbra_error_set("cannot write '%s': %s", path, strerror(errno ? errno : ENOMEM));
    free(cur);
    return NULL;
}

static const char *file_kind(mode_t m)
{
    return S_ISDIR(m) ? "a folder" : S_ISFIFO(m) ? "a FIFO" : S_ISCHR(m) ? "a character device"
         : S_ISBLK(m) ? "a block device" : S_ISSOCK(m) ? "a socket" : "not a regular file";
}

/* 0 if target may be replaced: a regular file, or nothing (yet). */
static int check_replaceable(const char *path, const char *target)
{
    struct stat st;
    if (stat(target, &st) != 0 || S_ISREG(st.st_mode)) return 0;   /* creating it will say why not */
    if (strcmp(path, target))
        return umbra_error_set("cannot write '%s': its target '%s' is %s, and umbra only writes "
                               "regular files", path, target, file_kind(st.st_mode));
    return umbra_error_set("cannot write '%s': it is %s, and umbra only writes regular files",
                           path, file_kind(st.st_mode));
}

/* A name base.tmp-PID-XXXXXX (mkstemp's six letters and digits): the pid
 * of the writer that made it, or 0 if the name is not one of ours. */
static long tmp_owner(const char *name, const char *base)
{
    size_t nb = strlen(base);
    if (strncmp(name, base, nb) || strncmp(name + nb, ".tmp-", 5)) return 0;
    const char *p = name + nb + 5, *digits = p;
    long pid = 0;
    while (*p >= '0' && *p <= '9' && p - digits < 10) pid = pid * 10 + (*p++ - '0');
    if (p == digits || *p != '-') return 0;
    for (int i = 1; i <= 6; i++)
        if (!isalnum((unsigned char)p[i])) return 0;
    return p[7] == '\0' ? pid : 0;
}

/* Remove the temporary files that writers of target killed before they
 * could (SIGKILL, a crash) left behind: only names of our own pattern,
 * regular files of this user, whose writer's pid is no longer alive. */
static void remove_stale_tmps(const char *target)
{
    char *dir = dir_of(target);
    const char *slash = strrchr(target, '/'), *base = slash ? slash + 1 : target;
    DIR *d = dir ? opendir(dir) : NULL;
    struct dirent *e;
    while (d && (e = readdir(d))) {
        long pid = tmp_owner(e->d_name, base);
        if (pid <= 0 || pid == (long)getpid() || pid > INT_MAX) continue;
        if (kill((pid_t)pid, 0) == 0 || errno != ESRCH) continue;     /* alive (or not ours to ask) */
        struct stat st;
        if (fstatat(dirfd(d), e->d_name, &st, AT_SYMLINK_NOFOLLOW) == 0 && S_ISREG(st.st_mode) &&
            st.st_uid == geteuid())
            unlinkat(dirfd(d), e->d_name, 0);
    }
    if (d) closedir(d);
    free(dir);
}

/* Create target.tmp-PID-XXXXXX, registered for the signal handlers
 * before it exists: a signal may arrive on any thread at any moment, and
 * unlinking a name with this pid in it that does not exist (yet, or any
 * more) is harmless, as no other process makes such names. */
static int create_tmp(umbra_atomic_file *af)
{
    size_t n = strlen(af->target) + 40;
    if (!(af->tmp = malloc(n))) return umbra_error_set("out of memory");
    snprintf(af->tmp, n, "%s.tmp-%ld-XXXXXX", af->target, (long)getpid());
    tmp_register(af->tmp, 1);
    int fd = mkstemp(af->tmp);
    int err = errno;
    if (fd < 0) {
        tmp_register(af->tmp, 0);
        free(af->tmp);
        af->tmp = NULL;
        return umbra_error_set("cannot write '%s': %s", af->path, strerror(err));
    }
    return fd;
}

int umbra_atomic_open(umbra_atomic_file *af, const char *path)
{
    memset(af, 0, sizeof *af);
    if (!(af->path = strdup(path))) return umbra_error_set("out of memory");
    if (!(af->target = resolve_target(path)) || check_replaceable(path, af->target)) {
        umbra_atomic_abort(af);
        return -1;
    }
    remove_stale_tmps(af->target);
    int fd = create_tmp(af);
    if (fd < 0) { umbra_atomic_abort(af); return -1; }
    /* mkstemp makes the file private; give it the mode a new file would
     * have (or the mode of the file it replaces). */
    struct stat st;
    mode_t mask = umask(0);
    umask(mask);
    fchmod(fd, stat(af->target, &st) == 0 ? (st.st_mode & 07777) : (0666 & ~mask));
    af->f = fdopen(fd, "wb");
    if (!af->f) {
        int err = errno;
        close(fd);
        umbra_atomic_abort(af);
        return umbra_error_set("cannot write '%s': %s", path, strerror(err));
    }
    return 0;
}

static void atomic_free(umbra_atomic_file *af)
{
    free(af->tmp);
    free(af->target);
    free(af->path);
    memset(af, 0, sizeof *af);
}

void umbra_atomic_abort(umbra_atomic_file *af)
{
    if (af->f) fclose(af->f);
    if (af->tmp) { unlink(af->tmp); tmp_register(af->tmp, 0); }
    atomic_free(af);
}

int umbra_atomic_commit(umbra_atomic_file *af)
{
    int bad = ferror(af->f);
    errno = 0;
    if (fflush(af->f) != 0) bad = 1;
    if (fsync(fileno(af->f)) != 0 && errno != EINVAL) bad = 1;
    if (fclose(af->f) != 0) bad = 1;
    af->f = NULL;
    if (bad) {
        umbra_error_set("cannot write '%s': %s", af->path, strerror(errno ? errno : EIO));
        umbra_atomic_abort(af);
        return -1;
    }
    /* What was a regular file when the write began may not be one now. */
    if (check_replaceable(af->path, af->target)) { umbra_atomic_abort(af); return -1; }
    int moved = rename(af->tmp, af->target) == 0, err = errno;
    if (moved) tmp_register(af->tmp, 0);
    if (!moved) {
        umbra_error_set("cannot replace '%s': %s", af->path, strerror(err));
        umbra_atomic_abort(af);
        return -1;
    }
    atomic_free(af);
    return 0;
}

/* ---- pixel conversion ---- */

static float srgb_encode(float v)
{
    if (!(v > 0.f)) return 0.f;
    if (v >= 1.f) return 1.f;
    return v <= 0.0031308f ? 12.92f * v : 1.055f * powf(v, 1.f / 2.4f) - 0.055f;
}

/* The bytes of 8-bit sRGB, lrintf(srgb_encode(v) * 255), exactly, without
 * a powf per value (which was a third of writing a PNG): step[b] is the
 * smallest float whose byte is b or more (found by bisection over the
 * floats' bit patterns: srgb_encode does not decrease), start[i] the byte
 * of i / 1024, where a value's search starts (at most 4 steps up). An
 * exhaustive check over every float in [0, 1] found no value that differs. */
typedef struct { float step[256]; uint8_t start[1025]; } srgb_bytes;

static int srgb_byte_exact(float v) { return (int)lrintf(srgb_encode(v) * 255.f); }

static void srgb_bytes_init(srgb_bytes *t)
{
    t->step[0] = 0.f;
    for (int b = 1; b < 256; b++) {
        uint32_t lo = 0, hi = 0x3f800000u;           /* the bits of 0 and 1 */
        while (hi - lo > 1) {
            uint32_t mid = lo + (hi - lo) / 2;
            float f;
            memcpy(&f, &mid, sizeof f);
            if (srgb_byte_exact(f) >= b) hi = mid;
            else lo = mid;
        }
        memcpy(&t->step[b], &hi, sizeof hi);
    }
    for (int i = 0; i <= 1024; i++) t->start[i] = (uint8_t)srgb_byte_exact((float)i / 1024.f);
}

static inline unsigned char srgb_byte(const srgb_bytes *t, float v)
{
    if (!(v > 0.f)) return 0;
    if (v >= 1.f) return 255;
    int b = t->start[(int)(v * 1024.f)];
    while (b < 255 && v >= t->step[b + 1]) b++;
    return (unsigned char)b;
}

/* Colour of pixel i: over the background, or straight (un-premultiplied). */
static void pixel_rgb(const umbra_image *img, size_t i, const double bg[3], int straight, float out[4])
{
    const float *p = img->rgba + 4 * i;
    float a = p[3] > 1.f ? 1.f : p[3] < 0.f ? 0.f : p[3];
    for (int c = 0; c < 3; c++)
        out[c] = straight ? (a > 0.f ? p[c] / a : 0.f) : p[c] + (1.f - a) * (float)bg[c];
    out[3] = a;
}

static int write_png(const umbra_image *img, FILE *f, const double bg[3], int alpha, const char *path)
{
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    int nc = alpha ? 4 : 3;
    unsigned char *row = malloc((size_t)img->width * nc);
    srgb_bytes *sb = malloc(sizeof *sb);
    if (!png || !info || !row || !sb) {
        free(sb);
        png_destroy_write_struct(&png, &info);
        free(row);
        return umbra_error_set("out of memory writing '%s'", path);
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        free(row);
        free(sb);
        return umbra_error_set("cannot write PNG '%s'", path);
    }
    srgb_bytes_init(sb);
    png_init_io(png, f);
    png_set_IHDR(png, info, (png_uint_32)img->width, (png_uint_32)img->height, 8,
                 alpha ? PNG_COLOR_TYPE_RGB_ALPHA : PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    /* One filter (each row less the one above) and zlib level 4: files
     * about the size of libpng's default (all five filters tried on every
     * row, level 6), 2.4x faster to write. The demo: 24.3 -> 10.3 ms,
     * 61.9 -> 62.6 kB; the bonsai CT at 512^2: 16.6 -> 8.8 ms, 47.4 ->
     * 52.0 kB. */
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_UP);
    png_set_compression_level(png, 4);
    png_write_info(png, info);
    for (int y = 0; y < img->height; y++) {
        for (int x = 0; x < img->width; x++) {
            float px[4];
            pixel_rgb(img, (size_t)y * img->width + x, bg, alpha, px);
            for (int c = 0; c < 3; c++) row[(size_t)x * nc + c] = srgb_byte(sb, px[c]);
            if (alpha) row[(size_t)x * nc + 3] = (unsigned char)lrintf(px[3] * 255.f);
        }
        png_write_row(png, row);
    }
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    free(row);
    free(sb);
    return 0;
}

/* PFM: "PF", width height, scale (negative = little endian), rows bottom
 * to top, linear float RGB. */
static int write_pfm(const umbra_image *img, FILE *f, const double bg[3])
{
    float *row = malloc((size_t)img->width * 3 * sizeof(float));
    if (!row) return umbra_error_set("out of memory writing a PFM image");
    fprintf(f, "PF\n%d %d\n%s\n", img->width, img->height, umbra_host_is_big_endian() ? "1.0" : "-1.0");
    for (int y = img->height - 1; y >= 0; y--) {
        for (int x = 0; x < img->width; x++) {
            float px[4];
            pixel_rgb(img, (size_t)y * img->width + x, bg, 0, px);
            memcpy(row + 3 * (size_t)x, px, 3 * sizeof(float));
        }
        fwrite(row, sizeof(float), (size_t)img->width * 3, f);
    }
    free(row);
    return 0;
}

int umbra_image_write(const umbra_image *img, const char *path, const double background[3], int alpha)
{
    static const double black[3] = {0, 0, 0};
    const char *ext = strrchr(path, '.');
    int pfm;
    if (ext && !strcasecmp(ext, ".png")) pfm = 0;
    else if (ext && !strcasecmp(ext, ".pfm")) pfm = 1;
    else return umbra_error_set("'%s': the output must end in .png or .pfm", path);
    umbra_atomic_file af;
    if (umbra_atomic_open(&af, path)) return -1;
    int rc = pfm ? write_pfm(img, af.f, background ? background : black)
                 : write_png(img, af.f, background ? background : black, alpha, path);
    if (rc) { umbra_atomic_abort(&af); return -1; }
    return umbra_atomic_commit(&af);
}
