/* fuzz_common.c -- see fuzz_common.h. */
#define _DEFAULT_SOURCE
#include "fuzz_common.h"
#include "umbra.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

static char dir[512];
static char path_buf[1024];

static void remove_tree(const char *d)
{
    DIR *dh = opendir(d);
    if (!dh) return;
    struct dirent *e;
    char p[1024];
    while ((e = readdir(dh))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        snprintf(p, sizeof p, "%s/%s", d, e->d_name);
        struct stat st;
        if (lstat(p, &st) == 0 && S_ISDIR(st.st_mode)) remove_tree(p);
        else unlink(p);
    }
    closedir(dh);
    rmdir(d);
}

static void cleanup(void)
{
    if (dir[0]) remove_tree(dir);
}

static void put(const char *name, const void *data, size_t n)
{
    char p[1024];
    snprintf(p, sizeof p, "%s/%s", dir, name);
    FILE *f = fopen(p, "wb");
    if (!f) { perror(p); abort(); }
    if (n && fwrite(data, 1, n, f) != n) { perror(p); abort(); }
    fclose(f);
}

static void make_fixed_files(void)
{
    unsigned char buf[4096];
    for (size_t i = 0; i < sizeof buf; i++) buf[i] = (unsigned char)i;
    put("d.raw", buf, sizeof buf);
    put("in.img", buf, sizeof buf);
    for (int k = 0; k < 8; k++) {
        char name[32];
        snprintf(name, sizeof name, "s%d.raw", k);
        put(name, buf + 512 * k, 512);
    }
    char p[1024];
    snprintf(p, sizeof p, "%s/d.raw.gz", dir);
    gzFile gz = gzopen(p, "wb");
    if (!gz || gzwrite(gz, buf, sizeof buf) != (int)sizeof buf) abort();
    gzclose(gz);
}

const char *fuzz_dir(void)
{
    if (dir[0]) return dir;
    const char *base = NULL;
    struct stat st;
    if (stat("/dev/shm", &st) == 0 && S_ISDIR(st.st_mode) && access("/dev/shm", W_OK) == 0) base = "/dev/shm";
    else if (!(base = getenv("TMPDIR")) || !base[0]) base = "/tmp";
    snprintf(dir, sizeof dir, "%s/umbra-fuzz-XXXXXX", base);
    if (!mkdtemp(dir)) { perror(dir); abort(); }
    atexit(cleanup);
    make_fixed_files();
    return dir;
}

const char *fuzz_write(const char *name, const uint8_t *data, size_t size)
{
    snprintf(path_buf, sizeof path_buf, "%s/%s", fuzz_dir(), name);
    FILE *f = fopen(path_buf, "wb");
    if (!f) return NULL;
    int ok = size == 0 || fwrite(data, 1, size, f) == size;
    if (fclose(f) != 0) ok = 0;
    return ok ? path_buf : NULL;
}

static const uint8_t *find(const uint8_t *data, size_t size, const char *s)
{
    size_t n = strlen(s);
    for (size_t i = 0; i + n <= size; i++)
        if (data[i] == (uint8_t)s[0] && !memcmp(data + i, s, n)) return data + i;
    return NULL;
}

const char *fuzz_write_folder(const char *sub, const char *ext, const uint8_t *data, size_t size, int *nfiles)
{
    static char folder[1024];
    snprintf(folder, sizeof folder, "%s/%s", fuzz_dir(), sub);
    remove_tree(folder);
    if (mkdir(folder, 0700) != 0) return NULL;
    const size_t sep = strlen(FUZZ_NEXT_FILE);
    int n = 0;
    for (;;) {
        const uint8_t *next = n < 7 ? find(data, size, FUZZ_NEXT_FILE) : NULL;
        size_t len = next ? (size_t)(next - data) : size;
        char p[1100];
        snprintf(p, sizeof p, "%s/%d.%s", folder, n, ext);
        FILE *f = fopen(p, "wb");
        if (!f) return NULL;
        int ok = len == 0 || fwrite(data, 1, len, f) == len;
        if (fclose(f) != 0 || !ok) return NULL;
        n++;
        if (!next) break;
        data = next + sep;
        size -= len + sep;
    }
    *nfiles = n;
    return folder;
}

void fuzz_remove(const char *name)
{
    char p[1024];
    snprintf(p, sizeof p, "%s/%s", fuzz_dir(), name);
    unlink(p);
}

