/* mutator.c -- a structure-aware LLVMFuzzerCustomMutator for the targets
 * whose input is a text header: NRRD and VVD/DAT/MetaImage/VTK legacy
 * (key/value lines) and VTI/VVD (XML attributes). Byte-level mutations
 * rarely produce a header that still parses but holds a dangerous value
 * (sizes of 2^31, a spacing of NaN, a 50 kB file name), so this one parses
 * the header into fields, changes one field's value by name -- to a number
 * at a type's edge, a non-finite or denormal float, a very long string, a
 * value of the wrong type -- or duplicates or drops a field, and writes the
 * file back. For compressed payloads (gzip/zlib NRRD, MetaImage
 * CompressedData, VTI zlib blocks inline in base64 or appended raw) it
 * inflates, mutates the plain bytes and compresses again, so that the code
 * past the decompressor sees bytes that survive zlib's checks. Otherwise,
 * and for a third of the calls, libFuzzer's own mutator runs.
 *
 * Linked only into the libFuzzer binaries (LLVMFuzzerMutate exists only
 * there). FUZZ_DIALECT selects how a header is split into fields: */
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#define D_COLON 1  /* NRRD "key: value", "key:=value"; DAT "Key: value" */
#define D_EQUALS 2 /* MetaImage "Key = Value" */
#define D_SPACE 3  /* VTK legacy "KEYWORD values..." */
#define D_XML 4    /* VVD, VTI: name="value" attributes */
#ifndef FUZZ_DIALECT
#error "FUZZ_DIALECT must be one of D_COLON, D_EQUALS, D_SPACE, D_XML"
#endif

size_t LLVMFuzzerMutate(uint8_t *data, size_t size, size_t max_size);
size_t LLVMFuzzerCustomMutator(uint8_t *data, size_t size, size_t max_size, unsigned int seed);

/* Payloads are inflated at most to this (inputs are at most 64 kB; a zip
 * bomb would make every mutation slow). */
#define PLAIN_MAX (1u << 20)

static uint64_t rng_state;
static unsigned rnd(unsigned n)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return n ? (unsigned)(rng_state % n) : 0;
}

typedef struct { uint8_t *p; size_t n, cap; int bad; } buf;

static void put(buf *b, const void *s, size_t n)
{
    if (b->bad || n == 0) return;
    if (b->n + n > b->cap) {
        size_t cap = (b->n + n) * 2 + 64;
        uint8_t *p = realloc(b->p, cap);
        if (!p) { b->bad = 1; return; }
        b->p = p;
        b->cap = cap;
    }
    memcpy(b->p + b->n, s, n);
    b->n += n;
}
static void puts_(buf *b, const char *s) { put(b, s, strlen(s)); }

/* Values at the edges: of int32/uint32/int64/uint64, of float and double
 * (overflow to inf on parsing, denormals), non-finite, signed zero. */
static const char *const special[] = {
    "0", "-0", "-1", "1", "-2", "2147483647", "2147483648", "-2147483648", "-2147483649", "4294967295",
    "4294967296", "4294967297", "9223372036854775807", "9223372036854775808", "-9223372036854775808",
    "18446744073709551615", "18446744073709551616", "65535", "65536", "1000000", "1e6", "1e9", "1e30", "3.4e38",
    "3.5e38", "1e308", "1e309", "-1e309", "1e-45", "1e-320", "4.9e-324", "2.2250738585072014e-308", "inf",
    "-inf", "Infinity", "nan", "NaN", "-nan", "0x7fffffff", "0.5", "-0.5", "1.5", "99999999999999999999999",
};
/* Values of the wrong kind for most fields. */
static const char *const wrong[] = {
    "", " ", "abc", "-", "+", ".", "1,2", "1 2", "1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17", "(1,2,3)", "(nan,0,0)",
    "none", "0x", "1e", "1e+", "\"", "\"\"", "%s%s%n", "%d", "%999999999d", "..", "../../../../etc/passwd", "/",
    "/dev/zero", ".", "LIST", "LOCAL", "True", "False", "raw", "gzip", "big", "MET_DOUBLE", "double", "float",
    "unsigned_long", "\t", "\\", "<", "&amp;", "&#0;", "\x01", "\xff\xfe",
};

