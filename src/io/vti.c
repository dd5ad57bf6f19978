/* vti.c -- VTK XML ImageData (.vti) through expat.
 *
 * Supported: format="ascii", "binary" (inline base64) and "appended" (raw or
 * base64 AppendedData); no compressor or vtkZLibDataCompressor; UInt32 and
 * UInt64 header_type; LittleEndian and BigEndian byte_order; one or several
 * Pieces; point data (and cell data, as a grid of cell centres). The array
 * is opt->array by Name, else the PointData's active Scalars, else the first
 * point array (else the cell data's). An array of NumberOfComponents > 1
 * is read as the load options choose (--component N or magnitude; with
 * --component and no array named, the first point array with components).
 *
 * The file is mapped, not read: inline and appended data are decoded from
 * the mapping straight into the volume. Appended raw data is binary and not
 * XML, so expat only sees the file up to the <AppendedData> tag.
 *
 * Layout of binary data (VTK's vtkXMLWriter): uncompressed, a header word
 * with the byte count precedes the bytes (one base64 stream for both);
 * compressed, a header [nblocks, block size, last block size, compressed
 * size of each block] precedes the zlib blocks. Inline, the header is
 * base64-encoded separately from the blocks (hydrogen.vti); the decoder
 * accepts one padded stream following another, which covers both layouts. */
#include "base/error.h"
#include "base/mem.h"
#include "base/sys.h"
#include "io/io.h"
#include "umbra.h"

#include <stdio.h>
#include <errno.h>
#include <expat.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#define VTI_MAX_PIECES 4096
#define VTI_MAX_ARRAYS 65536
#define VTI_NAME 256

enum { FMT_ASCII, FMT_BINARY, FMT_APPENDED };
enum { EL_OTHER, EL_VTKFILE, EL_IMAGEDATA, EL_PIECE, EL_POINTDATA, EL_CELLDATA, EL_DATAARRAY, EL_APPENDED };

typedef struct {
    char name[VTI_NAME];
    char type_name[32];
    int type_ok;
    umbra_type type;
    int64_t ncomp;
    int format;
    uint64_t offset;                 /* appended: from the byte after '_' */
    size_t text_begin, text_end;     /* inline: content in the file */
    int cell;                        /* 0 point data, 1 cell data */
    int piece;
} vti_array;

typedef struct {
    const char *path;
    const char *map;
    size_t size;
    XML_Parser parser;

    int stack[64];
    int depth, skip_depth;           /* elements deeper than 64 are ignored */
    int seen_vtkfile, seen_imagedata;
    int big_endian, header64, compressed;
    int64_t whole[6];
    int have_whole;
    double origin[3], spacing[3], dir[3][3];
    int npieces;
    int64_t (*extents)[6];
    char scalars[2][VTI_NAME];       /* active scalars of point / cell data (piece 0) */
    vti_array *arrays;
    int narrays, cap;
    vti_array *open;                 /* DataArray being read */
    int have_appended, appended_base64;
    size_t appended_base;

    int failed, stopped_for_appended;

    /* A box (umbra_volume_load_box) of compressed scalars: decode_binary
     * inflates only the blocks that hold its rows and copies them into
     * box_vol (the whole volume is never decoded). */
    const um_io_box *box;
    const int64_t *box_dims;         /* the whole volume's dims */
    umbra_volume *box_vol;
} vti;

/* Where the box's row k starts in the array's bytes. */
static size_t box_row_start(const vti *v, int64_t k)
{
    const um_io_box *b = v->box;
    const int64_t ny = b->hi[1] - b->lo[1] + 1, z = b->lo[2] + k / ny, y = b->lo[1] + k % ny;
    return (size_t)((z * v->box_dims[1] + y) * v->box_dims[0] + b->lo[0]) * umbra_type_size(v->box_vol->type);
}

/* The box's rows (from row *k on) that the block decoded into blk, bytes
 * at .. at + n of the array, holds; *k advances past the rows it ends. */
static void box_copy(const vti *v, const unsigned char *blk, size_t at, size_t n, int64_t *k)
{
    umbra_volume *vol = v->box_vol;
    const size_t row = (size_t)vol->dims[0] * umbra_type_size(vol->type);
    const int64_t rows = vol->dims[1] * vol->dims[2];
    while (*k < rows) {
        const size_t start = box_row_start(v, *k), end = at + n;
        if (start >= end) break;
        const size_t a = start > at ? start : at, e = start + row < end ? start + row : end;
        if (e > a) memcpy((unsigned char *)vol->data + (size_t)*k * row + (a - start), blk + (a - at), e - a);
        if (start + row > end) break;
        ++*k;
    }
}

