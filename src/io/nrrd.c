/* nrrd.c -- NRRD volumes (.nrrd with attached data, .nhdr with detached
 * data files) read through Teem's nrrd library.
 *
 * Reading happens in three steps, so that a hostile or broken header
 * cannot make us allocate or read anything unreasonable:
 *   1. our own scan of the header text, for the few things Teem itself
 *      handles unsafely (a "data file:" printf pattern is passed to
 *      sprintf unchecked, "-" means standard input);
 *   2. Teem parses the header alone (skipData): we check the dimension,
 *      type and kinds, that the byte count does not overflow and fits in
 *      memory, and, for raw data, that the data file(s) hold enough bytes;
 *   3. only then Teem reads the data, straight into the buffer of a volume
 *      made by umbra_volume_new (no second copy).
 *
 * Teem's error reports (biff) are global state, and so is its
 * configuration: a mutex serialises the Teem calls. */
#include "base/error.h"
#include "base/vec3.h"
#include "base/mem.h"
#include "base/files.h"
#include "io/io.h"
#include "umbra.h"

#include <stdio.h>
#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <teem/nrrd.h>

/* Real headers are a few hundred bytes; a LIST of thousands of slice files
 * stays far below this. */
#define NRRD_HEADER_MAX (1u << 20)
/* More data files than this in a "data file: pattern min max step" line is
 * not a volume but a mistake (and Teem would open every one of them). */
#define NRRD_MAX_DATA_FILES 1000000
/* Teem's biffAddf formats its messages with vsprintf into a stack buffer
 * of about a kilobyte, and many of them quote a header line, a field's
 * value, the header's path or a data file's path: a longer one overflows
 * it and aborts the process. So no header line may be longer than
 * NRRD_LINE_MAX bytes and no path longer than NRRD_PATH_MAX: a message
 * quoting both stays well below the buffer. */
#define NRRD_LINE_MAX 512
#define NRRD_PATH_MAX 384

pthread_mutex_t um_teem_lock = PTHREAD_MUTEX_INITIALIZER;

/* ------------------------------------------------------------ Teem errors */

/* Copy s into out, collapsing every run of white space (newlines too) into
 * one blank and dropping trailing blanks and '!'. */
static void collapse_space(const char *s, size_t n, char *out, size_t cap)
{
    size_t o = 0;
    int blank = 0;
    for (size_t i = 0; i < n && s[i] && o + 1 < cap; i++) {
        if (isspace((unsigned char)s[i])) { blank = o > 0; continue; }
        if (blank && o + 2 < cap) out[o++] = ' ';
        blank = 0;
        out[o++] = s[i];
    }
    while (o > 0 && (out[o - 1] == '!' || out[o - 1] == ' ')) o--;
    out[o] = '\0';
}

/* One biff line is "[nrrd] function: message"; return where the message
 * starts (after the key in brackets and the function name). */
static const char *biff_message_start(const char *line, const char *end)
{
    const char *p = line;
    if (*p == '[') {
        const char *q = memchr(p, ']', (size_t)(end - p));
        if (q) p = q + 1;
    }
    while (p < end && *p == ' ') p++;
    const char *q = p;
    while (q < end && (isalnum((unsigned char)*q) || *q == '_')) q++;
    if (q > p && q < end && *q == ':') p = q + 1;
    while (p < end && *p == ' ') p++;
    return p;
}

/* Teem stacks its report outermost first ("nrrdLoad: trouble reading",
 * "nrrdRead: trouble", ...) and the innermost line says what is actually
 * wrong. Keep the last line that says something, as one sentence. */
static void biff_innermost(const char *err, char *out, size_t cap)
{
    out[0] = '\0';
    const char *line = err;
    while (*line) {
        const char *end = strchr(line, '\n');
        if (!end) end = line + strlen(line);
        const char *msg = biff_message_start(line, end);
        char tmp[512];
        collapse_space(msg, (size_t)(end - msg), tmp, sizeof tmp);
        if (tmp[0] && strcmp(tmp, "trouble") != 0) snprintf(out, cap, "%s", tmp);
        line = *end ? end + 1 : end;
    }
}

/* Turn Teem's pending error report into our one-sentence message;
 * `doing` says which step failed. */
static void set_teem_error(const char *path, const char *doing)
{
    char *err = biffGetDone(NRRD);
    char msg[512];
    biff_innermost(err ? err : "", msg, sizeof msg);
    free(err);
    umbra_error_set("'%s': %s: %s", path, doing, msg[0] ? msg : "Teem gave no reason");
}

/* ------------------------------------------------- our own header scan */

/* The header ends at the first empty line ("\n\n" or "\n\r\n"); its
 * length up to there, or n (and *ended = 0) if there is none. */
static size_t header_length(const char *buf, size_t n, int *ended)
{
    *ended = 1;
    for (size_t i = 0; i + 1 < n; i++) {
        if (buf[i] != '\n') continue;
        if (buf[i + 1] == '\n' || (buf[i + 1] == '\r' && i + 2 < n && buf[i + 2] == '\n')) return i + 1;
    }
    *ended = 0;
    return n;
}

