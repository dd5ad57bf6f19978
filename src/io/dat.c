/* dat.c -- ".dat" text headers of raw volumes, as Voreen and Inviwo write
 * them: one "Key: value" per line, keys in any case.
 *
 *   ObjectFileName: walnut.raw       (Inviwo: RawFile)
 *   Resolution:     128 96 114
 *   SliceThickness: 0.0156 0.0156 0.0156   (Inviwo: Spacing)
 *   Format:         USHORT           (UCHAR, CHAR, USHORT, SHORT, UINT, INT,
 *                                    FLOAT, DOUBLE, or UINT8, INT16, FLOAT32, ...)
 *   ByteOrder:      LittleEndian     (optional; or BigEndian)
 *   ByteOffset:     0                (optional: bytes to skip in the raw file)
 *   Offset:         x y z            (optional, Inviwo: the origin)
 *   BasisVector1..3 (optional, Inviwo: the volume's extent along each axis;
 *                    give the directions, and the spacing when no
 *                    Spacing/SliceThickness is given: |basis| / resolution)
 *
 * Other keys (TaggedFileName, ObjectType, ObjectModel, GridType, DataRange,
 * ...) are ignored, except that ObjectModel must be I (one channel). */
#include "base/files.h"
#include "io/io.h"
#include "umbra.h"

#include <stdio.h>
#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

static char *trim(char *s)
{
    while (*s == ' ' || *s == '\t') s++;
    size_t n = strlen(s);
    while (n && (s[n - 1] == ' ' || s[n - 1] == '\t' || s[n - 1] == '\r')) s[--n] = '\0';
    return s;
}

/* The header's numbers may be separated by commas. */
static int numbers(const char *s, double *out, int n)
{
    return um_io_parse_numbers(s, out, n, 1);
}

static int dat_type(const char *name, umbra_type *t)
{
    static const struct { const char *n; umbra_type t; } map[] = {
        {"UCHAR", UMBRA_UINT8}, {"CHAR", UMBRA_INT8}, {"USHORT", UMBRA_UINT16}, {"SHORT", UMBRA_INT16},
        {"UINT", UMBRA_UINT32}, {"INT", UMBRA_INT32}, {"FLOAT", UMBRA_FLOAT32}, {"DOUBLE", UMBRA_FLOAT64},
        {"UNSIGNED_CHAR", UMBRA_UINT8}, {"UNSIGNED_SHORT", UMBRA_UINT16},
    };
    for (size_t i = 0; i < sizeof map / sizeof map[0]; i++)
        if (!strcasecmp(name, map[i].n)) { *t = map[i].t; return 0; }
    return umbra_type_parse(name, t);
}

