/* tf_slicer.c -- 3D Slicer volume properties as transfer functions.
 *
 * Slicer keeps a transfer function as three strings of numbers, each
 * "N v1 v2 ... vN" where N counts the numbers that follow:
 *   scalarOpacity    N x1 a1 x2 a2 ...            (N = 2 * points)
 *   colorTransfer    N x1 r1 g1 b1 x2 r2 g2 b2 ... (N = 4 * points)
 *   gradientOpacity  N g1 a1 g2 a2 ...            (N = 2 * points)
 * They appear as attributes of a <VolumeProperty> element (presets.xml,
 * .mrml scenes) and as lines 7, 8 and 9 of a .vp file, whose nine lines
 * are: interpolation type, shade, diffuse, ambient, specular, specular
 * power, scalar opacity, gradient opacity, colour transfer (see Slicer's
 * Modules/Loadable/VolumeRendering/MRML/vtkMRMLVolumePropertyStorageNode.cxx
 * and Docs/developer_guide/modules/volumerendering.md).
 *
 * Points are linear in x (VTK's midpoint 0.5, sharpness 0) and colours are
 * linear in RGB. Like Slicer (vtkMRMLVolumePropertyNode::NodesFromString)
 * we make the x values strictly increasing: an x below its predecessor is
 * raised to it, and an x equal to its predecessor becomes the next double
 * above it. Unlike Slicer we refuse malformed strings instead of reading
 * missing numbers as 0. Shading and interpolation settings are read past;
 * A gradient-opacity function that is not 1 for every gradient magnitude
 * becomes the TF's gradient opacity (umbra_tf_set_gradient_opacity). */
#include "base/files.h"
#include "tf/tf.h"
#include "umbra.h"

#include <stdio.h>
#include <ctype.h>
#include <errno.h>
#include <expat.h>
#include <float.h>
#include <limits.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

/* A piece of text, not necessarily NUL-terminated. */
typedef struct { const char *s; size_t n; } span;

static span span_of(const char *s) { span r = {s, s ? strlen(s) : 0}; return r; }

static int is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

/* The next whitespace-separated token of *t, consuming it; 0 at the end. */
static int next_token(span *t, span *tok)
{
    /* An empty span may have a NULL s (span_of(NULL)): no arithmetic on it. */
    if (t->n == 0) { *tok = *t; return 0; }
    size_t i = 0;
    while (i < t->n && is_space(t->s[i])) i++;
    size_t j = i;
    while (j < t->n && !is_space(t->s[j])) j++;
    tok->s = t->s + i;
    tok->n = j - i;
    t->s += j;
    t->n -= j;
    return tok->n > 0;
}

static int is_blank(span t)
{
    span tok;
    return !next_token(&t, &tok);
}

/* A token as a finite double; 0 on success. */
static int token_double(span tok, double *out)
{
    char buf[64];
    if (tok.n == 0 || tok.n >= sizeof buf) return -1;
    memcpy(buf, tok.s, tok.n);
    buf[tok.n] = 0;
    char *end;
    errno = 0;
    double v = strtod(buf, &end);
    if (end != buf + tok.n || !isfinite(v) || (errno == ERANGE && fabs(v) > 1)) return -1;
    *out = v;
    return 0;
}

/* A token as a decimal integer (sign and digits only); 0 on success,
 * 1 if it is an integer too large for long long, -1 if it is no integer. */
static int token_integer(span tok, long long *out)
{
    char buf[32];
    size_t i = tok.n && (tok.s[0] == '-' || tok.s[0] == '+');
    if (tok.n == i) return -1;
    for (size_t k = i; k < tok.n; k++)
        if (!isdigit((unsigned char)tok.s[k])) return -1;
    if (tok.n >= sizeof buf) return 1;
    memcpy(buf, tok.s, tok.n);
    buf[tok.n] = 0;
    errno = 0;
    long long v = strtoll(buf, NULL, 10);
    if (errno == ERANGE) return 1;
    *out = v;
    return 0;
}