/* Read the header text: everything up to the blank line that ends it (the
 * data follows in an attached .nrrd), or the whole file (a detached .nhdr).
 * The result is NUL-terminated and malloc'd. */
static int read_header_text(const char *path, char **text, size_t *got_out, int *whole)
{
    int64_t size = um_file_size(path);
    if (size < 0) return -1;
    size_t want = size > NRRD_HEADER_MAX ? NRRD_HEADER_MAX : (size_t)size;
    FILE *f = um_open_regular(path);
    if (!f) return -1;
    char *buf = malloc(want + 1);
    if (!buf) { fclose(f); return umbra_error_set("out of memory reading '%s'", path); }
    size_t got = fread(buf, 1, want, f);
    fclose(f);
    buf[got] = '\0';
    int ended;
    size_t hlen = header_length(buf, got, &ended);
    if (!ended && (int64_t)got < size) {
        free(buf);
        return umbra_error_set("'%s': the NRRD header does not end within its first %u bytes",
                               path, NRRD_HEADER_MAX);
    }
    if (memchr(buf, '\0', hlen)) {
        free(buf);
        return umbra_error_set("'%s': the NRRD header contains a NUL byte", path);
    }
    buf[hlen] = '\0';
    *text = buf;
    *got_out = got;             /* what follows the header stays in buf */
    *whole = (int64_t)got == size;
    return 0;
}

/* Field names are matched as Teem does, loosely: "data file", "datafile". */
static int field_is(const char *key, size_t n, const char *name)
{
    size_t j = 0;
    for (size_t i = 0; i < n; i++) {
        if (key[i] == ' ' || key[i] == '_' || key[i] == '\t') continue;
        if (!name[j] || tolower((unsigned char)key[i]) != name[j]) return 0;
        j++;
    }
    return name[j] == '\0';
}

/* A "data file: FORMAT MIN MAX STEP [DIM]" pattern goes to sprintf inside
 * Teem with only its first conversion checked, into a buffer sized for
 * ten digits. Accept exactly one %d with an optional 0 flag and a width of
 * at most 10, and nothing else with a '%'. */
static int check_pattern(const char *path, const char *fmt, size_t n)
{
    int conversions = 0;
    for (size_t i = 0; i < n; i++) {
        if (fmt[i] != '%') continue;
        size_t j = i + 1;
        if (j < n && fmt[j] == '0') j++;
        int width = 0, digits = 0;
        while (j < n && isdigit((unsigned char)fmt[j]) && digits < 3) {
            width = width * 10 + (fmt[j] - '0');
            j++;
            digits++;
        }
        if (j >= n || fmt[j] != 'd' || width > 10 || ++conversions > 1)
            return umbra_error_set("'%s': the data file pattern '%.*s' must contain exactly one %%d "
                                   "(optionally %%0Nd with N at most 10) and no other '%%'",
                                   path, (int)n, fmt);
        i = j;
    }
    if (conversions != 1)
        return umbra_error_set("'%s': the data file pattern '%.*s' must contain exactly one %%d",
                               path, (int)n, fmt);
    return 0;
}

/* The name a checked pattern (its first n bytes: exactly one %d, or %0Nd,
 * see check_pattern) gives for number num, expanded by hand. */
static void expand_pattern(const char *fmt, size_t n, long num, char *out, size_t cap)
{
    const char *pct = memchr(fmt, '%', n);
    if (!pct) { snprintf(out, cap, "%.*s", (int)n, fmt); return; }
    int zero = pct[1] == '0';
    const char *q = pct + 1 + zero;
    int width = 0;
    while (isdigit((unsigned char)*q)) width = width * 10 + (*q++ - '0');
    snprintf(out, cap, zero ? "%.*s%0*ld%.*s" : "%.*s%*ld%.*s", (int)(pct - fmt), fmt, width, num,
             (int)(fmt + n - q - 1), q + 1);
}

/* How many files MIN..MAX in steps of STEP names, as Teem counts them (it
 * loops while the index has not passed MAX). */
static long pattern_count(long min, long max, long step)
{
    if (step == 0 || (step > 0 && max < min) || (step < 0 && max > min)) return 0;
    return (max - min) / step + 1;
}

/* Check the MIN MAX STEP of a data file pattern: Teem counts with int
 * arithmetic that would overflow near INT_MAX and open every file. */
static int check_pattern_range(const char *path, const char *args, long v[3])
{
    char *end;
    const char *p = args;
    for (int k = 0; k < 3; k++) {
        errno = 0;
        v[k] = strtol(p, &end, 10);
        if (end == p || errno == ERANGE || (*end && *end != ' ' && *end != '\t') ||
            v[k] < -1000000000L || v[k] > 1000000000L)
            return umbra_error_set("'%s': the data file pattern needs MIN MAX STEP as whole numbers "
                                   "of at most 10^9", path);
        p = end;
    }
    long count = pattern_count(v[0], v[1], v[2]);
    if (count < 1 || count > NRRD_MAX_DATA_FILES)
        return umbra_error_set("'%s': the data file pattern from %ld to %ld in steps of %ld does not "
                               "give between 1 and %d files", path, v[0], v[1], v[2], NRRD_MAX_DATA_FILES);
    return 0;
}

