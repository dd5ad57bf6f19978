/* vtk.c -- VTK legacy files (.vtk), DATASET STRUCTURED_POINTS, ASCII or
 * BINARY (big-endian, as the format defines).
 *
 * The whole file is scanned once, recording every attribute array of the
 * POINT_DATA and CELL_DATA sections (SCALARS, and the single-component
 * arrays of FIELD blocks); arrays of other kinds (VECTORS, NORMALS,
 * TENSORS, COLOR_SCALARS, LOOKUP_TABLE, TEXTURE_COORDINATES, ...) are
 * skipped by their size. Then the array is chosen: opt->array by name,
 * else the first point SCALARS, else the first cell SCALARS (a grid of cell
 * centres), else the first one-component point FIELD array. */
#include "base/error.h"
#include "base/mem.h"
#include "base/sys.h"
#include "io/io.h"
#include "umbra.h"

#include <stdio.h>
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#define VTK_MAX_ARRAYS 4096

typedef struct {
    char name[256];
    char type_name[32];
    int type_ok;                /* a type umbra holds */
    umbra_type type;
    int64_t ncomp, ntuples;
    int cell;
    int scalars;                /* SCALARS */
    int field;                  /* a one-component FIELD array */
    const char *kind;           /* else VECTORS, NORMALS, ...: named in messages only */
    size_t offset;              /* first byte (binary) or character (ascii) */
} vtk_array;

typedef struct {
    const char *path;
    const char *map;
    size_t size, pos;
    int binary;
    int failed;
    vtk_array arrays[VTK_MAX_ARRAYS];
    int narrays;
} vtk;

