/* helpers.c -- pieces shared by the readers of header + raw-file formats
 * (.vvd, .dat) and by the readers that rescale or orient their data. */
#include "base/error.h"
#include "base/mem.h"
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
#include <libdeflate.h>
#include <zlib.h>
#include <sys/stat.h>

char *um_io_sibling_path(const char *header, const char *name)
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

umbra_volume *um_io_read_raw_file(const char *header, const char *data_path, int64_t offset,
                                     const int64_t dims[3], umbra_type type, int big_endian,
                                     int quiet)
{
    int64_t bytes = um_io_volume_bytes(header, dims, type);
    if (bytes < 0) return NULL;
    if (offset < 0 || offset > INT64_MAX - bytes) {
        umbra_error_set("'%s': data offset %lld is not valid", header, (long long)offset);
        return NULL;
    }
    int64_t size = um_io_data_file_size(header, data_path);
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
    FILE *f = um_open_regular(data_path);
    if (!f) { um_io_blame(header); return NULL; }
    umbra_volume *vol = um_io_read_volume(f, data_path, offset, dims, type, big_endian);
    fclose(f);
    return vol;
}

umbra_volume *um_io_rescale_float(umbra_volume *vol, double slope, double inter, const char *path)
{
    umbra_volume *out = umbra_volume_new(UMBRA_FLOAT32, vol->dims);
    if (!out) { um_error_prefix(path); umbra_volume_free(vol); return NULL; }
    memcpy(out->spacing, vol->spacing, sizeof out->spacing);
    memcpy(out->origin, vol->origin, sizeof out->origin);
    memcpy(out->directions, vol->directions, sizeof out->directions);
    out->space = vol->space;
    memcpy(out->file_space, vol->file_space, sizeof out->file_space);
    um_fetch_fn fetch = um_fetch_for(vol->type);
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

void um_io_set_space(umbra_volume *vol, const char *code, const char *file_space)
{
    static const char lps[3] = {'L', 'P', 'S'}, opposite[3] = {'R', 'A', 'I'};
    for (int a = 0; a < 3; a++)
        if (code[a] == opposite[a]) {
            vol->origin[a] = 0.0 - vol->origin[a];        /* (0 - x: no -0) */
            for (int c = 0; c < 3; c++) vol->directions[a][c] = 0.0 - vol->directions[a][c];
        } else if (code[a] != lps[a]) {
            return;     /* not an anatomical code: no space */
        }
    vol->space = UMBRA_SPACE_LPS;
    snprintf(vol->file_space, sizeof vol->file_space, "%s", file_space);
}

int um_io_normalize_directions(double dir[3][3])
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

int um_io_map_file(const char *path, const char **map, size_t *size)
{
    /* Read, not mmap'd: a mapped file that shrinks while it is parsed
     * kills the process with SIGBUS at the first page past its new end. */
    int64_t n = um_file_size(path);
    if (n < 0) return -1;
    if (n == 0) return umbra_error_set("'%s' is empty", path);
    if ((uint64_t)n > (uint64_t)PTRDIFF_MAX) return umbra_error_set("'%s' is too large", path);
    char *data;
    size_t len;
    if (um_read_file(path, 0, &data, &len)) return -1;
    if (len == 0) { free(data); return umbra_error_set("'%s' is empty", path); }
    *map = data;
    *size = len;
    return 0;
}

void um_io_unmap(const char *map, size_t size)
{
    (void)size;
    free((void *)map);
}

int um_io_parse_numbers(const char *s, double *out, int n, int commas)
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

int um_io_store_value(umbra_type t, double x, void *dst)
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

int64_t um_io_data_file_size(const char *header, const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0) {
        umbra_error_set("'%s': cannot open its data file '%s': %s", header, path, strerror(errno));
        return -1;
    }
    if (!S_ISREG(st.st_mode)) {
        umbra_error_set("'%s': its data file '%s' is %s, not a regular file", header, path, um_file_kind(st.st_mode));
        return -1;
    }
    return (int64_t)st.st_size;
}

int um_io_blame(const char *header)
{
    char quoted[520];
    snprintf(quoted, sizeof quoted, "'%s'", header);
    um_error_prefix(quoted);
    return -1;
}

