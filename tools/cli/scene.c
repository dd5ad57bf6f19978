/* scene.c -- scene files: a JSON object whose keys are the command-line
 * options without their dashes ("input" for the volume, "output" for -o),
 * so a scene holds exactly what the options hold and is parsed by the same
 * code. Relative paths in a scene are relative to the scene file. */
#define _DEFAULT_SOURCE
#include "base/atomic.h"
#include "scene.h"
#include "umbra.h"
#include "base/files.h"

#include <cjson/cJSON.h>
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Options that are flags (no value). Everything else takes one value. */
static const char *const flags[] = {"two-sided", "chromatic", "alpha", "stats", "quiet", "json",
                                    "no-empty-skip", "frame-log", "orientation-marker", "scalar-bar", "rgba", NULL};
/* Options whose value is a path (resolved against the scene's folder). */
static const char *const path_keys[] = {"input", "output", "path", "labels", "label-table", "tf2d", NULL};

static int in_list(const char *const *list, const char *s)
{
    for (; *list; list++)
        if (!strcmp(*list, s)) return 1;
    return 0;
}

/* A --channel N:TF value whose TF is a file: the offset of the TF in it
 * (after the colon), else 0. */
static size_t channel_tf_file(const char *v)
{
    const char *colon = strchr(v, ':');
    if (!colon || (!strchr(colon + 1, '/') && !strchr(colon + 1, '.'))) return 0;
    return (size_t)(colon + 1 - v);
}

/* v (N:TF) with its TF replaced by tf (taken: freed here). */
static char *channel_with(const char *v, size_t at, char *tf)
{
    if (!tf) return NULL;
    const size_t n = at + strlen(tf) + 1;
    char *out = malloc(n);
    if (out) snprintf(out, n, "%.*s%s", (int)at, v, tf);
    free(tf);
    return out;
}

int um_scene_option_is_flag(const char *opt)
{
    return opt[0] == '-' && opt[1] == '-' && in_list(flags, opt + 2);
}

int um_scene_args_push(um_scene_args *a, const char *s)
{
    if (a->argc == a->cap) {
        int cap = a->cap ? 2 * a->cap : 32;
        char **v = realloc(a->argv, (size_t)cap * sizeof *v);
        if (!v) return -1;
        a->argv = v;
        a->cap = cap;
    }
    if (!(a->argv[a->argc] = strdup(s))) return -1;
    a->argc++;
    return 0;
}

void um_scene_args_free(um_scene_args *a)
{
    for (int i = 0; i < a->argc; i++) free(a->argv[i]);
    free(a->argv);
    memset(a, 0, sizeof *a);
}

/* dir/rel unless rel is absolute. */
static char *resolve(const char *dir, const char *rel)
{
    size_t n = strlen(dir) + strlen(rel) + 2;
    char *out = malloc(n);
    if (!out) return NULL;
    if (rel[0] == '/' || !dir[0]) snprintf(out, n, "%s", rel);
    else snprintf(out, n, "%s/%s", dir, rel);
    return out;
}

/* A growing string (NULL after a failed allocation). */
typedef struct { char *s; size_t len, cap; } strbuf;

static void sb_add(strbuf *b, const char *t)
{
    size_t n = strlen(t);
    if (b->len + n + 1 > b->cap) {
        size_t cap = (b->len + n + 1) * 2;
        char *s = b->s ? realloc(b->s, cap) : malloc(cap);
        if (!s) { free(b->s); b->s = NULL; b->len = b->cap = 0; return; }
        b->s = s;
        b->cap = cap;
    }
    memcpy(b->s + b->len, t, n + 1);
    b->len += n;
}

/* A JSON value as one command-line token, malloc'd, whole whatever its
 * length: numbers exactly, arrays of numbers comma-joined ("size" as WxH).
 * NULL: *bad says why (1: not a number, string or list of numbers; 2: a
 * number out of a double's range, which cJSON reads as inf). */
static char *value_token(const char *key, const cJSON *v, int *bad)
{
    char num[32];
    *bad = 1;
    if (cJSON_IsString(v)) return strdup(v->valuestring);
    if (cJSON_IsNumber(v)) {
        if (!isfinite(v->valuedouble)) { *bad = 2; return NULL; }
        snprintf(num, sizeof num, "%.17g", v->valuedouble);
        return strdup(num);
    }
    if (!cJSON_IsArray(v) || !cJSON_GetArraySize(v)) return NULL;
    strbuf b = {0};
    int i = 0;
    const cJSON *e;
    cJSON_ArrayForEach(e, v) {
        if (!cJSON_IsNumber(e) || !isfinite(e->valuedouble)) {
            *bad = cJSON_IsNumber(e) ? 2 : 1;
            free(b.s);
            return NULL;
        }
        snprintf(num, sizeof num, "%s%.17g", i++ == 0 ? "" : !strcmp(key, "size") ? "x" : ",", e->valuedouble);
        sb_add(&b, num);
    }
    *bad = 0;
    return b.s;
}