/* The span of the text header inside the input: for NRRD up to the blank
 * line; for MetaImage through the ElementDataFile line; elsewhere up to the
 * first line holding a byte no text has (where a binary payload begins). */
static size_t header_end(const uint8_t *d, size_t n)
{
    size_t i = 0;
    while (i < n) {
        size_t e = i;
        int binary = 0;
        while (e < n && d[e] != '\n') {
            if ((d[e] < 9 || (d[e] > 13 && d[e] < 32)) && FUZZ_DIALECT != D_XML) binary = 1;
            e++;
        }
        if (binary) return i;
        size_t len = e - i;
        if (len && d[i + len - 1] == '\r') len--;
        if (FUZZ_DIALECT == D_COLON && len == 0 && n >= 4 && !memcmp(d, "NRRD", 4)) return e < n ? e + 1 : n;
        if (FUZZ_DIALECT == D_EQUALS && len >= 15 && !memcmp(d + i, "ElementDataFile", 15))
            return e < n ? e + 1 : n;
        i = e < n ? e + 1 : n;
    }
    return n;
}

/* A field: the whole line (or attribute) and its value inside it. */
typedef struct { size_t start, end, vstart, vend; } field;
#define MAX_FIELDS 512

static int find_fields(const uint8_t *d, size_t n, field *f)
{
    int nf = 0;
    if (FUZZ_DIALECT == D_XML) {
        for (size_t i = 0; i + 1 < n && nf < MAX_FIELDS; i++) {
            if (d[i] != '=' || d[i + 1] != '"') continue;
            size_t k = i;
            while (k > 0 && (d[k - 1] == '_' || d[k - 1] == '.' || d[k - 1] == ':' || (d[k - 1] >= '0' && d[k - 1] <= '9') ||
                             ((d[k - 1] | 32) >= 'a' && (d[k - 1] | 32) <= 'z'))) k--;
            size_t v = i + 2, e = v;
            while (e < n && d[e] != '"') e++;
            if (e >= n || k == i) continue;
            f[nf++] = (field){k, e + 1, v, e};
            i = e;
        }
        return nf;
    }
    size_t i = 0;
    while (i < n && nf < MAX_FIELDS) {
        size_t e = i;
        while (e < n && d[e] != '\n') e++;
        size_t le = e;
        if (le > i && d[le - 1] == '\r') le--;
        size_t v = i;
        if (FUZZ_DIALECT == D_COLON) {
            while (v < le && d[v] != ':') v++;
            if (v < le) { v++; if (v < le && d[v] == '=') v++; } else v = i;
        } else if (FUZZ_DIALECT == D_EQUALS) {
            while (v < le && d[v] != '=') v++;
            v = v < le ? v + 1 : i;
        } else {
            while (v < le && d[v] != ' ') v++;
            if (v >= le) v = i;
        }
        while (v < le && d[v] == ' ') v++;
        if (le > i) f[nf++] = (field){i, e < n ? e + 1 : n, v, le};
        i = e < n ? e + 1 : n;
    }
    return nf;
}

/* A string for a value: a special number, a wrong-typed token, or a long
 * run (1 kB to 100 kB, within what the input may grow by). */
static void new_value(buf *b, const uint8_t *old, size_t oldn, size_t room)
{
    switch (rnd(4)) {
    case 0: puts_(b, special[rnd(sizeof special / sizeof *special)]); break;
    case 1: puts_(b, wrong[rnd(sizeof wrong / sizeof *wrong)]); break;
    case 2: {
        size_t len = 1000 + rnd(99000);
        if (len > room) len = room;
        static const char fill[] = "9a0 ./x%-";
        if (oldn && rnd(2)) {
            for (size_t k = 0; k + oldn <= len; k += oldn) put(b, old, oldn);
        } else {
            char c = fill[rnd(sizeof fill - 1)];
            for (size_t k = 0; k < len; k++) put(b, &c, 1);
        }
        break;
    }
    default: { /* the old value with one whitespace-separated token replaced */
        size_t ntok = 0;
        for (size_t k = 0; k < oldn; k++)
            if (old[k] != ' ' && (k == 0 || old[k - 1] == ' ')) ntok++;
        size_t pick = rnd((unsigned)(ntok ? ntok : 1)), t = 0, k = 0;
        for (; k < oldn; k++) {
            if (old[k] != ' ' && (k == 0 || old[k - 1] == ' ')) {
                if (t++ == pick) break;
            }
        }
        put(b, old, k);
        puts_(b, special[rnd(sizeof special / sizeof *special)]);
        while (k < oldn && old[k] != ' ') k++;
        put(b, old + k, oldn - k);
    }
    }
}

