/* mhd.c -- MetaImage volumes (.mhd header with separate data, .mha with
 * the data after the header), read by hand: ITK's MetaIO is the only
 * library for it.
 *
 * A header is "Key = Value" lines ending with ElementDataFile, which is
 * LOCAL (the data follows that line), one file name (relative to the
 * header's folder), "LIST [dim]" followed by one name per line, or a
 * "pattern%d min max step [dim]". Everything the header says is checked
 * (counts, ranges, overflow, file sizes) before the volume is allocated. */
#include "base/error.h"
#include "base/vec3.h"
#include "base/mem.h"
#include "base/sys.h"
#include "base/files.h"
#include "io/io.h"
#include "umbra.h"

#include <stdio.h>
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* Real headers are well under a kilobyte; a LIST of slice names stays far
 * below this. */
#define MHD_HEADER_MAX (1u << 20)
#define MHD_MAX_FIELDS 1024      /* ITK adds its metadata as fields */
#define MHD_MAX_FILES 1000000
#define MHD_NAME_MAX 4096

typedef struct { const char *key, *value; } mhd_field;

typedef struct {
    const char *path;
    char *text;                 /* the header, cut into lines in place */
    mhd_field fields[MHD_MAX_FIELDS];
    int nfields;
    int64_t data_start;         /* byte after the ElementDataFile line */

    int ndims;
    int64_t dims[3];
    int64_t channels;           /* ElementNumberOfChannels, interleaved */
    umbra_type type;
    double spacing[3], origin[3], matrix[9];
    int have_matrix, msb, compressed;
    int64_t compressed_size;    /* -1: not given */
    int64_t header_size;        /* -2: not given; -1: data at the end */

    /* Data files: LOCAL (the header file itself), a list, or a pattern. */
    int local;
    char **list;                /* points into text */
    int nfiles;
    const char *pattern;        /* "prefix%0Nd suffix" up to pattern_len */
    size_t pattern_len;
    long pattern_min, pattern_step;
    char dir[MHD_NAME_MAX];     /* the header's folder, with '/', or "" */
} mhd;

/* ------------------------------------------------------ header lines */

static char *trim(char *s)
{
    while (isspace((unsigned char)*s)) s++;
    size_t n = strlen(s);
    while (n && isspace((unsigned char)s[n - 1])) s[--n] = '\0';
    return s;
}

/* Split "Key = Value"; the ElementDataFile line ends the header. Returns 1
 * at ElementDataFile, 0 for another field, -1 on error. */
static int parse_line(mhd *h, char *line, int lineno)
{
    char *s = trim(line);
    if (!*s) return 0;
    char *eq = strchr(s, '=');
    if (!eq) return umbra_error_set("'%s': line %d is not 'Key = Value' (is this a MetaImage header?)",
                                    h->path, lineno);
    *eq = '\0';
    if (h->nfields == MHD_MAX_FIELDS)
        return umbra_error_set("'%s': the header has more than %d fields", h->path, MHD_MAX_FIELDS);
    mhd_field *f = &h->fields[h->nfields++];
    f->key = trim(s);
    f->value = trim(eq + 1);
    return strcasecmp(f->key, "ElementDataFile") == 0;
}

/* After "ElementDataFile = LIST", every following line names a file. */
static int collect_list(mhd *h, char *rest)
{
    int cap = 64;
    h->list = malloc((size_t)cap * sizeof *h->list);
    if (!h->list) return umbra_error_set("out of memory reading '%s'", h->path);
    char *save = NULL;
    for (char *line = strtok_r(rest, "\n", &save); line; line = strtok_r(NULL, "\n", &save)) {
        char *name = trim(line);
        if (!*name) continue;
        if (h->nfiles == MHD_MAX_FILES)
            return umbra_error_set("'%s': the LIST names more than %d files", h->path, MHD_MAX_FILES);
        if (h->nfiles == cap) {
            char **grown = realloc(h->list, (size_t)cap * 2 * sizeof *grown);
            if (!grown) return umbra_error_set("out of memory reading '%s'", h->path);
            h->list = grown;
            cap *= 2;
        }
        h->list[h->nfiles++] = name;
    }
    if (!h->nfiles) return umbra_error_set("'%s': ElementDataFile = LIST names no files", h->path);
    return 0;
}

