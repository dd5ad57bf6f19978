/* labels_file.c -- umbra_labels_load: a label table from its file. Text
 * tables (.ctbl, ITK-SNAP, JSON) are parsed whole by tf/labels.c; a NIfTI
 * segmentation gives the XML <LabelTable> of its header extension; a 3D
 * Slicer .seg.nrrd its Segment<N>_LabelValue/_Color/_Name header fields. */
#include "base/error.h"
#include "base/files.h"
#include "umbra.h"

#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <unistd.h>
#include <zlib.h>

#define MAX_TABLE_BYTES ((size_t)16 << 20)

static int ends_with(const char *s, const char *suffix)
{
    size_t n = strlen(s), m = strlen(suffix);
    return n >= m && !strcasecmp(s + n - m, suffix);
}

/* Up to max bytes of path, decompressed if gzip; NULL with a message. */
static char *read_head(const char *path, size_t max, size_t *len)
{
    FILE *f = um_open_regular(path);       /* never a FIFO or device */
    if (!f) return NULL;
    int fd = dup(fileno(f));
    fclose(f);
    gzFile gz = fd >= 0 ? gzdopen(fd, "rb") : NULL;
    if (!gz && fd >= 0) close(fd);
    char *buf = gz ? malloc(max + 1) : NULL;
    if (!buf) {
        if (gz) gzclose(gz);
        umbra_error_set(gz ? "out of memory reading '%s'" : "cannot open '%s'", path);
        return NULL;
    }
    int n = gzread(gz, buf, (unsigned)max);
    gzclose(gz);
    if (n < 0) { free(buf); umbra_error_set("cannot read '%s'", path); return NULL; }
    buf[n] = '\0';
    *len = (size_t)n;
    return buf;
}