int um_scene_expand(const char *path, um_scene_args *out, char *err, size_t errlen)
{
    FILE *f = fopen(path, "rb");
    if (!f) { snprintf(err, errlen, "cannot open scene '%s': %s", path, strerror(errno)); return -1; }
    char *text = NULL;
    size_t len = 0, cap = 0;
    for (;;) {
        if (len + 4096 > cap) {
            if (cap > (16u << 20)) { fclose(f); free(text); snprintf(err, errlen, "scene '%s' is too large", path); return -1; }
            cap = cap ? 2 * cap : 8192;
            char *t = realloc(text, cap);
            if (!t) { fclose(f); free(text); snprintf(err, errlen, "out of memory reading '%s'", path); return -1; }
            text = t;
        }
        size_t got = fread(text + len, 1, cap - len - 1, f);
        len += got;
        if (got == 0) break;
    }
    fclose(f);
    cJSON *root = cJSON_ParseWithLength(text, len);
    free(text);
    if (!cJSON_IsObject(root)) {
        cJSON_Delete(root);
        snprintf(err, errlen, "scene '%s' is not a JSON object", path);
        return -1;
    }
    char *dir = strdup(path);
    if (!dir) { cJSON_Delete(root); snprintf(err, errlen, "out of memory reading '%s'", path); return -1; }
    char *slash = strrchr(dir, '/');
    if (slash) *slash = '\0'; else dir[0] = '\0';

    int rc = 0;
    const cJSON *item;
    cJSON_ArrayForEach(item, root) {
        const char *key = item->string;
        char *tok = NULL, *opt = NULL;
        if (!strcmp(key, "scene") || !strcmp(key, "save-scene")) {
            snprintf(err, errlen, "scene '%s': \"%s\" cannot be set inside a scene", path, key);
            rc = -1;
            break;
        }
        size_t nopt = strlen(key) + 3;
        if (!(opt = malloc(nopt))) { rc = -1; break; }
        snprintf(opt, nopt, "--%s", key);
        if (in_list(flags, key)) {
            if (!cJSON_IsBool(item)) {
                snprintf(err, errlen, "scene '%s': \"%s\" must be true or false", path, key);
                rc = -1;
            } else if (cJSON_IsTrue(item) && um_scene_args_push(out, opt)) {
                rc = -1;
            }
            free(opt);
            if (rc) break;
            continue;
        }
        if (!strcmp(key, "channel")) {
            /* --channel repeats: a list of "N:TF" strings (or one), a TF
             * file relative to the scene */
            const cJSON *one = cJSON_IsArray(item) ? item->child : item;
            for (; one && !rc; one = cJSON_IsArray(item) ? one->next : NULL) {
                if (!cJSON_IsString(one)) {
                    snprintf(err, errlen, "scene '%s': \"channel\" must be \"N:TF\" or a list of them", path);
                    rc = -1;
                    break;
                }
                const char *v = one->valuestring;
                const size_t at = channel_tf_file(v);
                char *t = at ? channel_with(v, at, resolve(dir, v + at)) : strdup(v);
                if (!t || um_scene_args_push(out, opt) || um_scene_args_push(out, t)) rc = -1;
                free(t);
            }
            free(opt);
            if (rc) break;
            continue;
        }
        if (!strcmp(key, "clip") && cJSON_IsArray(item) && cJSON_IsArray(cJSON_GetArrayItem(item, 0))) {
            /* --clip repeats: a list of planes, each a list of 4 numbers */
            const cJSON *pl;
            int bad = 0;
            cJSON_ArrayForEach(pl, item) {
                char *t = cJSON_IsArray(pl) ? value_token(key, pl, &bad) : (bad = 1, NULL);
                if (!t || um_scene_args_push(out, opt) || um_scene_args_push(out, t)) {
                    if (!t) snprintf(err, errlen, "scene '%s': \"clip\" must be a plane [nx, ny, nz, d] or a list of them", path);
                    free(t);
                    rc = -1;
                    break;
                }
                free(t);
            }
            free(opt);
            if (rc) break;
            continue;
        }
        int bad;
        if (!(tok = value_token(key, item, &bad))) {
            if (bad == 2) snprintf(err, errlen, "scene '%s': a number of \"%s\" is out of range", path, key);
            else if (bad) snprintf(err, errlen, "scene '%s': \"%s\" must be a number, a string or a list of numbers", path, key);
            free(opt);
            rc = -1;
            break;
        }
        /* Paths: the input, the output, and a TF that is a file. */
        int is_path = in_list(path_keys, key) ||
                      (!strcmp(key, "tf") && (strchr(tok, '/') || strchr(tok, '.')));
        char *value = is_path ? resolve(dir, tok) : strdup(tok);
        if (value) {
            if (!strcmp(key, "input")) rc = um_scene_args_push(out, value);
            else if (um_scene_args_push(out, opt) || um_scene_args_push(out, value)) rc = -1;
        } else {
            rc = -1;
        }
        free(value);
        free(tok);
        free(opt);
        if (rc) break;
    }
    free(dir);
    cJSON_Delete(root);
    if (rc && !err[0]) snprintf(err, errlen, "out of memory reading scene '%s'", path);
    return rc;
}

