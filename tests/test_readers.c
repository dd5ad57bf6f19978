/* test_readers.c -- the NRRD and MetaImage readers (and raw input):
 *   - the real volumes in ../shared/data (headsq_quarter, frogtissue);
 *   - small synthetic files in every encoding and layout, written here into
 *     a temporary folder, whose values must come back exactly;
 *   - broken and hostile files, through the command-line tool: each must
 *     fail with exit status 1 and one line on stderr naming the file, and
 *     leave no output image behind (nor touch an existing one). */
#include "check.h"
#include "umbra.h"
#include "testfiles.h"

#include <bzlib.h>
#include <dirent.h>
#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

/* ---------------------------------------------------------------- files */

static int file_exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* Redirect our own stderr into a file (for warnings printed by a reader). */
static int stderr_to(const char *path)
{
    fflush(stderr);
    int saved = dup(2);
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 2);
    close(fd);
    return saved;
}

static void stderr_back(int saved)
{
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
}


/* ------------------------------------------------------ expected volumes */

static const int64_t DIMS[3] = { 5, 4, 3 };

/* A value that differs at every voxel, negative for signed types and too
 * large for 16 bits for 32-bit types, so swapped axes, lost signs, wrong
 * byte order and truncation all show. Exact in every type. */
static double expected_value(umbra_type t, int64_t i, int64_t j, int64_t k)
{
    double v = (double)((i + 5 * j + 17 * k) % 50);
    switch (t) {
    case UMBRA_INT8: return v - 20;
    case UMBRA_UINT8: return v + 3;
    case UMBRA_INT16: return (v - 20) * 300;
    case UMBRA_UINT16: return v * 1000 + 7;
    case UMBRA_INT32: return (v - 20) * 100000;
    case UMBRA_UINT32: return v * 80000000.0 + 1;
    default: return (v - 20) * 0.125 + i * 1e-3;
    }
}

static umbra_volume *expected_volume(umbra_type t, const int64_t dims[3])
{
    umbra_volume *vol = umbra_volume_new(t, dims);
    for (int64_t k = 0; k < dims[2]; k++)
        for (int64_t j = 0; j < dims[1]; j++)
            for (int64_t i = 0; i < dims[0]; i++) umbra_volume_set(vol, i, j, k, expected_value(t, i, j, k));
    return vol;
}

/* The voxel bytes of an expected volume, optionally big-endian. */
static void *volume_bytes(const umbra_volume *vol, int big_endian, size_t *len)
{
    size_t n = umbra_volume_bytes(vol), size = umbra_type_size(vol->type);
    unsigned char *b = malloc(n);
    memcpy(b, vol->data, n);
    if (big_endian)
        for (size_t v = 0; v < n; v += size)
            for (size_t a = 0, z = size - 1; a < z; a++, z--) { unsigned char t = b[v + a]; b[v + a] = b[v + z]; b[v + z] = t; }
    *len = n;
    return b;
}

/* Load path and compare with the expected volume of type t and dims:
 * exact bytes, and a few voxels through umbra_volume_get. */
static umbra_volume *check_loads(const char *what, const char *path, umbra_type t, const int64_t dims[3])
{
    umbra_load_options opt;
    umbra_load_options_default(&opt);
    opt.quiet = 1;
    umbra_volume *vol = umbra_volume_load(path, &opt);
    CHECK(vol != NULL, "%s: %s", what, umbra_error());
    if (!vol) return NULL;
    CHECK(vol->type == t, "%s: type %s, expected %s", what, umbra_type_name(vol->type), umbra_type_name(t));
    CHECK(vol->dims[0] == dims[0] && vol->dims[1] == dims[1] && vol->dims[2] == dims[2],
          "%s: dims %lld %lld %lld", what, (long long)vol->dims[0], (long long)vol->dims[1], (long long)vol->dims[2]);
    if (vol->type != t || vol->dims[0] != dims[0] || vol->dims[1] != dims[1] || vol->dims[2] != dims[2]) return vol;
    umbra_volume *want = expected_volume(t, dims);
    CHECK(memcmp(vol->data, want->data, umbra_volume_bytes(want)) == 0, "%s: voxel values differ", what);
    const int64_t probes[3][3] = { { 0, 0, 0 }, { dims[0] - 1, 1 % dims[1], dims[2] - 1 }, { 2 % dims[0], dims[1] - 1, 0 } };
    for (int p = 0; p < 3; p++) {
        double got = umbra_volume_get(vol, probes[p][0], probes[p][1], probes[p][2]);
        double exp = expected_value(t, probes[p][0], probes[p][1], probes[p][2]);
        CHECK(got == (double)(float)exp || got == exp, "%s: voxel (%lld,%lld,%lld) is %.9g, expected %.9g", what,
              (long long)probes[p][0], (long long)probes[p][1], (long long)probes[p][2], got, exp);
    }
    umbra_volume_free(want);
    return vol;
}

static void check_loads_free(const char *what, const char *path, umbra_type t, const int64_t dims[3])
{
    umbra_volume_free(check_loads(what, path, t, dims));
}

/* ------------------------------------------------------------ compressors */

static void *gzip_bytes(const void *in, size_t n, size_t *out_len)
{
    z_stream zs;
    memset(&zs, 0, sizeof zs);
    deflateInit2(&zs, 9, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);   /* 16: gzip wrapper */
    size_t cap = deflateBound(&zs, n) + 64;
    unsigned char *out = malloc(cap);
    zs.next_in = (unsigned char *)in;
    zs.avail_in = (uInt)n;
    zs.next_out = out;
    zs.avail_out = (uInt)cap;
    deflate(&zs, Z_FINISH);
    *out_len = zs.total_out;
    deflateEnd(&zs);
    return out;
}

static void *zlib_bytes(const void *in, size_t n, size_t *out_len)
{
    uLongf cap = compressBound(n);
    unsigned char *out = malloc(cap);
    compress2(out, &cap, in, n, 9);
    *out_len = cap;
    return out;
}