/* Read the header (never more than MHD_HEADER_MAX bytes) and split it into
 * fields; the voxel data of a .mha is not read here. */
static int read_header(mhd *h)
{
    int64_t size = um_file_size(h->path);
    if (size < 0) return -1;
    size_t want = size > MHD_HEADER_MAX ? MHD_HEADER_MAX : (size_t)size;
    FILE *f = um_open_regular(h->path);
    if (!f) return -1;
    h->text = malloc(want + 1);
    if (!h->text) { fclose(f); return umbra_error_set("out of memory reading '%s'", h->path); }
    size_t got = fread(h->text, 1, want, f);
    fclose(f);
    h->text[got] = '\0';

    char *p = h->text;
    for (int lineno = 1; p < h->text + got; lineno++) {
        char *nl = memchr(p, '\n', (size_t)(h->text + got - p));
        if (!nl && (int64_t)got < size) break;     /* line cut by the limit */
        char *next = nl ? nl + 1 : h->text + got;
        if (memchr(p, '\0', (size_t)(next - p)))
            return umbra_error_set("'%s': line %d of the header holds binary data "
                                   "(is this a MetaImage header?)", h->path, lineno);
        if (nl) *nl = '\0';
        int rc = parse_line(h, p, lineno);
        if (rc < 0) return -1;
        if (rc == 1) {
            h->data_start = (int64_t)(next - h->text);
            const char *v = h->fields[h->nfields - 1].value;
            if (!strncasecmp(v, "LIST", 4) && (!v[4] || isspace((unsigned char)v[4]))) {
                if ((int64_t)got < size)
                    return umbra_error_set("'%s': the LIST of data files goes on past %u bytes",
                                           h->path, MHD_HEADER_MAX);
                return collect_list(h, next);
            }
            return 0;
        }
        p = next;
    }
    if ((int64_t)got < size)
        return umbra_error_set("'%s': no ElementDataFile line within the first %u bytes of the header",
                               h->path, MHD_HEADER_MAX);
    return umbra_error_set("'%s': the header has no ElementDataFile line", h->path);
}

static const mhd_field *find(const mhd *h, const char *key)
{
    for (int i = 0; i < h->nfields; i++)
        if (!strcasecmp(h->fields[i].key, key)) return &h->fields[i];
    return NULL;
}

/* ---------------------------------------------------- field values */

/* Exactly n finite numbers. */
static int get_doubles(const mhd *h, const mhd_field *f, double *out, int n)
{
    if (um_io_parse_numbers(f->value, out, n, 0))
        return umbra_error_set("'%s': %s needs %d numbers, not '%s'", h->path, f->key, n, f->value);
    return 0;
}

/* Exactly n whole numbers. */
static int get_ints(const mhd *h, const mhd_field *f, int64_t *out, int n)
{
    const char *p = f->value;
    for (int i = 0; i < n; i++) {
        char *end;
        errno = 0;
        long long v = strtoll(p, &end, 10);
        if (end == p || (*end && !isspace((unsigned char)*end)))
            return umbra_error_set("'%s': %s needs %d whole numbers, not '%s'", h->path, f->key, n, f->value);
        if (errno == ERANGE)
            return umbra_error_set("'%s': %s value '%.*s' is absurdly large", h->path, f->key,
                                   (int)(end - p > 40 ? 40 : end - p), p);
        out[i] = v;
        p = end;
    }
    while (isspace((unsigned char)*p)) p++;
    if (*p) return umbra_error_set("'%s': %s needs %d whole numbers, not '%s'", h->path, f->key, n, f->value);
    return 0;
}

static int get_bool(const mhd *h, const mhd_field *f, int *out)
{
    if (!strcasecmp(f->value, "True") || !strcmp(f->value, "1")) { *out = 1; return 0; }
    if (!strcasecmp(f->value, "False") || !strcmp(f->value, "0")) { *out = 0; return 0; }
    return umbra_error_set("'%s': %s must be True or False, not '%s'", h->path, f->key, f->value);
}

/* The first of several equivalent keys that is present. */
static const mhd_field *find_any(const mhd *h, const char *const *keys)
{
    for (; *keys; keys++) {
        const mhd_field *f = find(h, *keys);
        if (f) return f;
    }
    return NULL;
}