/* A data file name as Teem resolves it (relative to the header's folder)
 * must be short enough for Teem to quote (NRRD_PATH_MAX), and, when it
 * exists, a regular file: Teem's fopen of a FIFO would wait for a writer
 * forever. A file that does not exist is left to Teem to report. */
static int check_data_path(const char *path, const char *name)
{
    char *full = um_io_sibling_path(path, name);
    if (!full) return -1;
    int rc = 0;
    struct stat st;
    if (strlen(full) > NRRD_PATH_MAX)
        rc = umbra_error_set("'%s': the data file name '%.60s...' is %zu bytes long with its folder; "
                             "umbra reads NRRD data files whose paths are at most %d bytes",
                             path, name, strlen(full), NRRD_PATH_MAX);
    else if (stat(full, &st) == 0 && !S_ISREG(st.st_mode))
        rc = (int)um_io_data_file_size(path, full);      /* -1, and says what it is */
    free(full);
    return rc;
}

/* Every file a data file pattern names (at most NRRD_MAX_DATA_FILES). */
static int check_pattern_files(const char *path, const char *fmt, size_t n, const long v[3])
{
    long count = pattern_count(v[0], v[1], v[2]);
    for (long i = 0; i < count; i++) {
        char name[NRRD_PATH_MAX + 64];
        expand_pattern(fmt, n, v[0] + i * v[2], name, sizeof name);
        if (check_data_path(path, name)) return -1;
    }
    return 0;
}

/* The value of a "data file:" field: a name, "LIST [DIM]" (names follow on
 * the next lines) or "PATTERN MIN MAX STEP [DIM]". Sets *is_list. */
static int check_data_file(const char *path, const char *value, int *is_list)
{
    size_t first = strcspn(value, " \t");
    *is_list = first == 4 && !strncmp(value, "LIST", 4);
    if (*is_list) return 0;
    if (first == 1 && value[0] == '-')
        return umbra_error_set("'%s': 'data file: -' (voxel data from standard input) is not supported", path);
    /* Teem takes the value as a pattern when it has a '%' followed by
     * digits and 'd'; as a plain name otherwise (never through printf). */
    const char *pct = strchr(value, '%');
    const char *q = pct ? pct + 1 : NULL;
    while (q && isdigit((unsigned char)*q)) q++;
    if (!pct || (*q != 'd' && !strchr(q, '%'))) return check_data_path(path, value);
    long range[3];
    if (check_pattern(path, value, first) || check_pattern_range(path, value + first, range)) return -1;
    return check_pattern_files(path, value, first, range);
}

/* "sizes:" values must be whole numbers >= 1 whose product (times 8 bytes)
 * does not overflow; Teem reads "-4" as 0 and then reports a zero size,
 * which is confusing. */
static int check_sizes(const char *path, const char *value)
{
    const char *p = value;
    uint64_t count = 1;
    for (int axis = 0; *p; axis++) {
        p += strspn(p, " \t");
        if (!*p) break;
        size_t n = strcspn(p, " \t");
        int ok = 1;
        for (size_t i = 0; i < n; i++) ok = ok && isdigit((unsigned char)p[i]);
        errno = 0;
        unsigned long long v = ok ? strtoull(p, NULL, 10) : 0;
        if (!ok || v < 1)
            return umbra_error_set("'%s': size '%.*s' of axis %d is not a whole number of at least 1",
                                   path, (int)(n > 40 ? 40 : n), p, axis);
        if (errno == ERANGE || !um_mul_u64(count, v, &count) || count > (uint64_t)INT64_MAX / 8)
            return umbra_error_set("'%s': sizes %s are absurdly large", path, value);
        p += n;
    }
    return 0;
}

/* One header line "field: value". */
static int check_header_line(const char *path, char *line, int *in_list, int *have_dim)
{
    size_t len = strlen(line);
    if (len && line[len - 1] == '\r') line[--len] = '\0';
    if (len > NRRD_LINE_MAX)
        return umbra_error_set("'%s': a NRRD header line is %zu bytes long (\"%.40s...\"); umbra reads "
                               "lines of at most %d bytes", path, len, line, NRRD_LINE_MAX);
    if (*in_list) {
        /* Each line after "data file: LIST" names a data file. */
        if (!strcmp(line, "-"))
            return umbra_error_set("'%s': a data file named '-' (standard input) is not supported", path);
        return check_data_path(path, line);
    }
    if (line[0] == '#' || strstr(line, ":=")) return 0;    /* comment, key/value */
    char *colon = strchr(line, ':');
    if (!colon) return 0;       /* Teem will say what is wrong with it */
    const char *value = colon + 1 + strspn(colon + 1, " \t");
    size_t klen = (size_t)(colon - line);
    if (field_is(line, klen, "dimension")) *have_dim = 1;
    /* Teem refuses a data file before the dimension, and leaks its LIST
     * when it does: refuse it first. */
    if (field_is(line, klen, "datafile") && !*have_dim)
        return umbra_error_set("'%s': the \"data file\" field comes before \"dimension\"", path);
    if (field_is(line, klen, "datafile")) return check_data_file(path, value, in_list);
    if (field_is(line, klen, "sizes")) return check_sizes(path, value);
    return 0;
}

