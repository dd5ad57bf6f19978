/* tiff.c -- TIFF stacks through libtiff: one multi-page TIFF, or a folder
 * of TIFFs taken in natural name order (slice2 before slice10), each file
 * contributing all its pages. Pages hold 8/16/32-bit unsigned or signed
 * integers or 32/64-bit floats, striped or tiled, any compression libtiff
 * decodes; several samples per pixel (chunky or separate planes) are
 * components, read as the load options choose (--component N or
 * magnitude), page by page; reduced-resolution pages (thumbnails,
 * pyramids) are skipped. TIFF holds no voxel spacing that umbra trusts:
 * spacing is 1 unless the options give it. */
#include "base/error.h"
#include "base/mem.h"
#include "base/files.h"
#include "io/io.h"
#include "umbra.h"

#include <stdio.h>
#include <dirent.h>
#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include <tiffio.h>

#define TIFF_MAX_FILES 1000000
#define TIFF_MAX_PAGES 1000000

/* libtiff's complaints: the last error is kept for our message, warnings
 * are dropped (umbra reports the outcome itself). */
static _Thread_local char tiff_msg[256];

static int on_error(TIFF *tif, void *ud, const char *module, const char *fmt, va_list ap)
{
    (void)tif; (void)ud; (void)module;
    vsnprintf(tiff_msg, sizeof tiff_msg, fmt, ap);
    return 1;
}

static int on_warning(TIFF *tif, void *ud, const char *module, const char *fmt, va_list ap)
{
    (void)tif; (void)ud; (void)module; (void)fmt; (void)ap;
    return 1;
}

static TIFF *open_tiff(const char *path)
{
    tiff_msg[0] = '\0';
    TIFFOpenOptions *o = TIFFOpenOptionsAlloc();
    if (!o) return NULL;
    TIFFOpenOptionsSetErrorHandlerExtR(o, on_error, NULL);
    TIFFOpenOptionsSetWarningHandlerExtR(o, on_warning, NULL);
    TIFF *t = TIFFOpenExt(path, "r", o);
    TIFFOpenOptionsFree(o);
    if (!t) umbra_error_set("'%s' is not a readable TIFF file%s%s", path, tiff_msg[0] ? ": " : "", tiff_msg);
    return t;
}

typedef struct {
    uint32_t width, height;
    umbra_type type;
    uint16_t spp;               /* samples (components) per pixel */
    int separate;               /* PLANARCONFIG_SEPARATE: one plane per sample */
} page_info;

/* The current page's layout; 1 if it is to be skipped (reduced resolution),
 * 0 if usable, -1 with a message. */
static int page(TIFF *t, const char *path, int index, page_info *p)
{
    uint32_t subfile = 0;
    if (TIFFGetField(t, TIFFTAG_SUBFILETYPE, &subfile) && (subfile & FILETYPE_REDUCEDIMAGE)) return 1;
    uint16_t spp = 1, bits = 1, fmt = SAMPLEFORMAT_UINT;
    if (!TIFFGetField(t, TIFFTAG_IMAGEWIDTH, &p->width) || !TIFFGetField(t, TIFFTAG_IMAGELENGTH, &p->height) ||
        p->width == 0 || p->height == 0)
        return umbra_error_set("'%s': page %d has no image size", path, index + 1);
    TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLESPERPIXEL, &spp);
    TIFFGetFieldDefaulted(t, TIFFTAG_BITSPERSAMPLE, &bits);
    TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLEFORMAT, &fmt);
    uint16_t config = PLANARCONFIG_CONTIG;
    TIFFGetFieldDefaulted(t, TIFFTAG_PLANARCONFIG, &config);
    if (spp < 1) return umbra_error_set("'%s': page %d has 0 samples per pixel", path, index + 1);
    p->spp = spp;
    p->separate = spp > 1 && config == PLANARCONFIG_SEPARATE;
    int ok = 1;
    if (fmt == SAMPLEFORMAT_UINT || fmt == SAMPLEFORMAT_VOID) {
        if (bits == 8) p->type = UMBRA_UINT8;
        else if (bits == 16) p->type = UMBRA_UINT16;
        else if (bits == 32) p->type = UMBRA_UINT32;
        else ok = 0;
    } else if (fmt == SAMPLEFORMAT_INT) {
        if (bits == 8) p->type = UMBRA_INT8;
        else if (bits == 16) p->type = UMBRA_INT16;
        else if (bits == 32) p->type = UMBRA_INT32;
        else ok = 0;
    } else if (fmt == SAMPLEFORMAT_IEEEFP) {
        if (bits == 32) p->type = UMBRA_FLOAT32;
        else if (bits == 64) p->type = UMBRA_FLOAT64;
        else ok = 0;
    } else ok = 0;
    if (!ok)
        return umbra_error_set("'%s': page %d has %u-bit samples of format %u; umbra reads 8/16/32-bit integers and 32/64-bit floats",
                               path, index + 1, (unsigned)bits, (unsigned)fmt);
    return 0;
}