static int parse_type(mhd *h, const mhd_field *f)
{
    static const struct { const char *name; umbra_type type; } types[] = {
        { "MET_UCHAR", UMBRA_UINT8 }, { "MET_CHAR", UMBRA_INT8 },
        { "MET_USHORT", UMBRA_UINT16 }, { "MET_SHORT", UMBRA_INT16 },
        { "MET_UINT", UMBRA_UINT32 }, { "MET_INT", UMBRA_INT32 },
        /* MetaIO stores MET_LONG and MET_ULONG in 4 bytes. */
        { "MET_ULONG", UMBRA_UINT32 }, { "MET_LONG", UMBRA_INT32 },
        { "MET_FLOAT", UMBRA_FLOAT32 }, { "MET_DOUBLE", UMBRA_FLOAT64 },
    };
    if (!f) return umbra_error_set("'%s': the header has no ElementType", h->path);
    for (size_t i = 0; i < sizeof types / sizeof types[0]; i++)
        if (!strcasecmp(f->value, types[i].name)) { h->type = types[i].type; return 0; }
    if (strstr(f->value, "_ARRAY"))
        return umbra_error_set("'%s': ElementType %s is vector data; umbra reads scalar volumes only",
                               h->path, f->value);
    return umbra_error_set("'%s': unsupported ElementType '%s' (MET_UCHAR, MET_CHAR, MET_USHORT, MET_SHORT, "
                           "MET_UINT, MET_INT, MET_FLOAT or MET_DOUBLE)", h->path, f->value);
}

/* NDims and DimSize: 3D, or 2D as one slice. */
static int parse_dims(mhd *h)
{
    const mhd_field *f = find(h, "NDims");
    int64_t nd;
    if (!f) return umbra_error_set("'%s': the header has no NDims", h->path);
    if (get_ints(h, f, &nd, 1)) return -1;
    if (nd < 2 || nd > 3)
        return umbra_error_set("'%s': NDims = %lld; umbra reads 3D volumes (or a 2D image as one slice)",
                               h->path, (long long)nd);
    h->ndims = (int)nd;
    f = find(h, "DimSize");
    if (!f) return umbra_error_set("'%s': the header has no DimSize", h->path);
    h->dims[2] = 1;
    if (get_ints(h, f, h->dims, h->ndims)) return -1;
    for (int a = 0; a < h->ndims; a++)
        if (h->dims[a] < 1)
            return umbra_error_set("'%s': DimSize along %c is %lld; every size must be at least 1",
                                   h->path, "xyz"[a], (long long)h->dims[a]);
    return 0;
}

/* Spacing, origin and axis directions. */
static int parse_frame(mhd *h)
{
    static const char *const spacing_keys[] = { "ElementSpacing", "ElementSize", NULL };
    static const char *const origin_keys[] = { "Offset", "Origin", "Position", NULL };
    static const char *const matrix_keys[] = { "TransformMatrix", "Rotation", "Orientation", NULL };
    int n = h->ndims;
    for (int a = 0; a < 3; a++) { h->spacing[a] = 1; h->origin[a] = 0; }
    const mhd_field *f = find_any(h, spacing_keys);
    if (f && get_doubles(h, f, h->spacing, n)) return -1;
    if ((f = find_any(h, origin_keys)) && get_doubles(h, f, h->origin, n)) return -1;
    if ((f = find_any(h, matrix_keys))) {
        if (get_doubles(h, f, h->matrix, n * n)) return -1;
        h->have_matrix = 1;
    }
    return 0;
}

