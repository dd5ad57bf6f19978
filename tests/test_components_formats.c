/* test_components_formats.c -- multi-component data in the NRRD, VTI,
 * NIfTI and TIFF readers (--component N|magnitude): small files of each
 * layout written here (NRRD and VTI by hand, NIfTI through niftilib, TIFF
 * through libtiff), every component and the magnitude checked value by
 * value against the numbers written; the refusals name the file; a box of
 * a component equals the same part of the whole; `umbra render --rgba`
 * draws the same PNG, byte for byte, from the same colours stored as VTK
 * legacy, NRRD, TIFF and NIfTI; and the carotid's velocity copied into a
 * NRRD and a NIfTI reads back as the VTK reader reads it. */
#include "check.h"
#include "testfiles.h"
#include "umbra.h"

#include <math.h>
#include <stdint.h>
#include <nifti2_io.h>
#include <tiffio.h>
#include <zlib.h>

enum { NX = 5, NY = 4, NZ = 3, N = NX * NY * NZ };

/* Component k of voxel i, as the files hold it: distinct per component,
 * not constant, exact in every type used (uint8 keeps it below 256). */
static double value(int k, int64_t i) { return (double)((i * 7 + k * 61 + (i / NX) * 3) % 251); }

static umbra_volume *load(const char *path, int have, int comp)
{
    umbra_load_options o;
    umbra_load_options_default(&o);
    o.quiet = 1;
    o.have_component = have;
    o.component = comp;
    return umbra_volume_load(path, &o);
}

/* The component values of path, value(k, i) each (times scale plus add:
 * a NIfTI's scl_slope / scl_inter), in type t; the magnitude as float32;
 * the refusals without --component and of a component it lacks. */
static void check_file(const char *name, umbra_type t, int ncomp, double scale, double add, const int64_t dims[3])
{
    const char *path = tmp_path(name);
    umbra_volume *v = load(path, 0, 0);
    char want[64];
    snprintf(want, sizeof want, "has %d components; choose one with --component", ncomp);
    CHECK(!v && strstr(umbra_error(), want) && strstr(umbra_error(), path), "%s without --component: %s", name,
          umbra_error());
    umbra_volume_free(v);
    v = load(path, 1, ncomp);
    snprintf(want, sizeof want, "--component %d does not exist (0..%d)", ncomp, ncomp - 1);
    CHECK(!v && strstr(umbra_error(), want) && strstr(umbra_error(), path), "%s component %d: %s", name, ncomp,
          umbra_error());
    umbra_volume_free(v);
    const int64_t n = dims[0] * dims[1] * dims[2];
    for (int k = -1; k < ncomp; k++) {
        v = load(path, 1, k < 0 ? UMBRA_COMPONENT_MAGNITUDE : k);
        const umbra_type want_t = k < 0 ? UMBRA_FLOAT32 : t;
        CHECK(v && v->type == want_t && v->dims[0] == dims[0] && v->dims[1] == dims[1] && v->dims[2] == dims[2],
              "%s component %d loads as %lld x %lld x %lld %s: %s", name, k, (long long)dims[0], (long long)dims[1],
              (long long)dims[2], umbra_type_name(want_t), v ? umbra_type_name(v->type) : umbra_error());
        if (!v || v->dims[0] != dims[0] || v->dims[1] != dims[1] || v->dims[2] != dims[2]) {
            umbra_volume_free(v);
            continue;
        }
        int bad = 0;
        double first_bad = 0, got_bad = 0;
        for (int64_t i = 0; i < n; i++) {
            double w;
            if (k >= 0) w = value(k, i) * scale + add;
            else {
                double s = 0;
                for (int c = 0; c < ncomp; c++) {
                    /* The components as the reader holds them (float32
                     * once a slope applies), then the magnitude in double. */
                    double x = value(c, i) * scale + add;
                    if (scale != 1 || add != 0) x = (float)x;
                    s += x * x;
                }
                w = (float)sqrt(s);
            }
            if (scale != 1 || add != 0) w = (float)w;
            const double got = umbra_volume_get(v, i % dims[0], i / dims[0] % dims[1], i / (dims[0] * dims[1]));
            if (got != w && !bad++) { first_bad = w; got_bad = got; }
        }
        CHECK(!bad, "%s component %d: %d of %lld values differ (first: %g, not %g)", name, k, bad, (long long)n,
              got_bad, first_bad);
        umbra_volume_free(v);
    }
}

/* ------------------------------------------------------------------ NRRD */

