/* nifti.c -- NIfTI-1 and NIfTI-2 (.nii, .nii.gz, .hdr/.img pairs; also
 * ANALYZE 7.5 .hdr/.img) through niftilib (libnifti2).
 *
 * niftilib detects the version and the byte order (a big-endian file is
 * swapped on reading), and skips the header extensions by vox_offset.
 * Before it allocates anything, the raw header is read on its own and its
 * dims, type and data offset are checked here.
 *
 * Values: scl_slope/scl_inter are applied. When slope is 0 (NIfTI's "not
 * set") or slope is 1 and inter is 0, the data keep their native type;
 * otherwise the volume is converted to float32 as slope*v + inter.
 *
 * Geometry: spacing is |pixdim[1..3]| (0 becomes 1, with a warning). The
 * index-to-world matrix is the sform when sform_code > 0, else the qform
 * when qform_code > 0 (its columns normalised into directions, its
 * translation the origin), else identity with origin 0. NIfTI's world is
 * RAS+ (x to the right, y anterior, z superior): the matrix is converted
 * to LPS (um_io_set_space); without either form the volume has no space.
 * A 4D file gives its first volume (with a warning).
 *
 * Components (read as the load options choose, --component N or
 * magnitude): DT_RGB24 / DT_RGBA32 voxels (3 or 4 interleaved uint8), or a
 * 5th dimension (dim[0] >= 5, dim[5] > 1: NIfTI's vectors, intent 1007 or
 * any other), stored as one 3D block per component. */
#include "base/error.h"
#include "base/mem.h"
#include "base/files.h"
#include "io/io.h"
#include "umbra.h"

#include <stdio.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>

#include <nifti2_io.h>
#include <zlib.h>

/* The type of a datatype's values and how many make a voxel (the RGB
 * datatypes: 3 or 4 interleaved uint8 components). */
static int type_from_nifti(int dt, umbra_type *t, int *per_voxel)
{
    *per_voxel = 1;
    switch (dt) {
    case DT_RGB24: *t = UMBRA_UINT8; *per_voxel = 3; return 0;
    case DT_RGBA32: *t = UMBRA_UINT8; *per_voxel = 4; return 0;
    case DT_UINT8: *t = UMBRA_UINT8; return 0;
    case DT_INT8: *t = UMBRA_INT8; return 0;
    case DT_UINT16: *t = UMBRA_UINT16; return 0;
    case DT_INT16: *t = UMBRA_INT16; return 0;
    case DT_UINT32: *t = UMBRA_UINT32; return 0;
    case DT_INT32: *t = UMBRA_INT32; return 0;
    case DT_FLOAT32: *t = UMBRA_FLOAT32; return 0;
    case DT_FLOAT64: *t = UMBRA_FLOAT64; return 0;
    default: return -1;
    }
}

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && !strcasecmp(s + n - m, suffix);
}

static uint64_t get_u(const unsigned char *p, int size, int swap)
{
    uint64_t v = 0;
    for (int i = 0; i < size; i++) v |= (uint64_t)p[swap ? size - 1 - i : i] << (8 * i);
    return v;
}

static int16_t get16(const unsigned char *p, int swap) { return (int16_t)(uint16_t)get_u(p, 2, swap); }
static int32_t get32(const unsigned char *p, int swap) { return (int32_t)(uint32_t)get_u(p, 4, swap); }
static int64_t get64(const unsigned char *p, int swap) { return (int64_t)get_u(p, 8, swap); }
static float getf(const unsigned char *p, int swap) { uint32_t u = (uint32_t)get_u(p, 4, swap); float f; memcpy(&f, &u, 4); return f; }

static int exists(const char *path)
{
    struct stat st;
    return stat(path, &st) == 0;
}

/* The header file of path: path itself, or for an .img (.img.gz) the
 * .hdr (.hdr.gz) beside it. malloc'd. */