/* Byte order, compression, channels, header size. */
static int parse_encoding(mhd *h)
{
    static const char *const msb_keys[] = { "BinaryDataByteOrderMSB", "ElementByteOrderMSB", NULL };
    const mhd_field *f;
    int binary = 1;
    if ((f = find(h, "ObjectType")) && strcasecmp(f->value, "Image"))
        return umbra_error_set("'%s': ObjectType is '%s', not Image", h->path, f->value);
    if ((f = find(h, "BinaryData")) && get_bool(h, f, &binary)) return -1;
    if (!binary) return umbra_error_set("'%s': BinaryData = False (voxels as text) is not supported", h->path);
    if ((f = find_any(h, msb_keys)) && get_bool(h, f, &h->msb)) return -1;
    if ((f = find(h, "CompressedData")) && get_bool(h, f, &h->compressed)) return -1;
    int64_t v;
    h->compressed_size = -1;
    if ((f = find(h, "CompressedDataSize"))) {
        if (get_ints(h, f, &v, 1)) return -1;
        if (v < 1) return umbra_error_set("'%s': CompressedDataSize %lld must be positive", h->path, (long long)v);
        h->compressed_size = v;
    }
    h->header_size = -2;
    if ((f = find(h, "HeaderSize"))) {
        if (get_ints(h, f, &v, 1)) return -1;
        if (v < -1) return umbra_error_set("'%s': HeaderSize %lld must be -1 or more", h->path, (long long)v);
        h->header_size = v;
    }
    if ((f = find(h, "ElementNumberOfChannels"))) {
        if (get_ints(h, f, &v, 1)) return -1;
        if (v < 1 || v > 1024)
            return umbra_error_set("'%s': ElementNumberOfChannels = %lld (1 to 1024)", h->path, (long long)v);
        h->channels = v;
    }
    return 0;
}

/* ---------------------------------------------------------- data files */

/* A pattern goes through no printf: accept exactly one %d, optionally
 * %0Nd with N at most 10, and no other '%'. */
static int parse_pattern(mhd *h, const char *value)
{
    size_t n = strcspn(value, " \t");
    const char *pct = NULL;
    for (size_t i = 0; i < n; i++) {
        if (value[i] != '%') continue;
        size_t j = i + 1 + (value[i + 1] == '0');
        int digits = 0, width = 0;
        while (j < n && isdigit((unsigned char)value[j]) && digits < 3) { width = width * 10 + value[j++] - '0'; digits++; }
        if (pct || j >= n || value[j] != 'd' || width > 10)
            return umbra_error_set("'%s': the ElementDataFile pattern '%.*s' must contain exactly one %%d "
                                   "(optionally %%0Nd with N at most 10) and no other '%%'", h->path, (int)n, value);
        pct = value + i;
        i = j;
    }
    if (!pct)
        return umbra_error_set("'%s': the ElementDataFile pattern '%.*s' has no %%d", h->path, (int)n, value);
    char *end;
    const char *p = value + n;
    long v[3];
    for (int k = 0; k < 3; k++) {
        errno = 0;
        v[k] = strtol(p, &end, 10);
        if (end == p || errno == ERANGE || (*end && !isspace((unsigned char)*end)) || labs(v[k]) > 1000000000L)
            return umbra_error_set("'%s': the ElementDataFile pattern needs MIN MAX STEP as whole numbers "
                                   "of at most 10^9", h->path);
        p = end;
    }
    /* Counted as MetaIO loops: from MIN while not past MAX. */
    long count = 0;
    if ((v[2] > 0 && v[1] >= v[0]) || (v[2] < 0 && v[1] <= v[0])) count = (v[1] - v[0]) / v[2] + 1;
    if (count < 1 || count > MHD_MAX_FILES)
        return umbra_error_set("'%s': the ElementDataFile pattern from %ld to %ld in steps of %ld does not "
                               "give between 1 and %d files", h->path, v[0], v[1], v[2], MHD_MAX_FILES);
    h->pattern = value;
    h->pattern_len = n;
    h->pattern_min = v[0];
    h->pattern_step = v[2];
    h->nfiles = (int)count;
    return 0;
}

/* The header's folder, so that data file names are relative to it. */
static int set_dir(mhd *h)
{
    const char *slash = strrchr(h->path, '/');
    size_t n = slash ? (size_t)(slash - h->path) + 1 : 0;
    if (n >= sizeof h->dir) return umbra_error_set("'%s': the path is too long", h->path);
    memcpy(h->dir, h->path, n);
    h->dir[n] = '\0';
    return 0;
}

static int parse_data_files(mhd *h)
{
    const char *value = h->fields[h->nfields - 1].value;
    if (set_dir(h)) return -1;
    if (h->list) return 0;                      /* collected with the header */
    if (!*value) return umbra_error_set("'%s': ElementDataFile is empty", h->path);
    if (!strcasecmp(value, "LOCAL")) { h->local = 1; h->nfiles = 1; return 0; }
    if (strchr(value, '%')) return parse_pattern(h, value);
    h->list = malloc(sizeof *h->list);
    if (!h->list) return umbra_error_set("out of memory reading '%s'", h->path);
    h->list[0] = (char *)value;
    h->nfiles = 1;
    return 0;
}

