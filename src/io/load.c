/* load.c -- choose a reader by options and file name; shared reader
 * helpers (file sizes, exact reads, inflate). */
#include "base/mem.h"
#include "base/files.h"
#include "data/volume.h"
#include "io/io.h"
#include "umbra.h"

#include <stdio.h>
#include <dirent.h>
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <libdeflate.h>
#include <zlib.h>

void umbra_load_options_default(umbra_load_options *opt)
{
    memset(opt, 0, sizeof *opt);
    opt->raw_type = UMBRA_UINT8;
}

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && !strcasecmp(s + n - m, suffix);
}

int64_t umbra_io_volume_bytes(const char *path, const int64_t dims[3], umbra_type type)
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
        if (!umbra_mul_u64(n, (uint64_t)dims[a], &n) || n > (uint64_t)INT64_MAX / 8) {
            umbra_error_set("'%s': dimensions %lld x %lld x %lld are absurdly large", path,
                            (long long)dims[0], (long long)dims[1], (long long)dims[2]);
            return -1;
        }
    }
    return (int64_t)(n * umbra_type_size(type));
}

int umbra_io_read_exact(FILE *f, const char *path, int64_t offset, void *buf, size_t n)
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

/* zlib's inflate, for umbra_io_inflate: the exact messages of data that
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

/* libdeflate inflates a whole buffer of known size 2-3x faster than
 * zlib's stream (the bonsai's 16 MiB: see docs/NOTES.md); data it does not
 * take whole goes to zlib, which says what is wrong with it. */
int umbra_io_inflate(const char *path, const void *in, size_t in_len, void *out, size_t out_len)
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

/* The first bytes of a file say what some formats are (files named
 * without a known extension, e.g. DICOM slices named by number). */
static int sniff(const char *path, unsigned char *buf, size_t cap)
{
    struct stat st;
    if (stat(path, &st) != 0 || !S_ISREG(st.st_mode)) return 0;
    FILE *f = umbra_open_regular(path);
    if (!f) return 0;
    size_t n = fread(buf, 1, cap, f);
    fclose(f);
    return (int)n;
}

int umbra_is_dicom_file(const char *path)
{
    unsigned char b[132];
    return sniff(path, b, sizeof b) == 132 && !memcmp(b + 128, "DICM", 4);
}

/* DICOM files directly in a folder (by extension or magic). */
static int dicom_folder_count(const char *path)
{
    DIR *d = opendir(path);
    if (!d) return 0;
    int n = 0;
    struct dirent *e;
    size_t pl = strlen(path);
    while ((e = readdir(d))) {
        if (e->d_name[0] == '.') continue;
        if (ends_with(e->d_name, ".dcm") || ends_with(e->d_name, ".dicom") || ends_with(e->d_name, ".ima")) { n++; continue; }
        size_t fl = strlen(e->d_name);
        char *f = malloc(pl + fl + 2);
        if (!f) break;
        snprintf(f, pl + fl + 2, "%s/%s", path, e->d_name);
        n += umbra_is_dicom_file(f);
        free(f);
    }
    closedir(d);
    return n;
}

/* The renderer works in float: spacings and the volume's extent must be
 * finite floats with room to spare. Spacing is refused below FLT_MIN (a
 * subnormal float step overflows every count derived from it) and the
 * box, origin plus dims * spacing along each axis, must stay within
 * UMBRA_EXTENT_MAX, so that squared lengths of it still fit in a float. */
#define UMBRA_EXTENT_MAX 1e18
static int check_frame(const char *path, const umbra_volume *vol)
{
    for (int a = 0; a < 3; a++) {
        double s = vol->spacing[a], o = vol->origin[a];
        if (!(s > 0) || !isfinite(s))
            return umbra_error_set("'%s': spacing %g along %c is not a positive number", path, s, "xyz"[a]);
        if (s < FLT_MIN)
            return umbra_error_set("'%s': spacing %g along %c is below %g, the smallest the renderer's "
                                   "floats hold at full precision", path, s, "xyz"[a], (double)FLT_MIN);
        if (!isfinite(o)) return umbra_error_set("'%s': the origin is not finite", path);
        double extent = (double)vol->dims[a] * s;
        if (!(extent <= UMBRA_EXTENT_MAX) || !(fabs(o) <= UMBRA_EXTENT_MAX - extent))
            return umbra_error_set("'%s': the volume's extent along %c (origin %g, %lld voxels of spacing %g) "
                                   "reaches beyond %g", path, "xyz"[a], o, (long long)vol->dims[a], s,
                                   UMBRA_EXTENT_MAX);
    }
    return 0;
}