static void put_value(unsigned char *p, umbra_type t, double x, int big)
{
    unsigned char b[8];
    size_t s = umbra_type_size(t);
    switch (t) {
    case UMBRA_UINT8: b[0] = (unsigned char)x; break;
    case UMBRA_INT16: { int16_t v = (int16_t)x; memcpy(b, &v, 2); break; }
    case UMBRA_UINT16: { uint16_t v = (uint16_t)x; memcpy(b, &v, 2); break; }
    case UMBRA_FLOAT32: { float v = (float)x; memcpy(b, &v, 4); break; }
    case UMBRA_FLOAT64: memcpy(b, &x, 8); break;
    default: { int32_t v = (int32_t)x; memcpy(b, &v, 4); break; }
    }
    for (size_t i = 0; i < s; i++) p[i] = b[big ? s - 1 - i : i];       /* the test host is little-endian */
}

/* n voxels of ncomp components: interleaved (tuple after tuple) or planar
 * (one block per component); malloc'd, *len its bytes. */
static unsigned char *components(umbra_type t, int ncomp, int64_t n, int planar, int big, size_t *len)
{
    const size_t s = umbra_type_size(t);
    *len = (size_t)n * (size_t)ncomp * s;
    unsigned char *d = malloc(*len);
    for (int64_t i = 0; i < n; i++)
        for (int k = 0; k < ncomp; k++) {
            size_t at = planar ? (size_t)(k * n + i) : (size_t)(i * ncomp + k);
            put_value(d + at * s, t, value(k, i), big);
        }
    return d;
}

static unsigned char *gzip(const unsigned char *d, size_t len, size_t *out_len)
{
    z_stream z;
    memset(&z, 0, sizeof z);
    deflateInit2(&z, 9, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);
    size_t cap = deflateBound(&z, (uLong)len) + 64;
    unsigned char *out = malloc(cap);
    z.next_in = (unsigned char *)d;
    z.avail_in = (uInt)len;
    z.next_out = out;
    z.avail_out = (uInt)cap;
    deflate(&z, Z_FINISH);
    *out_len = z.total_out;
    deflateEnd(&z);
    return out;
}

/* A NRRD of dims with an axis of ncomp components first or last (kinds
 * given whole, or none), in encoding raw or gzip. */
static void write_nrrd(const char *name, const char *type, umbra_type t, int ncomp, int last, const char *kinds,
                       const char *extra, int gz, int big)
{
    char head[1024];
    if (last)
        snprintf(head, sizeof head, "NRRD0004\ntype: %s\ndimension: 4\nsizes: %d %d %d %d\n", type, NX, NY, NZ, ncomp);
    else
        snprintf(head, sizeof head, "NRRD0004\ntype: %s\ndimension: 4\nsizes: %d %d %d %d\n", type, ncomp, NX, NY, NZ);
    if (kinds) snprintf(head + strlen(head), sizeof head - strlen(head), "kinds: %s\n", kinds);
    snprintf(head + strlen(head), sizeof head - strlen(head), "%sencoding: %s\nendian: %s\n\n", extra ? extra : "",
             gz ? "gzip" : "raw", big ? "big" : "little");
    size_t len;
    unsigned char *d = components(t, ncomp, N, last, big, &len);
    if (gz) {
        size_t zl;
        unsigned char *z = gzip(d, len, &zl);
        write_parts(name, head, z, zl);
        free(z);
    } else {
        write_parts(name, head, d, len);
    }
    free(d);
}

