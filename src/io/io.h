/* io.h -- the volume readers (one file per format) and what they share. */
#ifndef UMBRA_IO_H
#define UMBRA_IO_H

#include "../internal.h"

/* Each reader returns a volume with dims, type, spacing, origin and data
 * set (no statistics), or NULL with a message that names the file. */
umbra_volume *umbra_read_raw(const char *path, const umbra_load_options *opt);
umbra_volume *umbra_read_nrrd(const char *path, const umbra_load_options *opt);
umbra_volume *umbra_read_mhd(const char *path, const umbra_load_options *opt);

/* Size of a file in bytes, or -1 (with a message) if it cannot be read. */
int64_t umbra_file_size(const char *path);

/* Check dims (each >= 1, product * type size without overflow) and return
 * the byte count; -1 with a message naming 'path' otherwise. */
int64_t umbra_io_volume_bytes(const char *path, const int64_t dims[3], umbra_type type);

/* Read exactly n bytes at offset from an open file into buf; message names
 * path (truncated file, read error). */
int umbra_io_read_exact(FILE *f, const char *path, int64_t offset, void *buf, size_t n);

/* Inflate a zlib or gzip stream (detected) of in_len bytes into out, which
 * must receive exactly out_len bytes. Extra input after the stream's end is
 * ignored; a short or corrupt stream is an error naming path. */
int umbra_io_inflate(const char *path, const void *in, size_t in_len, void *out, size_t out_len);

#endif