static void *bzip2_bytes(const void *in, size_t n, size_t *out_len)
{
    unsigned cap = (unsigned)(n + n / 100 + 600);
    char *out = malloc(cap);
    BZ2_bzBuffToBuffCompress(out, &cap, (char *)in, (unsigned)n, 9, 0, 30);
    *out_len = cap;
    return out;
}

/* ------------------------------------------------------------- real data */

static void check_headsq(void)
{
    umbra_volume *vol = umbra_volume_load(UMBRA_SHARED_DATA "/headsq_quarter/quarter.nhdr", NULL);
    CHECK(vol != NULL, "headsq: %s", umbra_error());
    if (!vol) return;
    CHECK(vol->dims[0] == 64 && vol->dims[1] == 64 && vol->dims[2] == 93, "headsq dims %lld %lld %lld",
          (long long)vol->dims[0], (long long)vol->dims[1], (long long)vol->dims[2]);
    CHECK(vol->type == UMBRA_INT16, "headsq type %s", umbra_type_name(vol->type));
    CHECK(fabs(vol->spacing[0] - 3.2) < 1e-12 && fabs(vol->spacing[1] - 3.2) < 1e-12 &&
          fabs(vol->spacing[2] - 1.5) < 1e-12, "headsq spacing %g %g %g", vol->spacing[0], vol->spacing[1], vol->spacing[2]);
    CHECK(vol->min == 0 && vol->max == 3926, "headsq range %g..%g (manifest: 0..3926)", vol->min, vol->max);
    /* Mean computed independently: a python3 script summing the 93 raw
     * slice files quarter.1..quarter.93 as little-endian int16 gives
     * 193392317 / 380928 = 507.6873241137433 (teem-unu project -m mean
     * over the three axes agrees: 507.68732). */
    CHECK(fabs(vol->mean - 507.6873241137433) < 1e-6, "headsq mean %.12g", vol->mean);
    /* Voxels read by the same script: slice file k+1, offset 2*(64j+i). */
    CHECK(umbra_volume_get(vol, 10, 20, 30) == 861, "headsq (10,20,30) = %g", umbra_volume_get(vol, 10, 20, 30));
    CHECK(umbra_volume_get(vol, 32, 32, 46) == 122, "headsq (32,32,46) = %g", umbra_volume_get(vol, 32, 32, 46));
    CHECK(umbra_volume_get(vol, 40, 25, 60) == 1086, "headsq (40,25,60) = %g", umbra_volume_get(vol, 40, 25, 60));
    umbra_volume_free(vol);
}

/* Load with warnings on or off; what the reader printed to stderr is
 * returned in *printed (malloc'd). */
static umbra_volume *load_capturing(const char *path, int quiet, char **printed)
{
    umbra_load_options opt;
    umbra_load_options_default(&opt);
    opt.quiet = quiet;
    const char *log = tmp_path("load-stderr.txt");
    int saved = stderr_to(log);
    umbra_volume *vol = umbra_volume_load(path, &opt);
    stderr_back(saved);
    *printed = read_whole(log, NULL);
    return vol;
}

static umbra_volume *load_frog(int quiet, char **warning)
{
    return load_capturing(UMBRA_SHARED_DATA "/frogtissue/frogtissue.mhd", quiet, warning);
}

/* A file with bytes after its data loads, with exactly one warning naming
 * it (none when quiet). */
static void check_extra_bytes_warning(const char *what, const char *path, umbra_type t)
{
    char *printed;
    umbra_volume *vol = load_capturing(path, 0, &printed);
    CHECK(vol && vol->type == t, "%s: %s", what, vol ? "wrong type" : umbra_error());
    CHECK(count_lines(printed) == 1 && strstr(printed, "warning") && strstr(printed, path),
          "%s: expected one warning line naming the file, got '%s'", what, printed);
    free(printed);
    umbra_volume_free(vol);
    check_loads_free(what, path, t, DIMS);      /* quiet, and the values */
}

static void check_frog(void)
{
    char *warning;
    umbra_volume *vol = load_frog(0, &warning);
    CHECK(vol != NULL, "frogtissue: %s", umbra_error());
    if (!vol) { free(warning); return; }
    CHECK(vol->dims[0] == 500 && vol->dims[1] == 470 && vol->dims[2] == 136, "frog dims %lld %lld %lld",
          (long long)vol->dims[0], (long long)vol->dims[1], (long long)vol->dims[2]);
    CHECK(vol->type == UMBRA_UINT8, "frog type %s", umbra_type_name(vol->type));
    CHECK(vol->spacing[0] == 1 && vol->spacing[1] == 1 && vol->spacing[2] == 1.5, "frog spacing %g %g %g",
          vol->spacing[0], vol->spacing[1], vol->spacing[2]);
    CHECK(vol->min == 0 && vol->max == 29, "frog range %g..%g (manifest: 0..29)", vol->min, vol->max);
    /* Mean computed independently: python3 zlib.decompress of the whole
     * frogtissue.zraw gives 31960000 bytes summing to 12279472, so
     * 12279472 / 31960000 = 0.38421376720901124. */
    CHECK(fabs(vol->mean - 0.38421376720901124) < 1e-9, "frog mean %.12g", vol->mean);
    /* Voxels from the same inflated bytes, index (k*470 + j)*500 + i. */
    CHECK(umbra_volume_get(vol, 323, 274, 23) == 1, "frog (323,274,23) = %g", umbra_volume_get(vol, 323, 274, 23));
    CHECK(umbra_volume_get(vol, 281, 217, 55) == 6, "frog (281,217,55) = %g", umbra_volume_get(vol, 281, 217, 55));
    CHECK(umbra_volume_get(vol, 250, 235, 68) == 6, "frog (250,235,68) = %g", umbra_volume_get(vol, 250, 235, 68));
    /* The header's CompressedDataSize (260020) is wrong: one warning. */
    CHECK(count_lines(warning) == 1 && strstr(warning, "frogtissue.mhd") && strstr(warning, "CompressedDataSize"),
          "frog: expected one warning line about CompressedDataSize, got '%s'", warning);
    free(warning);
    umbra_volume_free(vol);

    vol = load_frog(1, &warning);
    CHECK(vol && warning[0] == '\0', "frog with quiet: no warning expected, got '%s'", warning);
    free(warning);
    umbra_volume_free(vol);
}

