/* vvd.c -- Voreen volume descriptions (.vvd, XML, through expat) and their
 * raw data file.
 *
 *   <VoreenData version="1"><Volumes><Volume>
 *     <RawData filename="walnut.raw" format="uint16" x="128" y="96" z="114" />
 *     <MetaData>
 *       <MetaItem name="Offset" type="Vec3MetaData"><value x=".." y=".." z=".." /></MetaItem>
 *       <MetaItem name="Spacing" type="Vec3MetaData"><value x=".." y=".." z=".." /></MetaItem>
 *
 * The first Volume is read. The raw file (relative to the .vvd's folder) is
 * little-endian, x fastest. Spacing is the Spacing item (default 1), the
 * origin the Offset item (Voreen's position of voxel 0). A Transformation
 * item (Voreen's physical-to-world matrix) and RealWorldMapping are not
 * applied. */
#include "base/files.h"
#include "io/io.h"
#include "umbra.h"

#include <stdio.h>
#include <errno.h>
#include <expat.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

typedef struct {
    const char *path;
    XML_Parser parser;
    int depth;
    int volume_depth;        /* depth of the first Volume (0: not inside) */
    int volumes_seen;
    int in_item;             /* 1 Offset, 2 Spacing */
    int have_raw, root_ok, failed;
    char filename[4096];
    char format[64];
    int64_t dims[3];
    double offset[3], spacing[3];
} vvd;

static const char *attr(const char **atts, const char *name)
{
    for (int i = 0; atts[i]; i += 2)
        if (!strcmp(atts[i], name)) return atts[i + 1];
    return NULL;
}

static void bad(vvd *v, const char *msg, const char *what)
{
    if (v->failed) return;
    v->failed = 1;
    umbra_error_set("'%s': %s%s%s", v->path, msg, what ? " " : "", what ? what : "");
    XML_StopParser(v->parser, XML_FALSE);
}

static int parse_num(const char *s, double *out)
{
    if (!s) return -1;
    char *end;
    errno = 0;
    double x = strtod(s, &end);
    while (*end == ' ') end++;
    if (end == s || *end || errno == ERANGE || !isfinite(x)) return -1;
    *out = x;
    return 0;
}

static void XMLCALL on_start(void *ud, const char *name, const char **atts)
{
    vvd *v = ud;
    if (v->failed) return;
    v->depth++;
    if (v->depth == 1) {
        if (strcmp(name, "VoreenData")) bad(v, "is not a Voreen volume description (its root element is not VoreenData)", NULL);
        else v->root_ok = 1;
        return;
    }
    if (!strcmp(name, "Volume") && !v->volume_depth && !v->volumes_seen) {
        v->volume_depth = v->depth;
        v->volumes_seen = 1;
        return;
    }
    if (!v->volume_depth) return;
    if (!strcmp(name, "RawData") && v->depth == v->volume_depth + 1) {
        const char *f = attr(atts, "filename"), *fmt = attr(atts, "format");
        const char *xyz[3] = {attr(atts, "x"), attr(atts, "y"), attr(atts, "z")};
        if (!f || !fmt) { bad(v, "RawData needs filename and format attributes", NULL); return; }
        if (strlen(f) >= sizeof v->filename || strlen(fmt) >= sizeof v->format) {
            bad(v, "RawData has a filename or format attribute that is too long", NULL);
            return;
        }
        snprintf(v->filename, sizeof v->filename, "%s", f);
        snprintf(v->format, sizeof v->format, "%s", fmt);
        for (int a = 0; a < 3; a++) {
            double d;
            if (parse_num(xyz[a], &d) || d != floor(d) || d < 1 || d > 9e15) {
                bad(v, "RawData has an invalid dimension", xyz[a] ? xyz[a] : "(missing)");
                return;
            }
            v->dims[a] = (int64_t)d;
        }
        v->have_raw = 1;
    } else if (!strcmp(name, "MetaItem")) {
        const char *n = attr(atts, "name");
        v->in_item = n && !strcmp(n, "Offset") ? 1 : n && !strcmp(n, "Spacing") ? 2 : 0;
    } else if (!strcmp(name, "value") && v->in_item) {
        double *dst = v->in_item == 1 ? v->offset : v->spacing;
        const char *xyz[3] = {attr(atts, "x"), attr(atts, "y"), attr(atts, "z")};
        for (int a = 0; a < 3; a++)
            if (parse_num(xyz[a], &dst[a])) {
                bad(v, v->in_item == 1 ? "the Offset value is not three numbers" : "the Spacing value is not three numbers", NULL);
                return;
            }
    }
}

static void XMLCALL on_end(void *ud, const char *name)
{
    vvd *v = ud;
    if (v->failed) return;
    if (!strcmp(name, "MetaItem")) v->in_item = 0;
    if (v->depth == v->volume_depth) v->volume_depth = 0;
    v->depth--;
}

umbra_volume *um_read_vvd(const char *path, const umbra_load_options *opt)
{
    char *text;
    size_t len;
    if (um_read_file(path, 64u << 20, &text, &len)) return NULL;
    vvd v;
    memset(&v, 0, sizeof v);
    v.path = path;
    for (int a = 0; a < 3; a++) v.spacing[a] = 1;
    v.parser = XML_ParserCreate(NULL);
    if (!v.parser) { free(text); umbra_error_set("out of memory"); return NULL; }
    XML_SetUserData(v.parser, &v);
    XML_SetElementHandler(v.parser, on_start, on_end);
    if (len > INT32_MAX) { free(text); XML_ParserFree(v.parser); umbra_error_set("'%s' is too large", path); return NULL; }
    int ok = XML_Parse(v.parser, text, (int)len, 1) == XML_STATUS_OK;
    if (!ok && !v.failed)
        umbra_error_set("'%s' is not well-formed XML (line %lu: %s)", path,
                        (unsigned long)XML_GetCurrentLineNumber(v.parser), XML_ErrorString(XML_GetErrorCode(v.parser)));
    XML_ParserFree(v.parser);
    free(text);
    if (!ok || v.failed) return NULL;
    if (!v.root_ok) { umbra_error_set("'%s' is not a Voreen volume description", path); return NULL; }
    if (!v.have_raw) { umbra_error_set("'%s' has no Volume with a RawData element", path); return NULL; }
    umbra_type type;
    if (umbra_type_parse(v.format, &type)) {
        umbra_error_set("'%s': RawData format '%s' is not one umbra holds (uint8, int8, uint16, int16, uint32, int32, float, double)",
                        path, v.format);
        return NULL;
    }
    char *data = um_io_sibling_path(path, v.filename);
    if (!data) return NULL;
    umbra_volume *vol = um_io_read_raw_file(path, data, 0, v.dims, type, 0, opt->quiet);
    free(data);
    if (!vol) return NULL;
    for (int a = 0; a < 3; a++) {
        vol->spacing[a] = v.spacing[a];
        vol->origin[a] = v.offset[a];
    }
    return vol;
}
