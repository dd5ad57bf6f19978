/* labels.c -- label tables (the names and colours of a segmentation's
 * labels) parsed from text: 3D Slicer colour tables (.ctbl), ITK-SNAP
 * label descriptions, JSON {"label": [r, g, b, a, "name"]} and the
 * Caret/Connectome Workbench XML <LabelTable> that NIfTI segmentations
 * carry in a header extension. Files are opened by io/labels_file.c. */
#include "base/error.h"
#include "umbra.h"

#include <cjson/cJSON.h>
#include <ctype.h>
#include <expat.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_LABELS 65536

static int add(umbra_labels *t, int *cap, long value, double r, double g, double b, double a, const char *name,
               size_t name_len, const char *what)
{
    if (value < 0 || value > 65535)
        return umbra_error_set("%s: label %ld is outside 0..65535", what, value);
    if (!(r >= 0 && r <= 1 && g >= 0 && g <= 1 && b >= 0 && b <= 1 && a >= 0 && a <= 1))
        return umbra_error_set("%s: label %ld's colour or opacity is outside [0,1]", what, value);
    if (t->count == MAX_LABELS) return umbra_error_set("%s: more than %d labels", what, MAX_LABELS);
    if (t->count == *cap) {
        int ncap = *cap ? 2 * *cap : 64;
        umbra_label *l = realloc(t->label, (size_t)ncap * sizeof *l);
        if (!l) return umbra_error_set("%s: out of memory for the labels", what);
        t->label = l;
        *cap = ncap;
    }
    umbra_label *l = &t->label[t->count++];
    l->value = (int)value;
    l->rgba[0] = (float)r; l->rgba[1] = (float)g; l->rgba[2] = (float)b; l->rgba[3] = (float)a;
    if (name_len >= sizeof l->name) name_len = sizeof l->name - 1;
    memcpy(l->name, name, name_len);
    l->name[name_len] = '\0';
    return 0;
}

static int by_value(const void *a, const void *b)
{
    return ((const umbra_label *)a)->value - ((const umbra_label *)b)->value;
}

/* Sorted, without duplicates; frees t on failure. */
static umbra_labels *finish(umbra_labels *t, int failed, const char *what)
{
    if (!failed && t->count == 0) failed = umbra_error_set("%s: no labels", what);
    if (!failed) {
        qsort(t->label, (size_t)t->count, sizeof *t->label, by_value);
        for (int i = 1; i < t->count && !failed; i++)
            if (t->label[i].value == t->label[i - 1].value)
                failed = umbra_error_set("%s: label %d is given twice", what, t->label[i].value);
    }
    if (failed) { umbra_labels_free(t); return NULL; }
    return t;
}

/* ---- JSON: {"1": [r, g, b, a, "name"], ...}, colours in [0,1] */

static umbra_labels *parse_json(const char *text, size_t len, const char *what)
{
    cJSON *root = cJSON_ParseWithLength(text, len);
    umbra_labels *t = calloc(1, sizeof *t);
    int cap = 0, failed = 0;
    if (!t) failed = umbra_error_set("%s: out of memory", what);
    else if (!root || !cJSON_IsObject(root))
        failed = umbra_error_set("%s: not a JSON object of labels ({\"1\": [r, g, b, a, \"name\"]})", what);
    const cJSON *e;
    if (!failed) cJSON_ArrayForEach(e, root) {
        char *end;
        long v = strtol(e->string, &end, 10);
        int n = cJSON_GetArraySize(e);
        double c[4];
        for (int i = 0; i < 4 && i < n; i++) {
            const cJSON *x = cJSON_GetArrayItem(e, i);
            c[i] = cJSON_IsNumber(x) ? x->valuedouble : NAN;
        }
        const cJSON *name = n == 5 ? cJSON_GetArrayItem(e, 4) : NULL;
        if (end == e->string || *end || !cJSON_IsArray(e) || (n != 4 && n != 5) || (name && !cJSON_IsString(name))) {
            failed = umbra_error_set("%s: entry \"%.40s\" is not label: [r, g, b, a] or [r, g, b, a, \"name\"]", what,
                                     e->string);
            break;
        }
        const char *nm = name ? name->valuestring : "";
        if ((failed = add(t, &cap, v, c[0], c[1], c[2], c[3], nm, strlen(nm), what))) break;
    }
    cJSON_Delete(root);
    return t ? finish(t, failed, what) : NULL;
}

/* ---- Caret XML: <Label Key="1" Red=".." Green=".." Blue=".." Alpha="..">name</Label> */

typedef struct {
    umbra_labels *t;
    int cap, failed, in_label;
    long key;
    double c[4];
    char name[64];
    size_t name_len;
    const char *what;
    XML_Parser parser;
} xml_state;

static void XMLCALL xml_start(void *ud, const XML_Char *el, const XML_Char **atts)
{
    xml_state *st = ud;
    if (st->failed || strcmp(el, "Label")) return;
    int have = 0;
    st->c[0] = st->c[1] = st->c[2] = NAN;
    st->c[3] = 1;
    for (int i = 0; atts[i]; i += 2) {
        char *end;
        double v = strtod(atts[i + 1], &end);
        if (*end || end == atts[i + 1]) v = NAN;
        if (!strcmp(atts[i], "Key")) { st->key = v == floor(v) && fabs(v) < 1e6 ? (long)v : -1; have |= 1; }
        else if (!strcmp(atts[i], "Red")) st->c[0] = v;
        else if (!strcmp(atts[i], "Green")) st->c[1] = v;
        else if (!strcmp(atts[i], "Blue")) st->c[2] = v;
        else if (!strcmp(atts[i], "Alpha")) st->c[3] = v;
    }
    if (!(have & 1)) st->key = -1;
    st->in_label = 1;
    st->name_len = 0;
}