static char *header_name(const char *path)
{
    size_t n = strlen(path);
    char *h = malloc(n + 4);
    if (!h) return NULL;
    memcpy(h, path, n + 1);
    char *ext = ends_with(h, ".img.gz") ? h + n - 7 : ends_with(h, ".img") ? h + n - 4 : NULL;
    if (ext) {
        memcpy(ext, ext[1] == 'I' ? ".HDR" : ".hdr", 4);
        if (ends_with(path, ".gz")) {
            /* foo.img.gz may go with foo.hdr.gz or foo.hdr (probed with
             * stat, which does not block on a FIFO as opening it would) */
            if (!exists(h)) ext[4] = '\0';
        }
    }
    return h;
}

/* Check the raw header (read here, both byte orders, plain or gzip) before
 * niftilib builds an image from it: niftilib prints its own complaints
 * about bad headers, and trusts the sizes it finds. */
/* The components of a voxel: the RGB datatypes' interleaved values, or
 * the 5th dimension's planar 3D blocks (intent vector, or any). */
typedef struct {
    int64_t ncomp;
    int planar;
    char what[64];
} nifti_components;

static int check_header(const char *path, int64_t dims[3], int64_t *volumes, umbra_type *type,
                        nifti_components *comp)
{
    char *hname = header_name(path);
    if (!hname) return umbra_error_set("out of memory");
    unsigned char h[544];
    memset(h, 0, sizeof h);
    int got = -1;
    /* Only a regular file is opened (a FIFO would block gzopen). */
    struct stat st;
    if (stat(hname, &st) == 0 && !S_ISREG(st.st_mode)) {
        int rc = um_file_size(hname) < 0 ? -1 : umbra_error_set("'%s' is not a regular file", hname);
        if (strcmp(hname, path)) um_io_blame(path);
        free(hname);
        return rc;
    }
    gzFile gz = gzopen(hname, "rb");
    if (gz) {
        got = gzread(gz, h, sizeof h);
        gzclose(gz);
    }
    int single = ends_with(hname, ".nii") || ends_with(hname, ".nii.gz");
    if (got < 0) {
        int rc = umbra_error_set("'%s': cannot read its header '%s'", path, hname);
        free(hname);
        return rc;
    }
    int swap, v2;
    int32_t sz = get32(h, 0);
    if (sz == 348 || sz == 540) swap = 0;
    else if (get32(h, 1) == 348 || get32(h, 1) == 540) swap = 1;
    else {
        int rc = umbra_error_set("'%s' is not a NIfTI or ANALYZE file (the header's first word is %d, not 348 or 540)",
                                 hname, (int)sz);
        free(hname);
        return rc;
    }
    v2 = get32(h, swap) == 540;
    if (got < (v2 ? 540 : 348)) {
        int rc = umbra_error_set("'%s' is truncated: its header has %d of %d bytes", hname, got, v2 ? 540 : 348);
        free(hname);
        return rc;
    }
    int64_t dim[8];
    int datatype;
    double vox_offset;
    int magic_ok;
    if (v2) {
        for (int i = 0; i < 8; i++) dim[i] = get64(h + 16 + 8 * i, swap);
        datatype = get16(h + 12, swap);
        vox_offset = (double)get64(h + 168, swap);
        magic_ok = !memcmp(h + 4, "n+2", 4) || !memcmp(h + 4, "ni2", 4);
    } else {
        for (int i = 0; i < 8; i++) dim[i] = get16(h + 40 + 2 * i, swap);
        datatype = get16(h + 70, swap);
        vox_offset = getf(h + 108, swap);
        magic_ok = 1;           /* no NIfTI magic: ANALYZE 7.5 */
    }
    free(hname);
    if (!magic_ok) return umbra_error_set("'%s': a NIfTI-2 header without the NIfTI-2 magic", path);
    if (dim[0] < 1 || dim[0] > 7)
        return umbra_error_set("'%s': the header's dim[0] is %lld; it must be 1 to 7", path, (long long)dim[0]);
    for (int i = 1; i <= dim[0]; i++)
        if (dim[i] < 1 || dim[i] > ((int64_t)1 << 40))
            return umbra_error_set("'%s': the header's dim[%d] is %lld", path, i, (long long)dim[i]);
    for (int a = 0; a < 3; a++) dims[a] = a + 1 <= dim[0] ? dim[a + 1] : 1;
    int per_voxel;
    if (type_from_nifti(datatype, type, &per_voxel))
        return umbra_error_set("'%s' has NIfTI datatype %d (%s), which umbra does not hold (it reads 8/16/32-bit "
                               "integers, 32/64-bit floats, RGB24 and RGBA32)",
                               path, datatype, nifti_datatype_string(datatype));
    memset(comp, 0, sizeof *comp);
    comp->ncomp = per_voxel;
    if (per_voxel > 1) snprintf(comp->what, sizeof comp->what, "each %s voxel", nifti_datatype_string(datatype));
    if (dim[0] >= 5 && dim[5] > 1) {
        if (per_voxel > 1)
            return umbra_error_set("'%s': %s voxels with a 5th dimension of %lld: umbra reads one kind of "
                                   "components", path, nifti_datatype_string(datatype), (long long)dim[5]);
        comp->ncomp = dim[5];
        comp->planar = 1;
        snprintf(comp->what, sizeof comp->what, "its 5th dimension (dim[5])");
    }
    /* Volumes beyond the first (dim[4], dim[6], dim[7]; dim[5] too when
     * it is 1) are skipped. */
    uint64_t vols = 1;
    for (int i = 4; i <= dim[0]; i++)
        if ((i != 5 || !comp->planar) && (!um_mul_u64(vols, (uint64_t)dim[i], &vols) || vols > ((uint64_t)1 << 40)))
            return umbra_error_set("'%s': the header's dimensions are absurdly large", path);
    *volumes = (int64_t)vols;
    /* One 3D volume's bytes, every component of it, and all the data. */
    int64_t bytes = um_io_tuple_bytes(path, dims, *type, per_voxel);
    if (bytes < 0) return -1;
    uint64_t all;
    if (!um_mul_u64((uint64_t)bytes, vols, &all) || (comp->planar && !um_mul_u64(all, (uint64_t)comp->ncomp, &all)) ||
        all > (uint64_t)INT64_MAX / 2)
        return umbra_error_set("'%s': the header's dimensions are absurdly large", path);
    /* The planar components of the first volume reach to the start of the
     * last one's block plus one block. */
    const uint64_t first = comp->planar ? (uint64_t)bytes * ((uint64_t)(comp->ncomp - 1) * (uint64_t)dim[4] + 1)
                                        : (uint64_t)bytes;
    if (!single) vox_offset = vox_offset > 0 ? vox_offset : 0;
    else if (vox_offset < (v2 ? 544 : 352)) vox_offset = v2 ? 544 : 352;      /* as niftilib does */
    if (!(vox_offset >= 0) || vox_offset > 9e15 || vox_offset != floor(vox_offset))
        return umbra_error_set("'%s': vox_offset %g is not a valid byte offset", path, vox_offset);
    /* The data file must hold vox_offset + the data (a gzipped one can
     * inflate by at most ~1032:1, zlib's limit). */
    char *iname = NULL;
    if (single) iname = strdup(path);
    else {
        /* The image beside the header: .img, .img.gz, or as given. */
        const char *cands[] = {".img", ".img.gz", ".IMG"};
        char *hn = header_name(path);
        if (!hn) return umbra_error_set("out of memory");
        size_t n = strlen(hn);
        size_t base = ends_with(hn, ".hdr.gz") ? n - 7 : n - 4;
        for (size_t k = 0; k < sizeof cands / sizeof cands[0] && !iname; k++) {
            char *c = malloc(base + 8);
            if (!c) break;
            memcpy(c, hn, base);
            strcpy(c + base, cands[k]);
            if (exists(c)) iname = c;
            else free(c);
        }
        if (!iname) {
            int rc = umbra_error_set("'%s': its image file (%.*s.img) is missing", path, (int)base, hn);
            free(hn);
            return rc;
        }
        free(hn);
    }
    if (!iname) return umbra_error_set("out of memory");
    int64_t fsize = single ? um_file_size(iname) : um_io_data_file_size(path, iname);
    int rc = 0;
    if (fsize < 0) rc = -1;
    else if (!ends_with(iname, ".gz") && vox_offset + (double)all > (double)fsize)
        rc = umbra_error_set("'%s' is truncated: the header gives %lld bytes of data at byte %.0f, but '%s' has %lld bytes",
                             path, (long long)all, vox_offset, iname, (long long)fsize);
    else if (ends_with(iname, ".gz") && vox_offset + (double)all > 1100.0 * (double)fsize + 65536)
        rc = umbra_error_set("'%s': the header gives %lld bytes of data at byte %.0f, more than the compressed '%s' can hold",
                             path, (long long)all, vox_offset, iname);
    else if (ends_with(iname, ".gz") && !(comp->ncomp == 1 && um_io_box_pending() && !um_io_box_pending()->done)) {
        /* (A box of scalar data is inflated by um_io_inflate_box, which
         * says itself when the stream is short or corrupt.)
         * niftilib prints its own complaint when a gzip stream is corrupt
         * or short: inflate the first volume's bytes once here first (into
         * a scratch buffer) to find out. */
        uint64_t need = (uint64_t)vox_offset + first, have = 0;
        gzFile g = gzopen(iname, "rb");
        unsigned char *scratch = malloc(1 << 18);
        int n = 0;
        if (g && scratch) {
            gzbuffer(g, 1 << 17);
            while (have < need) {
                uint64_t want = need - have < (1u << 18) ? need - have : (1u << 18);
                n = gzread(g, scratch, (unsigned)want);
                if (n <= 0) break;
                have += (uint64_t)n;
            }
        }
        if (!g || !scratch) rc = umbra_error_set("cannot read '%s'", iname);
        else if (have < need)
            rc = umbra_error_set("'%s' is %s: its compressed data end after %llu of the %llu bytes the header gives",
                                 iname, n < 0 ? "corrupt" : "truncated", (unsigned long long)have, (unsigned long long)need);
        free(scratch);
        if (g) gzclose(g);
    }
    free(iname);
    return rc;
}