static void test_nrrd(void)
{
    const int64_t dims[3] = {NX, NY, NZ};
    /* First axis, with the three spatial axes' directions and an origin. */
    write_nrrd("first.nrrd", "short", UMBRA_INT16, 3, 0, "vector domain domain domain",
               "space: left-posterior-superior\nspace directions: none (0,2,0) (1.5,0,0) (0,0,3)\n"
               "space origin: (1,2,3)\n", 0, 0);
    check_file("first.nrrd", UMBRA_INT16, 3, 1, 0, dims);
    umbra_volume *v = load(tmp_path("first.nrrd"), 1, 1);
    CHECK(v && v->spacing[0] == 2 && v->spacing[1] == 1.5 && v->spacing[2] == 3, "first.nrrd: spacing %g %g %g",
          v ? v->spacing[0] : 0, v ? v->spacing[1] : 0, v ? v->spacing[2] : 0);
    CHECK(v && v->directions[1][0] == 1 && v->directions[0][1] == 1 && v->directions[2][2] == 1 &&
              v->origin[0] == 1 && v->origin[1] == 2 && v->origin[2] == 3 && v->space == UMBRA_SPACE_LPS,
          "first.nrrd: directions of the spatial axes and the origin kept");
    umbra_volume_free(v);
    write_nrrd("first-gz.nrrd", "uchar", UMBRA_UINT8, 3, 0, "RGB-color space space space", NULL, 1, 0);
    check_file("first-gz.nrrd", UMBRA_UINT8, 3, 1, 0, dims);
    write_nrrd("first-big.nrrd", "float", UMBRA_FLOAT32, 2, 0, "covariant-vector domain domain domain", NULL, 0, 1);
    check_file("first-big.nrrd", UMBRA_FLOAT32, 2, 1, 0, dims);
    /* Last axis: one block per component. */
    write_nrrd("last.nrrd", "ushort", UMBRA_UINT16, 4, 1, "domain domain domain list",
               "space dimension: 3\nspace directions: (1,0,0) (0,1,0) (0,0,2) none\n", 0, 0);
    check_file("last.nrrd", UMBRA_UINT16, 4, 1, 0, dims);
    v = load(tmp_path("last.nrrd"), 1, 0);
    CHECK(v && v->spacing[2] == 2 && v->spacing[0] == 1, "last.nrrd: spacing of the spatial axes");
    umbra_volume_free(v);
    write_nrrd("last-gz.nrrd", "double", UMBRA_FLOAT64, 3, 1, "space space space RGB-color", NULL, 1, 0);
    check_file("last-gz.nrrd", UMBRA_FLOAT64, 3, 1, 0, dims);
    /* No kinds: a first axis of 2..8 samples holds components. */
    write_nrrd("nokinds.nrrd", "int", UMBRA_INT32, 2, 0, NULL, NULL, 0, 0);
    check_file("nokinds.nrrd", UMBRA_INT32, 2, 1, 0, dims);
    /* A 2D colour image: one slice. */
    char head[256];
    snprintf(head, sizeof head, "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 %d %d\nkinds: RGBA-color domain "
             "domain\nencoding: raw\n\n", NX, NY);
    size_t len;
    unsigned char *d = components(UMBRA_UINT8, 4, NX * NY, 0, 0, &len);
    write_parts("slice.nrrd", head, d, len);
    free(d);
    check_file("slice.nrrd", UMBRA_UINT8, 4, 1, 0, (const int64_t[3]){NX, NY, 1});
    /* A components axis in the middle is refused. */
    snprintf(head, sizeof head, "NRRD0004\ntype: uchar\ndimension: 4\nsizes: %d 3 %d %d\nkinds: domain vector "
             "domain domain\nencoding: raw\n\n", NX, NY, NZ);
    d = components(UMBRA_UINT8, 3, N, 0, 0, &len);
    write_parts("middle.nrrd", head, d, len);
    free(d);
    v = load(tmp_path("middle.nrrd"), 1, 0);
    CHECK(!v && strstr(umbra_error(), "first or the last axis"), "middle axis refused: %s", umbra_error());
    umbra_volume_free(v);
}

/* A box of one component (umbra_volume_load_box, as umbra-mpi loads its
 * brick) equals that part of the whole component. */
static void box_1_2(void *user, const int64_t dims[3], int64_t lo[3], int64_t hi[3])
{
    (void)user;
    for (int a = 0; a < 3; a++) { lo[a] = 1; hi[a] = dims[a] - 2 > 1 ? dims[a] - 2 : 1; }
}

static void test_box(void)
{
    const char *names[] = {"first.nrrd", "last.nrrd", "comp.vti", "vec.nii", "chunky.tif"};
    for (size_t f = 0; f < sizeof names / sizeof names[0]; f++) {
        umbra_load_options o;
        umbra_load_options_default(&o);
        o.quiet = 1;
        o.have_component = 1;
        o.component = 1;
        int64_t whole[3];
        int read_whole = -1;
        umbra_volume *b = umbra_volume_load_box(tmp_path(names[f]), &o, box_1_2, NULL, whole, &read_whole);
        umbra_volume *w = umbra_volume_load(tmp_path(names[f]), &o);
        CHECK(b && w && read_whole == 1 && b->dims[0] == NX - 2 && b->dims[1] == NY - 2 && b->dims[2] == 1,
              "%s: a box of component 1 loads: %s", names[f], umbra_error());
        int bad = 0;
        for (int64_t z = 0; b && w && z < b->dims[2]; z++)
            for (int64_t y = 0; y < b->dims[1]; y++)
                for (int64_t x = 0; x < b->dims[0]; x++)
                    bad += umbra_volume_get(b, x, y, z) != umbra_volume_get(w, x + 1, y + 1, z + 1);
        CHECK(b && w && !bad, "%s: the box equals the whole's part (%d differ)", names[f], bad);
        umbra_volume_free(b);
        umbra_volume_free(w);
    }
}