/* --------------------------------------------------------- synthetic NRRD */

static const char *nrrd_type_name(umbra_type t)
{
    static const char *names[] = { "uint8", "int8", "uint16", "int16", "uint32", "int32", "float", "double" };
    return names[t];
}

/* An attached NRRD: header fields, blank line, payload. */
static void write_nrrd(const char *name, umbra_type t, const char *encoding, const char *endian,
                       const char *extra, const void *data, size_t len)
{
    char header[1024];
    snprintf(header, sizeof header, "NRRD0004\n# written by test_readers\ntype: %s\ndimension: 3\n"
             "sizes: %lld %lld %lld\nencoding: %s\nendian: %s\n%s\n", nrrd_type_name(t),
             (long long)DIMS[0], (long long)DIMS[1], (long long)DIMS[2], encoding, endian, extra ? extra : "");
    write_parts(name, header, data, len);
}

static void nrrd_plain_cases(void)
{
    size_t len;
    /* Every type, attached raw little-endian. */
    for (int t = 0; t < UMBRA_TYPE_COUNT; t++) {
        umbra_volume *want = expected_volume((umbra_type)t, DIMS);
        void *b = volume_bytes(want, 0, &len);
        char name[64];
        snprintf(name, sizeof name, "type-%s.nrrd", umbra_type_name((umbra_type)t));
        write_nrrd(name, (umbra_type)t, "raw", "little", NULL, b, len);
        check_loads_free(name, tmp_path(name), (umbra_type)t, DIMS);
        free(b);
        umbra_volume_free(want);
    }
    /* Big-endian, for every multi-byte type. */
    for (int t = UMBRA_UINT16; t < UMBRA_TYPE_COUNT; t++) {
        umbra_volume *want = expected_volume((umbra_type)t, DIMS);
        void *b = volume_bytes(want, 1, &len);
        char name[64];
        snprintf(name, sizeof name, "big-%s.nrrd", umbra_type_name((umbra_type)t));
        write_nrrd(name, (umbra_type)t, "raw", "big", NULL, b, len);
        check_loads_free(name, tmp_path(name), (umbra_type)t, DIMS);
        free(b);
        umbra_volume_free(want);
    }
}

static void nrrd_encoding_cases(void)
{
    size_t len, zlen;
    umbra_volume *want = expected_volume(UMBRA_INT16, DIMS);
    void *b = volume_bytes(want, 0, &len);

    void *z = gzip_bytes(b, len, &zlen);
    write_nrrd("gzip.nrrd", UMBRA_INT16, "gzip", "little", NULL, z, zlen);
    check_loads_free("nrrd gzip", tmp_path("gzip.nrrd"), UMBRA_INT16, DIMS);
    free(z);

    z = bzip2_bytes(b, len, &zlen);
    write_nrrd("bzip2.nrrd", UMBRA_INT16, "bzip2", "little", NULL, z, zlen);
    check_loads_free("nrrd bzip2", tmp_path("bzip2.nrrd"), UMBRA_INT16, DIMS);
    free(z);

    /* Detached header, raw data beside it. */
    write_parts("detached.raw", NULL, b, len);
    write_text("detached.nhdr", "NRRD0004\ntype: short\ndimension: 3\nsizes: 5 4 3\nencoding: raw\n"
               "endian: little\ndata file: detached.raw\n");
    check_loads_free("nrrd detached", tmp_path("detached.nhdr"), UMBRA_INT16, DIMS);

    /* Detached, gzip, big-endian, with the data at the end of a file that
     * starts with something else (byte skip -1 is only for raw; use a
     * line skip instead). */
    void *bb = volume_bytes(want, 1, &len);
    z = gzip_bytes(bb, len, &zlen);
    write_parts("skip.gz", "first line to skip\nsecond line\n", z, zlen);
    write_text("skip.nhdr", "NRRD0004\ntype: int16\ndimension: 3\nsizes: 5 4 3\nencoding: gz\n"
               "endian: big\nline skip: 2\ndata file: skip.gz\n");
    check_loads_free("nrrd detached gzip big-endian line skip", tmp_path("skip.nhdr"), UMBRA_INT16, DIMS);
    free(z);

    write_parts("tail.raw", "0123456789abcdef", b, len);
    write_text("tail.nhdr", "NRRD0004\ntype: short\ndimension: 3\nsizes: 5 4 3\nencoding: raw\n"
               "endian: little\nbyte skip: -1\ndata file: tail.raw\n");
    check_loads_free("nrrd byte skip -1", tmp_path("tail.nhdr"), UMBRA_INT16, DIMS);

    /* More bytes than the header gives: read, with a warning. */
    unsigned char *longer = malloc(len + 7);
    memcpy(longer, b, len);
    memcpy(longer + len, "TRAILER", 7);
    write_nrrd("extra.nrrd", UMBRA_INT16, "raw", "little", NULL, longer, len + 7);
    check_extra_bytes_warning("nrrd extra bytes", tmp_path("extra.nrrd"), UMBRA_INT16);
    free(longer);

    /* Text. */
    char text[4096] = "";
    for (int64_t v = 0; v < umbra_volume_count(want); v++)
        snprintf(text + strlen(text), sizeof text - strlen(text), "%d%c", ((int16_t *)want->data)[v],
                 v % 5 == 4 ? '\n' : ' ');
    write_nrrd("ascii.nrrd", UMBRA_INT16, "ascii", "little", NULL, text, strlen(text));
    check_loads_free("nrrd ascii", tmp_path("ascii.nrrd"), UMBRA_INT16, DIMS);

    /* Several data files: an explicit LIST, one z slice each. */
    size_t slice = len / 3;
    write_parts("list-a.raw", NULL, b, slice);
    write_parts("list-b.raw", NULL, (char *)b + slice, slice);
    write_parts("list-c.raw", NULL, (char *)b + 2 * slice, slice);
    write_text("list.nhdr", "NRRD0004\ntype: short\ndimension: 3\nsizes: 5 4 3\nencoding: raw\n"
               "endian: little\ndata file: LIST 2\nlist-a.raw\nlist-b.raw\nlist-c.raw\n");
    check_loads_free("nrrd data file LIST", tmp_path("list.nhdr"), UMBRA_INT16, DIMS);
    free(bb);
    free(b);
    umbra_volume_free(want);
}