/* Parse "N v1 ... vN" into group-sized points: *values gets N doubles
 * (malloc'd; NULL when N is 0) and *npoints N / group. 'where' names the
 * string in messages ("CT-AAA.vp: scalarOpacity (line 7)"). */
static int parse_numbers(span text, int group, const char *unit, const char *what, const char *where,
                         double **values, int *npoints)
{
    span t = text, tok;
    if (!next_token(&t, &tok)) {
        *values = NULL;
        *npoints = 0;
        return 0;
    }
    long long n = 0;
    int rc = token_integer(tok, &n);
    if (rc < 0)
        return umbra_error_set("%s: %s must start with the count of numbers that follow, not '%.*s'",
                               what, where, (int)(tok.n > 24 ? 24 : tok.n), tok.s);
    if (rc > 0)
        return umbra_error_set("%s: %s has an impossibly large count %.*s", what, where,
                               (int)(tok.n > 24 ? 24 : tok.n), tok.s);
    if (n < 0) return umbra_error_set("%s: %s has a negative count %lld", what, where, n);
    /* Count what follows before trusting n with an allocation. */
    size_t have = 0;
    span rest = t;
    while (next_token(&rest, &tok)) have++;
    if ((unsigned long long)n != have)
        return umbra_error_set("%s: %s says %lld numbers follow but %zu do", what, where, n, have);
    if (n % group != 0)
        return umbra_error_set("%s: %s has %lld numbers, not a multiple of %d (%s per point)",
                               what, where, n, group, unit);
    if (n / group > INT_MAX || (uint64_t)n > SIZE_MAX / sizeof(double))
        return umbra_error_set("%s: %s has too many points (%lld)", what, where, n / group);
    *values = NULL;
    *npoints = 0;
    if (n == 0) return 0;
    double *v = malloc((size_t)n * sizeof *v);
    if (!v) return umbra_error_set("out of memory reading %s", what);
    for (long long i = 0; i < n; i++) {
        next_token(&t, &tok);
        if (token_double(tok, &v[i])) {
            free(v);
            return umbra_error_set("%s: %s value %lld ('%.*s') is not a finite number",
                                   what, where, i + 1, (int)(tok.n > 24 ? 24 : tok.n), tok.s);
        }
    }
    *values = v;
    *npoints = (int)(n / group);
    return 0;
}

/* Slicer's rule: x strictly increasing, raised where it is not. */
static void make_increasing(double *v, int npoints, int group)
{
    for (int i = 1; i < npoints; i++) {
        double prev = v[(size_t)(i - 1) * (size_t)group], *x = &v[(size_t)i * (size_t)group];
        if (*x <= prev) *x = prev == 0 ? DBL_MIN : nextafter(prev, INFINITY);
    }
}

/* 1 unless the gradient-opacity points (g, a) give 1 for every g >= 0
 * (gradient magnitudes are never negative; outside its points a VTK
 * piecewise function keeps its end values). */
static int gradient_matters(const double *v, int npoints)
{
    const double eps = 1e-9;
    if (npoints <= 0) return 0;
    size_t n = (size_t)npoints, last = 2 * (n - 1);
    double at0;
    if (v[0] >= 0) at0 = v[1];
    else if (v[last] <= 0) at0 = v[last + 1];
    else {
        size_t i = 0;                          /* v[last] > 0 ends the search */
        while (v[2 * (i + 1)] <= 0) i++;
        double x0 = v[2 * i], x1 = v[2 * i + 2], a0 = v[2 * i + 1], a1 = v[2 * i + 3];
        at0 = a0 + (0 - x0) / (x1 - x0) * (a1 - a0);
    }
    if (fabs(at0 - 1) > eps) return 1;
    for (size_t i = 0; i < n; i++)
        if (v[2 * i] > 0 && fabs(v[2 * i + 1] - 1) > eps) return 1;
    return 0;
}