/* How many bytes of image one byte of the current page's data can hold at
 * most: uncompressed 1, PackBits 64, Deflate 1032 (zlib's limit), LZW 4096
 * (a 12-bit code per dictionary string), any other 65536 (ZSTD's run-length
 * blocks, the best of the others, stay below 32768). */
static double max_ratio(TIFF *t)
{
    uint16_t c = COMPRESSION_NONE;
    TIFFGetFieldDefaulted(t, TIFFTAG_COMPRESSION, &c);
    switch (c) {
    case COMPRESSION_NONE: return 1;
    case COMPRESSION_PACKBITS: return 64;
    case COMPRESSION_DEFLATE: case COMPRESSION_ADOBE_DEFLATE: return 1032;
    case COMPRESSION_LZW: return 4096;
    default: return 65536;
    }
}

/* Decode the current page into out: width*height pixels of spp samples,
 * interleaved (chunky) or one plane after the other (separate). */
static int read_page(TIFF *t, const char *path, int index, const page_info *p, unsigned char *out)
{
    size_t vs = umbra_type_size(p->type) * (p->separate ? 1 : p->spp);   /* a pixel's bytes in a plane */
    size_t row = (size_t)p->width * vs;
    const int planes = p->separate ? p->spp : 1;
    const size_t plane = row * p->height;
    tiff_msg[0] = '\0';
    if (TIFFIsTiled(t)) {
        uint32_t tw = 0, th = 0;
        if (!TIFFGetField(t, TIFFTAG_TILEWIDTH, &tw) || !TIFFGetField(t, TIFFTAG_TILELENGTH, &th) || !tw || !th)
            return umbra_error_set("'%s': page %d is tiled without a tile size", path, index + 1);
        tmsize_t tsize = TIFFTileSize(t);
        if (tsize <= 0 || (uint64_t)tsize != (uint64_t)tw * th * vs)
            return umbra_error_set("'%s': page %d has an inconsistent tile size", path, index + 1);
        /* One tile's data must fit in the file too (a 5 x 4 page with a
         * tile of gigabytes is a lie), before its buffer is allocated. */
        int64_t fsize = um_file_size(path);
        if (fsize < 0) return -1;
        if ((double)tsize > max_ratio(t) * (double)fsize)
            return umbra_error_set("'%s' is truncated: page %d has tiles of %u x %u (%lld bytes), more than the "
                                   "file can hold", path, index + 1, tw, th, (long long)tsize);
        if (um_check_alloc((uint64_t)tsize, path)) return -1;
        unsigned char *buf = malloc((size_t)tsize);
        if (!buf) return umbra_error_set("out of memory reading '%s'", path);
        /* 64-bit steps: x + tw must not wrap past 2^32 back below the width. */
        for (int k = 0; k < planes; k++)
        for (uint64_t y = 0; y < p->height; y += th)
            for (uint64_t x = 0; x < p->width; x += tw) {
                if (TIFFReadTile(t, buf, (uint32_t)x, (uint32_t)y, 0, (uint16_t)k) < 0) {
                    free(buf);
                    return umbra_error_set("'%s': page %d cannot be decoded%s%s", path, index + 1,
                                           tiff_msg[0] ? ": " : "", tiff_msg);
                }
                uint32_t w = p->width - x < tw ? (uint32_t)(p->width - x) : tw;
                uint32_t h = p->height - y < th ? (uint32_t)(p->height - y) : th;
                for (uint32_t r = 0; r < h; r++)
                    memcpy(out + (size_t)k * plane + (size_t)(y + r) * row + (size_t)x * vs,
                           buf + (size_t)r * tw * vs, (size_t)w * vs);
            }
        free(buf);
    } else {
        uint32_t rps = 0;
        TIFFGetFieldDefaulted(t, TIFFTAG_ROWSPERSTRIP, &rps);
        if (rps == 0 || rps > p->height) rps = p->height;
        /* Separate planes: the strips of plane k follow those of plane k-1. */
        uint32_t nstrips = TIFFNumberOfStrips(t) / (uint32_t)planes;
        if ((uint64_t)nstrips * rps < p->height)
            return umbra_error_set("'%s': page %d has too few strips for its height", path, index + 1);
        for (int k = 0; k < planes; k++)
            for (uint32_t s = 0; s < nstrips && (uint64_t)s * rps < p->height; s++) {
                uint32_t rows = p->height - s * rps < rps ? p->height - s * rps : rps;
                tmsize_t want = (tmsize_t)((size_t)rows * row);
                tmsize_t got = TIFFReadEncodedStrip(t, (uint32_t)k * nstrips + s,
                                                    out + (size_t)k * plane + (size_t)s * rps * row, want);
                if (got != want)
                    return umbra_error_set("'%s': page %d is truncated or cannot be decoded%s%s", path, index + 1,
                                           tiff_msg[0] ? ": " : "", tiff_msg);
            }
    }
    return 0;
}