/* Step 1: our own look at the header, before Teem sees it. */
static int prescan_header(const char *path)
{
    if (strlen(path) > NRRD_PATH_MAX)
        return umbra_error_set("'%.60s...': the path is %zu bytes long; umbra reads NRRD files whose paths "
                               "are at most %d bytes", path, strlen(path), NRRD_PATH_MAX);
    char *text = NULL;
    size_t got = 0;
    int whole = 0;
    if (read_header_text(path, &text, &got, &whole)) return -1;
    size_t hlen = strlen(text);
    /* (buf[hlen] was the newline of the blank line that ends the header.) */
    int ends_with_newline = got > 0 && (got - 1 == hlen || text[got - 1] == '\n');
    /* The magic must be the whole first line: Teem reads a file whose first
     * line is anything else ("NRRD0002nan") as another format (plain text
     * numbers, PNM, ...), and leaks doing so. */
    if (strncmp(text, "NRRD000", 7) || !isdigit((unsigned char)text[7]) ||
        (text[8] != '\n' && !(text[8] == '\r' && text[9] == '\n'))) {
        free(text);
        return umbra_error_set("'%s' is not a NRRD file (its first line is not NRRD000x)", path);
    }
    int rc = 0, in_list = 0, have_dim = 0;
    char *save = NULL;
    for (char *line = strtok_r(text, "\n", &save); line && !rc; line = strtok_r(NULL, "\n", &save))
        rc = check_header_line(path, line, &in_list, &have_dim);
    /* Teem reads the file names of a LIST to the end of the file, past the
     * blank line: they must all be text (a NUL byte makes Teem read past
     * its line buffer), and checked like the others. */
    /* A LIST whose last line has no newline makes Teem read past that
     * line's buffer (found by fuzz_nrrd). */
    if (!rc && in_list && !ends_with_newline)
        rc = umbra_error_set("'%s': the LIST of data files does not end with a newline", path);
    if (!rc && in_list && hlen + 1 < got) {
        if (!whole)
            rc = umbra_error_set("'%s': the LIST of data files goes on past %u bytes", path, NRRD_HEADER_MAX);
        else if (memchr(text + hlen + 1, '\0', got - hlen - 1))
            rc = umbra_error_set("'%s': the LIST of data files contains a NUL byte", path);
        for (char *line = strtok_r(text + hlen + 1, "\n", &save); line && !rc; line = strtok_r(NULL, "\n", &save))
            rc = check_header_line(path, line, &in_list, &have_dim);
    }
    free(text);
    return rc;
}

/* ------------------------------------------------ checks on Teem's header */

static int map_type(const char *path, int t, umbra_type *out)
{
    switch (t) {
    case nrrdTypeChar:   *out = UMBRA_INT8; return 0;
    case nrrdTypeUChar:  *out = UMBRA_UINT8; return 0;
    case nrrdTypeShort:  *out = UMBRA_INT16; return 0;
    case nrrdTypeUShort: *out = UMBRA_UINT16; return 0;
    case nrrdTypeInt:    *out = UMBRA_INT32; return 0;
    case nrrdTypeUInt:   *out = UMBRA_UINT32; return 0;
    case nrrdTypeFloat:  *out = UMBRA_FLOAT32; return 0;
    case nrrdTypeDouble: *out = UMBRA_FLOAT64; return 0;
    case nrrdTypeLLong:
    case nrrdTypeULLong:
        return umbra_error_set("'%s': 64-bit integer voxels (type %s) are not supported; "
                               "convert them to double or to a 32-bit type", path, airEnumStr(nrrdType, t));
    case nrrdTypeBlock:
        return umbra_error_set("'%s': voxels of type 'block' (opaque records) are not supported", path);
    default:
        return umbra_error_set("'%s': unknown NRRD voxel type %d", path, t);
    }
}

/* What the header's axes hold: up to three spatial axes (the volume's x,
 * y, z; a 2D image is one slice) and at most one axis of components,
 * first (interleaved tuples) or last (one block per component). */
typedef struct {
    int64_t dims[3];
    int spatial[3];             /* the NRRD axis of x, y, z (-1: none, nz = 1) */
    int comp_axis;              /* -1: scalar */
    int64_t ncomp;              /* 1 when scalar */
    char what[64];              /* the component axis, for messages */
} nrrd_layout;

static int component_kind(int kind) { return kind != nrrdKindUnknown && !nrrdKindIsDomain(kind); }

/* No kind and no space direction: in a 4D NRRD such an axis of 2..8
 * samples, first or last, holds components (as ITK writes vectors). */
static int domainless(const Nrrd *n, unsigned a)
{
    if (n->axis[a].kind != nrrdKindUnknown || n->axis[a].size < 2 || n->axis[a].size > 8) return 0;
    for (unsigned r = 0; r < n->spaceDim && r < NRRD_SPACE_DIM_MAX; r++)
        if (isfinite(n->axis[a].spaceDirection[r])) return 0;
    return 1;
}