/* ------------------------------------------------------------------- VTI */

static char *base64(const unsigned char *d, size_t n)
{
    static const char *abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    char *out = malloc(n / 3 * 4 + 8), *o = out;
    for (size_t i = 0; i < n; i += 3) {
        uint32_t w = (uint32_t)d[i] << 16 | (i + 1 < n ? (uint32_t)d[i + 1] << 8 : 0) | (i + 2 < n ? d[i + 2] : 0);
        *o++ = abc[w >> 18 & 63];
        *o++ = abc[w >> 12 & 63];
        *o++ = i + 1 < n ? abc[w >> 6 & 63] : '=';
        *o++ = i + 2 < n ? abc[w & 63] : '=';
    }
    *o = '\0';
    return out;
}

/* The VTI of the float32 tuples "v" of ncomp components (with scalars,
 * first a one-component active Scalars array "s", which --component
 * passes over for "v"), in format ascii, binary, appended (raw) or
 * zappended (raw, zlib), in n_pieces_z pieces along z. */
static void write_vti(const char *name, int ncomp, const char *format, int n_pieces_z, int scalars)
{
    size_t len;
    unsigned char *d = components(UMBRA_FLOAT32, ncomp, N, 0, 0, &len);
    const int zlib = !strcmp(format, "zappended"), appended = zlib || !strcmp(format, "appended");
    FILE *f = fopen(tmp_path(name), "wb");
    fprintf(f, "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" "
               "header_type=\"UInt32\"%s>\n<ImageData WholeExtent=\"0 %d 0 %d 0 %d\" Origin=\"0 0 0\" "
               "Spacing=\"1 1 1\">\n", zlib ? " compressor=\"vtkZLibDataCompressor\"" : "", NX - 1, NY - 1, NZ - 1);
    unsigned char *app = malloc(2 * len + 4096);
    size_t app_len = 0;
    for (int p = 0; p < n_pieces_z; p++) {
        const int z0 = p * NZ / n_pieces_z, z1 = (p + 1) * NZ / n_pieces_z - 1;
        const size_t off = (size_t)z0 * NX * NY * ncomp * 4, bytes = (size_t)(z1 - z0 + 1) * NX * NY * ncomp * 4;
        fprintf(f, "<Piece Extent=\"0 %d 0 %d %d %d\">\n<PointData%s>\n", NX - 1, NY - 1, z0, z1,
                scalars ? " Scalars=\"s\"" : "");
        if (scalars) {
            fprintf(f, "<DataArray type=\"Float32\" Name=\"s\" format=\"ascii\">");
            for (int i = 0; i < (z1 - z0 + 1) * NX * NY; i++) fprintf(f, " 1");
            fprintf(f, "</DataArray>\n");
        }
        fprintf(f, "<DataArray type=\"Float32\" Name=\"v\" NumberOfComponents=\"%d\" format=\"%s\"",
                ncomp, appended ? "appended" : format);
        if (appended) {
            fprintf(f, " offset=\"%zu\"/>\n", app_len);
            uint32_t w[4];
            if (zlib) {
                uLongf cl = compressBound((uLong)bytes);
                unsigned char *c = malloc(cl);
                compress2(c, &cl, d + off, (uLong)bytes, 9);
                w[0] = 1; w[1] = (uint32_t)bytes; w[2] = (uint32_t)bytes; w[3] = (uint32_t)cl;
                memcpy(app + app_len, w, 16);
                memcpy(app + app_len + 16, c, cl);
                app_len += 16 + cl;
                free(c);
            } else {
                w[0] = (uint32_t)bytes;
                memcpy(app + app_len, w, 4);
                memcpy(app + app_len + 4, d + off, bytes);
                app_len += 4 + bytes;
            }
        } else if (!strcmp(format, "binary")) {
            unsigned char *blob = malloc(bytes + 4);
            uint32_t w = (uint32_t)bytes;
            memcpy(blob, &w, 4);
            memcpy(blob + 4, d + off, bytes);
            char *b = base64(blob, bytes + 4);
            fprintf(f, ">%s</DataArray>\n", b);
            free(b);
            free(blob);
        } else {
            fprintf(f, ">");
            for (size_t i = 0; i < bytes / 4; i++) {
                float x;
                memcpy(&x, d + off + 4 * i, 4);
                fprintf(f, " %.9g", x);
            }
            fprintf(f, "</DataArray>\n");
        }
        fprintf(f, "</PointData>\n</Piece>\n");
    }
    fprintf(f, "</ImageData>\n");
    if (appended) {
        fprintf(f, "<AppendedData encoding=\"raw\">\n_");
        fwrite(app, 1, app_len, f);
        fprintf(f, "\n</AppendedData>\n");
    }
    fprintf(f, "</VTKFile>\n");
    fclose(f);
    free(app);
    free(d);
}