/* The pending box's rows of an uncompressed image (um_io_read_volume). */
static umbra_volume *read_box(const char *path, const nifti_image *nim, const int64_t dims[3], umbra_type type,
                              int64_t bytes)
{
    const int64_t size = um_file_size(nim->iname);
    if (size < 0) return NULL;
    if (size < (int64_t)nim->iname_offset + bytes) {
        umbra_error_set("'%s' is truncated or unreadable: the header gives %lld bytes of voxel data, but fewer are "
                        "there", path, (long long)bytes);
        return NULL;
    }
    FILE *f = um_open_regular(nim->iname);
    if (!f) return NULL;
    umbra_volume *vol = um_io_read_volume(f, nim->iname, (int64_t)nim->iname_offset, dims, type,
                                          umbra_type_size(type) > 1 && nim->byteorder == 2);   /* MSB_FIRST (niftilib keeps it private) */
    fclose(f);
    return vol;
}

/* The pending box's rows of a gzipped image. */
static umbra_volume *read_gz_box(const nifti_image *nim, const int64_t dims[3], umbra_type type)
{
    FILE *f = um_open_regular(nim->iname);
    if (!f) return NULL;
    /* gzread, which niftilib reads through, takes one member after another,
     * and reads a file that is not gzip (named .gz all the same) as it is. */
    unsigned char magic[2] = {0, 0};
    const int gz = fread(magic, 1, 2, f) == 2 && magic[0] == 0x1f && magic[1] == 0x8b;
    const int big = umbra_type_size(type) > 1 && nim->byteorder == 2;     /* MSB_FIRST */
    umbra_volume *vol = gz ? um_io_inflate_box(f, nim->iname, 0, -1, (int64_t)nim->iname_offset, dims, type, big, 1)
                           : um_io_read_volume(f, nim->iname, (int64_t)nim->iname_offset, dims, type, big);
    fclose(f);
    return vol;
}

