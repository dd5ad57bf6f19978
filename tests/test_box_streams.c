/* test_box_streams.c -- a box of a compressed volume (umbra_volume_load_box,
 * as umbra-mpi loads a rank's brick) is inflated as a stream, only its
 * rows kept (src/io/inflate_box.c): for gzip NRRD (attached, detached,
 * several gzip members), MetaImage CompressedData (attached, detached),
 * NIfTI .nii.gz (little- and big-endian, rescaled, one not gzipped at
 * all) written here and for
 * the shared data's compressed MetaImage, NIfTI and VTI files (VTI: only
 * the zlib blocks that hold the box are inflated), every box --
 * the whole, the first and the last z slab, a one-voxel box at each
 * corner and inside, a box cut in x, y and z -- is read without the
 * whole (read_whole 0) and equals the whole load's part voxel by voxel;
 * a truncated or corrupt stream gives one message naming the file. */
#include "check.h"
#include "testfiles.h"
#include "umbra.h"

#include <stdint.h>
#include <zlib.h>

enum { NX = 37, NY = 23, NZ = 19, N = NX * NY * NZ };

/* Voxel values that differ along every axis and use both bytes. */
static uint16_t value(int64_t i) { return (uint16_t)((i * 2654435761u) >> 7); }

static unsigned char *voxels(int big, size_t *len)
{
    unsigned char *d = malloc(2 * N);
    for (int64_t i = 0; i < N; i++) {
        const uint16_t v = value(i);
        d[2 * i + !big] = (unsigned char)(v >> 8);
        d[2 * i + big] = (unsigned char)v;
    }
    *len = 2 * N;
    return d;
}

/* n bytes deflated as gzip (gzip 1) or zlib (gzip 0); malloc'd. */
static unsigned char *pack(const void *d, size_t n, int gzip, size_t *out_len)
{
    z_stream zs;
    memset(&zs, 0, sizeof zs);
    deflateInit2(&zs, 6, Z_DEFLATED, gzip ? 31 : 15, 8, Z_DEFAULT_STRATEGY);
    size_t cap = deflateBound(&zs, (uLong)n);
    unsigned char *out = malloc(cap);
    zs.next_in = (unsigned char *)d;
    zs.avail_in = (uInt)n;
    zs.next_out = out;
    zs.avail_out = (uInt)cap;
    deflate(&zs, Z_FINISH);
    *out_len = cap - zs.avail_out;
    deflateEnd(&zs);
    return out;
}

/* text (may be NULL) then d deflated: as one gzip member, as two (split
 * at byte `split`), or as a zlib stream. */
static void write_packed(const char *name, const char *text, const void *d, size_t n, int gzip, size_t split)
{
    FILE *f = fopen(tmp_path(name), "wb");
    if (text) fputs(text, f);
    size_t a_len, b_len;
    unsigned char *a = pack(d, split ? split : n, gzip, &a_len);
    fwrite(a, 1, a_len, f);
    free(a);
    if (split) {
        unsigned char *b = pack((const char *)d + split, n - split, gzip, &b_len);
        fwrite(b, 1, b_len, f);
        free(b);
    }
    fclose(f);
}

/* A NIfTI-1 header (348 bytes, 4 of extension flags) for NX x NY x NZ
 * int16 (datatype 4; uint16 is 512), big- or little-endian, then the voxels. */