static void test_vti(void)
{
    const int64_t dims[3] = {NX, NY, NZ};
    const char *formats[] = {"ascii", "binary", "appended", "zappended"};
    for (int i = 0; i < 4; i++) {
        char name[64];
        snprintf(name, sizeof name, "comp-%s.vti", formats[i]);
        write_vti(name, 3, formats[i], 1, 0);
        check_file(name, UMBRA_FLOAT32, 3, 1, 0, dims);
        snprintf(name, sizeof name, "comp-%s-pieces.vti", formats[i]);
        write_vti(name, 2, formats[i], 3, 0);
        check_file(name, UMBRA_FLOAT32, 2, 1, 0, dims);
    }
    /* Without --component the active one-component Scalars load as before;
     * with it, the array of components. */
    write_vti("comp.vti", 3, "appended", 1, 1);
    umbra_volume *v = load(tmp_path("comp.vti"), 0, 0);
    CHECK(v && v->min == 1 && v->max == 1, "comp.vti: the active Scalars 's' without --component");
    umbra_volume_free(v);
    v = load(tmp_path("comp.vti"), 1, 2);
    CHECK(v && umbra_volume_get(v, 1, 2, 1) == value(2, 1 + 2 * NX + NX * NY), "comp.vti: --component 2 reads 'v'");
    umbra_volume_free(v);
}

/* ----------------------------------------------------------------- NIfTI */

/* A NIfTI through niftilib: datatype dt, a 5th dimension of dim5
 * components (planar) or RGB voxels (interleaved), scl_slope/inter. */
static void write_nifti(const char *name, int dt, int dim5, double slope, double inter)
{
    int64_t dims[8] = {dim5 > 1 ? 5 : 3, NX, NY, NZ, 1, dim5, 1, 1};
    nifti_image *nim = nifti_make_new_nim(dims, dt, 1);
    if (dim5 > 1) nim->intent_code = NIFTI_INTENT_VECTOR;
    nim->scl_slope = (float)slope;
    nim->scl_inter = (float)inter;
    nim->qform_code = nim->sform_code = 0;
    const int ncomp = dt == DT_RGB24 ? 3 : dt == DT_RGBA32 ? 4 : dim5;
    umbra_type t = dt == DT_INT16 ? UMBRA_INT16 : dt == DT_FLOAT32 ? UMBRA_FLOAT32 : UMBRA_UINT8;
    size_t len;
    unsigned char *d = components(t, ncomp, N, dim5 > 1, 0, &len);
    memcpy(nim->data, d, len);
    free(d);
    nifti_set_filenames(nim, tmp_path(name), 0, 1);
    nifti_image_write(nim);
    nifti_image_free(nim);
}

static void test_nifti(void)
{
    nifti_set_debug_level(0);
    const int64_t dims[3] = {NX, NY, NZ};
    write_nifti("vec.nii", DT_FLOAT32, 3, 0, 0);
    check_file("vec.nii", UMBRA_FLOAT32, 3, 1, 0, dims);
    write_nifti("vec16.nii.gz", DT_INT16, 2, 0, 0);
    check_file("vec16.nii.gz", UMBRA_INT16, 2, 1, 0, dims);
    /* scl_slope applies to every component before the magnitude. */
    write_nifti("scaled.nii", DT_INT16, 3, 2, -1);
    check_file("scaled.nii", UMBRA_FLOAT32, 3, 2, -1, dims);
    /* Two time points of three components: the first time point's. */
    {
        int64_t nd[8] = {5, NX, NY, NZ, 2, 3, 1, 1};
        nifti_image *nim = nifti_make_new_nim(nd, DT_INT16, 1);
        nim->qform_code = nim->sform_code = 0;
        int16_t *d = nim->data;
        for (int u = 0; u < 3; u++)
            for (int t = 0; t < 2; t++)
                for (int64_t i = 0; i < N; i++) d[(u * 2 + t) * N + i] = (int16_t)(t ? -1 : value(u, i));
        nifti_set_filenames(nim, tmp_path("timed.nii"), 0, 1);
        nifti_image_write(nim);
        nifti_image_free(nim);
        check_file("timed.nii", UMBRA_INT16, 3, 1, 0, dims);
    }
    write_nifti("rgb.nii", DT_RGB24, 1, 0, 0);
    check_file("rgb.nii", UMBRA_UINT8, 3, 1, 0, dims);
    write_nifti("rgba.nii.gz", DT_RGBA32, 1, 0, 0);
    check_file("rgba.nii.gz", UMBRA_UINT8, 4, 1, 0, dims);
}