/* Name of data file i: relative names are taken from the header's folder. */
static int data_file_name(const mhd *h, int i, char *out, size_t cap)
{
    char name[MHD_NAME_MAX];
    int n;
    if (h->local) {
        n = snprintf(out, cap, "%s", h->path);
        return n < 0 || (size_t)n >= cap ? umbra_error_set("'%s': the path is too long", h->path) : 0;
    }
    if (h->pattern) {
        const char *pct = strchr(h->pattern, '%');
        long num = h->pattern_min + (long)i * h->pattern_step;
        int zero = pct[1] == '0';
        const char *q = pct + 1 + zero;
        int width = atoi(q);
        while (isdigit((unsigned char)*q)) q++;
        n = snprintf(name, sizeof name, zero ? "%.*s%0*ld%.*s" : "%.*s%*ld%.*s", (int)(pct - h->pattern),
                     h->pattern, width, num, (int)(h->pattern + h->pattern_len - q - 1), q + 1);
    } else {
        n = snprintf(name, sizeof name, "%s", h->list[i]);
    }
    if (n < 0 || (size_t)n >= sizeof name) return umbra_error_set("'%s': a data file name is too long", h->path);
    n = snprintf(out, cap, "%s%s", name[0] == '/' ? "" : h->dir, name);
    return n < 0 || (size_t)n >= cap ? umbra_error_set("'%s': a data file name is too long", h->path) : 0;
}

/* A message about a separate data file also names the header that points
 * to it (the header is what the user gave). */
static int blame_header(const mhd *h)
{
    if (h->local) return -1;
    char why[1024];
    snprintf(why, sizeof why, "%s", umbra_error());
    return umbra_error_set("'%s': %s", h->path, why);
}

/* Where the data of one file starts and how many bytes of it to read:
 * `share` bytes raw, or everything from the start to the end compressed.
 * *extra: raw bytes after the part the header describes. */
static int locate_data(const mhd *h, const char *name, int64_t share, int64_t *offset, int64_t *len,
                       int64_t *extra)
{
    int64_t size = um_file_size(name);
    if (size < 0) return blame_header(h);
    int64_t start = h->local ? h->data_start : 0;
    if (h->header_size >= 0) start = h->header_size;
    if (h->header_size == -1) {
        /* Data at the end of the file: only its length says where. */
        int64_t tail = h->compressed ? h->compressed_size : share;
        if (tail < 0)
            return umbra_error_set("'%s': HeaderSize = -1 with compressed data needs CompressedDataSize", h->path);
        start = size - tail;
    }
    int64_t have = size - start;
    if (h->compressed && (start < 0 || have < 1))
        return umbra_error_set("'%s' is truncated: no compressed voxel data from byte %lld of '%s', "
                               "which has %lld bytes", h->path, (long long)(start > 0 ? start : 0), name,
                               (long long)size);
    if (!h->compressed && (start < 0 || have < share))
        return umbra_error_set("'%s' is truncated: the header gives %lld bytes of voxel data from byte %lld "
                               "of '%s', which has %lld bytes", h->path, (long long)share,
                               (long long)(start > 0 ? start : 0), name, (long long)size);
    *offset = start;
    *len = h->compressed ? have : share;
    *extra = h->compressed ? 0 : have - share;
    return 0;
}

/* Read one file's part of the volume into dst (share bytes); compressed
 * parts are read whole (len bytes) and inflated. */
static int read_part(const mhd *h, const char *name, int64_t offset, int64_t len,
                     void *dst, int64_t share)
{
    FILE *f = um_open_regular(name);
    if (!f) return -1;
    int rc;
    if (!h->compressed) {
        rc = um_io_read_exact(f, name, offset, dst, (size_t)share);
    } else {
        void *packed = malloc((size_t)len);
        rc = packed ? um_io_read_exact(f, name, offset, packed, (size_t)len)
                    : umbra_error_set("out of memory reading '%s'", name);
        if (!rc) rc = um_io_inflate(name, packed, (size_t)len, dst, (size_t)share);
        free(packed);
    }
    fclose(f);
    return rc;
}