/* The first 3D volume's components (bytes in all), read by niftilib into
 * a buffer it allocates, then reduced as the options ask: interleaved RGB
 * values as they are (NIfTI scales no RGB data), a 5th dimension's blocks
 * rescaled to float32 first when scl_slope asks (as a scalar volume is). */
static umbra_volume *read_components(const char *path, nifti_image *nim, const int64_t dims[3], umbra_type type,
                                     const nifti_components *comp, int64_t bytes, const umbra_load_options *opt)
{
    /* One component of planar data is a 3D block of its own: read it alone. */
    const int one = comp->planar && opt->component >= 0;
    if (one) bytes /= comp->ncomp;
    char need[4200];
    snprintf(need, sizeof need, "'%s' (%lld x %lld x %lld %s tuples of %lld)", path, (long long)dims[0],
             (long long)dims[1], (long long)dims[2], umbra_type_name(type), (long long)comp->ncomp);
    if (um_check_alloc((uint64_t)bytes, need)) return NULL;
    int64_t pick[8] = {0, -1, -1, -1, 0, comp->planar ? (one ? opt->component : -1) : 0, 0, 0};
    void *data = NULL;
    int64_t got = nifti_read_collapsed_image(nim, pick, &data);
    if (got != bytes || !data) {
        if (got >= 0) free(data);
        umbra_error_set("'%s' is truncated or unreadable: the header gives %lld bytes of voxel data, %s", path,
                        (long long)bytes, got < 0 ? "which could not be read (is the image file missing?)"
                                                  : "but fewer are there");
        return NULL;
    }
    if (!comp->planar) {
        umbra_volume *vol = um_io_component_volume(path, data, type, comp->ncomp, dims, 0, opt);
        free(data);
        return vol;
    }
    double slope = nim->scl_slope, inter = nim->scl_inter;
    if (!isfinite(slope)) slope = 0;
    if (!isfinite(inter)) inter = 0;
    const int scaled = slope != 0 && !(slope == 1 && inter == 0);
    if (one) {
        /* The block is the volume (niftilib's malloc'd buffer, as in the
         * scalar read), rescaled as a scalar volume is. */
        umbra_volume *vol = umbra_volume_new(type, (const int64_t[3]){1, 1, 1});
        if (!vol) { free(data); um_error_prefix(path); return NULL; }
        free(vol->data);
        vol->data = data;
        memcpy(vol->dims, dims, sizeof vol->dims);
        return scaled ? um_io_rescale_float(vol, slope, inter, path) : vol;
    }
    if (scaled) {
        /* All the blocks as one volume of ncomp slices' worth, rescaled. */
        const int64_t all[3] = {dims[0], dims[1], dims[2] * comp->ncomp};
        umbra_volume *raw = umbra_volume_new(type, (const int64_t[3]){1, 1, 1});
        if (!raw) { free(data); um_error_prefix(path); return NULL; }
        free(raw->data);
        raw->data = data;
        memcpy(raw->dims, all, sizeof all);
        umbra_volume *f = um_io_rescale_float(raw, slope, inter, path);
        if (!f) return NULL;
        umbra_volume *vol = um_io_component_planes(path, f->data, UMBRA_FLOAT32, comp->ncomp, dims, 0, opt);
        umbra_volume_free(f);
        return vol;
    }
    umbra_volume *vol = um_io_component_planes(path, data, type, comp->ncomp, dims, 0, opt);
    free(data);
    return vol;
}