static size_t header_mutation(buf *out, const uint8_t *d, size_t n, size_t max_size)
{
    size_t hend = header_end(d, n);
    static field f[MAX_FIELDS];
    int nf = find_fields(d, hend, f);
    if (nf == 0) return 0;
    field x = f[rnd((unsigned)nf)];
    size_t room = max_size > n ? max_size - n : 0;
    unsigned op = rnd(10);
    if (op == 0) { /* missing */
        put(out, d, x.start);
        put(out, d + x.end, n - x.end);
    } else if (op == 1) { /* duplicated, with the same or another value */
        put(out, d, x.end);
        if (FUZZ_DIALECT == D_XML) puts_(out, " ");
        put(out, d + x.start, x.vstart - x.start);
        if (rnd(2)) new_value(out, d + x.vstart, x.vend - x.vstart, room / 2);
        else put(out, d + x.vstart, x.vend - x.vstart);
        put(out, d + x.vend, x.end - x.vend);
        if (FUZZ_DIALECT != D_XML && (x.end == x.start || d[x.end - 1] != '\n')) puts_(out, "\n");
        put(out, d + x.end, n - x.end);
    } else if (op == 2 && nf > 1) { /* another field's value */
        field y = f[rnd((unsigned)nf)];
        put(out, d, x.vstart);
        put(out, d + y.vstart, y.vend - y.vstart);
        put(out, d + x.vend, n - x.vend);
    } else {
        put(out, d, x.vstart);
        new_value(out, d + x.vstart, x.vend - x.vstart, room);
        put(out, d + x.vend, n - x.vend);
    }
    return out->bad ? 0 : out->n;
}

/* ---- compressed payloads ---- */

__attribute__((unused)) static int inflate_all(const uint8_t *in, size_t n, int wbits, buf *out, size_t *used)
{
    z_stream z;
    memset(&z, 0, sizeof z);
    if (inflateInit2(&z, wbits) != Z_OK) return -1;
    z.next_in = (Bytef *)in;
    z.avail_in = (uInt)n;
    uint8_t tmp[16384];
    int r;
    do {
        z.next_out = tmp;
        z.avail_out = sizeof tmp;
        r = inflate(&z, Z_NO_FLUSH);
        put(out, tmp, sizeof tmp - z.avail_out);
    } while (r == Z_OK && out->n < PLAIN_MAX && !out->bad);
    if (used) *used = n - z.avail_in;
    inflateEnd(&z);
    return (r == Z_STREAM_END || (r == Z_BUF_ERROR && out->n)) && !out->bad ? 0 : -1;
}

__attribute__((unused)) static int deflate_all(const uint8_t *in, size_t n, int wbits, buf *out)
{
    z_stream z;
    memset(&z, 0, sizeof z);
    if (deflateInit2(&z, 1 + (int)rnd(9), Z_DEFLATED, wbits, 8, Z_DEFAULT_STRATEGY) != Z_OK) return -1;
    z.next_in = (Bytef *)in;
    z.avail_in = (uInt)n;
    uint8_t tmp[16384];
    int r;
    do {
        z.next_out = tmp;
        z.avail_out = sizeof tmp;
        r = deflate(&z, Z_FINISH);
        put(out, tmp, sizeof tmp - z.avail_out);
    } while (r == Z_OK);
    deflateEnd(&z);
    return r == Z_STREAM_END && !out->bad ? 0 : -1;
}