/* ------------------------------------------------------------------ TIFF */

/* NZ pages of NX x NY pixels of spp samples of type t: chunky or separate
 * planes, in strips of 3 rows or in 16 x 16 tiles. */
static void write_tiff(const char *name, umbra_type t, int spp, int separate, int tiled)
{
    TIFF *tf = TIFFOpen(tmp_path(name), "w");
    const size_t s = umbra_type_size(t);
    size_t len;
    unsigned char *d = components(t, spp, N, 0, 0, &len);
    for (int z = 0; z < NZ; z++) {
        TIFFSetField(tf, TIFFTAG_IMAGEWIDTH, (uint32_t)NX);
        TIFFSetField(tf, TIFFTAG_IMAGELENGTH, (uint32_t)NY);
        TIFFSetField(tf, TIFFTAG_SAMPLESPERPIXEL, (uint16_t)spp);
        TIFFSetField(tf, TIFFTAG_BITSPERSAMPLE, (uint16_t)(8 * s));
        TIFFSetField(tf, TIFFTAG_SAMPLEFORMAT, (uint16_t)(t == UMBRA_FLOAT32 ? SAMPLEFORMAT_IEEEFP : SAMPLEFORMAT_UINT));
        TIFFSetField(tf, TIFFTAG_PLANARCONFIG, (uint16_t)(separate ? PLANARCONFIG_SEPARATE : PLANARCONFIG_CONTIG));
        TIFFSetField(tf, TIFFTAG_PHOTOMETRIC, (uint16_t)PHOTOMETRIC_MINISBLACK);
        uint16_t extra[8] = {0};
        TIFFSetField(tf, TIFFTAG_EXTRASAMPLES, (uint16_t)(spp - 1), extra);
        TIFFSetField(tf, TIFFTAG_COMPRESSION, (uint16_t)(z == 1 ? COMPRESSION_ADOBE_DEFLATE : COMPRESSION_NONE));
        const unsigned char *page = d + (size_t)z * NX * NY * spp * s;
        /* One plane per sample, or the pixels as they are. */
        const int planes = separate ? spp : 1;
        const size_t px = separate ? s : s * (size_t)spp;
        unsigned char *plane = malloc((size_t)NX * NY * px);
        if (tiled) {
            TIFFSetField(tf, TIFFTAG_TILEWIDTH, (uint32_t)16);
            TIFFSetField(tf, TIFFTAG_TILELENGTH, (uint32_t)16);
        } else {
            TIFFSetField(tf, TIFFTAG_ROWSPERSTRIP, (uint32_t)3);
        }
        for (int k = 0; k < planes; k++) {
            for (int i = 0; i < NX * NY; i++)
                memcpy(plane + (size_t)i * px, page + ((size_t)i * spp + (separate ? (size_t)k : 0)) * s, px);
            if (tiled) {
                unsigned char *tile = calloc(16 * 16, px);
                for (int y = 0; y < NY; y++) memcpy(tile + (size_t)y * 16 * px, plane + (size_t)y * NX * px, NX * px);
                TIFFWriteTile(tf, tile, 0, 0, 0, (uint16_t)k);
                free(tile);
            } else {
                const uint32_t nstrips = (NY + 2) / 3;
                for (uint32_t st = 0; st < nstrips; st++) {
                    const int rows = NY - 3 * (int)st < 3 ? NY - 3 * (int)st : 3;
                    TIFFWriteEncodedStrip(tf, (uint32_t)k * nstrips + st, plane + (size_t)st * 3 * NX * px,
                                          (tmsize_t)((size_t)rows * NX * px));
                }
            }
        }
        free(plane);
        TIFFWriteDirectory(tf);
    }
    TIFFClose(tf);
    free(d);
}

static void test_tiff(void)
{
    TIFFSetWarningHandler(NULL);
    const int64_t dims[3] = {NX, NY, NZ};
    write_tiff("chunky.tif", UMBRA_UINT16, 3, 0, 0);
    check_file("chunky.tif", UMBRA_UINT16, 3, 1, 0, dims);
    write_tiff("separate.tif", UMBRA_UINT8, 4, 1, 0);
    check_file("separate.tif", UMBRA_UINT8, 4, 1, 0, dims);
    write_tiff("tiled.tif", UMBRA_FLOAT32, 2, 0, 1);
    check_file("tiled.tif", UMBRA_FLOAT32, 2, 1, 0, dims);
    write_tiff("tiled-separate.tif", UMBRA_UINT8, 3, 1, 1);
    check_file("tiled-separate.tif", UMBRA_UINT8, 3, 1, 0, dims);
}