static int check_shape(const char *path, const Nrrd *n, nrrd_layout *l)
{
    memset(l, 0, sizeof *l);
    l->comp_axis = -1;
    l->ncomp = 1;
    if (n->dim < 2 || n->dim > 4) {
        char sizes[160] = "";
        for (unsigned a = 0; a < n->dim && strlen(sizes) < 120; a++)
            snprintf(sizes + strlen(sizes), sizeof sizes - strlen(sizes), "%s%zu", a ? " " : "", n->axis[a].size);
        return umbra_error_set("'%s' is %u-dimensional (sizes %s); umbra reads 3D volumes (or a 2D image as one "
                               "slice), with at most one axis of components, first or last",
                               path, n->dim, sizes);
    }
    const unsigned last = n->dim - 1;
    if (n->dim >= 3) {
        if (component_kind(n->axis[0].kind)) l->comp_axis = 0;
        else if (component_kind(n->axis[last].kind)) l->comp_axis = (int)last;
        else if (n->dim == 4 && domainless(n, 0)) l->comp_axis = 0;
        else if (n->dim == 4 && domainless(n, last)) l->comp_axis = (int)last;
        for (unsigned a = 1; n->dim == 4 && l->comp_axis < 0 && a < last; a++)
            if (component_kind(n->axis[a].kind))
                return umbra_error_set("'%s': axis %u holds %s components, not positions; umbra reads components "
                                       "from the first or the last axis only", path, a,
                                       airEnumStr(nrrdKind, n->axis[a].kind));
        if (n->dim == 4 && l->comp_axis < 0)
            return umbra_error_set("'%s' is 4-dimensional (sizes %zu %zu %zu %zu) and neither its first nor its last "
                                   "axis holds components (a kind such as vector or RGB-color, or no kind and 2 to "
                                   "8 samples); umbra reads one 3D volume", path, n->axis[0].size, n->axis[1].size,
                                   n->axis[2].size, n->axis[3].size);
    }
    int ns = 0;
    for (unsigned a = 0; a < n->dim; a++) {
        int kind = n->axis[a].kind;
        if (n->axis[a].size < 1 || n->axis[a].size > (size_t)INT64_MAX)
            return umbra_error_set("'%s': axis %u has size %zu", path, a, n->axis[a].size);
        if ((int)a == l->comp_axis) continue;
        if (component_kind(kind))
            return umbra_error_set("'%s': axis %u holds %s components, not positions; umbra reads components "
                                   "from the first or the last axis only", path, a, airEnumStr(nrrdKind, kind));
        l->spatial[ns] = (int)a;
        l->dims[ns++] = (int64_t)n->axis[a].size;
    }
    for (; ns < 3; ns++) { l->spatial[ns] = -1; l->dims[ns] = 1; }
    if (l->comp_axis >= 0) {
        const NrrdAxisInfo *ax = &n->axis[l->comp_axis];
        l->ncomp = (int64_t)ax->size;
        snprintf(l->what, sizeof l->what, "axis %d (%s)", l->comp_axis,
                 ax->kind == nrrdKindUnknown ? "no kind" : airEnumStr(nrrdKind, ax->kind));
    }
    return 0;
}

/* The i-th data file name of a detached header, header-relative unless
 * absolute (as Teem resolves it). The pattern was checked by
 * check_pattern, so only its one %d is expanded, by hand. */
static void data_file_name(const NrrdIoState *nio, unsigned i, char *out, size_t cap)
{
    char name[4096];
    if (nio->dataFNFormat) {
        long num = (long)nio->dataFNMin + (long)i * nio->dataFNStep;
        expand_pattern(nio->dataFNFormat, strlen(nio->dataFNFormat), num, name, sizeof name);
    } else {
        snprintf(name, sizeof name, "%s", nio->dataFN[i]);
    }
    if (name[0] == '/' || !nio->path) snprintf(out, cap, "%s", name);
    else snprintf(out, cap, "%s/%s", nio->path, name);
}

static unsigned data_file_count(const NrrdIoState *nio)
{
    if (nio->dataFNFormat)
        return (unsigned)pattern_count(nio->dataFNMin, nio->dataFNMax, nio->dataFNStep);
    return nio->dataFNArr ? nio->dataFNArr->len : 0;
}

/* Raw data in one file (attached, or one detached file): Teem left it open
 * at the first voxel byte (keepNrrdDataFileOpen), after any line and byte
 * skips, so what remains must hold the whole volume. *extra: how many
 * bytes more than that it holds (a header that may understate its sizes). */
static int check_raw_single(const char *path, const NrrdIoState *nio, int64_t bytes, int64_t *extra)
{
    struct stat st;
    off_t pos = ftello(nio->dataFile);
    if (pos < 0 || fstat(fileno(nio->dataFile), &st) != 0)
        return umbra_error_set("'%s': cannot find where the voxel data starts", path);
    int64_t have = (int64_t)st.st_size - (int64_t)pos;
    *extra = have - bytes;
    if (have >= bytes) return 0;
    char name[4200];
    if (data_file_count(nio) == 0) snprintf(name, sizeof name, "%s", path);
    else data_file_name(nio, 0, name, sizeof name);
    return umbra_error_set("'%s' is truncated: the header gives %lld bytes of raw voxel data but '%s' "
                           "holds only %lld after byte %lld", path, (long long)bytes, name,
                           (long long)(have > 0 ? have : 0), (long long)pos);
}