static unsigned char *nifti_file(int big, float slope, float inter, size_t *len)
{
    size_t vlen;
    unsigned char *v = voxels(big, &vlen);
    unsigned char *f = calloc(1, 352 + vlen);
    memcpy(f + 352, v, vlen);
    free(v);
    /* Each field in the header's byte order. */
#define PUT16(off, x) do { uint16_t w_ = (uint16_t)(x); f[(off) + big] = (unsigned char)w_; f[(off) + !big] = (unsigned char)(w_ >> 8); } while (0)
#define PUT32(off, x) do { uint32_t w_ = (uint32_t)(x); for (int b_ = 0; b_ < 4; b_++) f[(off) + (big ? 3 - b_ : b_)] = (unsigned char)(w_ >> (8 * b_)); } while (0)
#define PUTF(off, x) do { float fl_ = (x); uint32_t u_; memcpy(&u_, &fl_, 4); PUT32(off, u_); } while (0)
    PUT32(0, 348);
    PUT16(40, 3); PUT16(42, NX); PUT16(44, NY); PUT16(46, NZ); PUT16(48, 1); PUT16(50, 1); PUT16(52, 1); PUT16(54, 1);
    PUT16(70, 512); PUT16(72, 16);
    PUTF(76, 1); PUTF(80, 0.5f); PUTF(84, 0.75f); PUTF(88, 2.0f);
    PUTF(108, 352); PUTF(112, slope); PUTF(116, inter);
    memcpy(f + 344, "n+1", 4);
    *len = 352 + vlen;
    return f;
}

typedef struct { int64_t lo[3], hi[3]; } box;

static void pick(void *user, const int64_t dims[3], int64_t lo[3], int64_t hi[3])
{
    const box *b = user;
    /* Negative numbers count from the end (-1: the last voxel). */
    for (int a = 0; a < 3; a++) {
        lo[a] = b->lo[a] < 0 ? dims[a] + b->lo[a] : b->lo[a];
        hi[a] = b->hi[a] < 0 ? dims[a] + b->hi[a] : b->hi[a];
    }
}

static const box boxes[] = {
    {{0, 0, 0}, {-1, -1, -1}},          /* the whole */
    {{0, 0, 0}, {-1, -1, 0}},           /* the first z slab */
    {{0, 0, -1}, {-1, -1, -1}},         /* the last z slab */
    {{0, 0, 0}, {0, 0, 0}},             /* one voxel: the first */
    {{-1, -1, -1}, {-1, -1, -1}},       /* one voxel: the last */
    {{5, 7, 3}, {5, 7, 3}},             /* one voxel inside */
    {{3, 2, 4}, {-4, -3, -5}},          /* cut on every side */
    {{0, 4, 2}, {-1, 9, 2}},            /* full rows, part of a slab */
};

/* Every box of path equals the whole load's part, read without the whole. */
static void check_boxes(const char *path)
{
    umbra_load_options o;
    umbra_load_options_default(&o);
    o.quiet = 1;
    umbra_volume *w = umbra_volume_load(path, &o);
    CHECK(w != NULL, "'%s' loads whole: %s", path, umbra_error());
    if (!w) return;
    for (size_t k = 0; k < sizeof boxes / sizeof boxes[0]; k++) {
        int64_t lo[3], hi[3], whole[3];
        pick((void *)&boxes[k], w->dims, lo, hi);
        int read_whole = -1;
        umbra_volume *b = umbra_volume_load_box(path, &o, pick, (void *)&boxes[k], whole, &read_whole);
        CHECK(b && read_whole == 0 && b->type == w->type && whole[0] == w->dims[0] && whole[1] == w->dims[1] &&
              whole[2] == w->dims[2], "'%s' box %zu streams (read_whole %d): %s", path, k, read_whole,
              b ? "" : umbra_error());
        if (!b) continue;
        CHECK(b->dims[0] == hi[0] - lo[0] + 1 && b->dims[1] == hi[1] - lo[1] + 1 && b->dims[2] == hi[2] - lo[2] + 1,
              "'%s' box %zu dims", path, k);
        CHECK(!memcmp(b->spacing, w->spacing, sizeof b->spacing) && !memcmp(b->origin, w->origin, sizeof b->origin) &&
              !memcmp(b->directions, w->directions, sizeof b->directions), "'%s' box %zu frame", path, k);
        int64_t bad = 0;
        for (int64_t z = 0; z < b->dims[2]; z++)
            for (int64_t y = 0; y < b->dims[1]; y++)
                for (int64_t x = 0; x < b->dims[0]; x++)
                    bad += umbra_volume_get(b, x, y, z) != umbra_volume_get(w, x + lo[0], y + lo[1], z + lo[2]);
        CHECK(bad == 0, "'%s' box %zu equals the whole's part (%lld voxels differ)", path, k, (long long)bad);
        umbra_volume_free(b);
    }
    umbra_volume_free(w);
}