int64_t um_io_volume_bytes(const char *path, const int64_t dims[3], umbra_type type)
{
    uint64_t n = 1;
    if ((unsigned)type >= UMBRA_TYPE_COUNT) {
        umbra_error_set("'%s': unsupported voxel type", path);
        return -1;
    }
    for (int a = 0; a < 3; a++) {
        if (dims[a] < 1) {
            umbra_error_set("'%s': dimension %c is %lld; every dimension must be at least 1",
                            path, "xyz"[a], (long long)dims[a]);
            return -1;
        }
        if (!um_mul_u64(n, (uint64_t)dims[a], &n) || n > (uint64_t)INT64_MAX / 8) {
            umbra_error_set("'%s': dimensions %lld x %lld x %lld are absurdly large", path,
                            (long long)dims[0], (long long)dims[1], (long long)dims[2]);
            return -1;
        }
    }
    return (int64_t)(n * umbra_type_size(type));
}

int um_io_read_exact(FILE *f, const char *path, int64_t offset, void *buf, size_t n)
{
    if (fseeko(f, (off_t)offset, SEEK_SET) != 0)
        return umbra_error_set("'%s': cannot seek to byte %lld", path, (long long)offset);
    size_t got = fread(buf, 1, n, f);
    if (got != n) {
        if (ferror(f)) return umbra_error_set("'%s': read error: %s", path, strerror(errno));
        return umbra_error_set("'%s' is truncated: expected %zu bytes of voxel data at byte %lld, found %zu",
                               path, n, (long long)offset, got);
    }
    return 0;
}

/* zlib's inflate, for um_io_inflate: the exact messages of data that
 * is not what the header says. */
static int inflate_zlib(const char *path, const void *in, size_t in_len, void *out, size_t out_len)
{
    z_stream zs;
    memset(&zs, 0, sizeof zs);
    if (inflateInit2(&zs, 15 + 32) != Z_OK)     /* 32: detect zlib or gzip */
        return umbra_error_set("'%s': cannot start zlib", path);
    const unsigned char *src = in;
    unsigned char *dst = out;
    size_t done_in = 0, done_out = 0;
    int rc = Z_OK;
    /* z_stream counts in uInt: feed large buffers in chunks. */
    while (rc == Z_OK) {
        if (zs.avail_in == 0 && done_in < in_len) {
            size_t chunk = in_len - done_in > (1u << 30) ? (1u << 30) : in_len - done_in;
            zs.next_in = (unsigned char *)src + done_in;
            zs.avail_in = (uInt)chunk;
            done_in += chunk;
        }
        if (zs.avail_out == 0) {
            if (done_out >= out_len) {
                /* Output full: the stream must end here. */
                unsigned char extra;
                zs.next_out = &extra;
                zs.avail_out = 1;
                rc = inflate(&zs, Z_NO_FLUSH);
                if (rc == Z_STREAM_END && zs.avail_out == 1) break;
                inflateEnd(&zs);
                return umbra_error_set("'%s': the compressed data holds more than the %zu bytes the header gives",
                                       path, out_len);
            }
            size_t chunk = out_len - done_out > (1u << 30) ? (1u << 30) : out_len - done_out;
            zs.next_out = dst + done_out;
            zs.avail_out = (uInt)chunk;
            done_out += chunk;
        }
        rc = inflate(&zs, Z_NO_FLUSH);
        if (rc == Z_BUF_ERROR && zs.avail_in == 0 && done_in >= in_len) break;
        if (rc == Z_BUF_ERROR && zs.avail_out == 0) rc = Z_OK;
    }
    size_t produced = done_out - zs.avail_out;
    inflateEnd(&zs);
    if (rc == Z_STREAM_END && produced == out_len) return 0;
    if (rc == Z_STREAM_END || rc == Z_BUF_ERROR || rc == Z_OK)
        return umbra_error_set("'%s': the compressed data ends after %zu of the %zu bytes the header gives",
                               path, produced, out_len);
    return umbra_error_set("'%s': the compressed data is corrupt (%s)", path, zs.msg ? zs.msg : "zlib error");
}

/* libdeflate inflates a whole buffer of known size several times faster
 * than zlib's stream (docs/perf-log.md, "Compressed inputs"); data it does not
 * take whole goes to zlib, which says what is wrong with it. */
int um_io_inflate(const char *path, const void *in, size_t in_len, void *out, size_t out_len)
{
    const unsigned char *b = in;
    struct libdeflate_decompressor *d = libdeflate_alloc_decompressor();
    if (d) {
        size_t used_in = 0, got = 0;
        const int gzip = in_len >= 2 && b[0] == 0x1f && b[1] == 0x8b;
        enum libdeflate_result r = gzip ? libdeflate_gzip_decompress_ex(d, in, in_len, out, out_len, &used_in, &got)
                                        : libdeflate_zlib_decompress_ex(d, in, in_len, out, out_len, &used_in, &got);
        libdeflate_free_decompressor(d);
        if (r == LIBDEFLATE_SUCCESS && got == out_len) return 0;
    }
    return inflate_zlib(path, in, in_len, out, out_len);
}
