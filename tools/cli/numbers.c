/* numbers.c -- the option values' parsers (numbers.h). */
#include "numbers.h"
#include "fail.h"

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Numbers are read whole: no copy into a fixed buffer that could cut a
 * long argument, no value that overflows (inf, or beyond a double's range)
 * or is not a number, and each option's range is checked by its caller. */

enum { NUM_OK, NUM_NONE, NUM_RANGE, NUM_INFINITE };

/* One number at s, ending at *end: NUM_OK, NUM_NONE if there is none,
 * NUM_RANGE if it overflows (or underflows) a double, NUM_INFINITE for inf
 * and nan. */
static int scan_double(const char *s, char **end, double *out)
{
    errno = 0;
    double v = strtod(s, end);
    if (*end == s) return NUM_NONE;
    if (errno == ERANGE) return NUM_RANGE;
    if (!isfinite(v)) return NUM_INFINITE;
    *out = v;
    return NUM_OK;
}

static const char *const num_problem[] = {"", "", "is out of range", "is not a finite number"};

int um_cli_parse_number(const char *opt, const char *s, double *out)
{
    char *end;
    double v;
    int st = scan_double(s, &end, &v);
    if (st == NUM_OK && *end == '\0') { *out = v; return 0; }
    if (st != NUM_NONE && *end == '\0') return um_cli_fail("%s: '%s' %s", opt, s, num_problem[st]);
    return um_cli_fail("%s expects a number, not '%s'", opt, s);
}

/* Up to 60 characters of s, for messages about arguments of any length. */
static const char *shown(const char *s, char buf[80])
{
    size_t n = strlen(s);
    if (n <= 60) return s;
    snprintf(buf, 80, "%.28s...%s (%zu characters)", s, s + n - 12, n);
    return buf;
}

/* Exactly n comma-separated numbers, each within [lo, hi]. */
int um_cli_parse_list_in(const char *opt, const char *s, double *out, int n, double lo, double hi)
{
    char show[80];
    const char *p = s;
    for (int i = 0; i < n; i++) {
        char *end;
        double v;
        int st = scan_double(p, &end, &v);
        if (st == NUM_NONE) break;
        if (st != NUM_OK) {
            if (*end != (i == n - 1 ? '\0' : ',')) break;
            return um_cli_fail("%s: value %d of '%s' %s", opt, i + 1, shown(s, show), num_problem[st]);
        }
        if (*end != (i == n - 1 ? '\0' : ',')) break;
        if (v < lo || v > hi)
            return um_cli_fail("%s: value %d of '%s' must be between %g and %g", opt, i + 1, shown(s, show), lo, hi);
        out[i] = v;
        p = end + 1;
        if (i == n - 1) return 0;
    }
    return um_cli_fail("%s expects %d comma-separated numbers, not '%s'", opt, n, shown(s, show));
}

int um_cli_parse_list(const char *opt, const char *s, double *out, int n)
{
    return um_cli_parse_list_in(opt, s, out, n, -DBL_MAX, DBL_MAX);
}

int um_cli_parse_int(const char *opt, const char *s, int lo, int hi, int *out)
{
    double v;
    if (um_cli_parse_number(opt, s, &v)) return 1;
    if (v != floor(v) || v < lo || v > hi) return um_cli_fail("%s expects a whole number from %d to %d, not '%s'", opt, lo, hi, s);
    *out = (int)v;
    return 0;
}

/* Decimal digits only (no sign, no spaces), at most max; 0 or -1. */
static int scan_count(const char *s, const char **end, long long max, long long *out)
{
    long long v = 0;
    const char *p = s;
    for (; *p >= '0' && *p <= '9'; p++) {
        if (v > (max - (*p - '0')) / 10) v = max + 1;    /* saturate: out of range */
        else v = v * 10 + (*p - '0');
    }
    *end = p;
    if (p == s || v > max) return -1;
    *out = v;
    return 0;
}

/* WxH, each side from 1 to 32768. */
int um_cli_parse_size(const char *s, int *w, int *h)
{
    char show[80];
    const char *p;
    long long a, b;
    if (scan_count(s, &p, 32768, &a) || a < 1 || *p != 'x' ||
        scan_count(p + 1, &p, 32768, &b) || b < 1 || *p != '\0')
        return um_cli_fail("--size expects WxH with each side from 1 to 32768, not '%s'", shown(s, show));
    *w = (int)a;
    *h = (int)b;
    return 0;
}

int um_cli_parse_raw(const char *s, umbra_load_options *lo)
{
    char show[80];
    const char *p = s;
    for (int a = 0; a < 3; a++) {
        long long v;
        const char *end;
        if (scan_count(p, &end, INT32_MAX, &v) || v < 1 || *end != ',') {
            while (*end && *end != ',') end++;
            return um_cli_fail("--raw: dimension '%.*s' is not a whole number from 1 to %d (NX,NY,NZ,TYPE[,little|big])",
                        (int)(end - p > 40 ? 40 : end - p), p, INT32_MAX);
        }
        lo->raw_dims[a] = v;
        p = end + 1;
    }
    const char *comma = strchr(p, ',');
    size_t nt = comma ? (size_t)(comma - p) : strlen(p);
    char type[16];
    if (nt >= sizeof type || (memcpy(type, p, nt), type[nt] = '\0', umbra_type_parse(type, &lo->raw_type)))
        return um_cli_fail("--raw: unknown type '%.*s' (uint8 int8 uint16 int16 uint32 int32 float32 float64)",
                    (int)(nt > 40 ? 40 : nt), p);
    if (comma) {
        if (!strcmp(comma + 1, "big")) lo->raw_big_endian = 1;
        else if (strcmp(comma + 1, "little"))
            return um_cli_fail("--raw: byte order must be little or big, not '%s'", shown(comma + 1, show));
    }
    lo->raw = 1;
    return 0;
}