static void nrrd_frame_cases(void)
{
    size_t len;
    umbra_volume *want = expected_volume(UMBRA_FLOAT32, DIMS);
    void *b = volume_bytes(want, 0, &len);
    /* Axis 1 is rotated and twice as long; spacing is each vector's norm. */
    write_nrrd("space.nrrd", UMBRA_FLOAT32, "raw", "little",
               "space: right-anterior-superior\nspace directions: (0.6,0.8,0) (-1.6,1.2,0) (0,0,3)\n"
               "space origin: (10,-20,30.5)\n", b, len);
    umbra_volume *vol = check_loads("nrrd space directions", tmp_path("space.nrrd"), UMBRA_FLOAT32, DIMS);
    if (vol) {
        /* right-anterior-superior, converted to LPS: x and y rows negated. */
        const double sp[3] = { 1, 2, 3 }, org[3] = { -10, 20, 30.5 };
        const double dir[3][3] = { { -0.6, 0.8, 0 }, { -0.8, -0.6, 0 }, { 0, 0, 1 } };   /* columns = axes */
        CHECK(vol->space == UMBRA_SPACE_LPS && !strcmp(vol->file_space, "right-anterior-superior"),
              "space: %s from '%s'", umbra_space_name(vol->space), vol->file_space);
        for (int a = 0; a < 3; a++) {
            CHECK(fabs(vol->spacing[a] - sp[a]) < 1e-12, "space: spacing[%d] = %.17g", a, vol->spacing[a]);
            CHECK(vol->origin[a] == org[a], "space: origin[%d] = %.17g", a, vol->origin[a]);
            for (int r = 0; r < 3; r++)
                CHECK(fabs(vol->directions[r][a] - dir[r][a]) < 1e-12, "space: directions[%d][%d] = %.17g",
                      r, a, vol->directions[r][a]);
        }
    }
    umbra_volume_free(vol);

    /* spacings, no space. */
    write_nrrd("spacings.nrrd", UMBRA_FLOAT32, "raw", "little", "spacings: 0.5 0.25 4\n", b, len);
    vol = check_loads("nrrd spacings", tmp_path("spacings.nrrd"), UMBRA_FLOAT32, DIMS);
    CHECK(vol && vol->spacing[0] == 0.5 && vol->spacing[1] == 0.25 && vol->spacing[2] == 4,
          "spacings: %g %g %g", vol ? vol->spacing[0] : 0, vol ? vol->spacing[1] : 0, vol ? vol->spacing[2] : 0);
    umbra_volume_free(vol);

    /* A 2D image is one slice. */
    const int64_t dims2[3] = { 5, 4, 1 };
    umbra_volume *want2 = expected_volume(UMBRA_UINT8, dims2);
    write_parts("image.nrrd", "NRRD0004\ntype: uchar\ndimension: 2\nsizes: 5 4\nencoding: raw\n\n",
                want2->data, umbra_volume_bytes(want2));
    check_loads_free("nrrd 2D", tmp_path("image.nrrd"), UMBRA_UINT8, dims2);
    umbra_volume_free(want2);
    free(b);
    umbra_volume_free(want);
}

/* ---------------------------------------------------- synthetic MetaImage */

static const char *met_type_name(umbra_type t)
{
    static const char *names[] = { "MET_UCHAR", "MET_CHAR", "MET_USHORT", "MET_SHORT",
                                   "MET_UINT", "MET_INT", "MET_FLOAT", "MET_DOUBLE" };
    return names[t];
}

/* A MetaImage header for DIMS; `extra` goes before ElementDataFile. */
static void mhd_header(char *out, size_t cap, umbra_type t, const char *extra, const char *datafile)
{
    snprintf(out, cap, "ObjectType = Image\nNDims = 3\nDimSize = %lld %lld %lld\nElementType = %s\n%s"
             "ElementDataFile = %s\n", (long long)DIMS[0], (long long)DIMS[1], (long long)DIMS[2],
             met_type_name(t), extra ? extra : "", datafile);
}

static void mhd_plain_cases(void)
{
    size_t len;
    char header[1024];
    /* Every type, as .mha with the data after the header. */
    for (int t = 0; t < UMBRA_TYPE_COUNT; t++) {
        umbra_volume *want = expected_volume((umbra_type)t, DIMS);
        void *b = volume_bytes(want, 0, &len);
        char name[64];
        snprintf(name, sizeof name, "type-%s.mha", umbra_type_name((umbra_type)t));
        mhd_header(header, sizeof header, (umbra_type)t, "BinaryData = True\n", "LOCAL");
        write_parts(name, header, b, len);
        check_loads_free(name, tmp_path(name), (umbra_type)t, DIMS);
        free(b);
        umbra_volume_free(want);
    }
    /* MSB byte order, both spellings of the key. */
    umbra_volume *want = expected_volume(UMBRA_INT32, DIMS);
    void *b = volume_bytes(want, 1, &len);
    mhd_header(header, sizeof header, UMBRA_INT32, "BinaryDataByteOrderMSB = True\n", "LOCAL");
    write_parts("msb.mha", header, b, len);
    check_loads_free("mha MSB", tmp_path("msb.mha"), UMBRA_INT32, DIMS);
    mhd_header(header, sizeof header, UMBRA_INT32, "ElementByteOrderMSB = True\n", "msb.raw");
    write_text("msb.mhd", header);
    write_parts("msb.raw", NULL, b, len);
    check_loads_free("mhd ElementByteOrderMSB", tmp_path("msb.mhd"), UMBRA_INT32, DIMS);
    free(b);
    umbra_volume_free(want);

    /* More bytes than the header gives: read, with a warning. */
    want = expected_volume(UMBRA_UINT8, DIMS);
    mhd_header(header, sizeof header, UMBRA_UINT8, NULL, "LOCAL");
    b = volume_bytes(want, 0, &len);
    unsigned char *longer = malloc(len + 5);
    memcpy(longer, b, len);
    memcpy(longer + len, "EXTRA", 5);
    write_parts("extra.mha", header, longer, len + 5);
    check_extra_bytes_warning("mha extra bytes", tmp_path("extra.mha"), UMBRA_UINT8);
    free(longer);
    free(b);
    umbra_volume_free(want);
}