/* Gzip, hex or ascii data in one file: what is left of it after the header
 * bounds what it can decode to (zlib inflates at most 1032:1, hex takes two
 * characters a byte, ascii at least two a value), so that a small file
 * claiming a large volume is refused before the volume is allocated. */
static int check_coded_single(const char *path, const NrrdIoState *nio, int64_t bytes, size_t vsize)
{
    struct stat st;
    off_t pos = ftello(nio->dataFile);
    if (pos < 0 || fstat(fileno(nio->dataFile), &st) != 0) return 0;
    uint64_t have = st.st_size > pos ? (uint64_t)(st.st_size - pos) : 0, most;
    if (nio->encoding == nrrdEncodingGzip) most = have * 1032 + 1024;
    else if (nio->encoding == nrrdEncodingHex) most = have / 2;
    else if (nio->encoding == nrrdEncodingAscii) most = (have + 1) / 2 * vsize;
    else return 0;
    if ((uint64_t)bytes <= most) return 0;
    return umbra_error_set("'%s' is truncated: its %llu bytes of %s data cannot hold the %lld bytes of voxels "
                           "the header gives", path, (unsigned long long)have, nio->encoding->name, (long long)bytes);
}

/* Raw data spread over several files: each must hold its share of the
 * volume after its skip (or, with byte skip -1, at its end). Line skips
 * count as at least one byte per line. */
static int check_raw_files(const char *path, const NrrdIoState *nio, int64_t bytes)
{
    unsigned count = data_file_count(nio);
    if (count == 0 || bytes % count)
        return umbra_error_set("'%s': %lld bytes of voxel data cannot be split evenly over %u data files",
                               path, (long long)bytes, count);
    int64_t share = bytes / count;
    for (unsigned i = 0; i < count; i++) {
        char name[4200];
        data_file_name(nio, i, name, sizeof name);
        long skip = nio->dataFSkip ? nio->dataFSkip[i] : nio->byteSkip;
        int64_t need = share + (skip > 0 ? skip : 0) + (int64_t)nio->lineSkip;
        int64_t size = um_file_size(name);
        if (size < 0) {
            char why[1024];
            snprintf(why, sizeof why, "%s", umbra_error());
            return umbra_error_set("'%s': %s", path, why);
        }
        if (size < need)
            return umbra_error_set("'%s': data file '%s' (%u of %u) has %lld bytes but needs at least %lld",
                                   path, name, i + 1, count, (long long)size, (long long)need);
    }
    return 0;
}

/* Step 2: Teem reads the header alone; we check it. On success *vol is a
 * zero-filled volume of the right type and dims (its memory checked), or,
 * for components, *tuples a buffer for all of them. */
static int read_and_check_header(const char *path, const umbra_load_options *opt, Nrrd *n, nrrd_layout *layout,
                                 umbra_volume **vol, void **tuples, char *encoding, size_t cap, int64_t *extra,
                                 int *boxed)
{
    NrrdIoState *nio = nrrdIoStateNew();
    if (!nio) return umbra_error_set("'%s': out of memory", path);
    nio->skipData = AIR_TRUE;
    nio->keepNrrdDataFileOpen = AIR_TRUE;   /* to see where the data starts */
    int rc = -1;
    if (nrrdLoad(n, path, nio)) {
        /* nrrdLoad closes the header's FILE when it fails; with attached
         * data that FILE is nio->dataFile too, so it is not ours to close
         * (a detached data file it opened is). */
        if (nio->dataFile == nio->headerFile) nio->dataFile = NULL;
        set_teem_error(path, "cannot read the NRRD header");
        goto done;
    }
    snprintf(encoding, cap, "%s", nio->encoding->name);
    umbra_type type = UMBRA_UINT8;
    if (map_type(path, n->type, &type) || check_shape(path, n, layout)) goto done;
    const int64_t *dims = layout->dims;
    if (um_io_component_check(path, layout->what, layout->ncomp, opt)) goto done;
    int64_t bytes = um_io_tuple_bytes(path, dims, type, layout->ncomp);
    if (bytes < 0) goto done;
    /* For a box (umbra_volume_load_box), scalar data in one file from where
     * the header leaves it is read here, the box's rows only: raw data by
     * rows, gzip data inflated as a stream (um_io_inflate_box), never the
     * whole volume in memory (from components, umbra_volume_load_box cuts
     * the box out of the whole). */
    um_io_box *box = um_io_box_pending();
    const int plain = nio->byteSkip == 0 && nio->lineSkip == 0 && layout->ncomp == 1 && nio->dataFile;
    const int raw = plain && nio->encoding == nrrdEncodingRaw,
              gz = plain && nio->encoding == nrrdEncodingGzip && data_file_count(nio) <= 1;
    if (box && !box->done && (raw || gz)) {
        if (raw ? check_raw_single(path, nio, bytes, extra) : check_coded_single(path, nio, bytes, umbra_type_size(type)))
            goto done;
        char name[4200];
        if (data_file_count(nio) == 0) snprintf(name, sizeof name, "%s", path);
        else data_file_name(nio, 0, name, sizeof name);
        const int big = umbra_type_size(type) > 1 && nio->endian == airEndianBig;
        const int64_t at = (int64_t)ftello(nio->dataFile);
        /* Teem's gzip reader takes one member after another (gzread). */
        *vol = raw ? um_io_read_volume(nio->dataFile, name, at, dims, type, big)
                   : um_io_inflate_box(nio->dataFile, name, at, -1, 0, dims, type, big, 1);
        if (!*vol) goto done;
        *boxed = 1;
        rc = 0;
        goto done;
    }
    char what[4200];
    snprintf(what, sizeof what, "'%s' (%lld x %lld x %lld %s%s)", path, (long long)dims[0],
             (long long)dims[1], (long long)dims[2], umbra_type_name(type),
             layout->ncomp > 1 ? " tuples" : "");
    if (um_check_alloc((uint64_t)bytes, what)) goto done;
    if (nio->encoding == nrrdEncodingRaw) {
        if (nio->dataFile ? check_raw_single(path, nio, bytes, extra) : check_raw_files(path, nio, bytes))
            goto done;
    } else if (nio->dataFile && check_coded_single(path, nio, bytes, umbra_type_size(type))) {
        goto done;
    }
    /* Teem will read into this buffer (step 3): the volume's, or, with
     * components, one of all the tuples (um_alloc_big's huge pages fault
     * in far faster than malloc's; free() takes it, as Teem may). */
    if (layout->ncomp > 1) {
        if (!(*tuples = um_alloc_big((size_t)bytes))) { umbra_error_set("'%s': out of memory", path); goto done; }
        rc = 0;
        goto done;
    }
    *vol = umbra_volume_new(type, dims);
    if (!*vol) { um_error_prefix(path); goto done; }
    rc = 0;
done:
    if (nio->dataFile && nio->dataFile != stdin) fclose(nio->dataFile);
    nio->dataFile = NULL;
    nrrdIoStateNix(nio);
    return rc;
}

