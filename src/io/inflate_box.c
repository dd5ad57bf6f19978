/* inflate_box.c -- one box of a volume out of a zlib or gzip stream
 * (um_io_inflate_box, io.h): the stream is inflated through a fixed-size
 * buffer, the box's rows are kept, and inflation stops after the last of
 * them, so a rank of umbra-mpi holds its brick, not the volume. */
#include "base/error.h"
#include "base/sys.h"
#include "io/io.h"
#include "umbra.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

enum { IN_CHUNK = 1 << 18, OUT_CHUNK = 1 << 20 };

/* Where the box's row k starts in the inflated stream. */
static int64_t row_start(const um_io_box *b, const int64_t dims[3], int64_t skip, size_t es, int64_t k)
{
    const int64_t ny = b->hi[1] - b->lo[1] + 1;
    const int64_t z = b->lo[2] + k / ny, y = b->lo[1] + k % ny;
    return skip + ((z * dims[1] + y) * dims[0] + b->lo[0]) * (int64_t)es;
}

/* The next input chunk (at most *left bytes when *left >= 0); *eof once
 * the input is used up. */
static int refill(FILE *f, const char *path, z_stream *zs, unsigned char *in, int64_t *left, int *eof)
{
    const size_t want = *left >= 0 && *left < IN_CHUNK ? (size_t)*left : IN_CHUNK;
    const size_t got = want ? fread(in, 1, want, f) : 0;
    if (got < want && ferror(f)) return umbra_error_set("cannot read '%s'", path);
    if (*left >= 0) *left -= (int64_t)got;
    *eof = got < want || *left == 0;
    zs->next_in = in;
    zs->avail_in = (uInt)got;
    return 0;
}

/* Inflate into vol's rows; 0, or -1 with a message naming path. */
static int stream_rows(FILE *f, const char *path, int64_t len, int64_t skip, int64_t total, const int64_t dims[3],
                       const um_io_box *b, umbra_volume *vol, int members, unsigned char *in, unsigned char *out)
{
    const size_t es = umbra_type_size(vol->type);
    const int64_t row = vol->dims[0] * (int64_t)es, rows = vol->dims[1] * vol->dims[2];
    char *dst = vol->data;
    z_stream zs;
    memset(&zs, 0, sizeof zs);
    if (inflateInit2(&zs, 15 + 32) != Z_OK)     /* 32: detect zlib or gzip */
        return umbra_error_set("'%s': cannot start zlib", path);
    int64_t pos = 0, k = 0, start = row_start(b, dims, skip, es, 0), left = len;
    int eof = 0, rc = Z_OK, err = 0;
    while (k < rows) {
        if (zs.avail_in == 0 && !eof && (err = refill(f, path, &zs, in, &left, &eof))) break;
        zs.next_out = out;
        zs.avail_out = OUT_CHUNK;
        rc = inflate(&zs, Z_NO_FLUSH);
        if (rc != Z_OK && rc != Z_STREAM_END && rc != Z_BUF_ERROR) break;
        const int64_t end = pos + (OUT_CHUNK - zs.avail_out);
        /* The rows (or their parts) that this chunk holds. */
        while (k < rows && start < end) {
            const int64_t a = start > pos ? start : pos, e = start + row < end ? start + row : end;
            if (e > a) memcpy(dst + k * row + (a - start), out + (a - pos), (size_t)(e - a));
            if (start + row > end) break;
            if (++k < rows) start = row_start(b, dims, skip, es, k);
        }
        pos = end;
        if (k >= rows) break;
        if (rc == Z_STREAM_END) {
            /* Another gzip member may follow; otherwise the data ends here. */
            if (zs.avail_in == 0 && !eof && (err = refill(f, path, &zs, in, &left, &eof))) break;
            if (!members || zs.avail_in == 0) break;
            if (inflateReset(&zs) != Z_OK) break;
            rc = Z_OK;
        } else if (rc == Z_BUF_ERROR && zs.avail_in == 0 && eof) {
            break;
        }
    }
    if (!err && k < rows) {
        if (rc == Z_OK || rc == Z_STREAM_END || rc == Z_BUF_ERROR)
            err = umbra_error_set("'%s' is truncated: its compressed data ends after %lld of the %lld bytes the "
                                  "header gives", path, (long long)pos, (long long)total);
        else
            err = umbra_error_set("'%s': the compressed data is corrupt (%s)", path, zs.msg ? zs.msg : "zlib error");
    }
    inflateEnd(&zs);
    return err;
}

umbra_volume *um_io_inflate_box(FILE *f, const char *path, int64_t offset, int64_t len, int64_t skip,
                                const int64_t dims[3], umbra_type type, int big_endian, int members)
{
    um_io_box *b = um_io_box_pending();
    if (!b || b->done) { umbra_error_set("'%s': no box was asked for", path); return NULL; }
    const int64_t bytes = um_io_volume_bytes(path, dims, type);
    if (bytes < 0) return NULL;
    if (skip < 0 || skip > INT64_MAX - bytes) {
        umbra_error_set("'%s': the voxel data's offset %lld is not valid", path, (long long)skip);
        return NULL;
    }
    if (um_io_box_choose(b, path, dims)) return NULL;
    const int64_t bd[3] = {b->hi[0] - b->lo[0] + 1, b->hi[1] - b->lo[1] + 1, b->hi[2] - b->lo[2] + 1};
    umbra_volume *vol = umbra_volume_new(type, bd);
    if (!vol) { um_error_prefix(path); return NULL; }
    unsigned char *in = malloc(IN_CHUNK), *out = malloc(OUT_CHUNK);
    int rc;
    if (!in || !out) rc = umbra_error_set("out of memory reading '%s'", path);
    else if (fseeko(f, (off_t)offset, SEEK_SET) != 0) rc = umbra_error_set("cannot seek in '%s'", path);
    else rc = stream_rows(f, path, len, skip, skip + bytes, dims, b, vol, members, in, out);
    free(in);
    free(out);
    if (rc) { umbra_volume_free(vol); return NULL; }
    if (big_endian != um_host_is_big_endian()) um_swap_bytes(vol->data, umbra_volume_count(vol), umbra_type_size(type));
    b->done = 1;
    return vol;
}