/* The transfer function of the three strings; 'where_*' name them. */
static umbra_tf *build(span scalar, span gradient, span color, const char *what,
                       const char *where_scalar, const char *where_gradient, const char *where_color)
{
    double *sv = NULL, *gv = NULL, *cv = NULL;
    umbra_tf_color_point *cp = NULL;
    umbra_tf_opacity_point *op = NULL;
    umbra_tf *tf = NULL;
    int ns = 0, ng = 0, nc = 0;
    if (parse_numbers(scalar, 2, "x and opacity", what, where_scalar, &sv, &ns)) goto done;
    if (parse_numbers(gradient, 2, "gradient magnitude and opacity", what, where_gradient, &gv, &ng)) goto done;
    if (parse_numbers(color, 4, "x, red, green and blue", what, where_color, &cv, &nc)) goto done;
    if (ns == 0) { umbra_error_set("%s: %s has no points", what, where_scalar); goto done; }
    if (nc == 0) { umbra_error_set("%s: %s has no points", what, where_color); goto done; }
    make_increasing(sv, ns, 2);
    make_increasing(gv, ng, 2);
    make_increasing(cv, nc, 4);
    cp = malloc((size_t)nc * sizeof *cp);
    op = malloc((size_t)ns * sizeof *op);
    if (!cp || !op) { umbra_error_set("out of memory reading %s", what); goto done; }
    for (int i = 0; i < nc; i++)
        cp[i] = (umbra_tf_color_point){cv[4 * (size_t)i], cv[4 * (size_t)i + 1], cv[4 * (size_t)i + 2],
                                       cv[4 * (size_t)i + 3]};
    for (int i = 0; i < ns; i++)
        op[i] = (umbra_tf_opacity_point){sv[2 * (size_t)i], sv[2 * (size_t)i + 1], 0.5, 0};
    tf = umbra_tf_new(cp, nc, op, ns);
    if (tf && gradient_matters(gv, ng)) {
        umbra_tf_gradient_point *gp = malloc((size_t)ng * sizeof *gp);
        if (!gp) { umbra_error_set("out of memory reading %s", what); umbra_tf_free(tf); tf = NULL; goto done; }
        for (int i = 0; i < ng; i++) gp[i] = (umbra_tf_gradient_point){gv[2 * (size_t)i], gv[2 * (size_t)i + 1]};
        if (umbra_tf_set_gradient_opacity(tf, gp, ng)) { umbra_tf_free(tf); tf = NULL; }
        free(gp);
    }
done:
    free(sv); free(gv); free(cv); free(cp); free(op);
    return tf;
}

umbra_tf *um_tf_slicer_strings(const char *scalar_opacity, const char *gradient_opacity,
                                  const char *color_transfer, const char *what)
{
    return build(span_of(scalar_opacity), span_of(gradient_opacity), span_of(color_transfer), what,
                 "scalarOpacity", "gradientOpacity", "colorTransfer");
}

/* The name a file gives a transfer function: its base name without the
 * extension. */
static void name_from_path(char *name, size_t size, const char *path)
{
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    const char *dot = strrchr(base, '.');
    size_t n = dot && dot > base ? (size_t)(dot - base) : strlen(base);
    if (n >= size) n = size - 1;
    memcpy(name, base, n);
    name[n] = 0;
    if (!n) snprintf(name, size, "file");
}

/* ---- .vp: nine lines ---- */