umbra_volume *um_read_dat(const char *path, const umbra_load_options *opt)
{
    char *text;
    size_t len;
    if (um_read_file(path, 1u << 20, &text, &len)) return NULL;
    if (memchr(text, '\0', len)) {
        free(text);
        umbra_error_set("'%s' is not a text header (it holds binary data)", path);
        return NULL;
    }
    char file[4096] = "", format[64] = "";
    int64_t dims[3] = {0, 0, 0};
    double spacing[3] = {1, 1, 1}, origin[3] = {0, 0, 0}, basis[3][3];
    int have_dims = 0, have_spacing = 0, big = 0, nbasis = 0;
    int64_t byte_offset = 0;
    umbra_volume *vol = NULL;
    char *line = text, *next;
    int lineno = 0;
    for (; line; line = next) {
        next = strchr(line, '\n');
        if (next) *next++ = '\0';
        lineno++;
        char *s = trim(line);
        if (!*s || *s == '#') continue;
        char *colon = strchr(s, ':');
        if (!colon) {
            umbra_error_set("'%s', line %d: expected \"Key: value\", found \"%.60s\"", path, lineno, s);
            goto done;
        }
        *colon = '\0';
        char *key = trim(s), *val = trim(colon + 1);
        double d[3];
        if (!strcasecmp(key, "ObjectFileName") || !strcasecmp(key, "RawFile")) {
            if (strlen(val) >= sizeof file) {
                umbra_error_set("'%s', line %d: %s is longer than %zu characters", path, lineno, key, sizeof file - 1);
                goto done;
            }
            snprintf(file, sizeof file, "%s", val);
        } else if (!strcasecmp(key, "Resolution") || !strcasecmp(key, "Dimensions")) {
            if (numbers(val, d, 3)) { umbra_error_set("'%s', line %d: Resolution \"%s\" is not three numbers", path, lineno, val); goto done; }
            for (int a = 0; a < 3; a++) {
                if (d[a] != floor(d[a]) || d[a] < 1 || d[a] > 9e15) {
                    umbra_error_set("'%s', line %d: Resolution \"%s\" is not three positive integers", path, lineno, val);
                    goto done;
                }
                dims[a] = (int64_t)d[a];
            }
            have_dims = 1;
        } else if (!strcasecmp(key, "SliceThickness") || !strcasecmp(key, "Spacing")) {
            if (numbers(val, spacing, 3)) { umbra_error_set("'%s', line %d: %s \"%s\" is not three numbers", path, lineno, key, val); goto done; }
            have_spacing = 1;
        } else if (!strcasecmp(key, "Format")) {
            if (strlen(val) >= sizeof format) {
                umbra_error_set("'%s', line %d: Format '%.40s...' is not one umbra holds", path, lineno, val);
                goto done;
            }
            snprintf(format, sizeof format, "%s", val);
        } else if (!strcasecmp(key, "ByteOrder")) {
            if (!strcasecmp(val, "LittleEndian")) big = 0;
            else if (!strcasecmp(val, "BigEndian")) big = 1;
            else { umbra_error_set("'%s', line %d: ByteOrder \"%s\" is neither LittleEndian nor BigEndian", path, lineno, val); goto done; }
        } else if (!strcasecmp(key, "ByteOffset")) {
            if (numbers(val, d, 1) || d[0] < 0 || d[0] != floor(d[0]) || d[0] > 9e15) {
                umbra_error_set("'%s', line %d: ByteOffset \"%s\" is not a byte count", path, lineno, val);
                goto done;
            }
            byte_offset = (int64_t)d[0];
        } else if (!strcasecmp(key, "Offset")) {
            if (numbers(val, origin, 3)) { umbra_error_set("'%s', line %d: Offset \"%s\" is not three numbers", path, lineno, val); goto done; }
        } else if (!strncasecmp(key, "BasisVector", 11) && key[11] >= '1' && key[11] <= '3' && !key[12]) {
            int a = key[11] - '1';
            if (numbers(val, d, 3)) { umbra_error_set("'%s', line %d: %s \"%s\" is not three numbers", path, lineno, key, val); goto done; }
            for (int r = 0; r < 3; r++) basis[r][a] = d[r];
            nbasis |= 1 << a;
        } else if (!strcasecmp(key, "ObjectModel")) {
            if (strcasecmp(val, "I")) {
                umbra_error_set("'%s': ObjectModel %s has several channels; umbra reads one-channel (I) volumes", path, val);
                goto done;
            }
        }
    }
    if (!file[0] || !have_dims || !format[0]) {
        umbra_error_set("'%s' is not a raw-volume header: a .dat needs ObjectFileName (or RawFile), Resolution and Format", path);
        goto done;
    }
    umbra_type type;
    if (dat_type(format, &type)) {
        umbra_error_set("'%s': Format '%s' is not one umbra holds (UCHAR, CHAR, USHORT, SHORT, UINT, INT, FLOAT, DOUBLE)", path, format);
        goto done;
    }
    char *data = um_io_sibling_path(path, file);
    if (!data) goto done;
    vol = um_io_read_raw_file(path, data, byte_offset, dims, type, big, opt->quiet);
    free(data);
    if (!vol) goto done;
    double dir[3][3];
    if (nbasis == 7) {
        memcpy(dir, basis, sizeof dir);
        for (int a = 0; a < 3; a++) {
            double n = sqrt(dir[0][a] * dir[0][a] + dir[1][a] * dir[1][a] + dir[2][a] * dir[2][a]);
            if (!have_spacing && n > 0 && isfinite(n)) spacing[a] = n / (double)dims[a];
        }
        if (!um_io_normalize_directions(dir)) memcpy(vol->directions, dir, sizeof dir);
    }
    for (int a = 0; a < 3; a++) {
        vol->spacing[a] = spacing[a];
        vol->origin[a] = origin[a];
    }
done:
    free(text);
    return vol;
}