/* ------------------------------------------------------ the volume frame */

/* Spacing from "spacings" or the norm of "space directions"; unit
 * directions as columns (of the spatial axes); origin from "space origin". */
static int set_frame(const char *path, const Nrrd *n, const nrrd_layout *l, umbra_volume *vol)
{
    unsigned sdim = n->spaceDim;
    /* The anatomical spaces (their -time forms too: a 3D volume at one
     * time, whose directions' 4th component is 0) are converted to LPS;
     * scanner-xyz and 3D-right/left-handed name no patient axes. */
    const char *code = NULL;
    int timed = 0;
    switch (n->space) {
    case nrrdSpaceRightAnteriorSuperiorTime: timed = 1; /* fall through */
    case nrrdSpaceRightAnteriorSuperior: code = "RAS"; break;
    case nrrdSpaceLeftAnteriorSuperiorTime: timed = 1; /* fall through */
    case nrrdSpaceLeftAnteriorSuperior: code = "LAS"; break;
    case nrrdSpaceLeftPosteriorSuperiorTime: timed = 1; /* fall through */
    case nrrdSpaceLeftPosteriorSuperior: code = "LPS"; break;
    default: break;
    }
    if (timed && sdim == 4) {
        for (unsigned a = 0; a < n->dim; a++)
            if (isfinite(n->axis[a].spaceDirection[3]) && n->axis[a].spaceDirection[3] != 0)
                return umbra_error_set("'%s': axis %u moves in time (space %s): umbra reads one 3D volume", path, a,
                                       airEnumStr(nrrdSpace, n->space));
        sdim = 3;
    }
    if (sdim > 3)
        return umbra_error_set("'%s': a %u-dimensional world space is not supported", path, sdim);
    for (int k = 0; k < 3 && l->spatial[k] >= 0; k++) {
        const unsigned a = (unsigned)l->spatial[k];
        double spacing, dir[NRRD_SPACE_DIM_MAX];
        int status = nrrdSpacingCalculate(n, a, &spacing, dir);
        if (status == nrrdSpacingStatusDirection) {
            vol->spacing[k] = spacing;
            for (int r = 0; r < 3; r++) vol->directions[r][k] = r < (int)sdim ? dir[r] : 0.0;
        } else if (status == nrrdSpacingStatusScalarNoSpace || status == nrrdSpacingStatusScalarWithSpace) {
            vol->spacing[k] = spacing;
        }
        /* nrrdSpacingStatusNone: no spacing given, keep 1. */
    }
    /* A 2D slice placed in 3D space: its normal is the third axis. */
    if (l->spatial[2] < 0 && sdim == 3) {
        double c0[3], c1[3], c2[3];
        for (int r = 0; r < 3; r++) { c0[r] = vol->directions[r][0]; c1[r] = vol->directions[r][1]; }
        v3_cross(c0, c1, c2);
        if (v3_normalize(c2) > 0)
            for (int r = 0; r < 3; r++) vol->directions[r][2] = c2[r];
    }
    double origin[NRRD_SPACE_DIM_MAX];
    if (nrrdSpaceOriginGet(n, origin) > 0)
        for (unsigned r = 0; r < sdim; r++)
            if (isfinite(origin[r])) vol->origin[r] = origin[r];
    if (code) um_io_set_space(vol, code, airEnumStr(nrrdSpace, n->space));
    return 0;
}