/* Count the usable pages of a file and check they agree with *first (set
 * from the first usable page when *have is 0), and that the file is large
 * enough to hold them (before anything is allocated for them). */
static int scan_file(const char *path, page_info *first, int *have, int64_t *pages)
{
    int64_t fsize = um_file_size(path);
    if (fsize < 0) return -1;
    TIFF *t = open_tiff(path);
    if (!t) return -1;
    int index = 0, rc = 0;
    double need = 0;            /* the least bytes of data the pages need */
    do {
        page_info p;
        int r = page(t, path, index, &p);
        if (r < 0) { rc = -1; break; }
        if (r == 0) {
            need += (double)p.width * p.height * p.spp * (double)umbra_type_size(p.type) / max_ratio(t);
            if (need > (double)fsize) {
                rc = umbra_error_set("'%s' is truncated: its image data up to page %d needs at least %.0f bytes "
                                     "but the file has %lld", path, index + 1, need, (long long)fsize);
                break;
            }
            if (!*have) { *first = p; *have = 1; }
            else if (p.width != first->width || p.height != first->height || p.type != first->type ||
                     p.spp != first->spp) {
                rc = umbra_error_set("'%s': page %d is %u x %u %s with %u samples per pixel, unlike the stack's "
                                     "%u x %u %s with %u", path, index + 1, p.width, p.height, umbra_type_name(p.type),
                                     (unsigned)p.spp, first->width, first->height, umbra_type_name(first->type),
                                     (unsigned)first->spp);
                break;
            }
            if (++*pages > TIFF_MAX_PAGES) { rc = umbra_error_set("'%s': more than %d pages", path, TIFF_MAX_PAGES); break; }
        }
        index++;
        if (TIFFLastDirectory(t)) break;
        tiff_msg[0] = '\0';
        if (!TIFFReadDirectory(t)) {
            rc = umbra_error_set("'%s' is truncated or damaged after page %d%s%s", path, index,
                                 tiff_msg[0] ? ": " : "", tiff_msg);
            break;
        }
    } while (1);
    TIFFClose(t);
    return rc;
}