static void XMLCALL xml_text(void *ud, const XML_Char *s, int len)
{
    xml_state *st = ud;
    if (!st->in_label) return;
    for (int i = 0; i < len && st->name_len < sizeof st->name - 1; i++) st->name[st->name_len++] = s[i];
}

static void XMLCALL xml_end(void *ud, const XML_Char *el)
{
    xml_state *st = ud;
    if (st->failed || !st->in_label || strcmp(el, "Label")) return;
    st->in_label = 0;
    while (st->name_len && isspace((unsigned char)st->name[st->name_len - 1])) st->name_len--;
    size_t skip = 0;
    while (skip < st->name_len && isspace((unsigned char)st->name[skip])) skip++;
    if (add(st->t, &st->cap, st->key, st->c[0], st->c[1], st->c[2], st->c[3], st->name + skip,
            st->name_len - skip, st->what)) {
        st->failed = 1;
        XML_StopParser(st->parser, XML_FALSE);
    }
}

static umbra_labels *parse_xml(const char *text, size_t len, const char *what)
{
    xml_state st = {.t = calloc(1, sizeof(umbra_labels)), .what = what};
    if (!st.t) { umbra_error_set("%s: out of memory", what); return NULL; }
    XML_Parser p = st.parser = XML_ParserCreate(NULL);
    if (!p) { free(st.t); umbra_error_set("%s: out of memory", what); return NULL; }
    XML_SetUserData(p, &st);
    XML_SetElementHandler(p, xml_start, xml_end);
    XML_SetCharacterDataHandler(p, xml_text);
    int ok = len <= (size_t)1 << 30 && XML_Parse(p, text, (int)len, 1) == XML_STATUS_OK;
    if (!ok && !st.failed)
        st.failed = umbra_error_set("%s: broken label-table XML (line %lu: %s)", what,
                                    (unsigned long)XML_GetCurrentLineNumber(p), XML_ErrorString(XML_GetErrorCode(p)));
    XML_ParserFree(p);
    return finish(st.t, st.failed, what);
}

/* ---- line formats: Slicer .ctbl "value name r g b a" (0..255) and
 * ITK-SNAP "value r g b a vis mesh "name"" (colours 0..255, a 0..1) */

static umbra_labels *parse_lines(const char *text, size_t len, const char *what)
{
    umbra_labels *t = calloc(1, sizeof *t);
    int cap = 0, failed = 0, lineno = 0;
    if (!t) { umbra_error_set("%s: out of memory", what); return NULL; }
    const char *p = text, *end = text + len;
    char line[1024];
    while (p < end && !failed) {
        const char *nl = memchr(p, '\n', (size_t)(end - p));
        size_t n = (size_t)((nl ? nl : end) - p);
        lineno++;
        if (n >= sizeof line) { failed = umbra_error_set("%s: line %d is over 1023 bytes", what, lineno); break; }
        memcpy(line, p, n);
        line[n] = '\0';
        p = nl ? nl + 1 : end;
        char *s = line;
        while (isspace((unsigned char)*s)) s++;
        if (!*s || *s == '#') continue;
        long v;
        double c[4];
        char name[256];
        int vis, mesh, used = 0;
        char *q = strchr(s, '"');
        if (q) {          /* ITK-SNAP */
            char *q2 = strchr(q + 1, '"');
            if (sscanf(s, "%ld %lf %lf %lf %lf %d %d %n", &v, &c[0], &c[1], &c[2], &c[3], &vis, &mesh, &used) < 7 ||
                s + used != q || !q2 || q2[1 + strspn(q2 + 1, " \t\r")]) {
                failed = umbra_error_set("%s: line %d is not an ITK-SNAP label (IDX R G B A VIS MSH \"LABEL\")", what, lineno);
                break;
            }
            failed = add(t, &cap, v, c[0] / 255, c[1] / 255, c[2] / 255, c[3], q + 1, (size_t)(q2 - q - 1), what);
        } else {          /* Slicer colour table */
            if (sscanf(s, "%ld %255s %lf %lf %lf %lf %n", &v, name, &c[0], &c[1], &c[2], &c[3], &used) < 6 || s[used]) {
                failed = umbra_error_set("%s: line %d is not a colour-table entry (value name r g b a, 0..255)", what, lineno);
                break;
            }
            failed = add(t, &cap, v, c[0] / 255, c[1] / 255, c[2] / 255, c[3] / 255, name, strlen(name), what);
        }
    }
    return finish(t, failed, what);
}

umbra_labels *umbra_labels_parse(const char *text, size_t len, const char *what)
{
    size_t i = 0;
    while (i < len && isspace((unsigned char)text[i])) i++;
    if (i < len && text[i] == '{') return parse_json(text, len, what);
    if (i < len && text[i] == '<') return parse_xml(text, len, what);
    if (memchr(text, '\0', len)) { umbra_error_set("%s: not a text label table", what); return NULL; }
    return parse_lines(text, len, what);
}

void umbra_labels_free(umbra_labels *t)
{
    if (!t) return;
    free(t->label);
    free(t);
}

const umbra_label *umbra_labels_find(const umbra_labels *t, int value)
{
    int lo = 0, hi = t->count - 1;
    while (lo <= hi) {
        int mid = (lo + hi) / 2;
        if (t->label[mid].value == value) return &t->label[mid];
        if (t->label[mid].value < value) lo = mid + 1;
        else hi = mid - 1;
    }
    return NULL;
}
