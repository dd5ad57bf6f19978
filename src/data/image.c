/* image.c -- framebuffers and their output: PNG (libpng, 8-bit sRGB) and
 * PFM (linear float), always through a temporary file and a rename (the
 * one writer of every output: images, scenes, NRRD). */
#define _GNU_SOURCE
#include "base/atomic.h"
#include "base/mem.h"
#include "base/sys.h"
#include "umbra.h"

#include <errno.h>
#include <math.h>
#include <png.h>
#include <setjmp.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>

umbra_image *umbra_image_new(int width, int height)
{
    if (width < 1 || height < 1 || width > 65536 || height > 65536) {
        umbra_error_set("image size %dx%d is not possible", width, height);
        return NULL;
    }
    uint64_t bytes = (uint64_t)width * (uint64_t)height * 4u * sizeof(float);
    char what[64];
    snprintf(what, sizeof what, "a %dx%d image", width, height);
    if (um_check_alloc(bytes, what)) return NULL;
    umbra_image *img = calloc(1, sizeof *img);
    if (img) img->rgba = um_zalloc_big((size_t)bytes);
    if (!img || !img->rgba) {
        free(img);
        umbra_error_set("out of memory for %s", what);
        return NULL;
    }
    img->width = width;
    img->height = height;
    return img;
}

void umbra_image_free(umbra_image *img)
{
    if (!img) return;
    free(img->rgba);
    free(img);
}

/* ---- pixel conversion ---- */

static float srgb_encode(float v)
{
    if (!(v > 0.f)) return 0.f;
    if (v >= 1.f) return 1.f;
    return v <= 0.0031308f ? 12.92f * v : 1.055f * powf(v, 1.f / 2.4f) - 0.055f;
}

/* The bytes of 8-bit sRGB, lrintf(srgb_encode(v) * 255), exactly, without
 * a powf per value (which was a third of writing a PNG): step[b] is the
 * smallest float whose byte is b or more (found by bisection over the
 * floats' bit patterns: srgb_encode does not decrease), start[i] the byte
 * of i / 1024, where a value's search starts (at most 4 steps up). An
 * exhaustive check over every float in [0, 1] found no value that differs. */
typedef struct { float step[256]; uint8_t start[1025]; } srgb_bytes;

static int srgb_byte_exact(float v) { return (int)lrintf(srgb_encode(v) * 255.f); }

static void srgb_bytes_init(srgb_bytes *t)
{
    t->step[0] = 0.f;
    for (int b = 1; b < 256; b++) {
        uint32_t lo = 0, hi = 0x3f800000u;           /* the bits of 0 and 1 */
        while (hi - lo > 1) {
            uint32_t mid = lo + (hi - lo) / 2;
            float f;
            memcpy(&f, &mid, sizeof f);
            if (srgb_byte_exact(f) >= b) hi = mid;
            else lo = mid;
        }
        memcpy(&t->step[b], &hi, sizeof hi);
    }
    for (int i = 0; i <= 1024; i++) t->start[i] = (uint8_t)srgb_byte_exact((float)i / 1024.f);
}

static inline unsigned char srgb_byte(const srgb_bytes *t, float v)
{
    if (!(v > 0.f)) return 0;
    if (v >= 1.f) return 255;
    int b = t->start[(int)(v * 1024.f)];
    while (b < 255 && v >= t->step[b + 1]) b++;
    return (unsigned char)b;
}

/* Colour of pixel i: over the background, or straight (un-premultiplied). */
static void pixel_rgb(const umbra_image *img, size_t i, const double bg[3], int straight, float out[4])
{
    const float *p = img->rgba + 4 * i;
    float a = p[3] > 1.f ? 1.f : p[3] < 0.f ? 0.f : p[3];
    for (int c = 0; c < 3; c++)
        out[c] = straight ? (a > 0.f ? p[c] / a : 0.f) : p[c] + (1.f - a) * (float)bg[c];
    out[3] = a;
}