/* ------------------------------------------------------------ --rgba, CLI */

enum { C = 24, CN = C * C * C };

/* An RGBA ball: colour by position, alpha falling off from the centre. */
static void rgba_at(int64_t i, unsigned char out[4])
{
    const int x = (int)(i % C), y = (int)(i / C % C), z = (int)(i / (C * C));
    const double r = sqrt((x - 11.5) * (x - 11.5) + (y - 11.5) * (y - 11.5) + (z - 11.5) * (z - 11.5));
    out[0] = (unsigned char)(x * 255 / (C - 1));
    out[1] = (unsigned char)(y * 255 / (C - 1));
    out[2] = (unsigned char)(255 - z * 255 / (C - 1));
    out[3] = (unsigned char)(r < 10 ? 255 - r * 20 : 0);
}

static int files_equal(const char *a, const char *b)
{
    size_t la = 0, lb = 0;
    char *x = read_whole(a, &la), *y = read_whole(b, &lb);
    int eq = x && y && la == lb && la > 100 && !memcmp(x, y, la);
    free(x);
    free(y);
    return eq;
}

static void test_rgba_cli(void)
{
    static unsigned char d[CN * 4];
    for (int64_t i = 0; i < CN; i++) rgba_at(i, d + 4 * i);
    char head[512];
    snprintf(head, sizeof head, "# vtk DataFile Version 3.0\nrgba\nBINARY\nDATASET STRUCTURED_POINTS\n"
             "DIMENSIONS %d %d %d\nSPACING 1 1 1\nORIGIN 0 0 0\nPOINT_DATA %d\nSCALARS c unsigned_char 4\n"
             "LOOKUP_TABLE default\n", C, C, C, CN);
    write_parts("ball.vtk", head, d, sizeof d);
    snprintf(head, sizeof head, "NRRD0004\ntype: uchar\ndimension: 4\nsizes: 4 %d %d %d\nkinds: RGBA-color domain "
             "domain domain\nencoding: raw\n\n", C, C, C);
    write_parts("ball.nrrd", head, d, sizeof d);
    /* The same colours as a TIFF stack (chunky) and a NIfTI RGBA32. */
    TIFF *tf = TIFFOpen(tmp_path("ball.tif"), "w");
    for (int z = 0; z < C; z++) {
        TIFFSetField(tf, TIFFTAG_IMAGEWIDTH, (uint32_t)C);
        TIFFSetField(tf, TIFFTAG_IMAGELENGTH, (uint32_t)C);
        TIFFSetField(tf, TIFFTAG_SAMPLESPERPIXEL, (uint16_t)4);
        TIFFSetField(tf, TIFFTAG_BITSPERSAMPLE, (uint16_t)8);
        TIFFSetField(tf, TIFFTAG_PLANARCONFIG, (uint16_t)PLANARCONFIG_CONTIG);
        TIFFSetField(tf, TIFFTAG_PHOTOMETRIC, (uint16_t)PHOTOMETRIC_RGB);
        uint16_t extra[1] = {EXTRASAMPLE_UNASSALPHA};
        TIFFSetField(tf, TIFFTAG_EXTRASAMPLES, (uint16_t)1, extra);
        TIFFSetField(tf, TIFFTAG_ROWSPERSTRIP, (uint32_t)C);
        TIFFWriteEncodedStrip(tf, 0, d + (size_t)z * C * C * 4, (tmsize_t)C * C * 4);
        TIFFWriteDirectory(tf);
    }
    TIFFClose(tf);
    int64_t nd[8] = {3, C, C, C, 1, 1, 1, 1};
    nifti_image *nim = nifti_make_new_nim(nd, DT_RGBA32, 1);
    nim->qform_code = nim->sform_code = 0;
    memcpy(nim->data, d, sizeof d);
    nifti_set_filenames(nim, tmp_path("ball.nii"), 0, 1);
    nifti_image_write(nim);
    nifti_image_free(nim);
    const char *inputs[] = {"ball.vtk", "ball.nrrd", "ball.tif", "ball.nii"};
    const char *opts[] = {"", "--tf gray", "--shadows halfangle"};
    for (int o = 0; o < 3; o++)
        for (int f = 0; f < 4; f++) {
            char cmd[2048], png[64];
            snprintf(png, sizeof png, "%s-%d.png", inputs[f], o);
            snprintf(cmd, sizeof cmd, "'%s' render '%s' --rgba %s --size 96x96 --view 30,20 -o '%s' --quiet",
                     UMBRA_TOOL, tmp_path(inputs[f]), opts[o], tmp_path(png));
            CHECK(system(cmd) == 0, "%s", cmd);
            if (f == 0) continue;
            char ref[64];
            snprintf(ref, sizeof ref, "ball.vtk-%d.png", o);
            CHECK(files_equal(tmp_path(png), tmp_path(ref)), "--rgba %s: %s equals %s byte for byte", opts[o], png,
                  ref);
        }
    /* The refusal names the file through the shared message. */
    char cmd[2048];
    snprintf(cmd, sizeof cmd, "'%s' render '%s' -o '%s' --quiet 2>'%s'", UMBRA_TOOL, tmp_path("ball.nrrd"),
             tmp_path("x.png"), tmp_path("err.txt"));
    int rc = system(cmd);
    char *err = read_whole(tmp_path("err.txt"), NULL);
    CHECK(rc != 0 && err && strstr(err, "has 4 components; choose one with --component") && strstr(err, "ball.nrrd"),
          "render without --component or --rgba: %s", err ? err : "(none)");
    free(err);
}