/* A box of path (the last slab, which needs the stream to its end; the
 * whole with whole) fails with one message naming `names` and containing
 * `says`. */
static void check_refused_box(const char *path, const char *names, const char *says, int whole_box)
{
    umbra_load_options o;
    umbra_load_options_default(&o);
    o.quiet = 1;
    int64_t whole[3];
    umbra_volume *b = umbra_volume_load_box(path, &o, pick, (void *)&boxes[whole_box ? 0 : 2], whole, NULL);
    const char *e = umbra_error();
    CHECK(!b && strstr(e, names) && strstr(e, says) && !strchr(e, '\n'), "'%s' refused: %s", path, e);
    umbra_volume_free(b);
}

static void check_refused(const char *path, const char *names, const char *says)
{
    check_refused_box(path, names, says, 0);
}

/* A copy of name without its last `cut` bytes (or with byte `at` flipped). */
static void damage(const char *name, const char *to, size_t cut, long at)
{
    size_t len = 0;
    char *d = read_whole(tmp_path(name), &len);
    if (!d) { perror(name); exit(2); }
    if (at >= 0) d[at] ^= 0x5a;
    write_bytes(to, d, len - cut);
    free(d);
}

static void test_nrrd(void)
{
    size_t len;
    unsigned char *d = voxels(0, &len);
    char head[256];
    snprintf(head, sizeof head, "NRRD0004\ntype: ushort\ndimension: 3\nsizes: %d %d %d\nspacings: 0.5 0.75 2\n"
             "encoding: gzip\nendian: little\n\n", NX, NY, NZ);
    write_packed("a.nrrd", head, d, len, 1, 0);
    check_boxes(tmp_path("a.nrrd"));
    write_packed("two.nrrd", head, d, len, 1, len / 3 + 1);    /* two members, split mid-row */
    check_boxes(tmp_path("two.nrrd"));
    free(d);
    d = voxels(1, &len);
    snprintf(head, sizeof head, "NRRD0004\ntype: ushort\ndimension: 3\nsizes: %d %d %d\nencoding: gz\n"
             "endian: big\ndata file: d.raw.gz\n", NX, NY, NZ);
    write_text("d.nhdr", head);
    write_packed("d.raw.gz", NULL, d, len, 1, 0);
    check_boxes(tmp_path("d.nhdr"));
    free(d);
    damage("a.nrrd", "short.nrrd", 400, -1);
    check_refused(tmp_path("short.nrrd"), "short.nrrd", "truncated");
    damage("d.raw.gz", "bad.raw.gz", 0, 2000);
    snprintf(head, sizeof head, "NRRD0004\ntype: ushort\ndimension: 3\nsizes: %d %d %d\nencoding: gz\n"
             "endian: big\ndata file: bad.raw.gz\n", NX, NY, NZ);
    write_text("bad.nhdr", head);
    check_refused(tmp_path("bad.nhdr"), "bad.raw.gz", "corrupt");
}

static void test_mhd(void)
{
    size_t len;
    unsigned char *d = voxels(0, &len);
    char head[512];
    snprintf(head, sizeof head, "ObjectType = Image\nNDims = 3\nDimSize = %d %d %d\nElementSpacing = 0.5 0.75 2\n"
             "ElementType = MET_USHORT\nBinaryDataByteOrderMSB = False\nCompressedData = True\n"
             "ElementDataFile = LOCAL\n", NX, NY, NZ);
    write_packed("a.mha", head, d, len, 0, 0);
    check_boxes(tmp_path("a.mha"));
    snprintf(head, sizeof head, "ObjectType = Image\nNDims = 3\nDimSize = %d %d %d\nElementType = MET_USHORT\n"
             "CompressedData = True\nElementDataFile = d.zraw\n", NX, NY, NZ);
    write_text("d.mhd", head);
    write_packed("d.zraw", NULL, d, len, 0, 0);
    check_boxes(tmp_path("d.mhd"));
    free(d);
    damage("d.zraw", "short.zraw", 300, -1);
    snprintf(head, sizeof head, "ObjectType = Image\nNDims = 3\nDimSize = %d %d %d\nElementType = MET_USHORT\n"
             "CompressedData = True\nElementDataFile = short.zraw\n", NX, NY, NZ);
    write_text("short.mhd", head);
    check_refused(tmp_path("short.mhd"), "short.zraw", "truncated");
}