/* Mutate plain bytes in place with libFuzzer's mutator (or, a quarter of
 * the time, cut or grow them: sizes that disagree with the header). */
__attribute__((unused)) static void mutate_plain(buf *p)
{
    size_t cap = p->n * 2 + 256;
    if (cap > PLAIN_MAX) cap = PLAIN_MAX;
    if (p->n > cap) p->n = cap;
    uint8_t *q = realloc(p->p, cap);
    if (!q) { p->bad = 1; return; }
    p->p = q;
    p->cap = cap;
    switch (rnd(4)) {
    case 0: p->n = p->n ? rnd((unsigned)p->n) : 0; break;
    case 1: { size_t add = rnd((unsigned)(cap - p->n + 1)); memset(p->p + p->n, rnd(256), add); p->n += add; break; }
    default: for (unsigned k = 1 + rnd(4); k--;) p->n = LLVMFuzzerMutate(p->p, p->n, cap);
    }
}

__attribute__((unused)) static const uint8_t *find(const uint8_t *d, size_t n, const char *s)
{
    size_t m = strlen(s);
    for (size_t i = 0; i + m <= n; i++)
        if (!memcmp(d + i, s, m)) return d + i;
    return NULL;
}

#if FUZZ_DIALECT == D_COLON || FUZZ_DIALECT == D_EQUALS
/* NRRD gzip (and zlib, which Teem does not write but may read) after the
 * blank line; MetaImage CompressedData after the ElementDataFile = LOCAL
 * line, whose CompressedDataSize is kept true half of the time. */