umbra_volume *umbra_volume_load(const char *path, const umbra_load_options *opt)
{
    umbra_load_options defaults;
    if (!opt) { umbra_load_options_default(&defaults); opt = &defaults; }
    umbra_volume *vol;
    struct stat st;
    int exists = stat(path, &st) == 0, is_dir = exists && S_ISDIR(st.st_mode);
    /* A FIFO, a device or a socket as the input: refused before any
     * reader opens it (umbra_file_size says what it is). */
    if (exists && !is_dir && !S_ISREG(st.st_mode) && umbra_file_size(path) < 0) return NULL;
    if (opt->raw) vol = umbra_read_raw(path, opt);
    else if (is_dir) {
        /* A folder: a DICOM series, or a TIFF stack if it holds more TIFFs
         * than DICOM files. */
        int tiffs = umbra_tiff_folder_count(path);
        if (tiffs > 0 && tiffs > dicom_folder_count(path)) vol = umbra_read_tiff(path, opt);
        else vol = umbra_read_dicom(path, opt);
    }
    else if (ends_with(path, ".nrrd") || ends_with(path, ".nhdr")) vol = umbra_read_nrrd(path, opt);
    else if (ends_with(path, ".mhd") || ends_with(path, ".mha")) vol = umbra_read_mhd(path, opt);
    else if (ends_with(path, ".nii") || ends_with(path, ".nii.gz") || ends_with(path, ".hdr") ||
             ends_with(path, ".hdr.gz") || ends_with(path, ".img") || ends_with(path, ".img.gz"))
        vol = umbra_read_nifti(path, opt);
    else if (ends_with(path, ".vti")) vol = umbra_read_vti(path, opt);
    else if (ends_with(path, ".vtk")) vol = umbra_read_vtk(path, opt);
    else if (ends_with(path, ".tif") || ends_with(path, ".tiff")) vol = umbra_read_tiff(path, opt);
    else if (ends_with(path, ".vvd")) vol = umbra_read_vvd(path, opt);
    else if (ends_with(path, ".dat")) vol = umbra_read_dat(path, opt);
    else if (ends_with(path, ".dcm") || ends_with(path, ".dicom") || ends_with(path, ".ima") ||
             umbra_is_dicom_file(path))
        vol = umbra_read_dicom(path, opt);
    else if (ends_with(path, ".raw")) {
        umbra_error_set("'%s' is a headerless raw file: give its layout with --raw NX,NY,NZ,TYPE", path);
        return NULL;
    } else {
        if (umbra_file_size(path) < 0) return NULL;
        unsigned char b[352];
        int n = sniff(path, b, sizeof b);
        if (n >= 4 && (!memcmp(b, "II*\0", 4) || !memcmp(b, "MM\0*", 4))) vol = umbra_read_tiff(path, opt);
        else if (n >= 14 && !memcmp(b, "# vtk DataFile", 14)) vol = umbra_read_vtk(path, opt);
        else if (n >= 348 && (!memcmp(b + 344, "n+1\0", 4) || !memcmp(b + 4, "n+2\0", 4)))
            vol = umbra_read_nifti(path, opt);
        else {
            umbra_error_set("'%s': unknown volume format (umbra reads .nrrd, .nhdr, .mhd, .mha, .nii, .nii.gz, "
                            ".hdr/.img, .vti, .vtk, .tif, .tiff, .vvd, .dat, DICOM files and folders, "
                            "and raw with --raw)", path);
            return NULL;
        }
    }
    if (!vol) return NULL;
    for (int a = 0; a < 3; a++) {
        if (opt->have_spacing) vol->spacing[a] = opt->spacing[a];
        if (opt->have_origin) vol->origin[a] = opt->origin[a];
    }
    if (check_frame(path, vol)) { umbra_volume_free(vol); return NULL; }
    if (umbra_volume_stats_threads(vol, opt->threads)) { umbra_volume_free(vol); return NULL; }
    return vol;
}
