/* helpers.c -- pieces shared by the readers of header + raw-file formats
 * (.vvd, .dat) and by the readers that rescale or orient their data. */
#include "base/error.h"
#include "base/sys.h"
#include "data/volume.h"
#include "base/files.h"
#include "io/io.h"
#include "umbra.h"

#include <stdio.h>
#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

char *umbra_io_sibling_path(const char *header, const char *name)
{
    if (!name[0]) { umbra_error_set("'%s' names an empty data file", header); return NULL; }
    const char *slash = strrchr(header, '/');
    size_t dir = (name[0] == '/' || !slash) ? 0 : (size_t)(slash - header) + 1;
    size_t n = strlen(name);
    char *out = malloc(dir + n + 1);
    if (!out) { umbra_error_set("out of memory"); return NULL; }
    memcpy(out, header, dir);
    memcpy(out + dir, name, n + 1);
    return out;
}

umbra_volume *umbra_io_read_raw_file(const char *header, const char *data_path, int64_t offset,
                                     const int64_t dims[3], umbra_type type, int big_endian,
                                     int quiet)
{
    int64_t bytes = umbra_io_volume_bytes(header, dims, type);
    if (bytes < 0) return NULL;
    if (offset < 0 || offset > INT64_MAX - bytes) {
        umbra_error_set("'%s': data offset %lld is not valid", header, (long long)offset);
        return NULL;
    }
    int64_t size = umbra_io_data_file_size(header, data_path);
    if (size < 0) return NULL;
    if (size < offset + bytes) {
        umbra_error_set("'%s': data file '%s' is truncated: %lld x %lld x %lld %s needs %lld bytes%s but the file has %lld",
                        header, data_path, (long long)dims[0], (long long)dims[1], (long long)dims[2],
                        umbra_type_name(type), (long long)bytes, offset ? " after the offset" : "",
                        (long long)size);
        return NULL;
    }
    if (size > offset + bytes && !quiet)
        fprintf(stderr, "umbra: warning: '%s': data file '%s' has %lld bytes after the %lld the volume needs; they are ignored\n",
                header, data_path, (long long)(size - offset - bytes), (long long)bytes);
    FILE *f = umbra_open_regular(data_path);
    if (!f) { umbra_io_blame(header); return NULL; }
    umbra_volume *vol = umbra_volume_new(type, dims);
    if (!vol) { fclose(f); umbra_error_prefix(header); return NULL; }
    int rc = umbra_io_read_exact(f, data_path, offset, vol->data, (size_t)bytes);
    fclose(f);
    if (rc) { umbra_volume_free(vol); return NULL; }
    if (big_endian != umbra_host_is_big_endian())
        umbra_swap_bytes(vol->data, umbra_volume_count(vol), umbra_type_size(type));
    return vol;
}

umbra_volume *umbra_io_rescale_float(umbra_volume *vol, double slope, double inter, const char *path)
{
    umbra_volume *out = umbra_volume_new(UMBRA_FLOAT32, vol->dims);
    if (!out) { umbra_error_prefix(path); umbra_volume_free(vol); return NULL; }
    memcpy(out->spacing, vol->spacing, sizeof out->spacing);
    memcpy(out->origin, vol->origin, sizeof out->origin);
    memcpy(out->directions, vol->directions, sizeof out->directions);
    umbra_fetch_fn fetch = umbra_fetch_for(vol->type);
    int64_t n = umbra_volume_count(vol);
    float *dst = out->data;
    if (vol->type == UMBRA_FLOAT64 || vol->type == UMBRA_INT32 || vol->type == UMBRA_UINT32) {
        /* The float fetch would round before scaling: use doubles. */
        for (int64_t i = 0; i < n; i++) {
            double v;
            if (vol->type == UMBRA_FLOAT64) v = ((const double *)vol->data)[i];
            else if (vol->type == UMBRA_INT32) v = ((const int32_t *)vol->data)[i];
            else v = ((const uint32_t *)vol->data)[i];
            dst[i] = (float)(v * slope + inter);
        }
    } else {
        for (int64_t i = 0; i < n; i++) dst[i] = (float)((double)fetch(vol->data, i) * slope + inter);
    }
    umbra_volume_free(vol);
    return out;
}