static size_t payload_mutation(buf *out, const uint8_t *d, size_t n)
{
    int nrrd = n >= 4 && !memcmp(d, "NRRD", 4);
    size_t hend = header_end(d, n);
    if (hend >= n) return 0;
    if (nrrd ? !(find(d, hend, "encoding: gz") || find(d, hend, "encoding:gz"))
             : !(find(d, hend, "CompressedData = True") && find(d, hend, "LOCAL")))
        return 0;
    buf plain = {0};
    size_t used = 0;
    if (inflate_all(d + hend, n - hend, nrrd ? 15 + 32 : 15, &plain, &used)) { free(plain.p); return 0; }
    mutate_plain(&plain);
    buf packed = {0};
    int r = plain.bad ? -1 : deflate_all(plain.p, plain.n, nrrd && rnd(4) ? 15 + 16 : 15, &packed);
    free(plain.p);
    if (r) { free(packed.p); return 0; }
    const uint8_t *cs = nrrd ? NULL : find(d, hend, "CompressedDataSize");
    if (cs && rnd(2)) {
        const uint8_t *eol = memchr(cs, '\n', (size_t)(d + hend - cs));
        char line[64];
        snprintf(line, sizeof line, "CompressedDataSize = %zu", packed.n);
        put(out, d, (size_t)(cs - d));
        puts_(out, line);
        put(out, eol, (size_t)(d + hend - eol));
    } else {
        put(out, d, hend);
    }
    put(out, packed.p, packed.n);
    if (rnd(4) == 0) put(out, d + hend + used, n - hend - used); /* what followed the stream */
    free(packed.p);
    return out->bad ? 0 : out->n;
}
#elif FUZZ_DIALECT == D_XML
static const char b64[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

static void b64_encode(buf *out, const uint8_t *s, size_t n)
{
    for (size_t i = 0; i < n; i += 3) {
        uint32_t v = (uint32_t)s[i] << 16 | (i + 1 < n ? (uint32_t)s[i + 1] << 8 : 0) | (i + 2 < n ? s[i + 2] : 0);
        char q[4] = {b64[v >> 18 & 63], b64[v >> 12 & 63], i + 1 < n ? b64[v >> 6 & 63] : '=', i + 2 < n ? b64[v & 63] : '='};
        put(out, q, 4);
    }
}

/* Decodes up to the first '=' group or non-base64 byte after nchars
 * characters; returns the characters consumed. */
static size_t b64_decode(buf *out, const uint8_t *s, size_t n, size_t nchars)
{
    uint32_t v = 0;
    int bits = 0;
    size_t i = 0, seen = 0;
    for (; i < n && seen < nchars; i++) {
        const char *c = s[i] ? strchr(b64, s[i]) : NULL;
        if (s[i] == '=') { seen++; continue; }
        if (!c) { if (s[i] == ' ' || s[i] == '\n' || s[i] == '\r' || s[i] == '\t') continue; break; }
        v = v << 6 | (uint32_t)(c - b64);
        bits += 6;
        seen++;
        if (bits >= 8) { bits -= 8; uint8_t byte = (uint8_t)(v >> bits); put(out, &byte, 1); }
    }
    return i;
}

static uint64_t word(const uint8_t *p, int w, int big)
{
    uint64_t v = 0;
    for (int k = 0; k < w; k++) v |= (uint64_t)p[big ? w - 1 - k : k] << (8 * k);
    return v;
}
static void put_word(buf *b, uint64_t v, int w, int big)
{
    uint8_t q[8];
    for (int k = 0; k < w; k++) q[big ? w - 1 - k : k] = (uint8_t)(v >> (8 * k));
    put(b, q, (size_t)w);
}

/* VTK's zlib layout: nblocks, block size, last block's size, each block's
 * compressed size (w-byte words), then the blocks. Inflates them all from
 * hdr/blocks into plain; returns the bytes of blocks consumed or 0. */
static size_t vtk_inflate(const uint8_t *hdr, size_t nh, const uint8_t *blk, size_t nb, int w, int big, buf *plain)
{
    if (nh < (size_t)(3 * w)) return 0;
    uint64_t nblocks = word(hdr, w, big);
    if (nblocks == 0 || nblocks > 4096 || nh < (3 + nblocks) * (size_t)w) return 0;
    size_t off = 0;
    for (uint64_t k = 0; k < nblocks; k++) {
        uint64_t cs = word(hdr + (3 + k) * (size_t)w, w, big);
        if (cs > nb - off) return 0;
        if (inflate_all(blk + off, (size_t)cs, 15, plain, NULL)) return 0;
        off += (size_t)cs;
    }
    return off;
}

/* Re-compresses plain into blocks of bsize (as VTK does); header and blocks
 * into separate buffers. */
static int vtk_deflate(const buf *plain, size_t bsize, int w, int big, buf *hdr, buf *blk)
{
    if (bsize == 0) bsize = 32768;
    if (rnd(4) == 0) bsize = 1 + rnd(4096);
    size_t nblocks = plain->n ? (plain->n + bsize - 1) / bsize : 1;
    if (nblocks > 4096) return -1;
    size_t *sizes = calloc(nblocks, sizeof *sizes);
    if (!sizes) return -1;
    for (size_t k = 0; k < nblocks; k++) {
        size_t at = k * bsize, len = plain->n - at < bsize ? plain->n - at : bsize;
        size_t before = blk->n;
        if (deflate_all(plain->p + at, len, 15, blk)) { free(sizes); return -1; }
        sizes[k] = blk->n - before;
    }
    size_t last = plain->n - (nblocks - 1) * bsize;
    put_word(hdr, nblocks, w, big);
    put_word(hdr, bsize, w, big);
    put_word(hdr, last == bsize ? 0 : last, w, big);
    for (size_t k = 0; k < nblocks; k++) put_word(hdr, sizes[k], w, big);
    free(sizes);
    return hdr->bad || blk->bad ? -1 : 0;
}

/* A VTI with vtkZLibDataCompressor: the first binary (inline base64,
 * header and blocks encoded separately) DataArray, or an appended raw
 * block holding a single array. */
static size_t payload_mutation(buf *out, const uint8_t *d, size_t n)
{
    if (!find(d, n, "vtkZLibDataCompressor")) return 0;
    int w = find(d, n, "header_type=\"UInt64\"") ? 8 : 4, big = find(d, n, "BigEndian") != NULL;
    buf plain = {0}, hdr = {0}, blk = {0}, raw = {0};
    size_t done = 0;
    const uint8_t *bin = find(d, n, "format=\"binary\"");
    const uint8_t *app = find(d, n, "encoding=\"raw\"");
    if (bin) {
        const uint8_t *gt = memchr(bin, '>', (size_t)(d + n - bin));
        if (!gt) goto out;
        const uint8_t *s = gt + 1, *end = find(s, (size_t)(d + n - s), "</DataArray>");
        if (!end) goto out;
        /* the header first: its word count is in its first word */
        size_t c1 = b64_decode(&raw, s, (size_t)(end - s), (size_t)((3 * w + 2) / 3 * 4));
        if (raw.n < (size_t)w) goto out;
        uint64_t nblocks = word(raw.p, w, big);
        if (nblocks == 0 || nblocks > 4096) goto out;
        raw.n = 0;
        size_t hchars = ((3 + nblocks) * (size_t)w + 2) / 3 * 4;
        c1 = b64_decode(&raw, s, (size_t)(end - s), hchars);
        buf blocks = {0};
        b64_decode(&blocks, s + c1, (size_t)(end - s - c1), (size_t)-1);
        size_t used = vtk_inflate(raw.p, raw.n, blocks.p, blocks.n, w, big, &plain);
        size_t bsize = raw.n >= (size_t)(2 * w) ? (size_t)word(raw.p + w, w, big) : 0;
        free(blocks.p);
        if (!used) goto out;
        mutate_plain(&plain);
        if (plain.bad || vtk_deflate(&plain, bsize, w, big, &hdr, &blk)) goto out;
        put(out, d, (size_t)(s - d));
        b64_encode(out, hdr.p, hdr.n);
        b64_encode(out, blk.p, blk.n);
        put(out, end, (size_t)(d + n - end));
        done = 1;
    } else if (app && find(d, n, "offset=\"0\"") && !find(d, n, "offset=\"1") && !find(d, n, "offset=\"2") &&
               !find(d, n, "offset=\"3") && !find(d, n, "offset=\"4") && !find(d, n, "offset=\"5") &&
               !find(d, n, "offset=\"6") && !find(d, n, "offset=\"7") && !find(d, n, "offset=\"8") &&
               !find(d, n, "offset=\"9")) {
        const uint8_t *u = memchr(app, '_', (size_t)(d + n - app));
        if (!u) goto out;
        const uint8_t *s = u + 1;
        size_t left = (size_t)(d + n - s);
        if (left < (size_t)(3 * w)) goto out;
        uint64_t nblocks = word(s, w, big);
        if (nblocks == 0 || nblocks > 4096 || left < (3 + nblocks) * (size_t)w) goto out;
        size_t hn = (3 + (size_t)nblocks) * (size_t)w;
        size_t used = vtk_inflate(s, hn, s + hn, left - hn, w, big, &plain);
        if (!used) goto out;
        mutate_plain(&plain);
        if (plain.bad || vtk_deflate(&plain, (size_t)word(s + w, w, big), w, big, &hdr, &blk)) goto out;
        put(out, d, (size_t)(s - d));
        put(out, hdr.p, hdr.n);
        put(out, blk.p, blk.n);
        put(out, s + hn + used, left - hn - used);
        done = 1;
    }
out:
    free(plain.p); free(hdr.p); free(blk.p); free(raw.p);
    return done && !out->bad ? out->n : 0;
}
#else
static size_t payload_mutation(buf *out, const uint8_t *d, size_t n) { (void)out; (void)d; (void)n; return 0; }
#endif

size_t LLVMFuzzerCustomMutator(uint8_t *data, size_t size, size_t max_size, unsigned int seed)
{
    /* splitmix64: nearby seeds give unrelated streams */
    uint64_t z = (uint64_t)seed + 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    rng_state = (z ^ (z >> 31)) | 1;
    unsigned op = rnd(6);
    if (op >= 2) {
        buf out = {0};
        size_t n = op <= 3 ? payload_mutation(&out, data, size) : 0;
        if (!n) { out.n = 0; out.bad = 0; n = header_mutation(&out, data, size, max_size); }
        if (n && n <= max_size) {
            memcpy(data, out.p, n);
            free(out.p);
            return n;
        }
        free(out.p);
    }
    return LLVMFuzzerMutate(data, size, max_size);
}