/* Check every file before allocating anything; returns the largest
 * compressed part (which is read whole) through *max_packed, and the
 * warning to print if the volume then reads well (the header's
 * CompressedDataSize disagrees with the file, or raw data is followed by
 * bytes the header does not account for). */
static int check_files(const mhd *h, int64_t share, int64_t *max_packed, char *warning, size_t cap)
{
    *max_packed = 0;
    warning[0] = '\0';
    for (int i = 0; i < h->nfiles; i++) {
        char name[2 * MHD_NAME_MAX];
        int64_t offset, len, extra;
        if (data_file_name(h, i, name, sizeof name) || locate_data(h, name, share, &offset, &len, &extra))
            return -1;
        if (h->compressed && len > *max_packed) *max_packed = len;
        /* zlib inflates at most 1032:1: a claim beyond that is refused
         * before the volume is allocated. */
        if (h->compressed && (uint64_t)share > 1032 * (uint64_t)len + 1024)
            return umbra_error_set("'%s': %lld bytes of compressed data in '%s' cannot hold the %lld bytes of "
                                   "voxel data the header gives", h->path, (long long)len, name, (long long)share);
        /* One compressed file: CompressedDataSize should be what it holds. */
        if (h->compressed && h->nfiles == 1 && h->compressed_size >= 0 && h->compressed_size != len)
            snprintf(warning, cap, "'%s' says CompressedDataSize = %lld but the file holds %lld bytes of "
                     "compressed data; the whole stream was read", h->path, (long long)h->compressed_size,
                     (long long)len);
        if (extra > 0 && !warning[0])
            snprintf(warning, cap, "'%s' has %lld bytes after the %lld of voxel data its header gives; "
                     "they are ignored", name, (long long)extra, (long long)share);
    }
    return 0;
}

static int read_volume_data(const mhd *h, umbra_volume *vol, int64_t share)
{
    for (int i = 0; i < h->nfiles; i++) {
        char name[2 * MHD_NAME_MAX];
        int64_t offset, len, extra;
        if (data_file_name(h, i, name, sizeof name) || locate_data(h, name, share, &offset, &len, &extra))
            return -1;
        if (read_part(h, name, offset, len, (char *)vol->data + (size_t)i * (size_t)share, share))
            return blame_header(h);
    }
    if (h->msb != um_host_is_big_endian())
        um_swap_bytes(vol->data, umbra_volume_count(vol), umbra_type_size(vol->type));
    return 0;
}

/* The box of the pending request (um_io_box_pending) from the one data
 * file: raw rows read, compressed data inflated as a stream. */
static umbra_volume *read_box(const mhd *h, int64_t bytes)
{
    char name[2 * MHD_NAME_MAX];
    int64_t offset, len, extra;
    if (data_file_name(h, 0, name, sizeof name) || locate_data(h, name, bytes, &offset, &len, &extra)) return NULL;
    FILE *f = um_open_regular(name);
    if (!f) { blame_header(h); return NULL; }
    umbra_volume *vol = h->compressed ? um_io_inflate_box(f, name, offset, len, 0, h->dims, h->type, h->msb, 0)
                                      : um_io_read_volume(f, name, offset, h->dims, h->type, h->msb);
    fclose(f);
    if (!vol) blame_header(h);
    return vol;
}

/* TransformMatrix lists each axis's direction in turn (ITK's reading of
 * it); vol->directions holds them as unit columns. AnatomicalOrientation
 * makes the volume's space LPS. */
static int set_frame(const mhd *h, umbra_volume *vol)
{
    int n = h->ndims;
    for (int a = 0; a < 3; a++) {
        vol->spacing[a] = h->spacing[a];
        vol->origin[a] = h->origin[a];
    }
    if (h->have_matrix)
        for (int a = 0; a < n; a++) {
            double col[3] = { 0, 0, 0 };
            for (int r = 0; r < n; r++) col[r] = h->matrix[a * n + r];
            if (!(v3_normalize(col) > 0))
                return umbra_error_set("'%s': TransformMatrix gives axis %c no direction", h->path, "xyz"[a]);
            for (int r = 0; r < 3; r++) vol->directions[r][a] = col[r];
        }
    /* ITK, which writes AnatomicalOrientation (the letters of the axes'
     * directions, e.g. RAI), places MetaImages in LPS; without it the file
     * names no space. */
    const mhd_field *f = find(h, "AnatomicalOrientation");
    if (f && strlen(f->value) >= (size_t)n && strspn(f->value, "LRAPSIlrapsi") >= (size_t)n) {
        char name[48];
        snprintf(name, sizeof name, "LPS (MetaImage, orientation %.8s)", f->value);
        um_io_set_space(vol, "LPS", name);
    }
    return 0;
}