static char *absolute(const char *p)
{
    char *r = realpath(p, NULL);
    if (r) return r;
    /* A file that does not exist yet (the output): its folder's real path. */
    char *buf = strdup(p), *slash;
    if (!buf) return NULL;
    slash = strrchr(buf, '/');
    const char *name = slash ? p + (slash - buf) + 1 : p;
    if (slash) *slash = '\0';
    char *d = realpath(slash ? (buf[0] ? buf : "/") : ".", NULL);
    free(buf);
    if (!d) return strdup(p);
    size_t n = strlen(d) + strlen(name) + 2;
    char *out = malloc(n);
    if (out) snprintf(out, n, "%s/%s", d, name);
    free(d);
    return out;
}

/* A token as JSON: a number, a list of numbers, or a string. */
static cJSON *token_json(const char *key, const char *v)
{
    char *end;
    double d = strtod(v, &end);
    if (end != v && *end == '\0' && isfinite(d)) return cJSON_CreateNumber(d);
    const char *sep = !strcmp(key, "size") ? "x" : ",";
    if (strstr(v, sep)) {
        cJSON *arr = cJSON_CreateArray();
        const char *p = v;
        for (;;) {
            double x = strtod(p, &end);
            if (end == p || !isfinite(x)) { cJSON_Delete(arr); return cJSON_CreateString(v); }
            cJSON_AddItemToArray(arr, cJSON_CreateNumber(x));
            if (*end == '\0') return arr;
            if (strncmp(end, sep, 1) != 0) { cJSON_Delete(arr); return cJSON_CreateString(v); }
            p = end + 1;
        }
    }
    return cJSON_CreateString(v);
}

int um_scene_save(const char *path, int argc, char **argv, char *err, size_t errlen)
{
    cJSON *root = cJSON_CreateObject();
    for (int i = 0; i < argc; i++) {
        const char *a = argv[i];
        if (a[0] != '-' || !a[1] || (a[1] >= '0' && a[1] <= '9') || a[1] == '.') {
            char *p = absolute(a);
            cJSON_AddItemToObject(root, "input", cJSON_CreateString(p ? p : a));
            free(p);
            continue;
        }
        const char *key = !strcmp(a, "-o") ? "output" : a + 2;
        if (!strcmp(key, "clip")) {          /* repeatable: every plane, as a list of planes */
            if (i + 1 >= argc) break;
            cJSON *planes = cJSON_GetObjectItemCaseSensitive(root, "clip");
            if (!planes) cJSON_AddItemToObject(root, "clip", planes = cJSON_CreateArray());
            cJSON_AddItemToArray(planes, token_json(key, argv[++i]));
            continue;
        }
        if (!strcmp(key, "channel")) {       /* repeatable: every channel, as a list of "N:TF" */
            if (i + 1 >= argc) break;
            const char *v = argv[++i];
            cJSON *list = cJSON_GetObjectItemCaseSensitive(root, "channel");
            if (!list) cJSON_AddItemToObject(root, "channel", list = cJSON_CreateArray());
            const size_t at = channel_tf_file(v);
            char *t = at ? channel_with(v, at, absolute(v + at)) : NULL;
            cJSON_AddItemToArray(list, cJSON_CreateString(t ? t : v));
            free(t);
            continue;
        }
        cJSON_DeleteItemFromObjectCaseSensitive(root, key);    /* the last one wins, as on the command line */
        if (um_scene_option_is_flag(a)) { cJSON_AddItemToObject(root, key, cJSON_CreateTrue()); continue; }
        if (i + 1 >= argc) break;
        const char *v = argv[++i];
        int is_path = !strcmp(key, "output") || !strcmp(key, "labels") || !strcmp(key, "label-table") ||
                      !strcmp(key, "tf2d") ||
                      (!strcmp(key, "tf") && (strchr(v, '/') || strchr(v, '.')));
        if (is_path) {
            char *p = absolute(v);
            cJSON_AddItemToObject(root, key, cJSON_CreateString(p ? p : v));
            free(p);
        } else {
            cJSON_AddItemToObject(root, key, token_json(key, v));
        }
    }
    char *text = cJSON_Print(root);
    cJSON_Delete(root);
    if (!text) { snprintf(err, errlen, "out of memory writing scene '%s'", path); return -1; }
    /* Through the writer of the images: whole or not at all, regular files only. */
    um_atomic_file af;
    int rc = um_atomic_open(&af, path);
    if (!rc && (fputs(text, af.f) < 0 || fputc('\n', af.f) == EOF)) {
        umbra_error_set("cannot write '%s': %s", path, strerror(errno ? errno : EIO));
        um_atomic_abort(&af);
        rc = -1;
    } else if (!rc) {
        rc = um_atomic_commit(&af);
    }
    free(text);
    if (rc) snprintf(err, errlen, "--save-scene: %s", umbra_error());
    return rc ? -1 : 0;
}