static umbra_tf *parse_vp(const char *text, size_t len, const char *what)
{
    static const char *const labels[9] = {
        "the interpolation type", "the shade flag", "the diffuse coefficient", "the ambient coefficient",
        "the specular coefficient", "the specular power", "scalarOpacity", "gradientOpacity", "colorTransfer"};
    span line[9];
    int nlines = 0;
    size_t i = 0;
    while (nlines < 9 && i < len) {
        size_t j = i;
        while (j < len && text[j] != '\n') j++;
        line[nlines].s = text + i;
        line[nlines].n = j - i;
        nlines++;
        i = j < len ? j + 1 : j;
    }
    if (nlines < 9) {
        umbra_error_set("%s ends after line %d; a 3D Slicer .vp file has 9 lines (shading, then scalarOpacity, "
                        "gradientOpacity and colorTransfer)", what, nlines);
        return NULL;
    }
    /* Lines 1-6 hold one number each (or nothing, Slicer's default): check
     * them, so that another kind of file is not mistaken for a .vp. */
    for (int k = 0; k < 6; k++) {
        span t = line[k], tok;
        double v;
        if (!next_token(&t, &tok)) continue;
        if (token_double(tok, &v) || !is_blank(t)) {
            umbra_error_set("%s line %d should hold %s, one number, not '%.*s'", what, k + 1, labels[k],
                            (int)(line[k].n > 32 ? 32 : line[k].n), line[k].s);
            return NULL;
        }
    }
    char where[3][40];
    for (int k = 0; k < 3; k++) snprintf(where[k], sizeof where[k], "%s (line %d)", labels[6 + k], 7 + k);
    umbra_tf *tf = build(line[6], line[7], line[8], what, where[0], where[1], where[2]);
    if (tf) name_from_path(tf->name, sizeof tf->name, what);
    return tf;
}

/* ---- XML: a <VolumeProperty> element, alone or in presets.xml / .mrml ---- */

typedef struct {
    XML_Parser parser;
    const char *want;        /* name= to pick, or NULL for the first */
    int found, count;
    char *name, *scalar, *gradient, *color;
    int has_scalar, has_color;
    char seen[256];          /* names seen, for the message when none matches */
    int oom;
} xml_state;

static char *dup_str(const char *s, int *oom)
{
    size_t n = strlen(s) + 1;
    char *d = malloc(n);
    if (!d) { *oom = 1; return NULL; }
    memcpy(d, s, n);
    return d;
}

static void XMLCALL xml_start(void *ud, const XML_Char *el, const XML_Char **atts)
{
    xml_state *st = ud;
    if (st->found || strcmp(el, "VolumeProperty") != 0) return;
    const char *name = "";
    for (int i = 0; atts[i]; i += 2)
        if (!strcmp(atts[i], "name")) name = atts[i + 1];
    st->count++;
    if (st->want && strcmp(name, st->want) != 0) {
        size_t used = strlen(st->seen);
        if (used + 4 < sizeof st->seen)
            snprintf(st->seen + used, sizeof st->seen - used, "%s%s", used ? ", " : "", name);
        return;
    }
    st->found = 1;
    st->name = dup_str(name, &st->oom);
    for (int i = 0; atts[i]; i += 2) {
        if (!strcmp(atts[i], "scalarOpacity")) { st->scalar = dup_str(atts[i + 1], &st->oom); st->has_scalar = 1; }
        else if (!strcmp(atts[i], "gradientOpacity")) st->gradient = dup_str(atts[i + 1], &st->oom);
        else if (!strcmp(atts[i], "colorTransfer")) { st->color = dup_str(atts[i + 1], &st->oom); st->has_color = 1; }
    }
    XML_StopParser(st->parser, XML_FALSE);
}