/* The pages of a file into out (page_bytes each, of the volume's type);
 * pages of several samples go through pixels (a page's worth of them),
 * reduced as the load options ask. */
static int read_file(const char *path, const page_info *first, unsigned char *out, size_t page_bytes, int64_t *done,
                     int64_t total, unsigned char *pixels, const umbra_load_options *opt)
{
    TIFF *t = open_tiff(path);
    if (!t) return -1;
    int index = 0, rc = 0;
    do {
        page_info p;
        int r = page(t, path, index, &p);
        if (r < 0) { rc = -1; break; }
        if (r == 0) {
            if (*done >= total || p.width != first->width || p.height != first->height || p.type != first->type ||
                p.spp != first->spp || p.separate != first->separate) {
                rc = umbra_error_set("'%s' changed while it was being read", path);
                break;
            }
            unsigned char *dst = out + (size_t)*done * page_bytes;
            if (read_page(t, path, index, &p, p.spp > 1 ? pixels : dst)) { rc = -1; break; }
            if (p.spp > 1) {
                const int64_t n = (int64_t)p.width * p.height;
                um_io_component_reduce(pixels, p.type, p.spp, n, p.separate ? 1 : p.spp, p.separate ? n : 1, 0,
                                       opt->component, dst);
            }
            ++*done;
        }
        index++;
    } while (!TIFFLastDirectory(t) && TIFFReadDirectory(t));
    TIFFClose(t);
    return rc;
}

/* Natural order: runs of digits compare as numbers. */
static int natural_cmp(const char *a, const char *b)
{
    while (*a && *b) {
        if (*a >= '0' && *a <= '9' && *b >= '0' && *b <= '9') {
            const char *a0 = a, *b0 = b;
            while (*a0 == '0') a0++;
            while (*b0 == '0') b0++;
            const char *a1 = a0, *b1 = b0;
            while (*a1 >= '0' && *a1 <= '9') a1++;
            while (*b1 >= '0' && *b1 <= '9') b1++;
            if (a1 - a0 != b1 - b0) return a1 - a0 < b1 - b0 ? -1 : 1;
            int c = strncmp(a0, b0, (size_t)(a1 - a0));
            if (c) return c;
            a = a1;
            b = b1;
        } else {
            if (*a != *b) return (unsigned char)*a < (unsigned char)*b ? -1 : 1;
            a++;
            b++;
        }
    }
    if (*a || *b) return *a ? 1 : -1;
    return 0;
}

static int cmp_names(const void *x, const void *y)
{
    const char *a = *(char *const *)x, *b = *(char *const *)y;
    int c = natural_cmp(a, b);
    return c ? c : strcmp(a, b);
}

static int is_tiff_name(const char *name)
{
    size_t n = strlen(name);
    return name[0] != '.' && ((n > 4 && !strcasecmp(name + n - 4, ".tif")) || (n > 5 && !strcasecmp(name + n - 5, ".tiff")));
}

/* The TIFF files of a folder, sorted (*out NULL when there are none);
 * -1 with a message. */
static int list_tiffs(const char *dir, char ***out, int *count)
{
    *count = 0;
    *out = NULL;
    DIR *d = opendir(dir);
    if (!d) return umbra_error_set("cannot open folder '%s': %s", dir, strerror(errno));
    char **names = NULL;
    int n = 0, cap = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        if (!is_tiff_name(e->d_name)) continue;
        if (n >= TIFF_MAX_FILES) { umbra_error_set("folder '%s' holds more than %d TIFF files", dir, TIFF_MAX_FILES); goto fail; }
        if (n == cap) {
            cap = cap ? 2 * cap : 64;
            char **nn = realloc(names, (size_t)cap * sizeof *nn);
            if (!nn) { umbra_error_set("out of memory"); goto fail; }
            names = nn;
        }
        if (!(names[n] = strdup(e->d_name))) { umbra_error_set("out of memory"); goto fail; }
        n++;
    }
    closedir(d);
    if (n) qsort(names, (size_t)n, sizeof *names, cmp_names);
    *count = n;
    *out = names;
    return 0;