static int parse_header(mhd *h)
{
    if (read_header(h) || parse_dims(h) || parse_type(h, find(h, "ElementType")) ||
        parse_frame(h) || parse_encoding(h) || parse_data_files(h))
        return -1;
    return 0;
}

umbra_volume *um_read_mhd(const char *path, const umbra_load_options *opt)
{
    mhd *h = calloc(1, sizeof *h);
    if (!h) { umbra_error_set("out of memory reading '%s'", path); return NULL; }
    h->path = path;
    umbra_volume *vol = NULL;
    int64_t bytes, packed;
    char warning[2 * MHD_NAME_MAX + 200];
    h->channels = 1;
    if (parse_header(h)) goto fail;
    if (um_io_component_check(path, "its ElementNumberOfChannels", h->channels, opt)) goto fail;
    /* The channels are interleaved: read as a volume channels times wider. */
    const int64_t vd[3] = {h->dims[0], h->dims[1], h->dims[2]};
    if (h->dims[0] > INT64_MAX / h->channels) {
        umbra_error_set("'%s': DimSize %lld times %lld channels overflows", path, (long long)h->dims[0],
                        (long long)h->channels);
        goto fail;
    }
    h->dims[0] *= h->channels;
    if ((bytes = um_io_volume_bytes(path, h->dims, h->type)) < 0) goto fail;
    if (bytes % h->nfiles) {
        umbra_error_set("'%s': %lld bytes of voxel data cannot be split evenly over %d data files",
                        path, (long long)bytes, h->nfiles);
        goto fail;
    }
    if (check_files(h, bytes / h->nfiles, &packed, warning, sizeof warning)) goto fail;
    /* The compressed input is held next to the volume while it inflates. */
    char what[4200];
    snprintf(what, sizeof what, "'%s' (%lld x %lld x %lld %s)", path, (long long)h->dims[0],
             (long long)h->dims[1], (long long)h->dims[2], umbra_type_name(h->type));
    if (h->nfiles == 1 && !h->compressed && h->channels <= 1 && !opt->have_component && um_io_box_pending() &&
        !um_io_box_pending()->done) {
        /* One raw data file of one channel, for a box (umbra_volume_load_box): its rows only. */
        if (!(vol = read_box(h, bytes)) || set_frame(h, vol)) goto fail;
    } else if (h->nfiles == 1 && h->compressed && h->channels <= 1 && !opt->have_component && um_io_box_pending() &&
               !um_io_box_pending()->done) {
        /* One compressed data file of one channel, for a box: inflated as
         * a stream, the box's rows kept (um_io_inflate_box). */
        if (!(vol = read_box(h, bytes)) || set_frame(h, vol)) goto fail;
    } else {
        if (um_check_alloc((uint64_t)bytes + (uint64_t)packed, what)) goto fail;
        if (!(vol = umbra_volume_new(h->type, h->dims))) { um_error_prefix(path); goto fail; }
        if (read_volume_data(h, vol, bytes / h->nfiles)) goto fail;
        if (h->channels > 1 || opt->have_component) {
            umbra_volume *all = vol;
            vol = um_io_component_volume(path, all->data, h->type, h->channels, vd, 0, opt);
            umbra_volume_free(all);
            if (!vol) goto fail;
        }
        if (set_frame(h, vol)) goto fail;
    }
    /* Warn only once the data has been read, so that a failure stays one line. */
    if (warning[0] && !opt->quiet) fprintf(stderr, "umbra: warning: %s\n", warning);
    free(h->list);
    free(h->text);
    free(h);
    return vol;
fail:
    umbra_volume_free(vol);
    free(h->list);
    free(h->text);
    free(h);
    return NULL;
}