/* Did Teem read what the header pass saw? (The file may change between
 * the two reads.) */
static int same_layout(const Nrrd *n, const nrrd_layout *was, umbra_type type_was)
{
    umbra_type type;
    nrrd_layout l;
    if (map_type("", n->type, &type) || type != type_was || check_shape("", n, &l)) return 0;
    return l.dims[0] == was->dims[0] && l.dims[1] == was->dims[1] && l.dims[2] == was->dims[2] &&
           l.comp_axis == was->comp_axis && l.ncomp == was->ncomp;
}

/* Step 3: Teem reads the voxels straight into buf (the volume's data, or
 * the tuples' buffer). nrrdLoad reuses the buffer a nrrd already points
 * to when its size matches the header (nio->oldData), so there is never a
 * second copy. If the file changed since step 2, Teem allocates its own
 * buffer instead and, on success, frees ours (clearing nio->oldData):
 * ownership is sorted out below (*buf NULL once Teem freed it). */
static int read_data(const char *path, Nrrd *n, const char *encoding, void **buf)
{
    NrrdIoState *nio = nrrdIoStateNew();
    if (!nio) return umbra_error_set("'%s': out of memory", path);
    n->data = *buf;                     /* n still holds step 2's sizes */
    int failed = nrrdLoad(n, path, nio);
    int used = n->data == *buf;
    if (used) n->data = NULL;           /* ours, not the nrrd's */
    else if (nio->oldData != *buf) *buf = NULL;     /* Teem freed it */
    nrrdIoStateNix(nio);                /* never frees oldData */
    if (failed) {
        char doing[200];
        snprintf(doing, sizeof doing, "cannot read its %s voxel data", encoding);
        set_teem_error(path, doing);
        return -1;
    }
    if (!used) return umbra_error_set("'%s' changed while it was being read", path);
    return 0;
}

/* Steps 2 and 3, and the frame: the volume, or NULL with a message. */
static umbra_volume *read_nrrd(const char *path, const umbra_load_options *opt, Nrrd *header, char *encoding,
                               size_t cap, int64_t *extra, int64_t *given)
{
    umbra_volume *vol = NULL;
    void *tuples = NULL;
    nrrd_layout l;
    int boxed = 0;
    if (read_and_check_header(path, opt, header, &l, &vol, &tuples, encoding, cap, extra, &boxed)) return NULL;
    *given = (int64_t)(nrrdElementNumber(header) * nrrdElementSize(header));
    if (boxed) {
        if (set_frame(path, header, &l, vol)) { umbra_volume_free(vol); return NULL; }
        return vol;
    }
    umbra_type type = vol ? vol->type : UMBRA_UINT8;
    if (!vol) map_type(path, header->type, &type);
    void *buf = vol ? vol->data : tuples;
    int rc = read_data(path, header, encoding, &buf);
    if (vol) vol->data = buf;
    else tuples = buf;
    if (!rc && !same_layout(header, &l, type)) rc = umbra_error_set("'%s' changed while it was being read", path);
    if (!rc && !vol) {
        /* Teem gives the values in the host's byte order. */
        vol = l.comp_axis == 0 ? um_io_component_volume(path, tuples, type, l.ncomp, l.dims, 0, opt)
                               : um_io_component_planes(path, tuples, type, l.ncomp, l.dims, 0, opt);
        rc = vol ? 0 : -1;
    }
    free(tuples);
    if (!rc) rc = set_frame(path, header, &l, vol);
    if (rc) { umbra_volume_free(vol); return NULL; }
    return vol;
}

umbra_volume *um_read_nrrd(const char *path, const umbra_load_options *opt)
{
    if (prescan_header(path)) return NULL;
    pthread_mutex_lock(&um_teem_lock);
    /* Teem writes its own notes to stderr (e.g. "file not at EOF"); errors
     * and warnings are ours to give, once. */
    int verbose = nrrdStateVerboseIO;
    nrrdStateVerboseIO = 0;
    umbra_volume *vol = NULL;
    char encoding[sizeof nrrdEncodingRaw->name];     /* "raw", "gzip", ... */
    int64_t extra = 0, given = 0;
    Nrrd *header = nrrdNew();
    if (!header) umbra_error_set("'%s': out of memory", path);
    else vol = read_nrrd(path, opt, header, encoding, sizeof encoding, &extra, &given);
    nrrdNuke(header);
    nrrdStateVerboseIO = verbose;
    pthread_mutex_unlock(&um_teem_lock);
    /* Warn only once the volume is read, so that a failure stays one line. */
    if (vol && extra > 0 && !opt->quiet)
        fprintf(stderr, "umbra: warning: '%s' has %lld bytes of raw data after the %lld its header gives; "
                "they are ignored\n", path, (long long)extra, (long long)given);
    return vol;
}