/* The carotid's velocity (VTK legacy VECTORS) written as a NRRD vector
 * axis and as a NIfTI 5th dimension: every component and the magnitude
 * read from them equal the VTK reader's, value for value. */
static void test_carotid(void)
{
    const char *path = UMBRA_SHARED_DATA "/carotid/carotid.vtk";
    if (access(path, R_OK)) { printf("carotid: not found, skipped\n"); return; }
    umbra_volume *c[3];
    for (int k = 0; k < 3; k++) c[k] = load(path, 1, k);
    if (!c[0] || !c[1] || !c[2]) { CHECK(0, "carotid's vectors load: %s", umbra_error()); return; }
    const int64_t *d = c[0]->dims, n = d[0] * d[1] * d[2];
    float *tuples = malloc((size_t)n * 12), *planes = malloc((size_t)n * 12);
    for (int64_t i = 0; i < n; i++)
        for (int k = 0; k < 3; k++) tuples[3 * i + k] = planes[k * n + i] = ((const float *)c[k]->data)[i];
    char head[256];
    snprintf(head, sizeof head, "NRRD0004\ntype: float\ndimension: 4\nsizes: 3 %lld %lld %lld\nkinds: vector "
             "domain domain domain\nencoding: raw\nendian: little\n\n", (long long)d[0], (long long)d[1],
             (long long)d[2]);
    write_parts("carotid.nrrd", head, tuples, (size_t)n * 12);
    int64_t nd[8] = {5, d[0], d[1], d[2], 1, 3, 1, 1};
    nifti_image *nim = nifti_make_new_nim(nd, DT_FLOAT32, 0);
    nim->data = planes;
    nim->qform_code = nim->sform_code = 0;
    nifti_set_filenames(nim, tmp_path("carotid.nii.gz"), 0, 1);
    nifti_image_write(nim);
    nim->data = NULL;
    nifti_image_free(nim);
    umbra_volume *m = load(path, 1, UMBRA_COMPONENT_MAGNITUDE);
    const char *copies[] = {"carotid.nrrd", "carotid.nii.gz"};
    for (int f = 0; f < 2; f++)
        for (int k = -1; k < 3; k++) {
            umbra_volume *v = load(tmp_path(copies[f]), 1, k < 0 ? UMBRA_COMPONENT_MAGNITUDE : k);
            const umbra_volume *want = k < 0 ? m : c[k];
            CHECK(v && want && v->dims[0] == d[0] && v->dims[1] == d[1] && v->dims[2] == d[2] &&
                      !memcmp(v->data, want->data, (size_t)n * 4),
                  "%s component %d equals carotid.vtk's: %s", copies[f], k, v ? "values differ" : umbra_error());
            umbra_volume_free(v);
        }
    umbra_volume_free(m);
    for (int k = 0; k < 3; k++) umbra_volume_free(c[k]);
    free(tuples);
    free(planes);
}

int main(void)
{
    snprintf(tmpdir, sizeof tmpdir, "/tmp/umbra-compfmt-XXXXXX");
    if (!mkdtemp(tmpdir)) { perror("mkdtemp"); return 2; }
    test_nrrd();
    test_vti();
    test_nifti();
    test_tiff();
    test_box();
    test_rgba_cli();
    test_carotid();
    if (!check_failures && !getenv("KEEP")) remove_tree(tmpdir);
    else printf("files kept in %s\n", tmpdir);
    return check_finish("test_components_formats");
}