fail:
    closedir(d);
    for (int i = 0; i < n; i++) free(names[i]);
    free(names);
    return -1;
}

int um_tiff_folder_count(const char *path)
{
    DIR *d = opendir(path);
    if (!d) return 0;
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d)))
        if (is_tiff_name(e->d_name)) n++;
    closedir(d);
    return n;
}

umbra_volume *um_read_tiff(const char *path, const umbra_load_options *opt)
{
    struct stat st;
    if (stat(path, &st) != 0) { umbra_error_set("cannot open '%s': %s", path, strerror(errno)); return NULL; }
    char **files = NULL;
    int nfiles = 0;
    char *single[1] = {(char *)path};
    int is_dir = S_ISDIR(st.st_mode);
    if (is_dir) {
        char **names;
        if (list_tiffs(path, &names, &nfiles)) return NULL;
        if (!nfiles) { umbra_error_set("folder '%s' holds no .tif or .tiff files", path); return NULL; }
        files = calloc((size_t)nfiles, sizeof *files);
        int bad = !files;
        size_t dl = strlen(path);
        for (int i = 0; !bad && i < nfiles; i++) {
            size_t fl = strlen(names[i]);
            files[i] = malloc(dl + fl + 2);
            if (!files[i]) { bad = 1; break; }
            memcpy(files[i], path, dl);
            size_t at = dl;
            if (!dl || path[dl - 1] != '/') files[i][at++] = '/';
            memcpy(files[i] + at, names[i], fl + 1);
        }
        for (int i = 0; i < nfiles; i++) free(names[i]);
        free(names);
        if (bad) {
            if (files) for (int i = 0; i < nfiles; i++) free(files[i]);
            free(files);
            umbra_error_set("out of memory");
            return NULL;
        }
    } else {
        files = single;
        nfiles = 1;
    }

    umbra_volume *vol = NULL;
    unsigned char *pixels = NULL;
    page_info first;
    memset(&first, 0, sizeof first);
    int have = 0;
    int64_t pages = 0;
    for (int i = 0; i < nfiles; i++)
        if (scan_file(files[i], &first, &have, &pages)) goto done;
    if (!have || !pages) { umbra_error_set("'%s' has no full-resolution image pages", path); goto done; }
    int64_t dims[3] = {first.width, first.height, pages};
    if (um_io_component_check(path, "each pixel", first.spp, opt)) goto done;
    if (um_io_tuple_bytes(path, dims, first.type, first.spp) < 0) goto done;
    const umbra_type type = first.spp > 1 ? um_io_component_type(first.type, opt) : first.type;
    int64_t bytes = um_io_volume_bytes(path, dims, type);
    if (bytes < 0) goto done;
    const int64_t page_dims[3] = {first.width, first.height, 1};
    const int64_t pixel_bytes = first.spp > 1 ? um_io_tuple_bytes(path, page_dims, first.type, first.spp) : 0;
    if (pixel_bytes < 0) goto done;
    if (first.spp > 1 && !(pixels = malloc((size_t)pixel_bytes))) { umbra_error_set("out of memory reading '%s'", path); goto done; }
    vol = umbra_volume_new(type, dims);
    if (!vol) { um_error_prefix(path); goto done; }
    int64_t got = 0;
    size_t page_bytes = (size_t)bytes / (size_t)pages;
    for (int i = 0; i < nfiles; i++)
        if (read_file(files[i], &first, vol->data, page_bytes, &got, pages, pixels, opt)) {
            umbra_volume_free(vol);
            vol = NULL;
            goto done;
        }
    if (got != pages) {
        umbra_error_set("'%s' changed while it was being read", path);
        umbra_volume_free(vol);
        vol = NULL;
    }
done:
    free(pixels);
    if (files != single) {
        for (int i = 0; i < nfiles; i++) free(files[i]);
        free(files);
    }
    return vol;
}