umbra_tf *um_tf_parse_slicer_xml(const char *text, size_t len, const char *what, const char *name)
{
    xml_state st;
    memset(&st, 0, sizeof st);
    st.want = name;
    umbra_tf *tf = NULL;
    XML_Parser p = XML_ParserCreate(NULL);
    if (!p) { umbra_error_set("out of memory reading %s", what); return NULL; }
    st.parser = p;
    XML_SetUserData(p, &st);
    XML_SetStartElementHandler(p, xml_start);
    /* XML_Parse takes an int length: feed large texts in pieces. */
    const size_t chunk = 1u << 24;
    size_t off = 0;
    for (;;) {
        size_t n = len - off < chunk ? len - off : chunk;
        int final = off + n == len;
        if (XML_Parse(p, text + off, (int)n, final) == XML_STATUS_ERROR) {
            if (XML_GetErrorCode(p) != XML_ERROR_ABORTED) {
                umbra_error_set("%s is not valid XML (line %lu: %s)", what,
                                (unsigned long)XML_GetCurrentLineNumber(p), XML_ErrorString(XML_GetErrorCode(p)));
                goto done;
            }
            break;
        }
        off += n;
        if (st.found || final) break;
    }
    if (st.oom) { umbra_error_set("out of memory reading %s", what); goto done; }
    if (!st.found) {
        if (name && st.count)
            umbra_error_set("%s has no VolumeProperty named '%s' (it has %s%s)", what, name, st.seen,
                            strlen(st.seen) + 4 >= sizeof st.seen ? ", ..." : "");
        else if (name)
            umbra_error_set("%s has no VolumeProperty element (looking for '%s')", what, name);
        else
            umbra_error_set("%s has no VolumeProperty element", what);
        goto done;
    }
    if (!st.has_scalar || !st.has_color) {
        umbra_error_set("%s: VolumeProperty '%s' has no %s attribute", what, st.name,
                        st.has_scalar ? "colorTransfer" : "scalarOpacity");
        goto done;
    }
    char where[3][128];
    snprintf(where[0], sizeof where[0], "VolumeProperty '%.80s' scalarOpacity", st.name);
    snprintf(where[1], sizeof where[1], "VolumeProperty '%.80s' gradientOpacity", st.name);
    snprintf(where[2], sizeof where[2], "VolumeProperty '%.80s' colorTransfer", st.name);
    tf = build(span_of(st.scalar), span_of(st.gradient), span_of(st.color), what, where[0], where[1], where[2]);
    if (tf) {
        if (st.name[0]) snprintf(tf->name, sizeof tf->name, "%s", st.name);
        else name_from_path(tf->name, sizeof tf->name, what);
    }
done:
    XML_ParserFree(p);
    free(st.name); free(st.scalar); free(st.gradient); free(st.color);
    return tf;
}

umbra_tf *umbra_tf_parse_slicer(const char *text, size_t len, const char *what)
{
    size_t i = 0;
    if (len >= 3 && (unsigned char)text[0] == 0xEF && (unsigned char)text[1] == 0xBB && (unsigned char)text[2] == 0xBF)
        i = 3;                                     /* UTF-8 byte-order mark */
    size_t k = i;
    while (k < len && is_space(text[k])) k++;
    if (k < len && text[k] == '<') return um_tf_parse_slicer_xml(text, len, what, NULL);
    return parse_vp(text + i, len - i, what);
}

/* ---- files ---- */

static int ends_with(const char *s, size_t n, const char *suffix)
{
    size_t m = strlen(suffix);
    if (n < m) return 0;
    for (size_t i = 0; i < m; i++)
        if (tolower((unsigned char)s[n - m + i]) != suffix[i]) return 0;
    return 1;
}

static int xml_ext(const char *s, size_t n) { return ends_with(s, n, ".xml") || ends_with(s, n, ".mrml"); }

/* The length of the file part of "file.xml#Name", or 0 if path has no
 * such selector. */
static size_t selector_split(const char *path)
{
    const char *hash = strrchr(path, '#');
    if (!hash || !hash[1] || !xml_ext(path, (size_t)(hash - path))) return 0;
    return (size_t)(hash - path);
}

int um_tf_is_slicer_path(const char *path)
{
    size_t n = strlen(path);
    return ends_with(path, n, ".vp") || xml_ext(path, n) || selector_split(path) > 0;
}

umbra_tf *um_tf_load_slicer(const char *path)
{
    size_t n = strlen(path), cut = selector_split(path);
    char *file = NULL;
    const char *name = NULL;
    if (cut && access(path, F_OK) != 0) {         /* a file really named a.xml#b wins */
        file = malloc(cut + 1);
        if (!file) { umbra_error_set("out of memory"); return NULL; }
        memcpy(file, path, cut);
        file[cut] = 0;
        name = path + cut + 1;
    }
    const char *fpath = file ? file : path;
    char *data;
    size_t len;
    umbra_tf *tf = NULL;
    if (um_read_file(fpath, 64u << 20, &data, &len) == 0) {
        if (name || xml_ext(path, n)) tf = um_tf_parse_slicer_xml(data, len, fpath, name);
        else tf = umbra_tf_parse_slicer(data, len, fpath);
        free(data);
    }
    free(file);
    return tf;
}