int umbra_io_normalize_directions(double dir[3][3])
{
    for (int a = 0; a < 3; a++) {
        double n = sqrt(dir[0][a] * dir[0][a] + dir[1][a] * dir[1][a] + dir[2][a] * dir[2][a]);
        if (!(n > 1e-12) || !isfinite(n)) {
            for (int r = 0; r < 3; r++)
                for (int c = 0; c < 3; c++) dir[r][c] = r == c;
            return -1;
        }
        for (int r = 0; r < 3; r++) dir[r][a] /= n;
    }
    return 0;
}

int umbra_io_map_file(const char *path, const char **map, size_t *size)
{
    /* Read, not mmap'd: a mapped file that shrinks while it is parsed
     * kills the process with SIGBUS at the first page past its new end. */
    int64_t n = umbra_file_size(path);
    if (n < 0) return -1;
    if (n == 0) return umbra_error_set("'%s' is empty", path);
    if ((uint64_t)n > (uint64_t)PTRDIFF_MAX) return umbra_error_set("'%s' is too large", path);
    char *data;
    size_t len;
    if (umbra_read_file(path, 0, &data, &len)) return -1;
    if (len == 0) { free(data); return umbra_error_set("'%s' is empty", path); }
    *map = data;
    *size = len;
    return 0;
}

void umbra_io_unmap(const char *map, size_t size)
{
    (void)size;
    free((void *)map);
}

int umbra_io_parse_numbers(const char *s, double *out, int n, int commas)
{
    for (int i = 0; i < n; i++) {
        char *end;
        errno = 0;
        out[i] = strtod(s, &end);       /* skips the white space before it */
        if (end == s || errno == ERANGE || !isfinite(out[i])) return -1;
        s = end;
        while (commas && (*s == ' ' || *s == '\t' || *s == ',')) s++;
    }
    while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r' || *s == '\v' || *s == '\f') s++;
    return *s ? -1 : 0;
}

int umbra_io_store_value(umbra_type t, double x, void *dst)
{
    static const double lo[] = {0, -128, 0, -32768, 0, -2147483648.0};
    static const double hi[] = {255, 127, 65535, 32767, 4294967295.0, 2147483647.0};
    if (t == UMBRA_FLOAT32) { float f = (float)x; memcpy(dst, &f, 4); return 0; }
    if (t == UMBRA_FLOAT64) { memcpy(dst, &x, 8); return 0; }
    if ((unsigned)t > UMBRA_INT32 || !(x == floor(x)) || x < lo[t] || x > hi[t]) return -1;
    switch (t) {
    case UMBRA_UINT8: { uint8_t v = (uint8_t)x; memcpy(dst, &v, 1); break; }
    case UMBRA_INT8: { int8_t v = (int8_t)x; memcpy(dst, &v, 1); break; }
    case UMBRA_UINT16: { uint16_t v = (uint16_t)x; memcpy(dst, &v, 2); break; }
    case UMBRA_INT16: { int16_t v = (int16_t)x; memcpy(dst, &v, 2); break; }
    case UMBRA_UINT32: { uint32_t v = (uint32_t)x; memcpy(dst, &v, 4); break; }
    case UMBRA_INT32: { int32_t v = (int32_t)x; memcpy(dst, &v, 4); break; }
    default: return -1;
    }
    return 0;
}

int64_t umbra_io_data_file_size(const char *header, const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0) {
        umbra_error_set("'%s': cannot open its data file '%s': %s", header, path, strerror(errno));
        return -1;
    }
    if (!S_ISREG(st.st_mode)) {
        umbra_error_set("'%s': its data file '%s' is %s, not a regular file", header, path, umbra_file_kind(st.st_mode));
        return -1;
    }
    return (int64_t)st.st_size;
}

int umbra_io_blame(const char *header)
{
    char why[1024];
    snprintf(why, sizeof why, "%s", umbra_error());
    return umbra_error_set("'%s': %s", header, why);
}