umbra_volume *um_read_nifti(const char *path, const umbra_load_options *opt)
{
    /* niftilib reports problems on stderr unless told not to; umbra writes
     * its own one-line message. */
    nifti_set_debug_level(0);
    if (um_file_size(path) < 0) return NULL;
    int64_t dims[3], volumes = 1;
    umbra_type type = UMBRA_UINT8;
    nifti_components comp;
    if (check_header(path, dims, &volumes, &type, &comp)) return NULL;
    if (um_io_component_check(path, comp.what, comp.ncomp, opt)) return NULL;

    nifti_image *nim = nifti_image_read(path, 0);
    if (!nim) {
        umbra_error_set("'%s' is not a readable NIfTI file (niftilib refused its header or extensions)", path);
        return NULL;
    }
    umbra_volume *vol = NULL;
    const int64_t per_voxel = comp.planar ? 1 : comp.ncomp;
    if (nim->nx != dims[0] || nim->ny != dims[1] || nim->nz != dims[2] ||
        nim->nbyper != (int)(umbra_type_size(type) * (size_t)per_voxel) || (comp.planar && nim->nu != comp.ncomp)) {
        umbra_error_set("'%s': niftilib and the header disagree about the dimensions", path);
        goto done;
    }
    int64_t bytes = um_io_volume_bytes(path, dims, type);
    um_io_box *box = um_io_box_pending();
    if (comp.ncomp > 1) {
        /* Components are read whole (umbra_volume_load_box cuts a box out). */
        if (!(vol = read_components(path, nim, dims, type, &comp, bytes * comp.ncomp, opt))) goto done;
    } else if (box && !box->done && nim->iname && !nifti_is_gzfile(nim->iname)) {
        /* For a box (umbra_volume_load_box): uncompressed data, the box's
         * rows only, from the image file at vox_offset. */
        if (!(vol = read_box(path, nim, dims, type, bytes))) goto done;
    } else if (box && !box->done && nim->iname) {
        /* For a box: gzipped data inflated as a stream from the file's
         * start (header and extensions first: vox_offset inflated bytes),
         * the box's rows kept (um_io_inflate_box). */
        if (!(vol = read_gz_box(nim, dims, type))) goto done;
    } else {
    vol = umbra_volume_new(type, dims);
    if (!vol) { um_error_prefix(path); goto done; }

    /* The first 3D volume, read (and byte-swapped) by niftilib into a
     * buffer it allocates (it frees the buffer itself when reading fails,
     * so it must not be ours); the volume then takes it over (both sides
     * use malloc/free). */
    int64_t pick[8] = {0, -1, -1, -1, 0, 0, 0, 0};
    void *data = NULL;
    int64_t got = nifti_read_collapsed_image(nim, pick, &data);
    if (got != bytes || !data) {
        if (got >= 0) free(data);
        umbra_error_set("'%s' is truncated or unreadable: the header gives %lld bytes of voxel data, %s",
                        path, (long long)bytes, got < 0 ? "which could not be read (is the image file missing?)" : "but fewer are there");
        umbra_volume_free(vol);
        vol = NULL;
        goto done;
    }
    free(vol->data);
    vol->data = data;
    }
    if (volumes > 1 && !opt->quiet)
        fprintf(stderr, "umbra: warning: '%s' holds %lld volumes (4D or more); reading the first\n",
                path, (long long)volumes);

    const double pix[3] = {nim->dx, nim->dy, nim->dz};
    int warned = 0;
    for (int a = 0; a < 3; a++) {
        double s = fabs(pix[a]);
        if (!(s > 0) || !isfinite(s)) {
            if (!warned && !opt->quiet && !opt->have_spacing)
                fprintf(stderr, "umbra: warning: '%s': pixdim[%d] is %g; using spacing 1\n", path, a + 1, pix[a]);
            warned = 1;
            s = 1;
        }
        vol->spacing[a] = s;
    }
    const nifti_dmat44 *m = nim->sform_code > 0 ? &nim->sto_xyz : nim->qform_code > 0 ? &nim->qto_xyz : NULL;
    if (m) {
        double dir[3][3];
        int finite = 1;
        for (int r = 0; r < 3; r++) {
            for (int c = 0; c < 3; c++) dir[r][c] = m->m[r][c];
            vol->origin[r] = m->m[r][3];
            finite &= isfinite(vol->origin[r]);
        }
        if (!finite) for (int r = 0; r < 3; r++) vol->origin[r] = 0;
        um_io_normalize_directions(dir);     /* identity if degenerate */
        memcpy(vol->directions, dir, sizeof dir);
        um_io_set_space(vol, "RAS", nim->sform_code > 0 ? "RAS (NIfTI sform)" : "RAS (NIfTI qform)");
    }

    double slope = nim->scl_slope, inter = nim->scl_inter;
    if (!isfinite(slope)) slope = 0;
    if (!isfinite(inter)) inter = 0;
    if (comp.ncomp == 1 && slope != 0 && !(slope == 1 && inter == 0)) vol = um_io_rescale_float(vol, slope, inter, path);
done:
    nifti_image_free(nim);
    return vol;
}