static int fail(vtk *v, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static int fail(vtk *v, const char *fmt, ...)
{
    if (v->failed) return -1;
    char msg[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    v->failed = 1;
    return umbra_error_set("'%s': %s", v->path, msg);
}

static int is_ws(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

/* Next white-space separated word into buf; 0, -1 at the end of the file,
 * 1 if it does not fit in buf (a word is never silently cut: "2" and
 * 70 more digits must not read as the 63 that fit). */
static int word(vtk *v, char *buf, size_t cap)
{
    while (v->pos < v->size && is_ws(v->map[v->pos])) v->pos++;
    if (v->pos >= v->size) return -1;
    size_t n = 0, start = v->pos;
    while (v->pos < v->size && !is_ws(v->map[v->pos])) {
        if (n + 1 < cap) buf[n++] = v->map[v->pos];
        v->pos++;
    }
    buf[n] = '\0';
    return v->pos - start >= cap ? 1 : 0;
}

static int need_word(vtk *v, char *buf, size_t cap, const char *what)
{
    int rc = word(v, buf, cap);
    if (rc < 0) return fail(v, "the header ends where %s should be", what);
    if (rc > 0) return fail(v, "%s (\"%.40s...\") is longer than %zu characters", what, buf, cap - 1);
    return 0;
}

static int need_int(vtk *v, int64_t lo, int64_t hi, int64_t *out, const char *what)
{
    char w[64], *end;
    if (need_word(v, w, sizeof w, what)) return -1;
    errno = 0;
    long long x = strtoll(w, &end, 10);
    if (end == w || *end || errno || x < lo || x > hi)
        return fail(v, "%s is \"%s\", not an integer from %lld to %lld", what, w, (long long)lo, (long long)hi);
    *out = x;
    return 0;
}

static int need_double(vtk *v, double *out, const char *what)
{
    char w[64], *end;
    if (need_word(v, w, sizeof w, what)) return -1;
    errno = 0;
    double x = strtod(w, &end);
    if (end == w || *end || errno == ERANGE || !isfinite(x)) return fail(v, "%s is \"%s\", not a number", what, w);
    *out = x;
    return 0;
}

/* Rest of the current line (binary data starts after its newline). */
static void skip_line(vtk *v)
{
    while (v->pos < v->size && v->map[v->pos] != '\n') v->pos++;
    if (v->pos < v->size) v->pos++;
}

/* A METADATA block (after its keyword): it ends at an empty line. */
static void skip_metadata(vtk *v)
{
    skip_line(v);
    while (v->pos < v->size) {
        size_t s = v->pos;
        skip_line(v);
        int blank = 1;
        for (size_t k = s; k < v->pos; k++)
            if (!is_ws(v->map[k])) blank = 0;
        if (blank) break;
    }
}

/* Bytes of one value of a legacy type name; 0 if unknown. Sets *t when
 * umbra can hold it. 'bit' is 1 here and handled by the caller. */
static size_t type_size(const char *name, umbra_type *t, int *ok)
{
    static const struct { const char *n; size_t size; int ok; umbra_type t; } map[] = {
        {"unsigned_char", 1, 1, UMBRA_UINT8}, {"char", 1, 1, UMBRA_INT8},
        {"signed_char", 1, 1, UMBRA_INT8},
        {"unsigned_short", 2, 1, UMBRA_UINT16}, {"short", 2, 1, UMBRA_INT16},
        {"unsigned_int", 4, 1, UMBRA_UINT32}, {"int", 4, 1, UMBRA_INT32},
        {"float", 4, 1, UMBRA_FLOAT32}, {"double", 8, 1, UMBRA_FLOAT64},
        {"vtktypeuint8", 1, 1, UMBRA_UINT8}, {"vtktypeint8", 1, 1, UMBRA_INT8},
        {"vtktypeuint16", 2, 1, UMBRA_UINT16}, {"vtktypeint16", 2, 1, UMBRA_INT16},
        {"vtktypeuint32", 4, 1, UMBRA_UINT32}, {"vtktypeint32", 4, 1, UMBRA_INT32},
        {"vtktypefloat32", 4, 1, UMBRA_FLOAT32}, {"vtktypefloat64", 8, 1, UMBRA_FLOAT64},
        {"vtkidtype", 4, 0, UMBRA_INT32}, {"unsigned_long", 8, 0, UMBRA_UINT8},
        {"long", 8, 0, UMBRA_UINT8}, {"vtktypeuint64", 8, 0, UMBRA_UINT8},
        {"vtktypeint64", 8, 0, UMBRA_UINT8}, {"unsigned_long_long", 8, 0, UMBRA_UINT8},
        {"long_long", 8, 0, UMBRA_UINT8}, {"bit", 1, 0, UMBRA_UINT8},
    };
    for (size_t i = 0; i < sizeof map / sizeof map[0]; i++)
        if (!strcasecmp(name, map[i].n)) {
            *t = map[i].t;
            *ok = map[i].ok;
            return map[i].size;
        }
    return 0;
}

/* Skip (and check) the data of n values of a type: binary bytes after the
 * current line, or n ASCII words. Returns the data's offset via *at. */
static int skip_data(vtk *v, const char *type, uint64_t n, const char *what, size_t *at)
{
    umbra_type t;
    int ok;
    size_t size = type_size(type, &t, &ok);
    if (!size) return fail(v, "%s has type '%s', which umbra cannot read or skip", what, type);
    if (v->binary) {
        skip_line(v);
        uint64_t bytes;
        if (!strcasecmp(type, "bit")) bytes = n / 8 + (n % 8 != 0);
        else if (!um_mul_u64(n, size, &bytes)) return fail(v, "%s is absurdly large", what);
        *at = v->pos;
        if (bytes > v->size - v->pos)
            return fail(v, "is truncated: %s needs %llu bytes but the file ends %zu bytes after its start",
                        what, (unsigned long long)bytes, v->size - v->pos);
        v->pos += (size_t)bytes;
        return 0;
    }
    while (v->pos < v->size && is_ws(v->map[v->pos])) v->pos++;
    *at = v->pos;
    for (uint64_t i = 0; i < n; i++) {
        while (v->pos < v->size && is_ws(v->map[v->pos])) v->pos++;
        if (v->pos >= v->size)
            return fail(v, "is truncated: %s has %llu of its %llu values", what, (unsigned long long)i,
                        (unsigned long long)n);
        while (v->pos < v->size && !is_ws(v->map[v->pos])) v->pos++;
    }
    return 0;
}

/* VTK writes names with %XX escapes (e.g. %20 for a space). */
static void unescape(char *s)
{
    char *d = s;
    for (; *s; s++) {
        if (s[0] == '%' && isxdigit((unsigned char)s[1]) && isxdigit((unsigned char)s[2])) {
            char hex[3] = {s[1], s[2], 0};
            *d++ = (char)strtol(hex, NULL, 16);
            s += 2;
        } else *d++ = *s;
    }
    *d = '\0';
}

static vtk_array *add_array(vtk *v, const char *name, const char *type, int64_t ncomp, int64_t ntuples,
                            int cell, int scalars)
{
    if (v->narrays >= VTK_MAX_ARRAYS) { fail(v, "has more than %d arrays", VTK_MAX_ARRAYS); return NULL; }
    vtk_array *a = &v->arrays[v->narrays++];
    memset(a, 0, sizeof *a);
    snprintf(a->name, sizeof a->name, "%s", name);
    unescape(a->name);
    snprintf(a->type_name, sizeof a->type_name, "%s", type);
    int ok = 0;
    a->type_ok = type_size(type, &a->type, &ok) && ok;
    a->ncomp = ncomp;
    a->ntuples = ntuples;
    a->cell = cell;
    a->scalars = scalars;
    return a;
}

/* FIELD name n: n arrays "name ncomp ntuples type" with their data. */
static int read_field(vtk *v, int section, int64_t count)
{
    char w[256], type[64];
    int64_t narr;
    if (need_word(v, w, sizeof w, "the FIELD name")) return -1;
    if (need_int(v, 0, 1000000, &narr, "the FIELD's number of arrays")) return -1;
    for (int64_t i = 0; i < narr; i++) {
        char name[256];
        int64_t nc, nt;
        if (need_word(v, name, sizeof name, "a FIELD array name")) return -1;
        if (!strcasecmp(name, "NULL_ARRAY")) continue;
        if (need_int(v, 1, 1 << 20, &nc, "a FIELD array's number of components")) return -1;
        if (need_int(v, 0, (int64_t)1 << 50, &nt, "a FIELD array's number of tuples")) return -1;
        if (need_word(v, type, sizeof type, "a FIELD array's type")) return -1;
        char what[300];
        snprintf(what, sizeof what, "FIELD array '%s'", name);
        size_t at;
        uint64_t values;
        if (!um_mul_u64((uint64_t)nc, (uint64_t)nt, &values)) return fail(v, "%s is absurdly large", what);
        if (skip_data(v, type, values, what, &at)) return -1;
        if (section >= 0 && nc == 1 && nt == count) {
            vtk_array *a = add_array(v, name, type, nc, nt, section, 0);
            if (!a) return -1;
            a->offset = at;
            a->field = 1;
        }
        /* An array may be followed by its METADATA block. */
        size_t save = v->pos;
        if (!word(v, w, sizeof w) && !strcasecmp(w, "METADATA")) skip_metadata(v);
        else v->pos = save;
    }
    return 0;
}

static int scan(vtk *v, int64_t dims[3], double spacing[3], double origin[3])
{
    char w[256];
    /* Line 1: "# vtk DataFile Version x.y"; line 2: a title; line 3: ASCII or BINARY. */
    if (v->size < 14 || memcmp(v->map, "# vtk DataFile", 14))
        return fail(v, "is not a VTK legacy file (it does not start with \"# vtk DataFile\")");
    skip_line(v);
    skip_line(v);
    if (need_word(v, w, sizeof w, "ASCII or BINARY")) return -1;
    if (!strcasecmp(w, "ASCII")) v->binary = 0;
    else if (!strcasecmp(w, "BINARY")) v->binary = 1;
    else return fail(v, "the third line says '%s', not ASCII or BINARY", w);
    if (need_word(v, w, sizeof w, "DATASET")) return -1;
    if (strcasecmp(w, "DATASET")) return fail(v, "expected DATASET, found '%s'", w);
    if (need_word(v, w, sizeof w, "the dataset type")) return -1;
    if (strcasecmp(w, "STRUCTURED_POINTS"))
        return fail(v, "is a %s dataset; umbra reads STRUCTURED_POINTS (image data)", w);

    int have_dims = 0;
    int section = -1;                   /* -1 geometry, 0 point data, 1 cell data */
    int64_t count = 0, npoints = 0, ncells = 0;
    int more;
    while ((more = word(v, w, sizeof w)) >= 0) {
        if (more) return fail(v, "the header word \"%.40s...\" is longer than %zu characters", w, sizeof w - 1);
        if (!strcasecmp(w, "DIMENSIONS")) {
            for (int a = 0; a < 3; a++)
                if (need_int(v, 1, (int64_t)1 << 31, &dims[a], "a DIMENSIONS value")) return -1;
            have_dims = 1;
            /* Each value fits, their product need not (2^21 x 2^21 x 2^22
             * is 2^64): bounded as every volume's voxel count is. */
            uint64_t n = 1;
            for (int a = 0; a < 3; a++)
                if (!um_mul_u64(n, (uint64_t)dims[a], &n) || n > (uint64_t)INT64_MAX / 8)
                    return fail(v, "DIMENSIONS %lld %lld %lld are absurdly large", (long long)dims[0],
                                (long long)dims[1], (long long)dims[2]);
            npoints = (int64_t)n;
            ncells = 1;
            for (int a = 0; a < 3; a++) ncells *= dims[a] > 1 ? dims[a] - 1 : 1;
        } else if (!strcasecmp(w, "SPACING") || !strcasecmp(w, "ASPECT_RATIO")) {
            for (int a = 0; a < 3; a++)
                if (need_double(v, &spacing[a], "a SPACING value")) return -1;
        } else if (!strcasecmp(w, "ORIGIN")) {
            for (int a = 0; a < 3; a++)
                if (need_double(v, &origin[a], "an ORIGIN value")) return -1;
        } else if (!strcasecmp(w, "POINT_DATA") || !strcasecmp(w, "CELL_DATA")) {
            int cell = !strcasecmp(w, "CELL_DATA");
            if (!have_dims) return fail(v, "%s comes before DIMENSIONS", w);
            if (need_int(v, 0, (int64_t)1 << 62, &count, cell ? "CELL_DATA's count" : "POINT_DATA's count")) return -1;
            int64_t want = cell ? ncells : npoints;
            if (count != want)
                return fail(v, "%s %lld does not match DIMENSIONS %lld %lld %lld (%lld %s)", w, (long long)count,
                            (long long)dims[0], (long long)dims[1], (long long)dims[2], (long long)want,
                            cell ? "cells" : "points");
            section = cell;
        } else if (!strcasecmp(w, "FIELD")) {
            if (read_field(v, section, count)) return -1;
        } else if (!strcasecmp(w, "METADATA")) {
            skip_metadata(v);
        } else if (section < 0) {
            return fail(v, "unexpected '%s' in the STRUCTURED_POINTS header", w);
        } else {
            char name[256], type[64], what[600];
            uint64_t n = 0;
            size_t at;
            if (!strcasecmp(w, "SCALARS")) {
                int64_t nc = 1;
                if (need_word(v, name, sizeof name, "the SCALARS name")) return -1;
                if (need_word(v, type, sizeof type, "the SCALARS type")) return -1;
                /* An optional component count, then (as VTK requires) a
                 * LOOKUP_TABLE line before the data. */
                char t2[64];
                if (need_word(v, t2, sizeof t2, "LOOKUP_TABLE")) return -1;
                char *end;
                errno = 0;
                long long c = strtoll(t2, &end, 10);
                if (end != t2 && !*end) {
                    if (errno) c = 0;
                    if (c < 1 || c > 4) return fail(v, "SCALARS '%s' has %lld components (1 to 4)", name, c);
                    nc = c;
                    if (need_word(v, t2, sizeof t2, "LOOKUP_TABLE")) return -1;
                }
                if (strcasecmp(t2, "LOOKUP_TABLE"))
                    return fail(v, "SCALARS '%s' is not followed by a LOOKUP_TABLE line (found '%s')", name, t2);
                if (need_word(v, t2, sizeof t2, "the lookup table's name")) return -1;
                snprintf(what, sizeof what, "SCALARS '%s'", name);
                if (skip_data(v, type, (uint64_t)count * (uint64_t)nc, what, &at)) return -1;
                vtk_array *a = add_array(v, name, type, nc, count, section, 1);
                if (!a) return -1;
                a->offset = at;
                continue;
            }
            if (!strcasecmp(w, "VECTORS") || !strcasecmp(w, "NORMALS") || !strcasecmp(w, "TENSORS") ||
                !strcasecmp(w, "TENSORS6") || !strcasecmp(w, "GLOBAL_IDS") || !strcasecmp(w, "PEDIGREE_IDS")) {
                int per = !strcasecmp(w, "TENSORS") ? 9 : !strcasecmp(w, "TENSORS6") ? 6
                        : (!strcasecmp(w, "GLOBAL_IDS") || !strcasecmp(w, "PEDIGREE_IDS")) ? 1 : 3;
                if (need_word(v, name, sizeof name, "the array name")) return -1;
                if (need_word(v, type, sizeof type, "the array type")) return -1;
                n = (uint64_t)count * (uint64_t)per;
            } else if (!strcasecmp(w, "TEXTURE_COORDINATES")) {
                int64_t dim;
                if (need_word(v, name, sizeof name, "the array name")) return -1;
                if (need_int(v, 1, 3, &dim, "the texture coordinates' dimension")) return -1;
                if (need_word(v, type, sizeof type, "the array type")) return -1;
                n = (uint64_t)count * (uint64_t)dim;
            } else if (!strcasecmp(w, "COLOR_SCALARS")) {
                int64_t nv;
                if (need_word(v, name, sizeof name, "the array name")) return -1;
                if (need_int(v, 1, 4, &nv, "the colour scalars' number of values")) return -1;
                /* Binary: unsigned char; ASCII: floats in [0,1]. */
                snprintf(type, sizeof type, "%s", v->binary ? "unsigned_char" : "float");
                n = (uint64_t)count * (uint64_t)nv;
            } else if (!strcasecmp(w, "LOOKUP_TABLE")) {
                int64_t size;
                if (need_word(v, name, sizeof name, "the lookup table's name")) return -1;
                if (need_int(v, 0, (int64_t)1 << 40, &size, "the lookup table's size")) return -1;
                snprintf(type, sizeof type, "%s", v->binary ? "unsigned_char" : "float");
                n = 4 * (uint64_t)size;
            } else {
                return fail(v, "unknown keyword '%s' in the %s section", w, section ? "CELL_DATA" : "POINT_DATA");
            }
            snprintf(what, sizeof what, "%s '%s'", w, name);
            if (skip_data(v, type, n, what, &at)) return -1;
            /* Remembered by name, for a clear message if it is asked for. */
            if (strcasecmp(w, "LOOKUP_TABLE")) {
                vtk_array *a = add_array(v, name, type, (int64_t)(n / (uint64_t)(count ? count : 1)), count, section, 0);
                if (!a) return -1;
                a->offset = at;
                a->kind = !strcasecmp(w, "VECTORS") ? "VECTORS" : !strcasecmp(w, "NORMALS") ? "NORMALS"
                        : !strcasecmp(w, "COLOR_SCALARS") ? "COLOR_SCALARS" : !strcasecmp(w, "TEXTURE_COORDINATES") ? "TEXTURE_COORDINATES"
                        : !strcasecmp(w, "GLOBAL_IDS") ? "GLOBAL_IDS" : !strcasecmp(w, "PEDIGREE_IDS") ? "PEDIGREE_IDS" : "TENSORS";
            }
        }
    }
    if (!have_dims) return fail(v, "has no DIMENSIONS");
    return 0;
}

static const vtk_array *choose(vtk *v, const umbra_load_options *opt)
{
    if (opt->array) {
        for (int cell = 0; cell < 2; cell++)
            for (int i = 0; i < v->narrays; i++)
                if (v->arrays[i].cell == cell && !strcmp(v->arrays[i].name, opt->array)) return &v->arrays[i];
        char names[512];
        size_t n = 0;
        names[0] = '\0';
        for (int i = 0; i < v->narrays; i++) {
            int k = snprintf(names + n, sizeof names - n, "%s'%s'", n ? ", " : "", v->arrays[i].name);
            if (k < 0 || (size_t)k >= sizeof names - n) break;
            n += (size_t)k;
        }
        fail(v, "has no scalar array named '%s' (its arrays: %s)", opt->array, n ? names : "none");
        return NULL;
    }
    if (opt->have_component)
        for (int i = 0; i < v->narrays; i++)
            if (v->arrays[i].cell == 0 && v->arrays[i].ncomp > 1) return &v->arrays[i];
    for (int cell = 0; cell < 2; cell++)
        for (int i = 0; i < v->narrays; i++)
            if (v->arrays[i].cell == cell && v->arrays[i].scalars) return &v->arrays[i];
    for (int i = 0; i < v->narrays; i++)
        if (v->arrays[i].cell == 0 && v->arrays[i].field) return &v->arrays[i];
    for (int i = 0; i < v->narrays; i++)
        if (v->arrays[i].ncomp > 1) {
            fail(v, "has no SCALARS data; its %s '%s' has %lld components: read one with "
                 "--component N or their magnitude with --component magnitude",
                 v->arrays[i].kind ? v->arrays[i].kind : "array", v->arrays[i].name, (long long)v->arrays[i].ncomp);
            return NULL;
        }
    fail(v, "has no SCALARS data");
    return NULL;
}

umbra_volume *um_read_vtk(const char *path, const umbra_load_options *opt)
{
    vtk *v = calloc(1, sizeof *v);
    if (!v) { umbra_error_set("out of memory"); return NULL; }
    v->path = path;
    umbra_volume *vol = NULL;
    int64_t dims[3] = {0, 0, 0};
    double spacing[3] = {1, 1, 1}, origin[3] = {0, 0, 0};
    if (um_io_map_file(path, &v->map, &v->size)) { free(v); return NULL; }
    if (scan(v, dims, spacing, origin)) goto done;
    const vtk_array *a = choose(v, opt);
    if (!a) goto done;
    if (a->kind && !opt->have_component) {
        fail(v, "'%s' is %s data with %lld component%s; umbra reads scalars (SCALARS, or one-component FIELD "
             "arrays), or this array with --component N or --component magnitude",
             a->name, a->kind, (long long)a->ncomp, a->ncomp == 1 ? "" : "s");
        goto done;
    }
    if (!a->type_ok) {
        fail(v, "array '%s' has type %s, which umbra does not hold", a->name, a->type_name);
        goto done;
    }
    char what[300];
    snprintf(what, sizeof what, "array '%s'", a->name);
    if (um_io_component_check(path, what, a->ncomp, opt)) goto done;
    int64_t vd[3], td[3];
    for (int k = 0; k < 3; k++) vd[k] = td[k] = a->cell && dims[k] > 1 ? dims[k] - 1 : dims[k];
    td[0] *= a->ncomp;                       /* the tuples' values, interleaved */
    if (um_io_volume_bytes(path, td, a->type) < 0) goto done;
    const int reduce = a->ncomp > 1 || opt->have_component;
    vol = umbra_volume_new(a->type, td);
    if (!vol) { um_error_prefix(path); goto done; }
    int64_t n = umbra_volume_count(vol);
    size_t vs = umbra_type_size(a->type);
    if (v->binary) {
        memcpy(vol->data, v->map + a->offset, (size_t)n * vs);
        if (!um_host_is_big_endian()) um_swap_bytes(vol->data, n, vs);
    } else {
        size_t p = a->offset;
        for (int64_t i = 0; i < n; i++) {
            char tok[64];
            size_t k = 0;
            while (p < v->size && is_ws(v->map[p])) p++;
            size_t start = p;
            while (p < v->size && !is_ws(v->map[p])) {
                if (k + 1 < sizeof tok) tok[k++] = v->map[p];
                p++;
            }
            tok[k] = '\0';
            char *end;
            double x = strtod(tok, &end);
            /* A token cut to fit in tok is not the number it spells. */
            if (p - start >= sizeof tok || end == tok || *end || um_io_store_value(a->type, x, (unsigned char *)vol->data + (size_t)i * vs)) {
                fail(v, "SCALARS '%s': value %lld (\"%.40s\") is not a valid %s", a->name, (long long)i, tok, a->type_name);
                umbra_volume_free(vol);
                vol = NULL;
                goto done;
            }
        }
    }
    if (reduce) {
        umbra_volume *all = vol;
        vol = um_io_component_volume(path, all->data, a->type, a->ncomp, vd, 0, opt);
        umbra_volume_free(all);
        if (!vol) goto done;
    }
    for (int k = 0; k < 3; k++) {
        vol->spacing[k] = fabs(spacing[k]);
        if (spacing[k] < 0) vol->directions[k][k] = -1;
        vol->origin[k] = origin[k] + (a->cell && dims[k] > 1 ? 0.5 * spacing[k] : 0);
    }
done:
    um_io_unmap(v->map, v->size);
    free(v);
    return vol;
}