static void fail(vti *v, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

static void fail(vti *v, const char *fmt, ...)
{
    if (v->failed) return;
    char msg[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    umbra_error_set("'%s': %s", v->path, msg);
    v->failed = 1;
    if (v->parser) XML_StopParser(v->parser, XML_FALSE);
}

static const char *attr(const char **atts, const char *name)
{
    for (int i = 0; atts[i]; i += 2)
        if (!strcmp(atts[i], name)) return atts[i + 1];
    return NULL;
}

static int parse_extent(const char *s, int64_t ext[6])
{
    char *end;
    for (int i = 0; i < 6; i++) {
        errno = 0;
        long long x = strtoll(s, &end, 10);
        /* Bound extents so that counts and origins stay exact. */
        if (end == s || errno || x < -(1LL << 40) || x > (1LL << 40)) return -1;
        ext[i] = x;
        s = end;
    }
    while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r') s++;
    if (*s) return -1;
    for (int a = 0; a < 3; a++)
        if (ext[2 * a + 1] < ext[2 * a]) return -1;
    return 0;
}

static int vtk_type(const char *name, umbra_type *t)
{
    static const struct { const char *n; umbra_type t; } map[] = {
        {"Int8", UMBRA_INT8}, {"UInt8", UMBRA_UINT8}, {"Int16", UMBRA_INT16},
        {"UInt16", UMBRA_UINT16}, {"Int32", UMBRA_INT32}, {"UInt32", UMBRA_UINT32},
        {"Float32", UMBRA_FLOAT32}, {"Float64", UMBRA_FLOAT64},
    };
    for (size_t i = 0; i < sizeof map / sizeof map[0]; i++)
        if (!strcmp(name, map[i].n)) { *t = map[i].t; return 0; }
    return -1;
}

static int element_kind(const char *name)
{
    if (!strcmp(name, "VTKFile")) return EL_VTKFILE;
    if (!strcmp(name, "ImageData")) return EL_IMAGEDATA;
    if (!strcmp(name, "Piece")) return EL_PIECE;
    if (!strcmp(name, "PointData")) return EL_POINTDATA;
    if (!strcmp(name, "CellData")) return EL_CELLDATA;
    if (!strcmp(name, "DataArray")) return EL_DATAARRAY;
    if (!strcmp(name, "AppendedData")) return EL_APPENDED;
    return EL_OTHER;
}

static void on_vtkfile(vti *v, const char **atts)
{
    const char *t = attr(atts, "type");
    if (!t || strcmp(t, "ImageData")) {
        fail(v, "is a VTK XML file of type '%s', not ImageData (umbra reads .vti image data)", t ? t : "(none)");
        return;
    }
    const char *bo = attr(atts, "byte_order");
    if (!bo || !strcmp(bo, "LittleEndian")) v->big_endian = 0;
    else if (!strcmp(bo, "BigEndian")) v->big_endian = 1;
    else { fail(v, "unknown byte_order '%s'", bo); return; }
    const char *ht = attr(atts, "header_type");
    if (!ht || !strcmp(ht, "UInt32")) v->header64 = 0;
    else if (!strcmp(ht, "UInt64")) v->header64 = 1;
    else { fail(v, "unknown header_type '%s' (UInt32 or UInt64)", ht); return; }
    const char *c = attr(atts, "compressor");
    if (!c || !c[0]) v->compressed = 0;
    else if (!strcmp(c, "vtkZLibDataCompressor")) v->compressed = 1;
    else fail(v, "data compressed with %s, which umbra cannot decode (only vtkZLibDataCompressor)", c);
}

static void on_imagedata(vti *v, const char **atts)
{
    const char *we = attr(atts, "WholeExtent"), *o = attr(atts, "Origin");
    const char *s = attr(atts, "Spacing"), *d = attr(atts, "Direction");
    if (!we) { fail(v, "ImageData has no WholeExtent"); return; }
    if (parse_extent(we, v->whole)) { fail(v, "WholeExtent \"%s\" is not six integers x0 x1 y0 y1 z0 z1 with x0 <= x1, ...", we); return; }
    v->have_whole = 1;
    if (o && um_io_parse_numbers(o, v->origin, 3, 0)) { fail(v, "Origin \"%s\" is not three numbers", o); return; }
    if (s && um_io_parse_numbers(s, v->spacing, 3, 0)) { fail(v, "Spacing \"%s\" is not three numbers", s); return; }
    if (d) {
        double m[9];
        if (um_io_parse_numbers(d, m, 9, 0)) { fail(v, "Direction \"%s\" is not nine numbers", d); return; }
        /* Row-major; the columns are the axes' directions. */
        for (int r = 0; r < 3; r++)
            for (int c = 0; c < 3; c++) v->dir[r][c] = m[3 * r + c];
        if (um_io_normalize_directions(v->dir)) { fail(v, "Direction \"%s\" has a zero column", d); return; }
    }
}

static void on_piece(vti *v, const char **atts)
{
    if (v->npieces >= VTI_MAX_PIECES) { fail(v, "has more than %d pieces", VTI_MAX_PIECES); return; }
    int64_t (*e)[6] = realloc(v->extents, (size_t)(v->npieces + 1) * sizeof *e);
    if (!e) { fail(v, "out of memory"); return; }
    v->extents = e;
    const char *ext = attr(atts, "Extent");
    int64_t *pe = e[v->npieces];
    if (!ext) memcpy(pe, v->whole, sizeof v->whole);
    else if (parse_extent(ext, pe)) { fail(v, "Piece Extent \"%s\" is not six integers x0 x1 y0 y1 z0 z1", ext); return; }
    for (int a = 0; a < 3; a++)
        if (pe[2 * a] < v->whole[2 * a] || pe[2 * a + 1] > v->whole[2 * a + 1]) {
            fail(v, "Piece %d's Extent \"%s\" is outside the WholeExtent", v->npieces, ext);
            return;
        }
    v->npieces++;
}

static void on_dataarray(vti *v, const char **atts, int cell)
{
    if (v->narrays >= VTI_MAX_ARRAYS) { fail(v, "has more than %d arrays", VTI_MAX_ARRAYS); return; }
    if (v->narrays == v->cap) {
        int cap = v->cap ? 2 * v->cap : 8;
        vti_array *a = realloc(v->arrays, (size_t)cap * sizeof *a);
        if (!a) { fail(v, "out of memory"); return; }
        v->arrays = a;
        v->cap = cap;
    }
    vti_array *a = &v->arrays[v->narrays++];
    memset(a, 0, sizeof *a);
    a->cell = cell;
    a->piece = v->npieces - 1;
    const char *name = attr(atts, "Name"), *type = attr(atts, "type");
    const char *fmt = attr(atts, "format"), *nc = attr(atts, "NumberOfComponents");
    snprintf(a->name, sizeof a->name, "%s", name ? name : "");
    snprintf(a->type_name, sizeof a->type_name, "%s", type ? type : "(none)");
    a->type_ok = type && !vtk_type(type, &a->type);
    a->ncomp = 1;
    if (nc) {
        char *end;
        errno = 0;
        long long n = strtoll(nc, &end, 10);
        if (end == nc || *end || errno || n < 1 || n > 1000000) { fail(v, "array '%s' has NumberOfComponents \"%s\"", a->name, nc); return; }
        a->ncomp = n;
    }
    if (!fmt || !strcmp(fmt, "ascii")) a->format = FMT_ASCII;
    else if (!strcmp(fmt, "binary")) a->format = FMT_BINARY;
    else if (!strcmp(fmt, "appended")) {
        a->format = FMT_APPENDED;
        const char *off = attr(atts, "offset");
        char *end;
        if (!off) { fail(v, "appended array '%s' has no offset", a->name); return; }
        errno = 0;
        while (*off == ' ') off++;
        unsigned long long o = strtoull(off, &end, 10);
        while (*end == ' ') end++;
        if (end == off || *end || errno || off[0] == '-') { fail(v, "array '%s' has offset \"%s\"", a->name, off); return; }
        a->offset = o;
    } else { fail(v, "array '%s' has unknown format '%s'", a->name, fmt); return; }
    XML_Index at = XML_GetCurrentByteIndex(v->parser);
    int len = XML_GetCurrentByteCount(v->parser);
    a->text_begin = a->text_end = (at >= 0 && len >= 0) ? (size_t)at + (size_t)len : 0;
    v->open = a;
}

static void XMLCALL on_start(void *ud, const char *name, const char **atts)
{
    vti *v = ud;
    if (v->failed) return;
    if (v->depth >= 64) { v->depth++; v->skip_depth++; return; }
    int kind = element_kind(name);
    int parent = v->depth ? v->stack[v->depth - 1] : -1;
    v->stack[v->depth++] = kind;
    switch (kind) {
    case EL_VTKFILE:
        if (parent != -1) break;
        v->seen_vtkfile = 1;
        on_vtkfile(v, atts);
        break;
    case EL_IMAGEDATA:
        if (parent != EL_VTKFILE) break;
        if (v->seen_imagedata++) { fail(v, "has two ImageData elements"); break; }
        on_imagedata(v, atts);
        break;
    case EL_PIECE:
        if (parent != EL_IMAGEDATA) break;
        on_piece(v, atts);
        break;
    case EL_POINTDATA:
    case EL_CELLDATA:
        if (parent != EL_PIECE) break;
        if (v->npieces == 1) {
            const char *s = attr(atts, "Scalars");
            if (s) snprintf(v->scalars[kind == EL_CELLDATA], VTI_NAME, "%s", s);
        }
        break;
    case EL_DATAARRAY:
        if (parent == EL_POINTDATA || parent == EL_CELLDATA) on_dataarray(v, atts, parent == EL_CELLDATA);
        break;
    case EL_APPENDED:
        if (parent != EL_VTKFILE) break;
        {
            const char *enc = attr(atts, "encoding");
            if (!enc || !strcmp(enc, "base64")) v->appended_base64 = 1;
            else if (!strcmp(enc, "raw")) v->appended_base64 = 0;
            else { fail(v, "AppendedData has unknown encoding '%s'", enc); break; }
            XML_Index at = XML_GetCurrentByteIndex(v->parser);
            int len = XML_GetCurrentByteCount(v->parser);
            if (at < 0 || len <= 0) { fail(v, "cannot locate the AppendedData"); break; }
            size_t p = (size_t)at + (size_t)len;
            while (p < v->size && (v->map[p] == ' ' || v->map[p] == '\t' || v->map[p] == '\n' || v->map[p] == '\r')) p++;
            if (p >= v->size || v->map[p] != '_') { fail(v, "the AppendedData does not start with '_'"); break; }
            v->have_appended = 1;
            v->appended_base = p + 1;
            /* What follows may be binary: the XML part ends here. */
            v->stopped_for_appended = 1;
            XML_StopParser(v->parser, XML_FALSE);
        }
        break;
    default:
        break;
    }
}

static void XMLCALL on_end(void *ud, const char *name)
{
    vti *v = ud;
    (void)name;
    if (v->failed) return;
    if (v->skip_depth) { v->skip_depth--; v->depth--; return; }
    if (v->depth <= 0) return;
    int kind = v->stack[--v->depth];
    if (kind == EL_DATAARRAY && v->open) {
        XML_Index at = XML_GetCurrentByteIndex(v->parser);
        if (at >= 0 && (size_t)at > v->open->text_begin) v->open->text_end = (size_t)at;
        v->open = NULL;
    }
}

/* ---- decoding ---- */

static uint64_t get_word(const unsigned char *p, int size, int big_endian)
{
    uint64_t w = 0;
    for (int i = 0; i < size; i++) {
        int k = big_endian ? i : size - 1 - i;
        w = w << 8 | p[k];
    }
    return w;
}

/* Where the bytes of an array come from: a plain byte range (raw appended)
 * or a base64 stream. */
typedef struct {
    int base64;
    const unsigned char *raw;
    size_t raw_len, raw_pos;
    um_b64 b64;
    const char *what;               /* array name, for messages */
} source;

static int src_read(vti *v, source *s, void *out, size_t n)
{
    if (s->base64) {
        const char *why;
        if (um_b64_read(&s->b64, out, n, &why)) {
            fail(v, "array '%s': %s", s->what, why);
            return -1;
        }
        return 0;
    }
    if (n > s->raw_len - s->raw_pos) {
        fail(v, "array '%s' is truncated: its data runs past the end of the file", s->what);
        return -1;
    }
    memcpy(out, s->raw + s->raw_pos, n);
    s->raw_pos += n;
    return 0;
}

/* Upper bound of the bytes still available from a source. */
static uint64_t src_avail(const source *s)
{
    if (!s->base64) return s->raw_len - s->raw_pos;
    return (uint64_t)(s->b64.len - s->b64.pos) / 4 * 3 + 3;
}

static int decode_binary(vti *v, source *s, unsigned char *out, size_t nbytes)
{
    int isz = v->header64 ? 8 : 4;
    unsigned char w[8];
    if (!v->compressed) {
        if (src_read(v, s, w, (size_t)isz)) return -1;
        uint64_t declared = get_word(w, isz, v->big_endian);
        if (declared != nbytes) {
            fail(v, "array '%s' holds %llu bytes, but the extent and type need %zu", s->what,
                 (unsigned long long)declared, nbytes);
            return -1;
        }
        return src_read(v, s, out, nbytes);
    }
    unsigned char h3[24];
    if (src_read(v, s, h3, 3 * (size_t)isz)) return -1;
    uint64_t nb = get_word(h3, isz, v->big_endian);
    uint64_t bs = get_word(h3 + isz, isz, v->big_endian);
    uint64_t last = get_word(h3 + 2 * isz, isz, v->big_endian);
    /* The blocks must add up to exactly nbytes. */
    int ok;
    if (nbytes == 0) ok = nb == 0 || (nb == 1 && last == 0 && bs == 0);
    else {
        ok = nb >= 1 && bs >= 1 && last <= bs && nb <= nbytes / bs + 1;
        if (ok) {
            uint64_t full = (nb - 1) * bs, tail = last ? last : bs;
            ok = full <= UINT64_MAX - tail && full + tail == nbytes;
        }
    }
    if (!ok) {
        fail(v, "array '%s': its compression header (%llu blocks of %llu bytes, last %llu) does not match the %zu bytes the extent and type need",
             s->what, (unsigned long long)nb, (unsigned long long)bs, (unsigned long long)last, nbytes);
        return -1;
    }
    if (nb > src_avail(s) / (uint64_t)isz) {
        fail(v, "array '%s' is truncated: its compression header is cut short", s->what);
        return -1;
    }
    unsigned char *hdr = malloc((size_t)nb * (size_t)isz + 1);
    uint64_t *csize = malloc((size_t)nb * sizeof *csize + 1);
    if (!hdr || !csize) { free(hdr); free(csize); fail(v, "out of memory"); return -1; }
    int rc = src_read(v, s, hdr, (size_t)nb * (size_t)isz);
    uint64_t total = 0;
    for (uint64_t b = 0; !rc && b < nb; b++) {
        csize[b] = get_word(hdr + b * (uint64_t)isz, isz, v->big_endian);
        if (csize[b] > UINT64_MAX - total) { fail(v, "array '%s': absurd compressed block sizes", s->what); rc = -1; }
        else total += csize[b];
    }
    free(hdr);
    if (!rc && total > src_avail(s)) {
        fail(v, "array '%s' is truncated: its %llu compressed bytes run past the end of the data",
             s->what, (unsigned long long)total);
        rc = -1;
    }
    unsigned char *cbuf = NULL;
    const unsigned char *cdata = NULL;
    if (!rc) {
        if (s->base64) {
            cbuf = malloc((size_t)total + 1);
            if (!cbuf) { fail(v, "out of memory"); rc = -1; }
            else if (src_read(v, s, cbuf, (size_t)total)) rc = -1;
            cdata = cbuf;
        } else {
            cdata = s->raw + s->raw_pos;
            s->raw_pos += (size_t)total;
        }
    }
    size_t at = 0, out_at = 0;
    /* For a box: one block's scratch, and the box's bytes first .. end. */
    unsigned char *blk = NULL;
    size_t first = 0, end = 0;
    int64_t k = 0;
    if (!rc && v->box) {
        const umbra_volume *bv = v->box_vol;
        first = box_row_start(v, 0);
        end = box_row_start(v, bv->dims[1] * bv->dims[2] - 1) + (size_t)bv->dims[0] * umbra_type_size(bv->type);
        if (!(blk = malloc((size_t)bs + 1))) { fail(v, "out of memory"); rc = -1; }
    }
    for (uint64_t b = 0; !rc && b < nb; b++) {
        size_t usize = (b + 1 < nb || !last) ? (size_t)bs : (size_t)last;
        /* A box's blocks: those before it and after it are not inflated. */
        const int skip = v->box && (out_at + usize <= first || out_at >= end);
        unsigned char *dst = v->box ? blk : out + out_at;
        if (!skip && um_io_inflate(v->path, cdata + at, (size_t)csize[b], dst, usize)) {
            char old[600];
            snprintf(old, sizeof old, "%s", umbra_error());
            const char *msg = strncmp(old, "'", 1) ? old : strstr(old, ": ") ? strstr(old, ": ") + 2 : old;
            fail(v, "array '%s', block %llu of %llu: %s", s->what, (unsigned long long)b + 1,
                 (unsigned long long)nb, msg);
            rc = -1;
        }
        if (!rc && !skip && v->box) box_copy(v, blk, out_at, usize, &k);
        at += (size_t)csize[b];
        out_at += usize;
    }
    free(blk);
    free(cbuf);
    free(csize);
    return rc;
}

static int decode_ascii(vti *v, const vti_array *a, unsigned char *out, int64_t count)
{
    const char *p = v->map + a->text_begin, *end = v->map + a->text_end;
    size_t vsize = umbra_type_size(a->type);
    for (int64_t i = 0; i < count; i++) {
        while (p < end && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')) p++;
        if (p >= end) {
            fail(v, "array '%s' has %lld values, but the extent needs %lld", a->name, (long long)i, (long long)count);
            return -1;
        }
        char tok[64];
        size_t n = 0;
        while (p < end && !(*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')) {
            if (n + 1 >= sizeof tok) { fail(v, "array '%s': value %lld is not a number", a->name, (long long)i); return -1; }
            tok[n++] = *p++;
        }
        tok[n] = '\0';
        char *e;
        errno = 0;
        double x = strtod(tok, &e);
        if (e == tok || *e) { fail(v, "array '%s': value %lld (\"%s\") is not a number", a->name, (long long)i, tok); return -1; }
        if (um_io_store_value(a->type, x, out + (size_t)i * vsize)) {
            fail(v, "array '%s': value %lld (\"%s\") is not a valid %s", a->name, (long long)i, tok, a->type_name);
            return -1;
        }
    }
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r')) p++;
    if (p < end) {
        fail(v, "array '%s' has more values than the %lld its extent needs", a->name, (long long)count);
        return -1;
    }
    return 0;
}

/* Decode array a (count values) into out. */
static int decode_array(vti *v, const vti_array *a, unsigned char *out, int64_t count)
{
    size_t nbytes = (size_t)count * umbra_type_size(a->type);
    int rc;
    if (a->format == FMT_ASCII) return decode_ascii(v, a, out, count);
    source s;
    memset(&s, 0, sizeof s);
    s.what = a->name;
    if (a->format == FMT_BINARY) {
        s.base64 = 1;
        um_b64_init(&s.b64, v->map + a->text_begin, a->text_end - a->text_begin);
        rc = decode_binary(v, &s, out, nbytes);
        if (!rc && !um_b64_at_end(&s.b64)) {
            fail(v, "array '%s' has more data than its extent and type need", a->name);
            rc = -1;
        }
    } else {
        if (!v->have_appended) { fail(v, "array '%s' is appended, but the file has no AppendedData", a->name); return -1; }
        if (a->offset > v->size - v->appended_base) {
            fail(v, "array '%s' is truncated: its offset %llu is past the end of the file", a->name,
                 (unsigned long long)a->offset);
            return -1;
        }
        const char *start = v->map + v->appended_base + a->offset;
        size_t len = v->size - v->appended_base - (size_t)a->offset;
        if (v->appended_base64) {
            s.base64 = 1;
            um_b64_init(&s.b64, start, len);
        } else {
            s.raw = (const unsigned char *)start;
            s.raw_len = len;
        }
        rc = decode_binary(v, &s, out, nbytes);
    }
    if (!rc && v->big_endian != um_host_is_big_endian()) {
        if (v->box) um_swap_bytes(v->box_vol->data, umbra_volume_count(v->box_vol), umbra_type_size(a->type));
        else um_swap_bytes(out, count, umbra_type_size(a->type));
    }
    return rc;
}

/* The most bytes array a could decode to, from the size of its data in
 * the file (zlib inflates at most 1032:1), so that an extent the data
 * cannot fill is refused before the volume is allocated. */
static uint64_t max_decoded(const vti *v, const vti_array *a)
{
    uint64_t len;
    if (a->format == FMT_ASCII)         /* a value and a separator each */
        return ((uint64_t)(a->text_end - a->text_begin) + 1) / 2 * umbra_type_size(a->type);
    if (a->format == FMT_BINARY) len = (a->text_end - a->text_begin) / 4 * 3 + 3;
    else if (!v->have_appended || a->offset > v->size - v->appended_base) return 0;
    else {
        len = v->size - v->appended_base - a->offset;
        if (v->appended_base64) len = len / 4 * 3 + 3;
    }
    return v->compressed ? (len > UINT64_MAX / 1032 ? UINT64_MAX : len * 1032 + 1024) : len;
}

/* The number of values of piece p (cell: the grid of cells), and where it
 * starts in the whole extent. */
static int64_t piece_size(const vti *v, int p, int cell, const int64_t points[3], int64_t pd[3], int64_t po[3])
{
    for (int k = 0; k < 3; k++) {
        int64_t n = v->extents[p][2 * k + 1] - v->extents[p][2 * k] + 1;
        pd[k] = cell && points[k] > 1 ? n - 1 : n;
        po[k] = v->extents[p][2 * k] - v->whole[2 * k];
        if (pd[k] < 1) pd[k] = 0;
    }
    return pd[0] * pd[1] * pd[2];
}

/* The arrays' names, for a message. */
static void list_names(const vti *v, char *buf, size_t cap)
{
    size_t n = 0;
    buf[0] = '\0';
    for (int i = 0; i < v->narrays; i++) {
        if (v->arrays[i].piece != 0) continue;
        int dup = 0;
        for (int j = 0; j < i; j++)
            if (v->arrays[j].piece == 0 && !strcmp(v->arrays[j].name, v->arrays[i].name)) dup = 1;
        if (dup) continue;
        int w = snprintf(buf + n, cap - n, "%s'%s'%s", n ? ", " : "", v->arrays[i].name,
                         v->arrays[i].cell ? " (cell data)" : "");
        if (w < 0 || (size_t)w >= cap - n) break;
        n += (size_t)w;
    }
}

static const vti_array *find_array(const vti *v, int piece, int cell, const char *name)
{
    for (int i = 0; i < v->narrays; i++)
        if (v->arrays[i].piece == piece && v->arrays[i].cell == cell && !strcmp(v->arrays[i].name, name))
            return &v->arrays[i];
    return NULL;
}

static const vti_array *choose(vti *v, const umbra_load_options *opt)
{
    char names[512];
    list_names(v, names, sizeof names);
    if (opt->array) {
        const vti_array *a = find_array(v, 0, 0, opt->array);
        if (!a) a = find_array(v, 0, 1, opt->array);
        if (!a) fail(v, "has no array named '%s' (its arrays: %s)", opt->array, names[0] ? names : "none");
        return a;
    }
    /* --component without an array: the active Scalars if they have
     * components, else the first point array that has. */
    if (opt->have_component) {
        const vti_array *a = v->scalars[0][0] ? find_array(v, 0, 0, v->scalars[0]) : NULL;
        if (a && a->ncomp > 1) return a;
        for (int i = 0; i < v->narrays; i++)
            if (v->arrays[i].piece == 0 && v->arrays[i].cell == 0 && v->arrays[i].ncomp > 1) return &v->arrays[i];
    }
    for (int cell = 0; cell < 2; cell++) {
        if (v->scalars[cell][0]) {
            const vti_array *a = find_array(v, 0, cell, v->scalars[cell]);
            if (a) return a;
        }
        for (int i = 0; i < v->narrays; i++)
            if (v->arrays[i].piece == 0 && v->arrays[i].cell == cell) return &v->arrays[i];
    }
    fail(v, "has no data arrays");
    return NULL;
}

static int parse_xml(vti *v)
{
    v->parser = XML_ParserCreate(NULL);
    if (!v->parser) return umbra_error_set("out of memory");
    XML_SetUserData(v->parser, v);
    XML_SetElementHandler(v->parser, on_start, on_end);
    size_t at = 0;
    const size_t chunk = 1 << 20;
    int rc = 0;
    for (;;) {
        size_t n = v->size - at < chunk ? v->size - at : chunk;
        int final = at + n >= v->size;
        if (XML_Parse(v->parser, v->map + at, (int)n, final) == XML_STATUS_ERROR) {
            if (v->failed) { rc = -1; break; }
            if (v->stopped_for_appended && XML_GetErrorCode(v->parser) == XML_ERROR_ABORTED) break;
            rc = umbra_error_set("'%s' is not well-formed XML (line %lu: %s)", v->path,
                                 (unsigned long)XML_GetCurrentLineNumber(v->parser),
                                 XML_ErrorString(XML_GetErrorCode(v->parser)));
            break;
        }
        if (v->failed) { rc = -1; break; }
        if (v->stopped_for_appended) break;
        at += n;
        if (final) break;
    }
    XML_ParserFree(v->parser);
    v->parser = NULL;
    if (rc) return -1;
    if (!v->seen_vtkfile) return umbra_error_set("'%s' is not a VTK XML file (no VTKFile element)", v->path);
    if (!v->have_whole) return umbra_error_set("'%s' has no ImageData with a WholeExtent", v->path);
    if (!v->npieces) return umbra_error_set("'%s' has no Piece", v->path);
    return 0;
}

umbra_volume *um_read_vti(const char *path, const umbra_load_options *opt)
{
    vti v;
    memset(&v, 0, sizeof v);
    v.path = path;
    for (int a = 0; a < 3; a++) { v.spacing[a] = 1; v.dir[a][a] = 1; }
    if (um_io_map_file(path, &v.map, &v.size)) return NULL;
    umbra_volume *vol = NULL;
    unsigned char *tmp = NULL, *tuples = NULL;
    if (parse_xml(&v)) goto done;

    const vti_array *a = choose(&v, opt);
    if (!a) goto done;
    if (!a->type_ok) {
        fail(&v, "array '%s' has type %s, which umbra does not hold (Int8..UInt32, Float32, Float64)", a->name, a->type_name);
        goto done;
    }
    char what[VTI_NAME + 16];
    snprintf(what, sizeof what, "array '%s'", a->name);
    if (um_io_component_check(path, what, a->ncomp, opt)) goto done;
    const char *name = a->name;
    int cell = a->cell;
    umbra_type type = a->type;
    const int64_t ncomp = a->ncomp;

    /* Grid of points, or of cells (one fewer along every axis with more than one point). */
    int64_t dims[3], lo[3], points[3];
    for (int k = 0; k < 3; k++) {
        points[k] = v.whole[2 * k + 1] - v.whole[2 * k] + 1;
        dims[k] = cell && points[k] > 1 ? points[k] - 1 : points[k];
        lo[k] = v.whole[2 * k];
    }
    if (um_io_tuple_bytes(path, dims, type, ncomp) < 0) goto done;
    /* A tuple's bytes: one value, or ncomp interleaved (a piece is no
     * larger than the whole extent, whose tuples were checked above). */
    size_t vsize = umbra_type_size(type) * (size_t)ncomp;
    for (int p = 0; p < v.npieces; p++) {
        const vti_array *pa = find_array(&v, p, cell, name);
        int64_t pd[3], po[3], count = piece_size(&v, p, cell, points, pd, po);
        if (!pa || !pa->type_ok || pa->type != type || pa->ncomp != ncomp ||
            (uint64_t)count * vsize <= max_decoded(&v, pa))
            continue;
        if (pa->format == FMT_APPENDED && !v.have_appended)
            fail(&v, "array '%s' is appended, but the file has no AppendedData", name);
        else if (pa->format == FMT_APPENDED && pa->offset > v.size - v.appended_base)
            fail(&v, "array '%s' is truncated: its offset %llu is past the end of the file", name,
                 (unsigned long long)pa->offset);
        else if (pa->format == FMT_ASCII)
            fail(&v, "array '%s' has at most %llu values, but the extent needs %lld", name,
                 (unsigned long long)(max_decoded(&v, pa) / umbra_type_size(type)), (long long)count * ncomp);
        else
            fail(&v, "array '%s' is truncated: its data holds at most %llu bytes, but the extent and type need %llu",
                 name, (unsigned long long)max_decoded(&v, pa), (unsigned long long)count * vsize);
        goto done;
    }
    /* The pieces must together have at least as many voxels as the whole
     * extent, or some of it has no data: refused before the whole extent
     * is allocated (a header can claim 2^32 rows around one small piece). */
    uint64_t covered = 0;
    for (int p = 0; p < v.npieces; p++) {
        int64_t pd[3], po[3];
        covered += (uint64_t)piece_size(&v, p, cell, points, pd, po);
    }
    const uint64_t whole = (uint64_t)dims[0] * (uint64_t)dims[1] * (uint64_t)dims[2];
    if (covered < whole) {
        fail(&v, "its pieces' extents cover %llu of the WholeExtent's %llu voxels",
             (unsigned long long)covered, (unsigned long long)whole);
        goto done;
    }
    /* Scalars are decoded into the volume; tuples into a buffer of them
     * all, then reduced as the options ask; a box of compressed scalars
     * in one piece, block by block, only the blocks that hold it. */
    unsigned char *out;
    um_io_box *box = um_io_box_pending();
    const vti_array *pa0 = v.npieces == 1 ? find_array(&v, 0, cell, name) : NULL;
    int64_t pd0[3], po0[3];
    if (box && !box->done && ncomp == 1 && v.compressed && pa0 && pa0->format != FMT_ASCII &&
        piece_size(&v, 0, cell, points, pd0, po0) == (int64_t)whole && pd0[0] == dims[0] && pd0[1] == dims[1] &&
        pd0[2] == dims[2] && pa0->type_ok && pa0->type == type && pa0->ncomp == 1) {
        if (um_io_box_choose(box, path, dims)) goto done;
        const int64_t bd[3] = {box->hi[0] - box->lo[0] + 1, box->hi[1] - box->lo[1] + 1, box->hi[2] - box->lo[2] + 1};
        if (!(vol = umbra_volume_new(type, bd))) { um_error_prefix(path); goto done; }
        v.box = box;
        v.box_dims = dims;
        v.box_vol = vol;
        if (decode_array(&v, pa0, NULL, (int64_t)whole)) goto fail_vol;
        box->done = 1;
        goto frame;
    }
    if (ncomp == 1) {
        vol = umbra_volume_new(type, dims);
        if (!vol) { um_error_prefix(path); goto done; }
        out = vol->data;
    } else {
        char need[VTI_NAME + 4200];
        snprintf(need, sizeof need, "'%s' (%lld x %lld x %lld %s tuples of %lld)", path, (long long)dims[0],
                 (long long)dims[1], (long long)dims[2], umbra_type_name(type), (long long)ncomp);
        if (um_check_alloc((uint64_t)whole * vsize, need)) goto done;
        if (!(tuples = um_alloc_big((size_t)whole * vsize))) { fail(&v, "out of memory"); goto done; }
        out = tuples;
    }
    for (int p = 0; p < v.npieces; p++) {
        const vti_array *pa = find_array(&v, p, cell, name);
        if (!pa) { fail(&v, "piece %d has no array '%s'", p, name); goto fail_vol; }
        if (!pa->type_ok || pa->type != type || pa->ncomp != ncomp) {
            fail(&v, "array '%s' has different types or components in different pieces", name);
            goto fail_vol;
        }
        int64_t pd[3], po[3], count = piece_size(&v, p, cell, points, pd, po);
        if (count == 0) continue;
        if (v.npieces == 1 && pd[0] == dims[0] && pd[1] == dims[1] && pd[2] == dims[2]) {
            if (decode_array(&v, pa, out, count * ncomp)) goto fail_vol;
            continue;
        }
        tmp = malloc((size_t)count * vsize);
        if (!tmp) { fail(&v, "out of memory"); goto fail_vol; }
        if (decode_array(&v, pa, tmp, count * ncomp)) goto fail_vol;
        for (int64_t z = 0; z < pd[2]; z++)
            for (int64_t y = 0; y < pd[1]; y++) {
                size_t src = (size_t)((z * pd[1] + y) * pd[0]) * vsize;
                size_t dst = (size_t)(((z + po[2]) * dims[1] + (y + po[1])) * dims[0] + po[0]) * vsize;
                memcpy(out + dst, tmp + src, (size_t)pd[0] * vsize);
            }
        free(tmp);
        tmp = NULL;
    }
    if (ncomp > 1 && !(vol = um_io_component_volume(path, tuples, type, ncomp, dims, 0, opt))) goto done;

frame:
    /* World position of the first point (or cell centre). */
    for (int r = 0; r < 3; r++) {
        double o = v.origin[r];
        for (int k = 0; k < 3; k++)
            o += v.dir[r][k] * v.spacing[k] * ((double)lo[k] + (cell && points[k] > 1 ? 0.5 : 0));
        vol->origin[r] = o;
    }
    for (int k = 0; k < 3; k++) {
        double s = v.spacing[k];
        if (s < 0) for (int r = 0; r < 3; r++) v.dir[r][k] = -v.dir[r][k];
        vol->spacing[k] = fabs(s);
    }
    memcpy(vol->directions, v.dir, sizeof v.dir);
    goto done;

fail_vol:
    umbra_volume_free(vol);
    vol = NULL;
done:
    free(tmp);
    free(tuples);
    free(v.arrays);
    free(v.extents);
    um_io_unmap(v.map, v.size);
    return vol;
}