int fuzz_contains(const uint8_t *data, size_t size, const char *s)
{
    size_t n = strlen(s);
    if (n == 0) return 1;
    for (size_t i = 0; i + n <= size; i++)
        if (data[i] == (uint8_t)s[0] && !memcmp(data + i, s, n)) return 1;
    return 0;
}

static void load_with(const char *path, const umbra_load_options *opt);

void fuzz_load(const char *path)
{
    umbra_load_options opt;
    umbra_load_options_default(&opt);
    opt.quiet = 1;
    load_with(path, &opt);
    /* Multi-component data is refused without --component: read its
     * magnitude and its component 1 too. */
    if (strstr(umbra_error(), "--component")) {
        opt.have_component = 1;
        opt.component = UMBRA_COMPONENT_MAGNITUDE;
        load_with(path, &opt);
        opt.component = 1;
        load_with(path, &opt);
    }
}

/* The box of umbra_volume_load_box (umbra-mpi's brick): the upper half
 * along z, and along y and x from voxel 1 where there are two or more. */
static void upper_box(void *user, const int64_t dims[3], int64_t lo[3], int64_t hi[3])
{
    (void)user;
    for (int a = 0; a < 3; a++) {
        lo[a] = a == 2 ? dims[a] / 2 : dims[a] > 1;
        hi[a] = dims[a] - 1;
    }
}

/* A box of the file that loaded whole as vol (read by rows, inflated as a
 * stream, or cut from the whole) is refused with a message or equals
 * vol's part voxel by voxel (the file does not change in between). */
static void load_box(const char *path, const umbra_load_options *opt, const umbra_volume *vol)
{
    if (umbra_volume_count(vol) > ((int64_t)1 << 22)) return;     /* keep the replay quick */
    int64_t whole[3], lo[3], hi[3];
    umbra_error_set("%s", "");
    umbra_volume *b = umbra_volume_load_box(path, opt, upper_box, NULL, whole, NULL);
    if (!b) {
        if (!umbra_error()[0]) abort();
        return;
    }
    upper_box(NULL, vol->dims, lo, hi);
    for (int a = 0; a < 3; a++)
        if (whole[a] != vol->dims[a] || b->dims[a] != hi[a] - lo[a] + 1) abort();
    for (int64_t z = 0; z < b->dims[2]; z++)
        for (int64_t y = 0; y < b->dims[1]; y++)
            for (int64_t x = 0; x < b->dims[0]; x++) {
                const double p = umbra_volume_get(b, x, y, z), q = umbra_volume_get(vol, x + lo[0], y + lo[1], z + lo[2]);
                if (p != q && !(p != p && q != q)) abort();     /* NaN equals NaN here */
            }
    umbra_volume_free(b);
}

static void load_with(const char *path, const umbra_load_options *opt)
{
    umbra_error_set("%s", "");
    umbra_volume *vol = umbra_volume_load(path, opt);
    static int verbose = -1;
    if (verbose < 0) verbose = getenv("UMBRA_FUZZ_VERBOSE") != NULL;
    if (!vol) {
        if (verbose) fprintf(stderr, "fuzz: refused: %s\n", umbra_error());
        /* A failure must say why. */
        if (!umbra_error()[0]) abort();
        return;
    }
    if (verbose)
        fprintf(stderr, "fuzz: loaded %lld x %lld x %lld %s\n", (long long)vol->dims[0], (long long)vol->dims[1],
                (long long)vol->dims[2], umbra_type_name(vol->type));
    /* Touch the corners and the centre: every voxel the dims promise must be there. */
    double v, g[3];
    const int64_t *d = vol->dims;
    if (d[0] < 1 || d[1] < 1 || d[2] < 1 || !vol->data) abort();
    umbra_volume_get(vol, 0, 0, 0);
    umbra_volume_get(vol, d[0] - 1, d[1] - 1, d[2] - 1);
    umbra_volume_sample(vol, 0.5 * (double)(d[0] - 1), 0.5 * (double)(d[1] - 1), 0.5 * (double)(d[2] - 1), &v);
    umbra_volume_gradient(vol, 0.25 * (double)d[0], 0.5 * (double)d[1], 0.75 * (double)d[2], g);
    if (!vol->have_stats || vol->min > vol->max) abort();
    for (int a = 0; a < 3; a++)
        if (!(vol->spacing[a] > 0)) abort();
    load_box(path, opt, vol);
    umbra_volume_free(vol);
}