static void test_nifti(void)
{
    size_t len;
    unsigned char *f = nifti_file(0, 0, 0, &len);
    write_packed("le.nii.gz", NULL, f, len, 1, 0);
    check_boxes(tmp_path("le.nii.gz"));
    free(f);
    f = nifti_file(1, 0, 0, &len);
    write_packed("be.nii.gz", NULL, f, len, 1, 200);           /* two members, split inside the header */
    check_boxes(tmp_path("be.nii.gz"));
    free(f);
    f = nifti_file(0, 0, 0, &len);
    write_bytes("plain.nii.gz", f, len);                      /* not gzip at all: gzread reads it as it is */
    check_boxes(tmp_path("plain.nii.gz"));
    free(f);
    f = nifti_file(0, 2.5f, -3, &len);
    write_packed("scaled.nii.gz", NULL, f, len, 1, 0);
    check_boxes(tmp_path("scaled.nii.gz"));
    free(f);
    damage("le.nii.gz", "short.nii.gz", 500, -1);
    check_refused(tmp_path("short.nii.gz"), "short.nii.gz", "truncated");
}

/* The engine's blocks cut short, or one corrupted in the middle. */
static void test_vti_damaged(void)
{
    size_t len = 0;
    char *d = read_whole(UMBRA_SHARED_DATA "/engine/engine.vti", &len);
    if (!d) { perror("engine.vti"); exit(2); }
    write_bytes("short.vti", d, len - 5000);
    check_refused(tmp_path("short.vti"), "short.vti", "truncated");
    for (size_t i = len / 2; i < len / 2 + 64; i++) d[i] ^= 0x5a;
    write_bytes("bad.vti", d, len);
    check_refused_box(tmp_path("bad.vti"), "bad.vti", "block", 1);
    free(d);
}

int main(void)
{
    snprintf(tmpdir, sizeof tmpdir, "/tmp/umbra-boxstream-XXXXXX");
    if (!mkdtemp(tmpdir)) { perror("mkdtemp"); return 2; }
    test_nrrd();
    test_mhd();
    test_nifti();
    /* The shared data's compressed MetaImage and NIfTI files (a header
     * extension before the voxels; big-endian data). */
    check_boxes(UMBRA_SHARED_DATA "/frogtissue/frogtissue.mhd");
    check_boxes(UMBRA_SHARED_DATA "/totalseg_aorta_ct/ct_cropped.nii.gz");
    check_boxes(UMBRA_SHARED_DATA "/totalseg_example/example_seg.nii.gz");
    check_boxes(UMBRA_SHARED_DATA "/avg152T1_RL_nifti/avg152T1_RL_nifti.nii.gz");
    /* VTI zlib blocks: appended raw (the engine, the bonsai), inline
     * base64 (the hydrogen); only the blocks holding the box inflated. */
    check_boxes(UMBRA_SHARED_DATA "/engine/engine.vti");
    check_boxes(UMBRA_SHARED_DATA "/bonsai/bonsai.vti");
    check_boxes(UMBRA_SHARED_DATA "/hydrogen/hydrogen.vti");
    test_vti_damaged();
    if (!check_failures && !getenv("KEEP")) remove_tree(tmpdir);
    else printf("files kept in %s\n", tmpdir);
    return check_finish("test_box_streams");
}