static void mhd_file_cases(void)
{
    size_t len, zlen;
    char header[1024];
    umbra_volume *want = expected_volume(UMBRA_FLOAT32, DIMS);
    void *b = volume_bytes(want, 0, &len);

    /* Separate .raw with spacing, origin and a rotation. */
    mhd_header(header, sizeof header, UMBRA_FLOAT32, "ElementSpacing = 0.5 0.25 2\nOffset = 1 2 3\n"
               "TransformMatrix = 0 1 0 -1 0 0 0 0 1\n", "frame.raw");
    write_text("frame.mhd", header);
    write_parts("frame.raw", NULL, b, len);
    umbra_volume *vol = check_loads("mhd separate raw", tmp_path("frame.mhd"), UMBRA_FLOAT32, DIMS);
    if (vol) {
        CHECK(vol->spacing[0] == 0.5 && vol->spacing[1] == 0.25 && vol->spacing[2] == 2, "mhd spacing %g %g %g",
              vol->spacing[0], vol->spacing[1], vol->spacing[2]);
        CHECK(vol->origin[0] == 1 && vol->origin[1] == 2 && vol->origin[2] == 3, "mhd origin %g %g %g",
              vol->origin[0], vol->origin[1], vol->origin[2]);
        /* Each triple of TransformMatrix is one axis (a column here). */
        CHECK(vol->directions[1][0] == 1 && vol->directions[0][1] == -1 && vol->directions[2][2] == 1 &&
              vol->directions[0][0] == 0 && vol->directions[1][1] == 0, "mhd directions");
    }
    umbra_volume_free(vol);

    /* ElementSize stands in for a missing ElementSpacing. */
    mhd_header(header, sizeof header, UMBRA_FLOAT32, "ElementSize = 3 2 1\n", "frame.raw");
    write_text("size.mhd", header);
    vol = check_loads("mhd ElementSize", tmp_path("size.mhd"), UMBRA_FLOAT32, DIMS);
    CHECK(vol && vol->spacing[0] == 3 && vol->spacing[1] == 2 && vol->spacing[2] == 1, "ElementSize as spacing");
    umbra_volume_free(vol);

    /* HeaderSize: skip a foreign header; -1: the data is at the end. */
    write_parts("junk.raw", "JUNK HEADER OF 24 BYTES\n", b, len);
    mhd_header(header, sizeof header, UMBRA_FLOAT32, "HeaderSize = 24\n", "junk.raw");
    write_text("hs.mhd", header);
    check_loads_free("mhd HeaderSize", tmp_path("hs.mhd"), UMBRA_FLOAT32, DIMS);
    mhd_header(header, sizeof header, UMBRA_FLOAT32, "HeaderSize = -1\n", "junk.raw");
    write_text("hsend.mhd", header);
    check_loads_free("mhd HeaderSize -1", tmp_path("hsend.mhd"), UMBRA_FLOAT32, DIMS);

    /* zlib, header size right: no warning. */
    void *z = zlib_bytes(b, len, &zlen);
    char extra[128];
    snprintf(extra, sizeof extra, "CompressedData = True\nCompressedDataSize = %zu\n", zlen);
    mhd_header(header, sizeof header, UMBRA_FLOAT32, extra, "z.zraw");
    write_text("z.mhd", header);
    write_parts("z.zraw", NULL, z, zlen);
    int saved = stderr_to(tmp_path("z-stderr.txt"));
    umbra_volume *zv = umbra_volume_load(tmp_path("z.mhd"), NULL);
    stderr_back(saved);
    char *log = read_whole(tmp_path("z-stderr.txt"), NULL);
    CHECK(zv && log[0] == '\0', "mhd zlib: no warning expected, got '%s' (%s)", log, zv ? "" : umbra_error());
    free(log);
    umbra_volume_free(zv);
    check_loads_free("mhd zlib", tmp_path("z.mhd"), UMBRA_FLOAT32, DIMS);
    /* zlib inside the .mha, no CompressedDataSize. */
    mhd_header(header, sizeof header, UMBRA_FLOAT32, "CompressedData = True\n", "LOCAL");
    write_parts("z.mha", header, z, zlen);
    check_loads_free("mha zlib", tmp_path("z.mha"), UMBRA_FLOAT32, DIMS);
    free(z);

    /* One file per z slice: a pattern and a LIST. */
    size_t slice = len / 3;
    for (int k = 0; k < 3; k++) {
        char name[32];
        snprintf(name, sizeof name, "sl%03d.raw", 2 * k + 1);
        write_parts(name, NULL, (char *)b + k * slice, slice);
    }
    mhd_header(header, sizeof header, UMBRA_FLOAT32, NULL, "sl%03d.raw 1 5 2 2");
    write_text("pattern.mhd", header);
    check_loads_free("mhd pattern", tmp_path("pattern.mhd"), UMBRA_FLOAT32, DIMS);
    mhd_header(header, sizeof header, UMBRA_FLOAT32, NULL, "LIST 2\nsl001.raw\nsl003.raw\nsl005.raw");
    write_text("list.mhd", header);
    check_loads_free("mhd LIST", tmp_path("list.mhd"), UMBRA_FLOAT32, DIMS);

    /* 2D. */
    const int64_t dims2[3] = { 5, 4, 1 };
    umbra_volume *want2 = expected_volume(UMBRA_UINT16, dims2);
    write_parts("image.mha", "NDims = 2\nDimSize = 5 4\nElementType = MET_USHORT\nElementDataFile = LOCAL\n",
                want2->data, umbra_volume_bytes(want2));
    check_loads_free("mha 2D", tmp_path("image.mha"), UMBRA_UINT16, dims2);
    umbra_volume_free(want2);
    free(b);
    umbra_volume_free(want);
}