/* Row y as 8-bit sRGB, RGB or (alpha) RGBA with straight alpha. */
static void bytes_row(const umbra_image *img, int y, const double bg[3], int alpha, const srgb_bytes *sb,
                      unsigned char *row)
{
    const int nc = alpha ? 4 : 3;
    for (int x = 0; x < img->width; x++) {
        float px[4];
        pixel_rgb(img, (size_t)y * img->width + x, bg, alpha, px);
        for (int c = 0; c < 3; c++) row[(size_t)x * nc + c] = srgb_byte(sb, px[c]);
        if (alpha) row[(size_t)x * nc + 3] = (unsigned char)lrintf(px[3] * 255.f);
    }
}

int umbra_image_to_bytes(const umbra_image *img, const double background[3], int alpha, unsigned char *out)
{
    static const double black[3] = {0, 0, 0};
    srgb_bytes *sb = malloc(sizeof *sb);
    if (!sb) return umbra_error_set("out of memory converting an image to bytes");
    srgb_bytes_init(sb);
    const size_t stride = (size_t)img->width * (alpha ? 4 : 3);
    for (int y = 0; y < img->height; y++) bytes_row(img, y, background ? background : black, alpha, sb, out + y * stride);
    free(sb);
    return 0;
}

static int write_png(const umbra_image *img, FILE *f, const double bg[3], int alpha, const char *path)
{
    png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, NULL, NULL, NULL);
    png_infop info = png ? png_create_info_struct(png) : NULL;
    int nc = alpha ? 4 : 3;
    unsigned char *row = malloc((size_t)img->width * nc);
    srgb_bytes *sb = malloc(sizeof *sb);
    if (!png || !info || !row || !sb) {
        free(sb);
        png_destroy_write_struct(&png, &info);
        free(row);
        return umbra_error_set("out of memory writing '%s'", path);
    }
    if (setjmp(png_jmpbuf(png))) {
        png_destroy_write_struct(&png, &info);
        free(row);
        free(sb);
        return umbra_error_set("cannot write PNG '%s'", path);
    }
    srgb_bytes_init(sb);
    png_init_io(png, f);
    png_set_IHDR(png, info, (png_uint_32)img->width, (png_uint_32)img->height, 8,
                 alpha ? PNG_COLOR_TYPE_RGB_ALPHA : PNG_COLOR_TYPE_RGB,
                 PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
    png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
    /* One filter (each row less the one above) and zlib level 4: files
     * about the size of libpng's default (all five filters tried on every
     * row, level 6) in less than half the time (docs/perf-log.md). */
    png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_UP);
    png_set_compression_level(png, 4);
    png_write_info(png, info);
    for (int y = 0; y < img->height; y++) {
        bytes_row(img, y, bg, alpha, sb, row);
        png_write_row(png, row);
    }
    png_write_end(png, info);
    png_destroy_write_struct(&png, &info);
    free(row);
    free(sb);
    return 0;
}

/* PFM: "PF", width height, scale (negative = little endian), rows bottom
 * to top, linear float RGB. */
static int write_pfm(const umbra_image *img, FILE *f, const double bg[3])
{
    float *row = malloc((size_t)img->width * 3 * sizeof(float));
    if (!row) return umbra_error_set("out of memory writing a PFM image");
    fprintf(f, "PF\n%d %d\n%s\n", img->width, img->height, um_host_is_big_endian() ? "1.0" : "-1.0");
    for (int y = img->height - 1; y >= 0; y--) {
        for (int x = 0; x < img->width; x++) {
            float px[4];
            pixel_rgb(img, (size_t)y * img->width + x, bg, 0, px);
            memcpy(row + 3 * (size_t)x, px, 3 * sizeof(float));
        }
        fwrite(row, sizeof(float), (size_t)img->width * 3, f);
    }
    free(row);
    return 0;
}

int umbra_image_write(const umbra_image *img, const char *path, const double background[3], int alpha)
{
    static const double black[3] = {0, 0, 0};
    const char *ext = strrchr(path, '.');
    int pfm;
    if (ext && !strcasecmp(ext, ".png")) pfm = 0;
    else if (ext && !strcasecmp(ext, ".pfm")) pfm = 1;
    else return umbra_error_set("'%s': the output must end in .png or .pfm", path);
    um_atomic_file af;
    if (um_atomic_open(&af, path)) return -1;
    int rc = pfm ? write_pfm(img, af.f, background ? background : black)
                 : write_png(img, af.f, background ? background : black, alpha, path);
    if (rc) { um_atomic_abort(&af); return -1; }
    return um_atomic_commit(&af);
}