static uint32_t get32(const unsigned char *p, int swap)
{
    return swap ? (uint32_t)p[3] | (uint32_t)p[2] << 8 | (uint32_t)p[1] << 16 | (uint32_t)p[0] << 24
                : (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
}

/* The first header extension of a NIfTI-1 or -2 file holding a
 * <LabelTable>, parsed. */
static umbra_labels *nifti_labels(const char *path)
{
    size_t len;
    unsigned char *h = (unsigned char *)read_head(path, MAX_TABLE_BYTES, &len);
    if (!h) return NULL;
    umbra_labels *t = NULL;
    int swap = 0;
    size_t hdr = 0, vox = 0;
    if (len >= 4 && (get32(h, 0) == 348 || get32(h, 1) == 348)) {
        swap = get32(h, 0) != 348;
        hdr = 348;
        if (len >= 112) {
            uint32_t bits = get32(h + 108, swap);
            float f;
            memcpy(&f, &bits, sizeof f);
            vox = f >= 352 && f < 1e9f ? (size_t)f : 0;
        }
    } else if (len >= 4 && (get32(h, 0) == 540 || get32(h, 1) == 540)) {
        swap = get32(h, 0) != 540;
        hdr = 540;
        if (len >= 176) {
            uint64_t lo = get32(h + 168, swap), hi = get32(h + 172, swap);
            uint64_t v = swap ? (lo << 32 | hi) : (hi << 32 | lo);
            vox = v >= 544 && v < ((uint64_t)1 << 40) ? (size_t)v : 0;
        }
    } else {
        umbra_error_set("'%s' is not a NIfTI file", path);
        goto done;
    }
    if (vox == 0 || vox > len) vox = len;       /* a .hdr of a pair: extensions to its end */
    /* extender[0] != 0: extensions of (esize, ecode, data) follow, to vox_offset. */
    size_t at = hdr + 4;
    if (len < at || h[hdr] == 0) { umbra_error_set("'%s' has no header extension, so no label table", path); goto done; }
    while (at + 8 <= vox) {
        uint32_t esize = get32(h + at, swap);
        if (esize < 16 || esize % 16 || esize > vox - at) break;
        const char *data = (const char *)h + at + 8;
        size_t n = esize - 8;
        while (n && data[n - 1] == '\0') n--;       /* the padding */
        const char *lt = NULL;
        for (size_t i = 0; i + 11 <= n && !lt; i++)
            if (!memcmp(data + i, "<LabelTable", 11)) lt = data + i;
        if (lt) {
            char what[4200];
            snprintf(what, sizeof what, "'%s' (its header extension)", path);
            t = umbra_labels_parse(data, n, what);
            goto done;
        }
        at += esize;
    }
    umbra_error_set("'%s' has no label table in its header extensions", path);
done:
    free(h);
    return t;
}

/* A Slicer .seg.nrrd's segments from its header's key:=value fields. */
static umbra_labels *seg_nrrd_labels(const char *path)
{
    size_t len;
    char *h = read_head(path, (size_t)1 << 20, &len);
    if (!h) return NULL;
    char *end = strstr(h, "\n\n");                /* the header ends at a blank line */
    if (end) end[1] = '\0';
    enum { MAX_SEG = 4096 };
    struct { long value; double c[3]; char name[64]; int have; } *seg = calloc(MAX_SEG, sizeof *seg);
    if (!seg) { free(h); umbra_error_set("out of memory reading '%s'", path); return NULL; }
    int nseg = 0;
    for (char *line = strtok(h, "\n"); line; line = strtok(NULL, "\n")) {
        int i, used = 0;
        char field[32];
        if (sscanf(line, "Segment%d_%31[A-Za-z]:=%n", &i, field, &used) < 2 || !used || i < 0 || i >= MAX_SEG) continue;
        const char *v = line + used;
        if (!strcmp(field, "LabelValue")) { seg[i].value = strtol(v, NULL, 10); seg[i].have |= 1; }
        else if (!strcmp(field, "Color") && sscanf(v, "%lf %lf %lf", &seg[i].c[0], &seg[i].c[1], &seg[i].c[2]) == 3) seg[i].have |= 2;
        else if (!strcmp(field, "Name")) { snprintf(seg[i].name, sizeof seg[i].name, "%s", v); seg[i].have |= 4; }
        if (i + 1 > nseg) nseg = i + 1;
    }
    free(h);
    /* As JSON, through the one parser that checks ranges and duplicates. */
    size_t cap = 64 + (size_t)nseg * 256, n = 0;
    char *json = malloc(cap);
    umbra_labels *t = NULL;
    if (!json) { free(seg); umbra_error_set("out of memory reading '%s'", path); return NULL; }
    n += (size_t)snprintf(json + n, cap - n, "{");
    int count = 0;
    for (int i = 0; i < nseg; i++) {
        if ((seg[i].have & 3) != 3) continue;
        char name[130];
        size_t k = 0;
        for (const char *s = seg[i].name; *s && k < sizeof name - 2; s++)
            if (*s != '"' && *s != '\\' && (unsigned char)*s >= 32) name[k++] = *s;
        name[k] = '\0';
        n += (size_t)snprintf(json + n, cap - n, "%s\"%ld\": [%.9g, %.9g, %.9g, 1, \"%s\"]", count++ ? ", " : "",
                              seg[i].value, seg[i].c[0], seg[i].c[1], seg[i].c[2], name);
    }
    snprintf(json + n, cap - n, "}");
    free(seg);
    if (!count) umbra_error_set("'%s' has no segments (Segment<N>_LabelValue and _Color fields)", path);
    else {
        char what[4200];
        snprintf(what, sizeof what, "'%s' (its segments)", path);
        t = umbra_labels_parse(json, strlen(json), what);
    }
    free(json);
    return t;
}

umbra_labels *umbra_labels_load(const char *path)
{
    if (ends_with(path, ".nii") || ends_with(path, ".nii.gz") || ends_with(path, ".hdr"))
        return nifti_labels(path);
    if (ends_with(path, ".nrrd") || ends_with(path, ".nhdr")) return seg_nrrd_labels(path);
    size_t len;
    char *text = read_head(path, MAX_TABLE_BYTES, &len);
    if (!text) return NULL;
    umbra_labels *t = NULL;
    if (len == MAX_TABLE_BYTES) {
        umbra_error_set("'%s' is over 16 MiB: not a label table", path);
    } else {
        char what[4200];
        snprintf(what, sizeof what, "'%s'", path);
        t = umbra_labels_parse(text, len, what);
    }
    free(text);
    return t;
}