/* ------------------------------------------------------------------- raw */

static void raw_round_trip(void)
{
    const int64_t dims[3] = { 7, 5, 3 };
    umbra_volume *want = expected_volume(UMBRA_UINT16, dims);
    const char *path = tmp_path("round.raw");
    CHECK(umbra_volume_save_raw(want, path) == 0, "save raw: %s", umbra_error());
    umbra_load_options opt;
    umbra_load_options_default(&opt);
    opt.raw = 1;
    opt.raw_type = UMBRA_UINT16;
    memcpy(opt.raw_dims, dims, sizeof dims);
    umbra_volume *vol = umbra_volume_load(path, &opt);
    CHECK(vol != NULL, "raw round trip: %s", umbra_error());
    if (vol)
        CHECK(vol->type == UMBRA_UINT16 && vol->dims[0] == 7 && vol->dims[1] == 5 && vol->dims[2] == 3 &&
              memcmp(vol->data, want->data, umbra_volume_bytes(want)) == 0, "raw round trip differs");
    umbra_volume_free(vol);
    umbra_volume_free(want);
}

/* --------------------------------------------------- the tool on bad input */

/* Run the tool; its stderr goes to err_path. Returns the wait status. */
static int run_tool(char *const argv[], const char *err_path)
{
    fflush(stdout);
    fflush(stderr);
    pid_t pid = fork();
    if (pid == 0) {
        int fd = open(err_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
        int null = open("/dev/null", O_WRONLY);
        dup2(fd, 2);
        dup2(null, 1);
        execv(UMBRA_TOOL, argv);
        _exit(127);
    }
    int status = 0;
    if (pid < 0 || waitpid(pid, &status, 0) != pid) return -1;
    return status;
}

/* Temporary files the tool left beside its output (it writes to
 * NAME.tmp-XXXXXX and renames). */
static int leftover_temporaries(void)
{
    int n = 0;
    DIR *d = opendir(tmpdir);
    for (struct dirent *e; d && (e = readdir(d));) n += strstr(e->d_name, ".tmp-") != NULL;
    if (d) closedir(d);
    return n;
}

/* One failing run: exit 1, no signal, one stderr line naming the file. */
static void expect_one_failure(const char *what, char *const argv[], const char *file)
{
    const char *err_path = tmp_path("tool-stderr.txt");
    int status = run_tool(argv, err_path);
    char *err = read_whole(err_path, NULL);
    if (!err) err = calloc(1, 1);
    CHECK(!WIFSIGNALED(status), "%s: %s killed by signal %d", what, argv[1], WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 1, "%s: %s exit status %d, expected 1", what, argv[1],
          WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    CHECK(count_lines(err) == 1 && err[strlen(err) - 1] == '\n', "%s: %s wrote %d lines to stderr: '%s'",
          what, argv[1], count_lines(err), err);
    CHECK(strstr(err, file) != NULL, "%s: %s: the message does not name '%s': '%s'", what, argv[1], file, err);
    if (!strcmp(argv[1], "info")) printf("  %-44s %s", what, err);
    free(err);
}

static const char EXISTING[] = "an older image that a failed render must leave alone\n";

/* `umbra info FILE` and `umbra render FILE -o OUT.png` must both fail
 * cleanly; render must create no image and leave an existing one intact. */
static void expect_failure(const char *what, const char *name, const char *opt1, const char *opt2)
{
    char file[512], out[512], existing[512];
    snprintf(file, sizeof file, "%s", name[0] == '/' ? name : tmp_path(name));
    snprintf(out, sizeof out, "%s", tmp_path("out.png"));
    snprintf(existing, sizeof existing, "%s", tmp_path("existing.png"));
    unlink(out);
    write_text("existing.png", EXISTING);

    char *info[] = { "umbra", "info", file, (char *)opt1, (char *)opt2, NULL };
    expect_one_failure(what, info, file);
    char *render[] = { "umbra", "render", file, "-o", out, "--size", "16x16", (char *)opt1, (char *)opt2, NULL };
    expect_one_failure(what, render, file);
    CHECK(!file_exists(out), "%s: render created %s", what, out);
    char *over[] = { "umbra", "render", file, "-o", existing, "--size", "16x16", (char *)opt1, (char *)opt2, NULL };
    expect_one_failure(what, over, file);
    size_t n;
    char *now = read_whole(existing, &n);
    CHECK(now && n == strlen(EXISTING) && !memcmp(now, EXISTING, n), "%s: render changed the existing output", what);
    free(now);
    CHECK(leftover_temporaries() == 0, "%s: render left a temporary file", what);
}

static void bad_nrrd(void)
{
    const char *h = "NRRD0004\ntype: short\nencoding: raw\nendian: little\n";
    char text[1024];
    size_t len;
    umbra_volume *want = expected_volume(UMBRA_INT16, DIMS);
    void *b = volume_bytes(want, 0, &len);
    void *z = gzip_bytes(b, len, &len);

    snprintf(text, sizeof text, "%sdimension: 3\nsizes: 5 4 3\n\n", h);
    write_parts("trunc.nrrd", text, b, 100);                   /* 120 bytes needed */
    expect_failure("nrrd truncated attached data", "trunc.nrrd", NULL, NULL);
    write_parts("short.raw", NULL, b, 100);
    write_text("lies.nhdr", "NRRD0004\ntype: short\ndimension: 3\nsizes: 50 40 30\nencoding: raw\n"
               "endian: little\ndata file: short.raw\n");
    expect_failure("nrrd header bigger than its data", "lies.nhdr", NULL, NULL);
    write_text("lies-list.nhdr", "NRRD0004\ntype: short\ndimension: 3\nsizes: 5 4 3\nencoding: raw\n"
               "endian: little\ndata file: LIST\nlist-a.raw\nlist-b.raw\nshort.raw\n");
    write_parts("short.raw", NULL, b, 10);
    expect_failure("nrrd LIST with a short slice file", "lies-list.nhdr", NULL, NULL);

    static const struct { const char *name, *fields, *what; } cases[] = {
        { "huge.nrrd", "dimension: 3\nsizes: 100000 100000 100000\n", "nrrd dims 100000^3" },
        { "huge62.nrrd", "dimension: 3\nsizes: 4611686018427387904 1 1\n", "nrrd dims 2^62" },
        { "huge64.nrrd", "dimension: 3\nsizes: 99999999999999999999 1 1\n", "nrrd dims beyond 64 bits" },
        { "zero.nrrd", "dimension: 3\nsizes: 5 0 3\n", "nrrd zero size" },
        { "negative.nrrd", "dimension: 3\nsizes: 5 -4 3\n", "nrrd negative size" },
        { "fourd.nrrd", "dimension: 4\nsizes: 3 5 4 3\n", "nrrd 4D" },
        { "vector.nrrd", "dimension: 3\nsizes: 3 5 4\nkinds: 3-vector domain domain\n", "nrrd vector axis" },
        { "onedim.nrrd", "dimension: 1\nsizes: 60\n", "nrrd 1D" },
        { "nodata.nrrd", "dimension: 3\nsizes: 5 4 3\ndata file: missing.raw\n", "nrrd missing detached data file" },
        { "stdin.nrrd", "dimension: 3\nsizes: 5 4 3\ndata file: -\n", "nrrd data from stdin" },
        { "fmt.nrrd", "dimension: 3\nsizes: 5 4 3\ndata file: x%d%n%s 1 3 1\n", "nrrd hostile data file pattern" },
        { "wide.nrrd", "dimension: 3\nsizes: 5 4 3\ndata file: x%0200d 1 3 1\n", "nrrd data file pattern too wide" },
        { "range.nrrd", "dimension: 3\nsizes: 5 4 3\ndata file: x%d 0 2147483647 1\n", "nrrd data file range" },
        { "norange.nrrd", "dimension: 3\nsizes: 5 4 3\ndata file: x%d 0 -1 2\n", "nrrd data file pattern names no file" },
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        snprintf(text, sizeof text, "%s%s\n", h, cases[i].fields);
        write_parts(cases[i].name, text, b, 120);
        expect_failure(cases[i].what, cases[i].name, NULL, NULL);
    }
    static const struct { const char *name, *type, *what; } types[] = {
        { "quux.nrrd", "quaternion", "nrrd unknown type" },
        { "int64.nrrd", "int64", "nrrd 64-bit integers" },
        { "block.nrrd", "block\nblock size: 2", "nrrd block type" },
    };
    for (size_t i = 0; i < sizeof types / sizeof types[0]; i++) {
        snprintf(text, sizeof text, "NRRD0004\ntype: %s\ndimension: 3\nsizes: 5 4 3\nencoding: raw\n"
                 "endian: little\n\n", types[i].type);
        static const char zeros[960];       /* enough for any of these types */
        write_parts(types[i].name, text, zeros, sizeof zeros);
        expect_failure(types[i].what, types[i].name, NULL, NULL);
    }
    /* gzip: a valid header, then damage; and a stream cut short. */
    unsigned char *bad = malloc(len);
    memcpy(bad, z, len);
    for (size_t i = 12; i < len; i++) bad[i] ^= 0x5a;
    snprintf(text, sizeof text, "NRRD0004\ntype: short\ndimension: 3\nsizes: 5 4 3\nencoding: gzip\nendian: little\n\n");
    write_parts("corrupt-gz.nrrd", text, bad, len);
    expect_failure("nrrd corrupt gzip", "corrupt-gz.nrrd", NULL, NULL);
    write_parts("cut-gz.nrrd", text, z, len / 2);
    expect_failure("nrrd gzip cut short", "cut-gz.nrrd", NULL, NULL);
    size_t bzlen;
    unsigned char *bz = bzip2_bytes(b, 120, &bzlen);
    for (size_t i = 10; i < bzlen; i++) bz[i] ^= 0x5a;     /* keep the "BZh9" magic */
    snprintf(text, sizeof text, "NRRD0004\ntype: short\ndimension: 3\nsizes: 5 4 3\nencoding: bzip2\nendian: little\n\n");
    write_parts("corrupt-bz2.nrrd", text, bz, bzlen);
    expect_failure("nrrd corrupt bzip2", "corrupt-bz2.nrrd", NULL, NULL);
    free(bz);
    snprintf(text, sizeof text, "NRRD0004\ntype: short\ndimension: 3\nsizes: 5 4 3\nencoding: ascii\n\n1 2 3 x 5\n");
    write_text("bad-ascii.nrrd", text);
    expect_failure("nrrd ascii with a non-number", "bad-ascii.nrrd", NULL, NULL);
    write_text("notnrrd.nrrd", "this is not a volume\n");
    expect_failure("nrrd not a NRRD file", "notnrrd.nrrd", NULL, NULL);
    expect_failure("nrrd file does not exist", "nonexistent.nrrd", NULL, NULL);
    free(bad);
    free(z);
    free(b);
    umbra_volume_free(want);
}

static void bad_mhd(void)
{
    char text[1024];
    size_t len, zlen;
    umbra_volume *want = expected_volume(UMBRA_INT16, DIMS);
    void *b = volume_bytes(want, 0, &len);
    void *z = zlib_bytes(b, len, &zlen);

    mhd_header(text, sizeof text, UMBRA_INT16, NULL, "LOCAL");
    write_parts("trunc.mha", text, b, len - 1);
    expect_failure("mha truncated data", "trunc.mha", NULL, NULL);
    write_parts("short.raw", NULL, b, 100);
    mhd_header(text, sizeof text, UMBRA_INT16, NULL, "short.raw");
    write_text("lies.mhd", text);
    expect_failure("mhd header bigger than its data", "lies.mhd", NULL, NULL);
    mhd_header(text, sizeof text, UMBRA_INT16, "HeaderSize = 5000\n", "detached.raw");
    write_text("hsbig.mhd", text);
    expect_failure("mhd HeaderSize beyond the data", "hsbig.mhd", NULL, NULL);

    static const struct { const char *name, *header, *what; } cases[] = {
        { "huge.mhd", "NDims = 3\nDimSize = 100000 100000 100000\nElementType = MET_SHORT\nElementDataFile = detached.raw\n", "mhd dims 100000^3" },
        { "huge62.mhd", "NDims = 3\nDimSize = 4611686018427387904 1 1\nElementType = MET_SHORT\nElementDataFile = detached.raw\n", "mhd dims 2^62" },
        { "huge64.mhd", "NDims = 3\nDimSize = 99999999999999999999 1 1\nElementType = MET_SHORT\nElementDataFile = detached.raw\n", "mhd dims beyond 64 bits" },
        { "zero.mhd", "NDims = 3\nDimSize = 5 0 3\nElementType = MET_SHORT\nElementDataFile = detached.raw\n", "mhd zero size" },
        { "negative.mhd", "NDims = 3\nDimSize = 5 -4 3\nElementType = MET_SHORT\nElementDataFile = detached.raw\n", "mhd negative size" },
        { "fewdims.mhd", "NDims = 3\nDimSize = 5 4\nElementType = MET_SHORT\nElementDataFile = detached.raw\n", "mhd DimSize too short" },
        { "fourd.mhd", "NDims = 4\nDimSize = 5 4 3 1\nElementType = MET_SHORT\nElementDataFile = detached.raw\n", "mhd NDims 4" },
        { "type.mhd", "NDims = 3\nDimSize = 5 4 3\nElementType = MET_QUUX\nElementDataFile = detached.raw\n", "mhd unknown type" },
        { "channels.mhd", "NDims = 3\nDimSize = 5 4 1\nElementNumberOfChannels = 3\nElementType = MET_SHORT\nElementDataFile = detached.raw\n", "mhd 3 channels" },
        { "nodims.mhd", "NDims = 3\nElementType = MET_SHORT\nElementDataFile = detached.raw\n", "mhd no DimSize" },
        { "nofile.mhd", "NDims = 3\nDimSize = 5 4 3\nElementType = MET_SHORT\n", "mhd no ElementDataFile" },
        { "missing.mhd", "NDims = 3\nDimSize = 5 4 3\nElementType = MET_SHORT\nElementDataFile = missing.raw\n", "mhd missing data file" },
        { "fmt.mhd", "NDims = 3\nDimSize = 5 4 3\nElementType = MET_SHORT\nElementDataFile = x%d%n%s 1 3 1\n", "mhd hostile pattern" },
        { "nopct.mhd", "NDims = 3\nDimSize = 5 4 3\nElementType = MET_SHORT\nElementDataFile = abc 1 3 1%\n", "mhd pattern without %d" },
        { "spacing.mhd", "NDims = 3\nDimSize = 5 4 3\nElementSpacing = 1 nan 1\nElementType = MET_SHORT\nElementDataFile = detached.raw\n", "mhd bad spacing" },
        { "garbage.mhd", "\x89PNG\r\n\x1a\n binary", "mhd not a header" },
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        write_text(cases[i].name, cases[i].header);
        expect_failure(cases[i].what, cases[i].name, NULL, NULL);
    }
    /* zlib: damaged, and cut short. */
    unsigned char *bad = malloc(zlen);
    memcpy(bad, z, zlen);
    for (size_t i = 4; i < zlen; i++) bad[i] ^= 0x33;
    snprintf(text, sizeof text, "NDims = 3\nDimSize = 5 4 3\nElementType = MET_SHORT\nCompressedData = True\n"
             "CompressedDataSize = %zu\nElementDataFile = LOCAL\n", zlen);
    write_parts("corrupt-z.mha", text, bad, zlen);
    expect_failure("mha corrupt zlib", "corrupt-z.mha", NULL, NULL);
    write_parts("cut-z.zraw", NULL, z, zlen / 2);
    write_text("cut-z.mhd", "NDims = 3\nDimSize = 5 4 3\nElementType = MET_SHORT\nCompressedData = True\n"
               "ElementDataFile = cut-z.zraw\n");
    expect_failure("mhd zlib cut short", "cut-z.mhd", NULL, NULL);
    free(bad);
    free(z);
    free(b);
    umbra_volume_free(want);
}

static void bad_raw(void)
{
    char data[100] = { 0 };
    write_parts("x.raw", NULL, data, sizeof data);          /* 4*4*4 uint16 needs 128 */
    expect_failure("raw too short for --raw 4,4,4,uint16", "x.raw", "--raw", "4,4,4,uint16");
}

/* The success path through the tool, for contrast. */
static void good_render(void)
{
    const char *out = tmp_path("good.png");
    char file[512];
    snprintf(file, sizeof file, "%s", tmp_path("detached.nhdr"));
    char *argv[] = { "umbra", "render", file, "-o", (char *)out, "--size", "16x16", NULL };
    int status = run_tool(argv, tmp_path("good-stderr.txt"));
    CHECK(WIFEXITED(status) && WEXITSTATUS(status) == 0 && file_exists(out), "render of a good NRRD failed");
}

int main(void)
{
    snprintf(tmpdir, sizeof tmpdir, "/tmp/umbra-test-readers-XXXXXX");
    if (!mkdtemp(tmpdir)) { perror("mkdtemp"); return 2; }

    check_headsq();
    check_frog();
    nrrd_plain_cases();
    nrrd_encoding_cases();
    nrrd_frame_cases();
    mhd_plain_cases();
    mhd_file_cases();
    raw_round_trip();
    good_render();
    printf("bad input (umbra info's message):\n");
    bad_nrrd();
    bad_mhd();
    bad_raw();

    int rc = check_finish("test_readers");
    if (rc) printf("files kept in %s\n", tmpdir);
    else remove_tree(tmpdir);
    return rc;
}
